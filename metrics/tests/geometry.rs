//! Sampling, Chamfer / Hausdorff, normalisation and the missing-parts proxy on hand-built cases.

mod common;

use common::cube;
use mesh::Mesh;
use metrics::distance::{
    chamfer_hausdorff, directed, mesh_cd_hd, noise_floor, normalize_mesh, repeats, CdHdOptions,
    DistanceError, Normalization,
};
use metrics::parts::{missing_parts, missing_parts_to_samples};
use metrics::sampling::{sample_surface, seed_for, SampleError};

fn grid(n: usize) -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                p.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    p
}

#[test]
fn identical_sets_score_zero() {
    let p = grid(5);
    let r = chamfer_hausdorff(&p, &p).unwrap();
    assert_eq!(
        (r.cd, r.hd, r.cd_ab, r.cd_ba, r.hd_ab, r.hd_ba),
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    );
}

#[test]
fn translated_copy_without_normalisation() {
    // Spacing 1, shift of length 0.3 < 0.5: every point's nearest neighbour is its own copy.
    let p = grid(4);
    let t = [0.1, 0.2, 0.2];
    let q: Vec<[f64; 3]> = p
        .iter()
        .map(|a| [a[0] + t[0], a[1] + t[1], a[2] + t[2]])
        .collect();
    let r = chamfer_hausdorff(&p, &q).unwrap();
    assert!((r.hd - 0.3).abs() < 1e-12, "{r:?}");
    assert!(
        (r.cd - 0.6).abs() < 1e-12,
        "CD is the sum of both directed means: {r:?}"
    );
    assert!((r.hd_ab - r.hd_ba).abs() < 1e-12);
}

#[test]
fn directed_distances_are_asymmetric() {
    let a = vec![[0.0, 0.0, 0.0]];
    let b = vec![[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
    let ab = directed(&a, &b).unwrap();
    let ba = directed(&b, &a).unwrap();
    assert_eq!((ab.mean, ab.max), (0.0, 0.0));
    assert_eq!((ba.mean, ba.max), (1.5, 3.0));
    let r = chamfer_hausdorff(&a, &b).unwrap();
    assert_eq!((r.cd, r.hd), (1.5, 3.0));
}

#[test]
fn normalisation_removes_translation_and_scale() {
    let gt = cube([0.0; 3]);
    let moved = Mesh::new(
        gt.positions
            .iter()
            .map(|p| [p[0] * 4.0 - 3.5, p[1] * 4.0 + 10.25, p[2] * 4.0 + 0.5])
            .collect(),
        gt.faces.clone(),
    );
    let opts = CdHdOptions::default();
    let same = mesh_cd_hd(&gt, &gt, &opts, 42).unwrap();
    let other = mesh_cd_hd(&gt, &moved, &opts, 42).unwrap();
    for (x, y) in [
        (same.cd, other.cd),
        (same.hd, other.hd),
        (same.cd_ab, other.cd_ab),
        (same.hd_ba, other.hd_ba),
    ] {
        assert!((x - y).abs() < 1e-12, "{same:?} vs {other:?}");
    }
    let n = normalize_mesh(&moved, Normalization::PAPER).unwrap();
    let b = n.aabb().unwrap();
    assert!((b.longest_side() - 1.9).abs() < 1e-12);
    assert!(b.center().iter().all(|c| c.abs() < 1e-12));
    // without normalisation the moved copy is far away
    let raw = mesh_cd_hd(
        &gt,
        &moved,
        &CdHdOptions {
            normalization: Normalization::None,
            ..opts
        },
        42,
    )
    .unwrap();
    assert!(raw.hd > 5.0);
}

#[test]
fn unreferenced_vertices_do_not_move_the_box() {
    let mut m = cube([0.0; 3]);
    m.positions.push([100.0, 100.0, 100.0]);
    let n = normalize_mesh(&m, Normalization::UNIT).unwrap();
    assert!((n.positions[7][0] - 0.5).abs() < 1e-12);
}

#[test]
fn zero_area_mesh_is_an_error_not_nan() {
    let flat = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        vec![[0, 1, 2], [0, 0, 1]],
    );
    assert_eq!(
        sample_surface(&flat, 16, 1),
        Err(SampleError::ZeroArea { faces: 2 })
    );
    assert_eq!(
        sample_surface(&Mesh::default(), 16, 1),
        Err(SampleError::NoFaces)
    );
    let e = mesh_cd_hd(&cube([0.0; 3]), &flat, &CdHdOptions::default(), 1).unwrap_err();
    assert_eq!(e, DistanceError::Sample(SampleError::ZeroArea { faces: 2 }));
    let point = Mesh::new(vec![[1.0; 3]; 3], vec![[0, 1, 2]]);
    assert_eq!(
        normalize_mesh(&point, Normalization::PAPER).unwrap_err(),
        DistanceError::ZeroExtent
    );
}

#[test]
fn samples_are_deterministic_and_on_the_surface() {
    let m = cube([0.0; 3]);
    let a = sample_surface(&m, 1024, seed_for(7, "cube.obj")).unwrap();
    let b = sample_surface(&m, 1024, seed_for(7, "cube.obj")).unwrap();
    let c = sample_surface(&m, 1024, seed_for(7, "other.obj")).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.len(), 1024);
    for p in &a {
        assert!(p.iter().all(|&x| (0.0..=1.0).contains(&x)));
        assert!(
            p.iter().any(|&x| x == 0.0 || x == 1.0),
            "{p:?} is not on a cube face"
        );
    }
}

