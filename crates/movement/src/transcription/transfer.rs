//! Moving an NLP point from one mesh to another of the same problem (same phases, contacts and
//! method): the start of a refined solve (mesh refinement) and of a fine solve from a coarse
//! one (the start-up of thesis sect. 2.6: "it is more likely to find a feasible solution with a
//! limited number of elements").
//!
//! Every field keeps its interpolation: coordinates and continuous controls are evaluated as
//! the piecewise-linear functions they are at the new nodes (so are contact forces);
//! discontinuous piecewise-linear fields (weak-form accelerations, discontinuous controls) are evaluated at
//! each new element's two ends from inside that element, so a jump at an old node stays a jump
//! when that node is kept; durations, impulses, boundary velocities and the auxiliary integral
//! variable are copied.

use super::{Controls, Method, Transcription};
use crate::model::Multibody;

/// The old element holding the new element's end at `s`, and the local coordinate in it:
/// `inside_right` picks the element to the right of `s` (for a new element's left end), else
/// the one to its left.
fn locate(nodes: &[f64], s: f64, inside_right: bool) -> (usize, f64) {
    let ne = nodes.len() - 1;
    let e = if inside_right {
        (0..ne).rev().find(|&i| nodes[i] <= s + 1e-12).unwrap_or(0)
    } else {
        (0..ne)
            .find(|&i| nodes[i + 1] >= s - 1e-12)
            .unwrap_or(ne - 1)
    };
    let r = ((s - nodes[e]) / (nodes[e + 1] - nodes[e])).clamp(0.0, 1.0);
    (e, r)
}

/// Linear interpolation of `len` values at `a` and `b` in `x`, into `out`.
fn lerp_into(out: &mut [f64], x: &[f64], a: usize, b: usize, r: f64) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = x[a + i] * (1.0 - r) + x[b + i] * r;
    }
}

impl<M: Multibody> Transcription<'_, M> {
    /// The point of `from` at `x` on this transcription's mesh (see the module docs). Both
    /// must transcribe the same problem up to the meshes, by the same method.
    pub fn transfer(&self, from: &Transcription<'_, M>, x: &[f64]) -> Vec<f64> {
        assert_eq!(
            self.method, from.method,
            "transfer between different methods"
        );
        assert_eq!(self.phases.len(), from.phases.len(), "transfer: phases");
        let (n, nc) = (self.n, self.nc);
        let mut y = vec![0.0; self.layout.num_variables()];
        for (new, old) in self.phases.iter().zip(&from.phases) {
            let nk = new.contacts.len();
            y[new.tau] = x[old.tau];
            if let (Some(a), Some(b)) = (new.impulse, old.impulse) {
                let len = 2 * new.new_contacts.len();
                y[a..a + len].copy_from_slice(&x[b..b + len]);
            }
            // Node fields: coordinates (and, trapezoidal, velocities, accelerations, controls,
            // forces), continuous piecewise linear.
            let node_fields: Vec<(usize, usize, usize)> = match self.method {
                Method::WeakForm { controls, .. } => {
                    let mut f = vec![(new.q, old.q, n), (new.force, old.force, 2 * nk)];
                    if controls == Controls::Continuous {
                        f.push((new.ctrl, old.ctrl, nc));
                    }
                    f
                }
                Method::Trapezoidal => vec![
                    (new.q, old.q, n),
                    (new.vel, old.vel, n),
                    (new.acc, old.acc, n),
                    (new.ctrl, old.ctrl, nc),
                    (new.force, old.force, 2 * nk),
                ],
            };
            for (k, &s) in new.nodes.iter().enumerate() {
                let (e, r) = locate(&old.nodes, s, true);
                for &(ns, os, len) in &node_fields {
                    lerp_into(
                        &mut y[ns + k * len..ns + (k + 1) * len],
                        x,
                        os + e * len,
                        os + (e + 1) * len,
                        r,
                    );
                }
            }
            if let Method::WeakForm { controls, .. } = self.method {
                y[new.u0..new.u0 + n].copy_from_slice(&x[old.u0..old.u0 + n]);
                y[new.u1..new.u1 + n].copy_from_slice(&x[old.u1..old.u1 + n]);
                // Element fields, discontinuous piecewise linear: (start, values per side).
                let mut fields = vec![(new.acc, old.acc, n)];
                if controls == Controls::Discontinuous {
                    fields.push((new.ctrl, old.ctrl, nc));
                }
                for e in 0..new.elements() {
                    for side in 0..2 {
                        let (oe, r) = locate(&old.nodes, new.nodes[e + side], side == 0);
                        for &(ns, os, len) in &fields {
                            let at = ns + e * 2 * len + side * len;
                            lerp_into(
                                &mut y[at..at + len],
                                x,
                                os + oe * 2 * len,
                                os + oe * 2 * len + len,
                                r,
                            );
                        }
                    }
                }
            }
        }
        if let (Some((a, _)), Some((b, _))) = (self.aux, from.aux) {
            y[a] = x[b];
        }
        for j in 0..y.len() {
            y[j] = y[j].clamp(self.x_lower[j], self.x_upper[j]);
        }
        y
    }
}
