//! Clinical angles written beside the stick figures, with leader lines to their joints.

use super::*;

/// One callout: a label, the values by side and the point it refers to.
pub(super) struct Callout {
    pub(super) label: String,
    pub(super) values: Vec<(String, &'static str)>,
    pub(super) anchor: [f64; 3],
}

pub(super) const CALLOUT_FONT: f64 = 11.0;

pub(super) fn plane_of(kind: ViewKind) -> Option<crate::posture::Plane> {
    match kind {
        ViewKind::Sagittal => Some(crate::posture::Plane::Sagittal),
        ViewKind::Frontal => Some(crate::posture::Plane::Frontal),
        ViewKind::Top => None,
    }
}

/// The callouts of one view: annotations of its plane that name a known point, one callout
/// per label (right before left).
pub(super) fn callouts(scene: &PostureScene, kind: ViewKind) -> Vec<Callout> {
    let Some(plane) = plane_of(kind) else {
        return Vec::new();
    };
    let mut out: Vec<Callout> = Vec::new();
    for a in scene.annotations.iter().filter(|a| a.plane == plane) {
        let Some(p) = a.at.as_ref().and_then(|n| scene.points.get(n)) else {
            continue;
        };
        if !a.value_deg.is_finite() || !p.iter().all(|v| v.is_finite()) {
            continue;
        }
        let value = match a.side {
            Some(s) => (
                format!("{} {}\u{b0}", s.letter(), fmt_deg(a.value_deg)),
                side_colour(Some(s)),
            ),
            None => (format!("{}\u{b0}", fmt_deg(a.value_deg)), "#222222"),
        };
        match out.iter_mut().find(|c| c.label == a.label) {
            Some(c) => c.values.push(value),
            None => out.push(Callout {
                label: a.label.clone(),
                values: vec![value],
                anchor: *p,
            }),
        }
    }
    for c in &mut out {
        c.values
            .sort_by_key(|(t, _)| if t.starts_with('R') { 0 } else { 1 });
    }
    out
}

/// Width of the widest callout, px (0 without callouts).
pub(super) fn callout_width(callouts: &[Callout]) -> f64 {
    callouts
        .iter()
        .map(|c| {
            let values: f64 = c
                .values
                .iter()
                .map(|(t, _)| text_width(t, CALLOUT_FONT) + 12.0)
                .sum();
            text_width(&c.label, CALLOUT_FONT).max(values)
        })
        .fold(0.0, f64::max)
}

/// Clinical angles written beside the figure (the anterior side in the sagittal view, the
/// subject's left in the frontal view), with leader lines to their joints, stacked so that
/// they never overlap.
pub(super) fn draw_callouts(svg: &mut Svg, scene: &PostureScene, view: &View, floor_y: f64) {
    let mut callouts = callouts(scene, view.kind);
    if callouts.is_empty() {
        return;
    }
    let font = CALLOUT_FONT;
    let width = callout_width(&callouts);
    let body_right = scene
        .points
        .values()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .map(|p| view.px(*p).0)
        .fold(f64::NEG_INFINITY, f64::max);
    let col_x = (body_right + 28.0).min(view.area.right() - 4.0 - width);
    callouts.sort_by(|a, b| view.px(a.anchor).1.total_cmp(&view.px(b.anchor).1));
    let h = 30.0;
    let mut ys: Vec<f64> = callouts.iter().map(|c| view.px(c.anchor).1).collect();
    for i in 1..ys.len() {
        ys[i] = ys[i].max(ys[i - 1] + h);
    }
    let bottom = floor_y - 24.0;
    if let Some(last) = ys.last_mut() {
        *last = last.min(bottom);
    }
    for i in (0..ys.len().saturating_sub(1)).rev() {
        ys[i] = ys[i].min(ys[i + 1] - h);
    }
    svg.start(El::new("g").a("class", "callouts"));
    for (c, y) in callouts.iter().zip(ys) {
        svg.start(
            El::new("g")
                .a("class", "callout")
                .a("data-label", c.label.as_str()),
        );
        let (ax, ay) = view.px(c.anchor);
        svg.empty(
            line(ax + 6.0, ay, col_x - 5.0, y + 2.0)
                .a("stroke", "#8a8a8a")
                .a("stroke-width", 0.9),
        );
        svg.text_el(
            El::new("text")
                .a("x", col_x)
                .a("y", y - 2.0)
                .a("font-size", font)
                .a("fill", "#222222"),
            &c.label,
        );
        let mut x = col_x;
        for (t, colour) in &c.values {
            svg.text_el(
                El::new("text")
                    .a("class", "callout-value")
                    .a("x", x)
                    .a("y", y + 11.5)
                    .a("font-size", font)
                    .a("font-weight", "bold")
                    .a("fill", *colour),
                t,
            );
            x += text_width(t, font) + 12.0;
        }
        svg.end();
    }
    svg.end();
}
