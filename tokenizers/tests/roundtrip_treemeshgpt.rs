//! Round trips, rejections and decoder robustness for `treemeshgpt` under both protocols:
//! `decode(encode(m))` gives back exactly the encoded faces *with orientation*; `encode` keeps
//! every prepared face except rotated duplicates (Open3D's purge); a mesh is rejected exactly when
//! a directed edge repeats or a vertex has two outgoing boundary edges; the decoder never panics.
//! The corpus figures (mean ratio, rejections at 7 bits) are an ignored-by-default test.

use std::collections::HashMap;

use mesh::prep::{common_protocol, Prepared};
use mesh::{Mesh, QuantizedMesh};
use proptest::prelude::*;
use test_support::{corpus_objs, load_mesh};
use tokenizers::roundtrip::{face_key, face_multiset};
use tokenizers::treemeshgpt::halfedge::{DUPLICATED_HALF_EDGES, INVALID_VERTEX};
use tokenizers::treemeshgpt::{EOS, STOP};
use tokenizers::{by_name, EncodeError, Tokenizer};

fn tok() -> Box<dyn Tokenizer> {
    by_name("treemeshgpt", &Default::default()).unwrap()
}

type Keys = HashMap<[[u32; 3]; 3], usize>;

/// The prepared faces as Open3D keeps them: one per rotation class (orientation kept).
fn purged_keys(m: &QuantizedMesh) -> Keys {
    face_multiset(m, true).into_keys().map(|k| (k, 1)).collect()
}

/// Encodes `prepared` and checks the contract; `Ok(None)` for a rejection (checked against an
/// independent manifold test), `Ok(Some(tokens))` for an encoding.
fn check(tok: &dyn Tokenizer, prepared: &Prepared) -> Result<Option<usize>, String> {
    let expect = manifold_verdict(&prepared.mesh);
    let enc = match tok.encode(&prepared.mesh) {
        Err(EncodeError::Rejected(why)) => {
            return if expect == Err(why.as_str()) {
                Ok(None)
            } else {
                Err(format!("rejected `{why}`, expected {expect:?}"))
            }
        }
        Err(e) => return Err(format!("encode: {e}")),
        Ok(enc) => enc,
    };
    if let Err(why) = expect {
        return Err(format!("accepted, expected `{why}`"));
    }
    if face_multiset(&enc.mesh, true) != purged_keys(&prepared.mesh) {
        return Err("encode changed the faces beyond the rotated-duplicate purge".into());
    }
    let mut next = 0;
    for o in &enc.occurrences {
        let t = o.start as usize;
        if t < next || o.end != o.start + 1 || enc.tokens[t] == STOP || o.vertex as usize >= enc.mesh.vertices.len() {
            return Err(format!("bad occurrence {o:?}"));
        }
        next = t + 1;
    }
    let vertex_tokens = enc.tokens.iter().filter(|&&t| t != STOP).count();
    if vertex_tokens != enc.occurrences.len() || enc.tokens.contains(&EOS) {
        return Err("occurrences do not cover the vertex steps".into());
    }
    let dec = tok.decode(&enc.tokens, enc.mesh.levels);
    if dec.invalid_tokens != 0 || dec.ignored_tokens != 0 {
        return Err(format!(
            "clean stream decoded with {} invalid / {} ignored",
            dec.invalid_tokens, dec.ignored_tokens
        ));
    }
    if dec.mesh.faces.len() != enc.mesh.faces.len() || face_multiset(&dec.mesh, true) != face_multiset(&enc.mesh, true)
    {
        return Err(format!("round trip lost faces ({} vs {})", dec.mesh.faces.len(), enc.mesh.faces.len()));
    }
    // The reference ids: one per step plus the final EOS, vertex ids index the encoded vertices.
    let ids = tok.reference_ids(&enc.tokens);
    if ids.len() != enc.tokens.len() + 1 || ids.last() != Some(&-2) {
        return Err("reference ids lack the final EOS".into());
    }
    for (o, &id) in enc.occurrences.iter().zip(ids.iter().filter(|&&i| i >= 0)) {
        if i64::from(o.vertex) != id {
            return Err(format!("reference id {id} for vertex {}", o.vertex));
        }
    }
    Ok(Some(enc.tokens.len()))
}

