//! The regression dashboard: ONE self-contained HTML page (no JavaScript, no network, no external
//! file) over a list of run folders.
//!
//! Runs are grouped by suite, in the order given; within a suite the first run is the baseline
//! and the last the current run. Per suite the page shows the runs, the figure table (current
//! value, and baseline → current with the compare verdict when there are two or more runs), per
//! metric an inline SVG of its history over the runs and one of baseline vs current per group
//! (tokenizer × protocol or method), the meshes that changed most, and — for eval runs — PNG
//! thumbnails (data: URIs, drawn by the `render` crate) of the worst and the median pair of each
//! method by Chamfer distance, ground truth beside prediction, defects highlighted.
//!
//! Over a history ([`crate::history`], `dashboard --history DIR`) the page is the same per suite,
//! with the entries in date order, but "baseline" is the previous entry: each figure is drawn as a
//! series across revisions where every point links to its record and the points at which
//! `compare` (previous → this entry) would have failed are marked, and the meshes that changed
//! most between the last two entries are listed and drawn.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mesh::{Geometry, Mesh};
use plotters::prelude::*;

use crate::compare::{compare_records, mesh_changes, MeshChange, Verdict};
use crate::history::{relative_link, Entry};
use crate::record::{read_rows, Layout, MeshRow, Record, RecordError};
use crate::report::plot::{render_svg, Chart, PlotSpec, Series, FAMILY};
use crate::suite::Direction;

/// What to put on the page.
#[derive(Clone, Debug)]
pub struct DashboardOptions {
    /// Meshes listed per metric in "changed most".
    pub top: usize,
    /// Draw eval thumbnails.
    pub thumbnails: bool,
    /// Pixels per thumbnail view.
    pub thumb_size: u32,
}

impl Default for DashboardOptions {
    fn default() -> Self {
        DashboardOptions { top: 5, thumbnails: true, thumb_size: 160 }
    }
}

/// Where a history entry sits: its date, revision and the link to its record from the page.
#[derive(Clone, Debug)]
pub struct Point {
    pub date: String,
    pub revision: String,
    /// `record.json` relative to the page's folder.
    pub href: String,
}

/// Writes `out/index.html` for the run folders `runs`; returns its path.
pub fn write_dashboard(runs: &[PathBuf], out: &Path, opts: &DashboardOptions) -> Result<PathBuf, RecordError> {
    let loaded: Vec<(PathBuf, Record)> = runs.iter().map(|d| Record::read_verified(d).map(|r| (d.clone(), r))).collect::<Result<_, _>>()?;
    let html = render_page(&loaded, opts)?;
    write_page(out, &html)
}

/// Writes `out/index.html` for the entries of a history (see [`crate::history::list`]).
pub fn write_history_dashboard(entries: &[Entry], out: &Path, opts: &DashboardOptions) -> Result<PathBuf, RecordError> {
    std::fs::create_dir_all(out).map_err(|source| RecordError::Io { path: out.to_path_buf(), source })?;
    let loaded: Vec<(PathBuf, Record)> = entries.iter().map(|e| Record::read_verified(&e.dir).map(|r| (e.dir.clone(), r))).collect::<Result<_, _>>()?;
    let points: Vec<Point> = entries
        .iter()
        .map(|e| Point { date: e.info.date.clone(), revision: e.info.revision.clone(), href: relative_link(out, &e.dir.join("record.json")) })
        .collect();
    let html = render_pages(&loaded, Some(&points), opts)?;
    write_page(out, &html)
}

fn write_page(out: &Path, html: &str) -> Result<PathBuf, RecordError> {
    std::fs::create_dir_all(out).map_err(|source| RecordError::Io { path: out.to_path_buf(), source })?;
    let path = out.join("index.html");
    std::fs::write(&path, html).map_err(|source| RecordError::Io { path: path.clone(), source })?;
    Ok(path)
}

/// HTML-escapes text.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn fmt_value(metric: &str, v: Option<f64>) -> String {
    match v {
        None => "—".into(),
        Some(v) if metric == "failed" => format!("{v:.0}"),
        Some(v) => format!("{v:.4}"),
    }
}

