//! The reference pose (`rig::reference`) on skeletons with known answers, and on the real
//! motion capture in `../shared/data`: a MotionBuilder-style skeleton whose zero pose lies
//! along X copies exactly like the clean skeleton it was made from, and the reference of a
//! skeleton is the same whatever clip it comes with.

use tangent_testkit as common;

use common::humanoid;
use glam::{Quat, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};
use tangent_core::io::load;
use tangent_core::perception::measures::fidelity::{fidelity, Performance};
use tangent_core::retarget::copy::{copy_with_references, CopySide};
use tangent_core::rig::reference::ReferenceKind;
use tangent_core::rig::{
    fk, BoneMap, Clip, ProfileBone, Reference, RestChoice, Skeleton, Transform,
};

/// A clip on the clean T-pose humanoid: knees and elbows bend (shins back, forearms
/// forward), arms swing down and up, the feet stay level, the hips walk forward and turn a
/// little. Frames at the start and end stand straight.
fn clean_clip(s: &Skeleton, map: &BoneMap, frames: usize) -> Clip {
    use ProfileBone::*;
    let mut clip = Clip::rest(s, frames, 30.0, "moves");
    let j = |b| map.get(b).unwrap();
    for f in 0..frames {
        let t = f as f32 / (frames - 1) as f32;
        let bend = (PI * t).sin().powi(2);
        let r = clip.rotations_at_mut(f);
        r[j(LeftShin)] = Quat::from_rotation_x(0.7 * bend);
        r[j(RightShin)] = Quat::from_rotation_x(0.5 * bend);
        r[j(LeftForearm)] = Quat::from_rotation_y(-1.2 * bend);
        r[j(RightForearm)] = Quat::from_rotation_y(0.9 * bend);
        r[j(LeftUpperArm)] = Quat::from_rotation_z(-bend);
        r[j(RightUpperArm)] = Quat::from_rotation_z(0.8 * bend) * Quat::from_rotation_y(0.3 * bend);
        r[j(LeftThigh)] = Quat::from_rotation_x(-0.4 * bend);
        // The feet stay level, so their toes never dip below the floor.
        r[j(LeftFoot)] = Quat::from_rotation_x(-0.3 * bend);
        r[j(RightFoot)] = Quat::from_rotation_x(-0.5 * bend);
        r[j(Hips)] = Quat::from_rotation_y(0.3 * bend);
        clip.translations_at_mut(f)[j(Hips)].z += 0.5 * t;
    }
    clip
}

/// The same skeleton and motion written the way MotionBuilder exports it: every joint's frame
/// turned so its bone runs along its local X, with a twist about X from `twists` (quarter
/// turns, as joint orients come), the zero pose meaningless, the standing pose carried by the
/// channels. World positions of every joint are unchanged.
fn motionbuilder_style(s: &Skeleton, map: &BoneMap, clip: &Clip) -> (Skeleton, Clip) {
    let n = s.len();
    let world_rest: Vec<Quat> = {
        let mut g = vec![Quat::IDENTITY; n];
        for j in 0..n {
            g[j] = match s.parents[j] {
                Some(p) => g[p] * s.rest_local[j].rotation,
                None => s.rest_local[j].rotation,
            };
        }
        g
    };
    // Per joint the orient O: maps local +X onto the bone (towards its first child), then a
    // quarter-turn twist chosen by joint index.
    let orient: Vec<Quat> = (0..n)
        .map(|j| {
            let child = s.children(j).next();
            let dir = child
                .map(|c| (s.rest_position(c) - s.rest_position(j)).normalize())
                .unwrap_or(Vec3::X);
            let align = if dir.dot(Vec3::X) < -0.999 {
                Quat::from_rotation_y(PI)
            } else {
                Quat::from_rotation_arc(Vec3::X, dir)
            };
            let twist = [0.0, FRAC_PI_2, PI, -FRAC_PI_2][j % 4];
            world_rest[j] * world_rest[j].inverse() * align * Quat::from_rotation_x(twist)
        })
        .collect();
    let _ = map;
    let parent_orient = |j: usize| s.parents[j].map(|p| orient[p]).unwrap_or(Quat::IDENTITY);
    let rest: Vec<Transform> = (0..n)
        .map(|j| {
            Transform::from_translation_rotation(
                parent_orient(j).inverse()
                    * (world_rest_parent(s, j) * s.rest_local[j].translation),
                Quat::IDENTITY,
            )
        })
        .collect();
    let g = Skeleton::new(s.names.clone(), s.parents.clone(), rest);
    let mut out = clip.clone();
    for f in 0..clip.frame_count() {
        // World rotations of the clean clip, then locals of the turned frames.
        let lr = clip.rotations_at(f);
        let mut w = vec![Quat::IDENTITY; n];
        for j in 0..n {
            w[j] = match s.parents[j] {
                Some(p) => w[p] * lr[j],
                None => lr[j],
            };
        }
        for j in 0..n {
            let wp = s.parents[j]
                .map(|p| w[p] * orient[p])
                .unwrap_or(Quat::IDENTITY);
            out.rotations_at_mut(f)[j] = (wp.inverse() * w[j] * orient[j]).normalize();
            let pt = s.parents[j].map(|p| w[p]).unwrap_or(Quat::IDENTITY);
            let t = clip.translations_at(f)[j];
            out.translations_at_mut(f)[j] = wp.inverse() * (pt * t);
        }
    }
    (g, out)
}

