//! Copy fidelity: how faithfully a result moves like its performer, bone by bone. It sits
//! beside the paper's measures (METHOD.md §6) and checks what they take for granted: that the
//! skeletal copy is right.
//!
//! - **Direction**: per frame, the angle between the performer's world bone direction (its own
//!   forward kinematics) and the result's, for the torso (hips to neck), the head, upper arms,
//!   forearms, hands, thighs, shins and feet where both skeletons have them. Feet and the head
//!   are compared as turned from their reference poses (their world turn applied to one
//!   canonical direction): rigs put the ankle at different heights above the ball of the
//!   foot, so a flat foot is 18° below the horizontal on one body and 40° on another, and the
//!   neck joint at different places on the neck (its line to the head leans 20° forward on
//!   one, stands upright on another, the head level on both); the copy keeps each foot flat
//!   and each head level, and the head's turn is what shows of the neck.
//! - **Heading** is aligned once, about the vertical, at the first frame measured (frame 0
//!   unless the performer collapses there; the turn of the result's hips
//!   onto the performer's: the line between the thighs) and never per frame, so a body that
//!   drifts round or tips over shows. [`Fidelity::heading_deg`] is that turn: about 0
//!   when the copy keeps the performer's heading.
//! - **Tilt**: per frame, the whole-body rotation that best maps the result's bone directions
//!   onto the performer's (Horn's quaternion method); [`Fidelity::tilt_deg`] is its largest
//!   angle. Errors that are one rotation of the whole body show here, not as many limb errors.
//! - **Twist**: per limb bone, the angle about the bone's own axis of its rotation relative to
//!   its parent, measured from each side's reference pose (a swing-twist split), performer
//!   against result. Directions cannot see a wrung limb; this can. Over 90° is a wrung limb.
//!
//! - **Placement** (`placement`): the ground under the feet, the hips' height and path, and
//!   each skeleton's up, each side against its own floor. Directions cannot see a copy that
//!   floats, sinks, drifts or lies down; these can.
//!
//! Angles are degrees; `mean`, `p95` and `max` are over frames (per bone) or over every bone
//! and frame (overall direction).

use super::placement::{placement, Placement, Track};
use crate::rig::bone_axis::BoneAxis;
use crate::rig::floor::{hip_joints, SOLE_UPRIGHT_DEG};
use crate::rig::reference::canonical_direction;
use crate::rig::rotation::{twist_angle, wrap_angle};
use crate::rig::upright::{clip_up, rest_up, straight_rest_up};
use crate::rig::{fk, BoneMap, Clip, ProfileBone, Reference, Skeleton};
use glam::{Affine3A, Quat, Vec3};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// A twist error beyond this (degrees) is a wrung limb.
pub const WRUNG_DEG: f32 = 90.0;

/// A performer whose bones are shorter than this share of their rest length, all together,
/// has collapsed at that frame.
const COLLAPSED: f32 = 0.5;

/// A whole-body rotation from the performer beyond this (degrees, in any frame) tips the
/// result over: it leans or lies where the performer stands.
pub const TILT_BOUND_DEG: f32 = 5.0;

/// A motion on a skeleton, with the reference its rotations are measured from.
#[derive(Clone, Copy)]
pub struct Performance<'a> {
    pub skeleton: &'a Skeleton,
    pub map: &'a BoneMap,
    pub clip: &'a Clip,
    pub reference: &'a Reference,
}

/// Mean, 95th percentile and largest value of a set of angles (degrees).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AngleStats {
    pub mean_deg: f32,
    pub p95_deg: f32,
    pub max_deg: f32,
}

impl Fidelity {
    /// Where the result stands apart from the performer, in words: tipped over
    /// ([`TILT_BOUND_DEG`]), then the placement's flags (floats, sinks, hips too high or low,
    /// drifts, lies down).
    pub fn stance_flags(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.tilt_deg > TILT_BOUND_DEG {
            out.push(format!(
                "tips over: the whole body turns up to {:.0}° from the performer's",
                self.tilt_deg
            ));
        }
        out.extend(self.placement.flags());
        out
    }
}

