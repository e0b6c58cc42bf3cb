//! PLACEHOLDER until the exporter lands.
use super::FileError;
use crate::rig::{Character, Clip};
use std::path::Path;
pub fn export_glb(
    _c: &Character,
    _clips: &[Clip],
    out: &Path,
    _inputs: &[&Path],
) -> Result<(), FileError> {
    Err(FileError::new(out, "export not built yet"))
}
pub fn refuse_overwriting_inputs(_out: &Path, _inputs: &[&Path]) -> Result<(), FileError> {
    Ok(())
}
