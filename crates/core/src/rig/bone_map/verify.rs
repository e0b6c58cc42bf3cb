//! Every limb a map names, checked against the skeleton's own shape: names say which joint
//! plays a bone, the hierarchy and the rest pose say whether it can.
//!
//! A limb bone runs from its joint to the next mapped joint of its chain (upper arm to
//! forearm, forearm to hand, thigh to shin, shin to foot). On a rig mapped right the bone is
//! one segment, or a few with twist joints in it. A joint mapped one place too high leaves a
//! joint of the limb's own inside the bone, near its start: a collar taken for the upper arm
//! has the shoulder joint a short way along (Second Life's `lCollar` → `lShldr` → `lForeArm`),
//! a hip taken for the thigh has the thigh joint. Such a chain is moved down onto that joint,
//! the joint above it taking the bone above (the collar becomes the shoulder), and the map
//! says so in one line naming the joints.

use super::names::{is_helper, names_same_part};
use super::*;

/// The first joint of a limb that looks one joint too high, in words, for
/// [`BoneMap::check`]'s warning on maps given by hand.
pub(super) fn skipped_joint_warning(skeleton: &Skeleton, map: &BoneMap) -> Vec<String> {
    LIMBS
        .iter()
        .filter_map(|(limb_name, _, limb)| {
            let s = first_skip(skeleton, map, limb)?;
            Some(format!(
                "{limb_name}: '{}' lies inside {} ('{}' to '{}') near its start: {} may be one joint too high",
                skeleton.names[s.inside],
                s.bone.name(),
                skeleton.names[s.mapped],
                skeleton.names[s.next],
                s.bone.name()
            ))
        })
        .collect()
}

/// The limb chains checked, with the bone above each (the shoulder above the upper arm; the
/// thigh has none).
const LIMBS: [(&str, Option<ProfileBone>, [ProfileBone; 3]); 4] = [
    (
        "left arm",
        Some(LeftShoulder),
        [LeftUpperArm, LeftForearm, LeftHand],
    ),
    (
        "right arm",
        Some(RightShoulder),
        [RightUpperArm, RightForearm, RightHand],
    ),
    ("left leg", None, [LeftThigh, LeftShin, LeftFoot]),
    ("right leg", None, [RightThigh, RightShin, RightFoot]),
];

/// A joint inside a limb bone nearer its start than this share of the bone's length carries
/// the bone itself: the bone's joint is one too high (a collar is a fifth to two fifths of the
/// way from the chest's side to the elbow).
const NEAR_START: f32 = 0.5;

/// Joints closer than this (metres) are one place (a zero-length helper).
const SAME_PLACE: f32 = 0.005;

/// Why a limb bone's joint looks one too high: the joint inside the bone near its start.
struct Skip {
    bone: ProfileBone,
    mapped: usize,
    inside: usize,
    next: usize,
}

/// The first limb bone of `limb` whose joint has a joint of the limb's own inside its bone,
/// near its start (see the module documentation).
fn first_skip(skeleton: &Skeleton, map: &BoneMap, limb: &[ProfileBone; 3]) -> Option<Skip> {
    let at = |j: usize| skeleton.rest_position(j);
    for k in 0..2 {
        let (Some(a), Some(b)) = (map.get(limb[k]), map.get(limb[k + 1])) else {
            continue;
        };
        if a >= skeleton.len() || b >= skeleton.len() || !skeleton.is_ancestor_or_self(a, b) {
            continue;
        }
        let length = at(a).distance(at(b));
        // The joints from just below `a` down to `b` (exclusive), top first.
        let mut path = Vec::new();
        let mut cur = skeleton.parents[b];
        while let Some(c) = cur {
            if c == a {
                break;
            }
            path.push(c);
            cur = skeleton.parents[c];
        }
        path.reverse();
        // Not a helper (a twist joint), nor a second segment of the same bone
        // (MakeHuman's upperarm01 → upperarm02).
        let inside = path.into_iter().find(|&m| {
            !is_helper(&skeleton.names[m])
                && !names_same_part(&skeleton.names[m], &skeleton.names[a])
                && at(m).distance(at(a)) > SAME_PLACE
                && at(m).distance(at(b)) > SAME_PLACE
        });
        if let Some(m) = inside {
            if at(m).distance(at(a)) < NEAR_START * length {
                return Some(Skip {
                    bone: limb[k],
                    mapped: a,
                    inside: m,
                    next: b,
                });
            }
        }
    }
    None
}

impl BoneMap {
    /// The map with each limb checked against the skeleton (see the module documentation):
    /// a bone whose joint is one too high moves down onto the joint inside it, and `notes`
    /// says which and why.
    pub(super) fn checked_against_topology(mut self, skeleton: &Skeleton) -> BoneMap {
        let name = |j: usize| skeleton.names[j].clone();
        let cm = |a: usize, b: usize| {
            100.0
                * skeleton
                    .rest_position(a)
                    .distance(skeleton.rest_position(b))
        };
        for (limb_name, above, limb) in LIMBS {
            // Each bone at most once: a chain cannot move further than it has joints.
            for _ in 0..2 {
                let Some(skip) = first_skip(skeleton, &self, &limb) else {
                    break;
                };
                if self.bone_of_joint(skip.inside).is_some() {
                    break;
                }
                let k = limb.iter().position(|b| *b == skip.bone).unwrap_or(0);
                // The joint taken for this bone now plays the bone above it, if free.
                // A collar taken for the upper arm: the shoulder, where none is mapped.
                let freed = match above.filter(|u| k == 0 && self.get(*u).is_none()) {
                    Some(u) => {
                        self.set(u, Some(skip.mapped));
                        format!("; '{}' plays {}", name(skip.mapped), u.name())
                    }
                    None => String::new(),
                };
                self.set(skip.bone, Some(skip.inside));
                self.notes.push(format!(
                    "{limb_name}: names and topology disagree: {} was '{}', but '{}' lies inside that bone {:.0} cm from it and {:.0} cm from '{}', a joint of the limb's own; {} is '{}'{freed}",
                    skip.bone.name(),
                    name(skip.mapped),
                    name(skip.inside),
                    cm(skip.mapped, skip.inside),
                    cm(skip.inside, skip.next),
                    name(skip.next),
                    skip.bone.name(),
                    name(skip.inside),
                ));
            }
        }
        self
    }
}
