//! The limits of a posture (`crate::limits`): their sensitivities, taken from the multipliers of
//! the optimum, against re-solves with each limit relaxed by one unit.

use motus_posture::limits::relax;
use motus_posture::solve::PostureResult;
use motus_posture::{Assessment, Control, SolveOptions, solve};
use serde_json::Value;

fn merge(base: &mut Value, patch: &Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                merge(b.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
        (_, Value::Null) => {}
        (b, p) => *b = p.clone(),
    }
}

/// A clinical case of `data/clinical_cases.json` applied to the default adult.
fn case(name: &str) -> Assessment {
    let cases: Value = serde_json::from_str(include_str!("../data/clinical_cases.json")).unwrap();
    let c = cases["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no case {name}"));
    let mut a = serde_json::to_value(Assessment::typical_adult(75.0, 1.78)).unwrap();
    merge(&mut a, &c["patch"]);
    serde_json::from_value(a).unwrap()
}

fn run(a: &Assessment, o: &SolveOptions) -> PostureResult {
    let r = solve(a, o, &mut Control::default()).expect("valid assessment");
    assert!(r.is_success(), "{}: {:?}", r.status, r.reason);
    r
}

/// The sensitivity is a derivative: over one unit it holds while the cost is nearly linear in
/// the limit and the optimum stays on its branch. Not checked here, measured: afo_both_0 (the
/// cost's minimum over the AFO angle lies near 0-5 deg, so one degree changes the cost 26 % less
/// than the slope) and afo_both_-10 (relaxing by one degree lets the re-solve leave the branch
/// for a posture of half the cost). Where the one-unit change misses by more than 15 % the
/// sensitivity must still be the derivative: the central difference of re-solves a quarter unit
/// either side matches it within 5 % (measured after the peronei split: knee_fc_both_20's right
/// ankle dorsiflexion limit, one degree relaxed -1.598e-3 against -1.880e-3 predicted, 15.0 %
/// off because the cost curves; the central difference -1.880e-3); at most two limits may take
/// this way.
#[test]
fn relaxing_a_top_limit_by_one_unit_changes_the_cost_by_its_sensitivity() {
    let o = SolveOptions::default();
    let (mut checked, mut curved) = (0, 0);
    for name in [
        "knee_fc_both_20",
        "afo_r_-10",
        "hip_fc_both_15",
        "afo_both_+10",
    ] {
        let a = case(name);
        let r = run(&a, &o);
        let p = r.posture().unwrap();
        assert!(!p.limits.is_empty(), "{name}: no limits");
        for w in p.limits.windows(2) {
            assert!(w[0].share_of_cost >= w[1].share_of_cost);
        }
        for l in p.limits.iter().take(3) {
            let (a2, o2) = relax(&a, &o, l, 1.0);
            let o2 = SolveOptions {
                warm_start: r.warm_start(),
                ..o2
            };
            let r2 = run(&a2, &o2);
            let change = r2.posture().unwrap().cost - p.cost;
            eprintln!(
                "{name}: {} {:?} value {:.1}: predicted {:.3e}, re-solved {:.3e} | {}",
                l.input, l.relaxation, l.value, l.d_cost_per_unit, change, l.sentence
            );
            if (change - l.d_cost_per_unit).abs() > 0.15 * l.d_cost_per_unit.abs() {
                let at = |units: f64| {
                    let (a2, o2) = relax(&a, &o, l, units);
                    let o2 = SolveOptions {
                        warm_start: r.warm_start(),
                        ..o2
                    };
                    run(&a2, &o2).posture().unwrap().cost
                };
                let central = (at(0.25) - at(-0.25)) / 0.5;
                eprintln!("  one unit off by more than 15 %; central difference {central:.3e}");
                assert!(
                    (central - l.d_cost_per_unit).abs() <= 0.05 * l.d_cost_per_unit.abs(),
                    "{name}: {}: relaxing by one unit changed the cost by {change:.4e}, the \
                     central difference is {central:.4e}, the multipliers predicted {:.4e}",
                    l.input,
                    l.d_cost_per_unit
                );
                curved += 1;
            }
            assert!((l.share_of_cost + l.d_cost_per_unit / p.cost).abs() < 1e-12);
            checked += 1;
        }
    }
    assert!(checked >= 8, "{checked}");
    assert!(
        curved <= 2,
        "{curved} limits off by more than 15 % over one unit"
    );
}
