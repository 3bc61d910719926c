//! The rows of both transcriptions on movements known to be feasible: forward simulations of
//! the two-link body (issue 13) put on the nodes of meshes of 5 to 80 elements. Every row must
//! then vanish as the mesh is refined, at the transcription's order; a row that does not is a
//! bug or an over-determination. The tables are printed (`--nocapture`).
//!
//! The simulations are independent of the transcriptions: `motus_mechanics`' Articulated Body
//! Algorithm on two chains built from the two-link description, integrated by classical
//! Runge-Kutta (RK4) with 1280 steps per phase (so every node of every mesh is a step):
//! * a take-off: the stance with the shanks pinned to the ground at the ankle (a fixed-base
//!   chain, the contact as the thesis reduces it, sect. 2.3.2) under chosen linear control
//!   histories, the contact force being the pin's reaction (the floating base's rows of
//!   `M a + h - S c`), take-off where its vertical component reaches zero (bisection); then
//!   the flight of the floating chain until the ankle is back at the ground;
//! * a drop (the impulse alone): the floating chain falling from rest onto the ground, the
//!   impact equations `M (u+ - u-) = J^T P`, `J u+ = 0` (Paper 4) for the impulse and the
//!   velocities after it, then the pinned chain held by joint moments.

use crate::planar::planar_of;
use motus_mechanics::planar::{PlanarModel, aba};
use motus_movement::model::solve_dense;
use motus_movement::models::chain::{Base, Chain};
use motus_movement::models::two_link::TwoLink;
use motus_movement::problem::{End, Problem};
use motus_movement::transcription::{Sample, SampledPhase, Transcription};
use motus_movement::{Method, Multibody};
use motus_nlp::Problem as _;
use motus_nlp::ad::AutoDiff;

/// RK4 steps per phase (divisible by every mesh's element count, so nodes are steps).
const STEPS: usize = 1280;

/// One phase's dynamics: the accelerations of the phase's own coordinates.
#[derive(Clone)]
pub enum Dynamics {
    /// The shanks pinned at `(x, 0)`: coordinates `shank_angle, knee`.
    Pinned(f64),
    Flight,
}

/// The two-link body for the simulation: the floating chain and a pinned one.
pub struct Body {
    pub floating: PlanarModel,
    pinned: Chain,
}

impl Body {
    pub fn new(tl: &TwoLink) -> Self {
        Body {
            floating: planar_of(&tl.model()),
            pinned: tl.model(),
        }
    }

    fn pinned_at(&self, x: f64) -> PlanarModel {
        let mut c = self.pinned.clone();
        c.base = Base::Pinned { location: [x, 0.0] };
        c.coordinates = vec!["shank_angle".into(), "knee".into()];
        c.actuated = vec![0, 1];
        planar_of(&c)
    }
}

/// A simulated phase: the floating state `(q, qdot)` at every step, the step's controls.
pub struct Simulated {
    pub duration: f64,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    pub qddot: Vec<Vec<f64>>,
    pub controls: Vec<Vec<f64>>,
    /// Contact force per step (stance and landing), N.
    pub force: Vec<Option<[f64; 2]>>,
}

impl Simulated {
    pub fn at(&self, t: f64) -> Sample {
        let k = (t / self.duration * STEPS as f64).round() as usize;
        assert!(
            (k as f64 * self.duration / STEPS as f64 - t).abs() < 1e-9 * self.duration,
            "a node between steps"
        );
        Sample {
            q: self.q[k].clone(),
            qdot: self.qdot[k].clone(),
            qddot: self.qddot[k].clone(),
            controls: self.controls[k].clone(),
            forces: self.force[k].into_iter().collect(),
        }
    }
}

