//! The dense mesh interaction (DMI) field (METHOD.md §4): for each sensor pair `(i, j)` and
//! frame, `d = t_iᵀ (p_j − p_i)`, the position of sensor `j` in the frame of sensor `i`
//! (tangent, bitangent, normal components). It is unchanged by moving or turning the whole
//! character, and says in front of / beside / behind this spot of skin.

use super::pairs::{Pair, PairSet};
use super::sensors::PosedSensors;
use glam::{Mat3, Vec3};
use rayon::prelude::*;

/// The DMI vectors of every pair at every frame, flat `frame * pair_count + pair`.
#[derive(Clone, Debug, Default)]
pub struct DmiField {
    pub frame_count: usize,
    pub pair_count: usize,
    pub values: Vec<Vec3>,
}

impl DmiField {
    pub fn at(&self, frame: usize) -> &[Vec3] {
        &self.values[frame * self.pair_count..(frame + 1) * self.pair_count]
    }
}

/// One pair's vector: `frame_iᵀ (p_j − p_i)` (frame columns `[tangent, bitangent, normal]`).
#[inline]
pub fn dmi_vector(p_i: Vec3, frame_i: &Mat3, p_j: Vec3) -> Vec3 {
    frame_i.transpose() * (p_j - p_i)
}

/// The vectors of one frame: `positions` and `frames` of every sensor at that frame, `out`
/// one entry per pair. No allocation.
pub fn dmi_frame_into(positions: &[Vec3], frames: &[Mat3], pairs: &[Pair], out: &mut [Vec3]) {
    for (o, p) in out.iter_mut().zip(pairs) {
        let (i, j) = (p.i as usize, p.j as usize);
        *o = dmi_vector(positions[i], &frames[i], positions[j]);
    }
}

/// The field over every frame of `posed` (frames in parallel).
pub fn dmi_field(posed: &PosedSensors, pairs: &PairSet) -> DmiField {
    let np = pairs.pairs.len();
    let nf = posed.frame_count;
    let mut values = vec![Vec3::ZERO; np * nf];
    if np > 0 {
        values.par_chunks_mut(np).enumerate().for_each(|(f, out)| {
            dmi_frame_into(posed.positions_at(f), posed.frames_at(f), &pairs.pairs, out);
        });
    }
    DmiField {
        frame_count: nf,
        pair_count: np,
        values,
    }
}
