//! `meshbench history add RUN --history DIR`: append a complete run to a history folder
//! ([`crate::history`]); `meshbench dashboard --history DIR` draws it.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use crate::history;

#[derive(Debug, Subcommand)]
pub enum HistoryCommand {
    /// Copy RUN (record.json, rows, everything in it) into DIR/<suite>/<date>_<revision>/.
    Add(HistoryAddArgs),
}

#[derive(Debug, Args)]
pub struct HistoryAddArgs {
    /// Run folder written by `meshbench run` or `meshbench merge`.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// The history folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub history: PathBuf,
    /// The entry's date (RFC 3339, e.g. the commit date when back-filling); default: now, UTC.
    #[arg(long, value_name = "DATE")]
    pub date: Option<String>,
}

pub fn history(cmd: &HistoryCommand) -> anyhow::Result<ExitCode> {
    let HistoryCommand::Add(args) = cmd;
    let date = match &args.date {
        Some(d) => history::parse_date(d).map_err(anyhow::Error::msg)?,
        None => history::now_utc(),
    };
    let entry = history::add(&args.run, &args.history, &date)?;
    eprintln!("added {} (suite {}, revision {}, {})", entry.dir.display(), entry.info.suite, entry.info.revision, entry.info.date);
    Ok(ExitCode::SUCCESS)
}
