//! `check`, `check_many`, `self_intersecting_faces`: the defect checks of `meshbench check`.

use metrics::check::{check_mesh_with, CheckOptions, CheckReport};
use metrics::intersection::{self_intersections, SiMode};
use metrics::topology::{prepare, TopologyOptions};
use pyo3::prelude::*;
use serde::Serialize;

use crate::geometry::{self, Source};
use crate::{arrays, batch, json, MeshbenchError};

pub fn si_mode(s: &str) -> PyResult<SiMode> {
    s.parse::<SiMode>().map_err(MeshbenchError::new_err)
}

/// `weld="exact"` (the CLI default), `"none"` (`--no-weld`), `"pymeshlab"` (`--pymeshlab-compat`).
pub fn topology(weld: &str) -> PyResult<TopologyOptions> {
    match weld {
        "exact" => Ok(TopologyOptions {
            weld: true,
            drop_repeated_index_faces: false,
        }),
        "none" => Ok(TopologyOptions {
            weld: false,
            drop_repeated_index_faces: false,
        }),
        "pymeshlab" => Ok(TopologyOptions::PYMESHLAB),
        other => Err(MeshbenchError::new_err(format!(
            "unknown weld {other:?} (expected exact, none or pymeshlab)"
        ))),
    }
}

/// The record of `check --json` without `file` and `status`: the report's fields in its order,
/// then `weld` (serialised exactly as the CLI's `ReportFields`).
#[derive(Serialize)]
struct Record<'a> {
    #[serde(flatten)]
    report: &'a CheckReport,
    weld: bool,
}

fn to_dict(
    py: Python<'_>,
    mut r: CheckReport,
    opts: &CheckOptions,
    pairs: bool,
) -> PyResult<Py<PyAny>> {
    if !pairs {
        r.self_intersecting_pairs.clear();
    }
    json::ser_to_py(
        py,
        &Record {
            report: &r,
            weld: opts.topology.weld,
        },
    )
}

fn check_source(src: &Source, opts: &CheckOptions) -> Result<CheckReport, String> {
    let m = src.mesh().map_err(|e| format!("{e} to check"))?;
    Ok(check_mesh_with(&m, opts))
}

/// Every defect check of ``meshbench check`` on one mesh (``(vertices, faces)`` arrays, or a
/// :class:`Mesh` / path as the first argument). Returns a dict with the keys of
/// ``meshbench check --json`` (without ``file`` and ``status``): ``faces``, ``vertices``,
/// ``boundary_edges``, ``boundary_loops``, ``non_manifold_edges``, ``non_manifold_vertices``,
/// ``components``, ``degenerate_faces``, ``duplicate_faces``, ``self_intersecting_faces``,
/// ``two_manifold``, then ``si_mode``, ``welded_vertices``, ``faces_dropped_repeated_index``,
/// ``components_vertex``, ``pymeshlab_holes``, ``euler_characteristic``, ``genus``,
/// ``orientation_consistent``, ``orientable``, ``closed_and_oriented``, ``weld`` (and
/// ``self_intersecting_pairs`` with ``pairs=True`` when there are any).
///
/// ``si_mode="meshlab"`` reproduces PyMeshLab's self-intersection selection, ``"exact"`` CGAL's
/// semantics. ``weld="exact"`` merges bit-identical positions first (the CLI default),
/// ``"none"`` counts by the given indices (``--no-weld``), ``"pymeshlab"`` drops faces that
/// repeat an index and does not weld (``--pymeshlab-compat``).
#[pyfunction]
#[pyo3(signature = (vertices, faces=None, si_mode="meshlab", weld="exact", pairs=false))]
pub fn check(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    si_mode: &str,
    weld: &str,
    pairs: bool,
) -> PyResult<Py<PyAny>> {
    let src = geometry::mesh_args(vertices, faces)?;
    let opts = CheckOptions {
        mode: self::si_mode(si_mode)?,
        topology: topology(weld)?,
    };
    let r = py.detach(|| {
        crate::guard(|| check_source(&src, &opts).map_err(|e| batch::with_label(&src, e)))
    })?;
    to_dict(py, r, &opts, pairs)
}

/// :func:`check` over many meshes (:class:`Mesh`, ``(vertices, faces)`` tuples or paths) in
/// parallel off the GIL; dicts in input order, identical for every ``threads``. ``on_error`` as
/// in :func:`tokenize_many`.
#[pyfunction]
#[pyo3(signature = (meshes, si_mode="meshlab", weld="exact", pairs=false, threads=None, on_error="raise"))]
pub fn check_many(
    py: Python<'_>,
    meshes: &Bound<'_, PyAny>,
    si_mode: &str,
    weld: &str,
    pairs: bool,
    threads: Option<usize>,
    on_error: &str,
) -> PyResult<Vec<Py<PyAny>>> {
    let sources = batch::sources(meshes)?;
    let opts = CheckOptions {
        mode: self::si_mode(si_mode)?,
        topology: topology(weld)?,
    };
    let mode = batch::OnError::parse(on_error)?;
    let results = py.detach(|| batch::run(&sources, threads, |src| check_source(src, &opts)))?;
    batch::collect(py, results, mode, |py, r| to_dict(py, r, &opts, pairs))
}

/// Ids (int64, ascending, in the given face order) of the faces that intersect another face,
/// with the same preparation and semantics as :func:`check` (``len`` of the result equals its
/// ``self_intersecting_faces``).
#[pyfunction]
#[pyo3(signature = (vertices, faces=None, si_mode="meshlab", weld="exact"))]
pub fn self_intersecting_faces(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    si_mode: &str,
    weld: &str,
) -> PyResult<Py<PyAny>> {
    let src = geometry::mesh_args(vertices, faces)?;
    let mode = self::si_mode(si_mode)?;
    let topo = topology(weld)?;
    let ids = py.detach(|| {
        crate::guard(|| {
            let m = src
                .mesh()
                .map_err(|e| batch::with_label(&src, format!("{e} to check")))?;
            // Face ids of the prepared mesh -> input ids (only the pymeshlab preparation drops faces).
            let kept: Vec<u32> = (0..m.faces.len() as u32)
                .filter(|&i| {
                    let f = m.faces[i as usize];
                    !topo.drop_repeated_index_faces
                        || (f[0] != f[1] && f[1] != f[2] && f[0] != f[2])
                })
                .collect();
            let (prepared, _, _) = prepare(&m, &topo);
            let si = self_intersections(&prepared, mode);
            let mut hit = vec![false; prepared.faces.len()];
            for &(i, j) in &si.pairs {
                hit[i as usize] = true;
                hit[j as usize] = true;
            }
            Ok(hit
                .iter()
                .enumerate()
                .filter(|(_, &h)| h)
                .map(|(i, _)| i64::from(kept[i]))
                .collect::<Vec<i64>>())
        })
    })?;
    arrays::i64_vec(py, ids)
}
