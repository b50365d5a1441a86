//! End-to-end tests of the peer protocols through the binary: `meshbench eval-points` on the
//! golden point files against every point-metric row of `shared/golden/protocols/goldens.csv`,
//! and `meshbench eval-set --cd-matrices` against `goldens_sets.json`. Tolerances are those of
//! `metrics/tests/protocol_goldens.rs`. The `freemesh` rows and MeshAnythingV2's `face_ratio` are
//! mesh metrics (not computed from the points), checked by that library test only.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use test_support::shared;

/// Relative tolerance on the float32 means (as in metrics/tests/protocol_goldens.rs).
const F32_REL: f64 = 1e-6;

fn meshbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench"))
        .args(args)
        .output()
        .expect("run meshbench")
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(1e-300)
    }
}

/// goldens.csv as protocol → id → metric → value.
fn goldens(dir: &Path) -> BTreeMap<String, BTreeMap<String, BTreeMap<String, f64>>> {
    let text = std::fs::read_to_string(dir.join("goldens.csv")).expect("goldens.csv");
    let mut out: BTreeMap<String, BTreeMap<String, BTreeMap<String, f64>>> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 4, "goldens.csv: {line}");
        out.entry(f[1].to_string())
            .or_default()
            .entry(f[0].to_string())
            .or_default()
            .insert(f[2].to_string(), f[3].parse().expect(line));
    }
    out
}

#[test]
fn eval_points_equals_every_point_golden() {
    let Some(dir) = shared("golden/protocols") else {
        return;
    };
    let g = goldens(&dir);
    let tmp = tempfile::tempdir().unwrap();
    let mut checked = 0usize;
    for (proto, by_id) in &g {
        if proto == "freemesh" {
            continue; // BER / TS: mesh metrics
        }
        let files: Vec<PathBuf> = by_id
            .keys()
            .map(|id| dir.join(format!("points/{id}.npz")))
            .collect();
        let out = tmp.path().join(format!("{proto}.json"));
        let mut args = vec![
            "eval-points".to_string(),
            "--protocol".into(),
            proto.clone(),
            "--json".into(),
            out.display().to_string(),
        ];
        args.extend(files.iter().map(|f| f.display().to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = meshbench(&args);
        assert!(
            o.status.success(),
            "{proto}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let doc = json(&out);
        assert!(doc.get("failed").is_none(), "{proto}: {doc}");
        let rows = doc["rows"].as_array().unwrap();
        assert_eq!(rows.len(), by_id.len(), "{proto}: one row per file");
        for (row, (id, want)) in rows.iter().zip(by_id) {
            assert_eq!(row["id"], id.as_str());
            assert_eq!(row["protocol"], proto.as_str());
            let m = &row["metrics"];
            for (name, &w) in want {
                if proto == "meshanythingv2" && name == "face_ratio" {
                    continue; // a mesh metric
                }
                let v = m[name]
                    .as_f64()
                    .unwrap_or_else(|| panic!("{id} {proto}: metric {name} missing: {m}"));
                let tol = match (proto.as_str(), name.as_str()) {
                    ("meshrcnn", "Chamfer-L2" | "NormalConsistency" | "AbsNormalConsistency")
                    | ("meshanythingv2", "CD" | "CD_self_gt") => F32_REL,
                    _ => 1e-12,
                };
                let d = rel(v, w);
                assert!(
                    d <= tol,
                    "{id} {proto}.{name}: got {v:e}, golden {w:e} (rel {d:e} > {tol:e})"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 20 * (4 + 3 + 18 + 1), "every point golden checked");
}

#[test]
fn eval_points_lists_a_broken_file_and_scores_the_rest() {
    let Some(dir) = shared("golden/protocols/points") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t.json");
    let bad = tmp.path().join("bad.npz");
    std::fs::write(&bad, b"nope").unwrap();
    let a = dir.join("m00a.npz");
    let o = meshbench(&[
        "eval-points",
        "--protocol",
        "treemeshgpt",
        "--json",
        out.to_str().unwrap(),
        bad.to_str().unwrap(),
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let doc = json(&out);
    assert_eq!(doc["rows"].as_array().unwrap().len(), 1);
    assert_eq!(doc["rows"][0]["id"], "m00a");
    assert!(doc["failed"][0]["error"]
        .as_str()
        .unwrap()
        .contains("bad.npz"));
    assert_eq!(doc["unverified"], true);
    assert!(String::from_utf8_lossy(&o.stderr).contains("unverified"));
}

#[test]
fn eval_set_on_the_golden_matrices_equals_the_goldens() {
    let Some(m) = shared("golden/protocols/pivotmesh_cd_matrices.npz") else {
        return;
    };
    let want = json(&m.with_file_name("goldens_sets.json"))["pivotmesh"].clone();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("set.json");
    let o = meshbench(&[
        "eval-set",
        "--cd-matrices",
        m.to_str().unwrap(),
        "--json",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got = json(&out);
    assert_eq!(got["protocol"], "pivotmesh");
    for k in [
        "lgan_mmd-CD",
        "lgan_mmd_smp-CD",
        "lgan_cov-CD",
        "1-NN-CD-acc",
        "1-NN-CD-acc_t",
        "1-NN-CD-acc_f",
        "n_ref",
        "n_sample",
    ] {
        let (g, w) = (got[k].as_f64().unwrap(), want[k].as_f64().unwrap());
        assert!(rel(g, w) <= 1e-12, "{k}: {g} vs {w}");
    }
}

#[test]
fn eval_set_from_meshes_is_seeded() {
    let Some(meshes) = shared("golden/protocols/meshes") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let (r, g) = (tmp.path().join("ref"), tmp.path().join("gen"));
    std::fs::create_dir_all(&r).unwrap();
    std::fs::create_dir_all(&g).unwrap();
    for id in ["m00a", "m00b", "m01a", "m01b", "m02a"] {
        std::fs::copy(meshes.join(format!("{id}_gt.obj")), r.join(format!("{id}.obj"))).unwrap();
        std::fs::copy(meshes.join(format!("{id}_pred.obj")), g.join(format!("{id}.obj"))).unwrap();
    }
    let run = |name: &str| {
        let out = tmp.path().join(name);
        let o = meshbench(&[
            "eval-set",
            "--ref",
            r.to_str().unwrap(),
            "--gen",
            g.to_str().unwrap(),
            "--seed",
            "3",
            "--json",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out).unwrap()
    };
    let a = run("a.json");
    assert_eq!(a, run("b.json"));
    let v: Value = serde_json::from_str(&a).unwrap();
    assert_eq!(v["n_ref"], 5);
    let cov = v["lgan_cov-CD"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&cov));
    assert!(v["JSD_pc_norm_radius1"].as_f64().unwrap() >= 0.0);
}

#[test]
fn eval_set_rejects_other_protocols_and_missing_inputs() {
    let o = meshbench(&["eval-set", "--protocol", "bpt"]);
    assert_eq!(o.status.code(), Some(2));
    let o = meshbench(&["eval-set"]);
    assert_eq!(o.status.code(), Some(2));
}
