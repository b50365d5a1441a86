//! Malformed, truncated and hostile inputs: each must give the right `LoadError`, naming the file
//! (and the line or byte offset where the format has one), and nothing may panic.

mod common;

use std::path::Path;

use common::{f32s, glb, triangle_glb, write};
use mesh::io::{load, LoadError, Location};
use mesh::Geometry;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

fn err(path: &Path) -> LoadError {
    let e = load(path).expect_err("expected a load error");
    assert_eq!(e.path(), path, "error names another file: {e}");
    let name = path.file_name().unwrap().to_str().unwrap();
    assert!(e.to_string().contains(name), "message does not name the file: {e}");
    e
}

fn mesh_of(path: &Path) -> mesh::Mesh {
    match load(path).unwrap().geometry {
        Geometry::Mesh(m) => m,
        Geometry::Points(_) => panic!("{} loaded as points", path.display()),
    }
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

// ----------------------------------------------------------------------------------------- OBJ

#[test]
fn obj_errors_carry_line_numbers() {
    let d = tempfile::tempdir().unwrap();
    type Case = (&'static str, String, fn(&LoadError) -> bool);
    let cases: Vec<Case> = vec![
        ("short_vertex.obj", format!("{TRI}v 1 2\nf 1 2 3\n"), |e| matches!(e, LoadError::Parse { at: Location::Line(4), .. })),
        ("bad_number.obj", format!("{TRI}v 1 2 x3\n"), |e| matches!(e, LoadError::Parse { at: Location::Line(4), .. })),
        ("bad_corner.obj", format!("{TRI}f 1 2 three\n"), |e| matches!(e, LoadError::Parse { at: Location::Line(4), .. })),
        ("two_corners.obj", format!("{TRI}f 1 2\n"), |e| matches!(e, LoadError::Parse { at: Location::Line(4), .. })),
        ("too_many_slashes.obj", format!("{TRI}f 1/1/1/1 2 3\n"), |e| matches!(e, LoadError::Parse { at: Location::Line(4), .. })),
        ("index_high.obj", format!("{TRI}f 1 2 3\nf 1 2 9\n"), |e| {
            matches!(e, LoadError::IndexOutOfRange { at: Location::Line(5), index: 9, count: 3, .. })
        }),
        ("index_zero.obj", format!("{TRI}f 0 1 2\n"), |e| matches!(e, LoadError::IndexOutOfRange { at: Location::Line(4), index: 0, .. })),
        ("negative_too_far.obj", format!("{TRI}f -4 -2 -1\n"), |e| {
            matches!(e, LoadError::IndexOutOfRange { at: Location::Line(4), index: -4, count: 3, .. })
        }),
        ("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".to_string(), |e| matches!(e, LoadError::NonFinite { at: Location::Line(2), .. })),
        ("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n".to_string(), |e| matches!(e, LoadError::NonFinite { at: Location::Line(3), .. })),
        ("overflow.obj", "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n".to_string(), |e| matches!(e, LoadError::NonFinite { at: Location::Line(2), .. })),
        ("truncated.obj", format!("{TRI}f 1 2 3\nv 0.5 0."), |e| matches!(e, LoadError::Parse { at: Location::Line(5), .. })),
        ("prose.obj", "This is a shopping list.\nMilk\nEggs and bread\n".into(), |e| matches!(e, LoadError::NotAMesh { .. })),
        ("comments_only.obj", "# nothing here\n\n# at all\n".into(), |e| matches!(e, LoadError::NoGeometry { .. })),
        ("empty.obj", String::new(), |e| matches!(e, LoadError::Empty { .. })),
    ];
    for (name, text, ok) in cases {
        let p = write(d.path(), name, text);
        let e = err(&p);
        assert!(ok(&e), "{name}: unexpected error {e:?}");
    }
}

#[test]
fn obj_negative_indices_and_polygons() {
    let d = tempfile::tempdir().unwrap();
    // Relative indices, mixed with absolute ones, resolved against the vertices read so far.
    let p = write(d.path(), "neg.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nf 1 -2 -1\nf -1 -4 -2\n");
    let m = mesh_of(&p);
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [3, 0, 2]]);
    // Quad and pentagon are fan-triangulated from their first corner.
    let p = write(d.path(), "ngon.obj", "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4\nf 1/1 2/2 3/3 4/4 5/5\n");
    let l = load(&p).unwrap();
    assert_eq!(l.report.faces_read, 2);
    assert_eq!(l.report.polygons_triangulated, 2);
    assert_eq!(l.report.triangles, 5);
    let Geometry::Mesh(m) = l.geometry else { panic!() };
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3], [0, 3, 4]]);
}

