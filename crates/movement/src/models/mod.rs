//! Models: a hand-written planar chain, `motus_mechanics`' planar trees as [`crate::Multibody`]
//! (`planar`), and the problems built on them.

pub mod chain;
pub mod foot;
pub mod planar;
pub mod simple;
pub mod two_link;
