//! DeepMesh, an improved BPT at 512 levels (`zhaorw02/DeepMesh` @ 5c8ac4e9,
//! `sft/datasets/serializaiton.py::serialize`; tokenizers-2.md §1). Golden suffix `deepmesh`.
//!
//! Ordering and traversal are BPT's ([`crate::shell`]: release shell walk with `fix_orient`) on
//! the mesh ordered by [`deepmesh_reference::order`] (512-level block-first key).
//!
//! Coding, per grid value `q` (x, y, z): patch `q/128` (0..4), block `(q%128)/16` (0..8), offset
//! `q%16` (0..16) per axis; ids `patch = px·16 + py·4 + pz` (0..64), `block = 64 + bx·64 + by·8 + bz`
//! (64..576), `offset = 576 + ox·256 + oy·16 + oz` (576..4672), shell-start patch `patch + 4672`
//! (4672..4736). A register `(patch, block)` compresses: a vertex whose (patch, block) equals it
//! emits `[offset]`, one with the same patch `[block, offset]`, any other `[patch', block, offset]`.
//! Between shells the register is cleared, and a vertex met with a cleared register (a centre)
//! emits its patch as `patch + 4672`, which the register then holds. The stream opens with the
//! first centre's plain `[patch, block]` and the register set to them, so the first centre costs
//! three tokens and carries no shell marker.
//!
//! Reference quirk (kept by default): after a marked centre the register holds `patch + 4672`,
//! which never equals a plain patch, so the first ring vertex of every shell but the first always
//! emits all three tokens. [`Options::fix_centre_u_quirk`] makes the register hold the plain patch.
//!
//! Model ids (`sample.py`): BOS = 4736, EOS = 4737 (also PAD); vocabulary 4738.
//!
//! Protocols: `reference` = [`deepmesh_reference::deepmesh_reference`] (9-bit preprocessing).
//! `common` = the shared 128-level preparation moved onto the 512 grid
//! ([`deepmesh_reference::common_on_512`], `q → 4q + 2`): the same N faces as every other scheme
//! under `common`, written in DeepMesh's codes. That makes its `common` ratio comparable face for
//! face with the others; its `reference` ratio is the one at its native 512-level resolution.

