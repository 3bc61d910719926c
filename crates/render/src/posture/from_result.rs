//! Builds a [`PostureScene`] from a posture result as JSON (the result of `motus solve
//! posture` and of job kind `posture`, issue 4 item 3), so that the service can draw a result
//! without this crate depending on the posture model.
//!
//! Read from the result: `body_weight_n`, `com_m`, `bos_margin_m`, `status`, `cost`,
//! `clinical_angles_deg`, `activations` (keyed `<group>_<side>`), `ground_reaction`
//! (`{"r": {"force_n", "cop_m"}, "l": ...}`) and the drawing section `geometry`:
//!
//! ```json
//! "geometry": {
//!   "points_m": {"pelvis": [x, y, z], "lumbar": [...], "head_top": [...],
//!                "hip_r": [...], "knee_r": [...], "ankle_r": [...], "heel_r": [...],
//!                "toe_r": [...], ... "_l" ...},
//!   "segments": [{"name": "thigh_r", "from": "hip_r", "to": "knee_r"}, ...],
//!   "feet": {"r": {"sole_m": [[x, y, z], ...], "contacts_m": [...], "support_m": [...]},
//!            "l": {...}},
//!   "base_of_support_m": [[x, y, z], ...]
//! }
//! ```
//!
//! `segments` may be left out: the gait2392 skeleton is then drawn between the points present.
//! Orthoses and heel lifts come from the assessment the result was computed for (its
//! `orthoses` and `heel_lift_mm`, as in the assessment schema), given separately or embedded
//! in the result as `assessment`.

use super::scene::*;
use serde_json::{Map, Value};
use std::collections::BTreeMap;

/// A result that cannot be turned into a figure: which field and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ResultError {
    /// JSON path in the result, e.g. `geometry.points_m.knee_r`.
    pub field: String,
    pub message: String,
}

fn err(field: impl Into<String>, message: impl Into<String>) -> ResultError {
    ResultError {
        field: field.into(),
        message: message.into(),
    }
}

fn number(v: &Value, field: &str) -> Result<f64, ResultError> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| err(field, "must be a finite number"))
}

fn vec3(v: &Value, field: &str) -> Result<[f64; 3], ResultError> {
    let a = v
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| err(field, "must be an array [x, y, z] of 3 numbers, m"))?;
    Ok([
        number(&a[0], &format!("{field}[0]"))?,
        number(&a[1], &format!("{field}[1]"))?,
        number(&a[2], &format!("{field}[2]"))?,
    ])
}

fn polygon(v: Option<&Value>, field: &str) -> Result<Vec<[f64; 3]>, ResultError> {
    match v {
        None | Some(Value::Null) => Ok(Vec::new()),
        Some(Value::Array(a)) => a
            .iter()
            .enumerate()
            .map(|(i, p)| vec3(p, &format!("{field}[{i}]")))
            .collect(),
        Some(_) => Err(err(field, "must be an array of [x, y, z] points")),
    }
}

fn object<'a>(v: &'a Value, field: &str) -> Result<&'a Map<String, Value>, ResultError> {
    v.as_object().ok_or_else(|| err(field, "must be an object"))
}

/// Display names of the 15 leg groups of Table 2.1 (gait2392 grouping, `data/gait2392`),
/// in order, by their result key without the side suffix.
pub const LEG_GROUPS: [(&str, &str); 15] = [
    ("1_dorsiflexors", "Dorsiflexors"),
    ("2_gastrocnemius", "Gastrocnemius"),
    ("3_other_plantarflexors", "Other plantarflexors"),
    ("4_hamstrings_biart", "Hamstrings"),
    ("5_glut_max23", "Gluteus max. 2, 3"),
    ("6_rect_fem", "Rectus femoris"),
    ("7_vasti", "Vasti"),
    ("8_adductors", "Adductors"),
    ("9_gmed1_gmin1_sar_tfl", "Gmed 1, Gmin 1, sartorius, TFL"),
    ("10_add_mag", "Adductor magnus"),
    ("11_gmed3_gmax1_gmin3", "Gmed 3, Gmax 1, Gmin 3"),
    ("12_gmed2_gmin2_peri", "Gmed 2, Gmin 2, piriformis"),
    ("13_quadfem_gem", "Quadratus femoris, gemelli"),
    ("14_bifemsh", "Biceps femoris short head"),
    ("15_iliopsoas", "Iliopsoas"),
];

