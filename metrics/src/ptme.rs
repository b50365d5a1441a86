//! FreeMesh's per-token mesh entropy (PTME), `freemesh2025/FreeMesh@52353ed` `intuition.py`
//! (protocols.md §5.3), in the definition in force since commit `a19440f` (2025-04-01):
//!
//! `avg_entropy(s, vocab) = H(s) / Σ_c p_c·len(vocab[c])`, with `H` the Shannon entropy in bits of
//! the token unigram frequencies `p_c` of the sequence and `len(vocab[c])` the number of base
//! symbols token `c` expands to. For one sequence the divisor is |S_raw|/|S|, so PTME = H ×
//! compression rate. (Before `a19440f` the divisor was the *unweighted* mean of the vocabulary
//! entries' lengths; that older reading is [`ptme_pre_2025_04_01`].)
//!
//! For a mesh tokenizer whose tokens are not merged symbols, the base sequence is the 9 coordinates
//! per face, so PTME = H × tokens/(9·faces) ([`ptme_of_mesh_tokens`]).

use std::collections::HashMap;
use std::hash::Hash;

/// Distinct tokens of `s` with their counts, in first-occurrence order (Python `Counter` order,
/// the order the peer sums in).
fn counts<T: Eq + Hash>(s: &[T]) -> Vec<(&T, usize)> {
    let mut out: Vec<(&T, usize)> = Vec::new();
    let mut index: HashMap<&T, usize> = HashMap::new();
    for t in s {
        match index.get(t) {
            Some(&i) => out[i].1 += 1,
            None => {
                index.insert(t, out.len());
                out.push((t, 1));
            }
        }
    }
    out
}

/// Shannon entropy in bits of the unigram frequencies of `s` (`entropy(s)`); 0 for an empty
/// sequence.
pub fn entropy_bits<T: Eq + Hash>(s: &[T]) -> f64 {
    let n = s.len() as f64;
    counts(s)
        .into_iter()
        .map(|(_, c)| {
            let p = c as f64 / n;
            -p * p.log2()
        })
        .sum()
}

/// `avg_entropy(s, vocab)`: entropy over the frequency-weighted expansion length, with
/// `expansion(c)` the number of base symbols of token `c`. `None` for an empty sequence.
pub fn ptme<T: Eq + Hash>(s: &[T], expansion: impl Fn(&T) -> usize) -> Option<f64> {
    if s.is_empty() {
        return None;
    }
    let n = s.len() as f64;
    let (mut h, mut avg_l) = (0.0, 0.0);
    for (t, c) in counts(s) {
        let p = c as f64 / n;
        h += -p * p.log2();
        avg_l += p * expansion(t) as f64;
    }
    Some(h / avg_l)
}

/// The definition before 2025-04-01: entropy over the unweighted mean expansion length of the
/// vocabulary entries `vocab_lengths`.
pub fn ptme_pre_2025_04_01<T: Eq + Hash>(s: &[T], vocab_lengths: &[usize]) -> Option<f64> {
    if s.is_empty() || vocab_lengths.is_empty() {
        return None;
    }
    let mean = vocab_lengths.iter().sum::<usize>() as f64 / vocab_lengths.len() as f64;
    Some(entropy_bits(s) / mean)
}

/// PTME of a mesh token sequence whose base sequence is the 9 coordinates of each of `faces`
/// faces: `H(tokens) × tokens/(9·faces)` (the divisor Σ p_c·len = 9·faces/tokens).
pub fn ptme_of_mesh_tokens<T: Eq + Hash>(tokens: &[T], faces: usize) -> Option<f64> {
    if tokens.is_empty() || faces == 0 {
        return None;
    }
    Some(entropy_bits(tokens) * tokens.len() as f64 / (9.0 * faces as f64))
}

/// [`ptme_of_mesh_tokens`] for integer token ids (Table 1's column): the counts in a dense array
/// instead of a hash map, summed in the same first-occurrence order, so the value is bit for bit
/// the generic one. Ids above 2²⁴ fall back to the generic path.
pub fn ptme_of_token_ids(tokens: &[u32], faces: usize) -> Option<f64> {
    if tokens.is_empty() || faces == 0 {
        return None;
    }
    let max = *tokens.iter().max().expect("non-empty") as usize;
    if max >= 1 << 24 {
        return ptme_of_mesh_tokens(tokens, faces);
    }
    let mut count = vec![0u32; max + 1];
    let mut order: Vec<u32> = Vec::new();
    for &t in tokens {
        let c = &mut count[t as usize];
        if *c == 0 {
            order.push(t);
        }
        *c += 1;
    }
    let n = tokens.len() as f64;
    let h: f64 = order
        .iter()
        .map(|&t| {
            let p = count[t as usize] as f64 / n;
            -p * p.log2()
        })
        .sum();
    Some(h * tokens.len() as f64 / (9.0 * faces as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vocab(extra: &[(char, usize)]) -> impl Fn(&char) -> usize + '_ {
        move |c| extra.iter().find(|e| e.0 == *c).map_or(1, |e| e.1)
    }

    /// The toy examples of `intuition.py` (goldens_sets.json → freemesh_ptme_toys) are checked
    /// exactly in tests/protocol_goldens.rs; these are the file's printed comments.
    #[test]
    fn intuition_comments() {
        let a: Vec<char> = "aaabbb".chars().collect();
        assert_eq!(ptme(&a, vocab(&[])), Some(1.0));
        let b: Vec<char> = "XY".chars().collect();
        assert!((ptme(&b, vocab(&[('X', 3), ('Y', 3)])).unwrap() - 1.0 / 3.0).abs() < 1e-15);
        let d: Vec<char> = "XXYdY".chars().collect();
        assert!((ptme(&d, vocab(&[('X', 2), ('Y', 2)])).unwrap() - 0.846).abs() < 1e-3);
        assert_eq!(entropy_bits(&b), 1.0);
        assert_eq!(ptme::<char>(&[], vocab(&[])), None);
    }

    #[test]
    fn token_id_fast_path_is_the_generic_value_bit_for_bit() {
        let t: Vec<u32> = (0..5000u32).map(|i| (i * 7919 + i / 3) % 613).collect();
        assert_eq!(ptme_of_token_ids(&t, 321), ptme_of_mesh_tokens(&t, 321));
        let big = vec![1u32 << 25, 3, 3, 1 << 25, 9];
        assert_eq!(ptme_of_token_ids(&big, 2), ptme_of_mesh_tokens(&big, 2));
        assert_eq!(ptme_of_token_ids(&[], 2), None);
        // 9 distinct coordinates per face, one face: H = log2 9, compression 1
        let raw: Vec<u32> = (0..9).collect();
        assert!((ptme_of_token_ids(&raw, 1).unwrap() - 9f64.log2()).abs() < 1e-15);
    }
}
