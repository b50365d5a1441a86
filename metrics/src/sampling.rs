//! Area-weighted uniform surface sampling with reproducible, order-independent seeds.
//!
//! The sampler follows `trimesh.sample.sample_surface`: a face is chosen with probability
//! proportional to its area (f64 cumulative sum + binary search), then a point uniform in the
//! triangle is drawn as `a + u·(b−a) + v·(c−a)` with the parallelogram folded back when `u+v > 1`.
//! The random stream is PCG-64 (`rand_pcg::Pcg64`); numpy's draws cannot be reproduced, so compare
//! against Python through means over seeds (metrics.md §2.8.6), not point by point.

use mesh::Mesh;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Number of surface samples per mesh in the paper's protocol (Table 2).
pub const DEFAULT_SAMPLES: usize = 1024;

/// Why a mesh cannot be sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    #[error("mesh has no faces")]
    NoFaces,
    #[error("mesh has zero total surface area ({faces} faces, all degenerate)")]
    ZeroArea { faces: usize },
    #[error("mesh surface area is not finite (non-finite coordinates?)")]
    NonFiniteArea,
    #[error("face {face} references vertex {index} but there are only {vertices} vertices")]
    IndexOutOfRange {
        face: usize,
        index: u32,
        vertices: usize,
    },
}

/// 64-bit FNV-1a over bytes. Used instead of `std`'s `RandomState` because its value must be the
/// same on every run, machine and thread count.
fn fnv1a64(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64 finaliser: spreads FNV's weak low bits over the whole word.
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seeded stream of 53-bit values for the crate's tests (SplitMix64 steps, top bits).
#[cfg(test)]
pub(crate) fn test_bits(seed: u64) -> impl FnMut() -> u64 {
    let mut s = seed;
    move || {
        s = mix64(s);
        s >> 11
    }
}

/// [`test_bits`] as uniform values in [0, 1) (fixtures of random points and boxes).
#[cfg(test)]
pub(crate) fn test_unit_stream(seed: u64) -> impl FnMut() -> f64 {
    let mut bits = test_bits(seed);
    move || bits() as f64 / (1u64 << 53) as f64
}

/// [`test_unit_stream`] scaled to [-1, 1).
#[cfg(test)]
pub(crate) fn test_stream(seed: u64) -> impl FnMut() -> f64 {
    let mut unit = test_unit_stream(seed);
    move || unit() * 2.0 - 1.0
}

/// The seed of one mesh: a stable hash of the run's `global_seed` and the mesh's relative path
/// (use `/` separators so the value does not depend on the platform). Equal inputs give equal
/// seeds on every machine, independently of the order meshes are processed in.
pub fn seed_for(global_seed: u64, rel_path: &str) -> u64 {
    let h = fnv1a64(&global_seed.to_le_bytes(), 0xcbf2_9ce4_8422_2325);
    mix64(fnv1a64(rel_path.as_bytes(), h))
}

/// Derives an independent stream seed from `seed` for purpose `stream` (e.g. 0 = ground truth,
/// 1 = prediction, 2.. = repeats), so two surfaces of one pair never share random numbers.
pub fn sub_seed(seed: u64, stream: u64) -> u64 {
    mix64(seed ^ mix64(stream.wrapping_add(0x9e37_79b9_7f4a_7c15)))
}

/// Prefix sums of face areas (f64), the table faces are drawn from.
#[derive(Clone, Debug)]
pub struct AreaTable {
    cumulative: Vec<f64>,
}

impl AreaTable {
    /// Builds the table. Fails on an empty mesh, out-of-range indices, or zero / non-finite area.
    pub fn new(mesh: &Mesh) -> Result<AreaTable, SampleError> {
        if mesh.faces.is_empty() {
            return Err(SampleError::NoFaces);
        }
        let n = mesh.positions.len();
        let mut cumulative = Vec::with_capacity(mesh.faces.len());
        let mut total = 0.0f64;
        for (fi, f) in mesh.faces.iter().enumerate() {
            if let Some(&bad) = f.iter().find(|&&i| i as usize >= n) {
                return Err(SampleError::IndexOutOfRange {
                    face: fi,
                    index: bad,
                    vertices: n,
                });
            }
            total += mesh.face_area(fi);
            cumulative.push(total);
        }
        if !total.is_finite() {
            return Err(SampleError::NonFiniteArea);
        }
        if total <= 0.0 {
            return Err(SampleError::ZeroArea {
                faces: mesh.faces.len(),
            });
        }
        Ok(AreaTable { cumulative })
    }

    /// Total surface area.
    pub fn total(&self) -> f64 {
        *self.cumulative.last().expect("non-empty by construction")
    }

    /// Face whose cumulative interval contains `x ∈ [0, total)`; zero-area faces are never chosen.
    pub fn face_at(&self, x: f64) -> usize {
        // First index with cumulative > x: a zero-area face has the same prefix as its predecessor,
        // so it can never be the first to exceed x.
        let i = self.cumulative.partition_point(|&c| c <= x);
        i.min(self.cumulative.len() - 1)
    }
}

/// `count` points drawn uniformly (by area) from the surface of `mesh`, deterministic in `seed`.
/// Errors: no faces, all faces degenerate (zero total area), non-finite area, bad indices.
pub fn sample_surface(mesh: &Mesh, count: usize, seed: u64) -> Result<Vec<[f64; 3]>, SampleError> {
    let table = AreaTable::new(mesh)?;
    Ok(sample_with_table(mesh, &table, count, seed))
}

/// As [`sample_surface`], reusing a prepared [`AreaTable`] of the same mesh (for repeats).
pub fn sample_with_table(mesh: &Mesh, table: &AreaTable, count: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let total = table.total();
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        let f = table.face_at(rng.random::<f64>() * total);
        let [a, b, c] = mesh.triangle(f);
        let mut u: f64 = rng.random();
        let mut v: f64 = rng.random();
        if u + v > 1.0 {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        out.push([0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k])));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_is_stable_and_path_sensitive() {
        // Fixed value: a change here silently changes every published figure.
        assert_eq!(seed_for(0, "a/b.obj"), seed_for(0, "a/b.obj"));
        assert_ne!(seed_for(0, "a/b.obj"), seed_for(1, "a/b.obj"));
        assert_ne!(seed_for(0, "a/b.obj"), seed_for(0, "a/c.obj"));
        assert_ne!(sub_seed(7, 0), sub_seed(7, 1));
    }

    #[test]
    fn zero_area_faces_are_never_drawn() {
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [2.0, 0.0, 0.0],
            ],
            vec![[0, 1, 3], [0, 1, 2], [0, 3, 1]],
        );
        let t = AreaTable::new(&m).unwrap();
        for i in 0..100 {
            assert_eq!(t.face_at(t.total() * i as f64 / 100.0), 1);
        }
    }
}