impl AngleStats {
    /// The stats of `values` (sorted in place); zeros when empty.
    pub fn of(values: &mut [f32]) -> AngleStats {
        if values.is_empty() {
            return AngleStats::default();
        }
        values.sort_by(f32::total_cmp);
        let n = values.len();
        let mean = values.iter().map(|v| *v as f64).sum::<f64>() / n as f64;
        AngleStats {
            mean_deg: mean as f32,
            p95_deg: values[((n as f32 * 0.95).ceil() as usize).clamp(1, n) - 1],
            max_deg: values[n - 1],
        }
    }
}

/// One bone's fidelity.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoneFidelity {
    pub direction: AngleStats,
    /// Limb bones only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub twist: Option<AngleStats>,
}

/// How faithfully a result follows its performer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fidelity {
    /// Direction error over every measured bone and frame.
    pub mean_deg: f32,
    pub p95_deg: f32,
    pub max_deg: f32,
    /// The largest whole-body rotation left between result and performer in any frame.
    pub tilt_deg: f32,
    /// The turn about the vertical that aligned the two at the first frame measured.
    pub heading_deg: f32,
    /// By bone: `torso`, `head` and the profile names of the limbs.
    pub per_bone: BTreeMap<String, BoneFidelity>,
    /// Limbs whose twist error passes [`WRUNG_DEG`] in some frame.
    pub wrung: Vec<String>,
    /// The bones with the largest mean direction error, worst first (at most three, each over
    /// 1°).
    pub worst: Vec<String>,
    /// Where the result stands against the performer: ground, hips, path, up.
    pub placement: Placement,
    /// Frames not measured because the performer collapses in them (its bones shorter than
    /// half their rest length in all: an animation that scales it from nothing).
    pub collapsed_frames: usize,
    /// The mean direction error of each frame (0 where the performer collapses).
    #[serde(skip)]
    pub per_frame_deg: Vec<f32>,
    /// How far the performer's feet stand over its floor in each frame (a share of its leg
    /// length; NaN where it has no feet, collapses, or a foot is not upright): the frames
    /// [`super::placement::sole`] holds a result's soles to the floor.
    #[serde(skip)]
    pub performer_feet_above: Vec<f32>,
}

/// The bones compared, with the name reports give them, and whether twist is compared.
const BONES: [(ProfileBone, &str, bool); 14] = [
    (ProfileBone::Hips, "torso", false),
    (ProfileBone::Head, "head", false),
    (ProfileBone::LeftUpperArm, "left_upper_arm", true),
    (ProfileBone::LeftForearm, "left_forearm", true),
    (ProfileBone::LeftHand, "left_hand", true),
    (ProfileBone::RightUpperArm, "right_upper_arm", true),
    (ProfileBone::RightForearm, "right_forearm", true),
    (ProfileBone::RightHand, "right_hand", true),
    (ProfileBone::LeftThigh, "left_thigh", true),
    (ProfileBone::LeftShin, "left_shin", true),
    (ProfileBone::LeftFoot, "left_foot", true),
    (ProfileBone::RightThigh, "right_thigh", true),
    (ProfileBone::RightShin, "right_shin", true),
    (ProfileBone::RightFoot, "right_foot", true),
];

/// The bones the heading is aligned by: the torso and the bones at the roots of the limbs,
/// which the copy aligns (a bent knee or elbow wrong below them must not turn the rest).
const HEADING_BONES: [&str; 5] = [
    "torso",
    "left_upper_arm",
    "right_upper_arm",
    "left_thigh",
    "right_thigh",
];

/// A bone both sides have: its axis on each, and for twist the joints of its nearest profile
/// ancestor mapped on both sides, with its reference direction on each.
struct Compared {
    name: &'static str,
    axis: [BoneAxis; 2],
    twist: Option<Twist>,
    /// Compare the turn from the reference applied to this direction (feet, head), not the
    /// world bone directions.
    turned: Option<Vec3>,
}

struct Twist {
    joint: [usize; 2],
    parent: [usize; 2],
    /// Reference bone direction (world, unit) on each side.
    axis: [Vec3; 2],
}

