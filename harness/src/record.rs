//! Run records: what `meshbench run SUITE` writes into its folder, and the streaming machinery
//! that `run` and `merge` share so that a merged set of shards is byte-identical to one run.
//!
//! A run folder holds
//! * `record.json` — [`Record`]: suite, corpus (+ content hash), git revision, options, the
//!   summary figures (name → value, direction, tolerance) and a description of the rows. It holds
//!   nothing that changes between two runs of the same revision on the same corpus (no times, no
//!   host names, no thread counts), so records can be compared byte for byte;
//! * `rows.csv` and `rows.parquet` — one row per (mesh, group): `index` (the mesh's position in
//!   the full corpus), `mesh`, `group`, `status`, the kind's text columns, then numeric columns;
//! * `timing.json` — wall time and threads; never compared.
//!
//! Figures are computed from the rows alone, in corpus order ([`Accumulator`]): a mean is
//! `Σ v / n` summed in corpus order over the `ok` rows that have the value, `failed` counts the
//! rows that are neither `ok` nor `rejected: …`, `rejected` the rows the reference code refuses and
//! `over_limit` the ok rows flagged over the reference loader's size limit. [`crate::merge`] replays the shards' rows in corpus order through the
//! same accumulator and sink, so it reproduces the single run exactly.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use polars::prelude::{ParquetCompression, ParquetWriter as PlParquetWriter};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::aggregate::Mean;
use crate::corpus::{CorpusItem, ItemSource};
use crate::report::{Kind, Table, Value};
use crate::metric_registry::{columns, metric_def, metrics, peer_protocol, text_columns, Aggregation, Direction, Part, Tolerance};
use crate::suite::{Suite, SuiteKind};

/// Record format tag; bump when a field changes meaning.
pub const RECORD_FORMAT: &str = "meshbench-record/1";
/// Rows per Parquet row group. Fixed (not tied to the run's chunking) so a merged file has the
/// same row groups as a single run's.
pub const ROW_GROUP: usize = 65_536;

