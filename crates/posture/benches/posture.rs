//! Posture solve timings (issue 4 item 7). Run: `cargo bench -p motus-posture --bench posture`.
//! Prints medians; the targets are a single solve from the default start under 20 ms, a
//! warm-started sweep point under 5 ms and a 16-start multistart under 0.3 s.
//! `POSTURE_BENCH_REPEATS` sets the number of repetitions (default 5). The "service sweep" lines
//! repeat the sweep of the service's `study_sweep` bench inside this crate and split a warm
//! point's time (problem build, starts and SQP, result build), with the solving thread's CPU
//! time, which other processes on a shared machine inflate far less than the wall time.

use motus_posture::assessment::Orthosis;
use motus_posture::{Assessment, Control, SolveOptions, solve};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// Cost of one evaluation of everything the SQP asks per iteration (values, gradient,
/// Jacobian, Hessian of the Lagrangian) at the default start.
fn derivative_evaluation(adult: &Assessment) {
    use motus_nlp::Problem;
    use motus_nlp::ad::AutoDiff;
    use motus_posture::model::Model;
    use motus_posture::problem::PostureProblem;
    let p = PostureProblem::new(
        Model::new(adult),
        &SolveOptions::default().problem_settings(),
    );
    let x = p.default_start();
    let ad = AutoDiff::new(p);
    let (n, m) = (ad.num_variables(), ad.num_constraints());
    let (mut g, mut c) = (vec![0.0; n], vec![0.0; m]);
    let mut j = vec![0.0; ad.jacobian_structure().len()];
    let mut h = vec![0.0; ad.hessian_structure().len()];
    let lambda = vec![0.1; m];
    let mut times = (Vec::new(), Vec::new(), Vec::new());
    let mut x = x;
    for k in 0..50 {
        // A new point every time (the AD adapter may cache an evaluation at the same point).
        x[0] += 1e-9 * (k as f64 + 1.0);
        let t = Instant::now();
        ad.objective(&x);
        ad.constraints(&x, &mut c);
        times.0.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        ad.gradient(&x, &mut g);
        ad.jacobian_values(&x, &mut j);
        times.1.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        ad.hessian_values(&x, 1.0, &lambda, &mut h);
        times.2.push(t.elapsed().as_secs_f64());
    }
    println!(
        "model evaluation ({n} variables, {m} rows, {} Jacobian / {} Hessian entries): values {:.3} ms, gradient+Jacobian {:.3} ms, Hessian {:.3} ms",
        j.len(),
        h.len(),
        1e3 * median(times.0),
        1e3 * median(times.1),
        1e3 * median(times.2)
    );
}

