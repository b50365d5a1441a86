//! `meshbench history add RUN --history DIR`: append a complete run to a history folder
//! ([`crate::history`]); `meshbench dashboard --history DIR` draws it.

use std::process::ExitCode;


use crate::cli::HistoryCommand;
use crate::history;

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
