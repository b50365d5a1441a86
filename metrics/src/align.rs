//! Axis frames: 3×3 transforms of a prediction (pair-list `transform` column) and the search over
//! the 48 signed axis permutations (`eval --align search`, and the `axis_mismatch` flag).
//!
//! Generators emit in their own frame (y-up vs z-up, mirrored x), which a per-mesh box
//! normalisation does not undo. A signed permutation is written as three signed axis letters, one
//! per output axis: `x-zy` means `(x', y', z') = (x, −z, y)`. The search runs on a coarse seeded
//! sample of both sides, in the normalised frame (so a permutation turns the prediction about the
//! frame's origin: its own box centre with `--norm-frame each`, the ground truth's with `gt`), and
//! keeps the permutation with the lowest Chamfer distance; ties go to the earlier permutation in
//! [`signed_permutations`] order, whose first entry is the identity.

use std::fmt;

use crate::distance::{chamfer_hausdorff, AxisOrder, PointIndex};

/// A row-major 3×3 matrix acting on column vectors: `out[i] = Σ_j m[i][j] · p[j]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3(pub [[f64; 3]; 3]);

impl Mat3 {
    pub const IDENTITY: Mat3 = Mat3([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);

    pub fn is_identity(&self) -> bool {
        *self == Mat3::IDENTITY
    }

    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.0;
        [0, 1, 2].map(|i| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2])
    }

    /// Every point mapped; the identity returns the points untouched (bit for bit).
    pub fn apply_all(&self, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
        if self.is_identity() {
            points.to_vec()
        } else {
            points.iter().map(|p| self.apply(*p)).collect()
        }
    }

    pub fn transpose(&self) -> Mat3 {
        Mat3(transpose(self.0))
    }

    /// The product `self · other` (apply `other` first).
    pub fn mul(&self, other: &Mat3) -> Mat3 {
        let (a, b) = (&self.0, &other.0);
        let mut m = [[0.0; 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        Mat3(m)
    }

    /// The nine entries, row-major (the JSON form).
    pub fn entries(&self) -> [f64; 9] {
        let m = &self.0;
        [
            m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
        ]
    }

    /// `x-zy`-style name when the matrix is a signed permutation, else `None`.
    pub fn permutation_name(&self) -> Option<String> {
        let mut s = String::new();
        for row in &self.0 {
            let nz: Vec<usize> = (0..3).filter(|&j| row[j] != 0.0).collect();
            if nz.len() != 1 || row[nz[0]].abs() != 1.0 {
                return None;
            }
            if row[nz[0]] < 0.0 {
                s.push('-');
            }
            s.push(['x', 'y', 'z'][nz[0]]);
        }
        Some(s)
    }

    /// Parses a pair-list `transform`: nine numbers row-major (separated by blanks, `;` or `,`),
    /// three signed axis letters (`xzy`, `-xzy`, `x-zy`: output axis i takes the i-th letter), one
    /// or two negated letters (`-x`, `-x-z`: those axes flipped, the others kept), or `identity`.
    pub fn parse(text: &str) -> Result<Mat3, String> {
        let t = text.trim();
        if t.is_empty() || t.eq_ignore_ascii_case("identity") || t.eq_ignore_ascii_case("none") {
            return Ok(Mat3::IDENTITY);
        }
        let nums: Vec<&str> = t
            .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
            .filter(|s| !s.is_empty())
            .collect();
        if nums.len() == 9 {
            let mut m = [[0.0; 3]; 3];
            for (k, s) in nums.iter().enumerate() {
                let v: f64 = s
                    .parse()
                    .map_err(|_| format!("transform {t:?}: {s:?} is not a number"))?;
                if !v.is_finite() {
                    return Err(format!("transform {t:?}: {s:?} is not finite"));
                }
                m[k / 3][k % 3] = v;
            }
            return Ok(Mat3(m));
        }
        let bad = || {
            format!("transform {t:?}: expected 9 numbers (row-major), signed axis letters such as xzy, -x or x-zy, or identity")
        };
        let mut axes: Vec<(f64, usize)> = Vec::new();
        let mut sign = 1.0;
        for c in t.chars() {
            match c.to_ascii_lowercase() {
                '-' if sign > 0.0 => sign = -1.0,
                '+' if sign > 0.0 => {}
                'x' | 'y' | 'z' => {
                    let a = (c.to_ascii_lowercase() as u8 - b'x') as usize;
                    if axes.iter().any(|&(_, b)| b == a) {
                        return Err(format!("transform {t:?}: axis {c} named twice"));
                    }
                    axes.push((sign, a));
                    sign = 1.0;
                }
                _ => return Err(bad()),
            }
        }
        if sign < 0.0 {
            return Err(bad());
        }
        let mut m = [[0.0; 3]; 3];
        match axes.len() {
            3 => {
                for (i, (s, a)) in axes.iter().enumerate() {
                    m[i][*a] = *s;
                }
            }
            1 | 2 if axes.iter().all(|(s, _)| *s < 0.0) => {
                m = Mat3::IDENTITY.0;
                for (_, a) in &axes {
                    m[*a][*a] = -1.0;
                }
            }
            _ => return Err(bad()),
        }
        Ok(Mat3(m))
    }
}

impl fmt::Display for Mat3 {
    /// The permutation name, or the nine entries separated by blanks.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.permutation_name() {
            Some(n) => f.write_str(&n),
            None => {
                let e = self.entries().map(|v| v.to_string());
                f.write_str(&e.join(" "))
            }
        }
    }
}

