//! Running a suite ([`run_suite`]): resolve its corpus, process it in chunks (each chunk through
//! the Table 1 or eval library code), stream every per-mesh row into the run folder and fold it
//! into the figures, then write `record.json` (see [`crate::record`]).
//!
//! Memory is bounded by one chunk of meshes plus the per-(group, metric) sums and the Table 1
//! locality histograms: rows are written as they are produced, so a 30,000-mesh run holds no
//! more than a 1,500-mesh one. The reports of the front ends (`table1`, `eval`, `reproduce`'s
//! paper-style tables, `report`) are rendered from the run folder read back
//! ([`crate::run_rows::read_part_rows`]), so no figure is computed twice and a report says what
//! its record's rows say.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use metrics::pair::PairOptions;
use rayon::prelude::*;

use crate::batch::{self, BatchOptions, Shard};
use crate::corpus::{CorpusItem, ItemSource};
use crate::eval::pairing::{stem_of, GtGroup, MethodInput, MethodPlan, Plan};
use crate::eval::perturb::perturb_items;
use crate::eval::protocols::{score_group, PresetOptions, ProtocolRow};
use crate::eval::rows::{evaluate_group, evaluate_stem, stem_group, EvalOptions, PairRow};
use crate::metric_registry::{columns, peer_protocol, text_columns, Part};
use crate::record::{
    content_hash, git_revision, peer_group, sha256_file, suite_groups, write_record, Accumulator, CorpusInfo, Layout, MeshRow, Record,
    RecordError, RowSink, RowsInfo, SuiteInfo, RECORD_FORMAT,
};
use metrics::protocol::Protocol;
use crate::spec::resolve;
use crate::suite::{EvalMethod, EvalSuite, MethodSource, Suite, Table1Suite};
use crate::table1::summary::LocalityHistogram;
use crate::table1::{self, Config, OptionSets};

/// Meshes per chunk.
pub const CHUNK: usize = 512;

/// The options block of the record: everything besides the corpus that the figures depend on.
pub fn options_json(suite: &Suite) -> serde_json::Value {
    let table1 = suite.kind.table1.as_ref().map(|t| {
        serde_json::json!({
            "tokenizers": t.variants.iter().map(|v| serde_json::json!({
                "label": v.label, "tokenizer": v.tokenizer, "fix_centre_u_quirk": v.options.fix_centre_u_quirk,
            })).collect::<Vec<_>>(),
            "protocols": t.protocols.iter().map(|p| p.to_string()).collect::<Vec<_>>(),
        })
    });
    let eval = suite.kind.eval.as_ref().map(|e| {
        let o = &e.options;
        let mut block = serde_json::json!({
            "limit": e.limit,
            "samples": o.pair.samples,
            "seed": o.seed,
            "si_mode": format!("{:?}", o.pair.si_mode).to_lowercase(),
            "weld": o.pair.weld.name(),
            "methods": e.methods.iter().map(|m| match &m.source {
                MethodSource::Dir { dir, tokenizer } => serde_json::json!({"name": m.name, "dir": dir.display().to_string(), "tokenizer": tokenizer}),
                MethodSource::Perturb { kind, seed } => serde_json::json!({"name": m.name, "perturb": kind.name(), "seed": seed}),
                MethodSource::Listed { tokenizer } => serde_json::json!({"name": m.name, "listed": true, "tokenizer": tokenizer}),
            }).collect::<Vec<_>>(),
        });
        // The other pair options (frame, alignment, repeats, thresholds) only when they differ
        // from the default: records of suite files, which cannot set them, keep one form.
        let (set, default) = (serde_json::to_value(o.pair).expect("serialisable"), serde_json::to_value(PairOptions::default()).expect("serialisable"));
        for (key, value) in set.as_object().expect("a struct").iter() {
            if !block.as_object().expect("an object").contains_key(key) && default.get(key) != Some(value) {
                block[key] = value.clone();
            }
        }
        if let Some(k) = &o.load.npz_key {
            block["npz_key"] = serde_json::json!(k);
        }
        // Present only when set, so records of suites without peers keep their form.
        if !e.pair_metrics {
            block["pair_metrics"] = serde_json::json!(false);
        }
        if let Some(p) = &e.peer {
            block["peer_protocols"] = serde_json::json!(p.protocols.iter().map(|p| p.name()).collect::<Vec<_>>());
            block["peer_samples"] = serde_json::json!(p.samples);
            // The record's figures are meshbench's counted means whatever the reports' aggregation.
            block["peer_report_aggregation"] = serde_json::json!(p.aggregation);
        }
        block
    });
    serde_json::json!({ "limit": suite.limit, "metrics": suite.metrics, "table1": table1, "eval": eval })
}

