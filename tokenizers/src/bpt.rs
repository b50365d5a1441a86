//! Hunyuan BPT, blocked & patchified (`Tencent-Hunyuan/bpt` @ 4e6510e7, config
//! `BPT-open-8k-8-16`; tokenizers.md §4). Golden suffix `bpt`.
//!
//! Ordering: block-first vertex sort ([`VertexOrder::BlockFirstYxz`]), faces rotated and sorted
//! as in Nautilus. Traversal: the release shell walk with `fix_orient` (ring reversed when the
//! first fan triangle disagrees with its stored face).
//!
//! Coding on the 128-level grid: block `b = (x/16)·64 + (y/16)·8 + z/16` (0..512), offset
//! `o = (x%16)·256 + (y%16)·16 + z%16 + 512` (512..4608), shell-start block `b + 4608`
//! (4608..5120). Per shell: centre `[b', o]`, then per ring vertex `[b, o]` with `b` omitted when
//! it equals the previous block token. Reference quirks (kept by default): the *first* shell's
//! centre uses the plain block id; from the second shell on the register holds the offset centre
//! block, so the first ring vertex always re-emits its block. [`Options::fix_centre_u_quirk`]
//! makes the register hold the plain centre block in every shell.

use mesh::prep::reference::nautilus::{bpt_reference, VertexOrder};
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::shell::{BPT_STEPS, encode_register_shells, ordered_for_encoding, shells, FanDecoder, Traversal};
use crate::{Decoded, EncodeError, Encoding, Options, SharedSteps, Token, Tokenizer};

/// Blocks per axis (8) and offsets per axis (16) on the 128-level grid.
pub const BLOCKS: u32 = 8;
pub const OFFSETS: u32 = 16;
/// First offset id.
pub const OFFSET_BASE: u32 = BLOCKS * BLOCKS * BLOCKS;
/// First shell-start block id.
pub const START_BLOCK_BASE: u32 = OFFSET_BASE + OFFSETS * OFFSETS * OFFSETS;
/// One past the last id.
pub const VOCAB: u32 = START_BLOCK_BASE + OFFSET_BASE;

/// The BPT tokenizer.
#[derive(Clone, Debug)]
pub struct Bpt {
    pub fix_centre_u_quirk: bool,
}

/// `bpt`.
pub fn new(opts: &Options) -> Box<dyn Tokenizer> {
    Box::new(Bpt { fix_centre_u_quirk: opts.fix_centre_u_quirk })
}

/// `(block id, offset token)` of a grid vertex.
pub fn split_block(q: [u32; 3]) -> (u32, u32) {
    let b = q.map(|c| c / OFFSETS);
    let o = q.map(|c| c % OFFSETS);
    (b[0] * BLOCKS * BLOCKS + b[1] * BLOCKS + b[2], o[0] * OFFSETS * OFFSETS + o[1] * OFFSETS + o[2] + OFFSET_BASE)
}

/// Inverse of [`split_block`]; `None` when out of range.
pub fn join_block(block: u32, offset_token: u32) -> Option<[u32; 3]> {
    if block >= OFFSET_BASE || !(OFFSET_BASE..START_BLOCK_BASE).contains(&offset_token) {
        return None;
    }
    let o = offset_token - OFFSET_BASE;
    let b = [block / (BLOCKS * BLOCKS), (block / BLOCKS) % BLOCKS, block % BLOCKS];
    let o = [o / (OFFSETS * OFFSETS), (o / OFFSETS) % OFFSETS, o % OFFSETS];
    Some([0, 1, 2].map(|k| b[k] * OFFSETS + o[k]))
}

impl Tokenizer for Bpt {
    fn name(&self) -> &'static str {
        "bpt"
    }

    fn description(&self) -> &'static str {
        "Hunyuan BPT blocked & patchified: Nautilus-style shells with fix_orient, block/offset coding (Tencent-Hunyuan/bpt 4e6510e7)"
    }

    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        bpt_reference(mesh)
    }
    fn shared_steps(&self) -> SharedSteps {
        BPT_STEPS
    }

    /// Orders the mesh as the reference does (weld, block-first vertex sort, drop repeated-index
    /// faces, rotate, sort faces, drop unreferenced vertices; the identity on `prepare_reference`
    /// output), walks the shells with `fix_orient` and serialises them.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        let ordered = ordered_for_encoding(mesh, VertexOrder::BlockFirstYxz)?;
        // The first shell is opened by the stream start: its centre block is unmarked.
        let mark_centre = |shell: usize, block: Token| if shell == 0 { block } else { block + START_BLOCK_BASE };
        let shells = shells(&ordered, Traversal::Release, true);
        Ok(encode_register_shells(ordered, &shells, split_block, mark_centre, self.fix_centre_u_quirk))
    }

    /// Grammar: the stream opens the first shell implicitly (its centre carries a plain block id);
    /// a shell-start block opens each further shell; block ids set the current block; each offset
    /// is a vertex (the first of a shell is its centre); faces are `(centre, r_j, r_{j+1})`.
    /// Invalid: ids ≥ 5120, an offset with no block yet, degenerate fan triangles. Ignored: tokens
    /// of shells that close no face, block ids overridden before use. Non-128 grids: every token is
    /// invalid.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut dec = FanDecoder::new(levels, tokens.len());
        if levels != crate::coords::LEVELS {
            dec.invalid = tokens.len();
            return dec.finish();
        }
        dec.start_shell();
        let mut block: Option<u32> = None;
        let mut block_unused = false;
        for &t in tokens {
            if t >= VOCAB {
                dec.invalid += 1;
            } else if t >= START_BLOCK_BASE {
                dec.start_shell();
                dec.tokens(1);
                block = Some(t - START_BLOCK_BASE);
                block_unused = true;
            } else if t < OFFSET_BASE {
                dec.tokens(1);
                if block_unused {
                    dec.dangling(1);
                }
                block = Some(t);
                block_unused = true;
            } else {
                match block.and_then(|b| join_block(b, t)) {
                    Some(q) => {
                        dec.tokens(1);
                        block_unused = false;
                        dec.vertex(q);
                    }
                    None => dec.invalid += 1,
                }
            }
        }
        dec.finish()
    }

    fn keeps_orientation(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_coding_matches_golden_cube() {
        assert_eq!(split_block([124, 3, 3]), (448, 3635));
        assert_eq!(split_block([3, 3, 3]), (0, 1331));
        assert_eq!(join_block(511, 3788), Some([124, 124, 124]));
        assert_eq!(join_block(512, 3788), None);
    }
}
