//! A realistic scene of a standing adult (1.75 m, 75 kg) for the tests and the example.
//!
//! The geometry is built by planar forward kinematics from plausible quiet-standing angles
//! (a right rigid AFO at 5 deg dorsiflexion and a 10 mm heel lift under the left heel); the
//! centre of mass is the mass-weighted mean of segment centres (Winter's mass fractions), the
//! centres of pressure share it in x and split the weight by lateral lever arms, so that the
//! figure shows a mechanically consistent stance. The angles printed are measured back from
//! the built points.
#![allow(dead_code)]

use motus_render::posture::*;
use std::collections::BTreeMap;

pub const HEIGHT_M: f64 = 1.75;
pub const MASS_KG: f64 = 75.0;
pub const G: f64 = 9.81;

fn rad(d: f64) -> f64 {
    d.to_radians()
}

/// Convex hull in the (x, z) plane, keeping each point's y.
fn hull_xz(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[2].total_cmp(&b[2])));
    let cross = |o: [f64; 3], a: [f64; 3], b: [f64; 3]| {
        (a[0] - o[0]) * (b[2] - o[2]) - (a[2] - o[2]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 3]> = Vec::new();
    for &q in &p {
        while h.len() >= 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
            h.pop();
        }
        h.push(q);
    }
    let lower = h.len() + 1;
    for &q in p.iter().rev().skip(1) {
        while h.len() >= lower && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
            h.pop();
        }
        h.push(q);
    }
    h.pop();
    h
}

struct Leg {
    ankle: [f64; 3],
    heel: [f64; 3],
    toe: [f64; 3],
    knee: [f64; 3],
    hip: [f64; 3],
    sole: Vec<[f64; 3]>,
    contacts: Vec<[f64; 3]>,
    support: Vec<[f64; 3]>,
}

/// One leg standing with its heel at x = -0.05 m, foot centre line at lateral position `z`
/// (sign = side), toe-out `toe_out_deg`, shank forward tilt and knee flexion in degrees, on a
/// heel lift of `lift_m` tapering to zero at the toes.
fn leg(z: f64, toe_out_deg: f64, shank_deg: f64, knee_flex_deg: f64, lift_m: f64) -> Leg {
    let side = z.signum();
    let foot_len = 0.255;
    let (c, s) = (rad(toe_out_deg).cos(), rad(toe_out_deg).sin());
    let heel_x = -0.05;
    // Local foot frame: u forward from the heel, w lateral (positive outward).
    let at = |u: f64, w: f64| -> [f64; 3] {
        let x = heel_x + u * c;
        let zz = z + side * (u * s + w * c);
        let y = lift_m * (1.0 - u / foot_len).clamp(0.0, 1.0);
        [x, y, zz]
    };
    let sole = vec![
        at(0.0, -0.012),
        at(0.0, 0.018),
        at(0.03, 0.036),
        at(0.18, 0.048),
        at(0.235, 0.028),
        at(foot_len, 0.0),
        at(0.245, -0.022),
        at(0.19, -0.045),
        at(0.08, -0.028),
        at(0.02, -0.03),
    ];
    let contacts = vec![
        at(0.025, -0.02),
        at(0.025, 0.025),
        at(0.185, -0.04),
        at(0.175, 0.042),
    ];
    let support = vec![
        at(-0.02, -0.06),
        at(-0.02, 0.06),
        at(foot_len + 0.02, 0.06),
        at(foot_len + 0.02, -0.06),
    ];
    let heel = at(0.0, 0.0);
    let toe = at(foot_len - 0.01, 0.0);
    let mut ankle = at(0.05, 0.0);
    ankle[1] += 0.075;
    let shank = 0.246 * HEIGHT_M;
    let thigh = 0.245 * HEIGHT_M;
    let knee = [
        ankle[0] + shank * rad(shank_deg).sin(),
        ankle[1] + shank * rad(shank_deg).cos(),
        ankle[2] - side * 0.005,
    ];
    let thigh_deg = shank_deg - knee_flex_deg;
    let hip = [
        knee[0] + thigh * rad(thigh_deg).sin(),
        knee[1] + thigh * rad(thigh_deg).cos(),
        side * 0.085,
    ];
    Leg {
        ankle,
        heel,
        toe,
        knee,
        hip,
        sole,
        contacts,
        support,
    }
}

