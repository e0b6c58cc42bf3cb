//! The measures of METHOD.md §6 for the source, the copy and the solved motion, as the CLI's
//! reports and the editor's strip show them.

use crate::perception::measures::contact::{arm_radius, contact_error};
use crate::perception::measures::fidelity::{fidelity, Fidelity, Performance};
use crate::perception::measures::ground::{
    foot_skating, lowest_foot_cm, planted_feet, Floor, PlantRule,
};
use crate::perception::measures::penetration::ArmParts;
use crate::perception::measures::pose::{jitter, pose_change_deg};
use crate::perception::pairs::PairSet;
use crate::perception::sensors::{PosedSensors, SensorSet};
use crate::perception::BodyPart;
use crate::rig::{BoneMap, Character, Clip, ProfileBone};
use serde::Serialize;

/// One motion's measures. `None` where a measure does not apply (the source has no contact
/// error against itself and no pose change from the copy).
#[derive(Clone, Debug, Serialize)]
pub struct Measures {
    pub penetration_pct: f32,
    pub contact_error: Option<f32>,
    pub pose_change_deg: Option<f32>,
    /// Mean joint acceleration (m/s²).
    pub jitter: f32,
    /// Mean horizontal speed (cm/s) of the feet over the frames where the source's feet are
    /// planted (`None` when none is).
    pub foot_skating_cm_s: Option<f32>,
    /// The lowest foot point's height over frames, and for a target motion its floating and
    /// sinking against the copy's (0 for the copy itself; `None` without feet).
    pub floor: Option<Floor>,
    /// How faithfully this motion follows the performer, bone by bone (`None` for the source
    /// when it plays its own animation: it is the performer).
    pub fidelity: Option<Fidelity>,
    pub per_frame: PerFrame,
}

#[derive(Clone, Debug, Serialize)]
pub struct PerFrame {
    pub penetration_pct: Vec<f32>,
    pub contact_error: Option<Vec<f32>>,
    /// Mean bone direction error against the performer (degrees).
    pub fidelity_deg: Option<Vec<f32>>,
    /// Height of the lowest foot point (cm).
    pub lowest_foot_cm: Vec<f32>,
}

/// The pairs the contact error counts: a hand sensor observing the torso, the head or the
/// other arm (the paper counts hand–body; a clap is hand–hand).
pub fn contact_pairs(sensors: &SensorSet, pairs: &PairSet) -> Vec<(u32, u32)> {
    pairs
        .pairs
        .iter()
        .filter(|p| {
            let hand = matches!(
                sensors.sensors[p.i as usize].bone,
                ProfileBone::LeftHand | ProfileBone::RightHand
            );
            let other = matches!(
                (p.observer_part, p.target_part),
                (_, BodyPart::Torso)
                    | (_, BodyPart::Head)
                    | (BodyPart::LeftArm, BodyPart::RightArm)
                    | (BodyPart::RightArm, BodyPart::LeftArm)
            );
            hand && other
        })
        .map(|p| (p.i, p.j))
        .collect()
}

/// What measuring needs of the source side, computed once.
pub struct SourceSide<'a> {
    pub character: &'a Character,
    pub map: &'a BoneMap,
    pub clip: &'a Clip,
    pub posed: &'a PosedSensors,
    pub radius: f32,
    /// Per frame, whether the source's left and right feet are planted ([`planted_feet`] with
    /// the default [`PlantRule`]).
    pub planted: Vec<[bool; 2]>,
}

impl SourceSide<'_> {
    /// The feet the source plants, for [`SourceSide::planted`].
    pub fn planted_of(character: &Character, map: &BoneMap, clip: &Clip) -> Vec<[bool; 2]> {
        planted_feet(character, map, clip, PlantRule::default())
    }
}

