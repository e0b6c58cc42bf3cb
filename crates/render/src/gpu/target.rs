//! Where a view is drawn: a colour texture the editor shows (or the CLI reads back) and the
//! depth buffer, multisampled and resolved when [`GpuContext::msaa_samples`] > 1.

use super::GpuContext;

/// Format of the colour texture: 8-bit sRGB, so shaders write linear colour (egui reads it
/// through a plain `Rgba8Unorm` view, [`DISPLAY_FORMAT`]).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// What egui samples the colour texture as (see [`ViewTarget::display_view`]).
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Format of the depth buffer (clip depth 0 at the near plane, 1 at the far plane).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Longest time [`ViewTarget::read_rgba`] waits for the GPU (software rasterisers are slow).
const READ_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

/// A colour ([`COLOR_FORMAT`]) and depth render target of a size in pixels.
pub struct ViewTarget {
    size: (u32, u32),
    /// Samples per pixel (the context's [`GpuContext::msaa_samples`] when created).
    samples: u32,
    /// Single-sampled colour: what egui samples and what [`ViewTarget::read_rgba`] copies.
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    /// The same texture viewed as plain `Rgba8Unorm`: egui 0.37 treats texture samples as
    /// sRGB-encoded values (gamma space), so it must see the bytes undecoded.
    display_view: wgpu::TextureView,
    /// The multisampled colour buffer drawn into (resolved into `color`); `None` without MSAA.
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

impl ViewTarget {
    /// A target of `width × height` pixels (each at least 1, at most the device's limit).
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> ViewTarget {
        let max = ctx.device.limits().max_texture_dimension_2d;
        let size = (width.clamp(1, max), height.clamp(1, max));
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage, view_formats: &[wgpu::TextureFormat]| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats,
            })
        };
        let color = texture(
            "view colour",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            &[DISPLAY_FORMAT],
        );
        let samples = ctx.msaa_samples;
        let msaa_view = (samples > 1).then(|| {
            texture(
                "view colour (multisampled)",
                COLOR_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                &[],
            )
            .create_view(&Default::default())
        });
        let depth = texture(
            "view depth",
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
            &[],
        );
        ViewTarget {
            size,
            samples,
            color_view: color.create_view(&Default::default()),
            display_view: color.create_view(&wgpu::TextureViewDescriptor {
                label: Some("view colour (for egui)"),
                format: Some(DISPLAY_FORMAT),
                ..Default::default()
            }),
            color,
            msaa_view,
            depth_view: depth.create_view(&Default::default()),
        }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Samples per pixel of the colour and depth buffers drawn into.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Recreate the textures when the size (or the context's sample count) changed; returns true if it did (the caller then
    /// registers the new [`ViewTarget::color_view`] with egui again).
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) -> bool {
        let max = ctx.device.limits().max_texture_dimension_2d;
        if (width.clamp(1, max), height.clamp(1, max)) == self.size
            && self.samples == ctx.msaa_samples
        {
            return false;
        }
        *self = ViewTarget::new(ctx, width, height);
        true
    }

    /// The single-sampled colour texture's view (sRGB).
    pub fn color_view(&self) -> &wgpu::TextureView {
        &self.color_view
    }

    /// The colour texture as egui must see it (register this one with `egui_wgpu`): the same
    /// texels read as [`DISPLAY_FORMAT`], sRGB-encoded values left undecoded.
    pub fn display_view(&self) -> &wgpu::TextureView {
        &self.display_view
    }

    /// The colour attachment of a render pass that clears to `clear` (linear RGBA) and
    /// resolves into the colour texture when multisampled.
    pub(crate) fn color_attachment(
        &self,
        clear: wgpu::Color,
    ) -> wgpu::RenderPassColorAttachment<'_> {
        let (view, resolve_target) = match &self.msaa_view {
            Some(msaa) => (msaa, Some(&self.color_view)),
            None => (&self.color_view, None),
        };
        wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                // The multisampled buffer is not needed once resolved.
                store: if resolve_target.is_some() {
                    wgpu::StoreOp::Discard
                } else {
                    wgpu::StoreOp::Store
                },
            },
        }
    }

    /// The depth attachment of a render pass: cleared to the far plane, not kept.
    pub(crate) fn depth_attachment(&self) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        wgpu::RenderPassDepthStencilAttachment {
            view: &self.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }
    }

    /// Copy the colour texture back as an RGBA image (sRGB bytes, top row first), waiting for
    /// the GPU to finish what was submitted. Handles the 256-byte row alignment of copies.
    pub fn read_rgba(&self, ctx: &GpuContext) -> Result<image::RgbaImage, super::GpuError> {
        let readback = |e: &dyn std::fmt::Display| super::GpuError::Readback(e.to_string());
        let (w, h) = self.size;
        let row = w as usize * 4;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
        let padded = row.div_ceil(align) * align;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view readback"),
            size: (padded * h as usize) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("view readback"),
            });
        encoder.copy_texture_to_buffer(
            self.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded as u32),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        let submission = ctx.queue.submit(Some(encoder.finish()));
        let (send, recv) = std::sync::mpsc::channel();
        buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| drop(send.send(r)));
        ctx.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: Some(READ_TIMEOUT),
            })
            .map_err(|e| super::GpuError::Readback(format!("waiting for the GPU: {e}")))?;
        recv.recv()
            .map_err(|e| readback(&e))?
            .map_err(|e| readback(&e))?;
        let mut pixels = Vec::with_capacity(row * h as usize);
        {
            let data = buffer
                .slice(..)
                .get_mapped_range()
                .map_err(|e| readback(&e))?;
            for r in data.chunks_exact(padded) {
                pixels.extend_from_slice(&r[..row]);
            }
        }
        buffer.unmap();
        image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| readback(&"size mismatch"))
    }
}
