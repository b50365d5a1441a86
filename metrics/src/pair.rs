//! The eval pair protocol on meshes in memory: one ground truth scored against one or more
//! predictions, with the figures of one `meshbench eval` row (CD/HD with their spread over
//! repeats, the noise floor, the defect check of the prediction, the missing-parts proxy).
//!
//! This is the protocol of `harness/src/eval/rows.rs` without files, method names or sample
//! dumps, so a library caller (the Python package) gets the same numbers as the CLI: the Python
//! tests compare [`evaluate_pair`] with the rows `meshbench eval` writes on the builtin corpus.
//!
//! Seeds: `pair_seed` is the caller's (the CLI uses `sampling::seed_for(seed, stem)`). Streams
//! inside a pair: 0 = ground truth, 1 = prediction, 2 = ground truth again (noise floor); with
//! `repeats > 1` repeat `i` draws from `sub_seed(pair_seed, 100 + i)` instead of `pair_seed`,
//! and the proxy uses the repeat-0 ground-truth samples.
//!
//! Ground-truth point clouds: their (normalised) points are the ground-truth samples of every
//! repeat; there is no noise floor and no ground-truth defect check.

use mesh::{Aabb, Geometry, Mesh};
use serde::{Deserialize, Serialize};

use crate::check::{check_mesh_with, CheckOptions, CheckReport};
use crate::distance::{chamfer_hausdorff, CdHd, Normalization, PreparedSurface};
use crate::intersection::SiMode;
use crate::parts::{missing_parts, tau_for, MissingPartsOptions};
use crate::sampling::{sub_seed, DEFAULT_SAMPLES};
use crate::topology::TopologyOptions;

/// Everything a pair evaluation depends on (the `meshbench eval` options).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairOptions {
    pub samples: usize,
    pub repeats: usize,
    pub normalization: Normalization,
    pub si_mode: SiMode,
    pub missing: MissingPartsOptions,
}

impl Default for PairOptions {
    fn default() -> Self {
        PairOptions {
            samples: DEFAULT_SAMPLES,
            repeats: 1,
            normalization: Normalization::PAPER,
            si_mode: SiMode::Meshlab,
            missing: MissingPartsOptions::default(),
        }
    }
}

impl PairOptions {
    /// The defect check run on both sides: the given SI mode, exact-position weld.
    pub fn check_options(&self) -> CheckOptions {
        CheckOptions { mode: self.si_mode, topology: TopologyOptions::default(), ..CheckOptions::default() }
    }
}

/// A ground truth prepared once and scored against any number of predictions.
pub struct GroundTruth {
    /// `mesh` or `points`.
    pub kind: &'static str,
    /// Per repeat: the ground-truth samples (normalised).
    pub samples: Vec<Vec<[f64; 3]>>,
    /// Noise floor (mesh ground truths): mean CD and HD over the repeats of the ground truth
    /// against a fresh sample of itself.
    pub noise: Option<(f64, f64)>,
    pub check: Option<CheckReport>,
    /// Absolute missing-parts threshold τ.
    pub tau: f64,
}

/// The figures of one scored pair; every field of a `meshbench eval` row that is not a name.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PairScore {
    pub gt_kind: String,
    pub seed: u64,
    pub pred_faces: usize,
    pub cd: f64,
    pub hd: f64,
    pub cd_ab: f64,
    pub cd_ba: f64,
    pub hd_ab: f64,
    pub hd_ba: f64,
    /// Spread over the repeats (0 with one repeat).
    pub cd_std: f64,
    pub hd_std: f64,
    pub noise_cd: Option<f64>,
    pub noise_hd: Option<f64>,
    pub boundary_edges: usize,
    pub boundary_loops: usize,
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    pub self_intersecting_faces: usize,
    pub missing_fraction: f64,
    pub missing_part: bool,
    pub has_holes: bool,
    pub has_self_intersections: bool,
    /// Paper's sense (Table S1): no hole, no self-intersecting face, no missing part.
    pub manifold: bool,
    /// Topological sense: no non-manifold edge or vertex.
    pub two_manifold: bool,
    pub gt_boundary_edges: Option<usize>,
    pub gt_self_intersecting_faces: Option<usize>,
    pub tau: f64,
}

