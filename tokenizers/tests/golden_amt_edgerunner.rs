//! Parity with the original AMT and EdgeRunner code: every `*.amt.json` / `*.edgerunner.json` in
//! `../shared/golden/{synthetic,corpus}` is rebuilt from its OBJ (our reference preprocessing + our
//! encoder) and compared element for element: processed mesh, token sequence, face count, vertex
//! occurrences, and for EdgeRunner the normalised f64 positions, face order/type and submeshes.

use std::path::{Path, PathBuf};

use mesh::prep::reference::amt::amt_reference;
use mesh::prep::reference::edgerunner::{edgerunner_normalize, edgerunner_reference};
use serde_json::Value;
use test_support::{golden_files, load_mesh, obj_for, read_json, rows, shared, triples, u32s};
use tokenizers::edgerunner::{encode_with_trace, FaceOp};
use tokenizers::Tokenizer;

/// Every golden of one pipeline with its parsed JSON.
fn goldens(root: &Path, suffix: &str) -> Vec<(PathBuf, Value)> {
    golden_files(root, suffix).into_iter().map(|f| {
        let v = read_json(&f);
        (f, v)
    }).collect()
}

/// Golden `vertex_occurrences` rows `[vertex, start, end, slot]`.
fn ints(v: &Value) -> Vec<i64> {
    v.as_array().expect("array").iter().map(|x| x.as_i64().expect("int")).collect()
}

fn occurrences(v: &Value) -> Vec<[u32; 4]> {
    rows::<4>(v)
}

fn ours(enc: &tokenizers::Encoding) -> Vec<[u32; 4]> {
    enc.occurrences.iter().enumerate().map(|(k, o)| [o.vertex, o.start, o.end, k as u32]).collect()
}

#[test]
fn amt_goldens_match_element_for_element() {
    let Some(root) = shared("golden") else { return };
    let files = goldens(&root, "amt");
    assert!(files.len() >= 6, "expected the synthetic and corpus AMT goldens");
    let mut failures = vec![];
    for (path, g) in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let mesh = load_mesh(&obj_for(path, "amt"));
        let prep = amt_reference(&mesh).unwrap();
        let pm = &g["processed_mesh"];
        if prep.mesh.vertices != triples(&pm["vertices_q"]) || prep.mesh.faces != triples(&pm["faces"]) {
            failures.push(format!("{name}: processed mesh differs"));
            continue;
        }
        assert_eq!(prep.faces_input as u64, g["n_faces_input"].as_u64().unwrap(), "{name}");
        let enc = tokenizers::amt::Amt.encode(&prep.mesh).unwrap();
        if enc.faces_encoded() as u64 != g["n_faces"].as_u64().unwrap() {
            failures.push(format!("{name}: n_faces {} vs {}", enc.faces_encoded(), g["n_faces"]));
        }
        if enc.tokens != u32s(&g["tokens"]) {
            failures.push(format!("{name}: tokens differ ({} vs {})", enc.tokens.len(), g["n_tokens"]));
        }
        if tokenizers::amt::Amt.model_input_ids(&enc) != Some(ints(&g["model_input_ids"])) {
            failures.push(format!("{name}: model input ids differ"));
        }
        if ours(&enc) != occurrences(&g["vertex_occurrences"]) {
            failures.push(format!("{name}: occurrences differ"));
        }
        let seq: Vec<i64> = g["vertex_index_sequence"].as_array().unwrap().iter().map(|x| x.as_i64().unwrap()).collect();
        let order = tokenizers::amt::strip_order(&prep.mesh).unwrap();
        let got: Vec<i64> = order.sequence.iter().map(|v| v.map_or(-1, |v| v as i64)).collect();
        if got != seq {
            failures.push(format!("{name}: vertex_index_sequence differs"));
        }
        let strips = 1 + seq.iter().filter(|&&v| v == -1).count();
        assert_eq!(enc.tokens.len(), 3 * enc.faces_encoded() + 7 * strips - 1, "{name}: T = 3F + 7R - 1");
    }
    assert!(failures.is_empty(), "AMT goldens differ ({} checked):\n{}", files.len(), failures.join("\n"));
}

