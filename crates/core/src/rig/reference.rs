//! The reference pose: the standing pose a skeletal copy measures every rotation from
//! (METHOD.md §2 calls it the rest pose). It is built from the skeleton itself and never taken
//! from one frame of a clip.
//!
//! **Canonical T-pose.** Every reference faces +Z with its left at +X and Y up. The hips take
//! their frame from the whole torso (hips to neck is up) and the thighs (left minus right);
//! limbs point along the canonical T-pose, arms out along ±X, legs down, feet forward. The
//! spine keeps its own curve, stood up with the hips.
//!
//! **What the skeleton cannot say.** A direction leaves the turn about the bone's own axis
//! open, and a zero pose need not be a pose at all:
//! - when the rest pose is a standing body (a skinned body's bind pose, a T-pose BVH), the
//!   twists are the rest pose's, and shoulders, neck, head and feet keep their rest orientation
//!   in the world (turned to face +Z) ([`ReferenceKind::StandingRest`]);
//! - otherwise (MotionBuilder-style BVH whose zero pose lies along X; Character Creator BVH
//!   with every offset up) the clip says it, from statistics of the whole take
//!   ([`ReferenceKind::Built`]): the thigh's twist from the side its knee bends to and the
//!   upper arm's from its elbow (hinges: the same in every clip of a rig); a joint orient baked
//!   into the channels (the mean over the upright frames far from the zero: MotionBuilder's 90°
//!   spine twist, its 180° thighs, a clavicle along the spine) from that mean; a foot's pitch
//!   from its flattest planted frames. Anywhere else the file's zero is the rig's neutral.
//!
//! Where a skeleton is too odd for this, the user names a frame ([`RestChoice::Frame`]) or
//! keeps the rest pose as the file has it ([`RestChoice::AsIs`]).

use super::body_frame::{BodyFrame, BodyFrameError};
use super::bone_axis::BoneAxis;
use super::floor::{clip_floor, lowest_foot, Ball, Feet, Floor, FloorSource};
use super::rotation::{arc, circular_mean, frame_rotation, swing_angle, twist_angle};
use super::{BoneMap, Clip, ProfileBone, Skeleton};
use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// Which reference the user asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RestChoice {
    /// The canonical T-pose built from the skeleton (and, where its rest is not a standing
    /// body, from its clip's joint axes).
    #[default]
    Auto,
    /// The rest pose exactly as the file has it: its zero pose (BVH) or bind pose (glTF).
    AsIs,
    /// Frame N of the clip, exactly as it is: for a take that starts in a clean T-pose.
    Frame(usize),
}

impl std::fmt::Display for RestChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RestChoice::Auto => write!(f, "auto"),
            RestChoice::AsIs => write!(f, "as in the file"),
            RestChoice::Frame(n) => write!(f, "frame {n}"),
        }
    }
}

/// How a reference was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// The rest pose is a standing body: limbs turned to the T-pose, twists kept.
    StandingRest,
    /// The rest pose is not a standing body: canonical T-pose, twists from the clip's joint
    /// axes (or from the rest, noted, when there is no clip).
    Built,
    /// The rest pose as the file has it.
    AsIs,
    /// A frame of the clip as it is.
    Frame(usize),
}

/// Why no reference could be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReferenceError {
    #[error("{0}")]
    Frame(#[from] BodyFrameError),
    #[error("the reference frame {frame} is past the clip's last frame ({frames} frames)")]
    FrameOutOfRange { frame: usize, frames: usize },
    #[error("the clip has {clip} joints but the skeleton has {skeleton}")]
    ClipMismatch { clip: usize, skeleton: usize },
}

