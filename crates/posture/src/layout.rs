//! The layout of the posture NLP as named blocks of variables and constraint rows.
//!
//! Every block is declared once here with its length; its first index is the sum of the lengths
//! before it (computed, not counted by hand), so a block can grow without renumbering the rest.
//! [`row_block`] and [`var_block`] turn an index back into the block and the entry inside it,
//! which is how the diagnosis and the violated limits of a failed solve say what a row or a
//! bound is; [`layout`] gives the same blocks as a [`motus_nlp::layout::Layout`] with a name per
//! entry, for technical messages ("friction, right ball medial, face 2").

use crate::curves::GROUP_KEYS;
use crate::model::{COORDINATES, TRUNK_GROUPS};
use motus_nlp::layout::Layout;
use std::sync::OnceLock;

/// The blocks of variables, in their order in `x`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarBlock {
    /// The 21 gait2392 coordinates (rad; pelvis translations in m).
    Coordinates,
    /// Leg group activations: side s, group g at `N_GROUPS s + g`.
    LegActivations,
    /// Trunk group activations.
    TrunkActivations,
    /// Contact forces in the sole frame (body weights): side s, point i, component k at
    /// `12 s + 3 i + k`.
    ContactForces,
    /// Contact wrench about the sole origin per side: force (3) then moment (3) at `6 s`.
    ContactWrenches,
    /// Orthosis moment per side (body weight x metre).
    OrthosisMoments,
    /// Foot placement per side: sole origin x, z and heading at `3 s`.
    FootPlacement,
    /// The centre of mass (m).
    CentreOfMass,
    /// Convex weights of the shrunk sole corners: side s, point i at `4 s + i`.
    BaseOfSupportWeights,
}

/// The blocks of constraint rows, in their order in `g`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowBlock {
    /// Total force on the body (the pelvis translation dof).
    TotalForce,
    /// Total moment about the ground origin (the pelvis rotation dof).
    TotalMoment,
    /// Joint equilibrium of coordinates 6..21 (row `6 + k` is coordinate `6 + k`).
    JointEquilibrium,
    /// Contact wrench = sum of the point forces, per side (6 rows).
    ContactWrench,
    /// Sole frame from the kinematics = support surface frame, per side (6 rows).
    FootOnSupport,
    /// Centre of mass definition (3 rows).
    CentreOfMass,
    /// COM ground projection = convex combination of the shrunk corners (x, z).
    BaseOfSupport,
    /// The convex weights sum to one.
    BaseOfSupportSum,
    /// Orthosis law per side.
    OrthosisLaw,
    /// Gauge: the feet's midpoint at the origin (x, z) and their mean heading along x.
    Gauge,
    /// Friction pyramid: side s, point i, face k at `16 s + 4 i + k`.
    Friction,
    /// Heel distance sideways (minimum, or the measured width).
    StanceWidth,
    /// Ankle stiffness over `m g h` (the optional stability criterion).
    Stability,
}

impl VarBlock {
    pub const ALL: [VarBlock; 9] = [
        VarBlock::Coordinates,
        VarBlock::LegActivations,
        VarBlock::TrunkActivations,
        VarBlock::ContactForces,
        VarBlock::ContactWrenches,
        VarBlock::OrthosisMoments,
        VarBlock::FootPlacement,
        VarBlock::CentreOfMass,
        VarBlock::BaseOfSupportWeights,
    ];

    /// Number of variables in the block.
    #[allow(clippy::len_without_is_empty)] // a block is never empty
    pub const fn len(self) -> usize {
        match self {
            VarBlock::Coordinates => COORDINATES.len(),
            VarBlock::LegActivations => 2 * GROUP_KEYS.len(),
            VarBlock::TrunkActivations => TRUNK_GROUPS.len(),
            VarBlock::ContactForces => 2 * 4 * 3,
            VarBlock::ContactWrenches => 2 * 6,
            VarBlock::OrthosisMoments => 2,
            VarBlock::FootPlacement => 2 * 3,
            VarBlock::CentreOfMass => 3,
            VarBlock::BaseOfSupportWeights => 2 * 4,
        }
    }