/// A summary figure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    /// `group/metric`, unique within a record.
    pub name: String,
    pub group: String,
    pub metric: String,
    /// `None` when no row had the value.
    pub value: Option<f64>,
    /// Rows the value is over (the ok rows with the value; all rows for `failed`).
    pub n: usize,
    pub direction: Direction,
    pub tolerance: Tolerance,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuiteInfo {
    pub name: String,
    pub kind: String,
    /// The suite file as given on the command line (`None` for suites built in code).
    pub file: Option<String>,
    /// SHA-256 of the suite file's bytes.
    pub file_sha256: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CorpusInfo {
    pub name: String,
    /// `builtin` or the spec path as the suite names it.
    pub spec: String,
    /// Meshes of the full corpus (after the suite's `limit`, before sharding).
    pub meshes: usize,
    /// See [`content_hash`].
    pub content_sha256: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowsInfo {
    pub count: usize,
    pub text_columns: Vec<String>,
    pub numeric_columns: Vec<String>,
    /// SHA-256 of rows.csv.
    pub csv_sha256: String,
    /// SHA-256 of locality.csv (runs with a Table 1 part; absent in records older than it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locality_sha256: Option<String>,
}

/// `record.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub format: String,
    pub meshbench_version: String,
    /// `git rev-parse HEAD` of the working directory, or `unknown`.
    pub git_revision: String,
    pub suite: SuiteInfo,
    pub corpus: CorpusInfo,
    /// `K/N` for a shard run, `None` for a full (or merged) run.
    pub shard: Option<String>,
    /// Meshes this run processed.
    pub meshes_run: usize,
    /// Everything that determines the figures besides the corpus (tokenizers and their options,
    /// protocols, eval settings, metrics).
    pub options: serde_json::Value,
    /// Row groups in report order.
    pub groups: Vec<String>,
    pub figures: Vec<Figure>,
    pub rows: RowsInfo,
    /// The budgets in force (`--max-file-bytes`, …); absent in records older than them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budgets: Option<crate::budgets::Budgets>,
}

impl Record {
    /// The figures of a record as a Markdown table: one row per group, one column per metric.
    pub fn summary_markdown(&self) -> String {
            let record = self;
        let mut metrics: Vec<&str> = Vec::new();
        for f in &record.figures {
            if !metrics.contains(&f.metric.as_str()) {
                metrics.push(&f.metric);
            }
        }
        let mut s = format!(
            "# {} on {} ({} of {} meshes{})\n\nrevision {}; means over the ok rows of each group.\n\n| group | {} |\n|:---|{}\n",
            record.suite.name,
            record.corpus.name,
            record.meshes_run,
            record.corpus.meshes,
            record.shard.as_ref().map(|s| format!(", shard {s}")).unwrap_or_default(),
            record.git_revision,
            metrics.join(" | "),
            "---:|".repeat(metrics.len())
        );
        for g in &record.groups {
            let cells: Vec<String> = metrics
                .iter()
                .map(|m| {
                    record.figure(&format!("{g}/{m}")).and_then(|f| f.value).map_or_else(
                        || "—".into(),
                        |v| if *m == "failed" { format!("{v:.0}") } else { format!("{v:.4}") },
                    )
                })
                .collect();
            s.push_str(&format!("| {g} | {} |\n", cells.join(" | ")));
        }
        s
    }

    /// Reads `DIR/record.json` (or the file itself when `path` is a file).
    pub fn read(path: &Path) -> Result<Record, RecordError> {
        let file = if path.is_dir() { path.join("record.json") } else { path.to_path_buf() };
        let text = std::fs::read_to_string(&file).map_err(|source| RecordError::Io { path: file.clone(), source })?;
        serde_json::from_str(&text).map_err(|e| RecordError::Invalid { path: file, message: e.to_string() })
    }

    /// [`Record::read`], then checks the record against the rows beside it: rows.csv must hash to
    /// `rows.csv_sha256` and hold `rows.count` rows, rows.parquet must hold `rows.count` rows. A
    /// mismatch (a run killed while rewriting the folder, a truncated copy, an edited file) is an
    /// error naming the file and what differs, so that no command reports on rows the record does
    /// not describe.
    pub fn read_verified(path: &Path) -> Result<Record, RecordError> {
        let record = Record::read(path)?;
        let dir = if path.is_dir() { path.to_path_buf() } else { path.parent().unwrap_or(Path::new(".")).to_path_buf() };
        record.verify_rows(&dir)?;
        Ok(record)
    }

    /// The checks of [`Record::read_verified`] on the run folder `dir`.
    pub fn verify_rows(&self, dir: &Path) -> Result<(), RecordError> {
        let bad = |path: PathBuf, message: String| RecordError::Invalid { path, message: format!("{message}; record.json does not describe these rows (an interrupted or altered run?) — rerun it") };
        let csv_path = dir.join("rows.csv");
        let sha = sha256_file(&csv_path)?;
        if sha != self.rows.csv_sha256 {
            return Err(bad(csv_path, format!("SHA-256 {sha} differs from the record's rows.csv_sha256 {}", self.rows.csv_sha256)));
        }
        let mut reader = csv::Reader::from_path(&csv_path).map_err(|e| RecordError::Other(format!("{}: {e}", csv_path.display())))?;
        let mut count = 0usize;
        for r in reader.records() {
            r.map_err(|e| bad(csv_path.clone(), e.to_string()))?;
            count += 1;
        }
        if count != self.rows.count {
            return Err(bad(csv_path, format!("{count} rows, the record says rows.count = {}", self.rows.count)));
        }
        // locality.csv is checked where present; only the paper-style reports read it
        // (`crate::run_rows::read_part_rows`, which needs it), so a baseline kept without it
        // still compares.
        let locality = dir.join(LOCALITY_FILE);
        if let (Some(expected), true) = (&self.rows.locality_sha256, locality.is_file()) {
            let path = locality;
            let sha = sha256_file(&path)?;
            if sha != *expected {
                return Err(bad(path, format!("SHA-256 {sha} differs from the record's rows.locality_sha256 {expected}")));
            }
        }
        let pq_path = dir.join("rows.parquet");
        let file = File::open(&pq_path).map_err(io(&pq_path))?;
        use polars::prelude::SerReader;
        let n = polars::prelude::ParquetReader::new(file).num_rows().map_err(|e| bad(pq_path.clone(), e.to_string()))?;
        if n != self.rows.count {
            return Err(bad(pq_path, format!("{n} rows, the record says rows.count = {}", self.rows.count)));
        }
        Ok(())
    }

    /// The record as written: pretty JSON with a trailing newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("records serialise") + "\n"
    }

    pub fn figure(&self, name: &str) -> Option<&Figure> {
        self.figures.iter().find(|f| f.name == name)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("{0}")]
    Other(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RecordError + '_ {
    move |source| RecordError::Io { path: path.to_path_buf(), source }
}

/// One per-mesh row.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshRow {
    pub index: usize,
    pub mesh: String,
    pub group: String,
    pub status: String,
    pub text: Vec<String>,
    pub values: Vec<Option<f64>>,
}

