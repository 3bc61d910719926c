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
    /// How element `e` depends on each of its local variables (same order as
    /// [`Self::element_variables`]). Only a promise about second derivatives, used to skip
    /// Hessian passes whose result is zero by construction; the default, every variable
    /// [`Dependence::Nonlinear`], is always correct. A wrong promise gives a wrong Hessian, so
    /// a problem that declares kinds should check its Hessian against finite differences.
    fn element_dependence(&self, e: usize) -> Vec<Dependence> {
        vec![Dependence::Nonlinear; self.element_variables(e).len()]
    }
}

/// How an element's objective and constraint contributions depend on one local variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dependence {
    /// Any smooth dependence.
    Nonlinear,
    /// Affine in this variable, with coefficients that may depend on the element's `Nonlinear`
    /// variables (e.g. a force multiplied by a lever arm that depends on joint angles): its
    /// second derivatives with itself and with the other `Linear` variables are zero.
    Linear,
    /// Affine with constant coefficients (e.g. a translation added to a position): every
    /// second derivative involving it is zero, and it is left out of the Hessian entirely.
    Additive,
}

use crate::problem::Problem;
use num_dual::{Dual2SVec64, DualSVec64, HyperDualSVec64};
use std::collections::HashMap;

/// Block width of the forward-mode derivative passes: an element with more variables than this
/// is differentiated in blocks of `BLOCK` directions (Jacobian) or `BLOCK x BLOCK` direction
/// pairs (Hessian), so the dual numbers stay small fixed-size values on the stack.
const BLOCK: usize = 8;

/// Local buffers of the Hessian passes live on the stack up to this many entries (an element
/// with more variables or rows gets heap buffers): at 100k cart-pole variables the two `Vec`s
/// per pass were 40 000 allocations per Hessian evaluation.
const STACK: usize = 16;

/// Runs `f` on `len` copies of `init`, on the stack when `len <= STACK`.
fn with_buffer<T: Copy, R>(len: usize, init: T, f: impl FnOnce(&mut [T]) -> R) -> R {
    if len <= STACK {
        let mut buf = [init; STACK];
        f(&mut buf[..len])
    } else {
        let mut buf = vec![init; len];
        f(&mut buf)
    }
}

/// `hess_pos` entry of a local pair that involves an [`Dependence::Additive`] variable: not in
/// the Hessian structure.
const ADDITIVE: u32 = u32::MAX;

/// Splits local variable indices into `ceil(len / BLOCK)` consecutive blocks of widths as even
/// as possible (12 = 6 + 6, 15 = 8 + 7, 21 = 7 + 7 + 7): dual numbers sized to the blocks cost
/// less than padding every block to `BLOCK`.
fn split_blocks(vars: &[usize]) -> Vec<&[usize]> {
    if vars.is_empty() {
        return Vec::new();
    }
    let nb = vars.len().div_ceil(BLOCK);
    let (base, rem) = (vars.len() / nb, vars.len() % nb);
    let start = |i: usize| i * base + i.min(rem);
    (0..nb).map(|i| &vars[start(i)..start(i + 1)]).collect()
}

/// An index of the Jacobian or Hessian structure as `u32`.
///
/// # Panics
/// Beyond `u32::MAX - 1` entries or variables (a problem of that size does not fit in memory
/// here anyway).
fn to_u32(i: usize) -> u32 {
    u32::try_from(i)
        .ok()
        .filter(|&v| v != u32::MAX)
        .expect("structure indices below 2^32 - 1")
}

/// What one Hessian pass over element `e` (with `k` local variables) evaluates at.
struct Pass<'a> {
    e: usize,
    k: usize,
    x: &'a [f64],
    sigma: f64,
    lambda: &'a [f64],
}

