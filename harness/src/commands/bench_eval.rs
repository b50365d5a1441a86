//! `meshbench bench eval`: times the evaluation's real work.
//!
//! * per mesh (min / median / max of `--runs` warm runs in this process, and of `--fresh` fresh
//!   processes timing their first call, meshes welded first as `eval` does; the Python tools get
//!   the same welded meshes): self-intersection (meshlab mode, the per-face search `check` runs,
//!   and exact mode, which has no Python reference in the pinned tools), topology (weld + analysis),
//!   sampling + CD + HD of the mesh against its vertex-noise copy — on a ~5.8k-face corpus mesh
//!   and on 50k–100k-face meshes made by midpoint subdivision in code; all on one thread, and
//!   meshlab-mode self-intersection once more on all cores for meshes large enough that its
//!   search uses them ([`metrics::intersection::sweep::PARALLEL_FROM`] faces or more);
//! * the same three over the whole corpus on a 1-thread pool and on all cores (throughput);
//! * `eval` end to end on 500 pairs (100 ground truths × the 5 perturbation kinds; fewer when the
//!   corpus is smaller, said so), reports included;
//! * the same per-mesh work in Python in the same run (PyMeshLab self-intersection and
//!   `get_topological_measures`, each the first call in a fresh process as metrics.md §2.8
//!   requires; trimesh + scipy sampling + CD/HD) via `python-checks/bench/bench_eval.py`, with
//!   the ratio. Python: `$MESHBENCH_PYTHON`, else `$MESHBENCH_VENV/bin/python` (default venv
//!   `~/.cache/meshbench/venv`, the one `scripts/test.sh` makes); the script from
//!   `$MESHBENCH_PYTHON_CHECKS` (the `python-checks` directory), else from the `python-checks/`
//!   of the working directory or a parent; skipped with a message saying which is missing.
//! * `--json FILE`: `{"machine": {...}, "rows": [{"work", "mesh", "faces", "meshbench_ms":
//!   {"min", "median", "max"}, "python_ms": {...} | null, "ratio"}]}` with `work` one of
//!   `self_intersection`, `self_intersection_exact`, `topology`, `cd_hd` (one thread) and
//!   `self_intersection_threads` (all cores, with a `threads` field); `meshbench_ms` is the warm figure and `ratio` is
//!   python median / meshbench median; each row also carries `meshbench_fresh_ms` (first call in
//!   fresh processes, or null) and `ratio_like_for_like` (fresh vs fresh for PyMeshLab, whose
//!   figure is a first call; warm vs warm for trimesh+scipy), the ratio the tables print.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use mesh::perturb::{apply, Perturbation};
use mesh::{Geometry, Mesh};
use metrics::distance::{mesh_cd_hd, CdHdOptions};
use metrics::intersection::{intersecting_faces, BroadPhase, SiMode, DEFAULT_MAX_PAIRS};
use metrics::topology::{analyze, TopologyOptions};
use rayon::prelude::*;

use crate::cli::BenchEvalArgs;
use crate::timing::{machine, Stats};
use crate::batch::BatchOptions;
use crate::eval::pairing::{plan, MethodInput, Source};
use crate::eval::perturb::perturb_corpus;
use crate::eval::report::{write_all, EvalOutput};
use crate::eval::rows::EvalOptions;
use crate::eval::summary::{noise_floor, summarize};
use crate::spec::{resolve, CorpusSpec};
use crate::run::{plan_suite, run_suite, RunOptions};
use crate::suite::{EvalMethod, MethodSource};

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// One warm-up call, then `runs` timed calls.
fn times(runs: u32, mut f: impl FnMut()) -> Stats {
    f(); // warm caches and the allocator once
    let t: Vec<Duration> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    Stats::of_ms(&t)
}

/// The self-intersection work `check` and `eval` run: per-face verdicts in `mode`.
fn si_faces(m: &Mesh, mode: SiMode) -> usize {
    intersecting_faces(m, mode, BroadPhase::default(), DEFAULT_MAX_PAIRS).faces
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
    si: Stats,
    si_faces: usize,
    si_exact: Stats,
    topo: Stats,
    cdhd: Stats,
    /// meshlab-mode self-intersection on the caller's pool (all cores), for meshes whose search
    /// uses threads.
    si_threads: Option<Stats>,
}

/// Times one mesh's work on a 1-thread pool, and the threaded self-intersection search on the
/// caller's pool when the mesh is large enough to use it.
fn time_case(c: &Case, runs: u32) -> PerMesh {
    let threaded = c.mesh.faces.len() >= metrics::intersection::sweep::PARALLEL_FROM && rayon::current_num_threads() > 1;
    let si_threads = threaded.then(|| {
        times(runs, || {
            std::hint::black_box(si_faces(&c.mesh, SiMode::Meshlab));
        })
    });
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    PerMesh { si_threads, ..one.install(|| time_case_one_thread(c, runs)) }
}

