//! `meshbench eval --protocol NAME|all`: the pairs of an eval [`Plan`] scored under a peer
//! paper's protocol ([`metrics::protocol::preset`]): one report per protocol
//! (`protocol-<name>.md`, `protocol-<name>.json`) and, with `all`, the side-by-side
//! `protocols.md` / `protocols.json` (each method's headline figures under every protocol with
//! their rank, and where the ranking differs from the Nautilus protocol's).
//!
//! The default `--protocol nautilus` does not come here: `eval` keeps its own pipeline (Tables 2,
//! S1, S2) byte for byte. Under `all`, the `nautilus` column is the Nautilus point metrics on the
//! presets' seeded samples: the same draws as Table 2's (same pair seed and streams), so equal to
//! its per-pair CD/HD up to rounding (the presets sample the raw mesh and normalise the points,
//! Table 2 samples the normalised mesh; 2.4e-15 relative on the builtin demo).
//!
//! The pairs are scored inside a suite run ([`crate::run::run_suite`], one [`score_group`] per
//! ground truth and protocol), so the record holds every pair's figures as rows `method/protocol`
//! with columns `<protocol>.<metric>` ([`crate::metric_registry::Part::Peer`]); the reports here
//! are drawn from the rows that run kept.
//!
//! Seeds: the pair seed is `seed_for(seed, ground-truth stem)` as in `eval`, the GT stream 0 and
//! the prediction stream 1 of it ([`metrics::protocol::preset::sample_pair`]); ground truths are
//! scored in parallel and results collected in plan order, so every output is the same for any
//! thread count.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use mesh::io::LoadOptions;
use mesh::{Geometry, Mesh};
use metrics::protocol::freemesh::topology_score_file;
use metrics::protocol::preset::{metrics_of_pair, sample_pair, summarize, Aggregation, PresetSummary};
use metrics::protocol::{Metrics, PairPoints, Protocol};
use metrics::sampling::seed_for;
use serde_json::{json, Map, Value};

use crate::batch::catch;
use crate::corpus::ItemSource;
use metrics::align::Mat3;
use crate::eval::pairing::{GtGroup, Method, Plan, Unpaired};
use crate::eval::rows::load_prediction;
use metrics::pair::SCALE_RATIO_RANGE;

/// Options of a preset run.
#[derive(Clone, Debug, PartialEq)]
pub struct PresetOptions {
    /// Protocols to run (one, or every one for `--protocol all`).
    pub protocols: Vec<Protocol>,
    /// Overrides each protocol's own sample count (`--protocol-samples`).
    pub samples: Option<usize>,
    pub seed: u64,
    pub aggregation: Aggregation,
    pub load: LoadOptions,
    /// `--dump-samples DIR`: each pair's points, bounds and metrics to
    /// `DIR/<protocol>/<method>/<stem>.json` (read by `python-checks/tests/test_protocols.py`).
    pub dump: Option<PathBuf>,
}

/// One scored pair.
#[derive(Clone, Debug)]
pub struct ProtocolRow {
    pub protocol: Protocol,
    /// Index into the methods the group was scored with.
    pub method: usize,
    pub stem: String,
    pub gt_file: String,
    pub pred_file: String,
    /// The metrics, or why the pair could not be scored (the message names the file).
    pub result: Result<Metrics, String>,
    /// A token-file prediction whose decoder met invalid tokens: MeshAnythingV2's failed decode
    /// (`_fail_generate_`), scored all the same but not a success in its `success_ratio`.
    pub decode_failed: bool,
    /// Shared-frame protocols only: why the prediction does not look like it is in the ground
    /// truth's coordinates (box diagonal ratio outside [`SCALE_RATIO_RANGE`], or box centres more
    /// than half the GT's diagonal apart); the figures are then not meaningful.
    pub frame_mismatch: Option<String>,
}

/// Protocols that measure the prediction in the ground truth's frame (no own-box normalisation).
pub fn shared_frame(p: Protocol) -> bool {
    matches!(p, Protocol::MeshAnythingV2 | Protocol::MeshRcnn | Protocol::TreeMeshGpt)
}

