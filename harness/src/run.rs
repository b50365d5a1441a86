//! Running a suite ([`run_suite`]): resolve its corpus, process it in chunks (each chunk through
//! the Table 1 or eval library code), stream every per-mesh row into the run folder and fold it
//! into the figures, then write `record.json` (see [`crate::record`]).
//!
//! Memory is bounded by one chunk of meshes plus the per-(group, metric) sums: rows are written
//! as they are produced, so a 30,000-mesh run holds no more than a 1,500-mesh one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mesh::Geometry;
use metrics::sampling::seed_for;
use tokenizers::Options;

use crate::batch::{self, BatchOptions, Shard};
use crate::corpus::{CorpusItem, ItemSource};
use crate::eval::pairing::{stem_of, MethodInput, MethodPlan};
use crate::eval::rows::{evaluate_stem, EvalOptions, PairRow};
use crate::record::{
    content_hash, git_revision, sha256_file, suite_groups, write_record, Accumulator, CorpusInfo, Layout, MeshRow, Record,
    RecordError, RowSink, RowsInfo, SuiteInfo, RECORD_FORMAT,
};
use crate::spec::resolve;
use crate::suite::{EvalSuite, MethodSource, Suite, Table1Suite};
use crate::table1::{self, Config};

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
        serde_json::json!({
            "limit": e.limit,
            "samples": e.samples,
            "seed": e.seed,
            "si_mode": format!("{:?}", e.si_mode).to_lowercase(),
            "weld": e.weld.name(),
            "methods": e.methods.iter().map(|m| match &m.source {
                MethodSource::Dir { dir, tokenizer } => serde_json::json!({"name": m.name, "dir": dir.display().to_string(), "tokenizer": tokenizer}),
                MethodSource::Perturb { kind, seed } => serde_json::json!({"name": m.name, "perturb": kind.name(), "seed": seed}),
            }).collect::<Vec<_>>(),
        })
    });
    serde_json::json!({ "limit": suite.limit, "metrics": suite.metrics, "table1": table1, "eval": eval })
}

