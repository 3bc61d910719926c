//! Trapezoidal direct collocation of the strong form, the second, independent transcription
//! (Betts, "Practical Methods for Optimal Control and Estimation Using Nonlinear Programming",
//! 2nd ed. 2010, sect. 4.5; Kelly 2017, sect. 3).
//!
//! At every node `k`: coordinates `q_k`, velocities `v_k`, accelerations `a_k`, controls `c_k`
//! and contact forces `f_k`, with the equations of motion `M(q_k) a_k + h(q_k, v_k) = Q_k`
//! and zero contact-point acceleration `J a_k + Jdot v_k = 0` collocated at the node. Between
//! nodes the trapezoidal defects `q_{k+1} - q_k = dt/2 (v_k + v_{k+1})` and
//! `v_{k+1} - v_k = dt/2 (a_k + a_{k+1})` with `dt = tau h`. The effort integral uses the
//! trapezoidal rule. A contact point with zero velocity at its initiation and zero acceleration
//! at every node then stays in place exactly for a point on the floating base, so no
//! displacement condition (eq. 2.18) is added (it would duplicate constraints, sect. 2.6).

use super::{Transcription, applied_forces};
use crate::model::{Multibody, Scalar};
use crate::problem::PathConstraint;
use motus_nlp::ad::Dependence;

/// `q_k, v_k, a_k, c_k, f_k`.
pub(crate) fn node_variables<M: Multibody>(
    t: &Transcription<'_, M>,
    p: usize,
    k: usize,
) -> Vec<usize> {
    let (n, nc) = (t.n, t.nc);
    let ph = &t.phases[p];
    let nk = ph.contacts.len();
    let mut v: Vec<usize> = (ph.q + k * n..ph.q + (k + 1) * n).collect();
    v.extend(ph.vel + k * n..ph.vel + (k + 1) * n);
    v.extend(ph.acc + k * n..ph.acc + (k + 1) * n);
    v.extend(ph.ctrl + k * nc..ph.ctrl + (k + 1) * nc);
    v.extend(ph.force + k * 2 * nk..ph.force + (k + 1) * 2 * nk);
    v
}

/// Dynamics (n), contact accelerations (2 nk), friction (2 nf), path constraints at node `k`.
pub(crate) fn node_rows<M: Multibody>(t: &Transcription<'_, M>, p: usize, k: usize) -> Vec<usize> {
    let n = t.n;
    let ph = &t.phases[p];
    let rb = &t.row_blocks[p];
    let (nk, nf, np) = (
        ph.contacts.len(),
        ph.friction.len(),
        t.problem.phases[p].path.len(),
    );
    let mut r: Vec<usize> = (rb.dynamics + k * n..rb.dynamics + (k + 1) * n).collect();
    r.extend(rb.contact + k * 2 * nk..rb.contact + (k + 1) * 2 * nk);
    r.extend(rb.friction + k * 2 * nf..rb.friction + (k + 1) * 2 * nf);
    if k > 0 && k < ph.elements() {
        r.extend(rb.path + (k - 1) * np..rb.path + k * np);
    }
    r
}

/// Node element: coordinates and velocities nonlinear, accelerations and forces linear,
/// controls additive.
pub(crate) fn node_dependence<M: Multibody>(
    t: &Transcription<'_, M>,
    p: usize,
    k: usize,
) -> Vec<Dependence> {
    let (n, nc) = (t.n, t.nc);
    let len = node_variables(t, p, k).len();
    (0..len)
        .map(|i| {
            if i < 2 * n {
                Dependence::Nonlinear
            } else if i >= 3 * n && i < 3 * n + nc {
                Dependence::Additive
            } else {
                Dependence::Linear
            }
        })
        .collect()
}

/// Interval element: `tau` and the controls (squared in the effort) nonlinear, velocities and
/// accelerations multiplied by `tau`, coordinates added.
pub(crate) fn interval_dependence<M: Multibody>(
    t: &Transcription<'_, M>,
    _p: usize,
    _k: usize,
) -> Vec<Dependence> {
    let (n, nc) = (t.n, t.nc);
    let mut d = vec![Dependence::Nonlinear];
    for _ in 0..2 {
        d.extend(std::iter::repeat_n(Dependence::Additive, n));
        d.extend(std::iter::repeat_n(Dependence::Linear, 2 * n));
        d.extend(std::iter::repeat_n(Dependence::Nonlinear, nc));
    }
    d
}

