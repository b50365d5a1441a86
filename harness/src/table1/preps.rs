//! The preparations of one mesh for every tokenizer × protocol of a Table 1 run, each made once.
//!
//! What can be shared is declared by the tokenizers, never decided here by name: the `common`
//! protocol for every tokenizer that [`shares_common_protocol`], a reference pipeline for every
//! tokenizer declaring the same [`SharedSteps::reference`] key, and on top of either the encoder
//! order of [`SharedSteps::encode_order`] (one face sort per mesh and order, which the encoders
//! then find already done). Anything else is prepared per tokenizer, as
//! [`measure::prepare`](super::measure::prepare) does. The results, errors included, are exactly
//! what each tokenizer would get on its own: same preparation function, same error text, and an
//! ordered mesh that its `encode` maps to the same encoding as the unordered one.
//!
//! [`shares_common_protocol`]: tokenizers::Tokenizer::shares_common_protocol

use std::borrow::Cow;

use mesh::prep::reference::nautilus::{order_mesh, VertexOrder};
use mesh::prep::Prepared;
use mesh::Mesh;
use tokenizers::{SharedSteps, Tokenizer};

use super::measure;
use crate::spec::Protocol;

/// A shared preparation before any encoder order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Base {
    Common,
    Reference(&'static str),
}

/// A shared preparation: its base and the encoder order applied to it, if any.
type Key = (Base, Option<VertexOrder>);
type Made = Result<Prepared, String>;

/// The per-mesh cache (module docs).
pub struct MeshPreps<'a> {
    mesh: &'a Mesh,
    made: Vec<(Key, Made)>,
}

impl<'a> MeshPreps<'a> {
    pub fn new(mesh: &'a Mesh) -> Self {
        MeshPreps { mesh, made: Vec::new() }
    }

    /// `tok`'s preparation of the mesh under `protocol`, as [`measure::prepare`] gives it (up to
    /// an encoder order the tokenizer applies itself).
    pub fn get(&mut self, tok: &dyn Tokenizer, protocol: Protocol) -> Result<Cow<'_, Prepared>, String> {
        let SharedSteps { reference, encode_order } = tok.shared_steps();
        let base = match protocol {
            Protocol::Common if tok.shares_common_protocol() => Some(Base::Common),
            Protocol::Reference => reference.map(Base::Reference),
            Protocol::Common => None,
        };
        let Some(base) = base else {
            return measure::prepare(tok, self.mesh, protocol).map(Cow::Owned);
        };
        let at = self.made_at((base, None), |_| measure::prepare(tok, self.mesh, protocol));
        let at = match encode_order {
            None => at,
            Some(order) => self.made_at((base, Some(order)), |made| {
                let unordered = made[at].1.as_ref().map_err(Clone::clone)?;
                Ok(Prepared { mesh: order_mesh(&unordered.mesh, order).0, ..unordered.clone() })
            }),
        };
        self.made[at].1.as_ref().map(Cow::Borrowed).map_err(Clone::clone)
    }

    /// Index of `key`'s preparation, made by `make` (from those made so far) if it is not there yet.
    fn made_at(&mut self, key: Key, make: impl FnOnce(&[(Key, Made)]) -> Made) -> usize {
        match self.made.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => {
                let p = make(&self.made);
                self.made.push((key, p));
                self.made.len() - 1
            }
        }
    }
}
