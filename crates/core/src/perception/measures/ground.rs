//! Feet and floor: measures of the ground, which penetration, contact, pose change and jitter
//! do not see (a body floating above the floor with its knees drawn up scores as well on those
//! as a grounded one).
//!
//! - **Planted**: a foot of the source is planted at a frame when its joint moves slower than a
//!   speed (m/s) and lies within a height (m) of its lowest point in the clip; the solver's
//!   foot term uses the same rule.
//! - **Foot skating**: the mean horizontal speed (cm/s) of a target's foot joint over the frames
//!   where the source's same foot is planted, by central differences. A foot that stays where it
//!   was planted scores 0.
//! - **Floor**: per frame, the height (cm, world Y) of the lowest foot point: the lowest skinned
//!   vertex carried by a foot or a toe (or, for a skeleton without a mesh, the lowest foot or toe
//!   joint). Summarised as its 5th, 50th and 95th percentiles, and, against the copy, as the
//!   mean floating (height above the copy's, frames where it is above) and sinking (below).

use crate::rig::{fk, skinning, BoneMap, Character, Clip, ProfileBone, Skeleton};
use glam::{Affine3A, Vec3};
use serde::Serialize;

const FEET: [ProfileBone; 2] = [ProfileBone::LeftFoot, ProfileBone::RightFoot];

/// The rule that says when a source foot is planted.
#[derive(Clone, Copy, Debug)]
pub struct PlantRule {
    /// Slower than this (m/s)…
    pub speed: f32,
    /// … and within this height (m) of the foot's lowest point in the clip.
    pub height: f32,
}

impl Default for PlantRule {
    /// The solver's default (`RetargetSettings::foot_plant_speed` and `foot_plant_height`).
    fn default() -> Self {
        PlantRule {
            speed: 0.25,
            height: 0.05,
        }
    }
}

/// Per frame, whether the left and the right foot of `clip` are planted under `rule` (a foot
/// the map does not have is never planted).
pub fn planted_feet(
    character: &Character,
    map: &BoneMap,
    clip: &Clip,
    rule: PlantRule,
) -> Vec<[bool; 2]> {
    let frames = clip.frame_count();
    let feet = foot_positions(character, map, clip);
    let mut out = vec![[false; 2]; frames];
    for (k, track) in feet.iter().enumerate() {
        let Some(track) = track else { continue };
        let floor = track.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
        for f in 0..frames {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(frames - 1));
            let dt = (b - a).max(1) as f32 / clip.fps;
            let speed = (track[b] - track[a]).length() / dt;
            out[f][k] = speed < rule.speed && track[f].y < floor + rule.height;
        }
    }
    out
}

/// Mean horizontal speed (cm/s) of `character`'s foot joints in `clip` over the frames where
/// `planted` (from the source) says the same foot is planted; `None` when no foot is planted or
/// the map has no feet.
pub fn foot_skating(
    character: &Character,
    map: &BoneMap,
    clip: &Clip,
    planted: &[[bool; 2]],
) -> Option<f32> {
    let speeds = planted_foot_speeds(character, map, clip, planted);
    let (sum, count) = speeds
        .iter()
        .flatten()
        .flatten()
        .fold((0.0f64, 0usize), |(s, n), &v| (s + v as f64, n + 1));
    (count > 0).then(|| (sum / count as f64) as f32)
}

/// Per frame and foot (left, right), the horizontal speed (cm/s) of `character`'s foot joint in
/// `clip` where `planted` says the source plants that foot, by central differences; `None` where
/// it does not (or the map has no such foot). Empty under 2 frames.
pub fn planted_foot_speeds(
    character: &Character,
    map: &BoneMap,
    clip: &Clip,
    planted: &[[bool; 2]],
) -> Vec<[Option<f32>; 2]> {
    let frames = clip.frame_count().min(planted.len());
    if frames < 2 {
        return Vec::new();
    }
    let feet = foot_positions(character, map, clip);
    let mut out = vec![[None; 2]; frames];
    for (k, track) in feet.iter().enumerate() {
        let Some(track) = track else { continue };
        for f in 0..frames {
            if !planted[f][k] {
                continue;
            }
            let (a, b) = (f.saturating_sub(1), (f + 1).min(frames - 1));
            let dt = (b - a).max(1) as f32 / clip.fps;
            let d = track[b] - track[a];
            out[f][k] = Some(100.0 * Vec3::new(d.x, 0.0, d.z).length() / dt);
        }
    }
    out
}

/// World positions (m) of the left and right foot joints at every frame.
fn foot_positions(character: &Character, map: &BoneMap, clip: &Clip) -> [Option<Vec<Vec3>>; 2] {
    let sk = &character.skeleton;
    let joints = FEET.map(|b| map.get(b).filter(|&j| j < sk.len()));
    let mut out: [Option<Vec<Vec3>>; 2] = [None, None];
    for (k, j) in joints.iter().enumerate() {
        if j.is_some() {
            out[k] = Some(Vec::with_capacity(clip.frame_count()));
        }
    }
    let mut g = vec![Affine3A::IDENTITY; sk.len()];
    for f in 0..clip.frame_count() {
        fk::global_pose_into(sk, clip.rotations_at(f), clip.translations_at(f), &mut g);
        for (k, j) in joints.iter().enumerate() {
            if let (Some(j), Some(t)) = (j, out[k].as_mut()) {
                t.push(Vec3::from(g[*j].translation));
            }
        }
    }
    out
}

