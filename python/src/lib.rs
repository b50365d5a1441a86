//! `meshbench._core`: the Python extension behind `import meshbench` (README.md, "Use from Python").
//!
//! Depends on the `mesh`, `tokenizers` and `metrics` crates only. Every function checks its
//! arrays ([`arrays`]), does the work with the GIL released, and turns every failure — errors
//! and panics alike — into `meshbench.MeshbenchError` (a `ValueError`) carrying the CLI's
//! message: nothing unwinds across the FFI boundary.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::prelude::*;

mod arrays;
mod batch;
mod check;
mod eval;
mod geometry;
mod json;
mod tok;

pyo3::create_exception!(
    meshbench,
    MeshbenchError,
    pyo3::exceptions::PyValueError,
    "A meshbench error: bad array, unreadable file, mesh a protocol rejects, bad option. The message is the CLI's."
);

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "non-string panic payload".into())
}

/// Runs `f`, turning a panic into an error message `panic: <payload>`.
pub(crate) fn guard_str<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(format!("panic: {}", panic_text(&*p))),
    }
}

/// [`guard_str`] with the error as a `MeshbenchError`.
pub(crate) fn guard<T>(f: impl FnOnce() -> Result<T, String>) -> PyResult<T> {
    guard_str(f).map_err(MeshbenchError::new_err)
}

/// meshbench from Python: load meshes, tokenize and detokenize them with every registered
/// scheme (bit-exact with the authors' code), check defects (PyMeshLab-compatible), sample
/// surfaces, Chamfer/Hausdorff distances and the full eval pair protocol. numpy in, numpy out.
#[pymodule]
mod _core {
    #[pymodule_export]
    use super::check::{check, check_many, self_intersecting_faces};
    #[pymodule_export]
    use super::eval::{chamfer_hausdorff, evaluate, evaluate_many, sample_surface};
    #[pymodule_export]
    use super::geometry::{builtin, load, Mesh, PointCloud};
    #[pymodule_export]
    use super::tok::{
        describe_tokenizers, detokenize, tokenize, tokenize_many, tokenizer_names, Encoding,
    };
    #[pymodule_export]
    use super::MeshbenchError;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        Ok(())
    }
}
