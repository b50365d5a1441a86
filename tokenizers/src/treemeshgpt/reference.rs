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
    let Spelling { int, frac, frac_digits, exponent } = spelling(v.abs());
    let mut f = int as f32;
    if frac_digits > 0 {
        f += (frac as f64 * TABLE[frac_digits]) as f32;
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

/// The parts of a number's text that [`assimp_f32`] reads: the integer part (0 when it overflows
/// `u64`, as `"…".parse::<u64>()` fails and assimp gives 0), the first 15 fraction digits as an
/// integer and how many they are, and the exponent.
#[derive(Debug, PartialEq)]
struct Spelling {
    int: u64,
    frac: u64,
    frac_digits: usize,
    exponent: i32,
}

/// The [`Spelling`] of `a ≥ 0` as `format!("{a}")` writes it, or `format!("{a:e}")` below 1e-4,
/// without formatting: from ryu's shortest form, which has the same digits (both are the shortest
/// that read back as `a`, the closest to it among those). Where ryu writes `a` without an
/// exponent it is `{a}`'s text, but for a trailing ".0" (a zero fraction digit, which adds
/// nothing), and is read directly; otherwise the text is rebuilt from the digits
/// ([`shortest_digits`]). Formatting and parsing back was most of TreeMeshGPT's preparation; the
/// test `reader_equals_the_formatting_reader` holds the two readers equal.
fn spelling(a: f64) -> Spelling {
    let mut s = Spelling { int: 0, frac: 0, frac_digits: 0, exponent: 0 };
    if a == 0.0 {
        return s;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(a).as_bytes();
    if a >= 1e-4 && !text.contains(&b'e') {
        let point = text.iter().position(|&b| b == b'.').unwrap_or(text.len());
        // ryu writes no exponent below 1e16, so the integer part fits.
        s.int = text[..point].iter().fold(0u64, |acc, &b| acc * 10 + (b - b'0') as u64);
        for &b in text.iter().skip(point + 1).take(15) {
            s.frac = s.frac * 10 + (b - b'0') as u64;
            s.frac_digits += 1;
        }
        return s;
    }
    let Digits { digits, len, point } = shortest_digits(text);
    let digit = |i: i32| if (0..len as i32).contains(&i) { (digits[i as usize] - b'0') as u64 } else { 0 };
    // Where the written integer part ends and how the number is spelt: `{a:e}` writes one
    // digit before the point and the exponent `point - 1`; `{a}` writes every digit before
    // the point (zeros past the last one), or "0" when there is none, and no exponent.
    let int_end;
    (int_end, s.exponent) = if a < 1e-4 { (1, point - 1) } else { (point, 0) };
    s.int = (0..int_end).try_fold(0u64, |acc, i| acc.checked_mul(10)?.checked_add(digit(i))).unwrap_or(0);
    // The fraction's digits run from the integer part's end to the last digit (after the
    // zeros a point at or before the first digit puts there); the first 15 count.
    let frac_len = (len as i32 - int_end.max(0)).max(0) + (-int_end).max(0);
    s.frac_digits = frac_len.min(15) as usize;
    s.frac = (int_end..int_end + s.frac_digits as i32).fold(0u64, |acc, i| acc * 10 + digit(i));
    s
}

/// The shortest round-trip decimal digits of a finite `a > 0`: `a` reads back from
/// `0.d₁d₂…d_len × 10^point`, with no leading or trailing zero digit.
struct Digits {
    digits: [u8; 24],
    len: usize,
    point: i32,
}

/// [`Digits`] of a number from ryu's text of it, in either of its fixed or exponent spellings.
fn shortest_digits(text: &[u8]) -> Digits {
    let (mantissa, exp) = match text.iter().position(|&b| b == b'e') {
        Some(at) => (&text[..at], std::str::from_utf8(&text[at + 1..]).ok().and_then(|e| e.parse::<i32>().ok()).unwrap_or(0)),
        None => (text, 0),
    };
    let mut out = Digits { digits: [0; 24], len: 0, point: exp };
    let mut before_point = true;
    for &b in mantissa {
        if b == b'.' {
            before_point = false;
            continue;
        }
        // Each digit before the point moves it right; each leading zero (before or after it)
        // moves it back left.
        if before_point {
            out.point += 1;
        }
        if out.len == 0 && b == b'0' {
            out.point -= 1;
            continue;
        }
        out.digits[out.len] = b;
        out.len += 1;
    }
    while out.len > 0 && out.digits[out.len - 1] == b'0' {
        out.len -= 1;
    }
    out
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

    /// The reader as first written: the number formatted (`{a}`, or `{a:e}` below 1e-4) and the
    /// text parsed back. [`assimp_f32`] rebuilds the same text from ryu's digits and must agree.
    fn assimp_f32_formatting(v: f64) -> f32 {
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

    /// Every kind of number a mesh file holds and the edges of each spelling: random bit
    /// patterns (every exponent), short decimals at every scale (as OBJ exporters write them),
    /// the neighbours of powers of ten and of the 1e-4 switch to an exponent, and integers
    /// around `u64::MAX` (where the integer part overflows to 0).
    #[test]
    fn reader_equals_the_formatting_reader() {
        let mut seed = 5u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            seed
        };
        let mut vals = vec![0.0, -0.0, 1.0, -1.5, 1e-4, 9.99e-5, 1e-300, 5e-324, 1e20, 1.8e19, 1e300, f64::MAX, -f64::MAX, 123456.789];
        vals.extend([u64::MAX as f64, (u64::MAX as f64).next_down(), (u64::MAX as f64).next_up(), 1e15, 1e16, 1e17, 0.1, 0.3]);
        for e in -330..=310 {
            let p = 10f64.powi(e);
            vals.extend([p, p.next_up(), p.next_down(), 1.5 * p, 9.999999 * p]);
        }
        for k in 0..200 {
            let x = 1e-4 + (k as f64 - 100.0) * 1e-19;
            vals.extend([x, x.next_up(), x.next_down()]);
        }
        for _ in 0..100_000 {
            let r = next();
            vals.push(f64::from_bits(r >> 1));
            vals.push((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
            vals.push(((r >> 20) % 2_000_000) as f64 / 1000.0 - 1000.0);
            // a decimal of 1 to 9 significant digits at a scale from 1e-12 to 1e12, as parsed
            let digits = (r % 1_000_000_000) as f64;
            let scale = (r >> 40) % 25;
            let text = format!("{digits}e{}", scale as i32 - 21);
            vals.push(text.parse().unwrap());
        }
        for v in vals.into_iter().filter(|v| v.is_finite()) {
            assert_eq!(assimp_f32(v).to_bits(), assimp_f32_formatting(v).to_bits(), "{v:e}");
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