#[test]
fn edgerunner_goldens_match_element_for_element() {
    let Some(root) = shared("golden") else { return };
    let files = goldens(&root, "edgerunner");
    assert!(files.len() >= 6, "expected the synthetic and corpus EdgeRunner goldens");
    let mut failures = vec![];
    for (path, g) in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let mesh = load_mesh(&obj_for(path, "edgerunner"));
        let (loaded, _) = mesh::prep::reference::amt::trimesh_merge_vertices(&mesh);
        let normalized = edgerunner_normalize(&loaded.positions).unwrap();
        let golden_norm: Vec<[f64; 3]> = g["normalized_vertices_f64"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                let t: Vec<f64> = t.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                [t[0], t[1], t[2]]
            })
            .collect();
        if normalized != golden_norm {
            failures.push(format!("{name}: normalized vertices differ"));
        }
        let prep = edgerunner_reference(&mesh).unwrap();
        if prep.mesh.vertices != triples(&g["vertices_q"]) || prep.mesh.faces != triples(&g["faces"]) {
            failures.push(format!("{name}: quantised mesh differs"));
            continue;
        }
        let (enc, trace) = encode_with_trace(&prep.mesh).unwrap();
        if enc.faces_encoded() as u64 != g["n_faces"].as_u64().unwrap() {
            failures.push(format!("{name}: n_faces differs"));
        }
        let face_order = u32s(&g["face_order"]);
        if trace.face_order != face_order {
            let first = trace.face_order.iter().zip(&face_order).position(|(a, b)| a != b);
            failures.push(format!("{name}: face_order differs first at {first:?}"));
        }
        let face_type: Vec<u32> = trace
            .face_type
            .iter()
            .map(|t| match t {
                FaceOp::L => 0,
                FaceOp::R => 1,
                FaceOp::End => 2,
            })
            .collect();
        if face_type != u32s(&g["face_type"]) {
            failures.push(format!("{name}: face_type differs"));
        }
        if trace.submeshes as u64 != g["n_submeshes"].as_u64().unwrap() {
            failures.push(format!("{name}: submeshes {} vs {}", trace.submeshes, g["n_submeshes"]));
        }
        if enc.tokens != u32s(&g["tokens"]) {
            let golden = u32s(&g["tokens"]);
            let first = enc.tokens.iter().zip(&golden).position(|(a, b)| a != b);
            failures.push(format!("{name}: tokens differ ({} vs {}), first at {first:?}", enc.tokens.len(), golden.len()));
        }
        if tokenizers::edgerunner::EdgeRunner.model_input_ids(&enc) != Some(ints(&g["model_input_ids"])) {
            failures.push(format!("{name}: model input ids differ"));
        }
        // The golden generator maps an occurrence back to a vertex by its grid point, i.e. to the
        // lowest vertex id with those coordinates; our encoder reports the vertex it emitted.
        // Where distinct vertices share a grid point (512 bins) compare after the same mapping.
        let mut first_with_coords = std::collections::HashMap::new();
        for (i, v) in prep.mesh.vertices.iter().enumerate() {
            first_with_coords.entry(*v).or_insert(i as u32);
        }
        let canonical: Vec<[u32; 4]> = ours(&enc)
            .into_iter()
            .map(|[v, s, e, k]| [first_with_coords[&prep.mesh.vertices[v as usize]], s, e, k])
            .collect();
        if canonical != occurrences(&g["vertex_occurrences"]) {
            failures.push(format!("{name}: occurrences differ"));
        }
        assert_eq!(enc.tokens.len(), 4 * enc.faces_encoded() + 6 * trace.submeshes, "{name}: T = 4F + 6S");
    }
    assert!(failures.is_empty(), "EdgeRunner goldens differ ({} checked):\n{}", files.len(), failures.join("\n"));
}
