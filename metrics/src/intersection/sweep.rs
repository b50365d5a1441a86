//! Broad phase by sort and sweep over the f64 boxes (the default, [`super::BroadPhase::Sweep`]).
//!
//! Boxes are sorted once along the axis where their centres spread most, by their minimum
//! rounded down to f32 (a 64-bit key: ordered f32 bits and the box index, so the order is total
//! and deterministic). Each box is then compared with the boxes after it whose sorted key does
//! not exceed its maximum rounded up (a key above it means the true minimum is above it too, and
//! so is every later key). The comparison is the caller's exact f64 test itself ([`Overlap`]:
//! strict or inclusive on all three axes), four entries at a time (AVX when the CPU has it,
//! else two SSE2 halves) on copies of the f64 boxes in sweep order, in aligned blocks of four
//! entries with all their fields together (a row's first block masks the lanes before its
//! first partner); the overlapping entries are compacted without branches. An earlier version pre-tested rounded
//! f32 copies and sent the survivors through the f64 test on each box fetched by its index:
//! about 40% of those survivors on the 5,776-face corpus mesh were neighbours whose boxes only
//! touch (a shared vertex's coordinate is one box's maximum and the other's minimum), which f32
//! rounding cannot tell from an overlap.
//!
//! Settled boxes: a row whose box is settled only visits open boxes after it, skipping settled
//! runs through forward links with path halving, so 20k mutually crossing faces cost O(n) once
//! each is known to intersect (the BVH gets the same from its per-node open counts).
//!
//! Threads (from [`PARALLEL_FROM`] entries, when the rayon pool has more than one): the calling
//! thread searches the first strips while other threads list the candidates of the later ones
//! from the initial verdicts; the lists are then visited in strip order with the same skipping of
//! pairs of settled boxes, so the visits and their order are the serial search's whatever the
//! number of threads (only the box tests of the later strips run elsewhere). The setup
//! ([`Sweep::new`], apart from the search so that a caller can prepare its visits beside it)
//! sorts on another thread while it chooses the strips and counts their entries, then fills the
//! later strips' entries there while this thread fills the earlier ones.
//!
//! Compared with the obvhs BVH2 of [`super::bvh`] on the 5,776-face corpus mesh: no tree build
//! (the build alone was ~3.4M of the ~14M instructions of the BVH's broad phase) and a
//! sequential scan instead of a node-pair stack.

use std::cell::Cell;