/// The reference pose of one skeleton.
#[derive(Clone, Debug)]
pub struct Reference {
    pub kind: ReferenceKind,
    /// Local rotation of every joint (translations and scales are the rest pose's).
    pub local_rotations: Vec<Quat>,
    /// Global rotation of every joint (joint space to world, scale left out).
    pub global_rotations: Vec<Quat>,
    /// World position of every joint (metres), with the hips where the rest pose has them.
    pub positions: Vec<Vec3>,
    /// Where the body faces in its rest pose as the file has it (horizontal, unit), `None`
    /// when that pose gives no heading (a zero pose lying down).
    pub rest_facing: Option<Vec3>,
    /// Where the body faces in the reference (+Z for the canonical kinds).
    pub facing: Vec3,
    /// The hips joint's world position the hip path is measured from (metres): the reference's
    /// hips, or for a built reference over the clip's floor by [`Reference::hip_height`].
    pub hips_origin: Vec3,
    /// Height of the pelvis (the hips, see `pelvis_local`) above the lowest foot joint in the
    /// reference (metres): how high the body's hips stand (for the legs alone, `leg_length`).
    pub hip_height: f32,
    /// The legs' length (metres): thigh, shin and the ankle's height over the floor in the
    /// reference, the mean of both legs ([`Reference::hip_height`] where no leg is mapped).
    /// Knees bend the same angles to the same share of it on every body.
    pub leg_length: f32,
    /// The hip joints' height (`rig::floor::hip_joints`) over the lowest foot joint in the
    /// reference (metres): where the legs start when the body stands.
    pub hip_joints_height: f32,
    /// Where the pelvis is in the hips joint's own space (reference rotation, metres): zero
    /// where the hips joint sits in the pelvis, as on most rigs; the thighs' midpoint where it
    /// sits further than [`PELVIS_SHARE`] of the legs' length from it (a ground root the legs
    /// hang from, as Quaternius's `Root`). The hips' height and path are the pelvis's.
    pub pelvis_local: Vec3,
    /// The floor the skeleton stands on (`rig::floor`): the rest pose's feet, or its clip's
    /// when the clip never stands there (a BVH whose zero pose hangs below the take's floor),
    /// or for a built reference the clip's. `hips_origin` stands on it.
    pub floor: Floor,
    /// The fronts of the soles of feet without toes, from the skin (`retarget::sole`; empty
    /// until a skinned body's are set): where such a foot stands on its ball
    /// (`rig::floor::Feet::of_reference`).
    pub balls: Vec<Ball>,
    /// How twists were decided and anything odd, for the report.
    pub notes: Vec<String>,
}

/// A hips joint further than this share of the legs' length from the thighs' midpoint is not
/// in the pelvis (a ground root: Quaternius's is at the feet, a whole leg away), and the
/// pelvis is placed at the thighs' midpoint. A chibi's hips joint sits a third of its short
/// legs above its thighs, and is still its pelvis.
pub const PELVIS_SHARE: f32 = 0.5;

/// The pelvis of a standing pose (world positions; `hips_rotation` the hips joint's global
/// rotation): its offset in the hips joint's space, and the height of the pelvis above the
/// lowest foot joint.
fn pelvis(positions: &[Vec3], map: &BoneMap, hips_rotation: Quat) -> (Vec3, f32) {
    use ProfileBone::*;
    let low = lowest_foot(positions, map);
    let Some(h) = map.get(Hips).filter(|h| *h < positions.len()) else {
        return (Vec3::ZERO, 1e-3);
    };
    let hips = positions[h];
    let thighs = [LeftThigh, RightThigh].map(|b| map.get(b).and_then(|j| positions.get(j)));
    if let [Some(l), Some(r)] = thighs {
        let mid = 0.5 * (*l + *r);
        let leg = mid.y - low;
        if leg > 0.0 && hips.distance(mid) > PELVIS_SHARE * leg {
            return (hips_rotation.inverse() * (mid - hips), leg.max(1e-3));
        }
    }
    (Vec3::ZERO, (hips.y - low).max(1e-3))
}

/// The legs' length of a standing pose (see [`Reference::leg_length`]); `hip_height` where no
/// leg is mapped.
fn leg_length(positions: &[Vec3], map: &BoneMap, hip_height: f32) -> f32 {
    use ProfileBone::*;
    let low = lowest_foot(positions, map);
    let legs: Vec<f32> = [
        [LeftThigh, LeftShin, LeftFoot],
        [RightThigh, RightShin, RightFoot],
    ]
    .iter()
    .filter_map(|bones| {
        let [t, s, f] = bones.map(|b| map.get(b).and_then(|j| positions.get(j).copied()));
        let (t, s, f) = (t?, s?, f?);
        Some(t.distance(s) + s.distance(f) + (f.y - low).max(0.0))
    })
    .collect();
    if legs.is_empty() {
        hip_height
    } else {
        (legs.iter().sum::<f32>() / legs.len() as f32).max(1e-3)
    }
}

/// See [`Reference::hip_joints_height`]; `hip_height` without hips.
fn hip_joints_height(positions: &[Vec3], map: &BoneMap, hip_height: f32) -> f32 {
    super::floor::hip_joints(map, positions).map_or(hip_height, |h| {
        (h.y - lowest_foot(positions, map)).max(1e-3)
    })
}

/// The canonical direction of a bone in the T-pose (world, unit).
pub fn canonical_direction(b: ProfileBone) -> Vec3 {
    use ProfileBone::*;
    match b {
        Hips | Spine | Chest | UpperChest | Neck | Head => Vec3::Y,
        LeftShoulder | LeftUpperArm | LeftForearm | LeftHand => Vec3::X,
        RightShoulder | RightUpperArm | RightForearm | RightHand => -Vec3::X,
        LeftThigh | LeftShin | RightThigh | RightShin => -Vec3::Y,
        // Ankle to the ball of the foot: forward and about 37° down (a built reference takes
        // the pitch of the performer's planted foot instead).
        LeftFoot | RightFoot => Vec3::new(0.0, -0.6, 0.8),
        LeftToe | RightToe => Vec3::Z,
    }
}

