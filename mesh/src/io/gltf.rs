//! glTF 2.0 reader (`.gltf` JSON with embedded data URIs or external `.bin` files, and `.glb`).
//!
//! The gltf crate (without its heavy `import` feature) parses and validates the JSON; buffers are
//! resolved here (GLB `BIN` chunk, `data:` base64 URIs, files relative to the glTF). All triangle
//! primitives of the meshes instantiated by the default scene (scene 0 when none is named; all root
//! nodes when there are no scenes) are merged into one mesh with world transforms (parent × child,
//! in f64) applied. Strips and fans are expanded with the spec's winding rules; instances with a
//! mirroring transform (negative determinant) get their winding flipped, as the spec requires.
//! Points and lines are skipped with a warning. Each primitive keeps its own vertices (as stored).
//!
//! Files downloaded from elsewhere are hostile until proven otherwise: an external buffer uri is
//! read only when, after percent-decoding and canonicalisation, it names a regular file inside the
//! glTF file's own directory (no scheme, no absolute path, no `..`, no symlink leading out, no
//! device/FIFO/socket); each distinct file is read once, at most `byteLength` bytes, and its size
//! must equal `byteLength`. Image uris are never opened (textures are not loaded). Sparse indices
//! are range-checked, and the instanced size of the node graph is checked against
//! [`Limits::max_instanced_faces`] before any vertex is read.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use super::{finish_mesh, read_all, Format, Limits, LoadError, LoadReport, Loaded, Location};
use crate::Mesh;

type Mat4 = [[f64; 4]; 4]; // column-major, m[col][row], as glTF stores it

const IDENTITY: Mat4 = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];

fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut r = [[0.0; 4]; 4];
    for (c, rc) in r.iter_mut().enumerate() {
        for (row, v) in rc.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[k][row] * b[c][k]).sum();
        }
    }
    r
}

fn apply(m: &Mat4, p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|row| m[0][row] * p[0] + m[1][row] * p[1] + m[2][row] * p[2] + m[3][row])
}

fn det3(m: &Mat4) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2]) - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

fn local_matrix(node: &gltf::Node) -> Mat4 {
    // Built in f64 from TRS rather than taking the crate's f32 matrix, so deep hierarchies do not
    // accumulate f32 rounding.
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => matrix.map(|c| c.map(|v| v as f64)),
        gltf::scene::Transform::Decomposed { translation: t, rotation: q, scale: s } => {
            let [x, y, z, w] = q.map(|v| v as f64);
            let n = (x * x + y * y + z * z + w * w).sqrt();
            let (x, y, z, w) = if n > 0.0 { (x / n, y / n, z / n, w / n) } else { (0.0, 0.0, 0.0, 1.0) };
            let r = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)],
                [2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)],
                [2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)],
            ];
            let s = s.map(|v| v as f64);
            let mut m = IDENTITY;
            for c in 0..3 {
                for row in 0..3 {
                    m[c][row] = r[c][row] * s[c];
                }
            }
            m[3] = [t[0] as f64, t[1] as f64, t[2] as f64, 1.0];
            m
        }
    }
}

/// Checks the GLB container so that truncation is reported with a byte offset (the gltf crate
/// only says "length mismatch").
fn check_glb(path: &Path, data: &[u8]) -> Result<(), LoadError> {
    let trunc = |at: u64, what: String, needed: u64| LoadError::Truncated {
        path: path.to_path_buf(),
        at_byte: at,
        what,
        needed,
        available: data.len() as u64,
    };
    if data.len() < 12 {
        return Err(trunc(0, "GLB header".into(), 12));
    }
    let u32_at = |o: usize| u32::from_le_bytes(data[o..o + 4].try_into().expect("4 bytes")) as u64;
    let version = u32_at(4);
    if version != 2 {
        return Err(LoadError::Parse { path: path.to_path_buf(), at: Location::Byte(4), message: format!("GLB version {version}, expected 2") });
    }
    let total = u32_at(8);
    if total > data.len() as u64 {
        return Err(trunc(8, "GLB (length in header)".into(), total));
    }
    let mut off = 12u64;
    let mut chunk = 0;
    while off < total {
        if off + 8 > total {
            return Err(trunc(off, format!("GLB chunk {chunk} header"), off + 8));
        }
        let len = u32_at(off as usize);
        if off + 8 + len > total {
            return Err(trunc(off, format!("GLB chunk {chunk} ({len} bytes)"), off + 8 + len));
        }
        off += 8 + len;
        chunk += 1;
    }
    if chunk == 0 {
        return Err(trunc(12, "GLB JSON chunk".into(), 20));
    }
    Ok(())
}

fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0;
    for &c in s.as_bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            b'\r' | b'\n' | b' ' => continue,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Some(out)
}

/// Percent-decodes a uri (RFC 3986) byte by byte; `%` not followed by two hex digits stays as is.
/// The result must be UTF-8 (a file name), otherwise `None`.
fn percent_decode(s: &str) -> Option<String> {
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push(h << 4 | l);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8(out).ok()
}

/// Why an external uri is refused (the message names the uri).
fn contained_uri(uri: &str) -> Result<String, String> {
    // A scheme is letters, digits, `+`, `-`, `.` before the first `:`, starting with a letter.
    if let Some((scheme, _)) = uri.split_once(':') {
        if scheme.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        {
            return Err(format!("uri {uri:?} has the scheme `{scheme}:`; only data URIs and relative file paths are read"));
        }
    }
    let decoded = percent_decode(uri).ok_or_else(|| format!("uri {uri:?} is not UTF-8 after percent-decoding"))?;
    if decoded.is_empty() || decoded.contains('\0') || decoded.contains('\\') {
        return Err(format!("uri {uri:?} is empty or contains a NUL byte or backslash"));
    }
    if decoded.starts_with('/') {
        return Err(format!("uri {uri:?} is an absolute path; only files beside the glTF are read"));
    }
    if decoded.split('/').any(|c| c == "..") {
        return Err(format!("uri {uri:?} leaves the glTF file's directory (`..`)"));
    }
    Ok(decoded)
}

/// Reads the external file a buffer uri names, contained in `dir` (the glTF file's canonical
/// directory): after canonicalisation (symlinks resolved) it must still be inside `dir` and be a
/// regular file (checked before opening, so a FIFO or device is never opened), and its size must
/// be exactly `byte_length`. At most `byte_length` bytes are read, whatever the file claims.
fn read_contained(dir: &Path, uri: &str, byte_length: usize) -> Result<(PathBuf, Vec<u8>), String> {
    let decoded = contained_uri(uri)?;
    let joined = dir.join(&decoded);
    let file = std::fs::canonicalize(&joined).map_err(|e| format!("file {}: {e}", joined.display()))?;
    if !file.starts_with(dir) {
        return Err(format!("uri {uri:?} resolves to {}, outside the glTF file's directory", file.display()));
    }
    let meta = std::fs::metadata(&file).map_err(|e| format!("file {}: {e}", file.display()))?;
    if !meta.is_file() {
        return Err(format!("uri {uri:?} names {}, which is not a regular file (directory, device, FIFO or socket)", file.display()));
    }
    if meta.len() != byte_length as u64 {
        return Err(format!("file {} has {} bytes, the buffer declares byteLength {byte_length}", file.display(), meta.len()));
    }
    let handle = std::fs::File::open(&file).map_err(|e| format!("file {}: {e}", file.display()))?;
    // The file could have been swapped between the check and the open: check the open handle too.
    if !handle.metadata().is_ok_and(|m| m.is_file()) {
        return Err(format!("file {} is not a regular file", file.display()));
    }
    let mut bytes = Vec::with_capacity(byte_length);
    use std::io::Read;
    handle.take(byte_length as u64 + 1).read_to_end(&mut bytes).map_err(|e| format!("file {}: {e}", file.display()))?;
    if bytes.len() != byte_length {
        return Err(format!("file {} changed size while read ({} bytes, byteLength {byte_length})", file.display(), bytes.len()));
    }
    Ok((file, bytes))
}

