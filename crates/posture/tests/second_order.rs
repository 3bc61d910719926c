//! Second-order checks of the default adult's optimum: that it is a local minimum, not a saddle
//! point of the Lagrangian on the active constraints (issue 11: with the friction-use cost left
//! out under a fixed stance the symmetric stance was a saddle, one negative reduced-Hessian
//! eigenvalue along a pelvis rotation with the legs moving opposite ways).
//!
//! Two independent checks: the reduced Hessian (the Hessian of the Lagrangian
//! `f + lambda' g + z' x` projected on the null space of the Jacobian of the active constraints
//! and bounds, dense: the problem has about 140 variables) has only positive eigenvalues; and a
//! start nudged +-0.05 rad along the pelvis rotation re-solves to the same cost and posture.

use motus_nlp::Problem;
use motus_nlp::ad::AutoDiff;
use motus_posture::layout::layout;
use motus_posture::{Assessment, Control, PostureResult, SolveOptions, solve};
use nalgebra::{DMatrix, SymmetricEigen};

fn run(a: &Assessment, o: &SolveOptions) -> PostureResult {
    let r = solve(a, o, &mut Control::default()).expect("valid input");
    assert!(
        r.status == "optimal" || r.status == "acceptable",
        "{}: {:?}",
        r.status,
        r.reason
    );
    r
}

/// The reduced Hessian at a solved point and what it was built from.
struct Reduced {
    /// Eigenvalues of `Z' H Z`, ascending.
    eigenvalues: Vec<f64>,
    /// The direction (variable space) of the smallest eigenvalue.
    direction: Vec<f64>,
    active: usize,
    rank: usize,
}

/// Builds the reduced Hessian of the problem of `a` under `o` at the result `r`: the active set
/// is every equality row, every inequality row and variable bound within `tol` of its bound
/// whose multiplier is not below `weak` (weakly active ones are left free, which makes the
/// subspace larger and the check stricter).
fn reduced_hessian(a: &Assessment, o: &SolveOptions, r: &PostureResult, weak: f64) -> Reduced {
    let w = r
        .warm_start()
        .expect("a solved result carries its NLP point");
    let p = motus_posture::solve::build_problem(a, o);
    let ad = AutoDiff::new(p);
    let (n, m) = (ad.num_variables(), ad.num_constraints());
    let (x, lambda, z) = (w.x(), w.constraint_multipliers(), w.bound_multipliers());
    let (mut xl, mut xu, mut gl, mut gu) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    ad.variable_bounds(&mut xl, &mut xu);
    ad.constraint_bounds(&mut gl, &mut gu);
    let mut g = vec![0.0; m];
    ad.constraints(x, &mut g);
    let structure = ad.jacobian_structure();
    let mut jv = vec![0.0; structure.len()];
    ad.jacobian_values(x, &mut jv);
    let mut jac = DMatrix::<f64>::zeros(m, n);
    for (k, &(i, j)) in structure.iter().enumerate() {
        jac[(i, j)] += jv[k];
    }
    let tol = 1e-7;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for i in 0..m {
        let equality = gl[i] == gu[i];
        let at_bound = (g[i] - gl[i]).abs() < tol || (gu[i] - g[i]).abs() < tol;
        if equality || (at_bound && lambda[i].abs() >= weak) {
            rows.push(jac.row(i).iter().copied().collect());
        }
    }
    for j in 0..n {
        let at_bound = (x[j] - xl[j]).abs() < tol || (xu[j] - x[j]).abs() < tol;
        if xl[j] == xu[j] || (at_bound && z[j].abs() >= weak) {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            rows.push(e);
        }
    }
    let active = rows.len();
    // Null space from the SVD of the active matrix padded with zero rows to n x n.
    let mut a_pad = DMatrix::<f64>::zeros(n.max(active), n);
    for (k, row) in rows.iter().enumerate() {
        for j in 0..n {
            a_pad[(k, j)] = row[j];
        }
    }
    let svd = a_pad.svd(false, true);
    let vt = svd.v_t.expect("V requested");
    let smax = svd.singular_values.max();
    let null: Vec<usize> = (0..n)
        .filter(|&k| svd.singular_values[k] <= 1e-9 * smax)
        .collect();
    let rank = n - null.len();
    let zmat = DMatrix::from_fn(n, null.len(), |i, k| vt[(null[k], i)]);
    let hs = ad.hessian_structure();
    let mut hv = vec![0.0; hs.len()];
    ad.hessian_values(x, 1.0, lambda, &mut hv);
    let mut h = DMatrix::<f64>::zeros(n, n);
    for (k, &(i, j)) in hs.iter().enumerate() {
        h[(i, j)] += hv[k];
        if i != j {
            h[(j, i)] += hv[k];
        }
    }
    let reduced = zmat.transpose() * &h * &zmat;
    let eig = SymmetricEigen::new(reduced);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
    let y = eig.eigenvectors.column(order[0]);
    let direction = (&zmat * y).iter().copied().collect();
    Reduced {
        eigenvalues: order.iter().map(|&k| eig.eigenvalues[k]).collect(),
        direction,
        active,
        rank,
    }
}

