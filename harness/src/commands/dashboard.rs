//! `meshbench dashboard RUN… --out DIR` or `meshbench dashboard --history HIST --out DIR`: one
//! self-contained HTML page ([`crate::dashboard`]).

use std::process::ExitCode;


use crate::cli::{DashboardArgs};
use crate::dashboard::{write_dashboard, write_history_dashboard, DashboardOptions};

pub fn dashboard(args: &DashboardArgs) -> anyhow::Result<ExitCode> {
    let opts = DashboardOptions { top: args.top, thumbnails: !args.no_thumbnails, ..Default::default() };
    let path = match &args.history {
        Some(h) => write_history_dashboard(&crate::history::list(h)?, &args.out, &opts)?,
        None => write_dashboard(&args.runs, &args.out, &opts)?,
    };
    eprintln!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}
