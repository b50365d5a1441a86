//! Broad phase by sort and sweep over the f64 boxes (the default, [`super::BroadPhase::Sweep`]).
//!
//! Boxes are sorted once along the axis where their centres spread most, by their minimum
//! rounded down to f32 (a 64-bit key: ordered f32 bits and the box index, so the order is total
//! and deterministic). Each box is then compared with the boxes after it whose sorted minimum
//! does not exceed its maximum: four entries at a time (SSE), on structure-of-arrays f32 copies
//! in sweep order rounded outward, so the f32 test keeps every pair that overlaps even
//! inclusively; the survivors are compacted without branches and go through the caller's exact
//! f64 test (`overlaps`, which must be symmetric). Rounding the sort key down keeps every
//! inclusive overlap (a key above the row's maximum means the true minimum is above it too, and
//! so is every later key). Most survivors that fail the exact test are neighbours whose boxes
//! touch exactly (a shared vertex's coordinate is one box's maximum and the other's minimum);
//! f32 rounding cannot tell such a tie from an overlap, so they are the f64 test's work.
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
        f.next_down()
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
    // Sweep order: boxes by their minimum on the sweep axis rounded down to f32, then index.
    // `rank` numbers boxes in that order; `id[rank]` is the box.
    let mut keys: Vec<u64> = boxes
        .iter()
        .enumerate()
        .map(|(i, b)| (ordered_bits(f32_down(b.min[axis])) as u64) << 32 | i as u64)
        .collect();
    keys.sort_unstable();
    let id: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
    drop(keys);
    let range = |b: &Box3| (strips.of(b.min[a1]) as usize, strips.of(b.max[a1]) as usize);
    // Strip s holds entries strip_start[s]..strip_start[s] + strip_len[s], in sweep order, then
    // PAD sentinels (key +inf) that end every block scan inside the strip.
    let sc = strips.count as usize;
    let mut strip_len = vec![0u32; sc];
    for &i in &id {
        let (s0, s1) = range(&boxes[i as usize]);
        for l in &mut strip_len[s0..=s1] {
            *l += 1;
        }
    }
    let mut strip_start = vec![0u32; sc + 1];
    for s in 0..sc {
        strip_start[s + 1] = strip_start[s] + strip_len[s] + PAD as u32;
    }
    let ne = strip_start[sc] as usize;
    let mut e = Entries::new(ne);
    let mut fill = strip_start.clone();
    for (r, &i) in id.iter().enumerate() {
        let b = &boxes[i as usize];
        let (s0, s1) = range(b);
        let key = f32_down(b.min[axis]);
        let lanes = entry_lanes(b, a1, a2);
        for s in s0..=s1 {
            let p = fill[s] as usize;
            fill[s] += 1;
            e.rank[p] = r as u32 | if s == s0 { STARTS } else { 0 };
            e.lo0[p] = key;
            for k in 0..4 {
                e.lanes[k][p] = lanes[k];
            }
        }
    }
    drop(fill);
    // nxt[p] == p: entry p open (or a sentinel, or p == ne); else a link toward the next open
    // entry.
    let mut nxt: Vec<u32> = (0..=ne as u32).collect();
    for p in 0..ne {
        if e.rank[p] != u32::MAX && done[id[(e.rank[p] & !STARTS) as usize] as usize] {
            nxt[p] = p as u32 + 1;
        }
    }
    let mut buf = vec![0u32; n + PAD];
    // Visits one pair of ranks whose boxes passed `overlaps`; false = stop.
    let mut pair = |ri: u32, rj: u32, done: &mut Vec<bool>, nxt: &mut Vec<u32>, e: &Entries| -> bool {
        let (bi, bj) = (id[ri as usize], id[rj as usize]);
        let ((a, ra), (b, rb)) = if bi < bj { ((bi, ri), (bj, rj)) } else { ((bj, rj), (bi, ri)) };
        if done[a as usize] && done[b as usize] {
            return true;
        }
        let st = visit(a, b);
        for (flag, x, rx) in [(st.settled_first, a, ra), (st.settled_second, b, rb)] {
            if flag && !done[x as usize] {
                done[x as usize] = true;
                // its entries: one per strip of its range, found by rank (strips are in rank order)
                let (s0, s1) = range(&boxes[x as usize]);
                for s in s0..=s1 {
                    let (first, len) = (strip_start[s] as usize, strip_len[s] as usize);
                    let p = first + e.rank[first..first + len].partition_point(|&q| q & !STARTS < rx);
                    nxt[p] = p as u32 + 1;
                }
            }
        }
        !st.stop
    };
    for s in 0..sc {
        let first = strip_start[s] as usize;
        let last = first + strip_len[s] as usize;
        for i in first..last {
            let ri = e.rank[i] & !STARTS;
            let row = &boxes[id[ri as usize] as usize];
            let h = -f32_down(-row.max[axis]);
            let q = entry_lanes(row, a1, a2);
            let rq = [-q[2], -q[3], -q[0], -q[1]];
            // a pair is reported in the strip where the later-starting box starts
            let own = e.rank[i] & STARTS != 0;
            if done[id[ri as usize] as usize] {
                // only open partners can matter
                let mut j = next_open(&mut nxt, i as u32 + 1) as usize;
                while j < last && e.lo0[j] <= h {
                    let rj = e.rank[j] & !STARTS;
                    let q = [e.lanes[0][j], e.lanes[1][j], e.lanes[2][j], e.lanes[3][j]];
                    if (own || e.rank[j] & STARTS != 0)
                        && quad_le(&q, &rq)
                        && overlaps(row, &boxes[id[rj as usize] as usize])
                        && !pair(ri, rj, &mut done, &mut nxt, &e)
                    {
                        return;
                    }
                    j = next_open(&mut nxt, j as u32 + 1) as usize;
                }
                continue;
            }
            // Branch-free compactions (survivors are few and unpredictable): the blocks' survivors
            // into `buf`, then in place those that pass the exact test.
            let mut cnt = 0;
            let mut j = i + 1;
            loop {
                let (pass, end) = block(&e, j, h, &rq, own);
                let m = pass & !end;
                for k in 0..PAD {
                    buf[cnt] = e.rank[j + k] & !STARTS;
                    cnt += (m >> k) as usize & 1;
                }
                if end != 0 {
                    break;
                }
                j += PAD;
            }
            let mut kept = 0;
            for k in 0..cnt {
                let rj = buf[k];
                buf[kept] = rj;
                kept += overlaps(row, &boxes[id[rj as usize] as usize]) as usize;
            }
            for &rj in &buf[..kept] {
                if !pair(ri, rj, &mut done, &mut nxt, &e) {
                    return;
                }
            }
        }
    }
}

