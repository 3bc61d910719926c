//! Second-order check at a KKT point, and a negative-curvature step out of a saddle point.
//!
//! A point that satisfies the first-order (KKT) conditions is a local minimum only if the
//! Lagrangian Hessian `H` is positive semidefinite on the null space of the active
//! constraints' Jacobian `A` (second-order necessary conditions, Nocedal & Wright 2006,
//! Thm. 12.5). The SQP's stopping test sees first-order residuals only; the posture model's
//! default optimum passed it at a saddle point (reduced Hessian eigenvalue -0.0135, 72 active
//! rows of rank 71). At the end of a solve this module
//!
//! 1. takes the *strongly* active set: equality rows, inequality rows and bounds with a
//!    multiplier above `1e-7 (1 + max |multiplier|)`, fixed variables. Weakly active ones (at
//!    their bound with a zero multiplier) are left out, so the test is on a subspace that
//!    contains the critical cone: stricter, and a direction that leaves a weakly active
//!    bound is tried with the other sign (along a null-space direction of a KKT point the
//!    gradient term vanishes, so both signs have the same second-order decrease);
//! 2. factorizes `K = [H + tau I, A'; A, -delta I]` once (QDLDL, AMD ordering, as the EQP
//!    steps of [`super::newton`]). By Sylvester's law of inertia, `K` has `n` positive
//!    eigenvalues exactly when the Schur complement `H + tau I + A'A / delta` is positive
//!    definite, which for small `delta` is the reduced Hessian's smallest eigenvalue being
//!    above `-tau` (dependent active rows, as in the posture model, only add pivots near
//!    `-delta`). `tau = CURVATURE_TOLERANCE * max(1, max |H_ij|)` is the stated tolerance;
//! 3. only when that inertia is wrong, and the free variables number at most
//!    [`DENSE_LIMIT`], computes the reduced Hessian `Z'HZ` densely (null-space basis `Z` from
//!    the eigenvectors of `A'A`), its smallest eigenvalue (`min_curvature`) and eigenvector
//!    `d = Z u`. Above the limit (a collocation NLP: tens of thousands of variables, where
//!    `O(n^3)` would cost more than the solve) only the inertia is reported; no direction is
//!    computed, and the solver flags the point instead of stepping.
//!
//! The cost on a point that passes is one sparse factorization of the size of an EQP step.
//!
//! The escape ([`escape`]): a step `x + alpha s d` along the direction of negative curvature,
//! `s = -sign(grad f' d)`, its length halved from `|d|_inf = 1` (kept inside the bounds)
//! until the l1 merit function falls by `ARMIJO_CURVATURE * alpha^2 d'Hd / 2` (the
//! second-order Armijo condition of curvilinear searches, Moré & Sorensen 1979, "On the use of
//! directions of negative curvature in a modified Newton method"), after one Gauss-Newton
//! projection of the trial point back onto the active constraints (the step leaves their
//! linearization only at second order, which the merit penalty would otherwise charge).

use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::data::{Point, ScaledProblem, is_finite_bound};
use super::merit::merit;
use super::qp::{CONSTANT, Pattern};
use crate::problem::Problem;

/// Largest number of free variables (not fixed by an active bound) for which the reduced
/// Hessian is formed densely to find its smallest eigenvalue and a direction of negative
/// curvature (two symmetric eigenproblems of that size, about 0.1 s at 400).
pub const DENSE_LIMIT: usize = 400;

/// Tolerance on the reduced Hessian's smallest eigenvalue, relative to `max(1, max |H_ij|)`
/// (scaled problem): eigenvalues above `-tau` count as nonnegative.
pub const CURVATURE_TOLERANCE: f64 = 1e-6;

/// Dual regularization `delta` of the inertia test (see the module docs).
const DELTA: f64 = 1e-9;

/// Sufficient-decrease constant of the curvature step.
const ARMIJO_CURVATURE: f64 = 0.1;

