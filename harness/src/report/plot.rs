//! Charts with plotters: histogram, scatter, line (curves) and bar chart, as PNG or SVG (chosen by
//! the file extension). Text uses DejaVu Sans embedded in the binary through plotters' `ab_glyph`
//! feature, so no system font library or font file is needed at build or run time.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

use super::ReportError;

/// DejaVu Sans (Bitstream Vera license: redistribution permitted), registered as `sans-serif`.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
pub(crate) const FAMILY: &str = "sans-serif";

pub(crate) fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).map_err(|_| "embedded DejaVuSans.ttf is not a valid font".to_string()))
        .clone()
}

/// Title, axis labels and pixel size of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotSpec {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub width: u32,
    pub height: u32,
}

impl PlotSpec {
    /// A 900×560 chart.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> PlotSpec {
        PlotSpec { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), width: 900, height: 560 }
    }
}

/// A named set of (x, y) points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub enum Chart {
    /// Counts of `values` in `bins` equal-width bins between their min and max (non-finite values
    /// are left out).
    Histogram { values: Vec<f64>, bins: usize },
    /// Points, one colour per series, legend when there is more than one.
    Scatter(Vec<Series>),
    /// Polylines through each series' points in the given order, with a legend.
    Line(Vec<Series>),
    /// One bar per (category, value), in the given order.
    Bar(Vec<(String, f64)>),
}

/// Equal-width histogram bins: `(lo, width, counts)`; values equal to the max fall in the last bin.
/// `None` when no value is finite. A single repeated value gets a unit-wide range around it.
pub fn histogram_bins(values: &[f64], bins: usize) -> Option<(f64, f64, Vec<u64>)> {
    let bins = bins.max(1);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if finite.is_empty() {
        return None;
    }
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u64; bins];
    for v in finite {
        let i = (((v - lo) / width) as usize).min(bins - 1);
        counts[i] += 1;
    }
    Some((lo, width, counts))
}

/// Writes `chart` to `path`; the extension (`png` or `svg`, any case) picks the backend.
pub fn save(path: &Path, spec: &PlotSpec, chart: &Chart) -> Result<(), ReportError> {
    let fail = |message: String| ReportError::Plot { path: path.to_path_buf(), message };
    ensure_font().map_err(fail)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io { path: dir.to_path_buf(), source })?;
    }
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    let size = (spec.width, spec.height);
    match ext.as_str() {
        "png" => draw(BitMapBackend::new(path, size).into_drawing_area(), spec, chart),
        "svg" => draw(SVGBackend::new(path, size).into_drawing_area(), spec, chart),
        other => Err(format!("unsupported plot extension {other:?} (expected png or svg)")),
    }
    .map_err(fail)
}

/// [`save`] of every `(path, spec, chart)`, rendered in parallel (each file is the one `save`
/// writes alone); the first error in `jobs` order is returned.
pub fn save_all(jobs: &[(PathBuf, PlotSpec, Chart)]) -> Result<(), ReportError> {
    use rayon::prelude::*;
    let results: Vec<Result<(), ReportError>> = jobs.par_iter().map(|(path, spec, chart)| save(path, spec, chart)).collect();
    results.into_iter().collect()
}

/// Renders `chart` into an RGB buffer (`width * height * 3` bytes), for tests and previews.
pub fn render_rgb(spec: &PlotSpec, chart: &Chart) -> Result<Vec<u8>, String> {
    ensure_font()?;
    let mut buf = vec![0u8; spec.width as usize * spec.height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (spec.width, spec.height)).into_drawing_area();
        draw(root, spec, chart)?;
    }
    Ok(buf)
}

/// Renders `chart` as an SVG document string (for inlining into HTML pages).
pub fn render_svg(spec: &PlotSpec, chart: &Chart) -> Result<String, String> {
    ensure_font()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (spec.width, spec.height)).into_drawing_area();
        draw(root, spec, chart)?;
    }
    Ok(out)
}

/// Writes a histogram (see [`Chart::Histogram`]).
pub fn histogram(path: &Path, spec: &PlotSpec, values: &[f64], bins: usize) -> Result<(), ReportError> {
    save(path, spec, &Chart::Histogram { values: values.to_vec(), bins })
}
/// Writes a scatter plot (see [`Chart::Scatter`]).
pub fn scatter(path: &Path, spec: &PlotSpec, series: &[Series]) -> Result<(), ReportError> {
    save(path, spec, &Chart::Scatter(series.to_vec()))
}
/// Writes a line chart (see [`Chart::Line`]).
pub fn line(path: &Path, spec: &PlotSpec, series: &[Series]) -> Result<(), ReportError> {
    save(path, spec, &Chart::Line(series.to_vec()))
}
/// Writes a bar chart (see [`Chart::Bar`]).
pub fn bar(path: &Path, spec: &PlotSpec, bars: &[(String, f64)]) -> Result<(), ReportError> {
    save(path, spec, &Chart::Bar(bars.to_vec()))
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, spec: &PlotSpec, chart: &Chart) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let result: DrawResult = (|| {
        root.fill(&WHITE)?;
        match chart {
            Chart::Histogram { values, bins } => draw_histogram(&root, spec, values, *bins)?,
            Chart::Scatter(series) => draw_xy(&root, spec, series, false)?,
            Chart::Line(series) => draw_xy(&root, spec, series, true)?,
            Chart::Bar(bars) => draw_bars(&root, spec, bars)?,
        }
        root.present()?;
        Ok(())
    })();
    result.map_err(|e| e.to_string())
}

