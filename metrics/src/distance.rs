//! Chamfer and Hausdorff distances between two point sets, per-mesh normalisation, seed repeats and
//! the sampling noise floor (metrics.md §1).
//!
//! Conventions (metrics.md §1.4, the ones that reproduce the paper's magnitudes):
//! * CD = mean_a min_b ‖a−b‖ + mean_b min_a ‖b−a‖ — **sum** of the two directed means, **unsquared** L2.
//! * HD = max(max_a min_b ‖a−b‖, max_b min_a ‖b−a‖).
//! * Each mesh is normalised on its **own** AABB (centre, longest side → 1.9 by default), ground truth
//!   and prediction independently (§1.3).
//!
//! Nearest neighbours: an exact f64 k-d tree ([`PointIndex`]), so results agree with
//! `scipy.spatial.cKDTree` (and kiddo 6, cross-checked in the tests) on the same points.

use mesh::{Aabb, Mesh};
use serde::{Deserialize, Serialize};

use crate::sampling::{sample_with_table, sub_seed, AreaTable, SampleError, DEFAULT_SAMPLES};

/// How each mesh is scaled before sampling.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Normalization {
    /// Use the coordinates as they are.
    None,
    /// Centre on the AABB of the referenced vertices and scale uniformly so the longest side equals
    /// this length (1.9 = `[-0.95, 0.95]`, EdgeRunner/Nautilus; 1.0 = `[-0.5, 0.5]`, MeshAnything;
    /// 2.0 = `[-1, 1]`).
    LongestSide(f64),
}

impl Normalization {
    /// `[-0.95, 0.95]`: the Nautilus/EdgeRunner data pipeline, and the default.
    pub const PAPER: Normalization = Normalization::LongestSide(1.9);
    /// `[-0.5, 0.5]`: MeshAnything(V2).
    pub const UNIT: Normalization = Normalization::LongestSide(1.0);
    /// `[-1, 1]`.
    pub const TWO: Normalization = Normalization::LongestSide(2.0);
}

impl Default for Normalization {
    fn default() -> Self {
        Normalization::PAPER
    }
}

/// Why a distance could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DistanceError {
    #[error("point set is empty")]
    EmptyPointSet,
    #[error("point set has a non-finite coordinate")]
    NonFinite,
    #[error("coordinates overflow: the bounding box or its scale factor is not finite")]
    CoordinatesOverflow,
    #[error("mesh has no referenced vertices to normalise")]
    NoVertices,
    #[error("mesh bounding box is a single point; it cannot be normalised")]
    ZeroExtent,
    #[error(transparent)]
    Sample(#[from] SampleError),
    #[error("repeats need at least one seed")]
    NoRepeats,
}

/// Chamfer / Hausdorff figures of one pair of point sets (`a` = ground truth, `b` = prediction by
/// convention). `cd_ab` is the mean over `a` of the distance to the nearest point of `b`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CdHd {
    pub cd: f64,
    pub hd: f64,
    pub cd_ab: f64,
    pub cd_ba: f64,
    pub hd_ab: f64,
    pub hd_ba: f64,
}

/// Mean and maximum of one direction (`from` → nearest of `to`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Directed {
    pub mean: f64,
    pub max: f64,
}

fn check_points(p: &[[f64; 3]]) -> Result<(), DistanceError> {
    if p.is_empty() {
        return Err(DistanceError::EmptyPointSet);
    }
    if !p.iter().all(|q| q.iter().all(|c| c.is_finite())) {
        return Err(DistanceError::NonFinite);
    }
    Ok(())
}

/// Exact nearest-neighbour index over one point set: a small static k-d tree (median splits on the
/// widest axis, leaves of at most [`LEAF_SIZE`] points, points stored leaf by leaf).
///
/// Exactness: a subtree is skipped only when the squared gap to its splitting plane is already
/// ≥ the best squared distance; since every point beyond the plane is at least that far in
/// floating point too (subtraction, squaring and summing of non-negative terms are monotonic), the
/// result equals a brute-force search bit for bit. It replaced kiddo 6's `ImmutableKdTree`, which
/// gives the same distances (checked in the tests) but spent ~1 µs per query here.
pub struct PointIndex {
    /// The points leaf by leaf as structure of arrays, `LEAF_SIZE` slots per leaf; unused slots
    /// hold +∞ (never nearer than a point), so a leaf is one fixed-width, branch-free pass.
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    nodes: Vec<KdNode>,
}

