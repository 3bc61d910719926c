//! The patient assessment: what a clinic measures and the posture model reads.
//!
//! JSON names and meaning are the contract of issue 4 item 2 (and DESIGN.md "The posture
//! model"). Every field except `anthropometry.mass_kg` and `anthropometry.height_m` is optional
//! and defaults to a typical adult with normal strength and normal passive range of motion.
//! Unknown fields are rejected (`deny_unknown_fields`) so that a misspelt field is an error, not a
//! silently ignored value. [`Assessment::validate`] range-checks every number and names the field
//! (as a JSON path) and the limit it broke.
//!
//! # Angle conventions
//! Passive range of motion is given in *clinical notation*: every `*_max` is the largest angle the
//! examiner can move the joint to in the named direction, measured from anatomical neutral, in
//! degrees. Normal joints have positive maxima. A **negative maximum means the joint cannot reach
//! neutral** in that direction: `knee_extension_max: -20` is a 20 deg knee flexion contracture
//! (the knee cannot straighten beyond 20 deg of flexion), `ankle_dorsiflexion_max: -10` an equinus
//! contracture (the ankle stays at least 10 deg plantarflexed). The model turns the maxima into
//! bounds on the gait2392 coordinates, with passive stiffness rising near them.
//!
//! Orthosis angles of the ankle follow `ankle_angle` (dorsiflexion positive); the knee lock angle
//! is a clinical knee flexion angle (flexion positive, 0 = straight).
//!
//! # Manual muscle test grades
//! A strength value is either a bare Medical Research Council / Kendall manual muscle test (MMT)
//! grade 0-5 (fractions allowed for the `+`/`-` grades, e.g. 4.3 for 4+, 3.7 for 4-) or
//! `{"percent": P}`, a percent of normal strength (100 = normal). The grade is turned into a
//! strength factor (the fraction of the gait2392 maximum moment the group can produce) by
//! [`grade_to_strength_factor`]:
//!
//! | grade | 0 | 1 | 2 | 3 | 4 | 5 |
//! | --- | --- | --- | --- | --- | --- | --- |
//! | factor | 0 | 0.01 | 0.03 | 0.10 | 0.40 | 1.00 |
//!
//! linearly interpolated between integer grades (the plantarflexors use the heel-raise scale
//! by default, below). Source: the grade 3 anchor (moving the limb
//! against gravity only) and the grade 4 anchor follow Dvir Z., "Grade 4 in manual muscle testing:
//! the problem with submaximal strength assessment", Clinical Rehabilitation 11:36-41, 1997, who
//! found the antigravity moment (grade 3) to be 5-10 % of maximal strength at the knee and 4-65 %
//! at the hip, and grade 4 to cover muscles producing as little as 10-40 % of maximal strength;
//! Beasley W.C., "Quantitative muscle testing", Arch Phys Med Rehabil 42:398-425, 1961, found that
//! MMT detected knee extensor weakness only beyond about 50 % loss, which puts a grade 4 below
//! half of normal. Grades 1 and 2 (trace, gravity eliminated) produce moments that are negligible
//! against body weight. The mapping is coarse by nature; when a dynamometer value exists, give it
//! as `{"percent": P}`.
//!
//! Plantarflexion is graded differently in the clinic: Daniels and Worthingham (Hislop, Avers
//! and Brown 2014) grade it by standing single-limb heel raises, grade 3 being one full raise,
//! i.e. the whole body held on the forefoot. With `strength.plantarflexion_grading.scale:
//! "heel_raise"` (the default) a plantarflexion grade uses the grade-3 anchor computed from the
//! heel-raise moment ([`crate::grading`]; 0.433 of normal for the default full raise of 25
//! deg) and grade 4 halfway to normal; `"generic"` uses the table above for plantarflexion too.
//!
//! A muscle function is mapped onto the muscle groups of Table 2.1 of the thesis that serve it.
//! A group's capacity about each coordinate it crosses uses the strength of the function it
//! serves *there* ([`curve_function`]): the gastrocnemius uses plantarflexion at the ankle and
//! knee flexion at the knee, the hamstrings hip extension at the hip and knee flexion at the knee.
//! (A mean over all of a group's functions would leave a plantarflexor-weak gastrocnemius with
//! half its ankle strength.) At the subtalar joint an everting moment serves `eversion` (the
//! peronei, group 16); an inverting moment has no function of its own in the assessment and uses
//! the function the group serves at the ankle (tibialis posterior with the plantarflexors,
//! tibialis anterior with the dorsiflexors). [`Strength::group_factor`]
//! (the mean over [`group_functions`]) is kept only to name very weak groups in diagnoses.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A range-check failure: which field (a JSON path) and which limit it broke.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct FieldError {
    /// JSON path of the offending field, e.g. `rom_deg.right.knee_extension_max`.
    pub field: String,
    /// What is wrong, naming the limit (e.g. "must be between -90 and 10 deg, got 25").
    pub message: String,
}

impl FieldError {
    fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        FieldError {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// A patient assessment: anthropometry, strength, passive range of motion, orthoses, heel lifts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "anthropometry": {"mass_kg": 75.0, "height_m": 1.78,
        "segment_lengths_m": {"shank_r": 0.43}, "leg_length_difference_mm": -10.0},
    "strength": {
        "right": {"dorsiflexion": 5, "plantarflexion": {"percent": 60}, "knee_extension": 4},
        "left": {"hip_abduction": 4.3}
    },
    "rom_deg": {"right": {"knee_extension_max": -5}, "left": {"ankle_dorsiflexion_max": 10}},
    "orthoses": {"right": {"type": "rigid_afo", "angle_deg": 5}, "left": {"type": "none"}},
    "heel_lift_mm": {"right": 0, "left": 10}
}))]
pub struct Assessment {
    /// Body mass, height and (optionally) measured segment lengths and leg-length difference.
    pub anthropometry: Anthropometry,
    /// Muscle strength per side and muscle function (default: normal, grade 5, everywhere).
    #[serde(default)]
    pub strength: StrengthSides,
    /// Passive range of motion per side, clinical notation, degrees (default: typical adult).
    #[serde(default)]
    pub rom_deg: RomSides,
    /// Orthosis per side (default: none).
    #[serde(default)]
    pub orthoses: OrthosisSides,
    /// Heel lift (wedge in the shoe) per side, millimetres (default: 0).
    #[serde(default)]
    pub heel_lift_mm: HeelLifts,
    /// Foot placement measured in the standing trial (default: the preferred stance of McIlroy
    /// and Maki 1997, 17 cm between the heel centres and 7 deg toe-out per foot; the solve option
    /// `free_feet` lets the model choose).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stance: Option<Stance>,
}