const STYLE: &str = "body{font-family:sans-serif;margin:24px;color:#222;max-width:1300px}\
table{border-collapse:collapse;margin:8px 0 16px}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px}\
th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums}\
.regressed{background:#f8d0d0}.improved{background:#d4f0d4}.within{background:#f7f7e0}\
h2{border-bottom:2px solid #446;margin-top:40px}figure{display:inline-block;margin:6px;vertical-align:top}\
figcaption{font-size:12px;color:#555;max-width:700px}.thumb img{border:1px solid #bbb}";

/// The whole page as a string (see the module docs).
pub fn render_page(runs: &[(PathBuf, Record)], opts: &DashboardOptions) -> Result<String, RecordError> {
    render_pages(runs, None, opts)
}

/// The page over plain runs (`points` = `None`) or over history entries (one point per run).
fn render_pages(runs: &[(PathBuf, Record)], points: Option<&[Point]>, opts: &DashboardOptions) -> Result<String, RecordError> {
    type Run<'a> = (&'a (PathBuf, Record), Option<&'a Point>);
    let mut suites: Vec<(String, Vec<Run>)> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let p = points.map(|p| &p[i]);
        match suites.iter_mut().find(|(n, _)| *n == r.1.suite.name) {
            Some((_, v)) => v.push((r, p)),
            None => suites.push((r.1.suite.name.clone(), vec![(r, p)])),
        }
    }
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>meshbench dashboard</title>");
    let _ = writeln!(h, "<style>{STYLE}</style></head><body>\n<h1>meshbench dashboard</h1>");
    if points.is_some() {
        let _ = write!(h, "<p>History: {} entr(ies) of {} suite(s), oldest first. Per suite the last entry is the current run and the one before it the baseline; red points are where <code>compare</code> (previous entry → that entry) would have failed.</p>\n<ul>", runs.len(), suites.len());
    } else {
        let _ = write!(h, "<p>{} run(s) of {} suite(s). Per suite the first run given is the baseline, the last the current run.</p>\n<ul>", runs.len(), suites.len());
    }
    for (name, rs) in &suites {
        let _ = write!(h, "<li><a href=\"#suite-{0}\">{0}</a> ({1} run(s))</li>", esc(name), rs.len());
    }
    h.push_str("</ul>\n");
    for (name, rs) in &suites {
        let runs: Vec<&(PathBuf, Record)> = rs.iter().map(|r| r.0).collect();
        let pts: Option<Vec<&Point>> = rs.iter().map(|r| r.1).collect();
        suite_section(&mut h, name, &runs, pts.as_deref(), opts)?;
    }
    h.push_str("</body></html>\n");
    Ok(h)
}