    /// Index of the block's first variable.
    pub const fn start(self) -> usize {
        let mut start = 0;
        let mut k = 0;
        while (VarBlock::ALL[k] as usize) != (self as usize) {
            start += VarBlock::ALL[k].len();
            k += 1;
        }
        start
    }

    pub const fn end(self) -> usize {
        self.start() + self.len()
    }

    pub fn name(self) -> &'static str {
        match self {
            VarBlock::Coordinates => "coordinates",
            VarBlock::LegActivations => "leg group activations",
            VarBlock::TrunkActivations => "trunk group activations",
            VarBlock::ContactForces => "contact forces (sole frame)",
            VarBlock::ContactWrenches => "contact wrench about the sole origin",
            VarBlock::OrthosisMoments => "orthosis moment",
            VarBlock::FootPlacement => "foot placement",
            VarBlock::CentreOfMass => "centre of mass",
            VarBlock::BaseOfSupportWeights => "base-of-support weights",
        }
    }

    fn entries(self) -> Vec<String> {
        match self {
            VarBlock::Coordinates => COORDINATES.iter().map(|c| c.to_string()).collect(),
            VarBlock::LegActivations => {
                per_side(|k| GROUP_KEYS.map(|g| format!("{g}_{k}")).to_vec())
            }
            VarBlock::TrunkActivations => TRUNK_GROUPS.iter().map(|g| g.0.to_string()).collect(),
            VarBlock::ContactForces => per_point(&["x", "y (normal)", "z"]),
            VarBlock::ContactWrenches => per_side(|_| WRENCH.map(String::from).to_vec()),
            VarBlock::OrthosisMoments => SIDE.map(String::from).to_vec(),
            VarBlock::FootPlacement => {
                per_side(|_| ["x", "z", "heading"].map(String::from).to_vec())
            }
            VarBlock::CentreOfMass => XYZ.map(String::from).to_vec(),
            VarBlock::BaseOfSupportWeights => per_point(&[""]),
        }
    }
}

impl RowBlock {
    pub const ALL: [RowBlock; 13] = [
        RowBlock::TotalForce,
        RowBlock::TotalMoment,
        RowBlock::JointEquilibrium,
        RowBlock::ContactWrench,
        RowBlock::FootOnSupport,
        RowBlock::CentreOfMass,
        RowBlock::BaseOfSupport,
        RowBlock::BaseOfSupportSum,
        RowBlock::OrthosisLaw,
        RowBlock::Gauge,
        RowBlock::Friction,
        RowBlock::StanceWidth,
        RowBlock::Stability,
    ];

    /// Number of rows in the block.
    #[allow(clippy::len_without_is_empty)] // a block is never empty
    pub const fn len(self) -> usize {
        match self {
            RowBlock::TotalForce | RowBlock::TotalMoment | RowBlock::CentreOfMass => 3,
            RowBlock::JointEquilibrium => COORDINATES.len() - 6,
            RowBlock::ContactWrench | RowBlock::FootOnSupport => 2 * 6,
            RowBlock::BaseOfSupport => 2,
            RowBlock::BaseOfSupportSum | RowBlock::StanceWidth | RowBlock::Stability => 1,
            RowBlock::OrthosisLaw => 2,
            RowBlock::Gauge => 3,
            RowBlock::Friction => 2 * 4 * 4,
        }
    }

    /// Index of the block's first row.
    pub const fn start(self) -> usize {
        let mut start = 0;
        let mut k = 0;
        while (RowBlock::ALL[k] as usize) != (self as usize) {
            start += RowBlock::ALL[k].len();
            k += 1;
        }
        start
    }

    pub const fn end(self) -> usize {
        self.start() + self.len()
    }

