//! Files in and out: glTF and BVH import, GLB export, bone map files.

pub mod bone_map_file;
pub mod builtin;
pub mod bvh;
pub mod error;
pub mod glb_export;
pub mod gltf_import;
pub mod load;

pub use error::{AnimationError, ExportError, FileError, FileErrorKind, ImportError};

/// Write `bytes` to a temporary file beside `path` (synced), then rename it over `path`, so a
/// failed write never leaves a half-written file; on failure the temporary file is removed.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<(), FileError> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| FileError::new(path, FileErrorKind::NoFileName))?;
    // Unique per process and per write, so parallel writes never share a temporary file.
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let unique = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.tmp-{}-{unique}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    };
    if let Err(e) = write() {
        let _ = std::fs::remove_file(&tmp);
        return Err(FileError::new(
            path,
            FileErrorKind::Write {
                tmp,
                error: std::sync::Arc::new(e),
            },
        ));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        FileError::new(
            path,
            FileErrorKind::Rename {
                tmp,
                error: std::sync::Arc::new(e),
            },
        )
    })
}
