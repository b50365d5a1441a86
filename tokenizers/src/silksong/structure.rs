//! Mesh Silksong's mesh processing (`silkutils/meshdata/mesh_structure.py::Mesh.__init__`) on a
//! 128-level grid mesh: merge equal grid points (the list keeps them, flagged), drop faces with a
//! repeated index or collinear points, drop duplicate faces (any orientation, first kept),
//! non-manifold splitting ([`super::nonmanifold`]), half-edges and twins, orientation repair
//! (`check_flip`), the stable face sort by centre (y, z, x), components by twin BFS, and the
//! component mask (fewer than 3 faces dropped). Exceptions of the reference are `Err(reason)`.

use std::collections::hash_map::Entry;

use super::nonmanifold::NmState;
use super::pyorder::set_order_ints;

/// Minimum faces of a component to be encoded (`min_CC_face`).
pub const MIN_CC_FACE: usize = 3;

/// One half-edge: `s → e` in face `t`, `n`/`p` within the face, `o` the twin.
#[derive(Clone, Copy, Debug)]
pub struct HalfEdge {
    pub s: u32,
    pub e: u32,
    pub t: usize,
    pub n: usize,
    pub p: usize,
    pub o: Option<usize>,
}

/// The processed mesh the encoder walks.
#[derive(Clone, Debug, Default)]
pub struct Processed {
    /// Every vertex (merged duplicates stay, copies appended), grid x, y, z.
    pub coords: Vec<[u32; 3]>,
    pub repeat_mask: Vec<bool>,
    /// `CC_id` of every vertex (None for unused ones).
    pub cc_id: Vec<Option<usize>>,
    /// Half-edge `3·f + j` belongs to face `f` (face creation order).
    pub he: Vec<HalfEdge>,
    /// Faces in the order the encoder sees them: by component, then centre (y, z, x).
    pub face_order: Vec<usize>,
    /// Component (0-based) of every face, by creation index.
    pub face_cc: Vec<usize>,
    /// Per component: its half-edges in (sorted face, j) order.
    pub cc_half_edges: Vec<Vec<usize>>,
    /// Per component: its faces in sorted order.
    pub cc_faces: Vec<Vec<usize>>,
    pub cc_valid: Vec<bool>,
    /// The triangles after NM processing and orientation repair, by creation index.
    pub triangles: Vec<[u32; 3]>,
    /// The triangles as the faces were created (after NM processing, before orientation repair):
    /// the reference's `Facet.vertices`, which its golden `processed_mesh.faces` lists.
    pub created: Vec<[u32; 3]>,
    pub meta: Meta,
}

/// The reference's `MetaData` counters (golden `meta`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Meta {
    pub vert_num: usize,
    pub face_num: usize,
    pub merge_repeat_verts_num: usize,
    pub replace_facevert_num: usize,
    pub degraded_face_num: usize,
    pub move_repeat_face_num: usize,
    pub flipped_face_cnt: usize,
    pub non_manifold_new_gen: usize,
    pub non_manifold_vert_cnt: usize,
    pub cc_invalid_verts: usize,
    pub cc_invalid_faces: usize,
    pub max_edge_num: usize,
    pub vert_num_p: usize,
    pub face_num_p: usize,
    pub cc_num: usize,
    pub cc_num_valid: usize,
}

fn collinear(a: [u32; 3], b: [u32; 3], c: [u32; 3]) -> bool {
    // The reference drops area < 1e-5 on bin centres; any non-collinear triangle on the 128 grid
    // has area ≥ 1.2e-4 there, so this is exactly the integer collinearity test.
    let d = |p: [u32; 3], q: [u32; 3]| [0, 1, 2].map(|k| i64::from(q[k]) - i64::from(p[k]));
    let (u, v) = (d(a, b), d(a, c));
    let x = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    x == [0, 0, 0]
}

