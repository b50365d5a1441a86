//! Inputs written by an attacker: glTF buffer uris that try to leave the glTF's directory or name
//! devices and FIFOs, buffers larger or smaller than declared, out-of-range sparse indices,
//! exponential instancing, files over the size budget, UTF-8 byte-order marks. Each must be a
//! clear error (or, for the BOM, load correctly), never a panic, a hang or an unbounded read.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::{base64, f32s, glb, write};
use mesh::io::{load, load_with, Limits, LoadOptions};
use mesh::Geometry;

/// 3 f32 VEC3 positions (36 B) + 3 u16 indices (6 B): one triangle.
fn tri_bin() -> Vec<u8> {
    let mut b = f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    for i in [0u16, 1, 2] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

/// A one-triangle glTF whose only buffer has the given JSON (uri and byteLength).
fn tri_gltf(buffer: &str) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
      "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
      "buffers":[{buffer}],
      "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":6}}],
      "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                   {{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}]}}"#
    )
}

fn load_err(path: &Path) -> String {
    let start = Instant::now();
    let e = load(path).expect_err("expected a load error");
    assert!(start.elapsed() < Duration::from_secs(10), "{}: took {:?}", path.display(), start.elapsed());
    assert_eq!(e.path(), path, "error names another file: {e}");
    e.to_string()
}

fn faces(path: &Path) -> usize {
    match load(path).unwrap_or_else(|e| panic!("{e}")).geometry {
        Geometry::Mesh(m) => m.faces.len(),
        Geometry::Points(_) => panic!("points"),
    }
}

