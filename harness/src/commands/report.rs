//! `meshbench report RUN`: the paper-style reports of a stored run folder, rendered from its rows
//! ([`crate::paper_reports`]), and its summary.md from its record.

use std::process::ExitCode;

use anyhow::Context;

use crate::cli::ReportArgs;
use crate::paper_reports::{write_paper_reports, ReportContext};
use crate::run_rows::read_part_rows;

pub fn report(args: &ReportArgs) -> anyhow::Result<ExitCode> {
    let (record, rows) = read_part_rows(&args.run)?;
    let out = args.out.clone().unwrap_or_else(|| args.run.clone());
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let command = crate::provenance::command_line();
    // Named as the run named it when the corpus argument still resolves (it is not read).
    let corpus_source = match crate::spec::CorpusSpec::from_cli_arg(Some(&record.corpus.spec)) {
        Ok(spec) => crate::provenance::corpus_source(&spec),
        Err(_) => format!("{} (as the run's record names it)", record.corpus.spec),
    };
    let ctx = ReportContext { command: &command, corpus_source: &corpus_source };
    let written = write_paper_reports(&record, &rows, &args.run, &ctx, &out)?;
    let summary = out.join("summary.md");
    std::fs::write(&summary, record.summary_markdown()).with_context(|| format!("writing {}", summary.display()))?;
    for dir in &written {
        eprintln!("wrote {}", dir.display());
    }
    if written.is_empty() {
        eprintln!("{}: no paper-style table for this run (a Table 1 ablation's run folder is its table); wrote {}", args.run.display(), summary.display());
    }
    Ok(ExitCode::from(crate::exit::EXIT_OK))
}
