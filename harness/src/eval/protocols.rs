//! `meshbench eval --protocol NAME|all`: the same pairs scored under a peer paper's protocol
//! ([`metrics::protocol::preset`]), one report per protocol (`protocol-<name>.md`, `.json`), and
//! with `all` the side-by-side `protocols.md` (each method's headline figure under every protocol,
//! with its rank, and where the ranking differs from the Nautilus protocol's).
//!
//! The default `nautilus` protocol does not come here: `eval` keeps its own pipeline (Tables 2,
//! S1, S2) unchanged.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use mesh::Geometry;
use metrics::protocol::freemesh::topology_score_file;
use metrics::protocol::preset::{evaluate_pair, summarize, Aggregation, PresetSummary};
use metrics::protocol::{Metrics, Protocol};
use metrics::sampling::seed_for;
use rayon::prelude::*;

use crate::corpus::ItemSource;
use crate::eval::pairing::Plan;
use crate::eval::rows::load_prediction;

/// Options of a preset run.
#[derive(Clone, Debug)]
pub struct PresetOptions {
    /// Protocols to run (one, or all for `--protocol all`).
    pub protocols: Vec<Protocol>,
    /// Overrides each protocol's own sample count.
    pub samples: Option<usize>,
    pub seed: u64,
    pub aggregation: Aggregation,
}

/// One method's per-pair results: `(stem, metrics or error)`.
pub type MethodRows = Vec<(String, Result<Metrics, String>)>;

/// Scores every pair of `plan` under `protocol`, ground truths in parallel; rows per method, in
/// ground-truth order (deterministic for any thread count).
pub fn run_protocol(plan: &Plan, protocol: Protocol, samples: usize, seed: u64) -> Vec<MethodRows> {
    let per_stem: Vec<Vec<Result<Metrics, String>>> =
        plan.gt
            .par_iter()
            .map(|(stem, item)| {
                let gt = item.load().and_then(|l| match l.geometry {
                    Geometry::Mesh(m) => Ok(m),
                    Geometry::Points(_) => Err(
                        "ground truth is a point cloud; the protocols sample surfaces".to_string(),
                    ),
                });
                let pair_seed = seed_for(seed, stem);
                plan.methods
                    .iter()
                    .map(|m| -> Result<Metrics, String> {
                        let gt = gt.as_ref().map_err(|e| format!("ground truth: {e}"))?;
                        let item = m.preds.get(stem).ok_or_else(|| {
                            format!("no prediction of {} for {stem}", m.input.name)
                        })?;
                        let pred = load_prediction(item, m.input.tokenizer.as_deref())?;
                        let mut r = evaluate_pair(protocol, gt, &pred.mesh, samples, pair_seed)
                            .map_err(|e| e.to_string())?;
                        if protocol == Protocol::FreeMesh {
                            // TS reads the OBJ text itself (quads kept); other formats have no quads
                            if let ItemSource::File(p) = &item.source {
                                if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
                                    let ts = topology_score_file(p).map_err(|e| e.to_string())?;
                                    r.push(("TS".into(), ts.score));
                                }
                            }
                        }
                        Ok(r)
                    })
                    .collect()
            })
            .collect();
    (0..plan.methods.len())
        .map(|m| {
            plan.gt
                .iter()
                .zip(&per_stem)
                .map(|((stem, _), r)| (stem.clone(), r[m].clone()))
                .collect()
        })
        .collect()
}

fn describe(p: Protocol) -> &'static str {
    match p {
        Protocol::Nautilus => "each mesh on its own AABB, longest side 1.9; unsquared sum-of-means CD, max HD",
        Protocol::Bpt => "each mesh on its own AABB, longest side 1.9 (BPT metrics.py, pcu); CD = sum of the two unsquared directed means, HD = max",
        Protocol::MeshAnythingV2 => "shared frame: the GT's AABB, longest side 1 (±0.5), float32; CD = torch.cdist sum of means; face_ratio, success_ratio",
        Protocol::MeshRcnn => "both × 10/GT's longest AABB edge, uncentred, float32; Chamfer-L2 squared; NC, |NC|; P/R/F1 in % at τ = 0.1…0.5",
        Protocol::TreeMeshGpt => "UNVERIFIED (no metric code published): shared frame, GT's AABB centre, diagonal 1; CD unsquared sum of means; NC, |NC| as Mesh R-CNN",
        Protocol::FreeMesh => "pc_consistent: own AABB ±0.95 CD/HD; BER = boundary face-edges / 3F (process and noprocess loads); TS on the OBJ's own polygons",
        Protocol::PivotMesh => "each cloud centred on its mean, max radius 1; squared CD (per pair; the set metrics are `meshbench eval-set`)",
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| {
        if x.is_finite() {
            format!("{x:.6}")
        } else {
            format!("{x}")
        }
    })
}

