//! Smooth maximum-moment curves of the 16 muscle groups of one leg: the 15 of Table 2.1 of the
//! thesis with the peronei taken out of group 3 as group 16 (issue 11 item 2).
//!
//! Source: `data/group_moment_curves.csv` and `data/biarticular_knee_dependence.csv`, derived from
//! gait2392 (Delp et al. 1990; see `data/README.md`): for each group and each coordinate it
//! crosses, the force-length-scaled maximum isometric moment at full activation
//! (`max_moment_fl_Nm`) on a 5 deg grid, the other coordinates at zero.
//!
//! Group 3 of the thesis ("other plantarflexors") serves opposite functions at the subtalar
//! joint: soleus, tibialis posterior and the long toe flexors invert, peroneus brevis and longus
//! evert, and the group's net subtalar moment (+15 N m at 0 deg) is the small difference of the
//! two (+51 and -36 N m). One activation for both would let the model evert and invert with the
//! same muscles, and an eversion weakness could not be given. The peronei are therefore their own
//! group 16, and group 3 keeps the rest (`data/peronei_split_moment_curves.csv`, made from the
//! same gait2392 muscles by `data/scripts/peronei_split.py`; `tests/peronei_data.rs` checks that
//! the two parts add up to the thesis's group 3 at every grid angle). The public key of group 3
//! stays `3_other_plantarflexors` (it is still the plantarflexors other than the gastrocnemius,
//! now without the peronei).
//!
//! The tabulated curves have kinks where via points switch (data README, "Cautions"), and the
//! SQP solver needs continuous first and second derivatives. Each curve is therefore replaced by
//! its least-squares polynomial in the normalized angle `u = (q - mid) / half` on the tabulated
//! range (a smooth global fit that irons out the 1-3.5 cm moment-arm jumps without following
//! them). The iliopsoas hip-flexion points above 90 deg are left out of its fit (path artefact).
//!
//! Biarticular coupling (thesis sect. 2.1.2): for the hamstrings (hip flexion <-> knee), rectus
//! femoris (hip flexion <-> knee) and gastrocnemius (ankle <-> knee) the moment about one joint
//! is a tensor-product polynomial of both angles, fitted to the biarticular table (moment about
//! the main joint over its grid, at 4-5 angles of the other joint).

use nalgebra::{DMatrix, DVector};
use num_dual::DualNum;
use std::sync::OnceLock;

const CURVES_CSV: &str = include_str!("../data/group_moment_curves.csv");
const BIART_CSV: &str = include_str!("../data/biarticular_knee_dependence.csv");
const PERONEI_CSV: &str = include_str!("../data/peronei_split_moment_curves.csv");

/// Number of muscle groups of one leg (the 15 of thesis Table 2.1, group 3 split into group 3
/// without the peronei and the peronei as group 16). Every per-group array and offset uses it.
pub const N_GROUPS: usize = 16;

/// Index (0-based) of the peronei, group 16.
pub const PERONEI: usize = 15;

/// Names of the groups as they appear in the data (index 0 = group 1): groups 3 and 16 are read
/// from `data/peronei_split_moment_curves.csv`, the others from `data/group_moment_curves.csv`.
pub const GROUP_NAMES: [&str; N_GROUPS] = [
    "1_dorsiflexors",
    "2_gastrocnemius",
    "3a_plantarflexors_without_peronei",
    "4_hamstrings_biart",
    "5_glut_max23",
    "6_rect_fem",
    "7_vasti",
    "8_adductors",
    "9_gmed1_gmin1_sar_tfl",
    "10_add_mag",
    "11_gmed3_gmax1_gmin3",
    "12_gmed2_gmin2_peri",
    "13_quadfem_gem",
    "14_bifemsh",
    "15_iliopsoas",
    "16_peronei",
];

