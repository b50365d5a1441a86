//! What `tokenize` prints and writes, and what `detokenize` reads.
//!
//! * [`TokenizeJson`] — `tokenize --json`: exactly `tokenizer, protocol, faces, faces_input, tokens,
//!   compression_ratio, compression_ratio_input, local_ratio` (`faces` = faces encoded; `tokens` =
//!   the ids as the reference emits them, [`tokenizers::Tokenizer::reference_ids`]), plus
//!   `model_input_ids` (BOS/EOS/offsets as the reference's loader adds them) for the schemes whose
//!   [`tokenizers::Tokenizer::model_input_ids`] gives some.
//! * [`TokenDump`] — `tokenize --dump FILE` / `--out DIR`: everything an independent re-derivation
//!   needs (python-checks, issue 5): the tokens, the grid, the mesh exactly as encoded, and the mesh
//!   the harness's decoder got back, so `len(tokens) / (9 · len(decoded faces))` and the round trip
//!   (multiset of corner-coordinate triangles) can be recomputed with a few lines of numpy.
//! * [`parse_tokens`] — `detokenize` input: a bare JSON array of integers, or an object with a
//!   `tokens` (or golden `codes`) array, optionally `levels`, `protocol`, `tokenizer`.

use mesh::QuantizedMesh;
use serde::Serialize;
use tokenizers::{Decoded, Encoding, Token};

use super::Measured;
use crate::spec::Protocol;

/// `tokenize --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TokenizeJson<'a> {
    pub tokenizer: &'a str,
    pub protocol: String,
    /// N_encoded.
    pub faces: usize,
    pub faces_input: usize,
    /// The ids exactly as the reference emits them (signed: TreeMeshGPT's STOP/EOS are -1/-2).
    pub tokens: Vec<i64>,
    /// What the reference's loader feeds the model, where it adds BOS/EOS/offsets.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_input_ids: Option<Vec<i64>>,
    pub compression_ratio: Option<f64>,
    pub compression_ratio_input: Option<f64>,
    /// `tok_occ`, window 100.
    pub local_ratio: Option<f64>,
}

impl<'a> TokenizeJson<'a> {
    pub fn new(tok: &'a dyn tokenizers::Tokenizer, protocol: Protocol, enc: &Encoding, m: &Measured) -> Self {
        TokenizeJson {
            tokenizer: tok.name(),
            protocol: protocol.to_string(),
            faces: m.faces_encoded,
            faces_input: m.faces_input,
            tokens: tok.reference_ids(&enc.tokens),
            model_input_ids: tok.model_input_ids(enc),
            compression_ratio: m.compression_ratio,
            compression_ratio_input: m.compression_ratio_input,
            local_ratio: m.local.map(|l| l.tok_occ),
        }
    }
}

/// Format tag of [`TokenDump`]; bumped on any incompatible change.
pub const DUMP_FORMAT: &str = "meshbench-token-dump/1";

/// A grid mesh as plain arrays (vertices `[x, y, z]` in `0..levels`, faces 0-based indices).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridMesh<'a> {
    pub vertices: &'a [[u32; 3]],
    pub faces: &'a [[u32; 3]],
}

impl<'a> From<&'a QuantizedMesh> for GridMesh<'a> {
    fn from(m: &'a QuantizedMesh) -> Self {
        GridMesh { vertices: &m.vertices, faces: &m.faces }
    }
}

/// `tokenize --dump` / `--out` (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TokenDump<'a> {
    pub format: &'static str,
    /// The mesh file as given on the command line.
    pub mesh: &'a str,
    pub tokenizer: &'a str,
    pub protocol: String,
    /// Grid levels the tokens are written on (`detokenize --levels`).
    pub levels: u32,
    /// Whether decoded faces keep the encoded orientation (else compare sorted corners).
    pub keeps_orientation: bool,
    pub faces_input: usize,
    pub faces_encoded: usize,
    pub n_tokens: usize,
    pub tokens: &'a [Token],
    pub compression_ratio: Option<f64>,
    pub compression_ratio_input: Option<f64>,
    pub local_ratio: Option<f64>,
    /// The scheme's reference decoder recovers faces lossily (Silksong): `round_trip` is then the
    /// edge-graph comparison, and decoded faces may be fewer than encoded ones.
    pub lossy_faces: bool,
    /// The harness's verdict: decoded faces == encoded faces (multiset), or for a lossy decoder
    /// the same edge graph.
    pub round_trip: bool,
    pub decoded_faces: usize,
    pub decoded_invalid_tokens: usize,
    pub decoded_ignored_tokens: usize,
    /// The mesh exactly as encoded (after the scheme's ordering).
    pub encoded_mesh: GridMesh<'a>,
    /// What the decoder recovered from `tokens`.
    pub decoded_mesh: GridMesh<'a>,
}