/// Independent manifold test on grid coordinates (not the port's half-edge code): after welding
/// equal points and dropping collapsed faces and rotated duplicates, a directed edge used twice
/// is Open3D's "Duplicated half-edges"; else a vertex starting two boundary edges is its
/// "Invalid vertex".
fn manifold_verdict(m: &QuantizedMesh) -> Result<(), &'static str> {
    let mut faces: Vec<[[u32; 3]; 3]> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for f in m.face_coords() {
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            continue;
        }
        if seen.insert(face_key(f, true)) {
            faces.push(f);
        }
    }
    let mut directed: HashMap<([u32; 3], [u32; 3]), usize> = HashMap::new();
    for f in &faces {
        for k in 0..3 {
            *directed.entry((f[k], f[(k + 1) % 3])).or_default() += 1;
        }
    }
    if directed.values().any(|&n| n > 1) {
        return Err(DUPLICATED_HALF_EDGES);
    }
    let mut boundary_out: HashMap<[u32; 3], usize> = HashMap::new();
    for &(a, b) in directed.keys() {
        if !directed.contains_key(&(b, a)) {
            *boundary_out.entry(a).or_default() += 1;
        }
    }
    if boundary_out.values().any(|&n| n > 1) {
        return Err(INVALID_VERTEX);
    }
    Ok(())
}

/// Random meshes on a coarse lattice (some points weld): random faces (mostly rejected) and
/// closed or open strips of a consistently oriented grid (mostly accepted), plus copies.
fn arb_mesh() -> impl Strategy<Value = Mesh> {
    let soup = (4usize..30).prop_flat_map(|n| {
        let verts = prop::collection::vec((0u8..6, 0u8..6, 0u8..6), n);
        let faces = prop::collection::vec((0..n as u32, 0..n as u32, 0..n as u32), 1..40);
        (verts, faces).prop_map(|(v, f)| {
            let positions = v.iter().map(|&(x, y, z)| [x as f64 * 0.37, y as f64 - 2.0, z as f64 * 1.9]).collect();
            Mesh::new(positions, f.iter().map(|&(a, b, c)| [a, b, c]).collect())
        })
    });
    // A w×h grid of quads split in two, with random holes, rotations and one optional extra copy.
    let grid = (2u32..7, 2u32..7, prop::collection::vec(any::<(bool, u8)>(), 36), any::<Option<prop::sample::Index>>())
        .prop_map(|(w, h, cells, copy)| {
            let id = |i: u32, j: u32| j * (w + 1) + i;
            let positions =
                (0..=h).flat_map(|j| (0..=w).map(move |i| [i as f64, j as f64, ((i * j) % 3) as f64 * 0.3])).collect();
            let mut faces = Vec::new();
            for j in 0..h {
                for i in 0..w {
                    let (keep, rot) = cells[(j * w + i) as usize % cells.len()];
                    if !keep && faces.len() > 2 {
                        continue;
                    }
                    let mut a = [id(i, j), id(i + 1, j), id(i + 1, j + 1)];
                    let mut b = [id(i, j), id(i + 1, j + 1), id(i, j + 1)];
                    a.rotate_left(rot as usize % 3);
                    b.rotate_left((rot / 3) as usize % 3);
                    faces.extend([a, b]);
                }
            }
            if let Some(ix) = copy {
                let mut f: [u32; 3] = faces[ix.index(faces.len())];
                f.rotate_left(1); // a rotated duplicate: purged, not rejected
                faces.push(f);
            }
            Mesh::new(positions, faces)
        });
    prop_oneof![soup, grid]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_meshes_round_trip_or_are_rejected_like_open3d(m in arb_mesh()) {
        let tok = tok();
        for (protocol, prepared) in [("reference", tok.prepare_reference(&m)), ("common", common_protocol(&m))] {
            let Ok(prepared) = prepared else { continue };
            if let Err(e) = check(tok.as_ref(), &prepared) {
                prop_assert!(false, "{protocol}: {e}");
            }
        }
    }

    #[test]
    fn decoder_survives_arbitrary_streams(stream in prop::collection::vec(
        prop_oneof![0u32..4096, Just(STOP), Just(EOS), any::<u32>(), 0u32..2_097_152], 0..300)) {
        let tok = tok();
        for levels in [128, 16, 1, 0] {
            let d = tok.decode(&stream, levels);
            prop_assert!(d.invalid_tokens + d.ignored_tokens <= stream.len());
            for f in &d.mesh.faces {
                prop_assert!(f.iter().all(|&i| (i as usize) < d.mesh.vertices.len()));
            }
            prop_assert!(d.mesh.vertices.iter().flatten().all(|&c| c < levels.max(1)));
            let _ = tokenizers::treemeshgpt::input_edges(&stream, levels);
            let _ = tok.reference_ids(&stream);
        }
    }

    #[test]
    fn truncated_encodings_decode_to_a_subset(m in arb_mesh(), cut in any::<prop::sample::Index>()) {
        let tok = tok();
        let Ok(prepared) = tok.prepare_reference(&m) else { return Ok(()) };
        let Ok(enc) = tok.encode(&prepared.mesh) else { return Ok(()) };
        let cut = cut.index(enc.tokens.len() + 1);
        let d = tok.decode(&enc.tokens[..cut], 128);
        let full = face_multiset(&enc.mesh, true);
        for (k, n) in face_multiset(&d.mesh, true) {
            prop_assert!(full.get(&k).copied().unwrap_or(0) >= n, "prefix decoded a face not encoded");
        }
    }
}

