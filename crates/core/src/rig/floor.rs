//! The floor a skeleton stands on (metres, world Y), decided from the data: where its feet are
//! in the rest pose, unless its clip never stands there.
//!
//! A skinned body's rest pose stands on its floor (MakeHuman bodies with their origin at the
//! hips stand on Y = −0.83 m, Mixamo bodies on Y = 0). A BVH's zero pose need not: the root's
//! `OFFSET` may be zero while its position channels hold the absolute hip height (the Mixamo-rig
//! BVH of `20tab`), so the zero pose's feet hang 0.9 m below the floor the take stands on. The
//! clip says where its floor is: its feet at their lowest, over the take. The rest pose's floor
//! is kept when the clip comes down to it (a take that only jumps or climbs keeps the body's
//! own floor); otherwise the clip's is the floor.
//!
//! **Where the feet stand** ([`Feet`]): rigs put the ankle and the toe joint at different
//! heights above the sole (8 cm and 2 cm on one, 6 cm and a toe tip on the floor on another),
//! so the lowest foot *joint* rises and falls with the pose in a different way on each rig.
//! Each foot joint is measured above the height it has when the body stands flat (its height
//! over the lowest foot joint in the standing reference), and the lowest of those is the
//! level the feet stand on: the floor itself when a foot stands flat on it, or on its ball with
//! the heel up.
//!
//! A foot without a toe joint has nothing at its ball: heel up, its ankle rises while the
//! front of its sole, on the floor, stays. Such a foot's [`Ball`] (the front of its sole, from
//! its skin: `retarget::sole`) is measured with the joints where a pose's rotations are known
//! ([`Feet::level_posed`]), so a rigid foot on its ball stands where it stands.

use super::{fk, BoneMap, Clip, ProfileBone, Skeleton};
use glam::{Affine3A, Quat, Vec3};

/// A foot stands on its sole while its up is within this of its up standing (degrees).
pub const SOLE_UPRIGHT_DEG: f32 = 45.0;

/// A point on a foot the joints do not mark: the front of the sole of a foot without toes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// The joint that carries it (the foot).
    pub joint: usize,
    /// Where it is from the joint, in the joint's frame (its global rotation; metres).
    pub offset: Vec3,
}

/// The joints whose height is "the feet".
const FEET: [ProfileBone; 4] = [
    ProfileBone::LeftFoot,
    ProfileBone::LeftToe,
    ProfileBone::RightFoot,
    ProfileBone::RightToe,
];

/// A clip never stands on the rest pose's floor when its feet stay further from it than this
/// share of the standing hip height in every frame (0.1: 9 cm on an adult).
pub const DISAGREE_SHARE: f32 = 0.1;

/// The feet stand on the floor while they are within this share of the leg length of it (5 %:
/// about 4 cm on an adult)…
pub const ON_FLOOR: f32 = 0.05;
/// … and are in the air from this share up (25 %: a jump, a kick, a sit on a chair).
pub const IN_AIR: f32 = 0.25;

/// How much a frame whose feet stand `above` (a share of the leg length) over the floor is held
/// to the ground (the feet's height) rather than to the air (the hip joints'): 1 on the floor
/// ([`ON_FLOOR`]), 0 in the air ([`IN_AIR`]), a smoothstep between.
pub fn ground_weight(above: f32) -> f32 {
    let t = ((above - ON_FLOOR) / (IN_AIR - ON_FLOOR)).clamp(0.0, 1.0);
    1.0 - t * t * (3.0 - 2.0 * t)
}

/// The lowest foot or toe joint's height in a pose (world positions, metres); all joints when
/// no foot is mapped.
pub fn lowest_foot(positions: &[Vec3], map: &BoneMap) -> f32 {
    let feet: Vec<f32> = FEET
        .iter()
        .filter_map(|b| map.get(*b))
        .filter_map(|j| positions.get(j).map(|p| p.y))
        .collect();
    let pick = if feet.is_empty() {
        positions.iter().map(|p| p.y).collect()
    } else {
        feet
    };
    pick.into_iter().fold(f32::INFINITY, f32::min)
}

/// Where the legs meet the body in a pose of global transforms: the thighs' midpoint (metres,
/// world), else the hips joint. Rigs put the hips joint anywhere from the crotch to a ground
/// root the legs hang from; the hip joints are where the legs' height starts.
pub fn hip_joints_in(map: &BoneMap, global: &[Affine3A]) -> Option<Vec3> {
    let at = |b| {
        map.get(b)
            .and_then(|j| global.get(j))
            .map(|g| Vec3::from(g.translation))
    };
    match (at(ProfileBone::LeftThigh), at(ProfileBone::RightThigh)) {
        (Some(l), Some(r)) => Some(0.5 * (l + r)),
        _ => at(ProfileBone::Hips),
    }
}

