//! A protocol as a preset of `meshbench eval --protocol`: sample both meshes of a pair (seeded,
//! the protocol's count, normals kept), build the bounds its frame needs, compute its point
//! metrics and its mesh metrics; then aggregate over a method's pairs either meshbench's way
//! (mean over the evaluated pairs, failures counted and listed) or the peer's
//! ([`Aggregation::Peer`]: BPT drops failures silently, MeshAnythingV2 reports −1 when no pair
//! evaluated, Mesh R-CNN's evaluation aborts on the first failure).

use mesh::Mesh;
use serde::Serialize;

use super::{
    freemesh, meshanythingv2, sampler::sample_with_normals, Metrics, PairPoints, Protocol,
    ProtocolError,
};
use crate::distance::{referenced_aabb, DistanceError};
use crate::sampling::sub_seed;

fn bounds_of(m: &Mesh, all_vertices: bool) -> Result<[[f64; 3]; 2], ProtocolError> {
    let b = if all_vertices {
        m.aabb()
    } else {
        referenced_aabb(m)
    }
    .ok_or(DistanceError::NoVertices)?;
    Ok([b.min, b.max])
}

/// The inputs of [`Protocol::point_metrics`] for one pair of meshes: `samples` points per mesh
/// (with their face normals) from independent streams of `seed` (GT stream 0, prediction
/// stream 1), in raw coordinates, and the bounds the protocol's frame is built from: Mesh R-CNN's
/// box covers all vertices (PyTorch3D), the others the referenced ones (trimesh's `bounds`).
pub fn sample_pair(
    protocol: Protocol,
    gt: &Mesh,
    pred: &Mesh,
    samples: usize,
    seed: u64,
) -> Result<PairPoints, ProtocolError> {
    let (gt_p, gt_n) =
        sample_with_normals(gt, samples, sub_seed(seed, 0)).map_err(DistanceError::from)?;
    let (pred_p, pred_n) =
        sample_with_normals(pred, samples, sub_seed(seed, 1)).map_err(DistanceError::from)?;
    let all = protocol == Protocol::MeshRcnn;
    Ok(PairPoints {
        gt_p,
        gt_n,
        pred_p,
        pred_n,
        gt_bounds: bounds_of(gt, all)?,
        pred_bounds: bounds_of(pred, all)?,
    })
}

/// Every metric of `protocol` on one pair of meshes whose points [`sample_pair`] drew:
/// [`Protocol::point_metrics`], then the protocol's mesh metrics (FreeMesh `BER`/`BER_noprocess`
/// of the prediction, MeshAnythingV2 `face_ratio`).
pub fn metrics_of_pair(
    protocol: Protocol,
    pair: &PairPoints,
    gt: &Mesh,
    pred: &Mesh,
) -> Result<Metrics, ProtocolError> {
    let mut m = protocol.point_metrics(pair)?;
    match protocol {
        Protocol::FreeMesh => {
            m.push((
                "BER".into(),
                freemesh::boundary_edge_rate(pred, freemesh::BerLoad::Process).ber,
            ));
            m.push((
                "BER_noprocess".into(),
                freemesh::boundary_edge_rate(pred, freemesh::BerLoad::NoProcess).ber,
            ));
        }
        Protocol::MeshAnythingV2 => {
            if let Some(r) = meshanythingv2::face_ratio(gt, pred) {
                m.push(("face_ratio".into(), r));
            }
        }
        _ => {}
    }
    Ok(m)
}

/// [`sample_pair`] then [`metrics_of_pair`].
pub fn evaluate_pair(
    protocol: Protocol,
    gt: &Mesh,
    pred: &Mesh,
    samples: usize,
    seed: u64,
) -> Result<Metrics, ProtocolError> {
    let pair = sample_pair(protocol, gt, pred, samples, seed)?;
    metrics_of_pair(protocol, &pair, gt, pred)
}

/// How failures enter a method's means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Aggregation {
    /// meshbench: the mean over the evaluated pairs, with n_evaluated / n_expected and every
    /// failure listed.
    Counted,
    /// The peer's own handling (`--peer-failures`).
    Peer,
}

/// One metric's aggregate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricMean {
    pub name: String,
    /// `None` when no pair has the metric (or the peer's evaluation would have aborted).
    pub mean: Option<f64>,
    pub n: usize,
}

/// A method's figures under one protocol.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PresetSummary {
    pub protocol: Protocol,
    pub method: String,
    pub aggregation: Aggregation,
    pub verified: bool,
    pub n_expected: usize,
    pub n_evaluated: usize,
    /// `(stem, reason)`; empty under the peer's aggregation when the peer drops failures silently
    /// (the count stays in `n_expected − n_evaluated`).
    pub failures: Vec<(String, String)>,
    pub metrics: Vec<MetricMean>,
    /// What the aggregation did with failures, in words, for the report.
    pub note: String,
}

/// What the peer does with a failing pair, in words.
pub fn peer_failure_rule(p: Protocol) -> &'static str {
    match p {
        Protocol::Bpt => "BPT's metrics.py prints the exception and drops the mesh from the mean; the count is never shown",
        Protocol::MeshAnythingV2 => "MeshAnythingV2 skips a pair that raises; a mean over no pair is the sentinel -1",
        Protocol::MeshRcnn => "PyTorch3D raises on an empty or non-finite mesh, which aborts the peer's whole evaluation",
        Protocol::PivotMesh => "PivotMesh prints the exception and skips the mesh",
        Protocol::FreeMesh => "FreeMesh ships no driver: failure handling unknown; treated like BPT (dropped)",
        Protocol::TreeMeshGpt => "TreeMeshGPT ships no metric code: failure handling unknown; treated like BPT (dropped)",
        Protocol::Nautilus => "the Nautilus paper does not say; treated like BPT (dropped)",
    }
}

