//! Rendering: a CPU rasteriser that writes PNGs headless (`raster`, `row`, `sensors_view`),
//! the body colours and the heatmap ramp (`palette`), and the wgpu renderer the editor and the
//! CLI draw with (`gpu`).
//!
//! It owns pictures of the core's types and nothing else: it depends on the core, wgpu and
//! image, and must not depend on egui, eframe or clap (the editor and the command use it, not
//! the other way round).

pub mod gpu;
pub mod palette;
pub mod raster;
pub mod row;
pub mod sensors_view;
