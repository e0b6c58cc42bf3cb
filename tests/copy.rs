//! The skeletal copy on hand-built skeletons with known answers.

mod common;

use common::humanoid;
use glam::{Quat, Vec3};
use tangent::retarget::copy::skeletal_copy;
use tangent::rig::{fk, Clip, ProfileBone};

fn dir(g: &[glam::Affine3A], a: usize, b: usize) -> Vec3 {
    (Vec3::from(g[b].translation) - Vec3::from(g[a].translation)).normalize()
}

#[test]
fn copy_onto_the_same_skeleton_reproduces_the_motion() {
    let (s, map) = humanoid(45.0, 1.0);
    let mut clip = Clip::rest(&s, 3, 30.0, "t");
    let la = map.get(ProfileBone::LeftUpperArm).unwrap();
    let hips = map.get(ProfileBone::Hips).unwrap();
    for f in 0..3 {
        let r = clip.rotations_at_mut(f);
        r[la] = r[la] * Quat::from_rotation_y(0.3 * f as f32);
        r[hips] = Quat::from_rotation_y(0.2 * f as f32);
        clip.translations_at_mut(f)[hips] += Vec3::new(0.1 * f as f32, -0.05 * f as f32, 0.0);
    }
    let out = skeletal_copy(&s, &map, &clip, &s, &map).unwrap();
    for f in 0..3 {
        let a = fk::global_pose(&s, &clip, f);
        let b = fk::global_pose(&s, &out, f);
        for j in 0..s.len() {
            let d = Vec3::from(a[j].translation).distance(Vec3::from(b[j].translation));
            assert!(d < 1e-5, "frame {f} joint {}: {d}", s.names[j]);
        }
    }
}

#[test]
fn t_pose_source_puts_an_a_pose_target_into_t_pose() {
    let (src, src_map) = humanoid(0.0, 1.0);
    let (tgt, tgt_map) = humanoid(45.0, 1.0);
    let clip = Clip::rest(&src, 1, 30.0, "rest");
    let out = skeletal_copy(&src, &src_map, &clip, &tgt, &tgt_map).unwrap();
    let g = fk::global_pose(&tgt, &out, 0);
    for (ua, fa, x) in [
        (ProfileBone::LeftUpperArm, ProfileBone::LeftForearm, 1.0),
        (ProfileBone::RightUpperArm, ProfileBone::RightForearm, -1.0),
    ] {
        let d = dir(&g, tgt_map.get(ua).unwrap(), tgt_map.get(fa).unwrap());
        assert!(d.distance(Vec3::new(x, 0.0, 0.0)) < 1e-5, "{ua:?}: {d}");
    }
    // And the other way: an A-pose source at rest lowers a T-pose target's arms by 45°.
    let clip = Clip::rest(&tgt, 1, 30.0, "rest");
    let out = skeletal_copy(&tgt, &tgt_map, &clip, &src, &src_map).unwrap();
    let g = fk::global_pose(&src, &out, 0);
    let d = dir(
        &g,
        src_map.get(ProfileBone::LeftUpperArm).unwrap(),
        src_map.get(ProfileBone::LeftForearm).unwrap(),
    );
    let want = Vec3::new(1.0, -1.0, 0.0).normalize();
    assert!(d.distance(want) < 1e-5, "{d}");
}

#[test]
fn arm_raised_on_source_is_raised_on_target_with_another_rest_pose() {
    let (src, src_map) = humanoid(0.0, 1.0);
    let (tgt, tgt_map) = humanoid(45.0, 1.3);
    let mut clip = Clip::rest(&src, 1, 30.0, "raise");
    // Raise the left arm straight forward (+Z) in the source.
    let la = src_map.get(ProfileBone::LeftUpperArm).unwrap();
    clip.rotations_at_mut(0)[la] = Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
    let gs = fk::global_pose(&src, &clip, 0);
    let want = dir(&gs, la, src_map.get(ProfileBone::LeftForearm).unwrap());
    assert!(want.distance(Vec3::Z) < 1e-5, "source arm points {want}");
    let out = skeletal_copy(&src, &src_map, &clip, &tgt, &tgt_map).unwrap();
    let gt = fk::global_pose(&tgt, &out, 0);
    let got = dir(
        &gt,
        tgt_map.get(ProfileBone::LeftUpperArm).unwrap(),
        tgt_map.get(ProfileBone::LeftForearm).unwrap(),
    );
    assert!(got.distance(Vec3::Z) < 1e-5, "target arm points {got}");
}

#[test]
fn hip_path_is_scaled_by_hip_height() {
    let (src, src_map) = humanoid(0.0, 1.0);
    let (tgt, tgt_map) = humanoid(0.0, 0.5);
    let hs = src_map.get(ProfileBone::Hips).unwrap();
    let ht = tgt_map.get(ProfileBone::Hips).unwrap();
    let mut clip = Clip::rest(&src, 2, 30.0, "move");
    clip.translations_at_mut(1)[hs] += Vec3::new(0.4, -0.2, 0.2);
    let out = skeletal_copy(&src, &src_map, &clip, &tgt, &tgt_map).unwrap();
    let floor = |s: &tangent::rig::Skeleton| {
        (0..s.len())
            .map(|j| s.rest_position(j).y)
            .fold(f32::INFINITY, f32::min)
    };
    let k = (tgt.rest_position(ht).y - floor(&tgt)) / (src.rest_position(hs).y - floor(&src));
    let p0 = Vec3::from(fk::global_pose(&tgt, &out, 0)[ht].translation);
    let p1 = Vec3::from(fk::global_pose(&tgt, &out, 1)[ht].translation);
    let moved = p1 - p0;
    assert!(
        (p0 - tgt.rest_position(ht)).length() < 1e-5,
        "frame 0 is at rest: {p0}"
    );
    assert!(
        (moved - Vec3::new(0.4, -0.2, 0.2) * k).length() < 1e-5,
        "moved {moved}, k {k}"
    );
}
