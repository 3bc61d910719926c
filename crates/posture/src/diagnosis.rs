//! Why a solve found no posture, in clinical words: an orthosis that holds a joint outside its
//! passive range (found before solving), the limiting features of the assessment and the
//! requirement that failed, and the names of the limits the closest point violates.

use crate::assessment::{Assessment, FieldError, Orthosis};
use crate::curves::{GROUP_KEYS, LegCoord, N_GROUPS};
use crate::layout::{RowBlock, VarBlock, row_block, var_block};
use crate::model::{COORDINATES, LUMBAR, Model, TRUNK_GROUPS, is_translation, leg_coordinate};
use crate::problem::{PostureProblem, row};
use crate::result::{SIDE_KEY, SIDE_NAME, ViolatedLimit, deg, orthosis_name};
use motus_nlp::{Solution, Status, ViolationKind};

/// An orthosis that holds a joint outside its passive range: no posture can exist.
pub(crate) fn orthosis_contradiction(m: &Model) -> Option<String> {
    (0..2).find_map(|s| side_contradiction(m, s))
}

/// The orthosis of an assessment that holds a joint outside the stored passive range, as a
/// field error naming the orthosis angle and the range: the service refuses such a job before
/// it runs (unless asked to run it anyway, for research), so the check is public.
pub fn orthosis_contradiction_error(a: &Assessment) -> Option<FieldError> {
    let m = Model::new(a);
    (0..2).find_map(|s| {
        side_contradiction(&m, s).map(|message| FieldError {
            field: format!("orthoses.{}.angle_deg", SIDE_NAME[s]),
            message,
        })
    })
}

fn side_contradiction(m: &Model, s: usize) -> Option<String> {
    match m.orthoses[s] {
        Orthosis::RigidAfo { angle_deg, .. } => {
            let i = leg_coordinate(s, LegCoord::Ankle);
            let (lo, hi) = (deg(m.bounds.lower[i]), deg(m.bounds.upper[i]));
            (angle_deg > hi + 1e-9 || angle_deg < lo - 1e-9).then(|| {
                format!(
                    "the rigid AFO on the {} side holds the ankle at {angle_deg} deg (dorsiflexion \
                     positive), outside its passive range of {lo:.0} to {hi:.0} deg",
                    SIDE_NAME[s]
                )
            })
        }
        Orthosis::KneeLock { angle_deg } => {
            let i = leg_coordinate(s, LegCoord::Knee);
            let (lo, hi) = (-deg(m.bounds.upper[i]), -deg(m.bounds.lower[i]));
            (angle_deg > hi + 1e-9 || angle_deg < lo - 1e-9).then(|| {
                format!(
                    "the knee lock on the {} side holds the knee at {angle_deg} deg of flexion, \
                     outside its passive range of {lo:.0} to {hi:.0} deg of flexion",
                    SIDE_NAME[s]
                )
            })
        }
        _ => None,
    }
}

/// A clinician-readable reason for a failed solve: which limits of the assessment are active
/// and which requirement could not be met.
pub(crate) fn diagnose(p: &PostureProblem, a: &Assessment, sol: &Solution) -> String {
    let m = &p.model;
    // Limiting features of the assessment.
    let mut features: Vec<String> = Vec::new();
    let roms = [&a.rom_deg.right, &a.rom_deg.left];
    let mut contracture = |name: &str, vals: [f64; 2], what: &str| {
        let c: Vec<f64> = vals.iter().map(|v| (-v).max(0.0)).collect();
        if c[0] > 0.0 && c[1] > 0.0 {
            if (c[0] - c[1]).abs() < 0.5 {
                features.push(format!(
                    "{what} contracture of {:.0} deg on both sides",
                    c[0]
                ));
            } else {
                features.push(format!(
                    "{what} contractures of {:.0} deg (right) and {:.0} deg (left)",
                    c[0], c[1]
                ));
            }
        } else {
            for s in 0..2 {
                if c[s] > 0.0 {
                    features.push(format!(
                        "{what} contracture of {:.0} deg on the {} side",
                        c[s], SIDE_NAME[s]
                    ));
                }
            }
        }
        let _ = name;
    };
    contracture(
        "knee",
        [roms[0].knee_extension_max, roms[1].knee_extension_max],
        "knee flexion",
    );
    contracture(
        "hip",
        [roms[0].hip_extension_max, roms[1].hip_extension_max],
        "hip flexion",
    );
    contracture(
        "ankle",
        [
            roms[0].ankle_dorsiflexion_max,
            roms[1].ankle_dorsiflexion_max,
        ],
        "plantarflexion (equinus)",
    );
    contracture(
        "ankle_df",
        [
            roms[0].ankle_plantarflexion_max,
            roms[1].ankle_plantarflexion_max,
        ],
        "dorsiflexion",
    );
    for s in 0..2 {
        let weak: Vec<&str> = (0..N_GROUPS)
            .filter(|&g| m.strength[s][g] < 0.15)
            .map(|g| GROUP_KEYS[g])
            .collect();
        if !weak.is_empty() {
            features.push(format!(
                "very weak muscle groups on the {} side ({})",
                SIDE_NAME[s],
                weak.join(", ")
            ));
        }
        let (kind, _) = orthosis_name(&m.orthoses[s]);
        if kind != "none" {
            features.push(format!("the {} orthosis ({kind})", SIDE_NAME[s]));
        }
    }
    if m.leg_length_difference.abs() > 0.0 {
        features.push(format!(
            "a leg-length difference of {:.0} mm",
            m.leg_length_difference.abs() * 1000.0
        ));
    }
    // Which requirement failed: (clause, is it the centre of mass over the feet).
    let mut failed = (
        "the body cannot be held in static equilibrium".to_string(),
        false,
    );
    if let Some(v) = sol.worst_violations.first()
        && let ViolationKind::Constraint(r) = v.kind
        && let Some((block, k)) = row_block(r)
    {
        use RowBlock as B;
        match block {
            B::TotalForce
            | B::TotalMoment
            | B::ContactWrench
            | B::CentreOfMass
            | B::BaseOfSupport
            | B::BaseOfSupportSum => {
                failed = (
                    "the centre of mass cannot be brought over the feet".into(),
                    true,
                )
            }
            B::JointEquilibrium => {
                failed = (
                    format!(
                        "the muscles cannot hold the {}",
                        coordinate_phrase(row::JOINT + k)
                    ),
                    false,
                )
            }
            B::FootOnSupport => {
                failed = (
                    "both feet cannot be placed flat on their support".into(),
                    false,
                )
            }
            B::OrthosisLaw => {
                failed = (
                    "the orthosis cannot be worn in any balanced posture".into(),
                    false,
                )
            }
            B::Gauge | B::Friction | B::StanceWidth | B::Stability => {}
        }
    }
    if sol.status != Status::Infeasible {
        let status = sol.status.as_str().replace('_', " ");
        if features.is_empty() {
            return format!(
                "the solver stopped ({status}) before finding a posture in equilibrium"
            );
        }
        return format!(
            "the solver stopped ({status}); limiting factors: {}",
            features.join("; ")
        );
    }
    match (features.is_empty(), failed.1) {
        (true, _) => format!("no standing posture exists: {}", failed.0),
        (false, true) => format!(
            "{} keep{} the centre of mass off the feet",
            features.join(" and "),
            if features.len() == 1 { "s" } else { "" }
        ),
        (false, false) => format!("{}: {}", features.join(" and "), failed.0),
    }
}

