//! The published evaluation protocols of the mesh-generation papers, one file each
//! (`shared/reference/protocols.md`): the frame each paper measures in, its sampler and sample
//! count, and its metric set under the paper's own metric names. Every metric is a small function
//! on points (or a mesh) so that it can be checked against the goldens computed by the peers' own
//! code on fixed point sets.
//!
//! | protocol | frame | samples | point metrics |
//! |---|---|---|---|
//! | `nautilus` | own AABB, longest side 1.9 | 1,024 | `CD` (unsquared, sum of means), `HD` |
//! | `bpt` | own AABB, longest side 1.9 | 1,024 | `CD`, `HD` (pcu) |
//! | `meshanythingv2` | GT's AABB, longest side 1, float32 | 10,000 | `CD` (torch.cdist float32) |
//! | `meshrcnn` | both × 10/GT's longest side, uncentred, float32 | 10,000 | `Chamfer-L2` (squared), NC, \|NC\|, P/R/F1@τ (%) |
//! | `treemeshgpt` (**unverified**) | GT's AABB centre, diagonal 1 | 10,000 | `CD`, `NC`, `AbsNC` |
//! | `freemesh` | own AABB, 1.9 (`pc_consistent`) | 16,384 | `CD`, `HD`; mesh metrics `BER`, `TS` |
//! | `pivotmesh` | each cloud: centroid, max radius 1 | 1,024 | `CD_sq_pair`; set metrics MMD/COV/1-NNA/JSD |

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use crate::distance::DistanceError;

pub mod bpt;
pub mod f32emu;
pub mod freemesh;
pub mod meshanythingv2;
pub mod meshrcnn;
pub mod nautilus;
pub mod nn;
pub mod pivotmesh;
mod point_metrics;
pub mod preset;
pub mod sampler;
pub mod treemeshgpt;

/// One evaluation protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    Nautilus,
    Bpt,
    MeshAnythingV2,
    MeshRcnn,
    TreeMeshGpt,
    FreeMesh,
    PivotMesh,
}

impl Protocol {
    /// Every protocol, in the order reports list them.
    pub const ALL: [Protocol; 7] = [
        Protocol::Nautilus,
        Protocol::Bpt,
        Protocol::MeshAnythingV2,
        Protocol::MeshRcnn,
        Protocol::TreeMeshGpt,
        Protocol::FreeMesh,
        Protocol::PivotMesh,
    ];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Nautilus => "nautilus",
            Protocol::Bpt => "bpt",
            Protocol::MeshAnythingV2 => "meshanythingv2",
            Protocol::MeshRcnn => "meshrcnn",
            Protocol::TreeMeshGpt => "treemeshgpt",
            Protocol::FreeMesh => "freemesh",
            Protocol::PivotMesh => "pivotmesh",
        }
    }

    /// False when the peer publishes no metric code, so the protocol is read from the paper text
    /// only (TreeMeshGPT). Reports using such a protocol must say so.
    pub fn verified(self) -> bool {
        !matches!(self, Protocol::TreeMeshGpt)
    }

    /// Surface samples per mesh in the peer's own evaluation.
    pub fn samples(self) -> usize {
        match self {
            Protocol::Nautilus | Protocol::Bpt | Protocol::PivotMesh => 1024,
            Protocol::MeshAnythingV2 | Protocol::MeshRcnn | Protocol::TreeMeshGpt => 10_000,
            Protocol::FreeMesh => 16_384,
        }
    }
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Protocol {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Protocol::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                let names: Vec<&str> = Protocol::ALL.iter().map(|p| p.name()).collect();
                format!(
                    "unknown protocol {s:?} (expected one of {})",
                    names.join(", ")
                )
            })
    }
}

/// Named metric values in the protocol's order.
pub type Metrics = Vec<(String, f64)>;

/// One per-pair metric of a protocol, under the peer's own name: what a run's rows and records
/// carry as the column and figure `<protocol>.<name>` (declared once, in the protocol's file).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetricSpec {
    pub name: &'static str,
    pub lower_is_better: bool,
    pub description: &'static str,
}