#[derive(Clone, Copy)]
struct KdNode {
    /// Leaf: its slots start at `start` in `xs`/`ys`/`zs` (`end` is unused). Inner: `axis`,
    /// `split`, children `left` / `left + 1`.
    start: u32,
    end: u32,
    axis: u8,
    split: f64,
    left: u32,
}

/// Points per leaf: a multiple of [`LANES`].
const LEAF_SIZE: usize = 128;
/// Lanes of the leaf pass's running minimum (one AVX2 register of f64).
const LANES: usize = 4;
const _: () = assert!(LEAF_SIZE % LANES == 0);

/// The six summation orders of [`PointIndex::nearest_d2_in_order`]; entry 0 is x, y, z.
const AXIS_ORDERS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];

/// An order in which to add the three squared differences (axis `order[0]` first), resolved once
/// so that queries dispatch on it directly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AxisOrder(usize);

impl AxisOrder {
    /// Panics unless `order` is a permutation of 0, 1, 2.
    pub fn new(order: [usize; 3]) -> AxisOrder {
        AxisOrder(AXIS_ORDERS.iter().position(|o| *o == order).expect("a permutation of 0, 1, 2"))
    }
}

impl PointIndex {
    /// Builds the index. Errors on an empty set or non-finite coordinates.
    pub fn new(points: &[[f64; 3]]) -> Result<PointIndex, DistanceError> {
        check_points(points)?;
        let mut pts = points.to_vec();
        let mut nodes = vec![KdNode {
            start: 0,
            end: pts.len() as u32,
            axis: 0,
            split: 0.0,
            left: 0,
        }];
        let mut todo = vec![0usize];
        while let Some(id) = todo.pop() {
            let (s, e) = (nodes[id].start as usize, nodes[id].end as usize);
            if e - s <= LEAF_SIZE {
                continue;
            }
            let slice = &mut pts[s..e];
            let mut lo = slice[0];
            let mut hi = slice[0];
            for p in slice.iter() {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |a, b| a[axis].total_cmp(&b[axis]));
            let split = slice[mid][axis];
            let left = nodes.len() as u32;
            nodes.push(KdNode {
                start: s as u32,
                end: (s + mid) as u32,
                axis: 0,
                split: 0.0,
                left: 0,
            });
            nodes.push(KdNode {
                start: (s + mid) as u32,
                end: e as u32,
                axis: 0,
                split: 0.0,
                left: 0,
            });
            nodes[id].axis = axis as u8;
            nodes[id].split = split;
            nodes[id].left = left;
            todo.push(left as usize);
            todo.push(left as usize + 1);
        }
        let leaves = nodes.iter().filter(|n| n.left == 0).count();
        let (mut xs, mut ys, mut zs) = (vec![f64::INFINITY; leaves * LEAF_SIZE], vec![f64::INFINITY; leaves * LEAF_SIZE], vec![f64::INFINITY; leaves * LEAF_SIZE]);
        let mut slot = 0;
        for n in nodes.iter_mut().filter(|n| n.left == 0) {
            for (k, p) in pts[n.start as usize..n.end as usize].iter().enumerate() {
                (xs[slot + k], ys[slot + k], zs[slot + k]) = (p[0], p[1], p[2]);
            }
            n.start = slot as u32;
            slot += LEAF_SIZE;
        }
        Ok(PointIndex { xs, ys, zs, nodes })
    }

    /// Squared Euclidean distance from `q` to the nearest indexed point.
    pub fn nearest_d2(&self, q: &[f64; 3]) -> f64 {
        self.nearest_d2_in_order(q, AxisOrder(0))
    }