/// Forward tilt from vertical of the segment from `from` (lower end) to `to` (upper end), deg.
fn sagittal_angle_deg(from: [f64; 3], to: [f64; 3]) -> f64 {
    (to[0] - from[0]).atan2(to[1] - from[1]).to_degrees()
}

fn mid(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    lerp(a, b, 0.5)
}

fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

/// The standing adult of the example figure.
pub fn standing_adult() -> PostureScene {
    build(Stance {
        right: (5.0, 6.0, 0.0),
        left: (2.0, 3.0, 0.010),
        pelvic_tilt: 8.0,
        trunk: 2.0,
        activation_scale: 1.0,
    })
}

/// A crouched stance (e.g. knee flexion contractures): shanks 22-25 deg forward, knees flexed
/// 35-40 deg, trunk leaning forward, much higher activations.
pub fn crouched_adult() -> PostureScene {
    let mut s = build(Stance {
        right: (25.0, 40.0, 0.0),
        left: (22.0, 35.0, 0.010),
        pelvic_tilt: 14.0,
        trunk: 18.0,
        activation_scale: 6.0,
    });
    s.subtitle = Some("Crouch: bilateral knee flexion contracture, right rigid AFO".to_owned());
    s
}

/// Shank tilt, knee flexion (deg) and heel lift (m) per side; pelvis and trunk angles (deg).
struct Stance {
    right: (f64, f64, f64),
    left: (f64, f64, f64),
    pelvic_tilt: f64,
    trunk: f64,
    activation_scale: f64,
}

