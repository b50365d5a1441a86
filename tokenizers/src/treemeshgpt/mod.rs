//! `treemeshgpt`: TreeMeshGPT's half-edge tree sequence (CVPR 2025, `sail-sg/TreeMeshGPT` @
//! `35821582`, tokenizers-2.md §3), golden suffix `treemeshgpt`.
//!
//! **Ordering** ([`TreeMeshGpt::encode`], any input): equal grid points welded, faces with a
//! repeated corner dropped, vertices sorted by (z, y, x); then Open3D's half-edge construction
//! ([`halfedge`]: rotated duplicate faces purged, non-manifold input **rejected** with Open3D's own
//! message); faces sorted by `(t2, t1, t0)` (`np.lexsort((t0, t1, t2))`, stable) and rotated to
//! `(t2, t0, t1)`, orientation kept; the half-edge mesh built again.
//!
//! **Sequence** (`fns.create_io_sequence` + the layout of `train_dataloader.EdgesDataset`): one
//! step per output. Each connected component is a segment: two start steps output `v0` and `v1`
//! (the segment's first half-edge, inputs `[-1,-1]` and `[v0,-1]`), then the tree walk outputs one
//! vertex per new face and STOP where a branch ends (boundary, face already in the sequence, or
//! back at the first edge). The whole sequence ends with one EOS step (input `[-1,-1]`).
//!
//! **Tokens**: one per step, without the final EOS (the golden `n_tokens` counts it out). A vertex
//! step is its grid point `(z·L + y)·L + x` for `L = levels` — the z, y, x classes of the repo's
//! three hierarchical heads flattened, z first; [`STOP`] = 2³⁰ and [`EOS`] = 2³⁰ + 1, so grids up to
//! [`MAX_LEVELS`] fit. The reference's ids are vertex indices into the (z, y, x)-sorted vertex list
//! with STOP = −1 and EOS = −2; [`Tokenizer::reference_ids`] gives those back exactly (the index of a
//! grid point is its rank among the distinct grid points of the sequence, because every vertex is
//! output at least once and the list is sorted by (z, y, x)) and appends the reference's EOS.
//!
//! **Decoder** (`model/treemeshgpt_inference.py::generate`, driven by the token stream instead
//! of the model): per segment, `v0, v1, v2` give face `(v0, v1, v2)` and the stack
//! `[v0,v1], [v2,v0], [v1,v2]`; popping `[a,b]` makes the input `(b,a)`, and a vertex `c` gives face
//! `(b, a, c)` and pushes `[c,b]` then `[a,c]`; STOP pushes nothing; EOS ends the stream. A vertex
//! that would repeat an existing face (up to rotation) is turned into STOP when the stack is not
//! empty, as in the reference; with an empty stack the reference samples again, which a fixed
//! stream cannot, so it is turned into STOP too. STOP in a start step is the reference's
//! `[-1,-1,-1]` vertex: faces that contain it are dropped. The model's 30,000-step cap is not
//! applied (it limits generation, not decoding).
//!
//! **Protocols**: `reference` = [`reference::treemeshgpt_reference`] (bbox-diagonal normalisation,
//! 127 steps, 128 levels). `common` = the shared 128-level common protocol unchanged: both grids
//! have 128 levels `0..=127` (they differ in placement: 127 steps over the diagonal-normalised
//! cube vs 128 bins over the longest side), so the common mesh is fed to the same ordering,
//! half-edge checks and rejections, and [`Tokenizer::shares_common_protocol`] stays `true`.
//!
//! **Ratios**: `tokens / (9·faces)` counts the two start steps per segment (the goldens'
//! `n_tokens`); the repo's own `n_seq` does not ([`Tokenizer::repo_ratio`]). Meshes over the repo's
//! `max_n_faces = 5500` are encoded and flagged ([`Tokenizer::over_limit`]).

pub mod halfedge;
pub mod reference;

use mesh::fasthash::{FastMap as HashMap, FastSet as HashSet};

use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::amt::Welder;
use crate::{Decoded, EncodeError, Encoding, Occurrence, Options, Token, Tokenizer};
use halfedge::{create_from_triangle_mesh, HalfEdgeMesh};

