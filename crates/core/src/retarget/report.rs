//! The measures of METHOD.md §6 for the source, the copy and the solved motion, as the CLI's
//! reports and the editor's strip show them.

use crate::perception::measures::contact::{arm_radius, contact_error_terms};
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
use glam::Vec3;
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
    /// The source's sensors, posed by the measures a chunk of frames at a time…
    pub sensors: &'a SensorSet,
    /// … unless already posed for the whole clip.
    pub posed: Option<&'a PosedSensors>,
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

/// Frames posed at a time by the measures: the sensors of a long take are never all posed at
/// once (about 14 KB per frame at the paper's density).
pub const POSE_CHUNK_FRAMES: usize = 256;

/// Each frame's contact error of target `clip` against the source, and the clip's sums (as
/// [`contact_error_sums`](crate::perception::measures::contact::contact_error_sums)): the
/// source's posed sensors where `src` holds them for the whole clip, else both sides posed
/// [`POSE_CHUNK_FRAMES`] at a time.
pub fn contact_per_frame(
    src: &SourceSide,
    target: &Character,
    target_sensors: &SensorSet,
    clip: &Clip,
    hand_pairs: &[(u32, u32)],
    r_tgt: f32,
) -> (Vec<f32>, (f64, usize)) {
    let (frame_sums, total) =
        contact_sums_per_frame(src, target, target_sensors, clip, hand_pairs, r_tgt);
    let per_frame = frame_sums
        .iter()
        .map(|&(fs, fc)| {
            if fc == 0 {
                0.0
            } else {
                (fs / fc as f64) as f32
            }
        })
        .collect();
    (per_frame, total)
}

/// Each frame's contact error sum and count, and the clip's (as
/// [`contact_error_sums`](crate::perception::measures::contact::contact_error_sums)), posed
/// as [`contact_per_frame`] poses them.
pub fn contact_sums_per_frame(
    src: &SourceSide,
    target: &Character,
    target_sensors: &SensorSet,
    clip: &Clip,
    hand_pairs: &[(u32, u32)],
    r_tgt: f32,
) -> (Vec<(f64, usize)>, (f64, usize)) {
    let frames = clip.frame_count().min(src.clip.frame_count());
    let s = target_sensors.len();
    let mut frame_sums = vec![(0.0f64, 0usize); frames];
    let (mut sum, mut count) = (0.0f64, 0usize);
    for a in (0..frames).step_by(POSE_CHUNK_FRAMES) {
        let b = (a + POSE_CHUNK_FRAMES).min(frames);
        let tgt = target_sensors.posed_clip(target, &clip.window(a..b));
        let own;
        let src_pos: &[Vec3] = match src.posed {
            Some(p) if p.frame_count >= frames => &p.positions[a * s..b * s],
            _ => {
                own = src
                    .sensors
                    .posed_clip(src.character, &src.clip.window(a..b));
                &own.positions
            }
        };
        // Every term added to the clip's sum in frame then pair order, as one pass over the
        // whole clip would (the same total to the last bit).
        let chunk = &mut frame_sums[a..b];
        contact_error_terms(
            src_pos,
            &tgt.positions,
            b - a,
            s,
            hand_pairs,
            src.radius,
            r_tgt,
            |f, e| {
                chunk[f].0 += e;
                chunk[f].1 += 1;
                sum += e;
                count += 1;
            },
        );
    }
    (frame_sums, (sum, count))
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
    let r_tgt = arm_radius(target, target_map);
    let (per_frame_contact, (sum, count)) =
        contact_per_frame(src, target, target_sensors, clip, hand_pairs, r_tgt);
    let total = if count == 0 {
        0.0
    } else {
        (sum / count as f64) as f32
    };
    let lowest = lowest_foot_cm(target, target_map, clip);
    let copy_lowest = lowest_foot_cm(target, target_map, copy);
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

/// A warning, when a motion departs from its performer (mean over [`FIDELITY_WARN_DEG`]),
/// wrings a limb, or stands elsewhere than the performer (floats, sinks, drifts, lies down:
/// [`Placement::flags`](crate::perception::measures::placement::Placement::flags)):
/// "departs from the performer by 6.1° on average (worst: left_hand, …)".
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
    parts.extend(f.stance_flags());
    (!parts.is_empty()).then(|| parts.join("; "))
}