/// Body size. Segment geometry and masses are scaled from gait2392 (height for lengths, mass for
/// masses) unless a measured length overrides them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Anthropometry {
    /// Body mass, kg, 10 to 250.
    pub mass_kg: f64,
    /// Standing height (floor to top of head, barefoot), m, 0.8 to 2.3.
    pub height_m: f64,
    /// Measured segment lengths, m; each missing one is scaled from height.
    #[serde(default)]
    pub segment_lengths_m: SegmentLengths,
    /// Leg-length difference, mm, right minus left (positive: right leg longer), -80 to 80.
    /// The shank of the shorter leg is shortened by this amount (applied after measured lengths).
    /// Default 0.
    #[serde(default)]
    pub leg_length_difference_mm: f64,
}

/// Measured segment lengths in metres. Each must lie within 0.7 to 1.3 times the value scaled
/// from height (gait2392 proportions), otherwise it is more likely a typing error than a body.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SegmentLengths {
    /// Right thigh: hip joint centre to knee joint centre, m.
    pub thigh_r: Option<f64>,
    /// Left thigh: hip joint centre to knee joint centre, m.
    pub thigh_l: Option<f64>,
    /// Right shank: knee joint centre to ankle joint centre (malleoli), m.
    pub shank_r: Option<f64>,
    /// Left shank: knee joint centre to ankle joint centre (malleoli), m.
    pub shank_l: Option<f64>,
    /// Right foot: heel to tip of the longest toe, m.
    pub foot_r: Option<f64>,
    /// Left foot: heel to tip of the longest toe, m.
    pub foot_l: Option<f64>,
    /// Distance between the two hip joint centres, m.
    pub pelvis_width: Option<f64>,
    /// Trunk: lumbar joint (L5/S1) to top of head, m.
    pub trunk: Option<f64>,
}

/// Strength per side.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StrengthSides {
    /// Right side.
    #[serde(default)]
    pub right: Strength,
    /// Left side.
    #[serde(default)]
    pub left: Strength,
    /// Which scale the plantarflexion grades are on (default: the heel-raise scale of Daniels
    /// and Worthingham).
    #[serde(default)]
    pub plantarflexion_grading: PlantarflexionGrading,
}

impl StrengthSides {
    /// The strength factor of function `f` on side `side` (0 right, 1 left): a percent as
    /// given; a grade by the generic table, except plantarflexion on the heel-raise scale
    /// ([`crate::grading`]).
    pub fn factor(&self, side: usize, f: Function) -> f64 {
        let v = [&self.right, &self.left][side].get(f);
        match (f, v, self.plantarflexion_grading.scale) {
            (Function::Plantarflexion, StrengthValue::Grade(g), PlantarflexionScale::HeelRaise) => {
                crate::grading::heel_raise_grade_to_strength_factor(
                    g,
                    self.plantarflexion_grading.full_raise_plantarflexion_deg,
                )
            }
            _ => v.factor(),
        }
    }

    /// Strength factor of muscle group `group` (1-16) on side `side`: the mean of the factors
    /// of the functions it serves (used only to name very weak groups in diagnoses).
    pub fn group_factor(&self, side: usize, group: usize) -> f64 {
        let functions = group_functions(group);
        functions.iter().map(|f| self.factor(side, *f)).sum::<f64>() / functions.len() as f64
    }
}

/// The scale of the plantarflexion grades.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlantarflexionScale {
    /// Daniels and Worthingham's standing heel raises (Hislop, Avers and Brown 2014): grade 3 =
    /// one full single-limb heel raise (the moment it needs sets grade 3).
    #[default]
    HeelRaise,
    /// The generic table of the other functions (grade 3 = against gravity only, 10 %).
    Generic,
}

/// How the plantarflexion grades were taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PlantarflexionGrading {
    /// `heel_raise` (default) or `generic`.
    pub scale: PlantarflexionScale,
    /// Ankle plantarflexion at the top of a full heel raise, deg, 10 to 40, default 25 (the
    /// grading text says "full range"; the 25 deg are our choice: README, posture model).
    pub full_raise_plantarflexion_deg: f64,
}

impl Default for PlantarflexionGrading {
    fn default() -> Self {
        PlantarflexionGrading {
            scale: PlantarflexionScale::HeelRaise,
            full_raise_plantarflexion_deg: crate::grading::DEFAULT_FULL_RAISE_PLANTARFLEXION_DEG,
        }
    }
}

/// One strength value: an MMT grade or a percent of normal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum StrengthValue {
    /// Manual muscle test grade 0 (no contraction) to 5 (normal); fractions allowed (4.3 = 4+).
    Grade(f64),
    /// Percent of normal strength, 0 to 200 (e.g. from a dynamometer against norms).
    Percent(Percent),
}

/// A strength given as percent of normal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Percent {
    /// Percent of normal strength, 0 to 200.
    pub percent: f64,
}

impl Default for StrengthValue {
    fn default() -> Self {
        StrengthValue::Grade(5.0)
    }
}

impl StrengthValue {
    /// The strength factor: the fraction of the gait2392 (normal adult) maximum moment.
    pub fn factor(&self) -> f64 {
        match *self {
            StrengthValue::Grade(g) => grade_to_strength_factor(g),
            StrengthValue::Percent(Percent { percent }) => percent / 100.0,
        }
    }
}

/// MMT grade (0-5, fractions interpolated linearly) to strength factor; see the module docs for
/// the table and its sources (Dvir 1997; Beasley 1961).
pub fn grade_to_strength_factor(grade: f64) -> f64 {
    interpolate_grade(&[0.0, 0.01, 0.03, 0.10, 0.40, 1.0], grade)
}

