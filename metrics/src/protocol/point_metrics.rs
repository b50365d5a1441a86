//! One protocol's point metrics by name: the dispatch from [`Protocol`] to the peer's own file.

use super::{bpt, freemesh, meshanythingv2, meshrcnn, nautilus, pivotmesh, treemeshgpt, Metrics, PairPoints, Protocol, ProtocolError};

impl Protocol {
    /// Every point metric of the protocol on one pair of point sets, under the peer's names, in a
    /// fixed order.
    pub fn point_metrics(self, pair: &PairPoints) -> Result<Metrics, ProtocolError> {
        match self {
            Protocol::Nautilus => nautilus::point_metrics(pair),
            Protocol::Bpt => bpt::point_metrics(pair),
            Protocol::MeshAnythingV2 => meshanythingv2::point_metrics(pair),
            Protocol::MeshRcnn => meshrcnn::point_metrics(pair, &meshrcnn::THRESHOLDS),
            Protocol::TreeMeshGpt => treemeshgpt::point_metrics(pair),
            Protocol::FreeMesh => freemesh::point_metrics(pair),
            Protocol::PivotMesh => pivotmesh::point_metrics(pair),
        }
    }
}
