//! Where a result stands against its performer: on the floor, at the performer's height, on
//! the performer's path, upright. Bone directions cannot see any of it (a copy hovering a metre
//! above the floor, or lying on it, has every bone pointing the right way), and floating
//! measured against the copy reads 0 on the copy itself; these are absolute, each side against
//! its own floor.
//!
//! Heights are in **leg lengths** (thigh, shin and ankle height: its reference's
//! `leg_length`), so bodies of any size and build compare: knees bent the same angles lower the
//! hips by the same share of it. Each side's floor is its reference's (`rig::floor`: the rest
//! pose's feet, or the clip's where the clip never stands there).
//!
//! - **Ground**: per frame, the level the feet stand on (`rig::floor::Feet`) over the floor,
//!   result minus performer, over the frames where the performer stands on its floor (within
//!   `rig::floor::ON_FLOOR` of it). Positive floats, negative sinks.
//! - **Root height**: per frame, the hip joints' height over the floor less their standing
//!   height (how far the hips have dropped or risen), result minus performer, over the frames
//!   where the performer's feet are off its floor (a jump, a sit, a lift). Where the feet stand
//!   on the floor the ground says whether the body stands right, and the hips' height follows
//!   from the legs' pose: legs of other proportions bent the same angles put the hips at
//!   another share of their length (a kneeling child's hips stand higher in leg lengths than a
//!   kneeling adult's), so comparing them there would blame the body's build. Between the
//!   floor and the air (`rig::floor::ground_weight`) a frame is held to the blend of the two,
//!   as the copy places it.
//! - **Drift**: per frame, the pelvis's horizontal path from the first frame measured (the
//!   result's turned by the heading fidelity aligned there), in standing hip heights (the scale the copy
//!   gives the path), the distance between the two.
//! - **Up** (`rig::upright`): the performer's body axis against the world's up in its most
//!   upright frames (one that lies down in all of them, with a rest pose that does not stand
//!   either, was read with the wrong up axis), and the result's body in its rest pose. A
//!   result that lies down where its performer stands is fidelity's tilt.
//!
//! - **Sole** ([`sole`]): the ground again, from the skin and not the joints: per frame how
//!   much further the result's lowest skinned foot point (`ground::lowest_foot_cm`) goes
//!   under the floor its rest pose stands on than the source body's goes under its own (each
//!   in its own leg lengths), over the frames where the performer stands on its floor with its
//!   feet upright. The copy places the hips by the joints' floor and feet (`rig::floor`), as
//!   the ground measures them; the sole shares none of that, so a foot whose skin runs through
//!   the floor where the source's stands on it (a long foot or long toes turned by a short
//!   foot's push-off) shows in it, as the two views show it.
//!
//! Shares are per cent of leg length, drift's of the standing hip height; `mean`, `p95` and
//! `max` are of the absolute values.

use super::ground::lowest_foot_cm;
use crate::rig::floor::{ground_weight, ON_FLOOR};
use crate::rig::upright::Up;
use crate::rig::{BoneMap, Character, Clip};
use glam::{Quat, Vec3};
use serde::Serialize;

/// A copy floats or sinks when its ground's 95th percentile passes this (per cent of leg
/// length: about 2.5 cm on an adult).
pub const GROUND_BOUND_PCT: f32 = 3.0;
/// A copy's hips drop or rise too far when their 95th percentile passes this (per cent).
pub const ROOT_BOUND_PCT: f32 = 5.0;
/// A copy drifts off the performer's path when its 95th percentile passes this (per cent).
pub const DRIFT_BOUND_PCT: f32 = 10.0;
/// A result's skin goes through the floor when its sole's 95th percentile passes this (per
/// cent of leg length), the ground's bound.
pub const SOLE_BOUND_PCT: f32 = 3.0;
/// A skeleton lies down when its up is further than this from the world's (degrees).
pub const UP_BOUND_DEG: f32 = 5.0;