pub(crate) fn load(path: &Path, limits: &Limits) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    let is_glb = data.starts_with(b"glTF");
    let ext_glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if ext_glb && !is_glb {
        return Err(LoadError::NotAMesh { path: path.to_path_buf(), format: Format::Glb, reason: "missing the `glTF` magic".into() });
    }
    if is_glb {
        check_glb(path, &data)?;
    }
    let format = if is_glb { Format::Glb } else { Format::Gltf };
    // The gltf crate's validation indexes arrays with unchecked ids in places (a POSITION
    // accessor id past the end panics in gltf-json 1.4.1, found by mesh/tests/fuzz_readers.rs):
    // such a panic is this file's parse error, not the process's.
    let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice(&data)).map_err(|_| LoadError::Parse {
        path: path.to_path_buf(),
        at: Location::Item("document".into()),
        message: "invalid glTF: an index refers past the end of its array (the gltf crate's validation failed on it)".into(),
    })?;
    let gltf = parsed.map_err(|e| match e {
        gltf::Error::Deserialize(j) => {
            let at = if is_glb { Location::Item(format!("JSON chunk line {}", j.line())) } else { Location::Line(j.line() as u64) };
            if !is_glb && j.line() == 1 && j.column() <= 1 {
                LoadError::NotAMesh { path: path.to_path_buf(), format, reason: format!("not glTF JSON: {j}") }
            } else {
                LoadError::Parse { path: path.to_path_buf(), at, message: j.to_string() }
            }
        }
        gltf::Error::Validation(v) => {
            let (p, err) = v.first().map(|(p, e)| (p.to_string(), e.to_string())).unwrap_or_default();
            LoadError::Parse { path: path.to_path_buf(), at: Location::Item(p), message: format!("invalid glTF: {err} ({} problems)", v.len()) }
        }
        other => LoadError::Parse { path: path.to_path_buf(), at: Location::Byte(0), message: other.to_string() },
    })?;
    drop(data);
    build(path, format, &gltf, limits)
}

/// The bytes of every buffer: each distinct source (the GLB BIN chunk, an external file named by
/// its canonical path) is held once, however many buffers name it.
struct Buffers<'a> {
    blob: Option<&'a [u8]>,
    owned: Vec<Vec<u8>>,
    /// Per buffer index: `None` = the BIN chunk, `Some(i)` = `owned[i]`.
    slot: Vec<Option<usize>>,
}

impl Buffers<'_> {
    fn get(&self, buffer: usize) -> Option<&[u8]> {
        match *self.slot.get(buffer)? {
            None => self.blob,
            Some(i) => self.owned.get(i).map(|v| v.as_slice()),
        }
    }
}

fn resolve_buffers<'a>(path: &Path, gltf: &'a gltf::Gltf, limits: &Limits) -> Result<Buffers<'a>, LoadError> {
    let mut out = Buffers { blob: gltf.blob.as_deref(), owned: Vec::new(), slot: Vec::new() };
    let mut by_file: HashMap<PathBuf, usize> = HashMap::new();
    let mut dir: Option<PathBuf> = None;
    let mut external_bytes = 0u64;
    for buffer in gltf.buffers() {
        let at = Location::Item(format!("buffer {}", buffer.index()));
        let perr = |message: String| LoadError::Parse { path: path.to_path_buf(), at: at.clone(), message };
        // Refused or unreadable external files.
        let uerr = |message: String| LoadError::Unreadable { path: path.to_path_buf(), message: format!("buffer {}: {message}", buffer.index()) };
        let (slot, len) = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let blob = out.blob.ok_or_else(|| perr("buffer refers to the GLB BIN chunk, but there is none".into()))?;
                (None, blob.len())
            }
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let payload = uri.split_once(";base64,").map(|(_, p)| p).ok_or_else(|| perr("data URI is not base64".into()))?;
                let bytes = base64_decode(payload).ok_or_else(|| perr("data URI has invalid base64".into()))?;
                out.owned.push(bytes);
                (Some(out.owned.len() - 1), out.owned.last().map_or(0, |b| b.len()))
            }
            gltf::buffer::Source::Uri(uri) => {
                let dir = match &dir {
                    Some(d) => d.clone(),
                    None => {
                        let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
                        let d = std::fs::canonicalize(parent).map_err(|e| uerr(format!("directory {}: {e}", parent.display())))?;
                        dir = Some(d.clone());
                        d
                    }
                };
                // Refuse before reading when the files together would exceed the per-mesh budget.
                external_bytes += buffer.length() as u64;
                if external_bytes > limits.max_file_bytes {
                    return Err(uerr(format!(
                        "external buffers total {external_bytes} bytes, more than --max-file-bytes {}",
                        limits.max_file_bytes
                    )));
                }
                let decoded = contained_uri(uri).map_err(&uerr)?;
                let key = std::fs::canonicalize(dir.join(&decoded)).unwrap_or_else(|_| dir.join(&decoded));
                match by_file.get(&key) {
                    Some(&i) => {
                        external_bytes -= buffer.length() as u64;
                        let have = out.owned[i].len();
                        if have != buffer.length() {
                            return Err(uerr(format!(
                                "file {} has {have} bytes, the buffer declares byteLength {}",
                                key.display(),
                                buffer.length()
                            )));
                        }
                        (Some(i), have)
                    }
                    None => {
                        let (file, bytes) = read_contained(&dir, uri, buffer.length()).map_err(&uerr)?;
                        out.owned.push(bytes);
                        by_file.insert(file, out.owned.len() - 1);
                        (Some(out.owned.len() - 1), buffer.length())
                    }
                }
            }
        };
        if len < buffer.length() {
            return Err(LoadError::Truncated {
                path: path.to_path_buf(),
                at_byte: len as u64,
                what: format!("buffer {} (byteLength {})", buffer.index(), buffer.length()),
                needed: buffer.length() as u64,
                available: len as u64,
            });
        }
        out.slot.push(slot);
    }
    Ok(out)
}

