//! Invariance: the copy must not depend on how a file spells the motion (issue 26). Every
//! motion of the corpus (`cli::corpus`: CMU, Bandai, the incoming BVH, the animation library,
//! the built-ins, the robot's clips) is written again in other spellings, read back, and worn
//! by the BVH wearer; the worn copy must be the one of the file as it is, within 0.5° per bone
//! and 0.5 % of the body's height per joint:
//!
//! - BVH: each of the six rotation orders; metres, centimetres, millimetres and inches; Z up;
//!   turned about the vertical; the root moved far off and up;
//! - every motion: every naming convention the bone map knows, on the same skeleton;
//! - glTF motions: turned and moved; the file's nodes stored in reverse and an armature node
//!   above it, undone below (as Blender exports) or not (lying along Z, a hundred times too
//!   big: the importer stands it up and scales it);
//! - bodies: each shared and built-in body respelled the same ways, a built-in motion copied
//!   onto it.
//!
//! A turned or moved performance gives a copy turned or moved with it: positions are compared
//! from the hips' place at the first frame, turned back. Long takes are thinned to at most
//! [`FRAMES`] frames, evenly over the take (the references read the whole take's statistics),
//! the same frames for every spelling. Needs `../shared/data` (skips with a message without it).

use common::bvh_spelling::{write_bvh, BvhSpelling, ORDERS};
use common::gltf_spelling::{respell_gltf, GltfSpelling};
use common::naming::CONVENTIONS;
use glam::{Quat, Vec3};
use std::path::{Path, PathBuf};
use tangent::cli::corpus::{self, CorpusMotion};
use tangent_core::io::bvh::{parse_bvh_with_options, BvhOptions};
use tangent_core::io::gltf_import::GltfAsset;
use tangent_core::io::load::{self, Motion};
use tangent_core::retarget::scene::{MapOverrides, Scene, SceneSpec};
use tangent_core::rig::{fk, BoneMap, Character, Clip, Skeleton};
use tangent_testkit as common;

/// At most this many frames of a take are compared.
const FRAMES: usize = 120;
/// The largest change allowed: per joint, a share of the body's height…
const POSITION_SHARE: f32 = 0.005;
/// … and per bone (degrees).
const DIRECTION_DEG: f32 = 0.5;

/// Every `k`-th frame of `clip`, at most `FRAMES`, at the rate that keeps its length.
fn thin(clip: &Clip) -> Clip {
    let frames = clip.frame_count();
    let k = frames.div_ceil(FRAMES).max(1);
    let n = clip.joint_count;
    let mut out = clip.window(0..0);
    for f in (0..frames).step_by(k) {
        out.rotations.extend_from_slice(clip.rotations_at(f));
        out.translations.extend_from_slice(clip.translations_at(f));
    }
    out.fps = clip.fps / k as f32;
    debug_assert_eq!(out.rotations.len() % n, 0);
    out
}

/// The wearer of the corpus's motions, loaded once.
fn wearer(shared: &Path) -> (PathBuf, GltfAsset) {
    let path = shared.join(corpus::BVH_WEARER);
    let asset = load::load_character(&path).unwrap_or_else(|e| panic!("{e}"));
    (path, asset)
}

/// `motion` worn by the wearer: the copy of its clip onto the wearer's body.
fn worn(wearer: &(PathBuf, GltfAsset), motion: &Motion) -> Result<Clip, String> {
    let spec = SceneSpec {
        source: wearer.0.clone(),
        motion: Some(PathBuf::from("spelled.bvh")),
        target: wearer.0.clone(),
        ..SceneSpec::default()
    };
    Scene::from_loaded(
        &spec,
        &MapOverrides::default(),
        &wearer.1,
        Some(motion),
        &wearer.1.character,
    )
    .map(|s| s.source_clip)
    .map_err(|e| e.to_string())
}

/// Joint positions of every frame (metres, world).
fn positions(skeleton: &Skeleton, clip: &Clip) -> Vec<Vec<Vec3>> {
    (0..clip.frame_count())
        .map(|f| {
            fk::global_pose(skeleton, clip, f)
                .iter()
                .map(|g| Vec3::from(g.translation))
                .collect()
        })
        .collect()
}

