//! Verification of the posture model and its solutions (issue 4 item 6): every check here is
//! computed independently of the NLP's constraint code and can fail.

#![allow(clippy::needless_range_loop)]

use motus_nlp::Problem;
use motus_nlp::ad::AutoDiff;
use motus_posture::assessment::{Orthosis, StrengthValue};
use motus_posture::curves::LegCoord;
use motus_posture::geometry::{self, leg_body};
use motus_posture::model::{COORDINATES, G, Model, is_translation, leg_start};
use motus_posture::problem::{PostureProblem, var};
use motus_posture::{Assessment, Control, PostureResult, SolveOptions, solve};
use num_dual::Dual64;
use std::sync::OnceLock;

fn run(a: &Assessment, options: &SolveOptions) -> PostureResult {
    let r = solve(a, options, &mut Control::default()).expect("valid assessment");
    assert!(
        r.status == "optimal" || r.status == "acceptable",
        "status {} ({:?})",
        r.status,
        r.reason
    );
    r
}

/// An asymmetric subject that exercises orthosis, heel lift, weakness and a leg-length
/// difference at once.
fn asymmetric() -> Assessment {
    let mut a = Assessment::typical_adult(68.0, 1.72);
    a.orthoses.right = Orthosis::AfoSpring {
        stiffness_nm_per_deg: 1.5,
        neutral_deg: 3.0,
    };
    a.heel_lift_mm.left = 8.0;
    a.anthropometry.leg_length_difference_mm = 10.0;
    a.strength.left.plantarflexion = StrengthValue::Grade(4.0);
    a
}

fn default_result() -> &'static PostureResult {
    static R: OnceLock<PostureResult> = OnceLock::new();
    R.get_or_init(|| {
        run(
            &Assessment::typical_adult(75.0, 1.78),
            &SolveOptions::default(),
        )
    })
}

fn asymmetric_result() -> &'static PostureResult {
    static R: OnceLock<PostureResult> = OnceLock::new();
    R.get_or_init(|| run(&asymmetric(), &SolveOptions::default()))
}

fn coordinates(r: &PostureResult) -> [f64; 21] {
    let mut q = [0.0; 21];
    for (i, name) in COORDINATES.iter().enumerate() {
        q[i] = if is_translation(i) {
            r.posture().unwrap().coordinates_m[*name]
        } else {
            r.posture().unwrap().coordinates_deg[*name].to_radians()
        };
    }
    q
}

/// Generalized forces of gravity and the contact forces by virtual work, `Q_j = sum F . dp/dq_j`,
/// with `dp/dq_j` from dual numbers through the whole-body tree: an independent route to the
/// NLP's recursive moment sums in sole frames. Returns the residual `Q_j + tau_j` (N m or N).
fn virtual_work_residuals(a: &Assessment, r: &PostureResult) -> Vec<f64> {
    let model = Model::new(a);
    let q = coordinates(r);
    let poses = geometry::poses(&model, &q);
    // The reported contact points must be the sole corners of the posed feet.
    let sides = [
        &r.posture().unwrap().geometry.r,
        &r.posture().unwrap().geometry.l,
    ];
    for s in 0..2 {
        let pts = geometry::contact_points(&model, &poses, s);
        for i in 0..4 {
            let p = pts[i].re();
            let rep = sides[s].contact_points[i].position_m;
            for k in 0..3 {
                assert!((p[k] - rep[k]).abs() < 1e-9, "contact point {s} {i}");
            }
        }
    }
    let mut res = vec![0.0; 21];
    for j in 0..21 {
        let qd: [Dual64; 21] = std::array::from_fn(|i| {
            if i == j {
                Dual64::from(q[i]).derivative()
            } else {
                Dual64::from(q[i])
            }
        });
        let pd = geometry::poses(&model, &qd);
        let mut qj = 0.0;
        for (b, m, c) in geometry::masses(&model) {
            let p = pd[b].frame.point_c(c);
            qj += -m * G * p.y.eps;
        }
        for s in 0..2 {
            let pts = geometry::contact_points(&model, &pd, s);
            for i in 0..4 {
                let f = sides[s].contact_points[i].force_n;
                qj += f[0] * pts[i].x.eps + f[1] * pts[i].y.eps + f[2] * pts[i].z.eps;
            }
        }
        if j >= 6 {
            let t = &r.posture().unwrap().joint_moments_nm[COORDINATES[j]];
            qj += t.muscle + t.passive + t.orthosis;
        }
        res[j] = qj;
    }
    res
}

