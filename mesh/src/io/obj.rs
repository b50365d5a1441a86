//! Wavefront OBJ reader: a streaming, single-pass parser of the `v` and `f` statements.
//!
//! Why not tobj (4.0.5, read and tested while writing this): with `single_index = false` it
//! re-numbers positions per model in first-use order and drops unreferenced ones, so a vertex shared
//! by two `g`/`o`/`usemtl` groups comes back as two vertices once the models are merged (fake
//! boundary edges, exactly what topology metrics must not see); it parses `l` polylines as faces and
//! expands 1- and 2-index faces into degenerate triangles; it divides positions by a `w` value; it
//! ignores unknown statements without a trace; it reports no line numbers; and it holds ~100 bytes
//! per face in its intermediate `Face` enum. Negative indices it does resolve correctly. This parser
//! keeps positions in file order with their file index, reads one line at a time into one reused
//! buffer, and holds only the output (24 bytes per vertex, 12 per triangle).

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use super::{finish_mesh, unreadable, Format, LoadError, LoadReport, Loaded, Location};
use crate::{Geometry, Mesh, PointCloud};

/// Statements that are valid OBJ but carry nothing a triangle mesh needs.
const IGNORED_KEYWORDS: &[&[u8]] = &[
    b"vt", b"vn", b"vp", b"o", b"g", b"s", b"mg", b"usemtl", b"mtllib", b"usemap", b"maplib", b"cstype",
    b"deg", b"bmat", b"step", b"curv", b"curv2", b"surf", b"parm", b"trim", b"hole", b"scrv", b"sp",
    b"end", b"con", b"bevel", b"c_interp", b"d_interp", b"lod", b"shadow_obj", b"trace_obj", b"ctech",
    b"stech", b"call", b"csh",
];

pub(crate) fn load(path: &Path) -> Result<Loaded, LoadError> {
    let file = File::open(path).map_err(|e| unreadable(path, &e))?;
    parse(path, BufReader::with_capacity(1 << 16, file))
}

struct Unknown {
    count: u64,
    first_line: u64,
    first_keyword: String,
}

