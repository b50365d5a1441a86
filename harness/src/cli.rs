//! The command line (clap derive), and nothing else: the subcommand tree and every argument
//! struct. Commands in [`crate::commands`] take these; the library modules take plain option
//! structs, which the conversions here build (e.g. [`BatchArgs::options`]). Nothing in the
//! library imports this module.

use std::path::PathBuf;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};

use metrics::distance::Normalization;
use metrics::intersection::SiMode;
use metrics::pair::{AlignMode, GtSamples, NormFrame};

use crate::batch::{BatchOptions, Shard};

/// meshbench: measure mesh tokenizers and mesh-generation outputs, and reproduce the Nautilus tables.
///
/// Exit codes: 0 = everything succeeded; 1 = the command ran but some items failed (each one is
/// listed with its error; outputs are still written); 2 = invalid invocation (bad flag, unreadable
/// corpus spec, missing files named by a spec).
#[derive(Debug, Parser)]
#[command(name = "meshbench", version, propagate_version = true)]
pub struct Cli {
    /// Worker threads for batch commands (default: one per core, or RAYON_NUM_THREADS).
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// Largest mesh file read, in bytes (for glTF also its external buffers together); larger is an error for that file.
    #[arg(long, global = true, value_name = "BYTES", default_value_t = mesh::io::Limits::DEFAULT_MAX_FILE_BYTES)]
    pub max_file_bytes: u64,

    /// Largest number of triangles (or vertices) a glTF scene may instantiate, counted before allocating.
    #[arg(long, global = true, value_name = "N", default_value_t = mesh::io::Limits::DEFAULT_MAX_INSTANCED_FACES)]
    pub max_instanced_faces: u64,

    /// Largest eval surface samples × repeats per mesh (flag or suite key); more is refused up front.
    #[arg(long, global = true, value_name = "N", default_value_t = crate::budgets::DEFAULT_MAX_SAMPLE_POINTS)]
    pub max_sample_points: u64,

    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Work with corpora: write the builtin corpus, count faces/vertices/components.
    #[command(subcommand)]
    Corpus(CorpusCommand),
    /// Inspect mesh files: counts and what the loader noticed.
    #[command(subcommand)]
    Mesh(MeshCommand),
    /// Draw a mesh as a PNG (flat-shaded fixed views) with its defects highlighted.
    Render(RenderArgs),
    /// Tokenize mesh files with one tokenizer and print (or dump) the tokens.
    Tokenize(TokenizeArgs),
    /// Decode a token file back into a mesh (OBJ) and count invalid/ignored tokens.
    Detokenize(DetokenizeArgs),
    /// Reproduce Table 1 (compression and local ratio per tokenizer) over a corpus.
    Table1(Table1Args),
    /// Benchmarks: time the harness's own work.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Defect checks per mesh: boundary, holes, non-manifold, components, self-intersections.
    Check(CheckArgs),
    /// Evaluate predictions against ground truth: CD/HD, holes, self-intersections, missing parts (Tables 2, S1, S2).
    Eval(Box<EvalArgs>),
    /// A peer paper's point metrics on fixed point sets (.npz: gt_p, gt_n, pred_p, pred_n, bounds), no sampling.
    EvalPoints(EvalPointsArgs),
    /// Set metrics of unconditional generation (PivotMesh/MeshGPT): MMD-CD, COV-CD, 1-NNA-CD, JSD.
    EvalSet(EvalSetArgs),
    /// Write predictions with known injected defects (and injected.csv) for each input mesh.
    Perturb(PerturbArgs),
    /// Run a suite (datasets-spec/suites/*.toml) and write its run record, rows and summary.
    Run(RunArgs),
    /// Run every suite on the embedded builtin corpus and write reports/ with the dashboard.
    Reproduce(ReproduceArgs),
    /// Render the paper-style reports (Table 1, Tables 2/S1/S2, peer protocols) of a run folder
    /// from its rows, as `reproduce` does when it runs a suite.
    Report(ReportArgs),
    /// Store run records as named baselines.
    #[command(subcommand)]
    Baseline(BaselineCommand),
    /// Compare a run with a baseline: figures, deltas, regressions (exit 1 on a regression).
    Compare(CompareArgs),
    /// Write one self-contained HTML dashboard over run folders or a history folder.
    Dashboard(DashboardArgs),
    /// Keep run records across revisions in a history folder (for `dashboard --history`).
    #[command(subcommand)]
    History(HistoryCommand),
    /// Combine shard runs into the record a single run writes.
    Merge(MergeArgs),
}

