//! The humanoid profile: the fixed set of semantic bones every character is mapped to
//! (METHOD.md §1).

use serde::{Deserialize, Serialize};

/// The enum, [`ProfileBone::ALL`], [`ProfileBone::COUNT`] and the names, from one list.
macro_rules! profile_bones {
    ($($bone:ident => $name:literal),+ $(,)?) => {
        /// A semantic bone of the humanoid profile. A bone is named by the joint at its start;
        /// it runs from that joint to the joint of its [`ProfileBone::child`].
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        pub enum ProfileBone {
            $($bone),+
        }

        impl ProfileBone {
            /// How many profile bones there are.
            pub const COUNT: usize = [$($name),+].len();
            /// Every profile bone, in index order.
            pub const ALL: [ProfileBone; ProfileBone::COUNT] = [$(ProfileBone::$bone),+];

            /// The bone's name in bone map files and reports (`left_upper_arm`).
            pub fn name(self) -> &'static str {
                match self {
                    $(ProfileBone::$bone => $name),+
                }
            }
        }
    };
}

profile_bones! {
    Hips => "hips",
    Spine => "spine",
    Chest => "chest",
    UpperChest => "upper_chest",
    Neck => "neck",
    Head => "head",
    LeftShoulder => "left_shoulder",
    LeftUpperArm => "left_upper_arm",
    LeftForearm => "left_forearm",
    LeftHand => "left_hand",
    RightShoulder => "right_shoulder",
    RightUpperArm => "right_upper_arm",
    RightForearm => "right_forearm",
    RightHand => "right_hand",
    LeftThigh => "left_thigh",
    LeftShin => "left_shin",
    LeftFoot => "left_foot",
    LeftToe => "left_toe",
    RightThigh => "right_thigh",
    RightShin => "right_shin",
    RightFoot => "right_foot",
    RightToe => "right_toe",
}

/// Left, right or the middle of the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
    Centre,
}

use ProfileBone::*;

impl ProfileBone {
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn from_name(name: &str) -> Option<ProfileBone> {
        ProfileBone::ALL.iter().copied().find(|b| b.name() == name)
    }

    /// The profile bone this one hangs from.
    pub fn parent(self) -> Option<ProfileBone> {
        Some(match self {
            Hips => return None,
            Spine => Hips,
            Chest => Spine,
            UpperChest => Chest,
            Neck => UpperChest,
            Head => Neck,
            LeftShoulder | RightShoulder => UpperChest,
            LeftUpperArm => LeftShoulder,
            RightUpperArm => RightShoulder,
            LeftForearm => LeftUpperArm,
            RightForearm => RightUpperArm,
            LeftHand => LeftForearm,
            RightHand => RightForearm,
            LeftThigh | RightThigh => Hips,
            LeftShin => LeftThigh,
            RightShin => RightThigh,
            LeftFoot => LeftShin,
            RightFoot => RightShin,
            LeftToe => LeftFoot,
            RightToe => RightFoot,
        })
    }

    /// The profile bone whose joint is the far end of this bone, if the profile has one.
    /// Hands, toes and the head are end bones: their far end comes from the skeleton or mesh.
    pub fn child(self) -> Option<ProfileBone> {
        Some(match self {
            Hips => Spine,
            Spine => Chest,
            Chest => UpperChest,
            UpperChest => Neck,
            Neck => Head,
            LeftShoulder => LeftUpperArm,
            RightShoulder => RightUpperArm,
            LeftUpperArm => LeftForearm,
            RightUpperArm => RightForearm,
            LeftForearm => LeftHand,
            RightForearm => RightHand,
            LeftThigh => LeftShin,
            RightThigh => RightShin,
            LeftShin => LeftFoot,
            RightShin => RightFoot,
            LeftFoot => LeftToe,
            RightFoot => RightToe,
            Head | LeftHand | RightHand | LeftToe | RightToe => return None,
        })
    }

    pub fn side(self) -> Side {
        let n = self.name();
        if n.starts_with("left_") {
            Side::Left
        } else if n.starts_with("right_") {
            Side::Right
        } else {
            Side::Centre
        }
    }

    /// The same bone on the other side (centre bones map to themselves).
    pub fn mirror(self) -> ProfileBone {
        let n = self.name();
        let m = if let Some(r) = n.strip_prefix("left_") {
            format!("right_{r}")
        } else if let Some(r) = n.strip_prefix("right_") {
            format!("left_{r}")
        } else {
            return self;
        };
        ProfileBone::from_name(&m).unwrap_or(self)
    }

    /// Hands, feet and head: the end effectors of METHOD.md §5.
    pub fn is_end_effector(self) -> bool {
        matches!(self, Head | LeftHand | RightHand | LeftFoot | RightFoot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_and_children_agree() {
        for b in ProfileBone::ALL {
            if let Some(c) = b.child() {
                assert_eq!(c.parent(), Some(b), "{b:?}");
            }
            assert_eq!(ProfileBone::from_name(b.name()), Some(b));
            assert_eq!(b.mirror().mirror(), b);
            assert_eq!(ProfileBone::ALL[b.index()], b);
        }
        assert_eq!(LeftHand.mirror(), RightHand);
    }

    #[test]
    fn the_list_is_the_paper_profile_of_22_bones_with_distinct_names() {
        assert_eq!(ProfileBone::COUNT, 22);
        assert_eq!(ProfileBone::ALL.len(), ProfileBone::COUNT);
        let mut names: Vec<&str> = ProfileBone::ALL.iter().map(|b| b.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), ProfileBone::COUNT);
    }
}
