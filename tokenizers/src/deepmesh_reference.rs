//! DeepMesh's own preprocessing (`zhaorw02/DeepMesh` @ 5c8ac4e9, `sft/datasets/data_utils.py`
//! `load_process_mesh(quantization_bits=9)` → `to_mesh` → `serialize`; tokenizers-2.md §1.1),
//! bit for bit:
//!
//! 1. work array `P = (z, x, y)`; subtract the AABB centre `0.5·(min + max)` (f64);
//! 2. `P = 2·0.95·P / (longest side of the centred array + 1e−6)`, in this operation order;
//! 3. meshgpt `discretize` at 512 levels over `[−1, 1]` (round half to even);
//! 4. weld equal grid points (`np.unique`) and sort the vertices by BPT's block-first key at
//!    block size 32 **with the 4-blocks-per-axis multipliers**, `(y/32)·16 + (x/32)·4 + z/32`,
//!    then (y, x, z). At 512 levels each `/32` runs over 0..16, so the key is not injective (y/32 = 0,
//!    x/32 = 4 collides with y/32 = 1, x/32 = 0); it is only a sort key and is reproduced as is;
//! 5. drop faces with a repeated index (networkx finds no cycle in them), rotate each face so its
//!    smallest index comes first (orientation kept), stable-sort faces by sorted index triple;
//!    collinear and duplicate faces stay;
//! 6. drop unreferenced vertices.
//!
//! The reference then undiscretises to float32 bin centres and the serialiser re-discretises them
//! at 512 levels, which gives back exactly the grid values, so the grid mesh here (x, y, z order)
//! is what the serialiser sees. `quantization_bits = 9` is the one assumption (the repo ships no
//! preprocessing script; the serialiser's grid is hard-coded at 512 and `Sample_Dataset` defaults
//! to 9 bits).

use mesh::prep::reference::nautilus::order_mesh_by;
use mesh::prep::{normalize, quantize, CleanReport, PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

/// The serialiser's grid: 512 levels per axis.
pub const DEEPMESH_LEVELS: u32 = 512;
/// Edge of the block-first vertex sort, in grid units (`block_size=32`).
pub const ORDER_BLOCK: u32 = 32;
/// `num_blocks=4`: the multiplier base of the sort key (module docs, step 4).
pub const ORDER_KEY_BASE: u32 = 4;
const SCALE: f64 = 0.95;
const SCALE_EPS: f64 = 1e-6;

/// The vertex sort key of step 4 for a grid point in (x, y, z) order: `(key_block, y, x, z)`.
pub fn vertex_key(q: [u32; 3]) -> (u32, u32, u32, u32) {
    let [x, y, z] = q;
    let b = ORDER_BLOCK;
    let key_block = (y / b) * ORDER_KEY_BASE * ORDER_KEY_BASE + (x / b) * ORDER_KEY_BASE + z / b;
    (key_block, y, x, z)
}

/// Steps 4–6 on an already quantised mesh (idempotent; the identity on [`deepmesh_reference`]
/// output). Face indices must be in range.
pub fn order(m: &QuantizedMesh) -> (QuantizedMesh, CleanReport) {
    if mesh::sortkey::coords_below(&m.vertices, 9) {
        return order_mesh_by(m, packed_vertex_key);
    }
    order_mesh_by(m, vertex_key)
}

/// [`vertex_key`] packed into one integer for coordinates below 2^9 (the 512-level grid): the
/// block key (at most 15·16 + 15·4 + 15 = 315, 9 bits) above y, x, z (9 bits each), so it sorts
/// exactly as the tuple.
fn packed_vertex_key(q: [u32; 3]) -> u64 {
    let (kb, y, x, z) = vertex_key(q);
    (kb as u64) << 27 | (y as u64) << 18 | (x as u64) << 9 | z as u64
}

/// Steps 1–3: grid coordinates (x, y, z order) of every position.
pub fn quantize_positions(positions: &[[f64; 3]]) -> Result<Vec<[u32; 3]>, PrepError> {
    normalize::check_finite(positions)?;
    let mut p: Vec<[f64; 3]> = positions.iter().map(|v| [v[2], v[0], v[1]]).collect();
    normalize::center_on_aabb(&mut p)?;
    let (_, longest) = normalize::center_and_longest_side(&p)?;
    let denom = longest + SCALE_EPS;
    Ok(p.iter()
        .map(|w| {
            // `2.0 * scale * vertices / (extents + 1e-6)`: left to right, as numpy evaluates it
            let d = w.map(|c| quantize::discretize_half_even(2.0 * SCALE * c / denom, -1.0, 1.0, DEEPMESH_LEVELS));
            [d[1], d[2], d[0]]
        })
        .collect())
}

/// The module's pipeline. Errors: no faces, non-finite or coincident positions, or no face left
/// after welding.
pub fn deepmesh_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    let vertices = quantize_positions(&mesh.positions)?;
    let q = QuantizedMesh { levels: DEEPMESH_LEVELS, vertices, faces: mesh.faces.clone() };
    let (ordered, clean) = order(&q);
    if ordered.faces.is_empty() {
        return Err(PrepError::AllFacesRemoved(format!("{} collapsed", clean.faces_repeated_index)));
    }
    Ok(Prepared { mesh: ordered, faces_input: mesh.faces.len(), clean })
}

/// DeepMesh under the `common` protocol: the shared 128-level preparation (the same faces every
/// other scheme encodes), each grid value moved to the 512-level bin holding the 128-level bin
/// centre — `discretize((q + 0.5)/128·2 − 1, 512) = 4q + 2` exactly (t = 4q + 1.5, ties to even).
/// The geometry and the face set are the common ones; only the grid the codes are written on is
/// DeepMesh's.
pub fn common_on_512(mut prepared: Prepared) -> Prepared {
    let ratio = DEEPMESH_LEVELS / prepared.mesh.levels;
    for v in &mut prepared.mesh.vertices {
        *v = v.map(|c| c * ratio + ratio / 2);
    }
    prepared.mesh.levels = DEEPMESH_LEVELS;
    prepared
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sort_key_collides_as_the_reference_does() {
        // y/32 = 0, x/32 = 4 and y/32 = 1, x/32 = 0 share key_block 16
        assert_eq!(vertex_key([128, 0, 0]).0, vertex_key([0, 32, 0]).0);
        // so the lower y sorts first although its block column is further out
        let m = QuantizedMesh { levels: 512, vertices: vec![[0, 33, 0], [128, 5, 0], [0, 0, 1]], faces: vec![[0, 1, 2]] };
        assert_eq!(order(&m).0.vertices, vec![[0, 0, 1], [128, 5, 0], [0, 33, 0]]);
    }

    #[test]
    fn common_bins_match_discretize() {
        for q in [0u32, 1, 63, 64, 127] {
            let centre = (q as f64 + 0.5) / 128.0 * 2.0 - 1.0;
            assert_eq!(quantize::discretize_half_even(centre, -1.0, 1.0, 512), 4 * q + 2);
        }
    }
}
