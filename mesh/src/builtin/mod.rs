//! The builtin procedural corpus: a deterministic set of indexed meshes (shared vertices,
//! consistent orientation, outward normals for closed shapes) that the harness uses when the real
//! corpus is not available, and that tests use as known-topology inputs.
//!
//! One shape family per file; each family's `meshes()` lists its variants. Everything is a pure
//! function of constants (noise comes from `rand_pcg::Pcg64` with fixed seeds), so two calls of
//! [`corpus`] give identical meshes on every machine and thread count.

use std::collections::HashMap;

use crate::Mesh;

mod assembly;
mod catalog;
mod bevel_box;
mod blob;
mod capsule;
mod cone;
mod cylinder;
mod extrusion;
mod heightfield;
mod lathe;
mod sphere;
mod torus;
mod voxel;

pub use bevel_box::bevel_box;
pub use catalog::{corpus, write_corpus};
pub use blob::noisy_blob;
pub use capsule::capsule;
pub use cone::{cone, frustum};
pub use cylinder::{cylinder, tube};
pub use extrusion::{extrude_ring, extrude_star};
pub use heightfield::heightfield;
pub use sphere::{icosphere, uv_sphere};
pub use torus::{torus, torus_knot};
pub use voxel::voxel_surface;

/// One mesh of the builtin corpus with the topology it is built to have.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltinMesh {
    /// Unique, file-name safe (`[a-z0-9_]`).
    pub name: String,
    pub mesh: Mesh,
    /// The generator family (`sphere`, `torus`, ...), one per source file.
    pub family: &'static str,
    /// Every edge has exactly two faces (no boundary).
    pub closed: bool,
    /// Sum of the genera of the components (0 for spheres, 1 per torus handle).
    pub genus: u32,
    /// Connected components (through shared vertices).
    pub components: u32,
}

impl BuiltinMesh {
    pub(crate) fn new(name: impl Into<String>, family: &'static str, mesh: Mesh, closed: bool, genus: u32, components: u32) -> Self {
        BuiltinMesh { name: name.into(), mesh, family, closed, genus, components }
    }
}

// ---------------------------------------------------------------------------------------------
// Construction helpers shared by the families.

/// Incremental indexed-mesh construction.
#[derive(Default)]
pub(crate) struct Builder {
    pub mesh: Mesh,
}

impl Builder {
    pub fn vertex(&mut self, p: [f64; 3]) -> u32 {
        self.mesh.positions.push(p);
        (self.mesh.positions.len() - 1) as u32
    }
    pub fn tri(&mut self, a: u32, b: u32, c: u32) {
        self.mesh.faces.push([a, b, c]);
    }
    /// Quad `a b c d` in counter-clockwise order (seen from the side the normal points to).
    pub fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.tri(a, b, c);
        self.tri(a, c, d);
    }
}

/// Surface of revolution about +z. `profile` is a list of `(r, z)` points; a point with `r == 0`
/// becomes a single pole vertex, so a profile that starts and ends on the axis gives a closed
/// surface and one ending at `r > 0` leaves that ring as an open boundary. With `loop_profile` the
/// last point connects back to the first (a torus-like tube; then no point may be on the axis).
/// Outward normals when the profile runs counter-clockwise in the (r, z) half-plane, i.e. upwards
/// on its outer side.
pub(crate) fn revolve(profile: &[[f64; 2]], segments: usize, loop_profile: bool) -> Mesh {
    let mut b = Builder::default();
    let rings: Vec<Vec<u32>> = profile
        .iter()
        .map(|&[r, z]| {
            if r == 0.0 {
                vec![b.vertex([0.0, 0.0, z])]
            } else {
                (0..segments)
                    .map(|j| {
                        let t = std::f64::consts::TAU * j as f64 / segments as f64;
                        b.vertex([r * t.cos(), r * t.sin(), z])
                    })
                    .collect()
            }
        })
        .collect();
    let n = rings.len();
    let pairs = if loop_profile { n } else { n - 1 };
    for i in 0..pairs {
        let (lo, hi) = (&rings[i], &rings[(i + 1) % n]);
        for j in 0..segments {
            let k = (j + 1) % segments;
            match (lo.len(), hi.len()) {
                (1, 1) => {}
                (1, _) => b.tri(lo[0], hi[k], hi[j]),
                (_, 1) => b.tri(lo[j], lo[k], hi[0]),
                _ => b.quad(lo[j], lo[k], hi[k], hi[j]),
            }
        }
    }
    b.mesh
}

