//! Helpers shared by the integration tests: an independent KKT check from the problem's own
//! derivatives and the solver's returned multipliers.
#![allow(dead_code)]

use motus_nlp::Problem;

/// Unscaled KKT residuals `(primal, dual, complementarity)` at `x` with multipliers `lambda`
/// (constraints) and `z` (bounds), in the sign convention `grad f + J' lambda + z = 0`
/// (positive multipliers belong to upper bounds). The dual and complementarity residuals are
/// relative to `max(1, ||grad f||_inf)`; the primal residual is absolute.
pub fn kkt(problem: &impl Problem, x: &[f64], lambda: &[f64], z: &[f64]) -> (f64, f64, f64) {
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let (mut xl, mut xu, mut gl, mut gu) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    problem.variable_bounds(&mut xl, &mut xu);
    problem.constraint_bounds(&mut gl, &mut gu);
    let mut g = vec![0.0; m];
    problem.constraints(x, &mut g);
    let mut grad = vec![0.0; n];
    problem.gradient(x, &mut grad);
    let structure = problem.jacobian_structure();
    let mut jac = vec![0.0; structure.len()];
    problem.jacobian_values(x, &mut jac);
    let mut r = grad.clone();
    for (k, &(i, j)) in structure.iter().enumerate() {
        r[j] += jac[k] * lambda[i];
    }
    let gnorm = grad.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let dual = (0..n).map(|j| (r[j] + z[j]).abs()).fold(0.0, f64::max) / gnorm;
    let viol = |v: f64, lo: f64, hi: f64| (lo - v).max(v - hi).max(0.0);
    let primal = (0..m)
        .map(|i| viol(g[i], gl[i], gu[i]))
        .chain((0..n).map(|j| viol(x[j], xl[j], xu[j])))
        .fold(0.0, f64::max);
    let comp_one = |v: f64, lo: f64, hi: f64, mu: f64| -> f64 {
        if lo == hi {
            0.0
        } else if mu > 0.0 {
            if hi.is_finite() {
                mu * (hi - v).abs()
            } else {
                mu
            }
        } else if mu < 0.0 {
            if lo.is_finite() {
                -mu * (v - lo).abs()
            } else {
                -mu
            }
        } else {
            0.0
        }
    };
    let comp = (0..m)
        .map(|i| comp_one(g[i], gl[i], gu[i], lambda[i]))
        .chain((0..n).map(|j| comp_one(x[j], xl[j], xu[j], z[j])))
        .fold(0.0, f64::max)
        / gnorm;
    (primal, dual, comp)
}

/// A small deterministic pseudo-random generator (xorshift64*), so tests need no dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }
    /// Uniform in `[0, 1)`.
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[a, b)`.
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}
