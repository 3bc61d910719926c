//! What limits a posture: the sensitivity of the optimal cost to each clinical limit of the
//! assessment (a passive range of motion, the strength of a weak function, an orthosis angle,
//! the required centre-of-mass margin inside the base of support), from the multipliers of the
//! optimum.
//!
//! By the envelope theorem (e.g. Nocedal J., Wright S.J., Numerical Optimization, 2nd ed.,
//! Springer 2006, sect. 12.8), at a KKT point the derivative of the optimal cost with respect to
//! a parameter `p` of the problem is the partial derivative of the Lagrangian at fixed primal
//! and dual variables:
//!
//! `dC*/dp = df/dp + lambda' (dg/dp - db_g/dp) - z' db_x/dp`,
//!
//! with the solver's convention `L = f + lambda' g + z' x` ([`motus_nlp::Solution`]), `b_g` the
//! active bound of each constraint row and `b_x` that of each variable. A clinical limit enters
//! the problem in several places at once (a knee contracture is a bound on the knee coordinate
//! and also shifts the Riener-Edrich passive moments), so the partial derivative is taken by a
//! one-sided difference of the Lagrangian between the problem built from the assessment and the
//! problem built with the limit relaxed by [`STEP`] units, both evaluated at the optimum. No
//! re-solve is needed; `tests/limits.rs` checks the sensitivities against re-solves.

use crate::assessment::{Assessment, Function, Orthosis, Percent, RangeOfMotion, StrengthValue};
use crate::curves::LegCoord;
use crate::model::{COORDINATES, leg_coordinate};
use crate::problem::PostureProblem;
use crate::solve::SolveOptions;
use motus_nlp::ad::Elements;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Relaxation (in units of the limit) of the one-sided difference: small against one unit, large
/// against rounding (the Lagrangian terms are O(1)).
pub const STEP: f64 = 1e-3;

/// Limits whose relaxation by one unit lowers the cost by less than this fraction are not listed.
pub const MIN_SHARE: f64 = 1e-3;

/// A coordinate within this many degrees of its passive range limit counts as nearly at it.
pub const NEAR_LIMIT_DEG: f64 = 2.0;

/// One limit of the posture and how much it costs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Limit {
    /// `range_of_motion`, `strength`, `orthosis` or `base_of_support`.
    pub kind: String,
    /// `right` or `left` (absent for the base of support).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<String>,
    /// The input that sets the limit, as a path into the assessment (e.g.
    /// `rom_deg.right.knee_extension_max`) or the options (`options.bos_margin_m`).
    pub input: String,
    /// The gait2392 coordinate the limit acts on (range of motion and orthoses).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinate: Option<String>,
    /// The muscle function (strength limits), e.g. `plantarflexion`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub function: Option<String>,
    /// The current value of the limit, in `unit`.
    pub value: f64,
    /// `deg`, `percent of normal strength` or `mm`.
    pub unit: String,
    /// How the limit is relaxed by one unit, in words (e.g. "1 deg more knee extension").
    pub relaxation: String,
    /// Change of the optimal cost when the limit is relaxed by one unit (negative: relaxing it
    /// lowers the muscle effort), from the multipliers of the optimum.
    pub d_cost_per_unit: f64,
    /// The fraction of the cost one unit of relaxation removes, `-d_cost_per_unit / cost`.
    pub share_of_cost: f64,
    /// One sentence for the clinician.
    pub sentence: String,
    /// Orthosis limits: +1 when relaxing increases the orthosis angle, -1 when it decreases it
    /// (the direction that lowers the cost; named in `relaxation`).
    #[serde(skip)]
    direction: f64,
}

/// A parameter of the problem that a limit sets, and how one unit relaxes it.
#[derive(Debug, Clone, Copy)]
enum Param {
    /// Side, leg coordinate, upper (true) or lower end of the range.
    Rom(usize, LegCoord, bool),
    /// Side and function: strength in percent of normal.
    Strength(usize, Function),
    /// Side and direction (+1: the orthosis angle increases).
    OrthosisAngle(usize, f64),
    /// The required COM margin inside the base of support (relaxed: smaller).
    BosMargin,
}

const SIDE: [&str; 2] = ["right", "left"];

const FUNCTIONS: [(Function, &str, &str); 11] = [
    (Function::Dorsiflexion, "dorsiflexion", "dorsiflexor"),
    (Function::Plantarflexion, "plantarflexion", "plantarflexor"),
    (Function::KneeFlexion, "knee_flexion", "knee flexor"),
    (Function::KneeExtension, "knee_extension", "knee extensor"),
    (Function::HipFlexion, "hip_flexion", "hip flexor"),
    (Function::HipExtension, "hip_extension", "hip extensor"),
    (Function::HipAbduction, "hip_abduction", "hip abductor"),
    (Function::HipAdduction, "hip_adduction", "hip adductor"),
    (
        Function::HipInternalRotation,
        "hip_internal_rotation",
        "hip internal rotator",
    ),
    (
        Function::HipExternalRotation,
        "hip_external_rotation",
        "hip external rotator",
    ),
    (Function::Eversion, "eversion", "everter"),
];

