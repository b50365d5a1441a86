//! PyMeshLab-compatible self-intersection (vcglib `Clean::SelfIntersections` +
//! `TestFaceFaceIntersection`), reproduced operation by operation in f64 (PyMeshLab is built
//! with double scalars).
//!
//! For every face `f0` in index order and every later face `f1` whose box **strictly** overlaps:
//! * 3 shared vertex indices (counted over all 9 corner pairs, like `CountSharedVertex`) → hit;
//! * 0 shared → Möller's no-division tri–tri test (`NoDivTriTriIsect`, first normal normalised,
//!   no epsilon snapping: the `USE_EPSILON_TEST` / `USE_TRI_TRI_INT_EPSILON_TEST` macro names do
//!   not match in vcglib);
//! * 1 shared → the opposite edge of `f0`, moved halfway toward the shared vertex, against `f1`
//!   (`IntersectionSegmentTriangle`: strict box test, segment/box clip, Möller–Trumbore with
//!   absolute `det` epsilon 1e-6); a hit with `a+b >= 1`, `a <= 1e-6` or `b <= 1e-6` returns
//!   "no intersection" at once, without trying the other edge; otherwise the same with the roles
//!   swapped;
//! * any other count (2 = shared edge) → never.
//!
//! Known consequences (metrics.md §2.1): coplanar overlaps in an axis-aligned plane and faces
//! whose boxes only touch are never found; a folded pair sharing an edge is never found.

use mesh::Mesh;

use super::{Box3, BroadPhase, LimitedPairs, Overlap};

type P = [f64; 3];

#[inline(always)]
fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross(a: P, b: P) -> P {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// vcg `Point3::Normalize`: divide by the norm when it is positive.
#[inline(always)]
fn normalize(a: P) -> P {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        a
    }
}

/// `NEWCOMPUTE_INTERVALS`; `None` means the triangles are coplanar.
#[inline(always)]
fn compute_intervals(vv: [f64; 3], d: [f64; 3], d0d1: f64, d0d2: f64) -> Option<[f64; 5]> {
    let [vv0, vv1, vv2] = vv;
    let [d0, d1, d2] = d;
    if d0d1 > 0.0 {
        Some([vv2, (vv0 - vv2) * d2, (vv1 - vv2) * d2, d2 - d0, d2 - d1])
    } else if d0d2 > 0.0 {
        Some([vv1, (vv0 - vv1) * d1, (vv2 - vv1) * d1, d1 - d0, d1 - d2])
    } else if d1 * d2 > 0.0 || d0 != 0.0 {
        Some([vv0, (vv1 - vv0) * d0, (vv2 - vv0) * d0, d0 - d1, d0 - d2])
    } else if d1 != 0.0 {
        Some([vv1, (vv0 - vv1) * d1, (vv2 - vv1) * d1, d1 - d0, d1 - d2])
    } else if d2 != 0.0 {
        Some([vv2, (vv0 - vv2) * d2, (vv1 - vv2) * d2, d2 - d0, d2 - d1])
    } else {
        None
    }
}

/// `EDGE_EDGE_TEST(V0, U0, U1)` with `A = V1 − V0` given.
#[inline(always)]
fn edge_edge(ax: f64, ay: f64, v0: P, u0: P, u1: P, i0: usize, i1: usize) -> bool {
    let bx = u0[i0] - u1[i0];
    let by = u0[i1] - u1[i1];
    let cx = v0[i0] - u0[i0];
    let cy = v0[i1] - u0[i1];
    let f = ay * bx - ax * by;
    let d = by * cx - bx * cy;
    if (f > 0.0 && d >= 0.0 && d <= f) || (f < 0.0 && d <= 0.0 && d >= f) {
        let e = ax * cy - ay * cx;
        if f > 0.0 {
            if e >= 0.0 && e <= f {
                return true;
            }
        } else if e <= 0.0 && e >= f {
            return true;
        }
    }
    false
}

#[inline(always)]
fn edge_against_tri_edges(v0: P, v1: P, u: [P; 3], i0: usize, i1: usize) -> bool {
    let ax = v1[i0] - v0[i0];
    let ay = v1[i1] - v0[i1];
    edge_edge(ax, ay, v0, u[0], u[1], i0, i1)
        || edge_edge(ax, ay, v0, u[1], u[2], i0, i1)
        || edge_edge(ax, ay, v0, u[2], u[0], i0, i1)
}

