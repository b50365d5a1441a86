//! Mesh R-CNN / PyTorch3D `compare_meshes`, `facebookresearch/meshrcnn@2c6ecbe`
//! `meshrcnn/utils/metrics.py` (`_scale_meshes`, `_compute_sampling_metrics`; protocols.md §4).
//!
//! Frame `gt-10`: both meshes × 10/s_GT (the GT's longest AABB edge becomes 10), **no centring**.
//! 10,000 PyTorch3D samples per mesh with face normals, float32. Nearest neighbours both ways by
//! exact brute force on float32 squared distances (first index on ties).
//! * `Chamfer-L2` = mean_pred d² + mean_GT d² (squared, sum of the two means);
//! * `NormalConsistency` = ½(mean_pred cos + mean_GT cos) with the normal of the nearest *sample*;
//!   `AbsNormalConsistency` the same with |cos|;
//! * `Precision@τ` = 100·frac_pred(d < τ), `Recall@τ` = 100·frac_GT(d < τ),
//!   `F1@τ` = 2PR/(P + R + 1e−8), τ ∈ {0.1 … 0.5}, strict `<`, in percent.
//!
//! Everything is float32 as in PyTorch3D; the means round the exact sum once ([`mean_torch`]), so
//! `Chamfer-L2` and the two consistencies can differ from torch by about one float32 ulp, while
//! P/R/F1 are bit-exact (counts over 2ⁿ points, threshold rounded to float32 as torch does).

use super::f32emu::{cast, mean_torch, nearest_d2};
use super::{centre_and_longest, check_normals, Metrics, MetricSpec, PairPoints, ProtocolError};
use crate::distance::DistanceError;

/// The default thresholds of `compare_meshes`.
pub const THRESHOLDS: [f64; 5] = [0.1, 0.2, 0.3, 0.4, 0.5];
/// Pixel2Mesh's thresholds (square roots of 1e−4 and 2e−4) for the `scale = 0.57` "P2M" table.
pub const P2M_THRESHOLDS: [f64; 2] = [0.01, 0.014142];
/// GT's longest edge after scaling.
pub const GT_LONGEST: f64 = 10.0;
/// Samples per mesh.
pub const SAMPLES: usize = 10_000;

/// The scale `10/s_GT` of the `gt-10` frame.
pub fn gt10_scale(gt_bounds: &[[f64; 3]; 2]) -> Result<f64, ProtocolError> {
    let (_, s) = centre_and_longest(gt_bounds);
    if !(s > 0.0 && s.is_finite()) {
        return Err(ProtocolError::ZeroExtent {
            what: "ground-truth",
        });
    }
    Ok(GT_LONGEST / s)
}

/// `torch.nn.functional.cosine_similarity(a, b)` (eps 1e−8) in float32: each vector divided by its
/// norm (clamped at eps) first, then the dot product.
pub fn cosine_f32(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let norm = |v: &[f32; 3]| ((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]).sqrt().max(1e-8);
    let (na, nb) = (norm(a), norm(b));
    let (x, y) = (a.map(|c| c / na), b.map(|c| c / nb));
    (x[0] * y[0] + x[1] * y[1]) + x[2] * y[2]
}

/// `F1 = (2·P·R)/(P + R + 1e−8)` in float32 (torch's order of operations).
pub fn f1_f32(p: f32, r: f32) -> f32 {
    (2.0 * p * r) / (p + r + 1e-8)
}

/// `100 × fraction of d < τ` in float32, τ rounded to float32 as torch compares a float32
/// tensor with a Python scalar.
pub fn percent_below(d: &[f32], tau: f64) -> f32 {
    let t = tau as f32;
    let hits = d.iter().filter(|&&x| x < t).count();
    100.0 * ((hits as f32) / d.len() as f32)
}