#[derive(Debug, Subcommand)]
pub enum CorpusCommand {
    /// Write the builtin procedural corpus as OBJ files into a directory.
    Builtin(CorpusBuiltinArgs),
    /// Count faces, vertices and edge-connected components of every mesh of a corpus.
    Stats(CorpusStatsArgs),
    /// Write a large synthetic corpus: every mesh copied N times with a small position jitter.
    Jitter(CorpusJitterArgs),
}

#[derive(Debug, Args)]
pub struct CorpusJitterArgs {
    /// Corpus to copy: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long = "from", value_name = "SPEC|DIR", default_value = "builtin")]
    pub from: String,
    /// Copies per mesh (written to OUT/copy-000/, OUT/copy-001/, ...).
    #[arg(long, value_name = "N", default_value_t = 20)]
    pub copies: usize,
    /// Largest move of a coordinate, as a fraction of the mesh's longest box side.
    #[arg(long, value_name = "F", default_value_t = 1e-3)]
    pub amplitude: f64,
    /// Seed of the jitter.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Output folder (use /tmp or similar; it can be large).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, Args)]
pub struct CorpusBuiltinArgs {
    /// Directory to write the OBJ files into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct CorpusStatsArgs {
    #[command(flatten)]
    pub corpus: CorpusArg,
    /// Also write stats.md, stats.csv, stats.parquet and faces-histogram.{png,svg} into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print one JSON document (items + summary) instead of the Markdown tables.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, Subcommand)]
pub enum MeshCommand {
    /// Load mesh files and print their counts and load report (JSON Lines with --json).
    Info(MeshInfoArgs),
}

#[derive(Debug, Args)]
pub struct MeshInfoArgs {
    /// Mesh or point files (obj, gltf, glb, ply, stl, npy, npz, xyz, txt, pts); each is reported, in the order given.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print one JSON object per file (JSON Lines) with file, status, format, faces, vertices, report.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Mesh file (obj, gltf, glb, ply, stl, npy) or `builtin:NAME`.
    #[arg(value_name = "MESH")]
    pub mesh: PathBuf,
    /// PNG file to write.
    #[arg(short = 'o', long = "out", value_name = "OUT.png")]
    pub out: PathBuf,
    /// Defects to colour, comma-separated: boundary (red edges), non-manifold (magenta edges, blue
    /// vertices), intersections (orange faces), all, none.
    #[arg(long, value_name = "KINDS", default_value = "none", value_parser = render::DefectKinds::parse_list)]
    pub highlight: render::DefectKinds,
    /// Pixels per square view.
    #[arg(long, value_name = "N", default_value_t = 256, value_parser = clap::value_parser!(u32).range(16..=4096))]
    pub size: u32,
    /// Cameras, left to right: front-3/4, top, back-3/4, front, side.
    #[arg(long, value_name = "V,..", value_delimiter = ',', default_value = "front-3/4,top,back-3/4",
          value_parser = |s: &str| render::View::from_label(s).ok_or_else(|| format!("unknown view {s:?}")))]
    pub views: Vec<render::View>,
    /// Ground-truth mesh to draw above MESH with the same cameras.
    #[arg(long, value_name = "FILE")]
    pub gt: Option<PathBuf>,
    /// Self-intersection semantics for `--highlight intersections`: meshlab or exact.
    #[arg(long, value_name = "MODE", default_value = "meshlab")]
    pub si_mode: metrics::intersection::SiMode,
    /// Self-intersection budget: narrow-phase face-pair tests per mesh before the search stops
    /// (the faces found so far are highlighted and the output says the budget was exceeded).
    #[arg(long, value_name = "N", default_value_t = metrics::intersection::DEFAULT_MAX_PAIRS)]
    pub max_pairs: u64,
    /// Fixed perspective camera instead of orthographic.
    #[arg(long)]
    pub perspective: bool,
    /// Up axis of the model: y (glTF, ShapeNet, Objaverse, the shared corpus) or z (the builtin corpus).
    #[arg(long, value_name = "AXIS", default_value = "y", value_parser = ["y", "z"])]
    pub up: String,
    /// Draw every edge as a thin line.
    #[arg(long)]
    pub wireframe: bool,
    /// Write each view's name in its corner.
    #[arg(long)]
    pub view_labels: bool,
}

