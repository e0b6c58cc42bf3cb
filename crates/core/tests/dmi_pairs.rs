//! The DMI field and pair selection (METHOD.md §4): hand-computed vectors, rigid invariance,
//! and the nearest/farthest choice on a toy configuration with known distances.

use tangent_testkit as common;

use glam::{Mat3, Quat, Vec3};
use std::f32::consts::FRAC_PI_2;
use tangent_core::perception::pairs::{select_pairs, select_pairs_from};
use tangent_core::perception::{
    dmi_field, dmi_frame_into, BodyPart, Pair, PairSet, PairSettings, PartGroup, PosedSensors,
    SensorSet, SensorSettings,
};
use tangent_core::rig::{BoneMap, Character, Clip, ProfileBone};

fn pair(i: u32, j: u32) -> Pair {
    Pair {
        i,
        j,
        observer_part: BodyPart::LeftArm,
        target_part: BodyPart::Torso,
        nearest: true,
        source_min_distance: 0.0,
    }
}

#[test]
fn dmi_is_the_target_in_the_observer_frame() {
    // Sensor 0 at (1,2,3) with its frame turned 90° about Z: tangent +Y, bitangent −X,
    // normal +Z. Sensor 1 one metre along +Y and half a metre up: in 0's frame that is one
    // metre along the tangent and half a metre out along the normal.
    let f0 = Mat3::from_cols(Vec3::Y, -Vec3::X, Vec3::Z);
    let p = [
        Vec3::new(1.0, 2.0, 3.0),
        Vec3::new(1.0, 3.0, 3.5),
        Vec3::new(-1.0, 2.0, 3.0),
    ];
    let frames = [f0, Mat3::IDENTITY, Mat3::IDENTITY];
    let pairs = [pair(0, 1), pair(0, 2), pair(1, 0)];
    let mut out = [Vec3::ZERO; 3];
    dmi_frame_into(&p, &frames, &pairs, &mut out);
    assert!(
        out[0].distance(Vec3::new(1.0, 0.0, 0.5)) < 1e-6,
        "{}",
        out[0]
    );
    // Sensor 2 two metres along −X: along +bitangent.
    assert!(
        out[1].distance(Vec3::new(0.0, 2.0, 0.0)) < 1e-6,
        "{}",
        out[1]
    );
    // From sensor 1 (identity frame) the world offset itself.
    assert!(
        out[2].distance(Vec3::new(0.0, -1.0, -0.5)) < 1e-6,
        "{}",
        out[2]
    );

    // The same through dmi_field, two frames.
    let posed = PosedSensors {
        sensor_count: 3,
        frame_count: 2,
        positions: [p, p].concat(),
        frames: [frames, frames].concat(),
    };
    let set = PairSet {
        pairs: pairs.to_vec(),
    };
    let field = dmi_field(&posed, &set);
    assert_eq!((field.frame_count, field.pair_count), (2, 3));
    assert_eq!(field.at(1), &out);
}

