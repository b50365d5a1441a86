//! `.npy` reader for point arrays: float16, float32 or float64, shape `(N, 3..9)`, C order (NPY
//! format 1.0–3.0). The first three columns are x y z; further columns (normals, colours: the
//! (N, 6) float16 clouds of MeshAnything's examples) are ignored and counted in
//! `LoadReport::ignored_columns`. Both byte orders are accepted (`<` and `>`); anything else is
//! refused with a parse error naming the byte offset. The header reader and element decoding
//! ([`header`], [`values`]) serve every numeric dtype: `.npz` archives read their members with
//! them (see `npz.rs`), as points or as arrays of any shape.

use std::path::Path;

use super::{read_all, Format, LoadError, LoadReport, Loaded, Location};
use crate::{Geometry, PointCloud};

pub(crate) fn load(path: &Path) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    parse(path, &data)
}

/// The value of `'key':` in the header dict, up to the next top-level comma or closing brace.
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

/// An element type numpy writes: kind `f` (float16/32/64), `i` / `u` (signed / unsigned integers
/// of 1–8 bytes) or `b` (bool), with its byte order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Dtype {
    pub kind: char,
    /// Bytes per element.
    pub size: usize,
    pub big_endian: bool,
}

impl Dtype {
    /// From a `descr` such as `<f4`, `>i8`, `|b1`. `|` and `=` are numpy's "not applicable" and
    /// "native" orders; native is little-endian on every platform numpy files come from in practice.
    fn parse(descr: &str) -> Option<Dtype> {
        let mut ch = descr.chars();
        let big_endian = match ch.next()? {
            '<' | '|' | '=' => false,
            '>' => true,
            _ => return None,
        };
        let kind = ch.next()?;
        let size: usize = ch.as_str().parse().ok()?;
        matches!((kind, size), ('f', 2 | 4 | 8) | ('i' | 'u', 1 | 2 | 4 | 8) | ('b', 1)).then_some(Dtype { kind, size, big_endian })
    }

    pub fn is_float(&self) -> bool {
        self.kind == 'f'
    }

    /// The element in `b` (exactly `size` bytes) widened to f64 (float16 exactly; integers above
    /// 2^53 lose precision).
    pub fn read(&self, b: &[u8]) -> f64 {
        let mut le = [0u8; 8];
        if self.big_endian {
            for (k, &x) in b.iter().rev().enumerate() {
                le[k] = x;
            }
        } else {
            le[..b.len()].copy_from_slice(b);
        }
        let [b0, b1, b2, b3, ..] = le;
        match (self.kind, self.size) {
            ('f', 2) => half::f16::from_le_bytes([b0, b1]).to_f64(),
            ('f', 4) => f32::from_le_bytes([b0, b1, b2, b3]) as f64,
            ('f', _) => f64::from_le_bytes(le),
            ('i', 1) => b0 as i8 as f64,
            ('i', 2) => i16::from_le_bytes([b0, b1]) as f64,
            ('i', 4) => i32::from_le_bytes([b0, b1, b2, b3]) as f64,
            ('i', _) => i64::from_le_bytes(le) as f64,
            ('u', 1) | ('b', _) => b0 as f64,
            ('u', 2) => u16::from_le_bytes([b0, b1]) as f64,
            ('u', 4) => u32::from_le_bytes([b0, b1, b2, b3]) as f64,
            _ => u64::from_le_bytes(le) as f64,
        }
    }
}

/// A parsed NPY header: element type, shape, where the data starts.
pub(crate) struct Header {
    pub dtype: Dtype,
    /// The `descr` as written (for messages).
    pub descr: String,
    pub dims: Vec<u64>,
    /// Offset of the header dict (where header errors point).
    pub header_at: usize,
    /// Offset of the first element.
    pub body: usize,
    pub shape_text: String,
}

