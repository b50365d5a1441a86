//! Per-pair evaluation for `meshbench eval`: one [`PairRow`] per (ground truth, prediction).
//!
//! The protocol itself (frames, permutation search, sampling, distances, defect checks, the
//! missing-parts proxy, seeds) is [`metrics::pair`]; this module adds what a command needs
//! around it: loading the files (a token-file prediction is decoded first), the method and file
//! names of a row, the pair seed of a ground truth's stem, the per-row status when something
//! fails (caught per row, panics included), and `--dump-samples`.
//!
//! Seeds: the pair seed is `seed_for(seed, key)` with the ground truth's key (its stem), the same
//! for every prediction of it, so all methods are scored against the *same* ground-truth samples.

use std::path::{Path, PathBuf};

use mesh::io::LoadOptions;
use mesh::{Geometry, Mesh};
use metrics::pair::{self, GroundTruth, GtFigures, PairOptions, PairScore, Scored};
use metrics::sampling::seed_for;
use serde::Serialize;

use crate::batch::catch;
use crate::corpus::CorpusItem;
use crate::eval::pairing::{GtGroup, Method, MethodPlan, PairSpec};

/// Everything an eval run depends on: the protocol's options and the command's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalOptions {
    pub pair: PairOptions,
    pub seed: u64,
    /// Write each pair's samples to `DIR/<method>/<stem>.json`.
    pub dump_samples: Option<PathBuf>,
    /// Format options of the loaders (`--npz-key`).
    pub load: LoadOptions,
    /// Append the Nautilus paper's rows to the tables (`--paper-rows nautilus`).
    pub paper_rows: bool,
}

/// One (ground truth, prediction) row. Metric fields are `None` when `status` is an error.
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
    /// Points in a ground-truth cloud file (clouds only).
    pub gt_points: Option<usize>,
    /// Ground-truth points CD/HD used (`--gt-samples`).
    pub gt_samples: Option<usize>,
    pub pred_faces: Option<usize>,
    /// Token-file predictions: tokens the decoder rejected.
    pub invalid_tokens: Option<usize>,
    /// The pair list's `transform`, applied first (empty = none).
    pub transform: String,
    pub cd: Option<f64>,
    pub hd: Option<f64>,
    /// Mean distance from each ground-truth sample to the nearest prediction sample (accuracy of
    /// coverage: high when parts are missing).
    pub cd_gt_to_pred: Option<f64>,
    /// Mean distance from each prediction sample to the nearest ground-truth sample (high when the
    /// prediction has extra geometry).
    pub cd_pred_to_gt: Option<f64>,
    pub hd_gt_to_pred: Option<f64>,
    pub hd_pred_to_gt: Option<f64>,
    /// Spread over `--repeats` (0 with one repeat).
    pub cd_std: Option<f64>,
    pub hd_std: Option<f64>,
    /// This ground truth against a fresh sample of itself (mesh ground truths only).
    pub noise_cd: Option<f64>,
    pub noise_hd: Option<f64>,
    /// The signed axis permutation applied (`xyz` = none).
    pub align: String,
    /// The best of the 48 permutations on the coarse sample, and the CD (full samples, repeat 0)
    /// under it.
    pub align_best: String,
    pub cd_best_align: Option<f64>,
    /// The best permutation beats the identity by a clear margin ([`AXIS_MISMATCH_RATIO`]).
    pub axis_mismatch: Option<bool>,
    /// Prediction box diagonal / ground-truth box diagonal (raw coordinates, after `transform`).
    pub scale_ratio: Option<f64>,
    /// `scale_ratio` outside [`SCALE_RATIO_RANGE`].
    pub scale_mismatch: Option<bool>,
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

    /// The ground-truth columns.
    fn set_gt(&mut self, g: &GtFigures) {
        self.gt_kind = g.gt_kind.clone();
        self.gt_points = g.gt_points;
        self.gt_samples = g.gt_samples;
        self.noise_cd = g.noise_cd;
        self.noise_hd = g.noise_hd;
        self.gt_boundary_edges = g.gt_boundary_edges;
        self.gt_self_intersecting_faces = g.gt_self_intersecting_faces;
        self.tau = Some(g.tau);
    }

    /// The prediction columns.
    fn set_score(&mut self, s: &PairScore) {
        self.pred_faces = Some(s.pred_faces);
        self.cd = Some(s.cd);
        self.hd = Some(s.hd);
        self.cd_gt_to_pred = Some(s.cd_gt_to_pred);
        self.cd_pred_to_gt = Some(s.cd_pred_to_gt);
        self.hd_gt_to_pred = Some(s.hd_gt_to_pred);
        self.hd_pred_to_gt = Some(s.hd_pred_to_gt);
        self.cd_std = Some(s.cd_std);
        self.hd_std = Some(s.hd_std);
        self.align = s.align.clone();
        self.align_best = s.align_best.clone();
        self.cd_best_align = Some(s.cd_best_align);
        self.axis_mismatch = Some(s.axis_mismatch);
        self.scale_ratio = Some(s.scale_ratio);
        self.scale_mismatch = Some(s.scale_mismatch);
        self.boundary_edges = Some(s.boundary_edges);
        self.boundary_loops = Some(s.boundary_loops);
        self.non_manifold_edges = Some(s.non_manifold_edges);
        self.non_manifold_vertices = Some(s.non_manifold_vertices);
        self.self_intersecting_faces = Some(s.self_intersecting_faces);
        self.missing_fraction = Some(s.missing_fraction);
        self.missing_part = Some(s.missing_part);
        self.has_holes = Some(s.has_holes);
        self.has_self_intersections = Some(s.has_self_intersections);
        self.manifold = Some(s.manifold);
        self.two_manifold = Some(s.two_manifold);
    }
}

