//! The scene renderer: what one view shows ([`ViewDraw`]) and the pipelines that draw it into a
//! [`ViewTarget`] — background, skinned characters (opaque, then see-through), the ground grid
//! and lines.
//!
//! Colours follow `render::raster`: shading multiplies sRGB-encoded albedo by the light, so a
//! picture from here matches one from the CPU rasteriser. Material and [`ColorMode::Uniform`]
//! colours are linear (as glTF stores them) and converted; per-vertex and line colours are
//! sRGB bytes.

use super::character::{CharacterGpu, SkinVertex};
use super::target::{COLOR_FORMAT, DEPTH_FORMAT};
use super::{GpuContext, ViewTarget};
use crate::raster::{Camera, Line, Projection};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use std::num::NonZeroU64;

/// How a character is coloured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColorMode {
    /// Each mesh's material base colour.
    Material,
    /// One linear RGB colour (0..1) for every mesh.
    Uniform([f32; 3]),
    /// The colours of [`CharacterGpu::set_vertex_colors`].
    PerVertex,
}

/// One character in a view.
#[derive(Clone, Copy)]
pub struct CharacterDraw<'a> {
    pub character: &'a CharacterGpu,
    pub color: ColorMode,
    /// 1 solid; below 1 see-through (alpha blended, drawn after the opaque ones, no depth
    /// write); 0 or less not drawn.
    pub alpha: f32,
    /// World offset added to every vertex (metres).
    pub offset: Vec3,
}

/// Everything one view shows, for one frame.
#[derive(Clone, Copy)]
pub struct ViewDraw<'a> {
    pub camera: &'a Camera,
    pub characters: &'a [CharacterDraw<'a>],
    /// World-space segments (metres) with sRGB colours, widths in pixels; depth-tested ones are
    /// hidden behind meshes, the others drawn on top. A line with `a == b` is a square point of
    /// `width` pixels.
    pub lines: &'a [Line],
    /// Draw the ground grid at y = 0 (see [`Style`]).
    pub grid: bool,
    /// Linear clear colour (unless [`Style::background_gradient`] is set).
    pub background: [f32; 3],
}

/// Look settings that rarely change, shared by every view of a renderer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// A vertical gradient (top row, bottom row; sRGB bytes) drawn instead of
    /// [`ViewDraw::background`]; `None`: clear to the view's colour.
    pub background_gradient: Option<[[u8; 3]; 2]>,
    /// Grid line colour (sRGB bytes) and opacity (0..1).
    pub grid_color: [u8; 3],
    pub grid_opacity: f32,
    /// Grid cell size and half the grid's side (metres); the grid is centred below the
    /// camera's target, snapped to whole cells, and fades out towards its edge.
    pub grid_spacing: f32,
    pub grid_half_extent: f32,
    /// Ambient light (0..1); the headlight and the key light add to it.
    pub ambient: f32,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            background_gradient: None,
            grid_color: [92, 98, 110],
            grid_opacity: 0.6,
            grid_spacing: 0.25,
            grid_half_extent: 3.0,
            ambient: 0.2,
        }
    }
}

impl Style {
    /// The look of `render::raster`'s pictures: its background gradient and grid colour.
    pub fn raster() -> Style {
        let o = crate::raster::RenderOptions::default();
        Style {
            background_gradient: Some([o.background_top, o.background_bottom]),
            grid_color: o.grid_color,
            ambient: o.ambient,
            ..Style::default()
        }
    }
}

/// The view uniform (group 0), as `view.wgsl` declares it.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ViewUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    forward: [f32; 4],
    head: [f32; 4],
    key: [f32; 4],
    viewport: [f32; 4],
    grid: [f32; 4],
    grid_color: [f32; 4],
    background_top: [f32; 4],
    background_bottom: [f32; 4],
}

/// One mesh draw's uniform (group 1, dynamic offset), as `mesh.wgsl` declares it.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct DrawUniform {
    offset: [f32; 4],
    color: [f32; 4],
    flags: [u32; 4],
}

