//! Output-sensitive per-face self-intersection verdicts: which faces intersect, not which pairs.
//!
//! Gives exactly the faces [`super::self_intersections`] puts in at least one pair (both modes),
//! with work bounded by the distinct geometry instead of the number of overlapping face pairs:
//!
//! * **Identical faces are grouped** by their sorted vertex-index key before the broad phase, so
//!   100k copies of one face are one box. Within a group the verdict is known without a test:
//!   two faces on the same three distinct indices intersect in both modes (vcglib's "three shared
//!   vertices", CGAL's "same vertex set") — in meshlab mode only if their common box strictly
//!   overlaps itself (positive extent on every axis), since vcglib never pairs faces whose boxes
//!   merely touch; faces repeating an index share ≥ 5 of vcglib's 9 corner pairs and never
//!   intersect each other. In exact mode a degenerate group (repeated index, collinear corners) is
//!   reported and takes no part in the search, as in [`super::exact`].
//! * Between two groups the narrow-phase test depends on the corner **order** of each face and on
//!   which face has the lower index (vcglib's tests are not symmetric in floating point). So a
//!   group is split into variants (distinct ordered triples, at most 6), each with its members'
//!   lowest and highest face index; a test of variant `v` before variant `w` is needed only if
//!   some member of `v` has a lower index than some member of `w`, and a hit marks "members of `v`
//!   below `max(w)`" and "members of `w` above `min(v)`". Two thresholds per variant say which of
//!   its members are hit, so the result equals the face-by-face search bit for bit.
//! * **Settled boxes are not tested again**: a group whose members are all known to intersect is
//!   settled, a pair of two settled groups is skipped, and the BVH skips whole node pairs whose
//!   boxes are all settled.
//! * A **candidate-pair budget** bounds the narrow-phase tests per mesh; past it the search stops
//!   and says so, with the faces found so far (a lower bound).
//! * **Threads** (large meshes, [`super::sweep`]): the threads that list the sweep's later
//!   candidates also run, ahead, the tests of the pairs of one variant each (`Narrow::pretest`);
//!   the search still decides, in its own order and state, which tests it needs and counts, and
//!   takes a result run ahead instead of running the test (tests are pure, so it is the same).
//!   The meshlab-mode records are prepared on another thread beside the sweep's setup, and the
//!   groups' boxes and verdicts are split among the pool's threads before it.

use mesh::Mesh;

use super::{exact, meshlab, Box3, BroadPhase, Overlap, SiMode, Step};

/// Default of `--max-pairs`: narrow-phase tests per mesh before the search gives up (about a
/// minute of single-thread work at the worst measured rate).
pub const DEFAULT_MAX_PAIRS: u64 = 200_000_000;

/// Variants from which meshlab mode prepares its records on threads (when the rayon pool has
/// more than one; tuning knob, as the sweep's own threshold).
const PARALLEL_FROM: usize = 16_384;

/// Per-face verdicts of [`intersecting_faces`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FaceHits {
    /// `hit[f]`: face `f` is in at least one intersecting pair (degenerate faces in exact mode).
    pub hit: Vec<bool>,
    /// Number of `true` in `hit`.
    pub faces: usize,
    /// Narrow-phase tests run (pairs of face variants, see the module docs).
    pub candidate_pairs: u64,
    /// The search stopped at the budget: `hit` is a lower bound.
    pub budget_exceeded: bool,
}

/// One distinct ordered triple of a group, with the range of its members in the sorted order.
struct Variant {
    tri: [u32; 3],
    /// Members' face ids, ascending, are `order[first..end]`.
    first: u32,
    end: u32,
    min: u32,
    max: u32,
    /// Every member is hit (group-internal rule).
    all: bool,
}