/// Mean, 95th percentile and largest of a set of absolute values (per cent).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Share {
    pub mean_pct: f32,
    pub p95_pct: f32,
    pub max_pct: f32,
    /// The mean of the signed values (per cent): above (+) or below (−) the performer.
    pub signed_mean_pct: f32,
}

impl Share {
    /// The share of `values` (fractions, signed); `None` when empty.
    pub fn of(values: &[f32]) -> Option<Share> {
        if values.is_empty() {
            return None;
        }
        let mut abs: Vec<f32> = values.iter().map(|v| v.abs() * 100.0).collect();
        abs.sort_by(f32::total_cmp);
        let n = abs.len();
        let mean = abs.iter().map(|v| *v as f64).sum::<f64>() / n as f64;
        let signed = values.iter().map(|v| *v as f64).sum::<f64>() / n as f64 * 100.0;
        Some(Share {
            mean_pct: mean as f32,
            p95_pct: abs[((n as f32 * 0.95).ceil() as usize).clamp(1, n) - 1],
            max_pct: abs[n - 1],
            signed_mean_pct: signed as f32,
        })
    }
}

/// Where a result stands against its performer.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Placement {
    /// The lowest foot over the floor, result minus performer, over the frames the performer
    /// stands on its floor; `None` without feet or without such a frame.
    pub ground: Option<Share>,
    /// How many frames the ground is measured over.
    pub on_floor_frames: usize,
    /// The hips over the floor against their standing height, result minus performer, over
    /// the frames the performer's feet are off its floor (blended with the ground's error as
    /// they leave it); `None` without hips or such a frame.
    pub root_height: Option<Share>,
    /// The hips' horizontal path from the first frame measured, result against performer;
    /// `None` without hips.
    pub drift: Option<Share>,
    /// The performer's up in its most upright frames (degrees from the world's up).
    pub performer_up: Option<Up>,
    /// The performer's rest pose is a straight body standing within [`UP_BOUND_DEG`] of the
    /// world's up: a motion that lies down in every frame is then a motion of lying down, not a
    /// file read with the wrong up axis.
    pub performer_stands_at_rest: bool,
    /// The result's body in its rest pose (degrees from the world's up).
    pub result_up: Option<Up>,
}

impl Placement {
    /// What is wrong with the placement, in words, one item per bound passed: floats, sinks,
    /// hips too high or low, drifts, lies down. Empty when it stands where the performer does.
    pub fn flags(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(g) = self.ground.filter(|g| g.p95_pct > GROUND_BOUND_PCT) {
            out.push(format!(
                "{} {:.0} % of leg length {} the floor where the performer stands on it (95th percentile {:.0} %)",
                if g.signed_mean_pct >= 0.0 { "floats" } else { "sinks" },
                g.signed_mean_pct.abs(),
                if g.signed_mean_pct >= 0.0 { "above" } else { "into" },
                g.p95_pct
            ));
        }
        if let Some(r) = self.root_height.filter(|r| r.p95_pct > ROOT_BOUND_PCT) {
            out.push(format!(
                "its hips stand {:.0} % of leg length {} the performer's, each against its standing height over the floor (95th percentile {:.0} %)",
                r.signed_mean_pct.abs(),
                if r.signed_mean_pct >= 0.0 { "higher than" } else { "lower than" },
                r.p95_pct
            ));
        }
        if let Some(d) = self.drift.filter(|d| d.p95_pct > DRIFT_BOUND_PCT) {
            out.push(format!(
                "drifts off the performer's path by {:.0} % of its hip height (95th percentile)",
                d.p95_pct
            ));
        }
        let performer_up = self.performer_up.map_or(0.0, |u| u.deg);
        if performer_up > UP_BOUND_DEG && !self.performer_stands_at_rest {
            out.push(format!(
                "lies down with the performer: the performer's body axis is {performer_up:.0}° from the world's up even in its most upright frames, and its rest pose does not stand (a Z-up file read as Y-up?)"
            ));
        }
        if let Some(u) = self.result_up.filter(|u| u.deg > UP_BOUND_DEG) {
            out.push(format!(
                "its body lies down: in its rest pose its body axis is {:.0}° from the world's up",
                u.deg
            ));
        }
        out
    }
}