/// The row layout of a suite kind: text and numeric columns, and which numeric column each
/// metric averages (`None` for `failed`).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub text: Vec<String>,
    pub numeric: Vec<String>,
}

impl Layout {
    /// The columns of the parts present (a combined suite has both sets; a row fills its part's).
    pub fn of(kind: &SuiteKind) -> Layout {
        let mut text = Vec::new();
        let mut numeric: Vec<String> = Vec::new();
        if kind.table1.is_some() {
            numeric.extend(columns(Part::Table1).iter().map(|c| c.name.to_string()));
        }
        if let Some(e) = &kind.eval {
            let mut parts = Vec::new();
            if e.pair_metrics {
                parts.push(Part::Eval);
            }
            if e.peer.is_some() {
                parts.push(Part::Peer);
            }
            for c in parts.into_iter().flat_map(text_columns) {
                if !text.iter().any(|t| t == c.name) {
                    text.push(c.name.to_string());
                }
            }
            if e.pair_metrics {
                numeric.extend(columns(Part::Eval).iter().map(|c| c.name.to_string()));
            }
            // Only the columns of the protocols run: a suite without peers keeps its layout.
            let peers = e.peer.as_ref().map_or(&[][..], |p| &p.protocols[..]);
            numeric.extend(columns(Part::Peer).iter().filter(|c| peer_protocol(c.name).is_some_and(|p| peers.contains(&p))).map(|c| c.name.to_string()));
        }
        Layout { text, numeric }
    }

    /// A row with the named cells set and every other cell empty. Panics on an unknown column
    /// name (a programming error, not an input error).
    pub fn row(&self, index: usize, mesh: &str, group: &str, status: String, text: &[(&str, String)], values: &[(&str, Option<f64>)]) -> MeshRow {
        let mut t = vec![String::new(); self.text.len()];
        for (name, v) in text {
            let i = self.text.iter().position(|c| c == name).unwrap_or_else(|| panic!("no text column {name}"));
            t[i] = v.clone();
        }
        let mut n = vec![None; self.numeric.len()];
        for (name, v) in values {
            let i = self.numeric.iter().position(|c| c == name).unwrap_or_else(|| panic!("no numeric column {name}"));
            n[i] = *v;
        }
        MeshRow { index, mesh: mesh.to_string(), group: group.to_string(), status, text: t, values: n }
    }
}

/// A metric of a group: name, how it aggregates, the column a mean reads, direction, tolerance.
type MetricSlot = (String, Aggregation, Option<usize>, Direction, Tolerance);

/// Folds rows (in corpus order) into the summary figures.
pub struct Accumulator {
    groups: Vec<String>,
    /// Per group: (metric, aggregation, column, direction, tolerance).
    metrics: Vec<Vec<MetricSlot>>,
    /// `[group][metric]`: a mean, or a count as the sum of 0/1.
    sums: Vec<Vec<Mean>>,
    /// The `over_limit` column, which the `over_limit` count reads.
    over_limit_col: Option<usize>,
}

/// Whether a row's status is a reference rejection (`rejected: <reason>`).
pub fn is_rejected(status: &str) -> bool {
    status.starts_with("rejected:")
}

/// A group and the metrics (with tolerances) its figures report.
pub type GroupMetrics = (String, Vec<(String, Tolerance)>);

