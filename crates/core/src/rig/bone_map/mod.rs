//! The bone map: which joint of a character plays each profile bone (METHOD.md §1).
//!
//! Detection works in two stages (`names`, `topology`):
//! 1. **Names.** Every joint name is split into lower-case tokens (on `: _ . - |` and spaces,
//!    camelCase and letter/digit boundaries), a side is read from `l/left/r/right` tokens, and the
//!    remaining tokens are joined into a key (`upper_arm.L` → `upperarm`, `LeftUpLeg` → `upleg`)
//!    that a small synonym table turns into a body part. Twist/roll/end/IK/pole/finger/share
//!    joints are never candidates. Limb chains are chosen top-down, each joint the highest
//!    candidate below the previously chosen joint of its chain (the chain check). The upper
//!    chest is the joint the two arms branch from, the hips the joint where legs and spine
//!    meet, and the spine joints between them are spread over spine/chest/upper chest.
//! 2. **Topology**, when names do not give the long limb bones (CesiumMan's COLLADA names,
//!    unnamed `joint_12`): the hips is the joint with two chains going down and one going up,
//!    the arms the two sideways chains off the spine, left and right by the rest pose
//!    (the toes give the facing direction; the character's left is `up × forward`).

use super::profile::Side;
use super::{ProfileBone, Skeleton};
mod names;
mod topology;
mod verify;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// For each profile bone, the joint (index into the skeleton) that plays it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoneMap {
    /// Indexed by `ProfileBone::index()`.
    pub joints: [Option<usize>; ProfileBone::COUNT],
    /// The naming convention detection recognised ("mixamo", "humanik", "second_life",
    /// "xsens", "cmu", "game_engine", "makehuman", "reallusion_cc", "blender", "topology",
    /// "vrm", "file").
    pub convention: String,
    /// What detection decided against the names, one line each, naming the joints (a limb
    /// moved where names and topology disagree).
    #[serde(default, skip)]
    pub notes: Vec<String>,
}

/// A bone map as stored on disk: profile bone names (`"left_hand"`) to joint names.
/// JSON for `.json` files, RON otherwise. Unknown fields are refused.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoneMapFile {
    #[serde(default)]
    pub convention: String,
    pub bones: BTreeMap<String, String>,
}

use ProfileBone::*;

const ARM_LEFT: [ProfileBone; 4] = [LeftShoulder, LeftUpperArm, LeftForearm, LeftHand];
const ARM_RIGHT: [ProfileBone; 4] = [RightShoulder, RightUpperArm, RightForearm, RightHand];
const LEG_LEFT: [ProfileBone; 4] = [LeftThigh, LeftShin, LeftFoot, LeftToe];
const LEG_RIGHT: [ProfileBone; 4] = [RightThigh, RightShin, RightFoot, RightToe];
/// The long limb bones: name detection is trusted when it finds all of them.
const LIMB_CORE: [ProfileBone; 8] = [
    LeftUpperArm,
    LeftForearm,
    RightUpperArm,
    RightForearm,
    LeftThigh,
    LeftShin,
    RightThigh,
    RightShin,
];
/// Bones whose absence `check` reports.
const CORE: [ProfileBone; 15] = [
    Hips,
    Head,
    LeftUpperArm,
    LeftForearm,
    LeftHand,
    RightUpperArm,
    RightForearm,
    RightHand,
    LeftThigh,
    LeftShin,
    LeftFoot,
    RightThigh,
    RightShin,
    RightFoot,
    Neck,
];

impl BoneMap {
    pub fn empty() -> Self {
        BoneMap {
            joints: [None; ProfileBone::COUNT],
            convention: "none".into(),
            notes: Vec::new(),
        }
    }

    pub fn get(&self, bone: ProfileBone) -> Option<usize> {
        self.joints[bone.index()]
    }

    pub fn set(&mut self, bone: ProfileBone, joint: Option<usize>) {
        self.joints[bone.index()] = joint;
    }

    /// Profile bones no joint plays.
    pub fn unmapped(&self) -> Vec<ProfileBone> {
        ProfileBone::ALL
            .iter()
            .copied()
            .filter(|b| self.get(*b).is_none())
            .collect()
    }

    pub fn mapped_count(&self) -> usize {
        self.joints.iter().filter(|j| j.is_some()).count()
    }

    /// The profile bone a joint plays, if any.
    pub fn bone_of_joint(&self, joint: usize) -> Option<ProfileBone> {
        ProfileBone::ALL
            .iter()
            .copied()
            .find(|b| self.get(*b) == Some(joint))
    }