/// The source's own measures; `parts` is the source's [`ArmParts`].
pub fn measure_source(src: &SourceSide, parts: &ArmParts) -> Measures {
    let pen = parts.clip(src.character, src.clip);
    let lowest = lowest_foot_cm(src.character, src.map, src.clip);
    Measures {
        penetration_pct: pen.clip_pct,
        contact_error: None,
        pose_change_deg: None,
        jitter: jitter(&src.character.skeleton, src.map, src.clip),
        foot_skating_cm_s: foot_skating(src.character, src.map, src.clip, &src.planted),
        floor: Floor::of(&lowest, None),
        fidelity: None,
        per_frame: PerFrame {
            penetration_pct: pen.per_frame_pct,
            contact_error: None,
            fidelity_deg: None,
            lowest_foot_cm: lowest,
        },
    }
}

/// A target motion's measures against the source (`copy` is the reference for pose change);
/// `parts` is the target's [`ArmParts`], built once for all its clips.
#[allow(clippy::too_many_arguments)]
pub fn measure_target(
    src: &SourceSide,
    target: &Character,
    target_map: &BoneMap,
    parts: &ArmParts,
    target_sensors: &SensorSet,
    clip: &Clip,
    copy: &Clip,
    hand_pairs: &[(u32, u32)],
) -> Measures {
    let pen = parts.clip(target, clip);
    let posed = target_sensors.posed_clip(target, clip);
    let frames = clip.frame_count().min(src.posed.frame_count);
    let s = target_sensors.len();
    let r_tgt = arm_radius(target, target_map);
    let per_frame_contact: Vec<f32> = (0..frames)
        .map(|f| {
            contact_error(
                &src.posed.positions[f * s..(f + 1) * s],
                &posed.positions[f * s..(f + 1) * s],
                1,
                s,
                hand_pairs,
                src.radius,
                r_tgt,
            )
        })
        .collect();
    let lowest = lowest_foot_cm(target, target_map, clip);
    let copy_lowest = lowest_foot_cm(target, target_map, copy);
    let total = contact_error(
        &src.posed.positions,
        &posed.positions,
        frames,
        s,
        hand_pairs,
        src.radius,
        r_tgt,
    );
    Measures {
        penetration_pct: pen.clip_pct,
        contact_error: Some(total),
        pose_change_deg: Some(pose_change_deg(&target.skeleton, target_map, copy, clip)),
        jitter: jitter(&target.skeleton, target_map, clip),
        foot_skating_cm_s: foot_skating(target, target_map, clip, &src.planted),
        floor: Floor::of(&lowest, Some(&copy_lowest)),
        fidelity: None,
        per_frame: PerFrame {
            penetration_pct: pen.per_frame_pct,
            contact_error: Some(per_frame_contact),
            fidelity_deg: None,
            lowest_foot_cm: lowest,
        },
    }
}

impl Measures {
    /// These measures with the fidelity of `result` to `performer` filled in.
    pub fn with_fidelity(mut self, performer: &Performance, result: &Performance) -> Measures {
        self.fidelity = fidelity(performer, result);
        self.per_frame.fidelity_deg = self.fidelity.as_ref().map(|f| f.per_frame_deg.clone());
        self
    }
}

/// Over this mean direction error (degrees) a motion does not follow its performer: the
/// CLI and the editor warn.
pub const FIDELITY_WARN_DEG: f32 = 5.0;

/// A warning, when a motion departs from its performer (mean over [`FIDELITY_WARN_DEG`]) or
/// wrings a limb: "departs from the performer by 6.1° on average (worst: left_hand, …)".
pub fn fidelity_warning(f: &Fidelity) -> Option<String> {
    let mut parts = Vec::new();
    if f.mean_deg > FIDELITY_WARN_DEG {
        parts.push(format!(
            "departs from the performer by {:.1}° on average (worst: {})",
            f.mean_deg,
            f.worst.join(", ")
        ));
    }
    if !f.wrung.is_empty() {
        parts.push(format!(
            "wrings {} (turned over {:.0}° about the bone from the performer)",
            f.wrung.join(", "),
            crate::perception::measures::fidelity::WRUNG_DEG
        ));
    }
    (!parts.is_empty()).then(|| parts.join("; "))
}
