//! The metric registry: every per-mesh column and every summary figure, declared once.
//!
//! A **column** is a per-row value of a run (`rows.csv` / `rows.parquet` of `meshbench run`, and
//! the per-mesh tables of `meshbench table1` / `eval`): its name, unit, which part of a suite
//! produces it (Table 1 rows or eval pair rows) and the function that reads it off a measured row.
//! A **metric** is a summary figure of a record: its name, part, how rows aggregate into it (the
//! mean of a column over the `ok` rows, or a count of row statuses), its direction and default
//! tolerance. Record layouts, the accumulator, suite validation, `compare` directions, summaries
//! and dashboard series are derived from these lists, so adding a metric is its function (in the
//! `metrics` crate or the row it reads) + one [`ColumnDef`] and one [`MetricDef`] here — or, at
//! run time, [`register_column`] / [`register_metric`] (a plugin, or a test's dummy metric;
//! registered entries come after the builtin ones).

use std::sync::RwLock;

use serde::{Deserialize, Serialize};

use metrics::protocol::Protocol;

use crate::eval::protocols::ProtocolRow;
use crate::eval::rows::PairRow;
use crate::table1::Row as Table1Row;

/// Which way a figure improves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Lower,
    Higher,
}

impl Direction {
    /// How much worse `current` is than `baseline` (positive = worse, negative = better).
    pub fn worsening(self, baseline: f64, current: f64) -> f64 {
        match self {
            Direction::Lower => current - baseline,
            Direction::Higher => baseline - current,
        }
    }
}

/// Allowed worsening of one figure: `abs + rel · |baseline|` (the numpy `isclose` form), so a
/// tolerance of `abs = 0.002, rel = 0.01` on a local ratio of 0.5 allows a drop to 0.493.
/// A `strict` tolerance also bounds changes for the better: for deterministic figures (tokenizer
/// ratios, defect counts) an "improvement" is as suspect as a regression (a hole detector that
/// stops finding holes, a tokenizer that drops faces), so `compare` fails on either.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    pub abs: f64,
    pub rel: f64,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub strict: bool,
}

impl Tolerance {
    /// Figures are deterministic, so the default only absorbs floating-point reassociation.
    pub const DEFAULT: Tolerance = Tolerance { abs: 1e-9, rel: 1e-9, strict: false };

    /// The largest worsening from `baseline` that is not a regression.
    pub fn allowed(&self, baseline: f64) -> f64 {
        self.abs + self.rel * baseline.abs()
    }
}

/// The part of a suite whose rows carry a column or a metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// One row per mesh × tokenizer variant × protocol.
    Table1,
    /// One row per ground truth × method.
    Eval,
    /// One row per ground truth × method × peer protocol (`eval --protocol`, a suite's
    /// `peer_protocols`): columns and metrics `<protocol>.<metric>` under the peer's own names,
    /// derived from [`Protocol::metric_specs`].
    Peer,
}

/// How a column's value is read off a measured row (booleans as 0/1).
#[derive(Clone, Copy)]
pub enum Extract {
    Table1(fn(&Table1Row) -> Option<f64>),
    Eval(fn(&PairRow) -> Option<f64>),
    Peer(Protocol, PeerValue),
}

/// What a peer column reads off a [`ProtocolRow`] of its protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeerValue {
    /// The metric of that name, as the protocol computed it.
    Metric(&'static str),
    /// 1 when the pair was evaluated and decoded without invalid tokens, else 0 (every row has
    /// it: MeshAnythingV2's `success_ratio` counts failures as unsuccessful).
    Success,
}

/// A per-row numeric column.
#[derive(Clone, Copy)]
pub struct ColumnDef {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub value: Extract,
}

impl ColumnDef {
    pub fn part(&self) -> Part {
        match self.value {
            Extract::Table1(_) => Part::Table1,
            Extract::Eval(_) => Part::Eval,
            Extract::Peer(..) => Part::Peer,
        }
    }
    /// The value of a Table 1 row (`None` for an eval column).
    pub fn of_table1(&self, row: &Table1Row) -> Option<f64> {
        match self.value {
            Extract::Table1(f) => f(row),
            _ => None,
        }
    }
    /// The value of an eval pair row (`None` for a Table 1 column).
    pub fn of_pair(&self, row: &PairRow) -> Option<f64> {
        match self.value {
            Extract::Eval(f) => f(row),
            _ => None,
        }
    }
    /// The value of a peer row (`None` for another protocol's column).
    pub fn of_peer(&self, row: &ProtocolRow) -> Option<f64> {
        match self.value {
            Extract::Peer(p, _) if p != row.protocol => None,
            Extract::Peer(_, PeerValue::Metric(name)) => row.result.as_ref().ok()?.iter().find(|(k, _)| k == name).map(|x| x.1),
            Extract::Peer(_, PeerValue::Success) => Some(b(row.result.is_ok() && !row.decode_failed)),
            _ => None,
        }
    }
}

