//! Solves a large collocation problem:
//! `cargo run -p motus-nlp --example cartpole -- 10000 [max_iterations] [v] [chain] [l1]`
//! (the cart-pole, or with `chain` the four-link chain swing-up with free final time; with
//! `l1` the l1 merit line search instead of the filter).
use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::{chain::Chain, collocation::CartPole};
use motus_nlp::{Globalization, Problem, Settings, Solution, Start, sqp};

fn run<P: Problem>(problem: &P, x0: Vec<f64>, settings: &Settings) -> Solution {
    let start = Start {
        x: x0,
        ..Default::default()
    };
    sqp::solve(problem, &start, settings, &mut |_| {})
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let max_iterations = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(500);
    let settings = Settings {
        verbose: args.iter().any(|a| a == "v"),
        max_iterations,
        globalization: if args.iter().any(|a| a == "l1") {
            Globalization::L1Merit
        } else {
            Globalization::Filter
        },
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let (name, sol, setup) = if args.iter().any(|a| a == "chain") {
        let chain = Chain::with_variables(n);
        let x0 = chain.initial_guess();
        let problem = AutoDiff::new(chain);
        let setup = t.elapsed().as_secs_f64();
        ("chain", run(&problem, x0, &settings), setup)
    } else {
        let cp = CartPole::with_variables(n);
        let x0 = cp.initial_guess();
        let problem = AutoDiff::new(cp);
        let setup = t.elapsed().as_secs_f64();
        ("cartpole", run(&problem, x0, &settings), setup)
    };
    println!(
        "{name} n={}: {:?} f = {:.10} iterations {} qp {} newton {} eqp {} kkt {:?} setup {:.3} s solve {:.3} s {}",
        sol.x.len(),
        sol.status,
        sol.objective,
        sol.iterations,
        sol.qp_solves,
        sol.newton_steps,
        sol.eqp_steps,
        sol.kkt,
        setup,
        sol.seconds,
        sol.message
    );
    println!("timing {:?}", sol.timing);
}
