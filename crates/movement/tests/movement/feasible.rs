//! The rows of both transcriptions on movements known to be feasible: forward simulations of
//! the two-link body on its foot (issue 13) put on the nodes of meshes of 5 to 80 elements.
//! Every row must then vanish as the mesh is refined, at the transcription's order; a row that
//! does not is a bug or an over-determination. The tables are printed (`--nocapture`).
//!
//! The simulations are independent of the transcriptions: `motus_mechanics`' Articulated Body
//! Algorithm on chains built from the model's description, integrated by classical
//! Runge-Kutta (RK4) with 1280 steps per phase (so every node of every mesh is a step). Each
//! contact phase is the chain with the contact as the thesis reduces it (sect. 2.3.2):
//! * whole foot: the foot fixed, the shanks pinned at the ankle (coordinates `ankle, knee`);
//!   the three contact forces from the floating base's rows of `M a + h - S c`
//!   (`Q_x = f_heel,x`, `Q_y = f_heel,y + f_toe,y`, `Q_angle = l_toe f_toe,y` with the foot
//!   flat);
//! * forefoot: the chain pinned at the toe (coordinates `foot_angle, ankle, knee`), the
//!   toe's force from the base's translation rows;
//! * flight: the floating chain.
//!
//! Movements: a take-off (whole foot from rest under proportional-derivative joint moments
//! towards an extension plus a plantarflexion ramp, heel-off where the heel's normal force
//! reaches zero, forefoot until the toe's does, then a flight until a foot point is back at the
//! ground), and a drop (the body at rest with the foot flat above the ground, the impact on
//! heel and toe, `M (u+ - u-) = J^T P`, `J u+ = 0` with the whole foot's three rows, Paper 4,
//! then held on the whole foot by joint moments).

use crate::planar::planar_of;
use motus_mechanics::planar::{PlanarModel, aba};
use motus_movement::model::{BodyPoint, mat_vec, solve_dense};
use motus_movement::models::chain::{Base, Chain, Link};
use motus_movement::models::foot::Foot;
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
    /// The foot flat with the heel at `(x, 0)`: coordinates `ankle, knee`.
    WholeFoot(f64),
    /// The toe fixed at `(x, 0)`: coordinates `foot_angle, ankle, knee`.
    Forefoot(f64),
    Flight,
}

impl Dynamics {
    /// Number of the phase's own coordinates.
    fn dof(&self) -> usize {
        match self {
            Dynamics::WholeFoot(_) => 2,
            Dynamics::Forefoot(_) => 3,
            Dynamics::Flight => 5,
        }
    }
}

/// The body for the simulation: the floating chain and its reductions.
pub struct Body {
    pub floating: PlanarModel,
    chain: Chain,
    foot: Foot,
}

impl Body {
    pub fn new(tl: &TwoLink) -> Self {
        Body {
            floating: planar_of(&tl.model()),
            chain: tl.model(),
            foot: tl.foot.clone(),
        }
    }

    /// Shanks and body pinned at the ankle of the flat foot with its heel at `(x, 0)`.
    fn whole_foot(&self, x: f64) -> PlanarModel {
        let mut c = self.chain.clone();
        let ankle = c.links[0].next_joint;
        c.links.remove(0);
        c.base = Base::Pinned {
            location: [x + ankle[0], ankle[1]],
        };
        c.coordinates = vec!["ankle".into(), "knee".into()];
        c.actuated = vec![0, 1];
        planar_of(&c)
    }

    /// The chain pinned at the toe at `(x, 0)`: the foot's frame moved to the toe.
    fn forefoot(&self, x: f64) -> PlanarModel {
        let mut c = self.chain.clone();
        let lf = self.foot.toe_from_heel_m;
        let f = &c.links[0];
        c.links[0] = Link {
            com: [f.com[0] - lf, f.com[1]],
            next_joint: [f.next_joint[0] - lf, f.next_joint[1]],
            ..f.clone()
        };
        c.base = Base::Pinned { location: [x, 0.0] };
        c.coordinates = vec!["foot_angle".into(), "ankle".into(), "knee".into()];
        c.actuated = vec![1, 2];
        planar_of(&c)
    }

    fn toe(&self) -> BodyPoint {
        self.foot.toe(0)
    }
}