/// The metrics of [`point_metrics`] at [`THRESHOLDS`].
pub const METRICS: &[MetricSpec] = &[
    MetricSpec::lower("Chamfer-L2", "squared Chamfer distance, sum of the two means"),
    MetricSpec::higher("NormalConsistency", "normal consistency at the nearest sample"),
    MetricSpec::higher("AbsNormalConsistency", "absolute normal consistency at the nearest sample"),
    MetricSpec::higher("Precision@0.100000", "share (%) of prediction samples within τ = 0.1 of a ground-truth sample"),
    MetricSpec::higher("Recall@0.100000", "share (%) of ground-truth samples within τ = 0.1 of a prediction sample"),
    MetricSpec::higher("F1@0.100000", "F1 (%) of precision and recall at τ = 0.1"),
    MetricSpec::higher("Precision@0.200000", "share (%) of prediction samples within τ = 0.2 of a ground-truth sample"),
    MetricSpec::higher("Recall@0.200000", "share (%) of ground-truth samples within τ = 0.2 of a prediction sample"),
    MetricSpec::higher("F1@0.200000", "F1 (%) of precision and recall at τ = 0.2"),
    MetricSpec::higher("Precision@0.300000", "share (%) of prediction samples within τ = 0.3 of a ground-truth sample"),
    MetricSpec::higher("Recall@0.300000", "share (%) of ground-truth samples within τ = 0.3 of a prediction sample"),
    MetricSpec::higher("F1@0.300000", "F1 (%) of precision and recall at τ = 0.3"),
    MetricSpec::higher("Precision@0.400000", "share (%) of prediction samples within τ = 0.4 of a ground-truth sample"),
    MetricSpec::higher("Recall@0.400000", "share (%) of ground-truth samples within τ = 0.4 of a prediction sample"),
    MetricSpec::higher("F1@0.400000", "F1 (%) of precision and recall at τ = 0.4"),
    MetricSpec::higher("Precision@0.500000", "share (%) of prediction samples within τ = 0.5 of a ground-truth sample"),
    MetricSpec::higher("Recall@0.500000", "share (%) of ground-truth samples within τ = 0.5 of a prediction sample"),
    MetricSpec::higher("F1@0.500000", "F1 (%) of precision and recall at τ = 0.5"),
];

/// Every metric of `compare_meshes` on one pair at `thresholds`, named as PyTorch3D names them
/// (`Precision@0.100000`).
pub fn point_metrics(pair: &PairPoints, thresholds: &[f64]) -> Result<Metrics, ProtocolError> {
    check_normals("prediction", &pair.pred_p, &pair.pred_n)?;
    check_normals("ground truth", &pair.gt_p, &pair.gt_n)?;
    if pair.pred_p.is_empty() || pair.gt_p.is_empty() {
        return Err(DistanceError::EmptyPointSet.into());
    }
    let k = gt10_scale(&pair.gt_bounds)?;
    let scaled = |p: &[[f64; 3]]| -> Vec<[f64; 3]> { p.iter().map(|q| q.map(|c| c * k)).collect() };
    let pred = cast(&scaled(&pair.pred_p));
    let gt = cast(&scaled(&pair.gt_p));
    let (pred_n, gt_n) = (cast(&pair.pred_n), cast(&pair.gt_n));
    let pg = nearest_d2(&pred, &gt);
    let gp = nearest_d2(&gt, &pred);
    let d2_pg: Vec<f32> = pg.iter().map(|x| x.0).collect();
    let d2_gp: Vec<f32> = gp.iter().map(|x| x.0).collect();
    let mut out: Metrics = vec![(
        "Chamfer-L2".into(),
        (mean_torch(&d2_pg) + mean_torch(&d2_gp)) as f64,
    )];
    let cos_pg: Vec<f32> = pg
        .iter()
        .enumerate()
        .map(|(i, &(_, j))| cosine_f32(&pred_n[i], &gt_n[j]))
        .collect();
    let cos_gp: Vec<f32> = gp
        .iter()
        .enumerate()
        .map(|(i, &(_, j))| cosine_f32(&gt_n[i], &pred_n[j]))
        .collect();
    let abs = |v: &[f32]| -> Vec<f32> { v.iter().map(|c| c.abs()).collect() };
    out.push((
        "NormalConsistency".into(),
        (0.5 * (mean_torch(&cos_pg) + mean_torch(&cos_gp))) as f64,
    ));
    out.push((
        "AbsNormalConsistency".into(),
        (0.5 * (mean_torch(&abs(&cos_pg)) + mean_torch(&abs(&cos_gp)))) as f64,
    ));
    let d_pg: Vec<f32> = d2_pg.iter().map(|x| x.sqrt()).collect();
    let d_gp: Vec<f32> = d2_gp.iter().map(|x| x.sqrt()).collect();
    for &t in thresholds {
        let p = percent_below(&d_pg, t);
        let r = percent_below(&d_gp, t);
        out.push((format!("Precision@{t:.6}"), p as f64));
        out.push((format!("Recall@{t:.6}"), r as f64));
        out.push((format!("F1@{t:.6}"), f1_f32(p, r) as f64));
    }
    Ok(out)
}