/// Floating accelerations and the contact force of a state of phase `dyn_`, and the floating
/// state: `(q, qdot, qddot, force)`.
fn evaluate(
    body: &Body,
    dyn_: &Dynamics,
    y: &[f64],
    c: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Option<[f64; 2]>) {
    match *dyn_ {
        Dynamics::Pinned(x) => {
            let m = body.pinned_at(x);
            let a = aba(&m, &y[..2], &y[2..], c, &[]);
            let q = vec![x, 0.0, y[0], y[1]];
            let qd = vec![0.0, 0.0, y[2], y[3]];
            let qdd = vec![0.0, 0.0, a[0], a[1]];
            // The pin's reaction: the floating base's rows of M a + h - S c (S c has none).
            let f = &body.floating;
            let ma = motus_movement::model::mat_vec(&f.mass_matrix(&q), &qdd);
            let h = f.bias_forces(&q, &qd);
            let force = [ma[0] + h[0], ma[1] + h[1]];
            (q, qd, qdd, Some(force))
        }
        Dynamics::Flight => {
            let tau = [0.0, 0.0, c[0], c[1]];
            let a = aba(&body.floating, &y[..4], &y[4..], &tau, &[]);
            (y[..4].to_vec(), y[4..].to_vec(), a, None)
        }
    }
}

fn derivative(body: &Body, dyn_: &Dynamics, y: &[f64], c: &[f64]) -> Vec<f64> {
    let (_, qd, qdd, _) = evaluate(body, dyn_, y, c);
    let n = y.len() / 2;
    let off = 4 - n;
    let mut d = qd[off..].to_vec();
    d.extend_from_slice(&qdd[off..]);
    d
}

/// Integrates phase `dyn_` from the phase state `y0` for `duration` s under `control(t)`.
pub fn simulate(
    body: &Body,
    dyn_: &Dynamics,
    y0: &[f64],
    duration: f64,
    control: &dyn Fn(f64, &[f64]) -> Vec<f64>,
) -> Simulated {
    let h = duration / STEPS as f64;
    let mut y = y0.to_vec();
    let mut out = Simulated {
        duration,
        q: vec![],
        qdot: vec![],
        qddot: vec![],
        controls: vec![],
        force: vec![],
    };
    for k in 0..=STEPS {
        let t = k as f64 * h;
        let c = control(t, &y);
        let (q, qd, qdd, f) = evaluate(body, dyn_, &y, &c);
        out.q.push(q);
        out.qdot.push(qd);
        out.qddot.push(qdd);
        out.force.push(f);
        // The transcriptions' controls: ankle and knee (the ankle zero in flight).
        out.controls.push(match dyn_ {
            Dynamics::Flight => vec![0.0, c[1]],
            Dynamics::Pinned(_) => c.clone(),
        });
        if k == STEPS {
            break;
        }
        let add = |y: &[f64], d: &[f64], s: f64| -> Vec<f64> {
            y.iter().zip(d).map(|(a, b)| a + s * b).collect()
        };
        let k1 = derivative(body, dyn_, &y, &c);
        let y2 = add(&y, &k1, 0.5 * h);
        let k2 = derivative(body, dyn_, &y2, &control(t + 0.5 * h, &y2));
        let y3 = add(&y, &k2, 0.5 * h);
        let k3 = derivative(body, dyn_, &y3, &control(t + 0.5 * h, &y3));
        let y4 = add(&y, &k3, h);
        let k4 = derivative(body, dyn_, &y4, &control(t + h, &y4));
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    out
}

/// The first root of `event(duration)` in `(lo, hi)` scanning by `step`, then bisection.
fn first_root(event: &dyn Fn(f64) -> f64, lo: f64, hi: f64, step: f64) -> f64 {
    let mut a = lo;
    let mut fa = event(a);
    let mut b = a + step;
    while b <= hi {
        let fb = event(b);
        if fa.signum() != fb.signum() {
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                let fm = event(m);
                if fm.signum() == fa.signum() {
                    a = m;
                    fa = fm;
                } else {
                    b = m;
                }
            }
            return 0.5 * (a + b);
        }
        a = b;
        fa = fb;
        b += step;
    }
    panic!("no root of the event in ({lo}, {hi})");
}