/// One side's track: per frame the level its feet stand on (`rig::floor::Feet`, a foot
/// without toes on the front of its sole; empty without feet), the hip joints' position and the pelvis's (metres, world), with its floor,
/// leg length, the hip joints' standing height over the floor and the standing hip height
/// the copy scales the path by (metres).
pub struct Track<'a> {
    pub lowest_foot: &'a [f32],
    /// The same from the foot joints alone, without the balls of feet without toes (as the
    /// copy's fit holds them): what the feet say of the body's height off the floor.
    pub foot_joints: &'a [f32],
    pub hip_joints: Option<&'a [Vec3]>,
    pub pelvis: Option<&'a [Vec3]>,
    pub floor: f32,
    pub leg: f32,
    pub standing: f32,
    pub path_scale: f32,
}

/// A skinned body in a clip, for [`sole`]: its bone map and its leg length (metres).
#[derive(Clone, Copy)]
pub struct Skinned<'a> {
    pub character: &'a Character,
    pub map: &'a BoneMap,
    pub clip: &'a Clip,
    pub leg: f32,
}

impl Skinned<'_> {
    /// Per frame, the lowest skinned foot point over the one at rest, a share of the leg;
    /// `None` without feet.
    fn soles(&self) -> Option<Vec<f32>> {
        let rest = Clip::rest(&self.character.skeleton, 1, self.clip.fps, "rest");
        let rest_low = *lowest_foot_cm(self.character, self.map, &rest).first()?;
        let leg = 100.0 * self.leg.max(1e-3);
        Some(
            lowest_foot_cm(self.character, self.map, self.clip)
                .into_iter()
                .map(|low| (low - rest_low) / leg)
                .collect(),
        )
    }
}

/// The sole of `result` against the `source` body's: per frame, how much further the result's
/// lowest skinned foot point goes under its floor than the source's under its own (each over
/// its own at rest, in its own leg lengths: what the two views show; 0 where the result's stays
/// on or over it), over the frames where the performer stands on its floor with its feet
/// upright (`performer_above`: `Fidelity::performer_feet_above`, NaN elsewhere). Standing too
/// high is the ground's to see. `None` without feet on either body or without such a frame.
pub fn sole(source: Skinned, result: Skinned, performer_above: &[f32]) -> Option<Share> {
    let (s, r) = (source.soles()?, result.soles()?);
    let under = |x: f32| (-x).max(0.0);
    let errors: Vec<f32> = s
        .iter()
        .zip(&r)
        .zip(performer_above)
        .filter(|(_, a)| a.is_finite() && **a <= ON_FLOOR)
        .map(|((s, r), _)| -(under(*r) - under(*s)).max(0.0))
        .collect();
    Share::of(&errors)
}