/// A preprocessing protocol on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProtocolArg {
    /// Each tokenizer's own authors' preprocessing (parity with published numbers).
    Reference,
    /// One shared preprocessing, so every tokenizer encodes the same faces.
    Common,
}

/// `--protocol` of table1: one protocol or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProtocolsArg {
    /// Only the reference protocol.
    Reference,
    /// Only the common protocol.
    Common,
    /// Reference, then common.
    Both,
}

#[derive(Debug, Args)]
pub struct TokenizeArgs {
    /// Tokenizer name (see `meshbench table1 --help` or the README for the list).
    #[arg(long, value_name = "NAME")]
    pub tokenizer: String,
    /// Preprocessing protocol.
    #[arg(long, value_enum, default_value = "reference")]
    pub protocol: ProtocolArg,
    /// Print one JSON object per mesh (JSON Lines): tokenizer, protocol, faces, faces_input, tokens,
    /// compression_ratio, compression_ratio_input, local_ratio.
    #[arg(long)]
    pub json: bool,
    /// Emit the u token after a shell centre only when it differs (Nautilus/BPT reference quirk off).
    #[arg(long)]
    pub fix_centre_u_quirk: bool,
    /// Write the token dump (tokens, encoded and decoded mesh; see README) of the single MESH to FILE.
    #[arg(long, value_name = "FILE", conflicts_with = "out")]
    pub dump: Option<PathBuf>,
    /// Write one token dump per mesh into DIR as <stem>.<tokenizer>.<protocol>.json.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Mesh files (obj, gltf, glb, ply, stl); each is tokenized, in the order given.
    #[arg(required = true, value_name = "MESH")]
    pub meshes: Vec<PathBuf>,
}

#[derive(Debug, Args)]
pub struct DetokenizeArgs {
    /// Tokenizer whose decoder reads the tokens (default: the file's `tokenizer` field).
    #[arg(long, value_name = "NAME")]
    pub tokenizer: Option<String>,
    /// Token file: the `tokenize --json`/`--dump` output, a golden JSON, or a bare JSON array of ints.
    #[arg(value_name = "TOKENS.json")]
    pub tokens: PathBuf,
    /// Output OBJ (positions are grid bin centres in [-1, 1]).
    #[arg(short = 'o', long = "out", value_name = "OUT.obj")]
    pub out: PathBuf,
    /// Grid levels (default: the file's `levels`, else the tokenizer's levels under the file's protocol).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub levels: Option<u32>,
    /// Protocol the tokens were made under when the file does not say (sets the default levels).
    #[arg(long, value_enum)]
    pub protocol: Option<ProtocolArg>,
}

#[derive(Debug, Args)]
pub struct Table1Args {
    /// Corpus: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long, value_name = "SPEC|DIR", default_value = "builtin")]
    pub corpus: String,
    /// Protocols to run.
    #[arg(long, value_enum, default_value = "both")]
    pub protocol: ProtocolsArg,
    /// Comma-separated tokenizer names [default: all registered].
    #[arg(long, value_name = "A,B,..", value_delimiter = ',')]
    pub tokenizers: Vec<String>,
    /// Output folder (table1.md, rows.csv, rows.parquet, summary.csv, locality.csv, plots).
    #[arg(long, value_name = "DIR", default_value = "reports/table1")]
    pub out: PathBuf,
    /// Also write the machine summary (corpus, meshes, one row per tokenizer × protocol) to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Emit the u token after a shell centre only when it differs (Nautilus/BPT reference quirk off).
    #[arg(long)]
    pub fix_centre_u_quirk: bool,
    /// Keep the run folder (record.json, rows.csv, rows.parquet, locality.csv, timing.json) in DIR, for
    /// `compare`, `baseline save`, `history add` and `dashboard` [default: a scratch folder].
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Tokenizer throughput (1 thread vs all cores), 5,000-face encode time, full Table 1 wall time.
    Tokenize(BenchTokenizeArgs),
    /// Evaluation throughput: self-intersection, topology, CD/HD per mesh (1 thread vs all cores), 500 pairs end to end.
    Eval(BenchEvalArgs),
}

