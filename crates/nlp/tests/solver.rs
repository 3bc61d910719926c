//! Solver behaviour beyond reaching optima: infeasible problems, warm start, limits,
//! cancellation, the progress callback, invalid input and the violation report.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use motus_nlp::ad::{AutoDiff, Elements};
use motus_nlp::problems::{collocation::CartPole, hs};
use motus_nlp::{Settings, Start, Status, ViolationKind, sqp};
use num_dual::DualNum;

/// `x1^2 + x2^2 <= 1` and `x1 + x2 >= 3`: no feasible point. The l1 violation
/// `max(0, x1^2 + x2^2 - 1) + max(0, 3 - x1 - x2)` is smallest, `3 - sqrt 2`, at
/// `x1 = x2 = 1/sqrt 2` on the circle.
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

#[test]
fn infeasible_problem_ends_infeasible_at_minimal_violation() {
    let problem = AutoDiff::new(Disjoint);
    let start = Start {
        x: vec![0.5, -0.5],
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::Infeasible, "{}", sol.message);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (sol.x[0] - s).abs() < 1e-3 && (sol.x[1] - s).abs() < 1e-3,
        "x = {:?}",
        sol.x
    );
    let total: f64 = sol.worst_violations.iter().map(|v| v.amount).sum();
    assert!(
        (total - (3.0 - 2f64.sqrt())).abs() < 1e-6,
        "violations {:?}",
        sol.worst_violations
    );
    assert_eq!(sol.worst_violations[0].kind, ViolationKind::Constraint(1));
    assert!(!sol.message.is_empty());
}

/// Linear constraints that contradict each other: `x1 + x2 <= 1` and `x1 + x2 >= 2`.
struct Contradiction;

impl Elements for Contradiction {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[f64::NEG_INFINITY, 2.0]);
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
        c[0] = x[0] + x[1];
        c[1] = x[0] + x[1];
        x[0] * x[0] + x[1] * x[1]
    }
}

#[test]
fn inconsistent_linear_constraints_end_infeasible() {
    let problem = AutoDiff::new(Contradiction);
    let start = Start {
        x: vec![3.0, -1.0],
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::Infeasible, "{}", sol.message);
    let sum = sol.x[0] + sol.x[1];
    assert!((1.0 - 1e-6..=2.0 + 1e-6).contains(&sum), "x = {:?}", sol.x);
    let total: f64 = sol.worst_violations.iter().map(|v| v.amount).sum();
    assert!((total - 1.0).abs() < 1e-6);
}

#[test]
fn warm_start_from_a_solution_needs_no_iteration() {
    let p = hs::problem(71).unwrap();
    let start = Start {
        x: p.x0.clone(),
        ..Default::default()
    };
    let problem = AutoDiff::new(p);
    let settings = Settings::default();
    let cold = sqp::solve(&problem, &start, &settings, &mut |_| {});
    assert_eq!(cold.status, Status::Optimal);
    let warm_start = Start {
        x: cold.x.clone(),
        constraint_multipliers: Some(cold.constraint_multipliers.clone()),
        bound_multipliers: Some(cold.bound_multipliers.clone()),
    };
    let warm = sqp::solve(&problem, &warm_start, &settings, &mut |_| {});
    assert_eq!(warm.status, Status::Optimal);
    assert!(
        warm.iterations <= 1,
        "warm start took {} iterations",
        warm.iterations
    );
    assert!((warm.objective - cold.objective).abs() < 1e-9);
    // A perturbed warm start still converges quickly.
    let near = Start {
        x: cold.x.iter().map(|v| v * 1.01).collect(),
        ..warm_start
    };
    let again = sqp::solve(&problem, &near, &settings, &mut |_| {});
    assert_eq!(again.status, Status::Optimal);
    assert!(again.iterations < cold.iterations + 2);
}

#[test]
fn callback_sees_every_iteration_and_log_matches() {
    let p = hs::problem(100).unwrap();
    let start = Start {
        x: p.x0.clone(),
        ..Default::default()
    };
    let problem = AutoDiff::new(p);
    let mut seen = Vec::new();
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |it| {
        seen.push(*it)
    });
    assert_eq!(sol.status, Status::Optimal);
    assert_eq!(
        seen.len(),
        sol.iterations + 1,
        "one report per iterate, including the start"
    );
    assert_eq!(seen, sol.log);
    assert!(
        seen.windows(2).all(|w| w[1].iteration == w[0].iteration + 1
            && w[1].elapsed_seconds >= w[0].elapsed_seconds)
    );
    let last = seen.last().unwrap();
    assert!((last.objective - sol.objective).abs() < 1e-9 * sol.objective.abs());
    assert!(last.primal_infeasibility < 1e-8 && last.dual_infeasibility < 1e-8);
}

#[test]
fn iteration_limit_reports_the_most_violated_constraints() {
    let p = hs::problem(106).unwrap();
    let start = Start {
        x: p.x0.clone(),
        ..Default::default()
    };
    let problem = AutoDiff::new(p);
    let settings = Settings {
        max_iterations: 1,
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &settings, &mut |_| {});
    assert_eq!(sol.status, Status::IterationLimit);
    assert_eq!(sol.iterations, 1);
    assert!(!sol.worst_violations.is_empty());
    assert!(
        sol.worst_violations
            .windows(2)
            .all(|w| w[0].amount >= w[1].amount)
    );
}

#[test]
fn cancellation_flag_stops_the_solve() {
    let cp = CartPole::with_variables(1_000);
    let start = Start {
        x: cp.initial_guess(),
        ..Default::default()
    };
    let problem = AutoDiff::new(cp);
    let flag = Arc::new(AtomicBool::new(false));
    let settings = Settings {
        cancel: Some(flag.clone()),
        ..Default::default()
    };
    let mut calls = 0;
    let sol = sqp::solve(&problem, &start, &settings, &mut |_| {
        calls += 1;
        if calls == 2 {
            flag.store(true, Ordering::Relaxed);
        }
    });
    assert_eq!(sol.status, Status::Cancelled);
    assert_eq!(sol.iterations, 1);
}

#[test]
fn time_limit_stops_the_solve() {
    let cp = CartPole::with_variables(2_000);
    let start = Start {
        x: cp.initial_guess(),
        ..Default::default()
    };
    let problem = AutoDiff::new(cp);
    let settings = Settings {
        time_limit_seconds: Some(1e-6),
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &settings, &mut |_| {});
    assert_eq!(sol.status, Status::TimeLimit);
}

#[test]
fn invalid_input_names_the_field() {
    let p = hs::problem(35).unwrap();
    let problem = AutoDiff::new(p);
    let sol = sqp::solve(
        &problem,
        &Start {
            x: vec![0.5; 2],
            ..Default::default()
        },
        &Settings::default(),
        &mut |_| {},
    );
    assert_eq!(sol.status, Status::NumericalFailure);
    assert!(
        sol.message.contains("start.x") && sol.message.contains('3'),
        "{}",
        sol.message
    );
    let bad = Settings {
        tolerance: -1.0,
        ..Default::default()
    };
    let err = sqp::validate(
        &problem,
        &Start {
            x: vec![0.5; 3],
            ..Default::default()
        },
        &bad,
    )
    .unwrap_err();
    assert_eq!(err.field, "settings.tolerance");
    let nan = Start {
        x: vec![0.5, f64::NAN, 0.5],
        ..Default::default()
    };
    assert_eq!(
        sqp::validate(&problem, &nan, &Settings::default())
            .unwrap_err()
            .field,
        "start.x[1]"
    );
}
