//! Exact self-intersection with CGAL's semantics (`Polygon_mesh_processing::self_intersections`,
//! `do_faces_intersect`), built on Shewchuk's adaptive predicates (`robust` crate): every decision
//! is the sign of an exact orient3d / orient2d, so the result does not depend on rounding. The
//! signs are first evaluated in plain f64 with a rigorous error bound (derivation below) and
//! `robust` is called only when that cannot decide, so they are always `robust`'s.
//!
//! Rules, by number of shared vertex indices (faces must be welded):
//! * degenerate face (repeated index or exactly collinear corners) → reported as `(f, f)`, not
//!   tested against others;
//! * 3 shared (same vertex set, any orientation) → intersect;
//! * 2 shared (an edge) → intersect iff the four points are coplanar and the two opposite vertices
//!   lie strictly on the same side of the shared edge (the faces fold onto each other);
//! * 1 shared → intersect iff the edge of either face opposite the shared vertex meets the other
//!   triangle (closed sets);
//! * 0 shared → the closed triangles meet (touching counts).
//!
//! Candidate pairs come from inclusive f64 box overlap.

use mesh::Mesh;
use robust::{orient2d, orient3d, Coord, Coord3D};

use super::{Box3, BroadPhase, LimitedPairs, Overlap, Step};
use crate::topology::collinear;

type P = [f64; 3];

