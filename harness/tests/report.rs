//! Golden-file tests for the table writers and a smoke test that plots are real images.
//! The golden files under tests/golden/ were written by hand from the format rules in each
//! writer's module docs, not produced by the code under test.

use std::path::Path;

use harness::report::plot::{self, Chart, PlotSpec, Series};
use harness::report::{write_table, Format, Kind, Table, Value};

fn golden(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn sample() -> Table {
    let mut t = Table::new(&[
        ("name", Kind::Str),
        ("faces", Kind::I64),
        ("ratio", Kind::F64),
        ("cd", Kind::F64),
        ("ok", Kind::Bool),
    ])
    .unwrap();
    t.set_decimals("ratio", 3).unwrap();
    t.push_row(vec!["sphere_uv_10x6".into(), 100usize.into(), 0.31254.into(), 0.1.into(), true.into()]).unwrap();
    t.push_row(vec!["pipe|name".into(), 7usize.into(), f64::NAN.into(), 1e-7.into(), false.into()]).unwrap();
    t.push_row(vec![Value::Null, Value::Null, f64::INFINITY.into(), Value::Null, Value::Null]).unwrap();
    t.push_row(vec!["multi\nline".into(), (-3i64).into(), f64::NEG_INFINITY.into(), 12345.5.into(), true.into()]).unwrap();
    t.push_row(vec!["comma, \"quoted\"".into(), 0usize.into(), (2.0f64 / 3.0).into(), 1.0.into(), false.into()]).unwrap();
    t
}

fn text(format: Format, t: &Table) -> String {
    String::from_utf8(harness::report::writer(format).serialize(t).unwrap()).unwrap()
}

#[test]
fn markdown_matches_golden() {
    assert_eq!(text(Format::Markdown, &sample()), golden("table.md"));
}

#[test]
fn csv_matches_golden() {
    assert_eq!(text(Format::Csv, &sample()), golden("table.csv"));
}

#[test]
fn json_matches_golden() {
    assert_eq!(text(Format::Json, &sample()), golden("table.json"));
}

#[test]
fn csv_floats_parse_back_exactly() {
    let mut t = Table::new(&[("x", Kind::F64)]).unwrap();
    let values = [0.1, 1.0 / 3.0, 1e-300, std::f64::consts::PI * 1e8, -0.0, 5e-324];
    for v in values {
        t.push_row(vec![v.into()]).unwrap();
    }
    let csv = text(Format::Csv, &t);
    let parsed: Vec<f64> = csv.lines().skip(1).map(|l| l.parse().unwrap()).collect();
    for (a, b) in values.iter().zip(&parsed) {
        assert_eq!(a.to_bits(), b.to_bits(), "{a} came back as {b}");
    }
}

#[test]
fn empty_tables() {
    let t = Table::new(&[("a", Kind::I64)]).unwrap();
    assert_eq!(text(Format::Markdown, &t), "| a |\n|---:|\n");
    assert_eq!(text(Format::Csv, &t), "a\n");
    assert_eq!(text(Format::Json, &t), "[]\n");
}

#[test]
fn write_table_writes_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let paths = write_table(&sample(), dir.path(), "t", &Format::ALL).unwrap();
    let names: Vec<_> = paths.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["t.md", "t.csv", "t.json", "t.parquet"]);
    assert_eq!(std::fs::read_to_string(dir.path().join("t.md")).unwrap(), golden("table.md"));
    let pq = std::fs::read(dir.path().join("t.parquet")).unwrap();
    assert_eq!(&pq[..4], b"PAR1");
    assert_eq!(&pq[pq.len() - 4..], b"PAR1");
}

fn charts() -> Vec<(&'static str, Chart)> {
    let curve = |k: f64| Series {
        name: format!("k = {k}"),
        points: (0..50).map(|i| (i as f64, (i as f64 * 0.2 * k).sin() * 10.0 + k)).collect(),
    };
    vec![
        ("histogram", Chart::Histogram { values: (0..500).map(|i| ((i * 37) % 101) as f64 * (i % 7) as f64).collect(), bins: 25 }),
        ("scatter", Chart::Scatter(vec![curve(1.0), curve(2.0)])),
        ("line", Chart::Line(vec![curve(1.0), curve(2.0), curve(3.0)])),
        ("bar", Chart::Bar(vec![("naive".into(), 9.0), ("amt".into(), 4.5), ("nautilus".into(), 2.2)])),
        ("single bar", Chart::Bar(vec![("only".into(), 1.0)])),
    ]
}

#[test]
fn plots_are_written_as_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    for (name, chart) in charts() {
        let spec = PlotSpec::new(&format!("Test {name}"), "x axis", "y axis");
        let png = dir.path().join(format!("{name}.png"));
        let svg = dir.path().join(format!("{name}.svg"));
        plot::save(&png, &spec, &chart).unwrap();
        plot::save(&svg, &spec, &chart).unwrap();

        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is not a PNG");
        assert!(bytes.len() > 8_000, "{name}.png is only {} bytes", bytes.len());

        let svg_text = std::fs::read_to_string(&svg).unwrap();
        assert!(svg_text.starts_with("<svg"), "{name}.svg");
        assert!(svg_text.contains(&format!("Test {name}")), "{name}.svg lacks its title");
        assert!(svg_text.contains("x axis") && svg_text.contains("y axis"), "{name}.svg lacks axis labels");
        let shapes = ["<rect", "<polyline", "<circle", "<path"].iter().map(|t| svg_text.matches(t).count()).sum::<usize>();
        assert!(shapes > 10, "{name}.svg has only {shapes} shapes");

        // The same chart rendered in memory: data pixels in the plot area and text pixels in the title band.
        let rgb = plot::render_rgb(&spec, &chart).unwrap();
        let (w, h) = (spec.width as usize, spec.height as usize);
        let px = |x: usize, y: usize| &rgb[(y * w + x) * 3..(y * w + x) * 3 + 3];
        let non_white = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| px(x, y) != [255, 255, 255]).count();
        assert!(non_white > w * h / 100, "{name}: only {non_white} drawn pixels");
        let title_dark = (0..40).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| px(x, y).iter().all(|&c| c < 100)).count();
        assert!(title_dark > 50, "{name}: title text not rendered ({title_dark} dark pixels)");
    }
}

#[test]
fn plot_rejects_unknown_extension() {
    let dir = tempfile::tempdir().unwrap();
    let err = plot::histogram(&dir.path().join("x.gif"), &PlotSpec::new("t", "x", "y"), &[1.0], 3).unwrap_err();
    assert!(err.to_string().contains("x.gif") && err.to_string().contains("png or svg"), "{err}");
}