/// Token of a STOP step (−1 in the reference).
pub const STOP: Token = 1 << 30;
/// Token of the EOS step (−2 in the reference); `encode` never emits it (module docs).
pub const EOS: Token = (1 << 30) + 1;
/// Largest grid whose points fit below [`STOP`].
pub const MAX_LEVELS: u32 = 1024;
/// `tokenizer.py::MAX_N_FACES`: the repo skips larger meshes for training.
pub const MAX_N_FACES: usize = 5500;

/// The TreeMeshGPT tokenizer (no options apply).
#[derive(Clone, Debug, Default)]
pub struct TreeMeshGpt;

impl TreeMeshGpt {
    /// Registry constructor.
    pub fn boxed(_: &Options) -> Box<dyn Tokenizer> {
        Box::new(TreeMeshGpt)
    }
}

/// The sequence in the reference's own terms: per step the output (`Some(vertex id)` or `None`
/// for STOP) and the input edge (`-1` = no vertex), plus the segment count. `inputs` has one
/// entry more than `outputs`: the final EOS step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TreeSequence {
    pub mesh: QuantizedMesh,
    pub outputs: Vec<Option<u32>>,
    pub inputs: Vec<[i64; 2]>,
    pub segments: usize,
}

/// Welds equal grid points, drops faces with a repeated corner, sorts vertices by (z, y, x) —
/// the reference's steps before Open3D, applied to any input (idempotent on reference output).
fn canonical_vertices(input: &QuantizedMesh) -> QuantizedMesh {
    // Sorting the vertex indices by (z, y, x) once gives both the distinct points in order and
    // each vertex's id (a hash map from point to id before).
    let order = mesh::sortkey::zyx_order(&input.vertices);
    let mut id = vec![0u32; input.vertices.len()];
    let mut distinct: Vec<[u32; 3]> = Vec::with_capacity(input.vertices.len());
    for &i in &order {
        let v = input.vertices[i as usize];
        if distinct.last() != Some(&v) {
            distinct.push(v);
        }
        id[i as usize] = distinct.len() as u32 - 1;
    }
    let faces = input
        .faces
        .iter()
        .map(|f| f.map(|i| id[i as usize]))
        .filter(|t| t[0] != t[1] && t[0] != t[2] && t[1] != t[2])
        .collect();
    QuantizedMesh { levels: input.levels, vertices: distinct, faces }
}

/// `prepare_halfedge_mesh` from the vertex sort on, then `create_io_sequence` and the data
/// loader's start and EOS steps (module docs). `Err(Rejected)` carries Open3D's message.
pub fn tree_sequence(input: &QuantizedMesh) -> Result<TreeSequence, EncodeError> {
    if input.levels == 0 || input.levels > MAX_LEVELS {
        return Err(EncodeError::Levels { got: input.levels, need: format!("1..={MAX_LEVELS}") });
    }
    if let Some(bad) = input.faces.iter().flatten().find(|&&i| i as usize >= input.vertices.len()) {
        return Err(EncodeError::Other(format!("face index {bad} out of range ({} vertices)", input.vertices.len())));
    }
    if let Some(v) = input.vertices.iter().find(|v| v.iter().any(|&c| c >= input.levels)) {
        return Err(EncodeError::Other(format!("vertex {v:?} outside the {}-level grid", input.levels)));
    }
    let sorted = canonical_vertices(input);
    let (first, _) = create_from_triangle_mesh(&sorted).map_err(|m| EncodeError::Rejected(m.into()))?;
    if first.mesh.faces.is_empty() {
        return Err(EncodeError::Empty);
    }
    let mut faces = first.mesh.faces.clone();
    faces.sort_by_key(|t| (t[2], t[1], t[0]));
    let rotated = QuantizedMesh {
        levels: first.mesh.levels,
        vertices: first.mesh.vertices,
        faces: faces.into_iter().map(|t| [t[2], t[0], t[1]]).collect(),
    };
    let (hm, _) = create_from_triangle_mesh(&rotated).map_err(|m| EncodeError::Rejected(m.into()))?;
    Ok(create_io_sequence(hm))
}

