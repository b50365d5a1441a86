//! Per-pair evaluation: one [`PairRow`] per (ground truth, prediction).
//!
//! Per ground truth (loaded once, whatever the number of predictions): its defect check, its
//! surface samples and its noise floor (CD/HD against a fresh sample of itself). Per prediction:
//! the same defect check, its samples, CD/HD against the ground-truth samples, and the
//! missing-parts proxy (ground-truth samples farther than τ from the prediction's surface;
//! [`metrics::parts`]).
//!
//! Order of operations on a prediction: the pair-list `transform` (raw coordinates), the
//! normalisation frame (`--norm-frame each`: its own referenced box, the paper's and BPT's
//! protocol; `gt`: the ground truth's box), the signed axis permutation (`--align search`, about
//! the frame's origin, [`crate::eval::align`]), then sampling. The permutation search runs for
//! every pair: with `--align none` its best permutation is only recorded (`align_best`,
//! `cd_best_align`, `axis_mismatch`). `scale_ratio` compares the raw (transformed) boxes.
//!
//! Seeds: the pair seed is `seed_for(seed, key)` with the ground truth's key (its stem), the same
//! for every prediction of it, so all methods are scored against the *same* ground-truth samples
//! (a paired comparison). Streams inside a pair are those of `metrics::distance` (0 = ground
//! truth, 1 = prediction, 2 = ground truth again for the noise floor; 7 and 8 the coarse samples
//! of the permutation search); with `--repeats K > 1` repeat `i` uses `sub_seed(pair_seed, 100 + i)`
//! exactly as [`metrics::distance::repeats`], and the proxy uses the repeat-0 ground-truth samples.
//!
//! Two notions of manifold, both reported:
//! * `manifold` — the **paper's** sense (Table S1): no boundary edge (no hole), no
//!   self-intersecting face and no missing part;
//! * `two_manifold` — the **topological** sense (PyMeshLab `is_mesh_two_manifold`): no edge with
//!   more than two faces and no pinched vertex; holes and intersections allowed.
//!
//! The defect checks run after the `--weld` preparation ([`metrics::topology::WeldMode`]); CD/HD
//! and the proxy sample the surface as loaded (a weld moves no surface).
//!
//! Ground-truth point clouds: normalised on the box of all their points, then subsampled to
//! `--gt-samples` points (seeded and order-independent, [`crate::eval::subsample`]; the paper's
//! 1,024-vs-1,024 protocol by default, `all` for every point); those are the ground-truth samples
//! of CD/HD and the proxy. There is no noise floor and no ground-truth defect check.

use std::path::{Path, PathBuf};

use mesh::io::LoadOptions;
use mesh::{Aabb, Geometry, Mesh};
use metrics::check::{check_mesh_with, CheckOptions, CheckReport};
use metrics::distance::{chamfer_hausdorff, referenced_aabb, CdHd, Normalization, PreparedSurface};
use metrics::intersection::SiMode;
use metrics::parts::{missing_parts, MissingPartsOptions};
use metrics::sampling::{seed_for, sub_seed};
use metrics::topology::WeldMode;
use serde::Serialize;

use crate::batch::catch;
use crate::corpus::CorpusItem;
use crate::eval::align::{self, Mat3, AXIS_MISMATCH_RATIO, COARSE_SAMPLES};
use crate::eval::pairing::{GtGroup, Method, MethodPlan, PairSpec};
use crate::eval::subsample::subsample;

/// How many ground-truth points CD/HD use (`--gt-samples`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GtSamples {
    /// As many as the prediction (`--samples`): the paper's protocol.
    #[default]
    SameAsPrediction,
    Count(usize),
    /// Every point of a cloud; for a mesh ground truth the same as `SameAsPrediction`.
    All,
}

impl GtSamples {
    pub fn parse(s: &str) -> Result<GtSamples, String> {
        if s.eq_ignore_ascii_case("all") {
            return Ok(GtSamples::All);
        }
        match s.parse::<usize>() {
            Ok(n) if n > 0 => Ok(GtSamples::Count(n)),
            _ => Err(format!("--gt-samples {s:?}: expected a positive count or all")),
        }
    }
    /// Samples drawn on a mesh ground truth.
    fn for_mesh(self, samples: usize) -> usize {
        match self {
            GtSamples::Count(n) => n,
            GtSamples::SameAsPrediction | GtSamples::All => samples,
        }
    }
    /// Points kept of a cloud ground truth (`None` = all).
    fn for_cloud(self, samples: usize) -> Option<usize> {
        match self {
            GtSamples::Count(n) => Some(n),
            GtSamples::SameAsPrediction => Some(samples),
            GtSamples::All => None,
        }
    }
    pub fn describe(self, samples: usize) -> String {
        match self {
            GtSamples::SameAsPrediction => format!("{samples} (= --samples)"),
            GtSamples::Count(n) => n.to_string(),
            GtSamples::All => "all cloud points (meshes: --samples)".into(),
        }
    }
}