/// Splits one default solve's time between model callbacks and the solver itself.
fn time_split(adult: &Assessment) {
    use motus_nlp::Problem;
    use motus_nlp::ad::AutoDiff;
    use motus_posture::model::Model;
    use motus_posture::problem::PostureProblem;
    use std::cell::Cell;
    struct Timed<'a, P: Problem> {
        p: &'a P,
        t: Cell<f64>,
        hess: Cell<f64>,
        calls: Cell<(usize, usize, usize)>,
    }
    impl<P: Problem> Timed<'_, P> {
        fn time<R>(&self, f: impl FnOnce() -> R) -> R {
            let t = Instant::now();
            let r = f();
            self.t.set(self.t.get() + t.elapsed().as_secs_f64());
            r
        }
    }
    impl<P: Problem> Problem for Timed<'_, P> {
        fn num_variables(&self) -> usize {
            self.p.num_variables()
        }
        fn num_constraints(&self) -> usize {
            self.p.num_constraints()
        }
        fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
            self.p.variable_bounds(l, u)
        }
        fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
            self.p.constraint_bounds(l, u)
        }
        fn objective(&self, x: &[f64]) -> f64 {
            self.time(|| self.p.objective(x))
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) {
            self.time(|| self.p.gradient(x, g))
        }
        fn constraints(&self, x: &[f64], v: &mut [f64]) {
            self.time(|| self.p.constraints(x, v))
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            self.p.jacobian_structure()
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
            let c = self.calls.get();
            self.calls.set((c.0, c.1, c.2 + 1));
            self.time(|| self.p.jacobian_values(x, v))
        }
        fn hessian_structure(&self) -> Vec<(usize, usize)> {
            self.p.hessian_structure()
        }
        fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
            let t = Instant::now();
            self.time(|| self.p.hessian_values(x, s, l, v));
            self.hess.set(self.hess.get() + t.elapsed().as_secs_f64());
            let c = self.calls.get();
            self.calls.set((c.0 + 1, c.1, c.2));
        }
        fn convexified_hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) -> bool {
            let t = Instant::now();
            let r = self.time(|| self.p.convexified_hessian_values(x, s, l, v));
            self.hess.set(self.hess.get() + t.elapsed().as_secs_f64());
            let c = self.calls.get();
            self.calls.set((c.0, c.1 + 1, c.2));
            r
        }
    }
    let p = PostureProblem::new(
        Model::new(adult),
        &SolveOptions::default().problem_settings(),
    );
    let start = motus_nlp::Start {
        x: p.default_start(),
        ..Default::default()
    };
    let ad = AutoDiff::new(p);
    let timed = Timed {
        p: &ad,
        t: Cell::new(0.0),
        hess: Cell::new(0.0),
        calls: Cell::new((0, 0, 0)),
    };
    let t = Instant::now();
    let sol = motus_nlp::sqp::solve(&timed, &start, &motus_nlp::Settings::default(), &mut |_| {});
    let total = t.elapsed().as_secs_f64();
    println!(
        "time split of one solve ({} iterations, {}): total {:.1} ms, model callbacks {:.1} ms (of which Hessians {:.1} ms: {} exact, {} convexified; {} Jacobians), solver {:.1} ms",
        sol.iterations,
        sol.status.as_str(),
        1e3 * total,
        1e3 * timed.t.get(),
        1e3 * timed.hess.get(),
        timed.calls.get().0,
        timed.calls.get().1,
        timed.calls.get().2,
        1e3 * (total - timed.t.get())
    );
}

fn main() {
    let repeats: usize = std::env::var("POSTURE_BENCH_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let adult = Assessment::typical_adult(75.0, 1.78);
    derivative_evaluation(&adult);
    if std::env::var_os("POSTURE_BENCH_ELEMENTS").is_some() {
        hessian_by_element(&adult);
    }
    time_split(&adult);

    let mut single = Vec::new();
    let mut iterations = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        let r = solve(&adult, &SolveOptions::default(), &mut Control::default()).expect("valid");
        single.push(t.elapsed().as_secs_f64());
        iterations = r.solver.iterations;
        assert!(
            r.status == "optimal" || r.status == "acceptable",
            "{}",
            r.status
        );
    }
    println!(
        "single solve, default start:  median {:8.1} ms  ({} SQP iterations; target < 20 ms)",
        1e3 * median(single),
        iterations
    );

    // A sweep of a rigid AFO angle: each point warm-started from the previous one (1 deg apart).
    let with_afo = |angle: f64| {
        let mut a = adult.clone();
        a.orthoses.right = Orthosis::rigid_afo(angle);
        a.orthoses.left = Orthosis::rigid_afo(angle);
        a
    };
    let mut previous = solve(
        &with_afo(0.0),
        &SolveOptions::default(),
        &mut Control::default(),
    )
    .expect("valid");
    let mut warm = Vec::new();
    let mut warm_iterations = Vec::new();
    for k in 1..=repeats {
        let options = SolveOptions {
            warm_start: previous.warm_start(),
            ..SolveOptions::default()
        };
        let t = Instant::now();
        // Up to 15 deg and back down (the AFO angle range is limited), 1 deg per point.
        let angle = if k % 30 <= 15 { k % 30 } else { 30 - k % 30 };
        let r = solve(&with_afo(angle as f64), &options, &mut Control::default()).expect("valid");
        warm.push(t.elapsed().as_secs_f64());
        warm_iterations.push(r.solver.iterations as f64);
        previous = r;
    }
    println!(
        "warm-started sweep point:     median {:8.1} ms  ({} SQP iterations; target < 5 ms)",
        1e3 * median(warm),
        median(warm_iterations)
    );

    service_sweep(repeats);

    let mut multi = Vec::new();
    let mut r = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let out = solve(
            &adult,
            &SolveOptions {
                starts: 16,
                ..SolveOptions::default()
            },
            &mut Control::default(),
        )
        .expect("valid");
        multi.push(t.elapsed().as_secs_f64());
        r = Some(out);
    }
    let r = r.expect("at least one repetition");
    println!(
        "multistart, 16 starts:        median {:8.1} ms  ({} distinct optima, {} SQP iterations, {} threads; target < 300 ms)",
        1e3 * median(multi),
        r.optima.len(),
        r.solver.iterations,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
}