#[derive(Debug, Args)]
pub struct BenchTokenizeArgs {
    /// Corpus: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long, value_name = "SPEC|DIR", default_value = "builtin")]
    pub corpus: String,
    /// Comma-separated tokenizer names [default: all registered].
    #[arg(long, value_name = "A,B,..", value_delimiter = ',')]
    pub tokenizers: Vec<String>,
    /// Timed repetitions of the single-mesh encode (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 51, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// Face count of the single mesh to time (the corpus mesh closest to it is used).
    #[arg(long, value_name = "FACES", default_value_t = 5000)]
    pub target_faces: usize,
    /// Skip the full Table 1 timing.
    #[arg(long)]
    pub no_table1: bool,
    /// Where the timed Table 1 run writes its reports [default: a temporary folder, removed after].
    #[arg(long, value_name = "DIR")]
    pub table1_out: Option<PathBuf>,
    /// Timed passes of the throughput measurement (min / median / max reported).
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    pub passes: u32,
    /// Timed runs of the full Table 1 (min / median / max wall time).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub table1_runs: u32,
    /// Also write `{"table1_wall_s": {min, median, max}, "rows": [{tokenizer, meshes_per_s_1_thread,
    /// meshes_per_s_all, encode_ms_median}]}` to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Mesh files (obj, gltf, glb, ply, stl); each is checked, in the order given (after --corpus).
    #[arg(value_name = "MESH")]
    pub meshes: Vec<PathBuf>,
    /// Also check every mesh of a corpus: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long, value_name = "SPEC|DIR")]
    pub corpus: Option<String>,
    /// Self-intersection semantics: meshlab (PyMeshLab's selection, quirks included) or exact (CGAL).
    #[arg(long, value_name = "MODE", default_value = "meshlab")]
    pub si_mode: metrics::intersection::SiMode,
    #[command(flatten)]
    pub weld: WeldArgs,
    /// One JSON object per mesh (JSON Lines, in order) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// With --json, also list the intersecting face pairs (0-based, after the preparation). Without
    /// it only the faces are searched, with work bounded by the distinct faces (identical faces
    /// grouped, faces known to intersect not tested again).
    #[arg(long, requires = "json")]
    pub pairs: bool,
    /// Self-intersection budget: narrow-phase face-pair tests per mesh before the search stops;
    /// the row then says "budget exceeded" and si_faces is the count so far (recorded in --json
    /// as si_max_pairs / si_candidate_pairs / si_budget_exceeded).
    #[arg(long, value_name = "N", default_value_t = metrics::intersection::DEFAULT_MAX_PAIRS)]
    pub max_pairs: u64,
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// How meshes are prepared before the defect checks (`check`, `eval`).
#[derive(Debug, Args, Clone, Default)]
pub struct WeldArgs {
    /// Vertex merging before counting: exact (merge bit-identical positions, keep every face),
    /// none (the file's own indices), or pymeshlab (PyMeshLab's OBJ load + its
    /// meshing_merge_close_vertices at the default threshold, faces that then repeat an index
    /// dropped).
    #[arg(long, value_name = "MODE", value_parser = ["exact", "none", "pymeshlab"], conflicts_with_all = ["no_weld", "pymeshlab_compat"])]
    pub weld: Option<String>,
    /// Same as --weld none.
    #[arg(long)]
    pub no_weld: bool,
    /// Load like PyMeshLab's OBJ loader: drop faces that repeat a vertex index (reported as
    /// faces_dropped_repeated_index) and do not weld.
    #[arg(long, conflicts_with = "no_weld")]
    pub pymeshlab_compat: bool,
}

impl WeldArgs {
    /// The mode these flags select (default exact).
    pub fn mode(&self) -> metrics::topology::WeldMode {
        use metrics::topology::WeldMode;
        if self.pymeshlab_compat {
            WeldMode::PymeshlabCompat
        } else if self.no_weld {
            WeldMode::None
        } else {
            self.weld.as_deref().map_or(WeldMode::Exact, |w| w.parse().expect("clap restricts the values"))
        }
    }
}

/// The corpus a batch command runs on.
#[derive(Debug, Args)]
pub struct CorpusArg {
    /// Corpus: a spec file (.toml, see datasets-spec/README.md), a directory of mesh files, or
    /// `builtin` [default: builtin].
    #[arg(value_name = "SPEC|DIR")]
    pub corpus: Option<String>,
}

/// Options every batch command accepts.
#[derive(Debug, Args, Clone, Default)]
pub struct BatchArgs {
    /// Run only shard K of N (1-based); an item's shard is a SHA-256 hash of its name, stable across runs.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Never draw a progress bar (it is drawn only when stderr is a terminal anyway).
    #[arg(long)]
    pub no_progress: bool,
}

#[derive(Debug, Subcommand)]
pub enum BaselineCommand {
    /// Copy RUN's record.json, rows.csv, rows.parquet (and locality.csv) to DIR/NAME (replacing an older one).
    Save(BaselineSaveArgs),
}

#[derive(Debug, Args)]
pub struct BaselineSaveArgs {
    /// Run folder written by `meshbench run` or `meshbench merge`.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// Baseline name (a folder name: no '/').
    #[arg(long = "as", value_name = "NAME")]
    pub name: String,
    /// Where baselines live.
    #[arg(long, value_name = "DIR", default_value = "reports/baselines")]
    pub dir: PathBuf,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Run folder (record.json, rows.csv, locality.csv) of `run`, `reproduce`, `table1 --record` or `eval --record`.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// Folder the reports go to (paper-table1/, paper-eval/, paper-protocols/ and summary.md); default: the run folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Baseline folder (reports/baselines/NAME or any run folder).
    #[arg(value_name = "BASELINE")]
    pub baseline: PathBuf,
    /// Run folder to check.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// Meshes listed per metric among those that changed most.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub top: usize,
    /// Also write the comparison as Markdown to FILE.
    #[arg(long, value_name = "FILE")]
    pub markdown: Option<PathBuf>,
    /// Also write the comparison as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Fail on any change beyond tolerance in either direction (every figure strict); without
    /// it only the metrics whose suite tolerance says `strict = true` are.
    #[arg(long)]
    pub strict: bool,
}

#[derive(Debug, Args)]
pub struct DashboardArgs {
    /// Run folders, oldest first (per suite: the first is the baseline, the last the current run).
    #[arg(required_unless_present = "history", conflicts_with = "history", value_name = "RUN")]
    pub runs: Vec<PathBuf>,
    /// A history folder (`meshbench history add`): every figure as a series across its entries.
    #[arg(long, value_name = "HIST")]
    pub history: Option<PathBuf>,
    /// Folder for index.html.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Meshes listed per metric among those that changed most.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub top: usize,
    /// Leave out the eval thumbnails (faster).
    #[arg(long)]
    pub no_thumbnails: bool,
}

#[derive(Debug, Subcommand)]
pub enum HistoryCommand {
    /// Copy RUN (record.json, rows, everything in it) into DIR/<suite>/<date>_<revision>/.
    Add(HistoryAddArgs),
}

#[derive(Debug, Args)]
pub struct HistoryAddArgs {
    /// Run folder written by `meshbench run` or `meshbench merge`.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// The history folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub history: PathBuf,
    /// The entry's date (RFC 3339, e.g. the commit date when back-filling); default: now, UTC.
    #[arg(long, value_name = "DATE")]
    pub date: Option<String>,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard run folders (`meshbench run … --shard K/N`), all N of them, in any order.
    #[arg(required = true, value_name = "SHARD_RUN")]
    pub shards: Vec<PathBuf>,
    /// Merged run folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct PerturbArgs {
    /// Input corpus: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long = "in", value_name = "SPEC|DIR", default_value = "builtin")]
    pub input: String,
    /// Output folder: OUT/<kind>/<stem>.obj per input and kind, plus OUT/injected.csv.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Global seed (each mesh's seed is seed_for(seed, stem)).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Suite file (datasets-spec/suites/*.toml; format in datasets-spec/README.md).
    #[arg(value_name = "SUITE.toml")]
    pub suite: PathBuf,
    /// Run folder (record.json, rows.csv, rows.parquet, locality.csv, summary.md, timing.json) [default: reports/runs/<suite>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run another corpus than the suite's: `builtin`, a spec file or a directory.
    #[arg(long, value_name = "SPEC|DIR")]
    pub corpus: Option<String>,
    /// Run only shard K of N (1-based; by SHA-256 of the mesh name); combine with `meshbench merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Never draw a progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Reports folder: OUT/<suite>/ per suite and OUT/dashboard/index.html.
    #[arg(long, value_name = "DIR", default_value = "reports")]
    pub out: PathBuf,
    /// Folder of suite files (every *.toml in it, by name).
    #[arg(long, value_name = "DIR", default_value = "datasets-spec/suites")]
    pub suites: PathBuf,
    /// Corpus every suite runs on: `builtin`, a spec file or a directory; `suite` keeps each suite's own.
    #[arg(long, value_name = "SPEC|DIR|suite", default_value = "builtin")]
    pub corpus: String,
    /// Never draw a progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

#[derive(Debug, Args)]
pub struct BenchEvalArgs {
    /// Corpus: a spec file (.toml), a directory of mesh files, or `builtin`.
    #[arg(long, value_name = "SPEC|DIR", default_value = "builtin")]
    pub corpus: String,
    /// Timed repetitions per mesh (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 21, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// Pairs of the end-to-end run.
    #[arg(long, value_name = "N", default_value_t = 500)]
    pub pairs: usize,
    /// Skip the Python comparison.
    #[arg(long)]
    pub no_python: bool,
    /// Skip the whole-corpus throughput pass.
    #[arg(long)]
    pub no_corpus: bool,
    /// Fresh processes per mesh and work, each timing its first call (meshbench and PyMeshLab).
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    pub fresh: u32,
    /// Repetitions of the whole-corpus passes and of the end-to-end eval.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    pub passes: u32,
    /// Also write the per-mesh rows as JSON (schema in the module docs / README).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Internal: time the first call of one work (si, si-exact, topo, cdhd) on --fresh-mesh in this process
    /// and print the milliseconds (what the fresh-process column runs).
    #[arg(long, value_name = "WORK", hide = true)]
    pub fresh_one: Option<String>,
    /// Internal: the mesh --fresh-one times.
    #[arg(long, value_name = "FILE", hide = true)]
    pub fresh_mesh: Option<PathBuf>,
    /// Internal: the prediction --fresh-one cdhd compares with --fresh-mesh.
    #[arg(long, value_name = "FILE", hide = true)]
    pub fresh_pred: Option<PathBuf>,
}

impl BatchArgs {
    /// The library's batch options for these flags.
    pub fn options(&self, label: &str) -> BatchOptions {
        BatchOptions { shard: self.shard, progress: !self.no_progress, label: label.to_string() }
    }
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Ground truth: a spec file (.toml), a directory of mesh or point-cloud files, a single mesh
    /// or cloud file (a one-item corpus), or `builtin`.
    #[arg(long, value_name = "SPEC|DIR|FILE")]
    pub gt: Option<String>,
    /// A method's predictions (a folder, or one file), paired with the ground truth by file stem
    /// (repeatable).
    #[arg(long = "pred", value_name = "NAME=DIR|FILE")]
    pub preds: Vec<String>,
    /// Pair list instead of --gt/--pred: CSV with columns method,pred,gt and optionally transform
    /// (9 numbers row-major, or axis letters like xzy, -x) and stem; paths relative to the CSV.
    #[arg(long, value_name = "PAIRS.csv", conflicts_with_all = ["gt", "preds", "shard"])]
    pub pairs: Option<PathBuf>,
    /// The predictions are token files (.json) of this tokenizer; they are decoded first.
    #[arg(long, value_name = "NAME")]
    pub tokenizer: Option<String>,
    /// Report folder (rows.csv, rows.parquet, unpaired.csv, table2.md, tableS1.md, tableS2.md, plots/)
    /// [default: reports/eval, or reports/eval-builtin for the no-argument demo].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also write the machine summary: {"methods":[…],"noise_floor":{…},"rows":[…]}.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Surface samples per prediction (and per mesh ground truth unless --gt-samples).
    #[arg(long, value_name = "N", default_value_t = 1024, value_parser = clap::value_parser!(u64).range(1..))]
    pub samples: u64,
    /// Ground-truth points: N (a denser cloud is subsampled, seeded and independent of point
    /// order) or all [default: --samples, the paper's 1,024-vs-1,024 protocol].
    #[arg(long, value_name = "N|all", value_parser = |s: &str| s.parse::<GtSamples>())]
    pub gt_samples: Option<GtSamples>,
    /// Global seed; each pair's seed is seed_for(seed, ground-truth stem).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Average CD/HD over K seeds (spread in rows.csv: cd_std, hd_std).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub repeats: u64,
    /// Per-mesh normalisation: longest AABB side → 2·0.95 (0.95), 2·0.5 (0.5), 2·1 (1.0), or none.
    #[arg(long, value_enum, default_value = "0.95")]
    pub norm: NormArg,
    /// Box the prediction is normalised on: each (its own, the paper's protocol) or gt (the
    /// ground truth's, so a truncated prediction is not stretched).
    #[arg(long, value_name = "each|gt", default_value = "each",
          value_parser = PossibleValuesParser::new(NormFrame::NAMES).try_map(|s| s.parse::<NormFrame>()))]
    pub norm_frame: NormFrame,
    /// Axis alignment: none, or search (apply the lowest-CD of the 48 signed axis permutations,
    /// found on a coarse seeded sample; recorded in the `align` column).
    #[arg(long, value_name = "none|search", default_value = "none",
          value_parser = PossibleValuesParser::new(AlignMode::NAMES).try_map(|s| s.parse::<AlignMode>()))]
    pub align: AlignMode,
    /// Self-intersection semantics: meshlab (PyMeshLab's selection, quirks included) or exact (CGAL).
    #[arg(long, value_name = "MODE", default_value = "meshlab")]
    pub si_mode: SiMode,
    #[command(flatten)]
    pub weld: WeldArgs,
    /// Member array of .npz files [default: the first array of shape (N, 3..9)].
    #[arg(long, value_name = "NAME")]
    pub npz_key: Option<String>,
    /// Append a paper's published rows to the tables: nautilus or none [default: none, or
    /// nautilus for the no-argument demo].
    #[arg(long, value_name = "nautilus|none", value_parser = ["nautilus", "none"])]
    pub paper_rows: Option<String>,
    /// Missing-parts τ as a fraction of the normalised longest side.
    #[arg(long, value_name = "F", default_value_t = 0.05)]
    pub tau: f64,
    /// Flag a missing part when more than this fraction of ground-truth samples is beyond τ.
    #[arg(long, value_name = "F", default_value_t = 0.02)]
    pub missing_threshold: f64,
    /// User-study CSV (columns question, respondent, method, satisfied): adds the satisfaction rate.
    #[arg(long, value_name = "FILE.csv")]
    pub user_study: Option<PathBuf>,
    /// Write each pair's normalised samples and distances to DIR/<method>/<stem>.json.
    #[arg(long, value_name = "DIR")]
    pub dump_samples: Option<PathBuf>,
    /// Evaluate only the ground truths of shard K of N (by stem).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Never draw the progress bar (it is drawn only when stderr is a terminal anyway).
    #[arg(long)]
    pub no_progress: bool,
    /// Keep the run folder (record.json, rows.csv, rows.parquet, locality.csv, timing.json) in DIR, for
    /// `compare`, `baseline save`, `history add` and `dashboard` [default: a scratch folder].
    /// Not with a --protocol preset.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Score like a peer paper: nautilus (default: Tables 2/S1/S2 as always), bpt,
    /// meshanythingv2, meshrcnn, treemeshgpt (unverified), freemesh, pivotmesh (per-pair CD; the
    /// set metrics are eval-set), or all (every preset and the side-by-side protocols.md). A
    /// preset fixes frame, sampler and count, and metric set; it writes protocol-<name>.md/.json.
    #[arg(long, value_name = "NAME", default_value = "nautilus", value_parser = parse_protocols)]
    pub protocol: ProtocolChoice,
    /// With a preset: aggregate failures the peer's way (BPT's silent drop, MeshAnythingV2's -1
    /// sentinel, Mesh R-CNN's abort) instead of counting and listing them; the report says so.
    #[arg(long)]
    pub peer_failures: bool,
    /// With a preset: samples per mesh instead of each protocol's own count.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub protocol_samples: Option<u64>,
}

