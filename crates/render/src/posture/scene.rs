//! The data a posture figure is drawn from: a plain, serializable description of one standing
//! posture in the ground frame (x forward, y up, z to the subject's right, metres; DESIGN.md
//! "Units and conventions"). It carries no model: whoever solved the posture fills it in.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Right,
    Left,
}

impl Side {
    /// Suffix used in point names (`knee_r`, `knee_l`), as in gait2392.
    pub fn suffix(self) -> &'static str {
        match self {
            Side::Right => "r",
            Side::Left => "l",
        }
    }

    /// "R" or "L", as printed in figures.
    pub fn letter(self) -> &'static str {
        match self {
            Side::Right => "R",
            Side::Left => "L",
        }
    }
}

/// One value per side.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Sided<T> {
    pub right: T,
    pub left: T,
}

impl<T> Sided<T> {
    pub fn get(&self, side: Side) -> &T {
        match side {
            Side::Right => &self.right,
            Side::Left => &self.left,
        }
    }
}

/// A rigid segment drawn as a straight line between two named points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// E.g. `shank_r`; shown as the line's tooltip.
    pub name: String,
    /// Name of the first end point (a key of [`PostureScene::points`]).
    pub from: String,
    /// Name of the second end point.
    pub to: String,
    /// The side it belongs to (coloured accordingly); `None` for pelvis and trunk.
    #[serde(default)]
    pub side: Option<Side>,
}

/// One foot: its sole, its contact points and what it stands on.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Foot {
    /// Outline of the sole (closed polygon, points in order), m.
    pub sole: Vec<[f64; 3]>,
    /// The contact points of the contact model, m.
    #[serde(default)]
    pub contacts: Vec<[f64; 3]>,
    /// Outline of the support surface under this foot (closed polygon), m. Flat on the floor
    /// (y = 0) without a heel lift; a heel lift raises and tilts it.
    #[serde(default)]
    pub support: Vec<[f64; 3]>,
    /// Heel lift under this foot, mm (0 for none); printed in the figure.
    #[serde(default)]
    pub heel_lift_mm: f64,
}

/// Ground reaction on one foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundReaction {
    /// Centre of pressure (point of application), m.
    pub cop_m: [f64; 3],
    /// Force exerted by the ground on the foot, N.
    pub force_n: [f64; 3],
}

/// Kinds of orthosis drawn (DESIGN.md, "The posture model").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrthosisKind {
    /// Rigid ankle-foot orthosis fixed at an angle.
    RigidAfo,
    /// Ankle-foot orthosis with plantar- and/or dorsiflexion stops.
    AfoStops,
    /// Ankle-foot orthosis acting as a rotational spring.
    AfoSpring,
    /// Knee locked at an angle.
    KneeLock,
}

impl OrthosisKind {
    /// Short clinical name.
    pub fn name(self) -> &'static str {
        match self {
            OrthosisKind::RigidAfo => "rigid AFO",
            OrthosisKind::AfoStops => "AFO with stops",
            OrthosisKind::AfoSpring => "spring AFO",
            OrthosisKind::KneeLock => "knee lock",
        }
    }

    /// Whether it spans the ankle (drawn along shank and foot) rather than the knee.
    pub fn is_ankle_foot(self) -> bool {
        !matches!(self, OrthosisKind::KneeLock)
    }
}

/// An orthosis on one side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Orthosis {
    pub kind: OrthosisKind,
    /// Set angle, deg (ankle dorsiflexion positive; knee flexion positive for a knee lock).
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Extra detail printed after the name, e.g. "stops -5/+10 deg" or "2 N m/deg".
    #[serde(default)]
    pub detail: Option<String>,
}

/// The anatomical plane an angle is measured in, which decides the view it is drawn in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Plane {
    #[default]
    Sagittal,
    Frontal,
}

