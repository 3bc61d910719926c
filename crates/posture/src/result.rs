//! The result of a solve and how it is built from an NLP point: the posture's coordinates,
//! clinical angles, activations, joint moments by source, ground reactions and geometry.

use crate::assessment::Orthosis;
use crate::curves::{GROUP_KEYS, LegCoord, N_GROUPS};
use crate::geometry::{self, convex_hull, inside_distance, leg_body};
use crate::model::{COORDINATES, LUMBAR, TRUNK_GROUPS, is_translation, leg_coordinate, leg_start};
use crate::problem::{PostureProblem, subtalar_orthosis_stiffness, var};
use crate::starts::WarmStart;
use motus_nlp::Solution;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;
use utoipa::ToSchema;

/// The status of a solve, serialized as the snake_case word (`"optimal"`, `"infeasible"`, ...)
/// the JSON contract has always carried.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PostureStatus {
    /// Converged to the solver's tolerances.
    Optimal,
    /// Converged to the looser acceptable tolerances.
    Acceptable,
    /// No point satisfies the constraints (locally infeasible), or a contradiction found before
    /// solving.
    Infeasible,
    IterationLimit,
    TimeLimit,
    Cancelled,
    NumericalFailure,
    /// The solver ended at a stationary point that is not a minimum (a saddle point it could not
    /// leave): not a predicted posture, so the result carries no posture values.
    SaddlePoint,
}

impl PostureStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            PostureStatus::Optimal => "optimal",
            PostureStatus::Acceptable => "acceptable",
            PostureStatus::Infeasible => "infeasible",
            PostureStatus::IterationLimit => "iteration_limit",
            PostureStatus::TimeLimit => "time_limit",
            PostureStatus::Cancelled => "cancelled",
            PostureStatus::NumericalFailure => "numerical_failure",
            PostureStatus::SaddlePoint => "saddle_point",
        }
    }
    /// A posture was found.
    pub fn is_success(self) -> bool {
        matches!(self, PostureStatus::Optimal | PostureStatus::Acceptable)
    }
}

impl From<motus_nlp::Status> for PostureStatus {
    fn from(s: motus_nlp::Status) -> Self {
        use motus_nlp::Status as S;
        match s {
            S::Optimal => PostureStatus::Optimal,
            S::Acceptable => PostureStatus::Acceptable,
            S::Infeasible => PostureStatus::Infeasible,
            S::IterationLimit => PostureStatus::IterationLimit,
            S::TimeLimit => PostureStatus::TimeLimit,
            S::Cancelled => PostureStatus::Cancelled,
            S::NumericalFailure => PostureStatus::NumericalFailure,
            S::SaddlePoint => PostureStatus::SaddlePoint,
        }
    }
}

impl std::fmt::Display for PostureStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Compares with the JSON word, as callers that read `status` as text did.
impl PartialEq<&str> for PostureStatus {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl PartialEq<str> for PostureStatus {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

/// Clinical angles, degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ClinicalAngles {
    /// Knee flexion, positive in flexion (= -knee_angle_r).
    pub knee_flexion_r: f64,
    pub knee_flexion_l: f64,
    /// Hip flexion of the thigh relative to the pelvis (= hip_flexion_r).
    pub hip_flexion_r: f64,
    pub hip_flexion_l: f64,
    /// Ankle dorsiflexion, positive in dorsiflexion (= ankle_angle_r).
    pub ankle_dorsiflexion_r: f64,
    pub ankle_dorsiflexion_l: f64,
    /// Pelvic tilt in the gait-lab convention: the ASIS-PSIS line against the horizontal,
    /// anterior positive ([`crate::geometry::gait_lab_pelvic_tilt`]; -pelvis_tilt + 3.2 deg at
    /// zero list and rotation). The gait2392 pelvis angle stays under `coordinates_deg.pelvis_tilt`.
    pub pelvic_tilt: f64,
    /// Pelvic obliquity, positive when the right side of the pelvis is higher (= -pelvis_list).
    pub pelvic_obliquity: f64,
    /// Forward inclination of the HAT long axis from vertical in the sagittal plane.
    pub trunk_inclination: f64,
    /// Shank-to-vertical angle in the foot's sagittal plane, positive with the knee ahead of the
    /// ankle.
    pub shank_to_vertical_r: f64,
    pub shank_to_vertical_l: f64,
    /// Hip adduction of the thigh relative to the pelvis, adduction positive (= hip_adduction_r).
    pub hip_adduction_r: f64,
    pub hip_adduction_l: f64,
    /// Hip rotation of the thigh relative to the pelvis, internal rotation positive
    /// (= hip_rotation_r).
    pub hip_rotation_r: f64,
    pub hip_rotation_l: f64,
    /// Pelvic rotation about the vertical, positive when the pelvis faces to the left, i.e. the
    /// right side forward (= pelvis_rotation).
    pub pelvic_rotation: f64,
    /// Sideways inclination of the HAT long axis from vertical in the frontal plane, positive
    /// toward the right side.
    pub trunk_lateral_bending: f64,
    /// Foot progression angle: the foot's long axis from straight ahead, seen from above,
    /// toe-out positive.
    pub foot_progression_r: f64,
    pub foot_progression_l: f64,
}

/// Moment about one coordinate by source, N m (signed like the coordinate).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct MomentsBySource {
    pub muscle: f64,
    pub passive: f64,
    pub orthosis: f64,
}

