//! Self-intersecting faces, in two modes (metrics.md §2.1, §3).
//!
//! * [`SiMode::Meshlab`] (default) reproduces PyMeshLab's
//!   `compute_selection_by_self_intersections_per_face` (vcglib `Clean::SelfIntersections`),
//!   quirks included: strict f64 AABB overlap, faces sharing two vertex indices never counted,
//!   three shared → intersecting, one shared → the opposite edge shrunk halfway toward the shared
//!   vertex against the other face (Möller–Trumbore with its absolute `1e-6` epsilon), otherwise
//!   Möller's no-division tri–tri test without epsilon. See [`meshlab`].
//! * [`SiMode::Exact`] follows CGAL's `self_intersections` with exact orientation predicates
//!   (`robust`): inclusive boxes; a shared edge counts iff the two faces fold onto each other
//!   (coplanar, opposite vertices strictly on the same side); a shared vertex counts iff an
//!   opposite edge meets the other triangle; degenerate (collinear) faces are reported as the
//!   pair `(f, f)` and not tested further. See [`exact`].
//!
//! Both work on vertex **indices**: weld first (as [`crate::check::check_mesh`] does), or every
//! face of a triangle soup shares no index with its neighbours and touching faces are reported.
//! The broad phase ([`BroadPhase`]) is by default a sort and sweep over the f64 boxes
//! ([`sweep`]), followed by the mode's own f64 box test. Two alternatives find exactly the same
//! pairs (tested against brute force and each other): an obvhs BVH over conservatively rounded
//! f32 boxes ([`bvh`]) and a uniform f64 grid ([`grid`], vcglib's own structure). The obvhs BVH
//! was the default until issue 14: its build alone cost about as much as the whole sweep, and
//! its dual traversal more (instruction counts in the report).

pub mod bvh;
pub mod exact;
pub mod faces;
pub mod grid;
pub mod meshlab;
mod search;
pub mod sweep;


pub use faces::{intersecting_faces, FaceHits, DEFAULT_MAX_PAIRS};
pub use search::{self_intersections, self_intersections_limited, self_intersections_with};
use serde::{Deserialize, Serialize};

/// Which self-intersection semantics to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SiMode {
    /// PyMeshLab / vcglib reproduction (Table S1 "Inters. Faces").
    #[default]
    Meshlab,
    /// CGAL semantics with exact predicates.
    Exact,
}

impl std::str::FromStr for SiMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "meshlab" => Ok(SiMode::Meshlab),
            "exact" => Ok(SiMode::Exact),
            _ => Err(format!(
                "unknown self-intersection mode {s:?} (expected meshlab or exact)"
            )),
        }
    }
}

/// How candidate face pairs are found. Both give the same candidate set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BroadPhase {
    /// Sort and sweep over f64 boxes ([`sweep`]).
    #[default]
    Sweep,
    /// obvhs BVH2 dual traversal ([`bvh`]).
    Bvh,
    /// Uniform f64 grid ([`grid`]).
    Grid,
}

/// The box test of a search: which pairs of boxes are candidates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Overlap {
    /// [`Box3::overlaps_strict`] (meshlab mode).
    Strict,
    /// [`Box3::overlaps_inclusive`] (exact mode).
    Inclusive,
}

impl Overlap {
    #[inline(always)]
    pub fn test(self, a: &Box3, b: &Box3) -> bool {
        match self {
            Overlap::Strict => a.overlaps_strict(b),
            Overlap::Inclusive => a.overlaps_inclusive(b),
        }
    }
}

/// What a visitor of [`BroadPhase::for_each_open_pair`] learned from one candidate pair `(i, j)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Step {
    /// Box `i` needs no further pair.
    pub settled_first: bool,
    /// Box `j` needs no further pair.
    pub settled_second: bool,
    /// End the search now (budget spent).
    pub stop: bool,
}

impl Step {
    pub const CONTINUE: Step = Step {
        settled_first: false,
        settled_second: false,
        stop: false,
    };
}

/// Pairs found by a mode's `intersecting_pairs_limited`, unsorted.
#[derive(Clone, Debug, Default)]
pub struct LimitedPairs {
    pub pairs: Vec<(u32, u32)>,
    /// Narrow-phase tests run.
    pub tests: u64,
    /// The search stopped at the budget.
    pub budget_exceeded: bool,
}

impl LimitedPairs {
    /// One narrow-phase test of the candidate `(i, j)` within a budget of `max_pairs` tests: runs
    /// `intersect` and records the pair when it says so, or, once the budget is spent, marks the
    /// search exceeded and asks the broad phase to stop.
    pub fn test(&mut self, max_pairs: u64, i: u32, j: u32, intersect: impl FnOnce() -> bool) -> Step {
        if self.tests >= max_pairs {
            self.budget_exceeded = true;
            return Step { stop: true, ..Step::CONTINUE };
        }
        self.tests += 1;
        if intersect() {
            self.pairs.push((i, j));
        }
        Step::CONTINUE
    }
}

/// Result of a self-intersection search.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SelfIntersections {
    /// Number of distinct faces in at least one intersecting pair (PyMeshLab: selected faces).
    pub faces: usize,
    /// Intersecting pairs `(i, j)`, `i <= j` (`i == j` only for degenerate faces in exact mode),
    /// sorted ascending.
    pub pairs: Vec<(u32, u32)>,
    /// Narrow-phase tests run.
    #[serde(default)]
    pub candidate_pairs: u64,
    /// The search stopped at its pair budget; `pairs` and `faces` are what was found so far.
    #[serde(default)]
    pub budget_exceeded: bool,
}

/// f64 axis-aligned box of face corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Box3 {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Box3 {
    /// Box of three points.
    pub fn of_triangle(t: &[[f64; 3]; 3]) -> Box3 {
        Box3::of_points(t)
    }
    /// Box of a non-empty point list (panics on an empty one); vcglib `Box3::Add` point by
    /// point (a compare and select per coordinate, no NaN handling: coordinates are finite).
    pub fn of_points(points: &[[f64; 3]]) -> Box3 {
        let mut b = Box3 {
            min: points[0],
            max: points[0],
        };
        for p in &points[1..] {
            for (k, &c) in p.iter().enumerate() {
                b.min[k] = if c < b.min[k] { c } else { b.min[k] };
                b.max[k] = if c > b.max[k] { c } else { b.max[k] };
            }
        }
        b
    }
    /// vcglib `Box3::Collide`: open intervals on every axis (touching or flat-coplanar boxes do not
    /// collide). All six comparisons without short-circuit: the broad phase calls this on many
    /// pairs that fail on a random axis, where branches mispredict.
    #[inline]
    pub fn overlaps_strict(&self, o: &Box3) -> bool {
        (0..3).fold(true, |acc, k| acc & (o.min[k] < self.max[k]) & (o.max[k] > self.min[k]))
    }
    /// Closed intervals on every axis (CGAL's box intersection), evaluated as
    /// [`Box3::overlaps_strict`] is.
    #[inline]
    pub fn overlaps_inclusive(&self, o: &Box3) -> bool {
        (0..3).fold(true, |acc, k| acc & (o.min[k] <= self.max[k]) & (o.max[k] >= self.min[k]))
    }
}

/// The settled flags a broad-phase search starts from (all open when `settled` is empty), or
/// `None` when it can visit no pair: fewer than two boxes, or every box settled.
pub(crate) fn open_flags(n: usize, settled: &[bool]) -> Option<Vec<bool>> {
    let done = if settled.is_empty() { vec![false; n] } else { settled.to_vec() };
    (n >= 2 && !done.iter().all(|&d| d)).then_some(done)
}
