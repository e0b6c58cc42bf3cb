//! The skeletal copy (METHOD.md §2): the baseline every retargeter has.
//!
//! For each mapped bone the source's global rotation change from its reference pose,
//! `ΔW(t) = W_src(t) · W_src_ref⁻¹`, is put on the target after aligning the target's reference
//! bone direction onto the source's: `W_tgt(t) = ΔW(t) · A · W_tgt_ref`, `A` the shortest
//! rotation between the two reference directions (limbs only: see [`copy_with_references`]).
//! The references (`rig::reference`) are canonical T-poses facing +Z, so `A` is nearly the
//! identity and the copy keeps the performer's heading in the world.
//! Local rotations follow from the parents' globals; joints the map does not name keep their
//! rest local rotation. The hips' path is scaled by the ratio of hip heights, and where the
//! source stands on its floor the target's feet are put as high over its own (the ground fit:
//! legs of other proportions bending the same angles would float or sink).

use super::spine_curve::{curve_follows, Chain};
use crate::rig::floor::{ground_weight, hip_joints_in, Feet};
use crate::rig::{BoneMap, Clip, ProfileBone, Reference, RestChoice, Skeleton};
use glam::{Affine3A, Quat, Vec3};
use rayon::prelude::*;

/// Why a copy could not be made.
#[derive(Clone, Debug, thiserror::Error)]
pub enum CopyError {
    #[error("the {which} character has no joint mapped to the hips: fix its bone map")]
    NoHips { which: &'static str },
    #[error("the clip has {clip} joints but the source skeleton has {skeleton}")]
    ClipMismatch { clip: usize, skeleton: usize },
    #[error("the two bone maps share only {0} profile bones; at least 6 are needed")]
    TooFewShared(usize),
    #[error("no reference pose for the {which} character: {message}; name a frame where it stands in a T- or A-pose (--rest-frame N)")]
    Reference {
        which: &'static str,
        message: String,
    },
}

/// One side of a copy: a skeleton, its bone map and the reference pose its rotations are
/// measured from.
#[derive(Clone, Copy)]
pub struct CopySide<'a> {
    pub skeleton: &'a Skeleton,
    pub map: &'a BoneMap,
    pub reference: &'a Reference,
}

/// Reference facts the copy needs about one side.
struct Side<'a> {
    side: CopySide<'a>,
    hips: usize,
}

impl<'a> Side<'a> {
    fn new(side: CopySide<'a>, which: &'static str) -> Result<Self, CopyError> {
        let hips = side
            .map
            .get(ProfileBone::Hips)
            .ok_or(CopyError::NoHips { which })?;
        Ok(Side { side, hips })
    }

    /// Reference direction of profile bone `b` (world, unit).
    fn bone_direction(&self, b: ProfileBone) -> Option<Vec3> {
        self.side
            .reference
            .bone_direction(self.side.skeleton, self.side.map, b)
    }

    fn chain(&self) -> Chain<'a> {
        Chain {
            skeleton: self.side.skeleton,
            map: self.side.map,
            reference: self.side.reference,
        }
    }

    fn rest_rot(&self, j: usize) -> Quat {
        self.side.reference.global_rotations[j]
    }
}

/// What a target joint follows: the blend of two source joints' rotation changes (`from`
/// with weight `1 − weight`, `to` with `weight`; one joint when they are the same), turned by
/// the alignment `align`.
#[derive(Clone, Copy)]
struct Follow {
    from: usize,
    to: usize,
    weight: f32,
    align: Quat,
}

/// The target's motion as a skeletal copy of `clip` (on `source`) onto `target`.
/// The result has the source clip's frames and frame rate.
/// The references are the automatic ones ([`RestChoice::Auto`]): the source's from its
/// skeleton and this clip, the target's from its rest pose.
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
    let reference = |s, m, c, which| {
        Reference::build(s, m, c, RestChoice::Auto).map_err(|e| CopyError::Reference {
            which,
            message: e.to_string(),
        })
    };
    let src_ref = reference(source, source_map, Some(clip), "source")?;
    let tgt_ref = reference(target, target_map, None, "target")?;
    copy_with_references(
        CopySide {
            skeleton: source,
            map: source_map,
            reference: &src_ref,
        },
        clip,
        CopySide {
            skeleton: target,
            map: target_map,
            reference: &tgt_ref,
        },
    )
}