/// `POINT_IN_TRI(V0, U0, U1, U2)`.
#[inline(always)]
fn point_in_tri(v0: P, u: [P; 3], i0: usize, i1: usize) -> bool {
    let side = |p: P, q: P| {
        let a = q[i1] - p[i1];
        let b = -(q[i0] - p[i0]);
        let c = -a * p[i0] - b * p[i1];
        a * v0[i0] + b * v0[i1] + c
    };
    let d0 = side(u[0], u[1]);
    let d1 = side(u[1], u[2]);
    let d2 = side(u[2], u[0]);
    d0 * d1 > 0.0 && d0 * d2 > 0.0
}

/// `coplanar_tri_tri(N, V0, V1, V2, U0, U1, U2)`.
fn coplanar_tri_tri(n: P, v: [P; 3], u: [P; 3]) -> bool {
    let a = [n[0].abs(), n[1].abs(), n[2].abs()];
    let (i0, i1) = if a[0] > a[1] {
        if a[0] > a[2] {
            (1, 2)
        } else {
            (0, 1)
        }
    } else if a[2] > a[1] {
        (0, 1)
    } else {
        (0, 2)
    };
    edge_against_tri_edges(v[0], v[1], u, i0, i1)
        || edge_against_tri_edges(v[1], v[2], u, i0, i1)
        || edge_against_tri_edges(v[2], v[0], u, i0, i1)
        || point_in_tri(v[0], u, i0, i1)
        || point_in_tri(u[0], v, i0, i1)
}

/// The two planes `NoDivTriTriIsect` computes for a triangle, precomputed once per face with the
/// very same operations (so using them is bit-identical to computing them per pair): the
/// normalised normal it uses when the face comes first, the raw one when it comes second.
#[derive(Clone, Copy, Debug)]
pub struct Planes {
    unit: P,
    unit_d: f64,
    raw: P,
    raw_d: f64,
}

impl Planes {
    pub fn of(t: [P; 3]) -> Planes {
        let raw = cross(sub(t[1], t[0]), sub(t[2], t[0]));
        let unit = normalize(raw);
        Planes {
            unit,
            unit_d: -dot(unit, t[0]),
            raw,
            raw_d: -dot(raw, t[0]),
        }
    }
}

/// vcglib `NoDivTriTriIsect(V0, V1, V2, U0, U1, U2)` (Möller 1997, no division), in f64.
pub fn no_div_tri_tri(v: [P; 3], u: [P; 3]) -> bool {
    let n1 = normalize(cross(sub(v[1], v[0]), sub(v[2], v[0])));
    let d1 = -dot(n1, v[0]);
    let du = [dot(n1, u[0]) + d1, dot(n1, u[1]) + d1, dot(n1, u[2]) + d1];
    let du0du1 = du[0] * du[1];
    let du0du2 = du[0] * du[2];
    if du0du1 > 0.0 && du0du2 > 0.0 {
        return false;
    }
    let n2 = cross(sub(u[1], u[0]), sub(u[2], u[0]));
    let d2 = -dot(n2, u[0]);
    no_div_tri_tri_rest(&v, &u, n1, du, n2, d2)
}

/// [`no_div_tri_tri`] with the planes of `v` and `u` precomputed.
#[inline]
pub fn no_div_tri_tri_planes(v: [P; 3], u: [P; 3], pv: &Planes, pu: &Planes) -> bool {
    no_div_tri_tri_planes_of(&v, &u, pv, pu)
}

/// [`no_div_tri_tri_planes`] on the corners in place (a prepared record's: by reference, so
/// that a test does not first copy both triangles).
#[inline(always)]
fn no_div_tri_tri_planes_of(v: &[P; 3], u: &[P; 3], pv: &Planes, pu: &Planes) -> bool {
    let (n1, d1) = (pv.unit, pv.unit_d);
    let du = [dot(n1, u[0]) + d1, dot(n1, u[1]) + d1, dot(n1, u[2]) + d1];
    if du[0] * du[1] > 0.0 && du[0] * du[2] > 0.0 {
        return false;
    }
    no_div_tri_tri_rest(v, u, n1, du, pu.raw, pu.raw_d)
}

