//! What a person reads for the result's quantities: labels, units and sign conventions, in the
//! order tables show them. One source of truth: the service publishes these lists with the
//! model (`GET /api/v1/models/posture`), and the browser and the figure take their labels from
//! there instead of keeping copies that drift from the result's keys.

use crate::curves::GROUP_KEYS;
use crate::model::TRUNK_GROUPS;
use serde::Serialize;

/// Names of the leg groups (thesis Table 2.1 with the peronei as group 16), in the order of
/// [`GROUP_KEYS`].
const LEG_GROUP_LABELS: [&str; crate::curves::N_GROUPS] = [
    "Dorsiflexors",
    "Gastrocnemius",
    "Other plantarflexors (soleus, tibialis posterior, long toe flexors)",
    "Hamstrings",
    "Gluteus maximus 2, 3",
    "Rectus femoris",
    "Vasti",
    "Adductors",
    "Gluteus med./min. 1, sartorius, TFL",
    "Adductor magnus",
    "Gluteus med. 3, max. 1, min. 3",
    "Gluteus med./min. 2, piriformis",
    "Quadratus femoris, gemelli",
    "Biceps femoris short head",
    "Iliopsoas",
    "Peronei (peroneus brevis, longus)",
];

/// Names of the 6 trunk groups, in the order of [`TRUNK_GROUPS`].
const TRUNK_GROUP_LABELS: [&str; 6] = [
    "Trunk extensors",
    "Trunk flexors",
    "Right lateral trunk flexors",
    "Left lateral trunk flexors",
    "Left trunk rotators",
    "Right trunk rotators",
];

/// A muscle group: its key in `activations` (leg groups without the `_r`/`_l` suffix) and name.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroupName {
    pub key: &'static str,
    pub label: &'static str,
}

/// The leg groups in Table 2.1 order (result keys `<key>_r`, `<key>_l`).
pub fn leg_groups() -> Vec<GroupName> {
    GROUP_KEYS
        .iter()
        .zip(LEG_GROUP_LABELS)
        .map(|(&key, label)| GroupName { key, label })
        .collect()
}

/// The trunk groups (result keys as given, no side suffix).
pub fn trunk_groups() -> Vec<GroupName> {
    TRUNK_GROUPS
        .iter()
        .zip(TRUNK_GROUP_LABELS)
        .map(|(&(key, ..), label)| GroupName { key, label })
        .collect()
}

/// A scalar of the result: its key, label, unit, what a positive value means, whether it comes
/// per side (`<key>_r`, `<key>_l`) and the anatomical plane it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuantityName {
    pub key: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
    /// What a positive value means, e.g. "flexion +".
    pub positive: &'static str,
    pub bilateral: bool,
    /// `sagittal`, `frontal` or `transverse`.
    pub plane: &'static str,
}

const fn q(
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    positive: &'static str,
    bilateral: bool,
    plane: &'static str,
) -> QuantityName {
    QuantityName {
        key,
        label,
        unit,
        positive,
        bilateral,
        plane,
    }
}

/// The clinical angles of `clinical_angles_deg`, sagittal first, then frontal, then transverse.
pub const CLINICAL_ANGLES: [QuantityName; 12] = [
    q(
        "hip_flexion",
        "Hip flexion",
        "deg",
        "flexion +",
        true,
        "sagittal",
    ),
    q(
        "knee_flexion",
        "Knee flexion",
        "deg",
        "flexion +",
        true,
        "sagittal",
    ),
    q(
        "ankle_dorsiflexion",
        "Ankle dorsiflexion",
        "deg",
        "dorsiflexion +",
        true,
        "sagittal",
    ),
    q(
        "shank_to_vertical",
        "Shank to vertical",
        "deg",
        "knee ahead of ankle +",
        true,
        "sagittal",
    ),
    q(
        "pelvic_tilt",
        "Pelvic tilt",
        "deg",
        "anterior +",
        false,
        "sagittal",
    ),
    q(
        "trunk_inclination",
        "Trunk inclination",
        "deg",
        "forward +",
        false,
        "sagittal",
    ),
    q(
        "hip_adduction",
        "Hip adduction",
        "deg",
        "adduction +",
        true,
        "frontal",
    ),
    q(
        "pelvic_obliquity",
        "Pelvic obliquity",
        "deg",
        "right side up +",
        false,
        "frontal",
    ),
    q(
        "trunk_lateral_bending",
        "Trunk lateral bending",
        "deg",
        "toward the right +",
        false,
        "frontal",
    ),
    q(
        "hip_rotation",
        "Hip rotation",
        "deg",
        "internal +",
        true,
        "transverse",
    ),
    q(
        "foot_progression",
        "Foot progression",
        "deg",
        "toe-out +",
        true,
        "transverse",
    ),
    q(
        "pelvic_rotation",
        "Pelvic rotation",
        "deg",
        "right side forward +",
        false,
        "transverse",
    ),
];

/// How the feet stand relative to each other (top-level fields of the result).
pub const STANCE: [QuantityName; 2] = [
    q(
        "stance_width_m",
        "Stance width (between ankle centres)",
        "m",
        "",
        false,
        "frontal",
    ),
    q(
        "foot_offset_m",
        "Foot offset",
        "m",
        "right foot ahead +",
        false,
        "sagittal",
    ),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::ClinicalAngles;
    use std::collections::BTreeSet;

    /// Every listed angle is a field of [`ClinicalAngles`] and every field is listed: a field
    /// added to the result without a label (or a label whose key the result lacks) fails here.
    #[test]
    fn clinical_angle_names_cover_exactly_the_result_fields() {
        let mut keys = BTreeSet::new();
        for n in CLINICAL_ANGLES {
            if n.bilateral {
                keys.insert(format!("{}_r", n.key));
                keys.insert(format!("{}_l", n.key));
            } else {
                keys.insert(n.key.to_string());
            }
        }
        let object: serde_json::Map<String, serde_json::Value> =
            keys.iter().map(|k| (k.clone(), 1.0.into())).collect();
        let angles: ClinicalAngles = serde_json::from_value(object.into())
            .expect("every field of ClinicalAngles has a name");
        let back = serde_json::to_value(angles).unwrap();
        let fields: BTreeSet<String> = back.as_object().unwrap().keys().cloned().collect();
        assert_eq!(fields, keys);
    }

    #[test]
    fn group_names_follow_the_model_keys() {
        let legs = leg_groups();
        assert_eq!(legs.len(), GROUP_KEYS.len());
        assert_eq!(legs[3].key, "4_hamstrings");
        assert!(legs.iter().all(|g| !g.label.is_empty()));
        assert_eq!(trunk_groups().len(), TRUNK_GROUPS.len());
    }
}
