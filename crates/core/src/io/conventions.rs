//! Units and up axis, decided from the data rather than from names or file type alone.
//!
//! - **Units** ([`decide_units`]): the longest path through a person's skeleton, a hand to the
//!   opposite foot, is 2–2.6 m on the shared motion capture (1.3–1.5 times their height). The
//!   path, summed over bone lengths, does not depend on the pose; the unit is the one of
//!   metres, centimetres, millimetres and inches that makes it nearest [`HUMAN_SPAN`] (on a log
//!   scale), except that inches are taken only while they make the path at most 2.9 m: a
//!   child in centimetres (0.9 m tall, a path of about 130 units) would be nearer a person in
//!   inches than in centimetres. The override is `SceneSpec::motion_units`.
//! - **Up** ([`decide_up`]): the body axis (`rig::upright`) of the rest pose, where that is a
//!   T- or A-pose (a straight body with its arms out or down, not along the body: a
//!   MotionBuilder zero pose lies along X with its arms along the spine), else the mean over
//!   the clip's frames. The axis nearest it is the file's up, and the file is turned so that it
//!   is +Y.

use crate::rig::bone_axis::BoneAxis;
use crate::rig::upright::pose_axis;
use crate::rig::{fk, BoneMap, Character, Clip, ProfileBone, Skeleton, Transform};
use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A length unit a file may be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Units {
    Metres,
    Centimetres,
    Millimetres,
    Inches,
}

impl Units {
    pub const ALL: [Units; 4] = [
        Units::Metres,
        Units::Centimetres,
        Units::Millimetres,
        Units::Inches,
    ];

    /// Metres per unit.
    pub fn metres(self) -> f32 {
        match self {
            Units::Metres => 1.0,
            Units::Centimetres => 0.01,
            Units::Millimetres => 0.001,
            Units::Inches => 0.0254,
        }
    }

    /// A unit as an artist writes it: `m`, `cm`, `mm`, `in`, or its name in either spelling,
    /// one or many (`metre`, `meters`, `inch`, `inches`).
    pub fn parse(text: &str) -> Option<Units> {
        let t = text.trim().to_ascii_lowercase();
        let t = t.replace("meter", "metre");
        Units::ALL.into_iter().find(|u| {
            let name = u.name();
            let one = match u {
                Units::Inches => "inch",
                _ => name.trim_end_matches('s'),
            };
            t == u.symbol() || t == name || t == one
        })
    }

    pub fn symbol(self) -> &'static str {
        match self {
            Units::Metres => "m",
            Units::Centimetres => "cm",
            Units::Millimetres => "mm",
            Units::Inches => "in",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Units::Metres => "metres",
            Units::Centimetres => "centimetres",
            Units::Millimetres => "millimetres",
            Units::Inches => "inches",
        }
    }
}

/// The size a person's skeleton is decided against (metres): the longest path through it.
pub const HUMAN_SPAN: f32 = 2.3;

/// The longest path between two joints of a skeleton, summing the lengths of the bones on it
/// (file units): fingertip to fingertip, or head to toe. `offsets` are each joint's offset from
/// its parent (roots' ignored). The offsets down a root's chain of only children, to the first
/// joint that branches, are no bones of the body but where it stands (a ground root, an
/// armature node): a Bandai take's hips stand 4.6 m from its root joint. They are left out.
pub fn longest_path(parents: &[Option<usize>], offsets: &[Vec3]) -> f32 {
    let n = parents.len();
    let mut children = vec![0usize; n];
    for p in parents.iter().flatten() {
        if *p < n {
            children[*p] += 1;
        }
    }
    // Joints reached from a root through only children: their own offsets are placement (in a
    // skeleton that branches somewhere; a lone chain is all bones).
    let mut placement = vec![false; n];
    let branches = children.iter().any(|&c| c > 1);
    for j in (0..n).filter(|_| branches) {
        placement[j] = match parents[j] {
            None => true,
            Some(p) => p < j && placement[p] && children[p] == 1,
        };
    }
    // Per joint, the longest way down into its subtree; the best path bends at some joint.
    let mut down = vec![0.0f32; n];
    let mut best = 0.0f32;
    for j in (0..n).rev() {
        if let Some(p) = parents[j] {
            if p >= n {
                continue;
            }
            let bone = if placement[j] {
                0.0
            } else {
                offsets[j].length()
            };
            let through = down[j] + bone;
            best = best.max(down[p] + through);
            down[p] = down[p].max(through);
        }
    }
    best
}

