//! Exact mode's f64 filter (issue 14) changes no decision: on corpus meshes, as stored and snapped
//! to coarse grids (exact coplanarities, shared planes, touching faces), every candidate pair gets
//! the same verdict with the filter as with `robust` alone, and the searches find the same pairs.

use mesh::Mesh;
use metrics::intersection::{exact, self_intersections, Box3, BroadPhase, Overlap, SiMode};

fn check(m: &Mesh, what: &str) -> usize {
    let boxes: Vec<Box3> = (0..m.faces.len()).map(|f| Box3::of_triangle(&m.triangle(f))).collect();
    let pos = &m.positions;
    let mut want = Vec::new();
    for (f, &t) in m.faces.iter().enumerate() {
        if exact::is_degenerate(pos, t) {
            want.push((f as u32, f as u32));
        }
    }
    BroadPhase::Sweep.for_each_candidate_pair(&boxes, Overlap::Inclusive, |i, j| {
        let (f, g) = (m.faces[i as usize], m.faces[j as usize]);
        if exact::is_degenerate(pos, f) || exact::is_degenerate(pos, g) {
            return;
        }
        let reference = exact::faces_intersect_robust(pos, f, g);
        assert_eq!(exact::faces_intersect(pos, f, g), reference, "{what}: faces {i} {j}");
        assert_eq!(exact::faces_intersect(pos, g, f), reference, "{what}: faces {j} {i}");
        if reference {
            want.push((i, j));
        }
    });
    want.sort_unstable();
    assert_eq!(self_intersections(m, SiMode::Exact).pairs, want, "{what}");
    want.len()
}

#[test]
fn filtered_exact_mode_equals_robust_on_corpus_meshes_and_grid_snapped_copies() {
    let Some(files) = test_support::corpus_objs() else {
        return;
    };
    let mut found = 0;
    for p in files.iter().step_by(50) {
        let m = metrics::topology::weld_exact(&test_support::load_mesh(p)).0;
        found += check(&m, &p.display().to_string());
        // snapped to power-of-two grids of about 1/8 .. 1/1024 of the bounding box: exact
        // coplanarities and touching faces everywhere
        let b = Box3::of_points(&m.positions);
        let ext = (0..3).map(|k| b.max[k] - b.min[k]).fold(0.0, f64::max).max(1e-9);
        for bits in [3, 6, 10] {
            let cell = 2f64.powi(ext.log2().floor() as i32 - bits);
            let positions = m.positions.iter().map(|q| q.map(|x| (x / cell).round() * cell)).collect();
            let snapped = metrics::topology::weld_exact(&Mesh::new(positions, m.faces.clone())).0;
            found += check(&snapped, &format!("{} snapped to 2^-{bits}", p.display()));
        }
    }
    assert!(found > 1000, "{found}");
}