#[test]
fn faces_are_drawn_in_proportion_to_area() {
    // areas 1 and 3
    let m = Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 5.0],
            [6.0, 0.0, 5.0],
            [0.0, 1.0, 5.0],
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    );
    let s = sample_surface(&m, 20_000, 3).unwrap();
    let upper = s.iter().filter(|p| p[2] == 5.0).count() as f64 / s.len() as f64;
    assert!((upper - 0.75).abs() < 0.015, "{upper}");
    // every sample inside its triangle (the fold keeps u + v <= 1)
    for p in s.iter().filter(|p| p[2] == 0.0) {
        assert!(p[0] / 2.0 + p[1] <= 1.0 + 1e-12);
    }
}

#[test]
fn noise_floor_and_repeats() {
    let m = cube([0.0; 3]);
    let opts = CdHdOptions::default();
    let f = noise_floor(&m, &opts, 5).unwrap();
    assert!(f.cd > 0.0 && f.hd >= f.cd / 2.0 && f.hd < 0.5, "{f:?}");
    let r = repeats(&m, &m, &opts, 5, 6).unwrap();
    assert_eq!(r.repeats, 6);
    assert!(r.std.cd > 0.0 && r.std.cd < r.mean.cd);
    // Two independent uniform samples of density λ = n / area: each directed mean nearest-neighbour
    // distance is ≈ 1 / (2√λ) (planar Poisson), so CD ≈ 1/√λ. Cube side 1.9: area 21.66.
    let expected = 1.0 / (1024.0f64 / (6.0 * 1.9 * 1.9)).sqrt();
    assert!(
        (r.mean.cd / expected - 1.0).abs() < 0.05,
        "{} vs {expected}",
        r.mean.cd
    );
    assert_eq!(
        repeats(&m, &m, &opts, 5, 0).unwrap_err(),
        DistanceError::NoRepeats
    );
}

#[test]
fn missing_parts_proxy() {
    let p = grid(4);
    let same = missing_parts_to_samples(&p, &p, 0.1, 0.02).unwrap();
    assert_eq!((same.far_samples, same.flagged), (0, false));
    // a sample set against its own surface: exactly nothing is missing
    let s = sample_surface(&cube([0.0; 3]), 1024, 4).unwrap();
    assert_eq!(
        missing_parts(&s, &cube([0.0; 3]), 1e-9, 0.0).unwrap().far_samples,
        0
    );
    // The prediction lacks the cube's top (1/6 of the area) but keeps its box, so normalisation
    // maps both the same way. Top samples farther than τ = 0.095 from the sides: the top minus a
    // 0.095 band, (1.71/1.9)² = 0.81 of it, i.e. ≈ 0.135 of all ground-truth samples.
    let gt = cube([0.0; 3]);
    let mut pred = cube([0.0; 3]);
    pred.faces.drain(2..4);
    let pair = |pred: &mesh::Mesh| metrics::pair::evaluate_pair(&mesh::Geometry::Mesh(gt.clone()), pred, &metrics::pair::PairOptions::default(), 9).unwrap();
    let tau_of = |pred: &mesh::Mesh| pair(pred).gt.tau;
    let r = pair(&pred).pred;
    assert!(r.missing_part);
    assert!((0.10..0.17).contains(&r.missing_fraction), "{r:?}");
    assert!((tau_of(&pred) - 0.095).abs() < 1e-15);
    let ok = pair(&gt).pred;
    assert_eq!((ok.missing_fraction, ok.missing_part), (0.0, false));
    // sample-to-sample on the same perfect prediction: about exp(-λπτ²) ≈ 0.26 false "missing"
    let a = sample_surface(&normalize_mesh(&gt, Normalization::PAPER).unwrap(), 1024, 1).unwrap();
    let b = sample_surface(&normalize_mesh(&gt, Normalization::PAPER).unwrap(), 1024, 2).unwrap();
    let noisy = missing_parts_to_samples(&a, &b, 0.095, 0.02).unwrap();
    assert!(noisy.fraction > 0.15, "{noisy:?}");
    // the proxy reuses the CD/HD samples: same figures as mesh_cd_hd for the same seed
    let cd_hd = mesh_cd_hd(&gt, &pred, &CdHdOptions::default(), 9).unwrap();
    assert_eq!((r.cd, r.hd), (cd_hd.cd, cd_hd.hd));
}
