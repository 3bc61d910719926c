use motus_posture::{Assessment, Control, SolveOptions, solve};

#[test]
#[ignore]
fn explore_default() {
    let a = Assessment::typical_adult(75.0, 1.78);
    for w in [0.0] {
        let mut c = Control::default();
        let o = SolveOptions {
            discomfort_weight: w,
            ..Default::default()
        };
        let r = solve(&a, &o, &mut c).unwrap();
        let g = &r.geometry;
        println!(
            "w {w}: {} it {} s {:.2} cost {:.5} stance {:.3} toe-out {:.1}",
            r.status,
            r.solver.iterations,
            r.solver.seconds,
            r.cost,
            g.r.ankle[2] - g.l.ankle[2],
            g.r.toe_out_deg
        );
        println!("  {:?}", r.clinical_angles_deg);
        println!("  {:?}", r.coordinates_deg);
    }
}
