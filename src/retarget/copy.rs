//! The skeletal copy (METHOD.md §2): the baseline every retargeter has.
//!
//! For each mapped bone the source's global rotation change from its rest pose,
//! `ΔW(t) = W_src(t) · W_src_rest⁻¹`, is put on the target after aligning the target's rest bone
//! direction onto the source's: `W_tgt(t) = ΔW(t) · A · W_tgt_rest`, `A` the shortest rotation
//! between the two rest directions (limbs only: see `skeletal_copy`). Both characters are first turned to face the same way.
//! Local rotations follow from the parents' globals; joints the map does not name keep their
//! rest local rotation. The hips' path is scaled by the ratio of hip heights.

use crate::rig::{BoneMap, Clip, ProfileBone, Skeleton};
use glam::{Affine3A, Quat, Vec3};
use rayon::prelude::*;

/// Why a copy could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CopyError {
    #[error("the {which} character has no joint mapped to the hips: fix its bone map")]
    NoHips { which: &'static str },
    #[error("the clip has {clip} joints but the source skeleton has {skeleton}")]
    ClipMismatch { clip: usize, skeleton: usize },
    #[error("the two bone maps share only {0} profile bones; at least 6 are needed")]
    TooFewShared(usize),
}

/// Rest-pose facts the copy needs about one side.
struct Side<'a> {
    skeleton: &'a Skeleton,
    map: &'a BoneMap,
    /// Global rest rotation of every joint (scale ignored).
    rest_rot: Vec<Quat>,
    /// Horizontal unit vector the character faces at rest.
    facing: Vec3,
    hips: usize,
    /// Hips height above the lowest joint at rest (metres).
    hip_height: f32,
}

impl<'a> Side<'a> {
    fn new(
        skeleton: &'a Skeleton,
        map: &'a BoneMap,
        which: &'static str,
    ) -> Result<Self, CopyError> {
        let hips = map
            .get(ProfileBone::Hips)
            .ok_or(CopyError::NoHips { which })?;
        let rest_rot = global_rotations(skeleton, |j| skeleton.rest_local[j].rotation);
        let floor = (0..skeleton.len())
            .map(|j| skeleton.rest_position(j).y)
            .fold(f32::INFINITY, f32::min);
        let hip_height = (skeleton.rest_position(hips).y - floor).max(1e-3);
        Ok(Side {
            skeleton,
            map,
            rest_rot,
            facing: map.facing(skeleton),
            hips,
            hip_height,
        })
    }

    /// Rest direction of profile bone `b` (world, unit), from its joint to its profile child.
    fn bone_direction(&self, b: ProfileBone) -> Option<Vec3> {
        let j = self.map.get(b)?;
        let c = self.map.get(b.child()?)?;
        (self.skeleton.rest_position(c) - self.skeleton.rest_position(j)).try_normalize()
    }
}

/// Global rotations from local ones, ignoring scale.
fn global_rotations(skeleton: &Skeleton, local: impl Fn(usize) -> Quat) -> Vec<Quat> {
    let mut out = vec![Quat::IDENTITY; skeleton.len()];
    for j in 0..skeleton.len() {
        out[j] = match skeleton.parents[j] {
            Some(p) => out[p] * local(j),
            None => local(j),
        };
    }
    out
}

