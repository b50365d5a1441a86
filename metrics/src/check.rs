//! One call that runs every defect check on a mesh: weld, topology, self-intersection.
//!
//! Which field is PyMeshLab's (`get_topological_measures()` unless noted; metrics.md §2.2):
//! * `faces`, `vertices` — faces after the optional repeated-index drop, input vertex count.
//! * `boundary_edges` — PyMeshLab `boundary_edges` (edges with one face).
//! * `boundary_loops` — PyMeshLab `number_holes` on two-manifold meshes (PyMeshLab gives −1
//!   otherwise; ours still counts, see [`crate::topology`]); `pymeshlab_holes` is the −1 form.
//! * `non_manifold_edges` — PyMeshLab `non_two_manifold_edges` (one per edge with > 2 faces).
//! * `non_manifold_vertices` — PyMeshLab `non_two_manifold_vertices`.
//! * `components` — PyMeshLab `connected_components_number` (through shared edges).
//! * `two_manifold` — PyMeshLab `is_mesh_two_manifold`.
//! * `genus` — PyMeshLab `genus` (only on two-manifold meshes; `None` where PyMeshLab says −1).
//! * `self_intersecting_faces` — in `meshlab` mode PyMeshLab's
//!   `compute_selection_by_self_intersections_per_face` selected-face count; in `exact` mode
//!   CGAL's semantics (degenerate faces included, as CGAL reports them).
//! * `degenerate_faces`, `duplicate_faces`, `components_vertex`, `orientation_consistent`,
//!   `orientable`, `closed_and_oriented` — not PyMeshLab figures. `closed_and_oriented` is the
//!   topological part of manifold3d's `NoError` (manifold3d additionally collapses degenerate
//!   faces and accepts pinched vertices, metrics.md §2.8.3).
//!
//! For PyMeshLab parity on OBJ files use [`CheckOptions::pymeshlab`] (drops faces with a repeated
//! index and keeps vertices unwelded, as its loader does).

use mesh::Mesh;
use serde::{Deserialize, Serialize};

use crate::intersection::{intersecting_faces, self_intersections_limited, BroadPhase, SiMode, DEFAULT_MAX_PAIRS};
use crate::topology::{analyze_indexed, prepare_cow, TopologyOptions};

/// Everything [`check_mesh_with`] needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CheckOptions {
    pub mode: SiMode,
    pub topology: TopologyOptions,
    /// Self-intersection budget: narrow-phase tests per mesh before the search stops
    /// (`--max-pairs`; the report then says `si_budget_exceeded`).
    #[serde(default = "default_max_pairs")]
    pub max_pairs: u64,
    /// Also list the intersecting pairs (`--pairs`). Without it only the faces are searched,
    /// which is output-sensitive (identical faces grouped, hit faces not tested again); with it
    /// the work grows with the number of intersecting pairs.
    #[serde(default)]
    pub pairs: bool,
}

fn default_max_pairs() -> u64 {
    DEFAULT_MAX_PAIRS
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            mode: SiMode::default(),
            topology: TopologyOptions::default(),
            max_pairs: DEFAULT_MAX_PAIRS,
            pairs: false,
        }
    }
}

impl CheckOptions {
    /// PyMeshLab reproduction on an OBJ file: meshlab SI mode, drop repeated-index faces, no weld
    /// (what `meshbench check --pymeshlab-compat` runs).
    pub fn pymeshlab() -> CheckOptions {
        CheckOptions {
            mode: SiMode::Meshlab,
            topology: TopologyOptions::PYMESHLAB,
            ..CheckOptions::default()
        }
    }
}

