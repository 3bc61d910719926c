//! Derivatives by forward-mode automatic differentiation (num-dual) of functions written once,
//! generic over the scalar type.
//!
//! A problem is described as a sum of small *elements*: each reads a few variables and adds to the
//! objective and to a few constraint rows. Jacobian and Hessian are then assembled element by
//! element, so a collocation problem with 100 000 variables never does dense `n x n` work, and a
//! small dense problem is simply one element that reads every variable.

use num_dual::DualNum;

/// A nonlinear program written as a sum of small elements, generic over the scalar.
///
/// The constraint `g_i(x)` is the sum of the contributions of every element that lists row `i`;
/// the objective is the sum of all elements' objective contributions.
pub trait Elements {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;
    /// Number of constraint rows `m`.
    fn num_constraints(&self) -> usize;
    /// Writes the variable bounds (length `n` each).
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Writes the constraint bounds (length `m` each).
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Number of elements.
    fn num_elements(&self) -> usize;
    /// The global indices of the variables element `e` reads, in the order `eval_element` gets
    /// them. Fixed for the problem.
    fn element_variables(&self, e: usize) -> Vec<usize>;
    /// The global constraint rows element `e` adds to, in the order of `eval_element`'s
    /// `constraints` slice. Fixed for the problem; may be empty.
    fn element_constraints(&self, e: usize) -> Vec<usize>;
    /// Evaluates element `e` at its local variables `x`: adds to `constraints` (zeroed by the
    /// caller) and returns its contribution to the objective.
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        x: &[D],
        constraints: &mut [D],
    ) -> D;
}

use crate::problem::Problem;
use num_dual::{Dual2SVec64, DualSVec64, HyperDualSVec64};
use std::collections::HashMap;

/// Block width of the forward-mode derivative passes: an element with more variables than this
/// is differentiated in blocks of `BLOCK` directions (Jacobian) or `BLOCK x BLOCK` direction
/// pairs (Hessian), so the dual numbers stay small fixed-size values on the stack.
const BLOCK: usize = 8;

/// An [`Elements`] problem as a [`Problem`]: derivatives by forward-mode automatic
/// differentiation (num-dual), assembled element by element.
///
/// * gradient and Jacobian: one pass per block of at most 8 local variables with
///   `DualSVec64<4>` / `DualSVec64<8>`;
/// * Hessian of the Lagrangian: the element's Lagrangian `sigma f_e + sum_r lambda_r c_{e,r}` is
///   evaluated with `Dual2SVec64<4|8>` (one pass gives the whole local Hessian) or, for wider
///   elements, split into blocks of even widths `w <= 8`: one `Dual2SVec64<w>` pass per
///   diagonal block and one `HyperDualSVec64<wi, wj>` pass per pair of distinct blocks.
///
/// The global sparsity is the union of the elements' dense local blocks; every element's local
/// entries are mapped once (at construction) to positions in the value arrays, so an evaluation
/// only scatters local values and never touches an `n x n` array.
pub struct AutoDiff<E: Elements> {
    elements: E,
    n: usize,
    m: usize,
    var_ptr: Vec<usize>,
    vars: Vec<usize>,
    con_ptr: Vec<usize>,
    cons: Vec<usize>,
    jac_structure: Vec<(usize, usize)>,
    /// Per element (offset `jac_ptr[e]`), the value index of local entry `(r, v)` at `r * k + v`.
    jac_ptr: Vec<usize>,
    jac_pos: Vec<usize>,
    hess_structure: Vec<(usize, usize)>,
    /// Per element (offset `hess_ptr[e]`), the value index of local pair `a >= b` at
    /// `a (a + 1) / 2 + b`.
    hess_ptr: Vec<usize>,
    hess_pos: Vec<usize>,
    max_vars: usize,
    max_cons: usize,
    /// Offsets of each element's dense `k x k` block in the Hessian cache.
    block_ptr: Vec<usize>,
    hessian_cache: std::sync::Mutex<Option<HessianCache>>,
}

/// Local Lagrangian Hessians of every element at one `(x, sigma, lambda)`.
struct HessianCache {
    x: Vec<f64>,
    sigma: f64,
    lambda: Vec<f64>,
    blocks: Vec<f64>,
    computed: Vec<bool>,
}

