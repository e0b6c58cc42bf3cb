//! Bone map detection, checks and file round trips (METHOD.md §1).

use glam::{Quat, Vec3};
use tangent_core::io::bone_map_file::{load_bone_map, save_bone_map};
use tangent_core::rig::bone_map::{FindingKind, Severity};
use tangent_core::rig::{BoneMap, ProfileBone, Skeleton, Transform};

// ------------------------------------------------------------------ builders

/// Joints added by name with world rest positions (identity rotations).
#[derive(Default)]
struct B {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    pos: Vec<Vec3>,
}

impl B {
    fn add(&mut self, name: &str, parent: Option<&str>, pos: [f32; 3]) -> &mut Self {
        let p = parent.map(|p| {
            self.names
                .iter()
                .position(|n| n == p)
                .unwrap_or_else(|| panic!("parent {p} of {name} not added yet"))
        });
        self.names.push(name.to_string());
        self.parents.push(p);
        self.pos.push(Vec3::from(pos));
        self
    }

    /// A chain of joints, each the parent of the next.
    fn chain(&mut self, parent: &str, joints: &[(&str, [f32; 3])]) -> &mut Self {
        let mut p = parent.to_string();
        for (n, x) in joints {
            self.add(n, Some(&p), *x);
            p = n.to_string();
        }
        self
    }

    fn build(&self) -> Skeleton {
        skeleton_from(&self.names, &self.parents, &self.pos)
    }
}

fn skeleton_from(names: &[String], parents: &[Option<usize>], pos: &[Vec3]) -> Skeleton {
    let rest: Vec<Transform> = (0..names.len())
        .map(|j| {
            let t = match parents[j] {
                Some(p) => pos[j] - pos[p],
                None => pos[j],
            };
            Transform::from_translation_rotation(t, Quat::IDENTITY)
        })
        .collect();
    let s = Skeleton::new(names.to_vec(), parents.to_vec(), rest);
    s.validate().unwrap();
    s
}

fn from_fixture(rows: &[(&str, i32, [f32; 3])]) -> Skeleton {
    let names: Vec<String> = rows.iter().map(|r| r.0.to_string()).collect();
    let parents: Vec<Option<usize>> = rows
        .iter()
        .map(|r| if r.1 < 0 { None } else { Some(r.1 as usize) })
        .collect();
    let pos: Vec<Vec3> = rows.iter().map(|r| Vec3::from(r.2)).collect();
    skeleton_from(&names, &parents, &pos)
}

/// Mirror a left-side position to the right (x → −x).
fn m(p: [f32; 3]) -> [f32; 3] {
    [-p[0], p[1], p[2]]
}

// A T-posed body facing +Z, Y up, left at +X.
const HIPS: [f32; 3] = [0.0, 1.0, 0.0];
const CLAV: [f32; 3] = [0.03, 1.45, 0.0];
const UPPER: [f32; 3] = [0.17, 1.45, 0.0];
const UPPER_MID: [f32; 3] = [0.31, 1.45, 0.0];
const ELBOW: [f32; 3] = [0.45, 1.45, 0.0];
const FORE_MID: [f32; 3] = [0.58, 1.45, 0.0];
const WRIST: [f32; 3] = [0.70, 1.45, 0.0];
const FINGER: [f32; 3] = [0.78, 1.45, 0.0];
const FINGER2: [f32; 3] = [0.81, 1.45, 0.0];
const HIP_JOINT: [f32; 3] = [0.0, 1.0, 0.0];
const THIGH: [f32; 3] = [0.1, 0.95, 0.0];
const THIGH_MID: [f32; 3] = [0.1, 0.74, 0.0];
const KNEE: [f32; 3] = [0.1, 0.52, 0.0];
const SHIN_MID: [f32; 3] = [0.1, 0.30, 0.0];
const ANKLE: [f32; 3] = [0.1, 0.08, 0.0];
const TOE: [f32; 3] = [0.1, 0.02, 0.12];
const TOE_END: [f32; 3] = [0.1, 0.02, 0.2];
const NECK: [f32; 3] = [0.0, 1.5, 0.0];
const NECK_MID: [f32; 3] = [0.0, 1.55, 0.0];
const HEAD: [f32; 3] = [0.0, 1.6, 0.0];
const HEAD_TOP: [f32; 3] = [0.0, 1.8, 0.0];

fn spine_pos(k: usize, count: usize) -> [f32; 3] {
    [0.0, 1.05 + 0.35 * k as f32 / (count.max(2) - 1) as f32, 0.0]
}

/// Assert the map names exactly these joints, every other profile bone unmapped.
#[track_caller]
fn assert_map(sk: &Skeleton, map: &BoneMap, expected: &[(ProfileBone, &str)]) {
    let got = map.describe(sk);
    let mut want: Vec<(ProfileBone, Option<String>)> =
        ProfileBone::ALL.iter().map(|&b| (b, None)).collect();
    for (b, n) in expected {
        want[b.index()].1 = Some(n.to_string());
    }
    let diff: Vec<String> = got
        .iter()
        .zip(&want)
        .filter(|(g, w)| g != w)
        .map(|(g, w)| format!("{}: got {:?}, want {:?}", g.0.name(), g.1, w.1))
        .collect();
    assert!(
        diff.is_empty(),
        "bone map differs:\n  {}",
        diff.join("\n  ")
    );
}

/// The 22 bones from a name pattern: `f(bone)`.
fn all_bones(f: impl Fn(ProfileBone) -> String) -> Vec<(ProfileBone, String)> {
    ProfileBone::ALL.iter().map(|&b| (b, f(b))).collect()
}

fn as_refs(v: &[(ProfileBone, String)]) -> Vec<(ProfileBone, &str)> {
    v.iter().map(|(b, s)| (*b, s.as_str())).collect()
}

/// `check` findings other than "... is unmapped".
fn problems(sk: &Skeleton, map: &BoneMap) -> Vec<String> {
    map.check(sk)
        .into_iter()
        .filter(|f| f.kind != FindingKind::Unmapped)
        .map(|f| f.message)
        .collect()
}

use ProfileBone::*;

// ------------------------------------------------------------------ conventions

fn mixamo(prefix: &str) -> Skeleton {
    let n = |s: &str| format!("{prefix}{s}");
    let mut b = B::default();
    b.add(&n("Hips"), None, HIPS);
    b.chain(
        &n("Hips"),
        &[
            (&n("Spine"), spine_pos(0, 3)),
            (&n("Spine1"), spine_pos(1, 3)),
            (&n("Spine2"), spine_pos(2, 3)),
            (&n("Neck"), NECK),
            (&n("Head"), HEAD),
            (&n("HeadTop_End"), HEAD_TOP),
        ],
    );
    for (s, f) in [("Left", 1.0f32), ("Right", -1.0)] {
        let p = |x: [f32; 3]| [x[0] * f, x[1], x[2]];
        b.chain(
            &n("Spine2"),
            &[
                (&n(&format!("{s}Shoulder")), p(CLAV)),
                (&n(&format!("{s}Arm")), p(UPPER)),
                (&n(&format!("{s}ForeArm")), p(ELBOW)),
                (&n(&format!("{s}Hand")), p(WRIST)),
                (&n(&format!("{s}HandIndex1")), p(FINGER)),
                (&n(&format!("{s}HandIndex2")), p(FINGER2)),
            ],
        );
        b.chain(
            &n(&format!("{s}Hand")),
            &[(&n(&format!("{s}HandThumb1")), p([0.74, 1.45, 0.04]))],
        );
        b.chain(
            &n("Hips"),
            &[
                (&n(&format!("{s}UpLeg")), p(THIGH)),
                (&n(&format!("{s}Leg")), p(KNEE)),
                (&n(&format!("{s}Foot")), p(ANKLE)),
                (&n(&format!("{s}ToeBase")), p(TOE)),
                (&n(&format!("{s}Toe_End")), p(TOE_END)),
            ],
        );
    }
    b.build()
}

