//! The eval pair protocol, the one implementation: a ground truth prepared once
//! ([`ground_truth`]) and scored against any number of predictions ([`score`]), giving every
//! figure of one `meshbench eval` row that is not a name, a file or a status ([`PairScore`]).
//! `meshbench eval` (harness/src/eval/rows.rs: loading, method names, sample dumps) and the
//! Python package (`evaluate`, `evaluate_many`) both call it, so they give the same numbers; the
//! Python tests compare the two on the builtin corpus.
//!
//! Per ground truth: its defect check, its surface samples and its noise floor (CD/HD against a
//! fresh sample of itself). Per prediction: the same defect check, its samples, CD/HD against the
//! ground-truth samples, and the missing-parts proxy (ground-truth samples farther than τ from
//! the prediction's surface; [`crate::parts`]).
//!
//! Order of operations on a prediction: the pair's `transform` (raw coordinates), the
//! normalisation frame ([`NormFrame::Each`]: its own referenced box, the paper's and BPT's
//! protocol; [`NormFrame::Gt`]: the ground truth's box), the signed axis permutation
//! ([`AlignMode::Search`], about the frame's origin, [`crate::align`]), then sampling. The
//! permutation search runs for every pair: with [`AlignMode::None`] its best permutation is only
//! recorded (`align_best`, `cd_best_align`, `axis_mismatch`). `scale_ratio` compares the raw
//! (transformed) boxes.
//!
//! Seeds: `pair_seed` is the caller's (the CLI uses `sampling::seed_for(seed, stem)` with the
//! ground truth's stem, the same for every prediction of it, so all methods are scored against
//! the *same* ground-truth samples: a paired comparison). Streams inside a pair: 0 = ground
//! truth, 1 = prediction, 2 = ground truth again (noise floor), 7 and 8 the coarse samples of the
//! permutation search; with `repeats > 1` repeat `i` draws from `sub_seed(pair_seed, 100 + i)`
//! instead of `pair_seed` (as [`crate::distance::repeats`]), and the proxy uses the repeat-0
//! ground-truth samples.
//!
//! Two notions of manifold, both reported:
//! * `manifold` — the **paper's** sense (Table S1): no boundary edge (no hole), no
//!   self-intersecting face and no missing part;
//! * `two_manifold` — the **topological** sense (PyMeshLab `is_mesh_two_manifold`): no edge with
//!   more than two faces and no pinched vertex; holes and intersections allowed.
//!
//! The defect checks run after the weld preparation ([`WeldMode`]); CD/HD and the proxy sample
//! the surface as loaded (a weld moves no surface).
//!
//! Ground-truth point clouds: normalised on the box of all their points, then subsampled to
//! [`GtSamples`] points (seeded and order-independent, [`crate::subsample`]; the paper's
//! 1,024-vs-1,024 protocol by default, [`GtSamples::All`] for every point); those are the
//! ground-truth samples of CD/HD and the proxy. There is no noise floor and no ground-truth
//! defect check.

use std::str::FromStr;

use mesh::{Aabb, Geometry, Mesh};
use serde::{Deserialize, Serialize};

use crate::align::{self, Mat3, AXIS_MISMATCH_RATIO, COARSE_SAMPLES};
use crate::check::{check_mesh_with, CheckOptions, CheckReport};
use crate::distance::{chamfer_hausdorff_indexed, referenced_aabb, CdHd, Normalization, PointIndex, PreparedSurface};
use crate::intersection::SiMode;
use crate::parts::{missing_parts, tau_for, MissingPartsOptions};
use crate::sampling::{sub_seed, DEFAULT_SAMPLES};
use crate::subsample::subsample;
use crate::topology::WeldMode;

/// How many ground-truth points CD/HD use (`--gt-samples`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum GtSamples {
    /// As many as the prediction (`samples`): the paper's protocol.
    #[default]
    SameAsPrediction,
    Count(usize),
    /// Every point of a cloud; for a mesh ground truth the same as `SameAsPrediction`.
    All,
}

impl FromStr for GtSamples {
    type Err = String;
    /// A positive count or `all`.
    fn from_str(s: &str) -> Result<GtSamples, String> {
        if s.eq_ignore_ascii_case("all") {
            return Ok(GtSamples::All);
        }
        match s.parse::<usize>() {
            Ok(n) if n > 0 => Ok(GtSamples::Count(n)),
            _ => Err(format!("--gt-samples {s:?}: expected a positive count or all")),
        }
    }
}

