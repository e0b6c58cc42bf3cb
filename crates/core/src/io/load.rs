//! Opening whatever the user names: a skinned body or a motion, by file extension.

use super::{builtin, bvh, gltf_import, AnimationError, FileError, ImportError};
use crate::rig::{Character, Clip};
use std::path::Path;

/// A motion and the skeleton it plays on. For a BVH the character has no mesh.
#[derive(Clone, Debug)]
pub struct Motion {
    pub performer: Character,
    pub clip: Clip,
}

/// Load a skinned character (`.glb` / `.gltf`, or `builtin:NAME`) with its animations.
pub fn load_character(path: &Path) -> Result<gltf_import::GltfAsset, FileError> {
    let resolved = builtin::resolve(path)?;
    let path = resolved.as_path();
    match extension(path).as_str() {
        "glb" | "gltf" => gltf_import::load_gltf(path),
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
                expected: ".glb or .gltf",
            },
        )),
    }
}

/// Load a motion: a BVH, or the animation called `animation` (default: the first) of a glTF
/// (or `builtin:NAME`).
pub fn load_motion(path: &Path, animation: Option<&str>) -> Result<Motion, FileError> {
    let resolved = builtin::resolve(path)?;
    let path = resolved.as_path();
    match extension(path).as_str() {
        "bvh" => {
            let (performer, clip) = bvh::load_bvh(path)?;
            Ok(Motion { performer, clip })
        }
        "glb" | "gltf" => {
            let asset = gltf_import::load_gltf(path)?;
            let clip = pick_animation(&asset, animation)
                .map_err(|e| FileError::new(path, ImportError::Animation(e)))?;
            Ok(Motion {
                performer: asset.character,
                clip,
            })
        }
        other => Err(FileError::new(
            path,
            ImportError::UnknownFormat {
                role: "motion",
                extension: other.into(),
                expected: ".bvh, .glb or .gltf",
            },
        )),
    }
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