/// The sweep of the service's `study_sweep` bench without the service: a right rigid AFO from
/// -10 to +10 deg in 0.5 deg steps, 72 kg, 1.76 m, each point warm-started from the previous
/// one. Per warm point: the problem build (model, NLP, AD tapes), the rest of the solver time
/// (starts and SQP; `solver.seconds` covers both), and the result build after it (posture,
/// limits, optima), with the SQP iterations.
fn service_sweep(repeats: usize) {
    use motus_nlp::ad::AutoDiff;
    use motus_posture::solve::build_problem;
    let mut subject = Assessment::typical_adult(72.0, 1.76);
    let mut split = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut iterations = Vec::new();
    let mut solver_seconds = Vec::new();
    let mut cpu_seconds = Vec::new();
    let mut cold = Vec::new();
    for _ in 0..repeats.clamp(1, 3) {
        let mut previous = None;
        for k in 0..=40 {
            subject.orthoses.right = Orthosis::rigid_afo(-10.0 + 0.5 * k as f64);
            let options = SolveOptions {
                warm_start: previous
                    .as_ref()
                    .and_then(motus_posture::PostureResult::warm_start),
                ..SolveOptions::default()
            };
            let t = Instant::now();
            let ad = AutoDiff::new(build_problem(&subject, &options));
            let build = t.elapsed().as_secs_f64();
            drop(ad);
            let (t, cpu) = (Instant::now(), thread_cpu_seconds());
            let r = solve(&subject, &options, &mut Control::default()).expect("valid");
            let total = t.elapsed().as_secs_f64();
            let cpu = thread_cpu_seconds().zip(cpu).map(|(b, a)| b - a);
            assert!(r.is_success(), "AFO point {k}: {}", r.status);
            if k == 0 {
                cold.push(total);
            } else {
                split.0.push(build);
                split.1.push(r.solver.seconds - build);
                split.2.push(total - r.solver.seconds);
                split.3.push(total);
                iterations.push(r.solver.iterations as f64);
                solver_seconds.push(r.solver.seconds);
                cpu_seconds.extend(cpu);
            }
            previous = Some(r);
        }
    }
    println!(
        "service sweep (right AFO -10..10 by 0.5, 72 kg): warm point median {:.1} ms = problem build {:.2} + starts and SQP {:.2} + result build {:.2} ms ({} SQP iterations median, {}-{}); solver.seconds median {:.1} ms; cold first point {:.1} ms",
        1e3 * median(split.3.clone()),
        1e3 * median(split.0),
        1e3 * median(split.1.clone()),
        1e3 * median(split.2),
        median(iterations.clone()),
        iterations.iter().cloned().fold(f64::INFINITY, f64::min),
        iterations.iter().cloned().fold(0.0, f64::max),
        1e3 * median(solver_seconds),
        1e3 * median(cold)
    );
    if !cpu_seconds.is_empty() {
        println!(
            "service sweep, CPU time of the solving thread per warm point (less sensitive to other load than wall time): median {:.2} ms",
            1e3 * median(cpu_seconds)
        );
    }
}