/// The world rotation of joint `j`'s parent at rest.
fn world_rest_parent(s: &Skeleton, j: usize) -> Quat {
    let mut q = Quat::IDENTITY;
    let mut chain = Vec::new();
    let mut cur = s.parents[j];
    while let Some(c) = cur {
        chain.push(c);
        cur = s.parents[c];
    }
    for c in chain.into_iter().rev() {
        q *= s.rest_local[c].rotation;
    }
    q
}

fn positions(s: &Skeleton, clip: &Clip, f: usize) -> Vec<Vec3> {
    fk::global_pose(s, clip, f)
        .iter()
        .map(|m| Vec3::from(m.translation))
        .collect()
}

#[test]
fn a_motionbuilder_style_zero_pose_copies_like_its_clean_skeleton() {
    let (clean, map) = humanoid(0.0, 1.0);
    let clip = clean_clip(&clean, &map, 90);
    let (mb, mb_clip) = motionbuilder_style(&clean, &map, &clip);
    // The rewrite keeps every joint where it was, and the zero pose is not a standing body.
    for f in [0, 45, 89] {
        let (a, b) = (positions(&clean, &clip, f), positions(&mb, &mb_clip, f));
        for j in 0..clean.len() {
            assert!(
                a[j].distance(b[j]) < 1e-4,
                "frame {f} joint {}",
                clean.names[j]
            );
        }
    }
    let clean_ref = Reference::build(&clean, &map, Some(&clip), RestChoice::Auto).unwrap();
    let mb_ref = Reference::build(&mb, &map, Some(&mb_clip), RestChoice::Auto).unwrap();
    assert_eq!(clean_ref.kind, ReferenceKind::StandingRest);
    assert_eq!(mb_ref.kind, ReferenceKind::Built, "{:?}", mb_ref.notes);

    let (target, target_map) = humanoid(45.0, 1.3);
    let target_ref = Reference::build(&target, &target_map, None, RestChoice::Auto).unwrap();
    let onto = CopySide {
        skeleton: &target,
        map: &target_map,
        reference: &target_ref,
    };
    let from_clean = copy_with_references(
        CopySide {
            skeleton: &clean,
            map: &map,
            reference: &clean_ref,
        },
        &clip,
        onto,
    )
    .unwrap();
    let from_mb = copy_with_references(
        CopySide {
            skeleton: &mb,
            map: &map,
            reference: &mb_ref,
        },
        &mb_clip,
        onto,
    )
    .unwrap();
    for f in 0..clip.frame_count() {
        let a = fk::global_pose(&target, &from_clean, f);
        let b = fk::global_pose(&target, &from_mb, f);
        for j in 0..target.len() {
            let d = Vec3::from(a[j].translation).distance(Vec3::from(b[j].translation));
            assert!(d < 2e-3, "frame {f} joint {}: {d} m apart", target.names[j]);
            let (_, ra, _) = a[j].to_scale_rotation_translation();
            let (_, rb, _) = b[j].to_scale_rotation_translation();
            let deg = ra.angle_between(rb).to_degrees();
            assert!(
                deg < 1.0,
                "frame {f} joint {}: turned {deg}° apart",
                target.names[j]
            );
        }
    }
    // Measured from its zero pose as it stands, the same performer copies far off: what the
    // built reference is for.
    let zero_ref = Reference::build(&mb, &map, Some(&mb_clip), RestChoice::AsIs).unwrap();
    let from_zero = copy_with_references(
        CopySide {
            skeleton: &mb,
            map: &map,
            reference: &zero_ref,
        },
        &mb_clip,
        onto,
    )
    .unwrap();
    let worst = (0..target.len())
        .map(|j| {
            let a = fk::global_pose(&target, &from_clean, 45)[j]
                .to_scale_rotation_translation()
                .1;
            let b = fk::global_pose(&target, &from_zero, 45)[j]
                .to_scale_rotation_translation()
                .1;
            a.angle_between(b).to_degrees()
        })
        .fold(0.0f32, f32::max);
    assert!(worst > 30.0, "the zero pose copies within {worst}°");
    // And the copy is faithful to the MotionBuilder-style performer.
    let fid = fidelity(
        &Performance {
            skeleton: &mb,
            map: &map,
            clip: &mb_clip,
            reference: &mb_ref,
        },
        &Performance {
            skeleton: &target,
            map: &target_map,
            clip: &from_mb,
            reference: &target_ref,
        },
    )
    .unwrap();
    assert!(fid.mean_deg < 1.0 && fid.max_deg < 3.0, "{fid:?}");
    assert!(fid.wrung.is_empty() && fid.heading_deg < 0.5, "{fid:?}");
}

