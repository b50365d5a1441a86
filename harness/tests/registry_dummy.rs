//! A metric and a tokenizer added by one registration each show up in every output: run rows
//! (CSV and Parquet), the record's figures, summary.md, `compare`, the dashboard, and the
//! per-mesh tables of `table1` and `eval`. (Its own test binary: the registrations are global.)

use std::path::Path;

use harness::metric_registry::{register_column, register_metric, Aggregation, ColumnDef, Direction, Extract, MetricDef, Part, Tolerance};
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};
use tokenizers::{Decoded, EncodeError, Encoding, Options, Token, Tokenizer};

/// The naive scheme under another name.
struct Dummy(Box<dyn Tokenizer>);

impl Tokenizer for Dummy {
    fn name(&self) -> &'static str {
        "dummy-scheme"
    }
    fn description(&self) -> &'static str {
        "a test's dummy scheme (naive underneath)"
    }
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        self.0.prepare_reference(mesh)
    }
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        self.0.encode(mesh)
    }
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        self.0.decode(tokens, levels)
    }
    fn keeps_orientation(&self) -> bool {
        self.0.keeps_orientation()
    }
}

fn make_dummy(o: &Options) -> Box<dyn Tokenizer> {
    Box::new(Dummy(tokenizers::by_name("naive", o).expect("naive is builtin")))
}

