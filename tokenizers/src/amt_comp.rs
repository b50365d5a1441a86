//! `amt-comp`: the "Comp. + AMT order" ablation — AMT's face strips (exactly the vertex sequence
//! of [`crate::amt`]) spelled with Nautilus's u/v coordinate coding ([`crate::coords`]). Only
//! defined on the 128-level grid.
//!
//! Token grammar (ids as in `coords`: u `0..1024`, v `1024..3072`, strip-start u `3072..4096`):
//!
//! ```text
//! sequence := strip+
//! strip    := START_U(u₀ + 3072) V(v₀)  vertex*        -- the strip's first vertex
//! vertex   := [U(u)] V(v)                               -- U present iff u ≠ u of the previous vertex
//! ```
//!
//! * `&` has no token of its own: AMT's restart is carried by the strip's first vertex, whose u is
//!   always emitted in the strip-start range (as Nautilus marks shell centres). A restart therefore
//!   costs one token (the u that is always emitted) instead of AMT's `&`.
//! * u-sharing runs between consecutive vertices of a strip: the previous-u register is the u of the
//!   vertex just emitted (the start vertex included, so there is no Nautilus-style first-ring quirk)
//!   and resets at every strip start.
//! * A vertex occurrence spans its optional U (or START_U) token and its V token.

use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::amt::{flush_strip, strip_order, StripOrder, Welder, AMT_STEPS};
use crate::coords::{self, CENTRE_U_BASE, CODE_END, LEVELS, U_SIZE, V_BASE};
use crate::{Decoded, EncodeError, EncoderMemo, Encoding, Occurrence, Options, SharedSteps, Token, Tokenizer};

/// AMT strip order with u/v coordinate compression (module docs).
#[derive(Clone, Debug, Default)]
pub struct AmtComp;

impl AmtComp {
    /// Registry constructor.
    pub fn boxed(_: &Options) -> Box<dyn Tokenizer> {
        Box::new(AmtComp)
    }
}

/// AMT-comp's tokens of a strip order: u (marked at a strip start, repeated only when it changes)
/// and v per vertex. `Encoding::mesh` is the sorted mesh with its faces in strip order.
fn serialise(order: &StripOrder) -> Encoding {
    let mut tokens = Vec::with_capacity(order.sequence.len() * 2);
    let mut occurrences = Vec::with_capacity(order.sequence.len());
    let mut prev_u: Option<u32> = None;
    for item in &order.sequence {
        let Some(v) = *item else {
            prev_u = None;
            continue;
        };
        let (u, vtok) = coords::split(order.mesh.vertices[v as usize]);
        let start = tokens.len() as u32;
        match prev_u {
            None => tokens.push(u + CENTRE_U_BASE),
            Some(p) if p != u => tokens.push(u),
            Some(_) => {}
        }
        tokens.push(vtok);
        prev_u = Some(u);
        occurrences.push(Occurrence { vertex: v, start, end: tokens.len() as u32 });
    }
    let faces = order.face_order.iter().map(|&f| order.mesh.faces[f as usize]).collect();
    Encoding { tokens, occurrences, mesh: QuantizedMesh { levels: order.mesh.levels, vertices: order.mesh.vertices.clone(), faces } }
}

