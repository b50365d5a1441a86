//! Reference preprocessing of EdgeRunner (NVlabs/EdgeRunner, meto `LR_ABSCO`; tokenizers.md §3.1):
//!
//! 1. `trimesh.load(path)` (`process=True`): the same 8-digit vertex merge as AMT
//!    ([`trimesh_merge_vertices`](super::amt::trimesh_merge_vertices)); faces are kept as loaded,
//!    collapsed ones included;
//! 2. `normalize_mesh(bound=0.95)`: `(v − (min + max)/2) · (2·0.95 / max(max − min))` in f64, the
//!    scale computed first;
//! 3. the C++ encoder receives the vertices as f32 and bins them with
//!    `min(int((x + 1)·512/2), 511)` in f32 ([`edgerunner_quantize`]).
//!
//! Nothing is welded or removed after quantisation: EdgeRunner encodes every face it is given, so
//! distinct vertices can share a grid point and collapsed faces stay.

use crate::prep::quantize::edgerunner_quantize;
use crate::prep::{normalize, CleanReport, PrepError, Prepared};
use crate::{Mesh, QuantizedMesh};

use super::amt::trimesh_merge_vertices;

/// `discrete_bins` of EdgeRunner.
pub const EDGERUNNER_BINS: u32 = 512;
/// `normalize_mesh`'s `bound`.
pub const EDGERUNNER_BOUND: f64 = 0.95;

/// Step 2 of the module docs: the f64 positions handed to the C++ encoder (the golden
/// `normalized_vertices_f64`).
pub fn edgerunner_normalize(positions: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, PrepError> {
    let (center, extent) = normalize::center_and_longest_side(positions)?;
    let scale = 2.0 * EDGERUNNER_BOUND / extent;
    normalize::check_scale(scale)?;
    Ok(positions.iter().map(|p| [0, 1, 2].map(|k| (p[k] - center[k]) * scale)).collect())
}

/// EdgeRunner's own preprocessing (module docs): 512 bins, vertices in loaded order, every face
/// kept in loaded order.
pub fn edgerunner_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    let (loaded, merged) = trimesh_merge_vertices(mesh);
    let normalized = edgerunner_normalize(&loaded.positions)?;
    let vertices = normalized.iter().map(|p| p.map(|c| edgerunner_quantize(c, EDGERUNNER_BINS))).collect();
    let clean = CleanReport { vertices_merged: merged, ..CleanReport::default() };
    Ok(Prepared {
        mesh: QuantizedMesh { levels: EDGERUNNER_BINS, vertices, faces: loaded.faces },
        faces_input: mesh.faces.len(),
        clean,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_bins_like_golden() {
        let m = Mesh::new(
            vec![[-0.5, -0.5, -0.5], [0.5, 0.5, 0.5], [0.5, -0.5, -0.5], [-0.5, 0.5, 0.5]],
            vec![[0, 1, 2], [0, 3, 1], [2, 2, 1]],
        );
        let p = edgerunner_reference(&m).unwrap();
        // golden cube: ±0.95 → 12 and 499
        assert_eq!(p.mesh.vertices[0], [12, 12, 12]);
        assert_eq!(p.mesh.vertices[1], [499, 499, 499]);
        assert_eq!(p.mesh.faces.len(), 3, "collapsed faces are kept");
    }
}