    pub fn name(self) -> &'static str {
        match self {
            RowBlock::TotalForce => "total force",
            RowBlock::TotalMoment => "total moment about the ground origin",
            RowBlock::JointEquilibrium => "joint equilibrium",
            RowBlock::ContactWrench => "contact wrench = sum of the point forces",
            RowBlock::FootOnSupport => "sole on its support surface",
            RowBlock::CentreOfMass => "centre of mass definition",
            RowBlock::BaseOfSupport => "centre of mass over the shrunk base of support",
            RowBlock::BaseOfSupportSum => "base-of-support weights sum to one",
            RowBlock::OrthosisLaw => "orthosis law",
            RowBlock::Gauge => "gauge (feet midpoint and mean heading)",
            RowBlock::Friction => "friction pyramid",
            RowBlock::StanceWidth => "stance width",
            RowBlock::Stability => "ankle stiffness over m g h",
        }
    }

    fn entries(self) -> Vec<String> {
        match self {
            RowBlock::TotalForce | RowBlock::CentreOfMass => XYZ.map(String::from).to_vec(),
            RowBlock::TotalMoment => XYZ.map(String::from).to_vec(),
            RowBlock::JointEquilibrium => COORDINATES[6..].iter().map(|c| c.to_string()).collect(),
            RowBlock::ContactWrench => per_side(|_| WRENCH.map(String::from).to_vec()),
            RowBlock::FootOnSupport => per_side(|_| {
                ["x", "y", "z", "rotation 1", "rotation 2", "rotation 3"]
                    .map(String::from)
                    .to_vec()
            }),
            RowBlock::BaseOfSupport => ["x", "z"].map(String::from).to_vec(),
            RowBlock::OrthosisLaw => SIDE.map(String::from).to_vec(),
            RowBlock::Gauge => ["mid x", "mid z", "mean heading"]
                .map(String::from)
                .to_vec(),
            RowBlock::Friction => per_point(&["face 1", "face 2", "face 3", "face 4"]),
            RowBlock::BaseOfSupportSum | RowBlock::StanceWidth | RowBlock::Stability => vec![],
        }
    }
}

const SIDE: [&str; 2] = ["right", "left"];
const XYZ: [&str; 3] = ["x", "y", "z"];
const WRENCH: [&str; 6] = [
    "force x", "force y", "force z", "moment x", "moment y", "moment z",
];
/// The contact points of a sole, in the order of [`crate::model::Leg::contacts`].
pub const CONTACT_POINTS: [&str; 4] =
    ["heel medial", "heel lateral", "ball medial", "ball lateral"];

fn per_side(f: impl Fn(&str) -> Vec<String>) -> Vec<String> {
    ["r", "l"]
        .iter()
        .zip(SIDE)
        .flat_map(|(k, side)| f(k).into_iter().map(move |e| format!("{side}, {e}")))
        .collect()
}

fn per_point(components: &[&str]) -> Vec<String> {
    per_side(|_| {
        CONTACT_POINTS
            .iter()
            .flat_map(|p| {
                components.iter().map(move |c| {
                    if c.is_empty() {
                        p.to_string()
                    } else {
                        format!("{p}, {c}")
                    }
                })
            })
            .collect()
    })
}

/// The block and the entry inside it of variable `j` (None past the end).
pub fn var_block(j: usize) -> Option<(VarBlock, usize)> {
    VarBlock::ALL
        .iter()
        .find(|b| (b.start()..b.end()).contains(&j))
        .map(|&b| (b, j - b.start()))
}

/// The block and the entry inside it of row `i` (None past the end).
pub fn row_block(i: usize) -> Option<(RowBlock, usize)> {
    RowBlock::ALL
        .iter()
        .find(|b| (b.start()..b.end()).contains(&i))
        .map(|&b| (b, i - b.start()))
}

/// The blocks as a [`Layout`] with a name per entry (built once).
pub fn layout() -> &'static Layout {
    static LAYOUT: OnceLock<Layout> = OnceLock::new();
    LAYOUT.get_or_init(|| {
        let mut l = Layout::new();
        for b in VarBlock::ALL {
            let start = l.variables(b.name(), b.entries(), b.len());
            assert_eq!(start, b.start(), "variable block {b:?}");
        }
        for b in RowBlock::ALL {
            let start = l.rows(b.name(), b.entries(), b.len());
            assert_eq!(start, b.start(), "row block {b:?}");
        }
        l
    })
}

