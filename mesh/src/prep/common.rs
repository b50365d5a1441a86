//! The `common` protocol: one preprocessing shared by every tokenizer so that all of them encode the
//! *same* N faces. Each tokenizer then applies only its own ordering rules.
//!
//! Steps, in order:
//! 1. centre on the AABB centre, scale the longest side to 2·0.95 (no epsilon);
//! 2. quantise to 128 levels over `[-1, 1]` with round-half-to-even (meshgpt `discretize`);
//! 3. weld equal grid points (first occurrence keeps its place);
//! 4. drop faces with a repeated index, then duplicate faces in any orientation (first kept);
//! 5. drop unreferenced vertices.
//!
//! Vertex and face order is the file's order throughout (tokenizers sort as they need).

use serde::{Deserialize, Serialize};

use super::{clean, normalize, quantize, CleanReport, PrepError};
use crate::{Mesh, QuantizedMesh};

/// A quantised mesh ready to encode plus what preprocessing did to get there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prepared {
    pub mesh: QuantizedMesh,
    /// Faces of the mesh as loaded, before any cleanup (the `N_input` of `compression_ratio_input`).
    pub faces_input: usize,
    pub clean: CleanReport,
}

/// Grid levels of the common protocol.
pub const COMMON_LEVELS: u32 = 128;
/// Longest side after normalisation in the common protocol (`[-0.95, 0.95]`).
pub const COMMON_LONGEST_SIDE: f64 = 2.0 * 0.95;

/// Runs the `common` protocol (module docs) on a loaded mesh.
pub fn common_protocol(mesh: &Mesh) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    normalize::check_finite(&mesh.positions)?;
    let mut p = mesh.positions.clone();
    normalize::center_on_aabb(&mut p)?;
    normalize::scale_longest_side(&mut p, COMMON_LONGEST_SIDE, 0.0)?;
    let vertices = p
        .iter()
        .map(|v| v.map(|c| quantize::discretize_half_even(c, -1.0, 1.0, COMMON_LEVELS)))
        .collect();
    let mut q = QuantizedMesh { levels: COMMON_LEVELS, vertices, faces: mesh.faces.clone() };
    // The cleanup steps run in this order (each sees the previous one's result).
    let vertices_merged = clean::merge_equal_vertices(&mut q);
    let faces_repeated_index = clean::drop_repeated_index_faces(&mut q);
    let faces_duplicate = clean::drop_duplicate_faces(&mut q);
    let vertices_unreferenced = clean::drop_unreferenced_vertices(&mut q);
    let report = CleanReport {
        vertices_merged,
        faces_repeated_index,
        faces_duplicate,
        vertices_unreferenced,
        ..CleanReport::default()
    };
    if q.faces.is_empty() {
        return Err(PrepError::AllFacesRemoved(format!(
            "{} collapsed, {} duplicate",
            report.faces_repeated_index, report.faces_duplicate
        )));
    }
    Ok(Prepared { mesh: q, faces_input: mesh.faces.len(), clean: report })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_corners_hit_grid_ends() {
        let m = Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]],
            vec![[0, 1, 2], [1, 3, 2], [2, 1, 0]],
        );
        let p = common_protocol(&m).unwrap();
        // ±0.95 → t = 0.025·128 − 0.5 = 2.7 → 3 ; 0.975·128 − 0.5 = 124.3 → 124
        assert_eq!(p.mesh.vertices[0], [3, 3, 3]);
        assert_eq!(p.mesh.vertices[3], [124, 124, 124]);
        assert_eq!(p.clean.faces_duplicate, 1);
        assert_eq!(p.mesh.faces.len(), 2);
        assert_eq!(p.faces_input, 3);
    }

    #[test]
    fn overflowing_coordinates_are_their_own_error_in_every_protocol() {
        let m = Mesh::new(vec![[1.7e308, 0.0, 0.0], [-1.7e308, 1.0, 0.0], [0.0, 1.7e308, -1.7e308]], vec![[0, 1, 2]]);
        let overflow = |r: Result<Prepared, PrepError>| matches!(r, Err(PrepError::CoordinatesOverflow(_)));
        assert!(overflow(common_protocol(&m)));
        assert!(overflow(crate::prep::reference::nautilus::nautilus_reference(&m)));
        assert!(overflow(crate::prep::reference::nautilus::bpt_reference(&m)));
        assert!(overflow(crate::prep::reference::amt::amt_reference(&m)));
        assert!(overflow(crate::prep::reference::edgerunner::edgerunner_reference(&m)));
        assert!(PrepError::CoordinatesOverflow(String::new()).to_string().starts_with("coordinates overflow"));
    }

    #[test]
    fn empty_and_nan_are_errors() {
        assert_eq!(common_protocol(&Mesh::default()), Err(PrepError::NoFaces));
        let m = Mesh::new(vec![[f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]);
        assert_eq!(common_protocol(&m), Err(PrepError::NonFinite(0)));
    }
}
