//! `.npz` archives: numpy's zip of `.npy` members (`numpy.savez`, stored, or
//! `numpy.savez_compressed`, deflate), read with the `zip` crate; every member is parsed by the
//! `.npy` reader (`npy.rs`), so the two formats share one header parser and one element decoder.
//!
//! * As a mesh-file loader ([`load`]): one member is loaded as a point array — the one named by
//!   [`LoadOptions::npz_key`](super::LoadOptions) (`points` or `points.npy`), or by default the
//!   first float member, in archive order, whose shape is `(N, 3..9)`. The other members are
//!   listed in the report's warnings so that a wrong pick is visible.
//! * As an archive of arrays ([`Npz`]): members by name as [`NdArray`]s of f64 values, any
//!   numeric dtype (float16/32/64, signed and unsigned integers, bool) and shape (the peers'
//!   point sets and distance matrices of `eval-points` / `eval-set`).
//!
//! The archive's size is bounded by `--max-file-bytes`, and so is the sum of its members'
//! decompressed sizes (a small archive cannot inflate without bound).

use std::io::Read;
use std::path::{Path, PathBuf};

use super::npy;
use super::{process_limits, read_all, Format, LoadError, Loaded, Location};

/// One numeric array: its shape and its values in C order, widened to f64 (integers above 2^53
/// lose precision; numpy's `float16` is widened exactly).
#[derive(Clone, Debug, PartialEq)]
pub struct NdArray {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

impl NdArray {
    /// The rows of an `(N, 3)` array.
    pub fn rows3(&self) -> Option<Vec<[f64; 3]>> {
        if self.shape.len() != 2 || self.shape[1] != 3 {
            return None;
        }
        Some(self.data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }
    /// The single value of a 0-d (or one-element) array.
    pub fn scalar(&self) -> Option<f64> {
        (self.data.len() == 1).then(|| self.data[0])
    }
}

/// An opened `.npz`: every member's bytes, in archive order.
#[derive(Clone, Debug)]
pub struct Npz {
    path: PathBuf,
    /// (entry name as stored, e.g. `points.npy`; decompressed bytes).
    members: Vec<(String, Vec<u8>)>,
}

fn not_npz(path: &Path, reason: String) -> LoadError {
    LoadError::NotAMesh {
        path: path.to_path_buf(),
        format: Format::Npz,
        reason,
    }
}

/// `points.npy` → `points`.
fn array_name(entry: &str) -> &str {
    entry.strip_suffix(".npy").unwrap_or(entry)
}

impl Npz {
    /// Reads the whole archive (a regular file within `--max-file-bytes`). Errors name the file
    /// (and the member) on an unreadable file, a broken zip directory or a member that cannot be
    /// decompressed.
    pub fn open(path: &Path) -> Result<Npz, LoadError> {
        let meta = std::fs::metadata(path).map_err(|e| super::unreadable(path, &e))?;
        let max = process_limits().max_file_bytes;
        if !meta.is_file() || meta.len() > max {
            return Err(LoadError::Unreadable {
                path: path.to_path_buf(),
                message: if meta.is_file() {
                    format!("{} bytes, more than --max-file-bytes {max}", meta.len())
                } else {
                    "not a regular file".into()
                },
            });
        }
        Npz::from_bytes(path, &read_all(path)?)
    }

    /// The archive in `data` (read from `path`, which messages name).
    pub fn from_bytes(path: &Path, data: &[u8]) -> Result<Npz, LoadError> {
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(data))
            .map_err(|e| not_npz(path, format!("not a zip archive: {e}")))?;
        let budget = process_limits().max_file_bytes;
        let mut total = 0u64;
        let mut members = Vec::with_capacity(archive.len());
        for i in 0..archive.len() {
            let entry = archive.by_index(i).map_err(|e| LoadError::Parse {
                path: path.to_path_buf(),
                at: Location::Item(format!("zip entry {i}")),
                message: e.to_string(),
            })?;
            let name = entry.name().to_string();
            let mut bytes = Vec::with_capacity(entry.size().min(budget - total) as usize);
            // One byte past the budget tells an archive that inflates beyond it.
            entry.take(budget - total + 1).read_to_end(&mut bytes).map_err(|e| LoadError::Parse {
                path: path.to_path_buf(),
                at: Location::Item(format!("member {name:?}")),
                message: format!("cannot decompress: {e}"),
            })?;
            total += bytes.len() as u64;
            if total > budget {
                return Err(LoadError::Unreadable {
                    path: path.to_path_buf(),
                    message: format!("the members decompress to more than --max-file-bytes {budget}"),
                });
            }
            members.push((name, bytes));
        }
        Ok(Npz { path: path.to_path_buf(), members })
    }

    /// Member names (without `.npy`), sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        let mut names: Vec<&str> = self.members.iter().map(|(n, _)| array_name(n)).collect();
        names.sort_unstable();
        names.into_iter()
    }