/// A two-bone limb (upper arm and forearm) beside a torso block, skinned by hand.
fn toy_body() -> (Character, BoneMap) {
    use tangent_core::rig::{Skeleton, SkinnedMesh, Transform};
    // Joints: 0 hips (root), 1 spine (0.5 up), 2 upper arm (at 0.3 right of the spine top),
    // 3 forearm (0.3 further), 4 hand (0.3 further).
    let t =
        |x: f32, y: f32| Transform::from_translation_rotation(Vec3::new(x, y, 0.0), Quat::IDENTITY);
    let skeleton = Skeleton::new(
        (0..5).map(|i| format!("j{i}")).collect(),
        vec![None, Some(0), Some(1), Some(2), Some(3)],
        vec![
            t(0.0, 1.0),
            t(0.0, 0.5),
            t(0.3, 0.0),
            t(0.3, 0.0),
            t(0.3, 0.0),
        ],
    );
    let mut map = BoneMap::empty();
    map.set(ProfileBone::Hips, Some(0));
    map.set(ProfileBone::Spine, Some(1));
    map.set(ProfileBone::LeftUpperArm, Some(2));
    map.set(ProfileBone::LeftForearm, Some(3));
    map.set(ProfileBone::LeftHand, Some(4));
    // Two capped tubes: the hips along +Y from (0,1,0) for 0.5, radius 0.15; the arm along +X
    // from (0.3,1.5,0) for 0.6, radius 0.05.
    let mut m = SkinnedMesh::default();
    let seg = 16u32;
    let tube = |m: &mut SkinnedMesh,
                start: Vec3,
                axis: Vec3,
                u: Vec3,
                v: Vec3,
                r: f32,
                h: f32,
                joint: &dyn Fn(f32) -> u16| {
        let base = m.positions.len() as u32;
        let rings = 6u32;
        for k in 0..=rings {
            for s in 0..seg {
                let a = std::f32::consts::TAU * (s as f32 + 0.37) / seg as f32;
                let d = a.cos() * u + a.sin() * v;
                let along = h * k as f32 / rings as f32;
                m.positions.push(start + axis * along + d * r);
                m.normals.push(d);
                let mut js = [0u16; 8];
                let mut ws = [0f32; 8];
                js[0] = joint(along / h);
                ws[0] = 1.0;
                m.joints.push(js);
                m.weights.push(ws);
            }
        }
        for k in 0..rings {
            for s in 0..seg {
                let i = |k: u32, s: u32| base + k * seg + s % seg;
                m.triangles.push([i(k, s), i(k, s + 1), i(k + 1, s + 1)]);
                m.triangles.push([i(k, s), i(k + 1, s + 1), i(k + 1, s)]);
            }
        }
    };
    tube(
        &mut m,
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::Y,
        Vec3::Z,
        Vec3::X,
        0.15,
        0.5,
        &|_| 0,
    );
    tube(
        &mut m,
        Vec3::new(0.3, 1.5, 0.0),
        Vec3::X,
        Vec3::Z,
        Vec3::Y,
        0.05,
        0.6,
        &|f| if f < 0.5 { 2 } else { 3 },
    );
    let c = Character {
        name: "toy".into(),
        skeleton,
        meshes: vec![m],
        materials: vec![],
    };
    (c, map)
}

#[test]
fn dmi_is_invariant_to_moving_the_whole_character() {
    let (c, map) = toy_body();
    let st = SensorSettings {
        bones: vec![
            ProfileBone::Hips,
            ProfileBone::LeftUpperArm,
            ProfileBone::LeftForearm,
        ],
        l_count: 3,
        phi_count: 6,
        crown: 0,
    };
    let set = SensorSet::build(&c, &map, &st);
    assert_eq!(
        set.valid_count(),
        set.len(),
        "{:?}",
        set.valid_share_per_bone()
    );
    // Frame 0: the elbow bent; frame 1: the same pose with the whole body turned and moved.
    let mut clip = Clip::rest(&c.skeleton, 2, 30.0, "rigid");
    for f in 0..2 {
        clip.rotations_at_mut(f)[3] = Quat::from_rotation_z(-FRAC_PI_2);
        clip.rotations_at_mut(f)[2] = Quat::from_rotation_y(0.4);
    }
    let turn = Quat::from_euler(glam::EulerRot::YXZ, 1.1, 0.3, -0.6);
    let root = clip.translations_at(0)[0];
    clip.rotations_at_mut(1)[0] = turn * clip.rotations_at(0)[0];
    clip.translations_at_mut(1)[0] = turn * root + Vec3::new(2.0, -0.5, 3.0);
    let posed = set.posed_clip(&c, &clip);
    let pairs = PairSet {
        pairs: (0..set.len() as u32)
            .flat_map(|i| {
                (0..set.len() as u32)
                    .filter(move |j| *j != i)
                    .map(move |j| pair(i, j))
            })
            .collect(),
    };
    let field = dmi_field(&posed, &pairs);
    let mut worst = 0.0f32;
    for (a, b) in field.at(0).iter().zip(field.at(1)) {
        worst = worst.max(a.distance(*b));
    }
    assert!(worst < 1e-4, "DMI changed by {worst} under a rigid motion");
    // And the positions did move.
    assert!(posed.positions_at(0)[0].distance(posed.positions_at(1)[0]) > 0.5);
}

