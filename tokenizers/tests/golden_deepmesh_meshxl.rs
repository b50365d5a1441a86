//! Golden parity: every `*.deepmesh.json` and `*.meshxl.json` under
//! `../shared/golden/{synthetic,corpus}` is reproduced from its OBJ — processed mesh, face count,
//! status (`ok` / `ok_over_limit`), tokens and model input ids element for element, DeepMesh's
//! shells, and the round trip.

use std::path::{Path, PathBuf};

use serde_json::Value;
use test_support::{golden_files, load_mesh, read_json, shared, triples, u32s};
use tokenizers::shell::{shells, Traversal};
use tokenizers::{by_name, Options};

/// Golden suffix → the tokenizer that must reproduce it.
const PIPELINES: [(&str, &str); 2] = [("deepmesh", "deepmesh"), ("meshxl", "meshxl")];

fn goldens() -> Option<Vec<(PathBuf, &'static str)>> {
    let root = shared("golden")?;
    Some(PIPELINES.iter().flat_map(|&(suffix, tok)| golden_files(&root, suffix).into_iter().map(move |p| (p, tok))).collect())
}

fn ints(v: &Value) -> Vec<i64> {
    v.as_array().expect("array").iter().map(|x| x.as_i64().expect("int")).collect()
}

fn first_diff<T: PartialEq>(a: &[T], b: &[T]) -> usize {
    a.iter().zip(b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()))
}

/// Compares one golden; returns a description of the first mismatch.
fn check(path: &Path, tok_name: &str) -> Result<(), String> {
    let g = read_json(path);
    let obj = path.with_file_name(g["mesh"].as_str().unwrap());
    let mesh = load_mesh(&obj);
    let tok = by_name(tok_name, &Options::default()).unwrap();
    let prepared = tok.prepare_reference(&mesh).map_err(|e| format!("prep: {e}"))?;
    let pm = &g["processed_mesh"];
    let want_v = triples(&pm["vertices_q"]);
    if prepared.mesh.vertices != want_v {
        let at = first_diff(&prepared.mesh.vertices, &want_v);
        return Err(format!("processed vertices differ at {at} (len {} vs {})", prepared.mesh.vertices.len(), want_v.len()));
    }
    let want_f = triples(&pm["faces"]);
    if prepared.mesh.faces != want_f {
        let at = first_diff(&prepared.mesh.faces, &want_f);
        return Err(format!("processed faces differ at {at} (len {} vs {})", prepared.mesh.faces.len(), want_f.len()));
    }
    if prepared.faces_input as u64 != g["n_faces_input"].as_u64().unwrap() {
        return Err(format!("n_faces_input {} vs {}", prepared.faces_input, g["n_faces_input"]));
    }
    if let Some(want) = g.get("shells") {
        let got: Vec<Vec<u32>> = shells(&prepared.mesh, Traversal::Release, true)
            .into_iter()
            .map(|s| std::iter::once(s.centre).chain(s.ring).collect())
            .collect();
        let want: Vec<Vec<u32>> = want.as_array().unwrap().iter().map(u32s).collect();
        if got != want {
            return Err(format!("shells differ at {} ({} vs {})", first_diff(&got, &want), got.len(), want.len()));
        }
    }
    let enc = tok.encode(&prepared.mesh).map_err(|e| format!("encode: {e}"))?;
    if enc.mesh != prepared.mesh {
        return Err("encode reordered a reference-prepared mesh".into());
    }
    if enc.faces_encoded() as u64 != g["n_faces"].as_u64().unwrap() {
        return Err(format!("n_faces {} vs {}", enc.faces_encoded(), g["n_faces"]));
    }
    let status = if tok.over_limit(&enc) { "ok_over_limit" } else { "ok" };
    if status != g["status"].as_str().unwrap() {
        return Err(format!("status {status} vs {}", g["status"]));
    }
    let want = u32s(&g["tokens"]);
    if enc.tokens != want {
        return Err(format!("tokens differ at {} (len {} vs {})", first_diff(&enc.tokens, &want), enc.tokens.len(), want.len()));
    }
    if tok.reference_ids(&enc.tokens) != ints(&g["tokens"]) {
        return Err("reference ids differ from the golden tokens".into());
    }
    let want_model = g.get("model_input_ids").map(ints);
    if tok.model_input_ids(&enc) != want_model {
        return Err("model input ids differ".into());
    }
    let dec = tok.decode(&enc.tokens, enc.mesh.levels);
    if dec.invalid_tokens != 0 || dec.ignored_tokens != 0 {
        return Err(format!("clean stream decoded with {} invalid / {} ignored", dec.invalid_tokens, dec.ignored_tokens));
    }
    let round_trip = tokenizers::roundtrip::same_faces(&dec.mesh, &enc.mesh, tok.keeps_orientation());
    if round_trip != g["roundtrip_faces_match"].as_bool().unwrap() {
        return Err(format!("round trip {round_trip} vs golden {}", g["roundtrip_faces_match"]));
    }
    Ok(())
}

#[test]
fn all_goldens_reproduced() {
    let Some(files) = goldens() else { return };
    let mut failures = Vec::new();
    for (p, tok) in &files {
        if let Err(e) = check(p, tok) {
            failures.push(format!("{} [{tok}]: {e}", p.file_name().unwrap().to_string_lossy()));
        }
    }
    assert!(files.len() >= 60, "expected 60 golden files, found {}", files.len());
    assert!(failures.is_empty(), "{} of {} goldens differ:\n{}", failures.len(), files.len(), failures.join("\n"));
}

#[test]
fn worked_example_prefixes() {
    let Some(p) = shared("golden/synthetic/cube.obj") else { return };
    let mesh = load_mesh(&p);
    let enc = |name: &str| {
        let tok = by_name(name, &Options::default()).unwrap();
        tok.encode(&tok.prepare_reference(&mesh).unwrap().mesh).unwrap()
    };
    let deepmesh = enc("deepmesh");
    assert_eq!(deepmesh.tokens.len(), 54);
    assert_eq!(deepmesh.tokens[..9], [48, 512, 1548, 0, 64, 3852, 12, 120, 3708]);
    // the second shell opens with the marked centre patch 4672 + 15
    assert_eq!(deepmesh.tokens[21], 4687);
    let meshxl = enc("meshxl");
    assert_eq!(meshxl.tokens.len(), 108);
    assert_eq!(meshxl.tokens[..9], [0, 0, 127, 0, 127, 127, 0, 0, 0]);
}
