//! Reference preprocessing of Nautilus (`Yuxuan-W/Nautilus` `data/data_utils.py::load_process_mesh`,
//! `quantization_bits=7`) and of Hunyuan BPT (`Tencent-Hunyuan/bpt` `model/data_utils.py`, the same
//! function with `block_first_order=True`), reproduced bit-for-bit (tokenizers.md §1.1, §4).
//!
//! Pipeline:
//! 1. work array `P = (z, x, y)`; subtract the AABB centre `0.5·(min + max)`;
//! 2. `P *= 2·0.95 / (longest side + 1e-6)` (the factor is computed first, the extent is that of the
//!    centred array);
//! 3. meshgpt `discretize` to 128 levels over `[-1, 1]` (round half to even);
//! 4. weld equal grid points (`np.unique`) and sort the vertices — Nautilus by (y, x, z), BPT by
//!    the 32-wide block `(y/32, x/32, z/32)` first and then (y, x, z) (original axes, most
//!    significant first);
//! 5. drop faces with a repeated index, rotate each face so its smallest index comes first
//!    (orientation kept), stable-sort the faces by their sorted index triple;
//! 6. drop unreferenced vertices.
//!
//! Collinear and duplicate faces are kept, as the reference keeps them. Output vertices are in
//! x, y, z order. The epsilon placement and the multiply/divide order of step 2 were checked
//! against every golden (synthetic and corpus); all orders we tried agree on the whole 1,500-mesh
//! corpus, so the choice is not observable there.

use crate::prep::{clean, normalize, quantize, CleanReport, PrepError, Prepared};
use crate::{sortkey, Mesh, QuantizedMesh};

/// Grid levels of both references (7 bits).
pub const NAUTILUS_LEVELS: u32 = 128;
/// Block edge of BPT's block-first vertex order, in grid units.
pub const BPT_ORDER_BLOCK: u32 = 32;
const SCALE_TARGET: f64 = 2.0 * 0.95;
const SCALE_EPS: f64 = 1e-6;

/// Which vertex sort a reference applies after welding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VertexOrder {
    /// Nautilus: ascending (y, x, z).
    Yxz,
    /// BPT `block_first_order`: ascending (y/32, x/32, z/32, y, x, z).
    BlockFirstYxz,
}

impl VertexOrder {
    /// [`VertexOrder::key`] packed into one integer for coordinates below 2^10 (5-bit blocks,
    /// 10-bit coordinates, most significant first): the same order, cheaper to compare.
    fn packed_key(self, q: [u32; 3]) -> u64 {
        let yxz = (q[1] as u64) << 20 | (q[0] as u64) << 10 | q[2] as u64;
        match self {
            VertexOrder::Yxz => yxz,
            VertexOrder::BlockFirstYxz => {
                let b = BPT_ORDER_BLOCK;
                ((q[1] / b) as u64) << 45 | ((q[0] / b) as u64) << 40 | ((q[2] / b) as u64) << 35 | yxz
            }
        }
    }

    fn key(self, q: [u32; 3]) -> [u32; 6] {
        match self {
            VertexOrder::Yxz => [0, 0, 0, q[1], q[0], q[2]],
            VertexOrder::BlockFirstYxz => {
                let b = BPT_ORDER_BLOCK;
                [q[1] / b, q[0] / b, q[2] / b, q[1], q[0], q[2]]
            }
        }
    }
}

/// Nautilus `load_process_mesh(quantization_bits=7)`. Contract: the result's vertices are unique
/// grid points in (y, x, z) order, every face has three distinct indices with the smallest first,
/// faces are stably sorted by their sorted triple, every vertex is referenced. Face indices of
/// `mesh` must be in range (loaders guarantee it). Errors: no faces, non-finite or coincident
/// positions, or no face left after welding.
pub fn nautilus_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    reference_prep(mesh, VertexOrder::Yxz)
}

/// BPT `load_process_mesh(quantization_bits=7, block_first_order=True)`: identical to
/// [`nautilus_reference`] except for the block-first vertex order ([`VertexOrder::BlockFirstYxz`]).
pub fn bpt_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    reference_prep(mesh, VertexOrder::BlockFirstYxz)
}

/// Steps 1–3 of the module docs: grid coordinates (x, y, z order) of every position.
pub fn quantize_positions(positions: &[[f64; 3]]) -> Result<Vec<[u32; 3]>, PrepError> {
    normalize::check_finite(positions)?;
    // (z, x, y) work order: the epsilon and per-axis min/max are axis-symmetric, but keeping the
    // reference's layout makes the op order easy to compare with the Python.
    let mut p: Vec<[f64; 3]> = positions.iter().map(|v| [v[2], v[0], v[1]]).collect();
    normalize::center_on_aabb(&mut p)?;
    normalize::scale_longest_side(&mut p, SCALE_TARGET, SCALE_EPS)?;
    Ok(p.iter()
        .map(|w| {
            let d = w.map(|c| quantize::discretize_half_even(c, -1.0, 1.0, NAUTILUS_LEVELS));
            [d[1], d[2], d[0]]
        })
        .collect())
}

