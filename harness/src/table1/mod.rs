//! Table 1 of the Nautilus paper (compression and locality per tokenizer), computed over a corpus.
//!
//! [`run`] streams the corpus through the batch runner in chunks: each mesh is loaded once, then
//! every selected tokenizer × protocol prepares, encodes, decodes and measures it
//! ([`measure::measure_cached`]), a preparation that several tokenizers declare they share being
//! made once per mesh ([`preps`]), the 1-rings of each distinct encoded mesh built once
//! ([`measure::RingCache`]), the encoder steps several tokenizers share run once per mesh
//! ([`EncoderMemo`]) and a tokenizer's second protocol taking the first one's result when
//! both hand its encoder the same mesh; the chunk's per-mesh rows are kept (they are small) and its locality
//! profiles are folded into per-(tokenizer, protocol) histograms, so memory does not grow with the
//! meshes' size, only with the row count. Every (mesh, tokenizer, protocol) yields exactly one
//! [`Row`], `ok`, `rejected: <reason>` (the reference code refuses the mesh: a finding, counted in its
//! own column) or `error: …` (load, preprocessing, encoding or round-trip failure); failures are
//! counted in the summary, never dropped. Results are in corpus order and aggregated sequentially,
//! so outputs are bit-identical whatever the thread count.
//!
//! Corpus figures are **means over meshes of per-mesh values** (over the `ok` rows of that
//! tokenizer × protocol), as tokenizers.md §5.2 specifies for the local ratio.

pub mod anchors;
pub mod dump;
pub mod measure;
pub mod plots;
pub mod preps;
pub mod report;
pub mod summary;

use mesh::prep::Prepared;
use mesh::{Geometry, QuantizedMesh};
use tokenizers::{EncoderMemo, Options, Tokenizer};

use crate::batch::{self, BatchOptions};
use crate::corpus::CorpusItem;
use crate::spec::Protocol;

pub use measure::{Measured, BUDGETS};
pub use summary::{LocalityHistogram, Summary};

/// Meshes per batch-runner call: large enough to keep every core busy, small enough that one
/// chunk's locality profiles stay a few MB.
pub const CHUNK: usize = 256;

/// What to run.
pub struct Config {
    /// Tokenizers, in report order.
    pub tokenizers: Vec<Box<dyn Tokenizer>>,
    pub protocols: Vec<Protocol>,
    pub options: Options,
}

impl Config {
    /// Builds the tokenizers named in `names` (all registered ones when empty). Unknown names are
    /// an error listing the registered ones.
    pub fn new(names: &[String], protocols: Vec<Protocol>, options: Options) -> Result<Config, String> {
        let names: Vec<String> =
            if names.is_empty() { tokenizers::names().into_iter().map(String::from).collect() } else { names.to_vec() };
        let mut toks: Vec<Box<dyn Tokenizer>> = Vec::with_capacity(names.len());
        for n in &names {
            if toks.iter().any(|t| t.name() == n) {
                return Err(format!("tokenizer {n:?} is listed twice"));
            }
            toks.push(by_name_or_err(n, &options)?);
        }
        if protocols.is_empty() {
            return Err("no protocol selected".into());
        }
        Ok(Config { tokenizers: toks, protocols, options })
    }

    /// The (tokenizer index, protocol) pairs in report order: tokenizer-major.
    pub fn combos(&self) -> Vec<(usize, Protocol)> {
        (0..self.tokenizers.len()).flat_map(|t| self.protocols.iter().map(move |&p| (t, p))).collect()
    }
}

/// Table 1 variants (tokenizer name, options) grouped into one [`Config`] per distinct option set,
/// in the order of first appearance (the quirk flag on and off are two configs of one tokenizer).
#[derive(Clone, Debug, PartialEq)]
pub struct OptionSets {
    pub options: Vec<Options>,
    /// Per option set, its tokenizers in variant order.
    pub names: Vec<Vec<String>>,
    /// Per variant: its option set and its position among that set's tokenizers.
    pub where_: Vec<(usize, usize)>,
}

impl OptionSets {
    pub fn of<'a>(variants: impl IntoIterator<Item = (&'a str, &'a Options)>) -> OptionSets {
        let mut sets = OptionSets { options: Vec::new(), names: Vec::new(), where_: Vec::new() };
        for (tokenizer, options) in variants {
            let c = match sets.options.iter().position(|o| o == options) {
                Some(c) => c,
                None => {
                    sets.options.push(options.clone());
                    sets.names.push(Vec::new());
                    sets.options.len() - 1
                }
            };
            sets.names[c].push(tokenizer.to_string());
            sets.where_.push((c, sets.names[c].len() - 1));
        }
        sets
    }
}