#[inline]
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Sign of robust's exact orient3d.
#[inline]
fn robust_o3(a: P, b: P, c: P, d: P) -> i8 {
    let c3 = |p: P| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    sign(orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// Sign of robust's exact orient2d of the coordinates `(i, j)`.
#[inline]
fn robust_o2(i: usize, j: usize, a: P, b: P, c: P) -> i8 {
    sign(orient2d(
        Coord { x: a[i], y: a[j] },
        Coord { x: b[i], y: b[j] },
        Coord { x: c[i], y: c[j] },
    ))
}
// ---------------------------------------------------------------------------------------------
// Floating-point filter (issue 14).
//
// Every decision of this module is the sign of an orient3d or orient2d of input points. The
// filter evaluates the determinant in plain f64 with a forward error bound and calls `robust`
// (Shewchuk's adaptive exact predicates) only when the bound cannot certify the sign, so the
// signs, and hence every result, are exactly those of `robust`.
//
// Model. ε = 2^-53 (unit roundoff of f64, round to nearest). For finite f64 x, y and
// op ∈ {+, −, ×}: fl(x op y) = (x op y)(1 + δ), |δ| ≤ ε, as long as a product does not underflow
// (a sum or difference whose exact value is subnormal is exact, so ± needs no such proviso)
// and nothing overflows. Rust never contracts `a * b + c` into an FMA, so each operation below
// is one rounding. We write θ_n for a product of n factors (1 + δ_i)^(±1), |θ_n − 1| ≤ γ_n with
// γ_n = nε / (1 − nε).
//
// orient3d. robust's orient3d(a, b, c, d) = det[a − d; b − d; c − d] = −det[d − a; b − a; c − a]
// (subtract the first row from the other two). With w = d − a, u = b − a, v = c − a the filter
// computes D = n · w, n = u × v:
//   ŵ_k, û_k, v̂_k = fl differences (one rounding each),
//   p̂_k = fl(û_i v̂_j), q̂_k = fl(û_j v̂_i) for (k; i, j) ∈ {(x; y, z), (y; z, x), (z; x, y)},
//   n̂_k = fl(p̂_k − q̂_k), m̂_k = fl(|p̂_k| + |q̂_k|)            (per plane, see [`Plane`]),
//   ŝ = fl(fl(fl(n̂_x ŵ_x) + fl(n̂_y ŵ_y)) + fl(n̂_z ŵ_z)),
//   R̂ = fl(fl(fl(m̂_x |ŵ_x|) + fl(m̂_y |ŵ_y|)) + fl(m̂_z |ŵ_z|)).
// D is a sum of six monomials ±w_k u_i v_j. Let Π = Σ_k |ŵ_k| (|û_i v̂_j| + |û_j v̂_i|) (the
// permanent at the rounded differences, a real number) and D' the determinant at the rounded
// differences.
//  (1) Each monomial of D' is that of D times θ_3 (three rounded factors), so
//      |D' − D| ≤ γ_3 Σ|w_k u_i v_j| ≤ γ_3 / (1 − γ_3) · Π.
//  (2) Following one monomial through the evaluation: its product (1 rounding), the difference
//      n̂_k (1), the product with ŵ_k (1) and at most two sums (2): ŝ = Σ ±ŵ_k û_i v̂_j θ_5, so
//      |ŝ − D'| ≤ γ_5 Π.
//  (3) R̂ is a sum of the same six monomials in absolute value, each through at most five
//      roundings (product, sum in m̂_k, product with |ŵ_k|, two sums), all of non-negative
//      terms, so R̂ ≥ (1 − ε)^5 Π.
// Hence |ŝ − D| ≤ (γ_5 + γ_3 / (1 − γ_3)) (1 − ε)^−5 R̂ < 8.000001 ε R̂. The threshold
// T = fl(9ε · R̂) ≥ 9ε (1 − ε) R̂ exceeds that, so |ŝ| > T implies sign(ŝ) = sign(D) ≠ 0
// (strictly: ŝ = T = 0 falls through to `robust`). (Shewchuk's own o3derrboundA is
// (7 + 56ε)ε; 9ε is a simpler bound with room to spare, and the few extra fall-throughs cost
// nothing measurable.)
//
// orient2d (coordinates i, j): robust computes D = (a_i − c_i)(b_j − c_j) − (a_j − c_j)(b_i − c_i);
// the filter evaluates the same expression ŝ = fl(p̂ − q̂) with R̂ = fl(|p̂| + |q̂|). Each of the
// two monomials gets θ_2 from its rounded differences and θ_2 from its product and the final
// difference, and R̂ ≥ (1 − ε)^2 Π, so |ŝ − D| ≤ (γ_2 + γ_2 / (1 − γ_2)) (1 − ε)^−2 R̂
// < 4.000001 ε R̂, below T = fl(5ε · R̂).
//
// Underflow and overflow. The model needs every product to be normal or exactly zero. That
// holds when every coordinate is 0 or has 2^−200 ≤ |x| ≤ 2^200 ([`filter_applies`], checked once
// per mesh or per call): a non-zero difference of two such values is ≥ 2^−252 in magnitude (two
// values of one sign are multiples of ulp(2^−200) = 2^−252; of opposite signs or against zero it
// is ≥ 2^−200) and ≤ 2^201, and rounding keeps it in that range (both ends are f64 values).
// Then a non-zero product of two differences lies in [2^−504, 2^402]; a non-zero n̂_k, the
// difference of two f64 values ≥ 2^−504 (multiples of 2^−556), lies in [2^−556, 2^403]; the
// products n̂_k ŵ_k and m̂_k |ŵ_k| in [2^−808, 2^605]; 9ε R̂ ≥ 2^−810 when R̂ ≠ 0. All are normal
// (≥ 2^−1022) and far from overflow. Outside that range the filter is not used at all.
//
// Exact zeros. When the bound cannot decide, one more exact shortcut precedes `robust`: four
// points with the same coordinate on one axis lie in one plane (orient3d = 0), three points
// with the same coordinate i or j lie on one line of the projection (orient2d = 0) — equality
// tests, no rounding. Flat axis-aligned parts (CAD-like meshes, their subdivisions) are full
// of such exactly coplanar configurations, which `robust` can only settle in its slowest stage.

/// 9ε: the orient3d filter's threshold per unit of the permanent (derivation above).
const O3_BOUND: f64 = 9.0 * f64::EPSILON / 2.0;
/// 5ε: the orient2d filter's threshold per unit of the permanent.
const O2_BOUND: f64 = 5.0 * f64::EPSILON / 2.0;

/// A coordinate for which the filter's error model holds (see the derivation above).
#[inline]
fn in_filter_range(x: f64) -> bool {
    let a = x.abs();
    x == 0.0 || (a >= f64::from_bits(0x337 << 52) && a <= f64::from_bits(0x4c7 << 52))
}

/// Whether every coordinate of `points` is 0 or within `[2^-200, 2^200]` in magnitude, the
/// condition under which the f64 filter is sound (no product underflows or overflows).
pub fn filter_applies(points: &[P]) -> bool {
    points.iter().all(|p| p.iter().all(|&x| in_filter_range(x)))
}

/// The plane through a triangle `t = [a, b, c]` as the filter uses it: `n = (b − a) × (c − a)`
/// evaluated in f64 and `m`, the per-component sums `|û_i v̂_j| + |û_j v̂_i|` of its products.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane {
    t: [P; 3],
    n: P,
    m: P,
}

impl Plane {
    #[inline(always)]
    pub(crate) fn of(t: [P; 3]) -> Plane {
        let [a, b, c] = t;
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let (px, qx) = (u[1] * v[2], u[2] * v[1]);
        let (py, qy) = (u[2] * v[0], u[0] * v[2]);
        let (pz, qz) = (u[0] * v[1], u[1] * v[0]);
        Plane {
            t,
            n: [px - qx, py - qy, pz - qz],
            m: [px.abs() + qx.abs(), py.abs() + qy.abs(), pz.abs() + qz.abs()],
        }
    }

    /// Sign of `orient3d(t[0], t[1], t[2], d)`: by the filter when it decides, else by `robust`.
    #[inline(always)]
    fn side(&self, d: P) -> i8 {
        let a = self.t[0];
        let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
        let s = self.n[0] * w[0] + self.n[1] * w[1] + self.n[2] * w[2];
        let r = self.m[0] * w[0].abs() + self.m[1] * w[1].abs() + self.m[2] * w[2].abs();
        let bound = O3_BOUND * r;
        // s approximates det[d − a; b − a; c − a] = −orient3d(a, b, c, d)
        if s > bound {
            -1
        } else if -s > bound {
            1
        } else if (0..3).any(|k| {
            let x = self.t[0][k];
            self.t[1][k] == x && self.t[2][k] == x && d[k] == x
        }) {
            // all four in one axis-aligned plane: coplanar, exactly (flat axis-aligned parts,
            // common in CAD-like meshes, would otherwise take robust's slowest path)
            0
        } else {
            robust_o3(self.t[0], self.t[1], self.t[2], d)
        }
    }
}

/// The orientation predicates, exact in sign either way: `robust` alone ([`Robust`]), or the
/// f64 filter first ([`Filtered`], sound only when [`filter_applies`] to every point involved).
trait Orient: Copy {
    /// Sign of `orient3d(t[0], t[1], t[2], d)` for each `d` of `ds`.
    fn sides<const N: usize>(self, t: [P; 3], ds: [P; N]) -> [i8; N];
    /// [`Orient::sides`] of the triangle `p.t` with its plane `p` evaluated already.
    fn sides_of<const N: usize>(self, p: &Plane, ds: [P; N]) -> [i8; N];
    #[inline(always)]
    fn o3(self, a: P, b: P, c: P, d: P) -> i8 {
        self.sides([a, b, c], [d])[0]
    }
    /// Sign of orient2d of the coordinates `(i, j)` of `a`, `b`, `c`.
    fn o2_ij(self, i: usize, j: usize, a: P, b: P, c: P) -> i8;
}

#[derive(Clone, Copy, Debug)]
struct Robust;

impl Orient for Robust {
    #[inline]
    fn sides<const N: usize>(self, t: [P; 3], ds: [P; N]) -> [i8; N] {
        ds.map(|d| robust_o3(t[0], t[1], t[2], d))
    }
    #[inline]
    fn sides_of<const N: usize>(self, p: &Plane, ds: [P; N]) -> [i8; N] {
        self.sides(p.t, ds)
    }
    #[inline]
    fn o2_ij(self, i: usize, j: usize, a: P, b: P, c: P) -> i8 {
        robust_o2(i, j, a, b, c)
    }
}

#[derive(Clone, Copy, Debug)]
struct Filtered;

impl Orient for Filtered {
    #[inline(always)]
    fn sides<const N: usize>(self, t: [P; 3], ds: [P; N]) -> [i8; N] {
        self.sides_of(&Plane::of(t), ds)
    }
    #[inline(always)]
    fn sides_of<const N: usize>(self, plane: &Plane, ds: [P; N]) -> [i8; N] {
        // a loop, not `ds.map`: the closure of `map` is not inlined
        let mut out = [0; N];
        for k in 0..N {
            out[k] = plane.side(ds[k]);
        }
        out
    }
    #[inline(always)]
    fn o2_ij(self, i: usize, j: usize, a: P, b: P, c: P) -> i8 {
        let p = (a[i] - c[i]) * (b[j] - c[j]);
        let q = (a[j] - c[j]) * (b[i] - c[i]);
        let s = p - q;
        let bound = O2_BOUND * (p.abs() + q.abs());
        if s > bound {
            1
        } else if -s > bound {
            -1
        } else if (a[i] == b[i] && a[i] == c[i]) || (a[j] == b[j] && a[j] == c[j]) {
            // on one axis-parallel line: collinear, exactly
            0
        } else {
            robust_o2(i, j, a, b, c)
        }
    }
}

/// The two coordinates kept when dropping axis `k`.
#[inline]
fn kept(k: usize) -> (usize, usize) {
    match k {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    }
}

#[inline]
fn o2<O: Orient>(o: O, k: usize, a: P, b: P, c: P) -> i8 {
    let (i, j) = kept(k);
    o.o2_ij(i, j, a, b, c)
}

/// An axis whose removal keeps triangle `abc` non-degenerate (its plane's normal has a non-zero
/// component there); `None` iff the points are collinear.
fn projection_axis<O: Orient>(o: O, a: P, b: P, c: P) -> Option<usize> {
    (0..3).rev().find(|&k| o2(o, k, a, b, c) != 0)
}

/// `c` on the closed segment `ab`, given that the three are collinear in projection `k`.
fn within(k: usize, a: P, b: P, c: P) -> bool {
    let (i, j) = kept(k);
    a[i].min(b[i]) <= c[i]
        && c[i] <= a[i].max(b[i])
        && a[j].min(b[j]) <= c[j]
        && c[j] <= a[j].max(b[j])
}

/// Closed segments `pq` and `rs` meet (all four points in the plane projected along `k`).
fn seg_seg_2d<O: Orient>(o: O, k: usize, p: P, q: P, r: P, s: P) -> bool {
    let d1 = o2(o, k, r, s, p);
    let d2 = o2(o, k, r, s, q);
    let d3 = o2(o, k, p, q, r);
    let d4 = o2(o, k, p, q, s);
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && within(k, r, s, p))
        || (d2 == 0 && within(k, r, s, q))
        || (d3 == 0 && within(k, p, q, r))
        || (d4 == 0 && within(k, p, q, s))
}

