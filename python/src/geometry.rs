//! `Mesh`, `PointCloud`, `load`, `builtin`, and the one place that turns a Python argument
//! (a `Mesh`, a `(vertices, faces)` pair, a path) into a `mesh::Mesh` / `mesh::Geometry`.

use std::path::PathBuf;
use std::sync::Arc;

use mesh::Geometry;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

use crate::{arrays, json, MeshbenchError};

/// A triangle mesh exactly as loaded or given: ``vertices`` float64 (V, 3), ``faces`` int64
/// (F, 3) (0-based, file order, nothing welded or removed), ``report`` the loader's report
/// (a dict: format, counts, degenerate faces, warnings; ``None`` for meshes made in memory).
///
/// ``Mesh(vertices, faces)`` builds one from arrays (checked like every array argument).
/// The arrays are read-only copies: meshbench never hands out views into its own state.
#[pyclass(module = "meshbench", frozen)]
pub struct Mesh {
    pub inner: Arc<mesh::Mesh>,
    vertices: Py<PyAny>,
    faces: Py<PyAny>,
    report: Py<PyAny>,
}

impl Mesh {
    pub fn from_rust(py: Python<'_>, m: mesh::Mesh, report: Py<PyAny>) -> PyResult<Mesh> {
        Ok(Mesh {
            vertices: arrays::f64_rows(py, &m.positions)?,
            faces: arrays::i64_rows(py, &m.faces)?,
            inner: Arc::new(m),
            report,
        })
    }
}

#[pymethods]
impl Mesh {
    #[new]
    fn py_new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
    ) -> PyResult<Mesh> {
        let m = mesh_from_arrays(vertices, faces)?;
        Mesh::from_rust(py, m, py.None())
    }
    /// float64 (V, 3).
    #[getter]
    fn vertices(&self, py: Python<'_>) -> Py<PyAny> {
        self.vertices.clone_ref(py)
    }
    /// int64 (F, 3), 0-based vertex indices.
    #[getter]
    fn faces(&self, py: Python<'_>) -> Py<PyAny> {
        self.faces.clone_ref(py)
    }
    /// The loader's report (dict), or None for a mesh built from arrays.
    #[getter]
    fn report(&self, py: Python<'_>) -> Py<PyAny> {
        self.report.clone_ref(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "meshbench.Mesh({} vertices, {} faces)",
            self.inner.positions.len(),
            self.inner.faces.len()
        )
    }
}

/// A point set (a PLY/OBJ/NPY file without faces, or a condition point cloud): ``points``
/// float64 (N, 3), also as ``vertices``; ``faces`` is an empty (0, 3) int64 array; ``report`` as
/// for :class:`Mesh`. ``PointCloud(points)`` builds one from an array.
#[pyclass(module = "meshbench", frozen)]
pub struct PointCloud {
    pub inner: Arc<mesh::PointCloud>,
    points: Py<PyAny>,
    faces: Py<PyAny>,
    report: Py<PyAny>,
}

impl PointCloud {
    pub fn from_rust(
        py: Python<'_>,
        p: mesh::PointCloud,
        report: Py<PyAny>,
    ) -> PyResult<PointCloud> {
        Ok(PointCloud {
            points: arrays::f64_rows(py, &p.points)?,
            faces: arrays::i64_rows(py, &[])?,
            inner: Arc::new(p),
            report,
        })
    }
}

#[pymethods]
impl PointCloud {
    #[new]
    fn py_new(py: Python<'_>, points: &Bound<'_, PyAny>) -> PyResult<PointCloud> {
        let p = arrays::points(points, "points", false)?;
        PointCloud::from_rust(py, mesh::PointCloud { points: p }, py.None())
    }
    /// float64 (N, 3).
    #[getter]
    fn points(&self, py: Python<'_>) -> Py<PyAny> {
        self.points.clone_ref(py)
    }
    /// The same array as ``points``.
    #[getter]
    fn vertices(&self, py: Python<'_>) -> Py<PyAny> {
        self.points.clone_ref(py)
    }
    /// Empty int64 (0, 3).
    #[getter]
    fn faces(&self, py: Python<'_>) -> Py<PyAny> {
        self.faces.clone_ref(py)
    }
    #[getter]
    fn report(&self, py: Python<'_>) -> Py<PyAny> {
        self.report.clone_ref(py)
    }
    fn __repr__(&self) -> String {
        format!("meshbench.PointCloud({} points)", self.inner.points.len())
    }
}

/// Checks a (vertices, faces) pair of arrays and builds the mesh (non-empty, finite, in range).
pub fn mesh_from_arrays(
    vertices: &Bound<'_, PyAny>,
    faces: &Bound<'_, PyAny>,
) -> PyResult<mesh::Mesh> {
    let v = arrays::points(vertices, "vertices", false)?;
    let f = arrays::faces(faces, v.len(), false)?;
    Ok(mesh::Mesh::new(v, f))
}

/// Where a mesh argument comes from. Paths are loaded later, off the GIL.
#[derive(Clone)]
pub enum Source {
    Path(PathBuf),
    Geometry(Arc<Geometry>),
    Mesh(Arc<mesh::Mesh>),
}

