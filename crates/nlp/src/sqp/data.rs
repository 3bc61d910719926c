//! Problem data as the solver sees it: bounds classified once, automatic scaling applied, and
//! evaluation buffers for one iterate.
//!
//! Scaling follows the gradient-based rule of IPOPT (Wächter & Biegler 2006, sect. 3.8): the
//! objective and every constraint row are multiplied by `min(1, g_max / ||gradient at x0||_inf)`
//! with `g_max = 100`, so that no function is steeper than 100 at the start. The solver works on
//! the scaled problem throughout; multipliers are unscaled on the way out.

use crate::problem::Problem;

/// Bounds at or beyond this magnitude are treated as absent.
pub const INFINITE_BOUND: f64 = 1e20;
const MAX_GRADIENT: f64 = 100.0;

/// The scaled problem and its fixed structure.
pub struct ScaledProblem<'a, P: Problem + ?Sized> {
    pub problem: &'a P,
    pub n: usize,
    pub m: usize,
    pub x_lower: Vec<f64>,
    pub x_upper: Vec<f64>,
    /// Scaled constraint bounds.
    pub g_lower: Vec<f64>,
    pub g_upper: Vec<f64>,
    pub objective_scale: f64,
    pub constraint_scale: Vec<f64>,
    pub jac_rows: Vec<usize>,
    pub jac_cols: Vec<usize>,
    pub hess_rows: Vec<usize>,
    pub hess_cols: Vec<usize>,
    /// Function evaluations so far (objective/constraint passes), for the report.
    pub evaluations: std::cell::Cell<usize>,
    /// Seconds spent in function values, first derivatives and Hessians.
    pub function_seconds: std::cell::Cell<f64>,
    pub derivative_seconds: std::cell::Cell<f64>,
    pub hessian_seconds: std::cell::Cell<f64>,
}

/// Function values and first derivatives at one point (scaled).
#[derive(Clone)]
pub struct Point {
    pub x: Vec<f64>,
    pub f: f64,
    pub g: Vec<f64>,
    pub grad: Vec<f64>,
    pub jac: Vec<f64>,
    /// Whether `grad` and `jac` are current for `x`.
    pub has_derivatives: bool,
}

pub fn is_finite_bound(b: f64) -> bool {
    b.abs() < INFINITE_BOUND
}

impl<'a, P: Problem + ?Sized> ScaledProblem<'a, P> {
    pub fn new(problem: &'a P) -> Self {
        let n = problem.num_variables();
        let m = problem.num_constraints();
        let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
        problem.variable_bounds(&mut xl, &mut xu);
        let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
        problem.constraint_bounds(&mut gl, &mut gu);
        let (jac_rows, jac_cols) = problem.jacobian_structure().into_iter().unzip();
        let (hess_rows, hess_cols) = problem.hessian_structure().into_iter().unzip();
        ScaledProblem {
            problem,
            n,
            m,
            x_lower: xl,
            x_upper: xu,
            g_lower: gl,
            g_upper: gu,
            objective_scale: 1.0,
            constraint_scale: vec![1.0; m],
            jac_rows,
            jac_cols,
            hess_rows,
            hess_cols,
            evaluations: std::cell::Cell::new(0),
            function_seconds: std::cell::Cell::new(0.0),
            derivative_seconds: std::cell::Cell::new(0.0),
            hessian_seconds: std::cell::Cell::new(0.0),
        }
    }

    /// Chooses the scale factors from the (unscaled) derivatives at `x0` and scales the bounds.
    pub fn choose_scaling(&mut self, x0: &[f64]) {
        let mut grad = vec![0.0; self.n];
        let mut jac = vec![0.0; self.jac_rows.len()];
        self.problem.gradient_and_jacobian(x0, &mut grad, &mut jac);
        let gmax = grad.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        self.objective_scale = if gmax.is_finite() {
            (MAX_GRADIENT / gmax).min(1.0)
        } else {
            1.0
        };
        let mut row_max = vec![0.0f64; self.m];
        for (k, &r) in self.jac_rows.iter().enumerate() {
            row_max[r] = row_max[r].max(jac[k].abs());
        }
        for i in 0..self.m {
            let s = if row_max[i].is_finite() {
                (MAX_GRADIENT / row_max[i]).min(1.0)
            } else {
                1.0
            };
            self.constraint_scale[i] = s.max(1e-8);
            if is_finite_bound(self.g_lower[i]) {
                self.g_lower[i] *= self.constraint_scale[i];
            }
            if is_finite_bound(self.g_upper[i]) {
                self.g_upper[i] *= self.constraint_scale[i];
            }
        }
        self.objective_scale = self.objective_scale.max(1e-8);
    }

