//! `sample_surface`, `chamfer_hausdorff`, `evaluate`, `evaluate_many`: the eval protocol of
//! `meshbench eval` through `metrics::pair` (no harness code in the wheel).

use std::sync::Arc;

use metrics::distance::{chamfer_hausdorff as cd_hd, normalize_mesh, Normalization};
use metrics::pair::{evaluate_pair, AlignMode, GtSamples, NormFrame, PairFigures, PairOptions};
use metrics::parts::MissingPartsOptions;
use metrics::sampling::{sample_surface as sample, seed_for};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::geometry::{self, Source};
use crate::{arrays, batch, check, json, MeshbenchError};

/// `norm`: a half-side (0.95 = the paper's [-0.95, 0.95]) or None (no normalisation).
fn normalization(norm: Option<f64>) -> PyResult<Normalization> {
    match norm {
        None => Ok(Normalization::None),
        Some(h) if h.is_finite() && h > 0.0 => Ok(Normalization::LongestSide(2.0 * h)),
        Some(h) => Err(MeshbenchError::new_err(format!(
            "norm {h}: expected a positive half-side such as 0.95, 0.5, 1.0, or None"
        ))),
    }
}

/// ``n`` points drawn uniformly by area from the surface (trimesh's sampler: area-weighted face
/// choice, folded parallelogram), deterministic in ``seed`` (PCG-64; numpy's stream is not
/// reproduced). ``norm`` (a half-side such as 0.95, or None = the coordinates as given) first
/// centres the mesh on the box of its referenced vertices and scales its longest side to
/// 2·norm, as the eval protocol does. Returns float64 (n, 3).
#[pyfunction]
#[pyo3(signature = (vertices, faces=None, n=1024, seed=0, norm=None))]
pub fn sample_surface(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    n: usize,
    seed: u64,
    norm: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let src = geometry::mesh_args(vertices, faces)?;
    let norm = normalization(norm)?;
    let pts = py.detach(|| {
        crate::guard(|| {
            let m = src.mesh()?;
            let m = normalize_mesh(&m, norm).map_err(|e| e.to_string())?;
            sample(&m, n, seed).map_err(|e| e.to_string())
        })
    })?;
    arrays::f64_rows(py, &pts)
}

/// Chamfer and Hausdorff distances between two point sets (float (N, 3) and (M, 3)), with the
/// paper's conventions: ``cd`` = mean over a of the distance to the nearest b + mean over b of
/// the distance to the nearest a (sum of the two means, unsquared L2); ``hd`` = the larger of
/// the two directed maxima. Exact nearest neighbours (equal to scipy's cKDTree).
/// Returns ``(cd, hd, cd_a_to_b, cd_b_to_a)``.
#[pyfunction]
pub fn chamfer_hausdorff(
    py: Python<'_>,
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
) -> PyResult<(f64, f64, f64, f64)> {
    let a = arrays::points(a, "a", false)?;
    let b = arrays::points(b, "b", false)?;
    let r = py.detach(|| crate::guard(|| cd_hd(&a, &b).map_err(|e| e.to_string())))?;
    Ok((r.cd, r.hd, r.cd_ab, r.cd_ba))
}

/// One pair, ready to score off the GIL.
pub struct Pair {
    gt: Source,
    pred: Source,
    invalid_tokens: Option<usize>,
    seed: u64,
}

impl batch::Labelled for Pair {
    fn labelled(&self, message: String) -> String {
        message
    }
}

fn invalid_tokens_of(pred: &Bound<'_, PyAny>) -> Option<usize> {
    let t = pred.cast::<PyTuple>().ok()?;
    if t.len() != 3 {
        return None;
    }
    t.get_item(2)
        .ok()?
        .cast::<PyDict>()
        .ok()?
        .get_item("invalid_tokens")
        .ok()??
        .extract()
        .ok()
}

fn pair(
    gt: &Bound<'_, PyAny>,
    pred: &Bound<'_, PyAny>,
    seed: u64,
    stem: Option<&str>,
) -> PyResult<Pair> {
    Ok(Pair {
        gt: geometry::source(gt, "gt")?,
        pred: geometry::source(pred, "pred")?,
        invalid_tokens: invalid_tokens_of(pred),
        seed: stem.map_or(seed, |s| seed_for(seed, s)),
    })
}

