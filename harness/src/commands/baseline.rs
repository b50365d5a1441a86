//! `meshbench baseline save RUN --as NAME`: store a run's record and rows as a named baseline.

use std::process::ExitCode;

use anyhow::{bail, Context};

use crate::cli::BaselineCommand;
use crate::record::Record;

/// Files a baseline keeps (timing.json and predictions are not part of it); locality.csv only
/// where the run has a Table 1 part.
pub const BASELINE_FILES: [&str; 4] = ["record.json", "rows.csv", "rows.parquet", crate::record::LOCALITY_FILE];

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
        if f == crate::record::LOCALITY_FILE && record.rows.locality_sha256.is_none() {
            continue;
        }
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
