//! PyMeshLab `meshing_remove_duplicate_faces` = vcglib `tri::Clean::RemoveDuplicateFace`: faces
//! are keyed by their sorted vertex indices, the keys are sorted with `std::sort` (compare by
//! the largest index, then the middle, then the smallest), and of every run of equal keys all but
//! the **last in sorted order** are deleted. `std::sort` is not stable, so which copy of a
//! duplicate survives (and with it the orientation) depends on libstdc++'s introsort, replayed
//! exactly by [`crate::libstdcxx_sort`] (median-of-three pivot to the front, unguarded Hoare partition, depth limit
//! `2·⌊log2 n⌋` with heapsort fallback, final insertion sort with threshold 16), as built into
//! the manylinux PyMeshLab wheels (GCC).

use std::cmp::Ordering;

use crate::libstdcxx_sort::libstdcxx_sort;

type Key = ([u32; 3], usize);

fn less(a: &Key, b: &Key) -> bool {
    let (x, y) = (a.0, b.0);
    x[2].cmp(&y[2]).then(x[1].cmp(&y[1])).then(x[0].cmp(&y[0])) == Ordering::Less
}

/// The faces PyMeshLab keeps, in their original order.
pub fn remove_duplicate_faces(faces: &[[u32; 3]]) -> Vec<[u32; 3]> {
    // The sort decides only which face of a repeated vertex set survives: with no repeated set
    // every face is kept, in order, and its replay (a third of the reference preprocessing) is
    // not needed. Packed keys in a plain sort tell.
    if !repeats_a_vertex_set(faces) {
        return faces.to_vec();
    }
    let mut v: Vec<Key> = faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut s = *f;
            s.sort_unstable();
            (s, i)
        })
        .collect();
    libstdcxx_sort(&mut v, less);
    let mut deleted = vec![false; faces.len()];
    for i in 0..v.len().saturating_sub(1) {
        if v[i].0 == v[i + 1].0 {
            deleted[v[i].1] = true;
        }
    }
    faces
        .iter()
        .enumerate()
        .filter(|(i, _)| !deleted[*i])
        .map(|(_, f)| *f)
        .collect()
}

/// Whether two faces have the same vertex set.
fn repeats_a_vertex_set(faces: &[[u32; 3]]) -> bool {
    let mut keys: Vec<u128> = faces
        .iter()
        .map(|f| {
            let mut s = *f;
            s.sort_unstable();
            u128::from(s[0]) << 64 | u128::from(s[1]) << 32 | u128::from(s[2])
        })
        .collect();
    keys.sort_unstable();
    keys.windows(2).any(|w| w[0] == w[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorts_like_a_sort_and_keeps_one_of_each_duplicate() {
        use std::collections::HashSet;
        let mut faces = Vec::new();
        for i in 0..300u32 {
            faces.push([i % 17, (i * 7) % 23 + 30, (i * 13) % 11 + 60]);
            if i % 3 == 0 {
                let f = *faces.last().unwrap();
                faces.push([f[0], f[2], f[1]]);
            }
        }
        assert!(repeats_a_vertex_set(&faces));
        let distinct: Vec<[u32; 3]> = faces.iter().step_by(2).copied().collect();
        assert!(!repeats_a_vertex_set(&distinct[..100]));
        assert_eq!(remove_duplicate_faces(&distinct[..100]), distinct[..100]);
        let kept = remove_duplicate_faces(&faces);
        let sets: HashSet<[u32; 3]> = faces
            .iter()
            .map(|f| {
                let mut s = *f;
                s.sort_unstable();
                s
            })
            .collect();
        assert_eq!(kept.len(), sets.len());
        let mut keys: Vec<Key> = faces.iter().enumerate().map(|(i, f)| (*f, i)).collect();
        libstdcxx_sort(&mut keys, less);
        assert!(keys.windows(2).all(|w| !less(&w[1], &w[0])));
    }
}
