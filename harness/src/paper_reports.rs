//! The paper-style reports of a run folder, rendered from its rows read back
//! ([`crate::run_rows::read_part_rows`]), so they cannot disagree with its record:
//! `paper-table1/` (table1.md with the paper's and the original code's figures beside ours,
//! per-mesh rows, locality, plots; [`crate::table1::report::write_all`]), `paper-eval/`
//! (table2.md, tableS1.md, tableS2.md with bootstrap / Wilson intervals, the noise floor and the
//! paper's rows; [`crate::eval::report::write_all`]) and `paper-protocols/` (each peer
//! protocol's report; [`crate::eval::protocols::write_reports`]).
//!
//! Everything the reports state about settings is read off the record's options block, so
//! `meshbench report RUN` renders a stored run as `reproduce` rendered it when it ran.

use std::path::{Path, PathBuf};

use metrics::pair::PairOptions;
use metrics::protocol::preset::Aggregation;

use crate::eval::pairing::{Method, Plan};
use crate::eval::protocols::{write_reports, PresetOptions, PresetRun};
use crate::eval::rows::EvalOptions;
use crate::provenance::Provenance;
use crate::record::Record;
use crate::run_rows::PartRows;

/// Subfolders the paper-style reports are written to (each one of the run folder entries,
/// [`crate::record::RUN_FOLDER_ENTRIES`], so that a run folder holding them can be replaced).
pub const TABLE1_DIR: &str = "paper-table1";
pub const EVAL_DIR: &str = "paper-eval";
pub const PROTOCOLS_DIR: &str = "paper-protocols";

/// What a report header says beyond the record: the command that rendered it and where the
/// corpus was read from.
pub struct ReportContext<'a> {
    pub command: &'a str,
    pub corpus_source: &'a str,
}

/// The eval options of a record's eval part, read off its options block (`record.options`, as
/// [`crate::run::options_json`] writes it: samples, seed, SI mode, weld and the pair options that
/// differ from the default), `None` without an eval part.
pub fn eval_options(options: &serde_json::Value) -> Result<Option<EvalOptions>, String> {
    let Some(block) = options.get("eval").filter(|v| !v.is_null()) else { return Ok(None) };
    let mut pair = serde_json::to_value(PairOptions::default()).expect("serialisable");
    let fields = pair.as_object_mut().expect("a struct");
    for (key, value) in block.as_object().ok_or("options.eval is not an object")? {
        if let Some(slot) = fields.get_mut(key) {
            *slot = value.clone();
        }
    }
    let pair: PairOptions = serde_json::from_value(pair).map_err(|e| format!("options.eval: {e}"))?;
    let mut opts = EvalOptions { pair, seed: block["seed"].as_u64().unwrap_or(0), ..EvalOptions::default() };
    opts.load.npz_key = block.get("npz_key").and_then(|v| v.as_str()).map(str::to_string);
    Ok(Some(opts))
}

/// The peer-protocol options of a record's eval part (its options block), `None` when it ran no
/// peer protocol.
pub fn preset_options(options: &serde_json::Value) -> Result<Option<PresetOptions>, String> {
    let Some(block) = options.get("eval").filter(|v| !v.is_null()) else { return Ok(None) };
    let Some(names) = block.get("peer_protocols").and_then(|v| v.as_array()) else { return Ok(None) };
    let protocols = names.iter().map(|n| n.as_str().ok_or("a peer protocol that is not a name")?.parse()).collect::<Result<Vec<_>, String>>()?;
    let aggregation = match block.get("peer_report_aggregation").and_then(|v| v.as_str()) {
        Some("peer") => Aggregation::Peer,
        _ => Aggregation::Counted,
    };
    Ok(Some(PresetOptions {
        protocols,
        samples: block.get("peer_samples").and_then(|v| v.as_u64()).map(|n| n as usize),
        seed: block["seed"].as_u64().unwrap_or(0),
        aggregation,
        load: mesh::io::LoadOptions { npz_key: block.get("npz_key").and_then(|v| v.as_str()).map(str::to_string), limits: None },
        dump: None,
    }))
}

/// The eval methods of a record, in its order.
pub fn methods(record: &Record) -> Vec<Method> {
    record.options["eval"]["methods"]
        .as_array()
        .map(|ms| {
            ms.iter()
                .map(|m| Method { name: m["name"].as_str().unwrap_or_default().to_string(), tokenizer: m["tokenizer"].as_str().map(str::to_string) })
                .collect()
        })
        .unwrap_or_default()
}