/// A box's lanes `[lo1, lo2, -hi1, -hi2]` on the two non-sweep axes, rounded down, so that
/// "every lane of entry j <= the row's `[hi1, hi2, -lo1, -lo2]` rounded up" (the row's lanes
/// negated and swapped) holds for every pair overlapping, even inclusively, on those axes.
#[inline(always)]
fn entry_lanes(b: &Box3, a1: usize, a2: usize) -> [f32; 4] {
    [f32_down(b.min[a1]), f32_down(b.min[a2]), f32_down(-b.max[a1]), f32_down(-b.max[a2])]
}

/// Rank bit of an entry whose box starts (on the strip axis) in the entry's strip (ranks are
/// below 2^31: boxes are indexed by u32 and sentinels are `u32::MAX`).
const STARTS: u32 = 1 << 31;

/// The strips' entries as a structure of arrays of one length (see [`for_each_open_pair`]).
struct Entries {
    /// Sweep rank of the entry's box, with [`STARTS`] (`u32::MAX` for a sentinel).
    rank: Vec<u32>,
    /// Sweep key, rounded down (`+inf` for a sentinel).
    lo0: Vec<f32>,
    /// [`entry_lanes`], one array per lane.
    lanes: [Vec<f32>; 4],
}

impl Entries {
    fn new(len: usize) -> Entries {
        Entries {
            rank: vec![u32::MAX; len],
            lo0: vec![f32::INFINITY; len],
            lanes: std::array::from_fn(|_| vec![0.0; len]),
        }
    }
}