#[test]
fn equilibrium_of_body_and_every_joint_recomputed_independently() {
    for (name, a, r) in [
        (
            "default",
            Assessment::typical_adult(75.0, 1.78),
            default_result(),
        ),
        ("asymmetric", asymmetric(), asymmetric_result()),
    ] {
        let res = virtual_work_residuals(&a, r);
        for (j, v) in res.iter().enumerate() {
            assert!(
                v.abs() < 1e-6,
                "{name}: residual of {} = {v:e}",
                COORDINATES[j]
            );
        }
        // Gravity alone is far from balanced: the check is not trivially zero.
        assert!(r.posture().unwrap().body_weight_n > 500.0);
    }
}

#[test]
fn reported_muscle_moments_follow_from_activations() {
    let a = asymmetric();
    let r = asymmetric_result();
    let model = Model::new(&a);
    let q = coordinates(r);
    for s in 0..2 {
        for coord in LegCoord::ALL {
            let j = leg_start(s) + coord as usize;
            let mut sum = 0.0;
            for (ci, c) in model
                .curves()
                .iter()
                .enumerate()
                .filter(|(_, c)| c.coord == coord)
            {
                let key = format!(
                    "{}_{}",
                    motus_posture::curves::GROUP_KEYS[c.group],
                    ["r", "l"][s]
                );
                let other = c
                    .other()
                    .map(|o| q[leg_start(s) + o as usize])
                    .unwrap_or(0.0);
                sum += r.posture().unwrap().activations[&key]
                    * model.muscle_capacity(s, ci, q[j], other);
            }
            let rep = r.posture().unwrap().joint_moments_nm[COORDINATES[j]].muscle;
            assert!(
                (sum - rep).abs() < 1e-9,
                "{}: {sum} vs {rep}",
                COORDINATES[j]
            );
            let p = model.passive_moment(j, &q);
            assert!(
                (p - r.posture().unwrap().joint_moments_nm[COORDINATES[j]].passive).abs() < 1e-9
            );
        }
    }
    // The AFO spring law: M = -k (q - neutral).
    let ankle = r.posture().unwrap().coordinates_deg["ankle_angle_r"];
    let m = r.posture().unwrap().joint_moments_nm["ankle_angle_r"].orthosis;
    assert!(
        (m + 1.5 * (ankle - 3.0)).abs() < 1e-5,
        "AFO spring {m} at {ankle}"
    );
}

#[test]
fn vertical_ground_reaction_sums_to_body_weight() {
    for r in [default_result(), asymmetric_result()] {
        let (fr, fl) = (
            &r.posture().unwrap().ground_reaction.r.force_n,
            &r.posture().unwrap().ground_reaction.l.force_n,
        );
        let rel = (fr[1] + fl[1] - r.posture().unwrap().body_weight_n).abs()
            / r.posture().unwrap().body_weight_n;
        assert!(rel < 1e-8, "vertical sum off by {rel:e}");
        assert!((fr[0] + fl[0]).abs() < 1e-6 && (fr[2] + fl[2]).abs() < 1e-6);
        assert!(fr[1] > 0.0 && fl[1] > 0.0);
        // Each contact force inside its friction pyramid and pushing (unilateral).
        for side in [
            &r.posture().unwrap().geometry.r,
            &r.posture().unwrap().geometry.l,
        ] {
            for c in &side.contact_points {
                assert!(c.force_n[1] > -1e-9);
            }
        }
        // The centre of mass is over the base of support with the required margin.
        assert!(
            r.posture().unwrap().bos_margin_m > 0.01 - 1e-6,
            "margin {}",
            r.posture().unwrap().bos_margin_m
        );
    }
}