fn mixamo_expected(prefix: &str) -> Vec<(ProfileBone, String)> {
    all_bones(|b| {
        let s = match b {
            Hips => "Hips".to_string(),
            Spine => "Spine".into(),
            Chest => "Spine1".into(),
            UpperChest => "Spine2".into(),
            Neck => "Neck".into(),
            Head => "Head".into(),
            _ => {
                let side = if b.name().starts_with("left") {
                    "Left"
                } else {
                    "Right"
                };
                let part = match b {
                    LeftShoulder | RightShoulder => "Shoulder",
                    LeftUpperArm | RightUpperArm => "Arm",
                    LeftForearm | RightForearm => "ForeArm",
                    LeftHand | RightHand => "Hand",
                    LeftThigh | RightThigh => "UpLeg",
                    LeftShin | RightShin => "Leg",
                    LeftFoot | RightFoot => "Foot",
                    _ => "ToeBase",
                };
                format!("{side}{part}")
            }
        };
        format!("{prefix}{s}")
    })
}

#[test]
fn mixamo_all_prefixes() {
    for prefix in ["mixamorig:", "mixamorig1:", ""] {
        let sk = mixamo(prefix);
        let map = BoneMap::detect(&sk);
        assert_map(&sk, &map, &as_refs(&mixamo_expected(prefix)));
        assert_eq!(map.convention, "mixamo", "prefix {prefix:?}");
        assert_eq!(map.mapped_count(), 22);
        assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
    }
}

/// Unreal-style: Root above the pelvis, five spine joints, twist joints, IK joints.
fn game_engine(spines: usize) -> Skeleton {
    let mut b = B::default();
    b.add("root", None, [0.0, 0.0, 0.0]);
    b.add("pelvis", Some("root"), HIPS);
    let mut parent = "pelvis".to_string();
    for k in 0..spines {
        let name = format!("spine_{:02}", k + 1);
        b.add(&name, Some(&parent), spine_pos(k, spines));
        parent = name;
    }
    let top = parent;
    b.chain(
        &top,
        &[("neck_01", NECK), ("neck_02", NECK_MID), ("head", HEAD)],
    );
    for (s, f) in [("l", 1.0f32), ("r", -1.0)] {
        let p = |x: [f32; 3]| [x[0] * f, x[1], x[2]];
        let n = |x: &str| format!("{x}_{s}");
        b.chain(
            &top,
            &[
                (&n("clavicle"), p(CLAV)),
                (&n("upperarm"), p(UPPER)),
                (&n("lowerarm"), p(ELBOW)),
                (&n("hand"), p(WRIST)),
                (&n("index_01"), p(FINGER)),
            ],
        );
        // Twist joints hang from the bone they twist; listed first among the children.
        b.add(
            &format!("upperarm_twist_01_{s}"),
            Some(&n("upperarm")),
            p(UPPER_MID),
        );
        b.add(
            &format!("lowerarm_twist_01_{s}"),
            Some(&n("lowerarm")),
            p(FORE_MID),
        );
        b.chain(
            "pelvis",
            &[
                (&n("thigh"), p(THIGH)),
                (&n("calf"), p(KNEE)),
                (&n("foot"), p(ANKLE)),
                (&n("ball"), p(TOE)),
            ],
        );
        b.add(
            &format!("thigh_twist_01_{s}"),
            Some(&n("thigh")),
            p(THIGH_MID),
        );
        b.add(&format!("calf_twist_01_{s}"), Some(&n("calf")), p(SHIN_MID));
    }
    b.add("ik_foot_root", Some("root"), [0.0, 0.0, 0.0]);
    b.add("ik_foot_l", Some("ik_foot_root"), ANKLE);
    b.add("ik_foot_r", Some("ik_foot_root"), m(ANKLE));
    b.add("ik_hand_root", Some("root"), [0.0, 0.0, 0.0]);
    b.add("ik_hand_gun", Some("ik_hand_root"), WRIST);
    b.add("ik_hand_l", Some("ik_hand_gun"), WRIST);
    b.add("ik_hand_r", Some("ik_hand_gun"), m(WRIST));
    b.build()
}

fn game_engine_limbs() -> Vec<(ProfileBone, String)> {
    let mut v = Vec::new();
    for (s, bones) in [
        (
            "l",
            [
                LeftShoulder,
                LeftUpperArm,
                LeftForearm,
                LeftHand,
                LeftThigh,
                LeftShin,
                LeftFoot,
                LeftToe,
            ],
        ),
        (
            "r",
            [
                RightShoulder,
                RightUpperArm,
                RightForearm,
                RightHand,
                RightThigh,
                RightShin,
                RightFoot,
                RightToe,
            ],
        ),
    ] {
        for (b, n) in bones.iter().zip([
            "clavicle", "upperarm", "lowerarm", "hand", "thigh", "calf", "foot", "ball",
        ]) {
            v.push((*b, format!("{n}_{s}")));
        }
    }
    v
}

#[test]
fn game_engine_five_spine_joints() {
    let sk = game_engine(5);
    let map = BoneMap::detect(&sk);
    let mut want = game_engine_limbs();
    want.extend([
        (Hips, "pelvis".to_string()),
        (Spine, "spine_01".into()),
        (Chest, "spine_03".into()),
        (UpperChest, "spine_05".into()),
        (Neck, "neck_01".into()),
        (Head, "head".into()),
    ]);
    assert_map(&sk, &map, &as_refs(&want));
    assert_eq!(map.convention, "game_engine");
    assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
    // Twist joints follow the bone they twist.
    let per_joint = map.bone_per_joint(&sk);
    assert_eq!(
        per_joint[sk.find("upperarm_twist_01_l").unwrap()],
        Some(LeftUpperArm)
    );
    assert_eq!(per_joint[sk.find("neck_02").unwrap()], Some(Neck));
    assert_eq!(per_joint[sk.find("ik_hand_l").unwrap()], None);
}

#[test]
fn game_engine_three_and_two_spine_joints() {
    let sk = game_engine(3);
    let map = BoneMap::detect(&sk);
    assert_eq!(map.get(Spine), sk.find("spine_01"));
    assert_eq!(map.get(Chest), sk.find("spine_02"));
    assert_eq!(map.get(UpperChest), sk.find("spine_03"));
    assert_eq!(map.mapped_count(), 22);

    // Two spine joints: there is no chest, and exactly that stays unmapped.
    let sk = game_engine(2);
    let map = BoneMap::detect(&sk);
    assert_eq!(map.unmapped(), vec![Chest]);
    assert_eq!(map.get(Spine), sk.find("spine_01"));
    assert_eq!(map.get(UpperChest), sk.find("spine_02"));
}

#[test]
fn twist_joints_are_never_chosen() {
    // The twist joint is the *first* child and sits at the same depth as the real forearm.
    let sk = game_engine(3);
    let map = BoneMap::detect(&sk);
    for j in map.joints.iter().flatten() {
        let n = &sk.names[*j];
        assert!(!n.contains("twist") && !n.starts_with("ik_"), "{n} chosen");
    }
}

fn cc_base() -> Skeleton {
    let mut b = B::default();
    b.add("RL_BoneRoot", None, [0.0, 0.0, 0.0]);
    b.add("CC_Base_Hip", Some("RL_BoneRoot"), HIPS);
    b.add("CC_Base_Pelvis", Some("CC_Base_Hip"), HIPS);
    b.chain(
        "CC_Base_Hip",
        &[
            ("CC_Base_Waist", spine_pos(0, 3)),
            ("CC_Base_Spine01", spine_pos(1, 3)),
            ("CC_Base_Spine02", spine_pos(2, 3)),
            ("CC_Base_NeckTwist01", NECK),
            ("CC_Base_NeckTwist02", NECK_MID),
            ("CC_Base_Head", HEAD),
        ],
    );
    for (s, f) in [("L", 1.0f32), ("R", -1.0)] {
        let p = |x: [f32; 3]| [x[0] * f, x[1], x[2]];
        let n = |x: &str| format!("CC_Base_{s}_{x}");
        b.chain(
            "CC_Base_Spine02",
            &[(&n("Clavicle"), p(CLAV)), (&n("Upperarm"), p(UPPER))],
        );
        b.chain(
            &n("Upperarm"),
            &[
                (&n("UpperarmTwist01"), p(UPPER)),
                (&n("UpperarmTwist02"), p(UPPER_MID)),
            ],
        );
        b.chain(&n("Upperarm"), &[(&n("Forearm"), p(ELBOW))]);
        b.chain(&n("Forearm"), &[(&n("ForearmTwist01"), p(ELBOW))]);
        b.chain(&n("Forearm"), &[(&n("ElbowShareBone"), p(ELBOW))]);
        b.chain(
            &n("Forearm"),
            &[(&n("Hand"), p(WRIST)), (&n("Mid1"), p(FINGER))],
        );
        b.add(
            &n("RibsTwist"),
            Some("CC_Base_Spine02"),
            p([0.1, 1.3, 0.05]),
        );
        b.chain("CC_Base_Pelvis", &[(&n("Thigh"), p(THIGH))]);
        b.chain(&n("Thigh"), &[(&n("ThighTwist01"), p(THIGH))]);
        b.chain(&n("Thigh"), &[(&n("Calf"), p(KNEE))]);
        b.chain(&n("Calf"), &[(&n("KneeShareBone"), p(KNEE))]);
        b.chain(&n("Calf"), &[(&n("Foot"), p(ANKLE))]);
        b.chain(&n("Foot"), &[(&n("ToeBaseShareBone"), p(TOE))]);
        b.chain(
            &n("Foot"),
            &[(&n("ToeBase"), p(TOE)), (&n("BigToe1"), p(TOE_END))],
        );
    }
    b.build()
}