/// A clinical angle: printed in the figure's table and, when `at` names a point, also as a
/// callout next to that point in the view of its plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Annotation {
    /// E.g. "Knee flexion". Annotations with the same label and different sides share a row
    /// of the table and one callout.
    pub label: String,
    /// `None` for angles of the pelvis or trunk.
    #[serde(default)]
    pub side: Option<Side>,
    /// The value, deg.
    pub value_deg: f64,
    /// Point the callout points at, e.g. `knee_r`; no callout when `None`.
    #[serde(default)]
    pub at: Option<String>,
    /// Plane of the angle (default sagittal).
    #[serde(default)]
    pub plane: Plane,
}

/// The activation of one muscle group, 0..1: a right and a left value for the leg groups (and
/// paired trunk groups), or one midline value (e.g. trunk extensors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActivationGroup {
    /// Group name as printed under its bars, e.g. "Other plantarflexors".
    pub label: String,
    #[serde(default)]
    pub right: Option<f64>,
    #[serde(default)]
    pub left: Option<f64>,
    /// A group acting on the midline (drawn as one grey bar).
    #[serde(default)]
    pub midline: Option<f64>,
}

/// Everything drawn in a posture figure.
///
/// Point names follow gait2392 with a side suffix: `pelvis`, `lumbar`, `head_top`, and
/// `hip_r`, `knee_r`, `ankle_r`, `heel_r`, `toe_r` (and `_l`). Orthoses are drawn between the
/// points of their side (`knee_`, `ankle_`, `heel_`, `toe_`; `hip_` for a knee lock); the head
/// is drawn at `head_top` when `lumbar` is also present. Other points are drawn as joints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PostureScene {
    /// Figure title, e.g. "Predicted standing posture".
    pub title: String,
    /// Second title line, e.g. the conditions ("Right rigid AFO at 5 deg").
    #[serde(default)]
    pub subtitle: Option<String>,
    /// Body weight, N: ground reaction arrows are drawn relative to it.
    pub body_weight_n: f64,
    /// Named points (joint centres and landmarks), m.
    pub points: BTreeMap<String, [f64; 3]>,
    pub segments: Vec<Segment>,
    pub feet: Sided<Foot>,
    /// Base-of-support polygon (convex outline around the feet in contact), m.
    pub base_of_support: Vec<[f64; 3]>,
    /// Whole-body centre of mass, m.
    pub com_m: [f64; 3],
    /// Horizontal distance of the COM's ground projection to the nearest edge of the base of
    /// support, m (positive inside).
    #[serde(default)]
    pub bos_margin_m: Option<f64>,
    #[serde(default)]
    pub grf: Sided<Option<GroundReaction>>,
    #[serde(default)]
    pub orthoses: Sided<Option<Orthosis>>,
    #[serde(default)]
    pub annotations: Vec<Annotation>,
    /// The muscle groups' activations (15 per leg for the posture model).
    #[serde(default)]
    pub activations: Vec<ActivationGroup>,
}

/// A scene value that cannot be drawn faithfully.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct SceneError {
    /// Path of the offending field, e.g. `points.knee_r` or `activations[3].right`.
    pub field: String,
    pub message: String,
}