/// Everything after the first plane-side rejection of `NoDivTriTriIsect`.
#[inline(always)]
fn no_div_tri_tri_rest(v: &[P; 3], u: &[P; 3], n1: P, du: [f64; 3], n2: P, d2: f64) -> bool {
    let du0du1 = du[0] * du[1];
    let du0du2 = du[0] * du[2];
    let dv = [dot(n2, v[0]) + d2, dot(n2, v[1]) + d2, dot(n2, v[2]) + d2];
    let dv0dv1 = dv[0] * dv[1];
    let dv0dv2 = dv[0] * dv[2];
    if dv0dv1 > 0.0 && dv0dv2 > 0.0 {
        return false;
    }
    let dir = cross(n1, n2);
    let mut max = dir[0].abs();
    let mut index = 0;
    let bb = dir[1].abs();
    let cc = dir[2].abs();
    if bb > max {
        max = bb;
        index = 1;
    }
    if cc > max {
        index = 2;
    }
    // picked by `match`, not indexed by the runtime axis, so the values stay in registers
    let pick = |t: &[P; 3]| match index {
        0 => [t[0][0], t[1][0], t[2][0]],
        1 => [t[0][1], t[1][1], t[2][1]],
        _ => [t[0][2], t[1][2], t[2][2]],
    };
    let (vp, up) = (pick(v), pick(u));
    let Some([a, b, c, x0, x1]) = compute_intervals(vp, dv, dv0dv1, dv0dv2) else {
        return coplanar_tri_tri(n1, *v, *u);
    };
    let Some([d, e, f, y0, y1]) = compute_intervals(up, du, du0du1, du0du2) else {
        return coplanar_tri_tri(n1, *v, *u);
    };
    let xx = x0 * x1;
    let yy = y0 * y1;
    let xxyy = xx * yy;
    let tmp = a * xxyy;
    let mut is1 = [tmp + b * x1 * yy, tmp + c * x0 * yy];
    let tmp = d * xxyy;
    let mut is2 = [tmp + e * xx * y1, tmp + f * xx * y0];
    if is1[0] > is1[1] {
        is1.swap(0, 1);
    }
    if is2[0] > is2[1] {
        is2.swap(0, 1);
    }
    !(is1[1] < is2[0] || is2[1] < is1[0])
}

/// vcglib's `EPSIL` (intersection3.h): Möller–Trumbore determinant and barycentric cut-off.
const EPSIL: f64 = 0.000001;

/// vcglib `IntersectionLineBox` (Woo's algorithm); returns the hit point.
fn line_box(b: &Box3, orig: P, dir: P) -> Option<P> {
    #[derive(PartialEq, Clone, Copy)]
    enum Q {
        Right,
        Left,
        Middle,
    }
    let mut inside = true;
    let mut quadrant = [Q::Middle; 3];
    let mut candidate = [0.0f64; 3];
    for i in 0..3 {
        if orig[i] < b.min[i] {
            quadrant[i] = Q::Left;
            candidate[i] = b.min[i];
            inside = false;
        } else if orig[i] > b.max[i] {
            quadrant[i] = Q::Right;
            candidate[i] = b.max[i];
            inside = false;
        }
    }
    if inside {
        return Some(orig);
    }
    let mut max_t = [0.0f64; 3];
    for i in 0..3 {
        max_t[i] = if quadrant[i] != Q::Middle && dir[i] != 0.0 {
            (candidate[i] - orig[i]) / dir[i]
        } else {
            -1.0
        };
    }
    let mut which = 0;
    for i in 1..3 {
        if max_t[which] < max_t[i] {
            which = i;
        }
    }
    if max_t[which] < 0.0 {
        return None;
    }
    let mut coord = [0.0f64; 3];
    for i in 0..3 {
        if which != i {
            coord[i] = orig[i] + max_t[which] * dir[i];
            if coord[i] < b.min[i] || coord[i] > b.max[i] {
                return None;
            }
        } else {
            coord[i] = candidate[i];
        }
    }
    Some(coord)
}

/// vcglib `IntersectionSegmentBox` (first hit from `s0`, inside the segment's own box).
fn segment_box(b: &Box3, s0: P, s1: P) -> bool {
    let test = Box3::of_points(&[s0, s1]);
    if !test.overlaps_strict(b) {
        return false;
    }
    let dir = normalize(sub(s1, s0));
    match line_box(b, s0, dir) {
        Some(c) => (0..3).all(|k| test.min[k] <= c[k] && c[k] <= test.max[k]),
        None => false,
    }
}

