//! `.npz` reader: numpy's zip of `.npy` members (`np.savez`, stored or deflated), read through the
//! `zip` crate. Members are parsed on demand by name into [`NdArray`]s of f64 values; numeric
//! dtypes (float16/32/64, signed and unsigned integers, bool) of any shape, C order, either byte
//! order. Other dtypes (strings, objects) are refused only when such a member is asked for.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::{LoadError, Location};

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
        Some(
            self.data
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        )
    }
    /// The single value of a 0-d (or one-element) array.
    pub fn scalar(&self) -> Option<f64> {
        (self.data.len() == 1).then(|| self.data[0])
    }
}

/// An opened `.npz`: the raw bytes of every member, keyed by name without the `.npy` suffix.
#[derive(Clone, Debug)]
pub struct Npz {
    path: PathBuf,
    members: BTreeMap<String, Vec<u8>>,
}

impl Npz {
    /// Reads the whole archive. Errors name the file (and the member) on an unreadable file, a
    /// broken zip directory or a member that cannot be decompressed.
    pub fn open(path: &Path) -> Result<Npz, LoadError> {
        let file = std::fs::File::open(path).map_err(|e| LoadError::Unreadable {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let bad = |at: Location, message: String| LoadError::Parse {
            path: path.to_path_buf(),
            at,
            message,
        };
        let mut archive = zip::ZipArchive::new(file)
            .map_err(|e| bad(Location::Byte(0), format!("not a zip (npz) archive: {e}")))?;
        let mut members = BTreeMap::new();
        for i in 0..archive.len() {
            let mut entry = archive
                .by_index(i)
                .map_err(|e| bad(Location::Item(format!("zip entry {i}")), e.to_string()))?;
            let name = entry.name().to_string();
            let mut bytes = Vec::with_capacity(entry.size() as usize);
            entry.read_to_end(&mut bytes).map_err(|e| {
                bad(
                    Location::Item(format!("member {name}")),
                    format!("cannot decompress: {e}"),
                )
            })?;
            let key = name.strip_suffix(".npy").unwrap_or(&name).to_string();
            members.insert(key, bytes);
        }
        Ok(Npz {
            path: path.to_path_buf(),
            members,
        })
    }

    /// Member names (without `.npy`), sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.members.keys().map(String::as_str)
    }

    /// The file the archive was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Parses member `name`. Errors: missing member, bad header, unsupported dtype, short data.
    pub fn array(&self, name: &str) -> Result<NdArray, LoadError> {
        let bytes = self.members.get(name).ok_or_else(|| LoadError::Parse {
            path: self.path.clone(),
            at: Location::Item(format!("member {name}.npy")),
            message: format!(
                "no such array (the archive has: {})",
                self.names().collect::<Vec<_>>().join(", ")
            ),
        })?;
        parse_array(&self.path, name, bytes)
    }

    /// Member `name` as `(N, 3)` rows; errors if it has another shape.
    pub fn rows3(&self, name: &str) -> Result<Vec<[f64; 3]>, LoadError> {
        let a = self.array(name)?;
        a.rows3().ok_or_else(|| LoadError::Parse {
            path: self.path.clone(),
            at: Location::Item(format!("member {name}.npy")),
            message: format!("shape {:?} is not (N, 3)", a.shape),
        })
    }
}

/// The value of `'key':` in an NPY header dict.
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let k = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = header[k + key.len() + 2..]
        .trim_start()
        .strip_prefix(':')?
        .trim_start();
    if rest.starts_with('(') {
        let end = rest.find(')')?;
        Some(&rest[..=end])
    } else {
        let end = rest.find([',', '}']).unwrap_or(rest.len());
        Some(rest[..end].trim())
    }
}

fn half_to_f64(h: u16) -> f64 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let frac = (h & 0x3ff) as f64;
    match exp {
        0 => sign * frac * 2f64.powi(-24),
        31 if frac == 0.0 => sign * f64::INFINITY,
        31 => f64::NAN,
        e => sign * (1.0 + frac / 1024.0) * 2f64.powi(e - 15),
    }
}