/// Outcome of the check at one point.
pub struct Check {
    /// Whether the reduced Hessian is positive semidefinite within the tolerance (`None`: the
    /// factorization failed, nothing is known).
    pub positive_semidefinite: Option<bool>,
    /// Smallest eigenvalue of the reduced (scaled) Hessian, when formed densely.
    pub min_curvature: Option<f64>,
    /// Unit (`inf`-norm) direction of negative curvature, zero on the active bounds.
    pub direction: Option<Vec<f64>>,
    projector: Option<Projector>,
}

/// The active rows restricted to the free variables, and the pseudo-inverse of that matrix
/// from the eigen-decomposition of `A'A` (for the projection back onto the constraints).
struct Projector {
    rows: Vec<usize>,
    free: Vec<usize>,
    a: DMatrix<f64>,
    /// Eigenvectors of `A'A` with nonzero eigenvalue, and those eigenvalues.
    range: Vec<(DVector<f64>, f64)>,
}

/// The strongly active rows and the variables an active bound fixes.
fn strongly_active<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    lambda: &[f64],
    z: &[f64],
) -> (Vec<usize>, Vec<bool>) {
    let tol = 1e-7 * (1.0 + lambda.iter().chain(z).fold(0.0f64, |a, v| a.max(v.abs())));
    let rows = (0..sp.m)
        .filter(|&i| {
            let (lo, hi) = (sp.g_lower[i], sp.g_upper[i]);
            lo == hi
                || (lambda[i] > tol && is_finite_bound(hi))
                || (lambda[i] < -tol && is_finite_bound(lo))
        })
        .collect();
    let fixed = (0..sp.n)
        .map(|j| {
            sp.x_lower[j] == sp.x_upper[j]
                || (z[j] > tol && is_finite_bound(sp.x_upper[j]))
                || (z[j] < -tol && is_finite_bound(sp.x_lower[j]))
        })
        .collect();
    (rows, fixed)
}

