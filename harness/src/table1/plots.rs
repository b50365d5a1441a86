//! Table 1 charts (PNG + SVG each), one file per protocol so tokenizers are compared on equal terms:
//! compression ratio vs faces, local-ratio histograms (as frequency polygons, one line per
//! tokenizer), token-budget curve, and the locality profile (cumulative).

use std::path::{Path, PathBuf};

use super::summary::LOCALITY_MAX;
use super::Table1Run;
use crate::report::plot::{self, PlotSpec, Series};
use crate::report::ReportError;
use crate::spec::Protocol;

/// Bins of the local-ratio histograms over [0, 1].
pub const LOCAL_RATIO_BINS: usize = 20;
/// Budgets the token-budget curve is drawn at: 0 to 24,000 tokens in steps of 250.
pub const BUDGET_STEP: usize = 250;
pub const BUDGET_MAX: usize = 24_000;
/// Largest distance drawn on the locality curve (the local-ratio window is 100).
pub const LOCALITY_PLOT_MAX: usize = 400;

fn protocols(run: &Table1Run) -> Vec<Protocol> {
    let mut out: Vec<Protocol> = Vec::new();
    for (_, p) in &run.combos {
        if !out.contains(p) {
            out.push(*p);
        }
    }
    out
}

/// Queues `chart` as `<stem>.png` and `<stem>.svg`.
fn both(dir: &Path, stem: &str, spec: PlotSpec, chart: plot::Chart, jobs: &mut Vec<(PathBuf, PlotSpec, plot::Chart)>) {
    for ext in ["png", "svg"] {
        jobs.push((dir.join(format!("{stem}.{ext}")), spec.clone(), chart.clone()));
    }
}

/// Writes every chart of a run into `dir`; returns the paths.
pub fn write_plots(run: &Table1Run, corpus: &str, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut jobs = Vec::new();
    for protocol in protocols(run) {
        let combos: Vec<usize> = (0..run.combos.len()).filter(|&c| run.combos[c].1 == protocol).collect();

        let scatter: Vec<Series> = combos
            .iter()
            .map(|&c| Series {
                name: run.combos[c].0.clone(),
                points: run
                    .combo_rows(c)
                    .filter_map(|r| r.ok())
                    .filter_map(|m| m.compression_ratio.map(|cr| (m.faces_encoded as f64, cr)))
                    .collect(),
            })
            .collect();
        let spec = PlotSpec::new(
            &format!("Compression ratio vs faces ({protocol} protocol, {corpus})"),
            "faces encoded",
            "tokens / (9 · faces encoded)",
        );
        both(dir, &format!("compression-vs-faces-{protocol}"), spec, plot::Chart::Scatter(scatter), &mut jobs);

        let width = 1.0 / LOCAL_RATIO_BINS as f64;
        let hist: Vec<Series> = combos
            .iter()
            .map(|&c| {
                let mut counts = [0usize; LOCAL_RATIO_BINS];
                let mut n = 0usize;
                for v in run.combo_rows(c).filter_map(|r| r.ok()).filter_map(|m| m.local.map(|l| l.tok_occ)) {
                    counts[((v / width) as usize).min(LOCAL_RATIO_BINS - 1)] += 1;
                    n += 1;
                }
                let points = counts
                    .iter()
                    .enumerate()
                    .map(|(i, &k)| ((i as f64 + 0.5) * width, if n == 0 { 0.0 } else { k as f64 / n as f64 }))
                    .collect();
                Series { name: run.combos[c].0.clone(), points }
            })
            .collect();
        let spec = PlotSpec::new(
            &format!("Local ratio (tok_occ) per mesh ({protocol} protocol, {corpus})"),
            &format!("local ratio, {LOCAL_RATIO_BINS} bins over [0, 1]"),
            "fraction of meshes",
        );
        both(dir, &format!("local-ratio-histogram-{protocol}"), spec, plot::Chart::Line(hist), &mut jobs);

        let budget: Vec<Series> = combos
            .iter()
            .map(|&c| {
                let mut tokens: Vec<usize> = run.combo_rows(c).filter_map(|r| r.ok()).map(|m| m.tokens).collect();
                tokens.sort_unstable();
                let n = tokens.len();
                let points = (0..=BUDGET_MAX / BUDGET_STEP)
                    .map(|k| {
                        let b = k * BUDGET_STEP;
                        let fit = tokens.partition_point(|&t| t <= b);
                        (b as f64, if n == 0 { 0.0 } else { fit as f64 / n as f64 })
                    })
                    .collect();
                Series { name: run.combos[c].0.clone(), points }
            })
            .collect();
        let spec = PlotSpec::new(
            &format!("Token budget: fraction of meshes that fit ({protocol} protocol, {corpus})"),
            "budget (tokens)",
            "fraction of meshes with tokens ≤ budget",
        );
        both(dir, &format!("token-budget-{protocol}"), spec, plot::Chart::Line(budget), &mut jobs);

        let limit = LOCALITY_PLOT_MAX.min(LOCALITY_MAX);
        let locality: Vec<Series> = combos
            .iter()
            .map(|&c| {
                let h = &run.locality[c];
                let total = h.total();
                let mut acc = 0u64;
                let points = (1..=limit)
                    .map(|d| {
                        acc += h.counts[d];
                        (d as f64, if total == 0 { 0.0 } else { acc as f64 / total as f64 })
                    })
                    .collect();
                Series { name: run.combos[c].0.clone(), points }
            })
            .collect();
        let spec = PlotSpec::new(
            &format!("Locality profile ({protocol} protocol, {corpus})"),
            "token distance back to the nearest earlier neighbour occurrence",
            "fraction of occurrences within distance",
        );
        both(dir, &format!("locality-profile-{protocol}"), spec, plot::Chart::Line(locality), &mut jobs);
    }
    // Every chart is drawn in parallel; the files are the ones drawing them one by one gives.
    plot::save_all(&jobs)?;
    Ok(jobs.into_iter().map(|(path, _, _)| path).collect())
}