/// Public names of the groups in results (`<name>_r`, `<name>_l`).
pub const GROUP_KEYS: [&str; N_GROUPS] = [
    "1_dorsiflexors",
    "2_gastrocnemius",
    "3_other_plantarflexors",
    "4_hamstrings",
    "5_glut_max23",
    "6_rect_fem",
    "7_vasti",
    "8_adductors",
    "9_gmed1_gmin1_sar_tfl",
    "10_add_mag",
    "11_gmed3_gmax1_gmin3",
    "12_gmed2_gmin2_peri",
    "13_quadfem_gem",
    "14_bifemsh",
    "15_iliopsoas",
    "16_peronei",
];

/// The table a group's curves come from (groups 3 and 16: the peronei split).
fn curves_csv(group: usize) -> &'static str {
    if group == 2 || group == PERONEI {
        PERONEI_CSV
    } else {
        CURVES_CSV
    }
}

/// The six coordinates of one leg, in model order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LegCoord {
    HipFlexion = 0,
    HipAdduction = 1,
    HipRotation = 2,
    Knee = 3,
    Ankle = 4,
    Subtalar = 5,
}

impl LegCoord {
    pub const ALL: [LegCoord; 6] = [
        LegCoord::HipFlexion,
        LegCoord::HipAdduction,
        LegCoord::HipRotation,
        LegCoord::Knee,
        LegCoord::Ankle,
        LegCoord::Subtalar,
    ];
    /// The coordinate name without side suffix, as in the data files.
    pub fn data_name(&self) -> &'static str {
        match self {
            LegCoord::HipFlexion => "hip_flexion",
            LegCoord::HipAdduction => "hip_adduction",
            LegCoord::HipRotation => "hip_rotation",
            LegCoord::Knee => "knee_angle",
            LegCoord::Ankle => "ankle_angle",
            LegCoord::Subtalar => "subtalar_angle",
        }
    }
}

/// A polynomial in the normalized angle `u = (q - mid) / half` (q in radians).
#[derive(Debug, Clone)]
pub struct Poly1 {
    pub mid: f64,
    pub half: f64,
    /// Monomial coefficients in `u`, lowest first.
    pub coef: Vec<f64>,
    /// Tabulated range (rad).
    pub range: (f64, f64),
    /// Root-mean-square fit residual, N m.
    pub rms: f64,
    /// Largest tabulated |moment|, N m.
    pub peak: f64,
}

fn horner<D: DualNum<Primitive = f64> + Copy>(coef: &[f64], u: D) -> D {
    let mut acc = D::from(0.0);
    for &c in coef.iter().rev() {
        acc = acc * u + c;
    }
    acc
}

impl Poly1 {
    pub fn eval<D: DualNum<Primitive = f64> + Copy>(&self, q: D) -> D {
        horner(&self.coef, (q - self.mid) / self.half)
    }
}

/// A tensor-product polynomial of the main angle and the other joint's angle.
#[derive(Debug, Clone)]
pub struct Poly2 {
    pub main: (f64, f64),
    pub other: (f64, f64),
    /// `coef[i][j]` multiplies `u^i v^j`.
    pub coef: Vec<Vec<f64>>,
    pub rms: f64,
    pub peak: f64,
}

impl Poly2 {
    pub fn eval<D: DualNum<Primitive = f64> + Copy>(&self, q: D, q_other: D) -> D {
        let u = (q - self.main.0) / self.main.1;
        let v = (q_other - self.other.0) / self.other.1;
        let mut acc = D::from(0.0);
        for row in self.coef.iter().rev() {
            acc = acc * u + horner(row, v);
        }
        acc
    }
}

/// One smooth maximum-moment curve `T_gj`.
#[derive(Debug, Clone)]
pub enum Curve {
    Single(Poly1),
    /// Depends on the angle of `other` too (biarticular coupling).
    Coupled {
        other: LegCoord,
        poly: Poly2,
    },
}

/// The curve of group `group` (0-based) about coordinate `coord`.
#[derive(Debug, Clone)]
pub struct GroupCurve {
    pub group: usize,
    pub coord: LegCoord,
    pub curve: Curve,
}