fn register_all() {
    tokenizers::register("dummy-scheme", make_dummy).unwrap();
    register_column(ColumnDef {
        name: "dummy_tokens_per_face",
        unit: "tokens",
        description: "tokens per encoded face",
        value: Extract::Table1(|r| r.figures().map(|m| m.tokens as f64 / m.faces_encoded.max(1) as f64)),
    })
    .unwrap();
    register_metric(MetricDef {
        name: "dummy_tokens_per_face",
        part: Part::Table1,
        aggregation: Aggregation::Mean("dummy_tokens_per_face"),
        direction: Direction::Lower,
        unit: "tokens",
        tolerance: Tolerance::DEFAULT,
        description: "mean tokens per encoded face",
    })
    .unwrap();
    register_column(ColumnDef {
        name: "dummy_pred_faces_x2",
        unit: "faces",
        description: "twice the prediction's faces",
        value: Extract::Eval(|r| r.pred_faces.map(|f| 2.0 * f as f64)),
    })
    .unwrap();
    register_metric(MetricDef {
        name: "dummy_pred_faces_x2",
        part: Part::Eval,
        aggregation: Aggregation::Mean("dummy_pred_faces_x2"),
        direction: Direction::Higher,
        unit: "faces",
        tolerance: Tolerance::DEFAULT,
        description: "mean of twice the prediction's faces",
    })
    .unwrap();
    // A second registration under a taken name changes nothing.
    assert!(tokenizers::register("naive", make_dummy).is_err());
    assert!(register_metric(MetricDef { name: "cd", ..harness::metric_registry::metric_def("cd").unwrap() }).is_err());
    assert!(register_metric(MetricDef { name: "dummy_orphan", aggregation: Aggregation::Mean("no_such_column"), ..harness::metric_registry::metric_def("cd").unwrap() })
        .is_err());
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_registered_metric_and_tokenizer_reach_every_output() {
    register_all();
    let dir = tempfile::tempdir().unwrap();
    // A suite without a metrics list reports every metric its parts know, the dummies included.
    let suite_text = r#"
name = "dummy"
corpus = "builtin"
limit = 6

[table1]
tokenizers = ["naive", "dummy-scheme"]
protocols = ["reference"]

[eval]
samples = 64
seed = 0

[[eval.method]]
name = "identical"
perturb = "identical"
"#;
    let suite = harness::suite::Suite::parse(suite_text, dir.path(), "dummy.toml", "dummy").unwrap();
    let out = dir.path().join("run");
    let output = harness::run::run_suite(&suite, &harness::run::RunOptions::default(), &out).unwrap();
    let record = &output.record;

    // Rows: both dummy columns in rows.csv and rows.parquet (read_verified checks the Parquet
    // file against the record), the dummy scheme's rows among them.
    let csv = read(&out.join("rows.csv"));
    let header = csv.lines().next().unwrap();
    assert!(header.split(',').any(|c| c == "dummy_tokens_per_face"), "{header}");
    assert!(header.split(',').any(|c| c == "dummy_pred_faces_x2"), "{header}");
    assert!(csv.contains("dummy-scheme/reference"));
    let verified = harness::record::Record::read_verified(&out).unwrap();
    assert!(verified.rows.numeric_columns.iter().any(|c| c == "dummy_tokens_per_face"));
    let parquet = std::fs::read(out.join("rows.parquet")).unwrap();
    assert!(parquet.windows(b"dummy_pred_faces_x2".len()).any(|w| w == b"dummy_pred_faces_x2"), "the Parquet schema names the column");

    // Figures: the dummy metrics for every group of their part, with their directions; the dummy
    // scheme's figures equal naive's (it is naive underneath).
    let fig = |name: &str| record.figure(name).unwrap_or_else(|| panic!("no figure {name}")).clone();
    let dummy_tpf = fig("dummy-scheme/reference/dummy_tokens_per_face");
    assert_eq!(dummy_tpf.direction, Direction::Lower);
    assert_eq!(dummy_tpf.value, fig("naive/reference/dummy_tokens_per_face").value);
    assert_eq!(fig("dummy-scheme/reference/compression_ratio").value, fig("naive/reference/compression_ratio").value);
    let x2 = fig("identical/dummy_pred_faces_x2");
    assert_eq!(x2.direction, Direction::Higher);
    assert!(x2.value.unwrap() > 0.0);
    // Naive spells every face with 9 tokens.
    assert!((dummy_tpf.value.unwrap() - 9.0).abs() < 1e-12, "{dummy_tpf:?}");

    // summary.md (what `run` writes) is the record's figures.
    let md = record.summary_markdown();
    assert!(md.contains("dummy_tokens_per_face") && md.contains("dummy_pred_faces_x2") && md.contains("dummy-scheme/reference"), "{md}");

    // compare: the figure is compared, direction-aware.
    let cmp = harness::compare::compare(&out, &out, 3, true).unwrap();
    let md = harness::compare::to_markdown(&cmp);
    assert!(md.contains("dummy-scheme/reference/dummy_tokens_per_face") && md.contains("identical/dummy_pred_faces_x2"), "{md}");

    // The dashboard draws a series for it.
    let dash = dir.path().join("dash");
    let opts = harness::dashboard::DashboardOptions { top: 3, thumbnails: false, thumb_size: 64 };
    let page = harness::dashboard::write_dashboard(&[out.clone()], &dash, &opts).unwrap();
    let html = read(&page);
    assert!(html.contains("dummy_tokens_per_face") && html.contains("dummy_pred_faces_x2") && html.contains("dummy-scheme"));

    // `table1`: the scheme's rows and the column in its per-mesh table and in table1.md.
    let items = harness::spec::resolve(&harness::spec::CorpusSpec::from_cli_arg(Some("builtin")).unwrap()).unwrap();
    let items = &items[..4];
    let config = harness::table1::Config::new(&["naive".to_string(), "dummy-scheme".to_string()], vec![harness::spec::Protocol::Reference], Options::default()).unwrap();
    let t1 = harness::table1::run(items, &config, &harness::batch::BatchOptions::default());
    let t1_dir = dir.path().join("table1");
    let prov = harness::provenance::Provenance { corpus: "builtin", corpus_source: "builtin", command: "test" };
    harness::table1::report::write_all(&t1, &t1.summaries(), &prov, &t1_dir).unwrap();
    let rows = read(&t1_dir.join("rows.csv"));
    assert!(rows.lines().next().unwrap().ends_with(",dummy_tokens_per_face"), "{}", rows.lines().next().unwrap());
    assert!(rows.contains(",dummy-scheme,"));
    assert!(read(&t1_dir.join("table1.md")).contains("dummy-scheme"));

    // `eval`: the column in its per-pair table.
    let table = harness::eval::report::rows_table(&[harness::eval::rows::PairRow { pred_faces: Some(7), ..Default::default() }]).unwrap();
    let bytes = harness::report::writer(harness::report::Format::Csv).serialize(&table).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let (head, row) = text.split_once('\n').unwrap();
    assert!(head.ends_with(",dummy_pred_faces_x2"), "{head}");
    assert!(row.trim_end().ends_with(",14.0"), "{row}");
}
