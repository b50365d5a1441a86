//! The highlight lists agree with the counts of `metrics` (same definitions) on the builtin corpus,
//! on injected defects, and on the shared corpus when it is present.

use metrics::intersection::{self_intersections, SiMode};
use metrics::topology::{analyze, weld_exact, TopologyOptions};
use mesh::perturb::{apply, Perturbation};
use mesh::Mesh;
use render::{find_defects, DefectKinds};

fn assert_agrees(name: &str, m: &Mesh, with_si: bool) {
    let kinds = DefectKinds { intersections: with_si, ..DefectKinds::ALL };
    let h = find_defects(m, kinds, SiMode::Meshlab).unwrap();
    let t = analyze(m, &TopologyOptions::default());
    assert_eq!(h.boundary_edges.len(), t.boundary_edges, "{name}: boundary edges");
    assert_eq!(h.non_manifold_edges.len(), t.non_manifold_edges, "{name}: non-manifold edges");
    assert_eq!(h.non_manifold_vertices.len(), t.non_manifold_vertices, "{name}: non-manifold vertices");
    // Every listed element is real: edge ends and vertices are vertices of some face.
    let mut used = vec![false; m.positions.len()];
    m.faces.iter().flatten().for_each(|&v| used[v as usize] = true);
    assert!(h.boundary_edges.iter().chain(&h.non_manifold_edges).flatten().all(|&v| used[v as usize]), "{name}");
    if with_si {
        let si = self_intersections(&weld_exact(m).0, SiMode::Meshlab);
        assert_eq!(h.intersecting_faces.len(), si.faces, "{name}: intersecting faces");
    }
}

#[test]
fn builtin_corpus_and_injected_defects_agree_with_metrics() {
    let corpus = mesh::builtin::corpus();
    for (i, b) in corpus.iter().enumerate() {
        assert_agrees(&b.name, &b.mesh, i % 4 == 0);
        if i % 3 == 0 {
            for kind in [Perturbation::PunchedHole, Perturbation::RemovedPart, Perturbation::IntersectingCopy] {
                if let Ok((p, injected)) = apply(&b.mesh, kind, i as u64) {
                    let name = format!("{} + {}", b.name, kind.name());
                    assert_agrees(&name, &p, kind == Perturbation::IntersectingCopy);
                    let h = find_defects(&p, DefectKinds::ALL, SiMode::Meshlab).unwrap();
                    if injected.expect_new_boundary {
                        assert!(!h.boundary_edges.is_empty(), "{name}");
                    }
                    if injected.expect_new_self_intersection {
                        assert!(!h.intersecting_faces.is_empty(), "{name}");
                    }
                }
            }
        }
    }
}

#[test]
fn triangle_soup_is_welded_first_and_indices_map_back() {
    // Two triangles sharing an edge, stored as a soup (6 vertices): after the weld one quad with
    // 4 boundary edges, reported in the soup's indices at the right positions.
    let m = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2], [3, 4, 5]],
    );
    let h = find_defects(&m, DefectKinds::ALL, SiMode::Meshlab).unwrap();
    assert_eq!(h.boundary_edges.len(), 4);
    let diagonal = |e: &[u32; 2]| {
        let (a, b) = (m.positions[e[0] as usize], m.positions[e[1] as usize]);
        a[0] != b[0] && a[1] != b[1]
    };
    assert!(!h.boundary_edges.iter().any(diagonal), "the shared diagonal is not a boundary edge");
    assert!(h.intersecting_faces.is_empty());
}

#[test]
fn shared_corpus_sample_agrees_with_metrics() {
    let Some(dir) = test_support::shared("corpus/obj") else { return };
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "obj")).collect();
    files.sort();
    let mut checked = 0;
    for path in files.iter().step_by(25) {
        let Ok(loaded) = mesh::io::load(path) else { continue };
        if let mesh::Geometry::Mesh(m) = loaded.geometry {
            assert_agrees(&path.display().to_string(), &m, checked % 4 == 0);
            checked += 1;
        }
    }
    assert!(checked > 10, "only {checked} shared meshes loaded");
}