/// An [`Elements`] problem as a [`Problem`]: derivatives by forward-mode automatic
/// differentiation (num-dual), assembled element by element.
///
/// * gradient and Jacobian: one pass per block of at most 8 local variables with
///   `DualSVec64<4>` / `DualSVec64<8>`;
/// * Hessian of the Lagrangian: the element's Lagrangian `sigma f_e + sum_r lambda_r c_{e,r}` is
///   evaluated with `Dual2SVec64<w>` seeded on its `w <= 8` nonlinear and linear variables
///   ([`Dependence`]; one pass gives the whole local Hessian) or, for more, with the nonlinear
///   ones split into blocks of even widths `<= 8`: one `Dual2SVec64` pass per diagonal block
///   and one `HyperDualSVec64<wi, wj>` pass per pair of distinct blocks and per pair of a
///   nonlinear and a linear block. Additive variables are never seeded.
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
    /// Index arrays of the size of the Jacobian and Hessian are `u32` (checked at
    /// construction): they live as long as the problem, so through every QP's memory peak.
    jac_structure: Vec<(u32, u32)>,
    /// Per element (offset `jac_ptr[e]`), the value index of local entry `(r, v)` at `r * k + v`.
    jac_ptr: Vec<usize>,
    jac_pos: Vec<u32>,
    hess_structure: Vec<(u32, u32)>,
    /// Per element (offset `hess_ptr[e]`), the value index of local pair `a >= b` at
    /// `a (a + 1) / 2 + b`.
    hess_ptr: Vec<usize>,
    hess_pos: Vec<u32>,
    max_vars: usize,
    max_cons: usize,
    /// Offsets of each element's dense `k x k` block in the Hessian cache.
    block_ptr: Vec<usize>,
    /// Per element (offset `seed_ptr[e]`), the local indices of its nonlinear variables, then
    /// of its linear ones ([`Dependence`]; additive ones are in neither), `seed_nonlinear[e]`
    /// of them nonlinear; `seed_sorted` holds the same indices in increasing order. Flat
    /// arrays, so that an evaluation reads them without allocating.
    seed_ptr: Vec<usize>,
    seed_vars: Vec<usize>,
    seed_sorted: Vec<usize>,
    seed_nonlinear: Vec<usize>,
    /// The last local Hessians computed by each thread (solves of one problem may run on
    /// several threads, each asking for its own points), at most [`CACHED_THREADS`] entries.
    hessian_cache: std::sync::Mutex<Vec<(std::thread::ThreadId, HessianCache)>>,
}