/// Ground reaction of one foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct FootReaction {
    /// Resultant force on the foot, N, ground frame (x forward, y up, z right).
    pub force_n: [f64; 3],
    /// Centre of pressure on the support surface, m, ground frame.
    pub cop_m: [f64; 3],
}

/// Ground reactions per side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct GroundReaction {
    pub r: FootReaction,
    pub l: FootReaction,
}

/// Solver report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SolverReport {
    pub iterations: usize,
    pub seconds: f64,
    /// Largest scaled KKT residual at the end (`None` when no start ran).
    pub kkt: Option<f64>,
}

/// One distinct local optimum of a multistart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Optimum {
    pub cost: f64,
    pub status: PostureStatus,
    /// How many starts ended here.
    pub starts: usize,
    pub coordinates_deg: BTreeMap<String, f64>,
    pub coordinates_m: BTreeMap<String, f64>,
    pub clinical_angles_deg: ClinicalAngles,
}

/// A contact point: where it is and what force the ground applies there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ContactPoint {
    pub position_m: [f64; 3],
    pub force_n: [f64; 3],
}

/// Orthosis as drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct OrthosisGeometry {
    /// `none`, `rigid_afo`, `afo_stops`, `afo_spring`, `knee_lock`.
    #[serde(rename = "type")]
    pub kind: String,
    /// `ankle`, `knee` or `none`.
    pub joint: String,
    /// Moment the orthosis applies about its joint coordinate, N m.
    pub moment_nm: f64,
}

/// Geometry of one side, ground frame, m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SideGeometry {
    pub hip: [f64; 3],
    pub knee: [f64; 3],
    pub ankle: [f64; 3],
    /// Back of the heel on the sole.
    pub heel: [f64; 3],
    /// Ball of the foot (metatarsophalangeal joint centre).
    pub mtp: [f64; 3],
    /// Tip of the toes on the sole.
    pub toe: [f64; 3],
    /// Sole outline: heel medial, heel lateral, ball lateral, toe tip, ball medial.
    pub sole_outline: Vec<[f64; 3]>,
    /// The 4 contact points (heel medial, heel lateral, ball medial, ball lateral).
    pub contact_points: Vec<ContactPoint>,
    /// Outline of the heel lift (wedge) under the foot; empty without a lift.
    pub support_surface: Vec<[f64; 3]>,
    pub heel_lift_mm: f64,
    /// Foot heading from the x axis, deg, positive = toes turned outward.
    pub toe_out_deg: f64,
    pub orthosis: OrthosisGeometry,
}

/// Positions the figure needs, ground frame, m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Geometry {
    /// Pelvis origin (midpoint between the anterior superior iliac spines).
    pub pelvis: [f64; 3],
    /// Lumbar joint centre.
    pub lumbar: [f64; 3],
    /// Top of the head (end of the HAT segment).
    pub head_top: [f64; 3],
    pub r: SideGeometry,
    pub l: SideGeometry,
    pub com: [f64; 3],
    /// Base of support: convex hull of the contact points projected on the floor (y = 0),
    /// counter-clockwise seen from above.
    pub base_of_support: Vec<[f64; 3]>,
}

