//! What a solve returns, and what it reports while it runs.

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The scaled KKT residuals are below the tolerances.
    Optimal,
    /// The residuals are below the (looser) acceptable tolerances, not the strict ones.
    Acceptable,
    /// No feasible point was found; `x` is a point of (locally) minimal constraint violation.
    Infeasible,
    IterationLimit,
    TimeLimit,
    Cancelled,
    /// The solver could not make progress (QP failure, non-finite values, line search failure).
    NumericalFailure,
    /// The first-order (KKT) conditions hold but the second-order check found a direction of
    /// negative curvature that the negative-curvature steps could not leave (or they were
    /// switched off): `x` is a saddle point, not a minimum, and is not an answer.
    SaddlePoint,
}

impl Status {
    /// A stable lower-case name (`"optimal"`, `"iteration_limit"`, ...) for reports and JSON.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::Acceptable => "acceptable",
            Status::Infeasible => "infeasible",
            Status::IterationLimit => "iteration_limit",
            Status::TimeLimit => "time_limit",
            Status::Cancelled => "cancelled",
            Status::NumericalFailure => "numerical_failure",
            Status::SaddlePoint => "saddle_point",
        }
    }

    /// Whether `x` is a usable optimum (optimal or acceptable).
    pub fn is_success(&self) -> bool {
        matches!(self, Status::Optimal | Status::Acceptable)
    }
}

/// One line of the iteration log, also handed to the progress callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    pub iteration: usize,
    pub objective: f64,
    /// Largest (unscaled) violation of a constraint or bound.
    pub primal_infeasibility: f64,
    /// Largest (scaled) residual of the Lagrangian gradient.
    pub dual_infeasibility: f64,
    pub step_length: f64,
    pub elapsed_seconds: f64,
}

/// Final KKT residuals (scaled as the termination test sees them).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KktResiduals {
    pub primal: f64,
    pub dual: f64,
    pub complementarity: f64,
}

impl KktResiduals {
    /// The largest of the three residuals.
    pub fn max(&self) -> f64 {
        self.primal.max(self.dual).max(self.complementarity)
    }
}

/// A constraint or bound that the final point violates.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// `Constraint(i)` is row `i` of `g`, `Bound(j)` the bounds of variable `j`.
    pub kind: ViolationKind,
    /// Amount by which the bound is missed (positive).
    pub amount: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViolationKind {
    Constraint(usize),
    Bound(usize),
}

/// Where the time of a solve went (seconds), for benchmarks and tuning.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Clarabel QP solves (setup and interior-point iterations).
    pub qp: f64,
    /// Sparse LDL' factorizations and solves of equality-constrained QPs.
    pub eqp: f64,
    /// Objective and constraint values.
    pub functions: f64,
    /// Gradient and Jacobian.
    pub derivatives: f64,
    /// Lagrangian Hessian (exact and convexified).
    pub hessian: f64,
}

/// The second-order check at the final point (see `sqp::second_order`): whether the Lagrangian
/// Hessian is positive semidefinite on the null space of the strongly active constraints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SecondOrder {
    /// `Some(true)`: a local minimum to second order (within the tolerance
    /// `sqp::second_order::CURVATURE_TOLERANCE`); `Some(false)`: a saddle point, **not** a
    /// minimum (a solve that ends there has status [`Status::SaddlePoint`]); `None`: not checked (the solve did not end at a
    /// KKT point, damped BFGS mode, or the factorization failed).
    pub positive_semidefinite: Option<bool>,
    /// Smallest eigenvalue of the reduced Hessian of the (unscaled) Lagrangian, when it was
    /// formed (only at a point that fails the inertia test, with at most
    /// `sqp::second_order::DENSE_LIMIT` free variables).
    pub min_curvature: Option<f64>,
    /// Steps taken along directions of negative curvature out of saddle points.
    pub negative_curvature_steps: usize,
}

/// The result of a solve.
#[derive(Debug, Clone)]
pub struct Solution {
    pub status: Status,
    pub x: Vec<f64>,
    /// Multipliers of the constraints `g` (length `m`), sign convention: the Lagrangian is
    /// `f + lambda' g + z' x`, so at a KKT point `grad f + J' lambda + z = 0`.
    pub constraint_multipliers: Vec<f64>,
    /// Multipliers of the variable bounds (length `n`), same convention.
    pub bound_multipliers: Vec<f64>,
    pub objective: f64,
    pub kkt: KktResiduals,
    pub iterations: usize,
    pub seconds: f64,
    pub log: Vec<Iteration>,
    /// The most violated constraints and bounds at `x`, largest first (empty when feasible).
    pub worst_violations: Vec<Violation>,
    /// Why the solve ended, in words (empty for `Optimal`).
    pub message: String,
    /// Number of QP subproblems solved by Clarabel.
    pub qp_solves: usize,
    /// Number of iterations that took an equality-constrained Newton step instead of a QP.
    pub newton_steps: usize,
    /// Number of iterations whose QP was solved by equality-constrained QPs on a working set
    /// (one sparse factorization each) instead of by Clarabel.
    pub eqp_steps: usize,
    pub timing: Timing,
    pub second_order: SecondOrder,
}
