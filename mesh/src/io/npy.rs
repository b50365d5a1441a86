//! `.npy` reader for point arrays: float16, float32 or float64, shape `(N, 3..9)`, C order (NPY
//! format 1.0–3.0). The first three columns are x y z; further columns (normals, colours: the
//! (N, 6) float16 clouds of MeshAnything's examples) are ignored and counted in
//! `LoadReport::ignored_columns`. Both byte orders are accepted (`<` and `>`); anything else is
//! refused with a parse error naming the byte offset. `.npz` archives reuse this (see `npz.rs`).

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

/// A parsed NPY header: element type, shape, where the data starts.
pub(crate) struct Header {
    /// Bytes per element (2, 4 or 8).
    pub size: usize,
    pub big_endian: bool,
    pub dims: Vec<u64>,
    /// Offset of the first element.
    pub body: usize,
    pub shape_text: String,
}

/// Reads the magic, version and header dict. Errors name `path` and a byte offset.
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
    // `|` and `=` are numpy's "not applicable" and "native" orders; native is little-endian on
    // every platform numpy files come from in practice.
    let (size, big_endian) = match descr {
        "<f2" | "=f2" | "|f2" => (2, false),
        ">f2" => (2, true),
        "<f4" | "=f4" => (4, false),
        ">f4" => (4, true),
        "<f8" | "=f8" => (8, false),
        ">f8" => (8, true),
        d => {
            return Err(perr(
                hstart as u64,
                format!("dtype {d:?} is not float16/float32/float64"),
            ))
        }
    };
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
        size,
        big_endian,
        dims,
        body,
        shape_text: shape.to_string(),
    })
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
    let (size, big, body) = (h.size, h.big_endian, h.body);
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
            let b = &data[o..o + size];
            let v = match size {
                2 => {
                    let a: [u8; 2] = b.try_into().expect("2 bytes");
                    (if big {
                        half::f16::from_be_bytes(a)
                    } else {
                        half::f16::from_le_bytes(a)
                    })
                    .to_f64()
                }
                4 => {
                    let a: [u8; 4] = b.try_into().expect("4 bytes");
                    (if big {
                        f32::from_be_bytes(a)
                    } else {
                        f32::from_le_bytes(a)
                    }) as f64
                }
                _ => {
                    let a: [u8; 8] = b.try_into().expect("8 bytes");
                    if big {
                        f64::from_be_bytes(a)
                    } else {
                        f64::from_le_bytes(a)
                    }
                }
            };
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

#[cfg(test)]
mod tests {
    use super::*;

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