fn frame_check(pair: &PairPoints) -> Option<String> {
    let diag = |b: &[[f64; 3]; 2]| (0..3).map(|k| (b[1][k] - b[0][k]).powi(2)).sum::<f64>().sqrt();
    let centre = |b: &[[f64; 3]; 2]| [0, 1, 2].map(|k| (b[0][k] + b[1][k]) / 2.0);
    let (dg, dp) = (diag(&pair.gt_bounds), diag(&pair.pred_bounds));
    let ratio = dp / dg;
    if !(SCALE_RATIO_RANGE.0..=SCALE_RATIO_RANGE.1).contains(&ratio) {
        return Some(format!("prediction/ground-truth box diagonal ratio {ratio:.3} outside [{}, {}]", SCALE_RATIO_RANGE.0, SCALE_RATIO_RANGE.1));
    }
    let (cg, cp) = (centre(&pair.gt_bounds), centre(&pair.pred_bounds));
    let off = (0..3).map(|k| (cp[k] - cg[k]).powi(2)).sum::<f64>().sqrt() / dg;
    (off > 0.5).then(|| format!("box centres {off:.3} ground-truth diagonals apart"))
}

fn with_file(file: &str, e: String) -> String {
    if e.contains(file) {
        e
    } else {
        format!("{file}: {e}")
    }
}

fn dump_pair(dir: &Path, protocol: Protocol, method: &str, stem: &str, seed: u64, pair: &PairPoints, m: &Metrics) -> Result<(), String> {
    let f = dir.join(protocol.name()).join(method).join(format!("{stem}.json"));
    if let Some(parent) = f.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("creating {}: {e}", parent.display()))?;
    }
    let metrics: Map<String, Value> = m.iter().map(|(k, v)| (k.clone(), json!(v))).collect();
    let doc = json!({
        "protocol": protocol.name(), "method": method, "stem": stem, "seed": seed,
        "gt_p": pair.gt_p, "gt_n": pair.gt_n, "pred_p": pair.pred_p, "pred_n": pair.pred_n,
        "gt_bounds": pair.gt_bounds, "pred_bounds": pair.pred_bounds, "metrics": metrics,
    });
    std::fs::write(&f, doc.to_string()).map_err(|e| format!("writing {}: {e}", f.display()))
}

/// Scores every pair of `group` under `protocol` (the options' sample count, else the
/// protocol's own), in pair order; `methods` are the methods the pairs index. A broken file or a
/// panic is its row's error, never the group's.
pub fn score_group(group: &GtGroup, methods: &[Method], protocol: Protocol, opts: &PresetOptions) -> Vec<ProtocolRow> {
    let samples = opts.samples.unwrap_or(protocol.samples());
    let gt_file = group.gt.source_display();
    let gt: Result<Mesh, String> = catch(|| match group.gt.load_with(&opts.load)?.geometry {
        Geometry::Mesh(m) => m.validate().map(|_| m),
        Geometry::Points(p) => Err(format!("ground truth is a point cloud ({} points); the peer protocols sample both surfaces", p.points.len())),
    })
    .map_err(|e| with_file(&gt_file, e));
    let pair_seed = seed_for(opts.seed, &group.key);
    group
        .pairs
        .iter()
        .map(|spec| {
            let method = &methods[spec.method];
            let pred_file = spec.pred.source_display();
            let mut decode_failed = false;
            let mut frame_mismatch = None;
            let result = match &gt {
                Err(e) => Err(format!("ground truth {e}")),
                Ok(gt) => catch(|| {
                    let pred = load_prediction(&spec.pred, method.tokenizer.as_deref(), &opts.load)?;
                    decode_failed = pred.invalid_tokens.is_some_and(|n| n > 0);
                    pred.mesh.validate()?;
                    let t = spec.transform.unwrap_or(Mat3::IDENTITY);
                    let pred = Mesh { positions: t.apply_all(&pred.mesh.positions), faces: pred.mesh.faces };
                    let pair = sample_pair(protocol, gt, &pred, samples, pair_seed).map_err(|e| e.to_string())?;
                    if shared_frame(protocol) {
                        frame_mismatch = frame_check(&pair);
                    }
                    let mut m = metrics_of_pair(protocol, &pair, gt, &pred).map_err(|e| e.to_string())?;
                    if protocol == Protocol::FreeMesh {
                        // TS reads the OBJ text itself (quads kept); other formats have none
                        if let ItemSource::File(p) = &spec.pred.source {
                            if method.tokenizer.is_none() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
                                m.push(("TS".into(), topology_score_file(p).map_err(|e| e.to_string())?.score));
                            }
                        }
                    }
                    if let Some(dir) = &opts.dump {
                        dump_pair(dir, protocol, &method.name, &spec.stem, pair_seed, &pair, &m)?;
                    }
                    Ok(m)
                })
                .map_err(|e| with_file(&pred_file, e)),
            };
            ProtocolRow { protocol, method: spec.method, stem: spec.stem.clone(), gt_file: gt_file.clone(), pred_file, result, decode_failed, frame_mismatch }
        })
        .collect()
}

