//! `meshbench merge`: shard runs of one suite → the run folder a single run writes.
//!
//! The shards' rows are replayed in corpus order (a k-way merge on the `index` column; each mesh
//! lives in exactly one shard) through the same [`RowSink`] and [`Accumulator`] as a run, so
//! rows.csv, rows.parquet and record.json come out byte-identical to a single run's (the tests
//! check it). Perturbation predictions written by eval shards are copied along.

use std::path::Path;

use crate::record::{
    read_rows, record_groups, write_record, Accumulator, Layout, MeshRow, Record, RecordError, RowSink, RowsInfo,
};

/// Merges the shard run folders `shards` into `out`; returns the merged record.
/// Contract: the shards are runs of the same suite, options, revision and corpus (content hash),
/// made with the same N, and together are shards 1..=N exactly once each.
pub fn merge(shards: &[&Path], out: &Path) -> Result<Record, RecordError> {
    let err = |m: String| RecordError::Other(m);
    if shards.is_empty() {
        return Err(err("no shard runs given".into()));
    }
    // The output must not be one of the inputs: writing it would truncate that shard's rows
    // before they are read.
    let canon_out = std::fs::canonicalize(out).ok();
    for d in shards {
        if canon_out.is_some() && std::fs::canonicalize(d).ok() == canon_out {
            return Err(err(format!("--out {} is one of the shards being merged; choose a new folder", out.display())));
        }
    }
    let records: Vec<Record> = shards.iter().map(|d| Record::read_verified(d)).collect::<Result<_, _>>()?;
    let first = &records[0];
    let mut seen = Vec::new();
    let mut total = None;
    for (r, dir) in records.iter().zip(shards) {
        let differs = differing_fields(first, r);
        if !differs.is_empty() {
            return Err(err(format!(
                "{} is not a shard of the same run as {}: {}",
                dir.display(),
                shards[0].display(),
                differs.join("; ")
            )));
        }
        let s = r.shard.as_deref().ok_or_else(|| err(format!("{} is a full run, not a shard", dir.display())))?;
        let shard: crate::batch::Shard = s.parse().map_err(err)?;
        if *total.get_or_insert(shard.count) != shard.count {
            return Err(err(format!("shards of different N: {s} vs /{}", total.unwrap_or(0))));
        }
        if seen.contains(&shard.index) {
            return Err(err(format!("shard {s} given twice")));
        }
        seen.push(shard.index);
    }
    let n = total.expect("at least one shard");
    if seen.len() as u32 != n {
        let mut missing: Vec<u32> = (1..=n).filter(|k| !seen.contains(k)).collect();
        missing.sort_unstable();
        return Err(err(format!("missing shards {missing:?} of {n}")));
    }

    let final_dir = out;
    let stage = crate::record::stage_dir(final_dir)?;
    let merged = merge_into(shards, &records, &stage).inspect_err(|_| {
        let _ = std::fs::remove_dir_all(&stage);
    })?;
    crate::record::commit_dir(&stage, final_dir)?;
    Ok(merged)
}

