//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// `../shared/data` beside the checkout, or `None` with a message saying the tests that need
/// it are skipped (a fresh clone has no `../shared`).
pub fn shared_data() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: ../shared/data is missing (a fresh clone has no shared data)");
        None
    }
}

pub fn character(name: &str) -> Option<PathBuf> {
    shared_data().map(|d| d.join("characters").join(name))
}

pub fn motion(name: &str) -> Option<PathBuf> {
    shared_data().map(|d| d.join("motions").join(name))
}
