//! What `meshbench eval` writes: rows (CSV, Parquet), table2.md, tableS1.md, tableS2.md (two or
//! more methods), unpaired.csv, the `--json` summary and the plots, each with the settings that
//! produced them, the pairs flagged `axis_mismatch` / `scale_mismatch`, and — only with
//! `EvalOptions::paper_rows` (`--paper-rows nautilus`, the reproduce suites, the demo) — the
//! Nautilus paper's figures beside ours.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::metric_registry::{columns, ColumnDef, Part};
use crate::eval::intervals::Interval;
use crate::eval::pairing::Unpaired;
use metrics::align::Mat3;
use crate::eval::rows::{EvalOptions, PairRow};
use metrics::pair::{AlignMode, NormFrame};
use crate::eval::summary::{Estimate, MethodSummary, NoiseFloor, Rate};
use crate::report::{self, markdown, plot, Format, Kind, ReportError, Table, Value};

/// Paper Table 2: (method, CD, HD, user study %).
pub const PAPER_TABLE2: [(&str, f64, f64, f64); 3] =
    [("MeshAnything", 0.133, 0.293, 10.27), ("MeshAnythingV2", 0.106, 0.248, 13.17), ("Nautilus", 0.087, 0.176, 88.68)];
/// Paper Table S1 (%): (method, holes, intersecting faces, missing parts, manifold).
pub const PAPER_TABLE_S1: [(&str, f64, f64, f64, f64); 3] =
    [("MeshAnything", 45.0, 16.0, 70.4, 23.8), ("MeshAnythingV2", 40.6, 16.8, 58.4, 29.0), ("Nautilus", 4.2, 9.6, 8.0, 83.6)];
/// Paper Table S2: (variant, CD, HD).
pub const PAPER_TABLE_S2: [(&str, f64, f64); 4] =
    [("Comp. only", 0.151, 0.355), ("Rep. only", 0.100, 0.213), ("Full Tokenization", 0.092, 0.186), ("Full Version", 0.087, 0.176)];

fn key(s: &str) -> String {
    s.chars().filter(|c| c.is_ascii_alphanumeric()).collect::<String>().to_ascii_lowercase()
}

/// Index of the paper row whose name matches `method` (case and punctuation ignored).
pub fn paper_match<'a>(method: &str, names: impl Iterator<Item = &'a str>) -> Option<usize> {
    let k = key(method);
    names.into_iter().position(|n| key(n) == k)
}

/// Everything the reports need.
pub struct EvalOutput<'a> {
    pub rows: &'a [PairRow],
    pub summaries: &'a [MethodSummary],
    pub noise: &'a NoiseFloor,
    pub unpaired: &'a [Unpaired],
    pub opts: &'a EvalOptions,
    pub gt_source: &'a str,
    pub command: &'a str,
}

