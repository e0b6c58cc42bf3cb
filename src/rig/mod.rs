//! The rig: skeleton, skinned mesh, clip, forward kinematics, skinning, humanoid profile, bone map.

pub mod bone_map;
pub mod character;
pub mod clip;
pub mod fk;
pub mod mesh;
pub mod profile;
pub mod skeleton;
pub mod skinning;
pub mod transform;

pub use bone_map::BoneMap;
pub use character::Character;
pub use clip::Clip;
pub use mesh::{Material, SkinnedMesh};
pub use profile::ProfileBone;
pub use skeleton::Skeleton;
pub use transform::Transform;
