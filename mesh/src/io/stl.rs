//! STL reader (binary and ASCII).
//!
//! STL stores every facet with its own three corners; there is no shared vertex in the format. The
//! output keeps that: facet `i` becomes vertices `3i, 3i+1, 3i+2` and triangle `[3i, 3i+1, 3i+2]`,
//! corners in file order, stored normals ignored. Nothing is welded (`vertices_welded = false` and a
//! warning in the report) because welding is a choice for the caller (stl_io's `read_stl` welds
//! exactly-equal positions on read, which is why it is not used). Coordinates are f32 in binary STL
//! and are widened exactly.

use std::path::Path;

use super::{finish_mesh, read_all, Format, LoadError, LoadReport, Loaded, Location};
use crate::Mesh;

pub(crate) fn load(path: &Path) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    parse(path, &data)
}

pub(crate) fn parse(path: &Path, data: &[u8]) -> Result<Loaded, LoadError> {
    let binary_size_matches = data.len() >= 84 && {
        let n = u32::from_le_bytes(data[80..84].try_into().expect("4 bytes")) as u64;
        84 + 50 * n == data.len() as u64
    };
    // Binary headers may start with "solid" too; ASCII STL is text from the first byte on.
    let head = &data[..data.len().min(512)];
    let looks_ascii = data.trim_ascii_start().starts_with(b"solid")
        && head.iter().all(|&b| b.is_ascii_graphic() || b.is_ascii_whitespace());
    // A UTF-8 byte-order mark before `solid` (some Windows exporters) is skipped; line numbers
    // are unaffected.
    let bom_ascii = !binary_size_matches && data.starts_with(b"\xEF\xBB\xBF") && {
        let rest = &data[3..];
        rest.trim_ascii_start().starts_with(b"solid") && rest[..rest.len().min(512)].iter().all(|&b| b.is_ascii_graphic() || b.is_ascii_whitespace())
    };
    let mut loaded = if bom_ascii {
        parse_ascii(path, &data[3..])?
    } else if !binary_size_matches && looks_ascii {
        parse_ascii(path, data)?
    } else {
        parse_binary(path, data)?
    };
    loaded.report.warnings.push(
        "STL facets keep their own corners (3 vertices per facet, not welded); weld before topology checks".into(),
    );
    Ok(loaded)
}

fn parse_binary(path: &Path, data: &[u8]) -> Result<Loaded, LoadError> {
    if data.len() < 84 {
        return Err(LoadError::Truncated {
            path: path.to_path_buf(),
            at_byte: 0,
            what: "binary STL header (80 bytes + u32 facet count)".into(),
            needed: 84,
            available: data.len() as u64,
        });
    }
    let n = u32::from_le_bytes(data[80..84].try_into().expect("4 bytes")) as u64;
    let needed = 84 + 50 * n;
    if (data.len() as u64) < needed {
        let complete = (data.len() as u64 - 84) / 50;
        return Err(LoadError::Truncated {
            path: path.to_path_buf(),
            at_byte: 84 + 50 * complete,
            what: format!("{n} facets (header count; facet {complete} is incomplete)"),
            needed,
            available: data.len() as u64,
        });
    }
    if n == 0 {
        return Err(LoadError::NoGeometry { path: path.to_path_buf(), reason: "binary STL with 0 facets".into() });
    }
    let mut report = LoadReport::new(Format::Stl);
    let extra = data.len() as u64 - needed;
    // Room for whole facets after the counted ones means the header count is wrong and geometry
    // would be silently dropped: an error. Less than one facet of trailing bytes is padding.
    if extra >= 50 {
        return Err(LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Byte(80),
            message: format!("facet count {n} in the header leaves {extra} bytes ({} facets) unread after the last facet", extra / 50),
        });
    }
    if extra > 0 {
        report.warnings.push(format!("{extra} bytes after the last facet ignored"));
    }
    let mut positions = Vec::with_capacity(3 * n as usize);
    let mut faces = Vec::with_capacity(n as usize);
    for i in 0..n as usize {
        let rec = &data[84 + 50 * i..84 + 50 * (i + 1)];
        for c in 0..3 {
            let mut p = [0.0f64; 3];
            for (k, pk) in p.iter_mut().enumerate() {
                let o = 12 + 12 * c + 4 * k;
                let v = f32::from_le_bytes(rec[o..o + 4].try_into().expect("4 bytes"));
                if !v.is_finite() {
                    return Err(LoadError::NonFinite {
                        path: path.to_path_buf(),
                        at: Location::Byte((84 + 50 * i + o) as u64),
                        value: v.to_string(),
                    });
                }
                *pk = v as f64;
            }
            positions.push(p);
        }
        let b = 3 * i as u32;
        faces.push([b, b + 1, b + 2]);
    }
    report.faces_read = n as usize;
    report.vertices_read = positions.len();
    Ok(finish_mesh(Mesh::new(positions, faces), report))
}