/// `protocol-<name>.md`: one row per method.
pub fn protocol_md(
    protocol: Protocol,
    summaries: &[PresetSummary],
    samples: usize,
    seed: u64,
    command: &str,
) -> String {
    let mut s = format!("# Evaluation under the `{}` protocol\n\n", protocol.name());
    if !protocol.verified() {
        s.push_str("**Unverified protocol**: TreeMeshGPT publishes no metric code; frame from its inference code, metrics read from the paper text.\n\n");
    }
    let _ = writeln!(s, "Frame and metrics: {}.\n", describe(protocol));
    let _ = writeln!(s, "Samples per mesh: {samples} (seeded: seed {seed}, pair seed = seed_for(seed, stem); the peer's sampler is unseeded).\n");
    let names: Vec<String> = summaries
        .first()
        .map(|m| m.metrics.iter().map(|x| x.name.clone()).collect())
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "| method | pairs | evaluated | failed | {} |",
        names.join(" | ")
    );
    let _ = writeln!(s, "|:---|---:|---:|---:|{}", "---:|".repeat(names.len()));
    for m in summaries {
        let vals: Vec<String> = names
            .iter()
            .map(|n| cell(m.metrics.iter().find(|x| &x.name == n).and_then(|x| x.mean)))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            m.method,
            m.n_expected,
            m.n_evaluated,
            m.n_expected - m.n_evaluated,
            vals.join(" | ")
        );
    }
    s.push('\n');
    for m in summaries {
        let _ = writeln!(s, "{}: {}.", m.method, m.note);
        for (stem, e) in &m.failures {
            let _ = writeln!(s, "- failed {stem}: {e}");
        }
    }
    let _ = writeln!(s, "\nCommand: `{command}`");
    s
}

/// The headline figures of the side-by-side table: (protocol, metric, lower is better).
const HEADLINES: [(Protocol, &str, bool); 10] = [
    (Protocol::Nautilus, "CD", true),
    (Protocol::Bpt, "CD", true),
    (Protocol::Bpt, "HD", true),
    (Protocol::MeshAnythingV2, "CD", true),
    (Protocol::MeshRcnn, "Chamfer-L2", true),
    (Protocol::MeshRcnn, "F1@0.300000", false),
    (Protocol::TreeMeshGpt, "CD", true),
    (Protocol::FreeMesh, "CD", true),
    (Protocol::FreeMesh, "BER", true),
    (Protocol::PivotMesh, "CD_sq_pair", true),
];

fn ranks(vals: &[Option<f64>], lower_better: bool) -> Vec<Option<usize>> {
    vals.iter()
        .map(|v| {
            let v = (*v)?;
            let better = vals
                .iter()
                .flatten()
                .filter(|&&o| if lower_better { o < v } else { o > v })
                .count();
            Some(better + 1)
        })
        .collect()
}

