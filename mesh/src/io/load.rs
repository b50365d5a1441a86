//! Loading one file: the format from the extension, the reader for it, and the checks every
//! loaded mesh or cloud passes (finite coordinates, the process's size limits).

use std::path::Path;
use crate::Geometry;
use super::*;

/// Loads one mesh or point file, choosing the reader by extension (case-insensitive).
///
/// Contract: on success the geometry's indices are in range and every coordinate is finite
/// (`Mesh::validate` holds); vertex and face order are the file's; nothing is welded or removed.
/// A file without faces but with vertices (PLY, OBJ, NPY) gives `Geometry::Points`. Never panics on
/// malformed input; every error names `path`. Uses [`process_limits`].
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    load_with(path, &LoadOptions::default())
}

/// [`load`] with format options and budgets (see [`LoadOptions`]). Only regular files are read (a
/// FIFO, device or socket is an error before it is opened, so it cannot hang or stream forever).
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let limits = &options.limits.unwrap_or_else(process_limits);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
        return Err(LoadError::UnsupportedExtension { path: path.to_path_buf(), extension: ext });
    }
    let meta = std::fs::metadata(path).map_err(|e| unreadable(path, &e))?;
    if meta.is_dir() {
        return Err(LoadError::Unreadable { path: path.to_path_buf(), message: "is a directory".into() });
    }
    if !meta.is_file() {
        return Err(LoadError::Unreadable {
            path: path.to_path_buf(),
            message: "not a regular file (a device, FIFO or socket)".into(),
        });
    }
    if meta.len() == 0 {
        return Err(LoadError::Empty { path: path.to_path_buf() });
    }
    if meta.len() > limits.max_file_bytes {
        return Err(LoadError::Unreadable {
            path: path.to_path_buf(),
            message: format!("{} bytes, more than --max-file-bytes {}", meta.len(), limits.max_file_bytes),
        });
    }
    let loaded = match ext.as_str() {
        "obj" => obj::load(path)?,
        "gltf" | "glb" => gltf::load(path, limits)?,
        "ply" => ply::load(path)?,
        "stl" => stl::load(path)?,
        "npy" => npy::load(path)?,
        "npz" => npz::load(path, options.npz_key.as_deref())?,
        "xyz" | "txt" | "pts" => xyz::load(path)?,
        _ => unreachable!("extension checked above"),
    };
    debug_assert!(match &loaded.geometry {
        Geometry::Mesh(m) => m.validate().is_ok(),
        Geometry::Points(p) => p.points.iter().all(|q| q.iter().all(|c| c.is_finite())),
    });
    Ok(loaded)
}
