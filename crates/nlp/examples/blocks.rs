//! The posture-sized synthetic problem with timing: `cargo run -p motus-nlp --example blocks`.
use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::blocks::Blocks;
use motus_nlp::{Settings, Start, sqp};

fn main() {
    let b = Blocks::default();
    let start = Start {
        x: b.initial_guess(),
        ..Default::default()
    };
    let problem = AutoDiff::new(b);
    let verbose = std::env::args().any(|a| a == "v");
    for _ in 0..3 {
        let hessian = if std::env::args().any(|a| a == "bfgs") {
            motus_nlp::HessianMode::DampedBfgs
        } else {
            motus_nlp::HessianMode::Exact
        };
        let sol = sqp::solve(
            &problem,
            &start,
            &Settings {
                verbose,
                hessian,
                ..Default::default()
            },
            &mut |_| {},
        );
        println!(
            "{:?} f={:.10} it={} qp={} newton={} eqp={} {:.2} ms {:?}",
            sol.status,
            sol.objective,
            sol.iterations,
            sol.qp_solves,
            sol.newton_steps,
            sol.eqp_steps,
            sol.seconds * 1e3,
            sol.timing
        );
    }
}
