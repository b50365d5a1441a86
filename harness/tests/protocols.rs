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

// ---------------------------------------------------------------------------------------------
// `meshbench eval --protocol`

/// Runs `meshbench` in `cwd` (so that the relative `--out` in the reports' command line is the
/// same for runs in different folders).
fn meshbench_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("run meshbench")
}

fn files_of(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect()
}

/// Metric names each preset must report (the peers' own names).
const PRESET_METRICS: [(&str, &[&str]); 7] = [
    ("nautilus", &["CD", "HD"]),
    ("bpt", &["CD", "HD"]),
    ("meshanythingv2", &["CD", "face_ratio", "success_ratio"]),
    (
        "meshrcnn",
        &["Chamfer-L2", "NormalConsistency", "AbsNormalConsistency", "Precision@0.100000", "Recall@0.300000", "F1@0.500000"],
    ),
    ("treemeshgpt", &["CD", "NC", "AbsNC"]),
    ("freemesh", &["CD", "HD", "BER", "BER_noprocess", "TS"]),
    ("pivotmesh", &["CD_sq_pair"]),
];

#[test]
fn eval_protocol_all_on_builtin_every_preset_named_metrics_thread_independent() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    // the demo (builtin corpus vs its perturbations), a sixth of it, each protocol's own counts
    let args = ["eval", "--protocol", "all", "--shard", "1/6", "--out", "out", "--json", "summary.json"];
    let o1 = meshbench_in(&a, &[&["--threads", "1"][..], &args[..]].concat());
    assert!(o1.status.success(), "{}", String::from_utf8_lossy(&o1.stderr));
    let o2 = meshbench_in(&b, &[&["--threads", "2"][..], &args[..]].concat());
    assert!(o2.status.success(), "{}", String::from_utf8_lossy(&o2.stderr));
    let (fa, fb) = (files_of(&a.join("out")), files_of(&b.join("out")));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (k, v) in &fa {
        assert!(v == &fb[k], "{k} differs between --threads 1 and 2");
    }
    assert_eq!(std::fs::read(a.join("summary.json")).unwrap(), std::fs::read(b.join("summary.json")).unwrap());
    assert_eq!(o1.stdout, o2.stdout);
    assert!(String::from_utf8_lossy(&o1.stderr).contains("treemeshgpt is unverified"));

    for (proto, names) in PRESET_METRICS {
        let doc = json(&a.join(format!("out/protocol-{proto}.json")));
        assert_eq!(doc["protocol"], proto);
        assert_eq!(doc["verified"], proto != "treemeshgpt", "{proto}");
        assert_eq!(doc["aggregation"], "counted");
        let methods = doc["methods"].as_array().unwrap();
        assert_eq!(methods.len(), 5, "one per perturbation kind");
        for m in methods {
            assert!(m["n_expected"].as_u64().unwrap() > 0);
            assert_eq!(m["n_expected"], m["n_evaluated"], "{proto} {}", m["method"]);
            for n in names {
                let x = m["metrics"].as_array().unwrap().iter().find(|x| x["name"] == *n);
                let mean = x.unwrap_or_else(|| panic!("{proto}: no {n}"))["mean"].as_f64();
                assert!(mean.is_some_and(f64::is_finite), "{proto} {n}: {mean:?}");
            }
        }
        // every pair appears with its status
        let rows = doc["rows"].as_array().unwrap();
        assert_eq!(rows.len() as u64, methods.iter().map(|m| m["n_expected"].as_u64().unwrap()).sum::<u64>());
        assert!(rows.iter().all(|r| r["status"] == "ok"));
        assert!(!String::from_utf8_lossy(&std::fs::read(a.join(format!("out/protocol-{proto}.json"))).unwrap()).contains("/tmp/"));
        let md = std::fs::read_to_string(a.join(format!("out/protocol-{proto}.md"))).unwrap();
        for n in names {
            assert!(md.contains(&format!("| {n} |")) || md.contains(&format!(" {n} |")), "{proto}.md lacks {n}");
        }
        assert_eq!(md.contains("Unverified protocol"), proto == "treemeshgpt", "{proto}.md");
    }
    // the machine summary holds every protocol and the side-by-side table
    let s = json(&a.join("summary.json"));
    assert_eq!(s["protocols"].as_array().unwrap().len(), 7);
    let side = &s["side_by_side"];
    assert_eq!(side["methods"].as_array().unwrap().len(), 5);
    let cols = side["columns"].as_array().unwrap();
    assert!(cols.iter().any(|c| c["protocol"] == "treemeshgpt" && c["verified"] == false));
    assert!(cols.iter().any(|c| c["metric"] == "Chamfer-L2"));
    let side_md = std::fs::read_to_string(a.join("out/protocols.md")).unwrap();
    assert!(side_md.contains("## Where the ranking changes"), "{side_md}");
    assert!(side_md.contains("`treemeshgpt` is **unverified**"), "{side_md}");
    // removed_part is the worst CD under every distance protocol (a sanity check on the demo)
    let removed = side["methods"].as_array().unwrap().iter().position(|m| m == "removed_part").unwrap();
    for c in cols.iter().filter(|c| c["metric"] == "CD") {
        assert_eq!(c["ranks"][removed], 5, "{c}");
    }
}