/// The impact (Paper 4): `[M -J^T; J 0] [u+; P] = [M u-; 0]` at the ankle.
pub fn impact(model: &PlanarModel, q: &[f64], u: &[f64]) -> (Vec<f64>, [f64; 2]) {
    let n = q.len();
    let k = n + 2;
    let m = model.mass_matrix(q);
    let j = model.point_jacobian(q, TwoLink::ankle());
    let mu = motus_movement::model::mat_vec(&m, u);
    let mut a = vec![0.0; k * k];
    let mut b = vec![0.0; k];
    for r in 0..n {
        for c in 0..n {
            a[r * k + c] = m[r * n + c];
        }
        b[r] = mu[r];
    }
    for d in 0..2 {
        for c in 0..n {
            a[(n + d) * k + c] = j[d * n + c];
            a[c * k + n + d] = -j[d * n + c];
        }
    }
    let s = solve_dense(a, b).expect("impact system");
    (s[..n].to_vec(), [s[n], s[n + 1]])
}

/// A simulated movement: its phases and the impulse at the start of phase `impulse_phase`.
pub struct Simulation {
    pub phases: Vec<Simulated>,
    pub impulse: [f64; 2],
    pub impulse_phase: usize,
}

/// Stance controls (ankle, knee), N m: linear histories, a knee extension turning into a
/// flexion moment; the vertical ground force falls to zero at take-off after 0.12 s. (Found
/// by a search for a take-off; the shank turns back fast, so this is a test movement, not a
/// good hop: it crosses the hop's moment bounds, see the test.)
pub fn stance_controls(t: f64, _: &[f64]) -> Vec<f64> {
    vec![150.0 - 100.0 * t, -390.0 + 1400.0 * t]
}

/// Flight: no ankle moment (no foot on the ground), the knee held by a small flexion moment.
pub fn flight_controls(t: f64, _: &[f64]) -> Vec<f64> {
    vec![0.0, 20.0 - 40.0 * t]
}

/// The take-off: stance from rest in the default posture until the vertical ground force
/// vanishes, then the flight until the ankle is back on the ground.
pub fn simulate_takeoff(tl: &TwoLink) -> Simulation {
    let body = Body::new(tl);
    let y0 = [tl.shank_angle_rad, tl.knee_angle_rad, 0.0, 0.0];
    let stance_force = |t: f64| {
        let s = simulate(&body, &Dynamics::Pinned(0.0), &y0, t, &stance_controls);
        s.force[STEPS].unwrap()[1]
    };
    let t1 = first_root(&stance_force, 0.05, 0.8, 0.01);
    let stance = simulate(&body, &Dynamics::Pinned(0.0), &y0, t1, &stance_controls);
    let mut yf = stance.q[STEPS].clone();
    yf.extend_from_slice(&stance.qdot[STEPS]);
    let height = |t: f64| {
        let s = simulate(&body, &Dynamics::Flight, &yf, t, &flight_controls);
        s.q[STEPS][1]
    };
    let t2 = first_root(&height, 0.02, 0.6, 0.005);
    let flight = simulate(&body, &Dynamics::Flight, &yf, t2, &flight_controls);
    Simulation {
        phases: vec![stance, flight],
        impulse: [0.0; 2],
        impulse_phase: usize::MAX,
    }
}

/// The impulse alone: the body dropped at rest with the ankle `drop_m` above the ground in
/// the posture (shank -0.2 rad, knee 0.4 rad), the impact at touchdown (Paper 4:
/// `M (u+ - u-) = J^T P`, `J u+ = 0`), then held on the pinned ankle by proportional-
/// derivative joint moments for `hold_s`.
pub fn simulate_drop(tl: &TwoLink, drop_m: f64, hold_s: f64) -> Simulation {
    let body = Body::new(tl);
    let posture = [-0.2, 0.4];
    let y0 = [0.0, drop_m, posture[0], posture[1], 0.0, 0.0, 0.0, 0.0];
    let none = |_: f64, _: &[f64]| vec![0.0, 0.0];
    let height = |t: f64| {
        let s = simulate(&body, &Dynamics::Flight, &y0, t, &none);
        s.q[STEPS][1]
    };
    let t1 = first_root(&height, 0.01, 1.0, 0.01);
    let fall = simulate(&body, &Dynamics::Flight, &y0, t1, &none);
    let (q, u) = (&fall.q[STEPS], &fall.qdot[STEPS]);
    let (up, impulse) = impact(&body.floating, q, u);
    let hold = move |_: f64, y: &[f64]| {
        vec![
            400.0 * (posture[0] - y[0]) - 60.0 * y[2],
            800.0 * (posture[1] - y[1]) - 80.0 * y[3],
        ]
    };
    let yl = [q[2], q[3], up[2], up[3]];
    let landing = simulate(&body, &Dynamics::Pinned(q[0]), &yl, hold_s, &hold);
    Simulation {
        phases: vec![fall, landing],
        impulse,
        impulse_phase: 1,
    }
}

