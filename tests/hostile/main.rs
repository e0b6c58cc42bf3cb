//! Hostile and extreme input (issue 12): every case gives a clear error naming the file, or a
//! correct result, within bounded memory and time; no input, built-in asset or non-regular
//! file is ever overwritten. The cases are generated here, small; nothing large is committed.
//!
//! - `parsers`: glTF and BVH files that break their formats or ask for too much;
//! - `outputs`: output paths that would destroy something;
//! - `settings`: presets, sessions and bone maps that are wrong or out of range;
//! - `fuzz`: bounded-time mutation fuzzing of the loaders and the settings parser, seeded with
//!   the built-in and shared files.

mod common;
mod fuzz;
mod outputs;
mod parsers;
mod settings;