fn suite_section(h: &mut String, name: &str, rs: &[&(PathBuf, Record)], points: Option<&[&Point]>, opts: &DashboardOptions) -> Result<(), RecordError> {
    // Over a history the baseline is the entry before the current one; over runs, the first run.
    let b = if points.is_some() && rs.len() > 1 { rs.len() - 2 } else { 0 };
    let (base_dir, base) = (&rs[b].0, &rs[b].1);
    let (cur_dir, cur) = (&rs[rs.len() - 1].0, &rs[rs.len() - 1].1);
    let _ = writeln!(h, "<h2 id=\"suite-{0}\">Suite {0} ({1})</h2>", esc(name), esc(&cur.suite.kind));
    h.push_str("<table><tr><th>#</th><th>run</th><th>revision</th><th>corpus</th><th>meshes</th><th>corpus sha256</th><th>shard</th></tr>\n");
    for (i, (dir, r)) in rs.iter().map(|x| (&x.0, &x.1)).enumerate() {
        let run_cell = match points {
            Some(p) => format!("<a href=\"{}\">{}</a>", esc(&p[i].href), esc(&p[i].date)),
            None => esc(&dir.display().to_string()),
        };
        let _ = writeln!(
            h,
            "<tr><td class=\"n\">{}</td><td>{}</td><td><code>{}</code></td><td>{}</td><td class=\"n\">{} / {}</td><td><code>{}…</code></td><td>{}</td></tr>",
            i + 1,
            run_cell,
            esc(&r.git_revision.chars().take(12).collect::<String>()),
            esc(&r.corpus.name),
            r.meshes_run,
            r.corpus.meshes,
            esc(&r.corpus.content_sha256.chars().take(12).collect::<String>()),
            esc(r.shard.as_deref().unwrap_or("—"))
        );
    }
    h.push_str("</table>\n");

    let mut metrics: Vec<String> = Vec::new();
    for f in &cur.figures {
        if !metrics.contains(&f.metric) {
            metrics.push(f.metric.clone());
        }
    }
    let deltas = compare_records(base, cur, false);
    let verdict_of = |name: &str| deltas.iter().find(|d| d.name == name).map(|d| d.verdict);
    let several = rs.len() > 1;
    let _ = write!(
        h,
        "<h3>Figures{}</h3>\n<table><tr><th>group</th>",
        if several { format!(" — baseline (run {}) → current (run {})", b + 1, rs.len()) } else { String::new() }
    );
    for m in &metrics {
        let better = match crate::metric_registry::metric_direction(m) {
            Some(Direction::Higher) => "↑",
            _ => "↓",
        };
        let _ = write!(h, "<th>{} {better}</th>", esc(m));
    }
    h.push_str("</tr>\n");
    for g in &cur.groups {
        let _ = write!(h, "<tr><td>{}</td>", esc(g));
        for m in &metrics {
            let fname = format!("{g}/{m}");
            if cur.figure(&fname).is_none() && base.figure(&fname).is_none() {
                h.push_str("<td></td>");
                continue;
            }
            let c = cur.figure(&fname).and_then(|f| f.value);
            if several {
                let b = base.figure(&fname).and_then(|f| f.value);
                let class = match verdict_of(&fname) {
                    Some(Verdict::Regressed) | Some(Verdict::Changed) => "regressed",
                    Some(Verdict::Improved) => "improved",
                    Some(Verdict::Within) => "within",
                    _ => "",
                };
                let _ = write!(h, "<td class=\"n {class}\">{} → {}</td>", fmt_value(m, b), fmt_value(m, c));
            } else {
                let _ = write!(h, "<td class=\"n\">{}</td>", fmt_value(m, c));
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    if several {
        let n = deltas.iter().filter(|d| d.verdict.fails()).count();
        let _ = writeln!(h, "<p><b>{}</b>: {n} figure(s) regressed beyond their tolerance (red); green = improved beyond it; yellow = changed within it.</p>", if n > 0 { "REGRESSION" } else { "OK" });
    }

    // Over a history: which figures compare would have failed at each entry (vs the one before).
    let failed_at: Vec<Vec<String>> = match points {
        Some(_) => (0..rs.len())
            .map(|i| {
                if i == 0 {
                    return Vec::new();
                }
                compare_records(&rs[i - 1].1, &rs[i].1, false).into_iter().filter(|d| d.verdict.fails()).map(|d| d.name).collect()
            })
            .collect(),
        None => Vec::new(),
    };
    h.push_str("<h3>Per metric</h3>\n");
    for m in &metrics {
        if let (Some(points), true) = (points, several) {
            let svg = history_svg(m, &cur.groups, rs, points, &failed_at);
            let marks: usize = failed_at.iter().map(|f| f.iter().filter(|n| n.ends_with(&format!("/{m}"))).count()).sum();
            let _ = writeln!(h, "<figure>{svg}<figcaption>{} per group across {} revisions; {marks} point(s) where compare would have failed (red); each point links to its record.</figcaption></figure>", esc(m), rs.len());
        } else if several {
            let series: Vec<Series> = cur
                .groups
                .iter()
                .map(|g| Series {
                    name: g.clone(),
                    points: rs
                        .iter()
                        .enumerate()
                        .filter_map(|(i, r)| r.1.figure(&format!("{g}/{m}")).and_then(|f| f.value).map(|v| ((i + 1) as f64, v)))
                        .collect(),
                })
                .filter(|s| !s.points.is_empty())
                .collect();
            if !series.is_empty() {
                let mut spec = PlotSpec::new(&format!("{m}: history over {} runs", rs.len()), "run", m);
                spec.width = 640;
                spec.height = 400;
                let svg = render_svg(&spec, &Chart::Line(series)).map_err(RecordError::Other)?;
                let _ = writeln!(h, "<figure>{svg}<figcaption>{} per group, run 1 = baseline.</figcaption></figure>", esc(m));
            }
        }
        // Only the groups that report this metric (a combined suite has table1 and eval groups).
        let with: Vec<String> = cur.groups.iter().filter(|g| cur.figure(&format!("{g}/{m}")).is_some()).cloned().collect();
        let values = |r: &Record| with.iter().map(|g| r.figure(&format!("{g}/{m}")).and_then(|f| f.value)).collect::<Vec<_>>();
        let bv = values(base);
        let svg = bars_svg(
            &format!("{m}: {}", if several { "baseline vs current" } else { "current" }),
            &with,
            several.then_some(bv.as_slice()),
            &values(cur),
        )
        .map_err(RecordError::Other)?;
        let _ = writeln!(h, "<figure>{svg}<figcaption>{} per group{}.</figcaption></figure>", esc(m), if several { ": grey = baseline, blue = current" } else { "" });
    }

    if several {
        let changes = mesh_changes(base_dir, base, cur_dir, cur, opts.top)?;
        let _ = writeln!(h, "<h3>Meshes that changed most (top {} per metric)</h3>", opts.top);
        if changes.is_empty() {
            h.push_str("<p>No per-mesh figure changed.</p>\n");
        } else {
            h.push_str("<table><tr><th>metric</th><th>group</th><th>mesh</th><th>baseline</th><th>current</th><th>delta</th></tr>\n");
            for c in &changes {
                let class = match c.worsening {
                    Some(w) if w > 0.0 => "regressed",
                    Some(w) if w < 0.0 => "improved",
                    _ => "",
                };
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n {class}\">{}</td></tr>",
                    esc(&c.metric),
                    esc(&c.group),
                    esc(&c.mesh),
                    esc(&c.baseline),
                    esc(&c.current),
                    c.delta.map_or_else(|| "—".into(), |d| format!("{d:+.6}"))
                );
            }
            h.push_str("</table>\n");
        }
    }

    if opts.thumbnails && cur.suite.kind.contains("eval") {
        thumbnails(h, cur_dir, cur, opts)?;
    }
    if opts.thumbnails && points.is_some() && several {
        changed_thumbnails(h, cur_dir, cur, &mesh_changes(base_dir, base, cur_dir, cur, opts.top)?, opts)?;
    }
    Ok(())
}

const SERIES_COLOURS: [&str; 8] = ["#3c64c8", "#2a9d8f", "#e9a23b", "#8e44ad", "#6b8e23", "#c0392b", "#5d6d7e", "#d35400"];

/// One metric's figures as series across history entries: a line per group, a circle per point
/// linking to that entry's record (its tooltip: group, value, date, revision), red and larger
/// where `compare` against the previous entry failed for that figure.
fn history_svg(metric: &str, groups: &[String], rs: &[&(PathBuf, Record)], points: &[&Point], failed_at: &[Vec<String>]) -> String {
    let (w, hgt, left, right, top, bottom) = (720.0f64, 300.0f64, 70.0, 170.0, 30.0, 40.0);
    let values: Vec<Vec<Option<f64>>> =
        groups.iter().map(|g| rs.iter().map(|r| r.1.figure(&format!("{g}/{metric}")).and_then(|f| f.value).filter(|v| v.is_finite())).collect()).collect();
    let all: Vec<f64> = values.iter().flatten().flatten().copied().collect();
    let (lo, hi) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if all.is_empty() { (0.0, 1.0) } else if hi - lo < 1e-12 { (lo - 0.5 * lo.abs().max(1e-6), hi + 0.5 * hi.abs().max(1e-6)) } else { (lo, hi) };
    let n = rs.len().max(2) as f64;
    let x = |i: usize| left + (w - left - right) * i as f64 / (n - 1.0);
    let y = |v: f64| top + (hgt - top - bottom) * (1.0 - (v - lo) / (hi - lo));
    let mut s = String::new();
    let _ = write!(s, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{hgt}\" viewBox=\"0 0 {w} {hgt}\" font-family=\"sans-serif\" font-size=\"11\">");
    let _ = write!(s, "<rect width=\"{w}\" height=\"{hgt}\" fill=\"white\"/><text x=\"8\" y=\"18\" font-size=\"14\">{}: series across revisions</text>", esc(metric));
    let _ = write!(s, "<line x1=\"{left}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#888\"/>", hgt - bottom, w - right, hgt - bottom);
    for (v, label) in [(lo, lo), (hi, hi)] {
        let _ = write!(s, "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>", left - 6.0, y(v) + 4.0, esc(&crate::report::plot::tick(&label)));
    }
    for (i, p) in points.iter().enumerate() {
        let _ = write!(s, "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>", x(i), hgt - bottom + 16.0, esc(&p.revision.chars().take(7).collect::<String>()));
    }
    for (k, (g, vs)) in groups.iter().zip(&values).enumerate() {
        if vs.iter().all(Option::is_none) {
            continue;
        }
        let colour = SERIES_COLOURS[k % SERIES_COLOURS.len()];
        let path: Vec<String> = vs.iter().enumerate().filter_map(|(i, v)| v.map(|v| format!("{:.1},{:.1}", x(i), y(v)))).collect();
        let _ = write!(s, "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\" points=\"{}\"/>", path.join(" "));
        let name = format!("{g}/{metric}");
        for (i, v) in vs.iter().enumerate() {
            let Some(v) = v else { continue };
            let failed = failed_at.get(i).is_some_and(|f| f.contains(&name));
            let (r, fill) = if failed { (6.0, "#d62728") } else { (3.5, colour) };
            let _ = write!(
                s,
                "<a href=\"{}\"><circle class=\"{}\" cx=\"{:.1}\" cy=\"{:.1}\" r=\"{r}\" fill=\"{fill}\"><title>{} = {} at {} ({}){}</title></circle></a>",
                esc(&points[i].href),
                if failed { "failed" } else { "point" },
                x(i),
                y(*v),
                esc(g),
                esc(&format!("{v:.6}")),
                esc(&points[i].date),
                esc(&points[i].revision),
                if failed { ": compare failed here" } else { "" }
            );
        }
        let ly = top + 14.0 * k as f64;
        let _ = write!(s, "<rect x=\"{}\" y=\"{:.1}\" width=\"10\" height=\"10\" fill=\"{colour}\"/><text x=\"{}\" y=\"{:.1}\">{}</text>", w - right + 10.0, ly, w - right + 24.0, ly + 9.0, esc(g));
    }
    s.push_str("</svg>");
    s
}

/// The file a row's mesh can be drawn from: the prediction of an eval row, else the corpus item
/// of that name (builtin or resolved from the record's corpus spec).
fn row_mesh_spec(row: &MeshRow, layout: &Layout, corpus: &Option<Vec<crate::corpus::CorpusItem>>) -> Option<String> {
    if let Some(i) = layout.text.iter().position(|c| c == "pred_file") {
        if !row.text[i].is_empty() {
            return Some(row.text[i].clone());
        }
    }
    corpus.as_ref()?.iter().find(|it| it.name == row.mesh).map(|it| it.source_display())
}

/// Thumbnails of the meshes that changed most between the last two history entries (each mesh
/// once, in the order of [`mesh_changes`]).
fn changed_thumbnails(h: &mut String, dir: &Path, record: &Record, changes: &[MeshChange], opts: &DashboardOptions) -> Result<(), RecordError> {
    let mut meshes: Vec<(&str, &str)> = Vec::new();
    for c in changes {
        if !meshes.iter().any(|(m, _)| *m == c.mesh) && meshes.len() < opts.top.max(1) {
            meshes.push((&c.mesh, &c.group));
        }
    }
    if meshes.is_empty() {
        return Ok(());
    }
    let layout = Layout { text: record.rows.text_columns.clone(), numeric: record.rows.numeric_columns.clone() };
    let rows: Vec<MeshRow> = read_rows(dir, &layout)?.collect::<Result<_, _>>()?;
    // The record's corpus, resolved once for all the meshes drawn.
    let corpus = crate::spec::CorpusSpec::from_cli_arg(Some(&record.corpus.spec)).ok().and_then(|spec| crate::spec::resolve(&spec).ok());
    h.push_str("<h3>Meshes whose figures changed most between the last two entries</h3>\n");
    for (mesh, group) in meshes {
        let _ = write!(h, "<div class=\"thumb\"><b>{}</b> (<code>{}</code>)<br>", esc(mesh), esc(group));
        let spec = rows.iter().find(|r| r.mesh == mesh && r.group == group).and_then(|r| row_mesh_spec(r, &layout, &corpus));
        match spec.ok_or_else(|| "its file could not be found from the record".to_string()).and_then(|s| thumbnail(&s, dir, opts.thumb_size, None, mesh)) {
            Ok((uri, _)) => {
                let _ = write!(h, "<img alt=\"{0}\" src=\"{uri}\">", esc(mesh));
            }
            Err(e) => {
                let _ = write!(h, "<i>not drawn: {}</i>", esc(&e));
            }
        }
        h.push_str("</div>\n");
    }
    Ok(())
}

/// Horizontal bars per group (baseline grey above current blue), as an SVG string.
fn bars_svg(title: &str, groups: &[String], baseline: Option<&[Option<f64>]>, current: &[Option<f64>]) -> Result<String, String> {
    crate::report::plot::ensure_font()?;
    let row_h: i32 = if baseline.is_some() { 26 } else { 18 };
    let (w, label_w, top) = (640i32, 230i32, 34i32);
    let height = (top + row_h * groups.len() as i32 + 12).max(60);
    let max = current
        .iter()
        .chain(baseline.unwrap_or(&[]).iter())
        .filter_map(|v| *v)
        .filter(|v| v.is_finite())
        .fold(0.0f64, |a, b| a.max(b.abs()));
    let scale = if max > 0.0 { (w - label_w - 90) as f64 / max } else { 0.0 };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w as u32, height as u32)).into_drawing_area();
        let draw = || -> Result<(), Box<dyn std::error::Error>> {
            root.fill(&WHITE)?;
            let font = (FAMILY, 15).into_font();
            root.draw(&Text::new(title.to_string(), (8, 8), font))?;
            let small = (FAMILY, 12).into_font();
            for (i, g) in groups.iter().enumerate() {
                let y = top + row_h * i as i32;
                root.draw(&Text::new(g.clone(), (8, y + 2), small.clone()))?;
                let bar = |v: Option<f64>, y0: i32, hgt: i32, color: RGBColor| -> Result<(), Box<dyn std::error::Error>> {
                    match v.filter(|v| v.is_finite()) {
                        Some(v) => {
                            let len = ((v.abs() * scale).round() as i32).max(1);
                            root.draw(&Rectangle::new([(label_w, y0), (label_w + len, y0 + hgt)], color.filled()))?;
                            root.draw(&Text::new(crate::report::plot::tick(&v), (label_w + len + 4, y0), small.clone()))?;
                        }
                        None => root.draw(&Text::new("—".to_string(), (label_w + 2, y0), small.clone()))?,
                    }
                    Ok(())
                };
                match baseline {
                    Some(b) => {
                        bar(b[i], y, 11, RGBColor(170, 170, 170))?;
                        bar(current[i], y + 12, 11, RGBColor(60, 100, 200))?;
                    }
                    None => bar(current[i], y, 14, RGBColor(60, 100, 200))?,
                }
            }
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Base64 (RFC 4648, padded).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        s.push(A[(n >> 18) as usize & 63] as char);
        s.push(A[(n >> 12) as usize & 63] as char);
        s.push(if c.len() > 1 { A[(n >> 6) as usize & 63] as char } else { '=' });
        s.push(if c.len() > 2 { A[n as usize & 63] as char } else { '=' });
    }
    s
}

