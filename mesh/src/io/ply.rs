//! PLY reader (ASCII, binary little and big endian).
//!
//! Own reader rather than ply-rs 0.1.3: ply-rs materialises every element as a
//! `LinkedHashMap<String, Property>` (an allocation and a hash map per vertex and per face, several
//! hundred bytes each), reports no line numbers or byte offsets, and leaves index validation to the
//! caller. The format is small: a text header, then elements in header order. Only the `vertex`
//! element (x, y, z of any scalar type) and the `face` element (`vertex_indices` or `vertex_index`
//! list) are used; every other element and property is skipped with its size honoured. Polygons are
//! fan-triangulated; a file without faces loads as `Geometry::Points`.

use std::path::Path;

use super::{finish_mesh, read_all, Format, LoadError, LoadReport, Loaded, Location};
use crate::{Geometry, Mesh, PointCloud};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
    /// Decodes one value from exactly `self.size()` bytes.
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let a = b.try_into().expect("slice sized by caller");
                (if big { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16),
            Scalar::U16 => num!(u16),
            Scalar::I32 => num!(i32),
            Scalar::U32 => num!(u32),
            Scalar::F32 => num!(f32),
            Scalar::F64 => num!(f64),
        }
    }
}

#[derive(Debug)]
enum PropKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: PropKind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { big: bool },
}

/// Which properties of vertex/face a reader keeps.
struct Roles {
    xyz: [usize; 3],
    face_list: Option<usize>,
}

pub(crate) fn load(path: &Path) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    parse(path, &data)
}