/// The per-pair table (rows.csv / rows.parquet), in row order.
pub fn rows_table(rows: &[PairRow]) -> Result<Table, ReportError> {
    use Kind::*;
    let mut schema: Vec<(&str, Kind)> = vec![
        ("method", Str), ("stem", Str), ("status", Str), ("gt_file", Str), ("pred_file", Str), ("gt_kind", Str), ("seed", Str),
        ("gt_points", I64), ("gt_samples", I64), ("pred_faces", I64), ("invalid_tokens", I64), ("transform", Str), ("cd", F64),
        ("hd", F64), ("cd_gt_to_pred", F64), ("cd_pred_to_gt", F64), ("hd_gt_to_pred", F64), ("hd_pred_to_gt", F64),
        ("cd_std", F64), ("hd_std", F64), ("noise_cd", F64), ("noise_hd", F64), ("align", Str), ("align_best", Str),
        ("cd_best_align", F64), ("axis_mismatch", Bool), ("scale_ratio", F64), ("scale_mismatch", Bool), ("boundary_edges", I64),
        ("boundary_loops", I64), ("non_manifold_edges", I64), ("non_manifold_vertices", I64), ("self_intersecting_faces", I64),
        ("missing_fraction", F64), ("missing_part", Bool), ("has_holes", Bool), ("has_self_intersections", Bool),
        ("manifold", Bool), ("two_manifold", Bool), ("gt_boundary_edges", I64), ("gt_self_intersecting_faces", I64), ("tau", F64),
    ];
    // Registered columns this fixed schema does not already hold (a plugin's, a test's dummy).
    let extra: Vec<ColumnDef> = columns(Part::Eval).into_iter().filter(|c| !schema.iter().any(|(n, _)| *n == c.name)).collect();
    schema.extend(extra.iter().map(|c| (c.name, F64)));
    let mut t = Table::new(&schema)?;
    for r in rows {
        t.push_row(vec![
            r.method.clone().into(), r.stem.clone().into(), r.status.clone().into(), r.gt_file.clone().into(),
            r.pred_file.clone().into(), r.gt_kind.clone().into(), r.seed.to_string().into(), r.gt_points.into(),
            r.gt_samples.into(), r.pred_faces.into(), r.invalid_tokens.into(), r.transform.clone().into(), r.cd.into(),
            r.hd.into(), r.cd_gt_to_pred.into(), r.cd_pred_to_gt.into(), r.hd_gt_to_pred.into(), r.hd_pred_to_gt.into(),
            r.cd_std.into(), r.hd_std.into(), r.noise_cd.into(), r.noise_hd.into(), r.align.clone().into(),
            r.align_best.clone().into(), r.cd_best_align.into(), r.axis_mismatch.into(), r.scale_ratio.into(),
            r.scale_mismatch.into(), r.boundary_edges.into(), r.boundary_loops.into(), r.non_manifold_edges.into(),
            r.non_manifold_vertices.into(), r.self_intersecting_faces.into(), r.missing_fraction.into(), r.missing_part.into(),
            r.has_holes.into(), r.has_self_intersections.into(), r.manifold.into(), r.two_manifold.into(),
            r.gt_boundary_edges.into(), r.gt_self_intersecting_faces.into(), r.tau.into(),
        ]
        .into_iter()
        .chain(extra.iter().map(|c| Value::from(c.of_pair(r))))
        .collect())?;
    }
    Ok(t)
}

fn f3(x: Option<f64>) -> String {
    x.map_or("—".into(), |v| format!("{v:.4}"))
}
fn est(e: &Estimate) -> String {
    match (e.mean, e.ci) {
        (Some(m), Some(Interval { lo, hi })) => format!("{m:.4} [{lo:.4}, {hi:.4}]"),
        (Some(m), None) => format!("{m:.4}"),
        _ => "—".into(),
    }
}
fn pct(r: &Rate) -> String {
    match (r.rate, r.ci) {
        (Some(p), Some(Interval { lo, hi })) => format!("{:.1} % [{:.1}, {:.1}] ({}/{})", 100.0 * p, 100.0 * lo, 100.0 * hi, r.k, r.n),
        _ => "—".into(),
    }
}

fn str_table(headers: &[&str], rows: Vec<Vec<String>>) -> String {
    let schema: Vec<(&str, Kind)> = headers.iter().map(|h| (*h, Kind::Str)).collect();
    let mut t = Table::new(&schema).expect("static unique headers");
    for r in rows {
        t.push_row(r.into_iter().map(Value::from).collect()).expect("row length matches headers");
    }
    markdown::render(&t)
}

fn settings(out: &EvalOutput) -> String {
    let (o, seed) = (&out.opts.pair, out.opts.seed);
    let frame = match o.norm_frame {
        NormFrame::Each => "each mesh on its own AABB",
        NormFrame::Gt => "both on the ground truth's AABB",
    };
    let align = match o.align {
        AlignMode::None => "none (best of 48 signed axis permutations recorded only)",
        AlignMode::Search => "search (best of 48 signed axis permutations applied)",
    };
    format!(
        "Command: `{}`\n\nGround truth: {} · samples per prediction {} · ground-truth samples {} · seed {} · repeats {} · \
         normalisation {:?} ({frame}) · alignment {align} · weld {} · SI mode {:?} · missing-parts τ = {} × normalised side, \
         threshold {} · bootstrap 95 % intervals (2,000 resamples, fixed seed) · Wilson 95 % intervals for rates.\n",
        out.command,
        out.gt_source,
        o.samples,
        o.gt_samples.describe(o.samples),
        seed,
        o.repeats,
        o.normalization,
        o.weld,
        o.si_mode,
        o.missing.tau_fraction,
        o.missing.threshold
    )
}

