//! The adapter from a posture result's JSON to the figure.

mod common;

use motus_render::posture::*;
use roxmltree::Document;
use serde_json::{Value, json};

/// A result as issue 4 specifies it, with the geometry section, built from the example scene.
fn result() -> Value {
    let s = common::standing_adult();
    let foot =
        |f: &Foot| json!({"sole_m": f.sole, "contacts_m": f.contacts, "support_m": f.support});
    let mut acts = serde_json::Map::new();
    for (i, (key, _)) in LEG_GROUPS.iter().enumerate() {
        acts.insert(format!("{key}_r"), json!(0.01 * i as f64));
        acts.insert(format!("{key}_l"), json!(0.012 * i as f64));
    }
    acts.insert("trunk_extensors".into(), json!(0.05));
    acts.insert("trunk_flexors".into(), json!(0.0));
    acts.insert("trunk_right_lateral_flexors".into(), json!(0.02));
    acts.insert("trunk_left_lateral_flexors".into(), json!(0.01));
    let g = |x: &Option<GroundReaction>| {
        let g = x.as_ref().unwrap();
        json!({"force_n": g.force_n, "cop_m": g.cop_m})
    };
    json!({
        "status": "optimal",
        "cost": 0.0123,
        "body_weight_n": s.body_weight_n,
        "com_m": s.com_m,
        "bos_margin_m": s.bos_margin_m,
        "clinical_angles_deg": {
            "knee_flexion_r": 6.0, "knee_flexion_l": 3.0, "hip_flexion_r": 9.0,
            "hip_flexion_l": 9.0, "ankle_dorsiflexion_r": 5.0, "ankle_dorsiflexion_l": -0.3,
            "shank_to_vertical_r": 5.0, "shank_to_vertical_l": 2.0, "pelvic_tilt": 8.0,
            "pelvic_obliquity": 3.2, "trunk_inclination": 2.0
        },
        "activations": acts,
        "ground_reaction": {"r": g(&s.grf.right), "l": g(&s.grf.left)},
        "geometry": {
            "points_m": s.points,
            "feet": {"r": foot(&s.feet.right), "l": foot(&s.feet.left)},
            "base_of_support_m": s.base_of_support
        }
    })
}

fn assessment() -> Value {
    json!({
        "orthoses": {
            "right": {"type": "rigid_afo", "angle_deg": 5.0},
            "left": {"type": "afo_stops", "plantarflexion_stop_deg": -5.0}
        },
        "heel_lift_mm": {"right": 0.0, "left": 10.0}
    })
}

#[test]
fn result_becomes_a_complete_scene() {
    let scene = scene_from_result(&result(), Some(&assessment())).expect("adapter");
    scene.validate().expect("valid scene");
    // Default skeleton: 5 trunk/pelvis lines and 5 per leg.
    assert_eq!(scene.segments.len(), 15);
    assert_eq!(scene.annotations.len(), 11);
    let knee = scene
        .annotations
        .iter()
        .find(|a| a.label == "Knee flexion" && a.side == Some(Side::Left))
        .unwrap();
    assert_eq!((knee.value_deg, knee.at.as_deref()), (3.0, Some("knee_l")));
    let obliq = scene
        .annotations
        .iter()
        .find(|a| a.label == "Pelvic obliquity")
        .unwrap();
    assert_eq!(obliq.plane, Plane::Frontal);
    // 15 leg groups in table order, then the trunk: lateral flexors paired, extensors and
    // flexors on the midline.
    assert_eq!(scene.activations.len(), 18);
    assert_eq!(scene.activations[2].label, "Other plantarflexors");
    assert_eq!(scene.activations[2].right, Some(0.02));
    let lat = scene
        .activations
        .iter()
        .find(|g| g.label == "Trunk lateral flexors")
        .unwrap();
    assert_eq!(
        (lat.right, lat.left, lat.midline),
        (Some(0.02), Some(0.01), None)
    );
    let ext = scene
        .activations
        .iter()
        .find(|g| g.label == "Trunk extensors")
        .unwrap();
    assert_eq!(ext.midline, Some(0.05));
    assert_eq!(
        scene.orthoses.right.as_ref().map(|o| (o.kind, o.angle_deg)),
        Some((OrthosisKind::RigidAfo, Some(5.0)))
    );
    let left = scene.orthoses.left.as_ref().unwrap();
    assert_eq!(left.kind, OrthosisKind::AfoStops);
    assert_eq!(left.detail.as_deref(), Some("PF stop \u{2212}5\u{b0}"));
    assert_eq!(scene.feet.left.heel_lift_mm, 10.0);

    let svg = posture_svg_from_result(&result(), Some(&assessment())).unwrap();
    let doc = Document::parse(&svg).unwrap();
    let bars = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("bar"))
        .count();
    assert_eq!(
        bars,
        30 + 2 + 2,
        "30 leg bars, one paired trunk group, two midline groups"
    );
    let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
    assert!(texts.contains(&"Solver status: optimal; cost 0.0123"));
    assert!(texts.contains(&"Orthosis L: AFO with stops (PF stop \u{2212}5\u{b0})"));
}

#[test]
fn embedded_assessment_and_explicit_segments_are_used() {
    let mut r = result();
    r["assessment"] = assessment();
    r["geometry"]["segments"] = json!([
        {"name": "thigh_r", "from": "hip_r", "to": "knee_r"},
        {"name": "trunk", "from": "lumbar", "to": "head_top"}
    ]);
    let scene = scene_from_result(&r, None).unwrap();
    assert_eq!(scene.segments.len(), 2);
    assert_eq!(scene.segments[0].side, Some(Side::Right));
    assert_eq!(scene.segments[1].side, None);
    assert!(scene.orthoses.right.is_some());
}

#[test]
fn bad_results_name_the_field() {
    let mut r = result();
    r["geometry"]["points_m"]["knee_r"] = json!([0.0, "high", 0.0]);
    assert_eq!(
        scene_from_result(&r, None).unwrap_err().field,
        "geometry.points_m.knee_r[1]"
    );
    let mut r = result();
    r.as_object_mut().unwrap().remove("geometry");
    assert_eq!(scene_from_result(&r, None).unwrap_err().field, "geometry");
    let mut r = result();
    r["activations"]["7_vasti_r"] = json!(1.7);
    let e = posture_svg_from_result(&r, None).unwrap_err();
    assert_eq!(e.field, "activations[6].right");
    let mut a = assessment();
    a["orthoses"]["left"] = json!({"type": "magic"});
    let e = scene_from_result(&result(), Some(&a)).unwrap_err();
    assert_eq!(e.field, "assessment.orthoses.left.type");
    let mut r = result();
    r["geometry"]["segments"] = json!([{"from": "hip_r", "to": "elbow_r"}]);
    assert_eq!(
        scene_from_result(&r, None).unwrap_err().field,
        "geometry.segments[0].to"
    );
}