/// Inches are taken only while they make the longest path at most this (metres): between
/// inches and centimetres the evidence is a body's size alone, and a child in centimetres (a
/// 0.9 m child spans about 130 units) is likelier than a 3 m giant in inches. Second Life and
/// Poser files, the inch pipelines, span 90–100 units (2.3–2.5 m in inches).
const INCHES_AT_MOST: f32 = 2.9;

/// The units that make a skeleton whose longest path is `span` (file units) a person's size,
/// with the reason in words.
pub fn decide_units(span: f32) -> (Units, String) {
    if !(span.is_finite() && span > 0.0) {
        return (
            Units::Metres,
            "the skeleton has no length: taken as metres".into(),
        );
    }
    let off = |u: Units| (span * u.metres() / HUMAN_SPAN).ln().abs();
    let mut best = Units::ALL
        .iter()
        .copied()
        .min_by(|a, b| off(*a).total_cmp(&off(*b)))
        .unwrap_or(Units::Metres);
    let mut why = format!(
        "the longest path through the skeleton is {span:.1} units: {:.2} m in {} (a person's is about {HUMAN_SPAN} m)",
        span * best.metres(),
        best.name()
    );
    if best == Units::Inches && span * Units::Inches.metres() > INCHES_AT_MOST {
        best = Units::Centimetres;
        why = format!(
            "the longest path through the skeleton is {span:.1} units: {:.2} m in centimetres, a small body, rather than {:.2} m in inches (inches only up to {INCHES_AT_MOST} m)",
            span * Units::Centimetres.metres(),
            span * Units::Inches.metres()
        );
    }
    (best, why)
}

/// One of the six axis directions a file may take as up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Axis {
    #[serde(rename = "+X")]
    PosX,
    #[serde(rename = "-X")]
    NegX,
    #[serde(rename = "+Y")]
    PosY,
    #[serde(rename = "-Y")]
    NegY,
    #[serde(rename = "+Z")]
    PosZ,
    #[serde(rename = "-Z")]
    NegZ,
}

impl Axis {
    pub const ALL: [Axis; 6] = [
        Axis::PosY,
        Axis::PosZ,
        Axis::NegZ,
        Axis::PosX,
        Axis::NegX,
        Axis::NegY,
    ];

    pub fn vector(self) -> Vec3 {
        match self {
            Axis::PosX => Vec3::X,
            Axis::NegX => -Vec3::X,
            Axis::PosY => Vec3::Y,
            Axis::NegY => -Vec3::Y,
            Axis::PosZ => Vec3::Z,
            Axis::NegZ => -Vec3::Z,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Axis::PosX => "+X",
            Axis::NegX => "-X",
            Axis::PosY => "+Y",
            Axis::NegY => "-Y",
            Axis::PosZ => "+Z",
            Axis::NegZ => "-Z",
        }
    }

    /// The turn that takes this axis onto +Y: about X for ±Z (Z-up files, as Blender's glTF
    /// exporter turns them), about Z for ±X, a half turn about X for −Y.
    pub fn to_y_up(self) -> Quat {
        use std::f32::consts::{FRAC_PI_2, PI};
        match self {
            Axis::PosY => Quat::IDENTITY,
            Axis::PosZ => Quat::from_rotation_x(-FRAC_PI_2),
            Axis::NegZ => Quat::from_rotation_x(FRAC_PI_2),
            Axis::PosX => Quat::from_rotation_z(FRAC_PI_2),
            Axis::NegX => Quat::from_rotation_z(-FRAC_PI_2),
            Axis::NegY => Quat::from_rotation_x(PI),
        }
    }

