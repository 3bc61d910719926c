//! Solves one Hock-Schittkowski problem with the iteration log on stderr:
//! `cargo run -p motus-nlp --example hs -- 71 [bfgs]`.
use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::hs;
use motus_nlp::{HessianMode, Settings, Start, sqp};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let k: u32 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(71);
    let bfgs = args.iter().any(|a| a == "bfgs");
    let p = hs::problem(k).expect("known HS number");
    let start = Start {
        x: p.x0.clone(),
        ..Default::default()
    };
    let optimum = p.optimum;
    let problem = AutoDiff::new(p);
    let settings = Settings {
        verbose: true,
        hessian: if bfgs {
            HessianMode::DampedBfgs
        } else {
            HessianMode::Exact
        },
        ..Default::default()
    };
    let sol = sqp::solve(&problem, &start, &settings, &mut |_| {});
    println!(
        "hs{k:03}: {:?} f = {:.12} (published {optimum}) iterations {} qp {} kkt {:?} {:.3} ms {}",
        sol.status,
        sol.objective,
        sol.iterations,
        sol.qp_solves,
        sol.kkt,
        sol.seconds * 1e3,
        sol.message
    );
    println!("x = {:?}", sol.x);
}