/// The strength factor of `grade` (0-5, validated) from the factors of the whole grades 0-5,
/// linearly between them.
pub fn interpolate_grade(factors: &[f64; 6], grade: f64) -> f64 {
    let g = grade.clamp(0.0, 5.0);
    let i = (g.floor() as usize).min(4);
    let t = g - i as f64;
    factors[i] + t * (factors[i + 1] - factors[i])
}

/// Strength of the ten muscle functions of one side (each an MMT grade or `{"percent": P}`;
/// default grade 5).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Strength {
    /// Ankle dorsiflexion (group 1: tibialis anterior, peroneus tertius, toe extensors).
    #[serde(default)]
    pub dorsiflexion: StrengthValue,
    /// Ankle plantarflexion (groups 2, 3 and 16: gastrocnemius, soleus and the other
    /// plantarflexors, peronei). A grade is on the heel-raise scale by default
    /// (`plantarflexion_grading`).
    #[serde(default)]
    pub plantarflexion: StrengthValue,
    /// Knee flexion (groups 2, 4, 14: gastrocnemius, hamstrings, biceps femoris short head).
    #[serde(default)]
    pub knee_flexion: StrengthValue,
    /// Knee extension (groups 6, 7: rectus femoris, vasti).
    #[serde(default)]
    pub knee_extension: StrengthValue,
    /// Hip flexion (groups 6, 8, 9, 15: rectus femoris, adductors, gluteus medius/minimus
    /// anterior with sartorius and tensor fasciae latae, iliopsoas).
    #[serde(default)]
    pub hip_flexion: StrengthValue,
    /// Hip extension (groups 4, 5, 10, 11: hamstrings, gluteus maximus, adductor magnus,
    /// posterior gluteus medius/minimus).
    #[serde(default)]
    pub hip_extension: StrengthValue,
    /// Hip abduction (groups 9, 11, 12).
    #[serde(default)]
    pub hip_abduction: StrengthValue,
    /// Hip adduction (groups 4, 8, 10, 15).
    #[serde(default)]
    pub hip_adduction: StrengthValue,
    /// Hip internal rotation (group 9).
    #[serde(default)]
    pub hip_internal_rotation: StrengthValue,
    /// Hip external rotation (groups 13, 15: quadratus femoris and gemelli, iliopsoas).
    #[serde(default)]
    pub hip_external_rotation: StrengthValue,
    /// Subtalar eversion (group 16: peroneus brevis and longus).
    #[serde(default)]
    pub eversion: StrengthValue,
}

/// The eleven muscle functions of [`Strength`], in a fixed order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    Dorsiflexion,
    Plantarflexion,
    KneeFlexion,
    KneeExtension,
    HipFlexion,
    HipExtension,
    HipAbduction,
    HipAdduction,
    HipInternalRotation,
    HipExternalRotation,
    Eversion,
}

impl Strength {
    /// The value for one function.
    pub fn get(&self, f: Function) -> StrengthValue {
        match f {
            Function::Dorsiflexion => self.dorsiflexion,
            Function::Plantarflexion => self.plantarflexion,
            Function::KneeFlexion => self.knee_flexion,
            Function::KneeExtension => self.knee_extension,
            Function::HipFlexion => self.hip_flexion,
            Function::HipExtension => self.hip_extension,
            Function::HipAbduction => self.hip_abduction,
            Function::HipAdduction => self.hip_adduction,
            Function::HipInternalRotation => self.hip_internal_rotation,
            Function::HipExternalRotation => self.hip_external_rotation,
            Function::Eversion => self.eversion,
        }
    }

    fn fields(&self) -> [(&'static str, StrengthValue); 11] {
        [
            ("dorsiflexion", self.dorsiflexion),
            ("plantarflexion", self.plantarflexion),
            ("knee_flexion", self.knee_flexion),
            ("knee_extension", self.knee_extension),
            ("hip_flexion", self.hip_flexion),
            ("hip_extension", self.hip_extension),
            ("hip_abduction", self.hip_abduction),
            ("hip_adduction", self.hip_adduction),
            ("hip_internal_rotation", self.hip_internal_rotation),
            ("hip_external_rotation", self.hip_external_rotation),
            ("eversion", self.eversion),
        ]
    }
}

/// The function a group's moment about leg coordinate `coord` serves, from the sign of that
/// moment (gait2392 signs: + hip flexion, adduction, internal rotation, knee extension, ankle
/// dorsiflexion, subtalar inversion). At the subtalar joint an everting moment serves eversion;
/// an inverting one the function of the group's ankle moment of sign `ankle_sign` (see the
/// module docs; `None` if the group does not cross the ankle).
pub fn curve_function(
    coord: crate::curves::LegCoord,
    sign: f64,
    ankle_sign: Option<f64>,
) -> Function {
    use crate::curves::LegCoord as C;
    use Function::*;
    let pos = sign > 0.0;
    match coord {
        C::HipFlexion => [HipExtension, HipFlexion][pos as usize],
        C::HipAdduction => [HipAbduction, HipAdduction][pos as usize],
        C::HipRotation => [HipExternalRotation, HipInternalRotation][pos as usize],
        C::Knee => [KneeFlexion, KneeExtension][pos as usize],
        C::Ankle => [Plantarflexion, Dorsiflexion][pos as usize],
        C::Subtalar if !pos => Eversion,
        C::Subtalar => match ankle_sign {
            Some(a) => curve_function(C::Ankle, a, None),
            None => [Plantarflexion, Dorsiflexion][pos as usize],
        },
    }
}

/// The muscle functions each of the 16 groups serves, from Table 2.1 of the thesis (group 3
/// without the peronei; group 16, the peronei, plantarflex and evert).
pub fn group_functions(group: usize) -> &'static [Function] {
    use Function::*;
    match group {
        1 => &[Dorsiflexion],
        2 => &[Plantarflexion, KneeFlexion],
        3 => &[Plantarflexion],
        4 => &[KneeFlexion, HipExtension, HipAdduction],
        5 => &[HipExtension],
        6 => &[KneeExtension, HipFlexion],
        7 => &[KneeExtension],
        8 => &[HipFlexion, HipAdduction],
        9 => &[HipFlexion, HipAbduction, HipInternalRotation],
        10 => &[HipExtension, HipAdduction],
        11 => &[HipExtension, HipAbduction],
        12 => &[HipAbduction],
        13 => &[HipExternalRotation],
        14 => &[KneeFlexion],
        15 => &[HipFlexion, HipAdduction, HipExternalRotation],
        16 => &[Plantarflexion, Eversion],
        _ => panic!("muscle group {group} does not exist (1-16)"),
    }
}

