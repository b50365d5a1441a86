//! End-to-end tests of `meshbench check` on hand-made meshes with known answers (metrics.md §2.1,
//! §2.2; the PyMeshLab values quoted were measured with PyMeshLab 2025.7.post1 in a fresh process).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn meshbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench")).args(args).output().expect("run meshbench")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

fn json_lines(o: &Output) -> Vec<Value> {
    String::from_utf8(o.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p: PathBuf = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

const CUBE_V: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
/// Outward-oriented cube, 12 triangles; the last two are the top (z = 1) quad.
const CUBE_F: &str = "f 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\nf 5 6 7\nf 5 7 8\n";

fn cube() -> String {
    format!("{CUBE_V}{CUBE_F}")
}

fn open_cube() -> String {
    let faces: Vec<&str> = CUBE_F.lines().collect();
    format!("{CUBE_V}{}\n", faces[..10].join("\n"))
}

fn int(v: &Value, k: &str) -> i64 {
    v[k].as_i64().unwrap_or_else(|| panic!("{k} missing or not an integer in {v}"))
}

#[test]
fn json_object_has_the_documented_keys_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "cube.obj", &cube());
    let o = meshbench(&["check", "--json", &f]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    assert_eq!(text.lines().count(), 1);
    let keys = [
        "file", "status", "faces", "vertices", "boundary_edges", "boundary_loops", "non_manifold_edges",
        "non_manifold_vertices", "components", "degenerate_faces", "duplicate_faces", "self_intersecting_faces",
        "two_manifold",
    ];
    let mut at = 0;
    for k in keys {
        let pos = text[at..].find(&format!("\"{k}\":")).unwrap_or_else(|| panic!("{k} missing or out of order: {text}"));
        at += pos;
    }
    let r = &json_lines(&o)[0];
    assert_eq!(r["status"], "ok");
    assert_eq!((int(r, "faces"), int(r, "vertices"), int(r, "boundary_edges")), (12, 8, 0));
    assert_eq!((int(r, "non_manifold_edges"), int(r, "non_manifold_vertices"), int(r, "components")), (0, 0, 1));
    assert_eq!((int(r, "self_intersecting_faces"), int(r, "genus")), (0, 0));
    assert_eq!(r["two_manifold"], true);
    assert_eq!(r["closed_and_oriented"], true);
    assert!(r.get("self_intersecting_pairs").is_none());
}

#[test]
fn hand_made_defects_have_the_pymeshlab_figures() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let open = write(d, "open.obj", &open_cube());
    // fin: three triangles on the edge 1-2
    let fin = write(d, "fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
    // two cubes sharing vertex 7 of the first (the second is the first shifted by (1,1,1))
    let mut two = String::from(CUBE_V);
    for l in CUBE_V.lines().skip(1) {
        let c: Vec<f64> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
        two.push_str(&format!("v {} {} {}\n", c[0] + 1.0, c[1] + 1.0, c[2] + 1.0));
    }
    two.push_str(CUBE_F);
    // second cube: its corner (0,0,0)+1 is vertex 7 of the first; others are 9..15 in order
    let map = |i: usize| if i == 1 { 7 } else { i + 7 };
    for l in CUBE_F.lines() {
        let ix: Vec<usize> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
        two.push_str(&format!("f {} {} {}\n", map(ix[0]), map(ix[1]), map(ix[2])));
    }
    let two = write(d, "corner.obj", &two);
    // two boxes overlapping in a tilted way: the cube and the cube rotated about z and shifted
    let mut boxes = cube();
    let (s, c) = (0.5f64.sin(), 0.5f64.cos());
    for l in CUBE_V.lines() {
        let p: Vec<f64> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
        let (x, y) = (p[0] - 0.5, p[1] - 0.5);
        boxes.push_str(&format!("v {} {} {}\n", c * x - s * y + 1.0, s * x + c * y + 0.8, p[2] + 0.3));
    }
    for l in CUBE_F.lines() {
        let ix: Vec<usize> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
        boxes.push_str(&format!("f {} {} {}\n", ix[0] + 8, ix[1] + 8, ix[2] + 8));
    }
    let boxes = write(d, "boxes.obj", &boxes);
    let o = meshbench(&["check", "--json", &open, &fin, &two, &boxes]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let r = json_lines(&o);
    assert_eq!(r.len(), 4);
    // open cube: 4 boundary edges, 1 hole (PyMeshLab: boundary_edges 4, number_holes 1)
    assert_eq!((int(&r[0], "boundary_edges"), int(&r[0], "boundary_loops"), int(&r[0], "pymeshlab_holes")), (4, 1, 1));
    assert_eq!(r[0]["closed_and_oriented"], false);
    // fin: one non-manifold edge (PyMeshLab counts the edge once), holes −1
    assert_eq!((int(&r[1], "non_manifold_edges"), int(&r[1], "pymeshlab_holes")), (1, -1));
    assert_eq!(r[1]["two_manifold"], false);
    // corner: one pinched vertex, not two-manifold, yet closed and oriented (manifold3d NoError)
    assert_eq!((int(&r[2], "non_manifold_vertices"), int(&r[2], "non_manifold_edges"), int(&r[2], "components")), (1, 0, 2));
    assert_eq!((r[2]["two_manifold"].clone(), r[2]["closed_and_oriented"].clone()), (Value::Bool(false), Value::Bool(true)));
    // intersecting boxes: some faces of each box are selected, both components closed
    let si = int(&r[3], "self_intersecting_faces");
    assert!(si >= 4 && si <= 24, "si = {si}");
    assert_eq!(int(&r[3], "components"), 2);
}

#[test]
fn soup_is_welded_by_default_and_not_in_compat_mode() {
    let dir = tempfile::tempdir().unwrap();
    // the cube as a triangle soup: three own vertices per face
    let verts: Vec<&str> = CUBE_V.lines().collect();
    let mut soup = String::new();
    for (k, l) in CUBE_F.lines().enumerate() {
        for i in l[2..].split(' ') {
            soup.push_str(verts[i.parse::<usize>().unwrap() - 1]);
            soup.push('\n');
        }
        soup.push_str(&format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3));
    }
    let f = write(dir.path(), "soup.obj", &soup);
    let welded = &json_lines(&meshbench(&["check", "--json", &f]))[0];
    assert_eq!((int(welded, "vertices_merged"), int(welded, "boundary_edges"), int(welded, "components")), (28, 0, 1));
    assert_eq!(int(welded, "self_intersecting_faces"), 0);
    for flag in ["--no-weld", "--pymeshlab-compat"] {
        let raw = &json_lines(&meshbench(&["check", "--json", flag, &f]))[0];
        assert_eq!(raw["weld"], if flag == "--no-weld" { "none" } else { "pymeshlab-compat" }, "{flag}");
        // PyMeshLab on a soup: every edge is boundary, one component per face
        assert_eq!((int(raw, "boundary_edges"), int(raw, "components"), int(raw, "vertices_merged")), (36, 12, 0), "{flag}");
    }
}

#[test]
fn compat_mode_drops_repeated_index_faces_like_pymeshlab() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "rep.obj", &format!("{}f 1 1 2\nf 3 4 4\n", cube()));
    let plain = &json_lines(&meshbench(&["check", "--json", &f]))[0];
    assert_eq!((int(plain, "faces"), int(plain, "degenerate_faces"), int(plain, "faces_dropped_repeated_index")), (14, 2, 0));
    let compat = &json_lines(&meshbench(&["check", "--json", "--pymeshlab-compat", &f]))[0];
    assert_eq!((int(compat, "faces"), int(compat, "degenerate_faces"), int(compat, "faces_dropped_repeated_index")), (12, 0, 2));
    assert_eq!(int(compat, "boundary_edges"), 0);
    assert_eq!(compat["two_manifold"], true);
}