impl GroupCurve {
    /// Maximum moment (N m, gait2392 size) at the leg angles `q` (radians, model order).
    pub fn eval<D: DualNum<Primitive = f64> + Copy>(&self, q_main: D, q_other: D) -> D {
        match &self.curve {
            Curve::Single(p) => p.eval(q_main),
            Curve::Coupled { poly, .. } => poly.eval(q_main, q_other),
        }
    }
    /// The sign (+1 or -1) of the curve's mean moment over its tabulated main range (the other
    /// coordinate at zero): which direction the group acts about this coordinate.
    pub fn sign(&self) -> f64 {
        let (lo, hi) = match &self.curve {
            Curve::Single(p) => p.range,
            Curve::Coupled { poly, .. } => (poly.main.0 - poly.main.1, poly.main.0 + poly.main.1),
        };
        let mean: f64 = (0..=20)
            .map(|k| self.eval(lo + (hi - lo) * k as f64 / 20.0, 0.0))
            .sum::<f64>();
        if mean >= 0.0 { 1.0 } else { -1.0 }
    }
    /// The coupled coordinate, if any.
    pub fn other(&self) -> Option<LegCoord> {
        match &self.curve {
            Curve::Single(_) => None,
            Curve::Coupled { other, .. } => Some(*other),
        }
    }
}

fn lstsq(a: DMatrix<f64>, b: DVector<f64>) -> DVector<f64> {
    let svd = a.svd(true, true);
    svd.solve(&b, 1e-12)
        .expect("SVD solve of a least-squares fit")
}

fn degree_for(points: usize) -> usize {
    // Smooth enough to pass over via-point kinks, flexible enough for the curve shape.
    match points {
        0..=9 => 3,
        10..=15 => 4,
        16..=20 => 5,
        _ => 6,
    }
}

fn fit1(angles_deg: &[f64], values: &[f64]) -> Poly1 {
    let q: Vec<f64> = angles_deg.iter().map(|a| a.to_radians()).collect();
    let (lo, hi) = (
        q.iter().cloned().fold(f64::INFINITY, f64::min),
        q.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let (mid, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    let deg = degree_for(q.len());
    let a = DMatrix::from_fn(q.len(), deg + 1, |i, j| {
        ((q[i] - mid) / half).powi(j as i32)
    });
    let b = DVector::from_column_slice(values);
    let c = lstsq(a.clone(), b.clone());
    let r = &a * &c - b;
    Poly1 {
        mid,
        half,
        coef: c.as_slice().to_vec(),
        range: (lo, hi),
        rms: (r.norm_squared() / q.len() as f64).sqrt(),
        peak: values.iter().fold(0.0f64, |m, v| m.max(v.abs())),
    }
}

fn fit2(main_deg: &[f64], other_deg: &[f64], values: &[f64]) -> Poly2 {
    let qm: Vec<f64> = main_deg.iter().map(|a| a.to_radians()).collect();
    let qo: Vec<f64> = other_deg.iter().map(|a| a.to_radians()).collect();
    let span = |v: &[f64]| {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        ((lo + hi) / 2.0, (hi - lo) / 2.0)
    };
    let (main, other) = (span(&qm), span(&qo));
    let mut distinct: Vec<f64> = other_deg.to_vec();
    distinct.sort_by(|a, b| a.partial_cmp(b).unwrap());
    distinct.dedup();
    let du = degree_for(qm.len() / distinct.len().max(1));
    let dv = (distinct.len() - 1).min(2);
    let nc = (du + 1) * (dv + 1);
    let a = DMatrix::from_fn(qm.len(), nc, |r, k| {
        let (i, j) = (k / (dv + 1), k % (dv + 1));
        ((qm[r] - main.0) / main.1).powi(i as i32) * ((qo[r] - other.0) / other.1).powi(j as i32)
    });
    let b = DVector::from_column_slice(values);
    let c = lstsq(a.clone(), b.clone());
    let r = &a * &c - b;
    let coef = (0..=du)
        .map(|i| (0..=dv).map(|j| c[i * (dv + 1) + j]).collect())
        .collect();
    Poly2 {
        main,
        other,
        coef,
        rms: (r.norm_squared() / qm.len() as f64).sqrt(),
        peak: values.iter().fold(0.0f64, |m, v| m.max(v.abs())),
    }
}

/// The tabulated points of one (group, coordinate) curve: (angles deg, moments N m).
pub fn table_1d(group: usize, coord: LegCoord) -> (Vec<f64>, Vec<f64>) {
    let mut angles = Vec::new();
    let mut values = Vec::new();
    for line in curves_csv(group).lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 6 || f[0] != GROUP_NAMES[group] || f[1] != coord.data_name() {
            continue;
        }
        let angle: f64 = f[2].parse().expect("angle in a group curve table");
        if group == 14 && coord == LegCoord::HipFlexion && angle > 90.0 {
            continue; // iliopsoas path artefact above 90 deg (data README)
        }
        angles.push(angle);
        values.push(
            f[5].parse()
                .expect("max_moment_fl_Nm in a group curve table"),
        );
    }
    (angles, values)
}

/// The biarticular table of (group, main coordinate): (main deg, other deg, moment N m).
pub fn table_2d(group: usize, coord: LegCoord, other: LegCoord) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut m, mut o, mut v) = (Vec::new(), Vec::new(), Vec::new());
    for line in BIART_CSV.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 8
            || f[0] != GROUP_NAMES[group]
            || f[1] != coord.data_name()
            || f[3] != other.data_name()
        {
            continue;
        }
        m.push(
            f[2].parse()
                .expect("angle in biarticular_knee_dependence.csv"),
        );
        o.push(
            f[4].parse()
                .expect("other angle in biarticular_knee_dependence.csv"),
        );
        v.push(
            f[7].parse()
                .expect("max_moment_fl_Nm in biarticular_knee_dependence.csv"),
        );
    }
    (m, o, v)
}

