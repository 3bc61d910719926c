//! `cargo bench -p motus-nlp [-- --json] [--no-eqp] [--bfgs] [--hs-only] [--large-only]
//! [--sizes 1000,10000] [--chain-sizes 5000,20000] [--max-iterations 200]`
//! or `cargo bench -p motus-nlp -- --hessian [--sizes 10000,100000] [--calls 20] [--json]`
//!
//! Solves every Hock-Schittkowski problem of `motus_nlp::problems::hs` from its standard start,
//! the cart-pole collocation problem at 1k, 10k and 100k variables and the four-link chain
//! swing-up with free final time (`problems::chain`) at 5k variables (20k and 50k with
//! `--chain-sizes`), and prints
//! status, iterations, objective, KKT residual and seconds per problem (a table, or one JSON
//! object per line with `--json`), then the total HS time and the time per variable of the
//! large problems. `crates/nlp/bench-ipopt/` solves the same large NLPs with IPOPT.

use motus_nlp::ad::AutoDiff;
use motus_nlp::problems::{blocks::Blocks, chain::Chain, collocation::CartPole, hs};
use motus_nlp::{HessianMode, Problem, Settings, Solution, Start, sqp};

struct Row {
    problem: String,
    variables: usize,
    solution: Solution,
    reference: Option<f64>,
    /// Best wall-clock and CPU seconds over the repetitions.
    seconds: f64,
    cpu_seconds: f64,
}

/// CPU time of this thread in seconds (Linux `schedstat`), so that the figures mean something
/// on a machine shared with other jobs; `NaN` where unavailable.
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// Solves `repeat` times; returns the last solution, the best wall time and the mean CPU time
/// (the kernel accounts CPU time at scheduler ticks, so single short runs read as zero; the
/// mean over the runs is unbiased).
fn timed(repeat: usize, mut run: impl FnMut() -> Solution) -> (Solution, f64, f64) {
    let mut best_wall = f64::INFINITY;
    let mut last = None;
    let c0 = thread_cpu_seconds();
    for _ in 0..repeat.max(1) {
        let s = run();
        best_wall = best_wall.min(s.seconds);
        last = Some(s);
    }
    let cpu = (thread_cpu_seconds() - c0) / repeat.max(1) as f64;
    (last.unwrap(), best_wall, cpu)
}

fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        "null".into()
    }
}

