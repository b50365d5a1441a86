//! A fast non-cryptographic hasher for the integer keys of the hot paths (grid coordinates, edge
//! and face ids), in place of std's SipHash: the multiply-rotate scheme of rustc's `FxHasher`.
//! Nothing here is exposed to untrusted keys that could be chosen to collide, and no output
//! depends on a map's iteration order (std's is randomised per process anyway), so swapping the
//! hasher changes speed only.

use std::hash::{BuildHasherDefault, Hasher};

/// FxHash-style hasher: `h = (h + word) · K` per word, rotated on finish.
#[derive(Clone, Copy, Debug, Default)]
pub struct FastHasher {
    hash: u64,
}

const K: u64 = 0xf135_7aea_2e62_a9c5;

impl FastHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = self.hash.wrapping_add(word).wrapping_mul(K);
    }
}

impl Hasher for FastHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes(c.try_into().unwrap()));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut w = [0u8; 8];
            w[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(w) ^ ((rest.len() as u64) << 59));
        }
    }
    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }
    #[inline]
    fn write_u16(&mut self, i: u16) {
        self.add(u64::from(i));
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.hash.rotate_left(26)
    }
}

/// `BuildHasher` of [`FastHasher`].
pub type FastBuild = BuildHasherDefault<FastHasher>;
/// A `HashMap` with [`FastHasher`]; build with `FastMap::default()` or `with_capacity_and_hasher`.
pub type FastMap<K, V> = std::collections::HashMap<K, V, FastBuild>;
/// A `HashSet` with [`FastHasher`].
pub type FastSet<K> = std::collections::HashSet<K, FastBuild>;

/// An empty [`FastMap`] with room for `n` entries.
pub fn map_with_capacity<K, V>(n: usize) -> FastMap<K, V> {
    FastMap::with_capacity_and_hasher(n, FastBuild::default())
}

/// An empty [`FastSet`] with room for `n` entries.
pub fn set_with_capacity<K>(n: usize) -> FastSet<K> {
    FastSet::with_capacity_and_hasher(n, FastBuild::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_and_sets_behave_like_std() {
        let mut m: FastMap<[u32; 3], u32> = map_with_capacity(4);
        let mut s: FastSet<(u32, u32)> = set_with_capacity(4);
        for i in 0..10_000u32 {
            m.insert([i % 128, i / 128, i % 7], i);
            s.insert((i % 100, i / 100));
        }
        assert_eq!(m.len(), 10_000);
        assert_eq!(m[&[5, 0, 5]], 5);
        assert_eq!(s.len(), 10_000);
        assert!(s.contains(&(99, 99)) && !s.contains(&(100, 0)));
    }
}