use mesh::prep::{common_protocol, PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

pub use crate::deepmesh_reference::{deepmesh_reference, DEEPMESH_LEVELS};
use crate::shell::{check_grid_levels, shells, Emitter, FanDecoder, Traversal};
use crate::{deepmesh_reference, Decoded, EncodeError, Encoding, Options, Token, Tokenizer};

/// Patches, blocks and offsets per axis.
pub const PATCHES: u32 = 4;
pub const BLOCKS: u32 = 8;
pub const OFFSETS: u32 = 16;
/// First block id.
pub const BLOCK_BASE: u32 = PATCHES * PATCHES * PATCHES;
/// First offset id.
pub const OFFSET_BASE: u32 = BLOCK_BASE + BLOCKS * BLOCKS * BLOCKS;
/// First shell-start (centre) patch id.
pub const CENTRE_BASE: u32 = OFFSET_BASE + OFFSETS * OFFSETS * OFFSETS;
/// One past the last code id.
pub const CODE_END: u32 = CENTRE_BASE + BLOCK_BASE;
/// The model's BOS and EOS ids.
pub const BOS: u32 = CODE_END;
pub const EOS: u32 = CODE_END + 1;

/// The DeepMesh tokenizer.
#[derive(Clone, Debug)]
pub struct DeepMesh {
    pub fix_centre_u_quirk: bool,
}

/// `deepmesh`.
pub fn new(opts: &Options) -> Box<dyn Tokenizer> {
    Box::new(DeepMesh { fix_centre_u_quirk: opts.fix_centre_u_quirk })
}

/// `(patch id, block id, offset id)` of a grid vertex on the 512-level grid.
pub fn split3(q: [u32; 3]) -> (u32, u32, u32) {
    let within = BLOCKS * OFFSETS;
    let p = q.map(|c| c / within);
    let b = q.map(|c| (c % within) / OFFSETS);
    let o = q.map(|c| c % OFFSETS);
    (
        p[0] * PATCHES * PATCHES + p[1] * PATCHES + p[2],
        BLOCK_BASE + b[0] * BLOCKS * BLOCKS + b[1] * BLOCKS + b[2],
        OFFSET_BASE + o[0] * OFFSETS * OFFSETS + o[1] * OFFSETS + o[2],
    )
}

/// Inverse of [`split3`]; `None` when an id is out of its range.
pub fn join3(patch: u32, block: u32, offset: u32) -> Option<[u32; 3]> {
    if patch >= BLOCK_BASE || !(BLOCK_BASE..OFFSET_BASE).contains(&block) || !(OFFSET_BASE..CENTRE_BASE).contains(&offset) {
        return None;
    }
    let (b, o) = (block - BLOCK_BASE, offset - OFFSET_BASE);
    let digits = |v: u32, base: u32| [v / (base * base), (v / base) % base, v % base];
    let (p, b, o) = (digits(patch, PATCHES), digits(b, BLOCKS), digits(o, OFFSETS));
    Some([0, 1, 2].map(|k| p[k] * BLOCKS * OFFSETS + b[k] * OFFSETS + o[k]))
}

impl Tokenizer for DeepMesh {
    fn name(&self) -> &'static str {
        "deepmesh"
    }

    fn description(&self) -> &'static str {
        "DeepMesh improved BPT at 512 levels: BPT shells, patch/block/offset register coding (zhaorw02/DeepMesh 5c8ac4e9)"
    }

    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        deepmesh_reference(mesh)
    }

    /// The shared preparation on DeepMesh's grid (module docs).
    fn prepare_common(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        common_protocol(mesh).map(deepmesh_reference::common_on_512)
    }

    fn shares_common_protocol(&self) -> bool {
        false
    }

    /// Orders the mesh as the reference does (identity on `prepare_reference` output), walks the
    /// BPT shells and writes the register coding (module docs). Errors: not a 512-level grid,
    /// coordinates or indices out of range, no proper face.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        check_grid_levels(mesh, DEEPMESH_LEVELS)?;
        let (ordered, _) = deepmesh_reference::order(mesh);
        if ordered.faces.is_empty() {
            return Err(EncodeError::Empty);
        }
        let mut out = Emitter::with_capacity(ordered.faces.len() * 2, ordered.faces.len() * 2);
        // The register; `None` = cleared (between shells).
        let mut reg: Option<(Token, Token)> = None;
        let mut toks: Vec<Token> = Vec::with_capacity(3);
        for (i, shell) in shells(&ordered, Traversal::Release, true).into_iter().enumerate() {
            for (k, &v) in std::iter::once(&shell.centre).chain(&shell.ring).enumerate() {
                let (p, b, o) = split3(ordered.vertices[v as usize]);
                toks.clear();
                if i == 0 && k == 0 {
                    // the stream opens with the first centre's plain patch and block
                    toks.extend([p, b, o]);
                    reg = Some((p, b));
                } else {
                    match reg {
                        Some((rp, rb)) if rp == p && rb == b => toks.push(o),
                        Some((rp, _)) if rp == p => {
                            toks.extend([b, o]);
                            reg = Some((p, b));
                        }
                        cleared => {
                            let marked = if cleared.is_none() { p + CENTRE_BASE } else { p };
                            toks.extend([marked, b, o]);
                            reg = Some((if self.fix_centre_u_quirk { p } else { marked }, b));
                        }
                    }
                }
                out.emit(v, &toks);
            }
            reg = None;
        }
        Ok(out.finish(ordered))
    }

    /// Grammar (the reference's `deserialize`): a centre patch id (4672..4736) opens a shell, the
    /// stream start opens the first; inside a shell patch ids set the patch, block ids the block,
    /// and each offset is a vertex (the first of a shell its centre); faces are
    /// `(centre, r_j, r_{j+1})`. Invalid: ids ≥ 4736 (BOS/EOS included), an offset before the
    /// shell has set both patch and block (the reference would decode it from zeroed registers),
    /// degenerate fan triangles. Ignored: shells that close no face, patch/block ids overridden or
    /// left before use. Non-512 grids: every token is invalid.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut dec = FanDecoder::new(levels, tokens.len());
        if levels != DEEPMESH_LEVELS {
            dec.invalid = tokens.len();
            return dec.finish();
        }
        let mut patch: Option<u32> = None;
        let mut block: Option<u32> = None;
        // patch / block ids read but not yet used by a vertex
        let (mut patch_pending, mut block_pending) = (false, false);
        dec.start_shell();
        for &t in tokens {
            if t >= CODE_END {
                dec.invalid += 1;
            } else if t >= CENTRE_BASE {
                dec.dangling(usize::from(patch_pending) + usize::from(block_pending));
                dec.start_shell();
                dec.tokens(1);
                (patch, block) = (Some(t - CENTRE_BASE), None);
                (patch_pending, block_pending) = (true, false);
            } else if t < BLOCK_BASE {
                dec.tokens(1);
                dec.dangling(usize::from(patch_pending));
                patch = Some(t);
                patch_pending = true;
            } else if t < OFFSET_BASE {
                dec.tokens(1);
                dec.dangling(usize::from(block_pending));
                block = Some(t);
                block_pending = true;
            } else {
                match patch.zip(block).and_then(|(p, b)| join3(p, b, t)) {
                    Some(q) => {
                        dec.tokens(1);
                        (patch_pending, block_pending) = (false, false);
                        dec.vertex(q);
                    }
                    None => dec.invalid += 1,
                }
            }
        }
        dec.dangling(usize::from(patch_pending) + usize::from(block_pending));
        dec.finish()
    }

    fn keeps_orientation(&self) -> bool {
        false
    }

    /// `[4736] + codes + [4737]` (`sample.py`).
    fn model_input_ids(&self, enc: &Encoding) -> Option<Vec<i64>> {
        let mut ids = Vec::with_capacity(enc.tokens.len() + 2);
        ids.push(i64::from(BOS));
        ids.extend(enc.tokens.iter().map(|&t| i64::from(t)));
        ids.push(i64::from(EOS));
        Some(ids)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coding_matches_worked_example() {
        // cube centre v2 = (499, 12, 12): patch (3,0,0) = 48, block (7,0,0) = 512, offset (3,12,12) = 1548
        assert_eq!(split3([499, 12, 12]), (48, 512, 1548));
        assert_eq!(join3(48, 512, 1548), Some([499, 12, 12]));
        assert_eq!(join3(64, 512, 1548), None);
        assert_eq!((BOS, EOS, CENTRE_BASE), (4736, 4737, 4672));
        for q in [[0, 0, 0], [511, 511, 511], [128, 17, 300]] {
            let (p, b, o) = split3(q);
            assert_eq!(join3(p, b, o), Some(q));
        }
    }
}
