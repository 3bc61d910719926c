//! The description of a movement optimization problem, kept apart from any transcription
//! (the structure of bioptim's and OpenSim Moco's problems: model, phases with their dynamics
//! and contacts, boundary conditions, bounds, path constraints and goals are separate pieces).
//!
//! A problem is a predefined sequence of phases (sect. 2.4): each phase has its active contacts,
//! its number of elements and bounds on its time scale `tau_i` (its duration; the
//! non-dimensional time of every phase runs over `[0, 1]`, eq. 2.19).

use crate::model::{BodyPoint, Multibody};
use crate::validate::{ProblemError, check};

/// A contact of a body point with the ground (sect. 2.3.2): while active the point's
/// acceleration is zero (eq. 2.17), its position at the phase's end equals that at its start
/// (eq. 2.18), and the contact force (ground frame, on the body) is a variable of the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub name: String,
    pub point: BodyPoint,
    /// Height of the ground (m).
    pub ground_height: f64,
    /// The horizontal position where contact is made, if prescribed (else free).
    pub location_x: Option<f64>,
    /// Coulomb friction coefficient bounding `|f_x| <= mu f_y` (None: no friction limit).
    pub friction_coefficient: Option<f64>,
    /// At a contact initiation after another phase, the velocity jumps by an explicit impulse
    /// (Paper 4): `M(q) (u+ - u-) = J(q)^T P`, `J(q) u+ = 0`, `P_y >= 0`. Without it the point
    /// must arrive at rest (`u+ = u-`, `J u+ = 0`).
    pub impulse_at_initiation: bool,
    /// Add the displacement condition (eq. 2.18) at the end of each contact phase (weak form,
    /// [`ContactRows::Accelerations`]).
    pub displacement_condition: bool,
    /// How the weak form holds the point (the trapezoidal transcription always imposes zero
    /// acceleration at its nodes).
    pub rows: ContactRows,
}

/// The weak form's contact rows, two per node and contact (the contact force is continuous
/// piecewise linear: `x` and `y` at every node of the phase).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactRows {
    /// The thesis's (eq. 2.17): the point's acceleration weighted with each force basis
    /// function is zero; the position is held only by the displacement condition (eq. 2.18)
    /// at the phase ends. The weak form's coordinates and the acceleration variables are two
    /// discretizations of the same motion, so the point drifts between the ends by the
    /// discretization error, and the end condition must be met by the controls.
    Accelerations,
    /// The point's position is the same at both nodes of every element (so at every node of
    /// the phase; eq. 2.18 holds by itself and must be off), and it is at rest in the phase's
    /// end boundary velocity (`J(q_N) u_1 = 0`, eq. 2.9's velocity). With the nodes' weak-form
    /// rows (eq. 2.8) these determine the force once: `2 (N + 1)` rows for its `2 (N + 1)`
    /// node values (the rows are left free where fixed end velocities already decide them).
    /// The accelerations of eq. 2.15 take no part in the contact. An earlier version also
    /// asked for zero mean acceleration per element with discontinuous forces: that
    /// determined the force twice (by eq. 2.8 holding the nodes and by eq. 2.15's first-order
    /// accelerations; issue 13).
    Positions,
}

/// A bound on a control's values inside a part of a phase (non-dimensional time, `[0, 1]`);
/// used e.g. for the thesis's discontinuous-control test (sect. 3.4).
#[derive(Debug, Clone, PartialEq)]
pub struct ControlWindow {
    pub control: usize,
    pub start: f64,
    pub end: f64,
    pub lower: f64,
    pub upper: f64,
}

/// A path constraint, enforced at every node of a phase.
#[derive(Debug, Clone, PartialEq)]
pub enum PathConstraint {
    /// The point's height is at least `min_height` (m) (e.g. a foot above the ground in flight).
    PointAbove { point: BodyPoint, min_height: f64 },
}