/// `p` in the closed non-degenerate triangle `t` (projection `k`).
fn point_in_tri_2d<O: Orient>(o: O, k: usize, p: P, t: [P; 3]) -> bool {
    let s = [
        o2(o, k, t[0], t[1], p),
        o2(o, k, t[1], t[2], p),
        o2(o, k, t[2], t[0], p),
    ];
    !(s.contains(&1) && s.contains(&-1))
}

fn seg_tri_2d<O: Orient>(o: O, k: usize, s0: P, s1: P, t: [P; 3]) -> bool {
    point_in_tri_2d(o, k, s0, t) || (0..3).any(|e| seg_seg_2d(o, k, s0, s1, t[e], t[(e + 1) % 3]))
}

fn tri_tri_2d<O: Orient>(o: O, k: usize, a: [P; 3], b: [P; 3]) -> bool {
    point_in_tri_2d(o, k, a[0], b)
        || point_in_tri_2d(o, k, b[0], a)
        || (0..3).any(|i| (0..3).any(|j| seg_seg_2d(o, k, a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3])))
}

fn segment_triangle_with<O: Orient>(o: O, s0: P, s1: P, t: [P; 3]) -> bool {
    segment_triangle_plane(o, s0, s1, &Plane::of(t))
}

/// [`segment_triangle_with`] against the triangle `pt.t` with its plane `pt` evaluated already.
#[inline(always)]
fn segment_triangle_plane<O: Orient>(o: O, s0: P, s1: P, pt: &Plane) -> bool {
    let [sa, sb] = o.sides_of(pt, [s0, s1]);
    segment_triangle_sides(o, s0, s1, pt.t, sa, sb)
}