/// The 48 signed axis permutations: the six permutations of (x, y, z) in lexicographic order,
/// each with the eight sign patterns (`+++` first). Entry 0 is the identity.
pub fn signed_permutations() -> Vec<Mat3> {
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut out = Vec::with_capacity(48);
    for p in PERMS {
        for signs in 0..8u8 {
            let mut m = [[0.0; 3]; 3];
            for i in 0..3 {
                m[i][p[i]] = if signs & (1 << i) != 0 { -1.0 } else { 1.0 };
            }
            out.push(Mat3(m));
        }
    }
    out
}

/// A prediction whose best signed permutation beats the identity by this factor (its CD below
/// `AXIS_MISMATCH_RATIO ×` the identity's) is flagged `axis_mismatch`. A clear margin: on a
/// symmetric object a mirror scores within sampling noise of the identity and must not be flagged.
pub const AXIS_MISMATCH_RATIO: f64 = 0.8;

/// Points per side of the coarse sample the search scores permutations on.
pub const COARSE_SAMPLES: usize = 256;

/// Outcome of [`search`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    pub best: Mat3,
    /// Coarse CD under the best permutation and under the identity.
    pub best_cd: f64,
    pub identity_cd: f64,
}

/// Scores every signed permutation of `pred` (normalised coordinates) against `gt` by Chamfer
/// distance and returns the lowest (earliest on ties). Both sets must be non-empty and finite.
///
/// Same result, bit for bit, as scoring all 48 with [`chamfer_hausdorff`] (what
/// [`search_reference`] does; the tests compare the two), with less work: two indexes are built
/// once — the ground truth's, queried with the turned prediction points, and the prediction's,
/// queried with the ground-truth points turned back — and a permutation is abandoned as soon as
/// its partial CD reaches the best CD so far.
///
/// Why the sums are `chamfer_hausdorff`'s own: the prediction → ground truth terms are the very
/// distances it computes, in its order. The other direction turns the query instead of the
/// points; a signed permutation changes no squared difference, only the order in which the
/// three are added, and [`PointIndex::nearest_d2_in_order`] adds them in the turned order, so
/// each term is again bit-identical; the means are summed, divided and added as in
/// `chamfer_hausdorff`. Why abandoning is exact: distances are non-negative and rounding is
/// monotone, so a partial CD never exceeds the full one, and a CD `>=` the best loses (ties go
/// to the earlier permutation).
pub fn search(gt: &[[f64; 3]], pred: &[[f64; 3]]) -> Result<Search, String> {
    let gt_index = PointIndex::new(gt).map_err(|e| e.to_string())?;
    let pred_index = PointIndex::new(pred).map_err(|e| e.to_string())?;
    Ok(search_indexed(gt, &gt_index, pred, &pred_index))
}