/// Passive range of motion per side.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RomSides {
    /// Right side.
    #[serde(default)]
    pub right: RangeOfMotion,
    /// Left side.
    #[serde(default)]
    pub left: RangeOfMotion,
}

/// Passive range of motion of one leg in clinical notation (degrees from anatomical neutral in
/// the named direction; negative = the joint cannot reach neutral, i.e. a contracture). The
/// allowed ranges are those covered by the gait2392 muscle data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RangeOfMotion {
    /// Hip flexion maximum, deg, -20 to 120, default 120. Bound: `hip_flexion <= max`.
    pub hip_flexion_max: f64,
    /// Hip extension maximum, deg, -60 to 30, default 20. Negative: hip flexion contracture
    /// (`-15`: the hip cannot extend beyond 15 deg of flexion). Bound: `hip_flexion >= -max`.
    pub hip_extension_max: f64,
    /// Hip abduction maximum, deg, -20 to 50, default 45. Negative: adduction contracture.
    /// Bound: `hip_adduction >= -max`.
    pub hip_abduction_max: f64,
    /// Hip adduction maximum, deg, -30 to 30, default 30. Negative: abduction contracture.
    /// Bound: `hip_adduction <= max`.
    pub hip_adduction_max: f64,
    /// Hip internal rotation maximum, deg, -30 to 40, default 40. Negative: external rotation
    /// contracture. Bound: `hip_rotation <= max`.
    pub hip_internal_rotation_max: f64,
    /// Hip external rotation maximum, deg, -30 to 40, default 40. Negative: internal rotation
    /// contracture. Bound: `hip_rotation >= -max`.
    pub hip_external_rotation_max: f64,
    /// Knee flexion maximum, deg, -5 to 120, default 120. Bound: `knee_angle >= -max`.
    pub knee_flexion_max: f64,
    /// Knee extension maximum, deg, -90 to 10, default 5 (healthy adults reach 0-10 deg of
    /// hyperextension passively; with 0 the passive end-of-range moment would act on a straight
    /// knee). Negative: knee flexion
    /// contracture (`-20`: the knee cannot straighten beyond 20 deg of flexion); positive:
    /// hyperextension. Bound: `knee_angle <= max`.
    pub knee_extension_max: f64,
    /// Ankle dorsiflexion maximum, deg, -35 to 30, default 20. Negative: equinus (plantarflexion)
    /// contracture. Bound: `ankle_angle <= max`.
    pub ankle_dorsiflexion_max: f64,
    /// Ankle plantarflexion maximum, deg, -25 to 40, default 40. Negative: dorsiflexion
    /// contracture (calcaneus). Bound: `ankle_angle >= -max`.
    pub ankle_plantarflexion_max: f64,
    /// Subtalar inversion maximum, deg, -15 to 20, default 20. Negative: eversion (valgus)
    /// contracture. Bound: `subtalar_angle <= max`.
    pub subtalar_inversion_max: f64,
    /// Subtalar eversion maximum, deg, -15 to 20, default 10. Negative: inversion (varus)
    /// contracture. Bound: `subtalar_angle >= -max`.
    pub subtalar_eversion_max: f64,
}

impl Default for RangeOfMotion {
    fn default() -> Self {
        RangeOfMotion {
            hip_flexion_max: 120.0,
            hip_extension_max: 20.0,
            hip_abduction_max: 45.0,
            hip_adduction_max: 30.0,
            hip_internal_rotation_max: 40.0,
            hip_external_rotation_max: 40.0,
            knee_flexion_max: 120.0,
            knee_extension_max: 5.0,
            ankle_dorsiflexion_max: 20.0,
            ankle_plantarflexion_max: 40.0,
            subtalar_inversion_max: 20.0,
            subtalar_eversion_max: 10.0,
        }
    }
}

/// Validation ranges of [`RangeOfMotion`]: (name, min, max).
const ROM_LIMITS: [(&str, f64, f64); 12] = [
    ("hip_flexion_max", -20.0, 120.0),
    ("hip_extension_max", -60.0, 30.0),
    ("hip_abduction_max", -20.0, 50.0),
    ("hip_adduction_max", -30.0, 30.0),
    ("hip_internal_rotation_max", -30.0, 40.0),
    ("hip_external_rotation_max", -30.0, 40.0),
    ("knee_flexion_max", -5.0, 120.0),
    ("knee_extension_max", -90.0, 10.0),
    ("ankle_dorsiflexion_max", -35.0, 30.0),
    ("ankle_plantarflexion_max", -25.0, 40.0),
    ("subtalar_inversion_max", -15.0, 20.0),
    ("subtalar_eversion_max", -15.0, 20.0),
];

/// Smallest passive range (deg) a joint may have: sum of the two opposite maxima.
pub const MIN_ROM_WIDTH_DEG: f64 = 2.0;

impl RangeOfMotion {
    fn values(&self) -> [f64; 12] {
        [
            self.hip_flexion_max,
            self.hip_extension_max,
            self.hip_abduction_max,
            self.hip_adduction_max,
            self.hip_internal_rotation_max,
            self.hip_external_rotation_max,
            self.knee_flexion_max,
            self.knee_extension_max,
            self.ankle_dorsiflexion_max,
            self.ankle_plantarflexion_max,
            self.subtalar_inversion_max,
            self.subtalar_eversion_max,
        ]
    }