impl Accumulator {
    pub fn new(groups: &[GroupMetrics], layout: &Layout) -> Result<Accumulator, String> {
        let mut metrics = Vec::new();
        for (_, list) in groups {
            let per = list
                .iter()
                .map(|(m, tol)| {
                    let def = metric_def(m).ok_or_else(|| format!("unknown metric {m:?}"))?;
                    let col = match def.aggregation {
                        Aggregation::Mean(c) | Aggregation::MeanAll(c) => {
                            Some(layout.numeric.iter().position(|n| n == c).ok_or_else(|| format!("metric {m:?} has no column"))?)
                        }
                        _ => None,
                    };
                    Ok((m.clone(), def.aggregation, col, def.direction, *tol))
                })
                .collect::<Result<Vec<_>, String>>()?;
            metrics.push(per);
        }
        let sums = metrics.iter().map(|m| vec![Mean::default(); m.len()]).collect();
        let over_limit_col = layout.numeric.iter().position(|n| n == "over_limit");
        Ok(Accumulator { groups: groups.iter().map(|g| g.0.clone()).collect(), metrics, sums, over_limit_col })
    }

    pub fn add(&mut self, row: &MeshRow) -> Result<(), String> {
        let g = self.groups.iter().position(|g| *g == row.group).ok_or_else(|| format!("row of unknown group {:?}", row.group))?;
        let ok = row.status == "ok";
        let rejected = is_rejected(&row.status);
        let over_limit = ok && self.over_limit_col.is_some_and(|c| row.values[c] == Some(1.0));
        for (m, (_, aggregation, col, _, _)) in self.metrics[g].iter().enumerate() {
            let slot = &mut self.sums[g][m];
            let counted = match aggregation {
                Aggregation::Mean(_) => {
                    if let (true, Some(v)) = (ok, col.and_then(|c| row.values[c])) {
                        slot.add(v);
                    }
                    continue;
                }
                Aggregation::MeanAll(_) => {
                    if let Some(v) = col.and_then(|c| row.values[c]) {
                        slot.add(v);
                    }
                    continue;
                }
                Aggregation::Rejected => rejected,
                Aggregation::OverLimit => over_limit,
                Aggregation::Failed => !ok && !rejected,
            };
            slot.add(if counted { 1.0 } else { 0.0 });
        }
        Ok(())
    }

    pub fn figures(&self) -> Vec<Figure> {
        let mut out = Vec::new();
        for (g, group) in self.groups.iter().enumerate() {
            for (m, (metric, aggregation, _, direction, tolerance)) in self.metrics[g].iter().enumerate() {
                let slot = self.sums[g][m];
                let value = match aggregation {
                    Aggregation::Mean(_) | Aggregation::MeanAll(_) => slot.value(),
                    _ => Some(slot.sum()),
                };
                out.push(Figure {
                    name: format!("{group}/{metric}"),
                    group: group.clone(),
                    metric: metric.clone(),
                    value,
                    n: slot.count(),
                    direction: *direction,
                    tolerance: *tolerance,
                });
            }
        }
        out
    }
}

/// Streams rows into `rows.csv` and `rows.parquet` (fixed row groups of [`ROW_GROUP`]).
pub struct RowSink {
    dir: PathBuf,
    layout: Layout,
    csv: csv::Writer<BufWriter<File>>,
    parquet: Option<polars::io::parquet::write::BatchedWriter<BufWriter<File>>>,
    pending: Vec<MeshRow>,
    count: usize,
}

