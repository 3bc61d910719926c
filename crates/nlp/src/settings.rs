//! Solver settings, with defaults that suit the Motus models.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// How the Hessian of the Lagrangian is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HessianMode {
    /// The problem's exact Hessian, made positive definite where it is not.
    Exact,
    /// Damped BFGS (Powell) from gradient differences; the problem's Hessian is not called.
    DampedBfgs,
}

/// How the line search decides whether a trial point is better than the current one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Globalization {
    /// Filter line search with second-order corrections (Fletcher & Leyffer 2002; Wächter &
    /// Biegler 2006), see `sqp::filter`: no penalty weight; converges on the collocation NLPs
    /// where the l1 merit crawled (the chain swing-up).
    Filter,
    /// Backtracking Armijo search on the exact l1 merit `f + nu ||viol||_1` with a
    /// non-decreasing penalty (Nocedal & Wright 2006, Algorithm 18.3), see `sqp::merit`.
    L1Merit,
}

/// Settings of the SQP solver.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Tolerance on the scaled primal, dual and complementarity residuals for `Optimal`.
    pub tolerance: f64,
    /// Looser tolerance for `Acceptable`.
    pub acceptable_tolerance: f64,
    pub max_iterations: usize,
    /// Wall-clock limit in seconds (`None`: no limit).
    pub time_limit_seconds: Option<f64>,
    pub hessian: HessianMode,
    /// Scale objective and constraints automatically from gradients at the start point.
    pub automatic_scaling: bool,
    /// Checked every iteration; when set the solve ends with `Status::Cancelled`.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Print the iteration log to stderr.
    pub verbose: bool,
    /// Replace the QP by an equality-constrained Newton step (one sparse LDL' solve with the
    /// exact Hessian) once two consecutive QPs agree on the active set.
    pub newton_steps: bool,
    /// At a KKT point whose reduced Hessian has a negative eigenvalue (a saddle point, see
    /// `sqp::second_order`), step along the direction of negative curvature and continue
    /// (at most 5 times). Off: the check still runs and is reported in
    /// `Solution::second_order`, but the solve ends at the saddle point.
    pub negative_curvature_steps: bool,
    /// Step acceptance of the line search.
    pub globalization: Globalization,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tolerance: 1e-8,
            acceptable_tolerance: 1e-6,
            max_iterations: 500,
            time_limit_seconds: None,
            hessian: HessianMode::Exact,
            automatic_scaling: true,
            cancel: None,
            verbose: false,
            newton_steps: true,
            negative_curvature_steps: true,
            globalization: Globalization::Filter,
        }
    }
}

/// A starting point: variables and, for a warm start, multipliers from an earlier solve.
#[derive(Debug, Clone, Default)]
pub struct Start {
    pub x: Vec<f64>,
    pub constraint_multipliers: Option<Vec<f64>>,
    pub bound_multipliers: Option<Vec<f64>>,
}
