//! `two_link`: the movement engine's test model (issue 13 item 3), a forward hop of two links
//! (shanks; thighs with the trunk) on a foot with a heel and a toe, in four phases (whole foot,
//! forefoot, flight, landing with an impulse), least normalized effort.
//!
//! Glue only: [`Input`] is the job input with the defaults of
//! `motus_movement::models::two_link::TwoLink` (angles in degrees, as the API speaks them),
//! mapped onto it; the problem, the solve and the result are the movement crate's.
//!
//! Sources of the defaults, as the movement crate states them:
//! * segment masses, lengths, centre-of-mass positions and radii of gyration: de Leva,
//!   "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters", J. Biomech. 29(9),
//!   1223-1230, 1996, Table 4 (males; mean subject 73.0 kg, 1.741 m), radii of gyration about
//!   the medio-lateral axis;
//! * the foot: de Leva 1996 (length, mass, centre of mass, radius of gyration); ankle height
//!   0.039 of body height (Winter 2009, Fig. 4.1); the ankle's distance ahead of the heel from
//!   the HeiMan model (an estimate); the toe point and the centre of mass height are choices
//!   (`motus_movement::models::foot`);
//! * joint moment limits: the peak isometric moments `c1 m g h` of young men, Anderson, Madigan
//!   and Nussbaum, J. Biomech. 40(14), 3105-3113, 2007, Table 3, times two legs;
//! * posture, hop distance, phase durations and mesh: choices of the test problem.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::FieldError;
use super::movement::MovementModel;
use motus_movement::models::chain::Chain;
use motus_movement::models::foot::Foot;
use motus_movement::models::two_link::TwoLink;
use motus_movement::problem::Problem;

/// The hop as a movement model.
pub struct TwoLinkHop;

