//! Per-pair evaluation: one [`PairRow`] per (ground truth, method).
//!
//! Per ground truth (loaded once, whatever the number of methods): its defect check, its surface
//! samples and its noise floor (CD/HD against a fresh sample of itself). Per prediction: the same
//! defect check, its samples, CD/HD against the ground-truth samples, and the missing-parts proxy
//! (ground-truth samples farther than τ from the prediction's surface; [`metrics::parts`]).
//!
//! Seeds: the pair seed is `seed_for(seed, stem)`, the same for every method, so all methods are
//! scored against the *same* ground-truth samples (a paired comparison). Streams inside a pair
//! are those of `metrics::distance` (0 = ground truth, 1 = prediction, 2 = ground truth again for
//! the noise floor); with `--repeats K > 1` repeat `i` uses `sub_seed(pair_seed, 100 + i)` exactly
//! as [`metrics::distance::repeats`], and the proxy uses the repeat-0 ground-truth samples.
//!
//! Two notions of manifold, both reported:
//! * `manifold` — the **paper's** sense (Table S1): no boundary edge (no hole), no
//!   self-intersecting face and no missing part;
//! * `two_manifold` — the **topological** sense (PyMeshLab `is_mesh_two_manifold`): no edge with
//!   more than two faces and no pinched vertex; holes and intersections allowed.
//!
//! Ground-truth point clouds: CD/HD and the proxy use the (normalised) cloud points directly as
//! the ground-truth samples; there is no noise floor and no ground-truth defect check.

use std::path::{Path, PathBuf};

use mesh::{Aabb, Geometry, Mesh};
use metrics::check::{check_mesh_with, CheckOptions, CheckReport};
use metrics::distance::{chamfer_hausdorff, CdHd, Normalization, PreparedSurface};
use metrics::intersection::SiMode;
use metrics::parts::{missing_parts, MissingPartsOptions};
use metrics::sampling::{seed_for, sub_seed};
use metrics::topology::TopologyOptions;
use serde::Serialize;

use crate::corpus::CorpusItem;
use crate::eval::pairing::MethodPlan;

/// Everything a pair evaluation depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalOptions {
    pub samples: usize,
    pub seed: u64,
    pub repeats: usize,
    pub normalization: Normalization,
    pub si_mode: SiMode,
    pub missing: MissingPartsOptions,
    /// Write each pair's samples to `DIR/<method>/<stem>.json`.
    pub dump_samples: Option<PathBuf>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            samples: metrics::sampling::DEFAULT_SAMPLES,
            seed: 0,
            repeats: 1,
            normalization: Normalization::PAPER,
            si_mode: SiMode::Meshlab,
            missing: MissingPartsOptions::default(),
            dump_samples: None,
        }
    }
}

/// One (ground truth, method) row. Metric fields are `None` when `status` is an error.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PairRow {
    pub method: String,
    pub stem: String,
    pub status: String,
    pub gt_file: String,
    pub pred_file: String,
    /// `mesh` or `points`.
    pub gt_kind: String,
    pub seed: u64,
    pub pred_faces: Option<usize>,
    /// Token-file predictions: tokens the decoder rejected.
    pub invalid_tokens: Option<usize>,
    pub cd: Option<f64>,
    pub hd: Option<f64>,
    pub cd_ab: Option<f64>,
    pub cd_ba: Option<f64>,
    pub hd_ab: Option<f64>,
    pub hd_ba: Option<f64>,
    /// Spread over `--repeats` (0 with one repeat).
    pub cd_std: Option<f64>,
    pub hd_std: Option<f64>,
    /// This ground truth against a fresh sample of itself (mesh ground truths only).
    pub noise_cd: Option<f64>,
    pub noise_hd: Option<f64>,
    pub boundary_edges: Option<usize>,
    pub boundary_loops: Option<usize>,
    pub non_manifold_edges: Option<usize>,
    pub non_manifold_vertices: Option<usize>,
    pub self_intersecting_faces: Option<usize>,
    pub missing_fraction: Option<f64>,
    pub missing_part: Option<bool>,
    pub has_holes: Option<bool>,
    pub has_self_intersections: Option<bool>,
    /// Paper's sense: no hole, no self-intersecting face, no missing part.
    pub manifold: Option<bool>,
    /// Topological sense: no non-manifold edge or vertex.
    pub two_manifold: Option<bool>,
    pub gt_boundary_edges: Option<usize>,
    pub gt_self_intersecting_faces: Option<usize>,
    pub tau: Option<f64>,
}

