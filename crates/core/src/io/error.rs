//! Errors from reading and writing files.
//!
//! Each layer says what went wrong in its own terms, without knowing the file: the rig's
//! [`SkeletonError`], [`ClipError`] and [`BoneMapError`], the importers' [`ImportError`], the
//! exporter's [`ExportError`]. The function that opened the file wraps that in a
//! [`FileError`], so every message names its file (as `path: what is wrong`) and a caller can
//! still match on what went wrong.
//!
//! Messages hold their cause's text rather than exposing it as `source()`, so printing the
//! chain (`{:#}` in the CLI) says each thing once. Errors are `Clone` (I/O errors behind an
//! `Arc`): one unreadable file is reported for every case that needed it.

use crate::rig::bone_map::BoneMapError;
use crate::rig::clip::ClipError;
use crate::rig::skeleton::SkeletonError;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A file could not be read, understood or written. Shown to the user as `path: kind`.
#[derive(Clone, Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub kind: FileErrorKind,
}

impl FileError {
    pub fn new(path: impl AsRef<Path>, kind: impl Into<FileErrorKind>) -> Self {
        FileError {
            path: path.as_ref().to_path_buf(),
            kind: kind.into(),
        }
    }

    /// The file could not be read.
    pub fn read(path: impl AsRef<Path>, error: std::io::Error) -> Self {
        FileError::new(path, FileErrorKind::Read(Arc::new(error)))
    }

    /// The value could not be written as `what` (RON, JSON, PNG).
    pub fn encode(path: impl AsRef<Path>, what: &'static str, message: impl ToString) -> Self {
        FileError::new(
            path,
            FileErrorKind::Encode {
                what,
                message: message.to_string(),
            },
        )
    }

    /// The file is not valid `what` (RON, JSON, a session, a settings preset): the parser's
    /// message.
    pub fn syntax(path: impl AsRef<Path>, what: &'static str, message: impl ToString) -> Self {
        FileError::new(
            path,
            FileErrorKind::Syntax {
                what,
                message: message.to_string(),
            },
        )
    }
}

/// What went wrong with a file.
#[derive(Clone, Debug, thiserror::Error)]
pub enum FileErrorKind {
    #[error("cannot read: {0}")]
    Read(Arc<std::io::Error>),
    #[error("cannot list the folder: {0}")]
    List(Arc<std::io::Error>),
    #[error("{what}: {message}")]
    Syntax { what: &'static str, message: String },
    #[error("output path has no file name")]
    NoFileName,
    #[error("cannot write (temporary file {}): {error}", tmp.display())]
    Write {
        tmp: PathBuf,
        error: Arc<std::io::Error>,
    },
    #[error("cannot move {} into place: {error}", tmp.display())]
    Rename {
        tmp: PathBuf,
        error: Arc<std::io::Error>,
    },
    #[error("cannot create folder: {0}")]
    CreateFolder(Arc<std::io::Error>),
    #[error("refusing to overwrite input {} (choose another output path)", input.display())]
    WouldOverwriteInput { input: PathBuf },
    #[error("refusing to write into the built-in assets in {} (choose another output path)", assets.display())]
    WouldOverwriteBuiltin { assets: PathBuf },
    #[error("refusing to replace something that is not a regular file (a device, a FIFO, a folder or a link)")]
    WouldReplaceNonRegular,
    #[error("given as both {first} and {second}: each output needs its own path")]
    OutputGivenTwice {
        first: &'static str,
        second: &'static str,
    },
    #[error("the folder {} does not exist", folder.display())]
    NoSuchFolder { folder: PathBuf },
    #[error("not a regular file (a device, a FIFO or a folder): Tangent reads only files")]
    NotRegularFile,
    #[error(
        "the file is {bytes} bytes, over the limit of {limit} ({})",
        crate::limits::HOW_TO_RAISE
    )]
    FileTooLarge { bytes: u64, limit: u64 },
    #[error("cannot encode {what}: {message}")]
    Encode { what: &'static str, message: String },
    #[error("no such built-in; known: {known}")]
    NoSuchBuiltin { known: String },
    #[error("built-in asset missing at {} (rebuild the assets)", at.display())]
    BuiltinMissing { at: PathBuf },
    #[error(transparent)]
    Import(#[from] ImportError),
    #[error(transparent)]
    Export(#[from] ExportError),
    #[error(transparent)]
    BoneMap(#[from] BoneMapError),
    /// A settings preset or a session with a value out of range: `what` is "bad settings" or
    /// "bad session"; the error names the field, the value and what is allowed.
    #[error("{what}: {error}")]
    Invalid {
        what: &'static str,
        error: crate::retarget::settings_check::SettingsError,
    },
}

/// What a glTF or BVH file holds that Tangent cannot take.
#[derive(Clone, Debug, thiserror::Error)]
pub enum ImportError {
    /// The file breaks its format's rules: truncated, bad syntax, indices out of range,
    /// numbers that are not finite, a node hierarchy with a cycle.
    #[error("{0}")]
    Malformed(String),
    /// A valid file Tangent does not handle (a stretch above the skeleton, no skinned mesh, a
    /// BVH given as a body).
    #[error("{0}")]
    Unsupported(String),
    /// A reference Tangent will not follow (a buffer outside the file's folder).
    #[error("{0}")]
    Refused(String),
    #[error("unknown {role} format '.{extension}': expected {expected}")]
    UnknownFormat {
        role: &'static str,
        extension: String,
        expected: &'static str,
    },
    /// More of something than Tangent takes ([`crate::limits`]), refused before it is
    /// allocated.
    #[error(
        "{what}: {count} is over the limit of {limit} ({})",
        crate::limits::HOW_TO_RAISE
    )]
    OverLimit {
        what: String,
        count: String,
        limit: String,
    },
    #[error(transparent)]
    Skeleton(SkeletonError),
    #[error(transparent)]
    Clip(#[from] ClipError),
    #[error(transparent)]
    Animation(#[from] AnimationError),
}

impl ImportError {
    /// `what` has `count`, more than `limit`.
    pub fn over_limit(
        what: impl Into<String>,
        count: impl std::fmt::Display,
        limit: impl std::fmt::Display,
    ) -> Self {
        ImportError::OverLimit {
            what: what.into(),
            count: count.to_string(),
            limit: limit.to_string(),
        }
    }
}

impl From<SkeletonError> for ImportError {
    fn from(e: SkeletonError) -> Self {
        ImportError::Skeleton(e)
    }
}

/// A glTF motion without the animation asked for.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AnimationError {
    #[error("the file has no animation: give a motion with --motion")]
    None,
    #[error("no animation named '{name}' (it has: {})", known.join(", "))]
    NoSuchName { name: String, known: Vec<String> },
}

/// Why a character or a clip cannot be written as glTF.
#[derive(Clone, Debug, thiserror::Error)]
pub enum ExportError {
    /// Something glTF cannot hold (too many vertices or joints, influences past its limits).
    #[error("cannot export: {0}")]
    Unsupported(String),
    /// Numbers that are not finite, or arrays that disagree.
    #[error("cannot export: {0}")]
    Invalid(String),
    #[error("cannot encode JSON: {0}")]
    Json(String),
}