fn cc_expected() -> Vec<(ProfileBone, String)> {
    all_bones(|b| {
        let s = if b.name().starts_with("left") {
            "L_"
        } else {
            "R_"
        };
        let n = match b {
            Hips => return "CC_Base_Hip".into(),
            Spine => return "CC_Base_Waist".into(),
            Chest => return "CC_Base_Spine01".into(),
            UpperChest => return "CC_Base_Spine02".into(),
            Neck => return "CC_Base_NeckTwist01".into(),
            Head => return "CC_Base_Head".into(),
            LeftShoulder | RightShoulder => "Clavicle",
            LeftUpperArm | RightUpperArm => "Upperarm",
            LeftForearm | RightForearm => "Forearm",
            LeftHand | RightHand => "Hand",
            LeftThigh | RightThigh => "Thigh",
            LeftShin | RightShin => "Calf",
            LeftFoot | RightFoot => "Foot",
            LeftToe | RightToe => "ToeBase",
        };
        format!("CC_Base_{s}{n}")
    })
}

#[test]
fn reallusion_cc_base() {
    let sk = cc_base();
    let map = BoneMap::detect(&sk);
    assert_map(&sk, &map, &as_refs(&cc_expected()));
    assert_eq!(map.convention, "reallusion_cc");
    assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
}

/// Rigify metarig names: the hips is `spine`, neck and head are `spine.004`..`spine.006`.
fn rigify(prefix: &str) -> Skeleton {
    let n = |s: &str| format!("{prefix}{s}");
    let mut b = B::default();
    b.add(&n("spine"), None, HIPS);
    b.chain(
        &n("spine"),
        &[
            (&n("spine.001"), spine_pos(0, 3)),
            (&n("spine.002"), spine_pos(1, 3)),
            (&n("spine.003"), spine_pos(2, 3)),
            (&n("spine.004"), NECK),
            (&n("spine.005"), NECK_MID),
            (&n("spine.006"), HEAD),
        ],
    );
    for (s, f) in [("L", 1.0f32), ("R", -1.0)] {
        let p = |x: [f32; 3]| [x[0] * f, x[1], x[2]];
        let k = |x: &str| n(&format!("{x}.{s}"));
        b.add(&k("breast"), Some(&n("spine.003")), p([0.1, 1.3, 0.1]));
        b.chain(
            &n("spine.003"),
            &[
                (&k("shoulder"), p(CLAV)),
                (&k("upper_arm"), p(UPPER)),
                (&k("forearm"), p(ELBOW)),
                (&k("hand"), p(WRIST)),
            ],
        );
        b.add(&k("palm.01"), Some(&k("hand")), p(WRIST));
        b.add(&k("f_index.01"), Some(&k("palm.01")), p(FINGER));
        b.add(&k("thumb.01"), Some(&k("hand")), p(FINGER));
        b.add(&k("pelvis"), Some(&n("spine")), p(HIP_JOINT));
        b.chain(
            &n("spine"),
            &[
                (&k("thigh"), p(THIGH)),
                (&k("shin"), p(KNEE)),
                (&k("foot"), p(ANKLE)),
                (&k("toe"), p(TOE)),
            ],
        );
        b.add(&k("heel.02"), Some(&k("foot")), p(ANKLE));
    }
    b.build()
}

fn rigify_expected(prefix: &str) -> Vec<(ProfileBone, String)> {
    all_bones(|b| {
        let s = if b.name().starts_with("left") {
            "L"
        } else {
            "R"
        };
        let n = match b {
            Hips => "spine",
            Spine => "spine.001",
            Chest => "spine.002",
            UpperChest => "spine.003",
            Neck => "spine.004",
            Head => "spine.006",
            LeftShoulder | RightShoulder => "shoulder",
            LeftUpperArm | RightUpperArm => "upper_arm",
            LeftForearm | RightForearm => "forearm",
            LeftHand | RightHand => "hand",
            LeftThigh | RightThigh => "thigh",
            LeftShin | RightShin => "shin",
            LeftFoot | RightFoot => "foot",
            LeftToe | RightToe => "toe",
        };
        if b.side() == tangent_core::rig::profile::Side::Centre {
            format!("{prefix}{n}")
        } else {
            format!("{prefix}{n}.{s}")
        }
    })
}

#[test]
fn blender_rigify_names() {
    for prefix in ["", "DEF-"] {
        let sk = rigify(prefix);
        let map = BoneMap::detect(&sk);
        assert_map(&sk, &map, &as_refs(&rigify_expected(prefix)));
        assert_eq!(map.convention, "blender");
        assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
    }
}

/// Side markers as `_L`/`_R` suffixes, `Left`/`Right` prefixes and `L`/`R` glued on
/// (RobotExpressive's `UpperArmL`).
#[test]
fn blender_side_styles() {
    type Namer = fn(&str, &str) -> String;
    let styles: [(Namer, &str); 4] = [
        (|p, s| format!("{p}_{s}"), "blender"),
        (|p, s| format!("{p}{s}"), "blender"),
        (
            |p, s| format!("{}{p}", if s == "L" { "Left" } else { "Right" }),
            "generic",
        ),
        (
            |p, s| format!("{}_{p}", if s == "L" { "left" } else { "right" }),
            "generic",
        ),
    ];
    for (style, conv) in styles {
        let mut b = B::default();
        b.add("Hips", None, HIPS);
        b.chain(
            "Hips",
            &[
                ("Abdomen", spine_pos(0, 2)),
                ("Torso", spine_pos(1, 2)),
                ("Neck", NECK),
                ("Head", HEAD),
            ],
        );
        for (s, f) in [("L", 1.0f32), ("R", -1.0)] {
            let p = |x: [f32; 3]| [x[0] * f, x[1], x[2]];
            let k = |x: &str| style(x, s);
            b.chain(
                "Torso",
                &[
                    (&k("Shoulder"), p(CLAV)),
                    (&k("UpperArm"), p(UPPER)),
                    (&k("LowerArm"), p(ELBOW)),
                    (&k("Hand"), p(WRIST)),
                ],
            );
            b.chain(
                "Hips",
                &[
                    (&k("UpperLeg"), p(THIGH)),
                    (&k("LowerLeg"), p(KNEE)),
                    (&k("Foot"), p(ANKLE)),
                    (&k("Toe"), p(TOE)),
                ],
            );
        }
        let sk = b.build();
        let map = BoneMap::detect(&sk);
        let mut want = vec![
            (Hips, "Hips".to_string()),
            (Spine, "Abdomen".into()),
            (UpperChest, "Torso".into()),
            (Neck, "Neck".into()),
            (Head, "Head".into()),
        ];
        for (s, bones) in [
            (
                "L",
                [
                    LeftShoulder,
                    LeftUpperArm,
                    LeftForearm,
                    LeftHand,
                    LeftThigh,
                    LeftShin,
                    LeftFoot,
                    LeftToe,
                ],
            ),
            (
                "R",
                [
                    RightShoulder,
                    RightUpperArm,
                    RightForearm,
                    RightHand,
                    RightThigh,
                    RightShin,
                    RightFoot,
                    RightToe,
                ],
            ),
        ] {
            for (b, n) in bones.iter().zip([
                "Shoulder", "UpperArm", "LowerArm", "Hand", "UpperLeg", "LowerLeg", "Foot", "Toe",
            ]) {
                want.push((*b, style(n, s)));
            }
        }
        assert_map(&sk, &map, &as_refs(&want));
        assert_eq!(map.unmapped(), vec![Chest], "two spine joints: no chest");
        assert_eq!(map.convention, conv, "{}", style("Hand", "L"));
    }
}

