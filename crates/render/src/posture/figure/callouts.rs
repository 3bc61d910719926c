//! Clinical angles written beside the stick figures, with leader lines to their joints.

use super::*;

/// One callout: a label, the values by side and the point it refers to.
pub(super) struct Callout {
    pub(super) label: String,
    pub(super) values: Vec<(String, &'static str)>,
    pub(super) anchor: [f64; 3],
}

pub(super) const CALLOUT_FONT: f64 = 11.0;
const LINE: f64 = 13.0;
/// Labels wider than this are broken before their parenthesis ("Pelvic tilt" / "(anterior +)").
const LABEL_WIDTH: f64 = 115.0;

/// The label's lines.
fn label_lines(label: &str) -> Vec<&str> {
    match label.find(" (") {
        Some(i) if text_width(label, CALLOUT_FONT) > LABEL_WIDTH => {
            vec![&label[..i], &label[i + 1..]]
        }
        _ => vec![label],
    }
}

/// Height of a callout block, px.
fn block_height(c: &Callout) -> f64 {
    LINE * (label_lines(&c.label).len() + 1) as f64
}

/// Draws text with a white outline under it, so that it stays legible over lines.
pub(super) fn halo(el: El) -> El {
    el.a("stroke", "#ffffff")
        .a("stroke-width", 3.0)
        .a("stroke-linejoin", "round")
        .a("paint-order", "stroke")
}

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
            label_lines(&c.label)
                .iter()
                .map(|l| text_width(l, CALLOUT_FONT))
                .fold(values, f64::max)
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
    // Block tops: each at its joint's height, pushed down past the one above, then up so that
    // the lowest stays above the floor.
    let gap = 5.0;
    let heights: Vec<f64> = callouts.iter().map(block_height).collect();
    let mut tops: Vec<f64> = callouts.iter().map(|c| view.px(c.anchor).1 - 6.0).collect();
    for i in 1..tops.len() {
        tops[i] = tops[i].max(tops[i - 1] + heights[i - 1] + gap);
    }
    if let (Some(last), Some(h)) = (tops.last_mut(), heights.last()) {
        *last = last.min(floor_y - 8.0 - h);
    }
    for i in (0..tops.len().saturating_sub(1)).rev() {
        tops[i] = tops[i].min(tops[i + 1] - heights[i] - gap);
    }
    svg.start(El::new("g").a("class", "callouts"));
    for (c, top) in callouts.iter().zip(tops) {
        svg.start(
            El::new("g")
                .a("class", "callout")
                .a("data-label", c.label.as_str()),
        );
        let (ax, ay) = view.px(c.anchor);
        svg.empty(
            line(ax + 6.0, ay, col_x - 5.0, top + 6.0)
                .a("stroke", "#8a8a8a")
                .a("stroke-width", 0.9),
        );
        let lines = label_lines(&c.label);
        for (k, l) in lines.iter().enumerate() {
            svg.text_el(
                halo(El::new("text"))
                    .a("class", "callout-label")
                    .a("x", col_x)
                    .a("y", top + 10.0 + LINE * k as f64)
                    .a("font-size", font)
                    .a("fill", "#222222"),
                l,
            );
        }
        let vy = top + 10.0 + LINE * lines.len() as f64;
        let mut x = col_x;
        for (t, colour) in &c.values {
            svg.text_el(
                halo(El::new("text"))
                    .a("class", "callout-value")
                    .a("x", x)
                    .a("y", vy)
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
