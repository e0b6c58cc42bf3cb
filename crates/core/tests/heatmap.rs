//! The contact heatmap on a real body: sensor values spread onto the skin around the sensor
//! and stay on its body part; on the built-in clap, the palms light up at the authored contact
//! frames and not while the hands are apart.

use tangent_core::perception::heatmap::{sensor_contact_into, SkinSpread};
use tangent_core::perception::measures::contact::arm_radius;
use tangent_core::perception::{dmi_frame_into, PerceptionSettings};
use tangent_core::retarget::problem::{build_problem, RetargetSettings};
use tangent_core::retarget::scene::{Scene, SceneSpec};
use tangent_core::rig::{BoneMap, ProfileBone};

fn flat_positions(c: &tangent_core::rig::Character) -> Vec<glam::Vec3> {
    c.meshes
        .iter()
        .flat_map(|m| m.positions.iter().copied())
        .collect()
}

#[test]
fn a_sensor_heats_the_skin_around_it_and_nothing_on_other_parts() {
    let c = tangent_core::io::load::load_character("builtin:slim".as_ref())
        .unwrap()
        .character;
    let map = BoneMap::detect(&c.skeleton);
    let sensors = tangent_core::perception::SensorSet::build(
        &c,
        &map,
        &PerceptionSettings::default().sensors,
    );
    let spread = SkinSpread::new(&c, &map, &sensors);
    let pos = flat_positions(&c);
    assert_eq!(spread.vertex_count(), pos.len());
    let k = sensors
        .sensors
        .iter()
        .position(|s| s.valid && s.bone == ProfileBone::LeftForearm)
        .unwrap();
    let mut values = vec![0.0; sensors.len()];
    values[k] = 1.0;
    let mut heat = vec![0.0; pos.len()];
    spread.spread_into(&values, &mut heat);
    let at = sensors.sensors[k].rest_position;
    let nearest = (0..pos.len())
        .min_by(|&a, &b| pos[a].distance(at).total_cmp(&pos[b].distance(at)))
        .unwrap();
    assert!(heat[nearest] > 0.5, "skin at the sensor: {}", heat[nearest]);
    // Far from the sensor (> 25 cm) the skin stays cold.
    let far_hot = (0..pos.len())
        .filter(|&v| pos[v].distance(at) > 0.25 && heat[v] > 0.01)
        .count();
    assert_eq!(
        far_hot, 0,
        "{far_hot} vertices far from the sensor are heated"
    );
    // The other forearm gets nothing.
    let right = map.get(ProfileBone::RightForearm).unwrap();
    let right_hot = c
        .meshes
        .iter()
        .flat_map(|m| m.joints.iter())
        .zip(&heat)
        .filter(|(j, h)| j[0] as usize == right && **h > 0.0)
        .count();
    assert_eq!(right_hot, 0);
}

#[test]
fn the_clapping_palms_touch_at_the_authored_frames_only() {
    let scene = Scene::load(&SceneSpec {
        source: "builtin:slim".into(),
        motion: Some("builtin:clap".into()),
        target: "builtin:heavy".into(),
        ..Default::default()
    })
    .unwrap();
    let settings = RetargetSettings::default();
    let prepared = build_problem(&scene, &settings).unwrap();
    let r = 2.0 * arm_radius(&scene.source, &scene.source_map);
    let posed = &prepared.source_posed;
    let sensors = &prepared.source_sensors;
    let strongest_hand = |frame: usize| {
        let mut d = vec![glam::Vec3::ZERO; prepared.pairs.len()];
        dmi_frame_into(
            posed.positions_at(frame),
            posed.frames_at(frame),
            &prepared.pairs.pairs,
            &mut d,
        );
        let mut s = vec![0.0; sensors.len()];
        sensor_contact_into(&prepared.pairs, &d, r, &mut s);
        sensors
            .sensors
            .iter()
            .zip(&s)
            .filter(|(x, _)| x.bone == ProfileBone::LeftHand)
            .map(|(_, v)| *v)
            .fold(0.0f32, f32::max)
    };
    // contacts.json: the clap's palms meet at frames 37–38; at frame 0 the arms hang apart.
    let touching = strongest_hand(37);
    let apart = strongest_hand(0);
    assert!(touching > 0.5, "left palm at the clap: {touching}");
    assert!(apart < 0.05, "left hand at rest: {apart}");
}