/// [`search`] with both indexes built by the caller (`gt_index` of `gt`, `pred_index` of `pred`).
pub fn search_indexed(gt: &[[f64; 3]], gt_index: &PointIndex, pred: &[[f64; 3]], pred_index: &PointIndex) -> Search {
    let mut found: Option<Search> = None;
    for m in signed_permutations() {
        let abandon_at = found.map_or(f64::INFINITY, |f| f.best_cd);
        match (&mut found, turned_cd(gt, gt_index, pred, pred_index, &m, abandon_at)) {
            (None, Some(cd)) => found = Some(Search { best: m, best_cd: cd, identity_cd: cd }),
            (Some(f), Some(cd)) if cd < f.best_cd => (f.best, f.best_cd) = (m, cd),
            _ => {}
        }
    }
    found.expect("the identity is never abandoned")
}

/// The Chamfer distance between `a` and `pred` turned by the signed permutation `m`, bit for bit
/// `chamfer_hausdorff(a, &m.apply_all(pred)).cd` ([`search`] says why), without building a
/// turned copy or its index; `None` as soon as a partial sum reaches `abandon_at` (the full CD
/// would too). `a_index` must index `a` and `pred_index` `pred`.
pub fn turned_cd(a: &[[f64; 3]], a_index: &PointIndex, pred: &[[f64; 3]], pred_index: &PointIndex, m: &Mat3, abandon_at: f64) -> Option<f64> {
    let back = m.transpose();
    // Turned axis i is the prediction's axis order[i]: the summation order of its squares.
    let order = AxisOrder::new(m.0.map(|row| row.iter().position(|&v| v != 0.0).expect("a signed permutation")));
    let (na, nb) = (a.len() as f64, pred.len() as f64);
    let (mut s_ab, mut s_ba) = (0.0f64, 0.0f64);
    for k in 0..a.len().max(pred.len()) {
        if let Some(p) = pred.get(k) {
            s_ba += a_index.nearest_distance(&m.apply(*p));
        }
        if let Some(q) = a.get(k) {
            s_ab += pred_index.nearest_d2_in_order(&back.apply(*q), order).sqrt();
        }
        if k % 4 == 3 && s_ab / na + s_ba / nb >= abandon_at {
            return None;
        }
    }
    let cd = s_ab / na + s_ba / nb;
    (cd < abandon_at).then_some(cd)
}

fn transpose(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
}

