//! `intersecting_faces` (the output-sensitive per-face search) against the pair search it
//! replaces for counts, and its bounded work on hostile inputs (issue 10 item 6): many identical
//! faces, one huge polygon over four vertices, thousands of mutually crossing needles, and the
//! pair budget. The hostile cases assert bounded narrow-phase test counts, not wall time.

use mesh::Mesh;
use metrics::check::{check_mesh_with, CheckOptions};
use metrics::intersection::{
    intersecting_faces, self_intersections_limited, BroadPhase, SiMode, DEFAULT_MAX_PAIRS,
};

const MODES: [SiMode; 2] = [SiMode::Meshlab, SiMode::Exact];
const BROAD: [BroadPhase; 3] = [BroadPhase::Sweep, BroadPhase::Bvh, BroadPhase::Grid];

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = metrics::sampling::mix64(self.0);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// Hit flags from the pair search (the reference).
fn hits_from_pairs(m: &Mesh, mode: SiMode) -> Vec<bool> {
    let si = self_intersections_limited(m, mode, BroadPhase::Bvh, u64::MAX);
    assert!(!si.budget_exceeded);
    let mut hit = vec![false; m.faces.len()];
    for &(i, j) in &si.pairs {
        hit[i as usize] = true;
        hit[j as usize] = true;
    }
    hit
}

fn assert_same_as_pairs(m: &Mesh, what: &str) {
    for mode in MODES {
        let want = hits_from_pairs(m, mode);
        for broad in BROAD {
            let got = intersecting_faces(m, mode, broad, u64::MAX);
            assert!(!got.budget_exceeded);
            assert_eq!(
                got.faces,
                want.iter().filter(|&&h| h).count(),
                "{what} {mode:?} {broad:?}"
            );
            assert_eq!(got.hit, want, "{what} {mode:?} {broad:?}");
        }
    }
}

/// Random small triangles in a unit cube over a shared vertex pool (so faces share 0–3 indices),
/// with copies in every corner order, repeated-index faces, collinear faces and flat copies in an
/// axis-aligned plane (whose boxes do not strictly overlap themselves).
fn nasty_mesh(seed: u64, n: usize) -> Mesh {
    let mut r = Rng(seed);
    let mut positions: Vec<[f64; 3]> = (0..n / 2).map(|_| [r.next(), r.next(), r.next()]).collect();
    // a flat patch at z = 0.5 and a collinear triple
    let flat0 = positions.len() as u32;
    positions.extend([
        [0.2, 0.2, 0.5],
        [0.8, 0.3, 0.5],
        [0.4, 0.9, 0.5],
        [0.1, 0.1, 0.1],
        [0.2, 0.2, 0.2],
        [0.3, 0.3, 0.3],
    ]);
    let nv = flat0 as usize;
    let mut faces: Vec<[u32; 3]> = Vec::new();
    for _ in 0..n {
        let a = r.below(nv);
        // neighbours in index order are near nothing in space: pick from a small window too
        let b = (a + 1 + r.below(8)) % nv;
        let c = (a + 1 + r.below(16)) % nv;
        faces.push([a as u32, b as u32, c as u32]);
    }
    let base = faces.len();
    for k in 0..base / 4 {
        let f = faces[r.below(base)];
        let rot = match k % 6 {
            0 => f,
            1 => [f[1], f[2], f[0]],
            2 => [f[2], f[0], f[1]],
            3 => [f[0], f[2], f[1]],
            4 => [f[2], f[1], f[0]],
            _ => [f[1], f[0], f[2]],
        };
        faces.insert(r.below(faces.len() + 1), rot);
    }
    for k in 0..20 {
        let f = [flat0, flat0 + 1, flat0 + 2];
        faces.insert(
            r.below(faces.len() + 1),
            if k % 2 == 0 { f } else { [f[2], f[1], f[0]] },
        );
        faces.insert(r.below(faces.len() + 1), [flat0 + 3, flat0 + 4, flat0 + 5]);
        let a = r.below(nv) as u32;
        faces.insert(r.below(faces.len() + 1), [a, a, (a + 1) % nv as u32]);
    }
    Mesh::new(positions, faces)
}