/// Loads `builtin:NAME` or a mesh file (relative paths first against the run folder).
fn load_mesh(spec: &str, run_dir: &Path) -> Result<(Mesh, bool), String> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        let b = crate::corpus::builtin_corpus().iter().find(|b| b.name == name).ok_or_else(|| format!("no builtin mesh {name:?}"))?;
        return Ok((b.mesh.clone(), true));
    }
    let p = Path::new(spec);
    let path = if p.is_relative() && run_dir.join(p).exists() { run_dir.join(p) } else { p.to_path_buf() };
    match mesh::io::load(&path).map_err(|e| e.to_string())?.geometry {
        Geometry::Mesh(m) => Ok((m, false)),
        Geometry::Points(_) => Err(format!("{spec}: a point cloud has no faces to draw")),
    }
}

fn thumbnail(spec: &str, run_dir: &Path, size: u32, up_z: Option<bool>, caption: &str) -> Result<(String, bool), String> {
    let (mesh, builtin) = load_mesh(spec, run_dir)?;
    let up_z = up_z.unwrap_or(builtin);
    let opts = render::RenderOptions {
        view_size: size,
        views: vec![render::View::FrontThreeQuarter, render::View::Top],
        up: if up_z { render::UpAxis::Z } else { render::UpAxis::Y },
        ..Default::default()
    };
    let hl = render::find_defects(&mesh, render::DefectKinds::ALL, metrics::intersection::SiMode::Meshlab).map_err(|e| e.to_string())?;
    let caption = format!("{caption} ({} faces)", mesh.faces.len());
    let img = render::render_rows(&[render::Panel { mesh: &mesh, highlights: &hl, caption: &caption }], &opts).map_err(|e| e.to_string())?;
    Ok((format!("data:image/png;base64,{}", base64(&img.to_png())), up_z))
}