impl<'a> TokenDump<'a> {
    /// The dump of one tokenized mesh.
    pub fn new(
        mesh: &'a str,
        tokenizer: &'a str,
        keeps_orientation: bool,
        lossy_faces: bool,
        protocol: Protocol,
        enc: &'a Encoding,
        m: &Measured,
        decoded: &'a Decoded,
    ) -> Self {
        TokenDump {
            format: DUMP_FORMAT,
            mesh,
            tokenizer,
            protocol: protocol.to_string(),
            levels: enc.mesh.levels,
            keeps_orientation,
            faces_input: m.faces_input,
            faces_encoded: m.faces_encoded,
            n_tokens: enc.tokens.len(),
            tokens: &enc.tokens,
            compression_ratio: m.compression_ratio,
            compression_ratio_input: m.compression_ratio_input,
            local_ratio: m.local.map(|l| l.tok_occ),
            lossy_faces,
            round_trip: m.round_trip,
            decoded_faces: decoded.mesh.faces.len(),
            decoded_invalid_tokens: decoded.invalid_tokens,
            decoded_ignored_tokens: decoded.ignored_tokens,
            encoded_mesh: (&enc.mesh).into(),
            decoded_mesh: (&decoded.mesh).into(),
        }
    }
}

/// A token stream read by `detokenize`, with what the file said about it.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TokenInput {
    /// The stream; entries that are not integers in `0..=u32::MAX` are kept in place as
    /// `u32::MAX`, which no vocabulary contains, so decoders count them as invalid.
    pub tokens: Vec<Token>,
    /// How many entries were not integers representable as u32.
    pub not_u32: usize,
    pub levels: Option<u32>,
    pub protocol: Option<Protocol>,
    pub tokenizer: Option<String>,
}

/// Parses `detokenize` input (module docs). Errors say what is wrong with the document; a stream
/// of any numbers (model output) never errors.
pub fn parse_tokens(text: &str) -> Result<TokenInput, String> {
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let (array, obj) = match &doc {
        serde_json::Value::Array(a) => (a, None),
        serde_json::Value::Object(o) => {
            let a = o
                .get("tokens")
                .or_else(|| o.get("codes"))
                .ok_or("JSON object has no `tokens` (or `codes`) array")?
                .as_array()
                .ok_or("`tokens` is not an array")?;
            (a, Some(o))
        }
        _ => return Err("expected a JSON array of token ids or an object with a `tokens` array".into()),
    };
    let mut input = TokenInput::default();
    input.tokens = array
        .iter()
        .map(|v| match v.as_u64().and_then(|x| u32::try_from(x).ok()) {
            Some(t) => t,
            None => {
                input.not_u32 += 1;
                u32::MAX
            }
        })
        .collect();
    if let Some(o) = obj {
        if let Some(l) = o.get("levels") {
            let l = l.as_u64().and_then(|x| u32::try_from(x).ok()).filter(|&x| x > 0);
            input.levels = Some(l.ok_or("`levels` is not a positive integer")?);
        }
        if let Some(p) = o.get("protocol").and_then(|p| p.as_str()) {
            input.protocol = Some(match p {
                "reference" => Protocol::Reference,
                "common" => Protocol::Common,
                other => return Err(format!("`protocol` {other:?} is neither \"reference\" nor \"common\"")),
            });
        }
        input.tokenizer = o.get("tokenizer").and_then(|t| t.as_str()).map(String::from);
    }
    Ok(input)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_arrays_objects_and_garbage_entries() {
        let t = parse_tokens("[1, 2, 3]").unwrap();
        assert_eq!((t.tokens, t.not_u32, t.levels), (vec![1, 2, 3], 0, None));
        let t = parse_tokens(r#"[0, -1, 2.5, "x", 4294967296, 4294967295]"#).unwrap();
        assert_eq!(t.tokens, vec![0, u32::MAX, u32::MAX, u32::MAX, u32::MAX, u32::MAX]);
        assert_eq!(t.not_u32, 4);
        let t = parse_tokens(r#"{"tokenizer":"amt","protocol":"common","tokens":[5],"levels":128}"#).unwrap();
        assert_eq!((t.tokens, t.levels, t.protocol, t.tokenizer.as_deref()), (vec![5], Some(128), Some(Protocol::Common), Some("amt")));
        assert_eq!(parse_tokens(r#"{"codes":[7]}"#).unwrap().tokens, vec![7]);
        assert!(parse_tokens("{]").unwrap_err().contains("not JSON"));
        assert!(parse_tokens("3").is_err());
        assert!(parse_tokens(r#"{"x":[1]}"#).unwrap_err().contains("tokens"));
        assert!(parse_tokens(r#"{"tokens":[1],"levels":0}"#).is_err());
        assert!(parse_tokens(r#"{"tokens":[1],"protocol":"mine"}"#).is_err());
    }
}
