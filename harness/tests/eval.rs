//! End-to-end tests of `meshbench perturb` and `meshbench eval`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn meshbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench")).args(args).output().expect("run meshbench")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

type Record = HashMap<String, String>;

fn read_csv(path: &Path) -> Vec<Record> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let h = r.headers().unwrap().clone();
    r.records().map(|rec| h.iter().zip(rec.unwrap().iter()).map(|(k, v)| (k.to_string(), v.to_string())).collect()).collect()
}

fn num(r: &Record, k: &str) -> f64 {
    r[k].parse().unwrap_or_else(|_| panic!("{k} = {:?} in {r:?}", r[k]))
}

const KINDS: [&str; 5] = ["identical", "vertex_noise", "punched_hole", "removed_part", "intersecting_copy"];
const GOOD_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// perturb the builtin corpus, then eval every kind as a method.
fn perturb_and_eval(dir: &Path, extra: &[&str]) -> (Output, PathBuf) {
    let pert = dir.join("pert");
    let o = meshbench(&["perturb", "--in", "builtin", "--out", s(&pert), "--seed", "3"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = dir.join("report");
    let preds: Vec<String> = KINDS.iter().map(|k| format!("{k}={}", pert.join(k).display())).collect();
    let mut args = vec!["eval", "--gt", "builtin", "--out", s(&out)];
    for p in &preds {
        args.extend(["--pred", p.as_str()]);
    }
    args.extend(extra);
    (meshbench(&args), pert)
}

#[test]
fn every_injected_defect_is_detected_and_the_identical_copy_is_clean() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, pert) = perturb_and_eval(tmp.path(), &["--paper-rows", "nautilus"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let ledger = read_csv(&pert.join("injected.csv"));
    let rows = read_csv(&tmp.path().join("report/rows.csv"));
    let n_gt = ledger.len() / KINDS.len();
    assert!(n_gt >= 48, "ledger has {} rows", ledger.len());
    assert_eq!(rows.len(), n_gt * KINDS.len());
    let by: HashMap<(String, String), &Record> = rows.iter().map(|r| ((r["method"].clone(), r["stem"].clone()), r)).collect();
    let mut checked = [0usize; 3];
    for l in &ledger {
        assert_eq!(l["status"], "ok", "{l:?}");
        let r = by[&(l["kind"].clone(), l["stem"].clone())];
        assert_eq!(r["status"], "ok", "{r:?}");
        let (be, gbe) = (num(r, "boundary_edges"), num(r, "gt_boundary_edges"));
        let (si, gsi) = (num(r, "self_intersecting_faces"), num(r, "gt_self_intersecting_faces"));
        if l["expect_new_boundary"] == "true" {
            assert!(be > gbe, "{} {}: boundary {be} vs GT {gbe}", l["kind"], l["stem"]);
            checked[0] += 1;
        }
        if l["expect_new_self_intersection"] == "true" {
            assert!(si > gsi, "{} {}: SI faces {si} vs GT {gsi}", l["kind"], l["stem"]);
            checked[1] += 1;
        }
        if l["expect_missing_part"] == "true" {
            assert_eq!(r["missing_part"], "true", "{} {}: missing fraction {}", l["kind"], l["stem"], r["missing_fraction"]);
            checked[2] += 1;
        }
        if l["kind"] == "identical" {
            assert_eq!((be, si), (gbe, gsi), "identical copy {}: new defect", l["stem"]);
            assert_eq!(r["missing_part"], "false", "identical copy {}", l["stem"]);
            assert_eq!(num(r, "missing_fraction"), 0.0, "identical copy {}", l["stem"]);
            // Two independent samples of one surface: the same distribution as the noise floor.
            let (cd, nf) = (num(r, "cd"), num(r, "noise_cd"));
            assert!(cd < 1.6 * nf && cd > nf / 1.6, "identical {}: cd {cd} vs floor {nf}", l["stem"]);
        }
    }
    assert_eq!(checked, [2 * n_gt, n_gt, n_gt], "every kind's expectations were checked");
    // Identical copy: mean CD/HD at the noise-floor scale (within 5 %), removed part far above it.
    let mean = |m: &str, k: &str| {
        let v: Vec<f64> = rows.iter().filter(|r| r["method"] == m).map(|r| num(r, k)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let floor_cd = mean("identical", "noise_cd");
    assert!((mean("identical", "cd") / floor_cd - 1.0).abs() < 0.05, "{} vs {floor_cd}", mean("identical", "cd"));
    assert!((mean("identical", "hd") / mean("identical", "noise_hd") - 1.0).abs() < 0.1);
    assert!(mean("removed_part", "cd") > 2.0 * floor_cd);
    // Reports exist and name both manifold notions; paper figures beside ours.
    let s1 = std::fs::read_to_string(tmp.path().join("report/tableS1.md")).unwrap();
    for w in ["Manifold ↑ (paper)", "two_manifold (topological)", "τ = 0.05", "threshold 0.02", "83.6 %"] {
        assert!(s1.contains(w), "tableS1.md lacks {w}");
    }
    let t2 = std::fs::read_to_string(tmp.path().join("report/table2.md")).unwrap();
    for w in ["noise floor (GT vs resampled GT)", "0.087", "0.176", "95% CI"] {
        assert!(t2.contains(w), "table2.md lacks {w}");
    }
    assert!(tmp.path().join("report/tableS2.md").exists());
    assert!(tmp.path().join("report/rows.parquet").exists());
    assert!(tmp.path().join("report/plots/rate_holes.png").exists());
}

fn all_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(all_files(&p));
        } else {
            out.push(p);
        }
    }
    out.sort();
    out
}

#[test]
fn demo_without_arguments_is_byte_identical_for_1_and_2_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let runs: Vec<PathBuf> = ["1", "2"]
        .iter()
        .map(|t| {
            let out = tmp.path().join(format!("t{t}"));
            let json = tmp.path().join(format!("t{t}.json"));
            let o = meshbench(&["--threads", t, "eval", "--out", s(&out), "--json", s(&json)]);
            assert_eq!(code(&o), 0, "{}", stderr(&o));
            out
        })
        .collect();
    let a = all_files(&runs[0]);
    let b = all_files(&runs[1]);
    assert_eq!(a.iter().map(|p| p.strip_prefix(&runs[0]).unwrap()).collect::<Vec<_>>(), b.iter().map(|p| p.strip_prefix(&runs[1]).unwrap()).collect::<Vec<_>>());
    assert!(a.len() >= 10);
    for (x, y) in a.iter().zip(&b) {
        assert!(std::fs::read(x).unwrap() == std::fs::read(y).unwrap(), "{} differs between 1 and 2 threads", x.display());
    }
    assert_eq!(std::fs::read(tmp.path().join("t1.json")).unwrap(), std::fs::read(tmp.path().join("t2.json")).unwrap());
    let rows = std::fs::read_to_string(runs[0].join("rows.csv")).unwrap();
    assert!(!rows.contains("/tmp"), "demo reports must not name the temporary folder");
}