impl Tokenizer for AmtComp {
    fn name(&self) -> &'static str {
        "amt-comp"
    }
    fn description(&self) -> &'static str {
        "ablation: AMT strip order with Nautilus u/v coordinate compression (strip start = start-range u)"
    }
    /// AMT's own preprocessing (the ordering under test is AMT's).
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        mesh::prep::reference::amt::amt_reference(mesh)
    }
    fn shared_steps(&self) -> SharedSteps {
        AMT_STEPS
    }
    /// Fails with [`EncodeError::Levels`] unless `mesh.levels == 128`.
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        if mesh.levels != LEVELS {
            return Err(EncodeError::Levels { got: mesh.levels, need: LEVELS.to_string() });
        }
        Ok(serialise(&strip_order(mesh)?))
    }
    /// [`Tokenizer::encode`] with `amt`'s strip order from `memo`.
    fn encode_with_memo(&self, mesh: &QuantizedMesh, memo: &mut EncoderMemo) -> Result<Encoding, EncodeError> {
        if mesh.levels != LEVELS {
            return Err(EncodeError::Levels { got: mesh.levels, need: LEVELS.to_string() });
        }
        Ok(serialise(&*memo.strip_order(mesh)?))
    }
    /// Ids `>= 4096`, and u / v tokens before any strip start, are invalid. A U immediately
    /// overwritten by another U, and vertices of strips shorter than three (with their u tokens),
    /// are ignored. `levels` other than 128 decode nothing (every token is invalid).
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut out = Welder::new(LEVELS, tokens.len());
        let (mut invalid, mut ignored) = (0, 0);
        if levels != LEVELS {
            return Decoded { mesh: out.finish(), invalid_tokens: tokens.len(), ignored_tokens: 0 };
        }
        let mut strip: Vec<[u32; 3]> = Vec::new();
        // tokens spent on the current strip, to count them as ignored if it makes no face
        let mut strip_tokens = 0usize;
        let mut cur_u: Option<u32> = None;
        let mut u_pending = false;
        let close = |strip: &mut Vec<[u32; 3]>, strip_tokens: &mut usize, out: &mut Welder| -> usize {
            let n = if strip.len() < 3 { *strip_tokens } else { 0 };
            flush_strip(strip, out);
            *strip_tokens = 0;
            n
        };
        for &t in tokens {
            if t >= CODE_END {
                invalid += 1;
            } else if t >= CENTRE_U_BASE {
                if u_pending {
                    ignored += 1;
                    strip_tokens -= 1;
                }
                ignored += close(&mut strip, &mut strip_tokens, &mut out);
                cur_u = Some(t - CENTRE_U_BASE);
                u_pending = true;
                strip_tokens = 1;
            } else if t >= V_BASE {
                match cur_u {
                    Some(u) => {
                        strip.push(coords::join(u, t).expect("u and v in range by construction"));
                        strip_tokens += 1;
                        u_pending = false;
                    }
                    None => invalid += 1,
                }
            } else {
                debug_assert!(t < U_SIZE);
                if cur_u.is_none() {
                    invalid += 1;
                    continue;
                }
                if u_pending {
                    ignored += 1;
                    strip_tokens -= 1;
                }
                cur_u = Some(t);
                u_pending = true;
                strip_tokens += 1;
            }
        }
        ignored += close(&mut strip, &mut strip_tokens, &mut out);
        Decoded { mesh: out.finish(), invalid_tokens: invalid, ignored_tokens: ignored }
    }
    fn keeps_orientation(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::amt::Amt;

    fn strip_mesh() -> QuantizedMesh {
        QuantizedMesh {
            levels: 128,
            vertices: vec![[0, 0, 0], [0, 0, 1], [0, 1, 0], [0, 1, 1], [100, 5, 5], [101, 5, 5], [100, 6, 5]],
            faces: vec![[0, 1, 2], [1, 2, 3], [4, 5, 6]],
        }
    }

    #[test]
    fn shares_u_and_marks_strip_starts() {
        let enc = AmtComp.encode(&strip_mesh()).unwrap();
        // strip 1: four vertices in one u cell → START_U V V V V; strip 2: three vertices, x=100/101
        let starts = enc.tokens.iter().filter(|&&t| t >= CENTRE_U_BASE).count();
        assert_eq!(starts, 2);
        // z,y,x order puts (0,1,0) (v = 128) before (0,0,1) (v = 1)
        assert_eq!(&enc.tokens[..5], &[CENTRE_U_BASE, V_BASE, V_BASE + 128, V_BASE + 1, V_BASE + 129]);
        assert_eq!(enc.occurrences.len(), 7);
        let dec = AmtComp.decode(&enc.tokens, 128);
        assert!(crate::roundtrip::same_faces(&enc.mesh, &dec.mesh, false));
        assert_eq!((dec.invalid_tokens, dec.ignored_tokens), (0, 0));
        // same vertex order as AMT
        let amt = Amt.encode(&strip_mesh()).unwrap();
        let a: Vec<u32> = amt.occurrences.iter().map(|o| o.vertex).collect();
        let b: Vec<u32> = enc.occurrences.iter().map(|o| o.vertex).collect();
        assert_eq!(a, b);
    }

    #[test]
    fn rejects_other_grids() {
        let mut m = strip_mesh();
        m.levels = 512;
        assert!(matches!(AmtComp.encode(&m), Err(EncodeError::Levels { got: 512, .. })));
    }
}
