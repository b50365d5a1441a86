//! TreeMeshGPT (Lionar et al., CVPR 2025): **unverified**. `sail-sg/TreeMeshGPT@3582158` ships no
//! metric code (protocols.md §3); only the frame is fixed by the code (`fns.py`, `inference.py`):
//! the input is centred on its AABB centre and divided by (AABB diagonal + 1e−6), and the output is
//! dequantised into that same frame, so prediction and GT share the **GT's** frame.
//!
//! Metrics as the paper names them (CD, NC, |NC|), with the readings that fit the published
//! magnitudes (NC ≈ 0.2 with |NC| ≈ 0.85 only fits a signed mean cosine): `CD` = unsquared sum of
//! the two directed means (as MeshAnything/V2, the baselines it compares with); `NC` / `AbsNC` =
//! Mesh R-CNN's signed / absolute normal consistency. Sample count 10,000 (the paper's CD level
//! needs many more than 1,024). Every report that uses this protocol must say it is unverified.

use super::{check_normals, mean, Metrics, MetricSpec, PairPoints, ProtocolError};
use crate::distance::nearest_distances;

/// Samples per mesh (assumed; not in any code).
pub const SAMPLES: usize = 10_000;

/// `(p − c_gt)/(diag_gt + 1e−6)`.
pub fn gt_diagonal_frame(
    p: &[[f64; 3]],
    gt_bounds: &[[f64; 3]; 2],
) -> Result<Vec<[f64; 3]>, ProtocolError> {
    let c = [0, 1, 2].map(|k| (gt_bounds[0][k] + gt_bounds[1][k]) / 2.0);
    let diag = (0..3)
        .map(|k| (gt_bounds[1][k] - gt_bounds[0][k]).powi(2))
        .sum::<f64>()
        .sqrt();
    if !(diag > 0.0 && diag.is_finite()) {
        return Err(ProtocolError::ZeroExtent {
            what: "ground-truth",
        });
    }
    let s = diag + 1e-6;
    Ok(p.iter()
        .map(|q| [0, 1, 2].map(|k| (q[k] - c[k]) / s))
        .collect())
}

fn cosine(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-8);
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt().max(1e-8);
    dot / (na * nb)
}

/// The metrics of [`point_metrics`].
pub const METRICS: &[MetricSpec] = &[
    MetricSpec::lower("CD", "sum of the two unsquared directed mean distances"),
    MetricSpec::higher("NC", "normal consistency at the nearest sample"),
    MetricSpec::higher("AbsNC", "absolute normal consistency at the nearest sample"),
];

/// `CD`, `NC`, `AbsNC` of one pair (unverified reading, see the module text).
pub fn point_metrics(pair: &PairPoints) -> Result<Metrics, ProtocolError> {
    check_normals("prediction", &pair.pred_p, &pair.pred_n)?;
    check_normals("ground truth", &pair.gt_p, &pair.gt_n)?;
    let a = gt_diagonal_frame(&pair.pred_p, &pair.gt_bounds)?;
    let b = gt_diagonal_frame(&pair.gt_p, &pair.gt_bounds)?;
    let cd = mean(&nearest_distances(&a, &b)?) + mean(&nearest_distances(&b, &a)?);
    let ab = super::nn::nearest_indices(&a, &b)?;
    let ba = super::nn::nearest_indices(&b, &a)?;
    let c_ab: Vec<f64> = ab
        .iter()
        .enumerate()
        .map(|(i, &j)| cosine(&pair.pred_n[i], &pair.gt_n[j]))
        .collect();
    let c_ba: Vec<f64> = ba
        .iter()
        .enumerate()
        .map(|(i, &j)| cosine(&pair.gt_n[i], &pair.pred_n[j]))
        .collect();
    let abs = |v: &[f64]| -> Vec<f64> { v.iter().map(|c| c.abs()).collect() };
    Ok(vec![
        ("CD".into(), cd),
        ("NC".into(), 0.5 * (mean(&c_ab) + mean(&c_ba))),
        (
            "AbsNC".into(),
            0.5 * (mean(&abs(&c_ab)) + mean(&abs(&c_ba))),
        ),
    ])
}
