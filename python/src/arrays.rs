//! numpy in and out: every array argument is checked here (shape, dtype, finiteness, index range)
//! and every error is a `ValueError` saying which argument and why.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::MeshbenchError;

/// `numpy.asarray(obj)`, with numpy's own complaint (ragged lists, ...) as a ValueError.
fn asarray<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    np.call_method1("asarray", (obj,)).map_err(|e| {
        MeshbenchError::new_err(format!("{what}: not an array: {}", e.value(obj.py())))
    })
}

fn dtype_kind(arr: &Bound<'_, PyAny>) -> PyResult<(String, String)> {
    let dtype = arr.getattr("dtype")?;
    Ok((dtype.getattr("kind")?.extract()?, dtype.str()?.to_string()))
}

fn shape_of(arr: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    arr.getattr("shape")?.extract()
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `np.ascontiguousarray(arr, dtype=dtype)`.
fn contiguous<'py>(arr: &Bound<'py, PyAny>, dtype: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = arr.py().import("numpy")?;
    let kw = PyDict::new(arr.py());
    kw.set_item("dtype", dtype)?;
    np.call_method("ascontiguousarray", (arr,), Some(&kw))
}

/// An (N, 3) array of finite coordinates (any float or integer dtype; converted to float64).
/// `what` names the argument in errors; `allow_empty` admits N = 0.
pub fn points(obj: &Bound<'_, PyAny>, what: &str, allow_empty: bool) -> PyResult<Vec<[f64; 3]>> {
    let arr = asarray(obj, what)?;
    let (kind, dtype) = dtype_kind(&arr)?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(MeshbenchError::new_err(format!(
            "{what} must be a float array of shape (N, 3), got dtype {dtype}"
        )));
    }
    let shape = shape_of(&arr)?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(MeshbenchError::new_err(format!(
            "{what} must have shape (N, 3), got shape {}",
            shape_text(&shape)
        )));
    }
    if shape[0] == 0 && !allow_empty {
        return Err(MeshbenchError::new_err(format!(
            "{what} is empty (shape (0, 3))"
        )));
    }
    let arr = contiguous(&arr, "float64")?;
    let arr = arr.cast_into::<PyArray2<f64>>()?;
    let ro = arr.readonly();
    let flat = ro
        .as_slice()
        .map_err(|e| MeshbenchError::new_err(format!("{what}: {e}")))?;
    let out: Vec<[f64; 3]> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    if let Some((i, p)) = out
        .iter()
        .enumerate()
        .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
    {
        return Err(MeshbenchError::new_err(format!(
            "{what}: row {i} has a non-finite coordinate {p:?}"
        )));
    }
    Ok(out)
}

/// An (F, 3) array of vertex indices of any integer dtype, each in `0..n_vertices`.
pub fn faces(
    obj: &Bound<'_, PyAny>,
    n_vertices: usize,
    allow_empty: bool,
) -> PyResult<Vec<[u32; 3]>> {
    let what = "faces";
    let arr = asarray(obj, what)?;
    let (kind, dtype) = dtype_kind(&arr)?;
    let shape = shape_of(&arr)?;
    // An empty Python list comes back as float64 (0,) / (0, 3): judge the shape first then.
    let empty = shape.first() == Some(&0);
    if !matches!(kind.as_str(), "i" | "u") && !empty {
        return Err(MeshbenchError::new_err(format!(
            "faces must be an integer array of shape (F, 3), got dtype {dtype}"
        )));
    }
    if empty && shape.len() <= 2 {
        return if allow_empty {
            Ok(Vec::new())
        } else {
            Err(MeshbenchError::new_err(format!(
                "faces is empty (shape {})",
                shape_text(&shape)
            )))
        };
    }
    if shape.len() != 2 || shape[1] != 3 {
        return Err(MeshbenchError::new_err(format!(
            "faces must have shape (F, 3), got shape {}",
            shape_text(&shape)
        )));
    }
    let n = n_vertices as u64;
    let bad = |face: usize, v: String| {
        MeshbenchError::new_err(format!("faces: face {face} references vertex {v}, but there are only {n} vertices (valid: 0..{n})"))
    };
    let mut out = Vec::with_capacity(shape[0]);
    if kind == "u" {
        let arr = contiguous(&arr, "uint64")?.cast_into::<PyArray2<u64>>()?;
        let ro = arr.readonly();
        let flat = ro
            .as_slice()
            .map_err(|e| MeshbenchError::new_err(format!("faces: {e}")))?;
        for (f, c) in flat.chunks_exact(3).enumerate() {
            if let Some(v) = c.iter().find(|&&v| v >= n) {
                return Err(bad(f, v.to_string()));
            }
            out.push([c[0] as u32, c[1] as u32, c[2] as u32]);
        }
    } else {
        let arr = contiguous(&arr, "int64")?.cast_into::<PyArray2<i64>>()?;
        let ro = arr.readonly();
        let flat = ro
            .as_slice()
            .map_err(|e| MeshbenchError::new_err(format!("faces: {e}")))?;
        for (f, c) in flat.chunks_exact(3).enumerate() {
            if let Some(v) = c.iter().find(|&&v| v < 0) {
                return Err(MeshbenchError::new_err(format!(
                    "faces: face {f} has a negative vertex index {v}"
                )));
            }
            if let Some(v) = c.iter().find(|&&v| v as u64 >= n) {
                return Err(bad(f, v.to_string()));
            }
            out.push([c[0] as u32, c[1] as u32, c[2] as u32]);
        }
    }
    Ok(out)
}