#[test]
fn symmetric_subject_stands_symmetric() {
    let r = default_result();
    let c = &r.posture().unwrap().clinical_angles_deg;
    for (a, b) in [
        (c.knee_flexion_r, c.knee_flexion_l),
        (c.hip_flexion_r, c.hip_flexion_l),
        (c.ankle_dorsiflexion_r, c.ankle_dorsiflexion_l),
        (c.shank_to_vertical_r, c.shank_to_vertical_l),
    ] {
        assert!((a - b).abs() < 0.1, "{a} vs {b}");
    }
    for n in ["hip_adduction", "hip_rotation", "subtalar_angle"] {
        let (a, b) = (
            r.posture().unwrap().coordinates_deg[&format!("{n}_r")],
            r.posture().unwrap().coordinates_deg[&format!("{n}_l")],
        );
        assert!((a - b).abs() < 0.1, "{n}: {a} vs {b}");
    }
    assert!(
        c.pelvic_obliquity.abs() < 0.1
            && r.posture().unwrap().coordinates_deg["pelvis_rotation"].abs() < 0.1
    );
    let (fr, fl) = (
        r.posture().unwrap().ground_reaction.r.force_n[1],
        r.posture().unwrap().ground_reaction.l.force_n[1],
    );
    assert!((fr - fl).abs() < 1e-3 * r.posture().unwrap().body_weight_n);
    for (k, v) in &r.posture().unwrap().activations {
        if let Some(base) = k.strip_suffix("_r") {
            let other = r.posture().unwrap().activations[&format!("{base}_l")];
            assert!((v - other).abs() < 1e-4, "{k}: {v} vs {other}");
        }
    }
}

#[test]
fn zero_strength_group_has_zero_activation() {
    let mut a = Assessment::typical_adult(70.0, 1.75);
    a.strength.right.dorsiflexion = StrengthValue::Grade(0.0);
    a.strength.left.knee_flexion = StrengthValue::Grade(0.0);
    a.strength.left.hip_external_rotation = StrengthValue::Grade(0.0);
    let r = run(&a, &SolveOptions::default());
    let largest = r
        .posture()
        .unwrap()
        .activations
        .values()
        .fold(0.0f64, |s, v| s.max(*v));
    for k in ["1_dorsiflexors_r", "14_bifemsh_l", "13_quadfem_gem_l"] {
        // Zero up to the solver's complementarity accuracy, against active groups of ~1e-2.
        assert!(
            r.posture().unwrap().activations[k].abs() < 1e-4
                && r.posture().unwrap().activations[k] < 1e-2 * largest,
            "{k} = {}",
            r.posture().unwrap().activations[k]
        );
    }
    assert!(r.posture().unwrap().activations["1_dorsiflexors_l"] >= 0.0);
    // Its moment is zero too, and the healthy side's same group is free to work.
    // The equilibrium rows are in body weights and the solver stops when they hold to its
    // tolerance (1e-8 of them): N m up to that, against gravity moments of tens of N m.
    let tol = motus_nlp::Settings::default().tolerance * a.anthropometry.mass_kg * G;
    let res = virtual_work_residuals(&a, &r);
    assert!(
        res.iter().all(|v| v.abs() < tol),
        "{}: residuals {res:?}",
        r.status
    );
}

fn point_near_posture() -> (PostureProblem, Vec<f64>) {
    let a = asymmetric();
    let p = PostureProblem::new(
        Model::new(&a),
        &motus_posture::problem::Settings {
            discomfort_weight: 0.3,
            ..Default::default()
        },
    );
    let mut x = p.default_start();
    // A generic point: perturb every variable deterministically.
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.03 * ((i as f64 * 1.37).sin());
    }
    (p, x)
}