impl<E: Elements> AutoDiff<E> {
    /// Wraps `elements`, reading and caching every element's variable and row lists.
    ///
    /// # Panics
    /// If an element lists a variable `>= n` or a row `>= m`: the element description is a
    /// programming error, not input data.
    pub fn new(elements: E) -> Self {
        let n = elements.num_variables();
        let m = elements.num_constraints();
        let ne = elements.num_elements();
        let mut var_ptr = vec![0];
        let mut vars = Vec::new();
        let mut con_ptr = vec![0];
        let mut cons = Vec::new();
        let mut jac_map: HashMap<(usize, usize), usize> = HashMap::new();
        let mut hess_map: HashMap<(usize, usize), usize> = HashMap::new();
        let mut jac_structure = Vec::new();
        let mut hess_structure = Vec::new();
        let mut jac_ptr = vec![0];
        let mut jac_pos = Vec::new();
        let mut hess_ptr = vec![0];
        let mut hess_pos = Vec::new();
        let (mut max_vars, mut max_cons) = (0, 0);
        for e in 0..ne {
            let ev = elements.element_variables(e);
            let ec = elements.element_constraints(e);
            for &v in &ev {
                assert!(v < n, "element {e} reads variable {v}, but n = {n}");
            }
            for &c in &ec {
                assert!(c < m, "element {e} adds to row {c}, but m = {m}");
            }
            for &r in &ec {
                for &v in &ev {
                    let next = jac_structure.len();
                    let idx = *jac_map.entry((r, v)).or_insert(next);
                    if idx == next {
                        jac_structure.push((r, v));
                    }
                    jac_pos.push(idx);
                }
            }
            for a in 0..ev.len() {
                for b in 0..=a {
                    let key = (ev[a].max(ev[b]), ev[a].min(ev[b]));
                    let next = hess_structure.len();
                    let idx = *hess_map.entry(key).or_insert(next);
                    if idx == next {
                        hess_structure.push(key);
                    }
                    hess_pos.push(idx);
                }
            }
            max_vars = max_vars.max(ev.len());
            max_cons = max_cons.max(ec.len());
            vars.extend_from_slice(&ev);
            cons.extend_from_slice(&ec);
            var_ptr.push(vars.len());
            con_ptr.push(cons.len());
            jac_ptr.push(jac_pos.len());
            hess_ptr.push(hess_pos.len());
        }
        let mut block_ptr = vec![0];
        for e in 0..ne {
            let k = var_ptr[e + 1] - var_ptr[e];
            block_ptr.push(block_ptr[e] + k * k);
        }
        AutoDiff {
            block_ptr,
            hessian_cache: std::sync::Mutex::new(None),
            elements,
            n,
            m,
            var_ptr,
            vars,
            con_ptr,
            cons,
            jac_structure,
            jac_ptr,
            jac_pos,
            hess_structure,
            hess_ptr,
            hess_pos,
            max_vars,
            max_cons,
        }
    }

    /// The wrapped element description.
    pub fn elements(&self) -> &E {
        &self.elements
    }

    fn element_vars(&self, e: usize) -> &[usize] {
        &self.vars[self.var_ptr[e]..self.var_ptr[e + 1]]
    }

    fn element_cons(&self, e: usize) -> &[usize] {
        &self.cons[self.con_ptr[e]..self.con_ptr[e + 1]]
    }

    /// Objective and constraints in one pass over the elements.
    fn eval_f64(&self, x: &[f64], constraints: Option<&mut [f64]>) -> f64 {
        let mut xl = vec![0.0; self.max_vars];
        let mut cl = vec![0.0; self.max_cons];
        let mut f = 0.0;
        let mut out = constraints;
        if let Some(c) = out.as_deref_mut() {
            c.fill(0.0);
        }
        for e in 0..self.elements.num_elements() {
            let ev = self.element_vars(e);
            let ec = self.element_cons(e);
            for (l, &v) in ev.iter().enumerate() {
                xl[l] = x[v];
            }
            cl[..ec.len()].fill(0.0);
            f += self
                .elements
                .eval_element(e, &xl[..ev.len()], &mut cl[..ec.len()]);
            if let Some(c) = out.as_deref_mut() {
                for (r, &row) in ec.iter().enumerate() {
                    c[row] += cl[r];
                }
            }
        }
        f
    }

