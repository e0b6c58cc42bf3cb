//! Contact error (METHOD.md §6) on plain sensor positions, and the arm radius that normalises it.

use crate::rig::{BoneMap, Character, ProfileBone};
use glam::Vec3;

/// Contact error between a source motion and a target motion.
///
/// `src_pos` and `tgt_pos` hold sensor positions indexed `frame * sensors + sensor`; `pairs` are
/// `(hand sensor, other sensor)` (the other on the body or on the other arm). A pair counts in a
/// frame when it is closer in the source than the source's arm diameter (`|d_src| < 2 R_src`).
/// Its error is `(|d_src|/R_src − |d_tgt|/R_tgt)²` when the target pair is farther apart than the
/// source's in normalised units (`|d_tgt|/R_tgt > |d_src|/R_src`), else 0 (coming closer is not
/// a lost contact; penetration measures going through). The result is the mean over the counted
/// (pair, frame) entries, 0 when none counts.
///
/// `|d|` is the length of the pair's offset, which is the same in the sensor's frame and in the
/// world, so plain positions are enough.
pub fn contact_error(
    src_pos: &[Vec3],
    tgt_pos: &[Vec3],
    frames: usize,
    sensors: usize,
    pairs: &[(u32, u32)],
    r_src: f32,
    r_tgt: f32,
) -> f32 {
    let (sum, count) = contact_error_sums(src_pos, tgt_pos, frames, sensors, pairs, r_src, r_tgt);
    if count == 0 {
        0.0
    } else {
        (sum / count as f64) as f32
    }
}

/// The sum of the errors and the number of counted (pair, frame) entries that
/// [`contact_error`] divides: per frame sums add up to the clip's.
pub fn contact_error_sums(
    src_pos: &[Vec3],
    tgt_pos: &[Vec3],
    frames: usize,
    sensors: usize,
    pairs: &[(u32, u32)],
    r_src: f32,
    r_tgt: f32,
) -> (f64, usize) {
    let mut sum = 0.0f64;
    let mut count = 0usize;
    contact_error_terms(
        src_pos,
        tgt_pos,
        frames,
        sensors,
        pairs,
        r_src,
        r_tgt,
        |_, e| {
            count += 1;
            sum += e;
        },
    );
    (sum, count)
}

/// Every counted (pair, frame) entry of [`contact_error`], in frame then pair order:
/// `visit(frame, error)` (0 where the target pair is no farther apart than the source's).
#[allow(clippy::too_many_arguments)]
pub fn contact_error_terms(
    src_pos: &[Vec3],
    tgt_pos: &[Vec3],
    frames: usize,
    sensors: usize,
    pairs: &[(u32, u32)],
    r_src: f32,
    r_tgt: f32,
    mut visit: impl FnMut(usize, f64),
) {
    assert!(
        src_pos.len() >= frames * sensors && tgt_pos.len() >= frames * sensors,
        "sensor arrays shorter than frames × sensors"
    );
    if !(r_src > 0.0 && r_tgt > 0.0) {
        return;
    }
    for f in 0..frames {
        let s = &src_pos[f * sensors..(f + 1) * sensors];
        let t = &tgt_pos[f * sensors..(f + 1) * sensors];
        for &(i, j) in pairs {
            let (i, j) = (i as usize, j as usize);
            let ds = s[i].distance(s[j]);
            if !(ds < 2.0 * r_src) {
                continue;
            }
            let ns = ds / r_src;
            let nt = t[i].distance(t[j]) / r_tgt;
            visit(
                f,
                if nt > ns {
                    ((ns - nt) as f64).powi(2)
                } else {
                    0.0
                },
            );
        }
    }
}

/// The arm radius of a character (metres): the mean distance of the forearm vertices to the
/// forearm bone axis (forearm joint to hand joint) at rest, over both arms. Forearm vertices are
/// those whose dominant joint maps to a forearm (twist joints included); only those whose
/// projection falls on the bone segment count. Without a mesh or forearm vertices it falls back
/// to 2.5% of the character's height (4.3 cm for a 1.73 m adult).
pub fn arm_radius(character: &Character, map: &BoneMap) -> f32 {
    let sk = &character.skeleton;
    let bone_of = map.bone_per_joint(sk);
    let mut sum = 0.0f64;
    let mut n = 0usize;
    for (fore, hand) in [
        (ProfileBone::LeftForearm, ProfileBone::LeftHand),
        (ProfileBone::RightForearm, ProfileBone::RightHand),
    ] {
        let (Some(jf), Some(jh)) = (map.get(fore), map.get(hand)) else {
            continue;
        };
        let a = sk.rest_position(jf);
        let axis = sk.rest_position(jh) - a;
        let len2 = axis.length_squared();
        if !(len2 > 1e-12) {
            continue;
        }
        for m in &character.meshes {
            if m.joints.len() != m.positions.len() {
                continue;
            }
            for (v, p) in m.positions.iter().enumerate() {
                if bone_of.get(m.dominant_joint(v)).copied().flatten() != Some(fore) {
                    continue;
                }
                let t = (*p - a).dot(axis) / len2;
                if !(0.0..=1.0).contains(&t) {
                    continue;
                }
                sum += (*p - (a + axis * t)).length() as f64;
                n += 1;
            }
        }
    }
    if n > 0 {
        (sum / n as f64) as f32
    } else {
        0.025 * character.height().max(1e-3)
    }
}