/// MakeHuman's default rig: `root` is the hips, `spine05` (lowest) .. `spine01`, helper
/// joints `shoulder01`, `upperarm02`, `lowerarm02`, `upperleg02`, `lowerleg02`, `pelvis.L`.
fn makehuman() -> Skeleton {
    let mut b = B::default();
    b.add("root", None, HIPS);
    b.chain(
        "root",
        &[
            ("spine05", spine_pos(0, 5)),
            ("spine04", spine_pos(1, 5)),
            ("spine03", spine_pos(2, 5)),
            ("spine02", spine_pos(3, 5)),
            ("spine01", spine_pos(4, 5)),
            ("neck01", NECK),
            ("neck02", NECK_MID),
            ("neck03", [0.0, 1.57, 0.0]),
            ("head", HEAD),
            ("jaw", [0.0, 1.6, 0.05]),
        ],
    );
    for (s, f) in [("L", 1.0f32), ("R", -1.0)] {
        let p = |x: [f32; 3]| [x[0] * f, x[1], x[2]];
        let k = |x: &str| format!("{x}.{s}");
        b.chain(
            "spine01",
            &[
                (&k("clavicle"), p(CLAV)),
                (&k("shoulder01"), p(UPPER)),
                (&k("upperarm01"), p(UPPER)),
                (&k("upperarm02"), p(UPPER_MID)),
                (&k("lowerarm01"), p(ELBOW)),
                (&k("lowerarm02"), p(FORE_MID)),
                (&k("wrist"), p(WRIST)),
                (&k("metacarpal1"), p(WRIST)),
                (&k("finger2-1"), p(FINGER)),
            ],
        );
        b.add(&k("breast"), Some("spine02"), p([0.1, 1.3, 0.1]));
        b.chain(
            "root",
            &[
                (&k("pelvis"), p(HIP_JOINT)),
                (&k("upperleg01"), p(THIGH)),
                (&k("upperleg02"), p(THIGH_MID)),
                (&k("lowerleg01"), p(KNEE)),
                (&k("lowerleg02"), p(SHIN_MID)),
                (&k("foot"), p(ANKLE)),
                (&k("toe1-1"), p(TOE)),
                (&k("toe1-2"), p(TOE_END)),
            ],
        );
        b.add(&k("toe2-1"), Some(&k("foot")), p([0.12, 0.02, 0.11]));
    }
    b.build()
}

#[test]
fn makehuman_default_rig() {
    let sk = makehuman();
    let map = BoneMap::detect(&sk);
    let want = all_bones(|b| {
        let s = if b.name().starts_with("left") {
            "L"
        } else {
            "R"
        };
        let n = match b {
            Hips => return "root".into(),
            Spine => return "spine05".into(),
            Chest => return "spine03".into(),
            UpperChest => return "spine01".into(),
            Neck => return "neck01".into(),
            Head => return "head".into(),
            LeftShoulder | RightShoulder => "clavicle",
            LeftUpperArm | RightUpperArm => "upperarm01",
            LeftForearm | RightForearm => "lowerarm01",
            LeftHand | RightHand => "wrist",
            LeftThigh | RightThigh => "upperleg01",
            LeftShin | RightShin => "lowerleg01",
            LeftFoot | RightFoot => "foot",
            LeftToe | RightToe => "toe1-1",
        };
        format!("{n}.{s}")
    });
    assert_map(&sk, &map, &as_refs(&want));
    assert_eq!(map.convention, "makehuman");
    assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
}

// ------------------------------------------------------------------ topology

/// A body with joints named `joint_<k>` in a scrambled order (right side first), optionally
/// turned to face −Z. Returns the skeleton and the name of each role.
fn unnamed(face_minus_z: bool) -> (Skeleton, std::collections::HashMap<&'static str, String>) {
    let roles: Vec<(&'static str, Option<&'static str>, [f32; 3])> = vec![
        ("root", None, [0.0, 0.0, 0.0]),
        ("hips", Some("root"), HIPS),
        ("r_thigh", Some("hips"), m(THIGH)),
        ("r_shin", Some("r_thigh"), m(KNEE)),
        ("r_foot", Some("r_shin"), m(ANKLE)),
        ("r_toe", Some("r_foot"), m(TOE)),
        ("spine", Some("hips"), spine_pos(0, 3)),
        ("l_thigh", Some("hips"), THIGH),
        ("l_shin", Some("l_thigh"), KNEE),
        ("l_foot", Some("l_shin"), ANKLE),
        ("l_toe", Some("l_foot"), TOE),
        ("chest", Some("spine"), spine_pos(1, 3)),
        ("upper_chest", Some("chest"), spine_pos(2, 3)),
        ("r_shoulder", Some("upper_chest"), m(CLAV)),
        ("neck", Some("upper_chest"), NECK),
        ("l_shoulder", Some("upper_chest"), CLAV),
        ("r_upper", Some("r_shoulder"), m(UPPER)),
        ("head", Some("neck"), HEAD),
        ("l_upper", Some("l_shoulder"), UPPER),
        ("r_fore", Some("r_upper"), m(ELBOW)),
        ("l_fore", Some("l_upper"), ELBOW),
        ("r_hand", Some("r_fore"), m(WRIST)),
        ("l_hand", Some("l_fore"), WRIST),
        ("r_finger", Some("r_hand"), m(FINGER)),
        ("l_finger", Some("l_hand"), FINGER),
        ("l_thumb", Some("l_hand"), [0.74, 1.45, 0.04]),
    ];
    let turn = |p: [f32; 3]| {
        if face_minus_z {
            [-p[0], p[1], -p[2]]
        } else {
            p
        }
    };
    let mut b = B::default();
    let mut names = std::collections::HashMap::new();
    for (k, (role, parent, pos)) in roles.iter().enumerate() {
        let name = format!("joint_{}", k * 3 + 7);
        names.insert(*role, name.clone());
        b.add(&name, parent.map(|p| names[p].as_str()), turn(*pos));
    }
    (b.build(), names)
}

fn unnamed_expected(
    names: &std::collections::HashMap<&'static str, String>,
) -> Vec<(ProfileBone, String)> {
    let roles = [
        (Hips, "hips"),
        (Spine, "spine"),
        (Chest, "chest"),
        (UpperChest, "upper_chest"),
        (Neck, "neck"),
        (Head, "head"),
        (LeftShoulder, "l_shoulder"),
        (LeftUpperArm, "l_upper"),
        (LeftForearm, "l_fore"),
        (LeftHand, "l_hand"),
        (RightShoulder, "r_shoulder"),
        (RightUpperArm, "r_upper"),
        (RightForearm, "r_fore"),
        (RightHand, "r_hand"),
        (LeftThigh, "l_thigh"),
        (LeftShin, "l_shin"),
        (LeftFoot, "l_foot"),
        (LeftToe, "l_toe"),
        (RightThigh, "r_thigh"),
        (RightShin, "r_shin"),
        (RightFoot, "r_foot"),
        (RightToe, "r_toe"),
    ];
    roles.iter().map(|(b, r)| (*b, names[r].clone())).collect()
}

#[test]
fn unnamed_joints_by_topology() {
    for face_minus_z in [false, true] {
        let (sk, names) = unnamed(face_minus_z);
        let map = BoneMap::detect(&sk);
        assert_eq!(map.convention, "topology");
        assert_map(&sk, &map, &as_refs(&unnamed_expected(&names)));
        assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
        let f = map.facing(&sk);
        assert!(
            (f.z - if face_minus_z { -1.0 } else { 1.0 }).abs() < 1e-3,
            "{f}"
        );
    }
}

// ------------------------------------------------------------------ real characters