fn thumbnails(h: &mut String, dir: &Path, record: &Record, opts: &DashboardOptions) -> Result<(), RecordError> {
    let layout = Layout { text: record.rows.text_columns.clone(), numeric: record.rows.numeric_columns.clone() };
    let (Some(cd), Some(gt), Some(pred)) = (
        layout.numeric.iter().position(|c| c == "cd"),
        layout.text.iter().position(|c| c == "gt_file"),
        layout.text.iter().position(|c| c == "pred_file"),
    ) else {
        return Ok(());
    };
    let mut per_group: BTreeMap<String, Vec<MeshRow>> = BTreeMap::new();
    for row in read_rows(dir, &layout)? {
        let row = row?;
        if row.status == "ok" && row.values[cd].is_some_and(f64::is_finite) {
            per_group.entry(row.group.clone()).or_default().push(row);
        }
    }
    h.push_str("<h3>Worst and median pairs per method (by Chamfer distance)</h3>\n<p>Ground truth (left) beside prediction (right); boundary edges red, non-manifold magenta/blue, self-intersecting faces orange.</p>\n");
    for g in &record.groups {
        let Some(rows) = per_group.get_mut(g) else { continue };
        rows.sort_by(|a, b| a.values[cd].unwrap().total_cmp(&b.values[cd].unwrap()).then_with(|| a.index.cmp(&b.index)));
        let picks = [("worst", rows.len() - 1), ("median", rows.len() / 2)];
        for (which, i) in picks {
            let r = &rows[i];
            let _ = write!(h, "<div class=\"thumb\"><b>{}</b> — {which}: <code>{}</code>, CD {:.5}<br>", esc(g), esc(&r.mesh), r.values[cd].unwrap());
            match thumbnail(&r.text[gt], dir, opts.thumb_size, None, "ground truth") {
                Ok((uri, up_z)) => {
                    let _ = write!(h, "<img alt=\"ground truth {0}\" src=\"{uri}\">", esc(&r.mesh));
                    match thumbnail(&r.text[pred], dir, opts.thumb_size, Some(up_z), "prediction") {
                        Ok((uri, _)) => {
                            let _ = write!(h, " <img alt=\"prediction {0}\" src=\"{uri}\">", esc(&r.mesh));
                        }
                        Err(e) => {
                            let _ = write!(h, " <i>prediction not drawn: {}</i>", esc(&e));
                        }
                    }
                }
                Err(e) => {
                    let _ = write!(h, "<i>not drawn: {}</i>", esc(&e));
                }
            }
            h.push_str("</div>\n");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (i, o) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE="), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    #[test]
    fn bars_render_to_svg() {
        let s = bars_svg("t", &["a".into(), "b".into()], Some(&[Some(1.0), None]), &[Some(2.0), Some(0.5)]).unwrap();
        assert!(s.starts_with("<svg") && s.contains("<rect"), "{}", &s[..s.len().min(200)]);
    }
}
