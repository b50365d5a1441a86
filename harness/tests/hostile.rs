//! Hostile inputs and interrupted runs, end to end through the `meshbench` binary: a run killed
//! with SIGKILL at random points never leaves a folder that a later command accepts wrongly,
//! records whose rows were altered are refused, merge refuses its own input as output and names
//! the field that differs, budgets give clear errors instead of aborts, `--norm` is a closed list,
//! eval reports do not depend on `--threads`, and corpus walking survives symlink loops.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use harness::record::Record;
use rand::{Rng, SeedableRng};

fn repo() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn cmd() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_meshbench"));
    c.current_dir(repo());
    c
}

fn meshbench(args: &[&str]) -> Output {
    cmd().args(args).output().expect("run meshbench")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally (not killed by a signal)")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn suite(dir: &Path, extra: &str) -> PathBuf {
    let path = dir.join("small.toml");
    let text = format!(
        r#"name = "small"
corpus = "builtin"
limit = 12
metrics = ["compression_ratio", "local_ratio", "cd", "failed"]
[table1]
protocols = ["reference", "common"]
tokenizers = ["amt", "nautilus", "edgerunner"]
[eval]
limit = 8
samples = 256
{extra}
[[eval.method]]
name = "hole"
perturb = "punched_hole"
"#
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn run_ok(suite: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["run", s(suite), "--out", s(out), "--no-progress"];
    args.extend_from_slice(extra);
    let o = meshbench(&args);
    assert_eq!(code(&o), 0, "{}", text(&o));
}

/// Every later command either accepts a folder whose record verifies against its rows, or
/// refuses with exit 2 and an `error:` line. Returns whether the folder was accepted.
fn later_commands_are_honest(base: &Path, dir: &Path, scratch: &Path) -> bool {
    let valid = Record::read_verified(dir).is_ok();
    let checks: Vec<Output> = vec![
        meshbench(&["compare", s(base), s(dir)]),
        meshbench(&["dashboard", s(dir), "--out", s(&scratch.join("d.html"))]),
        meshbench(&["baseline", "save", s(dir), "--as", "k", "--dir", s(&scratch.join("bl"))]),
    ];
    for o in &checks {
        let c = code(o);
        if valid {
            assert!(c == 0 || c == 1, "a valid record was refused: {}", text(o));
        } else {
            assert_eq!(c, 2, "an unverifiable folder was accepted: {}", text(o));
            assert!(text(o).contains("error:"), "{}", text(o));
        }
    }
    valid
}

#[test]
fn a_run_killed_at_random_points_never_leaves_a_folder_that_lies() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = suite(tmp.path(), "");
    let base = tmp.path().join("base");
    run_ok(&suite, &base, &[]);
    let out = tmp.path().join("out");
    run_ok(&suite, &out, &[]);
    let start = std::time::Instant::now();
    run_ok(&suite, &tmp.path().join("timing"), &[]);
    let full = start.elapsed();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(std::env::var("KILL_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(7));
    let rounds: usize = std::env::var("KILL_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(6);
    let mut accepted = 0;
    for _ in 0..rounds {
        let mut child = cmd()
            .args(["run", s(&suite), "--out", s(&out), "--no-progress"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(full.mul_f64(rng.random_range(0.0..1.1)));
        let _ = child.kill(); // SIGKILL on Unix
        let _ = child.wait();
        accepted += usize::from(later_commands_are_honest(&base, &out, tmp.path()));
    }
    // The previous complete run is never destroyed by an interrupted one.
    assert_eq!(accepted, rounds, "a killed rerun left the previous record unusable");
    // A stale staging folder does not confuse the next run.
    run_ok(&suite, &out, &[]);
    assert!(Record::read_verified(&out).is_ok());
}

#[test]
fn records_whose_rows_do_not_match_are_refused_everywhere() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = suite(tmp.path(), "");
    let base = tmp.path().join("base");
    run_ok(&suite, &base, &[]);
    let cut = tmp.path().join("cut");
    run_ok(&suite, &cut, &[]);
    // What a kill used to leave: the old record and Parquet beside a new, short rows.csv.
    let csv = std::fs::read_to_string(cut.join("rows.csv")).unwrap();
    let short: String = csv.lines().take(5).map(|l| format!("{l}\n")).collect();
    std::fs::write(cut.join("rows.csv"), short).unwrap();
    assert!(!later_commands_are_honest(&base, &cut, tmp.path()));
    let o = meshbench(&["compare", s(&base), s(&cut)]);
    assert!(text(&o).contains("rows.csv") && text(&o).contains("SHA-256"), "{}", text(&o));
    // Same when only the count is wrong (an edited record.json).
    let lied = tmp.path().join("lied");
    run_ok(&suite, &lied, &[]);
    let mut r: serde_json::Value = serde_json::from_slice(&std::fs::read(lied.join("record.json")).unwrap()).unwrap();
    r["rows"]["count"] = serde_json::json!(3);
    std::fs::write(lied.join("record.json"), serde_json::to_string_pretty(&r).unwrap()).unwrap();
    let o = meshbench(&["compare", s(&base), s(&lied)]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(text(&o).contains("rows.count = 3"), "{}", text(&o));
}

#[test]
fn merge_refuses_its_input_as_output_and_names_the_differing_field() {
    let tmp = tempfile::tempdir().unwrap();
    let suite_path = suite(tmp.path(), "");
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    run_ok(&suite_path, &a, &["--shard", "1/2"]);
    // Shard 2 named by a relative path from the repository root's point of view is the same file.
    let rel = pathdiff(&suite_path);
    run_ok(&rel, &b, &["--shard", "2/2"]);
    let o = meshbench(&["merge", s(&a), s(&b), "--out", s(&a)]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(text(&o).contains("is one of the shards"), "{}", text(&o));
    assert!(Record::read_verified(&a).is_ok(), "shard a must be intact");
    let merged = tmp.path().join("m");
    let o = meshbench(&["merge", s(&a), s(&b), "--out", s(&merged)]);
    assert_eq!(code(&o), 0, "relative vs absolute suite path of the same file: {}", text(&o));
    // A shard of a different suite: the message says which field differs.
    let other_dir = tmp.path().join("other");
    std::fs::create_dir_all(&other_dir).unwrap();
    let other = suite(&other_dir, "seed = 5");
    let c = tmp.path().join("c");
    run_ok(&other, &c, &["--shard", "2/2"]);
    let o = meshbench(&["merge", s(&a), s(&c), "--out", s(&tmp.path().join("m2"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(text(&o).contains("options:") && text(&o).contains("suite.file_sha256"), "{}", text(&o));
    // A truncated shard is refused, not merged silently.
    let csv = std::fs::read_to_string(b.join("rows.csv")).unwrap();
    std::fs::write(b.join("rows.csv"), &csv[..csv.len() / 2]).unwrap();
    let o = meshbench(&["merge", s(&a), s(&b), "--out", s(&tmp.path().join("m3"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}

/// `path` relative to the repository root (where the binary runs), via `..` components.
fn pathdiff(path: &Path) -> PathBuf {
    let root = std::fs::canonicalize(repo()).unwrap();
    let path = std::fs::canonicalize(path).unwrap();
    let up = root.components().count() - 1;
    let mut rel = PathBuf::new();
    for _ in 0..up {
        rel.push("..");
    }
    rel.join(path.strip_prefix("/").unwrap())
}

#[test]
fn budgets_are_clear_errors_not_aborts() {
    let tmp = tempfile::tempdir().unwrap();
    let gt = tmp.path().join("gt");
    std::fs::create_dir_all(&gt).unwrap();
    std::fs::write(gt.join("t.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n").unwrap();
    let pred = format!("p={}", gt.display());
    let eout = tmp.path().join("e");
    for extra in [["--samples", "4000000000"], ["--repeats", "100000000"]] {
        let mut args = vec!["eval", "--gt", s(&gt), "--pred", &pred, "--out", s(&eout)];
        args.extend_from_slice(&extra);
        let o = meshbench(&args);
        assert_eq!(code(&o), 2, "{}", text(&o));
        assert!(text(&o).contains("--max-sample-points"), "{}", text(&o));
    }
    let big = suite(tmp.path(), "").with_file_name("big.toml");
    std::fs::write(&big, std::fs::read_to_string(tmp.path().join("small.toml")).unwrap().replace("samples = 256", "samples = 4000000000")).unwrap();
    let o = meshbench(&["run", s(&big), "--out", s(&tmp.path().join("r")), "--no-progress"]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(text(&o).contains("--max-sample-points"), "{}", text(&o));
    // The defaults are printed in --help and the budgets are in the record.
    let help = text(&meshbench(&["run", "--help"]));
    for flag in ["--max-file-bytes", "--max-instanced-faces", "--max-sample-points", "default: 50000000"] {
        assert!(help.contains(flag), "{flag} missing from --help:\n{help}");
    }
    let out = tmp.path().join("ok");
    run_ok(&tmp.path().join("small.toml"), &out, &["--max-sample-points", "1000"]);
    let r = Record::read_verified(&out).unwrap();
    assert_eq!(r.budgets.unwrap().max_sample_points, 1000);
    // --norm is a closed list.
    let o = meshbench(&["eval", "--gt", s(&gt), "--pred", &pred, "--norm", "7"]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(text(&o).contains("0.95"), "{}", text(&o));
}

#[test]
fn eval_reports_do_not_depend_on_the_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let gt = tmp.path().join("gt");
    let pred = tmp.path().join("pred");
    std::fs::create_dir_all(&gt).unwrap();
    std::fs::create_dir_all(&pred).unwrap();
    for (i, dz) in [0.0, 0.1, 0.3].iter().enumerate() {
        let m = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 {}\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n", 1.0 + dz);
        std::fs::write(gt.join(format!("m{i}.obj")), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n").unwrap();
        std::fs::write(pred.join(format!("m{i}.obj")), m).unwrap();
    }
    let out = tmp.path().join("e");
    let p = format!("p={}", pred.display());
    let mut reports = Vec::new();
    for t in ["1", "2"] {
        let o = meshbench(&["--threads", t, "eval", "--gt", s(&gt), "--pred", &p, "--out", s(&out), "--no-progress"]);
        assert_eq!(code(&o), 0, "{}", text(&o));
        let mut files: Vec<PathBuf> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
        files.sort();
        assert!(files.iter().any(|f| f.ends_with("table2.md")), "{files:?}");
        let md: Vec<String> = files.iter().map(|f| String::from_utf8_lossy(&std::fs::read(f).unwrap()).into_owned()).collect();
        assert!(md.iter().all(|m| !m.contains("--threads")), "a report echoes --threads");
        reports.push(md);
    }
    assert_eq!(reports[0], reports[1]);
}

#[cfg(unix)]
#[test]
fn corpus_walking_survives_symlink_loops_and_lists_special_files() {
    use std::os::unix::fs::symlink;
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("c");
    std::fs::create_dir_all(&root).unwrap();
    std::fs::write(root.join("a.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    symlink(".", root.join("self")).unwrap();
    symlink(".", root.join("again")).unwrap();
    symlink("/etc", root.join("etc")).unwrap();
    symlink(root.join("gone.obj"), root.join("dangling.obj")).unwrap();
    assert!(Command::new("mkfifo").arg(root.join("pipe.obj")).status().unwrap().success());
    let mut child = cmd().args(["corpus", "stats", s(&root), "--no-progress"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        assert!(std::time::Instant::now() < deadline, "corpus stats hangs on symlink loops or a FIFO");
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    let t = text(&o);
    assert_eq!(code(&o), 1, "{t}");
    assert!(t.contains("dangling.obj") && t.contains("pipe.obj") && t.contains("not a regular file"), "{t}");
    assert!(t.contains("leaves the corpus root"), "{t}");
    assert!(!t.contains("passwd"), "files under /etc were pulled in: {t}");
}
