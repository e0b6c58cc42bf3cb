//! The soles kept out of the floor: the copy's last step.
//!
//! The copy turns each foot and toe by its source's rotation change and places the hips so the
//! foot joints stand as high over the floor as the source's (`copy`). Joints are not skin, and
//! bodies are not built alike: a game mannequin's foot is half as long as its leg, with toes
//! that run 15 cm past the toe joint, where a person's is under a third. Turned by a person's
//! push-off, such a foot puts its ball and toes 5–14 cm into the floor while every joint
//! stands where the fit put it. Per frame and per leg:
//!
//! 1. the ankle is raised by what the ball stands under its height at rest (the toe joint, or
//!    on a foot without toes the front of its sole: a rigid foot pivots there at push-off),
//!    the knee bending in its own plane (two-bone IK of thigh and shin), the foot keeping its
//!    turn in the world; only under a foot that stands on its sole (not a kneel's, lying on
//!    its top);
//! 2. the toes are turned about their joint, up or down, by the least angle that stands their
//!    skin on the floor (toes bend at push-off; a bent-up toe whose back digs in unbends).
//!
//! A foot without toes is turned whole at its ankle first, by the least angle up to
//! [`MAX_FOOT_TURN`] that stands it on the floor (a rigid foot rocks on its front or its
//! heel), and then raised by what its front still dips.
//!
//! Nothing else moves. A leg whose ankle is itself under the floor (a body rising out of the
//! ground) is left as it is, and so is a lift past [`MAX_RAISE`] of the leg.
//!
//! Points are the skin the foot and toes carry (`measures::ground::foot_vertices`, the skin the
//! sole measure reads), in the joint's frame at rest;
//! the floor is the lowest of them at rest (world Y, metres), where the copy's ground fit puts
//! it again.

use super::copy::CopySide;
use crate::perception::measures::ground::foot_vertices;
use crate::rig::floor::{Ball, Feet, SOLE_UPRIGHT_DEG};
use crate::rig::{fk, skinning, BoneMap, Character, Clip, ProfileBone, Reference, Skeleton};
use glam::{Affine3A, Quat, Vec3};
use rayon::prelude::*;

/// Most points kept per piece (every k-th of its vertices past this).
const MAX_POINTS: usize = 512;
/// The largest turn given to the toes (radians).
const MAX_TURN: f32 = 1.05;
/// The largest turn given to a foot without toes (radians, about 35°): a rigid foot rocks on
/// its front or its heel; a sunk flat foot turned further clears the floor by standing on one
/// end, which is another pose (it is raised instead).
const MAX_FOOT_TURN: f32 = 0.6;
/// Skin this little under the floor is on it (metres).
const TOLERANCE: f32 = 0.001;
/// The scan's step over the turn (radians), before the bracket found is halved down.
const SCAN_STEP: f32 = 0.05;
/// Halvings of the bracket.
const REFINE: usize = 10;
/// The largest lift of an ankle, a share of the leg (hip to ankle) at rest.
pub const MAX_RAISE: f32 = 0.1;

/// One foot or toe: its joint, the skin it carries (joint frame, metres) and the foot's
/// forward at rest (joint frame, unit): toes are turned about the axis across the foot.
#[derive(Clone, Debug)]
pub struct Piece {
    pub joint: usize,
    pub points: Vec<Vec3>,
    pub forward: Vec3,
}

/// One leg: thigh, shin and foot joints, the foot's skin and the toes' (where mapped and
/// skinned), and its length at rest (hip to ankle, metres).
#[derive(Clone, Debug)]
pub struct Leg {
    pub thigh: usize,
    pub shin: usize,
    pub foot: Option<Piece>,
    pub toe: Option<Piece>,
    pub ankle: usize,
    pub length: f32,
    /// The world's up at rest, in the foot joint's frame.
    pub up: Vec3,
    /// Where the foot pivots at push-off: the toe joint, or on a foot without toes the front
    /// of its sole (the most forward of its skin's lowest points), with its height over the
    /// floor at rest (metres).
    pub ball: Option<(Ball, f32)>,
}

