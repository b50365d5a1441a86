//! One (mesh, tokenizer, protocol) measurement: preprocess, encode, decode back, and every sequence
//! figure of Table 1. Pure functions; nothing here prints.

use mesh::prep::Prepared;
use mesh::{Mesh, QuantizedMesh};
use metrics::sequence::{self, LocalRatioVariants, DEFAULT_WINDOW};
use tokenizers::{Decoded, EncoderMemo, Encoding, Tokenizer};

use crate::spec::Protocol;

/// The paper's two context budgets (Sec. 4 and the supplement), in tokens.
pub const BUDGETS: [usize; 2] = [12_000, 17_200];

/// Preprocesses `mesh` for `tok` under `protocol`: the tokenizer's own reference pipeline, or the
/// shared `common` protocol ([`Tokenizer::prepare_common`]). Errors are human-readable.
pub fn prepare(tok: &dyn Tokenizer, mesh: &Mesh, protocol: Protocol) -> Result<Prepared, String> {
    match protocol {
        Protocol::Reference => tok.prepare_reference(mesh),
        Protocol::Common => tok.prepare_common(mesh),
    }
    .map_err(|e| format!("{protocol} preprocessing: {e}"))
}

/// Encodes an already prepared mesh; the error names the step.
pub fn encode(tok: &dyn Tokenizer, prepared: &Prepared) -> Result<Encoding, String> {
    tok.encode(&prepared.mesh).map_err(|e| format!("{} encode: {e}", tok.name()))
}

/// Why a prepared mesh has no encoding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EncodeFailure {
    /// The reference code refuses the mesh ([`tokenizers::EncodeError::Rejected`]): a finding of
    /// the table, counted per tokenizer, not a harness failure. Holds the reference's reason.
    Rejected(String),
    /// Anything else; the message names the step.
    Failed(String),
}

/// [`encode`], keeping a reference rejection apart from a failure; the steps `tok` shares with
/// other tokenizers come from `memo` ([`Tokenizer::encode_with_memo`]).
pub fn encode_or_reject(tok: &dyn Tokenizer, prepared: &Prepared, memo: &mut EncoderMemo) -> Result<Encoding, EncodeFailure> {
    tok.encode_with_memo(&prepared.mesh, memo).map_err(|e| match e {
        tokenizers::EncodeError::Rejected(reason) => EncodeFailure::Rejected(reason),
        e => EncodeFailure::Failed(format!("{} encode: {e}", tok.name())),
    })
}

/// Grid levels `tok`'s reference protocol quantises to (128 for most schemes, 512 for EdgeRunner),
/// read off the reference pipeline applied to a unit tetrahedron so no table of names can drift
/// from the tokenizers themselves. `None` if the pipeline rejects the tetrahedron.
pub fn reference_levels(tok: &dyn Tokenizer) -> Option<u32> {
    tok.prepare_reference(&tetrahedron()).ok().map(|p| p.mesh.levels)
}

/// Levels a token stream of `tok` under `protocol` is written on: read off the protocol's
/// preparation of a unit tetrahedron (128 under `common` for every scheme on the common grid,
/// 512 for DeepMesh, whose `common` is the common mesh on its own grid).
pub fn protocol_levels(tok: &dyn Tokenizer, protocol: Protocol) -> Option<u32> {
    match protocol {
        Protocol::Reference => reference_levels(tok),
        Protocol::Common if tok.shares_common_protocol() => Some(mesh::prep::common::COMMON_LEVELS),
        Protocol::Common => tok.prepare_common(&tetrahedron()).ok().map(|p| p.mesh.levels),
    }
}