/// The take-off's problem: the hop's stance and flight with the hop's rows and bounds, the end
/// free (the simulation does not land where the hop must).
pub fn takeoff_problem(tl: &TwoLink) -> Problem {
    let mut p = tl.problem();
    p.cyclic.clear();
    p.terminal = End::free(4);
    p.phases.truncate(2);
    p.guess.truncate(3);
    p
}

/// The drop's problem: the hop's flight (from the simulation's start, at rest) and landing
/// (with the impulse), the end free.
pub fn drop_problem(tl: &TwoLink, sim: &Simulation) -> Problem {
    let mut p = tl.problem();
    p.cyclic.clear();
    p.terminal = End::free(4);
    p.phases.remove(0);
    p.guess.remove(0);
    p.initial = End::at_rest(&sim.phases[0].q[0]);
    for (ph, s) in p.phases.iter_mut().zip(&sim.phases) {
        ph.duration = (0.5 * s.duration, 2.0 * s.duration);
    }
    p
}

/// Largest violation of every group of rows (row names without node and entry numbers) and
/// of the variable bounds, at `x`.
pub fn violations<M: Multibody>(t: Transcription<'_, M>, x: &[f64]) -> Vec<(String, f64)> {
    let layout = t.layout.clone();
    let nlp = AutoDiff::new(t);
    let (nv, nr) = (nlp.num_variables(), nlp.num_constraints());
    let (mut gl, mut gu) = (vec![0.0; nr], vec![0.0; nr]);
    nlp.constraint_bounds(&mut gl, &mut gu);
    let (mut xl, mut xu) = (vec![0.0; nv], vec![0.0; nv]);
    nlp.variable_bounds(&mut xl, &mut xu);
    let mut g = vec![0.0; nr];
    nlp.constraints(x, &mut g);
    let mut out: Vec<(String, f64)> = Vec::new();
    let mut add = |name: String, v: f64| match out.iter_mut().find(|(n, _)| *n == name) {
        Some(e) => e.1 = e.1.max(v),
        None => out.push((name, v)),
    };
    for i in 0..nr {
        let v = (gl[i] - g[i]).max(g[i] - gu[i]).max(0.0);
        add(group(&layout.row_name(i).unwrap_or_default()), v);
    }
    let bound = (0..nv)
        .map(|j| (xl[j] - x[j]).max(x[j] - xu[j]).max(0.0))
        .fold(0.0, f64::max);
    add("variable bounds".into(), bound);
    out
}

/// A row's group: its block name without node numbers and entries.
fn group(name: &str) -> String {
    let block = name.split(" [").next().unwrap_or(name);
    let mut parts: Vec<&str> = block.split(", ").collect();
    parts.retain(|p| !p.starts_with("node ") && !p.starts_with("coordinate "));
    parts.join(", ")
}

