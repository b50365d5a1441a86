//! Nautilus (ICCV 2025, `Yuxuan-W/Nautilus` @ c3d193b7): shell traversal ([`crate::shell`]) plus
//! u/v coordinate compression ([`crate::coords`]), tokenizers.md §1.
//!
//! Two registered variants:
//! * `nautilus` — continuous shell traversal (the paper's Algorithm 1; parity with the golden
//!   suffix `nautilus_v1_continuous`);
//! * `nautilus-release` — the released code, every centre from the first uncovered face (golden
//!   suffix `nautilus`).
//!
//! Tokens per shell: centre `[u + 3072, v]`, then per ring vertex `[u, v]`, the u omitted when it
//! equals the previous one within the shell. Reference quirk (kept by default): the register
//! holds the *offset* centre u, so the first ring vertex always re-emits its u;
//! [`Options::fix_centre_u_quirk`] compares with the raw centre u instead. No separator: the
//! centre-u range marks shell starts. Vocabulary 0..4096 (4096 would be the model's EOS).

use mesh::prep::reference::nautilus::{nautilus_reference, VertexOrder};
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::coords::{join, split, CENTRE_U_BASE, CODE_END, U_SIZE, V_BASE};
use crate::shell::{NAUTILUS_STEPS, encode_register_shells, ordered_for_encoding, shells, FanDecoder, Shell, Traversal};
use crate::{Decoded, EncodeError, EncoderMemo, Encoding, Options, SharedSteps, Token, Tokenizer};

/// The Nautilus tokenizer in one of its traversal modes.
#[derive(Clone, Debug)]
pub struct Nautilus {
    pub traversal: Traversal,
    pub fix_centre_u_quirk: bool,
}

/// `nautilus`: continuous traversal (golden suffix `nautilus_v1_continuous`).
pub fn new(opts: &Options) -> Box<dyn Tokenizer> {
    Box::new(Nautilus { traversal: Traversal::Continuous, fix_centre_u_quirk: opts.fix_centre_u_quirk })
}

/// `nautilus-release`: the released code's traversal (golden suffix `nautilus`).
pub fn new_release(opts: &Options) -> Box<dyn Tokenizer> {
    Box::new(Nautilus { traversal: Traversal::Release, fix_centre_u_quirk: opts.fix_centre_u_quirk })
}

impl Nautilus {
    /// The tokens of `ordered`'s `shells`: each centre's u marked as a shell start.
    fn serialise(&self, ordered: QuantizedMesh, shells: &[Shell]) -> Encoding {
        let mark_centre = |_shell: usize, u: Token| u + CENTRE_U_BASE;
        encode_register_shells(ordered, shells, split, mark_centre, self.fix_centre_u_quirk)
    }
}

impl Tokenizer for Nautilus {
    fn name(&self) -> &'static str {
        match self.traversal {
            Traversal::Continuous => "nautilus",
            Traversal::Release => "nautilus-release",
        }
    }

    fn description(&self) -> &'static str {
        match self.traversal {
            Traversal::Continuous => "Nautilus shells + u/v compression, continuous traversal (paper Alg. 1; golden nautilus_v1_continuous)",
            Traversal::Release => "Nautilus shells + u/v compression, released code's traversal (Yuxuan-W/Nautilus c3d193b7; golden nautilus)",
        }
    }

    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        nautilus_reference(mesh)
    }
    fn shared_steps(&self) -> SharedSteps {
        NAUTILUS_STEPS
    }

    /// Orders the mesh as the reference does (weld, (y, x, z) vertex sort, drop repeated-index
    /// faces, rotate, sort faces, drop unreferenced vertices; the identity on
    /// `prepare_reference` output), walks the shells and serialises them.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        let ordered = ordered_for_encoding(mesh, VertexOrder::Yxz)?;
        let shells = shells(&ordered, self.traversal, false);
        Ok(self.serialise(ordered, &shells))
    }
    /// [`Tokenizer::encode`] with the shells from `memo` (the continuous traversal's are
    /// `nautilus-rep-only`'s too).
    fn encode_with_memo(&self, mesh: &QuantizedMesh, memo: &mut EncoderMemo) -> Result<Encoding, EncodeError> {
        let ordered = ordered_for_encoding(mesh, VertexOrder::Yxz)?;
        let shells = memo.shells(&ordered, self.traversal, false);
        Ok(self.serialise(ordered, &shells))
    }

    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        decode_uv_shells(tokens, levels)
    }

    /// The Nautilus model: a learned SOS embedding (no id), the codes, EOS 4096.
    fn model_input_ids(&self, enc: &Encoding) -> Option<Vec<i64>> {
        let eos = std::iter::once(i64::from(CODE_END));
        Some(enc.tokens.iter().map(|&t| i64::from(t)).chain(eos).collect())
    }
    fn keeps_orientation(&self) -> bool {
        false
    }
}

/// Decodes a Nautilus u/v shell stream (either quirk setting; the decoder does not need to know).
/// Grammar: a centre-u token opens a shell; u tokens set the current u; each v token is a vertex
/// (the first of a shell is its centre); faces are `(centre, r_j, r_{j+1})`. Invalid: ids ≥ 4096
/// (EOS included), any token before the first centre-u, degenerate fan triangles. Ignored: tokens
/// of shells that close no face, u tokens overridden before use. Non-128 grids: every token is
/// invalid (the coding is only defined on 128 levels).
pub fn decode_uv_shells(tokens: &[Token], levels: u32) -> Decoded {
    let mut dec = FanDecoder::new(levels, tokens.len());
    if levels != crate::coords::LEVELS {
        dec.invalid = tokens.len();
        return dec.finish();
    }
    let mut u: Option<u32> = None;
    let mut u_unused = false;
    for &t in tokens {
        if t >= CODE_END {
            dec.invalid += 1;
        } else if t >= CENTRE_U_BASE {
            dec.start_shell();
            dec.tokens(1);
            u = Some(t - CENTRE_U_BASE);
            u_unused = true;
        } else if !dec.is_open() {
            dec.invalid += 1;
        } else if t < U_SIZE {
            dec.tokens(1);
            if u_unused {
                dec.dangling(1);
            }
            u = Some(t);
            u_unused = true;
        } else {
            debug_assert!(t >= V_BASE);
            match u.and_then(|u| join(u, t)) {
                Some(q) => {
                    dec.tokens(1);
                    u_unused = false;
                    dec.vertex(q);
                }
                None => dec.invalid += 1,
            }
        }
    }
    dec.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoder_survives_garbage_prefixes() {
        let d = decode_uv_shells(&[1500, 5, 9999, 4064, 1411, 24, 1411, 1532, 992, 1532], 128);
        assert_eq!(d.invalid_tokens, 3);
        assert_eq!(d.mesh.faces.len(), 2);
        // truncated shell: centre + one ring vertex closes no face
        let d = decode_uv_shells(&[4064, 1411, 24, 1411], 128);
        assert_eq!((d.mesh.faces.len(), d.ignored_tokens), (0, 4));
    }
}