/// vcglib `IntersectionLineTriangle` (Möller–Trumbore 1997); returns `(t, u, v)`.
fn line_triangle(orig: P, dir: P, v0: P, v1: P, v2: P) -> Option<(f64, f64, f64)> {
    let edge1 = sub(v1, v0);
    let edge2 = sub(v2, v0);
    let pvec = cross(dir, edge2);
    let det = dot(edge1, pvec);
    let tvec = sub(orig, v0);
    let inv_det = 1.0 / det;
    let qvec = cross(tvec, edge1);
    let (u, v);
    if det > EPSIL {
        u = dot(tvec, pvec);
        if u < 0.0 || u > det {
            return None;
        }
        v = dot(dir, qvec);
        if v < 0.0 || u + v > det {
            return None;
        }
    } else if det < -EPSIL {
        u = dot(tvec, pvec);
        if u > 0.0 || u < det {
            return None;
        }
        v = dot(dir, qvec);
        if v > 0.0 || u + v < det {
            return None;
        }
    } else {
        return None;
    }
    let t = dot(edge2, qvec) * inv_det;
    Some((t, u * inv_det, v * inv_det))
}

/// vcglib `IntersectionSegmentTriangle`; returns the barycentric `(a, b)` of the hit.
fn segment_triangle(s0: P, s1: P, t: [P; 3]) -> Option<(f64, f64)> {
    let bb0 = Box3::of_points(&[s0, s1]);
    let bb1 = Box3::of_points(&t);
    if !bb0.overlaps_strict(&bb1) {
        return None;
    }
    if !segment_box(&bb1, s0, s1) {
        return None;
    }
    let d = sub(s1, s0);
    let length = dot(d, d).sqrt();
    let dir = normalize(d);
    let (dist, a, b) = line_triangle(s0, dir, t[0], t[1], t[2])?;
    (dist >= 0.0 && dist <= length).then_some((a, b))
}

/// vcglib `TestFaceFaceIntersection(f0, f1)` on index triples; `f0` is the face with the lower
/// index (the order matters: the tests are not symmetric in floating point).
pub fn test_face_face(pos: &[P], f0: [u32; 3], f1: [u32; 3]) -> bool {
    test_face_face_impl(pos, f0, f1, |v, u| no_div_tri_tri(*v, *u))
}

/// [`test_face_face`] with both faces' [`Planes`] precomputed (same result, bit for bit).
#[inline]
pub fn test_face_face_planes(
    pos: &[P],
    f0: [u32; 3],
    f1: [u32; 3],
    p0: &Planes,
    p1: &Planes,
) -> bool {
    test_face_face_impl(pos, f0, f1, |v, u| no_div_tri_tri_planes_of(v, u, p0, p1))
}

/// A face's corners and [`Planes`] side by side, gathered once per face so that a test reads
/// one record per face instead of three positions through their indices and the planes.
#[derive(Clone, Copy, Debug)]
pub struct Prepared {
    t: [P; 3],
    planes: Planes,
}

impl Prepared {
    pub fn of(t: [P; 3]) -> Prepared {
        Prepared { t, planes: Planes::of(t) }
    }
}

/// [`test_face_face`] on faces `f0`, `f1` with their corners and planes prepared (`a` of `f0`,
/// `b` of `f1`; same result, bit for bit).
#[inline]
pub fn test_face_face_prepared(f0: [u32; 3], f1: [u32; 3], a: &Prepared, b: &Prepared) -> bool {
    test_face_face_tris(f0, f1, &a.t, &b.t, |v, u| no_div_tri_tri_planes_of(v, u, &a.planes, &b.planes))
}

/// vcglib `CountSharedVertex`: equal vertex indices over all 9 corner pairs of `f0` and `f1`.
#[inline(always)]
pub fn shared_vertices(f0: [u32; 3], f1: [u32; 3]) -> usize {
    let eq = |a: u32| (a == f1[0]) as usize + (a == f1[1]) as usize + (a == f1[2]) as usize;
    eq(f0[0]) + eq(f0[1]) + eq(f0[2])
}

/// The verdict of [`test_face_face`] that needs no coordinates: `Some` unless the faces share
/// 0 or 1 vertices (`shared` = [`shared_vertices`]): three shared → hit, else never.
#[inline(always)]
pub fn verdict_by_indices(shared: usize) -> Option<bool> {
    (shared >= 2).then_some(shared == 3)
}

/// [`test_face_face_prepared`] given `shared` = [`shared_vertices`]`(f0, f1)`.
#[inline]
pub fn test_face_face_prepared_shared(f0: [u32; 3], f1: [u32; 3], shared: usize, a: &Prepared, b: &Prepared) -> bool {
    test_face_face_tris_shared(f0, f1, shared, &a.t, &b.t, |v, u| no_div_tri_tri_planes_of(v, u, &a.planes, &b.planes))
}