fn build(st: Stance) -> PostureScene {
    let r = leg(0.10, 7.0, st.right.0, st.right.1, st.right.2);
    let l = leg(-0.10, 7.0, st.left.0, st.left.1, st.left.2);
    let hips = mid(r.hip, l.hip);
    let pelvic_tilt = st.pelvic_tilt;
    let rot = |dx: f64, dy: f64| {
        let (c, s) = (rad(pelvic_tilt).cos(), rad(pelvic_tilt).sin());
        // Anterior tilt turns the pelvis forward: rotate (dx, dy) clockwise in the x-y plane.
        [hips[0] + c * dx + s * dy, hips[1] - s * dx + c * dy, 0.0]
    };
    let pelvis = rot(0.0707, 0.0661);
    let lumbar = rot(-0.03, 0.1476);
    let trunk_deg = st.trunk;
    let hat_len = HEIGHT_M - lumbar[1];
    let head_top = [
        lumbar[0] + hat_len * rad(trunk_deg).sin(),
        lumbar[1] + hat_len * rad(trunk_deg).cos(),
        0.0,
    ];

    let mut points = BTreeMap::new();
    points.insert("pelvis".to_owned(), pelvis);
    points.insert("lumbar".to_owned(), lumbar);
    points.insert("head_top".to_owned(), head_top);
    for (sfx, g) in [("r", &r), ("l", &l)] {
        points.insert(format!("hip_{sfx}"), g.hip);
        points.insert(format!("knee_{sfx}"), g.knee);
        points.insert(format!("ankle_{sfx}"), g.ankle);
        points.insert(format!("heel_{sfx}"), g.heel);
        points.insert(format!("toe_{sfx}"), g.toe);
    }
    let seg = |name: &str, from: &str, to: &str, side: Option<Side>| Segment {
        name: name.to_owned(),
        from: from.to_owned(),
        to: to.to_owned(),
        side,
    };
    let mut segments = vec![
        seg("pelvis", "hip_r", "hip_l", None),
        seg("pelvis", "pelvis", "hip_r", None),
        seg("pelvis", "pelvis", "hip_l", None),
        seg("pelvis", "pelvis", "lumbar", None),
        seg("HAT", "lumbar", "head_top", None),
    ];
    for (x, side) in [("r", Side::Right), ("l", Side::Left)] {
        let p = |n: &str| format!("{n}_{x}");
        segments.push(seg(&p("thigh"), &p("hip"), &p("knee"), Some(side)));
        segments.push(seg(&p("shank"), &p("knee"), &p("ankle"), Some(side)));
        segments.push(seg(&p("foot"), &p("ankle"), &p("heel"), Some(side)));
        segments.push(seg(&p("foot"), &p("heel"), &p("toe"), Some(side)));
        segments.push(seg(&p("foot"), &p("toe"), &p("ankle"), Some(side)));
    }

    // Centre of mass from Winter's mass fractions (HAT 0.678, thigh 0.100, shank 0.0465,
    // foot 0.0145), segment centres at Winter's proximal fractions.
    let mut com = [0.0; 3];
    let mut add = |p: [f64; 3], w: f64| {
        for k in 0..3 {
            com[k] += w * p[k];
        }
    };
    add(lerp(lumbar, head_top, 0.30), 0.678);
    for g in [&r, &l] {
        add(lerp(g.hip, g.knee, 0.433), 0.100);
        add(lerp(g.knee, g.ankle, 0.433), 0.0465);
        add(lerp(g.heel, g.toe, 0.40), 0.0145);
    }
    let bw = MASS_KG * G;
    // Pressure centres at the COM's x; vertical loads split by the lateral lever arms.
    let (zr, zl) = (0.115, -0.115);
    let fr = bw * (com[2] - zl) / (zr - zl);
    let fl = bw - fr;
    let shear = 0.015 * fr.min(fl);
    let grf = Sided {
        right: Some(GroundReaction {
            cop_m: [com[0] + 0.004, 0.0, zr],
            force_n: [1.2, fr, -shear],
        }),
        left: Some(GroundReaction {
            cop_m: [com[0] - 0.004, 0.010 * (1.0 - (com[0] + 0.05) / 0.255), zl],
            force_n: [-1.2, fl, shear],
        }),
    };
    let mut all_sole: Vec<[f64; 3]> = r.sole.clone();
    all_sole.extend(&l.sole);
    let bos = hull_xz(&all_sole);
    let margin = bos_margin(&bos, com);

    let annotations = vec![
        ann("Knee flexion", Some(Side::Right), knee_flex(&r)),
        ann("Knee flexion", Some(Side::Left), knee_flex(&l)),
        ann("Hip flexion", Some(Side::Right), hip_flex(&r, pelvic_tilt)),
        ann("Hip flexion", Some(Side::Left), hip_flex(&l, pelvic_tilt)),
        ann("Ankle dorsiflexion", Some(Side::Right), ankle_df(&r)),
        ann("Ankle dorsiflexion", Some(Side::Left), ankle_df(&l)),
        ann(
            "Shank to vertical",
            Some(Side::Right),
            sagittal_angle_deg(r.ankle, r.knee),
        ),
        ann(
            "Shank to vertical",
            Some(Side::Left),
            sagittal_angle_deg(l.ankle, l.knee),
        ),
        ann("Pelvic tilt (anterior +)", None, pelvic_tilt),
        ann(
            "Pelvic obliquity (left up +)",
            None,
            (l.hip[1] - r.hip[1])
                .atan2(r.hip[2] - l.hip[2])
                .to_degrees(),
        ),
        ann(
            "Trunk inclination (forward +)",
            None,
            sagittal_angle_deg(lumbar, head_top),
        ),
    ];

    let acts: [(&str, f64, f64); 15] = [
        ("Dorsiflexors", 0.010, 0.004),
        ("Gastrocnemius", 0.042, 0.061),
        ("Other plantarflexors", 0.085, 0.112),
        ("Hamstrings", 0.021, 0.018),
        ("Gluteus max. 2, 3", 0.012, 0.010),
        ("Rectus femoris", 0.006, 0.004),
        ("Vasti", 0.048, 0.022),
        ("Adductors", 0.009, 0.011),
        ("Gmed 1, Gmin 1, sartorius, TFL", 0.031, 0.027),
        ("Adductor magnus", 0.014, 0.013),
        ("Gmed 3, Gmax 1, Gmin 3", 0.026, 0.035),
        ("Gmed 2, Gmin 2, piriformis", 0.038, 0.041),
        ("Quadratus femoris, gemelli", 0.003, 0.002),
        ("Biceps femoris short head", 0.0, 0.0),
        ("Iliopsoas", 0.017, 0.020),
    ];
    PostureScene {
        title: "Predicted standing posture".to_owned(),
        subtitle: Some(
            "Adult 1.75 m, 75 kg \u{2014} right rigid AFO at 5\u{00b0} dorsiflexion, 10 mm heel lift left"
                .to_owned(),
        ),
        body_weight_n: bw,
        points,
        segments,
        feet: Sided {
            right: Foot {
                sole: r.sole.clone(),
                contacts: r.contacts.clone(),
                support: r.support.clone(),
                heel_lift_mm: 0.0,
            },
            left: Foot {
                sole: l.sole.clone(),
                contacts: l.contacts.clone(),
                support: l.support.clone(),
                heel_lift_mm: 10.0,
            },
        },
        base_of_support: bos,
        com_m: com,
        bos_margin_m: Some(margin),
        grf,
        orthoses: Sided {
            right: Some(Orthosis {
                kind: OrthosisKind::RigidAfo,
                angle_deg: Some(5.0),
                detail: None,
            }),
            left: None,
        },
        annotations,
        activations: acts
            .iter()
            .map(|(label, r, l)| ActivationGroup {
                label: (*label).to_owned(),
                right: Some((*r * st.activation_scale).min(1.0)),
                left: Some((*l * st.activation_scale).min(1.0)),
                midline: None,
            })
            .collect(),
    }
}

