//! The plantarflexors' manual muscle test grades on the heel-raise scale (issue 11 item 2).
//!
//! Daniels and Worthingham grade ankle plantarflexion in standing, by single-limb heel raises,
//! not against manual resistance like the other functions (Hislop H.J., Avers D., Brown M.,
//! "Daniels and Worthingham's Muscle Testing: Techniques of Manual Examination and Performance
//! Testing", 9th ed., Elsevier, 2014): grade 3 is **one full-range single-limb heel raise**,
//! grade 4 and 5 more repetitions, grade 2 movement through range with the weight of the body
//! removed (prone), grade 1 a trace. A grade 3 plantarflexor therefore holds the whole body on
//! the forefoot: far more than the "against gravity only" of the generic table of
//! [`crate::assessment::grade_to_strength_factor`] (10 %), which is the limb's own weight.
//!
//! The grade-3 anchor is computed, not chosen: the strength factor `s` at which the
//! plantarflexors of gait2392 (groups 2, 3 and 16 at full activation, knee straight) just carry
//! the heel-raise moment at every ankle angle of the raise,
//!
//! `s3 = max over theta in [0, theta_full] of  W l(theta) / C(theta)`,
//!
//! with `W` the weight of the body above the stance foot (gait2392 masses), `l(theta)` the
//! horizontal distance from the ankle joint centre to the metatarsal heads (the forefoot
//! contact of a raise) with the foot pitched heel-up by `theta` and the shank vertical (so that
//! the ankle is plantarflexed by `theta`), and `C(theta)` the force-length-scaled plantarflexion
//! capacity of the groups ([`crate::curves`]). Both sides scale alike with the subject (the
//! demand with mass x height, the capacity with [`crate::model::Model::moment_scale`]), so the
//! anchor is computed once on the gait2392 proportions. The end of the raise, `theta_full`, is
//! the input `strength.plantarflexion_grading.full_raise_plantarflexion_deg` (default 25 deg: the
//! grading text says "full range" without an angle; our choice, in the middle of the 20-30 deg
//! where the capacity of gait2392 falls fastest; the anchor at 15, 25 and 35 deg is in the
//! README). Grade 4 (2-24 raises; the number of raises is an endurance measure, not a strength
//! fraction: Harris-Love et al. 2014, Phys Ther 94:543-552, found no relation of plantarflexor
//! MVC to the number of raises) is taken halfway between the grade-3 anchor and normal, our
//! choice. Grades 0-2 keep the generic factors (grade 2 is tested with the body weight removed).

use crate::assessment::{interpolate_grade, reference};
use crate::curves::{LegCoord, PERONEI, max_moment};

/// The gait2392 plantarflexor groups (0-based): gastrocnemius, the rest of group 3, peronei.
pub const PLANTARFLEXOR_GROUPS: [usize; 3] = [1, 2, PERONEI];

/// Default ankle plantarflexion at the top of a full heel raise, deg (see the module docs).
pub const DEFAULT_FULL_RAISE_PLANTARFLEXION_DEG: f64 = 25.0;

/// gait2392's ankle joint centre in the calcaneus frame (minus the talus-to-calcaneus offset of
/// the `subtalar_r` joint), m, and the metatarsal heads (`mtp_r` joint origin), m.
const ANKLE_IN_CALCN: [f64; 2] = [0.04877, 0.04195];
const MTP_IN_CALCN: [f64; 2] = [0.1788, -0.002];

/// gait2392 masses of the stance foot (calcn, toes), kg; the talus (0.1 kg) rides with the
/// shank above the ankle.
const FOOT_MASS_KG: f64 = 1.25 + 0.2166;

const G: f64 = 9.80665;

/// The plantarflexion moment (N m, gait2392 size) a single-limb heel raise needs with the ankle
/// plantarflexed by `theta_deg`.
pub fn heel_raise_moment(theta_deg: f64) -> f64 {
    let (dx, dy) = (
        MTP_IN_CALCN[0] - ANKLE_IN_CALCN[0],
        ANKLE_IN_CALCN[1] - MTP_IN_CALCN[1],
    );
    let t = theta_deg.to_radians();
    (reference::MASS_KG - FOOT_MASS_KG) * G * (dx * t.cos() - dy * t.sin())
}