/// The tree walk over the half-edges (module docs; tokenizers-2.md §3.2).
fn create_io_sequence(hm: HalfEdgeMesh) -> TreeSequence {
    let he = &hm.half_edges;
    let n = he.len();
    let mut added = vec![false; n];
    let mut removed = vec![false; n];
    let mut visited_in = vec![0usize; n]; // segment number (1-based) that visited the half-edge
    let mut outputs = Vec::with_capacity(n);
    let mut inputs = Vec::with_capacity(n + 8);
    let mut cursor = 0;
    let mut segment = 0;
    let mut stack: Vec<usize> = Vec::new();
    loop {
        while cursor < n && removed[cursor] {
            cursor += 1;
        }
        if cursor == n {
            break;
        }
        segment += 1;
        let mut visited: Vec<usize> = Vec::new();
        let mut visit = |i: usize, visited_in: &mut Vec<usize>| {
            if visited_in[i] != segment {
                visited_in[i] = segment;
                visited.push(i);
            }
        };
        let h0 = cursor;
        let first_input = (he[h0].from, he[h0].to);
        let (v0, v1) = (i64::from(first_input.0), i64::from(first_input.1));
        outputs.extend([Some(first_input.0), Some(first_input.1)]);
        inputs.extend([[-1, -1], [v0, -1], [v0, v1]]);
        let right = he[h0].next as usize;
        let left = he[right].next as usize;
        outputs.push(Some(he[right].to));
        for i in [h0, left, right] {
            stack.push(i);
            added[i] = true;
        }
        while let Some(s) = stack.pop() {
            let h = he[s];
            inputs.push([i64::from(h.to), i64::from(h.from)]);
            if (h.to, h.from) == first_input {
                outputs.push(None);
                visit(s, &mut visited_in);
                continue;
            }
            if visited_in[s] == segment {
                outputs.push(None);
                continue;
            }
            visit(s, &mut visited_in);
            let Some(t) = h.twin else {
                outputs.push(None);
                continue;
            };
            let t = t as usize;
            added[t] = true;
            visit(t, &mut visited_in);
            let right = he[t].next as usize;
            let left = he[right].next as usize;
            let (right_added, left_added) = (added[right], added[left]);
            if left_added && right_added {
                outputs.push(None);
            } else {
                outputs.push(Some(he[right].to));
                if !left_added {
                    stack.push(left);
                    added[left] = true;
                }
                if !right_added {
                    stack.push(right);
                    added[right] = true;
                }
            }
        }
        for i in visited {
            removed[i] = true;
        }
    }
    inputs.push([-1, -1]);
    TreeSequence { mesh: hm.mesh, outputs, inputs, segments: segment }
}

/// Grid point → token (module docs).
pub fn vertex_token(v: [u32; 3], levels: u32) -> Token {
    (v[2] * levels + v[1]) * levels + v[0]
}

/// Token → grid point, `None` outside a `levels` grid (or for STOP/EOS).
pub fn token_vertex(t: Token, levels: u32) -> Option<[u32; 3]> {
    let l = u64::from(levels);
    if levels == 0 || u64::from(t) >= l * l * l {
        return None;
    }
    let (t, l) = (t as u64, l);
    Some([(t % l) as u32, ((t / l) % l) as u32, (t / (l * l)) as u32])
}

/// What the decoder walk found in a stream (module docs).
#[derive(Clone, Debug, Default)]
struct Walk {
    /// Faces as grid corners, in decode order.
    faces: Vec<[[u32; 3]; 3]>,
    /// Per step consumed, the input edge as tokens (`None` = the reference's −1).
    inputs: Vec<[Option<Token>; 2]>,
    segments: usize,
    invalid: usize,
    ignored: usize,
}

/// Smallest rotation of a face, the key of the reference's `check_duplicate`.
fn rotation_key(f: [[u32; 3]; 3]) -> [[u32; 3]; 3] {
    let m = (0..3).min_by_key(|&k| [f[k], f[(k + 1) % 3], f[(k + 2) % 3]]).unwrap();
    [f[m], f[(m + 1) % 3], f[(m + 2) % 3]]
}

