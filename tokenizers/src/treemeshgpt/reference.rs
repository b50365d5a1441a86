//! TreeMeshGPT's own preprocessing (`reference` protocol), bit-exact with `sail-sg/TreeMeshGPT`
//! @ `35821582` (`fns.py`: `process_mesh`, `quantize_remove_duplicates`, the vertex sort of
//! `prepare_halfedge_mesh`) with augmentation off, at the repo's 7 bits (tokenizers-2.md §3.1):
//!
//! 1. Open3D 0.18 reads OBJ through assimp: only the vertices the faces use survive (re-indexed by
//!    first use; the vertex order is canonicalised in step 6, so only the bounding box depends on
//!    which survive), and each number is parsed to f32 by assimp's `fast_atoreal_move<float>`, which
//!    is not correctly rounded ([`assimp_f32`]). Even tiny values count: `-2.4e-16` read as 0 instead
//!    of a tiny negative moves a vertex at the bbox centre from 63 to 64 (two synthetic goldens).
//! 2. Centre on the bbox centre `0.5·(min + max)`; divide by `sqrt(Σ extent²) + 1e-6` (the bbox
//!    **diagonal**, extents recomputed on the centred vertices, as numpy does); if any coordinate is
//!    above 0.5 or below −0.5 multiply everything by 0.97; clip to `[−0.5, 0.5]`. All in f64.
//! 3. `q = round_half_even((v + 0.5)·127 / 1)`: **127 steps, 128 levels, both ends hit exactly**.
//! 4. The f32 dequantisation `q/127 − 0.5` is injective on `0..=127`, so trimesh's merge of
//!    exactly equal vertices is a merge of equal `q`.
//! 5. Faces with two corners at the same position ("collapsed") are dropped.
//! 6. Vertices are sorted by (z, y, x) ascending (`np.lexsort((x, y, z))`; unique, so total) and
//!    the faces remapped. Faces keep the file's order and corner rotation; vertices no face uses
//!    any more are dropped (Open3D's half-edge construction drops them, order kept).
//!
//! What follows in the reference (Open3D's half-edge construction with its purges and its
//! rejections, the face sort and rotation) is the tokenizer's own ordering and runs in
//! [`super::TreeMeshGpt::encode`], so it applies under the `common` protocol too.
//!
//! Known limit: [`assimp_f32`] works from the f64 the project's loader parsed, re-deriving the
//! file's text as its shortest round-trip form; a file that spells a number differently (more
//! than 17 digits, trailing zeros, an exponent above 1e-4) can differ from assimp in the last f32
//! ulp. Faces: assimp splits an OBJ into one mesh per material and Open3D concatenates them,
//! which could change which of two rotated duplicate faces is kept; the file's face order is
//! used here. All 30 goldens and the corpus figures (678 ok / 822 rejected) agree; on this data a
//! correctly rounded `v as f32` agrees too, while skipping the f32 step breaks two corpus goldens.

use std::fmt::Write as _;

