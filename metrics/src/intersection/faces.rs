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
    /// Members with an index below this are hit.
    below: u32,
    /// Members with an index above this are hit.
    above: u32,
    /// Every member is hit (group-internal rule).
    all: bool,
}

impl Variant {
    fn fully_hit(&self, order: &[u32]) -> bool {
        if self.all || self.below > self.max || self.above < self.min || self.below > self.above {
            return true;
        }
        // any member m with below <= m <= above left open?
        let members = &order[self.first as usize..self.end as usize];
        let k = members.partition_point(|&m| m < self.below);
        !(k < members.len() && members[k] <= self.above)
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
    /// Variant `v` (corners `f0`, the lower-indexed face) against `w` (`f1`). Kept out of line
    /// so that the broad phase's visitor, which skips most pairs before it, stays small.
    #[inline(never)]
    fn test(&self, v: usize, w: usize, f0: [u32; 3], f1: [u32; 3]) -> bool {
        match self.mode {
            SiMode::Meshlab => meshlab::test_face_face_prepared(f0, f1, &self.prepared[v], &self.prepared[w]),
            SiMode::Exact => {
                exact::faces_intersect_in_planes(self.filter, self.pos, f0, f1, &self.planes[v], &self.planes[w])
            }
        }
    }
}

/// The verdicts of a search so far and its test budget.
struct State<'a> {
    variants: Vec<Variant>,
    /// Cached `fully_hit` per variant, refreshed only when a test hits.
    full: Vec<bool>,
    order: &'a [u32],
    tests: u64,
    max_pairs: u64,
    exceeded: bool,
}

