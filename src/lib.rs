//! Tangent: contact-aware skinned motion retargeting.
//!
//! The core (`rig`, `io`, `retarget`) computes headless; the CLI, the tests and the editor all
//! drive it. See `docs/architecture.md`.

pub mod app;
pub mod authoring;
pub mod cli;
pub mod io;
pub mod perception;
pub mod render;
pub mod retarget;
pub mod rig;