pub(crate) fn parse(path: &Path, data: &[u8]) -> Result<Loaded, LoadError> {
    let p = path.to_path_buf();
    let perr = |at: Location, message: String| LoadError::Parse { path: p.clone(), at, message };
    // A UTF-8 byte-order mark before the magic is skipped (byte offsets stay the file's).
    let bom = if data.starts_with(b"\xEF\xBB\xBF") { 3 } else { 0 };
    if !data[bom..].starts_with(b"ply") {
        return Err(LoadError::NotAMesh {
            path: path.to_path_buf(),
            format: Format::Ply,
            reason: "does not start with the `ply` magic line".into(),
        });
    }
    // Header: text lines up to and including `end_header`.
    let mut pos = bom;
    let mut line_no = 0u64;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let body_start;
    loop {
        let Some(nl) = data[pos..].iter().position(|&b| b == b'\n') else {
            return Err(LoadError::Truncated {
                path: path.to_path_buf(),
                at_byte: data.len() as u64,
                what: "PLY header (no end_header line)".into(),
                needed: data.len() as u64 + 1,
                available: data.len() as u64,
            });
        };
        line_no += 1;
        let raw = &data[pos..pos + nl];
        pos += nl + 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| perr(Location::Line(line_no), "header line is not text".into()))?
            .trim();
        let mut t = line.split_ascii_whitespace();
        match t.next() {
            None => {}
            Some("ply") if line_no == 1 => {}
            Some("comment") | Some("obj_info") => {}
            Some("format") => {
                encoding = Some(match (t.next(), t.next()) {
                    (Some("ascii"), Some("1.0")) => Encoding::Ascii,
                    (Some("binary_little_endian"), Some("1.0")) => Encoding::Binary { big: false },
                    (Some("binary_big_endian"), Some("1.0")) => Encoding::Binary { big: true },
                    _ => return Err(perr(Location::Line(line_no), format!("unsupported format line {line:?}"))),
                })
            }
            Some("element") => {
                let (Some(name), Some(count)) = (t.next(), t.next().and_then(|c| c.parse::<u64>().ok())) else {
                    return Err(perr(Location::Line(line_no), format!("bad element line {line:?}")));
                };
                elements.push(Element { name: name.to_string(), count, props: Vec::new() });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(perr(Location::Line(line_no), "property before any element".into()));
                };
                let bad = || perr(Location::Line(line_no), format!("bad property line {line:?}"));
                let kind = match t.next() {
                    Some("list") => {
                        let count = t.next().and_then(Scalar::parse).ok_or_else(bad)?;
                        let item = t.next().and_then(Scalar::parse).ok_or_else(bad)?;
                        if !count.is_integer() {
                            return Err(bad());
                        }
                        PropKind::List { count, item }
                    }
                    Some(ty) => PropKind::Scalar(Scalar::parse(ty).ok_or_else(bad)?),
                    None => return Err(bad()),
                };
                let name = t.next().ok_or_else(bad)?.to_string();
                el.props.push(Property { name, kind });
            }
            Some("end_header") => {
                body_start = pos;
                break;
            }
            Some(_) => return Err(perr(Location::Line(line_no), format!("unknown header line {line:?}"))),
        }
    }
    let Some(encoding) = encoding else {
        return Err(perr(Location::Line(line_no), "header has no format line".into()));
    };
    let Some(vi) = elements.iter().position(|e| e.name == "vertex") else {
        return Err(LoadError::NoGeometry { path: path.to_path_buf(), reason: "no vertex element".into() });
    };
    let find = |e: &Element, n: &str| e.props.iter().position(|q| q.name == n && matches!(q.kind, PropKind::Scalar(_)));
    let ve = &elements[vi];
    let (Some(x), Some(y), Some(z)) = (find(ve, "x"), find(ve, "y"), find(ve, "z")) else {
        return Err(perr(Location::Line(line_no), "vertex element lacks scalar x, y, z properties".into()));
    };
    let fi = elements.iter().position(|e| e.name == "face");
    let face_list = fi.map(|fi| {
        let fe = &elements[fi];
        let is_list = |q: &&Property| matches!(q.kind, PropKind::List { item, .. } if item.is_integer());
        fe.props
            .iter()
            .position(|q| (q.name == "vertex_indices" || q.name == "vertex_index") && is_list(&q))
            .or_else(|| fe.props.iter().position(|q| is_list(&q)))
    });
    if let Some(None) = face_list {
        return Err(perr(Location::Line(line_no), "face element has no integer list of vertex indices".into()));
    }
    let roles = Roles { xyz: [x, y, z], face_list: face_list.flatten() };
    let vcount = ve.count;
    if vcount > u32::MAX as u64 {
        return Err(perr(Location::Line(line_no), format!("{vcount} vertices exceed u32 indices")));
    }
    // Capacity from the header is capped by what the file could possibly hold, so a lying header
    // cannot make us allocate gigabytes.
    let body_len = (data.len() - body_start) as u64;
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(vcount.min(body_len / 3) as usize);
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut report = LoadReport::new(Format::Ply);
    let mut sink = Sink { positions: &mut positions, faces: &mut faces, report: &mut report, vcount, path };

    match encoding {
        Encoding::Ascii => read_ascii(path, data, body_start, line_no, &elements, vi, fi, &roles, &mut sink)?,
        Encoding::Binary { big } => read_binary(path, data, body_start, big, &elements, vi, fi, &roles, &mut sink)?,
    }
    for e in &elements {
        if e.name != "vertex" && e.name != "face" && e.count > 0 {
            report.warnings.push(format!("element {:?} ({} items) ignored", e.name, e.count));
        }
    }
    report.vertices_read = positions.len();
    if positions.is_empty() {
        return Err(LoadError::NoGeometry { path: path.to_path_buf(), reason: "vertex element is empty".into() });
    }
    if faces.is_empty() {
        return Ok(Loaded { geometry: Geometry::Points(PointCloud { points: positions }), report });
    }
    Ok(finish_mesh(Mesh::new(positions, faces), report))
}

struct Sink<'a> {
    positions: &'a mut Vec<[f64; 3]>,
    faces: &'a mut Vec<[u32; 3]>,
    report: &'a mut LoadReport,
    vcount: u64,
    path: &'a Path,
}

