//! `meshbench baseline save RUN --as NAME`: store a run's record and rows as a named baseline.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::{Args, Subcommand};

use crate::record::Record;

#[derive(Debug, Subcommand)]
pub enum BaselineCommand {
    /// Copy RUN's record.json, rows.csv and rows.parquet to DIR/NAME (replacing an older one).
    Save(BaselineSaveArgs),
}

#[derive(Debug, Args)]
pub struct BaselineSaveArgs {
    /// Run folder written by `meshbench run` or `meshbench merge`.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// Baseline name (a folder name: no '/').
    #[arg(long = "as", value_name = "NAME")]
    pub name: String,
    /// Where baselines live.
    #[arg(long, value_name = "DIR", default_value = "reports/baselines")]
    pub dir: PathBuf,
}

/// Files a baseline keeps (timing.json and predictions are not part of it).
pub const BASELINE_FILES: [&str; 3] = ["record.json", "rows.csv", "rows.parquet"];

pub fn baseline(cmd: &BaselineCommand) -> anyhow::Result<ExitCode> {
    let BaselineCommand::Save(args) = cmd;
    if args.name.is_empty() || args.name.contains(['/', '\\']) || args.name.starts_with('.') {
        bail!("baseline name {:?}: use a plain folder name", args.name);
    }
    let record = Record::read_verified(&args.run)?;
    let dest = args.dir.join(&args.name);
    std::fs::create_dir_all(&dest).with_context(|| format!("creating {}", dest.display()))?;
    for f in BASELINE_FILES {
        let src = args.run.join(f);
        std::fs::copy(&src, dest.join(f)).with_context(|| format!("copying {}", src.display()))?;
    }
    eprintln!(
        "saved baseline {} ({} on {}, {} figures, revision {}) to {}",
        args.name,
        record.suite.name,
        record.corpus.name,
        record.figures.len(),
        record.git_revision,
        dest.display()
    );
    Ok(ExitCode::SUCCESS)
}