impl Variant {
    /// Every member hit, given the variant's hit thresholds (see [`State::bounds`]).
    fn fully_hit(&self, [below, above]: [u32; 2], order: &[u32]) -> bool {
        if self.all || below > self.max || above < self.min || below > above {
            return true;
        }
        // any member m with below <= m <= above left open?
        let members = &order[self.first as usize..self.end as usize];
        let k = members.partition_point(|&m| m < below);
        !(k < members.len() && members[k] <= above)
    }
}

/// The narrow-phase test of a search: meshlab mode on the prepared records, exact mode on the
/// positions.
struct Narrow<'a> {
    mode: SiMode,
    prepared: &'a [meshlab::Prepared],
    /// Exact mode: each variant's plane, corners in its order.
    planes: &'a [exact::Plane],
    filter: bool,
    pos: &'a [[f64; 3]],
}

impl Narrow<'_> {
    /// Variant `v` (corners `f0`, the lower-indexed face) against `w` (`f1`). In meshlab mode
    /// the faces' shared indices decide here when they can (a shared edge, about a third of the
    /// tests on corpus meshes, never intersects); the tests of coordinates are out of line so
    /// that the broad phase's visitor, which skips most pairs before it, stays small.
    #[inline(always)]
    fn test(&self, v: usize, w: usize, f0: [u32; 3], f1: [u32; 3]) -> bool {
        match self.mode {
            SiMode::Meshlab => {
                let shared = meshlab::shared_vertices(f0, f1);
                match meshlab::verdict_by_indices(shared) {
                    Some(hit) => hit,
                    None => self.test_meshlab(v, w, f0, f1, shared),
                }
            }
            SiMode::Exact => self.test_exact(v, w, f0, f1),
        }
    }

    #[inline(never)]
    fn test_meshlab(&self, v: usize, w: usize, f0: [u32; 3], f1: [u32; 3], shared: usize) -> bool {
        meshlab::test_face_face_prepared_shared(f0, f1, shared, &self.prepared[v], &self.prepared[w])
    }

    #[inline(never)]
    fn test_exact(&self, v: usize, w: usize, f0: [u32; 3], f1: [u32; 3]) -> bool {
        exact::faces_intersect_in_planes(self.filter, self.pos, f0, f1, &self.planes[v], &self.planes[w])
    }
}

impl Narrow<'_> {
    /// The two tests [`State::one`] may run on boxes of one variant each, `x` and `y`, run ahead
    /// (by the sweep's threads, [`super::sweep::for_each_open_pair_pretested`]): bit 0 the test of
    /// `x` before `y`, bit 1 of `y` before `x`, each only if the face order allows it, and bit 7
    /// set. Tests are pure, so a result run ahead is the result the search would get; which tests
    /// the search counts and runs is still decided by its own state.
    fn pretest(&self, variants: &[Variant], x: usize, y: usize) -> u8 {
        let (vx, vy) = (&variants[x], &variants[y]);
        let xy = vx.min < vy.max && self.test(x, y, vx.tri, vy.tri);
        let yx = vy.min < vx.max && self.test(y, x, vy.tri, vx.tri);
        0x80 | xy as u8 | (yx as u8) << 1
    }
}

/// The verdicts of a search so far and its test budget.
struct State<'a> {
    /// Read-only during the search (shared with the sweep's threads for their pre-tests).
    variants: &'a [Variant],
    /// Per variant: members with an index below the first value, or above the second, are hit.
    bounds: Vec<[u32; 2]>,
    /// Cached `fully_hit` per variant, refreshed only when a test hits.
    full: Vec<bool>,
    order: &'a [u32],
    tests: u64,
    max_pairs: u64,
    exceeded: bool,
}