/// Which box normalises the prediction (`--norm-frame`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum NormFrame {
    /// Each mesh on its own box (the paper's and BPT's protocol).
    #[default]
    Each,
    /// Both on the ground truth's box (a truncated prediction stays truncated).
    Gt,
}

/// Whether the prediction is turned by the best signed axis permutation (`--align`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum AlignMode {
    /// Scored as given; the best permutation is still recorded and mismatches flagged.
    #[default]
    None,
    /// The lowest-CD permutation of the 48 (coarse seeded sample) is applied.
    Search,
}

/// Scale ratios outside this range are flagged `scale_mismatch`.
pub const SCALE_RATIO_RANGE: (f64, f64) = (0.5, 2.0);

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
    pub gt_samples: GtSamples,
    pub norm_frame: NormFrame,
    pub align: AlignMode,
    /// Preparation before the defect checks (`--weld`, `--pymeshlab-compat`).
    pub weld: WeldMode,
    /// Format options of the loaders (`--npz-key`).
    pub load: LoadOptions,
    /// Append the Nautilus paper's rows to the tables (`--paper-rows nautilus`).
    pub paper_rows: bool,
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
            gt_samples: GtSamples::default(),
            norm_frame: NormFrame::default(),
            align: AlignMode::default(),
            weld: WeldMode::default(),
            load: LoadOptions::default(),
            paper_rows: false,
        }
    }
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
}

/// Centre and uniform scale of a normalisation: `p' = (p − centre) · scale`, per coordinate in
/// the operation order of `metrics::distance::normalize_mesh` (so `each` is bit-identical to it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub centre: [f64; 3],
    pub scale: f64,
}

impl Frame {
    /// The frame `norm` gives a box; errors on a zero extent, and "coordinates overflow" when
    /// the box's size or centre or the scale factor is not finite (finite coordinates near ±f64::MAX).
    pub fn of(b: &Aabb, norm: Normalization) -> Result<Option<Frame>, String> {
        if b.overflows() {
            return Err("coordinates overflow: the bounding box has a non-finite size or centre".into());
        }
        match norm {
            Normalization::None => Ok(None),
            Normalization::LongestSide(target) => {
                let l = b.longest_side();
                if l <= 0.0 {
                    return Err("all points coincide; it cannot be normalised".into());
                }
                let scale = target / l;
                if !(scale.is_finite() && scale > 0.0) {
                    return Err(format!("coordinates overflow: the normalisation scale factor is {scale}"));
                }
                Ok(Some(Frame { centre: b.center(), scale }))
            }
        }
    }
    pub fn apply(&self, p: &[f64; 3]) -> [f64; 3] {
        let (c, s) = (self.centre, self.scale);
        [0, 1, 2].map(|k| (p[k] - c[k]) * s)
    }
}

