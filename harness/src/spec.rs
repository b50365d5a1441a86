//! Corpus specs: a small TOML file naming a set of meshes (format reference in
//! `datasets-spec/README.md`), and [`resolve`], which turns one into the list of corpus items.
//!
//! ```toml
//! name = "shared-cc0"                       # optional; default: the file stem
//! description = "1,500 CC0 artist meshes"   # optional
//! kind = "manifest"                         # "dir" | "manifest" | "builtin"
//! manifest = "../../../shared/corpus/manifest.csv"
//! files_dir = "obj"                         # optional; relative to the manifest's folder
//! subset_column = "paperlike_subset"        # optional; keep rows whose value is 1 / true
//! missing_hint = "..."                      # optional; appended to missing-file errors
//!
//! [filter]                                  # optional
//! min_faces = 100
//! max_faces = 10000
//!
//! [preprocess]                              # optional
//! protocol = "reference"                    # "reference" | "common"
//! longest_side = 1.9                        # normalisation target of the evaluation protocol
//! ```
//!
//! Relative paths are relative to the spec file's folder; a leading `~/` means `$HOME`.

use std::collections::HashSet;
use std::fmt;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Deserialize;

use crate::corpus::{builtin_corpus, CorpusItem, ItemSource};

/// How many missing files an error message lists before summarising the rest.
pub const MISSING_FILES_LISTED: usize = 20;

/// A parsed corpus spec; paths in it are already resolved against the spec file's folder.
#[derive(Clone, Debug, PartialEq)]
pub struct CorpusSpec {
    pub name: String,
    pub description: Option<String>,
    pub source: SpecSource,
    pub filter: Filter,
    pub preprocess: Preprocess,
    /// Extra help appended to "missing files" / "nothing matched" errors (e.g. how to download).
    pub missing_hint: Option<String>,
    /// The spec file this came from (`None` for specs built in code).
    pub origin: Option<PathBuf>,
}

/// Where the meshes of a corpus come from.
#[derive(Clone, Debug, PartialEq)]
pub enum SpecSource {
    /// Every file under `root` matching `glob` (a glob crate pattern relative to `root`).
    /// Symlinks are followed with loop detection; one leaving `root` only with `follow_outside`
    /// (spec key `follow_symlinks_outside`, off by default; see [`crate::walk`]).
    Dir { root: PathBuf, glob: String, follow_outside: bool },
    /// The rows of a CSV manifest with a `file` column; files live in `files_dir`.
    Manifest { manifest: PathBuf, files_dir: PathBuf, subset_column: Option<String> },
    /// The procedural corpus of `mesh::builtin`.
    Builtin,
    /// Items a command names itself: the ground truths of an `eval` pairing (a pair list, a
    /// single file, the paired part of a folder), so that its run has a corpus like any suite's.
    Listed(Vec<CorpusItem>),
}

/// Item filters; `None` = no bound.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Filter {
    pub min_faces: Option<usize>,
    pub max_faces: Option<usize>,
}

impl Filter {
    pub fn is_empty(&self) -> bool {
        self.min_faces.is_none() && self.max_faces.is_none()
    }
    /// Whether a mesh with `faces` faces passes.
    pub fn accepts(&self, faces: usize) -> bool {
        self.min_faces.is_none_or(|m| faces >= m) && self.max_faces.is_none_or(|m| faces <= m)
    }
}

/// Which preprocessing protocol commands that encode meshes apply.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// Each tokenizer's own reference preprocessing (`Tokenizer::prepare_reference`).
    #[default]
    Reference,
    /// The shared `common` protocol (`mesh::prep::common_protocol`).
    Common,
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Protocol::Reference => "reference",
            Protocol::Common => "common",
        })
    }
}

/// The `[preprocess]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preprocess {
    pub protocol: Protocol,
    /// Longest AABB side after the evaluation normalisation (metrics.md §1.3); 1.9 = `[-0.95, 0.95]`.
    pub longest_side: f64,
}

/// Default normalisation target: `[-0.95, 0.95]`, as in EdgeRunner and Nautilus.
pub const DEFAULT_LONGEST_SIDE: f64 = 1.9;