/// Aggregates one method's rows `(stem, metrics or error)` under `protocol`.
pub fn summarize(
    protocol: Protocol,
    method: &str,
    rows: &[(String, Result<Metrics, String>)],
    aggregation: Aggregation,
) -> PresetSummary {
    let mut names: Vec<String> = vec![];
    for (_, r) in rows {
        if let Ok(m) = r {
            for (k, _) in m {
                if !names.contains(k) {
                    names.push(k.clone());
                }
            }
        }
    }
    if names.is_empty() && aggregation == Aggregation::Peer && protocol == Protocol::MeshAnythingV2 {
        // no pair evaluated: the peer still prints its means, as -1
        names = vec!["CD".into(), "face_ratio".into()];
    }
    let failures: Vec<(String, String)> = rows
        .iter()
        .filter_map(|(s, r)| r.as_ref().err().map(|e| (s.clone(), e.clone())))
        .collect();
    let n_evaluated = rows.len() - failures.len();
    let aborted =
        aggregation == Aggregation::Peer && protocol == Protocol::MeshRcnn && !failures.is_empty();
    let mut metrics: Vec<MetricMean> = names
        .iter()
        .map(|name| {
            let vals: Vec<f64> = rows
                .iter()
                .filter_map(|(_, r)| r.as_ref().ok())
                .filter_map(|m| m.iter().find(|(k, _)| k == name).map(|x| x.1))
                .collect();
            let mean = if aborted {
                None
            } else if vals.is_empty() {
                (aggregation == Aggregation::Peer && protocol == Protocol::MeshAnythingV2)
                    .then_some(-1.0)
            } else {
                Some(vals.iter().sum::<f64>() / vals.len() as f64)
            };
            MetricMean {
                name: name.clone(),
                mean,
                n: vals.len(),
            }
        })
        .collect();
    if protocol == Protocol::MeshAnythingV2 {
        let r = meshanythingv2::success_ratio(n_evaluated, rows.len());
        metrics.push(MetricMean {
            name: "success_ratio".into(),
            mean: r,
            n: rows.len(),
        });
    }
    let note = match aggregation {
        Aggregation::Counted => format!(
            "means over the {n_evaluated} evaluated of {} pairs; every failure is listed",
            rows.len()
        ),
        Aggregation::Peer => format!(
            "peer aggregation (--peer-failures): {}",
            peer_failure_rule(protocol)
        ),
    };
    let silent = aggregation == Aggregation::Peer && protocol != Protocol::MeshRcnn;
    PresetSummary {
        protocol,
        method: method.to_string(),
        aggregation,
        verified: protocol.verified(),
        n_expected: rows.len(),
        n_evaluated,
        failures: if silent { vec![] } else { failures },
        metrics,
        note,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<(String, Result<Metrics, String>)> {
        vec![
            ("a".into(), Ok(vec![("CD".into(), 1.0)])),
            ("b".into(), Err("broken".into())),
            ("c".into(), Ok(vec![("CD".into(), 3.0)])),
        ]
    }

    #[test]
    fn failures_are_counted_or_handled_as_the_peer_does() {
        let s = summarize(Protocol::Bpt, "m", &rows(), Aggregation::Counted);
        assert_eq!((s.n_expected, s.n_evaluated, s.failures.len()), (3, 2, 1));
        assert_eq!(s.metrics[0].mean, Some(2.0));
        let p = summarize(Protocol::Bpt, "m", &rows(), Aggregation::Peer);
        assert!(p.failures.is_empty() && p.metrics[0].mean == Some(2.0));
        let r = summarize(Protocol::MeshRcnn, "m", &rows(), Aggregation::Peer);
        assert_eq!(r.metrics[0].mean, None);
        let none: Vec<(String, Result<Metrics, String>)> = vec![("a".into(), Err("x".into()))];
        let m = summarize(Protocol::MeshAnythingV2, "m", &none, Aggregation::Peer);
        let names: Vec<&str> = m.metrics.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names, ["CD", "face_ratio", "success_ratio"]);
        assert_eq!(m.metrics.iter().map(|x| x.mean).collect::<Vec<_>>(), [Some(-1.0), Some(-1.0), Some(0.0)]);
        let c = summarize(Protocol::MeshAnythingV2, "m", &none, Aggregation::Counted);
        assert!(c.metrics.iter().all(|x| x.name == "success_ratio"));
    }

    #[test]
    fn a_perfect_copy_scores_the_floor_under_every_protocol() {
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        );
        for p in Protocol::ALL {
            let r = evaluate_pair(p, &m, &m, 256, 3).unwrap();
            assert!(r.iter().all(|(_, v)| v.is_finite()), "{p}: {r:?}");
            assert_eq!(r, evaluate_pair(p, &m, &m, 256, 3).unwrap(), "{p}: seeded");
            // The declared metrics are the ones computed, in order (TS needs an OBJ file).
            let names: Vec<&str> = r.iter().map(|(k, _)| k.as_str()).collect();
            let declared: Vec<&str> = p.metric_specs().iter().map(|s| s.name).filter(|n| *n != "TS").collect();
            assert_eq!(names, declared, "{p}");
        }
    }
}