/// Reads the magic, version and header dict of any numeric array. Errors name `path` and a byte
/// offset.
pub(crate) fn header(path: &Path, data: &[u8]) -> Result<Header, LoadError> {
    let perr = |at: u64, message: String| LoadError::Parse {
        path: path.to_path_buf(),
        at: Location::Byte(at),
        message,
    };
    let trunc = |at: u64, what: &str, needed: u64| LoadError::Truncated {
        path: path.to_path_buf(),
        at_byte: at,
        what: what.to_string(),
        needed,
        available: data.len() as u64,
    };
    if !data.starts_with(b"\x93NUMPY") {
        return Err(LoadError::NotAMesh {
            path: path.to_path_buf(),
            format: Format::Npy,
            reason: "missing the \\x93NUMPY magic".into(),
        });
    }
    if data.len() < 10 {
        return Err(trunc(6, "NPY version and header length", 10));
    }
    let (hlen, hstart) = match data[6] {
        1 => (u16::from_le_bytes([data[8], data[9]]) as usize, 10usize),
        2 | 3 => {
            if data.len() < 12 {
                return Err(trunc(8, "NPY header length", 12));
            }
            (
                u32::from_le_bytes(data[8..12].try_into().expect("4 bytes")) as usize,
                12usize,
            )
        }
        v => return Err(perr(6, format!("unsupported NPY major version {v}"))),
    };
    let body = hstart + hlen;
    if data.len() < body {
        return Err(trunc(hstart as u64, "NPY header", body as u64));
    }
    let header = std::str::from_utf8(&data[hstart..body])
        .map_err(|_| perr(hstart as u64, "header is not text".into()))?;
    let descr = dict_value(header, "descr")
        .ok_or_else(|| perr(hstart as u64, "header lacks 'descr'".into()))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    let dtype = Dtype::parse(descr)
        .ok_or_else(|| perr(hstart as u64, format!("dtype {descr:?} is not numeric")))?;
    if dict_value(header, "fortran_order") != Some("False") {
        return Err(perr(
            hstart as u64,
            "only C-order arrays are supported (fortran_order must be False)".into(),
        ));
    }
    let shape = dict_value(header, "shape")
        .ok_or_else(|| perr(hstart as u64, "header lacks 'shape'".into()))?;
    let dims: Vec<u64> = shape
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<u64>())
        .collect::<Result<_, _>>()
        .map_err(|_| perr(hstart as u64, format!("bad shape {shape}")))?;
    Ok(Header {
        dtype,
        descr: descr.to_string(),
        dims,
        header_at: hstart,
        body,
        shape_text: shape.to_string(),
    })
}

/// Every element of a parsed header's array, in C order, widened to f64.
pub(crate) fn values(path: &Path, data: &[u8], h: &Header) -> Result<Vec<f64>, LoadError> {
    let size = h.dtype.size;
    let count = h.dims.iter().try_fold(1u64, |a, &d| a.checked_mul(d));
    let needed = count.and_then(|c| c.checked_mul(size as u64)).and_then(|n| n.checked_add(h.body as u64));
    let Some(needed) = needed.filter(|&n| (data.len() as u64) >= n) else {
        return Err(LoadError::Truncated {
            path: path.to_path_buf(),
            at_byte: h.body as u64,
            what: format!("{} array of {size}-byte {}", h.shape_text, if h.dtype.is_float() { "floats" } else { "values" }),
            needed: needed.unwrap_or(u64::MAX),
            available: data.len() as u64,
        });
    };
    Ok(data[h.body..needed as usize].chunks_exact(size).map(|b| h.dtype.read(b)).collect())
}

/// Whether an array of this shape is a point array (`(N, 3..=9)`).
pub(crate) fn is_point_shape(dims: &[u64]) -> bool {
    dims.len() == 2 && (3..=MAX_COLUMNS).contains(&dims[1])
}

/// Widest row accepted: x y z plus normals, colours or the like (MeshAnything's (N, 6) clouds).
const MAX_COLUMNS: u64 = 9;

pub(crate) fn parse(path: &Path, data: &[u8]) -> Result<Loaded, LoadError> {
    let h = header(path, data)?;
    let mut loaded = points(path, data, &h)?;
    loaded.report.format = Format::Npy;
    Ok(loaded)
}