/// Runs `Mesh.__init__` on grid vertices (x, y, z in 0..128) and faces.
pub fn process(vertices: &[[u32; 3]], faces: &[[u32; 3]]) -> Result<Processed, String> {
    let nv = vertices.len();
    // [step 1] merge equal grid points onto the first occurrence; the list keeps them.
    // Sized up front: regrowing the tables was a visible share of the pass.
    let mut first_of: mesh::fasthash::FastMap<[u32; 3], u32> = mesh::fasthash::map_with_capacity(nv);
    let mut repeat_map: Vec<Option<u32>> = vec![None; nv];
    let mut repeat_mask = vec![false; nv];
    for (i, v) in vertices.iter().enumerate() {
        // One lookup per vertex (the entry), not a lookup and then an insert.
        match first_of.entry(*v) {
            Entry::Occupied(first) => {
                repeat_map[i] = Some(*first.get());
                repeat_mask[i] = true;
            }
            Entry::Vacant(slot) => {
                slot.insert(i as u32);
            }
        }
    }
    let merge_repeat = repeat_mask.iter().filter(|&&r| r).count();
    let mut num_vertices_p = nv - merge_repeat;
    // [step 2] remap, drop repeated-index and collinear faces, then duplicates.
    let mut replaced = 0usize;
    let mut degraded = 0usize;
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(faces.len());
    for f in faces {
        let g = f.map(|x| repeat_map[x as usize].unwrap_or(x));
        if g != *f {
            replaced += 1;
        }
        if g[0] == g[1] || g[1] == g[2] || g[0] == g[2] {
            degraded += 1;
            continue;
        }
        if collinear(
            vertices[g[0] as usize],
            vertices[g[1] as usize],
            vertices[g[2] as usize],
        ) {
            degraded += 1;
            continue;
        }
        kept.push(g);
    }
    let mut seen = mesh::fasthash::set_with_capacity(kept.len());
    let before = kept.len();
    kept.retain(|f| {
        let mut s = *f;
        s.sort_unstable();
        seen.insert(s)
    });
    let move_repeat = before - kept.len();
    let mut triangles = kept;
    // [step 3] non-manifold processing.
    let mut nm = NmState::new(vertices.to_vec());
    nm.run(&mut triangles)?;
    num_vertices_p += nm.non_manifold_born_vert_num;
    let mut coords = nm.coords.clone();
    repeat_mask.resize(coords.len(), false);
    // Colour vertices by the root of their faces' group (quirk: a root 0 counts as unset).
    let nverts = coords.len();
    let mut cc_of_triangle: Vec<Option<usize>> = vec![None; nverts];
    for (fi, t) in triangles.iter().enumerate() {
        let root = nm.uf.find(nm.triangle_cc[fi] as usize);
        for &x in t {
            match cc_of_triangle[x as usize] {
                None | Some(0) => cc_of_triangle[x as usize] = Some(root),
                Some(c) => {
                    if nm.uf.find(c) != root {
                        return Err("face-vert cc wrong".into());
                    }
                }
            }
        }
    }
    let parents = nm.uf.parent.len();
    let roots: Vec<u32> = (0..parents).map(|i| nm.uf.find(i) as u32).collect();
    let unique_roots = set_order_ints(roots);
    // 1-based place of each root in that order (roots are group ids below `parents`).
    let mut place = vec![usize::MAX; parents];
    for (k, &r) in unique_roots.iter().enumerate() {
        place[r as usize] = k + 1;
    }
    let reindex: Vec<Option<usize>> = cc_of_triangle
        .iter()
        .map(|c| c.map(|c| place[c]))
        .collect();
    // [step 4] half-edges and twins.
    let nf = triangles.len();
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); unique_roots.len()];
    let mut he: Vec<HalfEdge> = Vec::with_capacity(3 * nf);
    let mut pending: mesh::fasthash::FastMap<(u32, u32), Option<usize>> =
        mesh::fasthash::map_with_capacity(3 * nf / 2 + 1);
    for (i, t) in triangles.iter().enumerate() {
        let g = reindex[t[0] as usize].expect("coloured vertex");
        groups[g - 1].push(i);
        for j in 0..3 {
            if reindex[t[j] as usize] != Some(g) {
                return Err("face mark cc wrong".into());
            }
            let (s, e) = (t[(j + 1) % 3], t[(j + 2) % 3]);
            let id = 3 * i + j;
            he.push(HalfEdge {
                s,
                e,
                t: i,
                n: 3 * i + (j + 1) % 3,
                p: 3 * i + (j + 2) % 3,
                o: None,
            });
            let key = if s < e { (s, e) } else { (e, s) };
            // One lookup per half-edge (the entry), not a lookup and then an insert.
            match pending.entry(key) {
                Entry::Occupied(mut paired) => match *paired.get() {
                    None => {
                        return Err("[E] if nonmainfold pre process: True, meet non-manifold".into())
                    }
                    Some(other) => {
                        he[id].o = Some(other);
                        he[other].o = Some(id);
                        paired.insert(None);
                    }
                },
                Entry::Vacant(slot) => {
                    slot.insert(Some(id));
                }
            }
        }
    }
    // [step 5] orientation repair per group, flood through twins (FIFO).
    let mut fixed = vec![false; nf];
    let mut flipped_list: Vec<usize> = Vec::new();
    let mut not_success = 0usize;
    for group in &groups {
        for &i in group {
            if fixed[i] {
                continue;
            }
            fixed[i] = true;
            let mut queue: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
            let (flip, next, ok) = check_flip(i, &mut he, &fixed)?;
            if flip {
                flipped_list.push(i);
            }
            if !ok {
                not_success += 1;
            }
            queue.extend(next.faces());
            while let Some(f) = queue.pop_front() {
                if fixed[f] {
                    continue;
                }
                fixed[f] = true;
                let (flip, next, ok) = check_flip(f, &mut he, &fixed)?;
                if flip {
                    flipped_list.push(f);
                }
                queue.extend(next.faces());
                if !ok {
                    not_success += 1;
                }
            }
        }
    }
    if not_success != 0 {
        return Err(format!(
            "mobius cycle topology: {not_success} faces flip fixing wrong"
        ));
    }
    {
        let mut s = flipped_list.clone();
        s.sort_unstable();
        s.dedup();
        if s.len() != flipped_list.len() {
            return Err("[E] flip face repeat!".into());
        }
    }
    let created = triangles.clone();
    for &f in &flipped_list {
        let [a, b, c] = triangles[f];
        triangles[f] = [a, c, b];
    }
    // Face order: stable sort by centre (y, z, x); the centre sums compare like the /3.0 floats.
    let centre = |f: usize| {
        let t = &vertices_of(&coords, &triangles[f]);
        let s = |k: usize| t[0][k] + t[1][k] + t[2][k];
        (s(1), s(2), s(0))
    };
    // The centre uses `f.vertices`, which is the triangle before the flip: same vertex set.
    let mut order: Vec<usize> = (0..nf).collect();
    order.sort_by_cached_key(|&f| centre(f));
    // [step 6] components by BFS over twins in sorted order.
    let mut ic: Vec<Option<usize>> = vec![None; nf];
    let mut ncc = 0usize;
    for &f0 in &order {
        if ic[f0].is_some() {
            continue;
        }
        ncc += 1;
        let mut queue = std::collections::VecDeque::from([f0]);
        while let Some(f) = queue.pop_front() {
            if ic[f].is_some() {
                continue;
            }
            ic[f] = Some(ncc);
            for j in 0..3 {
                if let Some(o) = he[3 * f + j].o {
                    if ic[he[o].t].is_none() {
                        queue.push_back(he[o].t);
                    }
                }
            }
        }
    }
    // [step 7] classify half-edges; a vertex shared by two components is a failure there.
    let mut cc_id: Vec<Option<usize>> = vec![None; nverts];
    let mut cc_half_edges: Vec<Vec<usize>> = vec![Vec::new(); ncc];
    let mut cc_faces: Vec<Vec<usize>> = vec![Vec::new(); ncc];
    let mut face_cc = vec![0usize; nf];
    for &f in &order {
        let comp = ic[f].unwrap() - 1;
        face_cc[f] = comp;
        cc_faces[comp].push(f);
        for j in 0..3 {
            let h = he[3 * f + j];
            for x in [h.s, h.e] {
                match cc_id[x as usize] {
                    Some(c) if c != comp => return Err("pre process non-manifold wrong".into()),
                    _ => cc_id[x as usize] = Some(comp),
                }
            }
            cc_half_edges[comp].push(3 * f + j);
        }
    }
    let mut face_order = order.clone();
    face_order.sort_by_key(|&f| face_cc[f]);
    // [step 8] component mask.
    let mut cc_valid = Vec::with_capacity(ncc);
    let mut invalid_faces = 0usize;
    let mut invalid_verts: Vec<u32> = Vec::new();
    for faces in &cc_faces {
        if faces.len() < MIN_CC_FACE {
            cc_valid.push(false);
            invalid_faces += faces.len();
            for &f in faces {
                invalid_verts.extend(triangles_before_flip(&triangles, &flipped_list, f));
            }
        } else {
            cc_valid.push(true);
        }
    }
    invalid_verts.sort_unstable();
    invalid_verts.dedup();
    let meta = Meta {
        vert_num: nverts,
        face_num: faces.len(),
        merge_repeat_verts_num: merge_repeat,
        replace_facevert_num: replaced,
        degraded_face_num: degraded,
        move_repeat_face_num: move_repeat,
        flipped_face_cnt: flipped_list.len(),
        non_manifold_new_gen: nm.non_manifold_born_vert_num,
        non_manifold_vert_cnt: nm.non_manifold_vertex_cnt,
        cc_invalid_verts: invalid_verts.len(),
        cc_invalid_faces: invalid_faces,
        max_edge_num: nm.max_edge_num,
        vert_num_p: num_vertices_p - invalid_verts.len(),
        face_num_p: nf - invalid_faces,
        cc_num: ncc,
        cc_num_valid: cc_valid.iter().filter(|&&v| v).count(),
    };
    coords.truncate(nverts);
    Ok(Processed {
        coords,
        repeat_mask,
        cc_id,
        he,
        face_order,
        face_cc,
        cc_half_edges,
        cc_faces,
        cc_valid,
        triangles,
        created,
        meta,
    })
}