/// The quantities of one standing posture: present in a result only when a posture was found
/// (and, separately, under `closest_infeasible` for the least-infeasible point of a failed
/// solve), so that no surface can show the numbers of a posture that does not exist.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Posture {
    /// All rotational coordinates by gait2392 name, deg.
    pub coordinates_deg: BTreeMap<String, f64>,
    /// Pelvis translations, m.
    pub coordinates_m: BTreeMap<String, f64>,
    pub clinical_angles_deg: ClinicalAngles,
    /// Mediolateral distance between the ankle joint centres, m (right minus left along the
    /// ground z axis, which points to the right: positive unless the legs cross).
    pub stance_width_m: f64,
    /// How far the right ankle joint centre is ahead of the left one, m (right foot ahead
    /// positive).
    pub foot_offset_m: f64,
    /// Activations 0-1 of the 30 leg groups (`<group>_<r|l>`) and the 6 trunk groups.
    pub activations: BTreeMap<String, f64>,
    /// Moments about every joint coordinate by source, N m.
    pub joint_moments_nm: BTreeMap<String, MomentsBySource>,
    pub ground_reaction: GroundReaction,
    pub body_weight_n: f64,
    pub com_m: [f64; 3],
    /// Distance of the COM ground projection inside the edge of the base of support, m
    /// (negative: outside).
    pub bos_margin_m: f64,
    /// Total muscle effort (relative): the objective of the optimization, the sum of squared
    /// activations plus the passive-discomfort term.
    pub cost: f64,
    pub geometry: Geometry,
    /// What limits this posture, most important first ([`crate::limits`]): each active or
    /// nearly active limit of the assessment whose relaxation by one unit lowers the cost by at
    /// least [`crate::limits::MIN_SHARE`], with its sensitivity from the multipliers of the
    /// optimum. Empty for the other optima of a multistart and for the closest point of a
    /// failed solve.
    #[serde(default)]
    pub limits: Vec<crate::limits::Limit>,
}

/// A requirement of a standing posture that the closest point of a failed solve misses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ViolatedLimit {
    /// What is violated, in clinical words (e.g. "centre of mass inside the base of support").
    pub limit: String,
    /// By how much, in the solver's scaled units (dimensionless; 0 would be satisfied).
    pub amount: f64,
}

/// The least-infeasible point of a failed solve: NOT a posture the patient can stand in. Kept
/// apart from the result's own posture fields (which a failed result lacks) so that it cannot be
/// read as the answer; every surface that shows it labels it so.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ClosestInfeasible {
    /// The requirements this point misses, worst first.
    pub violated_limits: Vec<ViolatedLimit>,
    #[serde(flatten)]
    pub posture: Posture,
}

/// The outcome of a posture solve (JSON of issue 4 item 3). A success carries the posture's
/// fields at the top level; any other status carries none of them (absent, not zero), only the
/// `reason` and, when the solver reached a point, `closest_infeasible`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PostureResult {
    /// `optimal`, `acceptable`, `infeasible`, `iteration_limit`, `time_limit`, `cancelled`,
    /// `numerical_failure`, `saddle_point`.
    pub status: PostureStatus,
    /// Why no posture was found, in clinical terms (only when the status is not a success).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The predicted posture; `None` unless the status is a success.
    #[serde(flatten)]
    pub posture: Option<Posture>,
    /// The least-infeasible point of a failed solve with the limits it violates (only when the
    /// status is not a success and a start ran).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closest_infeasible: Option<ClosestInfeasible>,
    pub solver: SolverReport,
    /// Distinct local optima found by the starts, best first (the first is this result; empty
    /// when no posture was found).
    pub optima: Vec<Optimum>,
    /// The NLP point (variables and multipliers) of this result, to warm-start a neighbouring
    /// solve (`options.warm_start` of a posture job); only for a success.
    #[serde(
        rename = "warm_start",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    #[schema(ignore)]
    warm: Option<WarmStart>,
}

impl PostureResult {
    /// The posture found, or `None` for a result whose status is not a success.
    pub fn posture(&self) -> Option<&Posture> {
        self.posture.as_ref()
    }

    /// Whether a posture was found (`optimal` or `acceptable`).
    pub fn is_success(&self) -> bool {
        self.posture.is_some()
    }

