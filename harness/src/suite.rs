//! Suites: one TOML file (`datasets-spec/suites/*.toml`, format in datasets-spec/README.md) names a
//! corpus, what runs on it (tokenizer variants × protocols for a `table1` suite; prediction
//! folders and/or perturbation-demo methods for an `eval` suite), the metrics that become summary
//! figures, and a tolerance per metric for [`crate::compare`].
//!
//! Directions are properties of the metric, not of the suite ([`crate::metric_registry`]): lower is
//! better for compression ratios, distances, defect rates and failure counts; higher for the local
//! ratio and the manifold rates. A suite may only declare tolerances of metrics it reports.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mesh::perturb::Perturbation;
use metrics::intersection::SiMode;
use metrics::pair::PairOptions;
use metrics::topology::WeldMode;
use serde::Deserialize;
use tokenizers::Options;

use crate::eval::pairing::Plan;
use crate::eval::protocols::PresetOptions;
use crate::eval::rows::EvalOptions;
use crate::metric_registry::{metrics, peer_protocol, Part};
pub use crate::metric_registry::{Direction, Tolerance};
use crate::spec::{CorpusSpec, Protocol, SpecError};

/// The `[table1] tokenizers` entry that stands for every registered tokenizer.
pub const ALL_TOKENIZERS: &str = "all";

/// One tokenizer as a suite runs it: a registry name, the label its rows and figures carry
/// (default: the name) and its options.
#[derive(Clone, Debug, PartialEq)]
pub struct TokenizerVariant {
    pub label: String,
    pub tokenizer: String,
    pub options: Options,
}

/// What a `table1` suite measures.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1Suite {
    pub variants: Vec<TokenizerVariant>,
    pub protocols: Vec<Protocol>,
}

impl Table1Suite {
    /// Tokenizers by registry name (every registered one when `names` is empty), each labelled
    /// with its name and run with `options`. Unknown or repeated names are an error naming the
    /// registered ones, as [`crate::table1::Config::new`] words it.
    pub fn of_tokenizers(names: &[String], protocols: Vec<Protocol>, options: Options) -> Result<Table1Suite, String> {
        let config = crate::table1::Config::new(names, protocols, options)?;
        let variants = config
            .tokenizers
            .iter()
            .map(|t| TokenizerVariant { label: t.name().to_string(), tokenizer: t.name().to_string(), options: config.options.clone() })
            .collect();
        Ok(Table1Suite { variants, protocols: config.protocols })
    }
}

/// Where an eval method's predictions come from.
#[derive(Clone, Debug, PartialEq)]
pub enum MethodSource {
    /// Prediction files in a folder (paired with the ground truth by stem); `tokenizer` set for
    /// token-file predictions.
    Dir { dir: PathBuf, tokenizer: Option<String> },
    /// The perturbation demo: each ground truth with a known defect injected
    /// ([`mesh::perturb::apply`], seeded per stem), written as OBJ files under the run folder.
    Perturb { kind: Perturbation, seed: u64 },
    /// Files a command paired itself ([`EvalSuite::plan`]): a pair list's, or predictions made
    /// before the run (the `eval` demo).
    Listed { tokenizer: Option<String> },
}

/// One eval method.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalMethod {
    pub name: String,
    pub source: MethodSource,
}

/// What an `eval` suite measures.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalSuite {
    pub methods: Vec<EvalMethod>,
    /// Samples, seed, SI mode and weld from a suite file (`weld = "exact" | "none" |
    /// "pymeshlab-compat"`), the rest default; every option from `meshbench eval`'s command line.
    pub options: EvalOptions,
    /// Evaluate only the first N meshes of the suite's corpus (corpus order).
    pub limit: Option<usize>,
    /// Set by `meshbench eval`: the pairs it made itself (by stem with its own rules, or from a
    /// pair list), one group per ground truth of the suite's corpus, in its order. The methods
    /// then only name the plan's methods; without it the part pairs the corpus with the methods.
    pub plan: Option<Plan>,
    /// Score every pair with the Nautilus pair metrics (Tables 2, S1, S2): always for a suite
    /// file; `eval --protocol NAME|all` runs only the presets.
    pub pair_metrics: bool,
    /// The peers' protocols each pair is also scored under ([`crate::eval::protocols`]): rows
    /// `method/protocol` with the columns and figures `<protocol>.<metric>`.
    pub peer: Option<PresetOptions>,
}

