//! Metrics, one concern per module: sequence metrics on encodings, and geometry / topology metrics on
//! model outputs. Nothing here prints or knows about report formats.

pub mod align;
pub mod check;
pub mod distance;
pub mod intersection;
pub mod pair;
pub mod parts;
pub mod protocol;
pub mod ptme;
pub mod sampling;
pub mod sequence;
pub mod subsample;
pub mod topology;
