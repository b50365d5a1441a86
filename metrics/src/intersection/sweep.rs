//! Broad phase by sort and sweep over the f64 boxes (the default, [`super::BroadPhase::Sweep`]).
//!
//! Boxes are sorted once along the axis where their centres spread most, by their minimum
//! rounded down to f32 (a 64-bit key: ordered f32 bits and the box index, so the order is total
//! and deterministic). Each box is then compared with the boxes after it whose sorted minimum
//! does not exceed its maximum: the other two axes are tested on structure-of-arrays f64 copies
//! in sweep order (a branch-free compaction of the survivors), and only the survivors go through
//! the caller's exact f64 test. Rounding the sort key down keeps every inclusive overlap (a key
//! above the row's maximum means the true minimum is above it too, and so is every later key).
//!
//! Settled boxes: a row whose box is settled only visits open boxes after it, skipping settled
//! runs through forward links with path halving, so 20k mutually crossing faces cost O(n) once
//! each is known to intersect (the BVH gets the same from its per-node open counts).
//!
//! Compared with the obvhs BVH2 of [`super::bvh`] on the 5,776-face corpus mesh: no tree build
//! (the build alone was ~3.4M of the ~14M instructions of the BVH's broad phase) and a
//! sequential scan instead of a node-pair stack.

use super::{Box3, Step};

/// Largest f32 `<= x`.
#[inline]
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) > x {
        if f == f32::NEG_INFINITY {
            return f;
        }
        if f == 0.0 {
            return -f32::from_bits(1);
        }
        let b = f.to_bits();
        f32::from_bits(if f > 0.0 { b - 1 } else { b + 1 })
    } else {
        f
    }
}

/// Monotone map of f32 (non-NaN) to u32.
#[inline]
fn ordered_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

/// The axes along which box centres have the largest and second-largest variance.
fn sweep_axes(boxes: &[Box3]) -> (usize, usize) {
    let n = boxes.len() as f64;
    let var = [0, 1, 2].map(|k| {
        let mut s = 0.0;
        let mut s2 = 0.0;
        for b in boxes {
            let c = 0.5 * (b.min[k] + b.max[k]);
            s += c;
            s2 += c * c;
        }
        let v = s2 / n - (s / n) * (s / n);
        if v.is_nan() {
            0.0
        } else {
            v
        }
    });
    let mut ax = [0usize, 1, 2];
    ax.sort_by(|&a, &b| var[b].total_cmp(&var[a]).then(a.cmp(&b)));
    (ax[0], ax[1])
}

/// Same contract as [`super::bvh::for_each_candidate_pair`].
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

/// First open sweep position `>= k` (`n` if none).
#[inline]
fn next_open(nxt: &mut [u32], mut k: u32) -> u32 {
    while nxt[k as usize] != k {
        let p = nxt[k as usize];
        nxt[k as usize] = nxt[p as usize];
        k = p;
    }
    k
}

/// Strip width in mean box extents (tuning knob; measured by instruction counts on the corpus).
const STRIP_MEANS: f64 = 1.0;

/// Strips across the second axis: `count` strips of width `1 / inv_w` from `origin`.
struct Strips {
    origin: f64,
    inv_w: f64,
    count: u32,
}

impl Strips {
    #[inline(always)]
    fn of(&self, x: f64) -> u32 {
        // monotone in x, so a point inside a box maps into the box's strip range
        // (truncation is floor for positive values; no libm call)
        let c = (x - self.origin) * self.inv_w;
        if c <= 0.0 {
            0
        } else {
            (c as u32).min(self.count - 1)
        }
    }

    /// About two mean box extents per strip, halved in number while boxes would be entered more
    /// than three times on average (long boxes: one strip, a plain sweep).
    fn choose(boxes: &[Box3], k: usize) -> Strips {
        let (mut lo, mut hi, mut ext) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for b in boxes {
            lo = lo.min(b.min[k]);
            hi = hi.max(b.max[k]);
            ext += b.max[k] - b.min[k];
        }
        let total = hi - lo;
        let mean = ext / boxes.len() as f64;
        let mut count = if total > 0.0 && mean > 0.0 && total.is_finite() {
            ((total / (STRIP_MEANS * mean)).floor() as usize).clamp(1, (boxes.len() / 8).clamp(1, 1024))
        } else {
            1
        };
        loop {
            let s = Strips {
                origin: lo,
                inv_w: if count > 1 { count as f64 / total } else { 0.0 },
                count: count as u32,
            };
            if count == 1 {
                return s;
            }
            let entries: usize = boxes
                .iter()
                .map(|b| (s.of(b.max[k]) - s.of(b.min[k]) + 1) as usize)
                .sum();
            if entries <= 3 * boxes.len() {
                return s;
            }
            count /= 2;
        }
    }
}