    /// [`PointIndex::nearest_d2`] with the three squared differences summed in the axis order
    /// `order` (`order[0]` first) instead of x, y, z: bit for bit the distance a copy of the set
    /// with its axes permuted (output axis `i` = input axis `order[i]`, any signs) would give
    /// for the correspondingly permuted query, since negation is exact and only the order of the
    /// three additions differs. The axis search of `crate::align` scores a permutation with it
    /// without building a turned copy.
    pub fn nearest_d2_in_order(&self, q: &[f64; 3], order: AxisOrder) -> f64 {
        let mut best = f64::INFINITY;
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            unsafe {
                match order.0 {
                    0 => self.search_avx2::<0>(0, q, [0.0; 3], &mut best),
                    1 => self.search_avx2::<1>(0, q, [0.0; 3], &mut best),
                    2 => self.search_avx2::<2>(0, q, [0.0; 3], &mut best),
                    3 => self.search_avx2::<3>(0, q, [0.0; 3], &mut best),
                    4 => self.search_avx2::<4>(0, q, [0.0; 3], &mut best),
                    _ => self.search_avx2::<5>(0, q, [0.0; 3], &mut best),
                }
            }
            return best;
        }
        match order.0 {
            0 => self.search::<0>(0, q, [0.0; 3], &mut best),
            1 => self.search::<1>(0, q, [0.0; 3], &mut best),
            2 => self.search::<2>(0, q, [0.0; 3], &mut best),
            3 => self.search::<3>(0, q, [0.0; 3], &mut best),
            4 => self.search::<4>(0, q, [0.0; 3], &mut best),
            _ => self.search::<5>(0, q, [0.0; 3], &mut best),
        }
        best
    }

    /// `gaps[k]`: a lower bound of `|q[k] − p[k]|` over the points `p` under `id` (0 on the axes
    /// no split has separated yet). A far child is entered only when the squared gaps, summed in
    /// the axis order the leaf distances use (`AXIS_ORDERS[O]`), are below the best distance:
    /// every point there is at least that far in floating point too (monotone rounding), so the
    /// result is still the brute-force minimum bit for bit, and far-away queries prune on all
    /// three axes at once.
    fn search<const O: usize>(&self, id: usize, q: &[f64; 3], gaps: [f64; 3], best: &mut f64) {
        self.search_node::<O, false>(id, q, gaps, best)
    }

    /// [`PointIndex::search`] compiled for AVX2: the leaf pass runs four lanes wide instead of
    /// SSE2's two. The same IEEE operations on the same values (no fused multiply-add: only
    /// `avx2` is enabled, and Rust never contracts `a * b + c`), so the same bits.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn search_avx2<const O: usize>(&self, id: usize, q: &[f64; 3], gaps: [f64; 3], best: &mut f64) {
        self.search_node::<O, true>(id, q, gaps, best)
    }

    /// One node of the search; inlined into [`PointIndex::search`] and
    /// [`PointIndex::search_avx2`] so that each is compiled for its own instruction set, and
    /// recursing through the one it was inlined into (`AVX`).
    #[inline(always)]
    fn search_node<const O: usize, const AVX: bool>(&self, id: usize, q: &[f64; 3], gaps: [f64; 3], best: &mut f64) {
        let [a, b, c] = AXIS_ORDERS[O];
        let n = &self.nodes[id];
        if n.left == 0 {
            // All slots in fixed-width lanes (the compiler vectorises the loop), a running minimum
            // per lane, then the lanes' minimum: the minimum of the same squared distances, so
            // the same bits as a point-by-point scan (no NaN can occur, and every d² is ≥ +0).
            let s = n.start as usize;
            let (xs, ys, zs) = (&self.xs[s..s + LEAF_SIZE], &self.ys[s..s + LEAF_SIZE], &self.zs[s..s + LEAF_SIZE]);
            let mut m = [f64::INFINITY; LANES];
            for i in (0..LEAF_SIZE).step_by(LANES) {
                for j in 0..LANES {
                    let d = [q[0] - xs[i + j], q[1] - ys[i + j], q[2] - zs[i + j]];
                    let d2 = d[a] * d[a] + d[b] * d[b] + d[c] * d[c];
                    m[j] = if d2 < m[j] { d2 } else { m[j] };
                }
            }
            let lowest = m.iter().fold(f64::INFINITY, |x, &y| if y < x { y } else { x });
            if lowest < *best {
                *best = lowest;
            }
            return;
        }
        // left holds coordinates <= split, right >= split
        let axis = n.axis as usize;
        let gap = q[axis] - n.split;
        let (near, far) = if gap < 0.0 {
            (n.left, n.left + 1)
        } else {
            (n.left + 1, n.left)
        };
        self.descend::<O, AVX>(near as usize, q, gaps, best);
        let mut g = gaps;
        g[axis] = g[axis].max(gap.abs());
        if g[a] * g[a] + g[b] * g[b] + g[c] * g[c] < *best {
            self.descend::<O, AVX>(far as usize, q, g, best);
        }
    }

    #[inline(always)]
    fn descend<const O: usize, const AVX: bool>(&self, id: usize, q: &[f64; 3], gaps: [f64; 3], best: &mut f64) {
        #[cfg(target_arch = "x86_64")]
        if AVX {
            // SAFETY: `AVX` is true only inside `search_avx2`, which runs only on AVX2 CPUs.
            unsafe { self.search_avx2::<O>(id, q, gaps, best) };
            return;
        }
        self.search::<O>(id, q, gaps, best)
    }

    /// Euclidean distance from `q` to the nearest indexed point.
    pub fn nearest_distance(&self, q: &[f64; 3]) -> f64 {
        self.nearest_d2(q).sqrt()
    }
}

