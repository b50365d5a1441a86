//! Listing the files of a `dir` corpus: a walk below the root that follows symlinks with loop
//! detection, lists each canonical file once, keeps special files (FIFOs, sockets, devices,
//! dangling symlinks) so that loading reports them as errors, and does not follow a symlink that
//! leaves the root unless asked to (such a link becomes a refused item instead).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use walkdir::WalkDir;

/// One listed entry: its name (relative path with `/`), its path, and why it is refused, if it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Listed {
    pub name: String,
    pub path: PathBuf,
    pub refused: Option<String>,
}

fn rel_name(root: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(root).unwrap_or(path);
    rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// Every non-directory entry below `root` whose relative path matches `pattern`, sorted by name,
/// each canonical file once (the first name in sorted order wins). Symlink loops (`self -> .`)
/// are skipped, a symlink leaving `root` is listed as refused and not followed unless
/// `follow_outside`. Errors: the root cannot be read, or an entry cannot be listed.
pub fn list_dir(root: &Path, pattern: &glob::Pattern, follow_outside: bool) -> Result<Vec<Listed>, String> {
    let canon_root = std::fs::canonicalize(root).map_err(|e| format!("{}: {e}", root.display()))?;
    let opts = glob::MatchOptions { require_literal_separator: true, ..glob::MatchOptions::new() };
    let matches = |name: &str| pattern.matches_with(name, opts);
    let mut out: Vec<(Listed, Option<PathBuf>)> = Vec::new();
    let mut it = WalkDir::new(root).follow_links(true).sort_by_file_name().into_iter();
    while let Some(entry) = it.next() {
        let entry = match entry {
            Ok(e) => e,
            // A directory symlink back to one of its ancestors: that directory is being walked.
            Err(e) if e.loop_ancestor().is_some() => continue,
            Err(e) => {
                // A dangling symlink: listed, so that loading names it.
                if let Some(path) = e.path().filter(|p| p.symlink_metadata().is_ok_and(|m| m.file_type().is_symlink())) {
                    let name = rel_name(root, path);
                    if matches(&name) {
                        out.push((Listed { name, path: path.to_path_buf(), refused: None }, None));
                    }
                    continue;
                }
                return Err(format!("cannot list {}: {e}", e.path().unwrap_or(root).display()));
            }
        };
        if entry.depth() == 0 {
            continue;
        }
        let path = entry.path();
        let name = rel_name(root, path);
        let canon = std::fs::canonicalize(path).ok();
        if entry.path_is_symlink() && !follow_outside && canon.as_ref().is_some_and(|c| !c.starts_with(&canon_root)) {
            let is_dir = entry.file_type().is_dir();
            if is_dir {
                it.skip_current_dir();
            }
            if is_dir || matches(&name) {
                let target = canon.as_ref().map(|c| c.display().to_string()).unwrap_or_default();
                let reason = format!(
                    "symlink to {target} leaves the corpus root; not followed (set `follow_symlinks_outside = true` in the corpus spec to follow it)"
                );
                out.push((Listed { name, path: path.to_path_buf(), refused: Some(reason) }, None));
            }
            continue;
        }
        if entry.file_type().is_dir() || !matches(&name) {
            continue;
        }
        out.push((Listed { name, path: path.to_path_buf(), refused: None }, canon));
    }
    out.sort_by(|a, b| a.0.name.cmp(&b.0.name));
    let mut seen: HashSet<PathBuf> = HashSet::new();
    Ok(out.into_iter().filter(|(_, canon)| canon.as_ref().is_none_or(|c| seen.insert(c.clone()))).map(|(l, _)| l).collect())
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    fn names(root: &Path, follow: bool) -> Vec<(String, bool)> {
        let pat = glob::Pattern::new("**/*").unwrap();
        list_dir(root, &pat, follow).unwrap().into_iter().map(|l| (l.name, l.refused.is_some())).collect()
    }

    #[test]
    fn loops_terminate_and_each_file_is_listed_once() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().join("c");
        std::fs::create_dir_all(root.join("sub")).unwrap();
        std::fs::write(root.join("a.obj"), "v 0 0 0\n").unwrap();
        std::fs::write(root.join("sub/b.obj"), "v 0 0 0\n").unwrap();
        symlink(".", root.join("self")).unwrap();
        symlink(".", root.join("again")).unwrap();
        symlink("..", root.join("sub/up")).unwrap();
        symlink("sub", root.join("alias")).unwrap();
        symlink("a.obj", root.join("z_link.obj")).unwrap();
        let got = names(&root, false);
        assert_eq!(got, [("a.obj".to_string(), false), ("alias/b.obj".to_string(), false)], "{got:?}");
    }

    #[test]
    fn outside_links_are_refused_unless_asked_and_special_files_are_listed() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().join("c");
        let outside = tmp.path().join("outside");
        std::fs::create_dir_all(&root).unwrap();
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::write(outside.join("x.obj"), "v 0 0 0\n").unwrap();
        symlink(&outside, root.join("ext")).unwrap();
        symlink(outside.join("x.obj"), root.join("one.obj")).unwrap();
        symlink(root.join("missing.obj"), root.join("dangling.obj")).unwrap();
        assert!(std::process::Command::new("mkfifo").arg(root.join("pipe.obj")).status().unwrap().success());
        let got = names(&root, false);
        assert_eq!(
            got,
            [("dangling.obj".to_string(), false), ("ext".to_string(), true), ("one.obj".to_string(), true), ("pipe.obj".to_string(), false)],
            "{got:?}"
        );
        let got = names(&root, true);
        assert_eq!(got.iter().map(|g| g.0.as_str()).collect::<Vec<_>>(), ["dangling.obj", "ext/x.obj", "pipe.obj"], "{got:?}");
    }
}
