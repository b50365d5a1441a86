//! `meshbench dashboard RUN… --out DIR` or `meshbench dashboard --history HIST --out DIR`: one
//! self-contained HTML page ([`crate::dashboard`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::dashboard::{write_dashboard, write_history_dashboard, DashboardOptions};

#[derive(Debug, Args)]
pub struct DashboardArgs {
    /// Run folders, oldest first (per suite: the first is the baseline, the last the current run).
    #[arg(required_unless_present = "history", conflicts_with = "history", value_name = "RUN")]
    pub runs: Vec<PathBuf>,
    /// A history folder (`meshbench history add`): every figure as a series across its entries.
    #[arg(long, value_name = "HIST")]
    pub history: Option<PathBuf>,
    /// Folder for index.html.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Meshes listed per metric among those that changed most.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub top: usize,
    /// Leave out the eval thumbnails (faster).
    #[arg(long)]
    pub no_thumbnails: bool,
}

pub fn dashboard(args: &DashboardArgs) -> anyhow::Result<ExitCode> {
    let opts = DashboardOptions { top: args.top, thumbnails: !args.no_thumbnails, ..Default::default() };
    let path = match &args.history {
        Some(h) => write_history_dashboard(&crate::history::list(h)?, &args.out, &opts)?,
        None => write_dashboard(&args.runs, &args.out, &opts)?,
    };
    eprintln!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}