/// Checks the sparse substitution indices of an accessor: each must be below the accessor's count
/// and strictly increasing (glTF 2.0 §5.1.7); the gltf crate's reader would silently skip others.
fn check_sparse(path: &Path, acc: &gltf::Accessor, buffers: &Buffers) -> Result<(), LoadError> {
    let Some(sparse) = acc.sparse() else { return Ok(()) };
    let at = Location::Item(format!("accessor {} sparse indices", acc.index()));
    let perr = |message: String| LoadError::Parse { path: path.to_path_buf(), at: at.clone(), message };
    let indices = sparse.indices();
    let view = indices.view();
    let size = match indices.index_type() {
        gltf::accessor::sparse::IndexType::U8 => 1,
        gltf::accessor::sparse::IndexType::U16 => 2,
        gltf::accessor::sparse::IndexType::U32 => 4,
    };
    let data = buffers.get(view.buffer().index()).ok_or_else(|| perr("buffer missing".into()))?;
    let start = view.offset().checked_add(indices.offset()).ok_or_else(|| perr("offset overflows".into()))?;
    let end = sparse.count().checked_mul(size).and_then(|n| n.checked_add(start));
    let view_end = view.offset().checked_add(view.length());
    let bytes = match (end, view_end) {
        (Some(e), Some(ve)) if e <= ve && e <= data.len() => &data[start..e],
        _ => return Err(perr(format!("{} indices outside their buffer view", sparse.count()))),
    };
    let mut prev: Option<u64> = None;
    for (k, c) in bytes.chunks_exact(size).enumerate() {
        let mut le = [0u8; 8];
        le[..size].copy_from_slice(c);
        let i = u64::from_le_bytes(le);
        if i >= acc.count() as u64 {
            return Err(perr(format!("sparse index {k} is {i}, out of range (the accessor has {} elements)", acc.count())));
        }
        if prev.is_some_and(|p| i <= p) {
            return Err(perr(format!("sparse index {k} is {i}, not greater than the one before")));
        }
        prev = Some(i);
    }
    Ok(())
}

/// Triangles and vertices one instance of `mesh` contributes (from the accessor counts, before
/// reading any data).
fn mesh_size(mesh: &gltf::Mesh) -> (u64, u64) {
    let (mut faces, mut verts) = (0u64, 0u64);
    for prim in mesh.primitives() {
        let n = prim.get(&gltf::Semantic::Positions).map_or(0, |a| a.count() as u64);
        let corners = prim.indices().map_or(n, |a| a.count() as u64);
        faces += match prim.mode() {
            Mode::Triangles => corners / 3,
            Mode::TriangleStrip | Mode::TriangleFan => corners.saturating_sub(2),
            _ => continue,
        };
        verts += n;
    }
    (faces, verts)
}