    /// The NLP point of this result, to warm-start a neighbouring solve; `None` for a result
    /// without one (then use [`WarmStart::from_coordinates`]).
    pub fn warm_start(&self) -> Option<WarmStart> {
        self.warm.clone()
    }
}

pub(crate) fn deg(x: f64) -> f64 {
    x.to_degrees()
}

pub(crate) fn orthosis_name(o: &Orthosis) -> (&'static str, &'static str) {
    match o {
        Orthosis::None => ("none", "none"),
        Orthosis::RigidAfo { .. } => ("rigid_afo", "ankle"),
        Orthosis::AfoStops { .. } => ("afo_stops", "ankle"),
        Orthosis::AfoSpring { .. } => ("afo_spring", "ankle"),
        Orthosis::KneeLock { .. } => ("knee_lock", "knee"),
    }
}

pub(crate) const SIDE_NAME: [&str; 2] = ["right", "left"];
pub(crate) const SIDE_KEY: [&str; 2] = ["r", "l"];

/// A result without a posture: no start ran (a contradiction found before solving, or a
/// cancellation), so there is no point to report at all.
pub(crate) fn unsolved_result(
    status: PostureStatus,
    reason: String,
    clock: Instant,
) -> PostureResult {
    PostureResult {
        status,
        reason: Some(reason),
        posture: None,
        closest_infeasible: None,
        solver: SolverReport {
            iterations: 0,
            seconds: clock.elapsed().as_secs_f64(),
            kkt: None,
        },
        optima: vec![],
        warm: None,
    }
}

/// Builds the result of an NLP point: the posture for a success, otherwise no posture and the
/// point under `closest_infeasible` with the limits it violates.
pub(crate) fn build_result(p: &PostureProblem, sol: &Solution) -> PostureResult {
    let point = posture_at(p, &sol.x, sol.objective);
    let solver = SolverReport {
        iterations: sol.iterations,
        seconds: sol.seconds,
        kkt: Some(sol.kkt.max()),
    };
    if !sol.status.is_success() {
        return PostureResult {
            status: sol.status.into(),
            reason: None,
            posture: None,
            closest_infeasible: Some(ClosestInfeasible {
                violated_limits: crate::diagnosis::violated_limits(sol),
                posture: point,
            }),
            solver,
            optima: vec![],
            warm: None,
        };
    }
    PostureResult {
        status: sol.status.into(),
        reason: None,
        posture: Some(point),
        closest_infeasible: None,
        solver,
        optima: vec![],
        warm: Some(WarmStart {
            x: sol.x.clone(),
            constraint_multipliers: sol.constraint_multipliers.clone(),
            bound_multipliers: sol.bound_multipliers.clone(),
        }),
    }
}