/// [`hip_joints_in`] of world positions.
pub fn hip_joints(map: &BoneMap, positions: &[Vec3]) -> Option<Vec3> {
    let at = |b| map.get(b).and_then(|j| positions.get(j).copied());
    match (at(ProfileBone::LeftThigh), at(ProfileBone::RightThigh)) {
        (Some(l), Some(r)) => Some(0.5 * (l + r)),
        _ => at(ProfileBone::Hips),
    }
}

/// A skeleton's foot joints and the height each has above the lowest of them when the body
/// stands flat (metres).
#[derive(Clone, Debug, PartialEq)]
pub struct Feet {
    joints: Vec<usize>,
    standing: Vec<f32>,
    /// Balls with their height over the lowest foot joint standing (metres) and the world's
    /// up standing in their joint's frame (unit).
    balls: Vec<(Ball, f32, Vec3)>,
}

impl Feet {
    /// The mapped foot and toe joints, with their heights in `standing` (world positions of a
    /// standing pose: a reference); `None` when no foot is mapped.
    pub fn of(map: &BoneMap, standing: &[Vec3]) -> Option<Feet> {
        let joints: Vec<usize> = FEET
            .iter()
            .filter_map(|b| map.get(*b))
            .filter(|j| *j < standing.len())
            .collect();
        if joints.is_empty() {
            return None;
        }
        let low = joints
            .iter()
            .map(|j| standing[*j].y)
            .fold(f32::INFINITY, f32::min);
        let standing = joints.iter().map(|j| standing[*j].y - low).collect();
        Some(Feet {
            joints,
            standing,
            balls: Vec::new(),
        })
    }

    /// The feet of a reference (`rig::Reference`): its foot joints, and its balls with their
    /// height standing (`positions` and `rotations` are its world positions and global
    /// rotations).
    pub fn of_reference(
        map: &BoneMap,
        positions: &[Vec3],
        rotations: &[Quat],
        balls: &[Ball],
    ) -> Option<Feet> {
        let mut feet = Feet::of(map, positions)?;
        // Every foot joint's height less its standing height is the lowest joint's.
        let low = positions[feet.joints[0]].y - feet.standing[0];
        feet.balls = balls
            .iter()
            .filter(|b| b.joint < positions.len().min(rotations.len()))
            .map(|b| {
                let turn = rotations[b.joint];
                let y = positions[b.joint].y + (turn * b.offset).y;
                (*b, y - low, turn.inverse() * Vec3::Y)
            })
            .collect();
        Some(feet)
    }

    /// [`Feet::level`] with the balls of the feet that stand on their soles (turned less than
    /// [`SOLE_UPRIGHT_DEG`] from standing: a pointed foot in the air or a kneel's foot on its
    /// top stands on no ball): `positions` and `rotations` are a pose's world positions and
    /// global rotations.
    pub fn level_posed(&self, positions: &[Vec3], rotations: &[Quat]) -> f32 {
        self.balls
            .iter()
            .filter(|(b, _, up)| {
                (rotations[b.joint] * *up).angle_between(Vec3::Y) <= SOLE_UPRIGHT_DEG.to_radians()
            })
            .map(|(b, s, _)| positions[b.joint].y + (rotations[b.joint] * b.offset).y - s)
            .fold(self.level(positions), f32::min)
    }

    /// The level the feet of a pose stand on (metres, world Y): the lowest over the foot
    /// joints of each one's height less its standing height.
    pub fn level(&self, positions: &[Vec3]) -> f32 {
        self.joints
            .iter()
            .zip(&self.standing)
            .map(|(j, s)| positions[*j].y - s)
            .fold(f32::INFINITY, f32::min)
    }

    /// [`Feet::level`] of a pose of global transforms.
    pub fn level_in(&self, global: &[Affine3A]) -> f32 {
        self.joints
            .iter()
            .zip(&self.standing)
            .map(|(j, s)| global[*j].translation.y - s)
            .fold(f32::INFINITY, f32::min)
    }

    /// [`Feet::level`] of every frame of a clip.
    pub fn level_per_frame(&self, skeleton: &Skeleton, clip: &Clip) -> Vec<f32> {
        let mut out = Vec::with_capacity(clip.frame_count());
        fk::for_each_frame_positions(skeleton, clip, |_, p| out.push(self.level(p)));
        out
    }
}

/// The clip's floor: the 5th percentile over frames of the feet's level (metres), so a few
/// frames of a foot through the floor do not set it. `None` without frames.
pub fn clip_floor(level_per_frame: &[f32]) -> Option<f32> {
    if level_per_frame.is_empty() {
        return None;
    }
    let mut lows = level_per_frame.to_vec();
    lows.sort_by(f32::total_cmp);
    Some(lows[lows.len() / 20])
}

/// Where a floor was taken from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FloorSource {
    /// The rest pose's feet.
    Rest,
    /// The clip's feet at their lowest (its rest pose does not stand on the floor it does).
    Clip,
}

/// A skeleton's floor (metres, world Y) and where it came from.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Floor {
    pub height: f32,
    pub source: FloorSource,
}