/// Signed volume (divergence theorem); positive for a closed mesh with outward normals.
pub fn signed_volume(m: &Mesh) -> f64 {
    m.faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| m.positions[i as usize]);
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0
        })
        .sum()
}

/// Flips every face when the signed volume is negative. Only for closed, consistently oriented
/// meshes built with a handedness that is awkward to predict (Frenet frames of knots).
pub(crate) fn orient_outward(mut m: Mesh) -> Mesh {
    if signed_volume(&m) < 0.0 {
        for f in &mut m.faces {
            f.swap(1, 2);
        }
    }
    m
}

/// Applies `f` to every position.
pub(crate) fn map_positions(mut m: Mesh, f: impl Fn([f64; 3]) -> [f64; 3]) -> Mesh {
    for p in &mut m.positions {
        *p = f(*p);
    }
    m
}

pub(crate) fn translate(m: Mesh, t: [f64; 3]) -> Mesh {
    map_positions(m, |p| [p[0] + t[0], p[1] + t[1], p[2] + t[2]])
}

pub(crate) fn scale(m: Mesh, s: [f64; 3]) -> Mesh {
    map_positions(m, |p| [p[0] * s[0], p[1] * s[1], p[2] * s[2]])
}

/// Rotation about the x axis by `a` radians (orientation-preserving).
pub(crate) fn rotate_x(m: Mesh, a: f64) -> Mesh {
    let (s, c) = a.sin_cos();
    map_positions(m, |p| [p[0], c * p[1] - s * p[2], s * p[1] + c * p[2]])
}

/// Concatenates meshes (indices offset); no vertex is shared between the parts.
pub(crate) fn merge(parts: impl IntoIterator<Item = Mesh>) -> Mesh {
    let mut out = Mesh::default();
    for p in parts {
        let base = out.positions.len() as u32;
        out.positions.extend(p.positions);
        out.faces.extend(p.faces.into_iter().map(|f| f.map(|i| i + base)));
    }
    out
}

/// Midpoint subdivision of every triangle into four, sharing edge midpoints.
pub(crate) fn subdivide(m: &Mesh) -> Mesh {
    let mut positions = m.positions.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(m.faces.len() * 2);
    let mut midpoint = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
        let key = (a.min(b), a.max(b));
        *mid.entry(key).or_insert_with(|| {
            let (p, q) = (positions[a as usize], positions[b as usize]);
            positions.push([0, 1, 2].map(|k| 0.5 * (p[k] + q[k])));
            (positions.len() - 1) as u32
        })
    };
    let mut faces = Vec::with_capacity(m.faces.len() * 4);
    for &[a, b, c] in &m.faces {
        let ab = midpoint(a, b, &mut positions);
        let bc = midpoint(b, c, &mut positions);
        let ca = midpoint(c, a, &mut positions);
        faces.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh::new(positions, faces)
}

