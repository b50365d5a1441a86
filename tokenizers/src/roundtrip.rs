//! Round-trip comparison: does a decoded mesh hold exactly the encoded faces?

use std::collections::HashMap;

use mesh::QuantizedMesh;

/// Canonical key of a face given as corner coordinates: rotated so the smallest corner is first
/// (orientation kept) or fully sorted (orientation ignored).
pub fn face_key(mut f: [[u32; 3]; 3], keep_orientation: bool) -> [[u32; 3]; 3] {
    if keep_orientation {
        // smallest rotation, so faces with a repeated corner get one key too
        let m = (0..3).min_by_key(|&i| [f[i], f[(i + 1) % 3], f[(i + 2) % 3]]).unwrap();
        f.rotate_left(m);
    } else {
        f.sort_unstable();
    }
    f
}

/// Multiset of canonical face keys of a quantised mesh.
pub fn face_multiset(m: &QuantizedMesh, keep_orientation: bool) -> HashMap<[[u32; 3]; 3], usize> {
    let mut out = HashMap::with_capacity(m.faces.len());
    for f in m.face_coords() {
        *out.entry(face_key(f, keep_orientation)).or_insert(0) += 1;
    }
    out
}

/// True when `a` and `b` hold the same faces as a multiset (by grid coordinates).
pub fn same_faces(a: &QuantizedMesh, b: &QuantizedMesh, keep_orientation: bool) -> bool {
    a.faces.len() == b.faces.len() && face_multiset(a, keep_orientation) == face_multiset(b, keep_orientation)
}

/// Undirected edges of a quantised mesh by corner coordinates (each edge once, smaller corner
/// first, sorted); edges of a collapsed corner pair are left out.
pub fn edge_set(m: &QuantizedMesh) -> Vec<[[u32; 3]; 2]> {
    let mut out: Vec<[[u32; 3]; 2]> = Vec::with_capacity(m.faces.len() * 3);
    for f in m.face_coords() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            if a != b {
                out.push(if a < b { [a, b] } else { [b, a] });
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// True when `a` and `b` have the same edge graph on the grid ([`edge_set`]): the round trip of a
/// scheme whose reference decoder recovers faces lossily ([`crate::Tokenizer::lossy_faces`]).
pub fn same_edges(a: &QuantizedMesh, b: &QuantizedMesh) -> bool {
    // Packed keys (21 bits per coordinate keep the lexicographic order, so sorted packed lists are
    // equal exactly when the sorted corner lists are); wider coordinates (none occur) compare unpacked.
    let wide = |m: &QuantizedMesh| m.vertices.iter().flatten().any(|&c| c >= 1 << 21);
    if wide(a) || wide(b) {
        return edge_set(a) == edge_set(b);
    }
    // On 128-level grids a corner is 21 bits and a whole edge one u64 (smaller corner high, so the
    // order is the pairs' order), which sorts faster than pairs.
    let narrow = |m: &QuantizedMesh| m.vertices.iter().flatten().all(|&c| c < 1 << 7);
    if narrow(a) && narrow(b) {
        return packed_edge_keys(a) == packed_edge_keys(b);
    }
    packed_edge_set(a) == packed_edge_set(b)
}

/// [`edge_set`] with every coordinate below 2^7: an edge as one `u64`, its corners packed in 21
/// bits each, the smaller one in the high bits.
fn packed_edge_keys(m: &QuantizedMesh) -> Vec<u64> {
    let pack = |[x, y, z]: [u32; 3]| (x as u64) << 14 | (y as u64) << 7 | z as u64;
    let mut out: Vec<u64> = Vec::with_capacity(m.faces.len() * 3);
    for f in &m.faces {
        let c = f.map(|i| pack(m.vertices[i as usize]));
        for k in 0..3 {
            let (a, b) = (c[k], c[(k + 1) % 3]);
            if a != b {
                out.push(a.min(b) << 21 | a.max(b));
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// [`edge_set`] with every corner packed into 63 bits of a `u64`.
fn packed_edge_set(m: &QuantizedMesh) -> Vec<(u64, u64)> {
    let pack = |[x, y, z]: [u32; 3]| (x as u64) << 42 | (y as u64) << 21 | z as u64;
    let mut out: Vec<(u64, u64)> = Vec::with_capacity(m.faces.len() * 3);
    for f in &m.faces {
        let c = f.map(|i| pack(m.vertices[i as usize]));
        for k in 0..3 {
            let (a, b) = (c[k], c[(k + 1) % 3]);
            if a != b {
                out.push(if a < b { (a, b) } else { (b, a) });
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random mesh on a `span`-level grid: few distinct points, so edges repeat and collapse.
    fn random_mesh(seed: &mut u64, faces: usize, span: u32) -> QuantizedMesh {
        let mut next = |k: u32| {
            *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (*seed >> 33) as u32 % k
        };
        let nv = 3 + next(12);
        let vertices = (0..nv).map(|_| [next(span), next(span), next(span)]).collect();
        let faces = (0..faces).map(|_| [next(nv), next(nv), next(nv)]).collect();
        QuantizedMesh { levels: span, vertices, faces }
    }

    #[test]
    fn one_key_edges_equal_the_edge_sets() {
        let mut seed = 11u64;
        for span in [2u32, 128, 512] {
            for faces in [0usize, 1, 3, 20] {
                for _ in 0..200 {
                    let a = random_mesh(&mut seed, faces, span);
                    let mut b = random_mesh(&mut seed, faces, span);
                    assert_eq!(same_edges(&a, &b), edge_set(&a) == edge_set(&b));
                    b.faces = a.faces.iter().rev().map(|f| [f[1], f[0], f[2]]).collect();
                    b.vertices = a.vertices.clone();
                    assert!(same_edges(&a, &b));
                    if span <= 128 {
                        let pairs: Vec<(u64, u64)> = edge_set(&a)
                            .iter()
                            .map(|[p, q]| {
                                let k = |c: &[u32; 3]| (c[0] as u64) << 14 | (c[1] as u64) << 7 | c[2] as u64;
                                (k(p), k(q))
                            })
                            .collect();
                        let keys: Vec<(u64, u64)> = packed_edge_keys(&a).iter().map(|&e| (e >> 21, e & ((1 << 21) - 1))).collect();
                        assert_eq!(keys, pairs);
                    }
                }
            }
        }
    }
}
