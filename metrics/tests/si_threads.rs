//! Threads inside one mesh (issue 14): above `CHUNKED_MIN_BOXES` the per-face search cuts its
//! sweep into fixed chunks run on rayon threads. Everything it returns — hit faces, tests run,
//! budget state and where a budget cut falls — must be the same for any number of threads, and
//! the faces those of the pair search.

use mesh::Mesh;
use metrics::intersection::{
    intersecting_faces, self_intersections_limited, BroadPhase, FaceHits, SiMode, CHUNKED_MIN_BOXES,
};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = metrics::sampling::mix64(self.0);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Two noisy wavy sheets of `n × n` vertices crossing each other along curves, plus a few
/// copies of faces in other corner orders and a repeated-index face.
fn crossing_sheets(n: usize) -> Mesh {
    let mut r = Rng(3);
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for sheet in 0..2 {
        let base = positions.len() as u32;
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64);
                let z = if sheet == 0 { 0.05 * (8.0 * x).sin() } else { 0.05 * (8.0 * y).cos() };
                positions.push([x, y, z + 0.004 * (r.next() - 0.5)]);
            }
        }
        let v = |i: usize, j: usize| base + (i * n + j) as u32;
        for i in 0..n - 1 {
            for j in 0..n - 1 {
                faces.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                faces.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
    }
    for k in 0..200 {
        let f = faces[(k * 7919) % faces.len()];
        faces.push(if k % 2 == 0 { [f[1], f[2], f[0]] } else { [f[2], f[1], f[0]] });
    }
    faces.push([5, 5, 6]);
    Mesh::new(positions, faces)
}

fn on_threads(threads: usize, m: &Mesh, mode: SiMode, max_pairs: u64) -> FaceHits {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| intersecting_faces(m, mode, BroadPhase::Sweep, max_pairs))
}

#[test]
fn chunked_search_is_the_same_on_1_and_4_threads_with_and_without_a_budget_cut() {
    let m = crossing_sheets(100);
    assert!(m.faces.len() >= CHUNKED_MIN_BOXES, "{}", m.faces.len());
    for mode in [SiMode::Meshlab, SiMode::Exact] {
        let one = on_threads(1, &m, mode, u64::MAX);
        let four = on_threads(4, &m, mode, u64::MAX);
        assert_eq!(one, four, "{mode:?}");
        assert!(!one.budget_exceeded);
        // the faces are those of the pair search (sequential, every candidate tested)
        let pairs = self_intersections_limited(&m, mode, BroadPhase::Sweep, u64::MAX);
        let mut want = vec![false; m.faces.len()];
        for &(i, j) in &pairs.pairs {
            want[i as usize] = true;
            want[j as usize] = true;
        }
        assert_eq!(one.hit, want, "{mode:?}");
        assert!(one.faces > 500, "{mode:?}: {}", one.faces);
        let total = one.candidate_pairs;
        // budget cuts inside the first chunk, in the middle, just before the end, and none
        let mut last = 0;
        for budget in [1, total / 5, total / 2, total - 1, total, total + 1] {
            let one = on_threads(1, &m, mode, budget);
            let four = on_threads(4, &m, mode, budget);
            assert_eq!(one, four, "{mode:?} budget {budget}");
            assert_eq!(one.budget_exceeded, budget < total, "{mode:?} budget {budget}");
            assert_eq!(one.candidate_pairs, budget.min(total), "{mode:?} budget {budget}");
            // a lower bound that grows with the budget
            assert!(one.faces >= last && one.hit.iter().zip(&want).all(|(&h, &w)| !h || w));
            last = one.faces;
        }
        assert_eq!(last, want.iter().filter(|&&h| h).count());
    }
}
