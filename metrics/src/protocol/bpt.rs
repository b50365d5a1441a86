//! BPT (Weng et al., CVPR 2025), `Tencent-Hunyuan/bpt@4e6510e` `metrics.py::main` with
//! point-cloud-utils' `chamfer_distance` / `hausdorff_distance` (protocols.md §1).
//!
//! Frame: each mesh on its **own** AABB, `(v − c)·1.9/s` (so `[−0.95, 0.95]`). 1,024 trimesh
//! samples per mesh. CD = mean_pred d(a, GT) + mean_GT d(b, pred), unsquared L2; HD = max of the
//! two one-sided maxima. The mean over meshes drops every mesh that raised (the count is never
//! printed); meshbench counts and lists them instead unless asked for the peer's aggregation.
//! FreeMesh's `pc_consistent.py` is the same recipe at 16,384 points ([`super::freemesh`]).

use super::{centre_and_longest, Metrics, MetricSpec, PairPoints, ProtocolError};
use crate::distance::directed;

/// Longest side of the normalised box.
pub const LONGEST_SIDE: f64 = 1.9;

/// `(p − c)·1.9/s` with the centre and longest side of `bounds` (BPT's `apply_normalize`).
pub fn own_box_frame(
    p: &[[f64; 3]],
    bounds: &[[f64; 3]; 2],
    what: &'static str,
) -> Result<Vec<[f64; 3]>, ProtocolError> {
    let (c, s) = centre_and_longest(bounds);
    if !(s > 0.0 && s.is_finite()) {
        return Err(ProtocolError::ZeroExtent { what });
    }
    let k = LONGEST_SIDE / s;
    Ok(p.iter()
        .map(|q| [0, 1, 2].map(|i| (q[i] - c[i]) * k))
        .collect())
}

/// CD and HD of two point sets already in the frame: `(CD, HD, pred→gt mean, gt→pred mean)`.
pub fn cd_hd(pred: &[[f64; 3]], gt: &[[f64; 3]]) -> Result<(f64, f64, f64, f64), ProtocolError> {
    let pg = directed(pred, gt)?;
    let gp = directed(gt, pred)?;
    Ok((pg.mean + gp.mean, pg.max.max(gp.max), pg.mean, gp.mean))
}

/// The metrics of [`point_metrics`].
pub const METRICS: &[MetricSpec] = &[
    MetricSpec::lower("HD", "Hausdorff distance (pcu)"),
    MetricSpec::lower("CD", "sum of the two unsquared directed mean distances"),
    MetricSpec::lower("CD_dir_pred_to_gt", "mean distance from prediction samples to the ground truth's"),
    MetricSpec::lower("CD_dir_gt_to_pred", "mean distance from ground-truth samples to the prediction's"),
];

/// `HD`, `CD`, `CD_dir_pred_to_gt`, `CD_dir_gt_to_pred` of one pair.
pub fn point_metrics(pair: &PairPoints) -> Result<Metrics, ProtocolError> {
    let a = own_box_frame(&pair.pred_p, &pair.pred_bounds, "prediction")?;
    let b = own_box_frame(&pair.gt_p, &pair.gt_bounds, "ground-truth")?;
    let (cd, hd, pg, gp) = cd_hd(&a, &b)?;
    Ok(vec![
        ("HD".into(), hd),
        ("CD".into(), cd),
        ("CD_dir_pred_to_gt".into(), pg),
        ("CD_dir_gt_to_pred".into(), gp),
    ])
}
