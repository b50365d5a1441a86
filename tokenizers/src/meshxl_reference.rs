//! MeshXL's own preprocessing (`OpenMeshLab/MeshXL` @ 2fa90342; tokenizers-2.md §4), bit for bit:
//!
//! 1. the raw OBJ arrays (`trimesh.load(process=False)`): nothing merged, dropped or sorted;
//! 2. `normalize_mesh` in f64: `(v − ½(min + max)) / max_extent · (1 − (−1))`, so the longest
//!    side fills `[−1, 1]`;
//! 3. the data loader casts to **float32**;
//! 4. `discretize` in float32: `t = (v − (−1)) / 2; t *= 128; t −= 0.5`, round half to even,
//!    clamp to `0..=127`.
//!
//! Vertices keep the file's order and faces the file's order and corner order; degenerate and
//! duplicate faces stay (MeshXL tokenizes every face it is given).

use mesh::prep::{normalize, CleanReport, PrepError, Prepared};
use mesh::{Aabb, Mesh, QuantizedMesh};

/// MeshXL's grid (`n_discrete_size`).
pub const MESHXL_LEVELS: u32 = 128;

/// Steps 2–4 for one coordinate already centred (f64), given the longest side.
fn quantize(centred: f64, longest: f64) -> u32 {
    let v = (centred / longest * 2.0) as f32;
    let mut t = (v - (-1.0f32)) / 2.0f32;
    t *= MESHXL_LEVELS as f32;
    t -= 0.5f32;
    let r = t.round_ties_even();
    if r.is_nan() || r <= 0.0 {
        0
    } else {
        (r as u32).min(MESHXL_LEVELS - 1)
    }
}

/// The module's pipeline. Errors: no faces, a non-finite coordinate, or all vertices at one point.
pub fn meshxl_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    normalize::check_finite(&mesh.positions)?;
    let b = Aabb::of_points(&mesh.positions).ok_or(PrepError::NoVertices)?;
    let longest = b.longest_side();
    if longest.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(PrepError::ZeroExtent);
    }
    let c = b.center();
    let vertices = mesh.positions.iter().map(|p| [0, 1, 2].map(|k| quantize(p[k] - c[k], longest))).collect();
    let q = QuantizedMesh { levels: MESHXL_LEVELS, vertices, faces: mesh.faces.clone() };
    Ok(Prepared { mesh: q, faces_input: mesh.faces.len(), clean: CleanReport::default() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_hit_the_grid_ends_and_ties_go_even() {
        // ±1 → t = 127.5 / -0.5 → 128 → clamp 127 / 0
        assert_eq!(quantize(0.5, 1.0), 127);
        assert_eq!(quantize(-0.5, 1.0), 0);
        // centre → t = 63.5 → 64 (even)
        assert_eq!(quantize(0.0, 1.0), 64);
    }

    #[test]
    fn keeps_every_face_and_vertex_in_file_order() {
        let m = Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]], vec![[0, 1, 2], [0, 1, 3], [0, 1, 2]]);
        let p = meshxl_reference(&m).unwrap();
        assert_eq!(p.mesh.faces, m.faces);
        assert_eq!(p.mesh.vertices.len(), 4);
        assert_eq!(p.mesh.vertices[0], p.mesh.vertices[3]);
        assert_eq!(meshxl_reference(&Mesh::default()), Err(PrepError::NoFaces));
    }
}
