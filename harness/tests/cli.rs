//! End-to-end tests of the `meshbench` binary.
//!
//! Exit codes under test (documented in `meshbench --help`): 0 all items ok, 1 some items failed
//! (each listed, batch continues), 2 invalid invocation.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn meshbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench")).args(args).output().expect("run meshbench")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

const GOOD_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
const BROKEN_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n";

fn shared_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared"))
}

fn spec_path(name: &str) -> String {
    format!("{}/../datasets-spec/corpora/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn help_lists_commands_and_flags() {
    let o = meshbench(&["--help"]);
    assert_eq!(code(&o), 0);
    let h = stdout(&o);
    for word in ["corpus", "mesh", "--threads", "Exit codes"] {
        assert!(h.contains(word), "--help lacks {word}:\n{h}");
    }
    let h = stdout(&meshbench(&["corpus", "stats", "--help"]));
    for word in ["--shard", "--out", "--json", "SPEC|DIR"] {
        assert!(h.contains(word), "corpus stats --help lacks {word}:\n{h}");
    }
    assert_eq!(code(&meshbench(&["corpus", "stats", "--shard", "5/4"])), 2);
    assert_eq!(code(&meshbench(&["frobnicate"])), 2);
}

#[test]
fn corpus_builtin_writes_loadable_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("builtin");
    let o = meshbench(&["corpus", "builtin", "--out", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 48, "only {} files", files.len());
    assert!(files.iter().all(|f| f.extension().is_some_and(|e| e == "obj")));

    // Every written file loads, and the directory corpus gives the same counts as the builtin one.
    let from_dir = stats_json(&[out.to_str().unwrap()]);
    let from_builtin = stats_json(&["builtin"]);
    let by_name = |v: &serde_json::Value| -> HashMap<String, (u64, u64, u64)> {
        v["items"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| {
                let n = i["name"].as_str().unwrap().trim_end_matches(".obj").to_string();
                assert_eq!(i["status"], "ok", "{i}");
                (n, (i["faces"].as_u64().unwrap(), i["vertices"].as_u64().unwrap(), i["components"].as_u64().unwrap()))
            })
            .collect()
    };
    assert_eq!(by_name(&from_dir), by_name(&from_builtin));
}

fn stats_json(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["corpus", "stats", "--json"];
    a.extend_from_slice(args);
    let o = meshbench(&a);
    assert!(code(&o) <= 1, "{:?}: {}", a, String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{a:?}: {e}\n{}", stdout(&o)))
}

#[test]
fn mesh_info_good_and_broken() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("tet.obj");
    let bad = dir.path().join("bad.obj");
    std::fs::write(&good, GOOD_OBJ).unwrap();
    std::fs::write(&bad, BROKEN_OBJ).unwrap();

    let o = meshbench(&["mesh", "info", good.to_str().unwrap()]);
    assert_eq!(code(&o), 0);
    let text = stdout(&o);
    assert!(text.contains("status: ok") && text.contains("faces: 4") && text.contains("vertices: 4"), "{text}");
    assert!(text.contains("components: 1") && text.contains("report:"), "{text}");

    let o = meshbench(&["mesh", "info", "--json", good.to_str().unwrap()]);
    assert_eq!(code(&o), 0);
    let rec: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(rec["file"], good.to_str().unwrap());
    assert_eq!(rec["status"], "ok");
    assert_eq!(rec["format"], "obj");
    assert_eq!(rec["faces"], 4);
    assert_eq!(rec["vertices"], 4);
    assert_eq!(rec["report"]["format"], "obj");
    assert!(rec["report"].is_object());

    let o = meshbench(&["mesh", "info", "--json", bad.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "a broken file exits 1");
    let rec: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let status = rec["status"].as_str().unwrap();
    assert!(status.starts_with("error: "), "{status}");
    assert!(status.contains(bad.to_str().unwrap()) && status.contains("line 5"), "{status}");
    assert!(rec["faces"].is_null() && rec["report"].is_null());

    // Many files: JSON Lines in argument order, the broken one in the middle does not stop the rest.
    let o = meshbench(&["mesh", "info", "--json", good.to_str().unwrap(), bad.to_str().unwrap(), good.to_str().unwrap()]);
    assert_eq!(code(&o), 1);
    let lines: Vec<serde_json::Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let statuses: Vec<_> = lines.iter().map(|l| l["status"].as_str().unwrap().starts_with("ok")).collect();
    assert_eq!(statuses, [true, false, true]);
}

fn mixed_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a_good.obj"), GOOD_OBJ).unwrap();
    std::fs::write(dir.path().join("b_broken.obj"), BROKEN_OBJ).unwrap();
    std::fs::write(dir.path().join("c_notes.txt"), "not a mesh\n").unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    std::fs::write(dir.path().join("sub/d_good.obj"), GOOD_OBJ).unwrap();
    dir
}

#[test]
fn corpus_stats_lists_every_file_and_goes_on() {
    let dir = mixed_dir();
    let out = dir.path().join("../").join(format!("{}-out", dir.path().file_name().unwrap().to_string_lossy()));
    let o = meshbench(&["corpus", "stats", dir.path().to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "failures exit 1: {}", String::from_utf8_lossy(&o.stderr));
    let text = stdout(&o);
    assert!(text.contains("| a_good.obj | ok | mesh | 4 | 4 | 1 |"), "{text}");
    assert!(text.contains("| sub/d_good.obj | ok |"), "{text}");
    let broken = text.lines().find(|l| l.starts_with("| b_broken.obj |")).expect("broken file listed");
    assert!(broken.contains("error:") && broken.contains("line 5"), "{broken}");
    let notes = text.lines().find(|l| l.starts_with("| c_notes.txt |")).expect("non-mesh file listed");
    // `.txt` is read as a point-cloud text file: a prose file is refused at its first word.
    assert!(notes.contains("error:") && notes.contains("line 1: column 1: \"not\" is not a number"), "{notes}");
    assert!(text.contains("4 meshes (2 ok, 2 failed)"), "{text}");

    for f in ["stats.md", "stats.csv", "stats.json", "stats.parquet", "stats-summary.csv", "faces-histogram.png", "faces-histogram.svg"] {
        let p = out.join(f);
        assert!(p.is_file() && std::fs::metadata(&p).unwrap().len() > 0, "{} missing", p.display());
    }
    let csv = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    std::fs::remove_dir_all(&out).unwrap();

    let json = stats_json(&[dir.path().to_str().unwrap()]);
    let items = json["items"].as_array().unwrap();
    let names: Vec<_> = items.iter().map(|i| i["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["a_good.obj", "b_broken.obj", "c_notes.txt", "sub/d_good.obj"]);
    assert_eq!(json["summary"][0]["stat"], "faces");
    assert_eq!(json["summary"][0]["meshes"], 2);
    assert_eq!(json["summary"][0]["total"], 8.0);
}

#[test]
fn output_does_not_depend_on_threads_and_shards_partition() {
    let one = meshbench(&["--threads", "1", "corpus", "stats", "--json", "builtin"]);
    let three = meshbench(&["--threads", "3", "corpus", "stats", "--json", "builtin"]);
    assert_eq!(code(&one), 0);
    assert_eq!(one.stdout, three.stdout);

    let all = stats_json(&["builtin"]);
    let mut all_names: Vec<String> = all["items"].as_array().unwrap().iter().map(|i| i["name"].as_str().unwrap().into()).collect();
    let mut sharded = Vec::new();
    for k in 1..=3 {
        let part = stats_json(&["builtin", "--shard", &format!("{k}/3")]);
        assert_eq!(part["shard"], format!("{k}/3"));
        sharded.extend(part["items"].as_array().unwrap().iter().map(|i| i["name"].as_str().unwrap().to_string()));
    }
    all_names.sort();
    sharded.sort();
    assert_eq!(all_names, sharded);
}

#[test]
fn bad_corpus_arguments_exit_2_with_a_message() {
    let o = meshbench(&["corpus", "stats", "/no/such/corpus.toml"]);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such/corpus.toml"));

    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("c.toml");
    std::fs::write(&spec, "kind = \"manifest\"\nmanifest = \"m.csv\"\n").unwrap();
    std::fs::write(dir.path().join("m.csv"), "file,faces\nx.obj,10\ny.obj,20\n").unwrap();
    let o = meshbench(&["corpus", "stats", spec.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("2 of the 2 files") && err.contains("x.obj") && err.contains("y.obj"), "{err}");
}

/// `mesh info --json` on every file of the shared corpus agrees with manifest.csv; components
/// from `corpus stats` too. Skips when ../shared is absent.
#[test]
fn shared_corpus_counts_match_manifest() {
    let manifest = shared_dir().join("corpus/manifest.csv");
    if !manifest.is_file() {
        test_support::skip(test_support::REQUIRE_SHARED, &format!("shared_corpus_counts_match_manifest: {} is absent", manifest.display()));
        return;
    }
    let mut rows: Vec<HashMap<String, String>> = Vec::new();
    let mut reader = csv::Reader::from_path(&manifest).unwrap();
    let headers = reader.headers().unwrap().clone();
    for r in reader.records() {
        let r = r.unwrap();
        rows.push(headers.iter().zip(r.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect());
    }
    assert_eq!(rows.len(), 1500);
    let obj = shared_dir().join("corpus/obj");
    let files: Vec<String> = rows.iter().map(|r| obj.join(&r["file"]).to_string_lossy().into_owned()).collect();
    let mut args = vec!["mesh", "info", "--json"];
    args.extend(files.iter().map(String::as_str));
    let o = meshbench(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let records: Vec<serde_json::Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(records.len(), 1500);
    let mut mismatches = Vec::new();
    for (row, (rec, file)) in rows.iter().zip(records.iter().zip(&files)) {
        assert_eq!(rec["file"], file.as_str(), "JSON Lines are in argument order");
        for key in ["faces", "vertices", "components"] {
            let want: u64 = row[key].parse().unwrap();
            if rec[key].as_u64() != Some(want) {
                mismatches.push(format!("{} {key}: manifest {want}, meshbench {}", row["file"], rec[key]));
            }
        }
    }
    assert!(mismatches.is_empty(), "{} mismatches, first: {:?}", mismatches.len(), &mismatches[..mismatches.len().min(10)]);

    // The paper-like subset spec selects exactly the rows flagged in the manifest.
    let sub = stats_json(&[&spec_path("shared-cc0-paperlike.toml")]);
    let got: Vec<&str> = sub["items"].as_array().unwrap().iter().map(|i| i["name"].as_str().unwrap()).collect();
    let want: Vec<&str> = rows.iter().filter(|r| r["paperlike_subset"] == "1").map(|r| r["file"].as_str()).collect();
    assert_eq!(got.len(), 934);
    assert_eq!(got, want);
    assert!(Path::new(&spec_path("shared-cc0.toml")).is_file());
}

/// `bench eval` finds `python-checks/bench/bench_eval.py` at run time (issue 14): from
/// `$MESHBENCH_PYTHON_CHECKS`, else from the working directory's checkout, and says clearly when
/// it cannot, still writing the `--json` rows (Python columns null). Only the structure is
/// checked, never a timing.
#[test]
fn bench_eval_locates_the_python_script_at_run_time() {
    let tmp = tempfile::tempdir().unwrap();
    let json = tmp.path().join("bench.json");
    let run = |cwd: &Path, checks: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_meshbench"));
        c.current_dir(cwd)
            .env("MESHBENCH_PYTHON", "/bin/true")
            .env_remove("MESHBENCH_PYTHON_CHECKS")
            .args(["bench", "eval", "--corpus", "builtin", "--runs", "1", "--fresh", "1", "--passes", "1", "--no-corpus", "--pairs", "5", "--json"])
            .arg(&json);
        if let Some(d) = checks {
            c.env("MESHBENCH_PYTHON_CHECKS", d);
        }
        c.output().expect("run meshbench")
    };
    let o = run(tmp.path(), Some("/no/such/python-checks"));
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let out = stdout(&o);
    assert!(out.contains("Python comparison skipped: $MESHBENCH_PYTHON_CHECKS is set but /no/such/python-checks/bench/bench_eval.py does not exist"), "{out}");
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = doc["rows"].as_array().unwrap();
    assert!(!rows.is_empty());
    assert!(rows.iter().any(|r| r["work"] == "self_intersection_exact" && r["meshbench_fresh_ms"]["median"].is_number()), "exact mode is timed, warm and fresh");
    for r in rows {
        let work = r["work"].as_str().unwrap();
        assert!(["self_intersection", "self_intersection_threads", "self_intersection_exact", "topology", "cd_hd"].contains(&work));
        // every row says its thread count: one, except the threaded search's row (all cores)
        assert_eq!(r["threads"].as_u64().unwrap() > 1, work == "self_intersection_threads", "{r}");
        assert!(r["python_ms"].is_null() && r["ratio"].is_null(), "{r}");
        for k in ["min", "median", "max"] {
            assert!(r["meshbench_ms"][k].is_number(), "{r}");
        }
    }
    // no variable, run outside any checkout: not found, said where it looked
    let o = run(tmp.path(), None);
    assert_eq!(code(&o), 0);
    let out = stdout(&o);
    assert!(out.contains("Python comparison skipped: python-checks/bench/bench_eval.py not found in"), "{out}");
    // from inside this checkout (a subdirectory) the script is found: /bin/true then prints
    // nothing, which is reported as a Python failure, not as a missing script
    let o = run(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/src")), None);
    assert_eq!(code(&o), 0);
    let out = stdout(&o);
    assert!(!out.contains("Python comparison skipped"), "{out}");
    assert!(out.contains("python failed on this mesh"), "{out}");
}
