//! Which way a skeleton stands: its body axis against the world's up.
//!
//! The **body axis** of a pose bisects the torso's direction up (hip joints to neck) and the
//! legs' down (hip joints to the feet): a standing body's torso leans a few degrees forward on most rigs
//! (Mixamo's neck sits in front of its hips), its legs hang a few degrees the other way, and
//! the bisector stands straight. Without legs it is the torso's direction.
//!
//! - A **body** (a skinned character) is measured in its rest pose.
//! - A **motion** is measured in its clip, in its most upright frames (the 2nd percentile), so a bow
//!   or a fall does not make a standing performer lie down; a BVH's zero pose says nothing of
//!   its up (MotionBuilder-style zero poses lie along X in Y-up files).
//!
//! [`Up`] is what fidelity reports ("up"); the importers decide a file's up axis from the same
//! axes (`io::conventions`).

use super::bone_axis::BoneAxis;
use super::floor::hip_joints;
use super::{fk, BoneMap, Clip, ProfileBone, Skeleton};
use glam::Vec3;
use serde::Serialize;

/// A pose is a straight body when its torso and legs are further apart than this (degrees): a
/// T-pose or an A-pose is 170–180°.
pub const STRAIGHT_DEG: f32 = 150.0;

/// The share of frames a motion's up is read from: its most upright fiftieth.
const MOST_UPRIGHT: f32 = 0.02;

/// Where an up was read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UpSource {
    /// The rest pose.
    Rest,
    /// The clip's most upright frames.
    Clip,
}

/// The angle between a skeleton's body axis and the world's up (degrees), and where it was
/// read.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Up {
    pub deg: f32,
    pub source: UpSource,
}

/// The unit direction from the hip joints to the mean of the mapped feet; `None` without
/// both feet (knees alone sit forward of the hips on a toy's bent legs).
fn legs_direction(map: &BoneMap, positions: &[Vec3]) -> Option<Vec3> {
    use ProfileBone::*;
    let hips = hip_joints(map, positions)?;
    let [l, r] = [LeftFoot, RightFoot].map(|b| map.get(b).and_then(|j| positions.get(j)));
    (0.5 * (*l? + *r?) - hips).try_normalize()
}

/// The body axis of a pose (unit, world), and whether the pose is a straight body (torso and
/// legs more than [`STRAIGHT_DEG`] apart); `None` without a torso.
pub fn pose_axis(torso: &BoneAxis, map: &BoneMap, positions: &[Vec3]) -> Option<(Vec3, bool)> {
    // From the hip joints (a ground root's hips joint lies at the feet).
    let top = torso.vector(positions) + positions[torso.start];
    let up = (top - hip_joints(map, positions)?).try_normalize()?;
    match legs_direction(map, positions) {
        Some(down) => {
            let straight = up.dot(down) < STRAIGHT_DEG.to_radians().cos();
            Some(((up - down).try_normalize().unwrap_or(up), straight))
        }
        None => Some((up, false)),
    }
}

fn rest_positions(skeleton: &Skeleton) -> Vec<Vec3> {
    (0..skeleton.len())
        .map(|j| skeleton.rest_position(j))
        .collect()
}

/// Per frame, the body axis (frames without one are skipped).
fn clip_axes(skeleton: &Skeleton, map: &BoneMap, clip: &Clip) -> Vec<Vec3> {
    let Some(torso) = BoneAxis::torso(skeleton, map) else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(clip.frame_count());
    fk::for_each_frame_positions(skeleton, clip, |_, p| {
        out.extend(pose_axis(&torso, map, p).map(|(a, _)| a));
    });
    out
}

fn from_up_deg(axis: Vec3) -> f32 {
    axis.y.clamp(-1.0, 1.0).acos().to_degrees()
}

/// A body's up: its rest pose's body axis against the world's up; `None` without a torso.
pub fn rest_up(skeleton: &Skeleton, map: &BoneMap) -> Option<Up> {
    let torso = BoneAxis::torso(skeleton, map)?;
    let (axis, _) = pose_axis(&torso, map, &rest_positions(skeleton))?;
    Some(Up {
        deg: from_up_deg(axis),
        source: UpSource::Rest,
    })
}

/// The up of a rest pose that is a straight body (torso and legs opposite), `None` for one
/// that is not (a zero pose along X) or has no torso.
pub fn straight_rest_up(skeleton: &Skeleton, map: &BoneMap) -> Option<Up> {
    let torso = BoneAxis::torso(skeleton, map)?;
    match pose_axis(&torso, map, &rest_positions(skeleton))? {
        (axis, true) => Some(Up {
            deg: from_up_deg(axis),
            source: UpSource::Rest,
        }),
        _ => None,
    }
}

/// A motion's up: the body axis against the world's up in `clip`'s most upright frames (the
/// 2nd percentile); `None` without a torso or frames.
pub fn clip_up(skeleton: &Skeleton, map: &BoneMap, clip: &Clip) -> Option<Up> {
    let mut angles: Vec<f32> = clip_axes(skeleton, map, clip)
        .into_iter()
        .map(from_up_deg)
        .collect();
    if angles.is_empty() {
        return None;
    }
    angles.sort_by(f32::total_cmp);
    let k = ((angles.len() as f32 * MOST_UPRIGHT) as usize).min(angles.len() - 1);
    Some(Up {
        deg: angles[k],
        source: UpSource::Clip,
    })
}