impl State<'_> {
    /// Tests variant `v` (as the lower-indexed face) against `w` when needed (`known`: the
    /// test's result if it was run ahead, see [`Narrow::pretest`]); false = the budget is spent.
    #[inline(always)]
    fn one(&mut self, narrow: &Narrow, v: usize, w: usize, known: Option<bool>) -> bool {
        if self.variants[v].min >= self.variants[w].max || (self.full[v] && self.full[w]) {
            return true;
        }
        if self.tests >= self.max_pairs {
            self.exceeded = true;
            return false;
        }
        self.tests += 1;
        let hit = match known {
            Some(h) => h,
            None => narrow.test(v, w, self.variants[v].tri, self.variants[w].tri),
        };
        if hit {
            self.hit(v, w);
        }
        true
    }

    /// Records that `v` (lower) and `w` intersect.
    #[inline(never)]
    fn hit(&mut self, v: usize, w: usize) {
        let (min_v, max_w) = (self.variants[v].min, self.variants[w].max);
        self.bounds[v][0] = self.bounds[v][0].max(max_w);
        self.bounds[w][1] = self.bounds[w][1].min(min_v);
        self.full[v] = self.variants[v].fully_hit(self.bounds[v], self.order);
        self.full[w] = self.variants[w].fully_hit(self.bounds[w], self.order);
    }

    /// The visit of two boxes with their variant ranges `va`, `vb` (several variants in one).
    #[inline(never)]
    fn groups(&mut self, narrow: &Narrow, va: std::ops::Range<usize>, vb: std::ops::Range<usize>) -> Step {
        for x in va.clone() {
            for y in vb.clone() {
                if !self.one(narrow, x, y, None) || !self.one(narrow, y, x, None) {
                    return Step {
                        stop: true,
                        ..Step::CONTINUE
                    };
                }
            }
        }
        let settled = |r: std::ops::Range<usize>| self.full[r].iter().all(|&f| f);
        Step {
            settled_first: settled(va),
            settled_second: settled(vb),
            stop: false,
        }
    }
}

/// Each group's box and group-internal verdict (every member hit, stored in its variants), and
/// the groups that enter the broad phase: their boxes, each box's group and whether it starts
/// settled. `split` (meshlab mode only) computes the groups on the rayon pool's threads, each on
/// its own, so the result is the same. (Out of line: as measured, no slower than inlined into
/// `search`.)
#[inline(never)]
fn group_boxes(
    mode: SiMode,
    pos: &[[f64; 3]],
    group_start: &[u32],
    variants: &mut [Variant],
    split: bool,
) -> (Vec<Box3>, Vec<u32>, Vec<bool>) {
    let groups = group_start.len() - 1;
    let members = |g: usize| group_start[g] as usize..group_start[g + 1] as usize;
    // (box, every member hit, searched)
    let verdict = |variants: &[Variant], g: usize| {
        let vs = members(g);
        let t = variants[vs.start].tri;
        let b = Box3::of_triangle(&t.map(|k| pos[k as usize]));
        // more than one member: several variants, or one of several faces
        let several = vs.len() > 1 || variants[vs.start].end - variants[vs.start].first > 1;
        match mode {
            SiMode::Meshlab => {
                let distinct = t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
                (b, distinct && several && b.overlaps_strict(&b), true)
            }
            SiMode::Exact if exact::is_degenerate(pos, t) => (b, true, false),
            SiMode::Exact => (b, several, true),
        }
    };
    if mode == SiMode::Meshlab && !split && variants.len() == groups && variants.iter().all(|v| v.end - v.first == 1) {
        // Every group one face (no two faces on one vertex set), the common case: no group is
        // hit by the rule (it needs several members), and meshlab mode searches every group.
        let boxes = variants
            .iter_mut()
            .map(|v| {
                v.all = false;
                Box3::of_triangle(&v.tri.map(|k| pos[k as usize]))
            })
            .collect();
        return (boxes, (0..groups as u32).collect(), vec![false; groups]);
    }
    if split {
        // meshlab mode searches every group: box k is group k
        assert_eq!(mode, SiMode::Meshlab);
        use rayon::prelude::*;
        let shared: &[Variant] = variants;
        let (boxes, all): (Vec<Box3>, Vec<bool>) = (0..groups)
            .into_par_iter()
            .with_min_len(4096)
            .map(|g| {
                let (b, all, _) = verdict(shared, g);
                (b, all)
            })
            .unzip();
        for (g, &all) in all.iter().enumerate() {
            for v in &mut variants[members(g)] {
                v.all = all;
            }
        }
        return (boxes, (0..groups as u32).collect(), all);
    }
    let mut boxes: Vec<Box3> = Vec::with_capacity(groups);
    let mut group_of_box: Vec<u32> = Vec::with_capacity(groups);
    let mut settled: Vec<bool> = Vec::with_capacity(groups);
    for g in 0..groups {
        let (b, all, searched) = verdict(variants, g);
        for v in &mut variants[members(g)] {
            v.all = all;
        }
        if searched {
            boxes.push(b);
            group_of_box.push(g as u32);
            settled.push(all);
        }
    }
    (boxes, group_of_box, settled)
}

