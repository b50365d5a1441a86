//! A history of run records across revisions (asv / Bencher style): `meshbench history add RUN
//! --history DIR` copies a complete run folder into `DIR/<suite>/<date>_<revision>/` with an
//! `entry.json` beside its record; [`list`] gives the entries of one history, oldest first, for
//! `meshbench dashboard --history DIR`, which draws every figure as a series across them.
//!
//! Entries are keyed by UTC date and revision, so the same revision added twice keeps both (a
//! re-run on another machine, a flaky figure) and they sort by date. A history is plain files: a
//! project keeps it in a CI artifact or on a branch of its own (README, "A CI dashboard with
//! history").

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::record::{Record, RecordError};

/// `entry.json`: where an entry came from and when it was added.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EntryInfo {
    /// `meshbench-history/1`.
    pub format: String,
    pub suite: String,
    /// The record's `git_revision`.
    pub revision: String,
    /// UTC, RFC 3339 (`2026-12-15T05:07:17Z`): the order of the history.
    pub date: String,
    /// The run folder as given to `history add`.
    pub source: String,
}

/// The format tag of `entry.json`.
pub const HISTORY_FORMAT: &str = "meshbench-history/1";

/// One entry of a history: its folder (a run folder: record.json, rows, …) and its info.
#[derive(Clone, Debug)]
pub struct Entry {
    pub dir: PathBuf,
    pub info: EntryInfo,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RecordError + '_ {
    move |source| RecordError::Io { path: path.to_path_buf(), source }
}

/// A name safe as one path component: letters, digits, `-`, `_`, `.`; anything else becomes `_`.
fn component(s: &str) -> String {
    let c: String = s.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    if c.is_empty() || c.chars().all(|c| c == '.') {
        "_".into()
    } else {
        c
    }
}

/// The current UTC time as RFC 3339 with seconds.
pub fn now_utc() -> String {
    chrono::DateTime::<chrono::Utc>::from(std::time::SystemTime::now()).format("%Y-%m-%dT%H:%M:%SZ").to_string()
}

/// Parses an RFC 3339 date (as `--date` takes it) into its UTC form; the error says why.
pub fn parse_date(s: &str) -> Result<String, String> {
    chrono::DateTime::parse_from_rfc3339(s)
        .map(|d| d.with_timezone(&chrono::Utc).format("%Y-%m-%dT%H:%M:%SZ").to_string())
        .map_err(|e| format!("--date {s:?}: not an RFC 3339 date such as 2026-12-15T05:07:17Z ({e})"))
}

/// Copies the regular files and folders of `from` into `to` (symlinks are not followed: a run
/// folder written by meshbench has none).
fn copy_tree(from: &Path, to: &Path) -> Result<(), RecordError> {
    std::fs::create_dir_all(to).map_err(io(to))?;
    let mut entries: Vec<_> = std::fs::read_dir(from).map_err(io(from))?.collect::<Result<_, _>>().map_err(io(from))?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let kind = e.file_type().map_err(io(&e.path()))?;
        let target = to.join(e.file_name());
        if kind.is_dir() {
            copy_tree(&e.path(), &target)?;
        } else if kind.is_file() {
            std::fs::copy(e.path(), &target).map_err(io(&e.path()))?;
        }
    }
    Ok(())
}