impl RowSink {
    pub fn create(dir: &Path, layout: &Layout) -> Result<RowSink, RecordError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join("rows.csv");
        let mut csv = csv::Writer::from_writer(BufWriter::new(File::create(&path).map_err(io(&path))?));
        let mut header = vec!["index", "mesh", "group", "status"];
        header.extend(layout.text.iter().map(String::as_str));
        header.extend(layout.numeric.iter().map(String::as_str));
        csv.write_record(&header).map_err(|e| RecordError::Other(format!("{}: {e}", path.display())))?;
        Ok(RowSink { dir: dir.to_path_buf(), layout: layout.clone(), csv, parquet: None, pending: Vec::new(), count: 0 })
    }

    fn table_of(&self, rows: &[MeshRow]) -> Table {
        let mut schema: Vec<(&str, Kind)> = vec![("index", Kind::I64), ("mesh", Kind::Str), ("group", Kind::Str), ("status", Kind::Str)];
        schema.extend(self.layout.text.iter().map(|c| (c.as_str(), Kind::Str)));
        schema.extend(self.layout.numeric.iter().map(|c| (c.as_str(), Kind::F64)));
        let mut t = Table::new(&schema).expect("distinct column names");
        for r in rows {
            let mut v: Vec<Value> = vec![r.index.into(), r.mesh.as_str().into(), r.group.as_str().into(), r.status.as_str().into()];
            v.extend(r.text.iter().map(|s| Value::from(s.as_str())));
            v.extend(r.values.iter().map(|x| Value::from(*x)));
            t.push_row(v).expect("row matches the schema");
        }
        t
    }

    fn flush_parquet(&mut self) -> Result<(), RecordError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let enc = |e: polars::error::PolarsError| RecordError::Other(format!("rows.parquet: {e}"));
        let df = crate::report::parquet::to_dataframe(&self.table_of(&self.pending)).map_err(enc)?;
        if self.parquet.is_none() {
            let path = self.dir.join("rows.parquet");
            let file = BufWriter::new(File::create(&path).map_err(io(&path))?);
            let w = PlParquetWriter::new(file).with_compression(ParquetCompression::Zstd(None)).set_parallel(false);
            self.parquet = Some(w.batched(df.schema()).map_err(enc)?);
        }
        self.parquet.as_mut().expect("opened above").write_batch(&df).map_err(enc)?;
        self.pending.clear();
        Ok(())
    }

    pub fn push(&mut self, row: MeshRow) -> Result<(), RecordError> {
        let num = |x: &Option<f64>| x.map(crate::report::csv::f64_cell).unwrap_or_default();
        let mut rec = vec![row.index.to_string(), row.mesh.clone(), row.group.clone(), row.status.clone()];
        rec.extend(row.text.iter().cloned());
        rec.extend(row.values.iter().map(num));
        self.csv.write_record(&rec).map_err(|e| RecordError::Other(format!("rows.csv: {e}")))?;
        self.pending.push(row);
        self.count += 1;
        if self.pending.len() >= ROW_GROUP {
            self.flush_parquet()?;
        }
        Ok(())
    }

    /// Flushes both files; returns the row count and the SHA-256 of rows.csv.
    pub fn finish(mut self) -> Result<(usize, String), RecordError> {
        if self.count == 0 || !self.pending.is_empty() {
            // An empty run still gets a (schema-only) Parquet file.
            let empty = self.pending.is_empty();
            if empty {
                let enc = |e: polars::error::PolarsError| RecordError::Other(format!("rows.parquet: {e}"));
                let mut df = crate::report::parquet::to_dataframe(&self.table_of(&[])).map_err(enc)?;
                let path = self.dir.join("rows.parquet");
                let file = File::create(&path).map_err(io(&path))?;
                PlParquetWriter::new(file).with_compression(ParquetCompression::Zstd(None)).finish(&mut df).map_err(enc)?;
            } else {
                self.flush_parquet()?;
            }
        }
        if let Some(w) = self.parquet.take() {
            w.finish().map_err(|e| RecordError::Other(format!("rows.parquet: {e}")))?;
        }
        self.csv.flush().map_err(io(&self.dir))?;
        drop(self.csv);
        let path = self.dir.join("rows.csv");
        Ok((self.count, sha256_file(&path)?))
    }
}

