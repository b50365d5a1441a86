//! Round trips and decoder robustness for `deepmesh` and `meshxl` under both protocols (each
//! scheme's own `prepare_common`): `decode(encode(m))` must give back exactly the encoded faces (as
//! a multiset of grid triangles, with orientation where the scheme keeps it), on random meshes
//! with non-manifold fans, boundaries, isolated, collapsed and duplicate faces, and on the whole
//! shared corpus.

use mesh::prep::Prepared;
use mesh::{Mesh, QuantizedMesh};
use proptest::prelude::*;
use test_support::{corpus_objs, load_mesh};
use tokenizers::roundtrip::{face_key, face_multiset, same_faces};
use tokenizers::{by_name, Options, Tokenizer};

fn all_tokenizers() -> Vec<Box<dyn Tokenizer>> {
    let mut out: Vec<Box<dyn Tokenizer>> = ["deepmesh", "meshxl"].iter().map(|n| by_name(n, &Options::default()).unwrap()).collect();
    out.push(by_name("deepmesh", &Options { fix_centre_u_quirk: true }).unwrap());
    out
}

/// Sorted canonical face keys ([`face_key`]) packed 9 bits per coordinate (grids up to 512).
fn sorted_keys(m: &QuantizedMesh, keep_orientation: bool) -> Vec<u128> {
    assert!(m.levels <= 512);
    let mut k: Vec<u128> = m
        .face_coords()
        .into_iter()
        .map(|f| face_key(f, keep_orientation).iter().flatten().fold(0u128, |acc, &c| (acc << 9) | c as u128))
        .collect();
    k.sort_unstable();
    k
}

