//! Mesh tokenizers: one scheme per file behind the [`Tokenizer`] trait, looked up by name in
//! [`registry`]. Each scheme has an encoder (quantised mesh → tokens + vertex occurrences) and a
//! decoder (any token stream → the faces it can recover + counts of what it could not use).
//!
//! Protocols: under `reference` a mesh goes through [`Tokenizer::prepare_reference`] (the authors'
//! own normalisation, quantisation and cleanup); under `common` through
//! [`mesh::prep::common_protocol`]. Either way [`Tokenizer::encode`] then applies only the scheme's
//! own ordering rules, so `encode` never drops or adds faces except where its docs say so.

use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};
use serde::{Deserialize, Serialize};

pub use registry::{by_name, names, register, registry, Constructor};

pub mod amt;
pub mod amt_comp;
pub mod coords;
pub mod edgerunner;
pub mod libstdcxx_sort;
pub mod naive;
pub mod registry;
pub mod roundtrip;
pub mod shell;
pub mod nautilus;
pub mod nautilus_rep_only;
pub mod nautilus_comp_only;
pub mod bpt;
pub mod deepmesh;
pub mod deepmesh_reference;
pub mod silksong;
pub mod treemeshgpt;
pub mod meshxl;
pub mod meshxl_reference;
pub mod memo;

pub use memo::EncoderMemo;

/// One token id. Vocabularies are small; ids are whatever the reference code emits.
pub type Token = u32;

/// One appearance of a vertex in the sequence: tokens `start..end` spell vertex `vertex`
/// (an index into [`Encoding::mesh`]'s vertices). Separators and op tokens belong to no occurrence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Occurrence {
    pub vertex: u32,
    pub start: u32,
    pub end: u32,
}

/// The result of encoding one mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Encoding {
    /// The token sequence, without BOS/EOS/condition tokens.
    pub tokens: Vec<Token>,
    /// Every vertex occurrence in sequence order.
    pub occurrences: Vec<Occurrence>,
    /// The mesh exactly as encoded (after the scheme's ordering): occurrences index its vertices,
    /// and its faces are the faces the sequence encodes (`faces_encoded`).
    pub mesh: QuantizedMesh,
}

impl Encoding {
    /// N_encoded: the faces the tokenizer actually encoded.
    pub fn faces_encoded(&self) -> usize {
        self.mesh.faces.len()
    }
}

/// What a decoder recovered from a token stream.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Decoded {
    /// Recovered triangles; vertices are welded by grid coordinate, faces keep decode order.
    pub mesh: QuantizedMesh,
    /// Tokens outside the vocabulary or in a position the grammar does not allow.
    pub invalid_tokens: usize,
    /// Valid tokens that produced no face (a truncated shell or strip, a dangling coordinate).
    pub ignored_tokens: usize,
}

/// Why a mesh could not be encoded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodeError {
    #[error(transparent)]
    Prep(#[from] PrepError),
    #[error("mesh has no faces to encode")]
    Empty,
    #[error("grid has {got} levels, this scheme needs {need}")]
    Levels { got: u32, need: String },
    /// The reference code refuses this mesh (its golden `status` is `rejected: <reason>`); the
    /// reason is the reference's own wording, so Table 1 can count rejections per cause.
    #[error("rejected: {0}")]
    Rejected(String),
    #[error("{0}")]
    Other(String),
}

/// Switches for known quirks of the reference code. Defaults reproduce the reference exactly.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Options {
    /// Nautilus/BPT: the first ring vertex after a shell centre always re-emits its u (block) token
    /// in the reference; `true` emits it only when it differs from the centre's.
    pub fix_centre_u_quirk: bool,
}

