//! Core mesh types and everything that happens before measuring: loading files, preprocessing
//! protocols (normalise, quantise, clean) and the builtin procedural corpus.
//!
//! Data flows one way: `io::load` → `prep::*` → (tokenizers / metrics). Nothing here prints.

pub mod builtin;
pub mod fasthash;
pub mod io;
mod mesh;
pub mod perturb;
pub mod prep;
pub mod sortkey;

pub use crate::mesh::{triangle_area, Aabb, Geometry, Mesh, PointCloud, QuantizedMesh};
