//! `meshbench reproduce`: every suite of a folder on one corpus (default: the embedded builtin
//! corpus, so it runs on a fresh clone), one run folder each, and the dashboard over them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;

use crate::cli::ReproduceArgs;
use crate::dashboard::{write_dashboard, DashboardOptions};
use crate::run::{run_suite, RunOptions};
use crate::paper_reports::{write_paper_reports, ReportContext};
use crate::run_rows::read_part_rows;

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
    let opts = RunOptions { shard: None, progress: !args.no_progress };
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
        // The paper-style tables beside the run folder, rendered from its rows read back.
        let (record, rows) = read_part_rows(&output.dir)?;
        let corpus_source = crate::provenance::corpus_source(&suite.corpus);
        let command = format!("meshbench reproduce (suite {})", suite.name);
        let ctx = ReportContext { command: &command, corpus_source: &corpus_source };
        write_paper_reports(&record, &rows, &out, &ctx, &out)?;
        eprintln!("   {} rows ({} failed) in {:.1} s → {}", output.record.rows.count, output.failed_rows, output.wall_seconds, out.display());
        runs.push(out);
    }
    std::fs::write(args.out.join("tables.md"), &index)?;
    let page = write_dashboard(&runs, &args.out.join("dashboard"), &DashboardOptions::default())?;
    eprintln!("wrote {} and {}", args.out.join("tables.md").display(), page.display());
    Ok(crate::exit::exit_for_failures(failed))
}