/// Where `b` departs from `a` (both on `skeleton`, `b` turned by `turn` radians about the
/// vertical from `a`), beyond the bounds; joints of `b` matched to `a` by `order`.
fn differ(
    skeleton: &Skeleton,
    map: &BoneMap,
    a: &Clip,
    b_skeleton: &Skeleton,
    b: &Clip,
    turn: f32,
    height: f32,
) -> Option<String> {
    if a.frame_count() != b.frame_count() {
        return Some(format!(
            "{} frames against {}",
            b.frame_count(),
            a.frame_count()
        ));
    }
    let Some(hips) = map.get(tangent_core::rig::ProfileBone::Hips) else {
        return Some("no hips mapped: the copies cannot be compared".into());
    };
    let to_b: Vec<usize> = skeleton
        .names
        .iter()
        .map(|n| b_skeleton.find(n).expect("the same joints"))
        .collect();
    let (pa, pb) = (positions(skeleton, a), positions(b_skeleton, b));
    let flat = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
    let (oa, ob) = (flat(pa[0][hips]), flat(pb[0][to_b[hips]]));
    let back = Quat::from_rotation_y(-turn);
    let (mut worst_p, mut worst_d) = ((0.0f32, String::new()), (0.0f32, String::new()));
    for f in 0..pa.len() {
        for j in 0..skeleton.len() {
            let x = pa[f][j] - oa;
            let y = back * (pb[f][to_b[j]] - ob);
            let d = x.distance(y) / height;
            if d > worst_p.0 {
                worst_p = (d, format!("{} at frame {f}", skeleton.names[j]));
            }
            if let Some(p) = skeleton.parents[j] {
                let u = pa[f][j] - pa[f][p];
                let v = back * (pb[f][to_b[j]] - pb[f][to_b[p]]);
                if u.length() > 0.02 {
                    let angle = u.angle_between(v).to_degrees();
                    if angle > worst_d.0 {
                        worst_d = (angle, format!("{} at frame {f}", skeleton.names[j]));
                    }
                }
            }
        }
    }
    (worst_p.0 > POSITION_SHARE || worst_d.0 > DIRECTION_DEG).then(|| {
        format!(
            "moved {:.2} % of the height ({}), turned {:.2}° ({})",
            100.0 * worst_p.0,
            worst_p.1,
            worst_d.0,
            worst_d.1
        )
    })
}

/// The corpus's motions, each loaded and thinned.
fn motions(shared: &Path) -> Vec<(CorpusMotion, Motion)> {
    corpus::motions(shared)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .map(|m| {
            let mut motion = load::load_motion(&m.file, m.animation.as_deref())
                .unwrap_or_else(|e| panic!("{e}"));
            motion.clip = thin(&motion.clip);
            (m, motion)
        })
        .collect()
}

fn is_bvh(m: &CorpusMotion) -> bool {
    m.file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
}

/// Check every spelling of every motion `pick` keeps; returns the failures.
fn check_spellings(
    shared: &Path,
    pick: impl Fn(&CorpusMotion) -> bool,
    spellings: impl Fn(&CorpusMotion, &Motion) -> Vec<(String, Result<Motion, String>, f32)>,
) -> (usize, Vec<String>) {
    let wearer = wearer(shared);
    let sk = &wearer.1.character.skeleton;
    let map = BoneMap::detect(sk);
    let height = wearer.1.character.height();
    let mut failures = Vec::new();
    let mut checked = 0usize;
    for (m, motion) in motions(shared).into_iter().filter(|(m, _)| pick(m)) {
        let base = match worn(&wearer, &motion) {
            Ok(c) => c,
            Err(e) => {
                failures.push(format!("{}: {e}", m.name));
                continue;
            }
        };
        for (spelling, spelled, turn) in spellings(&m, &motion) {
            checked += 1;
            let result = spelled.and_then(|s| worn(&wearer, &s));
            match result {
                Err(e) => failures.push(format!("{} in {spelling}: {e}", m.name)),
                Ok(copy) => {
                    if let Some(why) = differ(sk, &map, &base, sk, &copy, turn, height) {
                        failures.push(format!("{} in {spelling}: {why}", m.name));
                    }
                }
            }
        }
    }
    (checked, failures)
}

/// Parse BVH text as the importer reads a file.
fn read_bvh(text: &str) -> Result<Motion, String> {
    parse_bvh_with_options(
        text,
        Path::new("spelled.bvh"),
        "spelled",
        BvhOptions::default(),
    )
    .map(|(performer, clip, decided)| Motion {
        performer,
        clip,
        notes: decided.notes(),
    })
    .map_err(|e| e.to_string())
}

