//! 95 % intervals: percentile bootstrap of a mean (fixed-seed RNG, so reports are reproducible
//! byte for byte) and the Wilson score interval of a proportion.

use rand::{RngCore, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;

/// A closed interval `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// Two-sided 95 % normal quantile.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Bootstrap resamples used by the reports.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Wilson score 95 % interval of `successes / n`. `None` when `n == 0` (no interval exists).
/// Contract: `successes <= n`; the interval lies in `[0, 1]` and contains `successes / n`.
pub fn wilson(successes: usize, n: usize) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let n_f = n as f64;
    let p = successes.min(n) as f64 / n_f;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denom;
    let half = Z95 * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt() / denom;
    Some(Interval { lo: (centre - half).max(0.0), hi: (centre + half).min(1.0) })
}

/// Uniform index in `0..n` from one draw of the workspace's generator (PCG-64, as every seeded
/// stream of meshbench): Lemire's multiply-shift, bias < 2^-32 for n ≤ 2^32.
pub fn index(rng: &mut Pcg64, n: usize) -> usize {
    ((rng.next_u64() as u128 * n as u128) >> 64) as usize
}

/// Percentile-bootstrap 95 % interval of the mean of `values` (`resamples` resamples with
/// replacement, drawn from `Pcg64::seed_from_u64(seed)`; quantiles by linear interpolation, numpy's
/// default). `None` when `values` is empty. Non-finite values are the caller's to filter.
pub fn bootstrap_mean(values: &[f64], resamples: usize, seed: u64) -> Option<Interval> {
    if values.is_empty() || resamples == 0 {
        return None;
    }
    let n = values.len();
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| (0..n).map(|_| values[index(&mut rng, n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    Some(Interval { lo: quantile_sorted(&means, 0.025), hi: quantile_sorted(&means, 0.975) })
}

/// Quantile `q` of sorted data, linear interpolation between order statistics.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (sorted[j] - sorted[i]) * (pos - i as f64)
}

/// The mean of `values` ([`crate::aggregate::mean`]).
pub fn mean(values: &[f64]) -> Option<f64> {
    crate::aggregate::mean(values.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_known_values() {
        // Published Wilson intervals: 20/100 → (0.1334, 0.2888); 0/10 → (0, 0.2775).
        let i = wilson(20, 100).unwrap();
        assert!((i.lo - 0.133_367).abs() < 1e-5 && (i.hi - 0.288_829).abs() < 1e-5, "{i:?}");
        let z = wilson(0, 10).unwrap();
        assert_eq!(z.lo, 0.0);
        assert!((z.hi - 0.277_533).abs() < 1e-5, "{z:?}");
        let all = wilson(10, 10).unwrap();
        assert!((all.hi - 1.0).abs() < 1e-12 && (all.lo - (1.0 - 0.277_533)).abs() < 1e-5, "{all:?}");
        assert!(wilson(0, 0).is_none());
    }

    #[test]
    fn bootstrap_is_reproducible_and_brackets_the_mean() {
        let v: Vec<f64> = (0..200).map(|i| ((i * 37) % 101) as f64 / 100.0).collect();
        let a = bootstrap_mean(&v, 2000, 7).unwrap();
        let b = bootstrap_mean(&v, 2000, 7).unwrap();
        assert_eq!(a, b);
        let m = mean(&v).unwrap();
        assert!(a.lo < m && m < a.hi, "{a:?} vs {m}");
        // normal approximation: half width ≈ 1.96 σ/√n
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        let half = Z95 * sd / (v.len() as f64).sqrt();
        assert!(((a.hi - a.lo) / 2.0 - half).abs() < 0.25 * half, "{a:?} vs ±{half}");
        let c = bootstrap_mean(&[3.0; 5], 100, 1).unwrap();
        assert_eq!((c.lo, c.hi), (3.0, 3.0));
        assert!(bootstrap_mean(&[], 100, 1).is_none());
    }

    #[test]
    fn index_is_in_range() {
        let mut r = Pcg64::seed_from_u64(1);
        assert!((0..10_000).all(|_| index(&mut r, 7) < 7));
    }
}