pub(crate) fn parse<R: BufRead>(path: &Path, mut reader: R) -> Result<Loaded, LoadError> {
    let mut report = LoadReport::new(Format::Obj);
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut buf: Vec<u8> = Vec::with_capacity(256);
    let mut line_no: u64 = 0;
    // Positive indices may point forward (tobj and most readers allow it); they are checked
    // against the final vertex count, remembering the largest one and where it was.
    let mut max_forward: Option<(u64, u64)> = None;
    let mut unknown: Option<Unknown> = None;
    // The first unrecognised keyword that is not even an identifier (binary garbage, a stray
    // BOM mid-file, `v` glued to other bytes): skipping it could shift the vertex numbering.
    let mut garbled: Option<(u64, String)> = None;
    let mut w_warned = false;
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    let parse_err = |line: u64, message: String| LoadError::Parse {
        path: path.to_path_buf(),
        at: Location::Line(line),
        message,
    };

    loop {
        buf.clear();
        let n = reader.read_until(b'\n', &mut buf).map_err(|e| unreadable(path, &e))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let stmt_line = line_no;
        // A UTF-8 byte-order mark (written by some Windows tools) is not part of the first
        // statement; left in place it would hide the first `v` and shift every index after it.
        if line_no == 1 && buf.starts_with(b"\xEF\xBB\xBF") {
            buf.drain(..3);
        }
        // A trailing backslash continues the statement on the next line.
        while ends_with_continuation(&buf) {
            trim_newline(&mut buf);
            buf.pop();
            let more = reader.read_until(b'\n', &mut buf).map_err(|e| unreadable(path, &e))?;
            if more == 0 {
                break;
            }
            line_no += 1;
        }
        let content = match buf.iter().position(|&b| b == b'#') {
            Some(i) => &buf[..i],
            None => &buf[..],
        };
        let mut tokens = content.split(|b| b.is_ascii_whitespace()).filter(|t| !t.is_empty());
        let Some(keyword) = tokens.next() else { continue };
        match keyword {
            b"v" => {
                let mut xyz = [0.0f64; 3];
                let mut k = 0usize;
                let mut w = None;
                for tok in tokens {
                    let value = parse_f64(tok).ok_or_else(|| {
                        parse_err(stmt_line, format!("vertex coordinate {:?} is not a number", lossy(tok)))
                    })?;
                    if k < 3 {
                        if !value.is_finite() {
                            return Err(LoadError::NonFinite {
                                path: path.to_path_buf(),
                                at: Location::Line(stmt_line),
                                value: lossy(tok),
                            });
                        }
                        xyz[k] = value;
                    } else if k == 3 {
                        w = Some(value);
                    }
                    k += 1;
                }
                if k < 3 {
                    return Err(parse_err(stmt_line, format!("vertex has {k} coordinates, needs 3")));
                }
                if k == 4 && w != Some(1.0) && !w_warned {
                    w_warned = true;
                    report.warnings.push(format!(
                        "line {stmt_line}: vertex weight w = {} ignored (w is a curve weight in OBJ, not a divisor)",
                        w.unwrap_or(f64::NAN)
                    ));
                }
                positions.push(xyz);
            }
            b"f" | b"fo" => {
                corners.clear();
                let count = positions.len() as u64;
                for tok in tokens {
                    let raw = parse_vertex_ref(tok).ok_or_else(|| {
                        parse_err(stmt_line, format!("face corner {:?} is not v, v/vt, v//vn or v/vt/vn", lossy(tok)))
                    })?;
                    let index = resolve_index(raw, count).ok_or_else(|| LoadError::IndexOutOfRange {
                        path: path.to_path_buf(),
                        at: Location::Line(stmt_line),
                        index: raw,
                        count,
                    })?;
                    if index >= count && max_forward.is_none_or(|(m, _)| index > m) {
                        max_forward = Some((index, stmt_line));
                    }
                    // Vertex counts are capped at u32::MAX, so a larger index can never resolve.
                    let index = u32::try_from(index).map_err(|_| LoadError::IndexOutOfRange {
                        path: path.to_path_buf(),
                        at: Location::Line(stmt_line),
                        index: raw,
                        count,
                    })?;
                    corners.push(index);
                }
                if corners.len() < 3 {
                    return Err(parse_err(stmt_line, format!("face has {} corners, needs at least 3", corners.len())));
                }
                report.faces_read += 1;
                if corners.len() > 3 {
                    report.polygons_triangulated += 1;
                }
                for i in 1..corners.len() - 1 {
                    faces.push([corners[0], corners[i], corners[i + 1]]);
                }
            }
            b"l" | b"p" => report.non_triangle_primitives_skipped += 1,
            kw if IGNORED_KEYWORDS.contains(&kw) => {}
            kw => {
                if garbled.is_none() && !kw.iter().all(|&b| b.is_ascii_alphanumeric() || b == b'_') {
                    garbled = Some((stmt_line, lossy(&kw[..kw.len().min(40)])));
                }
                let u = unknown.get_or_insert_with(|| Unknown {
                    count: 0,
                    first_line: stmt_line,
                    first_keyword: lossy(&kw[..kw.len().min(40)]),
                });
                u.count += 1;
            }
        }
    }

    let count = positions.len() as u64;
    if let Some((index, line)) = max_forward {
        if index >= count {
            return Err(LoadError::IndexOutOfRange {
                path: path.to_path_buf(),
                at: Location::Line(line),
                index: index as i64 + 1,
                count,
            });
        }
    }
    if positions.len() > u32::MAX as usize {
        return Err(parse_err(line_no, "more than u32::MAX vertices".into()));
    }
    report.vertices_read = positions.len();
    if positions.is_empty() && faces.is_empty() {
        return Err(match unknown {
            Some(u) => LoadError::NotAMesh {
                path: path.to_path_buf(),
                format: Format::Obj,
                reason: format!(
                    "no vertex or face statements; {} unrecognised lines, the first at line {}: {:?}",
                    u.count, u.first_line, u.first_keyword
                ),
            },
            None => LoadError::NoGeometry { path: path.to_path_buf(), reason: "no vertices and no faces".into() },
        });
    }
    if let (Some((line, kw)), false) = (&garbled, positions.is_empty() && faces.is_empty()) {
        return Err(parse_err(
            *line,
            format!("statement {kw:?} is not an OBJ keyword; skipping it could change which vertices the faces use"),
        ));
    }
    if let Some(u) = unknown {
        report.warnings.push(format!(
            "{} lines with unrecognised statements ignored, the first at line {}: {:?}",
            u.count, u.first_line, u.first_keyword
        ));
    }
    if report.non_triangle_primitives_skipped > 0 {
        report.warnings.push(format!(
            "{} line/point elements (l, p) skipped",
            report.non_triangle_primitives_skipped
        ));
    }
    if faces.is_empty() {
        report.warnings.push("no faces: loaded as a point cloud".into());
        return Ok(Loaded { geometry: Geometry::Points(PointCloud { points: positions }), report });
    }
    Ok(finish_mesh(Mesh::new(positions, faces), report))
}

