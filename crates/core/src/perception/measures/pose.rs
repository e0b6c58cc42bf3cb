//! Pose change and jitter (METHOD.md §6). Without animator ground truth these stand in for the
//! paper's MSE.
//!
//! - **Pose change**: the mean angle (degrees) between the *local* rotations of two clips on the
//!   same skeleton (a result and the skeletal copy), over the joints the bone map maps and over
//!   frames. Local rotations are what the optimiser changes, so a change at the shoulder counts
//!   once, not again at every joint below it.
//! - **End-effector error**: for hands, feet and head, the mean distance (metres) between the two
//!   clips' global joint positions and the mean angle (degrees) between their global rotations.
//!   The objective's end-effector term (METHOD §5) is the rotation; the position says how far a
//!   hand actually moved.
//! - **Jitter**: the mean magnitude of joint acceleration (m/s²), the second difference of global
//!   joint positions times fps², over mapped joints and the inner frames.

use crate::rig::{fk, BoneMap, Clip, ProfileBone, Skeleton};
use glam::{Affine3A, Quat, Vec3};

/// Angle between two rotations (radians), precise for small angles, sign-of-quaternion blind.
pub fn rotation_angle(a: Quat, b: Quat) -> f32 {
    let d = a.inverse() * b;
    2.0 * Vec3::new(d.x, d.y, d.z).length().min(1.0).asin()
}

fn mapped_joints(skeleton: &Skeleton, map: &BoneMap) -> Vec<usize> {
    let mut js: Vec<usize> = ProfileBone::ALL
        .iter()
        .filter_map(|b| map.get(*b))
        .filter(|&j| j < skeleton.len())
        .collect();
    js.sort_unstable();
    js.dedup();
    js
}

/// Mean local rotation difference (degrees) between clips `a` and `b` of `skeleton`, over mapped
/// joints and the frames both have.
pub fn pose_change_deg(skeleton: &Skeleton, map: &BoneMap, a: &Clip, b: &Clip) -> f32 {
    let per_frame = pose_change_per_frame_deg(skeleton, map, a, b);
    if per_frame.is_empty() {
        return 0.0;
    }
    (per_frame.iter().map(|&v| v as f64).sum::<f64>() / per_frame.len() as f64) as f32
}

/// Per frame (the frames both clips have), the mean local rotation difference (degrees) between
/// `a` and `b` over the mapped joints; all 0 when the map maps none.
pub fn pose_change_per_frame_deg(
    skeleton: &Skeleton,
    map: &BoneMap,
    a: &Clip,
    b: &Clip,
) -> Vec<f32> {
    let js = mapped_joints(skeleton, map);
    let frames = a.frame_count().min(b.frame_count());
    (0..frames)
        .map(|f| {
            if js.is_empty() {
                return 0.0;
            }
            let (ra, rb) = (a.rotations_at(f), b.rotations_at(f));
            let sum: f64 = js
                .iter()
                .map(|&j| rotation_angle(ra[j], rb[j]).to_degrees() as f64)
                .sum();
            (sum / js.len() as f64) as f32
        })
        .collect()
}

/// End-effector error between two clips of one skeleton.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndEffectorError {
    /// Mean global position difference of hands, feet and head (metres).
    pub position_m: f32,
    /// Mean global rotation difference of hands, feet and head (degrees).
    pub rotation_deg: f32,
}

/// End-effector error between clips `a` and `b` of `skeleton` (hands, feet, head that the map
/// maps; the frames both have).
pub fn end_effector_error(
    skeleton: &Skeleton,
    map: &BoneMap,
    a: &Clip,
    b: &Clip,
) -> EndEffectorError {
    let js: Vec<usize> = ProfileBone::ALL
        .iter()
        .filter(|b| b.is_end_effector())
        .filter_map(|b| map.get(*b))
        .collect();
    let frames = a.frame_count().min(b.frame_count());
    if js.is_empty() || frames == 0 {
        return EndEffectorError {
            position_m: 0.0,
            rotation_deg: 0.0,
        };
    }
    let n = skeleton.len();
    let mut ga = vec![Affine3A::IDENTITY; n];
    let mut gb = vec![Affine3A::IDENTITY; n];
    let (mut sp, mut sr) = (0.0f64, 0.0f64);
    for f in 0..frames {
        fk::global_pose_into(skeleton, a.rotations_at(f), a.translations_at(f), &mut ga);
        fk::global_pose_into(skeleton, b.rotations_at(f), b.translations_at(f), &mut gb);
        for &j in &js {
            let (_, qa, ta) = ga[j].to_scale_rotation_translation();
            let (_, qb, tb) = gb[j].to_scale_rotation_translation();
            sp += ta.distance(tb) as f64;
            sr += rotation_angle(qa, qb).to_degrees() as f64;
        }
    }
    let k = (frames * js.len()) as f64;
    EndEffectorError {
        position_m: (sp / k) as f32,
        rotation_deg: (sr / k) as f32,
    }
}

/// Mean joint acceleration (m/s²) of `clip`: `|p(t+1) − 2 p(t) + p(t−1)| · fps²` of the global
/// positions of the mapped joints, averaged over them and frames 1..n−1 (0 under 3 frames).
pub fn jitter(skeleton: &Skeleton, map: &BoneMap, clip: &Clip) -> f32 {
    let acc = acceleration_per_frame(skeleton, map, clip);
    if acc.len() < 3 {
        return 0.0;
    }
    let inner = &acc[1..acc.len() - 1];
    (inner.iter().map(|&v| v as f64).sum::<f64>() / inner.len() as f64) as f32
}

/// Per frame, the mean joint acceleration (m/s²) of the mapped joints, as [`jitter`] counts it;
/// 0 at the first and last frame (and everywhere under 3 frames or without mapped joints).
pub fn acceleration_per_frame(skeleton: &Skeleton, map: &BoneMap, clip: &Clip) -> Vec<f32> {
    let js = mapped_joints(skeleton, map);
    let frames = clip.frame_count();
    let mut out = vec![0.0f32; frames];
    if js.is_empty() || frames < 3 {
        return out;
    }
    let n = skeleton.len();
    let mut g = vec![Affine3A::IDENTITY; n];
    let mut pos: Vec<Vec3> = Vec::with_capacity(frames * js.len());
    for f in 0..frames {
        fk::global_pose_into(
            skeleton,
            clip.rotations_at(f),
            clip.translations_at(f),
            &mut g,
        );
        pos.extend(js.iter().map(|&j| Vec3::from(g[j].translation)));
    }
    let k = js.len();
    let fps2 = (clip.fps as f64).powi(2);
    for (f, a) in out.iter_mut().enumerate().take(frames - 1).skip(1) {
        let mut sum = 0.0f64;
        for i in 0..k {
            let acc = pos[(f + 1) * k + i] - 2.0 * pos[f * k + i] + pos[(f - 1) * k + i];
            sum += acc.length() as f64 * fps2;
        }
        *a = (sum / k as f64) as f32;
    }
    out
}
