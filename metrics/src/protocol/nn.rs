//! Nearest-neighbour indices for the large point sets of the presets (10,000+ samples), where a
//! brute-force float32 scan would dominate the run time.

use crate::distance::DistanceError;

/// Index of the nearest point of `to` for each point of `from`: kiddo's exact f64 k-d tree (ties
/// may resolve to either point).
pub fn nearest_indices(from: &[[f64; 3]], to: &[[f64; 3]]) -> Result<Vec<usize>, DistanceError> {
    use kiddo::SquaredEuclidean;
    if from.is_empty() || to.is_empty() {
        return Err(DistanceError::EmptyPointSet);
    }
    if !from
        .iter()
        .chain(to)
        .all(|p| p.iter().all(|c| c.is_finite()))
    {
        return Err(DistanceError::NonFinite);
    }
    let tree: kiddo::ImmutableKdTree<f64, 3> =
        kiddo::ImmutableKdTree::new_from_slice(to).map_err(|_| DistanceError::EmptyPointSet)?;
    Ok(from
        .iter()
        .map(|p| {
            tree.query(p)
                .nearest_one::<SquaredEuclidean<f64>>()
                .execute()
                .item as usize
        })
        .collect())
}

/// Brute force is used up to this many point pairs (it is exact in float32 and fast enough for the
/// golden 1,024-point sets); above it, [`nearest_indices`] picks the neighbour in f64.
pub const BRUTE_FORCE_PAIRS: usize = 1 << 22;

/// The float32 points widened back to f64 (exact).
pub fn widen(p: &[[f32; 3]]) -> Vec<[f64; 3]> {
    p.iter().map(|q| q.map(f64::from)).collect()
}
