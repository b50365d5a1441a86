//! `tokenizers`, `tokenize`, `tokenize_many`, `detokenize` and the `Encoding` class.
//!
//! A tokenization here is the same work `meshbench tokenize` does per mesh: the protocol's
//! preprocessing, the scheme's encoder, the round-trip decode and the sequence figures of
//! `tokenize --json` (compression ratios against the encoded and the input faces, `tok_occ`
//! local ratio, window 100), with the same error messages.

use std::fmt;

use ::tokenizers::{Encoding as RustEncoding, Options, Token, Tokenizer};
use mesh::prep::Prepared;
use mesh::Mesh;
use metrics::sequence::{self, DEFAULT_WINDOW};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::geometry::{self, Source};
use crate::{arrays, batch, MeshbenchError};

/// `reference` (each tokenizer's own preprocessing) or `common` (the shared one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Protocol {
    Reference,
    Common,
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Protocol::Reference => "reference",
            Protocol::Common => "common",
        })
    }
}

pub fn protocol(s: &str) -> PyResult<Protocol> {
    match s {
        "reference" => Ok(Protocol::Reference),
        "common" => Ok(Protocol::Common),
        other => Err(MeshbenchError::new_err(format!(
            "unknown protocol {other:?} (expected reference or common)"
        ))),
    }
}

/// The tokenizer called `name`, with the CLI's message when there is none.
pub fn tokenizer(name: &str, fix_centre_u_quirk: bool) -> PyResult<Box<dyn Tokenizer>> {
    ::tokenizers::by_name(name, &Options { fix_centre_u_quirk }).ok_or_else(|| {
        MeshbenchError::new_err(format!(
            "unknown tokenizer {name:?}; registered: {}",
            ::tokenizers::names().join(", ")
        ))
    })
}

/// Everything one tokenization gives (Rust side, built off the GIL).
pub struct Tokenized {
    tokenizer: &'static str,
    protocol: Protocol,
    enc: RustEncoding,
    faces_input: usize,
    compression_ratio: Option<f64>,
    compression_ratio_input: Option<f64>,
    local_ratio: Option<f64>,
    round_trip: bool,
    reference_ids: Vec<i64>,
    model_input_ids: Option<Vec<i64>>,
    /// What `tokenize --json` prints as `model_input_ids` (the hook, where the loader adds ids).
    json_model_ids: Option<Vec<i64>>,
    over_limit: bool,
    repo_ratio: Option<f64>,
}

fn prepare(tok: &dyn Tokenizer, mesh: &Mesh, protocol: Protocol) -> Result<Prepared, String> {
    match protocol {
        Protocol::Reference => tok.prepare_reference(mesh),
        Protocol::Common => tok.prepare_common(mesh),
    }
    .map_err(|e| format!("{protocol} preprocessing: {e}"))
}

/// One mesh through `tok` under `protocol` (module docs). `model_input` also computes the ids
/// the reference's data loader feeds its model.
pub fn tokenize_mesh(
    tok: &dyn Tokenizer,
    mesh: &Mesh,
    protocol: Protocol,
    model_input: bool,
) -> Result<Tokenized, String> {
    let prepared = prepare(tok, mesh, protocol)?;
    let enc = tok
        .encode(&prepared.mesh)
        .map_err(|e| format!("{} encode: {e}", tok.name()))?;
    let tokens = enc.tokens.len();
    let decoded = tok.decode(&enc.tokens, enc.mesh.levels);
    let round_trip =
        ::tokenizers::roundtrip::same_faces(&decoded.mesh, &enc.mesh, tok.keeps_orientation());
    let locality = sequence::sequence_locality(&enc, DEFAULT_WINDOW);
    Ok(Tokenized {
        tokenizer: tok.name(),
        protocol,
        faces_input: mesh.faces.len(),
        compression_ratio: sequence::compression_ratio(tokens, enc.faces_encoded()),
        compression_ratio_input: sequence::compression_ratio(tokens, mesh.faces.len()),
        local_ratio: locality.variants.map(|v| v.tok_occ),
        round_trip,
        reference_ids: tok.reference_ids(&enc.tokens),
        model_input_ids: if model_input {
            Some(
                tok.model_input_ids(&enc)
                    .unwrap_or_else(|| tok.reference_ids(&enc.tokens)),
            )
        } else {
            None
        },
        json_model_ids: tok.model_input_ids(&enc),
        over_limit: tok.over_limit(&enc),
        repo_ratio: tok.repo_ratio(&enc),
        enc,
    })
}

