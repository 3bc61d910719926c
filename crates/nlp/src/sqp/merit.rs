//! Globalization: the exact l1 merit function, its penalty update, and a backtracking
//! Armijo line search (Nocedal & Wright 2006, sect. 15.4 and Algorithm 18.3).
//!
//! `phi(x) = f(x) + nu * ||viol(g(x))||_1` on the scaled problem. For a QP step `d` with
//! linearized violation `theta_lin` the directional derivative is bounded by
//! `D = c'd - nu (theta - theta_lin)` (N&W Theorem 18.2), which is negative whenever
//! `nu > ||lambda_qp||_inf` and `d != 0`.

/// Sufficient-decrease constant of the Armijo test.
pub const ARMIJO: f64 = 1e-4;

/// The l1 merit function value.
pub fn merit(f: f64, violation_l1: f64, nu: f64) -> f64 {
    f + nu * violation_l1
}

/// Penalty update: `nu >= ||lambda||_inf + margin`, never decreasing (so the merit function
/// stays the same between iterations unless the multipliers demand more).
pub fn update_penalty(nu: f64, lambda_inf: f64) -> f64 {
    let needed = 1.1 * lambda_inf + 1e-6;
    if needed > nu {
        needed.max(2.0 * nu)
    } else {
        nu
    }
}

/// The directional-derivative estimate `D` used by the Armijo test.
pub fn directional_derivative(grad_d: f64, nu: f64, theta: f64, theta_lin: f64) -> f64 {
    grad_d - nu * (theta - theta_lin)
}
