//! Combinatorial checks by vertex index: boundary, holes, non-manifold edges and vertices,
//! components, degenerate and duplicate faces, orientation, Euler characteristic and genus.
//!
//! Everything here is index-based, like PyMeshLab's `get_topological_measures` (metrics.md §2.2);
//! call [`weld_exact`] first (what [`analyze`] does by default) or a triangle soup reports every
//! edge as boundary. Data structures are flat: one edge-incidence array bucketed by the smaller
//! vertex index (counting sort, then a tiny sort per bucket), a disjoint-set forest over faces
//! (edge components with orientation parity, then vertex components), fans walked through
//! edge-side twins (a corner forest instead when a face repeats an index) and a forest over
//! boundary vertices; no maps.
//!
//! Definitions and which one is PyMeshLab's:
//! * `boundary_edges`: distinct edges used by exactly one face — PyMeshLab `boundary_edges`.
//! * `non_manifold_edges`: distinct edges used by more than two faces, **one per edge** (a fin of
//!   three faces on one edge counts 1) — PyMeshLab `non_two_manifold_edges` in a fresh process
//!   (vcglib `CountNonManifoldEdgeFF` walks each edge's face ring once).
//! * `non_manifold_vertices`: vertices not on a non-manifold edge whose incident face corners form
//!   more than one fan (corners joined across the vertex's two-face edges; bow-tie / pinch) —
//!   PyMeshLab `non_two_manifold_vertices` (vcglib `CountNonManifoldVertexFF`: FF-reachable star
//!   size ≠ incident face count). A face repeating the vertex contributes two corners, as it
//!   contributes two incidences to vcglib's count.
//! * `components`: faces connected through shared edges (non-manifold edges connect all their
//!   faces) — PyMeshLab `connected_components_number` (vcglib `ConnectedComponents` walks FF
//!   adjacency). `components_vertex` connects faces through shared vertices instead.
//! * `boundary_loops`: connected components of the graph of boundary edges. On a two-manifold
//!   mesh every boundary vertex has exactly two boundary edges, so this equals PyMeshLab's
//!   `number_holes` (loops walked with `Pos::NextB`). On non-manifold meshes PyMeshLab reports −1
//!   (see [`Topology::pymeshlab_holes`]); we still count, and boundary curves that touch at a
//!   vertex are then **one** loop (a pinch cannot be resolved without a manifold fan).
//! * `genus`: PyMeshLab's `-(V + F − E + H − 2C) / 2` (C++ integer division), only on two-manifold
//!   meshes, `None` otherwise (PyMeshLab: −1). For a closed mesh it is the usual genus per
//!   component sum.

use std::borrow::Cow;

use mesh::Mesh;
use serde::{Deserialize, Serialize};

/// What to do before counting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopologyOptions {
    /// Merge vertices with bit-identical positions (−0.0 = +0.0) before counting.
    pub weld: bool,
    /// PyMeshLab compatibility: its OBJ loader silently drops faces that repeat a vertex index
    /// (`f 3 3 7`, metrics.md §2.8.2). When set, such faces (in the input indexing, before the
    /// weld) are removed and counted in `faces_dropped_repeated_index`.
    pub drop_repeated_index_faces: bool,
    /// PyMeshLab `meshing_merge_close_vertices` at its default threshold after the load (and the
    /// drop above): vcglib `MergeCloseVertex` ([`mesh::prep::merge_close`]), which also deletes
    /// the faces that then repeat a vertex index. Replaces the exact weld when set.
    #[serde(default)]
    pub merge_close: bool,
}

impl Default for TopologyOptions {
    fn default() -> Self {
        TopologyOptions {
            weld: true,
            drop_repeated_index_faces: false,
            merge_close: false,
        }
    }
}

impl TopologyOptions {
    /// The settings that reproduce PyMeshLab on an OBJ file: drop repeated-index faces as its
    /// loader does, and do not weld (its loader keeps vertices as stored: a triangle soup has 36
    /// boundary edges on a cube in PyMeshLab, measured in python-checks/).
    pub const PYMESHLAB: TopologyOptions = TopologyOptions {
        weld: false,
        drop_repeated_index_faces: true,
        merge_close: false,
    };

    /// PyMeshLab's OBJ load followed by `meshing_merge_close_vertices` at its default threshold
    /// (what `--weld pymeshlab` runs).
    pub const PYMESHLAB_MERGE: TopologyOptions = TopologyOptions {
        weld: false,
        drop_repeated_index_faces: true,
        merge_close: true,
    };
}

/// The preparation before the defect checks, as `check`, `eval` and suites name it (`--weld`,
/// `--no-weld`, `--pymeshlab-compat`, a suite's `weld`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeldMode {
    /// Merge bit-identical positions; keep every face (the default).
    #[default]
    Exact,
    /// Count by the file's own vertex indices.
    None,
    /// PyMeshLab's OBJ load, then its `meshing_merge_close_vertices` at the default threshold
    /// (vcglib `MergeCloseVertex`, radius diag/10 000), faces that then repeat an index deleted.
    Pymeshlab,
    /// PyMeshLab's OBJ loader: drop faces that repeat a vertex index, no weld.
    PymeshlabCompat,
}

impl WeldMode {
    /// The names the command line and suites accept.
    pub const NAMES: [&'static str; 4] = ["exact", "none", "pymeshlab", "pymeshlab-compat"];

    pub fn name(self) -> &'static str {
        match self {
            WeldMode::Exact => "exact",
            WeldMode::None => "none",
            WeldMode::Pymeshlab => "pymeshlab",
            WeldMode::PymeshlabCompat => "pymeshlab-compat",
        }
    }