/// One phase of the movement.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    pub name: String,
    /// Indices into [`Problem::contacts`] active during the phase.
    pub contacts: Vec<usize>,
    /// Bounds on the duration `tau_i` (s); equal bounds fix it.
    pub duration: (f64, f64),
    /// Node positions in non-dimensional time, strictly increasing from 0 to 1 (the mesh).
    pub mesh: Vec<f64>,
    /// Control bounds in this phase, overriding [`Problem::control_bounds`] when given.
    pub control_bounds: Option<Vec<(f64, f64)>>,
    pub control_windows: Vec<ControlWindow>,
    pub path: Vec<PathConstraint>,
    /// Active contacts (indices into [`Problem::contacts`]) that transmit only a normal
    /// (vertical) force in this phase: their tangential force is zero and their tangential
    /// position is not held. Two points of one rigid segment on the ground fix its three
    /// planar dof with three forces, not four (the thesis's whole-foot contact, sect. 2.8.3,
    /// Fig. 2.5: two components at the heel, one at the toe); holding both components of
    /// both points would make the contact rows dependent and the force indeterminate. The
    /// tangential rows become `f_x = 0` (and `P_x = 0` for the impulse at an initiation),
    /// so the row count is that of a full contact. Needs [`ContactRows::Positions`] in the
    /// weak form.
    pub normal_only: Vec<usize>,
}

impl Phase {
    /// A phase with `elements` equal elements.
    pub fn uniform(
        name: &str,
        contacts: Vec<usize>,
        duration: (f64, f64),
        elements: usize,
    ) -> Self {
        Phase {
            name: name.to_string(),
            contacts,
            duration,
            mesh: uniform_mesh(elements),
            control_bounds: None,
            control_windows: Vec::new(),
            path: Vec::new(),
            normal_only: Vec::new(),
        }
    }

    pub fn elements(&self) -> usize {
        self.mesh.len() - 1
    }
}

/// `elements + 1` equally spaced nodes on `[0, 1]`.
pub fn uniform_mesh(elements: usize) -> Vec<f64> {
    (0..=elements).map(|k| k as f64 / elements as f64).collect()
}

/// Conditions on one end of the movement: per coordinate a fixed value or free.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct End {
    pub q: Vec<Option<f64>>,
    pub qdot: Vec<Option<f64>>,
}

impl End {
    pub fn free(n: usize) -> Self {
        End {
            q: vec![None; n],
            qdot: vec![None; n],
        }
    }
    /// Every coordinate fixed at `q`, at rest.
    pub fn at_rest(q: &[f64]) -> Self {
        End {
            q: q.iter().map(|&v| Some(v)).collect(),
            qdot: vec![Some(0.0); q.len()],
        }
    }
}

/// Cyclic condition on one coordinate (Paper 5): `q(T) = q(0) + shift` and/or
/// `qdot(T) = qdot(0)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cyclic {
    pub coordinate: usize,
    pub shift: f64,
    pub position: bool,
    pub velocity: bool,
}

/// A quantity at the end of the last phase, for terminal goals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Terminal {
    Coordinate(usize),
    Velocity(usize),
    ComHeight,
    ComVelocityX,
    ComVelocityY,
}

/// One goal (sect. 2.5.2): least effort, minimum time or a terminal performance.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// `int sum_j c_j^2 dt`, or with `normalized` `int sum_j (c_j / c_max_j)^2 dt` with
    /// `c_max_j` the larger magnitude of control j's bounds in [`Problem::control_bounds`].
    Effort { normalized: bool },
    /// The total duration `sum_i tau_i`.
    Time,
    /// Minimize (or with `maximize` maximize) a terminal quantity.
    Terminal { quantity: Terminal, maximize: bool },
}

/// The cost: a weighted sum of goals.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    pub terms: Vec<(f64, Goal)>,
    /// Divide the integral goals by the total duration (cyclic and free-time problems,
    /// Paper 5: a cost neutral to the movement's frequency).
    pub divide_integrals_by_duration: bool,
}

