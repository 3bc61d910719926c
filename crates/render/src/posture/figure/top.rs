//! The base of support seen from above: soles, support surfaces, pressure centres and COM.

use super::*;

pub(super) fn draw_top_view(svg: &mut Svg, scene: &PostureScene, view: &View) {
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