fn tetrahedron() -> Mesh {
    Mesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        faces: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

/// Everything Table 1 records about one encoded mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub faces_input: usize,
    pub faces_encoded: usize,
    pub tokens: usize,
    pub levels: u32,
    /// `tokens / (9 · faces_encoded)`.
    pub compression_ratio: Option<f64>,
    /// `tokens / (9 · faces_input)`.
    pub compression_ratio_input: Option<f64>,
    /// FreeMesh's per-token mesh entropy in the definition in force since 2025-04-01
    /// ([`metrics::ptme::ptme_of_token_ids`]): the Shannon entropy in bits of the sequence's token
    /// unigram frequencies × `compression_ratio` (base sequence = 9 coordinates per encoded face).
    pub ptme: Option<f64>,
    /// The six local-ratio variants with the default window (100); `tok_occ` is Table 1's figure.
    pub local: Option<LocalRatioVariants>,
    /// [`sequence::local_ratio_coord`]: `tok_occ` with vertices identified by grid coordinates.
    pub local_ratio_coord: Option<f64>,
    /// decode(encode(m)) holds exactly the encoded faces (multiset; orientation where kept); for
    /// a scheme whose reference decoder is lossy ([`Tokenizer::lossy_faces`]) the same edge graph.
    pub round_trip: bool,
    /// Lossy-face schemes only: whether the decoder also recovered exactly the encoded faces (the
    /// face recovery rate of Table 1); `None` for every other scheme.
    pub faces_recovered: Option<bool>,
    /// The reference's training loader would skip this mesh for its size ([`Tokenizer::over_limit`];
    /// golden status `ok_over_limit`). The row stays `ok` and counts in the means.
    pub over_limit: bool,
    /// The ratio as the scheme's own repository defines it ([`Tokenizer::repo_ratio`]), where that
    /// differs from `compression_ratio`.
    pub repo_ratio: Option<f64>,
    pub decoded_faces: usize,
    pub decoded_invalid_tokens: usize,
    pub decoded_ignored_tokens: usize,
    /// Whether the sequence fits each of [`BUDGETS`].
    pub fits: [bool; 2],
    /// Locality profile in run-length form: `(distance, occurrences)` sorted by distance, distance 0
    /// standing for "no earlier neighbour occurrence" (a real distance is always ≥ 1).
    pub locality: Vec<(u32, u32)>,
}

/// Decodes `enc.tokens` on `enc.mesh.levels` and reports whether the faces came back (the edge
/// graph for a lossy-face scheme, see [`Measured::round_trip`]).
pub fn round_trip(tok: &dyn Tokenizer, enc: &Encoding) -> (bool, Decoded) {
    let dec = tok.decode(&enc.tokens, enc.mesh.levels);
    let ok = if tok.lossy_faces() {
        tokenizers::roundtrip::same_edges(&dec.mesh, &enc.mesh)
    } else {
        same_face_multiset(&dec.mesh, &enc.mesh, tok.keeps_orientation())
    };
    (ok, dec)
}

/// [`tokenizers::roundtrip::same_faces`] without hashing: the same multiset comparison of faces by
/// corner coordinates (up to rotation, or up to any corner order when `keep_orientation` is false),
/// done by an in-order check and then by sorting packed canonical keys; several times faster.
pub fn same_face_multiset(a: &QuantizedMesh, b: &QuantizedMesh, keep_orientation: bool) -> bool {
    if a.faces.len() != b.faces.len() {
        return false;
    }
    // Most decoders return the encoded faces corner for corner, in order: no keys needed then.
    let corners = |m: &QuantizedMesh, f: &[u32; 3]| f.map(|i| m.vertices[i as usize]);
    if a.faces.iter().zip(&b.faces).all(|(fa, fb)| corners(a, fa) == corners(b, fb)) {
        return true;
    }
    // Canonical face keys on packed corners (21 bits per coordinate keeps the lexicographic order):
    // the smallest rotation when orientation matters, sorted corners otherwise. Grids wider than
    // 2^21 (none exist) take the generic path.
    if a.levels.max(b.levels) > (1 << 21) {
        return tokenizers::roundtrip::same_faces(a, b, keep_orientation);
    }
    // Narrow coordinates pack a whole face into one integer (3 corners of 3 coordinates, same
    // order), which sorts several times faster than three u64s: below 2^7 (the 128-level grids)
    // into a u64, below 2^10 (512 levels) into a u128.
    let below = |bits: u32| [a, b].iter().all(|m| m.vertices.iter().flatten().all(|&c| c < 1 << bits));
    if below(7) {
        return same_key_multiset(packed_face_keys::<u64>(a, 7, keep_orientation), packed_face_keys::<u64>(b, 7, keep_orientation));
    }
    if below(10) {
        return same_key_multiset(packed_face_keys::<u128>(a, 10, keep_orientation), packed_face_keys::<u128>(b, 10, keep_orientation));
    }
    let keys = |m: &QuantizedMesh| -> Vec<[u64; 3]> {
        let pack = |i: u32| {
            let [x, y, z] = m.vertices[i as usize];
            (x as u64) << 42 | (y as u64) << 21 | z as u64
        };
        let mut k: Vec<[u64; 3]> = m.faces.iter().map(|f| canonical_corners(f.map(pack), keep_orientation)).collect();
        k.sort_unstable();
        k
    };
    keys(a) == keys(b)
}

