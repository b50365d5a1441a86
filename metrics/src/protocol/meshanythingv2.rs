//! MeshAnythingV2 (Chen et al., 2024), `buaacyw/MeshAnythingV2@461d3b6`
//! `meshanything_train/eval_cond_gpt.py` (`calc_chamfer_loss`, `write_gt`, `evaluate`;
//! protocols.md §2).
//!
//! Frame: **shared**, the ground truth's AABB centred and divided by its longest side (±0.5); the
//! prediction is not renormalised. 10,000 trimesh samples per mesh, float32. CD =
//! mean_GT d(b, pred) + mean_pred d(a, GT) with `torch.cdist` distances (its matrix-product path in
//! float32, emulated here: [`cd_cdist_f32`]); [`cd_exact_f64`] is the same formula in exact f64.
//! Aggregation: the mean over pairs *including* failed decodes
//! (which still export a mesh); a pair that raised is skipped, and a mean over no pair is the
//! sentinel −1. `face_ratio` = faces(prediction)/faces(GT) after `write_gt`'s trimesh clean-up;
//! `success_ratio` = evaluated pairs flagged successful / GT files.

use mesh::Mesh;

use super::f32emu::{cast, mean_torch};
use super::{centre_and_longest, Metrics, MetricSpec, PairPoints, ProtocolError};
use crate::distance::DistanceError;

/// Samples per mesh in `evaluate`.
pub const SAMPLES: usize = 10_000;

/// The shared frame `(x − c_gt)/s_gt` in float64.
pub fn gt_frame_f64(
    p: &[[f64; 3]],
    gt_bounds: &[[f64; 3]; 2],
) -> Result<Vec<[f64; 3]>, ProtocolError> {
    let (c, s) = centre_and_longest(gt_bounds);
    if !(s > 0.0 && s.is_finite()) {
        return Err(ProtocolError::ZeroExtent {
            what: "ground-truth",
        });
    }
    Ok(p.iter()
        .map(|q| [0, 1, 2].map(|k| (q[k] - c[k]) / s))
        .collect())
}

/// The shared frame cast to float32, as the peer's tensors hold it.
pub fn gt_frame(p: &[[f64; 3]], gt_bounds: &[[f64; 3]; 2]) -> Result<Vec<[f32; 3]>, ProtocolError> {
    Ok(cast(&gt_frame_f64(p, gt_bounds)?))
}

/// `torch.cdist(x, y).min(dim=1)` on CPU in float32: torch's `_euclidean_dist` builds
/// `[−2x, ‖x‖², 1]·[y, 1, ‖y‖²]ᵀ`, clamps at 1e−30 and takes the square root. The five-term dot
/// product is accumulated as the CPU sgemm kernel does (found against the goldens, which it
/// reproduces bit for bit): the first product rounded, the next two fused (FMA), then `+‖x‖²` and
/// `+‖y‖²`; the norms are plain float32 sums of squares.
///
/// Above [`super::nn::BRUTE_FORCE_PAIRS`] point pairs the neighbour is chosen by an f64 k-d tree and
/// only its distance is taken through the float32 path.
pub fn cdist_min_f32(x: &[[f32; 3]], y: &[[f32; 3]]) -> Vec<f32> {
    let sq = |p: &[f32; 3]| (p[0] * p[0] + p[1] * p[1]) + p[2] * p[2];
    let one = |a: &[f32; 3], b: &[f32; 3], bn: f32| {
        let (m0, m1, m2) = (-2.0 * a[0], -2.0 * a[1], -2.0 * a[2]);
        (m2.mul_add(b[2], m1.mul_add(b[1], m0 * b[0])) + sq(a)) + bn
    };
    let yn: Vec<f32> = y.iter().map(sq).collect();
    if x.len().saturating_mul(y.len()) > super::nn::BRUTE_FORCE_PAIRS {
        if let Ok(idx) = super::nn::nearest_indices(&super::nn::widen(x), &super::nn::widen(y)) {
            return x
                .iter()
                .zip(idx)
                .map(|(a, j)| one(a, &y[j], yn[j]).max(1e-30).sqrt())
                .collect();
        }
    }
    x.iter()
        .map(|a| {
            let (m0, m1, m2, an) = (-2.0 * a[0], -2.0 * a[1], -2.0 * a[2], sq(a));
            let mut best = f32::INFINITY;
            for (b, &bn) in y.iter().zip(&yn) {
                let acc = m2.mul_add(b[2], m1.mul_add(b[1], m0 * b[0]));
                let d = (acc + an) + bn;
                if d < best {
                    best = d;
                }
            }
            best.max(1e-30).sqrt()
        })
        .collect()
}