/// Defect report of one mesh. The first eleven fields are the stable report columns.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CheckReport {
    pub faces: usize,
    pub vertices: usize,
    pub boundary_edges: usize,
    pub boundary_loops: usize,
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    pub components: usize,
    pub degenerate_faces: usize,
    pub duplicate_faces: usize,
    pub self_intersecting_faces: usize,
    pub two_manifold: bool,
    // extras
    pub si_mode: SiMode,
    /// Vertices after the weld (the input count less `vertices_merged`).
    pub vertices_after_weld: usize,
    /// Vertices merged away by the weld (0 without one).
    pub vertices_merged: usize,
    pub faces_dropped_repeated_index: usize,
    pub components_vertex: usize,
    pub pymeshlab_holes: i64,
    pub euler_characteristic: i64,
    pub genus: Option<i64>,
    pub orientation_consistent: bool,
    pub orientable: bool,
    pub closed_and_oriented: bool,
    /// Narrow-phase self-intersection tests run.
    #[serde(default)]
    pub si_candidate_pairs: u64,
    /// The budget the search ran under (`CheckOptions::max_pairs`).
    #[serde(default)]
    pub si_max_pairs: u64,
    /// The search stopped at `si_max_pairs`: `self_intersecting_faces` is the count so far.
    #[serde(default)]
    pub si_budget_exceeded: bool,
    /// Intersecting face pairs (only with `CheckOptions::pairs`), sorted (see [`crate::intersection::SelfIntersections`]).
    /// Left out of the serialised form when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub self_intersecting_pairs: Vec<(u32, u32)>,
}

impl CheckReport {
    /// Table S1 "Surf. Holes": any boundary edge.
    pub fn has_holes(&self) -> bool {
        self.boundary_edges > 0
    }
    /// Table S1 "Inters. Faces".
    pub fn has_self_intersections(&self) -> bool {
        self.self_intersecting_faces > 0
    }
}

/// [`check_mesh_with`] with the default topology options (exact-position weld, keep every face).
pub fn check_mesh(mesh: &Mesh, mode: SiMode) -> CheckReport {
    check_mesh_with(mesh, &CheckOptions { mode, ..CheckOptions::default() })
}

/// Welds / drops as `opts.topology` says, then computes topology and self-intersections on the
/// same prepared mesh. Indices must be in range and coordinates finite (`Mesh::validate`).
pub fn check_mesh_with(mesh: &Mesh, opts: &CheckOptions) -> CheckReport {
    let (m, dropped, merged) = prepare_cow(mesh, &opts.topology);
    let t = analyze_indexed(&m);
    let (si_faces, si_tests, si_exceeded, si_pairs) = if opts.pairs {
        let si = self_intersections_limited(&m, opts.mode, BroadPhase::default(), opts.max_pairs);
        (si.faces, si.candidate_pairs, si.budget_exceeded, si.pairs)
    } else {
        let si = intersecting_faces(&m, opts.mode, BroadPhase::default(), opts.max_pairs);
        (si.faces, si.candidate_pairs, si.budget_exceeded, Vec::new())
    };
    CheckReport {
        faces: t.faces,
        vertices: mesh.positions.len(),
        boundary_edges: t.boundary_edges,
        boundary_loops: t.boundary_loops,
        non_manifold_edges: t.non_manifold_edges,
        non_manifold_vertices: t.non_manifold_vertices,
        components: t.components,
        degenerate_faces: t.degenerate_faces,
        duplicate_faces: t.duplicate_faces,
        self_intersecting_faces: si_faces,
        two_manifold: t.two_manifold,
        si_mode: opts.mode,
        vertices_after_weld: m.positions.len(),
        vertices_merged: merged,
        faces_dropped_repeated_index: dropped,
        components_vertex: t.components_vertex,
        pymeshlab_holes: t.pymeshlab_holes(),
        euler_characteristic: t.euler_characteristic,
        genus: t.genus,
        orientation_consistent: t.orientation_consistent,
        orientable: t.orientable,
        closed_and_oriented: t.closed_and_oriented(),
        si_candidate_pairs: si_tests,
        si_max_pairs: opts.max_pairs,
        si_budget_exceeded: si_exceeded,
        self_intersecting_pairs: si_pairs,
    }
}
