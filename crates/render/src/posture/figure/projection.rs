//! Projections of the ground frame onto the figure's panels, and their fitting.

use super::*;

#[derive(Debug, Clone, Copy)]
pub(super) struct Rect {
    pub(super) left: f64,
    pub(super) top: f64,
    pub(super) width: f64,
    pub(super) height: f64,
}

impl Rect {
    pub(super) fn right(&self) -> f64 {
        self.left + self.width
    }
    pub(super) fn bottom(&self) -> f64 {
        self.top + self.height
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ViewKind {
    /// From the subject's right: screen right = +x (forward), up = +y.
    Sagittal,
    /// From the front: screen right = -z (the subject's left), up = +y.
    Frontal,
    /// From above: screen right = +z (the subject's right), up = +x (forward).
    Top,
}

/// A projection of the ground frame onto one panel.
#[derive(Debug, Clone, Copy)]
pub(super) struct View {
    pub(super) kind: ViewKind,
    pub(super) area: Rect,
    /// Pixels per metre (the same on both screen axes).
    pub(super) scale: f64,
    /// World horizontal coordinate (after the view's sign) at the area's left edge.
    pub(super) h0: f64,
    /// World vertical coordinate at the area's bottom edge.
    pub(super) v0: f64,
    /// Width in pixels from the left edge that the axes and grid span; the rest of the area
    /// holds the callouts.
    pub(super) axis_width: f64,
}

impl View {
    pub(super) fn horiz(kind: ViewKind, p: [f64; 3]) -> f64 {
        match kind {
            ViewKind::Sagittal => p[0],
            ViewKind::Frontal => -p[2],
            ViewKind::Top => p[2],
        }
    }
    pub(super) fn vert(kind: ViewKind, p: [f64; 3]) -> f64 {
        match kind {
            ViewKind::Sagittal | ViewKind::Frontal => p[1],
            ViewKind::Top => p[0],
        }
    }
    pub(super) fn px(&self, p: [f64; 3]) -> (f64, f64) {
        (
            self.area.left + (Self::horiz(self.kind, p) - self.h0) * self.scale,
            self.area.bottom() - (Self::vert(self.kind, p) - self.v0) * self.scale,
        )
    }
    pub(super) fn hmap(&self) -> Linear {
        Linear {
            d0: self.h0,
            d1: self.h0 + self.area.width / self.scale,
            p0: self.area.left,
            p1: self.area.right(),
        }
    }
    pub(super) fn vmap(&self) -> Linear {
        Linear {
            d0: self.v0,
            d1: self.v0 + self.area.height / self.scale,
            p0: self.area.bottom(),
            p1: self.area.top,
        }
    }
}

/// Horizontal and vertical extents of a set of points in one view.
pub(super) fn extent(kind: ViewKind, pts: &[[f64; 3]]) -> Option<(f64, f64, f64, f64)> {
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

/// Fits the sagittal and frontal views with one common scale, floor at the bottom, figure
/// centred horizontally.
///
/// `reserve` is the width in pixels kept free on the right of each view for callouts.
pub(super) fn stick_views(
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

pub(super) fn top_view(pts: &[[f64; 3]], area: Rect) -> Option<View> {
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