impl SceneError {
    fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Solver tolerance admitted on activation bounds: an activation of 1 + 1e-9 is still 100 %.
pub const ACTIVATION_TOLERANCE: f64 = 1e-6;

fn finite3(p: &[f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

impl PostureScene {
    /// Checks the scene and returns the first problem found, naming the field and the limit.
    pub fn validate(&self) -> Result<(), SceneError> {
        match self.problems().into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Every problem found. [`crate::posture::posture_svg`] prints these in the figure rather
    /// than drawing something misleading in silence.
    pub fn problems(&self) -> Vec<SceneError> {
        let mut out = Vec::new();
        if !(self.body_weight_n.is_finite() && self.body_weight_n > 0.0) {
            out.push(SceneError::new(
                "body_weight_n",
                format!(
                    "must be a positive number of newtons, got {}",
                    self.body_weight_n
                ),
            ));
        }
        for (name, p) in &self.points {
            if !finite3(p) {
                out.push(SceneError::new(
                    format!("points.{name}"),
                    "coordinates must be finite",
                ));
            }
        }
        for (i, s) in self.segments.iter().enumerate() {
            for (end, key) in [("from", &s.from), ("to", &s.to)] {
                if !self.points.contains_key(key) {
                    out.push(SceneError::new(
                        format!("segments[{i}].{end}"),
                        format!("unknown point '{key}'"),
                    ));
                }
            }
        }
        for side in [Side::Right, Side::Left] {
            let sname = side_name(side);
            let foot = self.feet.get(side);
            for (what, poly) in [
                ("sole", &foot.sole),
                ("contacts", &foot.contacts),
                ("support", &foot.support),
            ] {
                if poly.iter().any(|p| !finite3(p)) {
                    out.push(SceneError::new(
                        format!("feet.{sname}.{what}"),
                        "coordinates must be finite",
                    ));
                }
            }
            if !foot.heel_lift_mm.is_finite() || foot.heel_lift_mm < 0.0 {
                out.push(SceneError::new(
                    format!("feet.{sname}.heel_lift_mm"),
                    "must be 0 or more",
                ));
            }
            if let Some(g) = self.grf.get(side)
                && !(finite3(&g.cop_m) && finite3(&g.force_n))
            {
                out.push(SceneError::new(format!("grf.{sname}"), "must be finite"));
            }
            if let Some(o) = self.orthoses.get(side) {
                let needed: &[&str] = if o.kind.is_ankle_foot() {
                    &["knee", "ankle", "heel", "toe"]
                } else {
                    &["hip", "knee", "ankle"]
                };
                for n in needed {
                    let key = format!("{n}_{}", side.suffix());
                    if !self.points.contains_key(&key) {
                        out.push(SceneError::new(
                            format!("orthoses.{sname}"),
                            format!("a {} needs the point '{key}'", o.kind.name()),
                        ));
                    }
                }
                if o.angle_deg.is_some_and(|a| !a.is_finite()) {
                    out.push(SceneError::new(
                        format!("orthoses.{sname}.angle_deg"),
                        "must be finite",
                    ));
                }
            }
        }
        if self.base_of_support.iter().any(|p| !finite3(p)) {
            out.push(SceneError::new(
                "base_of_support",
                "coordinates must be finite",
            ));
        }
        if !finite3(&self.com_m) {
            out.push(SceneError::new("com_m", "coordinates must be finite"));
        }
        if self.bos_margin_m.is_some_and(|m| !m.is_finite()) {
            out.push(SceneError::new("bos_margin_m", "must be finite"));
        }
        for (i, a) in self.annotations.iter().enumerate() {
            if let Some(at) = &a.at
                && !self.points.contains_key(at)
            {
                out.push(SceneError::new(
                    format!("annotations[{i}].at"),
                    format!("unknown point '{at}'"),
                ));
            }
            if !a.value_deg.is_finite() {
                out.push(SceneError::new(
                    format!("annotations[{i}].value_deg"),
                    "must be finite",
                ));
            }
        }
        for (i, g) in self.activations.iter().enumerate() {
            for (sname, v) in [("right", g.right), ("left", g.left), ("midline", g.midline)] {
                if let Some(v) = v
                    && !(v.is_finite()
                        && (-ACTIVATION_TOLERANCE..=1.0 + ACTIVATION_TOLERANCE).contains(&v))
                {
                    out.push(SceneError::new(
                        format!("activations[{i}].{sname}"),
                        format!("must lie in 0..1, got {v}"),
                    ));
                }
            }
        }
        out
    }
}

pub(crate) fn side_name(side: Side) -> &'static str {
    match side {
        Side::Right => "right",
        Side::Left => "left",
    }
}
