//! Copies broken on purpose, each the way a new pipeline's files broke them (issue 26), must
//! be flagged in the report's warning and miss the corpus bounds (`cli::fidelity_bench::miss`),
//! where a copy that is right passes: a body that floats, one that lies down, a limb mapped one
//! joint off, a motion that lies down with its performer. The built-in scene suffices; no
//! shared data is needed.

use glam::{Quat, Vec3};
use tangent::cli::fidelity_bench::{map_miss, miss};
use tangent_core::io::conventions::turned_copy;
use tangent_core::io::load;
use tangent_core::perception::measures::fidelity::{fidelity, Fidelity};
use tangent_core::retarget::report::fidelity_warning;
use tangent_core::retarget::scene::{MapOverride, MapOverrides, Scene, SceneSpec};
use tangent_core::rig::{Clip, ProfileBone};
use tangent_testkit as common;

/// The copy's fidelity to the performer.
fn copy_fidelity(scene: &Scene, copy: &Clip) -> Fidelity {
    fidelity(&scene.performance(), &scene.target_performance(copy)).expect("bones to compare")
}

/// The hips of `clip` lifted by `metres` in every frame (a root translation in world space on
/// the built-in bodies, whose hips are the root).
fn lifted(scene: &Scene, clip: &Clip, metres: f32) -> Clip {
    let mut out = clip.clone();
    let hips = scene.target_map.get(ProfileBone::Hips).unwrap();
    for f in 0..out.frame_count() {
        out.translations_at_mut(f)[hips] += Vec3::Y * metres;
    }
    out
}

#[test]
fn a_right_copy_passes_and_a_floating_one_is_flagged() {
    let scene = common::builtin_scene("builtin:walk", "builtin:heavy");
    let right = copy_fidelity(&scene, &scene.copy);
    assert_eq!(miss(true, &right), None, "{right:?}");
    assert_eq!(fidelity_warning(&right), None);
    let g = right.placement.ground.expect("feet on the floor");
    assert!(g.p95_pct < 0.5, "{g:?}");
    // 10 cm up: every bone points as before, but the feet leave the floor.
    let floating = copy_fidelity(&scene, &lifted(&scene, &scene.copy, 0.1));
    assert!(floating.mean_deg < 0.5, "{floating:?}");
    let why = miss(true, &floating).expect("a floating copy misses");
    assert!(why.contains("floats"), "{why}");
    assert!(fidelity_warning(&floating).unwrap().contains("floats"));
    // 10 cm down: it sinks.
    let sinking = copy_fidelity(&scene, &lifted(&scene, &scene.copy, -0.1));
    assert!(miss(true, &sinking).unwrap().contains("sinks"));
}

#[test]
fn a_copy_that_lies_down_where_its_performer_stands_is_flagged() {
    let scene = common::builtin_scene("builtin:walk", "builtin:heavy");
    let mut lying = scene.copy.clone();
    let hips = scene.target_map.get(ProfileBone::Hips).unwrap();
    for f in 0..lying.frame_count() {
        let r = &mut lying.rotations_at_mut(f)[hips];
        *r = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2) * *r;
    }
    let f = copy_fidelity(&scene, &lying);
    let why = miss(true, &f).expect("a lying copy misses");
    assert!(why.contains("tips over"), "{why}");
    assert!(f.tilt_deg > 80.0, "{f:?}");
}

#[test]
fn a_motion_lying_down_with_its_performer_is_flagged() {
    // The walk's performer turned to lie along +Z, its rest pose too: a Z-up file read as
    // Y-up, before the importer decides the up axis from the data.
    let body = load::load_character(std::path::Path::new("builtin:slim")).unwrap();
    let mut motion = load::load_motion(std::path::Path::new("builtin:walk"), None).unwrap();
    let turn = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let sk = motion.performer.skeleton.clone();
    motion.performer.skeleton = turned_copy(&sk, turn);
    for q in &mut motion.clip.rotations {
        *q = (turn * *q * turn.inverse()).normalize();
    }
    for t in &mut motion.clip.translations {
        *t = turn * *t;
    }
    let spec = SceneSpec {
        source: "builtin:slim".into(),
        motion: Some("lying.bvh".into()),
        target: "builtin:heavy".into(),
        ..SceneSpec::default()
    };
    let heavy = load::load_character(std::path::Path::new("builtin:heavy"))
        .unwrap()
        .character;
    let scene = Scene::from_loaded(
        &spec,
        &MapOverrides::default(),
        &body,
        Some(&motion),
        &heavy,
    )
    .unwrap();
    let f = copy_fidelity(&scene, &scene.copy);
    // The copy follows its performer faithfully, lying down with it.
    assert!(f.mean_deg < 1.0, "{f:?}");
    let why = miss(true, &f).expect("a copy lying down with its performer misses");
    assert!(why.contains("lies down with the performer"), "{why}");
}

#[test]
fn an_upper_arm_mapped_to_the_collar_is_flagged() {
    let right = common::builtin_scene("builtin:walk", "builtin:heavy");
    let mut map = right.target_map.clone();
    let collar = map.get(ProfileBone::LeftShoulder).expect("a collar");
    map.set(ProfileBone::LeftUpperArm, Some(collar));
    map.set(ProfileBone::LeftShoulder, None);
    let spec = SceneSpec {
        source: "builtin:slim".into(),
        motion: Some("builtin:walk".into()),
        target: "builtin:heavy".into(),
        ..SceneSpec::default()
    };
    let maps = MapOverrides {
        target: Some(MapOverride::Map(Box::new(map))),
        ..MapOverrides::default()
    };
    let scene = Scene::load_with(&spec, &maps).unwrap();
    // The map's check says so, naming the joint inside the bone…
    assert!(
        scene
            .notes
            .iter()
            .any(|n| n.contains("left arm") && n.contains("one joint too high")),
        "{:?}",
        scene.notes
    );
    // … and the corpus misses it. Fidelity cannot: it measures the target by its own map,
    // along which the copy aligned the collar-to-elbow line as the upper arm.
    let why = map_miss(&scene).expect("a collar taken for the upper arm misses");
    assert!(why.starts_with("target's bone map: left arm"), "{why}");
    assert_eq!(map_miss(&right), None);
}