/// One tokenized mesh. ``tokens`` is the scheme's token sequence (uint32; what
/// :func:`detokenize` reads; no BOS/EOS/condition tokens); ``n_faces`` the faces it encodes
/// (after the protocol's preprocessing), ``n_faces_input`` the faces as given;
/// ``compression_ratio`` = tokens / (9 · n_faces), ``compression_ratio_input`` = tokens /
/// (9 · n_faces_input); ``local_ratio`` the ``tok_occ`` local ratio (window 100);
/// ``processed_vertices`` (V, 3) int64 grid coordinates in ``0..levels`` and
/// ``processed_faces`` (n_faces, 3) int64: the mesh exactly as encoded. ``occurrences``
/// (K, 3) int64 rows ``(vertex, token_start, token_end)``: where each vertex appears.
/// ``reference_ids`` (int64) are the ids as the reference code emits them (TreeMeshGPT's STOP
/// and EOS are negative there); ``model_input_ids`` (int64, with ``model_input=True``) the ids
/// the reference's data loader feeds its model (BOS/EOS/offsets added where it adds them).
#[pyclass(module = "meshbench", frozen)]
pub struct Encoding {
    #[pyo3(get)]
    tokenizer: String,
    #[pyo3(get)]
    protocol: String,
    #[pyo3(get)]
    levels: u32,
    #[pyo3(get)]
    n_faces: usize,
    #[pyo3(get)]
    n_faces_input: usize,
    #[pyo3(get)]
    n_tokens: usize,
    #[pyo3(get)]
    compression_ratio: Option<f64>,
    #[pyo3(get)]
    compression_ratio_input: Option<f64>,
    #[pyo3(get)]
    local_ratio: Option<f64>,
    /// decode(tokens) gives back exactly the encoded faces (multiset; orientation where kept).
    #[pyo3(get)]
    round_trip: bool,
    /// The reference's training loader would skip this sequence for its size.
    #[pyo3(get)]
    over_limit: bool,
    /// The compression ratio as the scheme's own repository defines it, where that differs.
    #[pyo3(get)]
    repo_ratio: Option<f64>,
    tokens: Py<PyAny>,
    processed_vertices: Py<PyAny>,
    processed_faces: Py<PyAny>,
    occurrences: Py<PyAny>,
    reference_ids: Py<PyAny>,
    model_input_ids: Py<PyAny>,
    json_tokens: Vec<i64>,
    json_model_ids: Option<Vec<i64>>,
}

#[pymethods]
impl Encoding {
    /// uint32 token sequence (no BOS/EOS).
    #[getter]
    fn tokens(&self, py: Python<'_>) -> Py<PyAny> {
        self.tokens.clone_ref(py)
    }
    #[getter]
    fn processed_vertices(&self, py: Python<'_>) -> Py<PyAny> {
        self.processed_vertices.clone_ref(py)
    }
    #[getter]
    fn processed_faces(&self, py: Python<'_>) -> Py<PyAny> {
        self.processed_faces.clone_ref(py)
    }
    #[getter]
    fn occurrences(&self, py: Python<'_>) -> Py<PyAny> {
        self.occurrences.clone_ref(py)
    }
    #[getter]
    fn reference_ids(&self, py: Python<'_>) -> Py<PyAny> {
        self.reference_ids.clone_ref(py)
    }
    /// int64 ids the reference's loader feeds its model, or None unless ``model_input=True``.
    #[getter]
    fn model_input_ids(&self, py: Python<'_>) -> Py<PyAny> {
        self.model_input_ids.clone_ref(py)
    }
    fn __len__(&self) -> usize {
        self.n_tokens
    }
    /// The ``meshbench tokenize --json`` record of this encoding (same keys, same values).
    fn to_json(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let d = PyDict::new(py);
        d.set_item("tokenizer", &self.tokenizer)?;
        d.set_item("protocol", &self.protocol)?;
        d.set_item("faces", self.n_faces)?;
        d.set_item("faces_input", self.n_faces_input)?;
        d.set_item("tokens", self.json_tokens.clone())?;
        if let Some(ids) = &self.json_model_ids {
            d.set_item("model_input_ids", ids.clone())?;
        }
        d.set_item("compression_ratio", self.compression_ratio)?;
        d.set_item("compression_ratio_input", self.compression_ratio_input)?;
        d.set_item("local_ratio", self.local_ratio)?;
        Ok(d.into_any().unbind())
    }
    fn __repr__(&self) -> String {
        format!(
            "meshbench.Encoding(tokenizer={:?}, protocol={:?}, n_tokens={}, n_faces={}, compression_ratio={:?})",
            self.tokenizer, self.protocol, self.n_tokens, self.n_faces, self.compression_ratio
        )
    }
}

