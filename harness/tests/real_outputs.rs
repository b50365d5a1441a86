//! Real generator outputs as they come (issue 11): pair lists, single-file inputs, axis alignment,
//! the cloud ground-truth protocol, the scale/axis flags, point-cloud readers, weld modes.
//!
//! Corpus-mesh tests use `../shared/corpus` and print SKIP when it is absent.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use harness::corpus::{CorpusItem, ItemSource};
use metrics::align::{signed_permutations, Mat3};
use harness::eval::pairing::{GtGroup, Method, PairSpec};
use harness::eval::rows::{evaluate_group, EvalOptions};
use metrics::pair::{AlignMode, PairOptions};
use mesh::{Geometry, Mesh};
use metrics::distance::{chamfer_hausdorff, Normalization, PreparedSurface};

fn meshbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench"))
        .args(args)
        .output()
        .expect("run meshbench")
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
    r.records()
        .map(|rec| {
            h.iter()
                .zip(rec.unwrap().iter())
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn num(r: &Record, k: &str) -> f64 {
    r[k].parse()
        .unwrap_or_else(|_| panic!("{k} = {:?} in {r:?}", r[k]))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn corpus_dir() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/corpus/obj");
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!("SKIP: {} not found (shared data absent)", p.display());
        None
    }
}

fn load(p: &Path) -> Mesh {
    match mesh::io::load(p).unwrap().geometry {
        Geometry::Mesh(m) => m,
        Geometry::Points(_) => panic!("{} has no faces", p.display()),
    }
}

fn corpus_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

/// Coarse CDs of every signed permutation of the mesh against itself: (identity, best other).
fn self_symmetry(m: &Mesh) -> (f64, f64) {
    let p = PreparedSurface::new(m, Normalization::PAPER).unwrap();
    let a = p.sample(256, 1);
    let b = p.sample(256, 2);
    let cds: Vec<f64> = signed_permutations()
        .iter()
        .map(|t| chamfer_hausdorff(&a, &t.apply_all(&b)).unwrap().cd)
        .collect();
    (
        cds[0],
        cds[1..].iter().cloned().fold(f64::INFINITY, f64::min),
    )
}

/// Corpus meshes whose every non-identity permutation is clearly worse than the identity (no
/// mirror or rotational symmetry), so the permutation that undoes a transform is unique.
fn asymmetric_corpus_meshes(dir: &Path, n: usize) -> Vec<PathBuf> {
    corpus_files(dir)
        .into_iter()
        .step_by(7)
        .filter(|p| {
            let (id, other) = self_symmetry(&load(p));
            other > 2.0 * id
        })
        .take(n)
        .collect()
}

fn item(p: &Path) -> CorpusItem {
    CorpusItem {
        name: p.file_name().unwrap().to_string_lossy().into_owned(),
        source: ItemSource::File(p.to_path_buf()),
        faces_hint: None,
    }
}

#[test]
fn search_recovers_each_of_the_48_signed_permutations() {
    let Some(dir) = corpus_dir() else { return };
    let meshes = asymmetric_corpus_meshes(&dir, 2);
    assert_eq!(meshes.len(), 2, "too few asymmetric corpus meshes");
    let methods = vec![Method {
        name: "gen".into(),
        tokenizer: None,
    }];
    let opts = EvalOptions {
        pair: PairOptions { align: AlignMode::Search, samples: 512, ..Default::default() },
        ..Default::default()
    };
    for path in &meshes {
        // The prediction is the ground truth turned by M (the pair's transform); search must find
        // M's inverse (its transpose) and score like an identical copy.
        let perms = signed_permutations();
        let group = GtGroup {
            key: "g".into(),
            gt: item(path),
            pairs: perms
                .iter()
                .enumerate()
                .map(|(i, m)| PairSpec {
                    method: 0,
                    stem: format!("p{i}"),
                    pred: item(path),
                    transform: Some(*m),
                })
                .collect(),
        };
        let rows = evaluate_group(&group, &methods, &opts);
        let identity_cd = rows[0].cd.unwrap();
        for (m, r) in perms.iter().zip(&rows) {
            assert_eq!(r.status, "ok");
            let inverse = Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| m.0[j][i])));
            assert_eq!(
                r.align,
                inverse.to_string(),
                "{}: transform {m}",
                path.display()
            );
            assert!(
                (r.cd.unwrap() - identity_cd).abs() < 1e-9,
                "{}: {m}: cd {:?} vs {identity_cd}",
                path.display(),
                r.cd
            );
            assert_eq!(
                r.axis_mismatch,
                Some(!m.is_identity()),
                "{}: {m}",
                path.display()
            );
        }
    }
}