/// The flag counts per method, for the notes under the tables (empty when nothing is flagged).
fn flag_notes(out: &EvalOutput) -> String {
    let mut s = String::new();
    for (flag, pick, what) in [
        (
            "axis_mismatch",
            (|r: &PairRow| r.axis_mismatch) as fn(&PairRow) -> Option<bool>,
            "a signed axis permutation (align_best) scores a clearly lower CD than the file's axes; rerun with `--align search` or give the pair list a `transform`",
        ),
        ("scale_mismatch", |r| r.scale_mismatch, "the box diagonals differ by more than a factor 2 (scale_ratio); check the units or use `--norm-frame each`"),
    ] {
        for m in out.summaries {
            let n = out.rows.iter().filter(|r| r.method == m.name && pick(r) == Some(true)).count();
            if n > 0 {
                let _ = writeln!(s, "* **{flag}**: {n} of {} pairs of {} — {what}.", m.ok, m.name);
            }
        }
    }
    if s.is_empty() { s } else { format!("\n## Notes\n\n{s}") }
}

/// table2.md: CD, HD per method with intervals, the noise floor, the user study and the paper.
pub fn table2_md(out: &EvalOutput) -> String {
    let mut s = String::from("# Table 2 — Chamfer and Hausdorff distance per method\n\n");
    s.push_str(&settings(out));
    s.push('\n');
    let has_us = out.summaries.iter().any(|m| m.user_study.is_some());
    let paper = out.opts.paper_rows;
    let mut headers = vec!["method", "pairs", "evaluated", "failed", "C.Dist. ↓ mean [95% CI]", "H.Dist. ↓ mean [95% CI]"];
    if paper {
        headers.extend(["paper C.Dist.", "paper H.Dist."]);
    }
    if has_us {
        headers.push("user study ↑ [95% CI]");
    }
    let mut rows: Vec<Vec<String>> = out
        .summaries
        .iter()
        .map(|m| {
            let p = paper_match(&m.name, PAPER_TABLE2.iter().map(|r| r.0)).map(|i| PAPER_TABLE2[i]);
            let mut r = vec![m.name.clone(), m.pairs.to_string(), m.ok.to_string(), m.failed.to_string(), est(&m.cd), est(&m.hd)];
            if paper {
                r.extend([f3(p.map(|p| p.1)), f3(p.map(|p| p.2))]);
            }
            if has_us {
                r.push(m.user_study.as_ref().map_or("—".into(), pct));
            }
            r
        })
        .collect();
    let mut nf = vec!["noise floor (GT vs resampled GT)".into(), out.noise.cd.n.to_string(), out.noise.cd.n.to_string(), "0".into(), est(&out.noise.cd), est(&out.noise.hd)];
    if paper {
        nf.extend(["—".into(), "—".into()]);
    }
    if has_us {
        nf.push("—".into());
    }
    rows.push(nf);
    s.push_str(&str_table(&headers, rows));
    s.push_str(
        "\nCD = mean_a min_b ‖a−b‖ + mean_b min_a ‖b−a‖ (unsquared, sum of the two directed means); HD = max of the two directed maxima. \
         The noise floor is what a perfect prediction scores under this protocol: differences below it are sampling noise. \
         Directed terms per pair are in rows.csv (cd_gt_to_pred: ground truth → prediction, high when parts are missing; \
         cd_pred_to_gt: prediction → ground truth, high for extra geometry).\n",
    );
    s.push_str(&flag_notes(out));
    if paper {
        s.push_str("\n## Paper (Nautilus, Table 2, 500 test samples)\n\n");
        s.push_str(&str_table(
            &["method", "C.Dist. ↓", "H.Dist. ↓", "User study ↑"],
            PAPER_TABLE2.iter().map(|r| vec![r.0.into(), format!("{:.3}", r.1), format!("{:.3}", r.2), format!("{:.2} %", r.3)]).collect(),
        ));
    }
    s
}

