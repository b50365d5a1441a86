//! The Nautilus paper's protocol (ICCV 2025), meshbench's default (`metrics.md` §1): the same
//! frame, sampler count and formulas as BPT (each mesh on its own AABB, longest side 1.9; 1,024
//! samples; unsquared sum-of-means CD; max HD), so on fixed points it equals [`super::bpt`].
//! It is kept as its own protocol because it is what `meshbench eval` has always reported
//! (`cd`, `hd`, the directed means), and BPT's failure handling (silent drop) is not part of it.

use super::{bpt, Metrics, MetricSpec, PairPoints, ProtocolError};

/// The metrics of [`point_metrics`].
pub const METRICS: &[MetricSpec] = &[
    MetricSpec::lower("CD", "sum of the two unsquared directed mean distances"),
    MetricSpec::lower("HD", "Hausdorff distance (max of the two directed maxima)"),
    MetricSpec::lower("cd_gt_to_pred", "mean distance from ground-truth samples to the prediction's"),
    MetricSpec::lower("cd_pred_to_gt", "mean distance from prediction samples to the ground truth's"),
];

/// `CD`, `HD`, `cd_gt_to_pred`, `cd_pred_to_gt` of one pair.
pub fn point_metrics(pair: &PairPoints) -> Result<Metrics, ProtocolError> {
    let a = bpt::own_box_frame(&pair.pred_p, &pair.pred_bounds, "prediction")?;
    let b = bpt::own_box_frame(&pair.gt_p, &pair.gt_bounds, "ground-truth")?;
    let (cd, hd, pg, gp) = bpt::cd_hd(&a, &b)?;
    Ok(vec![
        ("CD".into(), cd),
        ("HD".into(), hd),
        ("cd_gt_to_pred".into(), gp),
        ("cd_pred_to_gt".into(), pg),
    ])
}
