//! KKT residuals of the scaled problem (the termination test) and the violation report.
//!
//! With the Lagrangian `f + lambda' g + z' x` the first-order conditions are
//! `grad f + J' lambda + z = 0`, feasibility, and complementarity: `lambda_i > 0` only at an
//! active upper bound, `lambda_i < 0` only at an active lower bound (likewise `z`). The dual
//! residual is divided by `s_d = max(1, mean |multiplier| / 100)` as in IPOPT (Wächter & Biegler
//! 2006, eq. 5), so large multipliers of a degenerate problem do not block termination.

use super::data::{Point, ScaledProblem, is_finite_bound};
use crate::problem::Problem;
use crate::solution::{KktResiduals, Violation, ViolationKind};

/// Complementarity of one two-sided bound `lo <= v <= hi` with multiplier `mult`.
fn complementarity(v: f64, lo: f64, hi: f64, mult: f64) -> f64 {
    if lo == hi {
        return 0.0;
    }
    if mult > 0.0 {
        if is_finite_bound(hi) {
            mult * (hi - v).abs()
        } else {
            mult
        }
    } else if mult < 0.0 {
        if is_finite_bound(lo) {
            -mult * (v - lo).abs()
        } else {
            -mult
        }
    } else {
        0.0
    }
}

/// Scaled KKT residuals at `p` (with derivatives) and multipliers `lambda`, `z`.
pub fn kkt<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    p: &Point,
    lambda: &[f64],
    z: &[f64],
) -> KktResiduals {
    let mut r = p.grad.clone();
    sp.jac_t_mul_add(&p.jac, lambda, &mut r);
    for j in 0..sp.n {
        r[j] += z[j];
    }
    let mult_sum: f64 = lambda.iter().chain(z).map(|v| v.abs()).sum();
    let s_d = (mult_sum / ((sp.n + sp.m).max(1) as f64) / 100.0).max(1.0);
    let dual = r.iter().fold(0.0f64, |a, v| a.max(v.abs())) / s_d;
    let mut primal = sp.violation_inf(&p.g);
    let mut comp = 0.0f64;
    for i in 0..sp.m {
        comp = comp.max(complementarity(
            p.g[i],
            sp.g_lower[i],
            sp.g_upper[i],
            lambda[i],
        ));
    }
    for j in 0..sp.n {
        let (lo, hi, v) = (sp.x_lower[j], sp.x_upper[j], p.x[j]);
        if is_finite_bound(lo) && v < lo {
            primal = primal.max(lo - v);
        }
        if is_finite_bound(hi) && v > hi {
            primal = primal.max(v - hi);
        }
        comp = comp.max(complementarity(v, lo, hi, z[j]));
    }
    KktResiduals {
        primal,
        dual,
        complementarity: comp / s_d,
    }
}

/// The most violated constraints and bounds at `x` (unscaled amounts), largest first.
pub fn worst_violations<P: Problem + ?Sized>(
    problem: &P,
    x: &[f64],
    count: usize,
    threshold: f64,
) -> Vec<Violation> {
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
    problem.variable_bounds(&mut xl, &mut xu);
    let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
    problem.constraint_bounds(&mut gl, &mut gu);
    let mut g = vec![0.0; m];
    problem.constraints(x, &mut g);
    let amount = |v: f64, lo: f64, hi: f64| {
        if is_finite_bound(lo) && v < lo {
            lo - v
        } else if is_finite_bound(hi) && v > hi {
            v - hi
        } else {
            0.0
        }
    };
    let mut out: Vec<Violation> = (0..m)
        .map(|i| Violation {
            kind: ViolationKind::Constraint(i),
            amount: amount(g[i], gl[i], gu[i]),
        })
        .chain((0..n).map(|j| Violation {
            kind: ViolationKind::Bound(j),
            amount: amount(x[j], xl[j], xu[j]),
        }))
        .filter(|v| v.amount > threshold || v.amount.is_nan())
        .collect();
    out.sort_by(|a, b| {
        b.amount
            .partial_cmp(&a.amount)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out.truncate(count);
    out
}