impl PairRow {
    pub fn is_ok(&self) -> bool {
        self.status == "ok"
    }
}

/// A loaded ground truth, ready to score predictions against.
pub struct GroundTruth {
    pub kind: &'static str,
    /// Per repeat: the ground-truth samples (normalised).
    pub samples: Vec<Vec<[f64; 3]>>,
    pub noise: Option<(CdHd, f64, f64)>,
    pub check: Option<CheckReport>,
    pub tau: f64,
}

fn check_options(opts: &EvalOptions) -> CheckOptions {
    CheckOptions { mode: opts.si_mode, topology: TopologyOptions::default() }
}

/// The stream seed of repeat `i` (module docs).
fn repeat_seed(pair_seed: u64, repeats: usize, i: usize) -> u64 {
    if repeats <= 1 { pair_seed } else { sub_seed(pair_seed, 100 + i as u64) }
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
}

fn normalise_cloud(points: &[[f64; 3]], norm: Normalization) -> Result<(Vec<[f64; 3]>, f64), String> {
    let b = Aabb::of_points(points).ok_or("ground-truth point cloud is empty")?;
    if !points.iter().flatten().all(|c| c.is_finite()) {
        return Err("ground-truth point cloud has a non-finite coordinate".into());
    }
    if b.overflows() {
        return Err("coordinates overflow: the ground-truth point cloud's bounding box has a non-finite size or centre".into());
    }
    match norm {
        Normalization::None => Ok((points.to_vec(), b.longest_side())),
        Normalization::LongestSide(target) => {
            let l = b.longest_side();
            if !(l > 0.0) {
                return Err("ground-truth point cloud is a single point; it cannot be normalised".into());
            }
            let c = b.center();
            let s = target / l;
            if !(s.is_finite() && s > 0.0) {
                return Err(format!("coordinates overflow: the normalisation scale factor is {s}"));
            }
            Ok((points.iter().map(|p| [0, 1, 2].map(|k| (p[k] - c[k]) * s)).collect(), target))
        }
    }
}

/// Prepares a ground truth (module docs). Errors name what is wrong (zero area, empty cloud, …).
pub fn ground_truth(geometry: &Geometry, opts: &EvalOptions, pair_seed: u64) -> Result<GroundTruth, String> {
    let k = opts.repeats.max(1);
    match geometry {
        Geometry::Mesh(m) => {
            m.validate()?;
            let g = PreparedSurface::new(m, opts.normalization).map_err(|e| e.to_string())?;
            let samples: Vec<Vec<[f64; 3]>> =
                (0..k).map(|i| g.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 0))).collect();
            let mut cds = Vec::with_capacity(k);
            let mut hds = Vec::with_capacity(k);
            let mut first = None;
            for (i, gs) in samples.iter().enumerate() {
                let again = g.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 2));
                let r = chamfer_hausdorff(gs, &again).map_err(|e| e.to_string())?;
                first.get_or_insert(r);
                cds.push(r.cd);
                hds.push(r.hd);
            }
            let (cd, _) = mean_std(&cds);
            let (hd, _) = mean_std(&hds);
            let tau = metrics::parts::tau_for(m, opts.normalization, opts.missing.tau_fraction).map_err(|e| e.to_string())?;
            Ok(GroundTruth {
                kind: "mesh",
                samples,
                noise: first.map(|f| (f, cd, hd)),
                check: Some(check_mesh_with(m, &check_options(opts))),
                tau,
            })
        }
        Geometry::Points(p) => {
            let (pts, side) = normalise_cloud(&p.points, opts.normalization)?;
            Ok(GroundTruth { kind: "points", samples: vec![pts; k], noise: None, check: None, tau: opts.missing.tau_fraction * side })
        }
    }
}