/// The target's motion as a skeletal copy of `clip` (on `source`) onto `target`.
/// The result has the source clip's frames and frame rate.
pub fn skeletal_copy(
    source: &Skeleton,
    source_map: &BoneMap,
    clip: &Clip,
    target: &Skeleton,
    target_map: &BoneMap,
) -> Result<Clip, CopyError> {
    if clip.joint_count != source.len() {
        return Err(CopyError::ClipMismatch {
            clip: clip.joint_count,
            skeleton: source.len(),
        });
    }
    let src = Side::new(source, source_map, "source")?;
    let tgt = Side::new(target, target_map, "target")?;
    let shared = ProfileBone::ALL
        .iter()
        .filter(|b| source_map.get(**b).is_some() && target_map.get(**b).is_some())
        .count();
    if shared < 6 {
        return Err(CopyError::TooFewShared(shared));
    }
    // F turns the source's world onto the target's facing.
    let turn = Quat::from_rotation_arc(src.facing, tgt.facing);

    // Per target joint: the source joint it follows and the alignment A. Limb bones align
    // their rest directions (A-pose onto T-pose). The torso, neck, head and shoulders stand
    // upright at rest on both bodies, and rigs place their joints differently (a short
    // hips→waist bone can point anywhere), so aligning their directions would tilt the
    // pelvis: they keep A = identity. Hands and toes take their parent's A.
    let mut follow: Vec<Option<(usize, Quat)>> = vec![None; target.len()];
    let mut align = [Quat::IDENTITY; ProfileBone::COUNT];
    for b in ProfileBone::ALL {
        use ProfileBone::*;
        let inherited = b
            .parent()
            .map(|p| align[p.index()])
            .unwrap_or(Quat::IDENTITY);
        let a = match b {
            LeftUpperArm | LeftForearm | RightUpperArm | RightForearm | LeftThigh | LeftShin
            | LeftFoot | RightThigh | RightShin | RightFoot => {
                match (tgt.bone_direction(b), src.bone_direction(b)) {
                    (Some(dt), Some(ds)) => Quat::from_rotation_arc(dt, turn * ds),
                    _ => inherited,
                }
            }
            LeftHand | RightHand | LeftToe | RightToe => inherited,
            _ => Quat::IDENTITY,
        };
        align[b.index()] = a;
        if let (Some(tj), Some(sj)) = (target_map.get(b), source_map.get(b)) {
            follow[tj] = Some((sj, a));
        }
    }

    let scale = tgt.hip_height / src.hip_height;
    let frames = clip.frame_count();
    let src_rest_hips = source.rest_position(src.hips);
    let tgt_rest_hips = target.rest_position(tgt.hips);

    let mut out = Clip::rest(target, frames, clip.fps, &clip.name);
    let nt = target.len();
    let ns = source.len();
    out.rotations
        .par_chunks_mut(nt)
        .zip(out.translations.par_chunks_mut(nt))
        .enumerate()
        .for_each_init(
            || {
                (
                    vec![Affine3A::IDENTITY; ns],
                    vec![Quat::IDENTITY; ns],
                    vec![Quat::IDENTITY; nt],
                    vec![Affine3A::IDENTITY; nt],
                )
            },
            |(src_g, src_rot, tgt_rot, tgt_g), (f, (rot, tr))| {
                crate::rig::fk::global_pose_into(
                    source,
                    clip.rotations_at(f),
                    clip.translations_at(f),
                    src_g,
                );
                let lr = clip.rotations_at(f);
                for j in 0..ns {
                    src_rot[j] = match source.parents[j] {
                        Some(p) => src_rot[p] * lr[j],
                        None => lr[j],
                    };
                }
                for j in 0..nt {
                    let parent_rot = target.parents[j]
                        .map(|p| tgt_rot[p])
                        .unwrap_or(Quat::IDENTITY);
                    let global = match follow[j] {
                        Some((sj, a)) => {
                            let delta = src_rot[sj] * src.rest_rot[sj].inverse();
                            (turn * delta * turn.inverse() * a * tgt.rest_rot[j]).normalize()
                        }
                        None => parent_rot * target.rest_local[j].rotation,
                    };
                    tgt_rot[j] = global;
                    rot[j] = (parent_rot.inverse() * global).normalize();
                }
                // The hips follow the source's hips: the displacement from rest, turned and
                // scaled by the ratio of hip heights.
                let p = Vec3::from(src_g[src.hips].translation);
                let want = tgt_rest_hips + turn * (p - src_rest_hips) * scale;
                crate::rig::fk::global_pose_into(target, rot, tr, tgt_g);
                let parent = target.parents[tgt.hips]
                    .map(|p| tgt_g[p])
                    .unwrap_or(Affine3A::IDENTITY);
                tr[tgt.hips] = parent.inverse().transform_point3(want);
            },
        );
    out.animated_translation[tgt.hips] = true;
    Ok(out)
}