fn in_frame(frame: Option<Frame>, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    match frame {
        Some(f) => points.iter().map(|p| f.apply(p)).collect(),
        None => points.to_vec(),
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
    /// The ground truth's normalisation frame (`--norm-frame gt` puts predictions in it).
    pub frame: Option<Frame>,
    /// Raw box diagonal (the denominator of `scale_ratio`).
    pub diagonal: f64,
    /// Points of a cloud file.
    pub points: Option<usize>,
}

fn check_options(opts: &EvalOptions) -> CheckOptions {
    CheckOptions { mode: opts.si_mode, topology: opts.weld.topology(), ..CheckOptions::default() }
}

/// The stream seed of repeat `i` (module docs).
fn repeat_seed(pair_seed: u64, repeats: usize, i: usize) -> u64 {
    if repeats <= 1 { pair_seed } else { sub_seed(pair_seed, 100 + i as u64) }
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
}

/// Prepares a ground truth (module docs). Errors name what is wrong (zero area, empty cloud, …).
pub fn ground_truth(geometry: &Geometry, opts: &EvalOptions, pair_seed: u64) -> Result<GroundTruth, String> {
    let k = opts.repeats.max(1);
    match geometry {
        Geometry::Mesh(m) => {
            m.validate()?;
            let b = referenced_aabb(m).ok_or("the mesh has no face")?;
            let frame = Frame::of(&b, opts.normalization)?;
            let normalised = Mesh { positions: in_frame(frame, &m.positions), faces: m.faces.clone() };
            let g = PreparedSurface::new(&normalised, Normalization::None).map_err(|e| e.to_string())?;
            let n_gt = opts.gt_samples.for_mesh(opts.samples);
            let samples: Vec<Vec<[f64; 3]>> = (0..k).map(|i| g.sample(n_gt, sub_seed(repeat_seed(pair_seed, k, i), 0))).collect();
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
                frame,
                diagonal: b.diagonal(),
                points: None,
            })
        }
        Geometry::Points(p) => {
            let b = Aabb::of_points(&p.points).ok_or("the ground-truth point cloud is empty")?;
            if !p.points.iter().flatten().all(|c| c.is_finite()) {
                return Err("the ground-truth point cloud has a non-finite coordinate".into());
            }
            let frame = Frame::of(&b, opts.normalization).map_err(|e| format!("ground-truth point cloud: {e}"))?;
            let side = match opts.normalization {
                Normalization::LongestSide(t) => t,
                Normalization::None => b.longest_side(),
            };
            let all = in_frame(frame, &p.points);
            let samples = (0..k)
                .map(|i| match opts.gt_samples.for_cloud(opts.samples) {
                    Some(n) => subsample(&all, n, sub_seed(repeat_seed(pair_seed, k, i), 0)),
                    None => all.clone(),
                })
                .collect();
            Ok(GroundTruth {
                kind: "points",
                samples,
                noise: None,
                check: None,
                tau: opts.missing.tau_fraction * side,
                frame,
                diagonal: b.diagonal(),
                points: Some(p.points.len()),
            })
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

fn score(spec: &PairSpec, method: &str, gt: &GroundTruth, pred: &Prediction, opts: &EvalOptions, pair_seed: u64, row: &mut PairRow) -> Result<(), String> {
    pred.mesh.validate()?;
    let k = opts.repeats.max(1);
    let check = check_mesh_with(&pred.mesh, &check_options(opts));
    row.pred_faces = Some(pred.mesh.faces.len());
    // 1. the pair list's transform, on the raw coordinates
    let transform = spec.transform.unwrap_or(Mat3::IDENTITY);
    let raw = Mesh { positions: transform.apply_all(&pred.mesh.positions), faces: pred.mesh.faces.clone() };
    let b = referenced_aabb(&raw).ok_or("the prediction has no face")?;
    let ratio = b.diagonal() / gt.diagonal;
    row.scale_ratio = Some(ratio);
    row.scale_mismatch = Some(!(SCALE_RATIO_RANGE.0..=SCALE_RATIO_RANGE.1).contains(&ratio));
    // 2. the normalisation frame
    let frame = match opts.norm_frame {
        NormFrame::Each => Frame::of(&b, opts.normalization).map_err(|e| format!("prediction: {e}"))?,
        NormFrame::Gt => gt.frame,
    };
    let normalised = Mesh { positions: in_frame(frame, &raw.positions), faces: raw.faces };
    let mut p = PreparedSurface::new(&normalised, Normalization::None).map_err(|e| e.to_string())?;
    // 3. the permutation search (always; applied with --align search)
    let coarse_gt = subsample(&gt.samples[0], COARSE_SAMPLES, sub_seed(pair_seed, 8));
    let found = align::search(&coarse_gt, &p.sample(COARSE_SAMPLES, sub_seed(pair_seed, 7)))?;
    row.align_best = found.best.to_string();
    row.axis_mismatch = Some(!found.best.is_identity() && found.best_cd < AXIS_MISMATCH_RATIO * found.identity_cd);
    let applied = match opts.align {
        AlignMode::Search => found.best,
        AlignMode::None => Mat3::IDENTITY,
    };
    row.align = applied.to_string();
    if !applied.is_identity() {
        let turned = Mesh { positions: applied.apply_all(p.mesh().positions.as_slice()), faces: p.mesh().faces.clone() };
        p = PreparedSurface::new(&turned, Normalization::None).map_err(|e| e.to_string())?;
    }
    // 4. sampling and distances
    let mut runs = Vec::with_capacity(k);
    let mut first_pred = None;
    for (i, gs) in gt.samples.iter().enumerate() {
        let ps = p.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 1));
        runs.push(chamfer_hausdorff(gs, &ps).map_err(|e| e.to_string())?);
        if i == 0 {
            first_pred = Some(ps);
        }
    }
    let first_pred = first_pred.unwrap_or_default();
    // The CD under the best permutation, on the same samples (a linear map of the samples is a
    // sample of the mapped surface).
    let relative = Mat3(matmul(found.best.0, transpose(applied.0)));
    row.cd_best_align = Some(if relative.is_identity() {
        runs[0].cd
    } else {
        chamfer_hausdorff(&gt.samples[0], &relative.apply_all(&first_pred)).map_err(|e| e.to_string())?.cd
    });
    let mp = missing_parts(&gt.samples[0], p.mesh(), gt.tau, opts.missing.threshold).map_err(|e| e.to_string())?;
    let pick = |f: fn(&CdHd) -> f64| mean_std(&runs.iter().map(f).collect::<Vec<_>>());
    let (cd, cd_std) = pick(|r| r.cd);
    let (hd, hd_std) = pick(|r| r.hd);
    row.cd = Some(cd);
    row.hd = Some(hd);
    row.cd_std = Some(cd_std);
    row.hd_std = Some(hd_std);
    // chamfer_hausdorff(a = ground truth, b = prediction): `ab` is ground truth → prediction.
    row.cd_gt_to_pred = Some(pick(|r| r.cd_ab).0);
    row.cd_pred_to_gt = Some(pick(|r| r.cd_ba).0);
    row.hd_gt_to_pred = Some(pick(|r| r.hd_ab).0);
    row.hd_pred_to_gt = Some(pick(|r| r.hd_ba).0);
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
            stem: &spec.stem,
            seed: pair_seed,
            samples: opts.samples,
            normalization: format!("{:?}", opts.normalization),
            norm_frame: format!("{:?}", opts.norm_frame).to_lowercase(),
            align: row.align.clone(),
            gt_samples: &gt.samples[0],
            pred_samples: &first_pred,
            cd: r.cd,
            hd: r.hd,
            cd_gt_to_pred: r.cd_ab,
            cd_pred_to_gt: r.cd_ba,
            hd_gt_to_pred: r.hd_ab,
            hd_pred_to_gt: r.hd_ba,
        };
        let path = dump_path(dir, method, &spec.stem);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        let text = serde_json::to_string(&dump).map_err(|e| e.to_string())?;
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