/// How a suite is run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Only this shard of the corpus.
    pub shard: Option<Shard>,
    pub progress: bool,
}

/// What a finished run reports back.
#[derive(Debug)]
pub struct RunOutput {
    pub record: Record,
    pub dir: PathBuf,
    /// Rows whose status is neither `ok` nor `rejected: …` (a reference's refusal is a finding).
    pub failed_rows: usize,
    pub wall_seconds: f64,
}

/// The run folder a front end writes: `record` when given, else `run/` in a scratch folder that
/// lives as long as the returned guard.
pub fn run_folder(record: Option<&Path>, prefix: &str) -> Result<(PathBuf, Option<tempfile::TempDir>), RecordError> {
    match record {
        Some(dir) => Ok((dir.to_path_buf(), None)),
        None => {
            let scratch = tempfile::Builder::new().prefix(prefix).tempdir().map_err(|e| RecordError::Other(format!("creating a scratch run folder: {e}")))?;
            Ok((scratch.path().join("run"), Some(scratch)))
        }
    }
}

/// Pairs a command made itself (`meshbench eval`) as a suite to run: its corpus is the plan's
/// ground truths, `methods` say where the predictions came from (for the record's options).
pub fn plan_suite(corpus_name: &str, corpus_arg: &str, methods: Vec<EvalMethod>, plan: Plan, options: EvalOptions, peer: Option<PresetOptions>) -> Suite {
    let corpus = crate::spec::CorpusSpec::listed(corpus_name, plan.groups.iter().map(|g| g.gt.clone()).collect());
    // `eval --protocol NAME|all` runs the presets alone; the default protocol is the pair metrics.
    let pair_metrics = peer.is_none();
    let part = EvalSuite { methods, options, limit: None, plan: Some(plan), pair_metrics, peer };
    Suite::from_command("eval", corpus_arg, corpus, crate::suite::SuiteKind { table1: None, eval: Some(part) })
}

/// The suite's corpus items (after `limit`, before sharding).
pub fn suite_items(suite: &Suite) -> Result<Vec<CorpusItem>, RecordError> {
    let mut items = resolve(&suite.corpus).map_err(|e| RecordError::Other(e.to_string()))?;
    if let Some(n) = suite.limit {
        items.truncate(n);
    }
    Ok(items)
}

/// Runs `suite` (only `shard` of its corpus when given) and writes the run folder `out`
/// (record.json, rows.csv, rows.parquet, timing.json; with a Table 1 part locality.csv; eval
/// perturbation methods also `predictions/<method>/`). Item failures are rows with an error
/// status, not an `Err`; `Err` means the corpus cannot be resolved or the folder cannot be written.
///
/// Everything is written into a temporary sibling folder that replaces `out` only when complete
/// ([`crate::record::stage_dir`]): a run killed half-way leaves the previous run untouched.
pub fn run_suite(suite: &Suite, opts: &RunOptions, out: &Path) -> Result<RunOutput, RecordError> {
    let final_dir = out;
    let stage = crate::record::stage_dir(final_dir)?;
    let result = run_into(suite, opts, &stage);
    match result {
        Ok(mut output) => {
            crate::record::commit_dir(&stage, final_dir)?;
            output.dir = final_dir.to_path_buf();
            Ok(output)
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&stage);
            Err(e)
        }
    }
}