/// [`segment_triangle_signs`] with its first rejection (both endpoints strictly on one side)
/// inline at the caller, the common case, so that only the rest is a call.
#[inline(always)]
fn segment_triangle_sides<O: Orient>(o: O, s0: P, s1: P, t: [P; 3], sa: i8, sb: i8) -> bool {
    sa * sb <= 0 && segment_triangle_signs(o, s0, s1, t, sa, sb)
}

/// [`segment_triangle_with`] given the signs `sa`, `sb` of `orient3d(t, s0)` and
/// `orient3d(t, s1)` (a caller that has them already: exact signs, so the same either way).
fn segment_triangle_signs<O: Orient>(o: O, s0: P, s1: P, t: [P; 3], sa: i8, sb: i8) -> bool {
    if sa * sb > 0 {
        return false;
    }
    if sa == 0 && sb == 0 {
        let k = projection_axis(o, t[0], t[1], t[2]).expect("non-degenerate triangle");
        return seg_tri_2d(o, k, s0, s1, t);
    }
    // The segment reaches the plane; it meets the triangle iff its line does.
    // no two of the three signs opposite (the third is not needed once two are)
    let (v0, v1) = (o.o3(s0, s1, t[0], t[1]), o.o3(s0, s1, t[1], t[2]));
    if v0 * v1 < 0 {
        return false;
    }
    let v2 = o.o3(s0, s1, t[2], t[0]);
    v0 * v2 >= 0 && v1 * v2 >= 0
}

