//! `motus-posture`: the static 3D standing posture model of Paper 1 (thesis sect. 2.5.1, 2.8.1),
//! its patient assessment, its NLP and its outputs.
//!
//! The muscle and segment data derive from the OpenSim model gait2392 (Delp et al. 1990;
//! Anderson and Pandy 1999, 2001; Yamaguchi and Zajac 1989; OpenSim port by Thelen, Seth,
//! Anderson and Delp; CC BY 3.0): Delp S.L. et al., "An interactive graphics-based model of the
//! lower extremity to study orthopaedic surgical procedures", IEEE Trans Biomed Eng 37:757-767,
//! 1990. See `data/README.md`.

pub mod assessment;

pub use assessment::{Assessment, FieldError};