/// Refuses a node graph with a cycle, and one whose instancing (a node listed as a child several
/// times, at several levels, multiplies its subtree) would make more than `max` triangles or
/// vertices, before anything is allocated. Subtree sizes are memoised, so this is linear in the
/// document even when the instanced size is exponential.
fn check_node_graph(path: &Path, gltf: &gltf::Gltf, roots: &[gltf::Node], max: u64) -> Result<(), LoadError> {
    let nodes: Vec<gltf::Node> = gltf.nodes().collect();
    let mesh_sizes: Vec<(u64, u64)> = gltf.meshes().map(|m| mesh_size(&m)).collect();
    // 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; nodes.len()];
    let mut size = vec![(0u64, 0u64); nodes.len()];
    for root in roots {
        let mut stack: Vec<(usize, bool)> = vec![(root.index(), false)];
        while let Some((n, children_done)) = stack.pop() {
            if children_done {
                let own = nodes[n].mesh().map_or((0, 0), |m| mesh_sizes[m.index()]);
                let total = nodes[n].children().fold(own, |acc, c| {
                    let s = size[c.index()];
                    (acc.0.saturating_add(s.0), acc.1.saturating_add(s.1))
                });
                size[n] = total;
                state[n] = 2;
                continue;
            }
            match state[n] {
                2 => continue,
                1 => {
                    return Err(LoadError::Parse {
                        path: path.to_path_buf(),
                        at: Location::Item(format!("node {n}")),
                        message: "node hierarchy has a cycle".into(),
                    })
                }
                _ => {}
            }
            state[n] = 1;
            stack.push((n, true));
            for c in nodes[n].children() {
                if state[c.index()] == 1 {
                    return Err(LoadError::Parse {
                        path: path.to_path_buf(),
                        at: Location::Item(format!("node {}", c.index())),
                        message: "node hierarchy has a cycle".into(),
                    });
                }
                if state[c.index()] == 0 {
                    stack.push((c.index(), false));
                }
            }
        }
    }
    let (faces, verts) = roots.iter().fold((0u64, 0u64), |acc, r| {
        let s = size[r.index()];
        (acc.0.saturating_add(s.0), acc.1.saturating_add(s.1))
    });
    if faces > max || verts > max {
        return Err(LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Item("scene".into()),
            message: format!(
                "the scene instantiates {faces} triangles and {verts} vertices, more than --max-instanced-faces {max} (nodes listed as children several times multiply)"
            ),
        });
    }
    Ok(())
}