/// Distance from every point of `from` to its nearest point in `to`, in `from`'s order.
pub fn nearest_distances(from: &[[f64; 3]], to: &[[f64; 3]]) -> Result<Vec<f64>, DistanceError> {
    check_points(from)?;
    let index = PointIndex::new(to)?;
    Ok(from.iter().map(|q| index.nearest_distance(q)).collect())
}

/// Directed mean and max of nearest distances `from` → `to` (the missing-parts proxy and the
/// directed Hausdorff use this).
pub fn directed(from: &[[f64; 3]], to: &[[f64; 3]]) -> Result<Directed, DistanceError> {
    Ok(summarize(&nearest_distances(from, to)?))
}

fn summarize(d: &[f64]) -> Directed {
    let sum: f64 = d.iter().sum();
    let max = d.iter().copied().fold(0.0f64, f64::max);
    Directed {
        mean: sum / d.len() as f64,
        max,
    }
}

/// Symmetric Chamfer (sum of the directed means, unsquared) and Hausdorff (max of the directed
/// maxima) between two non-empty finite point sets.
pub fn chamfer_hausdorff(a: &[[f64; 3]], b: &[[f64; 3]]) -> Result<CdHd, DistanceError> {
    check_points(a)?;
    let b_index = PointIndex::new(b)?;
    let a_index = PointIndex::new(a)?;
    Ok(chamfer_hausdorff_indexed(a, &a_index, b, &b_index))
}

/// [`chamfer_hausdorff`] with both indexes built by the caller (a ground truth's samples are
/// scored against every prediction of it): the same figures, bit for bit, since the nearest
/// distance is the minimum of the same values whatever index finds it. `a_index` must index
/// `a` and `b_index` `b`.
pub fn chamfer_hausdorff_indexed(a: &[[f64; 3]], a_index: &PointIndex, b: &[[f64; 3]], b_index: &PointIndex) -> CdHd {
    let ab = summarize(&a.iter().map(|q| b_index.nearest_distance(q)).collect::<Vec<_>>());
    let ba = summarize(&b.iter().map(|q| a_index.nearest_distance(q)).collect::<Vec<_>>());
    CdHd {
        cd: ab.mean + ba.mean,
        hd: ab.max.max(ba.max),
        cd_ab: ab.mean,
        cd_ba: ba.mean,
        hd_ab: ab.max,
        hd_ba: ba.max,
    }
}

/// Closest-point queries against a triangle surface: an obvhs BVH2 over conservatively rounded
/// f32 face boxes (each contains its f64 triangle, so box distance is a valid lower bound) and
/// exact-formula f64 point–triangle distances (Ericson, *Real-Time Collision Detection* §5.1.5).
pub struct SurfaceIndex {
    bvh: obvhs::bvh2::Bvh2,
    triangles: Vec<[[f64; 3]; 3]>,
}

impl SurfaceIndex {
    /// Indexes every face of `mesh` (degenerate ones included: they are points or segments).
    /// Errors on a mesh without faces.
    pub fn new(mesh: &Mesh) -> Result<SurfaceIndex, DistanceError> {
        if mesh.faces.is_empty() {
            return Err(DistanceError::Sample(SampleError::NoFaces));
        }
        let triangles: Vec<[[f64; 3]; 3]> =
            (0..mesh.faces.len()).map(|f| mesh.triangle(f)).collect();
        if !triangles.iter().flatten().flatten().all(|c| c.is_finite()) {
            return Err(DistanceError::NonFinite);
        }
        let boxes: Vec<obvhs::aabb::Aabb> = triangles
            .iter()
            .map(|t| {
                crate::intersection::bvh::outward_f32(&crate::intersection::Box3::of_triangle(t))
            })
            .collect();
        let mut build_time = std::time::Duration::ZERO;
        let bvh = obvhs::bvh2::builder::build_bvh2(
            &boxes,
            obvhs::BvhBuildParams::very_fast_build(),
            &mut build_time,
        );
        Ok(SurfaceIndex { bvh, triangles })
    }

