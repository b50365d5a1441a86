//! Parity with Mesh Silksong's own code on every `../shared/golden/{synthetic,corpus}/*.silksong.json`,
//! in two stages:
//! 1. tokenizer stage: the golden `tokenizer_input` (the exact f64 mesh after the reference's
//!    PyMeshLab cleanup) through our quantisation and encoder — status (with the reference's
//!    rejection wording), tokens, symbolic tokens, layers, vertex order, processed mesh, face
//!    count, the repo's counters, model input ids, over-limit flag, `roundtrip_edges_match`;
//! 2. full pipeline: the OBJ through our own preprocessing — `tokenizer_input` bit for bit, then
//!    the same comparisons.

use std::path::{Path, PathBuf};

use mesh::Mesh;
use serde_json::Value;
use test_support::{golden_files, load_mesh, obj_for, read_json, shared, triples, u32s};
use tokenizers::silksong::{self, reference, Silksong, Symbol};
use tokenizers::{EncodeError, Tokenizer};

fn goldens(root: &Path) -> Vec<(PathBuf, Value)> {
    golden_files(root, "silksong")
        .into_iter()
        .map(|f| {
            let v = read_json(&f);
            (f, v)
        })
        .collect()
}

fn golden_input(g: &Value) -> Mesh {
    let ti = &g["tokenizer_input"];
    let positions = ti["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let r = r.as_array().unwrap();
            [0, 1, 2].map(|k| r[k].as_f64().unwrap())
        })
        .collect();
    Mesh {
        positions,
        faces: triples(&ti["faces"]),
    }
}

fn symbolic(g: &Value) -> Vec<Symbol> {
    g["symbolic_tokens"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| match t {
            Value::String(s) if s == "C" => Symbol::C,
            Value::String(s) if s == "U" => Symbol::U,
            Value::String(s) if s == "E" => Symbol::E,
            Value::Number(n) => {
                let n = n.as_u64().unwrap() as u32;
                if n < silksong::TOPOLOGY_NUM {
                    Symbol::Topology(n)
                } else {
                    Symbol::Vertex(n - silksong::TOPOLOGY_NUM)
                }
            }
            other => panic!("unexpected symbolic token {other}"),
        })
        .collect()
}

