//! The wgpu renderer: skinned characters (skinning on the GPU), per-vertex colours, lines and a
//! ground grid, drawn into [`ViewTarget`]s that the editor shows as egui textures or that are
//! read back as PNGs headless. Knows wgpu and the core's types, nothing of egui.
//!
//! ```no_run
//! # use tangent_render::gpu::*;
//! # use tangent_render::raster::Camera;
//! # fn demo(character: &tangent_core::rig::Character, pose: &[glam::Affine3A], camera: &Camera) -> Result<(), tangent_render::gpu::GpuError> {
//! let ctx = GpuContext::headless()?;
//! let mut renderer = SceneRenderer::new(&ctx);
//! let mut body = CharacterGpu::new(&ctx, &renderer, character);
//! body.set_pose(&ctx, character, pose);
//! let characters = [CharacterDraw {
//!     character: &body,
//!     color: ColorMode::Material,
//!     alpha: 1.0,
//!     offset: glam::Vec3::ZERO,
//! }];
//! let draw = ViewDraw {
//!     camera,
//!     characters: &characters,
//!     lines: &[],
//!     grid: true,
//!     background: [0.02, 0.02, 0.03],
//! };
//! let image = render_image(&ctx, &mut renderer, &draw, 640, 480)?;
//! # Ok(()) }
//! ```

pub mod character;
pub mod context;
pub mod error;
pub mod renderer;
pub mod row;
pub mod target;

pub use character::CharacterGpu;
pub use context::GpuContext;
pub use error::GpuError;
pub use renderer::{
    render_image, srgb_to_linear, CharacterDraw, ColorMode, SceneRenderer, Style, ViewDraw,
};
pub use target::ViewTarget;