#[test]
fn model_derivatives_match_finite_differences() {
    let (p, x) = point_near_posture();
    let ad = AutoDiff::new(p);
    let (n, m) = (ad.num_variables(), ad.num_constraints());
    let structure = ad.jacobian_structure();
    let mut jv = vec![0.0; structure.len()];
    ad.jacobian_values(&x, &mut jv);
    let mut jac = vec![vec![0.0; n]; m];
    for (k, &(r, c)) in structure.iter().enumerate() {
        jac[r][c] += jv[k];
    }
    let mut grad = vec![0.0; n];
    ad.gradient(&x, &mut grad);
    let lambda: Vec<f64> = (0..m).map(|i| ((i as f64) * 0.7).cos()).collect();
    let hs = ad.hessian_structure();
    let mut hv = vec![0.0; hs.len()];
    ad.hessian_values(&x, 1.3, &lambda, &mut hv);
    let mut hess = vec![vec![0.0; n]; n];
    for (k, &(r, c)) in hs.iter().enumerate() {
        hess[r][c] += hv[k];
        if r != c {
            hess[c][r] += hv[k];
        }
    }
    let lag_grad = |x: &[f64]| {
        let mut g = vec![0.0; n];
        ad.gradient(x, &mut g);
        let mut j = vec![0.0; structure.len()];
        ad.jacobian_values(x, &mut j);
        let mut out: Vec<f64> = g.iter().map(|v| 1.3 * v).collect();
        for (k, &(r, c)) in structure.iter().enumerate() {
            out[c] += lambda[r] * j[k];
        }
        out
    };
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for j in 0..n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
        ad.constraints(&xp, &mut cp);
        ad.constraints(&xm, &mut cm);
        for i in 0..m {
            let fd = (cp[i] - cm[i]) / (2.0 * h);
            let err = (fd - jac[i][j]).abs() / (1.0 + fd.abs());
            worst = worst.max(err);
            assert!(err < 1e-6, "dg_{i}/dx_{j}: fd {fd} ad {}", jac[i][j]);
        }
        let fd = (ad.objective(&xp) - ad.objective(&xm)) / (2.0 * h);
        assert!(
            (fd - grad[j]).abs() < 1e-6 * (1.0 + fd.abs()),
            "df/dx_{j}: fd {fd} ad {}",
            grad[j]
        );
        let (gp, gm) = (lag_grad(&xp), lag_grad(&xm));
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            assert!(
                (fd - hess[i][j]).abs() < 1e-5 * (1.0 + fd.abs()),
                "H_{i},{j}: fd {fd} ad {}",
                hess[i][j]
            );
        }
    }
    assert!(worst < 1e-6);
}