    /// For every joint, the profile bone of its nearest mapped ancestor-or-self
    /// ("every other joint follows the nearest mapped ancestor").
    pub fn bone_per_joint(&self, skeleton: &Skeleton) -> Vec<Option<ProfileBone>> {
        let mut out: Vec<Option<ProfileBone>> = vec![None; skeleton.len()];
        for j in 0..skeleton.len() {
            out[j] = self
                .bone_of_joint(j)
                .or_else(|| skeleton.parents[j].and_then(|p| out[p]));
        }
        out
    }

    /// The hips and every long limb bone are mapped: enough of a body to copy through.
    pub fn has_hips_and_limbs(&self) -> bool {
        self.get(Hips).is_some() && LIMB_CORE.iter().all(|b| self.get(*b).is_some())
    }

    /// The file's own map where it has one (`Skeleton::humanoid`), else detected from joint
    /// names, falling back to topology; every limb is then checked against the skeleton's
    /// shape (`verify`: a collar taken for an upper arm moves down).
    pub fn detect(skeleton: &Skeleton) -> BoneMap {
        // The file's own map (a VRM's humanoid), where it fits the skeleton and holds a body.
        if let Some(own) = skeleton
            .humanoid
            .as_ref()
            .filter(|m| m.fits(skeleton).is_ok() && m.has_hips_and_limbs())
        {
            return own.clone().checked_against_topology(skeleton);
        }
        let by_names = BoneMap::detect_by_names(skeleton);
        if LIMB_CORE.iter().all(|b| by_names.get(*b).is_some()) {
            return by_names.checked_against_topology(skeleton);
        }
        let by_topology = BoneMap::detect_by_topology(skeleton);
        if by_topology.mapped_count() > by_names.mapped_count() {
            by_topology
        } else {
            by_names
        }
        .checked_against_topology(skeleton)
    }

    /// What is wrong with a map, worst first within each kind: [`Severity::Error`] where a copy
    /// through it would be wrong (a joint past the skeleton, a joint playing two bones, a
    /// chain broken such as the hips on a toe, left and right swapped against the rest pose's
    /// facing from the toes), [`Severity::Warning`] otherwise (a core bone unmapped, a limb on
    /// the other side while its mirror is unmapped, sides that look swapped when the facing is
    /// not known). Scenes refuse a map with errors and note its warnings.
    pub fn check(&self, skeleton: &Skeleton) -> Vec<Finding> {
        let mut out = Vec::new();
        let n = skeleton.len();
        let name = |j: usize| skeleton.names[j].as_str();
        for b in ProfileBone::ALL {
            if let Some(j) = self.get(b) {
                if j >= n {
                    out.push(Finding::error(
                        FindingKind::JointOutOfRange,
                        format!(
                            "{} is mapped to joint {j}, but the skeleton has {n} joints",
                            b.name()
                        ),
                    ));
                }
            }
        }
        if !out.is_empty() {
            return out;
        }
        // Duplicates.
        for (i, a) in ProfileBone::ALL.iter().enumerate() {
            for b in &ProfileBone::ALL[i + 1..] {
                if let (Some(x), Some(y)) = (self.get(*a), self.get(*b)) {
                    if x == y {
                        out.push(Finding::error(
                            FindingKind::JointTwice,
                            format!(
                                "joint '{}' plays both {} and {}",
                                name(x),
                                a.name(),
                                b.name()
                            ),
                        ));
                    }
                }
            }
        }
        // Chains.
        for b in ProfileBone::ALL {
            let Some(j) = self.get(b) else { continue };
            let mut up = b.parent();
            while let Some(p) = up {
                if let Some(pj) = self.get(p) {
                    if pj == j || !skeleton.is_ancestor_or_self(pj, j) {
                        out.push(Finding::error(
                            FindingKind::ChainBroken,
                            format!(
                                "chain broken: {} ('{}') is not below {} ('{}')",
                                b.name(),
                                name(j),
                                p.name(),
                                name(pj)
                            ),
                        ));
                    }
                    break;
                }
                up = p.parent();
            }
        }
        // Sides, against the toes' facing: the body frame's facing comes from the labels
        // themselves (left minus right), so it cannot tell they are swapped. Without a facing
        // from the toes (+Z is assumed) a swap is only a warning.
        let known = self.toe_facing_known(skeleton);
        let fwd = self.toe_facing(skeleton);
        let left = Vec3::Y.cross(fwd);
        let (min_y, max_y) = (0..n)
            .map(|j| skeleton.rest_position(j).y)
            .fold((f32::MAX, f32::MIN), |(a, b), y| (a.min(y), b.max(y)));
        let tol = 0.01 * (max_y - min_y).max(0.0);
        let centre = self
            .get(Hips)
            .map(|h| skeleton.rest_position(h))
            .unwrap_or(Vec3::ZERO);
        let facing = if known {
            format!("facing {} by the toes", describe_dir(fwd))
        } else {
            "facing assumed +Z: no toes give it".to_string()
        };
        for b in ProfileBone::ALL {
            if b.side() != Side::Left {
                continue;
            }
            let m = b.mirror();
            let side_of = |j: usize| (skeleton.rest_position(j) - centre).dot(left);
            match (self.get(b), self.get(m)) {
                (Some(l), Some(r)) if side_of(l) + tol < side_of(r) => {
                    let message = format!(
                        "{} ('{}') is to the character's right of {} ('{}') \
                         ({facing}): left and right are swapped",
                        b.name(),
                        name(l),
                        m.name(),
                        name(r)
                    );
                    out.push(if known {
                        Finding::error(FindingKind::SidesSwapped, message)
                    } else {
                        Finding::warning(FindingKind::SidesSwapped, message)
                    });
                }
                (Some(l), None) if side_of(l) < -tol => out.push(Finding::warning(
                    FindingKind::WrongSide,
                    format!(
                        "{} ('{}') is on the character's right side ({facing})",
                        b.name(),
                        name(l)
                    ),
                )),
                (None, Some(r)) if side_of(r) > tol => out.push(Finding::warning(
                    FindingKind::WrongSide,
                    format!(
                        "{} ('{}') is on the character's left side ({facing})",
                        m.name(),
                        name(r)
                    ),
                )),
                _ => {}
            }
        }
        for w in verify::skipped_joint_warning(skeleton, self) {
            out.push(Finding::warning(FindingKind::JointSkipped, w));
        }
        for b in CORE {
            if self.get(b).is_none() {
                out.push(Finding::warning(
                    FindingKind::Unmapped,
                    format!("{} is unmapped", b.name()),
                ));
            }
        }
        out
    }

