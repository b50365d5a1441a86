//! Evaluating model outputs against ground truth (Tables 2, S1, S2 of the Nautilus paper) and the
//! known-defect predictions that prove the checks work.
//!
//! * [`pairing`] — ground truth ↔ predictions by stem; unpaired files listed.
//! * [`pairlist`] — ground truth ↔ predictions from a pair list (`--pairs PAIRS.csv`).
//! * [`rows`] — one [`rows::PairRow`] per (ground truth, prediction): the files loaded, scored by
//!   the pair protocol of [`metrics::pair`] (CD/HD, defects, proxy, flags), named, dumped.
//! * [`summary`] — per-method means (bootstrap 95 %) and rates (Wilson 95 %), noise floor, user study.
//! * [`intervals`] — the two interval estimators.
//! * [`report`] — rows.csv/parquet, table2.md, tableS1.md, tableS2.md, JSON, plots.
//! * [`protocols`] — `eval --protocol NAME|all`: the peers' protocols as presets, side by side.
//! * [`perturb`] — `meshbench perturb`: predictions with injected defects and their ledger.

pub mod intervals;
pub mod pairing;
pub mod pairlist;
pub mod perturb;
pub mod protocols;
pub mod report;
pub mod rows;
pub mod summary;

use rayon::prelude::*;

use pairing::Plan;
use rows::{evaluate_group, EvalOptions, PairRow};

/// Evaluates every pair of `plan`, ground truths in parallel (one at a time per worker: only the
/// meshes of the pairs being scored are in memory). Rows come back method by method (methods in
/// plan order), ground truths in plan order within a method, then pair order — the same bytes for
/// any thread count.
pub fn run(plan: &Plan, opts: &EvalOptions) -> Vec<PairRow> {
    run_with_progress(plan, opts, false)
}

/// [`run`] with a progress bar over the ground truths (drawn only when stderr is a terminal).
pub fn run_with_progress(plan: &Plan, opts: &EvalOptions, progress: bool) -> Vec<PairRow> {
    let bar = crate::batch::progress_bar(plan.groups.len(), &crate::batch::BatchOptions { progress, label: "eval".into(), ..Default::default() });
    let per_group: Vec<Vec<PairRow>> = plan
        .groups
        .par_iter()
        .map(|g| {
            let r = evaluate_group(g, &plan.methods, opts);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let mut rows = Vec::with_capacity(plan.pairs());
    for m in 0..plan.methods.len() {
        for (g, group_rows) in plan.groups.iter().zip(&per_group) {
            rows.extend(g.pairs.iter().zip(group_rows).filter(|(p, _)| p.method == m).map(|(_, r)| r.clone()));
        }
    }
    rows
}
