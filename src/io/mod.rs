//! Files in and out: glTF and BVH import, GLB export.

pub mod bvh;
pub mod error;
pub mod glb_export;
pub mod gltf_import;
pub mod load;

pub use error::FileError;

/// Write `bytes` to a temporary file beside `path`, then rename it over `path`, so a failed
/// write never leaves a half-written file.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<(), FileError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| FileError::new(path, "not a file name"))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        FileError::new(path, format!("cannot write: {e}"))
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        FileError::new(path, format!("cannot write: {e}"))
    })
}
