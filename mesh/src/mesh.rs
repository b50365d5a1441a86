//! The in-memory mesh types shared by every crate.

use serde::{Deserialize, Serialize};

/// A triangle mesh exactly as loaded: f64 positions and u32 triangles. No welding or cleanup is
/// implied; indices are guaranteed in range by the loaders (`Mesh::validate` checks it).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
}

/// A set of points (a condition point cloud, or a PLY without faces).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointCloud {
    pub points: Vec<[f64; 3]>,
}

/// What a file holds: a surface or only points.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    Mesh(Mesh),
    Points(PointCloud),
}

impl Geometry {
    /// Positions of either kind (mesh vertices or cloud points).
    pub fn positions(&self) -> &[[f64; 3]] {
        match self {
            Geometry::Mesh(m) => &m.positions,
            Geometry::Points(p) => &p.points,
        }
    }
}

/// A mesh on an integer grid with `levels` values per axis (coordinates in `0..levels`, x,y,z order).
/// This is what tokenizers encode and decoders give back.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct QuantizedMesh {
    pub levels: u32,
    pub vertices: Vec<[u32; 3]>,
    pub faces: Vec<[u32; 3]>,
}

/// Axis-aligned bounding box in f64.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    /// Box of the given points; `None` for an empty slice.
    pub fn of_points(points: &[[f64; 3]]) -> Option<Aabb> {
        let first = *points.first()?;
        let mut b = Aabb { min: first, max: first };
        for p in points {
            for (k, &c) in p.iter().enumerate() {
                b.min[k] = b.min[k].min(c);
                b.max[k] = b.max[k].max(c);
            }
        }
        Some(b)
    }
    /// `(min + max) / 2` per axis, in the operation order the Python references use.
    pub fn center(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| (self.min[k] + self.max[k]) / 2.0)
    }
    pub fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.max[k] - self.min[k])
    }
    /// Whether the box's extent or centre is not finite although its corners are (coordinates
    /// near ±f64::MAX: `max − min` or `min + max` overflows). Every normalisation refuses such a
    /// box with its own "coordinates overflow" error instead of collapsing the mesh.
    pub fn overflows(&self) -> bool {
        !(self.extent().iter().chain(self.center().iter()).all(|c| c.is_finite()))
    }
    pub fn longest_side(&self) -> f64 {
        let e = self.extent();
        e[0].max(e[1]).max(e[2])
    }
    pub fn diagonal(&self) -> f64 {
        let e = self.extent();
        (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
    }
}

impl Mesh {
    pub fn new(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Self {
        Mesh { positions, faces }
    }
    /// Bounding box of the vertices (referenced or not); `None` when there are no vertices.
    pub fn aabb(&self) -> Option<Aabb> {
        Aabb::of_points(&self.positions)
    }
    /// The three corner positions of face `f`.
    pub fn triangle(&self, f: usize) -> [[f64; 3]; 3] {
        self.faces[f].map(|i| self.positions[i as usize])
    }
    /// Area of face `f` (half the cross-product norm, in f64).
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.triangle(f);
        triangle_area(a, b, c)
    }
    /// Checks the invariants loaders guarantee: every index in range, every coordinate finite.
    /// Returns a human-readable description of the first violation.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.positions.len() as u64;
        for (i, p) in self.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(format!("vertex {i} has a non-finite coordinate {p:?}"));
            }
        }
        for (i, f) in self.faces.iter().enumerate() {
            if let Some(bad) = f.iter().find(|&&v| v as u64 >= n) {
                return Err(format!("face {i} references vertex {bad}, but there are only {n} vertices"));
            }
        }
        Ok(())
    }
}

/// Area of a triangle in f64.
pub fn triangle_area(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let x = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
}

impl QuantizedMesh {
    /// Bin centres of the grid mapped into `[lo, hi]`: `lo + (q + 0.5) / levels * (hi - lo)`.
    pub fn dequantize(&self, lo: f64, hi: f64) -> Mesh {
        let n = self.levels as f64;
        let positions = self
            .vertices
            .iter()
            .map(|q| q.map(|c| lo + (c as f64 + 0.5) / n * (hi - lo)))
            .collect();
        Mesh { positions, faces: self.faces.clone() }
    }
    /// The faces as corner coordinates, the form decoders return and round trips compare.
    pub fn face_coords(&self) -> Vec<[[u32; 3]; 3]> {
        self.faces.iter().map(|f| f.map(|i| self.vertices[i as usize])).collect()
    }
}