    /// Bounds (lower, upper) in degrees on the gait2392 coordinates, in the order hip_flexion,
    /// hip_adduction, hip_rotation, knee_angle, ankle_angle, subtalar_angle.
    pub fn coordinate_bounds_deg(&self) -> [(f64, f64); 6] {
        [
            (-self.hip_extension_max, self.hip_flexion_max),
            (-self.hip_abduction_max, self.hip_adduction_max),
            (
                -self.hip_external_rotation_max,
                self.hip_internal_rotation_max,
            ),
            (-self.knee_flexion_max, self.knee_extension_max),
            (-self.ankle_plantarflexion_max, self.ankle_dorsiflexion_max),
            (-self.subtalar_eversion_max, self.subtalar_inversion_max),
        ]
    }
}

/// Orthosis per side.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OrthosisSides {
    /// Right side.
    #[serde(default)]
    pub right: Orthosis,
    /// Left side.
    #[serde(default)]
    pub left: Orthosis,
}

/// An orthosis, tagged by `type`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Orthosis {
    /// No orthosis.
    #[default]
    None,
    /// Solid ankle-foot orthosis set at `angle_deg`. No AFO is infinitely stiff: it acts as a
    /// torsion spring about the ankle, `-stiffness (ankle_angle - angle)`, and holds the subtalar
    /// joint at neutral with a frontal-plane spring (see [`AFO_STIFFNESS_NM_PER_DEG`]).
    RigidAfo {
        /// Ankle angle held, deg, dorsiflexion positive (`ankle_angle`), -30 to 30.
        angle_deg: f64,
        /// Sagittal stiffness, N m per deg, 0.5 to 50 (default [`AFO_STIFFNESS_NM_PER_DEG`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        stiffness_nm_per_deg: Option<f64>,
        /// Frontal-plane (subtalar) stiffness, N m per deg, 0 to 20 (default
        /// [`AFO_SUBTALAR_STIFFNESS_NM_PER_DEG`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        subtalar_stiffness_nm_per_deg: Option<f64>,
    },
    /// Articulated AFO with motion stops; the ankle moves freely between them. A stop is a stiff
    /// spring (see `orthosis` module docs). A missing stop is absent.
    AfoStops {
        /// Plantarflexion stop: the lowest ankle angle allowed, deg, dorsiflexion positive,
        /// -30 to 30 (e.g. 0: no plantarflexion beyond neutral; -10: 10 deg plantarflexion).
        #[serde(default)]
        plantarflexion_stop_deg: Option<f64>,
        /// Dorsiflexion stop: the highest ankle angle allowed, deg, dorsiflexion positive,
        /// -30 to 30; must exceed the plantarflexion stop by at least 1 deg.
        #[serde(default)]
        dorsiflexion_stop_deg: Option<f64>,
    },
    /// AFO with a torsion spring: moment `-stiffness * (ankle_angle - neutral)`.
    AfoSpring {
        /// Spring stiffness, N m per deg, 0 to 50.
        stiffness_nm_per_deg: f64,
        /// Ankle angle at which the spring is relaxed, deg, dorsiflexion positive, -30 to 30.
        neutral_deg: f64,
    },
    /// Knee orthosis locked at a knee flexion angle.
    KneeLock {
        /// Knee flexion held, deg, flexion positive (clinical; 0 = straight), -5 to 90.
        angle_deg: f64,
    },
}

/// Default sagittal stiffness of a solid (non-articulated) AFO, N m/deg. Bench tests of
/// commercial non-articulated AFOs measured 0.58 to 3.66 N m/deg (Shuman B.R., Russell Esposito
/// E., "Multiplanar stiffness of commercial carbon composite ankle-foot orthoses", J Biomech Eng
/// 144:011004, 2022, 13 AFOs); the default is a stiff one of that range. Solid polypropylene AFOs
/// vary with thickness and trimline (Kobayashi T., Leung A.K.L., Hutchins S.W., "Techniques to
/// measure rigidity of ankle-foot orthosis: a review", J Rehabil Res Dev 48:565-576, 2011): give
/// the measured value of the patient's AFO when known.
pub const AFO_STIFFNESS_NM_PER_DEG: f64 = 3.0;
/// Default frontal-plane stiffness of a solid AFO about the subtalar joint, N m/deg: Shuman and
/// Russell Esposito (2022) measured frontal-plane stiffnesses up to 0.71 N m/deg.
pub const AFO_SUBTALAR_STIFFNESS_NM_PER_DEG: f64 = 0.7;

impl Orthosis {
    /// A solid AFO at `angle_deg` with the default stiffnesses.
    pub fn rigid_afo(angle_deg: f64) -> Orthosis {
        Orthosis::RigidAfo {
            angle_deg,
            stiffness_nm_per_deg: None,
            subtalar_stiffness_nm_per_deg: None,
        }
    }
}

/// Where the feet stand, as measured in the clinic's standing trial. When absent, the model
/// chooses the placement (see the posture model docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Stance {
    /// Distance between the heel centres, sideways, m, 0.08 to 0.6.
    pub width_m: f64,
    /// Foot progression angle per side, deg, toe-out positive, -30 to 45.
    pub foot_progression_deg: FootProgression,
}

impl Stance {
    /// Preferred stance width between the heel centres, m: McIlroy W.E., Maki B.E., "Preferred
    /// placement of the feet during quiet stance: development of a standardized foot placement
    /// for balance testing", Clin Biomech 12:66-70, 1997, measured 17 cm ...
    pub const PREFERRED_WIDTH_M: f64 = 0.17;
    /// ... and 14 deg between the long axes of the feet, i.e. 7 deg toe-out per side.
    pub const PREFERRED_PROGRESSION_DEG: f64 = 7.0;

    /// The feet where adults place them when asked to stand at ease (McIlroy and Maki 1997):
    /// the stance of an assessment that gives none. A measured stance replaces it; without one
    /// the model does not predict foot placement (with free feet it is weakly determined: the
    /// cost changes little over widths of 8-40 cm and toe-out of -35 to +40 deg).
    pub fn preferred() -> Stance {
        Stance {
            width_m: Self::PREFERRED_WIDTH_M,
            foot_progression_deg: FootProgression {
                right: Self::PREFERRED_PROGRESSION_DEG,
                left: Self::PREFERRED_PROGRESSION_DEG,
            },
        }
    }
}