/// How a clinical angle key of the result is printed: label, side, callout point, plane.
fn angle_meta(key: &str) -> (String, Option<Side>, Option<String>, Plane) {
    let (base, side) = split_side(key);
    let sfx = side.map(|s| s.suffix()).unwrap_or("");
    let at = |p: &str| {
        Some(if sfx.is_empty() {
            p.to_owned()
        } else {
            format!("{p}_{sfx}")
        })
    };
    match base {
        "knee_flexion" => ("Knee flexion".into(), side, at("knee"), Plane::Sagittal),
        "hip_flexion" => ("Hip flexion".into(), side, at("hip"), Plane::Sagittal),
        "ankle_dorsiflexion" => (
            "Ankle dorsiflexion".into(),
            side,
            at("ankle"),
            Plane::Sagittal,
        ),
        "shank_to_vertical" => ("Shank to vertical".into(), side, None, Plane::Sagittal),
        "pelvic_tilt" => (
            "Pelvic tilt (anterior +)".into(),
            None,
            Some("pelvis".into()),
            Plane::Sagittal,
        ),
        "pelvic_obliquity" => (
            "Pelvic obliquity".into(),
            None,
            Some("pelvis".into()),
            Plane::Frontal,
        ),
        "trunk_inclination" => (
            "Trunk inclination (forward +)".into(),
            None,
            Some("lumbar".into()),
            Plane::Sagittal,
        ),
        other => (humanize(other), side, None, Plane::Sagittal),
    }
}

/// `knee_flexion_r` -> (`knee_flexion`, right).
fn split_side(key: &str) -> (&str, Option<Side>) {
    if let Some(b) = key.strip_suffix("_r") {
        (b, Some(Side::Right))
    } else if let Some(b) = key.strip_suffix("_l") {
        (b, Some(Side::Left))
    } else {
        (key, None)
    }
}

/// `hip_adduction` -> "Hip adduction"; a leading group number is dropped.
fn humanize(key: &str) -> String {
    let trimmed = key.trim_start_matches(|c: char| c.is_ascii_digit() || c == '_');
    let words = trimmed.replace('_', " ");
    let mut c = words.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => key.to_owned(),
    }
}

/// Activations keyed `<group>_<side>` (and trunk groups) into chart groups: the 15 leg groups
/// in Table 2.1 order, then paired trunk groups (`trunk_right_x`/`trunk_left_x`), then
/// midline groups, then anything else in key order.
fn activation_groups(acts: &Map<String, Value>) -> Result<Vec<ActivationGroup>, ResultError> {
    let mut groups: Vec<(String, ActivationGroup)> = Vec::new();
    let mut put = |key: String, label: String, side: Option<Side>, v: Option<f64>| {
        let g = match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g,
            None => {
                groups.push((
                    key,
                    ActivationGroup {
                        label,
                        right: None,
                        left: None,
                        midline: None,
                    },
                ));
                &mut groups.last_mut().expect("just pushed").1
            }
        };
        match side {
            Some(Side::Right) => g.right = v,
            Some(Side::Left) => g.left = v,
            None => g.midline = v,
        }
    };
    // Leg groups first, in their table order, so that the chart always reads the same way.
    for (key, label) in LEG_GROUPS {
        for side in [Side::Right, Side::Left] {
            let k = format!("{key}_{}", side.suffix());
            if let Some(v) = acts.get(&k) {
                let v = match v {
                    Value::Null => None,
                    v => Some(number(v, &format!("activations.{k}"))?),
                };
                put(key.to_owned(), label.to_owned(), Some(side), v);
            }
        }
    }
    for (k, v) in acts {
        let (base, side) = split_side(k);
        if LEG_GROUPS.iter().any(|(g, _)| *g == base) && side.is_some() {
            continue;
        }
        let v = match v {
            Value::Null => None,
            v => Some(number(v, &format!("activations.{k}"))?),
        };
        if let Some(rest) = k.strip_prefix("trunk_right_") {
            put(
                format!("trunk_{rest}"),
                humanize(&format!("trunk_{rest}")),
                Some(Side::Right),
                v,
            );
        } else if let Some(rest) = k.strip_prefix("trunk_left_") {
            put(
                format!("trunk_{rest}"),
                humanize(&format!("trunk_{rest}")),
                Some(Side::Left),
                v,
            );
        } else {
            put(base.to_owned(), humanize(base), side, v);
        }
    }
    Ok(groups.into_iter().map(|(_, g)| g).collect())
}