fn parse_ascii(path: &Path, data: &[u8]) -> Result<Loaded, LoadError> {
    let perr = |line: u64, message: String| LoadError::Parse { path: path.to_path_buf(), at: Location::Line(line), message };
    let mut report = LoadReport::new(Format::Stl);
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    // State: inside a facet, the index of its first corner.
    let mut facet_start: Option<(usize, u64)> = None;
    let mut in_solid = false;
    let mut last_line = 0u64;
    for (i, raw) in data.split(|&b| b == b'\n').enumerate() {
        let line_no = i as u64 + 1;
        last_line = line_no;
        let text = std::str::from_utf8(raw).map_err(|_| perr(line_no, "line is not text".into()))?;
        let mut t = text.split_ascii_whitespace();
        let Some(kw) = t.next() else { continue };
        match kw {
            "solid" if !in_solid && facet_start.is_none() => in_solid = true,
            "endsolid" if in_solid && facet_start.is_none() => in_solid = false,
            "facet" if in_solid && facet_start.is_none() => facet_start = Some((positions.len(), line_no)),
            "outer" | "endloop" if facet_start.is_some() => {}
            "vertex" if facet_start.is_some() => {
                let mut p = [0.0f64; 3];
                for pk in &mut p {
                    let tok = t.next().ok_or_else(|| perr(line_no, "vertex needs 3 coordinates".into()))?;
                    let v: f64 = tok.parse().map_err(|_| perr(line_no, format!("coordinate {tok:?} is not a number")))?;
                    if !v.is_finite() {
                        return Err(LoadError::NonFinite {
                            path: path.to_path_buf(),
                            at: Location::Line(line_no),
                            value: tok.to_string(),
                        });
                    }
                    *pk = v;
                }
                positions.push(p);
            }
            "endfacet" if facet_start.is_some() => {
                let (first, fl) = facet_start.take().expect("checked");
                let k = positions.len() - first;
                if k < 3 {
                    return Err(perr(fl, format!("facet has {k} vertices, needs 3")));
                }
                if k > 3 {
                    report.polygons_triangulated += 1;
                }
                report.faces_read += 1;
                let f0 = u32::try_from(first).map_err(|_| perr(line_no, "more than u32::MAX vertices".into()))?;
                for j in 1..k as u32 - 1 {
                    faces.push([f0, f0 + j, f0 + j + 1]);
                }
            }
            other => return Err(perr(line_no, format!("unexpected {other:?} in ASCII STL"))),
        }
    }
    if let Some((_, fl)) = facet_start {
        return Err(perr(fl, format!("facet not closed before end of file (line {last_line})")));
    }
    if in_solid {
        report.warnings.push("ASCII STL ends without `endsolid`".into());
    }
    if faces.is_empty() {
        return Err(LoadError::NoGeometry { path: path.to_path_buf(), reason: "ASCII STL without facets".into() });
    }
    report.vertices_read = positions.len();
    Ok(finish_mesh(Mesh::new(positions, faces), report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Geometry;

    #[test]
    fn ascii_facets_keep_own_corners() {
        let s = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
                 facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let l = parse(Path::new("a.stl"), s.as_bytes()).unwrap();
        let Geometry::Mesh(m) = l.geometry else { panic!() };
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.faces, vec![[0, 1, 2], [3, 4, 5]]);
        assert!(!l.report.vertices_welded);
    }

    #[test]
    fn binary_header_starting_with_solid_is_binary() {
        let mut d = b"solid but actually binary".to_vec();
        d.resize(80, b' ');
        d.extend_from_slice(&1u32.to_le_bytes());
        d.extend_from_slice(&[0u8; 12]);
        for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            d.extend_from_slice(&v.to_le_bytes());
        }
        d.extend_from_slice(&[0, 0]);
        let l = parse(Path::new("b.stl"), &d).unwrap();
        assert_eq!(l.report.triangles, 1);
    }
}