fn toy_settings() -> PairSettings {
    PairSettings {
        groups: vec![PartGroup {
            observer: BodyPart::LeftArm,
            targets: vec![BodyPart::RightArm, BodyPart::Head, BodyPart::Torso],
        }],
        targets_per_part: 20,
        nearest_share: 0.5,
    }
}

/// Sensor 0 observes (left arm) at the origin; 1..=30 on the torso at distance `j` along +X in
/// both frames, except sensor 30 which comes to 0.5 in frame 1 and sensor 11 which sits at 10
/// (a tie with sensor 10); sensor 2 is invalid. 31..=33 on the right arm (33 invalid) at 40,
/// 41, 42; sensor 34 an invalid left-arm observer; no head sensors.
fn toy_configuration() -> (Vec<Option<BodyPart>>, Vec<bool>, Vec<Vec3>) {
    let n = 35;
    let mut parts = vec![None; n];
    let mut valid = vec![true; n];
    parts[0] = Some(BodyPart::LeftArm);
    for p in parts.iter_mut().take(31).skip(1) {
        *p = Some(BodyPart::Torso);
    }
    for p in parts.iter_mut().take(34).skip(31) {
        *p = Some(BodyPart::RightArm);
    }
    parts[34] = Some(BodyPart::LeftArm);
    valid[2] = false;
    valid[33] = false;
    valid[34] = false;
    let mut pos = Vec::new();
    for f in 0..2 {
        for j in 0..n {
            let d = match j {
                0 => 0.0,
                11 => 10.0,
                30 if f == 1 => 0.5,
                1..=30 => j as f32,
                31..=33 => 9.0 + j as f32,
                _ => 100.0,
            };
            pos.push(Vec3::new(d, 0.0, 0.0));
        }
    }
    (parts, valid, pos)
}

#[test]
fn nearest_and_farthest_targets_are_the_expected_ones() {
    let (parts, valid, pos) = toy_configuration();
    let set = select_pairs_from(&parts, &valid, &pos, 2, &toy_settings());
    assert!(set.pairs.iter().all(|p| p.i == 0), "only sensor 0 observes");
    let torso: Vec<&Pair> = set
        .pairs
        .iter()
        .filter(|p| p.target_part == BodyPart::Torso)
        .collect();
    assert_eq!(torso.len(), 20, "L targets on the torso");
    let near: Vec<u32> = torso.iter().filter(|p| p.nearest).map(|p| p.j).collect();
    let far: Vec<u32> = torso.iter().filter(|p| !p.nearest).map(|p| p.j).collect();
    // Nearest by the minimum over the clip: 30 (0.5 in frame 1) first; 2 is invalid; the tie
    // at 10 between sensors 10 and 11 goes to the lower index.
    assert_eq!(near, vec![30, 1, 3, 4, 5, 6, 7, 8, 9, 10]);
    // Farthest by the mean over the clip, among the rest: 29 down to 20 (30's mean is 15.25,
    // and it was taken as nearest anyway; 11 sits at 10).
    assert_eq!(far, vec![29, 28, 27, 26, 25, 24, 23, 22, 21, 20]);
    assert!((torso[0].source_min_distance - 0.5).abs() < 1e-6);
    // The right arm has two valid sensors: fewer than L, all taken.
    let arm: Vec<u32> = set
        .pairs
        .iter()
        .filter(|p| p.target_part == BodyPart::RightArm)
        .map(|p| p.j)
        .collect();
    assert_eq!(arm, vec![31, 32]);
    // No head sensors, no head pairs; nothing touches an invalid sensor.
    assert!(set.pairs.iter().all(|p| p.target_part != BodyPart::Head));
    assert!(set
        .pairs
        .iter()
        .all(|p| valid[p.i as usize] && valid[p.j as usize]));
    assert_eq!(set.len(), 22);
}