/// A face's packed corners in canonical order: the smallest rotation when orientation matters,
/// sorted otherwise. Inlined: called once per face of both meshes, in the key loops.
#[inline]
fn canonical_corners<T: Ord + Copy>(mut c: [T; 3], keep_orientation: bool) -> [T; 3] {
    if keep_orientation {
        let r = (0..3).min_by_key(|&i| [c[i], c[(i + 1) % 3], c[(i + 2) % 3]]).unwrap_or(0);
        c.rotate_left(r);
    } else {
        c.sort_unstable();
    }
    c
}

/// Whether two key lists hold the same multiset: equal in order (decoders that give the faces
/// back in order, corners rotated, need no sort), else equal once sorted.
fn same_key_multiset<K: Ord>(mut a: Vec<K>, mut b: Vec<K>) -> bool {
    if a == b {
        return true;
    }
    a.sort_unstable();
    b.sort_unstable();
    a == b
}

/// The canonical face keys of [`same_face_multiset`] (in face order, unsorted) with every coordinate below `2^bits`
/// (`9·bits` must fit `K`): corners packed as `x y z`, `bits` each, and the face's corners in
/// canonical order packed most significant first.
fn packed_face_keys<K>(m: &QuantizedMesh, bits: u32, keep_orientation: bool) -> Vec<K>
where
    K: Ord + Copy + From<u32> + std::ops::Shl<u32, Output = K> + std::ops::BitOr<Output = K>,
{
    let pack = |i: u32| {
        let [x, y, z] = m.vertices[i as usize];
        x << (2 * bits) | y << bits | z
    };
    m.faces
        .iter()
        .map(|f| {
            let c = canonical_corners(f.map(pack), keep_orientation);
            K::from(c[0]) << (6 * bits) | K::from(c[1]) << (3 * bits) | K::from(c[2])
        })
        .collect()
}

/// Measures one encoding; `faces_input` is the loaded mesh's face count.
pub fn measure(tok: &dyn Tokenizer, enc: &Encoding, faces_input: usize) -> Measured {
    measure_with_decoded(tok, enc, faces_input).0
}

/// The 1-rings ([`sequence::Ring`]) of the encoded meshes of one input mesh, each built once: they
/// depend only on the encoded faces and vertex count, which several tokenizers × protocols share
/// (the Nautilus family encodes one ordered mesh), and the id and grid-point readings of one
/// encoding use the same rings. Holds one mesh's encodings only (a Table 1 item), so it is small.
#[derive(Default)]
pub struct RingCache {
    made: Vec<(usize, Vec<[u32; 3]>, sequence::Ring)>,
}

impl RingCache {
    /// The rings of `m`, built unless an earlier mesh had the same faces and vertex count.
    pub fn of(&mut self, m: &QuantizedMesh) -> &sequence::Ring {
        let n = m.vertices.len();
        let at = match self.made.iter().position(|(k, faces, _)| *k == n && *faces == m.faces) {
            Some(at) => at,
            None => {
                self.made.push((n, m.faces.clone(), sequence::Ring::of_mesh(m)));
                self.made.len() - 1
            }
        };
        &self.made[at].2
    }
}

/// [`measure`] with the rings of `enc.mesh` taken from (or added to) `rings`: the same figures.
pub fn measure_cached(tok: &dyn Tokenizer, enc: &Encoding, faces_input: usize, rings: &mut RingCache) -> Measured {
    measure_with_rings(tok, enc, faces_input, rings).0
}

/// [`measure`], also returning what the round-trip decode recovered.
pub fn measure_with_decoded(tok: &dyn Tokenizer, enc: &Encoding, faces_input: usize) -> (Measured, Decoded) {
    measure_with_rings(tok, enc, faces_input, &mut RingCache::default())
}