impl State<'_> {
    /// Tests variant `v` (as the lower-indexed face) against `w` when needed; false = the budget
    /// is spent.
    #[inline(always)]
    fn one(&mut self, narrow: &Narrow, v: usize, w: usize) -> bool {
        if self.variants[v].min >= self.variants[w].max || (self.full[v] && self.full[w]) {
            return true;
        }
        if self.tests >= self.max_pairs {
            self.exceeded = true;
            return false;
        }
        self.tests += 1;
        if narrow.test(v, w, self.variants[v].tri, self.variants[w].tri) {
            self.hit(v, w);
        }
        true
    }

    /// Records that `v` (lower) and `w` intersect.
    #[inline(never)]
    fn hit(&mut self, v: usize, w: usize) {
        let (min_v, max_w) = (self.variants[v].min, self.variants[w].max);
        self.variants[v].below = self.variants[v].below.max(max_w);
        self.variants[w].above = self.variants[w].above.min(min_v);
        self.full[v] = self.variants[v].fully_hit(self.order);
        self.full[w] = self.variants[w].fully_hit(self.order);
    }

    /// The visit of two boxes with their variant ranges `va`, `vb` (several variants in one).
    #[inline(never)]
    fn groups(&mut self, narrow: &Narrow, va: std::ops::Range<usize>, vb: std::ops::Range<usize>) -> Step {
        for x in va.clone() {
            for y in vb.clone() {
                if !self.one(narrow, x, y) || !self.one(narrow, y, x) {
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

/// Faces of `mesh` in at least one intersecting pair under `mode`, as [`super::self_intersections`]
/// finds them, with at most `max_pairs` narrow-phase tests. Indices must be in range and
/// coordinates finite (`Mesh::validate`).
pub fn intersecting_faces(
    mesh: &Mesh,
    mode: SiMode,
    broad: BroadPhase,
    max_pairs: u64,
) -> FaceHits {
    let nf = mesh.faces.len();
    let pos = &mesh.positions;
    let faces = &mesh.faces;
    let sorted_key = |f: [u32; 3]| {
        let mut k = f;
        k.sort_unstable();
        k
    };
    // Groups (same vertex set) by hashing the sorted triples (open addressing; groups numbered
    // in order of first occurrence), members listed in ascending face id by a counting pass;
    // each group of more than one face — rare — sorted by ordered triple (variant) and face id.
    let packed = |k: [u32; 3]| (k[0] as u128) << 64 | (k[1] as u128) << 32 | k[2] as u128;
    let cap = (2 * nf).next_power_of_two().max(16);
    let mut slots = vec![u32::MAX; cap];
    let mut group_key: Vec<[u32; 3]> = Vec::new();
    let mut group_len: Vec<u32> = Vec::new();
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
                Variant { tri, first: f, end: f + 1, min: f, max: f, below: 0, above: u32::MAX, all: false }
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
                below: 0,
                above: u32::MAX,
                all: false,
            });
            i = j;
        }
        group_start.push(variants.len() as u32);
        (order, variants, group_start)
    };
    let groups = group_start.len() - 1;

    // Group-internal verdicts, and the groups that enter the broad phase.
    let mut boxes: Vec<Box3> = Vec::with_capacity(groups);
    let mut group_of_box: Vec<u32> = Vec::with_capacity(groups);
    for g in 0..groups {
        let vs = group_start[g] as usize..group_start[g + 1] as usize;
        let t = variants[vs.start].tri;
        let members: u32 = variants[vs.clone()].iter().map(|v| v.end - v.first).sum();
        let distinct = t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
        let b = Box3::of_triangle(&t.map(|k| pos[k as usize]));
        let (all_hit, searched) = match mode {
            SiMode::Meshlab => (distinct && members > 1 && b.overlaps_strict(&b), true),
            SiMode::Exact => {
                if exact::is_degenerate(pos, t) {
                    (true, false)
                } else {
                    (members > 1, true)
                }
            }
        };
        for v in &mut variants[vs] {
            v.all = all_hit;
        }
        if searched {
            boxes.push(b);
            group_of_box.push(g as u32);
        }
    }
    let settled: Vec<bool> = group_of_box
        .iter()
        .map(|&g| variants[group_start[g as usize] as usize].all)
        .collect();

    let prepare = |v: &Variant| meshlab::Prepared::of([pos[v.tri[0] as usize], pos[v.tri[1] as usize], pos[v.tri[2] as usize]]);
    let prepared: Vec<meshlab::Prepared> = match mode {
        // each record on its own, so threads give the same records (in the same order)
        SiMode::Meshlab if variants.len() >= PARALLEL_FROM && rayon::current_num_threads() > 1 => {
            use rayon::prelude::*;
            variants.par_iter().with_min_len(4096).map(prepare).collect()
        }
        SiMode::Meshlab => variants.iter().map(prepare).collect(),
        SiMode::Exact => Vec::new(),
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
        variants,
        order: &order,
        tests: 0,
        max_pairs,
        exceeded: false,
    };
    // each box's variants, one lookup instead of its group's and then the group's range
    let box_variants: Vec<[u32; 2]> = group_of_box
        .iter()
        .map(|&g| [group_start[g as usize], group_start[g as usize + 1]])
        .collect();
    let stop = Step {
        stop: true,
        ..Step::CONTINUE
    };
    broad.for_each_open_pair(&boxes, overlaps, &settled, |bi, bj| {
        let ([a0, a1], [b0, b1]) = (box_variants[bi as usize], box_variants[bj as usize]);
        if a1 - a0 == 1 && b1 - b0 == 1 {
            // one variant each, the common case: inline
            let (x, y) = (a0 as usize, b0 as usize);
            if !st.one(&narrow, x, y) || !st.one(&narrow, y, x) {
                return stop;
            }
            return Step {
                settled_first: st.full[x],
                settled_second: st.full[y],
                stop: false,
            };
        }
        st.groups(&narrow, a0 as usize..a1 as usize, b0 as usize..b1 as usize)
    });
    let State { variants, tests, exceeded, .. } = st;

    let mut hit = vec![false; nf];
    for v in &variants {
        for &f in &order[v.first as usize..v.end as usize] {
            hit[f as usize] = v.all || f < v.below || f > v.above;
        }
    }
    FaceHits {
        faces: hit.iter().filter(|&&h| h).count(),
        hit,
        candidate_pairs: tests,
        budget_exceeded: exceeded,
    }
}
