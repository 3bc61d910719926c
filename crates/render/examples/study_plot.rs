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
    eprintln!("wrote {base}_afo.svg and {base}_two_variable.svg");
    Ok(())
}