fn walk(tokens: &[Token], levels: u32) -> Walk {
    let mut w = Walk::default();
    let mut valid = Vec::with_capacity(tokens.len());
    for &t in tokens {
        if t == STOP || t == EOS || token_vertex(t, levels).is_some() {
            valid.push(t);
        } else {
            w.invalid += 1;
        }
    }
    let mut it = valid.iter().copied();
    let mut seen: HashSet<[[u32; 3]; 3]> = HashSet::default();
    // A step's vertex: `Some(token)` for a grid point, `None` for STOP (the reference's −1 vertex).
    let vertex = |t: Token| (t != STOP).then_some(t);
    let corners = |f: [Option<Token>; 3]| -> Option<[[u32; 3]; 3]> {
        Some([token_vertex(f[0]?, levels)?, token_vertex(f[1]?, levels)?, token_vertex(f[2]?, levels)?])
    };
    let mut stack: Vec<[Option<Token>; 2]> = Vec::new();
    // Segment start: three steps.
    'stream: while let Some(t0) = it.next() {
        w.inputs.push([None, None]);
        if t0 == EOS {
            break;
        }
        w.segments += 1;
        let Some(t1) = it.next() else {
            w.ignored += usize::from(t0 != STOP);
            break;
        };
        let v0 = vertex(t0);
        w.inputs.push([v0, None]);
        if t1 == EOS {
            w.ignored += usize::from(t0 != STOP);
            break;
        }
        let v1 = vertex(t1);
        stack.clear();
        stack.push([v0, v1]);
        let Some(t2) = it.next() else {
            w.ignored += [t0, t1].iter().filter(|&&t| t != STOP).count();
            break;
        };
        w.inputs.push([v0, v1]);
        if t2 == EOS {
            w.ignored += [t0, t1].iter().filter(|&&t| t != STOP).count();
            break;
        }
        let v2 = vertex(t2);
        match corners([v0, v1, v2]) {
            Some(f) => {
                seen.insert(rotation_key(f));
                w.faces.push(f);
            }
            None => w.ignored += [t0, t1, t2].iter().filter(|&&t| t != STOP).count(),
        }
        stack.push([v2, v0]);
        stack.push([v1, v2]);
        while let Some([a, b]) = stack.pop() {
            let Some(t) = it.next() else { break 'stream };
            w.inputs.push([b, a]);
            if t == EOS {
                break 'stream;
            }
            let Some(c) = vertex(t) else { continue };
            match corners([b, a, Some(c)]) {
                Some(f) => {
                    if !seen.insert(rotation_key(f)) {
                        // the reference's duplicate check turns this output into STOP
                        w.ignored += 1;
                        continue;
                    }
                    w.faces.push(f);
                }
                None => w.ignored += 1,
            }
            stack.push([Some(c), b]);
            stack.push([a, Some(c)]);
        }
    }
    // Whatever follows the end of the walk (EOS, or a stream cut inside the grammar).
    w.ignored += it.filter(|&t| t != EOS && t != STOP).count();
    w
}

/// The reference's vertex index of every grid-point token: its rank among the distinct ones.
fn reference_ranks(tokens: &[Token]) -> HashMap<Token, i64> {
    let mut distinct: Vec<Token> = tokens.iter().copied().filter(|&t| t != STOP && t != EOS).collect();
    distinct.sort_unstable();
    distinct.dedup();
    distinct.into_iter().enumerate().map(|(i, t)| (t, i as i64)).collect()
}

fn with_eos(tokens: &[Token]) -> Vec<Token> {
    let mut all = tokens.to_vec();
    if all.last() != Some(&EOS) {
        all.push(EOS);
    }
    all
}

/// The input edge of every step (the golden `input_edges`) as the reference's decoder sees it,
/// in the reference's vertex ids (−1 = no vertex), the final EOS step included.
pub fn input_edges(tokens: &[Token], levels: u32) -> Vec<[i64; 2]> {
    let all = with_eos(tokens);
    let rank = reference_ranks(&all);
    let id = |v: Option<Token>| v.map_or(-1, |t| rank[&t]);
    walk(&all, levels).inputs.into_iter().map(|[a, b]| [id(a), id(b)]).collect()
}

