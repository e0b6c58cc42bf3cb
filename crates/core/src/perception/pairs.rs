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
    assert!(positions.len() >= s * frame_count, "positions too short");
    let mut stats = PairStats::new(parts, valid, settings);
    stats.add(&positions[..s * frame_count]);
    stats.select(settings)
}

/// The distances pair selection ranks by, gathered frame by frame: for every observer and
/// target part of every group, each candidate's minimum and summed distance (metres). A long
/// take is posed and added a window at a time, so its sensors never need to be posed all at
/// once; the result is the same as over the whole clip.
pub struct PairStats {
    sensors: usize,
    frames: usize,
    /// Per (group, observer): the observer and, per target part, its candidates with their
    /// minimum and summed distances.
    observers: Vec<ObserverStats>,
}

struct ObserverStats {
    group: usize,
    i: usize,
    parts: Vec<PartStats>,
}

/// One target part of one observer: the part, its candidates, and each candidate's minimum and
/// summed distance (metres).
type PartStats = (BodyPart, Vec<usize>, Vec<f32>, Vec<f32>);

impl PairStats {
    /// Empty statistics for sensors of `parts` with their `valid` mask.
    pub fn new(parts: &[Option<BodyPart>], valid: &[bool], settings: &PairSettings) -> PairStats {
        let s = parts.len();
        assert_eq!(valid.len(), s, "valid mask length");
        let members = |part: BodyPart| -> Vec<usize> {
            (0..s)
                .filter(|&k| valid[k] && parts[k] == Some(part))
                .collect()
        };
        let mut observers = Vec::new();
        for (g, group) in settings.groups.iter().enumerate() {
            let targets: Vec<(BodyPart, Vec<usize>)> =
                group.targets.iter().map(|&p| (p, members(p))).collect();
            for i in members(group.observer) {
                let parts = targets
                    .iter()
                    .filter_map(|(part, cands)| {
                        let cands: Vec<usize> = cands.iter().copied().filter(|&j| j != i).collect();
                        let (n_near, n_far) = settings.split(cands.len());
                        (n_near + n_far > 0).then(|| {
                            let n = cands.len();
                            (*part, cands, vec![f32::INFINITY; n], vec![0.0f32; n])
                        })
                    })
                    .collect();
                observers.push(ObserverStats { group: g, i, parts });
            }
        }
        PairStats {
            sensors: s,
            frames: 0,
            observers,
        }
    }

    /// For a source set and the target's valid mask, as [`select_pairs`] takes them.
    pub fn for_sensors(
        source: &SensorSet,
        target_valid: Option<&[bool]>,
        settings: &PairSettings,
    ) -> PairStats {
        let (parts, valid) = parts_and_valid(source, target_valid);
        PairStats::new(&parts, &valid, settings)
    }

    /// Add the frames of `positions` (`frame * sensors + sensor`, in clip order).
    pub fn add(&mut self, positions: &[Vec3]) {
        let s = self.sensors;
        if s == 0 {
            return;
        }
        let frames = positions.len() / s;
        self.observers.par_iter_mut().for_each(|o| {
            for (_, cands, min_d, sum_d) in &mut o.parts {
                for f in 0..frames {
                    let frame = &positions[f * s..(f + 1) * s];
                    let pi = frame[o.i];
                    for (c, &j) in cands.iter().enumerate() {
                        let d = pi.distance(frame[j]);
                        min_d[c] = min_d[c].min(d);
                        sum_d[c] += d;
                    }
                }
            }
        });
        self.frames += frames;
    }

    /// The frames added so far.
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// The pairs: per observer and target part, the nearest by minimum distance, then the
    /// farthest by mean distance among the rest.
    pub fn select(&self, settings: &PairSettings) -> PairSet {
        let frame_count = self.frames;
        let per_observer: Vec<Vec<Pair>> = self
            .observers
            .par_iter()
            .map(|o| {
                let group = &settings.groups[o.group];
                let i = o.i;
                let mut out = Vec::new();
                for (part, cands, min_d, sum_d) in &o.parts {
                    let (n_near, n_far) = settings.split(cands.len());
                    let mean_d: Vec<f32> = if frame_count > 0 {
                        sum_d.iter().map(|m| m / frame_count as f32).collect()
                    } else {
                        sum_d.clone()
                    };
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
        PairSet {
            pairs: per_observer.into_iter().flatten().collect(),
        }
    }
}
