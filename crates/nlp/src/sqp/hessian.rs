//! The Hessian of the QP subproblem, kept positive semidefinite.
//!
//! * [`HessianMode::Exact`]: the problem's Lagrangian Hessian, convexified. When the problem
//!   provides [`Problem::convexified_hessian_values`] (the AD adapter projects every element's
//!   local block onto the PSD cone) that is used. Otherwise a multiple of the identity is added,
//!   `H + delta I`, with `delta` found by sparse `LDL'` inertia tests (Nocedal & Wright 2006,
//!   sect. 3.4, "modified Cholesky by shifting"; the strategy of IPOPT, Wächter & Biegler 2006,
//!   sect. 3.1): `delta = 0` first, then `delta_0 = 1e-4`, multiplied by 8 until the factor has
//!   `n` positive pivots; the last successful `delta / 3` starts the next search.
//! * [`HessianMode::DampedBfgs`]: a dense BFGS matrix with Powell's damping (N&W Procedure
//!   18.2), which keeps it positive definite; for problems with at most a few thousand variables.

use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

use super::data::ScaledProblem;
use super::qp::{CONSTANT, Pattern};
use crate::problem::Problem;
use crate::settings::HessianMode;

/// Largest `n` for the dense damped BFGS matrix.
pub const MAX_BFGS_VARIABLES: usize = 3000;

pub struct HessianState {
    pub mode: HessianMode,
    n: usize,
    /// Structure (lower triangle) of the values handed to the QP.
    pub rows: Vec<usize>,
    pub cols: Vec<usize>,
    pub values: Vec<f64>,
    /// BFGS matrix, dense row-major (BFGS mode only).
    bfgs: Vec<f64>,
    bfgs_initialized: bool,
    /// Upper-triangular pattern `H + delta I` for inertia tests (exact mode without a problem
    /// convexification).
    shift_pattern: Option<(Pattern, Vec<usize>)>,
    last_shift: f64,
    bfgs_updates: usize,
    /// Diagonal shift `delta` the QP must add to `values` (exact mode, generic convexification).
    pub extra_diagonal: f64,
    pub factorizations: usize,
}

impl HessianState {
    pub fn new<P: Problem + ?Sized>(sp: &ScaledProblem<P>, mode: HessianMode) -> Self {
        let n = sp.n;
        let (rows, cols) = match mode {
            HessianMode::Exact => (sp.hess_rows.clone(), sp.hess_cols.clone()),
            HessianMode::DampedBfgs => {
                let mut r = Vec::with_capacity(n * (n + 1) / 2);
                let mut c = Vec::with_capacity(n * (n + 1) / 2);
                for i in 0..n {
                    for j in 0..=i {
                        r.push(i);
                        c.push(j);
                    }
                }
                (r, c)
            }
        };
        let len = rows.len();
        HessianState {
            mode,
            n,
            rows,
            cols,
            values: vec![0.0; len],
            bfgs: if mode == HessianMode::DampedBfgs {
                vec![0.0; n * n]
            } else {
                vec![]
            },
            bfgs_initialized: false,
            shift_pattern: None,
            last_shift: 0.0,
            bfgs_updates: 0,
            extra_diagonal: 0.0,
            factorizations: 0,
        }
    }

    /// Computes the (convexified) QP Hessian at `x` with scaled multipliers `lambda`.
    pub fn update<P: Problem + ?Sized>(
        &mut self,
        sp: &ScaledProblem<P>,
        x: &[f64],
        lambda: &[f64],
    ) {
        self.extra_diagonal = 0.0;
        match self.mode {
            HessianMode::Exact => {
                if !sp.hessian(x, lambda, true, &mut self.values) {
                    self.shift_to_positive_definite();
                }
            }
            HessianMode::DampedBfgs => {
                if !self.bfgs_initialized {
                    for j in 0..self.n {
                        self.bfgs[j * self.n + j] = 1.0;
                    }
                    self.bfgs_initialized = true;
                }
                let mut k = 0;
                for i in 0..self.n {
                    for j in 0..=i {
                        self.values[k] = self.bfgs[i * self.n + j];
                        k += 1;
                    }
                }
            }
        }
    }