#[test]
fn obj_lines_points_and_unknown_statements_are_reported_not_meshed() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "mixed.obj", format!("{TRI}l 1 2 3\np 1\nf 1 2 3\nfrobnicate 7\ng part\ns off\n"));
    let l = load(&p).unwrap();
    assert_eq!(l.report.triangles, 1, "l/p lines must not become faces");
    assert_eq!(l.report.non_triangle_primitives_skipped, 2);
    assert!(l.report.warnings.iter().any(|w| w.contains("frobnicate") && w.contains("line 7")), "{:?}", l.report.warnings);
    // Degenerate faces are kept and counted.
    let p = write(d.path(), "degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 4\nf 1 2 4\n");
    let l = load(&p).unwrap();
    assert_eq!((l.report.triangles, l.report.degenerate_faces), (3, 2));
    // Vertices only: a point cloud.
    let p = write(d.path(), "points.obj", TRI);
    assert!(matches!(load(&p).unwrap().geometry, Geometry::Points(ref c) if c.points.len() == 3));
}

// ----------------------------------------------------------------------------------------- PLY

const PLY_HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                        element face 1\nproperty list uchar int vertex_indices\nend_header\n";

fn binary_ply(faces: &[[u32; 3]]) -> Vec<u8> {
    let mut d = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        faces.len()
    )
    .into_bytes();
    d.extend(f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]));
    for f in faces {
        d.push(3);
        for i in f {
            d.extend_from_slice(&i.to_le_bytes());
        }
    }
    d
}

#[test]
fn ply_errors() {
    let d = tempfile::tempdir().unwrap();
    // The header is 9 lines, so vertex k (1-based) is on line 9 + k and the face on line 13.
    let e = err(&write(d.path(), "idx.ply", format!("{PLY_HEAD}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")));
    assert!(matches!(e, LoadError::IndexOutOfRange { at: Location::Line(13), index: 3, count: 3, .. }), "{e:?}");
    let e = err(&write(d.path(), "nan.ply", format!("{PLY_HEAD}0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n")));
    assert!(matches!(e, LoadError::NonFinite { at: Location::Line(11), .. }), "{e:?}");
    let e = err(&write(d.path(), "word.ply", format!("{PLY_HEAD}0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n")));
    assert!(matches!(e, LoadError::Parse { at: Location::Line(11), .. }), "{e:?}");
    let e = err(&write(d.path(), "short.ply", format!("{PLY_HEAD}0 0 0\n1 0 0\n")));
    assert!(matches!(e, LoadError::Truncated { .. }), "{e:?}");
    let e = err(&write(d.path(), "noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"));
    assert!(matches!(e, LoadError::Truncated { .. }), "{e:?}");
    let e = err(&write(d.path(), "magic.ply", "solid x\n"));
    assert!(matches!(e, LoadError::NotAMesh { .. }), "{e:?}");
    let e = err(&write(d.path(), "empty.ply", ""));
    assert!(matches!(e, LoadError::Empty { .. }), "{e:?}");

    let good = binary_ply(&[[0, 1, 2]]);
    assert_eq!(mesh_of(&write(d.path(), "good.ply", &good)).faces, vec![[0, 1, 2]]);
    let header_len = good.len() - 36 - 13;
    // Cut inside the face record: the offset is where the record's bytes run out.
    let e = err(&write(d.path(), "cut.ply", &good[..good.len() - 5]));
    match e {
        LoadError::Truncated { at_byte, .. } => assert_eq!(at_byte, (header_len + 36 + 1) as u64),
        other => panic!("{other:?}"),
    }
    let e = err(&write(d.path(), "bidx.ply", binary_ply(&[[0, 1, 2], [0, 1, 7]])));
    match e {
        LoadError::IndexOutOfRange { at: Location::Byte(b), index: 7, .. } => assert_eq!(b, (header_len + 36 + 13) as u64),
        other => panic!("{other:?}"),
    }
    // Vertices only: a point cloud.
    let pts = "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n1 2 3\n4 5 6\n";
    assert!(matches!(load(&write(d.path(), "pts.ply", pts)).unwrap().geometry, Geometry::Points(ref c) if c.points.len() == 2));
}