/// A 1-D token stream as `detokenize` reads it: entries that are not integers in `0..=u32::MAX`
/// become `u32::MAX` (outside every vocabulary) and are counted, as `meshbench detokenize` does.
pub fn token_stream(obj: &Bound<'_, PyAny>) -> PyResult<(Vec<u32>, usize)> {
    let arr = asarray(obj, "tokens")?;
    let (kind, dtype) = dtype_kind(&arr)?;
    let shape = shape_of(&arr)?;
    if shape.len() != 1 {
        return Err(MeshbenchError::new_err(format!(
            "tokens must be a 1-D array, got shape {}",
            shape_text(&shape)
        )));
    }
    let mut not_u32 = 0usize;
    let mut keep = |ok: Option<u32>| match ok {
        Some(t) => t,
        None => {
            not_u32 += 1;
            u32::MAX
        }
    };
    let tokens: Vec<u32> = match kind.as_str() {
        "i" => {
            let a = contiguous(&arr, "int64")?.cast_into::<PyArray1<i64>>()?;
            let ro = a.readonly();
            ro.as_slice()
                .map_err(|e| MeshbenchError::new_err(e.to_string()))?
                .iter()
                .map(|&v| keep(u32::try_from(v).ok()))
                .collect()
        }
        "u" => {
            let a = contiguous(&arr, "uint64")?.cast_into::<PyArray1<u64>>()?;
            let ro = a.readonly();
            ro.as_slice()
                .map_err(|e| MeshbenchError::new_err(e.to_string()))?
                .iter()
                .map(|&v| keep(u32::try_from(v).ok()))
                .collect()
        }
        "f" => {
            let a = contiguous(&arr, "float64")?.cast_into::<PyArray1<f64>>()?;
            let ro = a.readonly();
            ro.as_slice()
                .map_err(|e| MeshbenchError::new_err(e.to_string()))?
                .iter()
                .map(|&v| {
                    keep(
                        (v.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&v))
                            .then_some(v as u32),
                    )
                })
                .collect()
        }
        _ => {
            return Err(MeshbenchError::new_err(format!(
                "tokens must be an integer array, got dtype {dtype}"
            )))
        }
    };
    Ok((tokens, not_u32))
}

/// A read-only numpy array (results are values, not views into meshbench state).
fn frozen<'py, T, D>(a: Bound<'py, numpy::PyArray<T, D>>) -> PyResult<Py<PyAny>>
where
    T: numpy::Element,
    D: numpy::ndarray::Dimension,
{
    a.getattr("flags")?.setattr("writeable", false)?;
    Ok(a.into_any().unbind())
}

/// (N, 3) float64.
pub fn f64_rows(py: Python<'_>, rows: &[[f64; 3]]) -> PyResult<Py<PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let a = Array2::from_shape_vec((rows.len(), 3), flat).expect("length is 3 * rows");
    frozen(a.into_pyarray(py))
}

/// (N, 3) int64 from u32 rows (faces, grid coordinates).
pub fn i64_rows(py: Python<'_>, rows: &[[u32; 3]]) -> PyResult<Py<PyAny>> {
    let flat: Vec<i64> = rows.iter().flatten().map(|&v| i64::from(v)).collect();
    let a = Array2::from_shape_vec((rows.len(), 3), flat).expect("length is 3 * rows");
    frozen(a.into_pyarray(py))
}

/// 1-D uint32.
pub fn u32_vec(py: Python<'_>, v: Vec<u32>) -> PyResult<Py<PyAny>> {
    frozen(v.into_pyarray(py))
}

/// 1-D int64.
pub fn i64_vec(py: Python<'_>, v: Vec<i64>) -> PyResult<Py<PyAny>> {
    frozen(v.into_pyarray(py))
}

/// Accepts only the arrays `points` accepts, for type-guessing in [`crate::geometry`].
pub fn is_array_like(obj: &Bound<'_, PyAny>) -> bool {
    obj.hasattr("__array__").unwrap_or(false) || obj.is_instance_of::<pyo3::types::PyList>()
}