fn describe(p: Protocol) -> &'static str {
    match p {
        Protocol::Nautilus => "each mesh on its own AABB, longest side 1.9; CD = sum of the two unsquared directed means, HD = max",
        Protocol::Bpt => "each mesh on its own AABB, longest side 1.9 (BPT metrics.py, pcu); CD = sum of the two unsquared directed means, HD = max",
        Protocol::MeshAnythingV2 => "shared frame: the GT's AABB centre, longest side 1 (±0.5), float32; CD = torch.cdist (float32 matmul path) sum of the two means; face_ratio after trimesh clean-up; success_ratio = pairs evaluated and decoded without invalid tokens / pairs",
        Protocol::MeshRcnn => "both meshes × 10/GT's longest AABB edge (all vertices), uncentred, float32; Chamfer-L2 squared (sum of means); NC, |NC| at the nearest sample; Precision/Recall/F1 in % at τ = 0.1…0.5, strict <",
        Protocol::TreeMeshGpt => "UNVERIFIED (no metric code published): shared frame, GT's AABB centre, diagonal 1; CD unsquared sum of means; NC, AbsNC as Mesh R-CNN",
        Protocol::FreeMesh => "pc_consistent: each mesh on its own AABB ±0.95, CD/HD as BPT; BER = boundary face-edges / 3F of the prediction (process and noprocess loads); TS on the prediction OBJ's own polygons (an all-triangle mesh scores 15.0; the tri→quad step depends on PyMeshLab's version and is not run)",
        Protocol::PivotMesh => "each cloud centred on its point mean, max radius 1; squared CD per pair (the set metrics MMD/COV/1-NNA/JSD are `meshbench eval-set`)",
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| if x.is_finite() { format!("{x:.6}") } else { format!("{x}") })
}

fn metric_names(summaries: &[PresetSummary]) -> Vec<String> {
    let mut names: Vec<String> = vec![];
    for m in summaries {
        for x in &m.metrics {
            if !names.contains(&x.name) {
                names.push(x.name.clone());
            }
        }
    }
    names
}

const UNVERIFIED_WHY: &str = "TreeMeshGPT publishes no metric code; the frame comes from its inference code and the metrics from the paper text (protocols.md §3).";

