//! Every committed report under `reports/` that meshbench makes is current: the test runs the
//! command named in the report's header in a scratch folder laid out like the repository and
//! compares every file byte for byte with the committed one.
//!
//! Not regenerated here: timings (`reports/bench/`, `python-bench.md`, which no two runs share), the baseline (`reports/baselines/ci`, which the CI gate compares
//! against rather than reproduces), and the cross-check (`reports/crosscheck`, made by
//! `python-checks/crosscheck.py` with PyMeshLab over the shared corpus; python-checks' own tests
//! check the same agreements on samples).

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn files(dir: &Path, base: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, base, out);
        } else {
            out.push(p.strip_prefix(base).unwrap().to_path_buf());
        }
    }
}

/// Runs `meshbench args` in a scratch folder (with `datasets-spec` linked in, so spec paths
/// resolve as from the repository root), saving stdout to `stdout_file` when given; then compares
/// the scratch `report` folder with the committed one, ignoring `skip`.
fn regenerate(report: &str, args: &[&str], stdout_file: Option<&str>, skip: &[&str]) {
    let scratch = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(repo().join("datasets-spec"), scratch.path().join("datasets-spec")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_meshbench")).args(args).current_dir(scratch.path()).output().unwrap();
    assert!(out.status.success(), "meshbench {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr));
    let made = scratch.path().join(report);
    if let Some(name) = stdout_file {
        std::fs::write(made.join(name), &out.stdout).unwrap();
    }
    let committed = repo().join(report);
    let (mut want, mut got) = (Vec::new(), Vec::new());
    files(&committed, &committed, &mut want);
    files(&made, &made, &mut got);
    let keep = |v: &mut Vec<PathBuf>| v.retain(|p| !skip.iter().any(|s| p == Path::new(s)));
    keep(&mut want);
    keep(&mut got);
    let mut problems = Vec::new();
    for p in want.iter().filter(|p| !got.contains(p)) {
        problems.push(format!("{}: committed but no longer made", p.display()));
    }
    for p in got.iter().filter(|p| !want.contains(p)) {
        problems.push(format!("{}: made but not committed", p.display()));
    }
    for p in want.iter().filter(|p| got.contains(p)) {
        if std::fs::read(committed.join(p)).unwrap() != std::fs::read(made.join(p)).unwrap() {
            problems.push(format!("{}: differs", p.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "{report} is stale; regenerate it from the repository root with `meshbench {}`{}:\n  {}",
        args.join(" "),
        stdout_file.map(|f| format!(" > {report}/{f}")).unwrap_or_default(),
        problems.join("\n  ")
    );
}

#[test]
fn reports_table1_is_current() {
    regenerate("reports/table1", &["table1", "--json", "reports/table1/table1.json"], Some("stdout.txt"), &[]);
}

#[test]
fn reports_eval_builtin_is_current() {
    regenerate("reports/eval-builtin", &["eval"], None, &[]);
}

#[test]
fn reports_eval_protocols_is_current() {
    regenerate("reports/eval-protocols", &["eval", "--protocol", "all", "--out", "reports/eval-protocols"], Some("stdout.txt"), &[]);
}

#[test]
fn reports_table1_shared_is_current() {
    let Some(_) = test_support::shared("corpus/manifest.csv") else { return };
    regenerate(
        "reports/table1-shared",
        &["table1", "--corpus", "datasets-spec/corpora/shared-cc0.toml", "--out", "reports/table1-shared", "--json", "reports/table1-shared/table1.json"],
        Some("stdout.txt"),
        &[],
    );
}