/// Foot progression angle per side (deg, toe-out positive).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FootProgression {
    pub right: f64,
    pub left: f64,
}

/// Heel lift per side.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct HeelLifts {
    /// Right heel lift, mm, 0 to 80: a wedge in the shoe, this high under the heel and zero
    /// under the metatarsal heads; it raises the heel and tilts the foot's support surface.
    #[serde(default)]
    pub right: f64,
    /// Left heel lift, mm, 0 to 80 (as `right`).
    #[serde(default)]
    pub left: f64,
}

/// Range checks.
fn check_range(field: &str, value: f64, min: f64, max: f64, unit: &str) -> Result<(), FieldError> {
    if !value.is_finite() {
        return Err(FieldError::new(
            field,
            format!("must be a finite number, got {value}"),
        ));
    }
    if value < min || value > max {
        return Err(FieldError::new(
            field,
            format!("must be between {min} and {max} {unit}, got {value}"),
        ));
    }
    Ok(())
}

/// Height-scaled default segment lengths (m) of gait2392, for validation and for the model.
pub mod reference {
    /// Standing height of the generic gait2392 subject the lengths below belong to, m.
    pub const HEIGHT_M: f64 = 1.80;
    /// Mass of the generic gait2392 subject, kg (sum of its bodies).
    pub const MASS_KG: f64 = 75.1646;
    /// Thigh (hip to knee centre), m (gait2392 femur).
    pub const THIGH_M: f64 = 0.3958;
    /// Shank (knee to ankle centre), m (gait2392 tibia).
    pub const SHANK_M: f64 = 0.43;
    /// Foot length (heel to toe tip), m.
    pub const FOOT_M: f64 = 0.26;
    /// Distance between the hip joint centres, m (2 x 0.0835).
    pub const PELVIS_WIDTH_M: f64 = 0.167;
    /// Lumbar joint to top of head, m.
    pub const TRUNK_M: f64 = 0.765;
}

impl Assessment {
    /// Checks every number against its documented range (and finiteness); the error names the
    /// field as a JSON path and the limit.
    pub fn validate(&self) -> Result<(), FieldError> {
        let a = &self.anthropometry;
        check_range("anthropometry.mass_kg", a.mass_kg, 10.0, 250.0, "kg")?;
        check_range("anthropometry.height_m", a.height_m, 0.8, 2.3, "m")?;
        let scale = a.height_m / reference::HEIGHT_M;
        let s = &a.segment_lengths_m;
        let lengths = [
            ("thigh_r", s.thigh_r, reference::THIGH_M),
            ("thigh_l", s.thigh_l, reference::THIGH_M),
            ("shank_r", s.shank_r, reference::SHANK_M),
            ("shank_l", s.shank_l, reference::SHANK_M),
            ("foot_r", s.foot_r, reference::FOOT_M),
            ("foot_l", s.foot_l, reference::FOOT_M),
            ("pelvis_width", s.pelvis_width, reference::PELVIS_WIDTH_M),
            ("trunk", s.trunk, reference::TRUNK_M),
        ];
        for (name, value, reference) in lengths {
            if let Some(v) = value {
                let nominal = reference * scale;
                let (lo, hi) = (0.7 * nominal, 1.3 * nominal);
                let field = format!("anthropometry.segment_lengths_m.{name}");
                if !v.is_finite() {
                    return Err(FieldError::new(
                        field,
                        format!("must be a finite number, got {v}"),
                    ));
                }
                if v < lo || v > hi {
                    return Err(FieldError::new(
                        field,
                        format!(
                            "must be between 0.7 and 1.3 times the value scaled from height \
                             ({lo:.3} to {hi:.3} m for height {} m), got {v}",
                            a.height_m
                        ),
                    ));
                }
            }
        }
        check_range(
            "anthropometry.leg_length_difference_mm",
            a.leg_length_difference_mm,
            -80.0,
            80.0,
            "mm",
        )?;

        for (side, strength) in [
            ("right", &self.strength.right),
            ("left", &self.strength.left),
        ] {
            for (name, value) in strength.fields() {
                match value {
                    StrengthValue::Grade(g) => check_range(
                        &format!("strength.{side}.{name}"),
                        g,
                        0.0,
                        5.0,
                        "(MMT grade)",
                    )?,
                    StrengthValue::Percent(Percent { percent }) => check_range(
                        &format!("strength.{side}.{name}.percent"),
                        percent,
                        0.0,
                        200.0,
                        "percent of normal",
                    )?,
                }
            }
        }
        check_range(
            "strength.plantarflexion_grading.full_raise_plantarflexion_deg",
            self.strength
                .plantarflexion_grading
                .full_raise_plantarflexion_deg,
            10.0,
            40.0,
            "deg",
        )?;

        for (side, rom) in [("right", &self.rom_deg.right), ("left", &self.rom_deg.left)] {
            for ((name, lo, hi), v) in ROM_LIMITS.iter().zip(rom.values()) {
                check_range(&format!("rom_deg.{side}.{name}"), v, *lo, *hi, "deg")?;
            }
            let pairs = [
                (
                    "hip_flexion_max",
                    "hip_extension_max",
                    rom.hip_flexion_max + rom.hip_extension_max,
                ),
                (
                    "hip_adduction_max",
                    "hip_abduction_max",
                    rom.hip_adduction_max + rom.hip_abduction_max,
                ),
                (
                    "hip_internal_rotation_max",
                    "hip_external_rotation_max",
                    rom.hip_internal_rotation_max + rom.hip_external_rotation_max,
                ),
                (
                    "knee_extension_max",
                    "knee_flexion_max",
                    rom.knee_extension_max + rom.knee_flexion_max,
                ),
                (
                    "ankle_dorsiflexion_max",
                    "ankle_plantarflexion_max",
                    rom.ankle_dorsiflexion_max + rom.ankle_plantarflexion_max,
                ),
                (
                    "subtalar_inversion_max",
                    "subtalar_eversion_max",
                    rom.subtalar_inversion_max + rom.subtalar_eversion_max,
                ),
            ];
            for (first, second, width) in pairs {
                if width < MIN_ROM_WIDTH_DEG {
                    return Err(FieldError::new(
                        format!("rom_deg.{side}.{first}"),
                        format!(
                            "{first} + {second} must be at least {MIN_ROM_WIDTH_DEG} deg (the \
                             passive range would be empty), got {width}"
                        ),
                    ));
                }
            }
        }

        for (side, o) in [
            ("right", &self.orthoses.right),
            ("left", &self.orthoses.left),
        ] {
            let p = format!("orthoses.{side}");
            match *o {
                Orthosis::None => {}
                Orthosis::RigidAfo {
                    angle_deg,
                    stiffness_nm_per_deg,
                    subtalar_stiffness_nm_per_deg,
                } => {
                    check_range(&format!("{p}.angle_deg"), angle_deg, -30.0, 30.0, "deg")?;
                    if let Some(k) = stiffness_nm_per_deg {
                        check_range(
                            &format!("{p}.stiffness_nm_per_deg"),
                            k,
                            0.5,
                            50.0,
                            "N m/deg",
                        )?;
                    }
                    if let Some(k) = subtalar_stiffness_nm_per_deg {
                        check_range(
                            &format!("{p}.subtalar_stiffness_nm_per_deg"),
                            k,
                            0.0,
                            20.0,
                            "N m/deg",
                        )?;
                    }
                }
                Orthosis::AfoStops {
                    plantarflexion_stop_deg,
                    dorsiflexion_stop_deg,
                } => {
                    if let Some(v) = plantarflexion_stop_deg {
                        check_range(
                            &format!("{p}.plantarflexion_stop_deg"),
                            v,
                            -30.0,
                            30.0,
                            "deg",
                        )?;
                    }
                    if let Some(v) = dorsiflexion_stop_deg {
                        check_range(&format!("{p}.dorsiflexion_stop_deg"), v, -30.0, 30.0, "deg")?;
                    }
                    if let (Some(pf), Some(df)) = (plantarflexion_stop_deg, dorsiflexion_stop_deg)
                        && df < pf + 1.0
                    {
                        return Err(FieldError::new(
                            format!("{p}.dorsiflexion_stop_deg"),
                            format!(
                                "must exceed plantarflexion_stop_deg ({pf}) by at least 1 deg, \
                                 got {df}"
                            ),
                        ));
                    }
                }
                Orthosis::AfoSpring {
                    stiffness_nm_per_deg,
                    neutral_deg,
                } => {
                    check_range(
                        &format!("{p}.stiffness_nm_per_deg"),
                        stiffness_nm_per_deg,
                        0.0,
                        50.0,
                        "N m/deg",
                    )?;
                    check_range(&format!("{p}.neutral_deg"), neutral_deg, -30.0, 30.0, "deg")?;
                }
                Orthosis::KneeLock { angle_deg } => {
                    check_range(&format!("{p}.angle_deg"), angle_deg, -5.0, 90.0, "deg")?
                }
            }
        }

        check_range(
            "heel_lift_mm.right",
            self.heel_lift_mm.right,
            0.0,
            80.0,
            "mm",
        )?;
        check_range("heel_lift_mm.left", self.heel_lift_mm.left, 0.0, 80.0, "mm")?;
        if let Some(st) = &self.stance {
            check_range("stance.width_m", st.width_m, 0.08, 0.6, "m")?;
            check_range(
                "stance.foot_progression_deg.right",
                st.foot_progression_deg.right,
                -30.0,
                45.0,
                "deg",
            )?;
            check_range(
                "stance.foot_progression_deg.left",
                st.foot_progression_deg.left,
                -30.0,
                45.0,
                "deg",
            )?;
        }
        Ok(())
    }