fn report(what: &str, checked: usize, failures: &[String]) {
    println!(
        "{what}: {checked} spellings checked, {} differ",
        failures.len()
    );
    assert!(checked > 0, "{what}: nothing was checked");
    assert!(
        failures.is_empty(),
        "{what}: {} spellings change the copy:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn bvh_motions_copy_the_same_in_every_order_unit_and_up_axis_turned_and_moved() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let (checked, failures) = check_spellings(&shared, is_bvh, |_, motion| {
        let write =
            |s: BvhSpelling| read_bvh(&write_bvh(&motion.performer.skeleton, &motion.clip, &s));
        let mut out = Vec::new();
        for order in ORDERS {
            let s = BvhSpelling {
                order,
                ..BvhSpelling::default()
            };
            out.push((format!("{order} order"), write(s), 0.0));
        }
        for (units, m) in [("metres", 1.0), ("millimetres", 0.001), ("inches", 0.0254)] {
            let s = BvhSpelling {
                metres_per_unit: m,
                ..BvhSpelling::default()
            };
            out.push((units.to_string(), write(s), 0.0));
        }
        let z_up = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
        out.push((
            "Z up".into(),
            write(BvhSpelling {
                up: z_up,
                ..BvhSpelling::default()
            }),
            0.0,
        ));
        out.push((
            "Z up in millimetres, XYZ order".into(),
            write(BvhSpelling {
                up: z_up,
                metres_per_unit: 0.001,
                order: "XYZ",
                ..BvhSpelling::default()
            }),
            0.0,
        ));
        for turn in [2.4f32, -1.1] {
            out.push((
                format!("turned {:.0}°", turn.to_degrees()),
                write(BvhSpelling {
                    turn,
                    ..BvhSpelling::default()
                }),
                turn,
            ));
        }
        for shift in [Vec3::new(37.0, 0.0, -52.0), Vec3::new(-4.0, 2.5, 9.0)] {
            out.push((
                format!("the root moved by {shift}"),
                write(BvhSpelling {
                    shift,
                    ..BvhSpelling::default()
                }),
                0.0,
            ));
        }
        out
    });
    report(
        "BVH orders, units, up axis, turns and moves",
        checked,
        &failures,
    );
}

#[test]
fn every_motion_copies_the_same_under_every_naming_convention() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let (checked, failures) = check_spellings(
        &shared,
        |_| true,
        |_, motion| {
            let sk = &motion.performer.skeleton;
            let map = BoneMap::detect(sk);
            CONVENTIONS
                .iter()
                .map(|c| {
                    let mut renamed = motion.clone();
                    renamed.performer.skeleton.names = c.rename(sk, &map);
                    (format!("{} names", c.name), Ok(renamed), 0.0)
                })
                .collect()
        },
    );
    report("naming conventions", checked, &failures);
}

/// A glTF motion whose file is turned about the vertical and moved: its roots' rest and
/// animation (moving the clip alone would put the performer on a platform above its own floor,
/// another performance).
fn turned(motion: &Motion, turn: f32, shift: Vec3) -> Motion {
    let mut out = motion.clone();
    let q = Quat::from_rotation_y(turn);
    let sk = &motion.performer.skeleton;
    let m = glam::Affine3A::from_rotation_translation(q, shift);
    let placed = &mut out.performer.skeleton;
    for j in 0..placed.len() {
        if placed.parents[j].is_none() {
            placed.rest_local[j] =
                tangent_core::rig::Transform::from_affine(&(m * placed.rest_local[j].to_affine()));
        }
    }
    placed.update_global_rest();
    placed.inverse_bind = placed.global_rest.iter().map(|g| g.inverse()).collect();
    for f in 0..out.clip.frame_count() {
        for j in 0..sk.len() {
            if sk.parents[j].is_none() {
                let r = &mut out.clip.rotations_at_mut(f)[j];
                *r = (q * *r).normalize();
                let t = &mut out.clip.translations_at_mut(f)[j];
                *t = q * *t + shift;
            }
        }
    }
    out
}

