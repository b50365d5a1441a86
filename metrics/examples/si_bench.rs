//! Fixed-work driver for instruction counting (`valgrind --tool=callgrind`, `perf stat`):
//! `si_bench WORK ITERS PATH...` with WORK one of `si` (meshlab-mode per-face search, what
//! `check` / `eval` run), `exact` (the same in exact mode), `topo` (weld + analysis, as
//! `bench eval` times it), `si-bvh`, `si-grid` (si with that broad phase), `sweep`, `bvh`, `grid` (broad phase alone); a `16` suffix (`si16`, `topo16`, `sweep16`, …)
//! runs it on the mesh subdivided twice. A directory PATH
//! means every `.obj` in it. Prints a checksum so the work cannot be optimised away.

#[path = "common/obj_files.rs"]
mod common;
use common::obj_files;
#[path = "common/subdivide.rs"]
mod subdivide;
use subdivide::subdivide;
use metrics::intersection::{intersecting_faces, BroadPhase, SiMode, DEFAULT_MAX_PAIRS};
use metrics::topology::{analyze, weld_exact, TopologyOptions};


fn main() {
    let args: Vec<String> = std::env::args().collect();
    let work = args.get(1).expect("usage: si_bench WORK ITERS PATH...").clone();
    let iters: usize = args[2].parse().expect("ITERS");
    let files = obj_files(args[3..].iter().cloned());
    let meshes: Vec<mesh::Mesh> = files
        .iter()
        .filter_map(|p| match mesh::io::load(p).ok()?.geometry {
            mesh::Geometry::Mesh(m) if !m.faces.is_empty() && m.validate().is_ok() => {
                let m = weld_exact(&m).0;
                Some(if work.ends_with("16") { subdivide(&subdivide(&m)) } else { m })
            }
            _ => None,
        })
        .collect();
    let t = std::time::Instant::now();
    let mut sum = 0usize;
    for _ in 0..iters {
        for m in &meshes {
            sum += match work.trim_end_matches("16") {
                "si" | "sub" => {
                    intersecting_faces(m, SiMode::Meshlab, BroadPhase::default(), DEFAULT_MAX_PAIRS)
                        .faces
                }
                "si-bvh" | "si-grid" => intersecting_faces(
                    m,
                    SiMode::Meshlab,
                    if work.starts_with("si-bvh") { BroadPhase::Bvh } else { BroadPhase::Grid },
                    DEFAULT_MAX_PAIRS,
                )
                .faces,
                "exact" => {
                    intersecting_faces(m, SiMode::Exact, BroadPhase::default(), DEFAULT_MAX_PAIRS).faces
                }
                "sweep" | "bvh" | "grid" => {
                    let boxes: Vec<metrics::intersection::Box3> = (0..m.faces.len())
                        .map(|f| metrics::intersection::Box3::of_triangle(&m.triangle(f)))
                        .collect();
                    let broad = match work.trim_end_matches("16") {
                        "sweep" => BroadPhase::Sweep,
                        "bvh" => BroadPhase::Bvh,
                        _ => BroadPhase::Grid,
                    };
                    let mut n = 0usize;
                    broad.for_each_candidate_pair(&boxes, metrics::intersection::Overlap::Strict, |_, _| n += 1);
                    n
                }
                "topo" => analyze(m, &TopologyOptions::default()).boundary_edges,
                w => panic!("unknown work {w}"),
            };
        }
    }
    let el = t.elapsed().as_secs_f64() * 1e3;
    eprintln!(
        "{work}: {} meshes × {iters}: {:.3} ms per mesh-iteration (wall, noisy)",
        meshes.len(),
        el / (iters * meshes.len()).max(1) as f64
    );
    println!("{sum}");
}