/// `protocols.md`: the same predictions under every protocol side by side.
pub fn protocols_md(all: &[(Protocol, Vec<PresetSummary>)], command: &str) -> String {
    let methods: Vec<String> = all
        .first()
        .map(|(_, v)| v.iter().map(|m| m.method.clone()).collect())
        .unwrap_or_default();
    let mut s = "# The same predictions under every protocol\n\nEach cell: the method's mean under that protocol (rank among the methods, 1 = best).\n`treemeshgpt` is **unverified** (no published metric code).\n\n".to_string();
    let cols: Vec<(Protocol, &str, bool)> = HEADLINES
        .iter()
        .copied()
        .filter(|(p, _, _)| all.iter().any(|(q, _)| q == p))
        .collect();
    let header: Vec<String> = cols
        .iter()
        .map(|(p, m, _)| format!("{} {m}", p.name()))
        .collect();
    let _ = writeln!(s, "| method | {} |", header.join(" | "));
    let _ = writeln!(s, "|:---|{}", "---:|".repeat(cols.len()));
    let mut table: Vec<Vec<Option<f64>>> = vec![];
    for (p, metric, _) in &cols {
        let sums = &all.iter().find(|(q, _)| q == p).expect("present").1;
        table.push(
            methods
                .iter()
                .map(|m| {
                    sums.iter()
                        .find(|x| &x.method == m)
                        .and_then(|x| x.metrics.iter().find(|y| y.name == *metric))
                        .and_then(|y| y.mean)
                })
                .collect(),
        );
    }
    let rk: Vec<Vec<Option<usize>>> = table
        .iter()
        .zip(&cols)
        .map(|(v, c)| ranks(v, c.2))
        .collect();
    for (i, m) in methods.iter().enumerate() {
        let cells: Vec<String> = (0..cols.len())
            .map(|c| {
                format!(
                    "{} ({})",
                    cell(table[c][i]),
                    rk[c][i].map_or("—".into(), |r| r.to_string())
                )
            })
            .collect();
        let _ = writeln!(s, "| {m} | {} |", cells.join(" | "));
    }
    s.push('\n');
    if let Some(base) = cols
        .iter()
        .position(|c| c.0 == Protocol::Nautilus && c.1 == "CD")
    {
        for (c, col) in cols.iter().enumerate() {
            if c == base || col.1 == "BER" || col.1.starts_with("F1") || col.1 == "HD" {
                continue;
            }
            let moved: Vec<&str> = methods
                .iter()
                .enumerate()
                .filter(|(i, _)| rk[c][*i] != rk[base][*i])
                .map(|(_, m)| m.as_str())
                .collect();
            if moved.is_empty() {
                let _ = writeln!(
                    s,
                    "- {} {}: same ranking as nautilus CD.",
                    col.0.name(),
                    col.1
                );
            } else {
                let _ = writeln!(
                    s,
                    "- {} {}: **ranking differs** from nautilus CD for {}.",
                    col.0.name(),
                    col.1,
                    moved.join(", ")
                );
            }
        }
    }
    let _ = writeln!(s, "\nCommand: `{command}`");
    s
}

/// Runs the presets, writes the reports into `out_dir`, prints one line per method and protocol.
/// Returns the number of failed pairs (over all protocols).
pub fn run_and_write(
    plan: &Plan,
    opts: &PresetOptions,
    out_dir: &Path,
    command: &str,
) -> anyhow::Result<usize> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let mut all = vec![];
    let mut failed = 0;
    for &p in &opts.protocols {
        let samples = opts.samples.unwrap_or(p.samples());
        let rows = run_protocol(plan, p, samples, opts.seed);
        let sums: Vec<PresetSummary> = plan
            .methods
            .iter()
            .zip(&rows)
            .map(|(m, r)| summarize(p, &m.input.name, r, opts.aggregation))
            .collect();
        failed += rows.iter().flatten().filter(|r| r.1.is_err()).count();
        let md: PathBuf = out_dir.join(format!("protocol-{}.md", p.name()));
        std::fs::write(&md, protocol_md(p, &sums, samples, opts.seed, command))
            .with_context(|| format!("writing {}", md.display()))?;
        let js = out_dir.join(format!("protocol-{}.json", p.name()));
        let doc = serde_json::json!({"protocol": p.name(), "verified": p.verified(), "samples": samples, "seed": opts.seed, "methods": &sums});
        std::fs::write(&js, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| format!("writing {}", js.display()))?;
        for m in &sums {
            let head: Vec<String> = m
                .metrics
                .iter()
                .take(3)
                .map(|x| format!("{} {}", x.name, cell(x.mean)))
                .collect();
            println!(
                "{:<14} {:<20} {}/{} evaluated  {}{}",
                p.name(),
                m.method,
                m.n_evaluated,
                m.n_expected,
                head.join("  "),
                if p.verified() { "" } else { "  (unverified)" }
            );
            for (stem, e) in &m.failures {
                eprintln!("{} {} {stem}: {e}", p.name(), m.method);
            }
        }
        all.push((p, sums));
    }
    if opts.protocols.len() > 1 {
        let f = out_dir.join("protocols.md");
        std::fs::write(&f, protocols_md(&all, command))
            .with_context(|| format!("writing {}", f.display()))?;
    }
    println!("reports in {}", out_dir.display());
    Ok(failed)
}