fn triangle_triangle_with<O: Orient>(o: O, a: [P; 3], b: [P; 3]) -> bool {
    triangle_triangle_planes(o, &Plane::of(a), &Plane::of(b))
}

/// [`triangle_triangle_with`] of the triangles `pa.t`, `pb.t` with their planes evaluated.
fn triangle_triangle_planes<O: Orient>(o: O, pa: &Plane, pb: &Plane) -> bool {
    let (a, b) = (pa.t, pb.t);
    let sb = o.sides_of(pa, b);
    if sb == [1, 1, 1] || sb == [-1, -1, -1] {
        return false;
    }
    let sa = o.sides_of(pb, a);
    if sa == [1, 1, 1] || sa == [-1, -1, -1] {
        return false;
    }
    if sb == [0, 0, 0] {
        let k = projection_axis(o, a[0], a[1], a[2]).expect("non-degenerate triangle");
        return tri_tri_2d(o, k, a, b);
    }
    // Not coplanar: an endpoint of the intersection segment lies on an edge of one triangle.
    // The sides of each edge's endpoints against the other plane are `sa` / `sb` already.
    (0..3).any(|e| segment_triangle_sides(o, a[e], a[(e + 1) % 3], b, sa[e], sa[(e + 1) % 3]))
        || (0..3).any(|e| segment_triangle_sides(o, b[e], b[(e + 1) % 3], a, sb[e], sb[(e + 1) % 3]))
}

fn faces_intersect_with<O: Orient>(o: O, pos: &[P], f: [u32; 3], g: [u32; 3]) -> bool {
    let p = |i: u32| pos[i as usize];
    faces_intersect_by(o, pos, f, g, || Plane::of(f.map(p)), || Plane::of(g.map(p)))
}

