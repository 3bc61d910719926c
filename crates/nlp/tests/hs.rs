//! Hock-Schittkowski problems from their standard starting points: the solver must reach the
//! published optimum, and the KKT conditions, recomputed here from the returned multipliers
//! independently of the solver's own residuals, must hold.

use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::hs;
use motus_nlp::{HessianMode, Settings, Start, Status, sqp};

mod common;
use common::kkt;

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

/// Damped BFGS (no problem Hessian) on problems it solves from the standard start; it is the
/// option for models without second derivatives, so it must stay correct, not fast.
#[test]
fn hock_schittkowski_damped_bfgs() {
    let mut failures = Vec::new();
    for k in [
        6, 7, 14, 21, 26, 27, 35, 39, 40, 42, 43, 46, 71, 76, 78, 100, 106, 113,
    ] {
        match check(k, HessianMode::DampedBfgs) {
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