/// Adds the run folder `run` to the history `history` (created if missing) under `date` (UTC,
/// RFC 3339); returns the new entry. The record is read and checked against its rows first, so a
/// folder without a valid, complete record is refused; the copy goes to a temporary folder renamed into place, so an interrupted
/// `add` leaves no half entry.
pub fn add(run: &Path, history: &Path, date: &str) -> Result<Entry, RecordError> {
    let record = Record::read_verified(run)?;
    let suite_dir = history.join(component(&record.suite.name));
    std::fs::create_dir_all(&suite_dir).map_err(io(&suite_dir))?;
    let rev: String = record.git_revision.chars().take(12).collect();
    let stamp = date.replace([':', '-'], "");
    let base = format!("{}_{}", component(&stamp), component(&rev));
    let mut name = base.clone();
    let mut k = 1;
    while suite_dir.join(&name).exists() {
        k += 1;
        name = format!("{base}_{k}");
    }
    let tmp = suite_dir.join(format!(".{name}.partial"));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
    }
    copy_tree(run, &tmp)?;
    let info = EntryInfo {
        format: HISTORY_FORMAT.into(),
        suite: record.suite.name.clone(),
        revision: record.git_revision.clone(),
        date: date.to_string(),
        source: run.display().to_string(),
    };
    let entry_json = tmp.join("entry.json");
    std::fs::write(&entry_json, serde_json::to_string_pretty(&info).expect("entry serialises") + "\n").map_err(io(&entry_json))?;
    let dir = suite_dir.join(&name);
    std::fs::rename(&tmp, &dir).map_err(io(&dir))?;
    Ok(Entry { dir, info })
}

/// Every entry of the history `history`, grouped by suite (suites by name), each suite's
/// entries oldest first (ties by folder name, which carries the revision and a counter).
/// Folders without `entry.json` (a partial copy) are left out.
pub fn list(history: &Path) -> Result<Vec<Entry>, RecordError> {
    if !history.is_dir() {
        return Err(RecordError::Invalid { path: history.to_path_buf(), message: "not a history folder (meshbench history add RUN --history DIR makes one)".into() });
    }
    let mut suites: Vec<PathBuf> = std::fs::read_dir(history)
        .map_err(io(history))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .collect();
    suites.sort();
    let mut out = Vec::new();
    for suite in suites {
        let mut entries = Vec::new();
        for e in std::fs::read_dir(&suite).map_err(io(&suite))?.filter_map(|e| e.ok()) {
            let dir = e.path();
            let file = dir.join("entry.json");
            if !file.is_file() {
                continue;
            }
            let text = std::fs::read_to_string(&file).map_err(io(&file))?;
            let info: EntryInfo = serde_json::from_str(&text).map_err(|e| RecordError::Invalid { path: file.clone(), message: e.to_string() })?;
            entries.push(Entry { dir, info });
        }
        entries.sort_by(|a, b| a.info.date.cmp(&b.info.date).then_with(|| a.dir.cmp(&b.dir)));
        out.extend(entries);
    }
    if out.is_empty() {
        return Err(RecordError::Invalid { path: history.to_path_buf(), message: "the history has no entries".into() });
    }
    Ok(out)
}

/// `to` relative to the folder `from` (both made absolute first), for links in a page written to
/// `from`; falls back to the absolute path when the two share no root.
pub fn relative_link(from: &Path, to: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| std::env::current_dir().map(|d| d.join(p)).unwrap_or_else(|_| p.to_path_buf()));
    let (from, to) = (abs(from), abs(to));
    let f: Vec<_> = from.components().collect();
    let t: Vec<_> = to.components().collect();
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return to.display().to_string();
    }
    let mut parts: Vec<String> = std::iter::repeat_n("..".to_string(), f.len() - common).collect();
    parts.extend(t[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    parts.join("/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_are_path_safe() {
        assert_eq!(component("ci"), "ci");
        assert_eq!(component("../x y"), ".._x_y");
        assert_eq!(component(".."), "_");
        assert_eq!(component(""), "_");
    }

    #[test]
    fn dates_parse_to_utc() {
        assert_eq!(parse_date("2026-12-15T06:07:17+01:00").unwrap(), "2026-12-15T05:07:17Z");
        assert!(parse_date("yesterday").unwrap_err().contains("RFC 3339"));
        assert!(now_utc().ends_with('Z'));
    }

    #[test]
    fn relative_links_walk_up_and_down() {
        let tmp = tempfile::tempdir().unwrap();
        let a = tmp.path().join("out");
        let b = tmp.path().join("hist/ci/e1/record.json");
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(b.parent().unwrap()).unwrap();
        std::fs::write(&b, "{}").unwrap();
        assert_eq!(relative_link(&a, &b), "../hist/ci/e1/record.json");
    }
}