fn coordinate_phrase(i: usize) -> String {
    if i >= LUMBAR {
        return "lumbar spine".into();
    }
    let s = (i - 6) / 6;
    let joint = match (i - 6) % 6 {
        0..=2 => "hip",
        3 => "knee",
        4 => "ankle",
        _ => "subtalar joint",
    };
    format!("{} {joint}", SIDE_NAME[s])
}

/// The limits the point of a failed solve violates, in clinical words, worst first.
pub(crate) fn violated_limits(sol: &Solution) -> Vec<ViolatedLimit> {
    sol.worst_violations
        .iter()
        .map(|v| ViolatedLimit {
            limit: limit_name(v.kind),
            amount: v.amount,
        })
        .collect()
}

/// A clinician-readable name of a constraint row or variable bound of the posture NLP, by the
/// block of the layout it is in ([`crate::layout`]).
fn limit_name(kind: ViolationKind) -> String {
    match kind {
        ViolationKind::Constraint(r) => match row_block(r) {
            Some((block, k)) => row_limit_name(block, k),
            None => format!("constraint {r}"),
        },
        ViolationKind::Bound(j) => match var_block(j) {
            Some((block, k)) => bound_limit_name(block, k),
            None => format!("bound of variable {j}"),
        },
    }
}

fn row_limit_name(block: RowBlock, k: usize) -> String {
    use RowBlock as B;
    match block {
        B::TotalForce => "balance of the forces on the whole body".into(),
        B::TotalMoment => {
            "balance of the moments on the whole body (centre of mass over the feet)".into()
        }
        B::JointEquilibrium => format!("equilibrium of the {}", coordinate_phrase(row::JOINT + k)),
        B::ContactWrench => format!(
            "ground contact of the {} foot (contact forces and moments)",
            SIDE_NAME[k / 6]
        ),
        B::FootOnSupport => format!("{} foot flat on its support", SIDE_NAME[k / 6]),
        B::CentreOfMass => "position of the centre of mass".into(),
        B::BaseOfSupport | B::BaseOfSupportSum => {
            "centre of mass inside the base of support".into()
        }
        B::OrthosisLaw => format!("moment of the {} orthosis", SIDE_NAME[k]),
        B::Gauge => "placement of the feet on the floor".into(),
        B::Friction => format!("friction under the {} foot (no sliding)", SIDE_NAME[k / 16]),
        B::StanceWidth => "minimum stance width (the feet do not cross)".into(),
        B::Stability => "static stability (ankle stiffness against the body's weight)".into(),
    }
}

fn bound_limit_name(block: VarBlock, k: usize) -> String {
    use VarBlock as B;
    match block {
        B::Coordinates if !is_translation(k) => {
            format!("passive range of motion of {}", COORDINATES[k])
        }
        B::Coordinates => format!("range of the pelvis position ({})", COORDINATES[k]),
        B::LegActivations => format!(
            "activation of {}_{} between 0 and 1",
            GROUP_KEYS[k % N_GROUPS],
            SIDE_KEY[k / N_GROUPS]
        ),
        B::TrunkActivations => format!("activation of {} between 0 and 1", TRUNK_GROUPS[k].0),
        B::ContactForces => format!(
            "contact forces of the {} foot (the ground only pushes)",
            SIDE_NAME[k / 12]
        ),
        B::ContactWrenches => format!("contact wrench of the {} foot", SIDE_NAME[k / 6]),
        B::OrthosisMoments => format!("moment of the {} orthosis", SIDE_NAME[k]),
        B::FootPlacement => format!("placement of the {} foot", SIDE_NAME[k / 3]),
        B::CentreOfMass => "position of the centre of mass".into(),
        B::BaseOfSupportWeights => "centre of mass inside the base of support".into(),
    }
}
