//! Corpus items (what [`crate::spec::resolve`] returns and [`crate::batch::run`] iterates) and how
//! one item is loaded.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use mesh::builtin::BuiltinMesh;
use mesh::io::{LoadOptions, LoadReport};
use mesh::Geometry;

/// One mesh of a corpus.
#[derive(Clone, Debug, PartialEq)]
pub struct CorpusItem {
    /// Stable name, unique within the corpus: the path relative to the corpus root with `/`
    /// separators (dir), the manifest's `file` column (manifest), or the builtin mesh name.
    /// Reports key rows by it and `--shard` hashes it.
    pub name: String,
    pub source: ItemSource,
    /// Face count known without loading (manifest column or builtin mesh), used by filters.
    pub faces_hint: Option<usize>,
}

/// Where an item's geometry comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum ItemSource {
    File(PathBuf),
    /// Index into [`builtin_corpus`].
    Builtin(usize),
    /// An entry the corpus listing refused to follow (a symlink leaving the corpus root): an
    /// error item, so that the batch names it instead of silently dropping or reading it.
    Refused { path: PathBuf, reason: String },
}

impl CorpusItem {
    /// An item for a file given on the command line; its name is the path as given.
    pub fn from_path(path: &Path) -> CorpusItem {
        CorpusItem { name: path.display().to_string(), source: ItemSource::File(path.to_path_buf()), faces_hint: None }
    }

    /// The source as reports and error messages show it: the file path, or `builtin:<name>`.
    pub fn source_display(&self) -> String {
        match &self.source {
            ItemSource::File(p) | ItemSource::Refused { path: p, .. } => p.display().to_string(),
            ItemSource::Builtin(_) => format!("builtin:{}", self.name),
        }
    }

    /// A rough size of the item, for scheduling only (no figure depends on it): the file's
    /// length in bytes (0 when it cannot be read; a symlink is not followed), or for a builtin
    /// mesh or a known face count about what an OBJ file of that many faces takes.
    pub fn size_estimate(&self) -> u64 {
        // An OBJ face line and its share of the vertex lines: about 40 bytes per face.
        const OBJ_BYTES_PER_FACE: u64 = 40;
        match (&self.source, self.faces_hint) {
            (ItemSource::File(path), _) => std::fs::symlink_metadata(path).map_or(0, |m| m.len()),
            (_, Some(faces)) => faces as u64 * OBJ_BYTES_PER_FACE,
            (ItemSource::Builtin(index), None) => builtin_corpus().get(*index).map_or(0, |b| b.mesh.faces.len() as u64 * OBJ_BYTES_PER_FACE),
            (ItemSource::Refused { .. }, None) => 0,
        }
    }

    /// Loads the item. Files go through [`mesh::io::load`] (error messages name the file and the
    /// line or byte offset); builtin meshes are cloned from the generated corpus and have no report.
    pub fn load(&self) -> Result<LoadedItem, String> {
        self.load_with(&LoadOptions::default())
    }

    /// [`CorpusItem::load`] with format options (`.npz` member).
    pub fn load_with(&self, options: &LoadOptions) -> Result<LoadedItem, String> {
        match &self.source {
            ItemSource::File(path) => {
                let loaded = mesh::io::load_with(path, options).map_err(|e| e.to_string())?;
                Ok(LoadedItem {
                    format: loaded.report.format.to_string(),
                    geometry: loaded.geometry,
                    report: Some(loaded.report),
                })
            }
            ItemSource::Refused { path, reason } => Err(format!("{}: {reason}", path.display())),
            ItemSource::Builtin(index) => {
                let all = builtin_corpus();
                let b = all
                    .get(*index)
                    .ok_or_else(|| format!("builtin index {index} out of range (corpus has {})", all.len()))?;
                Ok(LoadedItem { format: "builtin".to_string(), geometry: Geometry::Mesh(b.mesh.clone()), report: None })
            }
        }
    }
}

/// A loaded item.
#[derive(Clone, Debug)]
pub struct LoadedItem {
    /// `obj`, `glb`, … or `builtin`.
    pub format: String,
    pub geometry: Geometry,
    /// What the file reader noticed; `None` for builtin meshes.
    pub report: Option<LoadReport>,
}

/// The builtin procedural corpus, generated once per process (it is deterministic).
pub fn builtin_corpus() -> &'static [BuiltinMesh] {
    static CORPUS: OnceLock<Vec<BuiltinMesh>> = OnceLock::new();
    CORPUS.get_or_init(mesh::builtin::corpus)
}