impl Tokenized {
    pub fn into_py(self, py: Python<'_>) -> PyResult<Encoding> {
        let occ: Vec<[u32; 3]> = self
            .enc
            .occurrences
            .iter()
            .map(|o| [o.vertex, o.start, o.end])
            .collect();
        Ok(Encoding {
            tokenizer: self.tokenizer.to_string(),
            protocol: self.protocol.to_string(),
            levels: self.enc.mesh.levels,
            n_faces: self.enc.faces_encoded(),
            n_faces_input: self.faces_input,
            n_tokens: self.enc.tokens.len(),
            compression_ratio: self.compression_ratio,
            compression_ratio_input: self.compression_ratio_input,
            local_ratio: self.local_ratio,
            round_trip: self.round_trip,
            over_limit: self.over_limit,
            repo_ratio: self.repo_ratio,
            processed_vertices: arrays::i64_rows(py, &self.enc.mesh.vertices)?,
            processed_faces: arrays::i64_rows(py, &self.enc.mesh.faces)?,
            occurrences: arrays::i64_rows(py, &occ)?,
            json_tokens: self.reference_ids.clone(),
            json_model_ids: self.json_model_ids,
            reference_ids: arrays::i64_vec(py, self.reference_ids)?,
            model_input_ids: match self.model_input_ids {
                Some(ids) => arrays::i64_vec(py, ids)?,
                None => py.None(),
            },
            tokens: arrays::u32_vec(py, self.enc.tokens)?,
        })
    }
}

/// Names of every registered tokenizer, in the order reports list them (``meshbench``'s
/// registry: new schemes appear here without any change to the Python package).
#[pyfunction(name = "tokenizers")]
pub fn tokenizer_names() -> Vec<&'static str> {
    ::tokenizers::names()
}

/// One line per tokenizer: what the scheme is and which reference it reproduces.
#[pyfunction]
pub fn describe_tokenizers() -> Vec<(&'static str, &'static str)> {
    ::tokenizers::registry()
        .iter()
        .map(|(name, make)| (*name, make(&Options::default()).description()))
        .collect()
}

fn run_one(
    tok: &dyn Tokenizer,
    src: &Source,
    protocol: Protocol,
    model_input: bool,
) -> Result<Tokenized, String> {
    let mesh = src.mesh().map_err(|e| {
        if matches!(src, Source::Path(_)) {
            "file holds points, not a mesh".to_string()
        } else {
            e
        }
    })?;
    tokenize_mesh(tok, &mesh, protocol, model_input)
}

/// Tokenizes one mesh with a registered scheme (see :func:`tokenizers`).
///
/// The mesh is ``(vertices, faces)`` arrays (float64 (V, 3), float32 accepted; integer (F, 3)
/// of any integer dtype), or a :class:`Mesh` / a path as the first argument.
/// ``protocol="reference"`` applies the tokenizer authors' own normalisation, quantisation and
/// cleanup (bit-exact with their code); ``"common"`` one shared preprocessing for all.
///
/// Returns an :class:`Encoding`: ``.tokens`` is the uint32 token sequence of the scheme — for
/// Nautilus, per shell a centre (u + 3072, v) pair then ring vertices as (u, v) or v alone,
/// u = s // 2048 and v = s % 2048 + 1024 with s = x·128² + y·128 + z; for AMT x, y, z per vertex
/// with 128 = ``&``; for EdgeRunner L = 0, R = 1, BOM = 2, coordinate + 3; BOS/EOS and
/// condition tokens are never included (``model_input=True`` adds ``.model_input_ids``, the ids
/// each reference's data loader feeds its model). The figures are those of
/// ``meshbench tokenize --json`` (``Encoding.to_json()`` gives that record).
///
/// Raises ``meshbench.MeshbenchError`` (a ``ValueError``) for bad arrays and for meshes the
/// protocol or scheme rejects, with the CLI's message.
#[pyfunction]
#[pyo3(signature = (vertices, faces=None, tokenizer="nautilus", protocol="reference", model_input=false, fix_centre_u_quirk=false))]
pub fn tokenize(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    tokenizer: &str,
    protocol: &str,
    model_input: bool,
    fix_centre_u_quirk: bool,
) -> PyResult<Encoding> {
    let src = geometry::mesh_args(vertices, faces)?;
    let tok = self::tokenizer(tokenizer, fix_centre_u_quirk)?;
    let protocol = self::protocol(protocol)?;
    let out = py.detach(|| {
        crate::guard(|| {
            run_one(tok.as_ref(), &src, protocol, model_input)
                .map_err(|e| batch::with_label(&src, e))
        })
    })?;
    out.into_py(py)
}

