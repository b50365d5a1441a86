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

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mesh::{Geometry, Mesh};
use plotters::prelude::*;

use crate::compare::{compare_records, mesh_changes, Verdict};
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

/// Writes `out/index.html` for the run folders `runs`; returns its path.
pub fn write_dashboard(runs: &[PathBuf], out: &Path, opts: &DashboardOptions) -> Result<PathBuf, RecordError> {
    let loaded: Vec<(PathBuf, Record)> = runs.iter().map(|d| Record::read_verified(d).map(|r| (d.clone(), r))).collect::<Result<_, _>>()?;
    let html = render_page(&loaded, opts)?;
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
    let mut suites: Vec<(String, Vec<&(PathBuf, Record)>)> = Vec::new();
    for r in runs {
        match suites.iter_mut().find(|(n, _)| *n == r.1.suite.name) {
            Some((_, v)) => v.push(r),
            None => suites.push((r.1.suite.name.clone(), vec![r])),
        }
    }
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>meshbench dashboard</title>");
    let _ = writeln!(h, "<style>{STYLE}</style></head><body>\n<h1>meshbench dashboard</h1>");
    let _ = write!(h, "<p>{} run(s) of {} suite(s). Per suite the first run given is the baseline, the last the current run.</p>\n<ul>", runs.len(), suites.len());
    for (name, rs) in &suites {
        let _ = write!(h, "<li><a href=\"#suite-{0}\">{0}</a> ({1} run(s))</li>", esc(name), rs.len());
    }
    h.push_str("</ul>\n");
    for (name, rs) in &suites {
        suite_section(&mut h, name, rs, opts)?;
    }
    h.push_str("</body></html>\n");
    Ok(h)
}

fn suite_section(h: &mut String, name: &str, rs: &[&(PathBuf, Record)], opts: &DashboardOptions) -> Result<(), RecordError> {
    let (base_dir, base) = (&rs[0].0, &rs[0].1);
    let (cur_dir, cur) = (&rs[rs.len() - 1].0, &rs[rs.len() - 1].1);
    let _ = writeln!(h, "<h2 id=\"suite-{0}\">Suite {0} ({1})</h2>", esc(name), esc(&cur.suite.kind));
    h.push_str("<table><tr><th>#</th><th>run</th><th>revision</th><th>corpus</th><th>meshes</th><th>corpus sha256</th><th>shard</th></tr>\n");
    for (i, (dir, r)) in rs.iter().map(|x| (&x.0, &x.1)).enumerate() {
        let _ = writeln!(
            h,
            "<tr><td class=\"n\">{}</td><td>{}</td><td><code>{}</code></td><td>{}</td><td class=\"n\">{} / {}</td><td><code>{}…</code></td><td>{}</td></tr>",
            i + 1,
            esc(&dir.display().to_string()),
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
    let deltas = compare_records(base, cur);
    let verdict_of = |name: &str| deltas.iter().find(|d| d.name == name).map(|d| d.verdict);
    let several = rs.len() > 1;
    let _ = write!(
        h,
        "<h3>Figures{}</h3>\n<table><tr><th>group</th>",
        if several { format!(" — baseline (run 1) → current (run {})", rs.len()) } else { String::new() }
    );
    for m in &metrics {
        let better = match crate::suite::metric_direction(m) {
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
                    Some(Verdict::Regressed) => "regressed",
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
        let n = deltas.iter().filter(|d| d.verdict == Verdict::Regressed).count();
        let _ = writeln!(h, "<p><b>{}</b>: {n} figure(s) regressed beyond their tolerance (red); green = improved beyond it; yellow = changed within it.</p>", if n > 0 { "REGRESSION" } else { "OK" });
    }

    h.push_str("<h3>Per metric</h3>\n");
    for m in &metrics {
        if several {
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
