//! The contact heatmap: how strongly each sensor touches another in one frame of the DMI field,
//! and that strength spread from the sensors onto the skin's vertices (what the editor paints).
//!
//! A pair's DMI vector `d_ij` is `p_j − p_i` in `i`'s frame, so `|d_ij|` is the pair's distance
//! (metres). A pair touches with strength [`contact_falloff`]`(|d_ij|, r)`: 1 at zero distance,
//! 0 at the contact radius `r` and beyond. A sensor's strength is the strongest of its pairs,
//! as observer or as target.

use super::pairs::PairSet;
use super::sensors::SensorSet;
use crate::rig::{BoneMap, Character, ProfileBone};
use glam::Vec3;

/// Contact strength of a pair `d` metres apart with contact radius `r` (m): `(1 − (d/r)²)²`
/// inside the radius, 0 outside; smooth at both ends.
pub fn contact_falloff(d: f32, r: f32) -> f32 {
    if !(r > 0.0) || !(d < r) {
        return 0.0;
    }
    let x = d / r;
    let s = 1.0 - x * x;
    s * s
}

/// Per sensor, the strongest contact among its pairs in one frame: `d` holds the frame's DMI
/// vectors, one per pair of `pairs`, in the same order. `out` holds one value per sensor
/// (sensors in no pair get 0).
pub fn sensor_contact_into(pairs: &PairSet, d: &[Vec3], radius: f32, out: &mut [f32]) {
    out.fill(0.0);
    for (p, v) in pairs.pairs.iter().zip(d) {
        let s = contact_falloff(v.length(), radius);
        let (i, j) = (p.i as usize, p.j as usize);
        if i < out.len() && out[i] < s {
            out[i] = s;
        }
        if j < out.len() && out[j] < s {
            out[j] = s;
        }
    }
}

/// How many sensors feed one vertex.
const SPREAD_K: usize = 3;

/// Weights that carry per-sensor values onto every vertex of a character (all meshes, in mesh
/// order), fixed at the rest pose: each vertex takes its [`SPREAD_K`] nearest valid sensors of
/// its own body part, weighted by a Gaussian of the rest distance over the sensor's spacing.
#[derive(Clone, Debug)]
pub struct SkinSpread {
    /// Per vertex: `(sensor, weight)`; unused slots have weight 0.
    taps: Vec<[(u32, f32); SPREAD_K]>,
}

impl SkinSpread {
    /// Spread weights of `sensors` (built on `character`) over its vertices; `map` tells each
    /// vertex's body part through its dominant joint (or that joint's nearest mapped ancestor).
    pub fn new(character: &Character, map: &BoneMap, sensors: &SensorSet) -> SkinSpread {
        let sk = &character.skeleton;
        let per_joint = map.bone_per_joint(sk);
        // The body part of every joint: its own bone's, or its nearest mapped ancestor's.
        let part_of_joint: Vec<Option<super::BodyPart>> = (0..sk.len())
            .map(|j| {
                let mut k = Some(j);
                while let Some(i) = k {
                    if let Some(b) = per_joint[i] {
                        return super::BodyPart::of(b).or_else(|| shoulder_or_toe_part(b));
                    }
                    k = sk.parents[i];
                }
                None
            })
            .collect();
        let valid: Vec<(u32, Vec3, super::BodyPart)> = sensors
            .sensors
            .iter()
            .enumerate()
            .filter(|(_, s)| s.valid)
            .filter_map(|(k, s)| Some((k as u32, s.rest_position, super::BodyPart::of(s.bone)?)))
            .collect();
        // Each sensor's spacing: the distance to its nearest valid neighbour, within limits.
        let spacing: Vec<f32> = valid
            .iter()
            .map(|(k, p, _)| {
                valid
                    .iter()
                    .filter(|(k2, _, _)| k2 != k)
                    .map(|(_, q, _)| p.distance(*q))
                    .fold(f32::INFINITY, f32::min)
                    .clamp(0.01, 0.12)
            })
            .collect();
        let mut taps = Vec::with_capacity(character.vertex_count());
        for mesh in &character.meshes {
            for (v, p) in mesh.positions.iter().enumerate() {
                let part = (v < mesh.joints.len())
                    .then(|| part_of_joint.get(mesh.dominant_joint(v)).copied().flatten())
                    .flatten();
                let mut best = [(u32::MAX, f32::INFINITY, 0usize); SPREAD_K];
                for (n, (k, q, sp)) in valid.iter().enumerate() {
                    if part.is_some_and(|pt| pt != *sp) {
                        continue;
                    }
                    let d = p.distance(*q);
                    if d < best[SPREAD_K - 1].1 {
                        best[SPREAD_K - 1] = (*k, d, n);
                        best.sort_by(|a, b| a.1.total_cmp(&b.1));
                    }
                }
                let mut tap = [(0u32, 0f32); SPREAD_K];
                for (slot, (k, d, n)) in tap.iter_mut().zip(best) {
                    if k != u32::MAX {
                        let x = d / spacing[n];
                        *slot = (k, (-x * x).exp());
                    }
                }
                taps.push(tap);
            }
        }
        SkinSpread { taps }
    }