/// The stream seed of repeat `i` (module docs).
fn repeat_seed(pair_seed: u64, repeats: usize, i: usize) -> u64 {
    if repeats <= 1 {
        pair_seed
    } else {
        sub_seed(pair_seed, 100 + i as u64)
    }
}

/// Mean and population standard deviation.
fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt(),
    )
}

fn normalise_cloud(
    points: &[[f64; 3]],
    norm: Normalization,
) -> Result<(Vec<[f64; 3]>, f64), String> {
    let b = Aabb::of_points(points).ok_or("ground-truth point cloud is empty")?;
    if !points.iter().flatten().all(|c| c.is_finite()) {
        return Err("ground-truth point cloud has a non-finite coordinate".into());
    }
    match norm {
        Normalization::None => Ok((points.to_vec(), b.longest_side())),
        Normalization::LongestSide(target) => {
            let l = b.longest_side();
            if l.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(
                    "ground-truth point cloud is a single point; it cannot be normalised".into(),
                );
            }
            let c = b.center();
            let s = target / l;
            Ok((
                points
                    .iter()
                    .map(|p| [0, 1, 2].map(|k| (p[k] - c[k]) * s))
                    .collect(),
                target,
            ))
        }
    }
}

/// Prepares a ground truth (module docs). Errors name what is wrong (zero area, empty cloud, …).
pub fn ground_truth(
    geometry: &Geometry,
    opts: &PairOptions,
    pair_seed: u64,
) -> Result<GroundTruth, String> {
    let k = opts.repeats.max(1);
    match geometry {
        Geometry::Mesh(m) => {
            m.validate()?;
            let g = PreparedSurface::new(m, opts.normalization).map_err(|e| e.to_string())?;
            let samples: Vec<Vec<[f64; 3]>> = (0..k)
                .map(|i| g.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 0)))
                .collect();
            let mut cds = Vec::with_capacity(k);
            let mut hds = Vec::with_capacity(k);
            for (i, gs) in samples.iter().enumerate() {
                let again = g.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 2));
                let r = chamfer_hausdorff(gs, &again).map_err(|e| e.to_string())?;
                cds.push(r.cd);
                hds.push(r.hd);
            }
            let tau = tau_for(m, opts.normalization, opts.missing.tau_fraction)
                .map_err(|e| e.to_string())?;
            Ok(GroundTruth {
                kind: "mesh",
                samples,
                noise: Some((mean_std(&cds).0, mean_std(&hds).0)),
                check: Some(check_mesh_with(m, &opts.check_options())),
                tau,
            })
        }
        Geometry::Points(p) => {
            let (pts, side) = normalise_cloud(&p.points, opts.normalization)?;
            Ok(GroundTruth {
                kind: "points",
                samples: vec![pts; k],
                noise: None,
                check: None,
                tau: opts.missing.tau_fraction * side,
            })
        }
    }
}

