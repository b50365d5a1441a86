//! `meshbench reproduce`: every suite of a folder on one corpus (default: the embedded builtin
//! corpus, so it runs on a fresh clone), one run folder each, and the dashboard over them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;

use crate::cli::ReproduceArgs;
use crate::dashboard::{write_dashboard, DashboardOptions};
use crate::run::{run_suite, PartRows, RunOptions};

/// The suite files of `dir`, sorted by name.
pub fn suite_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading suites folder {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    anyhow::ensure!(!files.is_empty(), "no *.toml suite in {}", dir.display());
    Ok(files)
}

pub fn reproduce(args: &ReproduceArgs) -> anyhow::Result<ExitCode> {
    let corpus = (args.corpus != "suite").then_some(args.corpus.as_str());
    let mut runs = Vec::new();
    let mut failed = 0usize;
    let mut index = String::from("# meshbench reproduce\n\n");
    let opts = RunOptions { shard: None, progress: !args.no_progress, keep_rows: true };
    for file in suite_files(&args.suites)? {
        let suite = crate::suite::Suite::load(&file, corpus)?;
        let out = args.out.join(&suite.name);
        eprintln!("== suite {} ({}) on {}", suite.name, file.display(), suite.corpus.name);
        let output = run_suite(&suite, &opts, &out)?;
        let md = output.record.summary_markdown();
        std::fs::write(out.join("summary.md"), &md)?;
        index.push_str(&md);
        index.push('\n');
        failed += output.failed_rows;
        paper_tables(&suite, output.rows.as_ref().expect("kept: keep_rows"), &out)?;
        eprintln!("   {} rows ({} failed) in {:.1} s → {}", output.record.rows.count, output.failed_rows, output.wall_seconds, out.display());
        runs.push(out);
    }
    std::fs::write(args.out.join("tables.md"), &index)?;
    let page = write_dashboard(&runs, &args.out.join("dashboard"), &DashboardOptions::default())?;
    eprintln!("wrote {} and {}", args.out.join("tables.md").display(), page.display());
    Ok(crate::exit::exit_for_failures(failed))
}

/// The paper-style reports of a suite's parts beside its run folder, rendered from the run's own
/// rows (so they cannot disagree with its record): `paper-table1/` (table1.md with the paper's
/// and the original code's figures beside ours, per-mesh rows, locality, plots;
/// [`crate::table1::report::write_all`]) and `paper-eval/` (table2.md, tableS1.md, tableS2.md
/// with bootstrap / Wilson intervals, the noise floor and the paper's rows;
/// [`crate::eval::report::write_all`]). A Table 1 part whose variants carry their own labels or
/// options (the ablation) has no such report: its run folder is the table.
pub fn paper_tables(suite: &crate::suite::Suite, rows: &PartRows, run_dir: &Path) -> anyhow::Result<()> {
    if let Some(t) = &suite.kind.table1 {
        let plain = t.variants.iter().all(|v| v.label == v.tokenizer && v.options == t.variants[0].options);
        if let (true, [run]) = (plain, rows.table1.as_slice()) {
            let summaries = run.summaries();
            let source = crate::provenance::corpus_source(&suite.corpus);
            let command = format!("meshbench reproduce (suite {})", suite.name);
            let prov = crate::provenance::Provenance { corpus: &suite.corpus.name, corpus_source: &source, command: &command };
            crate::table1::report::write_all(run, &summaries, &prov, &run_dir.join("paper-table1"))?;
        }
    }
    if let Some(e) = &suite.kind.eval {
        // The reproduce suites compare with the paper: its rows go beside ours.
        let opts = crate::eval::rows::EvalOptions { paper_rows: true, ..e.options() };
        let summaries = crate::eval::summary::summarize(&rows.eval, opts.seed, None);
        let noise = crate::eval::summary::noise_floor(&rows.eval, opts.seed);
        let gt_source = format!("{} (suite {}; perturbation-demo predictions in {}/predictions)", suite.corpus.name, suite.name, run_dir.display());
        let command = format!("meshbench reproduce (suite {})", suite.name);
        let out = crate::eval::report::EvalOutput {
            rows: &rows.eval,
            summaries: &summaries,
            noise: &noise,
            unpaired: &[],
            opts: &opts,
            gt_source: &gt_source,
            command: &command,
        };
        crate::eval::report::write_all(&out, &run_dir.join("paper-eval"))?;
    }
    Ok(())
}