/// The registered tokenizer `name`, or an error naming the registered ones.
pub fn by_name_or_err(name: &str, options: &Options) -> Result<Box<dyn Tokenizer>, String> {
    tokenizers::by_name(name, options)
        .ok_or_else(|| format!("unknown tokenizer {name:?}; registered: {}", tokenizers::names().join(", ")))
}

/// One per-mesh row: a (mesh, tokenizer, protocol) with its status and figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub mesh: String,
    pub tokenizer: String,
    pub protocol: Protocol,
    /// Faces of the mesh as loaded (`None` when it did not load).
    pub faces_input: Option<usize>,
    /// `Ok(measured)` or the error; a failed round trip is an error that still carries its figures.
    pub result: Result<Measured, RowError>,
}

/// Why a row is not `ok`.
#[derive(Clone, Debug, PartialEq)]
pub struct RowError {
    pub message: String,
    /// Figures measured before the failure (a failed round trip has them all).
    pub measured: Option<Measured>,
    /// The reference code refuses this mesh (`message` is its reason): a finding counted in the
    /// tokenizer's *rejected* column, not a harness failure.
    pub rejected: bool,
}

impl RowError {
    /// A failure with nothing measured.
    pub fn failed(message: String) -> RowError {
        RowError { message, measured: None, rejected: false }
    }
}

impl Row {
    /// `"ok"`, `"rejected: <reason>"` (the reference refuses the mesh) or `"error: <message>"`.
    /// Over-limit meshes are `ok` (their `over_limit` column says so).
    pub fn status(&self) -> String {
        match &self.result {
            Ok(_) => "ok".into(),
            Err(e) if e.rejected => format!("rejected: {}", e.message),
            Err(e) => format!("error: {}", e.message),
        }
    }
    /// Whether the reference code refused the mesh.
    pub fn rejected(&self) -> bool {
        matches!(&self.result, Err(e) if e.rejected)
    }
    /// Whether the row failed (an error other than a reference rejection).
    pub fn failed(&self) -> bool {
        matches!(&self.result, Err(e) if !e.rejected)
    }
    /// Figures of the row whether or not it failed (`None` when nothing was measured).
    pub fn figures(&self) -> Option<&Measured> {
        match &self.result {
            Ok(m) => Some(m),
            Err(e) => e.measured.as_ref(),
        }
    }
    pub fn ok(&self) -> Option<&Measured> {
        self.result.as_ref().ok()
    }
}

/// The whole run: rows in corpus order (mesh-major, then [`Config::combos`] order), one summary
/// per combo, and the folded locality histograms.
#[derive(Clone, Debug)]
pub struct Table1Run {
    pub meshes: usize,
    pub combos: Vec<(String, Protocol)>,
    pub rows: Vec<Row>,
    pub locality: Vec<LocalityHistogram>,
}

impl Table1Run {
    /// Rows of combo `c` (index into [`Table1Run::combos`]).
    pub fn combo_rows(&self, c: usize) -> impl Iterator<Item = &Row> {
        let n = self.combos.len();
        self.rows.iter().skip(c).step_by(n.max(1))
    }

    /// Appends the run of the next meshes with the same config (rows stay mesh by mesh, the
    /// locality histograms add up): the chunks of a suite run make the run of the whole corpus.
    pub fn append(&mut self, next: Table1Run) {
        debug_assert_eq!(self.combos, next.combos);
        self.meshes += next.meshes;
        self.rows.extend(next.rows);
        for (h, n) in self.locality.iter_mut().zip(&next.locality) {
            h.merge(n);
        }
    }
}