const LEG_COORDS: [LegCoord; 6] = [
    LegCoord::HipFlexion,
    LegCoord::HipAdduction,
    LegCoord::HipRotation,
    LegCoord::Knee,
    LegCoord::Ankle,
    LegCoord::Subtalar,
];

/// The range-of-motion field that bounds leg coordinate `c` at its upper (`hi`) or lower end,
/// with the words of "1 deg more ..." (see [`RangeOfMotion::coordinate_bounds_deg`]: every field
/// is a maximum, so increasing it widens the range).
fn rom_field(
    rom: &mut RangeOfMotion,
    c: LegCoord,
    hi: bool,
) -> (&'static str, &'static str, &mut f64) {
    use LegCoord as L;
    match (c, hi) {
        (L::HipFlexion, true) => ("hip_flexion_max", "hip flexion", &mut rom.hip_flexion_max),
        (L::HipFlexion, false) => (
            "hip_extension_max",
            "hip extension",
            &mut rom.hip_extension_max,
        ),
        (L::HipAdduction, true) => (
            "hip_adduction_max",
            "hip adduction",
            &mut rom.hip_adduction_max,
        ),
        (L::HipAdduction, false) => (
            "hip_abduction_max",
            "hip abduction",
            &mut rom.hip_abduction_max,
        ),
        (L::HipRotation, true) => (
            "hip_internal_rotation_max",
            "hip internal rotation",
            &mut rom.hip_internal_rotation_max,
        ),
        (L::HipRotation, false) => (
            "hip_external_rotation_max",
            "hip external rotation",
            &mut rom.hip_external_rotation_max,
        ),
        (L::Knee, true) => (
            "knee_extension_max",
            "knee extension",
            &mut rom.knee_extension_max,
        ),
        (L::Knee, false) => (
            "knee_flexion_max",
            "knee flexion",
            &mut rom.knee_flexion_max,
        ),
        (L::Ankle, true) => (
            "ankle_dorsiflexion_max",
            "ankle dorsiflexion",
            &mut rom.ankle_dorsiflexion_max,
        ),
        (L::Ankle, false) => (
            "ankle_plantarflexion_max",
            "ankle plantarflexion",
            &mut rom.ankle_plantarflexion_max,
        ),
        (L::Subtalar, true) => (
            "subtalar_inversion_max",
            "subtalar inversion",
            &mut rom.subtalar_inversion_max,
        ),
        (L::Subtalar, false) => (
            "subtalar_eversion_max",
            "subtalar eversion",
            &mut rom.subtalar_eversion_max,
        ),
    }
}

fn strength_field(st: &mut crate::assessment::Strength, f: Function) -> &mut StrengthValue {
    match f {
        Function::Dorsiflexion => &mut st.dorsiflexion,
        Function::Plantarflexion => &mut st.plantarflexion,
        Function::KneeFlexion => &mut st.knee_flexion,
        Function::KneeExtension => &mut st.knee_extension,
        Function::HipFlexion => &mut st.hip_flexion,
        Function::HipExtension => &mut st.hip_extension,
        Function::HipAbduction => &mut st.hip_abduction,
        Function::HipAdduction => &mut st.hip_adduction,
        Function::HipInternalRotation => &mut st.hip_internal_rotation,
        Function::HipExternalRotation => &mut st.hip_external_rotation,
        Function::Eversion => &mut st.eversion,
    }
}

fn orthosis_angle(o: &mut Orthosis) -> Option<&mut f64> {
    match o {
        Orthosis::RigidAfo { angle_deg, .. } | Orthosis::KneeLock { angle_deg } => Some(angle_deg),
        _ => None,
    }
}

/// The assessment and options with `param` relaxed by `units`.
fn relaxed(
    a: &Assessment,
    o: &SolveOptions,
    param: Param,
    units: f64,
) -> (Assessment, SolveOptions) {
    let (mut a, mut o) = (a.clone(), o.clone());
    match param {
        Param::Rom(s, c, hi) => {
            let rom = if s == 0 {
                &mut a.rom_deg.right
            } else {
                &mut a.rom_deg.left
            };
            *rom_field(rom, c, hi).2 += units;
        }
        Param::Strength(s, f) => {
            let factor = a.strength.factor(s, f);
            let st = if s == 0 {
                &mut a.strength.right
            } else {
                &mut a.strength.left
            };
            *strength_field(st, f) = StrengthValue::Percent(Percent {
                percent: factor * 100.0 + units,
            });
        }
        Param::OrthosisAngle(s, dir) => {
            let or = if s == 0 {
                &mut a.orthoses.right
            } else {
                &mut a.orthoses.left
            };
            if let Some(angle) = orthosis_angle(or) {
                *angle += dir * units;
            }
        }
        Param::BosMargin => o.bos_margin_m -= units * 1e-3,
    }
    (a, o)
}