/// `calc_chamfer_loss(gt, pred)` in float32: `cdist(gt, pred).min(1).mean() + cdist(pred, gt).min(1).mean()`.
pub fn cd_cdist_f32(gt: &[[f32; 3]], pred: &[[f32; 3]]) -> Result<f32, ProtocolError> {
    if gt.is_empty() || pred.is_empty() {
        return Err(DistanceError::EmptyPointSet.into());
    }
    Ok(mean_torch(&cdist_min_f32(gt, pred)) + mean_torch(&cdist_min_f32(pred, gt)))
}

/// The same CD in exact float64 (points in the float64 frame, exact nearest neighbours): what the
/// float32 path approximates.
pub fn cd_exact_f64(gt: &[[f64; 3]], pred: &[[f64; 3]]) -> Result<f64, ProtocolError> {
    let a = crate::distance::directed(gt, pred)?;
    let b = crate::distance::directed(pred, gt)?;
    Ok(a.mean + b.mean)
}

/// The metrics of [`point_metrics`], then [`face_ratio`] (the preset's mesh metric).
pub const METRICS: &[MetricSpec] = &[
    MetricSpec::lower("CD", "Chamfer distance, torch.cdist float32 path, sum of the two means"),
    MetricSpec::lower("CD_exact_f64", "the same Chamfer distance in exact f64"),
    MetricSpec::lower("CD_self_gt", "the float32 floor: the ground-truth cloud against itself"),
    MetricSpec::lower("face_ratio", "cleaned faces of the prediction / of the ground truth (compare reads growth as worse)"),
];

/// `CD` (float32 path), `CD_exact_f64` and `CD_self_gt` (the float32 floor: the GT cloud against
/// itself) of one pair.
pub fn point_metrics(pair: &PairPoints) -> Result<Metrics, ProtocolError> {
    let g64 = gt_frame_f64(&pair.gt_p, &pair.gt_bounds)?;
    let p64 = gt_frame_f64(&pair.pred_p, &pair.gt_bounds)?;
    let (g, p) = (cast(&g64), cast(&p64));
    Ok(vec![
        ("CD".into(), cd_cdist_f32(&g, &p)? as f64),
        ("CD_exact_f64".into(), cd_exact_f64(&g64, &p64)?),
        ("CD_self_gt".into(), cd_cdist_f32(&g, &g)? as f64),
    ])
}

/// Face count after `write_gt`'s trimesh clean-up: `merge_vertices` (positions equal on the
/// 1e−8 grid), `nondegenerate_faces` (height over the longest edge > 1e−8), `unique_faces` (first
/// of each set of faces with the same three vertices), then unreferenced vertices are dropped
/// (which does not change the count).
pub fn cleaned_face_count(m: &Mesh) -> usize {
    let remap = super::trimesh_merge_vertices(&m.positions);
    let mut seen = std::collections::HashSet::new();
    let mut kept = 0usize;
    for f in &m.faces {
        let t = m_triangle(m, f);
        if !nondegenerate(&t) {
            continue;
        }
        let mut key = f.map(|i| remap[i as usize]);
        key.sort_unstable();
        if seen.insert(key) {
            kept += 1;
        }
    }
    kept
}

fn m_triangle(m: &Mesh, f: &[u32; 3]) -> [[f64; 3]; 3] {
    f.map(|i| m.positions[i as usize])
}

/// trimesh's `triangles.nondegenerate` with height `tol.merge` = 1e−8: the triangle's height over
/// its longest edge (2·area / longest edge) must exceed 1e−8.
fn nondegenerate(t: &[[f64; 3]; 3]) -> bool {
    let len = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let longest = len(t[0], t[1]).max(len(t[1], t[2])).max(len(t[2], t[0]));
    let area = mesh::triangle_area(t[0], t[1], t[2]);
    longest > 0.0 && 2.0 * area / longest > 1e-8
}

/// `face_ratio` = cleaned faces of the prediction / cleaned faces of the GT (`None` if the GT has
/// no face left).
pub fn face_ratio(gt: &Mesh, pred: &Mesh) -> Option<f64> {
    let g = cleaned_face_count(gt);
    (g > 0).then(|| cleaned_face_count(pred) as f64 / g as f64)
}

/// `success_ratio` = pairs evaluated and flagged successful / GT files (`None` without GT files).
pub fn success_ratio(successes: usize, gt_files: usize) -> Option<f64> {
    (gt_files > 0).then(|| successes as f64 / gt_files as f64)
}

/// MeshAnythingV2's aggregation: the mean of the values, or −1 when there is none.
pub fn peer_mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        -1.0
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}