#[test]
fn coplanar_axis_aligned_overlap_is_a_meshlab_miss_and_an_exact_hit() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "coplanar.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0.5 0.5 0\nv 3 0.5 0\nv 0.5 3 0\nf 1 2 3\nf 4 5 6\n");
    let meshlab = &json_lines(&meshbench(&["check", "--json", "--si-mode", "meshlab", &f]))[0];
    assert_eq!(int(meshlab, "self_intersecting_faces"), 0);
    let exact = &json_lines(&meshbench(&["check", "--json", "--si-mode", "exact", "--pairs", &f]))[0];
    assert_eq!(int(exact, "self_intersecting_faces"), 2);
    assert_eq!(exact["si_mode"], "exact");
    assert_eq!(exact["self_intersecting_pairs"], serde_json::json!([[0, 1]]));
}

#[test]
fn broken_files_get_an_error_status_and_the_batch_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "good.obj", &cube());
    let bad = write(dir.path(), "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    let points = write(dir.path(), "points.obj", "v 0 0 0\nv 1 0 0\n");
    let o = meshbench(&["check", "--json", &bad, &good, &points]);
    assert_eq!(code(&o), 1);
    let r = json_lines(&o);
    assert_eq!(r.len(), 3);
    assert!(r[0]["status"].as_str().unwrap().starts_with("error: "), "{}", r[0]);
    assert!(r[0]["status"].as_str().unwrap().contains("bad.obj"));
    assert!(r[0].get("faces").is_none());
    assert_eq!(r[1]["status"], "ok");
    assert_eq!(r[1]["file"], good.as_str());
    assert!(r[2]["status"].as_str().unwrap().contains("point cloud"), "{}", r[2]);
    // the table form lists the failure too
    let t = meshbench(&["check", &bad, &good]);
    assert_eq!(code(&t), 1);
    let text = String::from_utf8(t.stdout).unwrap();
    assert!(text.contains("2 meshes (1 ok, 1 failed)") && text.contains("| ok |"), "{text}");
    assert_eq!(code(&meshbench(&["check"])), 2);
    assert_eq!(code(&meshbench(&["check", "--pairs", &good])), 2);
}

