//! `meshbench mesh info`.

use std::io::Write;
use std::process::ExitCode;

use crate::batch::{self, BatchOptions};
use crate::cli::MeshInfoArgs;
use crate::corpus::CorpusItem;
use crate::info::{json_record, mesh_info, text_block};

pub fn info(args: &MeshInfoArgs) -> anyhow::Result<ExitCode> {
    let items: Vec<CorpusItem> = args.files.iter().map(|p| CorpusItem::from_path(p)).collect();
    let options = BatchOptions { shard: None, progress: items.len() > 1, label: "mesh info".into() };
    let outcomes = batch::run(&items, &options, mesh_info);
    let mut out = std::io::stdout().lock();
    for (i, o) in outcomes.iter().enumerate() {
        if args.json {
            writeln!(out, "{}", serde_json::to_string(&json_record(o))?)?;
        } else {
            if i > 0 {
                writeln!(out)?;
            }
            write!(out, "{}", text_block(o))?;
        }
    }
    Ok(crate::exit::exit_for_failures(outcomes.iter().filter(|o| !o.is_ok()).count()))
}