/// How a metric folds rows into one figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregation {
    /// The mean of the column over the `ok` rows that have a value (corpus order).
    Mean(&'static str),
    /// The mean of the column over every row that has a value, whatever its status.
    MeanAll(&'static str),
    /// Rows that are neither `ok` nor `rejected: …`, over all rows.
    Failed,
    /// Rows the reference code refuses (`rejected: …`).
    Rejected,
    /// `ok` rows whose `over_limit` column is 1.
    OverLimit,
}

/// A summary figure.
#[derive(Clone, Copy, Debug)]
pub struct MetricDef {
    pub name: &'static str,
    pub part: Part,
    pub aggregation: Aggregation,
    pub direction: Direction,
    pub unit: &'static str,
    /// The tolerance when a suite declares none.
    pub tolerance: Tolerance,
    pub description: &'static str,
}

fn b(x: bool) -> f64 {
    if x {
        1.0
    } else {
        0.0
    }
}

fn n(x: usize) -> f64 {
    x as f64
}

const fn t1(name: &'static str, unit: &'static str, description: &'static str, f: fn(&Table1Row) -> Option<f64>) -> ColumnDef {
    ColumnDef { name, unit, description, value: Extract::Table1(f) }
}

const fn ev(name: &'static str, unit: &'static str, description: &'static str, f: fn(&PairRow) -> Option<f64>) -> ColumnDef {
    ColumnDef { name, unit, description, value: Extract::Eval(f) }
}

/// The builtin columns, Table 1 part first, in row order.
const COLUMNS: &[ColumnDef] = &[
    t1("faces_input", "faces", "faces of the mesh as loaded", |r| r.faces_input.map(n)),
    t1("faces_encoded", "faces", "faces the scheme encoded (after its reference preprocessing)", |r| r.figures().map(|m| n(m.faces_encoded))),
    t1("tokens", "tokens", "tokens of the encoding", |r| r.figures().map(|m| n(m.tokens))),
    t1("compression_ratio", "", "tokens / (9 × faces encoded)", |r| r.figures().and_then(|m| m.compression_ratio)),
    t1("compression_ratio_input", "", "tokens / (9 × faces as loaded)", |r| r.figures().and_then(|m| m.compression_ratio_input)),
    t1("local_ratio", "", "share of repeated vertex occurrences within the locality window (token reading)", |r| {
        r.figures().and_then(|m| m.local.as_ref().map(|l| l.tok_occ))
    }),
    t1("round_trip", "0/1", "the decoder gives back the encoded faces", |r| r.figures().map(|m| b(m.round_trip))),
    t1("local_ratio_coord", "", "local ratio read off the coordinates a token stream shows", |r| r.figures().and_then(|m| m.local_ratio_coord)),
    t1("repo_ratio", "", "the compression ratio as the scheme's repository defines it (where it differs)", |r| r.figures().and_then(|m| m.repo_ratio)),
    t1("over_limit", "0/1", "over the reference loader's size limit", |r| r.figures().map(|m| b(m.over_limit))),
    t1("faces_recovered", "0/1", "a lossy decoder recovers every face", |r| r.figures().and_then(|m| m.faces_recovered.map(b))),
    t1("ptme", "bits", "FreeMesh's per-token mesh entropy × compression ratio (a column, not a gated figure)", |r| r.figures().and_then(|m| m.ptme)),
    // What the paper-style reports show besides the figures: a record's rows are all they read.
    t1("levels", "", "quantisation levels the tokenizer encoded on", |r| r.figures().map(|m| f64::from(m.levels))),
    t1("local_tok_first", "", "local-ratio variant: token reading, first occurrence only", |r| r.figures().and_then(|m| m.local.map(|l| l.tok_first))),
    t1("local_tok_uniq", "", "local-ratio variant: token reading, distinct neighbours", |r| r.figures().and_then(|m| m.local.map(|l| l.tok_uniq))),
    t1("local_vtx_occ", "", "local-ratio variant: vertex reading, every occurrence", |r| r.figures().and_then(|m| m.local.map(|l| l.vtx_occ))),
    t1("local_vtx_first", "", "local-ratio variant: vertex reading, first occurrence only", |r| r.figures().and_then(|m| m.local.map(|l| l.vtx_first))),
    t1("local_vtx_uniq", "", "local-ratio variant: vertex reading, distinct neighbours", |r| r.figures().and_then(|m| m.local.map(|l| l.vtx_uniq))),
    t1("decoded_faces", "faces", "faces the decoder gave back", |r| r.figures().map(|m| n(m.decoded_faces))),
    t1("decoded_invalid_tokens", "tokens", "tokens the decoder rejected", |r| r.figures().map(|m| n(m.decoded_invalid_tokens))),
    t1("decoded_ignored_tokens", "tokens", "tokens the decoder skipped", |r| r.figures().map(|m| n(m.decoded_ignored_tokens))),
    t1("fits_12000", "0/1", "the sequence fits a 12,000-token context", |r| r.figures().map(|m| b(m.fits[0]))),
    t1("fits_17200", "0/1", "the sequence fits a 17,200-token context", |r| r.figures().map(|m| b(m.fits[1]))),
    ev("pred_faces", "faces", "faces of the prediction", |r| r.pred_faces.map(n)),
    ev("cd", "", "Chamfer distance (the protocol's normalisation and samples)", |r| r.cd),
    ev("hd", "", "Hausdorff distance", |r| r.hd),
    ev("manifold", "0/1", "no hole, no self-intersecting face, no missing part (the paper's sense)", |r| r.manifold.map(b)),
    ev("two_manifold", "0/1", "no non-manifold edge or vertex", |r| r.two_manifold.map(b)),
    ev("has_holes", "0/1", "the prediction has a boundary loop", |r| r.has_holes.map(b)),
    ev("has_self_intersections", "0/1", "some face of the prediction intersects another", |r| r.has_self_intersections.map(b)),
    ev("missing_part", "0/1", "more than the threshold of ground-truth samples lie beyond τ", |r| r.missing_part.map(b)),
    ev("missing_fraction", "", "share of ground-truth samples beyond τ", |r| r.missing_fraction),
    ev("boundary_edges", "edges", "boundary edges of the prediction", |r| r.boundary_edges.map(n)),
    ev("self_intersecting_faces", "faces", "self-intersecting faces of the prediction", |r| r.self_intersecting_faces.map(n)),
    ev("gt_points", "points", "points in a ground-truth cloud file", |r| r.gt_points.map(n)),
    ev("gt_samples", "points", "ground-truth points CD/HD used", |r| r.gt_samples.map(n)),
    ev("invalid_tokens", "tokens", "token-file predictions: tokens the decoder rejected", |r| r.invalid_tokens.map(n)),
    ev("cd_gt_to_pred", "", "mean distance, ground-truth samples to the prediction", |r| r.cd_gt_to_pred),
    ev("cd_pred_to_gt", "", "mean distance, prediction samples to the ground truth", |r| r.cd_pred_to_gt),
    ev("hd_gt_to_pred", "", "largest distance, ground-truth samples to the prediction", |r| r.hd_gt_to_pred),
    ev("hd_pred_to_gt", "", "largest distance, prediction samples to the ground truth", |r| r.hd_pred_to_gt),
    ev("cd_std", "", "spread of CD over the repeats", |r| r.cd_std),
    ev("hd_std", "", "spread of HD over the repeats", |r| r.hd_std),
    ev("noise_cd", "", "CD of the ground truth against a fresh sample of itself", |r| r.noise_cd),
    ev("noise_hd", "", "HD of the ground truth against a fresh sample of itself", |r| r.noise_hd),
    ev("cd_best_align", "", "CD under the best signed axis permutation", |r| r.cd_best_align),
    ev("axis_mismatch", "0/1", "the best axis permutation beats the identity clearly", |r| r.axis_mismatch.map(b)),
    ev("scale_ratio", "", "prediction / ground-truth box diagonal", |r| r.scale_ratio),
    ev("scale_mismatch", "0/1", "scale_ratio outside the plausible range", |r| r.scale_mismatch.map(b)),
    ev("boundary_loops", "loops", "boundary loops of the prediction", |r| r.boundary_loops.map(n)),
    ev("non_manifold_edges", "edges", "non-manifold edges of the prediction", |r| r.non_manifold_edges.map(n)),
    ev("non_manifold_vertices", "vertices", "non-manifold vertices of the prediction", |r| r.non_manifold_vertices.map(n)),
    ev("gt_boundary_edges", "edges", "boundary edges of the ground truth", |r| r.gt_boundary_edges.map(n)),
    ev("gt_self_intersecting_faces", "faces", "self-intersecting faces of the ground truth", |r| r.gt_self_intersecting_faces.map(n)),
    ev("tau", "", "the missing-parts distance threshold τ", |r| r.tau),
];

/// How a text column's value is read off a measured row.
#[derive(Clone, Copy)]
pub enum TextExtract {
    Eval(fn(&PairRow) -> String),
    Peer(fn(&ProtocolRow) -> String),
}

/// A per-row text column: a file, a key, a setting the row was scored under (eval and peer rows;
/// a Table 1 row's text is its mesh, group and status). Empty means none.
#[derive(Clone, Copy)]
pub struct TextColumnDef {
    pub name: &'static str,
    pub description: &'static str,
    pub value: TextExtract,
}

impl TextColumnDef {
    pub fn part(&self) -> Part {
        match self.value {
            TextExtract::Eval(_) => Part::Eval,
            TextExtract::Peer(_) => Part::Peer,
        }
    }
    /// The value of an eval pair row (empty for a peer column).
    pub fn of_pair(&self, row: &PairRow) -> String {
        match self.value {
            TextExtract::Eval(f) => f(row),
            TextExtract::Peer(_) => String::new(),
        }
    }
    /// The value of a peer row (empty for an eval column).
    pub fn of_peer(&self, row: &ProtocolRow) -> String {
        match self.value {
            TextExtract::Peer(f) => f(row),
            TextExtract::Eval(_) => String::new(),
        }
    }
}

const fn et(name: &'static str, description: &'static str, f: fn(&PairRow) -> String) -> TextColumnDef {
    TextColumnDef { name, description, value: TextExtract::Eval(f) }
}

const fn pt(name: &'static str, description: &'static str, f: fn(&ProtocolRow) -> String) -> TextColumnDef {
    TextColumnDef { name, description, value: TextExtract::Peer(f) }
}

/// The text columns, per part in row order; a name both parts have is one column of a combined
/// record (the first two are the layout records had before the others were added).
pub const TEXT_COLUMNS: &[TextColumnDef] = &[
    et("gt_file", "the ground-truth file", |r| r.gt_file.clone()),
    et("pred_file", "the prediction file (relative to the run folder for generated predictions)", |r| r.pred_file.clone()),
    et("stem", "the pair's name (the ground truth's stem, or the pair list's)", |r| r.stem.clone()),
    et("gt_kind", "mesh or points", |r| r.gt_kind.clone()),
    et("seed", "the pair's sampling seed", |r| r.seed.to_string()),
    et("transform", "the pair list's transform, applied first", |r| r.transform.clone()),
    et("align", "the signed axis permutation applied", |r| r.align.clone()),
    et("align_best", "the best of the 48 signed axis permutations", |r| r.align_best.clone()),
    pt("gt_file", "the ground-truth file", |r| r.gt_file.clone()),
    pt("pred_file", "the prediction file", |r| r.pred_file.clone()),
    pt("stem", "the pair's name", |r| r.stem.clone()),
    pt("frame_mismatch", "shared-frame protocols: why the prediction does not look like it is in the ground truth's frame", |r| {
        r.frame_mismatch.clone().unwrap_or_default()
    }),
    pt("decode_failed", "token-file predictions: `1` when the decoder met invalid tokens (MeshAnythingV2's failed decode)", |r| {
        if r.decode_failed { "1".into() } else { String::new() }
    }),
];

/// The text columns of `part`, in row order.
pub fn text_columns(part: Part) -> Vec<TextColumnDef> {
    TEXT_COLUMNS.iter().filter(|c| c.part() == part).copied().collect()
}

const fn metric(name: &'static str, part: Part, aggregation: Aggregation, direction: Direction, unit: &'static str, description: &'static str) -> MetricDef {
    MetricDef { name, part, aggregation, direction, unit, tolerance: Tolerance::DEFAULT, description }
}

use Aggregation::{Failed, Mean, OverLimit, Rejected};
use Direction::{Higher, Lower};
use Aggregation::MeanAll;
use Part::{Eval, Peer, Table1};

/// The builtin metrics, per part in summary order (`failed` belongs to both parts).
const METRICS: &[MetricDef] = &[
    metric("compression_ratio", Table1, Mean("compression_ratio"), Lower, "", "mean tokens / (9 × faces encoded)"),
    metric("compression_ratio_input", Table1, Mean("compression_ratio_input"), Lower, "", "mean tokens / (9 × faces as loaded)"),
    metric("local_ratio", Table1, Mean("local_ratio"), Higher, "", "mean local ratio (token reading)"),
    metric("failed", Table1, Failed, Lower, "rows", "rows that failed"),
    metric("rejected", Table1, Rejected, Lower, "rows", "rows the reference code refuses"),
    metric("over_limit", Table1, OverLimit, Lower, "rows", "ok rows over the reference loader's size limit"),
    metric("repo_ratio", Table1, Mean("repo_ratio"), Lower, "", "mean compression ratio as the scheme's repository defines it"),
    metric("local_ratio_coord", Table1, Mean("local_ratio_coord"), Higher, "", "mean local ratio (coordinate reading)"),
    metric("face_recovery_rate", Table1, Mean("faces_recovered"), Higher, "", "share of meshes a lossy decoder recovers whole"),
    metric("cd", Eval, Mean("cd"), Lower, "", "mean Chamfer distance"),
    metric("hd", Eval, Mean("hd"), Lower, "", "mean Hausdorff distance"),
    metric("manifold_rate", Eval, Mean("manifold"), Higher, "", "share of manifold predictions (paper's sense)"),
    metric("two_manifold_rate", Eval, Mean("two_manifold"), Higher, "", "share of 2-manifold predictions"),
    metric("hole_rate", Eval, Mean("has_holes"), Lower, "", "share of predictions with holes"),
    metric("intersect_rate", Eval, Mean("has_self_intersections"), Lower, "", "share of self-intersecting predictions"),
    metric("missing_rate", Eval, Mean("missing_part"), Lower, "", "share of predictions missing a part"),
    metric("failed", Eval, Failed, Lower, "rows", "pairs that failed"),
    metric("failed", Peer, Failed, Lower, "rows", "pairs that failed"),
];

static EXTRA_COLUMNS: RwLock<Vec<ColumnDef>> = RwLock::new(Vec::new());
static EXTRA_METRICS: RwLock<Vec<MetricDef>> = RwLock::new(Vec::new());

/// The peer part's columns and metrics, derived once from the protocols' declarations: per
/// protocol (in [`Protocol::ALL`] order) each declared metric as column and mean figure
/// `<protocol>.<metric>`, then MeshAnythingV2's `success` column and `success_ratio` figure.
struct PeerDefs {
    columns: Vec<ColumnDef>,
    metrics: Vec<MetricDef>,
}

/// The column / figure name of a peer metric.
pub fn peer_name(protocol: Protocol, metric: &str) -> String {
    format!("{}.{metric}", protocol.name())
}

fn peer_defs() -> &'static PeerDefs {
    static DEFS: std::sync::OnceLock<PeerDefs> = std::sync::OnceLock::new();
    DEFS.get_or_init(|| {
        // Names are built once per process; leaking them gives the registry's `&'static str`.
        let name = |p: Protocol, m: &str| -> &'static str { Box::leak(peer_name(p, m).into_boxed_str()) };
        let (mut columns, mut metrics) = (Vec::new(), Vec::new());
        for p in Protocol::ALL {
            for spec in p.metric_specs() {
                let n = name(p, spec.name);
                columns.push(ColumnDef { name: n, unit: "", description: spec.description, value: Extract::Peer(p, PeerValue::Metric(spec.name)) });
                let direction = if spec.lower_is_better { Direction::Lower } else { Direction::Higher };
                metrics.push(MetricDef { name: n, part: Part::Peer, aggregation: Mean(n), direction, unit: "", tolerance: Tolerance::DEFAULT, description: spec.description });
            }
            if p == Protocol::MeshAnythingV2 {
                let col = name(p, "success");
                columns.push(ColumnDef { name: col, unit: "0/1", description: "evaluated and decoded without invalid tokens", value: Extract::Peer(p, PeerValue::Success) });
                metrics.push(MetricDef {
                    name: name(p, "success_ratio"),
                    part: Part::Peer,
                    aggregation: MeanAll(col),
                    direction: Direction::Higher,
                    unit: "",
                    tolerance: Tolerance::DEFAULT,
                    description: "pairs evaluated and decoded without invalid tokens / pairs",
                });
            }
        }
        PeerDefs { columns, metrics }
    })
}

