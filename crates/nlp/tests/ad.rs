//! Automatic derivatives of `AutoDiff` against central finite differences at random points:
//! gradient and Jacobian against differences of the function values, the Lagrangian Hessian
//! against differences of the (checked) AD gradient and Jacobian. Covers the dense one-element
//! HS problems (all code paths by width: <= 4, <= 8 and blocked > 8 variables), the cart-pole
//! (many overlapping ten-variable elements), a wide element of 21 variables whose rows are
//! shared with a second element (duplicate entries must be summed) and overlapping elements of
//! 9, 12, 15, 16 and 17 variables (Hessian blocks of unequal widths).

use motus_nlp::Problem;
use motus_nlp::ad::{AutoDiff, Dependence, Elements};
use motus_nlp::problems::{chain::Chain, collocation::CartPole, hs};
use num_dual::DualNum;

mod common;
use common::Rng;

fn dense_jacobian(p: &impl Problem, x: &[f64]) -> Vec<Vec<f64>> {
    let (n, m) = (p.num_variables(), p.num_constraints());
    let s = p.jacobian_structure();
    let mut v = vec![0.0; s.len()];
    p.jacobian_values(x, &mut v);
    let mut j = vec![vec![0.0; n]; m];
    for (k, &(r, c)) in s.iter().enumerate() {
        j[r][c] += v[k];
    }
    j
}

fn dense_hessian(
    p: &impl Problem,
    x: &[f64],
    sigma: f64,
    lambda: &[f64],
    convex: bool,
) -> Vec<Vec<f64>> {
    let n = p.num_variables();
    let s = p.hessian_structure();
    let mut v = vec![0.0; s.len()];
    if convex {
        assert!(p.convexified_hessian_values(x, sigma, lambda, &mut v));
    } else {
        p.hessian_values(x, sigma, lambda, &mut v);
    }
    let mut h = vec![vec![0.0; n]; n];
    for (k, &(r, c)) in s.iter().enumerate() {
        assert!(r >= c, "Hessian structure must be the lower triangle");
        h[r][c] += v[k];
        if r != c {
            h[c][r] += v[k];
        }
    }
    h
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Checks gradient, Jacobian and Lagrangian Hessian of `p` at `x` against central differences.
fn check_derivatives(name: &str, p: &impl Problem, x: &[f64], rng: &mut Rng) {
    let (n, m) = (p.num_variables(), p.num_constraints());
    let mut grad = vec![0.0; n];
    p.gradient(x, &mut grad);
    let jac = dense_jacobian(p, x);
    let sigma = rng.uniform(0.5, 2.0);
    let lambda: Vec<f64> = (0..m).map(|_| rng.uniform(-2.0, 2.0)).collect();
    let hess = dense_hessian(p, x, sigma, &lambda, false);
    let lag_grad = |y: &[f64]| -> Vec<f64> {
        let mut g = vec![0.0; n];
        p.gradient(y, &mut g);
        let j = dense_jacobian(p, y);
        (0..n)
            .map(|c| sigma * g[c] + (0..m).map(|r| lambda[r] * j[r][c]).sum::<f64>())
            .collect()
    };
    for c in 0..n {
        let h = 1e-6 * (1.0 + x[c].abs());
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[c] += h;
        xm[c] -= h;
        let fd = (p.objective(&xp) - p.objective(&xm)) / (2.0 * h);
        assert!(
            close(grad[c], fd, 1e-6),
            "{name}: df/dx{c}: AD {} vs FD {fd}",
            grad[c]
        );
        let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
        p.constraints(&xp, &mut gp);
        p.constraints(&xm, &mut gm);
        for r in 0..m {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            assert!(
                close(jac[r][c], fd, 1e-6),
                "{name}: dg{r}/dx{c}: AD {} vs FD {fd}",
                jac[r][c]
            );
        }
        let (lp, lm) = (lag_grad(&xp), lag_grad(&xm));
        for r in 0..n {
            let fd = (lp[r] - lm[r]) / (2.0 * h);
            assert!(
                close(hess[r][c], fd, 1e-5),
                "{name}: d2L/dx{r}dx{c}: AD {} vs FD {fd}",
                hess[r][c]
            );
        }
    }
}

/// A random point near `x0`, strictly inside the bounds.
fn random_point(x0: &[f64], lower: &[f64], upper: &[f64], rng: &mut Rng) -> Vec<f64> {
    (0..x0.len())
        .map(|j| {
            let (lo, hi) = (lower[j], upper[j]);
            let spread = 0.3 * (1.0 + x0[j].abs());
            let mut v = x0[j] + rng.uniform(-spread, spread);
            if lo.is_finite() && hi.is_finite() {
                v = v.clamp(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo));
            } else if lo.is_finite() {
                v = v.max(lo + 0.05 * (1.0 + lo.abs()));
            } else if hi.is_finite() {
                v = v.min(hi - 0.05 * (1.0 + hi.abs()));
            }
            v
        })
        .collect()
}