/// The largest entries of a direction, named by the NLP layout.
fn describe(d: &[f64]) -> String {
    let mut idx: Vec<usize> = (0..d.len()).collect();
    idx.sort_by(|&a, &b| d[b].abs().total_cmp(&d[a].abs()));
    idx.iter()
        .take(8)
        .map(|&j| {
            format!(
                "{} {:+.3}",
                layout().variable_name(j).unwrap_or_default(),
                d[j]
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn the_default_adult_stands_at_a_minimum_not_a_saddle() {
    let a = Assessment::typical_adult(75.0, 1.78);
    let o = SolveOptions::default();
    let r = run(&a, &o);
    // Strongly active set only (multiplier at least 1e-9): the stricter check.
    let red = reduced_hessian(&a, &o, &r, 1e-9);
    let smallest = red.eigenvalues[0];
    eprintln!(
        "reduced Hessian: {} active rows and bounds of rank {}, {} free directions, smallest \
         eigenvalues {:?}; direction of the smallest: {}",
        red.active,
        red.rank,
        red.eigenvalues.len(),
        &red.eigenvalues[..4.min(red.eigenvalues.len())],
        describe(&red.direction)
    );
    assert!(
        smallest > 1e-6,
        "smallest reduced-Hessian eigenvalue {smallest:e} along {}",
        describe(&red.direction)
    );
    // With the weakly active rows held too the subspace is smaller: still positive.
    let held = reduced_hessian(&a, &o, &r, 0.0);
    assert!(held.eigenvalues[0] >= smallest * (1.0 - 1e-9) - 1e-12);
}

#[test]
fn a_start_nudged_along_the_pelvis_rotation_returns_to_the_same_optimum() {
    let a = Assessment::typical_adult(75.0, 1.78);
    let r = run(&a, &SolveOptions::default());
    let base = r.posture().expect("solved");
    let w = r.warm_start().expect("NLP point");
    let pelvis_rotation = motus_posture::model::COORDINATES
        .iter()
        .position(|c| *c == "pelvis_rotation")
        .expect("gait2392 coordinate");
    for nudge in [-0.05, 0.05] {
        // A cold-multiplier start at the optimum with the pelvis turned by `nudge` rad.
        let mut start = serde_json::to_value(&w).expect("serializable");
        let x = start["x"].as_array_mut().expect("x");
        let turned = x[pelvis_rotation].as_f64().expect("number") + nudge;
        x[pelvis_rotation] = turned.into();
        start["constraint_multipliers"] = serde_json::json!([]);
        start["bound_multipliers"] = serde_json::json!([]);
        let o = SolveOptions {
            warm_start: Some(serde_json::from_value(start).expect("a warm start")),
            ..SolveOptions::default()
        };
        let nudged = run(&a, &o);
        let p = nudged.posture().expect("solved");
        let rel = (p.cost - base.cost).abs() / base.cost;
        assert!(
            rel < 1e-5,
            "nudge {nudge}: cost {} against {} ({:+.3} %)",
            p.cost,
            base.cost,
            100.0 * (p.cost - base.cost) / base.cost
        );
        for (name, v) in &base.coordinates_deg {
            let d = p.coordinates_deg[name] - v;
            assert!(
                d.abs() < 0.1,
                "nudge {nudge}: {name} {v} -> {}",
                p.coordinates_deg[name]
            );
        }
    }
}

/// Diagnostic (prints, asserts nothing about sizes): how the smallest reduced-Hessian
/// eigenvalue of the default adult, the iterations of a single solve and the posture depend on
/// the friction-use weight. Run with `cargo test -p motus-posture --test second_order --
/// --ignored --nocapture`.
#[test]
#[ignore = "diagnostic table for the note, about 10 s"]
fn friction_use_weight_scan() {
    let a = Assessment::typical_adult(75.0, 1.78);
    for w in [0.0, 1e-3, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0] {
        let o = SolveOptions {
            shear_weight: w,
            ..SolveOptions::default()
        };
        let r = run(&a, &o);
        let red = reduced_hessian(&a, &o, &r, 1e-9);
        let p = r.posture().expect("solved");
        eprintln!(
            "w {w:6}: {:3} iterations, cost {:.7}, smallest eigenvalue {:+.3e}, pelvis rotation \
             {:+.2} deg, hip flexion r {:.2} deg, ankle r {:.2} deg",
            r.solver.iterations,
            p.cost,
            red.eigenvalues[0],
            p.coordinates_deg["pelvis_rotation"],
            p.coordinates_deg["hip_flexion_r"],
            p.coordinates_deg["ankle_angle_r"],
        );
    }
}