/// `protocol-<name>.md`: one row per method, then each method's failures (or the peer's rule).
#[allow(clippy::too_many_arguments)]
pub fn protocol_md(
    protocol: Protocol,
    summaries: &[PresetSummary],
    samples: usize,
    seed: u64,
    gt_source: &str,
    unpaired: usize,
    mismatched: &[(String, String, String)],
    command: &str,
) -> String {
    let mut s = format!("# Evaluation under the `{}` protocol\n\n", protocol.name());
    if !protocol.verified() {
        let _ = writeln!(s, "**Unverified protocol**: {UNVERIFIED_WHY}\n");
    }
    let _ = writeln!(s, "Ground truth: {gt_source}.\n");
    let _ = writeln!(s, "Frame and metrics: {}.\n", describe(protocol));
    let _ = writeln!(
        s,
        "Samples per mesh: {samples} (seeded: seed {seed}, pair seed = seed_for(seed, ground-truth stem); the peer's sampler is unseeded).\n"
    );
    if let Some(m) = summaries.first() {
        let _ = writeln!(s, "Aggregation: {}.\n", match m.aggregation {
            Aggregation::Counted => "meshbench's (means over the evaluated pairs; every failure counted and listed)".to_string(),
            Aggregation::Peer => format!("the peer's own (--peer-failures): {}", metrics::protocol::preset::peer_failure_rule(protocol)),
        });
    }
    let names = metric_names(summaries);
    let _ = writeln!(s, "| method | pairs | evaluated | failed | {} |", names.join(" | "));
    let _ = writeln!(s, "|:---|---:|---:|---:|{}", "---:|".repeat(names.len()));
    for m in summaries {
        let vals: Vec<String> = names.iter().map(|n| cell(m.metrics.iter().find(|x| &x.name == n).and_then(|x| x.mean))).collect();
        let _ = writeln!(s, "| {} | {} | {} | {} | {} |", m.method, m.n_expected, m.n_evaluated, m.n_expected - m.n_evaluated, vals.join(" | "));
    }
    s.push('\n');
    for m in summaries {
        let _ = writeln!(s, "{}: {}.", m.method, m.note);
        for (stem, e) in &m.failures {
            let _ = writeln!(s, "- failed {stem}: {e}");
        }
    }
    if !mismatched.is_empty() {
        let _ = writeln!(
            s,
            "\n**{} pair(s) not in the ground truth's frame**: this protocol measures the prediction in the GT's coordinates (no own-box normalisation), so their figures are not meaningful; export the predictions in the GT's frame, or use an own-box protocol (bpt, nautilus, freemesh):",
            mismatched.len()
        );
        for (method, stem, why) in mismatched {
            let _ = writeln!(s, "- {method} {stem}: {why}");
        }
    }
    if unpaired > 0 {
        let _ = writeln!(s, "\n{unpaired} file(s) take part in no pair (listed under `unpaired` in protocol-{}.json).", protocol.name());
    }
    let _ = writeln!(s, "\nCommand: `{command}`");
    s
}

/// The headline figures of the side-by-side table: (protocol, metric, lower is better).
pub const HEADLINES: [(Protocol, &str, bool); 13] = [
    (Protocol::Nautilus, "CD", true),
    (Protocol::Nautilus, "HD", true),
    (Protocol::Bpt, "CD", true),
    (Protocol::Bpt, "HD", true),
    (Protocol::MeshAnythingV2, "CD", true),
    (Protocol::MeshRcnn, "Chamfer-L2", true),
    (Protocol::MeshRcnn, "AbsNormalConsistency", false),
    (Protocol::MeshRcnn, "F1@0.300000", false),
    (Protocol::TreeMeshGpt, "CD", true),
    (Protocol::FreeMesh, "CD", true),
    (Protocol::FreeMesh, "BER", true),
    (Protocol::FreeMesh, "TS", false),
    (Protocol::PivotMesh, "CD_sq_pair", true),
];

/// Rank among the methods (1 = best; ties share the better rank).
pub fn ranks(vals: &[Option<f64>], lower_better: bool) -> Vec<Option<usize>> {
    vals.iter()
        .map(|v| {
            let v = (*v).filter(|x| x.is_finite())?;
            let better = vals.iter().flatten().filter(|&&o| o.is_finite() && if lower_better { o < v } else { o > v }).count();
            Some(better + 1)
        })
        .collect()
}

/// One column of the side-by-side table.
struct Column {
    protocol: Protocol,
    metric: &'static str,
    lower_better: bool,
    values: Vec<Option<f64>>,
    ranks: Vec<Option<usize>>,
    /// Some method has a failed pair under this protocol.
    partial: Vec<bool>,
}

fn columns(all: &[(Protocol, Vec<PresetSummary>)], methods: &[String]) -> Vec<Column> {
    HEADLINES
        .iter()
        .filter_map(|&(p, metric, lower_better)| {
            let sums = &all.iter().find(|(q, _)| *q == p)?.1;
            let find = |m: &String| sums.iter().find(|x| &x.method == m);
            let values: Vec<Option<f64>> =
                methods.iter().map(|m| find(m).and_then(|x| x.metrics.iter().find(|y| y.name == metric)).and_then(|y| y.mean)).collect();
            if values.iter().all(Option::is_none) {
                return None; // e.g. TS without OBJ predictions
            }
            let partial = methods.iter().map(|m| find(m).is_some_and(|x| x.n_evaluated < x.n_expected)).collect();
            Some(Column { protocol: p, metric, lower_better, ranks: ranks(&values, lower_better), values, partial })
        })
        .collect()
}

