//! `amt`: MeshAnythingV2's Adjacent Mesh Tokenization (tokenizers.md §2), golden suffix `amt`.
//!
//! Ordering (also applied by [`Tokenizer::encode`] to any input): vertices sorted by (z, y, x),
//! each face's indices ascending, faces sorted lexicographically. Serialisation: a strip starts with
//! the smallest unvisited face (its three vertices, ascending); while the last two vertices `(a, b)`
//! of the strip lie on an unvisited face, the one with the smallest third vertex `c` is taken and
//! `c` is appended; otherwise `&` closes the strip. No trailing `&`, so `T = 3F + 7R − 1` for `R`
//! strips. Tokens: `x, y, z` per vertex (`0..levels`), `&` = `levels` (128 on AMT's grid).
//!
//! Faces are multisets here: a repeated face (only possible when `encode` is fed input AMT's own
//! cleanup would have deduplicated) is simply encoded again, and a collapsed face `[a, a, b]` has
//! third vertex `a` on edge `a–b`, so every face round-trips.

use mesh::fasthash::FastMap as HashMap;

use mesh::prep::reference::amt::{amt_reference, sort_zyx_faces_ascending};
use mesh::sortkey::{field4, pack4};
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::{Decoded, EncodeError, EncoderMemo, Encoding, Occurrence, Options, SharedSteps, Token, Tokenizer};

/// The AMT tokenizer (no options apply).
#[derive(Clone, Debug, Default)]
pub struct Amt;

impl Amt {
    /// Registry constructor.
    pub fn boxed(_: &Options) -> Box<dyn Tokenizer> {
        Box::new(Amt)
    }
}

/// [`SharedSteps`] of the tokenizers on AMT's reference pipeline ([`amt_reference`]): `amt` and
/// `amt-comp`. Their encoders sort the mesh themselves ([`strip_order`]), so no encode order.
pub(crate) const AMT_STEPS: SharedSteps = SharedSteps { reference: Some("amt_reference"), encode_order: None };

/// A strip-ordered mesh: `mesh` is sorted by AMT's rules, `sequence` lists vertex ids in strip
/// order with `None` for `&`, and `face_order[k]` is the index (into `mesh.faces`) of the k-th face
/// the sequence spells.
#[derive(Clone, Debug, PartialEq)]
pub struct StripOrder {
    pub mesh: QuantizedMesh,
    pub sequence: Vec<Option<u32>>,
    pub face_order: Vec<u32>,
}

/// Sorts `input` by AMT's rules and walks it into strips (module docs). Shared with `amt-comp`.
/// Fails only on an empty face list.
pub fn strip_order(input: &QuantizedMesh) -> Result<StripOrder, EncodeError> {
    if input.faces.is_empty() {
        return Err(EncodeError::Empty);
    }
    let mut mesh = input.clone();
    sort_zyx_faces_ascending(&mut mesh);
    let faces = &mesh.faces;
    // Edge index: every corner pair (a, b) of every face (a ≤ b: indices are ascending) with the
    // remaining corner c, so that for an edge the candidates come in ascending (c, face) order.
    // Bucketed by a (a counting sort; most buckets hold a handful of entries), each bucket sorted
    // by (b, c, face) packed into one u128: the order of the (a, b, c, face) tuples, without
    // sorting three entries per face as a whole.
    let nv = mesh.vertices.len();
    let mut bucket = vec![0u32; nv + 1];
    for f in faces {
        bucket[f[0] as usize + 1] += 2;
        bucket[f[1] as usize + 1] += 1;
    }
    for v in 0..nv {
        bucket[v + 1] += bucket[v];
    }
    let mut fill = bucket.clone();
    let mut edges: Vec<u128> = vec![0; 3 * faces.len()];
    for (fi, f) in faces.iter().enumerate() {
        let fi = fi as u32;
        for (a, b, c) in [(f[0], f[1], f[2]), (f[0], f[2], f[1]), (f[1], f[2], f[0])] {
            let at = &mut fill[a as usize];
            edges[*at as usize] = pack4(0, b, c, fi);
            *at += 1;
        }
    }
    for v in 0..nv {
        edges[bucket[v] as usize..bucket[v + 1] as usize].sort_unstable();
    }
    let mut visited = vec![false; faces.len()];
    let mut sequence: Vec<Option<u32>> = Vec::with_capacity(faces.len() + 8);
    let mut face_order = Vec::with_capacity(faces.len());
    let mut next_start = 0usize;
    while face_order.len() < faces.len() {
        let strip_open = matches!(sequence.last(), Some(Some(_)));
        if !strip_open {
            while visited[next_start] {
                next_start += 1;
            }
            visited[next_start] = true;
            face_order.push(next_start as u32);
            sequence.extend(faces[next_start].iter().map(|&v| Some(v)));
            continue;
        }
        let (a, b) = match sequence[sequence.len() - 2..] {
            [Some(a), Some(b)] => (a.min(b), a.max(b)),
            _ => unreachable!("an open strip always ends in two vertices"),
        };
        let of_a = &edges[bucket[a as usize] as usize..bucket[a as usize + 1] as usize];
        let lo = of_a.partition_point(|&e| field4(e, 1) < b);
        let found = of_a[lo..]
            .iter()
            .take_while(|&&e| field4(e, 1) == b)
            .find(|&&e| !visited[field4(e, 3) as usize])
            .map(|&e| (field4(e, 2), field4(e, 3)));
        match found {
            Some((c, fi)) => {
                visited[fi as usize] = true;
                face_order.push(fi);
                sequence.push(Some(c));
            }
            None => sequence.push(None),
        }
    }
    Ok(StripOrder { mesh, sequence, face_order })
}

