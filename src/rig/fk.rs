//! Forward kinematics: local joint transforms to global (world) transforms.

use super::{Clip, Skeleton};
use glam::{Affine3A, Quat, Vec3};

/// Global transforms (joint space to world) from local rotations and translations; joint
/// scales are the rest scales. `out` must hold `skeleton.len()` entries.
pub fn global_pose_into(
    skeleton: &Skeleton,
    rotations: &[Quat],
    translations: &[Vec3],
    out: &mut [Affine3A],
) {
    for j in 0..skeleton.len() {
        let local = Affine3A::from_scale_rotation_translation(
            skeleton.rest_local[j].scale,
            rotations[j],
            translations[j],
        );
        out[j] = match skeleton.parents[j] {
            Some(p) => out[p] * local,
            None => local,
        };
    }
}

/// Global transforms of frame `frame` of `clip`.
pub fn global_pose(skeleton: &Skeleton, clip: &Clip, frame: usize) -> Vec<Affine3A> {
    let mut out = vec![Affine3A::IDENTITY; skeleton.len()];
    global_pose_into(
        skeleton,
        clip.rotations_at(frame),
        clip.translations_at(frame),
        &mut out,
    );
    out
}

/// Skinning matrices `global · inverse_bind` for a global pose (world at bind to world posed).
pub fn skin_matrices_into(skeleton: &Skeleton, global: &[Affine3A], out: &mut [Affine3A]) {
    for j in 0..skeleton.len() {
        out[j] = global[j] * skeleton.inverse_bind[j];
    }
}