/// [`search`] without the shortcuts: all 48 permutations scored by [`chamfer_hausdorff`] (the
/// definition; kept for the tests).
pub fn search_reference(gt: &[[f64; 3]], pred: &[[f64; 3]]) -> Result<Search, String> {
    let mut best: Option<(Mat3, f64)> = None;
    let mut identity_cd = f64::NAN;
    for m in signed_permutations() {
        let cd = chamfer_hausdorff(gt, &m.apply_all(pred))
            .map_err(|e| e.to_string())?
            .cd;
        if m.is_identity() {
            identity_cd = cd;
        }
        if best.is_none_or(|(_, b)| cd < b) {
            best = Some((m, cd));
        }
    }
    let (best, best_cd) = best.expect("48 permutations");
    Ok(Search {
        best,
        best_cd,
        identity_cd,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forty_eight_distinct_orthogonal_matrices_identity_first() {
        let all = signed_permutations();
        assert_eq!(all.len(), 48);
        assert!(all[0].is_identity());
        let names: std::collections::BTreeSet<String> =
            all.iter().map(|m| m.permutation_name().unwrap()).collect();
        assert_eq!(names.len(), 48);
        for m in &all {
            assert_eq!(Mat3::parse(&m.to_string()).unwrap(), *m, "{m}");
        }
    }

    /// The pruned search equals the 48 full scorings bit for bit: random clouds, a cloud against
    /// its own turned copies (the best is then that permutation, CD 0), symmetric clouds (ties),
    /// and clouds with repeated points.
    #[test]
    fn pruned_search_equals_the_reference() {
        let mut next = crate::sampling::test_stream(17);
        let perms = signed_permutations();
        for case in 0..40 {
            let n = 20 + case * 7;
            let gt: Vec<[f64; 3]> = (0..n).map(|_| [next(), 0.5 * next(), 0.25 * next()]).collect();
            let pred: Vec<[f64; 3]> = match case % 4 {
                0 => (0..n + 3).map(|_| [next(), next(), next()]).collect(),
                1 => perms[case % 48].apply_all(&gt),
                // a box's corners: many permutations tie
                2 => (0..8).map(|k| [0, 1, 2].map(|a| if k & (1 << a) != 0 { 0.5 } else { -0.5 })).collect(),
                _ => gt.iter().map(|p| [p[0] + 0.01 * next(), p[1], p[2] + 0.01 * next()]).chain(gt.iter().take(5).copied()).collect(),
            };
            let got = search(&gt, &pred).unwrap();
            let want = search_reference(&gt, &pred).unwrap();
            assert_eq!(got.best, want.best, "case {case}");
            assert_eq!(got.best_cd.to_bits(), want.best_cd.to_bits(), "case {case}");
            assert_eq!(got.identity_cd.to_bits(), want.identity_cd.to_bits(), "case {case}");
        }
        assert!(search(&[], &[[0.0; 3]]).is_err());
        assert!(search(&[[0.0; 3]], &[[f64::NAN, 0.0, 0.0]]).is_err());
    }

    /// Every permutation's turned CD equals the CD of a turned copy, bit for bit, and a bound at
    /// or below it abandons.
    #[test]
    fn turned_cd_equals_the_cd_of_a_turned_copy() {
        let mut next = crate::sampling::test_stream(5);
        let a: Vec<[f64; 3]> = (0..300).map(|_| [next(), 0.3 * next(), 0.7 * next()]).collect();
        let b: Vec<[f64; 3]> = (0..257).map(|_| [0.9 * next(), next(), 0.2 * next() - 0.1]).collect();
        let (ai, bi) = (PointIndex::new(&a).unwrap(), PointIndex::new(&b).unwrap());
        for m in signed_permutations() {
            let want = chamfer_hausdorff(&a, &m.apply_all(&b)).unwrap().cd;
            assert_eq!(turned_cd(&a, &ai, &b, &bi, &m, f64::INFINITY).map(f64::to_bits), Some(want.to_bits()), "{m}");
            assert_eq!(turned_cd(&a, &ai, &b, &bi, &m, want), None, "{m}");
        }
    }

    #[test]
    fn parse_forms() {
        assert_eq!(
            Mat3::parse("xzy").unwrap().apply([1.0, 2.0, 3.0]),
            [1.0, 3.0, 2.0]
        );
        assert_eq!(
            Mat3::parse("x-zy").unwrap().apply([1.0, 2.0, 3.0]),
            [1.0, -3.0, 2.0]
        );
        assert_eq!(
            Mat3::parse("-x").unwrap().apply([1.0, 2.0, 3.0]),
            [-1.0, 2.0, 3.0]
        );
        assert_eq!(
            Mat3::parse("-X-z").unwrap().apply([1.0, 2.0, 3.0]),
            [-1.0, 2.0, -3.0]
        );
        assert_eq!(
            Mat3::parse("0 0 1; 0 1 0; -1 0 0")
                .unwrap()
                .apply([1.0, 2.0, 3.0]),
            [3.0, 2.0, -1.0]
        );
        assert_eq!(
            Mat3::parse("2,0,0,0,2,0,0,0,2").unwrap().to_string(),
            "2 0 0 0 2 0 0 0 2"
        );
        assert!(Mat3::parse("").unwrap().is_identity());
        for bad in [
            "xx",
            "xy",
            "x",
            "-",
            "x-",
            "1 2 3",
            "a b c",
            "xyzw",
            "1 0 0 0 1 0 0 0 nan",
        ] {
            assert!(Mat3::parse(bad).is_err(), "{bad}");
        }
    }
}