/// The second-order check at `point` with multipliers `lambda`, `z` and the exact Lagrangian
/// Hessian `hess` (values on `sp.hess_rows`, `sp.hess_cols`, lower triangle).
pub fn check<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    point: &Point,
    lambda: &[f64],
    z: &[f64],
    hess: &[f64],
    factorizations: &mut usize,
) -> Check {
    let n = sp.n;
    let (rows, fixed) = strongly_active(sp, lambda, z);
    let h_max = hess.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let tau = CURVATURE_TOLERANCE * h_max;
    *factorizations += 1;
    let unknown = Check {
        positive_semidefinite: None,
        min_curvature: None,
        direction: None,
        projector: None,
    };
    let Some(inertia_ok) = inertia_test(sp, point, &rows, &fixed, hess, tau) else {
        return unknown;
    };
    if inertia_ok {
        return Check {
            positive_semidefinite: Some(true),
            ..unknown
        };
    }
    let free: Vec<usize> = (0..n).filter(|&j| !fixed[j]).collect();
    if free.len() > DENSE_LIMIT {
        return Check {
            positive_semidefinite: Some(false),
            ..unknown
        };
    }
    let nf = free.len();
    let mut col = vec![usize::MAX; n];
    for (k, &j) in free.iter().enumerate() {
        col[j] = k;
    }
    let mut h = DMatrix::<f64>::zeros(nf, nf);
    for k in 0..hess.len() {
        let (r, c) = (col[sp.hess_rows[k]], col[sp.hess_cols[k]]);
        if r == usize::MAX || c == usize::MAX {
            continue;
        }
        h[(r, c)] += hess[k];
        if r != c {
            h[(c, r)] += hess[k];
        }
    }
    let mut row_of = vec![usize::MAX; sp.m];
    for (a, &i) in rows.iter().enumerate() {
        row_of[i] = a;
    }
    let mut a = DMatrix::<f64>::zeros(rows.len(), nf);
    for k in 0..sp.jac_rows.len() {
        let (r, c) = (row_of[sp.jac_rows[k]], col[sp.jac_cols[k]]);
        if r != usize::MAX && c != usize::MAX {
            a[(r, c)] += point.jac[k];
        }
    }
    // Null space of A: eigenvectors of A'A with eigenvalue below 1e-12 of the largest
    // (singular values below 1e-6 of the largest count as zero).
    let (basis, range) = if rows.is_empty() {
        (DMatrix::<f64>::identity(nf, nf), vec![])
    } else {
        let eig = SymmetricEigen::new(a.transpose() * &a);
        let top = eig.eigenvalues.iter().fold(0.0f64, |m, v| m.max(*v));
        let mut null = Vec::new();
        let mut range = Vec::new();
        for k in 0..nf {
            let v = eig.eigenvectors.column(k).into_owned();
            if eig.eigenvalues[k] <= 1e-12 * top {
                null.push(v);
            } else {
                range.push((v, eig.eigenvalues[k]));
            }
        }
        if null.is_empty() {
            // No null space: the inertia test was misled by rounding; nothing to step along.
            return Check {
                positive_semidefinite: Some(true),
                ..unknown
            };
        }
        (DMatrix::from_columns(&null), range)
    };
    let reduced = basis.transpose() * &h * &basis;
    let eig = SymmetricEigen::new(reduced);
    let (kmin, lmin) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |b, (k, v)| if *v < b.1 { (k, *v) } else { b },
        );
    if lmin >= -tau {
        return Check {
            positive_semidefinite: Some(true),
            min_curvature: Some(lmin),
            direction: None,
            projector: None,
        };
    }
    let u = eig.eigenvectors.column(kmin);
    let df = &basis * u;
    let scale = df.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut d = vec![0.0; n];
    for (k, &j) in free.iter().enumerate() {
        d[j] = df[k] / scale;
    }
    let projector = Projector {
        rows,
        free,
        a,
        range,
    };
    Check {
        positive_semidefinite: Some(false),
        min_curvature: Some(lmin),
        direction: Some(d),
        projector: Some(projector),
    }
}

/// Inertia of `[H + tau I, A'; A, -delta I]` on the strongly active rows and bounds: `Some(true)`
/// when it has `n` positive eigenvalues, `None` if the factorization fails.
fn inertia_test<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    point: &Point,
    rows: &[usize],
    fixed: &[bool],
    hess: &[f64],
    tau: f64,
) -> Option<bool> {
    let n = sp.n;
    let mut kkt_row = vec![usize::MAX; sp.m];
    for (a, &i) in rows.iter().enumerate() {
        kkt_row[i] = n + a;
    }
    let bounds: Vec<usize> = (0..n).filter(|&j| fixed[j]).collect();
    let dim = n + rows.len() + bounds.len();
    let mut entries = Vec::with_capacity(hess.len() + sp.jac_rows.len() + dim);
    for k in 0..hess.len() {
        entries.push((sp.hess_cols[k], sp.hess_rows[k], k, 1.0));
    }
    for k in 0..sp.jac_rows.len() {
        let r = kkt_row[sp.jac_rows[k]];
        if r != usize::MAX {
            entries.push((sp.jac_cols[k], r, hess.len() + k, 1.0));
        }
    }
    for (b, &j) in bounds.iter().enumerate() {
        entries.push((j, n + rows.len() + b, CONSTANT, 1.0));
    }
    for j in 0..n {
        entries.push((j, j, CONSTANT, tau));
    }
    for r in n..dim {
        entries.push((r, r, CONSTANT, -DELTA));
    }
    let mut pattern = Pattern::build(dim, dim, entries);
    let mut source = Vec::with_capacity(hess.len() + point.jac.len());
    source.extend_from_slice(hess);
    source.extend_from_slice(&point.jac);
    pattern.fill(&source);
    let settings = QDLDLSettingsBuilder::default()
        .regularize_enable(false)
        .build()
        .ok()?;
    let f = QDLDLFactorisation::new(&pattern.matrix, Some(settings)).ok()?;
    if f.D.iter().any(|d| !d.is_finite() || *d == 0.0) {
        return None;
    }
    Some(f.positive_inertia() == n)
}