/// What a finished run reports back.
#[derive(Clone, Debug)]
pub struct RunOutput {
    pub record: Record,
    pub dir: PathBuf,
    /// Rows whose status is neither `ok` nor `rejected: …` (a reference's refusal is a finding).
    pub failed_rows: usize,
    pub wall_seconds: f64,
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
/// (record.json, rows.csv, rows.parquet, timing.json; eval perturbation methods also
/// `predictions/<method>/`). Item failures are rows with an error status, not an `Err`; `Err`
/// means the corpus cannot be resolved or the folder cannot be written.
///
/// Everything is written into a temporary sibling folder that replaces `out` only when complete
/// ([`crate::record::stage_dir`]): a run killed half-way leaves the previous run untouched.
pub fn run_suite(suite: &Suite, shard: Option<Shard>, out: &Path, progress: bool) -> Result<RunOutput, RecordError> {
    let final_dir = out;
    let stage = crate::record::stage_dir(final_dir)?;
    let result = run_into(suite, shard, &stage, progress);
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

fn run_into(suite: &Suite, shard: Option<Shard>, out: &Path, progress: bool) -> Result<RunOutput, RecordError> {
    let start = std::time::Instant::now();
    let items = suite_items(suite)?;
    let corpus_hash = content_hash(&items)?;
    let selected: Vec<(usize, CorpusItem)> =
        items.iter().cloned().enumerate().filter(|(_, it)| shard.is_none_or(|s| s.contains(&it.name))).collect();
    let layout = Layout::of(&suite.kind);
    let groups = suite_groups(suite);
    let mut acc = Accumulator::new(&groups, &layout).map_err(RecordError::Other)?;
    let mut sink = RowSink::create(out, &layout)?;
    let mut failed_rows = 0usize;
    let batch = BatchOptions { shard: None, progress, label: suite.name.clone() };
    let table1 = suite.kind.table1.as_ref().map(Table1Plan::new).transpose()?;
    let eval = suite.kind.eval.as_ref().map(|e| EvalPlan::new(e, suite)).transpose()?;
    for chunk in selected.chunks(CHUNK) {
        let mut per_mesh: Vec<Vec<MeshRow>> = vec![Vec::new(); chunk.len()];
        if let Some(t) = &table1 {
            for (slot, rows) in per_mesh.iter_mut().zip(t.chunk(chunk, &layout, &batch)) {
                slot.extend(rows);
            }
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
        for row in per_mesh.into_iter().flatten() {
            acc.add(&row).map_err(RecordError::Other)?;
            failed_rows += usize::from(row.status != "ok" && !crate::record::is_rejected(&row.status));
            sink.push(row)?;
        }
    }
    let (count, csv_sha256) = sink.finish()?;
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
        rows: RowsInfo { count, text_columns: layout.text.clone(), numeric_columns: layout.numeric.clone(), csv_sha256 },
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
        let mut option_sets: Vec<Options> = Vec::new();
        let mut names: Vec<Vec<String>> = Vec::new();
        let mut where_: Vec<(usize, usize)> = Vec::new();
        for v in &t.variants {
            let c = match option_sets.iter().position(|o| *o == v.options) {
                Some(c) => c,
                None => {
                    option_sets.push(v.options.clone());
                    names.push(Vec::new());
                    option_sets.len() - 1
                }
            };
            names[c].push(v.tokenizer.clone());
            where_.push((c, names[c].len() - 1));
        }
        let configs = option_sets
            .iter()
            .zip(&names)
            .map(|(o, n)| Config::new(n, t.protocols.clone(), o.clone()))
            .collect::<Result<_, _>>()
            .map_err(RecordError::Other)?;
        Ok(Table1Plan { suite: t, configs, where_ })
    }

    /// Rows of every mesh of the chunk, in variant × protocol order.
    fn chunk(&self, chunk: &[(usize, CorpusItem)], layout: &Layout, batch: &BatchOptions) -> Vec<Vec<MeshRow>> {
        let t = self.suite;
        let items: Vec<CorpusItem> = chunk.iter().map(|(_, it)| it.clone()).collect();
        let runs: Vec<table1::Table1Run> = self.configs.iter().map(|c| table1::run(&items, c, batch)).collect();
        let np = t.protocols.len();
        chunk
            .iter()
            .enumerate()
            .map(|(m, (index, item))| {
                let mut rows = Vec::new();
                for (v, variant) in t.variants.iter().enumerate() {
                    let (c, pos) = self.where_[v];
                    let per_mesh = self.configs[c].tokenizers.len() * np;
                    for (p, protocol) in t.protocols.iter().enumerate() {
                        let row = &runs[c].rows[m * per_mesh + pos * np + p];
                        debug_assert_eq!((row.mesh.as_str(), row.protocol), (item.name.as_str(), *protocol));
                        let f = row.figures();
                        rows.push(layout.row(
                            *index,
                            &item.name,
                            &format!("{}/{protocol}", variant.label),
                            row.status(),
                            &[],
                            &[
                                ("faces_input", row.faces_input.map(|x| x as f64)),
                                ("faces_encoded", f.map(|m| m.faces_encoded as f64)),
                                ("tokens", f.map(|m| m.tokens as f64)),
                                ("compression_ratio", f.and_then(|m| m.compression_ratio)),
                                ("compression_ratio_input", f.and_then(|m| m.compression_ratio_input)),
                                ("ptme", f.and_then(|m| m.ptme)),
                                ("local_ratio", f.and_then(|m| m.local.as_ref().map(|l| l.tok_occ))),
                                ("round_trip", f.map(|m| if m.round_trip { 1.0 } else { 0.0 })),
                                ("local_ratio_coord", f.and_then(|m| m.local_ratio_coord)),
                                ("repo_ratio", f.and_then(|m| m.repo_ratio)),
                                ("over_limit", f.map(|m| if m.over_limit { 1.0 } else { 0.0 })),
                                ("faces_recovered", f.and_then(|m| m.faces_recovered.map(|r| if r { 1.0 } else { 0.0 }))),
                            ],
                        ));
                    }
                }
                rows
            })
            .collect()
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
        crate::budgets::check_samples(e.samples as u64, 1).map_err(|m| RecordError::Other(format!("suite {}: [eval] {m}", suite.name)))?;
        let opts = EvalOptions { samples: e.samples, seed: e.seed, si_mode: e.si_mode, weld: e.weld, ..EvalOptions::default() };
        let dir_inputs: Vec<MethodInput> = e
            .methods
            .iter()
            .filter_map(|m| match &m.source {
                MethodSource::Dir { dir, tokenizer } => Some(MethodInput { name: m.name.clone(), dir: dir.clone(), tokenizer: tokenizer.clone() }),
                MethodSource::Perturb { .. } => None,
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

    /// Writes the chunk's perturbation predictions, scores every pair; rows per mesh in method order.
    fn chunk(&self, chunk: &[(usize, CorpusItem)], out: &Path, layout: &Layout, batch: &BatchOptions) -> Result<Vec<Vec<MeshRow>>, RecordError> {
        let e = self.suite;
        let items: Vec<CorpusItem> = chunk.iter().map(|(_, it)| it.clone()).collect();
        let stems: Vec<String> = items.iter().map(|it| stem_of(&it.name)).collect();
        let mut methods: Vec<MethodPlan> = Vec::new();
        for m in &e.methods {
            match &m.source {
                MethodSource::Dir { .. } => methods.push(self.dir_plans[&m.name].clone()),
                MethodSource::Perturb { kind, seed } => {
                    let kind = *kind;
                    let written = batch::run(&items, batch, |item| {
                        let stem = stem_of(&item.name);
                        let mesh = match item.load()?.geometry {
                            Geometry::Mesh(m) => m,
                            Geometry::Points(_) => return Err("a point cloud cannot be perturbed".to_string()),
                        };
                        let (pm, _) = mesh::perturb::apply(&mesh, kind, seed_for(*seed, &stem)).map_err(|e| e.to_string())?;
                        let rel = perturbed_path(&m.name, &stem);
                        let path = out.join(&rel);
                        std::fs::create_dir_all(path.parent().expect("has a parent")).map_err(|e| e.to_string())?;
                        mesh::io::write_obj(&path, &pm).map_err(|e| format!("{}: {e}", path.display()))?;
                        Ok(rel)
                    });
                    let mut preds = BTreeMap::new();
                    for (o, stem) in written.into_iter().zip(&stems) {
                        // A failed perturbation leaves no file: the pair reports "no prediction".
                        if let Ok(rel) = o.result {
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
        let scored = batch::run(&items, batch, |item| Ok(evaluate_stem(&stem_of(&item.name), item, &methods, &self.opts)));
        Ok(chunk
            .iter()
            .zip(scored)
            .map(|((index, item), outcome)| {
                let rows: Vec<PairRow> = match outcome.result {
                    Ok(r) => r,
                    Err(msg) => methods
                        .iter()
                        .map(|m| PairRow { method: m.input.name.clone(), status: format!("error: {msg}"), ..Default::default() })
                        .collect(),
                };
                e.methods
                    .iter()
                    .zip(rows)
                    .map(|(m, r)| {
                        let b = |x: Option<bool>| x.map(|v| if v { 1.0 } else { 0.0 });
                        let pred_file = match &m.source {
                            // Relative to the run folder, so shards and a single run name the same file.
                            MethodSource::Perturb { .. } if !r.pred_file.is_empty() => perturbed_path(&m.name, &stem_of(&item.name)).display().to_string(),
                            _ => r.pred_file.clone(),
                        };
                        let status = r.status.replace(&format!("{}/", out.display()), "");
                        layout.row(
                            *index,
                            &item.name,
                            &m.name,
                            status,
                            &[("gt_file", item.source_display()), ("pred_file", pred_file)],
                            &[
                                ("pred_faces", r.pred_faces.map(|x| x as f64)),
                                ("cd", r.cd),
                                ("hd", r.hd),
                                ("manifold", b(r.manifold)),
                                ("two_manifold", b(r.two_manifold)),
                                ("has_holes", b(r.has_holes)),
                                ("has_self_intersections", b(r.has_self_intersections)),
                                ("missing_part", b(r.missing_part)),
                                ("missing_fraction", r.missing_fraction),
                                ("boundary_edges", r.boundary_edges.map(|x| x as f64)),
                                ("self_intersecting_faces", r.self_intersecting_faces.map(|x| x as f64)),
                            ],
                        )
                    })
                    .collect()
            })
            .collect())
    }
}