/// tableS1.md: defect rates with Wilson intervals, paper beside, τ and threshold printed.
pub fn table_s1_md(out: &EvalOutput) -> String {
    let mut s = String::from("# Table S1 — topological quality per method\n\n");
    s.push_str(&settings(out));
    s.push_str(
        "\n*Surf. holes*: any boundary edge. *Inters. faces*: any self-intersecting face (SI mode above). *Miss. parts*: \
         proxy — more than `threshold` of the ground-truth samples lie farther than τ from the prediction's surface (the \
         paper judged this by eye). **manifold** is the paper's sense: none of these three defects. **two_manifold** is the \
         topological sense (no edge with more than two faces, no pinched vertex; holes and intersections allowed), not a \
         paper column.\n\n",
    );
    let with_paper = out.opts.paper_rows;
    let rows = out
        .summaries
        .iter()
        .map(|m| {
            let mut r = vec![m.name.clone(), m.ok.to_string(), pct(&m.holes), pct(&m.intersect), pct(&m.missing), pct(&m.manifold), pct(&m.two_manifold)];
            if with_paper {
                let p = paper_match(&m.name, PAPER_TABLE_S1.iter().map(|r| r.0)).map(|i| PAPER_TABLE_S1[i]);
                r.push(p.map_or("—".into(), |p| format!("{} / {} / {} / {}", p.1, p.2, p.3, p.4)));
            }
            r
        })
        .collect();
    let mut headers = vec!["method", "evaluated", "Surf. Holes ↓", "Inters. Faces ↓", "Miss. Parts ↓ (proxy)", "Manifold ↑ (paper)", "two_manifold (topological)"];
    if with_paper {
        headers.push("paper holes/inters./miss./manifold %");
    }
    s.push_str(&str_table(&headers, rows));
    s.push_str(&flag_notes(out));
    if with_paper {
        s.push_str("\n## Paper (Nautilus, Table S1, same 500 outputs)\n\n");
        s.push_str(&str_table(
            &["method", "Surf. Holes ↓", "Inters. Faces ↓", "Miss. Parts ↓", "Manifold ↑"],
            PAPER_TABLE_S1.iter().map(|r| vec![r.0.into(), format!("{} %", r.1), format!("{} %", r.2), format!("{} %", r.3), format!("{} %", r.4)]).collect(),
        ));
    }
    s
}

/// tableS2.md: the ablation layout (metrics as rows, one column per method).
pub fn table_s2_md(out: &EvalOutput) -> String {
    let mut s = String::from("# Table S2 layout — one column per --pred\n\n");
    s.push_str(&settings(out));
    s.push('\n');
    let mut headers: Vec<&str> = vec![""];
    headers.extend(out.summaries.iter().map(|m| m.name.as_str()));
    headers.push("noise floor");
    let mut cd = vec!["C.Dist. ↓".to_string()];
    let mut hd = vec!["H.Dist. ↓".to_string()];
    for m in out.summaries {
        cd.push(est(&m.cd));
        hd.push(est(&m.hd));
    }
    cd.push(est(&out.noise.cd));
    hd.push(est(&out.noise.hd));
    s.push_str(&str_table(&headers, vec![cd, hd]));
    if !out.opts.paper_rows {
        return s;
    }
    s.push_str("\n## Paper (Nautilus, Table S2)\n\n");
    let mut ph: Vec<&str> = vec![""];
    ph.extend(PAPER_TABLE_S2.iter().map(|r| r.0));
    let mut pc = vec!["C.Dist. ↓".to_string()];
    let mut phd = vec!["H.Dist. ↓".to_string()];
    for r in PAPER_TABLE_S2 {
        pc.push(format!("{:.3}", r.1));
        phd.push(format!("{:.3}", r.2));
    }
    s.push_str(&str_table(&ph, vec![pc, phd]));
    s
}