// ----------------------------------------------------------------------------------------- STL

fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut d = vec![b' '; 80];
    d.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        d.extend_from_slice(&[0u8; 12]);
        d.extend(f32s(&t.concat()));
        d.extend_from_slice(&[0, 0]);
    }
    d
}

#[test]
fn stl_errors() {
    let d = tempfile::tempdir().unwrap();
    let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let good = binary_stl(&[t, t, t]);
    let m = mesh_of(&write(d.path(), "good.stl", &good));
    assert_eq!((m.positions.len(), m.faces.len()), (9, 3), "STL corners are not welded");
    let e = err(&write(d.path(), "cut.stl", &good[..84 + 50 + 20]));
    assert!(matches!(e, LoadError::Truncated { at_byte: 134, needed: 234, .. }), "{e:?}");
    let e = err(&write(d.path(), "header.stl", &good[..40]));
    assert!(matches!(e, LoadError::Truncated { at_byte: 0, .. }), "{e:?}");
    let e = err(&write(d.path(), "nan.stl", binary_stl(&[t, [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]])));
    // Facet 1 starts at 134; its normal is 12 bytes, corner 1 x is 12 more.
    assert!(matches!(e, LoadError::NonFinite { at: Location::Byte(158), .. }), "{e:?}");
    let e = err(&write(d.path(), "zero.stl", binary_stl(&[])));
    assert!(matches!(e, LoadError::NoGeometry { .. }), "{e:?}");
    let ascii = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
                 facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 x 0\n";
    let e = err(&write(d.path(), "ascii.stl", ascii));
    assert!(matches!(e, LoadError::Parse { at: Location::Line(12), .. }), "{e:?}");
    let cut = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
    let e = err(&write(d.path(), "ascii_cut.stl", cut));
    assert!(matches!(e, LoadError::Parse { at: Location::Line(2), .. }), "{e:?}");
}

// ----------------------------------------------------------------------------------------- glTF

