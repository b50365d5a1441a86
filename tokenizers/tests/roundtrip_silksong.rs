//! Round trips and decoder robustness for `silksong`. Its reference decoder recovers faces
//! lossily, so the round trip compares the **edge graph** the tokens encode:
//! * every decoded edge is an edge of the processed mesh (grid coordinates), and the two edge
//!   multisets are equal exactly when no processed edge spans two or more layers (the encoder's
//!   own loss, counted in `Trace::edges_lost`);
//! * under both protocols, on the builtin corpus, on random meshes (proptest: fans, boundaries,
//!   duplicates, collapsed faces) and on the shared corpus OBJs when `../shared` exists;
//! * the face recovery rate of the reference decoder is printed (it is a property of the scheme,
//!   not a pass/fail criterion);
//! * the decoder never panics on arbitrary streams; a clean encoding decodes with no invalid or
//!   ignored tokens.

use mesh::prep::common_protocol;
use mesh::{Mesh, QuantizedMesh};
use proptest::prelude::*;
use tokenizers::silksong::{self, Silksong};
use tokenizers::{EncodeError, Tokenizer};

/// Checks one grid mesh; `Ok(Some(faces_recovered))` when encoded, `Ok(None)` when the reference
/// would reject it.
fn check(m: &QuantizedMesh) -> Result<Option<bool>, String> {
    let (enc, trace) = match silksong::encode_with_trace(m) {
        Ok(x) => x,
        Err(EncodeError::Rejected(_)) | Err(EncodeError::Empty) => return Ok(None),
        Err(e) => return Err(format!("encode failed: {e}")),
    };
    let tok = Silksong;
    for o in &enc.occurrences {
        if o.end != o.start + 2
            || o.end as usize > enc.tokens.len()
            || o.vertex as usize >= enc.mesh.vertices.len()
        {
            return Err(format!("bad occurrence {o:?}"));
        }
    }
    let dec = silksong::decode_full(&enc.tokens);
    if dec.invalid_tokens != 0 || dec.ignored_tokens != 0 {
        return Err(format!(
            "clean encoding decoded with {} invalid / {} ignored",
            dec.invalid_tokens, dec.ignored_tokens
        ));
    }
    let got = silksong::edge_multiset_decoded(&dec);
    let want = silksong::edge_multiset_mesh(&enc.mesh);
    let mut w = want.clone();
    for e in &got {
        match w.binary_search(e) {
            Ok(k) => {
                w.remove(k);
            }
            Err(_) => return Err(format!("decoded edge {e:?} is not a processed edge")),
        }
    }
    if (got == want) != (trace.edges_lost == 0) {
        return Err(format!(
            "edges equal = {}, but {} edges span >= 2 layers",
            got == want,
            trace.edges_lost
        ));
    }
    if got.len() + trace.edges_lost != want.len() {
        return Err(format!(
            "{} decoded + {} lost != {} processed edges",
            got.len(),
            trace.edges_lost,
            want.len()
        ));
    }
    let vertices = enc.mesh.vertices.len();
    if dec.vertices.len() != trace.layers.iter().flatten().map(Vec::len).sum::<usize>()
        || vertices == 0
    {
        return Err("decoded vertex count differs from the layered vertices".into());
    }
    let decoded = tok.decode(&enc.tokens, 128);
    let key = |f: [[u32; 3]; 3]| {
        let mut f = f;
        f.sort_unstable();
        f
    };
    let mut a: Vec<_> = decoded.mesh.face_coords().into_iter().map(key).collect();
    let mut b: Vec<_> = enc.mesh.face_coords().into_iter().map(key).collect();
    a.sort_unstable();
    b.sort_unstable();
    Ok(Some(a == b))
}

fn builtin_meshes() -> Vec<(String, Mesh)> {
    mesh::builtin::corpus()
        .into_iter()
        .map(|b| (b.name.to_string(), b.mesh))
        .collect()
}