/// [`faces_intersect_with`] taking the planes of `f` and `g` (corners in the faces' order) from
/// `plane_f` and `plane_g`, asked only where needed (computed, or precomputed by the caller: the
/// same values either way).
#[inline(always)]
fn faces_intersect_by<O: Orient>(
    o: O,
    pos: &[P],
    f: [u32; 3],
    g: [u32; 3],
    plane_f: impl Fn() -> Plane,
    plane_g: impl Fn() -> Plane,
) -> bool {
    let p = |i: u32| pos[i as usize];
    // non-degenerate faces: at most one match per corner, so at most 3 pairs
    let mut shared = [(0usize, 0usize); 3];
    let mut count = 0;
    for (i, a) in f.iter().enumerate() {
        for (j, b) in g.iter().enumerate() {
            if a == b && count < 3 {
                shared[count] = (i, j);
                count += 1;
            }
        }
    }
    match count {
        0 => triangle_triangle_planes(o, &plane_f(), &plane_g()),
        1 => {
            let (i, j) = shared[0];
            segment_triangle_plane(o, p(f[(i + 1) % 3]), p(f[(i + 2) % 3]), &plane_g())
                || segment_triangle_plane(o, p(g[(j + 1) % 3]), p(g[(j + 2) % 3]), &plane_f())
        }
        2 => {
            let (u, w) = (p(f[shared[0].0]), p(f[shared[1].0]));
            let a = p(f[3 - shared[0].0 - shared[1].0]);
            let b = p(g[3 - shared[0].1 - shared[1].1]);
            if o.o3(u, w, a, b) != 0 {
                return false;
            }
            let k = projection_axis(o, u, w, a).expect("non-degenerate face");
            o2(o, k, u, w, a) * o2(o, k, u, w, b) > 0
        }
        _ => true,
    }
}

/// Closed segment `s0s1` (non-degenerate) meets the closed non-degenerate triangle `t`.
pub fn segment_triangle(s0: P, s1: P, t: [P; 3]) -> bool {
    if filter_applies(&[s0, s1, t[0], t[1], t[2]]) {
        segment_triangle_with(Filtered, s0, s1, t)
    } else {
        segment_triangle_with(Robust, s0, s1, t)
    }
}

/// Closed non-degenerate triangles meet.
pub fn triangle_triangle(a: [P; 3], b: [P; 3]) -> bool {
    if filter_applies(&a) && filter_applies(&b) {
        triangle_triangle_with(Filtered, a, b)
    } else {
        triangle_triangle_with(Robust, a, b)
    }
}

/// CGAL `do_faces_intersect` for two non-degenerate faces given by indices.
pub fn faces_intersect(pos: &[P], f: [u32; 3], g: [u32; 3]) -> bool {
    let p = |i: u32| pos[i as usize];
    if filter_applies(&f.map(p)) && filter_applies(&g.map(p)) {
        faces_intersect_with(Filtered, pos, f, g)
    } else {
        faces_intersect_with(Robust, pos, f, g)
    }
}

/// [`faces_intersect`] with `robust`'s predicates alone, no f64 filter (the reference of the
/// filter's tests; same result).
pub fn faces_intersect_robust(pos: &[P], f: [u32; 3], g: [u32; 3]) -> bool {
    faces_intersect_with(Robust, pos, f, g)
}

/// [`faces_intersect`] for many pairs of one mesh: `filter` is [`filter_applies`] of the whole
/// position list, computed once by the caller.
#[inline]
pub(crate) fn faces_intersect_in(filter: bool, pos: &[P], f: [u32; 3], g: [u32; 3]) -> bool {
    if filter {
        faces_intersect_with(Filtered, pos, f, g)
    } else {
        faces_intersect_with(Robust, pos, f, g)
    }
}

/// [`faces_intersect_in`] with the planes of `f` and `g` precomputed by the caller
/// (`Plane::of` of their corners in face order; same result).
#[inline]
pub(crate) fn faces_intersect_in_planes(filter: bool, pos: &[P], f: [u32; 3], g: [u32; 3], pf: &Plane, pg: &Plane) -> bool {
    if filter {
        faces_intersect_by(Filtered, pos, f, g, || *pf, || *pg)
    } else {
        faces_intersect_by(Robust, pos, f, g, || *pf, || *pg)
    }
}

/// Degenerate per CGAL: repeated index or collinear corners.
pub fn is_degenerate(pos: &[P], f: [u32; 3]) -> bool {
    f[0] == f[1]
        || f[1] == f[2]
        || f[0] == f[2]
        || collinear(pos[f[0] as usize], pos[f[1] as usize], pos[f[2] as usize])
}