/// The protocol a peer column or metric belongs to (by its `<protocol>.` prefix).
pub fn peer_protocol(name: &str) -> Option<Protocol> {
    let (p, _) = name.split_once('.')?;
    Protocol::ALL.into_iter().find(|q| q.name() == p)
}

/// Every column of `part`, builtin first, in row order.
pub fn columns(part: Part) -> Vec<ColumnDef> {
    let extra = EXTRA_COLUMNS.read().unwrap_or_else(|e| e.into_inner());
    COLUMNS.iter().chain(&peer_defs().columns).chain(extra.iter()).filter(|c| c.part() == part).copied().collect()
}

/// Every metric of `part`, builtin first, in summary order.
pub fn metrics(part: Part) -> Vec<MetricDef> {
    let extra = EXTRA_METRICS.read().unwrap_or_else(|e| e.into_inner());
    METRICS.iter().chain(&peer_defs().metrics).chain(extra.iter()).filter(|m| m.part == part).copied().collect()
}

/// The metric called `name` (a name shared by several parts, `failed`, means the same in each).
pub fn metric_def(name: &str) -> Option<MetricDef> {
    let extra = EXTRA_METRICS.read().unwrap_or_else(|e| e.into_inner());
    METRICS.iter().chain(&peer_defs().metrics).chain(extra.iter()).find(|m| m.name == name).copied()
}

