//! The meshbench harness as a library: the `meshbench` binary (`main.rs`) only parses the command
//! line ([`cli`]) and calls [`commands::run`]. Everything a command does is a call into these
//! modules or into the `mesh`, `tokenizers` and `metrics` crates.
//!
//! * [`spec`] — corpus spec files (TOML) and [`spec::resolve`] → [`corpus::CorpusItem`]s.
//! * [`corpus`] — corpus items and how one is loaded (file or builtin mesh).
//! * [`budgets`] — limits on user-controlled sizes (file bytes, glTF instancing, eval samples).
//! * [`batch`] — the parallel, order-preserving, shardable per-item runner.
//! * [`report`] — the row [`report::Table`] and its writers (Markdown, CSV, JSON, Parquet) + plots.
//! * [`mesh_stats`] — face/vertex/component counts and corpus summaries.
//! * [`info`] — what `mesh info` reports.
//! * [`eval`] — evaluation of model outputs (Tables 2, S1, S2) and known-defect perturbations.
//! * [`metric_registry`] — every per-row column and summary figure, declared once.
//! * [`aggregate`] — the one way a figure's mean is taken (record, Table 1 and eval summaries).
//! * [`suite`], [`run`], [`record`] — suites, running one, run records (record.json + rows).
//! * [`compare`], [`merge`], [`dashboard`] — baselines vs runs, shard merging, the HTML dashboard.
//! * [`jitter`] — synthetic large corpora for scale measurements.
//! * [`walk`] — listing a directory corpus (symlinks with loop detection, special files kept).
//! * [`table1`] — Table 1: per-mesh tokenization measurements, summaries, reports, token dumps.

pub mod aggregate;
pub mod batch;
pub mod budgets;
pub mod cli;
pub mod commands;
pub mod compare;
pub mod corpus;
pub mod dashboard;
pub mod eval;
pub mod exit;
pub mod history;
pub mod info;
pub mod jitter;
pub mod merge;
pub mod mesh_stats;
pub mod metric_registry;
pub mod paper_reports;
pub mod provenance;
pub mod record;
pub mod report;
pub mod run;
pub mod run_rows;
pub mod spec;
pub mod suite;
pub mod table1;
pub mod timing;
pub mod walk;
