//! Every per-pair golden of `shared/golden/protocols/goldens.csv` (computed by the peers' own
//! code on the fixed point sets `points/<id>.npz` and meshes `meshes/`, `quads/`), the PivotMesh
//! set figures and the FreeMesh PTME toys of `goldens_sets.json`, against `metrics::protocol`.
//!
//! Tolerances (protocols.md §8.5 and the float32 notes of each protocol):
//! * float64 metrics (BPT, MeshAnythingV2 `CD_exact_f64`, PivotMesh, BER, face ratio, set
//!   figures, PTME): 1e−12 relative;
//! * float32 metrics whose golden went through torch's float32 `mean` kernel (Mesh R-CNN
//!   `Chamfer-L2`, the two normal consistencies, MeshAnythingV2 `CD` and `CD_self_gt`):
//!   `F32_REL`. The per-element float32 arithmetic is reproduced (MeshAnythingV2's sgemm order
//!   included); only the mean kernel's summation order is not, which moves the last float32 bit
//!   (measured: ≤ 1.6e−7 relative; the deviations are printed);
//! * Mesh R-CNN P/R/F1 (counts, float32 arithmetic reproduced): 1e−12 relative (measured 0);
//! * FreeMesh `TS` on the given quad meshes: 1e−4 absolute (numpy float32, libm `acosf`).

use std::collections::BTreeMap;
use std::path::Path;

use metrics::protocol::freemesh::{boundary_edge_rate, topology_score_file, BerLoad};
use metrics::protocol::meshanythingv2::face_ratio;
use metrics::protocol::pivotmesh::{set_metrics, Matrix};
use metrics::protocol::{PairPoints, Protocol};
use test_support::{load_mesh, read_json, shared};

/// Relative tolerance on the float32 means (a few float32 ulps: torch's accumulation order).
const F32_REL: f64 = 1e-6;

type Goldens = BTreeMap<(String, String), BTreeMap<String, f64>>;

fn goldens(dir: &Path) -> Goldens {
    let text = std::fs::read_to_string(dir.join("goldens.csv")).expect("goldens.csv");
    let mut out: Goldens = BTreeMap::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 4, "goldens.csv line {}: {line}", i + 1);
        let v: f64 = f[3]
            .parse()
            .unwrap_or_else(|_| panic!("goldens.csv line {}: {line}", i + 1));
        out.entry((f[0].to_string(), f[1].to_string()))
            .or_default()
            .insert(f[2].to_string(), v);
    }
    out
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(1e-300)
    }
}

#[derive(Default)]
struct Worst(BTreeMap<String, f64>);
impl Worst {
    fn note(&mut self, key: &str, d: f64) {
        let e = self.0.entry(key.to_string()).or_insert(0.0);
        *e = e.max(d);
    }
}