#[inline(always)]
fn test_face_face_impl(
    pos: &[P],
    f0: [u32; 3],
    f1: [u32; 3],
    tri_tri: impl FnOnce(&[P; 3], &[P; 3]) -> bool,
) -> bool {
    let p = |f: [u32; 3]| [pos[f[0] as usize], pos[f[1] as usize], pos[f[2] as usize]];
    test_face_face_tris(f0, f1, &p(f0), &p(f1), tri_tri)
}

/// The body of `TestFaceFaceIntersection` on index triples `f0`, `f1` with corners `t0`, `t1`.
#[inline(always)]
fn test_face_face_tris(
    f0: [u32; 3],
    f1: [u32; 3],
    t0: &[P; 3],
    t1: &[P; 3],
    tri_tri: impl FnOnce(&[P; 3], &[P; 3]) -> bool,
) -> bool {
    test_face_face_tris_shared(f0, f1, shared_vertices(f0, f1), t0, t1, tri_tri)
}

/// [`test_face_face_tris`] given `shared` = [`shared_vertices`]`(f0, f1)`.
#[inline(always)]
fn test_face_face_tris_shared(
    f0: [u32; 3],
    f1: [u32; 3],
    shared: usize,
    t0: &[P; 3],
    t1: &[P; 3],
    tri_tri: impl FnOnce(&[P; 3], &[P; 3]) -> bool,
) -> bool {
    match shared {
        3 => true,
        0 => tri_tri(t0, t1),
        1 => {
            let (mut i0, mut i1) = (0, 0);
            'find: for (i, a) in f0.iter().enumerate() {
                for (j, b) in f1.iter().enumerate() {
                    if a == b {
                        (i0, i1) = (i, j);
                        break 'find;
                    }
                }
            }
            let sh = t0[i0].map(|c| c * 0.5);
            let shrink = |q: P| [q[0] * 0.5 + sh[0], q[1] * 0.5 + sh[1], q[2] * 0.5 + sh[2]];
            for (seg_face, other, k) in [(t0, t1, i0), (t1, t0, i1)] {
                let s0 = shrink(seg_face[(k + 1) % 3]);
                let s1 = shrink(seg_face[(k + 2) % 3]);
                if let Some((a, b)) = segment_triangle(s0, s1, *other) {
                    return !(a + b >= 1.0 || a <= EPSIL || b <= EPSIL);
                }
            }
            false
        }
        _ => false,
    }
}

/// All intersecting pairs `(i, j)`, `i < j`, under vcglib's rules, in ascending order.
pub fn intersecting_pairs(mesh: &Mesh, broad: BroadPhase) -> Vec<(u32, u32)> {
    intersecting_pairs_limited(mesh, broad, u64::MAX).pairs
}

/// [`intersecting_pairs`] with at most `max_pairs` narrow-phase tests (unsorted pairs).
pub fn intersecting_pairs_limited(mesh: &Mesh, broad: BroadPhase, max_pairs: u64) -> LimitedPairs {
    let pos = &mesh.positions;
    let boxes: Vec<Box3> = (0..mesh.faces.len())
        .map(|f| Box3::of_triangle(&mesh.triangle(f)))
        .collect();
    let mut out = LimitedPairs::default();
    broad.for_each_open_pair(&boxes, Overlap::Strict, &[], |i, j| {
        out.test(max_pairs, i, j, || test_face_face(pos, mesh.faces[i as usize], mesh.faces[j as usize]))
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The index-only verdicts and the test given the shared count agree with the full test
        /// (`test_face_face`, which counts itself) on faces over a small vertex pool, so that
        /// shared vertices, shared edges, equal vertex sets and repeated indices all occur.
        #[test]
        fn shared_count_paths_equal_the_full_test(
            pos in proptest::collection::vec(proptest::array::uniform3(-1.0f64..1.0), 6),
            f0 in proptest::array::uniform3(0u32..6),
            f1 in proptest::array::uniform3(0u32..6),
        ) {
            let full = test_face_face(&pos, f0, f1);
            let shared = shared_vertices(f0, f1);
            let p = |f: [u32; 3]| Prepared::of(f.map(|k| pos[k as usize]));
            let (a, b) = (p(f0), p(f1));
            match verdict_by_indices(shared) {
                Some(hit) => prop_assert_eq!(hit, full),
                None => prop_assert_eq!(test_face_face_prepared_shared(f0, f1, shared, &a, &b), full),
            }
            prop_assert_eq!(test_face_face_prepared(f0, f1, &a, &b), full);
        }
    }
}
