//! Golden parity for `treemeshgpt`: every `*.treemeshgpt.json` under `../shared/golden/{synthetic,corpus}`
//! is reproduced from its OBJ — `status` (including every rejection with Open3D's own reason),
//! processed mesh, `n_faces`, `n_tokens`, the ids exactly as the reference emits them (STOP = −1,
//! EOS = −2), `input_edges`, `step_targets_zyx`, the repo's `n_seq`, segments, STOP count, and the
//! round trip with orientation.

use std::path::Path;

use serde_json::Value;
use test_support::{golden_files, load_mesh, read_json, shared, triples};
use tokenizers::treemeshgpt::{input_edges, segments, token_vertex, EOS, STOP};
use tokenizers::{by_name, EncodeError, Options};

fn i64s(v: &Value) -> Vec<i64> {
    v.as_array().expect("array").iter().map(|x| x.as_i64().expect("int")).collect()
}

fn first_diff<T: PartialEq>(a: &[T], b: &[T]) -> usize {
    a.iter().zip(b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()))
}

/// Compares one golden; returns a description of the first mismatch.
fn check(path: &Path) -> Result<(), String> {
    let g = read_json(path);
    let obj = path.with_file_name(g["mesh"].as_str().unwrap());
    let mesh = load_mesh(&obj);
    let tok = by_name("treemeshgpt", &Options::default()).unwrap();
    let status = g["status"].as_str().unwrap();
    let prepared = tok.prepare_reference(&mesh).map_err(|e| format!("prep: {e}"))?;
    if prepared.faces_input as u64 != g["n_faces_input"].as_u64().unwrap() {
        return Err(format!("n_faces_input {} vs {}", prepared.faces_input, g["n_faces_input"]));
    }
    let enc = match tok.encode(&prepared.mesh) {
        Err(e @ EncodeError::Rejected(_)) => {
            return if e.to_string() == status { Ok(()) } else { Err(format!("got `{e}`, golden status `{status}`")) };
        }
        Err(e) => return Err(format!("encode: {e} (golden status `{status}`)")),
        Ok(enc) => enc,
    };
    let got_status = if tok.over_limit(&enc) { "ok_over_limit" } else { "ok" };
    if got_status != status {
        return Err(format!("status {got_status} vs {status}"));
    }
    let pm = &g["processed_mesh"];
    if enc.mesh.vertices != triples(&pm["vertices_q"]) {
        let want = triples(&pm["vertices_q"]);
        let at = first_diff(&enc.mesh.vertices, &want);
        return Err(format!(
            "processed vertices differ at {at} (len {} vs {}): {:?} vs {:?}",
            enc.mesh.vertices.len(),
            want.len(),
            enc.mesh.vertices.get(at),
            want.get(at)
        ));
    }
    if enc.mesh.faces != triples(&pm["faces"]) {
        let want = triples(&pm["faces"]);
        let at = first_diff(&enc.mesh.faces, &want);
        return Err(format!("processed faces differ at {at} (len {} vs {})", enc.mesh.faces.len(), want.len()));
    }
    if enc.faces_encoded() as u64 != g["n_faces"].as_u64().unwrap() {
        return Err(format!("n_faces {} vs {}", enc.faces_encoded(), g["n_faces"]));
    }
    if enc.tokens.len() as u64 != g["n_tokens"].as_u64().unwrap() {
        return Err(format!("n_tokens {} vs {}", enc.tokens.len(), g["n_tokens"]));
    }
    let want = i64s(&g["tokens"]);
    let got = tok.reference_ids(&enc.tokens);
    if got != want {
        let at = first_diff(&got, &want);
        return Err(format!("tokens differ at {at} (len {} vs {})", got.len(), want.len()));
    }
    let want_edges: Vec<[i64; 2]> = g["input_edges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let e = i64s(e);
            [e[0], e[1]]
        })
        .collect();
    let got_edges = input_edges(&enc.tokens, enc.mesh.levels);
    if got_edges != want_edges {
        let at = first_diff(&got_edges, &want_edges);
        return Err(format!("input_edges differ at {at} (len {} vs {})", got_edges.len(), want_edges.len()));
    }
    // The z, y, x classes the model is trained on: 128 = STOP, 129 = EOS on the z head.
    let targets: Vec<Vec<i64>> = enc
        .tokens
        .iter()
        .chain(std::iter::once(&EOS))
        .map(|&t| match t {
            STOP => vec![128],
            EOS => vec![129],
            t => token_vertex(t, 128).unwrap().iter().rev().map(|&c| i64::from(c)).collect(),
        })
        .collect();
    let want_targets: Vec<Vec<i64>> = g["step_targets_zyx"].as_array().unwrap().iter().map(i64s).collect();
    if targets != want_targets {
        return Err(format!("step_targets_zyx differ at {}", first_diff(&targets, &want_targets)));
    }
    let n_seg = segments(&enc.tokens, enc.mesh.levels);
    if n_seg as u64 != g["n_segments"].as_u64().unwrap() {
        return Err(format!("n_segments {n_seg} vs {}", g["n_segments"]));
    }
    let n_stop = enc.tokens.iter().filter(|&&t| t == STOP).count();
    if n_stop as u64 != g["n_stop"].as_u64().unwrap() {
        return Err(format!("n_stop {n_stop} vs {}", g["n_stop"]));
    }
    let repo = tok.repo_ratio(&enc).unwrap();
    let want_repo = g["ratio_tokenizer_nseq"].as_f64().unwrap();
    let n_seq = g["n_seq_tokenizer"].as_u64().unwrap() as f64;
    if (repo - want_repo).abs() > 1e-12 || (repo * 9.0 * enc.faces_encoded() as f64 - n_seq).abs() > 1e-6 {
        return Err(format!("repo ratio {repo} vs {want_repo}"));
    }
    let ratio = enc.tokens.len() as f64 / (9 * enc.faces_encoded()) as f64;
    if (ratio - g["ratio"].as_f64().unwrap()).abs() > 1e-12 {
        return Err(format!("ratio {ratio} vs {}", g["ratio"]));
    }
    let dec = tok.decode(&enc.tokens, enc.mesh.levels);
    if !tokenizers::roundtrip::same_faces(&dec.mesh, &enc.mesh, true) {
        return Err("round trip lost faces".into());
    }
    if (dec.invalid_tokens, dec.ignored_tokens) != (0, 0) {
        return Err(format!("decoder counted {} invalid, {} ignored", dec.invalid_tokens, dec.ignored_tokens));
    }
    Ok(())
}