fn compared(sides: [&Performance; 2]) -> Vec<Compared> {
    let mut out = Vec::new();
    for (b, name, with_twist) in BONES {
        // The head is compared by its turn alone, so it needs only its joint.
        let axes = sides.map(|s| match b {
            ProfileBone::Hips => BoneAxis::torso(s.skeleton, s.map),
            ProfileBone::Head => s.map.get(b).map(|j| BoneAxis {
                start: j,
                ends: vec![j],
            }),
            _ => BoneAxis::of(s.skeleton, s.map, b),
        });
        let [Some(a0), Some(a1)] = axes else { continue };
        let twist = if with_twist {
            let mut up = b.parent();
            while let Some(p) = up {
                if sides.iter().all(|s| s.map.get(p).is_some()) {
                    break;
                }
                up = p.parent();
            }
            let dirs = sides.map(|s| s.reference.bone_direction(s.skeleton, s.map, b));
            match (up, dirs) {
                (Some(p), [Some(d0), Some(d1)]) => Some(Twist {
                    joint: [a0.start, a1.start],
                    parent: sides.map(|s| s.map.get(p).unwrap_or(0)),
                    axis: [d0, d1],
                }),
                _ => None,
            }
        } else {
            None
        };
        let turned = matches!(
            b,
            ProfileBone::LeftFoot | ProfileBone::RightFoot | ProfileBone::Head
        )
        .then(|| canonical_direction(b));
        out.push(Compared {
            name,
            axis: [a0, a1],
            twist,
            turned,
        });
    }
    out
}

/// A compared bone's unit direction in a pose; the torso runs from the pelvis (the hips
/// joint on most rigs; the thighs' midpoint where the hips joint is a ground root the legs
/// hang from: `Reference::pelvis_local`).
fn bone_vector(
    axis: &BoneAxis,
    name: &str,
    side: &Performance,
    global: &[Affine3A],
    rotation: &[Quat],
) -> Vec3 {
    let v = axis.vector_in(global);
    let v = if name == "torso" {
        v - side.reference.pelvis_local_at(rotation[axis.start])
    } else {
        v
    };
    v.normalize_or_zero()
}

/// Global rotations (scale left out) from local ones.
fn global_rotations_into(skeleton: &Skeleton, local: &[Quat], out: &mut [Quat]) {
    for j in 0..skeleton.len() {
        out[j] = match skeleton.parents[j] {
            Some(p) => out[p] * local[j],
            None => local[j],
        };
    }
}

