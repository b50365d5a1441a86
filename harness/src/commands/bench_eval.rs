//! `meshbench bench eval`: times the evaluation's real work.
//!
//! * per mesh (median of `--runs`, meshes welded first as `eval` does; the Python tools get the
//!   same welded meshes): self-intersection (meshlab mode), topology (weld + analysis),
//!   sampling + CD + HD of the mesh against its vertex-noise copy — on a ~5.8k-face corpus mesh
//!   and on 50k–100k-face meshes made by midpoint subdivision in code;
//! * the same three over the whole corpus on a 1-thread pool and on all cores (throughput);
//! * `eval` end to end on 500 pairs (100 ground truths × the 5 perturbation kinds; fewer when the
//!   corpus is smaller, said so), reports included;
//! * the same per-mesh work in Python in the same run (PyMeshLab self-intersection and
//!   `get_topological_measures`, each the first call in a fresh process as metrics.md §2.8
//!   requires; trimesh + scipy sampling + CD/HD) via `python-checks/bench/bench_eval.py`, with
//!   the ratio. Python: `$MESHBENCH_PYTHON`, else /root/.cache/meshbench/venv/bin/python; skipped
//!   with a message when neither exists.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use mesh::perturb::{apply, Perturbation};
use mesh::{Geometry, Mesh};
use metrics::distance::{mesh_cd_hd, CdHdOptions};
use metrics::intersection::{self_intersections, SiMode};
use metrics::topology::{analyze, TopologyOptions};
use rayon::prelude::*;

use crate::batch::BatchOptions;
use crate::eval::pairing::{plan, MethodInput, Source};
use crate::eval::perturb::perturb_corpus;
use crate::eval::report::{write_all, EvalOutput};
use crate::eval::rows::EvalOptions;
use crate::eval::summary::{noise_floor, summarize};
use crate::spec::{resolve, CorpusSpec};

#[derive(Debug, Args)]
pub struct BenchEvalArgs {
    /// Corpus: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long, value_name = "SPEC|DIR", default_value = "builtin")]
    pub corpus: String,
    /// Timed repetitions per mesh (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 21, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// Pairs of the end-to-end run.
    #[arg(long, value_name = "N", default_value_t = 500)]
    pub pairs: usize,
    /// Skip the Python comparison.
    #[arg(long)]
    pub no_python: bool,
    /// Skip the whole-corpus throughput pass.
    #[arg(long)]
    pub no_corpus: bool,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn median_time(runs: u32, mut f: impl FnMut()) -> Duration {
    f(); // warm caches and the allocator once
    let mut t: Vec<Duration> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    t.sort_unstable();
    t[t.len() / 2]
}

/// Midpoint subdivision (each triangle into four, shared edge midpoints): same surface, 4× faces.
pub fn subdivide(m: &Mesh) -> Mesh {
    let mut positions = m.positions.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(m.faces.len() * 2);
    let mut faces = Vec::with_capacity(m.faces.len() * 4);
    for &[a, b, c] in &m.faces {
        let mut midpoint = |x: u32, y: u32| -> u32 {
            *mid.entry((x.min(y), x.max(y))).or_insert_with(|| {
                let (p, q) = (positions[x as usize], positions[y as usize]);
                positions.push([0, 1, 2].map(|k| 0.5 * (p[k] + q[k])));
                (positions.len() - 1) as u32
            })
        };
        let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
        faces.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh::new(positions, faces)
}

struct Case {
    label: String,
    mesh: Mesh,
    noisy: Mesh,
}

#[derive(Default, Clone, Copy)]
struct PerMesh {
    si: f64,
    si_faces: usize,
    topo: f64,
    cdhd: f64,
}

fn time_case(c: &Case, runs: u32) -> PerMesh {
    let opts = CdHdOptions::default();
    let mut si_faces = 0;
    let si = median_time(runs, || si_faces = std::hint::black_box(self_intersections(&c.mesh, SiMode::Meshlab)).faces);
    let topo = median_time(runs, || {
        std::hint::black_box(analyze(&c.mesh, &TopologyOptions::default()));
    });
    let cdhd = median_time(runs, || {
        std::hint::black_box(mesh_cd_hd(&c.mesh, &c.noisy, &opts, 7).ok());
    });
    PerMesh { si: ms(si), si_faces, topo: ms(topo), cdhd: ms(cdhd) }
}

fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MESHBENCH_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let p = PathBuf::from("/root/.cache/meshbench/venv/bin/python");
    p.exists().then_some(p)
}

fn script() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../python-checks/bench/bench_eval.py"))
}

/// Runs the Python timer; returns its JSON (`si_ms`, `topo_ms`, `cdhd_ms`, `si_faces`, …).
fn run_python(py: &Path, mesh: &Path, noisy: &Path, runs: u32) -> Result<serde_json::Value, String> {
    let out = std::process::Command::new(py)
        .arg(script())
        .args(["--mesh", &mesh.display().to_string(), "--pred", &noisy.display().to_string(), "--runs", &runs.to_string(), "--fresh", "3"])
        .output()
        .map_err(|e| format!("{}: {e}", py.display()))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    serde_json::from_slice(&out.stdout).map_err(|e| format!("python output: {e}"))
}

