//! Helpers the integration tests of every Tangent crate share: where `../shared/data` and the
//! workspace are, a hand-built humanoid with known answers, joint-by-joint comparison of two
//! clips, the Khronos glTF validator, and taking a GLB apart to edit its JSON. A dev-dependency
//! only.

pub mod bvh_spelling;
pub mod gltf_spelling;
pub mod naming;

use std::path::{Path, PathBuf};
use std::process::Command;
use tangent_core::rig::{fk, Character, Clip};

/// The built-in slim body wearing the built-in `motion` (`builtin:clap`, …), onto the built-in
/// `target`; a load failure panics with its message.
pub fn builtin_scene(motion: &str, target: &str) -> tangent_core::retarget::scene::Scene {
    use tangent_core::retarget::scene::{Scene, SceneSpec};
    Scene::load(&SceneSpec {
        source: PathBuf::from("builtin:slim"),
        motion: Some(PathBuf::from(motion)),
        target: PathBuf::from(target),
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The workspace's root folder (where `Cargo.toml`, `assets/` and `tools/` are).
pub fn workspace() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// `../shared/data` beside the checkout, or `None` with a message saying the tests that need
/// it are skipped (a fresh clone has no `../shared`).
pub fn shared_data() -> Option<PathBuf> {
    let dir = workspace().join("../shared/data");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: ../shared/data is missing (a fresh clone has no shared data)");
        None
    }
}

pub fn character(name: &str) -> Option<PathBuf> {
    shared_data().map(|d| d.join("characters").join(name))
}

pub fn motion(name: &str) -> Option<PathBuf> {
    shared_data().map(|d| d.join("motions").join(name))
}

use glam::{Quat, Vec3};
use tangent_core::rig::{BoneMap, ProfileBone, Skeleton, Transform};

/// A 22-joint humanoid facing +Z with its left side at +X, one joint per profile bone.
/// `arm_down_deg` lowers both upper arms from the T-pose (45 gives an A-pose) through their
/// rest rotation; `leg` scales the legs.
pub fn humanoid(arm_down_deg: f32, leg: f32) -> (Skeleton, BoneMap) {
    use ProfileBone::*;
    let a = arm_down_deg.to_radians();
    let t = |x: f32, y: f32, z: f32| {
        Transform::from_translation_rotation(Vec3::new(x, y, z), Quat::IDENTITY)
    };
    let mut joints: Vec<(ProfileBone, Option<ProfileBone>, Transform)> = vec![
        (Hips, None, t(0.0, 0.9 * leg + 0.1, 0.0)),
        (Spine, Some(Hips), t(0.0, 0.1, 0.0)),
        (Chest, Some(Spine), t(0.0, 0.15, 0.0)),
        (UpperChest, Some(Chest), t(0.0, 0.15, 0.0)),
        (Neck, Some(UpperChest), t(0.0, 0.15, 0.0)),
        (Head, Some(Neck), t(0.0, 0.1, 0.0)),
    ];
    for (s, side) in [(1.0f32, "left"), (-1.0, "right")] {
        let b = |n: &str| ProfileBone::from_name(&format!("{side}_{n}")).unwrap();
        let down = Quat::from_rotation_z(-s * a);
        joints.push((b("shoulder"), Some(UpperChest), t(s * 0.05, 0.1, 0.0)));
        joints.push((
            b("upper_arm"),
            Some(b("shoulder")),
            Transform::from_translation_rotation(Vec3::new(s * 0.12, 0.0, 0.0), down),
        ));
        joints.push((b("forearm"), Some(b("upper_arm")), t(s * 0.28, 0.0, 0.0)));
        joints.push((b("hand"), Some(b("forearm")), t(s * 0.25, 0.0, 0.0)));
        joints.push((b("thigh"), Some(Hips), t(s * 0.1, -0.05, 0.0)));
        joints.push((b("shin"), Some(b("thigh")), t(0.0, -0.45 * leg, 0.0)));
        joints.push((b("foot"), Some(b("shin")), t(0.0, -0.45 * leg, 0.0)));
        joints.push((b("toe"), Some(b("foot")), t(0.0, -0.05, 0.12)));
    }
    let names: Vec<String> = joints.iter().map(|j| format!("j_{}", j.0.name())).collect();
    let parents: Vec<Option<usize>> = joints
        .iter()
        .map(|j| j.1.map(|p| joints.iter().position(|k| k.0 == p).unwrap()))
        .collect();
    let rest: Vec<Transform> = joints.iter().map(|j| j.2).collect();
    let skeleton = Skeleton::new(names, parents, rest);
    let mut map = BoneMap::empty();
    for (i, j) in joints.iter().enumerate() {
        map.set(j.0, Some(i));
    }
    (skeleton, map)
}

/// Largest position (m) and rotation (rad) difference of the joint globals of two characters'
/// clips, matching joints by name.
pub fn global_difference(a: &Character, ca: &Clip, b: &Character, cb: &Clip) -> (f32, f32) {
    assert_eq!(ca.frame_count(), cb.frame_count(), "frame counts");
    let mut dp = 0.0f32;
    let mut dr = 0.0f32;
    for f in 0..ca.frame_count() {
        let ga = fk::global_pose(&a.skeleton, ca, f);
        let gb = fk::global_pose(&b.skeleton, cb, f);
        for (ja, name) in a.skeleton.names.iter().enumerate() {
            let jb = b
                .skeleton
                .find(name)
                .unwrap_or_else(|| panic!("joint {name} lost"));
            let (_, ra, ta) = ga[ja].to_scale_rotation_translation();
            let (_, rb, tb) = gb[jb].to_scale_rotation_translation();
            dp = dp.max(ta.distance(tb));
            dr = dr.max(rotation_angle(ra, rb));
        }
    }
    (dp, dr)
}

/// Angle between two rotations (rad), precise for small angles (f32 `acos` is not).
pub fn rotation_angle(a: Quat, b: Quat) -> f32 {
    let d = a.inverse() * b;
    2.0 * Vec3::new(d.x, d.y, d.z).length().min(1.0).asin()
}

/// Run the Khronos validator on `file` and assert 0 errors; `None` (skip) when node or the
/// validator is missing and CI is not set (CI installs both, so there it fails instead).
pub fn run_validator(file: &Path) -> Option<String> {
    run_validator_many(&[file.to_path_buf()])
}

/// [`run_validator`] on several files in one run of node; asserts 0 errors in each.
pub fn run_validator_many(files: &[PathBuf]) -> Option<String> {
    let root = workspace();
    let installed = root.join("tools/node_modules/gltf-validator").is_dir();
    let node = Command::new("node").arg("--version").output().is_ok();
    if !(installed && node) {
        let why = if node {
            "tools/node_modules is missing (run `npm ci --prefix tools`)"
        } else {
            "node is not installed"
        };
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but the glTF validator cannot run: {why}");
        }
        eprintln!("skipping the Khronos glTF validator: {why}");
        return None;
    }
    let out = Command::new("node")
        .arg(root.join("tools/validate_gltf.mjs"))
        .args(files)
        .output()
        .expect("run node");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "validator failed:\n{text}");
    assert_eq!(
        text.matches(": 0 errors").count(),
        files.len(),
        "validator output:\n{text}"
    );
    Some(text)
}

/// A headless wgpu device, or `None` (the test skips) with a message; under `CI` a missing
/// adapter fails instead, since CI installs one (Mesa's lavapipe).
#[cfg(feature = "gpu")]
pub fn gpu_context() -> Option<tangent_render::gpu::GpuContext> {
    match tangent_render::gpu::GpuContext::headless() {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var_os("CI").is_some() => panic!("no wgpu adapter on CI: {e}"),
        Err(e) => {
            eprintln!("skipped: no wgpu adapter ({e})");
            None
        }
    }
}

/// The JSON and binary chunks of a GLB.
pub fn glb_split(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let rest = &bytes[20 + len..];
    let bin = if rest.len() >= 8 {
        let blen = u32::from_le_bytes(rest[0..4].try_into().unwrap()) as usize;
        rest[8..8 + blen].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

/// A GLB from a JSON value and a binary chunk.
pub fn glb_join(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + if b.is_empty() { 0 } else { 8 + b.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    if !b.is_empty() {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
    }
    out
}