/// The axis a half turn onto the canonical direction goes about when a bone points the
/// opposite way: in the sagittal plane for vertical bones, the frontal plane for arms.
fn half_turn_axis(b: ProfileBone) -> Vec3 {
    if canonical_direction(b).y.abs() > 0.5 {
        Vec3::X
    } else if canonical_direction(b).x.abs() > 0.5 {
        Vec3::Z
    } else {
        Vec3::X
    }
}

/// Bones a standing rest keeps as they are in the world: their rest directions are anatomical
/// and differ between rigs only by where the joints sit.
fn kept_when_standing(b: ProfileBone) -> bool {
    use ProfileBone::*;
    matches!(
        b,
        Head | LeftShoulder | RightShoulder | LeftFoot | RightFoot | LeftToe | RightToe
    )
}

/// Global rotations from local ones (scale left out).
fn globals(skeleton: &Skeleton, local: &[Quat]) -> Vec<Quat> {
    let mut out = vec![Quat::IDENTITY; skeleton.len()];
    for j in 0..skeleton.len() {
        out[j] = match skeleton.parents[j] {
            Some(p) => (out[p] * local[j]).normalize(),
            None => local[j],
        };
    }
    out
}

/// World positions of a pose given by local rotations (rest translations and scales).
fn positions(skeleton: &Skeleton, local: &[Quat]) -> Vec<Vec3> {
    let translations: Vec<Vec3> = skeleton.rest_local.iter().map(|t| t.translation).collect();
    let mut g = vec![Affine3A::IDENTITY; skeleton.len()];
    super::fk::global_pose_into(skeleton, local, &translations, &mut g);
    g.iter().map(|m| Vec3::from(m.translation)).collect()
}

/// True when a rest pose (world positions) stands: torso up, legs down, arms out or down to
/// their own side, toes forward.
fn is_standing(positions: &[Vec3], skeleton: &Skeleton, map: &BoneMap, frame: &BodyFrame) -> bool {
    use ProfileBone::*;
    if frame.up.dot(Vec3::Y) < 0.85 {
        return false;
    }
    let dir = |b: ProfileBone| {
        BoneAxis::of(skeleton, map, b).and_then(|a| a.vector(positions).try_normalize())
    };
    for b in [LeftThigh, LeftShin, RightThigh, RightShin] {
        if dir(b).is_some_and(|d| d.dot(-Vec3::Y) < 0.8) {
            return false;
        }
    }
    for (b, side) in [(LeftUpperArm, frame.left), (RightUpperArm, -frame.left)] {
        if dir(b).is_some_and(|d| d.dot(side) < 0.15 || d.y > 0.5) {
            return false;
        }
    }
    frame.toes_agree.is_none_or(|c| c > 0.5)
}

/// The direction along joint `j`'s bone in its own space at rest: its profile bone's axis, or
/// for a joint the map does not name, the way to its children.
fn joint_axis(
    skeleton: &Skeleton,
    map: &BoneMap,
    bone: Option<ProfileBone>,
    j: usize,
) -> Option<Vec3> {
    match bone {
        Some(b) => BoneAxis::of(skeleton, map, b)?.local_direction(skeleton),
        None => {
            let kids: Vec<usize> = skeleton.children(j).collect();
            let axis = BoneAxis {
                start: j,
                ends: kids,
            };
            if axis.ends.is_empty() {
                return None;
            }
            let rest: Vec<Vec3> = (0..skeleton.len())
                .map(|k| skeleton.rest_position(k))
                .collect();
            (axis.vector(&rest).length() >= super::bone_axis::MIN_LENGTH)
                .then(|| axis.local_direction(skeleton))
                .flatten()
        }
    }
}

/// The top of the torso: the neck, else the head.
fn torso_top(map: &BoneMap) -> Option<usize> {
    map.get(ProfileBone::Neck).or(map.get(ProfileBone::Head))
}

/// Where joint `to` lies in joint `from`'s own space when the joints between them (and `to`)
/// take the local rotations `local` (rest translations and scales); `None` unless `to` is
/// below `from`.
fn offset_in(skeleton: &Skeleton, local: &[Quat], from: usize, to: usize) -> Option<Vec3> {
    let mut path = vec![to];
    while *path.last()? != from {
        path.push(skeleton.parents[*path.last()?]?);
    }
    path.pop();
    let m = path.iter().rev().fold(Affine3A::IDENTITY, |m, j| {
        let t = &skeleton.rest_local[*j];
        m * Affine3A::from_scale_rotation_translation(t.scale, local[*j], t.translation)
    });
    Some(Vec3::from(m.translation))
}