#[test]
fn kkt_conditions_hold_at_the_optimum() {
    let a = asymmetric();
    let r = asymmetric_result();
    let w = r.warm_start().expect("solved result carries its NLP point");
    let o = SolveOptions::default();
    let ad = AutoDiff::new(PostureProblem::new(Model::new(&a), &o.problem_settings()));
    let (n, m) = (ad.num_variables(), ad.num_constraints());
    let (x, lambda, z) = (w.x(), w.constraint_multipliers(), w.bound_multipliers());
    assert_eq!((x.len(), lambda.len(), z.len()), (n, m, n));
    let (mut xl, mut xu, mut gl, mut gu) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    ad.variable_bounds(&mut xl, &mut xu);
    ad.constraint_bounds(&mut gl, &mut gu);
    let mut g = vec![0.0; m];
    ad.constraints(x, &mut g);
    // Primal feasibility.
    for i in 0..m {
        assert!(
            g[i] >= gl[i] - 1e-8 && g[i] <= gu[i] + 1e-8,
            "row {i}: {} not in [{}, {}]",
            g[i],
            gl[i],
            gu[i]
        );
    }
    for j in 0..n {
        assert!(x[j] >= xl[j] - 1e-10 && x[j] <= xu[j] + 1e-10, "x_{j}");
    }
    // Stationarity: grad f + J' lambda + z = 0.
    let mut grad = vec![0.0; n];
    ad.gradient(x, &mut grad);
    let structure = ad.jacobian_structure();
    let mut jv = vec![0.0; structure.len()];
    ad.jacobian_values(x, &mut jv);
    let mut stat = grad.clone();
    for (k, &(row, col)) in structure.iter().enumerate() {
        stat[col] += lambda[row] * jv[k];
    }
    let scale = grad.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-3);
    for j in 0..n {
        stat[j] += z[j];
        assert!(
            stat[j].abs() < 1e-5 * scale.max(1.0),
            "stationarity of x_{j}: {:e}",
            stat[j]
        );
    }
    // Complementarity and multiplier signs: a multiplier times the distance to its bound is
    // zero; an active upper bound has a non-negative, an active lower one a non-positive
    // multiplier (Lagrangian f + lambda' g + z' x).
    let zmax = lambda
        .iter()
        .chain(z.iter())
        .fold(0.0f64, |s, v| s.max(v.abs()))
        .max(1e-6);
    for i in 0..m {
        if gl[i] == gu[i] {
            continue;
        }
        if gl[i] == f64::NEG_INFINITY && gu[i] == f64::INFINITY {
            // A free row (the stability row with the criterion off) constrains nothing.
            assert!(
                lambda[i].abs() <= 1e-12 * zmax,
                "free row {i}: multiplier {}",
                lambda[i]
            );
            continue;
        }
        let slack = (g[i] - gl[i]).min(gu[i] - g[i]);
        assert!(
            (lambda[i] * slack).abs() < 1e-7 * zmax,
            "row {i}: multiplier {} slack {slack}",
            lambda[i]
        );
        if gl[i] == f64::NEG_INFINITY {
            assert!(
                lambda[i] > -1e-7 * zmax,
                "row {i} (upper bound only): multiplier {}",
                lambda[i]
            );
        }
    }
    for j in 0..n {
        let (dl, du) = (x[j] - xl[j], xu[j] - x[j]);
        assert!(
            (z[j] * dl.min(du)).abs() < 1e-7 * zmax,
            "x_{j}: multiplier {} distance {}",
            z[j],
            dl.min(du)
        );
        if z[j] > 1e-7 * zmax {
            assert!(du < 1e-4, "x_{j} pushed up but not at its upper bound");
        }
        if z[j] < -1e-7 * zmax {
            assert!(dl < 1e-4, "x_{j} pushed down but not at its lower bound");
        }
    }
    let _ = var::N;
}

#[test]
fn rigid_afo_dorsiflexion_raises_knee_flexion() {
    let mut knee = Vec::new();
    // From -5 deg: at -10 deg the model's minimum is an asymmetric, twisted stance (the
    // symmetric posture there is a saddle point that the SQP's second-order check leaves), a
    // known model defect recorded as "not met" in data/clinical_cases.json (afo_both_-10).
    for angle in [-5.0, 0.0, 5.0, 10.0, 15.0] {
        let mut a = Assessment::typical_adult(75.0, 1.78);
        a.orthoses.right = Orthosis::rigid_afo(angle);
        a.orthoses.left = Orthosis::rigid_afo(angle);
        // Cold starts: a warm start may follow another branch of local optima (see multistart).
        let r = run(&a, &SolveOptions::default());
        // A solid AFO is a stiff spring (default 3 N m/deg): the ankle deflects from its angle
        // by what the orthosis carries, no more (at -10 deg the body leans on it by 12 deg).
        let k = motus_posture::assessment::AFO_STIFFNESS_NM_PER_DEG;
        let pr = r.posture().unwrap();
        for (side, coord) in [("r", "ankle_angle_r"), ("l", "ankle_angle_l")] {
            let dev = pr.coordinates_deg[coord] - angle;
            let carried = pr.joint_moments_nm[coord].orthosis;
            assert!(
                (carried + k * dev).abs() < 1e-6,
                "{side}: {carried} vs {dev}"
            );
        }
        knee.push(
            0.5 * (r.posture().unwrap().clinical_angles_deg.knee_flexion_r
                + r.posture().unwrap().clinical_angles_deg.knee_flexion_l),
        );
    }
    for w in knee.windows(2) {
        assert!(w[1] >= w[0] - 0.2, "knee flexion over the sweep: {knee:?}");
    }
    assert!(
        knee[4] > knee[0] + 2.0,
        "knee flexion over the sweep: {knee:?}"
    );
}

