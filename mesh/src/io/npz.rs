//! `.npz` reader: a zip archive of `.npy` members (`numpy.savez`, stored, or
//! `numpy.savez_compressed`, deflate), read with the `zip` crate. One member is loaded as a point
//! array through the `.npy` reader: the one named by [`LoadOptions::npz_key`](super::LoadOptions)
//! (`points` or `points.npy`), or by default the first member, in archive order, whose shape is
//! `(N, 3..9)`. The other members are listed in the report's warnings so that a wrong pick is
//! visible.

use std::io::Read;
use std::path::Path;

use super::npy;
use super::{read_all, Format, LoadError, Loaded, Location};

pub(crate) fn load(path: &Path, key: Option<&str>) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    parse(path, &data, key)
}

fn not_npz(path: &Path, reason: String) -> LoadError {
    LoadError::NotAMesh {
        path: path.to_path_buf(),
        format: Format::Npz,
        reason,
    }
}

pub(crate) fn parse(path: &Path, data: &[u8], key: Option<&str>) -> Result<Loaded, LoadError> {
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(data))
        .map_err(|e| not_npz(path, format!("not a zip archive: {e}")))?;
    // Member names without `.npy`, in archive order, with their bytes read lazily.
    let names: Vec<String> = (0..archive.len())
        .map(|i| archive.name_for_index(i).unwrap_or_default().to_string())
        .collect();
    let array_name = |n: &str| n.strip_suffix(".npy").unwrap_or(n).to_string();
    let mut read_member = |i: usize| -> Result<Vec<u8>, LoadError> {
        let mut f = archive.by_index(i).map_err(|e| LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Item(format!("member {:?}", names[i])),
            message: e.to_string(),
        })?;
        let mut buf = Vec::with_capacity(f.size() as usize);
        f.read_to_end(&mut buf).map_err(|e| LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Item(format!("member {:?}", names[i])),
            message: format!("cannot decompress: {e}"),
        })?;
        Ok(buf)
    };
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
            let bytes = read_member(i)?;
            let h = npy::header(&member_path(i), &bytes).map_err(|e| rename(e, i))?;
            Some((i, bytes, h))
        }
        None => {
            let mut found = None;
            for i in 0..names.len() {
                let bytes = read_member(i)?;
                // Members that are not arrays of points (labels, scalars, other dtypes) are skipped.
                if let Ok(h) = npy::header(&member_path(i), &bytes) {
                    if h.dims.len() == 2 && h.dims[1] >= 3 {
                        found = Some((i, bytes, h));
                        break;
                    }
                }
            }
            found
        }
    };
    let Some((i, bytes, h)) = chosen else {
        return Err(LoadError::NoGeometry {
            path: path.to_path_buf(),
            reason: format!(
                "no float array of shape (N, 3..9) (the archive holds {})",
                list(&names)
            ),
        });
    };
    let mut loaded = npy::points(&member_path(i), &bytes, &h).map_err(|e| rename(e, i))?;
    loaded.report.format = Format::Npz;
    let others: Vec<&String> = names
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != i)
        .map(|(_, n)| n)
        .collect();
    loaded.report.warnings.push(format!(
        "loaded array {:?}{}",
        array_name(&names[i]),
        if others.is_empty() {
            String::new()
        } else {
            format!(
                "; other members: {}",
                others
                    .iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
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

    fn npy(descr: &str, shape: &str, payload: &[u8]) -> Vec<u8> {
        let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut d = b"\x93NUMPY\x01\x00".to_vec();
        d.extend_from_slice(&(h.len() as u16).to_le_bytes());
        d.extend_from_slice(h.as_bytes());
        d.extend_from_slice(payload);
        d
    }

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
}
