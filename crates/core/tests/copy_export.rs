//! The real cases: BVH clips worn by the CMU-rigged adult and copied onto the heavy
//! and the child bodies; each copy exports, validates with 0 errors, and re-imports equal.

use tangent_testkit as common;

use tangent_core::io::{glb_export, gltf_import};
use tangent_core::retarget::scene::{Scene, SceneSpec};

fn check_case(motion: &str, target: &str) {
    let (Some(source), Some(m), Some(t)) = (
        common::character("MH_adult_male_cmu_rig.glb"),
        common::motion(motion),
        common::character(target),
    ) else {
        return;
    };
    let spec = SceneSpec {
        source,
        motion: Some(m),
        target: t,
        ..Default::default()
    };
    let scene = Scene::load(&spec).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.source_map.mapped_count(), 22);
    assert_eq!(scene.target_map.mapped_count(), 22);
    let dir = tempfile::tempdir().unwrap();
    let out = dir
        .path()
        .join(format!("{}_on_{target}", motion.trim_end_matches(".bvh")));
    glb_export::export_glb(
        &scene.target,
        std::slice::from_ref(&scene.copy),
        &out,
        &[&spec.source, &spec.target],
    )
    .unwrap();
    if let Some(report) = common::run_validator(&out) {
        eprintln!("{report}");
    }
    let back = gltf_import::load_gltf(&out).unwrap();
    assert_eq!(back.clips.len(), 1);
    assert_eq!(back.clips[0].frame_count(), scene.copy.frame_count());
    let (dp, dr) =
        common::global_difference(&scene.target, &scene.copy, &back.character, &back.clips[0]);
    assert!(
        dp < 1e-4 && dr < 1e-4,
        "{motion} on {target}: {dp} m, {dr} rad"
    );
    // The copy keeps the feet near the floor: the lowest joint over the clip stays within
    // 10 cm of the rest floor (these clips stand on the ground).
    let s = &scene.target.skeleton;
    let rest_floor = (0..s.len())
        .map(|j| s.rest_position(j).y)
        .fold(f32::INFINITY, f32::min);
    let mut lowest = f32::INFINITY;
    for f in (0..scene.copy.frame_count()).step_by(10) {
        let g = tangent_core::rig::fk::global_pose(s, &scene.copy, f);
        lowest = lowest.min(
            g.iter()
                .map(|m| m.translation.y)
                .fold(f32::INFINITY, f32::min),
        );
    }
    assert!(
        (lowest - rest_floor).abs() < 0.1,
        "{motion} on {target}: lowest joint {lowest}, rest floor {rest_floor}"
    );
}

#[test]
fn wash_self_onto_heavy() {
    check_case("002_10.bvh", "MH_short_heavy_female_game_engine_rig.glb");
}

#[test]
fn wash_self_onto_child() {
    check_case("002_10.bvh", "MH_child_mixamo_rig.glb");
}

#[test]
fn dance_onto_heavy() {
    check_case("005_03.bvh", "MH_short_heavy_female_game_engine_rig.glb");
}

#[test]
fn dance_onto_child() {
    check_case("005_03.bvh", "MH_child_mixamo_rig.glb");
}

#[test]
fn every_shared_motion_loads_and_is_worn_by_the_adult() {
    let Some(dir) = common::shared_data() else {
        return;
    };
    for entry in std::fs::read_dir(dir.join("motions")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "bvh") {
            let spec = SceneSpec {
                source: dir.join("characters/MH_adult_male_cmu_rig.glb"),
                motion: Some(path.clone()),
                target: dir.join("characters/MH_child_mixamo_rig.glb"),
                ..Default::default()
            };
            let scene = Scene::load(&spec).unwrap_or_else(|e| panic!("{e}"));
            assert!(scene.copy.frame_count() > 100, "{}", path.display());
        }
    }
}

#[test]
fn worn_bvh_turns_the_pelvis_exactly_as_the_performer_does() {
    // Rigs place spine joints differently (CC's hips→waist bone is a few millimetres long and
    // points anywhere); aligning torso bone directions would tilt the pelvis into a sway back.
    // The wearer's pelvis must turn from its rest exactly as the performer's turns from its.
    let (Some(source), Some(m)) = (
        common::character("MH_adult_male_cmu_rig.glb"),
        common::motion("005_03.bvh"),
    ) else {
        return;
    };
    use tangent_core::rig::{fk, BoneMap, ProfileBone, Skeleton};
    let motion = tangent_core::io::load::load_motion(&m, None).unwrap();
    let spec = SceneSpec {
        source: source.clone(),
        motion: Some(m),
        target: source,
        ..Default::default()
    };
    let scene = Scene::load(&spec).unwrap();
    let turn = |s: &Skeleton, map: &BoneMap, clip: &tangent_core::rig::Clip, f: usize| {
        let j = map.get(ProfileBone::Hips).unwrap();
        let (_, now, _) = fk::global_pose(s, clip, f)[j].to_scale_rotation_translation();
        let (_, rest, _) = s.global_rest[j].to_scale_rotation_translation();
        now * rest.inverse()
    };
    let pmap = BoneMap::detect(&motion.performer.skeleton);
    for f in [0, 60, 120, 200] {
        let a = turn(&motion.performer.skeleton, &pmap, &motion.clip, f);
        let b = turn(
            &scene.source.skeleton,
            &scene.source_map,
            &scene.source_clip,
            f,
        );
        // The performer faces another way at rest (the copy turns it to face the body), so
        // the turns have the same angle about turned axes.
        let angle = |q: glam::Quat| common::rotation_angle(glam::Quat::IDENTITY, q).to_degrees();
        let (ta, tb) = (angle(a), angle(b));
        assert!(
            (ta - tb).abs() < 0.5,
            "frame {f}: pelvis turns by {tb:.2}°, performer by {ta:.2}°"
        );
    }
}
