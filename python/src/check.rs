//! `check`, `check_many`, `self_intersecting_faces`: the defect checks of `meshbench check`.

use metrics::check::{check_mesh_with, CheckOptions, CheckReport};
use metrics::intersection::{self_intersections, SiMode};
use metrics::topology::{prepare, TopologyOptions, WeldMode};
use pyo3::prelude::*;
use serde::Serialize;

use crate::geometry::{self, Source};
use crate::{arrays, batch, json, MeshbenchError};

pub fn si_mode(s: &str) -> PyResult<SiMode> {
    s.parse::<SiMode>().map_err(MeshbenchError::new_err)
}

/// `weld=` as the CLI's `--weld`: `"exact"` (default), `"none"` (`--no-weld`), `"pymeshlab"`
/// (PyMeshLab's load + `meshing_merge_close_vertices`), `"pymeshlab-compat"` (`--pymeshlab-compat`).
pub fn weld_mode(weld: &str) -> PyResult<WeldMode> {
    weld.parse::<WeldMode>().map_err(MeshbenchError::new_err)
}

pub fn topology(weld: &str) -> PyResult<TopologyOptions> {
    Ok(weld_mode(weld)?.topology())
}

fn check_options(si_mode: &str, weld: &str, pairs: bool) -> PyResult<(CheckOptions, WeldMode)> {
    let weld = weld_mode(weld)?;
    Ok((CheckOptions { mode: self::si_mode(si_mode)?, topology: weld.topology(), pairs, ..CheckOptions::default() }, weld))
}

/// The record of `check --json` without `file` and `status`: the report's fields in its order,
/// then `weld` (serialised exactly as the CLI's `ReportFields`).
#[derive(Serialize)]
struct Record<'a> {
    #[serde(flatten)]
    report: &'a CheckReport,
    weld: &'static str,
}

fn to_dict(
    py: Python<'_>,
    mut r: CheckReport,
    weld: WeldMode,
    pairs: bool,
) -> PyResult<Py<PyAny>> {
    if !pairs {
        r.self_intersecting_pairs.clear();
    }
    json::ser_to_py(
        py,
        &Record {
            report: &r,
            weld: weld.name(),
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
/// ``two_manifold``, then ``si_mode``, ``vertices_after_weld``, ``vertices_merged``, ``faces_dropped_repeated_index``,
/// ``components_vertex``, ``pymeshlab_holes``, ``euler_characteristic``, ``genus``,
/// ``orientation_consistent``, ``orientable``, ``closed_and_oriented``, the SI budget keys, ``weld`` (the mode name; and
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
    let (opts, weld) = check_options(si_mode, weld, pairs)?;
    let r = py.detach(|| {
        crate::guard(|| check_source(&src, &opts).map_err(|e| batch::with_label(&src, e)))
    })?;
    to_dict(py, r, weld, pairs)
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
    let (opts, weld) = check_options(si_mode, weld, pairs)?;
    let mode = batch::OnError::parse(on_error)?;
    let results = py.detach(|| batch::run(&sources, threads, |src| check_source(src, &opts)))?;
    batch::collect(py, results, mode, |py, r| to_dict(py, r, weld, pairs))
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
            let distinct = |f: [u32; 3]| f[0] != f[1] && f[1] != f[2] && f[0] != f[2];
            let mut kept: Vec<u32> = (0..m.faces.len() as u32)
                .filter(|&i| !topo.drop_repeated_index_faces || distinct(m.faces[i as usize]))
                .collect();
            if topo.merge_close {
                // The merge drops, in order, the faces that then repeat an index.
                let loaded = mesh::Mesh { positions: m.positions.clone(), faces: kept.iter().map(|&i| m.faces[i as usize]).collect() };
                let r = mesh::prep::merge_close::merge_close_vertices(&loaded, mesh::prep::merge_close::default_threshold(&loaded));
                let remapped = |f: [u32; 3]| f.map(|v| r.remap[v as usize]);
                kept.retain(|&i| distinct(remapped(m.faces[i as usize])));
            }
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