#[test]
fn bilateral_knee_flexion_contracture_keeps_knees_flexed() {
    let mut a = Assessment::typical_adult(75.0, 1.78);
    a.rom_deg.right.knee_extension_max = -20.0;
    a.rom_deg.left.knee_extension_max = -20.0;
    let r = run(&a, &SolveOptions::default());
    let c = &r.posture().unwrap().clinical_angles_deg;
    assert!(
        c.knee_flexion_r >= 20.0 - 1e-6 && c.knee_flexion_l >= 20.0 - 1e-6,
        "{c:?}"
    );
    assert!(
        virtual_work_residuals(&a, &r)
            .iter()
            .all(|v| v.abs() < 1e-6)
    );
}

#[test]
fn heel_lift_under_the_short_leg_reduces_pelvic_obliquity() {
    let mut a = Assessment::typical_adult(75.0, 1.78);
    a.anthropometry.leg_length_difference_mm = 20.0; // left leg 20 mm shorter
    let without = run(&a, &SolveOptions::default());
    a.heel_lift_mm.left = 20.0;
    let with = run(&a, &SolveOptions::default());
    let (o1, o2) = (
        without
            .posture()
            .unwrap()
            .clinical_angles_deg
            .pelvic_obliquity,
        with.posture().unwrap().clinical_angles_deg.pelvic_obliquity,
    );
    // Short left leg: the right side of the pelvis stands higher; the lift levels it.
    assert!(o1 > 0.3, "obliquity without lift {o1}");
    assert!(
        o2.abs() < o1.abs() - 0.2,
        "obliquity {o1} -> {o2} with the lift"
    );
    let _ = leg_body(0, 0);
}

#[test]
fn impossible_orthosis_angle_is_infeasible_with_a_reason() {
    let mut a = Assessment::typical_adult(75.0, 1.78);
    a.rom_deg.right.ankle_dorsiflexion_max = 5.0;
    a.orthoses.right = Orthosis::rigid_afo(12.0);
    // The same check before a job runs names the field, the angle and the range's limit.
    let e = motus_posture::solve::orthosis_contradiction_error(&a).expect("contradiction");
    assert_eq!(e.field, "orthoses.right.angle_deg");
    assert!(
        e.message.contains("12 deg") && e.message.contains("to 5 deg"),
        "{}",
        e.message
    );
    a.orthoses.right = Orthosis::rigid_afo(5.0);
    assert!(motus_posture::solve::orthosis_contradiction_error(&a).is_none());
    a.orthoses.right = Orthosis::rigid_afo(12.0);
    let r = solve(&a, &SolveOptions::default(), &mut Control::default()).unwrap();
    assert_eq!(r.status, "infeasible");
    // Found before any start ran: no posture and no closest point, not the upright start.
    assert!(r.posture().is_none() && r.closest_infeasible.is_none());
    assert!(r.optima.is_empty() && r.warm_start().is_none());
    let json = serde_json::to_value(&r).unwrap();
    for key in [
        "coordinates_deg",
        "clinical_angles_deg",
        "activations",
        "cost",
        "geometry",
    ] {
        assert!(json.get(key).is_none(), "{key} in {json}");
    }
    let reason = r.reason.unwrap();
    assert!(
        reason.contains("rigid AFO") && reason.contains("right"),
        "{reason}"
    );
}