/// Welds decoded grid points into a mesh, first appearance first.
#[derive(Default)]
pub(crate) struct Welder {
    index: HashMap<[u32; 3], u32>,
    mesh: QuantizedMesh,
    /// [`flush_strip`]'s scratch: the welded ids of the strip being flushed.
    strip_ids: Vec<u32>,
}

impl Welder {
    /// A welder for decoding `tokens` tokens: room for a third as many vertices (every scheme
    /// spends at least one token on a vertex, most three), so the index rarely grows.
    pub(crate) fn new(levels: u32, tokens: usize) -> Self {
        let vertices = tokens / 3;
        Welder {
            index: HashMap::with_capacity_and_hasher(vertices, Default::default()),
            mesh: QuantizedMesh { levels, vertices: Vec::with_capacity(vertices), faces: Vec::new() },
            strip_ids: Vec::new(),
        }
    }
    pub(crate) fn vertex(&mut self, q: [u32; 3]) -> u32 {
        let verts = &mut self.mesh.vertices;
        *self.index.entry(q).or_insert_with(|| {
            verts.push(q);
            (verts.len() - 1) as u32
        })
    }
    pub(crate) fn face(&mut self, f: [[u32; 3]; 3]) {
        let ids = f.map(|q| self.vertex(q));
        self.mesh.faces.push(ids);
    }
    pub(crate) fn finish(self) -> QuantizedMesh {
        self.mesh
    }
}

/// Decodes vertex strips: `strip` holds one strip's decoded vertices; every vertex after the
/// second closes a face with the two before it. Returns the number of vertices that made no face.
pub(crate) fn flush_strip(strip: &mut Vec<[u32; 3]>, out: &mut Welder) -> usize {
    if strip.len() < 3 {
        let unused = strip.len();
        strip.clear();
        return unused;
    }
    // Each strip vertex welded once, in strip order: the order in which welding every face's
    // corners (w0 w1 w2, w1 w2 w3, …) first meets them, so the same vertex ids.
    let mut ids = std::mem::take(&mut out.strip_ids);
    ids.clear();
    ids.extend(strip.iter().map(|&q| out.vertex(q)));
    out.mesh.faces.extend(ids.windows(3).map(|w| [w[0], w[1], w[2]]));
    out.strip_ids = ids;
    strip.clear();
    0
}

/// AMT's tokens of a strip order: each vertex as its x y z, `&` (= `levels`) between strips.
/// `Encoding::mesh` is the sorted mesh with its faces in strip order.
fn serialise(order: &StripOrder) -> Encoding {
    let sep = order.mesh.levels;
    let mut tokens = Vec::with_capacity(order.sequence.len() * 3);
    let mut occurrences = Vec::with_capacity(order.sequence.len());
    for item in &order.sequence {
        match *item {
            Some(v) => {
                let start = tokens.len() as u32;
                tokens.extend_from_slice(&order.mesh.vertices[v as usize]);
                occurrences.push(Occurrence { vertex: v, start, end: start + 3 });
            }
            None => tokens.push(sep),
        }
    }
    let faces = order.face_order.iter().map(|&f| order.mesh.faces[f as usize]).collect();
    let mesh = QuantizedMesh { levels: order.mesh.levels, vertices: order.mesh.vertices.clone(), faces };
    Encoding { tokens, occurrences, mesh }
}