    /// The topology options of this mode.
    pub fn topology(self) -> TopologyOptions {
        match self {
            WeldMode::Exact => TopologyOptions::default(),
            WeldMode::None => TopologyOptions { weld: false, drop_repeated_index_faces: false, merge_close: false },
            WeldMode::Pymeshlab => TopologyOptions::PYMESHLAB_MERGE,
            WeldMode::PymeshlabCompat => TopologyOptions::PYMESHLAB,
        }
    }

    /// What a report says about the preparation.
    pub fn describe(self) -> &'static str {
        match self {
            WeldMode::Exact => "exact-position weld",
            WeldMode::None => "no weld",
            WeldMode::Pymeshlab => "PyMeshLab load + merge_close_vertices at its default threshold (repeated-index faces dropped)",
            WeldMode::PymeshlabCompat => "PyMeshLab-compatible load (repeated-index faces dropped, no weld)",
        }
    }
}

impl std::str::FromStr for WeldMode {
    type Err = String;
    fn from_str(s: &str) -> Result<WeldMode, String> {
        match s.to_ascii_lowercase().as_str() {
            "exact" => Ok(WeldMode::Exact),
            "none" => Ok(WeldMode::None),
            "pymeshlab" => Ok(WeldMode::Pymeshlab),
            "pymeshlab-compat" => Ok(WeldMode::PymeshlabCompat),
            _ => Err(format!("unknown weld mode {s:?} (expected {})", WeldMode::NAMES.join(", "))),
        }
    }
}

impl std::fmt::Display for WeldMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// All topological figures of one mesh (after the preparation in [`TopologyOptions`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Topology {
    /// Faces counted (after the optional drop).
    pub faces: usize,
    /// Vertices of the input.
    pub vertices: usize,
    /// Faces removed because they repeat an index (only with `drop_repeated_index_faces`).
    pub faces_dropped_repeated_index: usize,
    /// Vertices merged away by the exact-position weld.
    pub welded_vertices: usize,
    /// Vertices used by at least one face, after welding.
    pub referenced_vertices: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    pub boundary_edges: usize,
    pub boundary_loops: usize,
    pub non_manifold_edges: usize,
    /// Face incidences on non-manifold edges (sum of their face counts).
    pub faces_on_non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    pub components: usize,
    pub components_vertex: usize,
    /// Faces that repeat a vertex index (after welding).
    pub repeated_index_faces: usize,
    /// Faces with three distinct indices whose corners are exactly collinear (exact predicate).
    pub zero_area_faces: usize,
    /// `repeated_index_faces + zero_area_faces`.
    pub degenerate_faces: usize,
    /// Faces whose vertex set equals an earlier face's (any orientation); the first is not counted.
    pub duplicate_faces: usize,
    /// Two-face edges both faces traverse in the same direction.
    pub inconsistently_oriented_edges: usize,
    /// Every two-face edge is traversed in opposite directions.
    pub orientation_consistent: bool,
    /// Faces can be flipped so that every two-face edge is consistent (non-manifold edges ignored).
    pub orientable: bool,
    /// No edge with > 2 faces and no pinched vertex (PyMeshLab `is_mesh_two_manifold`).
    pub two_manifold: bool,
    /// No boundary edge.
    pub closed: bool,
    /// `V_referenced − E + F`.
    pub euler_characteristic: i64,
    /// PyMeshLab's genus formula on two-manifold meshes; `None` otherwise.
    pub genus: Option<i64>,
}

impl Topology {
    /// PyMeshLab's `number_holes`: the loop count on two-manifold meshes, −1 otherwise.
    pub fn pymeshlab_holes(&self) -> i64 {
        if self.two_manifold {
            self.boundary_loops as i64
        } else {
            -1
        }
    }
    /// Every edge has exactly two faces and they agree on orientation (what manifold3d's
    /// `NoError` requires topologically; it additionally accepts pinched vertices).
    pub fn closed_and_oriented(&self) -> bool {
        self.boundary_edges == 0
            && self.non_manifold_edges == 0
            && self.orientation_consistent
            && self.faces > 0
    }
}

/// Merges vertices with identical positions (comparing `x + 0.0` bit patterns, so −0.0 = +0.0).
/// The first occurrence keeps its place and the survivors keep their relative order; faces are
/// re-indexed. Returns the welded mesh and the number of vertices merged away. Unreferenced
/// vertices are kept.
pub fn weld_exact(mesh: &Mesh) -> (Mesh, usize) {
    let (m, merged) = weld_exact_cow(mesh);
    (m.into_owned(), merged)
}

