//! Step acceptance by a filter (Fletcher & Leyffer, "Nonlinear programming without a penalty
//! function", Math. Prog. 91:239-269, 2002), in the line-search form of IPOPT (Wächter &
//! Biegler, "On the implementation of an interior-point filter line-search algorithm for
//! large-scale nonlinear programming", Math. Prog. 106:25-57, 2006, sect. 2.3; the SQP version
//! of the same rules: Wächter & Biegler, SIAM J. Optim. 16:1-31 and 32-48, 2005).
//!
//! A trial point is judged by the pair `(theta, f)` (scaled l1 constraint violation, scaled
//! objective) instead of one merit value `f + nu theta`, so no penalty weight has to be chosen.
//! The l1 merit charges `nu * theta(x + d)` in full for the second-order growth of the
//! violation over a long step (on the chain swing-up `nu` rose to 5e3 in the second iteration
//! and never fell, and nearly every Newton step that the local model got right was rejected:
//! the Maratos effect); the filter accepts such a step as long as it improves the objective
//! or the violation enough with respect to the current point and to every pair in the filter.
//!
//! The rules (WB 2006 eq. 18-23, with IPOPT's default constants below), for a step `d` with
//! `grad f' d` and trial step length `alpha`:
//! * *switching condition*: `grad f' d < 0` and `alpha (-grad f' d)^s_phi > delta theta^s_theta`;
//!   when it holds and `theta <= theta_min`, the step must satisfy the Armijo condition on `f`
//!   alone, `f(x + alpha d) <= f + eta alpha grad f' d` (an *f-type* step: the filter is not
//!   augmented);
//! * otherwise the step must reduce the violation or the objective by a margin,
//!   `theta+ <= (1 - gamma_theta) theta` or `f+ <= f - gamma_phi theta`, and the filter then
//!   receives `((1 - gamma_theta) theta, f - gamma_phi theta)` (an *h-type* step);
//! * in both cases the trial pair must be acceptable to the filter (not dominated by an entry)
//!   and `theta+ <= theta_max`;
//! * below the step length [`Filter::min_step`] no sufficient decrease can be expected: the
//!   search gives up (the solver then takes a QP step instead of an EQP step, or falls back
//!   to the l1 merit, see `solver.rs`).

/// `gamma_theta`: required relative reduction of the violation (IPOPT default).
pub const GAMMA_THETA: f64 = 1e-5;
/// `gamma_phi`: required reduction of the objective per unit of violation (IPOPT default).
pub const GAMMA_PHI: f64 = 1e-8;
/// `delta` of the switching condition (IPOPT default).
const DELTA: f64 = 1.0;
/// `s_theta` of the switching condition (IPOPT default).
const S_THETA: f64 = 1.1;
/// `s_phi` of the switching condition (IPOPT default).
const S_PHI: f64 = 2.3;
/// `eta_phi`: Armijo constant of f-type steps (IPOPT default).
pub const ETA: f64 = 1e-4;
/// `gamma_alpha`: safety factor of the smallest step length (IPOPT default 0.05).
const GAMMA_ALPHA: f64 = 0.05;
/// `theta_max = THETA_MAX_FACTOR max(1, theta_0)` (IPOPT default 1e4).
const THETA_MAX_FACTOR: f64 = 1e4;
/// `theta_min = THETA_MIN_FACTOR max(1, theta_0)` (IPOPT default 1e-4).
const THETA_MIN_FACTOR: f64 = 1e-4;
/// Second-order corrections go on while each reduces the violation by this factor (IPOPT
/// `kappa_soc`).
pub const KAPPA_SOC: f64 = 0.99;
/// Most second-order corrections per step (IPOPT `max_soc`).
pub const MAX_SOC: usize = 4;

/// How a trial point was accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Acceptance {
    /// Armijo decrease of the objective under the switching condition: filter unchanged.
    Objective,
    /// Sufficient decrease of the violation or the objective: the filter is augmented.
    Violation,
}

/// The filter: pairs `(theta, f)` that later iterates must not be dominated by.
#[derive(Debug, Clone)]
pub struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
}

impl Filter {
    /// An empty filter for a solve whose start point has violation `theta0`.
    pub fn new(theta0: f64) -> Self {
        let scale = theta0.max(1.0);
        Filter {
            entries: Vec::new(),
            theta_max: THETA_MAX_FACTOR * scale,
            theta_min: THETA_MIN_FACTOR * scale,
        }
    }

