//! Pictures people look at: penetrating arm vertices of the heavy body wearing a CMU clip, and
//! the sensors on the adult body (written into `docs/images/` with `TANGENT_DOC_IMAGES` /
//! `TANGENT_DOCS_PNG`, else into a temporary folder). The measures themselves are tested in
//! `tangent-core`.

use glam::Vec3;
use tangent_core::io::load;
use tangent_core::perception::measures::{penetration, ArmParts, PenetrationSettings};
use tangent_core::perception::{SensorSet, SensorSettings};
use tangent_core::retarget::scene::{Scene, SceneSpec};
use tangent_core::rig::{fk, BoneMap, Character, Clip, ProfileBone};
use tangent_testkit as common;

/// Every `n`th frame of `clip`.
fn every_nth(clip: &Clip, n: usize) -> Clip {
    let mut out = clip.clone();
    out.rotations.clear();
    out.translations.clear();
    for f in (0..clip.frame_count()).step_by(n) {
        out.rotations.extend_from_slice(clip.rotations_at(f));
        out.translations.extend_from_slice(clip.translations_at(f));
    }
    out.fps = clip.fps / n as f32;
    out
}

#[test]
fn penetration_pictures_of_the_heavy_body_wearing_002_10() {
    let (Some(source), Some(motion), Some(target)) = (
        common::character("MH_adult_male_cmu_rig.glb"),
        common::motion("002_10.bvh"),
        common::character("MH_short_heavy_female_game_engine_rig.glb"),
    ) else {
        return;
    };
    let scene = Scene::load(&SceneSpec {
        source,
        motion: Some(motion),
        target,
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let settings = PenetrationSettings::default();
    let copy_clip = every_nth(&scene.copy, 10);
    let copy = penetration(&scene.target, &scene.target_map, &copy_clip, &settings);
    let frames = copy_clip.frame_count();
    // The copy's worst frame and a frame at its 80th percentile, each as the whole body and
    // as the arms alone (an x-ray: the red part of an arm is the part inside the body).
    let mut by_pct: Vec<usize> = (0..frames).collect();
    by_pct.sort_by(|&a, &b| copy.per_frame_pct[a].total_cmp(&copy.per_frame_pct[b]));
    let picks = [by_pct[frames - 1], by_pct[frames * 8 / 10]];
    render_penetration(
        &scene.target,
        &scene.target_map,
        &copy_clip,
        &picks,
        &settings,
    );
}

fn render_penetration(
    c: &Character,
    map: &BoneMap,
    clip: &Clip,
    frames: &[usize],
    settings: &PenetrationSettings,
) {
    use tangent_render::raster::{
        bounds, pose_character, render_with, save_png, Camera, DrawMesh, RenderOptions,
    };
    let parts = ArmParts::new(c, map, settings);
    let bone_of = map.bone_per_joint(&c.skeleton);
    let is_arm = |b: Option<ProfileBone>| {
        use ProfileBone::*;
        matches!(
            b,
            Some(LeftUpperArm | LeftForearm | LeftHand | RightUpperArm | RightForearm | RightHand)
        )
    };
    // The arm triangles of each mesh (all three corners on an arm).
    let arm_tris: Vec<Vec<[u32; 3]>> = c
        .meshes
        .iter()
        .map(|m| {
            m.triangles
                .iter()
                .copied()
                .filter(|t| {
                    t.iter()
                        .all(|&v| is_arm(bone_of[m.dominant_joint(v as usize)]))
                })
                .collect()
        })
        .collect();
    let grey = [0.72, 0.74, 0.78];
    let mut posed = Vec::new();
    let mut colors = Vec::new();
    for &f in frames {
        let g = fk::global_pose(&c.skeleton, clip, f);
        let flags = parts.penetrating_vertices(c, &g);
        let n_red: usize = flags.iter().flatten().filter(|b| **b).count();
        eprintln!(
            "picture of frame {f}: {n_red} penetrating vertices, {:.2}%",
            parts.frame_pct(c, &g)
        );
        let col: Vec<Vec<[f32; 3]>> = flags
            .iter()
            .map(|fl| {
                fl.iter()
                    .map(|&b| if b { [0.95, 0.1, 0.1] } else { grey })
                    .collect()
            })
            .collect();
        posed.push(pose_character(c, &g));
        colors.push(col);
    }
    let width = (c.rest_bounds().1.x - c.rest_bounds().0.x).max(0.5) * 0.8;
    let mut meshes: Vec<DrawMesh> = Vec::new();
    for (k, (p, col)) in posed.iter().zip(&colors).enumerate() {
        for (panel, xray) in [(2 * k, false), (2 * k + 1, true)] {
            let offset = Vec3::new(width * panel as f32, 0.0, 0.0);
            for (mi, m) in c.meshes.iter().enumerate() {
                meshes.push(DrawMesh {
                    positions: &p.positions[mi],
                    normals: Some(&p.normals[mi]),
                    triangles: if xray { &arm_tris[mi] } else { &m.triangles },
                    color: grey,
                    vertex_colors: Some(&col[mi]),
                    offset,
                });
            }
        }
    }
    let (lo, hi) = bounds(&meshes);
    let opts = RenderOptions {
        grid: false,
        ..Default::default()
    };
    let cam = Camera::framing_aspect(lo, hi, Vec3::NEG_Z, 1280.0 / 560.0);
    let img = render_with(&meshes, &[], &cam, 1280, 560, &opts);
    let tmp = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("penetration_heavy.png");
    save_png(&img, &tmp).unwrap();
    eprintln!("wrote {}", tmp.display());
    if std::env::var_os("TANGENT_DOC_IMAGES").is_some() {
        let doc = common::workspace().join("docs/images/penetration_heavy.png");
        save_png(&img, &doc).unwrap();
        eprintln!("wrote {}", doc.display());
    }
}

#[test]
fn render_sensors_on_the_adult_body() {
    let Some(path) = common::character("MH_adult_male_cmu_rig.glb") else {
        return;
    };
    let c = load::load_character(&path).unwrap().character;
    let map = BoneMap::detect(&c.skeleton);
    let set = SensorSet::build(&c, &map, &SensorSettings::default());
    let img = tangent_render::sensors_view::sensors_image(&c, &set, 480, 640);
    assert_eq!((img.width(), img.height()), (960, 640));
    let path = if std::env::var_os("TANGENT_DOCS_PNG").is_some() {
        common::workspace().join("docs/images/sensors_adult.png")
    } else {
        std::env::temp_dir().join("tangent_sensors_adult.png")
    };
    tangent_render::raster::save_png(&img, &path).unwrap();
    println!("wrote {}", path.display());
}