    /// The axis nearest `v` and the angle to it (degrees).
    pub fn nearest(v: Vec3) -> (Axis, f32) {
        let d = v.normalize_or_zero();
        let best = Axis::ALL
            .iter()
            .copied()
            .max_by(|a, b| a.vector().dot(d).total_cmp(&b.vector().dot(d)))
            .unwrap_or(Axis::PosY);
        (
            best,
            best.vector().dot(d).clamp(-1.0, 1.0).acos().to_degrees(),
        )
    }
}

/// A body axis is taken for an up axis only within this angle of it (degrees)…
const SNAP_DEG: f32 = 35.0;
/// … and a clip's mean body axis only when its frames agree this well (the mean of unit
/// axes is at least this long).
const CLIP_AGREES: f32 = 0.6;

/// The up axis a skeleton stands along, from its rest pose or its clip (see the module
/// documentation), with the reason in words. `None` when neither tells (no torso mapped, a
/// clip whose frames point every way).
pub fn decide_up(
    skeleton: &Skeleton,
    map: &BoneMap,
    clip: Option<&Clip>,
) -> Option<(Axis, String)> {
    let torso = BoneAxis::torso(skeleton, map)?;
    let rest: Vec<Vec3> = (0..skeleton.len())
        .map(|j| skeleton.rest_position(j))
        .collect();
    if let Some((axis, true)) = pose_axis(&torso, map, &rest) {
        if arms_across(map, &rest, axis) {
            let (a, off) = Axis::nearest(axis);
            if off <= SNAP_DEG {
                return Some((
                    a,
                    format!(
                        "the rest pose stands along {} ({off:.0}° off): a T- or A-pose, its legs below and its arms out",
                        a.name()
                    ),
                ));
            }
        }
    }
    let clip = clip.filter(|c| c.frame_count() > 0)?;
    let mut sum = Vec3::ZERO;
    let mut count = 0usize;
    fk::for_each_frame_positions(skeleton, clip, |_, p| {
        if let Some((a, _)) = pose_axis(&torso, map, p) {
            sum += a;
            count += 1;
        }
    });
    if count == 0 {
        return None;
    }
    let mean = sum / count as f32;
    let (a, off) = Axis::nearest(mean);
    (mean.length() >= CLIP_AGREES && off <= SNAP_DEG).then(|| {
        (
            a,
            format!(
                "the body stands along {} over the clip's frames ({off:.0}° off on average; the rest pose is no T- or A-pose)",
                a.name()
            ),
        )
    })
}

/// The upper arms point across the body axis or down along it, not up it (a T- or A-pose,
/// not a zero pose with every bone along one axis); true without arms.
fn arms_across(map: &BoneMap, positions: &[Vec3], axis: Vec3) -> bool {
    use ProfileBone::*;
    [(LeftUpperArm, LeftForearm), (RightUpperArm, RightForearm)]
        .iter()
        .all(|(u, f)| {
            match (
                map.get(*u).and_then(|j| positions.get(j)),
                map.get(*f).and_then(|j| positions.get(j)),
            ) {
                (Some(a), Some(b)) => (*b - *a).normalize_or_zero().dot(axis) < 0.5,
                _ => true,
            }
        })
}

/// A bone map of a skeleton whatever its up axis: detected as it is, else (the topology needs
/// Y up) on the skeleton turned so that each axis in turn is up; the map of the first that finds
/// a torso and a left leg (joint indices are the skeleton's either way). `None` when none does.
pub fn standing_map(skeleton: &Skeleton) -> Option<BoneMap> {
    for axis in Axis::ALL {
        let turned;
        let s = if axis == Axis::PosY {
            skeleton
        } else {
            turned = turned_copy(skeleton, axis.to_y_up());
            &turned
        };
        let map = BoneMap::detect(s);
        if BoneAxis::torso(s, &map).is_some() && map.get(ProfileBone::LeftThigh).is_some() {
            return Some(map);
        }
    }
    None
}

