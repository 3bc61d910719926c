//! A foot segment with a heel and a toe point: the thesis's contact structure (sect. 2.3.2,
//! 2.8.3, Fig. 2.5) as a piece the sport models reuse.
//!
//! The foot is the floating base of the body's chain (its frame's origin is the heel point at
//! the sole, x along the sole towards the toe), so the three base coordinates `x, y,
//! foot_angle` are the thesis's contact dof c1-c3. The phases of a foot on the ground:
//!
//! * **whole foot**: heel and toe on the ground, the foot's pose fixed; three generalized
//!   contact forces hold the three contact dof: both components at the heel and the normal
//!   (vertical) one at the toe ([`crate::problem::Phase::normal_only`]); both normal forces
//!   `>= 0`, i.e. the centre of pressure between heel and toe;
//! * **forefoot**: the toe point fixed, the foot free to turn about it; two forces, the normal
//!   one `>= 0`;
//! * **flight**: no contact; heel and toe above the ground (path constraints);
//! * **landing**: the whole-foot contact initiated with the explicit impulse (Paper 4), both
//!   components at the heel and the normal one at the toe, so the foot lands flat and at rest.
//!
//! No friction limit (the contacts' `friction_coefficient` is `None`; a sport model may set
//! one). Both feet are one segment (sagittal symmetry), so masses and inertias are doubled.
//!
//! Parameters (each an input of the models that use it, with this default):
//! * foot length (heel to the tip of the longest toe, de Leva's HEEL-TTIP) 258.1 mm, mass
//!   1.37 % of body mass, centre of mass 44.15 % of the length from the heel, radius of
//!   gyration about the medio-lateral axis 24.5 % of the length: de Leva, "Adjustments to
//!   Zatsiorsky-Seluyanov's segment inertia parameters", J. Biomech. 29(9), 1223-1230, 1996,
//!   Table 4, males (the "transverse" column, as for the other segments of
//!   [`super::two_link`]). Not re-checked against the paper this session;
//! * ankle height above the sole 0.039 of body height (0.0679 m for 1.741 m): Winter,
//!   "Biomechanics and Motor Control of Human Movement", 4th ed. 2009, Fig. 4.1 (segment
//!   lengths as fractions of height, after Drillis and Contini 1966);
//! * the ankle 0.05 m ahead of the heel point: the estimate of the HeiMan model (M. Felis,
//!   Heidelberg, `HeiMan.lua`, "heel_posterior_point" = 0.05 m for de Leva's 1.741 m
//!   subject); an estimate, not a measurement (I found no published value);
//! * the toe point at the front of the foot (heel + foot length): my choice, the model has no
//!   toe joint, so the foot turns about its front end in the forefoot phase; the metatarsal
//!   heads (the ball of the foot) would be the anatomical pivot and can be set instead;
//! * the centre of mass at half the ankle height above the sole: my choice (de Leva gives the
//!   position along the heel-toe axis only).

use super::chain::Link;
use crate::model::BodyPoint;
use crate::problem::{Contact, ContactRows, PathConstraint, Phase};

/// The foot's parameters (module docs for the sources).
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    /// Heel to toe tip (m).
    pub length_m: f64,
    /// Mass of one foot, fraction of body mass.
    pub mass_fraction: f64,
    /// Centre of mass from the heel along the sole, fraction of the length.
    pub com_from_heel: f64,
    /// Centre of mass above the sole (m).
    pub com_height_m: f64,
    /// Radius of gyration about the medio-lateral axis, fraction of the length.
    pub gyration: f64,
    /// Ankle joint centre above the sole (m).
    pub ankle_height_m: f64,
    /// Ankle joint centre ahead of the heel point (m).
    pub ankle_from_heel_m: f64,
    /// Toe contact point ahead of the heel point (m).
    pub toe_from_heel_m: f64,
}

impl Default for Foot {
    fn default() -> Self {
        let length = 0.2581;
        let ankle = 0.039 * 1.741;
        Foot {
            length_m: length,
            mass_fraction: 0.0137,
            com_from_heel: 0.4415,
            com_height_m: 0.5 * ankle,
            gyration: 0.245,
            ankle_height_m: ankle,
            ankle_from_heel_m: 0.05,
            toe_from_heel_m: length,
        }
    }
}

/// Names of a foot's two contacts in a problem's contact list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootContacts {
    pub heel: usize,
    pub toe: usize,
}

impl Foot {
    /// Both feet as one link of `body_mass_kg`'s body: origin at the heel point, the next
    /// joint at the ankle.
    pub fn link(&self, body_mass_kg: f64) -> Link {
        let mass = 2.0 * self.mass_fraction * body_mass_kg;
        Link {
            name: "feet".into(),
            mass,
            com: [self.com_from_heel * self.length_m, self.com_height_m],
            inertia: mass * (self.gyration * self.length_m).powi(2),
            next_joint: [self.ankle_from_heel_m, self.ankle_height_m],
        }
    }

    /// The heel point of the foot on `segment` (the frame's origin).
    pub fn heel(segment: usize) -> BodyPoint {
        BodyPoint {
            segment,
            point: [0.0, 0.0],
        }
    }

    /// The toe point of the foot on `segment`.
    pub fn toe(&self, segment: usize) -> BodyPoint {
        BodyPoint {
            segment,
            point: [self.toe_from_heel_m, 0.0],
        }
    }

    /// The heel and toe contacts of the foot on `segment` with the ground at height 0,
    /// position-held ([`ContactRows::Positions`]), an impulse at each initiation.
    pub fn contacts(&self, segment: usize) -> [Contact; 2] {
        let contact = |name: &str, point| Contact {
            name: name.into(),
            point,
            ground_height: 0.0,
            location_x: None,
            friction_coefficient: None,
            impulse_at_initiation: true,
            displacement_condition: false,
            rows: ContactRows::Positions,
        };
        [
            contact("heel", Self::heel(segment)),
            contact("toe", self.toe(segment)),
        ]
    }

    /// A whole-foot phase: heel (both components) and toe (normal only) on the ground.
    pub fn whole_foot(name: &str, c: FootContacts, duration: (f64, f64), elements: usize) -> Phase {
        let mut p = Phase::uniform(name, vec![c.heel, c.toe], duration, elements);
        p.normal_only = vec![c.toe];
        p
    }

    /// A forefoot phase: the toe point fixed, the foot turning about it.
    pub fn forefoot(name: &str, c: FootContacts, duration: (f64, f64), elements: usize) -> Phase {
        Phase::uniform(name, vec![c.toe], duration, elements)
    }

    /// A flight phase with heel and toe above the ground.
    pub fn flight(
        &self,
        name: &str,
        segment: usize,
        duration: (f64, f64),
        elements: usize,
    ) -> Phase {
        let mut p = Phase::uniform(name, vec![], duration, elements);
        p.path = [Self::heel(segment), self.toe(segment)]
            .into_iter()
            .map(|point| PathConstraint::PointAbove {
                point,
                min_height: 0.0,
            })
            .collect();
        p
    }
}