/// Ground truths m00a, m00c, m01b of the golden meshes; method `m` predicts all three with m01b
/// replaced by a zero-area triangle, method `broken` has only that broken m01b.
fn failing_pair_set(dir: &Path) -> Option<(PathBuf, PathBuf, PathBuf)> {
    let meshes = shared("golden/protocols/meshes")?;
    let (gt, pred, broken) = (dir.join("gt"), dir.join("pred"), dir.join("broken"));
    for d in [&gt, &pred, &broken] {
        std::fs::create_dir_all(d).unwrap();
    }
    for id in ["m00a", "m00c", "m01b"] {
        std::fs::copy(meshes.join(format!("{id}_gt.obj")), gt.join(format!("{id}.obj"))).unwrap();
        std::fs::copy(meshes.join(format!("{id}_pred.obj")), pred.join(format!("{id}.obj"))).unwrap();
    }
    let zero_area = "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
    std::fs::write(pred.join("m01b.obj"), zero_area).unwrap();
    std::fs::write(broken.join("m01b.obj"), zero_area).unwrap();
    Some((gt, pred, broken))
}

fn mean_of(doc: &Value, method: &str, metric: &str) -> Option<f64> {
    let m = doc["methods"].as_array().unwrap().iter().find(|m| m["method"] == method).unwrap();
    m["metrics"].as_array().unwrap().iter().find(|x| x["name"] == metric).and_then(|x| x["mean"].as_f64())
}

