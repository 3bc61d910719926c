//! `motus-nlp`: a sparse nonlinear programming interface and an SQP solver on it, with Clarabel
//! solving each QP subproblem. Knows nothing of biomechanics (layer 1 of DESIGN.md).
//!
//! The entry point is `sqp::solve(&problem, &start, &settings, &mut |iteration| {...})`:
//! problem data ([`Problem`]), settings ([`Settings`]), the start ([`Start`]) and the result
//! ([`Solution`]) are separate types, as in Clarabel.

// Index loops mirror the formulas (rows i, columns j) and `!(a > b)` rejects NaN on purpose.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod ad;
pub mod linalg;
pub mod problem;
pub mod settings;
pub mod solution;
pub mod sqp;

pub use problem::Problem;
pub use settings::{HessianMode, Settings, Start};
pub use solution::{Iteration, KktResiduals, Solution, Status, Timing, Violation, ViolationKind};
pub mod problems;
