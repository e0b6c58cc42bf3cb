//! A retargeting scene: source body wearing a motion, target body, and the skeletal copy.
//! The CLI, the tests and the editor build it the same way.

use super::copy::skeletal_copy;
use crate::io::load::{self, Motion};
use crate::io::FileError;
use crate::rig::bone_map::BoneMapFile;
use crate::rig::{BoneMap, Character, Clip};
use std::path::{Path, PathBuf};

/// What to load.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SceneSpec {
    /// The skinned body whose motion is retargeted.
    pub source: PathBuf,
    /// A motion the source first wears (BVH or glTF); without it the source's own animation.
    pub motion: Option<PathBuf>,
    /// Which glTF animation to use (default: the first).
    pub animation: Option<String>,
    /// The body that receives the motion.
    pub target: PathBuf,
    /// Bone map files (RON or JSON) that replace automatic detection.
    pub source_map: Option<PathBuf>,
    pub motion_map: Option<PathBuf>,
    pub target_map: Option<PathBuf>,
}

/// Bone maps edited in memory (the editor's bone map panel); each replaces the file or the
/// detection of its character when given.
#[derive(Clone, Debug, Default)]
pub struct MapOverrides {
    pub source: Option<MapOverride>,
    pub motion: Option<MapOverride>,
    pub target: Option<MapOverride>,
}

/// One character's map, as the editor holds it.
#[derive(Clone, Debug, PartialEq)]
pub enum MapOverride {
    /// Joint indices into that character's skeleton.
    Map(BoneMap),
    /// Joint names (a saved session), resolved against the skeleton once it is loaded.
    ByName(BoneMapFile),
}

/// The bone map from `over` if given, else from `file` if given, else detected; `path` is the
/// character's file, named in errors.
fn bone_map(
    skeleton: &crate::rig::Skeleton,
    file: &Option<PathBuf>,
    over: &Option<MapOverride>,
    path: &Path,
) -> Result<BoneMap, FileError> {
    match (over, file) {
        (Some(MapOverride::Map(m)), _) => Ok(m.clone()),
        (Some(MapOverride::ByName(f)), _) => BoneMap::from_file(skeleton, f)
            .map_err(|e| FileError::new(path, format!("edited bone map: {e}"))),
        (None, Some(f)) => BoneMap::load(skeleton, f),
        (None, None) => Ok(BoneMap::detect(skeleton)),
    }
}

/// A loaded scene with the source's motion and the copy onto the target.
#[derive(Clone, Debug)]
pub struct Scene {
    pub source: Character,
    pub source_map: BoneMap,
    /// The source body's motion (after wearing the BVH, if one was given).
    pub source_clip: Clip,
    pub target: Character,
    pub target_map: BoneMap,
    /// The skeletal copy of `source_clip` onto the target.
    pub copy: Clip,
}

fn copy_err(path: &Path, e: impl std::fmt::Display) -> FileError {
    FileError::new(path, e.to_string())
}

impl Scene {
    pub fn load(spec: &SceneSpec) -> Result<Scene, FileError> {
        Scene::load_with(spec, &MapOverrides::default())
    }

    /// [`Scene::load`] with bone maps edited in memory.
    pub fn load_with(spec: &SceneSpec, maps: &MapOverrides) -> Result<Scene, FileError> {
        let source_asset = load::load_character(&spec.source)?;
        let source = source_asset.character.clone();
        let source_map = bone_map(
            &source.skeleton,
            &spec.source_map,
            &maps.source,
            &spec.source,
        )?;
        let source_clip = match &spec.motion {
            Some(mpath) => {
                let Motion { performer, clip } =
                    load::load_motion(mpath, spec.animation.as_deref())?;
                let performer_map =
                    bone_map(&performer.skeleton, &spec.motion_map, &maps.motion, mpath)?;
                // The source body wears the motion: a skeletal copy from the motion's skeleton.
                skeletal_copy(
                    &performer.skeleton,
                    &performer_map,
                    &clip,
                    &source.skeleton,
                    &source_map,
                )
                .map_err(|e| {
                    copy_err(mpath, format!("cannot put this motion on the source: {e}"))
                })?
            }
            None => load::pick_animation(&source_asset, spec.animation.as_deref())
                .map_err(|m| FileError::new(&spec.source, m))?,
        };
        let target = load::load_character(&spec.target)?.character;
        let target_map = bone_map(
            &target.skeleton,
            &spec.target_map,
            &maps.target,
            &spec.target,
        )?;
        let copy = skeletal_copy(
            &source.skeleton,
            &source_map,
            &source_clip,
            &target.skeleton,
            &target_map,
        )
        .map_err(|e| copy_err(&spec.target, e))?;
        Ok(Scene {
            source,
            source_map,
            source_clip,
            target,
            target_map,
            copy,
        })
    }
}
