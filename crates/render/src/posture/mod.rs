//! Posture figures: the scene description and its SVG drawing.

mod figure;
mod scene;

pub use figure::{GRF_METRES_PER_BODY_WEIGHT, posture_svg};
pub use scene::{
    ACTIVATION_TOLERANCE, ActivationGroup, Annotation, Foot, GroundReaction, Orthosis,
    OrthosisKind, Plane, PostureScene, SceneError, Segment, Side, Sided,
};
