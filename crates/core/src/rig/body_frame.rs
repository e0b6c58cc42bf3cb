//! Which way a body faces: its up, left and forward axes in a pose, found from the hips, the
//! shoulders and the toes together (never from the feet alone).
//!
//! - **up**: from the hips to the top of the torso (neck, else upper chest, chest, head);
//! - **left**: the mean of the left-minus-right directions of the thighs, the upper arms and
//!   the shoulders, each made perpendicular to up;
//! - **forward** = left × up (a body facing +Z with its left at +X and Y up, as glTF has it);
//! - **toes**: the horizontal foot→toe directions are a check: where they point against the
//!   forward the frame says so (left and right may be swapped, or the feet turned back).

use super::{BoneMap, ProfileBone, Skeleton};
use glam::{Affine3A, Vec3};
use serde::Serialize;

/// A body's axes in one pose (world space, unit vectors).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BodyFrame {
    pub up: Vec3,
    pub left: Vec3,
    pub forward: Vec3,
    /// How many left–right pairs gave `left` (thighs, upper arms, shoulders).
    pub lateral_pairs: u8,
    /// The toes agree with `forward` (the cosine of the angle between the horizontal toe
    /// direction and the horizontal forward), `None` without toes.
    pub toes_agree: Option<f32>,
}

/// Why no frame could be found. Each says what is missing or wrong, not only that it failed:
/// a map whose hips are mapped is never told it has no hips.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BodyFrameError {
    #[error("no joint is mapped to the hips: cannot tell which way is up")]
    NoHips,
    #[error(
        "the hips are mapped but no joint above them is (neck, upper chest, chest or head): cannot tell which way is up"
    )]
    NoTorso,
    #[error("the {0} is not below the hips in the skeleton: cannot tell which way is up")]
    TorsoNotBelowHips(&'static str),
    #[error("the torso has no length: the {0} sits where the hips are")]
    FlatTorso(&'static str),
    #[error(
        "no left–right pair is mapped (thighs, upper arms or shoulders): cannot tell which way the body faces"
    )]
    NoSides,
    #[error(
        "the left–right pairs ({0}) are mapped but lie along the torso, not across it: cannot tell which way the body faces"
    )]
    SidesAlongTorso(String),
}

/// The top of the torso chain, in the order tried.
const TOPS: [ProfileBone; 4] = [
    ProfileBone::Neck,
    ProfileBone::UpperChest,
    ProfileBone::Chest,
    ProfileBone::Head,
];
/// The left–right pairs, in the order of trust.
const PAIRS: [(ProfileBone, ProfileBone); 3] = [
    (ProfileBone::LeftThigh, ProfileBone::RightThigh),
    (ProfileBone::LeftUpperArm, ProfileBone::RightUpperArm),
    (ProfileBone::LeftShoulder, ProfileBone::RightShoulder),
];

impl BodyFrame {
    /// The frame of a pose given by joint world positions (metres).
    pub fn of_positions(positions: &[Vec3], map: &BoneMap) -> Result<BodyFrame, BodyFrameError> {
        let at = |b: ProfileBone| map.get(b).and_then(|j| positions.get(j).copied());
        let hips = at(ProfileBone::Hips).ok_or(BodyFrameError::NoHips)?;
        let tops: Vec<(ProfileBone, Vec3)> = TOPS
            .iter()
            .filter_map(|b| at(*b).map(|p| (*b, p)))
            .collect();
        let up = match tops.first() {
            None => return Err(BodyFrameError::NoTorso),
            Some((first, _)) => tops
                .iter()
                .find_map(|(_, p)| (*p - hips).try_normalize())
                .ok_or(BodyFrameError::FlatTorso(first.name()))?,
        };
        let mut left = Vec3::ZERO;
        let mut pairs = 0u8;
        let mut mapped = Vec::new();
        for (l, r) in PAIRS {
            if let (Some(lp), Some(rp)) = (at(l), at(r)) {
                mapped.push(l.name().trim_start_matches("left_"));
                let d = lp - rp;
                if let Some(d) = (d - up * d.dot(up)).try_normalize() {
                    left += d;
                    pairs += 1;
                }
            }
        }
        let left = left.try_normalize().ok_or_else(|| {
            if mapped.is_empty() {
                BodyFrameError::NoSides
            } else {
                BodyFrameError::SidesAlongTorso(mapped.join(", "))
            }
        })?;
        let forward = left.cross(up).normalize();
        let left = up.cross(forward);
        let mut toes = Vec3::ZERO;
        for (f, t) in [
            (ProfileBone::LeftFoot, ProfileBone::LeftToe),
            (ProfileBone::RightFoot, ProfileBone::RightToe),
        ] {
            if let (Some(f), Some(t)) = (at(f), at(t)) {
                let d = t - f;
                toes += d - up * d.dot(up);
            }
        }
        let toes_agree = toes.try_normalize().map(|t| t.dot(forward));
        Ok(BodyFrame {
            up,
            left,
            forward,
            lateral_pairs: pairs,
            toes_agree,
        })
    }

