//! What a report says about where it came from: the command line that made it and where its
//! corpus was read from. One implementation for every report, so that no report depends on
//! options that cannot change a figure (`--threads`, `--no-progress`).

use crate::spec::{CorpusSpec, SpecSource};

/// What a report header names: the corpus, where it was read from, and the command.
pub struct Provenance<'a> {
    /// Corpus name and where it was read from.
    pub corpus: &'a str,
    pub corpus_source: &'a str,
    /// The command line that made the report (see [`command_line`]).
    pub command: &'a str,
}

/// How a report names where a corpus came from.
pub fn corpus_source(spec: &CorpusSpec) -> String {
    match (&spec.source, &spec.origin) {
        (_, Some(file)) => format!("spec {}", file.display()),
        (SpecSource::Builtin, None) => "builtin procedural corpus".into(),
        (SpecSource::Dir { root, .. }, None) => format!("directory {}", root.display()),
        (SpecSource::Manifest { manifest, .. }, None) => format!("manifest {}", manifest.display()),
        (SpecSource::Listed(items), None) => format!("{} files named by the command", items.len()),
    }
}

/// This process's command line as `meshbench …` (see [`report_command`]).
pub fn command_line() -> String {
    report_command(std::env::args().skip(1))
}

/// `meshbench` followed by `args`, without `--threads N` / `--threads=N` / `--no-progress` (they
/// cannot change any output, so two runs differing only in them write identical reports);
/// arguments with characters a shell would interpret are single-quoted.
pub fn report_command(args: impl Iterator<Item = String>) -> String {
    let mut out = vec!["meshbench".to_string()];
    let mut args = args;
    while let Some(a) = args.next() {
        if a == "--threads" {
            args.next();
            continue;
        }
        if a.starts_with("--threads=") || a == "--no-progress" {
            continue;
        }
        let plain = !a.is_empty() && a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
        out.push(if plain { a } else { format!("'{}'", a.replace('\'', "'\\''")) });
    }
    out.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_command_drops_thread_and_progress_options() {
        let a = |v: &[&str]| report_command(v.iter().map(|s| s.to_string()));
        assert_eq!(a(&["--threads", "3", "eval", "--gt", "x", "--no-progress"]), "meshbench eval --gt x");
        assert_eq!(a(&["eval", "--threads=8", "--gt", "x"]), "meshbench eval --gt x");
        assert_eq!(a(&["eval", "--gt", "x"]), a(&["--threads", "1", "eval", "--gt", "x"]));
        assert_eq!(a(&["eval", "--gt", "a b"]), "meshbench eval --gt 'a b'");
    }
}
