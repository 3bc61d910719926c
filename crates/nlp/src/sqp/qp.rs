//! Construction of the QP subproblems and their solution by Clarabel.
//!
//! At an iterate `x` with (scaled) values `g`, gradient `c`, Jacobian `J` and convexified
//! Lagrangian Hessian `H`, the SQP subproblem (Nocedal & Wright 2006, eq. 18.11) is
//!
//! ```text
//!   minimize    1/2 d' (H + mu I) d + c' d
//!   subject to  g_l - g <= J d <= g_u - g        equalities: zero cone
//!               x_l - x <=  d  <= x_u - x        inequalities and bounds: nonnegative cone
//! ```
//!
//! and its *elastic* form (Gill, Murray & Saunders 2005, SNOPT, sect. 1.4; the l1 QP of
//! Fletcher's Sl1QP), always feasible, adds one slack `t_i >= 0` per row:
//! `g_l - g - t <= J d <= g_u - g + t` with cost `rho * sum t`. With the objective gradient set
//! to zero it becomes the *feasibility* QP used to steer the penalty and detect infeasibility.
//!
//! An equality row `J_i d = b_i` is elastic as `J_i d - b_i = p_i - q_i`, `p_i, q_i >= 0`, cost
//! `rho (p_i + q_i)`; eliminating `q_i = p_i - (J_i d - b_i)` leaves one inequality row holding
//! `J_i` once, `J_i d - p_i <= b_i`, the bound `p_i >= 0`, and the cost `2 rho p_i - rho J_i d`
//! (plus a constant). The same QP as the two rows `-t_i <= J_i d - b_i <= t_i`, which put the
//! Jacobian into the constraint matrix twice; Clarabel's copies of it and the factor fill
//! between the two rows were the largest part of a large solve's memory. Its multiplier is
//! `lambda_i = y_i - rho` (`y_i` of the row) and `q_i` is the row's slack.
//!
//! A variable whose bounds are equal (a fixed variable) gets one row `d_j = x_l - x` in the
//! zero cone instead of two opposite inequalities: two inequality rows with the same
//! right-hand side leave the interior-point method no strict interior in that coordinate, and
//! the slacks of both rows must go to zero together, which makes the KKT systems singular in
//! the limit (the usual advice is to remove fixed variables before an interior-point solve,
//! e.g. Andersen & Andersen 2000, "The MOSEK interior point optimizer", sect. 5 on presolve).
//! On the two-link hop of `motus-movement` (23 fixed variables of 547) the elastic QP ended
//! `Failed` with the two rows.
//!
//! The sparsity of `P` and `A` is built once per form; each solve only refills the values.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::data::is_finite_bound;

pub(crate) const CONSTANT: usize = usize::MAX;

#[derive(Clone, Copy, Debug)]
enum Row {
    Equality(usize),
    /// A fixed variable: `d_j = x_l - x_j` (zero cone).
    Fixed(usize),
    Upper(usize),
    Lower(usize),
    BoundUpper(usize),
    BoundLower(usize),
    Slack(usize),
    /// An elastic equality: `J_i d - p_i <= b_i` (see the module docs), `p_i` in column `n + i`.
    ElasticEquality(usize),
}

fn to_u32(v: &[usize]) -> Vec<u32> {
    v.iter()
        .map(|&i| u32::try_from(i).expect("structure indices below 2^32"))
        .collect()
}

/// Whether constraint bounds `[lo, hi]` make an equality row.
fn is_equality(lo: f64, hi: f64) -> bool {
    lo == hi && is_finite_bound(lo)
}

/// Whether bounds `[lo, hi]` fix a variable (see the module docs).
fn fixed(lo: f64, hi: f64) -> bool {
    lo == hi && is_finite_bound(lo)
}

/// A CSC matrix whose structure is fixed and whose values are refilled from a source array.
///
/// Kept compact, because the patterns of the QP forms and of the EQP systems hold every
/// Jacobian and Hessian entry once more (at 100k variables, 228 MB of the 733 MB peak with
/// `(usize, usize, f64)` maps and a dense constant part): the map is `(source, position)` as
/// `u32` with the sign (always +-1) in the top bit of the source, and the constants are a sparse
/// list.
pub(crate) struct Pattern {
    pub(crate) matrix: CscMatrix<f64>,
    /// Constant part of the values (e.g. the `+-1` of bound rows): `(position, value)`.
    constants: Vec<(u32, f64)>,
    /// `(source index | NEGATIVE, position)`: `nzval[position] += +-source[index]`.
    map: Vec<(u32, u32)>,
}

