//! File loading and writing.
//!
//! [`load`] picks a reader by extension and returns the geometry *exactly as stored*: f64 positions
//! in file order, u32 triangles in file order, no welding, no cleanup (polygons are fan-triangulated,
//! glTF node transforms are applied). Everything the reader noticed on the way (degenerate faces,
//! skipped primitives, ...) goes into a [`LoadReport`]; anything that makes the file unusable is a
//! [`LoadError`] naming the file and, where known, the line or byte offset.
//!
//! Readers: `obj` (own streaming parser; see `obj.rs` for why not tobj), `gltf`/`glb` (gltf crate
//! for the JSON, buffers read here), `ply` (own reader), `stl` (own reader), `npy` (own reader),
//! `npz` (zip crate, members through the npy reader) and point-cloud text `xyz`/`txt`/`pts` (own
//! reader). [`load_with`] takes the options a format needs ([`LoadOptions::npz_key`]).

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::mesh::triangle_area;
use crate::{Geometry, Mesh};

mod gltf;
mod load;
mod npy;
pub mod npz;
mod obj;
mod ply;
mod stl;
mod write;
mod xyz;

pub use load::{load, load_with};
pub use write::{write_obj, write_ply_ascii};

/// What a successful [`load`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    pub geometry: Geometry,
    pub report: LoadReport,
}

/// File format as detected from the extension (and, for glTF, the content).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Obj,
    Gltf,
    Glb,
    Ply,
    Stl,
    Npy,
    Npz,
    /// Point-cloud text: `.xyz`, `.txt`, `.pts`.
    Xyz,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Ply => "ply",
            Format::Stl => "stl",
            Format::Npy => "npy",
            Format::Npz => "npz",
            Format::Xyz => "xyz",
        };
        f.write_str(s)
    }
}

/// What a reader saw while loading. Counts refer to the file's own records.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadReport {
    pub format: Format,
    /// Vertices (or points) read from the file. For glTF: the sum over all instantiated primitives.
    pub vertices_read: usize,
    /// Face records read (polygons in OBJ/PLY, facets in STL, triangles after strip/fan expansion
    /// in glTF). Zero for point files.
    pub faces_read: usize,
    /// Triangles in the output mesh.
    pub triangles: usize,
    /// Faces with more than three corners that were fan-triangulated.
    pub polygons_triangulated: usize,
    /// Output triangles that use one index twice or have exactly zero area (kept, only counted).
    pub degenerate_faces: usize,
    /// Records that are not surfaces and were skipped: OBJ `l`/`p` lines, glTF point/line primitives.
    pub non_triangle_primitives_skipped: usize,
    /// Whether any vertex merging happened. Always `false`: no reader welds (STL facets keep their
    /// own three corners each).
    pub vertices_welded: bool,
    /// glTF: number of mesh instances (node × mesh) merged; 1 for single-mesh formats.
    pub instances: usize,
    /// Point files (`xyz`/`txt`/`pts`, `npy`, `npz`): columns per point beyond x y z (normals,
    /// colours, ...), read past and not used. Zero for every other format.
    pub ignored_columns: usize,
    pub warnings: Vec<String>,
}

impl LoadReport {
    fn new(format: Format) -> Self {
        LoadReport {
            format,
            vertices_read: 0,
            faces_read: 0,
            triangles: 0,
            polygons_triangulated: 0,
            degenerate_faces: 0,
            non_triangle_primitives_skipped: 0,
            vertices_welded: false,
            instances: 1,
            ignored_columns: 0,
            warnings: Vec::new(),
        }
    }
}

/// Where in a file something went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// 1-based line number (text formats).
    Line(u64),
    /// Byte offset from the start of the file (binary formats).
    Byte(u64),
    /// A named element, e.g. `accessor 3` in glTF.
    Item(String),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Item(s) => f.write_str(s),
        }
    }
}

/// Why a file could not be loaded. Every variant names the file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LoadError {
    #[error("{}: cannot read file: {message}", shown(path))]
    Unreadable { path: PathBuf, message: String },
    #[error("{}: file is empty", shown(path))]
    Empty { path: PathBuf },
    #[error("{}: unsupported file extension {extension:?} (expected obj, gltf, glb, ply, stl, npy, npz, xyz, txt or pts)", shown(path))]
    UnsupportedExtension { path: PathBuf, extension: String },
    #[error("{}: not a {format} mesh: {reason}", shown(path))]
    NotAMesh { path: PathBuf, format: Format, reason: String },
    #[error("{}: {at}: {message}", shown(path))]
    Parse { path: PathBuf, at: Location, message: String },
    #[error("{}: {at}: vertex index {index} out of range (the file has {count} vertices)", shown(path))]
    IndexOutOfRange { path: PathBuf, at: Location, index: i64, count: u64 },
    #[error("{}: {at}: non-finite coordinate {value}", shown(path))]
    NonFinite { path: PathBuf, at: Location, value: String },
    #[error("{}: truncated at byte {at_byte}: {what} needs {needed} bytes, the file has {available}", shown(path))]
    Truncated { path: PathBuf, at_byte: u64, what: String, needed: u64, available: u64 },
    #[error("{}: no geometry: {reason}", shown(path))]
    NoGeometry { path: PathBuf, reason: String },
}

