//! Writes two study plots so that their look can be checked in a browser:
//! a one-variable AFO-angle sweep (clinical angles and total activation, with two failed
//! points) and a two-variable sweep (knee flexion against AFO angle, one curve per heel lift).
//!
//! ```sh
//! cargo run -p motus-render --example study_plot -- /tmp/study
//! ```
//!
//! The curves are smooth illustrative shapes, not model output: the plot is what is checked.

use motus_render::plot::{LinePlot, Panel, Series, SweepPoint};

fn main() -> std::io::Result<()> {
    let base = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "study".to_owned());
    let angles: Vec<f64> = (-10..=15).map(f64::from).collect();
    let failed = |a: f64| a == 13.0 || a == 14.0;
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, Option<f64>)> {
        angles
            .iter()
            .map(|&a| (a, if failed(a) { None } else { Some(f(a)) }))
            .collect()
    };
    let plot = LinePlot {
        title: "Orthosis study: right rigid AFO angle".to_owned(),
        subtitle: Some("Adult 1.75 m, 75 kg; 26 points, 2 without a solution".to_owned()),
        x_label: "Right AFO angle, dorsiflexion + (deg)".to_owned(),
        panels: vec![
            Panel {
                y_label: "Angle (deg)".to_owned(),
                series: vec![
                    Series {
                        name: "Knee flexion R".to_owned(),
                        points: curve(&|a| 2.0 + 0.9 * (a + 10.0) + 0.012 * (a + 10.0).powi(2)),
                    },
                    Series {
                        name: "Hip flexion R".to_owned(),
                        points: curve(&|a| 4.0 + 0.35 * (a + 10.0)),
                    },
                    Series {
                        name: "Ankle dorsiflexion R".to_owned(),
                        points: curve(&|a| a),
                    },
                    Series {
                        name: "Trunk inclination".to_owned(),
                        points: curve(&|a| 1.0 + 0.08 * a),
                    },
                ],
            },
            Panel {
                y_label: "Total activation (sum of squares)".to_owned(),
                series: vec![Series {
                    name: "Total activation".to_owned(),
                    points: curve(&|a| 0.05 + 0.0009 * (a - 2.0).powi(2)),
                }],
            },
        ],
    };
    std::fs::write(format!("{base}_afo.svg"), plot.to_svg())?;

    let mut pts = Vec::new();
    for lift in [0.0, 5.0, 10.0, 20.0] {
        for &a in &angles {
            let y = 2.0 + 0.9 * (a + 10.0) - 0.25 * lift;
            pts.push(SweepPoint {
                x: a,
                second: lift,
                y: if lift == 20.0 && a > 12.0 {
                    None
                } else {
                    Some(y)
                },
            });
        }
    }
    let plot2 = LinePlot {
        title: "Orthosis and heel lift study".to_owned(),
        subtitle: None,
        x_label: "Right AFO angle, dorsiflexion + (deg)".to_owned(),
        panels: vec![Panel::by_second_variable(
            "Knee flexion R (deg)",
            "Right heel lift",
            "mm",
            &pts,
        )],
    };
    std::fs::write(format!("{base}_two_variable.svg"), plot2.to_svg())?;
    // The service's one-variable layout: joint angles (both sides), segment angles, activation.
    let xs: Vec<f64> = (0..41).map(|i| -10.0 + 0.625 * f64::from(i)).collect();
    let series = |name: &str, f: &dyn Fn(f64) -> f64| Series {
        name: name.to_owned(),
        points: xs.iter().map(|&a| (a, Some(f(a)))).collect(),
    };
    let plot3 = LinePlot {
        title: "Study: orthoses.right.angle_deg".to_owned(),
        subtitle: Some("41 points".to_owned()),
        x_label: "Right orthosis angle (deg)".to_owned(),
        panels: vec![
            Panel {
                y_label: "Joint angle (deg)".to_owned(),
                series: vec![
                    series("Knee flexion R", &|a| 3.0 + 0.8 * (a + 10.0)),
                    series("Knee flexion L", &|a| 3.0 + 0.3 * (a + 10.0)),
                    series("Hip flexion R", &|a| 2.0 + 0.4 * (a + 10.0)),
                    series("Hip flexion L", &|a| 2.5 + 0.2 * (a + 10.0)),
                    series("Ankle dorsiflexion R", &|a| a),
                    series("Ankle dorsiflexion L", &|a| 2.0 + 0.1 * a),
                ],
            },
            Panel {
                y_label: "Segment angle (deg)".to_owned(),
                series: vec![
                    series("Pelvic tilt", &|a| 10.0 + 0.1 * a),
                    series("Pelvic obliquity", &|a| 0.05 * a),
                    series("Trunk inclination", &|a| 3.0 - 0.05 * a),
                    series("Shank to vertical R", &|a| 2.0 + 0.7 * a),
                    series("Shank to vertical L", &|a| 2.0 + 0.2 * a),
                ],
            },
            Panel {
                y_label: "Total activation (sum, 0-1 each)".to_owned(),
                series: vec![series("Total activation", &|a| {
                    0.2 + 0.002 * (a - 3.0).powi(2)
                })],
            },
        ],
    };
    std::fs::write(format!("{base}_panels.svg"), plot3.to_svg())?;
    eprintln!("wrote {base}_afo.svg, {base}_two_variable.svg and {base}_panels.svg");
    Ok(())
}
