//! FreeMesh (Liu et al., ICML 2025), `freemesh2025/FreeMesh@52353ed` `metric/` (protocols.md §5):
//! * `pc_consistent.py::cal_pc_similarity`: BPT's recipe (own AABB ±0.95, pcu CD and HD) at
//!   **16,384** samples, see [`point_metrics`];
//! * `detect_boundary.py::cal_boundary_edge`: [`boundary_edge_rate`] (`BER`);
//! * `topo_score.py::evaluate_topology`: [`topology_score`] (`TS`), on a quad-dominant OBJ.
//!
//! There is no driver script: how meshes are loaded for BER (trimesh's default `process=True`
//! welds vertices, `process=False` does not) and how per-mesh values are aggregated are not in the
//! code, so both load modes are offered ([`BerLoad`]) and both aggregations reported.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use mesh::Mesh;
use serde::Serialize;

use super::f32emu::mean_numpy;
use super::{bpt, Metrics, MetricSpec, PairPoints, ProtocolError};

/// `pc_num` default of `cal_pc_similarity`.
pub const SAMPLES: usize = 16_384;

/// The metrics of [`point_metrics`], then the preset's mesh metrics: [`boundary_edge_rate`] under
/// both loads and, on OBJ predictions, [`topology_score_file`].
pub const METRICS: &[MetricSpec] = &[
    MetricSpec::lower("CD", "sum of the two unsquared directed mean distances"),
    MetricSpec::lower("HD", "Hausdorff distance"),
    MetricSpec::lower("BER", "boundary face-edges / 3F of the prediction (process load)"),
    MetricSpec::lower("BER_noprocess", "boundary face-edges / 3F of the prediction (noprocess load)"),
    MetricSpec::higher("TS", "topology score of the prediction OBJ's own polygons"),
];

/// `CD`, `HD` of `cal_pc_similarity` (identical to BPT's on the same points).
pub fn point_metrics(pair: &PairPoints) -> Result<Metrics, ProtocolError> {
    let a = bpt::own_box_frame(&pair.pred_p, &pair.pred_bounds, "prediction")?;
    let b = bpt::own_box_frame(&pair.gt_p, &pair.gt_bounds, "ground-truth")?;
    let (cd, hd, _, _) = bpt::cd_hd(&a, &b)?;
    Ok(vec![("CD".into(), cd), ("HD".into(), hd)])
}

/// How the mesh is loaded before `cal_boundary_edge`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BerLoad {
    /// trimesh's default load (`process=True`): vertices with equal positions (1e−8 grid) are
    /// merged, so an unwelded file's seams are not boundaries.
    Process,
    /// `process=False`: the file's vertices as they are.
    NoProcess,
}

/// Boundary face-edges, all face-edges (3F) and their ratio `BER`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ber {
    pub boundary_edges: usize,
    pub edges: usize,
    pub ber: f64,
}

/// `cal_boundary_edge`: of the 3F face-edges (`mesh.edges`), those whose unordered vertex pair
/// occurs exactly once. Interior edges (twice) and non-manifold edges (three or more times) are not
/// counted. `ber` is NaN for a mesh without faces (the peer divides by zero).
pub fn boundary_edge_rate(m: &Mesh, load: BerLoad) -> Ber {
    let ids: Vec<u32> = match load {
        BerLoad::Process => super::trimesh_merge_vertices(&m.positions),
        BerLoad::NoProcess => (0..m.positions.len() as u32).collect(),
    };
    let mut count: HashMap<(u32, u32), u32> = HashMap::new();
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let edges: Vec<(u32, u32)> = m
        .faces
        .iter()
        .flat_map(|f| {
            let v = f.map(|i| ids[i as usize]);
            [key(v[0], v[1]), key(v[1], v[2]), key(v[2], v[0])]
        })
        .collect();
    for e in &edges {
        *count.entry(*e).or_insert(0) += 1;
    }
    let boundary = edges.iter().filter(|e| count[e] == 1).count();
    Ber {
        boundary_edges: boundary,
        edges: edges.len(),
        ber: boundary as f64 / edges.len() as f64,
    }
}