/// The gait2392 skeleton between the points present.
fn default_segments(points: &BTreeMap<String, [f64; 3]>) -> Vec<Segment> {
    let mut out = Vec::new();
    let mut add = |name: &str, from: &str, to: &str, side: Option<Side>| {
        if points.contains_key(from) && points.contains_key(to) {
            out.push(Segment {
                name: name.to_owned(),
                from: from.to_owned(),
                to: to.to_owned(),
                side,
            });
        }
    };
    add("pelvis", "hip_r", "hip_l", None);
    add("pelvis", "pelvis", "hip_r", None);
    add("pelvis", "pelvis", "hip_l", None);
    add("pelvis", "pelvis", "lumbar", None);
    add("HAT", "lumbar", "head_top", None);
    for side in [Side::Right, Side::Left] {
        let s = side.suffix();
        add(
            &format!("thigh_{s}"),
            &format!("hip_{s}"),
            &format!("knee_{s}"),
            Some(side),
        );
        add(
            &format!("shank_{s}"),
            &format!("knee_{s}"),
            &format!("ankle_{s}"),
            Some(side),
        );
        add(
            &format!("foot_{s}"),
            &format!("ankle_{s}"),
            &format!("heel_{s}"),
            Some(side),
        );
        add(
            &format!("foot_{s}"),
            &format!("heel_{s}"),
            &format!("toe_{s}"),
            Some(side),
        );
        add(
            &format!("foot_{s}"),
            &format!("toe_{s}"),
            &format!("ankle_{s}"),
            Some(side),
        );
    }
    out
}

fn segments(v: &Value, points: &BTreeMap<String, [f64; 3]>) -> Result<Vec<Segment>, ResultError> {
    let field = "geometry.segments";
    let arr = v
        .as_array()
        .ok_or_else(|| err(field, "must be an array of {name, from, to}"))?;
    arr.iter()
        .enumerate()
        .map(|(i, s)| {
            let f = format!("{field}[{i}]");
            let get = |k: &str| {
                s.get(k)
                    .and_then(Value::as_str)
                    .map(str::to_owned)
                    .ok_or_else(|| err(format!("{f}.{k}"), "must be a point name"))
            };
            let (from, to) = (get("from")?, get("to")?);
            for (k, p) in [("from", &from), ("to", &to)] {
                if !points.contains_key(p) {
                    return Err(err(format!("{f}.{k}"), format!("unknown point '{p}'")));
                }
            }
            let name = s
                .get("name")
                .and_then(Value::as_str)
                .map(str::to_owned)
                .unwrap_or_else(|| format!("{from}-{to}"));
            let side = match s.get("side").and_then(Value::as_str) {
                Some("r" | "right") => Some(Side::Right),
                Some("l" | "left") => Some(Side::Left),
                _ => split_side(&name).1,
            };
            Ok(Segment {
                name,
                from,
                to,
                side,
            })
        })
        .collect()
}