/// One line segment as the line pipelines read it (an instance, 32 bytes).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LineInstance {
    a: [f32; 3],
    width: f32,
    b: [f32; 3],
    color: [u8; 4],
}

impl LineInstance {
    const ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Unorm8x4
    ];
}

/// Lines the renderer's line buffer holds at first (it doubles when a frame needs more).
const INITIAL_LINES: usize = 1024;
/// Mesh draws the draw-uniform buffer holds at first.
const INITIAL_DRAWS: usize = 16;

/// Pipelines and per-frame buffers for drawing [`ViewDraw`]s. Each [`SceneRenderer::render`]
/// submits its own commands, so one renderer can draw several views per frame (its shared
/// uniform and line buffers are rewritten between submissions, in queue order).
pub struct SceneRenderer {
    pub style: Style,
    /// Samples per pixel the pipelines draw with (the context's when created).
    samples: u32,
    skin_layout: wgpu::BindGroupLayout,
    draw_layout: wgpu::BindGroupLayout,
    background: wgpu::RenderPipeline,
    mesh_opaque: wgpu::RenderPipeline,
    mesh_blended: wgpu::RenderPipeline,
    grid: wgpu::RenderPipeline,
    lines_depth_tested: wgpu::RenderPipeline,
    lines_on_top: wgpu::RenderPipeline,
    view_buffer: wgpu::Buffer,
    view_bind: wgpu::BindGroup,
    /// Draw uniforms, one slot of `draw_stride` bytes per mesh draw.
    draw_buffer: wgpu::Buffer,
    draw_bind: wgpu::BindGroup,
    draw_stride: usize,
    draw_capacity: usize,
    line_buffer: wgpu::Buffer,
    line_capacity: usize,
    /// Scratch, kept so that a frame allocates nothing once they are large enough.
    draw_bytes: Vec<u8>,
    line_instances: Vec<LineInstance>,
}