/// Axis tick text: integers without a trailing `.0`, other values with at most 4 significant
/// decimals (trailing zeros trimmed), very large or small magnitudes in exponent form.
pub fn tick(v: &f64) -> String {
    let v = *v;
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e7).contains(&a) {
        return format!("{v:.2e}");
    }
    if v.fract() == 0.0 {
        return format!("{v:.0}");
    }
    let decimals = (4 - a.log10().floor() as i32).clamp(0, 8) as usize;
    let s = format!("{v:.decimals$}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

fn series_colour(i: usize) -> RGBColor {
    // Colour-blind-friendly (Okabe–Ito) order.
    const C: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(230, 159, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(86, 180, 233),
        RGBColor(213, 94, 0),
        RGBColor(240, 228, 66),
        RGBColor(0, 0, 0),
    ];
    C[i % C.len()]
}

fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    if hi > lo {
        let pad = (hi - lo) * 0.05;
        (lo - pad)..(hi + pad)
    } else {
        (lo - 0.5)..(hi + 0.5)
    }
}

fn draw_histogram<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &PlotSpec, values: &[f64], bins: usize) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (lo, width, counts) = histogram_bins(values, bins).unwrap_or((0.0, 1.0, vec![0]));
    let hi = lo + width * counts.len() as f64;
    let ymax = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.08;
    let mut chart = ChartBuilder::on(root)
        .caption(&spec.title, (FAMILY, 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(lo..hi, 0.0..ymax)?;
    chart
        .configure_mesh()
        .x_desc(&spec.x_label)
        .y_desc(&spec.y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FAMILY, 14))
        .draw()?;
    let fill = series_colour(0).filled();
    chart.draw_series(counts.iter().enumerate().filter(|(_, &c)| c > 0).map(|(i, &c)| {
        let x0 = lo + width * i as f64;
        Rectangle::new([(x0, 0.0), (x0 + width, c as f64)], fill)
    }))?;
    chart.draw_series(counts.iter().enumerate().filter(|(_, &c)| c > 0).map(|(i, &c)| {
        let x0 = lo + width * i as f64;
        Rectangle::new([(x0, 0.0), (x0 + width, c as f64)], WHITE.stroke_width(1))
    }))?;
    Ok(())
}

fn draw_xy<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &PlotSpec, series: &[Series], lines: bool) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let finite = || series.iter().flat_map(|s| s.points.iter()).filter(|(x, y)| x.is_finite() && y.is_finite());
    let (xlo, xhi) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (ylo, yhi) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let mut chart = ChartBuilder::on(root)
        .caption(&spec.title, (FAMILY, 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(padded(xlo, xhi), padded(ylo, yhi))?;
    chart
        .configure_mesh()
        .x_desc(&spec.x_label)
        .y_desc(&spec.y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FAMILY, 14))
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        let colour = series_colour(i);
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
        let drawn = if lines {
            chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
        } else {
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, colour.filled())))?
        };
        drawn.label(s.name.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    if series.len() > 1 || lines {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

fn draw_bars<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &PlotSpec, bars: &[(String, f64)]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    // Bars sit at x = 0, 1, …, n-1 on an f64 axis; asking for n labels makes plotters choose a
    // step of 1 (its next finer "nice" step, 0.5, would need 2n), so each tick is one category.
    let n = bars.len().max(1);
    let finite = bars.iter().map(|b| b.1).filter(|v| v.is_finite());
    let ymin = finite.clone().fold(0.0, f64::min);
    let ymax = finite.fold(0.0, f64::max);
    let yr = if ymax > ymin { (ymin * 1.08)..(ymax * 1.08) } else { 0.0..1.0 };
    let mut chart = ChartBuilder::on(root)
        .caption(&spec.title, (FAMILY, 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), yr)?;
    let label = |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 {
            bars.get(i as usize).map(|b| b.0.clone()).unwrap_or_default()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc(&spec.x_label)
        .y_desc(&spec.y_label)
        .x_labels(n)
        .x_label_formatter(&label)
        .y_label_formatter(&tick)
        .label_style((FAMILY, 14))
        .disable_x_mesh()
        .draw()?;
    let fill = series_colour(0).filled();
    chart.draw_series(
        bars.iter()
            .enumerate()
            .filter(|(_, b)| b.1.is_finite())
            .map(|(i, b)| Rectangle::new([(i as f64 - 0.4, 0.0), (i as f64 + 0.4, b.1)], fill)),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels() {
        assert_eq!(tick(&1000.0), "1000");
        assert_eq!(tick(&0.0), "0");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&0.125), "0.125");
        assert_eq!(tick(&-3.0), "-3");
        assert_eq!(tick(&1.0e9), "1.00e9");
        assert_eq!(tick(&(0.1 + 0.2)), "0.3");
    }

    #[test]
    fn bins_cover_the_range() {
        let (lo, w, c) = histogram_bins(&[0.0, 1.0, 2.0, 3.0, 4.0, f64::NAN], 4).unwrap();
        assert_eq!((lo, w), (0.0, 1.0));
        assert_eq!(c, vec![1, 1, 1, 2]);
        let (lo, w, c) = histogram_bins(&[5.0, 5.0], 3).unwrap();
        assert_eq!((lo, c.iter().sum::<u64>()), (4.5, 2));
        assert!((w - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(histogram_bins(&[f64::INFINITY], 3), None);
    }
}