/// [`weld_exact`] borrowing the input when nothing merges (no copy).
fn weld_exact_cow(mesh: &Mesh) -> (Cow<'_, Mesh>, usize) {
    let n = mesh.positions.len();
    let key = |i: usize| mesh.positions[i].map(|c| (c + 0.0).to_bits());
    // open addressing, power-of-two table at most half full; slots hold vertex index + 1
    let cap = (2 * n).next_power_of_two().max(16);
    let mut slots = vec![0u32; cap];
    let mut rep = vec![0u32; n];
    let mut merged = 0;
    for (i, rep_i) in rep.iter_mut().enumerate() {
        let k = key(i);
        let h = crate::sampling::mix64(k[0] ^ k[1].rotate_left(21) ^ k[2].rotate_left(42));
        let mut s = h as usize & (cap - 1);
        loop {
            let occupant = slots[s];
            if occupant == 0 {
                slots[s] = i as u32 + 1;
                *rep_i = i as u32;
                break;
            }
            if key(occupant as usize - 1) == k {
                *rep_i = occupant - 1;
                merged += 1;
                break;
            }
            s = (s + 1) & (cap - 1);
        }
    }
    // an already welded mesh (what `analyze` is mostly given) needs neither ids nor a copy
    if merged == 0 {
        return (Cow::Borrowed(mesh), 0);
    }
    let mut new_id = vec![u32::MAX; n];
    let mut positions = Vec::with_capacity(n - merged);
    for i in 0..n {
        if rep[i] as usize == i {
            new_id[i] = positions.len() as u32;
            positions.push(mesh.positions[i]);
        }
    }
    let faces = mesh
        .faces
        .iter()
        .map(|f| f.map(|v| new_id[rep[v as usize] as usize]))
        .collect();
    (Cow::Owned(Mesh { positions, faces }), merged)
}

/// Removes faces that use one vertex index twice; returns the number removed.
pub fn drop_repeated_index_faces(mesh: &mut Mesh) -> usize {
    let before = mesh.faces.len();
    mesh.faces
        .retain(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
    before - mesh.faces.len()
}

/// Applies `opts` (drop, then merge-close or weld). Returns the prepared mesh, faces dropped
/// (by the load drop and by the merge), vertices merged.
pub fn prepare(mesh: &Mesh, opts: &TopologyOptions) -> (Mesh, usize, usize) {
    let (m, dropped, merged) = prepare_cow(mesh, opts);
    (m.into_owned(), dropped, merged)
}

/// [`prepare`] borrowing the input when the preparation changes nothing (the default weld of an
/// already welded mesh: no copy).
pub(crate) fn prepare_cow<'a>(mesh: &'a Mesh, opts: &TopologyOptions) -> (Cow<'a, Mesh>, usize, usize) {
    if !opts.drop_repeated_index_faces && !opts.merge_close && opts.weld {
        let (w, merged) = weld_exact_cow(mesh);
        return (w, 0, merged);
    }
    let mut m = mesh.clone();
    let dropped = if opts.drop_repeated_index_faces {
        drop_repeated_index_faces(&mut m)
    } else {
        0
    };
    if opts.merge_close {
        let radius = mesh::prep::merge_close::default_threshold(&m);
        let r = mesh::prep::merge_close::merge_close_vertices(&m, radius);
        let merged = r.vertices_merged;
        (Cow::Owned(Mesh { positions: r.positions, faces: r.faces }), dropped + r.faces_dropped, merged)
    } else if opts.weld {
        let (w, merged) = weld_exact(&m);
        (Cow::Owned(w), dropped, merged)
    } else {
        (Cow::Owned(m), dropped, 0)
    }
}

/// Disjoint-set forest with path halving and union by index (deterministic roots).
pub(crate) struct Dsu {
    parent: Vec<u32>,
}

impl Dsu {
    pub(crate) fn new(n: usize) -> Dsu {
        Dsu {
            parent: (0..n as u32).collect(),
        }
    }
    #[inline]
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }
    /// Joins the sets of `a` and `b`; true if they were two sets (so set counts follow from
    /// element counts minus merges, without a final pass of finds).
    #[inline]
    pub(crate) fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
        ra != rb
    }
}

/// Disjoint-set forest over faces that also keeps each face's orientation parity relative to its
/// root (path halving and union by index, as [`Dsu`]). Roots have parity 0.
struct ParityDsu {
    parent: Vec<u32>,
    parity: Vec<bool>,
}

impl ParityDsu {
    fn new(n: usize) -> ParityDsu {
        ParityDsu {
            parent: (0..n as u32).collect(),
            parity: vec![false; n],
        }
    }
    /// Root of `x` and the parity of `x` relative to it.
    #[inline]
    fn find(&mut self, mut x: u32) -> (u32, bool) {
        let mut acc = false;
        loop {
            let p = self.parent[x as usize];
            if p == x {
                return (x, acc);
            }
            // halve: x skips p, its parity now relative to p's parent
            let g = self.parent[p as usize];
            let px = self.parity[x as usize] ^ self.parity[p as usize];
            self.parity[x as usize] = px;
            self.parent[x as usize] = g;
            acc ^= px;
            x = g;
        }
    }
    #[inline]
    fn link(&mut self, ra: u32, rb: u32, parity: bool) {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.parent[hi as usize] = lo;
        self.parity[hi as usize] = parity;
    }
    /// Asks `a` and `b` to have parities differing by `differ`: `Some(true)` if that joined two
    /// sets, `Some(false)` if they were one set and agree, `None` if they contradict it.
    #[inline]
    fn union(&mut self, a: u32, b: u32, differ: bool) -> Option<bool> {
        let ((ra, pa), (rb, pb)) = (self.find(a), self.find(b));
        if ra == rb {
            return (pa ^ pb == differ).then_some(false);
        }
        self.link(ra, rb, pa ^ pb ^ differ);
        Some(true)
    }
    /// Joins the sets of `a` and `b` without a parity constraint (parities are meaningless
    /// afterwards); true if they were two sets.
    #[inline]
    fn join(&mut self, a: u32, b: u32) -> bool {
        let ((ra, _), (rb, _)) = (self.find(a), self.find(b));
        if ra != rb {
            self.link(ra, rb, false);
        }
        ra != rb
    }
}

