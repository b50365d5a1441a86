//! Preprocessing: small composable steps and the named protocols built from them.
//!
//! * [`normalize`] — centre on the AABB and scale the longest side.
//! * [`quantize`] — map coordinates onto an integer grid with each reference's rounding rule.
//! * [`merge_close`] — PyMeshLab's `meshing_merge_close_vertices` (vcglib `MergeCloseVertex`) on f64 positions.
//! * [`clean`] — weld equal grid points, drop degenerate / duplicate faces and unreferenced vertices.
//! * [`common`] — the shared `common` protocol every tokenizer can be fed for a fair comparison.
//! * [`reference`] — each original code base's own pipeline, named after the reference it reproduces.

pub mod clean;
pub mod common;
pub mod merge_close;
pub mod normalize;
pub mod quantize;
pub mod reference;

pub use clean::CleanReport;
pub use common::{common_protocol, Prepared};

/// Why preprocessing could not produce a mesh to encode.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrepError {
    #[error("mesh has no faces")]
    NoFaces,
    #[error("mesh has no vertices")]
    NoVertices,
    #[error("mesh bounding box is a single point (all vertices coincide)")]
    ZeroExtent,
    /// The bounding box or a scale derived from it is not finite (coordinates near ±1.8e308).
    #[error("coordinates overflow: {0}")]
    CoordinatesOverflow(String),
    #[error("non-finite coordinate in vertex {0}")]
    NonFinite(usize),
    #[error("no face survived cleanup ({0})")]
    AllFacesRemoved(String),
}
