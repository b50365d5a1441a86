//! Test-only helpers used by the integration tests of `tokenizers`, `metrics` and `render`: where
//! the shared data lives (and the SKIP message when it does not), loading its meshes with the
//! product loader, and reading the golden JSON vectors of `../shared/golden`. Lives in its own
//! unpublished crate because more than one crate's tests need it; product crates never depend on it.

use std::path::{Path, PathBuf};

use mesh::{Geometry, Mesh};
use serde_json::Value;

/// `/work/shared` as seen from the repository root (`../shared`).
const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared");

/// The environment variable that turns every skip for missing shared data into a failure. CI
/// sets it (`scripts/test.sh` does when `CI` is set), so a CI run cannot pass without the data
/// its parity tests claim to check.
pub const REQUIRE_SHARED: &str = "MESHBENCH_REQUIRE_SHARED";

/// The environment variable that makes tests needing headless Chromium fail instead of skip when
/// it is missing (`scripts/test.sh` installs Chromium and sets it when `CI` is set).
pub const REQUIRE_CHROMIUM: &str = "MESHBENCH_REQUIRE_CHROMIUM";

fn required(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| !v.is_empty() && v != "0")
}

/// The one place a test skips for want of something outside the repository: prints
/// `SKIP: <why>` and returns, unless `var` (one of [`REQUIRE_SHARED`], [`REQUIRE_CHROMIUM`]) is
/// set, in which case it panics with the same text.
pub fn skip(var: &str, why: &str) {
    if required(var) {
        panic!("{why} (and {var} is set, so this is a failure, not a skip)");
    }
    eprintln!("SKIP: {why}");
}

/// The shared data folder (`../shared` beside the repository), whether or not it exists.
pub fn shared_root() -> PathBuf {
    PathBuf::from(SHARED)
}

/// `../shared/<sub>` if that file or directory exists. Otherwise [`skip`]s (prints `SKIP: <path>
/// not found (shared data absent)`, or fails under [`REQUIRE_SHARED`]) and returns `None`, so a
/// test can `let Some(p) = shared(..) else { return }` on machines without the shared data.
pub fn shared(sub: &str) -> Option<PathBuf> {
    let p = Path::new(SHARED).join(sub);
    if p.exists() {
        Some(p)
    } else {
        skip(REQUIRE_SHARED, &format!("{} not found (shared data absent)", p.display()));
        None
    }
}

/// The mesh in `path`, read by `mesh::io::load` exactly as stored. Panics (naming the file) if it
/// cannot be loaded or holds only points.
pub fn load_mesh(path: &Path) -> Mesh {
    match mesh::io::load(path).unwrap_or_else(|e| panic!("{e}")).geometry {
        Geometry::Mesh(m) => m,
        Geometry::Points(_) => panic!("{} has no faces", path.display()),
    }
}

/// The golden files `<root>/{synthetic,corpus}/*.<suffix>.json`: synthetic first, each
/// directory sorted by path.
pub fn golden_files(root: &Path, suffix: &str) -> Vec<PathBuf> {
    let ending = format!(".{suffix}.json");
    let mut out = vec![];
    for dir in ["synthetic", "corpus"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("{}: {e}", root.join(dir).display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().ends_with(&ending)))
            .collect();
        files.sort();
        out.extend(files);
    }
    out
}

/// The OBJ a golden `<name>.<suffix>.json` was made from: `<name>.obj` beside it.
pub fn obj_for(json: &Path, suffix: &str) -> PathBuf {
    let name = json.file_name().unwrap().to_string_lossy().replace(&format!(".{suffix}.json"), ".obj");
    json.with_file_name(name)
}

/// Parses a JSON file; panics naming the file on any error.
pub fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A JSON array of unsigned integers. Panics on any other value.
pub fn u32s(v: &Value) -> Vec<u32> {
    v.as_array().expect("array").iter().map(|x| x.as_u64().expect("uint") as u32).collect()
}

/// A JSON array of rows of at least `N` unsigned integers, each cut to its first `N`. Panics on
/// any other value.
pub fn rows<const N: usize>(v: &Value) -> Vec<[u32; N]> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|r| {
            let r = u32s(r);
            std::array::from_fn(|k| r[k])
        })
        .collect()
}

/// [`rows`] of 3: vertex or face triples.
pub fn triples(v: &Value) -> Vec<[u32; 3]> {
    rows::<3>(v)
}

/// The OBJ files of the shared corpus (`../shared/corpus/obj/*.obj`), sorted by path; `None`
/// (after the SKIP message of [`shared`]) when the corpus is absent.
pub fn corpus_objs() -> Option<Vec<PathBuf>> {
    Some(obj_files_in(&shared("corpus/obj")?))
}

/// The `.obj` files of `dir`, sorted by path; panics naming `dir` when it cannot be read.
pub fn obj_files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    files.sort();
    files
}