/// A zero pose whose rotation is further than this from the mean pose the performer takes
/// (radians) carries a joint orient baked into the channels (MotionBuilder turns a spine joint
/// 90° about its axis, a thigh 180°); nearer, it is the rig's own neutral. Motion means seen
/// stay under 50°, joint orients over 85°.
const JOINT_ORIENT: f32 = 70.0 * std::f32::consts::PI / 180.0;

/// A zero pose that points a limb further than this off its T-pose direction (radians; a
/// foot that carries on down the shin is 70° off, a clavicle along the spine 90°) is a
/// flipped joint orient (a MotionBuilder thigh points up), not a pose to turn from.
const FLIPPED: f32 = 100.0 * std::f32::consts::PI / 180.0;

/// What the clip says of one joint: its rotation relative to its parent, every frame.
struct JointTrack<'a> {
    clip: &'a Clip,
    joint: usize,
    /// The frames the means are taken over (the upright ones, see [`Stance::upright`]).
    frames: &'a [usize],
}

impl JointTrack<'_> {
    fn rotations(&self) -> impl Iterator<Item = Quat> + '_ {
        self.frames
            .iter()
            .map(move |f| self.clip.rotations_at(*f)[self.joint])
    }

    /// The mean local rotation (quaternions sign-aligned to the first, summed, normalised).
    fn mean_rotation(&self) -> Quat {
        let mut first: Option<Quat> = None;
        let mut sum = glam::Vec4::ZERO;
        for q in self.rotations() {
            let f = *first.get_or_insert(q);
            let v = glam::Vec4::from(q);
            sum += if v.dot(glam::Vec4::from(f)) < 0.0 {
                -v
            } else {
                v
            };
        }
        match sum.try_normalize() {
            Some(v) => Quat::from_vec4(v),
            None => Quat::IDENTITY,
        }
    }

    /// The circular mean twist about `axis` (joint space) of the frames relative to `local`
    /// (radians), over the frames that do not swing the bone more than 120° away.
    fn mean_twist(&self, local: Quat, axis: Vec3) -> Option<f32> {
        let inv = local.inverse();
        circular_mean(self.rotations().filter_map(|q| {
            let d = inv * q;
            (swing_angle(d, axis) < 120f32.to_radians()).then(|| (twist_angle(d, axis), 1.0))
        }))
        .map(|(m, _)| m)
    }
}

/// The anterior side of a limb in its own joint space, from where its hinge child bends:
/// the knee bends the shin back (so front is away from it), the elbow brings the forearm
/// to the front. Frames bent by more than 5° count; `None` when fewer than 5 (or a fiftieth
/// of the clip) are, or they bend every which way.
fn hinge_front(
    skeleton: &Skeleton,
    map: &BoneMap,
    clip: &Clip,
    b: ProfileBone,
    axis: Vec3,
) -> Option<Vec3> {
    use ProfileBone::*;
    let (child, front_is_bend) = match b {
        LeftThigh => (LeftShin, false),
        RightThigh => (RightShin, false),
        LeftUpperArm => (LeftForearm, true),
        RightUpperArm => (RightForearm, true),
        _ => return None,
    };
    let j = map.get(b)?;
    let c = map.get(child)?;
    let child_axis = BoneAxis::of(skeleton, map, child)?.local_direction(skeleton)?;
    // The joints from just below `j` down to `c`.
    let mut chain = vec![c];
    while let Some(p) = skeleton.parents[*chain.last()?] {
        if p == j {
            break;
        }
        chain.push(p);
    }
    if skeleton.parents[*chain.last()?] != Some(j) {
        return None;
    }
    chain.reverse();
    let mut side = Vec3::ZERO;
    let mut bent = 0usize;
    for f in 0..clip.frame_count() {
        let r = clip.rotations_at(f);
        let rel = chain.iter().fold(Quat::IDENTITY, |acc, k| acc * r[*k]);
        let u = rel * child_axis;
        let along = u.dot(axis);
        if along < 5f32.to_radians().cos() {
            if let Some(s) = (u - axis * along).try_normalize() {
                side += s;
                bent += 1;
            }
        }
    }
    let frames = clip.frame_count();
    if bent < 5.max(frames / 50) || side.length() < 0.6 * bent as f32 {
        return None;
    }
    let s = side.normalize();
    Some(if front_is_bend { s } else { -s })
}