impl Tokenizer for Amt {
    fn name(&self) -> &'static str {
        "amt"
    }
    fn description(&self) -> &'static str {
        "MeshAnythingV2 Adjacent Mesh Tokenization: face strips of absolute xyz, '&' restarts (golden 'amt')"
    }
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        amt_reference(mesh)
    }
    fn shared_steps(&self) -> SharedSteps {
        AMT_STEPS
    }
    /// Sorts by AMT's rules and serialises (module docs). `Encoding::mesh` is the sorted mesh with
    /// its faces in strip order and indices ascending. Any grid size works; `&` = `levels`.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        Ok(serialise(&strip_order(mesh)?))
    }
    /// [`Tokenizer::encode`] with the strip order from `memo` (`amt-comp`'s too).
    fn encode_with_memo(&self, mesh: &QuantizedMesh, memo: &mut EncoderMemo) -> Result<Encoding, EncodeError> {
        Ok(serialise(&*memo.strip_order(mesh)?))
    }
    /// Coordinates `0..levels` are read in threes; `levels` (`&`) ends a strip. Ids above `levels`
    /// are invalid and skipped. Coordinates of an unfinished vertex, vertices of strips shorter
    /// than three and `&`s that close no face are counted as ignored.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut out = Welder::new(levels, tokens.len());
        let (mut invalid, mut ignored) = (0, 0);
        let mut strip: Vec<[u32; 3]> = Vec::new();
        let mut pending: Vec<u32> = Vec::with_capacity(3);
        for &t in tokens {
            if t < levels {
                pending.push(t);
                if pending.len() == 3 {
                    strip.push([pending[0], pending[1], pending[2]]);
                    pending.clear();
                }
            } else if t == levels {
                ignored += pending.len();
                pending.clear();
                let made_faces = strip.len() >= 3;
                ignored += 3 * flush_strip(&mut strip, &mut out);
                if !made_faces {
                    ignored += 1;
                }
            } else {
                invalid += 1;
            }
        }
        ignored += pending.len();
        ignored += 3 * flush_strip(&mut strip, &mut out);
        Decoded { mesh: out.finish(), invalid_tokens: invalid, ignored_tokens: ignored }
    }
    /// MeshAnythingV2's loader: BOS 0, coordinate q -> q + 3, `&` -> 131 (= 128 + 3), EOS 1.
    fn model_input_ids(&self, enc: &Encoding) -> Option<Vec<i64>> {
        Some(shifted_model_ids(&enc.tokens, 0, 3, 1))
    }
    fn keeps_orientation(&self) -> bool {
        false
    }
}

/// `[bos] + (tokens + shift) + [eos]`: the model ids of the schemes whose loader shifts every
/// token past its special ids (AMT, EdgeRunner).
pub(crate) fn shifted_model_ids(tokens: &[Token], bos: i64, shift: i64, eos: i64) -> Vec<i64> {
    let mut ids = Vec::with_capacity(tokens.len() + 2);
    ids.push(bos);
    ids.extend(tokens.iter().map(|&t| i64::from(t) + shift));
    ids.push(eos);
    ids
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> QuantizedMesh {
        // the golden cube's processed mesh
        QuantizedMesh {
            levels: 128,
            vertices: vec![
                [0, 0, 0],
                [127, 0, 0],
                [0, 127, 0],
                [127, 127, 0],
                [0, 0, 127],
                [127, 0, 127],
                [0, 127, 127],
                [127, 127, 127],
            ],
            faces: vec![
                [0, 1, 2],
                [0, 1, 4],
                [0, 2, 6],
                [0, 4, 6],
                [1, 2, 3],
                [1, 3, 5],
                [1, 4, 5],
                [2, 3, 7],
                [2, 6, 7],
                [3, 5, 7],
                [4, 5, 7],
                [4, 6, 7],
            ],
        }
    }

    #[test]
    fn cube_sequence_matches_golden() {
        let o = strip_order(&cube()).unwrap();
        let golden = [0, 1, 2, 3, 7, 5, 4, 1, 0, -1, 0, 2, 6, 7, 4, -1, 0, 4, 6, -1, 1, 3, 5];
        let got: Vec<i64> = o.sequence.iter().map(|v| v.map_or(-1, |v| v as i64)).collect();
        assert_eq!(got, golden);
        let enc = Amt.encode(&cube()).unwrap();
        assert_eq!(enc.tokens.len(), 3 * 12 + 7 * 4 - 1);
        let dec = Amt.decode(&enc.tokens, 128);
        assert!(crate::roundtrip::same_faces(&enc.mesh, &dec.mesh, false));
        assert_eq!((dec.invalid_tokens, dec.ignored_tokens), (0, 0));
    }

    #[test]
    fn decoder_counts_garbage() {
        let d = Amt.decode(&[128, 1, 2, 999, 3, 4, 5, 6, 128, 7], 128);
        assert_eq!(d.mesh.faces.len(), 0);
        assert_eq!(d.invalid_tokens, 1);
        // leading '&', two vertices (6 coords) of a short strip, its '&', one dangling coordinate
        assert_eq!(d.ignored_tokens, 1 + 6 + 1 + 1);
    }
}