fn reference_prep(mesh: &Mesh, order: VertexOrder) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    let vertices = quantize_positions(&mesh.positions)?;
    let q = QuantizedMesh { levels: NAUTILUS_LEVELS, vertices, faces: mesh.faces.clone() };
    let (ordered, clean) = order_mesh(&q, order);
    if ordered.faces.is_empty() {
        return Err(PrepError::AllFacesRemoved(format!("{} collapsed", clean.faces_repeated_index)));
    }
    Ok(Prepared { mesh: ordered, faces_input: mesh.faces.len(), clean })
}

/// Steps 4–6 of the module docs on an already quantised mesh: weld equal grid points, sort the
/// vertices by `order`, drop repeated-index faces, rotate (smallest index first), stable-sort faces
/// by sorted triple, drop unreferenced vertices. Idempotent: applied to its own output it returns
/// the same mesh. Face indices must be in range.
pub fn order_mesh(m: &QuantizedMesh, order: VertexOrder) -> (QuantizedMesh, CleanReport) {
    if sortkey::coords_below(&m.vertices, 10) {
        return order_mesh_by(m, |q| order.packed_key(q));
    }
    order_mesh_by(m, |q| order.key(q))
}

/// [`order_mesh`] with any vertex sort key: the same weld, face rotation, stable face sort and
/// compaction, for references of this family whose vertex sort differs (DeepMesh's 512-level
/// block key lives with its tokenizer). The key must be injective on grid points (any key that
/// ends with the full coordinate triple is), so equal points sort next to each other and welding
/// neighbours is welding equals.
pub fn order_mesh_by<K: Ord>(m: &QuantizedMesh, key: impl Fn([u32; 3]) -> K) -> (QuantizedMesh, CleanReport) {
    // Encoders order their input again (it may come from any protocol); on a mesh this function
    // made, or any mesh already in its order, every step below is the identity: check that in one
    // linear pass instead of sorting again.
    if is_ordered_by(m, &key) {
        return (m.clone(), CleanReport::default());
    }
    let mut report = CleanReport::default();
    // Weld and sort in one pass: sorting by the full key puts equal grid points next to each
    // other, and the welded list is in sorted order either way (as `np.unique` + `lexsort`).
    // Keys computed once per vertex, not per comparison; (key, index) pairs are distinct, so the
    // order is the one sorting indices by that pair gives.
    let mut perm: Vec<(K, u32)> = m.vertices.iter().enumerate().map(|(i, &q)| (key(q), i as u32)).collect();
    perm.sort_unstable();
    let mut rank = vec![0u32; perm.len()];
    let mut vertices: Vec<[u32; 3]> = Vec::with_capacity(perm.len());
    for &(_, old) in &perm {
        let q = m.vertices[old as usize];
        if vertices.last() != Some(&q) {
            vertices.push(q);
        }
        rank[old as usize] = vertices.len() as u32 - 1;
    }
    report.vertices_merged = m.vertices.len() - vertices.len();
    let mut faces: Vec<[u32; 3]> = m.faces.iter().map(|f| f.map(|i| rank[i as usize])).collect();

    let before = faces.len();
    faces.retain(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
    report.faces_repeated_index = before - faces.len();
    for f in &mut faces {
        let m = (0..3).min_by_key(|&k| f[k]).unwrap_or(0);
        f.rotate_left(m);
    }
    // Stable sort by sorted triple: ties broken by the original position, keys computed once and
    // packed (triple, position) into one u128.
    let mut keyed: Vec<u128> = faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut k = *f;
            k.sort_unstable();
            sortkey::pack4(k[0], k[1], k[2], i as u32)
        })
        .collect();
    keyed.sort_unstable();
    let faces: Vec<[u32; 3]> = keyed.iter().map(|&k| faces[sortkey::field4(k, 3) as usize]).collect();

    let mut out = QuantizedMesh { levels: m.levels, vertices, faces };
    report.vertices_unreferenced = clean::drop_unreferenced_vertices(&mut out);
    (out, report)
}

