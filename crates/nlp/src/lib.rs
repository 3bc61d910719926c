//! `motus-nlp`: a sparse nonlinear programming interface and an SQP solver on it, with Clarabel
//! solving each QP subproblem. Knows nothing of biomechanics (layer 1 of DESIGN.md).
//!
//! * [`Problem`]: the NLP contract (bounds, objective, gradient, constraints, sparse Jacobian and
//!   Lagrangian Hessian as fixed `(row, col)` structure plus values).
//! * [`ad::AutoDiff`]: any [`ad::Elements`] description (a sum of small elements written once,
//!   generic over the scalar) as a [`Problem`], derivatives by forward-mode AD (num-dual),
//!   assembled element by element.
//! * [`sqp::solve`]`(&problem, &start, &settings, &mut |iteration| ..) -> Solution`: the solver.
//!   [`Settings`], [`Start`] (warm start: x and multipliers) and [`Solution`] (status, x,
//!   multipliers, KKT residuals, log, most violated constraints, timing) are separate types,
//!   as in Clarabel.
//! * [`problems`]: Hock-Schittkowski problems, the cart-pole collocation problem and a
//!   posture-sized block problem, shared by tests, `cargo bench -p motus-nlp` and `motus bench`.
//!
//! The algorithm (module docs of [`sqp`] give the details and sources): automatic scaling;
//! subproblems as equality-constrained QPs on a working set (Newton steps with the exact Hessian,
//! inertia-corrected where needed, primal-dual active-set updates) whenever they pass the
//! optimality checks of the full QP, otherwise the QP by Clarabel with a per-element
//! |eigenvalue|-convexified Hessian (or damped BFGS); elastic mode with penalty steering for
//! inconsistent linearizations; filter line search (or the l1 merit) with second-order
//! corrections.

// Index loops mirror the formulas (rows i, columns j) and `!(a > b)` rejects NaN on purpose.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod ad;
pub mod layout;
pub mod linalg;
pub mod problem;
pub mod settings;
pub mod solution;
pub mod sqp;

pub use problem::Problem;
pub use settings::{Globalization, HessianMode, Settings, Start};
pub use solution::{
    Iteration, KktResiduals, SecondOrder, Solution, Status, Timing, Violation, ViolationKind,
};
pub mod problems;