/// The biarticular couplings modelled: (group index, main coordinate, other coordinate).
pub const COUPLINGS: [(usize, LegCoord, LegCoord); 6] = [
    (1, LegCoord::Ankle, LegCoord::Knee),
    (1, LegCoord::Knee, LegCoord::Ankle),
    (3, LegCoord::HipFlexion, LegCoord::Knee),
    (3, LegCoord::Knee, LegCoord::HipFlexion),
    (5, LegCoord::HipFlexion, LegCoord::Knee),
    (5, LegCoord::Knee, LegCoord::HipFlexion),
];

fn build() -> Vec<GroupCurve> {
    let mut out = Vec::new();
    for group in 0..N_GROUPS {
        for coord in LegCoord::ALL {
            let coupling = COUPLINGS
                .iter()
                .find(|(g, c, _)| *g == group && *c == coord);
            if let Some(&(_, _, other)) = coupling {
                let (m, o, v) = table_2d(group, coord, other);
                assert!(
                    !m.is_empty(),
                    "biarticular data of {} {:?}",
                    GROUP_NAMES[group],
                    coord
                );
                out.push(GroupCurve {
                    group,
                    coord,
                    curve: Curve::Coupled {
                        other,
                        poly: fit2(&m, &o, &v),
                    },
                });
            } else {
                let (a, v) = table_1d(group, coord);
                if a.is_empty() {
                    continue;
                }
                out.push(GroupCurve {
                    group,
                    coord,
                    curve: Curve::Single(fit1(&a, &v)),
                });
            }
        }
    }
    out
}

/// All smooth curves (built once from the embedded tables).
pub fn curves() -> &'static [GroupCurve] {
    static CURVES: OnceLock<Vec<GroupCurve>> = OnceLock::new();
    CURVES.get_or_init(build)
}