/// The direction of a known metric; `None` for an unknown name.
pub fn metric_direction(name: &str) -> Option<Direction> {
    metric_def(name).map(|m| m.direction)
}

/// The per-row column a metric is the mean of (`None` for status counts and unknown names).
pub fn metric_column(name: &str) -> Option<&'static str> {
    metric_def(name).and_then(|m| match m.aggregation {
        Mean(c) | MeanAll(c) => Some(c),
        _ => None,
    })
}

/// Adds a column. Errors (and changes nothing) when the part already has a column of that name.
pub fn register_column(column: ColumnDef) -> Result<(), String> {
    let mut extra = EXTRA_COLUMNS.write().unwrap_or_else(|e| e.into_inner());
    if COLUMNS.iter().chain(&peer_defs().columns).chain(extra.iter()).any(|c| c.name == column.name && c.part() == column.part()) {
        return Err(format!("a column called {:?} is already registered", column.name));
    }
    extra.push(column);
    Ok(())
}

/// Adds a metric. Errors (and changes nothing) when the name is taken, or when it is the mean of
/// a column its part does not have.
pub fn register_metric(metric: MetricDef) -> Result<(), String> {
    if let Mean(c) | MeanAll(c) = metric.aggregation {
        if !columns(metric.part).iter().any(|col| col.name == c) {
            return Err(format!("metric {:?}: no {:?} column {c:?} (register the column first)", metric.name, metric.part));
        }
    }
    let mut extra = EXTRA_METRICS.write().unwrap_or_else(|e| e.into_inner());
    if METRICS.iter().chain(&peer_defs().metrics).chain(extra.iter()).any(|m| m.name == metric.name) {
        return Err(format!("a metric called {:?} is already registered", metric.name));
    }
    extra.push(metric);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mean_names_a_column_of_its_part_and_names_are_unique() {
        for part in [Table1, Eval, Peer] {
            let cols: Vec<&str> = columns(part).iter().map(|c| c.name).collect();
            let mut seen = std::collections::BTreeSet::new();
            for c in &cols {
                assert!(seen.insert(*c), "column {c} twice");
            }
            for m in metrics(part) {
                if let Mean(c) | MeanAll(c) = m.aggregation {
                    assert!(cols.contains(&c), "{}: no column {c}", m.name);
                }
            }
        }
        assert_eq!(metric_direction("local_ratio"), Some(Higher));
        assert_eq!(metric_direction("compression_ratio"), Some(Lower));
        assert_eq!(metric_column("hole_rate"), Some("has_holes"));
        assert_eq!(metric_column("failed"), None);
        assert!(metric_def("nope").is_none());
        assert_eq!(metric_direction("meshrcnn.F1@0.300000"), Some(Higher));
        assert_eq!(metric_direction("bpt.CD"), Some(Lower));
        assert_eq!(metric_column("meshanythingv2.success_ratio"), Some("meshanythingv2.success"));
        assert_eq!(peer_protocol("freemesh.TS"), Some(Protocol::FreeMesh));
        // Every column name of every part is distinct: a combined suite's rows hold them all.
        let all: Vec<&str> = [Table1, Eval, Peer].iter().flat_map(|p| columns(*p)).map(|c| c.name).collect();
        assert_eq!(all.iter().collect::<std::collections::BTreeSet<_>>().len(), all.len());
    }
}