/// Reads rows.csv of a run folder as a stream of rows.
pub fn read_rows(dir: &Path, layout: &Layout) -> Result<impl Iterator<Item = Result<MeshRow, RecordError>>, RecordError> {
    let path = dir.join("rows.csv");
    let reader = csv::Reader::from_path(&path).map_err(|e| RecordError::Other(format!("{}: {e}", path.display())))?;
    let (nt, nn) = (layout.text.len(), layout.numeric.len());
    let p = path.clone();
    Ok(reader.into_records().map(move |r| {
        let bad = |m: String| RecordError::Invalid { path: p.clone(), message: m };
        let r = r.map_err(|e| bad(e.to_string()))?;
        if r.len() != 4 + nt + nn {
            return Err(bad(format!("row has {} fields, expected {}", r.len(), 4 + nt + nn)));
        }
        let index = r[0].parse().map_err(|_| bad(format!("index {:?}", &r[0])))?;
        let values = (0..nn)
            .map(|i| {
                let s = &r[4 + nt + i];
                if s.is_empty() { Ok(None) } else { s.parse::<f64>().map(Some).map_err(|_| bad(format!("number {s:?}"))) }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(MeshRow {
            index,
            mesh: r[1].to_string(),
            group: r[2].to_string(),
            status: r[3].to_string(),
            text: (0..nt).map(|i| r[4 + i].to_string()).collect(),
            values,
        })
    }))
}

/// Hex SHA-256 of a file.
pub fn sha256_file(path: &Path) -> Result<String, RecordError> {
    let mut f = File::open(path).map_err(io(path))?;
    let mut h = Sha256::new();
    std::io::copy(&mut f, &mut h).map_err(io(path))?;
    Ok(hex(&h.finalize()))
}

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Content hash of a corpus: SHA-256 over, per item in corpus order, the SHA-256 of
/// `name \0 bytes`, where `bytes` is the file's content, or for a builtin mesh its generated
/// geometry (f64 positions little-endian, then u32 face indices) — so a change of the generator
/// changes the hash as an edited file would.
pub fn content_hash(items: &[CorpusItem]) -> Result<String, RecordError> {
    let per_item: Vec<Result<[u8; 32], RecordError>> = items
        .par_iter()
        .map(|item| {
            let mut h = Sha256::new();
            h.update(item.name.as_bytes());
            h.update([0u8]);
            match &item.source {
                ItemSource::File(path) => {
                    let mut f = File::open(path).map_err(io(path))?;
                    std::io::copy(&mut f, &mut h).map_err(io(path))?;
                }
                ItemSource::Refused { reason, .. } => h.update(reason.as_bytes()),
                ItemSource::Builtin(i) => {
                    let m = &crate::corpus::builtin_corpus()[*i].mesh;
                    for p in &m.positions {
                        for c in p {
                            h.update(c.to_le_bytes());
                        }
                    }
                    for f in &m.faces {
                        for c in f {
                            h.update(c.to_le_bytes());
                        }
                    }
                }
            }
            Ok(h.finalize().into())
        })
        .collect();
    let mut all = Sha256::new();
    for d in per_item {
        all.update(d?);
    }
    Ok(hex(&all.finalize()))
}

/// `git rev-parse HEAD` in the current directory, or `unknown` (no git, not a repository).
pub fn git_revision() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// The record group of a method's rows under a peer protocol.
pub fn peer_group(method: &str, protocol: metrics::protocol::Protocol) -> String {
    format!("{method}/{protocol}")
}

/// The groups of a suite in report order (Table 1 part first: `label/protocol`, variant-major;
/// then the eval methods; then each method under each peer protocol, `method/protocol`,
/// method-major), each with the suite's metrics that apply to its part.
pub fn suite_groups(suite: &Suite) -> Vec<GroupMetrics> {
    let pick = |known: &[&str]| -> Vec<(String, Tolerance)> {
        suite.metrics.iter().filter(|m| known.contains(&m.as_str())).map(|m| (m.clone(), suite.tolerance(m))).collect()
    };
    let mut out = Vec::new();
    if let Some(t) = &suite.kind.table1 {
        let ms = pick(&metrics(Part::Table1).iter().map(|m| m.name).collect::<Vec<_>>());
        for v in &t.variants {
            for p in &t.protocols {
                out.push((format!("{}/{p}", v.label), ms.clone()));
            }
        }
    }
    if let Some(e) = &suite.kind.eval {
        if e.pair_metrics {
            let ms = pick(&metrics(Part::Eval).iter().map(|m| m.name).collect::<Vec<_>>());
            for m in &e.methods {
                out.push((m.name.clone(), ms.clone()));
            }
        }
        if let Some(peer) = &e.peer {
            let peer_metrics = metrics(Part::Peer);
            for m in &e.methods {
                for p in &peer.protocols {
                    let own: Vec<&str> = peer_metrics.iter().filter(|d| d.name == "failed" || peer_protocol(d.name) == Some(*p)).map(|d| d.name).collect();
                    out.push((peer_group(&m.name, *p), pick(&own)));
                }
            }
        }
    }
    out
}

/// The groups of a record with the (metric, tolerance) list of each, read off its figures.
pub fn record_groups(record: &Record) -> Vec<GroupMetrics> {
    record
        .groups
        .iter()
        .map(|g| (g.clone(), record.figures.iter().filter(|f| f.group == *g).map(|f| (f.metric.clone(), f.tolerance)).collect()))
        .collect()
}

/// Entries a run folder may hold; [`commit_dir`] refuses to replace a folder with anything else,
/// so that `--out .` cannot wipe unrelated files.
pub const RUN_FOLDER_ENTRIES: [&str; 10] = [
    "record.json",
    "rows.csv",
    "rows.parquet",
    "locality.csv",
    "timing.json",
    "summary.md",
    "predictions",
    // The paper-style reports (`crate::paper_reports`).
    "paper-table1",
    "paper-eval",
    "paper-protocols",
];

/// The file of a run folder's pooled Table 1 locality histograms (`crate::run_rows`).
pub const LOCALITY_FILE: &str = "locality.csv";

fn sibling(out: &Path, tag: &str) -> Result<PathBuf, RecordError> {
    let name = out.file_name().ok_or_else(|| RecordError::Other(format!("{}: not a folder name", out.display())))?;
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Ok(parent.join(format!(".{}.{tag}-{}", name.to_string_lossy(), std::process::id())))
}

/// Starts writing the run folder `out`: returns a fresh temporary sibling (`.NAME.partial-PID`)
/// to write everything into; [`commit_dir`] moves it into place once complete. A run killed
/// before that leaves `out` as it was (the previous complete run, or nothing).
pub fn stage_dir(out: &Path) -> Result<PathBuf, RecordError> {
    check_replaceable(out)?;
    let tmp = sibling(out, "partial")?;
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    Ok(tmp)
}

fn check_replaceable(out: &Path) -> Result<(), RecordError> {
    if !out.exists() {
        return Ok(());
    }
    if !out.is_dir() {
        return Err(RecordError::Other(format!("{} exists and is not a folder", out.display())));
    }
    for entry in std::fs::read_dir(out).map_err(io(out))? {
        let name = entry.map_err(io(out))?.file_name();
        if !RUN_FOLDER_ENTRIES.contains(&name.to_string_lossy().as_ref()) {
            return Err(RecordError::Other(format!(
                "{} holds {:?}, which is not part of a run folder; refusing to replace it (choose an empty or new --out)",
                out.display(),
                name
            )));
        }
    }
    Ok(())
}

/// Moves the completed temporary folder `tmp` to `out`, replacing a previous run folder there.
pub fn commit_dir(tmp: &Path, out: &Path) -> Result<(), RecordError> {
    if out.exists() {
        check_replaceable(out)?;
        let old = sibling(out, "old")?;
        let _ = std::fs::remove_dir_all(&old);
        std::fs::rename(out, &old).map_err(io(out))?;
        std::fs::rename(tmp, out).map_err(io(tmp))?;
        let _ = std::fs::remove_dir_all(&old);
    } else {
        if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        std::fs::rename(tmp, out).map_err(io(tmp))?;
    }
    Ok(())
}

/// Writes `record.json` into `dir`.
pub fn write_record(dir: &Path, record: &Record) -> Result<(), RecordError> {
    let path = dir.join("record.json");
    std::fs::write(&path, record.to_json()).map_err(io(&path))
}

/// Writes `timing.json` (never compared).
pub fn write_timing(dir: &Path, wall_seconds: f64, what: &str) -> Result<(), RecordError> {
    let path = dir.join("timing.json");
    let doc = serde_json::json!({ "what": what, "wall_seconds": wall_seconds, "threads": rayon::current_num_threads() });
    let mut f = File::create(&path).map_err(io(&path))?;
    writeln!(f, "{}", serde_json::to_string_pretty(&doc).expect("json")).map_err(io(&path))
}

