//! Where a profile bone runs on a skeleton: from its joint to its far end. The reference pose
//! turns bones by these axes and the fidelity measure compares them.
//!
//! - The torso bones (hips, spine, chest, upper chest) run to the next mapped torso joint at
//!   least [`MIN_TORSO_SEGMENT`] above (a hips→pelvis bone can be a fraction of a millimetre
//!   long and point anywhere: it is skipped). [`BoneAxis::torso`] runs from the hips to the
//!   neck, the whole torso's lean.
//! - The neck runs to the head; limbs run to the joint of the next profile bone (upper arm to
//!   forearm, shin to foot, foot to toe).
//! - End bones (hands, toes, head) run to the mean of their child joints (the finger roots, an
//!   end site), where those lie at least [`MIN_LENGTH`] away; a head with several children
//!   (eyes, jaw) has no axis, since they do not lie along it.

use super::{BoneMap, ProfileBone, Skeleton};
use glam::{Affine3A, Vec3};

/// Shortest bone that has a direction (metres).
pub const MIN_LENGTH: f32 = 0.01;
/// Shortest torso segment that counts as a bone (metres).
pub const MIN_TORSO_SEGMENT: f32 = 0.03;

/// The joints a bone runs between: from `start` to the mean position of `ends`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoneAxis {
    pub start: usize,
    pub ends: Vec<usize>,
}

impl BoneAxis {
    /// The axis of profile bone `b`, if it is mapped and has a far end at least
    /// [`MIN_LENGTH`] from its joint at rest.
    pub fn of(skeleton: &Skeleton, map: &BoneMap, b: ProfileBone) -> Option<BoneAxis> {
        use ProfileBone::*;
        let start = map.get(b)?;
        let ends: Vec<usize> = match b {
            Hips | Spine | Chest | UpperChest => {
                let here = skeleton.rest_position(start);
                let next = [Spine, Chest, UpperChest, Neck, Head]
                    .iter()
                    .filter_map(|t| map.get(*t))
                    .filter(|t| *t != start && skeleton.is_ancestor_or_self(start, *t))
                    .find(|t| skeleton.rest_position(*t).distance(here) >= MIN_TORSO_SEGMENT)?;
                vec![next]
            }
            Head | LeftHand | RightHand | LeftToe | RightToe => {
                let kids: Vec<usize> = skeleton.children(start).collect();
                if b == Head && kids.len() != 1 {
                    return None;
                }
                kids
            }
            _ => vec![map.get(b.child()?)?],
        };
        if ends.is_empty() || ends.iter().any(|e| *e >= skeleton.len()) {
            return None;
        }
        let axis = BoneAxis { start, ends };
        let rest: Vec<Vec3> = (0..skeleton.len())
            .map(|j| skeleton.rest_position(j))
            .collect();
        (axis.vector(&rest).length() >= MIN_LENGTH).then_some(axis)
    }

    /// The whole torso: from the hips to the neck (else the head).
    pub fn torso(skeleton: &Skeleton, map: &BoneMap) -> Option<BoneAxis> {
        let start = map.get(ProfileBone::Hips)?;
        let top = [ProfileBone::Neck, ProfileBone::Head]
            .iter()
            .filter_map(|t| map.get(*t))
            .find(|t| *t != start && skeleton.is_ancestor_or_self(start, *t))?;
        (top < skeleton.len()).then(|| BoneAxis {
            start,
            ends: vec![top],
        })
    }

    /// From the joint to the far end, in the space of `positions` (world positions of every
    /// joint).
    pub fn vector(&self, positions: &[Vec3]) -> Vec3 {
        let end: Vec3 =
            self.ends.iter().map(|e| positions[*e]).sum::<Vec3>() / self.ends.len() as f32;
        end - positions[self.start]
    }

    /// [`BoneAxis::vector`] of a pose of global transforms.
    pub fn vector_in(&self, global: &[Affine3A]) -> Vec3 {
        let end: Vec3 = self
            .ends
            .iter()
            .map(|e| Vec3::from(global[*e].translation))
            .sum::<Vec3>()
            / self.ends.len() as f32;
        end - Vec3::from(global[self.start].translation)
    }

    /// The unit direction in the bone's own joint space at rest (through the rest pose of any
    /// joints between it and its far end).
    pub fn local_direction(&self, skeleton: &Skeleton) -> Option<Vec3> {
        let world = self.vector(
            &(0..skeleton.len())
                .map(|j| skeleton.rest_position(j))
                .collect::<Vec<_>>(),
        );
        let m = skeleton.global_rest[self.start];
        m.matrix3
            .inverse()
            .mul_vec3a(world.into())
            .try_normalize()
            .map(Vec3::from)
    }
}