fn score(p: &Pair, opts: &PairOptions) -> Result<PairFigures, String> {
    let gt = p.gt.geometry().map_err(|e| format!("ground truth: {e}"))?;
    let pred: Arc<mesh::Mesh> = match &p.pred {
        Source::Mesh(m) => m.clone(),
        other => match &*other.geometry().map_err(|e| format!("prediction: {e}"))? {
            mesh::Geometry::Mesh(m) => Arc::new(m.clone()),
            mesh::Geometry::Points(c) => {
                return Err(format!(
                    "prediction is a point cloud ({} points), not a mesh",
                    c.points.len()
                ))
            }
        },
    };
    evaluate_pair(&gt, &pred, opts, p.seed).map_err(|e| match &p.pred {
        Source::Path(path) if !e.starts_with("ground truth") => format!("{}: {e}", path.display()),
        _ => e,
    })
}

fn row(py: Python<'_>, s: PairFigures, invalid_tokens: Option<usize>) -> PyResult<Py<PyAny>> {
    let d = json::ser_to_py(py, &s)?;
    d.bind(py).set_item("invalid_tokens", invalid_tokens)?;
    Ok(d)
}

/// The eval options of the keyword arguments (the CLI's flags of the same names).
struct EvalKwargs<'a> {
    samples: usize,
    repeats: usize,
    norm: Option<f64>,
    si_mode: &'a str,
    tau: f64,
    missing_threshold: f64,
    gt_samples: Option<&'a Bound<'a, PyAny>>,
    norm_frame: &'a str,
    align: &'a str,
    weld: &'a str,
}

impl EvalKwargs<'_> {
    fn options(&self) -> PyResult<PairOptions> {
        if !(self.tau > 0.0 && self.tau.is_finite() && (0.0..1.0).contains(&self.missing_threshold)) {
            return Err(MeshbenchError::new_err("tau must be positive and missing_threshold in [0, 1)"));
        }
        if self.samples == 0 || self.repeats == 0 {
            return Err(MeshbenchError::new_err("samples and repeats must be at least 1"));
        }
        let gt_samples = match self.gt_samples {
            None => GtSamples::SameAsPrediction,
            Some(v) => match v.extract::<usize>() {
                Ok(n) if n > 0 => GtSamples::Count(n),
                _ => match v.extract::<String>() {
                    Ok(s) if s == "all" => GtSamples::All,
                    _ => return Err(MeshbenchError::new_err("gt_samples: expected a positive count, \"all\" or None")),
                },
            },
        };
        Ok(PairOptions {
            samples: self.samples,
            repeats: self.repeats,
            normalization: normalization(self.norm)?,
            si_mode: check::si_mode(self.si_mode)?,
            missing: MissingPartsOptions { tau_fraction: self.tau, threshold: self.missing_threshold },
            gt_samples,
            norm_frame: self.norm_frame.parse::<NormFrame>().map_err(MeshbenchError::new_err)?,
            align: self.align.parse::<AlignMode>().map_err(MeshbenchError::new_err)?,
            weld: check::weld_mode(self.weld)?,
        })
    }
}