/// The skeletal copy of `clip` (on `source`) onto `target`, each side's rotations measured
/// from its own reference pose. The result has the clip's frames and frame rate.
pub fn copy_with_references(
    source: CopySide,
    clip: &Clip,
    target: CopySide,
) -> Result<Clip, CopyError> {
    let (source_map, target_map) = (source.map, target.map);
    if clip.joint_count != source.skeleton.len() {
        return Err(CopyError::ClipMismatch {
            clip: clip.joint_count,
            skeleton: source.skeleton.len(),
        });
    }
    let src = Side::new(source, "source")?;
    let tgt = Side::new(target, "target")?;
    let (source, target) = (source.skeleton, target.skeleton);
    let shared = ProfileBone::ALL
        .iter()
        .filter(|b| source_map.get(**b).is_some() && target_map.get(**b).is_some())
        .count();
    if shared < 6 {
        return Err(CopyError::TooFewShared(shared));
    }
    // F turns the source's world onto the target's facing (the identity between canonical
    // references, which both face +Z: the copy keeps the performer's heading).
    let turn = Quat::from_rotation_arc(src.side.reference.facing, tgt.side.reference.facing);

    // Per target joint: the source joint it follows and the alignment A, the shortest turn of
    // the target's reference bone direction onto the source's. Limbs align (A-pose onto
    // T-pose; between canonical references A is the identity up to rounding). The torso keeps
    // A = identity: both references stand it up from the hips, each in its own rig's curve,
    // and aligning single spine bones would put one rig's joint placement on the other. The
    // neck, shoulders, hands, feet and toes take their parent's A (so does a head without an
    // axis): where a rig puts the ankle above the ball of the foot, or the neck joint on the
    // neck, changes the bone's angle and not the body's posture, so a flat foot stays flat
    // and a level head level rather than copy another rig's bone angle.
    let mut follow: Vec<Option<Follow>> = vec![None; target.len()];
    let mut align = [Quat::IDENTITY; ProfileBone::COUNT];
    for b in ProfileBone::ALL {
        use ProfileBone::*;
        let inherited = b
            .parent()
            .map(|p| align[p.index()])
            .unwrap_or(Quat::IDENTITY);
        let a = match b {
            Hips | Spine | Chest | UpperChest => Quat::IDENTITY,
            Neck | LeftShoulder | RightShoulder | LeftHand | RightHand | LeftFoot | RightFoot
            | LeftToe | RightToe => inherited,
            _ => match (tgt.bone_direction(b), src.bone_direction(b)) {
                (Some(dt), Some(ds)) => Quat::from_rotation_arc(dt, turn * ds),
                _ => inherited,
            },
        };
        align[b.index()] = a;
        if let (Some(tj), Some(sj)) = (target_map.get(b), source_map.get(b)) {
            follow[tj] = Some(Follow {
                from: sj,
                to: sj,
                weight: 0.0,
                align: a,
            });
        }
    }
    // Between the hips and the head, joints follow the source's spine as a curve
    // (`spine_curve`), with the torso's alignment: none.
    for c in curve_follows(&src.chain(), &tgt.chain()) {
        follow[c.target] = Some(Follow {
            from: c.from,
            to: c.to,
            weight: c.weight,
            align: Quat::IDENTITY,
        });
    }

    let scale = tgt.side.reference.hip_height / src.side.reference.hip_height;
    let frames = clip.frame_count();
    // The pelvis each side's path is measured at (the hips joint on most rigs).
    let pelvis_origin = |s: &Side| {
        s.side
            .reference
            .pelvis_at(s.side.reference.hips_origin, s.rest_rot(s.hips))
    };
    let src_rest_pelvis = pelvis_origin(&src);
    let tgt_rest_pelvis = pelvis_origin(&tgt);
    // The feet of each side, measured on its reference (`rig::floor::Feet`).
    let feet = [&src, &tgt].map(|s| Feet::of(s.side.map, &s.side.reference.positions));
    let floors = [&src, &tgt].map(|s| s.side.reference.floor.height);
    let legs = [&src, &tgt].map(|s| s.side.reference.leg_length.max(1e-3));
    let standing = [&src, &tgt].map(|s| s.side.reference.hip_joints_height);

    let mut out = Clip::rest(target, frames, clip.fps, &clip.name);
    let nt = target.len();
    let ns = source.len();
    // Per frame: where the hips joint goes before its height is fitted (world), the inverse of
    // its parent's transform, and the lift the fit asks for (metres).
    let mut placed = vec![(Vec3::ZERO, Affine3A::IDENTITY, 0.0f32); frames];
    out.rotations
        .par_chunks_mut(nt)
        .zip(out.translations.par_chunks_mut(nt))
        .zip(placed.par_iter_mut())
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
            |(src_g, src_rot, tgt_rot, tgt_g), (f, ((rot, tr), place))| {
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
                        Some(fw) => {
                            let delta = |sj: usize| src_rot[sj] * src.rest_rot(sj).inverse();
                            let d = if fw.weight == 0.0 {
                                delta(fw.from)
                            } else {
                                delta(fw.from).slerp(delta(fw.to), fw.weight)
                            };
                            (turn * d * turn.inverse() * fw.align * tgt.rest_rot(j)).normalize()
                        }
                        None => parent_rot * target.rest_local[j].rotation,
                    };
                    tgt_rot[j] = global;
                    rot[j] = (parent_rot.inverse() * global).normalize();
                }
                // The pelvis follows the source's pelvis: the displacement from rest, turned and
                // scaled by the ratio of hip heights; the hips joint is placed under it.
                let p = src
                    .side
                    .reference
                    .pelvis_at(Vec3::from(src_g[src.hips].translation), src_rot[src.hips]);
                let want_pelvis = tgt_rest_pelvis + turn * (p - src_rest_pelvis) * scale;
                let want = want_pelvis - tgt_rot[tgt.hips] * tgt.side.reference.pelvis_local;
                crate::rig::fk::global_pose_into(target, rot, tr, tgt_g);
                let parent = target.parents[tgt.hips]
                    .map(|p| tgt_g[p])
                    .unwrap_or(Affine3A::IDENTITY);
                tr[tgt.hips] = parent.inverse().transform_point3(want);
                // The height, in leg lengths (legs of other proportions bend the same angles to
                // another share of their hip height, so the scaled path alone floats or sinks
                // the feet): where the source stands on its floor, the target's feet stand as
                // high over its own; in the air, its hip joints stand as high over their
                // standing height; between, a blend of the two.
                crate::rig::fk::global_pose_into(target, rot, tr, tgt_g);
                let ratio = legs[1] / legs[0];
                let height = |s: &Side, g: &[Affine3A]| {
                    hip_joints_in(s.side.map, g).map_or(g[s.hips].translation.y, |h| h.y)
                };
                let air = (height(&src, src_g) - floors[0] - standing[0]) * ratio + standing[1]
                    - (height(&tgt, tgt_g) - floors[1]);
                let lift = match &feet {
                    [Some(fs), Some(ft)] => {
                        let above = fs.level_in(src_g) - floors[0];
                        let w = ground_weight(above / legs[0]);
                        let ground = above * ratio - (ft.level_in(tgt_g) - floors[1]);
                        w * ground + (1.0 - w) * air
                    }
                    _ => air,
                };
                *place = (
                    want,
                    parent.inverse(),
                    if lift.is_finite() { lift } else { 0.0 },
                );
            },
        );
    // The lift, smoothed in time: the lowest foot joint passes from one foot (or heel) to the
    // other with a kink, which every joint above would take as an acceleration. It stays within
    // `LIFT_HOLD` leg lengths of the fit (a landing is fast).
    let raw: Vec<f32> = placed.iter().map(|p| p.2).collect();
    let smoothed = smooth(&raw, LIFT_SMOOTHING_S * clip.fps);
    let hold = LIFT_HOLD * legs[1];
    for (f, (want, parent_inv, lift)) in placed.iter().enumerate() {
        let lift = smoothed[f].clamp(lift - hold, lift + hold);
        out.translations_at_mut(f)[tgt.hips] = parent_inv.transform_point3(*want + Vec3::Y * lift);
    }
    out.animated_translation[tgt.hips] = true;
    Ok(out)
}

/// The lift's smoothing (seconds: the Gaussian's standard deviation).
const LIFT_SMOOTHING_S: f32 = 0.08;
/// How far the smoothed lift may leave the fit (leg lengths).
const LIFT_HOLD: f32 = 0.01;

/// `values` smoothed by a Gaussian of `sigma` frames (as they are under half a frame), the ends
/// held.
fn smooth(values: &[f32], sigma: f32) -> Vec<f32> {
    if !(sigma >= 0.5) || values.len() < 3 {
        return values.to_vec();
    }
    let reach = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f32> = (-reach..=reach)
        .map(|k| (-0.5 * (k as f32 / sigma).powi(2)).exp())
        .collect();
    let n = values.len() as isize;
    (0..n)
        .map(|f| {
            let (mut sum, mut weight) = (0.0f32, 0.0f32);
            for (i, k) in (-reach..=reach).enumerate() {
                let at = (f + k).clamp(0, n - 1) as usize;
                sum += kernel[i] * values[at];
                weight += kernel[i];
            }
            sum / weight
        })
        .collect()
}
