//! Self-intersection on the cases of metrics.md §2.1 (PyMeshLab's measured answers) in both modes.

mod common;

use common::{concat, cuboid, soup};
use mesh::Mesh;
use metrics::check::check_mesh;
use metrics::intersection::{self_intersections, SiMode};
use metrics::topology::weld_exact;

fn count(m: &Mesh, mode: SiMode) -> usize {
    self_intersections(m, mode).faces
}

fn both(m: &Mesh) -> (usize, usize) {
    (count(m, SiMode::Meshlab), count(m, SiMode::Exact))
}

/// Icosahedron subdivided `levels` times and projected onto the unit sphere (20·4^levels faces).
fn icosphere(levels: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::new();
        for tri in &f {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (tri[k].min(tri[(k + 1) % 3]), tri[k].max(tri[(k + 1) % 3]));
                m[k] = *mid.entry((a, b)).or_insert_with(|| {
                    let (pa, pb) = (v[a as usize], v[b as usize]);
                    v.push([0, 1, 2].map(|i| (pa[i] + pb[i]) / 2.0));
                    (v.len() - 1) as u32
                });
            }
            nf.extend([
                [tri[0], m[0], m[2]],
                [tri[1], m[1], m[0]],
                [tri[2], m[2], m[1]],
                [m[0], m[1], m[2]],
            ]);
        }
        f = nf;
    }
    for p in &mut v {
        let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        *p = p.map(|c| c / n);
    }
    Mesh::new(v, f)
}

/// Maps the plane z = 0 onto the tilted plane z = x exactly (no rounding).
fn tilt(m: &Mesh) -> Mesh {
    Mesh::new(
        m.positions
            .iter()
            .map(|p| [p[0], p[1], p[0] + p[2]])
            .collect(),
        m.faces.clone(),
    )
}

fn tris(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Mesh {
    Mesh::new(positions, faces)
}

#[test]
fn icosphere_has_none() {
    let m = icosphere(3);
    assert_eq!(m.faces.len(), 1280);
    assert_eq!(both(&m), (0, 0));
}

#[test]
fn overlapping_boxes() {
    let m = concat(&cuboid([-0.5; 3], [0.5; 3]), &cuboid([0.0; 3], [1.0; 3]));
    assert_eq!(both(&m), (12, 12));
}

#[test]
fn boxes_touching_face_to_face() {
    let m = concat(
        &cuboid([0.0; 3], [1.0; 3]),
        &cuboid([1.0, 0.0, 0.0], [2.0, 1.0, 1.0]),
    );
    // MeshLab: every contact is between boxes that only touch. Exact: every face with a corner
    // on the plane x = 1 touches the other box (10 per box).
    assert_eq!(both(&m), (0, 20));
}

#[test]
fn triangle_soup_flags_everything() {
    let m = soup(&icosphere(3));
    // 1268, not 1280: whether touching soup neighbours are found is decided by rounding. PyMeshLab
    // 2025.07 gives 1268 on exactly this geometry (checked by rebuilding it in Python); the 1280 of
    // metrics.md is trimesh's icosphere. Exact mode finds every touching pair.
    assert_eq!(both(&m), (1268, 1280));
    // welded, it is clean again
    let (w, _) = weld_exact(&m);
    assert_eq!(both(&w), (0, 0));
    assert_eq!(check_mesh(&m, SiMode::Meshlab).self_intersecting_faces, 0);
}

#[test]
fn coplanar_overlap_axis_aligned_and_tilted() {
    let m = tris(
        vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.5, 0.5, 0.0],
            [2.5, 0.5, 0.0],
            [0.5, 2.5, 0.0],
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    );
    assert_eq!(
        both(&m),
        (0, 2),
        "axis-aligned plane: MeshLab's strict boxes never collide"
    );
    assert_eq!(both(&tilt(&m)), (2, 2));
}

#[test]
fn shared_edge_folded_coplanar() {
    let m = tris(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, 0.5, 0.0],
        ],
        vec![[0, 1, 2], [1, 0, 3]],
    );
    assert_eq!(both(&m), (0, 2));
    assert_eq!(both(&tilt(&m)), (0, 2));
    // unfolded (third vertices on opposite sides): nobody reports it
    let flat = tris(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, -0.5, 0.0],
        ],
        vec![[0, 1, 2], [1, 0, 3]],
    );
    assert_eq!(both(&tilt(&flat)), (0, 0));
}

#[test]
fn shared_vertex_crossing_and_not() {
    let crossing = tris(
        vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    );
    assert_eq!(both(&crossing), (2, 2));
    let apart = tris(
        vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [-1.0, -1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    );
    assert_eq!(both(&apart), (0, 0));
}

#[test]
fn duplicated_face_flipped() {
    let m = tris(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2], [0, 2, 1]],
    );
    assert_eq!(both(&m), (0, 2));
    assert_eq!(both(&tilt(&m)), (2, 2));
}