#[test]
fn builtin_corpus_is_checked_in_order_for_any_thread_count() {
    let one = meshbench(&["--threads", "1", "check", "--json", "--corpus", "builtin"]);
    let two = meshbench(&["--threads", "2", "check", "--json", "--corpus", "builtin"]);
    assert_eq!(code(&one), 0, "{}", String::from_utf8_lossy(&one.stderr));
    assert_eq!(one.stdout, two.stdout);
    let r = json_lines(&one);
    assert!(r.len() >= 48, "{} meshes", r.len());
    assert!(r.iter().all(|x| x["status"] == "ok" && x["file"].as_str().unwrap().starts_with("builtin:")));
}

#[test]
fn many_identical_faces_are_cheap_and_the_pair_budget_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    // 100k copies of one face: grouped before the broad phase, so no pair test at all.
    let mut obj = String::from("v 0 0 0\nv 1 0.1 0.2\nv 0.3 1 0.7\n");
    for _ in 0..100_000 {
        obj.push_str("f 1 2 3\n");
    }
    let f = write(dir.path(), "dups.obj", &obj);
    let r = &json_lines(&meshbench(&["check", "--json", &f]))[0];
    assert_eq!(int(r, "self_intersecting_faces"), 100_000);
    assert_eq!((int(r, "si_candidate_pairs"), r["si_budget_exceeded"].clone()), (0, Value::Bool(false)));
    // Two crossing triangles with a budget of 0 tests: the row says so.
    let x = write(dir.path(), "cross.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0.5 0.5 -1\nv 0.6 0.5 1\nv 0.5 0.7 1\nf 1 2 3\nf 4 5 6\n");
    let full = &json_lines(&meshbench(&["check", "--json", &x]))[0];
    assert_eq!(int(full, "self_intersecting_faces"), 2);
    let cut = &json_lines(&meshbench(&["check", "--json", "--max-pairs", "0", &x]))[0];
    assert_eq!((int(cut, "self_intersecting_faces"), int(cut, "si_max_pairs")), (0, 0));
    assert_eq!(cut["si_budget_exceeded"], true);
    let table = meshbench(&["check", "--max-pairs", "0", &x]);
    assert!(String::from_utf8_lossy(&table.stdout).contains("self-intersection budget exceeded"));
}
