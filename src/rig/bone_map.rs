//! The bone map: which joint of a character plays each profile bone (METHOD.md §1).
//!
//! Detection works in two stages:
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
use crate::io::FileError;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// For each profile bone, the joint (index into the skeleton) that plays it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoneMap {
    /// Indexed by `ProfileBone::index()`.
    pub joints: [Option<usize>; ProfileBone::COUNT],
    /// The naming convention detection recognised ("mixamo", "cmu", "game_engine",
    /// "makehuman", "reallusion_cc", "blender", "topology", "file").
    pub convention: String,
}

/// A bone map as stored on disk: profile bone names (`"left_hand"`) to joint names.
/// JSON for `.json` files, RON otherwise.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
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

    /// Detect the map from joint names, falling back to topology.
    pub fn detect(skeleton: &Skeleton) -> BoneMap {
        let by_names = BoneMap::detect_by_names(skeleton);
        if LIMB_CORE.iter().all(|b| by_names.get(*b).is_some()) {
            return by_names;
        }
        let by_topology = BoneMap::detect_by_topology(skeleton);
        if by_topology.mapped_count() > by_names.mapped_count() {
            by_topology
        } else {
            by_names
        }
    }

    /// Detection from joint names only (see the module documentation).
    pub fn detect_by_names(skeleton: &Skeleton) -> BoneMap {
        let n = skeleton.len();
        let infos: Vec<NameInfo> = skeleton.names.iter().map(|s| classify(s)).collect();
        let tree = Tree::new(skeleton);
        let candidates = |part: Part, side: Side| -> Vec<usize> {
            (0..n)
                .filter(|&j| infos[j].part == Some(part) && infos[j].side == side)
                .collect()
        };
        let mut map = BoneMap::empty();

        // Limb chains, top-down, each below the previous chosen joint of the chain.
        for (side, bones, parts) in [
            (Side::Left, ARM_LEFT, ARM_PARTS),
            (Side::Right, ARM_RIGHT, ARM_PARTS),
            (Side::Left, LEG_LEFT, LEG_PARTS),
            (Side::Right, LEG_RIGHT, LEG_PARTS),
        ] {
            // The shoulder is chosen after the upper arm (it must be above it).
            let upper = tree.highest(&candidates(parts[1], side), None);
            if let Some(u) = upper {
                let above: Vec<usize> = candidates(parts[0], side)
                    .into_iter()
                    .filter(|&s| s != u && skeleton.is_ancestor_or_self(s, u))
                    .collect();
                map.set(bones[0], tree.highest(&above, None));
            } else {
                map.set(bones[0], tree.highest(&candidates(parts[0], side), None));
            }
            map.set(bones[1], upper);
            let mut last = upper.or(map.get(bones[0]));
            for k in 2..4 {
                let chosen = tree.highest(&candidates(parts[k], side), last);
                map.set(bones[k], chosen);
                if chosen.is_some() {
                    last = chosen;
                }
            }
        }

        // Upper chest: where the arms branch (the shoulders' common ancestor).
        let arm_root = |bones: [ProfileBone; 4]| map.get(bones[0]).or(map.get(bones[1]));
        let arm_roots = [arm_root(ARM_LEFT), arm_root(ARM_RIGHT)];
        let mut upper_chest = match (arm_roots[0], arm_roots[1]) {
            (Some(a), Some(b)) => tree.lca(a, b).filter(|&c| c != a && c != b),
            _ => None,
        };
        // Hips: where the legs and the spine meet.
        let thighs: Vec<usize> = [LeftThigh, RightThigh]
            .iter()
            .filter_map(|b| map.get(*b))
            .collect();
        let mut meet = thighs.clone();
        meet.extend(upper_chest);
        let mut hips = if meet.len() >= 2 {
            meet[1..]
                .iter()
                .try_fold(meet[0], |acc, &j| tree.lca(acc, j))
                .filter(|h| !thighs.contains(h))
        } else {
            None
        };
        if hips.is_none() {
            hips = tree.highest(&candidates(Part::Hips, Side::Centre), None);
        }
        if hips.is_some() && hips == upper_chest {
            // The arms hang from the hips: no spine joints.
            upper_chest = None;
        }
        map.set(Hips, hips);

        // Head and neck.
        let below_chest = upper_chest.or(hips);
        let mut head = tree.highest(&candidates(Part::Head, Side::Centre), below_chest);
        if head.is_none() {
            // No joint named head (Rigify's spine.004..spine.006): the end of the centre
            // chain above the upper chest.
            if let Some(uc) = upper_chest {
                let arms: Vec<usize> = arm_roots.into_iter().flatten().collect();
                let centre = |c: usize| infos[c].side == Side::Centre && !infos[c].excluded;
                let mut cur = tree.children[uc].iter().copied().find(|&c| {
                    centre(c) && arms.iter().all(|&a| !skeleton.is_ancestor_or_self(c, a))
                });
                while let Some(c) = cur {
                    head = Some(c);
                    cur = tree.children[c].iter().copied().find(|&k| centre(k));
                }
            }
        }
        map.set(Head, head);

        // The spine joints between the hips and the upper chest.
        let mut spine_path: Vec<usize> = Vec::new();
        let mut neck_path: Vec<usize> = Vec::new();
        if let (Some(h), Some(uc)) = (hips, upper_chest) {
            if h != uc && skeleton.is_ancestor_or_self(h, uc) {
                spine_path = tree.path_below(h, uc);
            }
            if let Some(hd) = head {
                if skeleton.is_ancestor_or_self(uc, hd) && uc != hd {
                    neck_path = tree.path_below(uc, hd);
                    neck_path.pop();
                }
            }
        } else if let (Some(h), Some(hd)) = (hips, head) {
            // No arms: the path to the head, neck-named joints at its top.
            if skeleton.is_ancestor_or_self(h, hd) && h != hd {
                let mut path = tree.path_below(h, hd);
                path.pop();
                let first_neck = path
                    .iter()
                    .position(|&j| infos[j].part == Some(Part::Neck))
                    .unwrap_or(path.len());
                neck_path = path.split_off(first_neck);
                spine_path = path;
            }
        }
        assign_spine(&mut map, &spine_path);
        let neck = neck_path
            .iter()
            .copied()
            .find(|&j| infos[j].part == Some(Part::Neck))
            .or(neck_path.first().copied());
        map.set(Neck, neck);

        map.convention = convention_of(skeleton, &map, &infos);
        map
    }

    /// Detection from the hierarchy and the rest pose only (see the module documentation).
    pub fn detect_by_topology(skeleton: &Skeleton) -> BoneMap {
        let mut map = BoneMap::empty();
        map.convention = "topology".into();
        if skeleton.is_empty() {
            return map;
        }
        let tree = Tree::new(skeleton);
        let pos: Vec<Vec3> = (0..skeleton.len())
            .map(|j| skeleton.rest_position(j))
            .collect();
        let (min_y, max_y) = pos
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.y), b.max(p.y)));
        let height = (max_y - min_y).max(1e-6);
        // Lowest and highest Y of each joint's subtree.
        let mut lo: Vec<f32> = pos.iter().map(|p| p.y).collect();
        let mut hi = lo.clone();
        for j in (0..skeleton.len()).rev() {
            if let Some(p) = skeleton.parents[j] {
                lo[p] = lo[p].min(lo[j]);
                hi[p] = hi[p].max(hi[j]);
            }
        }
        let y = |j: usize| pos[j].y;
        let is_leg =
            |c: usize, j: usize| lo[c] < y(j) - 0.25 * height && hi[c] < y(j) + 0.1 * height;
        let is_spine =
            |c: usize, j: usize| hi[c] > y(j) + 0.25 * height && lo[c] > y(j) - 0.25 * height;

        // Hips: two legs and a spine among its children (or its pelvis child's children).
        let mut found: Option<(usize, Vec<usize>, usize)> = None;
        for j in 0..skeleton.len() {
            let kids = &tree.children[j];
            let spine = kids.iter().copied().find(|&c| is_spine(c, j));
            let Some(spine) = spine else { continue };
            let mut legs: Vec<usize> = kids.iter().copied().filter(|&c| is_leg(c, j)).collect();
            if legs.len() < 2 {
                for &c in kids {
                    let sub: Vec<usize> = tree.children[c]
                        .iter()
                        .copied()
                        .filter(|&g| is_leg(g, j))
                        .collect();
                    if sub.len() >= 2 {
                        legs = sub;
                        break;
                    }
                }
            }
            if legs.len() >= 2 {
                found = Some((j, legs, spine));
                break;
            }
        }
        let Some((hips, legs, spine_start)) = found else {
            return map;
        };
        map.set(Hips, Some(hips));
        let tiny = 0.02 * height;

        // Leg chains: follow the child reaching lowest, drop leading joints at the hips.
        let mut leg_chains: Vec<Vec<usize>> = legs
            .iter()
            .map(|&l| {
                let mut chain = tree.chain(l, |c| -lo[c]);
                while chain.len() > 1 && pos[chain[0]].distance(pos[hips]) < tiny {
                    chain.remove(0);
                }
                chain
            })
            .collect();
        // Keep the two longest-reaching legs.
        leg_chains.sort_by(|a, b| lo[*a.last().unwrap()].total_cmp(&lo[*b.last().unwrap()]));
        leg_chains.truncate(2);
        let leg_bones: Vec<[Option<usize>; 4]> =
            leg_chains.iter().map(|c| split_leg(c, &pos)).collect();
        // Facing: the feet point forward (default +Z, the glTF convention).
        let mut fwd = Vec3::ZERO;
        for b in &leg_bones {
            if let (Some(f), Some(t)) = (b[2], b[3]) {
                fwd += horizontal(pos[t] - pos[f]);
            }
        }
        let fwd = if fwd.length() > 1e-4 {
            fwd.normalize()
        } else {
            Vec3::Z
        };
        let left = Vec3::Y.cross(fwd);
        let lateral = |j: usize| (pos[j] - pos[hips]).dot(left);
        if leg_bones.len() == 2 {
            let (l, r) = if lateral(leg_chains[0][0]) >= lateral(leg_chains[1][0]) {
                (0, 1)
            } else {
                (1, 0)
            };
            for k in 0..4 {
                map.set(LEG_LEFT[k], leg_bones[l][k]);
                map.set(LEG_RIGHT[k], leg_bones[r][k]);
            }
        }

        // Spine: walk up to the joint two sideways chains (one per side) branch from.
        let lateral_reach = |c: usize, j: usize| -> f32 {
            // Largest signed sideways offset of c's subtree from j, by magnitude.
            let mut best = 0.0f32;
            let mut stack = vec![c];
            while let Some(k) = stack.pop() {
                let d = (pos[k] - pos[j]).dot(left);
                if d.abs() > best.abs() {
                    best = d;
                }
                stack.extend(tree.children[k].iter().copied());
            }
            best
        };
        let mut path = vec![spine_start];
        let mut branch = None;
        loop {
            let j = *path.last().unwrap();
            let kids = &tree.children[j];
            let reach: Vec<(usize, f32)> = kids.iter().map(|&c| (c, lateral_reach(c, j))).collect();
            let l = reach
                .iter()
                .filter(|(_, r)| *r > 0.1 * height)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let r = reach
                .iter()
                .filter(|(_, r)| *r < -0.1 * height)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let (Some(l), Some(r)) = (l, r) {
                branch = Some((j, l.0, r.0));
                break;
            }
            match kids
                .iter()
                .copied()
                .max_by(|a, b| hi[*a].total_cmp(&hi[*b]))
            {
                Some(c) => path.push(c),
                None => break,
            }
        }
        if let Some((chest, l_arm, r_arm)) = branch {
            assign_spine(&mut map, &path);
            for (start, bones) in [(l_arm, ARM_LEFT), (r_arm, ARM_RIGHT)] {
                let chain = tree.arm_chain(start, &pos);
                let mut chain = chain;
                while chain.len() > 1 && pos[chain[0]].distance(pos[chest]) < tiny {
                    chain.remove(0);
                }
                let b = split_arm(&chain, &pos);
                for k in 0..4 {
                    map.set(bones[k], b[k]);
                }
            }
            // Neck and head: the remaining child reaching highest.
            let head_start = tree.children[chest]
                .iter()
                .copied()
                .filter(|&c| c != l_arm && c != r_arm && hi[c] > y(chest))
                .max_by(|a, b| hi[*a].total_cmp(&hi[*b]));
            if let Some(h) = head_start {
                let chain = tree.chain(h, |c| hi[c]);
                match chain.len() {
                    1 => map.set(Head, Some(chain[0])),
                    _ => {
                        map.set(Neck, Some(chain[0]));
                        map.set(Head, Some(chain[1]));
                    }
                }
            }
        }
        map
    }

    /// Warnings about a map: broken chains, a joint playing two bones, left and right
    /// swapped against the rest pose (facing from the toes, else +Z), core bones unmapped.
    pub fn check(&self, skeleton: &Skeleton) -> Vec<String> {
        let mut out = Vec::new();
        let n = skeleton.len();
        let name = |j: usize| skeleton.names[j].as_str();
        for b in ProfileBone::ALL {
            if let Some(j) = self.get(b) {
                if j >= n {
                    out.push(format!(
                        "{} is mapped to joint {j}, but the skeleton has {n} joints",
                        b.name()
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
                        out.push(format!(
                            "joint '{}' plays both {} and {}",
                            name(x),
                            a.name(),
                            b.name()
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
                        out.push(format!(
                            "chain broken: {} ('{}') is not below {} ('{}')",
                            b.name(),
                            name(j),
                            p.name(),
                            name(pj)
                        ));
                    }
                    break;
                }
                up = p.parent();
            }
        }
        // Sides, against the toes' facing: the body frame's facing comes from the labels
        // themselves (left minus right), so it cannot tell they are swapped.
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
        let facing = describe_dir(fwd);
        for b in ProfileBone::ALL {
            if b.side() != Side::Left {
                continue;
            }
            let m = b.mirror();
            let side_of = |j: usize| (skeleton.rest_position(j) - centre).dot(left);
            match (self.get(b), self.get(m)) {
                (Some(l), Some(r)) if side_of(l) + tol < side_of(r) => {
                    out.push(format!(
                        "{} ('{}') is to the character's right of {} ('{}') \
                             (facing {facing}): left and right may be swapped",
                        b.name(),
                        name(l),
                        m.name(),
                        name(r)
                    ));
                }
                (Some(l), None) if side_of(l) < -tol => out.push(format!(
                    "{} ('{}') is on the character's right side (facing {facing})",
                    b.name(),
                    name(l)
                )),
                (None, Some(r)) if side_of(r) > tol => out.push(format!(
                    "{} ('{}') is on the character's left side (facing {facing})",
                    m.name(),
                    name(r)
                )),
                _ => {}
            }
        }
        for b in CORE {
            if self.get(b).is_none() {
                out.push(format!("{} is unmapped", b.name()));
            }
        }
        out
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

    /// Resolve a stored map against a skeleton. Errors name the offending entry.
    pub fn from_file(skeleton: &Skeleton, file: &BoneMapFile) -> Result<BoneMap, String> {
        let mut map = BoneMap::empty();
        map.convention = if file.convention.is_empty() {
            "file".into()
        } else {
            file.convention.clone()
        };
        for (bone, joint) in &file.bones {
            let b = ProfileBone::from_name(bone).ok_or_else(|| {
                let names: Vec<&str> = ProfileBone::ALL.iter().map(|b| b.name()).collect();
                format!(
                    "unknown profile bone '{bone}' (known: {})",
                    names.join(", ")
                )
            })?;
            let j = skeleton
                .find(joint)
                .ok_or_else(|| format!("{bone}: joint '{joint}' is not in the skeleton"))?;
            if let Some(other) = map.bone_of_joint(j) {
                return Err(format!(
                    "joint '{joint}' is mapped to both {} and {bone}",
                    other.name()
                ));
            }
            map.set(b, Some(j));
        }
        Ok(map)
    }

    /// Write the map (JSON for `.json`, RON otherwise) through a temporary file in the same
    /// folder, renamed into place.
    pub fn save(&self, skeleton: &Skeleton, path: &Path) -> Result<(), FileError> {
        let file = self.to_file(skeleton);
        let text = if is_json(path) {
            serde_json::to_string_pretty(&file).map_err(|e| FileError::new(path, e.to_string()))?
        } else {
            ron::ser::to_string_pretty(&file, ron::ser::PrettyConfig::default())
                .map_err(|e| FileError::new(path, e.to_string()))?
        };
        crate::io::write_atomic(path, (text + "\n").as_bytes())
    }

    /// Read a map written by [`BoneMap::save`] (or by hand) and resolve it against `skeleton`.
    pub fn load(skeleton: &Skeleton, path: &Path) -> Result<BoneMap, FileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
        let file: BoneMapFile = if is_json(path) {
            serde_json::from_str(&text)
                .map_err(|e| FileError::new(path, format!("JSON parse error: {e}")))?
        } else {
            ron::from_str(&text)
                .map_err(|e| FileError::new(path, format!("RON parse error: {e}")))?
        };
        BoneMap::from_file(skeleton, &file).map_err(|m| FileError::new(path, m))
    }
}

fn is_json(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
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

/// Thigh, shin, foot, toe from a leg chain (top first).
fn split_leg(chain: &[usize], pos: &[Vec3]) -> [Option<usize>; 4] {
    let g = |k: usize| chain.get(k).copied();
    match chain.len() {
        0..=4 => [g(0), g(1), g(2), g(3)],
        n => {
            // The foot: the first joint from the third on whose next segment is more
            // horizontal than vertical; the knee: the joint nearest mid-height between.
            let foot = (2..n - 1)
                .find(|&k| {
                    let d = pos[chain[k + 1]] - pos[chain[k]];
                    horizontal(d).length() > d.y.abs()
                })
                .unwrap_or(n - 2);
            let mid = 0.5 * (pos[chain[0]].y + pos[chain[foot]].y);
            let knee = (1..foot)
                .min_by(|a, b| {
                    (pos[chain[*a]].y - mid)
                        .abs()
                        .total_cmp(&(pos[chain[*b]].y - mid).abs())
                })
                .unwrap_or(1);
            [g(0), g(knee), g(foot), g(foot + 1)]
        }
    }
}

/// Shoulder, upper arm, forearm, hand from an arm chain (spine end first).
///
/// Three joints are upper arm, forearm, hand. Longer chains (a clavicle, twist joints, a
/// single-finger chain past the hand) are split where the forearm is closest to 0.85 of the
/// upper arm's length, the shoulder being the first joint when the upper arm is the second.
fn split_arm(chain: &[usize], pos: &[Vec3]) -> [Option<usize>; 4] {
    let g = |k: usize| chain.get(k).copied();
    let n = chain.len();
    if n <= 3 {
        return [None, g(0), g(1), g(2)];
    }
    let d = |a: usize, b: usize| pos[chain[a]].distance(pos[chain[b]]);
    let mut best = (f32::MAX, 1, 2, 3);
    for u in 0..2 {
        for e in u + 1..n {
            for h in e + 1..n {
                let upper = d(u, e).max(1e-6);
                let score = (d(e, h) - 0.85 * upper).abs() / upper;
                if score < best.0 {
                    best = (score, u, e, h);
                }
            }
        }
    }
    let (_, u, e, h) = best;
    [if u == 1 { g(0) } else { None }, g(u), g(e), g(h)]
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

// ---------------------------------------------------------------- names

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Hips,
    Spine,
    Neck,
    Head,
    Shoulder,
    UpperArm,
    Forearm,
    Hand,
    Thigh,
    Shin,
    Foot,
    Toe,
}

const ARM_PARTS: [Part; 4] = [Part::Shoulder, Part::UpperArm, Part::Forearm, Part::Hand];
const LEG_PARTS: [Part; 4] = [Part::Thigh, Part::Shin, Part::Foot, Part::Toe];

#[derive(Clone, Debug)]
struct NameInfo {
    side: Side,
    part: Option<Part>,
    /// The side token came last (`upper_arm.L`, `UpperArmL`, `thigh_l`).
    side_suffix: bool,
    /// A twist/end/IK/finger... joint: never a candidate.
    excluded: bool,
}

/// Tokens that make a joint no candidate for any profile bone.
const EXCLUDE: &[&str] = &[
    "twist",
    "roll",
    "end",
    "nub",
    "site",
    "top",
    "tip",
    "ik",
    "pole",
    "target",
    "tgt",
    "ctrl",
    "control",
    "ctl",
    "helper",
    "aux",
    "corrective",
    "share",
    "bend",
    "tweak",
    "mch",
    "org",
    "wgt",
    "vis",
    "finger",
    "fingers",
    "thumb",
    "index",
    "middle",
    "mid",
    "ring",
    "pinky",
    "little",
    "metacarpal",
    "carpal",
    "palm",
    "digit",
    "nail",
    "eye",
    "jaw",
    "tongue",
    "teeth",
    "lip",
    "brow",
    "ear",
    "breast",
    "rib",
    "ribs",
    "pec",
    "hair",
    "weapon",
    "prop",
    "attach",
    "socket",
    "heel",
    "extra",
];
/// Tokens dropped before the key is formed.
const NOISE: &[&str] = &[
    "cc",
    "base",
    "bip",
    "biped",
    "def",
    "joint",
    "jnt",
    "bone",
    "bn",
    "skeleton",
    "skel",
    "mixamorig",
    "rig",
    "armature",
    "sk",
];

fn part_of_key(key: &str) -> Option<Part> {
    Some(match key {
        "hips" | "hip" | "pelvis" | "root" => Part::Hips,
        "spine" | "back" | "lowerback" | "upperback" | "waist" | "chest" | "upperchest"
        | "torso" | "abdomen" => Part::Spine,
        "neck" => Part::Neck,
        "head" => Part::Head,
        "shoulder" | "clavicle" | "collar" | "collarbone" | "clav" => Part::Shoulder,
        "upperarm" | "arm" | "uparm" | "armupper" | "humerus" => Part::UpperArm,
        "forearm" | "lowerarm" | "loarm" | "armlower" | "elbow" => Part::Forearm,
        "hand" | "wrist" => Part::Hand,
        "thigh" | "upleg" | "upperleg" | "legupper" | "femur" => Part::Thigh,
        "shin" | "calf" | "leg" | "lowerleg" | "loleg" | "leglower" | "knee" | "tibia" => {
            Part::Shin
        }
        "foot" | "ankle" => Part::Foot,
        "toe" | "toes" | "ball" => Part::Toe,
        _ => return None,
    })
}

/// Lower-case tokens of a joint name, namespace (`mixamorig:`) removed.
fn tokens(name: &str) -> Vec<String> {
    let base = name.rsplit([':', '|']).next().unwrap_or(name);
    let chars: Vec<char> = base.chars().collect();
    let mut out: Vec<String> = Vec::new();
    let mut cur = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        if let Some(&p) = cur.chars().last().as_ref() {
            let next_lower = chars.get(i + 1).is_some_and(|n| n.is_lowercase());
            let boundary = (c.is_uppercase() && (p.is_lowercase() || p.is_ascii_digit()))
                || (c.is_uppercase() && p.is_uppercase() && next_lower)
                || (c.is_ascii_digit() != p.is_ascii_digit());
            if boundary {
                out.push(std::mem::take(&mut cur));
            }
        }
        cur.push(c);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    let mut res = Vec::new();
    for t in out {
        let t = t.to_lowercase();
        // "leftarm", "rightupleg" written without a boundary.
        let mut split = false;
        for prefix in ["left", "right"] {
            if let Some(rest) = t.strip_prefix(prefix) {
                if !rest.is_empty() && part_of_key(rest).is_some() {
                    res.push(prefix.to_string());
                    res.push(rest.to_string());
                    split = true;
                }
            }
        }
        if !split {
            res.push(t);
        }
    }
    res
}

fn side_of_token(t: &str) -> Option<Side> {
    match t {
        "l" | "left" | "lf" | "lft" => Some(Side::Left),
        "r" | "right" | "rt" | "rgt" => Some(Side::Right),
        _ => None,
    }
}

fn classify(name: &str) -> NameInfo {
    let toks = tokens(name);
    let mut side = Side::Centre;
    let mut side_at = None;
    let mut key = String::new();
    let mut excluded = false;
    for (i, t) in toks.iter().enumerate() {
        if let Some(s) = side_of_token(t) {
            side = s;
            side_at = Some(i);
        } else if EXCLUDE.contains(&t.as_str()) {
            excluded = true;
        } else if !t.chars().all(|c| c.is_ascii_digit()) && !NOISE.contains(&t.as_str()) {
            key.push_str(t);
        }
    }
    let part = if excluded { None } else { part_of_key(&key) };
    // Centre parts must not carry a side (CMU's LHipJoint, MakeHuman's pelvis.L) and limb
    // parts must carry one.
    let part = part.filter(|p| {
        let centre = matches!(p, Part::Hips | Part::Spine | Part::Neck | Part::Head);
        centre == (side == Side::Centre)
    });
    NameInfo {
        side,
        part,
        excluded,
        side_suffix: side_at.is_some_and(|i| {
            i + 1 == toks.len()
                || toks[i + 1..]
                    .iter()
                    .all(|t| t.chars().all(|c| c.is_ascii_digit()))
        }),
    }
}

fn convention_of(skeleton: &Skeleton, map: &BoneMap, infos: &[NameInfo]) -> String {
    let names = &skeleton.names;
    let has = |f: &dyn Fn(&str) -> bool| map.joints.iter().flatten().any(|&j| f(&names[j]));
    let any_joint = |n: &str| names.iter().any(|s| s.eq_ignore_ascii_case(n));
    let conv = if has(&|s| s.to_ascii_lowercase().starts_with("mixamorig")) {
        "mixamo"
    } else if has(&|s| s.starts_with("CC_Base_")) {
        "reallusion_cc"
    } else if any_joint("LowerBack") || any_joint("LHipJoint") {
        "cmu"
    } else if any_joint("LeftUpLeg") && any_joint("LeftToeBase") {
        "mixamo"
    } else if has(&|s| {
        let l = s.to_ascii_lowercase();
        l.starts_with("upperarm0") || l.starts_with("upperleg0") || l.starts_with("spine05")
    }) {
        "makehuman"
    } else if has(&|s| matches!(s, "pelvis" | "thigh_l" | "upperarm_l" | "calf_l")) {
        "game_engine"
    } else if map
        .joints
        .iter()
        .flatten()
        .any(|&j| infos[j].side != Side::Centre && infos[j].side_suffix)
    {
        "blender"
    } else if map.mapped_count() > 0 {
        "generic"
    } else {
        "none"
    };
    conv.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_split_camel_case_and_separators() {
        assert_eq!(tokens("mixamorig:LeftUpLeg"), ["left", "up", "leg"]);
        assert_eq!(tokens("LHipJoint"), ["l", "hip", "joint"]);
        assert_eq!(tokens("upper_arm.L"), ["upper", "arm", "l"]);
        assert_eq!(
            tokens("CC_Base_L_UpperarmTwist01"),
            ["cc", "base", "l", "upperarm", "twist", "01"]
        );
        assert_eq!(tokens("toe1-1.L"), ["toe", "1", "1", "l"]);
        assert_eq!(tokens("UpperArmL"), ["upper", "arm", "l"]);
    }

    #[test]
    fn classify_parts() {
        let c = |n: &str| {
            let i = classify(n);
            (i.part, i.side)
        };
        assert_eq!(c("mixamorig:LeftArm"), (Some(Part::UpperArm), Side::Left));
        assert_eq!(c("LeftForeArm"), (Some(Part::Forearm), Side::Left));
        assert_eq!(c("CC_Base_R_ToeBase"), (Some(Part::Toe), Side::Right));
        assert_eq!(c("CC_Base_R_ToeBaseShareBone").0, None);
        assert_eq!(c("CC_Base_L_UpperarmTwist01").0, None);
        assert_eq!(c("mixamorig:LeftHandIndex1").0, None);
        assert_eq!(c("LHipJoint").0, None);
        assert_eq!(c("pelvis.L").0, None);
        assert_eq!(c("thigh_r"), (Some(Part::Thigh), Side::Right));
        assert_eq!(c("Head_1"), (Some(Part::Head), Side::Centre));
        assert_eq!(c("HeadTop_End").0, None);
    }
}