/// Whether a record's Table 1 part is the paper's table: every variant named after its tokenizer,
/// one option set. An ablation (variants with their own labels or options) has no paper table:
/// its run folder is the table.
pub fn plain_table1(record: &Record) -> bool {
    let Some(tokenizers) = record.options["table1"]["tokenizers"].as_array() else { return false };
    tokenizers.iter().all(|v| v["label"] == v["tokenizer"] && v["fix_centre_u_quirk"] == tokenizers[0]["fix_centre_u_quirk"])
}

/// Writes the paper-style reports of the run (`record`, `rows`; its folder `run_dir`) under `out`,
/// one subfolder per part present ([`TABLE1_DIR`], [`EVAL_DIR`], [`PROTOCOLS_DIR`]); the eval
/// tables carry the paper's rows beside ours. Returns the folders written.
pub fn write_paper_reports(record: &Record, rows: &PartRows, run_dir: &Path, ctx: &ReportContext, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    if let (true, [run]) = (plain_table1(record), rows.table1.as_slice()) {
        let summaries = run.summaries();
        let prov = Provenance { corpus: &record.corpus.name, corpus_source: ctx.corpus_source, command: ctx.command };
        let dir = out.join(TABLE1_DIR);
        crate::table1::report::write_all(run, &summaries, &prov, &dir)?;
        written.push(dir);
    }
    let gt_source = format!("{} (suite {}; predictions named relative to its run folder {})", record.corpus.name, record.suite.name, run_dir.display());
    let pair_metrics = record.options["eval"].get("pair_metrics").and_then(|v| v.as_bool()).unwrap_or(true);
    if let Some(opts) = eval_options(&record.options).map_err(anyhow::Error::msg)?.filter(|_| pair_metrics) {
        let opts = EvalOptions { paper_rows: true, ..opts };
        let summaries = crate::eval::summary::summarize(&rows.eval, opts.seed, None);
        let noise = crate::eval::summary::noise_floor(&rows.eval, opts.seed);
        let report = crate::eval::report::EvalOutput {
            rows: &rows.eval,
            summaries: &summaries,
            noise: &noise,
            unpaired: &[],
            opts: &opts,
            gt_source: &gt_source,
            command: ctx.command,
        };
        let dir = out.join(EVAL_DIR);
        crate::eval::report::write_all(&report, &dir)?;
        written.push(dir);
    }
    if let Some(popts) = preset_options(&record.options).map_err(anyhow::Error::msg)? {
        let plan = Plan { methods: methods(record), ..Plan::default() };
        let identity = |s: &str| s.to_string();
        let run = PresetRun { plan: &plan, opts: &popts, unpaired: &[], gt_source: &gt_source, command: ctx.command, fix: &identity };
        let dir = out.join(PROTOCOLS_DIR);
        write_reports(&run, rows.peer.clone(), &dir, None)?;
        written.push(dir);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use metrics::pair::{AlignMode, NormFrame, PairOptions};

    use crate::eval::pairing::Plan;
    use crate::eval::protocols::PresetOptions;
    use crate::eval::rows::EvalOptions;

    /// What a run writes into its record's options block reads back as the options it ran with.
    #[test]
    fn eval_and_preset_options_survive_the_records_options_block() {
        let pair = PairOptions {
            samples: 777,
            repeats: 3,
            si_mode: metrics::intersection::SiMode::Exact,
            weld: metrics::topology::WeldMode::Pymeshlab,
            align: AlignMode::Search,
            norm_frame: NormFrame::Gt,
            ..PairOptions::default()
        };
        let mut opts = EvalOptions { pair, seed: 9, ..EvalOptions::default() };
        opts.load.npz_key = Some("vertices".into());
        let popts = PresetOptions {
            protocols: vec![metrics::protocol::Protocol::Bpt, metrics::protocol::Protocol::FreeMesh],
            samples: Some(2048),
            seed: 9,
            aggregation: metrics::protocol::preset::Aggregation::Peer,
            load: opts.load.clone(),
            dump: None,
        };
        for peer in [None, Some(popts.clone())] {
            let suite = crate::run::plan_suite("c", "c", Vec::new(), Plan::default(), opts.clone(), peer.clone());
            let block = crate::run::options_json(&suite);
            assert_eq!(super::eval_options(&block).unwrap(), Some(opts.clone()));
            assert_eq!(super::preset_options(&block).unwrap(), peer);
        }
        let defaults = crate::run::plan_suite("c", "c", Vec::new(), Plan::default(), EvalOptions::default(), None);
        assert_eq!(super::eval_options(&crate::run::options_json(&defaults)).unwrap(), Some(EvalOptions::default()));
    }

    #[test]
    fn the_report_folders_are_run_folder_entries() {
        for d in [super::TABLE1_DIR, super::EVAL_DIR, super::PROTOCOLS_DIR] {
            assert!(crate::record::RUN_FOLDER_ENTRIES.contains(&d), "{d}");
        }
    }
}