/// A simulated phase: the floating state `(q, qdot)` at every step, the step's controls.
pub struct Simulated {
    pub duration: f64,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    pub qddot: Vec<Vec<f64>>,
    pub controls: Vec<Vec<f64>>,
    /// Contact forces per step, one per active contact (whole foot: heel, toe; forefoot: toe).
    pub forces: Vec<Vec<[f64; 2]>>,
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
            forces: self.forces[k].clone(),
        }
    }
}

/// Floating accelerations and the contact forces of a state of phase `dyn_`, and the floating
/// state: `(q, qdot, qddot, forces)`.
fn evaluate(
    body: &Body,
    dyn_: &Dynamics,
    y: &[f64],
    c: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<[f64; 2]>) {
    let (q, qd, qdd) = match *dyn_ {
        Dynamics::WholeFoot(x) => {
            let a = aba(&body.whole_foot(x), &y[..2], &y[2..], c, &[]);
            (
                vec![x, 0.0, 0.0, y[0], y[1]],
                vec![0.0, 0.0, 0.0, y[2], y[3]],
                vec![0.0, 0.0, 0.0, a[0], a[1]],
            )
        }
        Dynamics::Forefoot(x) => {
            let tau = [0.0, c[0], c[1]];
            let a = aba(&body.forefoot(x), &y[..3], &y[3..], &tau, &[]);
            let lf = body.foot.toe_from_heel_m;
            let (th, w, al) = (y[0], y[3], a[0]);
            let (s, co) = (th.sin(), th.cos());
            (
                vec![x - lf * co, -lf * s, th, y[1], y[2]],
                vec![lf * s * w, -lf * co * w, w, y[4], y[5]],
                vec![
                    lf * co * w * w + lf * s * al,
                    lf * s * w * w - lf * co * al,
                    al,
                    a[1],
                    a[2],
                ],
            )
        }
        Dynamics::Flight => {
            let tau = [0.0, 0.0, 0.0, c[0], c[1]];
            let a = aba(&body.floating, &y[..5], &y[5..], &tau, &[]);
            (y[..5].to_vec(), y[5..].to_vec(), a)
        }
    };
    // The ground's generalized forces on the base: rows 0-2 of M a + h (S c has none).
    let f = &body.floating;
    let ma = mat_vec(&f.mass_matrix(&q), &qdd);
    let h = f.bias_forces(&q, &qd);
    let base: Vec<f64> = (0..3).map(|i| ma[i] + h[i]).collect();
    let forces = match dyn_ {
        Dynamics::WholeFoot(_) => {
            let toe = base[2] / body.foot.toe_from_heel_m;
            vec![[base[0], base[1] - toe], [0.0, toe]]
        }
        Dynamics::Forefoot(_) => vec![[base[0], base[1]]],
        Dynamics::Flight => vec![],
    };
    (q, qd, qdd, forces)
}

fn derivative(body: &Body, dyn_: &Dynamics, y: &[f64], c: &[f64]) -> Vec<f64> {
    let (_, qd, qdd, _) = evaluate(body, dyn_, y, c);
    let off = 5 - dyn_.dof();
    let mut d = qd[off..].to_vec();
    d.extend_from_slice(&qdd[off..]);
    d
}

