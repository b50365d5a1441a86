//! PivotMesh (Wang et al., 2024), `whaohan/pivotmesh@ed5652d` `evaluate.py` (`pc_norm`,
//! `sample_pc`, `main`) and `metric_utils.py` (`distChamfer`, `lgan_mmd_cov`, `knn`,
//! `jsd_between_point_cloud_sets`; protocols.md §6): set metrics for unconditional generation.
//!
//! Each **point cloud** is normalised on its own: minus the mean of its points, divided by its
//! largest point norm (unit ball). Pair distance: squared Chamfer, `mean_X min_Y ‖x−y‖² +
//! mean_Y min_X ‖x−y‖²`, through `‖x‖² + ‖y‖² − 2x·y` in float64 as `distChamfer` computes it.
//! With `M_rs[r][s]` = CD(ref r, sample s):
//! * `lgan_mmd-CD` = mean over references of the min over samples; `lgan_mmd_smp-CD` the converse;
//! * `lgan_cov-CD` = distinct nearest references of the samples / #references (through float32);
//! * `1-NN-CD-acc` = leave-one-out 1-NN accuracy on the pooled clouds (float32), `acc_t` over the
//!   references, `acc_f` over the samples (each with +1e−10 in the denominator);
//! * JSD (not called by `evaluate.py`): occupancy histograms on the 28³ grid cells inside radius
//!   0.5, base-2 Jensen–Shannon divergence.
//!
//! The peer's pairing: samples = every generated mesh, references = the first |S| reference meshes,
//! both shuffled (unseeded in the peer; seeded here) and cut to min(|S|, |R|, 1000).

use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::Serialize;

use super::{Metrics, MetricSpec, PairPoints, ProtocolError};

/// Samples per mesh (`sample_pc`'s `pc_num`).
pub const SAMPLES: usize = 1024;
/// Largest set size compared.
pub const MAX_SET: usize = 1000;
/// JSD grid resolution.
pub const JSD_RESOLUTION: usize = 28;

/// `pc_norm`: subtract the points' mean, divide by the largest point norm.
pub fn pc_norm(p: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, ProtocolError> {
    if p.is_empty() {
        return Err(crate::distance::DistanceError::EmptyPointSet.into());
    }
    // np.mean(axis=0) on a C-order (N, 3) array adds the rows in order
    let mut c = [0.0f64; 3];
    for q in p {
        for k in 0..3 {
            c[k] += q[k];
        }
    }
    let c = c.map(|x| x / p.len() as f64);
    let centred: Vec<[f64; 3]> = p
        .iter()
        .map(|q| [q[0] - c[0], q[1] - c[1], q[2] - c[2]])
        .collect();
    let m = centred
        .iter()
        .map(|q| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt())
        .fold(f64::NEG_INFINITY, f64::max);
    if !(m > 0.0 && m.is_finite()) {
        return Err(ProtocolError::ZeroExtent {
            what: "point cloud",
        });
    }
    Ok(centred.iter().map(|q| q.map(|x| x / m)).collect())
}

/// `distChamfer(x, y)` summed as `_pairwise_EMD_CD_` does: `P = ‖x_i‖² + ‖y_j‖² − 2 x_i·y_j`
/// (no clamp), `mean_j min_i P + mean_i min_j P`. Like the peer, it needs equal point counts.
pub fn cd_squared(x: &[[f64; 3]], y: &[[f64; 3]]) -> Result<f64, ProtocolError> {
    if x.len() != y.len() {
        return Err(ProtocolError::UnequalCounts {
            what: "distChamfer",
            a: x.len(),
            b: y.len(),
        });
    }
    if x.is_empty() {
        return Err(crate::distance::DistanceError::EmptyPointSet.into());
    }
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let xx: Vec<f64> = x.iter().map(|a| dot(a, a)).collect();
    let yy: Vec<f64> = y.iter().map(|a| dot(a, a)).collect();
    let mut min_over_x = vec![f64::INFINITY; y.len()];
    let mut sum_min_over_y = 0.0;
    for (i, a) in x.iter().enumerate() {
        let mut best = f64::INFINITY;
        for (j, b) in y.iter().enumerate() {
            let p = xx[i] + yy[j] - 2.0 * dot(a, b);
            if p < best {
                best = p;
            }
            if p < min_over_x[j] {
                min_over_x[j] = p;
            }
        }
        sum_min_over_y += best;
    }
    let n = x.len() as f64;
    Ok(min_over_x.iter().sum::<f64>() / n + sum_min_over_y / n)
}

/// The metrics of [`point_metrics`] (the set metrics are `meshbench eval-set`'s).
pub const METRICS: &[MetricSpec] = &[MetricSpec::lower("CD_sq_pair", "squared Chamfer distance of the pc_norm'ed clouds")];

/// `CD_sq_pair`: the squared CD of the `pc_norm`'ed GT and prediction clouds (`M_rs[i][i]`).
pub fn point_metrics(pair: &PairPoints) -> Result<Metrics, ProtocolError> {
    let g = pc_norm(&pair.gt_p)?;
    let p = pc_norm(&pair.pred_p)?;
    Ok(vec![("CD_sq_pair".into(), cd_squared(&g, &p)?)])
}

/// A square or rectangular matrix of CDs, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Matrix {
    pub fn at(&self, r: usize, c: usize) -> f64 {
        self.data[r * self.cols + c]
    }
    /// Builds `M[i][j] = f(i, j)`.
    pub fn from_fn(rows: usize, cols: usize, f: impl Fn(usize, usize) -> f64) -> Matrix {
        let data = (0..rows * cols).map(|k| f(k / cols, k % cols)).collect();
        Matrix { rows, cols, data }
    }
}