    /// Gradient and/or Jacobian values in one forward pass per block of local variables.
    fn eval_first(&self, x: &[f64], mut gradient: Option<&mut [f64]>, mut jac: Option<&mut [f64]>) {
        if let Some(g) = gradient.as_deref_mut() {
            g.fill(0.0);
        }
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        let mut x4 = vec![DualSVec64::<4>::from_re(0.0); self.max_vars];
        let mut c4 = vec![DualSVec64::<4>::from_re(0.0); self.max_cons];
        let mut x8 = vec![DualSVec64::<8>::from_re(0.0); self.max_vars];
        let mut c8 = vec![DualSVec64::<8>::from_re(0.0); self.max_cons];
        for e in 0..self.elements.num_elements() {
            let ev = self.element_vars(e);
            let ec = self.element_cons(e);
            let (k, nc) = (ev.len(), ec.len());
            let jp = &self.jac_pos[self.jac_ptr[e]..self.jac_ptr[e + 1]];
            if k <= 4 {
                for (l, &v) in ev.iter().enumerate() {
                    x4[l] = DualSVec64::<4>::from_re(x[v]).derivative(l);
                }
                c4[..nc].fill(DualSVec64::<4>::from_re(0.0));
                let f = self.elements.eval_element(e, &x4[..k], &mut c4[..nc]);
                if let (Some(g), Some(d)) = (gradient.as_deref_mut(), f.eps.0) {
                    for l in 0..k {
                        g[ev[l]] += d[l];
                    }
                }
                if let Some(j) = jac.as_deref_mut() {
                    for r in 0..nc {
                        if let Some(d) = c4[r].eps.0 {
                            for l in 0..k {
                                j[jp[r * k + l]] += d[l];
                            }
                        }
                    }
                }
            } else {
                for b0 in (0..k).step_by(BLOCK) {
                    let b1 = (b0 + BLOCK).min(k);
                    for (l, &v) in ev.iter().enumerate() {
                        let d = DualSVec64::<8>::from_re(x[v]);
                        x8[l] = if (b0..b1).contains(&l) {
                            d.derivative(l - b0)
                        } else {
                            d
                        };
                    }
                    c8[..nc].fill(DualSVec64::<8>::from_re(0.0));
                    let f = self.elements.eval_element(e, &x8[..k], &mut c8[..nc]);
                    if let (Some(g), Some(d)) = (gradient.as_deref_mut(), f.eps.0) {
                        for l in b0..b1 {
                            g[ev[l]] += d[l - b0];
                        }
                    }
                    if let Some(j) = jac.as_deref_mut() {
                        for r in 0..nc {
                            if let Some(d) = c8[r].eps.0 {
                                for l in b0..b1 {
                                    j[jp[r * k + l]] += d[l - b0];
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// Calls `visit(e, local_hessian)` with each element's dense local Lagrangian Hessian
    /// (`k x k`, row-major, symmetric).
    /// Like [`Self::compute_element_hessians`], but reuses the local Hessians of the last call
    /// at the same `(x, sigma, lambda)`: the solver asks for the exact and the convexified
    /// Hessian at the same point, and the AD pass is the expensive part of both.
    fn element_hessians(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        mut visit: impl FnMut(usize, &[f64]),
    ) {
        let mut cache = self.hessian_cache.lock().unwrap_or_else(|e| e.into_inner());
        let hit = cache
            .as_ref()
            .is_some_and(|c| c.sigma == sigma && c.x == x && c.lambda == lambda);
        if !hit {
            let mut blocks = Vec::with_capacity(self.block_ptr[self.block_ptr.len() - 1]);
            let mut computed = vec![false; self.elements.num_elements()];
            blocks.resize(self.block_ptr[self.block_ptr.len() - 1], 0.0);
            self.compute_element_hessians(x, sigma, lambda, |e, h| {
                blocks[self.block_ptr[e]..self.block_ptr[e + 1]].copy_from_slice(h);
                computed[e] = true;
            });
            *cache = Some(HessianCache {
                x: x.to_vec(),
                sigma,
                lambda: lambda.to_vec(),
                blocks,
                computed,
            });
        }
        let c = cache.as_ref().expect("filled above");
        for e in 0..self.elements.num_elements() {
            if c.computed[e] {
                visit(e, &c.blocks[self.block_ptr[e]..self.block_ptr[e + 1]]);
            }
        }
    }

    fn compute_element_hessians(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        mut visit: impl FnMut(usize, &[f64]),
    ) {
        let mut h = vec![0.0; self.max_vars * self.max_vars];
        let mut x4 = vec![Dual2SVec64::<4>::from_re(0.0); self.max_vars];
        let mut c4 = vec![Dual2SVec64::<4>::from_re(0.0); self.max_cons];
        let mut x8 = vec![Dual2SVec64::<8>::from_re(0.0); self.max_vars];
        let mut c8 = vec![Dual2SVec64::<8>::from_re(0.0); self.max_cons];
        for e in 0..self.elements.num_elements() {
            let ev = self.element_vars(e);
            let ec = self.element_cons(e);
            let (k, nc) = (ev.len(), ec.len());
            if k == 0 || (sigma == 0.0 && ec.iter().all(|&r| lambda[r] == 0.0)) {
                continue;
            }
            let h = &mut h[..k * k];
            h.fill(0.0);
            if k <= 4 {
                for (l, &v) in ev.iter().enumerate() {
                    x4[l] = Dual2SVec64::<4>::from_re(x[v]).derivative(l);
                }
                c4[..nc].fill(Dual2SVec64::<4>::from_re(0.0));
                let mut lag = self.elements.eval_element(e, &x4[..k], &mut c4[..nc]) * sigma;
                for r in 0..nc {
                    lag += c4[r] * lambda[ec[r]];
                }
                if let Some(m) = lag.v2.0 {
                    for a in 0..k {
                        for b in 0..k {
                            h[a * k + b] = m[(a, b)];
                        }
                    }
                }
            } else if k <= 8 {
                for (l, &v) in ev.iter().enumerate() {
                    x8[l] = Dual2SVec64::<8>::from_re(x[v]).derivative(l);
                }
                c8[..nc].fill(Dual2SVec64::<8>::from_re(0.0));
                let mut lag = self.elements.eval_element(e, &x8[..k], &mut c8[..nc]) * sigma;
                for r in 0..nc {
                    lag += c8[r] * lambda[ec[r]];
                }
                if let Some(m) = lag.v2.0 {
                    for a in 0..k {
                        for b in 0..k {
                            h[a * k + b] = m[(a, b)];
                        }
                    }
                }
            } else {
                self.wide_element_hessian(e, x, sigma, lambda, h);
            }
            visit(e, h);
        }
    }

    /// Local Lagrangian Hessian of an element wider than [`BLOCK`]: its `k` variables are split
    /// into `ceil(k / BLOCK)` blocks of widths as even as possible (12 = 6 + 6, 15 = 8 + 7,
    /// 21 = 7 + 7 + 7). Each diagonal block comes from one `Dual2SVec64<w>` pass (first and
    /// second derivatives in its `w` directions); each pair of distinct blocks from one
    /// `HyperDualSVec64<wi, wj>` pass (its `eps1eps2` part is the mixed block). The passes are
    /// sized to the blocks, so k = 12 costs two `Dual2<6>` and one `HyperDual<6, 6>` passes
    /// instead of three `HyperDual<8, 8>` ones.
    fn wide_element_hessian(&self, e: usize, x: &[f64], sigma: f64, lambda: &[f64], h: &mut [f64]) {
        let k = self.var_ptr[e + 1] - self.var_ptr[e];
        let nb = k.div_ceil(BLOCK);
        let (base, rem) = (k / nb, k % nb);
        // Block `i` starts at `i * base + min(i, rem)`; the first `rem` blocks are one wider.
        let start = |i: usize| i * base + i.min(rem);
        for i in 0..nb {
            let (i0, wi) = (start(i), start(i + 1) - start(i));
            self.diagonal_block(e, x, sigma, lambda, i0, wi, h);
            for j in i + 1..nb {
                let (j0, wj) = (start(j), start(j + 1) - start(j));
                self.off_diagonal_block(e, x, sigma, lambda, (i0, wi), (j0, wj), h);
            }
        }
    }

    /// Dispatches a diagonal block of width `w` to the `Dual2SVec64` of that width. Blocks of
    /// wide elements are 4..=8 wide (`k >= 9` split into `ceil(k / 8)` even blocks); any other
    /// width (not produced by the split) uses width 8 with only the first `w` directions seeded.
    #[allow(clippy::too_many_arguments)]
    fn diagonal_block(
        &self,
        e: usize,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        i0: usize,
        w: usize,
        h: &mut [f64],
    ) {
        match w {
            4 => self.diagonal_block_n::<4>(e, x, sigma, lambda, i0, w, h),
            5 => self.diagonal_block_n::<5>(e, x, sigma, lambda, i0, w, h),
            6 => self.diagonal_block_n::<6>(e, x, sigma, lambda, i0, w, h),
            7 => self.diagonal_block_n::<7>(e, x, sigma, lambda, i0, w, h),
            _ => self.diagonal_block_n::<BLOCK>(e, x, sigma, lambda, i0, w, h),
        }
    }

    /// Dispatches the mixed block of two blocks of widths `wi >= wj` (even split: equal or one
    /// apart) to the `HyperDualSVec64` of those widths; other pairs use `<8, 8>`.
    #[allow(clippy::too_many_arguments)]
    fn off_diagonal_block(
        &self,
        e: usize,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        bi: (usize, usize),
        bj: (usize, usize),
        h: &mut [f64],
    ) {
        match (bi.1, bj.1) {
            (4, 4) => self.off_diagonal_block_nm::<4, 4>(e, x, sigma, lambda, bi, bj, h),
            (5, 4) => self.off_diagonal_block_nm::<5, 4>(e, x, sigma, lambda, bi, bj, h),
            (5, 5) => self.off_diagonal_block_nm::<5, 5>(e, x, sigma, lambda, bi, bj, h),
            (6, 5) => self.off_diagonal_block_nm::<6, 5>(e, x, sigma, lambda, bi, bj, h),
            (6, 6) => self.off_diagonal_block_nm::<6, 6>(e, x, sigma, lambda, bi, bj, h),
            (7, 6) => self.off_diagonal_block_nm::<7, 6>(e, x, sigma, lambda, bi, bj, h),
            (7, 7) => self.off_diagonal_block_nm::<7, 7>(e, x, sigma, lambda, bi, bj, h),
            (8, 7) => self.off_diagonal_block_nm::<8, 7>(e, x, sigma, lambda, bi, bj, h),
            _ => self.off_diagonal_block_nm::<BLOCK, BLOCK>(e, x, sigma, lambda, bi, bj, h),
        }
    }

    /// One `Dual2SVec64<N>` pass seeding local variables `i0..i0 + w` (`w <= N`): writes the
    /// `w x w` diagonal block `h[i0.., i0..]` of the element's Lagrangian Hessian.
    #[allow(clippy::too_many_arguments)]
    fn diagonal_block_n<const N: usize>(
        &self,
        e: usize,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        i0: usize,
        w: usize,
        h: &mut [f64],
    ) {
        debug_assert!(w <= N);
        let ev = self.element_vars(e);
        let ec = self.element_cons(e);
        let k = ev.len();
        let xd: Vec<Dual2SVec64<N>> = ev
            .iter()
            .enumerate()
            .map(|(l, &v)| {
                let d = Dual2SVec64::<N>::from_re(x[v]);
                if (i0..i0 + w).contains(&l) {
                    d.derivative(l - i0)
                } else {
                    d
                }
            })
            .collect();
        let mut cd = vec![Dual2SVec64::<N>::from_re(0.0); ec.len()];
        let mut lag = self.elements.eval_element(e, &xd, &mut cd) * sigma;
        for (c, &r) in cd.iter().zip(ec) {
            lag += *c * lambda[r];
        }
        if let Some(m) = lag.v2.0 {
            for a in 0..w {
                for b in 0..w {
                    h[(i0 + a) * k + i0 + b] = m[(a, b)];
                }
            }
        }
    }

    /// One `HyperDualSVec64<N, M>` pass seeding `eps1` on block `bi = (start, width)` and
    /// `eps2` on block `bj` (disjoint, widths `<= N, M`): writes the mixed block and its
    /// transpose.
    #[allow(clippy::too_many_arguments)]
    fn off_diagonal_block_nm<const N: usize, const M: usize>(
        &self,
        e: usize,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        (i0, wi): (usize, usize),
        (j0, wj): (usize, usize),
        h: &mut [f64],
    ) {
        debug_assert!(wi <= N && wj <= M);
        let ev = self.element_vars(e);
        let ec = self.element_cons(e);
        let k = ev.len();
        let xd: Vec<HyperDualSVec64<N, M>> = ev
            .iter()
            .enumerate()
            .map(|(l, &v)| {
                let mut d = HyperDualSVec64::<N, M>::from_re(x[v]);
                if (i0..i0 + wi).contains(&l) {
                    d = d.derivative1(l - i0);
                }
                if (j0..j0 + wj).contains(&l) {
                    d = d.derivative2(l - j0);
                }
                d
            })
            .collect();
        let mut cd = vec![HyperDualSVec64::<N, M>::from_re(0.0); ec.len()];
        let mut lag = self.elements.eval_element(e, &xd, &mut cd) * sigma;
        for (c, &r) in cd.iter().zip(ec) {
            lag += *c * lambda[r];
        }
        if let Some(m) = lag.eps1eps2.0 {
            for a in 0..wi {
                for b in 0..wj {
                    h[(i0 + a) * k + j0 + b] = m[(a, b)];
                    h[(j0 + b) * k + i0 + a] = m[(a, b)];
                }
            }
        }
    }

    fn scatter_hessian(&self, e: usize, k: usize, h: &[f64], values: &mut [f64]) {
        let hp = &self.hess_pos[self.hess_ptr[e]..self.hess_ptr[e + 1]];
        for a in 0..k {
            for b in 0..=a {
                values[hp[a * (a + 1) / 2 + b]] += h[a * k + b];
            }
        }
    }
}

impl<E: Elements> Problem for AutoDiff<E> {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        self.m
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.elements.variable_bounds(lower, upper)
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.elements.constraint_bounds(lower, upper)
    }
    fn objective(&self, x: &[f64]) -> f64 {
        self.eval_f64(x, None)
    }
    fn gradient(&self, x: &[f64], gradient: &mut [f64]) {
        self.eval_first(x, Some(gradient), None)
    }
    fn constraints(&self, x: &[f64], values: &mut [f64]) {
        self.eval_f64(x, Some(values));
    }
    fn objective_and_constraints(&self, x: &[f64], values: &mut [f64]) -> f64 {
        self.eval_f64(x, Some(values))
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac_structure.clone()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.eval_first(x, None, Some(values))
    }
    fn gradient_and_jacobian(&self, x: &[f64], gradient: &mut [f64], jacobian: &mut [f64]) {
        self.eval_first(x, Some(gradient), Some(jacobian))
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess_structure.clone()
    }
    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        values.fill(0.0);
        self.element_hessians(x, sigma, lambda, |e, h| {
            let k = self.var_ptr[e + 1] - self.var_ptr[e];
            self.scatter_hessian(e, k, h, values);
        });
    }
    /// Per-element eigenvalue modification: each element's local Lagrangian Hessian `H_e` is
    /// replaced by `V |Λ| V'` ([`crate::linalg::project_psd`]), and the sum of positive
    /// semidefinite blocks is positive semidefinite.
    /// Cost: one `k x k` symmetric eigendecomposition per element, never an `n x n` one.
    fn convexified_hessian_values(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        values.fill(0.0);
        let mut projected = vec![0.0; self.max_vars * self.max_vars];
        self.element_hessians(x, sigma, lambda, |e, h| {
            let k = self.var_ptr[e + 1] - self.var_ptr[e];
            let p = &mut projected[..k * k];
            crate::linalg::project_psd(k, h, p);
            self.scatter_hessian(e, k, p, values);
        });
        true
    }
}
