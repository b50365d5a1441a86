//! Open3D's `HalfEdgeTriangleMesh::CreateFromTriangleMesh` as TreeMeshGPT uses it (Open3D 0.18,
//! `cpp/open3d/geometry/HalfEdgeTriangleMesh.cpp`), including its purges and its two errors:
//!
//! 1. purge: `RemoveDuplicatedVertices` (exactly equal positions, first occurrence kept),
//!    `RemoveDuplicatedTriangles` (the same triangle up to **rotation** only, first kept; a reversed
//!    copy survives), `RemoveUnreferencedVertices` (compacted, order kept), then
//!    `RemoveDegenerateTriangles` (a repeated index);
//! 2. half-edge `3i + k` of triangle `i` runs `t[k] → t[(k+1) % 3]`, its `next` is `3i + (k+1) % 3`;
//!    a triangle one of whose directed edges already exists fails with
//!    "ComputeHalfEdges failed. Duplicated half-edges." (a non-manifold edge or an orientation flip);
//! 3. the twin is the half-edge with the reversed vertex pair (`None` on a boundary);
//! 4. a vertex with more than one outgoing boundary half-edge fails with
//!    "ComputeHalfEdges failed. Invalid vertex." (two boundary fans meeting at a vertex).
//!
//! Step 4 runs only when step 2 passed for every triangle, as in Open3D.

use mesh::fasthash::FastMap as HashMap;

use mesh::QuantizedMesh;

/// Open3D's message for a directed edge used twice.
pub const DUPLICATED_HALF_EDGES: &str = "ComputeHalfEdges failed. Duplicated half-edges.";
/// Open3D's message for a vertex with two boundary half-edges going out.
pub const INVALID_VERTEX: &str = "ComputeHalfEdges failed. Invalid vertex.";

/// One directed edge of a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HalfEdge {
    pub from: u32,
    pub to: u32,
    pub next: u32,
    pub twin: Option<u32>,
}

/// A purged mesh with its half-edges (`half_edges[3i + k]` belongs to `mesh.faces[i]`).
#[derive(Clone, Debug, PartialEq)]
pub struct HalfEdgeMesh {
    pub mesh: QuantizedMesh,
    pub half_edges: Vec<HalfEdge>,
}

/// What the purge removed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Purged {
    pub vertices_duplicate: usize,
    pub triangles_duplicate: usize,
    pub vertices_unreferenced: usize,
    pub triangles_degenerate: usize,
}

