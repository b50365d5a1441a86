//! libstdc++'s `std::sort`, replayed step for step, for the references whose output depends on
//! the order it leaves equal elements in (EdgeRunner's C++ face sort, vcglib's duplicate-face
//! removal inside PyMeshLab's manylinux wheels).

/// `std::sort` as libstdc++ (GCC 12) implements it: introsort with median-of-three pivots moved
/// to the front, an unguarded Hoare partition, recursion on the right part, heap sort once
/// `2·⌊log₂ n⌋` levels are used up, and a final insertion sort (threshold 16). Reproducing it makes
/// the order of elements that compare equal (faces with equal centroids, e.g. duplicate faces)
/// the same as the reference's.
pub fn libstdcxx_sort<T: Copy>(v: &mut [T], mut less: impl FnMut(&T, &T) -> bool) {
    const THRESHOLD: usize = 16;
    fn lg(n: usize) -> usize {
        (usize::BITS - 1 - n.leading_zeros()) as usize
    }
    fn introsort_loop<T: Copy>(v: &mut [T], mut depth: usize, less: &mut impl FnMut(&T, &T) -> bool) {
        let mut last = v.len();
        while last > THRESHOLD {
            if depth == 0 {
                heap_sort(&mut v[..last], less);
                return;
            }
            depth -= 1;
            // __unguarded_partition_pivot: median of (1, mid, last-1) moved to 0
            let (a, b, c) = (1, last / 2, last - 1);
            let m = if less(&v[a], &v[b]) {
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
            v.swap(0, m);
            let pivot = v[0];
            let (mut lo, mut hi) = (1, last);
            let cut = loop {
                while less(&v[lo], &pivot) {
                    lo += 1;
                }
                hi -= 1;
                while less(&pivot, &v[hi]) {
                    hi -= 1;
                }
                if lo >= hi {
                    break lo;
                }
                v.swap(lo, hi);
                lo += 1;
            };
            introsort_loop(&mut v[cut..last], depth, less);
            last = cut;
        }
    }
    fn linear_insert<T: Copy>(v: &mut [T], mut i: usize, less: &mut impl FnMut(&T, &T) -> bool) {
        let val = v[i];
        while less(&val, &v[i - 1]) {
            v[i] = v[i - 1];
            i -= 1;
        }
        v[i] = val;
    }
    fn insertion_sort<T: Copy>(v: &mut [T], less: &mut impl FnMut(&T, &T) -> bool) {
        for i in 1..v.len() {
            if less(&v[i], &v[0]) {
                let val = v[i];
                v.copy_within(0..i, 1);
                v[0] = val;
            } else {
                linear_insert(v, i, less);
            }
        }
    }
    let n = v.len();
    if n < 2 {
        return;
    }
    introsort_loop(v, 2 * lg(n), &mut less);
    if n > THRESHOLD {
        insertion_sort(&mut v[..THRESHOLD], &mut less);
        for i in THRESHOLD..n {
            linear_insert(v, i, &mut less);
        }
    } else {
        insertion_sort(v, &mut less);
    }
}

/// libstdc++'s `__adjust_heap` followed by `__push_heap`.
fn adjust_heap<T: Copy>(v: &mut [T], mut hole: usize, len: usize, value: T, less: &mut impl FnMut(&T, &T) -> bool) {
    let top = hole;
    let mut second = hole;
    while second < (len - 1) / 2 {
        second = 2 * (second + 1);
        if less(&v[second], &v[second - 1]) {
            second -= 1;
        }
        v[hole] = v[second];
        hole = second;
    }
    if len & 1 == 0 && second == (len - 2) / 2 {
        second = 2 * (second + 1);
        v[hole] = v[second - 1];
        hole = second - 1;
    }
    // __push_heap
    while hole > top {
        let parent = (hole - 1) / 2;
        if !less(&v[parent], &value) {
            break;
        }
        v[hole] = v[parent];
        hole = parent;
    }
    v[hole] = value;
}

/// libstdc++'s `__partial_sort(first, last, last)` = make_heap + sort_heap (the introsort
/// fallback).
fn heap_sort<T: Copy>(v: &mut [T], less: &mut impl FnMut(&T, &T) -> bool) {
    let len = v.len();
    if len >= 2 {
        let mut parent = (len - 2) / 2;
        loop {
            let value = v[parent];
            adjust_heap(v, parent, len, value, less);
            if parent == 0 {
                break;
            }
            parent -= 1;
        }
    }
    let mut last = len;
    while last > 1 {
        last -= 1;
        let value = v[last];
        v[last] = v[0];
        adjust_heap(&mut v[..last], 0, last, value, less);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn libstdcxx_sort_sorts_and_is_deterministic() {
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for n in [0usize, 1, 2, 15, 16, 17, 40, 300, 2000] {
            for modulus in [3u64, 50, u64::MAX] {
                let v: Vec<(u64, usize)> = (0..n).map(|i| (rnd() % modulus, i)).collect();
                let mut a = v.clone();
                libstdcxx_sort(&mut a, |x, y| x.0 < y.0);
                assert!(a.windows(2).all(|w| w[0].0 <= w[1].0), "n = {n}");
                let mut ids: Vec<usize> = a.iter().map(|x| x.1).collect();
                ids.sort_unstable();
                assert_eq!(ids, (0..n).collect::<Vec<_>>());
                let mut b = v.clone();
                heap_sort(&mut b, &mut |x: &(u64, usize), y: &(u64, usize)| x.0 < y.0);
                assert!(b.windows(2).all(|w| w[0].0 <= w[1].0), "heap sort, n = {n}");
            }
        }
        // libstdc++ is not stable: above the insertion-sort threshold equal keys get permuted
        // by the partition step (the goldens depend on exactly this order).
        let mut eq: Vec<(u8, u8)> = (0..17).map(|i| (0, i)).collect();
        libstdcxx_sort(&mut eq, |x, y| x.0 < y.0);
        assert_ne!(eq.iter().map(|x| x.1).collect::<Vec<_>>(), (0..17).collect::<Vec<u8>>());
    }
}