impl Reference {
    /// The reference `choice` asks for. `clip` is the skeleton's motion, when it has one: a
    /// rest pose that is not a standing body takes its twists from it.
    pub fn build(
        skeleton: &Skeleton,
        map: &BoneMap,
        clip: Option<&Clip>,
        choice: RestChoice,
    ) -> Result<Reference, ReferenceError> {
        if let Some(c) = clip {
            if c.joint_count != skeleton.len() {
                return Err(ReferenceError::ClipMismatch {
                    clip: c.joint_count,
                    skeleton: skeleton.len(),
                });
            }
        }
        let rest_local: Vec<Quat> = skeleton.rest_local.iter().map(|t| t.rotation).collect();
        let rest_positions = positions(skeleton, &rest_local);
        let rest_frame = BodyFrame::of_positions(&rest_positions, map);
        let rest_facing = rest_frame.as_ref().ok().and_then(|f| f.heading());
        match choice {
            RestChoice::AsIs => {
                let translations = skeleton.rest_local.iter().map(|t| t.translation).collect();
                Reference::as_pose(
                    skeleton,
                    map,
                    rest_local,
                    translations,
                    ReferenceKind::AsIs,
                    rest_facing,
                )
            }
            RestChoice::Frame(n) => {
                let clip = clip.filter(|c| n < c.frame_count()).ok_or(
                    ReferenceError::FrameOutOfRange {
                        frame: n,
                        frames: clip.map_or(0, |c| c.frame_count()),
                    },
                )?;
                Reference::as_pose(
                    skeleton,
                    map,
                    clip.rotations_at(n).to_vec(),
                    clip.translations_at(n).to_vec(),
                    ReferenceKind::Frame(n),
                    rest_facing,
                )
            }
            RestChoice::Auto => {
                let frame = rest_frame?;
                let standing = is_standing(&rest_positions, skeleton, map, &frame);
                let rest_facing = rest_facing.filter(|_| standing);
                Reference::canonical(skeleton, map, clip, standing, rest_facing)
            }
        }
    }

    /// A pose taken as it is (the rest, or a frame the user chose).
    fn as_pose(
        skeleton: &Skeleton,
        map: &BoneMap,
        local: Vec<Quat>,
        translations: Vec<Vec3>,
        kind: ReferenceKind,
        rest_facing: Option<Vec3>,
    ) -> Result<Reference, ReferenceError> {
        let mut g = vec![Affine3A::IDENTITY; skeleton.len()];
        super::fk::global_pose_into(skeleton, &local, &translations, &mut g);
        let p: Vec<Vec3> = g.iter().map(|m| Vec3::from(m.translation)).collect();
        let frame = BodyFrame::of_positions(&p, map)?;
        let hips = map
            .get(ProfileBone::Hips)
            .map(|h| p[h])
            .unwrap_or(Vec3::ZERO);
        let global_rotations = globals(skeleton, &local);
        let hips_rotation = map
            .get(ProfileBone::Hips)
            .map_or(Quat::IDENTITY, |h| global_rotations[h]);
        let (pelvis_local, hip_height) = pelvis(&p, map, hips_rotation);
        Ok(Reference {
            kind,
            global_rotations,
            local_rotations: local,
            hip_height,
            leg_length: leg_length(&p, map, hip_height),
            hip_joints_height: hip_joints_height(&p, map, hip_height),
            pelvis_local,
            floor: Floor {
                height: lowest_foot(&p, map),
                source: FloorSource::Rest,
            },
            hips_origin: hips,
            positions: p,
            rest_facing,
            facing: frame.heading().unwrap_or(Vec3::Z),
            balls: Vec::new(),
            notes: Vec::new(),
        })
    }