#[test]
fn mot_file_has_gait2392_columns_in_degrees() {
    let r = default_result();
    let text = motus_posture::mot::to_mot(r.posture().unwrap(), "posture");
    assert!(text.contains("inDegrees=yes"));
    let header = text.lines().find(|l| l.starts_with("time")).unwrap();
    let cols: Vec<&str> = header.split('\t').collect();
    assert_eq!(cols.len(), 24);
    for name in COORDINATES {
        assert!(cols.contains(&name), "{name}");
    }
    let row: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split('\t')
        .map(|v| v.parse().unwrap())
        .collect();
    let k = cols.iter().position(|c| *c == "knee_angle_r").unwrap();
    assert!((row[k] - r.posture().unwrap().coordinates_deg["knee_angle_r"]).abs() < 1e-6);
}

#[test]
fn multistart_reports_distinct_optima_best_first() {
    let a = Assessment::typical_adult(75.0, 1.78);
    let r = run(
        &a,
        &SolveOptions {
            starts: 4,
            ..SolveOptions::default()
        },
    );
    assert!(!r.optima.is_empty());
    assert!((r.optima[0].cost - r.posture().unwrap().cost).abs() < 1e-12);
    for w in r.optima.windows(2) {
        assert!(w[0].cost <= w[1].cost + 1e-12);
    }
    assert!(
        r.optima.iter().map(|o| o.starts).sum::<usize>() <= 4 + motus_posture::solve::RESCUE_STARTS
    );
}

/// Progress names the start each iteration belongs to, so the UI can say "start 3 of 8": every
/// requested start reports under its own number, the count is the requested one, and the
/// iteration counts of one start rise.
#[test]
fn progress_names_the_start_of_every_iteration() {
    let a = Assessment::typical_adult(75.0, 1.78);
    let mut seen: Vec<motus_posture::StartIteration> = Vec::new();
    let mut record = |p: &motus_posture::StartIteration| seen.push(*p);
    let mut control = Control {
        progress: Some(&mut record),
        ..Control::default()
    };
    let options = SolveOptions {
        starts: 3,
        ..SolveOptions::default()
    };
    let r = solve(&a, &options, &mut control).unwrap();
    assert!(r.posture().is_some(), "{:?}", r.reason);
    let mut numbers: Vec<usize> = seen.iter().map(|p| p.start).collect();
    numbers.dedup();
    numbers.sort_unstable();
    numbers.dedup();
    assert_eq!(numbers, vec![1, 2, 3], "start numbers reported");
    assert!(seen.iter().all(|p| p.starts == 3));
    for k in 1..=3 {
        let its: Vec<usize> = seen
            .iter()
            .filter(|p| p.start == k)
            .map(|p| p.iteration.iteration)
            .collect();
        assert!(its.windows(2).all(|w| w[0] < w[1]), "start {k}: {its:?}");
    }
}

