//! Bone map files: RON (JSON for `.json`) naming the joint of each profile bone, written through
//! a temporary file and resolved against a skeleton on reading. Errors name the file.

use super::{write_atomic, FileError};
use crate::rig::bone_map::BoneMapFile;
use crate::rig::{BoneMap, Skeleton};
use std::path::Path;

/// Write `map` (JSON for `.json`, RON otherwise) through a temporary file in the same folder,
/// renamed into place.
pub fn save_bone_map(map: &BoneMap, skeleton: &Skeleton, path: &Path) -> Result<(), FileError> {
    let file = map.to_file(skeleton);
    let text = if is_json(path) {
        serde_json::to_string_pretty(&file).map_err(|e| FileError::encode(path, "JSON", e))?
    } else {
        ron::ser::to_string_pretty(&file, ron::ser::PrettyConfig::default())
            .map_err(|e| FileError::encode(path, "RON", e))?
    };
    write_atomic(path, (text + "\n").as_bytes())
}

/// Read a map written by [`save_bone_map`] (or by hand) and resolve it against `skeleton`.
pub fn load_bone_map(skeleton: &Skeleton, path: &Path) -> Result<BoneMap, FileError> {
    let text = super::read::read_text_bounded(path, crate::limits::TEXT_FILE_BYTES)?;
    let file: BoneMapFile = if is_json(path) {
        serde_json::from_str(&text).map_err(|e| FileError::syntax(path, "JSON parse error", e))?
    } else {
        ron::from_str(&text).map_err(|e| FileError::syntax(path, "RON parse error", e))?
    };
    BoneMap::from_file(skeleton, &file).map_err(|e| FileError::new(path, e))
}

fn is_json(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}