    /// Squared distance from `q` to a node's box: at most the squared distance to any triangle
    /// under it (the f32 boxes are rounded outward and rounding is monotone).
    fn box_d2(&self, id: u32, q: &[f64; 3]) -> f64 {
        let b = self.bvh.nodes[id as usize].aabb();
        let (lo, hi) = (b.min.to_array(), b.max.to_array());
        (0..3)
            .map(|k| {
                let d = (lo[k] as f64 - q[k]).max(0.0).max(q[k] - hi[k] as f64);
                d * d
            })
            .sum::<f64>()
    }

    /// Visits the nodes nearest first (by box distance) and the triangles of each leaf reached,
    /// skipping a node when `skip(its box's squared distance)`; `visit` gets a triangle's squared
    /// distance and returns whether to stop.
    fn walk(&self, q: &[f64; 3], skip: impl Fn(f64) -> bool, mut visit: impl FnMut(f64) -> bool) {
        let nodes = &self.bvh.nodes;
        let mut stack: Vec<(f64, u32)> = vec![(self.box_d2(0, q), 0)];
        while let Some((d2, id)) = stack.pop() {
            if skip(d2) {
                continue;
            }
            let node = &nodes[id as usize];
            if node.is_leaf() {
                let s = node.first_index as usize;
                for &p in &self.bvh.primitive_indices[s..s + node.prim_count as usize] {
                    if visit(point_triangle_d2(*q, &self.triangles[p as usize])) {
                        return;
                    }
                }
            } else {
                let (a, b) = (node.first_index, node.first_index + 1);
                let (da, db) = (self.box_d2(a, q), self.box_d2(b, q));
                // nearer child on top of the stack
                if da < db {
                    stack.push((db, b));
                    stack.push((da, a));
                } else {
                    stack.push((da, a));
                    stack.push((db, b));
                }
            }
        }
    }

    /// Euclidean distance from `q` to the closest point of the surface.
    pub fn distance(&self, q: &[f64; 3]) -> f64 {
        let best = std::cell::Cell::new(f64::INFINITY);
        self.walk(q, |d2| d2 >= best.get(), |d2| {
            best.set(best.get().min(d2));
            false
        });
        best.get().sqrt()
    }

    /// `self.distance(q) <= radius`, without finding the closest point: the walk stops at the
    /// first triangle within `radius` and skips every box beyond it. Square roots are compared
    /// as `distance` takes them (monotone rounding), so the answer is `distance`'s for every
    /// `radius`.
    pub fn within(&self, q: &[f64; 3], radius: f64) -> bool {
        let mut hit = false;
        self.walk(q, |d2| d2.sqrt() > radius, |d2| {
            hit = d2.sqrt() <= radius;
            hit
        });
        hit
    }
}

/// Squared distance from `p` to the closed triangle `t` (degenerate triangles handled by the
/// region tests: they reduce to the nearest vertex or edge point).
pub fn point_triangle_d2(p: [f64; 3], t: &[[f64; 3]; 3]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let [a, b, c] = *t;
    let d2 = |x: [f64; 3]| {
        let d = sub(p, x);
        dot(d, d)
    };
    let seg = |u: [f64; 3], v: [f64; 3]| {
        let e = sub(v, u);
        let l = dot(e, e);
        let s = if l > 0.0 {
            (dot(sub(p, u), e) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        d2([u[0] + s * e[0], u[1] + s * e[1], u[2] + s * e[2]])
    };
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let (d1, d2_) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2_ <= 0.0 {
        return d2(a);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return d2(b);
    }
    let vc = d1 * d4 - d3 * d2_;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return seg(a, b);
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return d2(c);
    }
    let vb = d5 * d2_ - d1 * d6;
    if vb <= 0.0 && d2_ >= 0.0 && d6 <= 0.0 {
        return seg(a, c);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return seg(b, c);
    }
    let denom = va + vb + vc;
    if denom.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        // collinear corners (or NaN): the closest point is on one of the edges
        return seg(a, b).min(seg(a, c)).min(seg(b, c));
    }
    let (v, w) = (vb / denom, vc / denom);
    d2([0, 1, 2].map(|k| a[k] + ab[k] * v + ac[k] * w))
}

/// AABB of the vertices that faces reference (stray unreferenced vertices do not move the box).
pub fn referenced_aabb(mesh: &Mesh) -> Option<Aabb> {
    let mut used = vec![false; mesh.positions.len()];
    for f in &mesh.faces {
        for &i in f {
            if let Some(u) = used.get_mut(i as usize) {
                *u = true;
            }
        }
    }
    let pts: Vec<[f64; 3]> = mesh
        .positions
        .iter()
        .zip(&used)
        .filter(|(_, &u)| u)
        .map(|(p, _)| *p)
        .collect();
    Aabb::of_points(&pts)
}

