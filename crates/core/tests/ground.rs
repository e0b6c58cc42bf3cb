//! The ground measures on shapes with known answers: a hand-built humanoid standing still,
//! sliding at a known speed, lifted by a known height; and the built-in bodies standing on the
//! floor.

use glam::Vec3;
use tangent_core::io::load::load_character;
use tangent_core::perception::measures::{
    foot_skating, lowest_foot_cm, planted_feet, Floor, PlantRule,
};
use tangent_core::rig::{BoneMap, Character, Clip};
use tangent_testkit::humanoid;

const RULE: PlantRule = PlantRule {
    speed: 0.25,
    height: 0.05,
};

fn body() -> (Character, BoneMap) {
    let (skeleton, map) = humanoid(45.0, 1.0);
    (
        Character {
            name: "humanoid".into(),
            skeleton,
            meshes: vec![],
            materials: vec![],
        },
        map,
    )
}

/// The rest pose for `frames` frames at 30 fps, the root moved by `shift(frame)` (m).
fn clip(c: &Character, frames: usize, shift: impl Fn(usize) -> Vec3) -> Clip {
    let mut clip = Clip::rest(&c.skeleton, frames, 30.0, "test");
    for f in 0..frames {
        clip.translations_at_mut(f)[0] += shift(f);
    }
    clip
}

#[test]
fn a_still_body_is_planted_and_does_not_skate() {
    let (c, map) = body();
    let still = clip(&c, 20, |_| Vec3::ZERO);
    let planted = planted_feet(&c, &map, &still, RULE);
    assert!(planted.iter().all(|p| p[0] && p[1]), "{planted:?}");
    assert_eq!(foot_skating(&c, &map, &still, &planted), Some(0.0));
}

#[test]
fn a_body_sliding_at_half_a_metre_a_second_skates_fifty_cm_a_second() {
    let (c, map) = body();
    let planted = planted_feet(&c, &map, &clip(&c, 30, |_| Vec3::ZERO), RULE);
    // 0.5 m/s along X and Z together: 0.5 m/s horizontally; vertical motion does not count.
    let d = 0.5 / 30.0 / 2f32.sqrt();
    let slide = clip(&c, 30, |f| {
        Vec3::new(d * f as f32, 0.01 * (f % 2) as f32, d * f as f32)
    });
    let skate = foot_skating(&c, &map, &slide, &planted).unwrap();
    // Central differences hold the vertical wobble's 0 and give 50 cm/s inside; the two end
    // frames take one-sided differences of the same speed.
    assert!((skate - 50.0).abs() < 0.05, "{skate}");
    // The slide is not planted itself: 0.5 m/s is over the rule's 0.25.
    assert!(planted_feet(&c, &map, &slide, RULE)
        .iter()
        .all(|p| !p[0] && !p[1]));
}

#[test]
fn a_lifted_body_floats_by_the_lift() {
    let (c, map) = body();
    let copy = clip(&c, 10, |_| Vec3::ZERO);
    let lifted = clip(&c, 10, |f| {
        Vec3::new(0.0, if f < 5 { 0.1 } else { -0.02 }, 0.0)
    });
    let h_copy = lowest_foot_cm(&c, &map, &copy);
    let h = lowest_foot_cm(&c, &map, &lifted);
    // The humanoid's toes are its lowest point, at 0.
    assert!(h_copy.iter().all(|y| y.abs() < 1e-4), "{h_copy:?}");
    let floor = Floor::of(&h, Some(&h_copy)).unwrap();
    assert!((floor.floating_cm.unwrap() - 5.0).abs() < 1e-3, "{floor:?}");
    assert!((floor.sinking_cm.unwrap() - 1.0).abs() < 1e-3, "{floor:?}");
    assert!(
        (floor.p95_cm - 10.0).abs() < 1e-3 && (floor.p5_cm + 2.0).abs() < 1e-3,
        "{floor:?}"
    );
    assert_eq!(Floor::of(&h_copy, None).unwrap().floating_cm, None);
}

#[test]
fn the_built_in_bodies_stand_on_the_floor_at_rest() {
    // Through their skinned feet: the lowest vertex the feet carry is the sole, at the floor.
    for name in ["builtin:slim", "builtin:heavy", "builtin:child"] {
        let c = load_character(std::path::Path::new(name))
            .unwrap()
            .character;
        let map = BoneMap::detect(&c.skeleton);
        let rest = Clip::rest(&c.skeleton, 2, 30.0, "rest");
        let h = lowest_foot_cm(&c, &map, &rest);
        assert_eq!(h.len(), 2);
        assert!(
            h[0].abs() < 1.5,
            "{name}: the sole is {} cm from the floor",
            h[0]
        );
    }
    // A shared MakeHuman body too, when present: its file puts the floor elsewhere, but a
    // standing body's lowest point is its sole, so the lowest foot point is the lowest vertex.
    if let Some(p) = tangent_testkit::character("MH_adult_male_cmu_rig.glb") {
        let c = load_character(&p).unwrap().character;
        let map = BoneMap::detect(&c.skeleton);
        let h = lowest_foot_cm(&c, &map, &Clip::rest(&c.skeleton, 1, 30.0, "rest"));
        let lowest = c
            .meshes
            .iter()
            .flat_map(|m| m.positions.iter().map(|p| p.y))
            .fold(f32::INFINITY, f32::min);
        assert!(
            (h[0] - 100.0 * lowest).abs() < 0.5,
            "MH: sole {} cm, lowest vertex {} cm",
            h[0],
            100.0 * lowest
        );
    } else {
        eprintln!("skipped the shared body: ../shared/data is missing");
    }
}