/// Input of `two_link`; every field is optional and defaults to the value given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Input {
    /// Body mass (de Leva 1996 mean male subject: 73 kg).
    #[schema(minimum = 20.0, maximum = 200.0)]
    pub body_mass_kg: f64,
    /// Mass of one shank, fraction of body mass (de Leva 1996: 0.0433).
    #[schema(minimum = 0.01, maximum = 0.1)]
    pub shank_mass_fraction: f64,
    /// Mass of one foot, fraction of body mass (de Leva 1996: 0.0137); the foot is its own
    /// segment, the base of the chain.
    #[schema(minimum = 0.005, maximum = 0.05)]
    pub foot_mass_fraction: f64,
    /// Foot length, heel to the tip of the longest toe (de Leva 1996: 0.2581 m).
    #[schema(minimum = 0.1, maximum = 0.4)]
    pub foot_length_m: f64,
    /// Foot centre of mass from the heel, fraction of its length (de Leva 1996: 0.4415).
    #[schema(minimum = 0.2, maximum = 0.8)]
    pub foot_com_from_heel: f64,
    /// Foot centre of mass above the sole (our choice: half the ankle height, 0.034 m).
    #[schema(minimum = 0.0, maximum = 0.15)]
    pub foot_com_height_m: f64,
    /// Radius of gyration of the foot about the medio-lateral axis, fraction of its length
    /// (de Leva 1996: 0.245).
    #[schema(minimum = 0.1, maximum = 0.5)]
    pub foot_gyration: f64,
    /// Ankle joint centre above the sole (Winter 2009: 0.039 of body height, 0.0679 m).
    #[schema(minimum = 0.02, maximum = 0.15)]
    pub ankle_height_m: f64,
    /// Ankle joint centre ahead of the heel point (HeiMan model estimate: 0.05 m).
    #[schema(minimum = 0.0, maximum = 0.2)]
    pub ankle_from_heel_m: f64,
    /// Toe contact point ahead of the heel point (our choice: the foot's front end, 0.2581 m).
    #[schema(minimum = 0.05, maximum = 0.4)]
    pub toe_from_heel_m: f64,
    /// Mass of one thigh, fraction of body mass (de Leva 1996: 0.1416).
    #[schema(minimum = 0.05, maximum = 0.25)]
    pub thigh_mass_fraction: f64,
    /// Shank length, knee to ankle (de Leva 1996: 0.434 m).
    #[schema(minimum = 0.2, maximum = 0.7)]
    pub shank_length_m: f64,
    /// Thigh length, hip to knee (de Leva 1996: 0.4222 m).
    #[schema(minimum = 0.2, maximum = 0.7)]
    pub thigh_length_m: f64,
    /// Shank centre of mass from the knee, fraction of its length (de Leva 1996: 0.4459).
    #[schema(minimum = 0.2, maximum = 0.8)]
    pub shank_com_from_knee: f64,
    /// Thigh centre of mass from the hip, fraction of its length (de Leva 1996: 0.4095).
    #[schema(minimum = 0.2, maximum = 0.8)]
    pub thigh_com_from_hip: f64,
    /// Radius of gyration of the shank about the medio-lateral axis, fraction of its length
    /// (de Leva 1996: 0.249).
    #[schema(minimum = 0.1, maximum = 0.5)]
    pub shank_gyration: f64,
    /// Radius of gyration of the thigh about the medio-lateral axis, fraction of its length
    /// (de Leva 1996: 0.329).
    #[schema(minimum = 0.1, maximum = 0.5)]
    pub thigh_gyration: f64,
    /// Trunk length, hip to neck (de Leva 1996: 0.5319 m).
    #[schema(minimum = 0.3, maximum = 0.9)]
    pub trunk_length_m: f64,
    /// Centre of mass of head, arms and trunk from the hip, fraction of the trunk length
    /// (de Leva 1996: 0.5514).
    #[schema(minimum = 0.2, maximum = 0.8)]
    pub trunk_com_from_hip: f64,
    /// Radius of gyration of the trunk about the medio-lateral axis, fraction of its length
    /// (de Leva 1996: 0.347).
    #[schema(minimum = 0.1, maximum = 0.6)]
    pub trunk_gyration: f64,
    /// Gravitational acceleration (9.81 m/s²).
    #[schema(minimum = 0.0, maximum = 30.0)]
    pub gravity_m_s2: f64,
    /// Body height; scales the moment limits (de Leva 1996 mean male subject: 1.741 m).
    #[schema(minimum = 1.0, maximum = 2.3)]
    pub body_height_m: f64,
    /// Peak isometric knee extension moment per leg, fraction of body weight times height
    /// (Anderson et al. 2007, Table 3, c1: 0.163).
    #[schema(minimum = 0.005, maximum = 0.5)]
    pub knee_extension_c1: f64,
    /// Peak isometric knee flexion moment per leg, as above (0.087).
    #[schema(minimum = 0.005, maximum = 0.5)]
    pub knee_flexion_c1: f64,
    /// Peak isometric plantarflexion moment per leg, as above (0.095).
    #[schema(minimum = 0.005, maximum = 0.5)]
    pub plantarflexion_c1: f64,
    /// Peak isometric dorsiflexion moment per leg, as above (0.033).
    #[schema(minimum = 0.005, maximum = 0.5)]
    pub dorsiflexion_c1: f64,
    /// Shank angle from vertical at the start and the end with the foot flat (the ankle
    /// coordinate), counter-clockwise positive.
    #[schema(minimum = -80.0, maximum = 80.0)]
    pub shank_angle_deg: f64,
    /// Knee flexion at the start and the end.
    #[schema(minimum = 0.0, maximum = 145.0)]
    pub knee_angle_deg: f64,
    /// Distance of the hop (the landing posture is the start's, this far ahead).
    #[schema(minimum = 0.0, maximum = 2.0)]
    pub hop_distance_m: f64,
    /// Shortest whole-foot phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub whole_foot_min_s: f64,
    /// Longest whole-foot phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub whole_foot_max_s: f64,
    /// Shortest forefoot phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub forefoot_min_s: f64,
    /// Longest forefoot phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub forefoot_max_s: f64,
    /// Shortest flight phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub flight_min_s: f64,
    /// Longest flight phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub flight_max_s: f64,
    /// Shortest landing phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub landing_min_s: f64,
    /// Longest landing phase.
    #[schema(minimum = 0.01, maximum = 5.0)]
    pub landing_max_s: f64,
    /// Temporal finite elements per phase.
    #[schema(minimum = 2, maximum = 200)]
    pub elements: u32,
}

