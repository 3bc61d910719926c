//! The posture figure: sagittal and frontal stick figures at one scale, a top view of the base
//! of support, the clinical angles, a legend and the activation bar chart (issue 4, item 5).

use super::scene::{PostureScene, Side, side_name};
use crate::axes::{self, line};
use crate::geometry::{convex_hull, dist3, lerp3};
use crate::svg::{El, Svg, num, points, text_width};
use crate::ticks::{Linear, nice_ticks};

/// Ground reaction arrows: metres of arrow per body weight of force, so that a foot carrying
/// half the body weight gets an arrow reaching about knee height, where its line of action
/// relative to the knee and ankle can be read.
pub const GRF_METRES_PER_BODY_WEIGHT: f64 = 1.0;

const WIDTH: f64 = 1360.0;
const BASE_HEIGHT: f64 = 1010.0;

pub(crate) const RIGHT: &str = "#c0392b";
pub(crate) const LEFT: &str = "#1f5fa8";
const CENTRE: &str = "#4a4a4a";
const GRF: &str = "#6a3d9a";
const BOS: &str = "#2e9e4f";
const ORTHOSIS: &str = "#e69f00";
const LIFT_FILL: &str = "#d9b98a";
const LIFT_STROKE: &str = "#8a6a3b";
const FLOOR: &str = "#ececec";

fn side_colour(side: Option<Side>) -> &'static str {
    match side {
        Some(Side::Right) => RIGHT,
        Some(Side::Left) => LEFT,
        None => CENTRE,
    }
}

/// Side of a point from its gait2392-style suffix.
fn point_side(name: &str) -> Option<Side> {
    if name.ends_with("_r") {
        Some(Side::Right)
    } else if name.ends_with("_l") {
        Some(Side::Left)
    } else {
        None
    }
}

#[derive(Debug, Clone, Copy)]
struct Rect {
    left: f64,
    top: f64,
    width: f64,
    height: f64,
}

