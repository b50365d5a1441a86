//! `meshbench merge SHARD_RUN… --out DIR`: shard runs → the record a single run writes.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::cli::{MergeArgs};


pub fn merge(args: &MergeArgs) -> anyhow::Result<ExitCode> {
    let dirs: Vec<&Path> = args.shards.iter().map(PathBuf::as_path).collect();
    let record = crate::merge::merge(&dirs, &args.out)?;
    std::fs::write(args.out.join("summary.md"), record.summary_markdown())?;
    let failed: f64 = record.figures.iter().filter(|f| f.metric == "failed").filter_map(|f| f.value).sum();
    eprintln!("merged {} shards ({} meshes, {} rows) into {}", dirs.len(), record.meshes_run, record.rows.count, args.out.display());
    Ok(crate::exit::exit_for_failures(failed as usize))
}
