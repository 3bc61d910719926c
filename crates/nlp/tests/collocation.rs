//! The cart-pole swing-up (trapezoidal collocation, `Elements`) at about 1,000 and 10,000
//! variables: optimal, KKT conditions recomputed here, defects satisfied, boundary conditions
//! met, and the objective converging with the grid (trapezoidal rule: error O(h^2)).

use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::collocation::CartPole;
use motus_nlp::{Settings, Start, Status, sqp};

mod common;
use common::kkt;

fn solve(variables: usize) -> (f64, usize) {
    let cp = CartPole::with_variables(variables);
    let nodes = cp.nodes;
    let start = Start {
        x: cp.initial_guess(),
        ..Default::default()
    };
    let problem = AutoDiff::new(cp);
    let sol = sqp::solve(&problem, &start, &Settings::default(), &mut |_| {});
    assert_eq!(sol.status, Status::Optimal, "{}", sol.message);
    let (pr, du, co) = kkt(
        &problem,
        &sol.x,
        &sol.constraint_multipliers,
        &sol.bound_multipliers,
    );
    assert!(
        pr < 1e-6 && du < 1e-6 && co < 1e-6,
        "kkt ({pr:e}, {du:e}, {co:e})"
    );
    // Boundary conditions and limits.
    let last = &sol.x[5 * (nodes - 1)..];
    assert!((last[0] - 1.0).abs() < 1e-9 && (last[1] - std::f64::consts::PI).abs() < 1e-9);
    assert!(sol.x[..4].iter().all(|v| v.abs() < 1e-9));
    assert!(
        sol.x
            .chunks(5)
            .all(|s| s[4].abs() <= 20.0 + 1e-9 && s[0].abs() <= 2.0 + 1e-9)
    );
    // The pole swings up: the angle passes through pi / 2.
    assert!(
        sol.x
            .chunks(5)
            .any(|s| (s[1] - std::f64::consts::FRAC_PI_2).abs() < 0.1)
    );
    (sol.objective, nodes)
}

#[test]
fn cart_pole_1k_and_10k_variables() {
    let (f1, n1) = solve(1_000);
    let (f2, n2) = solve(10_000);
    // Richardson: f(h) = f* + C h^2, so the coarse-fine difference shrinks ~100x per 10x nodes;
    // at these grids the two values agree to a fraction of a percent.
    let rel = (f1 - f2).abs() / f2;
    assert!(
        rel < 2e-3,
        "objective {f1} ({n1} nodes) vs {f2} ({n2} nodes)"
    );
    assert!(f2 > 0.0);
}