impl GtSamples {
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
    /// What a report says about the count.
    pub fn describe(self, samples: usize) -> String {
        match self {
            GtSamples::SameAsPrediction => format!("{samples} (= --samples)"),
            GtSamples::Count(n) => n.to_string(),
            GtSamples::All => "all cloud points (meshes: --samples)".into(),
        }
    }
}

/// Which box normalises the prediction (`--norm-frame`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormFrame {
    /// Each mesh on its own box (the paper's and BPT's protocol).
    #[default]
    Each,
    /// Both on the ground truth's box (a truncated prediction stays truncated).
    Gt,
}

impl NormFrame {
    pub const NAMES: [&'static str; 2] = ["each", "gt"];

    pub fn name(self) -> &'static str {
        match self {
            NormFrame::Each => "each",
            NormFrame::Gt => "gt",
        }
    }
}

impl FromStr for NormFrame {
    type Err = String;
    fn from_str(s: &str) -> Result<NormFrame, String> {
        match s {
            "each" => Ok(NormFrame::Each),
            "gt" => Ok(NormFrame::Gt),
            _ => Err(format!("norm frame {s:?}: expected each or gt")),
        }
    }
}

/// Whether the prediction is turned by the best signed axis permutation (`--align`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AlignMode {
    /// Scored as given; the best permutation is still recorded and mismatches flagged.
    #[default]
    None,
    /// The lowest-CD permutation of the 48 (coarse seeded sample) is applied.
    Search,
}

impl AlignMode {
    pub const NAMES: [&'static str; 2] = ["none", "search"];

    pub fn name(self) -> &'static str {
        match self {
            AlignMode::None => "none",
            AlignMode::Search => "search",
        }
    }
}

impl FromStr for AlignMode {
    type Err = String;
    fn from_str(s: &str) -> Result<AlignMode, String> {
        match s {
            "none" => Ok(AlignMode::None),
            "search" => Ok(AlignMode::Search),
            _ => Err(format!("align {s:?}: expected none or search")),
        }
    }
}

/// Scale ratios outside this range are flagged `scale_mismatch`.
pub const SCALE_RATIO_RANGE: (f64, f64) = (0.5, 2.0);

/// Everything a pair evaluation depends on (the `meshbench eval` options that change figures).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairOptions {
    /// Surface samples per prediction (and per mesh ground truth unless `gt_samples` says).
    pub samples: usize,
    pub repeats: usize,
    pub normalization: Normalization,
    pub si_mode: SiMode,
    pub missing: MissingPartsOptions,
    pub gt_samples: GtSamples,
    pub norm_frame: NormFrame,
    pub align: AlignMode,
    /// Preparation before the defect checks (`--weld`, `--pymeshlab-compat`).
    pub weld: WeldMode,
}

impl Default for PairOptions {
    fn default() -> Self {
        PairOptions {
            samples: DEFAULT_SAMPLES,
            repeats: 1,
            normalization: Normalization::PAPER,
            si_mode: SiMode::Meshlab,
            missing: MissingPartsOptions::default(),
            gt_samples: GtSamples::default(),
            norm_frame: NormFrame::default(),
            align: AlignMode::default(),
            weld: WeldMode::default(),
        }
    }
}

impl PairOptions {
    /// The defect check run on both sides.
    pub fn check_options(&self) -> CheckOptions {
        CheckOptions { mode: self.si_mode, topology: self.weld.topology(), ..CheckOptions::default() }
    }
}

/// Centre and uniform scale of a normalisation: `p' = (p − centre) · scale`, per coordinate in
/// the operation order of [`crate::distance::normalize_mesh`] (so `each` is bit-identical to it).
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

/// A ground truth prepared once and scored against any number of predictions.
pub struct GroundTruth {
    /// `mesh` or `points`.
    pub kind: &'static str,
    /// Per repeat: the ground-truth samples (normalised).
    pub samples: Vec<Vec<[f64; 3]>>,
    /// Per repeat: the index of those samples, built once for every prediction.
    indexes: Vec<PointIndex>,
    /// The coarse sample of the permutation search (stream 8, from the repeat-0 samples) and its
    /// index: the same for every prediction of this ground truth.
    coarse: Vec<[f64; 3]>,
    coarse_index: PointIndex,
    /// Noise floor (mesh ground truths): mean CD and HD over the repeats of the ground truth
    /// against a fresh sample of itself.
    pub noise: Option<(f64, f64)>,
    pub check: Option<CheckReport>,
    /// Absolute missing-parts threshold τ.
    pub tau: f64,
    /// The ground truth's normalisation frame ([`NormFrame::Gt`] puts predictions in it).
    pub frame: Option<Frame>,
    /// Raw box diagonal (the denominator of `scale_ratio`).
    pub diagonal: f64,
    /// Points of a cloud ground truth.
    pub points: Option<usize>,
}