impl Source {
    /// What errors call it: the path, or nothing for in-memory meshes.
    pub fn label(&self) -> Option<String> {
        match self {
            Source::Path(p) => Some(p.display().to_string()),
            _ => None,
        }
    }
    /// The geometry (loading a path). Errors are the CLI's load messages (they name the file).
    pub fn geometry(&self) -> Result<Arc<Geometry>, String> {
        match self {
            Source::Path(p) => mesh::io::load(p)
                .map(|l| Arc::new(l.geometry))
                .map_err(|e| e.to_string()),
            Source::Geometry(g) => Ok(g.clone()),
            Source::Mesh(m) => Ok(Arc::new(Geometry::Mesh((**m).clone()))),
        }
    }
    /// A surface; a point cloud is an error in the CLI's words.
    pub fn mesh(&self) -> Result<Arc<mesh::Mesh>, String> {
        match self {
            Source::Mesh(m) => Ok(m.clone()),
            _ => match &*self.geometry()? {
                Geometry::Mesh(m) => Ok(Arc::new(m.clone())),
                Geometry::Points(p) => Err(format!(
                    "a point cloud ({} points) has no faces",
                    p.points.len()
                )),
            },
        }
    }
}

fn as_path(obj: &Bound<'_, PyAny>) -> Option<PathBuf> {
    if obj.is_instance_of::<PyString>() {
        return obj.extract::<String>().ok().map(PathBuf::from);
    }
    if obj.hasattr("__fspath__").unwrap_or(false) {
        return obj
            .call_method0("__fspath__")
            .ok()?
            .extract::<String>()
            .ok()
            .map(PathBuf::from);
    }
    None
}

/// A mesh argument: `Mesh`, `PointCloud` (where `points_ok`), a path (str / os.PathLike), or a
/// `(vertices, faces)` tuple / list (a third element, e.g. `detokenize`'s report, is ignored).
pub fn source(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Source> {
    if let Ok(m) = obj.cast::<Mesh>() {
        return Ok(Source::Mesh(m.get().inner.clone()));
    }
    if let Ok(p) = obj.cast::<PointCloud>() {
        return Ok(Source::Geometry(Arc::new(Geometry::Points(
            (*p.get().inner).clone(),
        ))));
    }
    if let Some(p) = as_path(obj) {
        return Ok(Source::Path(p));
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() == 2 || t.len() == 3 {
            let m = mesh_from_arrays(&t.get_item(0)?, &t.get_item(1)?)
                .map_err(|e| prefix(obj.py(), e, what))?;
            return Ok(Source::Mesh(Arc::new(m)));
        }
    }
    Err(MeshbenchError::new_err(format!(
        "{what}: expected a meshbench.Mesh, a (vertices, faces) tuple or a path, got {}",
        obj.get_type().name()?
    )))
}

/// The mesh of `tokenize(vertices, faces)` / `check(vertices, faces)`: either two arrays, or a
/// mesh argument in the first position with `faces` omitted.
pub fn mesh_args(
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
) -> PyResult<Source> {
    match faces {
        Some(f) if !f.is_none() => Ok(Source::Mesh(Arc::new(mesh_from_arrays(vertices, f)?))),
        _ => {
            if arrays::is_array_like(vertices) {
                return Err(MeshbenchError::new_err(
                    "faces is missing: pass (vertices, faces) arrays, a meshbench.Mesh or a path",
                ));
            }
            source(vertices, "mesh")
        }
    }
}

fn prefix(py: Python<'_>, e: PyErr, what: &str) -> PyErr {
    MeshbenchError::new_err(format!("{what}: {}", e.value(py)))
}

/// Python object of a loaded file.
pub fn loaded_to_py(py: Python<'_>, loaded: mesh::io::Loaded) -> PyResult<Py<PyAny>> {
    let report = json::to_py(
        py,
        &serde_json::to_value(&loaded.report)
            .map_err(|e| MeshbenchError::new_err(e.to_string()))?,
    )?;
    Ok(match loaded.geometry {
        Geometry::Mesh(m) => Py::new(py, Mesh::from_rust(py, m, report)?)?.into_any(),
        Geometry::Points(p) => Py::new(py, PointCloud::from_rust(py, p, report)?)?.into_any(),
    })
}

/// Loads one mesh or point file, reader chosen by extension: obj, gltf, glb, ply, stl, npy (the
/// formats ``meshbench`` reads). Returns a :class:`Mesh` (vertices and faces exactly as stored:
/// polygons fan-triangulated, glTF node transforms applied, nothing welded or removed) or, for a
/// file with vertices but no faces, a :class:`PointCloud`. ``.report`` is the loader's report.
///
/// Raises ``meshbench.MeshbenchError`` (a ``ValueError``) with the CLI's message, which names the
/// file and the line or byte offset.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
    let loaded = py.detach(|| crate::guard(|| mesh::io::load(&path).map_err(|e| e.to_string())))?;
    loaded_to_py(py, loaded)
}

/// The builtin procedural corpus (the one ``meshbench`` runs on by default and
/// ``meshbench corpus builtin`` writes): a list of ``(name, Mesh)`` in corpus order.
#[pyfunction]
pub fn builtin(py: Python<'_>) -> PyResult<Vec<(String, Py<Mesh>)>> {
    mesh::builtin::corpus()
        .into_iter()
        .map(|b| {
            Ok((
                b.name,
                Py::new(py, Mesh::from_rust(py, b.mesh, py.None())?)?,
            ))
        })
        .collect()
}
