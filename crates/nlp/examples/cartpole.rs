//! Solves the cart-pole swing-up: `cargo run -p motus-nlp --example cartpole -- 10000 [v]`.
use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::collocation::CartPole;
use motus_nlp::{Settings, Start, sqp};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let cp = CartPole::with_variables(n);
    let start = Start {
        x: cp.initial_guess(),
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let problem = AutoDiff::new(cp);
    let setup = t.elapsed().as_secs_f64();
    let max_iterations = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(500);
    let settings = Settings {
        verbose: args.iter().any(|a| a == "v"),
        max_iterations,
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &settings, &mut |_| {});
    println!(
        "cartpole n={}: {:?} f = {:.10} iterations {} qp {} newton {} kkt {:?} setup {:.3} s solve {:.3} s {}",
        start.x.len(),
        sol.status,
        sol.objective,
        sol.iterations,
        sol.qp_solves,
        sol.newton_steps,
        sol.kkt,
        setup,
        sol.seconds,
        sol.message
    );
    println!("timing {:?}", sol.timing);
}