impl EvalSuite {
    /// The eval options of this part.
    pub fn options(&self) -> EvalOptions {
        self.options.clone()
    }
}

/// What a suite runs: a Table 1 part, an eval part, or both (e.g. the CI suite).
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteKind {
    pub table1: Option<Table1Suite>,
    pub eval: Option<EvalSuite>,
}

impl SuiteKind {
    /// `table1`, `eval` or `table1+eval`.
    pub fn name(&self) -> &'static str {
        match (&self.table1, &self.eval) {
            (Some(_), Some(_)) => "table1+eval",
            (Some(_), None) => "table1",
            _ => "eval",
        }
    }
    /// Every metric the parts present can report, in summary order.
    pub fn known_metrics(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = Vec::new();
        let pair_metrics = self.eval.as_ref().is_some_and(|e| e.pair_metrics);
        let peers = self.eval.as_ref().and_then(|e| e.peer.as_ref()).map_or(&[][..], |p| &p.protocols[..]);
        for (present, part) in [(self.table1.is_some(), Part::Table1), (pair_metrics, Part::Eval), (!peers.is_empty(), Part::Peer)] {
            if present {
                for m in metrics(part) {
                    let other_protocol = part == Part::Peer && peer_protocol(m.name).is_some_and(|p| !peers.contains(&p));
                    if !v.contains(&m.name) && !other_protocol {
                        v.push(m.name);
                    }
                }
            }
        }
        v
    }
}

/// A parsed suite.
#[derive(Clone, Debug, PartialEq)]
pub struct Suite {
    pub name: String,
    pub description: Option<String>,
    /// The suite file, when read from one.
    pub file: Option<PathBuf>,
    /// The `corpus` value as written (`builtin`, or a spec path relative to the suite file).
    pub corpus_arg: String,
    pub corpus: CorpusSpec,
    /// Keep only the first N meshes of the resolved corpus (corpus order), before sharding.
    pub limit: Option<usize>,
    pub kind: SuiteKind,
    /// Metrics reported as summary figures, in order.
    pub metrics: Vec<String>,
    pub tolerances: BTreeMap<String, Tolerance>,
}

impl Suite {
    /// [`Suite::from_file`], with the corpus replaced when `corpus` is given.
    pub fn load(path: &Path, corpus: Option<&str>) -> Result<Suite, SuiteError> {
        let suite = Suite::from_file(path)?;
        match corpus {
            Some(c) => suite.with_corpus(c),
            None => Ok(suite),
        }
    }

    /// The suite a command line describes (`meshbench table1`, `meshbench eval`): no file, every
    /// metric of its parts, default tolerances. The commands run it through [`crate::run::run_suite`]
    /// like any suite file, so their figures are the record's.
    pub fn from_command(name: &str, corpus_arg: &str, corpus: CorpusSpec, kind: SuiteKind) -> Suite {
        let metrics = kind.known_metrics().into_iter().map(String::from).collect();
        Suite {
            name: name.to_string(),
            description: None,
            file: None,
            corpus_arg: corpus_arg.to_string(),
            corpus,
            limit: None,
            kind,
            metrics,
            tolerances: BTreeMap::new(),
        }
    }

    /// The tolerance of `metric` (declared, else [`Tolerance::DEFAULT`]).
    pub fn tolerance(&self, metric: &str) -> Tolerance {
        self.tolerances.get(metric).copied().unwrap_or(Tolerance::DEFAULT)
    }