fn run_into(suite: &Suite, opts: &RunOptions, out: &Path) -> Result<RunOutput, RecordError> {
    let (shard, progress) = (opts.shard, opts.progress);
    let start = std::time::Instant::now();
    let items = suite_items(suite)?;
    let corpus_hash = content_hash(&items)?;
    // A command's plan has kept its shard already (by stem, as `eval` shards).
    let planned = suite.kind.eval.as_ref().is_some_and(|e| e.plan.is_some());
    let selected: Vec<(usize, CorpusItem)> =
        items.iter().cloned().enumerate().filter(|(_, it)| planned || shard.is_none_or(|s| s.contains(&it.name))).collect();
    let layout = Layout::of(&suite.kind);
    let groups = suite_groups(suite);
    let mut acc = Accumulator::new(&groups, &layout).map_err(RecordError::Other)?;
    let mut sink = RowSink::create(out, &layout)?;
    let mut failed_rows = 0usize;
    let batch = BatchOptions { shard: None, progress, label: suite.name.clone() };
    let table1 = suite.kind.table1.as_ref().map(Table1Plan::new).transpose()?;
    let eval = suite.kind.eval.as_ref().map(|e| EvalPlan::new(e, suite)).transpose()?;
    // Per Table 1 group, the pooled locality histogram (rows cannot hold the profiles).
    let mut locality: Vec<LocalityHistogram> = table1.as_ref().map_or(Vec::new(), |t| vec![LocalityHistogram::default(); t.groups().len()]);
    // A chunk's rows go to the accumulator and the row files in mesh order.
    let mut flush = |per_mesh: Vec<Vec<MeshRow>>| -> Result<(), RecordError> {
        for row in per_mesh.into_iter().flatten() {
            acc.add(&row).map_err(RecordError::Other)?;
            failed_rows += usize::from(row.status != "ok" && !crate::record::is_rejected(&row.status));
            sink.push(row)?;
        }
        Ok(())
    };
    let mut compute = |chunk: &[(usize, CorpusItem)]| -> Result<Vec<Vec<MeshRow>>, RecordError> {
        let mut per_mesh: Vec<Vec<MeshRow>> = vec![Vec::new(); chunk.len()];
        if let Some(t) = &table1 {
            let (rows, runs) = t.chunk(chunk, &layout, &batch);
            for (slot, rows) in per_mesh.iter_mut().zip(rows) {
                slot.extend(rows);
            }
            t.pool_locality(&runs, &mut locality);
        }
        if let Some(e) = &eval {
            // The eval part covers the first `limit` meshes of the corpus only.
            let sub: Vec<(usize, CorpusItem)> = chunk.iter().filter(|(i, _)| e.suite.limit.is_none_or(|l| *i < l)).cloned().collect();
            let rows = e.chunk(&sub, out, &layout, &batch)?;
            let mut it = rows.into_iter();
            for (slot, (i, _)) in per_mesh.iter_mut().zip(chunk) {
                if e.suite.limit.is_none_or(|l| *i < l) {
                    slot.extend(it.next().expect("one entry per evaluated mesh"));
                }
            }
        }
        Ok(per_mesh)
    };
    // Each chunk's rows are written while the next chunk is measured (one task of the pool writes,
    // the others measure and take the writer's core back when it is done), so the cores do not
    // wait for the writer between chunks. Same rows, same order; a write error still ends the run
    // (after the chunk in flight).
    let mut pending: Vec<Vec<MeshRow>> = Vec::new();
    for chunk in selected.chunks(CHUNK) {
        let previous = std::mem::take(&mut pending);
        let (flushed, computed) = rayon::join(|| flush(previous), || compute(chunk));
        flushed?;
        pending = computed?;
    }
    flush(pending)?;
    let (count, csv_sha256) = sink.finish()?;
    let locality_sha256 = match &table1 {
        Some(t) => {
            crate::run_rows::write_locality(out, &t.groups(), &locality)?;
            Some(sha256_file(&out.join(crate::record::LOCALITY_FILE))?)
        }
        None => None,
    };
    let record = Record {
        format: RECORD_FORMAT.into(),
        meshbench_version: env!("CARGO_PKG_VERSION").into(),
        git_revision: git_revision(),
        suite: SuiteInfo {
            name: suite.name.clone(),
            kind: suite.kind.name().into(),
            file: suite.file.as_ref().map(|p| p.display().to_string()),
            file_sha256: suite.file.as_ref().map(|p| sha256_file(p)).transpose()?,
        },
        corpus: CorpusInfo { name: suite.corpus.name.clone(), spec: suite.corpus_arg.clone(), meshes: items.len(), content_sha256: corpus_hash },
        shard: shard.map(|s| s.to_string()),
        meshes_run: selected.len(),
        options: options_json(suite),
        groups: groups.iter().map(|g| g.0.clone()).collect(),
        figures: acc.figures(),
        rows: RowsInfo { count, text_columns: layout.text.clone(), numeric_columns: layout.numeric.clone(), csv_sha256, locality_sha256 },
        budgets: Some(crate::budgets::current()),
    };
    write_record(out, &record)?;
    let wall_seconds = start.elapsed().as_secs_f64();
    crate::record::write_timing(out, wall_seconds, &format!("run {}", suite.name))?;
    Ok(RunOutput { record, dir: out.to_path_buf(), failed_rows, wall_seconds })
}