#[test]
fn real_mh_cmu_rig() {
    let sk = from_fixture(MH_CMU);
    let map = BoneMap::detect(&sk);
    let want = all_bones(|b| {
        let side = if b.name().starts_with("left") {
            "Left"
        } else {
            "Right"
        };
        let n = match b {
            Hips => return "Hips".into(),
            Spine => return "LowerBack".into(),
            Chest => return "Spine".into(),
            UpperChest => return "Spine1".into(),
            Neck => return "Neck".into(),
            Head => return "Head".into(),
            LeftShoulder | RightShoulder => "Shoulder",
            LeftUpperArm | RightUpperArm => "Arm",
            LeftForearm | RightForearm => "ForeArm",
            LeftHand | RightHand => "Hand",
            LeftThigh | RightThigh => "UpLeg",
            LeftShin | RightShin => "Leg",
            LeftFoot | RightFoot => "Foot",
            LeftToe | RightToe => "ToeBase",
        };
        format!("{side}{n}")
    });
    assert_map(&sk, &map, &as_refs(&want));
    assert_eq!(map.convention, "cmu");
    assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
    // LHipJoint and Neck1 follow the hips and the neck.
    let per_joint = map.bone_per_joint(&sk);
    assert_eq!(per_joint[sk.find("LHipJoint").unwrap()], Some(Hips));
    assert_eq!(per_joint[sk.find("Neck1").unwrap()], Some(Neck));
}

#[test]
fn real_mh_game_engine_rig() {
    let sk = from_fixture(MH_GAME_ENGINE);
    let map = BoneMap::detect(&sk);
    let mut want = game_engine_limbs();
    want.extend([
        (Hips, "pelvis".to_string()),
        (Spine, "spine_01".into()),
        (Chest, "spine_02".into()),
        (UpperChest, "spine_03".into()),
        (Neck, "neck_01".into()),
        (Head, "head".into()),
    ]);
    assert_map(&sk, &map, &as_refs(&want));
    assert_eq!(map.convention, "game_engine");
    assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
}

#[test]
fn real_mh_mixamo_rig() {
    let sk = from_fixture(MH_MIXAMO);
    let map = BoneMap::detect(&sk);
    assert_map(&sk, &map, &as_refs(&mixamo_expected("mixamorig:")));
    assert_eq!(map.convention, "mixamo");
    assert!(map.check(&sk).is_empty(), "{:?}", map.check(&sk));
}

#[test]
fn real_cesium_man_by_topology() {
    let sk = from_fixture(CESIUM_MAN);
    let map = BoneMap::detect(&sk);
    assert_eq!(map.convention, "topology");
    assert_map(
        &sk,
        &map,
        &[
            (Hips, "Skeleton_torso_joint_1"),
            (Spine, "Skeleton_torso_joint_2"),
            (UpperChest, "torso_joint_3"),
            (Neck, "Skeleton_neck_joint_1"),
            (Head, "Skeleton_neck_joint_2"),
            (LeftUpperArm, "Skeleton_arm_joint_L__4_"),
            (LeftForearm, "Skeleton_arm_joint_L__3_"),
            (LeftHand, "Skeleton_arm_joint_L__2_"),
            (RightUpperArm, "Skeleton_arm_joint_R"),
            (RightForearm, "Skeleton_arm_joint_R__2_"),
            (RightHand, "Skeleton_arm_joint_R__3_"),
            (LeftThigh, "leg_joint_L_1"),
            (LeftShin, "leg_joint_L_2"),
            (LeftFoot, "leg_joint_L_3"),
            (LeftToe, "leg_joint_L_5"),
            (RightThigh, "leg_joint_R_1"),
            (RightShin, "leg_joint_R_2"),
            (RightFoot, "leg_joint_R_3"),
            (RightToe, "leg_joint_R_5"),
        ],
    );
    // Three joints per arm and two between hips and arms: no shoulders, no chest.
    assert_eq!(map.unmapped(), vec![Chest, LeftShoulder, RightShoulder]);
    assert!(problems(&sk, &map).is_empty(), "{:?}", map.check(&sk));
    assert!(map.facing(&sk).z > 0.9);
}

#[test]
fn real_robot_expressive() {
    let sk = from_fixture(ROBOT_EXPRESSIVE);
    let map = BoneMap::detect(&sk);
    // The legs hang from `Body`, not from `Hips`; the feet hang from the armature root (IK),
    // not from the lower legs; there is no hand joint (three palms hang from the forearm).
    assert_map(
        &sk,
        &map,
        &[
            (Hips, "Body"),
            (Spine, "Hips"),
            (Chest, "Abdomen"),
            (UpperChest, "Torso_1"),
            (Neck, "Neck"),
            (Head, "Head_1"),
            (LeftShoulder, "ShoulderL"),
            (LeftUpperArm, "UpperArmL"),
            (LeftForearm, "LowerArmL"),
            (RightShoulder, "ShoulderR"),
            (RightUpperArm, "UpperArmR"),
            (RightForearm, "LowerArmR"),
            (LeftThigh, "UpperLegL"),
            (LeftShin, "LowerLegL"),
            (RightThigh, "UpperLegR"),
            (RightShin, "LowerLegR"),
        ],
    );
    assert_eq!(map.convention, "blender");
    assert!(problems(&sk, &map).is_empty(), "{:?}", map.check(&sk));
}

/// Joint names and parents from a BVH HIERARCHY (offsets in centimetres, Y up).
fn bvh_skeleton(path: &str) -> Skeleton {
    let text = std::fs::read_to_string(path).unwrap();
    let hierarchy = text.split("MOTION").next().unwrap();
    let mut names = Vec::new();
    let mut parents: Vec<Option<usize>> = Vec::new();
    let mut offsets: Vec<Vec3> = Vec::new();
    let mut stack: Vec<Option<usize>> = Vec::new();
    let mut pending: Option<Option<usize>> = None;
    let mut toks = hierarchy.split_whitespace();
    while let Some(t) = toks.next() {
        match t {
            "ROOT" | "JOINT" => {
                names.push(toks.next().unwrap().to_string());
                parents.push(stack.iter().rev().flatten().next().copied());
                offsets.push(Vec3::ZERO);
                pending = Some(Some(names.len() - 1));
            }
            "End" => pending = Some(None),
            "{" => stack.push(pending.take().unwrap()),
            "}" => {
                stack.pop();
            }
            "OFFSET" => {
                let v: Vec<f32> = (0..3)
                    .map(|_| toks.next().unwrap().parse().unwrap())
                    .collect();
                if let Some(Some(j)) = stack.last() {
                    offsets[*j] = Vec3::new(v[0], v[1], v[2]) * 0.01;
                }
            }
            _ => {}
        }
    }
    let mut pos = offsets.clone();
    for j in 0..pos.len() {
        if let Some(p) = parents[j] {
            pos[j] = pos[p] + offsets[j];
        }
    }
    skeleton_from(&names, &parents, &pos)
}

#[test]
fn real_cc_base_bvh_motions() {
    let dir = tangent_testkit::workspace().join("../shared/data/motions");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("skipping: {} not found", dir.display());
        return;
    };
    let mut files: Vec<_> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for f in files {
        let sk = bvh_skeleton(f.to_str().unwrap());
        let map = BoneMap::detect(&sk);
        assert_map(&sk, &map, &as_refs(&cc_expected()));
        assert_eq!(map.convention, "reallusion_cc", "{}", f.display());
        assert!(
            map.check(&sk).is_empty(),
            "{}: {:?}",
            f.display(),
            map.check(&sk)
        );
        for j in map.joints.iter().flatten() {
            assert!(!sk.names[*j].contains("Twist") || sk.names[*j].contains("NeckTwist01"));
        }
    }
}

// ------------------------------------------------------------------ checks