/// The points of a parsed header: first three columns of every row, the rest counted.
pub(crate) fn points(path: &Path, data: &[u8], h: &Header) -> Result<Loaded, LoadError> {
    let (size, body) = (h.dtype.size, h.body);
    if !h.dtype.is_float() {
        return Err(LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Byte(h.header_at as u64),
            message: format!("dtype {:?} is not float16/float32/float64", h.descr),
        });
    }
    if !is_point_shape(&h.dims) {
        return Err(LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Byte(body as u64),
            message: format!("shape {} is not (N, 3..{MAX_COLUMNS})", h.shape_text),
        });
    }
    let (n, cols) = (h.dims[0], h.dims[1] as usize);
    let needed = (body as u64).saturating_add(n.saturating_mul(cols as u64 * size as u64));
    if (data.len() as u64) < needed {
        return Err(LoadError::Truncated {
            path: path.to_path_buf(),
            at_byte: body as u64,
            what: format!("{n}x{cols} array of {size}-byte floats"),
            needed,
            available: data.len() as u64,
        });
    }
    if n == 0 {
        return Err(LoadError::NoGeometry {
            path: path.to_path_buf(),
            reason: "array has 0 rows".into(),
        });
    }
    let mut points = Vec::with_capacity(n as usize);
    for i in 0..n as usize {
        let mut p = [0.0f64; 3];
        for (k, pk) in p.iter_mut().enumerate() {
            let o = body + (cols * i + k) * size;
            let v = h.dtype.read(&data[o..o + size]);
            if !v.is_finite() {
                return Err(LoadError::NonFinite {
                    path: path.to_path_buf(),
                    at: Location::Byte(o as u64),
                    value: v.to_string(),
                });
            }
            *pk = v;
        }
        points.push(p);
    }
    let mut report = LoadReport::new(Format::Npy);
    report.vertices_read = points.len();
    report.ignored_columns = cols - 3;
    if (data.len() as u64) > needed {
        report.warnings.push(format!(
            "{} bytes after the array ignored",
            data.len() as u64 - needed
        ));
    }
    Ok(Loaded {
        geometry: Geometry::Points(PointCloud { points }),
        report,
    })
}

/// An NPY 1.0 file of `descr` and `shape` (header padded to 64 bytes) around `payload`, as numpy
/// writes it (the readers' tests build their inputs with it).
#[cfg(test)]
pub(crate) fn npy_bytes(descr: &str, shape: &str, payload: &[u8]) -> Vec<u8> {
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

#[cfg(test)]
mod tests {
    use super::npy_bytes as npy;
    use super::*;

    #[test]
    fn f8_points_and_bad_shapes() {
        let payload: Vec<u8> = [0.5f64, 1.0, 2.0, -1.0, 0.0, 3.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let l = parse(Path::new("p.npy"), &npy("<f8", "(2, 3)", &payload)).unwrap();
        assert_eq!(l.geometry.positions(), &[[0.5, 1.0, 2.0], [-1.0, 0.0, 3.0]]);
        assert!(matches!(
            parse(Path::new("p.npy"), &npy("<f8", "(3, 2)", &payload)),
            Err(LoadError::Parse { .. })
        ));
        assert!(matches!(
            parse(Path::new("p.npy"), &npy("<f8", "(6,)", &payload)),
            Err(LoadError::Parse { .. })
        ));
        assert!(matches!(
            parse(Path::new("p.npy"), &npy("<i4", "(2, 3)", &payload)),
            Err(LoadError::Parse { .. })
        ));
        assert!(matches!(
            parse(Path::new("p.npy"), &npy("<f8", "(3, 3)", &payload)),
            Err(LoadError::Truncated { .. })
        ));
    }

    #[test]
    fn f2_and_f4_wide_rows() {
        // (2, 6) float16: points + normals, as MeshAnything ships its conditions.
        let vals = [
            0.5f32, 1.0, 2.0, 0.0, 0.0, 1.0, -1.0, 0.25, 3.0, 1.0, 0.0, 0.0,
        ];
        let payload: Vec<u8> = vals
            .iter()
            .flat_map(|v| half::f16::from_f32(*v).to_le_bytes())
            .collect();
        let l = parse(Path::new("p.npy"), &npy("<f2", "(2, 6)", &payload)).unwrap();
        assert_eq!(
            l.geometry.positions(),
            &[[0.5, 1.0, 2.0], [-1.0, 0.25, 3.0]]
        );
        assert_eq!(l.report.ignored_columns, 3);
        let payload: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
        let l = parse(Path::new("p.npy"), &npy(">f4", "(3, 4)", &payload)).unwrap();
        assert_eq!(l.geometry.positions()[1], [0.0, 1.0, -1.0]);
        assert_eq!(l.report.ignored_columns, 1);
        assert!(matches!(
            parse(Path::new("p.npy"), &npy("<f2", "(2, 10)", &payload)),
            Err(LoadError::Parse { .. })
        ));
        let e = parse(Path::new("p.npy"), &npy("<f2", "(7, 6)", &payload)).unwrap_err();
        assert_eq!(e.to_string(), "p.npy: truncated at byte 128: 7x6 array of 2-byte floats needs 212 bytes, the file has 176");
        let nan: Vec<u8> = [1.0f32, f32::NAN, 0.0]
            .iter()
            .flat_map(|v| half::f16::from_f32(*v).to_le_bytes())
            .collect();
        let e = parse(Path::new("p.npy"), &npy("<f2", "(1, 3)", &nan)).unwrap_err();
        assert_eq!(e.to_string(), "p.npy: byte 130: non-finite coordinate NaN");
    }
}