/// The legs' soles of a character.
#[derive(Clone, Debug)]
pub struct Soles {
    pub legs: Vec<Leg>,
    /// The lowest point at rest (world Y, metres).
    pub floor: f32,
}

impl Soles {
    /// The balls of the feet without toes (`rig::floor::Ball`), for the body's reference: the
    /// toe joints mark the others'.
    pub fn toeless_balls(&self) -> Vec<Ball> {
        self.legs
            .iter()
            .filter_map(|l| l.ball.filter(|(b, _)| b.joint == l.ankle).map(|(b, _)| b))
            .collect()
    }

    /// The soles of `character` under `map`; `None` without a skinned foot on a mapped leg.
    pub fn of(character: &Character, map: &BoneMap) -> Option<Soles> {
        use ProfileBone::*;
        let sk = &character.skeleton;
        let rest = Clip::rest(sk, 1, 30.0, "rest");
        let global = fk::global_pose(sk, &rest, 0);
        let mut skin = vec![Affine3A::IDENTITY; sk.len()];
        fk::skin_matrices_into(sk, &global, &mut skin);
        let order = [LeftFoot, RightFoot, LeftToe, RightToe];
        let mut points: Vec<Vec<Vec3>> = vec![Vec::new(); order.len()];
        for (m, vertices) in foot_vertices(character, map) {
            let mesh = &character.meshes[m];
            for (v, bone) in vertices {
                if let Some(piece) = order.iter().position(|b| *b == bone) {
                    let blend = skinning::blended_matrix(mesh, &skin, v);
                    points[piece].push(blend.transform_point3(mesh.positions[v]));
                }
            }
        }
        let at = |j: usize| Vec3::from(global[j].translation);
        let joint = |b: ProfileBone| map.get(b).filter(|j| *j < sk.len());
        let mut floor = f32::INFINITY;
        let mut legs = Vec::new();
        for (side, [thigh, shin]) in [[LeftThigh, LeftShin], [RightThigh, RightShin]]
            .into_iter()
            .enumerate()
        {
            let (Some(thigh), Some(shin), Some(ankle)) =
                (joint(thigh), joint(shin), joint(order[side]))
            else {
                continue;
            };
            // The foot's forward at rest, level: the foot joint to the toe joint, else to the
            // middle of the foot's skin.
            let ahead = match joint(order[side + 2]) {
                Some(t) => Some(at(t) - at(ankle)),
                None if !points[side].is_empty() => {
                    Some(points[side].iter().sum::<Vec3>() / points[side].len() as f32 - at(ankle))
                }
                None => None,
            };
            let forward = ahead
                .and_then(|a| Vec3::new(a.x, 0.0, a.z).try_normalize())
                .unwrap_or(Vec3::Z);
            let piece = |k: usize| -> Option<Piece> {
                let j = joint(order[k])?;
                let pts = &points[k];
                if pts.is_empty() {
                    return None;
                }
                let to_joint = global[j].inverse();
                Some(Piece {
                    joint: j,
                    points: pts
                        .iter()
                        .step_by(pts.len().div_ceil(MAX_POINTS))
                        .map(|p| to_joint.transform_point3(*p))
                        .collect(),
                    forward: to_joint.transform_vector3(forward).normalize_or_zero(),
                })
            };
            let (foot, toe) = (piece(side), piece(side + 2));
            if foot.is_none() && toe.is_none() {
                continue;
            }
            let ball = match joint(order[side + 2]) {
                Some(t) => Some((
                    Ball {
                        joint: t,
                        offset: Vec3::ZERO,
                    },
                    at(t).y,
                )),
                None => front_of_sole(&points[side], at(ankle), forward).map(|p| {
                    let turn = global[ankle].to_scale_rotation_translation().1;
                    let offset = turn.inverse() * (p - at(ankle));
                    (
                        Ball {
                            joint: ankle,
                            offset,
                        },
                        p.y,
                    )
                }),
            };
            for k in [side, side + 2] {
                floor = points[k].iter().map(|p| p.y).fold(floor, f32::min);
            }
            legs.push(Leg {
                thigh,
                shin,
                foot,
                toe,
                ankle,
                length: at(thigh).distance(at(shin)) + at(shin).distance(at(ankle)),
                up: global[ankle]
                    .inverse()
                    .transform_vector3(Vec3::Y)
                    .normalize_or_zero(),
                ball,
            });
        }
        if !floor.is_finite() || legs.is_empty() {
            return None;
        }
        for (_, height) in legs.iter_mut().filter_map(|l| l.ball.as_mut()) {
            *height -= floor;
        }
        Some(Soles { legs, floor })
    }
}