#[test]
fn an_a_pose_body_is_turned_into_a_t_pose_keeping_its_twists() {
    let (s, map) = humanoid(45.0, 1.0);
    let r = Reference::build(&s, &map, None, RestChoice::Auto).unwrap();
    assert_eq!(r.kind, ReferenceKind::StandingRest);
    for (b, x) in [
        (ProfileBone::LeftUpperArm, 1.0),
        (ProfileBone::RightUpperArm, -1.0),
    ] {
        let d = r.bone_direction(&s, &map, b).unwrap();
        assert!(
            d.distance(Vec3::new(x, 0.0, 0.0)) < 1e-5,
            "{b:?} points {d}"
        );
        // The arm was lowered by 45° about Z: raising it back is the same turn, no twist.
        let j = map.get(b).unwrap();
        let bind = s.global_rest[j].to_scale_rotation_translation().1;
        let back = Quat::from_rotation_z(x * 45f32.to_radians());
        assert!(
            r.global_rotations[j].angle_between(back * bind) < 1e-4,
            "{b:?}"
        );
    }
    assert!(r.facing.distance(Vec3::Z) < 1e-6);
    assert!(
        (r.hip_height - 1.0).abs() < 0.02,
        "hip height {}",
        r.hip_height
    );
}

#[test]
fn a_body_turned_away_is_measured_from_a_reference_that_faces_plus_z() {
    let (s, map) = humanoid(0.0, 1.0);
    let mut turned = s.clone();
    turned.rest_local[0].rotation = Quat::from_rotation_y(PI * 0.75);
    turned.update_global_rest();
    let r = Reference::build(&turned, &map, None, RestChoice::Auto).unwrap();
    let rest = r.rest_facing.unwrap();
    assert!(rest.distance(Quat::from_rotation_y(PI * 0.75) * Vec3::Z) < 1e-5);
    let p: Vec<Vec3> = r.positions.clone();
    let frame = tangent_core::rig::body_frame::BodyFrame::of_positions(&p, &map).unwrap();
    assert!(
        frame.forward.distance(Vec3::Z) < 1e-4,
        "{:?}",
        frame.forward
    );
}