#[test]
fn hock_schittkowski_derivatives_match_finite_differences() {
    let mut rng = Rng::new(20260613);
    for p in hs::all() {
        let name = p.name();
        let (x0, xl, xu) = (p.x0.clone(), p.x_lower.clone(), p.x_upper.clone());
        let problem = AutoDiff::new(p);
        for _ in 0..3 {
            let x = random_point(&x0, &xl, &xu, &mut rng);
            check_derivatives(&name, &problem, &x, &mut rng);
        }
    }
}

#[test]
fn cart_pole_derivatives_match_finite_differences() {
    let mut rng = Rng::new(7);
    let cp = CartPole::new(6);
    let x0 = cp.initial_guess();
    let problem = AutoDiff::new(cp);
    let (lo, hi) = (
        vec![f64::NEG_INFINITY; x0.len()],
        vec![f64::INFINITY; x0.len()],
    );
    for _ in 0..3 {
        let x = random_point(&x0, &lo, &hi, &mut rng);
        check_derivatives("cartpole", &problem, &x, &mut rng);
    }
}

/// Two overlapping elements: a wide one over variables 0..21 (three derivative blocks) and a
/// narrow one over 15..25 adding to the same rows.
struct Wide;

impl Elements for Wide {
    fn num_variables(&self) -> usize {
        25
    }
    fn num_constraints(&self) -> usize {
        3
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    fn num_elements(&self) -> usize {
        2
    }
    fn element_variables(&self, e: usize) -> Vec<usize> {
        if e == 0 {
            (0..21).collect()
        } else {
            (15..25).collect()
        }
    }
    fn element_constraints(&self, e: usize) -> Vec<usize> {
        if e == 0 { vec![0, 1, 2] } else { vec![2, 0] }
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        let k = x.len();
        let mut f = D::from(0.0);
        for i in 0..k - 1 {
            f += (x[i] * x[i + 1]).sin() + x[i].powi(2) * (i as f64 + 1.0) * 0.1;
        }
        let sum: D = x.iter().copied().sum();
        c[0] = sum * sum + x[0].exp() * x[k - 1];
        c[1] = x.iter().map(|v| v.powi(3)).sum::<D>();
        if e == 0 {
            c[2] = (x[3] * x[9] * x[17]).cos() - x[20] / (x[1] * x[1] + 1.0);
        }
        f + sum.powi(2) * 0.5
    }
}

#[test]
fn wide_and_overlapping_elements_match_finite_differences() {
    let mut rng = Rng::new(99);
    let problem = AutoDiff::new(Wide);
    for _ in 0..3 {
        let x: Vec<f64> = (0..25).map(|_| rng.uniform(-1.0, 1.0)).collect();
        check_derivatives("wide", &problem, &x, &mut rng);
    }
}

/// Elements of the widths whose Hessians are split into uneven or many blocks: 9 (5 + 4),
/// 12 (6 + 6, the posture model's), 15 (8 + 7, the posture model's), 16 (8 + 8) and 17
/// (6 + 6 + 5), overlapping in their variables and rows, with couplings across every block pair.
struct Widths;

const WIDTHS: [usize; 5] = [9, 12, 15, 16, 17];

impl Widths {
    fn first(e: usize) -> usize {
        3 * e
    }
}

impl Elements for Widths {
    fn num_variables(&self) -> usize {
        Widths::first(WIDTHS.len() - 1) + WIDTHS[WIDTHS.len() - 1]
    }
    fn num_constraints(&self) -> usize {
        3
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    fn num_elements(&self) -> usize {
        WIDTHS.len()
    }
    fn element_variables(&self, e: usize) -> Vec<usize> {
        (Widths::first(e)..Widths::first(e) + WIDTHS[e]).collect()
    }
    fn element_constraints(&self, e: usize) -> Vec<usize> {
        if e.is_multiple_of(2) {
            vec![0, 2]
        } else {
            vec![1, 0]
        }
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        let k = x.len();
        let mut f = D::from(0.0);
        for i in 0..k {
            // Couples each variable with its neighbour and with one across the element.
            let j = (i + k / 2 + 1) % k;
            f += (x[i] * x[(i + 1) % k]).sin() + x[i] * x[j] * (0.1 * (i + e) as f64);
        }
        let sum: D = x.iter().copied().sum();
        c[0] = sum * sum + x[0].exp() * x[k - 1];
        c[1] = (x[1] * x[k / 2] * x[k - 2]).cos() - x[k - 1] / (x[2] * x[2] + 1.0)
            + x.iter().map(|v| v.powi(3)).sum::<D>();
        f + sum.powi(2) * 0.5
    }
}

#[test]
fn elements_of_9_to_17_variables_match_finite_differences() {
    let mut rng = Rng::new(1215);
    let problem = AutoDiff::new(Widths);
    let n = problem.num_variables();
    for _ in 0..3 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        check_derivatives("widths", &problem, &x, &mut rng);
    }
}

/// Elements that declare [`Dependence`]: `nonlinear` angles `q`, `linear` forces `w` whose
/// coefficients depend on `q`, and `additive` offsets `t`, in an interleaved order. Small
/// elements (one seeded pass) and wide ones (blocked nonlinear x nonlinear and nonlinear x
/// linear passes) must give the Hessian that every variable declared nonlinear gives.
struct Declared {
    declare: bool,
}

/// Per element: (nonlinear, linear, additive) counts.
const KINDS: [(usize, usize, usize); 4] = [(3, 2, 2), (6, 6, 3), (10, 5, 2), (9, 9, 0)];

impl Declared {
    fn kinds(e: usize) -> Vec<Dependence> {
        let (n, l, a) = KINDS[e];
        let mut v = Vec::new();
        // Interleave so that the kinds are not contiguous in the local order.
        for i in 0..n.max(l).max(a) {
            if i < l {
                v.push(Dependence::Linear);
            }
            if i < n {
                v.push(Dependence::Nonlinear);
            }
            if i < a {
                v.push(Dependence::Additive);
            }
        }
        v
    }
    fn first(e: usize) -> usize {
        (0..e)
            .map(|i| KINDS[i].0 + KINDS[i].1 + KINDS[i].2 - 2)
            .sum()
    }
}

impl Elements for Declared {
    fn num_variables(&self) -> usize {
        Declared::first(KINDS.len()) + 2
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    fn num_elements(&self) -> usize {
        KINDS.len()
    }
    fn element_variables(&self, e: usize) -> Vec<usize> {
        // Overlapping by two with the next element (shared Hessian entries are summed).
        let (n, l, a) = KINDS[e];
        (Declared::first(e)..Declared::first(e) + n + l + a).collect()
    }
    fn element_constraints(&self, _e: usize) -> Vec<usize> {
        vec![0, 1]
    }
    fn element_dependence(&self, e: usize) -> Vec<Dependence> {
        if self.declare {
            Declared::kinds(e)
        } else {
            vec![Dependence::Nonlinear; Declared::kinds(e).len()]
        }
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        let kinds = Declared::kinds(e);
        let pick = |kind| -> Vec<D> {
            (0..x.len())
                .filter(|&l| kinds[l] == kind)
                .map(|l| x[l])
                .collect()
        };
        let (q, w, t) = (
            pick(Dependence::Nonlinear),
            pick(Dependence::Linear),
            pick(Dependence::Additive),
        );
        let mut f = D::from(0.0);
        for i in 0..q.len() {
            f += (q[i] * q[(i + 1) % q.len()]).sin() + q[i].powi(3) * 0.1;
        }
        let mut moment = D::from(0.0);
        for (j, wj) in w.iter().enumerate() {
            // A lever arm that depends on the angles, times the force.
            moment += *wj * (q[j % q.len()].cos() + q[(j + 2) % q.len()] * q[0]);
        }
        let shift: D = t
            .iter()
            .enumerate()
            .map(|(j, tj)| *tj * (j as f64 + 0.5))
            .sum();
        c[0] = moment + shift;
        c[1] = q.iter().map(|v| v.exp()).sum::<D>() * 0.2 + w.iter().copied().sum::<D>() - shift;
        f + shift
    }
}

#[test]
fn declared_dependence_gives_the_full_hessian() {
    let mut rng = Rng::new(4242);
    let declared = AutoDiff::new(Declared { declare: true });
    let full = AutoDiff::new(Declared { declare: false });
    let n = declared.num_variables();
    assert!(
        declared.hessian_structure().len() < full.hessian_structure().len(),
        "additive variables must leave the structure"
    );
    for _ in 0..3 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        check_derivatives("declared", &declared, &x, &mut rng);
        let lambda = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
        let a = dense_hessian(&declared, &x, 1.3, &lambda, false);
        let b = dense_hessian(&full, &x, 1.3, &lambda, false);
        for i in 0..n {
            for j in 0..n {
                assert!(
                    close(a[i][j], b[i][j], 1e-12),
                    "H[{i}][{j}]: {} vs {}",
                    a[i][j],
                    b[i][j]
                );
            }
        }
    }
}

/// The per-element convexified Hessian is positive semidefinite, and equals the exact Hessian
/// where every element's Hessian already is (HS 35: a convex quadratic, linear constraint).
#[test]
fn convexified_hessian_is_positive_semidefinite() {
    let mut rng = Rng::new(3);
    for p in [
        hs::problem(71).unwrap(),
        hs::problem(106).unwrap(),
        hs::problem(116).unwrap(),
    ] {
        let n = p.x0.len();
        let m = p.m;
        let x = random_point(
            &p.x0.clone(),
            &p.x_lower.clone(),
            &p.x_upper.clone(),
            &mut rng,
        );
        let problem = AutoDiff::new(p);
        let lambda: Vec<f64> = (0..m).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let h = dense_hessian(&problem, &x, 1.0, &lambda, true);
        let mat = nalgebra::DMatrix::from_fn(n, n, |i, j| h[i][j]);
        let min = mat.symmetric_eigen().eigenvalues.min();
        let scale = h.iter().flatten().fold(1.0f64, |a, v| a.max(v.abs()));
        assert!(min >= -1e-10 * scale, "minimum eigenvalue {min}");
    }
    let p = hs::problem(35).unwrap();
    let x = p.x0.clone();
    let problem = AutoDiff::new(p);
    let exact = dense_hessian(&problem, &x, 1.0, &[0.7], false);
    let convex = dense_hessian(&problem, &x, 1.0, &[0.7], true);
    assert_eq!(exact, convex);
}

#[test]
fn chain_derivatives_match_finite_differences() {
    let mut rng = Rng::new(11);
    let chain = Chain::new(3, 4);
    let x0 = chain.initial_guess();
    let problem = AutoDiff::new(chain);
    let (lo, hi) = (
        vec![f64::NEG_INFINITY; x0.len()],
        vec![f64::INFINITY; x0.len()],
    );
    for _ in 0..3 {
        let x = random_point(&x0, &lo, &hi, &mut rng);
        check_derivatives("chain", &problem, &x, &mut rng);
    }
}

/// The cart-pole written literally as in Kelly (2017), one element per *interval* (ten
/// variables, the four trapezoidal defects `b - a - h/2 (f(a) + f(b))`, the interval's
/// trapezoidal share of `int u^2`): the form `CartPole` had before it was written per node.
struct IntervalCartPole(CartPole);

impl Elements for IntervalCartPole {
    fn num_variables(&self) -> usize {
        self.0.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.0.num_constraints()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.0.variable_bounds(lower, upper)
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.0.constraint_bounds(lower, upper)
    }
    fn num_elements(&self) -> usize {
        self.0.nodes - 1
    }
    fn element_variables(&self, e: usize) -> Vec<usize> {
        (5 * e..5 * e + 10).collect()
    }
    fn element_constraints(&self, e: usize) -> Vec<usize> {
        (4 * e..4 * e + 4).collect()
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _e: usize,
        x: &[D],
        c: &mut [D],
    ) -> D {
        let h = self.0.duration / (self.0.nodes - 1) as f64;
        let (a, b) = (&x[..5], &x[5..]);
        let (fa, fb) = (self.0.dynamics(a), self.0.dynamics(b));
        for r in 0..4 {
            c[r] = b[r] - a[r] - (fa[r] + fb[r]) * (0.5 * h);
        }
        (a[4] * a[4] + b[4] * b[4]) * (0.5 * h)
    }
}

/// The per-node `CartPole` is the interval form's NLP: same objective, constraints, gradient,
/// Jacobian and Lagrangian Hessian at random points (to round-off); its Hessian has no entries
/// between nodes, and the convexified Hessian `V |L| V'` of each node block is positive
/// semidefinite with the exact block's Frobenius norm (`sum L^2` either way).
#[test]
fn node_and_interval_forms_of_the_cart_pole_are_the_same_nlp() {
    let mut rng = Rng::new(12);
    let nodes = 7;
    let node = AutoDiff::new(CartPole::new(nodes));
    let interval = AutoDiff::new(IntervalCartPole(CartPole::new(nodes)));
    let (n, m) = (node.num_variables(), node.num_constraints());
    assert_eq!(
        (n, m),
        (interval.num_variables(), interval.num_constraints())
    );
    let x0 = CartPole::new(nodes).initial_guess();
    let inf = vec![f64::INFINITY; n];
    let neg = vec![f64::NEG_INFINITY; n];
    for _ in 0..5 {
        let x = random_point(&x0, &neg, &inf, &mut rng);
        let (mut ga, mut gb) = (vec![0.0; m], vec![0.0; m]);
        let fa = node.objective_and_constraints(&x, &mut ga);
        let fb = interval.objective_and_constraints(&x, &mut gb);
        assert!(close(fa, fb, 1e-13), "objective {fa} vs {fb}");
        for r in 0..m {
            assert!(
                close(ga[r], gb[r], 1e-13),
                "row {r}: {} vs {}",
                ga[r],
                gb[r]
            );
        }
        let (mut da, mut db) = (vec![0.0; n], vec![0.0; n]);
        node.gradient(&x, &mut da);
        interval.gradient(&x, &mut db);
        let (ja, jb) = (dense_jacobian(&node, &x), dense_jacobian(&interval, &x));
        let sigma = rng.uniform(0.5, 2.0);
        let lambda: Vec<f64> = (0..m).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let ha = dense_hessian(&node, &x, sigma, &lambda, false);
        let hb = dense_hessian(&interval, &x, sigma, &lambda, false);
        for i in 0..n {
            assert!(close(da[i], db[i], 1e-13), "gradient {i}");
            for r in 0..m {
                assert!(close(ja[r][i], jb[r][i], 1e-13), "jacobian ({r}, {i})");
            }
            for j in 0..n {
                assert!(close(ha[i][j], hb[i][j], 1e-12), "hessian ({i}, {j})");
            }
        }
        // The node form's Hessian has no entries between different nodes.
        for (r, c) in node.hessian_structure() {
            assert_eq!(r / 5, c / 5, "cross-node Hessian entry ({r}, {c})");
        }
        let hc = dense_hessian(&node, &x, sigma, &lambda, true);
        for k in 0..nodes {
            // Each node's block of the convexified Hessian is PSD: a Cholesky factorization of
            // `block + 1e-9 I` succeeds ...
            let block: Vec<Vec<f64>> = (0..5)
                .map(|a| (0..5).map(|b| hc[5 * k + a][5 * k + b]).collect())
                .collect();
            let mut l = [[0.0f64; 5]; 5];
            for a in 0..5 {
                for b in 0..=a {
                    let mut s = block[a][b] + if a == b { 1e-9 } else { 0.0 };
                    s -= (0..b).map(|c| l[a][c] * l[b][c]).sum::<f64>();
                    if a == b {
                        assert!(s > 0.0, "node {k}: convexified block not PSD");
                        l[a][a] = s.sqrt();
                    } else {
                        l[a][b] = s / l[b][b];
                    }
                }
            }
            // ... and has the exact block's Frobenius norm.
            let frobenius = |h: &[Vec<f64>]| -> f64 {
                (0..5)
                    .flat_map(|a| (0..5).map(move |b| (a, b)))
                    .map(|(a, b)| h[5 * k + a][5 * k + b].powi(2))
                    .sum()
            };
            let (fc, fe) = (frobenius(&hc), frobenius(&ha));
            assert!(close(fc, fe, 1e-10), "node {k}: |H|_F^2 {fc} vs {fe}");
        }
    }
}
