//! [`EncoderMemo`]: the results of encoder steps that several tokenizers run identically, kept for
//! the next tokenizer that runs the same step on the same mesh.
//!
//! Each entry is keyed by the step's own input (the mesh itself, compared by value, and the
//! step's parameters), so a memo can only ever hand back what the step would compute: a memo
//! holding another mesh's steps just misses. A harness keeps one memo per input mesh across the
//! tokenizers it runs ([`Tokenizer::encode_with_memo`](crate::Tokenizer::encode_with_memo)).

use std::rc::Rc;

use mesh::QuantizedMesh;

use crate::amt::{strip_order, StripOrder};
use crate::shell::{shells, Shell, Traversal};
use crate::EncodeError;

/// Shared encoder steps of one mesh (module docs). Today: the Nautilus family's shells
/// (`nautilus` and `nautilus-rep-only` walk the same shells of the same ordered mesh) and AMT's
/// strip order (`amt` and `amt-comp`).
#[derive(Default)]
pub struct EncoderMemo {
    shells: Vec<(QuantizedMesh, Traversal, bool, Rc<[Shell]>)>,
    strips: Vec<(QuantizedMesh, Rc<StripOrder>)>,
}

impl EncoderMemo {
    /// [`shells`]`(m, traversal, fix_orient)`, computed once per mesh and parameters.
    pub(crate) fn shells(&mut self, m: &QuantizedMesh, traversal: Traversal, fix_orient: bool) -> Rc<[Shell]> {
        if let Some((.., s)) = self.shells.iter().find(|(k, t, f, _)| *t == traversal && *f == fix_orient && k == m) {
            return Rc::clone(s);
        }
        let s: Rc<[Shell]> = shells(m, traversal, fix_orient).into();
        self.shells.push((m.clone(), traversal, fix_orient, Rc::clone(&s)));
        s
    }

    /// [`strip_order`]`(m)`, computed once per mesh (its only error, an empty face list, is
    /// not kept: it costs nothing to find again).
    pub(crate) fn strip_order(&mut self, m: &QuantizedMesh) -> Result<Rc<StripOrder>, EncodeError> {
        if let Some((_, s)) = self.strips.iter().find(|(k, _)| k == m) {
            return Ok(Rc::clone(s));
        }
        let s = Rc::new(strip_order(m)?);
        self.strips.push((m.clone(), Rc::clone(&s)));
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{by_name, names, Options};

    /// A `w × h` grid of squares on the 128-level grid, each split into two triangles.
    fn grid(w: u32, h: u32, lift: u32) -> QuantizedMesh {
        let vertices = (0..=h).flat_map(|y| (0..=w).map(move |x| [x * 5, y * 7, (x * y + lift) % 128])).collect();
        let at = |x: u32, y: u32| y * (w + 1) + x;
        let faces = (0..h)
            .flat_map(|y| (0..w).flat_map(move |x| [[at(x, y), at(x + 1, y), at(x + 1, y + 1)], [at(x, y), at(x + 1, y + 1), at(x, y + 1)]]))
            .collect();
        QuantizedMesh { levels: 128, vertices, faces }
    }

    /// The contract of `Tokenizer::encode_with_memo`: every registered tokenizer, with one memo
    /// shared by all of them over several meshes (so it holds other meshes' and other schemes'
    /// steps, and an empty mesh's error), gives exactly what `encode` gives.
    #[test]
    fn memo_encodes_equal_plain_encodes() {
        let meshes = [grid(3, 2, 0), grid(5, 4, 9), grid(3, 2, 1), grid(3, 2, 0), QuantizedMesh { levels: 128, ..Default::default() }];
        let toks: Vec<_> = names().into_iter().map(|n| by_name(n, &Options::default()).expect("registered")).collect();
        let mut memo = EncoderMemo::default();
        for m in &meshes {
            for tok in &toks {
                assert_eq!(tok.encode_with_memo(m, &mut memo), tok.encode(m), "{} on a mesh of {} faces", tok.name(), m.faces.len());
            }
        }
        assert!(!memo.shells.is_empty() && !memo.strips.is_empty(), "the memo was used");
    }
}