pub fn bench_eval(args: &BenchEvalArgs) -> anyhow::Result<ExitCode> {
    let spec = CorpusSpec::from_cli_arg(Some(&args.corpus))?;
    let items = resolve(&spec)?;
    // Welded as `eval` and `check` prepare every mesh (adjacency by index needs it).
    let load = |i: &crate::corpus::CorpusItem| match i.load().ok()?.geometry {
        Geometry::Mesh(m) if !m.faces.is_empty() && m.validate().is_ok() => Some(metrics::topology::weld_exact(&m).0),
        _ => None,
    };
    let cores = rayon::current_num_threads();
    let load_avg = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("# bench eval — corpus {} ({} items), {} cores, load average {}", spec.origin_display(), items.len(), cores, load_avg.split_whitespace().take(3).collect::<Vec<_>>().join(" "));

    // The meshes closest to 5.8k and 3.5k faces (by the hint when known, else by loading).
    let faces_of: Vec<usize> = items.par_iter().map(|i| i.faces_hint.or_else(|| load(i).map(|m| m.faces.len())).unwrap_or(0)).collect();
    let closest = |target: usize| (0..items.len()).filter(|&i| faces_of[i] > 0).min_by_key(|&i| faces_of[i].abs_diff(target));
    let noisy = |m: &Mesh| apply(m, Perturbation::VertexNoise, 1).map(|r| r.0).unwrap_or_else(|_| m.clone());
    let mut cases = Vec::new();
    if let Some(i) = closest(5800).and_then(|i| load(&items[i]).map(|m| (i, m))) {
        let (i, m) = i;
        cases.push(Case { label: format!("{} ({} faces)", items[i].name, m.faces.len()), noisy: noisy(&m), mesh: m.clone() });
        let big = subdivide(&subdivide(&m));
        cases.push(Case { label: format!("{} subdivided ×16 ({} faces)", items[i].name, big.faces.len()), noisy: noisy(&big), mesh: big });
    }
    if let Some((i, m)) = closest(3500).and_then(|i| load(&items[i]).map(|m| (i, m))) {
        let big = subdivide(&subdivide(&m));
        cases.push(Case { label: format!("{} subdivided ×16 ({} faces)", items[i].name, big.faces.len()), noisy: noisy(&big), mesh: big });
    }
    if let Some((i, m)) = closest(5000).and_then(|i| load(&items[i]).map(|m| (i, m))) {
        if !cases.iter().any(|c| c.mesh.faces.len() == m.faces.len()) {
            cases.push(Case { label: format!("{} ({} faces)", items[i].name, m.faces.len()), noisy: noisy(&m), mesh: m });
        }
    }
    cases.sort_by_key(|c| c.mesh.faces.len());

    let py = if args.no_python { None } else { python() };
    if !args.no_python && py.is_none() {
        println!("(Python comparison skipped: no $MESHBENCH_PYTHON and no /root/.cache/meshbench/venv/bin/python)");
    }
    let tmp = std::env::temp_dir().join(format!("meshbench-bench-eval-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    println!("\n## Per mesh, single thread (median of {} runs; CD/HD = normalise + sample 1,024 each + CD + HD vs the vertex-noise copy)\n", args.runs);
    println!("| mesh | faces | SI faces | SI ms | PyMeshLab SI ms | ratio | topology ms | PyMeshLab topo ms | ratio | CD/HD ms | trimesh+scipy ms | ratio |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (k, c) in cases.iter().enumerate() {
        let r = time_case(c, args.runs);
        let pyr = py.as_ref().map(|p| {
            let a = tmp.join(format!("case{k}.obj"));
            let b = tmp.join(format!("case{k}_noisy.obj"));
            mesh::io::write_obj(&a, &c.mesh).and_then(|_| mesh::io::write_obj(&b, &c.noisy)).map_err(|e| e.to_string()).and_then(|_| run_python(p, &a, &b, args.runs))
        });
        let get = |key: &str| pyr.as_ref().and_then(|r| r.as_ref().ok()).and_then(|v| v.get(key)).and_then(|x| x.as_f64());
        let cell = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.3}"));
        let ratio = |p: Option<f64>, ours: f64| p.map_or("—".into(), |x| format!("{:.1}×", x / ours));
        println!(
            "| {} | {} | {} | {:.3} | {} | {} | {:.3} | {} | {} | {:.3} | {} | {} |",
            c.label,
            c.mesh.faces.len(),
            r.si_faces,
            r.si,
            cell(get("si_ms")),
            ratio(get("si_ms"), r.si),
            r.topo,
            cell(get("topo_ms")),
            ratio(get("topo_ms"), r.topo),
            r.cdhd,
            cell(get("cdhd_ms")),
            ratio(get("cdhd_ms"), r.cdhd)
        );
        if let Some(Err(e)) = &pyr {
            println!("(python failed on this mesh: {e})");
        } else if let Some(si_py) = get("si_faces") {
            if si_py as usize != r.si_faces {
                println!("(note: PyMeshLab selected {si_py} faces, ours {} — PyMeshLab's OBJ loader drops repeated-index faces and does not weld)", r.si_faces);
            }
        }
    }
    if py.is_some() {
        println!("\nPyMeshLab figures: minimum over 3 fresh processes of the first call in that process (metrics.md §2.8); trimesh+scipy: median of the runs in one process.");
    }

    if !args.no_corpus {
        let meshes: Vec<Mesh> = items.par_iter().filter_map(load).collect();
        let faces: usize = meshes.iter().map(|m| m.faces.len()).sum();
        let opts = CdHdOptions::default();
        let noisy_all: Vec<Mesh> = meshes.par_iter().map(noisy).collect();
        let pass = |threads: usize| -> [Duration; 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
            pool.install(|| {
                let t = Instant::now();
                meshes.par_iter().for_each(|m| {
                    std::hint::black_box(self_intersections(m, SiMode::Meshlab));
                });
                let si = t.elapsed();
                let t = Instant::now();
                meshes.par_iter().for_each(|m| {
                    std::hint::black_box(analyze(m, &TopologyOptions::default()));
                });
                let topo = t.elapsed();
                let t = Instant::now();
                meshes.par_iter().zip(&noisy_all).for_each(|(m, n)| {
                    std::hint::black_box(mesh_cd_hd(m, n, &opts, 7).ok());
                });
                [si, topo, t.elapsed()]
            })
        };
        let one = pass(1);
        let all = pass(cores);
        println!("\n## Whole corpus: {} meshes, {} faces — wall time (per mesh)\n", meshes.len(), faces);
        println!("| work | 1 thread | {cores} threads | speed-up |");
        println!("|---|---:|---:|---:|");
        for (k, name) in ["self-intersection", "topology", "CD/HD"].iter().enumerate() {
            let per = |d: Duration| ms(d) / meshes.len().max(1) as f64;
            println!("| {name} | {:.1} ms ({:.3}) | {:.1} ms ({:.3}) | {:.2}× |", ms(one[k]), per(one[k]), ms(all[k]), per(all[k]), ms(one[k]) / ms(all[k]).max(1e-9));
        }
    }

    // End to end: ground truths × the 5 perturbation kinds.
    let kinds = Perturbation::ALL.len();
    let n_gt = args.pairs.div_ceil(kinds).min(items.len());
    let gt_dir = tmp.join("gt");
    let pred_dir = tmp.join("pred");
    std::fs::create_dir_all(&gt_dir)?;
    let chosen = &items[..n_gt];
    for (k, it) in chosen.iter().enumerate() {
        if let Some(m) = load(it) {
            mesh::io::write_obj(&gt_dir.join(format!("m{k:04}.obj")), &m).with_context(|| "writing benchmark ground truth")?;
        }
    }
    let gt_spec = CorpusSpec::dir(&gt_dir);
    let gt_items = resolve(&gt_spec)?;
    perturb_corpus(&gt_items, &pred_dir, 0, &BatchOptions::default());
    let methods: Vec<MethodInput> = Perturbation::ALL.iter().map(|k| MethodInput { name: k.name().into(), dir: pred_dir.join(k.name()), tokenizer: None }).collect();
    let opts = EvalOptions::default();
    let out_dir = tmp.join("report");
    let t = Instant::now();
    let p = plan(&Source::Corpus(gt_spec.clone()), &methods, None).map_err(anyhow::Error::msg)?;
    let rows = crate::eval::run(&p, &opts);
    let summaries = summarize(&rows, 0, None);
    let noise = noise_floor(&rows, 0);
    let out = EvalOutput { rows: &rows, summaries: &summaries, noise: &noise, unpaired: &p.unpaired, opts: &opts, gt_source: "bench", command: "bench" };
    write_all(&out, &out_dir)?;
    let wall = t.elapsed();
    let ok = rows.iter().filter(|r| r.is_ok()).count();
    println!(
        "\n## eval end to end: {} pairs ({} ground truths × {kinds} kinds; {ok} ok) on {cores} threads: {:.2} s (load, check GT and prediction, sample, CD/HD, proxy, noise floor, all reports and plots){}",
        rows.len(),
        n_gt,
        wall.as_secs_f64(),
        if rows.len() < args.pairs { format!(" — the corpus has only {} meshes, fewer than the {} pairs asked", items.len(), args.pairs) } else { String::new() }
    );
    if let Some(kb) = super::bench::peak_rss_kb() {
        println!("peak RSS of this process: {:.1} MB", kb as f64 / 1024.0);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(ExitCode::from(super::EXIT_OK))
}
