//! Degenerate inputs that made tokenization quadratic: many duplicate faces on one edge, and one
//! huge polygon over four vertices (fan-triangulated by the OBJ reader). Each must tokenize in
//! time linear in the face count — checked as a bound on the time ratio between a size and four
//! times that size (quadratic work makes it ~16), plus an absolute ceiling — through every
//! tokenizer's reference and common preparation.

use std::time::{Duration, Instant};

use mesh::Mesh;
use tokenizers::{by_name, names, Options};

fn duplicates(n: usize) -> Mesh {
    Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]; n])
}

/// The fan triangulation of one polygon whose `corners` cycle over 4 vertices (what the OBJ
/// reader makes of `f 1 2 3 4 1 2 3 4 …`).
fn big_polygon(corners: usize) -> Mesh {
    let c: Vec<u32> = (0..corners as u32).map(|i| i % 4).collect();
    let faces = (1..corners - 1).map(|i| [c[0], c[i], c[i + 1]]).collect();
    Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], faces)
}

fn time_all(mesh: &Mesh) -> Duration {
    let start = Instant::now();
    for name in names() {
        let tok = by_name(name, &Options::default()).unwrap();
        for prepared in [tok.prepare_reference(mesh), tok.prepare_common(mesh)].into_iter().flatten() {
            let _ = tok.encode(&prepared.mesh);
        }
    }
    start.elapsed()
}

fn assert_linear(what: &str, make: impl Fn(usize) -> Mesh, n: usize) {
    let (small, large) = (make(n), make(4 * n));
    time_all(&small); // warm-up
    let t1 = time_all(&small).max(Duration::from_millis(5));
    let t4 = time_all(&large);
    eprintln!("{what}: {n} → {t1:?}, {} → {t4:?}", 4 * n);
    assert!(t4 < t1 * 10, "{what}: ×4 input took ×{:.1} time ({t1:?} → {t4:?}); quadratic?", t4.as_secs_f64() / t1.as_secs_f64());
    assert!(t4 < Duration::from_secs(20), "{what}: {t4:?}");
}

#[test]
fn duplicate_faces_tokenize_in_linear_time() {
    assert_linear("duplicates", duplicates, 100_000);
}

#[test]
fn one_huge_polygon_over_four_vertices_tokenizes_in_linear_time() {
    assert_linear("polygon", big_polygon, 525_000);
}
