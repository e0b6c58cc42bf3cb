//! Contacts the target cannot reach: a source contact whose pair, on the copy, lies farther
//! apart than the trust region lets the solve bring it together is given up before the solve
//! (its contact flag cleared), so the solver does not wring the body chasing it.
//!
//! The reach of a pair `(i, j)` at a frame is, to first order, the most the two sensors can
//! move relative to each other when every rotation variable between them turns by at most the
//! trust radius `θ`: `θ (Σ_{k ∈ path i} |p_i − o_k| + Σ_{k ∈ path j} |p_j − o_k|)`, over the
//! joints `k` (positions `o_k`, on the copy) from each sensor's dominant joint up to, not
//! including, the joint the two chains share (that one and those above it move both sensors
//! together). The gap is how much farther apart the target pair is on the copy than the
//! source's contact distance, in metres: `|d_tgt| − R_tgt |d_src|/R_src`. A contact is given
//! up when its gap exceeds the reach by more than [`SLACK_ARM_RADII`] target arm radii.

use super::kinematics::Rig;
use super::objective::{pair_flags, PairIndex, SolverSensor, SourcePair};
use glam::{DAffine3, DVec3};
use serde::Serialize;

/// How far past its radius the (soft) trust term lets a joint turn, for the reach.
pub const LEEWAY: f64 = 1.5;

/// A gap this many target arm radii past the reach is still kept (skin gives a little; a pair
/// on one rigid part, whose reach is 0, is not given up over a millimetre).
pub const SLACK_ARM_RADII: f64 = 0.5;

/// The contacts given up before the solve.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GivenUp {
    /// Pair-frames given up, and of how many source contacts.
    pub pair_frames: usize,
    pub contact_pair_frames: usize,
    /// The frame runs with a contact given up: first frame and one past the last.
    pub frames: Vec<(usize, usize)>,
    /// The largest gap given up and the reach at that pair-frame (cm).
    pub worst_gap_cm: f32,
    pub worst_reach_cm: f32,
    /// Per frame: pair-frames given up and source contacts (what a long take's windows are
    /// joined by, [`GivenUp::join`]).
    #[serde(skip)]
    pub frame_counts: Vec<[u32; 2]>,
}

impl GivenUp {
    /// One line for reports and the editor, `None` when nothing was given up.
    pub fn summary(&self) -> Option<String> {
        if self.pair_frames == 0 {
            return None;
        }
        let runs: Vec<String> = self
            .frames
            .iter()
            .take(6)
            .map(|(a, b)| format!("{a}–{}", b - 1))
            .collect();
        let more = if self.frames.len() > 6 { ", …" } else { "" };
        Some(format!(
            "contact given up on {} of {} source contact pair-frames (frames {}{more}): the \
             target cannot reach them within the trust region (worst gap {:.1} cm, reach {:.1} cm)",
            self.pair_frames,
            self.contact_pair_frames,
            runs.join(", "),
            self.worst_gap_cm,
            self.worst_reach_cm
        ))
    }

    /// A long take's: `part`, given up over a window starting at clip frame `offset`, counted
    /// over its frames `own` (window frames, the ones no other window counts).
    pub fn join(&mut self, part: &GivenUp, offset: usize, own: std::ops::Range<usize>) {
        let total = offset + own.end;
        if self.frame_counts.len() < total {
            self.frame_counts.resize(total, [0, 0]);
        }
        for f in own.clone() {
            let c = part.frame_counts.get(f).copied().unwrap_or([0, 0]);
            self.frame_counts[offset + f] = c;
            self.pair_frames += c[0] as usize;
            self.contact_pair_frames += c[1] as usize;
        }
        if part.worst_gap_cm > self.worst_gap_cm {
            self.worst_gap_cm = part.worst_gap_cm;
            self.worst_reach_cm = part.worst_reach_cm;
        }
        let counts = &self.frame_counts;
        self.frames = super::runs::runs(counts.len(), |f| counts[f][0] > 0)
            .into_iter()
            .map(|r| (r.start, r.end))
            .collect();
    }

    /// Per frame, whether a contact was given up there (for the editor's strip).
    pub fn per_frame(&self, frames: usize) -> Vec<bool> {
        let mut out = vec![false; frames];
        for &(a, b) in &self.frames {
            for v in out.iter_mut().take(b.min(frames)).skip(a) {
                *v = true;
            }
        }
        out
    }
}

/// Each joint's depth: 0 for a root, its parent's + 1 (parents come first).
fn depths(rig: &Rig) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(rig.joint_count());
    for j in 0..rig.joint_count() {
        let d = rig.parents[j].map_or(0, |p| out[p] + 1);
        out.push(d);
    }
    out
}