/// CPU time the calling thread has run (Linux `/proc/thread-self/schedstat`, nanoseconds);
/// `None` elsewhere. A single-start solve runs on the calling thread.
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The Hessian time of each element of the NLP alone (`POSTURE_BENCH_ELEMENTS=1`): where the
/// exact Hessian, the largest part of a solve, goes. Prints the most expensive elements, named
/// by their first variable and row, and the sum over all elements against the whole Hessian.
fn hessian_by_element(adult: &Assessment) {
    use motus_nlp::Problem;
    use motus_nlp::ad::{AutoDiff, Dependence, Elements};
    use motus_posture::model::Model;
    use motus_posture::problem::PostureProblem;
    use num_dual::DualNum;
    struct One<'a> {
        p: &'a PostureProblem,
        e: usize,
    }
    impl Elements for One<'_> {
        fn num_variables(&self) -> usize {
            self.p.num_variables()
        }
        fn num_constraints(&self) -> usize {
            self.p.num_constraints()
        }
        fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
            self.p.variable_bounds(l, u)
        }
        fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
            self.p.constraint_bounds(l, u)
        }
        fn num_elements(&self) -> usize {
            1
        }
        fn element_variables(&self, _: usize) -> Vec<usize> {
            self.p.element_variables(self.e)
        }
        fn element_constraints(&self, _: usize) -> Vec<usize> {
            self.p.element_constraints(self.e)
        }
        fn eval_element<D: DualNum<Primitive = f64> + Copy>(
            &self,
            _: usize,
            x: &[D],
            c: &mut [D],
        ) -> D {
            self.p.eval_element(self.e, x, c)
        }
        fn element_dependence(&self, _: usize) -> Vec<Dependence> {
            self.p.element_dependence(self.e)
        }
    }
    let p = PostureProblem::new(
        Model::new(adult),
        &SolveOptions::default().problem_settings(),
    );
    let x = p.default_start();
    let lambda = vec![0.1; p.num_constraints()];
    let layout = motus_posture::layout::layout();
    let time_hessian = |ad: &dyn Problem| {
        let mut h = vec![0.0; ad.hessian_structure().len()];
        let mut x = x.clone();
        let mut t = Vec::new();
        for k in 0..20 {
            x[0] += 1e-9 * (k as f64 + 1.0);
            let t0 = Instant::now();
            ad.hessian_values(&x, 1.0, &lambda, &mut h);
            t.push(t0.elapsed().as_secs_f64());
        }
        median(t)
    };
    let mut rows: Vec<(f64, String)> = (0..p.num_elements())
        .map(|e| {
            let ad = AutoDiff::new(One { p: &p, e });
            let vars = p.element_variables(e);
            let cons = p.element_constraints(e);
            let name = format!(
                "{} vars from {:?}, rows from {:?}",
                vars.len(),
                layout.variable_name(vars[0]).unwrap_or_default(),
                cons.first().and_then(|&r| layout.row_name(r))
            );
            (time_hessian(&ad), name)
        })
        .collect();
    let total: f64 = rows.iter().map(|r| r.0).sum();
    let whole = time_hessian(&AutoDiff::new(p));
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "Hessian by element: sum over the elements alone {:.3} ms, whole Hessian {:.3} ms; the most expensive:",
        1e3 * total,
        1e3 * whole
    );
    for (t, name) in rows.iter().take(12) {
        println!("  {:.4} ms ({:4.1} %)  {name}", 1e3 * t, 100.0 * t / total);
    }
}