#[test]
fn all_goldens_reproduced() {
    let Some(root) = shared("golden") else { return };
    let files = golden_files(&root, "treemeshgpt");
    assert!(files.len() >= 30, "expected 30 golden files, found {}", files.len());
    let mut failures = Vec::new();
    for p in &files {
        if let Err(e) = check(p) {
            failures.push(format!("{}: {e}", p.file_name().unwrap().to_string_lossy()));
        }
    }
    assert!(failures.is_empty(), "{} of {} goldens differ:\n{}", failures.len(), files.len(), failures.join("\n"));
}

#[test]
fn rejections_counted_like_the_goldens() {
    let Some(root) = shared("golden") else { return };
    let files = golden_files(&root, "treemeshgpt");
    let rejected = files.iter().filter(|p| read_json(p)["status"].as_str().unwrap().starts_with("rejected: ")).count();
    // tokenizers-2.md: the reference rejects 13 of the 30 golden meshes (all corpus meshes)
    assert_eq!(rejected, 13);
}

#[test]
fn worked_example_prefix() {
    let Some(p) = shared("golden/synthetic/cube.obj") else {
        return;
    };
    let tok = by_name("treemeshgpt", &Options::default()).unwrap();
    let enc = tok.encode(&tok.prepare_reference(&load_mesh(&p)).unwrap().mesh).unwrap();
    assert_eq!(tok.reference_ids(&enc.tokens)[..10], [0, 2, 1, 3, 7, 6, 0, -1, 4, 1]);
}