#[test]
fn per_face_verdicts_equal_the_pair_search() {
    for seed in 0..12 {
        let m = nasty_mesh(seed, 300 + 50 * seed as usize);
        assert_same_as_pairs(&m, &format!("seed {seed}"));
    }
}

#[test]
fn per_face_verdicts_equal_the_pair_search_on_corpus_meshes_with_copies() {
    let Some(dir) = test_support::shared("corpus/obj") else {
        return;
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let mut r = Rng(7);
    for p in files.iter().step_by(25) {
        let m = metrics::topology::weld_exact(&test_support::load_mesh(p)).0;
        assert_same_as_pairs(&m, &p.display().to_string());
        // the same mesh with 5 % of its faces copied (rotated / reversed) to random places
        let mut faces = m.faces.clone();
        for k in 0..m.faces.len() / 20 {
            let f = m.faces[r.below(m.faces.len())];
            let g = if k % 2 == 0 {
                [f[1], f[2], f[0]]
            } else {
                [f[2], f[1], f[0]]
            };
            faces.insert(r.below(faces.len() + 1), g);
        }
        assert_same_as_pairs(
            &Mesh::new(m.positions.clone(), faces),
            &format!("{} with copies", p.display()),
        );
    }
}

fn one_triangle_copies(n: usize) -> Mesh {
    Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.1, 0.2], [0.3, 1.0, 0.7]],
        vec![[0, 1, 2]; n],
    )
}

#[test]
fn identical_faces_cost_no_pair_test() {
    for n in [100_000, 400_000] {
        let m = one_triangle_copies(n);
        for mode in MODES {
            let got = intersecting_faces(&m, mode, BroadPhase::default(), DEFAULT_MAX_PAIRS);
            assert_eq!(
                (got.faces, got.candidate_pairs, got.budget_exceeded),
                (n, 0, false),
                "{mode:?}"
            );
            let report = check_mesh_with(
                &m,
                &CheckOptions {
                    mode,
                    ..CheckOptions::default()
                },
            );
            assert_eq!(report.self_intersecting_faces, n);
            assert_eq!(report.duplicate_faces, n - 1);
        }
    }
    // Flat copies (a face in the plane z = 0): vcglib's strict box test never pairs them.
    let flat = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]; 100_000],
    );
    let got = intersecting_faces(&flat, SiMode::Meshlab, BroadPhase::default(), DEFAULT_MAX_PAIRS);
    assert_eq!((got.faces, got.candidate_pairs), (0, 0));
    let got = intersecting_faces(&flat, SiMode::Exact, BroadPhase::default(), DEFAULT_MAX_PAIRS);
    assert_eq!(got.faces, 100_000);
}

/// The OBJ loader's fan of one `f` line with `corners` corners cycling over 4 vertices.
fn polygon_fan(corners: usize) -> Mesh {
    let positions = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.3],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.4],
    ];
    let c = |i: usize| (i % 4) as u32;
    let faces = (1..corners - 1).map(|i| [c(0), c(i), c(i + 1)]).collect();
    Mesh::new(positions, faces)
}

#[test]
fn a_huge_polygon_over_four_vertices_is_linear() {
    let small = polygon_fan(2_000);
    assert_same_as_pairs(&small, "2,000-corner fan");
    let big = polygon_fan(2_100_000);
    for mode in MODES {
        let got = intersecting_faces(&big, mode, BroadPhase::default(), DEFAULT_MAX_PAIRS);
        assert!(
            got.candidate_pairs <= 1_000,
            "{mode:?}: {} tests",
            got.candidate_pairs
        );
        // The fan is periodic (period 4 in the corner index): away from the two ends every face
        // has the verdict of the face at the same phase in the small fan.
        let want = intersecting_faces(&small, mode, BroadPhase::Bvh, u64::MAX).hit;
        for f in 16..big.faces.len() - 16 {
            let g = 16 + (f - 16) % 4;
            assert_eq!(got.hit[f], want[g], "{mode:?} face {f}");
        }
    }
}

