//! Hock-Schittkowski problems from their standard starting points: the solver must reach the
//! published optimum, and the KKT conditions, recomputed here from the returned multipliers
//! independently of the solver's own residuals, must hold.

use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::hs;
use motus_nlp::{HessianMode, Problem, Settings, Start, Status, sqp};

/// Unscaled KKT residuals from the problem's own derivatives: `(primal, dual, complementarity)`,
/// the dual residual relative to `max(1, ||grad f||_inf)`.
fn kkt(problem: &impl Problem, x: &[f64], lambda: &[f64], z: &[f64]) -> (f64, f64, f64) {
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
    // Complementarity with sign: a positive multiplier belongs to the upper bound.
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

fn check(number: u32, mode: HessianMode) -> Result<String, String> {
    let p = hs::problem(number).unwrap();
    let optimum = p.optimum;
    let start = Start {
        x: p.x0.clone(),
        ..Default::default()
    };
    let problem = AutoDiff::new(p);
    let settings = Settings {
        hessian: mode,
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &settings, &mut |_| {});
    let rel = (sol.objective - optimum).abs() / optimum.abs().max(1.0);
    let (pr, du, co) = kkt(
        &problem,
        &sol.x,
        &sol.constraint_multipliers,
        &sol.bound_multipliers,
    );
    let line = format!(
        "hs{number:03} {:?} it={} qp={} f={:.10} f*={optimum:.10} rel={rel:.1e} kkt=({pr:.1e},{du:.1e},{co:.1e}) {}",
        sol.status, sol.iterations, sol.qp_solves, sol.objective, sol.message
    );
    if sol.status.is_success() && rel < 1e-6 && pr < 1e-6 && du < 1e-6 && co < 1e-6 {
        Ok(line)
    } else {
        Err(line)
    }
}

#[test]
fn hock_schittkowski_exact_hessian() {
    let mut failures = Vec::new();
    for &k in hs::NUMBERS {
        match check(k, HessianMode::Exact) {
            Ok(l) => println!("ok   {l}"),
            Err(l) => {
                println!("FAIL {l}");
                failures.push(l);
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn required_problems_are_included() {
    for k in [
        6, 7, 14, 21, 26, 35, 39, 40, 46, 71, 76, 78, 100, 104, 106, 116,
    ] {
        assert!(hs::NUMBERS.contains(&k), "HS {k} missing");
    }
    assert!(hs::NUMBERS.len() >= 30);
    let _ = Status::Optimal;
}
