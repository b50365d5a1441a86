//! Where self-intersection time goes on one mesh: box building, BVH broad phase alone, candidate
//! pairs by shared-vertex count, and the full meshlab-mode search. Usage:
//! `cargo run --release -p metrics --example si_profile -- MESH.obj [runs]`.

use std::time::Instant;

use metrics::intersection::{
    bvh, intersecting_faces, meshlab, self_intersections, Box3, BroadPhase, SiMode,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: si_profile MESH [runs]");
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(21);
    let m = match mesh::io::load(std::path::Path::new(path))
        .expect("load")
        .geometry
    {
        mesh::Geometry::Mesh(m) => metrics::topology::weld_exact(&m).0,
        _ => panic!("not a mesh"),
    };
    // CPU time of this thread (CLOCK_THREAD_CPUTIME_ID) when available: on a loaded
    // machine wall time mostly measures the other jobs.
    let cpu_ns = || -> Option<u64> {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes one timespec through a valid pointer.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        (rc == 0).then(|| ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64)
    };
    let med = |f: &mut dyn FnMut()| {
        let mut t: Vec<f64> = (0..runs)
            .map(|_| {
                let (s, c) = (Instant::now(), cpu_ns());
                f();
                match (c, cpu_ns()) {
                    (Some(a), Some(b)) => (b - a) as f64 / 1e6,
                    _ => s.elapsed().as_secs_f64() * 1e3,
                }
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let boxes: Vec<Box3> = (0..m.faces.len())
        .map(|f| Box3::of_triangle(&m.triangle(f)))
        .collect();
    let mut counts = [0usize; 4];
    bvh::for_each_candidate_pair(&boxes, Box3::overlaps_strict, |i, j| {
        let (a, b) = (m.faces[i as usize], m.faces[j as usize]);
        let s = a
            .iter()
            .map(|x| b.iter().filter(|y| *y == x).count())
            .sum::<usize>();
        counts[s.min(3)] += 1;
    });
    let t_broad = med(&mut || {
        let mut n = 0usize;
        bvh::for_each_candidate_pair(&boxes, Box3::overlaps_strict, |_, _| n += 1);
        std::hint::black_box(n);
    });
    let t_grid = med(&mut || {
        let mut n = 0usize;
        metrics::intersection::grid::for_each_candidate_pair(
            &boxes,
            Box3::overlaps_strict,
            |_, _| n += 1,
        );
        std::hint::black_box(n);
    });
    let t_sweep = med(&mut || {
        let mut n = 0usize;
        metrics::intersection::sweep::for_each_candidate_pair(&boxes, metrics::intersection::Overlap::Strict, |_, _| n += 1);
        std::hint::black_box(n);
    });
    println!("broad phase sweep {t_sweep:.3} ms");
    let t_full = med(&mut || {
        std::hint::black_box(meshlab::intersecting_pairs(&m, BroadPhase::Bvh));
    });
    let t_full_grid = med(&mut || {
        std::hint::black_box(meshlab::intersecting_pairs(&m, BroadPhase::Grid));
    });
    let mut faces_ms = Vec::new();
    for mode in [SiMode::Meshlab, SiMode::Exact] {
        for broad in [BroadPhase::Sweep, BroadPhase::Bvh, BroadPhase::Grid] {
            let t = med(&mut || {
                std::hint::black_box(intersecting_faces(&m, mode, broad, u64::MAX));
            });
            let r = intersecting_faces(&m, mode, broad, u64::MAX);
            faces_ms.push(format!(
                "{mode:?}/{broad:?} {t:.3} ms ({} tests, {} faces)",
                r.candidate_pairs, r.faces
            ));
        }
    }
    println!("intersecting_faces: {}", faces_ms.join("; "));
    let r = self_intersections(&m, SiMode::Meshlab);
    println!(
        "{path}: {} faces; candidates by shared vertices 0/1/2/3 = {:?}; broad phase bvh {:.3} ms, grid {:.3} ms; full {:.3} ms (grid {:.3} ms); SI faces {}",
        m.faces.len(),
        counts,
        t_broad,
        t_grid,
        t_full,
        t_full_grid,
        r.faces
    );
}
