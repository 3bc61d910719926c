//! The general nonlinear program the SQP solver works on.
//!
//! ```text
//!   minimize    f(x)
//!   subject to  g_l <= g(x) <= g_u      (g_l[i] == g_u[i] makes row i an equality)
//!               x_l <=  x   <= x_u      (infinite bounds are allowed)
//! ```
//!
//! This is the form of eq. (2.20) of the thesis with equalities and inequalities merged into one
//! two-sided constraint vector, the same convention as IPOPT and SNOPT. Derivatives are given as a
//! fixed sparsity structure plus values, so the solver can build the structure of every QP once.
//!
//! This trait is the contract between the solver and every model (posture, movement). Models
//! rarely implement it by hand: [`crate::ad::Elements`] derives it by automatic differentiation.

/// A smooth nonlinear program with sparse first and second derivatives.
pub trait Problem {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;
    /// Number of constraint rows `m`.
    fn num_constraints(&self) -> usize;
    /// Writes the variable bounds (length `n` each; `f64::INFINITY` for none).
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Writes the constraint bounds (length `m` each; equal bounds make an equality).
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// The objective `f(x)`.
    fn objective(&self, x: &[f64]) -> f64;
    /// The gradient of `f` (dense, length `n`).
    fn gradient(&self, x: &[f64], gradient: &mut [f64]);
    /// The constraint values `g(x)` (length `m`).
    fn constraints(&self, x: &[f64], values: &mut [f64]);
    /// The sparsity of the constraint Jacobian as `(row, column)` pairs; fixed for the problem.
    /// A pair may appear more than once: its values are then summed.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// The Jacobian values in the order of [`Problem::jacobian_structure`].
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]);
    /// The sparsity of the lower triangle (`row >= column`) of the Hessian of the Lagrangian
    /// `sigma * f(x) + sum_i lambda_i g_i(x)`; fixed for the problem; duplicates are summed.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;
    /// The Hessian values in the order of [`Problem::hessian_structure`].
    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]);

    /// Objective and constraints at the same point; override when one pass computes both.
    fn objective_and_constraints(&self, x: &[f64], values: &mut [f64]) -> f64 {
        self.constraints(x, values);
        self.objective(x)
    }

    /// Gradient and Jacobian values at the same point; override when one pass computes both.
    fn gradient_and_jacobian(&self, x: &[f64], gradient: &mut [f64], jacobian: &mut [f64]) {
        self.gradient(x, gradient);
        self.jacobian_values(x, jacobian);
    }

    /// A positive semidefinite modification of the Lagrangian Hessian, in the structure of
    /// [`Problem::hessian_structure`], if the problem knows a better one than the solver's
    /// generic diagonal shift (e.g. [`crate::ad::AutoDiff`] projects each element's block).
    /// Returns `false` (the default) when not provided; `values` is then ignored.
    fn convexified_hessian_values(
        &self,
        _x: &[f64],
        _sigma: f64,
        _lambda: &[f64],
        _values: &mut [f64],
    ) -> bool {
        false
    }
}