pub(crate) fn normalize3(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    /// Undirected edge → (faces using it, net direction count). Computed by index only.
    fn edge_stats(m: &Mesh) -> HashMap<(u32, u32), (u32, i32)> {
        let mut e: HashMap<(u32, u32), (u32, i32)> = HashMap::new();
        for f in &m.faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let s = e.entry((a.min(b), a.max(b))).or_default();
                s.0 += 1;
                s.1 += if a < b { 1 } else { -1 };
            }
        }
        e
    }

    fn vertex_components(m: &Mesh) -> u32 {
        let mut parent: Vec<u32> = (0..m.positions.len() as u32).collect();
        fn find(p: &mut [u32], mut x: u32) -> u32 {
            while p[x as usize] != x {
                p[x as usize] = p[p[x as usize] as usize];
                x = p[x as usize];
            }
            x
        }
        for f in &m.faces {
            for k in 1..3 {
                let (a, b) = (find(&mut parent, f[0]), find(&mut parent, f[k]));
                parent[a as usize] = b;
            }
        }
        let used: HashSet<u32> = m.faces.iter().flatten().copied().collect();
        let roots: HashSet<u32> = used.iter().map(|&v| find(&mut parent, v)).collect();
        roots.len() as u32
    }

    #[test]
    fn corpus_size_names_and_spread() {
        let c = corpus();
        assert!(c.len() >= 48, "only {} meshes", c.len());
        let names: HashSet<&str> = c.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names.len(), c.len(), "names not unique");
        for b in &c {
            assert!(b.name.bytes().all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == b'_'), "{}", b.name);
            let n = b.mesh.faces.len();
            assert!((100..=8000).contains(&n), "{} has {n} faces", b.name);
            b.mesh.validate().unwrap();
        }
        let faces: Vec<usize> = c.iter().map(|b| b.mesh.faces.len()).collect();
        let bucket = |lo: usize, hi: usize| faces.iter().filter(|&&n| n >= lo && n < hi).count();
        assert!(bucket(100, 400) >= 6, "small: {}", bucket(100, 400));
        assert!(bucket(400, 1600) >= 10, "medium: {}", bucket(400, 1600));
        assert!(bucket(1600, 4000) >= 8, "large: {}", bucket(1600, 4000));
        assert!(bucket(4000, 8001) >= 5, "very large: {}", bucket(4000, 8001));
        assert!(c.iter().filter(|b| b.closed).count() >= 20);
        assert!(c.iter().filter(|b| !b.closed).count() >= 8);
        assert!(c.iter().filter(|b| b.genus > 0).count() >= 8);
        assert!(c.iter().filter(|b| b.components > 1).count() >= 4);
        assert!(c.iter().filter(|b| b.family == "blob").count() >= 4);
        let families: HashSet<&str> = c.iter().map(|b| b.family).collect();
        assert!(families.len() >= 11);
    }

    #[test]
    fn corpus_is_deterministic() {
        assert_eq!(corpus(), corpus());
        // Also across threads: nothing may depend on thread-local state.
        let other = std::thread::spawn(corpus).join().unwrap();
        assert_eq!(corpus(), other);
    }

    #[test]
    fn declared_topology_holds() {
        for b in corpus() {
            let m = &b.mesh;
            let edges = edge_stats(m);
            let boundary = edges.values().filter(|s| s.0 == 1).count();
            let nonmanifold = edges.values().filter(|s| s.0 > 2).count();
            assert_eq!(nonmanifold, 0, "{}: non-manifold edges", b.name);
            // Consistent orientation: an interior edge is used once in each direction.
            let misoriented = edges.values().filter(|s| s.0 == 2 && s.1 != 0).count();
            assert_eq!(misoriented, 0, "{}: inconsistently oriented edges", b.name);
            let degenerate = m.faces.iter().filter(|f| f[0] == f[1] || f[1] == f[2] || f[0] == f[2]).count();
            assert_eq!(degenerate, 0, "{}", b.name);
            let used: HashSet<u32> = m.faces.iter().flatten().copied().collect();
            assert_eq!(used.len(), m.positions.len(), "{}: unreferenced vertices", b.name);
            assert_eq!(vertex_components(m), b.components, "{}: components", b.name);
            if b.closed {
                assert_eq!(boundary, 0, "{}: closed but has boundary edges", b.name);
                let chi = m.positions.len() as i64 - edges.len() as i64 + m.faces.len() as i64;
                assert_eq!(chi, 2 * b.components as i64 - 2 * b.genus as i64, "{}: Euler characteristic", b.name);
                if b.genus > 0 && b.components == 1 {
                    assert!(chi <= 0, "{}", b.name);
                }
                assert!(signed_volume(m) > 0.0, "{}: normals point inwards", b.name);
            } else {
                assert!(boundary > 0, "{}: declared open but has no boundary", b.name);
            }
        }
    }

    #[test]
    fn write_corpus_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let paths = write_corpus(dir.path()).unwrap();
        let c = corpus();
        assert_eq!(paths.len(), c.len());
        for (p, b) in paths.iter().zip(&c).step_by(7) {
            let l = crate::io::load(p).unwrap();
            assert_eq!(l.geometry, crate::Geometry::Mesh(b.mesh.clone()), "{}", b.name);
        }
    }
}