/// The two aggregations of BER over meshes (the peer's code has none): the mean of the per-mesh
/// ratios and the ratio of the summed counts.
pub fn ber_aggregates(rows: &[Ber]) -> (f64, f64) {
    let mean = rows.iter().map(|r| r.ber).sum::<f64>() / rows.len() as f64;
    let (b, e) = rows.iter().fold((0usize, 0usize), |(b, e), r| {
        (b + r.boundary_edges, e + r.edges)
    });
    (mean, b as f64 / e as f64)
}

/// A number as numpy types it in `evaluate_topology`: float32 (`np.float32` scalars from the
/// float32 vertex array) or float64 (Python floats and ints). numpy 2 promotion (NEP 50): a
/// Python float meeting a float32 is rounded to float32 and the operation runs in float32.
#[derive(Clone, Copy, Debug)]
struct Np {
    v: f64,
    f32: bool,
}

impl Np {
    fn f32(v: f32) -> Np {
        Np {
            v: v as f64,
            f32: true,
        }
    }
    fn py(v: f64) -> Np {
        Np { v, f32: false }
    }
    fn op(self, o: Np, f: impl Fn(f64, f64) -> f64) -> Np {
        if self.f32 || o.f32 {
            // both operands as float32, one float32 operation (exact through f64 for + − × ÷)
            Np::f32(f(self.v as f32 as f64, o.v as f32 as f64) as f32)
        } else {
            Np::py(f(self.v, o.v))
        }
    }
    fn add(self, o: Np) -> Np {
        self.op(o, |a, b| a + b)
    }
    fn sub(self, o: Np) -> Np {
        self.op(o, |a, b| a - b)
    }
    fn mul(self, o: Np) -> Np {
        self.op(o, |a, b| a * b)
    }
    fn div(self, o: Np) -> Np {
        self.op(o, |a, b| a / b)
    }
}

/// Python's `max(a, b)`: `b` only if `b > a` (so a NaN first argument sticks, a NaN second one is
/// dropped); `min` likewise.
fn py_max(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}
fn py_min(a: f32, b: f32) -> f32 {
    if b < a {
        b
    } else {
        a
    }
}

/// `np.linalg.norm` of a float32 3-vector.
fn norm(v: [f32; 3]) -> f32 {
    ((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]).sqrt()
}

fn sub3(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `calculate_angle`: degrees in float32, `None` (NaN in the peer) if a vector has zero length.
fn angle(a: [f32; 3], b: [f32; 3]) -> Option<f32> {
    let (n1, n2) = (norm(a), norm(b));
    if n1 == 0.0 || n2 == 0.0 {
        return None;
    }
    let dot = (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
    let c = (dot / (n1 * n2)).clamp(-1.0, 1.0);
    // np.degrees on float32: x · (180f/πf)
    let deg = c.acos() * (180.0f32 / std::f32::consts::PI);
    (!deg.is_nan()).then_some(deg)
}

/// `safe_mean`: `np.mean` (float32) of a non-empty list, else the Python default.
fn safe_mean(v: &[f32], default: f64) -> Np {
    if v.is_empty() {
        Np::py(default)
    } else {
        Np::f32(mean_numpy(v))
    }
}

/// The parts of a topology score, for reports and tests.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TopologyScore {
    pub triangles: usize,
    pub quads: usize,
    /// 0–100; NaN when the peer's code gives NaN (adjacent quads with an infinite aspect ratio).
    pub score: f64,
}

/// Why an OBJ could not be scored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TopologyError {
    #[error("{path}: cannot read: {message}")]
    Unreadable { path: String, message: String },
    #[error("{path}: line {line}: {message}")]
    Parse {
        path: String,
        line: usize,
        message: String,
    },
}

/// Float32 vertices and 0-based polygon faces of an OBJ, as `read_obj` returns them.
pub type ObjPolygons = (Vec<[f32; 3]>, Vec<Vec<usize>>);

