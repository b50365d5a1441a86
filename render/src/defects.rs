//! The elements to highlight, found with the definitions of `metrics::topology` and
//! `metrics::intersection` so that a picture shows exactly what the tables count.
//!
//! `metrics` exposes only counts for boundary / non-manifold elements, so the lists are computed
//! here with the same definitions (module docs of `metrics::topology`): after the exact-position
//! weld, an edge with one face is a boundary edge, an edge with more than two faces is
//! non-manifold (listed once), and a vertex not on a non-manifold edge whose face corners form
//! more than one fan (corners joined across the vertex's two-face edges) is a pinched
//! (non-manifold) vertex. The tests check that the list
//! lengths equal `metrics::topology::analyze` on the builtin corpus and on injected defects.
//! Self-intersecting faces come straight from `metrics::intersection::intersecting_faces` on the
//! welded mesh. Results are given in the **input** mesh's indices (welding keeps face order, and
//! each welded vertex maps back to an input vertex at the same position).

use metrics::intersection::{intersecting_faces, BroadPhase, SiMode, DEFAULT_MAX_PAIRS};
use metrics::topology::weld_exact;
use mesh::Mesh;

use crate::{Highlights, RenderError};

/// Which defect kinds [`find_defects`] looks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DefectKinds {
    pub boundary: bool,
    /// Non-manifold edges and pinched vertices.
    pub non_manifold: bool,
    pub intersections: bool,
}

impl DefectKinds {
    pub const ALL: DefectKinds = DefectKinds { boundary: true, non_manifold: true, intersections: true };
    pub const NONE: DefectKinds = DefectKinds { boundary: false, non_manifold: false, intersections: false };

    /// Parses a comma-separated list of `boundary`, `non-manifold`, `intersections`, `all`,
    /// `none` (case-sensitive, spaces around items ignored). The empty string is `NONE`.
    pub fn parse_list(s: &str) -> Result<DefectKinds, String> {
        let mut k = DefectKinds::NONE;
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            match item {
                "boundary" => k.boundary = true,
                "non-manifold" => k.non_manifold = true,
                "intersections" => k.intersections = true,
                "all" => k = DefectKinds::ALL,
                "none" => {}
                other => {
                    return Err(format!(
                        "unknown highlight {other:?} (expected boundary, non-manifold, intersections, all or none)"
                    ))
                }
            }
        }
        Ok(k)
    }
}

/// Finds the defects of `kinds` in `mesh` (see the module docs for the definitions), in the
/// input's indices, each list sorted ascending. Errors as [`crate::render_views`] does for an
/// invalid mesh (non-finite or huge coordinates, out-of-range indices). Self-intersection costs a
/// BVH build and query (milliseconds for 10k faces); the rest is a sort of the 3·F edges.
pub fn find_defects(mesh: &Mesh, kinds: DefectKinds, si_mode: SiMode) -> Result<Highlights, RenderError> {
    find_defects_limited(mesh, kinds, si_mode, DEFAULT_MAX_PAIRS).map(|(h, _)| h)
}

/// [`find_defects`] with at most `max_pairs` self-intersection tests; the flag says the budget was
/// spent (the intersecting faces are then those found so far).
pub fn find_defects_limited(
    mesh: &Mesh,
    kinds: DefectKinds,
    si_mode: SiMode,
    max_pairs: u64,
) -> Result<(Highlights, bool), RenderError> {
    crate::compose::check_mesh(mesh, &Highlights::default())?;
    let mut out = Highlights::default();
    let mut budget_exceeded = false;
    if kinds == DefectKinds::NONE || mesh.faces.is_empty() {
        return Ok((out, budget_exceeded));
    }
    let (welded, _) = weld_exact(mesh);
    // Faces correspond one to one, so corner k of face f names the input vertex of its welded vertex.
    let mut input_of = vec![0u32; welded.positions.len()];
    for (wf, f) in welded.faces.iter().zip(&mesh.faces) {
        for k in 0..3 {
            input_of[wf[k] as usize] = f[k];
        }
    }
    let to_input = |e: [u32; 2]| e.map(|v| input_of[v as usize]);

    if kinds.boundary || kinds.non_manifold {
        let nv = welded.positions.len();
        let nf = welded.faces.len();
        // (lo, hi, face, local edge k): sorted, the incidences of one undirected edge are adjacent.
        let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(nf * 3);
        for (fi, f) in welded.faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                edges.push((a.min(b), a.max(b), fi as u32, k as u8));
            }
        }
        edges.sort_unstable();
        let mut on_nm_edge = vec![false; nv];
        let mut corners = Dsu::new(3 * nf);
        let mut i = 0;
        while i < edges.len() {
            let (lo, hi, _, _) = edges[i];
            let mut j = i + 1;
            while j < edges.len() && (edges[j].0, edges[j].1) == (lo, hi) {
                j += 1;
            }
            match j - i {
                1 => {
                    if kinds.boundary {
                        out.boundary_edges.push(to_input([lo, hi]));
                    }
                }
                2 => {
                    let (f, g) = (edge_corners(&welded, edges[i]), edge_corners(&welded, edges[i + 1]));
                    corners.union(f.0, g.0);
                    corners.union(f.1, g.1);
                }
                _ => {
                    on_nm_edge[lo as usize] = true;
                    on_nm_edge[hi as usize] = true;
                    if kinds.non_manifold {
                        out.non_manifold_edges.push(to_input([lo, hi]));
                    }
                }
            }
            i = j;
        }
        if kinds.non_manifold {
            // A vertex's fans are the classes of its corners; one root per class.
            let mut fans = vec![0u32; nv];
            for (fi, f) in welded.faces.iter().enumerate() {
                for (k, &v) in f.iter().enumerate() {
                    let c = 3 * fi as u32 + k as u32;
                    if corners.find(c) == c {
                        fans[v as usize] += 1;
                    }
                }
            }
            out.non_manifold_vertices =
                (0..nv).filter(|&v| fans[v] > 1 && !on_nm_edge[v]).map(|v| input_of[v]).collect();
        }
    }
    if kinds.intersections {
        let si = intersecting_faces(&welded, si_mode, BroadPhase::default(), max_pairs);
        budget_exceeded = si.budget_exceeded;
        out.intersecting_faces = (0..si.hit.len() as u32).filter(|&f| si.hit[f as usize]).collect();
    }
    out.boundary_edges.sort_unstable();
    out.non_manifold_edges.sort_unstable();
    out.non_manifold_vertices.sort_unstable();
    Ok((out, budget_exceeded))
}

/// Corner ids (`3·face + local`) of the smaller and the larger vertex of an edge incidence.
fn edge_corners(mesh: &Mesh, (_, _, face, k): (u32, u32, u32, u8)) -> (u32, u32) {
    let f = mesh.faces[face as usize];
    let (from, to) = (3 * face + k as u32, 3 * face + (k as u32 + 1) % 3);
    if f[k as usize] < f[(k as usize + 1) % 3] {
        (from, to)
    } else {
        (to, from)
    }
}

/// Disjoint sets with path halving; the smaller root wins, so roots do not depend on call order.
struct Dsu {
    parent: Vec<u32>,
}

impl Dsu {
    fn new(n: usize) -> Dsu {
        Dsu { parent: (0..n as u32).collect() }
    }
    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = p;
            x = p;
        }
        x
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb) as usize] = ra.min(rb);
        }
    }
}