/// The joints on the path from `a` up to, not including, the first joint it shares with `b`'s
/// chain, and the same from `b`: calls `visit(side, joint)` with side 0 for `a`'s, 1 for
/// `b`'s. Joints under different roots share nothing: both whole chains are visited.
fn paths(rig: &Rig, depth: &[usize], a: usize, b: usize, mut visit: impl FnMut(usize, usize)) {
    let (mut a, mut b) = (Some(a), Some(b));
    while a != b {
        match (a, b) {
            (Some(x), Some(y)) if depth[x] >= depth[y] => {
                visit(0, x);
                a = rig.parents[x];
            }
            (Some(x), None) => {
                visit(0, x);
                a = rig.parents[x];
            }
            (_, Some(y)) => {
                visit(1, y);
                b = rig.parents[y];
            }
            (None, None) => break,
        }
    }
}

/// Clear the contact flag of every source contact the target cannot reach (see the module
/// doc) and say what was given up. `copy_globals` and `copy_pos` are the target rig's global
/// transforms (`frame * joints + joint`) and the posed sensors (`frame * sensors + sensor`) on
/// the copy; `source` and `flags` are `frame * pairs + pair`; `trust_radius` in rad.
#[allow(clippy::too_many_arguments)]
pub fn give_up_unreachable(
    rig: &Rig,
    sensors: &[SolverSensor],
    pairs: &[PairIndex],
    copy_globals: &[DAffine3],
    copy_pos: &[DVec3],
    source: &[SourcePair],
    flags: &mut [u8],
    target_radius: f64,
    trust_radius: f64,
) -> GivenUp {
    let n = rig.joint_count();
    let s = sensors.len();
    let np = pairs.len();
    let frames = flags.len().checked_div(np).unwrap_or(0);
    let theta = trust_radius * LEEWAY;
    let depth = depths(rig);
    let mut out = GivenUp {
        frame_counts: vec![[0, 0]; frames],
        ..GivenUp::default()
    };
    let mut worst = 0.0f64;
    for f in 0..frames {
        let g = &copy_globals[f * n..(f + 1) * n];
        let pos = &copy_pos[f * s..(f + 1) * s];
        for (k, pair) in pairs.iter().enumerate() {
            let at = f * np + k;
            if flags[at] & pair_flags::CONTACT == 0 {
                continue;
            }
            out.contact_pair_frames += 1;
            out.frame_counts[f][1] += 1;
            let (i, j) = (pair.i as usize, pair.j as usize);
            let (pi, pj) = (pos[i], pos[j]);
            let gap = pi.distance(pj) - target_radius * source[at].length as f64;
            if gap <= 0.0 {
                continue;
            }
            let mut lever = 0.0;
            paths(
                rig,
                &depth,
                sensors[i].dominant,
                sensors[j].dominant,
                |side, joint| {
                    if rig.var_of[joint].is_some() {
                        let p = if side == 0 { pi } else { pj };
                        lever += p.distance(g[joint].translation);
                    }
                },
            );
            let reach = theta * lever;
            if gap > reach + SLACK_ARM_RADII * target_radius {
                flags[at] &= !pair_flags::CONTACT;
                out.pair_frames += 1;
                out.frame_counts[f][0] += 1;
                if gap > worst {
                    worst = gap;
                    out.worst_gap_cm = (100.0 * gap) as f32;
                    out.worst_reach_cm = (100.0 * reach) as f32;
                }
            }
        }
    }
    let counts = &out.frame_counts;
    out.frames = super::runs::runs(frames, |f| counts[f][0] > 0)
        .into_iter()
        .map(|r| (r.start, r.end))
        .collect();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0 ─ 1 ─ 2 ─ 3 and 1 ─ 4 ─ 5: from 3 and 5 the paths meet at 1.
    fn rig() -> Rig {
        Rig::new(
            vec![None, Some(0), Some(1), Some(2), Some(1), Some(4)],
            vec![DVec3::ONE; 6],
            vec![DAffine3::IDENTITY; 6],
            vec![0, 1, 2, 3, 4, 5],
            0,
        )
    }

    #[test]
    fn paths_stop_below_the_shared_joint() {
        let r = rig();
        let d = depths(&r);
        let mut seen = Vec::new();
        paths(&r, &d, 3, 5, |side, j| seen.push((side, j)));
        seen.sort();
        assert_eq!(seen, vec![(0, 2), (0, 3), (1, 4), (1, 5)]);
        let mut seen = Vec::new();
        paths(&r, &d, 3, 2, |side, j| seen.push((side, j)));
        assert_eq!(seen, vec![(0, 3)]);
        let mut seen = Vec::new();
        paths(&r, &d, 4, 4, |side, j| seen.push((side, j)));
        assert!(seen.is_empty());
    }
}