/// A loaded prediction: its mesh and, for token files, the decoder's invalid-token count.
pub struct Prediction {
    pub mesh: Mesh,
    pub invalid_tokens: Option<usize>,
}

/// Loads a prediction file: a mesh file, or (with `tokenizer`) a token file decoded by that
/// tokenizer onto the `[-1, 1]` grid. A point cloud is an error (no surface to check).
pub fn load_prediction(item: &CorpusItem, tokenizer: Option<&str>) -> Result<Prediction, String> {
    match tokenizer {
        None => match item.load()?.geometry {
            Geometry::Mesh(mesh) => Ok(Prediction { mesh, invalid_tokens: None }),
            Geometry::Points(p) => Err(format!("prediction is a point cloud ({} points), not a mesh", p.points.len())),
        },
        Some(name) => {
            let crate::corpus::ItemSource::File(path) = &item.source else {
                return Err("token predictions must be files".into());
            };
            decode_token_file(path, name)
        }
    }
}

/// Decodes one token file (`tokenize --out` dumps, golden JSON or a bare JSON array).
pub fn decode_token_file(path: &Path, tokenizer: &str) -> Result<Prediction, String> {
    use crate::table1::{by_name_or_err, dump::parse_tokens, measure};
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let input = parse_tokens(&text)?;
    let tok = by_name_or_err(tokenizer, &tokenizers::Options::default())?;
    let protocol = input.protocol.unwrap_or_default();
    let levels = match input.levels {
        Some(l) => l,
        None => measure::protocol_levels(tok.as_ref(), protocol)
            .ok_or_else(|| format!("cannot tell the grid levels of {tokenizer} tokens (the file has no `levels`)"))?,
    };
    let decoded = tok.decode(&input.tokens, levels);
    Ok(Prediction { mesh: decoded.mesh.dequantize(-1.0, 1.0), invalid_tokens: Some(decoded.invalid_tokens) })
}

/// What `--dump-samples` writes per pair (field names are read by `python-checks/`).
#[derive(Serialize)]
struct SampleDump<'a> {
    method: &'a str,
    stem: &'a str,
    seed: u64,
    samples: usize,
    normalization: String,
    gt_samples: &'a [[f64; 3]],
    pred_samples: &'a [[f64; 3]],
    cd: f64,
    hd: f64,
    cd_ab: f64,
    cd_ba: f64,
    hd_ab: f64,
    hd_ba: f64,
}

/// File name of a stem inside a dump folder (`/` of nested corpora kept as folders).
pub fn dump_path(dir: &Path, method: &str, stem: &str) -> PathBuf {
    dir.join(method).join(format!("{stem}.json"))
}