/// The Table 1 part: one table1 config per distinct option set (the quirk flag on and off are
/// two configs of the same tokenizer); each variant knows its config and position in it.
struct Table1Plan<'a> {
    suite: &'a Table1Suite,
    configs: Vec<Config>,
    where_: Vec<(usize, usize)>,
}

impl<'a> Table1Plan<'a> {
    fn new(t: &'a Table1Suite) -> Result<Table1Plan<'a>, RecordError> {
        let OptionSets { options, names, where_ } = OptionSets::of(t.variants.iter().map(|v| (v.tokenizer.as_str(), &v.options)));
        let configs = options
            .iter()
            .zip(&names)
            .map(|(o, n)| Config::new(n, t.protocols.clone(), o.clone()))
            .collect::<Result<_, _>>()
            .map_err(RecordError::Other)?;
        Ok(Table1Plan { suite: t, configs, where_ })
    }

    /// The part's record groups, `label/protocol`, variant-major.
    fn groups(&self) -> Vec<String> {
        self.suite.variants.iter().flat_map(|v| self.suite.protocols.iter().map(move |p| format!("{}/{p}", v.label))).collect()
    }

    /// Adds the locality histograms of a chunk's runs to `pooled` (one per [`Self::groups`]).
    fn pool_locality(&self, runs: &[table1::Table1Run], pooled: &mut [LocalityHistogram]) {
        let np = self.suite.protocols.len();
        for (v, &(c, pos)) in self.where_.iter().enumerate() {
            for p in 0..np {
                pooled[v * np + p].merge(&runs[c].locality[pos * np + p]);
            }
        }
    }

    /// Rows of every mesh of the chunk, in variant × protocol order, and the Table 1 runs they
    /// come from (one per config).
    fn chunk(&self, chunk: &[(usize, CorpusItem)], layout: &Layout, batch: &BatchOptions) -> (Vec<Vec<MeshRow>>, Vec<table1::Table1Run>) {
        let t = self.suite;
        let items: Vec<CorpusItem> = chunk.iter().map(|(_, it)| it.clone()).collect();
        let runs: Vec<table1::Table1Run> = self.configs.iter().map(|c| table1::run(&items, c, batch)).collect();
        let np = t.protocols.len();
        let table1_columns = columns(Part::Table1);
        // Rows are built on every core (in order): done on one, the others waited for it.
        let rows = chunk
            .par_iter()
            .enumerate()
            .map(|(m, (index, item))| {
                let mut rows = Vec::new();
                for (v, variant) in t.variants.iter().enumerate() {
                    let (c, pos) = self.where_[v];
                    let per_mesh = self.configs[c].tokenizers.len() * np;
                    for (p, protocol) in t.protocols.iter().enumerate() {
                        let row = &runs[c].rows[m * per_mesh + pos * np + p];
                        debug_assert_eq!((row.mesh.as_str(), row.protocol), (item.name.as_str(), *protocol));
                        let values: Vec<(&str, Option<f64>)> = table1_columns.iter().map(|c| (c.name, c.of_table1(row))).collect();
                        rows.push(layout.row(*index, &item.name, &format!("{}/{protocol}", variant.label), row.status(), &[], &values));
                    }
                }
                rows
            })
            .collect();
        (rows, runs)
    }
}

/// Where a perturbation method's prediction of `stem` is written, relative to the run folder.
pub fn perturbed_path(method: &str, stem: &str) -> PathBuf {
    Path::new("predictions").join(method).join(format!("{stem}.obj"))
}

/// The eval part: prediction folders indexed once (by stem, as `meshbench eval` pairs them).
struct EvalPlan<'a> {
    suite: &'a EvalSuite,
    opts: EvalOptions,
    dir_plans: BTreeMap<String, MethodPlan>,
}