/// The gait2392-sized maximum moment of group `group` (0-based) about `coord` at the leg angles
/// `q` (radians, [`LegCoord`] order); zero if the group does not cross `coord`.
pub fn max_moment(group: usize, coord: LegCoord, q: &[f64; 6]) -> f64 {
    curves()
        .iter()
        .find(|c| c.group == group && c.coord == coord)
        .map(|c| {
            c.eval(
                q[coord as usize],
                c.other().map(|o| q[o as usize]).unwrap_or(0.0),
            )
        })
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_group_has_curves_and_fits_are_close() {
        let cs = curves();
        for g in 0..N_GROUPS {
            assert!(cs.iter().any(|c| c.group == g), "group {}", g + 1);
        }
        for c in cs {
            let (rms, peak) = match &c.curve {
                Curve::Single(p) => (p.rms, p.peak),
                Curve::Coupled { poly, .. } => (poly.rms, poly.peak),
            };
            // Smoothing, not interpolation: within 6 % of the curve's peak (or 1.5 N m for the
            // tiny curves), so the kinks are ironed out but the shape is kept.
            assert!(
                rms <= (0.06 * peak).max(1.5),
                "{} {:?}: rms {rms} peak {peak}",
                GROUP_NAMES[c.group],
                c.coord
            );
        }
    }

    #[test]
    fn fit_reproduces_tabulated_values_at_standing_angles() {
        // Soleus group at neutral ankle: table -160 N m with the peronei (group_peak_summary
        // at0_FL), -150.2 without them; the peronei plantarflex with -9.7 and evert with -35.9.
        let q = [0.0; 6];
        let t = max_moment(2, LegCoord::Ankle, &q);
        assert!((t + 150.2).abs() < 10.0, "{t}");
        let p = max_moment(PERONEI, LegCoord::Ankle, &q);
        assert!((p + 9.7).abs() < 2.0, "{p}");
        assert!((t + p + 160.0).abs() < 10.0, "{t} + {p}");
        let e = max_moment(PERONEI, LegCoord::Subtalar, &q);
        assert!((e + 35.9).abs() < 3.0, "{e}");
        assert!(
            max_moment(2, LegCoord::Subtalar, &q) > 40.0,
            "the rest of group 3 inverts"
        );
        // Vasti at full extension: about 120 N m (at0_FL).
        let t = max_moment(6, LegCoord::Knee, &q);
        assert!((t - 120.0).abs() < 15.0, "{t}");
        // Gluteus medius (group 12) abducts (negative hip_adduction moment).
        assert!(max_moment(11, LegCoord::HipAdduction, &q) < -30.0);
    }

    #[test]
    fn biarticular_coupling_follows_the_other_joint() {
        // Gastrocnemius plantarflexion moment falls as the knee flexes (slack muscle).
        let straight = max_moment(1, LegCoord::Ankle, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let flexed = max_moment(
            1,
            LegCoord::Ankle,
            &[0.0, 0.0, 0.0, (-60f64).to_radians(), 0.0, 0.0],
        );
        assert!(
            straight < 0.0 && flexed > straight * 0.8,
            "{straight} {flexed}"
        );
        // Against the table directly: at other = 0 the coupled fit matches the 1D table.
        let (a, v) = table_1d(3, LegCoord::HipFlexion);
        for (ai, vi) in a.iter().zip(&v) {
            if (0.0..=60.0).contains(ai) {
                let mut q = [0.0; 6];
                q[0] = ai.to_radians();
                let t = max_moment(3, LegCoord::HipFlexion, &q);
                assert!(
                    (t - vi).abs() < 0.08 * 160.0,
                    "hamstrings hip {ai}: {t} vs {vi}"
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        use num_dual::Dual64;
        for c in curves() {
            let (q0, o0) = (0.1, -0.2);
            let d = c.eval(Dual64::from(q0).derivative(), Dual64::from(o0));
            let h = 1e-6;
            let fd = (c.eval(q0 + h, o0) - c.eval(q0 - h, o0)) / (2.0 * h);
            assert!(
                (d.eps - fd).abs() <= 1e-5 * (1.0 + fd.abs()),
                "{:?}",
                c.coord
            );
        }
    }
}