#[test]
fn vertex_touching_a_face_interior() {
    let m = tris(
        vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.5, 0.5, 0.0],
            [1.5, 0.5, 1.0],
            [0.5, 1.5, 1.0],
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    );
    assert_eq!(both(&m), (0, 2));
}

#[test]
fn degenerate_faces_only_in_exact_mode() {
    let m = tris(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        vec![[0, 1, 2]],
    );
    let e = self_intersections(&m, SiMode::Exact);
    assert_eq!((e.faces, e.pairs), (1, vec![(0, 0)]));
    assert_eq!(count(&m, SiMode::Meshlab), 0);
}

#[test]
fn pairs_are_sorted_and_deterministic() {
    let m = concat(&cuboid([-0.5; 3], [0.5; 3]), &cuboid([0.0; 3], [1.0; 3]));
    for mode in [SiMode::Meshlab, SiMode::Exact] {
        let a = self_intersections(&m, mode);
        let b = self_intersections(&m, mode);
        assert_eq!(a, b);
        assert!(a.pairs.windows(2).all(|w| w[0] < w[1]));
        assert!(a.pairs.iter().all(|&(i, j)| i <= j));
    }
}

/// Exact mode is invariant under a relabelling of faces; a brute-force all-pairs search agrees.
#[test]
fn exact_mode_matches_brute_force_on_random_triangles() {
    let mut s = 11u64;
    let mut next = || {
        s = metrics::sampling::mix64(s);
        ((s >> 11) as f64 / (1u64 << 53) as f64 * 8.0).round() / 8.0
    };
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for f in 0..60u32 {
        for _ in 0..3 {
            positions.push([next(), next(), next()]);
        }
        faces.push([3 * f, 3 * f + 1, 3 * f + 2]);
    }
    let m = Mesh::new(positions, faces);
    let got = self_intersections(&m, SiMode::Exact).pairs;
    let mut want = Vec::new();
    for i in 0..m.faces.len() as u32 {
        if metrics::intersection::exact::is_degenerate(&m.positions, m.faces[i as usize]) {
            want.push((i, i));
            continue;
        }
        for j in i + 1..m.faces.len() as u32 {
            if !metrics::intersection::exact::is_degenerate(&m.positions, m.faces[j as usize])
                && metrics::intersection::exact::faces_intersect(
                    &m.positions,
                    m.faces[i as usize],
                    m.faces[j as usize],
                )
            {
                want.push((i, j));
            }
        }
    }
    assert!(want.len() > 5);
    assert_eq!(got, want);
}

/// The three broad phases report exactly the same candidate pairs (hence identical
/// self-intersection answers), strict and inclusive, on 300 corpus meshes.
#[test]
fn grid_broad_phase_equals_bvh_on_corpus_meshes() {
    use metrics::intersection::{bvh, grid, sweep, Box3, Overlap};
    let dir = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/corpus/obj"));
    let Ok(rd) = std::fs::read_dir(&dir) else {
        test_support::skip(test_support::REQUIRE_SHARED, &format!("{} not found", dir.display()));
        return;
    };
    let mut files: Vec<_> = rd.map(|e| e.unwrap().path()).collect();
    files.sort();
    let picked: Vec<_> = files.iter().step_by((files.len() / 300).max(1)).take(300).collect();
    for p in &picked {
        let Ok(l) = mesh::io::load(p) else { continue };
        let mesh::Geometry::Mesh(m) = l.geometry else { continue };
        let m = metrics::topology::weld_exact(&m).0;
        let boxes: Vec<Box3> = (0..m.faces.len()).map(|f| Box3::of_triangle(&m.triangle(f))).collect();
        for ov in [Overlap::Strict, Overlap::Inclusive] {
            let f = |x: &Box3, y: &Box3| ov.test(x, y);
            let mut a = Vec::new();
            bvh::for_each_candidate_pair(&boxes, f, |i, j| a.push((i, j)));
            let mut b = Vec::new();
            grid::for_each_candidate_pair(&boxes, f, |i, j| b.push((i, j)));
            let mut c = Vec::new();
            sweep::for_each_candidate_pair(&boxes, ov, |i, j| c.push((i, j)));
            a.sort_unstable();
            b.sort_unstable();
            c.sort_unstable();
            assert_eq!(a, b, "{}", p.display());
            assert_eq!(a, c, "{}", p.display());
        }
    }
    assert!(picked.len() >= 300 || files.len() < 300);
}