use mesh::prep::{CleanReport, PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

/// Grid levels at the repo's `quant_bit = 7`.
pub const TREEMESHGPT_LEVELS: u32 = 128;

/// Quantisation steps (`2**quant_bit − 1`).
const STEPS: f64 = 127.0;

/// Steps 1–3: the referenced vertices, normalised and quantised; `None` for vertices no face
/// uses (they do not exist for Open3D).
pub fn treemeshgpt_quantize(mesh: &Mesh) -> Result<Vec<Option<[u32; 3]>>, PrepError> {
    let mut referenced = vec![false; mesh.positions.len()];
    for f in &mesh.faces {
        for &i in f {
            *referenced.get_mut(i as usize).ok_or(PrepError::NoVertices)? = true;
        }
    }
    let pos: Vec<(usize, [f64; 3])> = mesh
        .positions
        .iter()
        .enumerate()
        .filter(|&(i, _)| referenced[i])
        .map(|(i, p)| (i, p.map(|c| assimp_f32(c) as f64)))
        .collect();
    if pos.is_empty() {
        return Err(PrepError::NoVertices);
    }
    if let Some(&(i, _)) = pos.iter().find(|(_, p)| p.iter().any(|c| !c.is_finite())) {
        return Err(PrepError::NonFinite(i));
    }
    let bbox = |pts: &[(usize, [f64; 3])]| {
        let mut lo = pts[0].1;
        let mut hi = pts[0].1;
        for (_, p) in pts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    };
    // center_vertices
    let (lo, hi) = bbox(&pos);
    let centre: [f64; 3] = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let mut pos: Vec<(usize, [f64; 3])> =
        pos.into_iter().map(|(i, p)| (i, [0, 1, 2].map(|k| p[k] - centre[k]))).collect();
    // normalize_vertices_scale: extents of the centred vertices, numpy's sequential sum of squares
    let (lo, hi) = bbox(&pos);
    let ext: [f64; 3] = [0, 1, 2].map(|k| hi[k] - lo[k]);
    let scale = ((0.0 + ext[0] * ext[0]) + ext[1] * ext[1] + ext[2] * ext[2]).sqrt();
    let div = scale + 1e-6;
    for (_, p) in pos.iter_mut() {
        *p = p.map(|c| c / div);
    }
    let max = pos.iter().flat_map(|(_, p)| *p).fold(f64::NEG_INFINITY, f64::max);
    let min = pos.iter().flat_map(|(_, p)| *p).fold(f64::INFINITY, f64::min);
    if max > 0.5 || min.abs() > 0.5 {
        for (_, p) in pos.iter_mut() {
            *p = p.map(|c| c * 0.97);
        }
    }
    let mut out = vec![None; mesh.positions.len()];
    for (i, p) in pos {
        out[i] = Some(p.map(|c| quantize(c.clamp(-0.5, 0.5))));
    }
    Ok(out)
}

/// The f32 assimp's OBJ reader (`fast_atoreal_move<float>`) makes of the number `v` was read from.
/// The file's text is taken to be `v`'s shortest round-trip decimal form, with an exponent below
/// 1e-4 as Python's `repr` and C's `%g` write it: the integer part as f32 plus the first 15
/// fraction digits (an integer times `10^-digits` in f64, cast to f32), added in f32, then times
/// `powf(10, exponent)` in f32. Not correctly rounded, unlike `v as f32`.
pub fn assimp_f32(v: f64) -> f32 {
    if !v.is_finite() {
        return v as f32;
    }
    const TABLE: [f64; 16] = [
        0.0,
        0.1,
        0.01,
        0.001,
        0.0001,
        0.00001,
        0.000001,
        0.0000001,
        0.00000001,
        0.000000001,
        0.0000000001,
        0.00000000001,
        0.000000000001,
        0.0000000000001,
        0.00000000000001,
        0.000000000000001,
    ];
    let a = v.abs();
    // The text is written into a stack buffer (this runs for every coordinate of every mesh; a
    // `String` per number was a visible share of the preparation); the longest f64 written
    // without an exponent has 309 digits.
    let mut buf = TextBuf { bytes: [0; 512], len: 0 };
    let written = if a != 0.0 && a < 1e-4 { write!(buf, "{a:e}") } else { write!(buf, "{a}") };
    written.expect("an f64 fits the buffer");
    let text = std::str::from_utf8(&buf.bytes[..buf.len]).expect("formatted numbers are ASCII");
    let (mantissa, exponent) = match text.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (text, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let int: u64 = int.parse().unwrap_or(0); // assimp gives 0 on overflow too
    let mut f = int as f32;
    if !frac.is_empty() {
        let digits = &frac[..frac.len().min(15)];
        let pl = digits.parse::<u64>().unwrap_or(0) as f64 * TABLE[digits.len()];
        f += pl as f32;
    }
    if exponent != 0 {
        f *= 10f32.powf(exponent as f32);
    }
    if v.is_sign_negative() {
        -f
    } else {
        f
    }
}

/// A fixed buffer [`assimp_f32`] formats a number into.
struct TextBuf {
    bytes: [u8; 512],
    len: usize,
}

impl std::fmt::Write for TextBuf {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        self.bytes.get_mut(self.len..end).ok_or(std::fmt::Error)?.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// `quantize_verts(v, 7)`: `round_half_even((v − (−0.5))·127 / (0.5 − (−0.5)))` in f64.
fn quantize(v: f64) -> u32 {
    let t = (v - -0.5) * STEPS / (0.5 - -0.5);
    t.round_ties_even() as u32
}

/// The whole `reference` preprocessing (module docs, steps 1–6).
pub fn treemeshgpt_reference(mesh: &Mesh) -> Result<Prepared, PrepError> {
    if mesh.faces.is_empty() {
        return Err(PrepError::NoFaces);
    }
    let q = treemeshgpt_quantize(mesh)?;
    let mut report = CleanReport::default();
    // Steps 4 + 6: one id per distinct grid point, ids in (z, y, x) order.
    // Points as packed (z, y, x) keys (coordinates are at most 127 here): sorted and searched as
    // single integers, the same order as the (z, y, x) tuples.
    let zyx = |v: [u32; 3]| u64::from(v[2]) << 42 | u64::from(v[1]) << 21 | u64::from(v[0]);
    let mut keys: Vec<u64> = q.iter().flatten().map(|&v| zyx(v)).collect();
    let referenced = keys.len();
    keys.sort_unstable();
    keys.dedup();
    const M: u64 = (1 << 21) - 1;
    let distinct: Vec<[u32; 3]> = keys.iter().map(|&k| [(k & M) as u32, (k >> 21 & M) as u32, (k >> 42) as u32]).collect();
    report.vertices_merged = referenced - distinct.len();
    let id_of = |v: [u32; 3]| keys.binary_search(&zyx(v)).unwrap() as u32;
    // Step 5.
    let mut faces = Vec::with_capacity(mesh.faces.len());
    for f in &mesh.faces {
        let t = f.map(|i| id_of(q[i as usize].expect("face corners are referenced")));
        if t[0] == t[1] || t[0] == t[2] || t[1] == t[2] {
            report.faces_repeated_index += 1;
        } else {
            faces.push(t);
        }
    }
    if faces.is_empty() {
        return Err(PrepError::AllFacesRemoved(format!("{} collapsed", report.faces_repeated_index)));
    }
    // Vertices only collapsed faces used: dropped, order kept.
    let mut used = vec![false; distinct.len()];
    for f in &faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let mut new_id = vec![u32::MAX; distinct.len()];
    let mut vertices = Vec::with_capacity(distinct.len());
    for (i, v) in distinct.iter().enumerate() {
        if used[i] {
            new_id[i] = vertices.len() as u32;
            vertices.push(*v);
        }
    }
    report.vertices_unreferenced = distinct.len() - vertices.len();
    for f in faces.iter_mut() {
        *f = f.map(|i| new_id[i as usize]);
    }
    Ok(Prepared {
        mesh: QuantizedMesh { levels: TREEMESHGPT_LEVELS, vertices, faces },
        faces_input: mesh.faces.len(),
        clean: report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_ends_are_hit_exactly_with_127_steps() {
        assert_eq!(quantize(-0.5), 0);
        assert_eq!(quantize(0.5), 127);
        // (0 + 0.5)·127 = 63.5 → half to even
        assert_eq!(quantize(0.0), 64);
    }

    #[test]
    fn assimp_reader_keeps_tiny_values_and_their_sign() {
        assert!(assimp_f32(-2.4e-16) < 0.0 && assimp_f32(-2.4e-16) > -1e-15);
        assert_eq!(assimp_f32(1.35), 1.35f32);
        assert_eq!(assimp_f32(-19.449999), -19.449999f32);
        assert_eq!(assimp_f32(0.0), 0.0);
        assert_eq!(assimp_f32(250.0), 250.0);
    }

    /// The reader as first written, with a `String` per number: the buffer version must agree.
    fn assimp_f32_with_strings(v: f64) -> f32 {
        let a = v.abs();
        let text = if a != 0.0 && a < 1e-4 { format!("{a:e}") } else { format!("{a}") };
        let (mantissa, exponent) = match text.split_once('e') {
            Some((m, e)) => (m.to_string(), e.parse::<i32>().unwrap_or(0)),
            None => (text.clone(), 0),
        };
        let (int, frac) = mantissa.split_once('.').unwrap_or((&mantissa, ""));
        let mut f = int.parse::<u64>().unwrap_or(0) as f32;
        if !frac.is_empty() {
            let digits = &frac[..frac.len().min(15)];
            let scale = format!("0.{}1", "0".repeat(digits.len() - 1)).parse::<f64>().unwrap();
            f += (digits.parse::<u64>().unwrap_or(0) as f64 * scale) as f32;
        }
        if exponent != 0 {
            f *= 10f32.powf(exponent as f32);
        }
        if v.is_sign_negative() {
            -f
        } else {
            f
        }
    }

    #[test]
    fn buffered_reader_equals_the_string_reader() {
        let mut seed = 5u64;
        let mut vals = vec![0.0, -0.0, 1.0, -1.5, 1e-4, 9.99e-5, 1e-300, 5e-324, 1e20, 1.8e19, 1e300, f64::MAX, -f64::MAX, 123456.789];
        for _ in 0..3000 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            vals.push(f64::from_bits(seed >> 1));
            vals.push((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
            vals.push(((seed >> 20) % 2_000_000) as f64 / 1000.0 - 1000.0);
        }
        for v in vals.into_iter().filter(|v| v.is_finite()) {
            assert_eq!(assimp_f32(v).to_bits(), assimp_f32_with_strings(v).to_bits(), "{v:e}");
        }
    }

    #[test]
    fn unit_cube_on_the_diagonal_grid() {
        let m = Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [9.0, 9.0, 9.0]],
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
        );
        let p = treemeshgpt_reference(&m).unwrap();
        // The unreferenced far vertex does not widen the bbox: ±0.5/√3 → round(0.2113·127) = 27.
        assert_eq!(p.mesh.vertices[0], [27, 27, 27]);
        assert_eq!(p.mesh.vertices.len(), 4);
        // (z, y, x) order: [27,27,27], [100,27,27], [27,100,27], [27,27,100]
        assert_eq!(p.mesh.vertices[3], [27, 27, 100]);
        assert_eq!(p.mesh.faces[0], [0, 1, 2]);
    }
}