/// How one column's ranking compares with the Nautilus one.
pub struct RankingChange {
    /// `<protocol> <metric>`.
    pub column: String,
    /// `nautilus CD` or `nautilus HD`.
    pub baseline: String,
    /// Every method has the same value (e.g. FreeMesh TS = 15.0 on all-triangle meshes).
    pub all_tie: bool,
    /// `(method, rank under the baseline, rank under the column)` of the methods whose rank moved.
    pub moved: Vec<(String, Option<usize>, Option<usize>)>,
}

/// Where each column's ranking differs from the Nautilus one (HD columns against nautilus HD,
/// every other column against nautilus CD).
fn ranking_changes(cols: &[Column], methods: &[String]) -> Vec<RankingChange> {
    let base = |metric: &str| cols.iter().find(|c| c.protocol == Protocol::Nautilus && c.metric == metric);
    let mut out = vec![];
    for c in cols.iter().filter(|c| c.protocol != Protocol::Nautilus) {
        let Some(b) = base(if c.metric == "HD" { "HD" } else { "CD" }) else { continue };
        let first = c.values.iter().flatten().next();
        let all_tie = c.values.iter().all(|v| v.is_some() && v.as_ref() == first);
        let moved = if all_tie {
            vec![]
        } else {
            methods
                .iter()
                .enumerate()
                .filter(|(i, _)| c.ranks[*i] != b.ranks[*i])
                .map(|(i, m)| (m.clone(), b.ranks[i], c.ranks[i]))
                .collect()
        };
        out.push(RankingChange { column: format!("{} {}", c.protocol.name(), c.metric), baseline: format!("nautilus {}", b.metric), all_tie, moved });
    }
    out
}

fn rank_str(r: Option<usize>) -> String {
    r.map_or("—".into(), |r| r.to_string())
}

/// `protocols.md`: the same predictions under every protocol side by side.
pub fn protocols_md(all: &[(Protocol, Vec<PresetSummary>)], gt_source: &str, command: &str) -> String {
    let methods: Vec<String> = all.first().map(|(_, v)| v.iter().map(|m| m.method.clone()).collect()).unwrap_or_default();
    let mut s = String::from("# The same predictions under every protocol\n\n");
    let _ = writeln!(s, "Ground truth: {gt_source}.\n");
    s.push_str("Each cell: the method's mean under that protocol's frame, sample count and metric (rank among the methods in brackets, 1 = best; `*` = some pairs failed, mean over the evaluated ones). ");
    s.push_str("Lower is better except `AbsNormalConsistency`, `F1@0.300000` and `TS`. ");
    s.push_str("The `nautilus` columns are the Nautilus metrics on the presets' samples, which are the same seeded draws as `eval`'s Table 2 (per pair equal to its CD/HD up to rounding: the presets sample before normalising, Table 2 after).\n\n");
    if all.iter().any(|(p, _)| !p.verified()) {
        let _ = writeln!(s, "`treemeshgpt` is **unverified**: {}\n", UNVERIFIED_WHY);
    }
    if let Some((_, sums)) = all.first() {
        if sums.first().is_some_and(|m| m.aggregation == Aggregation::Peer) {
            s.push_str("Aggregation: each peer's own (--peer-failures); see protocol-<name>.md for each rule.\n\n");
        }
    }
    let cols = columns(all, &methods);
    let header: Vec<String> = cols.iter().map(|c| format!("{} {}", c.protocol.name(), c.metric)).collect();
    let _ = writeln!(s, "| method | {} |", header.join(" | "));
    let _ = writeln!(s, "|:---|{}", "---:|".repeat(cols.len()));
    for (i, m) in methods.iter().enumerate() {
        let cells: Vec<String> = cols
            .iter()
            .map(|c| format!("{}{} ({})", cell(c.values[i]), if c.partial[i] { "*" } else { "" }, c.ranks[i].map_or("—".into(), |r| r.to_string())))
            .collect();
        let _ = writeln!(s, "| {m} | {} |", cells.join(" | "));
    }
    s.push_str("\n## Where the ranking changes\n\n");
    let changes = ranking_changes(&cols, &methods);
    if methods.len() < 2 {
        s.push_str("One method: no ranking.\n");
    }
    for c in changes.iter().filter(|_| methods.len() >= 2) {
        if c.all_tie {
            let _ = writeln!(s, "- {}: every method scores the same (no ranking).", c.column);
        } else if c.moved.is_empty() {
            let _ = writeln!(s, "- {}: same ranking as {}.", c.column, c.baseline);
        } else {
            let moves: Vec<String> = c.moved.iter().map(|(m, a, b)| format!("{m} {}→{}", rank_str(*a), rank_str(*b))).collect();
            let _ = writeln!(s, "- {}: **ranking differs** from {}: {}.", c.column, c.baseline, moves.join(", "));
        }
    }
    let _ = writeln!(s, "\nCommand: `{command}`");
    s
}