/// Segments (connected components) the stream opens.
pub fn segments(tokens: &[Token], levels: u32) -> usize {
    walk(tokens, levels).segments
}

impl Tokenizer for TreeMeshGpt {
    fn name(&self) -> &'static str {
        "treemeshgpt"
    }
    fn description(&self) -> &'static str {
        "TreeMeshGPT (sail-sg/TreeMeshGPT): half-edge tree sequence, one step per vertex output, STOP/EOS steps"
    }
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        reference::treemeshgpt_reference(mesh)
    }
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        if mesh.faces.is_empty() {
            return Err(EncodeError::Empty);
        }
        let seq = tree_sequence(mesh)?;
        let levels = seq.mesh.levels;
        let mut tokens = Vec::with_capacity(seq.outputs.len());
        let mut occurrences = Vec::with_capacity(seq.outputs.len());
        for (i, out) in seq.outputs.iter().enumerate() {
            match *out {
                Some(v) => {
                    tokens.push(vertex_token(seq.mesh.vertices[v as usize], levels));
                    occurrences.push(Occurrence { vertex: v, start: i as u32, end: i as u32 + 1 });
                }
                None => tokens.push(STOP),
            }
        }
        Ok(Encoding { tokens, occurrences, mesh: seq.mesh })
    }
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let w = walk(tokens, levels);
        let mut welder = Welder::new(levels, tokens.len());
        for f in w.faces {
            welder.face(f);
        }
        Decoded { mesh: welder.finish(), invalid_tokens: w.invalid, ignored_tokens: w.ignored }
    }
    fn keeps_orientation(&self) -> bool {
        true
    }
    /// Vertex indices into the (z, y, x)-sorted vertex list, STOP = −1, EOS = −2, and the final
    /// EOS the reference's sequence ends with (appended unless the stream already ends in EOS).
    /// Ids other than STOP and EOS are ranked as grid points (module docs).
    fn reference_ids(&self, tokens: &[Token]) -> Vec<i64> {
        let all = with_eos(tokens);
        let rank = reference_ranks(&all);
        all.iter()
            .map(|t| match *t {
                STOP => -1,
                EOS => -2,
                t => rank[&t],
            })
            .collect()
    }
    fn over_limit(&self, enc: &Encoding) -> bool {
        enc.faces_encoded() > MAX_N_FACES
    }
    /// The repo's `n_seq / (9·faces)`: without the two start steps per segment.
    fn repo_ratio(&self, enc: &Encoding) -> Option<f64> {
        let faces = enc.faces_encoded();
        if faces == 0 {
            return None;
        }
        let n_seq = enc.tokens.len().saturating_sub(2 * segments(&enc.tokens, enc.mesh.levels));
        Some(n_seq as f64 / (9 * faces) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> QuantizedMesh {
        QuantizedMesh {
            levels: 128,
            vertices: vec![[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]],
            faces: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        }
    }

    #[test]
    fn closed_tetra_round_trips_with_orientation() {
        let tok = TreeMeshGpt;
        let enc = tok.encode(&tetra()).unwrap();
        let dec = tok.decode(&enc.tokens, 128);
        assert!(crate::roundtrip::same_faces(&dec.mesh, &enc.mesh, true));
        assert_eq!((dec.invalid_tokens, dec.ignored_tokens), (0, 0));
        let ids = tok.reference_ids(&enc.tokens);
        assert_eq!(ids.last(), Some(&-2));
        assert_eq!(segments(&enc.tokens, 128), 1);
    }

    #[test]
    fn decoder_survives_garbage() {
        let tok = TreeMeshGpt;
        for s in [vec![], vec![STOP], vec![EOS, 5], vec![STOP, STOP, STOP, 7, 9], vec![u32::MAX, 3, 3, 3, 3, 3]] {
            let d = tok.decode(&s, 128);
            assert!(d.mesh.faces.len() <= s.len());
        }
    }
}
