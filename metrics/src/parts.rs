//! Missing-parts proxy (Table S1 "Miss. Parts" was judged by eye in the paper; this is a stated,
//! reproducible substitute, metrics.md §5).
//!
//! Definition: the fraction of the ground-truth surface samples (the CD/HD samples) whose distance
//! to the prediction's **surface** (closest point on its triangles, after both are normalised) is
//! larger than `τ = tau_fraction · side`, where `side` is the normalised longest box side (1.9 by
//! default, so τ = 0.095) or, without normalisation, the ground truth's own longest side. The mesh
//! is flagged when that fraction exceeds `threshold`.
//!
//! Why the surface and not the prediction's samples: with 1,024 samples on a compact shape the
//! gaps between prediction samples are themselves ≈ τ. For planar Poisson samples of density λ the
//! chance that no sample lies within τ is `exp(−λπτ²)`: 0.26 for a cube normalised to side 1.9, so
//! sample-to-sample would flag a quarter of a *perfect* prediction. To the surface, a perfect
//! prediction scores exactly 0 and only real gaps count ([`missing_parts_to_samples`] is kept for
//! comparison). A missing region of area fraction `a` (minus a τ-wide rim) puts ≈ `a` of the
//! ground-truth samples beyond τ; the count is binomial, so at 1,024 samples and `a` = 2 % its
//! spread is ±0.4 %. The default threshold 0.02 therefore flags a missing part of at least ~2 % of
//! the surface (a handle, a leg, a wheel on the corpus' game assets) while deviations smaller
//! than τ — decimation, quantisation, small shifts — never count, whatever the sample luck.

use mesh::Mesh;
use serde::{Deserialize, Serialize};

use crate::distance::{nearest_distances, referenced_aabb, DistanceError, Normalization, SurfaceIndex};

/// Parameters of the proxy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissingPartsOptions {
    /// τ as a fraction of the normalised longest side (0.05 → τ = 0.095 at the default 1.9).
    pub tau_fraction: f64,
    /// Flag when more than this fraction of ground-truth samples is farther than τ.
    pub threshold: f64,
}

impl Default for MissingPartsOptions {
    fn default() -> Self {
        MissingPartsOptions {
            tau_fraction: 0.05,
            threshold: 0.02,
        }
    }
}

/// Result of the proxy on one pair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MissingParts {
    /// Absolute distance threshold τ used.
    pub tau: f64,
    /// Ground-truth samples farther than τ from every prediction sample.
    pub far_samples: usize,
    pub samples: usize,
    /// `far_samples / samples`.
    pub fraction: f64,
    /// `fraction > threshold`.
    pub flagged: bool,
}

fn summarize(far: usize, samples: usize, tau: f64, threshold: f64) -> MissingParts {
    let fraction = far as f64 / samples as f64;
    MissingParts {
        tau,
        far_samples: far,
        samples,
        fraction,
        flagged: fraction > threshold,
    }
}

/// The proxy: ground-truth samples against the prediction's surface (`pred` already normalised
/// like the samples), absolute `tau`. Errors on empty / non-finite samples or a faceless mesh.
pub fn missing_parts(
    gt_samples: &[[f64; 3]],
    pred: &Mesh,
    tau: f64,
    threshold: f64,
) -> Result<MissingParts, DistanceError> {
    if gt_samples.is_empty() {
        return Err(DistanceError::EmptyPointSet);
    }
    if !gt_samples.iter().flatten().all(|c| c.is_finite()) {
        return Err(DistanceError::NonFinite);
    }
    let index = SurfaceIndex::new(pred)?;
    let far = gt_samples.iter().filter(|q| !index.within(q, tau)).count();
    Ok(summarize(far, gt_samples.len(), tau, threshold))
}

/// Sample-to-sample variant (nearest prediction sample instead of the surface). Noisy at 1,024
/// samples (see the module notes); kept to quantify that. Errors on empty or non-finite sets.
pub fn missing_parts_to_samples(
    gt_samples: &[[f64; 3]],
    pred_samples: &[[f64; 3]],
    tau: f64,
    threshold: f64,
) -> Result<MissingParts, DistanceError> {
    let d = nearest_distances(gt_samples, pred_samples)?;
    Ok(summarize(d.iter().filter(|&&x| x > tau).count(), d.len(), tau, threshold))
}

/// Absolute τ for a ground-truth mesh under `norm`.
pub fn tau_for(gt: &Mesh, norm: Normalization, tau_fraction: f64) -> Result<f64, DistanceError> {
    match norm {
        Normalization::LongestSide(side) => Ok(tau_fraction * side),
        Normalization::None => {
            let b = referenced_aabb(gt).ok_or(DistanceError::NoVertices)?;
            if b.overflows() {
                return Err(DistanceError::CoordinatesOverflow);
            }
            Ok(tau_fraction * b.longest_side())
        }
    }
}