#[test]
fn severe_contractures_and_weakness_end_infeasible_with_a_clinical_reason() {
    let mut a = Assessment::typical_adult(75.0, 1.78);
    for rom in [&mut a.rom_deg.right, &mut a.rom_deg.left] {
        rom.knee_extension_max = -60.0;
        rom.hip_extension_max = -40.0;
        rom.ankle_dorsiflexion_max = -20.0;
    }
    for s in [&mut a.strength.right, &mut a.strength.left] {
        s.knee_extension = StrengthValue::Grade(2.0);
        s.plantarflexion = StrengthValue::Grade(2.0);
    }
    // Free feet: with the preferred stance imposed the SQP ends at its iteration limit instead
    // of proving infeasibility (also a failed result without a posture, but this test is about
    // the infeasibility diagnosis).
    let free = SolveOptions {
        free_feet: true,
        ..SolveOptions::default()
    };
    let r = solve(&a, &free, &mut Control::default()).unwrap();
    assert_eq!(r.status, "infeasible");
    // The least-infeasible point is reported apart from the (absent) posture, with what it
    // violates named; it round-trips through JSON without becoming a posture.
    assert!(r.posture().is_none() && r.optima.is_empty() && r.warm_start().is_none());
    let closest = r.closest_infeasible.as_ref().expect("a start ran");
    assert!(!closest.violated_limits.is_empty());
    assert!(
        closest
            .violated_limits
            .iter()
            .all(|v| v.amount > 0.0 && !v.limit.is_empty())
    );
    let json = serde_json::to_value(&r).unwrap();
    assert!(json.get("coordinates_deg").is_none() && json.get("cost").is_none());
    assert!(json["closest_infeasible"]["coordinates_deg"].is_object());
    let back: PostureResult = serde_json::from_value(json).unwrap();
    assert!(back.posture().is_none() && back.closest_infeasible.is_some());
    let reason = r.reason.unwrap();
    assert!(
        reason.contains("knee flexion contracture of 60 deg on both sides"),
        "{reason}"
    );
    assert!(reason.contains("centre of mass off the feet"), "{reason}");
}

#[test]
fn clinical_angles_and_stance_follow_from_the_coordinates_and_geometry() {
    for r in [default_result(), asymmetric_result()] {
        let p = r.posture().unwrap();
        let (c, q) = (&p.clinical_angles_deg, &p.coordinates_deg);
        assert_eq!(c.hip_adduction_r, q["hip_adduction_r"]);
        assert_eq!(c.hip_adduction_l, q["hip_adduction_l"]);
        assert_eq!(c.hip_rotation_r, q["hip_rotation_r"]);
        assert_eq!(c.hip_rotation_l, q["hip_rotation_l"]);
        assert_eq!(c.pelvic_rotation, q["pelvis_rotation"]);
        let g = &p.geometry;
        // Foot progression from the drawn sole outline (heel midpoint to toe tip), seen from
        // above, toe-out positive: outward is +z on the right, -z on the left.
        for (side, angle, out) in [
            (&g.r, c.foot_progression_r, 1.0),
            (&g.l, c.foot_progression_l, -1.0),
        ] {
            let heel = [
                0.5 * (side.sole_outline[0][0] + side.sole_outline[1][0]),
                0.5 * (side.sole_outline[0][2] + side.sole_outline[1][2]),
            ];
            let tip = side.sole_outline[3];
            let along = (out * (tip[2] - heel[1]))
                .atan2(tip[0] - heel[0])
                .to_degrees();
            assert!(
                (along - angle).abs() < 1.0,
                "progression {angle} vs outline {along}"
            );
        }
        // Trunk lateral bending from the drawn lumbar joint and head top.
        let (l, h) = (g.lumbar, g.head_top);
        let lateral = (h[2] - l[2]).atan2(h[1] - l[1]).to_degrees();
        assert!((lateral - c.trunk_lateral_bending).abs() < 1e-6);
        assert!((p.stance_width_m - (g.r.ankle[2] - g.l.ankle[2])).abs() < 1e-12);
        assert!((p.foot_offset_m - (g.r.ankle[0] - g.l.ankle[0])).abs() < 1e-12);
        assert!(
            p.stance_width_m > 0.05 && p.stance_width_m < 0.5,
            "{}",
            p.stance_width_m
        );
    }
    // A symmetric subject: mirrored angles equal, no rotation, no sideways lean, no offset.
    let c = &default_result().posture().unwrap().clinical_angles_deg;
    assert!((c.hip_adduction_r - c.hip_adduction_l).abs() < 0.1);
    assert!((c.hip_rotation_r - c.hip_rotation_l).abs() < 0.1);
    assert!((c.foot_progression_r - c.foot_progression_l).abs() < 0.1);
    assert!(c.pelvic_rotation.abs() < 0.1 && c.trunk_lateral_bending.abs() < 0.1);
    assert!(default_result().posture().unwrap().foot_offset_m.abs() < 1e-3);
}