/// The unit quaternion that best turns the directions `a` onto `b` (Horn 1987): the
/// eigenvector of the largest eigenvalue of his 4×4 matrix, by Jacobi sweeps.
pub fn best_rotation(a: &[Vec3], b: &[Vec3]) -> Quat {
    let mut s = [[0.0f64; 3]; 3];
    for (p, q) in a.iter().zip(b) {
        let (p, q) = (p.as_dvec3(), q.as_dvec3());
        for (i, pi) in [p.x, p.y, p.z].iter().enumerate() {
            for (k, qk) in [q.x, q.y, q.z].iter().enumerate() {
                s[i][k] += pi * qk;
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let mut n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..30 {
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).filter(move |k| *k != i).map(move |k| (i, k)))
            .map(|(i, k)| n[i][k] * n[i][k])
            .sum();
        if off < 1e-22 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if n[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (n[q][q] - n[p][p]) / (2.0 * n[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let sn = t * c;
                for k in 0..4 {
                    let (a, b) = (n[k][p], n[k][q]);
                    n[k][p] = c * a - sn * b;
                    n[k][q] = sn * a + c * b;
                }
                for k in 0..4 {
                    let (a, b) = (n[p][k], n[q][k]);
                    n[p][k] = c * a - sn * b;
                    n[q][k] = sn * a + c * b;
                }
                for row in v.iter_mut() {
                    let (a, b) = (row[p], row[q]);
                    row[p] = c * a - sn * b;
                    row[q] = sn * a + c * b;
                }
            }
        }
    }
    let best = (0..4)
        .max_by(|i, k| n[*i][*i].total_cmp(&n[*k][*k]))
        .unwrap_or(0);
    let q = Quat::from_xyzw(
        v[1][best] as f32,
        v[2][best] as f32,
        v[3][best] as f32,
        v[0][best] as f32,
    );
    if q.length() > 1e-6 {
        q.normalize()
    } else {
        Quat::IDENTITY
    }
}

/// What one frame gives: per compared bone the direction error and the twist error
/// (degrees, NaN where not compared), and the whole-body rotation (degrees).
struct FrameResult {
    direction: Vec<f32>,
    twist: Vec<f32>,
    tilt: f32,
    /// Per side: the level the feet stand on (`rig::floor::Feet`, with the balls of feet
    /// without toes; NaN without feet) and the foot joints' alone, the hip joints' position and
    /// the pelvis's (metres, world).
    feet_level: [[f32; 2]; 2],
    hip_joints: [Option<Vec3>; 2],
    pelvis: [Option<Vec3>; 2],
    /// The performer's mapped feet all stand upright (within `rig::floor::SOLE_UPRIGHT_DEG` of their
    /// reference's turn from the world's up): a foot that lies on its side or its back puts
    /// its skin elsewhere against its joints.
    performer_feet_upright: bool,
}

/// Per side, the buffers of one frame.
struct Scratch {
    global: [Vec<Affine3A>; 2],
    rotation: [Vec<Quat>; 2],
}

/// The fidelity of `result` to `performer`, over the frames both have where the performer
/// does not collapse; `None` when they share no compared bone or no such frame.
pub fn fidelity(performer: &Performance, result: &Performance) -> Option<Fidelity> {
    let sides = [performer, result];
    let bones = compared(sides);
    let frames = performer.clip.frame_count().min(result.clip.frame_count());
    if bones.is_empty() || frames == 0 {
        return None;
    }
    let scratch = || Scratch {
        global: sides.map(|s| vec![Affine3A::IDENTITY; s.skeleton.len()]),
        rotation: sides.map(|s| vec![Quat::IDENTITY; s.skeleton.len()]),
    };
    let pose = |s: &mut Scratch, f: usize| {
        for (k, side) in sides.iter().enumerate() {
            fk::global_pose_into(
                side.skeleton,
                side.clip.rotations_at(f),
                side.clip.translations_at(f),
                &mut s.global[k],
            );
            global_rotations_into(side.skeleton, side.clip.rotations_at(f), &mut s.rotation[k]);
        }
    };
    // Frames where the performer collapses (an animation that scales it from nothing, or
    // moves every joint onto one point) have no bone directions: they are not measured.
    let rest_length: f32 = {
        let rest: Vec<Vec3> = (0..performer.skeleton.len())
            .map(|j| performer.skeleton.rest_position(j))
            .collect();
        bones.iter().map(|b| b.axis[0].vector(&rest).length()).sum()
    };
    let collapsed: Vec<bool> = (0..frames)
        .into_par_iter()
        .map_init(
            || vec![Affine3A::IDENTITY; performer.skeleton.len()],
            |g, f| {
                fk::global_pose_into(
                    performer.skeleton,
                    performer.clip.rotations_at(f),
                    performer.clip.translations_at(f),
                    g,
                );
                let length: f32 = bones.iter().map(|b| b.axis[0].vector_in(g).length()).sum();
                length < COLLAPSED * rest_length
            },
        )
        .collect();
    let first = collapsed.iter().position(|c| !c)?;
    // Heading: the turn about +Y taking the result's hips (the line between the thighs, made
    // horizontal) onto the performer's at the first frame measured, where both stand upright
    // with that line level. A body lying down has that line pointing anywhere: then the turn
    // that best takes the result's torso, upper arms and thighs onto the performer's (each
    // bone's horizontal part; hands, feet and the head keep their rig's own angles, and the
    // bones below a knee or an elbow follow whatever is above them).
    let mut s0 = scratch();
    pose(&mut s0, first);
    let hips_line = [0, 1].map(|k| {
        let map = sides[k].map;
        let at = |b| {
            map.get(b)
                .map(|j: usize| Vec3::from(s0.global[k][j].translation))
        };
        let upright = BoneAxis::torso(sides[k].skeleton, map)
            .and_then(|t| t.vector_in(&s0.global[k]).try_normalize())
            .is_some_and(|u| u.y > 0.8);
        match (at(ProfileBone::LeftThigh), at(ProfileBone::RightThigh)) {
            (Some(l), Some(r)) if upright && (l - r).y.abs() < 0.5 * (l - r).length() => {
                let left = Vec3::new(l.x - r.x, 0.0, l.z - r.z);
                left.try_normalize().map(|l| l.cross(Vec3::Y))
            }
            _ => None,
        }
    });
    let heading = match hips_line {
        [Some(p), Some(r)] => Quat::from_rotation_arc(r, p),
        _ => {
            let (mut sin, mut cos) = (0.0f32, 0.0f32);
            for b in bones.iter().filter(|b| HEADING_BONES.contains(&b.name)) {
                let flat = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
                // As every frame measures them (the torso from the pelvis).
                let [p, r] = [0, 1].map(|k| {
                    flat(bone_vector(
                        &b.axis[k],
                        b.name,
                        sides[k],
                        &s0.global[k],
                        &s0.rotation[k],
                    ))
                });
                sin += r.cross(p).y;
                cos += r.dot(p);
            }
            Quat::from_rotation_y(sin.atan2(cos))
        }
    };
    let feet = sides.map(|s| s.reference.feet(s.map));
    let measured: Vec<usize> = (0..frames).filter(|f| !collapsed[*f]).collect();
    let results: Vec<FrameResult> = measured
        .par_iter()
        .map_init(scratch, |s, &f| {
            pose(s, f);
            let mut direction = Vec::with_capacity(bones.len());
            let mut twist = Vec::with_capacity(bones.len());
            let mut dp = Vec::with_capacity(bones.len());
            let mut dr = Vec::with_capacity(bones.len());
            for b in &bones {
                let (p, r) = match b.turned {
                    Some(u) => {
                        let turn = |k: usize| {
                            let j = b.axis[k].start;
                            s.rotation[k][j] * sides[k].reference.global_rotations[j].inverse() * u
                        };
                        (turn(0), heading * turn(1))
                    }
                    None => (
                        bone_vector(&b.axis[0], b.name, sides[0], &s.global[0], &s.rotation[0]),
                        heading
                            * bone_vector(
                                &b.axis[1],
                                b.name,
                                sides[1],
                                &s.global[1],
                                &s.rotation[1],
                            ),
                    ),
                };
                direction.push(p.dot(r).clamp(-1.0, 1.0).acos().to_degrees());
                dp.push(p);
                dr.push(r);
                twist.push(match &b.twist {
                    Some(t) => {
                        let tw = |k: usize| {
                            let reference = sides[k].reference;
                            let delta = |j: usize| {
                                s.rotation[k][j] * reference.global_rotations[j].inverse()
                            };
                            let rel = delta(t.parent[k]).inverse() * delta(t.joint[k]);
                            twist_angle(rel, t.axis[k])
                        };
                        wrap_angle(tw(1) - tw(0)).abs().to_degrees()
                    }
                    None => f32::NAN,
                });
            }
            let q = best_rotation(&dr, &dp);
            let tilt = (2.0 * q.w.abs().min(1.0).acos()).to_degrees();
            let at = |k: usize| -> Vec<Vec3> {
                s.global[k]
                    .iter()
                    .map(|m| Vec3::from(m.translation))
                    .collect()
            };
            let positions = [at(0), at(1)];
            FrameResult {
                direction,
                twist,
                tilt,
                feet_level: [0, 1].map(|k| {
                    feet[k].as_ref().map_or([f32::NAN; 2], |ft| {
                        [
                            ft.level_posed(&positions[k], &s.rotation[k]),
                            ft.level(&positions[k]),
                        ]
                    })
                }),
                hip_joints: [0, 1].map(|k| hip_joints(sides[k].map, &positions[k])),
                performer_feet_upright: [ProfileBone::LeftFoot, ProfileBone::RightFoot]
                    .iter()
                    .filter_map(|b| sides[0].map.get(*b))
                    .all(|j| {
                        let turn =
                            s.rotation[0][j] * sides[0].reference.global_rotations[j].inverse();
                        (turn * Vec3::Y).angle_between(Vec3::Y) <= SOLE_UPRIGHT_DEG.to_radians()
                    }),
                pelvis: [0, 1].map(|k| {
                    let h = sides[k].map.get(ProfileBone::Hips)?;
                    let at = *positions[k].get(h)?;
                    Some(sides[k].reference.pelvis_at(at, s.rotation[k][h]))
                }),
            }
        })
        .collect();
    let mut all: Vec<f32> = results
        .iter()
        .flat_map(|r| r.direction.iter().copied())
        .collect();
    let overall = AngleStats::of(&mut all);
    let mut per_bone = BTreeMap::new();
    let mut wrung = Vec::new();
    let mut means = Vec::new();
    for (k, b) in bones.iter().enumerate() {
        let mut d: Vec<f32> = results.iter().map(|r| r.direction[k]).collect();
        let direction = AngleStats::of(&mut d);
        let twist = b.twist.as_ref().map(|_| {
            let mut t: Vec<f32> = results.iter().map(|r| r.twist[k]).collect();
            AngleStats::of(&mut t)
        });
        if twist.is_some_and(|t| t.max_deg > WRUNG_DEG) {
            wrung.push(b.name.to_string());
        }
        means.push((b.name, direction.mean_deg));
        per_bone.insert(b.name.to_string(), BoneFidelity { direction, twist });
    }
    means.sort_by(|a, b| b.1.total_cmp(&a.1));
    let lows: [[Vec<f32>; 2]; 2] = [0, 1].map(|k| {
        [0, 1].map(|i| {
            if feet[k].is_some() {
                results.iter().map(|r| r.feet_level[k][i]).collect()
            } else {
                Vec::new()
            }
        })
    });
    let hip_track: [Option<Vec<Vec3>>; 2] =
        [0, 1].map(|k| results.iter().map(|r| r.hip_joints[k]).collect());
    let pelvis: [Option<Vec<Vec3>>; 2] =
        [0, 1].map(|k| results.iter().map(|r| r.pelvis[k]).collect());
    let track = |k: usize| Track {
        lowest_foot: &lows[k][0],
        foot_joints: &lows[k][1],
        hip_joints: hip_track[k].as_deref(),
        pelvis: pelvis[k].as_deref(),
        path_scale: sides[k].reference.hip_height,
        floor: sides[k].reference.floor.height,
        leg: sides[k].reference.leg_length,
        standing: sides[k].reference.hip_joints_height,
    };
    let placement = placement(
        &track(0),
        &track(1),
        heading,
        [
            clip_up(performer.skeleton, performer.map, performer.clip),
            straight_rest_up(performer.skeleton, performer.map),
            rest_up(result.skeleton, result.map),
        ],
    );
    Some(Fidelity {
        mean_deg: overall.mean_deg,
        p95_deg: overall.p95_deg,
        max_deg: overall.max_deg,
        tilt_deg: results.iter().map(|r| r.tilt).fold(0.0, f32::max),
        heading_deg: (2.0 * heading.w.abs().min(1.0).acos()).to_degrees(),
        per_bone,
        wrung,
        placement,
        worst: means
            .iter()
            .filter(|(_, m)| *m > 1.0)
            .take(3)
            .map(|(n, _)| n.to_string())
            .collect(),
        performer_feet_above: {
            let (floor, leg) = (
                sides[0].reference.floor.height,
                sides[0].reference.leg_length.max(1e-3),
            );
            let mut above = vec![f32::NAN; frames];
            for ((l, f), r) in lows[0][0].iter().zip(&measured).zip(&results) {
                if r.performer_feet_upright {
                    above[*f] = (l - floor) / leg;
                }
            }
            above
        },
        per_frame_deg: {
            let mut per_frame = vec![0.0f32; frames];
            for (r, f) in results.iter().zip(&measured) {
                per_frame[*f] = r.direction.iter().sum::<f32>() / r.direction.len() as f32;
            }
            per_frame
        },
        collapsed_frames: frames - measured.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horn_finds_a_known_rotation() {
        let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
        let a: Vec<Vec3> = [Vec3::X, Vec3::Y, Vec3::new(0.3, -0.2, 1.0).normalize()].to_vec();
        let b: Vec<Vec3> = a.iter().map(|v| q * *v).collect();
        let got = best_rotation(&a, &b);
        assert!(got.angle_between(q) < 1e-4, "{got} vs {q}");
        assert!(best_rotation(&a, &a).angle_between(Quat::IDENTITY) < 1e-5);
    }

    #[test]
    fn angle_stats_have_known_answers() {
        let mut v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        let s = AngleStats::of(&mut v);
        assert_eq!((s.mean_deg, s.p95_deg, s.max_deg), (50.5, 95.0, 100.0));
        assert_eq!(AngleStats::of(&mut []), AngleStats::default());
    }
}