/// All intersecting pairs under CGAL's rules, ascending; degenerate faces appear as `(f, f)`.
pub fn intersecting_pairs(mesh: &Mesh, broad: BroadPhase) -> Vec<(u32, u32)> {
    intersecting_pairs_limited(mesh, broad, u64::MAX).pairs
}

/// [`intersecting_pairs`] with at most `max_pairs` narrow-phase tests (unsorted pairs).
pub fn intersecting_pairs_limited(mesh: &Mesh, broad: BroadPhase, max_pairs: u64) -> LimitedPairs {
    let pos = &mesh.positions;
    let filter = filter_applies(pos);
    let degenerate: Vec<bool> = mesh.faces.iter().map(|&f| is_degenerate(pos, f)).collect();
    let boxes: Vec<Box3> = (0..mesh.faces.len())
        .map(|f| Box3::of_triangle(&mesh.triangle(f)))
        .collect();
    let mut out = LimitedPairs {
        pairs: (0..mesh.faces.len() as u32)
            .filter(|&f| degenerate[f as usize])
            .map(|f| (f, f))
            .collect(),
        ..LimitedPairs::default()
    };
    // Degenerate faces are never tested, so they start settled and are never paired together.
    broad.for_each_open_pair(&boxes, Overlap::Inclusive, &degenerate, |i, j| {
        if degenerate[i as usize] || degenerate[j as usize] {
            return Step::CONTINUE;
        }
        out.test(max_pairs, i, j, || faces_intersect_in(filter, pos, mesh.faces[i as usize], mesh.faces[j as usize]))
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// orient3d and the three orient2d of `a, b, c`: through the filter, and from `robust`.
    fn both(a: P, b: P, c: P, d: P) -> ((i8, [i8; 3]), (i8, [i8; 3])) {
        assert!(filter_applies(&[a, b, c, d]));
        let filtered = (Filtered.o3(a, b, c, d), [0, 1, 2].map(|k| o2(Filtered, k, a, b, c)));
        let exact = (robust_o3(a, b, c, d), [0, 1, 2].map(|k| o2(Robust, k, a, b, c)));
        // and the plane form with its three permutations of the query
        let sides = Filtered.sides([a, b, c], [d, a, b]);
        assert_eq!(sides, [exact.0, 0, 0]);
        (filtered, exact)
    }

    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 = crate::sampling::mix64(self.0);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn point(&mut self, scale: f64) -> P {
            [0, 1, 2].map(|_| (2.0 * self.unit() - 1.0) * scale)
        }
    }

    fn add(p: P, q: P, s: f64) -> P {
        [p[0] + s * q[0], p[1] + s * q[1], p[2] + s * q[2]]
    }

    fn sub(p: P, q: P) -> P {
        [p[0] - q[0], p[1] - q[1], p[2] - q[2]]
    }

    #[test]
    fn filter_equals_robust_on_random_points() {
        let mut r = Rng(1);
        for k in 0..200_000 {
            let scale = [1.0, 1e-3, 1e5, 3.7e-40, 1e40][k % 5];
            let (a, b, c, d) = (r.point(scale), r.point(scale), r.point(scale), r.point(scale));
            let (f, e) = both(a, b, c, d);
            assert_eq!(f, e, "{a:?} {b:?} {c:?} {d:?}");
        }
    }

    #[test]
    fn filter_equals_robust_on_near_degenerate_points() {
        let mut r = Rng(2);
        let mut zeros = [0usize; 2];
        let mut undecided = 0usize;
        for k in 0..200_000 {
            let offset = [0.0, 1.0, 1e6, -3e3][k % 4];
            let o = add(r.point(1.0), [offset; 3], 1.0);
            let (a, b, c) = (o, add(o, r.point(1.0), 1.0), add(o, r.point(1.0), 1.0));
            let (s, t) = (r.unit() * 2.0 - 0.5, r.unit() * 2.0 - 0.5);
            let d = match k % 8 {
                // in the plane of abc up to rounding
                0 => add(add(a, sub(b, a), s), sub(c, a), t),
                // nearly collinear triangle: c on the line ab up to rounding, d anywhere
                1 => {
                    let c = add(a, sub(b, a), s);
                    let (f, e) = both(a, b, c, r.point(1.0));
                    assert_eq!(f, e);
                    add(a, sub(b, a), t)
                }
                // grid points: many exact zeros
                2 | 3 => {
                    let g = |p: P| p.map(|x| (x * 4.0).round() / 4.0);
                    let (a, b, c) = (g(a), g(b), g(c));
                    let d = g(add(add(a, sub(b, a), (s * 4.0).round() / 4.0), sub(c, a), (t * 4.0).round() / 4.0));
                    let (f, e) = both(a, b, c, d);
                    assert_eq!(f, e, "{a:?} {b:?} {c:?} {d:?}");
                    zeros[0] += (e.0 == 0) as usize;
                    zeros[1] += e.1.contains(&0) as usize;
                    continue;
                }
                // a corner itself, or a corner nudged by one ulp
                4 => a,
                5 => b.map(|x: f64| x.next_up()),
                // on an axis-aligned plane through a
                6 => [a[0] + s, a[1] + t, a[2]],
                _ => add(a, sub(b, a), s),
            };
            let (f, e) = both(a, b, c, d);
            assert_eq!(f, e, "{a:?} {b:?} {c:?} {d:?}");
            // how often the filter's f64 determinant is within its bound (robust decides)
            let p = Plane::of([a, b, c]);
            let w = sub(d, a);
            let det = p.n[0] * w[0] + p.n[1] * w[1] + p.n[2] * w[2];
            let perm = p.m[0] * w[0].abs() + p.m[1] * w[1].abs() + p.m[2] * w[2].abs();
            undecided += (det.abs() <= O3_BOUND * perm) as usize;
        }
        // four points in one axis-aligned plane (the filter's exact shortcut), some of them
        // also on one axis-parallel line
        for k in 0..20_000 {
            let axis = k % 3;
            let x = r.point(10.0)[0];
            let mut q = [r.point(1.0), r.point(1.0), r.point(1.0), r.point(1.0)];
            for p in &mut q {
                p[axis] = x;
            }
            if k % 2 == 1 {
                let y = q[0][(axis + 1) % 3];
                q[1][(axis + 1) % 3] = y;
                q[2][(axis + 1) % 3] = y;
            }
            let (f, e) = both(q[0], q[1], q[2], q[3]);
            assert_eq!(f, e, "{q:?}");
            assert_eq!(e.0, 0);
            zeros[1] += e.1.contains(&0) as usize;
        }
        // the adversarial cases do reach robust, and exact zeros do occur
        assert!(undecided > 10_000, "{undecided}");
        assert!(zeros[0] > 1_000 && zeros[1] > 100, "{zeros:?}");
    }

    #[test]
    fn the_range_condition() {
        assert!(filter_applies(&[[0.0, 1.0, -1e60], [2f64.powi(-200), 2f64.powi(200), -(2f64.powi(200))]]));
        for x in [2f64.powi(-200).next_down(), 2f64.powi(200).next_up(), f64::MIN_POSITIVE, 1e300, f64::NAN, f64::INFINITY] {
            assert!(!filter_applies(&[[0.0, x, 1.0]]), "{x}");
            assert!(!filter_applies(&[[0.0, -x, 1.0]]), "{x}");
        }
        // outside the range (but where robust itself neither underflows nor overflows) the public
        // predicates use robust alone
        let t = [[0.0, 0.0, 0.0], [1e-100, 0.0, 0.0], [0.0, 1e-100, 0.0]];
        assert!(!filter_applies(&t));
        assert!(segment_triangle([2.5e-101, 2.5e-101, -1e-100], [2.5e-101, 2.5e-101, 1e-100], t));
        assert!(!segment_triangle([1e-100, 1e-100, -1e-100], [1e-100, 1e-100, 1e-100], t));
        assert!(segment_triangle([5e-101, 5e-101, -1e-100], [5e-101, 5e-101, 1e-100], t));
    }
}