fn time_case_one_thread(c: &Case, runs: u32) -> PerMesh {
    let opts = CdHdOptions::default();
    let mut faces = 0;
    let si = times(runs, || faces = std::hint::black_box(si_faces(&c.mesh, SiMode::Meshlab)));
    let si_exact = times(runs, || {
        std::hint::black_box(si_faces(&c.mesh, SiMode::Exact));
    });
    let topo = times(runs, || {
        std::hint::black_box(analyze(&c.mesh, &TopologyOptions::default()));
    });
    let cdhd = times(runs, || {
        std::hint::black_box(mesh_cd_hd(&c.mesh, &c.noisy, &opts, 7).ok());
    });
    PerMesh { si, si_faces: faces, si_exact, topo, cdhd, si_threads: None }
}

/// The first call of one work in this (fresh) process, in ms (`--fresh-one`).
fn fresh_one(work: &str, mesh: &Path, pred: &Path) -> anyhow::Result<f64> {
    let load = |p: &Path| -> anyhow::Result<Mesh> {
        match mesh::io::load(p)?.geometry {
            Geometry::Mesh(m) => Ok(metrics::topology::weld_exact(&m).0),
            Geometry::Points(_) => anyhow::bail!("{}: no faces", p.display()),
        }
    };
    let m = load(mesh)?;
    let t = Instant::now();
    match work {
        "si" => {
            std::hint::black_box(si_faces(&m, SiMode::Meshlab));
        }
        "si-exact" => {
            std::hint::black_box(si_faces(&m, SiMode::Exact));
        }
        "topo" => {
            std::hint::black_box(analyze(&m, &TopologyOptions::default()));
        }
        "cdhd" => {
            let n = load(pred)?;
            let t = Instant::now();
            std::hint::black_box(mesh_cd_hd(&m, &n, &CdHdOptions::default(), 7).ok());
            return Ok(ms(t.elapsed()));
        }
        other => anyhow::bail!("unknown --fresh-one work {other:?} (si, si-exact, topo, cdhd)"),
    }
    Ok(ms(t.elapsed()))
}

/// `n` fresh meshbench processes on `threads` threads, each timing its first call of `work`.
fn fresh_stats(work: &str, threads: usize, mesh: &Path, pred: &Path, n: u32) -> Result<Stats, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut v = Vec::new();
    for _ in 0..n {
        let out = std::process::Command::new(&exe)
            .args(["--threads", &threads.to_string(), "bench", "eval", "--fresh-one", work, "--fresh-mesh"])
            .arg(mesh)
            .arg("--fresh-pred")
            .arg(pred)
            .output()
            .map_err(|e| format!("{}: {e}", exe.display()))?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
        }
        let text = String::from_utf8_lossy(&out.stdout);
        v.push(text.trim().parse::<f64>().map_err(|e| format!("fresh process printed {text:?}: {e}"))?);
    }
    Ok(Stats::of(v))
}

/// `$MESHBENCH_PYTHON`, else the test venv's python (`$MESHBENCH_VENV`, default
/// `~/.cache/meshbench/venv`, as `scripts/test.sh`).
fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MESHBENCH_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let venv = match std::env::var_os("MESHBENCH_VENV") {
        Some(v) => PathBuf::from(v),
        None => PathBuf::from(std::env::var_os("HOME")?).join(".cache/meshbench/venv"),
    };
    let p = venv.join("bin/python");
    p.exists().then_some(p)
}

/// Where `python-checks/bench/bench_eval.py` lives, found at run time (a binary built in another
/// clone must not reach into that clone): `$MESHBENCH_PYTHON_CHECKS` (the `python-checks`
/// directory), else the first `python-checks/` in the working directory or one of its parents
/// (the repository you run from). `Err` says where it looked.
pub fn script() -> Result<PathBuf, String> {
    const REL: &str = "bench/bench_eval.py";
    if let Some(dir) = std::env::var_os("MESHBENCH_PYTHON_CHECKS") {
        let p = PathBuf::from(dir).join(REL);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!("$MESHBENCH_PYTHON_CHECKS is set but {} does not exist", p.display()))
        };
    }
    let cwd = std::env::current_dir().map_err(|e| format!("working directory: {e}"))?;
    for dir in cwd.ancestors() {
        let p = dir.join("python-checks").join(REL);
        if p.is_file() {
            return Ok(p);
        }
    }
    Err(format!(
        "python-checks/{REL} not found in {} or any parent directory; run from a meshbench checkout or set $MESHBENCH_PYTHON_CHECKS to its python-checks directory",
        cwd.display()
    ))
}