/// What `--protocol` names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProtocolChoice {
    /// The default pipeline (the Nautilus paper's Tables 2, S1, S2).
    Nautilus,
    /// One or more presets ([`crate::eval::protocols`]).
    Presets(Vec<metrics::protocol::Protocol>),
}

/// Parses `--protocol`: a protocol name or `all`.
pub fn parse_protocols(s: &str) -> Result<ProtocolChoice, String> {
    use metrics::protocol::Protocol;
    if s.eq_ignore_ascii_case("all") {
        return Ok(ProtocolChoice::Presets(Protocol::ALL.to_vec()));
    }
    match s.parse::<Protocol>().map_err(|e| format!("{e}, or all"))? {
        Protocol::Nautilus => Ok(ProtocolChoice::Nautilus),
        p => Ok(ProtocolChoice::Presets(vec![p])),
    }
}

/// The values `--norm` accepts (a closed list, so that `--norm 7` is a usage error).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum NormArg {
    #[value(name = "0.95")]
    Paper,
    #[value(name = "0.5")]
    Half,
    #[value(name = "1.0")]
    One,
    #[value(name = "none")]
    None,
}

impl NormArg {
    pub fn normalization(self) -> Normalization {
        match self {
            NormArg::Paper => Normalization::LongestSide(2.0 * 0.95),
            NormArg::Half => Normalization::LongestSide(2.0 * 0.5),
            NormArg::One => Normalization::LongestSide(2.0),
            NormArg::None => Normalization::None,
        }
    }
}