/// The merge proper, into the staging folder `out`.
fn merge_into(shards: &[&Path], records: &[Record], out: &Path) -> Result<Record, RecordError> {
    let err = |m: String| RecordError::Other(m);
    let first = &records[0];
    let layout = Layout { text: first.rows.text_columns.clone(), numeric: first.rows.numeric_columns.clone() };
    let mut acc = Accumulator::new(&record_groups(first), &layout).map_err(err)?;
    let mut sink = RowSink::create(out, &layout)?;
    let mut streams: Vec<std::iter::Peekable<_>> =
        shards.iter().map(|d| read_rows(d, &layout).map(Iterator::peekable)).collect::<Result<_, _>>()?;
    let mut last_index: Option<usize> = None;
    loop {
        // The stream whose next row has the smallest index; all rows of that mesh follow it.
        let mut best: Option<(usize, usize)> = None;
        for (s, st) in streams.iter_mut().enumerate() {
            match st.peek() {
                Some(Ok(row)) if best.is_none_or(|(_, i)| row.index < i) => best = Some((s, row.index)),
                Some(Ok(_)) => {}
                Some(Err(_)) => return Err(st.next().expect("peeked").expect_err("peeked an error")),
                None => {}
            }
        }
        let Some((s, index)) = best else { break };
        if last_index.is_some_and(|l| l >= index) {
            return Err(err(format!("mesh index {index} appears in two shards or out of order")));
        }
        last_index = Some(index);
        while let Some(Ok(row)) = streams[s].peek() {
            if row.index != index {
                break;
            }
            let row: MeshRow = streams[s].next().expect("peeked")?;
            acc.add(&row).map_err(err)?;
            sink.push(row)?;
        }
    }
    let (count, csv_sha256) = sink.finish()?;
    for dir in shards {
        let preds = dir.join("predictions");
        if preds.is_dir() {
            copy_tree(&preds, &out.join("predictions"))?;
        }
    }
    crate::run_rows::merge_locality(shards, &first.groups, out)?;
    let locality_sha256 = match first.rows.locality_sha256 {
        Some(_) => Some(crate::record::sha256_file(&out.join(crate::record::LOCALITY_FILE))?),
        None => None,
    };
    let merged = Record {
        shard: None,
        meshes_run: records.iter().map(|r| r.meshes_run).sum(),
        figures: acc.figures(),
        rows: RowsInfo { count, csv_sha256, locality_sha256, ..first.rows.clone() },
        ..first.clone()
    };
    write_record(out, &merged)?;
    Ok(merged)
}

/// Whether two records' suite files are the same file: equal strings, or (relative vs absolute,
/// `./x` vs `x`) paths that canonicalise to the same file.
fn same_suite_file(a: &Option<String>, b: &Option<String>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => {
            a == b || matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
        }
        (a, b) => a == b,
    }
}

/// The fields in which `r` differs from `first`, each as `field: first vs r`.
fn differing_fields(first: &Record, r: &Record) -> Vec<String> {
    let mut out = Vec::new();
    let mut cmp = |name: &str, a: String, b: String| {
        if a != b {
            out.push(format!("{name}: {a} vs {b}"));
        }
    };
    cmp("format", first.format.clone(), r.format.clone());
    cmp("suite.name", first.suite.name.clone(), r.suite.name.clone());
    cmp("suite.kind", first.suite.kind.clone(), r.suite.kind.clone());
    cmp("suite.file_sha256", format!("{:?}", first.suite.file_sha256), format!("{:?}", r.suite.file_sha256));
    if !same_suite_file(&first.suite.file, &r.suite.file) {
        cmp("suite.file", format!("{:?}", first.suite.file), format!("{:?}", r.suite.file));
    }
    cmp("corpus.name", first.corpus.name.clone(), r.corpus.name.clone());
    cmp("corpus.spec", first.corpus.spec.clone(), r.corpus.spec.clone());
    cmp("corpus.meshes", first.corpus.meshes.to_string(), r.corpus.meshes.to_string());
    cmp("corpus.content_sha256", first.corpus.content_sha256.clone(), r.corpus.content_sha256.clone());
    cmp("options", first.options.to_string(), r.options.to_string());
    cmp("groups", format!("{:?}", first.groups), format!("{:?}", r.groups));
    cmp("git_revision", first.git_revision.clone(), r.git_revision.clone());
    cmp("rows.text_columns", format!("{:?}", first.rows.text_columns), format!("{:?}", r.rows.text_columns));
    cmp("rows.numeric_columns", format!("{:?}", first.rows.numeric_columns), format!("{:?}", r.rows.numeric_columns));
    cmp("budgets", format!("{:?}", first.budgets), format!("{:?}", r.budgets));
    out
}

fn copy_tree(from: &Path, to: &Path) -> Result<(), RecordError> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| RecordError::Io { path: p, source }
    };
    std::fs::create_dir_all(to).map_err(io(to))?;
    for entry in std::fs::read_dir(from).map_err(io(from))? {
        let entry = entry.map_err(io(from))?;
        let src = entry.path();
        let dst = to.join(entry.file_name());
        if src.is_dir() {
            copy_tree(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst).map_err(io(&src))?;
        }
    }
    Ok(())
}
