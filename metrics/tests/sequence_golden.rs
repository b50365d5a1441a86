//! Local-ratio parity with the golden `local_ratio_variants`: for every golden JSON of every
//! pipeline that carries them (amt, edgerunner, nautilus, nautilus_v1_continuous), the six variants
//! rebuilt from the golden `vertex_occurrences` and processed faces must match to 1e-12; for AMT and
//! EdgeRunner also through our own preprocessing + encoder from the OBJ.

use metrics::sequence::{local_ratio_variants, local_ratio_variants_of, LocalRatioVariants, DEFAULT_WINDOW};
use serde_json::Value;
use test_support::{golden_files, load_mesh, obj_for, read_json, rows, shared, triples};
use tokenizers::Occurrence;

const SUFFIXES: [&str; 4] = ["amt", "edgerunner", "nautilus", "nautilus_v1_continuous"];
const TOL: f64 = 1e-12;

fn golden_variants(g: &Value) -> LocalRatioVariants {
    let l = &g["local_ratio_variants"];
    let f = |k: &str| l[k].as_f64().unwrap_or_else(|| panic!("missing {k}"));
    LocalRatioVariants {
        tok_occ: f("tok_occ"),
        tok_first: f("tok_first"),
        tok_uniq: f("tok_uniq"),
        vtx_occ: f("vtx_occ"),
        vtx_first: f("vtx_first"),
        vtx_uniq: f("vtx_uniq"),
    }
}

fn differences(name: &str, got: &LocalRatioVariants, want: &LocalRatioVariants) -> Vec<String> {
    let pairs = [
        ("tok_occ", got.tok_occ, want.tok_occ),
        ("tok_first", got.tok_first, want.tok_first),
        ("tok_uniq", got.tok_uniq, want.tok_uniq),
        ("vtx_occ", got.vtx_occ, want.vtx_occ),
        ("vtx_first", got.vtx_first, want.vtx_first),
        ("vtx_uniq", got.vtx_uniq, want.vtx_uniq),
    ];
    pairs
        .iter()
        .filter(|(_, a, b)| (a - b).abs().is_nan() || (a - b).abs() > TOL)
        .map(|(k, a, b)| format!("{name}: {k} {a} vs golden {b}"))
        .collect()
}

/// Vertex occurrences and the processed (vertex count, faces) of a golden, by pipeline.
fn golden_parts(g: &Value, suffix: &str) -> (Vec<Occurrence>, Vec<[u32; 3]>, usize) {
    let occ = rows::<3>(&g["vertex_occurrences"])
        .into_iter()
        .map(|[vertex, start, end]| Occurrence { vertex, start, end })
        .collect();
    let (faces, nv) = if suffix == "edgerunner" {
        (triples(&g["faces"]), g["vertices_q"].as_array().unwrap().len())
    } else {
        let pm = &g["processed_mesh"];
        (triples(&pm["faces"]), pm["vertices_q"].as_array().unwrap().len())
    };
    (occ, faces, nv)
}

#[test]
fn golden_occurrences_reproduce_all_six_variants() {
    let Some(root) = shared("golden") else { return };
    let mut failures = vec![];
    let mut checked = 0;
    for suffix in SUFFIXES {
        let files = golden_files(&root, suffix);
        assert!(files.len() >= 6, "expected goldens for {suffix}");
        for path in files {
            let g = read_json(&path);
            let (occ, faces, nv) = golden_parts(&g, suffix);
            let got = local_ratio_variants_of(&occ, &faces, nv, DEFAULT_WINDOW).expect("non-empty golden");
            failures.extend(differences(&path.file_name().unwrap().to_string_lossy(), &got, &golden_variants(&g)));
            checked += 1;
        }
    }
    assert!(checked >= 4 * 30, "only {checked} goldens found");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn our_amt_and_edgerunner_encodings_reproduce_the_variants() {
    let Some(root) = shared("golden") else { return };
    let mut failures = vec![];
    for suffix in ["amt", "edgerunner"] {
        let tok = tokenizers::by_name(suffix, &Default::default()).unwrap();
        for path in golden_files(&root, suffix) {
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            let prep = tok.prepare_reference(&load_mesh(&obj_for(&path, suffix))).unwrap();
            let mut enc = tok.encode(&prep.mesh).unwrap();
            // The coordinate reading of the library is the golden generator's reading.
            let coord = metrics::sequence::local_ratio_coord(&enc, DEFAULT_WINDOW).unwrap();
            let want = golden_variants(&read_json(&path)).tok_occ;
            if (coord - want).abs() > 1e-12 {
                failures.push(format!("{name}: local_ratio_coord {coord} vs golden tok_occ {want}"));
            }
            if suffix == "edgerunner" {
                // The golden generator maps each occurrence to the lowest vertex id with its grid
                // point (distinct vertices can share one of the 512 bins) while its neighbourhoods
                // come from the true faces; apply the same mapping to our (true) ids.
                let mut first = std::collections::HashMap::new();
                for (i, v) in enc.mesh.vertices.iter().enumerate() {
                    first.entry(*v).or_insert(i as u32);
                }
                for o in &mut enc.occurrences {
                    o.vertex = first[&enc.mesh.vertices[o.vertex as usize]];
                }
            }
            let got = local_ratio_variants(&enc, DEFAULT_WINDOW).unwrap();
            failures.extend(differences(&name, &got, &golden_variants(&read_json(&path))));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
