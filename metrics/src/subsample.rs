//! Seeded, order-independent subsampling of a point cloud (the eval protocol's `--gt-samples N`
//! and the coarse samples of its axis search, [`crate::pair`]).
//!
//! Each point gets a key that depends only on its coordinates and the seed (a SplitMix64 hash of
//! the coordinate bit patterns, −0.0 folded onto +0.0); the `n` points with the smallest keys are
//! kept, sorted by key. The result is therefore the same set in the same order whatever the order
//! of the points in the file and whatever the thread count (the selection is a plain sort). Equal
//! keys can only come from equal coordinates (up to a 64-bit hash collision, then ordered by the
//! coordinates themselves), so ties never depend on input order either.

use crate::sampling::mix64;

fn key(p: &[f64; 3], seed: u64) -> u64 {
    let b = p.map(|c| (c + 0.0).to_bits());
    mix64(mix64(mix64(seed ^ b[0]) ^ b[1]) ^ b[2])
}

/// `points` itself when it has at most `n` points; otherwise the `n` points of smallest key.
pub fn subsample(points: &[[f64; 3]], n: usize, seed: u64) -> Vec<[f64; 3]> {
    if points.len() <= n {
        return points.to_vec();
    }
    let mut keyed: Vec<(u64, [u64; 3], usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| (key(p, seed), p.map(|c| (c + 0.0).to_bits()), i))
        .collect();
    let cmp = |a: &(u64, [u64; 3], usize), b: &(u64, [u64; 3], usize)| (a.0, a.1).cmp(&(b.0, b.1));
    keyed.select_nth_unstable_by(n - 1, cmp);
    keyed.truncate(n);
    keyed.sort_unstable_by(cmp);
    keyed.into_iter().map(|(_, _, i)| points[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_independent_and_seeded() {
        let pts: Vec<[f64; 3]> = (0..5000)
            .map(|i| [i as f64 * 0.1, (i % 7) as f64, -(i as f64).sqrt()])
            .collect();
        let a = subsample(&pts, 1024, 3);
        let mut rev = pts.clone();
        rev.reverse();
        rev.rotate_left(1234);
        assert_eq!(subsample(&rev, 1024, 3), a);
        assert_eq!(a.len(), 1024);
        assert_ne!(subsample(&pts, 1024, 4), a);
        assert_eq!(subsample(&pts, 6000, 3), pts);
        // -0.0 and +0.0 are one point.
        assert_eq!(key(&[-0.0, 1.0, 2.0], 9), key(&[0.0, 1.0, 2.0], 9));
    }
}