    /// The file the archive was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Parses member `name` (with or without `.npy`). Errors: missing member, bad header,
    /// unsupported dtype, short data — each naming the archive and the member.
    pub fn array(&self, name: &str) -> Result<NdArray, LoadError> {
        let (entry, bytes) = self.members.iter().find(|(n, _)| array_name(n) == array_name(name)).ok_or_else(|| LoadError::Parse {
            path: self.path.clone(),
            at: Location::Item(format!("member {}.npy", array_name(name))),
            message: format!("no such array (the archive has: {})", self.names().collect::<Vec<_>>().join(", ")),
        })?;
        let member = self.path.join(entry);
        let parsed = npy::header(&member, bytes).and_then(|h| {
            let data = npy::values(&member, bytes, &h)?;
            Ok(NdArray { shape: h.dims.iter().map(|&d| d as usize).collect(), data })
        });
        parsed.map_err(|e| relocate(e, &self.path, entry))
    }

    /// Member `name` as `(N, 3)` rows; errors if it has another shape.
    pub fn rows3(&self, name: &str) -> Result<Vec<[f64; 3]>, LoadError> {
        let a = self.array(name)?;
        a.rows3().ok_or_else(|| LoadError::Parse {
            path: self.path.clone(),
            at: Location::Item(format!("member {}.npy", array_name(name))),
            message: format!("shape {:?} is not (N, 3)", a.shape),
        })
    }
}

pub(crate) fn load(path: &Path, key: Option<&str>) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    parse(path, &data, key)
}

pub(crate) fn parse(path: &Path, data: &[u8], key: Option<&str>) -> Result<Loaded, LoadError> {
    let archive = Npz::from_bytes(path, data)?;
    let names: Vec<String> = archive.members.iter().map(|(n, _)| n.clone()).collect();
    // The member's own name stands in for the file in the npy reader's messages.
    let member_path = |i: usize| path.join(&names[i]);
    let rename = |e: LoadError, i: usize| -> LoadError { relocate(e, path, &names[i]) };
    let chosen = match key {
        Some(k) => {
            let i = names
                .iter()
                .position(|n| array_name(n) == array_name(k))
                .ok_or_else(|| LoadError::NoGeometry {
                    path: path.to_path_buf(),
                    reason: format!("no array {k:?} (the archive holds {})", list(&names)),
                })?;
            let bytes = &archive.members[i].1;
            let h = npy::header(&member_path(i), bytes).map_err(|e| rename(e, i))?;
            Some((i, h))
        }
        // Members that are not float arrays of points (labels, scalars, integers) are skipped.
        None => (0..names.len()).find_map(|i| {
            npy::header(&member_path(i), &archive.members[i].1)
                .ok()
                .filter(|h| h.dtype.is_float() && h.dims.len() == 2 && h.dims[1] >= 3)
                .map(|h| (i, h))
        }),
    };
    let Some((i, h)) = chosen else {
        return Err(LoadError::NoGeometry {
            path: path.to_path_buf(),
            reason: format!(
                "no float array of shape (N, 3..9) (the archive holds {})",
                list(&names)
            ),
        });
    };
    let mut loaded = npy::points(&member_path(i), &archive.members[i].1, &h).map_err(|e| rename(e, i))?;
    loaded.report.format = Format::Npz;
    let others: Vec<&str> = names
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != i)
        .map(|(_, n)| n.as_str())
        .collect();
    loaded.report.warnings.push(format!(
        "loaded array {:?}{}",
        array_name(&names[i]),
        if others.is_empty() { String::new() } else { format!("; other members: {}", others.join(", ")) }
    ));
    Ok(loaded)
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "no members".into()
    } else {
        names.join(", ")
    }
}