impl From<&TwoLink> for Input {
    fn from(t: &TwoLink) -> Self {
        Input {
            body_mass_kg: t.body_mass_kg,
            shank_mass_fraction: t.shank_mass_fraction,
            foot_mass_fraction: t.foot.mass_fraction,
            foot_length_m: t.foot.length_m,
            foot_com_from_heel: t.foot.com_from_heel,
            foot_com_height_m: t.foot.com_height_m,
            foot_gyration: t.foot.gyration,
            ankle_height_m: t.foot.ankle_height_m,
            ankle_from_heel_m: t.foot.ankle_from_heel_m,
            toe_from_heel_m: t.foot.toe_from_heel_m,
            thigh_mass_fraction: t.thigh_mass_fraction,
            shank_length_m: t.shank_length_m,
            thigh_length_m: t.thigh_length_m,
            shank_com_from_knee: t.shank_com_from_knee,
            thigh_com_from_hip: t.thigh_com_from_hip,
            shank_gyration: t.shank_gyration,
            thigh_gyration: t.thigh_gyration,
            trunk_length_m: t.trunk_length_m,
            trunk_com_from_hip: t.trunk_com_from_hip,
            trunk_gyration: t.trunk_gyration,
            gravity_m_s2: t.gravity_m_s2,
            body_height_m: t.body_height_m,
            knee_extension_c1: t.knee_extension_c1,
            knee_flexion_c1: t.knee_flexion_c1,
            plantarflexion_c1: t.plantarflexion_c1,
            dorsiflexion_c1: t.dorsiflexion_c1,
            shank_angle_deg: t.shank_angle_rad.to_degrees(),
            knee_angle_deg: t.knee_angle_rad.to_degrees(),
            hop_distance_m: t.hop_distance_m,
            whole_foot_min_s: t.whole_foot_s.0,
            whole_foot_max_s: t.whole_foot_s.1,
            forefoot_min_s: t.forefoot_s.0,
            forefoot_max_s: t.forefoot_s.1,
            flight_min_s: t.flight_s.0,
            flight_max_s: t.flight_s.1,
            landing_min_s: t.landing_s.0,
            landing_max_s: t.landing_s.1,
            elements: t.elements as u32,
        }
    }
}

/// The defaults are the movement crate's, so that they have one source.
impl Default for Input {
    fn default() -> Self {
        Input::from(&TwoLink::default())
    }
}

impl Input {
    fn two_link(&self) -> TwoLink {
        TwoLink {
            body_mass_kg: self.body_mass_kg,
            shank_mass_fraction: self.shank_mass_fraction,
            foot: Foot {
                length_m: self.foot_length_m,
                mass_fraction: self.foot_mass_fraction,
                com_from_heel: self.foot_com_from_heel,
                com_height_m: self.foot_com_height_m,
                gyration: self.foot_gyration,
                ankle_height_m: self.ankle_height_m,
                ankle_from_heel_m: self.ankle_from_heel_m,
                toe_from_heel_m: self.toe_from_heel_m,
            },
            thigh_mass_fraction: self.thigh_mass_fraction,
            shank_length_m: self.shank_length_m,
            thigh_length_m: self.thigh_length_m,
            shank_com_from_knee: self.shank_com_from_knee,
            thigh_com_from_hip: self.thigh_com_from_hip,
            shank_gyration: self.shank_gyration,
            thigh_gyration: self.thigh_gyration,
            trunk_length_m: self.trunk_length_m,
            trunk_com_from_hip: self.trunk_com_from_hip,
            trunk_gyration: self.trunk_gyration,
            gravity_m_s2: self.gravity_m_s2,
            body_height_m: self.body_height_m,
            knee_extension_c1: self.knee_extension_c1,
            knee_flexion_c1: self.knee_flexion_c1,
            plantarflexion_c1: self.plantarflexion_c1,
            dorsiflexion_c1: self.dorsiflexion_c1,
            shank_angle_rad: self.shank_angle_deg.to_radians(),
            knee_angle_rad: self.knee_angle_deg.to_radians(),
            hop_distance_m: self.hop_distance_m,
            whole_foot_s: (self.whole_foot_min_s, self.whole_foot_max_s),
            forefoot_s: (self.forefoot_min_s, self.forefoot_max_s),
            flight_s: (self.flight_min_s, self.flight_max_s),
            landing_s: (self.landing_min_s, self.landing_max_s),
            elements: self.elements as usize,
        }
    }
}

/// `min` must not exceed `max` (both named by their field).
pub(super) fn ordered(min: (&str, f64), max: (&str, f64)) -> Option<FieldError> {
    (min.1 > max.1).then(|| {
        FieldError::new(
            max.0,
            format!("must be at least {} = {} s, got {} s", min.0, min.1, max.1),
        )
    })
}