/// Copy of `mesh` normalised as `norm` says (centre on the referenced AABB, uniform scale).
pub fn normalize_mesh(mesh: &Mesh, norm: Normalization) -> Result<Mesh, DistanceError> {
    match norm {
        Normalization::None => Ok(mesh.clone()),
        Normalization::LongestSide(target) => {
            let b = referenced_aabb(mesh).ok_or(DistanceError::NoVertices)?;
            if b.min.iter().chain(&b.max).any(|c| !c.is_finite()) {
                return Err(DistanceError::NonFinite);
            }
            if b.overflows() {
                return Err(DistanceError::CoordinatesOverflow);
            }
            let longest = b.longest_side();
            if longest <= 0.0 {
                return Err(DistanceError::ZeroExtent);
            }
            let c = b.center();
            let s = target / longest;
            if !(s.is_finite() && s > 0.0) {
                return Err(DistanceError::CoordinatesOverflow);
            }
            let positions = mesh
                .positions
                .iter()
                .map(|p| [0, 1, 2].map(|k| (p[k] - c[k]) * s))
                .collect();
            Ok(Mesh {
                positions,
                faces: mesh.faces.clone(),
            })
        }
    }
}

/// Options of the mesh-to-mesh CD/HD protocol.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CdHdOptions {
    pub samples: usize,
    pub normalization: Normalization,
}

impl Default for CdHdOptions {
    fn default() -> Self {
        CdHdOptions {
            samples: DEFAULT_SAMPLES,
            normalization: Normalization::PAPER,
        }
    }
}

/// A mesh prepared for repeated sampling: normalised once, area table built once.
pub struct PreparedSurface {
    mesh: Mesh,
    table: AreaTable,
}

impl PreparedSurface {
    /// Normalises `mesh` and builds its area table. Errors: zero area, no vertices, zero extent.
    pub fn new(mesh: &Mesh, norm: Normalization) -> Result<PreparedSurface, DistanceError> {
        let mesh = normalize_mesh(mesh, norm)?;
        let table = AreaTable::new(&mesh)?;
        Ok(PreparedSurface { mesh, table })
    }
    /// `count` samples of the normalised surface from stream `seed`.
    pub fn sample(&self, count: usize, seed: u64) -> Vec<[f64; 3]> {
        sample_with_table(&self.mesh, &self.table, count, seed)
    }
    /// The normalised mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
}

/// Stream numbers within one pair seed: ground truth and prediction never share random numbers.
const STREAM_GT: u64 = 0;
const STREAM_PRED: u64 = 1;
const STREAM_GT_AGAIN: u64 = 2;

/// The paper protocol for one pair: normalise each mesh on its own box, draw `samples` points on
/// each (independent streams derived from `seed`), return CD/HD of the two point sets.
pub fn mesh_cd_hd(
    gt: &Mesh,
    pred: &Mesh,
    opts: &CdHdOptions,
    seed: u64,
) -> Result<CdHd, DistanceError> {
    let g = PreparedSurface::new(gt, opts.normalization)?;
    let p = PreparedSurface::new(pred, opts.normalization)?;
    sampled_cd_hd((&g, STREAM_GT), (&p, STREAM_PRED), opts.samples, seed)
}

/// The sampling noise floor of `gt`: CD/HD of two independent samples of the same surface (what a
/// perfect prediction would score under this protocol).
pub fn noise_floor(gt: &Mesh, opts: &CdHdOptions, seed: u64) -> Result<CdHd, DistanceError> {
    let g = PreparedSurface::new(gt, opts.normalization)?;
    sampled_cd_hd((&g, STREAM_GT), (&g, STREAM_GT_AGAIN), opts.samples, seed)
}

/// CD/HD between `samples` points of `a.0` drawn from stream `a.1` of `seed` and as many of `b.0`
/// from stream `b.1`.
fn sampled_cd_hd(
    a: (&PreparedSurface, u64),
    b: (&PreparedSurface, u64),
    samples: usize,
    seed: u64,
) -> Result<CdHd, DistanceError> {
    chamfer_hausdorff(
        &a.0.sample(samples, sub_seed(seed, a.1)),
        &b.0.sample(samples, sub_seed(seed, b.1)),
    )
}