/// Threads whose last Hessian evaluation is kept (the oldest entry is replaced).
const CACHED_THREADS: usize = 16;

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
        let mut seed_ptr = vec![0];
        let (mut seed_vars, mut seed_sorted) = (Vec::new(), Vec::new());
        let mut seed_nonlinear = Vec::with_capacity(ne);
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
                        jac_structure.push((to_u32(r), to_u32(v)));
                    }
                    jac_pos.push(to_u32(idx));
                }
            }
            let dep = elements.element_dependence(e);
            assert_eq!(
                dep.len(),
                ev.len(),
                "element {e}: one Dependence per variable"
            );
            let of = |kind: Dependence| -> Vec<usize> {
                (0..ev.len()).filter(|&l| dep[l] == kind).collect()
            };
            let (nonlinear, linear) = (of(Dependence::Nonlinear), of(Dependence::Linear));
            seed_nonlinear.push(nonlinear.len());
            seed_vars.extend_from_slice(&nonlinear);
            seed_vars.extend_from_slice(&linear);
            let mut sorted: Vec<usize> = nonlinear.iter().chain(&linear).copied().collect();
            sorted.sort_unstable();
            seed_sorted.extend_from_slice(&sorted);
            seed_ptr.push(seed_vars.len());
            for a in 0..ev.len() {
                for b in 0..=a {
                    if dep[a] == Dependence::Additive || dep[b] == Dependence::Additive {
                        hess_pos.push(ADDITIVE);
                        continue;
                    }
                    let key = (ev[a].max(ev[b]), ev[a].min(ev[b]));
                    let next = hess_structure.len();
                    let idx = *hess_map.entry(key).or_insert(next);
                    if idx == next {
                        hess_structure.push((to_u32(key.0), to_u32(key.1)));
                    }
                    hess_pos.push(to_u32(idx));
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
        // Grown by pushes, these hold up to twice their length; they live as long as the
        // problem (at 100k cart-pole variables 49 MB of the solve's peak before this).
        for v in [
            &mut var_ptr,
            &mut vars,
            &mut con_ptr,
            &mut cons,
            &mut jac_ptr,
            &mut hess_ptr,
            &mut seed_ptr,
            &mut seed_vars,
            &mut seed_sorted,
        ] {
            v.shrink_to_fit();
        }
        jac_pos.shrink_to_fit();
        hess_pos.shrink_to_fit();
        jac_structure.shrink_to_fit();
        hess_structure.shrink_to_fit();
        let mut block_ptr = vec![0];
        for e in 0..ne {
            let k = var_ptr[e + 1] - var_ptr[e];
            block_ptr.push(block_ptr[e] + k * k);
        }
        AutoDiff {
            block_ptr,
            seed_ptr,
            seed_vars,
            seed_sorted,
            seed_nonlinear,
            hessian_cache: std::sync::Mutex::new(Vec::new()),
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

    /// Element `e`'s nonlinear and linear local variables, and both in increasing order.
    fn seeds(&self, e: usize) -> (&[usize], &[usize], &[usize]) {
        let (a, b) = (self.seed_ptr[e], self.seed_ptr[e + 1]);
        let (nonlinear, linear) = self.seed_vars[a..b].split_at(self.seed_nonlinear[e]);
        (nonlinear, linear, &self.seed_sorted[a..b])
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
                                j[jp[r * k + l] as usize] += d[l];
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
                                    j[jp[r * k + l] as usize] += d[l - b0];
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
        // The lock is not held while computing, so that solves sharing this problem on
        // several threads (multistart) do not wait for each other.
        let me = std::thread::current().id();
        let previous = {
            let mut cache = self.hessian_cache.lock().unwrap_or_else(|e| e.into_inner());
            if let Some((_, c)) = cache
                .iter()
                .find(|(id, c)| *id == me && c.sigma == sigma && c.x == x && c.lambda == lambda)
            {
                for e in 0..self.elements.num_elements() {
                    if c.computed[e] {
                        visit(e, &c.blocks[self.block_ptr[e]..self.block_ptr[e + 1]]);
                    }
                }
                return;
            }
            // This thread's entry for another point: its buffers are reused (no allocation of
            // the block cache per evaluation).
            cache
                .iter()
                .position(|(id, _)| *id == me)
                .map(|i| cache.swap_remove(i).1)
        };
        let mut fresh = previous.unwrap_or_else(|| HessianCache {
            x: Vec::new(),
            sigma,
            lambda: Vec::new(),
            blocks: vec![0.0; self.block_ptr[self.block_ptr.len() - 1]],
            computed: vec![false; self.elements.num_elements()],
        });
        fresh.computed.fill(false);
        self.compute_element_hessians(x, sigma, lambda, |e, h| {
            fresh.blocks[self.block_ptr[e]..self.block_ptr[e + 1]].copy_from_slice(h);
            fresh.computed[e] = true;
        });
        for e in 0..self.elements.num_elements() {
            if fresh.computed[e] {
                visit(e, &fresh.blocks[self.block_ptr[e]..self.block_ptr[e + 1]]);
            }
        }
        fresh.x.clear();
        fresh.x.extend_from_slice(x);
        fresh.sigma = sigma;
        fresh.lambda.clear();
        fresh.lambda.extend_from_slice(lambda);
        let mut cache = self.hessian_cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(entry) = cache.iter_mut().find(|(id, _)| *id == me) {
            entry.1 = fresh;
        } else {
            if cache.len() >= CACHED_THREADS {
                cache.remove(0);
            }
            cache.push((me, fresh));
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
        for e in 0..self.elements.num_elements() {
            let ec = self.element_cons(e);
            let k = self.var_ptr[e + 1] - self.var_ptr[e];
            let (nonlinear, linear, sorted) = self.seeds(e);
            if nonlinear.is_empty() || (sigma == 0.0 && ec.iter().all(|&r| lambda[r] == 0.0)) {
                // Affine in everything it reads (or weighted by zero): no curvature.
                continue;
            }
            let h = &mut h[..k * k];
            h.fill(0.0);
            let pass = Pass {
                e,
                k,
                x,
                sigma,
                lambda,
            };
            if sorted.len() <= BLOCK {
                self.diagonal_block(&pass, sorted, h);
            } else {
                // Nonlinear x nonlinear blocks, then nonlinear x linear ones; the linear x
                // linear part is zero by the element's promise.
                let nb = split_blocks(nonlinear);
                let lb = split_blocks(linear);
                for (i, bi) in nb.iter().enumerate() {
                    self.diagonal_block(&pass, bi, h);
                    for bj in nb[i + 1..].iter().chain(&lb) {
                        self.off_diagonal_block(&pass, bi, bj, h);
                    }
                }
            }
            visit(e, h);
        }
    }

    /// Dispatches a diagonal block to the `Dual2SVec64` of its width (at most [`BLOCK`]).
    fn diagonal_block(&self, pass: &Pass, seeded: &[usize], h: &mut [f64]) {
        match seeded.len() {
            1 => self.diagonal_block_n::<1>(pass, seeded, h),
            2 => self.diagonal_block_n::<2>(pass, seeded, h),
            3 => self.diagonal_block_n::<3>(pass, seeded, h),
            4 => self.diagonal_block_n::<4>(pass, seeded, h),
            5 => self.diagonal_block_n::<5>(pass, seeded, h),
            6 => self.diagonal_block_n::<6>(pass, seeded, h),
            7 => self.diagonal_block_n::<7>(pass, seeded, h),
            _ => self.diagonal_block_n::<BLOCK>(pass, seeded, h),
        }
    }

    /// Dispatches the mixed block of two disjoint blocks to the `HyperDualSVec64` of their
    /// widths (each padded to at least 4, so that 25 sizes cover every pair of blocks).
    fn off_diagonal_block(&self, pass: &Pass, bi: &[usize], bj: &[usize], h: &mut [f64]) {
        macro_rules! dispatch {
            ($($n:literal),*) => {
                dispatch!(@outer [$($n),*] [$($n),*])
            };
            (@outer [$($n:literal),*] $all:tt) => {
                match bi.len().max(4) {
                    $($n => dispatch!(@inner $n $all),)*
                    _ => unreachable!("blocks are at most {BLOCK} wide"),
                }
            };
            (@inner $n:literal [$($m:literal),*]) => {
                match bj.len().max(4) {
                    $($m => self.off_diagonal_block_nm::<$n, $m>(pass, bi, bj, h),)*
                    _ => unreachable!("blocks are at most {BLOCK} wide"),
                }
            };
        }
        dispatch!(4, 5, 6, 7, 8)
    }

    /// The element's Lagrangian `sigma f_e + sum_r lambda_r c_{e,r}` at `pass.x` in the dual
    /// type `D`, after `seed` has set the derivative directions of the local variables; the
    /// local buffers live on the stack ([`with_buffer`]).
    fn element_lagrangian<D: DualNum<Primitive = f64> + Copy>(
        &self,
        pass: &Pass,
        seed: impl FnOnce(&mut [D]),
    ) -> D {
        let ev = self.element_vars(pass.e);
        let ec = self.element_cons(pass.e);
        let zero = D::from(0.0);
        with_buffer(ev.len(), zero, |xd| {
            for (xl, &v) in xd.iter_mut().zip(ev) {
                *xl = D::from(pass.x[v]);
            }
            seed(xd);
            with_buffer(ec.len(), zero, |cd| {
                let mut lag = self.elements.eval_element(pass.e, xd, cd) * pass.sigma;
                for (c, &r) in cd.iter().zip(ec) {
                    lag += *c * pass.lambda[r];
                }
                lag
            })
        })
    }

    /// One `Dual2SVec64<N>` pass seeding the local variables `seeded` (`len <= N`): writes
    /// their block of the element's Lagrangian Hessian.
    fn diagonal_block_n<const N: usize>(&self, pass: &Pass, seeded: &[usize], h: &mut [f64]) {
        debug_assert!(seeded.len() <= N);
        let lag = self.element_lagrangian(pass, |xd: &mut [Dual2SVec64<N>]| {
            for (d, &l) in seeded.iter().enumerate() {
                xd[l] = xd[l].derivative(d);
            }
        });
        if let Some(m) = lag.v2.0 {
            let k = pass.k;
            for (a, &la) in seeded.iter().enumerate() {
                for (b, &lb) in seeded.iter().enumerate() {
                    h[la * k + lb] = m[(a, b)];
                }
            }
        }
    }

    /// One `HyperDualSVec64<N, M>` pass seeding `eps1` on the local variables `bi` and `eps2`
    /// on `bj` (disjoint, `len <= N, M`): writes the mixed block and its transpose.
    fn off_diagonal_block_nm<const N: usize, const M: usize>(
        &self,
        pass: &Pass,
        bi: &[usize],
        bj: &[usize],
        h: &mut [f64],
    ) {
        debug_assert!(bi.len() <= N && bj.len() <= M);
        let lag = self.element_lagrangian(pass, |xd: &mut [HyperDualSVec64<N, M>]| {
            for (d, &l) in bi.iter().enumerate() {
                xd[l] = xd[l].derivative1(d);
            }
            for (d, &l) in bj.iter().enumerate() {
                xd[l] = xd[l].derivative2(d);
            }
        });
        if let Some(m) = lag.eps1eps2.0 {
            let k = pass.k;
            for (a, &la) in bi.iter().enumerate() {
                for (b, &lb) in bj.iter().enumerate() {
                    h[la * k + lb] = m[(a, b)];
                    h[lb * k + la] = m[(a, b)];
                }
            }
        }
    }

    fn scatter_hessian(&self, e: usize, k: usize, h: &[f64], values: &mut [f64]) {
        let hp = &self.hess_pos[self.hess_ptr[e]..self.hess_ptr[e + 1]];
        for a in 0..k {
            for b in 0..=a {
                let pos = hp[a * (a + 1) / 2 + b];
                if pos != ADDITIVE {
                    let pos = pos as usize;
                    values[pos] += h[a * k + b];
                }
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
        self.jac_structure
            .iter()
            .map(|&(r, c)| (r as usize, c as usize))
            .collect()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.eval_first(x, None, Some(values))
    }
    fn gradient_and_jacobian(&self, x: &[f64], gradient: &mut [f64], jacobian: &mut [f64]) {
        self.eval_first(x, Some(gradient), Some(jacobian))
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess_structure
            .iter()
            .map(|&(r, c)| (r as usize, c as usize))
            .collect()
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
        let mut sub = vec![0.0; self.max_vars * self.max_vars];
        let mut sub_projected = vec![0.0; self.max_vars * self.max_vars];
        self.element_hessians(x, sigma, lambda, |e, h| {
            let k = self.var_ptr[e + 1] - self.var_ptr[e];
            let p = &mut projected[..k * k];
            let seeded = self.seeds(e).2;
            let s = seeded.len();
            if s == k {
                crate::linalg::project_psd(k, h, p);
            } else {
                // Rows and columns of additive variables are zero: the eigenvalues of the
                // block of the seeded ones are those of `h` less the zeros, and projecting that
                // `s x s` block (3 x 3 of 5 x 5 for a cart-pole node) gives the same matrix.
                let (sub, sp) = (&mut sub[..s * s], &mut sub_projected[..s * s]);
                for (a, &la) in seeded.iter().enumerate() {
                    for (b, &lb) in seeded.iter().enumerate() {
                        sub[a * s + b] = h[la * k + lb];
                    }
                }
                crate::linalg::project_psd(s, sub, sp);
                p.fill(0.0);
                for (a, &la) in seeded.iter().enumerate() {
                    for (b, &lb) in seeded.iter().enumerate() {
                        p[la * k + lb] = sp[a * s + b];
                    }
                }
            }
            self.scatter_hessian(e, k, p, values);
        });
        true
    }
}
