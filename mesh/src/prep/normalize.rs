//! Centre-and-scale steps. Operation order follows the Python references (numpy f64) so that the
//! quantised grid values come out bit-identical.

use crate::{Aabb, Mesh};

use super::PrepError;

/// Subtracts the AABB centre `(min + max) / 2` from every position.
pub fn center_on_aabb(positions: &mut [[f64; 3]]) -> Result<(), PrepError> {
    let b = Aabb::of_points(positions).ok_or(PrepError::NoVertices)?;
    check_box(&b)?;
    let c = b.center();
    for p in positions.iter_mut() {
        for k in 0..3 {
            p[k] -= c[k];
        }
    }
    Ok(())
}

/// Multiplies every position by `target / (longest_side + eps)`, the scale factor computed first
/// (as `v *= target / (extent + eps)` does in numpy). `target = 2·0.95` reproduces EdgeRunner and
/// Nautilus (`[-0.95, 0.95]`), `target = 1.0` MeshAnything(V2) (`[-0.5, 0.5]`).
pub fn scale_longest_side(positions: &mut [[f64; 3]], target: f64, eps: f64) -> Result<(), PrepError> {
    let b = Aabb::of_points(positions).ok_or(PrepError::NoVertices)?;
    check_box(&b)?;
    let longest = b.longest_side();
    // NaN-proof: a NaN extent is not > 0 either
    if longest.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(PrepError::ZeroExtent);
    }
    let s = target / (longest + eps);
    check_scale(s)?;
    for p in positions.iter_mut() {
        for c in p.iter_mut() {
            *c *= s;
        }
    }
    Ok(())
}

/// Returns a copy of `mesh` centred on its AABB with its longest side scaled to `target`
/// (no epsilon). This is the per-mesh normalisation of the evaluation protocol (metrics.md §1.3).
pub fn normalized(mesh: &Mesh, target: f64) -> Result<Mesh, PrepError> {
    check_finite(&mesh.positions)?;
    let mut m = mesh.clone();
    center_on_aabb(&mut m.positions)?;
    scale_longest_side(&mut m.positions, target, 0.0)?;
    Ok(m)
}

/// The AABB centre `(min + max) / 2` and longest side of `positions`, for the references that
/// normalise with them directly (AMT, EdgeRunner). Errors: `NonFinite` (first bad vertex),
/// `NoVertices`, `ZeroExtent` when the longest side is not positive.
pub fn center_and_longest_side(positions: &[[f64; 3]]) -> Result<([f64; 3], f64), PrepError> {
    check_finite(positions)?;
    let b = Aabb::of_points(positions).ok_or(PrepError::NoVertices)?;
    check_box(&b)?;
    let extent = b.longest_side();
    // NaN-proof: a NaN extent is not > 0 either
    if extent.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(PrepError::ZeroExtent);
    }
    Ok((b.center(), extent))
}

/// `CoordinatesOverflow` when the box's extent or centre is not finite (finite corners near
/// ±f64::MAX): scaling by it would put every vertex on one grid point.
pub fn check_box(b: &Aabb) -> Result<(), PrepError> {
    if b.overflows() {
        return Err(PrepError::CoordinatesOverflow(format!(
            "bounding box from {:?} to {:?} has a non-finite size or centre",
            b.min, b.max
        )));
    }
    Ok(())
}

/// `CoordinatesOverflow` when a scale factor derived from the box is not finite and positive
/// (a box so small that `target / side` overflows, or so large that it underflows to 0).
pub fn check_scale(s: f64) -> Result<(), PrepError> {
    if !(s.is_finite() && s > 0.0) {
        return Err(PrepError::CoordinatesOverflow(format!("the normalisation scale factor is {s}")));
    }
    Ok(())
}

/// Fails on the first vertex with a NaN or infinite coordinate.
pub fn check_finite(positions: &[[f64; 3]]) -> Result<(), PrepError> {
    match positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        Some(i) => Err(PrepError::NonFinite(i)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflowing_boxes_are_their_own_error() {
        let huge = vec![[1.7e308, 0.0, 0.0], [-1.7e308, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let is_overflow = |r: Result<(), PrepError>| matches!(r, Err(PrepError::CoordinatesOverflow(_)));
        assert!(is_overflow(center_on_aabb(&mut huge.clone())));
        assert!(is_overflow(scale_longest_side(&mut huge.clone(), 1.9, 0.0)));
        assert!(matches!(center_and_longest_side(&huge), Err(PrepError::CoordinatesOverflow(_))));
        // Centre overflows although the extent does not.
        let far = vec![[1.7e308, 0.0, 0.0], [1.6e308, 1.0, 0.0]];
        assert!(is_overflow(center_on_aabb(&mut far.clone())));
        // A subnormal extent: the scale factor overflows.
        let tiny = vec![[0.0, 0.0, 0.0], [1e-310, 0.0, 0.0]];
        assert!(is_overflow(scale_longest_side(&mut tiny.clone(), 1.9, 0.0)));
        assert!(scale_longest_side(&mut vec![[0.0; 3], [1.0, 2.0, 3.0]], 1.9, 0.0).is_ok());
    }
}