/// The plantarflexion capacity (N m, gait2392 size, positive) of the plantarflexor groups at
/// full activation with the ankle plantarflexed by `theta_deg`, knee straight, subtalar neutral.
pub fn plantarflexion_capacity(theta_deg: f64) -> f64 {
    let mut q = [0.0; 6];
    q[LegCoord::Ankle as usize] = -theta_deg.to_radians();
    -PLANTARFLEXOR_GROUPS
        .iter()
        .map(|&g| max_moment(g, LegCoord::Ankle, &q))
        .sum::<f64>()
}

/// The strength factor of a grade-3 plantarflexor: the least fraction of gait2392's
/// plantarflexion capacity that carries one heel raise from flat foot to `full_raise_deg`.
pub fn grade_3_anchor(full_raise_deg: f64) -> f64 {
    let steps = (full_raise_deg.ceil() as usize).max(1);
    (0..=steps)
        .map(|k| {
            let theta = full_raise_deg * k as f64 / steps as f64;
            heel_raise_moment(theta) / plantarflexion_capacity(theta)
        })
        .fold(0.0, f64::max)
}

/// MMT grade (0-5, fractions interpolated linearly) of the plantarflexors on the heel-raise
/// scale to a strength factor: 0, 0.01, 0.03 for grades 0-2 (as the generic table), the
/// computed anchor `s3` for grade 3, `(s3 + 1) / 2` for grade 4, 1 for grade 5.
pub fn heel_raise_grade_to_strength_factor(grade: f64, full_raise_deg: f64) -> f64 {
    // The anchor (a scan of the capacity curves) only between grades 2 and 5: the default
    // grade 5 and the low grades, built into every posture problem, do not need it.
    let s3 = if grade > 2.0 && grade < 5.0 {
        grade_3_anchor(full_raise_deg).min(1.0)
    } else {
        0.0
    };
    interpolate_grade(&[0.0, 0.01, 0.03, s3, 0.5 * (s3 + 1.0), 1.0], grade)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heel_raise_moment_is_body_weight_times_the_forefoot_lever() {
        // Flat foot: 73.7 kg x g x 0.130 m = 94 N m; the lever shortens as the heel rises.
        let m0 = heel_raise_moment(0.0);
        assert!((m0 - (75.1646 - 1.4666) * G * 0.13003).abs() < 0.5, "{m0}");
        assert!(heel_raise_moment(25.0) < m0 && heel_raise_moment(25.0) > 0.6 * m0);
    }

    #[test]
    fn the_grade_3_anchor_is_where_the_capacity_just_carries_the_raise() {
        let full = DEFAULT_FULL_RAISE_PLANTARFLEXION_DEG;
        let s3 = grade_3_anchor(full);
        eprintln!(
            "grade-3 anchor: full raise 15 deg {:.3}, 25 deg {s3:.3}, 35 deg {:.3}; moment at 0 \
             {:.1} N m, capacity at 0 / 25 deg {:.1} / {:.1} N m",
            grade_3_anchor(15.0),
            grade_3_anchor(35.0),
            heel_raise_moment(0.0),
            plantarflexion_capacity(0.0),
            plantarflexion_capacity(25.0)
        );
        // Far above the generic 10 %, below normal strength.
        assert!(s3 > 0.3 && s3 < 0.9, "{s3}");
        // At s3 the scaled capacity carries the raise at every angle and just meets it at one.
        let margin: Vec<f64> = (0..=25)
            .map(|k| s3 * plantarflexion_capacity(k as f64) - heel_raise_moment(k as f64))
            .collect();
        assert!(margin.iter().all(|m| *m >= -1e-9), "{margin:?}");
        assert!(margin.iter().any(|m| m.abs() < 1e-9), "{margin:?}");
        // A higher raise needs more strength (the capacity falls faster than the lever).
        assert!(grade_3_anchor(35.0) > s3 && grade_3_anchor(15.0) <= s3);
    }

    #[test]
    fn heel_raise_grades_are_monotone_and_keep_the_ends() {
        let full = DEFAULT_FULL_RAISE_PLANTARFLEXION_DEG;
        assert_eq!(heel_raise_grade_to_strength_factor(0.0, full), 0.0);
        assert_eq!(heel_raise_grade_to_strength_factor(2.0, full), 0.03);
        assert_eq!(heel_raise_grade_to_strength_factor(5.0, full), 1.0);
        let s3 = grade_3_anchor(full);
        assert!((heel_raise_grade_to_strength_factor(3.0, full) - s3).abs() < 1e-15);
        let mut last = -1.0;
        for i in 0..=50 {
            let f = heel_raise_grade_to_strength_factor(i as f64 / 10.0, full);
            assert!(f > last);
            last = f;
        }
    }
}
