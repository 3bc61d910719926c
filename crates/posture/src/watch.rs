//! A [`Problem`] wrapper that remembers the last point at which the SQP asked for derivatives,
//! so that a multistart can see where a start is heading and abandon it early when it is
//! converging onto an optimum another start already found (the derivatives are requested once
//! per accepted iterate, so the remembered point is the current iterate).

use motus_nlp::Problem;
use std::cell::RefCell;

pub(crate) struct Watched<'a, P: Problem> {
    pub(crate) inner: &'a P,
    /// The coordinates (first 21 variables) of the last derivative request.
    pub(crate) last_q: RefCell<[f64; 21]>,
}

impl<'a, P: Problem> Watched<'a, P> {
    pub(crate) fn new(inner: &'a P) -> Self {
        Watched {
            inner,
            last_q: RefCell::new([f64::NAN; 21]),
        }
    }
    fn record(&self, x: &[f64]) {
        self.last_q.borrow_mut().copy_from_slice(&x[..21]);
    }
}

impl<P: Problem> Problem for Watched<'_, P> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.inner.variable_bounds(l, u)
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.inner.constraint_bounds(l, u)
    }
    fn objective(&self, x: &[f64]) -> f64 {
        self.inner.objective(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        self.record(x);
        self.inner.gradient(x, g)
    }
    fn constraints(&self, x: &[f64], v: &mut [f64]) {
        self.inner.constraints(x, v)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        self.record(x);
        self.inner.jacobian_values(x, v)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
    fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
        self.record(x);
        self.inner.hessian_values(x, s, l, v)
    }
    fn objective_and_constraints(&self, x: &[f64], v: &mut [f64]) -> f64 {
        self.inner.objective_and_constraints(x, v)
    }
    fn gradient_and_jacobian(&self, x: &[f64], g: &mut [f64], j: &mut [f64]) {
        self.record(x);
        self.inner.gradient_and_jacobian(x, g, j)
    }
    fn convexified_hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) -> bool {
        self.record(x);
        self.inner.convexified_hessian_values(x, s, l, v)
    }
}