    pub fn vertex_count(&self) -> usize {
        self.taps.len()
    }

    /// Per-vertex values from per-sensor `values`: the weighted mean of the taps, faded where
    /// the taps' total weight is below 1 (far from every sensor). No allocation.
    pub fn spread_into(&self, values: &[f32], out: &mut [f32]) {
        for (o, tap) in out.iter_mut().zip(&self.taps) {
            let mut sum = 0.0;
            let mut wsum = 0.0;
            for &(k, w) in tap {
                if w > 0.0 {
                    sum += w * values.get(k as usize).copied().unwrap_or(0.0);
                    wsum += w;
                }
            }
            *o = if wsum > 1.0 { sum / wsum } else { sum };
        }
    }
}

/// Shoulders and toes carry no sensors; their skin belongs with the arm or the leg.
fn shoulder_or_toe_part(b: ProfileBone) -> Option<super::BodyPart> {
    use super::BodyPart;
    Some(match b {
        ProfileBone::LeftShoulder => BodyPart::LeftArm,
        ProfileBone::RightShoulder => BodyPart::RightArm,
        ProfileBone::LeftToe => BodyPart::LeftLeg,
        ProfileBone::RightToe => BodyPart::RightLeg,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::pairs::Pair;
    use crate::perception::BodyPart;

    #[test]
    fn falloff_is_one_at_touch_and_zero_at_the_radius() {
        assert_eq!(contact_falloff(0.0, 0.1), 1.0);
        assert_eq!(contact_falloff(0.1, 0.1), 0.0);
        assert_eq!(contact_falloff(0.5, 0.1), 0.0);
        // (1 − 0.25)² at half the radius.
        assert!((contact_falloff(0.05, 0.1) - 0.5625).abs() < 1e-6);
        assert_eq!(contact_falloff(0.0, 0.0), 0.0);
        assert_eq!(contact_falloff(f32::NAN, 0.1), 0.0);
    }

    fn pair(i: u32, j: u32) -> Pair {
        Pair {
            i,
            j,
            observer_part: BodyPart::LeftArm,
            target_part: BodyPart::Torso,
            nearest: true,
            source_min_distance: 0.0,
        }
    }

    #[test]
    fn a_sensor_takes_its_strongest_pair_from_either_end() {
        let pairs = PairSet {
            pairs: vec![pair(0, 1), pair(0, 2), pair(3, 1)],
        };
        let d = [
            Vec3::new(0.0, 0.05, 0.0), // 0–1 at half the radius: 0.5625
            Vec3::new(0.0, 0.0, 0.2),  // 0–2 beyond: 0
            Vec3::new(0.0, 0.0, 0.0),  // 3–1 touching: 1
        ];
        let mut out = [9.0; 5];
        sensor_contact_into(&pairs, &d, 0.1, &mut out);
        assert!((out[0] - 0.5625).abs() < 1e-6);
        assert_eq!(out[1], 1.0);
        assert_eq!(out[2], 0.0);
        assert_eq!(out[3], 1.0);
        assert_eq!(out[4], 0.0, "a sensor in no pair is cleared");
    }

    #[test]
    fn spread_follows_the_nearest_sensor_and_fades_far_away() {
        let spread = SkinSpread {
            taps: vec![
                [(0, 1.0), (1, 0.0), (0, 0.0)],
                [(0, 1.0), (1, 1.0), (0, 0.0)],
                [(1, 0.25), (0, 0.0), (0, 0.0)],
            ],
        };
        let mut out = [0.0; 3];
        spread.spread_into(&[1.0, 0.0], &mut out);
        assert_eq!(out, [1.0, 0.5, 0.0]);
        spread.spread_into(&[0.0, 1.0], &mut out);
        assert_eq!(out, [0.0, 0.5, 0.25]);
    }
}
