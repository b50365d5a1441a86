//! Exact self-intersection with CGAL's semantics (`Polygon_mesh_processing::self_intersections`,
//! `do_faces_intersect`), built on Shewchuk's adaptive predicates (`robust` crate): every decision
//! is the sign of an exact orient3d / orient2d, so the result does not depend on rounding.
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

use super::{Box3, BroadPhase, LimitedPairs, Step};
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

#[inline]
fn o3(a: P, b: P, c: P, d: P) -> i8 {
    let c3 = |p: P| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    sign(orient3d(c3(a), c3(b), c3(c), c3(d)))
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
fn o2(k: usize, a: P, b: P, c: P) -> i8 {
    let (i, j) = kept(k);
    sign(orient2d(
        Coord { x: a[i], y: a[j] },
        Coord { x: b[i], y: b[j] },
        Coord { x: c[i], y: c[j] },
    ))
}

/// An axis whose removal keeps triangle `abc` non-degenerate (its plane's normal has a non-zero
/// component there); `None` iff the points are collinear.
fn projection_axis(a: P, b: P, c: P) -> Option<usize> {
    (0..3).rev().find(|&k| o2(k, a, b, c) != 0)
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
fn seg_seg_2d(k: usize, p: P, q: P, r: P, s: P) -> bool {
    let d1 = o2(k, r, s, p);
    let d2 = o2(k, r, s, q);
    let d3 = o2(k, p, q, r);
    let d4 = o2(k, p, q, s);
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && within(k, r, s, p))
        || (d2 == 0 && within(k, r, s, q))
        || (d3 == 0 && within(k, p, q, r))
        || (d4 == 0 && within(k, p, q, s))
}

/// `p` in the closed non-degenerate triangle `t` (projection `k`).
fn point_in_tri_2d(k: usize, p: P, t: [P; 3]) -> bool {
    let s = [
        o2(k, t[0], t[1], p),
        o2(k, t[1], t[2], p),
        o2(k, t[2], t[0], p),
    ];
    !(s.contains(&1) && s.contains(&-1))
}

fn seg_tri_2d(k: usize, s0: P, s1: P, t: [P; 3]) -> bool {
    point_in_tri_2d(k, s0, t) || (0..3).any(|e| seg_seg_2d(k, s0, s1, t[e], t[(e + 1) % 3]))
}

fn tri_tri_2d(k: usize, a: [P; 3], b: [P; 3]) -> bool {
    point_in_tri_2d(k, a[0], b)
        || point_in_tri_2d(k, b[0], a)
        || (0..3).any(|i| (0..3).any(|j| seg_seg_2d(k, a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3])))
}

/// Closed segment `s0s1` (non-degenerate) meets the closed non-degenerate triangle `t`.
pub fn segment_triangle(s0: P, s1: P, t: [P; 3]) -> bool {
    let sa = o3(t[0], t[1], t[2], s0);
    let sb = o3(t[0], t[1], t[2], s1);
    if sa * sb > 0 {
        return false;
    }
    if sa == 0 && sb == 0 {
        let k = projection_axis(t[0], t[1], t[2]).expect("non-degenerate triangle");
        return seg_tri_2d(k, s0, s1, t);
    }
    // The segment reaches the plane; it meets the triangle iff its line does.
    let v = [
        o3(s0, s1, t[0], t[1]),
        o3(s0, s1, t[1], t[2]),
        o3(s0, s1, t[2], t[0]),
    ];
    !(v.contains(&1) && v.contains(&-1))
}

/// Closed non-degenerate triangles meet.
pub fn triangle_triangle(a: [P; 3], b: [P; 3]) -> bool {
    let sb = [
        o3(a[0], a[1], a[2], b[0]),
        o3(a[0], a[1], a[2], b[1]),
        o3(a[0], a[1], a[2], b[2]),
    ];
    if sb == [1, 1, 1] || sb == [-1, -1, -1] {
        return false;
    }
    let sa = [
        o3(b[0], b[1], b[2], a[0]),
        o3(b[0], b[1], b[2], a[1]),
        o3(b[0], b[1], b[2], a[2]),
    ];
    if sa == [1, 1, 1] || sa == [-1, -1, -1] {
        return false;
    }
    if sb == [0, 0, 0] {
        let k = projection_axis(a[0], a[1], a[2]).expect("non-degenerate triangle");
        return tri_tri_2d(k, a, b);
    }
    // Not coplanar: an endpoint of the intersection segment lies on an edge of one triangle.
    (0..3).any(|e| segment_triangle(a[e], a[(e + 1) % 3], b))
        || (0..3).any(|e| segment_triangle(b[e], b[(e + 1) % 3], a))
}

/// CGAL `do_faces_intersect` for two non-degenerate faces given by indices.
pub fn faces_intersect(pos: &[P], f: [u32; 3], g: [u32; 3]) -> bool {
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
        0 => triangle_triangle(f.map(p), g.map(p)),
        1 => {
            let (i, j) = shared[0];
            segment_triangle(p(f[(i + 1) % 3]), p(f[(i + 2) % 3]), g.map(p))
                || segment_triangle(p(g[(j + 1) % 3]), p(g[(j + 2) % 3]), f.map(p))
        }
        2 => {
            let (u, w) = (p(f[shared[0].0]), p(f[shared[1].0]));
            let a = p(f[3 - shared[0].0 - shared[1].0]);
            let b = p(g[3 - shared[0].1 - shared[1].1]);
            if o3(u, w, a, b) != 0 {
                return false;
            }
            let k = projection_axis(u, w, a).expect("non-degenerate face");
            o2(k, u, w, a) * o2(k, u, w, b) > 0
        }
        _ => true,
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
    broad.for_each_open_pair(&boxes, Box3::overlaps_inclusive, &degenerate, |i, j| {
        if degenerate[i as usize] || degenerate[j as usize] {
            return Step::CONTINUE;
        }
        out.test(max_pairs, i, j, || faces_intersect(pos, mesh.faces[i as usize], mesh.faces[j as usize]))
    });
    out
}