/// Compares one encoding with its golden; returns the mismatches.
fn compare(name: &str, g: &Value, prepared: &mesh::QuantizedMesh) -> Vec<String> {
    let mut bad = vec![];
    let status = g["status"].as_str().unwrap();
    let result = silksong::encode_with_trace(prepared);
    let (enc, trace) = match result {
        Err(EncodeError::Rejected(reason)) => {
            let got = format!("rejected: {reason}");
            if got != status {
                bad.push(format!("{name}: status {got:?}, golden {status:?}"));
            }
            return bad;
        }
        Err(e) => {
            bad.push(format!("{name}: error {e}, golden {status:?}"));
            return bad;
        }
        Ok(x) => x,
    };
    let tok = Silksong;
    let got_status = if tok.over_limit(&enc) {
        "ok_over_limit"
    } else {
        "ok"
    };
    if got_status != status {
        bad.push(format!("{name}: status {got_status}, golden {status}"));
    }
    let want = u32s(&g["tokens"]);
    if enc.tokens != want {
        let first = enc
            .tokens
            .iter()
            .zip(&want)
            .position(|(a, b)| a != b)
            .unwrap_or(enc.tokens.len().min(want.len()));
        bad.push(format!(
            "{name}: tokens differ at {first} (ours {}, golden {})",
            enc.tokens.len(),
            want.len()
        ));
    }
    if trace.symbols != symbolic(g) {
        bad.push(format!("{name}: symbolic tokens differ"));
    }
    let layers: Vec<Vec<Vec<u32>>> = g["layers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_array().unwrap().iter().map(u32s).collect())
        .collect();
    if trace.layers != layers {
        bad.push(format!("{name}: layers differ"));
    }
    let order: Vec<u32> = trace.layers.iter().flatten().flatten().copied().collect();
    if order != u32s(&g["vertex_order"]) {
        bad.push(format!("{name}: vertex order differs"));
    }
    let pm = &g["processed_mesh"];
    if enc.mesh.vertices != triples(&pm["vertices_q"]) {
        bad.push(format!(
            "{name}: processed vertices differ ({} vs {})",
            enc.mesh.vertices.len(),
            triples(&pm["vertices_q"]).len()
        ));
    }
    if enc.mesh.faces != triples(&pm["faces"]) {
        let want = triples(&pm["faces"]);
        let diffs: Vec<String> = enc
            .mesh
            .faces
            .iter()
            .zip(&want)
            .enumerate()
            .filter(|(_, (a, b))| a != b)
            .take(4)
            .map(|(i, (a, b))| format!("#{i} {a:?}/{b:?}"))
            .collect();
        bad.push(format!(
            "{name}: processed faces differ ({} vs {}; {})",
            enc.mesh.faces.len(),
            want.len(),
            diffs.join(" ")
        ));
    }
    if enc.faces_encoded() as u64 != g["n_faces"].as_u64().unwrap() {
        bad.push(format!(
            "{name}: n_faces {} vs {}",
            enc.faces_encoded(),
            g["n_faces"]
        ));
    }
    let m = &g["meta"];
    let meta = &trace.processed.meta;
    for (key, ours) in [
        ("vert_num", meta.vert_num),
        ("merge_repeat_verts_num", meta.merge_repeat_verts_num),
        ("replace_facevert_num", meta.replace_facevert_num),
        ("degraded_face_num", meta.degraded_face_num),
        ("move_repeat_face_num", meta.move_repeat_face_num),
        ("flipped_face_cnt", meta.flipped_face_cnt),
        ("non_manifold_new_gen", meta.non_manifold_new_gen),
        ("non_manifold_vert_cnt", meta.non_manifold_vert_cnt),
        ("CC_invalid_verts", meta.cc_invalid_verts),
        ("CC_invalid_faces", meta.cc_invalid_faces),
        ("max_edge_num", meta.max_edge_num),
        ("vert_num_p", meta.vert_num_p),
        ("face_num_p", meta.face_num_p),
        ("CC_num", meta.cc_num),
        ("CC_num_valid", meta.cc_num_valid),
    ] {
        if m[key].as_u64() != Some(ours as u64) {
            bad.push(format!("{name}: meta {key} ours {ours}, golden {}", m[key]));
        }
    }
    let ids = tok.model_input_ids(&enc).unwrap();
    if ids.len() != enc.tokens.len() + 1 || *ids.last().unwrap() != 10267 {
        bad.push(format!("{name}: model input ids"));
    }
    let dec = silksong::decode_full(&enc.tokens);
    let edges_match =
        silksong::edge_multiset_decoded(&dec) == silksong::edge_multiset_mesh(&enc.mesh);
    if Some(edges_match) != g["roundtrip_edges_match"].as_bool() {
        bad.push(format!(
            "{name}: roundtrip_edges_match {edges_match}, golden {}",
            g["roundtrip_edges_match"]
        ));
    }
    if silksong::edge_graph_round_trips(&enc) != edges_match {
        bad.push(format!("{name}: edge_graph_round_trips disagrees"));
    }
    if Some(silksong::faces_recovered(&enc)) != g["roundtrip_faces_match"].as_bool() {
        bad.push(format!("{name}: roundtrip_faces_match {}, golden {}", silksong::faces_recovered(&enc), g["roundtrip_faces_match"]));
    }
    if let Some(n) = g["roundtrip_decoded_faces"].as_u64() {
        if dec.faces.len() as u64 != n {
            bad.push(format!(
                "{name}: decoded faces {} vs golden {n}",
                dec.faces.len()
            ));
        }
    }
    bad
}

#[test]
fn tokenizer_stage_matches_goldens() {
    let Some(root) = shared("golden") else { return };
    let files = goldens(&root);
    assert!(
        files.len() >= 30,
        "expected 30 Silksong goldens, found {}",
        files.len()
    );
    let mut failures = vec![];
    for (path, g) in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let input = golden_input(g);
        let prepared =
            reference::prepare_from_input(&input, g["n_faces_input"].as_u64().unwrap() as usize);
        failures.extend(compare(&name, g, &prepared.mesh));
    }
    assert!(
        failures.is_empty(),
        "{} mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn full_pipeline_matches_goldens() {
    let Some(root) = shared("golden") else { return };
    let mut failures = vec![];
    for (path, g) in &goldens(&root) {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let mesh = load_mesh(&obj_for(path, "silksong"));
        let input = match reference::tokenizer_input(&mesh) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{name}: preprocessing failed: {e}"));
                continue;
            }
        };
        let want = golden_input(g);
        if input.faces != want.faces {
            failures.push(format!(
                "{name}: tokenizer_input faces differ ({} vs {})",
                input.faces.len(),
                want.faces.len()
            ));
            continue;
        }
        if input.positions.len() != want.positions.len()
            || input
                .positions
                .iter()
                .zip(&want.positions)
                .any(|(a, b)| a.map(f64::to_bits) != b.map(f64::to_bits))
        {
            failures.push(format!(
                "{name}: tokenizer_input vertices differ ({} vs {})",
                input.positions.len(),
                want.positions.len()
            ));
            continue;
        }
        let prepared = Silksong.prepare_reference(&mesh).unwrap();
        failures.extend(compare(&name, g, &prepared.mesh));
    }
    assert!(
        failures.is_empty(),
        "{} mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
