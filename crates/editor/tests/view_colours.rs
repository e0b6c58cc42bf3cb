//! egui shows a view texture in the colours the renderer drew it in (through the plain
//! `Rgba8Unorm` view; the sRGB one would decode the colours once more). Needs a wgpu adapter
//! (skips without one, except under `CI`).

use glam::Vec3;
use tangent_render::gpu::*;
use tangent_render::raster::Camera;

use tangent_testkit::gpu_context as context;

/// Draw `texture` over a whole `size × size` sRGB target through egui's own renderer (as
/// the editor shows a view) and read back the middle pixel.
fn shown_by_egui(ctx: &GpuContext, texture: &wgpu::TextureView, size: u32) -> [u8; 4] {
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let mut egui =
        egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
    let id = egui.register_native_texture(&ctx.device, texture, wgpu::FilterMode::Nearest);
    let mut mesh = egui::Mesh::with_texture(id);
    let r = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size as f32, size as f32));
    mesh.add_rect_with_uv(
        r,
        egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        egui::Color32::WHITE,
    );
    let jobs = [egui::ClippedPrimitive {
        clip_rect: r,
        primitive: egui::epaint::Primitive::Mesh(mesh),
    }];
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: [size, size],
        pixels_per_point: 1.0,
    };
    // The screen: a single-sampled sRGB target like eframe's surface.
    let single = GpuContext::new(
        ctx.device.clone(),
        ctx.queue.clone(),
        ctx.adapter_name.clone(),
    )
    .with_msaa_samples(1);
    let screen_target = ViewTarget::new(&single, size, size);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let extra = egui.update_buffers(&ctx.device, &ctx.queue, &mut encoder, &jobs, &screen);
    {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui over a view"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: screen_target.color_view(),
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        egui.render(&mut pass.forget_lifetime(), &jobs, &screen);
    }
    ctx.queue
        .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
    let img = screen_target.read_rgba(ctx).unwrap();
    img.get_pixel(size / 2, size / 2).0
}

#[test]
fn egui_shows_the_view_with_the_colours_it_was_drawn_in() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let camera = Camera::front(Vec3::new(-1.0, 0.0, -0.1), Vec3::new(1.0, 2.0, 0.1));
    // A plain clear colour (linear 0.2, 0.05, 0.6) is enough: no geometry, no grid.
    let draw = ViewDraw {
        camera: &camera,
        characters: &[],
        lines: &[],
        grid: false,
        background: [0.2, 0.05, 0.6],
    };
    let mut target = ViewTarget::new(&ctx, 32, 32);
    renderer.render(&ctx, &mut target, &draw);
    let drawn = target.read_rgba(&ctx).unwrap().get_pixel(16, 16).0;
    let shown = shown_by_egui(&ctx, target.display_view(), 32);
    for c in 0..3 {
        assert!(
            (drawn[c] as i32 - shown[c] as i32).abs() <= 2,
            "egui shows {shown:?} for a view drawn {drawn:?}"
        );
    }
    // Through the sRGB view egui would decode the colour once more: visibly darker. This is
    // the mistake the display view avoids, and the check above catches.
    let wrong = shown_by_egui(&ctx, target.color_view(), 32);
    assert!(
        (drawn[0] as i32 - wrong[0] as i32) > 20,
        "the sRGB view should look darker: {wrong:?} vs {drawn:?}"
    );
    // After a resize the view is new and shows the same colour.
    assert!(target.resize(&ctx, 40, 40));
    renderer.render(&ctx, &mut target, &draw);
    let again = shown_by_egui(&ctx, target.display_view(), 40);
    assert!((again[0] as i32 - drawn[0] as i32).abs() <= 2, "{again:?}");
}
