//! Files in and out: glTF and BVH import, GLB export, bone map files; the boundary every
//! untrusted file crosses (bounded reads, format checks, a panic guard, limits) and outputs that
//! cannot destroy anything.

pub mod bone_map_file;
pub mod builtin;
pub mod bvh;
#[cfg(unix)]
pub mod cleanup;
pub mod conventions;
pub mod error;
pub mod glb_export;
pub mod gltf_check;
pub mod gltf_import;
pub mod guard;
pub mod load;
pub mod output;
pub mod read;
pub mod vrm;

pub use error::{AnimationError, ExportError, FileError, FileErrorKind, ImportError};
pub use output::{write_atomic, Outputs};
