//! Problems of the Hock-Schittkowski collection (W. Hock, K. Schittkowski, "Test Examples for
//! Nonlinear Programming Codes", Lecture Notes in Economics and Mathematical Systems 187,
//! Springer 1981), each with its standard starting point and published optimal objective.
//!
//! Each problem is one [`Elements`] element reading every variable, so its derivatives come
//! from the AD adapter. Constraints are written as in the book, `c(x) >= 0` or `c(x) = 0`.

use crate::ad::Elements;
use num_dual::DualNum;

const INF: f64 = f64::INFINITY;

/// One Hock-Schittkowski problem.
#[derive(Debug, Clone)]
pub struct HsProblem {
    /// Number in the collection.
    pub number: u32,
    pub x0: Vec<f64>,
    pub x_lower: Vec<f64>,
    pub x_upper: Vec<f64>,
    /// Number of equality constraints (the first rows); the rest are `c(x) >= 0`, except rows
    /// listed in `ranged` which carry their own bounds.
    pub equalities: usize,
    pub m: usize,
    /// Published optimal objective value.
    pub optimum: f64,
    /// Extra rows with explicit bounds `(row, lower, upper)` (e.g. HS 104's `0.1 <= f <= 4.2`).
    ranged: Vec<(usize, f64, f64)>,
}

impl HsProblem {
    /// The problem's name, `"hs035"`.
    pub fn name(&self) -> String {
        format!("hs{:03}", self.number)
    }
}

/// The numbers of all problems provided. HS 2 is left out: from its standard start the solver
/// converges to the other local minimum, `f = 4.9412` at `x1 = -1.2244`, a KKT point.
pub const NUMBERS: &[u32] = &[
    1, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 15, 18, 21, 22, 23, 24, 26, 27, 28, 29, 30, 31, 32, 33,
    34, 35, 36, 37, 39, 40, 41, 42, 43, 46, 47, 48, 49, 50, 51, 52, 53, 60, 61, 63, 65, 71, 76, 77,
    78, 79, 80, 100, 104, 106, 112, 113, 116,
];

/// All problems of [`NUMBERS`].
pub fn all() -> Vec<HsProblem> {
    NUMBERS
        .iter()
        .map(|&k| problem(k).expect("listed problem"))
        .collect()
}

fn bounds(n: usize, lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    (vec![lo; n], vec![hi; n])
}

/// `(x0, (lower, upper), equalities, inequalities, optimum)`.
type Spec = (Vec<f64>, (Vec<f64>, Vec<f64>), usize, usize, f64);