fn vertices_of(coords: &[[u32; 3]], t: &[u32; 3]) -> [[u32; 3]; 3] {
    t.map(|x| coords[x as usize])
}

/// `f.vertices` of a face: its triangle as created (before an orientation flip).
fn triangles_before_flip(triangles: &[[u32; 3]], flipped: &[usize], f: usize) -> [u32; 3] {
    let [a, b, c] = triangles[f];
    if flipped.contains(&f) {
        [a, c, b]
    } else {
        [a, b, c]
    }
}

/// The unfixed twin faces [`check_flip`] finds, in edge order: at most one per edge, so a
/// fixed array (a `Vec` per face was an allocation per face of the flood).
#[derive(Clone, Copy, Default)]
struct Unfixed {
    face: [usize; 3],
    n: usize,
}

impl Unfixed {
    fn faces(self) -> impl Iterator<Item = usize> {
        self.face.into_iter().take(self.n)
    }
}

/// `check_flip(f)`: (flipped?, unfixed twin faces, success?). Flipping swaps start/end and
/// next/prev of the face's half-edges.
fn check_flip(
    f: usize,
    he: &mut [HalfEdge],
    fixed: &[bool],
) -> Result<(bool, Unfixed, bool), String> {
    let mut right = [false; 3];
    let mut fix = [false; 3];
    let mut next = Unfixed::default();
    for j in 0..3 {
        let h = he[3 * f + j];
        match h.o {
            None => {
                right[j] = true;
                fix[j] = false;
            }
            Some(o) => {
                let ot = he[o].t;
                fix[j] = fixed[ot];
                if !fixed[ot] {
                    next.face[next.n] = ot;
                    next.n += 1;
                }
                right[j] = !(h.s == he[o].s && h.e == he[o].e);
            }
        }
    }
    let n_right = right.iter().filter(|&&r| r).count();
    if n_right == 3 {
        return Ok((false, next, true));
    }
    let flip = |he: &mut [HalfEdge]| {
        for j in 0..3 {
            let h = &mut he[3 * f + j];
            std::mem::swap(&mut h.s, &mut h.e);
            std::mem::swap(&mut h.n, &mut h.p);
        }
    };
    if fix.iter().all(|&x| !x) {
        if n_right < 2 {
            flip(he);
            return Ok((true, next, true));
        }
        return Ok((false, next, true));
    }
    let mut flag_flip = false;
    let mut flag_notflip = false;
    for j in 0..3 {
        if fix[j] {
            if right[j] {
                flag_notflip = true;
            } else {
                flag_flip = true;
            }
        }
    }
    if flag_flip && flag_notflip {
        return Ok((false, next, false));
    }
    if flag_flip {
        flip(he);
        Ok((true, next, true))
    } else if flag_notflip {
        Ok((false, next, true))
    } else {
        Err("[E] face flip wrong 2".into())
    }
}
