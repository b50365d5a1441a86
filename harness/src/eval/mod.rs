//! Evaluating model outputs against ground truth (Tables 2, S1, S2 of the Nautilus paper) and the
//! known-defect predictions that prove the checks work.
//!
//! * [`pairing`] — ground truth ↔ predictions by stem; unpaired files listed.
//! * [`pairlist`] — ground truth ↔ predictions from a pair list (`--pairs PAIRS.csv`).
//! * [`rows`] — one [`rows::PairRow`] per (ground truth, prediction): the files loaded, scored by
//!   the pair protocol of [`metrics::pair`] (CD/HD, defects, proxy, flags), named, dumped. A plan's
//!   pairs are scored as a suite run ([`crate::run::plan_suite`], [`crate::run::run_suite`]).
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
