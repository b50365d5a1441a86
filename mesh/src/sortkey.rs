//! Packed integer sort keys for the hot sorts of the preparations and encoders: a lexicographic
//! key of a few small `u32` fields (grid coordinates, vertex ids, a tie-breaking index) packed
//! most significant first into one `u64` or `u128` sorts in the same order as the tuple, and an
//! integer compares in one or two instructions where a tuple or array compares field by field
//! (and a key closure recomputes the key on every comparison). Every key here holds all it is
//! sorted by, so an unstable sort of the packed keys gives exactly the stable sort's order.

/// Whether every coordinate of `vertices` is below `2^bits`.
pub fn coords_below(vertices: &[[u32; 3]], bits: u32) -> bool {
    vertices.iter().flatten().all(|&c| c < 1 << bits)
}

/// Vertex indices in stable ascending `(z, y, x)` order (`np.lexsort(v.T)`; ties in input order).
pub fn zyx_order(vertices: &[[u32; 3]]) -> Vec<u32> {
    if coords_below(vertices, 10) {
        // z, y, x (10 bits each) above the 32-bit index, which breaks ties as the stable sort does.
        let mut keys: Vec<u64> = vertices
            .iter()
            .enumerate()
            .map(|(i, v)| (v[2] as u64) << 52 | (v[1] as u64) << 42 | (v[0] as u64) << 32 | i as u64)
            .collect();
        keys.sort_unstable();
        return keys.into_iter().map(|k| k as u32).collect();
    }
    let mut order: Vec<u32> = (0..vertices.len() as u32).collect();
    order.sort_by_key(|&i| {
        let v = vertices[i as usize];
        (v[2], v[1], v[0])
    });
    order
}

/// Sorts index triples lexicographically (as `sort_unstable` does): packed into one `u64` when
/// every index is below `2^21`.
pub fn sort_triples(t: &mut [[u32; 3]]) {
    if t.iter().flatten().all(|&i| i < 1 << 21) {
        let mut keys: Vec<u64> = t.iter().map(|f| (f[0] as u64) << 42 | (f[1] as u64) << 21 | f[2] as u64).collect();
        keys.sort_unstable();
        const M: u64 = (1 << 21) - 1;
        for (f, k) in t.iter_mut().zip(keys) {
            *f = [(k >> 42) as u32, (k >> 21 & M) as u32, (k & M) as u32];
        }
        return;
    }
    t.sort_unstable();
}

/// Four `u32` fields, most significant first, as one `u128` (ordered like the tuple).
#[inline]
pub fn pack4(a: u32, b: u32, c: u32, d: u32) -> u128 {
    (a as u128) << 96 | (b as u128) << 64 | (c as u128) << 32 | d as u128
}

/// Field `i` (0 = most significant) of a [`pack4`] key.
#[inline]
pub fn field4(k: u128, i: u32) -> u32 {
    (k >> (96 - 32 * i)) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> u32 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 33) as u32
    }

    #[test]
    fn packed_sorts_equal_the_tuple_sorts() {
        let mut seed = 11u64;
        for (n, range) in [(0usize, 4u32), (1, 4), (50, 4), (500, 128), (500, 1024), (300, 5000)] {
            let v: Vec<[u32; 3]> = (0..n).map(|_| [0; 3].map(|_| lcg(&mut seed) % range)).collect();
            let mut want: Vec<u32> = (0..n as u32).collect();
            want.sort_by_key(|&i| (v[i as usize][2], v[i as usize][1], v[i as usize][0]));
            assert_eq!(zyx_order(&v), want, "{n} {range}");
            for wide in [range, 1 << 22] {
                let mut t: Vec<[u32; 3]> = v.iter().map(|p| p.map(|c| c % wide + (wide >> 1) * (p[0] & 1))).collect();
                let mut want = t.clone();
                want.sort_unstable();
                sort_triples(&mut t);
                assert_eq!(t, want);
            }
        }
        let k = pack4(1, u32::MAX, 3, 4);
        assert_eq!([0, 1, 2, 3].map(|i| field4(k, i)), [1, u32::MAX, 3, 4]);
        assert!(pack4(1, 2, 3, 4) < pack4(1, 2, 4, 0) && pack4(0, u32::MAX, 0, 0) < pack4(1, 0, 0, 0));
    }
}
