//! "Nice" axis ticks (steps of 1, 2, 2.5 or 5 times a power of ten) and their labels.
//!
//! Follows Heckbert, "Nice numbers for graph labels", Graphics Gems (1990), with 2.5 added to
//! the step set so that ranges such as 0-100 % get five intervals instead of ten.

/// Tick positions for an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Lowest tick (at or below the data minimum).
    pub lo: f64,
    /// Highest tick (at or above the data maximum).
    pub hi: f64,
    /// Distance between ticks.
    pub step: f64,
    /// The tick values from `lo` to `hi`.
    pub values: Vec<f64>,
}

/// The nice number nearest to `x` from {1, 2, 2.5, 5, 10} x 10^k (rounding), or the smallest
/// one not below it (when `round` is false).
fn nice_number(x: f64, round: bool) -> f64 {
    let exp = x.log10().floor();
    let base = 10f64.powf(exp);
    let f = x / base;
    let nf = if round {
        if f < 1.5 {
            1.0
        } else if f < 2.25 {
            2.0
        } else if f < 3.5 {
            2.5
        } else if f < 7.5 {
            5.0
        } else {
            10.0
        }
    } else if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 2.5 {
        2.5
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    nf * base
}

/// Ticks covering `[min, max]` with about `target` intervals.
///
/// A degenerate range (min == max) is widened by one unit of its magnitude so that a constant
/// series still gets an axis; non-finite input gives the unit interval.
pub fn nice_ticks(min: f64, max: f64, target: usize) -> Ticks {
    let (mut min, mut max) = if min.is_finite() && max.is_finite() {
        (min.min(max), min.max(max))
    } else {
        (0.0, 1.0)
    };
    if max - min < 1e-12 * (1.0 + min.abs().max(max.abs())) {
        let pad = if min.abs() > 1e-12 {
            min.abs() * 0.1
        } else {
            1.0
        };
        min -= pad;
        max += pad;
    }
    let target = target.max(2) as f64;
    let step = nice_number(nice_number(max - min, false) / target, true);
    let lo = (min / step + 1e-9).floor() * step;
    let hi = (max / step - 1e-9).ceil() * step;
    let n = ((hi - lo) / step).round() as usize;
    let values = (0..=n)
        .map(|i| {
            let v = lo + i as f64 * step;
            // Snap values like 0.30000000000000004 and -0.0 to what a person would write.
            let snapped = (v / step).round() * step;
            if snapped.abs() < step * 1e-9 {
                0.0
            } else {
                snapped
            }
        })
        .collect();
    Ticks {
        lo,
        hi,
        step,
        values,
    }
}

/// Formats a tick value with as many decimals as the step needs (step 0.25 -> two, 5 -> none).
pub fn tick_label(value: f64, step: f64) -> String {
    let mut decimals = 0usize;
    let mut s = step.abs();
    while decimals < 6 && (s - s.round()).abs() > 1e-6 * s.max(1.0) {
        s *= 10.0;
        decimals += 1;
    }
    let v = if value.abs() < step.abs() * 1e-9 {
        0.0
    } else {
        value
    };
    // A minus sign (U+2212) reads better than a hyphen in figures.
    format!("{:.*}", decimals, v).replace('-', "\u{2212}")
}

/// Maps data values linearly from `[d0, d1]` onto pixel positions `[p0, p1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    pub d0: f64,
    pub d1: f64,
    pub p0: f64,
    pub p1: f64,
}

impl Linear {
    pub fn map(&self, v: f64) -> f64 {
        let span = self.d1 - self.d0;
        if span == 0.0 {
            return (self.p0 + self.p1) / 2.0;
        }
        self.p0 + (v - self.d0) / span * (self.p1 - self.p0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_cover_range_with_nice_steps() {
        for &(a, b) in &[
            (-10.0, 15.0),
            (0.0, 1.0),
            (0.013, 0.087),
            (-3.2, -1.1),
            (5.0, 5.0),
        ] {
            let t = nice_ticks(a, b, 5);
            assert!(t.lo <= a.min(b) && t.hi >= a.max(b), "{a} {b} {t:?}");
            let f = t.step / 10f64.powf(t.step.log10().floor());
            assert!(
                [1.0, 2.0, 2.5, 5.0, 10.0]
                    .iter()
                    .any(|n| (f - n).abs() < 1e-9),
                "step {}",
                t.step
            );
            assert!(t.values.len() >= 3 && t.values.len() <= 12, "{t:?}");
        }
        assert_eq!(
            nice_ticks(0.0, 100.0, 5).values,
            vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0]
        );
    }

    #[test]
    fn labels_use_needed_decimals() {
        assert_eq!(tick_label(0.5, 0.25), "0.50");
        assert_eq!(tick_label(-10.0, 5.0), "\u{2212}10");
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
    }
}