impl Default for Preprocess {
    fn default() -> Self {
        Preprocess { protocol: Protocol::Reference, longest_side: DEFAULT_LONGEST_SIDE }
    }
}

/// Why a spec could not be read or resolved. Every message names the spec (or path) at fault.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{path}: cannot read corpus spec: {message}")]
    // The reason is kept as text, not as an error source: `{:#}` chains would print it twice.
    Read { path: PathBuf, message: String },
    #[error("{origin}: invalid corpus spec: {message}")]
    Invalid { origin: String, message: String },
    #[error("{path}: {message}")]
    Manifest { path: PathBuf, message: String },
    #[error("{}", missing_message(.origin, .missing, .total, .hint))]
    MissingFiles { origin: String, missing: Vec<PathBuf>, total: usize, hint: Option<String> },
    #[error("{origin}: {message}{}", hint_suffix(.hint))]
    Empty { origin: String, message: String, hint: Option<String> },
    #[error("{arg}: not a corpus spec (.toml), a directory, or `builtin`")]
    UnknownArgument { arg: String },
}

fn hint_suffix(hint: &Option<String>) -> String {
    hint.as_ref().map(|h| format!("\n  hint: {h}")).unwrap_or_default()
}

fn missing_message(origin: &str, missing: &[PathBuf], total: &usize, hint: &Option<String>) -> String {
    let mut s = format!("{origin}: {} of the {total} files named by the corpus are missing:", missing.len());
    for p in missing.iter().take(MISSING_FILES_LISTED) {
        s.push_str(&format!("\n  {}", p.display()));
    }
    if missing.len() > MISSING_FILES_LISTED {
        s.push_str(&format!("\n  ... and {} more", missing.len() - MISSING_FILES_LISTED));
    }
    s.push_str(&hint_suffix(hint));
    s
}