fn score(stem: &str, method: &str, gt: &GroundTruth, pred: &Prediction, opts: &EvalOptions, pair_seed: u64, row: &mut PairRow) -> Result<(), String> {
    pred.mesh.validate()?;
    let k = opts.repeats.max(1);
    let check = check_mesh_with(&pred.mesh, &check_options(opts));
    row.pred_faces = Some(pred.mesh.faces.len());
    let p = PreparedSurface::new(&pred.mesh, opts.normalization).map_err(|e| e.to_string())?;
    let mut runs = Vec::with_capacity(k);
    let mut first_pred = None;
    for (i, gs) in gt.samples.iter().enumerate() {
        let ps = p.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 1));
        runs.push(chamfer_hausdorff(gs, &ps).map_err(|e| e.to_string())?);
        if i == 0 {
            first_pred = Some(ps);
        }
    }
    let mp = missing_parts(&gt.samples[0], p.mesh(), gt.tau, opts.missing.threshold).map_err(|e| e.to_string())?;
    let pick = |f: fn(&CdHd) -> f64| mean_std(&runs.iter().map(f).collect::<Vec<_>>());
    let (cd, cd_std) = pick(|r| r.cd);
    let (hd, hd_std) = pick(|r| r.hd);
    row.cd = Some(cd);
    row.hd = Some(hd);
    row.cd_std = Some(cd_std);
    row.hd_std = Some(hd_std);
    row.cd_ab = Some(pick(|r| r.cd_ab).0);
    row.cd_ba = Some(pick(|r| r.cd_ba).0);
    row.hd_ab = Some(pick(|r| r.hd_ab).0);
    row.hd_ba = Some(pick(|r| r.hd_ba).0);
    row.boundary_edges = Some(check.boundary_edges);
    row.boundary_loops = Some(check.boundary_loops);
    row.non_manifold_edges = Some(check.non_manifold_edges);
    row.non_manifold_vertices = Some(check.non_manifold_vertices);
    row.self_intersecting_faces = Some(check.self_intersecting_faces);
    row.missing_fraction = Some(mp.fraction);
    row.missing_part = Some(mp.flagged);
    row.has_holes = Some(check.has_holes());
    row.has_self_intersections = Some(check.has_self_intersections());
    row.manifold = Some(!check.has_holes() && !check.has_self_intersections() && !mp.flagged);
    row.two_manifold = Some(check.two_manifold);
    if let Some(dir) = &opts.dump_samples {
        let r = &runs[0];
        let dump = SampleDump {
            method,
            stem,
            seed: pair_seed,
            samples: opts.samples,
            normalization: format!("{:?}", opts.normalization),
            gt_samples: &gt.samples[0],
            pred_samples: first_pred.as_deref().unwrap_or(&[]),
            cd: r.cd,
            hd: r.hd,
            cd_ab: r.cd_ab,
            cd_ba: r.cd_ba,
            hd_ab: r.hd_ab,
            hd_ba: r.hd_ba,
        };
        let path = dump_path(dir, method, stem);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        let text = serde_json::to_string(&dump).map_err(|e| e.to_string())?;
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// Evaluates one ground truth against every method (rows in method order). Never fails: a
/// ground truth that cannot be loaded or prepared gives every method's row its error, a missing
/// or broken prediction gives that row its error. Panics inside are caught per row.
pub fn evaluate_stem(stem: &str, gt_item: &CorpusItem, methods: &[MethodPlan], opts: &EvalOptions) -> Vec<PairRow> {
    let pair_seed = seed_for(opts.seed, stem);
    let base = |m: &MethodPlan| PairRow {
        method: m.input.name.clone(),
        stem: stem.to_string(),
        gt_file: gt_item.source_display(),
        pred_file: m.preds.get(stem).map(|p| p.source_display()).unwrap_or_default(),
        seed: pair_seed,
        ..Default::default()
    };
    let gt = catch(|| ground_truth(&gt_item.load()?.geometry, opts, pair_seed));
    let gt = match gt {
        Ok(g) => g,
        Err(e) => {
            return methods.iter().map(|m| PairRow { status: format!("error: ground truth {}: {e}", gt_item.source_display()), ..base(m) }).collect();
        }
    };
    methods
        .iter()
        .map(|m| {
            let mut row = base(m);
            row.gt_kind = gt.kind.to_string();
            row.tau = Some(gt.tau);
            if let Some((_, cd, hd)) = gt.noise {
                row.noise_cd = Some(cd);
                row.noise_hd = Some(hd);
            }
            if let Some(c) = &gt.check {
                row.gt_boundary_edges = Some(c.boundary_edges);
                row.gt_self_intersecting_faces = Some(c.self_intersecting_faces);
            }
            let Some(item) = m.preds.get(stem) else {
                row.status = format!("error: no {} prediction for this ground truth", m.input.name);
                return row;
            };
            let mut scored = row.clone();
            let result = catch(|| {
                let pred = load_prediction(item, m.input.tokenizer.as_deref())?;
                scored.invalid_tokens = pred.invalid_tokens;
                score(stem, &m.input.name, &gt, &pred, opts, pair_seed, &mut scored)
            });
            match result {
                Ok(()) => PairRow { status: "ok".into(), ..scored },
                Err(e) => {
                    let e = if e.contains(&row.pred_file) { e } else { format!("{}: {e}", row.pred_file) };
                    PairRow { status: format!("error: {e}"), invalid_tokens: scored.invalid_tokens, ..row }
                }
            }
        })
        .collect()
}

fn catch<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(format!(
            "panic: {}",
            p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default()
        )),
    }
}