fn matmul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn transpose(a: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

/// Evaluates one ground truth against every prediction of its group (rows in pair order). Never
/// fails: a ground truth that cannot be loaded or prepared gives every row its error, a broken
/// prediction gives its row its error. Panics inside are caught per row.
pub fn evaluate_group(group: &GtGroup, methods: &[Method], opts: &EvalOptions) -> Vec<PairRow> {
    let pair_seed = seed_for(opts.seed, &group.key);
    let gt = catch(|| ground_truth(&group.gt.load_with(&opts.load)?.geometry, opts, pair_seed));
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
    row.gt_kind = gt.kind.to_string();
    row.tau = Some(gt.tau);
    row.gt_points = gt.points;
    row.gt_samples = gt.samples.first().map(|s| s.len());
    if let Some((_, cd, hd)) = gt.noise {
        row.noise_cd = Some(cd);
        row.noise_hd = Some(hd);
    }
    if let Some(c) = &gt.check {
        row.gt_boundary_edges = Some(c.boundary_edges);
        row.gt_self_intersecting_faces = Some(c.self_intersecting_faces);
    }
    let mut scored = row.clone();
    let result = catch(|| {
        let pred = load_prediction(&spec.pred, method.tokenizer.as_deref(), &opts.load)?;
        scored.invalid_tokens = pred.invalid_tokens;
        score(spec, &method.name, gt, &pred, opts, pair_seed, &mut scored)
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

/// The suites' form: one ground truth against every method's prediction of `stem` (rows in
/// method order); a method without a prediction gets an error row (a failure there).
pub fn evaluate_stem(stem: &str, gt_item: &CorpusItem, methods: &[MethodPlan], opts: &EvalOptions) -> Vec<PairRow> {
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
