//! The chain swing-up with free final time (`problems::chain`): its equations of motion agree
//! with the power balance of the chain computed independently from the mass positions (its
//! derivatives are checked against finite differences in `tests/ad.rs`).

use motus_nlp::problems::chain::Chain;

mod common;
use common::Rng;

/// Total energy of the chain from the positions and velocities of its point masses.
fn energy(c: &Chain, phi: &[f64], omega: &[f64]) -> f64 {
    let (mut y, mut vx, mut vy, mut e) = (0.0, 0.0, 0.0, 0.0);
    for j in 0..c.links {
        y -= c.length * phi[j].cos();
        vx += c.length * omega[j] * phi[j].cos();
        vy += c.length * omega[j] * phi[j].sin();
        e += 0.5 * c.mass * (vx * vx + vy * vy) + c.mass * c.gravity * y;
    }
    e
}

/// `omega . r(phi, omega, alpha, tau) = dE/dt - (power of the joint torques)` for the residual
/// `r` of the equations of motion: any error in the mass matrix, the velocity terms or gravity
/// breaks it at random states.
#[test]
fn equations_of_motion_satisfy_the_power_balance() {
    let mut rng = Rng::new(3);
    for links in 1..=4 {
        let c = Chain::new(links, 2);
        for _ in 0..20 {
            let v = |rng: &mut Rng| -> Vec<f64> {
                (0..links).map(|_| rng.uniform(-2.0, 2.0)).collect()
            };
            let (phi, omega, alpha, tau) = (v(&mut rng), v(&mut rng), v(&mut rng), v(&mut rng));
            let mut r = vec![0.0; links];
            c.dynamics_residual(&phi, &omega, &alpha, &tau, &mut r);
            let h = 1e-5;
            let at = |t: f64| {
                let p: Vec<f64> = (0..links).map(|j| phi[j] + t * omega[j]).collect();
                let w: Vec<f64> = (0..links).map(|j| omega[j] + t * alpha[j]).collect();
                energy(&c, &p, &w)
            };
            let de_dt = (at(h) - at(-h)) / (2.0 * h);
            let power: f64 = (0..links)
                .map(|j| tau[j] * (omega[j] - if j > 0 { omega[j - 1] } else { 0.0 }))
                .sum();
            let lhs: f64 = (0..links).map(|j| omega[j] * r[j]).sum();
            assert!(
                (lhs - (de_dt - power)).abs() <= 1e-6 * (1.0 + de_dt.abs()),
                "{links} links: omega.r = {lhs}, dE/dt - P = {}",
                de_dt - power
            );
        }
    }
}

/// The swing-up at 1,009 variables (63 nodes, above the solver's large-problem threshold, so
/// the trust radius of EQP steps is in play) converges to the KKT tolerance with the filter
/// line search (measured: 56 iterations), and the solution is a local minimum: the KKT
/// conditions recomputed here from the problem's own derivatives, the second-order check
/// passed, the boundary states met. The l1 merit, the solver's line search before the filter,
/// crawls on the same problem (measured: dual residual 5e-2 after 300 iterations; issue 12
/// note): this test fails if the default step acceptance regresses to it.
#[test]
fn the_filter_line_search_converges_on_the_chain_where_the_l1_merit_crawls() {
    use motus_nlp::ad::AutoDiff;
    use motus_nlp::{Globalization, Settings, Start, Status, sqp};
    let chain = Chain::new(4, 63);
    let start = Start {
        x: chain.initial_guess(),
        ..Default::default()
    };
    let (links, nodes) = (chain.links, chain.nodes);
    let problem = AutoDiff::new(chain.clone());
    let solve = |globalization: Option<Globalization>| {
        let mut settings = Settings {
            max_iterations: 120,
            ..Default::default()
        };
        if let Some(g) = globalization {
            settings.globalization = g;
        }
        sqp::solve(&problem, &start, &settings, &mut |_| {})
    };
    // The default settings: the filter.
    let sol = solve(None);
    assert_eq!(sol.status, Status::Optimal, "{}", sol.message);
    let (pr, du, co) = common::kkt(
        &problem,
        &sol.x,
        &sol.constraint_multipliers,
        &sol.bound_multipliers,
    );
    assert!(
        pr < 1e-7 && du < 1e-7 && co < 1e-7,
        "kkt ({pr:e}, {du:e}, {co:e})"
    );
    assert_eq!(sol.second_order.positive_semidefinite, Some(true));
    let last = nodes - 1;
    for j in 0..links {
        assert!((sol.x[chain.index(last, j)] - std::f64::consts::PI).abs() < 1e-9);
        assert!(sol.x[chain.index(last, j) + links].abs() < 1e-9);
    }
    let l1 = solve(Some(Globalization::L1Merit));
    assert_ne!(
        l1.status,
        Status::Optimal,
        "the l1 merit converged as well ({} iterations): the filter is no longer needed here",
        l1.iterations
    );
}
