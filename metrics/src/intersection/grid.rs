//! Broad phase on a uniform f64 grid (the structure vcglib itself uses): every box is entered in
//! the cells it overlaps, and a pair is reported only from the one cell that holds the minimum
//! corner of the two boxes' intersection, so each overlapping pair is visited exactly once and no
//! pair is lost (that corner lies in both boxes, hence in a cell both were entered in).
//!
//! Measured on a 5.8k-face corpus mesh (31k candidate pairs) it takes ~15 % less time than the dual
//! BVH traversal of [`super::bvh`]
//! (no tree build, no f32 rounding, cache-friendly cell lists), and it works in f64 throughout.

use super::{Box3, Step};

/// Upper bound on grid cells per box (tuning knob, see `Grid::new`).
const GRID_CELLS_PER_BOX: usize = 16;

/// Cell size and dimensions of the grid over `boxes`.
struct Grid {
    origin: [f64; 3],
    inv_h: f64,
    dims: [usize; 3],
}

impl Grid {
    fn new(boxes: &[Box3]) -> Grid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut mean_side = 0.0;
        for b in boxes {
            for k in 0..3 {
                lo[k] = lo[k].min(b.min[k]);
                hi[k] = hi[k].max(b.max[k]);
            }
            mean_side += (0..3).map(|k| b.max[k] - b.min[k]).fold(0.0, f64::max);
        }
        mean_side /= boxes.len() as f64;
        let ext = [0, 1, 2].map(|k| (hi[k] - lo[k]).max(0.0));
        let longest = ext.iter().copied().fold(0.0, f64::max);
        // Cells about the size of a typical face box, but never more than ~2 cells per box in all.
        let mut h = mean_side.max(longest / 2048.0);
        if !(h > 0.0 && h.is_finite()) {
            h = if longest > 0.0 && longest.is_finite() {
                longest
            } else {
                1.0
            };
        }
        let max_cells = (GRID_CELLS_PER_BOX * boxes.len()).max(8) as f64;
        loop {
            let cells: f64 = ext.iter().map(|e| (e / h).floor() + 1.0).product();
            if cells <= max_cells {
                break;
            }
            h *= 1.25;
        }
        let dims = ext.map(|e| ((e / h).floor() as usize + 1).max(1));
        Grid {
            origin: lo,
            inv_h: 1.0 / h,
            dims,
        }
    }

    #[inline(always)]
    fn cell(&self, x: f64, k: usize) -> usize {
        // Monotone in x, so a point inside a box maps into the box's cell range.
        let c = ((x - self.origin[k]) * self.inv_h).floor();
        if c <= 0.0 {
            0
        } else {
            (c as usize).min(self.dims[k] - 1)
        }
    }

    #[inline(always)]
    fn range(&self, b: &Box3) -> [[usize; 2]; 3] {
        [0, 1, 2].map(|k| [self.cell(b.min[k], k), self.cell(b.max[k], k)])
    }

    #[inline(always)]
    fn linear(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
}

/// Same contract as [`super::bvh::for_each_candidate_pair`]: `visit(i, j)` once per unordered
/// pair of distinct boxes (`i < j`) that `overlaps` accepts; `overlaps` must imply inclusive
/// overlap. Boxes must be finite. Within a cell pairs come in ascending `(i, j)` order.
pub fn for_each_candidate_pair(
    boxes: &[Box3],
    overlaps: impl Fn(&Box3, &Box3) -> bool,
    mut visit: impl FnMut(u32, u32),
) {
    for_each_open_pair(boxes, overlaps, &[], |i, j| {
        visit(i, j);
        Step::CONTINUE
    });
}

