//! Ablation "Comp. only" of the Nautilus paper (Table 3): Nautilus's u/v coordinate compression
//! ([`crate::coords`]) applied to the plain face sequence, without shells.
//!
//! Ordering as Nautilus (vertices by (y, x, z), faces rotated smallest index first and sorted by
//! their sorted triple); each face is its three vertices in stored order, so orientation is kept.
//! Each vertex is `[u, v]` with the u omitted when it equals the previously emitted u anywhere in
//! the sequence (u-sharing across faces). Faces are fixed-arity (3 vertices), so no separator.
//! tokenizers.md §5.1 measured 0.63 for this construction (the paper reports 0.549).

use mesh::prep::reference::nautilus::{nautilus_reference, VertexOrder};
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::coords::{join, split, CENTRE_U_BASE, LEVELS, U_SIZE};
use crate::shell::{NAUTILUS_STEPS, ordered_for_encoding, Emitter};
use crate::{Decoded, EncodeError, Encoding, Options, SharedSteps, Token, Tokenizer};

/// The compression-only ablation.
#[derive(Clone, Debug, Default)]
pub struct NautilusCompOnly;

/// `nautilus-comp-only` (no options apply).
pub fn new(_opts: &Options) -> Box<dyn Tokenizer> {
    Box::new(NautilusCompOnly)
}

impl Tokenizer for NautilusCompOnly {
    fn name(&self) -> &'static str {
        "nautilus-comp-only"
    }

    fn description(&self) -> &'static str {
        "Nautilus ablation Comp. only: sorted face soup with u/v coordinate compression and u-sharing"
    }

    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        nautilus_reference(mesh)
    }
    fn shared_steps(&self) -> SharedSteps {
        NAUTILUS_STEPS
    }

    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        let ordered = ordered_for_encoding(mesh, VertexOrder::Yxz)?;
        let mut out = Emitter::with_capacity(ordered.faces.len() * 5, ordered.faces.len() * 3);
        let mut prev_u: Option<u32> = None;
        for f in &ordered.faces {
            for &v in f {
                let (u, vt) = split(ordered.vertices[v as usize]);
                if prev_u == Some(u) {
                    out.emit(v, &[vt]);
                } else {
                    out.emit(v, &[u, vt]);
                    prev_u = Some(u);
                }
            }
        }
        Ok(out.finish(ordered))
    }

    /// Grammar: u tokens (0..1024) set the current u; each v token (1024..3072) is a vertex;
    /// every three vertices form a face in order. Invalid: ids ≥ 3072, a v before any u, all
    /// tokens of a face with two equal corners (it is dropped). Ignored: a trailing incomplete face, u tokens overridden
    /// before use. Non-128 grids: every token is invalid.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut out = Decoded { mesh: QuantizedMesh { levels, ..Default::default() }, ..Default::default() };
        if levels != LEVELS {
            out.invalid_tokens = tokens.len();
            return out;
        }
        let mut index = mesh::fasthash::FastMap::default();
        let mut u: Option<u32> = None;
        let mut u_unused = false;
        let mut corners: Vec<[u32; 3]> = Vec::with_capacity(3);
        let mut pending_tokens = 0usize;
        for &t in tokens {
            if t >= CENTRE_U_BASE {
                out.invalid_tokens += 1;
            } else if t < U_SIZE {
                if u_unused {
                    out.ignored_tokens += 1;
                    pending_tokens -= 1;
                }
                u = Some(t);
                u_unused = true;
                pending_tokens += 1;
            } else {
                let Some(q) = u.and_then(|u| join(u, t)) else {
                    out.invalid_tokens += 1;
                    continue;
                };
                u_unused = false;
                pending_tokens += 1;
                corners.push(q);
                if corners.len() == 3 {
                    let [a, b, c] = [corners[0], corners[1], corners[2]];
                    if a == b || b == c || a == c {
                        out.invalid_tokens += pending_tokens;
                    } else {
                        let f = [a, b, c].map(|q| {
                            let next = out.mesh.vertices.len() as u32;
                            let id = *index.entry(q).or_insert(next);
                            if id == next {
                                out.mesh.vertices.push(q);
                            }
                            id
                        });
                        out.mesh.faces.push(f);
                    }
                    corners.clear();
                    pending_tokens = 0;
                }
            }
        }
        out.ignored_tokens += pending_tokens;
        out
    }

    fn keeps_orientation(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoder_accounting() {
        let t = NautilusCompOnly;
        // v before any u (invalid), then one face sharing u 0, then a dangling u and 1 vertex
        let d = t.decode(&[1500, 0, 1024, 1025, 1026, 7, 3, 1030], 128);
        assert_eq!(d.mesh.faces.len(), 1);
        assert_eq!(d.invalid_tokens, 1);
        // the overridden u 7, plus the trailing incomplete face `3 1030`
        assert_eq!(d.ignored_tokens, 3);
    }
}