/// The phase state of a floating state `(q, qdot)` (the phase's own coordinates and rates).
fn reduce(dyn_: &Dynamics, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let off = 5 - dyn_.dof();
    let mut y = q[off..].to_vec();
    y.extend_from_slice(&qd[off..]);
    y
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
        forces: vec![],
    };
    for k in 0..=STEPS {
        let t = k as f64 * h;
        let c = control(t, &y);
        let (q, qd, qdd, f) = evaluate(body, dyn_, &y, &c);
        out.q.push(q);
        out.qdot.push(qd);
        out.qddot.push(qdd);
        out.forces.push(f);
        out.controls.push(c.clone());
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

/// The impact (Paper 4) on the whole foot: `[M -J^T; J 0] [u+; P] = [M u-; 0]` with the
/// rows of the heel (x, y) and the toe (y): the impulses `[P_heel, (0, P_toe,y)]`.
pub fn impact(body: &Body, q: &[f64], u: &[f64]) -> (Vec<f64>, Vec<[f64; 2]>) {
    let model = &body.floating;
    let n = q.len();
    let k = n + 3;
    let m = model.mass_matrix(q);
    let jh = model.point_jacobian(q, Foot::heel(0));
    let jt = model.point_jacobian(q, body.toe());
    let rows = [&jh[..n], &jh[n..], &jt[n..]];
    let mu = mat_vec(&m, u);
    let mut a = vec![0.0; k * k];
    let mut b = vec![0.0; k];
    for r in 0..n {
        for c in 0..n {
            a[r * k + c] = m[r * n + c];
        }
        b[r] = mu[r];
    }
    for (d, row) in rows.iter().enumerate() {
        for c in 0..n {
            a[(n + d) * k + c] = row[c];
            a[c * k + n + d] = -row[c];
        }
    }
    let s = solve_dense(a, b).expect("impact system");
    (s[..n].to_vec(), vec![[s[n], s[n + 1]], [0.0, s[n + 2]]])
}

/// A simulated movement: its phases and the impulses at the start of phase `impulse_phase`.
pub struct Simulation {
    pub phases: Vec<Simulated>,
    pub impulses: Vec<[f64; 2]>,
    pub impulse_phase: usize,
}

/// A tuning value: the environment's `name` if set (the ignored diagnostic
/// `takeoff_tuning` tries values without a rebuild), else the default.
fn tuning(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Take-off controls (ankle, knee), N m, at time `t` from the start of the movement: the
/// knee driven towards extension by a proportional-derivative moment, the ankle by a
/// plantarflexion ramp up to a plateau (so the centre of pressure moves to the toe and the
/// heel lifts) and down again from `TDOWN` (so the toe's force falls to zero: take-off),
/// both clipped to the hop's moment bounds.
pub fn takeoff_controls(t: f64, y: &[f64]) -> Vec<f64> {
    let (k, kd) = (y[y.len() / 2 - 1], y[y.len() - 1]);
    let [ankle, knee] = TwoLink::default().control_bounds();
    let amax = tuning("TAKEOFF_AMAX", 200.0);
    let a = (tuning("TAKEOFF_A0", 40.0) + tuning("TAKEOFF_AR", 700.0) * t)
        .min(amax)
        .min(amax - tuning("TAKEOFF_AR2", 2000.0) * (t - tuning("TAKEOFF_TDOWN", 0.25)));
    let kn = tuning("TAKEOFF_KP", 500.0) * (tuning("TAKEOFF_KT", 0.3) - k)
        - tuning("TAKEOFF_KD", 40.0) * kd;
    vec![a.clamp(ankle.0, ankle.1), kn.clamp(knee.0, knee.1)]
}

/// Flight: the posture held by proportional-derivative joint moments.
pub fn hold_controls(target: [f64; 2]) -> impl Fn(f64, &[f64]) -> Vec<f64> {
    move |_, y: &[f64]| {
        let n = y.len() / 2;
        let (a, k, ad, kd) = (y[n - 2], y[n - 1], y[2 * n - 2], y[2 * n - 1]);
        vec![
            150.0 * (target[0] - a) - 15.0 * ad,
            300.0 * (target[1] - k) - 30.0 * kd,
        ]
    }
}

/// The floating state at the end of a simulated phase.
fn last_state(s: &Simulated) -> (Vec<f64>, Vec<f64>) {
    (s.q[STEPS].clone(), s.qdot[STEPS].clone())
}

/// The take-off: whole foot from rest in the default posture until the heel's normal force
/// vanishes, forefoot until the toe's does, then the flight until a foot point is back at the
/// ground.
pub fn simulate_takeoff(tl: &TwoLink) -> Simulation {
    let body = Body::new(tl);
    let q0 = tl.posture();
    let y0 = [q0[3], q0[4], 0.0, 0.0];
    let whole = Dynamics::WholeFoot(0.0);
    let heel_force = |t: f64| {
        let s = simulate(&body, &whole, &y0, t, &takeoff_controls);
        s.forces[STEPS][0][1]
    };
    let t1 = first_root(&heel_force, 0.01, 1.0, 0.01);
    let stance = simulate(&body, &whole, &y0, t1, &takeoff_controls);
    let (q, qd) = last_state(&stance);
    let toe_x = q[0] + tl.foot.toe_from_heel_m;
    let fore = Dynamics::Forefoot(toe_x);
    let y1 = reduce(&fore, &q, &qd);
    let shifted = |t: f64, y: &[f64]| takeoff_controls(t1 + t, y);
    let toe_force = |t: f64| {
        let s = simulate(&body, &fore, &y1, t, &shifted);
        s.forces[STEPS][0][1]
    };
    let t2 = first_root(&toe_force, 0.005, 0.6, 0.005);
    let forefoot = simulate(&body, &fore, &y1, t2, &shifted);
    let (q, qd) = last_state(&forefoot);
    let y2 = reduce(&Dynamics::Flight, &q, &qd);
    // In flight a small dorsiflexion ramp from zero (the ankle moment has fallen to about
    // zero at take-off) lifts the toe, which leaves the ground grazing (its force fell to zero
    // smoothly); a stiffer moment on the light foot would make a transient of milliseconds
    // that no mesh of the test resolves. The knee held by a proportional-derivative moment.
    let knee = q[4];
    let ramp = tuning("FLIGHT_AR", 20.0);
    let hold = move |t: f64, y: &[f64]| vec![-ramp * t, 300.0 * (knee - y[4]) - 30.0 * y[9]];
    let lowest = |t: f64| {
        let s = simulate(&body, &Dynamics::Flight, &y2, t, &hold);
        let q = &s.q[STEPS];
        let heel = body.floating.point_position(q, Foot::heel(0))[1];
        let toe = body.floating.point_position(q, body.toe())[1];
        heel.min(toe)
    };
    let t3 = first_root(&lowest, 0.01, 0.6, 0.005).min(tuning("TAKEOFF_FLIGHT", f64::INFINITY));
    let flight = simulate(&body, &Dynamics::Flight, &y2, t3, &hold);
    Simulation {
        phases: vec![stance, forefoot, flight],
        impulses: vec![],
        impulse_phase: usize::MAX,
    }
}

/// The impulse alone: the body dropped at rest with the foot flat `drop_m` above the ground
/// in the default posture (a body at rest in free fall keeps its posture, so the foot lands
/// flat), the impact on heel and toe, then held on the whole foot by proportional-derivative
/// joint moments for `hold_s`.
pub fn simulate_drop(tl: &TwoLink, drop_m: f64, hold_s: f64) -> Simulation {
    let body = Body::new(tl);
    let q0 = tl.posture();
    let mut y0 = vec![0.0, drop_m, 0.0, q0[3], q0[4]];
    y0.extend([0.0; 5]);
    let none = |_: f64, _: &[f64]| vec![0.0, 0.0];
    let height = |t: f64| {
        let s = simulate(&body, &Dynamics::Flight, &y0, t, &none);
        s.q[STEPS][1]
    };
    let t1 = first_root(&height, 0.01, 1.0, 0.01);
    let fall = simulate(&body, &Dynamics::Flight, &y0, t1, &none);
    let (q, u) = last_state(&fall);
    let (up, impulses) = impact(&body, &q, &u);
    let whole = Dynamics::WholeFoot(q[0]);
    let yl = reduce(&whole, &q, &up);
    // Moments that hold the posture against gravity (the static moments at rest) plus PD.
    let hold = hold_controls([q0[3], q0[4]]);
    let landing = simulate(&body, &whole, &yl, hold_s, &|t, y| {
        let c = hold(t, y);
        let s = static_moments(&body, q0);
        vec![c[0] + s[0], c[1] + s[1]]
    });
    Simulation {
        phases: vec![fall, landing],
        impulses,
        impulse_phase: 1,
    }
}

/// The joint moments that hold the whole-foot posture `q` at rest: `h(q, 0)`'s joint rows.
fn static_moments(body: &Body, q: [f64; 5]) -> [f64; 2] {
    let h = body.floating.bias_forces(&q, &[0.0; 5]);
    [h[3], h[4]]
}

/// The take-off's problem: the hop's whole foot, forefoot and flight with the hop's rows and
/// bounds, the end free (the simulation does not land where the hop must).
pub fn takeoff_problem(tl: &TwoLink) -> Problem {
    let mut p = tl.problem();
    p.cyclic.clear();
    p.terminal = End::free(5);
    p.phases.truncate(3);
    p.guess.truncate(4);
    p
}

/// The drop's problem: the hop's flight (from the simulation's start, at rest) and landing
/// (with the impulses), the end free.
pub fn drop_problem(tl: &TwoLink, sim: &Simulation) -> Problem {
    let mut p = tl.problem();
    p.cyclic.clear();
    p.terminal = End::free(5);
    p.phases.drain(0..2);
    p.guess.drain(0..2);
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
    impulses: &[[f64; 2]],
    impulse_phase: usize,
    at: &'a [Box<dyn Fn(f64) -> Sample + 'a>],
) -> Vec<SampledPhase<'a>> {
    phases
        .iter()
        .enumerate()
        .map(|(p, s)| SampledPhase {
            duration: s.duration,
            impulses: if p == impulse_phase {
                impulses.to_vec()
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
            let x = t.place(&sampled(&sim.phases, &sim.impulses, sim.impulse_phase, &at));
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

/// Diagnostic (ignored): the simulated take-off's events and states, for tuning the
/// controller through the `TAKEOFF_*` variables of [`tuning`].
#[test]
#[ignore]
fn takeoff_tuning() {
    let tl = TwoLink::default();
    let sim = simulate_takeoff(&tl);
    let body = Body::new(&tl);
    let heights: Vec<f64> = sim.phases[2]
        .q
        .iter()
        .step_by(128)
        .map(|q| {
            let h = body.floating.point_position(q, Foot::heel(0))[1];
            h.min(body.floating.point_position(q, body.toe())[1])
        })
        .collect();
    eprintln!("flight: lowest foot point every 0.1 of the phase {heights:.4?}");
    for (name, s) in ["whole foot", "forefoot", "flight"].iter().zip(&sim.phases) {
        let (q, qd) = last_state(s);
        let com_v = body.floating.com_velocity(&q, &qd);
        let cmax = s.controls.iter().fold([0.0f64; 2], |m, c| {
            [m[0].max(c[0].abs()), m[1].max(c[1].abs())]
        });
        eprintln!(
            "{name}: {:.4} s, end q {q:.3?} qdot {qd:.3?} com velocity {com_v:.3?} |c|max {cmax:.1?}",
            s.duration
        );
    }
}

#[test]
#[ignore = "no simulated take-off with a clean flight yet: the toe leaves the ground grazing (its force falls to zero) and dips below it in flight unless the foot is driven; with a dorsiflexion ramp the free foot spins (issue 13 note, session 8). Whole-foot, forefoot and junction rows were shown consistent on this take-off before the flight (note)"]
fn every_row_vanishes_on_a_simulated_takeoff() {
    let tl = TwoLink::default();
    let sim = simulate_takeoff(&tl);
    let [whole, fore, flight] = &sim.phases[..] else {
        unreachable!()
    };
    eprintln!(
        "simulated take-off: whole foot {:.4} s, forefoot {:.4} s, flight {:.4} s, \
         take-off qdot {:?}, controls at heel-off {:?}, at take-off {:?}",
        whole.duration,
        fore.duration,
        flight.duration,
        fore.qdot[STEPS],
        whole.controls[STEPS],
        fore.controls[STEPS]
    );
    // A take-off: heel and toe push (the centre of pressure between them) until heel-off,
    // the toe until take-off, the foot points above the ground in flight.
    assert!(
        whole.forces[..STEPS]
            .iter()
            .all(|f| f[0][1] > 0.0 && f[1][1] > 0.0)
    );
    assert!(fore.forces[..STEPS].iter().all(|f| f[0][1] > 0.0));
    let body = Body::new(&tl);
    assert!(flight.q[1..STEPS].iter().all(|q| {
        body.floating.point_position(q, Foot::heel(0))[1] > 0.0
            && body.floating.point_position(q, body.toe())[1] > 0.0
    }));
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
        "simulated drop: fall {:.4} s, impulses {:?} N s, hold end q {:?}",
        sim.phases[0].duration, sim.impulses, sim.phases[1].q[STEPS]
    );
    // Compressive impulses at heel and toe, both normal forces positive while the body is
    // held (the centre of pressure inside the foot).
    assert!(sim.impulses.iter().all(|p| p[1] > 0.0));
    assert!(
        sim.phases[1]
            .forces
            .iter()
            .all(|f| f[0][1] > 0.0 && f[1][1] > 0.0)
    );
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