/// A path as error messages show it: control characters (a newline in a downloaded file's name)
/// escaped, so that one error stays one line.
pub fn shown(path: &Path) -> String {
    let s = path.display().to_string();
    if !s.chars().any(char::is_control) {
        return s;
    }
    s.chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect()
}

impl LoadError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            LoadError::Unreadable { path, .. }
            | LoadError::Empty { path }
            | LoadError::UnsupportedExtension { path, .. }
            | LoadError::NotAMesh { path, .. }
            | LoadError::Parse { path, .. }
            | LoadError::IndexOutOfRange { path, .. }
            | LoadError::NonFinite { path, .. }
            | LoadError::Truncated { path, .. }
            | LoadError::NoGeometry { path, .. } => path,
        }
    }
}

/// Budgets a load may not exceed; each excess is a clear error before the memory is allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Limits {
    /// Largest mesh file read, in bytes (for glTF also the external buffers together).
    pub max_file_bytes: u64,
    /// Largest number of triangles (and of vertices) a glTF scene may instantiate.
    pub max_instanced_faces: u64,
}

impl Limits {
    pub const DEFAULT_MAX_FILE_BYTES: u64 = 2 << 30;
    pub const DEFAULT_MAX_INSTANCED_FACES: u64 = 50_000_000;
}

impl Default for Limits {
    fn default() -> Self {
        Limits { max_file_bytes: Self::DEFAULT_MAX_FILE_BYTES, max_instanced_faces: Self::DEFAULT_MAX_INSTANCED_FACES }
    }
}

static PROCESS_LIMITS: std::sync::RwLock<Limits> =
    std::sync::RwLock::new(Limits { max_file_bytes: Limits::DEFAULT_MAX_FILE_BYTES, max_instanced_faces: Limits::DEFAULT_MAX_INSTANCED_FACES });

/// Sets the limits [`load`] uses for the rest of the process (the CLI does this once from its
/// global options, so every command that loads files honours them).
pub fn set_process_limits(limits: Limits) {
    *PROCESS_LIMITS.write().unwrap_or_else(|e| e.into_inner()) = limits;
}

/// The limits [`load`] currently uses.
pub fn process_limits() -> Limits {
    *PROCESS_LIMITS.read().unwrap_or_else(|e| e.into_inner())
}

/// The extensions [`load`] accepts (lower case, without the dot).
pub const SUPPORTED_EXTENSIONS: &[&str] = &["obj", "gltf", "glb", "ply", "stl", "npy", "npz", "xyz", "txt", "pts"];

/// What some formats need to know beyond the path.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// `.npz`: the member array to load (`points` or `points.npy`); default: the first member of
    /// shape `(N, 3..9)` in archive order.
    pub npz_key: Option<String>,
    /// Budgets; `None` = [`process_limits`] (what the CLI's global options set).
    pub limits: Option<Limits>,
}

pub(crate) fn unreadable(path: &Path, e: &std::io::Error) -> LoadError {
    LoadError::Unreadable { path: path.to_path_buf(), message: e.to_string() }
}

/// Counts output triangles that repeat an index or have exactly zero area.
pub(crate) fn count_degenerate(mesh: &Mesh) -> usize {
    mesh.faces
        .iter()
        .filter(|f| {
            f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || {
                let [a, b, c] = f.map(|i| mesh.positions[i as usize]);
                triangle_area(a, b, c) == 0.0
            }
        })
        .count()
}

/// Fills the counts every reader reports the same way and wraps the result.
pub(crate) fn finish_mesh(mesh: Mesh, mut report: LoadReport) -> Loaded {
    report.triangles = mesh.faces.len();
    report.degenerate_faces = count_degenerate(&mesh);
    Loaded { geometry: Geometry::Mesh(mesh), report }
}

/// Reads the whole file into one buffer (binary formats; they are random-access by nature).
pub(crate) fn read_all(path: &Path) -> Result<Vec<u8>, LoadError> {
    std::fs::read(path).map_err(|e| unreadable(path, &e))
}
