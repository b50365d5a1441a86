//! Evaluating model outputs against ground truth (Tables 2, S1, S2 of the Nautilus paper) and the
//! known-defect predictions that prove the checks work.
//!
//! * [`pairing`] — ground truth ↔ predictions by stem; unpaired files listed.
//! * [`rows`] — one [`rows::PairRow`] per (ground truth, method): CD/HD, defects, proxy.
//! * [`summary`] — per-method means (bootstrap 95 %) and rates (Wilson 95 %), noise floor, user study.
//! * [`intervals`] — the two interval estimators.
//! * [`report`] — rows.csv/parquet, table2.md, tableS1.md, tableS2.md, JSON, plots.
//! * [`perturb`] — `meshbench perturb`: predictions with injected defects and their ledger.

pub mod intervals;
pub mod pairing;
pub mod perturb;
pub mod report;
pub mod rows;
pub mod summary;

use rayon::prelude::*;

use pairing::Plan;
use rows::{evaluate_stem, EvalOptions, PairRow};

/// Evaluates every pair of `plan`, ground truths in parallel (one at a time per worker: only the
/// meshes of the pairs being scored are in memory). Rows come back method by method, ground
/// truths in corpus order within a method — the same bytes for any thread count.
pub fn run(plan: &Plan, opts: &EvalOptions) -> Vec<PairRow> {
    run_with_progress(plan, opts, false)
}

/// [`run`] with a progress bar over the ground truths (drawn only when stderr is a terminal).
pub fn run_with_progress(plan: &Plan, opts: &EvalOptions, progress: bool) -> Vec<PairRow> {
    let bar = crate::batch::progress_bar(plan.gt.len(), &crate::batch::BatchOptions { progress, label: "eval".into(), ..Default::default() });
    let per_stem: Vec<Vec<PairRow>> = plan
        .gt
        .par_iter()
        .map(|(stem, item)| {
            let r = evaluate_stem(stem, item, &plan.methods, opts);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let mut rows = Vec::with_capacity(per_stem.len() * plan.methods.len());
    for m in 0..plan.methods.len() {
        rows.extend(per_stem.iter().map(|r| r[m].clone()));
    }
    rows
}
