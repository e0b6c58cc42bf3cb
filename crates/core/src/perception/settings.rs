//! Every knob of perception, with the paper's defaults (METHOD.md §3, §4). Serialisable so an
//! artist's choice can be saved beside a project.

use crate::rig::ProfileBone;
use serde::{Deserialize, Serialize};

/// A body part: the unit pair selection works in (METHOD.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum BodyPart {
    LeftArm,
    RightArm,
    LeftLeg,
    RightLeg,
    /// Hips, spine, chest, upper chest.
    Torso,
    /// Neck and head.
    Head,
}

impl BodyPart {
    pub const ALL: [BodyPart; 6] = [
        BodyPart::LeftArm,
        BodyPart::RightArm,
        BodyPart::LeftLeg,
        BodyPart::RightLeg,
        BodyPart::Torso,
        BodyPart::Head,
    ];

    /// The part a profile bone belongs to; shoulders and toes carry no sensors and belong to
    /// none.
    pub fn of(bone: ProfileBone) -> Option<BodyPart> {
        use ProfileBone::*;
        Some(match bone {
            LeftUpperArm | LeftForearm | LeftHand => BodyPart::LeftArm,
            RightUpperArm | RightForearm | RightHand => BodyPart::RightArm,
            LeftThigh | LeftShin | LeftFoot => BodyPart::LeftLeg,
            RightThigh | RightShin | RightFoot => BodyPart::RightLeg,
            Hips | Spine | Chest | UpperChest => BodyPart::Torso,
            Neck | Head => BodyPart::Head,
            LeftShoulder | RightShoulder | LeftToe | RightToe => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            BodyPart::LeftArm => "left_arm",
            BodyPart::RightArm => "right_arm",
            BodyPart::LeftLeg => "left_leg",
            BodyPart::RightLeg => "right_leg",
            BodyPart::Torso => "torso",
            BodyPart::Head => "head",
        }
    }
}

/// Where sensors go: which bones, and how densely (METHOD.md §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSettings {
    /// The bones that carry sensors, in sensor order. Default: the paper's 18 body bones — all
    /// profile bones except the shoulders (their skin is the upper chest's and the upper
    /// arm's) and the toes (too short for rings of rays).
    pub bones: Vec<ProfileBone>,
    /// Values of `l` along each bone: `l = (k + 0.5) / l_count`.
    pub l_count: u32,
    /// Values of `φ` around each bone: `φ = 2π k / phi_count`.
    pub phi_count: u32,
    /// Crown sensors on the head (0: none): one ray from the middle of the head along its
    /// axis, and `crown − 1` around it tilted 50° from the axis, after every ring sensor. The
    /// rings' rays are all perpendicular to the neck→head axis, so without these nothing
    /// covers the top of the head, and a hand coming down onto it is not seen.
    pub crown: u32,
}

impl SensorSettings {
    /// The paper's 18 bones.
    pub fn paper_bones() -> Vec<ProfileBone> {
        ProfileBone::ALL
            .iter()
            .copied()
            .filter(|b| BodyPart::of(*b).is_some())
            .collect()
    }

    /// Sensors per bone (in `usize`: the `u32` product could wrap).
    pub fn per_bone(&self) -> usize {
        self.l_count as usize * self.phi_count as usize
    }
}

impl Default for SensorSettings {
    fn default() -> Self {
        SensorSettings {
            bones: SensorSettings::paper_bones(),
            l_count: 4,
            phi_count: 4,
            crown: 7,
        }
    }
}

/// One part group: sensors on `observer` observe the sensors on each of `targets`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartGroup {
    pub observer: BodyPart,
    pub targets: Vec<BodyPart>,
}

/// Which sensor pairs the DMI field observes (METHOD.md §4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairSettings {
    /// Part groups (paper default: each arm observes the other arm, the head and the torso;
    /// each leg the other leg and the torso).
    pub groups: Vec<PartGroup>,
    /// `L`: targets per observation sensor **per target part** (paper: 20).
    pub targets_per_part: u32,
    /// Share of the `L` targets that are the nearest (the rest are the farthest); paper: 0.5.
    pub nearest_share: f32,
}

impl PairSettings {
    pub fn paper_groups() -> Vec<PartGroup> {
        use BodyPart::*;
        let g = |observer, targets: &[BodyPart]| PartGroup {
            observer,
            targets: targets.to_vec(),
        };
        vec![
            g(LeftArm, &[RightArm, Head, Torso]),
            g(RightArm, &[LeftArm, Head, Torso]),
            g(LeftLeg, &[RightLeg, Torso]),
            g(RightLeg, &[LeftLeg, Torso]),
        ]
    }

    /// How many of the `available` targets of one part are taken as nearest and as farthest.
    pub fn split(&self, available: usize) -> (usize, usize) {
        let l = (self.targets_per_part as usize).min(available);
        let share = self.nearest_share.clamp(0.0, 1.0);
        let near = ((self.targets_per_part as f32 * share).round() as usize).min(l);
        (near, l - near)
    }
}

impl Default for PairSettings {
    fn default() -> Self {
        PairSettings {
            groups: PairSettings::paper_groups(),
            targets_per_part: 20,
            nearest_share: 0.5,
        }
    }
}

/// Every perception knob. Unknown fields are refused (a misspelt field would otherwise be
/// ignored); the ranges are checked by `validate` (`retarget::settings_check`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionSettings {
    pub sensors: SensorSettings,
    pub pairs: PairSettings,
    /// A source pair counts as touching when its sensors are closer than this many arm
    /// diameters (the paper's contact measure uses one arm diameter; METHOD.md §6).
    pub contact_radius_arm_diameters: f32,
}

impl Default for PerceptionSettings {
    fn default() -> Self {
        PerceptionSettings {
            sensors: SensorSettings::default(),
            pairs: PairSettings::default(),
            contact_radius_arm_diameters: 1.0,
        }
    }
}