/// `skeleton` turned by `r` about the origin, its rest rotations conjugated (positions turn,
/// joint axes keep their place on the bones): for detection, never for a body's mesh.
pub fn turned_copy(skeleton: &Skeleton, r: Quat) -> Skeleton {
    let mut s = skeleton.clone();
    for t in &mut s.rest_local {
        t.translation = r * t.translation;
        t.rotation = (r * t.rotation * r.inverse()).normalize();
    }
    s.update_global_rest();
    s.inverse_bind = s.global_rest.iter().map(|g| g.inverse()).collect();
    s
}

/// A glTF is metres and Y up by its specification; a body is scaled or turned only on clear
/// evidence: a skeleton whose longest path is over this (metres) is read in the unit that makes
/// it a person (an exporter that forgot centimetres makes a 230 m giant) …
const GLTF_TOO_BIG: f32 = 20.0;

/// … and a rest pose that is a T- or A-pose along another axis is stood up. A glTF's clips are
/// not asked: a motion of lying down is a motion, not an axis.
pub fn stand_gltf(character: &mut Character, clips: &mut [Clip]) -> Decisions {
    let sk = &character.skeleton;
    let offsets: Vec<Vec3> = (0..sk.len())
        .map(|j| match sk.parents[j] {
            Some(p) => sk.rest_position(j) - sk.rest_position(p),
            None => Vec3::ZERO,
        })
        .collect();
    let span = longest_path(&sk.parents, &offsets);
    let mut decided = Decisions::default();
    let mut scale = 1.0f32;
    let (units, why) = decide_units(span);
    decided.units = if span > GLTF_TOO_BIG && units != Units::Metres {
        scale = units.metres();
        let line = format!(
            "{} (a glTF should be metres): {why}; scaled to metres",
            units.name()
        );
        decided.changed.push(format!("units: {line}"));
        line
    } else {
        format!(
            "metres, as glTF is: the longest path through the skeleton is {span:.2} m (a person's is about {HUMAN_SPAN} m; only over {GLTF_TOO_BIG:.0} m is it read as another unit)"
        )
    };
    let map = standing_map(sk).unwrap_or_else(|| BoneMap::detect(sk));
    let mut turn = Quat::IDENTITY;
    let rest: Vec<Vec3> = (0..sk.len()).map(|j| sk.rest_position(j)).collect();
    decided.up = match BoneAxis::torso(sk, &map).map(|t| pose_axis(&t, &map, &rest)) {
        None => "+Y, as glTF is: no torso is mapped to tell otherwise".to_string(),
        Some(None) => "+Y, as glTF is: the rest pose has no hips to tell otherwise".to_string(),
        Some(Some((_, false))) => {
            "+Y, as glTF is: the rest pose is no straight body (no feet, or bent) to tell otherwise"
                .to_string()
        }
        Some(Some((axis, true))) => {
            let (a, off) = Axis::nearest(axis);
            if a == Axis::PosY {
                format!("+Y, as glTF is: the rest pose stands along +Y ({off:.0}° off)")
            } else if off <= SNAP_DEG && arms_across(&map, &rest, axis) {
                turn = a.to_y_up();
                let line = format!(
                    "{} (a glTF should be Y up): the rest pose stands along {} ({off:.0}° off), a T- or A-pose; turned to Y up",
                    a.name(),
                    a.name()
                );
                decided.changed.push(format!("up: {line}"));
                line
            } else {
                format!(
                    "+Y, as glTF is: the rest pose lies along {} ({off:.0}° off) but is no T- or A-pose with its arms out, so it is taken as posed, not turned",
                    a.name()
                )
            }
        }
    };
    if scale != 1.0 || turn != Quat::IDENTITY {
        let m = Affine3A::from_scale_rotation_translation(Vec3::splat(scale), turn, Vec3::ZERO);
        place(character, clips, m);
    }
    decided
}

/// What an importer decided about a file's units and up axis, each with its reason in words
/// (shown by `tangent inspect`), and the lines for what it changed (the file's warnings).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decisions {
    pub units: String,
    pub up: String,
    pub changed: Vec<String>,
}

