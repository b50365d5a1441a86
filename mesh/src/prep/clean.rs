//! Cleanup steps on quantised meshes. Each keeps the relative order of what it keeps, so that the
//! reference orderings built on top stay reproducible.

use crate::fasthash::{FastMap as HashMap, FastSet as HashSet};

use serde::{Deserialize, Serialize};

use crate::QuantizedMesh;

/// What the cleanup steps removed (all counts; zero when a step did not run).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CleanReport {
    pub vertices_merged: usize,
    pub faces_repeated_index: usize,
    pub faces_zero_area: usize,
    pub faces_duplicate: usize,
    pub vertices_unreferenced: usize,
}

/// Merges vertices with equal grid coordinates; the first occurrence keeps its place.
/// Returns the number of vertices merged away.
pub fn merge_equal_vertices(m: &mut QuantizedMesh) -> usize {
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity_and_hasher(m.vertices.len(), Default::default());
    let mut remap = Vec::with_capacity(m.vertices.len());
    let mut kept = Vec::with_capacity(m.vertices.len());
    for v in &m.vertices {
        let id = *first.entry(*v).or_insert_with(|| {
            kept.push(*v);
            (kept.len() - 1) as u32
        });
        remap.push(id);
    }
    let merged = m.vertices.len() - kept.len();
    m.vertices = kept;
    for f in &mut m.faces {
        *f = f.map(|i| remap[i as usize]);
    }
    merged
}

/// Drops faces that use one vertex index twice (after welding these are the collapsed faces).
pub fn drop_repeated_index_faces(m: &mut QuantizedMesh) -> usize {
    let before = m.faces.len();
    m.faces.retain(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
    before - m.faces.len()
}

/// Drops faces whose three grid points are collinear (zero area, exact integer test). Faces with a
/// repeated index are zero-area too and are dropped here as well.
pub fn drop_zero_area_faces(m: &mut QuantizedMesh) -> usize {
    let before = m.faces.len();
    let verts = &m.vertices;
    m.faces.retain(|f| {
        let [a, b, c] = f.map(|i| verts[i as usize].map(|x| x as i64));
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let x = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        x != [0, 0, 0]
    });
    before - m.faces.len()
}

/// Drops faces whose vertex *set* was seen before (any orientation); the first one is kept.
pub fn drop_duplicate_faces(m: &mut QuantizedMesh) -> usize {
    let before = m.faces.len();
    let mut seen: HashSet<[u32; 3]> = HashSet::with_capacity_and_hasher(m.faces.len(), Default::default());
    m.faces.retain(|f| {
        let mut k = *f;
        k.sort_unstable();
        seen.insert(k)
    });
    before - m.faces.len()
}

/// Removes vertices no face references; the survivors keep their relative order.
pub fn drop_unreferenced_vertices(m: &mut QuantizedMesh) -> usize {
    let mut used = vec![false; m.vertices.len()];
    for f in &m.faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let mut remap = vec![u32::MAX; m.vertices.len()];
    let mut kept = Vec::with_capacity(m.vertices.len());
    for (i, v) in m.vertices.iter().enumerate() {
        if used[i] {
            remap[i] = kept.len() as u32;
            kept.push(*v);
        }
    }
    let removed = m.vertices.len() - kept.len();
    m.vertices = kept;
    for f in &mut m.faces {
        *f = f.map(|i| remap[i as usize]);
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn qm(v: &[[u32; 3]], f: &[[u32; 3]]) -> QuantizedMesh {
        QuantizedMesh { levels: 128, vertices: v.to_vec(), faces: f.to_vec() }
    }

    #[test]
    fn merge_then_drop_collapsed() {
        let mut m = qm(&[[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 1, 0]], &[[0, 1, 3], [2, 1, 0], [1, 2, 3]]);
        assert_eq!(merge_equal_vertices(&mut m), 1);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 1, 0], [1, 0, 2]]);
        assert_eq!(drop_repeated_index_faces(&mut m), 1);
        assert_eq!(drop_duplicate_faces(&mut m), 1);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
    }

    #[test]
    fn zero_area_and_unreferenced() {
        let mut m = qm(&[[0, 0, 0], [1, 1, 1], [2, 2, 2], [0, 1, 0], [9, 9, 9]], &[[0, 1, 2], [0, 1, 3]]);
        assert_eq!(drop_zero_area_faces(&mut m), 1);
        assert_eq!(drop_unreferenced_vertices(&mut m), 2);
        assert_eq!(m.vertices, vec![[0, 0, 0], [1, 1, 1], [0, 1, 0]]);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
    }
}