/// The objective and constraint values of a problem at `x`.
fn evaluate(p: &PostureProblem, x: &[f64]) -> (f64, Vec<f64>) {
    let mut g = vec![0.0; p.num_constraints()];
    let mut f = 0.0;
    for e in 0..p.num_elements() {
        let xe: Vec<f64> = p.element_variables(e).iter().map(|&v| x[v]).collect();
        let rows = p.element_constraints(e);
        let mut ge = vec![0.0; rows.len()];
        f += p.eval_element(e, &xe, &mut ge);
        for (r, v) in rows.into_iter().zip(ge) {
            g[r] += v;
        }
    }
    (f, g)
}

/// The Lagrangian of `p` at the optimum, with each bound taken where its multiplier says it is
/// active (`lambda > 0` or `z > 0`: the upper bound; the lower one otherwise). A bound that is
/// infinite carries no multiplier and is left out.
fn lagrangian(p: &PostureProblem, x: &[f64], lambda: &[f64], z: &[f64]) -> f64 {
    let (f, g) = evaluate(p, x);
    let (n, m) = (p.num_variables(), p.num_constraints());
    let (mut gl, mut gu, mut xl, mut xu) = (vec![0.0; m], vec![0.0; m], vec![0.0; n], vec![0.0; n]);
    p.constraint_bounds(&mut gl, &mut gu);
    p.variable_bounds(&mut xl, &mut xu);
    let mut l = f;
    for r in 0..m {
        let b = if lambda[r] > 0.0 { gu[r] } else { gl[r] };
        if b.is_finite() {
            l += lambda[r] * (g[r] - b);
        }
    }
    for j in 0..n {
        let b = if z[j] > 0.0 { xu[j] } else { xl[j] };
        if b.is_finite() && z[j] != 0.0 {
            l += z[j] * (x[j] - b);
        }
    }
    l
}

