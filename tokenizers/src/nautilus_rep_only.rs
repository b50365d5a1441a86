//! Ablation "Rep. only" of the Nautilus paper (Table 3): the shell representation without
//! coordinate compression. Shells come from the continuous traversal of `nautilus`
//! ([`Traversal::Continuous`]); every vertex is spelled by its raw grid coordinates `x y z`
//! (tokens 0..128).
//!
//! Shell delimiting: no separator token. As in Nautilus, where the centre's u lives in its own
//! id range, the centre's x is shifted into `128..256` (`x + 128`), which marks the shell start
//! at no token cost. This measures the representation alone (tokenizers.md §5.1 measured 0.475
//! for this and 0.498 with an extra `&` per shell; the paper reports 0.484). Vocabulary 256.

use mesh::prep::reference::nautilus::{nautilus_reference, VertexOrder};
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::coords::LEVELS;
use crate::shell::{NAUTILUS_STEPS, ordered_for_encoding, shells, Emitter, FanDecoder, Shell, Traversal};
use crate::{Decoded, EncodeError, EncoderMemo, Encoding, Options, SharedSteps, Token, Tokenizer};

/// Offset of the centre's x coordinate (the shell-start marker).
pub const CENTRE_X_BASE: u32 = LEVELS;
/// One past the last id.
pub const VOCAB: u32 = 2 * LEVELS;

/// The representation-only ablation.
#[derive(Clone, Debug, Default)]
pub struct NautilusRepOnly;

/// `nautilus-rep-only` (no options apply).
pub fn new(_opts: &Options) -> Box<dyn Tokenizer> {
    Box::new(NautilusRepOnly)
}

impl Tokenizer for NautilusRepOnly {
    fn name(&self) -> &'static str {
        "nautilus-rep-only"
    }

    fn description(&self) -> &'static str {
        "Nautilus ablation Rep. only: continuous shells, raw x y z per vertex, centre x offset by 128 marks shells"
    }

    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        nautilus_reference(mesh)
    }
    fn shared_steps(&self) -> SharedSteps {
        NAUTILUS_STEPS
    }

    /// Same ordering and shells as `nautilus`, 3 tokens per vertex emission.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        let ordered = ordered_for_encoding(mesh, VertexOrder::Yxz)?;
        let shells = shells(&ordered, Traversal::Continuous, false);
        Ok(serialise(ordered, &shells))
    }
    /// [`Tokenizer::encode`] with `nautilus`'s shells from `memo`.
    fn encode_with_memo(&self, mesh: &QuantizedMesh, memo: &mut EncoderMemo) -> Result<Encoding, EncodeError> {
        let ordered = ordered_for_encoding(mesh, VertexOrder::Yxz)?;
        let shells = memo.shells(&ordered, Traversal::Continuous, false);
        Ok(serialise(ordered, &shells))
    }

    /// Grammar: a token in `128..256` opens a shell and starts its centre's triple; tokens below
    /// 128 fill the current triple; each complete triple is a vertex; faces are
    /// `(centre, r_j, r_{j+1})`. Invalid: ids ≥ 256, coordinates before the first shell start,
    /// degenerate fan triangles. Ignored: tokens of shells that close no face, including a
    /// partial triple cut off by the next shell start. Non-128 grids: every token is invalid.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut dec = FanDecoder::new(levels, tokens.len());
        if levels != LEVELS {
            dec.invalid = tokens.len();
            return dec.finish();
        }
        let mut triple = [0u32; 3];
        let mut filled = 0usize;
        for &t in tokens {
            if t >= VOCAB {
                dec.invalid += 1;
                continue;
            }
            if t >= CENTRE_X_BASE {
                if filled > 0 {
                    dec.dangling(filled);
                }
                dec.start_shell();
                triple[0] = t - CENTRE_X_BASE;
                filled = 1;
            } else if !dec.is_open() {
                dec.invalid += 1;
                continue;
            } else {
                triple[filled] = t;
                filled += 1;
            }
            dec.tokens(1);
            if filled == 3 {
                filled = 0;
                dec.vertex(triple);
            }
        }
        if filled > 0 {
            dec.dangling(filled);
        }
        dec.finish()
    }

    fn keeps_orientation(&self) -> bool {
        false
    }
}

/// The tokens of `ordered`'s `shells`: every vertex as its x y z, the centre's x marked.
fn serialise(ordered: QuantizedMesh, shells: &[Shell]) -> Encoding {
    let mut out = Emitter::with_capacity(ordered.faces.len() * 4, ordered.faces.len() * 2);
    for shell in shells {
        let c = ordered.vertices[shell.centre as usize];
        out.emit(shell.centre, &[c[0] + CENTRE_X_BASE, c[1], c[2]]);
        for &r in &shell.ring {
            out.emit(r, &ordered.vertices[r as usize]);
        }
    }
    out.finish(ordered)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoder_accounting() {
        let t = NautilusRepOnly;
        // stray coordinate, then shell: centre (1,2,3), ring (4,5,6) (7,8,9) (1,2,3)=centre → degenerate
        let d = t.decode(&[5, 129, 2, 3, 4, 5, 6, 7, 8, 9, 1, 2, 3, 999], 128);
        assert_eq!(d.mesh.faces.len(), 1);
        assert_eq!(d.invalid_tokens, 3); // the stray 5, the id 999, one for the degenerate face
        assert_eq!(d.ignored_tokens, 0);
        // a partial triple cut off by the next shell start is ignored, so is a face-less shell
        let d = t.decode(&[129, 2, 3, 4, 5, 130, 0, 0], 128);
        assert_eq!((d.mesh.faces.len(), d.ignored_tokens, d.invalid_tokens), (0, 8, 0));
    }
}