#[test]
fn a_chosen_frame_is_taken_as_it_is_and_one_past_the_end_is_refused() {
    let (s, map) = humanoid(0.0, 1.0);
    let clip = clean_clip(&s, &map, 30);
    let r = Reference::build(&s, &map, Some(&clip), RestChoice::Frame(15)).unwrap();
    assert_eq!(r.kind, ReferenceKind::Frame(15));
    assert_eq!(r.local_rotations, clip.rotations_at(15).to_vec());
    let e = Reference::build(&s, &map, Some(&clip), RestChoice::Frame(30)).unwrap_err();
    assert!(e.to_string().contains("30"), "{e}");
    let as_is = Reference::build(&s, &map, Some(&clip), RestChoice::AsIs).unwrap();
    assert_eq!(as_is.kind, ReferenceKind::AsIs);
    assert!(as_is.local_rotations.iter().all(|q| *q == Quat::IDENTITY));
}

#[test]
fn a_skeleton_without_sides_or_hips_gets_an_error_that_says_so() {
    let (s, map) = humanoid(0.0, 1.0);
    let mut no_sides = map.clone();
    for b in ProfileBone::ALL {
        if b.side() != tangent_core::rig::profile::Side::Centre {
            no_sides.set(b, None);
        }
    }
    let e = Reference::build(&s, &no_sides, None, RestChoice::Auto).unwrap_err();
    assert!(e.to_string().contains("left–right pair"), "{e}");
    let mut no_hips = map.clone();
    no_hips.set(ProfileBone::Hips, None);
    let e = Reference::build(&s, &no_hips, None, RestChoice::Auto).unwrap_err();
    assert!(e.to_string().contains("hips"), "{e}");
}

/// Per profile bone both map, the largest angle between the reference global rotations that
/// two clips of one rig give (each with its own map: files of one rig can differ by a joint).
fn worst_difference(a: &(Reference, BoneMap), b: &(Reference, BoneMap)) -> (ProfileBone, f32) {
    ProfileBone::ALL
        .iter()
        .filter_map(|bone| {
            let (ja, jb) = (a.1.get(*bone)?, b.1.get(*bone)?);
            Some((
                *bone,
                a.0.global_rotations[ja]
                    .angle_between(b.0.global_rotations[jb])
                    .to_degrees(),
            ))
        })
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap()
}

#[test]
fn the_reference_of_a_mocap_skeleton_does_not_depend_on_the_clip() {
    let Some(dir) = common::shared_data() else {
        return;
    };
    let sets: [(&str, &[&str]); 2] = [
        (
            "motions",
            &[
                "002_01.bvh",
                "002_08.bvh",
                "002_10.bvh",
                "005_02.bvh",
                "005_03.bvh",
            ],
        ),
        (
            "motions/bandai",
            &[
                "dataset-1_bow_normal_001.bvh",
                "dataset-1_byebye_happy_001.bvh",
                "dataset-1_guide_tired_001.bvh",
                "dataset-1_punch_normal_001.bvh",
                "dataset-2_raise-up-both-hands_feminine_001.bvh",
                "dataset-2_wave-right-hand_feminine_001.bvh",
            ],
        ),
    ];
    for (folder, files) in sets {
        let loaded: Vec<_> = files
            .iter()
            .map(|f| load::load_motion(&dir.join(folder).join(f), None).unwrap())
            .collect();
        let build = |k: usize, choice| {
            let s = &loaded[k].performer.skeleton;
            let map = BoneMap::detect(s);
            let r = Reference::build(s, &map, Some(&loaded[k].clip), choice).unwrap();
            (r, map)
        };
        let first = build(0, RestChoice::Auto);
        assert_eq!(first.0.kind, ReferenceKind::Built, "{folder}");
        let first_frame0 = build(0, RestChoice::Frame(0));
        let mut frame0_worst = 0.0f32;
        for k in 1..loaded.len() {
            let (bone, deg) = worst_difference(&first, &build(k, RestChoice::Auto));
            println!(
                "{folder}: {} vs {}: worst {bone:?} {deg:.1}°",
                files[0], files[k]
            );
            assert!(deg < 8.0, "{}: {bone:?} differs by {deg:.1}°", files[k]);
            let (_, d0) = worst_difference(&first_frame0, &build(k, RestChoice::Frame(0)));
            frame0_worst = frame0_worst.max(d0);
        }
        // The old rule, a clip's first frame as the reference, differs from clip to clip by
        // far more: what this test guards against.
        println!("{folder}: first frames as references differ by up to {frame0_worst:.1}°");
        assert!(frame0_worst > 15.0, "{folder}: {frame0_worst}");
    }
}
