//! Running the starts of a solve: the first start alone, the other requested starts in
//! parallel on the machine's cores, and rescue starts (one at a time) only while no start has
//! succeeded.
//!
//! An extra start is abandoned as soon as it is nearly feasible and close to an optimum some
//! start has already found ([`ABANDON_INFEASIBILITY`], [`ABANDON_DEG`], [`ABANDON_M`]): the SQP
//! converges quadratically there, so finishing would only reproduce that optimum. With starts
//! running in parallel, which optimum a start is counted against can depend on timing; the set
//! of distinct optima does not.

use crate::options::{
    ABANDON_DEG, ABANDON_INFEASIBILITY, ABANDON_M, Control, MAX_ITERATIONS,
    MAX_ITERATIONS_EXTRA_START, MAX_ITERATIONS_RESCUE_START, SolveOptions, StartIteration,
};
use crate::problem::PostureProblem;
use crate::starts::near;
use crate::watch::Watched;
use motus_nlp::ad::AutoDiff;
use motus_nlp::{Globalization, Iteration, Settings, Solution, Start, Status};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock, mpsc};
use std::time::Instant;

/// What the starts produced.
pub(crate) struct Runs {
    /// Every finished (not abandoned) start's solution, in the order they finished.
    pub solutions: Vec<Solution>,
    /// One entry per abandoned start: the index in `solutions` of the optimum it was heading to.
    pub abandoned: Vec<usize>,
}

/// Which role a start has; sets its iteration limit.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    First,
    Extra,
    Rescue,
}

/// Shared by every start of one solve.
struct Shared<'a> {
    ad: &'a AutoDiff<PostureProblem>,
    options: &'a SolveOptions,
    user_cancel: Option<Arc<AtomicBool>>,
    time_limit: Option<std::time::Duration>,
    clock: Instant,
    runs: Mutex<Runs>,
    /// Set when a start ends cancelled or out of time: no further start begins.
    halt: AtomicBool,
}

/// Runs `starts` (the requested `options.starts` ones first, then rescue starts) and returns
/// their solutions.
pub(crate) fn run_starts(
    ad: &AutoDiff<PostureProblem>,
    starts: Vec<Start>,
    options: &SolveOptions,
    control: &mut Control<'_>,
    clock: Instant,
) -> Runs {
    let shared = Shared {
        ad,
        options,
        user_cancel: control.cancel.clone(),
        time_limit: control.time_limit,
        clock,
        runs: Mutex::new(Runs {
            solutions: Vec::new(),
            abandoned: Vec::new(),
        }),
        halt: AtomicBool::new(false),
    };
    let requested = options.starts.min(starts.len());
    let mut progress = control.progress.as_deref_mut();
    let mut report = |it: &StartIteration| {
        if let Some(cb) = progress.as_deref_mut() {
            cb(it);
        }
    };
    if let Some(first) = starts.first() {
        let label = Label::new(0, requested.max(1));
        run_one(&shared, Role::First, first, label, &mut report);
    }
    let extra = &starts[1.min(requested)..requested];
    let workers = if extra.len() > 1 {
        cores().min(extra.len())
    } else {
        1
    };
    if workers > 1 {
        run_parallel(&shared, extra, requested, workers, &mut report);
    } else {
        for (k, start) in extra.iter().enumerate() {
            run_one(
                &shared,
                Role::Extra,
                start,
                Label::new(1 + k, requested),
                &mut report,
            );
        }
    }
    for (k, start) in starts.iter().enumerate().skip(requested) {
        let any_success = lock(&shared.runs)
            .solutions
            .iter()
            .any(|s| s.status.is_success());
        if any_success {
            break;
        }
        let label = Label::new(k, starts.len());
        run_one(&shared, Role::Rescue, start, label, &mut report);
    }
    shared.runs.into_inner().unwrap_or_else(|e| e.into_inner())
}

/// Which start an iteration belongs to (`index` from 0 in the list of starts) and how many
/// starts can run at that stage.
#[derive(Clone, Copy)]
struct Label {
    index: usize,
    starts: usize,
}

impl Label {
    fn new(index: usize, starts: usize) -> Self {
        Self { index, starts }
    }

    fn of(self, iteration: &Iteration) -> StartIteration {
        StartIteration {
            start: self.index + 1,
            starts: self.starts,
            iteration: *iteration,
        }
    }
}

