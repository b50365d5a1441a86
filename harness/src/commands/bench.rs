//! `meshbench bench tokenize`: times real work only — each tokenizer's reference preprocessing +
//! encode over the corpus on a 1-thread pool and on the global pool (`--passes`), the encode of
//! one ~5,000-face mesh (`--runs`), and the complete `table1` pipeline (load, both protocols, every
//! tokenizer, every metric, every report file; `--table1-runs`). Every row gives min / median /
//! max. The authors' per-mesh medians (tokenizers.md §5.1b) are published figures, not run here,
//! and are labelled so. `--json FILE` writes the machine-readable summary.

use std::io::Write;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use mesh::{Geometry, Mesh};
use rayon::prelude::*;
use tokenizers::{Options, Tokenizer};

use crate::batch::BatchOptions;
use crate::timing::{peak_rss_kb, Stats};
use crate::cli::BenchTokenizeArgs;
use crate::corpus::CorpusItem;
use crate::spec::{resolve, CorpusSpec, Protocol};
use crate::provenance::Provenance;
use crate::table1::report::write_all;
use crate::table1::{self, anchors, Config, CHUNK};

/// Reference preprocessing + encode of one mesh; `Some(faces encoded)` on success.
fn tokenize_one(tok: &dyn Tokenizer, mesh: &Mesh) -> Option<usize> {
    let p = tok.prepare_reference(mesh).ok()?;
    tok.encode(&p.mesh).ok().map(|e| e.faces_encoded())
}

/// What [`tokenize_one`]'s work ended in, for the throughput counts.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Ok,
    /// The reference code refuses the mesh (a finding; the work up to the refusal is timed).
    Rejected,
    Failed,
}

fn tokenize_outcome(tok: &dyn Tokenizer, mesh: &Mesh) -> Outcome {
    let Ok(p) = tok.prepare_reference(mesh) else { return Outcome::Failed };
    match tok.encode(&p.mesh) {
        Ok(_) => Outcome::Ok,
        Err(tokenizers::EncodeError::Rejected(_)) => Outcome::Rejected,
        Err(_) => Outcome::Failed,
    }
}

fn load_mesh(item: &CorpusItem) -> Option<Mesh> {
    match item.load().ok()?.geometry {
        Geometry::Mesh(m) => Some(m),
        Geometry::Points(_) => None,
    }
}

#[derive(Default, Clone)]
struct Throughput {
    /// Per pass, per pool (1 thread, all): summed over chunks.
    time: Vec<[Duration; 2]>,
    meshes: usize,
    faces_input: usize,
    failed: usize,
    rejected: usize,
}