    pub fn new_point(&self, x: Vec<f64>) -> Point {
        Point {
            x,
            f: 0.0,
            g: vec![0.0; self.m],
            grad: vec![0.0; self.n],
            jac: vec![0.0; self.jac_rows.len()],
            has_derivatives: false,
        }
    }

    /// Evaluates scaled objective and constraints at `p.x`.
    pub fn eval_values(&self, p: &mut Point) {
        self.evaluations.set(self.evaluations.get() + 1);
        let t = std::time::Instant::now();
        p.f = self.problem.objective_and_constraints(&p.x, &mut p.g) * self.objective_scale;
        self.function_seconds
            .set(self.function_seconds.get() + t.elapsed().as_secs_f64());
        for (gi, s) in p.g.iter_mut().zip(&self.constraint_scale) {
            *gi *= s;
        }
        p.has_derivatives = false;
    }

    /// Evaluates scaled gradient and Jacobian at `p.x`.
    pub fn eval_derivatives(&self, p: &mut Point) {
        let t = std::time::Instant::now();
        self.problem
            .gradient_and_jacobian(&p.x, &mut p.grad, &mut p.jac);
        self.derivative_seconds
            .set(self.derivative_seconds.get() + t.elapsed().as_secs_f64());
        for v in p.grad.iter_mut() {
            *v *= self.objective_scale;
        }
        for (k, v) in p.jac.iter_mut().enumerate() {
            *v *= self.constraint_scale[self.jac_rows[k]];
        }
        p.has_derivatives = true;
    }

    /// Scaled constraint violation of `g` (scaled values): per-row amount outside the bounds.
    pub fn row_violation(&self, i: usize, gi: f64) -> f64 {
        let mut v = 0.0;
        if is_finite_bound(self.g_lower[i]) && gi < self.g_lower[i] {
            v = self.g_lower[i] - gi;
        }
        if is_finite_bound(self.g_upper[i]) && gi > self.g_upper[i] {
            v = gi - self.g_upper[i];
        }
        v
    }

    /// The l1 norm of the scaled constraint violation.
    pub fn violation_l1(&self, g: &[f64]) -> f64 {
        (0..self.m).map(|i| self.row_violation(i, g[i])).sum()
    }

    /// The max norm of the scaled constraint violation.
    pub fn violation_inf(&self, g: &[f64]) -> f64 {
        (0..self.m).fold(0.0, |a, i| a.max(self.row_violation(i, g[i])))
    }

    /// `J' v` for the scaled Jacobian values `jac`, added into `out`.
    pub fn jac_t_mul_add(&self, jac: &[f64], v: &[f64], out: &mut [f64]) {
        for k in 0..jac.len() {
            out[self.jac_cols[k]] += jac[k] * v[self.jac_rows[k]];
        }
    }

    /// `J d` for the scaled Jacobian values `jac`.
    pub fn jac_mul(&self, jac: &[f64], d: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for k in 0..jac.len() {
            out[self.jac_rows[k]] += jac[k] * d[self.jac_cols[k]];
        }
    }

    /// Lagrangian Hessian of the scaled problem at scaled multipliers `lambda`.
    pub fn hessian(&self, x: &[f64], lambda: &[f64], convexify: bool, values: &mut [f64]) -> bool {
        let t = std::time::Instant::now();
        let sl: Vec<f64> = lambda
            .iter()
            .zip(&self.constraint_scale)
            .map(|(l, s)| l * s)
            .collect();
        let convexified = convexify
            && self
                .problem
                .convexified_hessian_values(x, self.objective_scale, &sl, values);
        if !convexified {
            self.problem
                .hessian_values(x, self.objective_scale, &sl, values);
        }
        self.hessian_seconds
            .set(self.hessian_seconds.get() + t.elapsed().as_secs_f64());
        convexified
    }

    /// Unscaled constraint multipliers from scaled ones.
    pub fn unscale_lambda(&self, lambda: &[f64]) -> Vec<f64> {
        lambda
            .iter()
            .zip(&self.constraint_scale)
            .map(|(l, s)| l * s / self.objective_scale)
            .collect()
    }

    /// Scaled constraint multipliers from unscaled ones (warm start).
    pub fn scale_lambda(&self, lambda: &[f64]) -> Vec<f64> {
        lambda
            .iter()
            .zip(&self.constraint_scale)
            .map(|(l, s)| l * self.objective_scale / s)
            .collect()
    }
}
