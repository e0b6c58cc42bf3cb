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

/// Each frame of `clip` in turn, as joint positions (world, metres): `visit(frame, positions)`,
/// the buffers reused from frame to frame.
pub fn for_each_frame_positions(
    skeleton: &Skeleton,
    clip: &Clip,
    mut visit: impl FnMut(usize, &[Vec3]),
) {
    let mut g = vec![Affine3A::IDENTITY; skeleton.len()];
    let mut p = vec![Vec3::ZERO; skeleton.len()];
    for f in 0..clip.frame_count() {
        global_pose_into(
            skeleton,
            clip.rotations_at(f),
            clip.translations_at(f),
            &mut g,
        );
        for (q, m) in p.iter_mut().zip(&g) {
            *q = Vec3::from(m.translation);
        }
        visit(f, &p);
    }
}

/// Skinning matrices `global · inverse_bind` for a global pose (world at bind to world posed).
pub fn skin_matrices_into(skeleton: &Skeleton, global: &[Affine3A], out: &mut [Affine3A]) {
    for j in 0..skeleton.len() {
        out[j] = global[j] * skeleton.inverse_bind[j];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::{Skeleton, Transform};
    use std::f32::consts::FRAC_PI_2;

    /// A chain root → a (1 m up) → b (1 m up).
    fn chain() -> Skeleton {
        let t =
            |y: f32| Transform::from_translation_rotation(Vec3::new(0.0, y, 0.0), Quat::IDENTITY);
        Skeleton::new(
            vec!["root".into(), "a".into(), "b".into()],
            vec![None, Some(0), Some(1)],
            vec![Transform::IDENTITY, t(1.0), t(1.0)],
        )
    }

    #[test]
    fn rotating_the_middle_joint_swings_the_tip() {
        let s = chain();
        let rot = [
            Quat::IDENTITY,
            Quat::from_rotation_z(FRAC_PI_2),
            Quat::IDENTITY,
        ];
        let tr = [Vec3::new(2.0, 0.0, 0.0), Vec3::Y, Vec3::Y];
        let mut g = [Affine3A::IDENTITY; 3];
        global_pose_into(&s, &rot, &tr, &mut g);
        // a at (2,1,0); b is 1 m along a's rotated +Y, which a 90° turn about Z makes −X.
        assert!(Vec3::from(g[1].translation).distance(Vec3::new(2.0, 1.0, 0.0)) < 1e-6);
        assert!(Vec3::from(g[2].translation).distance(Vec3::new(1.0, 1.0, 0.0)) < 1e-6);
        let y_of_b = g[2].transform_vector3(Vec3::Y);
        assert!(y_of_b.distance(-Vec3::X) < 1e-6);
    }

    #[test]
    fn rest_pose_skin_matrices_are_identity() {
        let s = chain();
        let mut skin = [Affine3A::IDENTITY; 3];
        skin_matrices_into(&s, &s.global_rest, &mut skin);
        for m in skin {
            assert!(m.abs_diff_eq(Affine3A::IDENTITY, 1e-6));
        }
    }

    #[test]
    fn linear_blend_skinning_averages_the_two_bone_transforms() {
        use crate::rig::{skinning, SkinnedMesh};
        let s = chain();
        // Bend a by 90° about Z; a vertex at b's rest position (0,2,0) bound half to a, half to b.
        let rot = [
            Quat::IDENTITY,
            Quat::from_rotation_z(FRAC_PI_2),
            Quat::IDENTITY,
        ];
        let tr = [Vec3::ZERO, Vec3::Y, Vec3::Y];
        let mut g = [Affine3A::IDENTITY; 3];
        global_pose_into(&s, &rot, &tr, &mut g);
        let mut skin = [Affine3A::IDENTITY; 3];
        skin_matrices_into(&s, &g, &mut skin);
        let mesh = SkinnedMesh {
            positions: vec![Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 1.5, 0.0)],
            normals: vec![Vec3::X, Vec3::X],
            joints: vec![[1, 2, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0, 0]],
            weights: vec![
                [0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ],
            ..Default::default()
        };
        let mut out = vec![Vec3::ZERO; 2];
        skinning::skin_positions_into(&mesh, &skin, &mut out);
        // Under a alone, (0,2,0) goes to (−1,1,0); under b (which moved with a) also (−1,1,0).
        assert!(
            out[0].distance(Vec3::new(-1.0, 1.0, 0.0)) < 1e-6,
            "{}",
            out[0]
        );
        // (0,1.5,0) rigid to a: 0.5 m along a's rotated +Y = (−0.5, 1, 0).
        assert!(
            out[1].distance(Vec3::new(-0.5, 1.0, 0.0)) < 1e-6,
            "{}",
            out[1]
        );
        // A blend of different transforms: move b back by its own −90° so the two differ.
        let rot2 = [
            Quat::IDENTITY,
            Quat::from_rotation_z(FRAC_PI_2),
            Quat::from_rotation_z(-FRAC_PI_2),
        ];
        global_pose_into(&s, &rot2, &tr, &mut g);
        skin_matrices_into(&s, &g, &mut skin);
        skinning::skin_positions_into(&mesh, &skin, &mut out);
        // a maps (0,2,0) to (−1,1,0); b sits at (−1,1,0) with identity orientation, so maps it
        // to (−1,1,0) as well — the blend is exact; check the normal instead.
        let (_, normals) = skinning::skin_mesh(&mesh, &skin);
        // a turns +X to +Y, b leaves it +X: the blend normal is (X+Y)/√2.
        assert!(
            normals[0].distance(Vec3::new(1.0, 1.0, 0.0).normalize()) < 1e-6,
            "{}",
            normals[0]
        );
    }
}