/// Put a character and its clips under `m` (a turn and a uniform scale about the origin): its
/// roots' rest and animation, and its meshes bound at rest.
fn place(character: &mut Character, clips: &mut [Clip], m: Affine3A) {
    let sk = &mut character.skeleton;
    for j in 0..sk.len() {
        if sk.parents[j].is_none() {
            sk.rest_local[j] = Transform::from_affine(&(m * sk.rest_local[j].to_affine()));
        }
    }
    sk.update_global_rest();
    sk.inverse_bind = sk.global_rest.iter().map(|g| g.inverse()).collect();
    let (_, turn, _) = m.to_scale_rotation_translation();
    for mesh in &mut character.meshes {
        for p in &mut mesh.positions {
            *p = m.transform_point3(*p);
        }
        for n in &mut mesh.normals {
            *n = (turn * *n).normalize_or_zero();
        }
    }
    for clip in clips {
        for f in 0..clip.frame_count() {
            for j in 0..sk.len() {
                if sk.parents[j].is_none() {
                    let r = &mut clip.rotations_at_mut(f)[j];
                    *r = (turn * *r).normalize();
                    let t = &mut clip.translations_at_mut(f)[j];
                    *t = m.transform_point3(*t);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_read_as_artists_write_them() {
        for (text, want) in [
            ("m", Units::Metres),
            ("metre", Units::Metres),
            ("Meters", Units::Metres),
            (" cm ", Units::Centimetres),
            ("centimeter", Units::Centimetres),
            ("millimetres", Units::Millimetres),
            ("in", Units::Inches),
            ("inch", Units::Inches),
            ("INCHES", Units::Inches),
        ] {
            assert_eq!(Units::parse(text), Some(want), "{text:?}");
        }
        for text in ["", "inche", "feet", "km"] {
            assert_eq!(Units::parse(text), None, "{text:?}");
        }
    }

    #[test]
    fn the_longest_path_bends_where_it_must() {
        // A root with two chains of 3 and 2 units, and a third of 1 below the first's joint.
        let parents = [None, Some(0), Some(1), Some(0), Some(1)];
        let offsets = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::Y * 2.0, Vec3::Z];
        assert!((longest_path(&parents, &offsets) - 5.0).abs() < 1e-6);
        // A ground root 4 units from the hips it alone holds: where the body stands, no bone.
        let mut grounded = vec![None];
        grounded.extend(parents.iter().map(|p| Some(p.map_or(0, |p| p + 1))));
        let mut far = vec![Vec3::ZERO, Vec3::new(0.0, 0.0, 4.0)];
        far.extend(&offsets[1..]);
        assert!((longest_path(&grounded, &far) - 5.0).abs() < 1e-6);
        // A lone chain is all bones.
        let chain = [None, Some(0), Some(1)];
        let steps = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert!((longest_path(&chain, &steps) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn units_make_a_person_of_a_skeleton() {
        for (span, want) in [
            (2.3, Units::Metres),
            (0.9, Units::Metres),
            (257.0, Units::Centimetres),
            (150.0, Units::Centimetres),
            (2080.0, Units::Millimetres),
            (96.7, Units::Inches),
            (60.0, Units::Inches),
            // A 0.9 m child in centimetres, nearer 2.3 m in inches on a log scale.
            (130.0, Units::Centimetres),
            (115.0, Units::Centimetres),
            (113.0, Units::Inches),
        ] {
            assert_eq!(decide_units(span).0, want, "{span}");
        }
    }

    #[test]
    fn each_axis_turns_onto_y() {
        for a in Axis::ALL {
            let v = a.to_y_up() * a.vector();
            assert!(v.distance(Vec3::Y) < 1e-6, "{a:?}: {v}");
            assert_eq!(Axis::nearest(a.vector()).0, a);
        }
        // Z up, forward −Y (Blender's): turned Y up, forward +Z.
        let v = Axis::PosZ.to_y_up() * -Vec3::Y;
        assert!(v.distance(Vec3::Z) < 1e-6, "{v}");
    }
}