/// The placement of `result` against `performer`; `heading` turns the result's horizontal
/// path onto the performer's (the turn fidelity aligns the two with at its first measured frame).
pub fn placement(
    performer: &Track,
    result: &Track,
    heading: Quat,
    [performer_up, performer_rest_up, result_up]: [Option<Up>; 3],
) -> Placement {
    let frames = performer.lowest_foot.len().min(result.lowest_foot.len());
    let (lp, lr) = (performer.leg.max(1e-3), result.leg.max(1e-3));
    // Per frame, the feet's and the hip joints' errors (NaN where a side lacks them).
    // On the floor the level with the balls (a rigid foot stands on the front of its sole);
    // between floor and air the joints' (off the floor a long foot's front says its length,
    // not the body's height).
    let feet_error = |f: usize, standing: bool| -> f32 {
        let (p, r) = if standing {
            (performer.lowest_foot, result.lowest_foot)
        } else {
            (performer.foot_joints, result.foot_joints)
        };
        match (p.get(f), r.get(f)) {
            (Some(p), Some(r)) => (r - result.floor) / lr - (p - performer.floor) / lp,
            _ => f32::NAN,
        }
    };
    // Without feet on either side, every frame is held to the air (as the copy holds it).
    let frames = if performer.lowest_foot.is_empty() || result.lowest_foot.is_empty() {
        0
    } else {
        frames
    };
    let hips_error = |f: usize| -> f32 {
        match (performer.hip_joints, result.hip_joints) {
            (Some(hp), Some(hr)) if f < hp.len() && f < hr.len() => {
                let r = (hr[f].y - result.floor - result.standing) / lr;
                let p = (hp[f].y - performer.floor - performer.standing) / lp;
                r - p
            }
            _ => f32::NAN,
        }
    };
    let hips_frames = match (performer.hip_joints, result.hip_joints) {
        (Some(hp), Some(hr)) => hp.len().min(hr.len()),
        _ => 0,
    };
    let mut ground = Vec::new();
    let mut root = Vec::new();
    for f in 0..frames.max(hips_frames) {
        // How far the performer's feet are off its floor (in the air without feet).
        let above = match performer.lowest_foot.get(f) {
            Some(l) if l.is_finite() => (l - performer.floor) / lp,
            _ => f32::INFINITY,
        };
        let w = ground_weight(above);
        let feet = if f < frames {
            feet_error(f, w >= 1.0)
        } else {
            f32::NAN
        };
        let hips = hips_error(f);
        // A result without feet has no ground to measure: where the performer stands on its
        // floor nothing is measured, and off it the hips alone.
        if w >= 1.0 {
            if feet.is_finite() {
                ground.push(feet);
            }
        } else if w > 0.0 && hips.is_finite() {
            // Between floor and air a result without feet has nothing to blend the hips with,
            // and the hips alone there read the legs' proportions (a kneel's hips stand higher
            // in leg lengths on short legs), not where the body stands: not measured.
            if feet.is_finite() {
                root.push(w * feet + (1.0 - w) * hips);
            }
        } else if hips.is_finite() {
            root.push(hips);
        }
    }
    let root_height = Share::of(&root);
    let drift = match (performer.pelvis, result.pelvis) {
        (Some(hp), Some(hr)) if !hp.is_empty() && !hr.is_empty() => {
            let (sp, sr) = (performer.path_scale.max(1e-3), result.path_scale.max(1e-3));
            let flat = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
            let drift: Vec<f32> = (0..hp.len().min(hr.len()))
                .map(|f| {
                    let p = flat(hp[f] - hp[0]) / sp;
                    let r = heading * flat(hr[f] - hr[0]) / sr;
                    (r - p).length()
                })
                .collect();
            Share::of(&drift)
        }
        _ => None,
    };
    Placement {
        on_floor_frames: ground.len(),
        ground: Share::of(&ground),
        root_height,
        drift,
        performer_up,
        performer_stands_at_rest: performer_rest_up.is_some_and(|u| u.deg <= UP_BOUND_DEG),
        result_up,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A side whose hips stand one leg length over its floor, its path scaled by it.
    fn track<'a>(low: &'a [f32], hips: &'a [Vec3], floor: f32, leg: f32) -> Track<'a> {
        Track {
            lowest_foot: low,
            foot_joints: low,
            hip_joints: Some(hips),
            pelvis: Some(hips),
            floor,
            leg,
            standing: leg,
            path_scale: leg,
        }
    }

    /// A result that is the performer scaled by its leg length, on its own floor, turned by
    /// the heading: every share is zero.
    #[test]
    fn a_scaled_turned_copy_on_its_own_floor_scores_zero() {
        let turn = Quat::from_rotation_y(0.7);
        let low_p = [0.0, 0.02, 0.3, 0.0];
        let hips_p = [
            Vec3::new(1.0, 0.9, 2.0),
            Vec3::new(1.2, 0.85, 2.1),
            Vec3::new(1.5, 1.2, 2.3),
            Vec3::new(1.9, 0.9, 2.2),
        ];
        // Half the size, floor at -0.4, path turned, starting elsewhere.
        let low_r: Vec<f32> = low_p.iter().map(|y| -0.4 + 0.5 * y).collect();
        let hips_r: Vec<Vec3> = hips_p
            .iter()
            .map(|h| {
                let d = turn.inverse() * Vec3::new(h.x - 1.0, 0.0, h.z - 2.0) * 0.5;
                Vec3::new(5.0 + d.x, -0.4 + 0.5 * h.y, -3.0 + d.z)
            })
            .collect();
        let p = placement(
            &track(&low_p, &hips_p, 0.0, 0.9),
            &track(&low_r, &hips_r, -0.4, 0.45),
            turn,
            [None; 3],
        );
        assert_eq!(p.on_floor_frames, 3, "frame 2 is in the air");
        for s in [p.ground, p.root_height, p.drift] {
            let s = s.unwrap();
            assert!(s.max_pct < 1e-3, "{s:?}");
        }
    }

    /// A result hovering a fixed height above its floor: ground and root height read that
    /// height in leg lengths, positive; sinking reads negative.
    #[test]
    fn a_floating_copy_reads_its_height_in_leg_lengths() {
        // On the floor for five frames, then 0.3 leg lengths up for five.
        let low_p: Vec<f32> = (0..10).map(|f| if f < 5 { 0.0 } else { 0.3 }).collect();
        let hips_p: Vec<Vec3> = low_p.iter().map(|y| Vec3::new(0.0, 1.0 + y, 0.0)).collect();
        let low_r: Vec<f32> = low_p.iter().map(|y| y + 0.5).collect();
        let hips_r: Vec<Vec3> = hips_p.iter().map(|h| *h + Vec3::Y * 0.5).collect();
        let p = placement(
            &track(&low_p, &hips_p, 0.0, 1.0),
            &track(&low_r, &hips_r, 0.0, 1.0),
            Quat::IDENTITY,
            [None; 3],
        );
        let g = p.ground.unwrap();
        assert_eq!(p.on_floor_frames, 5);
        assert!((g.p95_pct - 50.0).abs() < 1e-3 && (g.signed_mean_pct - 50.0).abs() < 1e-3);
        // The hips are measured where the feet are off the floor: the five frames up.
        let r = p.root_height.unwrap();
        assert!((r.mean_pct - 50.0).abs() < 1e-3 && (r.signed_mean_pct - 50.0).abs() < 1e-3);
        assert_eq!(p.drift.unwrap().max_pct, 0.0);
        let sunk: Vec<f32> = low_p.iter().map(|y| y - 0.1).collect();
        let p = placement(
            &track(&low_p, &hips_p, 0.0, 1.0),
            &track(&sunk, &hips_p, 0.0, 1.0),
            Quat::IDENTITY,
            [None; 3],
        );
        assert!((p.ground.unwrap().signed_mean_pct + 10.0).abs() < 1e-3);
    }

    /// A result walking the other way drifts by twice the distance walked.
    #[test]
    fn a_path_turned_the_wrong_way_drifts() {
        let low = [0.0f32; 3];
        let hips_p = [
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, 2.0),
        ];
        let hips_r = [
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, -2.0),
        ];
        let p = placement(
            &track(&low, &hips_p, 0.0, 1.0),
            &track(&low, &hips_r, 0.0, 1.0),
            Quat::IDENTITY,
            [None; 3],
        );
        let d = p.drift.unwrap();
        assert!((d.max_pct - 400.0).abs() < 1e-3, "{d:?}");
        // Turned by the heading, the same path does not drift.
        let p = placement(
            &track(&low, &hips_p, 0.0, 1.0),
            &track(&low, &hips_r, 0.0, 1.0),
            Quat::from_rotation_y(std::f32::consts::PI),
            [None; 3],
        );
        assert!(p.drift.unwrap().max_pct < 1e-3);
    }

    #[test]
    fn share_of_known_values() {
        let s = Share::of(&[0.01, -0.02, 0.03, -0.04]).unwrap();
        assert!((s.mean_pct - 2.5).abs() < 1e-4);
        assert!((s.max_pct - 4.0).abs() < 1e-4);
        assert!((s.signed_mean_pct + 0.5).abs() < 1e-4);
        assert_eq!(Share::of(&[]), None);
    }
}