/// An npy-reader error about `archive/member` turned into one about `archive`, the member named
/// in the position (`member "points.npy", byte 80`), so the path appears once.
fn relocate(e: LoadError, archive: &Path, member: &str) -> LoadError {
    let at = |inner: String| Location::Item(format!("member {member:?}, {inner}"));
    let path = archive.to_path_buf();
    match e {
        LoadError::Parse { at: a, message, .. } => LoadError::Parse {
            path,
            at: at(a.to_string()),
            message,
        },
        LoadError::NonFinite { at: a, value, .. } => LoadError::NonFinite {
            path,
            at: at(a.to_string()),
            value,
        },
        LoadError::Truncated {
            at_byte,
            what,
            needed,
            available,
            ..
        } => LoadError::Parse {
            path,
            at: at(format!("byte {at_byte}")),
            message: format!("truncated: {what} needs {needed} bytes, the member has {available}"),
        },
        LoadError::NotAMesh { reason, .. } => LoadError::Parse {
            path,
            at: Location::Item(format!("member {member:?}")),
            message: reason,
        },
        LoadError::NoGeometry { reason, .. } => LoadError::NoGeometry {
            path,
            reason: format!("member {member:?}: {reason}"),
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    use super::npy::npy_bytes as npy;

    fn npz(members: &[(&str, Vec<u8>)], deflate: bool) -> Vec<u8> {
        let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let method = if deflate {
            zip::CompressionMethod::Deflated
        } else {
            zip::CompressionMethod::Stored
        };
        let opts = zip::write::SimpleFileOptions::default().compression_method(method);
        for (name, bytes) in members {
            w.start_file(*name, opts).unwrap();
            w.write_all(bytes).unwrap();
        }
        w.finish().unwrap().into_inner()
    }

    fn f8(v: &[f64]) -> Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    #[test]
    fn default_key_is_the_first_point_array_and_keys_select() {
        let labels = npy("<f8", "(2,)", &f8(&[1.0, 2.0]));
        let pts = npy("<f8", "(2, 3)", &f8(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]));
        let other = npy("<f8", "(1, 4)", &f8(&[9.0, 8.0, 7.0, 6.0]));
        for deflate in [false, true] {
            let data = npz(
                &[
                    ("labels.npy", labels.clone()),
                    ("points.npy", pts.clone()),
                    ("normals.npy", other.clone()),
                ],
                deflate,
            );
            let l = parse(Path::new("a.npz"), &data, None).unwrap();
            assert_eq!(l.geometry.positions(), &[[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]);
            assert_eq!(l.report.format, Format::Npz);
            assert!(
                l.report.warnings[0].starts_with("loaded array \"points\""),
                "{:?}",
                l.report.warnings
            );
            let l = parse(Path::new("a.npz"), &data, Some("normals")).unwrap();
            assert_eq!(l.geometry.positions(), &[[9.0, 8.0, 7.0]]);
            assert_eq!(l.report.ignored_columns, 1);
            let e = parse(Path::new("a.npz"), &data, Some("colors")).unwrap_err();
            assert_eq!(e.to_string(), "a.npz: no geometry: no array \"colors\" (the archive holds labels.npy, points.npy, normals.npy)");
            let e = parse(Path::new("a.npz"), &data, Some("labels")).unwrap_err();
            assert_eq!(
                e.to_string(),
                "a.npz: member \"labels.npy\", byte 128: shape (2,) is not (N, 3..9)"
            );
        }
    }

    #[test]
    fn malformed_archives() {
        let e = parse(Path::new("a.npz"), b"PK\x03\x04garbage", None).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("a.npz: not a npz mesh: not a zip archive"),
            "{e}"
        );
        let labels = npy("<f8", "(2,)", &f8(&[1.0, 2.0]));
        let e = parse(
            Path::new("a.npz"),
            &npz(&[("labels.npy", labels)], true),
            None,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.npz: no geometry: no float array of shape (N, 3..9) (the archive holds labels.npy)"
        );
        let short = npy("<f8", "(4, 3)", &f8(&[0.0; 6]));
        let e = parse(Path::new("a.npz"), &npz(&[("p.npy", short)], false), None).unwrap_err();
        assert_eq!(e.to_string(), "a.npz: member \"p.npy\", byte 128: truncated: 4x3 array of 8-byte floats needs 224 bytes, the member has 176");
        assert_eq!(e.to_string().matches("a.npz").count(), 1);
    }

    #[test]
    fn members_of_both_compressions_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.npz");
        let pts: Vec<u8> = [0.5f64, 1.0, 2.0, -1.0, 0.0, 3.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let ints: Vec<u8> = [7i64].iter().flat_map(|v| v.to_be_bytes()).collect();
        let mut w = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
        let stored = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored);
        let deflated = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        w.start_file("p.npy", stored).unwrap();
        w.write_all(&npy("<f8", "(2, 3)", &pts)).unwrap();
        w.start_file("n.npy", deflated).unwrap();
        w.write_all(&npy(">i8", "()", &ints)).unwrap();
        w.start_file("s.npy", stored).unwrap();
        w.write_all(&npy("<U5", "()", b"hello\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0"))
            .unwrap();
        w.finish().unwrap();
        let z = Npz::open(&p).unwrap();
        assert_eq!(z.names().collect::<Vec<_>>(), ["n", "p", "s"]);
        assert_eq!(
            z.rows3("p").unwrap(),
            vec![[0.5, 1.0, 2.0], [-1.0, 0.0, 3.0]]
        );
        assert_eq!(z.array("n").unwrap().scalar(), Some(7.0));
        let e = z.array("s").unwrap_err().to_string();
        assert!(
            e.contains("a.npz") && e.contains("member \"s.npy\"") && e.contains("not numeric"),
            "{e}"
        );
        let e = z.array("q").unwrap_err().to_string();
        assert!(e.contains("no such array"), "{e}");
        assert!(z.rows3("n").is_err());
        std::fs::write(&p, b"not a zip").unwrap();
        assert!(Npz::open(&p).unwrap_err().to_string().contains("not a zip"));
    }
}