    /// The canonical T-pose (see the module documentation).
    fn canonical(
        skeleton: &Skeleton,
        map: &BoneMap,
        clip: Option<&Clip>,
        standing: bool,
        rest_facing: Option<Vec3>,
    ) -> Result<Reference, ReferenceError> {
        use ProfileBone::*;
        let n = skeleton.len();
        let clip = clip.filter(|c| c.frame_count() > 0);
        let read_clip = if standing { None } else { clip };
        let mut notes = Vec::new();
        if !standing {
            notes.push(match read_clip {
                Some(_) => "the rest pose is not a standing body: reference built as a T-pose, twists read from the clip's joint axes".to_string(),
                None => "the rest pose is not a standing body and there is no clip to read its joint axes from: reference built as a T-pose with the rest pose's twists".to_string(),
            });
        }
        let rest_positions: Vec<Vec3> = (0..n).map(|j| skeleton.rest_position(j)).collect();
        let bone_of: Vec<Option<ProfileBone>> = (0..n).map(|j| map.bone_of_joint(j)).collect();
        // A vector between two joints at rest, in joint `j`'s own space.
        let local_vector = |j: usize, a: usize, b: usize| -> Vec3 {
            let m = skeleton.global_rest[j].matrix3.inverse();
            Vec3::from(m.mul_vec3a((rest_positions[a] - rest_positions[b]).into()))
        };
        let stance = read_clip.map(|c| Stance::of(skeleton, map, c));
        let rest_global = globals(
            skeleton,
            &skeleton
                .rest_local
                .iter()
                .map(|t| t.rotation)
                .collect::<Vec<_>>(),
        );
        let heading_fix = match rest_facing {
            Some(f) if standing => Quat::from_rotation_arc(f, Vec3::Z),
            _ => Quat::IDENTITY,
        };
        // Every joint's own posture, where the T-pose does not set it: the rest's local
        // rotation (the file's zero is the rig's neutral), unless a built reference's clip
        // shows a joint orient baked into the channels (the mean over the upright frames is
        // far from the zero). Then the shape of a joint along a bone keeps the zero's
        // direction and takes the mean's twist about it (MotionBuilder turns a spine joint 90°
        // about its own axis); `posture` is the mean itself, where a limb turned to the
        // T-pose starts when its zero points it the wrong way.
        let (shape, posture): (Vec<Quat>, Vec<Quat>) = (0..n)
            .map(|j| {
                let zero = skeleton.rest_local[j].rotation;
                let (Some(clip), Some(st)) = (read_clip, stance.as_ref()) else {
                    return (zero, zero);
                };
                let track = JointTrack {
                    clip,
                    joint: j,
                    frames: &st.upright,
                };
                let mean = track.mean_rotation();
                if mean.angle_between(zero) <= JOINT_ORIENT {
                    return (zero, zero);
                }
                let shape = match joint_axis(skeleton, map, bone_of[j], j) {
                    Some(axis) => match track.mean_twist(zero, axis) {
                        Some(psi) => zero * Quat::from_axis_angle(axis, psi),
                        None => mean,
                    },
                    None => mean,
                };
                (shape, mean)
            })
            .unzip();
        let mut global = vec![Quat::IDENTITY; n];
        let mut local = vec![Quat::IDENTITY; n];
        let mut hinge_missed = Vec::new();
        for j in 0..n {
            let parent = skeleton.parents[j]
                .map(|p| global[p])
                .unwrap_or(Quat::IDENTITY);
            let rest = skeleton.rest_local[j].rotation;
            let track = read_clip.zip(stance.as_ref()).map(|(clip, st)| JointTrack {
                clip,
                joint: j,
                frames: &st.upright,
            });
            let Some(b) = bone_of[j] else {
                global[j] = (parent * shape[j]).normalize();
                local[j] = shape[j];
                continue;
            };
            let axis = BoneAxis::of(skeleton, map, b).and_then(|a| a.local_direction(skeleton));
            let kept = heading_fix * rest_global[j];
            let g = match b {
                // The hips: up along the whole torso (hips to neck, through the torso's own
                // shape), left from the thighs.
                Hips => {
                    let top = torso_top(map).ok_or(BodyFrameError::NoTorso)?;
                    let top_name = map.bone_of_joint(top).map_or("neck", |b| b.name());
                    let up = offset_in(skeleton, &shape, j, top)
                        .ok_or(BodyFrameError::TorsoNotBelowHips(top_name))?
                        .try_normalize()
                        .ok_or(BodyFrameError::FlatTorso(top_name))?;
                    let (pair, lateral) = [(LeftThigh, RightThigh), (LeftUpperArm, RightUpperArm)]
                        .iter()
                        .find_map(|(l, r)| Some((*l, local_vector(j, map.get(*l)?, map.get(*r)?))))
                        .ok_or(BodyFrameError::NoSides)?;
                    frame_rotation(up, lateral, Vec3::Y, Vec3::X).ok_or_else(|| {
                        BodyFrameError::SidesAlongTorso(
                            pair.name().trim_start_matches("left_").to_string(),
                        )
                    })?
                }
                // The spine keeps its shape (its curve is the rig's, and the hips have stood
                // it up), the neck, head and shoulders their posture: a standing rest's (the
                // neck and head level in the world, as the rest has them: rigs put the neck
                // joint at different places on the neck, so the line to the head leans 20°
                // forward on one body and stands upright on another), or for a built
                // reference the performer's mean over the frames it stands upright in.
                Spine | Chest | UpperChest => parent * shape[j],
                // Toes keep their posture on the foot (a rig's toe joint sits where it sits).
                LeftToe | RightToe if !standing => parent * shape[j],
                Neck | Head if !standing => parent * shape[j],
                Neck => kept,
                // Kept in the world as the rest has it (turned to face +Z), not under a parent
                // that was turned: a head stays level, a foot flat.
                _ if standing && kept_when_standing(b) => kept,
                _ => match axis {
                    None => parent * shape[j],
                    Some(axis) => {
                        // A foot points forward, as far down as the performer's foot points
                        // while planted (rigs put the ankle at different heights above the
                        // ball of the foot).
                        let planted = match b {
                            LeftFoot => stance.as_ref().and_then(|s| s.foot_pitch[0]),
                            RightFoot => stance.as_ref().and_then(|s| s.foot_pitch[1]),
                            _ => None,
                        };
                        let want = match planted {
                            Some(pitch) => Vec3::new(0.0, -pitch.sin(), pitch.cos()),
                            None => canonical_direction(b),
                        };
                        let front = read_clip.and_then(|c| hinge_front(skeleton, map, c, b, axis));
                        if read_clip.is_some()
                            && front.is_none()
                            && matches!(b, LeftThigh | RightThigh | LeftUpperArm | RightUpperArm)
                        {
                            hinge_missed.push(b.name());
                        }
                        match front.and_then(|f| frame_rotation(axis, f, want, Vec3::Z)) {
                            Some(g) => g,
                            None => {
                                // Start from the zero pose, unless it points the bone more
                                // than 100° off the T-pose (a flipped joint orient: start
                                // from the performer's mean, whose twist a half turn would
                                // otherwise leave to chance) or the clip turns it about its
                                // own axis by a joint orient (then take that twist).
                                let c0 = parent * rest;
                                // A clavicle whose clip shows a joint orient starts from the
                                // mean too: it lies along the spine at zero, 90° off.
                                let orient_clavicle =
                                    matches!(b, LeftShoulder | RightShoulder) && posture[j] != rest;
                                let start = if orient_clavicle
                                    || (c0 * axis).angle_between(want) > FLIPPED
                                {
                                    posture[j]
                                } else {
                                    match track.as_ref().and_then(|t| t.mean_twist(rest, axis)) {
                                        Some(psi) if psi.abs() > JOINT_ORIENT => {
                                            rest * Quat::from_axis_angle(axis, psi)
                                        }
                                        _ => rest,
                                    }
                                };
                                let c0 = parent * start;
                                arc((c0 * axis).normalize(), want, half_turn_axis(b)) * c0
                            }
                        }
                    }
                },
            };
            global[j] = g.normalize();
            local[j] = (parent.inverse() * global[j]).normalize();
        }
        if !hinge_missed.is_empty() {
            notes.push(format!(
                "{} bend too little in the clip to read their hinge axes: their twist is the clip's mean (if the copy looks wrung, name a frame where the performer stands in a T-pose: --rest-frame N, or Motion ▸ Rest reference in the editor)",
                hinge_missed.join(", ")
            ));
        }
        let p = positions(skeleton, &local);
        let hips_rotation = map.get(Hips).map_or(Quat::IDENTITY, |h| global[h]);
        let (pelvis_local, hip_height) = pelvis(&p, map, hips_rotation);
        let hips = map.get(Hips).map(|h| p[h]).unwrap_or(Vec3::ZERO);
        let pelvis_height = hips.y + (hips_rotation * pelvis_local).y;
        let legs = leg_length(&p, map, hip_height);
        let standing_hip_joints = hip_joints_height(&p, map, hip_height);
        // Where the hips stand when the body stands: a standing rest's own hips; for a built
        // reference, the clip's floor (its feet at their lowest, over the take) plus the hip
        // height, about the world origin.
        // The floor the hips stand over, the feet's level (`rig::floor::Feet`) measured
        // against this reference's feet: a built reference's clip's floor; a standing rest's
        // own feet, unless the clip never stands there (then the hips stand as high over the
        // clip's floor as the rest's over its feet).
        let feet = Feet::of(map, &p);
        let (hips_origin, floor) = match (&stance, read_clip, map.get(Hips)) {
            (Some(stance), Some(c), Some(_)) => {
                let height = feet
                    .as_ref()
                    .and_then(|f| clip_floor(&f.level_per_frame(skeleton, c)))
                    .unwrap_or(stance.floor);
                (
                    Vec3::new(0.0, height + hip_height - (pelvis_height - hips.y), 0.0),
                    Floor {
                        height,
                        source: FloorSource::Clip,
                    },
                )
            }
            (_, _, Some(h)) => {
                let rest_floor = match &feet {
                    Some(f) => f.level(&rest_positions),
                    None => lowest_foot(&rest_positions, map),
                };
                let floor = Floor::decide(skeleton, feet.as_ref(), clip, rest_floor, hip_height);
                if floor.source == FloorSource::Clip {
                    notes.push(format!(
                        "the rest pose's feet are {:.2} m {} the floor the clip stands on: the hips are placed over the clip's floor (its feet at their lowest)",
                        (floor.height - rest_floor).abs(),
                        if floor.height > rest_floor { "below" } else { "above" }
                    ));
                }
                (
                    skeleton.rest_position(h) + Vec3::Y * (floor.height - rest_floor),
                    floor,
                )
            }
            _ => (
                Vec3::ZERO,
                Floor {
                    height: lowest_foot(&p, map),
                    source: FloorSource::Rest,
                },
            ),
        };
        Ok(Reference {
            kind: if standing {
                ReferenceKind::StandingRest
            } else {
                ReferenceKind::Built
            },
            local_rotations: local,
            global_rotations: global,
            positions: p,
            rest_facing,
            facing: Vec3::Z,
            hips_origin,
            hip_height,
            leg_length: legs,
            hip_joints_height: standing_hip_joints,
            pelvis_local,
            floor,
            balls: Vec::new(),
            notes,
        })
    }