/// One face-edge incidence, bucketed under its smaller vertex, packed in one `u64` whose order
/// is (larger vertex, face, local edge): `hi << 32 | face << 3 | k << 1 | forward`, so a bucket
/// sorts as plain integers, and face and local edge are read off with shifts and masks.
#[derive(Clone, Copy)]
struct Incidence(u64);

/// Faces the 29 bits of [`Incidence`]'s face field can hold.
const MAX_FACES: usize = 1 << 29;

impl Incidence {
    #[inline(always)]
    fn new(hi: u32, face: u32, k: u32, forward: bool) -> Incidence {
        Incidence((hi as u64) << 32 | (face as u64) << 3 | (k as u64) << 1 | forward as u64)
    }
    #[inline(always)]
    fn hi(self) -> u32 {
        (self.0 >> 32) as u32
    }
    #[inline(always)]
    fn face(self) -> u32 {
        (self.0 as u32) >> 3
    }
    /// The local edge: it runs from corner `k` to corner `(k + 1) % 3`.
    #[inline(always)]
    fn k(self) -> u32 {
        (self.0 as u32 >> 1) & 3
    }
    /// true if the face traverses the edge from the smaller to the larger index.
    #[inline(always)]
    fn forward(self) -> bool {
        self.0 & 1 != 0
    }
    /// The edge side `face << 2 | local edge` (an index into 4 slots per face).
    #[inline(always)]
    fn side(self) -> u32 {
        self.0 as u32 >> 1
    }
    /// Corner ids (`3·face + local`) of the edge's smaller and larger vertex in this face.
    #[inline(always)]
    fn corners(self) -> (u32, u32) {
        let (face3, k) = (3 * self.face(), self.k());
        let (from, to) = (face3 + k, face3 + if k == 2 { 0 } else { k + 1 });
        if self.forward() {
            (from, to)
        } else {
            (to, from)
        }
    }
}

/// Face corners by vertex: how many, one of them (`face << 2 | local corner`), and whether any
/// face repeats a vertex index.
struct Corners {
    count: Vec<u32>,
    any: Vec<u32>,
    repeated_index: bool,
}

/// Corners in the fan of corner `start` (`face << 2 | local corner`) at vertex `v`: the corners
/// reached by crossing two-face edges. `twin` gives each edge side (`face << 2 | local edge`,
/// local edge k running from corner k to k + 1) its other side, shifted left by one with the
/// low bit set if the two faces traverse the edge the same way, or `u32::MAX` (no twin). This
/// is vcglib's star walk. Needs faces with three distinct indices: then every corner at `v` has
/// two edge sides at `v` and each side at most one twin, so the corners form paths and cycles,
/// and the walk goes round a cycle back to `start` or to both ends of a path.
#[inline]
fn fan_size(twin: &[u32], start: u32) -> u32 {
    const NEXT: [u32; 4] = [1, 2, 0, 0];
    const PREV: [u32; 4] = [2, 0, 1, 0];
    let mut count = 1;
    // leave `start` by its outgoing edge (k, which runs from v), then, if that ends at a
    // boundary, by its incoming edge (k − 1, which runs to v)
    for (first_side, first_from_v) in [(start, true), (start & !3 | PREV[(start & 3) as usize], false)] {
        let (mut side, mut from_v) = (first_side, first_from_v);
        loop {
            let t = twin[side as usize];
            if t == u32::MAX {
                break;
            }
            let (g, e) = (t >> 3, t >> 1 & 3);
            // the twin runs from v iff the faces agree on direction and this side runs from v
            let twin_from_v = from_v == (t & 1 != 0);
            let c = if twin_from_v { e } else { NEXT[e as usize] };
            if g << 2 | c == start {
                return count;
            }
            count += 1;
            // leave that corner by its other edge, which runs the other way relative to v
            side = g << 2 | if twin_from_v { PREV[c as usize] } else { c };
            from_v = !twin_from_v;
        }
    }
    count
}

/// Edge incidences grouped by undirected edge: `lo` bucket offsets + incidences sorted by `hi`.
struct EdgeTable {
    start: Vec<u32>,
    inc: Vec<Incidence>,
}

/// Buckets up to this length are sorted by insertion: a bucket holds one vertex's incidences
/// towards larger indices, a handful on any ordinary mesh, where `sort_unstable`'s dispatch cost
/// more than the sorting (7 % of `analyze` at 5.8k faces); longer ones (fan centres) use it.
const INSERTION_SORT_MAX: usize = 24;