/// Vertices (float32, first three values) and faces (0-based, any corner count) of an OBJ text,
/// read as `read_obj` does: `v ` / `f ` lines split on single spaces (empty pieces skipped), the
/// index before the first `/`. Negative (relative) indices are not supported by the peer and are
/// refused here.
pub fn read_obj_faces(text: &str, path: &str) -> Result<ObjPolygons, TopologyError> {
    let mut v = Vec::new();
    let mut faces = Vec::new();
    for (no, line) in text.lines().enumerate() {
        let err = |message: String| TopologyError::Parse {
            path: path.to_string(),
            line: no + 1,
            message,
        };
        if let Some(rest) = line.strip_prefix("v ") {
            let vals: Vec<f64> = rest
                .trim()
                .split(' ')
                .filter(|s| !s.is_empty())
                .map(|s| {
                    s.parse::<f64>()
                        .map_err(|_| err(format!("bad coordinate {s:?}")))
                })
                .collect::<Result<_, _>>()?;
            if vals.len() < 3 {
                return Err(err(format!("vertex with {} coordinates", vals.len())));
            }
            v.push([vals[0] as f32, vals[1] as f32, vals[2] as f32]);
        } else if let Some(rest) = line.strip_prefix("f ") {
            let face: Vec<usize> = rest
                .trim()
                .split(' ')
                .filter(|s| !s.is_empty())
                .map(|s| {
                    let i = s.split('/').next().unwrap_or("");
                    match i.parse::<i64>() {
                        Ok(k) if k >= 1 => Ok(k as usize - 1),
                        _ => Err(err(format!("face index {s:?} is not a positive integer"))),
                    }
                })
                .collect::<Result<_, _>>()?;
            faces.push(face);
        }
    }
    for (fi, f) in faces.iter().enumerate() {
        if let Some(&bad) = f.iter().find(|&&i| i >= v.len()) {
            return Err(TopologyError::Parse {
                path: path.to_string(),
                line: 0,
                message: format!(
                    "face {fi} references vertex {} but there are {} vertices",
                    bad + 1,
                    v.len()
                ),
            });
        }
    }
    Ok((v, faces))
}

/// `evaluate_topology` on an OBJ file.
pub fn topology_score_file(path: &Path) -> Result<TopologyScore, TopologyError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| TopologyError::Unreadable {
        path: name.clone(),
        message: e.to_string(),
    })?;
    let (v, f) = read_obj_faces(&text, &name)?;
    Ok(topology_score(&v, &f))
}