    /// Where this reference's feet stand (`rig::floor::Feet`), its balls with them; `None`
    /// when no foot is mapped.
    pub fn feet(&self, map: &BoneMap) -> Option<Feet> {
        Feet::of_reference(map, &self.positions, &self.global_rotations, &self.balls)
    }

    /// The pelvis's world position in a pose where the hips joint is at `hips_position` with
    /// global rotation `hips_rotation` (see [`Reference::pelvis_local`]).
    pub fn pelvis_at(&self, hips_position: Vec3, hips_rotation: Quat) -> Vec3 {
        hips_position + self.pelvis_local_at(hips_rotation)
    }

    /// The pelvis's offset from the hips joint in the world, where the hips joint has global
    /// rotation `hips_rotation`.
    pub fn pelvis_local_at(&self, hips_rotation: Quat) -> Vec3 {
        hips_rotation * self.pelvis_local
    }

    /// World position of joint `j` in the reference.
    pub fn position(&self, j: usize) -> Vec3 {
        self.positions[j]
    }

    /// The unit world direction of profile bone `b` in the reference.
    pub fn bone_direction(
        &self,
        skeleton: &Skeleton,
        map: &BoneMap,
        b: ProfileBone,
    ) -> Option<Vec3> {
        BoneAxis::of(skeleton, map, b)?
            .vector(&self.positions)
            .try_normalize()
    }