    /// The same suite on another corpus (what `reproduce --corpus` and `run --corpus` do).
    pub fn with_corpus(mut self, arg: &str) -> Result<Suite, SuiteError> {
        self.corpus = CorpusSpec::from_cli_arg(Some(arg)).map_err(SuiteError::Corpus)?;
        self.corpus_arg = arg.to_string();
        Ok(self)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("cannot read suite {path}: {message}")]
    // The reason is kept as text, not as an error source: `{:#}` chains would print it twice.
    Read { path: PathBuf, message: String },
    #[error("suite {origin}: {message}")]
    Invalid { origin: String, message: String },
    #[error(transparent)]
    Corpus(SpecError),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSuite {
    name: Option<String>,
    description: Option<String>,
    corpus: String,
    limit: Option<usize>,
    metrics: Option<Vec<String>>,
    #[serde(default)]
    tolerance: BTreeMap<String, RawTolerance>,
    table1: Option<RawTable1>,
    eval: Option<RawEval>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable1 {
    tokenizers: Option<Vec<String>>,
    #[serde(default)]
    tokenizer: Vec<RawVariant>,
    protocols: Option<Vec<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEval {
    limit: Option<usize>,
    samples: Option<usize>,
    seed: Option<u64>,
    si_mode: Option<String>,
    weld: Option<String>,
    /// Peer protocols every pair is also scored under (names, or `"all"`).
    peer_protocols: Option<Vec<String>>,
    /// Overrides each peer protocol's own sample count.
    peer_samples: Option<usize>,
    #[serde(default)]
    method: Vec<RawMethod>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTolerance {
    abs: Option<f64>,
    rel: Option<f64>,
    #[serde(default)]
    strict: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVariant {
    name: String,
    label: Option<String>,
    #[serde(default)]
    fix_centre_u_quirk: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMethod {
    name: String,
    dir: Option<String>,
    tokenizer: Option<String>,
    perturb: Option<String>,
    seed: Option<u64>,
}

impl Suite {
    /// Reads and validates a suite file (relative paths are relative to its folder).
    pub fn from_file(path: &Path) -> Result<Suite, SuiteError> {
        let text = std::fs::read_to_string(path).map_err(|e| SuiteError::Read { path: path.to_path_buf(), message: e.to_string() })?;
        let base = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let default_name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let mut suite = Suite::parse(&text, base, &path.display().to_string(), &default_name)?;
        suite.file = Some(path.to_path_buf());
        Ok(suite)
    }

    /// Parses suite text. Contract: every key is known and applies to the kind, every tokenizer is
    /// registered, labels and method names are unique, every metric and tolerance names a metric
    /// of the kind, tolerances are finite and non-negative.
    pub fn parse(text: &str, base_dir: &Path, origin: &str, default_name: &str) -> Result<Suite, SuiteError> {
        let invalid = |message: String| SuiteError::Invalid { origin: origin.to_string(), message };
        let raw: RawSuite = toml::from_str(text).map_err(|e| invalid(e.to_string().trim_end().to_string()))?;
        let corpus = if raw.corpus == "builtin" {
            CorpusSpec::builtin()
        } else {
            let p = base_dir.join(&raw.corpus);
            CorpusSpec::from_file(&p).map_err(SuiteError::Corpus)?
        };
        let table1 = match raw.table1 {
            None => None,
            Some(t) => {
                // `"all"` stands for every registered tokenizer, in registry order, so a suite
                // picks up new schemes without an edit.
                let mut variants: Vec<TokenizerVariant> = t
                    .tokenizers
                    .unwrap_or_default()
                    .into_iter()
                    .flat_map(|n| if n == ALL_TOKENIZERS { tokenizers::names().into_iter().map(String::from).collect() } else { vec![n] })
                    .map(|n| TokenizerVariant { label: n.clone(), tokenizer: n, options: Options::default() })
                    .collect();
                for v in t.tokenizer {
                    variants.push(TokenizerVariant {
                        label: v.label.unwrap_or_else(|| v.name.clone()),
                        tokenizer: v.name,
                        options: Options { fix_centre_u_quirk: v.fix_centre_u_quirk },
                    });
                }
                if variants.is_empty() {
                    return Err(invalid("[table1] needs `tokenizers = [...]` or [[table1.tokenizer]] entries".into()));
                }
                for (i, v) in variants.iter().enumerate() {
                    if tokenizers::by_name(&v.tokenizer, &v.options).is_none() {
                        return Err(invalid(format!(
                            "unknown tokenizer {:?}; registered: {}",
                            v.tokenizer,
                            tokenizers::names().join(", ")
                        )));
                    }
                    if variants[..i].iter().any(|w| w.label == v.label) {
                        return Err(invalid(format!("tokenizer label {:?} is used twice (give one a `label`)", v.label)));
                    }
                    if variants[..i].iter().any(|w| w.tokenizer == v.tokenizer && w.options == v.options) {
                        return Err(invalid(format!("tokenizer {:?} is listed twice with the same options", v.tokenizer)));
                    }
                }
                let protocols = t
                    .protocols
                    .unwrap_or_else(|| vec!["reference".into(), "common".into()])
                    .iter()
                    .map(|p| match p.as_str() {
                        "reference" => Ok(Protocol::Reference),
                        "common" => Ok(Protocol::Common),
                        other => Err(invalid(format!("protocol {other:?}: expected \"reference\" or \"common\""))),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                if protocols.is_empty() {
                    return Err(invalid("`protocols` is empty".into()));
                }
                Some(Table1Suite { variants, protocols })
            }
        };
        let eval = match raw.eval {
            None => None,
            Some(e) => {
                let mut methods = Vec::new();
                for m in e.method {
                    if m.name.is_empty() || m.name.contains(['/', '\\']) {
                        return Err(invalid(format!("method name {:?}: must be non-empty without '/'", m.name)));
                    }
                    if methods.iter().any(|e: &EvalMethod| e.name == m.name) {
                        return Err(invalid(format!("method {:?} is listed twice", m.name)));
                    }
                    let source = match (m.dir, m.perturb) {
                        (Some(dir), None) => {
                            if m.seed.is_some() {
                                return Err(invalid(format!("method {:?}: `seed` applies to `perturb` methods", m.name)));
                            }
                            MethodSource::Dir { dir: base_dir.join(dir), tokenizer: m.tokenizer }
                        }
                        (None, Some(p)) => {
                            if m.tokenizer.is_some() {
                                return Err(invalid(format!("method {:?}: `tokenizer` applies to `dir` methods", m.name)));
                            }
                            let kind = Perturbation::from_name(&p).ok_or_else(|| {
                                let all: Vec<&str> = Perturbation::ALL.iter().map(|k| k.name()).collect();
                                invalid(format!("method {:?}: perturb = {p:?}: expected one of {}", m.name, all.join(", ")))
                            })?;
                            MethodSource::Perturb { kind, seed: m.seed.unwrap_or(0) }
                        }
                        _ => return Err(invalid(format!("method {:?}: give exactly one of `dir` or `perturb`", m.name))),
                    };
                    methods.push(EvalMethod { name: m.name, source });
                }
                if methods.is_empty() {
                    return Err(invalid("[eval] needs [[eval.method]] entries".into()));
                }
                let si_mode = match e.si_mode {
                    Some(s) => s.parse::<SiMode>().map_err(|e| invalid(format!("si_mode: {e}")))?,
                    None => SiMode::Meshlab,
                };
                let samples = e.samples.unwrap_or(metrics::sampling::DEFAULT_SAMPLES);
                if samples == 0 || e.limit == Some(0) {
                    return Err(invalid("[eval] samples and limit must be positive".into()));
                }
                let weld = match e.weld {
                    Some(w) => w.parse::<WeldMode>().map_err(|e| invalid(format!("weld: {e}")))?,
                    None => WeldMode::Exact,
                };
                let pair = PairOptions { samples, si_mode, weld, ..Default::default() };
                let seed = e.seed.unwrap_or(0);
                let peer = match e.peer_protocols {
                    None => {
                        if e.peer_samples.is_some() {
                            return Err(invalid("[eval] peer_samples needs peer_protocols".into()));
                        }
                        None
                    }
                    Some(names) => {
                        let mut protocols = Vec::new();
                        for n in &names {
                            let add: Vec<metrics::protocol::Protocol> = if n == "all" {
                                metrics::protocol::Protocol::ALL.to_vec()
                            } else {
                                vec![n.parse().map_err(|e: String| invalid(format!("peer_protocols: {e}")))?]
                            };
                            for p in add {
                                if protocols.contains(&p) {
                                    return Err(invalid(format!("peer_protocols: {p} is listed twice")));
                                }
                                protocols.push(p);
                            }
                        }
                        if protocols.is_empty() || e.peer_samples == Some(0) {
                            return Err(invalid("[eval] peer_protocols must name a protocol and peer_samples be positive".into()));
                        }
                        Some(PresetOptions {
                            protocols,
                            samples: e.peer_samples,
                            seed,
                            aggregation: metrics::protocol::preset::Aggregation::Counted,
                            load: Default::default(),
                            dump: None,
                        })
                    }
                };
                Some(EvalSuite {
                    methods,
                    options: EvalOptions { pair, seed, ..Default::default() },
                    limit: e.limit,
                    plan: None,
                    pair_metrics: true,
                    peer,
                })
            }
        };
        if table1.is_none() && eval.is_none() {
            return Err(invalid("a suite needs a [table1] or an [eval] section (or both)".into()));
        }
        let kind = SuiteKind { table1, eval };
        if let (Some(t), Some(e)) = (&kind.table1, &kind.eval) {
            for m in &e.methods {
                if t.variants.iter().any(|v| m.name.starts_with(&format!("{}/", v.label)) || m.name == v.label) {
                    return Err(invalid(format!("method {:?} clashes with a tokenizer label", m.name)));
                }
            }
        }
        let known = kind.known_metrics();
        let metrics: Vec<String> = raw.metrics.unwrap_or_else(|| known.iter().map(|s| s.to_string()).collect());
        for m in &metrics {
            if !known.contains(&m.as_str()) {
                return Err(invalid(format!("metric {m:?} is not a {} metric ({})", kind.name(), known.join(", "))));
            }
        }
        let mut tolerances = BTreeMap::new();
        for (metric, t) in raw.tolerance {
            if !metrics.contains(&metric) {
                return Err(invalid(format!("[tolerance.{metric}]: not one of this suite's metrics ({})", metrics.join(", "))));
            }
            let tol = Tolerance { abs: t.abs.unwrap_or(Tolerance::DEFAULT.abs), rel: t.rel.unwrap_or(0.0), strict: t.strict };
            if !(tol.abs.is_finite() && tol.abs >= 0.0 && tol.rel.is_finite() && tol.rel >= 0.0) {
                return Err(invalid(format!("[tolerance.{metric}]: abs and rel must be finite and >= 0")));
            }
            tolerances.insert(metric, tol);
        }
        if raw.limit == Some(0) {
            return Err(invalid("limit must be positive".into()));
        }
        Ok(Suite {
            name: raw.name.unwrap_or_else(|| default_name.to_string()),
            description: raw.description,
            file: None,
            corpus_arg: raw.corpus,
            corpus,
            limit: raw.limit,
            kind,
            metrics,
            tolerances,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Suite, SuiteError> {
        Suite::parse(text, Path::new("."), "test.toml", "test")
    }

    #[test]
    fn table1_suite_with_variants() {
        let s = parse(
            r#"
corpus = "builtin"
metrics = ["local_ratio", "failed"]
[table1]
tokenizers = ["amt"]
protocols = ["reference"]
[[table1.tokenizer]]
name = "nautilus"
label = "nautilus-quirk-fixed"
fix_centre_u_quirk = true
[tolerance.local_ratio]
abs = 0.01
rel = 0.02
"#,
        )
        .unwrap();
        let t = s.kind.table1.as_ref().unwrap();
        assert!(s.kind.eval.is_none());
        assert_eq!(s.kind.name(), "table1");
        assert_eq!(t.variants.len(), 2);
        assert_eq!(t.variants[1].label, "nautilus-quirk-fixed");
        assert!(t.variants[1].options.fix_centre_u_quirk);
        assert_eq!(s.tolerance("local_ratio").allowed(0.5), 0.01 + 0.02 * 0.5);
        assert_eq!(s.tolerance("failed"), Tolerance::DEFAULT);
    }

    #[test]
    fn combined_suite() {
        let s = parse(
            "corpus = \"builtin\"\n[table1]\ntokenizers = [\"amt\"]\n[eval]\nlimit = 4\nsamples = 256\n[[eval.method]]\nname = \"noise\"\nperturb = \"vertex_noise\"\n",
        )
        .unwrap();
        assert_eq!(s.kind.name(), "table1+eval");
        assert_eq!(s.metrics.len(), metrics(Part::Table1).len() + metrics(Part::Eval).len() - 1);
        assert_eq!(s.kind.eval.as_ref().unwrap().limit, Some(4));
    }

    #[test]
    fn peer_protocols_add_their_own_metrics_only() {
        let ev = "corpus = \"builtin\"\n[eval]\npeer_protocols = [\"bpt\"]\npeer_samples = 512\n[[eval.method]]\nname = \"noise\"\nperturb = \"vertex_noise\"\n";
        let s = parse(ev).unwrap();
        let peer = s.kind.eval.as_ref().unwrap().peer.as_ref().unwrap();
        assert_eq!((peer.protocols.clone(), peer.samples), (vec![metrics::protocol::Protocol::Bpt], Some(512)));
        assert!(s.metrics.iter().any(|m| m == "bpt.CD") && s.metrics.iter().any(|m| m == "cd"));
        assert!(!s.metrics.iter().any(|m| m.starts_with("meshrcnn.")), "{:?}", s.metrics);
        let all = parse(&ev.replace("[\"bpt\"]", "[\"all\"]")).unwrap();
        assert_eq!(all.kind.eval.unwrap().peer.unwrap().protocols.len(), 7);
        let without = parse(&ev.replace("peer_protocols = [\"bpt\"]\n", "")).unwrap_err().to_string();
        assert!(without.contains("peer_samples needs peer_protocols"), "{without}");
        let bad = parse(&ev.replace("[\"bpt\"]", "[\"bpt\", \"nope\"]")).unwrap_err().to_string();
        assert!(bad.contains("unknown protocol"), "{bad}");
    }

    #[test]
    fn rejects_bad_suites() {
        let t1 = "corpus = \"builtin\"\n[table1]\n";
        let ev = "corpus = \"builtin\"\n[eval]\n[[eval.method]]\nname = \"x\"\n";
        for (text, needle) in [
            (format!("{t1}tokenizers = [\"nope\"]"), "unknown tokenizer"),
            (format!("{t1}tokenizers = [\"amt\", \"amt\"]"), "twice"),
            (format!("metrics = [\"cd\"]\n{t1}tokenizers = [\"amt\"]"), "not a table1 metric"),
            (format!("metrics = [\"failed\"]\n{t1}tokenizers = [\"amt\"]\n[tolerance.local_ratio]\nabs = 1"), "not one of"),
            (format!("{ev}perturb = \"bogus\""), "expected one of"),
            (ev.to_string(), "exactly one"),
            ("corpus = \"builtin\"\n".to_string(), "needs a [table1]"),
            (format!("{t1}tokenizers = [\"amt\"]\nbogus = 1"), "unknown field"),
        ] {
            let e = parse(&text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn directions() {
        assert_eq!(Direction::Higher.worsening(0.53, 0.49), 0.53 - 0.49);
        assert!(Direction::Lower.worsening(0.2, 0.1) < 0.0);
    }

    #[test]
    fn shipped_suites_parse() {
        let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../datasets-spec/suites"));
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                match Suite::from_file(&path) {
                    Ok(_) => n += 1,
                    // A suite on ../shared parses only where the shared corpus exists.
                    Err(SuiteError::Corpus(e)) => eprintln!("skipping {}: {e}", path.display()),
                    Err(e) => panic!("{e}"),
                }
            }
        }
        assert!(n >= 1, "no suite parsed");
    }
}