/// The extra starts (list indices 1..) on `workers` threads; their progress is forwarded to
/// this thread's `report` (the caller's callback need not be thread-safe).
fn run_parallel(
    shared: &Shared<'_>,
    starts: &[Start],
    requested: usize,
    workers: usize,
    report: &mut dyn FnMut(&StartIteration),
) {
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<StartIteration>();
    std::thread::scope(|scope| {
        for _ in 0..workers {
            let tx = tx.clone();
            let next = &next;
            scope.spawn(move || {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= starts.len() {
                        break;
                    }
                    let mut forward = |it: &StartIteration| {
                        // The receiver outlives the workers; a send cannot fail before then.
                        let _ = tx.send(*it);
                    };
                    let label = Label::new(1 + k, requested);
                    run_one(shared, Role::Extra, &starts[k], label, &mut forward);
                }
            });
        }
        drop(tx);
        for it in rx {
            report(&it);
        }
    });
}

/// One SQP run from `start`; its solution (or its abandonment) is recorded in `shared.runs`.
fn run_one(
    shared: &Shared<'_>,
    role: Role,
    start: &Start,
    label: Label,
    report: &mut dyn FnMut(&StartIteration),
) {
    if shared.halt.load(Ordering::Relaxed) {
        return;
    }
    // Each start has its own stop flag: set by the caller's cancel flag or by abandonment.
    let stop_flag = Arc::new(AtomicBool::new(false));
    let mut settings = Settings {
        cancel: Some(stop_flag.clone()),
        max_iterations: match role {
            Role::First => MAX_ITERATIONS,
            Role::Extra => MAX_ITERATIONS_EXTRA_START,
            Role::Rescue => MAX_ITERATIONS_RESCUE_START,
        },
        hessian: shared.options.hessian,
        // The l1 merit, not the solver's default filter: the posture NLP is small and dense,
        // every posture table and clinical case was measured with the l1 merit, and its
        // elastic mode proves infeasibility where the filter (which has no restoration phase)
        // runs to the iteration limit (the severe-contracture case of the browser test: knees
        // -60, hips -40, ankles -20 deg, free feet). The filter pays on the large collocation
        // NLPs of the movement models.
        globalization: Globalization::L1Merit,
        ..Settings::default()
    };
    if let Some(limit) = shared.time_limit {
        let left = limit.saturating_sub(shared.clock.elapsed()).as_secs_f64();
        if left <= 0.0 && !lock(&shared.runs).solutions.is_empty() {
            return;
        }
        settings.time_limit_seconds = Some(left.max(1e-3));
    }
    let cancelled = || {
        shared
            .user_cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    };
    if cancelled() {
        stop_flag.store(true, Ordering::Relaxed);
    }
    let watched = Watched::new(shared.ad);
    let mut heading_to: Option<usize> = None;
    let sol = motus_nlp::sqp::solve(&watched, start, &settings, &mut |it: &Iteration| {
        report(&label.of(it));
        if cancelled() {
            stop_flag.store(true, Ordering::Relaxed);
            return;
        }
        // Abandon an extra start once it is nearly feasible and within the abandonment
        // distance of an optimum found before: it would only find that optimum again.
        if role != Role::First && it.primal_infeasibility < ABANDON_INFEASIBILITY {
            let q = *watched.last_q.borrow();
            let runs = lock(&shared.runs);
            if let Some(i) = (0..runs.solutions.len()).find(|&i| {
                let s = &runs.solutions[i];
                s.status.is_success() && near(&q, &s.x[..21], ABANDON_DEG, ABANDON_M)
            }) {
                heading_to = Some(i);
                stop_flag.store(true, Ordering::Relaxed);
            }
        }
    });
    let mut runs = lock(&shared.runs);
    if let (Some(i), false) = (heading_to, cancelled()) {
        runs.abandoned.push(i);
        return;
    }
    if cancelled() || matches!(sol.status, Status::Cancelled | Status::TimeLimit) {
        shared.halt.store(true, Ordering::Relaxed);
    }
    runs.solutions.push(sol);
}

/// The number of cores this process may use, read once (on Linux `available_parallelism`
/// reads the cgroup quota files on every call).
fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