/// Scores one prediction against its ground truth with the protocol of ``meshbench eval``
/// (Tables 2, S1, S2) and returns the figures of that pair's row as a dict: ``cd``, ``hd``
/// (and the directed ``cd_ab``, ``cd_ba``, ``hd_ab``, ``hd_ba``, the spread ``cd_std``,
/// ``hd_std`` over ``repeats``), the ground truth's noise floor ``noise_cd``, ``noise_hd``, the
/// prediction's defects (``boundary_edges``, ``boundary_loops``, ``non_manifold_edges``,
/// ``non_manifold_vertices``, ``self_intersecting_faces``), the missing-parts proxy
/// (``missing_fraction``, ``missing_part``, ``tau``), the rates' flags (``has_holes``,
/// ``has_self_intersections``, ``manifold`` in the paper's sense, ``two_manifold`` in the
/// topological one), the frame checks (``align``, ``align_best``, ``cd_best_align``,
/// ``axis_mismatch``, ``scale_ratio``, ``scale_mismatch``), the ground truth's side (``gt_kind``,
/// ``gt_points``, ``gt_samples``, ``gt_boundary_edges``, ``gt_self_intersecting_faces``),
/// ``seed``, ``pred_faces``, ``invalid_tokens``. Keys and values are those of the CLI's
/// ``rows.csv`` (the directed distances are ``cd_gt_to_pred``, ``cd_pred_to_gt``,
/// ``hd_gt_to_pred``, ``hd_pred_to_gt``).
///
/// ``gt`` is a :class:`Mesh`, :class:`PointCloud`, ``(vertices, faces)`` or a path; ``pred`` a
/// :class:`Mesh`, ``(vertices, faces)``, a path, or the tuple :func:`detokenize` returns (its
/// ``invalid_tokens`` are carried into the row). Options are ``meshbench eval``'s: ``samples``
/// per surface, ``seed`` and ``stem`` (the pair seed is ``seed_for(seed, stem)`` as in the CLI,
/// or ``seed`` itself without a stem), ``repeats``, ``norm`` (half-side; None = no
/// normalisation), ``si_mode``, ``tau`` (fraction of the normalised side), ``missing_threshold``,
/// ``gt_samples`` (a count, ``"all"``, or None = ``samples``), ``norm_frame`` (``"each"`` or
/// ``"gt"``), ``align`` (``"none"`` or ``"search"``), ``weld`` (as :func:`check`).
#[pyfunction]
#[pyo3(signature = (gt, pred, samples=1024, seed=0, stem=None, repeats=1, norm=Some(0.95), si_mode="meshlab", tau=0.05, missing_threshold=0.02, gt_samples=None, norm_frame="each", align="none", weld="exact"))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    gt: &Bound<'_, PyAny>,
    pred: &Bound<'_, PyAny>,
    samples: usize,
    seed: u64,
    stem: Option<&str>,
    repeats: usize,
    norm: Option<f64>,
    si_mode: &str,
    tau: f64,
    missing_threshold: f64,
    gt_samples: Option<&Bound<'_, PyAny>>,
    norm_frame: &str,
    align: &str,
    weld: &str,
) -> PyResult<Py<PyAny>> {
    let opts = EvalKwargs { samples, repeats, norm, si_mode, tau, missing_threshold, gt_samples, norm_frame, align, weld }.options()?;
    let p = pair(gt, pred, seed, stem)?;
    let s = py.detach(|| crate::guard(|| score(&p, &opts)))?;
    row(py, s, p.invalid_tokens)
}

/// :func:`evaluate` over many ``(gt, pred)`` pairs in parallel off the GIL; rows (dicts) in
/// input order, identical for every ``threads``. ``stems`` (one per pair) gives each pair the
/// CLI's seed ``seed_for(seed, stem)``. ``on_error`` as in :func:`tokenize_many`.
#[pyfunction]
#[pyo3(signature = (pairs, samples=1024, seed=0, stems=None, repeats=1, norm=Some(0.95), si_mode="meshlab", tau=0.05, missing_threshold=0.02, gt_samples=None, norm_frame="each", align="none", weld="exact", threads=None, on_error="raise"))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_many(
    py: Python<'_>,
    pairs: &Bound<'_, PyAny>,
    samples: usize,
    seed: u64,
    stems: Option<Vec<String>>,
    repeats: usize,
    norm: Option<f64>,
    si_mode: &str,
    tau: f64,
    missing_threshold: f64,
    gt_samples: Option<&Bound<'_, PyAny>>,
    norm_frame: &str,
    align: &str,
    weld: &str,
    threads: Option<usize>,
    on_error: &str,
) -> PyResult<Vec<Py<PyAny>>> {
    let opts = EvalKwargs { samples, repeats, norm, si_mode, tau, missing_threshold, gt_samples, norm_frame, align, weld }.options()?;
    let mode = batch::OnError::parse(on_error)?;
    let mut items = Vec::new();
    for (i, p) in pairs.try_iter()?.enumerate() {
        let p = p?;
        let t = p.cast::<PyTuple>().map_err(|_| {
            MeshbenchError::new_err(format!("pair {i}: expected a (gt, pred) tuple"))
        })?;
        if t.len() != 2 {
            return Err(MeshbenchError::new_err(format!(
                "pair {i}: expected a (gt, pred) tuple, got {} items",
                t.len()
            )));
        }
        let stem = match &stems {
            Some(s) => Some(
                s.get(i)
                    .ok_or_else(|| {
                        MeshbenchError::new_err(format!(
                            "stems has fewer entries than pairs ({})",
                            s.len()
                        ))
                    })?
                    .as_str(),
            ),
            None => None,
        };
        items.push(pair(&t.get_item(0)?, &t.get_item(1)?, seed, stem)?);
    }
    if let Some(s) = &stems {
        if s.len() != items.len() {
            return Err(MeshbenchError::new_err(format!(
                "stems has {} entries for {} pairs",
                s.len(),
                items.len()
            )));
        }
    }
    let results = py.detach(|| {
        batch::run(&items, threads, |p| {
            score(p, &opts).map(|s| (s, p.invalid_tokens))
        })
    })?;
    batch::collect(py, results, mode, |py, (s, inv)| row(py, s, inv))
}