#[derive(Serialize)]
struct JsonMethod<'a> {
    name: &'a str,
    pairs: usize,
    failed: usize,
    cd_mean: Option<f64>,
    hd_mean: Option<f64>,
    holes_rate: Option<f64>,
    intersect_rate: Option<f64>,
    missing_rate: Option<f64>,
    manifold_rate: Option<f64>,
    two_manifold_rate: Option<f64>,
    cd_ci: Option<Interval>,
    hd_ci: Option<Interval>,
    invalid_tokens: Option<usize>,
    user_study_rate: Option<f64>,
}
#[derive(Serialize)]
struct JsonNoise {
    cd: Option<f64>,
    hd: Option<f64>,
}
#[derive(Serialize)]
struct JsonRow<'a> {
    method: &'a str,
    stem: &'a str,
    status: &'a str,
    cd: Option<f64>,
    hd: Option<f64>,
    boundary_edges: Option<usize>,
    self_intersecting_faces: Option<usize>,
    missing_part: Option<bool>,
    manifold: Option<bool>,
    two_manifold: Option<bool>,
    invalid_tokens: Option<usize>,
    gt_samples: Option<usize>,
    /// The applied signed permutation's name and matrix (row-major); `null` on error rows.
    align: Option<&'a str>,
    align_matrix: Option<[f64; 9]>,
    align_best: Option<&'a str>,
    cd_best_align: Option<f64>,
    axis_mismatch: Option<bool>,
    scale_ratio: Option<f64>,
    scale_mismatch: Option<bool>,
}
#[derive(Serialize)]
struct JsonDoc<'a> {
    methods: Vec<JsonMethod<'a>>,
    noise_floor: JsonNoise,
    rows: Vec<JsonRow<'a>>,
    unpaired: &'a [Unpaired],
    tau_fraction: f64,
    missing_threshold: f64,
    weld: &'static str,
    norm_frame: &'static str,
    align: &'static str,
}

/// The `--json` document (keys documented on the command).
pub fn json_doc(out: &EvalOutput) -> String {
    let doc = JsonDoc {
        methods: out
            .summaries
            .iter()
            .map(|m| JsonMethod {
                name: &m.name,
                pairs: m.pairs,
                failed: m.failed,
                cd_mean: m.cd.mean,
                hd_mean: m.hd.mean,
                holes_rate: m.holes.rate,
                intersect_rate: m.intersect.rate,
                missing_rate: m.missing.rate,
                manifold_rate: m.manifold.rate,
                two_manifold_rate: m.two_manifold.rate,
                cd_ci: m.cd.ci,
                hd_ci: m.hd.ci,
                invalid_tokens: m.invalid_tokens,
                user_study_rate: m.user_study.and_then(|u| u.rate),
            })
            .collect(),
        noise_floor: JsonNoise { cd: out.noise.cd.mean, hd: out.noise.hd.mean },
        rows: out
            .rows
            .iter()
            .map(|r| JsonRow {
                method: &r.method,
                stem: &r.stem,
                status: &r.status,
                cd: r.cd,
                hd: r.hd,
                boundary_edges: r.boundary_edges,
                self_intersecting_faces: r.self_intersecting_faces,
                missing_part: r.missing_part,
                manifold: r.manifold,
                two_manifold: r.two_manifold,
                invalid_tokens: r.invalid_tokens,
                gt_samples: r.gt_samples,
                align: (!r.align.is_empty()).then_some(r.align.as_str()),
                align_matrix: Mat3::parse(&r.align).ok().filter(|_| !r.align.is_empty()).map(|m| m.entries()),
                align_best: (!r.align_best.is_empty()).then_some(r.align_best.as_str()),
                cd_best_align: r.cd_best_align,
                axis_mismatch: r.axis_mismatch,
                scale_ratio: r.scale_ratio,
                scale_mismatch: r.scale_mismatch,
            })
            .collect(),
        unpaired: out.unpaired,
        tau_fraction: out.opts.pair.missing.tau_fraction,
        missing_threshold: out.opts.pair.missing.threshold,
        weld: out.opts.pair.weld.name(),
        norm_frame: out.opts.pair.norm_frame.name(),
        align: out.opts.pair.align.name(),
    };
    serde_json::to_string_pretty(&doc).expect("plain data serialises") + "\n"
}