/// The TOML layout, before validation against `kind`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: Option<String>,
    description: Option<String>,
    kind: String,
    path: Option<String>,
    glob: Option<String>,
    follow_symlinks_outside: Option<bool>,
    manifest: Option<String>,
    files_dir: Option<String>,
    subset_column: Option<String>,
    missing_hint: Option<String>,
    #[serde(default)]
    filter: RawFilter,
    #[serde(default)]
    preprocess: RawPreprocess,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFilter {
    min_faces: Option<usize>,
    max_faces: Option<usize>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPreprocess {
    protocol: Option<Protocol>,
    longest_side: Option<f64>,
}

/// Default glob of a `dir` corpus: every file below the root.
pub const DEFAULT_GLOB: &str = "**/*";

impl CorpusSpec {
    /// The builtin procedural corpus, what every corpus command uses when none is given.
    /// A corpus of items a command names itself ([`SpecSource::Listed`]).
    pub fn listed(name: &str, items: Vec<CorpusItem>) -> CorpusSpec {
        CorpusSpec {
            name: name.to_string(),
            description: None,
            source: SpecSource::Listed(items),
            filter: Filter::default(),
            preprocess: Preprocess::default(),
            missing_hint: None,
            origin: None,
        }
    }

    pub fn builtin() -> CorpusSpec {
        CorpusSpec {
            name: "builtin".into(),
            description: Some("procedural meshes generated by mesh::builtin".into()),
            source: SpecSource::Builtin,
            filter: Filter::default(),
            preprocess: Preprocess::default(),
            missing_hint: None,
            origin: None,
        }
    }

    /// Every file below `root` (glob [`DEFAULT_GLOB`]); non-mesh files become error items.
    pub fn dir(root: &Path) -> CorpusSpec {
        CorpusSpec {
            name: root.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| root.display().to_string()),
            description: None,
            source: SpecSource::Dir { root: root.to_path_buf(), glob: DEFAULT_GLOB.into(), follow_outside: false },
            filter: Filter::default(),
            preprocess: Preprocess::default(),
            missing_hint: None,
            origin: None,
        }
    }

    /// The corpus of a folder holding `manifest.csv` and the meshes under `obj/`.
    pub fn manifest_dir(root: &Path) -> CorpusSpec {
        CorpusSpec {
            source: SpecSource::Manifest {
                manifest: root.join("manifest.csv"),
                files_dir: root.join("obj"),
                subset_column: None,
            },
            ..CorpusSpec::dir(root)
        }
    }

    /// Reads and validates a spec file.
    pub fn from_file(path: &Path) -> Result<CorpusSpec, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError::Read { path: path.to_path_buf(), message: e.to_string() })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let base = if base.as_os_str().is_empty() { Path::new(".") } else { base };
        let default_name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let mut spec = CorpusSpec::parse(&text, base, &path.display().to_string(), &default_name)?;
        spec.origin = Some(path.to_path_buf());
        Ok(spec)
    }

    /// Parses spec text; relative paths are joined to `base_dir`, `origin` names the spec in errors
    /// and `default_name` is used when the spec has no `name`.
    pub fn parse(text: &str, base_dir: &Path, origin: &str, default_name: &str) -> Result<CorpusSpec, SpecError> {
        let invalid = |message: String| SpecError::Invalid { origin: origin.to_string(), message };
        let raw: RawSpec = toml::from_str(text).map_err(|e| invalid(e.to_string().trim_end().to_string()))?;
        let allowed: &[&str] = match raw.kind.as_str() {
            "dir" => &["path", "glob", "follow_symlinks_outside"],
            "manifest" => &["manifest", "files_dir", "subset_column"],
            "builtin" => &[],
            other => return Err(invalid(format!("kind = {other:?}: expected \"dir\", \"manifest\" or \"builtin\""))),
        };
        let present = [
            ("path", raw.path.is_some()),
            ("glob", raw.glob.is_some()),
            ("follow_symlinks_outside", raw.follow_symlinks_outside.is_some()),
            ("manifest", raw.manifest.is_some()),
            ("files_dir", raw.files_dir.is_some()),
            ("subset_column", raw.subset_column.is_some()),
        ];
        for (key, is_set) in present {
            if is_set && !allowed.contains(&key) {
                return Err(invalid(format!("key `{key}` does not apply to kind = {:?}", raw.kind)));
            }
        }
        let source = match raw.kind.as_str() {
            "dir" => {
                let path = raw.path.ok_or_else(|| invalid("kind = \"dir\" needs `path`".into()))?;
                let glob = raw.glob.unwrap_or_else(|| DEFAULT_GLOB.into());
                glob::Pattern::new(&glob).map_err(|e| invalid(format!("glob {glob:?}: {e}")))?;
                SpecSource::Dir { root: resolve_path(base_dir, &path), glob, follow_outside: raw.follow_symlinks_outside.unwrap_or(false) }
            }
            "manifest" => {
                let manifest = raw.manifest.ok_or_else(|| invalid("kind = \"manifest\" needs `manifest`".into()))?;
                let manifest = resolve_path(base_dir, &manifest);
                let folder = manifest.parent().map(Path::to_path_buf).unwrap_or_default();
                let files_dir = folder.join(raw.files_dir.as_deref().unwrap_or("obj"));
                SpecSource::Manifest { manifest, files_dir, subset_column: raw.subset_column }
            }
            _ => SpecSource::Builtin,
        };
        let filter = Filter { min_faces: raw.filter.min_faces, max_faces: raw.filter.max_faces };
        if let (Some(lo), Some(hi)) = (filter.min_faces, filter.max_faces) {
            if lo > hi {
                return Err(invalid(format!("[filter] min_faces = {lo} is larger than max_faces = {hi}")));
            }
        }
        let longest_side = raw.preprocess.longest_side.unwrap_or(DEFAULT_LONGEST_SIDE);
        if !(longest_side.is_finite() && longest_side > 0.0) {
            return Err(invalid(format!("[preprocess] longest_side = {longest_side}: must be a positive number")));
        }
        let preprocess = Preprocess { protocol: raw.preprocess.protocol.unwrap_or_default(), longest_side };
        Ok(CorpusSpec {
            name: raw.name.unwrap_or_else(|| default_name.to_string()),
            description: raw.description,
            source,
            filter,
            preprocess,
            missing_hint: raw.missing_hint,
            origin: None,
        })
    }

    /// Interprets a command's corpus argument: absent or `builtin` → builtin corpus; a directory →
    /// [`CorpusSpec::dir`]; otherwise a spec file.
    pub fn from_cli_arg(arg: Option<&str>) -> Result<CorpusSpec, SpecError> {
        let Some(arg) = arg else { return Ok(CorpusSpec::builtin()) };
        if arg == "builtin" {
            return Ok(CorpusSpec::builtin());
        }
        let path = Path::new(arg);
        if path.is_dir() && path.join("manifest.csv").is_file() && path.join("obj").is_dir() {
            // A corpus folder laid out like ../shared/corpus: the manifest names the meshes, so its
            // README, licenses and the CSV itself are not mistaken for (broken) mesh inputs.
            Ok(CorpusSpec::manifest_dir(path))
        } else if path.is_dir() {
            Ok(CorpusSpec::dir(path))
        } else if path.is_file() {
            CorpusSpec::from_file(path)
        } else {
            Err(SpecError::UnknownArgument { arg: arg.to_string() })
        }
    }

    /// How errors name this spec: its file, or its name for specs built in code.
    pub fn origin_display(&self) -> String {
        match &self.origin {
            Some(p) => p.display().to_string(),
            None => format!("corpus {:?}", self.name),
        }
    }
}

