//! Equality-constrained Newton steps once the active set has settled.
//!
//! When two consecutive QP subproblems agree on the active set, the QP solution is the solution
//! of the equality-constrained QP (EQP) on that set, which needs no interior-point iteration: one
//! sparse `LDL'` solve of the KKT system (Nocedal & Wright 2006, eq. 16.5 and sect. 18.2)
//!
//! ```text
//!   [ H   A' ] [ d  ]   [ -grad f ]      A: Jacobian rows and bound rows of the active set,
//!   [ A   0  ] [ mu ] = [  b - a  ]      b - a: distance of each to its active bound
//! ```
//!
//! with the *exact* Lagrangian Hessian `H`, so the final iterations converge quadratically even
//! where the convexified QP Hessian differs from `H`. The step is used only if the factorization
//! shows the reduced Hessian positive definite (inertia `(n, |A|, 0)`), the multipliers have the
//! signs of their active bounds, and no inactive constraint or bound is crossed; otherwise the
//! iteration falls back to the QP.

use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

use super::data::{Point, ScaledProblem, is_finite_bound};
use super::qp::{CONSTANT, Pattern};
use crate::problem::Problem;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Equal,
    Lower,
    Upper,
}

/// Constraint rows and variable bounds taken as equalities.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ActiveSet {
    pub rows: Vec<(usize, Side)>,
    pub bounds: Vec<(usize, Side)>,
}

/// The active set of a QP solution `d` with multipliers `lambda`, `z` at `point`: equalities,
/// plus inequalities and bounds that are attained by the linearization and carry a multiplier.
pub fn active_set<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    point: &Point,
    d: &[f64],
    lambda: &[f64],
    z: &[f64],
) -> ActiveSet {
    let lam_tol = 1e-7 * (1.0 + lambda.iter().chain(z).fold(0.0f64, |a, v| a.max(v.abs())));
    let mut jd = vec![0.0; sp.m];
    sp.jac_mul(&point.jac, d, &mut jd);
    let near = |v: f64, b: f64| (v - b).abs() <= 1e-6 * (1.0 + b.abs());
    let mut set = ActiveSet::default();
    for i in 0..sp.m {
        let (lo, hi, v) = (sp.g_lower[i], sp.g_upper[i], point.g[i] + jd[i]);
        if lo == hi {
            set.rows.push((i, Side::Equal));
        } else if lambda[i] > lam_tol && is_finite_bound(hi) && near(v, hi) {
            set.rows.push((i, Side::Upper));
        } else if lambda[i] < -lam_tol && is_finite_bound(lo) && near(v, lo) {
            set.rows.push((i, Side::Lower));
        }
    }
    for j in 0..sp.n {
        let (lo, hi, v) = (sp.x_lower[j], sp.x_upper[j], point.x[j] + d[j]);
        if lo == hi {
            set.bounds.push((j, Side::Equal));
        } else if z[j] > lam_tol && is_finite_bound(hi) && near(v, hi) {
            set.bounds.push((j, Side::Upper));
        } else if z[j] < -lam_tol && is_finite_bound(lo) && near(v, lo) {
            set.bounds.push((j, Side::Lower));
        }
    }
    set
}

/// A Newton step: `d` and the multipliers of all rows and bounds (zero off the active set).
pub struct NewtonStep {
    pub d: Vec<f64>,
    pub lambda: Vec<f64>,
    pub z: Vec<f64>,
}

