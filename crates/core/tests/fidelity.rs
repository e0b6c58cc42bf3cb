//! The copy-fidelity measure on motions with known answers: a copy onto itself scores zero,
//! a body turned about the vertical shows as heading (not as error), a body tipped over as
//! tilt, and a limb wrung about its own axis as twist and a wrung limb while its direction
//! stays perfect.

use tangent_testkit as common;

use common::humanoid;
use glam::{Quat, Vec3};
use tangent_core::perception::measures::fidelity::{fidelity, Fidelity, Performance, WRUNG_DEG};
use tangent_core::rig::{BoneMap, Clip, ProfileBone, Reference, RestChoice, Skeleton};

/// A walk-like clip: arms and legs swing, elbows and knees bend.
fn motion(s: &Skeleton, map: &BoneMap) -> Clip {
    use ProfileBone::*;
    let frames = 40;
    let mut clip = Clip::rest(s, frames, 30.0, "swing");
    let j = |b| map.get(b).unwrap();
    for f in 0..frames {
        let a = (f as f32 / 6.0).sin();
        let r = clip.rotations_at_mut(f);
        r[j(LeftThigh)] = Quat::from_rotation_x(0.5 * a);
        r[j(RightThigh)] = Quat::from_rotation_x(-0.5 * a);
        r[j(LeftShin)] = Quat::from_rotation_x(0.4 * (1.0 + a));
        r[j(LeftUpperArm)] = Quat::from_rotation_z(-1.2) * Quat::from_rotation_y(0.3 * a);
        r[j(RightUpperArm)] = Quat::from_rotation_z(1.2);
        r[j(LeftForearm)] = Quat::from_rotation_y(-0.6 * (1.0 + a));
    }
    clip
}

fn measure(s: &Skeleton, map: &BoneMap, performer: &Clip, result: &Clip) -> Fidelity {
    let reference = Reference::build(s, map, None, RestChoice::Auto).unwrap();
    let side = |clip| Performance {
        skeleton: s,
        map,
        clip,
        reference: &reference,
    };
    fidelity(&side(performer), &side(result)).unwrap()
}

#[test]
fn a_motion_against_itself_scores_zero() {
    let (s, map) = humanoid(0.0, 1.0);
    let clip = motion(&s, &map);
    let f = measure(&s, &map, &clip, &clip);
    assert!(
        f.max_deg < 0.05 && f.tilt_deg < 0.05 && f.heading_deg < 0.05,
        "{f:?}"
    );
    assert!(f.wrung.is_empty() && f.worst.is_empty());
    assert_eq!(f.per_frame_deg.len(), clip.frame_count());
    for name in ["torso", "head", "left_forearm", "right_shin", "left_foot"] {
        assert!(f.per_bone.contains_key(name), "{name} compared");
    }
}

#[test]
fn a_turn_about_the_vertical_is_heading_not_error() {
    let (s, map) = humanoid(0.0, 1.0);
    let clip = motion(&s, &map);
    let mut turned = clip.clone();
    let hips = map.get(ProfileBone::Hips).unwrap();
    for f in 0..turned.frame_count() {
        let r = &mut turned.rotations_at_mut(f)[hips];
        *r = Quat::from_rotation_y(std::f32::consts::PI) * *r;
    }
    let f = measure(&s, &map, &clip, &turned);
    assert!((f.heading_deg - 180.0).abs() < 0.1, "{f:?}");
    assert!(f.max_deg < 0.1 && f.tilt_deg < 0.1, "{f:?}");
}

#[test]
fn a_body_tipped_over_shows_as_tilt_of_the_same_angle() {
    let (s, map) = humanoid(0.0, 1.0);
    let clip = motion(&s, &map);
    let mut tipped = clip.clone();
    let hips = map.get(ProfileBone::Hips).unwrap();
    // Frame 0 stands (the heading is aligned there), then the whole body leans 10° forward.
    for f in 1..tipped.frame_count() {
        let r = &mut tipped.rotations_at_mut(f)[hips];
        *r = Quat::from_rotation_x(10f32.to_radians()) * *r;
    }
    let f = measure(&s, &map, &clip, &tipped);
    assert!((f.tilt_deg - 10.0).abs() < 0.2, "tilt {}", f.tilt_deg);
    let torso = f.per_bone["torso"].direction;
    assert!((torso.max_deg - 10.0).abs() < 0.2, "{torso:?}");
    assert!(f.wrung.is_empty());
}

#[test]
fn a_limb_wrung_about_its_own_axis_keeps_its_direction_and_is_flagged() {
    // Blender's world-space Copy Rotation turns thighs about 155° about their own axis while
    // every direction stays right: twist sees it, direction cannot.
    let (s, map) = humanoid(0.0, 1.0);
    let clip = motion(&s, &map);
    let mut wrung = clip.clone();
    for b in [ProfileBone::LeftThigh, ProfileBone::RightThigh] {
        let j = map.get(b).unwrap();
        for f in 0..wrung.frame_count() {
            let r = &mut wrung.rotations_at_mut(f)[j];
            // The thigh runs along −Y in its own space at rest.
            *r *= Quat::from_axis_angle(-Vec3::Y, 155f32.to_radians());
        }
    }
    let f = measure(&s, &map, &clip, &wrung);
    assert_eq!(
        f.wrung,
        vec!["left_thigh".to_string(), "right_thigh".to_string()]
    );
    for b in ["left_thigh", "right_thigh"] {
        let bone = &f.per_bone[b];
        assert!(bone.direction.max_deg < 0.05, "{b}: {:?}", bone.direction);
        let twist = bone.twist.unwrap();
        assert!((twist.max_deg - 155.0).abs() < 0.2, "{b}: {twist:?}");
        assert!(twist.max_deg > WRUNG_DEG);
    }
    // The shins below turn with them: their direction is off, their own twist is not.
    let shin = &f.per_bone["left_shin"];
    assert!(shin.twist.unwrap().max_deg < 0.1, "{shin:?}");
}

#[test]
fn a_forearm_turned_by_a_known_angle_shows_that_twist() {
    let (s, map) = humanoid(0.0, 1.0);
    let clip = motion(&s, &map);
    let mut pronated = clip.clone();
    let j = map.get(ProfileBone::LeftForearm).unwrap();
    for f in 0..pronated.frame_count() {
        let r = &mut pronated.rotations_at_mut(f)[j];
        *r *= Quat::from_rotation_x(40f32.to_radians());
    }
    let f = measure(&s, &map, &clip, &pronated);
    let t = f.per_bone["left_forearm"].twist.unwrap();
    assert!(
        (t.mean_deg - 40.0).abs() < 0.1 && (t.max_deg - 40.0).abs() < 0.1,
        "{t:?}"
    );
    assert!(f.wrung.is_empty());
    assert!(f.per_bone["left_forearm"].direction.max_deg < 0.05);
}