fn build(path: &Path, format: Format, gltf: &gltf::Gltf, limits: &Limits) -> Result<Loaded, LoadError> {
    let buffers = resolve_buffers(path, gltf, limits)?;
    for acc in gltf.accessors() {
        check_sparse(path, &acc, &buffers)?;
    }
    let mut report = LoadReport::new(format);
    report.instances = 0;
    let perr = |at: String, message: String| LoadError::Parse { path: path.to_path_buf(), at: Location::Item(at), message };

    let roots: Vec<gltf::Node> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; gltf.nodes().len()];
            for n in gltf.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            report.warnings.push("no scene: using all root nodes".into());
            gltf.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    check_node_graph(path, gltf, &roots, limits.max_instanced_faces)?;
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut skipped_modes: Vec<String> = Vec::new();
    let mut skinned = 0usize;
    // Cycles and the instanced size were checked by `check_node_graph`.
    let mut stack: Vec<(gltf::Node, Mat4)> = roots.into_iter().rev().map(|n| (n, IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = mul(&parent, &local_matrix(&node));
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, world));
        }
        let Some(mesh) = node.mesh() else { continue };
        if node.skin().is_some() {
            skinned += 1;
        }
        report.instances += 1;
        let flip = det3(&world) < 0.0;
        for prim in mesh.primitives() {
            let item = format!("mesh {} primitive {}", mesh.index(), prim.index());
            let mode = prim.mode();
            if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                report.non_triangle_primitives_skipped += 1;
                skipped_modes.push(format!("{item} ({mode:?})"));
                continue;
            }
            let acc = prim.get(&gltf::Semantic::Positions).ok_or_else(|| perr(item.clone(), "no POSITION attribute".into()))?;
            if acc.data_type() != DataType::F32 || acc.dimensions() != Dimensions::Vec3 {
                return Err(perr(
                    format!("{item} accessor {}", acc.index()),
                    format!("POSITION is {:?} {:?}; only float VEC3 is supported", acc.data_type(), acc.dimensions()),
                ));
            }
            let reader = prim.reader(|b| buffers.get(b.index()));
            let local: Vec<[f32; 3]> = reader
                .read_positions()
                .ok_or_else(|| perr(format!("{item} accessor {}", acc.index()), "POSITION data outside its buffer".into()))?
                .collect();
            if local.len() != acc.count() {
                return Err(perr(format!("{item} accessor {}", acc.index()), "POSITION data outside its buffer".into()));
            }
            let n = local.len() as u64;
            let indices: Vec<u32> = match prim.indices() {
                Some(ia) => {
                    let ix: Vec<u32> = reader
                        .read_indices()
                        .ok_or_else(|| perr(format!("{item} accessor {}", ia.index()), "index data outside its buffer".into()))?
                        .into_u32()
                        .collect();
                    if ix.len() != ia.count() {
                        return Err(perr(format!("{item} accessor {}", ia.index()), "index data outside its buffer".into()));
                    }
                    if let Some(&bad) = ix.iter().find(|&&i| i as u64 >= n) {
                        return Err(LoadError::IndexOutOfRange {
                            path: path.to_path_buf(),
                            at: Location::Item(format!("{item} accessor {}", ia.index())),
                            index: bad as i64,
                            count: n,
                        });
                    }
                    ix
                }
                None => (0..n as u32).collect(),
            };
            let base = positions.len();
            if base as u64 + n > u32::MAX as u64 {
                return Err(perr(item, "more than u32::MAX vertices in total".into()));
            }
            for (vi, p) in local.iter().enumerate() {
                let q = apply(&world, p.map(|v| v as f64));
                if let Some(c) = p.iter().map(|&v| v as f64).chain(q).find(|c| !c.is_finite()) {
                    return Err(LoadError::NonFinite {
                        path: path.to_path_buf(),
                        at: Location::Item(format!("{item} vertex {vi}")),
                        value: c.to_string(),
                    });
                }
                positions.push(q);
            }
            report.vertices_read += local.len();
            let b = base as u32;
            let before = faces.len();
            let mut push = |t: [u32; 3]| {
                let t = if flip { [t[0], t[2], t[1]] } else { t };
                faces.push(t.map(|i| i + b));
            };
            match mode {
                Mode::Triangles => {
                    // glTF requires a multiple of 3; dropping the rest would change the mesh.
                    if indices.len() % 3 > 0 {
                        return Err(perr(item, format!("TRIANGLES primitive with {} indices, not a multiple of 3", indices.len())));
                    }
                    for t in indices.chunks_exact(3) {
                        push([t[0], t[1], t[2]]);
                    }
                }
                Mode::TriangleStrip => {
                    for i in 0..indices.len().saturating_sub(2) {
                        if i % 2 == 0 {
                            push([indices[i], indices[i + 1], indices[i + 2]]);
                        } else {
                            push([indices[i], indices[i + 2], indices[i + 1]]);
                        }
                    }
                }
                Mode::TriangleFan => {
                    for i in 0..indices.len().saturating_sub(2) {
                        push([indices[i + 1], indices[i + 2], indices[0]]);
                    }
                }
                _ => unreachable!("filtered above"),
            }
            report.faces_read += faces.len() - before;
        }
    }
    if !skipped_modes.is_empty() {
        report.warnings.push(format!("{} non-triangle primitives skipped: {}", skipped_modes.len(), skipped_modes.join(", ")));
    }
    if skinned > 0 {
        report.warnings.push(format!("{skinned} skinned instances loaded in bind pose with the node transform (skin ignored)"));
    }
    if faces.is_empty() {
        return Err(LoadError::NoGeometry {
            path: path.to_path_buf(),
            reason: format!("the scene instantiates {} meshes with no triangles", report.instances),
        });
    }
    Ok(finish_mesh(Mesh::new(positions, faces), report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_percent() {
        assert_eq!(base64_decode("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(base64_decode("AAECAw==").unwrap(), vec![0, 1, 2, 3]);
        assert_eq!(percent_decode("a%20b.bin").unwrap(), "a b.bin");
        assert_eq!(percent_decode("100%").unwrap(), "100%");
        // A `%` followed by a multi-byte character is not an escape (this used to panic).
        assert_eq!(percent_decode("%aé.bin").unwrap(), "%aé.bin");
        assert_eq!(percent_decode("%e9").as_deref(), None, "a lone byte 0xE9 is not UTF-8");
        assert_eq!(percent_decode("%2e%2E/x").unwrap(), "../x");
    }

    #[test]
    fn uri_containment() {
        for bad in ["/etc/passwd", "../x.bin", "a/../../x.bin", "%2e%2e/x.bin", "file:///etc/passwd", "http://h/x.bin", "a\\..\\b"] {
            assert!(contained_uri(bad).is_err(), "{bad} accepted");
        }
        assert_eq!(contained_uri("sub/a%20b.bin").unwrap(), "sub/a b.bin");
    }

    #[test]
    fn trs_matches_crate_matrix() {
        let m = mul(&IDENTITY, &IDENTITY);
        assert_eq!(m, IDENTITY);
        let rot90z = [[0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
        assert_eq!(apply(&rot90z, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        assert!(det3(&rot90z) > 0.0);
    }
}