/// Builds the half-edge mesh; `Err` carries Open3D's own message.
///
/// Open3D leaves a vertex used only by degenerate triangles in place (its unreferenced-vertex
/// purge runs before the degenerate one) and then indexes that vertex's empty half-edge list,
/// which is undefined behaviour; such a vertex is dropped here instead. The reference pipeline never
/// gets there (collapsed faces are removed before), only arbitrary `encode` input can.
pub fn create_from_triangle_mesh(input: &QuantizedMesh) -> Result<(HalfEdgeMesh, Purged), &'static str> {
    let mut purged = Purged::default();
    // RemoveDuplicatedVertices
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity_and_hasher(input.vertices.len(), Default::default());
    let mut vertices = Vec::with_capacity(input.vertices.len());
    let remap: Vec<u32> = input
        .vertices
        .iter()
        .map(|v| {
            *first.entry(*v).or_insert_with(|| {
                vertices.push(*v);
                (vertices.len() - 1) as u32
            })
        })
        .collect();
    purged.vertices_duplicate = input.vertices.len() - vertices.len();
    let faces: Vec<[u32; 3]> = input.faces.iter().map(|f| f.map(|i| remap[i as usize])).collect();
    // RemoveDuplicatedTriangles: key = the rotation starting at the smallest index.
    let mut seen: HashMap<[u32; 3], ()> = HashMap::with_capacity_and_hasher(faces.len(), Default::default());
    let mut kept = Vec::with_capacity(faces.len());
    for f in faces {
        let m = (0..3).min_by_key(|&k| f[k]).unwrap();
        let key = [f[m], f[(m + 1) % 3], f[(m + 2) % 3]];
        if seen.insert(key, ()).is_none() {
            kept.push(f);
        } else {
            purged.triangles_duplicate += 1;
        }
    }
    // RemoveDegenerateTriangles (moved before the unreferenced purge, see the docs above).
    let before = kept.len();
    kept.retain(|f| f[0] != f[1] && f[0] != f[2] && f[1] != f[2]);
    purged.triangles_degenerate = before - kept.len();
    // RemoveUnreferencedVertices
    let mut used = vec![false; vertices.len()];
    for f in &kept {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let mut new_id = vec![u32::MAX; vertices.len()];
    let mut compact = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if used[i] {
            new_id[i] = compact.len() as u32;
            compact.push(*v);
        }
    }
    purged.vertices_unreferenced = vertices.len() - compact.len();
    for f in kept.iter_mut() {
        *f = f.map(|i| new_id[i as usize]);
    }
    let mesh = QuantizedMesh { levels: input.levels, vertices: compact, faces: kept };

    // Half-edges, failing on the first triangle that repeats a directed edge.
    let mut index: HashMap<(u32, u32), u32> = HashMap::with_capacity_and_hasher(mesh.faces.len() * 3, Default::default());
    let mut half_edges = Vec::with_capacity(mesh.faces.len() * 3);
    for (i, t) in mesh.faces.iter().enumerate() {
        let base = 3 * i as u32;
        let pairs = [0, 1, 2].map(|k| (t[k], t[(k + 1) % 3]));
        if pairs.iter().any(|p| index.contains_key(p)) {
            return Err(DUPLICATED_HALF_EDGES);
        }
        for (k, &(from, to)) in pairs.iter().enumerate() {
            half_edges.push(HalfEdge { from, to, next: base + ((k as u32 + 1) % 3), twin: None });
            index.insert((from, to), base + k as u32);
        }
    }
    for he in half_edges.iter_mut() {
        he.twin = index.get(&(he.to, he.from)).copied();
    }
    let mut boundary_out = vec![0u8; mesh.vertices.len()];
    for he in &half_edges {
        if he.twin.is_none() {
            let b = &mut boundary_out[he.from as usize];
            *b += 1;
            if *b > 1 {
                return Err(INVALID_VERTEX);
            }
        }
    }
    Ok((HalfEdgeMesh { mesh, half_edges }, purged))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(faces: Vec<[u32; 3]>, n: u32) -> QuantizedMesh {
        QuantizedMesh { levels: 128, vertices: (0..n).map(|i| [i, 0, 0]).collect(), faces }
    }

    #[test]
    fn rotated_copy_is_purged_reversed_copy_fails() {
        let (hm, p) = create_from_triangle_mesh(&q(vec![[0, 1, 2], [1, 2, 0]], 3)).unwrap();
        assert_eq!((hm.mesh.faces.len(), p.triangles_duplicate), (1, 1));
        assert_eq!(create_from_triangle_mesh(&q(vec![[0, 1, 2], [0, 1, 3]], 4)).unwrap_err(), DUPLICATED_HALF_EDGES);
        // reversed copy: no repeated directed edge, twins everywhere
        let (hm, _) = create_from_triangle_mesh(&q(vec![[0, 1, 2], [2, 1, 0]], 3)).unwrap();
        assert!(hm.half_edges.iter().all(|h| h.twin.is_some()));
    }

    #[test]
    fn bow_tie_is_an_invalid_vertex() {
        // two triangles sharing only vertex 0
        assert_eq!(create_from_triangle_mesh(&q(vec![[0, 1, 2], [0, 3, 4]], 5)).unwrap_err(), INVALID_VERTEX);
    }

    #[test]
    fn half_edge_layout_follows_open3d() {
        let (hm, _) = create_from_triangle_mesh(&q(vec![[0, 1, 2], [2, 1, 3]], 4)).unwrap();
        assert_eq!(hm.half_edges[1], HalfEdge { from: 1, to: 2, next: 2, twin: Some(3) });
        assert_eq!(hm.half_edges[5], HalfEdge { from: 3, to: 2, next: 3, twin: None });
    }
}