/// Prints the table and returns, per group, the violations over the meshes.
fn table(title: &str, meshes: &[usize], rows: &[Vec<(String, f64)>]) -> Vec<(String, Vec<f64>)> {
    eprintln!("{title}: largest violation per row group, elements {meshes:?}");
    let mut out = Vec::new();
    for (name, _) in &rows[0] {
        let v: Vec<f64> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .find(|(n, _)| n == name)
                    .map(|e| e.1)
                    .unwrap_or(0.0)
            })
            .collect();
        eprintln!(
            "  {name:<70} {}",
            v.iter()
                .map(|x| format!("{x:9.2e}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        out.push((name.clone(), v));
    }
    out
}

/// Every group falls under refinement: from the coarsest to the finest mesh (x16) by at least
/// `factor`, or stays below `floor` (rows the simulation meets exactly).
fn assert_falls(groups: &[(String, Vec<f64>)], factor: f64, floor: f64) {
    for (name, v) in groups {
        let (first, last) = (v[0], *v.last().unwrap());
        assert!(
            last <= floor || last * factor <= first,
            "{name}: {v:?} does not fall by {factor} nor stay under {floor}"
        );
    }
}

/// The simulated phases as the transcription samples them; `impulse_phase` starts with the
/// impulse.
pub fn sampled<'a>(
    phases: &'a [Simulated],
    impulse: [f64; 2],
    impulse_phase: usize,
    at: &'a [Box<dyn Fn(f64) -> Sample + 'a>],
) -> Vec<SampledPhase<'a>> {
    phases
        .iter()
        .enumerate()
        .map(|(p, s)| SampledPhase {
            duration: s.duration,
            impulses: if p == impulse_phase {
                vec![impulse]
            } else {
                vec![]
            },
            at: &*at[p],
        })
        .collect()
}

pub fn samplers(phases: &[Simulated]) -> Vec<Box<dyn Fn(f64) -> Sample + '_>> {
    phases
        .iter()
        .map(|s| Box::new(move |t: f64| s.at(t)) as Box<dyn Fn(f64) -> Sample + '_>)
        .collect()
}

fn check_rows(title: &str, sim: &Simulation, problem: &dyn Fn(usize) -> Problem) {
    let meshes = [5, 10, 20, 40, 80];
    let tl = TwoLink::default();
    for method in [Method::weak(), Method::Trapezoidal] {
        let mut rows = Vec::new();
        for &ne in &meshes {
            let problem = problem(ne);
            let model = tl.model();
            let t = Transcription::new(&model, &problem, method);
            let at = samplers(&sim.phases);
            let x = t.place(&sampled(&sim.phases, sim.impulse, sim.impulse_phase, &at));
            rows.push(violations(t, &x));
        }
        let groups = table(&format!("{title}, {}", method.name()), &meshes, &rows);
        // Bounds are the problem's, not the simulation's (printed, not asserted).
        let rows: Vec<_> = groups
            .into_iter()
            .filter(|(n, _)| n != "variable bounds")
            .collect();
        // From 5 to 80 elements: at least first order (a factor 16; 10 leaves room for the
        // coarsest meshes' irregularity), or exact to rounding.
        assert_falls(&rows, 10.0, 1e-7);
    }
}

#[test]
fn every_row_vanishes_on_a_simulated_takeoff() {
    let tl = TwoLink::default();
    let sim = simulate_takeoff(&tl);
    let [stance, flight] = &sim.phases[..] else {
        unreachable!()
    };
    eprintln!(
        "simulated take-off: stance {:.4} s, flight {:.4} s, take-off qdot {:?}",
        stance.duration, flight.duration, stance.qdot[STEPS]
    );
    // A take-off: the ground pushes until it, the ankle is above the ground in flight.
    assert!(stance.force[..STEPS].iter().all(|f| f.unwrap()[1] > 0.0));
    assert!(flight.q[1..STEPS].iter().all(|q| q[1] > 0.0));
    check_rows("simulated take-off", &sim, &|ne| {
        takeoff_problem(&TwoLink {
            elements: ne,
            ..TwoLink::default()
        })
    });
}

#[test]
fn every_row_vanishes_on_a_simulated_drop() {
    let tl = TwoLink::default();
    let sim = simulate_drop(&tl, 0.05, 0.2);
    eprintln!(
        "simulated drop: fall {:.4} s, impulse {:?} N s, hold end q {:?}",
        sim.phases[0].duration, sim.impulse, sim.phases[1].q[STEPS]
    );
    // A compressive impulse, the ground pushing while the body is held.
    assert!(sim.impulse[1] > 0.0);
    assert!(sim.phases[1].force.iter().all(|f| f.unwrap()[1] > 0.0));
    check_rows("simulated drop", &sim, &|ne| {
        drop_problem(
            &TwoLink {
                elements: ne,
                ..TwoLink::default()
            },
            &sim,
        )
    });
}