impl MovementModel for TwoLinkHop {
    type Input = Input;
    type Body = Chain;

    fn kind(&self) -> &'static str {
        "two_link"
    }

    fn description(&self) -> &'static str {
        "Two-link forward hop on a foot (shanks and thighs with trunk on a foot with heel and toe; \
         whole foot, forefoot, flight, landing with an impulse), least normalized effort: the \
         movement engine's test model"
    }

    fn check(&self, i: &Input) -> Vec<FieldError> {
        let mut out = Vec::new();
        let mass = 2.0 * (i.shank_mass_fraction + i.foot_mass_fraction + i.thigh_mass_fraction);
        if mass >= 0.9 {
            out.push(FieldError::new(
                "thigh_mass_fraction",
                format!(
                    "two shanks, feet and thighs must weigh less than 0.9 of the body (the rest \
                     is head, arms and trunk), got {mass:.3}"
                ),
            ));
        }
        out.extend(ordered(
            ("whole_foot_min_s", i.whole_foot_min_s),
            ("whole_foot_max_s", i.whole_foot_max_s),
        ));
        out.extend(ordered(
            ("forefoot_min_s", i.forefoot_min_s),
            ("forefoot_max_s", i.forefoot_max_s),
        ));
        if i.toe_from_heel_m > i.foot_length_m {
            out.push(FieldError::new(
                "toe_from_heel_m",
                format!(
                    "the toe point must lie on the foot: at most foot_length_m = {} m, got {} m",
                    i.foot_length_m, i.toe_from_heel_m
                ),
            ));
        }
        if i.ankle_from_heel_m >= i.toe_from_heel_m {
            out.push(FieldError::new(
                "ankle_from_heel_m",
                format!(
                    "the ankle must stand between heel and toe: less than toe_from_heel_m = {} m, \
                     got {} m",
                    i.toe_from_heel_m, i.ankle_from_heel_m
                ),
            ));
        }
        out.extend(ordered(
            ("flight_min_s", i.flight_min_s),
            ("flight_max_s", i.flight_max_s),
        ));
        out.extend(ordered(
            ("landing_min_s", i.landing_min_s),
            ("landing_max_s", i.landing_max_s),
        ));
        out
    }

    fn build(&self, i: &Input) -> (Chain, Problem) {
        let t = i.two_link();
        (t.model(), t.problem())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::Model;
    use crate::models::movement::Movement;
    use serde_json::json;

    #[test]
    fn defaults_are_the_movement_crates_and_map_back() {
        let d = TwoLink::default();
        let i = Input::default();
        assert_eq!(i.body_mass_kg, d.body_mass_kg);
        assert!((i.knee_angle_deg.to_radians() - d.knee_angle_rad).abs() < 1e-12);
        let back = i.two_link();
        assert_eq!(back.whole_foot_s, d.whole_foot_s);
        assert_eq!(back.forefoot_s, d.forefoot_s);
        assert_eq!(back.foot, d.foot);
        assert_eq!(back.elements, d.elements);
        assert!((back.shank_angle_rad - d.shank_angle_rad).abs() < 1e-12);
    }

    #[test]
    fn schema_publishes_defaults_and_validation_names_every_field() {
        let m = Movement(TwoLinkHop);
        let s = m.input_schema();
        assert_eq!(s["properties"]["body_mass_kg"]["default"], 73.0);
        assert_eq!(s["properties"]["body_mass_kg"]["x-unit"], "kg");
        assert_eq!(s["properties"]["body_mass_kg"]["minimum"], 20.0);
        assert_eq!(s["x-order"][0], "body_mass_kg");
        assert!(m.validate(&json!({}), &json!({})).is_ok());
        let p = m.input_problems(&json!({"body_mass_kg": 500, "elements": 1, "flight_min_s": 0.6}));
        let fields: Vec<&str> = p.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, ["body_mass_kg", "elements"]);
        assert!(
            p[0].message.contains("between 20 and 200 kg"),
            "{}",
            p[0].message
        );
        // Cross-field checks once the ranges hold.
        let p = m.input_problems(&json!({"flight_min_s": 0.6}));
        assert_eq!(p[0].field, "flight_max_s");
        let e = m
            .validate(&json!({}), &json!({"transcription": "euler"}))
            .err()
            .unwrap();
        assert_eq!(e.field, "options.transcription");
    }
}