/// Sign bit of a [`Pattern`] map entry.
const NEGATIVE: u32 = 1 << 31;

impl Pattern {
    /// `entries`: `(row, col, source, sign)`; `source == CONSTANT` means the value `sign`,
    /// otherwise `sign` must be `+-1`.
    pub(crate) fn build(
        nrows: usize,
        ncols: usize,
        mut entries: Vec<(usize, usize, usize, f64)>,
    ) -> Self {
        entries.sort_by_key(|e| (e.1, e.0));
        let mut colptr = vec![0usize; ncols + 1];
        let mut rowval = Vec::new();
        let mut constants: Vec<(u32, f64)> = Vec::new();
        let mut map = Vec::with_capacity(entries.len());
        let mut last: Option<(usize, usize)> = None;
        for &(r, c, src, sign) in &entries {
            if last != Some((r, c)) {
                rowval.push(r);
                colptr[c + 1] += 1;
                last = Some((r, c));
            }
            let pos = u32::try_from(rowval.len() - 1).expect("pattern below 2^32 entries");
            if src == CONSTANT {
                match constants.last_mut() {
                    Some((p, v)) if *p == pos => *v += sign,
                    _ => constants.push((pos, sign)),
                }
            } else {
                assert!(src < NEGATIVE as usize && sign.abs() == 1.0);
                let flag = if sign < 0.0 { NEGATIVE } else { 0 };
                map.push((src as u32 | flag, pos));
            }
        }
        drop(entries);
        rowval.shrink_to_fit();
        constants.shrink_to_fit();
        map.shrink_to_fit();
        for c in 0..ncols {
            colptr[c + 1] += colptr[c];
        }
        let nz = rowval.len();
        let matrix = CscMatrix::new(nrows, ncols, colptr, rowval, vec![0.0; nz]);
        Pattern {
            matrix,
            constants,
            map,
        }
    }

    pub(crate) fn fill(&mut self, source: &[f64]) {
        let nz = &mut self.matrix.nzval;
        nz.fill(0.0);
        for &(pos, v) in &self.constants {
            nz[pos as usize] += v;
        }
        for &(src, pos) in &self.map {
            let v = source[(src & !NEGATIVE) as usize];
            if src & NEGATIVE != 0 {
                nz[pos as usize] -= v;
            } else {
                nz[pos as usize] += v;
            }
        }
    }

    pub(crate) fn position(&self, row: usize, col: usize) -> usize {
        let m = &self.matrix;
        (m.colptr[col]..m.colptr[col + 1])
            .find(|&p| m.rowval[p] == row)
            .expect("entry in pattern")
    }
}

/// One form (normal or elastic) of the QP: row layout, cones and matrix patterns.
struct Form {
    num_qp_vars: usize,
    rows: Vec<Row>,
    cones: Vec<SupportedConeT<f64>>,
    a: Pattern,
    p: Pattern,
    p_diag: Vec<usize>,
}

/// Everything a QP solve needs at the current iterate (all scaled).
pub struct QpInput<'a> {
    pub x: &'a [f64],
    /// Constraint values the linearization is taken around (`g(x)`, or the shifted values of a
    /// second-order correction).
    pub g: &'a [f64],
    pub grad: &'a [f64],
    pub jac: &'a [f64],
    /// Hessian values in the builder's Hessian structure (already positive semidefinite).
    pub hess: &'a [f64],
    /// Proximal term `mu` added to the diagonal.
    pub prox: f64,
    /// Interior-point tolerance for Clarabel (gap and feasibility).
    pub tolerance: f64,
    pub time_limit: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    Solved,
    Infeasible,
    Unbounded,
    Failed,
}

/// The solution of one QP, multipliers in the NLP sign convention (`grad + J' lambda + z = 0`).
#[derive(Debug, Clone)]
pub struct QpOutput {
    pub status: QpStatus,
    pub d: Vec<f64>,
    pub lambda: Vec<f64>,
    pub z: Vec<f64>,
    /// Elastic slacks (empty for the normal form).
    pub t: Vec<f64>,
    pub iterations: u32,
}