fn ann(label: &str, side: Option<Side>, value_deg: f64) -> Annotation {
    // Callouts: sagittal angles at the right-side joint (the near side in the sagittal view),
    // pelvic obliquity at the pelvis in the frontal view.
    let (at, plane) = match label {
        "Knee flexion" => (Some("knee_r"), Plane::Sagittal),
        "Hip flexion" => (Some("hip_r"), Plane::Sagittal),
        "Ankle dorsiflexion" => (Some("ankle_r"), Plane::Sagittal),
        "Pelvic tilt (anterior +)" => (Some("pelvis"), Plane::Sagittal),
        "Trunk inclination (forward +)" => (Some("lumbar"), Plane::Sagittal),
        "Pelvic obliquity (left up +)" => (Some("pelvis"), Plane::Frontal),
        _ => (None, Plane::Sagittal),
    };
    Annotation {
        label: label.to_owned(),
        side,
        value_deg,
        at: at.map(str::to_owned),
        plane,
    }
}

fn knee_flex(g: &Leg) -> f64 {
    sagittal_angle_deg(g.ankle, g.knee) - sagittal_angle_deg(g.knee, g.hip)
}

/// Thigh relative to the pelvis: the thigh's backward tilt from vertical (knee ahead of the
/// hip is flexion) plus the anterior pelvic tilt.
fn hip_flex(g: &Leg, pelvic_tilt: f64) -> f64 {
    pelvic_tilt - sagittal_angle_deg(g.knee, g.hip)
}

/// Shank forward tilt relative to the sole line (a foot pitched down on a heel lift has less
/// dorsiflexion for the same shank tilt).
fn ankle_df(g: &Leg) -> f64 {
    let foot_pitch = (g.heel[1] - g.toe[1])
        .atan2(g.toe[0] - g.heel[0])
        .to_degrees();
    sagittal_angle_deg(g.ankle, g.knee) - foot_pitch
}

/// Signed distance of the COM's (x, z) projection to the nearest edge of a convex polygon
/// (positive inside).
fn bos_margin(poly: &[[f64; 3]], com: [f64; 3]) -> f64 {
    let n = poly.len();
    let mut best = f64::INFINITY;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let (ex, ez) = (b[0] - a[0], b[2] - a[2]);
        let len = (ex * ex + ez * ez).sqrt();
        let d = (ex * (com[2] - a[2]) - ez * (com[0] - a[0])) / len;
        best = best.min(d);
    }
    best
}