impl Sink<'_> {
    fn vertex(&mut self, xyz: [f64; 3], at: impl Fn() -> Location) -> Result<(), LoadError> {
        if let Some(c) = xyz.iter().find(|c| !c.is_finite()) {
            return Err(LoadError::NonFinite { path: self.path.to_path_buf(), at: at(), value: c.to_string() });
        }
        self.positions.push(xyz);
        Ok(())
    }
    fn face(&mut self, corners: &[f64], at: impl Fn() -> Location) -> Result<(), LoadError> {
        if corners.len() < 3 {
            return Err(LoadError::Parse {
                path: self.path.to_path_buf(),
                at: at(),
                message: format!("face has {} corners, needs at least 3", corners.len()),
            });
        }
        for &c in corners {
            if c < 0.0 || c >= self.vcount as f64 {
                return Err(LoadError::IndexOutOfRange {
                    path: self.path.to_path_buf(),
                    at: at(),
                    index: c as i64,
                    count: self.vcount,
                });
            }
        }
        self.report.faces_read += 1;
        if corners.len() > 3 {
            self.report.polygons_triangulated += 1;
        }
        let c0 = corners[0] as u32;
        for i in 1..corners.len() - 1 {
            self.faces.push([c0, corners[i] as u32, corners[i + 1] as u32]);
        }
        Ok(())
    }
}

