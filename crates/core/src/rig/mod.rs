//! The rig: skeleton, skinned mesh, clip, forward kinematics, skinning, humanoid profile, bone
//! map, which way a body faces, and the reference pose a copy measures from.

pub mod body_frame;
pub mod bone_axis;
pub mod bone_map;
pub mod character;
pub mod clip;
pub mod fk;
pub mod floor;
pub mod mesh;
pub mod profile;
pub mod reference;
pub mod rotation;
pub mod skeleton;
pub mod skinning;
pub mod transform;
pub mod upright;

pub use bone_map::BoneMap;
pub use character::Character;
pub use clip::Clip;
pub use mesh::{Material, SkinnedMesh};
pub use profile::ProfileBone;
pub use reference::{Reference, RestChoice};
pub use skeleton::Skeleton;
pub use transform::Transform;
