use motus_posture::{Assessment, Control, SolveOptions, solve};

#[test]
#[ignore]
fn explore_default() {
    let a = Assessment::typical_adult(75.0, 1.78);
    let mut log = |it: &motus_nlp::Iteration| {
        eprintln!(
            "{:3} f {:.6} pr {:.2e} du {:.2e} step {:.3}",
            it.iteration,
            it.objective,
            it.primal_infeasibility,
            it.dual_infeasibility,
            it.step_length
        )
    };
    let mut c = Control {
        progress: Some(&mut log),
        ..Default::default()
    };
    let r = solve(&a, &SolveOptions::default(), &mut c).unwrap();
    println!("{}", serde_json::to_string_pretty(&r).unwrap());
}