/// Per-mesh steps that several tokenizers run identically ([`Tokenizer::shared_steps`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SharedSteps {
    /// `Some(key)`: [`Tokenizer::prepare_reference`] is the same function of the mesh for every
    /// tokenizer declaring this key (the Nautilus-family pipelines are named after their functions
    /// in [`mesh::prep::reference`]).
    pub reference: Option<&'static str>,
    /// `Some(order)`: [`Tokenizer::encode`] first puts its input in
    /// [`order_mesh`](mesh::prep::reference::nautilus::order_mesh)`(m, order)` order, so encoding
    /// that ordered mesh gives the same result as encoding `m` (the ordering is idempotent and
    /// linear on ordered input); a harness may order a prepared mesh once for all such tokenizers.
    pub encode_order: Option<mesh::prep::reference::nautilus::VertexOrder>,
}

/// A tokenization scheme.
pub trait Tokenizer: Send + Sync {
    /// Registry name, e.g. `"nautilus"`.
    fn name(&self) -> &'static str;
    /// One line saying what the scheme is and which reference it reproduces.
    fn description(&self) -> &'static str;
    /// The authors' own preprocessing (the `reference` protocol).
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError>;
    /// Orders and serialises a prepared mesh. Contract: the returned `Encoding::mesh` has exactly
    /// the faces the tokens spell, and `decode(&enc.tokens, levels)` gives them back.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError>;
    /// [`Tokenizer::encode`], taking the steps it shares with other tokenizers from `memo` and
    /// leaving its own there for them ([`EncoderMemo`]). Contract: the same result as
    /// `encode(mesh)` whatever the memo holds. By default `encode`: most schemes share no step.
    fn encode_with_memo(&self, mesh: &QuantizedMesh, memo: &mut EncoderMemo) -> Result<Encoding, EncodeError> {
        let _ = memo;
        self.encode(mesh)
    }
    /// Decodes any token stream (model output included) without panicking.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded;
    /// Whether decoded faces keep the encoded orientation (else only the vertex set is kept).
    fn keeps_orientation(&self) -> bool;

    /// The shared preprocessing (the `common` protocol) for this scheme. Schemes on another grid
    /// than 128 levels override this (and [`Tokenizer::shares_common_protocol`]) and say in their
    /// docs what `common` means for them.
    fn prepare_common(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        mesh::prep::common_protocol(mesh)
    }
    /// `true` when [`Tokenizer::prepare_common`] is exactly [`mesh::prep::common_protocol`], so a
    /// harness may prepare it once per mesh for every such scheme.
    fn shares_common_protocol(&self) -> bool {
        true
    }
    /// The per-mesh steps this tokenizer shares with others of its family ([`SharedSteps`]), so a
    /// harness running several tokenizers on one mesh can do each of them once. By default none.
    fn shared_steps(&self) -> SharedSteps {
        SharedSteps::default()
    }
    /// The ids exactly as the reference emits them (TreeMeshGPT's STOP and EOS are -1 and -2
    /// there, while [`Token`] is unsigned); by default the tokens themselves.
    fn reference_ids(&self, tokens: &[Token]) -> Vec<i64> {
        tokens.iter().map(|&t| i64::from(t)).collect()
    }
    /// The ids the reference's data loader feeds its model (BOS/EOS/offsets added), where that
    /// differs from [`Tokenizer::reference_ids`]; `None` where the loader adds nothing.
    fn model_input_ids(&self, _enc: &Encoding) -> Option<Vec<i64>> {
        None
    }
    /// Whether the reference's training loader would skip this encoding for its size (golden
    /// status `ok_over_limit`): tokenized, counted, but flagged.
    fn over_limit(&self, _enc: &Encoding) -> bool {
        false
    }
    /// The compression ratio as the scheme's own repository defines it, where that differs from
    /// tokens / (9 × faces encoded); `None` where it does not differ.
    fn repo_ratio(&self, _enc: &Encoding) -> Option<f64> {
        None
    }
    /// Whether the reference decoder recovers faces lossily (Silksong): round trips then compare
    /// the edge graph the tokens encode, and the face recovery rate is reported on its own.
    fn lossy_faces(&self) -> bool {
        false
    }
    /// Whether every vertex is emitted exactly once (vertex-once schemes: the local ratio over
    /// repeated occurrences does not apply; see the scheme's docs for the variant that does).
    fn vertex_once(&self) -> bool {
        false
    }
}

