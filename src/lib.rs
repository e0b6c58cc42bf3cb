//! Tangent: contact-aware skinned motion retargeting. This package is the `tangent` command:
//! the CLI (`cli`: inspect, analyze, retarget, render, bench, demo) and the authoring of the
//! built-in motions (`authoring`). The work is done by the workspace's other crates:
//! `tangent-core` (headless: rig, io, perception, retarget), `tangent-render` (CPU and wgpu
//! pictures) and `tangent-editor` (the eframe app). See `docs/architecture.md`.
//!
//! It owns the command line and the built-in motions' authoring; it may depend on every crate
//! of the workspace, and none depends on it.

pub mod authoring;
pub mod cli;