/// [`aggregate`] of `run(s)` for the `k` repeat seeds `s = sub_seed(seed, 100 + i)`; the first
/// failing run's error otherwise.
fn repeated(
    k: usize,
    seed: u64,
    run: impl Fn(u64) -> Result<CdHd, DistanceError>,
) -> Result<Repeated, DistanceError> {
    let runs = (0..k as u64)
        .map(|i| run(sub_seed(seed, 100 + i)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(aggregate(&runs))
}

/// Mean and (population) standard deviation of each figure over several seeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Repeated {
    pub repeats: usize,
    pub mean: CdHd,
    pub std: CdHd,
}

fn aggregate(runs: &[CdHd]) -> Repeated {
    let n = runs.len() as f64;
    let pick: [fn(&CdHd) -> f64; 6] = [
        |r| r.cd,
        |r| r.hd,
        |r| r.cd_ab,
        |r| r.cd_ba,
        |r| r.hd_ab,
        |r| r.hd_ba,
    ];
    let mut mean = [0.0; 6];
    let mut std = [0.0; 6];
    for (k, f) in pick.iter().enumerate() {
        let m = runs.iter().map(f).sum::<f64>() / n;
        mean[k] = m;
        std[k] = (runs.iter().map(|r| (f(r) - m).powi(2)).sum::<f64>() / n).sqrt();
    }
    let mk = |v: [f64; 6]| CdHd {
        cd: v[0],
        hd: v[1],
        cd_ab: v[2],
        cd_ba: v[3],
        hd_ab: v[4],
        hd_ba: v[5],
    };
    Repeated {
        repeats: runs.len(),
        mean: mk(mean),
        std: mk(std),
    }
}

/// [`mesh_cd_hd`] for `k` seeds derived from `seed` (repeat `i` uses `sub_seed(seed, 100 + i)`),
/// normalising and building area tables once. Errors if `k == 0`.
pub fn repeats(
    gt: &Mesh,
    pred: &Mesh,
    opts: &CdHdOptions,
    seed: u64,
    k: usize,
) -> Result<Repeated, DistanceError> {
    if k == 0 {
        return Err(DistanceError::NoRepeats);
    }
    let g = PreparedSurface::new(gt, opts.normalization)?;
    let p = PreparedSurface::new(pred, opts.normalization)?;
    repeated(k, seed, |s| {
        sampled_cd_hd((&g, STREAM_GT), (&p, STREAM_PRED), opts.samples, s)
    })
}

/// [`noise_floor`] over `k` derived seeds, mean and spread. Errors if `k == 0`.
pub fn noise_floor_repeats(
    gt: &Mesh,
    opts: &CdHdOptions,
    seed: u64,
    k: usize,
) -> Result<Repeated, DistanceError> {
    if k == 0 {
        return Err(DistanceError::NoRepeats);
    }
    let g = PreparedSurface::new(gt, opts.normalization)?;
    repeated(k, seed, |s| {
        sampled_cd_hd((&g, STREAM_GT), (&g, STREAM_GT_AGAIN), opts.samples, s)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(from: &[[f64; 3]], to: &[[f64; 3]]) -> Vec<f64> {
        from.iter()
            .map(|a| {
                to.iter()
                    .map(|b| {
                        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2))
                            .sqrt()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    /// `within` answers as `distance <= radius` does, at the radius itself and a float either
    /// side of it included.
    #[test]
    fn within_is_distance_at_most_radius() {
        let mut next = crate::sampling::test_stream(3);
        let positions: Vec<[f64; 3]> = (0..90).map(|_| [next(), next(), 0.2 * next()]).collect();
        let faces: Vec<[u32; 3]> = (0..30).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect();
        let index = SurfaceIndex::new(&Mesh { positions, faces }).unwrap();
        for _ in 0..400 {
            let q = [1.5 * next(), 1.5 * next(), next()];
            let d = index.distance(&q);
            for r in [d, f64::from_bits(d.to_bits() + 1), f64::from_bits(d.to_bits() - 1), 0.5 * d, 2.0 * d, 0.05, 0.3] {
                assert_eq!(index.within(&q, r), d <= r, "q {q:?} d {d} r {r}");
            }
        }
    }

    #[test]
    fn kd_tree_matches_brute_force() {
        let mut next = crate::sampling::test_unit_stream(1);
        let a: Vec<[f64; 3]> = (0..300).map(|_| [next(), next(), next()]).collect();
        let b: Vec<[f64; 3]> = (0..200).map(|_| [next(), next(), next()]).collect();
        let kd = nearest_distances(&a, &b).unwrap();
        for (x, y) in kd.iter().zip(brute(&a, &b)) {
            assert_eq!(*x, y, "exact: the same floating-point value as brute force");
        }
        // and the same as kiddo 6's ImmutableKdTree
        use kiddo::{ImmutableKdTree, SquaredEuclidean};
        let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&b).unwrap();
        for (q, x) in a.iter().zip(&kd) {
            let d = tree
                .query(q)
                .nearest_one::<SquaredEuclidean<f64>>()
                .execute()
                .distance
                .sqrt();
            assert!((d - x).abs() <= 1e-15, "{d} vs {x}");
        }
        // duplicates and collinear data (many equal split values)
        let line: Vec<[f64; 3]> = (0..100).map(|i| [(i / 3) as f64, 0.0, 0.0]).collect();
        let q: Vec<[f64; 3]> = (0..50).map(|i| [i as f64 * 0.7 - 3.0, 0.5, 0.0]).collect();
        assert_eq!(nearest_distances(&q, &line).unwrap(), brute(&q, &line));
    }

    #[test]
    fn avx2_and_portable_searches_agree_bit_for_bit() {
        // On an AVX2 machine every public query takes the AVX2 search; the portable one must give
        // the same bits for the machines that lack it.
        let mut next = crate::sampling::test_stream(7);
        let points: Vec<[f64; 3]> = (0..2000).map(|_| [next(), next() * 1e-3, next() * 1e3]).collect();
        let queries: Vec<[f64; 3]> = (0..500).map(|_| [next() * 2.0, next(), next() * 1e3]).collect();
        let index = PointIndex::new(&points).unwrap();
        for (o, order) in AXIS_ORDERS.iter().enumerate() {
            for q in &queries {
                let mut portable = f64::INFINITY;
                match o {
                    0 => index.search::<0>(0, q, [0.0; 3], &mut portable),
                    1 => index.search::<1>(0, q, [0.0; 3], &mut portable),
                    2 => index.search::<2>(0, q, [0.0; 3], &mut portable),
                    3 => index.search::<3>(0, q, [0.0; 3], &mut portable),
                    4 => index.search::<4>(0, q, [0.0; 3], &mut portable),
                    _ => index.search::<5>(0, q, [0.0; 3], &mut portable),
                }
                let brute = points.iter().map(|p| {
                    let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                    d[order[0]] * d[order[0]] + d[order[1]] * d[order[1]] + d[order[2]] * d[order[2]]
                }).fold(f64::INFINITY, f64::min);
                assert_eq!(portable.to_bits(), brute.to_bits(), "portable, order {order:?}");
                assert_eq!(index.nearest_d2_in_order(q, AxisOrder(o)).to_bits(), brute.to_bits(), "dispatched, order {order:?}");
            }
        }
    }

    #[test]
    fn surface_distance_matches_brute_force() {
        let mut next = crate::sampling::test_unit_stream(5);
        let mut m = Mesh::default();
        for f in 0..200u32 {
            for _ in 0..3 {
                m.positions.push([next(), next(), next() * 0.1]);
            }
            m.faces.push([3 * f, 3 * f + 1, 3 * f + 2]);
        }
        let idx = SurfaceIndex::new(&m).unwrap();
        for _ in 0..200 {
            let q = [next() * 1.4 - 0.2, next() * 1.4 - 0.2, next() - 0.5];
            let brute = (0..m.faces.len())
                .map(|f| point_triangle_d2(q, &m.triangle(f)))
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            assert!((idx.distance(&q) - brute).abs() <= 1e-12, "{q:?}");
        }
        // on-surface and known off-surface distances
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert_eq!(point_triangle_d2([0.25, 0.25, 0.0], &t), 0.0);
        assert_eq!(point_triangle_d2([0.25, 0.25, 2.0], &t), 4.0);
        assert_eq!(point_triangle_d2([2.0, 0.0, 0.0], &t), 1.0);
        assert_eq!(point_triangle_d2([-1.0, -1.0, 0.0], &t), 2.0);
    }

    #[test]
    fn empty_sets_are_errors() {
        assert_eq!(
            chamfer_hausdorff(&[], &[[0.0; 3]]),
            Err(DistanceError::EmptyPointSet)
        );
        assert_eq!(
            chamfer_hausdorff(&[[0.0; 3]], &[]),
            Err(DistanceError::EmptyPointSet)
        );
    }
}
