//! The bone map: which joint of a character plays each profile bone (METHOD.md §1).
//! PLACEHOLDER: detection is being written.

use super::{ProfileBone, Skeleton};
use serde::{Deserialize, Serialize};

/// For each profile bone, the joint (index into the skeleton) that plays it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoneMap {
    /// Indexed by `ProfileBone::index()`.
    pub joints: [Option<usize>; ProfileBone::COUNT],
    /// The naming convention detection recognised ("mixamo", "cmu", "game_engine",
    /// "makehuman", "reallusion_cc", "blender", "topology", "file").
    pub convention: String,
}

impl BoneMap {
    pub fn empty() -> Self {
        BoneMap {
            joints: [None; ProfileBone::COUNT],
            convention: "none".into(),
        }
    }

    pub fn get(&self, bone: ProfileBone) -> Option<usize> {
        self.joints[bone.index()]
    }

    pub fn set(&mut self, bone: ProfileBone, joint: Option<usize>) {
        self.joints[bone.index()] = joint;
    }

    /// Profile bones no joint plays.
    pub fn unmapped(&self) -> Vec<ProfileBone> {
        ProfileBone::ALL
            .iter()
            .copied()
            .filter(|b| self.get(*b).is_none())
            .collect()
    }

    pub fn mapped_count(&self) -> usize {
        self.joints.iter().filter(|j| j.is_some()).count()
    }

    /// The profile bone a joint plays, if any.
    pub fn bone_of_joint(&self, joint: usize) -> Option<ProfileBone> {
        ProfileBone::ALL
            .iter()
            .copied()
            .find(|b| self.get(*b) == Some(joint))
    }

    /// For every joint, the profile bone of its nearest mapped ancestor-or-self
    /// ("every other joint follows the nearest mapped ancestor").
    pub fn bone_per_joint(&self, skeleton: &Skeleton) -> Vec<Option<ProfileBone>> {
        let mut out: Vec<Option<ProfileBone>> = vec![None; skeleton.len()];
        for j in 0..skeleton.len() {
            out[j] = self
                .bone_of_joint(j)
                .or_else(|| skeleton.parents[j].and_then(|p| out[p]));
        }
        out
    }

    /// Detect the map from joint names, falling back to topology.
    pub fn detect(_skeleton: &Skeleton) -> BoneMap {
        BoneMap::empty()
    }
}

impl BoneMap {
    /// PLACEHOLDER until the bone map files land.
    pub fn save(&self, _s: &Skeleton, path: &std::path::Path) -> Result<(), crate::io::FileError> {
        Err(crate::io::FileError::new(path, "not built yet"))
    }
    /// PLACEHOLDER until the bone map files land.
    pub fn load(_s: &Skeleton, path: &std::path::Path) -> Result<BoneMap, crate::io::FileError> {
        Err(crate::io::FileError::new(path, "not built yet"))
    }
}