impl<'a> EvalPlan<'a> {
    fn new(e: &'a EvalSuite, suite: &Suite) -> Result<EvalPlan<'a>, RecordError> {
        crate::budgets::check_samples(e.options.pair.samples as u64, e.options.pair.repeats as u64).map_err(|m| RecordError::Other(format!("suite {}: [eval] {m}", suite.name)))?;
        let opts = e.options();
        let dir_inputs: Vec<MethodInput> = e
            .methods
            .iter()
            .filter_map(|m| match &m.source {
                MethodSource::Dir { dir, tokenizer } => Some(MethodInput { name: m.name.clone(), dir: dir.clone(), tokenizer: tokenizer.clone() }),
                MethodSource::Perturb { .. } | MethodSource::Listed { .. } => None,
            })
            .collect();
        let mut dir_plans = BTreeMap::new();
        if !dir_inputs.is_empty() {
            let (_, plans, _) = crate::eval::pairing::method_plans_for_suite(&suite.corpus, &dir_inputs).map_err(RecordError::Other)?;
            for mp in plans {
                dir_plans.insert(mp.input.name.clone(), mp);
            }
        }
        Ok(EvalPlan { suite: e, opts, dir_plans })
    }

    /// Writes the chunk's perturbation predictions, scores every pair; per mesh, in method order,
    /// the record rows (pair rows, then peer rows protocol by protocol; files named relative to
    /// the run folder).
    fn chunk(&self, chunk: &[(usize, CorpusItem)], out: &Path, layout: &Layout, batch: &BatchOptions) -> Result<Vec<Vec<MeshRow>>, RecordError> {
        let e = self.suite;
        if let Some(plan) = &e.plan {
            return Ok(self.plan_chunk(plan, chunk, layout, batch));
        }
        let items: Vec<CorpusItem> = chunk.iter().map(|(_, it)| it.clone()).collect();
        let stems: Vec<String> = items.iter().map(|it| stem_of(&it.name)).collect();
        let mut methods: Vec<MethodPlan> = Vec::new();
        for m in &e.methods {
            match &m.source {
                MethodSource::Dir { .. } => methods.push(self.dir_plans[&m.name].clone()),
                MethodSource::Listed { .. } => unreachable!("listed methods come with a plan"),
                MethodSource::Perturb { kind, seed } => {
                    let ledger = perturb_items(&items, &[*kind], *seed, batch, |_, stem| out.join(perturbed_path(&m.name, stem)));
                    let mut preds = BTreeMap::new();
                    for (row, stem) in ledger.into_iter().zip(&stems) {
                        // A failed perturbation leaves no file: the pair reports "no prediction".
                        if row.status == "ok" {
                            let rel = perturbed_path(&m.name, stem);
                            preds.insert(
                                stem.clone(),
                                CorpusItem { name: rel.display().to_string(), source: ItemSource::File(out.join(&rel)), faces_hint: None },
                            );
                        }
                    }
                    methods.push(MethodPlan {
                        input: MethodInput { name: m.name.clone(), dir: out.join("predictions").join(&m.name), tokenizer: None },
                        preds,
                    });
                }
            }
        }
        let scored = batch::run(&items, batch, |item| {
            let stem = stem_of(&item.name);
            let pairs = if e.pair_metrics { evaluate_stem(&stem, item, &methods, &self.opts) } else { Vec::new() };
            Ok((pairs, self.peer_rows_of_stem(&stem, item, &methods)))
        });
        // Relative to the run folder, so shards and a single run name the same file.
        let relative = |m: &EvalMethod, item: &CorpusItem, pred_file: &str| match &m.source {
            MethodSource::Perturb { .. } if !pred_file.is_empty() => perturbed_path(&m.name, &stem_of(&item.name)).display().to_string(),
            _ => pred_file.to_string(),
        };
        let strip = |status: &str| status.replace(&format!("{}/", out.display()), "");
        let mut result = Vec::new();
        for ((index, item), outcome) in chunk.iter().zip(scored) {
            let (pairs, peers): (Vec<PairRow>, Vec<ProtocolRow>) = match outcome.result {
                Ok(r) => r,
                Err(msg) => {
                    let pairs = if e.pair_metrics {
                        methods
                            .iter()
                            .map(|m| PairRow {
                                method: m.input.name.clone(),
                                stem: stem_of(&item.name),
                                gt_file: item.source_display(),
                                status: format!("error: {msg}"),
                                ..Default::default()
                            })
                            .collect()
                    } else {
                        Vec::new()
                    };
                    let peers = self
                        .peer_protocols()
                        .iter()
                        .flat_map(|p| (0..methods.len()).map(|i| failed_peer_row(*p, i, &stem_of(&item.name), item, msg.clone())))
                        .collect();
                    (pairs, peers)
                }
            };
            let mut rows = Vec::new();
            for (m, r) in e.methods.iter().zip(pairs) {
                let r = PairRow { pred_file: relative(m, item, &r.pred_file), status: strip(&r.status), ..r };
                rows.push(mesh_row(layout, *index, item, &r));
            }
            for r in peers {
                let m = &e.methods[r.method];
                let r = ProtocolRow { pred_file: relative(m, item, &r.pred_file), result: r.result.map_err(|e| strip(&e)), ..r };
                rows.push(peer_mesh_row(layout, *index, item, &m.name, &r));
            }
            result.push(rows);
        }
        Ok(result)
    }

    fn peer_protocols(&self) -> &[Protocol] {
        self.suite.peer.as_ref().map_or(&[][..], |p| &p.protocols[..])
    }

    /// A suite's ground truth under every peer protocol (protocol by protocol, method order
    /// within); a method without a prediction gets an error row.
    fn peer_rows_of_stem(&self, stem: &str, item: &CorpusItem, methods: &[MethodPlan]) -> Vec<ProtocolRow> {
        let Some(peer) = &self.suite.peer else { return Vec::new() };
        let (group, infos) = stem_group(stem, item, methods);
        let mut out = Vec::new();
        for &p in &peer.protocols {
            let mut scored = score_group(&group, &infos, p, peer).into_iter();
            for (i, m) in methods.iter().enumerate() {
                out.push(if m.preds.contains_key(stem) {
                    scored.next().expect("one row per pair")
                } else {
                    failed_peer_row(p, i, stem, item, format!("no {} prediction for this ground truth", m.input.name))
                });
            }
        }
        out
    }

    /// A command's plan: group `index` of the plan is chunk item `index` (the suite's corpus is
    /// the plan's ground truths); its rows in pair order, scored by the same code as a suite's.
    fn plan_chunk(&self, plan: &Plan, chunk: &[(usize, CorpusItem)], layout: &Layout, batch: &BatchOptions) -> Vec<Vec<MeshRow>> {
        use rayon::prelude::*;
        let groups: Vec<&GtGroup> = chunk.iter().map(|(i, _)| &plan.groups[*i]).collect();
        let bar = batch::progress_bar(groups.len(), batch);
        // Neither scorer fails: a broken file or a panic is its row's error.
        let scored: Vec<(Vec<PairRow>, Vec<ProtocolRow>)> = groups
            .par_iter()
            .map(|g| {
                let pairs = if self.suite.pair_metrics { evaluate_group(g, &plan.methods, &self.opts) } else { Vec::new() };
                let peers = match &self.suite.peer {
                    Some(peer) => peer.protocols.iter().flat_map(|p| score_group(g, &plan.methods, *p, peer)).collect(),
                    None => Vec::new(),
                };
                bar.inc(1);
                (pairs, peers)
            })
            .collect();
        bar.finish_and_clear();
        let mut result = Vec::new();
        for (((index, item), group), (pairs, peers)) in chunk.iter().zip(groups).zip(scored) {
            // A pair list may score several predictions of a method against one ground truth:
            // each row is keyed by its pair's name then, so compare matches them.
            let keyed = |stem: &str| if stem == group.key { item.clone() } else { CorpusItem { name: format!("{}#{stem}", item.name), ..item.clone() } };
            let mut rows: Vec<MeshRow> = pairs.iter().map(|r| mesh_row(layout, *index, &keyed(&r.stem), r)).collect();
            rows.extend(peers.iter().map(|r| peer_mesh_row(layout, *index, &keyed(&r.stem), &plan.methods[r.method].name, r)));
            result.push(rows);
        }
        result
    }
}

fn failed_peer_row(protocol: Protocol, method: usize, stem: &str, gt: &CorpusItem, why: String) -> ProtocolRow {
    ProtocolRow {
        protocol,
        method,
        stem: stem.to_string(),
        gt_file: gt.source_display(),
        pred_file: String::new(),
        result: Err(why),
        decode_failed: false,
        frame_mismatch: None,
    }
}

/// The record row of one peer row: group `method/protocol`, the protocol's own columns.
fn peer_mesh_row(layout: &Layout, index: usize, item: &CorpusItem, method: &str, r: &ProtocolRow) -> MeshRow {
    let values: Vec<(&str, Option<f64>)> =
        columns(Part::Peer).iter().filter(|c| peer_protocol(c.name) == Some(r.protocol)).map(|c| (c.name, c.of_peer(r))).collect();
    let status = match &r.result {
        Ok(_) => "ok".to_string(),
        Err(e) => format!("error: {e}"),
    };
    let text: Vec<(&str, String)> = text_columns(Part::Peer).iter().map(|c| (c.name, c.of_peer(r))).collect();
    layout.row(index, &item.name, &peer_group(method, r.protocol), status, &text, &values)
}

/// The record row of one pair row.
fn mesh_row(layout: &Layout, index: usize, item: &CorpusItem, r: &PairRow) -> MeshRow {
    let values: Vec<(&str, Option<f64>)> = columns(Part::Eval).iter().map(|c| (c.name, c.of_pair(r))).collect();
    let text: Vec<(&str, String)> = text_columns(Part::Eval).iter().map(|c| (c.name, c.of_pair(r))).collect();
    layout.row(index, &item.name, &r.method, r.status.clone(), &text, &values)
}