/// A loaded prediction: its mesh and, for token files, the decoder's invalid-token count.
pub struct Prediction {
    pub mesh: Mesh,
    pub invalid_tokens: Option<usize>,
}

/// Loads a prediction file: a mesh file, or (with `tokenizer`) a token file decoded by that
/// tokenizer onto the `[-1, 1]` grid. A point cloud is an error (no surface to check).
pub fn load_prediction(item: &CorpusItem, tokenizer: Option<&str>, load: &LoadOptions) -> Result<Prediction, String> {
    match tokenizer {
        None => match item.load_with(load)?.geometry {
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
    norm_frame: String,
    align: String,
    gt_samples: &'a [[f64; 3]],
    pred_samples: &'a [[f64; 3]],
    cd: f64,
    hd: f64,
    cd_gt_to_pred: f64,
    cd_pred_to_gt: f64,
    hd_gt_to_pred: f64,
    hd_pred_to_gt: f64,
}

/// File name of a stem inside a dump folder (`/` of nested corpora kept as folders).
pub fn dump_path(dir: &Path, method: &str, stem: &str) -> PathBuf {
    dir.join(method).join(format!("{stem}.json"))
}

/// Writes one pair's `--dump-samples` file.
fn dump(dir: &Path, method: &str, stem: &str, gt: &GroundTruth, scored: &Scored, opts: &EvalOptions, pair_seed: u64) -> Result<(), String> {
    let r = &scored.first_repeat;
    let dump = SampleDump {
        method,
        stem,
        seed: pair_seed,
        samples: opts.pair.samples,
        normalization: format!("{:?}", opts.pair.normalization),
        norm_frame: opts.pair.norm_frame.name().to_string(),
        align: scored.score.align.clone(),
        gt_samples: &gt.samples[0],
        pred_samples: &scored.pred_samples,
        cd: r.cd,
        hd: r.hd,
        cd_gt_to_pred: r.cd_ab,
        cd_pred_to_gt: r.cd_ba,
        hd_gt_to_pred: r.hd_ab,
        hd_pred_to_gt: r.hd_ba,
    };
    let path = dump_path(dir, method, stem);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    let text = serde_json::to_string(&dump).map_err(|e| e.to_string())?;
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Evaluates one ground truth against every prediction of its group (rows in pair order). Never
/// fails: a ground truth that cannot be loaded or prepared gives every row its error, a broken
/// prediction gives its row its error. Panics inside are caught per row.
pub fn evaluate_group(group: &GtGroup, methods: &[Method], opts: &EvalOptions) -> Vec<PairRow> {
    let pair_seed = seed_for(opts.seed, &group.key);
    let gt = catch(|| pair::ground_truth(&group.gt.load_with(&opts.load)?.geometry, &opts.pair, pair_seed));
    group.pairs.iter().map(|spec| evaluate_pair(spec, &methods[spec.method], &group.gt, &gt, opts, pair_seed)).collect()
}

fn evaluate_pair(spec: &PairSpec, method: &Method, gt_item: &CorpusItem, gt: &Result<GroundTruth, String>, opts: &EvalOptions, pair_seed: u64) -> PairRow {
    let mut row = PairRow {
        method: method.name.clone(),
        stem: spec.stem.clone(),
        gt_file: gt_item.source_display(),
        pred_file: spec.pred.source_display(),
        seed: pair_seed,
        transform: spec.transform.map(|t| t.to_string()).unwrap_or_default(),
        ..Default::default()
    };
    let gt = match gt {
        Ok(g) => g,
        Err(e) => {
            let e = if e.contains(&row.gt_file) { e.clone() } else { format!("{}: {e}", row.gt_file) };
            row.status = format!("error: ground truth {e}");
            return row;
        }
    };
    row.set_gt(&gt.figures());
    let mut scored = row.clone();
    let result = catch(|| {
        let pred = load_prediction(&spec.pred, method.tokenizer.as_deref(), &opts.load)?;
        scored.invalid_tokens = pred.invalid_tokens;
        let s = pair::score(gt, &pred.mesh, spec.transform.as_ref(), &opts.pair, pair_seed)?;
        scored.set_score(&s.score);
        match &opts.dump_samples {
            Some(dir) => dump(dir, &method.name, &spec.stem, gt, &s, opts, pair_seed),
            None => Ok(()),
        }
    });
    match result {
        Ok(()) => PairRow { status: "ok".into(), ..scored },
        Err(e) => {
            // Loader errors already name the file; others get it once.
            let e = if e.contains(&row.pred_file) { e } else { format!("{}: {e}", row.pred_file) };
            PairRow { status: format!("error: {e}"), invalid_tokens: scored.invalid_tokens, ..row }
        }
    }
}

/// One ground truth and the predictions of `stem` the methods have (pairs in method order), with
/// the methods the pairs index.
pub fn stem_group(stem: &str, gt_item: &CorpusItem, methods: &[MethodPlan]) -> (GtGroup, Vec<Method>) {
    let infos: Vec<Method> = methods.iter().map(|m| Method { name: m.input.name.clone(), tokenizer: m.input.tokenizer.clone() }).collect();
    let group = GtGroup {
        key: stem.to_string(),
        gt: gt_item.clone(),
        pairs: methods
            .iter()
            .enumerate()
            .filter_map(|(i, m)| m.preds.get(stem).map(|p| PairSpec { method: i, stem: stem.to_string(), pred: p.clone(), transform: None }))
            .collect(),
    };
    (group, infos)
}

/// The suites' form: one ground truth against every method's prediction of `stem` (rows in
/// method order); a method without a prediction gets an error row (a failure there).
pub fn evaluate_stem(stem: &str, gt_item: &CorpusItem, methods: &[MethodPlan], opts: &EvalOptions) -> Vec<PairRow> {
    let (group, infos) = stem_group(stem, gt_item, methods);
    let mut scored = evaluate_group(&group, &infos, opts).into_iter();
    methods
        .iter()
        .map(|m| {
            if m.preds.contains_key(stem) {
                scored.next().expect("one row per pair")
            } else {
                PairRow {
                    method: m.input.name.clone(),
                    stem: stem.to_string(),
                    status: format!("error: no {} prediction for this ground truth", m.input.name),
                    gt_file: gt_item.source_display(),
                    seed: seed_for(opts.seed, stem),
                    ..Default::default()
                }
            }
        })
        .collect()
}
