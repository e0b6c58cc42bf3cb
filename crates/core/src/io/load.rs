//! Opening whatever the user names: a skinned body or a motion, by file extension.

use super::conventions::Units;
use super::{builtin, bvh, gltf_import, AnimationError, FileError, ImportError};
use crate::rig::{Character, Clip};
use std::path::Path;

/// A motion and the skeleton it plays on. For a BVH the character has no mesh.
#[derive(Clone, Debug)]
pub struct Motion {
    pub performer: Character,
    pub clip: Clip,
    /// What the importer decided or skipped that a user should know (a unit, an up axis,
    /// data it ignored).
    pub notes: Vec<String>,
}

/// The extensions of glTF files: binary, text, and VRM (a GLB with a humanoid extension).
pub const GLTF_EXTENSIONS: [&str; 3] = ["glb", "gltf", "vrm"];

/// Load a skinned character (`.glb` / `.gltf` / `.vrm`, or `builtin:NAME`) with its
/// animations.
pub fn load_character(path: &Path) -> Result<gltf_import::GltfAsset, FileError> {
    let resolved = builtin::resolve(path)?;
    let path = resolved.as_path();
    match extension(path).as_str() {
        "glb" | "gltf" | "vrm" => gltf_import::load_gltf(path),
        "bvh" => Err(FileError::new(
            path,
            ImportError::Unsupported(
                "a BVH has no mesh: give a skinned body (.glb/.gltf) here and the BVH as --motion"
                    .into(),
            ),
        )),
        other => Err(FileError::new(
            path,
            ImportError::UnknownFormat {
                role: "character",
                extension: other.into(),
                expected: ".glb, .gltf or .vrm",
            },
        )),
    }
}

/// Load a motion: a BVH, or the animation called `animation` (default: the first) of a glTF
/// (or `builtin:NAME`), with or without a mesh.
pub fn load_motion(path: &Path, animation: Option<&str>) -> Result<Motion, FileError> {
    load_motion_in(path, animation, None)
}

/// [`load_motion`] with the file's length unit given (`None`: decided from the skeleton).
/// Only a BVH has a unit to give: a glTF is metres by its specification, and one that is not
/// is scaled from the data.
pub fn load_motion_in(
    path: &Path,
    animation: Option<&str>,
    units: Option<Units>,
) -> Result<Motion, FileError> {
    let resolved = builtin::resolve(path)?;
    let path = resolved.as_path();
    let ext = extension(path);
    if let Some(u) = units.filter(|_| ext != "bvh") {
        return Err(FileError::new(
            path,
            ImportError::Unsupported(format!(
                "motion units ({}) are given for a BVH only: a glTF is metres by its specification, and one that is not is scaled from its skeleton",
                u.name()
            )),
        ));
    }
    match ext.as_str() {
        "bvh" => {
            let (performer, clip, decided) = bvh::load_bvh_in(path, units)?;
            Ok(Motion {
                performer,
                clip,
                notes: decided.notes(),
            })
        }
        "glb" | "gltf" | "vrm" => {
            let asset = gltf_import::load_gltf_for(path, gltf_import::Need::Motion)?;
            let clip = pick_animation(&asset, animation)
                .map_err(|e| FileError::new(path, ImportError::Animation(e)))?;
            Ok(Motion {
                performer: asset.character,
                clip,
                notes: asset.warnings,
            })
        }
        other => Err(FileError::new(
            path,
            ImportError::UnknownFormat {
                role: "motion",
                extension: other.into(),
                expected: ".bvh, .glb, .gltf or .vrm",
            },
        )),
    }
}

/// A glTF motion file with all its clips (an animation library: a skin and clips, with or
/// without a mesh), for listing them.
pub fn load_motion_library(path: &Path) -> Result<gltf_import::GltfAsset, FileError> {
    let resolved = builtin::resolve(path)?;
    gltf_import::load_gltf_for(resolved.as_path(), gltf_import::Need::Motion)
}

/// The animation called `name`, or the first one.
pub fn pick_animation(
    asset: &gltf_import::GltfAsset,
    name: Option<&str>,
) -> Result<Clip, AnimationError> {
    match name {
        Some(n) => asset
            .clips
            .iter()
            .find(|c| c.name == n)
            .cloned()
            .ok_or_else(|| AnimationError::NoSuchName {
                name: n.into(),
                known: asset.clips.iter().map(|c| c.name.clone()).collect(),
            }),
        None => asset.clips.first().cloned().ok_or(AnimationError::None),
    }
}

fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}
