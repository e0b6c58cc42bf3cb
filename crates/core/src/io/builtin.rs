//! Built-in bodies and motions: `builtin:NAME` wherever a file is accepted.
//!
//! They live in the project's `assets/` (made by `tools/make_bodies.py` and `tangent author`);
//! see `assets/LICENSES.md`.

use super::{FileError, FileErrorKind};
use std::path::{Path, PathBuf};

/// The prefix that names a built-in asset.
pub const PREFIX: &str = "builtin:";

/// What a built-in is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Body,
    Motion,
}

/// Built-in names, their kind, file under `assets/`, and a line about each.
pub const BUILTINS: &[(&str, Kind, &str, &str)] = &[
    (
        "slim",
        Kind::Body,
        "characters/slim.glb",
        "slim adult (the motions' own body)",
    ),
    (
        "heavy",
        Kind::Body,
        "characters/heavy.glb",
        "heavy adult: belly and arms that collide",
    ),
    (
        "child",
        Kind::Body,
        "characters/child.glb",
        "child: large head, short limbs",
    ),
    (
        "clap",
        Kind::Motion,
        "motions/clap.glb",
        "hands meet several times",
    ),
    ("hips", Kind::Motion, "motions/hips.glb", "hands on hips"),
    (
        "cross",
        Kind::Motion,
        "motions/cross.glb",
        "arms crossed over the chest",
    ),
    ("head", Kind::Motion, "motions/head.glb", "hand on head"),
    (
        "squat",
        Kind::Motion,
        "motions/squat.glb",
        "squat with hands on the knees",
    ),
    (
        "walk",
        Kind::Motion,
        "motions/walk.glb",
        "walk, no contact (control)",
    ),
];

/// The default scene: the slim body's clap copied onto the heavy body.
pub const DEFAULT_SOURCE: &str = "builtin:slim";
pub const DEFAULT_MOTION: &str = "builtin:clap";
pub const DEFAULT_TARGET: &str = "builtin:heavy";

/// The folder holding the assets: `$TANGENT_ASSETS`, else the workspace's `assets/` (for
/// `cargo run` and tests), else `assets/` beside the executable.
pub fn assets_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("TANGENT_ASSETS") {
        return PathBuf::from(dir);
    }
    let crate_assets = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets"));
    // Canonical, so messages show `…/assets/…`, not `crates/core/../../assets/…`.
    if let Ok(dir) = crate_assets.canonicalize() {
        if dir.is_dir() {
            return dir;
        }
    }
    std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(|p| p.join("assets")))
        .unwrap_or(crate_assets)
}

/// The file a path names: `builtin:NAME` maps into `assets/`, anything else is itself.
pub fn resolve(path: &Path) -> Result<PathBuf, FileError> {
    let Some(name) = path.to_str().and_then(|s| s.strip_prefix(PREFIX)) else {
        return Ok(path.to_path_buf());
    };
    match BUILTINS.iter().find(|b| b.0 == name) {
        Some((_, _, file, _)) => {
            let full = assets_dir().join(file);
            if full.is_file() {
                Ok(full)
            } else {
                Err(FileError::new(
                    path,
                    FileErrorKind::BuiltinMissing { at: full },
                ))
            }
        }
        None => Err(FileError::new(
            path,
            FileErrorKind::NoSuchBuiltin {
                known: BUILTINS
                    .iter()
                    .map(|b| format!("{PREFIX}{}", b.0))
                    .collect::<Vec<_>>()
                    .join(", "),
            },
        )),
    }
}

/// True when `path` is a `builtin:` name.
pub fn is_builtin(path: &Path) -> bool {
    path.to_str().is_some_and(|s| s.starts_with(PREFIX))
}