    /// The findings of [`BoneMap::check`] that make the map wrong to copy through.
    pub fn errors(&self, skeleton: &Skeleton) -> Vec<Finding> {
        self.check(skeleton)
            .into_iter()
            .filter(Finding::is_error)
            .collect()
    }

    /// The facing direction in the rest pose (horizontal, unit): from the hips, the
    /// shoulders and the toes together (`rig::body_frame`); where those give none, the feet's
    /// foot→toe direction made horizontal, else +Z (the glTF convention).
    pub fn facing(&self, skeleton: &Skeleton) -> Vec3 {
        if let Some(h) = super::body_frame::BodyFrame::of_rest(skeleton, self)
            .ok()
            .and_then(|f| f.heading())
        {
            return h;
        }
        self.toe_facing(skeleton)
    }

    /// Whether the toes give the facing: both feet's foot→toe directions at rest mostly
    /// horizontal and agreeing (a lying zero pose, or toes hanging down, give none).
    fn toe_facing_known(&self, skeleton: &Skeleton) -> bool {
        let mut dirs = Vec::new();
        for (f, t) in [(LeftFoot, LeftToe), (RightFoot, RightToe)] {
            if let (Some(f), Some(t)) = (self.get(f), self.get(t)) {
                if f < skeleton.len() && t < skeleton.len() {
                    let d = skeleton.rest_position(t) - skeleton.rest_position(f);
                    let h = horizontal(d);
                    if d.length() < 1e-6 || h.length() < 0.5 * d.length() {
                        return false;
                    }
                    dirs.push(h.normalize());
                }
            }
        }
        match dirs.as_slice() {
            [a, b] => a.dot(*b) > 0.5,
            [_] => true,
            _ => false,
        }
    }

    /// The mapped feet's foot→toe direction at rest made horizontal, else +Z.
    fn toe_facing(&self, skeleton: &Skeleton) -> Vec3 {
        let mut fwd = Vec3::ZERO;
        for (f, t) in [(LeftFoot, LeftToe), (RightFoot, RightToe)] {
            if let (Some(f), Some(t)) = (self.get(f), self.get(t)) {
                if f < skeleton.len() && t < skeleton.len() {
                    fwd += horizontal(skeleton.rest_position(t) - skeleton.rest_position(f));
                }
            }
        }
        if fwd.length() > 1e-4 {
            fwd.normalize()
        } else {
            Vec3::Z
        }
    }