impl EdgeTable {
    /// The table and, from the same counting pass, each vertex's [`Corners`].
    fn new(nv: usize, faces: &[[u32; 3]]) -> (EdgeTable, Corners) {
        // face, local edge and the forward bit share 32 bits; corner ids (3·face + k) fit in u32
        assert!(faces.len() < MAX_FACES, "too many faces for the edge table");
        // start[v + 2] counts bucket v, so that after the prefix sums start[v + 1] is bucket v's
        // beginning: the fill advances it to the end, which is bucket v + 1's beginning, and
        // leaves start[v] = beginning of v for every v (no second offset array). Filling in face
        // order keeps a bucket's incidences of one edge in order for the insertion sort.
        let mut start = vec![0u32; nv + 2];
        let mut corners = Corners { count: vec![0; nv], any: vec![0; nv], repeated_index: false };
        for (fi, f) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                start[a.min(b) as usize + 2] += 1;
                corners.count[a as usize] += 1;
                corners.any[a as usize] = (fi as u32) << 2 | k as u32;
                // a face repeating an index has an edge from a vertex to itself
                corners.repeated_index |= a == b;
            }
        }
        for i in 2..nv + 2 {
            start[i] += start[i - 1];
        }
        let mut inc = vec![Incidence(0); faces.len() * 3];
        for (fi, f) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let cursor = &mut start[a.min(b) as usize + 1];
                inc[*cursor as usize] = Incidence::new(a.max(b), fi as u32, k as u32, a < b);
                *cursor += 1;
            }
        }
        start.pop();
        for v in 0..nv {
            let s = &mut inc[start[v] as usize..start[v + 1] as usize];
            // (hi, face) order makes the table independent of how the buckets were filled (the
            // keys are distinct, (face, local edge) being unique, so both sorts give one order)
            if s.len() <= INSERTION_SORT_MAX {
                for i in 1..s.len() {
                    let x = s[i];
                    let mut j = i;
                    while j > 0 && s[j - 1].0 > x.0 {
                        s[j] = s[j - 1];
                        j -= 1;
                    }
                    s[j] = x;
                }
            } else {
                s.sort_unstable_by_key(|x| x.0);
            }
        }
        (EdgeTable { start, inc }, corners)
    }

    /// Calls `f(lo, hi, incidences)` for every distinct undirected edge.
    fn for_each_edge(&self, mut f: impl FnMut(u32, u32, &[Incidence])) {
        for lo in 0..self.start.len() - 1 {
            let s = &self.inc[self.start[lo] as usize..self.start[lo + 1] as usize];
            let mut i = 0;
            while i < s.len() {
                let hi = s[i].hi();
                let mut j = i + 1;
                while j < s.len() && s[j].hi() == hi {
                    j += 1;
                }
                f(lo as u32, hi, &s[i..j]);
                i = j;
            }
        }
    }
}

