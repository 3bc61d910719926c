//! A synthetic stand-in for the posture model's shape (about 120 variables, 100 constraints,
//! dense overlapping blocks), to measure per-iteration overhead at that size; not a model.
//!
//! Twelve elements each read 24 consecutive variables (overlapping by 14) and add to 8
//! constraint rows: `sum_j a_j sin(x_j) + 0.1 (sum_j x_j)^2 = b_r` (equalities for the first
//! three rows of each element, `<=` for the rest), objective `sum (x_j - c_j)^2 / 2` plus a
//! coupling term `0.05 sum x_j x_{j+1}`; bounds `-2 <= x <= 2`.

use crate::ad::Elements;
use num_dual::DualNum;

pub struct Blocks {
    pub elements: usize,
    pub width: usize,
    pub stride: usize,
    pub rows_per_element: usize,
}

impl Default for Blocks {
    fn default() -> Self {
        Blocks {
            elements: 12,
            width: 24,
            stride: 10,
            rows_per_element: 8,
        }
    }
}

impl Blocks {
    pub fn initial_guess(&self) -> Vec<f64> {
        (0..self.num_variables())
            .map(|j| 0.1 * ((j % 7) as f64 - 3.0))
            .collect()
    }
    fn coefficient(e: usize, r: usize, j: usize) -> f64 {
        // Deterministic, varied coefficients in [-1, 1].
        (((e * 31 + r * 17 + j * 7) % 23) as f64 / 11.0) - 1.0
    }
}

impl Elements for Blocks {
    fn num_variables(&self) -> usize {
        self.stride * (self.elements - 1) + self.width
    }
    fn num_constraints(&self) -> usize {
        self.elements * self.rows_per_element
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(-2.0);
        upper.fill(2.0);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for i in 0..self.num_constraints() {
            let r = i % self.rows_per_element;
            let b = 0.3 * ((i % 5) as f64 - 2.0);
            lower[i] = if r < 3 { b } else { f64::NEG_INFINITY };
            upper[i] = b;
        }
    }
    fn num_elements(&self) -> usize {
        self.elements
    }
    fn element_variables(&self, e: usize) -> Vec<usize> {
        (e * self.stride..e * self.stride + self.width).collect()
    }
    fn element_constraints(&self, e: usize) -> Vec<usize> {
        (e * self.rows_per_element..(e + 1) * self.rows_per_element).collect()
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        let sum: D = x.iter().copied().sum();
        for (r, cr) in c.iter_mut().enumerate() {
            let mut v = sum * sum * 0.1;
            for (j, &xj) in x.iter().enumerate() {
                v += xj.sin() * Self::coefficient(e, r, j);
            }
            *cr = v;
        }
        // Each variable's share of the separable objective is taken by the element that
        // reads it first, so overlaps do not double it.
        let own = if e + 1 == self.elements {
            self.width
        } else {
            self.stride
        };
        let mut f = D::from(0.0);
        for j in 0..own {
            let target = 0.5 * (((e * self.stride + j) % 9) as f64 / 4.0 - 1.0);
            f += (x[j] - target).powi(2) * 0.5;
        }
        for j in 0..self.width - 1 {
            f += x[j] * x[j + 1] * 0.05;
        }
        f
    }
}
