//! The measures of METHOD.md §6, so Tangent's tables compare with the paper's:
//! penetration %, contact error, pose change (rotation difference from the copy, end-effector
//! error) and jitter; and beside them copy fidelity (is the copy right at all).

pub mod contact;
pub mod fidelity;
pub mod inside;
pub mod penetration;
pub mod pose;

pub use contact::{arm_radius, contact_error};
pub use fidelity::{fidelity, Fidelity, Performance};
pub use penetration::{
    penetrating_vertices, penetration, ArmParts, PenetrationResult, PenetrationSettings,
};
pub use pose::{end_effector_error, jitter, pose_change_deg, EndEffectorError};