/// `n` long thin triangles through the origin in random directions (origin at each centroid),
/// so every pair crosses.
fn crossing_needles(n: usize, seed: u64) -> Mesh {
    let mut r = Rng(seed);
    let mut positions = Vec::with_capacity(3 * n);
    let mut faces = Vec::with_capacity(n);
    for i in 0..n {
        let unit = |r: &mut Rng| loop {
            let v = [
                2.0 * r.next() - 1.0,
                2.0 * r.next() - 1.0,
                2.0 * r.next() - 1.0,
            ];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l <= 1.0 {
                break v.map(|c| c / l);
            }
        };
        let d = unit(&mut r);
        let t = unit(&mut r);
        // e ⟂ d
        let k = t[0] * d[0] + t[1] * d[1] + t[2] * d[2];
        let e = [t[0] - k * d[0], t[1] - k * d[1], t[2] - k * d[2]];
        let el = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        let e = e.map(|c| c / el);
        let (len, w) = (1.0, 0.01);
        positions.push([0, 1, 2].map(|a| -len * d[a] - w * e[a]));
        positions.push([0, 1, 2].map(|a| len * d[a] - w * e[a]));
        positions.push([0, 1, 2].map(|a| 2.0 * w * e[a]));
        let b = 3 * i as u32;
        faces.push([b, b + 1, b + 2]);
    }
    Mesh::new(positions, faces)
}

#[test]
fn crossing_needles_settle_instead_of_testing_every_pair() {
    assert_same_as_pairs(&crossing_needles(300, 1), "300 needles");
    let n = 20_000;
    let m = crossing_needles(n, 2);
    for broad in [BroadPhase::Sweep, BroadPhase::Bvh] {
        for mode in MODES {
            let got = intersecting_faces(&m, mode, broad, DEFAULT_MAX_PAIRS);
            assert_eq!(got.faces, n, "{mode:?}");
            // all n² / 2 = 2e8 box pairs overlap; settled faces are not tested again
            assert!(
                got.candidate_pairs <= 20 * n as u64,
                "{mode:?} {broad:?}: {} tests",
                got.candidate_pairs
            );
        }
    }
}

#[test]
fn the_pair_budget_stops_the_search_and_says_so() {
    let m = nasty_mesh(3, 400);
    for mode in MODES {
        let full = intersecting_faces(&m, mode, BroadPhase::default(), u64::MAX);
        assert!(full.candidate_pairs > 10);
        let cut = intersecting_faces(&m, mode, BroadPhase::default(), 10);
        assert!(cut.budget_exceeded);
        assert_eq!(cut.candidate_pairs, 10);
        assert!(
            cut.hit.iter().zip(&full.hit).all(|(&c, &f)| !c || f),
            "a budget cut only loses hits"
        );
        let exact_budget = intersecting_faces(&m, mode, BroadPhase::default(), full.candidate_pairs);
        assert!(
            !exact_budget.budget_exceeded,
            "spending exactly the budget is not exceeding it"
        );
        let pairs = self_intersections_limited(&m, mode, BroadPhase::default(), 10);
        assert!(pairs.budget_exceeded && pairs.candidate_pairs == 10);
        let report = check_mesh_with(
            &m,
            &CheckOptions {
                mode,
                max_pairs: 10,
                ..CheckOptions::default()
            },
        );
        assert!(report.si_budget_exceeded);
        assert_eq!(
            (report.si_max_pairs, report.self_intersecting_faces),
            (10, cut.faces)
        );
    }
}