#[allow(clippy::too_many_arguments)]
fn read_ascii(
    path: &Path,
    data: &[u8],
    start: usize,
    header_lines: u64,
    elements: &[Element],
    vi: usize,
    fi: Option<usize>,
    roles: &Roles,
    sink: &mut Sink,
) -> Result<(), LoadError> {
    let mut lines = data[start..].split(|&b| b == b'\n').enumerate().map(|(i, l)| (header_lines + 1 + i as u64, l));
    let mut values: Vec<f64> = Vec::with_capacity(16);
    let mut corners: Vec<f64> = Vec::with_capacity(8);
    let perr = |line: u64, message: String| LoadError::Parse { path: path.to_path_buf(), at: Location::Line(line), message };
    for (ei, el) in elements.iter().enumerate() {
        for _ in 0..el.count {
            // One element instance per line; blank lines are tolerated.
            let (line_no, line) = loop {
                match lines.next() {
                    Some((n, l)) if l.iter().all(|b| b.is_ascii_whitespace()) => {
                        let _ = n;
                        continue;
                    }
                    Some(x) => break x,
                    None => {
                        return Err(LoadError::Truncated {
                            path: path.to_path_buf(),
                            at_byte: data.len() as u64,
                            what: format!("{} more {:?} lines", el.count, el.name),
                            needed: data.len() as u64 + 1,
                            available: data.len() as u64,
                        })
                    }
                }
            };
            let text = std::str::from_utf8(line).map_err(|_| perr(line_no, "line is not text".into()))?;
            let mut toks = text.split_ascii_whitespace();
            let mut next_num = |what: &str| -> Result<f64, LoadError> {
                let t = toks.next().ok_or_else(|| perr(line_no, format!("missing {what}")))?;
                t.parse::<f64>().map_err(|_| perr(line_no, format!("{what} {t:?} is not a number")))
            };
            values.clear();
            corners.clear();
            for (pi, prop) in el.props.iter().enumerate() {
                match prop.kind {
                    PropKind::Scalar(_) => values.push(next_num(&prop.name)?),
                    PropKind::List { .. } => {
                        values.push(f64::NAN);
                        let n = next_num("list length")?;
                        if n < 0.0 || n.fract() != 0.0 {
                            return Err(perr(line_no, format!("bad list length {n}")));
                        }
                        let keep = Some(ei) == fi && roles.face_list == Some(pi);
                        for _ in 0..n as u64 {
                            let v = next_num(&prop.name)?;
                            if keep {
                                if v.fract() != 0.0 {
                                    return Err(perr(line_no, format!("vertex index {v} is not an integer")));
                                }
                                corners.push(v);
                            }
                        }
                    }
                }
            }
            if ei == vi {
                sink.vertex(roles.xyz.map(|k| values[k]), || Location::Line(line_no))?;
            } else if Some(ei) == fi {
                sink.face(&corners, || Location::Line(line_no))?;
            }
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn read_binary(
    path: &Path,
    data: &[u8],
    start: usize,
    big: bool,
    elements: &[Element],
    vi: usize,
    fi: Option<usize>,
    roles: &Roles,
    sink: &mut Sink,
) -> Result<(), LoadError> {
    let mut off = start;
    let take = |off: &mut usize, n: usize, what: &str| -> Result<std::ops::Range<usize>, LoadError> {
        if data.len() - *off < n {
            return Err(LoadError::Truncated {
                path: path.to_path_buf(),
                at_byte: *off as u64,
                what: what.to_string(),
                needed: n as u64,
                available: (data.len() - *off) as u64,
            });
        }
        let r = *off..*off + n;
        *off += n;
        Ok(r)
    };
    let mut values: Vec<f64> = Vec::with_capacity(16);
    let mut corners: Vec<f64> = Vec::with_capacity(8);
    for (ei, el) in elements.iter().enumerate() {
        // Fixed-size elements (no lists) that we do not use are skipped in one step.
        let fixed: Option<usize> = el
            .props
            .iter()
            .map(|p| match p.kind {
                PropKind::Scalar(s) => Some(s.size()),
                PropKind::List { .. } => None,
            })
            .sum();
        if ei != vi && Some(ei) != fi {
            if let Some(sz) = fixed {
                let total = (sz as u64).saturating_mul(el.count);
                take(&mut off, usize::try_from(total).unwrap_or(usize::MAX), &format!("element {:?}", el.name))?;
                continue;
            }
        }
        for _ in 0..el.count {
            let item_start = off as u64;
            values.clear();
            corners.clear();
            for (pi, prop) in el.props.iter().enumerate() {
                match prop.kind {
                    PropKind::Scalar(s) => {
                        let r = take(&mut off, s.size(), &format!("{} property {:?}", el.name, prop.name))?;
                        values.push(s.decode(&data[r], big));
                    }
                    PropKind::List { count, item } => {
                        values.push(f64::NAN);
                        let r = take(&mut off, count.size(), &format!("{} list length", el.name))?;
                        let n = count.decode(&data[r], big);
                        if n < 0.0 {
                            return Err(LoadError::Parse {
                                path: path.to_path_buf(),
                                at: Location::Byte(item_start),
                                message: format!("negative list length {n}"),
                            });
                        }
                        let n = n as usize;
                        let r = take(&mut off, n.saturating_mul(item.size()), &format!("{} list of {n}", el.name))?;
                        if Some(ei) == fi && roles.face_list == Some(pi) {
                            corners.extend(data[r].chunks_exact(item.size()).map(|c| item.decode(c, big)));
                        }
                    }
                }
            }
            if ei == vi {
                sink.vertex(roles.xyz.map(|k| values[k]), || Location::Byte(item_start))?;
            } else if Some(ei) == fi {
                sink.face(&corners, || Location::Byte(item_start))?;
            }
        }
    }
    if off < data.len() {
        sink.report.warnings.push(format!("{} bytes after the last element ignored", data.len() - off));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_quad_is_fanned_and_extra_props_skipped() {
        let s = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
                 property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
                 0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3\n";
        let l = parse(Path::new("q.ply"), s.as_bytes()).unwrap();
        let Geometry::Mesh(m) = l.geometry else { panic!() };
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(l.report.polygons_triangulated, 1);
    }

    #[test]
    fn binary_big_endian_matches_values() {
        let mut d = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n\
                      property double z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
            .to_vec();
        for v in [[0.1, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, -2.5]] {
            for c in v {
                d.extend_from_slice(&f64::to_be_bytes(c));
            }
        }
        d.push(3);
        for i in [0u32, 1, 2] {
            d.extend_from_slice(&i.to_be_bytes());
        }
        let l = parse(Path::new("b.ply"), &d).unwrap();
        let Geometry::Mesh(m) = l.geometry else { panic!() };
        assert_eq!(m.positions, vec![[0.1, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, -2.5]]);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
    }
}