/// Runs the Python timer; returns its JSON (`si_ms`, `topo_ms`, `cdhd_ms`, `si_faces`, …).
fn run_python(py: &Path, script: &Path, mesh: &Path, noisy: &Path, runs: u32, fresh: u32) -> Result<serde_json::Value, String> {
    let out = std::process::Command::new(py)
        .arg(script)
        .args(["--mesh", &mesh.display().to_string(), "--pred", &noisy.display().to_string(), "--runs", &runs.to_string(), "--fresh", &fresh.to_string()])
        .output()
        .map_err(|e| format!("{}: {e}", py.display()))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    serde_json::from_slice(&out.stdout).map_err(|e| format!("python output: {e}"))
}

pub fn bench_eval(args: &BenchEvalArgs) -> anyhow::Result<ExitCode> {
    if let Some(work) = &args.fresh_one {
        let (Some(m), Some(p)) = (&args.fresh_mesh, &args.fresh_pred) else {
            anyhow::bail!("--fresh-one needs --fresh-mesh and --fresh-pred");
        };
        println!("{}", fresh_one(work, m, p)?);
        return Ok(ExitCode::from(crate::exit::EXIT_OK));
    }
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
        println!("(Python comparison skipped: no $MESHBENCH_PYTHON and no python in $MESHBENCH_VENV or ~/.cache/meshbench/venv)");
    }
    let py = match py.map(|p| (p, script())) {
        Some((p, Ok(s))) => Some((p, s)),
        Some((_, Err(e))) => {
            println!("(Python comparison skipped: {e})");
            None
        }
        None => None,
    };
    let tmp = std::env::temp_dir().join(format!("meshbench-bench-eval-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    println!(
        "\n## Per mesh, single thread (and self-intersection on {cores} threads from {} faces) — median (min–max) in ms\n\nmeshbench warm: {} runs in this process after one warm-up, on a 1-thread pool; meshbench fresh: the first call in each of {} fresh processes (`--threads 1`); \
         the rows \"self-intersection, {cores} threads\": the same search on {cores} threads (warm in this process, fresh with `--threads {cores}`), for meshes of at least {} faces, where its sweep lists later strips' candidates on other threads (the same results: metrics::intersection::sweep); \
         PyMeshLab: the first call of its filter in each of {} fresh processes (metrics.md §2.8: later calls in one process give wrong counts); \
         trimesh+scipy: {} runs in one process. CD/HD = normalise + sample 1,024 each + CD + HD vs the vertex-noise copy. \
         Ratios: Python median / meshbench median, fresh vs fresh for PyMeshLab, warm vs warm for trimesh+scipy.\n",
        metrics::intersection::sweep::PARALLEL_FROM, args.runs, args.fresh, metrics::intersection::sweep::PARALLEL_FROM, args.fresh, args.runs
    );
    println!("| mesh | faces | work | meshbench warm | meshbench fresh | Python tool | Python | ratio |");
    println!("|---|---:|---|---:|---:|---|---:|---:|");
    let mut json_rows = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let r = time_case(c, args.runs);
        let a = tmp.join(format!("case{k}.obj"));
        let b = tmp.join(format!("case{k}_noisy.obj"));
        mesh::io::write_obj(&a, &c.mesh).and_then(|_| mesh::io::write_obj(&b, &c.noisy)).map_err(|e| anyhow::anyhow!("{e}"))?;
        let pyr = py.as_ref().map(|(p, script)| run_python(p, script, &a, &b, args.runs, args.fresh));
        let py_stats = |key: &str| -> Option<Stats> {
            let v = pyr.as_ref()?.as_ref().ok()?.get(key)?.as_array()?.iter().filter_map(|x| x.as_f64()).collect::<Vec<_>>();
            (!v.is_empty()).then(|| Stats::of(v))
        };
        let threads_label = format!("self-intersection, {cores} threads");
        let mut works = vec![
            ("self_intersection", "self-intersection", r.si, 1, "si", "si_runs_ms", "PyMeshLab"),
            // CGAL, the reference of exact mode, has no Python package in the pinned tools.
            ("self_intersection_exact", "self-intersection, exact mode", r.si_exact, 1, "si-exact", "", "—"),
            ("topology", "topology", r.topo, 1, "topo", "topo_runs_ms", "PyMeshLab"),
            ("cd_hd", "CD/HD", r.cdhd, 1, "cdhd", "cdhd_runs_ms", "trimesh+scipy"),
        ];
        if let Some(si_threads) = r.si_threads {
            works.insert(1, ("self_intersection_threads", threads_label.as_str(), si_threads, cores, "si", "si_runs_ms", "PyMeshLab"));
        }
        for (work, label, warm, threads, fresh_key, py_key, tool) in works {
            let fresh = fresh_stats(fresh_key, threads, &a, &b, args.fresh);
            let pys = py_stats(py_key);
            let like = if tool == "PyMeshLab" { fresh.as_ref().ok().copied() } else { Some(warm) };
            let ratio = |p: Option<Stats>, ours: Option<Stats>| match (p, ours) {
                (Some(p), Some(o)) if o.median > 0.0 => Some(p.median / o.median),
                _ => None,
            };
            println!(
                "| {} | {} | {label} | {} | {} | {tool} | {} | {} |",
                c.label,
                c.mesh.faces.len(),
                warm.cell(3),
                fresh.as_ref().map_or_else(|e| format!("failed: {e}"), |f| f.cell(3)),
                pys.map_or("—".into(), |p| p.cell(3)),
                ratio(pys, like).map_or("—".into(), |x| format!("{x:.1}×"))
            );
            json_rows.push(serde_json::json!({
                "work": work,
                "threads": threads,
                "mesh": c.label,
                "faces": c.mesh.faces.len(),
                "meshbench_ms": warm,
                "meshbench_fresh_ms": fresh.as_ref().ok(),
                "python_ms": pys,
                "ratio": ratio(pys, Some(warm)),
                "ratio_like_for_like": ratio(pys, like),
            }));
        }
        if let Some(Err(e)) = &pyr {
            println!("\n(python failed on this mesh: {e})\n");
        } else if let Some(si_py) = pyr.as_ref().and_then(|r| r.as_ref().ok()).and_then(|v| v.get("si_faces")).and_then(|x| x.as_u64()) {
            if si_py as usize != r.si_faces {
                println!("\n(note: PyMeshLab selected {si_py} faces, ours {} — PyMeshLab's OBJ loader drops repeated-index faces and does not weld)\n", r.si_faces);
            }
        }
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({ "machine": machine(), "rows": json_rows });
        std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n").with_context(|| format!("writing {}", path.display()))?;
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
                    std::hint::black_box(si_faces(m, SiMode::Meshlab));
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
        let ones: Vec<[Duration; 3]> = (0..args.passes).map(|_| pass(1)).collect();
        let alls: Vec<[Duration; 3]> = (0..args.passes).map(|_| pass(cores)).collect();
        println!("\n## Whole corpus: {} meshes, {} faces — ms per mesh, median (min–max) of {} passes\n", meshes.len(), faces, args.passes);
        println!("| work | 1 thread | {cores} threads | speed-up (medians) |");
        println!("|---|---:|---:|---:|");
        for (k, name) in ["self-intersection", "topology", "CD/HD"].iter().enumerate() {
            let per = |v: &[[Duration; 3]]| Stats::of(v.iter().map(|d| ms(d[k]) / meshes.len().max(1) as f64).collect());
            let (one, all) = (per(&ones), per(&alls));
            println!("| {name} | {} | {} | {:.2}× |", one.cell(3), all.cell(3), one.median / all.median.max(1e-12));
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
    let mut walls = Vec::new();
    let mut last = None;
    for _ in 0..args.passes {
        let t = Instant::now();
        // What `meshbench eval --gt --pred` does: pair, run the pairs as a suite (record, rows),
        // summarise and write every report.
        let p = plan(&Source::Corpus(gt_spec.clone()), &methods, None).map_err(anyhow::Error::msg)?;
        let described = methods.iter().map(|m| EvalMethod { name: m.name.clone(), source: MethodSource::Dir { dir: m.dir.clone(), tokenizer: None } }).collect();
        let suite = plan_suite("bench", "bench", described, p.clone(), opts.clone(), None);
        let run = run_suite(&suite, &RunOptions::default(), &tmp.join("run"))?;
        let rows = crate::run_rows::read_part_rows(&run.dir)?.1.eval;
        let summaries = summarize(&rows, 0, None);
        let noise = noise_floor(&rows, 0);
        let out = EvalOutput { rows: &rows, summaries: &summaries, noise: &noise, unpaired: &p.unpaired, opts: &opts, gt_source: "bench", command: "bench" };
        write_all(&out, &out_dir)?;
        walls.push(t.elapsed().as_secs_f64());
        last = Some(rows);
    }
    let rows = last.unwrap_or_default();
    let wall = Stats::of(walls);
    let ok = rows.iter().filter(|r| r.is_ok()).count();
    println!(
        "\n## eval end to end: {} pairs ({} ground truths × {kinds} kinds; {ok} ok) on {cores} threads: {} s, median (min–max) of {} passes (load, check GT and prediction, sample, CD/HD, proxy, noise floor, all reports and plots){}",
        rows.len(),
        n_gt,
        wall.cell(2),
        args.passes,
        if rows.len() < args.pairs { format!(" — the corpus has only {} meshes, fewer than the {} pairs asked", items.len(), args.pairs) } else { String::new() }
    );
    if let Some(kb) = crate::timing::peak_rss_kb() {
        println!("peak RSS of this process: {:.1} MB", kb as f64 / 1024.0);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(ExitCode::from(crate::exit::EXIT_OK))
}
