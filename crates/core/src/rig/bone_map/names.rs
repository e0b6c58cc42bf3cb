//! Detection from joint names: tokens, sides, a synonym table, chains chosen top-down.

use super::*;

impl BoneMap {
    /// Detection from joint names only (see the module documentation).
    pub fn detect_by_names(skeleton: &Skeleton) -> BoneMap {
        let n = skeleton.len();
        let infos: Vec<NameInfo> = skeleton.names.iter().map(|s| classify(s)).collect();
        let tree = Tree::new(skeleton);
        // A side's joints of a part; where it has none, the joints whose name plays that
        // part in another convention (a shoulder joint is the upper arm where no joint is
        // named one: Xsens's and Second Life's LeftCollar → LeftShoulder → LeftElbow; a side's
        // hip is its thigh: LeftHip → LeftKnee).
        let candidates = |part: Part, side: Side| -> Vec<usize> {
            let primary: Vec<usize> = (0..n)
                .filter(|&j| infos[j].part == Some(part) && infos[j].side == side)
                .collect();
            if !primary.is_empty() {
                return primary;
            }
            (0..n)
                .filter(|&j| infos[j].fallback == Some(part) && infos[j].side == side)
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
}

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
    /// The part the name plays in conventions that name joints rather than bones, taken
    /// where its side has no joint of that part: a shoulder for the upper arm, a side's hip for
    /// the thigh.
    fallback: Option<Part>,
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
    // Second Life's internal skeleton: mPelvis, mShoulderLeft.
    "m",
    // HumanIK's namespace: Character1_LeftUpLeg.
    "character",
];

fn part_of_key(key: &str) -> Option<Part> {
    Some(match key {
        "hips" | "hip" | "pelvis" | "root" => Part::Hips,
        "spine" | "back" | "lowerback" | "upperback" | "waist" | "chest" | "upperchest"
        | "torso" | "abdomen" => Part::Spine,
        "neck" => Part::Neck,
        "head" => Part::Head,
        "shoulder" | "clavicle" | "collar" | "collarbone" | "clav" => Part::Shoulder,
        // Poser and Second Life: lCollar, lShldr, lForeArm.
        "upperarm" | "arm" | "uparm" | "armupper" | "humerus" | "shldr" => Part::UpperArm,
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

/// A joint named as a helper, never a bone's joint (twist, roll, IK, control, …).
pub(super) fn is_helper(name: &str) -> bool {
    classify(name).excluded
}

/// Two joint names that name the same part of the same side (`upperarm01.L`, `upperarm02.L`).
pub(super) fn names_same_part(a: &str, b: &str) -> bool {
    let (a, b) = (classify(a), classify(b));
    a.part.is_some() && a.part == b.part && a.side == b.side
}

/// A joint named as the end of a chain (a BVH `End Site`, `_end`, `_nub`, `_tip`), not a bone.
pub(super) fn is_end_site(name: &str) -> bool {
    tokens(name)
        .iter()
        .any(|t| matches!(t.as_str(), "end" | "nub" | "tip" | "site"))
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
    let fallback = match (key.as_str(), side, excluded) {
        (_, Side::Centre, _) | (_, _, true) => None,
        ("shoulder", ..) => Some(Part::UpperArm),
        ("hip", ..) => Some(Part::Thigh),
        _ => None,
    };
    NameInfo {
        side,
        part,
        excluded,
        fallback,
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
    } else if has(&|s| {
        let l = s.to_ascii_lowercase();
        l.starts_with("character") && l.contains('_')
    }) {
        "humanik"
    } else if any_joint("lShldr") || any_joint("mPelvis") || any_joint("mShoulderLeft") {
        "second_life"
    } else if any_joint("LeftCollar") && any_joint("LeftElbow") {
        "xsens"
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
        // Poser / Second Life, Xsens-style joint names, HumanIK's and Second Life's prefixes.
        assert_eq!(c("lShldr"), (Some(Part::UpperArm), Side::Left));
        assert_eq!(c("rForeArm"), (Some(Part::Forearm), Side::Right));
        assert_eq!(c("mElbowLeft"), (Some(Part::Forearm), Side::Left));
        assert_eq!(c("Character1_LeftUpLeg"), (Some(Part::Thigh), Side::Left));
        assert_eq!(classify("LeftShoulder").fallback, Some(Part::UpperArm));
        assert_eq!(classify("LeftHip").fallback, Some(Part::Thigh));
        assert_eq!(classify("LeftHip").part, None);
        assert_eq!(c("Chest4"), (Some(Part::Spine), Side::Centre));
        assert_eq!(c("thigh.l_Armature"), (Some(Part::Thigh), Side::Left));
    }
}
