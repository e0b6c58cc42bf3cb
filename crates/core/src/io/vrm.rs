//! VRM's own bone map: a VRM file is a GLB whose humanoid extension names the node that plays
//! each human bone (VRM 0.x `extensions.VRM.humanoid.humanBones`, a list of `{bone, node}`;
//! VRM 1.0 `extensions.VRMC_vrm.humanoid.humanBones`, an object of `{node}` by bone). The
//! importer takes it as the body's bone map instead of detecting one (`Skeleton::humanoid`).
//!
//! VRM 0.x bodies face −Z, VRM 1.0 ones +Z; the reference pose faces every body +Z from its own
//! hips and shoulders (`rig::body_frame`), so neither needs turning here.

use crate::rig::ProfileBone;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize, Default)]
struct Probe {
    #[serde(default)]
    extensions: Extensions,
}

#[derive(Deserialize, Default)]
struct Extensions {
    #[serde(rename = "VRM")]
    vrm0: Option<Vrm0>,
    #[serde(rename = "VRMC_vrm")]
    vrm1: Option<Vrm1>,
}

#[derive(Deserialize)]
struct Vrm0 {
    humanoid: Option<Vrm0Humanoid>,
}

#[derive(Deserialize)]
struct Vrm0Humanoid {
    #[serde(rename = "humanBones", default)]
    human_bones: Vec<Vrm0Bone>,
}

#[derive(Deserialize)]
struct Vrm0Bone {
    bone: String,
    node: usize,
}

#[derive(Deserialize)]
struct Vrm1 {
    humanoid: Option<Vrm1Humanoid>,
}

#[derive(Deserialize)]
struct Vrm1Humanoid {
    #[serde(rename = "humanBones", default)]
    human_bones: BTreeMap<String, Vrm1Bone>,
}

#[derive(Deserialize)]
struct Vrm1Bone {
    node: usize,
}

/// Which VRM a file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Zero,
    One,
}

/// The profile bone a VRM human bone plays (fingers, eyes and the jaw play none).
pub fn profile_bone(vrm: &str) -> Option<ProfileBone> {
    use ProfileBone::*;
    Some(match vrm {
        "hips" => Hips,
        "spine" => Spine,
        "chest" => Chest,
        "upperChest" => UpperChest,
        "neck" => Neck,
        "head" => Head,
        "leftShoulder" => LeftShoulder,
        "leftUpperArm" => LeftUpperArm,
        "leftLowerArm" => LeftForearm,
        "leftHand" => LeftHand,
        "rightShoulder" => RightShoulder,
        "rightUpperArm" => RightUpperArm,
        "rightLowerArm" => RightForearm,
        "rightHand" => RightHand,
        "leftUpperLeg" => LeftThigh,
        "leftLowerLeg" => LeftShin,
        "leftFoot" => LeftFoot,
        "leftToes" => LeftToe,
        "rightUpperLeg" => RightThigh,
        "rightLowerLeg" => RightShin,
        "rightFoot" => RightFoot,
        "rightToes" => RightToe,
        _ => return None,
    })
}

/// A VRM humanoid: the version that wrote it and, per profile bone, the glTF node that plays it.
pub type Humanoid = (Version, Vec<(ProfileBone, usize)>);

/// The humanoid of a glTF's JSON, if it has one. An extension that is not the shape VRM gives
/// is an error in words.
pub fn humanoid(json: &[u8]) -> Result<Option<Humanoid>, String> {
    let probe: Probe = serde_json::from_slice(json)
        .map_err(|e| format!("the VRM humanoid extension is not what VRM writes: {e}"))?;
    let Extensions { vrm0, vrm1 } = probe.extensions;
    let (version, bones): (Version, Vec<(String, usize)>) =
        match (vrm1.and_then(|v| v.humanoid), vrm0.and_then(|v| v.humanoid)) {
            (Some(h), _) => (
                Version::One,
                h.human_bones
                    .into_iter()
                    .map(|(k, b)| (k, b.node))
                    .collect(),
            ),
            (None, Some(h)) => (
                Version::Zero,
                h.human_bones
                    .into_iter()
                    .map(|b| (b.bone, b.node))
                    .collect(),
            ),
            (None, None) => return Ok(None),
        };
    Ok(Some((
        version,
        bones
            .into_iter()
            .filter_map(|(name, node)| profile_bone(&name).map(|b| (b, node)))
            .collect(),
    )))
}

/// The JSON of a glTF file: a GLB's first chunk, or the whole text.
pub fn json_of(bytes: &[u8]) -> &[u8] {
    if bytes.starts_with(b"glTF") && bytes.len() >= 20 {
        let len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        return bytes.get(20..20usize.saturating_add(len)).unwrap_or(&[]);
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_versions_name_their_bones() {
        let v0 = br#"{"extensions":{"VRM":{"humanoid":{"humanBones":[
            {"bone":"hips","node":1},{"bone":"leftLowerArm","node":7},
            {"bone":"leftThumbProximal","node":9}]}}}}"#;
        let (v, bones) = humanoid(v0).unwrap().unwrap();
        assert_eq!(v, Version::Zero);
        assert_eq!(
            bones,
            vec![(ProfileBone::Hips, 1), (ProfileBone::LeftForearm, 7)]
        );
        let v1 = br#"{"extensions":{"VRMC_vrm":{"humanoid":{"humanBones":{
            "hips":{"node":2},"rightToes":{"node":5}}}}}}"#;
        let (v, bones) = humanoid(v1).unwrap().unwrap();
        assert_eq!(v, Version::One);
        assert!(bones.contains(&(ProfileBone::RightToe, 5)));
        assert_eq!(humanoid(br#"{"asset":{"version":"2.0"}}"#).unwrap(), None);
        assert!(
            humanoid(br#"{"extensions":{"VRM":{"humanoid":{"humanBones":[{"bone":3}]}}}}"#)
                .is_err()
        );
    }
}