/// Per joint, the foot or toe it belongs to: its own bone, or the bone of the nearest mapped
/// joint above it where the map does not name it (`BoneMap::bone_per_joint`).
fn foot_per_joint(skeleton: &Skeleton, map: &BoneMap) -> Vec<Option<ProfileBone>> {
    map.bone_per_joint(skeleton)
        .into_iter()
        .map(|b| {
            b.filter(|b| {
                matches!(
                    b,
                    ProfileBone::LeftFoot
                        | ProfileBone::RightFoot
                        | ProfileBone::LeftToe
                        | ProfileBone::RightToe
                )
            })
        })
        .collect()
}

/// The skinned vertices the feet carry, per mesh: each vertex whose largest weight is on a
/// foot or toe joint or a joint below one that the map does not name, with that bone. The
/// measure of the lowest foot point and the copy's sole lift (`retarget::sole`) read the
/// same skin.
pub fn foot_vertices(
    character: &Character,
    map: &BoneMap,
) -> Vec<(usize, Vec<(usize, ProfileBone)>)> {
    let feet = foot_per_joint(&character.skeleton, map);
    let foot = |j: usize| feet.get(j).copied().flatten();
    character
        .meshes
        .iter()
        .enumerate()
        .map(|(m, mesh)| {
            let vs =
                (0..mesh.positions.len())
                    .filter_map(|v| {
                        let (k, _) = mesh.weights[v].iter().enumerate().fold(
                            (0, f32::MIN),
                            |best, (k, w)| if *w > best.1 { (k, *w) } else { best },
                        );
                        foot(mesh.joints[v][k] as usize).map(|b| (v, b))
                    })
                    .collect::<Vec<_>>();
            (m, vs)
        })
        .filter(|(_, vs)| !vs.is_empty())
        .collect()
}

/// Per frame, the height (cm) of the lowest foot point of `character` in `clip`: the lowest
/// of its [`foot_vertices`]; without such vertices, the lowest foot or toe joint. Empty when
/// the map has no feet.
pub fn lowest_foot_cm(character: &Character, map: &BoneMap, clip: &Clip) -> Vec<f32> {
    let sk = &character.skeleton;
    let feet = foot_per_joint(sk, map);
    let foot_joints: Vec<usize> = (0..sk.len()).filter(|&j| feet[j].is_some()).collect();
    if foot_joints.is_empty() {
        return Vec::new();
    }
    let vertices = foot_vertices(character, map);
    let mut g = vec![Affine3A::IDENTITY; sk.len()];
    let mut skin = vec![Affine3A::IDENTITY; sk.len()];
    (0..clip.frame_count())
        .map(|f| {
            fk::global_pose_into(sk, clip.rotations_at(f), clip.translations_at(f), &mut g);
            let lowest = if vertices.is_empty() {
                foot_joints
                    .iter()
                    .map(|&j| g[j].translation.y)
                    .fold(f32::INFINITY, f32::min)
            } else {
                fk::skin_matrices_into(sk, &g, &mut skin);
                let mut low = f32::INFINITY;
                for (m, vs) in &vertices {
                    let mesh = &character.meshes[*m];
                    for &(v, _) in vs {
                        let p = skinning::blended_matrix(mesh, &skin, v)
                            .transform_point3(mesh.positions[v]);
                        low = low.min(p.y);
                    }
                }
                low
            };
            100.0 * lowest
        })
        .collect()
}

/// The floor measure of one motion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Floor {
    /// Percentiles of the lowest foot point's height over frames (cm).
    pub p5_cm: f32,
    pub median_cm: f32,
    pub p95_cm: f32,
    /// Against the copy: the mean over frames of how far the lowest foot point is above the
    /// copy's (floating) and below it (sinking), in cm; `None` for the source (another body).
    pub floating_cm: Option<f32>,
    pub sinking_cm: Option<f32>,
}

impl Floor {
    /// From per-frame heights (cm) and, when measured against it, the copy's.
    pub fn of(heights: &[f32], copy: Option<&[f32]>) -> Option<Floor> {
        if heights.is_empty() {
            return None;
        }
        let mut sorted = heights.to_vec();
        sorted.sort_by(f32::total_cmp);
        let pct = |p: f32| sorted[((sorted.len() - 1) as f32 * p).round() as usize];
        let (floating_cm, sinking_cm) = match copy {
            Some(c) => {
                let n = heights.len().min(c.len()).max(1) as f32;
                let diff = heights.iter().zip(c).map(|(h, c)| h - c);
                let up: f32 = diff.clone().map(|d| d.max(0.0)).sum();
                let down: f32 = diff.map(|d| (-d).max(0.0)).sum();
                (Some(up / n), Some(down / n))
            }
            None => (None, None),
        };
        Some(Floor {
            p5_cm: pct(0.05),
            median_cm: pct(0.5),
            p95_cm: pct(0.95),
            floating_cm,
            sinking_cm,
        })
    }
}