impl SceneRenderer {
    /// Compile the shaders and build the pipelines for [`ViewTarget`]s.
    pub fn new(ctx: &GpuContext) -> SceneRenderer {
        let device = &ctx.device;
        let samples = ctx.msaa_samples;
        let uniform_entry = |dynamic: bool, size: usize| wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: dynamic,
                min_binding_size: NonZeroU64::new(size as u64),
            },
            count: None,
        };
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view uniform"),
            entries: &[uniform_entry(false, size_of::<ViewUniform>())],
        });
        let draw_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("draw uniform"),
            entries: &[uniform_entry(true, size_of::<DrawUniform>())],
        });
        let skin_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("skin matrices"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: NonZeroU64::new(64),
                },
                count: None,
            }],
        });
        let layout = |label, groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let view_only = layout("view only", &[Some(&view_layout)]);
        let mesh_layout = layout(
            "mesh",
            &[Some(&view_layout), Some(&draw_layout), Some(&skin_layout)],
        );
        let module = |label, source: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(
                    format!("{}\n{source}", include_str!("view.wgsl")).into(),
                ),
            })
        };
        let mesh_shader = module("mesh.wgsl", include_str!("mesh.wgsl"));
        let line_shader = module("lines.wgsl", include_str!("lines.wgsl"));
        let grid_shader = module("grid.wgsl", include_str!("grid.wgsl"));
        let background_shader = module("background.wgsl", include_str!("background.wgsl"));

        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: size_of::<SkinVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &SkinVertex::ATTRIBUTES,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: 4,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![6 => Unorm8x4],
            }),
        ];
        let line_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<LineInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &LineInstance::ATTRIBUTES,
        })];
        let pipeline = |spec: PipelineSpec| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(spec.label),
                layout: Some(spec.layout),
                vertex: wgpu::VertexState {
                    module: spec.shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: spec.buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    // Both sides are lit; either winding is drawn.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(spec.depth_write),
                    depth_compare: Some(spec.depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: spec.shader,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        use wgpu::CompareFunction::{Always, Less, LessEqual};
        let background = pipeline(PipelineSpec {
            label: "background",
            layout: &view_only,
            shader: &background_shader,
            buffers: &[],
            depth_write: false,
            depth_compare: Always,
            blend: false,
        });
        let mesh_opaque = pipeline(PipelineSpec {
            label: "mesh (opaque)",
            layout: &mesh_layout,
            shader: &mesh_shader,
            buffers: &mesh_buffers,
            depth_write: true,
            depth_compare: Less,
            blend: false,
        });
        let mesh_blended = pipeline(PipelineSpec {
            label: "mesh (see-through)",
            layout: &mesh_layout,
            shader: &mesh_shader,
            buffers: &mesh_buffers,
            depth_write: false,
            depth_compare: Less,
            blend: true,
        });
        let grid = pipeline(PipelineSpec {
            label: "grid",
            layout: &view_only,
            shader: &grid_shader,
            buffers: &[],
            depth_write: false,
            depth_compare: Less,
            blend: true,
        });
        let lines_depth_tested = pipeline(PipelineSpec {
            label: "lines (depth-tested)",
            layout: &view_only,
            shader: &line_shader,
            buffers: &line_buffers,
            depth_write: false,
            depth_compare: LessEqual,
            blend: true,
        });
        let lines_on_top = pipeline(PipelineSpec {
            label: "lines (on top)",
            layout: &view_only,
            shader: &line_shader,
            buffers: &line_buffers,
            depth_write: false,
            depth_compare: Always,
            blend: true,
        });

        let view_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view uniform"),
            size: size_of::<ViewUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let view_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view uniform"),
            layout: &view_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: view_buffer.as_entire_binding(),
            }],
        });
        let align = device.limits().min_uniform_buffer_offset_alignment as usize;
        let draw_stride = size_of::<DrawUniform>().div_ceil(align) * align;
        let (draw_buffer, draw_bind) = draw_buffer(ctx, &draw_layout, draw_stride, INITIAL_DRAWS);
        SceneRenderer {
            style: Style::default(),
            samples,
            skin_layout,
            draw_layout,
            background,
            mesh_opaque,
            mesh_blended,
            grid,
            lines_depth_tested,
            lines_on_top,
            view_buffer,
            view_bind,
            draw_buffer,
            draw_bind,
            draw_stride,
            draw_capacity: INITIAL_DRAWS,
            line_buffer: line_buffer(ctx, INITIAL_LINES),
            line_capacity: INITIAL_LINES,
            draw_bytes: Vec::new(),
            line_instances: Vec::new(),
        }
    }

    /// The bind group layout of a character's skinning matrices.
    pub(crate) fn skin_layout(&self) -> &wgpu::BindGroupLayout {
        &self.skin_layout
    }

    /// Record and submit one frame of `draw` into `target` (does not wait for the GPU).
    ///
    /// # Panics
    /// When `target` was made with another sample count than this renderer (both take the
    /// context's [`GpuContext::msaa_samples`] when created).
    pub fn render(&mut self, ctx: &GpuContext, target: &mut ViewTarget, draw: &ViewDraw) {
        assert_eq!(
            target.samples(),
            self.samples,
            "the view target and the renderer were made with different MSAA sample counts"
        );
        let (width, height) = target.size();
        ctx.queue.write_buffer(
            &self.view_buffer,
            0,
            bytemuck::bytes_of(&self.view_uniform(draw, width, height)),
        );
        self.upload_draw_uniforms(ctx, draw);
        let (tested, total) = self.upload_lines(ctx, draw.lines);
        let visible = || draw.characters.iter().filter(|c| c.alpha > 0.0);

        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("scene view"),
            });
        {
            let [r, g, b] = draw.background.map(f64::from);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene view"),
                color_attachments: &[Some(target.color_attachment(wgpu::Color {
                    r,
                    g,
                    b,
                    a: 1.0,
                }))],
                depth_stencil_attachment: Some(target.depth_attachment()),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.view_bind, &[]);
            if self.style.background_gradient.is_some() {
                pass.set_pipeline(&self.background);
                pass.draw(0..3, 0..1);
            }
            // Opaque characters, the grid, see-through characters, then lines.
            for see_through in [false, true] {
                if see_through && draw.grid {
                    pass.set_pipeline(&self.grid);
                    pass.draw(0..6, 0..1);
                }
                pass.set_pipeline(if see_through {
                    &self.mesh_blended
                } else {
                    &self.mesh_opaque
                });
                let mut first_slot = 0usize;
                for c in visible() {
                    let first = first_slot;
                    first_slot += c.character.meshes.len();
                    if (c.alpha < 1.0) != see_through {
                        continue;
                    }
                    pass.set_bind_group(2, &c.character.skin_bind, &[]);
                    for (k, m) in c.character.meshes.iter().enumerate() {
                        if m.index_count == 0 {
                            continue;
                        }
                        let offset = ((first + k) * self.draw_stride) as u32;
                        pass.set_bind_group(1, &self.draw_bind, &[offset]);
                        pass.set_vertex_buffer(0, m.vertices.slice(..));
                        pass.set_vertex_buffer(1, m.colors.slice(..));
                        pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                        pass.draw_indexed(0..m.index_count, 0, 0..1);
                    }
                }
            }
            if total > 0 {
                pass.set_vertex_buffer(0, self.line_buffer.slice(..));
                if tested > 0 {
                    pass.set_pipeline(&self.lines_depth_tested);
                    pass.draw(0..6, 0..tested);
                }
                if total > tested {
                    pass.set_pipeline(&self.lines_on_top);
                    pass.draw(0..6, tested..total);
                }
            }
        }
        ctx.queue.submit(Some(encoder.finish()));
    }

    /// Write one draw-uniform slot per mesh of every visible character, in draw order
    /// (growing the buffer when they do not fit).
    fn upload_draw_uniforms(&mut self, ctx: &GpuContext, draw: &ViewDraw) {
        self.draw_bytes.clear();
        for c in draw.characters.iter().filter(|c| c.alpha > 0.0) {
            for m in &c.character.meshes {
                let [r, g, b] = match c.color {
                    ColorMode::Material | ColorMode::PerVertex => {
                        [m.base_color[0], m.base_color[1], m.base_color[2]]
                    }
                    ColorMode::Uniform(rgb) => rgb,
                };
                let u = DrawUniform {
                    offset: c.offset.extend(0.0).into(),
                    color: [r, g, b, c.alpha.min(1.0)],
                    flags: [
                        matches!(c.color, ColorMode::PerVertex) as u32,
                        m.skinned as u32,
                        0,
                        0,
                    ],
                };
                let start = self.draw_bytes.len();
                self.draw_bytes.extend_from_slice(bytemuck::bytes_of(&u));
                self.draw_bytes.resize(start + self.draw_stride, 0);
            }
        }
        let slots = self.draw_bytes.len() / self.draw_stride;
        if slots > self.draw_capacity {
            self.draw_capacity = slots.next_power_of_two();
            (self.draw_buffer, self.draw_bind) =
                draw_buffer(ctx, &self.draw_layout, self.draw_stride, self.draw_capacity);
        }
        if !self.draw_bytes.is_empty() {
            ctx.queue
                .write_buffer(&self.draw_buffer, 0, &self.draw_bytes);
        }
    }

    /// Write the finite lines into the line buffer, depth-tested ones first (growing it when
    /// they do not fit); returns (depth-tested count, total).
    fn upload_lines(&mut self, ctx: &GpuContext, lines: &[Line]) -> (u32, u32) {
        self.line_instances.clear();
        let mut tested = 0;
        for depth_test in [true, false] {
            self.line_instances.extend(
                lines
                    .iter()
                    .filter(|l| l.depth_test == depth_test && l.a.is_finite() && l.b.is_finite())
                    .map(|l| LineInstance {
                        a: l.a.into(),
                        width: l.width,
                        b: l.b.into(),
                        color: [l.color[0], l.color[1], l.color[2], 255],
                    }),
            );
            if depth_test {
                tested = self.line_instances.len() as u32;
            }
        }
        if self.line_instances.len() > self.line_capacity {
            self.line_capacity = self.line_instances.len().next_power_of_two();
            self.line_buffer = line_buffer(ctx, self.line_capacity);
        }
        if !self.line_instances.is_empty() {
            ctx.queue.write_buffer(
                &self.line_buffer,
                0,
                bytemuck::cast_slice(&self.line_instances),
            );
        }
        (tested, self.line_instances.len() as u32)
    }

    /// The view uniform for `draw` in a `width × height` target.
    fn view_uniform(&self, draw: &ViewDraw, width: u32, height: u32) -> ViewUniform {
        let camera = draw.camera;
        let style = &self.style;
        let (right, up, forward) = camera.basis();
        let head = -forward;
        let key = (-forward * 0.55 + up * 0.75 - right * 0.45).normalize();
        let ambient = style.ambient.clamp(0.0, 1.0);
        let perspective = matches!(camera.projection, Projection::Perspective { .. });
        let spacing = style.grid_spacing.max(1e-3);
        let snap = |v: f32| (v / spacing).round() * spacing;
        // sRGB bytes as 0..1, with an alpha.
        let encoded = |c: [u8; 3], a: f32| {
            let [r, g, b] = c.map(|v| v as f32 / 255.0);
            [r, g, b, a]
        };
        let [top, bottom] = style.background_gradient.unwrap_or([[0; 3]; 2]);
        ViewUniform {
            view_proj: camera
                .view_proj(width as f32 / height as f32)
                .to_cols_array_2d(),
            eye: camera.eye.extend(perspective as u32 as f32).into(),
            forward: forward.extend(0.0).into(),
            head: head.extend(0.62 * (1.0 - ambient * 0.5)).into(),
            key: key.extend(0.38 * (1.0 - ambient * 0.5)).into(),
            viewport: [width as f32, height as f32, ambient, 0.0],
            grid: [
                snap(camera.target.x),
                spacing,
                snap(camera.target.z),
                style.grid_half_extent.max(spacing),
            ],
            grid_color: encoded(style.grid_color, style.grid_opacity.clamp(0.0, 1.0)),
            background_top: encoded(top, 1.0),
            background_bottom: encoded(bottom, 1.0),
        }
    }
}