fn side_by_side_json(all: &[(Protocol, Vec<PresetSummary>)]) -> Value {
    let methods: Vec<String> = all.first().map(|(_, v)| v.iter().map(|m| m.method.clone()).collect()).unwrap_or_default();
    let cols = columns(all, &methods);
    let columns: Vec<Value> = cols
        .iter()
        .map(|c| {
            json!({"protocol": c.protocol.name(), "metric": c.metric, "verified": c.protocol.verified(), "lower_is_better": c.lower_better,
                   "values": c.values, "ranks": c.ranks})
        })
        .collect();
    let changes: Vec<Value> = ranking_changes(&cols, &methods)
        .into_iter()
        .map(|c| {
            let moved: Vec<Value> = c.moved.iter().map(|(m, a, b)| json!({"method": m, "baseline_rank": a, "rank": b})).collect();
            json!({"column": c.column, "baseline": c.baseline, "all_tie": c.all_tie, "moved": moved})
        })
        .collect();
    json!({"methods": methods, "columns": columns, "ranking_changes": changes})
}

fn rows_json(plan: &Plan, rows: &[ProtocolRow]) -> Vec<Value> {
    rows.iter()
        .map(|r| {
            let (status, metrics) = match &r.result {
                Ok(m) => ("ok".to_string(), Value::Object(m.iter().map(|(k, v)| (k.clone(), json!(v))).collect())),
                Err(e) => (format!("error: {e}"), Value::Null),
            };
            let mut row = json!({"method": plan.methods[r.method].name, "stem": r.stem, "gt_file": r.gt_file, "pred_file": r.pred_file, "status": status, "metrics": metrics});
            if r.decode_failed {
                row["decode_failed"] = json!(true);
            }
            if let Some(why) = &r.frame_mismatch {
                row["frame_mismatch"] = json!(why);
            }
            row
        })
        .collect()
}

/// What a preset run needs besides the plan.
pub struct PresetRun<'a> {
    pub plan: &'a Plan,
    pub opts: &'a PresetOptions,
    /// The plan's unpaired files (paths made stable for the demo).
    pub unpaired: &'a [Unpaired],
    pub gt_source: &'a str,
    pub command: &'a str,
    /// Applied to every file name and message written (the demo's temporary folder → `perturb:`).
    pub fix: &'a (dyn Fn(&str) -> String + Sync),
}

