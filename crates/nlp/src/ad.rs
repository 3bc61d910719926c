//! Derivatives by forward-mode automatic differentiation (num-dual) of functions written once,
//! generic over the scalar type.
//!
//! A problem is described as a sum of small *elements*: each reads a few variables and adds to the
//! objective and to a few constraint rows. Jacobian and Hessian are then assembled element by
//! element, so a collocation problem with 100 000 variables never does dense `n x n` work, and a
//! small dense problem is simply one element that reads every variable.

use num_dual::DualNum;

/// A nonlinear program written as a sum of small elements, generic over the scalar.
///
/// The constraint `g_i(x)` is the sum of the contributions of every element that lists row `i`;
/// the objective is the sum of all elements' objective contributions.
pub trait Elements {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;
    /// Number of constraint rows `m`.
    fn num_constraints(&self) -> usize;
    /// Writes the variable bounds (length `n` each).
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Writes the constraint bounds (length `m` each).
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Number of elements.
    fn num_elements(&self) -> usize;
    /// The global indices of the variables element `e` reads, in the order `eval_element` gets
    /// them. Fixed for the problem.
    fn element_variables(&self, e: usize) -> Vec<usize>;
    /// The global constraint rows element `e` adds to, in the order of `eval_element`'s
    /// `constraints` slice. Fixed for the problem; may be empty.
    fn element_constraints(&self, e: usize) -> Vec<usize>;
    /// Evaluates element `e` at its local variables `x`: adds to `constraints` (zeroed by the
    /// caller) and returns its contribution to the objective.
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(&self, e: usize, x: &[D], constraints: &mut [D]) -> D;
}
