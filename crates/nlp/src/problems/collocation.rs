//! Cart-pole swing-up by trapezoidal direct collocation (M. Kelly, "An Introduction to
//! Trajectory Optimization: How to Do Your Own Direct Collocation", SIAM Review 59(4), 2017,
//! sect. 6 and appendix E): a large, sparse, banded NLP written as [`Elements`].
//!
//! State `(q, theta, dq, dtheta)` (cart position, pole angle from hanging down, rates), control
//! `u` (horizontal force on the cart); per grid point the variables are `[q, theta, dq, dtheta,
//! u]`. Minimize `int u^2 dt` (trapezoidal rule) subject to the trapezoidal defects
//! `x_{k+1} - x_k - h/2 (f(x_k, u_k) + f(x_{k+1}, u_{k+1})) = 0`, rest at the start, the pole
//! upright (`theta = pi`) at rest at `q = d` at time `T`, `|u| <= u_max`, `|q| <= q_max`.
//!
//! Each element is one *grid point*, not one interval: node `k` reads its five variables,
//! evaluates the dynamics `f(x_k, u_k)` once and adds its terms to the two defects it enters,
//! `+x_k - h/2 f_k` to interval `k - 1`'s and `-x_k - h/2 f_k` to interval `k`'s, and its
//! trapezoidal weight of the objective, `w_k h/2 u_k^2` (`w_k = 1` at the ends, 2 inside). The
//! sum over nodes is the interval form's NLP term by term (the test
//! `node_and_interval_forms_of_the_cart_pole_are_the_same_nlp` in `tests/ad.rs` compares values,
//! Jacobian and Hessian with a literal interval implementation).
//!
//! Why per node: the Lagrangian is a sum of per-node functions, so the interval element's
//! Hessian pass (six seeded variables, `Dual2` carrying a 6x6 matrix through both nodes'
//! dynamics) computed a block whose cross-node half is zero; the node element seeds three
//! (`theta`, `dtheta`, `u`), evaluates each node's dynamics once instead of twice, and its
//! Hessian structure has no cross-node entries (6 per node instead of ~15). The AD Hessian at
//! 100k variables went from 95 to 16 ms CPU per evaluation (CasADi's: 44-47 ms; issue 12
//! note, `cargo bench -p motus-nlp -- --hessian`).

use crate::ad::{Dependence, Elements};
use num_dual::DualNum;

/// Cart-pole swing-up with `nodes` grid points (`5 * nodes` variables).
#[derive(Debug, Clone)]
pub struct CartPole {
    pub nodes: usize,
    /// Cart mass, pole mass (kg), pole length (m), gravity (m/s^2).
    pub cart_mass: f64,
    pub pole_mass: f64,
    pub length: f64,
    pub gravity: f64,
    /// Duration (s), final cart position (m), force limit (N), track limit (m).
    pub duration: f64,
    pub distance: f64,
    pub max_force: f64,
    pub max_position: f64,
}

const VARS_PER_NODE: usize = 5;

impl CartPole {
    /// Kelly's parameters: `m1 = 1`, `m2 = 0.3`, `l = 0.5`, `T = 2`, `d = 1`, `u_max = 20`,
    /// `q_max = 2`.
    pub fn new(nodes: usize) -> Self {
        assert!(nodes >= 2, "at least two grid points");
        CartPole {
            nodes,
            cart_mass: 1.0,
            pole_mass: 0.3,
            length: 0.5,
            gravity: 9.81,
            duration: 2.0,
            distance: 1.0,
            max_force: 20.0,
            max_position: 2.0,
        }
    }

    /// The grid with about `variables` variables.
    pub fn with_variables(variables: usize) -> Self {
        CartPole::new((variables / VARS_PER_NODE).max(2))
    }

    fn step(&self) -> f64 {
        self.duration / (self.nodes - 1) as f64
    }