#[test]
fn eval_protocol_failures_are_listed_and_peer_failures_switches_to_the_peer_aggregation() {
    let tmp = tempfile::tempdir().unwrap();
    let Some((gt, pred, broken)) = failing_pair_set(tmp.path()) else {
        return;
    };
    let run = |proto: &str, peer: bool, out: &str| -> (Output, Value, String) {
        let o_dir = tmp.path().join(out);
        let (m, b) = (format!("m={}", pred.display()), format!("broken={}", broken.display()));
        let mut args = vec!["eval", "--gt", gt.to_str().unwrap(), "--pred", &m, "--pred", &b, "--protocol", proto];
        args.extend(["--protocol-samples", "2000", "--out", o_dir.to_str().unwrap()]);
        if peer {
            args.push("--peer-failures");
        }
        let o = meshbench(&args);
        assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
        let doc = json(&o_dir.join(format!("protocol-{proto}.json")));
        let md = std::fs::read_to_string(o_dir.join(format!("protocol-{proto}.md"))).unwrap();
        (o, doc, md)
    };
    // meshbench's aggregation: counted and listed, the file and the reason named, once per pair
    let (o, doc, md) = run("bpt", false, "bpt");
    let m = doc["methods"].as_array().unwrap().iter().find(|m| m["method"] == "m").unwrap().clone();
    assert_eq!((m["n_expected"].as_u64(), m["n_evaluated"].as_u64()), (Some(3), Some(2)));
    assert_eq!(m["failures"][0][0], "m01b");
    assert!(m["failures"][0][1].as_str().unwrap().contains("m01b.obj"), "{m}");
    assert!(md.contains("- failed m01b:") && md.contains("zero total surface area"), "{md}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(stderr.matches("bpt m m01b").count(), 1, "{stderr}");
    let rows = doc["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4, "3 pairs of m, 1 of broken: {rows:?}");
    assert!(rows.iter().any(|r| r["method"] == "m" && r["stem"] == "m01b" && r["status"].as_str().unwrap().starts_with("error: ")));
    // the ground truths `broken` did not predict are listed, not scored
    assert_eq!(doc["unpaired"].as_array().unwrap().len(), 2);
    let counted_cd = mean_of(&doc, "m", "CD");
    assert_eq!(mean_of(&doc, "broken", "CD"), None);

    // BPT's own: the failure is dropped silently (the mean over the rest), the report says so
    let (_, doc, md) = run("bpt", true, "bpt-peer");
    assert_eq!(doc["aggregation"], "peer");
    assert_eq!(mean_of(&doc, "m", "CD"), counted_cd);
    assert!(md.contains("--peer-failures") && md.contains("drops the mesh from the mean"), "{md}");
    assert!(!md.contains("- failed m01b"), "{md}");

    // MeshAnythingV2's own: a method with no evaluated pair is the sentinel -1
    let (_, doc, md) = run("meshanythingv2", false, "mav2");
    assert_eq!(mean_of(&doc, "broken", "CD"), None);
    assert_eq!(mean_of(&doc, "broken", "success_ratio"), Some(0.0));
    assert!((mean_of(&doc, "m", "success_ratio").unwrap() - 2.0 / 3.0).abs() < 1e-15);
    assert!(md.contains("success_ratio") && md.contains("face_ratio"));
    let (_, doc, md) = run("meshanythingv2", true, "mav2-peer");
    assert_eq!(mean_of(&doc, "broken", "CD"), Some(-1.0));
    assert!(md.contains("sentinel -1"), "{md}");

    // Mesh R-CNN's own: PyTorch3D raises, the whole evaluation aborts: no figure
    let (_, doc, _) = run("meshrcnn", false, "rcnn");
    assert!(mean_of(&doc, "m", "Chamfer-L2").is_some());
    let (_, doc, md) = run("meshrcnn", true, "rcnn-peer");
    assert_eq!(mean_of(&doc, "m", "Chamfer-L2"), None);
    assert!(md.contains("aborts"), "{md}");
}

#[test]
fn eval_protocol_dumps_points_that_reproduce_its_metrics() {
    let tmp = tempfile::tempdir().unwrap();
    let Some((gt, pred, _)) = failing_pair_set(tmp.path()) else {
        return;
    };
    std::fs::remove_file(pred.join("m01b.obj")).unwrap();
    let (out, dump) = (tmp.path().join("out"), tmp.path().join("dump"));
    let m = format!("m={}", pred.display());
    let o = meshbench(&[
        "eval", "--gt", gt.to_str().unwrap(), "--pred", &m, "--protocol", "bpt", "--out", out.to_str().unwrap(),
        "--dump-samples", dump.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc = json(&out.join("protocol-bpt.json"));
    for r in doc["rows"].as_array().unwrap() {
        let d = json(&dump.join(format!("bpt/m/{}.json", r["stem"].as_str().unwrap())));
        assert_eq!(d["metrics"], r["metrics"]);
        assert_eq!(d["gt_p"].as_array().unwrap().len(), 1024);
    }
}

#[test]
fn eval_protocol_rejects_what_a_preset_would_ignore() {
    for args in [
        &["eval", "--protocol", "bogus"][..],
        &["eval", "--peer-failures"][..],
        &["eval", "--protocol-samples", "10"][..],
        &["eval", "--protocol", "bpt", "--repeats", "3"][..],
        &["eval", "--protocol", "meshrcnn", "--samples", "5000"][..],
        &["eval", "--protocol", "freemesh", "--weld", "none"][..],
        &["eval", "--protocol", "all", "--tau", "0.1"][..],
    ] {
        let o = meshbench(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn eval_protocol_token_predictions_failed_decodes_and_frame_mismatch() {
    let Some(meshes) = shared("golden/protocols/meshes") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let (gt, tok) = (tmp.path().join("gt"), tmp.path().join("tok"));
    std::fs::create_dir_all(&gt).unwrap();
    for id in ["m00a", "m01b"] {
        std::fs::copy(meshes.join(format!("{id}_gt.obj")), gt.join(format!("{id}.obj"))).unwrap();
    }
    let objs: Vec<String> = ["m00a", "m01b"].iter().map(|id| gt.join(format!("{id}.obj")).display().to_string()).collect();
    let o = meshbench(&["tokenize", "--tokenizer", "nautilus", "--out", tok.to_str().unwrap(), &objs[0], &objs[1]]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // m01b: one invalid token after a valid stream (MeshAnythingV2's failed decode: scored, no success)
    let f = tok.join("m01b.nautilus.reference.json");
    let mut d = json(&f);
    d["tokens"].as_array_mut().unwrap().push(Value::from(999_999u64));
    std::fs::write(&f, d.to_string()).unwrap();
    let out = tmp.path().join("out");
    let n = format!("n={}", tok.display());
    let o = meshbench(&[
        "eval", "--gt", gt.to_str().unwrap(), "--pred", &n, "--tokenizer", "nautilus", "--protocol", "meshanythingv2",
        "--protocol-samples", "500", "--out", out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc = json(&out.join("protocol-meshanythingv2.json"));
    assert_eq!(mean_of(&doc, "n", "success_ratio"), Some(0.5));
    let rows = doc["rows"].as_array().unwrap();
    assert_eq!(rows[1]["decode_failed"], true);
    assert!(rows[0].get("decode_failed").is_none());
    // decoded tokens live on the [-1, 1] grid, the ground truths in their raw coordinates: the
    // shared-frame protocol flags the pair whose box does not match
    assert!(rows.iter().any(|r| r["frame_mismatch"].as_str().is_some_and(|w| w.contains("diagonal ratio"))), "{rows:?}");
    let md = std::fs::read_to_string(out.join("protocol-meshanythingv2.md")).unwrap();
    assert!(md.contains("not in the ground truth's frame") && md.contains("1 failed decode(s)"), "{md}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: meshanythingv2:"));
}

#[test]
fn the_nautilus_preset_equals_the_default_pipeline_per_pair() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, j) = (tmp.path().join("a"), tmp.path().join("b"), tmp.path().join("default.json"));
    let o = meshbench(&["eval", "--shard", "2/9", "--out", a.to_str().unwrap(), "--json", j.to_str().unwrap(), "--no-progress"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = meshbench(&["eval", "--shard", "2/9", "--protocol", "nautilus", "--out", a.to_str().unwrap()]);
    assert!(o.status.success(), "--protocol nautilus is the default pipeline");
    assert!(!a.join("protocol-nautilus.md").exists());
    let o = meshbench(&["eval", "--shard", "2/9", "--protocol", "all", "--protocol-samples", "1024", "--out", b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let default = json(&j);
    let preset = json(&b.join("protocol-nautilus.json"));
    let rows = preset["rows"].as_array().unwrap();
    assert!(!rows.is_empty());
    for r in rows {
        let d = default["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|d| d["method"] == r["method"] && d["stem"] == r["stem"])
            .unwrap_or_else(|| panic!("{r}"));
        for (mine, theirs) in [("CD", "cd"), ("HD", "hd")] {
            let (x, y) = (r["metrics"][mine].as_f64().unwrap(), d[theirs].as_f64().unwrap());
            assert!(rel(x, y) <= 1e-12, "{} {} {mine}: {x} vs {y}", r["method"], r["stem"]);
        }
    }
}