    /// Number of entries (for the log).
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Whether `(theta, f)` is acceptable: below `theta_max` and not dominated by any entry.
    pub fn acceptable(&self, theta: f64, f: f64) -> bool {
        theta.is_finite()
            && f.is_finite()
            && theta <= self.theta_max
            && self.entries.iter().all(|&(t, g)| theta < t || f < g)
    }

    /// Adds the margin pair of the point `(theta, f)` (WB 2006 eq. 22) and removes the entries
    /// it dominates.
    pub fn augment(&mut self, theta: f64, f: f64) {
        let (t, g) = ((1.0 - GAMMA_THETA) * theta, f - GAMMA_PHI * theta);
        self.entries.retain(|&(te, ge)| te < t || ge < g);
        self.entries.push((t, g));
    }

    /// The switching condition (WB 2006 eq. 19): the step promises a decrease of `f` that
    /// dominates the violation, so the objective alone is judged.
    fn switching(grad_d: f64, alpha: f64, theta: f64) -> bool {
        grad_d < 0.0 && alpha * (-grad_d).powf(S_PHI) > DELTA * theta.powf(S_THETA)
    }

    /// Whether the trial point `(theta_t, f_t)` at step length `alpha` is accepted from the
    /// current point `(theta, f)` with directional derivative `grad_d = grad f' d`, and how.
    pub fn test(
        &self,
        theta: f64,
        f: f64,
        grad_d: f64,
        alpha: f64,
        theta_t: f64,
        f_t: f64,
    ) -> Option<Acceptance> {
        if !self.acceptable(theta_t, f_t) {
            return None;
        }
        if theta <= self.theta_min && Self::switching(grad_d, alpha, theta) {
            return (f_t <= f + ETA * alpha * grad_d).then_some(Acceptance::Objective);
        }
        (theta_t <= (1.0 - GAMMA_THETA) * theta || f_t <= f - GAMMA_PHI * theta)
            .then_some(Acceptance::Violation)
    }

    /// The step length below which the search gives up (WB 2006 eq. 23).
    pub fn min_step(&self, grad_d: f64, theta: f64) -> f64 {
        let bound = if grad_d < 0.0 && theta <= self.theta_min {
            GAMMA_THETA
                .min(GAMMA_PHI * theta / -grad_d)
                .min(DELTA * theta.powf(S_THETA) / (-grad_d).powf(S_PHI))
        } else if grad_d < 0.0 {
            GAMMA_THETA.min(GAMMA_PHI * theta / -grad_d)
        } else {
            GAMMA_THETA
        };
        GAMMA_ALPHA * bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_dominated_by_an_entry_is_refused_and_one_better_in_either_measure_is_not() {
        let mut filter = Filter::new(1.0);
        filter.augment(1.0, 5.0);
        let (t, g) = ((1.0 - GAMMA_THETA) * 1.0, 5.0 - GAMMA_PHI);
        assert!(!filter.acceptable(t, g));
        assert!(!filter.acceptable(2.0, 6.0));
        assert!(filter.acceptable(0.5 * t, 100.0));
        assert!(filter.acceptable(100.0, g - 1.0));
        assert!(!filter.acceptable(1e5, -1e9), "beyond theta_max");
        // A new entry that dominates the old one replaces it.
        filter.augment(0.1, 1.0);
        assert_eq!(filter.len(), 1);
        assert!(!filter.acceptable(0.5, 4.0));
        assert!(filter.acceptable(0.05, 4.0));
        assert!(filter.acceptable(0.5, 0.5));
    }

    #[test]
    fn a_feasible_descent_step_is_judged_by_armijo_alone() {
        let filter = Filter::new(1.0);
        // theta = 0: the switching condition holds for any descent direction.
        assert_eq!(
            filter.test(0.0, 1.0, -1.0, 1.0, 0.0, 1.0 - 2.0 * ETA),
            Some(Acceptance::Objective)
        );
        assert_eq!(filter.test(0.0, 1.0, -1.0, 1.0, 0.0, 1.0 - 0.5 * ETA), None);
        // Infeasible: a violation decrease is enough, and augments the filter.
        assert_eq!(
            filter.test(1.0, 1.0, 1.0, 1.0, 0.5, 2.0),
            Some(Acceptance::Violation)
        );
        assert_eq!(filter.test(1.0, 1.0, 1.0, 1.0, 1.0, 2.0), None);
    }
}
