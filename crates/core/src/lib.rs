//! Tangent's headless core: what a retarget computes, with no window, GPU or command line.
//!
//! - `rig`: skeletons, meshes, clips, forward kinematics, the humanoid profile, bone maps, the
//!   reference pose a copy measures from;
//! - `io`: glTF and BVH import, GLB export, built-in assets, file errors;
//! - `perception`: sensors, the DMI field, pair selection, the measures of METHOD.md §6 and
//!   copy fidelity;
//! - `limits`: every size Tangent accepts from a file or a setting;
//! - `retarget`: the skeletal copy, the scene, the problem, the solver and its report.
//!
//! It must not depend on clap, egui, eframe, wgpu or image: the CLI, the renderer, the editor,
//! the tests and the benchmarks all drive it, and `cargo tree -p tangent-core` shows it.

pub mod batch;
pub mod io;
pub mod limits;
pub mod perception;
pub mod retarget;
pub mod rig;