/// Whether [`order_mesh_by`] would return `m` unchanged: vertices strictly ascending by `key` (so
/// sorted, and distinct, as the key is injective: nothing to weld), every face with three distinct
/// indices and its smallest first, sorted index triples non-decreasing in face order (the stable
/// sort keeps that order), every vertex referenced.
fn is_ordered_by<K: Ord>(m: &QuantizedMesh, key: &impl Fn([u32; 3]) -> K) -> bool {
    let n = m.vertices.len();
    if !m.vertices.windows(2).all(|w| key(w[0]) < key(w[1])) {
        return false;
    }
    let mut used = vec![false; n];
    let mut prev = [0u32; 3];
    for f in &m.faces {
        let [a, b, c] = *f;
        if a >= b || a >= c || b == c || b as usize >= n || c as usize >= n {
            return false;
        }
        let sorted = if b < c { [a, b, c] } else { [a, c, b] };
        if sorted < prev {
            return false;
        }
        prev = sorted;
        for i in [a, b, c] {
            used[i as usize] = true;
        }
    }
    used.iter().all(|&u| u)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Mesh {
        let mut p = Vec::new();
        for x in [-0.5, 0.5] {
            for y in [-0.5, 0.5] {
                for z in [-0.5, 0.5] {
                    p.push([x, y, z]);
                }
            }
        }
        let f = [[2, 4, 1], [5, 2, 1], [1, 4, 3], [3, 5, 1], [2, 8, 4], [6, 2, 5], [6, 8, 2], [4, 8, 3], [7, 5, 3], [3, 8, 7], [7, 6, 5], [8, 6, 7]];
        Mesh::new(p, f.iter().map(|t| t.map(|i: u32| i - 1)).collect())
    }

    #[test]
    fn cube_matches_golden_processed_mesh() {
        let p = nautilus_reference(&cube()).unwrap();
        assert_eq!(p.mesh.vertices[..3], [[3, 3, 3], [3, 3, 124], [124, 3, 3]]);
        assert_eq!(p.mesh.faces[..3], [[0, 2, 1], [0, 1, 5], [0, 4, 2]]);
        assert_eq!(p.mesh.faces.len(), 12);
    }

    #[test]
    fn order_is_idempotent_and_drops_collapsed() {
        let m = QuantizedMesh {
            levels: 128,
            vertices: vec![[5, 40, 1], [5, 40, 1], [64, 0, 3], [1, 1, 100], [9, 9, 9]],
            faces: vec![[3, 2, 0], [0, 1, 2], [2, 3, 1], [3, 0, 2]],
        };
        for order in [VertexOrder::Yxz, VertexOrder::BlockFirstYxz] {
            let (a, r) = order_mesh(&m, order);
            assert_eq!(r.vertices_merged, 1);
            assert_eq!(r.faces_repeated_index, 1);
            assert_eq!(r.vertices_unreferenced, 1);
            assert_eq!(a.faces.len(), 3);
            assert!(a.faces.iter().all(|f| f[0] < f[1] && f[0] < f[2]));
            let (b, _) = order_mesh(&a, order);
            assert_eq!(a, b);
        }
    }

    #[test]
    fn nearly_ordered_meshes_are_still_ordered() {
        // In (y, x, z) order with smallest-first faces, each breaking one condition of the
        // already-ordered check: an unreferenced vertex, faces out of order, a face not rotated.
        let v = vec![[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [9, 9, 9]];
        let unreferenced = QuantizedMesh { levels: 128, vertices: v.clone(), faces: vec![[0, 1, 2], [1, 3, 2]] };
        assert_eq!(order_mesh(&unreferenced, VertexOrder::Yxz).0.vertices.len(), 4);
        let swapped = QuantizedMesh { levels: 128, vertices: v[..4].to_vec(), faces: vec![[1, 3, 2], [0, 1, 2]] };
        assert_eq!(order_mesh(&swapped, VertexOrder::Yxz).0.faces, vec![[0, 1, 2], [1, 3, 2]]);
        let unrotated = QuantizedMesh { levels: 128, vertices: v[..4].to_vec(), faces: vec![[1, 2, 0], [1, 3, 2]] };
        assert_eq!(order_mesh(&unrotated, VertexOrder::Yxz).0.faces, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn block_first_differs_from_yxz() {
        let m = QuantizedMesh { levels: 128, vertices: vec![[40, 1, 0], [0, 2, 0], [1, 1, 1]], faces: vec![[0, 1, 2]] };
        assert_eq!(order_mesh(&m, VertexOrder::Yxz).0.vertices, vec![[1, 1, 1], [40, 1, 0], [0, 2, 0]]);
        assert_eq!(order_mesh(&m, VertexOrder::BlockFirstYxz).0.vertices, vec![[1, 1, 1], [0, 2, 0], [40, 1, 0]]);
    }
}