impl GroundTruth {
    /// The ground-truth side of a row: what a pair has even when its prediction fails.
    pub fn figures(&self) -> GtFigures {
        GtFigures {
            gt_kind: self.kind.to_string(),
            gt_points: self.points,
            gt_samples: self.samples.first().map(|s| s.len()),
            noise_cd: self.noise.map(|n| n.0),
            noise_hd: self.noise.map(|n| n.1),
            gt_boundary_edges: self.check.as_ref().map(|c| c.boundary_edges),
            gt_self_intersecting_faces: self.check.as_ref().map(|c| c.self_intersecting_faces),
            tau: self.tau,
        }
    }
}

/// The ground-truth figures of a pair ([`GroundTruth::figures`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GtFigures {
    pub gt_kind: String,
    /// Points in a ground-truth cloud (clouds only).
    pub gt_points: Option<usize>,
    /// Ground-truth points CD/HD used ([`GtSamples`]).
    pub gt_samples: Option<usize>,
    /// This ground truth against a fresh sample of itself (mesh ground truths only).
    pub noise_cd: Option<f64>,
    pub noise_hd: Option<f64>,
    pub gt_boundary_edges: Option<usize>,
    pub gt_self_intersecting_faces: Option<usize>,
    pub tau: f64,
}

/// The prediction figures of a scored pair; with [`GtFigures`] every field of a `meshbench
/// eval` row that is not a name, a file, a status or a decoder count.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PairScore {
    pub pred_faces: usize,
    pub cd: f64,
    pub hd: f64,
    /// Mean distance from each ground-truth sample to the nearest prediction sample (accuracy of
    /// coverage: high when parts are missing).
    pub cd_gt_to_pred: f64,
    /// Mean distance from each prediction sample to the nearest ground-truth sample (high when the
    /// prediction has extra geometry).
    pub cd_pred_to_gt: f64,
    pub hd_gt_to_pred: f64,
    pub hd_pred_to_gt: f64,
    /// Spread over the repeats (0 with one repeat).
    pub cd_std: f64,
    pub hd_std: f64,
    /// The signed axis permutation applied (`xyz` = none).
    pub align: String,
    /// The best of the 48 permutations on the coarse sample, and the CD (full samples, repeat 0)
    /// under it.
    pub align_best: String,
    pub cd_best_align: f64,
    /// The best permutation beats the identity by a clear margin ([`AXIS_MISMATCH_RATIO`]).
    pub axis_mismatch: bool,
    /// Prediction box diagonal / ground-truth box diagonal (raw coordinates, after `transform`).
    pub scale_ratio: f64,
    /// `scale_ratio` outside [`SCALE_RATIO_RANGE`].
    pub scale_mismatch: bool,
    pub boundary_edges: usize,
    pub boundary_loops: usize,
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    pub self_intersecting_faces: usize,
    pub missing_fraction: f64,
    pub missing_part: bool,
    pub has_holes: bool,
    pub has_self_intersections: bool,
    /// Paper's sense: no hole, no self-intersecting face, no missing part.
    pub manifold: bool,
    /// Topological sense: no non-manifold edge or vertex.
    pub two_manifold: bool,
}

/// A scored pair with what a sample dump needs: the prediction's repeat-0 samples and the
/// repeat-0 distances (the ground truth's are `GroundTruth::samples[0]`).
pub struct Scored {
    pub score: PairScore,
    pub pred_samples: Vec<[f64; 3]>,
    pub first_repeat: CdHd,
}

/// The stream seed of repeat `i` (module docs).
fn repeat_seed(pair_seed: u64, repeats: usize, i: usize) -> u64 {
    if repeats <= 1 {
        pair_seed
    } else {
        sub_seed(pair_seed, 100 + i as u64)
    }
}

/// Mean and population standard deviation.
fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
}