#[test]
fn unpaired_and_broken_files_are_reported_and_the_batch_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let gt = tmp.path().join("gt");
    let pred = tmp.path().join("pred");
    std::fs::create_dir_all(&gt).unwrap();
    std::fs::create_dir_all(&pred).unwrap();
    for n in ["a", "b", "c"] {
        std::fs::write(gt.join(format!("{n}.obj")), GOOD_OBJ).unwrap();
    }
    std::fs::write(pred.join("a.obj"), GOOD_OBJ).unwrap();
    std::fs::write(pred.join("b.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap(); // broken
    std::fs::write(pred.join("zzz.obj"), GOOD_OBJ).unwrap(); // no ground truth
    let out = tmp.path().join("out");
    let json = tmp.path().join("s.json");
    let o = meshbench(&["eval", "--gt", s(&gt), "--pred", &format!("m={}", pred.display()), "--out", s(&out), "--json", s(&json)]);
    assert_eq!(code(&o), 1, "failures give exit 1: {}", stderr(&o));
    let rows = read_csv(&out.join("rows.csv"));
    let st: HashMap<&str, &str> = rows.iter().map(|r| (r["stem"].as_str(), r["status"].as_str())).collect();
    assert_eq!(st["a"], "ok");
    assert!(st["b"].starts_with("error: ") && st["b"].contains("b.obj"), "{}", st["b"]);
    // A ground truth without a prediction is listed once in unpaired.csv, not scored as a failure.
    assert!(!st.contains_key("c"), "{st:?}");
    let unpaired = read_csv(&out.join("unpaired.csv"));
    assert!(unpaired.iter().any(|u| u["file"].ends_with("zzz.obj") && u["reason"].contains("no ground truth")), "{unpaired:?}");
    assert!(unpaired.iter().any(|u| u["file"].ends_with("c.obj") && u["side"] == "gt"), "{unpaired:?}");
    assert!(stderr(&o).contains("zzz.obj"));

    // --json schema
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let m = &v["methods"][0];
    for k in ["name", "pairs", "failed", "cd_mean", "hd_mean", "holes_rate", "intersect_rate", "missing_rate", "manifold_rate"] {
        assert!(m.get(k).is_some(), "methods[0] lacks {k}");
    }
    assert_eq!((m["pairs"].as_u64(), m["failed"].as_u64()), (Some(2), Some(1)));
    for k in ["cd", "hd"] {
        assert!(v["noise_floor"].get(k).is_some(), "noise_floor lacks {k}");
    }
    let r = &v["rows"][0];
    for k in ["method", "stem", "status", "cd", "hd", "boundary_edges", "self_intersecting_faces", "missing_part", "manifold"] {
        assert!(r.get(k).is_some(), "rows[0] lacks {k}");
    }
    // The closed tetrahedron against itself: no hole, no SI, nothing missing → manifold.
    assert_eq!(r["manifold"], serde_json::Value::Bool(true));
}

#[test]
fn token_file_predictions_are_decoded_and_invalid_tokens_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let gt = tmp.path().join("gt");
    let toks = tmp.path().join("tok");
    std::fs::create_dir_all(&toks).unwrap();
    let o = meshbench(&["corpus", "builtin", "--out", s(&gt)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&gt).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    let chosen = &files[..3];
    let mut args = vec!["tokenize", "--tokenizer", "nautilus", "--out", s(&toks)];
    args.extend(chosen.iter().map(|p| s(p)));
    let o = meshbench(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // A model output with garbage: a bare array of ids, some outside the vocabulary.
    let stem4 = files[3].file_stem().unwrap().to_str().unwrap();
    std::fs::write(toks.join(format!("{stem4}.json")), "[4000000000, 1, 2, 3, 999999]").unwrap();
    let out = tmp.path().join("out");
    let json = tmp.path().join("s.json");
    let o = meshbench(&["eval", "--gt", s(&gt), "--pred", &format!("naut={}", toks.display()), "--tokenizer", "nautilus", "--out", s(&out), "--json", s(&json)]);
    assert_eq!(code(&o), 1, "GT without predictions fail: {}", stderr(&o));
    let rows = read_csv(&out.join("rows.csv"));
    for p in chosen {
        let stem = p.file_stem().unwrap().to_str().unwrap();
        let r = rows.iter().find(|r| r["stem"] == stem).unwrap();
        assert_eq!(r["status"], "ok", "{r:?}");
        assert_eq!(r["invalid_tokens"], "0");
        // Decoded on the quantisation grid: close to the ground truth, not equal.
        assert!(num(r, "cd") < 1.5 * num(r, "noise_cd"), "{r:?}");
    }
    let r = rows.iter().find(|r| r["stem"] == stem4).unwrap();
    assert!(r["invalid_tokens"].parse::<usize>().unwrap() >= 1, "{r:?}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["methods"][0]["invalid_tokens"].as_u64().unwrap() >= 1);
}

#[test]
fn point_cloud_ground_truth_and_sample_dumps() {
    let tmp = tempfile::tempdir().unwrap();
    let gt = tmp.path().join("gt");
    let pred = tmp.path().join("pred");
    std::fs::create_dir_all(&gt).unwrap();
    std::fs::create_dir_all(&pred).unwrap();
    // The tetrahedron's surface as a cloud: its vertices and edge midpoints (an OBJ without faces).
    let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut cloud = String::new();
    for i in 0..4 {
        for j in i..4 {
            let p: Vec<f64> = (0..3).map(|k| 0.5 * (v[i][k] + v[j][k])).collect();
            cloud.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        }
    }
    std::fs::write(gt.join("t.obj"), cloud).unwrap();
    std::fs::write(pred.join("t.obj"), GOOD_OBJ).unwrap();
    let out = tmp.path().join("out");
    let dump = tmp.path().join("dump");
    let o = meshbench(&["eval", "--gt", s(&gt), "--pred", &format!("m={}", pred.display()), "--out", s(&out), "--dump-samples", s(&dump), "--samples", "256"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let r = &read_csv(&out.join("rows.csv"))[0];
    assert_eq!((r["gt_kind"].as_str(), r["noise_cd"].as_str()), ("points", ""));
    // Every cloud point lies on the tetrahedron: the GT→prediction direction is 0 up to sampling.
    assert_eq!(num(r, "missing_fraction"), 0.0);
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dump.join("m/t.json")).unwrap()).unwrap();
    for k in ["gt_samples", "pred_samples", "cd", "hd", "cd_gt_to_pred", "cd_pred_to_gt", "hd_gt_to_pred", "hd_pred_to_gt", "seed"] {
        assert!(d.get(k).is_some(), "dump lacks {k}");
    }
    assert_eq!(d["gt_samples"].as_array().unwrap().len(), 10, "the cloud itself is the GT sample");
    assert_eq!(d["pred_samples"].as_array().unwrap().len(), 256);
    // Recompute CD from the dumped points: the figures are those of exactly these samples.
    let pts = |k: &str| -> Vec<[f64; 3]> {
        d[k].as_array().unwrap().iter().map(|p| [0, 1, 2].map(|i| p[i].as_f64().unwrap())).collect()
    };
    let (a, b) = (pts("gt_samples"), pts("pred_samples"));
    let nn = |x: &[f64; 3], set: &[[f64; 3]]| set.iter().map(|y| ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()).fold(f64::INFINITY, f64::min);
    let ab = a.iter().map(|x| nn(x, &b)).sum::<f64>() / a.len() as f64;
    let ba = b.iter().map(|x| nn(x, &a)).sum::<f64>() / b.len() as f64;
    assert!((ab + ba - d["cd"].as_f64().unwrap()).abs() < 1e-12);
    assert!((ab + ba - num(r, "cd")).abs() < 1e-12);
}

#[test]
fn user_study_column() {
    let tmp = tempfile::tempdir().unwrap();
    let gt = tmp.path().join("gt");
    std::fs::create_dir_all(&gt).unwrap();
    std::fs::write(gt.join("a.obj"), GOOD_OBJ).unwrap();
    let us = tmp.path().join("us.csv");
    std::fs::write(&us, "question,respondent,method,satisfied\n1,1,m,1\n1,2,m,0\n2,1,m,1\n2,2,m,true\n1,1,other,0\n").unwrap();
    let out = tmp.path().join("out");
    let o = meshbench(&["eval", "--gt", s(&gt), "--pred", &format!("m={}", gt.display()), "--out", s(&out), "--user-study", s(&us)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let t2 = std::fs::read_to_string(out.join("table2.md")).unwrap();
    assert!(t2.contains("user study") && t2.contains("75.0 % ["), "{t2}");
    std::fs::write(&us, "question,respondent,method,satisfied\n1,1,m,maybe\n").unwrap();
    let o = meshbench(&["eval", "--gt", s(&gt), "--pred", &format!("m={}", gt.display()), "--out", s(&out), "--user-study", s(&us)]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("us.csv:2"), "{}", stderr(&o));
}

/// `eval` is a front end over the suite run: with `--record` its run folder is a record whose
/// figures are the report's means bit for bit, for stem pairing and for a pair list (where one
/// ground truth has several predictions of a method).
#[test]
fn eval_record_is_the_run_behind_its_report() {
    let tmp = tempfile::tempdir().unwrap();
    let (rec, json) = (tmp.path().join("run"), tmp.path().join("eval.json"));
    let (o, pert) = perturb_and_eval(tmp.path(), &["--record", s(&rec), "--json", s(&json)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let figures_match = |rec: &Path, json: &Path, methods: usize| {
        let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(rec.join("record.json")).unwrap()).unwrap();
        assert_eq!(record["suite"]["kind"], "eval");
        let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
        let ms = doc["methods"].as_array().unwrap();
        assert_eq!(ms.len(), methods);
        for m in ms {
            let name = m["name"].as_str().unwrap();
            for (metric, key) in [("cd", "cd_mean"), ("hd", "hd_mean"), ("hole_rate", "holes_rate")] {
                let fig = record["figures"].as_array().unwrap().iter().find(|f| f["name"] == format!("{name}/{metric}").as_str());
                let fig = fig.unwrap_or_else(|| panic!("no figure {name}/{metric}"));
                assert_eq!(fig["value"].as_f64().map(f64::to_bits), m[key].as_f64().map(f64::to_bits), "{name}/{metric}");
            }
        }
        assert!(rec.join("rows.csv").is_file() && rec.join("rows.parquet").is_file());
    };
    figures_match(&rec, &json, KINDS.len());
    let o = meshbench(&["compare", s(&rec), s(&rec), "--strict"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // `report RUN` renders the stored run from its rows: the per-pair files are the same bytes,
    // the tables the same rows (with the paper's columns beside them).
    let rep = tmp.path().join("rep");
    let o = meshbench(&["report", s(&rec), "--out", s(&rep)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let (front, rendered) = (tmp.path().join("report"), rep.join("paper-eval"));
    for f in ["rows.csv", "rows.parquet", "unpaired.csv"] {
        assert!(std::fs::read(front.join(f)).unwrap() == std::fs::read(rendered.join(f)).unwrap(), "{f}");
    }
    for f in all_files(&front.join("plots")) {
        let name = f.strip_prefix(&front).unwrap();
        assert!(std::fs::read(&f).unwrap() == std::fs::read(rendered.join(name)).unwrap(), "{}", name.display());
    }
    for t in ["table2.md", "tableS1.md", "tableS2.md"] {
        let theirs = std::fs::read_to_string(rendered.join(t)).unwrap();
        // Every body row of the front end's table (not the header rows) begins a row of the report's.
        let method_rows: Vec<String> = std::fs::read_to_string(front.join(t))
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("|  |") && !l.starts_with("| method |"))
            .map(|l| l.trim_end_matches('|').to_string())
            .collect();
        assert!(!method_rows.is_empty(), "{t}");
        for row in method_rows {
            assert!(theirs.lines().any(|l| l.starts_with(&row)), "{t}: {row} not in the report's table");
        }
    }

    // A pair list: two predictions of method a against one ground truth.
    let gt = pert.join("identical");
    let first = std::fs::read_dir(&gt).unwrap().map(|e| e.unwrap().path()).find(|p| p.extension().is_some_and(|e| e == "obj")).unwrap();
    std::fs::copy(&first, tmp.path().join("gt.obj")).unwrap();
    std::fs::write(tmp.path().join("pairs.csv"), "method,pred,gt,transform,stem\na,gt.obj,gt.obj,,same\na,gt.obj,gt.obj,x-zy,turned\n").unwrap();
    let (rec2, json2) = (tmp.path().join("run2"), tmp.path().join("pairs.json"));
    let o = meshbench(&["eval", "--pairs", s(&tmp.path().join("pairs.csv")), "--out", s(&tmp.path().join("r2")), "--record", s(&rec2), "--json", s(&json2)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    figures_match(&rec2, &json2, 1);
    let rows = read_csv(&rec2.join("rows.csv"));
    assert_eq!(rows.len(), 2, "one record row per pair");
    assert_ne!(rows[0]["mesh"], rows[1]["mesh"], "each pair's record row has its own key");
    let o = meshbench(&["compare", s(&rec2), s(&rec2), "--strict"]);
    assert!(code(&o) == 0 && String::from_utf8_lossy(&o.stdout).contains("No per-mesh figure changed"), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn preset_record_is_the_run_behind_its_reports() {
    let tmp = tempfile::tempdir().unwrap();
    let pert = tmp.path().join("pert");
    let o = meshbench(&["perturb", "--in", "builtin", "--out", s(&pert), "--seed", "3"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let gt = pert.join("identical");
    let first = std::fs::read_dir(&gt).unwrap().map(|e| e.unwrap().path()).find(|p| p.extension().is_some_and(|e| e == "obj")).unwrap();
    std::fs::copy(&first, tmp.path().join("gt.obj")).unwrap();
    let noisy = pert.join("vertex_noise").join(first.file_name().unwrap());
    std::fs::copy(&noisy, tmp.path().join("noisy.obj")).unwrap();
    std::fs::write(tmp.path().join("pairs.csv"), "method,pred,gt,transform,stem\na,gt.obj,gt.obj,,same\na,noisy.obj,gt.obj,,noisy\n").unwrap();
    let (rec, json) = (tmp.path().join("run"), tmp.path().join("presets.json"));
    let o = meshbench(&["eval", "--pairs", s(&tmp.path().join("pairs.csv")), "--protocol", "all", "--out", s(&tmp.path().join("r")), "--record", s(&rec), "--json", s(&json)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(rec.join("record.json")).unwrap()).unwrap();
    let figures = record["figures"].as_array().unwrap();
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let docs = doc["protocols"].as_array().unwrap();
    assert_eq!(docs.len(), 7, "every protocol");
    let mut compared = 0;
    for d in docs {
        let protocol = d["protocol"].as_str().unwrap();
        for m in d["methods"].as_array().unwrap() {
            let method = m["method"].as_str().unwrap();
            for x in m["metrics"].as_array().unwrap() {
                // The report's mean of every metric is the record's figure, bit for bit.
                let name = format!("{method}/{protocol}/{protocol}.{}", x["name"].as_str().unwrap());
                let fig = figures.iter().find(|f| f["name"] == name.as_str()).unwrap_or_else(|| panic!("no figure {name}"));
                assert_eq!(fig["value"].as_f64().map(f64::to_bits), x["mean"].as_f64().map(f64::to_bits), "{name}");
                compared += 1;
            }
        }
    }
    assert!(compared >= 40, "{compared} figures compared");
    let rows = read_csv(&rec.join("rows.csv"));
    assert_eq!(rows.len(), 2 * 7, "one record row per pair and protocol");
    let bpt: Vec<&Record> = rows.iter().filter(|r| r["group"] == "a/bpt").collect();
    assert_eq!(bpt.len(), 2);
    assert_ne!(bpt[0]["mesh"], bpt[1]["mesh"], "each pair's record row has its own key");
    assert!(num(bpt[0], "bpt.CD") < num(bpt[1], "bpt.CD"), "the copy scores below the noisy prediction");
    assert!(bpt[0]["meshrcnn.Chamfer-L2"].is_empty(), "a row fills its own protocol's columns only");
    let o = meshbench(&["compare", s(&rec), s(&rec), "--strict"]);
    assert!(code(&o) == 0 && String::from_utf8_lossy(&o.stdout).contains("No per-mesh figure changed"), "{}", String::from_utf8_lossy(&o.stdout));
    // `report RUN` renders every protocol's report from the stored rows: the same summaries and rows.
    let rep = tmp.path().join("rep");
    let o = meshbench(&["report", s(&rec), "--out", s(&rep)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    for d in docs {
        let protocol = d["protocol"].as_str().unwrap();
        let path = rep.join("paper-protocols").join(format!("protocol-{protocol}.json"));
        let theirs: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for key in ["methods", "rows", "samples", "seed", "aggregation"] {
            assert_eq!(theirs[key], d[key], "{protocol}: {key}");
        }
    }
}