#[test]
fn gltf_motions_copy_the_same_turned_moved_and_respelled() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (checked, failures) = check_spellings(
        &shared,
        |m| !is_bvh(m),
        |m, motion| {
            let mut out = vec![
                (
                    "turned 131°".to_string(),
                    Ok(turned(motion, 2.29, Vec3::ZERO)),
                    2.29,
                ),
                (
                    "moved".to_string(),
                    Ok(turned(motion, 0.0, Vec3::new(-21.0, 1.5, 44.0))),
                    0.0,
                ),
            ];
            let file = match tangent_core::io::builtin::resolve(&m.file) {
                Ok(f) => f,
                Err(e) => return vec![("resolved".into(), Err(e.to_string()), 0.0)],
            };
            let z_up = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
            let mut spellings = vec![(
                "nodes reversed under a Blender armature (+90° X, 0.01, undone below)",
                GltfSpelling {
                    reverse_nodes: true,
                    armature: z_up,
                    armature_scale: 0.01,
                    compensate: true,
                },
            )];
            // The robot's rest is no T- or A-pose, so nothing tells its up but the file.
            if m.human {
                spellings.push((
                    "lying along Z (an armature turned +90° X)",
                    GltfSpelling {
                        reverse_nodes: false,
                        armature: z_up,
                        armature_scale: 1.0,
                        compensate: false,
                    },
                ));
                spellings.push((
                    "a hundred times too big (an armature scaled 100)",
                    GltfSpelling {
                        reverse_nodes: true,
                        armature: Quat::IDENTITY,
                        armature_scale: 100.0,
                        compensate: false,
                    },
                ));
            }
            for (k, (what, s)) in spellings.into_iter().enumerate() {
                let stem = format!("{}_{k}", m.name.replace(['/', ':', '|'], "_"));
                let path = respell_gltf(&file, &s, dir.path(), &stem);
                let read = load::load_motion(&path, m.animation.as_deref())
                    .map(|mut mo| {
                        mo.clip = thin(&mo.clip);
                        mo
                    })
                    .map_err(|e| e.to_string());
                out.push((what.to_string(), read, 0.0));
            }
            out
        },
    );
    report("glTF turns, moves and respellings", checked, &failures);
}

#[test]
fn bodies_copy_the_same_with_their_nodes_reordered_and_their_armature_changed() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let source = load::load_character(Path::new("builtin:slim")).unwrap();
    let motion = load::load_motion(Path::new("builtin:walk"), None).unwrap();
    let copy_onto = |body: &Character| -> Result<Clip, String> {
        let spec = SceneSpec {
            source: "builtin:slim".into(),
            motion: Some("builtin:walk".into()),
            target: "body.glb".into(),
            ..SceneSpec::default()
        };
        Scene::from_loaded(
            &spec,
            &MapOverrides::default(),
            &source,
            Some(&motion),
            body,
        )
        .map(|s| s.copy)
        .map_err(|e| e.to_string())
    };
    let z_up = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let mut failures = Vec::new();
    let mut checked = 0usize;
    for body in corpus::bodies(&shared).unwrap() {
        let name = corpus::body_name(&body);
        let file = tangent_core::io::builtin::resolve(&body).unwrap();
        let original = load::load_character(&file).unwrap().character;
        let base = match copy_onto(&original) {
            Ok(c) => c,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let map = BoneMap::detect(&original.skeleton);
        let human = !name.contains("Robot");
        let mut spellings = vec![(
            "nodes reversed under a Blender armature",
            GltfSpelling {
                reverse_nodes: true,
                armature: z_up,
                armature_scale: 0.01,
                compensate: true,
            },
        )];
        if human {
            spellings.push((
                "lying along Z",
                GltfSpelling {
                    reverse_nodes: true,
                    armature: z_up,
                    armature_scale: 1.0,
                    compensate: false,
                },
            ));
            spellings.push((
                "a hundred times too big",
                GltfSpelling {
                    reverse_nodes: false,
                    armature: Quat::IDENTITY,
                    armature_scale: 100.0,
                    compensate: false,
                },
            ));
        }
        for (k, (what, s)) in spellings.into_iter().enumerate() {
            checked += 1;
            let path = respell_gltf(
                &file,
                &s,
                dir.path(),
                &format!("{}_{k}", name.replace(':', "_")),
            );
            let result = load::load_character(&path)
                .map_err(|e| e.to_string())
                .and_then(|a| copy_onto(&a.character).map(|c| (a.character, c)));
            match result {
                Err(e) => failures.push(format!("{name} {what}: {e}")),
                Ok((spelled, copy)) => {
                    if let Some(why) = differ(
                        &original.skeleton,
                        &map,
                        &base,
                        &spelled.skeleton,
                        &copy,
                        0.0,
                        original.height(),
                    ) {
                        failures.push(format!("{name} {what}: {why}"));
                    }
                }
            }
        }
    }
    report("bodies respelled", checked, &failures);
}