pub fn tokenize(args: &BenchTokenizeArgs) -> anyhow::Result<ExitCode> {
    let spec = CorpusSpec::from_cli_arg(Some(&args.corpus))?;
    let items = resolve(&spec)?;
    let config = Config::new(&args.tokenizers, vec![Protocol::Reference], Options::default()).map_err(anyhow::Error::msg)?;
    let all_threads = rayon::current_num_threads();
    let single = rayon::ThreadPoolBuilder::new().num_threads(1).build().context("building a 1-thread pool")?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "# bench tokenize: corpus {} ({} meshes), {} threads for \"all cores\"\n", spec.name, items.len(), all_threads)?;

    // Throughput: chunks are loaded (untimed), then every tokenizer runs over the chunk on both pools.
    let passes = args.passes as usize;
    let mut per_tok = vec![Throughput { time: vec![[Duration::ZERO; 2]; passes], ..Throughput::default() }; config.tokenizers.len()];
    let mut face_counts: Vec<Option<usize>> = Vec::with_capacity(items.len());
    let mut load_time = Duration::ZERO;
    for chunk in items.chunks(CHUNK) {
        let t0 = Instant::now();
        let meshes: Vec<Option<Mesh>> = chunk.par_iter().map(load_mesh).collect();
        load_time += t0.elapsed();
        face_counts.extend(meshes.iter().map(|m| m.as_ref().map(|m| m.faces.len())));
        let loaded: Vec<&Mesh> = meshes.iter().flatten().collect();
        for (t, tok) in config.tokenizers.iter().enumerate() {
            let tok = tok.as_ref();
            let mut counts = [(0usize, 0usize); 2];
            for pass in 0..passes {
                for (k, pool_threads) in [1usize, all_threads].into_iter().enumerate() {
                    let work = || {
                        let outcomes: Vec<Outcome> = loaded.par_iter().map(|m| tokenize_outcome(tok, m)).collect();
                        let n = |o: Outcome| outcomes.iter().filter(|&&x| x == o).count();
                        (n(Outcome::Failed), n(Outcome::Rejected))
                    };
                    let t0 = Instant::now();
                    counts[k] = if pool_threads == 1 { single.install(work) } else { work() };
                    per_tok[t].time[pass][k] += t0.elapsed();
                }
            }
            per_tok[t].meshes += loaded.len();
            per_tok[t].faces_input += loaded.iter().map(|m| m.faces.len()).sum::<usize>();
            per_tok[t].failed += counts[0].0;
            per_tok[t].rejected += counts[0].1;
        }
    }
    let unloadable = face_counts.iter().filter(|c| c.is_none()).count();
    writeln!(out, "## Throughput: reference preprocessing + encode (loading excluded: {:.2} s on {all_threads} threads; {unloadable} unloadable meshes skipped)\n", load_time.as_secs_f64())?;
    writeln!(out, "meshes/s and faces/s: median (min–max) over {passes} passes; mean ms/mesh from the median 1-thread rate.\n")?;
    writeln!(
        out,
        "| tokenizer | meshes | failed | rejected | 1 thread: meshes/s | faces/s | mean ms/mesh | {all_threads} threads: meshes/s | faces/s | \
         speed-up (medians) | reference code ms/mesh, median / mean (measured elsewhere, not this run) |"
    )?;
    writeln!(out, "|:---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")?;
    let mut rates: Vec<[Stats; 2]> = Vec::new();
    for (tok, th) in config.tokenizers.iter().zip(&per_tok) {
        let rate = |n: usize, k: usize| Stats::of(th.time.iter().map(|t| n as f64 / t[k].as_secs_f64().max(1e-12)).collect());
        let (m1, f1, ma, fa) = (rate(th.meshes, 0), rate(th.faces_input, 0), rate(th.meshes, 1), rate(th.faces_input, 1));
        let reference = anchors::original_code_shared_corpus(tok.name()).and_then(|a| a.median_ms_per_mesh.map(|m| (m, a.mean_ms_per_mesh)));
        let reference = match reference {
            Some((median, Some(mean))) => format!("{median} / {mean}"),
            Some((median, None)) => format!("{median} / —"),
            None => "—".into(),
        };
        writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {:.3} | {} | {} | {:.2}× | {reference} |",
            tok.name(),
            th.meshes,
            th.failed,
            th.rejected,
            m1.cell(0),
            f1.cell(0),
            1e3 / m1.median.max(1e-12),
            ma.cell(0),
            fa.cell(0),
            ma.median / m1.median.max(1e-12)
        )?;
        rates.push([m1, ma]);
    }
    writeln!(
        out,
        "\nfaces/s counts faces of the mesh as loaded; *rejected* = meshes the reference code refuses (timed up to the refusal). \
         The last column is the authors' own code on the shared 1,500-mesh corpus (tokenizers.md §5.1b, tokenizers-2.md; \
         preprocessing + tokenizer + their round-trip check, in-process, on a shared 2-core machine): measured elsewhere, \
         not in this run and not on this corpus unless it is that one. Peak RSS so far: {}\n",
        rss_text()
    )?;

    // Single-mesh encode time on the mesh closest to the target face count; a tokenizer whose
    // reference code refuses that mesh (TreeMeshGPT on non-manifold input, Silksong's structure
    // limits) is timed on the closest mesh it accepts, and the row says so.
    let mut by_distance: Vec<(usize, usize)> =
        face_counts.iter().enumerate().filter_map(|(i, c)| c.map(|c| (c.abs_diff(args.target_faces), i))).collect();
    by_distance.sort_unstable();
    let mut encode_medians: std::collections::HashMap<String, f64> = Default::default();
    if let Some(&(_, i)) = by_distance.first() {
        let mesh = load_mesh(&items[i]).context("reloading the timed mesh")?;
        writeln!(
            out,
            "## One mesh: {} ({} faces as loaded), median of {} runs, 1 thread\n",
            items[i].name,
            mesh.faces.len(),
            args.runs
        )?;
        writeln!(
            out,
            "Times in ms, median (min–max). \"authors' pipeline\" is the **published** median per mesh of the authors' own code on the \
             shared corpus (tokenizers.md §5.1b: Python pipelines, EdgeRunner's C++), not measured in this run; the ratio compares it with \
             meshbench's preprocessing + encode median. A tokenizer whose reference code rejects this mesh is timed on the closest mesh \
             (by faces) that it accepts, named in its row.\n"
        )?;
        writeln!(out, "| tokenizer | mesh | faces encoded | tokens | encode | preprocessing + encode | authors' pipeline (published) | median per mesh (published) | ratio |")?;
        writeln!(out, "|:---|:---|---:|---:|---:|---:|:---|---:|---:|")?;
        for tok in &config.tokenizers {
            let tok = tok.as_ref();
            let mut first_refusal: Option<String> = None;
            let mut chosen = None;
            for (k, &(_, j)) in by_distance.iter().enumerate() {
                let loaded;
                let m = if k == 0 {
                    &mesh
                } else {
                    match load_mesh(&items[j]) {
                        Some(l) => {
                            loaded = l;
                            &loaded
                        }
                        None => continue,
                    }
                };
                let refusal = match tok.prepare_reference(m) {
                    Err(e) => format!("preprocessing failed: {e}"),
                    Ok(prepared) => match tok.encode(&prepared.mesh) {
                        Ok(enc) => {
                            chosen = Some((j, m.clone(), prepared, enc));
                            break;
                        }
                        Err(tokenizers::EncodeError::Rejected(reason)) => format!("rejected by the reference: {reason}"),
                        Err(e) => format!("encode failed: {e}"),
                    },
                };
                first_refusal.get_or_insert(refusal);
            }
            let Some((j, m, prepared, enc)) = chosen else {
                let why = first_refusal.unwrap_or_else(|| "no mesh".into());
                writeln!(out, "| {} | {} (and every other mesh of the corpus) | {why} | | | | | | |", tok.name(), items[i].name)?;
                continue;
            };
            let mesh_cell = if j == i {
                items[j].name.clone()
            } else {
                format!(
                    "{} ({} faces; {} — {})",
                    items[j].name,
                    m.faces.len(),
                    items[i].name,
                    first_refusal.as_deref().unwrap_or("refused")
                )
            };
            let encode: Vec<Duration> = (0..args.runs)
                .map(|_| {
                    let t0 = Instant::now();
                    std::hint::black_box(tok.encode(std::hint::black_box(&prepared.mesh)).ok());
                    t0.elapsed()
                })
                .collect();
            let full: Vec<Duration> = (0..args.runs)
                .map(|_| {
                    let t0 = Instant::now();
                    std::hint::black_box(tokenize_one(tok, std::hint::black_box(&m)));
                    t0.elapsed()
                })
                .collect();
            let (encode, full) = (Stats::of_ms(&encode), Stats::of_ms(&full));
            encode_medians.insert(tok.name().to_string(), encode.median);
            let published = anchors::original_code_shared_corpus(tok.name()).and_then(|a| a.median_ms_per_mesh.map(|t| (a.pipeline, t)));
            writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                tok.name(),
                mesh_cell,
                enc.faces_encoded(),
                enc.tokens.len(),
                encode.cell(3),
                full.cell(3),
                published.map_or("—", |p| p.0),
                published.map_or("—".into(), |p| format!("{}", p.1)),
                published.map_or("—".into(), |p| format!("{:.0}×", p.1 / full.median.max(1e-12)))
            )?;
        }
        writeln!(out)?;
    }

    let mut table1_wall: Option<Stats> = None;
    if !args.no_table1 {
        // A private folder under the system temp dir, removed afterwards, unless --table1-out is given.
        let (dir, remove) = match &args.table1_out {
            Some(d) => (d.clone(), false),
            None => (std::env::temp_dir().join(format!("meshbench-bench-table1-{}", std::process::id())), true),
        };
        let mut walls = Vec::new();
        let mut last = None;
        for _ in 0..args.table1_runs {
            let t0 = Instant::now();
            let items = resolve(&spec)?;
            let full = Config::new(&args.tokenizers, vec![Protocol::Reference, Protocol::Common], Options::default()).map_err(anyhow::Error::msg)?;
            let run = table1::run(&items, &full, &BatchOptions { shard: None, progress: false, label: String::new() });
            let summaries = run.summaries();
            let command = format!("meshbench table1 --corpus {} (timed inside bench tokenize)", args.corpus);
            let source = crate::provenance::corpus_source(&spec);
            let prov = Provenance { corpus: &spec.name, corpus_source: &source, command: &command };
            let written = write_all(&run, &summaries, &prov, &dir)?;
            walls.push(t0.elapsed().as_secs_f64());
            let failed: usize = summaries.iter().map(|s| s.failed).sum();
            last = Some((run.meshes, full.tokenizers.len(), run.rows.len(), failed, written.len()));
        }
        if remove {
            let _ = std::fs::remove_dir_all(&dir);
        }
        let wall = Stats::of(walls);
        table1_wall = Some(wall);
        if let Some((meshes, toks, rows, failed, files)) = last {
            writeln!(
                out,
                "## Full Table 1: {} s wall, median (min–max) of {} runs, on {all_threads} threads ({meshes} meshes × {toks} tokenizers × 2 protocols = {rows} rows, {failed} failed; load, \
                 preprocessing, encode, decode + round trip, all metrics, {files} report files)\n",
                wall.cell(2),
                args.table1_runs,
            )?;
        }
    }

    if let Some(path) = &args.json {
        let rows: Vec<serde_json::Value> = config
            .tokenizers
            .iter()
            .zip(&rates)
            .map(|(tok, r)| {
                serde_json::json!({
                    "tokenizer": tok.name(),
                    "meshes_per_s_1_thread": r[0].median,
                    "meshes_per_s_all": r[1].median,
                    "encode_ms_median": encode_medians.get(tok.name()),
                })
            })
            .collect();
        let doc = serde_json::json!({ "table1_wall_s": table1_wall, "rows": rows });
        std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n").with_context(|| format!("writing {}", path.display()))?;
    }

    writeln!(out, "Peak RSS (VmHWM): {}\n", rss_text())?;
    writeln!(out, "## Published anchors — not measured in this run\n")?;
    writeln!(out, "The authors' code on the shared 1,500-mesh CC0 corpus (tokenizers.md §5.1b), median time per mesh; no Python pipeline runs here, so no ratio is computed:\n")?;
    writeln!(out, "| tokenizer | original pipeline | median per mesh (ms) | mean per mesh (ms) |\n|:---|:---|---:|---:|")?;
    for tok in &config.tokenizers {
        if let Some(a) = anchors::original_code_shared_corpus(tok.name()) {
            if let Some(t) = a.median_ms_per_mesh {
                let mean = a.mean_ms_per_mesh.map_or_else(|| "—".to_string(), |m| m.to_string());
                writeln!(out, "| {} | {} | {t} | {mean} |", tok.name(), a.pipeline)?;
            }
        }
    }
    writeln!(out, "\nWhole corpus, original code: {}.", anchors::ORIGINAL_CODE_CORPUS_SECONDS)?;
    Ok(ExitCode::from(crate::exit::EXIT_OK))
}

fn rss_text() -> String {
    peak_rss_kb().map_or_else(|| "unavailable (no /proc/self/status)".into(), |kb| format!("{:.1} MB", kb as f64 / 1024.0))
}
