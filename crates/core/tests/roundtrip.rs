//! Export then import again: the same joint global transforms, frame by frame.

use tangent_testkit as common;

use glam::{Affine3A, Quat, Vec3};
use tangent_core::io::{glb_export, gltf_import};
use tangent_core::rig::{Character, Clip};

fn roundtrip(c: &Character, clip: &Clip, name: &str) -> (Character, Clip) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(name);
    glb_export::export_glb(c, std::slice::from_ref(clip), &out, &[]).unwrap();
    let back = gltf_import::load_gltf(&out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.clips.len(), 1);
    (back.character, back.clips.into_iter().next().unwrap())
}

#[test]
fn cesium_man_survives_export_and_import() {
    let Some(path) = common::character("CesiumMan.glb") else {
        return;
    };
    let a = gltf_import::load_gltf(&path).unwrap();
    let clip = &a.clips[0];
    let (b, cb) = roundtrip(&a.character, clip, "cesium.glb");
    assert_eq!(b.vertex_count(), a.character.vertex_count());
    assert_eq!(b.triangle_count(), a.character.triangle_count());
    assert!(b.materials[0].base_color_texture.is_some(), "texture kept");
    assert_eq!(cb.fps, clip.fps);
    let (dp, dr) = common::global_difference(&a.character, clip, &b, &cb);
    assert!(dp < 1e-4 && dr < 1e-4, "position {dp} m, rotation {dr} rad");
}

#[test]
fn synthetic_clip_survives_export_and_import() {
    // No shared data needed: a humanoid skeleton with a box per bone.
    let (s, _) = common::humanoid(30.0, 1.0);
    let mut mesh = tangent_core::rig::SkinnedMesh::default();
    for j in 0..s.len() {
        let p = s.rest_position(j);
        let base = mesh.positions.len() as u32;
        for k in 0..4 {
            let a = k as f32 * std::f32::consts::FRAC_PI_2;
            mesh.positions
                .push(p + Vec3::new(0.03 * a.cos(), 0.0, 0.03 * a.sin()));
            mesh.normals.push(Vec3::new(a.cos(), 0.0, a.sin()));
            mesh.joints.push([j as u16, 0, 0, 0, 0, 0, 0, 0]);
            mesh.weights.push([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.triangles.push([base, base + 2, base + 3]);
    }
    let c = Character {
        name: "box".into(),
        skeleton: s.clone(),
        meshes: vec![mesh],
        materials: vec![],
    };
    let mut clip = Clip::rest(&s, 12, 30.0, "wave");
    for f in 0..12 {
        for j in 0..s.len() {
            let r = clip.rotations_at_mut(f);
            r[j] *= Quat::from_euler(glam::EulerRot::XYZ, 0.05 * f as f32, -0.03 * j as f32, 0.02);
        }
        clip.translations_at_mut(f)[0] += Vec3::new(0.01 * f as f32, 0.0, 0.02);
    }
    let (b, cb) = roundtrip(&c, &clip, "synthetic.glb");
    let (dp, dr) = common::global_difference(&c, &clip, &b, &cb);
    assert!(dp < 1e-4 && dr < 1e-4, "position {dp} m, rotation {dr} rad");
    let _ = Affine3A::IDENTITY;
}

#[test]
fn robot_with_rigid_parts_and_four_skins_survives_export_and_import() {
    let Some(path) = common::character("RobotExpressive.glb") else {
        return;
    };
    let a = gltf_import::load_gltf(&path).unwrap();
    let wave = a
        .clips
        .iter()
        .find(|c| c.name == "Wave")
        .expect("Wave animation");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot.glb");
    glb_export::export_glb(&a.character, std::slice::from_ref(wave), &out, &[&path]).unwrap();
    if let Some(report) = common::run_validator(&out) {
        eprintln!("{report}");
    }
    let b = gltf_import::load_gltf(&out).unwrap();
    assert_eq!(b.character.meshes.len(), a.character.meshes.len());
    assert_eq!(b.character.materials.len(), a.character.materials.len());
    let (dp, dr) = common::global_difference(&a.character, wave, &b.character, &b.clips[0]);
    assert!(dp < 1e-4 && dr < 1e-4, "position {dp} m, rotation {dr} rad");
}