fn file_safe(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '-' { c } else { '_' }).collect()
}

/// Writes every report file into `dir`; returns the paths written.
pub fn write_all(out: &EvalOutput, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = report::write_table(&rows_table(out.rows)?, dir, "rows", &[Format::Csv, Format::Parquet])?;
    let mut unp = Table::new(&[("side", Kind::Str), ("file", Kind::Str), ("reason", Kind::Str)])?;
    for u in out.unpaired {
        unp.push_row(vec![u.side.clone().into(), u.file.clone().into(), u.reason.clone().into()])?;
    }
    written.extend(report::write_table(&unp, dir, "unpaired", &[Format::Csv])?);
    let mut docs = vec![("table2.md", table2_md(out)), ("tableS1.md", table_s1_md(out))];
    if out.summaries.len() >= 2 {
        docs.push(("tableS2.md", table_s2_md(out)));
    }
    for (name, text) in docs {
        let p = dir.join(name);
        let mut text = text;
        if !out.unpaired.is_empty() {
            let _ = write!(text, "\n{} unpaired file(s) — listed in unpaired.csv.\n", out.unpaired.len());
        }
        std::fs::write(&p, text).map_err(|source| ReportError::Io { path: p.clone(), source })?;
        written.push(p);
    }
    let plots = dir.join("plots");
    let mut charts: Vec<(PathBuf, plot::PlotSpec, plot::Chart)> = Vec::new();
    for m in out.summaries {
        let mine: Vec<&PairRow> = out.rows.iter().filter(|r| r.method == m.name && r.is_ok()).collect();
        for (metric, vals) in [("cd", mine.iter().filter_map(|r| r.cd).collect::<Vec<_>>()), ("hd", mine.iter().filter_map(|r| r.hd).collect())] {
            let p = plots.join(format!("{metric}_{}.png", file_safe(&m.name)));
            let title = format!("{} distribution — {} ({} pairs)", metric.to_uppercase(), m.name, vals.len());
            charts.push((p, plot::PlotSpec::new(&title, &metric.to_uppercase(), "pairs"), plot::Chart::Histogram { values: vals, bins: 20 }));
        }
    }
    let series: Vec<plot::Series> = out
        .summaries
        .iter()
        .map(|m| plot::Series {
            name: m.name.clone(),
            points: out.rows.iter().filter(|r| r.method == m.name).filter_map(|r| Some((r.cd?, r.hd?))).collect(),
        })
        .collect();
    charts.push((plots.join("cd_vs_hd.png"), plot::PlotSpec::new("CD vs HD per pair", "CD", "HD"), plot::Chart::Scatter(series)));
    for (label, pick) in [
        ("holes", (|m: &MethodSummary| m.holes) as fn(&MethodSummary) -> Rate),
        ("intersecting_faces", |m| m.intersect),
        ("missing_parts", |m| m.missing),
        ("manifold", |m| m.manifold),
    ] {
        let bars: Vec<(String, f64)> = out.summaries.iter().map(|m| (m.name.clone(), 100.0 * pick(m).rate.unwrap_or(f64::NAN))).collect();
        let p = plots.join(format!("rate_{label}.png"));
        charts.push((p, plot::PlotSpec::new(&format!("{label} rate per method (%)"), "method", "%"), plot::Chart::Bar(bars)));
    }
    plot::save_all(&charts)?;
    written.extend(charts.into_iter().map(|(p, _, _)| p));
    Ok(written)
}
