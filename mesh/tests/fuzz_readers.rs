//! Property-driven fuzzing, one target per reader (OBJ, PLY ascii and binary, STL ascii and
//! binary, glTF with a data URI, GLB, NPY): a valid seed file is truncated, has bytes flipped,
//! inserted or spliced from another reader's seed, and gets a UTF-8 BOM prefix; `load` must
//! return `Ok` with a valid mesh or a `LoadError` naming the file — never panic, hang or abort.
//!
//! Bounded in CI (`FUZZ_CASES`, default 64 per reader); `scripts/fuzz.sh` runs many more.

mod common;

use common::{base64, f32s, glb, write};
use mesh::io::load;
use mesh::Geometry;
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(64)
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2/1 4/2 3/3\nvt 0 0\nf -1 -2 -3\n";
const PLY_HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
                        element face 2\nproperty list uchar int vertex_indices\nend_header\n";

fn seed(ext: &str) -> Vec<u8> {
    let pos = f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let mut bin = pos.clone();
    for i in [0u16, 1, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = |buffer: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"children":[1]}},{{"mesh":0,"scale":[2,2,2]}}],
      "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],"buffers":[{buffer}],
      "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":6}}],
      "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                   {{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}]}}"#
        )
    };
    match ext {
        "obj" => TRI.as_bytes().to_vec(),
        "ply" => format!("{PLY_HEAD}0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n").into_bytes(),
        "bply" => {
            let mut b = PLY_HEAD.replace("ascii", "binary_little_endian").into_bytes();
            b.extend(f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]));
            for f in [[0i32, 1, 2], [1, 3, 2]] {
                b.push(3);
                for i in f {
                    b.extend_from_slice(&i.to_le_bytes());
                }
            }
            b
        }
        "stl" => b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n".to_vec(),
        "bstl" => {
            let mut b = vec![0u8; 80];
            b.extend_from_slice(&1u32.to_le_bytes());
            b.extend_from_slice(&[0u8; 12]);
            b.extend_from_slice(&pos);
            b.extend_from_slice(&[0u8; 2]);
            b
        }
        "gltf" => json(&format!(r#"{{"byteLength":42,"uri":"data:application/octet-stream;base64,{}"}}"#, base64(&bin))).into_bytes(),
        "glb" => glb(&json(r#"{"byteLength":42}"#), Some(&bin)),
        "npy" => {
            let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";
            let mut h = header.to_string();
            while (10 + h.len() + 1) % 64 != 0 {
                h.push(' ');
            }
            h.push('\n');
            let mut b = b"\x93NUMPY\x01\x00".to_vec();
            b.extend_from_slice(&(h.len() as u16).to_le_bytes());
            b.extend_from_slice(h.as_bytes());
            for v in [0.0f64, 1.0, 2.0, 3.0, 4.0, 5.0] {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b
        }
        _ => unreachable!(),
    }
}

/// The file extension a seed is written with.
fn file_ext(kind: &str) -> &str {
    match kind {
        "bply" => "ply",
        "bstl" => "stl",
        k => k,
    }
}

#[derive(Clone, Debug)]
enum Edit {
    Truncate(f64),
    Flip(f64, u8),
    Insert(f64, Vec<u8>),
    Splice(f64, usize),
    Bom,
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0f64..1.0).prop_map(Edit::Truncate),
        (0.0f64..1.0, any::<u8>()).prop_map(|(a, b)| Edit::Flip(a, b)),
        (0.0f64..1.0, proptest::collection::vec(prop_oneof![Just(b'\n'), Just(b' '), Just(b'-'), Just(b'9'), Just(b'/'), any::<u8>()], 1..8))
            .prop_map(|(a, v)| Edit::Insert(a, v)),
        (0.0f64..1.0, 0usize..8).prop_map(|(a, k)| Edit::Splice(a, k)),
        Just(Edit::Bom),
    ]
}

const KINDS: [&str; 8] = ["obj", "ply", "bply", "stl", "bstl", "gltf", "glb", "npy"];

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let at = |f: f64, len: usize| ((len as f64 * f) as usize).min(len);
        match e {
            Edit::Truncate(f) => bytes.truncate(at(*f, bytes.len()).max(1)),
            Edit::Flip(f, v) if !bytes.is_empty() => {
                let i = at(*f, bytes.len() - 1);
                bytes[i] = *v;
            }
            Edit::Flip(..) => {}
            Edit::Insert(f, v) => {
                let i = at(*f, bytes.len());
                bytes.splice(i..i, v.iter().copied());
            }
            Edit::Splice(f, k) => {
                let other = seed(KINDS[*k % KINDS.len()]);
                let i = at(*f, bytes.len());
                bytes.splice(i..i, other[..other.len().min(64)].iter().copied());
            }
            Edit::Bom => bytes.splice(0..0, [0xEF, 0xBB, 0xBF]).for_each(drop),
        }
    }
    bytes
}

fn check(kind: &str, edits: &[Edit]) -> Result<(), TestCaseError> {
    let bytes = apply(seed(kind), edits);
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), &format!("fuzz.{}", file_ext(kind)), &bytes);
    match load(&p) {
        Ok(l) => match l.geometry {
            Geometry::Mesh(m) => prop_assert!(m.validate().is_ok()),
            Geometry::Points(pc) => prop_assert!(pc.points.iter().flatten().all(|c| c.is_finite())),
        },
        Err(e) => prop_assert_eq!(e.path(), p.as_path()),
    }
    Ok(())
}

#[test]
fn seeds_load() {
    for k in KINDS {
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), &format!("seed.{}", file_ext(k)), seed(k));
        load(&p).unwrap_or_else(|e| panic!("seed {k}: {e}"));
    }
}

macro_rules! fuzz_target {
    ($name:ident, $kind:expr) => {
        proptest! {
            #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]
            #[test]
            fn $name(edits in proptest::collection::vec(edit(), 1..5)) {
                check($kind, &edits)?;
            }
        }
    };
}

fuzz_target!(fuzz_obj, "obj");
fuzz_target!(fuzz_ply_ascii, "ply");
fuzz_target!(fuzz_ply_binary, "bply");
fuzz_target!(fuzz_stl_ascii, "stl");
fuzz_target!(fuzz_stl_binary, "bstl");
fuzz_target!(fuzz_gltf, "gltf");
fuzz_target!(fuzz_glb, "glb");
fuzz_target!(fuzz_npy, "npy");