/// Same contract as [`super::bvh::for_each_open_pair`].
///
/// Boxes are entered in every strip (across the axis of second-largest spread) their extent
/// covers, each strip keeping the sweep order; a pair is reported only from the strip of the
/// larger of the two minima on that axis, so exactly once.
pub fn for_each_open_pair(
    boxes: &[Box3],
    overlaps: impl Fn(&Box3, &Box3) -> bool,
    settled: &[bool],
    mut visit: impl FnMut(u32, u32) -> Step,
) {
    let n = boxes.len();
    let mut done: Vec<bool> = if settled.is_empty() {
        vec![false; n]
    } else {
        settled.to_vec()
    };
    if n < 2 || done.iter().all(|&d| d) {
        return;
    }
    let (axis, a1) = sweep_axes(boxes);
    let a2 = 3 - axis - a1;
    let strips = Strips::choose(boxes, a1);
    let mut keys: Vec<u64> = boxes
        .iter()
        .enumerate()
        .map(|(i, b)| (ordered_bits(f32_down(b.min[axis])) as u64) << 32 | i as u64)
        .collect();
    keys.sort_unstable();
    let range: Vec<(u32, u32)> = boxes
        .iter()
        .map(|b| (strips.of(b.min[a1]), strips.of(b.max[a1])))
        .collect();
    // strip s holds entries strip_start[s]..strip_start[s + 1], in sweep order
    let sc = strips.count as usize;
    let mut strip_start = vec![0u32; sc + 1];
    for &(s0, s1) in &range {
        for s in s0..=s1 {
            strip_start[s as usize + 1] += 1;
        }
    }
    for s in 0..sc {
        strip_start[s + 1] += strip_start[s];
    }
    let ne = strip_start[sc] as usize;
    // entries of box x: ent_pos[ent_start[x]..ent_start[x + 1]], one per strip of its range
    let mut ent_start = vec![0u32; n + 1];
    for (x, &(s0, s1)) in range.iter().enumerate() {
        ent_start[x + 1] = ent_start[x] + (s1 - s0 + 1);
    }
    let mut ent_pos = vec![0u32; ne];
    let mut fill = strip_start.clone();
    let mut id = vec![0u32; ne];
    for &k in &keys {
        let x = k as u32 as usize;
        let (s0, s1) = range[x];
        for s in s0..=s1 {
            let p = fill[s as usize];
            fill[s as usize] += 1;
            id[p as usize] = x as u32;
            ent_pos[(ent_start[x] + s - s0) as usize] = p;
        }
    }
    drop(keys);
    drop(fill);
    // Sweep key (rounded down) and, per entry, the other two axes as one f32 quadruple
    // `[lo1, lo2, -hi1, -hi2]` rounded outward, so "all four lanes of entry j <= the row's
    // `[hi1, hi2, -lo1, -lo2]`" is a superset of inclusive overlap on those axes.
    let lo0: Vec<f32> = id.iter().map(|&i| f32_down(boxes[i as usize].min[axis])).collect();
    let hi0: Vec<f32> = id.iter().map(|&i| -f32_down(-boxes[i as usize].max[axis])).collect();
    let quad: Vec<[f32; 4]> = id
        .iter()
        .map(|&i| {
            let b = &boxes[i as usize];
            [f32_down(b.min[a1]), f32_down(b.min[a2]), f32_down(-b.max[a1]), f32_down(-b.max[a2])]
        })
        .collect();
    let row_quad: Vec<[f32; 4]> = quad.iter().map(|q| [-q[2], -q[3], -q[0], -q[1]]).collect();
    // entry's box starts (on the strip axis) in the entry's strip
    let mut starts_here = vec![false; ne];
    for s in 0..sc {
        for p in strip_start[s] as usize..strip_start[s + 1] as usize {
            starts_here[p] = range[id[p] as usize].0 == s as u32;
        }
    }
    // nxt[p] == p: entry p open (or p == ne); else a link toward the next open entry.
    let mut nxt: Vec<u32> = (0..=ne as u32).collect();
    for p in 0..ne {
        if done[id[p] as usize] {
            nxt[p] = p as u32 + 1;
        }
    }
    let mut buf = vec![0u32; n];
    // Tests one surviving pair; false = stop.
    let mut pair = |bi: u32, bj: u32, done: &mut Vec<bool>, nxt: &mut Vec<u32>| -> bool {
        let (a, b) = if bi < bj { (bi, bj) } else { (bj, bi) };
        if (done[a as usize] && done[b as usize])
            || !overlaps(&boxes[a as usize], &boxes[b as usize])
        {
            return true;
        }
        let s = visit(a, b);
        for (flag, x) in [(s.settled_first, a), (s.settled_second, b)] {
            if flag && !done[x as usize] {
                done[x as usize] = true;
                for &p in &ent_pos[ent_start[x as usize] as usize..ent_start[x as usize + 1] as usize] {
                    nxt[p as usize] = p + 1;
                }
            }
        }
        !s.stop
    };
    for s in 0..sc {
        let (first, last) = (strip_start[s] as usize, strip_start[s + 1] as usize);
        for i in first..last {
            let bi = id[i];
            let h = hi0[i];
            let rq = row_quad[i];
            // a pair is reported in the strip where the later-starting box starts
            let own = starts_here[i];
            if done[bi as usize] {
                // only open partners can matter
                let mut j = next_open(&mut nxt, i as u32 + 1) as usize;
                while j < last && lo0[j] <= h {
                    if (own || starts_here[j])
                        && quad_le(&quad[j], &rq)
                        && !pair(bi, id[j], &mut done, &mut nxt)
                    {
                        return;
                    }
                    j = next_open(&mut nxt, j as u32 + 1) as usize;
                }
                continue;
            }
            let (lo0, quad, starts) = (&lo0[i + 1..last], &quad[i + 1..last], &starts_here[i + 1..last]);
            let mut cnt = 0;
            for k in 0..lo0.len() {
                if lo0[k] > h {
                    break;
                }
                let ok = (own | starts[k]) & quad_le(&quad[k], &rq);
                buf[cnt] = (i + 1 + k) as u32;
                cnt += ok as usize;
            }
            for &j in &buf[..cnt] {
                if !pair(bi, id[j as usize], &mut done, &mut nxt) {
                    return;
                }
            }
        }
    }
}