#[test]
fn builtin_corpus_round_trips_both_protocols() {
    let tok = tok();
    let mut encoded = 0;
    for b in mesh::builtin::corpus() {
        for prepared in [tok.prepare_reference(&b.mesh).unwrap(), common_protocol(&b.mesh).unwrap()] {
            match check(tok.as_ref(), &prepared) {
                Ok(Some(_)) => encoded += 1,
                Ok(None) => {}
                Err(e) => panic!("{}: {e}", b.name),
            }
        }
    }
    // Quantisation can make a builtin mesh non-manifold, but most must survive.
    assert!(encoded > mesh::builtin::corpus().len(), "only {encoded} builtin encodings accepted");
}

#[test]
fn over_limit_and_rejection_reasons() {
    let tok = tok();
    // 2 × 2,760 faces: a closed-free grid strip over the repo's 5,500-face limit
    let (w, h) = (60u32, 46u32);
    let id = |i: u32, j: u32| j * (w + 1) + i;
    let vertices = (0..=h).flat_map(|j| (0..=w).map(move |i| [i, j, (i + j) % 2])).collect();
    let faces = (0..h)
        .flat_map(|j| {
            (0..w).flat_map(move |i| {
                [[id(i, j), id(i + 1, j), id(i + 1, j + 1)], [id(i, j), id(i + 1, j + 1), id(i, j + 1)]]
            })
        })
        .collect();
    let big = QuantizedMesh { levels: 128, vertices, faces };
    let enc = tok.encode(&big).unwrap();
    assert!(tok.over_limit(&enc) && enc.faces_encoded() == 5520);
    let bow_tie = QuantizedMesh {
        levels: 128,
        vertices: vec![[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5], [6, 5, 5]],
        faces: vec![[0, 1, 2], [0, 3, 4]],
    };
    assert_eq!(tok.encode(&bow_tie).unwrap_err().to_string(), "rejected: ComputeHalfEdges failed. Invalid vertex.");
    let fin = QuantizedMesh {
        levels: 128,
        vertices: vec![[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]],
        faces: vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]],
    };
    assert_eq!(tok.encode(&fin).unwrap_err().to_string(), "rejected: ComputeHalfEdges failed. Duplicated half-edges.");
}