/// First indices of the variable blocks (for the element code, which indexes `x` directly).
pub mod var {
    use super::VarBlock as B;
    pub const Q: usize = B::Coordinates.start();
    /// Leg activations: side s, group g at `A + N_GROUPS s + g`.
    pub const A: usize = B::LegActivations.start();
    /// Trunk activations.
    pub const T: usize = B::TrunkActivations.start();
    /// Contact forces: side s, point i, component k at `F + 12 s + 3 i + k`.
    pub const F: usize = B::ContactForces.start();
    /// Contact wrench per side: force (3) then moment (3) at `W + 6 s`.
    pub const W: usize = B::ContactWrenches.start();
    /// Orthosis moment per side.
    pub const ORTH: usize = B::OrthosisMoments.start();
    /// Foot placement per side: x, z, heading at `P + 3 s`.
    pub const P: usize = B::FootPlacement.start();
    /// Centre of mass.
    pub const C: usize = B::CentreOfMass.start();
    /// Base-of-support weights: side s, point i at `BOS + 4 s + i`.
    pub const BOS: usize = B::BaseOfSupportWeights.start();
    /// Number of variables.
    pub const N: usize = B::BaseOfSupportWeights.end();
}

/// First indices of the row blocks.
pub mod row {
    use super::RowBlock as B;
    /// Total force (3), total moment (3): the pelvis dof.
    pub const FORCE: usize = B::TotalForce.start();
    pub const MOMENT: usize = B::TotalMoment.start();
    /// Joint equilibrium: coordinate i (6..21) at row i.
    pub const JOINT: usize = B::JointEquilibrium.start();
    pub const WRENCH: usize = B::ContactWrench.start();
    pub const POSE: usize = B::FootOnSupport.start();
    pub const COM: usize = B::CentreOfMass.start();
    pub const BOS: usize = B::BaseOfSupport.start();
    pub const BOS_SUM: usize = B::BaseOfSupportSum.start();
    pub const ORTH: usize = B::OrthosisLaw.start();
    pub const GAUGE: usize = B::Gauge.start();
    pub const FRICTION: usize = B::Friction.start();
    /// Stance width: z_r - z_l >= MIN_STANCE_WIDTH (the feet do not cross or overlap), or = the
    /// measured width when the assessment gives the stance.
    pub const STANCE: usize = B::StanceWidth.start();
    /// Static stability: ankle stiffness (both sides) minus `ratio m g h` >= 0.
    pub const STABILITY: usize = B::Stability.start();
    /// Number of rows.
    pub const M: usize = B::Stability.end();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_the_variables_and_rows_and_keep_the_element_code_indices() {
        // The indices the element code was written against (joint row i is coordinate i); 16 leg
        // groups per side since the peronei split (issue 11 item 2).
        assert_eq!(
            [
                var::A,
                var::T,
                var::F,
                var::W,
                var::ORTH,
                var::P,
                var::C,
                var::BOS,
                var::N
            ],
            [21, 53, 59, 83, 95, 97, 103, 106, 114]
        );
        assert_eq!(row::JOINT, 6);
        assert_eq!(
            (row::WRENCH, row::FRICTION, row::STANCE, row::M),
            (21, 56, 88, 90)
        );
        let l = layout();
        assert_eq!((l.num_variables(), l.num_rows()), (var::N, row::M));
        // Every index has a block, and back again.
        for j in 0..var::N {
            let (b, k) = var_block(j).expect("variable in a block");
            assert_eq!(b.start() + k, j);
            assert!(l.variable_name(j).is_some());
        }
        for i in 0..row::M {
            let (b, k) = row_block(i).expect("row in a block");
            assert_eq!(b.start() + k, i);
        }
        assert_eq!(var_block(var::N), None);
        assert_eq!(row_block(row::M), None);
        assert_eq!(
            l.row_name(row::FRICTION + 16 + 4 * 2 + 1).unwrap(),
            "friction pyramid, left, ball medial, face 2"
        );
        assert_eq!(
            l.variable_name(var::A + crate::curves::N_GROUPS + 6)
                .unwrap(),
            "leg group activations, left, 7_vasti_l"
        );
        assert_eq!(l.row_name(9).unwrap(), "joint equilibrium, knee_angle_r");
    }
}