/// The fields that differ between pipelines.
struct PipelineSpec<'a> {
    label: &'a str,
    layout: &'a wgpu::PipelineLayout,
    shader: &'a wgpu::ShaderModule,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    blend: bool,
}

/// A draw-uniform buffer of `capacity` slots and its bind group (one slot bound at a time).
fn draw_buffer(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    stride: usize,
    capacity: usize,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("draw uniforms"),
        size: (stride * capacity) as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("draw uniforms"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &buffer,
                offset: 0,
                size: NonZeroU64::new(size_of::<DrawUniform>() as u64),
            }),
        }],
    });
    (buffer, bind)
}

/// A line instance buffer of `capacity` segments.
fn line_buffer(ctx: &GpuContext, capacity: usize) -> wgpu::Buffer {
    ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lines"),
        size: (capacity * size_of::<LineInstance>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Render one view headless at `width × height` and read it back as RGB (blocking).
pub fn render_image(
    ctx: &GpuContext,
    renderer: &mut SceneRenderer,
    draw: &ViewDraw,
    width: u32,
    height: u32,
) -> Result<image::RgbImage, super::GpuError> {
    let mut target = ViewTarget::new(ctx, width, height);
    renderer.render(ctx, &mut target, draw);
    let rgba = target.read_rgba(ctx)?;
    Ok(image::DynamicImage::ImageRgba8(rgba).into_rgb8())
}

/// An sRGB-encoded colour (0..1, as `render::raster` takes them) as linear.
pub fn srgb_to_linear(c: [f32; 3]) -> [f32; 3] {
    c.map(|v| {
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    })
}