/// Sentinel entries after every strip, and the width of one scan block.
const PAD: usize = 4;

/// Entries `j..j + 4` of a strip against a row with sweep maximum `h` and quadruple `rq`: bit `k`
/// of the first mask says entry `j + k` passes the quadruple test and starts in the strip or
/// `own` is set, bit `k` of the second that its sweep key exceeds `h` (that entry and, in sweep
/// order, every later one of the strip cannot overlap). `j` must be at most the strip's end, so
/// that the block ends within its sentinels.
#[inline(always)]
fn block(e: &Entries, j: usize, h: f32, rq: &[f32; 4], own: bool) -> (u32, u32) {
    assert!(j + PAD <= e.lo0.len());
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86_64 baseline; the six arrays have the length of `lo0`,
        // so every load reads four 32-bit values inside its array (asserted above).
        unsafe {
            let ld = |a: &[f32]| _mm_loadu_ps(a.as_ptr().add(j));
            let end = _mm_movemask_ps(_mm_cmpgt_ps(ld(&e.lo0), _mm_set1_ps(h)));
            let c = |k: usize| _mm_cmple_ps(ld(&e.lanes[k]), _mm_set1_ps(rq[k]));
            let pass = _mm_movemask_ps(_mm_and_ps(_mm_and_ps(c(0), c(1)), _mm_and_ps(c(2), c(3))));
            let starts = if own {
                15
            } else {
                _mm_movemask_ps(_mm_castsi128_ps(_mm_loadu_si128(e.rank.as_ptr().add(j).cast())))
            };
            ((pass & starts) as u32, end as u32)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let (mut pass, mut end) = (0, 0);
        for k in j..j + PAD {
            end |= ((e.lo0[k] > h) as u32) << (k - j);
            let ok = (own || e.rank[k] & STARTS != 0) && (0..4).all(|a| e.lanes[a][k] <= rq[a]);
            pass |= (ok as u32) << (k - j);
        }
        (pass, end)
    }
}

/// Every lane of `a` <= the same lane of `b` (no NaN here: boxes are finite).
#[inline(always)]
fn quad_le(a: &[f32; 4], b: &[f32; 4]) -> bool {
    (a[0] <= b[0]) & (a[1] <= b[1]) & (a[2] <= b[2]) & (a[3] <= b[3])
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
    fn short_strips_and_block_edges_match_brute_force() {
        // Every count from 2 to 13 boxes (strips shorter than, equal to and just over one
        // four-entry block), all overlapping or in a chain of touching boxes.
        for n in 2..14u32 {
            for chain in [false, true] {
                let boxes: Vec<Box3> = (0..n)
                    .map(|i| {
                        let x = if chain { i as f64 } else { 0.1 * i as f64 };
                        Box3 {
                            min: [x, 0.0, 0.0],
                            max: [x + 1.0, 1.0, 1.0],
                        }
                    })
                    .collect();
                for f in [Box3::overlaps_inclusive as fn(&Box3, &Box3) -> bool, Box3::overlaps_strict] {
                    let mut got = Vec::new();
                    for_each_candidate_pair(&boxes, f, |i, j| got.push((i, j)));
                    got.sort_unstable();
                    let want: Vec<(u32, u32)> = (0..n)
                        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                        .filter(|&(i, j)| f(&boxes[i as usize], &boxes[j as usize]))
                        .collect();
                    assert_eq!(got, want, "{n} boxes, chain {chain}");
                }
            }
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
