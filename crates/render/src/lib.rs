//! Rendering: a CPU rasteriser that writes PNGs headless, and the wgpu renderer the editor and
//! the CLI draw with.

pub mod gpu;
pub mod palette;
pub mod raster;
pub mod row;
pub mod sensors_view;