#[test]
fn check_reports_swapped_sides_and_broken_chains() {
    let sk = mixamo("mixamorig:");
    let mut map = BoneMap::detect(&sk);
    let (l, r) = (map.get(LeftHand), map.get(RightHand));
    map.set(LeftHand, r);
    map.set(RightHand, l);
    let w = map.check(&sk);
    assert!(
        w.iter().any(|w| w.kind == FindingKind::SidesSwapped
            && w.severity == Severity::Error
            && w.message.contains("left_hand")
            && w.message.contains("swapped")),
        "{w:?}"
    );
    assert!(
        w.iter().any(|w| w.kind == FindingKind::ChainBroken
            && w.severity == Severity::Error
            && w.message.contains("chain broken")
            && w.message.contains("left_hand")),
        "{w:?}"
    );

    let mut map = BoneMap::detect(&sk);
    map.set(LeftForearm, map.get(LeftUpperArm));
    let w = map.errors(&sk);
    assert!(
        w.iter()
            .any(|w| w.kind == FindingKind::JointTwice && w.message.contains("plays both")),
        "{w:?}"
    );

    // The hips on a toe: the spine and both thighs are no longer below the hips.
    let mut map = BoneMap::detect(&sk);
    map.set(LeftToe, None);
    map.set(Hips, sk.find("mixamorig:LeftToeBase"));
    let w = map.errors(&sk);
    assert!(
        w.iter().all(|w| w.kind == FindingKind::ChainBroken) && w.len() == 3,
        "{w:?}"
    );
    assert_eq!(
        w[0].message,
        "chain broken: spine ('mixamorig:Spine') is not below hips ('mixamorig:LeftToeBase')"
    );

    // A joint past the skeleton (a map made for another one).
    let mut map = BoneMap::detect(&sk);
    map.set(Head, Some(sk.len() + 3));
    let w = map.check(&sk);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].kind, FindingKind::JointOutOfRange);
    assert!(w[0].is_error());

    let mut map = BoneMap::detect(&sk);
    map.set(LeftFoot, None);
    let w = map.check(&sk);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].message, "left_foot is unmapped");
    assert_eq!(w[0].severity, Severity::Warning);
    assert!(map.errors(&sk).is_empty());
}

#[test]
fn swapped_sides_without_toes_to_face_by_are_only_a_warning() {
    let sk = mixamo("mixamorig:");
    let mut map = BoneMap::detect(&sk);
    map.set(LeftToe, None);
    map.set(RightToe, None);
    let (l, r) = (map.get(LeftUpperArm), map.get(RightUpperArm));
    map.set(LeftUpperArm, r);
    map.set(RightUpperArm, l);
    let swapped: Vec<_> = map
        .check(&sk)
        .into_iter()
        .filter(|f| f.kind == FindingKind::SidesSwapped)
        .collect();
    assert!(!swapped.is_empty());
    assert!(
        swapped
            .iter()
            .all(|f| f.severity == Severity::Warning && f.message.contains("facing assumed +Z")),
        "{swapped:?}"
    );
}

