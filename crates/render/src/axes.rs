//! Axis drawing shared by the posture figure and the study plots: tick marks, tick labels,
//! light grid lines and axis titles.

use crate::svg::{El, Svg};
use crate::ticks::{Linear, Ticks, tick_label};

/// Colour of axes, ticks and tick labels.
pub const AXIS: &str = "#333333";
/// Colour of grid lines.
pub const GRID: &str = "#e3e3e3";

/// A horizontal axis along `y_px` from `map.p0` to `map.p1` (pixel), ticks inside `[d0, d1]`.
///
/// `label_of` turns a data value into the printed tick label (it lets a reversed axis print
/// the original coordinate). Grid lines run up to `grid_top` when given.
pub fn bottom_axis(
    svg: &mut Svg,
    map: &Linear,
    y_px: f64,
    ticks: &Ticks,
    label_of: &dyn Fn(f64) -> f64,
    title: &str,
    grid_top: Option<f64>,
) {
    let (lo, hi) = (map.d0.min(map.d1), map.d0.max(map.d1));
    svg.start(El::new("g").a("class", "axis x-axis"));
    if let Some(top) = grid_top {
        for &v in ticks.values.iter().filter(|v| in_range(**v, lo, hi)) {
            let x = map.map(v);
            svg.empty(
                line(x, top, x, y_px)
                    .a("stroke", GRID)
                    .a("stroke-width", 1.0),
            );
        }
    }
    svg.empty(
        line(map.p0, y_px, map.p1, y_px)
            .a("stroke", AXIS)
            .a("stroke-width", 1.2),
    );
    for &v in ticks.values.iter().filter(|v| in_range(**v, lo, hi)) {
        let x = map.map(v);
        svg.empty(
            line(x, y_px, x, y_px + 5.0)
                .a("stroke", AXIS)
                .a("stroke-width", 1.0),
        );
        svg.text_el(
            El::new("text")
                .a("class", "tick-label")
                .a("x", x)
                .a("y", y_px + 18.0)
                .a("font-size", 11.0)
                .a("text-anchor", "middle")
                .a("fill", AXIS),
            &tick_label(label_of(v), ticks.step),
        );
    }
    svg.text_el(
        El::new("text")
            .a("class", "axis-title")
            .a("x", (map.p0 + map.p1) / 2.0)
            .a("y", y_px + 36.0)
            .a("font-size", 12.5)
            .a("text-anchor", "middle")
            .a("fill", AXIS),
        title,
    );
    svg.end();
}

/// A vertical axis at `x_px`; `right` puts labels to the right (a secondary axis).
#[allow(clippy::too_many_arguments)]
pub fn side_axis(
    svg: &mut Svg,
    map: &Linear,
    x_px: f64,
    ticks: &Ticks,
    title: &str,
    right: bool,
    grid_to: Option<f64>,
    title_offset: f64,
) {
    let (lo, hi) = (map.d0.min(map.d1), map.d0.max(map.d1));
    svg.start(El::new("g").a("class", "axis y-axis"));
    if let Some(other) = grid_to {
        for &v in ticks.values.iter().filter(|v| in_range(**v, lo, hi)) {
            let y = map.map(v);
            svg.empty(
                line(x_px, y, other, y)
                    .a("stroke", GRID)
                    .a("stroke-width", 1.0),
            );
        }
    }
    svg.empty(
        line(x_px, map.p0, x_px, map.p1)
            .a("stroke", AXIS)
            .a("stroke-width", 1.2),
    );
    let dir = if right { 1.0 } else { -1.0 };
    for &v in ticks.values.iter().filter(|v| in_range(**v, lo, hi)) {
        let y = map.map(v);
        svg.empty(
            line(x_px, y, x_px + 5.0 * dir, y)
                .a("stroke", AXIS)
                .a("stroke-width", 1.0),
        );
        svg.text_el(
            El::new("text")
                .a("class", "tick-label")
                .a("x", x_px + 8.0 * dir)
                .a("y", y + 4.0)
                .a("font-size", 11.0)
                .a("text-anchor", if right { "start" } else { "end" })
                .a("fill", AXIS),
            &tick_label(v, ticks.step),
        );
    }
    let tx = x_px + title_offset * dir;
    let ty = (map.p0 + map.p1) / 2.0;
    svg.text_el(
        El::new("text")
            .a("class", "axis-title")
            .a("x", tx)
            .a("y", ty)
            .a("font-size", 12.5)
            .a("text-anchor", "middle")
            .a("fill", AXIS)
            .a(
                "transform",
                format!(
                    "rotate({} {} {})",
                    if right { 90 } else { -90 },
                    crate::svg::num(tx),
                    crate::svg::num(ty)
                ),
            ),
        title,
    );
    svg.end();
}

fn in_range(v: f64, lo: f64, hi: f64) -> bool {
    let eps = 1e-9 * (hi - lo).abs().max(1e-12);
    v >= lo - eps && v <= hi + eps
}

/// A `<line>` element from (x1, y1) to (x2, y2).
pub fn line(x1: f64, y1: f64, x2: f64, y2: f64) -> El {
    El::new("line")
        .a("x1", x1)
        .a("y1", y1)
        .a("x2", x2)
        .a("y2", y2)
}