/// `--hessian`: the cart-pole's AD Hessian of the Lagrangian alone, per evaluation, at the
/// start point with `sigma = 1` and `lambda_i = sin(i + 1)` — the evaluation that
/// `bench-ipopt/cartpole.py --hessian` times for CasADi's `nlp_hess_l`, so the two can be
/// compared in one window. Each call is at a new `sigma` (`1 + call 1e-12`), so the AD adapter's
/// cache of the last point never answers; the exact and the convexified (per-element PSD
/// projection, what the QP gets) Hessians are timed separately. Median wall time per call and
/// thread CPU per call (mean over the calls).
fn time_hessians(sizes: &[usize], calls: usize, json: bool) {
    for &size in sizes {
        let cp = CartPole::with_variables(size);
        let x = cp.initial_guess();
        let problem = AutoDiff::new(cp);
        let n = problem.num_variables();
        let lambda: Vec<f64> = (0..problem.num_constraints())
            .map(|i| ((i + 1) as f64).sin())
            .collect();
        let mut values = vec![0.0; problem.hessian_structure().len()];
        for convexified in [false, true] {
            let mut wall = Vec::with_capacity(calls);
            let c0 = thread_cpu_seconds();
            for call in 0..=calls {
                let sigma = 1.0 + call as f64 * 1e-12;
                let t = std::time::Instant::now();
                if convexified {
                    problem.convexified_hessian_values(&x, sigma, &lambda, &mut values);
                } else {
                    problem.hessian_values(&x, sigma, &lambda, &mut values);
                }
                wall.push(t.elapsed().as_secs_f64());
            }
            let cpu = (thread_cpu_seconds() - c0) / (calls + 1) as f64;
            // The first call allocates the adapter's buffers; it is left out of the median.
            let mut wall = wall.split_off(1);
            wall.sort_by(f64::total_cmp);
            let median = wall[wall.len() / 2];
            let what = if convexified { "convexified" } else { "exact" };
            if json {
                println!(
                    "{{\"problem\":\"cartpole_{n}\",\"variables\":{n},\"what\":\"hessian_{what}\",\"calls\":{calls},\"hessian_nnz_lower\":{},\"median_seconds\":{},\"cpu_seconds_per_call\":{},\"min_seconds\":{}}}",
                    values.len(),
                    json_number(median),
                    json_number(cpu),
                    json_number(wall[0])
                );
            } else {
                println!(
                    "cartpole_{n:<8} {what:<11} nnz {:>8}  median {:8.3} ms wall {:8.3} ms CPU  min {:8.3} ms  ({calls} calls)",
                    values.len(),
                    median * 1e3,
                    cpu * 1e3,
                    wall[0] * 1e3
                );
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |flag: &str| args.iter().any(|a| a == flag);
    let json = has("--json");
    if has("--hessian") {
        let sizes: Vec<usize> = args
            .iter()
            .position(|a| a == "--sizes")
            .and_then(|i| args.get(i + 1))
            .map(|s| s.split(',').filter_map(|v| v.parse().ok()).collect())
            .unwrap_or_else(|| vec![10_000, 100_000]);
        let calls = args
            .iter()
            .position(|a| a == "--calls")
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(20);
        time_hessians(&sizes, calls, json);
        return;
    }
    let mut settings = Settings {
        newton_steps: !has("--no-eqp"),
        ..Default::default()
    };
    if let Some(k) = args
        .iter()
        .position(|a| a == "--max-iterations")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
    {
        settings.max_iterations = k;
    }
    if has("--bfgs") {
        settings.hessian = HessianMode::DampedBfgs;
    }
    let sizes: Vec<usize> = args
        .iter()
        .position(|a| a == "--sizes")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000]);
    let chain_sizes: Vec<usize> = args
        .iter()
        .position(|a| a == "--chain-sizes")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').filter_map(|v| v.parse().ok()).collect())
        // 20k and 50k only on request (`--chain-sizes 5000,20000,50000`): the SQP does not
        // converge on this family yet (500 iterations at 5k take ~40 s CPU; issue 12 note).
        .unwrap_or_else(|| vec![5_000]);
    let mut rows = Vec::new();
    let print = |r: &Row| {
        let s = &r.solution;
        if json {
            println!(
                "{{\"problem\":\"{}\",\"variables\":{},\"status\":\"{}\",\"iterations\":{},\"objective\":{},\"kkt\":{},\"seconds\":{},\"cpu_seconds\":{},\"qp_solves\":{},\"newton_steps\":{},\"eqp_steps\":{},\"second_order\":\"{}\",\"curvature_steps\":{}}}",
                r.problem,
                r.variables,
                s.status.as_str(),
                s.iterations,
                json_number(s.objective),
                json_number(s.kkt.max()),
                json_number(r.seconds),
                json_number(r.cpu_seconds),
                s.qp_solves,
                s.newton_steps,
                s.eqp_steps,
                match s.second_order.positive_semidefinite {
                    Some(true) => "psd",
                    Some(false) => "saddle",
                    None => "unchecked",
                },
                s.second_order.negative_curvature_steps
            );
        } else {
            let err = r.reference.map_or(String::from("-"), |f| {
                format!("{:.1e}", (s.objective - f).abs() / f.abs().max(1.0))
            });
            println!(
                "{:<16} {:>7} {:<17} {:>5} {:>4} {:>4} {:>4} {:>20.12e} {:>8} {:>9.1e} {:>10.3} {:>10.3}",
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
                r.seconds * 1e3,
                r.cpu_seconds * 1e3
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
    let mut hs_cpu = 0.0;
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
            let (solution, seconds, cpu_seconds) =
                timed(20, || sqp::solve(&problem, &start, &settings, &mut |_| {}));
            hs_seconds += seconds;
            hs_cpu += cpu_seconds;
            let row = Row {
                problem: name,
                variables: n,
                solution,
                reference,
                seconds,
                cpu_seconds,
            };
            print(&row);
            rows.push(row);
        }
    }
    if !has("--large-only") {
        // Posture-sized stand-in: ~120 variables, ~100 constraints, dense overlapping blocks.
        let b = Blocks::default();
        let start = Start {
            x: b.initial_guess(),
            ..Default::default()
        };
        let n = start.x.len();
        let problem = AutoDiff::new(b);
        let (solution, seconds, cpu_seconds) =
            timed(5, || sqp::solve(&problem, &start, &settings, &mut |_| {}));
        let row = Row {
            problem: "blocks_posture_size".into(),
            variables: n,
            solution,
            reference: None,
            seconds,
            cpu_seconds,
        };
        print(&row);
        rows.push(row);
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
            let repeat = if n <= 20_000 { 3 } else { 1 };
            let (solution, seconds, cpu_seconds) = timed(repeat, || {
                sqp::solve(&problem, &start, &settings, &mut |_| {})
            });
            let row = Row {
                problem: format!("cartpole_{n}"),
                variables: n,
                solution,
                reference: None,
                seconds,
                cpu_seconds,
            };
            print(&row);
            large.push(("cartpole", n, seconds, cpu_seconds, row.solution.status));
            rows.push(row);
        }
        for &size in &chain_sizes {
            let chain = Chain::with_variables(size);
            let start = Start {
                x: chain.initial_guess(),
                ..Default::default()
            };
            let n = start.x.len();
            let problem = AutoDiff::new(chain);
            let repeat = if n <= 10_000 { 3 } else { 1 };
            let (solution, seconds, cpu_seconds) = timed(repeat, || {
                sqp::solve(&problem, &start, &settings, &mut |_| {})
            });
            let row = Row {
                problem: format!("chain_{n}"),
                variables: n,
                solution,
                reference: None,
                seconds,
                cpu_seconds,
            };
            print(&row);
            large.push(("chain", n, seconds, cpu_seconds, row.solution.status));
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
                "\nHS: {hs_ok}/{hs_count} solved, total solve time {:.1} ms wall, {:.1} ms CPU (wall: best of 20, CPU: mean of 20; target < 50 ms)",
                hs_seconds * 1e3,
                hs_cpu * 1e3
            );
        }
        for (family, n, seconds, cpu, status) in large {
            println!(
                "{family:<8} {n:>7} variables: {:>8.3} s wall, {:>8.3} s CPU, {:>7.2} us CPU per variable ({})",
                seconds,
                cpu,
                cpu / n as f64 * 1e6,
                status.as_str()
            );
        }
    }
}