/// Every body and motion skeleton of the shared data and the built-ins: the detected map has
/// no error (scenes would refuse it).
#[test]
fn detected_maps_of_real_characters_and_motions_have_no_errors() {
    let shared = tangent_testkit::workspace().join("../shared/data");
    let mut files: Vec<std::path::PathBuf> = tangent_core::io::builtin::BUILTINS
        .iter()
        .map(|(name, ..)| format!("builtin:{name}").into())
        .collect();
    for sub in ["characters", "motions", "motions/bandai"] {
        let Ok(entries) = std::fs::read_dir(shared.join(sub)) else {
            eprintln!("skipping {sub}: {} not found", shared.display());
            continue;
        };
        let mut found: Vec<_> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.extension()
                    .is_some_and(|e| e == "glb" || e == "gltf" || e == "bvh")
            })
            .collect();
        found.sort();
        files.extend(found);
    }
    let mut bad = Vec::new();
    for f in &files {
        let skeleton = if f.extension().is_some_and(|e| e == "bvh") {
            tangent_core::io::load::load_motion(f, None)
                .unwrap()
                .performer
                .skeleton
        } else {
            tangent_core::io::load::load_character(f)
                .unwrap()
                .character
                .skeleton
        };
        let errors = BoneMap::detect(&skeleton).errors(&skeleton);
        if !errors.is_empty() {
            bad.push(format!("{}: {errors:?}", f.display()));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn describe_lists_every_bone() {
    let sk = game_engine(2);
    let map = BoneMap::detect(&sk);
    let d = map.describe(&sk);
    assert_eq!(d.len(), 22);
    assert_eq!(d[0], (Hips, Some("pelvis".to_string())));
    assert_eq!(d[Chest.index()], (Chest, None));
}

// ------------------------------------------------------------------ files

#[test]
fn save_load_round_trip_json_and_ron() {
    let dir = tempfile::tempdir().unwrap();
    for sk in [
        mixamo("mixamorig:"),
        game_engine(2),
        from_fixture(CESIUM_MAN),
    ] {
        let map = BoneMap::detect(&sk);
        for ext in ["json", "ron"] {
            let path = dir.path().join(format!("map.{ext}"));
            save_bone_map(&map, &sk, &path).unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(text.contains("\"left_hand\""), "{text}");
            if ext == "json" {
                assert!(text.trim_start().starts_with('{'));
            } else {
                assert!(text.contains("bones:"), "{text}");
            }
            let back = load_bone_map(&sk, &path).unwrap();
            assert_eq!(back, map);
        }
    }
    // No temporary files left behind.
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn load_hand_written_files() {
    let dir = tempfile::tempdir().unwrap();
    let sk = game_engine(3);
    let path = dir.path().join("hand.ron");
    std::fs::write(
        &path,
        r#"(bones: {"hips": "pelvis", "left_hand": "hand_l"})"#,
    )
    .unwrap();
    let map = load_bone_map(&sk, &path).unwrap();
    assert_eq!(map.convention, "file");
    assert_eq!(map.mapped_count(), 2);
    assert_eq!(map.get(LeftHand), sk.find("hand_l"));
}

#[test]
fn load_errors_name_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let sk = game_engine(3);
    let err = |name: &str, text: &str| -> String {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let e = load_bone_map(&sk, &path).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
        e
    };
    let e = err(
        "a.json",
        r#"{"convention": "x", "bones": {"left_paw": "hand_l"}}"#,
    );
    assert!(e.contains("unknown profile bone 'left_paw'"), "{e}");
    let e = err(
        "b.json",
        r#"{"convention": "x", "bones": {"left_hand": "Hand_L_missing"}}"#,
    );
    assert!(e.contains("'Hand_L_missing' is not in the skeleton"), "{e}");
    let e = err(
        "c.json",
        "{\"convention\": \"x\",\n \"bones\": {\"left_hand\" \"hand_l\"}}",
    );
    assert!(e.contains("line 2"), "{e}");
    let e = err("d.ron", "(convention: \"x\",\n bones: {\"left_hand\": })");
    assert!(e.contains("RON parse error") && e.contains('2'), "{e}");
    let e = err(
        "e.ron",
        r#"(bones: {"left_hand": "hand_l", "right_hand": "hand_l"})"#,
    );
    assert!(e.contains("both"), "{e}");
    let missing = dir.path().join("missing.ron");
    let e = load_bone_map(&sk, &missing).unwrap_err().to_string();
    assert!(
        e.contains("missing.ron") && e.contains("cannot read"),
        "{e}"
    );
}

// ------------------------------------------------------------------ fixtures
// Extracted from the GLB JSON chunks in shared/data/characters (world rest positions with the
// nodes above the skeleton baked in), by a short python script reading bytes 20..20+len.

/// `CesiumMan.glb`: skin joints (topological order), parent index (-1: root), world rest position.
const CESIUM_MAN: &[(&str, i32, [f32; 3])] = &[
    ("Skeleton_torso_joint_1", -1, [0.0050, 0.6790, 0.0000]),
    ("Skeleton_torso_joint_2", 0, [0.0050, 0.8240, 0.0110]),
    ("leg_joint_L_1", 0, [0.0730, 0.6141, 0.0237]),
    ("leg_joint_R_1", 0, [-0.0630, 0.6141, 0.0237]),
    ("torso_joint_3", 1, [0.0050, 1.0741, -0.0042]),
    ("leg_joint_L_2", 2, [0.0821, 0.3519, 0.0682]),
    ("leg_joint_R_2", 3, [-0.0721, 0.3519, 0.0682]),
    ("Skeleton_neck_joint_1", 4, [0.0050, 1.1380, 0.0065]),
    ("Skeleton_arm_joint_L__4_", 4, [0.0960, 1.0740, -0.0043]),
    ("Skeleton_arm_joint_R", 4, [-0.0860, 1.0740, -0.0043]),
    ("leg_joint_L_3", 5, [0.0835, 0.0858, -0.0046]),
    ("leg_joint_R_3", 6, [-0.0735, 0.0858, -0.0045]),
    ("Skeleton_neck_joint_2", 7, [0.0050, 1.1900, 0.0085]),
    ("Skeleton_arm_joint_L__3_", 8, [0.3115, 0.9645, -0.0160]),
    ("Skeleton_arm_joint_R__2_", 9, [-0.3015, 0.9645, -0.0160]),
    ("leg_joint_L_5", 10, [0.0846, 0.0212, 0.0269]),
    ("leg_joint_R_5", 11, [-0.0746, 0.0212, 0.0269]),
    ("Skeleton_arm_joint_L__2_", 13, [0.4545, 0.8750, 0.0665]),
    ("Skeleton_arm_joint_R__3_", 14, [-0.4445, 0.8750, 0.0665]),
];

/// `MH_adult_male_cmu_rig.glb`: skin joints (topological order), parent index (-1: root), world rest position.
const MH_CMU: &[(&str, i32, [f32; 3])] = &[
    ("Hips", -1, [0.0000, 0.1053, 0.0031]),
    ("LowerBack", 0, [-0.0000, 0.1928, -0.0288]),
    ("LHipJoint", 0, [0.0000, 0.1053, 0.0031]),
    ("RHipJoint", 0, [0.0000, 0.1053, 0.0031]),
    ("Spine", 1, [0.0000, 0.3225, -0.0285]),
    ("LeftUpLeg", 2, [0.1085, 0.1003, -0.0076]),
    ("RightUpLeg", 3, [-0.1085, 0.1003, -0.0076]),
    ("Spine1", 4, [0.0000, 0.4580, -0.0501]),
    ("LeftLeg", 5, [0.1513, -0.3136, 0.0269]),
    ("RightLeg", 6, [-0.1513, -0.3136, 0.0269]),
    ("Neck", 7, [0.0000, 0.6654, 0.0115]),
    ("LeftShoulder", 7, [0.0228, 0.5909, 0.0224]),
    ("LeftFoot", 8, [0.1978, -0.7472, 0.0152]),
    ("RightShoulder", 7, [-0.0228, 0.5909, 0.0224]),
    ("RightFoot", 9, [-0.1978, -0.7472, 0.0152]),
    ("Neck1", 10, [0.0021, 0.7091, 0.0275]),
    ("LeftArm", 11, [0.1865, 0.5608, 0.0178]),
    ("LeftToeBase", 12, [0.2123, -0.7918, 0.1554]),
    ("RightArm", 13, [-0.1865, 0.5608, 0.0178]),
    ("RightToeBase", 14, [-0.2123, -0.7918, 0.1554]),
    ("Head", 15, [0.0000, 0.7620, 0.0476]),
    ("LeftForeArm", 16, [0.3522, 0.3709, 0.0156]),
    ("RightForeArm", 18, [-0.3522, 0.3709, 0.0156]),
    ("LeftHand", 21, [0.4868, 0.2422, 0.2076]),
    ("RightHand", 22, [-0.4868, 0.2422, 0.2076]),
    ("LThumb", 23, [0.4880, 0.2356, 0.2563]),
    ("LeftFingerBase", 23, [0.4985, 0.2259, 0.2372]),
    ("RThumb", 24, [-0.4880, 0.2356, 0.2563]),
    ("RightFingerBase", 24, [-0.4985, 0.2259, 0.2372]),
    ("LeftHandFinger1", 26, [0.5170, 0.2016, 0.3129]),
    ("RightHandFinger1", 28, [-0.5170, 0.2016, 0.3129]),
];

/// `MH_short_heavy_female_game_engine_rig.glb`: skin joints (topological order), parent index (-1: root), world rest position.
const MH_GAME_ENGINE: &[(&str, i32, [f32; 3])] = &[
    ("Root", -1, [0.0000, -0.8183, -0.0269]),
    ("pelvis", 0, [-0.0000, -0.1123, 0.0219]),
    ("thigh_l", 1, [0.0883, -0.1228, 0.0164]),
    ("thigh_r", 1, [-0.0883, -0.1228, 0.0164]),
    ("spine_01", 1, [-0.0000, -0.0448, -0.0209]),
    ("calf_l", 2, [0.1252, -0.4007, 0.0449]),
    ("calf_r", 3, [-0.1252, -0.4007, 0.0449]),
    ("spine_02", 4, [-0.0000, 0.0139, -0.0003]),
    ("foot_l", 5, [0.1530, -0.7543, 0.0283]),
    ("foot_r", 6, [-0.1530, -0.7543, 0.0283]),
    ("spine_03", 7, [-0.0000, 0.0984, 0.0110]),
    ("ball_l", 8, [0.1594, -0.8078, 0.1295]),
    ("ball_r", 9, [-0.1594, -0.8078, 0.1295]),
    ("clavicle_l", 10, [0.0208, 0.2951, 0.0155]),
    ("clavicle_r", 10, [-0.0208, 0.2951, 0.0155]),
    ("neck_01", 10, [-0.0000, 0.3586, -0.0012]),
    ("upperarm_l", 13, [0.1441, 0.2806, 0.0195]),
    ("upperarm_r", 14, [-0.1441, 0.2806, 0.0195]),
    ("head", 15, [0.0000, 0.4565, 0.0402]),
    ("lowerarm_l", 16, [0.2852, 0.1269, 0.0229]),
    ("lowerarm_r", 17, [-0.2852, 0.1269, 0.0229]),
    ("hand_l", 19, [0.3810, 0.0218, 0.1331]),
    ("hand_r", 20, [-0.3810, 0.0218, 0.1331]),
    ("index_01_l", 21, [0.4050, -0.0160, 0.2114]),
    ("index_01_r", 22, [-0.4050, -0.0160, 0.2114]),
    ("middle_01_l", 21, [0.4189, -0.0242, 0.1956]),
    ("middle_01_r", 22, [-0.4189, -0.0242, 0.1956]),
    ("pinky_01_l", 21, [0.4262, -0.0369, 0.1645]),
    ("pinky_01_r", 22, [-0.4262, -0.0369, 0.1645]),
    ("ring_01_l", 21, [0.4250, -0.0303, 0.1810]),
    ("ring_01_r", 22, [-0.4250, -0.0303, 0.1810]),
    ("thumb_01_l", 21, [0.3819, 0.0139, 0.1697]),
    ("thumb_01_r", 22, [-0.3819, 0.0139, 0.1697]),
    ("index_02_l", 23, [0.4078, -0.0295, 0.2282]),
    ("index_02_r", 24, [-0.4078, -0.0295, 0.2282]),
    ("middle_02_l", 25, [0.4247, -0.0472, 0.2119]),
    ("middle_02_r", 26, [-0.4247, -0.0472, 0.2119]),
    ("pinky_02_l", 27, [0.4311, -0.0534, 0.1698]),
    ("pinky_02_r", 28, [-0.4311, -0.0534, 0.1698]),
    ("ring_02_l", 29, [0.4327, -0.0517, 0.1920]),
    ("ring_02_r", 30, [-0.4327, -0.0517, 0.1920]),
    ("thumb_02_l", 31, [0.3641, 0.0058, 0.1871]),
    ("thumb_02_r", 32, [-0.3641, 0.0058, 0.1871]),
    ("index_03_l", 33, [0.4073, -0.0439, 0.2413]),
    ("index_03_r", 34, [-0.4073, -0.0439, 0.2413]),
    ("middle_03_l", 35, [0.4269, -0.0663, 0.2257]),
    ("middle_03_r", 36, [-0.4269, -0.0663, 0.2257]),
    ("pinky_03_l", 37, [0.4325, -0.0659, 0.1741]),
    ("pinky_03_r", 38, [-0.4325, -0.0659, 0.1741]),
    ("ring_03_l", 39, [0.4361, -0.0700, 0.2016]),
    ("ring_03_r", 40, [-0.4361, -0.0700, 0.2016]),
    ("thumb_03_l", 41, [0.3536, -0.0071, 0.2126]),
    ("thumb_03_r", 42, [-0.3536, -0.0071, 0.2126]),
];

/// `MH_child_mixamo_rig.glb`: skin joints (topological order), parent index (-1: root), world rest position.
const MH_MIXAMO: &[(&str, i32, [f32; 3])] = &[
    ("mixamorig:Hips", -1, [0.0016, -0.1183, 0.0186]),
    ("mixamorig:Spine", 0, [-0.0000, -0.0391, 0.0156]),
    ("mixamorig:LeftUpLeg", 0, [0.0794, -0.1464, 0.0132]),
    ("mixamorig:RightUpLeg", 0, [-0.0794, -0.1464, 0.0132]),
    ("mixamorig:Spine1", 1, [-0.0000, 0.0451, 0.0059]),
    ("mixamorig:LeftLeg", 2, [0.1125, -0.4519, 0.0414]),
    ("mixamorig:RightLeg", 3, [-0.1125, -0.4519, 0.0414]),
    ("mixamorig:Spine2", 4, [0.0000, 0.1485, -0.0361]),
    ("mixamorig:LeftFoot", 5, [0.1488, -0.7675, 0.0116]),
    ("mixamorig:RightFoot", 6, [-0.1488, -0.7675, 0.0116]),
    ("mixamorig:Neck", 7, [0.0000, 0.2729, 0.0069]),
    ("mixamorig:LeftShoulder", 7, [0.0511, 0.2536, 0.0175]),
    ("mixamorig:LeftToeBase", 8, [0.1461, -0.7994, 0.1136]),
    ("mixamorig:RightShoulder", 7, [-0.0462, 0.2477, 0.0108]),
    ("mixamorig:RightToeBase", 9, [-0.1461, -0.7994, 0.1136]),
    ("mixamorig:Head", 10, [0.0005, 0.3142, 0.0188]),
    ("mixamorig:LeftArm", 11, [0.1300, 0.1953, 0.0126]),
    ("mixamorig:RightArm", 13, [-0.1300, 0.1953, 0.0126]),
    ("mixamorig:LeftForeArm", 16, [0.2527, 0.0573, 0.0087]),
    ("mixamorig:RightForeArm", 17, [-0.2527, 0.0573, 0.0087]),
    ("mixamorig:LeftHand", 18, [0.3473, -0.0324, 0.1420]),
    ("mixamorig:RightHand", 19, [-0.3473, -0.0324, 0.1420]),
    ("mixamorig:LeftHandIndex1", 20, [0.3689, -0.0603, 0.2157]),
    ("mixamorig:LeftHandMiddle1", 20, [0.3814, -0.0691, 0.2025]),
    ("mixamorig:LeftHandPinky1", 20, [0.3883, -0.0826, 0.1750]),
    ("mixamorig:LeftHandRing1", 20, [0.3872, -0.0754, 0.1895]),
    ("mixamorig:LeftHandThumb1", 20, [0.3494, -0.0361, 0.1765]),
    ("mixamorig:RightHandIndex1", 21, [-0.3689, -0.0603, 0.2157]),
    ("mixamorig:RightHandMiddle1", 21, [-0.3814, -0.0691, 0.2025]),
    ("mixamorig:RightHandPinky1", 21, [-0.3883, -0.0826, 0.1750]),
    ("mixamorig:RightHandRing1", 21, [-0.3872, -0.0754, 0.1895]),
    ("mixamorig:RightHandThumb1", 21, [-0.3494, -0.0361, 0.1765]),
    ("mixamorig:LeftHandIndex2", 22, [0.3715, -0.0711, 0.2320]),
    ("mixamorig:LeftHandMiddle2", 23, [0.3871, -0.0881, 0.2189]),
    ("mixamorig:LeftHandPinky2", 24, [0.3932, -0.0969, 0.1814]),
    ("mixamorig:LeftHandRing2", 25, [0.3946, -0.0936, 0.2011]),
    ("mixamorig:LeftHandThumb2", 26, [0.3325, -0.0424, 0.1924]),
    ("mixamorig:RightHandIndex2", 27, [-0.3715, -0.0711, 0.2320]),
    ("mixamorig:RightHandMiddle2", 28, [-0.3871, -0.0881, 0.2189]),
    ("mixamorig:RightHandPinky2", 29, [-0.3932, -0.0969, 0.1814]),
    ("mixamorig:RightHandRing2", 30, [-0.3946, -0.0936, 0.2011]),
    ("mixamorig:RightHandThumb2", 31, [-0.3325, -0.0424, 0.1924]),
    ("mixamorig:LeftHandIndex3", 32, [0.3711, -0.0831, 0.2450]),
    ("mixamorig:LeftHandMiddle3", 33, [0.3891, -0.1042, 0.2326]),
    ("mixamorig:LeftHandPinky3", 34, [0.3944, -0.1077, 0.1861]),
    ("mixamorig:LeftHandRing3", 35, [0.3978, -0.1093, 0.2113]),
    ("mixamorig:LeftHandThumb3", 36, [0.3230, -0.0521, 0.2166]),
    ("mixamorig:RightHandIndex3", 37, [-0.3711, -0.0831, 0.2450]),
    ("mixamorig:RightHandMiddle3", 38, [-0.3891, -0.1042, 0.2326]),
    ("mixamorig:RightHandPinky3", 39, [-0.3944, -0.1077, 0.1861]),
    ("mixamorig:RightHandRing3", 40, [-0.3978, -0.1093, 0.2113]),
    ("mixamorig:RightHandThumb3", 41, [-0.3230, -0.0521, 0.2166]),
];

/// `RobotExpressive.glb`: skin joints (topological order), parent index (-1: root), world rest position.
const ROBOT_EXPRESSIVE: &[(&str, i32, [f32; 3])] = &[
    ("Bone", -1, [-0.0032, -0.0059, -0.1950]),
    ("FootL", 0, [0.6335, 0.3120, -0.6185]),
    ("Body", 0, [0.0115, 1.2761, 0.1481]),
    ("PoleTargetL", 0, [0.9103, 1.0522, 1.5144]),
    ("FootR", 0, [-0.6401, 0.4890, 0.4585]),
    ("PoleTargetR", 0, [-1.1041, 1.0522, 1.5144]),
    ("Hips", 2, [0.0203, 1.1794, 0.0358]),
    ("UpperLegL", 2, [0.6402, 1.4102, -0.0069]),
    ("UpperLegR", 2, [-0.6298, 1.3326, -0.0632]),
    ("Abdomen", 6, [0.0043, 1.4982, -0.0430]),
    ("LowerLegL", 7, [0.7121, 0.8229, 0.1456]),
    ("LowerLegR", 8, [-0.8341, 1.3803, 0.5107]),
    ("Torso_1", 9, [-0.0250, 1.9819, -0.0486]),
    ("Neck", 12, [-0.0631, 2.5615, 0.0127]),
    ("ShoulderL", 12, [0.5355, 2.3084, 0.0405]),
    ("ShoulderR", 12, [-0.6806, 2.2341, -0.0133]),
    ("Head_1", 13, [-0.0780, 2.8707, 0.0276]),
    ("UpperArmL", 14, [0.5746, 2.2340, 0.0423]),
    ("UpperArmR", 15, [-0.7196, 2.1397, -0.0150]),
    ("LowerArmL", 17, [0.8746, 1.7226, 0.3261]),
    ("LowerArmR", 18, [-0.9309, 1.7234, -0.3510]),
    ("Palm2L", 19, [1.2765, 1.7680, 1.6332]),
    ("ThumbL", 19, [1.1434, 1.9443, 1.5521]),
    ("Palm1L", 19, [1.2765, 1.7680, 1.6332]),
    ("Palm3L", 19, [1.2765, 1.7680, 1.6332]),
    ("Palm2R", 20, [-1.1663, 0.3774, -0.5424]),
    ("ThumbR", 20, [-1.0377, 0.4419, -0.3562]),
    ("Palm1R", 20, [-1.1663, 0.3774, -0.5424]),
    ("Palm3R", 20, [-1.1663, 0.3774, -0.5424]),
    ("Middle1L", 21, [1.1458, 1.7503, 1.9802]),
    ("Thumb2L", 22, [1.0174, 1.9951, 1.5669]),
    ("IndexL", 23, [1.1297, 1.9315, 1.9940]),
    ("Ring1L", 24, [1.1692, 1.5610, 1.9899]),
    ("Middle1R", 25, [-0.9942, 0.0592, -0.6255]),
    ("Thumb2R", 26, [-0.9608, 0.4202, -0.2453]),
    ("IndexR", 27, [-0.9695, 0.0151, -0.4502]),
    ("Ring1R", 28, [-1.0234, 0.0808, -0.8130]),
    ("Middle2L", 29, [0.9589, 1.7211, 1.9874]),
    ("Index2L", 31, [0.9418, 1.9084, 1.9949]),
    ("Ring2L", 32, [0.9812, 1.5378, 1.9898]),
    ("Middle2R", 33, [-0.8093, 0.0712, -0.6646]),
    ("Index2R", 35, [-0.7809, 0.0131, -0.4669]),
    ("Ring2R", 36, [-0.8408, 0.1163, -0.8483]),
];