fn orthosis(v: &Value, field: &str) -> Result<Option<Orthosis>, ResultError> {
    let kind = v
        .get("type")
        .and_then(Value::as_str)
        .ok_or_else(|| err(format!("{field}.type"), "must name the orthosis type"))?;
    let opt = |k: &str| -> Result<Option<f64>, ResultError> {
        match v.get(k) {
            None | Some(Value::Null) => Ok(None),
            Some(x) => number(x, &format!("{field}.{k}")).map(Some),
        }
    };
    let deg = |x: f64| format!("{:+.0}\u{b0}", x).replace('-', "\u{2212}");
    Ok(match kind {
        "none" => None,
        "rigid_afo" => Some(Orthosis {
            kind: OrthosisKind::RigidAfo,
            angle_deg: opt("angle_deg")?,
            detail: None,
        }),
        "afo_stops" => {
            let pf = opt("plantarflexion_stop_deg")?;
            let df = opt("dorsiflexion_stop_deg")?;
            let mut parts = Vec::new();
            if let Some(p) = pf {
                parts.push(format!("PF stop {}", deg(p)));
            }
            if let Some(d) = df {
                parts.push(format!("DF stop {}", deg(d)));
            }
            Some(Orthosis {
                kind: OrthosisKind::AfoStops,
                angle_deg: None,
                detail: Some(parts.join(", ")).filter(|s| !s.is_empty()),
            })
        }
        "afo_spring" => Some(Orthosis {
            kind: OrthosisKind::AfoSpring,
            angle_deg: opt("neutral_deg")?,
            detail: opt("stiffness_nm_per_deg")?.map(|k| format!("{k} N m/deg")),
        }),
        "knee_lock" => Some(Orthosis {
            kind: OrthosisKind::KneeLock,
            angle_deg: opt("angle_deg")?,
            detail: None,
        }),
        other => {
            return Err(err(
                format!("{field}.type"),
                format!("unknown orthosis type '{other}'"),
            ));
        }
    })
}