fn measure_with_rings(tok: &dyn Tokenizer, enc: &Encoding, faces_input: usize, rings: &mut RingCache) -> (Measured, Decoded) {
    let (ok, dec) = round_trip(tok, enc);
    let tokens = enc.tokens.len();
    let ring = rings.of(&enc.mesh);
    let fused = sequence::sequence_locality_with(enc, DEFAULT_WINDOW, ring);
    let locality = run_lengths(fused.profile.into_iter().map(|d| d.unwrap_or(0)));
    // The coordinate reading differs from the id reading only where vertices share a grid point.
    let local_ratio_coord = if sequence::grid_points_unique(&enc.mesh) {
        fused.variants.map(|v| v.tok_occ)
    } else {
        sequence::local_ratio_coord_with(enc, DEFAULT_WINDOW, ring)
    };
    let faces_recovered = tok.lossy_faces().then(|| same_face_multiset(&dec.mesh, &enc.mesh, tok.keeps_orientation()));
    let m = Measured {
        faces_input,
        faces_encoded: enc.faces_encoded(),
        tokens,
        levels: enc.mesh.levels,
        compression_ratio: sequence::compression_ratio(tokens, enc.faces_encoded()),
        compression_ratio_input: sequence::compression_ratio(tokens, faces_input),
        ptme: metrics::ptme::ptme_of_token_ids(&enc.tokens, enc.faces_encoded()),
        local: fused.variants,
        local_ratio_coord,
        round_trip: ok,
        faces_recovered,
        over_limit: tok.over_limit(enc),
        repo_ratio: tok.repo_ratio(enc),
        decoded_faces: dec.mesh.faces.len(),
        decoded_invalid_tokens: dec.invalid_tokens,
        decoded_ignored_tokens: dec.ignored_tokens,
        fits: BUDGETS.map(|b| sequence::fits_budget(tokens, b)),
        locality,
    };
    (m, dec)
}

/// Distances below this are counted in a table by [`run_lengths`]; nearly all are.
const COUNTED_BELOW: usize = 1024;

/// `(distance, occurrences)` of `distances`, sorted by distance: small distances counted in a
/// table, the few larger ones sorted (sorting them all was a visible share of the measurement).
fn run_lengths(distances: impl Iterator<Item = u32>) -> Vec<(u32, u32)> {
    let mut counts = [0u32; COUNTED_BELOW];
    let mut large: Vec<u32> = Vec::new();
    for d in distances {
        match counts.get_mut(d as usize) {
            Some(c) => *c += 1,
            None => large.push(d),
        }
    }
    large.sort_unstable();
    let mut out: Vec<(u32, u32)> = (0..COUNTED_BELOW as u32).zip(counts).filter(|&(_, n)| n > 0).collect();
    for d in large {
        match out.last_mut() {
            Some((last, n)) if *last == d => *n += 1,
            _ => out.push((d, 1)),
        }
    }
    out
}

