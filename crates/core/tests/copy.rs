//! The skeletal copy on hand-built skeletons with known answers.

use tangent_testkit as common;

use common::humanoid;
use glam::{Quat, Vec3};
use tangent_core::retarget::copy::skeletal_copy;
use tangent_core::rig::{fk, Clip, ProfileBone};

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
        r[la] *= Quat::from_rotation_y(0.3 * f as f32);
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
fn hip_path_is_scaled_by_hip_height_and_its_height_by_leg_length() {
    let (src, src_map) = humanoid(0.0, 1.0);
    let (tgt, tgt_map) = humanoid(0.0, 0.5);
    let hs = src_map.get(ProfileBone::Hips).unwrap();
    let ht = tgt_map.get(ProfileBone::Hips).unwrap();
    let mut clip = Clip::rest(&src, 2, 30.0, "move");
    clip.translations_at_mut(1)[hs] += Vec3::new(0.4, -0.2, 0.2);
    let out = skeletal_copy(&src, &src_map, &clip, &tgt, &tgt_map).unwrap();
    let floor = |s: &tangent_core::rig::Skeleton| {
        (0..s.len())
            .map(|j| s.rest_position(j).y)
            .fold(f32::INFINITY, f32::min)
    };
    // Horizontally the path scales by the hip heights; vertically, the body sinks 0.2 m into
    // the floor, as deep in leg lengths (thigh + shin + the ankle's 5 cm).
    let k = (tgt.rest_position(ht).y - floor(&tgt)) / (src.rest_position(hs).y - floor(&src));
    let legs = (0.9 * 0.5 + 0.05) / (0.9 + 0.05);
    let p0 = Vec3::from(fk::global_pose(&tgt, &out, 0)[ht].translation);
    let p1 = Vec3::from(fk::global_pose(&tgt, &out, 1)[ht].translation);
    let moved = p1 - p0;
    assert!(
        (p0 - tgt.rest_position(ht)).length() < 1e-5,
        "frame 0 is at rest: {p0}"
    );
    let want = Vec3::new(0.4 * k, -0.2 * legs, 0.2 * k);
    assert!((moved - want).length() < 1e-5, "moved {moved}, want {want}");
}

/// Knees bent on a body whose legs are proportioned unlike the performer's (the pelvis and
/// the ankle do not scale with the legs here): the hips' path scaled by hip heights alone
/// would float the feet off the floor; the copy keeps them on it.
#[test]
fn bent_knees_on_other_proportions_keep_the_feet_on_the_floor() {
    let (src, src_map) = humanoid(0.0, 1.0);
    let (tgt, tgt_map) = humanoid(0.0, 0.5);
    let j = |b| src_map.get(b).unwrap();
    let mut clip = Clip::rest(&src, 2, 30.0, "crouch");
    // Thighs forward 50°, shins back 100°: a crouch; the hips lowered until the feet meet
    // the floor again.
    for (t, s) in [
        (ProfileBone::LeftThigh, ProfileBone::LeftShin),
        (ProfileBone::RightThigh, ProfileBone::RightShin),
    ] {
        clip.rotations_at_mut(1)[j(t)] = Quat::from_rotation_x(-50f32.to_radians());
        clip.rotations_at_mut(1)[j(s)] = Quat::from_rotation_x(100f32.to_radians());
    }
    let lowest =
        |s: &tangent_core::rig::Skeleton, map: &tangent_core::rig::BoneMap, c: &Clip, f| {
            let g = fk::global_pose(s, c, f);
            [ProfileBone::LeftFoot, ProfileBone::LeftToe]
                .iter()
                .map(|b| g[map.get(*b).unwrap()].translation.y)
                .fold(f32::INFINITY, f32::min)
        };
    let drop = lowest(&src, &src_map, &clip, 1) - lowest(&src, &src_map, &clip, 0);
    clip.translations_at_mut(1)[j(ProfileBone::Hips)].y -= drop;
    assert!((lowest(&src, &src_map, &clip, 1) - lowest(&src, &src_map, &clip, 0)).abs() < 1e-5);
    let out = skeletal_copy(&src, &src_map, &clip, &tgt, &tgt_map).unwrap();
    let still = lowest(&tgt, &tgt_map, &out, 1) - lowest(&tgt, &tgt_map, &out, 0);
    assert!(
        still.abs() < 1e-4,
        "the target's feet moved {still} m off the floor"
    );
}