/// Measures every (mesh, tokenizer, protocol) of `items` (module docs for the contract).
pub fn run(items: &[CorpusItem], config: &Config, batch: &BatchOptions) -> Table1Run {
    let combos = config.combos();
    let names: Vec<(String, Protocol)> =
        combos.iter().map(|&(t, p)| (config.tokenizers[t].name().to_string(), p)).collect();
    let mut locality: Vec<LocalityHistogram> = names.iter().map(|_| LocalityHistogram::default()).collect();
    let mut rows = Vec::new();
    let mut meshes = 0;
    for chunk in items.chunks(CHUNK) {
        let outcomes = batch::run(chunk, batch, |item| Ok(measure_item(item, config, &combos)));
        for outcome in outcomes {
            meshes += 1;
            // measure_item never fails as a whole; a panic inside it does, and becomes an error on
            // every row of the mesh.
            let per_combo = match outcome.result {
                Ok(v) => v,
                Err(message) => combos
                    .iter()
                    .map(|_| (None, Err(RowError::failed(message.clone()))))
                    .collect(),
            };
            for (c, (faces_input, mut result)) in per_combo.into_iter().enumerate() {
                // Profiles of ok rows are folded into the histogram; rows do not keep them.
                match &mut result {
                    Ok(m) => {
                        locality[c].add(&m.locality);
                        m.locality = Vec::new();
                    }
                    Err(RowError { measured: Some(m), .. }) => m.locality = Vec::new(),
                    Err(_) => {}
                }
                rows.push(Row {
                    mesh: outcome.name.clone(),
                    tokenizer: names[c].0.clone(),
                    protocol: names[c].1,
                    faces_input,
                    result,
                });
            }
        }
    }
    Table1Run { meshes, combos: names, rows, locality }
}

type ComboResult = (Option<usize>, Result<Measured, RowError>);

// A failed round trip keeps its figures in the error; rows are built once per combo, so the
// large `Err` costs nothing worth boxing.
#[allow(clippy::result_large_err)]
/// Loads one item and measures it for every combo. Never fails as a whole: a load failure is an
/// error on each combo.
fn measure_item(item: &CorpusItem, config: &Config, combos: &[(usize, Protocol)]) -> Vec<ComboResult> {
    let err = RowError::failed;
    let mesh = match item.load() {
        Ok(loaded) => match loaded.geometry {
            Geometry::Mesh(m) => m,
            Geometry::Points(_) => {
                return combos.iter().map(|_| (None, Err(err("file holds points, not a mesh".into())))).collect()
            }
        },
        Err(e) => return combos.iter().map(|_| (None, Err(err(e.clone())))).collect(),
    };
    let faces_input = mesh.faces.len();
    let mut preps = preps::MeshPreps::new(&mesh);
    let mut rings = measure::RingCache::default();
    let mut memo = EncoderMemo::default();
    // A combo's result is a function of its tokenizer and the mesh handed to its encoder (plus
    // `faces_input`, the same for every combo), so a protocol whose preparation equals one already
    // measured for the same tokenizer takes that result: naive's two protocols always agree, and
    // on the shared corpus the Nautilus family's do for about two meshes in three (Silksong's and
    // TreeMeshGPT's quantise differently, so never). Kept: (tokenizer, the mesh its encoder got,
    // index of the result).
    let mut encoded_meshes: Vec<(usize, QuantizedMesh, usize)> = Vec::new();
    let mut out: Vec<ComboResult> = Vec::with_capacity(combos.len());
    for (k, &(t, protocol)) in combos.iter().enumerate() {
        let tok = config.tokenizers[t].as_ref();
        let result = match preps.get(tok, protocol) {
            Err(e) => Err(err(e)),
            Ok(p) => match encoded_meshes.iter().find(|(u, m, _)| *u == t && *m == p.mesh) {
                Some(&(_, _, i)) => out[i].1.clone(),
                None => {
                    if combos[k + 1..].iter().any(|&(u, _)| u == t) {
                        encoded_meshes.push((t, p.mesh.clone(), out.len()));
                    }
                    encode_and_measure(tok, &p, faces_input, &mut memo, &mut rings)
                }
            },
        };
        out.push((Some(faces_input), result));
    }
    out
}

/// One combo's result from its prepared mesh: encode, then measure (round trip included).
#[allow(clippy::result_large_err)]
fn encode_and_measure(
    tok: &dyn Tokenizer,
    prepared: &Prepared,
    faces_input: usize,
    memo: &mut EncoderMemo,
    rings: &mut measure::RingCache,
) -> Result<Measured, RowError> {
    let enc = measure::encode_or_reject(tok, prepared, memo).map_err(|e| match e {
        measure::EncodeFailure::Rejected(reason) => RowError { message: reason, measured: None, rejected: true },
        measure::EncodeFailure::Failed(message) => RowError::failed(message),
    })?;
    let m = measure::measure_cached(tok, &enc, faces_input, rings);
    // A lossy reference decoder (Silksong) does not give every edge graph back either (its
    // goldens' `roundtrip_edges_match`): a finding in the round_trip column, not a harness
    // failure. For every other scheme a failed round trip is one.
    if m.round_trip || tok.lossy_faces() {
        Ok(m)
    } else {
        Err(RowError { message: measure::round_trip_error(&m), measured: Some(m), rejected: false })
    }
}
