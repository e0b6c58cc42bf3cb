//! Batches of retargets (`tangent batch`): what a batch writes that other tools read. The
//! summary's format is here, in the core, so that the CLI that writes it and the editor's
//! review queue that reads it share one definition.

pub mod summary;
