//! Broad phase: candidate face pairs whose f64 boxes overlap, found with an obvhs BVH2.
//!
//! obvhs is f32-only. Each f64 box is rounded **outward** to f32 (min down, max up, one ulp step
//! when round-to-nearest went the wrong way), so the f32 boxes contain the f64 ones and obvhs's
//! inclusive overlap test can only report a superset of the f64 overlaps. The caller's exact f64
//! test (strict for MeshLab mode, inclusive for exact mode) then decides, so no pair is lost.

use std::time::Duration;

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::builder::build_bvh2;
use obvhs::BvhBuildParams;

use super::{Box3, Step};

/// Largest f32 `<= x` (x finite or infinite).
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) > x {
        next_toward_neg_inf(f)
    } else {
        f
    }
}

/// Smallest f32 `>= x`.
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        -next_toward_neg_inf(-f)
    } else {
        f
    }
}

fn next_toward_neg_inf(f: f32) -> f32 {
    if f == f32::NEG_INFINITY || f.is_nan() {
        return f;
    }
    if f == 0.0 {
        return -f32::from_bits(1);
    }
    let b = f.to_bits();
    f32::from_bits(if f > 0.0 { b - 1 } else { b + 1 })
}

/// Conservative f32 box containing the f64 box.
pub fn outward_f32(b: &Box3) -> Aabb {
    Aabb::new(
        Vec3A::new(f32_down(b.min[0]), f32_down(b.min[1]), f32_down(b.min[2])),
        Vec3A::new(f32_up(b.max[0]), f32_up(b.max[1]), f32_up(b.max[2])),
    )
}

/// Calls `visit(i, j)` exactly once for every unordered pair of distinct boxes, as `i < j`, whose
/// f64 boxes overlap according to `overlaps` (which must imply inclusive overlap). The order of
/// the calls is deterministic but unspecified; callers sort their results.
///
/// One dual traversal of the BVH against itself (node pairs whose f32 boxes overlap), so every
/// candidate pair is reached once instead of once per face query.
pub fn for_each_candidate_pair(
    boxes: &[Box3],
    overlaps: impl Fn(&Box3, &Box3) -> bool,
    mut visit: impl FnMut(u32, u32),
) {
    for_each_open_pair(boxes, overlaps, &[], |i, j| {
        visit(i, j);
        Step::CONTINUE
    });
}