    /// The standard initial guess: states interpolated linearly between the boundary states,
    /// zero force.
    pub fn initial_guess(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.nodes * VARS_PER_NODE];
        for k in 0..self.nodes {
            let s = k as f64 / (self.nodes - 1) as f64;
            x[k * VARS_PER_NODE] = s * self.distance;
            x[k * VARS_PER_NODE + 1] = s * std::f64::consts::PI;
        }
        x
    }

    /// State derivative `f(x, u)` (Kelly 2017, eqs. E.1-E.2).
    pub fn dynamics<D: DualNum<Primitive = f64> + Copy>(&self, s: &[D]) -> [D; 4] {
        let (theta, dq, dtheta, u) = (s[1], s[2], s[3], s[4]);
        let (m1, m2, l, g) = (self.cart_mass, self.pole_mass, self.length, self.gravity);
        let (sin, cos) = (theta.sin(), theta.cos());
        let denom = -cos * cos * m2 + (m1 + m2);
        let ddq = (sin * dtheta * dtheta * (l * m2) + u + sin * cos * (m2 * g)) / denom;
        let ddtheta = -(sin * cos * dtheta * dtheta * (l * m2) + u * cos + sin * ((m1 + m2) * g))
            / (denom * l);
        [dq, dtheta, ddq, ddtheta]
    }
}

impl Elements for CartPole {
    fn num_variables(&self) -> usize {
        self.nodes * VARS_PER_NODE
    }
    fn num_constraints(&self) -> usize {
        4 * (self.nodes - 1)
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for k in 0..self.nodes {
            let v = k * VARS_PER_NODE;
            lower[v] = -self.max_position;
            upper[v] = self.max_position;
            for j in 1..4 {
                lower[v + j] = f64::NEG_INFINITY;
                upper[v + j] = f64::INFINITY;
            }
            lower[v + 4] = -self.max_force;
            upper[v + 4] = self.max_force;
        }
        let last = (self.nodes - 1) * VARS_PER_NODE;
        let target = [self.distance, std::f64::consts::PI, 0.0, 0.0];
        for j in 0..4 {
            lower[j] = 0.0;
            upper[j] = 0.0;
            lower[last + j] = target[j];
            upper[last + j] = target[j];
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    /// One element per grid point (see the module docs).
    fn num_elements(&self) -> usize {
        self.nodes
    }
    fn element_variables(&self, k: usize) -> Vec<usize> {
        (k * VARS_PER_NODE..(k + 1) * VARS_PER_NODE).collect()
    }
    /// The defect rows of interval `k - 1` (node `k` is its right end), then those of interval
    /// `k` (its left end); the first and the last node enter one interval only.
    fn element_constraints(&self, k: usize) -> Vec<usize> {
        let first = 4 * k.saturating_sub(1);
        let last = 4 * k.min(self.nodes - 2) + 4;
        (first..last).collect()
    }
    /// `[q, theta, dq, dtheta, u]`: the cart position and velocity enter the defects with
    /// constant coefficients only (`Additive`), so the Hessian pass is seeded on the other
    /// three (`u` is `Nonlinear` because of `u^2` in the objective).
    fn element_dependence(&self, _k: usize) -> Vec<Dependence> {
        use Dependence::{Additive, Nonlinear};
        vec![Additive, Nonlinear, Additive, Nonlinear, Nonlinear]
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        k: usize,
        x: &[D],
        constraints: &mut [D],
    ) -> D {
        let half_h = 0.5 * self.step();
        let f = self.dynamics(x);
        let mut rows = constraints.chunks_exact_mut(4);
        if k > 0 {
            // Right end of interval k - 1: `+x_k - h/2 f_k`.
            let c = rows.next().expect("rows of interval k - 1");
            for r in 0..4 {
                c[r] = x[r] - f[r] * half_h;
            }
        }
        if k + 1 < self.nodes {
            // Left end of interval k: `-x_k - h/2 f_k`.
            let c = rows.next().expect("rows of interval k");
            for r in 0..4 {
                c[r] = -x[r] - f[r] * half_h;
            }
        }
        let weight = if k == 0 || k + 1 == self.nodes {
            1.0
        } else {
            2.0
        };
        x[4] * x[4] * (half_h * weight)
    }
}
