//! The second-order check at the final point (`sqp::second_order`): saddle points reached from
//! symmetric starts are detected (known smallest reduced-Hessian eigenvalue) and, with
//! negative-curvature steps on, left for the true minimum.

use motus_nlp::ad::{AutoDiff, Elements};
use motus_nlp::problems::collocation::CartPole;
use motus_nlp::{Settings, Start, Status, sqp};
use num_dual::DualNum;

/// `minimize x^2 - y^2 + y^4` on `[-2, 2]^2` (plus `extra` terms `w_k^2`). From `y = 0` every
/// iterate keeps `y = 0` (the gradient in `y` vanishes there, by symmetry), and the SQP stops
/// at the saddle point `(0, 0)`: Hessian `diag(2, -2)`. The minima are `(0, +-1/sqrt 2)`,
/// `f = -1/4`.
struct BoundSaddle {
    extra: usize,
}

impl Elements for BoundSaddle {
    fn num_variables(&self) -> usize {
        2 + self.extra
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(-2.0);
        upper.fill(2.0);
    }
    fn constraint_bounds(&self, _lower: &mut [f64], _upper: &mut [f64]) {}
    fn num_elements(&self) -> usize {
        1 + self.extra
    }
    fn element_variables(&self, e: usize) -> Vec<usize> {
        if e == 0 { vec![0, 1] } else { vec![1 + e] }
    }
    fn element_constraints(&self, _e: usize) -> Vec<usize> {
        vec![]
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        x: &[D],
        _c: &mut [D],
    ) -> D {
        if e == 0 {
            x[0] * x[0] - x[1] * x[1] + x[1].powi(4)
        } else {
            (x[0] - 1.0).powi(2)
        }
    }
}

/// `minimize a^2 - y^2 + y^4 + b^2` subject to `a + b + y^2 = 1`. From `y = 0` the SQP stops
/// at `a = b = 1/2, y = 0` (`lambda = -1`): the null space of the active row `(1, 0, 1)` is
/// spanned by `(0, 1, 0)` and `(1, 0, -1)/sqrt 2`, where the Lagrangian Hessian
/// `diag(2, -2 + 2 lambda, 2)` has curvatures -4 and 2. With `t = y^2`, `a = b = (1 - t)/2`,
/// the objective `(1 - t)^2/2 - t + t^2` is least at `t = 2/3`: `f = -1/6`, `a = b = 1/6`.
struct ConstrainedSaddle;

impl Elements for ConstrainedSaddle {
    fn num_variables(&self) -> usize {
        3
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(-5.0);
        upper.fill(5.0);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower[0] = 1.0;
        upper[0] = 1.0;
    }
    fn num_elements(&self) -> usize {
        1
    }
    fn element_variables(&self, _e: usize) -> Vec<usize> {
        vec![0, 1, 2]
    }
    fn element_constraints(&self, _e: usize) -> Vec<usize> {
        vec![0]
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        c[0] = x[0] + x[2] + x[1] * x[1];
        x[0] * x[0] - x[1] * x[1] + x[1].powi(4) + x[2] * x[2]
    }
}

fn no_steps() -> Settings {
    Settings {
        negative_curvature_steps: false,
        ..Default::default()
    }
}

#[test]
fn bound_saddle_is_detected_with_its_curvature() {
    let problem = AutoDiff::new(BoundSaddle { extra: 0 });
    let start = Start {
        x: vec![1.0, 0.0],
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &no_steps(), &mut |_| {});
    assert_eq!(sol.status, Status::SaddlePoint, "{}", sol.message);
    assert!(!sol.status.is_success());
    assert!(sol.x[0].abs() < 1e-8 && sol.x[1] == 0.0, "x = {:?}", sol.x);
    assert_eq!(sol.second_order.positive_semidefinite, Some(false));
    let c = sol.second_order.min_curvature.expect("formed densely");
    assert!((c + 2.0).abs() < 1e-8, "min curvature {c}");
    assert!(sol.message.contains("saddle"), "{}", sol.message);
    assert_eq!(sol.second_order.negative_curvature_steps, 0);
}

#[test]
fn bound_saddle_is_left_for_the_minimum() {
    let problem = AutoDiff::new(BoundSaddle { extra: 0 });
    let start = Start {
        x: vec![1.0, 0.0],
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::Optimal, "{}", sol.message);
    assert!(sol.second_order.negative_curvature_steps >= 1);
    assert_eq!(sol.second_order.positive_semidefinite, Some(true));
    assert!((sol.objective + 0.25).abs() < 1e-9, "f = {}", sol.objective);
    assert!(
        (sol.x[1].abs() - 0.5f64.sqrt()).abs() < 1e-6,
        "x = {:?}",
        sol.x
    );
    assert!(sol.message.is_empty(), "{}", sol.message);
}

#[test]
fn constrained_saddle_is_detected_and_left() {
    let problem = AutoDiff::new(ConstrainedSaddle);
    let start = Start {
        x: vec![1.0, 0.0, 0.0],
        ..Default::default()
    };
    let flagged = sqp::solve(&problem, &start, &no_steps(), &mut |_| {});
    assert_eq!(flagged.status, Status::SaddlePoint, "{}", flagged.message);
    assert!(
        (flagged.objective - 0.5).abs() < 1e-8,
        "f = {}",
        flagged.objective
    );
    assert_eq!(flagged.second_order.positive_semidefinite, Some(false));
    let c = flagged.second_order.min_curvature.expect("formed densely");
    assert!((c + 4.0).abs() < 1e-6, "min curvature {c}");

    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::Optimal, "{}", sol.message);
    assert_eq!(sol.second_order.positive_semidefinite, Some(true));
    assert!(
        (sol.objective + 1.0 / 6.0).abs() < 1e-9,
        "f = {}",
        sol.objective
    );
    let (a, y, b) = (sol.x[0], sol.x[1], sol.x[2]);
    assert!((y * y - 2.0 / 3.0).abs() < 1e-7, "x = {:?}", sol.x);
    assert!((a - 1.0 / 6.0).abs() < 1e-7 && (b - 1.0 / 6.0).abs() < 1e-7);
    assert!((a + b + y * y - 1.0).abs() < 1e-9);
}

/// Above `DENSE_LIMIT` free variables only the sparse inertia test runs: the saddle is
/// reported as such (status `SaddlePoint`, not a success), no curvature is claimed and no step
/// is taken.
#[test]
fn large_saddle_is_flagged_by_inertia_alone() {
    let extra = sqp::second_order::DENSE_LIMIT;
    let problem = AutoDiff::new(BoundSaddle { extra });
    let mut x = vec![0.0; 2 + extra];
    x[0] = 1.0;
    let start = Start {
        x,
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::SaddlePoint, "{}", sol.message);
    assert_eq!(sol.x[1], 0.0);
    assert_eq!(sol.second_order.positive_semidefinite, Some(false));
    assert_eq!(sol.second_order.min_curvature, None);
    assert!(sol.message.contains("saddle"), "{}", sol.message);
}

/// A true minimum of a large sparse NLP passes the inertia test.
#[test]
fn cart_pole_minimum_passes_the_check() {
    let cp = CartPole::with_variables(1_000);
    let start = Start {
        x: cp.initial_guess(),
        ..Default::default()
    };
    let problem = AutoDiff::new(cp);
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::Optimal, "{}", sol.message);
    assert_eq!(sol.second_order.positive_semidefinite, Some(true));
    assert_eq!(sol.second_order.negative_curvature_steps, 0);
}
