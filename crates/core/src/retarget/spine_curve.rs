//! The torso and the neck copied as curves: two rigs split the spine into different numbers
//! of joints at different heights (Character Creator bends 8 and 5 cm segments above the
//! hips where MakeHuman has 9 and 13 cm), so copying joint by profile name puts one rig's
//! bend on another rig's longer segment and tilts the whole torso. Instead each target joint
//! between the hips and the head takes the source's rotation change at the same fraction of
//! the way along the chain, blended between the two nearest source segments.
//!
//! The chain is split at the landmarks both rigs place alike (hips, neck, head), and each
//! piece is measured by arc length in the reference pose. A segment is a joint and the bone
//! to the next joint on the chain; it is found at its midpoint.

use crate::rig::{BoneMap, ProfileBone, Reference, Skeleton};

/// One target joint on the chain follows the blend of two source joints' rotation changes:
/// `from` with weight `1 − weight`, `to` with `weight`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveFollow {
    pub target: usize,
    pub from: usize,
    pub to: usize,
    pub weight: f32,
}

/// One side of the copy, as the curve needs it.
#[derive(Clone, Copy)]
pub struct Chain<'a> {
    pub skeleton: &'a Skeleton,
    pub map: &'a BoneMap,
    pub reference: &'a Reference,
}

impl Chain<'_> {
    /// The joints from `from` down to its descendant `to`, both included.
    fn path(&self, from: usize, to: usize) -> Option<Vec<usize>> {
        let mut out = vec![to];
        let mut cur = to;
        while cur != from {
            cur = self.skeleton.parents[cur]?;
            out.push(cur);
        }
        out.reverse();
        Some(out)
    }

    /// Midpoints of the path's segments as fractions of its length (one per joint but the
    /// last), or `None` when the path has no length.
    fn midpoints(&self, path: &[usize]) -> Option<Vec<f32>> {
        // The hips' segment starts at the pelvis (a ground root's joint lies at the feet).
        let at = |j: usize| {
            if Some(j) == self.map.get(ProfileBone::Hips) {
                self.reference.pelvis_at(
                    self.reference.position(j),
                    self.reference.global_rotations[j],
                )
            } else {
                self.reference.position(j)
            }
        };
        let lengths: Vec<f32> = path
            .windows(2)
            .map(|w| at(w[1]).distance(at(w[0])))
            .collect();
        let total: f32 = lengths.iter().sum();
        if total < 1e-4 {
            return None;
        }
        let mut at = 0.0;
        Some(
            lengths
                .iter()
                .map(|l| {
                    let m = (at + 0.5 * l) / total;
                    at += l;
                    m
                })
                .collect(),
        )
    }
}

/// The landmarks the chain is split at, mapped on both sides, each below the last on both.
fn landmarks(source: &Chain, target: &Chain) -> Vec<(usize, usize)> {
    use ProfileBone::*;
    let mut out: Vec<(usize, usize)> = Vec::new();
    for b in [Hips, Neck, Head] {
        let (Some(s), Some(t)) = (source.map.get(b), target.map.get(b)) else {
            continue;
        };
        let below = out.last().is_none_or(|(ps, pt)| {
            ps != &s
                && pt != &t
                && source.skeleton.is_ancestor_or_self(*ps, s)
                && target.skeleton.is_ancestor_or_self(*pt, t)
        });
        if below {
            out.push((s, t));
        }
    }
    out
}

/// Which source joints each target joint between the hips and the head follows. The hips
/// and the head themselves follow their own profile bones and are not listed.
pub fn curve_follows(source: &Chain, target: &Chain) -> Vec<CurveFollow> {
    let marks = landmarks(source, target);
    let mut out = Vec::new();
    for w in marks.windows(2) {
        let ((s0, t0), (s1, t1)) = (w[0], w[1]);
        let (Some(sp), Some(tp)) = (source.path(s0, s1), target.path(t0, t1)) else {
            continue;
        };
        let (Some(sm), Some(tm)) = (source.midpoints(&sp), target.midpoints(&tp)) else {
            continue;
        };
        for (k, m) in tm.iter().enumerate() {
            let tj = tp[k];
            if Some(tj) == target.map.get(ProfileBone::Hips) {
                continue;
            }
            let i = sm.partition_point(|x| x <= m);
            let follow = if i == 0 {
                (sp[0], sp[0], 0.0)
            } else if i == sm.len() {
                (sp[i - 1], sp[i - 1], 0.0)
            } else {
                (sp[i - 1], sp[i], (m - sm[i - 1]) / (sm[i] - sm[i - 1]))
            };
            out.push(CurveFollow {
                target: tj,
                from: follow.0,
                to: follow.1,
                weight: follow.2,
            });
        }
    }
    out
}
