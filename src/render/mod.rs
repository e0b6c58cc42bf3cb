//! Rendering: a CPU rasteriser that writes PNGs headless (the wgpu renderer comes with the editor).

pub mod raster;
pub mod row;
pub mod sensors_view;
