//! `meshbench compare BASELINE RUN`: figures side by side, regressions flagged, exit 1 on one.

use std::io::Write;
use std::process::ExitCode;


use crate::cli::{CompareArgs};
use crate::compare::{compare as compare_runs, to_markdown};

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
