//! `motus-posture`: the static 3D standing posture model of Paper 1 (thesis sect. 2.5.1, 2.8.1),
//! its patient assessment, its NLP and its outputs.
//!
//! * [`assessment`]: the patient assessment (JSON contract, validation).
//! * [`curves`]: smooth maximum-moment curves of the 16 muscle groups per leg (thesis Table 2.1,
//!   the peronei as group 16).
//! * [`grading`]: the plantarflexors' grades on the heel-raise scale.
//! * [`model`]: the 8-segment, 21-dof model scaled to a subject.
//! * [`passive`]: passive joint moments inside the range (Riener and Edrich 1999).
//! * [`layout`]: the NLP's variables and rows as named blocks.
//! * [`problem`]: the NLP (unknowns, equilibrium and contact constraints, cost) as AD elements.
//! * [`geometry`]: whole-body kinematics for results and checks.
//! * [`solve`](mod@solve): the entry point [`solve()`] (validation once, starts, best optimum).
//! * [`options`]: options and control of a solve; [`result`]: the result types and how they
//!   are built from an NLP point.
//! * [`mot`]: the posture as an OpenSim motion file.
//! * [`names`]: labels, units and sign conventions of the result's quantities.
//!
//! The muscle and segment data derive from the OpenSim model gait2392 (Delp et al. 1990;
//! Anderson and Pandy 1999, 2001; Yamaguchi and Zajac 1989; OpenSim port by Thelen, Seth,
//! Anderson and Delp; CC BY 3.0): Delp S.L. et al., "An interactive graphics-based model of the
//! lower extremity to study orthopaedic surgical procedures", IEEE Trans Biomed Eng 37:757-767,
//! 1990. See `data/README.md`.

// Index loops over fixed-size numeric arrays mirror the formulas (rows, coordinates, sides).
#![allow(clippy::needless_range_loop)]

pub mod assessment;
pub mod curves;
mod diagnosis;
pub mod geometry;
pub mod grading;
pub mod layout;
pub mod limits;
pub mod model;
pub mod mot;
mod multistart;
pub mod names;
pub mod options;
pub mod passive;
pub mod problem;
pub mod result;
pub mod solve;
mod starts;
mod watch;

pub use assessment::{Assessment, FieldError};
pub use solve::{
    ClosestInfeasible, Control, Outcome, Posture, PostureResult, PostureStatus, SolveOptions,
    StartIteration, Valid, ViolatedLimit, WarmStart, solve, solve_valid,
};