impl Rect {
    fn right(&self) -> f64 {
        self.left + self.width
    }
    fn bottom(&self) -> f64 {
        self.top + self.height
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum ViewKind {
    /// From the subject's right: screen right = +x (forward), up = +y.
    Sagittal,
    /// From the front: screen right = -z (the subject's left), up = +y.
    Frontal,
    /// From above: screen right = +z (the subject's right), up = +x (forward).
    Top,
}

/// A projection of the ground frame onto one panel.
#[derive(Debug, Clone, Copy)]
struct View {
    kind: ViewKind,
    area: Rect,
    /// Pixels per metre (the same on both screen axes).
    scale: f64,
    /// World horizontal coordinate (after the view's sign) at the area's left edge.
    h0: f64,
    /// World vertical coordinate at the area's bottom edge.
    v0: f64,
    /// Width in pixels from the left edge that the axes and grid span; the rest of the area
    /// holds the callouts.
    axis_width: f64,
}

impl View {
    fn horiz(kind: ViewKind, p: [f64; 3]) -> f64 {
        match kind {
            ViewKind::Sagittal => p[0],
            ViewKind::Frontal => -p[2],
            ViewKind::Top => p[2],
        }
    }
    fn vert(kind: ViewKind, p: [f64; 3]) -> f64 {
        match kind {
            ViewKind::Sagittal | ViewKind::Frontal => p[1],
            ViewKind::Top => p[0],
        }
    }
    fn px(&self, p: [f64; 3]) -> (f64, f64) {
        (
            self.area.left + (Self::horiz(self.kind, p) - self.h0) * self.scale,
            self.area.bottom() - (Self::vert(self.kind, p) - self.v0) * self.scale,
        )
    }
    fn hmap(&self) -> Linear {
        Linear {
            d0: self.h0,
            d1: self.h0 + self.area.width / self.scale,
            p0: self.area.left,
            p1: self.area.right(),
        }
    }
    fn vmap(&self) -> Linear {
        Linear {
            d0: self.v0,
            d1: self.v0 + self.area.height / self.scale,
            p0: self.area.bottom(),
            p1: self.area.top,
        }
    }
}

/// Horizontal and vertical extents of a set of points in one view.
fn extent(kind: ViewKind, pts: &[[f64; 3]]) -> Option<(f64, f64, f64, f64)> {
    let mut it = pts.iter().filter(|p| p.iter().all(|v| v.is_finite()));
    let first = it.next()?;
    let (mut h_lo, mut h_hi) = (View::horiz(kind, *first), View::horiz(kind, *first));
    let (mut v_lo, mut v_hi) = (View::vert(kind, *first), View::vert(kind, *first));
    for p in it {
        let (h, v) = (View::horiz(kind, *p), View::vert(kind, *p));
        h_lo = h_lo.min(h);
        h_hi = h_hi.max(h);
        v_lo = v_lo.min(v);
        v_hi = v_hi.max(v);
    }
    Some((h_lo, h_hi, v_lo, v_hi))
}

/// All points that the stick views must show.
fn body_points(scene: &PostureScene) -> Vec<[f64; 3]> {
    let mut pts: Vec<[f64; 3]> = scene.points.values().copied().collect();
    for side in [Side::Right, Side::Left] {
        let f = scene.feet.get(side);
        pts.extend(f.sole.iter().chain(&f.contacts).chain(&f.support));
        if let Some(g) = scene.grf.get(side) {
            pts.push(g.cop_m);
            pts.push(grf_tip(scene, g.cop_m, g.force_n));
        }
    }
    pts.extend(&scene.base_of_support);
    pts.push(scene.com_m);
    pts
}

/// All points that the top view must show (feet, base of support, pressure centres, COM).
fn ground_points(scene: &PostureScene) -> Vec<[f64; 3]> {
    let mut pts = Vec::new();
    for side in [Side::Right, Side::Left] {
        let f = scene.feet.get(side);
        pts.extend(f.sole.iter().chain(&f.contacts).chain(&f.support));
        if let Some(g) = scene.grf.get(side) {
            pts.push(g.cop_m);
        }
    }
    pts.extend(&scene.base_of_support);
    pts.push(scene.com_m);
    pts
}

fn grf_tip(scene: &PostureScene, cop: [f64; 3], f: [f64; 3]) -> [f64; 3] {
    let k = if scene.body_weight_n > 0.0 && scene.body_weight_n.is_finite() {
        GRF_METRES_PER_BODY_WEIGHT / scene.body_weight_n
    } else {
        0.0
    };
    [cop[0] + k * f[0], cop[1] + k * f[1], cop[2] + k * f[2]]
}

/// Draws the posture figure as a standalone SVG document.
///
/// Never panics: values that cannot be drawn (unknown point names, non-finite numbers,
/// activations outside 0..1) are left out and listed in red at the foot of the figure, so a
/// reader sees that something is missing (see [`PostureScene::problems`]).
pub fn posture_svg(scene: &PostureScene) -> String {
    let problems = scene.problems();
    let height = BASE_HEIGHT + 16.0 * problems.len() as f64;
    let mut svg = Svg::new(WIDTH, height);
    svg.text_el(El::new("title"), &scene.title);
    svg.text_el(
        El::new("desc"),
        "Standing posture: sagittal view from the right, frontal view from the front, top view \
         of the base of support, clinical angles and muscle activations. Ground frame: x forward, \
         y up, z to the subject's right, metres.",
    );
    svg.empty(
        El::new("rect")
            .a("width", WIDTH)
            .a("height", height)
            .a("fill", "#ffffff"),
    );

    // Titles.
    svg.text_el(
        El::new("text")
            .a("class", "title")
            .a("x", 40.0)
            .a("y", 36.0)
            .a("font-size", 22.0)
            .a("font-weight", "bold")
            .a("fill", "#111111"),
        &scene.title,
    );
    if let Some(sub) = &scene.subtitle {
        svg.text_el(
            El::new("text")
                .a("class", "subtitle")
                .a("x", 40.0)
                .a("y", 60.0)
                .a("font-size", 14.0)
                .a("fill", "#444444"),
            sub,
        );
    }

    // One scale for the sagittal and frontal views, fitted to both.
    let sag_area = Rect {
        left: 85.0,
        top: 110.0,
        width: 370.0,
        height: 450.0,
    };
    let fro_area = Rect {
        left: 545.0,
        ..sag_area
    };
    let pts = body_points(scene);
    let reserve = |k: ViewKind| {
        let w = callout_width(&callouts(scene, k));
        if w > 0.0 { w + 30.0 } else { 0.0 }
    };
    let (sag, fro) = stick_views(
        &pts,
        sag_area,
        fro_area,
        (reserve(ViewKind::Sagittal), reserve(ViewKind::Frontal)),
    );
    draw_stick_view(&mut svg, scene, &sag, "Sagittal view (from the right)");
    draw_stick_view(&mut svg, scene, &fro, "Frontal view (from the front)");

    let top_area = Rect {
        left: 1045.0,
        top: 110.0,
        width: 280.0,
        height: 200.0,
    };
    if let Some(top) = top_view(&ground_points(scene), top_area) {
        draw_top_view(&mut svg, scene, &top);
    }
    let y = draw_angle_table(&mut svg, scene, 990.0, 395.0);
    draw_info(&mut svg, scene, 990.0, y + 14.0);
    draw_legend(&mut svg, 40.0, 640.0, 900.0);
    draw_activations(
        &mut svg,
        scene,
        Rect {
            left: 95.0,
            top: 745.0,
            width: 1230.0,
            height: 170.0,
        },
    );

    if !problems.is_empty() {
        let mut y = BASE_HEIGHT - 4.0;
        svg.start(El::new("g").a("class", "problems"));
        for p in &problems {
            svg.text_el(
                El::new("text")
                    .a("class", "problem")
                    .a("x", 40.0)
                    .a("y", y)
                    .a("font-size", 12.0)
                    .a("fill", "#b00020"),
                &format!("Not drawn: {p}"),
            );
            y += 16.0;
        }
        svg.end();
    }
    svg.finish()
}

/// Fits the sagittal and frontal views with one common scale, floor at the bottom, figure
/// centred horizontally.
///
/// `reserve` is the width in pixels kept free on the right of each view for callouts.
fn stick_views(
    pts: &[[f64; 3]],
    sag_area: Rect,
    fro_area: Rect,
    reserve: (f64, f64),
) -> (View, View) {
    let floor_band = 0.085;
    let (sh_lo, sh_hi, sv_lo, sv_hi) =
        extent(ViewKind::Sagittal, pts).unwrap_or((-0.3, 0.3, 0.0, 1.8));
    let (fh_lo, fh_hi, _, _) = extent(ViewKind::Frontal, pts).unwrap_or((-0.3, 0.3, 0.0, 1.8));
    let v_lo = sv_lo.min(0.0) - floor_band;
    let v_hi = sv_hi.max(0.5) + 0.06;
    let min_width = 0.6;
    let sag_w = (sh_hi - sh_lo + 0.24).max(min_width);
    let fro_w = (fh_hi - fh_lo + 0.24).max(min_width);
    let (sag_free, fro_free) = (
        (sag_area.width - reserve.0).max(sag_area.width / 3.0),
        (fro_area.width - reserve.1).max(fro_area.width / 3.0),
    );
    let scale = (sag_area.height / (v_hi - v_lo))
        .min(sag_free / sag_w)
        .min(fro_free / fro_w);
    let sag = View {
        kind: ViewKind::Sagittal,
        area: sag_area,
        scale,
        h0: (sh_lo + sh_hi) / 2.0 - sag_free / scale / 2.0,
        v0: v_lo,
        axis_width: sag_free,
    };
    let fro = View {
        kind: ViewKind::Frontal,
        area: fro_area,
        scale,
        h0: (fh_lo + fh_hi) / 2.0 - fro_free / scale / 2.0,
        v0: v_lo,
        axis_width: fro_free,
    };
    (sag, fro)
}

fn top_view(pts: &[[f64; 3]], area: Rect) -> Option<View> {
    let (h_lo, h_hi, v_lo, v_hi) = extent(ViewKind::Top, pts)?;
    let pad = 0.05;
    let w = (h_hi - h_lo + 2.0 * pad).max(0.2);
    let h = (v_hi - v_lo + 2.0 * pad).max(0.2);
    let scale = (area.width / w).min(area.height / h);
    Some(View {
        kind: ViewKind::Top,
        area,
        scale,
        h0: (h_lo + h_hi) / 2.0 - area.width / scale / 2.0,
        v0: (v_lo + v_hi) / 2.0 - area.height / scale / 2.0,
        axis_width: area.width,
    })
}

fn panel_title(svg: &mut Svg, area: Rect, title: &str) {
    svg.text_el(
        El::new("text")
            .a("class", "panel-title")
            .a("x", area.left + area.width / 2.0)
            .a("y", area.top - 14.0)
            .a("font-size", 14.5)
            .a("font-weight", "bold")
            .a("text-anchor", "middle")
            .a("fill", "#222222"),
        title,
    );
}

fn draw_stick_view(svg: &mut Svg, scene: &PostureScene, view: &View, title: &str) {
    let id = match view.kind {
        ViewKind::Sagittal => "sagittal",
        ViewKind::Frontal => "frontal",
        ViewKind::Top => "top",
    };
    svg.start(El::new("g").a("class", "view").a("data-view", id));
    panel_title(svg, view.area, title);

    // Axes with the same metric ticks in both views.
    let axis_right = view.area.left + view.axis_width;
    let hmap = Linear {
        d1: view.h0 + view.axis_width / view.scale,
        p1: axis_right,
        ..view.hmap()
    };
    let vmap = view.vmap();
    let hticks = nice_ticks(hmap.d0, hmap.d1, 4);
    let vticks = {
        let mut t = nice_ticks(0.0, vmap.d1, 6);
        t.values.retain(|v| *v >= 0.0);
        t
    };
    let (h_title, label_of): (&str, &dyn Fn(f64) -> f64) = match view.kind {
        ViewKind::Frontal => ("z, to the subject\u{2019}s right (m)  \u{2190}", &|v| -v),
        _ => ("x, forward (m)  \u{2192}", &|v| v),
    };
    axes::side_axis(
        svg,
        &vmap,
        view.area.left,
        &vticks,
        "Height y (m)",
        false,
        Some(axis_right),
        48.0,
    );
    axes::bottom_axis(
        svg,
        &hmap,
        view.area.bottom(),
        &hticks,
        label_of,
        h_title,
        Some(view.area.top),
    );

    // Floor: the band below y = 0.
    let (_, floor_y) = view.px([0.0, 0.0, 0.0]);
    svg.empty(
        El::new("rect")
            .a("class", "floor")
            .a("x", view.area.left)
            .a("y", floor_y)
            .a("width", view.axis_width)
            .a("height", (view.area.bottom() - floor_y).max(0.0))
            .a("fill", FLOOR),
    );
    svg.empty(
        line(view.area.left, floor_y, axis_right, floor_y)
            .a("stroke", "#777777")
            .a("stroke-width", 1.5),
    );
    if view.kind == ViewKind::Frontal {
        // Radiological side markers: the subject's right is on the viewer's left.
        for (side, x, anchor) in [
            (Side::Right, view.area.left + 10.0, "start"),
            (Side::Left, axis_right - 10.0, "end"),
        ] {
            svg.text_el(
                El::new("text")
                    .a("class", "side-marker")
                    .a("x", x)
                    .a("y", view.area.top + 22.0)
                    .a("font-size", 18.0)
                    .a("font-weight", "bold")
                    .a("text-anchor", anchor)
                    .a("fill", side_colour(Some(side))),
                side.letter(),
            );
        }
    } else {
        for (txt, x, anchor) in [
            ("posterior", view.area.left + 8.0, "start"),
            ("anterior", axis_right - 8.0, "end"),
        ] {
            svg.text_el(
                El::new("text")
                    .a("class", "side-marker")
                    .a("x", x)
                    .a("y", view.area.top + 18.0)
                    .a("font-size", 11.5)
                    .a("font-style", "italic")
                    .a("text-anchor", anchor)
                    .a("fill", "#666666"),
                txt,
            );
        }
    }

    // Heel lifts: the support surface and its footprint on the floor enclose the wedge.
    for side in [Side::Right, Side::Left] {
        let foot = scene.feet.get(side);
        let lifted = foot.support.iter().any(|p| p[1] > 0.0005);
        if lifted && foot.support.iter().all(|p| p.iter().all(|v| v.is_finite())) {
            let mut proj: Vec<(f64, f64)> = Vec::new();
            for p in &foot.support {
                proj.push(view.px(*p));
                proj.push(view.px([p[0], 0.0, p[2]]));
            }
            let hull = convex_hull(&proj);
            svg.empty(
                El::new("polygon")
                    .a("class", "heel-lift")
                    .a("data-side", side_name(side))
                    .a("points", points(&hull))
                    .a("fill", LIFT_FILL)
                    .a("stroke", LIFT_STROKE)
                    .a("stroke-width", 1.0),
            );
        }
    }

    // Base of support: a band under the floor line over its extent in this view.
    if let Some((h_lo, h_hi, _, _)) = extent(view.kind, &scene.base_of_support) {
        let hm = view.hmap();
        svg.empty(
            El::new("rect")
                .a("class", "bos")
                .a("x", hm.map(h_lo))
                .a("y", floor_y + 1.5)
                .a("width", (hm.map(h_hi) - hm.map(h_lo)).max(1.0))
                .a("height", 6.0)
                .a("fill", BOS)
                .a("fill-opacity", 0.75),
        );
    }

    // Segments: in the sagittal view the left (far) side first, the right (near) side last.
    let order: [Option<Side>; 3] = match view.kind {
        ViewKind::Sagittal => [Some(Side::Left), None, Some(Side::Right)],
        _ => [None, Some(Side::Left), Some(Side::Right)],
    };
    for side in order {
        if let Some(side) = side {
            draw_orthosis(svg, scene, view, side);
        }
        for seg in scene.segments.iter().filter(|s| s.side == side) {
            let (Some(a), Some(b)) = (scene.points.get(&seg.from), scene.points.get(&seg.to))
            else {
                continue;
            };
            if !a.iter().chain(b).all(|v| v.is_finite()) {
                continue;
            }
            let (x1, y1) = view.px(*a);
            let (x2, y2) = view.px(*b);
            svg.start(
                line(x1, y1, x2, y2)
                    .a("class", "segment")
                    .a("data-name", seg.name.as_str())
                    .a("stroke", side_colour(side))
                    .a("stroke-width", 4.0)
                    .a("stroke-linecap", "round"),
            );
            svg.text_el(El::new("title"), &seg.name);
            svg.end();
        }
    }

    // Soles and contact points.
    for side in [Side::Left, Side::Right] {
        let foot = scene.feet.get(side);
        if foot.sole.len() >= 2 {
            let mut proj: Vec<(f64, f64)> = foot.sole.iter().map(|p| view.px(*p)).collect();
            proj.push(proj[0]);
            svg.empty(
                El::new("polyline")
                    .a("class", "sole")
                    .a("data-side", side_name(side))
                    .a("points", points(&proj))
                    .a("fill", "none")
                    .a("stroke", side_colour(Some(side)))
                    .a("stroke-width", 2.0)
                    .a("stroke-linejoin", "round"),
            );
        }
        for c in &foot.contacts {
            let (x, y) = view.px(*c);
            svg.empty(
                El::new("rect")
                    .a("class", "contact")
                    .a("x", x - 2.0)
                    .a("y", y - 2.0)
                    .a("width", 4.0)
                    .a("height", 4.0)
                    .a("fill", "#222222"),
            );
        }
    }

    // Joint centres, far side first.
    let mut names: Vec<&String> = scene.points.keys().collect();
    names.sort_by_key(|n| match (view.kind, point_side(n)) {
        (ViewKind::Sagittal, Some(Side::Left)) => 0,
        (ViewKind::Sagittal, None) => 1,
        _ => 2,
    });
    for name in names {
        let p = scene.points[name];
        if !p.iter().all(|v| v.is_finite()) || name == "head_top" {
            continue;
        }
        let (x, y) = view.px(p);
        let small = name.starts_with("heel") || name.starts_with("toe");
        svg.start(
            El::new("circle")
                .a("class", "joint")
                .a("data-name", name.as_str())
                .a("cx", x)
                .a("cy", y)
                .a("r", if small { 2.5 } else { 4.0 })
                .a("fill", "#ffffff")
                .a("stroke", side_colour(point_side(name)))
                .a("stroke-width", 2.0),
        );
        svg.text_el(El::new("title"), name);
        svg.end();
    }

    // Head: a circle hanging from the head top towards the lumbar joint.
    if let (Some(top), Some(lumbar)) = (scene.points.get("head_top"), scene.points.get("lumbar")) {
        let len = dist3(*top, *lumbar);
        if len > 1e-6 && top.iter().chain(lumbar).all(|v| v.is_finite()) {
            let r = 0.13 * len;
            let c = lerp3(*top, *lumbar, r / len);
            let (cx, cy) = view.px(c);
            svg.empty(
                El::new("circle")
                    .a("class", "head")
                    .a("data-name", "head_top")
                    .a("cx", cx)
                    .a("cy", cy)
                    .a("r", r * view.scale)
                    .a("fill", "#f2f2f2")
                    .a("stroke", CENTRE)
                    .a("stroke-width", 2.5),
            );
        }
    }

    // Centre of mass and its plumb line to the floor.
    if scene.com_m.iter().all(|v| v.is_finite()) {
        let (cx, cy) = view.px(scene.com_m);
        let (_, gy) = view.px([scene.com_m[0], 0.0, scene.com_m[2]]);
        svg.empty(
            line(cx, cy, cx, gy)
                .a("class", "plumb")
                .a("stroke", "#111111")
                .a("stroke-width", 1.3)
                .a("stroke-dasharray", "6 4"),
        );
        com_symbol(svg, cx, cy, 7.0);
    }

    // Ground reaction forces, from the centre of pressure.
    for side in [Side::Right, Side::Left] {
        let Some(g) = scene.grf.get(side) else {
            continue;
        };
        if !(g.cop_m.iter().chain(&g.force_n).all(|v| v.is_finite())) {
            continue;
        }
        let from = view.px(g.cop_m);
        let to = view.px(grf_tip(scene, g.cop_m, g.force_n));
        arrow(svg, from, to, GRF, side);
        if view.kind == ViewKind::Frontal && scene.body_weight_n > 0.0 {
            let pct = 100.0 * g.force_n[1] / scene.body_weight_n;
            let dx = if side == Side::Right { -6.0 } else { 6.0 };
            svg.text_el(
                El::new("text")
                    .a("class", "grf-label")
                    .a("x", to.0 + dx)
                    .a("y", to.1 - 6.0)
                    .a("font-size", 11.0)
                    .a(
                        "text-anchor",
                        if side == Side::Right { "end" } else { "start" },
                    )
                    .a("fill", GRF),
                &format!("{} {:.0} % BW", side.letter(), pct),
            );
        }
    }
    draw_lift_labels(svg, scene, view, floor_y);
    draw_callouts(svg, scene, view, floor_y);
    svg.end();
}

/// Heel lifts are thin at figure scale: name them in the floor band under the heel.
fn draw_lift_labels(svg: &mut Svg, scene: &PostureScene, view: &View, floor_y: f64) {
    let lifted: Vec<(Side, f64, f64)> = [Side::Right, Side::Left]
        .into_iter()
        .filter(|s| scene.feet.get(*s).heel_lift_mm > 0.0)
        .filter_map(|s| {
            let f = scene.feet.get(s);
            let (lo, hi, _, _) = extent(view.kind, &f.support)?;
            Some((s, lo, hi))
        })
        .collect();
    let label = |s: Side| format!("{} {:.0} mm", s.letter(), scene.feet.get(s).heel_lift_mm);
    let mut items: Vec<(String, f64)> = Vec::new();
    if view.kind == ViewKind::Sagittal {
        // Both heels project to about the same place: one label.
        if let Some((_, lo, _)) = lifted.first() {
            let names: Vec<String> = lifted.iter().map(|(s, _, _)| label(*s)).collect();
            items.push((
                format!("heel lift {}", names.join(", ")),
                view.hmap().map(*lo),
            ));
        }
    } else {
        for (s, lo, hi) in &lifted {
            items.push((
                format!("lift {}", label(*s)),
                view.hmap().map((lo + hi) / 2.0),
            ));
        }
    }
    for (text, x) in items {
        svg.text_el(
            El::new("text")
                .a("class", "lift-label")
                .a("x", x)
                .a("y", floor_y + 17.5)
                .a("font-size", 10.0)
                .a(
                    "text-anchor",
                    if view.kind == ViewKind::Sagittal {
                        "start"
                    } else {
                        "middle"
                    },
                )
                .a("fill", LIFT_STROKE),
            &text,
        );
    }
}

/// One callout: a label, the values by side and the point it refers to.
struct Callout {
    label: String,
    values: Vec<(String, &'static str)>,
    anchor: [f64; 3],
}

const CALLOUT_FONT: f64 = 11.0;

fn plane_of(kind: ViewKind) -> Option<super::scene::Plane> {
    match kind {
        ViewKind::Sagittal => Some(super::scene::Plane::Sagittal),
        ViewKind::Frontal => Some(super::scene::Plane::Frontal),
        ViewKind::Top => None,
    }
}

/// The callouts of one view: annotations of its plane that name a known point, one callout
/// per label (right before left).
fn callouts(scene: &PostureScene, kind: ViewKind) -> Vec<Callout> {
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
fn callout_width(callouts: &[Callout]) -> f64 {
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
fn draw_callouts(svg: &mut Svg, scene: &PostureScene, view: &View, floor_y: f64) {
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

/// An orthosis as a broad translucent band under the limb it braces: an AFO along the back of
/// the shank, round the heel and along the sole; a knee lock over the knee.
fn draw_orthosis(svg: &mut Svg, scene: &PostureScene, view: &View, side: Side) {
    let Some(o) = scene.orthoses.get(side) else {
        return;
    };
    let s = side.suffix();
    let get = |n: &str| scene.points.get(&format!("{n}_{s}")).copied();
    let path: Option<Vec<[f64; 3]>> = if o.kind.is_ankle_foot() {
        match (get("knee"), get("ankle"), get("heel"), get("toe")) {
            (Some(k), Some(a), Some(h), Some(t)) => {
                Some(vec![lerp3(a, k, 0.62), a, h, lerp3(h, t, 0.78)])
            }
            _ => None,
        }
    } else {
        match (get("hip"), get("knee"), get("ankle")) {
            (Some(h), Some(k), Some(a)) => Some(vec![lerp3(k, h, 0.55), k, lerp3(k, a, 0.55)]),
            _ => None,
        }
    };
    if let Some(path) = path {
        let proj: Vec<(f64, f64)> = path.iter().map(|p| view.px(*p)).collect();
        svg.start(
            El::new("polyline")
                .a("class", "orthosis")
                .a("data-side", side_name(side))
                .a("points", points(&proj))
                .a("fill", "none")
                .a("stroke", ORTHOSIS)
                .a("stroke-opacity", 0.6)
                .a("stroke-width", 10.0)
                .a("stroke-linejoin", "round")
                .a("stroke-linecap", "round"),
        );
        svg.text_el(El::new("title"), &orthosis_text(o));
        svg.end();
    }
}

/// The usual centre-of-mass symbol: a circle with two opposite black quadrants.
fn com_symbol(svg: &mut Svg, cx: f64, cy: f64, r: f64) {
    svg.start(El::new("g").a("class", "com"));
    svg.empty(
        El::new("circle")
            .a("cx", cx)
            .a("cy", cy)
            .a("r", r)
            .a("fill", "#ffffff")
            .a("stroke", "#111111")
            .a("stroke-width", 1.5),
    );
    for (sx, sy) in [(1.0, 1.0), (-1.0, -1.0)] {
        let d = format!(
            "M{},{} L{},{} A{},{} 0 0 1 {},{} Z",
            num(cx),
            num(cy),
            num(cx + sx * r),
            num(cy),
            num(r),
            num(r),
            num(cx),
            num(cy + sy * r)
        );
        svg.empty(El::new("path").a("d", d).a("fill", "#111111"));
    }
    svg.end();
}

/// An arrow from `from` to `to` (pixels) with a filled head.
fn arrow(svg: &mut Svg, from: (f64, f64), to: (f64, f64), colour: &str, side: Side) {
    svg.start(
        El::new("g")
            .a("class", "grf")
            .a("data-side", side_name(side)),
    );
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        // No load on this foot: a ring marks the (unloaded) point of application.
        svg.empty(
            El::new("circle")
                .a("cx", from.0)
                .a("cy", from.1)
                .a("r", 4.0)
                .a("fill", "none")
                .a("stroke", colour)
                .a("stroke-width", 1.5),
        );
    } else {
        let (ux, uy) = (dx / len, dy / len);
        let head = 11.0_f64.min(0.6 * len);
        let base = (to.0 - ux * head, to.1 - uy * head);
        svg.empty(
            line(from.0, from.1, base.0, base.1)
                .a("stroke", colour)
                .a("stroke-width", 2.5),
        );
        let w = 4.5;
        svg.empty(
            El::new("polygon")
                .a(
                    "points",
                    points(&[
                        to,
                        (base.0 - uy * w, base.1 + ux * w),
                        (base.0 + uy * w, base.1 - ux * w),
                    ]),
                )
                .a("fill", colour),
        );
        svg.empty(
            El::new("circle")
                .a("cx", from.0)
                .a("cy", from.1)
                .a("r", 2.5)
                .a("fill", colour),
        );
    }
    svg.end();
}

fn draw_top_view(svg: &mut Svg, scene: &PostureScene, view: &View) {
    svg.start(El::new("g").a("class", "view").a("data-view", "top"));
    panel_title(svg, view.area, "Base of support (from above)");
    let hmap = view.hmap();
    let vmap = view.vmap();
    axes::side_axis(
        svg,
        &vmap,
        view.area.left,
        &nice_ticks(vmap.d0, vmap.d1, 4),
        "x, forward (m)",
        false,
        Some(view.area.right()),
        44.0,
    );
    axes::bottom_axis(
        svg,
        &hmap,
        view.area.bottom(),
        &nice_ticks(hmap.d0, hmap.d1, 4),
        &|v| v,
        "z, to the subject\u{2019}s right (m)",
        Some(view.area.top),
    );
    for side in [Side::Right, Side::Left] {
        let foot = scene.feet.get(side);
        if foot.support.iter().any(|p| p[1] > 0.0005) && foot.support.len() >= 3 {
            let proj: Vec<(f64, f64)> = foot.support.iter().map(|p| view.px(*p)).collect();
            svg.empty(
                El::new("polygon")
                    .a("class", "heel-lift")
                    .a("points", points(&proj))
                    .a("fill", LIFT_FILL)
                    .a("fill-opacity", 0.7)
                    .a("stroke", LIFT_STROKE),
            );
        }
    }
    if scene.base_of_support.len() >= 3 {
        let proj: Vec<(f64, f64)> = scene.base_of_support.iter().map(|p| view.px(*p)).collect();
        svg.empty(
            El::new("polygon")
                .a("class", "bos")
                .a("points", points(&proj))
                .a("fill", BOS)
                .a("fill-opacity", 0.15)
                .a("stroke", BOS)
                .a("stroke-width", 1.5)
                .a("stroke-dasharray", "5 3"),
        );
    }
    for side in [Side::Right, Side::Left] {
        let foot = scene.feet.get(side);
        let c = side_colour(Some(side));
        if foot.sole.len() >= 3 {
            let proj: Vec<(f64, f64)> = foot.sole.iter().map(|p| view.px(*p)).collect();
            svg.empty(
                El::new("polygon")
                    .a("class", "sole")
                    .a("points", points(&proj))
                    .a("fill", c)
                    .a("fill-opacity", 0.12)
                    .a("stroke", c)
                    .a("stroke-width", 2.0),
            );
            // Side letter just beyond the toes.
            let front = foot
                .sole
                .iter()
                .copied()
                .fold([f64::NEG_INFINITY, 0.0, 0.0], |a, p| {
                    if p[0] > a[0] { p } else { a }
                });
            let (x, y) = view.px(front);
            svg.text_el(
                El::new("text")
                    .a("x", x)
                    .a("y", y - 6.0)
                    .a("font-size", 13.0)
                    .a("font-weight", "bold")
                    .a("text-anchor", "middle")
                    .a("fill", c),
                side.letter(),
            );
        }
        for p in &foot.contacts {
            let (x, y) = view.px(*p);
            svg.empty(
                El::new("rect")
                    .a("class", "contact")
                    .a("x", x - 2.0)
                    .a("y", y - 2.0)
                    .a("width", 4.0)
                    .a("height", 4.0)
                    .a("fill", "#222222"),
            );
        }
        if let Some(g) = scene.grf.get(side) {
            let (x, y) = view.px(g.cop_m);
            svg.start(
                El::new("g")
                    .a("class", "cop")
                    .a("data-side", side_name(side)),
            );
            svg.empty(
                El::new("circle")
                    .a("cx", x)
                    .a("cy", y)
                    .a("r", 4.5)
                    .a("fill", "none")
                    .a("stroke", GRF)
                    .a("stroke-width", 1.8),
            );
            svg.empty(
                line(x - 6.0, y, x + 6.0, y)
                    .a("stroke", GRF)
                    .a("stroke-width", 1.2),
            );
            svg.empty(
                line(x, y - 6.0, x, y + 6.0)
                    .a("stroke", GRF)
                    .a("stroke-width", 1.2),
            );
            svg.end();
        }
    }
    if scene.com_m.iter().all(|v| v.is_finite()) {
        let (x, y) = view.px(scene.com_m);
        com_symbol(svg, x, y, 6.0);
    }
    svg.end();
}

fn fmt_deg(v: f64) -> String {
    format!("{:.1}", v).replace('-', "\u{2212}")
}

fn orthosis_text(o: &super::scene::Orthosis) -> String {
    let mut s = o.kind.name().to_owned();
    if let Some(a) = o.angle_deg {
        s.push_str(&format!(" {}\u{00b0}", fmt_deg(a)));
    }
    if let Some(d) = &o.detail {
        s.push_str(&format!(" ({d})"));
    }
    s
}

/// The clinical angles as a table with right and left columns; returns the y below it.
fn draw_angle_table(svg: &mut Svg, scene: &PostureScene, x: f64, y: f64) -> f64 {
    // Rows: distinct labels in order of first appearance.
    let mut rows: Vec<(&str, [Option<f64>; 3])> = Vec::new();
    for a in &scene.annotations {
        let col = match a.side {
            Some(Side::Right) => 0,
            Some(Side::Left) => 1,
            None => 2,
        };
        match rows.iter_mut().find(|(l, _)| *l == a.label) {
            Some((_, v)) => v[col] = Some(a.value_deg),
            None => {
                let mut v = [None; 3];
                v[col] = Some(a.value_deg);
                rows.push((a.label.as_str(), v));
            }
        }
    }
    svg.start(El::new("g").a("class", "angle-table"));
    svg.text_el(
        El::new("text")
            .a("x", x)
            .a("y", y)
            .a("font-size", 14.5)
            .a("font-weight", "bold")
            .a("fill", "#222222"),
        "Clinical angles (deg)",
    );
    let (cr, cl) = (x + 245.0, x + 315.0);
    let mut yy = y + 22.0;
    for (txt, cx, c) in [("R", cr, RIGHT), ("L", cl, LEFT)] {
        svg.text_el(
            El::new("text")
                .a("x", cx)
                .a("y", yy)
                .a("font-size", 12.5)
                .a("font-weight", "bold")
                .a("text-anchor", "end")
                .a("fill", c),
            txt,
        );
    }
    svg.empty(line(x, yy + 5.0, x + 330.0, yy + 5.0).a("stroke", "#999999"));
    yy += 21.0;
    for (i, (label, v)) in rows.iter().enumerate() {
        if i % 2 == 1 {
            svg.empty(
                El::new("rect")
                    .a("x", x - 4.0)
                    .a("y", yy - 14.0)
                    .a("width", 338.0)
                    .a("height", 19.0)
                    .a("fill", "#f4f4f4"),
            );
        }
        svg.text_el(
            El::new("text")
                .a("class", "annotation-label")
                .a("x", x)
                .a("y", yy)
                .a("font-size", 12.5)
                .a("fill", "#222222"),
            label,
        );
        let cell = |svg: &mut Svg, cx: f64, val: f64, colour: &str| {
            svg.text_el(
                El::new("text")
                    .a("class", "annotation-value")
                    .a("x", cx)
                    .a("y", yy)
                    .a("font-size", 12.5)
                    .a("text-anchor", "end")
                    .a("fill", colour),
                &fmt_deg(val),
            );
        };
        if let Some(r) = v[0] {
            cell(svg, cr, r, RIGHT);
        }
        if let Some(l) = v[1] {
            cell(svg, cl, l, LEFT);
        }
        if let Some(c) = v[2] {
            cell(svg, (cr + cl) / 2.0, c, "#222222");
        }
        yy += 19.0;
    }
    svg.end();
    yy
}

/// Loads and devices, as short lines under the angle table.
fn draw_info(svg: &mut Svg, scene: &PostureScene, x: f64, y: f64) {
    let mut lines: Vec<String> = Vec::new();
    if scene.body_weight_n.is_finite() && scene.body_weight_n > 0.0 {
        lines.push(format!("Body weight: {:.0} N", scene.body_weight_n));
        let pct = |s: Side| {
            scene
                .grf
                .get(s)
                .as_ref()
                .map(|g| format!("{:.0} %", 100.0 * g.force_n[1] / scene.body_weight_n))
                .unwrap_or_else(|| "\u{2013}".to_owned())
        };
        lines.push(format!(
            "Vertical GRF (% BW): R {} \u{00b7} L {}",
            pct(Side::Right),
            pct(Side::Left)
        ));
    }
    if let Some(m) = scene.bos_margin_m {
        lines.push(format!(
            "COM margin to edge of support: {} mm",
            format!("{:.0}", m * 1000.0).replace('-', "\u{2212}")
        ));
    }
    let orth = |s: Side| {
        scene
            .orthoses
            .get(s)
            .as_ref()
            .map(orthosis_text)
            .unwrap_or_else(|| "none".to_owned())
    };
    lines.push(format!("Orthosis R: {}", orth(Side::Right)));
    lines.push(format!("Orthosis L: {}", orth(Side::Left)));
    lines.push(format!(
        "Heel lift: R {:.0} mm \u{00b7} L {:.0} mm",
        scene.feet.right.heel_lift_mm, scene.feet.left.heel_lift_mm
    ));
    svg.start(El::new("g").a("class", "info"));
    let mut yy = y;
    for l in &lines {
        svg.text_el(
            El::new("text")
                .a("x", x)
                .a("y", yy)
                .a("font-size", 12.0)
                .a("fill", "#333333"),
            l,
        );
        yy += 17.0;
    }
    svg.end();
}

/// The legend of the stick views, flowed into rows of `width` pixels.
fn draw_legend(svg: &mut Svg, x: f64, y: f64, width: f64) {
    #[derive(Clone, Copy)]
    enum Sym {
        Line(&'static str),
        Joint,
        Com,
        Arrow,
        Band(&'static str),
        Brace,
        Lift,
        Contact,
    }
    let items: [(Sym, &str); 10] = [
        (Sym::Line(RIGHT), "Right side"),
        (Sym::Line(LEFT), "Left side"),
        (Sym::Line(CENTRE), "Pelvis, trunk, head"),
        (Sym::Joint, "Joint centre"),
        (Sym::Com, "Centre of mass, plumb line"),
        (
            Sym::Arrow,
            "Ground reaction force at the centre of pressure (1 m = body weight)",
        ),
        (Sym::Band(BOS), "Base of support"),
        (Sym::Brace, "Orthosis"),
        (Sym::Lift, "Heel lift"),
        (Sym::Contact, "Contact point"),
    ];
    svg.start(El::new("g").a("class", "legend"));
    let (mut cx, mut cy) = (x, y);
    for (sym, label) in items {
        let w = 34.0 + text_width(label, 12.0) + 22.0;
        if cx + w > x + width && cx > x {
            cx = x;
            cy += 22.0;
        }
        let (sx, sy) = (cx, cy);
        match sym {
            Sym::Line(c) => svg.empty(
                line(sx, sy, sx + 26.0, sy)
                    .a("stroke", c)
                    .a("stroke-width", 4.0)
                    .a("stroke-linecap", "round"),
            ),
            Sym::Joint => svg.empty(
                El::new("circle")
                    .a("cx", sx + 13.0)
                    .a("cy", sy)
                    .a("r", 4.0)
                    .a("fill", "#ffffff")
                    .a("stroke", CENTRE)
                    .a("stroke-width", 2.0),
            ),
            Sym::Com => {
                svg.empty(
                    line(sx + 13.0, sy - 8.0, sx + 13.0, sy + 8.0)
                        .a("stroke", "#111111")
                        .a("stroke-dasharray", "3 2"),
                );
                com_symbol(svg, sx + 13.0, sy, 6.0)
            }
            Sym::Arrow => {
                svg.empty(
                    line(sx, sy, sx + 18.0, sy)
                        .a("stroke", GRF)
                        .a("stroke-width", 2.5),
                );
                svg.empty(
                    El::new("polygon")
                        .a(
                            "points",
                            points(&[
                                (sx + 28.0, sy),
                                (sx + 18.0, sy - 4.5),
                                (sx + 18.0, sy + 4.5),
                            ]),
                        )
                        .a("fill", GRF),
                );
            }
            Sym::Band(c) => svg.empty(
                El::new("rect")
                    .a("x", sx)
                    .a("y", sy - 3.0)
                    .a("width", 26.0)
                    .a("height", 6.0)
                    .a("fill", c)
                    .a("fill-opacity", 0.75),
            ),
            Sym::Brace => svg.empty(
                line(sx + 2.0, sy, sx + 24.0, sy)
                    .a("stroke", ORTHOSIS)
                    .a("stroke-opacity", 0.7)
                    .a("stroke-width", 12.0)
                    .a("stroke-linecap", "round"),
            ),
            Sym::Lift => svg.empty(
                El::new("polygon")
                    .a(
                        "points",
                        points(&[(sx, sy + 5.0), (sx + 26.0, sy + 5.0), (sx, sy - 5.0)]),
                    )
                    .a("fill", LIFT_FILL)
                    .a("stroke", LIFT_STROKE),
            ),
            Sym::Contact => svg.empty(
                El::new("rect")
                    .a("x", sx + 11.0)
                    .a("y", sy - 2.0)
                    .a("width", 4.0)
                    .a("height", 4.0)
                    .a("fill", "#222222"),
            ),
        }
        svg.text_el(
            El::new("text")
                .a("x", sx + 34.0)
                .a("y", sy + 4.0)
                .a("font-size", 12.0)
                .a("fill", "#333333"),
            label,
        );
        cx += w;
    }
    svg.end();
}

/// Splits `label` into at most three lines of at most `max_width` pixels at `font` size.
fn wrap(label: &str, max_width: f64, font: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in label.split_whitespace() {
        match lines.last_mut() {
            Some(last) if text_width(&format!("{last} {word}"), font) <= max_width => {
                last.push(' ');
                last.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    if lines.len() > 3 {
        let rest = lines.split_off(2).join(" ");
        lines.push(rest);
    }
    lines
}

/// The bar chart of activations: per group, right and left bars side by side, 0-100 %.
fn draw_activations(svg: &mut Svg, scene: &PostureScene, area: Rect) {
    svg.start(El::new("g").a("class", "activations"));
    svg.text_el(
        El::new("text")
            .a("class", "panel-title")
            .a("x", area.left - 55.0)
            .a("y", area.top - 22.0)
            .a("font-size", 14.5)
            .a("font-weight", "bold")
            .a("fill", "#222222"),
        "Muscle activation",
    );
    let mut keys = vec![(RIGHT, "Right"), (LEFT, "Left")];
    if scene.activations.iter().any(|g| g.midline.is_some()) {
        keys.push((CENTRE, "Midline (trunk)"));
    }
    let n_keys = keys.len() as f64;
    for (i, (c, t)) in keys.iter().enumerate() {
        let lx = area.right() - 80.0 * n_keys - 70.0 * (n_keys - 2.0) + 80.0 * i as f64 + 10.0;
        svg.empty(
            El::new("rect")
                .a("x", lx)
                .a("y", area.top - 33.0)
                .a("width", 14.0)
                .a("height", 12.0)
                .a("fill", *c),
        );
        svg.text_el(
            El::new("text")
                .a("x", lx + 20.0)
                .a("y", area.top - 23.0)
                .a("font-size", 12.0)
                .a("fill", "#333333"),
            t,
        );
    }
    let max_val = scene
        .activations
        .iter()
        .flat_map(|g| [g.right, g.left, g.midline])
        .flatten()
        .filter(|v| v.is_finite())
        .fold(1.0_f64, f64::max);
    // Values above 100 % (outside the model's bounds) extend the axis rather than being cut.
    let ticks = nice_ticks(0.0, 100.0 * max_val, 5);
    let vmap = Linear {
        d0: 0.0,
        d1: ticks.hi,
        p0: area.bottom(),
        p1: area.top,
    };
    axes::side_axis(
        svg,
        &vmap,
        area.left,
        &ticks,
        "Activation (% of maximum)",
        false,
        Some(area.right()),
        44.0,
    );
    svg.empty(
        line(area.left, area.bottom(), area.right(), area.bottom())
            .a("stroke", axes::AXIS)
            .a("stroke-width", 1.2),
    );
    let n = scene.activations.len().max(1) as f64;
    let gw = area.width / n;
    // Group labels: one font size for all, small enough that the longest word fits its slot.
    let longest_word = scene
        .activations
        .iter()
        .flat_map(|g| g.label.split_whitespace())
        .map(|w| text_width(w, 10.5))
        .fold(0.0, f64::max);
    let label_font = if longest_word > gw - 4.0 {
        (10.5 * (gw - 4.0) / longest_word).max(7.5)
    } else {
        10.5
    };
    let bw = (gw * 0.34).min(26.0);
    for (i, g) in scene.activations.iter().enumerate() {
        let cx = area.left + gw * (i as f64 + 0.5);
        for (side, v, x) in [
            (Some(Side::Right), g.right, cx - bw - 1.0),
            (Some(Side::Left), g.left, cx + 1.0),
            (None, g.midline, cx - bw / 2.0),
        ] {
            let Some(v) = v.filter(|v| v.is_finite()) else {
                continue;
            };
            let pct = 100.0 * v;
            let top = vmap.map(pct.max(0.0));
            svg.start(
                El::new("rect")
                    .a("class", "bar")
                    .a("data-side", side.map_or("midline", side_name))
                    .a("data-group", g.label.as_str())
                    .a("x", x)
                    .a("y", top)
                    .a("width", bw)
                    .a("height", (area.bottom() - top).max(0.0))
                    .a("fill", side_colour(side)),
            );
            svg.text_el(
                El::new("title"),
                &format!(
                    "{} {}: {:.1} %",
                    g.label,
                    side.map_or("midline", |s| s.letter()),
                    pct
                ),
            );
            svg.end();
            svg.text_el(
                El::new("text")
                    .a("class", "bar-value")
                    .a("x", x + bw / 2.0)
                    .a("y", top - 3.0)
                    .a("font-size", 9.5)
                    .a("text-anchor", "middle")
                    .a("fill", "#333333"),
                &format!("{:.0}", pct),
            );
        }
        let lines = wrap(&g.label, gw - 2.0, label_font);
        for (k, l) in lines.iter().enumerate() {
            svg.text_el(
                El::new("text")
                    .a("class", "group-label")
                    .a("x", cx)
                    .a("y", area.bottom() + 15.0 + 12.5 * k as f64)
                    .a("font-size", label_font)
                    .a("text-anchor", "middle")
                    .a("fill", "#333333"),
                l,
            );
        }
    }
    svg.text_el(
        El::new("text")
            .a("class", "axis-title")
            .a("x", area.left + area.width / 2.0)
            .a("y", area.bottom() + 62.0)
            .a("font-size", 12.5)
            .a("text-anchor", "middle")
            .a("fill", axes::AXIS),
        "Muscle group (right and left side)",
    );
    svg.end();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_words_and_limits_lines() {
        let w = wrap("Other plantar flexors of the ankle", 60.0, 10.0);
        assert!(w.len() <= 3);
        assert_eq!(w.join(" "), "Other plantar flexors of the ankle");
    }

    #[test]
    fn frontal_view_puts_subject_right_on_viewer_left() {
        let area = Rect {
            left: 0.0,
            top: 0.0,
            width: 100.0,
            height: 100.0,
        };
        let pts = [[0.0, 0.0, 0.1], [0.0, 1.0, -0.1]];
        let (sag, fro) = stick_views(&pts, area, area, (0.0, 0.0));
        assert!(fro.px([0.0, 0.5, 0.1]).0 < fro.px([0.0, 0.5, -0.1]).0);
        assert!(sag.px([0.1, 0.5, 0.0]).0 > sag.px([0.0, 0.5, 0.0]).0);
        assert!(sag.px([0.0, 1.0, 0.0]).1 < sag.px([0.0, 0.0, 0.0]).1);
        assert_eq!(sag.scale, fro.scale);
    }
}
