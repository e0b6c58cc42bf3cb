//! The measures of METHOD.md §6, so Tangent's tables compare with the paper's:
//! penetration %, contact error, pose change (rotation difference from the copy, end-effector
//! error) and jitter; the ground (foot skating, floor); and beside them copy fidelity (is the
//! copy right at all).

pub mod contact;
pub mod fidelity;
pub mod ground;
pub mod inside;
pub mod penetration;
pub mod placement;
pub mod pose;

pub use contact::{arm_radius, contact_error};
pub use fidelity::{fidelity, Fidelity, Performance};
pub use ground::{foot_skating, lowest_foot_cm, planted_feet, Floor, PlantRule};
pub use penetration::{
    penetrating_vertices, penetration, ArmParts, PenetrationResult, PenetrationSettings,
};
pub use pose::{end_effector_error, jitter, pose_change_deg, EndEffectorError};