/// Writes the reports of the scored presets into `out_dir` (and the machine summary to
/// `json_out`), prints one line per method and protocol and one error line per failed pair.
/// `scored` holds each protocol of the options with its rows method by method (plan order),
/// ground truths in plan order within a method, as a run folder reads back ([`crate::run_rows::PartRows`]).
/// Returns the number of failed pairs over all protocols.
pub fn write_reports(run: &PresetRun, scored: Vec<(Protocol, Vec<ProtocolRow>)>, out_dir: &Path, json_out: Option<&Path>) -> anyhow::Result<usize> {
    let (plan, opts) = (run.plan, run.opts);
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let unpaired = serde_json::to_value(run.unpaired)?;
    let mut all = vec![];
    let mut docs = vec![];
    let mut failed = 0;
    for (p, mut rows) in scored {
        let samples = opts.samples.unwrap_or(p.samples());
        for r in &mut rows {
            r.pred_file = (run.fix)(&r.pred_file);
            r.gt_file = (run.fix)(&r.gt_file);
            if let Err(e) = &mut r.result {
                *e = (run.fix)(e);
            }
        }
        let sums: Vec<PresetSummary> = plan
            .methods
            .iter()
            .enumerate()
            .map(|(mi, m)| {
                let mine: Vec<(String, Result<Metrics, String>)> =
                    rows.iter().filter(|r| r.method == mi).map(|r| (r.stem.clone(), r.result.clone())).collect();
                let mut sum = summarize(p, &m.name, &mine, opts.aggregation);
                if p == Protocol::MeshAnythingV2 {
                    // a failed decode stays in the CD means but is no success (eval_cond_gpt.py)
                    let failed_decodes = rows.iter().filter(|r| r.method == mi && r.result.is_ok() && r.decode_failed).count();
                    if let Some(x) = sum.metrics.iter_mut().find(|x| x.name == "success_ratio") {
                        x.mean = metrics::protocol::meshanythingv2::success_ratio(sum.n_evaluated - failed_decodes, sum.n_expected);
                    }
                    if failed_decodes > 0 {
                        sum.note.push_str(&format!("; {failed_decodes} failed decode(s) (invalid tokens) kept in the means, not counted as successes"));
                    }
                }
                sum
            })
            .collect();
        let bad: Vec<&ProtocolRow> = rows.iter().filter(|r| r.result.is_err()).collect();
        failed += bad.len();
        let md: PathBuf = out_dir.join(format!("protocol-{}.md", p.name()));
        let mismatched: Vec<(String, String, String)> = rows
            .iter()
            .filter_map(|r| r.frame_mismatch.as_ref().map(|w| (plan.methods[r.method].name.clone(), r.stem.clone(), w.clone())))
            .collect();
        if !mismatched.is_empty() {
            eprintln!(
                "warning: {}: {} pair(s) not in the ground truth's frame (listed in {}); a shared-frame protocol's figures are not meaningful for them",
                p.name(),
                mismatched.len(),
                md.display()
            );
        }
        std::fs::write(&md, protocol_md(p, &sums, samples, opts.seed, run.gt_source, run.unpaired.len(), &mismatched, run.command))
            .with_context(|| format!("writing {}", md.display()))?;
        let doc = json!({
            "protocol": p.name(), "verified": p.verified(), "samples": samples, "seed": opts.seed,
            "aggregation": opts.aggregation, "ground_truth": run.gt_source, "command": run.command,
            "methods": &sums, "rows": rows_json(plan, &rows), "unpaired": unpaired,
        });
        let js = out_dir.join(format!("protocol-{}.json", p.name()));
        std::fs::write(&js, serde_json::to_string_pretty(&doc)? + "\n").with_context(|| format!("writing {}", js.display()))?;
        for m in &sums {
            let head: Vec<String> = m.metrics.iter().take(3).map(|x| format!("{} {}", x.name, cell(x.mean))).collect();
            println!(
                "{:<14} {:<20} {}/{} evaluated  {}{}",
                p.name(),
                m.method,
                m.n_evaluated,
                m.n_expected,
                head.join("  "),
                if p.verified() { "" } else { "  (unverified)" }
            );
        }
        // Each failed pair once per protocol, naming the file and the reason.
        for r in bad {
            eprintln!("error: {} {} {}: {}", p.name(), plan.methods[r.method].name, r.stem, r.result.as_ref().unwrap_err());
        }
        docs.push(doc);
        all.push((p, sums));
    }
    let mut summary = json!({"protocols": docs, "unpaired": unpaired});
    if opts.protocols.len() > 1 {
        let f = out_dir.join("protocols.md");
        std::fs::write(&f, protocols_md(&all, run.gt_source, run.command)).with_context(|| format!("writing {}", f.display()))?;
        let side = side_by_side_json(&all);
        let f = out_dir.join("protocols.json");
        std::fs::write(&f, serde_json::to_string_pretty(&json!({"command": run.command, "ground_truth": run.gt_source, "side_by_side": side}))? + "\n")
            .with_context(|| format!("writing {}", f.display()))?;
        summary["side_by_side"] = side;
    }
    if let Some(j) = json_out {
        std::fs::write(j, serde_json::to_string_pretty(&summary)? + "\n").with_context(|| format!("writing {}", j.display()))?;
    }
    if !opts.protocols.iter().all(|p| p.verified()) {
        eprintln!("note: treemeshgpt is unverified (no published metric code); its reports say so");
    }
    println!("reports in {}", out_dir.display());
    Ok(failed)
}
