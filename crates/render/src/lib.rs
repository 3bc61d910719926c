//! motus-render: the figures of Motus as standalone SVG documents (DESIGN.md layer 5).
//!
//! Drawing only: every number drawn comes from the caller (a solved posture, a study table);
//! nothing here solves or estimates anything. Depends on no other Motus crate, so the service
//! can fill the plain data structures from whatever result it holds.
//!
//! - [`posture`]: [`posture::PostureScene`] and [`posture::posture_svg`], the clinical posture
//!   figure (sagittal and frontal stick figures, base of support, angles, activations).
//! - [`plot`]: [`plot::LinePlot`], study plots against a swept input.

pub mod plot;
pub mod posture;

mod axes;
mod geometry;
pub mod svg;
pub mod ticks;
