//! Seeded surface samples with their face normals, for the presets of `meshbench eval
//! --protocol`. The draw is meshbench's area-weighted sampler ([`crate::sampling`]: a face ∝ area,
//! then a uniform point of it), so every preset gets the same *distribution* as the peer's sampler
//! (trimesh, Open3D and PyTorch3D all sample uniformly by area) with reproducible draws; the peers'
//! unseeded draws cannot be reproduced (protocols.md §8.3).

use mesh::Mesh;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::sampling::{AreaTable, SampleError};

/// Sample points and their unit face normals, index for index.
pub type PointsWithNormals = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// `count` points of `mesh` and the unit normal `(v1−v0)×(v2−v0)/‖·‖` of the face each lies on
/// (trimesh's `face_normals`; a zero-area face is never drawn). Deterministic in `seed`.
pub fn sample_with_normals(
    mesh: &Mesh,
    count: usize,
    seed: u64,
) -> Result<PointsWithNormals, SampleError> {
    let table = AreaTable::new(mesh)?;
    let mut rng = Pcg64::seed_from_u64(seed);
    let total = table.total();
    let (mut points, mut normals) = (Vec::with_capacity(count), Vec::with_capacity(count));
    for _ in 0..count {
        let f = table.face_at(rng.random::<f64>() * total);
        let [a, b, c] = mesh.triangle(f);
        let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
        if u + v > 1.0 {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        points.push([0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k])));
        let (e1, e2) = (
            [0, 1, 2].map(|k| b[k] - a[k]),
            [0, 1, 2].map(|k| c[k] - a[k]),
        );
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        normals.push(if len > 0.0 {
            n.map(|x| x / len)
        } else {
            [0.0; 3]
        });
    }
    Ok((points, normals))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_lie_on_their_face_with_its_normal() {
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.0, 0.0, 2.0],
            ],
            vec![[0, 1, 2], [0, 3, 1]],
        );
        let (p, n) = sample_with_normals(&m, 200, 7).unwrap();
        for (q, nn) in p.iter().zip(&n) {
            if q[2] == 0.0 {
                assert_eq!(*nn, [0.0, 0.0, 1.0]);
            } else {
                assert_eq!(q[1], 0.0);
                assert_eq!(*nn, [0.0, 1.0, 0.0]);
            }
        }
        assert_eq!(
            sample_with_normals(&m, 50, 7).unwrap(),
            sample_with_normals(&m, 50, 7).unwrap()
        );
    }
}