/// A point of lower merit along the direction of negative curvature of `check` (see the
/// module docs), or `None` if no step length up to `2^-40` gives the required decrease.
pub fn escape<P: Problem + ?Sized>(
    sp: &ScaledProblem<P>,
    point: &Point,
    check: &Check,
    nu: f64,
) -> Option<Point> {
    let d = check.direction.as_ref()?;
    let curvature = check.min_curvature?;
    let d_norm2: f64 = d.iter().map(|v| v * v).sum();
    let kappa = curvature * d_norm2;
    let phi0 = merit(point.f, sp.violation_l1(&point.g), nu);
    let grad_d: f64 = point.grad.iter().zip(d).map(|(a, b)| a * b).sum();
    let first = if grad_d > 0.0 { -1.0 } else { 1.0 };
    for sign in [first, -first] {
        // Longest step inside the bounds.
        let mut alpha_max = 1.0f64;
        for j in 0..sp.n {
            let s = sign * d[j];
            if s > 0.0 && is_finite_bound(sp.x_upper[j]) {
                alpha_max = alpha_max.min((sp.x_upper[j] - point.x[j]) / s);
            } else if s < 0.0 && is_finite_bound(sp.x_lower[j]) {
                alpha_max = alpha_max.min((sp.x_lower[j] - point.x[j]) / s);
            }
        }
        let mut alpha = alpha_max;
        while alpha > 1e-12 {
            let x: Vec<f64> = (0..sp.n)
                .map(|j| point.x[j] + alpha * sign * d[j])
                .collect();
            let mut trial = sp.new_point(x);
            sp.eval_values(&mut trial);
            if let Some(p) = &check.projector {
                project(sp, p, &mut trial);
            }
            let phi = merit(trial.f, sp.violation_l1(&trial.g), nu);
            if phi.is_finite() && phi <= phi0 + ARMIJO_CURVATURE * 0.5 * alpha * alpha * kappa {
                return Some(trial);
            }
            alpha *= 0.5;
        }
    }
    None
}

/// One Gauss-Newton step from `trial` back onto the active rows (minimum-norm correction of
/// the free variables, `c = -A^+ r`), kept if it lowers their violation and stays in bounds.
fn project<P: Problem + ?Sized>(sp: &ScaledProblem<P>, p: &Projector, trial: &mut Point) {
    if p.rows.is_empty() {
        return;
    }
    let r = DVector::from_iterator(
        p.rows.len(),
        p.rows.iter().map(|&i| {
            let gi = trial.g[i];
            if gi > sp.g_upper[i] {
                gi - sp.g_upper[i]
            } else if gi < sp.g_lower[i] || sp.g_lower[i] == sp.g_upper[i] {
                gi - sp.g_lower[i]
            } else {
                // An active inequality inside its bounds: stays where it is.
                0.0
            }
        }),
    );
    let atr = p.a.transpose() * r;
    let mut c = DVector::<f64>::zeros(p.free.len());
    for (v, s) in &p.range {
        c -= v * (v.dot(&atr) / s);
    }
    let mut x = trial.x.clone();
    for (k, &j) in p.free.iter().enumerate() {
        x[j] += c[k];
        if (is_finite_bound(sp.x_lower[j]) && x[j] < sp.x_lower[j])
            || (is_finite_bound(sp.x_upper[j]) && x[j] > sp.x_upper[j])
        {
            return;
        }
    }
    let mut corrected = sp.new_point(x);
    sp.eval_values(&mut corrected);
    let violation =
        |pt: &Point| -> f64 { p.rows.iter().map(|&i| sp.row_violation(i, pt.g[i])).sum() };
    if violation(&corrected) < violation(trial) {
        *trial = corrected;
    }
}