/// The front of a foot's sole at rest: of its skin `points` (world, metres) within a tenth of
/// the ankle's height of the lowest, the one furthest along `forward` (level, unit).
fn front_of_sole(points: &[Vec3], ankle: Vec3, forward: Vec3) -> Option<Vec3> {
    let low = points.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let band = low + 0.1 * (ankle.y - low).max(0.0);
    points
        .iter()
        .filter(|p| p.y <= band)
        .max_by(|a, b| a.dot(forward).total_cmp(&b.dot(forward)))
        .copied()
}

/// Per frame of `clip` (the source's motion), the floor a target's soles are held to (world
/// Y, metres): `soles.floor`, or as far under it, in leg lengths, as the source's feet stand
/// under their floor (`rig::floor::Feet`): a body that rises out of the ground sinks as its
/// source does.
pub fn floors(source: CopySide, clip: &Clip, target: &Reference, soles: &Soles) -> Vec<f32> {
    let frames = clip.frame_count();
    let Some(feet) = Feet::of(source.map, &source.reference.positions) else {
        return vec![soles.floor; frames];
    };
    let ratio = target.leg_length / source.reference.leg_length.max(1e-3);
    feet.level_per_frame(source.skeleton, clip)
        .into_iter()
        .map(|level| {
            let under = (level - source.reference.floor.height).min(0.0) * ratio;
            soles.floor + if under.is_finite() { under } else { 0.0 }
        })
        .collect()
}

/// Lift the feet and toes of every frame of `clip` (on `skeleton`) whose skin dips below that
/// frame's floor (`floors`), as the module says.
pub fn lift_soles(skeleton: &Skeleton, soles: &Soles, floors: &[f32], clip: &mut Clip) {
    let n = skeleton.len();
    let translations = &clip.translations;
    clip.rotations
        .par_chunks_mut(n)
        .zip(translations.par_chunks(n))
        .zip(floors.par_iter())
        .for_each_init(
            || (vec![Affine3A::IDENTITY; n], Vec::new()),
            |(global, offsets), ((rot, tr), floor)| {
                // Each step that turns a joint poses the frame again for the next.
                fk::global_pose_into(skeleton, rot, tr, global);
                let pose = |changed: bool, rot: &[Quat], global: &mut [Affine3A]| {
                    if changed {
                        fk::global_pose_into(skeleton, rot, tr, global);
                    }
                };
                for leg in &soles.legs {
                    match (&leg.toe, &leg.foot) {
                        // The ankle rises by what the ball dips, then the toes turn.
                        (Some(toe), _) => {
                            let raised = raise_ankle(skeleton, leg, *floor, global, rot);
                            pose(raised, rot, global);
                            let turn = (MAX_TURN, true);
                            let turned =
                                turn_toe(skeleton, toe, *floor, global, offsets, rot, turn);
                            pose(turned, rot, global);
                        }
                        // A foot without toes turns whole at the ankle first where a turn
                        // stands it on the floor (a rigid foot rocks on its front or its
                        // heel), then the ankle rises by what its front still dips.
                        (None, Some(foot)) => {
                            let turn = (MAX_FOOT_TURN, false);
                            let turned =
                                turn_toe(skeleton, foot, *floor, global, offsets, rot, turn);
                            pose(turned, rot, global);
                            let raised = raise_ankle(skeleton, leg, *floor, global, rot);
                            pose(raised, rot, global);
                        }
                        (None, None) => {}
                    }
                }
            },
        );
}

