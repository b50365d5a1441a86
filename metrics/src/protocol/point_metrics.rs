//! One protocol's point metrics and their declarations by name: the dispatch from [`Protocol`]
//! to the peer's own file.

use super::{bpt, freemesh, meshanythingv2, meshrcnn, nautilus, pivotmesh, treemeshgpt, MetricSpec, Metrics, PairPoints, Protocol, ProtocolError};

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

    /// Every per-pair metric the preset can report ([`super::preset::metrics_of_pair`], plus FreeMesh's
    /// `TS` on OBJ predictions), in report order. Summary-level figures (MeshAnythingV2's
    /// `success_ratio`) are not per-pair metrics and are not listed.
    pub fn metric_specs(self) -> &'static [MetricSpec] {
        match self {
            Protocol::Nautilus => nautilus::METRICS,
            Protocol::Bpt => bpt::METRICS,
            Protocol::MeshAnythingV2 => meshanythingv2::METRICS,
            Protocol::MeshRcnn => meshrcnn::METRICS,
            Protocol::TreeMeshGpt => treemeshgpt::METRICS,
            Protocol::FreeMesh => freemesh::METRICS,
            Protocol::PivotMesh => pivotmesh::METRICS,
        }
    }
}