/// The posture quantities at NLP point `x` with objective value `cost`.
pub(crate) fn posture_at(p: &PostureProblem, x: &[f64], cost: f64) -> Posture {
    let m = &p.model;
    let bw = m.body_weight;
    let mut q = [0.0; 21];
    q.copy_from_slice(&x[..21]);

    let mut coordinates_deg = BTreeMap::new();
    let mut coordinates_m = BTreeMap::new();
    for (i, name) in COORDINATES.iter().enumerate() {
        if is_translation(i) {
            coordinates_m.insert(name.to_string(), q[i]);
        } else {
            coordinates_deg.insert(name.to_string(), deg(q[i]));
        }
    }
    let poses = geometry::poses(m, &q);

    let mut activations = BTreeMap::new();
    for s in 0..2 {
        for g in 0..N_GROUPS {
            activations.insert(
                format!("{}_{}", GROUP_KEYS[g], SIDE_KEY[s]),
                x[var::A + N_GROUPS * s + g],
            );
        }
    }
    for (k, (name, ..)) in TRUNK_GROUPS.iter().enumerate() {
        activations.insert(name.to_string(), x[var::T + k]);
    }

    let moments = joint_moments(p, x);
    let mut joint_moments_nm = BTreeMap::new();
    for i in 6..21 {
        let (mu, pa, or) = moments[i - 6];
        joint_moments_nm.insert(
            COORDINATES[i].to_string(),
            MomentsBySource {
                muscle: mu,
                passive: pa,
                orthosis: or,
            },
        );
    }

    // Contacts in ground.
    let mut sides = Vec::new();
    let mut reactions = Vec::new();
    let mut floor_pts = Vec::new();
    for s in 0..2 {
        let leg = &m.legs[s];
        let sole = geometry::sole_frame(m, &poses, s);
        let mut contact_points = Vec::new();
        let mut total = [0.0; 3];
        let (mut cop, mut fn_sum) = ([0.0; 3], 0.0);
        for i in 0..4 {
            let base = var::F + 12 * s + 3 * i;
            let fl = [x[base] * bw, x[base + 1] * bw, x[base + 2] * bw];
            let fg = sole.r.mul_c(fl).re();
            let pos = sole.point_c(leg.contacts[i]).re();
            for k in 0..3 {
                total[k] += fg[k];
                cop[k] += fl[1].max(0.0) * pos[k];
            }
            fn_sum += fl[1].max(0.0);
            floor_pts.push([pos[0], pos[2]]);
            contact_points.push(ContactPoint {
                position_m: pos,
                force_n: fg,
            });
        }
        if fn_sum > 1e-9 {
            cop = cop.map(|c| c / fn_sum);
        } else {
            cop = sole.point_c([0.5 * leg.contacts[2][0], 0.0, 0.0]).re();
        }
        reactions.push(FootReaction {
            force_n: total,
            cop_m: cop,
        });

        let calcn = &poses[leg_body(s, 3)].frame;
        let back = sole.point_c([0.0, 0.0, 0.0]).re();
        let toe = calcn.point_c(leg.toe_tip).re();
        let heel_lift_mm = leg.heel_lift * 1000.0;
        let c = &leg.contacts;
        let outline_local = [
            c[0],
            c[1],
            c[3],
            // The toe tip on the foot's long axis (through the heel midpoint), so that the
            // drawn heel-to-toe line shows the foot progression angle.
            [
                leg.toe_tip[0] - leg.sole_origin[0],
                0.0,
                0.5 * (c[0][2] + c[1][2]),
            ],
            c[2],
        ];
        let sole_outline: Vec<[f64; 3]> = outline_local
            .iter()
            .map(|l| sole.point_c(*l).re())
            .collect();
        let support_surface = if leg.heel_lift > 0.0 {
            // The wedge: its top face is the sole plane from the heel to the ball, its bottom on
            // the floor.
            let heel_m = sole.point_c([-0.03 * leg.foot / 0.26, 0.0, 0.0]).re();
            let ball = sole.point_c([0.5 * (c[2][0] + c[3][0]), 0.0, 0.0]).re();
            vec![
                heel_m,
                ball,
                [ball[0], 0.0, ball[2]],
                [heel_m[0], 0.0, heel_m[2]],
            ]
        } else {
            vec![]
        };
        let fwd = sole.r.col(0).re();
        let heading = deg((-fwd[2]).atan2(fwd[0]));
        let toe_out_deg = if s == 0 { -heading } else { heading };
        let (kind, joint) = orthosis_name(&m.orthoses[s]);
        sides.push(SideGeometry {
            hip: poses[leg_body(s, 0)].joint_centre.re(),
            knee: poses[leg_body(s, 1)].joint_centre.re(),
            ankle: poses[leg_body(s, 2)].joint_centre.re(),
            heel: back,
            mtp: calcn.point_c(leg.mtp).re(),
            toe,
            sole_outline,
            contact_points,
            support_surface,
            heel_lift_mm,
            toe_out_deg,
            orthosis: OrthosisGeometry {
                kind: kind.into(),
                joint: joint.into(),
                moment_nm: x[var::ORTH + s] * bw,
            },
        });
    }
    let com = geometry::centre_of_mass(m, &q);
    let hull = convex_hull(floor_pts);
    let bos_margin_m = inside_distance(&hull, [com[0], com[2]]);

    // Clinical angles.
    let torso = &poses[geometry::TORSO].frame;
    let up = torso.r.col(1).re();
    let mut sva = [0.0; 2];
    for s in 0..2 {
        let sole = geometry::sole_frame(m, &poses, s);
        let f = sole.r.col(0).re();
        let (fx, fz) = (f[0], f[2]);
        let n = (fx * fx + fz * fz).sqrt();
        let knee = poses[leg_body(s, 1)].joint_centre.re();
        let ankle = poses[leg_body(s, 2)].joint_centre.re();
        let d = [knee[0] - ankle[0], knee[1] - ankle[1], knee[2] - ankle[2]];
        let forward = (d[0] * fx + d[2] * fz) / n;
        sva[s] = deg(forward.atan2(d[1]));
    }
    let clinical = ClinicalAngles {
        knee_flexion_r: -deg(q[9]),
        knee_flexion_l: -deg(q[15]),
        hip_flexion_r: deg(q[6]),
        hip_flexion_l: deg(q[12]),
        ankle_dorsiflexion_r: deg(q[10]),
        ankle_dorsiflexion_l: deg(q[16]),
        pelvic_tilt: geometry::gait_lab_pelvic_tilt(&poses[geometry::PELVIS].frame),
        pelvic_obliquity: -deg(q[1]),
        trunk_inclination: deg(up[0].atan2(up[1])),
        shank_to_vertical_r: sva[0],
        shank_to_vertical_l: sva[1],
        hip_adduction_r: deg(q[7]),
        hip_adduction_l: deg(q[13]),
        hip_rotation_r: deg(q[8]),
        hip_rotation_l: deg(q[14]),
        pelvic_rotation: deg(q[2]),
        trunk_lateral_bending: deg(up[2].atan2(up[1])),
        foot_progression_r: sides[0].toe_out_deg,
        foot_progression_l: sides[1].toe_out_deg,
    };
    let (ankle_r, ankle_l) = (sides[0].ankle, sides[1].ankle);

    let sides: [SideGeometry; 2] = [sides[0].clone(), sides[1].clone()];
    let geometry = Geometry {
        pelvis: poses[geometry::PELVIS].frame.p.re(),
        lumbar: poses[geometry::TORSO].joint_centre.re(),
        head_top: torso.point_c(m.head_top).re(),
        r: sides[0].clone(),
        l: sides[1].clone(),
        com,
        base_of_support: hull.iter().map(|p| [p[0], 0.0, p[1]]).collect(),
    };
    Posture {
        coordinates_deg,
        coordinates_m,
        clinical_angles_deg: clinical,
        stance_width_m: ankle_r[2] - ankle_l[2],
        foot_offset_m: ankle_r[0] - ankle_l[0],
        activations,
        joint_moments_nm,
        ground_reaction: GroundReaction {
            r: reactions[0].clone(),
            l: reactions[1].clone(),
        },
        body_weight_n: bw,
        com_m: com,
        bos_margin_m,
        cost,
        geometry,
        limits: Vec::new(),
    }
}