fn ends_with_continuation(buf: &[u8]) -> bool {
    let mut end = buf.len();
    while end > 0 && (buf[end - 1] == b'\n' || buf[end - 1] == b'\r') {
        end -= 1;
    }
    end > 0 && buf[end - 1] == b'\\'
}

fn trim_newline(buf: &mut Vec<u8>) {
    while matches!(buf.last(), Some(b'\n' | b'\r')) {
        buf.pop();
    }
}

fn lossy(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn parse_f64(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

fn parse_i64(tok: &[u8]) -> Option<i64> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

/// The position index of one face corner (`v`, `v/vt`, `v//vn`, `v/vt/vn`); texture and normal
/// indices must be integers when present but are otherwise ignored.
fn parse_vertex_ref(tok: &[u8]) -> Option<i64> {
    let mut parts = tok.split(|&b| b == b'/');
    let v = parse_i64(parts.next()?)?;
    let mut extra = 0;
    for p in parts {
        extra += 1;
        if extra > 2 || (!p.is_empty() && parse_i64(p).is_none()) {
            return None;
        }
    }
    Some(v)
}

/// 0-based index of an OBJ reference given `count` vertices so far; `None` for 0 or a negative
/// reference reaching before the first vertex.
fn resolve_index(raw: i64, count: u64) -> Option<u64> {
    match raw {
        0 => None,
        r if r > 0 => Some(r as u64 - 1),
        r => {
            let back = r.unsigned_abs();
            (back <= count).then(|| count - back)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_str(s: &str) -> Result<Loaded, LoadError> {
        parse(Path::new("t.obj"), s.as_bytes())
    }

    fn mesh(l: &Loaded) -> &Mesh {
        match &l.geometry {
            Geometry::Mesh(m) => m,
            _ => panic!("not a mesh"),
        }
    }

    #[test]
    fn negative_indices_resolve_against_vertices_so_far() {
        let l = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -2 -1\n").unwrap();
        assert_eq!(mesh(&l).faces, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn groups_share_vertices() {
        let l = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng a\nf 1 2 3\ng b\nf 2 4 3\n").unwrap();
        let m = mesh(&l);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn slash_forms_and_inline_comments() {
        let l = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1 2/1/1 3//1 # tri\n").unwrap();
        assert_eq!(mesh(&l).faces, vec![[0, 1, 2]]);
    }

    #[test]
    fn continuation_lines_join() {
        let l = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n 3\n").unwrap();
        assert_eq!(mesh(&l).faces, vec![[0, 1, 2]]);
        // Line numbers keep counting physical lines after a continuation.
        let e = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n 3\nf 1 2 x\n").unwrap_err();
        assert!(matches!(e, LoadError::Parse { at: Location::Line(6), .. }), "{e}");
    }

    #[test]
    fn zero_index_is_rejected() {
        let e = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").unwrap_err();
        assert!(matches!(e, LoadError::IndexOutOfRange { at: Location::Line(4), index: 0, .. }), "{e}");
    }
}
