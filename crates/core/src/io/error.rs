//! Errors from reading and writing files: each names the file and what is wrong.

use std::path::{Path, PathBuf};

/// A file could not be read or written. Shown to the user as `path: message`.
#[derive(Clone, Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub message: String,
}

impl FileError {
    pub fn new(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        FileError {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }
}
