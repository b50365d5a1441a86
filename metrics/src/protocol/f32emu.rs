//! Float32 arithmetic as the peers' torch / numpy code does it, so that float32 metrics can be
//! compared with their goldens at float32 precision instead of being re-derived in f64.
//!
//! What is emulated exactly: the per-element operations (products, sums of three squares in
//! left-to-right order, square roots, divisions), the comparisons against thresholds rounded to
//! float32, and numpy's pairwise summation ([`pairwise_sum`]). What is not: the accumulation order
//! of torch's CPU `mean` kernel and of BLAS `sgemm`, which depend on the CPU's vector width;
//! [`mean_torch`] rounds the exact (f64) sum once instead, so it can differ from torch by an ulp.

/// A point set cast to float32 (round to nearest), as `torch.tensor(x, dtype=float32)`.
pub fn cast(p: &[[f64; 3]]) -> Vec<[f32; 3]> {
    p.iter().map(|q| q.map(|c| c as f32)).collect()
}

/// `((d0² + d1²) + d2²)` in float32: numpy's `((a − b)**2).sum(-1)` on three coordinates.
#[inline]
pub fn d2(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
}

/// For each point of `from`: the float32 squared distance [`d2`] to its nearest point of `to`
/// and that point's index (the first one on ties, as PyTorch3D's `knn_points` with K = 1).
/// Brute force up to [`super::nn::BRUTE_FORCE_PAIRS`] point pairs (exact in float32); above, the
/// neighbour is chosen in f64 by a k-d tree and its float32 distance taken, which can differ from
/// the float32 choice only between points whose distances agree to float32 rounding.
pub fn nearest_d2(from: &[[f32; 3]], to: &[[f32; 3]]) -> Vec<(f32, usize)> {
    if from.len().saturating_mul(to.len()) > super::nn::BRUTE_FORCE_PAIRS {
        if let Ok(idx) = super::nn::nearest_indices(&super::nn::widen(from), &super::nn::widen(to))
        {
            return from
                .iter()
                .zip(idx)
                .map(|(a, j)| (d2(a, &to[j]), j))
                .collect();
        }
    }
    from.iter()
        .map(|a| {
            let mut best = (f32::INFINITY, 0usize);
            for (j, b) in to.iter().enumerate() {
                let d = d2(a, b);
                if d < best.0 {
                    best = (d, j);
                }
            }
            best
        })
        .collect()
}

/// numpy's pairwise summation of a contiguous float32 array (`np.add.reduce`, blocks of 128 with
/// 8 partial sums, halves above that).
pub fn pairwise_sum(a: &[f32]) -> f32 {
    let n = a.len();
    if n < 8 {
        let mut r = -0.0f32;
        for &x in a {
            r += x;
        }
        r
    } else if n <= 128 {
        let mut r = [0f32; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - n % 8 {
            for k in 0..8 {
                r[k] += a[i + k];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            res += a[i];
            i += 1;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise_sum(&a[..n2]) + pairwise_sum(&a[n2..])
    }
}

/// `np.mean` of a float32 array: pairwise sum, then one float32 division by the count.
pub fn mean_numpy(a: &[f32]) -> f32 {
    pairwise_sum(a) / a.len() as f32
}

/// A float32 mean as torch's `Tensor.mean()` returns it, up to the kernel's accumulation order:
/// the exact sum rounded once to float32, divided by the count in float32.
pub fn mean_torch(a: &[f32]) -> f32 {
    let s: f64 = a.iter().map(|&x| x as f64).sum();
    (s as f32) / a.len() as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairwise_sum_matches_the_block_structure() {
        let v: Vec<f32> = (0..300).map(|i| 1.0 + i as f32 * 1e-3).collect();
        let exact: f64 = v.iter().map(|&x| x as f64).sum();
        assert!((pairwise_sum(&v) as f64 - exact).abs() < 1e-4);
        assert_eq!(pairwise_sum(&[1.0, 2.0, 3.0]), 6.0);
        // 16 ones and a tiny value: the tiny value is lost in a float32 running sum as well.
        let mut w = vec![1.0f32; 16];
        w.push(1e-8);
        assert_eq!(pairwise_sum(&w), 16.0);
    }

    #[test]
    fn nearest_takes_the_first_index_on_ties() {
        let to = [[1.0f32, 0.0, 0.0], [-1.0, 0.0, 0.0]];
        assert_eq!(nearest_d2(&[[0.0, 0.0, 0.0]], &to), vec![(1.0, 0)]);
    }
}