/// Every lane of `a` <= the same lane of `b` (no NaN here: boxes are finite).
#[inline(always)]
fn quad_le(a: &[f32; 4], b: &[f32; 4]) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cmple_ps, _mm_loadu_ps, _mm_movemask_ps};
        // SAFETY: SSE is part of the x86_64 baseline; both pointers reference four f32.
        unsafe { _mm_movemask_ps(_mm_cmple_ps(_mm_loadu_ps(a.as_ptr()), _mm_loadu_ps(b.as_ptr()))) == 15 }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        (a[0] <= b[0]) & (a[1] <= b[1]) & (a[2] <= b[2]) & (a[3] <= b[3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_same_pairs_as_brute_force() {
        let mut s = 5u64;
        let mut next = || {
            s = crate::sampling::mix64(s);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        // Mixed sizes, a flat layer, duplicates, touching boxes, negative coordinates.
        let mut boxes: Vec<Box3> = (0..500)
            .map(|i| {
                let c = [next() - 0.5, next(), if i % 5 == 0 { 0.5 } else { next() }];
                let scale = if i % 50 == 0 { 0.6 } else { 0.04 };
                let h = [
                    next() * scale,
                    next() * scale,
                    if i % 5 == 0 { 0.0 } else { next() * scale },
                ];
                Box3 {
                    min: [0, 1, 2].map(|k| c[k] - h[k]),
                    max: [0, 1, 2].map(|k| c[k] + h[k]),
                }
            })
            .collect();
        boxes.push(boxes[3]);
        boxes.push(Box3 {
            min: boxes[7].max,
            max: [2.0; 3],
        });
        for f in [
            Box3::overlaps_inclusive as fn(&Box3, &Box3) -> bool,
            Box3::overlaps_strict,
        ] {
            let mut got = Vec::new();
            for_each_candidate_pair(&boxes, f, |i, j| got.push((i, j)));
            got.sort_unstable();
            let before = got.len();
            got.dedup();
            assert_eq!(before, got.len(), "a pair was visited twice");
            let mut want = Vec::new();
            for i in 0..boxes.len() {
                for j in i + 1..boxes.len() {
                    if f(&boxes[i], &boxes[j]) {
                        want.push((i as u32, j as u32));
                    }
                }
            }
            assert!(!want.is_empty());
            assert_eq!(got, want);
        }
    }

    #[test]
    fn settled_boxes_are_skipped() {
        // 200 identical boxes: once all are settled nothing more is visited.
        let boxes = vec![
            Box3 {
                min: [0.0; 3],
                max: [1.0; 3]
            };
            200
        ];
        let mut visits = 0;
        for_each_open_pair(&boxes, Box3::overlaps_strict, &[], |_, _| {
            visits += 1;
            Step {
                settled_first: true,
                settled_second: true,
                stop: false,
            }
        });
        assert!(visits <= 200, "{visits}");
    }
}