/// The per-prediction work that depends on the ground truth alone: the sample indexes and the
/// coarse sample of the permutation search.
struct Prepared {
    indexes: Vec<PointIndex>,
    coarse: Vec<[f64; 3]>,
    coarse_index: PointIndex,
}

fn prepare(samples: &[Vec<[f64; 3]>], pair_seed: u64) -> Result<Prepared, String> {
    let indexes = samples.iter().map(|s| PointIndex::new(s)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    let coarse = subsample(&samples[0], COARSE_SAMPLES, sub_seed(pair_seed, 8));
    let coarse_index = PointIndex::new(&coarse).map_err(|e| e.to_string())?;
    Ok(Prepared { indexes, coarse, coarse_index })
}

/// Prepares a ground truth (module docs). Errors name what is wrong (zero area, empty cloud, …).
pub fn ground_truth(geometry: &Geometry, opts: &PairOptions, pair_seed: u64) -> Result<GroundTruth, String> {
    let k = opts.repeats.max(1);
    match geometry {
        Geometry::Mesh(m) => {
            m.validate()?;
            let b = referenced_aabb(m).ok_or("the mesh has no face")?;
            let frame = Frame::of(&b, opts.normalization)?;
            let normalised = Mesh { positions: in_frame(frame, &m.positions), faces: m.faces.clone() };
            let g = PreparedSurface::new(&normalised, Normalization::None).map_err(|e| e.to_string())?;
            let n_gt = opts.gt_samples.for_mesh(opts.samples);
            let samples: Vec<Vec<[f64; 3]>> =
                (0..k).map(|i| g.sample(n_gt, sub_seed(repeat_seed(pair_seed, k, i), 0))).collect();
            let prepared = prepare(&samples, pair_seed)?;
            let mut cds = Vec::with_capacity(k);
            let mut hds = Vec::with_capacity(k);
            for (i, (gs, gs_index)) in samples.iter().zip(&prepared.indexes).enumerate() {
                let again = g.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 2));
                let again_index = PointIndex::new(&again).map_err(|e| e.to_string())?;
                let r = chamfer_hausdorff_indexed(gs, gs_index, &again, &again_index);
                cds.push(r.cd);
                hds.push(r.hd);
            }
            let tau = tau_for(m, opts.normalization, opts.missing.tau_fraction).map_err(|e| e.to_string())?;
            Ok(GroundTruth {
                kind: "mesh",
                samples,
                indexes: prepared.indexes,
                coarse: prepared.coarse,
                coarse_index: prepared.coarse_index,
                noise: Some((mean_std(&cds).0, mean_std(&hds).0)),
                check: Some(check_mesh_with(m, &opts.check_options())),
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
            let samples: Vec<Vec<[f64; 3]>> = (0..k)
                .map(|i| match opts.gt_samples.for_cloud(opts.samples) {
                    Some(n) => subsample(&all, n, sub_seed(repeat_seed(pair_seed, k, i), 0)),
                    None => all.clone(),
                })
                .collect();
            let prepared = prepare(&samples, pair_seed)?;
            Ok(GroundTruth {
                kind: "points",
                samples,
                indexes: prepared.indexes,
                coarse: prepared.coarse,
                coarse_index: prepared.coarse_index,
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

/// Scores one prediction against a prepared ground truth (`pair_seed` as given to
/// [`ground_truth`]; `transform` the pair's, applied first). Errors: invalid mesh, zero area, a
/// bounding box that is a single point, coordinates that overflow.
pub fn score(
    gt: &GroundTruth,
    pred: &Mesh,
    transform: Option<&Mat3>,
    opts: &PairOptions,
    pair_seed: u64,
) -> Result<Scored, String> {
    pred.validate()?;
    let k = opts.repeats.max(1);
    let check = check_mesh_with(pred, &opts.check_options());
    // 1. the pair's transform, on the raw coordinates
    let raw = Mesh {
        positions: transform.unwrap_or(&Mat3::IDENTITY).apply_all(&pred.positions),
        faces: pred.faces.clone(),
    };
    let b = referenced_aabb(&raw).ok_or("the prediction has no face")?;
    let scale_ratio = b.diagonal() / gt.diagonal;
    // 2. the normalisation frame
    let frame = match opts.norm_frame {
        NormFrame::Each => Frame::of(&b, opts.normalization).map_err(|e| format!("prediction: {e}"))?,
        NormFrame::Gt => gt.frame,
    };
    let normalised = Mesh { positions: in_frame(frame, &raw.positions), faces: raw.faces };
    let mut p = PreparedSurface::new(&normalised, Normalization::None).map_err(|e| e.to_string())?;
    // 3. the permutation search (always; applied with AlignMode::Search)
    let coarse = p.sample(COARSE_SAMPLES, sub_seed(pair_seed, 7));
    let coarse_index = PointIndex::new(&coarse).map_err(|e| e.to_string())?;
    let found = align::search_indexed(&gt.coarse, &gt.coarse_index, &coarse, &coarse_index);
    let applied = match opts.align {
        AlignMode::Search => found.best,
        AlignMode::None => Mat3::IDENTITY,
    };
    if !applied.is_identity() {
        let turned = Mesh { positions: applied.apply_all(&p.mesh().positions), faces: p.mesh().faces.clone() };
        p = PreparedSurface::new(&turned, Normalization::None).map_err(|e| e.to_string())?;
    }
    // 4. sampling and distances
    let mut runs = Vec::with_capacity(k);
    let mut first = None;
    for (i, (gs, gs_index)) in gt.samples.iter().zip(&gt.indexes).enumerate() {
        let ps = p.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 1));
        let ps_index = PointIndex::new(&ps).map_err(|e| e.to_string())?;
        runs.push(chamfer_hausdorff_indexed(gs, gs_index, &ps, &ps_index));
        if i == 0 {
            first = Some((ps, ps_index));
        }
    }
    let (pred_samples, pred_index) = first.expect("at least one repeat");
    // The CD under the best permutation, on the same samples (a linear map of the samples is a
    // sample of the mapped surface).
    let relative = found.best.mul(&applied.transpose());
    let cd_best_align = if relative.is_identity() {
        runs[0].cd
    } else {
        align::turned_cd(&gt.samples[0], &gt.indexes[0], &pred_samples, &pred_index, &relative, f64::INFINITY)
            .expect("never abandoned without a bound")
    };
    let mp = missing_parts(&gt.samples[0], p.mesh(), gt.tau, opts.missing.threshold).map_err(|e| e.to_string())?;
    let pick = |f: fn(&CdHd) -> f64| mean_std(&runs.iter().map(f).collect::<Vec<_>>());
    let (cd, cd_std) = pick(|r| r.cd);
    let (hd, hd_std) = pick(|r| r.hd);
    let score = PairScore {
        pred_faces: pred.faces.len(),
        cd,
        hd,
        // chamfer_hausdorff(a = ground truth, b = prediction): `ab` is ground truth → prediction.
        cd_gt_to_pred: pick(|r| r.cd_ab).0,
        cd_pred_to_gt: pick(|r| r.cd_ba).0,
        hd_gt_to_pred: pick(|r| r.hd_ab).0,
        hd_pred_to_gt: pick(|r| r.hd_ba).0,
        cd_std,
        hd_std,
        align: applied.to_string(),
        align_best: found.best.to_string(),
        cd_best_align,
        axis_mismatch: !found.best.is_identity() && found.best_cd < AXIS_MISMATCH_RATIO * found.identity_cd,
        scale_ratio,
        scale_mismatch: !(SCALE_RATIO_RANGE.0..=SCALE_RATIO_RANGE.1).contains(&scale_ratio),
        boundary_edges: check.boundary_edges,
        boundary_loops: check.boundary_loops,
        non_manifold_edges: check.non_manifold_edges,
        non_manifold_vertices: check.non_manifold_vertices,
        self_intersecting_faces: check.self_intersecting_faces,
        missing_fraction: mp.fraction,
        missing_part: mp.flagged,
        has_holes: check.has_holes(),
        has_self_intersections: check.has_self_intersections(),
        manifold: !check.has_holes() && !check.has_self_intersections() && !mp.flagged,
        two_manifold: check.two_manifold,
    };
    Ok(Scored { score, first_repeat: runs[0], pred_samples })
}

/// One pair as a library caller sees it: both sides' figures in row order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairFigures {
    pub seed: u64,
    #[serde(flatten)]
    pub gt: GtFigures,
    #[serde(flatten)]
    pub pred: PairScore,
}

/// [`ground_truth`] then [`score`] without a transform: one pair. Ground-truth errors start
/// with `ground truth: `.
pub fn evaluate_pair(gt: &Geometry, pred: &Mesh, opts: &PairOptions, pair_seed: u64) -> Result<PairFigures, String> {
    let g = ground_truth(gt, opts, pair_seed).map_err(|e| format!("ground truth: {e}"))?;
    let s = score(&g, pred, None, opts, pair_seed)?;
    Ok(PairFigures { seed: pair_seed, gt: g.figures(), pred: s.score })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn octahedron(scale: f64) -> Mesh {
        let p = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        let f = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
        Mesh { positions: p.iter().map(|q| q.map(|c| c * scale)).collect(), faces: f }
    }

    #[test]
    fn a_scaled_copy_scores_like_the_noise_floor_and_is_clean() {
        let opts = PairOptions::default();
        let gt = Geometry::Mesh(octahedron(1.0));
        let s = evaluate_pair(&gt, &octahedron(3.0), &opts, 7).unwrap();
        // Each side is normalised on its own box, so a scaled copy is the same surface.
        let g = ground_truth(&gt, &opts, 7).unwrap();
        let again = score(&g, &octahedron(1.0), None, &opts, 7).unwrap().score;
        assert_eq!(s.pred.cd, again.cd);
        assert!(s.pred.manifold && s.pred.two_manifold && !s.pred.missing_part);
        assert_eq!((s.pred.boundary_edges, s.pred.self_intersecting_faces, s.pred.pred_faces), (0, 0, 8));
        assert_eq!(s.pred.cd_std, 0.0);
        assert!((s.pred.scale_ratio - 3.0).abs() < 1e-12 && s.pred.scale_mismatch);
        assert!(s.gt.noise_cd.unwrap() > 0.0 && s.gt.tau > 0.0);
    }

    #[test]
    fn a_transform_is_undone_by_the_search_and_flagged_without_it() {
        // A tetrahedron with unequal sides: no signed permutation maps it onto itself.
        let gt = Geometry::Mesh(Mesh {
            positions: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, 0.2, 0.6]],
            faces: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        });
        let Geometry::Mesh(m) = &gt else { unreachable!() };
        let turn = Mat3::parse("x-zy").unwrap();
        let opts = PairOptions::default();
        let g = ground_truth(&gt, &opts, 3).unwrap();
        let plain = score(&g, m, None, &opts, 3).unwrap().score;
        let turned = score(&g, m, Some(&turn), &opts, 3).unwrap().score;
        assert!((plain.align_best.as_str(), plain.axis_mismatch) == ("xyz", false), "{plain:?}");
        assert!(turned.axis_mismatch && turned.cd > plain.cd, "{turned:?}");
        let search = PairOptions { align: AlignMode::Search, ..opts };
        let found = score(&g, m, Some(&turn), &search, 3).unwrap().score;
        assert_eq!(found.align, found.align_best);
        assert!(found.cd < turned.cd, "{found:?}");
    }

    #[test]
    fn repeats_spread_and_point_cloud_ground_truths() {
        let opts = PairOptions { repeats: 3, ..Default::default() };
        let s = evaluate_pair(&Geometry::Mesh(octahedron(1.0)), &octahedron(1.0), &opts, 1).unwrap();
        assert!(s.pred.cd_std > 0.0);
        let cloud = mesh::PointCloud { points: octahedron(1.0).positions };
        let s = evaluate_pair(&Geometry::Points(cloud), &octahedron(1.0), &PairOptions::default(), 1).unwrap();
        assert_eq!((s.gt.gt_kind.as_str(), s.gt.noise_cd, s.gt.gt_boundary_edges, s.gt.gt_points), ("points", None, None, Some(6)));
        let empty = Geometry::Points(mesh::PointCloud { points: vec![] });
        assert!(evaluate_pair(&empty, &octahedron(1.0), &opts, 1).unwrap_err().contains("empty"));
    }

    #[test]
    fn option_names_parse_back() {
        for n in NormFrame::NAMES {
            assert_eq!(n.parse::<NormFrame>().unwrap().name(), n);
        }
        for n in AlignMode::NAMES {
            assert_eq!(n.parse::<AlignMode>().unwrap().name(), n);
        }
        assert_eq!("all".parse::<GtSamples>(), Ok(GtSamples::All));
        assert_eq!("12".parse::<GtSamples>(), Ok(GtSamples::Count(12)));
        assert!("0".parse::<GtSamples>().is_err() && "x".parse::<NormFrame>().is_err());
    }
}