use super::{Box3, Overlap, Step};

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
    // one pass for the three axes (each axis' sums in box order, as three passes would add them)
    let (mut s, mut s2) = ([0.0f64; 3], [0.0f64; 3]);
    for b in boxes {
        for k in 0..3 {
            let c = 0.5 * (b.min[k] + b.max[k]);
            s[k] += c;
            s2[k] += c * c;
        }
    }
    let var = [0, 1, 2].map(|k| {
        let v = s2[k] / n - (s[k] / n) * (s[k] / n);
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

/// Same contract as [`super::bvh::for_each_candidate_pair`], with the box test named by `ov`.
pub fn for_each_candidate_pair(boxes: &[Box3], ov: Overlap, mut visit: impl FnMut(u32, u32)) {
    for_each_open_pair(boxes, ov, &[], |i, j| {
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

/// Box indices ascending by `(key[i], i)`: a sort of the packed 64-bit pairs for few boxes, else
/// a stable least-significant-digit radix sort of the indices by key (three passes of 11, 11
/// and 10 bits), which gives the same order: ties stay in index order.
fn sweep_order(key: &[u32]) -> Vec<u32> {
    let n = key.len();
    if n < RADIX_FROM {
        let mut k: Vec<u64> = key.iter().enumerate().map(|(i, &x)| (x as u64) << 32 | i as u64).collect();
        k.sort_unstable();
        return k.iter().map(|&k| k as u32).collect();
    }
    let (mut id, mut id2): (Vec<u32>, Vec<u32>) = ((0..n as u32).collect(), vec![0; n]);
    let (mut k, mut k2) = (key.to_vec(), vec![0u32; n]);
    let mut count = vec![0u32; 1 << 11];
    for (shift, bits) in [(0u32, 11u32), (11, 11), (22, 10)] {
        let mask = (1u32 << bits) - 1;
        let count = &mut count[..1 << bits];
        count.fill(0);
        for &x in &k {
            count[(x >> shift & mask) as usize] += 1;
        }
        if count.iter().any(|&c| c as usize == n) {
            continue; // one digit for all: the pass would keep the order
        }
        let mut acc = 0;
        for c in count.iter_mut() {
            (*c, acc) = (acc, acc + *c);
        }
        for (&x, &i) in k.iter().zip(&id) {
            let d = (x >> shift & mask) as usize;
            let p = count[d] as usize;
            count[d] += 1;
            k2[p] = x;
            id2[p] = i;
        }
        std::mem::swap(&mut k, &mut k2);
        std::mem::swap(&mut id, &mut id2);
    }
    id
}

/// Boxes from which [`sweep_order`] sorts by radix.
const RADIX_FROM: usize = 2048;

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

/// Same contract as [`super::bvh::for_each_open_pair`], with the box test named by `ov`.
///
/// Boxes are entered in every strip (across the axis of second-largest spread) their extent
/// covers, each strip keeping the sweep order; a pair is reported only from the strip of the
/// larger of the two minima on that axis, so exactly once.
pub fn for_each_open_pair(
    boxes: &[Box3],
    ov: Overlap,
    settled: &[bool],
    mut visit: impl FnMut(u32, u32) -> Step,
) {
    open_pairs_from(boxes, ov, settled, PARALLEL_FROM, &|_, _| 0, |a, b, _| visit(a, b))
}

/// [`for_each_open_pair`] with a pre-test: `pre(i, j)` is a pure function of the pair (any value
/// but 0 means the visitor can use it instead of computing it; it must not depend on what visits
/// did), which the threads listing candidates (see the module docs) run for their pairs, so that
/// work leaves the calling thread; `visit(i, j, p)` gets its value, or 0 when it was not run.
pub fn for_each_open_pair_pretested(
    boxes: &[Box3],
    ov: Overlap,
    settled: &[bool],
    pre: &(impl Fn(u32, u32) -> u8 + Sync),
    visit: impl FnMut(u32, u32, u8) -> Step,
) {
    open_pairs_from(boxes, ov, settled, PARALLEL_FROM, pre, visit)
}

/// [`for_each_open_pair_pretested`] listing candidates on other threads from `parallel_from`
/// entries (the tests lower it).
pub(super) fn open_pairs_from(
    boxes: &[Box3],
    ov: Overlap,
    settled: &[bool],
    parallel_from: usize,
    pre: &(impl Fn(u32, u32) -> u8 + Sync),
    visit: impl FnMut(u32, u32, u8) -> Step,
) {
    if let Some(sweep) = Sweep::new(boxes, settled, parallel_from) {
        sweep.search(ov, parallel_from, pre, visit);
    }
}

/// A search's filled strips and its state before the first row: the setup of
/// [`open_pairs_from`], apart from its search, so that a caller can prepare its own visits (the
/// narrow phase's records) on another thread meanwhile.
pub(super) struct Sweep {
    /// Per box: settled (the search's verdicts so far).
    done: Vec<bool>,
    axis: usize,
    /// `id[rank]`: the box of sweep rank `rank`.
    id: Vec<u32>,
    strip_start: Vec<u32>,
    strip_len: Vec<u32>,
    e: Entries,
    /// The entries of the box of rank r: `at[h][at_start[h][r]..at_start[h][r + 1]]` for
    /// h = 0, 1 (for settling it): its entries in the strips of the fill's two parts.
    at: [Vec<u32>; 2],
    at_start: [Vec<u32>; 2],
    /// `nxt[p] == p`: entry p open (or a sentinel, or p == ne); else a link toward the next
    /// open entry. `open[p]` says the same as a lane mask for the block scan of settled rows.
    nxt: Vec<u32>,
    open: Vec<u32>,
}

impl Sweep {
    /// The setup of a search of `boxes` with the initial verdicts `settled` (all open when
    /// empty), or `None` when it can visit no pair. From `parallel_from` entries' worth of
    /// boxes (two per box) the sort runs on another thread of the rayon pool, when it has more
    /// than one, while this one chooses the strips and counts their entries (neither needs the
    /// order), and then fills the entries of the later strips (the earlier ones here); the
    /// result is the same either way, but for `at` being split in two lists per box.
    pub(super) fn new(boxes: &[Box3], settled: &[bool], parallel_from: usize) -> Option<Sweep> {
        // Compiled with AVX when the CPU has it, as the search is (the fill's loops).
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            #[target_feature(enable = "avx")]
            unsafe fn new_avx(boxes: &[Box3], settled: &[bool], parallel_from: usize) -> Option<Sweep> {
                Sweep::build(boxes, settled, parallel_from)
            }
            // SAFETY: the CPU supports AVX (checked just above).
            return unsafe { new_avx(boxes, settled, parallel_from) };
        }
        Sweep::build(boxes, settled, parallel_from)
    }

    #[inline(always)]
    fn build(boxes: &[Box3], settled: &[bool], parallel_from: usize) -> Option<Sweep> {
        let n = boxes.len();
        let done = super::open_flags(n, settled)?;
        let (axis, a1) = sweep_axes(boxes);
        // Sweep order: boxes by their minimum on the sweep axis rounded down to f32, then index.
        // `rank` numbers boxes in that order; `id[rank]` is the box.
        // each box's key once (the sort and the entries both need it)
        let down: Vec<f32> = boxes.iter().map(|b| f32_down(b.min[axis])).collect();
        let order = || sweep_order(&down.iter().map(|&x| ordered_bits(x)).collect::<Vec<u32>>());
        // The strips and their entry counts (in box order: the counts do not depend on the
        // order), then strip s holds entries strip_start[s]..strip_start[s] + strip_len[s], in
        // sweep order, then sentinels (key +inf, empty box) to the next block, at least one,
        // which end every block scan inside the strip.
        let lengths = || {
            let strips = Strips::choose(boxes, a1);
            let mut strip_len = vec![0u32; strips.count as usize];
            for b in boxes {
                let (s0, s1) = (strips.of(b.min[a1]) as usize, strips.of(b.max[a1]) as usize);
                for l in &mut strip_len[s0..=s1] {
                    *l += 1;
                }
            }
            (strips, strip_len)
        };
        let ((strips, strip_len), id) = if 2 * n >= parallel_from && rayon::current_num_threads() > 1 {
            let mut id = Vec::new();
            let lengths = rayon::in_place_scope(|scope| {
                scope.spawn(|_| id = order());
                lengths()
            });
            (lengths, id)
        } else {
            (lengths(), order())
        };
        let range = |b: &Box3| (strips.of(b.min[a1]) as usize, strips.of(b.max[a1]) as usize);
        let sc = strips.count as usize;
        let mut strip_start = vec![0u32; sc + 1];
        for s in 0..sc {
            // at least one sentinel, and every strip starts a block (so the fill's two parts
            // split between blocks)
            strip_start[s + 1] = (strip_start[s] + strip_len[s] + 1).next_multiple_of(PAD as u32);
        }
        let ne = strip_start[sc] as usize;
        let mut e = Entries::new(ne);
        // The fill (about a sixth of the calling thread's instructions at 56k faces, 2 threads)
        // in two parts of whole strips, about half the entries each, the upper one on another
        // thread: the entry arrays are strip-contiguous, so each part writes its own slices,
        // and each keeps its own per-box entry lists (`at`), the lower part's strips first, so
        // a box's two lists together are its serial list. Serially, one part of all strips.
        let threaded = 2 * n >= parallel_from && rayon::current_num_threads() > 1 && sc > 1;
        let cut = if threaded {
            (1..sc).find(|&s| 2 * strip_start[s] as usize >= ne).unwrap_or(sc - 1)
        } else {
            sc
        };
        let (lower, upper) = e.split_at_mut(strip_start[cut] as usize);
        let part = |mut out: EntriesMut, strips: std::ops::Range<usize>| {
            fill_part(boxes, &id, &down, &range, &strip_start, strips, &mut out)
        };
        let (at0, at1) = if threaded {
            let mut hi = (Vec::new(), Vec::new());
            let lo = rayon::in_place_scope(|scope| {
                scope.spawn(|_| hi = part(upper, cut..sc));
                part(lower, 0..cut)
            });
            (lo, hi)
        } else {
            (part(lower, 0..cut), part(upper, cut..sc))
        };
        let at = [at0.0, at1.0];
        let at_start = [at0.1, at1.1];
        let mut nxt: Vec<u32> = (0..=ne as u32).collect();
        let mut open = vec![u32::MAX; ne];
        if done.contains(&true) {
            for p in 0..ne {
                let rank = e.rank(p);
                if rank != u32::MAX && done[id[(rank & !STARTS) as usize] as usize] {
                    nxt[p] = p as u32 + 1;
                    open[p] = 0;
                }
            }
        }
        Some(Sweep { done, axis, id, strip_start, strip_len, e, at, at_start, nxt, open })
    }

    /// The search (see [`for_each_open_pair_pretested`]) with the box test `ov`, listing
    /// candidates on other threads from `parallel_from` entries.
    pub(super) fn search(
        self,
        ov: Overlap,
        parallel_from: usize,
        pre: &(impl Fn(u32, u32) -> u8 + Sync),
        visit: impl FnMut(u32, u32, u8) -> Step,
    ) {
        // One copy of the scan per test, so the comparison is fixed inside the block loop, and
        // per instruction set: with AVX a block is one four-wide f64 comparison per bound and
        // the row's six bounds stay in registers (SSE2 spills them). Same comparisons, so the
        // same pairs.
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked just above).
            unsafe {
                return match ov {
                    Overlap::Strict => scan_avx::<true>(self, parallel_from, pre, visit),
                    Overlap::Inclusive => scan_avx::<false>(self, parallel_from, pre, visit),
                };
            }
        }
        match ov {
            Overlap::Strict => scan::<true, false>(self, parallel_from, pre, visit),
            Overlap::Inclusive => scan::<false, false>(self, parallel_from, pre, visit),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn scan_avx<const STRICT: bool>(
    sweep: Sweep,
    parallel_from: usize,
    pre: &(impl Fn(u32, u32) -> u8 + Sync),
    visit: impl FnMut(u32, u32, u8) -> Step,
) {
    scan::<STRICT, true>(sweep, parallel_from, pre, visit)
}

#[inline(always)]
fn scan<const STRICT: bool, const AVX: bool>(
    sweep: Sweep,
    parallel_from: usize,
    pre: &(impl Fn(u32, u32) -> u8 + Sync),
    visit: impl FnMut(u32, u32, u8) -> Step,
) {
    let Sweep { mut done, axis, id, strip_start, strip_len, e, at, at_start, mut nxt, mut open } = sweep;
    let (n, ne, sc) = (id.len(), e.len(), strip_len.len());
    let grid = Grid { e: &e, strip_start: &strip_start, strip_len: &strip_len, axis };
    let mut pairs = Pairs { id: &id, at: &at, at_start: &at_start, visit };
    let mut buf = vec![0u32; n + PAD];
    let threads = rayon::current_num_threads();
    if ne < parallel_from || threads < 2 || sc < 2 {
        grid.search::<STRICT, AVX, _>(0..sc, &mut done, &mut open, &mut nxt, &mut buf, &mut pairs);
        return;
    }
    // Threads: the first strips are searched here as above while other threads list the
    // candidates of the later strips (the same rows and blocks, from the initial verdicts: no
    // pair that the search here would visit is missing, and the extra ones are pairs of two
    // settled boxes, which `Pairs::one` skips). The lists are then visited here in strip order,
    // so the visits, their order and the budget's cut are the serial search's.
    let cuts = grid.chunks(threads.min(MAX_CHUNKS));
    // the initial verdicts for the lists (the search here changes its own), copied only when a
    // box starts settled (else every list starts from all open)
    let initial: Option<(Vec<u32>, Vec<bool>)> = done.contains(&true).then(|| (open.clone(), done.clone()));
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut lists: Vec<Option<(Vec<u64>, Vec<u8>)>> = vec![None; cuts.len() - 2];
    let stopped = rayon::in_place_scope(|scope| {
        for (k, slot) in lists.iter_mut().enumerate() {
            let (grid, initial, id, cancel) = (&grid, initial.as_ref().map(|(o, d)| (&o[..], &d[..])), &id, &cancel);
            let strips = cuts[k + 1]..cuts[k + 2];
            scope.spawn(move |_| *slot = grid.list_on::<STRICT, AVX>(strips, initial, id, pre, cancel));
        }
        let stopped = !grid.search_on::<STRICT, AVX, _>(0..cuts[1], &mut done, &mut open, &mut nxt, &mut buf, &mut pairs);
        if stopped {
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        stopped
    });
    if stopped {
        return;
    }
    for (k, list) in lists.iter().enumerate() {
        let go = match list {
            Some((list, hints)) => list
                .iter()
                .zip(hints)
                .all(|(&p, &h)| {
                    let ri = (p >> 32) as u32;
                    pairs.one(&mut done, cells(&mut open), &mut nxt, ri, id[ri as usize], p as u32, h)
                }),
            // the list outgrew its cap (boxes that all overlap): this part searched here, where
            // settled boxes are skipped
            None => grid.search::<STRICT, AVX, _>(cuts[k + 1]..cuts[k + 2], &mut done, &mut open, &mut nxt, &mut buf, &mut pairs),
        };
        if !go {
            return;
        }
    }
}

/// Entry count from which [`for_each_open_pair`] lists candidates on other threads (tuning
/// knob: about 16k faces; below it the thread hand-off costs more than it saves). A mesh of at
/// least this many faces always reaches it (every box makes at least one entry); `bench eval`
/// times such meshes on the pool's threads as well as on one.
pub const PARALLEL_FROM: usize = 32_768;

/// Most parts the strips are cut into for threads.
const MAX_CHUNKS: usize = 8;

/// The share of the entries the calling thread searches itself, relative to one other thread's
/// (tuning knob): it also runs every visit, of its own part and of the other threads' lists.
/// With 1.0 the other thread of a 2-thread pool finished its list well before the calling
/// thread its part (callgrind, 92k faces: 93.8M against 106.3M instructions; 56k: 34.8M against
/// 38.4M); at 0.9 they are about even (100.4M / 100.1M; 35.7M / 37.6M).
const OWN_SHARE: f64 = 0.9;

/// A list of more candidates than this many per entry of its part is abandoned (the part is
/// searched serially, skipping settled boxes), so that threads never cost more than O(entries)
/// memory beyond the serial search.
const LIST_CAP_PER_ENTRY: usize = 4;

/// The filled strips of a search, read-only (shared with the threads that list candidates).
struct Grid<'a> {
    e: &'a Entries,
    strip_start: &'a [u32],
    strip_len: &'a [u32],
    axis: usize,
}

/// The visits of a search: box ids by sweep rank, each rank's entries (for settling), the visitor.
struct Pairs<'a, V> {
    id: &'a [u32],
    at: &'a [Vec<u32>; 2],
    at_start: &'a [Vec<u32>; 2],
    visit: V,
}

impl<V: FnMut(u32, u32, u8) -> Step> Pairs<'_, V> {
    /// Visits the candidate of sweep ranks `ri` (the row, box `bi`) and `rj` (with its pre-test
    /// `hint`, 0 if none) unless both boxes are settled, and settles what the visit says; false = stop.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn one(&mut self, done: &mut [bool], open: &[Cell<u32>], nxt: &mut [u32], ri: u32, bi: u32, rj: u32, hint: u8) -> bool {
        let bj = self.id[rj as usize];
        let ((a, ra), (b, rb)) = if bi < bj { ((bi, ri), (bj, rj)) } else { ((bj, rj), (bi, ri)) };
        if done[a as usize] && done[b as usize] {
            return true;
        }
        let st = (self.visit)(a, b, hint);
        if st.settled_first || st.settled_second {
            for (flag, x, rx) in [(st.settled_first, a, ra), (st.settled_second, b, rb)] {
                if flag && !done[x as usize] {
                    done[x as usize] = true;
                    for (at, at_start) in self.at.iter().zip(self.at_start) {
                        settle(open, nxt, &at[at_start[rx as usize] as usize..at_start[rx as usize + 1] as usize]);
                    }
                }
            }
        }
        !st.stop
    }
}

impl Grid<'_> {
    /// Strip cuts `0 = c[0] < c[1] < … = count` into at most `parts` parts for threads: the
    /// first (the calling thread's) with [`OWN_SHARE`] of another part's entries.
    fn chunks(&self, parts: usize) -> Vec<usize> {
        let sc = self.strip_len.len();
        let parts = parts.min(sc).max(2);
        let total = self.strip_start[sc] as f64;
        let unit = total / (OWN_SHARE + (parts - 1) as f64);
        let mut cuts = vec![0];
        for k in 1..parts {
            let want = unit * (OWN_SHARE + (k - 1) as f64);
            let s = self.strip_start.partition_point(|&x| (x as f64) < want).clamp(cuts[k - 1] + 1, sc - (parts - k));
            cuts.push(s);
        }
        cuts.push(sc);
        cuts
    }

    /// The block scan of row entry `i`: the ranks of its candidates into `buf` (returns how
    /// many). A settled row (`row_done`) only needs open partners: with `nxt` its blocks start at
    /// open entries (settled runs skipped), and `open` masks settled lanes out (`LINKS`: `nxt` is the search's links, else unused).
    #[inline(always)]
    fn row<const STRICT: bool, const AVX: bool, const LINKS: bool>(
        &self,
        v: &View,
        i: usize,
        row_done: bool,
        nxt: &mut [u32],
        buf: &mut [u32],
    ) -> usize {
        // the entry's own copy of the box: consecutive rows, no fetch through `id`
        let (rb, l) = (&v.b[i / PAD], i % PAD);
        let h = -f32_down(-rb.hi[self.axis][l]);
        // a pair is reported in the strip where the later-starting box starts
        let own = rb.rank[l] & STARTS != 0;
        // Branch-free compaction (survivors are few and unpredictable) of the blocks'
        // overlapping entries into `buf`, visited once the row is scanned. A visit can settle
        // only the row's box and the partner's, whose one entry in this strip is behind the
        // scan, so scanning before visiting sees the entries a lazy scan would.
        let rv = RowLanes::of::<AVX>(rb, l, h, own);
        // one loop per kind of row, so that an open row's blocks neither load the open flags
        // nor branch on links
        if !row_done {
            blocks::<STRICT, AVX, false, false>(v, i + 1, &rv, nxt, buf)
        } else if LINKS {
            blocks::<STRICT, AVX, true, true>(v, i + 1, &rv, nxt, buf)
        } else {
            blocks::<STRICT, AVX, true, false>(v, i + 1, &rv, nxt, buf)
        }
    }

    /// [`Grid::search`] inside a closure (the scope of the threads), which is not compiled with
    /// the caller's instruction set: `AVX` only when the CPU has AVX (checked by the caller).
    fn search_on<const STRICT: bool, const AVX: bool, V: FnMut(u32, u32, u8) -> Step>(
        &self,
        strips: std::ops::Range<usize>,
        done: &mut [bool],
        open: &mut [u32],
        nxt: &mut [u32],
        buf: &mut [u32],
        pairs: &mut Pairs<'_, V>,
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if AVX {
            #[target_feature(enable = "avx")]
            unsafe fn search_avx<const STRICT: bool, V: FnMut(u32, u32, u8) -> Step>(
                g: &Grid,
                strips: std::ops::Range<usize>,
                done: &mut [bool],
                open: &mut [u32],
                nxt: &mut [u32],
                buf: &mut [u32],
                pairs: &mut Pairs<'_, V>,
            ) -> bool {
                g.search::<STRICT, true, V>(strips, done, open, nxt, buf, pairs)
            }
            // SAFETY: `AVX` is set only after the CPU was found to support AVX
            // (`Sweep::search`).
            return unsafe { search_avx::<STRICT, V>(self, strips, done, open, nxt, buf, pairs) };
        }
        self.search::<STRICT, false, V>(strips, done, open, nxt, buf, pairs)
    }

    /// The serial search of `strips`, visiting each row's candidates after its scan; false =
    /// a visit said stop. Inlined into the caller so that it is compiled with the caller's
    /// instruction set (AVX).
    #[inline(always)]
    fn search<const STRICT: bool, const AVX: bool, V: FnMut(u32, u32, u8) -> Step>(
        &self,
        strips: std::ops::Range<usize>,
        done: &mut [bool],
        open: &mut [u32],
        nxt: &mut [u32],
        buf: &mut [u32],
        pairs: &mut Pairs<'_, V>,
    ) -> bool {
        let open = cells(open);
        let v = View::of(self.e, open);
        for s in strips {
            let first = self.strip_start[s] as usize;
            for i in first..first + self.strip_len[s] as usize {
                let ri = v.rank(i) & !STARTS;
                let bi = pairs.id[ri as usize];
                let row_done = done[bi as usize];
                let cnt = self.row::<STRICT, AVX, true>(&v, i, row_done, nxt, buf);
                for &rj in &buf[..cnt] {
                    if !pairs.one(done, open, nxt, ri, bi, rj, 0) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// [`Grid::list`] on a thread of its own: `AVX` only when the CPU has AVX (checked by the
    /// caller of the search), as on the calling thread.
    fn list_on<const STRICT: bool, const AVX: bool>(
        &self,
        strips: std::ops::Range<usize>,
        initial: Initial,
        id: &[u32],
        pre: &(impl Fn(u32, u32) -> u8 + Sync),
        cancel: &std::sync::atomic::AtomicBool,
    ) -> Option<(Vec<u64>, Vec<u8>)> {
        #[cfg(target_arch = "x86_64")]
        if AVX {
            #[target_feature(enable = "avx")]
            unsafe fn list_avx<const STRICT: bool>(
                g: &Grid,
                strips: std::ops::Range<usize>,
                initial: Initial,
                id: &[u32],
                pre: &(impl Fn(u32, u32) -> u8 + Sync),
                cancel: &std::sync::atomic::AtomicBool,
            ) -> Option<(Vec<u64>, Vec<u8>)> {
                g.list::<STRICT, true>(strips, initial, id, pre, cancel)
            }
            // SAFETY: `AVX` is set only after the CPU was found to support AVX
            // (`Sweep::search`); a new thread runs on the same CPU features.
            return unsafe { list_avx::<STRICT>(self, strips, initial, id, pre, cancel) };
        }
        self.list::<STRICT, false>(strips, initial, id, pre, cancel)
    }

    /// The candidates of `strips` from the initial verdicts, as (row rank, partner rank) packed
    /// in a u64, in the order [`Grid::search`] meets them, with their pre-tests (0 for a pair of
    /// two initially settled boxes, which no visit needs); `None` when cancelled or past
    /// [`LIST_CAP_PER_ENTRY`].
    #[inline(always)]
    fn list<const STRICT: bool, const AVX: bool>(
        &self,
        strips: std::ops::Range<usize>,
        initial: Initial,
        id: &[u32],
        pre: &(impl Fn(u32, u32) -> u8 + Sync),
        cancel: &std::sync::atomic::AtomicBool,
    ) -> Option<(Vec<u64>, Vec<u8>)> {
        let (first, end) = (self.strip_start[strips.start] as usize, self.strip_start[strips.end] as usize);
        let cap = LIST_CAP_PER_ENTRY * (end - first) + 1024;
        let (mut out, mut hints): (Vec<u64>, Vec<u8>) = (Vec::new(), Vec::new());
        let mut buf = vec![0u32; id.len() + PAD];
        // the thread's own copy: the flags are read through cells, as the search's are
        let mut open = match initial {
            Some((open0, _)) => open0.to_vec(),
            None => vec![u32::MAX; self.e.len()],
        };
        let settled0 = |b: u32| initial.is_some_and(|(_, done0)| done0[b as usize]);
        let v = View::of(self.e, cells(&mut open));
        for s in strips {
            if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                return None;
            }
            let first = self.strip_start[s] as usize;
            for i in first..first + self.strip_len[s] as usize {
                let ri = v.rank(i) & !STARTS;
                let bi = id[ri as usize];
                let cnt = self.row::<STRICT, AVX, false>(&v, i, settled0(bi), &mut [], &mut buf);
                if out.len() + cnt > cap {
                    return None;
                }
                for &rj in &buf[..cnt] {
                    let bj = id[rj as usize];
                    let (a, b) = if bi < bj { (bi, bj) } else { (bj, bi) };
                    out.push((ri as u64) << 32 | rj as u64);
                    hints.push(if settled0(a) && settled0(b) { 0 } else { pre(a, b) });
                }
            }
        }
        Some((out, hints))
    }
}

/// The verdicts a search started from, for the threads that list candidates: the open flags of
/// the entries and the settled flags of the boxes, or `None` when no box started settled (all
/// entries open).
type Initial<'a> = Option<(&'a [u32], &'a [bool])>;

/// `open` as cells, so that a search's [`View`] can hold it while visits clear flags.
#[inline(always)]
fn cells(open: &mut [u32]) -> &[Cell<u32>] {
    Cell::from_mut(open).as_slice_of_cells()
}

/// Marks a box's entries `at` (one per strip of its range) settled.
#[inline(never)]
fn settle(open: &[Cell<u32>], nxt: &mut [u32], at: &[u32]) {
    for &p in at {
        nxt[p as usize] = p + 1;
        open[p as usize].set(0);
    }
}

/// Rank bit of an entry whose box starts (on the strip axis) in the entry's strip (ranks are
/// below 2^31: boxes are indexed by u32 and sentinels are `u32::MAX`).
const STARTS: u32 = 1 << 31;

/// The strips' entries in blocks of four (see [`for_each_open_pair`]): the f64 box itself in
/// sweep order, so the exact test runs on consecutive memory, four entries per instruction,
/// instead of fetching each candidate's box through its index. Each block holds all fields of
/// its four entries (structure of arrays inside the block), so a block scan reaches them through
/// one base pointer: with nine arrays the scan reloaded eight base pointers from the stack on
/// every block (57 instructions a block on the 5,776-face corpus mesh).
#[derive(Clone, Copy)]
#[repr(C, align(32))]
struct Block {
    /// Box minimum per axis (`+inf` for a sentinel).
    lo: [[f64; PAD]; 3],
    /// Box maximum per axis (`-inf` for a sentinel).
    hi: [[f64; PAD]; 3],
    /// Sweep key, rounded down (`+inf` for a sentinel).
    key: [f32; PAD],
    /// Sweep rank of the entry's box, with [`STARTS`] (`u32::MAX` for a sentinel).
    rank: [u32; PAD],
}

impl Block {
    const SENTINELS: Block = Block {
        lo: [[f64::INFINITY; PAD]; 3],
        hi: [[f64::NEG_INFINITY; PAD]; 3],
        key: [f32::INFINITY; PAD],
        rank: [u32::MAX; PAD],
    };
}

struct Entries {
    /// Entry `p` is lane `p % PAD` of block `p / PAD`.
    b: Vec<Block>,
}

impl Entries {
    /// `len` entries (a multiple of [`PAD`]), all sentinels.
    fn new(len: usize) -> Entries {
        debug_assert!(len % PAD == 0);
        Entries { b: vec![Block::SENTINELS; len / PAD] }
    }

    fn len(&self) -> usize {
        PAD * self.b.len()
    }

    #[inline(always)]
    fn rank(&self, p: usize) -> u32 {
        self.b[p / PAD].rank[p % PAD]
    }

    /// The entries before `mid` (a multiple of [`PAD`]) and from `mid` on, as two writable parts.
    fn split_at_mut(&mut self, mid: usize) -> (EntriesMut<'_>, EntriesMut<'_>) {
        debug_assert!(mid % PAD == 0);
        let (b0, b1) = self.b.split_at_mut(mid / PAD);
        (EntriesMut { base: 0, b: b0 }, EntriesMut { base: mid, b: b1 })
    }
}

/// Entries `base..base + PAD * b.len()` of [`Entries`], writable (one part of the fill).
struct EntriesMut<'a> {
    base: usize,
    b: &'a mut [Block],
}

/// Fills the entries of `strips` (whose entries are `out`) with every box in sweep order
/// (`id`) and returns, per rank, its entries there: the list `at` and its starts `at_start`
/// (one per rank and one past the end).
#[inline(always)]
fn fill_part(
    boxes: &[Box3],
    id: &[u32],
    down: &[f32],
    range: &impl Fn(&Box3) -> (usize, usize),
    strip_start: &[u32],
    strips: std::ops::Range<usize>,
    out: &mut EntriesMut,
) -> (Vec<u32>, Vec<u32>) {
    if strips.is_empty() {
        return (Vec::new(), vec![0; id.len() + 1]);
    }
    let len = PAD * out.b.len();
    let mut fill: Vec<u32> = strip_start[strips.clone()].iter().map(|&p| p - out.base as u32).collect();
    let mut at: Vec<u32> = Vec::with_capacity(len);
    let mut at_start: Vec<u32> = Vec::with_capacity(id.len() + 1);
    let base = out.base as u32;
    for (r, &i) in id.iter().enumerate() {
        let b = &boxes[i as usize];
        let (s0, s1) = range(b);
        let key = down[i as usize];
        at_start.push(at.len() as u32);
        // the box's strips within this part (empty when it lies in the other one)
        for s in s0.max(strips.start)..(s1 + 1).min(strips.end) {
            let f = &mut fill[s - strips.start];
            let p = *f as usize;
            *f += 1;
            at.push(p as u32 + base);
            // one bounds check for the eight stores
            let (blk, l) = (&mut out.b[p / PAD], p % PAD);
            blk.rank[l] = r as u32 | if s == s0 { STARTS } else { 0 };
            blk.key[l] = key;
            for k in 0..3 {
                (blk.lo[k][l], blk.hi[k][l]) = (b.min[k], b.max[k]);
            }
        }
    }
    at_start.push(at.len() as u32);
    (at, at_start)
}

/// The blocks and open flags of a search's block scans, made once per search.
struct View<'a> {
    b: &'a [Block],
    /// The open flags (see `scan`), as cells: visits clear them between the rows of one view;
    /// `PAD * b.len()` of them.
    open: &'a [Cell<u32>],
}

impl<'a> View<'a> {
    #[inline(always)]
    fn of(e: &'a Entries, open: &'a [Cell<u32>]) -> View<'a> {
        View { b: &e.b, open: &open[..e.len()] }
    }

    #[inline(always)]
    fn rank(&self, p: usize) -> u32 {
        self.b[p / PAD].rank[p % PAD]
    }
}

/// A row's box and sweep bound, broadcast once for its block scan.
struct RowLanes {
    #[cfg(target_arch = "x86_64")]
    lo: [std::arch::x86_64::__m128d; 3],
    #[cfg(target_arch = "x86_64")]
    hi: [std::arch::x86_64::__m128d; 3],
    #[cfg(target_arch = "x86_64")]
    lo4: [std::arch::x86_64::__m256d; 3],
    #[cfg(target_arch = "x86_64")]
    hi4: [std::arch::x86_64::__m256d; 3],
    #[cfg(target_arch = "x86_64")]
    h: std::arch::x86_64::__m128,
    #[cfg(not(target_arch = "x86_64"))]
    row: Box3,
    #[cfg(not(target_arch = "x86_64"))]
    h: f32,
    /// Lanes that pass whether or not their entry starts in the strip: all (15) when the row's
    /// own entry starts there, else none.
    own: u32,
}

impl RowLanes {
    /// `AVX` only when the caller runs with AVX enabled.
    #[inline(always)]
    /// The row is lane `l` of block `b`, broadcast straight from there (AVX has no broadcast
    /// from a register: two instructions per bound).
    fn of<const AVX: bool>(b: &Block, l: usize, h: f32, own: bool) -> RowLanes {
        let own = if own { 15 } else { 0 };
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            // SAFETY: SSE2 is part of the x86_64 baseline; the AVX broadcasts run only when the
            // caller has checked for AVX (`AVX`). These only broadcast values read through
            // references.
            unsafe {
                if AVX {
                    RowLanes {
                        lo: [_mm_setzero_pd(); 3],
                        hi: [_mm_setzero_pd(); 3],
                        lo4: b.lo.each_ref().map(|a| _mm256_broadcast_sd(&a[l])),
                        hi4: b.hi.each_ref().map(|a| _mm256_broadcast_sd(&a[l])),
                        h: _mm_set1_ps(h),
                        own,
                    }
                } else {
                    RowLanes {
                        lo: b.lo.each_ref().map(|a| _mm_load1_pd(&a[l])),
                        hi: b.hi.each_ref().map(|a| _mm_load1_pd(&a[l])),
                        lo4: [_mm256_setzero_pd(); 3],
                        hi4: [_mm256_setzero_pd(); 3],
                        h: _mm_set1_ps(h),
                        own,
                    }
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        RowLanes { row: Box3 { min: b.lo.map(|a| a[l]), max: b.hi.map(|a| a[l]) }, h, own }
    }
}

/// The width of one scan block ([`Block`]); every strip starts a block and is followed by at
/// least one sentinel (a scan ends in the block holding the strip's first sentinel at the latest).
const PAD: usize = 4;

/// The block scan of a row from entry `first` (see [`Grid::row`]): with `OPEN` only open
/// partners (a settled row), with `SKIP` too its blocks start at open entries through `nxt`.
///
/// Aligned blocks (one base pointer for all fields): the block holding the next entry to scan,
/// its lanes below that entry masked out (with the sentinels of the strip before, if any), so
/// the entries scanned, and their order, are those of a scan of blocks starting at the entry.
#[inline(always)]
fn blocks<const STRICT: bool, const AVX: bool, const OPEN: bool, const SKIP: bool>(
    v: &View,
    first: usize,
    rv: &RowLanes,
    nxt: &mut [u32],
    buf: &mut [u32],
) -> usize {
    let at = |j: usize| (j / PAD, 15u32 << (j % PAD) & 15);
    let (mut k, mut lanes) = at(if SKIP { next_open(nxt, first as u32) as usize } else { first });
    let mut cnt = 0;
    loop {
        let (pass, end) = block::<STRICT, AVX, OPEN>(v, k, rv);
        let end = end & lanes;
        cnt += compact::<AVX>(buf, cnt, &v.b[k].rank, pass & lanes & !end);
        if end != 0 {
            return cnt;
        }
        (k, lanes) = if SKIP { at(next_open(nxt, (PAD * (k + 1)) as u32) as usize) } else { (k + 1, 15) };
    }
}

/// Block `k` (entries `4k..4k + 4`) of the entries against a row: bit `l` of the first mask says
/// entry `4k + l` passes the exact box test (strict if `STRICT`, else inclusive), starts in the
/// strip or the row's lanes say `own`, and is open or not `OPEN`, bit `l` of the
/// second that its sweep key exceeds the row's sweep bound (that entry and, in sweep order,
/// every later one of the strip cannot overlap).
#[inline(always)]
fn block<const STRICT: bool, const AVX: bool, const OPEN: bool>(e: &View, k: usize, r: &RowLanes) -> (u32, u32) {
    let b = &e.b[k];
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86_64 baseline and the AVX branch runs only when the caller
        // has checked for AVX (`AVX`); every load reads one of the block's four-lane arrays (or
        // two lanes of one, at 0 or 2), or the four open flags sliced above; unaligned loads.
        unsafe {
            let end = _mm_movemask_ps(_mm_cmpgt_ps(_mm_loadu_ps(b.key.as_ptr()), r.h));
            let half = |o: usize| {
                let ld = |a: &[f64; PAD]| _mm_loadu_pd(a.as_ptr().add(o));
                let before = |a, b| if STRICT { _mm_cmplt_pd(a, b) } else { _mm_cmple_pd(a, b) };
                let axis = |k: usize| _mm_and_pd(before(ld(&b.lo[k]), r.hi[k]), before(r.lo[k], ld(&b.hi[k])));
                _mm_movemask_pd(_mm_and_pd(_mm_and_pd(axis(0), axis(1)), axis(2)))
            };
            let pass = if AVX {
                let ld = |a: &[f64; PAD]| _mm256_loadu_pd(a.as_ptr());
                let before = |a, b| if STRICT { _mm256_cmp_pd::<_CMP_LT_OQ>(a, b) } else { _mm256_cmp_pd::<_CMP_LE_OQ>(a, b) };
                let axis = |k: usize| _mm256_and_pd(before(ld(&b.lo[k]), r.hi4[k]), before(r.lo4[k], ld(&b.hi[k])));
                _mm256_movemask_pd(_mm256_and_pd(_mm256_and_pd(axis(0), axis(1)), axis(2)))
            } else {
                half(0) | half(2) << 2
            };
            // loaded on every block (no branch on the row's flag)
            let starts = _mm_movemask_ps(_mm_castsi128_ps(_mm_loadu_si128(b.rank.as_ptr().cast()))) as u32 | r.own;
            let open = if OPEN {
                let open = &e.open[PAD * k..PAD * k + PAD];
                // `Cell<u32>` has the layout of `u32`, and nothing writes the cells during the load
                _mm_movemask_ps(_mm_castsi128_ps(_mm_loadu_si128(open.as_ptr().cast()))) as u32
            } else {
                15
            };
            (pass as u32 & starts & open, end as u32)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let (mut pass, mut end) = (0, 0);
        for l in 0..PAD {
            end |= ((b.key[l] > r.h) as u32) << l;
            let before = |a: f64, b: f64| if STRICT { a < b } else { a <= b };
            let overlaps = (0..3).all(|k| before(b.lo[k][l], r.row.max[k]) & before(r.row.min[k], b.hi[k][l]));
            let ok = (r.own != 0 || b.rank[l] & STARTS != 0) && (!OPEN || e.open[PAD * k + l].get() != 0) && overlaps;
            pass |= (ok as u32) << l;
        }
        (pass, end)
    }
}

/// Appends the ranks (of one block) whose bit is set in `m` (< 16) to `buf` at `cnt`, in order;
/// returns how many. Writes four values at `cnt` whatever `m` (the buffer has `PAD` spare). With
/// AVX (so SSSE3) one byte shuffle by a table, else a branch-free loop.
#[inline(always)]
fn compact<const AVX: bool>(buf: &mut [u32], cnt: usize, rank: &[u32; PAD], m: u32) -> usize {
    assert!(cnt + PAD <= buf.len() && m < 16);
    #[cfg(target_arch = "x86_64")]
    if AVX {
        use std::arch::x86_64::*;
        // SAFETY: the caller runs with AVX enabled (`AVX`), which includes SSSE3; the load reads
        // the four ranks and the store writes four u32 inside `buf` (asserted above); `m`
        // indexes the 16-entry tables.
        unsafe {
            let v = _mm_and_si128(_mm_loadu_si128(rank.as_ptr().cast()), _mm_set1_epi32(!STARTS as i32));
            let s = _mm_loadu_si128(COMPACT.0[m as usize].as_ptr().cast());
            _mm_storeu_si128(buf.as_mut_ptr().add(cnt).cast(), _mm_shuffle_epi8(v, s));
        }
        return COMPACT_LEN[m as usize] as usize;
    }
    // `c & 3` stays inside `dst`
    let dst = &mut buf[cnt..cnt + PAD];
    let mut c = 0;
    for k in 0..PAD {
        dst[c & 3] = rank[k] & !STARTS;
        c += (m >> k) as usize & 1;
    }
    c
}

/// Byte shuffles moving the set lanes of a four-bit mask to the front, in order (`0x80`: zero).
#[repr(align(16))]
struct Shuffles([[u8; 16]; 16]);

const COMPACT: Shuffles = {
    let mut t = [[0x80u8; 16]; 16];
    let mut m = 0;
    while m < 16 {
        let mut out = 0;
        let mut lane = 0;
        while lane < 4 {
            if m >> lane & 1 != 0 {
                let mut b = 0;
                while b < 4 {
                    t[m][4 * out + b] = (4 * lane + b) as u8;
                    b += 1;
                }
                out += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    Shuffles(t)
};

/// Set bits of a four-bit mask.
const COMPACT_LEN: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_same_pairs_as_brute_force() {
        let mut next = crate::sampling::test_unit_stream(5);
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
        for ov in [Overlap::Inclusive, Overlap::Strict] {
            let f = |a: &Box3, b: &Box3| ov.test(a, b);
            let mut got = Vec::new();
            for_each_candidate_pair(&boxes, ov, |i, j| got.push((i, j)));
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
                for ov in [Overlap::Inclusive, Overlap::Strict] {
                    let f = |a: &Box3, b: &Box3| ov.test(a, b);
                    let mut got = Vec::new();
                    for_each_candidate_pair(&boxes, ov, |i, j| got.push((i, j)));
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
    fn ties_and_single_ulp_gaps_match_brute_force() {
        // Boxes whose faces touch exactly, or miss or overlap by one f64 ulp (below f32
        // resolution, where a rounded pre-test cannot decide), on every axis, with settled rows.
        let mut boxes = Vec::new();
        for k in 0..3 {
            for (i, d) in [-1i32, 0, 1].into_iter().enumerate() {
                let x = 0.3 + 0.01 * (i + 3 * k) as f64;
                let mut lo = [0.0, 0.0, 0.0];
                let mut hi = [1.0, 1.0, 1.0];
                hi[k] = x;
                boxes.push(Box3 { min: lo, max: hi });
                lo[k] = match d {
                    -1 => x.next_down(),
                    0 => x,
                    _ => x.next_up(),
                };
                hi[k] = lo[k] + 0.5;
                boxes.push(Box3 { min: lo, max: hi });
            }
        }
        let n = boxes.len();
        for ov in [Overlap::Inclusive, Overlap::Strict] {
            for settle in [false, true] {
                let settled: Vec<bool> = (0..n).map(|i| settle && i % 3 == 0).collect();
                let mut got = Vec::new();
                for_each_open_pair(&boxes, ov, &settled, |i, j| {
                    got.push((i, j));
                    Step::CONTINUE
                });
                got.sort_unstable();
                let want: Vec<(u32, u32)> = (0..n as u32)
                    .flat_map(|i| (i + 1..n as u32).map(move |j| (i, j)))
                    .filter(|&(i, j)| !(settled[i as usize] && settled[j as usize]))
                    .filter(|&(i, j)| ov.test(&boxes[i as usize], &boxes[j as usize]))
                    .collect();
                assert_eq!(got, want, "{ov:?}, settled {settle}");
            }
        }
    }

    #[test]
    fn radix_sweep_order_equals_the_packed_sort() {
        let mut s = 9u64;
        for (n, spread) in [(2047usize, 1u64 << 32), (2048, 1 << 32), (5000, 1 << 32), (9000, 7), (3000, 1 << 12), (4096, 1)] {
            let key: Vec<u32> = (0..n)
                .map(|_| {
                    s = crate::sampling::mix64(s);
                    (s % spread) as u32
                })
                .collect();
            let mut want: Vec<u64> = key.iter().enumerate().map(|(i, &x)| (x as u64) << 32 | i as u64).collect();
            want.sort_unstable();
            let want: Vec<u32> = want.iter().map(|&k| k as u32).collect();
            assert_eq!(sweep_order(&key), want, "{n} keys below {spread}");
        }
    }

    #[test]
    fn compaction_tables_keep_lanes_in_order() {
        let rank = [7u32 | STARTS, 8, 9 | STARTS, 10];
        for m in 0..16u32 {
            let want: Vec<u32> = (0..4).filter(|&k| m >> k & 1 != 0).map(|k| rank[k] & !STARTS).collect();
            for avx in [false, true] {
                if avx && !cfg!(target_arch = "x86_64") {
                    continue;
                }
                #[cfg(target_arch = "x86_64")]
                if avx && !std::arch::is_x86_feature_detected!("avx") {
                    continue;
                }
                let mut buf = vec![0u32; 2 + PAD];
                let n = if avx { compact::<true>(&mut buf, 2, &rank, m) } else { compact::<false>(&mut buf, 2, &rank, m) };
                assert_eq!(&buf[2..2 + n], &want[..], "mask {m:04b}, avx {avx}");
            }
        }
    }

    /// Everything a setup built, as comparable values (floats by their bits).
    fn setup_fields(s: &Sweep) -> Vec<Vec<u64>> {
        let u = |v: &[u32]| v.iter().map(|&x| x as u64).collect::<Vec<u64>>();
        let mut f = vec![
            s.done.iter().map(|&d| d as u64).collect(),
            vec![s.axis as u64],
            u(&s.id),
            u(&s.strip_start),
            u(&s.strip_len),
            s.e.b.iter().flat_map(|b| b.rank.map(|x| x as u64)).collect(),
            s.e.b.iter().flat_map(|b| b.key.map(|x| x.to_bits() as u64)).collect(),
            // each box's entries, the two parts' lists together (the serial list), and their starts
            (0..s.id.len()).flat_map(|r| s.at.iter().zip(&s.at_start).flat_map(move |(at, st)| at[st[r] as usize..st[r + 1] as usize].iter().map(|&p| p as u64))).collect(),
            (0..=s.id.len()).map(|r| s.at_start.iter().map(|st| st[r] as u64).sum()).collect(),
            u(&s.nxt),
            u(&s.open),
        ];
        f.extend((0..6).map(|a| s.e.b.iter().flat_map(|b| if a < 3 { b.lo[a] } else { b.hi[a - 3] }.map(|x| x.to_bits())).collect()));
        f
    }

    /// `n` boxes with centres from `next` in the unit cube and half-extents up to `size`
    /// (centre, then half-extents, three draws each, box by box).
    fn random_boxes(next: &mut impl FnMut() -> f64, n: usize, size: f64) -> Vec<Box3> {
        (0..n)
            .map(|_| {
                let c = [next(), next(), next()];
                let h = [next() * size, next() * size, next() * size];
                Box3 { min: [0, 1, 2].map(|k| c[k] - h[k]), max: [0, 1, 2].map(|k| c[k] + h[k]) }
            })
            .collect()
    }

    #[test]
    fn setup_on_threads_equals_the_serial_setup() {
        // `Sweep::new` with its sort on another thread (threshold 0, pools of 1–3 threads)
        // against the serial setup: the same strips, entries, links and flags, including the
        // inputs with nothing to visit (no or one box, every box settled).
        let mut next = crate::sampling::test_unit_stream(13);
        for (n, size) in [(0usize, 0.1), (1, 0.1), (2, 0.5), (9, 0.5), (700, 0.3), (5000, 0.02)] {
            let boxes = random_boxes(&mut next, n, size);
            let some: Vec<bool> = (0..n).map(|i| i % 3 == 0).collect();
            for settled in [Vec::new(), some, vec![true; n]] {
                let serial = Sweep::new(&boxes, &settled, usize::MAX);
                let all_settled = !settled.is_empty() && settled.iter().all(|&d| d);
                assert_eq!(serial.is_some(), n >= 2 && !all_settled, "{n} boxes");
                let serial = serial.as_ref().map(setup_fields);
                for threads in 1..=3 {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                    let threaded = pool.install(|| Sweep::new(&boxes, &settled, 0));
                    // with threads and several strips the fill ran in two parts (the lists of
                    // both are compared, joined, with the serial ones)
                    if let Some(t) = &threaded {
                        let split = threads > 1 && t.strip_len.len() > 1;
                        assert_eq!(!t.at[1].is_empty(), split, "{n} boxes, {threads} threads");
                        assert!(split || t.at[0].len() == t.strip_len.iter().sum::<u32>() as usize);
                        // every strip starts a block, with at least one sentinel after it
                        for (s, w) in t.strip_start.windows(2).enumerate() {
                            assert!(w[0] as usize % PAD == 0 && w[0] + t.strip_len[s] < w[1], "{n} boxes, strip {s}");
                            assert_eq!(t.e.rank(w[1] as usize - 1), u32::MAX);
                        }
                    }
                    let threaded = threaded.as_ref().map(setup_fields);
                    assert_eq!(threaded, serial, "{n} boxes, {} settled, {threads} threads", settled.len());
                }
            }
        }
    }

    #[test]
    fn threads_visit_what_the_serial_search_visits() {
        // The threaded search, forced on small inputs (threshold 0) in pools of 1–3 threads,
        // against the serial one: the same visits in the same order, with visits that settle
        // boxes, initially settled boxes, a stop, and dense boxes whose lists outgrow their cap.
        let mut next = crate::sampling::test_unit_stream(11);
        for (n, size) in [(3000usize, 0.03), (600, 0.3), (9, 0.5)] {
            let boxes = random_boxes(&mut next, n, size);
            for ov in [Overlap::Strict, Overlap::Inclusive] {
                for (pre, stop_at) in [(false, usize::MAX), (true, usize::MAX), (false, 700)] {
                    let settled: Vec<bool> = if pre { (0..n).map(|i| i % 4 == 0).collect() } else { Vec::new() };
                    let run = |from: usize| {
                        let mut seen = Vec::new();
                        let pre = |a: u32, b: u32| 1 + (crate::sampling::mix64((a as u64) << 32 | b as u64) % 200) as u8;
                        open_pairs_from(&boxes, ov, &settled, from, &pre, |a, b, p| {
                            // a pre-test given is the pre-test of the pair (threads run them)
                            assert!(p == 0 || p == pre(a, b), "pre-test of ({a}, {b})");
                            seen.push((a, b));
                            let h = crate::sampling::mix64((a as u64) << 32 | b as u64);
                            Step { settled_first: h % 5 == 0, settled_second: h % 7 == 0, stop: seen.len() >= stop_at }
                        });
                        seen
                    };
                    let serial = run(usize::MAX);
                    assert!(serial.len() > 10, "{n} boxes: {} visits", serial.len());
                    for threads in 1..=3 {
                        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                        let threaded = pool.install(|| run(0));
                        assert_eq!(threaded, serial, "{n} boxes, {ov:?}, settled {pre}, stop {stop_at}, {threads} threads");
                    }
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
        for_each_open_pair(&boxes, Overlap::Strict, &[], |_, _| {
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