    /// The frame of a posed skeleton (global transforms).
    pub fn of_pose(global: &[Affine3A], map: &BoneMap) -> Result<BodyFrame, BodyFrameError> {
        let p: Vec<Vec3> = global.iter().map(|g| Vec3::from(g.translation)).collect();
        BodyFrame::of_positions(&p, map)
    }

    /// The frame of a skeleton's rest pose.
    pub fn of_rest(skeleton: &Skeleton, map: &BoneMap) -> Result<BodyFrame, BodyFrameError> {
        BodyFrame::of_pose(&skeleton.global_rest, map)
    }

    /// The forward axis made horizontal (world Y up), unit; `None` when the body lies with
    /// its front straight up or down.
    pub fn heading(&self) -> Option<Vec3> {
        Vec3::new(self.forward.x, 0.0, self.forward.z).try_normalize()
    }
}

/// A direction in words, for reports: "+Z", "−X", or "+Z (10° toward +X)".
pub fn describe_direction(d: Vec3) -> String {
    let axes = [
        (Vec3::X, "+X"),
        (-Vec3::X, "-X"),
        (Vec3::Y, "+Y"),
        (-Vec3::Y, "-Y"),
        (Vec3::Z, "+Z"),
        (-Vec3::Z, "-Z"),
    ];
    let (axis, name) = axes
        .iter()
        .max_by(|a, b| a.0.dot(d).total_cmp(&b.0.dot(d)))
        .copied()
        .unwrap_or((Vec3::Z, "+Z"));
    let off = super::rotation::angle_deg(axis, d);
    if off < 5.0 {
        name.to_string()
    } else {
        format!("{name} ({off:.0}° off)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ProfileBone::*;

    fn body(turn: glam::Quat) -> (Vec<Vec3>, BoneMap) {
        let pts = [
            (Hips, Vec3::new(0.0, 1.0, 0.0)),
            (Neck, Vec3::new(0.0, 1.5, 0.0)),
            (LeftThigh, Vec3::new(0.1, 0.95, 0.0)),
            (RightThigh, Vec3::new(-0.1, 0.95, 0.0)),
            (LeftUpperArm, Vec3::new(0.2, 1.45, 0.0)),
            (RightUpperArm, Vec3::new(-0.2, 1.45, 0.0)),
            (LeftFoot, Vec3::new(0.1, 0.1, 0.0)),
            (LeftToe, Vec3::new(0.1, 0.0, 0.12)),
        ];
        let mut map = BoneMap::empty();
        let mut p = Vec::new();
        for (i, (b, x)) in pts.iter().enumerate() {
            map.set(*b, Some(i));
            p.push(turn * *x);
        }
        (p, map)
    }

    #[test]
    fn a_gltf_body_faces_plus_z_and_turns_with_its_pose() {
        let (p, map) = body(glam::Quat::IDENTITY);
        let f = BodyFrame::of_positions(&p, &map).unwrap();
        assert!(f.forward.distance(Vec3::Z) < 1e-5 && f.up.distance(Vec3::Y) < 1e-5);
        assert_eq!(f.lateral_pairs, 2);
        assert!(f.toes_agree.unwrap() > 0.99);
        let turn = glam::Quat::from_rotation_y(2.0);
        let (p, map) = body(turn);
        let f = BodyFrame::of_positions(&p, &map).unwrap();
        assert!(f.heading().unwrap().distance(turn * Vec3::Z) < 1e-5);
        assert_eq!(
            describe_direction(turn * Vec3::Z).split(' ').next(),
            Some("+X")
        );
    }

    #[test]
    fn toes_pointing_back_are_seen_and_missing_parts_are_errors() {
        let (mut p, map) = body(glam::Quat::IDENTITY);
        p[7] = Vec3::new(0.1, 0.0, -0.12);
        let f = BodyFrame::of_positions(&p, &map).unwrap();
        assert!(
            f.forward.z > 0.99,
            "hips and shoulders decide, not the toes"
        );
        assert!(f.toes_agree.unwrap() < -0.99);
        let mut only_hips = BoneMap::empty();
        only_hips.set(Hips, Some(0));
        assert_eq!(
            BodyFrame::of_positions(&p, &only_hips),
            Err(BodyFrameError::NoTorso)
        );
        only_hips.set(Neck, Some(1));
        assert_eq!(
            BodyFrame::of_positions(&p, &only_hips),
            Err(BodyFrameError::NoSides)
        );
    }
}