/// Same contract as [`super::bvh::for_each_open_pair`]: pairs of two settled boxes are skipped
/// (checked per pair; the grid has no hierarchy to prune), and the visitor can stop the search.
pub fn for_each_open_pair(
    boxes: &[Box3],
    overlaps: impl Fn(&Box3, &Box3) -> bool,
    settled: &[bool],
    mut visit: impl FnMut(u32, u32) -> Step,
) {
    let Some(mut done) = super::open_flags(boxes.len(), settled) else { return };
    let g = Grid::new(boxes);
    let ranges: Vec<[[usize; 2]; 3]> = boxes.iter().map(|b| g.range(b)).collect();
    let n_cells = g.dims.iter().product::<usize>();
    // CSR of cell → boxes (counting sort; boxes enter in index order, so lists are ascending).
    let mut start = vec![0u32; n_cells + 1];
    for r in &ranges {
        for z in r[2][0]..=r[2][1] {
            for y in r[1][0]..=r[1][1] {
                let row = g.linear([0, y, z]);
                for x in r[0][0]..=r[0][1] {
                    start[row + x + 1] += 1;
                }
            }
        }
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[n_cells] as usize];
    for (i, r) in ranges.iter().enumerate() {
        for z in r[2][0]..=r[2][1] {
            for y in r[1][0]..=r[1][1] {
                let row = g.linear([0, y, z]);
                for x in r[0][0]..=r[0][1] {
                    let c = row + x;
                    items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
    }
    // Entries copied in cell order with what the inner loop reads (id, range start, box), so the
    // pair loop walks memory sequentially instead of gathering from `ranges` / `boxes`.
    let entries: Vec<Entry> = items
        .iter()
        .map(|&i| {
            let r = &ranges[i as usize];
            Entry {
                id: i,
                lo: [r[0][0] as u32, r[1][0] as u32, r[2][0] as u32],
                b: boxes[i as usize],
            }
        })
        .collect();
    for c in 0..n_cells {
        let list = &entries[start[c] as usize..start[c + 1] as usize];
        if list.len() < 2 {
            continue;
        }
        let here = [
            (c % g.dims[0]) as u32,
            ((c / g.dims[0]) % g.dims[1]) as u32,
            (c / (g.dims[0] * g.dims[1])) as u32,
        ];
        for (a, ei) in list.iter().enumerate() {
            for ej in &list[a + 1..] {
                // Owner cell = the cell of the intersection's min corner = max of the two range
                // starts on each axis (cell() is monotone, so this is cell(max(min_i, min_j))).
                if ei.lo[0].max(ej.lo[0]) != here[0]
                    || ei.lo[1].max(ej.lo[1]) != here[1]
                    || ei.lo[2].max(ej.lo[2]) != here[2]
                {
                    continue;
                }
                if (done[ei.id as usize] && done[ej.id as usize]) || !overlaps(&ei.b, &ej.b) {
                    continue;
                }
                let s = visit(ei.id, ej.id);
                if s.settled_first {
                    done[ei.id as usize] = true;
                }
                if s.settled_second {
                    done[ej.id as usize] = true;
                }
                if s.stop {
                    return;
                }
            }
        }
    }
}

#[derive(Clone, Copy)]
struct Entry {
    id: u32,
    lo: [u32; 3],
    b: Box3,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(boxes: &[Box3], f: impl Fn(&Box3, &Box3) -> bool) -> Vec<(u32, u32)> {
        let mut want = Vec::new();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if f(&boxes[i], &boxes[j]) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        want
    }

    #[test]
    fn finds_the_same_pairs_as_brute_force() {
        let mut next = crate::sampling::test_unit_stream(11);
        // Mixed sizes, a flat layer (zero z extent), exact duplicates and touching boxes.
        let mut boxes: Vec<Box3> = (0..500)
            .map(|i| {
                let c = [next(), next(), if i % 5 == 0 { 0.5 } else { next() }];
                let scale = if i % 50 == 0 { 0.6 } else { 0.04 };
                let h = [
                    next() * scale,
                    next() * scale,
                    if i % 5 == 0 { 0.0 } else { next() * scale },
                ];
                Box3 {
                    min: [0, 1, 2].map(|k| c[k] - h[k]),
                    max: [0, 1, 2].map(|k| c[k] + h[k]),
                }
            })
            .collect();
        boxes.push(boxes[3]);
        boxes.push(Box3 {
            min: boxes[7].max,
            max: [2.0; 3],
        });
        for f in [
            Box3::overlaps_inclusive as fn(&Box3, &Box3) -> bool,
            Box3::overlaps_strict,
        ] {
            let mut got = Vec::new();
            for_each_candidate_pair(&boxes, f, |i, j| got.push((i, j)));
            got.sort_unstable();
            let before = got.len();
            got.dedup();
            assert_eq!(before, got.len(), "a pair was visited twice");
            assert_eq!(got, brute(&boxes, f));
        }
        // Degenerate inputs: all boxes one point; one box.
        let p = vec![
            Box3 {
                min: [1.0; 3],
                max: [1.0; 3]
            };
            4
        ];
        let mut got = Vec::new();
        for_each_candidate_pair(&p, Box3::overlaps_inclusive, |i, j| got.push((i, j)));
        assert_eq!(got.len(), 6);
        for_each_candidate_pair(&p[..1], Box3::overlaps_inclusive, |_, _| {
            panic!("no pair of one box")
        });
    }
}