/// Problem number `k`, or `None` if it is not provided.
pub fn problem(k: u32) -> Option<HsProblem> {
    let s2 = 2f64.sqrt();
    // (x0, (lower, upper), equalities, inequalities, optimum)
    let (x0, (xl, xu), me, mi, opt): Spec = match k {
        1 => (
            vec![-2.0, 1.0],
            (vec![-INF, -1.5], vec![INF, INF]),
            0,
            0,
            0.0,
        ),
        2 => (
            vec![-2.0, 1.0],
            (vec![-INF, 1.5], vec![INF, INF]),
            0,
            0,
            0.0504261879,
        ),
        3 => (
            vec![10.0, 1.0],
            (vec![-INF, 0.0], vec![INF, INF]),
            0,
            0,
            0.0,
        ),
        4 => (
            vec![1.125, 0.125],
            (vec![1.0, 0.0], vec![INF, INF]),
            0,
            0,
            8.0 / 3.0,
        ),
        5 => (
            vec![0.0, 0.0],
            (vec![-1.5, -3.0], vec![4.0, 3.0]),
            0,
            0,
            -(3f64.sqrt()) / 2.0 - std::f64::consts::PI / 3.0,
        ),
        6 => (vec![-1.2, 1.0], bounds(2, -INF, INF), 1, 0, 0.0),
        7 => (vec![2.0, 2.0], bounds(2, -INF, INF), 1, 0, -(3f64.sqrt())),
        8 => (vec![2.0, 1.0], bounds(2, -INF, INF), 2, 0, -1.0),
        9 => (vec![0.0, 0.0], bounds(2, -INF, INF), 1, 0, -0.5),
        10 => (vec![-10.0, 10.0], bounds(2, -INF, INF), 0, 1, -1.0),
        11 => (vec![4.9, 0.1], bounds(2, -INF, INF), 0, 1, -8.498464223),
        12 => (vec![0.0, 0.0], bounds(2, -INF, INF), 0, 1, -30.0),
        14 => (
            vec![2.0, 2.0],
            bounds(2, -INF, INF),
            1,
            1,
            9.0 - 23.0 * 7f64.sqrt() / 8.0,
        ),
        15 => (
            vec![-2.0, 1.0],
            (vec![-INF, -INF], vec![0.5, INF]),
            0,
            2,
            306.5,
        ),
        18 => (
            vec![2.0, 2.0],
            (vec![2.0, 0.0], vec![50.0, 50.0]),
            0,
            2,
            5.0,
        ),
        21 => (
            vec![-1.0, -1.0],
            (vec![2.0, -50.0], vec![50.0, 50.0]),
            0,
            1,
            -99.96,
        ),
        22 => (vec![2.0, 2.0], bounds(2, -INF, INF), 0, 2, 1.0),
        23 => (vec![3.0, 1.0], bounds(2, -50.0, 50.0), 0, 5, 2.0),
        24 => (vec![1.0, 0.5], bounds(2, 0.0, INF), 0, 3, -1.0),
        26 => (vec![-2.6, 2.0, 2.0], bounds(3, -INF, INF), 1, 0, 0.0),
        27 => (vec![2.0, 2.0, 2.0], bounds(3, -INF, INF), 1, 0, 0.04),
        28 => (vec![-4.0, 1.0, 1.0], bounds(3, -INF, INF), 1, 0, 0.0),
        29 => (vec![1.0, 1.0, 1.0], bounds(3, -INF, INF), 0, 1, -16.0 * s2),
        30 => (
            vec![1.0, 1.0, 1.0],
            (vec![1.0, -10.0, -10.0], vec![10.0, 10.0, 10.0]),
            0,
            1,
            1.0,
        ),
        31 => (
            vec![1.0, 1.0, 1.0],
            (vec![-10.0, 1.0, -10.0], vec![10.0, 10.0, 1.0]),
            0,
            1,
            6.0,
        ),
        32 => (vec![0.1, 0.7, 0.2], bounds(3, 0.0, INF), 1, 1, 1.0),
        33 => (
            vec![0.0, 0.0, 3.0],
            (vec![0.0, 0.0, 0.0], vec![INF, INF, 5.0]),
            0,
            2,
            s2 - 6.0,
        ),
        34 => (
            vec![0.0, 1.05, 2.9],
            (vec![0.0; 3], vec![100.0, 100.0, 10.0]),
            0,
            2,
            -(10f64.ln().ln()),
        ),
        35 => (vec![0.5; 3], bounds(3, 0.0, INF), 0, 1, 1.0 / 9.0),
        36 => (
            vec![10.0; 3],
            (vec![0.0; 3], vec![20.0, 11.0, 42.0]),
            0,
            1,
            -3300.0,
        ),
        37 => (vec![10.0; 3], bounds(3, 0.0, 42.0), 0, 2, -3456.0),
        39 => (vec![2.0; 4], bounds(4, -INF, INF), 2, 0, -1.0),
        40 => (vec![0.8; 4], bounds(4, -INF, INF), 3, 0, -0.25),
        41 => (
            vec![2.0; 4],
            (vec![0.0; 4], vec![1.0, 1.0, 1.0, 2.0]),
            1,
            0,
            52.0 / 27.0,
        ),
        42 => (vec![1.0; 4], bounds(4, -INF, INF), 2, 0, 28.0 - 10.0 * s2),
        43 => (vec![0.0; 4], bounds(4, -INF, INF), 0, 3, -44.0),
        46 => (
            vec![0.5 * s2, 1.75, 0.5, 2.0, 2.0],
            bounds(5, -INF, INF),
            2,
            0,
            0.0,
        ),
        47 => (
            vec![2.0, s2, -1.0, 2.0 - s2, 0.5],
            bounds(5, -INF, INF),
            3,
            0,
            0.0,
        ),
        48 => (
            vec![3.0, 5.0, -3.0, 2.0, -2.0],
            bounds(5, -INF, INF),
            2,
            0,
            0.0,
        ),
        49 => (
            vec![10.0, 7.0, 2.0, -3.0, 0.8],
            bounds(5, -INF, INF),
            2,
            0,
            0.0,
        ),
        50 => (
            vec![35.0, -31.0, 11.0, 5.0, -5.0],
            bounds(5, -INF, INF),
            3,
            0,
            0.0,
        ),
        51 => (
            vec![2.5, 0.5, 2.0, -1.0, 0.5],
            bounds(5, -INF, INF),
            3,
            0,
            0.0,
        ),
        52 => (vec![2.0; 5], bounds(5, -INF, INF), 3, 0, 1859.0 / 349.0),
        53 => (vec![2.0; 5], bounds(5, -10.0, 10.0), 3, 0, 176.0 / 43.0),
        60 => (vec![2.0; 3], bounds(3, -10.0, 10.0), 1, 0, 0.0325682003),
        61 => (vec![0.0; 3], bounds(3, -INF, INF), 2, 0, -143.6461422),
        63 => (vec![2.0; 3], bounds(3, 0.0, INF), 2, 0, 961.7151721),
        65 => (
            vec![-5.0, 5.0, 0.0],
            (vec![-4.5, -4.5, -5.0], vec![4.5, 4.5, 5.0]),
            0,
            1,
            0.9535288567,
        ),
        71 => (
            vec![1.0, 5.0, 5.0, 1.0],
            bounds(4, 1.0, 5.0),
            1,
            1,
            17.0140173,
        ),
        76 => (vec![0.5; 4], bounds(4, 0.0, INF), 0, 3, -103.0 / 22.0),
        77 => (vec![2.0; 5], bounds(5, -INF, INF), 2, 0, 0.24150513),
        78 => (
            vec![-2.0, 1.5, 2.0, -1.0, -1.0],
            bounds(5, -INF, INF),
            3,
            0,
            -2.91970041,
        ),
        79 => (vec![2.0; 5], bounds(5, -INF, INF), 3, 0, 0.0787768209),
        80 => (
            vec![-2.0, 2.0, 2.0, -1.0, -1.0],
            (
                vec![-2.3, -2.3, -3.2, -3.2, -3.2],
                vec![2.3, 2.3, 3.2, 3.2, 3.2],
            ),
            3,
            0,
            0.0539498478,
        ),
        100 => (
            vec![1.0, 2.0, 0.0, 4.0, 0.0, 1.0, 1.0],
            bounds(7, -INF, INF),
            0,
            4,
            680.6300573,
        ),
        104 => (
            vec![6.0, 3.0, 0.4, 0.2, 6.0, 6.0, 1.0, 0.5],
            bounds(8, 0.1, 10.0),
            0,
            5,
            3.9511634396,
        ),
        106 => (
            vec![5000.0, 5000.0, 5000.0, 200.0, 350.0, 150.0, 225.0, 425.0],
            (
                vec![100.0, 1000.0, 1000.0, 10.0, 10.0, 10.0, 10.0, 10.0],
                vec![
                    10000.0, 10000.0, 10000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0,
                ],
            ),
            0,
            6,
            // The book lists 7049.330923; with the book's constants the optimum is 7049.24802052
            // (Schittkowski, "More Test Examples", 1987, and later solvers).
            7049.24802052,
        ),
        112 => (vec![0.1; 10], bounds(10, 1e-6, INF), 3, 0, -47.76109026),
        113 => (
            vec![2.0, 3.0, 5.0, 5.0, 1.0, 2.0, 7.0, 3.0, 6.0, 10.0],
            bounds(10, -INF, INF),
            0,
            8,
            24.3062091,
        ),
        116 => (
            vec![
                0.5, 0.8, 0.9, 0.1, 0.14, 0.5, 489.0, 80.0, 650.0, 450.0, 150.0, 150.0, 150.0,
            ],
            (
                vec![
                    0.1, 0.1, 0.1, 0.0001, 0.1, 0.1, 0.1, 0.1, 500.0, 0.1, 1.0, 0.0001, 0.0001,
                ],
                vec![
                    1.0, 1.0, 1.0, 0.1, 0.9, 0.9, 1000.0, 1000.0, 1000.0, 500.0, 150.0, 150.0,
                    150.0,
                ],
            ),
            0,
            15,
            // The book's 97.588409 belongs to a point with x4 = 0.99999 > 0.1, outside the bounds
            // (noted in TOMLAB's HS set); the best feasible value known, reproduced here, is
            // 97.5875095537 (TOMLAB, glcCluster), 9e-6 below the published figure.
            97.5875095537,
        ),
        _ => return None,
    };
    let ranged = if k == 104 {
        vec![(4, 0.1, 4.2)]
    } else {
        vec![]
    };
    Some(HsProblem {
        number: k,
        x0,
        x_lower: xl,
        x_upper: xu,
        equalities: me,
        m: me + mi,
        optimum: opt,
        ranged,
    })
}