#[test]
fn builtin_corpus_round_trips_both_protocols() {
    let tok = Silksong;
    let (mut encoded, mut recovered, mut rejected) = (0, 0, 0);
    let mut failures = vec![];
    for (name, m) in builtin_meshes() {
        for (protocol, prepared) in [
            ("reference", tok.prepare_reference(&m)),
            ("common", tok.prepare_common(&m)),
        ] {
            let Ok(p) = prepared else { continue };
            match check(&p.mesh) {
                Ok(Some(faces)) => {
                    encoded += 1;
                    recovered += usize::from(faces);
                }
                Ok(None) => rejected += 1,
                Err(e) => failures.push(format!("{name} ({protocol}): {e}")),
            }
        }
    }
    eprintln!("silksong builtin: {encoded} encoded, {rejected} rejected, faces recovered by the reference decoder on {recovered}/{encoded}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(encoded >= 100, "most builtin meshes encode ({encoded})");
}

#[test]
fn shared_corpus_round_trips() {
    let Some(files) = test_support::corpus_objs() else {
        return;
    };
    let tok = Silksong;
    let (mut encoded, mut recovered) = (0, 0);
    let mut failures = vec![];
    // every 5th file keeps the test at ~30 s; the silksong_corpus example runs all 1,500
    for path in files.iter().step_by(5) {
        let m = test_support::load_mesh(path);
        let Ok(p) = tok.prepare_reference(&m) else {
            continue;
        };
        match check(&p.mesh) {
            Ok(Some(f)) => {
                encoded += 1;
                recovered += usize::from(f);
            }
            Ok(None) => {}
            Err(e) => failures.push(format!("{}: {e}", path.display())),
        }
    }
    eprintln!("silksong shared corpus (every 5th): {encoded} encoded, faces recovered on {recovered}/{encoded}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Random grid meshes: a jittered triangulated patch plus extra fan / duplicate / collapsed faces.
fn random_mesh() -> impl Strategy<Value = QuantizedMesh> {
    (
        2usize..7,
        2usize..7,
        prop::collection::vec(0u32..128, 3..60),
        prop::collection::vec((0usize..64, 0usize..64, 0usize..64), 0..8),
    )
        .prop_map(|(nx, ny, jitter, extra)| {
            let mut vertices = Vec::new();
            for j in 0..=ny {
                for i in 0..=nx {
                    let k = vertices.len();
                    let z = jitter[k % jitter.len()] % 9;
                    vertices.push([(i * 120 / nx) as u32, (j * 120 / ny) as u32, z + 3]);
                }
            }
            let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
            let mut faces = Vec::new();
            for j in 0..ny {
                for i in 0..nx {
                    faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                    faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
            let n = vertices.len();
            for (a, b, c) in extra {
                faces.push([(a % n) as u32, (b % n) as u32, (c % n) as u32]);
            }
            QuantizedMesh {
                levels: 128,
                vertices,
                faces,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn random_meshes_round_trip_their_edge_graph(m in random_mesh()) {
        if let Err(e) = check(&m) {
            return Err(TestCaseError::fail(e));
        }
        let mesh = Mesh { positions: m.vertices.iter().map(|v| v.map(f64::from)).collect(), faces: m.faces.clone() };
        if let Ok(p) = common_protocol(&mesh) {
            if let Err(e) = check(&p.mesh) {
                return Err(TestCaseError::fail(format!("common: {e}")));
            }
        }
    }

    #[test]
    fn decoder_never_panics_on_arbitrary_streams(tokens in prop::collection::vec(0u32..10300, 0..400)) {
        let d = silksong::decode_full(&tokens);
        prop_assert!(d.invalid_tokens + d.ignored_tokens <= tokens.len());
        let _ = Silksong.decode(&tokens, 128);
    }

    #[test]
    fn decoder_never_panics_on_mutated_encodings(cut in 0usize..300, flips in prop::collection::vec((0usize..300, 0u32..10267), 0..6)) {
        let m = mesh::builtin::corpus().into_iter().next().unwrap().mesh;
        let enc = Silksong.encode(&Silksong.prepare_reference(&m).unwrap().mesh).unwrap();
        let mut t = enc.tokens.clone();
        for (k, v) in flips {
            if !t.is_empty() {
                let n = t.len();
                t[k % n] = v;
            }
        }
        t.truncate(cut.min(t.len()));
        let _ = silksong::decode_full(&t);
        let _ = Silksong.decode(&t, 128);
    }
}