/// Builds the figure's scene from a posture result. `assessment` supplies orthoses and heel
/// lifts (else the result's embedded `assessment`, else none are drawn).
pub fn scene_from_result(
    result: &Value,
    assessment: Option<&Value>,
) -> Result<PostureScene, ResultError> {
    let body_weight_n = number(
        result.get("body_weight_n").unwrap_or(&Value::Null),
        "body_weight_n",
    )?;
    let com_m = vec3(result.get("com_m").unwrap_or(&Value::Null), "com_m")?;
    let bos_margin_m = match result.get("bos_margin_m") {
        None | Some(Value::Null) => None,
        Some(v) => Some(number(v, "bos_margin_m")?),
    };
    let geometry = result
        .get("geometry")
        .ok_or_else(|| err("geometry", "the result has no geometry section to draw"))?;
    let mut points = BTreeMap::new();
    for (name, p) in object(
        geometry.get("points_m").unwrap_or(&Value::Null),
        "geometry.points_m",
    )? {
        points.insert(name.clone(), vec3(p, &format!("geometry.points_m.{name}"))?);
    }
    let segments = match geometry.get("segments") {
        None | Some(Value::Null) => default_segments(&points),
        Some(v) => segments(v, &points)?,
    };
    let assessment = assessment.or_else(|| result.get("assessment"));
    let lift = |s: &str| -> Result<f64, ResultError> {
        match assessment
            .and_then(|a| a.get("heel_lift_mm"))
            .and_then(|h| h.get(s))
        {
            None | Some(Value::Null) => Ok(0.0),
            Some(v) => number(v, &format!("assessment.heel_lift_mm.{s}")),
        }
    };
    let feet_v = geometry.get("feet");
    let foot = |short: &str, long: &str| -> Result<Foot, ResultError> {
        let f = feet_v.and_then(|f| f.get(short));
        let base = format!("geometry.feet.{short}");
        Ok(Foot {
            sole: polygon(f.and_then(|f| f.get("sole_m")), &format!("{base}.sole_m"))?,
            contacts: polygon(
                f.and_then(|f| f.get("contacts_m")),
                &format!("{base}.contacts_m"),
            )?,
            support: polygon(
                f.and_then(|f| f.get("support_m")),
                &format!("{base}.support_m"),
            )?,
            heel_lift_mm: lift(long)?,
        })
    };
    let feet = Sided {
        right: foot("r", "right")?,
        left: foot("l", "left")?,
    };
    let base_of_support = polygon(
        geometry.get("base_of_support_m"),
        "geometry.base_of_support_m",
    )?;

    let mut grf = Sided::default();
    if let Some(g) = result.get("ground_reaction").filter(|g| !g.is_null()) {
        for (short, slot) in [("r", &mut grf.right), ("l", &mut grf.left)] {
            if let Some(f) = g.get(short).filter(|f| !f.is_null()) {
                let base = format!("ground_reaction.{short}");
                *slot = Some(GroundReaction {
                    cop_m: vec3(
                        f.get("cop_m").unwrap_or(&Value::Null),
                        &format!("{base}.cop_m"),
                    )?,
                    force_n: vec3(
                        f.get("force_n").unwrap_or(&Value::Null),
                        &format!("{base}.force_n"),
                    )?,
                });
            }
        }
    }

    let mut orthoses = Sided::default();
    if let Some(o) = assessment
        .and_then(|a| a.get("orthoses"))
        .filter(|o| !o.is_null())
    {
        for (long, slot) in [("right", &mut orthoses.right), ("left", &mut orthoses.left)] {
            if let Some(v) = o.get(long).filter(|v| !v.is_null()) {
                *slot = orthosis(v, &format!("assessment.orthoses.{long}"))?;
            }
        }
    }

    let mut annotations = Vec::new();
    if let Some(angles) = result.get("clinical_angles_deg").filter(|a| !a.is_null()) {
        for (k, v) in object(angles, "clinical_angles_deg")? {
            if v.is_null() {
                continue;
            }
            let value_deg = number(v, &format!("clinical_angles_deg.{k}"))?;
            let (label, side, at, plane) = angle_meta(k);
            annotations.push(Annotation {
                label,
                side,
                value_deg,
                at: at.filter(|p| points.contains_key(p)),
                plane,
            });
        }
        // Table order: the sagittal chain from foot to trunk, then the rest.
        let rank = |l: &str| {
            [
                "Ankle dorsiflexion",
                "Shank to vertical",
                "Knee flexion",
                "Hip flexion",
                "Pelvic tilt (anterior +)",
                "Pelvic obliquity",
                "Trunk inclination (forward +)",
            ]
            .iter()
            .position(|x| *x == l)
            .unwrap_or(99)
        };
        annotations.sort_by_key(|a| (rank(&a.label), a.side.map(|s| s == Side::Left)));
    }

    let activations = match result.get("activations") {
        None | Some(Value::Null) => Vec::new(),
        Some(a) => activation_groups(object(a, "activations")?)?,
    };

    let status = result.get("status").and_then(Value::as_str);
    let cost = result.get("cost").and_then(Value::as_f64);
    let subtitle = match (status, cost) {
        (Some(s), Some(c)) => Some(format!("Solver status: {s}; cost {c:.4}")),
        (Some(s), None) => Some(format!("Solver status: {s}")),
        _ => None,
    };

    Ok(PostureScene {
        title: "Predicted standing posture".to_owned(),
        subtitle,
        body_weight_n,
        points,
        segments,
        feet,
        base_of_support,
        com_m,
        bos_margin_m,
        grf,
        orthoses,
        annotations,
        activations,
    })
}

/// The posture figure of a result (see [`scene_from_result`]); the scene is validated first, so
/// a result that cannot be drawn faithfully is an error naming the field.
pub fn posture_svg_from_result(
    result: &Value,
    assessment: Option<&Value>,
) -> Result<String, ResultError> {
    let scene = scene_from_result(result, assessment)?;
    scene.validate().map_err(|e| ResultError {
        field: e.field,
        message: e.message,
    })?;
    Ok(super::posture_svg(&scene))
}