impl Floor {
    /// The floor of a skeleton: its rest pose's feet (`rest_floor`), unless the feet of
    /// `clip` never come within [`DISAGREE_SHARE`] × `hip_height` of it in any frame, then
    /// the clip's (its feet's level, [`Feet`], at the 5th percentile).
    pub fn decide(
        skeleton: &Skeleton,
        feet: Option<&Feet>,
        clip: Option<&Clip>,
        rest_floor: f32,
        hip_height: f32,
    ) -> Floor {
        let rest = Floor {
            height: rest_floor,
            source: FloorSource::Rest,
        };
        let (Some(clip), Some(feet)) = (clip.filter(|c| c.frame_count() > 0), feet) else {
            return rest;
        };
        let levels = feet.level_per_frame(skeleton, clip);
        let nearest = levels
            .iter()
            .map(|l| (l - rest_floor).abs())
            .fold(f32::INFINITY, f32::min);
        match clip_floor(&levels) {
            Some(f) if nearest > DISAGREE_SHARE * hip_height.max(1e-3) => Floor {
                height: f,
                source: FloorSource::Clip,
            },
            _ => rest,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clip_floor_is_the_fifth_percentile() {
        let lows: Vec<f32> = (0..100).map(|i| i as f32 * 0.25).collect();
        assert_eq!(clip_floor(&lows), Some(1.25));
        assert_eq!(clip_floor(&[]), None);
        assert_eq!(clip_floor(&[0.3]), Some(0.3));
    }

    /// An ankle 8 cm and a toe 2 cm over the sole: standing flat or on the ball with the heel
    /// up, the feet stand where they stand flat (the toe joint's height); lifted 10 cm, 10 cm
    /// higher.
    #[test]
    fn the_feet_stand_on_the_sole_whatever_the_rig_puts_the_joints() {
        let mut map = BoneMap::empty();
        map.set(ProfileBone::LeftFoot, Some(0));
        map.set(ProfileBone::LeftToe, Some(1));
        let standing = [Vec3::new(0.0, 0.08, 0.0), Vec3::new(0.0, 0.02, 0.15)];
        let feet = Feet::of(&map, &standing).unwrap();
        let flat = feet.level(&standing);
        assert!((flat - 0.02).abs() < 1e-6, "{flat}");
        let heel_up = [Vec3::new(0.0, 0.14, 0.03), Vec3::new(0.0, 0.02, 0.15)];
        assert!((feet.level(&heel_up) - flat).abs() < 1e-6);
        // The ankle alone lower than flat (the toe lifted): the ankle sets the level.
        let toe_up = [Vec3::new(0.0, 0.08, 0.0), Vec3::new(0.0, 0.1, 0.15)];
        assert!((feet.level(&toe_up) - flat).abs() < 1e-6);
        let lifted = [Vec3::new(0.0, 0.18, 0.0), Vec3::new(0.0, 0.12, 0.15)];
        assert!((feet.level(&lifted) - flat - 0.1).abs() < 1e-6);
        assert_eq!(Feet::of(&BoneMap::empty(), &standing), None);
    }

    /// A foot without toes, its ankle 8 cm up and the front of its sole 15 cm ahead on the
    /// floor: pitched about that front (heel up 20°), it stands where it stands flat, though
    /// the ankle rose; pitched about the ankle, its front goes into the floor by what it
    /// dips.
    #[test]
    fn a_foot_without_toes_stands_on_the_front_of_its_sole() {
        let mut map = BoneMap::empty();
        map.set(ProfileBone::LeftFoot, Some(0));
        let ankle = Vec3::new(0.0, 0.08, 0.0);
        let ball = Ball {
            joint: 0,
            offset: Vec3::new(0.0, -0.08, 0.15),
        };
        let feet = Feet::of_reference(&map, &[ankle], &[Quat::IDENTITY], &[ball]).unwrap();
        let flat = feet.level_posed(&[ankle], &[Quat::IDENTITY]);
        assert!((flat - 0.08).abs() < 1e-6, "{flat}");
        let pitch = Quat::from_rotation_x(20f32.to_radians());
        let front = Vec3::new(0.0, 0.0, 0.15);
        let heel_up = front - pitch * ball.offset;
        assert!(heel_up.y > ankle.y + 0.04, "the ankle rose");
        let level = feet.level_posed(&[heel_up], &[pitch]);
        assert!((level - flat).abs() < 1e-5, "{level}");
        let dipped = feet.level_posed(&[ankle], &[pitch]);
        let dip = (pitch * ball.offset).y - ball.offset.y;
        assert!(
            (dipped - flat - dip).abs() < 1e-5 && dip < -0.04,
            "{dipped}"
        );
        // Without rotations the joints alone: the risen ankle floats.
        assert!(feet.level(&[heel_up]) > flat + 0.04);
        // Pointed 60° in the air, the foot stands on no ball: the ankle alone.
        let pointed = Quat::from_rotation_x(60f32.to_radians());
        let up = [ankle + Vec3::Y * 0.3];
        assert!((feet.level_posed(&up, &[pointed]) - feet.level(&up)).abs() < 1e-6);
    }
}