/// Faces of `mesh` in at least one intersecting pair under `mode`, as [`super::self_intersections`]
/// finds them, with at most `max_pairs` narrow-phase tests. Indices must be in range and
/// coordinates finite (`Mesh::validate`).
pub fn intersecting_faces(
    mesh: &Mesh,
    mode: SiMode,
    broad: BroadPhase,
    max_pairs: u64,
) -> FaceHits {
    search(mesh, mode, broad, max_pairs, super::sweep::PARALLEL_FROM)
}

/// [`intersecting_faces`] with the sweep's thread threshold `parallel_from` (the tests lower it).
fn search(mesh: &Mesh, mode: SiMode, broad: BroadPhase, max_pairs: u64, parallel_from: usize) -> FaceHits {
    let nf = mesh.faces.len();
    let pos = &mesh.positions;
    let faces = &mesh.faces;
    // three compare-and-swaps (the library sort of three values is a call and a loop)
    let sorted_key = |[a, b, c]: [u32; 3]| {
        let (lo, hi) = (a.min(b), a.max(b));
        [lo.min(c), lo.max(c).min(hi), hi.max(c)]
    };
    // Groups (same vertex set) by hashing the sorted triples (open addressing; groups numbered
    // in order of first occurrence), members listed in ascending face id by a counting pass;
    // each group of more than one face — rare — sorted by ordered triple (variant) and face id.
    let packed = |k: [u32; 3]| (k[0] as u128) << 64 | (k[1] as u128) << 32 | k[2] as u128;
    let cap = (2 * nf).next_power_of_two().max(16);
    let mut slots = vec![u32::MAX; cap];
    // at most one group per face: reserved, so that the pushes never copy
    let mut group_key: Vec<[u32; 3]> = Vec::with_capacity(nf);
    let mut group_len: Vec<u32> = Vec::with_capacity(nf);
    let mut group_of_face = vec![0u32; nf];
    for (f, &t) in faces.iter().enumerate() {
        let k = sorted_key(t);
        let h = crate::sampling::mix64(
            ((k[0] as u64) << 32 | k[1] as u64) ^ (k[2] as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
        );
        let mut s = h as usize & (cap - 1);
        let g = loop {
            let g = slots[s];
            if g == u32::MAX {
                slots[s] = group_key.len() as u32;
                group_key.push(k);
                group_len.push(0);
                break slots[s];
            }
            if group_key[g as usize] == k {
                break g;
            }
            s = (s + 1) & (cap - 1);
        };
        group_len[g as usize] += 1;
        group_of_face[f] = g;
    }
    drop(slots);
    let (order, mut variants, group_start) = if group_key.len() == nf {
        // Every face its own group (no two faces on one vertex set), the common case: groups are
        // the faces in order, one variant each (what the general path below builds then).
        drop(group_of_face);
        let variants: Vec<Variant> = faces
            .iter()
            .enumerate()
            .map(|(f, &tri)| {
                let f = f as u32;
                Variant { tri, first: f, end: f + 1, min: f, max: f, all: false }
            })
            .collect();
        ((0..nf as u32).collect::<Vec<u32>>(), variants, (0..=nf as u32).collect::<Vec<u32>>())
    } else {
        let mut fill: Vec<u32> = Vec::with_capacity(group_len.len() + 1);
        let mut acc = 0u32;
        for &l in &group_len {
            fill.push(acc);
            acc += l;
        }
        let mut order = vec![0u32; nf];
        for (f, &g) in group_of_face.iter().enumerate() {
            order[fill[g as usize] as usize] = f as u32;
            fill[g as usize] += 1;
        }
        drop(group_of_face);
        let mut run = 0usize;
        for &l in &group_len {
            let end = run + l as usize;
            if l > 1 {
                order[run..end].sort_unstable_by_key(|&f| (packed(faces[f as usize]), f));
            }
            run = end;
        }
        let mut variants: Vec<Variant> = Vec::new();
        // group g = variants[group_start[g]..group_start[g + 1]]
        let mut group_start: Vec<u32> = Vec::new();
        let mut i = 0;
        while i < nf {
            let t = faces[order[i] as usize];
            let mut j = i + 1;
            while j < nf && faces[order[j] as usize] == t {
                j += 1;
            }
            if i == 0 || sorted_key(faces[order[i - 1] as usize]) != sorted_key(t) {
                group_start.push(variants.len() as u32);
            }
            variants.push(Variant {
                tri: t,
                first: i as u32,
                end: j as u32,
                min: order[i],
                max: order[j - 1],
                all: false,
            });
            i = j;
        }
        group_start.push(variants.len() as u32);
        (order, variants, group_start)
    };
    let groups = group_start.len() - 1;

    // Group-internal verdicts, and the groups that enter the broad phase (on the pool's threads
    // when the sweep uses them, see `beside` below).
    let split = mode == SiMode::Meshlab && 2 * groups >= parallel_from && rayon::current_num_threads() > 1;
    let (boxes, group_of_box, settled) = group_boxes(mode, pos, &group_start, &mut variants, split);

    let prepare = |v: &Variant| meshlab::Prepared::of([pos[v.tri[0] as usize], pos[v.tri[1] as usize], pos[v.tri[2] as usize]]);
    // The sweep's setup, and beside it on another thread the records when the sweep uses threads
    // (`Sweep::new`'s condition): the setup runs here, its sort on a second thread, and the
    // records on a third, instead of the setup waiting for the records' parallel pass. Each
    // record is computed on its own, so any thread gives the same records (in the same order).
    let beside = mode == SiMode::Meshlab
        && broad == BroadPhase::Sweep
        && 2 * boxes.len() >= parallel_from
        && rayon::current_num_threads() > 1;
    let (prepared, sweep): (Vec<meshlab::Prepared>, _) = match mode {
        SiMode::Meshlab if beside => {
            let mut prepared = Vec::new();
            let sweep = rayon::in_place_scope(|scope| {
                scope.spawn(|_| prepared = variants.iter().map(prepare).collect());
                super::sweep::Sweep::new(&boxes, &settled, parallel_from)
            });
            (prepared, Some(sweep))
        }
        SiMode::Meshlab if variants.len() >= PARALLEL_FROM && rayon::current_num_threads() > 1 => {
            use rayon::prelude::*;
            (variants.par_iter().with_min_len(4096).map(prepare).collect(), None)
        }
        SiMode::Meshlab => (variants.iter().map(prepare).collect(), None),
        SiMode::Exact => (Vec::new(), None),
    };
    let planes: Vec<exact::Plane> = match mode {
        SiMode::Meshlab => Vec::new(),
        SiMode::Exact => variants.iter().map(|v| exact::Plane::of(v.tri.map(|k| pos[k as usize]))).collect(),
    };
    let filter = mode == SiMode::Exact && exact::filter_applies(pos);
    let overlaps = match mode {
        SiMode::Meshlab => Overlap::Strict,
        SiMode::Exact => Overlap::Inclusive,
    };
    let narrow = Narrow { mode, prepared: &prepared, planes: &planes, filter, pos };
    let mut st = State {
        full: variants.iter().map(|v| v.all).collect(),
        bounds: vec![[0, u32::MAX]; variants.len()],
        variants: &variants,
        order: &order,
        tests: 0,
        max_pairs,
        exceeded: false,
    };
    // Every group one variant and searched (no two faces on one vertex set; in exact mode none
    // degenerate), the common case: box k is group k is variant k, no lookup needed.
    let identity = variants.len() == groups && boxes.len() == groups;
    // and every variant one face (not several copies of one ordered triple), so that variant k
    // is face k
    let one_face = identity && variants.len() == nf;
    // else each box's variants, one lookup instead of its group's and then the group's range
    let box_variants: Vec<[u32; 2]> = if identity {
        Vec::new()
    } else {
        group_of_box.iter().map(|&g| [group_start[g as usize], group_start[g as usize + 1]]).collect()
    };
    let stop = Step {
        stop: true,
        ..Step::CONTINUE
    };
    // box pairs of one variant each: the variants, else None (the general visit)
    let single = |bi: u32, bj: u32| {
        if identity {
            return Some((bi as usize, bj as usize));
        }
        let ([a0, a1], [b0, b1]) = (box_variants[bi as usize], box_variants[bj as usize]);
        (a1 - a0 == 1 && b1 - b0 == 1).then_some((a0 as usize, b0 as usize))
    };
    let mut visit = |bi: u32, bj: u32, pre: u8| {
        let Some((x, y)) = single(bi, bj) else {
            let ([a0, a1], [b0, b1]) = (box_variants[bi as usize], box_variants[bj as usize]);
            return st.groups(&narrow, a0 as usize..a1 as usize, b0 as usize..b1 as usize);
        };
        // one variant each, the common case: inline (two copies, so that the serial search's
        // has no pre-test to look at)
        let go = if pre == 0 && one_face && x < y {
            // one face per variant, so the test of y before x is never needed (its first check,
            // y.min >= x.max, skips it); the broad phases give x < y
            st.one(&narrow, x, y, None)
        } else if pre == 0 {
            st.one(&narrow, x, y, None) && st.one(&narrow, y, x, None)
        } else {
            st.one(&narrow, x, y, Some(pre & 1 != 0)) && st.one(&narrow, y, x, Some(pre & 2 != 0))
        };
        if !go {
            return stop;
        }
        Step {
            settled_first: st.full[x],
            settled_second: st.full[y],
            stop: false,
        }
    };
    match broad {
        BroadPhase::Sweep => {
            let pre = |bi: u32, bj: u32| single(bi, bj).map_or(0, |(x, y)| narrow.pretest(&variants, x, y));
            // set up beside the records above, or here
            let sweep = sweep.unwrap_or_else(|| super::sweep::Sweep::new(&boxes, &settled, parallel_from));
            if let Some(sweep) = sweep {
                sweep.search(overlaps, parallel_from, &pre, visit);
            }
        }
        _ => broad.for_each_open_pair(&boxes, overlaps, &settled, |bi, bj| visit(bi, bj, 0)),
    }
    let State { bounds, tests, exceeded, .. } = st;

    let mut hit = vec![false; nf];
    for (v, &[below, above]) in variants.iter().zip(&bounds) {
        for &f in &order[v.first as usize..v.end as usize] {
            hit[f as usize] = v.all || f < below || f > above;
        }
    }
    FaceHits {
        faces: hit.iter().filter(|&&h| h).count(),
        hit,
        candidate_pairs: tests,
        budget_exceeded: exceeded,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_give_the_serial_verdicts() {
        // Random triangles in a cube on a small vertex pool (shared vertices, shared edges, some
        // repeated faces), searched with the sweep's threads forced on (threshold 0) in pools of
        // 1-3 threads against the serial search: the same verdicts, test counts and budget cuts.
        let mut next = crate::sampling::test_bits(3);
        // a jittered 40×40×40 grid with faces on neighbouring grid points, sparse (about one face
        // per ten points): small boxes, few candidates each (so the threads' lists stay under
        // their cap), some crossing
        let mut jitter = || (next() % 1000) as f64 / 1000.0 * 0.02;
        let positions: Vec<[f64; 3]> =
            (0..64_000).map(|i| [i % 40, i / 40 % 40, i / 1600].map(|k| 0.025 * k as f64 + jitter())).collect();
        let steps = [1u64, 40, 41, 1600, 1601, 1640];
        let mut faces: Vec<[u32; 3]> = Vec::new();
        while faces.len() < 6000 {
            let a = next() % 64_000;
            let (b, c) = ((a + steps[(next() % 6) as usize]) % 64_000, (a + steps[(next() % 6) as usize]) % 64_000);
            if b != c {
                faces.push([a as u32, b as u32, c as u32]);
                if faces.len() % 97 == 0 {
                    faces.push([c as u32, a as u32, b as u32]);
                }
            }
        }
        let mesh = Mesh::new(positions, faces);
        for mode in [SiMode::Meshlab, SiMode::Exact] {
            // no budget, and one that cuts the search in the threads' part
            let all = search(&mesh, mode, BroadPhase::Sweep, u64::MAX, usize::MAX).candidate_pairs;
            for max_pairs in [u64::MAX, all * 3 / 4] {
                let serial = search(&mesh, mode, BroadPhase::Sweep, max_pairs, usize::MAX);
                assert!(serial.faces > 10 && serial.candidate_pairs > 100, "{mode:?}: {} faces", serial.faces);
                assert_eq!(serial.budget_exceeded, max_pairs != u64::MAX);
                for threads in 1..=3 {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                    let threaded = pool.install(|| search(&mesh, mode, BroadPhase::Sweep, max_pairs, 0));
                    assert_eq!(threaded, serial, "{mode:?}, budget {max_pairs}, {threads} threads");
                }
            }
        }
    }

    #[test]
    fn threads_give_the_serial_verdicts_when_the_sweep_has_nothing_to_visit() {
        // The records prepared beside the sweep's setup (threads forced, threshold 0) on meshes
        // whose setup finds no pair to visit or whose visits stop at once: no face, one face,
        // one box for many copies of a face, every box settled (each face twice, crossing itself
        // by the group rule), two crossing faces with a budget of 0 and 1 tests.
        let tri = |x: f64| [[x, 0.0, 0.0], [x + 1.0, 0.1, 0.2], [x + 0.3, 1.0, 0.5]];
        let soup = |n: usize| -> Vec<[f64; 3]> { (0..n).flat_map(|k| tri(0.4 * k as f64)).collect() };
        let two_crossing = Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.2, -0.5], [0.3, 0.3, 0.5], [0.9, 0.1, 0.4]],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        let cases = [
            (Mesh::new(Vec::new(), Vec::new()), u64::MAX),
            (Mesh::new(soup(1), vec![[0, 1, 2]]), u64::MAX),
            (Mesh::new(soup(1), vec![[0, 1, 2]; 50]), u64::MAX),
            (Mesh::new(soup(8), (0..16).map(|f| [0, 1, 2].map(|k| (3 * (f / 2) + k) as u32)).collect()), u64::MAX),
            (two_crossing.clone(), 0),
            (two_crossing.clone(), 1),
            (two_crossing, u64::MAX),
        ];
        for (mesh, max_pairs) in &cases {
            let serial = search(mesh, SiMode::Meshlab, BroadPhase::Sweep, *max_pairs, usize::MAX);
            for threads in 1..=3 {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let threaded = pool.install(|| search(mesh, SiMode::Meshlab, BroadPhase::Sweep, *max_pairs, 0));
                assert_eq!(threaded, serial, "{} faces, budget {max_pairs}, {threads} threads", mesh.faces.len());
            }
        }
        // the cases do what they are meant to
        let verdicts = |k: usize| search(&cases[k].0, SiMode::Meshlab, BroadPhase::Sweep, cases[k].1, usize::MAX);
        assert_eq!((verdicts(2).faces, verdicts(3).faces), (50, 16));
        assert!(verdicts(4).budget_exceeded && verdicts(4).faces == 0);
        assert_eq!(verdicts(6).faces, 2);
    }

    #[test]
    fn group_boxes_of_single_faces_equal_the_per_group_verdicts() {
        // Every group one face (the shortcut of the serial pass) against the per-group verdicts
        // of the split pass, with faces repeating an index among them.
        let mut next = crate::sampling::test_bits(11);
        let pos: Vec<[f64; 3]> = (0..500).map(|_| [0, 1, 2].map(|_| (next() % 10_000) as f64 / 10_000.0)).collect();
        let variants: Vec<Variant> = (0..9000u32)
            .map(|f| {
                let [a, b, c] = [0, 1, 2].map(|_| (next() % 500) as u32);
                let tri = if f % 40 == 0 { [a, a, b] } else { [a, b, c] };
                Variant { tri, first: f, end: f + 1, min: f, max: f, all: f % 7 == 0 }
            })
            .collect();
        let group_start: Vec<u32> = (0..=variants.len() as u32).collect();
        let run = |split: bool| {
            let mut vs: Vec<Variant> = variants.iter().map(|v| Variant { ..*v }).collect();
            let (boxes, group_of_box, settled) = group_boxes(SiMode::Meshlab, &pos, &group_start, &mut vs, split);
            let bits: Vec<[u64; 6]> = boxes.iter().map(|b| [b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]].map(f64::to_bits)).collect();
            (bits, group_of_box, settled, vs.iter().map(|v| v.all).collect::<Vec<bool>>())
        };
        let single = run(false);
        assert!(single.3.iter().all(|&a| !a), "no single face is hit by the group rule");
        assert_eq!(run(true), single);
    }

    #[test]
    fn group_boxes_on_threads_equal_the_serial_ones() {
        // The groups' boxes and verdicts split among 1–3 threads against one pass, on enough
        // groups for several pieces of 4096: singletons, groups of several faces (one variant, or
        // two orders of one vertex set), and faces repeating an index (never hit by the rule).
        let mut next = crate::sampling::test_bits(7);
        let pos: Vec<[f64; 3]> = (0..3000).map(|_| [0, 1, 2].map(|_| (next() % 10_000) as f64 / 10_000.0)).collect();
        let (mut variants, mut group_start, mut face) = (Vec::new(), vec![0u32], 0u32);
        for g in 0..20_000u64 {
            let [a, b, c] = [0, 1, 2].map(|_| (next() % 3000) as u32);
            let tri = if g % 70 == 0 { [a, a, b] } else { [a, b, c] };
            let orders: &[[u32; 3]] = if g % 50 == 0 { &[tri, [tri[1], tri[2], tri[0]]] } else { &[tri] };
            for &t in orders {
                let n = if g % 30 == 0 { 2 } else { 1 };
                variants.push(Variant { tri: t, first: face, end: face + n, min: face, max: face + n - 1, all: false });
                face += n;
            }
            group_start.push(variants.len() as u32);
        }
        let run = |split: bool| {
            let mut vs: Vec<Variant> = variants.iter().map(|v| Variant { ..*v }).collect();
            let (boxes, group_of_box, settled) = group_boxes(SiMode::Meshlab, &pos, &group_start, &mut vs, split);
            let bits: Vec<[u64; 6]> = boxes.iter().map(|b| [b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]].map(f64::to_bits)).collect();
            (bits, group_of_box, settled, vs.iter().map(|v| v.all).collect::<Vec<bool>>())
        };
        let serial = run(false);
        assert!(serial.2.iter().filter(|&&a| a).count() > 100, "some groups hit by the rule");
        for threads in 1..=3 {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            assert_eq!(pool.install(|| run(true)), serial, "{threads} threads");
        }
    }
}