fn pair_points(dir: &Path, id: &str) -> PairPoints {
    let z = mesh::io::npz::Npz::open(&dir.join(format!("points/{id}.npz")))
        .unwrap_or_else(|e| panic!("{e}"));
    PairPoints::from_npz(&z).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn point_metrics_equal_the_peer_goldens() {
    let Some(dir) = shared("golden/protocols") else {
        return;
    };
    let g = goldens(&dir);
    let mut worst = Worst::default();
    let mut checked = 0usize;
    for ((id, proto), want) in &g {
        let protocol: Protocol = proto.parse().unwrap();
        if protocol == Protocol::FreeMesh {
            continue; // mesh metrics, below
        }
        let got: BTreeMap<String, f64> = protocol
            .point_metrics(&pair_points(&dir, id))
            .unwrap()
            .into_iter()
            .collect();
        for (name, &w) in want {
            if protocol == Protocol::MeshAnythingV2 && name == "face_ratio" {
                continue; // a mesh metric, below
            }
            let &v = got
                .get(name)
                .unwrap_or_else(|| panic!("{id} {proto}: metric {name} not computed"));
            let d = rel(v, w);
            let key = format!("{proto}.{name}");
            worst.note(&key, d);
            let tol = match (proto.as_str(), name.as_str()) {
                ("meshrcnn", "Chamfer-L2" | "NormalConsistency" | "AbsNormalConsistency") => {
                    F32_REL
                }
                ("meshanythingv2", "CD") => {
                    // and the brief's bound: the golden float32 CD within 1e−6 of our exact f64 CD
                    assert!(
                        (got["CD_exact_f64"] - w).abs() <= 1e-6,
                        "{id}: CD_exact_f64 {} vs CD {w}",
                        got["CD_exact_f64"]
                    );
                    F32_REL
                }
                ("meshanythingv2", "CD_self_gt") => F32_REL,
                _ => 1e-12,
            };
            assert!(
                d <= tol,
                "{id} {key}: got {v:e}, golden {w:e} (rel {d:e} > {tol:e})"
            );
            checked += 1;
        }
    }
    for (k, d) in &worst.0 {
        eprintln!("max relative deviation {k}: {d:e}");
    }
    assert_eq!(checked, 20 * (4 + 3 + 18 + 1), "every point golden checked");
}

#[test]
fn mesh_metrics_equal_the_peer_goldens() {
    let Some(dir) = shared("golden/protocols") else {
        return;
    };
    let g = goldens(&dir);
    let mut worst_ts: f64 = 0.0;
    let mut n = 0;
    for ((id, proto), want) in &g {
        let side_mesh = |side: &str| load_mesh(&dir.join(format!("meshes/{id}_{side}.obj")));
        if proto == "meshanythingv2" {
            let r = face_ratio(&side_mesh("gt"), &side_mesh("pred")).unwrap();
            assert!(
                rel(r, want["face_ratio"]) <= 1e-12,
                "{id} face_ratio {r} vs {}",
                want["face_ratio"]
            );
            n += 1;
        }
        if proto != "freemesh" {
            continue;
        }
        for side in ["gt", "pred"] {
            let m = side_mesh(side);
            for (load, suffix) in [(BerLoad::Process, ""), (BerLoad::NoProcess, "_noprocess")] {
                let b = boundary_edge_rate(&m, load);
                assert_eq!(
                    b.boundary_edges as f64,
                    want[&format!("{side}_boundary_edges{suffix}")],
                    "{id} {side} {load:?}"
                );
                assert_eq!(
                    b.edges as f64,
                    want[&format!("{side}_edges{suffix}")],
                    "{id} {side} {load:?}"
                );
                let w = want[&format!("{side}_BER{suffix}")];
                assert!(
                    rel(b.ber, w) <= 1e-12,
                    "{id} {side} BER{suffix} {} vs {w}",
                    b.ber
                );
                n += 3;
            }
            let tri = topology_score_file(&dir.join(format!("meshes/{id}_{side}.obj"))).unwrap();
            assert_eq!(
                tri.score,
                want[&format!("{side}_TS_tri")],
                "{id} {side} TS_tri"
            );
            let quad = topology_score_file(&dir.join(format!("quads/{id}_{side}.obj"))).unwrap();
            let w = want[&format!("{side}_TS_quad")];
            worst_ts = worst_ts.max((quad.score - w).abs());
            assert!(
                (quad.score - w).abs() <= 1e-4,
                "{id} {side} TS_quad {} vs {w}",
                quad.score
            );
            n += 2;
        }
    }
    eprintln!("max |TS_quad − golden| = {worst_ts:e}");
    assert_eq!(n, 20 + 20 * 2 * 8, "every mesh golden checked");
}

fn matrix(z: &mesh::io::npz::Npz, name: &str) -> Matrix {
    let a = z.array(name).unwrap();
    Matrix {
        rows: a.shape[0],
        cols: a.shape[1],
        data: a.data,
    }
}

#[test]
fn pivotmesh_set_metrics_equal_the_goldens() {
    let Some(dir) = shared("golden/protocols") else {
        return;
    };
    let sets = read_json(&dir.join("goldens_sets.json"));
    let want = &sets["pivotmesh"];
    let z = mesh::io::npz::Npz::open(&dir.join("pivotmesh_cd_matrices.npz")).unwrap();
    let got = set_metrics(
        &matrix(&z, "M_rs"),
        &matrix(&z, "M_rr"),
        &matrix(&z, "M_ss"),
    )
    .unwrap();
    let got = serde_json::to_value(&got).unwrap();
    for key in [
        "lgan_mmd-CD",
        "lgan_mmd_smp-CD",
        "lgan_cov-CD",
        "1-NN-CD-acc",
        "1-NN-CD-acc_t",
        "1-NN-CD-acc_f",
        "n_ref",
        "n_sample",
    ] {
        let (v, w) = (got[key].as_f64().unwrap(), want[key].as_f64().unwrap());
        assert!(rel(v, w) <= 1e-12, "{key}: {v} vs {w}");
    }
    // The golden per-pair CD_sq_pair is the matrix diagonal: the same numbers, two routes.
    let g = goldens(&dir);
    let m_rs = matrix(&z, "M_rs");
    let ids: Vec<&String> = g
        .keys()
        .filter(|k| k.1 == "pivotmesh")
        .map(|k| &k.0)
        .collect();
    let diag: Vec<f64> = (0..m_rs.rows).map(|i| m_rs.at(i, i)).collect();
    for id in ids {
        let w = g[&(id.clone(), "pivotmesh".to_string())]["CD_sq_pair"];
        assert!(
            diag.iter().any(|&d| rel(d, w) <= 1e-12),
            "{id}: CD_sq_pair {w} is not on the M_rs diagonal"
        );
    }
}

#[test]
fn ptme_equals_the_freemesh_toys() {
    let Some(dir) = shared("golden/protocols") else {
        return;
    };
    let sets = read_json(&dir.join("goldens_sets.json"));
    let toys = sets["freemesh_ptme_toys"].as_object().unwrap();
    assert_eq!(toys.len(), 6);
    for (name, want) in toys {
        // "B2=Xdabbacc": the sequence after '=', X = aa, Y = bb (A/B: X = aaa, Y = bbb)
        let (label, seq) = name.split_once('=').unwrap();
        let long = label.len() == 1 && seq.contains('X');
        let len = |c: &char| match c {
            'X' | 'Y' if long => 3,
            'X' | 'Y' => 2,
            _ => 1,
        };
        let s: Vec<char> = seq.chars().collect();
        let (h, p) = (
            metrics::ptme::entropy_bits(&s),
            metrics::ptme::ptme(&s, len).unwrap(),
        );
        let (wh, wp) = (
            want["entropy_bits"].as_f64().unwrap(),
            want["avg_entropy"].as_f64().unwrap(),
        );
        assert!(
            rel(h, wh) <= 1e-12 && rel(p, wp) <= 1e-12,
            "{name}: H {h} vs {wh}, PTME {p} vs {wp}"
        );
    }
}
