//! `cargo bench -p motus-nlp [-- --json] [--no-eqp] [--bfgs] [--hs-only] [--large-only] [--sizes 1000,10000]`
//!
//! Solves every Hock-Schittkowski problem of `motus_nlp::problems::hs` from its standard start
//! and the cart-pole collocation problem at 1k, 10k and 100k variables, and prints status,
//! iterations, objective, KKT residual and seconds per problem (a table, or one JSON object per
//! line with `--json`), then the total HS time and the time per variable of the large problem.

use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::{collocation::CartPole, hs};
use motus_nlp::{HessianMode, Settings, Solution, Start, sqp};

struct Row {
    problem: String,
    variables: usize,
    solution: Solution,
    reference: Option<f64>,
}

fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        "null".into()
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |flag: &str| args.iter().any(|a| a == flag);
    let json = has("--json");
    let mut settings = Settings {
        newton_steps: !has("--no-eqp"),
        ..Default::default()
    };
    if has("--bfgs") {
        settings.hessian = HessianMode::DampedBfgs;
    }
    let sizes: Vec<usize> = args
        .iter()
        .position(|a| a == "--sizes")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000]);
    let mut rows = Vec::new();
    let print = |r: &Row| {
        let s = &r.solution;
        if json {
            println!(
                "{{\"problem\":\"{}\",\"variables\":{},\"status\":\"{}\",\"iterations\":{},\"objective\":{},\"kkt\":{},\"seconds\":{},\"qp_solves\":{},\"newton_steps\":{},\"eqp_steps\":{}}}",
                r.problem,
                r.variables,
                s.status.as_str(),
                s.iterations,
                json_number(s.objective),
                json_number(s.kkt.max()),
                json_number(s.seconds),
                s.qp_solves,
                s.newton_steps,
                s.eqp_steps
            );
        } else {
            let err = r.reference.map_or(String::from("-"), |f| {
                format!("{:.1e}", (s.objective - f).abs() / f.abs().max(1.0))
            });
            println!(
                "{:<16} {:>7} {:<17} {:>5} {:>4} {:>4} {:>4} {:>20.12e} {:>8} {:>9.1e} {:>10.3}",
                r.problem,
                r.variables,
                s.status.as_str(),
                s.iterations,
                s.qp_solves,
                s.newton_steps,
                s.eqp_steps,
                s.objective,
                err,
                s.kkt.max(),
                s.seconds * 1e3
            );
        }
    };
    if !json {
        println!(
            "{:<16} {:>7} {:<17} {:>5} {:>4} {:>4} {:>4} {:>20} {:>8} {:>9} {:>10}",
            "problem",
            "n",
            "status",
            "iter",
            "qp",
            "newt",
            "eqp",
            "objective",
            "rel.err",
            "kkt",
            "ms"
        );
    }
    let mut hs_seconds = 0.0;
    if !has("--large-only") {
        for p in hs::all() {
            let name = p.name();
            let n = p.x0.len();
            let reference = Some(p.optimum);
            let start = Start {
                x: p.x0.clone(),
                ..Default::default()
            };
            let problem = AutoDiff::new(p);
            let solution = sqp::solve(&problem, &start, &settings, &mut |_| {});
            hs_seconds += solution.seconds;
            let row = Row {
                problem: name,
                variables: n,
                solution,
                reference,
            };
            print(&row);
            rows.push(row);
        }
    }
    let mut large = Vec::new();
    if !has("--hs-only") {
        for &size in &sizes {
            let cp = CartPole::with_variables(size);
            let start = Start {
                x: cp.initial_guess(),
                ..Default::default()
            };
            let n = start.x.len();
            let problem = AutoDiff::new(cp);
            let solution = sqp::solve(&problem, &start, &settings, &mut |_| {});
            let row = Row {
                problem: format!("cartpole_{n}"),
                variables: n,
                solution,
                reference: None,
            };
            print(&row);
            large.push((n, row.solution.seconds, row.solution.status));
            rows.push(row);
        }
    }
    if !json {
        let hs_count = rows.iter().filter(|r| r.problem.starts_with("hs")).count();
        let hs_ok = rows
            .iter()
            .filter(|r| r.problem.starts_with("hs") && r.solution.status.is_success())
            .count();
        if hs_count > 0 {
            println!(
                "\nHS: {hs_ok}/{hs_count} solved, total solve time {:.1} ms (target < 50 ms)",
                hs_seconds * 1e3
            );
        }
        for (n, seconds, status) in large {
            println!(
                "cartpole {n:>7} variables: {:>8.3} s, {:>7.2} us per variable ({})",
                seconds,
                seconds / n as f64 * 1e6,
                status.as_str()
            );
        }
    }
}