/// The limits of the optimum `(x, lambda, z)` of `problem` (built from `a` and `o` by
/// [`crate::solve::build_problem`]) with cost `cost`, most important first.
pub fn limits(
    a: &Assessment,
    o: &SolveOptions,
    problem: &PostureProblem,
    x: &[f64],
    lambda: &[f64],
    z: &[f64],
    cost: f64,
) -> Vec<Limit> {
    let base = lagrangian(problem, x, lambda, z);
    let sensitivity = |param: Param| {
        let (a2, o2) = relaxed(a, o, param, STEP);
        let p2 = crate::solve::build_problem(&a2, &o2);
        (lagrangian(&p2, x, lambda, z) - base) / STEP
    };
    let m = &problem.model;
    let mut out = Vec::new();
    let push = |out: &mut Vec<Limit>, d: f64, mut l: Limit| {
        let share = -d / cost.abs().max(1e-12);
        if share >= MIN_SHARE {
            l.d_cost_per_unit = d;
            l.share_of_cost = share;
            l.sentence = format!(
                "{}: {} would lower the muscle effort by about {:.1} %.",
                l.sentence,
                l.relaxation,
                100.0 * share
            );
            out.push(l);
        }
    };
    let normal = RangeOfMotion::default();
    for s in 0..2 {
        let side = SIDE[s];
        // Ranges of motion: a coordinate at or near its limit, or a range narrower than normal
        // (a contracture also shifts the passive moments inside the range).
        for c in LEG_COORDS {
            let j = leg_coordinate(s, c);
            for hi in [true, false] {
                let bound = if hi {
                    m.bounds.upper[j]
                } else {
                    m.bounds.lower[j]
                };
                let near = (x[j] - bound).abs().to_degrees() <= NEAR_LIMIT_DEG;
                let mut rom = [&a.rom_deg.right, &a.rom_deg.left][s].clone();
                let mut normal_rom = normal.clone();
                let (field, words, value) = rom_field(&mut rom, c, hi);
                let value = *value;
                let narrowed = value < *rom_field(&mut normal_rom, c, hi).2 - 1e-9;
                if !(near || narrowed) {
                    continue;
                }
                let d = sensitivity(Param::Rom(s, c, hi));
                push(
                    &mut out,
                    d,
                    Limit {
                        kind: "range_of_motion".into(),
                        side: Some(side.into()),
                        input: format!("rom_deg.{side}.{field}"),
                        coordinate: Some(COORDINATES[j].into()),
                        function: None,
                        value,
                        unit: "deg".into(),
                        relaxation: format!("1 deg more {words}"),
                        d_cost_per_unit: 0.0,
                        share_of_cost: 0.0,
                        direction: 0.0,
                        sentence: format!(
                            "The {side} {words} range of {value:.0} deg limits this posture"
                        ),
                    },
                );
            }
        }
        // Strength of the functions weaker than normal.
        for (f, name, words) in FUNCTIONS {
            let factor = a.strength.factor(s, f);
            if factor >= 1.0 - 1e-12 {
                continue;
            }
            let d = sensitivity(Param::Strength(s, f));
            let value = 100.0 * factor;
            push(
                &mut out,
                d,
                Limit {
                    kind: "strength".into(),
                    side: Some(side.into()),
                    input: format!("strength.{side}.{name}"),
                    coordinate: None,
                    function: Some(name.into()),
                    value,
                    unit: "percent of normal strength".into(),
                    relaxation: format!("1 % more {words} strength"),
                    d_cost_per_unit: 0.0,
                    share_of_cost: 0.0,
                    direction: 0.0,
                    sentence: format!(
                        "The {side} {words}s at {value:.0} % of normal strength limit this posture"
                    ),
                },
            );
        }
        // The angle an orthosis holds: relaxed in the direction that lowers the cost.
        let orth = [&a.orthoses.right, &a.orthoses.left][s];
        let (coord, up, down) = match orth {
            Orthosis::RigidAfo { .. } => (LegCoord::Ankle, "dorsiflexion", "plantarflexion"),
            Orthosis::KneeLock { .. } => (LegCoord::Knee, "flexion", "extension"),
            _ => continue,
        };
        let value = orthosis_angle(&mut orth.clone()).map_or(0.0, |v| *v);
        let plus = sensitivity(Param::OrthosisAngle(s, 1.0));
        let (dir, d) = if plus <= 0.0 {
            (1.0, plus)
        } else {
            (-1.0, sensitivity(Param::OrthosisAngle(s, -1.0)))
        };
        let words = if dir > 0.0 { up } else { down };
        let kind = if coord == LegCoord::Ankle {
            "rigid AFO"
        } else {
            "knee lock"
        };
        push(
            &mut out,
            d,
            Limit {
                kind: "orthosis".into(),
                side: Some(side.into()),
                input: format!("orthoses.{side}.angle_deg"),
                coordinate: Some(COORDINATES[leg_coordinate(s, coord)].into()),
                function: None,
                value,
                unit: "deg".into(),
                relaxation: format!("setting it 1 deg more in {words}"),
                d_cost_per_unit: 0.0,
                share_of_cost: 0.0,
                direction: dir,
                sentence: format!("The {side} {kind} at {value:.0} deg limits this posture"),
            },
        );
    }
    if o.bos_margin_m > STEP * 1e-3 {
        let d = sensitivity(Param::BosMargin);
        let value = o.bos_margin_m * 1e3;
        push(
            &mut out,
            d,
            Limit {
                kind: "base_of_support".into(),
                side: None,
                input: "options.bos_margin_m".into(),
                coordinate: None,
                function: None,
                value,
                unit: "mm".into(),
                relaxation: "1 mm less margin".into(),
                d_cost_per_unit: 0.0,
                share_of_cost: 0.0,
                direction: 0.0,
                sentence: format!(
                    "Keeping the centre of mass {value:.0} mm inside the edge of the base of support limits this posture"
                ),
            },
        );
    }
    out.sort_by(|p, q| q.share_of_cost.total_cmp(&p.share_of_cost));
    out
}

/// The assessment and options with the limit `l` (an entry of [`limits`] for `a` and `o`)
/// relaxed by `units`: what a re-solve needs to check the reported sensitivity.
pub fn relax(
    a: &Assessment,
    o: &SolveOptions,
    l: &Limit,
    units: f64,
) -> (Assessment, SolveOptions) {
    let s = usize::from(l.side.as_deref() == Some("left"));
    let param = match l.kind.as_str() {
        "range_of_motion" => {
            let field = l.input.rsplit('.').next().unwrap_or_default();
            let found = LEG_COORDS
                .iter()
                .flat_map(|&c| [(c, true), (c, false)])
                .find(|&(c, hi)| rom_field(&mut RangeOfMotion::default(), c, hi).0 == field);
            match found {
                Some((c, hi)) => Param::Rom(s, c, hi),
                None => return (a.clone(), o.clone()),
            }
        }
        "strength" => match FUNCTIONS
            .iter()
            .find(|f| Some(f.1) == l.function.as_deref())
        {
            Some(f) => Param::Strength(s, f.0),
            None => return (a.clone(), o.clone()),
        },
        "orthosis" => Param::OrthosisAngle(s, l.direction),
        _ => Param::BosMargin,
    };
    relaxed(a, o, param, units)
}