impl MetricSpec {
    pub const fn lower(name: &'static str, description: &'static str) -> MetricSpec {
        MetricSpec { name, lower_is_better: true, description }
    }
    pub const fn higher(name: &'static str, description: &'static str) -> MetricSpec {
        MetricSpec { name, lower_is_better: false, description }
    }
}

/// The inputs of the point metrics of one pair: surface samples with their (unit) face normals, in
/// raw mesh coordinates, and the AABB (`[min, max]`) of each mesh's referenced vertices, which
/// the frames are built from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairPoints {
    pub gt_p: Vec<[f64; 3]>,
    pub gt_n: Vec<[f64; 3]>,
    pub pred_p: Vec<[f64; 3]>,
    pub pred_n: Vec<[f64; 3]>,
    pub gt_bounds: [[f64; 3]; 2],
    pub pred_bounds: [[f64; 3]; 2],
}

/// Why a protocol's metric could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProtocolError {
    #[error(transparent)]
    Distance(#[from] DistanceError),
    #[error("the {what} bounding box has zero extent; the frame is undefined")]
    ZeroExtent { what: &'static str },
    #[error("{what}: normals ({normals}) and points ({points}) differ in number")]
    NormalCount {
        what: &'static str,
        points: usize,
        normals: usize,
    },
    #[error("point clouds of {a} and {b} points: {what} needs equal counts")]
    UnequalCounts {
        what: &'static str,
        a: usize,
        b: usize,
    },
    #[error("{0}")]
    Invalid(String),
}

/// Centre `(min+max)/2` and longest side of a box.
pub(crate) fn centre_and_longest(b: &[[f64; 3]; 2]) -> ([f64; 3], f64) {
    let c = [0, 1, 2].map(|k| (b[0][k] + b[1][k]) / 2.0);
    let s = (0..3)
        .map(|k| b[1][k] - b[0][k])
        .fold(f64::NEG_INFINITY, f64::max);
    (c, s)
}

/// Mean of `v` (sequential f64 sum).
pub(crate) fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Checks that every point has a normal.
pub(crate) fn check_normals(
    what: &'static str,
    p: &[[f64; 3]],
    n: &[[f64; 3]],
) -> Result<(), ProtocolError> {
    if p.len() != n.len() {
        return Err(ProtocolError::NormalCount {
            what,
            points: p.len(),
            normals: n.len(),
        });
    }
    Ok(())
}

/// trimesh's `merge_vertices` (default `tol.merge` = 1e−8): the new id of every vertex, equal for
/// positions that agree after `round(v·10⁸)` (numpy rounds half to even), numbered by first
/// occurrence.
pub(crate) fn trimesh_merge_vertices(positions: &[[f64; 3]]) -> Vec<u32> {
    let mut ids: std::collections::HashMap<[i64; 3], u32> = std::collections::HashMap::new();
    positions
        .iter()
        .map(|p| {
            let key = p.map(|c| (c * 1e8).round_ties_even() as i64);
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect()
}

impl PairPoints {
    /// Reads the arrays `gt_p`, `gt_n`, `pred_p`, `pred_n` ((N, 3) each) and `gt_bounds`,
    /// `pred_bounds` ((2, 3): min row, max row) of an opened `.npz`, as the golden point files
    /// store them. Errors name the file and the member.
    pub fn from_npz(z: &mesh::io::npz::Npz) -> Result<PairPoints, mesh::io::LoadError> {
        let bounds = |name: &str| -> Result<[[f64; 3]; 2], mesh::io::LoadError> {
            let a = z.array(name)?;
            if a.shape != [2, 3] {
                return Err(mesh::io::LoadError::Parse {
                    path: z.path().to_path_buf(),
                    at: mesh::io::Location::Item(format!("member {name}.npy")),
                    message: format!("shape {:?} is not (2, 3) (min row, max row)", a.shape),
                });
            }
            let d = &a.data;
            Ok([[d[0], d[1], d[2]], [d[3], d[4], d[5]]])
        };
        Ok(PairPoints {
            gt_p: z.rows3("gt_p")?,
            gt_n: z.rows3("gt_n")?,
            pred_p: z.rows3("pred_p")?,
            pred_n: z.rows3("pred_n")?,
            gt_bounds: bounds("gt_bounds")?,
            pred_bounds: bounds("pred_bounds")?,
        })
    }
}