/// (muscle, passive, orthosis) moments in N m about coordinates 6..21 at the NLP point `x`.
fn joint_moments(p: &PostureProblem, x: &[f64]) -> Vec<(f64, f64, f64)> {
    let m = &p.model;
    let mut out = vec![(0.0, 0.0, 0.0); 15];
    for s in 0..2 {
        for (ci, c) in m.curves().iter().enumerate() {
            let i = leg_start(s) + c.coord as usize;
            let other = c
                .other()
                .map(|o| x[leg_start(s) + o as usize])
                .unwrap_or(0.0);
            out[i - 6].0 +=
                x[var::A + N_GROUPS * s + c.group] * m.muscle_capacity(s, ci, x[i], other);
        }
        let j = match m.orthoses[s] {
            Orthosis::KneeLock { .. } => leg_coordinate(s, LegCoord::Knee),
            _ => leg_coordinate(s, LegCoord::Ankle),
        };
        out[j - 6].2 += x[var::ORTH + s] * m.body_weight;
        let st = leg_coordinate(s, LegCoord::Subtalar);
        out[st - 6].2 -= subtalar_orthosis_stiffness(&m.orthoses[s]) * x[st];
    }
    for (k, (_, lc, sign, max)) in TRUNK_GROUPS.iter().enumerate() {
        out[LUMBAR + lc - 6].0 += x[var::T + k] * sign * max * m.moment_scale;
    }
    let mut q = [0.0; 21];
    q.copy_from_slice(&x[..21]);
    for i in 6..21 {
        out[i - 6].1 = m.passive_moment(i, &q);
    }
    out
}
