//! `mesh::prep::merge_close` against PyMeshLab's own `meshing_merge_close_vertices`, on the
//! fixtures of `python-checks/merge_close/make_fixtures.py` (PyMeshLab 2023.12.post3, Silksong's pin;
//! 2025.7.post1 gives the same outputs): chains where the visiting order decides, dense random
//! clusters with exact duplicates, and five corpus meshes, each at several thresholds. Positions
//! and faces must be equal exactly (f64 bit patterns, same order).

use mesh::prep::merge_close::{merge_close_vertices, percentage_threshold};
use mesh::Mesh;
use serde_json::Value;

fn rows<T: Copy, const N: usize>(v: &Value, f: impl Fn(&Value) -> T) -> Vec<[T; N]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let r = r.as_array().unwrap();
            std::array::from_fn(|k| f(&r[k]))
        })
        .collect()
}

#[test]
fn matches_pymeshlab_fixtures() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/merge_close_pymeshlab.json"
    );
    let data: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 15);
    let mut merged_somewhere = 0;
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let mesh = Mesh {
            positions: rows(&case["vertices"], |x| x.as_f64().unwrap()),
            faces: rows(&case["faces"], |x| x.as_u64().unwrap() as u32),
        };
        let pct = case["percentage"].as_f64().unwrap() as f32;
        let got = merge_close_vertices(&mesh, percentage_threshold(&mesh, pct));
        let want_v: Vec<[f64; 3]> = rows(&case["out_vertices"], |x| x.as_f64().unwrap());
        let want_f: Vec<[u32; 3]> = rows(&case["out_faces"], |x| x.as_u64().unwrap() as u32);
        assert_eq!(got.positions.len(), want_v.len(), "{name}: vertex count");
        for (k, (a, b)) in got.positions.iter().zip(&want_v).enumerate() {
            assert_eq!(
                a.map(f64::to_bits),
                b.map(f64::to_bits),
                "{name}: vertex {k}"
            );
        }
        assert_eq!(got.faces, want_f, "{name}: faces");
        assert_eq!(
            got.vertices_merged,
            mesh.positions.len() - want_v.len(),
            "{name}"
        );
        merged_somewhere += usize::from(got.vertices_merged > 0);
    }
    assert!(merged_somewhere >= 5, "fixtures exercise merging");
}