/// Scores one prediction against a prepared ground truth (`pair_seed` as given to
/// [`ground_truth`]). Errors: invalid mesh, zero area, a bounding box that is a single point.
pub fn score(
    gt: &GroundTruth,
    pred: &Mesh,
    opts: &PairOptions,
    pair_seed: u64,
) -> Result<PairScore, String> {
    pred.validate()?;
    let k = opts.repeats.max(1);
    let check = check_mesh_with(pred, &opts.check_options());
    let p = PreparedSurface::new(pred, opts.normalization).map_err(|e| e.to_string())?;
    let mut runs: Vec<CdHd> = Vec::with_capacity(k);
    for (i, gs) in gt.samples.iter().enumerate() {
        let ps = p.sample(opts.samples, sub_seed(repeat_seed(pair_seed, k, i), 1));
        runs.push(chamfer_hausdorff(gs, &ps).map_err(|e| e.to_string())?);
    }
    let mp = missing_parts(&gt.samples[0], p.mesh(), gt.tau, opts.missing.threshold)
        .map_err(|e| e.to_string())?;
    let pick = |f: fn(&CdHd) -> f64| mean_std(&runs.iter().map(f).collect::<Vec<_>>());
    let (cd, cd_std) = pick(|r| r.cd);
    let (hd, hd_std) = pick(|r| r.hd);
    Ok(PairScore {
        gt_kind: gt.kind.to_string(),
        seed: pair_seed,
        pred_faces: pred.faces.len(),
        cd,
        hd,
        cd_ab: pick(|r| r.cd_ab).0,
        cd_ba: pick(|r| r.cd_ba).0,
        hd_ab: pick(|r| r.hd_ab).0,
        hd_ba: pick(|r| r.hd_ba).0,
        cd_std,
        hd_std,
        noise_cd: gt.noise.map(|n| n.0),
        noise_hd: gt.noise.map(|n| n.1),
        boundary_edges: check.boundary_edges,
        boundary_loops: check.boundary_loops,
        non_manifold_edges: check.non_manifold_edges,
        non_manifold_vertices: check.non_manifold_vertices,
        self_intersecting_faces: check.self_intersecting_faces,
        missing_fraction: mp.fraction,
        missing_part: mp.flagged,
        has_holes: check.has_holes(),
        has_self_intersections: check.has_self_intersections(),
        manifold: !check.has_holes() && !check.has_self_intersections() && !mp.flagged,
        two_manifold: check.two_manifold,
        gt_boundary_edges: gt.check.as_ref().map(|c| c.boundary_edges),
        gt_self_intersecting_faces: gt.check.as_ref().map(|c| c.self_intersecting_faces),
        tau: gt.tau,
    })
}

/// [`ground_truth`] then [`score`]: one pair.
pub fn evaluate_pair(
    gt: &Geometry,
    pred: &Mesh,
    opts: &PairOptions,
    pair_seed: u64,
) -> Result<PairScore, String> {
    let g = ground_truth(gt, opts, pair_seed).map_err(|e| format!("ground truth: {e}"))?;
    score(&g, pred, opts, pair_seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn octahedron(scale: f64) -> Mesh {
        let p = [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let f = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        Mesh {
            positions: p.iter().map(|q| q.map(|c| c * scale)).collect(),
            faces: f,
        }
    }

    #[test]
    fn a_scaled_copy_scores_like_the_noise_floor_and_is_clean() {
        let opts = PairOptions::default();
        let gt = Geometry::Mesh(octahedron(1.0));
        let s = evaluate_pair(&gt, &octahedron(3.0), &opts, 7).unwrap();
        // Each side is normalised on its own box, so a scaled copy is the same surface.
        let g = ground_truth(&gt, &opts, 7).unwrap();
        let again = score(&g, &octahedron(1.0), &opts, 7).unwrap();
        assert_eq!(s.cd, again.cd);
        assert!(s.manifold && s.two_manifold && !s.missing_part);
        assert_eq!(
            (s.boundary_edges, s.self_intersecting_faces, s.pred_faces),
            (0, 0, 8)
        );
        assert_eq!(s.cd_std, 0.0);
        assert!(s.noise_cd.unwrap() > 0.0 && s.tau > 0.0);
    }

    #[test]
    fn repeats_spread_and_point_cloud_ground_truths() {
        let opts = PairOptions {
            repeats: 3,
            ..Default::default()
        };
        let s =
            evaluate_pair(&Geometry::Mesh(octahedron(1.0)), &octahedron(1.0), &opts, 1).unwrap();
        assert!(s.cd_std > 0.0);
        let cloud = mesh::PointCloud {
            points: octahedron(1.0).positions,
        };
        let s = evaluate_pair(
            &Geometry::Points(cloud),
            &octahedron(1.0),
            &PairOptions::default(),
            1,
        )
        .unwrap();
        assert_eq!(
            (s.gt_kind.as_str(), s.noise_cd, s.gt_boundary_edges),
            ("points", None, None)
        );
        let empty = Geometry::Points(mesh::PointCloud { points: vec![] });
        assert!(evaluate_pair(&empty, &octahedron(1.0), &opts, 1)
            .unwrap_err()
            .contains("empty"));
    }
}