/// Parses one `.npy` member into an [`NdArray`].
fn parse_array(path: &Path, name: &str, data: &[u8]) -> Result<NdArray, LoadError> {
    let err = |at: u64, message: String| LoadError::Parse {
        path: path.to_path_buf(),
        at: Location::Item(format!("member {name}.npy, byte {at}")),
        message,
    };
    if !data.starts_with(b"\x93NUMPY") || data.len() < 10 {
        return Err(err(0, "missing the \\x93NUMPY magic".into()));
    }
    let (hlen, hstart) = match data[6] {
        1 => (u16::from_le_bytes([data[8], data[9]]) as usize, 10usize),
        2 | 3 if data.len() >= 12 => (
            u32::from_le_bytes(data[8..12].try_into().expect("4 bytes")) as usize,
            12usize,
        ),
        v => return Err(err(6, format!("unsupported NPY version {v}"))),
    };
    let body = hstart + hlen;
    if data.len() < body {
        return Err(err(
            hstart as u64,
            format!("header needs {body} bytes, the member has {}", data.len()),
        ));
    }
    let header = std::str::from_utf8(&data[hstart..body])
        .map_err(|_| err(hstart as u64, "header is not text".into()))?;
    let descr = dict_value(header, "descr")
        .ok_or_else(|| err(hstart as u64, "header lacks 'descr'".into()))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if dict_value(header, "fortran_order") != Some("False") {
        return Err(err(
            hstart as u64,
            "only C-order arrays are supported".into(),
        ));
    }
    let shape_text = dict_value(header, "shape")
        .ok_or_else(|| err(hstart as u64, "header lacks 'shape'".into()))?;
    let shape: Vec<usize> = shape_text
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| err(hstart as u64, format!("bad shape {shape_text}")))?;
    let (order, kind, size) = {
        let mut ch = descr.chars();
        let order = ch.next().unwrap_or('?');
        let kind = ch.next().unwrap_or('?');
        let size: usize = ch
            .as_str()
            .parse()
            .map_err(|_| err(hstart as u64, format!("unsupported dtype {descr:?}")))?;
        (order, kind, size)
    };
    let big = match order {
        '<' | '|' | '=' => false,
        '>' => true,
        _ => return Err(err(hstart as u64, format!("unsupported dtype {descr:?}"))),
    };
    let ok = matches!(
        (kind, size),
        ('f', 2 | 4 | 8) | ('i' | 'u', 1 | 2 | 4 | 8) | ('b', 1)
    );
    if !ok {
        return Err(err(
            hstart as u64,
            format!("dtype {descr:?} is not numeric"),
        ));
    }
    let count: usize = shape.iter().product();
    let needed = count.checked_mul(size).and_then(|n| n.checked_add(body));
    if needed.is_none_or(|n| data.len() < n) {
        return Err(err(
            body as u64,
            format!(
                "{count} values of {size} bytes do not fit in {} bytes",
                data.len() - body
            ),
        ));
    }
    let mut values = Vec::with_capacity(count);
    for i in 0..count {
        let mut b = [0u8; 8];
        let src = &data[body + i * size..body + (i + 1) * size];
        if big {
            for (k, &x) in src.iter().rev().enumerate() {
                b[k] = x;
            }
        } else {
            b[..size].copy_from_slice(src);
        }
        let v = match (kind, size) {
            ('f', 2) => half_to_f64(u16::from_le_bytes([b[0], b[1]])),
            ('f', 4) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            ('f', 8) => f64::from_le_bytes(b),
            ('i', 1) => b[0] as i8 as f64,
            ('i', 2) => i16::from_le_bytes([b[0], b[1]]) as f64,
            ('i', 4) => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            ('i', 8) => i64::from_le_bytes(b) as f64,
            ('u', 1) | ('b', 1) => b[0] as f64,
            ('u', 2) => u16::from_le_bytes([b[0], b[1]]) as f64,
            ('u', 4) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            _ => u64::from_le_bytes(b) as f64,
        };
        values.push(v);
    }
    Ok(NdArray {
        shape,
        data: values,
    })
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
            e.contains("a.npz") && e.contains("member s.npy") && e.contains("not numeric"),
            "{e}"
        );
        let e = z.array("q").unwrap_err().to_string();
        assert!(e.contains("no such array"), "{e}");
        assert!(z.rows3("n").is_err());
        std::fs::write(&p, b"not a zip").unwrap();
        assert!(Npz::open(&p).unwrap_err().to_string().contains("not a zip"));
    }

    #[test]
    fn half_floats() {
        assert_eq!(half_to_f64(0x3c00), 1.0);
        assert_eq!(half_to_f64(0xc000), -2.0);
        assert_eq!(half_to_f64(0x0001), 2f64.powi(-24));
    }
}