/// [`for_each_candidate_pair`] for searches that can settle boxes or stop early: a pair is
/// visited only while at least one of its two boxes is still open, and a whole node pair is
/// skipped once every box under both nodes is settled (what makes 20k mutually crossing faces
/// cheap once each is known to intersect). `settled` gives the initial state (empty = all open);
/// the visitor reports which of its two boxes it settled and whether to stop altogether.
pub fn for_each_open_pair(
    boxes: &[Box3],
    overlaps: impl Fn(&Box3, &Box3) -> bool,
    settled: &[bool],
    mut visit: impl FnMut(u32, u32) -> Step,
) {
    let n = boxes.len();
    let Some(mut done) = super::open_flags(n, settled) else { return };
    let aabbs: Vec<Aabb> = boxes.iter().map(outward_f32).collect();
    let mut build_time = Duration::ZERO;
    // very_fast_build (≤ 8 faces per leaf) measured faster overall than fastest_build (1 per
    // leaf: deeper tree, more node pairs) and than a Morton-ordered implicit f64 BVH.
    let bvh = build_bvh2(&aabbs, BvhBuildParams::very_fast_build(), &mut build_time);
    let nodes = &bvh.nodes;
    let prims = &bvh.primitive_indices;
    // Open boxes under each node, and the parent links to keep the counts current.
    let mut parent = vec![u32::MAX; nodes.len()];
    let mut leaf_of = vec![0u32; n];
    let mut open = vec![0u32; nodes.len()];
    for (id, nd) in nodes.iter().enumerate() {
        if nd.is_leaf() {
            for &p in &prims[nd.first_index as usize..(nd.first_index + nd.prim_count) as usize] {
                leaf_of[p as usize] = id as u32;
            }
        } else {
            parent[nd.first_index as usize] = id as u32;
            parent[nd.first_index as usize + 1] = id as u32;
        }
    }
    for (p, &d) in done.iter().enumerate() {
        if !d {
            let mut id = leaf_of[p];
            loop {
                open[id as usize] += 1;
                if parent[id as usize] == u32::MAX {
                    break;
                }
                id = parent[id as usize];
            }
        }
    }
    let settle = |p: u32, done: &mut Vec<bool>, open: &mut Vec<u32>| {
        if !done[p as usize] {
            done[p as usize] = true;
            let mut id = leaf_of[p as usize];
            loop {
                open[id as usize] -= 1;
                if parent[id as usize] == u32::MAX {
                    break;
                }
                id = parent[id as usize];
            }
        }
    };
    let leaf = |id: u32| {
        let nd = &nodes[id as usize];
        &prims[nd.first_index as usize..(nd.first_index + nd.prim_count) as usize]
    };
    // Returns false when the visitor asked to stop.
    let mut test = |i: u32, j: u32, done: &mut Vec<bool>, open: &mut Vec<u32>| -> bool {
        let (i, j) = if i < j { (i, j) } else { (j, i) };
        if (done[i as usize] && done[j as usize])
            || !overlaps(&boxes[i as usize], &boxes[j as usize])
        {
            return true;
        }
        let s = visit(i, j);
        if s.settled_first {
            settle(i, done, open);
        }
        if s.settled_second {
            settle(j, done, open);
        }
        !s.stop
    };
    // (a, b) with a == b: all pairs inside one subtree; a != b: pairs across two disjoint subtrees.
    let mut stack: Vec<(u32, u32)> = Vec::with_capacity(128);
    stack.push((0, 0));
    while let Some((a, b)) = stack.pop() {
        if open[a as usize] == 0 && open[b as usize] == 0 {
            continue;
        }
        let (na, nb) = (&nodes[a as usize], &nodes[b as usize]);
        if a == b {
            if na.is_leaf() {
                let p = leaf(a);
                for x in 0..p.len() {
                    for y in x + 1..p.len() {
                        if !test(p[x], p[y], &mut done, &mut open) {
                            return;
                        }
                    }
                }
            } else {
                let (l, r) = (na.first_index, na.first_index + 1);
                stack.push((l, l));
                stack.push((r, r));
                stack.push((l, r));
            }
            continue;
        }
        if !na.aabb().intersect_aabb(nb.aabb()) {
            continue;
        }
        match (na.is_leaf(), nb.is_leaf()) {
            (true, true) => {
                for &i in leaf(a) {
                    for &j in leaf(b) {
                        if !test(i, j, &mut done, &mut open) {
                            return;
                        }
                    }
                }
            }
            (false, true) => {
                stack.push((na.first_index, b));
                stack.push((na.first_index + 1, b));
            }
            (true, false) => {
                stack.push((a, nb.first_index));
                stack.push((a, nb.first_index + 1));
            }
            (false, false) => {
                // split the larger box: keeps the pair boxes of similar size
                let ha = (na.aabb().max - na.aabb().min).length_squared();
                let hb = (nb.aabb().max - nb.aabb().min).length_squared();
                if ha >= hb {
                    stack.push((na.first_index, b));
                    stack.push((na.first_index + 1, b));
                } else {
                    stack.push((a, nb.first_index));
                    stack.push((a, nb.first_index + 1));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outward_rounding_contains_the_f64_value() {
        for &x in &[
            0.1f64,
            -0.1,
            1e-40,
            -1e-40,
            0.0,
            3.000000001,
            -7.25,
            1e300,
            -1e300,
        ] {
            assert!((f32_down(x) as f64) <= x, "{x}");
            assert!((f32_up(x) as f64) >= x, "{x}");
        }
    }

    #[test]
    fn finds_the_same_pairs_as_brute_force() {
        let mut next = crate::sampling::test_unit_stream(3);
        let boxes: Vec<Box3> = (0..400)
            .map(|_| {
                let c = [next(), next(), next()];
                let h = [next() * 0.05, next() * 0.05, next() * 0.05];
                Box3 {
                    min: [0, 1, 2].map(|k| c[k] - h[k]),
                    max: [0, 1, 2].map(|k| c[k] + h[k]),
                }
            })
            .collect();
        let mut got = Vec::new();
        for_each_candidate_pair(&boxes, Box3::overlaps_inclusive, |i, j| got.push((i, j)));
        got.sort_unstable();
        let before = got.len();
        got.dedup();
        assert_eq!(before, got.len(), "a pair was visited twice");
        let mut want = Vec::new();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if boxes[i].overlaps_inclusive(&boxes[j]) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }
}