    /// A typical adult: `mass_kg`, `height_m` and every other field at its default.
    pub fn typical_adult(mass_kg: f64, height_m: f64) -> Self {
        Assessment {
            anthropometry: Anthropometry {
                mass_kg,
                height_m,
                segment_lengths_m: SegmentLengths::default(),
                leg_length_difference_mm: 0.0,
            },
            strength: StrengthSides::default(),
            rom_deg: RomSides::default(),
            orthoses: OrthosisSides::default(),
            heel_lift_mm: HeelLifts::default(),
            stance: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimal_json_gets_typical_adult_defaults() {
        let a: Assessment =
            serde_json::from_str(r#"{"anthropometry": {"mass_kg": 70, "height_m": 1.75}}"#)
                .unwrap();
        assert_eq!(a, Assessment::typical_adult(70.0, 1.75));
        assert_eq!(a.rom_deg.left.ankle_dorsiflexion_max, 20.0);
        assert_eq!(a.strength.right.knee_extension.factor(), 1.0);
        a.validate().unwrap();
    }

    #[test]
    fn full_json_parses_and_round_trips() {
        let text = r#"{
            "anthropometry": {"mass_kg": 60, "height_m": 1.6,
                "segment_lengths_m": {"thigh_r": 0.36, "foot_l": 0.24},
                "leg_length_difference_mm": -15},
            "strength": {"right": {"dorsiflexion": 3, "plantarflexion": {"percent": 50}},
                         "left": {"hip_abduction": 4.5}},
            "rom_deg": {"right": {"knee_extension_max": -20, "ankle_dorsiflexion_max": -5},
                        "left": {"hip_extension_max": -10}},
            "orthoses": {"right": {"type": "rigid_afo", "angle_deg": 5},
                         "left": {"type": "afo_stops", "plantarflexion_stop_deg": 0}},
            "heel_lift_mm": {"left": 15}
        }"#;
        let a: Assessment = serde_json::from_str(text).unwrap();
        a.validate().unwrap();
        assert_eq!(a.strength.right.plantarflexion.factor(), 0.5);
        assert!((a.strength.left.hip_abduction.factor() - 0.7).abs() < 1e-12);
        assert_eq!(a.orthoses.right, Orthosis::rigid_afo(5.0));
        assert_eq!(
            a.orthoses.left,
            Orthosis::AfoStops {
                plantarflexion_stop_deg: Some(0.0),
                dorsiflexion_stop_deg: None
            }
        );
        let again: Assessment = serde_json::from_value(serde_json::to_value(&a).unwrap()).unwrap();
        assert_eq!(a, again);
    }

    #[test]
    fn unknown_fields_are_rejected() {
        for text in [
            r#"{"anthropometry": {"mass_kg": 70, "height_m": 1.75, "weight": 3}}"#,
            r#"{"anthropometry": {"mass_kg": 70, "height_m": 1.75}, "rom_deg": {"right": {"knee_ext": 0}}}"#,
            r#"{"anthropometry": {"mass_kg": 70, "height_m": 1.75}, "orthoses": {"right": {"type": "rigid_afo", "angle_deg": 0, "x": 1}}}"#,
            r#"{"anthropometry": {"mass_kg": 70, "height_m": 1.75}, "orthoses": {"right": {"type": "cast"}}}"#,
            r#"{"anthropometry": {"mass_kg": 70, "height_m": 1.75}, "strength": {"right": {"dorsiflexion": {"pct": 5}}}}"#,
        ] {
            assert!(serde_json::from_str::<Assessment>(text).is_err(), "{text}");
        }
    }

    #[test]
    fn out_of_range_values_name_field_and_limit() {
        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.rom_deg.right.knee_extension_max = 25.0;
        let e = a.validate().unwrap_err();
        assert_eq!(e.field, "rom_deg.right.knee_extension_max");
        assert!(
            e.message.contains("-90") && e.message.contains("10"),
            "{}",
            e.message
        );

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.anthropometry.mass_kg = f64::NAN;
        assert_eq!(a.validate().unwrap_err().field, "anthropometry.mass_kg");

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.strength.left.hip_flexion = StrengthValue::Percent(Percent { percent: 300.0 });
        assert_eq!(
            a.validate().unwrap_err().field,
            "strength.left.hip_flexion.percent"
        );

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.strength.left.hip_flexion = StrengthValue::Grade(6.0);
        assert_eq!(a.validate().unwrap_err().field, "strength.left.hip_flexion");

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.rom_deg.left.knee_flexion_max = 10.0;
        a.rom_deg.left.knee_extension_max = -20.0;
        assert_eq!(
            a.validate().unwrap_err().field,
            "rom_deg.left.knee_extension_max"
        );

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.orthoses.left = Orthosis::AfoStops {
            plantarflexion_stop_deg: Some(5.0),
            dorsiflexion_stop_deg: Some(5.0),
        };
        assert_eq!(
            a.validate().unwrap_err().field,
            "orthoses.left.dorsiflexion_stop_deg"
        );

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.anthropometry.segment_lengths_m.shank_l = Some(0.9);
        let e = a.validate().unwrap_err();
        assert_eq!(e.field, "anthropometry.segment_lengths_m.shank_l");

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.heel_lift_mm.right = -3.0;
        assert_eq!(a.validate().unwrap_err().field, "heel_lift_mm.right");

        let mut a = Assessment::typical_adult(70.0, 1.75);
        a.orthoses.right = Orthosis::AfoSpring {
            stiffness_nm_per_deg: 1.0,
            neutral_deg: 45.0,
        };
        assert_eq!(
            a.validate().unwrap_err().field,
            "orthoses.right.neutral_deg"
        );
    }

    #[test]
    fn grade_mapping_is_monotone_and_anchored() {
        assert_eq!(grade_to_strength_factor(0.0), 0.0);
        assert_eq!(grade_to_strength_factor(5.0), 1.0);
        assert!((grade_to_strength_factor(3.0) - 0.10).abs() < 1e-15);
        assert!((grade_to_strength_factor(4.0) - 0.40).abs() < 1e-15);
        let mut last = -1.0;
        for i in 0..=50 {
            let f = grade_to_strength_factor(i as f64 / 10.0);
            assert!(f > last);
            last = f;
        }
    }

    #[test]
    fn group_factor_is_mean_of_its_functions() {
        let s = StrengthSides {
            left: Strength {
                knee_flexion: StrengthValue::Grade(0.0),
                eversion: StrengthValue::Grade(0.0),
                ..Strength::default()
            },
            ..StrengthSides::default()
        };
        assert_eq!(s.group_factor(1, 14), 0.0);
        assert!((s.group_factor(1, 4) - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!(s.group_factor(1, 7), 1.0);
        assert_eq!(s.group_factor(1, 16), 0.5);
        assert_eq!(s.group_factor(0, 16), 1.0);
    }

    #[test]
    fn plantarflexion_grades_use_the_heel_raise_scale_unless_told_otherwise() {
        let weak = |scale| StrengthSides {
            right: Strength {
                plantarflexion: StrengthValue::Grade(3.0),
                knee_extension: StrengthValue::Grade(3.0),
                ..Strength::default()
            },
            plantarflexion_grading: PlantarflexionGrading {
                scale,
                ..PlantarflexionGrading::default()
            },
            ..StrengthSides::default()
        };
        let heel = weak(PlantarflexionScale::HeelRaise);
        let s3 = crate::grading::grade_3_anchor(25.0);
        assert!((heel.factor(0, Function::Plantarflexion) - s3).abs() < 1e-15);
        assert!((heel.factor(0, Function::KneeExtension) - 0.10).abs() < 1e-15);
        let generic = weak(PlantarflexionScale::Generic);
        assert!((generic.factor(0, Function::Plantarflexion) - 0.10).abs() < 1e-15);
        // A percent is a percent on either scale.
        let mut pct = heel.clone();
        pct.right.plantarflexion = StrengthValue::Percent(Percent { percent: 20.0 });
        assert!((pct.factor(0, Function::Plantarflexion) - 0.2).abs() < 1e-15);
        // The subtalar joint: eversion for an everting moment, the ankle's function otherwise.
        use crate::curves::LegCoord;
        assert_eq!(
            curve_function(LegCoord::Subtalar, -1.0, Some(-1.0)),
            Function::Eversion
        );
        assert_eq!(
            curve_function(LegCoord::Subtalar, 1.0, Some(-1.0)),
            Function::Plantarflexion
        );
    }
}