/// Builds and solves the QP subproblems of one NLP.
pub struct QpBuilder {
    n: usize,
    m: usize,
    /// The forms are built on first use: a large problem's first QP is elastic, and the
    /// normal form's patterns would only add to the memory peak of that solve.
    normal: Option<Form>,
    elastic: Option<Form>,
    x_lower: Vec<f64>,
    x_upper: Vec<f64>,
    g_lower: Vec<f64>,
    g_upper: Vec<f64>,
    /// The structures as `u32` (the caller's `usize` copies are alive too).
    jac_rows: Vec<u32>,
    jac_cols: Vec<u32>,
    hess_rows: Vec<u32>,
    hess_cols: Vec<u32>,
    pub solves: usize,
    pub interior_point_iterations: usize,
}

impl QpBuilder {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        x_lower: &[f64],
        x_upper: &[f64],
        g_lower: &[f64],
        g_upper: &[f64],
        jac_rows: &[usize],
        jac_cols: &[usize],
        hess_rows: &[usize],
        hess_cols: &[usize],
    ) -> Self {
        QpBuilder {
            n: x_lower.len(),
            m: g_lower.len(),
            normal: None,
            elastic: None,
            x_lower: x_lower.to_vec(),
            x_upper: x_upper.to_vec(),
            g_lower: g_lower.to_vec(),
            g_upper: g_upper.to_vec(),
            jac_rows: to_u32(jac_rows),
            jac_cols: to_u32(jac_cols),
            hess_rows: to_u32(hess_rows),
            hess_cols: to_u32(hess_cols),
            solves: 0,
            interior_point_iterations: 0,
        }
    }

    fn build_form(&self, elastic: bool) -> Form {
        let (n, m) = (self.n, self.m);
        let mut rows = Vec::new();
        if !elastic {
            for i in 0..m {
                if self.g_lower[i] == self.g_upper[i] && is_finite_bound(self.g_lower[i]) {
                    rows.push(Row::Equality(i));
                }
            }
        }
        for j in 0..n {
            if fixed(self.x_lower[j], self.x_upper[j]) {
                rows.push(Row::Fixed(j));
            }
        }
        let n_eq = rows.len();
        for i in 0..m {
            let eq = self.g_lower[i] == self.g_upper[i];
            if eq && !elastic {
                continue;
            }
            if elastic && is_equality(self.g_lower[i], self.g_upper[i]) {
                rows.push(Row::ElasticEquality(i));
                continue;
            }
            if is_finite_bound(self.g_upper[i]) {
                rows.push(Row::Upper(i));
            }
            if is_finite_bound(self.g_lower[i]) {
                rows.push(Row::Lower(i));
            }
        }
        for j in 0..n {
            if fixed(self.x_lower[j], self.x_upper[j]) {
                continue;
            }
            if is_finite_bound(self.x_upper[j]) {
                rows.push(Row::BoundUpper(j));
            }
            if is_finite_bound(self.x_lower[j]) {
                rows.push(Row::BoundLower(j));
            }
        }
        if elastic {
            // `t_i >= 0` (`p_i >= 0` of an equality row).
            for i in 0..m {
                rows.push(Row::Slack(i));
            }
        }
        // Which A rows each constraint row i maps to, with sign.
        let mut row_of: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
        let mut entries = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            match *row {
                Row::Equality(i) | Row::Upper(i) => {
                    row_of[i].push((r, 1.0));
                    if elastic {
                        entries.push((r, n + i, CONSTANT, -1.0));
                    }
                }
                Row::Lower(i) => {
                    row_of[i].push((r, -1.0));
                    if elastic {
                        entries.push((r, n + i, CONSTANT, -1.0));
                    }
                }
                Row::ElasticEquality(i) => {
                    row_of[i].push((r, 1.0));
                    entries.push((r, n + i, CONSTANT, -1.0));
                }
                Row::BoundUpper(j) | Row::Fixed(j) => entries.push((r, j, CONSTANT, 1.0)),
                Row::BoundLower(j) => entries.push((r, j, CONSTANT, -1.0)),
                Row::Slack(i) => entries.push((r, n + i, CONSTANT, -1.0)),
            }
        }
        for k in 0..self.jac_rows.len() {
            for &(r, sign) in &row_of[self.jac_rows[k] as usize] {
                entries.push((r, self.jac_cols[k] as usize, k, sign));
            }
        }
        let num_qp_vars = if elastic { n + m } else { n };
        let a = Pattern::build(rows.len(), num_qp_vars, entries);
        let mut p_entries: Vec<(usize, usize, usize, f64)> = (0..self.hess_rows.len())
            .map(|k| {
                let (r, c) = (self.hess_rows[k] as usize, self.hess_cols[k] as usize);
                (c, r, k, 1.0)
            })
            .collect();
        for j in 0..n {
            p_entries.push((j, j, CONSTANT, 0.0));
        }
        let p = Pattern::build(num_qp_vars, num_qp_vars, p_entries);
        let p_diag = (0..n).map(|j| p.position(j, j)).collect();
        let mut cones = Vec::new();
        if n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_eq));
        }
        if rows.len() > n_eq {
            cones.push(SupportedConeT::NonnegativeConeT(rows.len() - n_eq));
        }
        Form {
            num_qp_vars,
            rows,
            cones,
            a,
            p,
            p_diag,
        }
    }

    /// Solves the normal QP (`rho == None`), the elastic QP with penalty `rho`, or, with
    /// `feasibility`, the elastic QP without the objective gradient.
    pub fn solve(&mut self, input: &QpInput, rho: Option<f64>, feasibility: bool) -> QpOutput {
        let (n, m) = (self.n, self.m);
        if rho.is_some() && self.elastic.is_none() {
            self.elastic = Some(self.build_form(true));
        }
        if rho.is_none() && self.normal.is_none() {
            self.normal = Some(self.build_form(false));
        }
        let (gl, gu, xl, xu) = (&self.g_lower, &self.g_upper, &self.x_lower, &self.x_upper);
        let form = if rho.is_some() {
            self.elastic.as_mut().unwrap()
        } else {
            self.normal.as_mut().unwrap()
        };
        form.a.fill(input.jac);
        form.p.fill(input.hess);
        for &pos in &form.p_diag {
            form.p.matrix.nzval[pos] += input.prox;
        }
        let mut q = vec![0.0; form.num_qp_vars];
        if !feasibility {
            q[..n].copy_from_slice(input.grad);
        }
        if let Some(rho) = rho {
            q[n..].fill(rho);
            // Elastic equalities: `2 rho p_i - rho J_i d` (see the module docs).
            for i in 0..m {
                if is_equality(gl[i], gu[i]) {
                    q[n + i] = 2.0 * rho;
                }
            }
            for (k, &v) in input.jac.iter().enumerate() {
                let i = self.jac_rows[k] as usize;
                if is_equality(gl[i], gu[i]) {
                    q[self.jac_cols[k] as usize] -= rho * v;
                }
            }
        }
        let b: Vec<f64> = form
            .rows
            .iter()
            .map(|row| match *row {
                Row::Equality(i) | Row::ElasticEquality(i) => gl[i] - input.g[i],
                Row::Upper(i) => gu[i] - input.g[i],
                Row::Lower(i) => input.g[i] - gl[i],
                Row::BoundUpper(j) => xu[j] - input.x[j],
                Row::Fixed(j) => xl[j] - input.x[j],
                Row::BoundLower(j) => input.x[j] - xl[j],
                Row::Slack(_) => 0.0,
            })
            .collect();
        let tol = input.tolerance;
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .max_iter(200)
            .time_limit(input.time_limit.max(1e-3))
            .presolve_enable(false)
            // Iterative refinement of each KKT solve costs about as much as the factorization;
            // on large QPs it is skipped while the QP tolerance is loose (far from the
            // solution): cart-pole 10k 2.5 s -> 1.7 s CPU. Small QPs keep it: without it the
            // HS set needed 481 instead of 461 iterations.
            .iterative_refinement_enable(tol < 1e-7 || form.num_qp_vars < 1000)
            .iterative_refinement_max_iter(3)
            .build()
            .expect("valid Clarabel settings");
        self.solves += 1;
        let failed = |status| QpOutput {
            status,
            d: vec![0.0; n],
            lambda: vec![0.0; m],
            z: vec![0.0; n],
            t: vec![],
            iterations: 0,
        };
        let mut solver = match DefaultSolver::new(
            &form.p.matrix,
            &q,
            &form.a.matrix,
            &b,
            &form.cones,
            settings,
        ) {
            Ok(s) => s,
            Err(_) => return failed(QpStatus::Failed),
        };
        solver.solve();
        let sol = &solver.solution;
        self.interior_point_iterations += sol.iterations as usize;
        let status = match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => QpStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Infeasible
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                QpStatus::Unbounded
            }
            _ => QpStatus::Failed,
        };
        if status != QpStatus::Solved {
            let mut out = failed(status);
            out.iterations = sol.iterations;
            return out;
        }
        let mut lambda = vec![0.0; m];
        let mut z = vec![0.0; n];
        for (r, row) in form.rows.iter().enumerate() {
            let y = sol.z[r];
            match *row {
                Row::Equality(i) | Row::Upper(i) => lambda[i] += y,
                Row::ElasticEquality(i) => lambda[i] += y - rho.unwrap_or(0.0),
                Row::Lower(i) => lambda[i] -= y,
                Row::BoundUpper(j) | Row::Fixed(j) => z[j] += y,
                Row::BoundLower(j) => z[j] -= y,
                Row::Slack(_) => {}
            }
        }
        let d = sol.x[..n].to_vec();
        let t = if rho.is_some() {
            let mut t: Vec<f64> = sol.x[n..].iter().map(|v| v.max(0.0)).collect();
            // An elastic equality's violation is `p_i + q_i`, `q_i` the slack of its row.
            for (r, row) in form.rows.iter().enumerate() {
                if let Row::ElasticEquality(i) = *row {
                    t[i] += sol.s[r].max(0.0);
                }
            }
            t
        } else {
            vec![]
        };
        QpOutput {
            status,
            d,
            lambda,
            z,
            t,
            iterations: sol.iterations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min 1/2 |d|^2 + d_0 - 2 d_2` s.t. `d_0 + d_1 + d_2 = 1`, variable 2 fixed at 0.5 from
    /// `x_2 = 0.3` (so `d_2 = 0.2`), variable 1 in `[-1, 9]` (around `x = (0, 1, 0.3)`):
    /// `d_0 + d_1 = 0.8` with `d_0 + 1 + lambda = 0 = d_1 + lambda` gives `d = (-0.1, 0.9,
    /// 0.2)`, `lambda = -0.9`, and the fixed variable's multiplier from stationarity
    /// `d_2 - 2 + lambda + z_2 = 0`, `z_2 = 2.7`. Both
    /// forms must keep the fixed variable exactly in place (one zero-cone row; with two
    /// opposite inequalities an interior-point solve leaves it off by its tolerance) and give
    /// the multipliers of the KKT conditions.
    #[test]
    fn fixed_variables_stay_exactly_in_place_with_their_multipliers() {
        let x = [0.0, 1.0, 0.3];
        let (xl, xu) = ([-INF, 0.0, 0.5], [INF, 10.0, 0.5]);
        let mut b = QpBuilder::new(
            &xl,
            &xu,
            &[1.0],
            &[1.0],
            &[0, 0, 0],
            &[0, 1, 2],
            &[0, 1, 2],
            &[0, 1, 2],
        );
        let input = QpInput {
            x: &x,
            g: &[0.0],
            grad: &[1.0, 0.0, -2.0],
            jac: &[1.0, 1.0, 1.0],
            hess: &[1.0, 1.0, 1.0],
            prox: 0.0,
            tolerance: 1e-9,
            time_limit: 10.0,
        };
        for rho in [None, Some(100.0)] {
            let out = b.solve(&input, rho, false);
            assert_eq!(out.status, QpStatus::Solved, "{rho:?}");
            assert!(
                (x[2] + out.d[2] - 0.5).abs() <= 1e-15,
                "fixed variable off its value: {:?}",
                out.d
            );
            assert!(
                (out.d[0] + 0.1).abs() < 1e-6 && (out.d[1] - 0.9).abs() < 1e-6,
                "{:?}",
                out.d
            );
            assert!((out.lambda[0] + 0.9).abs() < 1e-6, "{:?}", out.lambda);
            assert!((out.z[2] - 2.7).abs() < 1e-6, "{:?}", out.z);
            assert!(
                out.z[0].abs() < 1e-6 && out.z[1].abs() < 1e-6,
                "{:?}",
                out.z
            );
        }
    }

    const INF: f64 = f64::INFINITY;
}
