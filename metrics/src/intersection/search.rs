//! The searches: a mode's narrow phase over a broad phase's candidate pairs, and the dispatch
//! from [`BroadPhase`] to the broad-phase files.

use mesh::Mesh;

use super::{bvh, exact, grid, meshlab, sweep, Box3, BroadPhase, LimitedPairs, Overlap, SelfIntersections, SiMode, Step};

impl BroadPhase {
    /// Calls `visit(i, j)` once per unordered pair `i < j` of boxes that `ov` accepts.
    pub fn for_each_candidate_pair(self, boxes: &[Box3], ov: Overlap, visit: impl FnMut(u32, u32)) {
        let overlaps = move |a: &Box3, b: &Box3| ov.test(a, b);
        match self {
            BroadPhase::Sweep => sweep::for_each_candidate_pair(boxes, ov, visit),
            BroadPhase::Bvh => bvh::for_each_candidate_pair(boxes, overlaps, visit),
            BroadPhase::Grid => grid::for_each_candidate_pair(boxes, overlaps, visit),
        }
    }

    /// Calls `visit(i, j)` for pairs `i < j` that `ov` accepts and of which at least one
    /// box is still open (not `settled` initially, not settled by an earlier visit); stops when
    /// a visit says so. An empty `settled` means every box starts open.
    pub fn for_each_open_pair(
        self,
        boxes: &[Box3],
        ov: Overlap,
        settled: &[bool],
        visit: impl FnMut(u32, u32) -> Step,
    ) {
        let overlaps = move |a: &Box3, b: &Box3| ov.test(a, b);
        match self {
            BroadPhase::Sweep => sweep::for_each_open_pair(boxes, ov, settled, visit),
            BroadPhase::Bvh => bvh::for_each_open_pair(boxes, overlaps, settled, visit),
            BroadPhase::Grid => grid::for_each_open_pair(boxes, overlaps, settled, visit),
        }
    }
}

impl SelfIntersections {
    fn from_pairs(nf: usize, found: LimitedPairs) -> Self {
        let mut pairs = found.pairs;
        pairs.sort_unstable();
        pairs.dedup();
        let mut hit = vec![false; nf];
        for &(i, j) in &pairs {
            hit[i as usize] = true;
            hit[j as usize] = true;
        }
        SelfIntersections {
            faces: hit.iter().filter(|&&h| h).count(),
            pairs,
            candidate_pairs: found.tests,
            budget_exceeded: found.budget_exceeded,
        }
    }
}

/// Finds the self-intersecting face pairs of `mesh` (as indexed) with the semantics of `mode`.
/// Indices must be in range and coordinates finite (`Mesh::validate`). The work grows with the
/// number of overlapping face pairs (quadratic for many identical faces); when only the faces
/// are needed, [`intersecting_faces`] gives them with output-sensitive work.
pub fn self_intersections(mesh: &Mesh, mode: SiMode) -> SelfIntersections {
    self_intersections_with(mesh, mode, BroadPhase::default())
}

/// [`self_intersections`] with an explicit broad phase (the result does not depend on it).
pub fn self_intersections_with(mesh: &Mesh, mode: SiMode, broad: BroadPhase) -> SelfIntersections {
    self_intersections_limited(mesh, mode, broad, u64::MAX)
}

/// [`self_intersections_with`] stopping after `max_pairs` narrow-phase tests
/// (`budget_exceeded` then says so and the result is a lower bound).
pub fn self_intersections_limited(
    mesh: &Mesh,
    mode: SiMode,
    broad: BroadPhase,
    max_pairs: u64,
) -> SelfIntersections {
    let found = match mode {
        SiMode::Meshlab => meshlab::intersecting_pairs_limited(mesh, broad, max_pairs),
        SiMode::Exact => exact::intersecting_pairs_limited(mesh, broad, max_pairs),
    };
    SelfIntersections::from_pairs(mesh.faces.len(), found)
}
