//! PyMeshLab `meshing_remove_duplicate_faces` = vcglib `tri::Clean::RemoveDuplicateFace`: faces
//! are keyed by their sorted vertex indices, the keys are sorted with `std::sort` (compare by
//! the largest index, then the middle, then the smallest), and of every run of equal keys all but
//! the **last in sorted order** are deleted. `std::sort` is not stable, so which copy of a
//! duplicate survives (and with it the orientation) depends on libstdc++'s introsort; this module
//! replays it exactly (median-of-three pivot to the front, unguarded Hoare partition, depth limit
//! `2·⌊log2 n⌋` with heapsort fallback, final insertion sort with threshold 16), as built into
//! the manylinux PyMeshLab wheels (GCC).

use std::cmp::Ordering;

type Key = ([u32; 3], usize);

fn less(a: &Key, b: &Key) -> bool {
    let (x, y) = (a.0, b.0);
    x[2].cmp(&y[2]).then(x[1].cmp(&y[1])).then(x[0].cmp(&y[0])) == Ordering::Less
}

/// The faces PyMeshLab keeps, in their original order.
pub fn remove_duplicate_faces(faces: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut v: Vec<Key> = faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut s = *f;
            s.sort_unstable();
            (s, i)
        })
        .collect();
    std_sort(&mut v);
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

const THRESHOLD: usize = 16;

fn std_sort(v: &mut [Key]) {
    if v.len() < 2 {
        return;
    }
    let depth = 2 * (usize::BITS - 1 - v.len().leading_zeros()) as usize;
    introsort_loop(v, 0, v.len(), depth);
    final_insertion_sort(v, 0, v.len());
}

fn introsort_loop(v: &mut [Key], first: usize, mut last: usize, mut depth: usize) {
    while last - first > THRESHOLD {
        if depth == 0 {
            heap_sort(&mut v[first..last]);
            return;
        }
        depth -= 1;
        let cut = partition_pivot(v, first, last);
        introsort_loop(v, cut, last, depth);
        last = cut;
    }
}

fn partition_pivot(v: &mut [Key], first: usize, last: usize) -> usize {
    let mid = first + (last - first) / 2;
    move_median_to_first(v, first, first + 1, mid, last - 1);
    unguarded_partition(v, first + 1, last, first)
}

fn move_median_to_first(v: &mut [Key], result: usize, a: usize, b: usize, c: usize) {
    let pick = if less(&v[a], &v[b]) {
        if less(&v[b], &v[c]) {
            b
        } else if less(&v[a], &v[c]) {
            c
        } else {
            a
        }
    } else if less(&v[a], &v[c]) {
        a
    } else if less(&v[b], &v[c]) {
        c
    } else {
        b
    };
    v.swap(result, pick);
}

fn unguarded_partition(v: &mut [Key], mut first: usize, mut last: usize, pivot: usize) -> usize {
    loop {
        while less(&v[first], &v[pivot]) {
            first += 1;
        }
        last -= 1;
        while less(&v[pivot], &v[last]) {
            last -= 1;
        }
        if first >= last {
            return first;
        }
        v.swap(first, last);
        first += 1;
    }
}

fn final_insertion_sort(v: &mut [Key], first: usize, last: usize) {
    if last - first > THRESHOLD {
        insertion_sort(v, first, first + THRESHOLD);
        for i in first + THRESHOLD..last {
            unguarded_linear_insert(v, i);
        }
    } else {
        insertion_sort(v, first, last);
    }
}

fn insertion_sort(v: &mut [Key], first: usize, last: usize) {
    if first == last {
        return;
    }
    for i in first + 1..last {
        if less(&v[i], &v[first]) {
            let val = v[i];
            v.copy_within(first..i, first + 1);
            v[first] = val;
        } else {
            unguarded_linear_insert(v, i);
        }
    }
}

fn unguarded_linear_insert(v: &mut [Key], mut last: usize) {
    let val = v[last];
    let mut next = last - 1;
    while less(&val, &v[next]) {
        v[last] = v[next];
        last = next;
        next -= 1;
    }
    v[last] = val;
}

/// `__partial_sort(first, last, last)`: make_heap then sort_heap (libstdc++ `stl_heap.h`).
fn heap_sort(v: &mut [Key]) {
    let len = v.len();
    if len >= 2 {
        let mut parent = (len - 2) / 2;
        loop {
            let val = v[parent];
            adjust_heap(v, parent, len, val);
            if parent == 0 {
                break;
            }
            parent -= 1;
        }
    }
    let mut last = len;
    while last > 1 {
        last -= 1;
        let val = v[last];
        v[last] = v[0];
        adjust_heap(&mut v[..last], 0, last, val);
    }
}

fn adjust_heap(v: &mut [Key], mut hole: usize, len: usize, val: Key) {
    let top = hole;
    let mut second = hole;
    while second < (len.saturating_sub(1)) / 2 {
        second = 2 * (second + 1);
        if less(&v[second], &v[second - 1]) {
            second -= 1;
        }
        v[hole] = v[second];
        hole = second;
    }
    if len & 1 == 0 && len >= 2 && second == (len - 2) / 2 {
        second = 2 * (second + 1);
        v[hole] = v[second - 1];
        hole = second - 1;
    }
    // push_heap
    while hole > top {
        let parent = (hole - 1) / 2;
        if !less(&v[parent], &val) {
            break;
        }
        v[hole] = v[parent];
        hole = parent;
    }
    v[hole] = val;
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
        std_sort(&mut keys);
        assert!(keys.windows(2).all(|w| !less(&w[1], &w[0])));
        let mut big: Vec<Key> = (0..5000u32)
            .map(|i| ([0, 0, (i * 7919) % 5000], i as usize))
            .collect();
        heap_sort(&mut big);
        assert!(big.windows(2).all(|w| !less(&w[1], &w[0])));
    }
}