#[test]
fn glb_errors() {
    let d = tempfile::tempdir().unwrap();
    let good = triangle_glb([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [0, 1, 2]);
    assert_eq!(mesh_of(&write(d.path(), "good.glb", &good)).faces, vec![[0, 1, 2]]);
    let e = err(&write(d.path(), "cut.glb", &good[..good.len() - 10]));
    assert!(matches!(e, LoadError::Truncated { at_byte: 8, .. }), "{e:?}");
    let e = err(&write(d.path(), "idx.glb", triangle_glb([[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [0, 1, 3])));
    assert!(matches!(e, LoadError::IndexOutOfRange { index: 3, count: 3, .. }), "{e:?}");
    let e = err(&write(d.path(), "nan.glb", triangle_glb([[0.0; 3], [f32::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]], [0, 1, 2])));
    assert!(matches!(e, LoadError::NonFinite { at: Location::Item(ref s), .. } if s.contains("vertex 1")), "{e:?}");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    let noise: Vec<u8> = (0..4096).map(|_| rng.random()).collect();
    let e = err(&write(d.path(), "noise.glb", &noise));
    assert!(matches!(e, LoadError::NotAMesh { .. }), "{e:?}");
    let mut fake = b"glTF".to_vec();
    fake.extend_from_slice(&noise);
    let e = err(&write(d.path(), "fake.glb", &fake));
    assert!(matches!(e, LoadError::Parse { .. } | LoadError::Truncated { .. }), "{e:?}");
    let e = err(&write(d.path(), "json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {\"primitives\": [}\n"));
    assert!(matches!(e, LoadError::Parse { at: Location::Line(1), .. }), "{e:?}");
    let e = err(&write(d.path(), "prose.gltf", "Once upon a time\n"));
    assert!(matches!(e, LoadError::NotAMesh { .. }), "{e:?}");
    // A buffer shorter than its declared byteLength.
    let json = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":64}]}"#;
    let e = err(&write(d.path(), "short_bin.glb", glb(json, Some(&[0u8; 16]))));
    assert!(matches!(e, LoadError::Truncated { .. }), "{e:?}");
    // Valid glTF without any mesh.
    let e = err(&write(d.path(), "nomesh.gltf", r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{}]}"#));
    assert!(matches!(e, LoadError::NoGeometry { .. }), "{e:?}");
    let e = err(&write(d.path(), "extbin.gltf", r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"missing.bin"}]}"#));
    assert!(matches!(e, LoadError::Unreadable { ref message, .. } if message.contains("missing.bin")), "{e:?}");
}

// ----------------------------------------------------------------------------------------- other

#[test]
fn npy_and_extension_and_directory_cases() {
    let d = tempfile::tempdir().unwrap();
    let e = err(&write(d.path(), "mesh.fbx", "whatever"));
    assert!(matches!(e, LoadError::UnsupportedExtension { ref extension, .. } if extension == "fbx"), "{e:?}");
    let e = err(&write(d.path(), "noext", "v 0 0 0\n"));
    assert!(matches!(e, LoadError::UnsupportedExtension { .. }), "{e:?}");
    let e = err(&d.path().join("absent.obj"));
    assert!(matches!(e, LoadError::Unreadable { .. }), "{e:?}");
    std::fs::create_dir(d.path().join("folder.obj")).unwrap();
    let e = err(&d.path().join("folder.obj"));
    assert!(matches!(e, LoadError::Unreadable { .. }), "{e:?}");

    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (4, 3), }          \n";
    npy.extend_from_slice(&(header.len() as u16).to_le_bytes());
    npy.extend_from_slice(header.as_bytes());
    npy.extend(f32s(&[0.0; 12]));
    let pts = load(&write(d.path(), "ok.npy", &npy)).unwrap();
    assert_eq!(pts.geometry.positions().len(), 4);
    let e = err(&write(d.path(), "cut.npy", &npy[..npy.len() - 4]));
    assert!(matches!(e, LoadError::Truncated { .. }), "{e:?}");
    let e = err(&write(d.path(), "text.npy", "0 0 0\n1 1 1\n"));
    assert!(matches!(e, LoadError::NotAMesh { .. }), "{e:?}");
}

#[test]
fn random_bytes_never_panic_in_any_reader() {
    let d = tempfile::tempdir().unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(4);
    for ext in mesh::io::SUPPORTED_EXTENSIONS {
        for k in 0..20 {
            let len = rng.random_range(1..3000);
            let bytes: Vec<u8> = (0..len).map(|_| rng.random()).collect();
            let p = write(d.path(), &format!("r{k}.{ext}"), &bytes);
            let e = err(&p);
            assert!(!matches!(e, LoadError::Empty { .. } | LoadError::UnsupportedExtension { .. }), "{e:?}");
        }
    }
}

fn valid_files() -> Vec<(&'static str, Vec<u8>)> {
    let ply = format!("{PLY_HEAD}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").into_bytes();
    let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    vec![
        ("obj", format!("{TRI}v 1 1 0\nf 1 2 3\nf 2 4 3\n").into_bytes()),
        ("ply", ply),
        ("ply", binary_ply(&[[0, 1, 2], [2, 1, 0]])),
        ("stl", binary_stl(&[t, t])),
        ("glb", triangle_glb(t, [0, 1, 2])),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Truncating or corrupting a valid file gives Ok or a LoadError naming it, never a panic.
    #[test]
    fn corrupted_valid_files_never_panic(which in 0usize..5, cut in 0.0f64..1.0, flips in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..4)) {
        let (ext, mut bytes) = valid_files().swap_remove(which);
        let n = ((bytes.len() as f64 * cut) as usize).max(1);
        bytes.truncate(n);
        for (at, v) in flips {
            let i = ((bytes.len() as f64 * at) as usize).min(bytes.len() - 1);
            bytes[i] = v;
        }
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), &format!("x.{ext}"), &bytes);
        match load(&p) {
            Ok(l) => {
                if let Geometry::Mesh(m) = l.geometry { prop_assert!(m.validate().is_ok()); }
            }
            Err(e) => prop_assert_eq!(e.path(), p.as_path()),
        }
    }
}
