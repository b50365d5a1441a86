//! Reference preprocessing of AMT (MeshAnythingV2 `Adjacent Mesh Tokenization`, tokenizers.md §2.1),
//! bit-exact with trimesh 4.2.3 / numpy 1.26 semantics:
//!
//! 1. `trimesh.load(path)` with `process=True`: vertices whose positions agree after rounding
//!    `v·10⁸` to an integer are merged (first occurrence kept, unreferenced vertices dropped);
//!    see [`trimesh_merge_vertices`];
//! 2. centre on the AABB centre `(min + max) / 2`, divide by the longest side, clip to `[-0.5, 0.5]`;
//! 3. quantise `clip(round_half_even((v + 0.5)·128 − 0.5), 0, 127)` ([`amt_quantize`]);
//! 4. weld equal grid points, drop faces with a repeated index or three collinear grid points
//!    (trimesh `nondegenerate_faces`; on an integer grid its height test is exactly collinearity),
//!    drop duplicate faces in any orientation, drop unreferenced vertices;
//! 5. sort vertices by (z, y, x) ascending, remap, sort each face's three indices ascending (the
//!    orientation is discarded, as in the reference), sort faces lexicographically.
//!
//! The result depends only on the *set* of surviving faces, so the cleanup order of step 4 cannot
//! change it.

use crate::fasthash::FastMap as HashMap;

use crate::prep::quantize::amt_quantize;
use crate::prep::{clean, normalize, CleanReport, PrepError, Prepared};
use crate::{sortkey, Mesh, QuantizedMesh};

/// Grid levels of AMT (`n_discrete_size`).
pub const AMT_LEVELS: u32 = 128;

/// trimesh's `merge_vertices` as run by `trimesh.load(..., process=True)`: the key of a vertex is
/// `round_half_even(c · 10⁸)` per coordinate (trimesh `tol.merge = 1e-8`); among the *referenced*
/// vertices the first one with a key keeps its place and position, later ones map onto it.
/// Unreferenced vertices are dropped. Returns the merged mesh and how many vertices were merged
/// away (unreferenced ones not counted). Face order and corner order are untouched.
pub fn trimesh_merge_vertices(mesh: &Mesh) -> (Mesh, usize) {
    let mut referenced = vec![false; mesh.positions.len()];
    for f in &mesh.faces {
        for &i in f {
            referenced[i as usize] = true;
        }
    }
    let scale = 100_000_000.0f64; // 10**8 as numpy computes it (an exact integer times the f64)
    let mut first: HashMap<[i64; 3], u32> = HashMap::with_capacity_and_hasher(mesh.positions.len(), Default::default());
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::with_capacity(mesh.positions.len());
    for (i, p) in mesh.positions.iter().enumerate() {
        if !referenced[i] {
            continue;
        }
        let key = p.map(|c| (c * scale).round_ties_even() as i64);
        let id = *first.entry(key).or_insert_with(|| {
            positions.push(*p);
            (positions.len() - 1) as u32
        });
        remap[i] = id;
    }
    let merged = referenced.iter().filter(|&&r| r).count() - positions.len();
    let faces = mesh.faces.iter().map(|f| f.map(|i| remap[i as usize])).collect();
    (Mesh { positions, faces }, merged)
}

/// Steps 2–3 of the module docs on already merged positions: the f64 operation order is
/// `(v − (min + max)/2) / max(max − min)`, then `clip(-0.5, 0.5)`, then [`amt_quantize`].
pub fn amt_normalize_quantize(positions: &[[f64; 3]]) -> Result<Vec<[u32; 3]>, PrepError> {
    let (center, extent) = normalize::center_and_longest_side(positions)?;
    normalize::check_scale(1.0 / extent)?;
    Ok(positions
        .iter()
        .map(|p| {
            [0, 1, 2].map(|k| {
                let v = ((p[k] - center[k]) / extent).clamp(-0.5, 0.5);
                amt_quantize(v, AMT_LEVELS)
            })
        })
        .collect())
}

/// AMT's own preprocessing (module docs). Vertices come out sorted by (z, y, x), every face's
/// indices ascending, faces sorted lexicographically: exactly the golden `processed_mesh`.
/// `faces_input` is the face count of `mesh` as given (trimesh keeps every face at load).
pub fn amt_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    let (loaded, merged_at_load) = trimesh_merge_vertices(mesh);
    let vertices = amt_normalize_quantize(&loaded.positions)?;
    let mut q = QuantizedMesh { levels: AMT_LEVELS, vertices, faces: loaded.faces };
    let report = CleanReport {
        vertices_merged: merged_at_load + clean::merge_equal_vertices(&mut q),
        faces_repeated_index: clean::drop_repeated_index_faces(&mut q),
        faces_zero_area: clean::drop_zero_area_faces(&mut q),
        faces_duplicate: clean::drop_duplicate_faces(&mut q),
        vertices_unreferenced: clean::drop_unreferenced_vertices(&mut q),
    };
    if q.faces.is_empty() {
        return Err(PrepError::AllFacesRemoved(format!(
            "{} collapsed, {} collinear, {} duplicate",
            report.faces_repeated_index, report.faces_zero_area, report.faces_duplicate
        )));
    }
    sort_zyx_faces_ascending(&mut q);
    Ok(Prepared { mesh: q, faces_input: mesh.faces.len(), clean: report })
}

/// AMT's ordering rule (step 5): vertices by (z, y, x) ascending (`np.lexsort(v.T)`, stable),
/// faces remapped with their indices sorted ascending, faces sorted lexicographically.
/// Vertices with equal coordinates keep their relative order.
pub fn sort_zyx_faces_ascending(q: &mut QuantizedMesh) {
    let order = sortkey::zyx_order(&q.vertices);
    let mut rank = vec![0u32; q.vertices.len()];
    for (new, &old) in order.iter().enumerate() {
        rank[old as usize] = new as u32;
    }
    q.vertices = order.iter().map(|&i| q.vertices[i as usize]).collect();
    for f in &mut q.faces {
        *f = f.map(|i| rank[i as usize]);
        f.sort_unstable();
    }
    sortkey::sort_triples(&mut q.faces);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_rounds_to_eight_digits_and_drops_unreferenced() {
        let m = Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1e-10, 0.0, 0.0], [0.0, 1.0, 0.0], [5.0, 5.0, 5.0]],
            vec![[0, 1, 3], [2, 3, 1]],
        );
        let (out, merged) = trimesh_merge_vertices(&m);
        assert_eq!(merged, 1);
        assert_eq!(out.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert_eq!(out.faces, vec![[0, 1, 2], [0, 2, 1]]);
    }

    #[test]
    fn cube_like_reference() {
        let v = [0.0, 1.0];
        let mut pos = vec![];
        for x in v {
            for y in v {
                for z in v {
                    pos.push([x, y, z]);
                }
            }
        }
        // two triangles of the z = 0 square, one duplicate with flipped orientation, one collinear
        let m = Mesh::new(pos, vec![[0, 2, 6], [0, 6, 4], [6, 2, 0], [0, 2, 2]]);
        let p = amt_reference(&m).unwrap();
        assert_eq!(p.clean.faces_duplicate, 1);
        assert_eq!(p.clean.faces_repeated_index, 1);
        // z has zero extent: (0 + 0.5)·128 − 0.5 = 63.5 rounds half-even to 64
        assert_eq!(p.mesh.vertices, vec![[0, 0, 64], [127, 0, 64], [0, 127, 64], [127, 127, 64]]);
        assert_eq!(p.mesh.faces, vec![[0, 1, 3], [0, 2, 3]]);
    }
}