    fn shift_to_positive_definite(&mut self) {
        let n = self.n;
        if self.shift_pattern.is_none() {
            let mut entries: Vec<(usize, usize, usize, f64)> = (0..self.rows.len())
                .map(|k| (self.cols[k], self.rows[k], k, 1.0))
                .collect();
            for j in 0..n {
                entries.push((j, j, CONSTANT, 0.0));
            }
            let pattern = Pattern::build(n, n, entries);
            let diag = (0..n).map(|j| pattern.position(j, j)).collect();
            self.shift_pattern = Some((pattern, diag));
        }
        let (pattern, diag) = self.shift_pattern.as_mut().unwrap();
        pattern.fill(&self.values);
        let base = pattern.matrix.nzval.clone();
        let settings = QDLDLSettingsBuilder::default()
            .regularize_enable(false)
            .build()
            .expect("qdldl settings");
        let mut delta = 0.0;
        let mut tries = 0;
        loop {
            pattern.matrix.nzval.copy_from_slice(&base);
            for &p in diag.iter() {
                pattern.matrix.nzval[p] += delta;
            }
            self.factorizations += 1;
            let ok = match QDLDLFactorisation::new(&pattern.matrix, Some(settings.clone())) {
                Ok(f) => f.positive_inertia() == n && f.D.iter().all(|d| d.is_finite() && *d > 0.0),
                Err(_) => false,
            };
            if ok {
                break;
            }
            tries += 1;
            delta = if delta == 0.0 {
                if self.last_shift > 0.0 {
                    (self.last_shift / 3.0).max(1e-8)
                } else {
                    1e-4
                }
            } else {
                delta * 8.0
            };
            if tries > 60 {
                break;
            }
        }
        self.last_shift = delta;
        // The diagonal may be absent from the problem's structure; the QP pattern always
        // contains it, so the QP adds `extra_diagonal` there.
        self.extra_diagonal = delta;
    }

    /// Powell-damped BFGS update with step `s` and Lagrangian-gradient change `y`.
    pub fn bfgs_update(&mut self, s: &[f64], y: &[f64]) {
        let n = self.n;
        let b = &mut self.bfgs;
        if self.bfgs_updates == 0 {
            // Shanno-Phua scaling of the initial matrix (N&W eq. 6.20): B0 = (y'y / s'y) I.
            let yy: f64 = y.iter().map(|v| v * v).sum();
            let sy: f64 = s.iter().zip(y).map(|(a, c)| a * c).sum();
            if sy > 1e-300 && yy.is_finite() {
                let gamma = (yy / sy).clamp(1e-6, 1e6);
                for j in 0..n {
                    b[j * n + j] = gamma;
                }
            }
        }
        self.bfgs_updates += 1;
        let bs: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| b[i * n + j] * s[j]).sum())
            .collect();
        let sbs: f64 = s.iter().zip(&bs).map(|(a, c)| a * c).sum();
        let sy: f64 = s.iter().zip(y).map(|(a, c)| a * c).sum();
        if sbs <= 1e-300 || !sbs.is_finite() {
            return;
        }
        let theta = if sy >= 0.2 * sbs {
            1.0
        } else {
            0.8 * sbs / (sbs - sy)
        };
        let r: Vec<f64> = (0..n)
            .map(|i| theta * y[i] + (1.0 - theta) * bs[i])
            .collect();
        let sr: f64 = s.iter().zip(&r).map(|(a, c)| a * c).sum();
        if sr <= 1e-300 || !sr.is_finite() {
            return;
        }
        for i in 0..n {
            for j in 0..n {
                b[i * n + j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
            }
        }
    }
}
