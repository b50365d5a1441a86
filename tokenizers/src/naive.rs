//! `naive`: the MeshGPT / MeshXL face soup — nine coordinates per face, no sharing (ratio 1.0).
//!
//! Ordering (MeshGPT §3 / MeshXL `tokenizer.py` convention), applied by `encode` to any input:
//! 1. vertices sorted by (z, y, x) ascending (stable, so equal grid points keep their order);
//! 2. each face rotated cyclically so its smallest vertex index comes first — the orientation is
//!    kept (MeshGPT keeps winding; only the starting corner changes);
//! 3. faces sorted by their *sorted* index triple (lowest vertex, then next lowest, then highest),
//!    ties by the rotated triple; the sort is stable, so exact repeats keep input order.
//!
//! Tokens: per face its three corners in that order, each as `x, y, z` (`0..levels`). No
//! separator, BOS or EOS. Reference preprocessing: the `common` protocol (AABB centre, longest side
//! 2·0.95, meshgpt `discretize` to 128 levels over `[-1, 1]` with round-half-even, weld equal grid
//! points, drop collapsed faces and duplicate faces in any orientation, drop unreferenced
//! vertices) — MeshXL's own loader does the same normalisation and quantisation.

use mesh::prep::{common_protocol, PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::{Decoded, EncodeError, Encoding, Occurrence, Options, Token, Tokenizer};

/// Nine coordinates per face (module docs).
#[derive(Clone, Debug, Default)]
pub struct Naive;

impl Naive {
    /// Registry constructor.
    pub fn boxed(_: &Options) -> Box<dyn Tokenizer> {
        Box::new(Naive)
    }
}

/// Applies the naive ordering (module docs, steps 1–3) to a copy of `m`.
pub fn meshgpt_order(m: &QuantizedMesh) -> QuantizedMesh {
    let order = mesh::sortkey::zyx_order(&m.vertices);
    let mut rank = vec![0u32; m.vertices.len()];
    for (new, &old) in order.iter().enumerate() {
        rank[old as usize] = new as u32;
    }
    let vertices = order.iter().map(|&i| m.vertices[i as usize]).collect();
    let mut faces: Vec<[u32; 3]> = m
        .faces
        .iter()
        .map(|f| {
            let mut r = f.map(|i| rank[i as usize]);
            let k = (0..3).min_by_key(|&k| r[k]).unwrap();
            r.rotate_left(k);
            r
        })
        .collect();
    sort_by_sorted_corners(&mut faces);
    QuantizedMesh { levels: m.levels, vertices, faces }
}

/// Sorts faces by (sorted corners, face): the key holds the face itself, so any sort of it gives
/// the same order. Packed into one `u128` (sorted corners, then the face, 21 bits per index) when
/// every index is below `2^21`, with the key computed once per face rather than per comparison.
fn sort_by_sorted_corners(faces: &mut [[u32; 3]]) {
    let key = |f: &[u32; 3]| {
        let mut s = *f;
        s.sort_unstable();
        (s, *f)
    };
    if !faces.iter().flatten().all(|&i| i < 1 << 21) {
        faces.sort_by_key(key);
        return;
    }
    let pack = |t: [u32; 3]| (t[0] as u128) << 42 | (t[1] as u128) << 21 | t[2] as u128;
    let mut keys: Vec<u128> = faces.iter().map(|f| {
        let (s, f) = key(f);
        pack(s) << 63 | pack(f)
    }).collect();
    keys.sort_unstable();
    const M: u128 = (1 << 21) - 1;
    for (f, k) in faces.iter_mut().zip(keys) {
        *f = [(k >> 42 & M) as u32, (k >> 21 & M) as u32, (k & M) as u32];
    }
}

impl Tokenizer for Naive {
    fn name(&self) -> &'static str {
        "naive"
    }
    fn description(&self) -> &'static str {
        "MeshGPT/MeshXL face soup: 9 coordinates per face, faces sorted by z,y,x vertex order"
    }
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        common_protocol(mesh)
    }
    /// Any grid size. `Encoding::mesh` is the ordered mesh, faces in token order.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        if mesh.faces.is_empty() {
            return Err(EncodeError::Empty);
        }
        let m = meshgpt_order(mesh);
        let mut tokens = Vec::with_capacity(m.faces.len() * 9);
        let mut occurrences = Vec::with_capacity(m.faces.len() * 3);
        for f in &m.faces {
            for &v in f {
                let start = tokens.len() as u32;
                tokens.extend_from_slice(&m.vertices[v as usize]);
                occurrences.push(Occurrence { vertex: v, start, end: start + 3 });
            }
        }
        Ok(Encoding { tokens, occurrences, mesh: m })
    }
    /// Valid coordinates (`< levels`) are grouped in nines; other ids are invalid and skipped; a
    /// trailing incomplete face is ignored.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut out = crate::amt::Welder::new(levels, tokens.len());
        let mut invalid = 0;
        let mut group = Vec::with_capacity(9);
        for &t in tokens {
            if t >= levels {
                invalid += 1;
                continue;
            }
            group.push(t);
            if group.len() == 9 {
                let c = |k: usize| [group[3 * k], group[3 * k + 1], group[3 * k + 2]];
                out.face([c(0), c(1), c(2)]);
                group.clear();
            }
        }
        Decoded { mesh: out.finish(), invalid_tokens: invalid, ignored_tokens: group.len() }
    }
    fn keeps_orientation(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_like_meshgpt_and_round_trips() {
        let m = QuantizedMesh {
            levels: 128,
            vertices: vec![[5, 5, 9], [1, 1, 1], [9, 0, 0], [0, 9, 0]],
            faces: vec![[0, 2, 3], [1, 3, 2]],
        };
        let enc = Naive.encode(&m).unwrap();
        // z,y,x order: [9,0,0], [0,9,0], [1,1,1], [5,5,9]
        assert_eq!(enc.mesh.vertices, vec![[9, 0, 0], [0, 9, 0], [1, 1, 1], [5, 5, 9]]);
        assert_eq!(enc.mesh.faces, vec![[0, 2, 1], [0, 1, 3]], "rotated, winding kept, sorted by sorted triple");
        assert_eq!(enc.tokens.len(), 18);
        let dec = Naive.decode(&enc.tokens, 128);
        assert!(crate::roundtrip::same_faces(&m, &dec.mesh, true));
        assert_eq!(Naive.decode(&[1, 2, 300], 128).ignored_tokens, 2);
    }
}