#[test]
fn flags_are_set_on_swapped_scaled_and_truncated_copies_only() {
    let Some(dir) = corpus_dir() else { return };
    let gt = asymmetric_corpus_meshes(&dir, 1).remove(0);
    let tmp = tempfile::tempdir().unwrap();
    let m = load(&gt);
    // Truncated: the faces whose centroid lies within a tenth of the box diagonal of face 0's
    // first corner (a small piece of the object).
    let b = m.aabb().unwrap();
    let c0 = m.positions[m.faces[0][0] as usize];
    let near = |f: &[u32; 3]| {
        let c = [0, 1, 2].map(|k| f.iter().map(|&i| m.positions[i as usize][k]).sum::<f64>() / 3.0);
        (0..3).map(|k| (c[k] - c0[k]).powi(2)).sum::<f64>().sqrt() < 0.1 * b.diagonal()
    };
    let faces: Vec<[u32; 3]> = m.faces.iter().copied().filter(near).collect();
    assert!(!faces.is_empty());
    mesh::io::write_obj(
        &tmp.path().join("truncated.obj"),
        &Mesh {
            positions: m.positions.clone(),
            faces,
        },
    )
    .unwrap();
    std::fs::copy(&gt, tmp.path().join("gt.obj")).unwrap();
    std::fs::write(
        tmp.path().join("pairs.csv"),
        "method,pred,gt,transform,stem\n\
         a,gt.obj,gt.obj,,identical\n\
         a,gt.obj,gt.obj,x-zy,swapped\n\
         a,gt.obj,gt.obj,3 0 0 0 3 0 0 0 3,scaled\n\
         a,truncated.obj,gt.obj,,truncated\n",
    )
    .unwrap();
    let out = tmp.path().join("report");
    let o = meshbench(&[
        "eval",
        "--pairs",
        s(&tmp.path().join("pairs.csv")),
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows = read_csv(&out.join("rows.csv"));
    let by: HashMap<&str, &Record> = rows.iter().map(|r| (r["stem"].as_str(), r)).collect();
    let flag = |stem: &str, k: &str| by[stem][k].as_str() == "true";
    assert!(!flag("identical", "axis_mismatch") && !flag("identical", "scale_mismatch"));
    assert!(flag("swapped", "axis_mismatch") && !flag("swapped", "scale_mismatch"));
    assert_eq!(by["swapped"]["align_best"], "xz-y");
    assert!(num(by["swapped"], "cd_best_align") < 0.5 * num(by["swapped"], "cd"));
    assert!(flag("scaled", "scale_mismatch") && !flag("scaled", "axis_mismatch"));
    assert!((num(by["scaled"], "scale_ratio") - 3.0).abs() < 1e-9);
    assert!(
        num(by["truncated"], "scale_ratio") < 0.5 && flag("truncated", "scale_mismatch"),
        "{:?}",
        by["truncated"]
    );
    assert!((num(by["identical"], "scale_ratio") - 1.0).abs() < 1e-12);
    let err = stderr(&o);
    // (The truncated piece, on its own box, may also match a permutation better: no assertion.)
    let axis = rows.iter().filter(|r| r["axis_mismatch"] == "true").count();
    assert!(
        err.contains(&format!("{axis} pair(s) flagged axis_mismatch")),
        "{err}"
    );
    assert!(err.contains("2 pair(s) flagged scale_mismatch"), "{err}");
    let s1 = std::fs::read_to_string(out.join("tableS1.md")).unwrap();
    assert!(
        s1.contains(&format!("**axis_mismatch**: {axis} of 4 pairs of a")),
        "{s1}"
    );
    assert!(
        !s1.contains("Paper (Nautilus"),
        "user data gets no paper rows by default"
    );
    // --norm-frame gt: the truncated copy keeps its size, so its missing part is found.
    let out2 = tmp.path().join("report-gt");
    let o = meshbench(&[
        "eval",
        "--pairs",
        s(&tmp.path().join("pairs.csv")),
        "--out",
        s(&out2),
        "--norm-frame",
        "gt",
        "--paper-rows",
        "nautilus",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows2 = read_csv(&out2.join("rows.csv"));
    let t2 = rows2.iter().find(|r| r["stem"] == "truncated").unwrap();
    assert_eq!(t2["missing_part"], "true");
    assert!(
        num(t2, "cd_gt_to_pred") > 2.0 * num(t2, "cd_pred_to_gt"),
        "{t2:?}"
    );
    assert!(std::fs::read_to_string(out2.join("tableS1.md"))
        .unwrap()
        .contains("Paper (Nautilus"));
}

fn write_xyz(path: &Path, pts: &[[f64; 3]], extra: bool) {
    let mut text = String::from("# x y z nx ny nz\n");
    for p in pts {
        if extra {
            text.push_str(&format!("{} {} {} 0 0 1\n", p[0], p[1], p[2]));
        } else {
            text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
        }
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn dense_cloud_ground_truth_is_subsampled_to_the_noise_floor_order_and_thread_independent() {
    let Some(dir) = corpus_dir() else { return };
    let src = corpus_files(&dir).into_iter().nth(40).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let m = load(&src);
    let dense = metrics::sampling::sample_surface(&m, 16384, 11).unwrap();
    write_xyz(&tmp.path().join("cloud.xyz"), &dense, true);
    let mut shuffled = dense.clone();
    shuffled.reverse();
    shuffled.rotate_left(5000);
    let sh = tmp.path().join("shuffled");
    std::fs::create_dir_all(&sh).unwrap();
    write_xyz(&sh.join("cloud.xyz"), &shuffled, false);
    std::fs::copy(&src, tmp.path().join("cloud.obj")).unwrap();
    let run = |gt: &Path, extra: &[&str], name: &str| -> Record {
        let out = tmp.path().join(name);
        let pred = format!("m={}", tmp.path().join("cloud.obj").display());
        let mut args = vec![
            "eval",
            "--gt",
            s(gt),
            "--pred",
            pred.as_str(),
            "--out",
            s(&out),
        ];
        args.extend(extra);
        let o = meshbench(&args);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        read_csv(&out.join("rows.csv")).remove(0)
    };
    let paper = run(&tmp.path().join("cloud.xyz"), &[], "paper");
    assert_eq!(
        (
            paper["gt_kind"].as_str(),
            num(&paper, "gt_points"),
            num(&paper, "gt_samples")
        ),
        ("points", 16384.0, 1024.0)
    );
    let all = run(
        &tmp.path().join("cloud.xyz"),
        &["--gt-samples", "all"],
        "all",
    );
    assert_eq!(num(&all, "gt_samples"), 16384.0);
    // The mesh against itself (mesh ground truth): the 1,024-vs-1,024 noise floor.
    let floor = run(&tmp.path().join("cloud.obj"), &[], "floor");
    let noise = num(&floor, "noise_cd");
    let cd = num(&paper, "cd");
    assert!(
        cd > 0.75 * noise && cd < 1.33 * noise,
        "cloud GT cd {cd} vs noise floor {noise}"
    );
    assert!(
        num(&all, "cd") < 0.8 * cd,
        "all points: {} vs {cd}",
        num(&all, "cd")
    );
    // Order of the points in the file and thread count change nothing.
    let reordered = run(&sh.join("cloud.xyz"), &["--threads", "1"], "reordered");
    assert_eq!(reordered["cd"], paper["cd"]);
    assert_eq!(reordered["hd"], paper["hd"]);
}

#[test]
fn pair_lists_many_to_one_per_method_ground_truths_and_missing_files() {
    let Some(dir) = corpus_dir() else { return };
    let files = corpus_files(&dir);
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    for (i, name) in [
        "bpt/003.obj",
        "bpt/pc_cond_003.obj",
        "bpt/pc_cond_003_b.obj",
        "fast/cond/003.obj",
        "fast/out_003.obj",
        "bpt/004.obj",
    ]
    .iter()
    .enumerate()
    {
        let p = t.join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        // 003 and its predictions are one mesh, 004 another.
        std::fs::copy(
            &files[if i == 5 {
                20
            } else if i < 3 {
                10
            } else {
                30
            }],
            &p,
        )
        .unwrap();
    }
    std::fs::write(
        t.join("pairs.csv"),
        "method,pred,gt\nbpt,bpt/pc_cond_003.obj,bpt/003.obj\nbpt,bpt/pc_cond_003_b.obj,bpt/003.obj\nfast,fast/out_003.obj,fast/cond/003.obj\nfast,fast/missing.obj,fast/cond/003.obj\nbpt,bpt/pc_cond_004.obj,bpt/004.obj\n",
    )
    .unwrap();
    let out = t.join("report");
    let o = meshbench(&["eval", "--pairs", s(&t.join("pairs.csv")), "--out", s(&out)]);
    assert_eq!(
        code(&o),
        1,
        "two missing predictions are failures: {}",
        stderr(&o)
    );
    let rows = read_csv(&out.join("rows.csv"));
    let names: Vec<(&str, &str, &str)> = rows
        .iter()
        .map(|r| {
            (
                r["method"].as_str(),
                r["stem"].as_str(),
                r["status"].as_str(),
            )
        })
        .collect();
    assert_eq!(names.len(), 5);
    assert_eq!(
        &names[..2],
        &[
            ("bpt", "bpt/pc_cond_003", "ok"),
            ("bpt", "bpt/pc_cond_003_b", "ok")
        ]
    );
    assert_eq!((names[2].0, names[2].1), ("bpt", "bpt/pc_cond_004"));
    assert_eq!(&names[3], &("fast", "fast/out_003", "ok"));
    // A missing file is its row's error, naming the file once.
    for r in [&rows[2], &rows[4]] {
        assert!(r["status"].starts_with("error: "), "{r:?}");
        assert_eq!(r["status"].matches(".obj").count(), 1, "{}", r["status"]);
    }
    // Both predictions of one ground truth share its samples: identical copies score the same.
    assert_eq!(rows[0]["cd"], rows[1]["cd"]);
    assert_eq!(rows[0]["seed"], rows[1]["seed"]);
    let t2 = std::fs::read_to_string(out.join("table2.md")).unwrap();
    assert!(t2.contains("| bpt ") && t2.contains("| fast "), "{t2}");
}

#[test]
fn stem_pairing_lists_unpredicted_ground_truths_once_and_orphans_as_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let cube = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
                f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
    for p in [
        "gt/a.obj",
        "gt/b.obj",
        "gt/c.obj",
        "m1/a.obj",
        "m1/zzz.obj",
        "m2/a.obj",
        "m2/b.obj",
    ] {
        std::fs::create_dir_all(t.join(p).parent().unwrap()).unwrap();
        std::fs::write(t.join(p), cube).unwrap();
    }
    let out = t.join("report");
    let o = meshbench(&[
        "eval",
        "--gt",
        s(&t.join("gt")),
        "--pred",
        &format!("m1={}", t.join("m1").display()),
        "--pred",
        &format!("m2={}", t.join("m2").display()),
        "--out",
        s(&out),
    ]);
    let err = stderr(&o);
    assert_eq!(code(&o), 1, "{err}");
    assert_eq!(read_csv(&out.join("rows.csv")).len(), 3);
    let unpaired = read_csv(&out.join("unpaired.csv"));
    let gts: Vec<&Record> = unpaired.iter().filter(|u| u["side"] == "gt").collect();
    assert_eq!(
        gts.len(),
        2,
        "b (no m1) and c (nobody), once each: {unpaired:?}"
    );
    assert!(gts.iter().any(|u| u["reason"].contains("from m1, m2")));
    assert!(
        err.contains("2 ground truth(s) without a prediction"),
        "{err}"
    );
    assert_eq!(err.matches("error: m1 prediction").count(), 1, "{err}");
    assert!(
        !err.contains("gt/c.obj"),
        "unpredicted ground truths are not printed one by one: {err}"
    );
}

#[test]
fn single_files_are_one_item_corpora_and_spec_errors_are_not_doubled() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::fs::write(t.join("gt.obj"), tet).unwrap();
    std::fs::write(t.join("out_001.obj"), tet).unwrap();
    let out = t.join("report");
    let o = meshbench(&[
        "eval",
        "--gt",
        s(&t.join("gt.obj")),
        "--pred",
        &format!("m={}", t.join("out_001.obj").display()),
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows = read_csv(&out.join("rows.csv"));
    assert_eq!((rows.len(), rows[0]["status"].as_str()), (1, "ok"));
    // A cloud file as ground truth (with a BOM and extra columns).
    std::fs::write(
        t.join("gt.xyz"),
        "\u{feff}0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n0.3 0.3 0.3 1\n",
    )
    .unwrap();
    let o = meshbench(&[
        "eval",
        "--gt",
        s(&t.join("gt.xyz")),
        "--pred",
        &format!("m={}", t.join("out_001.obj").display()),
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // A malformed cloud: its row's error names file and line once.
    std::fs::write(t.join("bad.xyz"), "0 0 0\n1 0\n").unwrap();
    let o = meshbench(&[
        "eval",
        "--gt",
        s(&t.join("bad.xyz")),
        "--pred",
        &format!("m={}", t.join("out_001.obj").display()),
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 1);
    let status = read_csv(&out.join("rows.csv")).remove(0)["status"].clone();
    assert!(
        status.contains("bad.xyz: line 2: 2 columns, but the first point has 3"),
        "{status}"
    );
    assert_eq!(status.matches("bad.xyz").count(), 1, "{status}");
    // A spec that is not text: one message, not two.
    std::fs::write(t.join("spec.toml"), b"\xff\xfe\x00").unwrap();
    let o = meshbench(&[
        "eval",
        "--gt",
        s(&t.join("spec.toml")),
        "--pred",
        &format!("m={}", t.join("out_001.obj").display()),
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 2);
    let err = stderr(&o);
    assert_eq!(err.matches("UTF-8").count(), 1, "{err}");
}

fn check_json(path: &Path, flags: &[&str]) -> serde_json::Value {
    let mut args = vec!["check", "--json", s(path)];
    args.extend(flags);
    let o = meshbench(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn weld_modes_on_a_mesh_with_repeated_index_faces() {
    let tmp = tempfile::tempdir().unwrap();
    // Two triangles sharing an edge through duplicated vertices (5 = 2, 6 = 3), plus a face that
    // repeats index 1 and one that repeats only after the weld (2 and its duplicate 5).
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 5 4 6\nf 1 1 4\nf 2 5 4\n";
    let p = tmp.path().join("m.obj");
    std::fs::write(&p, obj).unwrap();
    let get =
        |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k} in {v}"));
    let exact = check_json(&p, &[]);
    assert_eq!(exact["weld"], "exact");
    assert_eq!(
        (
            get(&exact, "faces"),
            get(&exact, "vertices_after_weld"),
            get(&exact, "vertices_merged")
        ),
        (4, 4, 2)
    );
    assert_eq!(get(&exact, "faces_dropped_repeated_index"), 0);
    assert!(exact.get("welded_vertices").is_none());
    for flags in [&["--weld", "none"][..], &["--no-weld"]] {
        let none = check_json(&p, flags);
        assert_eq!(none["weld"], "none");
        assert_eq!(
            (
                get(&none, "faces"),
                get(&none, "vertices_after_weld"),
                get(&none, "vertices_merged")
            ),
            (4, 6, 0)
        );
    }
    let compat = check_json(&p, &["--pymeshlab-compat"]);
    assert_eq!(compat["weld"], "pymeshlab-compat");
    assert_eq!(
        (
            get(&compat, "faces"),
            get(&compat, "faces_dropped_repeated_index"),
            get(&compat, "vertices_merged")
        ),
        (3, 1, 0)
    );
    // --weld pymeshlab: the loader's drop, then merge_close_vertices at diag/10 000 (vertex 7 is
    // 1e-6 from vertex 2: merged; exact duplicates too) and the faces that then repeat an index go.
    let near = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 1.000001 0 0\nv 0 1 0\nf 1 2 3\nf 5 4 6\nf 1 1 4\nf 2 5 4\n";
    let q = tmp.path().join("near.obj");
    std::fs::write(&q, near).unwrap();
    let pm = check_json(&q, &["--weld", "pymeshlab"]);
    assert_eq!(pm["weld"], "pymeshlab");
    assert_eq!(
        (
            get(&pm, "faces"),
            get(&pm, "faces_dropped_repeated_index"),
            get(&pm, "vertices_after_weld"),
            get(&pm, "vertices_merged")
        ),
        (2, 2, 4, 2)
    );
    assert_eq!((get(&pm, "boundary_edges"), get(&pm, "components")), (4, 1));
    let ex = check_json(&q, &[]);
    assert_eq!(
        (
            get(&ex, "faces"),
            get(&ex, "vertices_after_weld"),
            get(&ex, "vertices_merged")
        ),
        (4, 5, 1)
    );
    assert!(
        meshbench(&["check", "--weld", "pymeshlab", "--no-weld", s(&q)])
            .status
            .code()
            == Some(2)
    );
}

#[test]
fn the_shipped_example_end_to_end() {
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets-spec/examples/real-outputs");
    let pairs = ex.join("pairs.csv");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("as-published");
    let o = meshbench(&["eval", "--pairs", s(&pairs), "--out", s(&out)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 pair(s) flagged axis_mismatch"),
        "{}",
        stderr(&o)
    );
    let rows = read_csv(&out.join("rows.csv"));
    assert_eq!(rows.len(), 4);
    let by: HashMap<&str, &Record> = rows.iter().map(|r| (r["stem"].as_str(), r)).collect();
    for stem in ["gen_a/pc_cond_003", "gen_a/pc_cond_007"] {
        let r = by[stem];
        assert_eq!(
            (
                r["status"].as_str(),
                r["axis_mismatch"].as_str(),
                r["align"].as_str()
            ),
            ("ok", "true", "xyz"),
            "{r:?}"
        );
        assert!(num(r, "cd_best_align") < 0.5 * num(r, "cd"), "{r:?}");
        assert_eq!(
            (num(r, "gt_points"), num(r, "gt_samples")),
            (2048.0, 1024.0)
        );
    }
    assert_eq!(by["gen_b/003_seed1"]["axis_mismatch"], "false");
    // One cloud, two predictions: the same ground-truth samples (seed).
    assert_eq!(by["gen_b/003_seed1"]["seed"], by["gen_b/003_seed2"]["seed"]);
    assert_eq!(
        by["gen_b/003_seed1"]["seed"],
        by["gen_a/pc_cond_003"]["seed"]
    );
    assert!(std::fs::read_to_string(out.join("tableS1.md"))
        .unwrap()
        .contains("**axis_mismatch**: 2 of 2 pairs of gen_a"));
    let out2 = tmp.path().join("aligned");
    let json = tmp.path().join("s.json");
    let o = meshbench(&[
        "eval",
        "--pairs",
        s(&pairs),
        "--align",
        "search",
        "--norm-frame",
        "gt",
        "--out",
        s(&out2),
        "--json",
        s(&json),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows2 = read_csv(&out2.join("rows.csv"));
    let by2: HashMap<&str, &Record> = rows2.iter().map(|r| (r["stem"].as_str(), r)).collect();
    let a = by2["gen_a/pc_cond_003"];
    // xz-y undoes the frame; the dolphin is mirror-symmetric, so a mirror of it may score as low.
    assert_ne!(a["align"], "xyz");
    // Aligned, gen_a's dolphin is gen_b's complete one turned: the same figures up to sampling.
    let full = by2["gen_b/003_seed1"];
    assert!(
        (num(a, "cd") / num(full, "cd") - 1.0).abs() < 0.25,
        "{} vs {}",
        a["cd"],
        full["cd"]
    );
    let t = by2["gen_b/003_seed2"];
    assert_eq!(t["missing_part"], "true");
    assert!(
        num(t, "cd_gt_to_pred") > 2.0 * num(t, "cd_pred_to_gt"),
        "{t:?}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let row = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["stem"] == "gen_a/pc_cond_003")
        .unwrap();
    let m = Mat3::parse(row["align"].as_str().unwrap()).unwrap();
    assert_eq!(row["align_matrix"], serde_json::json!(m.entries()));
    assert_eq!(v["align"], "search");
}