/// Every shared corpus mesh under both protocols: exact oriented round trip, or a rejection that
/// the independent manifold test agrees with.
#[test]
fn whole_corpus_round_trips_or_is_rejected_like_open3d() {
    let Some(files) = corpus_objs() else { return };
    assert_eq!(files.len(), 1500);
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = files
            .chunks(files.len().div_ceil(2))
            .map(|chunk| {
                s.spawn(move || {
                    let tok = tok();
                    let mut bad = Vec::new();
                    for p in chunk {
                        let m = load_mesh(p);
                        for prepared in [tok.prepare_reference(&m), common_protocol(&m)] {
                            let prepared = prepared.unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                            if let Err(e) = check(tok.as_ref(), &prepared) {
                                bad.push(format!("{}: {e}", p.display()));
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

/// Mean ratio and rejections on the 1,500 shared meshes under the reference protocol, against the
/// figures measured with the authors' code (tokenizers-2.md: 678 ok, 822 rejected = 804
/// duplicated half-edges + 18 invalid vertex, mean ratio 0.2270, repo n_seq 0.2246).
/// `cargo test --release -p tokenizers --test roundtrip_treemeshgpt -- --ignored --nocapture`
#[test]
#[ignore = "whole corpus, ~15 s; run explicitly"]
fn corpus_figures_match_the_reference_run() {
    let Some(files) = corpus_objs() else { return };
    let tok = tok();
    let mut reasons: HashMap<String, usize> = HashMap::new();
    let (mut ok, mut ratio, mut repo) = (0usize, 0.0f64, 0.0f64);
    let (mut common_ok, mut common_ratio) = (0usize, 0.0f64);
    for p in &files {
        let m = load_mesh(p);
        let prepared = tok.prepare_reference(&m).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        match tok.encode(&prepared.mesh) {
            Ok(enc) => {
                ok += 1;
                ratio += enc.tokens.len() as f64 / (9 * enc.faces_encoded()) as f64;
                repo += tok.repo_ratio(&enc).unwrap();
                let dec = tok.decode(&enc.tokens, 128);
                assert!(dec.mesh.faces.len() == enc.mesh.faces.len(), "{}: round trip", p.display());
            }
            Err(EncodeError::Rejected(why)) => *reasons.entry(why).or_default() += 1,
            Err(e) => panic!("{}: {e}", p.display()),
        }
        if let Ok(enc) =
            common_protocol(&m).map_err(|e| e.to_string()).and_then(|c| tok.encode(&c.mesh).map_err(|e| e.to_string()))
        {
            common_ok += 1;
            common_ratio += enc.tokens.len() as f64 / (9 * enc.faces_encoded()) as f64;
        }
    }
    let rejected: usize = reasons.values().sum();
    println!(
        "treemeshgpt corpus: {ok} ok, {rejected} rejected {reasons:?}; mean ratio {:.5}, repo n_seq {:.5}; common protocol: {common_ok} ok, mean ratio {:.5}",
        ratio / ok as f64,
        repo / ok as f64,
        common_ratio / common_ok as f64
    );
    assert_eq!((ok, rejected), (678, 822));
    assert_eq!(reasons.get(DUPLICATED_HALF_EDGES), Some(&804));
    assert_eq!(reasons.get(INVALID_VERTEX), Some(&18));
    assert!((repo / ok as f64 - 0.2246).abs() < 5e-5);
    assert!((ratio / ok as f64 - 0.2270).abs() < 5e-5);
}