fn resolve_path(base: &Path, p: &str) -> PathBuf {
    if let Some(rest) = p.strip_prefix("~/") {
        if let Some(home) = std::env::var_os("HOME") {
            return PathBuf::from(home).join(rest);
        }
    }
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Lists the items of a corpus, in a deterministic order (dir: sorted by name; manifest: row
/// order; builtin: generation order), with filters applied.
///
/// Contract: fails if the corpus names files that do not exist (listing the first
/// [`MISSING_FILES_LISTED`] and counting the rest) or if nothing is selected. `min_faces` /
/// `max_faces` use the manifest's `faces` column or the builtin mesh; for a `dir` corpus they
/// require loading every file (done in parallel), and files that fail to load are **kept** so that
/// the batch reports their error instead of silently dropping them.
pub fn resolve(spec: &CorpusSpec) -> Result<Vec<CorpusItem>, SpecError> {
    let origin = spec.origin_display();
    // (items before the face filter, items after it)
    let (before, items) = match &spec.source {
        SpecSource::Builtin => {
            let all: Vec<CorpusItem> = builtin_corpus()
                .iter()
                .enumerate()
                .map(|(i, b)| CorpusItem {
                    name: b.name.clone(),
                    source: ItemSource::Builtin(i),
                    faces_hint: Some(b.mesh.faces.len()),
                })
                .collect();
            (all.len(), apply_filter(all, &spec.filter))
        }
        SpecSource::Dir { root, glob, follow_outside } => {
            let all = resolve_dir(root, glob, *follow_outside, spec)?;
            (all.len(), apply_filter(all, &spec.filter))
        }
        SpecSource::Manifest { manifest, files_dir, subset_column } => {
            resolve_manifest(manifest, files_dir, subset_column.as_deref(), spec)?
        }
        // A command's own list may be empty (every prediction unpaired): that is its report.
        SpecSource::Listed(items) => return Ok(items.clone()),
    };
    if items.is_empty() {
        let message = if before == 0 {
            "the corpus selects no meshes".to_string()
        } else {
            format!("all {before} meshes are outside the face filter {:?}", spec.filter)
        };
        return Err(SpecError::Empty { origin, message, hint: spec.missing_hint.clone() });
    }
    Ok(items)
}

fn apply_filter(items: Vec<CorpusItem>, filter: &Filter) -> Vec<CorpusItem> {
    if filter.is_empty() {
        return items;
    }
    let faces: Vec<Option<usize>> = items
        .par_iter()
        .map(|item| {
            item.faces_hint.or_else(|| match item.load() {
                Ok(l) => Some(match &l.geometry {
                    mesh::Geometry::Mesh(m) => m.faces.len(),
                    mesh::Geometry::Points(_) => 0,
                }),
                Err(_) => None,
            })
        })
        .collect();
    items
        .into_iter()
        .zip(faces)
        .filter(|(_, f)| f.is_none_or(|f| filter.accepts(f)))
        .map(|(mut item, f)| {
            item.faces_hint = f;
            item
        })
        .collect()
}

fn resolve_dir(root: &Path, pattern: &str, follow_outside: bool, spec: &CorpusSpec) -> Result<Vec<CorpusItem>, SpecError> {
    let origin = spec.origin_display();
    if !root.is_dir() {
        return Err(SpecError::Empty {
            origin,
            message: format!("corpus directory {} does not exist", root.display()),
            hint: spec.missing_hint.clone(),
        });
    }
    let pat = glob::Pattern::new(pattern).map_err(|e| SpecError::Invalid { origin: origin.clone(), message: format!("glob {pattern:?}: {e}") })?;
    let listed = crate::walk::list_dir(root, &pat, follow_outside).map_err(|message| SpecError::Empty { origin: origin.clone(), message, hint: None })?;
    let items: Vec<CorpusItem> = listed
        .into_iter()
        .map(|l| CorpusItem {
            name: l.name,
            source: match l.refused {
                None => ItemSource::File(l.path),
                Some(reason) => ItemSource::Refused { path: l.path, reason },
            },
            faces_hint: None,
        })
        .collect();
    if items.is_empty() {
        return Err(SpecError::Empty {
            origin,
            message: format!("no file under {} matches {pattern:?}", root.display()),
            hint: spec.missing_hint.clone(),
        });
    }
    Ok(items)
}

fn resolve_manifest(
    manifest: &Path,
    files_dir: &Path,
    subset_column: Option<&str>,
    spec: &CorpusSpec,
) -> Result<(usize, Vec<CorpusItem>), SpecError> {
    let bad = |message: String| SpecError::Manifest { path: manifest.to_path_buf(), message };
    if !manifest.is_file() {
        return Err(SpecError::MissingFiles {
            origin: spec.origin_display(),
            missing: vec![manifest.to_path_buf()],
            total: 1,
            hint: spec.missing_hint.clone(),
        });
    }
    let mut reader = csv::Reader::from_path(manifest).map_err(|e| bad(e.to_string()))?;
    let headers = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let file_col = col("file").ok_or_else(|| bad("no `file` column".into()))?;
    let faces_col = col("faces");
    let subset_col = match subset_column {
        Some(name) => Some(col(name).ok_or_else(|| bad(format!("no column `{name}` (named by subset_column)")))?),
        None => None,
    };
    let mut items = Vec::new();
    let mut seen = HashSet::new();
    for (row, record) in reader.records().enumerate() {
        // Line numbers as an editor shows them: the header is line 1.
        let line = row + 2;
        let record = record.map_err(|e| bad(format!("line {line}: {e}")))?;
        if let Some(c) = subset_col {
            let v = record.get(c).unwrap_or("").trim();
            match v {
                "1" | "true" | "True" | "TRUE" => {}
                "0" | "false" | "False" | "FALSE" | "" => continue,
                other => return Err(bad(format!("line {line}: subset column value {other:?} is not 0/1/true/false"))),
            }
        }
        let file = record.get(file_col).unwrap_or("").trim().to_string();
        if file.is_empty() {
            return Err(bad(format!("line {line}: empty `file`")));
        }
        if !seen.insert(file.clone()) {
            return Err(bad(format!("line {line}: file {file:?} is listed twice")));
        }
        let faces_hint = match faces_col.and_then(|c| record.get(c)).map(str::trim) {
            None | Some("") => None,
            Some(v) => Some(v.parse::<usize>().map_err(|_| bad(format!("line {line}: faces {v:?} is not a count")))?),
        };
        items.push(CorpusItem { source: ItemSource::File(files_dir.join(&file)), name: file, faces_hint });
    }
    // Filter before checking existence so a subset can be used with a partial download.
    let before = items.len();
    let items = apply_filter(items, &spec.filter);
    let missing: Vec<PathBuf> = items
        .iter()
        .filter_map(|i| match &i.source {
            ItemSource::File(p) if !p.is_file() => Some(p.clone()),
            _ => None,
        })
        .collect();
    if !missing.is_empty() {
        return Err(SpecError::MissingFiles {
            origin: spec.origin_display(),
            missing,
            total: items.len(),
            hint: spec.missing_hint.clone(),
        });
    }
    Ok((before, items))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    fn parse(text: &str) -> Result<CorpusSpec, SpecError> {
        CorpusSpec::parse(text, Path::new("/base/specs"), "test.toml", "test")
    }

    #[test]
    fn parses_each_kind() {
        let s = parse("kind = \"builtin\"").unwrap();
        assert_eq!(s.source, SpecSource::Builtin);
        assert_eq!(s.name, "test");
        assert_eq!(s.preprocess, Preprocess::default());

        let s = parse("name = \"d\"\nkind = \"dir\"\npath = \"../meshes\"\nglob = \"*.glb\"").unwrap();
        assert_eq!(s.name, "d");
        assert_eq!(s.source, SpecSource::Dir { root: PathBuf::from("/base/specs/../meshes"), glob: "*.glb".into(), follow_outside: false });

        let s = parse(
            "kind = \"manifest\"\nmanifest = \"/data/c/manifest.csv\"\nsubset_column = \"paperlike_subset\"\n\
             [filter]\nmin_faces = 10\nmax_faces = 20\n[preprocess]\nprotocol = \"common\"\nlongest_side = 1.0\n",
        )
        .unwrap();
        assert_eq!(
            s.source,
            SpecSource::Manifest {
                manifest: "/data/c/manifest.csv".into(),
                files_dir: "/data/c/obj".into(),
                subset_column: Some("paperlike_subset".into())
            }
        );
        assert_eq!(s.filter, Filter { min_faces: Some(10), max_faces: Some(20) });
        assert_eq!(s.preprocess, Preprocess { protocol: Protocol::Common, longest_side: 1.0 });
    }

    #[test]
    fn home_expansion() {
        let home = std::env::var("HOME").unwrap();
        let s = parse("kind = \"dir\"\npath = \"~/.objaverse/x\"").unwrap();
        assert_eq!(s.source, SpecSource::Dir { root: Path::new(&home).join(".objaverse/x"), glob: DEFAULT_GLOB.into(), follow_outside: false });
    }

    #[test]
    fn rejects_bad_specs_with_a_message() {
        let cases = [
            ("kind = \"zip\"", "expected \"dir\""),
            ("kind = \"dir\"", "needs `path`"),
            ("kind = \"manifest\"", "needs `manifest`"),
            ("kind = \"builtin\"\nglob = \"*\"", "`glob` does not apply"),
            ("kind = \"dir\"\npath = \"x\"\nsubset_column = \"s\"", "`subset_column` does not apply"),
            ("kind = \"builtin\"\ncolour = 1", "unknown field `colour`"),
            ("kind = \"builtin\"\n[filter]\nmin_face = 1", "unknown field `min_face`"),
            ("kind = \"builtin\"\n[filter]\nmin_faces = 5\nmax_faces = 4", "larger than max_faces"),
            ("kind = \"builtin\"\n[preprocess]\nprotocol = \"mine\"", "unknown variant `mine`"),
            ("kind = \"builtin\"\n[preprocess]\nlongest_side = -1.0", "positive number"),
            ("kind = \"dir\"\npath = \"x\"\nglob = \"[\"", "glob"),
            ("kind = ", "test.toml"),
        ];
        for (text, expected) in cases {
            let err = parse(text).expect_err(text).to_string();
            assert!(err.contains(expected), "{text:?} gave {err:?}, expected it to mention {expected:?}");
            assert!(err.starts_with("test.toml: "), "{err}");
        }
    }

    fn write_manifest(dir: &Path, rows: &[(&str, usize, u8)], present: &[&str]) -> PathBuf {
        fs::create_dir_all(dir.join("obj")).unwrap();
        let mut text = String::from("file,faces,vertices,paperlike_subset\n");
        for (f, faces, sub) in rows {
            text.push_str(&format!("{f},{faces},3,{sub}\n"));
        }
        let path = dir.join("manifest.csv");
        fs::write(&path, text).unwrap();
        for f in present {
            fs::write(dir.join("obj").join(f), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        }
        path
    }

    fn spec_file(dir: &Path, text: &str) -> CorpusSpec {
        let path = dir.join("c.toml");
        fs::write(&path, text).unwrap();
        CorpusSpec::from_file(&path).unwrap()
    }

    #[test]
    fn manifest_subset_and_filters() {
        let tmp = tempfile::tempdir().unwrap();
        let rows = [("a.obj", 10, 1), ("b.obj", 200, 0), ("c.obj", 300, 1), ("d.obj", 5000, 1)];
        write_manifest(tmp.path(), &rows, &["a.obj", "b.obj", "c.obj", "d.obj"]);
        let all = resolve(&spec_file(tmp.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"")).unwrap();
        assert_eq!(all.iter().map(|i| i.name.as_str()).collect::<Vec<_>>(), ["a.obj", "b.obj", "c.obj", "d.obj"]);
        assert_eq!(all[0].source, ItemSource::File(tmp.path().join("obj/a.obj")));
        assert_eq!(all[1].faces_hint, Some(200));

        let sub = resolve(&spec_file(
            tmp.path(),
            "kind = \"manifest\"\nmanifest = \"manifest.csv\"\nsubset_column = \"paperlike_subset\"\n[filter]\nmin_faces = 100",
        ))
        .unwrap();
        assert_eq!(sub.iter().map(|i| i.name.as_str()).collect::<Vec<_>>(), ["c.obj", "d.obj"]);

        let err = resolve(&spec_file(tmp.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"\nsubset_column = \"nope\""))
            .unwrap_err()
            .to_string();
        assert!(err.contains("no column `nope`"), "{err}");

        let err = resolve(&spec_file(tmp.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"\n[filter]\nmin_faces = 9999"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("outside the face filter"), "{err}");
    }

    #[test]
    fn missing_files_are_all_named_up_to_twenty() {
        let tmp = tempfile::tempdir().unwrap();
        let names: Vec<String> = (0..25).map(|i| format!("m{i:02}.obj")).collect();
        let rows: Vec<(&str, usize, u8)> = names.iter().map(|n| (n.as_str(), 100, 1)).collect();
        write_manifest(tmp.path(), &rows, &["m00.obj", "m01.obj", "m02.obj"]);
        let spec = spec_file(tmp.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"\nmissing_hint = \"run fetch.sh\"");
        let err = resolve(&spec).unwrap_err();
        match &err {
            SpecError::MissingFiles { missing, total, .. } => {
                assert_eq!(missing.len(), 22);
                assert_eq!(*total, 25);
            }
            other => panic!("{other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.contains("22 of the 25 files"), "{msg}");
        assert!(msg.contains("m03.obj") && msg.contains("m22.obj"), "{msg}");
        assert!(!msg.contains("m23.obj"), "{msg}");
        assert!(msg.contains("... and 2 more"), "{msg}");
        assert!(msg.contains("hint: run fetch.sh"), "{msg}");

        // A small number of missing files: every one listed, no "more" line.
        let tmp2 = tempfile::tempdir().unwrap();
        write_manifest(tmp2.path(), &[("x.obj", 100, 1), ("y.obj", 100, 1)], &["x.obj"]);
        let msg = resolve(&spec_file(tmp2.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"")).unwrap_err().to_string();
        assert!(msg.contains("1 of the 2 files") && msg.contains("y.obj") && !msg.contains("more"), "{msg}");

        let msg = resolve(&spec_file(tmp2.path(), "kind = \"manifest\"\nmanifest = \"nothere.csv\"")).unwrap_err().to_string();
        assert!(msg.contains("nothere.csv"), "{msg}");
    }

    #[test]
    fn manifest_row_errors_name_the_line() {
        let tmp = tempfile::tempdir().unwrap();
        fs::write(tmp.path().join("manifest.csv"), "file,faces\na.obj,10\nb.obj,many\n").unwrap();
        let msg = resolve(&spec_file(tmp.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"")).unwrap_err().to_string();
        assert!(msg.contains("line 3") && msg.contains("many"), "{msg}");
        fs::write(tmp.path().join("manifest.csv"), "file,faces\na.obj,10\na.obj,10\n").unwrap();
        let msg = resolve(&spec_file(tmp.path(), "kind = \"manifest\"\nmanifest = \"manifest.csv\"")).unwrap_err().to_string();
        assert!(msg.contains("listed twice"), "{msg}");
    }

    #[test]
    fn dir_glob_is_sorted_relative_and_files_only() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().join("meshes");
        fs::create_dir_all(root.join("sub/deeper")).unwrap();
        for f in ["b.glb", "a.glb", "sub/c.glb", "sub/deeper/d.glb", "notes.txt"] {
            fs::write(root.join(f), "x").unwrap();
        }
        let spec = spec_file(tmp.path(), "kind = \"dir\"\npath = \"meshes\"\nglob = \"**/*.glb\"");
        let items = resolve(&spec).unwrap();
        let names: Vec<_> = items.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["a.glb", "b.glb", "sub/c.glb", "sub/deeper/d.glb"]);
        let all = resolve(&CorpusSpec::dir(&root)).unwrap();
        assert_eq!(all.len(), 5);

        let msg = resolve(&spec_file(tmp.path(), "kind = \"dir\"\npath = \"meshes\"\nglob = \"*.ply\"")).unwrap_err().to_string();
        assert!(msg.contains("no file under") && msg.contains("*.ply"), "{msg}");
        let msg = resolve(&spec_file(tmp.path(), "kind = \"dir\"\npath = \"gone\"\nmissing_hint = \"download it\""))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("does not exist") && msg.contains("download it"), "{msg}");
    }

    #[test]
    fn dir_face_filter_keeps_broken_files() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().join("m");
        fs::create_dir_all(&root).unwrap();
        fs::write(root.join("one.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        fs::write(root.join("two.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n").unwrap();
        fs::write(root.join("broken.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
        let spec = spec_file(tmp.path(), "kind = \"dir\"\npath = \"m\"\nglob = \"*.obj\"\n[filter]\nmin_faces = 2");
        let names: Vec<_> = resolve(&spec).unwrap().into_iter().map(|i| i.name).collect();
        assert_eq!(names, ["broken.obj", "two.obj"]);
    }

    #[test]
    fn cli_argument_forms() {
        assert_eq!(CorpusSpec::from_cli_arg(None).unwrap().source, SpecSource::Builtin);
        assert_eq!(CorpusSpec::from_cli_arg(Some("builtin")).unwrap().source, SpecSource::Builtin);
        let tmp = tempfile::tempdir().unwrap();
        let d = CorpusSpec::from_cli_arg(Some(tmp.path().to_str().unwrap())).unwrap();
        assert!(matches!(d.source, SpecSource::Dir { .. }));
        let msg = CorpusSpec::from_cli_arg(Some("/no/such/thing")).unwrap_err().to_string();
        assert!(msg.contains("/no/such/thing"), "{msg}");
    }

    /// The specs shipped in datasets-spec/ parse; the shared ones resolve to the documented sizes
    /// when ../shared is present.
    #[test]
    fn shipped_specs() {
        let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../datasets-spec/corpora"));
        for f in ["builtin.toml", "shared-cc0.toml", "shared-cc0-paperlike.toml", "objaverse.toml"] {
            CorpusSpec::from_file(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        }
        let shared = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/corpus/manifest.csv"));
        if !shared.exists() {
            test_support::skip(test_support::REQUIRE_SHARED, &format!("shipped_specs resolution: {} is absent", shared.display()));
            return;
        }
        let all = resolve(&CorpusSpec::from_file(&dir.join("shared-cc0.toml")).unwrap()).unwrap();
        assert_eq!(all.len(), 1500);
        let paper = resolve(&CorpusSpec::from_file(&dir.join("shared-cc0-paperlike.toml")).unwrap()).unwrap();
        assert_eq!(paper.len(), 934);
    }

    #[test]
    fn a_folder_with_a_manifest_is_a_manifest_corpus() {
        let tmp = tempfile::tempdir().unwrap();
        fs::create_dir(tmp.path().join("obj")).unwrap();
        fs::write(tmp.path().join("manifest.csv"), "file,faces\n").unwrap();
        let s = CorpusSpec::from_cli_arg(Some(tmp.path().to_str().unwrap())).unwrap();
        assert!(matches!(s.source, SpecSource::Manifest { .. }), "{:?}", s.source);
        fs::remove_file(tmp.path().join("manifest.csv")).unwrap();
        let s = CorpusSpec::from_cli_arg(Some(tmp.path().to_str().unwrap())).unwrap();
        assert!(matches!(s.source, SpecSource::Dir { .. }));
    }
}
