//! The picture rows of `render::row` drawn with wgpu: the same layout ([`layout_row`]), colours
//! and options, one [`ViewDraw`] per row with every character at its offset.

use super::renderer::srgb_to_linear;
use super::{
    render_image, CharacterDraw, CharacterGpu, ColorMode, GpuContext, SceneRenderer, Style,
    ViewDraw,
};
use crate::row::{layout_row, RowItem, RowOptions};
use image::RgbImage;
use tangent_core::rig::{Character, Clip};

/// Draws rows on the GPU, keeping each row position's character buffers between rows.
pub struct RowRenderer {
    renderer: SceneRenderer,
    /// One per item of the last row, with the character it was made from (by address).
    bodies: Vec<(*const Character, CharacterGpu)>,
}

impl RowRenderer {
    /// A renderer with `render::raster`'s look ([`Style::raster`]).
    pub fn new(ctx: &GpuContext) -> RowRenderer {
        let mut renderer = SceneRenderer::new(ctx);
        renderer.style = Style::raster();
        RowRenderer {
            renderer,
            bodies: Vec::new(),
        }
    }

    /// One row: each (character, clip, colour) at `frame`, as `render::row::render_row` draws
    /// it on the CPU.
    pub fn render_row(
        &mut self,
        ctx: &GpuContext,
        items: &[(&Character, &Clip, [f32; 3])],
        frame: usize,
        opts: &RowOptions,
        width: u32,
        height: u32,
    ) -> Result<RgbImage, super::GpuError> {
        let layout = layout_row(items, frame, opts, width, height);
        let same = self.bodies.len() == layout.items.len()
            && self
                .bodies
                .iter()
                .zip(&layout.items)
                .all(|((c, _), item)| std::ptr::eq(*c, item.character));
        if !same {
            self.bodies = layout
                .items
                .iter()
                .map(|item| {
                    let body = CharacterGpu::new(ctx, &self.renderer, item.character);
                    (item.character as *const Character, body)
                })
                .collect();
        }
        let mut colors: Vec<[u8; 4]> = Vec::new();
        for ((_, body), item) in self.bodies.iter_mut().zip(&layout.items) {
            body.set_pose(ctx, item.character, &item.global_pose);
            if let Some(meshes) = item.vertex_colors() {
                colors.clear();
                colors.extend(meshes.iter().flatten().map(|c| encode(*c)));
                body.set_vertex_colors(ctx, &colors);
            }
        }
        let draws: Vec<CharacterDraw> = self
            .bodies
            .iter()
            .zip(&layout.items)
            .map(|((_, body), item)| CharacterDraw {
                character: body,
                color: color_mode(item),
                alpha: 1.0,
                offset: item.offset,
            })
            .collect();
        let draw = ViewDraw {
            camera: &layout.camera,
            characters: &draws,
            lines: &layout.lines,
            grid: true,
            background: [0.0; 3],
        };
        render_image(ctx, &mut self.renderer, &draw, width, height)
    }
}

/// Per-vertex colours with penetration marks, else the item's colour (sRGB-encoded in the
/// row, linear for the renderer).
fn color_mode(item: &RowItem) -> ColorMode {
    if item.penetrating.is_some() {
        ColorMode::PerVertex
    } else {
        ColorMode::Uniform(srgb_to_linear(item.color))
    }
}

/// An sRGB-encoded 0..1 colour as RGBA8.
fn encode(c: [f32; 3]) -> [u8; 4] {
    let [r, g, b] = c.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
    [r, g, b, 255]
}