/// Solves the EQP on `active` at `point` (constraint values `g`, which a second-order correction
/// shifts), with Hessian values `(rows, cols, values)` (lower triangle). `None` if the step is
/// not acceptable (see the module documentation).
#[allow(clippy::too_many_arguments)]
pub fn newton_step<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    point: &Point,
    g: &[f64],
    active: &ActiveSet,
    rows: &[usize],
    cols: &[usize],
    values: &[f64],
    factorizations: &mut usize,
    verify: bool,
) -> Option<NewtonStep> {
    let (n, m) = (sp.n, sp.m);
    let na = active.rows.len() + active.bounds.len();
    if na > n {
        return None;
    }
    let dim = n + na;
    // Map constraint row -> KKT row.
    let mut kkt_row = vec![usize::MAX; m];
    for (a, &(i, _)) in active.rows.iter().enumerate() {
        kkt_row[i] = n + a;
    }
    const REG_PRIMAL: f64 = 1e-12;
    const REG_DUAL: f64 = 1e-11;
    let mut entries: Vec<(usize, usize, usize, f64)> =
        Vec::with_capacity(values.len() + sp.jac_rows.len() + dim);
    for k in 0..values.len() {
        entries.push((cols[k], rows[k], k, 1.0));
    }
    let jac_offset = values.len();
    for k in 0..sp.jac_rows.len() {
        let r = kkt_row[sp.jac_rows[k]];
        if r != usize::MAX {
            entries.push((sp.jac_cols[k], r, jac_offset + k, 1.0));
        }
    }
    for (b, &(j, _)) in active.bounds.iter().enumerate() {
        entries.push((j, n + active.rows.len() + b, CONSTANT, 1.0));
    }
    for j in 0..n {
        entries.push((j, j, CONSTANT, REG_PRIMAL));
    }
    for r in n..dim {
        entries.push((r, r, CONSTANT, -REG_DUAL));
    }
    let mut pattern = Pattern::build(dim, dim, entries);
    let mut source = Vec::with_capacity(values.len() + point.jac.len());
    source.extend_from_slice(values);
    source.extend_from_slice(&point.jac);
    pattern.fill(&source);
    let settings = QDLDLSettingsBuilder::default()
        .regularize_enable(false)
        .build()
        .ok()?;
    *factorizations += 1;
    let mut f = QDLDLFactorisation::new(&pattern.matrix, Some(settings)).ok()?;
    if f.positive_inertia() != n || f.D.iter().any(|d| !d.is_finite() || d.abs() < 1e-14) {
        return None;
    }
    let mut rhs = vec![0.0; dim];
    for j in 0..n {
        rhs[j] = -point.grad[j];
    }
    for (a, &(i, side)) in active.rows.iter().enumerate() {
        let b = if side == Side::Upper {
            sp.g_upper[i]
        } else {
            sp.g_lower[i]
        };
        rhs[n + a] = b - g[i];
    }
    for (b, &(j, side)) in active.bounds.iter().enumerate() {
        let bound = if side == Side::Upper {
            sp.x_upper[j]
        } else {
            sp.x_lower[j]
        };
        rhs[n + active.rows.len() + b] = bound - point.x[j];
    }
    let mut sol = rhs.clone();
    f.solve(&mut sol);
    // Iterative refinement against the unregularized system (the regularization only keeps
    // the factorization without pivoting stable).
    let rhs_norm = rhs.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    for _ in 0..5 {
        let mut corr = kkt_residual(&pattern, &sol, &rhs, n, REG_PRIMAL, REG_DUAL);
        if corr.iter().fold(0.0f64, |a, v| a.max(v.abs())) <= 1e-15 * rhs_norm {
            break;
        }
        f.solve(&mut corr);
        for k in 0..dim {
            sol[k] += corr[k];
        }
    }
    if sol.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut d = sol[..n].to_vec();
    let mut lambda = vec![0.0; m];
    let mut z = vec![0.0; n];
    if !verify {
        for (a, &(i, _)) in active.rows.iter().enumerate() {
            lambda[i] = sol[n + a];
        }
        return Some(NewtonStep { d, lambda, z });
    }
    let lam_scale = 1.0 + sol[n..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let sign_tol = 1e-8 * lam_scale;
    for (a, &(i, side)) in active.rows.iter().enumerate() {
        let mu = sol[n + a];
        if (side == Side::Upper && mu < -sign_tol) || (side == Side::Lower && mu > sign_tol) {
            return None;
        }
        lambda[i] = mu;
    }
    for (b, &(j, side)) in active.bounds.iter().enumerate() {
        let mu = sol[n + active.rows.len() + b];
        if (side == Side::Upper && mu < -sign_tol) || (side == Side::Lower && mu > sign_tol) {
            return None;
        }
        z[j] = mu;
        d[j] = if side == Side::Upper {
            sp.x_upper[j]
        } else {
            sp.x_lower[j]
        } - point.x[j];
    }
    // No inactive bound or linearized constraint may be crossed.
    let mut fixed = vec![false; n];
    for &(j, _) in &active.bounds {
        fixed[j] = true;
    }
    for j in 0..n {
        if fixed[j] {
            continue;
        }
        let v = point.x[j] + d[j];
        if (is_finite_bound(sp.x_lower[j]) && v < sp.x_lower[j])
            || (is_finite_bound(sp.x_upper[j]) && v > sp.x_upper[j])
        {
            return None;
        }
    }
    let mut jd = vec![0.0; m];
    sp.jac_mul(&point.jac, &d, &mut jd);
    for i in 0..m {
        if kkt_row[i] != usize::MAX {
            continue;
        }
        let v = g[i] + jd[i];
        let tol = 1e-8 * (1.0 + v.abs());
        if (is_finite_bound(sp.g_lower[i]) && v < sp.g_lower[i] - tol)
            || (is_finite_bound(sp.g_upper[i]) && v > sp.g_upper[i] + tol)
        {
            return None;
        }
    }
    Some(NewtonStep { d, lambda, z })
}

/// `rhs - K sol` for the KKT matrix without its regularization (`pattern` holds the upper
/// triangle including the regularization on the diagonal).
fn kkt_residual(
    pattern: &Pattern,
    sol: &[f64],
    rhs: &[f64],
    n: usize,
    reg_primal: f64,
    reg_dual: f64,
) -> Vec<f64> {
    let a = &pattern.matrix;
    let mut r = rhs.to_vec();
    for c in 0..a.n {
        for p in a.colptr[c]..a.colptr[c + 1] {
            let row = a.rowval[p];
            let mut v = a.nzval[p];
            if row == c {
                v -= if c < n { reg_primal } else { -reg_dual };
                r[row] -= v * sol[c];
            } else {
                r[row] -= v * sol[c];
                r[c] -= v * sol[row];
            }
        }
    }
    r
}

/// Least-squares estimate of the equality multipliers at `point`,
/// `argmin ||grad f + J_E' lambda||` (the initialization of IPOPT, Wächter & Biegler 2006,
/// sect. 3.6), from the augmented system `[I J_E'; J_E 0]`. `None` if there are no equalities
/// or the estimate is implausibly large (`> 1e3`).
pub fn least_squares_multipliers<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    point: &Point,
    factorizations: &mut usize,
) -> Option<Vec<f64>> {
    let mut active = ActiveSet::default();
    for i in 0..sp.m {
        if sp.g_lower[i] == sp.g_upper[i] {
            active.rows.push((i, Side::Equal));
        }
    }
    if active.rows.is_empty() {
        return None;
    }
    let ids: Vec<usize> = (0..sp.n).collect();
    let ones = vec![1.0; sp.n];
    let step = newton_step(
        sp,
        point,
        &sp.g_lower,
        &active,
        &ids,
        &ids,
        &ones,
        factorizations,
        false,
    )?;
    if step.lambda.iter().any(|v| v.abs() > 1e3) {
        return None;
    }
    Some(step.lambda)
}