#[test]
fn external_buffers_stay_inside_the_gltf_directory() {
    let d = tempfile::tempdir().unwrap();
    let sub = d.path().join("models");
    std::fs::create_dir(&sub).unwrap();
    // A "secret" beside the models folder, with exactly the bytes of a valid buffer, so that only
    // containment can refuse it.
    let secret = write(d.path(), "secret.bin", tri_bin());
    write(&sub, "tri.bin", tri_bin());
    write(&sub, "a b.bin", tri_bin());
    let ok = write(&sub, "ok.gltf", tri_gltf(r#"{"byteLength":42,"uri":"tri.bin"}"#));
    assert_eq!(faces(&ok), 1);
    let ok = write(&sub, "pct.gltf", tri_gltf(r#"{"byteLength":42,"uri":"a%20b.bin"}"#));
    assert_eq!(faces(&ok), 1, "percent-decoding still works");
    let data =
        write(&sub, "data.gltf", tri_gltf(&format!(r#"{{"byteLength":42,"uri":"data:application/octet-stream;base64,{}"}}"#, base64(&tri_bin()))));
    assert_eq!(faces(&data), 1, "data URIs still work");

    let abs = secret.display().to_string();
    let cases = [
        ("dotdot.gltf", "../secret.bin".to_string(), "leaves"),
        ("pctdot.gltf", "%2e%2e/secret.bin".to_string(), "leaves"),
        ("abs.gltf", abs.clone(), "absolute"),
        ("passwd.gltf", "/etc/passwd".to_string(), "absolute"),
        ("scheme.gltf", format!("file://{abs}"), "scheme"),
        ("http.gltf", "http://example.com/x.bin".to_string(), "scheme"),
        ("zero.gltf", "/dev/zero".to_string(), "absolute"),
        ("badpct.gltf", "%aé.bin".to_string(), "%aé.bin"),
        ("nonutf8.gltf", "%ff%fe.bin".to_string(), "UTF-8"),
    ];
    for (name, uri, why) in cases {
        let p = write(&sub, name, tri_gltf(&format!(r#"{{"byteLength":42,"uri":{}}}"#, serde_json::to_string(&uri).unwrap())));
        let e = load_err(&p);
        assert!(e.contains(why) && e.contains("buffer 0"), "{name}: {e}");
    }
    // A symlink inside the folder that points outside it is followed, then refused.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&secret, sub.join("link.bin")).unwrap();
        let p = write(&sub, "link.gltf", tri_gltf(r#"{"byteLength":42,"uri":"link.bin"}"#));
        assert!(load_err(&p).contains("outside"), "symlink escape");
        std::os::unix::fs::symlink("/dev/zero", sub.join("zero.bin")).unwrap();
        let p = write(&sub, "zlink.gltf", tri_gltf(r#"{"byteLength":42,"uri":"zero.bin"}"#));
        assert!(load_err(&p).contains("outside"), "symlink to /dev/zero");
    }
    // The same in a GLB container.
    let glb_json = r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"buffers":[{"byteLength":36,"uri":"/etc/passwd"}],
      "bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}]}"#;
    let p = write(&sub, "passwd.glb", glb(glb_json, None));
    assert!(load_err(&p).contains("absolute"));
}

#[cfg(unix)]
#[test]
fn fifos_and_devices_are_refused_without_opening() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("pipe.bin");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let p = write(d.path(), "fifo.gltf", tri_gltf(r#"{"byteLength":42,"uri":"pipe.bin"}"#));
    assert!(load_err(&p).contains("not a regular file"));
    // A FIFO or device given as the mesh itself.
    let fifo_obj = d.path().join("pipe.obj");
    assert!(std::process::Command::new("mkfifo").arg(&fifo_obj).status().unwrap().success());
    assert!(load_err(&fifo_obj).contains("not a regular file"));
    std::os::unix::fs::symlink("/dev/zero", d.path().join("zero.obj")).unwrap();
    assert!(load_err(&d.path().join("zero.obj")).contains("not a regular file"));
}

#[test]
fn buffer_size_must_match_byte_length_and_each_file_is_read_once() {
    let d = tempfile::tempdir().unwrap();
    let mut long = tri_bin();
    long.extend_from_slice(&[0u8; 1000]);
    write(d.path(), "long.bin", &long);
    write(d.path(), "short.bin", &tri_bin()[..30]);
    let p = write(d.path(), "long.gltf", tri_gltf(r#"{"byteLength":42,"uri":"long.bin"}"#));
    assert!(load_err(&p).contains("byteLength 42"));
    let p = write(d.path(), "short.gltf", tri_gltf(r#"{"byteLength":42,"uri":"short.bin"}"#));
    assert!(load_err(&p).contains("byteLength 42"));
    // 60 buffers naming one file: loads, reading the file once (a budget of twice its size would
    // refuse 60 separate reads).
    write(d.path(), "tri.bin", tri_bin());
    let buffers = vec![r#"{"byteLength":42,"uri":"tri.bin"}"#; 60].join(",");
    let p = write(d.path(), "many.gltf", tri_gltf(&buffers));
    let limits = Limits { max_file_bytes: 10_000, ..Limits::default() };
    match load_with(&p, &LoadOptions { limits: Some(limits), ..Default::default() }).unwrap().geometry {
        Geometry::Mesh(m) => assert_eq!(m.faces.len(), 1),
        Geometry::Points(_) => panic!(),
    }
    // Distinct files count against the budget before they are read.
    let tiny = Limits { max_file_bytes: 2_000, max_instanced_faces: 10 };
    let mut padded = tri_bin();
    padded.resize(2_000, 0);
    write(d.path(), "p1.bin", &padded);
    write(d.path(), "p2.bin", &padded);
    let two = write(d.path(), "two.gltf", tri_gltf(r#"{"byteLength":2000,"uri":"p1.bin"},{"byteLength":2000,"uri":"p2.bin"}"#));
    let budget = Limits { max_file_bytes: 3_000, ..Limits::default() };
    let e = load_with(&two, &LoadOptions { limits: Some(budget), ..Default::default() }).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("external buffers total 4000 bytes, more than --max-file-bytes 3000"), "{e}");
    assert!(load_with(&two, &LoadOptions { limits: Some(Limits { max_file_bytes: 4_000, ..budget }), ..Default::default() }).is_ok());
    let big = write(d.path(), "big.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".repeat(100));
    let e = load_with(&big, &LoadOptions { limits: Some(tiny), ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("--max-file-bytes 2000") && e.contains("big.obj"), "{e}");
}

#[test]
fn sparse_indices_are_range_checked() {
    let d = tempfile::tempdir().unwrap();
    // Base positions (36 B), sparse index u32 (4 B), sparse value VEC3 (12 B).
    let mut bin = f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let sparse = |index: u32| {
        let mut b = bin.clone();
        b.extend_from_slice(&index.to_le_bytes());
        b.extend(f32s(&[0.0, 2.0, 0.0]));
        b
    };
    let json = r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"buffers":[{"byteLength":52}],
      "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":4},{"buffer":0,"byteOffset":40,"byteLength":12}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,2,0],
        "sparse":{"count":1,"indices":{"bufferView":1,"componentType":5125},"values":{"bufferView":2}}}]}"#;
    let ok = write(d.path(), "sparse.glb", glb(json, Some(&sparse(2))));
    match load(&ok).unwrap().geometry {
        Geometry::Mesh(m) => assert_eq!(m.positions[2], [0.0, 2.0, 0.0]),
        Geometry::Points(_) => panic!(),
    }
    let bad = write(d.path(), "sparse_bad.glb", glb(json, Some(&sparse(1_148_846_080))));
    let e = load_err(&bad);
    assert!(e.contains("1148846080") && e.contains("out of range"), "{e}");
    bin.clear();
}

#[test]
fn exponential_instancing_is_refused_before_allocating() {
    let d = tempfile::tempdir().unwrap();
    // Node k lists node k+1 twice, 24 levels deep: 2^24 instances of one triangle.
    let levels = 24;
    let mut nodes: Vec<String> = (0..levels).map(|k| format!(r#"{{"children":[{},{}]}}"#, k + 1, k + 1)).collect();
    nodes.push(r#"{"mesh":0}"#.into());
    let json = tri_gltf(&format!(r#"{{"byteLength":42,"uri":"data:application/octet-stream;base64,{}"}}"#, base64(&tri_bin())))
        .replace(r#""nodes":[{"mesh":0}]"#, &format!(r#""nodes":[{}]"#, nodes.join(",")));
    let p = write(d.path(), "bomb.gltf", &json);
    let start = Instant::now();
    let e = load_err(&p);
    assert!(e.contains("16777216 triangles") && e.contains("--max-instanced-faces 50000000"), "{e}");
    assert!(start.elapsed() < Duration::from_secs(1));
    // A modest DAG (a node instanced twice) is legal and still loads, with both instances.
    let mut small: Vec<String> = (0..3).map(|k| format!(r#"{{"children":[{},{}]}}"#, k + 1, k + 1)).collect();
    small.push(r#"{"mesh":0}"#.into());
    let json = json.replace(&format!(r#""nodes":[{}]"#, nodes.join(",")), &format!(r#""nodes":[{}]"#, small.join(",")));
    let p = write(d.path(), "dag.gltf", &json);
    assert_eq!(faces(&p), 8);
    // A cycle is still a cycle.
    let cyc = json.replace(r#"{"mesh":0}"#, r#"{"mesh":0,"children":[0]}"#);
    let p = write(d.path(), "cycle.gltf", &cyc);
    assert!(load_err(&p).contains("cycle"));
}

#[test]
fn utf8_bom_is_skipped_in_text_formats() {
    let d = tempfile::tempdir().unwrap();
    let bom = "\u{feff}";
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\n";
    let plain = load(&write(d.path(), "plain.obj", obj)).unwrap();
    let with = load(&write(d.path(), "bom.obj", format!("{bom}{obj}"))).unwrap();
    assert_eq!(with.geometry, plain.geometry, "the BOM must not hide the first vertex");
    assert!(with.report.warnings.iter().all(|w| !w.contains("unrecognised")), "{:?}", with.report.warnings);

    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
               element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let plain = load(&write(d.path(), "plain.ply", ply)).unwrap();
    assert_eq!(load(&write(d.path(), "bom.ply", format!("{bom}{ply}"))).unwrap().geometry, plain.geometry);

    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    let plain = load(&write(d.path(), "plain.stl", stl)).unwrap();
    assert_eq!(load(&write(d.path(), "bom.stl", format!("{bom}{stl}"))).unwrap().geometry, plain.geometry);
}

#[test]
fn warnings_that_would_change_the_mesh_are_errors() {
    let d = tempfile::tempdir().unwrap();
    // A BOM in the middle of the file glued to `v`: skipping the line would shift every index.
    let e = load_err(&write(d.path(), "glued.obj", "v 0 0 0\n\u{feff}v 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n"));
    assert!(e.contains("line 2") && e.contains("not an OBJ keyword"), "{e}");
    // Ordinary unknown identifiers stay a warning.
    let l = load(&write(d.path(), "vendor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvendor_ext 1 2\nf 1 2 3\n")).unwrap();
    assert!(l.report.warnings.iter().any(|w| w.contains("vendor_ext")));
    // A binary STL whose header count leaves whole facets unread.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&1u32.to_le_bytes());
    for _ in 0..2 {
        stl.extend_from_slice(&[0u8; 12]);
        stl.extend(f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]));
        stl.extend_from_slice(&[0u8; 2]);
    }
    let e = load_err(&write(d.path(), "count.stl", &stl));
    assert!(e.contains("byte 80") && e.contains("1 facets) unread"), "{e}");
    // A glTF TRIANGLES primitive whose index count is not a multiple of 3.
    let mut bin = f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    for i in [0u16, 1, 2, 0] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"buffers":[{"byteLength":44}],
      "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":8}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                   {"bufferView":1,"componentType":5123,"count":4,"type":"SCALAR"}]}"#;
    let e = load_err(&write(d.path(), "four.glb", glb(json, Some(&bin))));
    assert!(e.contains("4 indices, not a multiple of 3"), "{e}");
}

#[test]
fn a_newline_in_a_file_name_does_not_split_the_error_line() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "evil\nerror: fake.obj", "v 0 0 0\nf 1 2 3\n");
    let e = load_err(&p);
    assert!(!e.contains('\n') && e.contains("evil\\nerror: fake.obj"), "{e}");
}