#[test]
fn the_nearest_share_moves_the_split() {
    let (parts, valid, pos) = toy_configuration();
    for (share, n_near) in [(0.0f32, 0usize), (0.25, 5), (1.0, 20)] {
        let mut st = toy_settings();
        st.nearest_share = share;
        let set = select_pairs_from(&parts, &valid, &pos, 2, &st);
        let torso: Vec<&Pair> = set
            .pairs
            .iter()
            .filter(|p| p.target_part == BodyPart::Torso)
            .collect();
        assert_eq!(torso.len(), 20);
        assert_eq!(
            torso.iter().filter(|p| p.nearest).count(),
            n_near,
            "share {share}"
        );
        if share == 0.0 {
            // Farthest only: by mean, 29 first, then 28 …; 30 (mean 15.25) ranks after 16.
            let far: Vec<u32> = torso.iter().map(|p| p.j).collect();
            assert_eq!(&far[..3], &[29, 28, 27]);
            assert!(far.contains(&30));
        }
    }
    // L = 3 and an odd share: round(1.5) = 2 nearest, 1 farthest.
    let mut st = toy_settings();
    st.targets_per_part = 3;
    let set = select_pairs_from(&parts, &valid, &pos, 2, &st);
    let torso: Vec<u32> = set
        .pairs
        .iter()
        .filter(|p| p.target_part == BodyPart::Torso)
        .map(|p| p.j)
        .collect();
    assert_eq!(torso, vec![30, 1, 29]);
}

#[test]
fn pairs_on_real_bodies_drop_sensors_invalid_on_either() {
    let (Some(a), Some(b)) = (
        common::character("MH_adult_male_cmu_rig.glb"),
        common::character("CesiumMan.glb"),
    ) else {
        return;
    };
    let load = |p: &std::path::Path| {
        let c = tangent_core::io::gltf_import::load_gltf(p)
            .unwrap()
            .character;
        let m = BoneMap::detect(&c.skeleton);
        (c, m)
    };
    let (ca, ma) = load(&a);
    let (cb, mb) = load(&b);
    let st = SensorSettings::default();
    let sa = SensorSet::build(&ca, &ma, &st);
    let sb = SensorSet::build(&cb, &mb, &st);
    let clip = Clip::rest(&ca.skeleton, 4, 30.0, "rest");
    let posed = sa.posed_clip(&ca, &clip);
    let settings = PairSettings::default();
    let alone = select_pairs(&sa, &posed, None, &settings);
    let both = select_pairs(&sa, &posed, Some(&sb.valid_mask()), &settings);
    println!(
        "adult alone: {} pairs; adult with CesiumMan's mask: {} pairs",
        alone.len(),
        both.len()
    );
    assert!(both.len() < alone.len());
    // The count the problem checks its limit with, before choosing, is the selection's.
    use tangent_core::perception::pairs::pair_count;
    assert_eq!(pair_count(&sa, None, &settings), alone.len());
    assert_eq!(
        pair_count(&sa, Some(&sb.valid_mask()), &settings),
        both.len()
    );
    let vb = sb.valid_mask();
    for p in &both.pairs {
        for k in [p.i, p.j] {
            assert!(sa.sensors[k as usize].valid && vb[k as usize]);
        }
    }
    // At most L per observer and part.
    let mut counts = std::collections::HashMap::new();
    for p in &alone.pairs {
        *counts.entry((p.i, p.target_part)).or_insert(0u32) += 1;
        assert_eq!(
            BodyPart::of(sa.sensors[p.i as usize].bone),
            Some(p.observer_part)
        );
        assert_eq!(
            BodyPart::of(sa.sensors[p.j as usize].bone),
            Some(p.target_part)
        );
    }
    assert!(counts.values().all(|&n| n <= settings.targets_per_part));
    assert!(counts.values().any(|&n| n == settings.targets_per_part));
}