/// A movement optimization problem on a model with `n` coordinates and `m` controls.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub contacts: Vec<Contact>,
    pub phases: Vec<Phase>,
    pub initial: End,
    pub terminal: End,
    pub cyclic: Vec<Cyclic>,
    /// Bounds on coordinates (length n).
    pub q_bounds: Vec<(f64, f64)>,
    /// Bounds on velocities (length n).
    pub qdot_bounds: Vec<(f64, f64)>,
    /// Bounds on controls (length m).
    pub control_bounds: Vec<(f64, f64)>,
    pub objective: Objective,
    /// The default start: coordinates at the start of each phase and at the end of the last
    /// (`phases + 1` configurations), interpolated linearly in time.
    pub guess: Vec<Vec<f64>>,
}

impl Problem {
    /// Control bounds in phase `p`.
    pub fn phase_control_bounds(&self, p: usize) -> &[(f64, f64)] {
        self.phases[p]
            .control_bounds
            .as_deref()
            .unwrap_or(&self.control_bounds)
    }

    /// Checks the sizes and ranges against the model; the error names the field and the limit.
    pub fn validate<M: Multibody>(&self, model: &M) -> Result<(), ProblemError> {
        let n = model.n_coordinates();
        let m = model.actuated().len();
        let segments = model.segment_names().len();
        check(!self.phases.is_empty(), "phases", "at least one phase")?;
        check(
            self.initial.q.len() == n && self.initial.qdot.len() == n,
            "initial",
            &format!("{n} coordinates"),
        )?;
        check(
            self.terminal.q.len() == n && self.terminal.qdot.len() == n,
            "terminal",
            &format!("{n} coordinates"),
        )?;
        check(
            self.q_bounds.len() == n,
            "q_bounds",
            &format!("{n} entries"),
        )?;
        check(
            self.qdot_bounds.len() == n,
            "qdot_bounds",
            &format!("{n} entries"),
        )?;
        check(
            self.control_bounds.len() == m,
            "control_bounds",
            &format!("{m} entries"),
        )?;
        check(
            self.guess.len() == self.phases.len() + 1,
            "guess",
            "phases + 1 configurations",
        )?;
        for (i, g) in self.guess.iter().enumerate() {
            check(
                g.len() == n && g.iter().all(|v| v.is_finite()),
                &format!("guess[{i}]"),
                &format!("{n} finite values"),
            )?;
        }
        for (i, (lo, hi)) in self
            .q_bounds
            .iter()
            .chain(&self.qdot_bounds)
            .chain(&self.control_bounds)
            .enumerate()
        {
            check(lo <= hi, &format!("bounds[{i}]"), "lower <= upper")?;
        }
        for (c, contact) in self.contacts.iter().enumerate() {
            check(
                contact.point.segment < segments,
                &format!("contacts[{c}].point.segment"),
                &format!("< {segments}"),
            )?;
            check(
                !(contact.displacement_condition && contact.rows == ContactRows::Positions),
                &format!("contacts[{c}].displacement_condition"),
                "false with rows Positions (the position rows imply it)",
            )?;
            if let Some(mu) = contact.friction_coefficient {
                check(
                    mu > 0.0 && mu.is_finite(),
                    &format!("contacts[{c}].friction_coefficient"),
                    "positive",
                )?;
            }
        }
        for (p, phase) in self.phases.iter().enumerate() {
            let f = |s: &str| format!("phases[{p}].{s}");
            check(
                phase.duration.0 > 0.0
                    && phase.duration.0 <= phase.duration.1
                    && phase.duration.1.is_finite(),
                &f("duration"),
                "0 < lower <= upper < inf (s)",
            )?;
            check(
                phase.mesh.len() >= 2 && phase.mesh[0] == 0.0 && *phase.mesh.last().unwrap() == 1.0,
                &f("mesh"),
                "from 0 to 1, at least one element",
            )?;
            check(
                phase.mesh.windows(2).all(|w| w[1] > w[0]),
                &f("mesh"),
                "strictly increasing",
            )?;
            check(
                phase.contacts.iter().all(|&c| c < self.contacts.len()),
                &f("contacts"),
                &format!("indices < {}", self.contacts.len()),
            )?;
            if let Some(b) = &phase.control_bounds {
                check(b.len() == m, &f("control_bounds"), &format!("{m} entries"))?;
            }
            for (w, win) in phase.control_windows.iter().enumerate() {
                check(
                    win.control < m
                        && win.start >= 0.0
                        && win.start < win.end
                        && win.end <= 1.0
                        && win.lower <= win.upper,
                    &f(&format!("control_windows[{w}]")),
                    "control < m, 0 <= start < end <= 1, lower <= upper",
                )?;
            }
            for (k, &c) in phase.normal_only.iter().enumerate() {
                check(
                    phase.contacts.contains(&c)
                        && c < self.contacts.len()
                        && self.contacts[c].rows == ContactRows::Positions
                        && self.contacts[c].location_x.is_none(),
                    &f(&format!("normal_only[{k}]")),
                    "an active contact with rows Positions and no prescribed location_x",
                )?;
            }
            for (k, c) in phase.path.iter().enumerate() {
                let PathConstraint::PointAbove { point, .. } = c;
                check(
                    point.segment < segments,
                    &f(&format!("path[{k}].point.segment")),
                    &format!("< {segments}"),
                )?;
            }
        }
        if let Some(first) = self.phases.first() {
            // A contact active from the start gets no rows for what fixed values decide: those
            // values must then satisfy it.
            let q: Vec<f64> = self.initial.q.iter().map(|v| v.unwrap_or(0.0)).collect();
            let qdot: Vec<f64> = self.initial.qdot.iter().map(|v| v.unwrap_or(0.0)).collect();
            for &c in first.contacts.iter().filter(|&&c| c < self.contacts.len()) {
                let contact = &self.contacts[c];
                if contact.point.segment >= segments {
                    continue;
                }
                if self.initial.q.iter().all(Option::is_some) {
                    let p = model.point_position(&q, contact.point);
                    let x_ok = contact.location_x.is_none_or(|x| (p[0] - x).abs() <= 1e-9);
                    check(
                        (p[1] - contact.ground_height).abs() <= 1e-9 && x_ok,
                        "initial.q",
                        &format!(
                            "a configuration with contact {} on the ground",
                            contact.name
                        ),
                    )?;
                }
                if self.initial.qdot.iter().all(Option::is_some)
                    && self.initial.q.iter().all(Option::is_some)
                {
                    let v = model.point_velocity(&q, &qdot, contact.point);
                    check(
                        v[0].abs() <= 1e-9 && v[1].abs() <= 1e-9,
                        "initial.qdot",
                        &format!("velocities with contact {} at rest", contact.name),
                    )?;
                }
            }
        }
        for (k, c) in self.cyclic.iter().enumerate() {
            check(
                c.coordinate < n,
                &format!("cyclic[{k}].coordinate"),
                &format!("< {n}"),
            )?;
        }
        for (k, (w, goal)) in self.objective.terms.iter().enumerate() {
            check(
                w.is_finite(),
                &format!("objective.terms[{k}].weight"),
                "finite",
            )?;
            if let Goal::Terminal {
                quantity: Terminal::Coordinate(j) | Terminal::Velocity(j),
                ..
            } = goal
            {
                check(
                    *j < n,
                    &format!("objective.terms[{k}].coordinate"),
                    &format!("< {n}"),
                )?;
            }
            if let Goal::Effort { normalized: true } = goal {
                let ok = self.control_bounds.iter().all(|(lo, hi)| {
                    let c = lo.abs().max(hi.abs());
                    c.is_finite() && c > 0.0
                });
                check(
                    ok,
                    "control_bounds",
                    "finite, nonzero for a normalized effort",
                )?;
            }
        }
        Ok(())
    }
}
