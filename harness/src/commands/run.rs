//! `meshbench run SUITE`: one suite → one run folder ([`crate::run::run_suite`]).

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use crate::cli::RunArgs;
use crate::run::{run_suite, RunOptions};
use crate::suite::Suite;

pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let suite = Suite::load(&args.suite, args.corpus.as_deref())?;
    let out = args.out.clone().unwrap_or_else(|| Path::new("reports/runs").join(&suite.name));
    let output = run_suite(&suite, &RunOptions { shard: args.shard, progress: !args.no_progress }, &out)?;
    let md = output.record.summary_markdown();
    std::fs::write(out.join("summary.md"), &md)?;
    writeln!(std::io::stdout().lock(), "{md}")?;
    eprintln!(
        "wrote {} ({} rows, {} failed) in {:.1} s",
        out.display(),
        output.record.rows.count,
        output.failed_rows,
        output.wall_seconds
    );
    Ok(crate::exit::exit_for_failures(output.failed_rows))
}