/// Encodes `prepared`, checks the encoding's invariants and the round trip; `Err` names the
/// first violated property.
fn check_roundtrip(tok: &dyn Tokenizer, prepared: &Prepared) -> Result<usize, String> {
    let enc = tok.encode(&prepared.mesh).map_err(|e| format!("{}: encode: {e}", tok.name()))?;
    // DeepMesh drops repeated-index faces (its reference does); everything else is kept
    let mut want_faces = prepared.mesh.clone();
    if tok.name() == "deepmesh" {
        want_faces.faces.retain(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
    }
    if sorted_keys(&enc.mesh, true) != sorted_keys(&want_faces, true) {
        return Err(format!("{}: encode changed the face multiset", tok.name()));
    }
    let mut at = 0u32;
    for o in &enc.occurrences {
        if o.start != at || o.end <= o.start || o.vertex as usize >= enc.mesh.vertices.len() {
            return Err(format!("{}: bad occurrence {o:?} at token {at}", tok.name()));
        }
        at = o.end;
    }
    if at as usize != enc.tokens.len() {
        return Err(format!("{}: occurrences end at {at} of {}", tok.name(), enc.tokens.len()));
    }
    let dec = tok.decode(&enc.tokens, enc.mesh.levels);
    if dec.invalid_tokens != 0 || dec.ignored_tokens != 0 {
        return Err(format!("{}: clean stream decoded with {} invalid / {} ignored", tok.name(), dec.invalid_tokens, dec.ignored_tokens));
    }
    let keep = tok.keeps_orientation();
    // MeshXL's decoder welds by coordinate and keeps collapsed faces; DeepMesh never has any
    if sorted_keys(&dec.mesh, keep) != sorted_keys(&enc.mesh, keep) {
        return Err(format!("{}: round trip lost faces ({} vs {})", tok.name(), dec.mesh.faces.len(), enc.mesh.faces.len()));
    }
    let ids = tok.model_input_ids(&enc).ok_or("no model input ids")?;
    if ids.len() != enc.tokens.len() + 2 || ids[1..ids.len() - 1] != tok.reference_ids(&enc.tokens)[..] {
        return Err(format!("{}: model input ids are not BOS + tokens + EOS", tok.name()));
    }
    Ok(enc.tokens.len())
}

/// Random meshes: vertices on a coarse lattice (so some weld), faces from random index triples
/// (non-manifold edges, bowties, isolated faces and repeated indices arise naturally), plus
/// re-inserted copies of some faces, half of them flipped (double-sided duplicates).
fn arb_mesh() -> impl Strategy<Value = Mesh> {
    (4usize..40).prop_flat_map(|n| {
        let verts = prop::collection::vec((0u8..6, 0u8..6, 0u8..6), n);
        let faces = prop::collection::vec((0..n as u32, 0..n as u32, 0..n as u32), 1..60);
        let dups = prop::collection::vec((any::<prop::sample::Index>(), any::<bool>()), 0..8);
        (verts, faces, dups).prop_map(|(v, f, d)| {
            let positions = v.iter().map(|&(x, y, z)| [x as f64 * 0.37, y as f64 - 2.0, z as f64 * 1.9]).collect();
            let mut faces: Vec<[u32; 3]> = f.iter().map(|&(a, b, c)| [a, b, c]).collect();
            for (i, flip) in d {
                let g = faces[i.index(faces.len())];
                faces.push(if flip { [g[0], g[2], g[1]] } else { g });
            }
            Mesh::new(positions, faces)
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 160, ..ProptestConfig::default() })]

    #[test]
    fn random_meshes_round_trip_both_protocols(m in arb_mesh()) {
        for tok in all_tokenizers() {
            for (protocol, prepared) in [("reference", tok.prepare_reference(&m)), ("common", tok.prepare_common(&m))] {
                let Ok(prepared) = prepared else { continue }; // everything collapsed / zero extent
                if let Err(e) = check_roundtrip(tok.as_ref(), &prepared) {
                    prop_assert!(false, "{protocol}: {e}");
                }
            }
        }
    }

    #[test]
    fn decoders_survive_arbitrary_streams(stream in prop::collection::vec(
        prop_oneof![0u32..4800, any::<u32>(), 576u32..4672, 4672u32..4736, 0u32..140], 0..300)) {
        for tok in all_tokenizers() {
            for levels in [512, 128, 64] {
                let d = tok.decode(&stream, levels);
                prop_assert!(d.invalid_tokens + d.ignored_tokens <= stream.len() + d.mesh.faces.len());
                for f in &d.mesh.faces {
                    prop_assert!(f.iter().all(|&i| (i as usize) < d.mesh.vertices.len()));
                }
                prop_assert!(d.mesh.vertices.iter().flatten().all(|&c| c < levels));
            }
        }
    }

    #[test]
    fn truncated_encodings_decode_to_a_subset(m in arb_mesh(), cut in any::<prop::sample::Index>()) {
        for tok in all_tokenizers() {
            let Ok(prepared) = tok.prepare_reference(&m) else { continue };
            let enc = tok.encode(&prepared.mesh).unwrap();
            let cut = cut.index(enc.tokens.len() + 1);
            let d = tok.decode(&enc.tokens[..cut], enc.mesh.levels);
            let full = face_multiset(&enc.mesh, tok.keeps_orientation());
            for (k, n) in face_multiset(&d.mesh, tok.keeps_orientation()) {
                prop_assert!(full.get(&k).copied().unwrap_or(0) >= n, "{}: prefix decoded a face not encoded", tok.name());
            }
        }
    }
}

#[test]
fn deepmesh_needs_its_512_grid() {
    let m = QuantizedMesh { levels: 128, vertices: vec![[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: vec![[0, 1, 2]] };
    let tok = by_name("deepmesh", &Options::default()).unwrap();
    assert!(matches!(tok.encode(&m), Err(tokenizers::EncodeError::Levels { got: 128, .. })));
    assert!(!tok.shares_common_protocol());
    let tet = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    );
    let common = mesh::prep::common_protocol(&tet).unwrap();
    let own = tok.prepare_common(&tet).unwrap();
    assert_eq!(own.mesh.levels, 512);
    assert_eq!(own.mesh.faces, common.mesh.faces, "common = the same faces as every other scheme");
    for (a, b) in own.mesh.vertices.iter().zip(&common.mesh.vertices) {
        assert_eq!(*a, b.map(|c| 4 * c + 2));
    }
}

#[test]
fn deepmesh_quirk_fix_only_drops_tokens() {
    // Two closed 4-fans on the 512 grid whose ring vertices share the centre's patch and block:
    // the reference re-emits patch and block for the second shell's first ring vertex, the fix
    // emits only the offset there.
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for base in [[300u32, 300, 300], [20, 20, 20]] {
        let o = vertices.len() as u32;
        let [x, y, z] = base;
        vertices.extend([[x, y, z], [x, y + 1, z], [x, y, z + 1], [x, y - 1, z], [x, y, z - 1]]);
        faces.extend([[o, o + 1, o + 2], [o, o + 2, o + 3], [o, o + 3, o + 4], [o, o + 4, o + 1]]);
    }
    let m = QuantizedMesh { levels: 512, vertices, faces };
    let a = by_name("deepmesh", &Options::default()).unwrap();
    let b = by_name("deepmesh", &Options { fix_centre_u_quirk: true }).unwrap();
    let (ea, eb) = (a.encode(&m).unwrap(), b.encode(&m).unwrap());
    assert_eq!(ea.tokens.len() - eb.tokens.len(), 2);
    assert!(same_faces(&b.decode(&eb.tokens, 512).mesh, &eb.mesh, false));
}

#[test]
fn whole_corpus_round_trips_both_protocols() {
    let Some(files) = corpus_objs() else { return };
    assert_eq!(files.len(), 1500);
    let toks: Vec<Box<dyn Tokenizer>> = ["deepmesh", "meshxl"].iter().map(|n| by_name(n, &Options::default()).unwrap()).collect();
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = files
            .chunks(files.len().div_ceil(2))
            .map(|chunk| {
                let toks = &toks;
                s.spawn(move || {
                    let mut bad = Vec::new();
                    for p in chunk {
                        let m = load_mesh(p);
                        for tok in toks {
                            for prep in [tok.prepare_reference(&m), tok.prepare_common(&m)] {
                                let prep = prep.unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                                if let Err(e) = check_roundtrip(tok.as_ref(), &prep) {
                                    bad.push(format!("{}: {e}", p.display()));
                                }
                            }
                        }
                    }
                    bad
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    assert!(failures.is_empty(), "{} failures, first: {:?}", failures.len(), &failures[..failures.len().min(5)]);
}
