//! A known trajectory put on a transcription's nodes: the NLP point whose every field is the
//! trajectory's value at the field's node times (coordinates, velocities, accelerations,
//! controls and contact forces; durations and impulses copied). Used to check the rows on a
//! trajectory known to satisfy the continuous equations (a forward simulation: the rows must
//! then vanish as the mesh is refined, at the transcription's order), and as a start (the
//! thesis's start-up, sect. 2.6: a forward simulation of chosen controls is a feasible
//! movement to start from).

use super::{Controls, Method, Transcription};
use crate::model::Multibody;

/// The state, controls and contact forces of a trajectory at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    pub qddot: Vec<f64>,
    pub controls: Vec<f64>,
    /// Contact forces (ground frame, on the body), one per contact active in the phase, in
    /// the phase's order.
    pub forces: Vec<[f64; 2]>,
}

/// One phase of a known trajectory.
pub struct SampledPhase<'a> {
    pub duration: f64,
    /// Impulses at the phase's start, one per contact the phase initiates (N s).
    pub impulses: Vec<[f64; 2]>,
    /// The trajectory at phase-local time `t` in `[0, duration]` (s).
    pub at: &'a dyn Fn(f64) -> Sample,
}

impl<M: Multibody> Transcription<'_, M> {
    /// The NLP point of the trajectory (see the module docs); no clamping to the bounds, so
    /// that a bound the trajectory crosses shows as a violation.
    pub fn place(&self, phases: &[SampledPhase<'_>]) -> Vec<f64> {
        assert_eq!(
            phases.len(),
            self.phases.len(),
            "place: one trajectory per phase"
        );
        let (n, nc) = (self.n, self.nc);
        let mut x = vec![0.0; self.layout.num_variables()];
        for (ph, tr) in self.phases.iter().zip(phases) {
            let ne = ph.elements();
            let nk = ph.contacts.len();
            x[ph.tau] = tr.duration;
            if let Some(i) = ph.impulse {
                for (c, imp) in tr.impulses.iter().enumerate().take(ph.new_contacts.len()) {
                    x[i + 2 * c] = imp[0];
                    x[i + 2 * c + 1] = imp[1];
                }
            }
            let samples: Vec<Sample> = ph.nodes.iter().map(|s| (tr.at)(s * tr.duration)).collect();
            let put_forces = |x: &mut [f64], at: usize, s: &Sample| {
                assert_eq!(s.forces.len(), nk, "place: forces per active contact");
                for (c, f) in s.forces.iter().enumerate() {
                    x[at + 2 * c] = f[0];
                    x[at + 2 * c + 1] = f[1];
                }
            };
            for (k, s) in samples.iter().enumerate() {
                x[ph.q + k * n..ph.q + (k + 1) * n].copy_from_slice(&s.q);
            }
            match self.method {
                Method::WeakForm { controls, .. } => {
                    x[ph.u0..ph.u0 + n].copy_from_slice(&samples[0].qdot);
                    x[ph.u1..ph.u1 + n].copy_from_slice(&samples[ne].qdot);
                    for e in 0..ne {
                        for side in 0..2 {
                            let s = &samples[e + side];
                            let a = ph.acc + e * 2 * n + side * n;
                            x[a..a + n].copy_from_slice(&s.qddot);
                            if controls == Controls::Discontinuous {
                                let c = ph.ctrl + e * 2 * nc + side * nc;
                                x[c..c + nc].copy_from_slice(&s.controls);
                            }
                        }
                    }
                    for (k, s) in samples.iter().enumerate() {
                        put_forces(&mut x, ph.force + k * 2 * nk, s);
                    }
                    if controls == Controls::Continuous {
                        for (k, s) in samples.iter().enumerate() {
                            x[ph.ctrl + k * nc..ph.ctrl + (k + 1) * nc]
                                .copy_from_slice(&s.controls);
                        }
                    }
                }
                Method::Trapezoidal => {
                    for (k, s) in samples.iter().enumerate() {
                        x[ph.vel + k * n..ph.vel + (k + 1) * n].copy_from_slice(&s.qdot);
                        x[ph.acc + k * n..ph.acc + (k + 1) * n].copy_from_slice(&s.qddot);
                        x[ph.ctrl + k * nc..ph.ctrl + (k + 1) * nc].copy_from_slice(&s.controls);
                        put_forces(&mut x, ph.force + k * 2 * nk, s);
                    }
                }
            }
        }
        x
    }
}