/// A BVH of joints `(name, parent, offset in cm)`, three frames of the zero pose.
fn bvh_text(joints: &[(&str, Option<usize>, [f32; 3])]) -> String {
    fn emit(j: &[(&str, Option<usize>, [f32; 3])], i: usize, out: &mut String) {
        let (name, parent, o) = j[i];
        out.push_str(&format!(
            "{} {name}\n{{\nOFFSET {} {} {}\nCHANNELS {}\n",
            if parent.is_none() { "ROOT" } else { "JOINT" },
            o[0],
            o[1],
            o[2],
            if parent.is_none() {
                "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
            } else {
                "3 Zrotation Xrotation Yrotation"
            }
        ));
        let kids: Vec<usize> = (0..j.len()).filter(|k| j[*k].1 == Some(i)).collect();
        if kids.is_empty() {
            out.push_str("End Site\n{\nOFFSET 0 5 0\n}\n");
        }
        for k in kids {
            emit(j, k, out);
        }
        out.push_str("}\n");
    }
    let mut out = String::from("HIERARCHY\n");
    emit(joints, 0, &mut out);
    let values = 3 * joints.len() + 3;
    out.push_str("MOTION\nFrames: 3\nFrame Time: 0.0333333\n");
    for _ in 0..3 {
        out.push_str(&vec!["0"; values].join(" "));
        out.push('\n');
    }
    out
}

fn scene_with_motion(
    text: &str,
    name: &str,
) -> Result<tangent_core::retarget::scene::Scene, tangent_core::retarget::scene::SceneError> {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(name);
    std::fs::write(&file, text).unwrap();
    tangent_core::retarget::scene::Scene::load(&tangent_core::retarget::scene::SceneSpec {
        source: "builtin:slim".into(),
        motion: Some(file),
        target: "builtin:heavy".into(),
        ..Default::default()
    })
}

#[test]
fn a_skeleton_that_is_no_humanoid_gets_an_error_saying_what_was_expected() {
    let chain: Vec<(&str, Option<usize>, [f32; 3])> = (0..8)
        .map(|i| {
            let names = ["a", "b", "c", "d", "e", "f", "g", "h"];
            (
                names[i],
                i.checked_sub(1),
                [0.0, if i == 0 { 100.0 } else { 10.0 }, 0.0],
            )
        })
        .collect();
    let e = scene_with_motion(&bvh_text(&chain), "snake.bvh").unwrap_err();
    assert!(
        matches!(&e, tangent_core::retarget::scene::SceneError::Reference { path, .. } if path.ends_with("snake.bvh")),
        "{e:?}"
    );
    let e = e.to_string();
    assert!(e.contains("snake.bvh"), "{e}");
    assert!(e.contains("expected a humanoid skeleton"), "{e}");
    assert!(e.contains("bone map"), "{e}");
}

#[test]
fn a_motion_without_legs_copies_and_says_the_legs_keep_their_rest_pose() {
    let upper: &[(&str, Option<usize>, [f32; 3])] = &[
        ("Hips", None, [0.0, 100.0, 0.0]),
        ("Spine", Some(0), [0.0, 10.0, 0.0]),
        ("Chest", Some(1), [0.0, 15.0, 0.0]),
        ("Neck", Some(2), [0.0, 20.0, 0.0]),
        ("Head", Some(3), [0.0, 10.0, 0.0]),
        ("LeftShoulder", Some(2), [5.0, 18.0, 0.0]),
        ("LeftArm", Some(5), [12.0, 0.0, 0.0]),
        ("LeftForeArm", Some(6), [28.0, 0.0, 0.0]),
        ("LeftHand", Some(7), [25.0, 0.0, 0.0]),
        ("RightShoulder", Some(2), [-5.0, 18.0, 0.0]),
        ("RightArm", Some(9), [-12.0, 0.0, 0.0]),
        ("RightForeArm", Some(10), [-28.0, 0.0, 0.0]),
        ("RightHand", Some(11), [-25.0, 0.0, 0.0]),
    ];
    let scene = scene_with_motion(&bvh_text(upper), "upper_body.bvh").unwrap();
    assert!(
        scene
            .notes
            .iter()
            .any(|n| n.contains("upper_body.bvh") && n.contains("no legs")),
        "{:?}",
        scene.notes
    );
    // The legs of the body that wears it keep their rest pose under the hips.
    let s = &scene.source.skeleton;
    for b in [
        ProfileBone::LeftThigh,
        ProfileBone::LeftShin,
        ProfileBone::RightFoot,
    ] {
        let j = scene.source_map.get(b).unwrap();
        let local = scene.source_clip.rotations_at(1)[j];
        assert!(
            local.angle_between(s.rest_local[j].rotation) < 1e-4,
            "{b:?} moved from its rest"
        );
    }
}
