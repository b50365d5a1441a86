//! `meshbench compare BASELINE RUN`: figures side by side, regressions flagged, exit 1 on one.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::compare::{compare as compare_runs, to_markdown};

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Baseline folder (reports/baselines/NAME or any run folder).
    #[arg(value_name = "BASELINE")]
    pub baseline: PathBuf,
    /// Run folder to check.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// Meshes listed per metric among those that changed most.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub top: usize,
    /// Also write the comparison as Markdown to FILE.
    #[arg(long, value_name = "FILE")]
    pub markdown: Option<PathBuf>,
    /// Also write the comparison as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Fail on any change beyond tolerance in either direction (every figure strict); without
    /// it only the metrics whose suite tolerance says `strict = true` are.
    #[arg(long)]
    pub strict: bool,
}

/// Exit 0 = no regression, 1 = at least one figure regressed (or changed, if strict) beyond its
/// tolerance, 2 = invalid.
pub fn compare(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    let c = compare_runs(&args.baseline, &args.run, args.top, args.strict)?;
    let md = to_markdown(&c);
    write!(std::io::stdout().lock(), "{md}")?;
    if let Some(p) = &args.markdown {
        std::fs::write(p, &md)?;
    }
    if let Some(p) = &args.json {
        std::fs::write(p, serde_json::to_string_pretty(&c)? + "\n")?;
    }
    if c.regressed() {
        eprintln!("{} figure(s) regressed (or changed under a strict tolerance) beyond tolerance", c.regressions);
        Ok(ExitCode::from(1))
    } else {
        Ok(ExitCode::SUCCESS)
    }
}
