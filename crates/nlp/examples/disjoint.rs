//! Debug run of an infeasible problem (the one in tests/solver.rs).
use motus_nlp::ad::{AutoDiff, Elements};
use motus_nlp::{Settings, Start, sqp};
use num_dual::DualNum;
struct Disjoint;
impl Elements for Disjoint {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(-10.0);
        upper.fill(10.0);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[f64::NEG_INFINITY, 3.0]);
        upper.copy_from_slice(&[1.0, f64::INFINITY]);
    }
    fn num_elements(&self) -> usize {
        1
    }
    fn element_variables(&self, _e: usize) -> Vec<usize> {
        vec![0, 1]
    }
    fn element_constraints(&self, _e: usize) -> Vec<usize> {
        vec![0, 1]
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        c[0] = x[0] * x[0] + x[1] * x[1];
        c[1] = x[0] + x[1];
        (x[0] - 0.2).powi(2) + x[1] * x[1]
    }
}
fn main() {
    let problem = AutoDiff::new(Disjoint);
    let start = Start {
        x: vec![0.5, -0.5],
        ..Default::default()
    };
    let sol = sqp::solve(
        &problem,
        &start,
        &Settings {
            verbose: true,
            ..Default::default()
        },
        &mut |_| {},
    );
    println!(
        "{:?} {:?} {} {:?}",
        sol.status, sol.x, sol.message, sol.worst_violations
    );
}
