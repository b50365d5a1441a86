//! MeshXL (`OpenMeshLab/MeshXL` @ 2fa90342, `models/mesh_xl/tokenizer.py`; tokenizers-2.md §4):
//! the field's naive baseline, nine coordinates per face. Golden suffix `meshxl`.
//!
//! Unlike `naive` (MeshGPT's ordering) MeshXL sorts nothing: faces in the order given, corners in
//! stored order, each corner `x, y, z` (`0..levels`). Ratio 1.0 by construction.
//!
//! Protocols: `reference` = [`meshxl_reference`] (raw OBJ arrays, max extent to `[−1, 1]`,
//! float32 quantisation to 128 levels, nothing cleaned); `common` = the shared 128-level
//! preparation, then this scheme's (empty) ordering. Model ids (`get_model.py`): BOS = 128,
//! EOS = 129 (PAD 130). The training loader takes at most `n_max_triangles = 800` faces: a larger
//! mesh is tokenized and flagged over the limit (golden status `ok_over_limit`).

use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

pub use crate::meshxl_reference::{meshxl_reference, MESHXL_LEVELS};
use crate::{Decoded, EncodeError, Encoding, Occurrence, Options, Token, Tokenizer};

/// `n_max_triangles` of MeshXL's `main.py`.
pub const MAX_TRIANGLES: usize = 800;

/// Plain coordinate sequences (module docs).
#[derive(Clone, Debug, Default)]
pub struct MeshXl;

impl MeshXl {
    /// Registry constructor.
    pub fn boxed(_: &Options) -> Box<dyn Tokenizer> {
        Box::new(MeshXl)
    }
}

impl Tokenizer for MeshXl {
    fn name(&self) -> &'static str {
        "meshxl"
    }

    fn description(&self) -> &'static str {
        "MeshXL plain coordinate sequence: 9 tokens per face in file order, float32 quantisation (OpenMeshLab/MeshXL 2fa90342)"
    }

    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        meshxl_reference(mesh)
    }

    /// Any grid size; the mesh is encoded as given (`Encoding::mesh` is a copy of it).
    /// Errors: no faces, a face index or coordinate out of range.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        if mesh.faces.is_empty() {
            return Err(EncodeError::Empty);
        }
        let n = mesh.vertices.len();
        if let Some(i) = mesh.faces.iter().position(|f| f.iter().any(|&v| v as usize >= n)) {
            return Err(EncodeError::Other(format!("face {i} references a vertex out of range")));
        }
        if let Some(i) = mesh.vertices.iter().position(|q| q.iter().any(|&c| c >= mesh.levels)) {
            return Err(EncodeError::Other(format!("vertex {i} lies outside the {}-level grid", mesh.levels)));
        }
        let mut tokens = Vec::with_capacity(mesh.faces.len() * 9);
        let mut occurrences = Vec::with_capacity(mesh.faces.len() * 3);
        for f in &mesh.faces {
            for &v in f {
                let start = tokens.len() as u32;
                tokens.extend_from_slice(&mesh.vertices[v as usize]);
                occurrences.push(Occurrence { vertex: v, start, end: start + 3 });
            }
        }
        Ok(Encoding { tokens, occurrences, mesh: mesh.clone() })
    }

    /// As the reference's `detokenize`: consecutive nines are faces. Ids `>= levels` (BOS, EOS,
    /// PAD included) are invalid and skipped; a trailing incomplete face is ignored.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        crate::naive::Naive.decode(tokens, levels)
    }

    fn keeps_orientation(&self) -> bool {
        true
    }

    /// `[BOS] + tokens + [EOS]` with BOS = levels (128) and EOS = levels + 1.
    fn model_input_ids(&self, enc: &Encoding) -> Option<Vec<i64>> {
        let bos = i64::from(enc.mesh.levels);
        let mut ids = Vec::with_capacity(enc.tokens.len() + 2);
        ids.push(bos);
        ids.extend(enc.tokens.iter().map(|&t| i64::from(t)));
        ids.push(bos + 1);
        Some(ids)
    }

    fn over_limit(&self, enc: &Encoding) -> bool {
        enc.faces_encoded() > MAX_TRIANGLES
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_order_round_trip_and_model_ids() {
        let m = QuantizedMesh { levels: 128, vertices: vec![[5, 5, 9], [1, 1, 1], [9, 0, 0]], faces: vec![[0, 2, 1], [1, 1, 2]] };
        let enc = MeshXl.encode(&m).unwrap();
        assert_eq!(enc.tokens[..9], [5, 5, 9, 9, 0, 0, 1, 1, 1]);
        assert_eq!(enc.tokens.len(), 18);
        assert_eq!(enc.mesh, m);
        let dec = MeshXl.decode(&enc.tokens, 128);
        assert!(crate::roundtrip::same_faces(&m, &dec.mesh, true));
        let ids = MeshXl.model_input_ids(&enc).unwrap();
        assert_eq!((ids[0], ids[ids.len() - 1], ids.len()), (128, 129, 20));
        assert!(!MeshXl.over_limit(&enc));
    }
}
