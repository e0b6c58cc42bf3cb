//! Files in and out: glTF and BVH import, GLB export.

pub mod bvh;
pub mod error;
pub mod glb_export;
pub mod gltf_import;

pub use error::FileError;