/// `evaluate_topology` on vertices and polygon faces (protocols.md §5.2), with the peer's quirks:
/// per-quad figures indexed by **face** index in the neighbour term, Python `max`/`min` NaN
/// handling, numpy float32 arithmetic and defaults for empty lists (so an all-triangle mesh scores
/// exactly 15.0).
pub fn topology_score(v: &[[f32; 3]], faces: &[Vec<usize>]) -> TopologyScore {
    let (mut n_tri, mut n_quad) = (0usize, 0usize);
    let mut edge_map: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    let (mut ratio_wh, mut min_angle, mut max_angle, mut edge_ratios) =
        (vec![], vec![], vec![], vec![]);
    for (fi, f) in faces.iter().enumerate() {
        match f.len() {
            3 => n_tri += 1,
            4 => {
                n_quad += 1;
                for i in 0..4 {
                    let (a, b) = (f[i], f[(i + 1) % 4]);
                    edge_map.entry((a.min(b), a.max(b))).or_default().push(fi);
                }
                let l: Vec<f32> = (0..4)
                    .map(|i| norm(sub3(v[f[i]], v[f[(i + 1) % 4]])))
                    .collect();
                let r0 = py_max(l[0], l[2]) / py_min(l[0], l[2]);
                let r1 = py_max(l[1], l[3]) / py_min(l[1], l[3]);
                ratio_wh.push(py_max(r0, r1));
                let angles: Vec<f32> = (0..4)
                    .filter_map(|i| {
                        angle(
                            sub3(v[f[(i + 1) % 4]], v[f[i]]),
                            sub3(v[f[(i + 3) % 4]], v[f[i]]),
                        )
                    })
                    .collect();
                if let Some(&first) = angles.first() {
                    min_angle.push(angles[1..].iter().fold(first, |m, &x| py_min(m, x)));
                    max_angle.push(angles[1..].iter().fold(first, |m, &x| py_max(m, x)));
                }
                let max_len = l[1..].iter().fold(l[0], |m, &x| py_max(m, x));
                if max_len > 0.0 {
                    // Python's sum starts from the int 0: 0 + float32 stays float32
                    let s = l.iter().fold(0.0f32, |acc, &x| acc + x / max_len);
                    edge_ratios.push(s / 4.0);
                }
            }
            _ => {}
        }
    }
    let mut consistency = vec![];
    for (fi, f) in faces.iter().enumerate() {
        // the peer's quad index is the face index (quad_index_map counts every face)
        if f.len() != 4 || fi >= ratio_wh.len() {
            continue;
        }
        let mut neighbours = BTreeSet::new();
        for i in 0..4 {
            let (a, b) = (f[i], f[(i + 1) % 4]);
            for &n in &edge_map[&(a.min(b), a.max(b))] {
                if n != fi {
                    neighbours.insert(n);
                }
            }
        }
        let rs: Vec<f32> = neighbours
            .iter()
            .filter(|&&n| n < ratio_wh.len())
            .map(|&n| ratio_wh[n])
            .collect();
        if !rs.is_empty() {
            let cur = ratio_wh[fi];
            let diffs: Vec<f32> = rs.iter().map(|r| (cur - r).abs()).collect();
            consistency.push(1.0 / (1.0 + mean_numpy(&diffs)));
        }
    }
    let total = n_tri + n_quad;
    if total == 0 {
        return TopologyScore {
            triangles: 0,
            quads: 0,
            score: 0.0,
        };
    }
    let quad_ratio = Np::py(n_quad as f64 / total as f64);
    let shape = Np::py(0.5)
        .mul(Np::py(1.0).div(safe_mean(&ratio_wh, 1.0)))
        .add(Np::py(0.5).mul(safe_mean(&edge_ratios, 0.0)));
    let dev = |m: Np| {
        let d = m.sub(Np::py(90.0));
        Np {
            v: d.v.abs(),
            f32: d.f32,
        }
    };
    let deviation = dev(safe_mean(&min_angle, 0.0)).add(dev(safe_mean(&max_angle, 0.0)));
    let angle_quality = Np::py(1.0).sub(deviation.div(Np::py(180.0)));
    let neighbour = safe_mean(&consistency, 0.0);
    let score = Np::py(100.0).mul(
        Np::py(0.4)
            .mul(quad_ratio)
            .add(Np::py(0.3).mul(shape))
            .add(Np::py(0.2).mul(angle_quality))
            .add(Np::py(0.1).mul(neighbour)),
    );
    let clipped = if score.v.is_nan() {
        score.v
    } else {
        score.v.clamp(0.0, 100.0)
    };
    TopologyScore {
        triangles: n_tri,
        quads: n_quad,
        score: clipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangles_score_15_and_a_unit_square_scores_100() {
        let v = [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let tri = topology_score(&v, &[vec![0, 1, 2], vec![0, 2, 3]]);
        assert_eq!(tri.score, 15.0);
        // one quad, no neighbours: 100·(0.4 + 0.3·1 + 0.2·1 + 0) = 90
        let q = topology_score(&v, &[vec![0, 1, 2, 3]]);
        assert!((q.score - 90.0).abs() < 1e-4, "{}", q.score);
    }

    #[test]
    fn ber_counts_face_edges_used_once() {
        // two triangles sharing an edge: 4 boundary face-edges of 6
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let b = boundary_edge_rate(&m, BerLoad::NoProcess);
        assert_eq!((b.boundary_edges, b.edges), (4, 6));
        // the same square with the shared edge's vertices duplicated: process welds them
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        assert_eq!(boundary_edge_rate(&m, BerLoad::NoProcess).boundary_edges, 6);
        assert_eq!(boundary_edge_rate(&m, BerLoad::Process).boundary_edges, 4);
    }
}