/// The PivotMesh set figures, named as `compute_all_metrics` names them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SetMetrics {
    #[serde(rename = "lgan_mmd-CD")]
    pub mmd: f64,
    #[serde(rename = "lgan_mmd_smp-CD")]
    pub mmd_smp: f64,
    #[serde(rename = "lgan_cov-CD")]
    pub cov: f64,
    #[serde(rename = "1-NN-CD-acc")]
    pub nna_acc: f64,
    #[serde(rename = "1-NN-CD-acc_t")]
    pub nna_acc_t: f64,
    #[serde(rename = "1-NN-CD-acc_f")]
    pub nna_acc_f: f64,
    pub n_ref: usize,
    pub n_sample: usize,
}

/// First index of the smallest value (torch's `min` / `topk(k=1, largest=False)`: ties are not
/// specified by torch; the first is taken).
fn argmin(v: impl Iterator<Item = f64>) -> usize {
    let mut best = (f64::INFINITY, 0usize);
    for (i, x) in v.enumerate() {
        if x < best.0 {
            best = (x, i);
        }
    }
    best.1
}

/// MMD, COV and 1-NNA from the three CD matrices: `m_rs` (rows = references, columns = samples),
/// `m_rr`, `m_ss`.
pub fn set_metrics(
    m_rs: &Matrix,
    m_rr: &Matrix,
    m_ss: &Matrix,
) -> Result<SetMetrics, ProtocolError> {
    let (nr, ns) = (m_rs.rows, m_rs.cols);
    if nr == 0
        || ns == 0
        || (m_rr.rows, m_rr.cols) != (nr, nr)
        || (m_ss.rows, m_ss.cols) != (ns, ns)
    {
        return Err(ProtocolError::Invalid(format!(
            "CD matrices of shapes {}x{} (M_rs), {}x{} (M_rr), {}x{} (M_ss) do not fit together",
            m_rs.rows, m_rs.cols, m_rr.rows, m_rr.cols, m_ss.rows, m_ss.cols
        )));
    }
    // lgan_mmd_cov(M_rs.t()): per reference the min over samples; per sample the nearest reference
    let mmd = (0..nr)
        .map(|r| (0..ns).map(|s| m_rs.at(r, s)).fold(f64::INFINITY, f64::min))
        .sum::<f64>()
        / nr as f64;
    let mmd_smp = (0..ns)
        .map(|s| (0..nr).map(|r| m_rs.at(r, s)).fold(f64::INFINITY, f64::min))
        .sum::<f64>()
        / ns as f64;
    let nearest_refs: std::collections::BTreeSet<usize> = (0..ns)
        .map(|s| argmin((0..nr).map(|r| m_rs.at(r, s))))
        .collect();
    // float(len)/float(N_ref) → torch.tensor (float32) → float64
    let cov = ((nearest_refs.len() as f64 / nr as f64) as f32) as f64;
    // knn(M_rr, M_rs, M_ss, 1): pooled (refs label 1, samples label 0), diagonal +inf, per column
    // the row of the smallest entry predicts the label
    let n = nr + ns;
    let pooled = |i: usize, j: usize| -> f64 {
        if i == j {
            return f64::INFINITY;
        }
        match (i < nr, j < nr) {
            (true, true) => m_rr.at(i, j),
            (true, false) => m_rs.at(i, j - nr),
            (false, true) => m_rs.at(j, i - nr),
            (false, false) => m_ss.at(i - nr, j - nr),
        }
    };
    let (mut tp, mut fp, mut fn_, mut tn) = (0usize, 0usize, 0usize, 0usize);
    for j in 0..n {
        let nearest = argmin((0..n).map(|i| pooled(i, j)));
        let pred_ref = nearest < nr;
        match (j < nr, pred_ref) {
            (true, true) => tp += 1,
            (true, false) => fn_ += 1,
            (false, true) => fp += 1,
            (false, false) => tn += 1,
        }
    }
    let acc = (((tp + tn) as f32) / n as f32) as f64;
    let acc_t = tp as f64 / (tp as f64 + fn_ as f64 + 1e-10);
    let acc_f = tn as f64 / (tn as f64 + fp as f64 + 1e-10);
    Ok(SetMetrics {
        mmd,
        mmd_smp,
        cov,
        nna_acc: acc,
        nna_acc_t: acc_t,
        nna_acc_f: acc_f,
        n_ref: nr,
        n_sample: ns,
    })
}