/// Exact collinearity of three points: all three axis projections have zero signed area.
/// The projection along the dominant normal axis is tested first; for any non-degenerate
/// triangle that one test already answers, and `orient2d`'s own first stage (robust 1.2,
/// operation for operation) is inlined for it: where that stage is conclusive `orient2d`
/// returns the same `det`, so the answer is the same, and only the rest calls it. Coordinates
/// are picked by `match`, not indexed by a runtime axis, so they stay in registers (this ran at
/// about a third of `analyze` through stack copies before).
#[inline]
pub(crate) fn collinear(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    use robust::{orient2d, Coord};
    let (ux, uy, uz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let (vx, vy, vz) = (c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    let n0 = (uy * vz - uz * vy).abs();
    let n1 = (uz * vx - ux * vz).abs();
    let n2 = (ux * vy - uy * vx).abs();
    let first = if n0 >= n1 && n0 >= n2 {
        0
    } else if n1 >= n2 {
        1
    } else {
        2
    };
    // plane k: coordinates (x, y) = axes (1, 2), (2, 0), (0, 1)
    let proj = |p: [f64; 3], k: usize| match k {
        0 => (p[1], p[2]),
        1 => (p[2], p[0]),
        _ => (p[0], p[1]),
    };
    let plane = |k: usize| {
        let c2 = |p: [f64; 3]| {
            let (x, y) = proj(p, k);
            Coord { x, y }
        };
        orient2d(c2(a), c2(b), c2(c))
    };
    let ((ax, ay), (bx, by), (cx, cy)) = (proj(a, first), proj(b, first), proj(c, first));
    let detleft = (ax - cx) * (by - cy);
    let detright = (ay - cy) * (bx - cx);
    let det = detleft - detright;
    let errbound = 3.3306690621773722e-16 * (detleft + detright).abs();
    let first_zero = if det >= errbound || -det >= errbound {
        det == 0.0
    } else {
        plane(first) == 0.0
    };
    first_zero && (0..3).filter(|&k| k != first).all(|k| plane(k) == 0.0)
}

/// Prepares `mesh` as `opts` says and computes every figure of [`Topology`].
pub fn analyze(mesh: &Mesh, opts: &TopologyOptions) -> Topology {
    let (m, dropped, merged) = prepare_cow(mesh, opts);
    let mut t = analyze_indexed(&m);
    t.vertices = mesh.positions.len();
    t.faces_dropped_repeated_index = dropped;
    t.welded_vertices = merged;
    t
}

/// Computes every figure of [`Topology`] on `mesh` exactly as indexed (no weld, no drop).
/// Indices must be in range (`Mesh::validate`); out-of-range indices panic.
pub fn analyze_indexed(mesh: &Mesh) -> Topology {
    let nv = mesh.positions.len();
    let faces = &mesh.faces;
    let nf = faces.len();

    // Set counts are element counts minus successful unions.
    // Faces joined across two-face edges, with the parity that orientability needs: one forest
    // gives both (non-manifold edges join their faces afterwards, parity no longer needed).
    let mut face_dsu = ParityDsu::new(nf);
    let mut face_merges = 0;
    let mut nm_links: Vec<(u32, u32)> = Vec::new();
    let mut boundary_dsu = Dsu::new(nv);
    let (mut boundary_vertices, mut boundary_merges) = (0, 0);
    let mut on_boundary = vec![false; nv];
    let mut on_nm_edge = vec![false; nv];
    // non-orientable as soon as an edge asks for a parity its faces' set already contradicts
    let mut orientable = true;
    // Fans: corners of one vertex joined across its two-face edges. Faces with three distinct
    // indices: each two-face edge links its two sides (`twin`), and fans are walked afterwards
    // (`fan_size`). A face repeating an index breaks the walk's premise (a corner with an edge to
    // itself), so then corners (3·face + local) are joined in a forest instead: a set holds
    // corners of one vertex, so its fans are its corners minus the merges there.
    let (table, corners) = EdgeTable::new(nv, faces);
    let mut corner_dsu = corners.repeated_index.then(|| (Dsu::new(3 * nf), vec![0u32; nv]));
    let mut twin = if corner_dsu.is_none() { vec![u32::MAX; 4 * nf] } else { Vec::new() };
    let (mut edges, mut boundary, mut nm_edges, mut nm_incidences, mut inconsistent) =
        (0, 0, 0, 0, 0);
    let mut duplicate_faces = 0;
    let mut thirds: Vec<u32> = Vec::new();
    table.for_each_edge(|lo, hi, inc| {
        edges += 1;
        if inc.len() == 2 {
            // the common case of the general count below, without the buffer
            let third = |x: &Incidence| faces[x.face() as usize][(x.k() as usize + 2) % 3];
            let (t0, t1) = (third(&inc[0]), third(&inc[1]));
            if t0 > hi && t0 == t1 {
                duplicate_faces += 1;
            }
        } else if inc.len() > 2 {
            // Faces with one vertex set share all three edges; count each group once, on the
            // edge made of its two smallest indices (third vertex above `hi`).
            thirds.clear();
            thirds.extend(
                inc.iter()
                    .map(|x| faces[x.face() as usize][(x.k() as usize + 2) % 3])
                    .filter(|&t| t > hi),
            );
            if thirds.len() > 1 {
                thirds.sort_unstable();
                duplicate_faces += thirds.windows(2).filter(|w| w[0] == w[1]).count();
            }
        }
        match inc.len() {
            1 => {
                boundary += 1;
                for v in [lo, hi] {
                    boundary_vertices += !on_boundary[v as usize] as usize;
                    on_boundary[v as usize] = true;
                }
                boundary_merges += boundary_dsu.union(lo, hi) as usize;
            }
            2 => {
                if let Some((dsu, merges)) = &mut corner_dsu {
                    let ((f_lo, f_hi), (g_lo, g_hi)) = (inc[0].corners(), inc[1].corners());
                    merges[lo as usize] += dsu.union(f_lo, g_lo) as u32;
                    merges[hi as usize] += dsu.union(f_hi, g_hi) as u32;
                } else {
                    let (s, t) = (inc[0].side(), inc[1].side());
                    let same = (inc[0].forward() == inc[1].forward()) as u32;
                    twin[s as usize] = t << 1 | same;
                    twin[t as usize] = s << 1 | same;
                }
                let (f, g) = (inc[0].face(), inc[1].face());
                let same_dir = inc[0].forward() == inc[1].forward();
                if same_dir {
                    inconsistent += 1;
                }
                if f != g {
                    // same direction: exactly one of the two must flip
                    match face_dsu.union(f, g, same_dir) {
                        Some(merged) => face_merges += merged as usize,
                        None => orientable = false,
                    }
                }
            }
            k => {
                nm_links.extend(inc.windows(2).map(|w| (w[0].face(), w[1].face())));
                nm_edges += 1;
                nm_incidences += k;
                on_nm_edge[lo as usize] = true;
                on_nm_edge[hi as usize] = true;
            }
        }
    });

    // pinched vertices: more than one fan (corner set) at a vertex not on a non-manifold edge
    let referenced = corners.count.iter().filter(|&&c| c > 0).count();
    // (only asked at vertices on no non-manifold edge: the walk does not go through them)
    let several_fans = |v: usize| match &corner_dsu {
        Some((_, merges)) => corners.count[v] - merges[v] > 1,
        None => corners.count[v] > 0 && fan_size(&twin, corners.any[v]) < corners.count[v],
    };
    let on_nm: &[bool] = &on_nm_edge;
    let nm_vertices = (0..nv).filter(|&v| !on_nm[v] && several_fans(v)).count();

    for &(f, g) in &nm_links {
        face_merges += face_dsu.join(f, g) as usize;
    }
    let components = nf - face_merges;
    // Vertex components: faces sharing a vertex are in one edge component already unless the
    // vertex has several fans (its corners are joined across its two-face edges otherwise) or is
    // on a non-manifold edge; joining the faces at those vertices gives the vertex connectivity
    // (the referenced vertices' components along the edges, one per face set), and on a
    // two-manifold mesh there are none, so no pass.
    let join_at: Vec<bool> = if nm_vertices > 0 || nm_edges > 0 {
        (0..nv).map(|v| on_nm_edge[v] || several_fans(v)).collect()
    } else {
        Vec::new()
    };
    let mut vertex_joins = 0;
    if !join_at.is_empty() {
        let mut first_face = vec![u32::MAX; nv];
        for (fi, f) in faces.iter().enumerate() {
            for &v in f {
                if join_at[v as usize] {
                    match first_face[v as usize] {
                        u32::MAX => first_face[v as usize] = fi as u32,
                        g => vertex_joins += face_dsu.join(g, fi as u32) as usize,
                    }
                }
            }
        }
    }
    let components_vertex = components - vertex_joins;
    let boundary_loops = boundary_vertices - boundary_merges;

    let mut repeated = 0;
    let mut zero_area = 0;
    for f in faces {
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            repeated += 1;
        } else {
            let [a, b, c] = f.map(|i| mesh.positions[i as usize]);
            if collinear(a, b, c) {
                zero_area += 1;
            }
        }
    }

    let two_manifold = nm_edges == 0 && nm_vertices == 0;
    let euler = referenced as i64 - edges as i64 + nf as i64;
    let genus = two_manifold.then(|| {
        -((referenced as i64 + nf as i64 - edges as i64 + boundary_loops as i64
            - 2 * components as i64)
            / 2)
    });
    Topology {
        faces: nf,
        vertices: nv,
        faces_dropped_repeated_index: 0,
        welded_vertices: 0,
        referenced_vertices: referenced,
        edges,
        boundary_edges: boundary,
        boundary_loops,
        non_manifold_edges: nm_edges,
        faces_on_non_manifold_edges: nm_incidences,
        non_manifold_vertices: nm_vertices,
        components,
        components_vertex,
        repeated_index_faces: repeated,
        zero_area_faces: zero_area,
        degenerate_faces: repeated + zero_area,
        duplicate_faces,
        inconsistently_oriented_edges: inconsistent,
        orientation_consistent: inconsistent == 0,
        orientable,
        two_manifold,
        closed: boundary == 0,
        euler_characteristic: euler,
        genus,
    }
}

#[cfg(test)]
#[path = "topology_reference.rs"]
mod reference;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A random mesh for comparing two implementations: `kind` 0 is random faces over few
    /// vertices (fins, pinches, repeated indices and duplicates everywhere); 1 is a quad torus or
    /// strip with faces removed, flipped, duplicated, made degenerate and vertices identified
    /// (holes, orientation errors, Möbius-like twists, pinches, bow-ties); 2 is separate
    /// tetrahedra glued at random vertices. Coordinates come from a few values (−0.0 among them)
    /// half of the time, so the weld merges and exactly collinear faces occur.
    fn random_mesh(seed: u64, kind: u8, size: usize) -> Mesh {
        let mut s = seed;
        let mut next = |n: usize| {
            s = crate::sampling::mix64(s.wrapping_add(0x9e37_79b9_7f4a_7c15));
            (s % n.max(1) as u64) as usize
        };
        let mut faces: Vec<[u32; 3]> = Vec::new();
        let nv;
        match kind {
            0 => {
                nv = 1 + size % 24;
                for _ in 0..next(3 * size + 1) {
                    faces.push([next(nv) as u32, next(nv) as u32, next(nv) as u32]);
                }
            }
            1 => {
                let (n, m) = (2 + next(6), 2 + next(6));
                let wrap = next(2) == 1;
                // a twisted seam: Möbius strip or Klein bottle
                let twist = wrap && next(2) == 1;
                nv = n * m;
                let id = |i: usize, j: usize| {
                    let j = if twist && i == n { m - 1 - j % m } else { j };
                    ((i % n) * m + j % m) as u32
                };
                for i in 0..if wrap { n } else { n - 1 } {
                    for j in 0..m - 1 + next(2) {
                        faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                        faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                    }
                }
                for _ in 0..next(size / 4 + 1) {
                    let f = next(faces.len());
                    match next(6) {
                        0 => {
                            faces.swap_remove(f);
                        }
                        1 => faces[f].swap(0, 1),
                        2 => faces.push(faces[f]),
                        3 => faces.push([faces[f][1], faces[f][0], faces[f][2]]),
                        4 => faces[f][next(3)] = faces[f][next(3)],
                        _ => {
                            // identify two vertices
                            let (a, b) = (next(nv) as u32, next(nv) as u32);
                            for g in faces.iter_mut() {
                                g.iter_mut().filter(|v| **v == a).for_each(|v| *v = b);
                            }
                        }
                    }
                    if faces.is_empty() {
                        break;
                    }
                }
            }
            _ => {
                let pieces = 1 + next(5);
                nv = 4 * pieces;
                for p in 0..pieces as u32 {
                    let v = |k: u32| 4 * p + k;
                    faces.extend([[v(0), v(2), v(1)], [v(0), v(1), v(3)], [v(1), v(2), v(3)], [v(0), v(3), v(2)]]);
                }
                for _ in 0..next(pieces + 1) {
                    let (a, b) = (next(nv) as u32, next(nv) as u32);
                    for g in faces.iter_mut() {
                        g.iter_mut().filter(|v| **v == a).for_each(|v| *v = b);
                    }
                }
            }
        }
        let values = [-1.0, -0.0, 0.0, 1.0, 2.0];
        let grid = next(2) == 1;
        let positions = (0..nv)
            .map(|_| {
                [0; 3].map(|_| {
                    if grid {
                        values[next(values.len())]
                    } else {
                        (next(1 << 20) as f64 - 524288.0) / 1024.0
                    }
                })
            })
            .collect();
        Mesh::new(positions, faces)
    }

    /// The generator above reaches every case the figures distinguish.
    #[test]
    fn random_meshes_cover_every_case() {
        let mut seen = [0usize; 10];
        for seed in 0..3000u64 {
            let m = random_mesh(seed, (seed % 3) as u8, (seed as usize * 7) % 60);
            let t = analyze(&m, &TopologyOptions::default());
            for (k, hit) in [
                t.welded_vertices > 0,
                t.boundary_loops > 1,
                t.non_manifold_edges > 0,
                t.non_manifold_vertices > 0,
                !t.orientable,
                t.inconsistently_oriented_edges > 0 && t.orientable,
                t.duplicate_faces > 0,
                t.repeated_index_faces > 0,
                t.zero_area_faces > 0,
                t.components_vertex < t.components,
            ]
            .into_iter()
            .enumerate()
            {
                seen[k] += hit as usize;
            }
        }
        assert!(seen.iter().all(|&n| n >= 20), "{seen:?}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]
        /// Every figure, the weld and the prepared analysis equal the frozen implementation's.
        #[test]
        fn analysis_equals_the_frozen_implementation(seed in any::<u64>(), kind in 0u8..3, size in 0usize..60) {
            let m = random_mesh(seed, kind, size);
            prop_assert_eq!(analyze_indexed(&m), reference::analyze_indexed(&m));
            let (w, merged) = weld_exact(&m);
            let (rw, rmerged) = reference::weld_exact(&m);
            prop_assert_eq!(merged, rmerged);
            prop_assert_eq!(&w.faces, &rw.faces);
            let bits = |m: &Mesh| m.positions.iter().map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
            prop_assert_eq!(bits(&w), bits(&rw));
            let mut expected = reference::analyze_indexed(&rw);
            expected.vertices = m.positions.len();
            expected.welded_vertices = rmerged;
            prop_assert_eq!(analyze(&m, &TopologyOptions::default()), expected);
        }
    }

    /// `collinear` before its inline first stage: `robust::orient2d` on every plane.
    fn collinear_robust_only(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
        use robust::{orient2d, Coord};
        let p = |x: [f64; 3], i: usize, j: usize| Coord { x: x[i], y: x[j] };
        [(1, 2), (2, 0), (0, 1)]
            .iter()
            .all(|&(i, j)| orient2d(p(a, i, j), p(b, i, j), p(c, i, j)) == 0.0)
    }

    #[test]
    fn inline_first_stage_changes_no_collinearity_verdict() {
        let mut unit = crate::sampling::test_unit_stream(11);
        let mut next = || unit() - 0.5;
        let mut collinear_seen = 0;
        for i in 0..200_000 {
            let a = [next(), next(), next()];
            let d = [next(), next(), next()];
            let scale = [1.0, 1e-150, 1e-300, 1e150, 3.0][i % 5];
            let a = a.map(|x| x * scale);
            let b = [0, 1, 2].map(|k| a[k] + d[k] * scale);
            // exactly / nearly collinear: c on the line through a and b, optionally nudged,
            // or snapped to a coarse grid so that exact zeros and ties occur
            let t = [0.5, 2.0, -1.0, 0.25][i % 4];
            let mut c = [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]));
            match i % 7 {
                0 => c[i % 3] = c[i % 3].next_up(),
                1 => c = [next(), next(), next()].map(|x| x * scale),
                2 => {
                    let g = |x: f64| (x * 8.0).round() / 8.0;
                    let (a, b) = (a.map(g), b.map(g));
                    let c = [0, 1, 2].map(|k| g(a[k] + 2.0 * (b[k] - a[k])));
                    assert_eq!(collinear(a, b, c), collinear_robust_only(a, b, c), "{a:?} {b:?} {c:?}");
                    collinear_seen += collinear(a, b, c) as usize;
                    continue;
                }
                _ => {}
            }
            assert_eq!(collinear(a, b, c), collinear_robust_only(a, b, c), "{a:?} {b:?} {c:?}");
            collinear_seen += collinear(a, b, c) as usize;
        }
        assert!(collinear_seen > 1000, "{collinear_seen}");
    }

    /// The parity forest gives the verdicts and set counts of the two-node-per-face scheme it
    /// replaced (node 2f = f as is, 2f+1 = f flipped), on random constraint sequences, many
    /// of them contradictory.
    #[test]
    fn parity_forest_equals_two_node_scheme() {
        let mut s = 3u64;
        let mut next = |n: u64| {
            s = crate::sampling::mix64(s);
            s % n
        };
        let mut contradicted = 0;
        for round in 0..2000 {
            let n = 2 + next(40) as u32;
            let m = next(3 * n as u64) as usize;
            let (mut p, mut two) = (ParityDsu::new(n as usize), Dsu::new(2 * n as usize));
            let (mut ok_p, mut ok_two, mut merges_p) = (true, true, 0);
            for _ in 0..m {
                let (f, g, same_dir) = (next(n as u64) as u32, next(n as u64) as u32, next(2) == 1);
                if f == g {
                    continue;
                }
                match p.union(f, g, same_dir) {
                    Some(merged) => merges_p += merged as usize,
                    None => ok_p = false,
                }
                let (a0, a1) = (2 * f, 2 * f + 1);
                let (b_same, b_flip) = if same_dir { (2 * g + 1, 2 * g) } else { (2 * g, 2 * g + 1) };
                if two.find(a0) == two.find(b_flip) {
                    ok_two = false;
                }
                two.union(a0, b_same);
                two.union(a1, b_flip);
                assert_eq!(ok_p, ok_two, "round {round}");
            }
            contradicted += !ok_p as usize;
            if ok_p {
                // consistent: each component is two mirrored sets in the two-node scheme
                let sets = (0..2 * n).filter(|&x| two.find(x) == x).count();
                assert_eq!(2 * (n as usize - merges_p), sets, "round {round}");
            }
        }
        assert!(contradicted > 200 && contradicted < 1800, "{contradicted}");
    }
}