#[derive(Debug, Args)]
pub struct EvalPointsArgs {
    /// Protocol: nautilus, bpt, meshanythingv2, meshrcnn, treemeshgpt (unverified), freemesh, pivotmesh.
    #[arg(long, value_name = "NAME", default_value = "nautilus")]
    pub protocol: metrics::protocol::Protocol,
    /// Write {"rows": [{"id": <npz stem>, "protocol": NAME, "metrics": {NAME: value}}]} here
    /// (plus "failed": [{"id", "error"}] when some file could not be scored).
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
    /// Point files (.npz), scored in the order given.
    #[arg(required = true, value_name = "NPZ")]
    pub files: Vec<PathBuf>,
}

#[derive(Debug, Args)]
pub struct EvalSetArgs {
    /// Reference meshes (a directory; every mesh file in it).
    #[arg(long = "ref", value_name = "DIR")]
    pub refs: Option<PathBuf>,
    /// Generated meshes (a directory).
    #[arg(long = "gen", value_name = "DIR")]
    pub generated: Option<PathBuf>,
    /// Set protocol (only pivotmesh: PivotMesh's metric_utils.py, the PointFlow lineage MeshGPT also cites).
    #[arg(long, value_name = "NAME", default_value = "pivotmesh")]
    pub protocol: String,
    /// Use these squared-CD matrices (NPZ with M_rs, M_rr, M_ss) instead of sampling meshes.
    #[arg(long, value_name = "NPZ")]
    pub cd_matrices: Option<PathBuf>,
    /// Surface samples per mesh.
    #[arg(long, value_name = "N", default_value_t = metrics::protocol::pivotmesh::SAMPLES)]
    pub samples: usize,
    /// Seed of the sampling and of the shuffle (the peer's are unseeded).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Write the figures as JSON here.
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn norm_is_a_closed_list() {
        use clap::ValueEnum;
        assert!(NormArg::from_str("7", false).is_err());
        assert_eq!(NormArg::from_str("0.5", false).unwrap().normalization(), metrics::distance::Normalization::LongestSide(1.0));
    }

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_command_and_flag_has_help() {
        fn walk(cmd: &clap::Command, path: &str) {
            for arg in cmd.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                assert!(arg.get_help().is_some(), "{path}: argument {id} has no help");
            }
            for sub in cmd.get_subcommands() {
                if sub.get_name() == "help" {
                    continue;
                }
                assert!(sub.get_about().is_some(), "{path} {}: no about", sub.get_name());
                walk(sub, &format!("{path} {}", sub.get_name()));
            }
        }
        walk(&Cli::command(), "meshbench");
    }

    #[test]
    fn shard_and_threads_parse() {
        let cli = Cli::try_parse_from(["meshbench", "--threads", "3", "corpus", "stats", "x.toml", "--shard", "2/5"])
            .unwrap();
        assert_eq!(cli.threads, Some(3));
        match cli.command {
            Command::Corpus(CorpusCommand::Stats(a)) => {
                assert_eq!(a.batch.shard, Some(Shard { index: 2, count: 5 }));
                assert_eq!(a.corpus.corpus.as_deref(), Some("x.toml"));
            }
            other => panic!("parsed as {other:?}"),
        }
        assert!(Cli::try_parse_from(["meshbench", "corpus", "stats", "--shard", "0/5"]).is_err());
        assert!(Cli::try_parse_from(["meshbench", "corpus", "stats", "--shard", "6/5"]).is_err());
        assert!(Cli::try_parse_from(["meshbench", "--threads", "0", "corpus", "stats"]).is_err());
    }
}