/// Why a round trip failed, for a row's status.
pub fn round_trip_error(m: &Measured) -> String {
    if m.faces_recovered.is_some() {
        return format!(
            "round trip: the {} decoded faces ({} invalid, {} ignored tokens) do not span the edge graph of the {} encoded faces",
            m.decoded_faces, m.decoded_invalid_tokens, m.decoded_ignored_tokens, m.faces_encoded
        );
    }
    format!(
        "round trip: decoded {} faces ({} invalid, {} ignored tokens) but {} were encoded, and the face multisets differ",
        m.decoded_faces, m.decoded_invalid_tokens, m.decoded_ignored_tokens, m.faces_encoded
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use tokenizers::{by_name, Options};

    fn octahedron() -> Mesh {
        let p = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        let f = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
        Mesh { positions: p, faces: f }
    }

    #[test]
    fn run_lengths_equal_sorting_and_counting() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as u32
        };
        for len in [0usize, 1, 5, 300, 5000] {
            let d: Vec<u32> = (0..len).map(|i| if i % 7 == 0 { next() % 5000 } else { next() % 40 }).collect();
            let mut sorted = d.clone();
            sorted.sort_unstable();
            let mut want: Vec<(u32, u32)> = Vec::new();
            for x in sorted {
                match want.last_mut() {
                    Some((last, n)) if *last == x => *n += 1,
                    _ => want.push((x, 1)),
                }
            }
            assert_eq!(run_lengths(d.into_iter()), want);
        }
        assert_eq!(run_lengths([1023, 1024, 1023, 0].into_iter()), vec![(0, 1), (1023, 2), (1024, 1)]);
    }

    #[test]
    fn reference_levels_follow_the_pipelines() {
        let opts = Options::default();
        assert_eq!(reference_levels(by_name("edgerunner", &opts).unwrap().as_ref()), Some(512));
        assert_eq!(reference_levels(by_name("nautilus", &opts).unwrap().as_ref()), Some(128));
        assert_eq!(protocol_levels(by_name("edgerunner", &opts).unwrap().as_ref(), Protocol::Common), Some(128));
    }

    #[test]
    fn measure_is_consistent_with_the_encoding() {
        for name in tokenizers::names() {
            let tok = by_name(name, &Options::default()).unwrap();
            for protocol in [Protocol::Reference, Protocol::Common] {
                let prepared = prepare(tok.as_ref(), &octahedron(), protocol).unwrap();
                let enc = encode(tok.as_ref(), &prepared).unwrap();
                let m = measure(tok.as_ref(), &enc, 8);
                assert!(m.round_trip, "{name} {protocol}");
                assert_eq!(m.tokens, enc.tokens.len());
                assert_eq!(m.compression_ratio, Some(enc.tokens.len() as f64 / (9.0 * m.faces_encoded as f64)));
                assert_eq!(m.compression_ratio_input, Some(enc.tokens.len() as f64 / 72.0));
                let occ: u32 = m.locality.iter().map(|&(_, n)| n).sum();
                assert_eq!(occ as usize, enc.occurrences.len(), "{name}: every occurrence profiled once");
                assert!(m.locality.windows(2).all(|w| w[0].0 < w[1].0));
                assert_eq!(m.fits, [true, true]);
            }
        }
    }

    #[test]
    fn shared_rings_give_the_same_figures() {
        let corpus = crate::corpus::builtin_corpus();
        for b in corpus.iter().step_by(4) {
            let mut rings = RingCache::default();
            for name in tokenizers::names() {
                let tok = by_name(name, &Options::default()).unwrap();
                for protocol in [Protocol::Reference, Protocol::Common] {
                    let Ok(prepared) = prepare(tok.as_ref(), &b.mesh, protocol) else { continue };
                    let Ok(enc) = encode(tok.as_ref(), &prepared) else { continue };
                    let alone = measure(tok.as_ref(), &enc, b.mesh.faces.len());
                    assert_eq!(measure_cached(tok.as_ref(), &enc, b.mesh.faces.len(), &mut rings), alone, "{name} {protocol} {}", b.name);
                }
            }
        }
    }

    #[test]
    fn fast_paths_equal_the_reference_functions_on_the_builtin_corpus() {
        let corpus = crate::corpus::builtin_corpus();
        for name in tokenizers::names() {
            let tok = by_name(name, &Options::default()).unwrap();
            for b in corpus.iter().step_by(3) {
                let prepared = prepare(tok.as_ref(), &b.mesh, Protocol::Common).unwrap();
                let enc = match encode(tok.as_ref(), &prepared) {
                    Ok(e) => e,
                    // the reference refuses this mesh (Silksong's structure limits, TreeMeshGPT on non-manifold input)
                    Err(e) if e.contains(": rejected: ") => continue,
                    Err(e) => panic!("{e}"),
                };
                let m = measure(tok.as_ref(), &enc, b.mesh.faces.len());
                assert_eq!(m.local, sequence::local_ratio_variants(&enc, DEFAULT_WINDOW), "{name} {}", b.name);
                let mut want: Vec<u32> = sequence::locality_profile(&enc).into_iter().map(|d| d.unwrap_or(0)).collect();
                want.sort_unstable();
                let got: Vec<u32> = m.locality.iter().flat_map(|&(d, n)| std::iter::repeat_n(d, n as usize)).collect();
                assert_eq!(got, want, "{name} {}", b.name);
                let dec = tok.decode(&enc.tokens, enc.mesh.levels);
                let want_round_trip = if tok.lossy_faces() {
                    tokenizers::roundtrip::same_edges(&dec.mesh, &enc.mesh)
                } else {
                    tokenizers::roundtrip::same_faces(&dec.mesh, &enc.mesh, tok.keeps_orientation())
                };
                assert_eq!(m.round_trip, want_round_trip, "{name} {}", b.name);
                let mut broken = dec.mesh.clone();
                if let Some(f) = broken.faces.first_mut() {
                    f.swap(0, 1);
                }
                assert_eq!(
                    same_face_multiset(&broken, &enc.mesh, tok.keeps_orientation()),
                    tokenizers::roundtrip::same_faces(&broken, &enc.mesh, tok.keeps_orientation())
                );
            }
        }
    }
}