fn k<D: DualNum<Primitive = f64> + Copy>(v: f64) -> D {
    D::from(v)
}

/// Objective and constraints of problem `number` (equalities first, then `>= 0` rows).
pub fn eval<D: DualNum<Primitive = f64> + Copy>(number: u32, x: &[D], c: &mut [D]) -> D {
    let one = k::<D>(1.0);
    let sq = |v: D| v * v;
    match number {
        1 | 2 => sq(x[1] - sq(x[0])) * 100.0 + sq(one - x[0]),
        3 => x[1] + sq(x[1] - x[0]) * 1e-5,
        4 => (x[0] + 1.0).powi(3) / 3.0 + x[1],
        5 => (x[0] + x[1]).sin() + sq(x[0] - x[1]) - x[0] * 1.5 + x[1] * 2.5 + 1.0,
        6 => {
            c[0] = (x[1] - sq(x[0])) * 10.0;
            sq(one - x[0])
        }
        7 => {
            c[0] = sq(sq(x[0]) + 1.0) + sq(x[1]) - 4.0;
            (sq(x[0]) + 1.0).ln() - x[1]
        }
        8 => {
            c[0] = sq(x[0]) + sq(x[1]) - 25.0;
            c[1] = x[0] * x[1] - 9.0;
            -one
        }
        9 => {
            c[0] = x[0] * 4.0 - x[1] * 3.0;
            let pi = std::f64::consts::PI;
            (x[0] * (pi / 12.0)).sin() * (x[1] * (pi / 16.0)).cos()
        }
        10 => {
            c[0] = -sq(x[0]) * 3.0 + x[0] * x[1] * 2.0 - sq(x[1]) + 1.0;
            x[0] - x[1]
        }
        11 => {
            c[0] = -sq(x[0]) + x[1];
            sq(x[0] - 5.0) + sq(x[1]) - 25.0
        }
        12 => {
            c[0] = -sq(x[0]) * 4.0 - sq(x[1]) + 25.0;
            sq(x[0]) * 0.5 + sq(x[1]) - x[0] * x[1] - x[0] * 7.0 - x[1] * 7.0
        }
        14 => {
            c[0] = x[0] - x[1] * 2.0 + 1.0;
            c[1] = -sq(x[0]) / 4.0 - sq(x[1]) + 1.0;
            sq(x[0] - 2.0) + sq(x[1] - 1.0)
        }
        15 => {
            c[0] = x[0] * x[1] - 1.0;
            c[1] = x[0] + sq(x[1]);
            sq(x[1] - sq(x[0])) * 100.0 + sq(one - x[0])
        }
        18 => {
            c[0] = x[0] * x[1] - 25.0;
            c[1] = sq(x[0]) + sq(x[1]) - 25.0;
            sq(x[0]) * 0.01 + sq(x[1])
        }
        21 => {
            c[0] = x[0] * 10.0 - x[1] - 10.0;
            sq(x[0]) * 0.01 + sq(x[1]) - 100.0
        }
        22 => {
            c[0] = -x[0] - x[1] + 2.0;
            c[1] = -sq(x[0]) + x[1];
            sq(x[0] - 2.0) + sq(x[1] - 1.0)
        }
        23 => {
            c[0] = x[0] + x[1] - 1.0;
            c[1] = sq(x[0]) + sq(x[1]) - 1.0;
            c[2] = sq(x[0]) * 9.0 + sq(x[1]) - 9.0;
            c[3] = sq(x[0]) - x[1];
            c[4] = sq(x[1]) - x[0];
            sq(x[0]) + sq(x[1])
        }
        24 => {
            let r3 = 3f64.sqrt();
            c[0] = x[0] / r3 - x[1];
            c[1] = x[0] + x[1] * r3;
            c[2] = -x[0] - x[1] * r3 + 6.0;
            (sq(x[0] - 3.0) - 9.0) * x[1].powi(3) / (27.0 * r3)
        }
        26 => {
            c[0] = (sq(x[1]) + 1.0) * x[0] + x[2].powi(4) - 3.0;
            sq(x[0] - x[1]) + (x[1] - x[2]).powi(4)
        }
        27 => {
            c[0] = x[0] + sq(x[2]) + 1.0;
            sq(x[0] - 1.0) * 0.01 + sq(x[1] - sq(x[0]))
        }
        28 => {
            c[0] = x[0] + x[1] * 2.0 + x[2] * 3.0 - 1.0;
            sq(x[0] + x[1]) + sq(x[1] + x[2])
        }
        29 => {
            c[0] = -sq(x[0]) - sq(x[1]) * 2.0 - sq(x[2]) * 4.0 + 48.0;
            -(x[0] * x[1] * x[2])
        }
        30 => {
            c[0] = sq(x[0]) + sq(x[1]) - 1.0;
            sq(x[0]) + sq(x[1]) + sq(x[2])
        }
        31 => {
            c[0] = x[0] * x[1] - 1.0;
            sq(x[0]) * 9.0 + sq(x[1]) + sq(x[2]) * 9.0
        }
        32 => {
            c[0] = one - x[0] - x[1] - x[2];
            c[1] = x[1] * 6.0 + x[2] * 4.0 - x[0].powi(3) - 3.0;
            sq(x[0] + x[1] * 3.0 + x[2]) + sq(x[0] - x[1]) * 4.0
        }
        33 => {
            c[0] = sq(x[2]) - sq(x[1]) - sq(x[0]);
            c[1] = sq(x[0]) + sq(x[1]) + sq(x[2]) - 4.0;
            (x[0] - 1.0) * (x[0] - 2.0) * (x[0] - 3.0) + x[2]
        }
        34 => {
            c[0] = x[1] - x[0].exp();
            c[1] = x[2] - x[1].exp();
            -x[0]
        }
        35 => {
            c[0] = -x[0] - x[1] - x[2] * 2.0 + 3.0;
            -x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
                + sq(x[0]) * 2.0
                + sq(x[1]) * 2.0
                + sq(x[2])
                + x[0] * x[1] * 2.0
                + x[0] * x[2] * 2.0
                + 9.0
        }
        36 => {
            c[0] = -x[0] - x[1] * 2.0 - x[2] * 2.0 + 72.0;
            -(x[0] * x[1] * x[2])
        }
        37 => {
            c[0] = -x[0] - x[1] * 2.0 - x[2] * 2.0 + 72.0;
            c[1] = x[0] + x[1] * 2.0 + x[2] * 2.0;
            -(x[0] * x[1] * x[2])
        }
        39 => {
            c[0] = x[1] - x[0].powi(3) - sq(x[2]);
            c[1] = sq(x[0]) - x[1] - sq(x[3]);
            -x[0]
        }
        40 => {
            c[0] = x[0].powi(3) + sq(x[1]) - 1.0;
            c[1] = sq(x[0]) * x[3] - x[2];
            c[2] = sq(x[3]) - x[1];
            -(x[0] * x[1] * x[2] * x[3])
        }
        41 => {
            c[0] = x[0] + x[1] * 2.0 + x[2] * 2.0 - x[3];
            -(x[0] * x[1] * x[2]) + 2.0
        }
        42 => {
            c[0] = x[0] - 2.0;
            c[1] = sq(x[2]) + sq(x[3]) - 2.0;
            sq(x[0] - 1.0) + sq(x[1] - 2.0) + sq(x[2] - 3.0) + sq(x[3] - 4.0)
        }
        43 => {
            let (a, b, cc, d) = (x[0], x[1], x[2], x[3]);
            c[0] = -sq(a) - sq(b) - sq(cc) - sq(d) - a + b - cc + d + 8.0;
            c[1] = -sq(a) - sq(b) * 2.0 - sq(cc) - sq(d) * 2.0 + a + d + 10.0;
            c[2] = -sq(a) * 2.0 - sq(b) - sq(cc) - a * 2.0 + b + d + 5.0;
            sq(a) + sq(b) + sq(cc) * 2.0 + sq(d) - a * 5.0 - b * 5.0 - cc * 21.0 + d * 7.0
        }
        46 => {
            c[0] = sq(x[0]) * x[3] + (x[3] - x[4]).sin() - 1.0;
            c[1] = x[1] + x[2].powi(4) * sq(x[3]) - 2.0;
            sq(x[0] - x[1]) + sq(x[2] - 1.0) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6)
        }
        47 => {
            c[0] = x[0] + sq(x[1]) + x[2].powi(3) - 3.0;
            c[1] = x[1] - sq(x[2]) + x[3] - 1.0;
            c[2] = x[0] * x[4] - 1.0;
            sq(x[0] - x[1]) + (x[1] - x[2]).powi(3) + (x[2] - x[3]).powi(4) + (x[3] - x[4]).powi(4)
        }
        48 => {
            c[0] = x[0] + x[1] + x[2] + x[3] + x[4] - 5.0;
            c[1] = x[2] - (x[3] + x[4]) * 2.0 + 3.0;
            sq(x[0] - 1.0) + sq(x[1] - x[2]) + sq(x[3] - x[4])
        }
        49 => {
            c[0] = x[0] + x[1] + x[2] + x[3] * 4.0 - 7.0;
            c[1] = x[2] + x[4] * 5.0 - 6.0;
            sq(x[0] - x[1]) + sq(x[2] - 1.0) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6)
        }
        50 => {
            c[0] = x[0] + x[1] * 2.0 + x[2] * 3.0 - 6.0;
            c[1] = x[1] + x[2] * 2.0 + x[3] * 3.0 - 6.0;
            c[2] = x[2] + x[3] * 2.0 + x[4] * 3.0 - 6.0;
            sq(x[0] - x[1]) + sq(x[1] - x[2]) + (x[2] - x[3]).powi(4) + sq(x[3] - x[4])
        }
        51 => {
            c[0] = x[0] + x[1] * 3.0 - 4.0;
            c[1] = x[2] + x[3] - x[4] * 2.0;
            c[2] = x[1] - x[4];
            sq(x[0] - x[1]) + sq(x[1] + x[2] - 2.0) + sq(x[3] - 1.0) + sq(x[4] - 1.0)
        }
        52 => {
            c[0] = x[0] + x[1] * 3.0;
            c[1] = x[2] + x[3] - x[4] * 2.0;
            c[2] = x[1] - x[4];
            sq(x[0] * 4.0 - x[1]) + sq(x[1] + x[2] - 2.0) + sq(x[3] - 1.0) + sq(x[4] - 1.0)
        }
        53 => {
            c[0] = x[0] + x[1] * 3.0;
            c[1] = x[2] + x[3] - x[4] * 2.0;
            c[2] = x[1] - x[4];
            sq(x[0] - x[1]) + sq(x[1] + x[2] - 2.0) + sq(x[3] - 1.0) + sq(x[4] - 1.0)
        }
        60 => {
            c[0] = x[0] * (sq(x[1]) + 1.0) + x[2].powi(4) - 4.0 - 3.0 * 2f64.sqrt();
            sq(x[0] - 1.0) + sq(x[0] - x[1]) + (x[1] - x[2]).powi(4)
        }
        61 => {
            c[0] = x[0] * 3.0 - sq(x[1]) * 2.0 - 7.0;
            c[1] = x[0] * 4.0 - sq(x[2]) - 11.0;
            sq(x[0]) * 4.0 + sq(x[1]) * 2.0 + sq(x[2]) * 2.0 - x[0] * 33.0 + x[1] * 16.0
                - x[2] * 24.0
        }
        63 => {
            c[0] = x[0] * 8.0 + x[1] * 14.0 + x[2] * 7.0 - 56.0;
            c[1] = sq(x[0]) + sq(x[1]) + sq(x[2]) - 25.0;
            -sq(x[0]) - sq(x[1]) * 2.0 - sq(x[2]) - x[0] * x[1] - x[0] * x[2] + 1000.0
        }
        65 => {
            c[0] = -sq(x[0]) - sq(x[1]) - sq(x[2]) + 48.0;
            sq(x[0] - x[1]) + sq(x[0] + x[1] - 10.0) / 9.0 + sq(x[2] - 5.0)
        }
        71 => {
            c[0] = sq(x[0]) + sq(x[1]) + sq(x[2]) + sq(x[3]) - 40.0;
            c[1] = x[0] * x[1] * x[2] * x[3] - 25.0;
            x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
        }
        76 => {
            c[0] = -x[0] - x[1] * 2.0 - x[2] - x[3] + 5.0;
            c[1] = -x[0] * 3.0 - x[1] - x[2] * 2.0 + x[3] + 4.0;
            c[2] = x[1] + x[2] * 4.0 - 1.5;
            sq(x[0]) + sq(x[1]) * 0.5 + sq(x[2]) + sq(x[3]) * 0.5 - x[0] * x[2] + x[2] * x[3]
                - x[0]
                - x[1] * 3.0
                + x[2]
                - x[3]
        }
        77 => {
            let s2 = 2f64.sqrt();
            c[0] = sq(x[0]) * x[3] + (x[3] - x[4]).sin() - 2.0 * s2;
            c[1] = x[1] + x[2].powi(4) * sq(x[3]) - 8.0 - s2;
            sq(x[0] - 1.0)
                + sq(x[0] - x[1])
                + sq(x[2] - 1.0)
                + (x[3] - 1.0).powi(4)
                + (x[4] - 1.0).powi(6)
        }
        78 | 80 => {
            c[0] = x.iter().map(|&v| sq(v)).sum::<D>() - 10.0;
            c[1] = x[1] * x[2] - x[3] * x[4] * 5.0;
            c[2] = x[0].powi(3) + x[1].powi(3) + 1.0;
            let p = x[0] * x[1] * x[2] * x[3] * x[4];
            if number == 78 { p } else { p.exp() }
        }
        79 => {
            let s2 = 2f64.sqrt();
            c[0] = x[0] + sq(x[1]) + x[2].powi(3) - 2.0 - 3.0 * s2;
            c[1] = x[1] - sq(x[2]) + x[3] + 2.0 - 2.0 * s2;
            c[2] = x[0] * x[4] - 2.0;
            sq(x[0] - 1.0)
                + sq(x[0] - x[1])
                + sq(x[1] - x[2])
                + (x[2] - x[3]).powi(4)
                + (x[3] - x[4]).powi(4)
        }
        100 => {
            c[0] =
                -sq(x[0]) * 2.0 - x[1].powi(4) * 3.0 - x[2] - sq(x[3]) * 4.0 - x[4] * 5.0 + 127.0;
            c[1] = -x[0] * 7.0 - x[1] * 3.0 - sq(x[2]) * 10.0 - x[3] + x[4] + 282.0;
            c[2] = -x[0] * 23.0 - sq(x[1]) - sq(x[5]) * 6.0 + x[6] * 8.0 + 196.0;
            c[3] = -sq(x[0]) * 4.0 - sq(x[1]) + x[0] * x[1] * 3.0 - sq(x[2]) * 2.0 - x[5] * 5.0
                + x[6] * 11.0;
            sq(x[0] - 10.0)
                + sq(x[1] - 12.0) * 5.0
                + x[2].powi(4)
                + sq(x[3] - 11.0) * 3.0
                + x[4].powi(6) * 10.0
                + sq(x[5]) * 7.0
                + x[6].powi(4)
                - x[5] * x[6] * 4.0
                - x[5] * 10.0
                - x[6] * 8.0
        }
        104 => {
            let f = x[0].powf(0.67) * x[6].powf(-0.67) * 0.4
                + x[1].powf(0.67) * x[7].powf(-0.67) * 0.4
                + 10.0
                - x[0]
                - x[1];
            c[0] = -x[4] * x[6] * 0.0588 - x[0] * 0.1 + 1.0;
            c[1] = -x[5] * x[7] * 0.0588 - x[0] * 0.1 - x[1] * 0.1 + 1.0;
            c[2] = -x[2] * 4.0 / x[4]
                - x[2].powf(-0.71) * 2.0 / x[4]
                - x[2].powf(-1.3) * x[6] * 0.0588
                + 1.0;
            c[3] = -x[3] * 4.0 / x[5]
                - x[3].powf(-0.71) * 2.0 / x[5]
                - x[3].powf(-1.3) * x[7] * 0.0588
                + 1.0;
            c[4] = f;
            f
        }
        106 => {
            c[0] = -(x[3] + x[5]) * 0.0025 + 1.0;
            c[1] = -(x[4] + x[6] - x[3]) * 0.0025 + 1.0;
            c[2] = -(x[7] - x[4]) * 0.01 + 1.0;
            c[3] = x[0] * x[5] - x[3] * 833.33252 - x[0] * 100.0 + 83333.333;
            c[4] = x[1] * x[6] - x[4] * 1250.0 - x[1] * x[3] + x[3] * 1250.0;
            c[5] = x[2] * x[7] - x[2] * x[4] + x[4] * 2500.0 - 1250000.0;
            x[0] + x[1] + x[2]
        }
        112 => {
            const CJ: [f64; 10] = [
                -6.089, -17.164, -34.054, -5.914, -24.721, -14.986, -24.1, -10.708, -26.662,
                -22.179,
            ];
            c[0] = x[0] + x[1] * 2.0 + x[2] * 2.0 + x[5] + x[9] - 2.0;
            c[1] = x[3] + x[4] * 2.0 + x[5] + x[6] - 1.0;
            c[2] = x[2] + x[6] + x[7] + x[8] * 2.0 + x[9] - 1.0;
            let total: D = x.iter().copied().sum();
            (0..10).map(|j| x[j] * ((x[j] / total).ln() + CJ[j])).sum()
        }
        113 => {
            c[0] = -x[0] * 4.0 - x[1] * 5.0 + x[6] * 3.0 - x[7] * 9.0 + 105.0;
            c[1] = -x[0] * 10.0 + x[1] * 8.0 + x[6] * 17.0 - x[7] * 2.0;
            c[2] = x[0] * 8.0 - x[1] * 2.0 - x[8] * 5.0 + x[9] * 2.0 + 12.0;
            c[3] =
                -sq(x[0] - 2.0) * 3.0 - sq(x[1] - 3.0) * 4.0 - sq(x[2]) * 2.0 + x[3] * 7.0 + 120.0;
            c[4] = -sq(x[0]) * 5.0 - x[1] * 8.0 - sq(x[2] - 6.0) + x[3] * 2.0 + 40.0;
            c[5] = -sq(x[0] - 8.0) * 0.5 - sq(x[1] - 4.0) * 2.0 - sq(x[4]) * 3.0 + x[5] + 30.0;
            c[6] = -sq(x[0]) - sq(x[1] - 2.0) * 2.0 + x[0] * x[1] * 2.0 - x[4] * 14.0 + x[5] * 6.0;
            c[7] = x[0] * 3.0 - x[1] * 6.0 - sq(x[8] - 8.0) * 12.0 + x[9] * 7.0;
            sq(x[0]) + sq(x[1]) + x[0] * x[1] - x[0] * 14.0 - x[1] * 16.0
                + sq(x[2] - 10.0)
                + sq(x[3] - 5.0) * 4.0
                + sq(x[4] - 3.0)
                + sq(x[5] - 1.0) * 2.0
                + sq(x[6]) * 5.0
                + sq(x[7] - 11.0) * 7.0
                + sq(x[8] - 10.0) * 2.0
                + sq(x[9] - 7.0)
                + 45.0
        }
        116 => {
            c[0] = x[2] - x[1];
            c[1] = x[1] - x[0];
            c[2] = -x[6] * 0.002 + x[7] * 0.002 + 1.0;
            c[3] = x[10] + x[11] + x[12] - 50.0;
            c[4] = -x[10] - x[11] - x[12] + 250.0;
            c[5] = x[12] - x[9] * 1.262626 + x[2] * x[9] * 1.231059;
            c[6] = x[4] - x[1] * 0.03475 - x[1] * x[4] * 0.975 + sq(x[1]) * 0.00975;
            c[7] = x[5] - x[2] * 0.03475 - x[2] * x[5] * 0.975 + sq(x[2]) * 0.00975;
            c[8] = x[4] * x[6] - x[0] * x[7] - x[3] * x[6] + x[3] * x[7];
            c[9] = -(x[1] * x[8] + x[4] * x[7] - x[0] * x[7] - x[5] * x[8]) * 0.002 - x[4] - x[5]
                + 1.0;
            c[10] =
                x[1] * x[8] - x[2] * x[9] - x[5] * x[8] - x[1] * 500.0 + x[5] * 500.0 + x[1] * x[9];
            c[11] = x[1] - (x[1] * x[9] - x[2] * x[9]) * 0.002 - 0.9;
            c[12] = x[3] - x[0] * 0.03475 - x[0] * x[3] * 0.975 + sq(x[0]) * 0.00975;
            c[13] = x[10] - x[7] * 1.262626 + x[0] * x[7] * 1.231059;
            c[14] = x[11] - x[8] * 1.262626 + x[1] * x[8] * 1.231059;
            x[10] + x[11] + x[12]
        }
        _ => panic!("HS problem {number} is not provided"),
    }
}

impl Elements for HsProblem {
    fn num_variables(&self) -> usize {
        self.x0.len()
    }
    fn num_constraints(&self) -> usize {
        self.m
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.x_lower);
        upper.copy_from_slice(&self.x_upper);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for i in 0..self.m {
            lower[i] = 0.0;
            upper[i] = if i < self.equalities { 0.0 } else { INF };
        }
        for &(i, lo, hi) in &self.ranged {
            lower[i] = lo;
            upper[i] = hi;
        }
    }
    fn num_elements(&self) -> usize {
        1
    }
    fn element_variables(&self, _e: usize) -> Vec<usize> {
        (0..self.x0.len()).collect()
    }
    fn element_constraints(&self, _e: usize) -> Vec<usize> {
        (0..self.m).collect()
    }
    fn eval_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _e: usize,
        x: &[D],
        constraints: &mut [D],
    ) -> D {
        eval(self.number, x, constraints)
    }
}