/// Where `ball` is in pose `global` (world, metres).
fn ball_at(ball: Ball, global: &[Affine3A]) -> Vec3 {
    let (_, turn, at) = global[ball.joint].to_scale_rotation_translation();
    at + turn * ball.offset
}

/// The lowest point of `piece` in pose `global` (world Y, metres).
fn lowest(piece: &Piece, global: &[Affine3A]) -> f32 {
    let g = global[piece.joint];
    piece
        .points
        .iter()
        .map(|p| g.transform_point3(*p).y)
        .fold(f32::INFINITY, f32::min)
}

/// Step 2 for one toe (or a foot without toes) of one frame: `global` is the frame's pose,
/// `rot` its local rotations (whether it turned the piece is returned); where no turn up to `max_turn` (radians) stands it on the floor,
/// the one that comes nearest if `nearest`, else none.
fn turn_toe(
    skeleton: &Skeleton,
    piece: &Piece,
    floor: f32,
    global: &[Affine3A],
    offsets: &mut Vec<Vec3>,
    rot: &mut [Quat],
    (max_turn, nearest): (f32, bool),
) -> bool {
    let g = global[piece.joint];
    let pivot = Vec3::from(g.translation);
    if pivot.y < floor || lowest(piece, global) >= floor - TOLERANCE {
        return false;
    }
    offsets.clear();
    offsets.extend(piece.points.iter().map(|p| g.transform_point3(*p) - pivot));
    // The turn about the level axis across the foot, up at the front (+) or at the back (−),
    // whichever stands the piece on the floor by the smaller angle.
    let f = g.transform_vector3(piece.forward);
    let Some(ahead) = Vec3::new(f.x, 0.0, f.z).try_normalize() else {
        return false;
    };
    let axis = ahead.cross(Vec3::Y).normalize();
    let low_at = |angle: f32| {
        let r = Quat::from_axis_angle(axis, angle);
        offsets
            .iter()
            .map(|d| (r * *d).y)
            .fold(f32::INFINITY, f32::min)
            + pivot.y
    };
    // The first angle each way that stands the piece on the floor, else the one that comes
    // nearest.
    let (mut best, mut best_low) = (0.0f32, low_at(0.0));
    let mut bracket = None;
    let mut a = SCAN_STEP;
    'scan: while a <= max_turn + 1e-6 {
        for sign in [1.0f32, -1.0] {
            let low = low_at(sign * a);
            if low >= floor {
                bracket = Some((sign * (a - SCAN_STEP), sign * a));
                break 'scan;
            }
            if low > best_low {
                (best, best_low) = (sign * a, low);
            }
        }
        a += SCAN_STEP;
    }
    if let Some((mut lo, mut hi)) = bracket {
        for _ in 0..REFINE {
            let mid = 0.5 * (lo + hi);
            if low_at(mid) >= floor {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        best = hi;
    } else if !nearest {
        return false;
    }
    if best == 0.0 {
        return false;
    }
    // The piece's global rotation turned by `best` about `axis`, as a local rotation.
    let parent = skeleton.parents[piece.joint]
        .map(|p| global[p])
        .unwrap_or(Affine3A::IDENTITY);
    let (_, parent_rot, _) = parent.to_scale_rotation_translation();
    let (_, own, _) = g.to_scale_rotation_translation();
    let turned = Quat::from_axis_angle(axis, best) * own;
    rot[piece.joint] = (parent_rot.inverse() * turned).normalize();
    true
}

/// Step 1 for one leg of one frame: the ankle raised by what the ball (the toe joint, or the
/// front of a toeless foot's sole) stands under its height at rest, the thigh and shin turned
/// so the knee bends in its plane, the foot's world turn kept; whether it raised is returned. The heel is not looked at (a
/// heel term made the joints float where the source's feet stand flat).
fn raise_ankle(
    skeleton: &Skeleton,
    leg: &Leg,
    floor: f32,
    global: &[Affine3A],
    rot: &mut [Quat],
) -> bool {
    let Some((ball, height)) = leg.ball else {
        return false;
    };
    let depth = floor + height - ball_at(ball, global).y;
    let at = |j: usize| Vec3::from(global[j].translation);
    let (hip, knee, ankle) = (at(leg.thigh), at(leg.shin), at(leg.ankle));
    if !(depth > TOLERANCE) || ankle.y < floor || depth > MAX_RAISE * leg.length {
        return false;
    }
    let up = global[leg.ankle].transform_vector3(leg.up);
    if up.angle_between(Vec3::Y) > SOLE_UPRIGHT_DEG.to_radians() {
        return false;
    }
    let goal = ankle + Vec3::Y * depth;
    let (l1, l2) = (hip.distance(knee), knee.distance(ankle));
    let reach = goal - hip;
    let d = reach.length();
    if l1 < 1e-4 || l2 < 1e-4 || d < 1e-4 || d > l1 + l2 {
        return false;
    }
    let d = d.max((l1 - l2).abs() + 1e-4);
    let along = reach / reach.length();
    // The knee in the plane of hip, knee and goal, on the side it bends to now.
    let k = knee - hip;
    let Some(bend) = (k - along * k.dot(along)).try_normalize() else {
        return false;
    };
    let a = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
    let h = (l1 * l1 - a * a).max(0.0).sqrt();
    let new_knee = hip + along * a + bend * h;
    let rotation = |j: usize| global[j].to_scale_rotation_translation().1;
    let parent_rotation = |j: usize| skeleton.parents[j].map(&rotation).unwrap_or(Quat::IDENTITY);
    let thigh_turn =
        Quat::from_rotation_arc((knee - hip).normalize(), (new_knee - hip).normalize());
    let thigh = (thigh_turn * rotation(leg.thigh)).normalize();
    // Joints between thigh and shin (twist joints) turn with the thigh.
    let shin_parent = thigh_turn * parent_rotation(leg.shin);
    let old_shin = (ankle - knee).normalize();
    let shin_turn = Quat::from_rotation_arc(thigh_turn * old_shin, (goal - new_knee).normalize());
    let shin = (shin_turn * thigh_turn * rotation(leg.shin)).normalize();
    let foot_parent = shin_turn * thigh_turn * parent_rotation(leg.ankle);
    rot[leg.thigh] = (parent_rotation(leg.thigh).inverse() * thigh).normalize();
    rot[leg.shin] = (shin_parent.inverse() * shin).normalize();
    rot[leg.ankle] = (foot_parent.inverse() * rotation(leg.ankle)).normalize();
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::Transform;

    fn at(x: f32, y: f32, z: f32) -> Transform {
        Transform::from_translation_rotation(Vec3::new(x, y, z), Quat::IDENTITY)
    }

    /// `turn_toe` on frame 0 of `clip`.
    fn turn(sk: &Skeleton, piece: &Piece, clip: &mut Clip) {
        let mut global = vec![Affine3A::IDENTITY; sk.len()];
        fk::global_pose_into(
            sk,
            clip.rotations_at(0),
            clip.translations_at(0),
            &mut global,
        );
        let mut rot = clip.rotations_at(0).to_vec();
        turn_toe(
            sk,
            piece,
            0.0,
            &global,
            &mut Vec::new(),
            &mut rot,
            (MAX_TURN, true),
        );
        clip.rotations_at_mut(0).copy_from_slice(&rot);
    }

    fn lowest_of(sk: &Skeleton, piece: &Piece, clip: &Clip) -> f32 {
        lowest(piece, &fk::global_pose(sk, clip, 0))
    }

    /// A foot joint 0.1 m up with a toe joint ahead on the floor and a toe whose skin runs 0.1 m
    /// ahead of it: pitched 30° down, the toe's tip is 5 cm into the floor; turned, it stands on
    /// the floor again, turned by the 30° and no more.
    #[test]
    fn a_toe_pitched_into_the_floor_is_turned_up_onto_it() {
        let sk = Skeleton::new(
            vec!["foot".into(), "toe".into()],
            vec![None, Some(0)],
            vec![at(0.0, 0.1, 0.0), at(0.0, -0.1, 0.1)],
        );
        let piece = Piece {
            joint: 1,
            points: vec![
                Vec3::ZERO,
                Vec3::new(0.0, 0.0, 0.05),
                Vec3::new(0.0, 0.0, 0.1),
            ],
            forward: Vec3::Z,
        };
        let mut clip = Clip::rest(&sk, 1, 30.0, "t");
        turn(&sk, &piece, &mut clip);
        assert_eq!(clip.rotations_at(0)[1], Quat::IDENTITY, "a flat toe stays");
        // The toe pitched 30° down about X (its tip goes down as it goes ahead).
        let down = Quat::from_rotation_x(30f32.to_radians());
        clip.rotations_at_mut(0)[1] = down;
        assert!((lowest_of(&sk, &piece, &clip) + 0.05).abs() < 1e-4);
        turn(&sk, &piece, &mut clip);
        assert!(lowest_of(&sk, &piece, &clip).abs() < 1e-3);
        let turned = clip.rotations_at(0)[1].angle_between(down).to_degrees();
        assert!((turned - 30.0).abs() < 0.5, "turned {turned}°");
    }

    /// A toe bent up on its joint digs its back into the floor: turned down again.
    #[test]
    fn a_toe_bent_up_is_turned_down_off_the_floor() {
        let sk = Skeleton::new(vec!["toe".into()], vec![None], vec![at(0.0, 0.03, 0.0)]);
        // A sole 3 cm under the joint, from 5 cm behind it to 10 cm ahead, 8 cm wide.
        let points = [-0.05f32, 0.0, 0.1]
            .iter()
            .flat_map(|z| [-0.04f32, 0.04].map(|x| Vec3::new(x, -0.03, *z)))
            .collect();
        let piece = Piece {
            joint: 0,
            points,
            forward: Vec3::Z,
        };
        let mut clip = Clip::rest(&sk, 1, 30.0, "t");
        // Bent 20° up (the front rises, the back goes down into the floor).
        clip.rotations_at_mut(0)[0] = Quat::from_rotation_x(-20f32.to_radians());
        assert!(lowest_of(&sk, &piece, &clip) < -0.01);
        turn(&sk, &piece, &mut clip);
        // Flat on the floor again: the whole bend undone, and no more.
        assert!(lowest_of(&sk, &piece, &clip).abs() < 1e-3);
        let left = clip.rotations_at(0)[0]
            .angle_between(Quat::IDENTITY)
            .to_degrees();
        assert!(left < 0.5, "{left}° of the bend left");
    }

    /// A sole from 5 cm behind the ankle to 15 cm ahead, 8 cm under it, with an instep 4 cm
    /// over the sole running to 20 cm ahead: its front is the sole's front, not the instep's.
    #[test]
    fn the_front_of_a_sole_is_its_most_forward_lowest_point() {
        let ankle = Vec3::new(0.0, 0.08, 0.0);
        let mut points: Vec<Vec3> = [-0.05f32, 0.0, 0.1, 0.15]
            .iter()
            .map(|z| Vec3::new(0.0, 0.0, *z))
            .collect();
        points.push(Vec3::new(0.0, 0.04, 0.2));
        let front = front_of_sole(&points, ankle, Vec3::Z).unwrap();
        assert_eq!(front, Vec3::new(0.0, 0.0, 0.15));
        assert_eq!(front_of_sole(&[], ankle, Vec3::Z), None);
    }

    /// A toe whose joint is itself under the floor is left as it is.
    #[test]
    fn a_sunk_toe_is_left_alone() {
        let sk = Skeleton::new(vec!["toe".into()], vec![None], vec![at(0.0, -0.05, 0.0)]);
        let piece = Piece {
            joint: 0,
            points: vec![Vec3::new(0.0, -0.02, 0.1)],
            forward: Vec3::Z,
        };
        let mut clip = Clip::rest(&sk, 1, 30.0, "t");
        let before = clip.rotations.clone();
        turn(&sk, &piece, &mut clip);
        assert_eq!(clip.rotations, before);
    }

    /// A leg from hips 0.9 m up, the knee a little ahead, to an ankle 0.1 m over a flat sole.
    /// With the hips lowered 3 cm the sole is 3 cm into the floor: lifted, it stands on it, the
    /// hip where it was, the bones their lengths, the foot turned as before.
    #[test]
    fn a_sunk_sole_is_lifted_by_bending_the_knee() {
        let sk = Skeleton::new(
            vec!["hips".into(), "thigh".into(), "shin".into(), "foot".into()],
            vec![None, Some(0), Some(1), Some(2)],
            vec![
                at(0.0, 0.9, 0.0),
                at(0.1, 0.0, 0.0),
                at(0.0, -0.4, 0.03),
                at(0.0, -0.4, -0.03),
            ],
        );
        let foot = Piece {
            joint: 3,
            points: [-0.05f32, 0.15]
                .iter()
                .flat_map(|z| [-0.04f32, 0.04].map(|x| Vec3::new(x, -0.1, *z)))
                .collect(),
            forward: Vec3::Z,
        };
        let soles = Soles {
            legs: vec![Leg {
                thigh: 1,
                shin: 2,
                foot: Some(foot),
                toe: None,
                ankle: 3,
                length: 0.8,
                up: Vec3::Y,
                ball: Some((
                    Ball {
                        joint: 3,
                        offset: Vec3::new(0.0, -0.1, 0.15),
                    },
                    0.0,
                )),
            }],
            floor: 0.0,
        };
        let mut clip = Clip::rest(&sk, 2, 30.0, "t");
        clip.translations_at_mut(1)[0].y -= 0.03;
        let before = fk::global_pose(&sk, &clip, 1);
        lift_soles(&sk, &soles, &[0.0, 0.0], &mut clip);
        assert_eq!(
            clip.rotations_at(0),
            Clip::rest(&sk, 1, 30.0, "r").rotations_at(0)
        );
        let after = fk::global_pose(&sk, &clip, 1);
        let low = lowest(soles.legs[0].foot.as_ref().unwrap(), &after);
        assert!(low.abs() < 1e-4, "sole at {low}");
        let p = |g: &[Affine3A], j: usize| Vec3::from(g[j].translation);
        assert!(p(&after, 1).distance(p(&before, 1)) < 1e-6, "the hip stays");
        for (a, b) in [(1, 2), (2, 3)] {
            let (l0, l1) = (
                p(&before, a).distance(p(&before, b)),
                p(&after, a).distance(p(&after, b)),
            );
            assert!((l0 - l1).abs() < 1e-5, "bone {a}–{b}: {l0} → {l1}");
        }
        let turn = |g: &[Affine3A]| g[3].to_scale_rotation_translation().1;
        assert!(
            turn(&after).angle_between(turn(&before)) < 1e-4,
            "the foot keeps its turn"
        );
        // The knee bends forward, as it did.
        assert!(p(&after, 2).z > p(&before, 2).z);
    }
}