    /// One line for reports: what the reference is.
    pub fn describe(&self) -> String {
        match self.kind {
            ReferenceKind::StandingRest => {
                "the rest pose (a standing body), limbs in T-pose".into()
            }
            ReferenceKind::Built => {
                "a T-pose built from the skeleton, twists from the clip's joint axes".into()
            }
            ReferenceKind::AsIs => "the rest pose as the file has it".into(),
            ReferenceKind::Frame(n) => format!("frame {n} of the clip"),
        }
    }
}

/// What a whole take says of how its performer stands.
struct Stance {
    /// The floor: the 5th percentile over frames of the lowest foot joint (metres).
    floor: f32,
    /// Per foot (left, right), the pitch of the foot bone below the horizontal (radians) when
    /// it stands flattest: the 20th percentile over the frames it is planted (its toe within
    /// 3 cm of the floor), so a take spent partly on the balls of the feet still finds flat.
    foot_pitch: [Option<f32>; 2],
    /// The frames the performer stands upright in (hips to neck within 15° of vertical), or
    /// every frame when fewer than a tenth of them are.
    upright: Vec<usize>,
}

impl Stance {
    fn of(skeleton: &Skeleton, map: &BoneMap, clip: &Clip) -> Stance {
        use ProfileBone::*;
        let feet = [(LeftFoot, LeftToe), (RightFoot, RightToe)]
            .map(|(f, t)| Some((BoneAxis::of(skeleton, map, f)?, map.get(t)?)));
        let mut g = vec![Affine3A::IDENTITY; skeleton.len()];
        let mut p = vec![Vec3::ZERO; skeleton.len()];
        let mut lows = Vec::with_capacity(clip.frame_count());
        let torso = BoneAxis::torso(skeleton, map);
        let mut upright = Vec::new();
        // Per frame and foot: the toe's height and the foot's pitch.
        let mut foot: [Vec<(f32, f32)>; 2] = [Vec::new(), Vec::new()];
        for f in 0..clip.frame_count() {
            super::fk::global_pose_into(
                skeleton,
                clip.rotations_at(f),
                clip.translations_at(f),
                &mut g,
            );
            for (q, m) in p.iter_mut().zip(&g) {
                *q = Vec3::from(m.translation);
            }
            lows.push(lowest_foot(&p, map));
            let up = torso
                .as_ref()
                .and_then(|t| t.vector(&p).try_normalize())
                .is_some_and(|d| d.y > 15f32.to_radians().cos());
            if up {
                upright.push(f);
            }
            for (k, ft) in feet.iter().enumerate() {
                if let Some((axis, toe)) = ft {
                    let d = axis.vector(&p).normalize_or_zero();
                    let flat = Vec3::new(d.x, 0.0, d.z).length();
                    foot[k].push((p[*toe].y, (-d.y).atan2(flat)));
                }
            }
        }
        let floor = clip_floor(&lows).unwrap_or(0.0);
        let foot_pitch = foot.map(|samples| {
            let mut planted: Vec<f32> = samples
                .iter()
                .filter(|(y, _)| *y < floor + 0.03)
                .map(|(_, pitch)| *pitch)
                .collect();
            planted.sort_by(f32::total_cmp);
            planted.get(planted.len() / 5).copied()
        });
        if upright.len() * 10 < clip.frame_count() {
            upright = (0..clip.frame_count()).collect();
        }
        Stance {
            floor,
            foot_pitch,
            upright,
        }
    }
}
