//! Pair selection (METHOD.md §4): which sensor pairs the DMI field observes, so it stays
//! `O(S)` instead of `O(S²)`.
//!
//! For each part group, each valid sensor `i` on the observer part, and each target part of
//! the group, `L` targets `j` on that part: `round(L · nearest_share)` of the **nearest** and
//! the rest the **farthest**, measured on the source motion:
//! - "nearest" ranks by the *minimum* distance over the clip's frames, so a pair that touches
//!   at any moment (a clap, a hand on the hip) is kept even if it is far apart most of the time;
//! - "farthest" ranks by the *mean* distance over the clip (a steady sense of where the far
//!   side of the body is, not one extreme frame), among the targets not already taken as
//!   nearest.
//!
//! Ties go to the lower sensor index; the result is deterministic. Pairs invalid on either
//! body are dropped (fewer than `L` targets then remain where a part runs short).

use super::sensors::{PosedSensors, SensorSet};
pub use super::settings::BodyPart;
use super::settings::PairSettings;
use glam::Vec3;
use rayon::prelude::*;

/// One observed pair: sensor `j` seen from sensor `i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    pub observer_part: BodyPart,
    pub target_part: BodyPart,
    /// Chosen as one of the nearest (else one of the farthest).
    pub nearest: bool,
    /// Smallest distance of the pair over the source clip (metres).
    pub source_min_distance: f32,
}

/// The observed pairs, in order: group, observer sensor, target part, nearest then farthest.
#[derive(Clone, Debug, Default)]
pub struct PairSet {
    pub pairs: Vec<Pair>,
}

impl PairSet {
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
}

/// Pairs for `source` sensors posed through the source clip (`posed`); `target_valid` is the
/// target character's valid mask (same sensor indices), or `None` for the source alone.
pub fn select_pairs(
    source: &SensorSet,
    posed: &PosedSensors,
    target_valid: Option<&[bool]>,
    settings: &PairSettings,
) -> PairSet {
    let (parts, valid) = parts_and_valid(source, target_valid);
    select_pairs_from(
        &parts,
        &valid,
        &posed.positions,
        posed.frame_count,
        settings,
    )
}

/// How many pairs [`select_pairs`] chooses, without choosing them (no distances are measured):
/// per group, each valid observer takes `split(candidates)` targets of each target part.
/// `build_problem` refuses too many pair-frames with it before the selection's time is spent.
pub fn pair_count(
    source: &SensorSet,
    target_valid: Option<&[bool]>,
    settings: &PairSettings,
) -> usize {
    let (parts, valid) = parts_and_valid(source, target_valid);
    let members = |part: BodyPart| {
        (0..parts.len())
            .filter(|&k| valid[k] && parts[k] == Some(part))
            .count()
    };
    settings
        .groups
        .iter()
        .map(|g| {
            let per_observer: usize = g
                .targets
                .iter()
                .map(|&t| {
                    // As in the selection: an observer is never its own target.
                    let candidates = members(t).saturating_sub(usize::from(t == g.observer));
                    let (near, far) = settings.split(candidates);
                    near + far
                })
                .sum();
            members(g.observer).saturating_mul(per_observer)
        })
        .fold(0, usize::saturating_add)
}

/// Each sensor's body part, and whether it is valid on the source (and on the target, when
/// its mask is given).
fn parts_and_valid(
    source: &SensorSet,
    target_valid: Option<&[bool]>,
) -> (Vec<Option<BodyPart>>, Vec<bool>) {
    let parts = source
        .sensors
        .iter()
        .map(|s| BodyPart::of(s.bone))
        .collect();
    let valid = source
        .sensors
        .iter()
        .enumerate()
        .map(|(k, s)| s.valid && target_valid.is_none_or(|t| t.get(k).copied().unwrap_or(false)))
        .collect();
    (parts, valid)
}

/// Pair selection on plain arrays: the part of each sensor, whether it is valid on both
/// bodies, and the source positions `frame * sensors + sensor` over `frame_count` frames.
pub fn select_pairs_from(
    parts: &[Option<BodyPart>],
    valid: &[bool],
    positions: &[Vec3],
    frame_count: usize,
    settings: &PairSettings,
) -> PairSet {
    let s = parts.len();
    assert_eq!(valid.len(), s, "valid mask length");
    assert!(positions.len() >= s * frame_count, "positions too short");
    let members = |part: BodyPart| -> Vec<usize> {
        (0..s)
            .filter(|&k| valid[k] && parts[k] == Some(part))
            .collect()
    };
    let mut pairs = Vec::new();
    for group in &settings.groups {
        let observers = members(group.observer);
        let targets: Vec<(BodyPart, Vec<usize>)> =
            group.targets.iter().map(|&p| (p, members(p))).collect();
        let per_observer: Vec<Vec<Pair>> = observers
            .par_iter()
            .map(|&i| {
                let mut out = Vec::new();
                for (part, cands) in &targets {
                    let cands: Vec<usize> = cands.iter().copied().filter(|&j| j != i).collect();
                    let (n_near, n_far) = settings.split(cands.len());
                    if n_near + n_far == 0 {
                        continue;
                    }
                    // Minimum and mean distance over the clip, per candidate.
                    let mut min_d = vec![f32::INFINITY; cands.len()];
                    let mut mean_d = vec![0.0f32; cands.len()];
                    for f in 0..frame_count {
                        let frame = &positions[f * s..(f + 1) * s];
                        let pi = frame[i];
                        for (c, &j) in cands.iter().enumerate() {
                            let d = pi.distance(frame[j]);
                            min_d[c] = min_d[c].min(d);
                            mean_d[c] += d;
                        }
                    }
                    if frame_count > 0 {
                        for m in &mut mean_d {
                            *m /= frame_count as f32;
                        }
                    }
                    let mut order: Vec<usize> = (0..cands.len()).collect();
                    order.sort_by(|&a, &b| {
                        min_d[a].total_cmp(&min_d[b]).then(cands[a].cmp(&cands[b]))
                    });
                    let (near, rest) = order.split_at(n_near);
                    let mut rest = rest.to_vec();
                    rest.sort_by(|&a, &b| {
                        mean_d[b]
                            .total_cmp(&mean_d[a])
                            .then(cands[a].cmp(&cands[b]))
                    });
                    let make = |c: usize, nearest: bool| Pair {
                        i: i as u32,
                        j: cands[c] as u32,
                        observer_part: group.observer,
                        target_part: *part,
                        nearest,
                        source_min_distance: min_d[c],
                    };
                    out.extend(near.iter().map(|&c| make(c, true)));
                    out.extend(rest.iter().take(n_far).map(|&c| make(c, false)));
                }
                out
            })
            .collect();
        pairs.extend(per_observer.into_iter().flatten());
    }
    PairSet { pairs }
}