    /// Every profile bone with the name of the joint that plays it, in profile order.
    pub fn describe(&self, skeleton: &Skeleton) -> Vec<(ProfileBone, Option<String>)> {
        ProfileBone::ALL
            .iter()
            .map(|&b| (b, self.get(b).and_then(|j| skeleton.names.get(j).cloned())))
            .collect()
    }

    /// The map with joint names instead of indices.
    pub fn to_file(&self, skeleton: &Skeleton) -> BoneMapFile {
        BoneMapFile {
            convention: self.convention.clone(),
            bones: self
                .describe(skeleton)
                .into_iter()
                .filter_map(|(b, j)| j.map(|j| (b.name().to_string(), j)))
                .collect(),
        }
    }

    /// Every joint the map names is in `skeleton` (a map held in memory, as the editor's, may
    /// have been made for another skeleton).
    pub fn fits(&self, skeleton: &Skeleton) -> Result<(), BoneMapError> {
        for bone in ProfileBone::ALL {
            if let Some(j) = self.get(bone) {
                if j >= skeleton.len() {
                    return Err(BoneMapError::JointOutOfRange {
                        bone,
                        joint: j,
                        joints: skeleton.len(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Resolve a stored map against a skeleton. Errors name the offending entry.
    pub fn from_file(skeleton: &Skeleton, file: &BoneMapFile) -> Result<BoneMap, BoneMapError> {
        let mut map = BoneMap::empty();
        map.convention = if file.convention.is_empty() {
            "file".into()
        } else {
            file.convention.clone()
        };
        for (bone, joint) in &file.bones {
            let b = ProfileBone::from_name(bone)
                .ok_or_else(|| BoneMapError::UnknownBone(bone.clone()))?;
            let j = skeleton
                .find(joint)
                .ok_or_else(|| BoneMapError::NoSuchJoint {
                    bone: bone.clone(),
                    joint: joint.clone(),
                })?;
            if let Some(other) = map.bone_of_joint(j) {
                return Err(BoneMapError::JointTwice {
                    joint: joint.clone(),
                    first: other,
                    second: b,
                });
            }
            map.set(b, Some(j));
        }
        Ok(map)
    }
}

/// How bad a finding of [`BoneMap::check`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Worth knowing; the copy is still right for what is mapped.
    Warning,
    /// A copy through the map would be wrong: scenes refuse it.
    Error,
}

/// What a finding of [`BoneMap::check`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FindingKind {
    /// A joint index past the skeleton (a map made for another skeleton).
    JointOutOfRange,
    /// One joint plays two profile bones.
    JointTwice,
    /// A bone's joint is not below its profile parent's (the hips on a toe, a hand on the
    /// other arm).
    ChainBroken,
    /// A left bone lies to the right of its mirror.
    SidesSwapped,
    /// A bone lies on the other side while its mirror is unmapped.
    WrongSide,
    /// A core bone no joint plays.
    Unmapped,
    /// A limb bone with a joint of the limb's own inside it near its start: its joint may be
    /// one too high (a collar mapped as the upper arm).
    JointSkipped,
}

/// One thing [`BoneMap::check`] found, in words (`message`, naming the bones and joints).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Finding {
    pub severity: Severity,
    pub kind: FindingKind,
    pub message: String,
}

impl Finding {
    pub fn error(kind: FindingKind, message: String) -> Finding {
        Finding {
            severity: Severity::Error,
            kind,
            message,
        }
    }

    pub fn warning(kind: FindingKind, message: String) -> Finding {
        Finding {
            severity: Severity::Warning,
            kind,
            message,
        }
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Why a stored bone map does not fit a skeleton.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BoneMapError {
    #[error("unknown profile bone '{0}' (known: {names})", names = profile_names())]
    UnknownBone(String),
    #[error("{bone}: joint '{joint}' is not in the skeleton")]
    NoSuchJoint { bone: String, joint: String },
    #[error("{}: joint {joint} is past the skeleton's {joints} joints", bone.name())]
    JointOutOfRange {
        bone: ProfileBone,
        joint: usize,
        joints: usize,
    },
    #[error("joint '{joint}' is mapped to both {} and {}", first.name(), second.name())]
    JointTwice {
        joint: String,
        first: ProfileBone,
        second: ProfileBone,
    },
}

fn profile_names() -> String {
    let names: Vec<&str> = ProfileBone::ALL.iter().map(|b| b.name()).collect();
    names.join(", ")
}

fn horizontal(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

fn describe_dir(v: Vec3) -> String {
    let axes = [(v.x, "X"), (v.z, "Z")];
    let (c, a) = axes
        .iter()
        .copied()
        .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
        .unwrap();
    format!("{}{a}", if c >= 0.0 { "+" } else { "-" })
}

/// Spread the joints between the hips (exclusive) and the upper chest (inclusive, last) over
/// spine, chest and upper chest.
fn assign_spine(map: &mut BoneMap, path: &[usize]) {
    let m = path.len();
    let (s, c, u) = match m {
        0 => (None, None, None),
        1 => (None, None, Some(path[0])),
        2 => (Some(path[0]), None, Some(path[1])),
        _ => (Some(path[0]), Some(path[m / 2]), Some(path[m - 1])),
    };
    map.set(Spine, s);
    map.set(Chest, c);
    map.set(UpperChest, u);
}

/// Parent/children with depths, for the searches above.
struct Tree<'a> {
    skeleton: &'a Skeleton,
    children: Vec<Vec<usize>>,
    depth: Vec<usize>,
}

impl<'a> Tree<'a> {
    fn new(skeleton: &'a Skeleton) -> Self {
        let n = skeleton.len();
        let mut children = vec![Vec::new(); n];
        let mut depth = vec![0; n];
        for j in 0..n {
            if let Some(p) = skeleton.parents[j] {
                if p < n {
                    children[p].push(j);
                    depth[j] = depth[p] + 1;
                }
            }
        }
        Tree {
            skeleton,
            children,
            depth,
        }
    }

    /// The highest (least deep, then lowest index) candidate strictly below `below`
    /// (anywhere when `below` is `None`).
    fn highest(&self, candidates: &[usize], below: Option<usize>) -> Option<usize> {
        candidates
            .iter()
            .copied()
            .filter(|&c| match below {
                Some(b) => b != c && self.skeleton.is_ancestor_or_self(b, c),
                None => true,
            })
            .min_by_key(|&c| (self.depth[c], c))
    }

    fn lca(&self, mut a: usize, mut b: usize) -> Option<usize> {
        while self.depth[a] > self.depth[b] {
            a = self.skeleton.parents[a]?;
        }
        while self.depth[b] > self.depth[a] {
            b = self.skeleton.parents[b]?;
        }
        while a != b {
            a = self.skeleton.parents[a]?;
            b = self.skeleton.parents[b]?;
        }
        Some(a)
    }

    /// The joints from `top` (exclusive) down to `bottom` (inclusive), top first.
    fn path_below(&self, top: usize, bottom: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut cur = bottom;
        while cur != top {
            out.push(cur);
            match self.skeleton.parents[cur] {
                Some(p) => cur = p,
                None => break,
            }
        }
        out.reverse();
        out
    }

    /// From `start`, follow the child scoring highest to a leaf.
    fn chain(&self, start: usize, score: impl Fn(usize) -> f32) -> Vec<usize> {
        let mut out = vec![start];
        let mut cur = start;
        while let Some(c) = self.children[cur]
            .iter()
            .copied()
            .max_by(|a, b| score(*a).total_cmp(&score(*b)))
        {
            out.push(c);
            cur = c;
        }
        out
    }

    /// An arm from `start` to the hand: the first joint from the third on where the chain
    /// branches (fingers), else the end of the chain reaching farthest.
    fn arm_chain(&self, start: usize, pos: &[Vec3]) -> Vec<usize> {
        let reach = |c: usize| -> f32 {
            let mut best = 0.0f32;
            let mut stack = vec![c];
            while let Some(k) = stack.pop() {
                best = best.max(pos[k].distance(pos[start]));
                stack.extend(self.children[k].iter().copied());
            }
            best
        };
        let mut out = vec![start];
        let mut cur = start;
        loop {
            if out.len() >= 3 && self.children[cur].len() >= 2 {
                break;
            }
            match self.children[cur]
                .iter()
                .copied()
                .max_by(|a, b| reach(*a).total_cmp(&reach(*b)))
            {
                Some(c) => {
                    out.push(c);
                    cur = c;
                }
                None => break,
            }
        }
        out
    }
}
