//! PLACEHOLDER until the BVH importer lands.
use super::FileError;
use crate::rig::{Character, Clip};
use std::path::Path;
pub fn load_bvh(path: &Path) -> Result<(Character, Clip), FileError> {
    Err(FileError::new(path, "BVH import is not built yet"))
}
