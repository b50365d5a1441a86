//! The topology analysis as it was before the rewrite of issue 14's last round (commit 3be341d,
//! verified against PyMeshLab on the harness fixtures and on the corpus), frozen here so that the
//! property tests can compare the current code with it on random meshes. Test-only.

use mesh::Mesh;

// The two disjoint-set forests are the live ones: this round did not change them.
use super::{collinear, Dsu, ParityDsu, Topology};

/// [`weld_exact`] borrowing the input when nothing merges (no copy).
pub(super) fn weld_exact(mesh: &Mesh) -> (Mesh, usize) {
    let n = mesh.positions.len();
    let key = |i: usize| mesh.positions[i].map(|c| (c + 0.0).to_bits());
    // open addressing, power-of-two table at most half full; slots hold vertex index + 1
    let cap = (2 * n).next_power_of_two().max(16);
    let mut slots = vec![0u32; cap];
    let mut rep = vec![0u32; n];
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
                break;
            }
            s = (s + 1) & (cap - 1);
        }
    }
    let mut new_id = vec![u32::MAX; n];
    let mut positions = Vec::with_capacity(n);
    for i in 0..n {
        if rep[i] as usize == i {
            new_id[i] = positions.len() as u32;
            positions.push(mesh.positions[i]);
        }
    }
    let merged = n - positions.len();
    if merged == 0 {
        return (mesh.clone(), 0);
    }
    let faces = mesh
        .faces
        .iter()
        .map(|f| f.map(|v| new_id[rep[v as usize] as usize]))
        .collect();
    (Mesh { positions, faces }, merged)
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

/// Edge incidences grouped by undirected edge: `lo` bucket offsets + incidences sorted by `hi`.
struct EdgeTable {
    start: Vec<u32>,
    inc: Vec<Incidence>,
}

impl EdgeTable {
    fn new(nv: usize, faces: &[[u32; 3]]) -> EdgeTable {
        // face, local edge and the forward bit share 32 bits; corner ids (3·face + k) fit in u32
        assert!(faces.len() < MAX_FACES, "too many faces for the edge table");
        let mut start = vec![0u32; nv + 1];
        for f in faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                start[a.min(b) as usize + 1] += 1;
            }
        }
        for i in 0..nv {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut inc = vec![Incidence(0); faces.len() * 3];
        for (fi, f) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let lo = a.min(b) as usize;
                inc[fill[lo] as usize] = Incidence::new(a.max(b), fi as u32, k as u32, a < b);
                fill[lo] += 1;
            }
        }
        for v in 0..nv {
            let s = &mut inc[start[v] as usize..start[v + 1] as usize];
            if s.len() > 1 {
                // (hi, face) order makes the table independent of how the buckets were filled.
                s.sort_unstable_by_key(|x| x.0);
            }
        }
        EdgeTable { start, inc }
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

/// Computes every figure of [`Topology`] on `mesh` exactly as indexed (no weld, no drop).
/// Indices must be in range (`Mesh::validate`); out-of-range indices panic.
pub(super) fn analyze_indexed(mesh: &Mesh) -> Topology {
    let nv = mesh.positions.len();
    let faces = &mesh.faces;
    let nf = faces.len();
    let table = EdgeTable::new(nv, faces);

    // Set counts are element counts minus successful unions.
    // Faces joined across two-face edges, with the parity that orientability needs: one forest
    // gives both (non-manifold edges join their faces afterwards, parity no longer needed).
    let mut face_dsu = ParityDsu::new(nf);
    let mut face_merges = 0;
    let mut nm_links: Vec<(u32, u32)> = Vec::new();
    // vertices joined along every edge: the faces' vertex connectivity
    let mut vertex_dsu = Dsu::new(nv);
    let mut vertex_merges = 0;
    let mut boundary_dsu = Dsu::new(nv);
    let (mut boundary_vertices, mut boundary_merges) = (0, 0);
    let mut on_boundary = vec![false; nv];
    let mut on_nm_edge = vec![false; nv];
    // non-orientable as soon as an edge asks for a parity its faces' set already contradicts
    let mut orientable = true;
    // fans: corners (3·face + local) of one vertex joined across its two-face edges; a set holds
    // corners of one vertex, so its fans are its corners minus the merges there
    let mut corner_dsu = Dsu::new(3 * nf);
    let mut corner_merges = vec![0u32; nv];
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
        vertex_merges += vertex_dsu.union(lo, hi) as usize;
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
                let ((f_lo, f_hi), (g_lo, g_hi)) = (inc[0].corners(), inc[1].corners());
                corner_merges[lo as usize] += corner_dsu.union(f_lo, g_lo) as u32;
                corner_merges[hi as usize] += corner_dsu.union(f_hi, g_hi) as u32;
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
    let mut corners = vec![0u32; nv];
    for f in faces {
        for &v in f {
            corners[v as usize] += 1;
        }
    }
    let referenced = corners.iter().filter(|&&c| c > 0).count();
    let nm_vertices = (0..nv)
        .filter(|&v| corners[v] - corner_merges[v] > 1 && !on_nm_edge[v])
        .count();

    for &(f, g) in &nm_links {
        face_merges += face_dsu.join(f, g) as usize;
    }
    let components = nf - face_merges;
    let components_vertex = referenced - vertex_merges;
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