/// The three CD matrices of two sets of normalised clouds (all of one point count).
pub fn cd_matrices(
    refs: &[Vec<[f64; 3]>],
    samples: &[Vec<[f64; 3]>],
) -> Result<(Matrix, Matrix, Matrix), ProtocolError> {
    let full = |a: &[Vec<[f64; 3]>], b: &[Vec<[f64; 3]>]| -> Result<Matrix, ProtocolError> {
        let mut data = Vec::with_capacity(a.len() * b.len());
        for x in a {
            for y in b {
                data.push(cd_squared(x, y)?);
            }
        }
        Ok(Matrix {
            rows: a.len(),
            cols: b.len(),
            data,
        })
    };
    Ok((
        full(refs, samples)?,
        full(refs, refs)?,
        full(samples, samples)?,
    ))
}

/// Centres of the `resolution³` grid cells on `[−0.5, 0.5]³` (`i/(resolution−1) − 0.5`, float32 as
/// `unit_cube_grid_point_cloud` stores them) whose float32 norm is ≤ 0.5.
pub fn jsd_grid(resolution: usize) -> Vec<[f64; 3]> {
    let spacing = 1.0 / (resolution as f64 - 1.0);
    let mut out = vec![];
    for i in 0..resolution {
        for j in 0..resolution {
            for k in 0..resolution {
                let c = [i, j, k].map(|t| (t as f64 * spacing - 0.5) as f32);
                let n = ((c[0] * c[0] + c[1] * c[1]) + c[2] * c[2]).sqrt();
                if n <= 0.5 {
                    out.push(c.map(f64::from));
                }
            }
        }
    }
    out
}

/// Point counts per grid cell over all clouds of a set (each point to its nearest cell centre).
fn occupancy(
    clouds: &[Vec<[f64; 3]>],
    grid: &kiddo::ImmutableKdTree<f64, 3>,
    cells: usize,
) -> Vec<f64> {
    use kiddo::SquaredEuclidean;
    let mut counts = vec![0.0; cells];
    for c in clouds {
        for p in c {
            let nn = grid
                .query(p)
                .nearest_one::<SquaredEuclidean<f64>>()
                .execute();
            counts[nn.item as usize] += 1.0;
        }
    }
    counts
}

/// Base-2 entropy of a normalised histogram (scipy's `entropy(p, base=2)`).
fn entropy2(p: &[f64]) -> f64 {
    -p.iter()
        .filter(|&&x| x > 0.0)
        .map(|&x| x * x.ln())
        .sum::<f64>()
        / 2f64.ln()
}

/// `jsd_between_point_cloud_sets(samples, refs, 28)`: JSD (base 2) of the two sets' grid
/// occupancy histograms. The clouds are used as given: after `pc_norm` they reach radius 1 while
/// the grid covers radius 0.5, so outer points snap to border cells, as in the peer.
pub fn jsd(
    samples: &[Vec<[f64; 3]>],
    refs: &[Vec<[f64; 3]>],
    resolution: usize,
) -> Result<f64, ProtocolError> {
    let grid = jsd_grid(resolution);
    let tree: kiddo::ImmutableKdTree<f64, 3> = kiddo::ImmutableKdTree::new_from_slice(&grid)
        .map_err(|e| ProtocolError::Invalid(format!("JSD grid: {e:?}")))?;
    let norm = |h: Vec<f64>| -> Result<Vec<f64>, ProtocolError> {
        let s: f64 = h.iter().sum();
        if s <= 0.0 {
            return Err(ProtocolError::Invalid(
                "JSD of an empty set of point clouds".into(),
            ));
        }
        Ok(h.iter().map(|x| x / s).collect())
    };
    let p = norm(occupancy(samples, &tree, grid.len()))?;
    let q = norm(occupancy(refs, &tree, grid.len()))?;
    let m: Vec<f64> = p.iter().zip(&q).map(|(a, b)| (a + b) / 2.0).collect();
    Ok(entropy2(&m) - (entropy2(&p) + entropy2(&q)) / 2.0)
}

/// `main`'s pairing: the first |S| references, both sets shuffled (seeded here; `torch.randperm`
/// unseeded in the peer), both cut to min(|S|, |R|, 1000). Returns (samples, references).
pub fn peer_pairing<T>(mut samples: Vec<T>, mut refs: Vec<T>, seed: u64) -> (Vec<T>, Vec<T>) {
    refs.truncate(samples.len());
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    samples.shuffle(&mut rng);
    refs.shuffle(&mut rng);
    let n = samples.len().min(refs.len()).min(MAX_SET);
    samples.truncate(n);
    refs.truncate(n);
    (samples, refs)
}