/// `tau`, then `q, v, a, c` at nodes `k` and `k + 1`.
pub(crate) fn interval_variables<M: Multibody>(
    t: &Transcription<'_, M>,
    p: usize,
    k: usize,
) -> Vec<usize> {
    let (n, nc) = (t.n, t.nc);
    let ph = &t.phases[p];
    let mut v = vec![ph.tau];
    for node in [k, k + 1] {
        v.extend(ph.q + node * n..ph.q + (node + 1) * n);
        v.extend(ph.vel + node * n..ph.vel + (node + 1) * n);
        v.extend(ph.acc + node * n..ph.acc + (node + 1) * n);
        v.extend(ph.ctrl + node * nc..ph.ctrl + (node + 1) * nc);
    }
    v
}

/// The two defects (2n) and the integral goals' row.
pub(crate) fn interval_rows<M: Multibody>(
    t: &Transcription<'_, M>,
    p: usize,
    k: usize,
) -> Vec<usize> {
    let n = t.n;
    let rb = &t.row_blocks[p];
    let mut r: Vec<usize> = (rb.second + k * 2 * n..rb.second + (k + 1) * 2 * n).collect();
    if let Some((_, row)) = t.aux {
        r.push(row);
    }
    r
}

pub(crate) fn eval_node<M: Multibody, D: Scalar>(
    t: &Transcription<'_, M>,
    p: usize,
    k: usize,
    x: &[D],
    g: &mut [D],
) -> D {
    let (n, nc) = (t.n, t.nc);
    let ph = &t.phases[p];
    let pr = t.problem;
    let nk = ph.contacts.len();
    let (q, v, a) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n]);
    let c = &x[3 * n..3 * n + nc];
    let f = &x[3 * n + nc..3 * n + nc + 2 * nk];
    let applied = applied_forces(t.model, pr, &ph.contacts, q, v, c, f);
    let r = super::weak::residual(t.model, q, v, a, &applied);
    g[..n].copy_from_slice(&r);
    let mut o = n;
    for (i, &ci) in ph.contacts.iter().enumerate() {
        let ac = t.model.point_acceleration(q, v, a, pr.contacts[ci].point);
        // A normal-only contact (whole foot's toe): `f_x = 0` instead of the x acceleration.
        g[o] = if ph.normal_only[i] { f[2 * i] } else { ac[0] };
        g[o + 1] = ac[1];
        o += 2;
    }
    for &k in &ph.friction {
        let mu = pr.contacts[ph.contacts[k]]
            .friction_coefficient
            .expect("friction contact");
        g[o] = f[2 * k] - f[2 * k + 1] * mu;
        g[o + 1] = -f[2 * k] - f[2 * k + 1] * mu;
        o += 2;
    }
    if k > 0 && k < ph.elements() {
        for c in &pr.phases[p].path {
            let PathConstraint::PointAbove { point, .. } = c;
            g[o] = t.model.point_position(q, *point)[1];
            o += 1;
        }
    }
    D::from(0.0)
}

pub(crate) fn eval_interval<M: Multibody, D: Scalar>(
    t: &Transcription<'_, M>,
    p: usize,
    k: usize,
    x: &[D],
    g: &mut [D],
) -> D {
    let (n, nc) = (t.n, t.nc);
    let ph = &t.phases[p];
    let tau = x[0];
    let dt = tau * (ph.nodes[k + 1] - ph.nodes[k]);
    let w = 3 * n + nc;
    let node = |i: usize| &x[1 + i * w..1 + (i + 1) * w];
    let (na, nb) = (node(0), node(1));
    for i in 0..n {
        g[i] = nb[i] - na[i] - (na[n + i] + nb[n + i]) * dt * 0.5;
        g[n + i] = nb[n + i] - na[n + i] - (na[2 * n + i] + nb[2 * n + i]) * dt * 0.5;
    }
    let mut effort = D::from(0.0);
    for j in 0..nc {
        if t.effort[j] != 0.0 {
            let (ca, cb) = (na[3 * n + j], nb[3 * n + j]);
            effort += (ca * ca + cb * cb) * (0.5 * t.effort[j]);
        }
    }
    effort *= dt;
    if t.aux.is_some() {
        g[2 * n] += effort;
        D::from(0.0)
    } else {
        effort
    }
}
