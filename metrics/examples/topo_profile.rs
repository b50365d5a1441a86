//! Times `topology::analyze` (weld + analysis, as `bench eval`'s topology row) on one mesh, for
//! comparing two builds or running under callgrind: `topo_profile MESH.obj [runs]` prints the
//! median and minimum ms per call over `runs` calls after one warm-up.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: topo_profile MESH [runs]");
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(201);
    let m = match mesh::io::load(std::path::Path::new(path)).expect("load").geometry {
        mesh::Geometry::Mesh(m) => metrics::topology::weld_exact(&m).0,
        _ => panic!("not a mesh"),
    };
    let opts = metrics::topology::TopologyOptions::default();
    std::hint::black_box(metrics::topology::analyze(&m, &opts));
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let s = std::time::Instant::now();
            std::hint::black_box(metrics::topology::analyze(&m, &opts));
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    println!("median {:.4} ms, min {:.4} ms per call ({runs} calls)", t[t.len() / 2], t[0]);
}