/// :func:`tokenize` over many meshes in parallel, off the GIL: ``meshes`` is a list of
/// :class:`Mesh`, ``(vertices, faces)`` tuples or paths (paths are loaded in the worker
/// threads). Returns the encodings in input order, identical whatever ``threads`` is
/// (default: one per core; a local pool, the global one is untouched).
///
/// ``on_error="raise"`` (default) raises for the first failing item (its index and message);
/// ``"return"`` puts a ``MeshbenchError`` instance in that item's place and goes on.
#[pyfunction]
#[pyo3(signature = (meshes, tokenizer="nautilus", protocol="reference", model_input=false, fix_centre_u_quirk=false, threads=None, on_error="raise"))]
#[allow(clippy::too_many_arguments)]
pub fn tokenize_many(
    py: Python<'_>,
    meshes: &Bound<'_, PyAny>,
    tokenizer: &str,
    protocol: &str,
    model_input: bool,
    fix_centre_u_quirk: bool,
    threads: Option<usize>,
    on_error: &str,
) -> PyResult<Vec<Py<PyAny>>> {
    let sources = batch::sources(meshes)?;
    let tok = self::tokenizer(tokenizer, fix_centre_u_quirk)?;
    let protocol = self::protocol(protocol)?;
    let mode = batch::OnError::parse(on_error)?;
    let tok_ref = tok.as_ref();
    let results = py.detach(|| {
        batch::run(&sources, threads, |src| {
            run_one(tok_ref, src, protocol, model_input)
        })
    })?;
    batch::collect(py, results, mode, |py, t| {
        Ok(Py::new(py, t.into_py(py)?)?.into_any())
    })
}

/// Grid levels `tok` writes under `protocol` (the CLI's rule: the reference pipeline applied to a
/// unit tetrahedron, so no table of names can drift from the tokenizers).
fn protocol_levels(tok: &dyn Tokenizer, protocol: Protocol) -> Option<u32> {
    let tet = Mesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        faces: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    };
    match protocol {
        Protocol::Reference => tok.prepare_reference(&tet).ok().map(|p| p.mesh.levels),
        Protocol::Common => tok.prepare_common(&tet).ok().map(|p| p.mesh.levels),
    }
}

/// Decodes any token stream (a model's output included; it never fails on bad tokens) with a
/// registered scheme. ``tokens`` is a 1-D integer array or list; entries outside
/// ``0..=2**32-1`` are counted as ``non_u32_entries`` and decoded as invalid tokens.
/// ``levels`` defaults to the grid of the tokenizer under ``protocol`` (128, or 512 for
/// EdgeRunner's reference protocol).
///
/// Returns ``(vertices, faces, report)``: float64 (V, 3) bin centres in [-1, 1] (what
/// ``meshbench detokenize`` writes), int64 (F, 3), and a dict with ``tokenizer``, ``levels``,
/// ``tokens``, ``faces``, ``vertices``, ``invalid_tokens`` (outside the vocabulary or where the
/// grammar does not allow them), ``ignored_tokens`` (valid but producing no face) and
/// ``non_u32_entries``. The tuple can be passed to :func:`evaluate` as the prediction.
#[pyfunction]
#[pyo3(signature = (tokens, tokenizer="nautilus", protocol="reference", levels=None))]
pub fn detokenize(
    py: Python<'_>,
    tokens: &Bound<'_, PyAny>,
    tokenizer: &str,
    protocol: &str,
    levels: Option<u32>,
) -> PyResult<(Py<PyAny>, Py<PyAny>, Py<PyAny>)> {
    let (stream, not_u32): (Vec<Token>, usize) = arrays::token_stream(tokens)?;
    let tok = self::tokenizer(tokenizer, false)?;
    let protocol = self::protocol(protocol)?;
    let levels = match levels {
        Some(0) => return Err(MeshbenchError::new_err("levels must be positive")),
        Some(l) => l,
        None => protocol_levels(tok.as_ref(), protocol).ok_or_else(|| {
            MeshbenchError::new_err(format!(
                "cannot tell the grid levels of {tokenizer}; pass levels="
            ))
        })?,
    };
    let tok_ref = tok.as_ref();
    let decoded = py.detach(|| crate::guard(|| Ok(tok_ref.decode(&stream, levels))))?;
    let out = decoded.mesh.dequantize(-1.0, 1.0);
    let report = PyDict::new(py);
    report.set_item("tokenizer", tok.name())?;
    report.set_item("levels", levels)?;
    report.set_item("tokens", stream.len())?;
    report.set_item("faces", decoded.mesh.faces.len())?;
    report.set_item("vertices", decoded.mesh.vertices.len())?;
    report.set_item("invalid_tokens", decoded.invalid_tokens)?;
    report.set_item("ignored_tokens", decoded.ignored_tokens)?;
    report.set_item("non_u32_entries", not_u32)?;
    Ok((
        arrays::f64_rows(py, &out.positions)?,
        arrays::i64_rows(py, &out.faces)?,
        report.into_any().unbind(),
    ))
}
