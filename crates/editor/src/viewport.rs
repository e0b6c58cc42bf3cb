//! The two 3D views, side by side: the source on the left, the target (copy or solved) on the
//! right. Each renders with the wgpu [`SceneRenderer`] into its own texture, shown as an egui
//! image. Camera moves and clicks go out as commands; the views own only what the pointer is
//! over (the hovered sensor, the view a dropped body goes to).

use super::command::{CameraChange, Command};
use super::document::Side;
use super::files::short_name;
use super::frame::SideFrame;
use super::overlays::{MeshStyle, RayFilter};
use super::session::TargetShow;
use super::state::{EditorState, Work};
use glam::{Vec2, Vec3};
use tangent_core::perception::pairs::PairSet;
use tangent_core::perception::sensors::SensorSet;
use tangent_core::rig::{Character, ProfileBone};
use tangent_render::gpu::{
    CharacterDraw, CharacterGpu, ColorMode, GpuContext, GpuError, SceneRenderer, ViewDraw,
    ViewTarget,
};
use tangent_render::raster;
use tangent_render::raster::{Camera, Line};
use tangent_render::sensors_view::part_colour;

/// The wgpu side of the editor: eframe's device, our renderer, one target per view.
pub struct Gpu {
    render_state: egui_wgpu::RenderState,
    ctx: GpuContext,
    renderer: SceneRenderer,
    views: [Option<(ViewTarget, egui::TextureId)>; 2],
    /// The characters uploaded, keyed by the scene they came from.
    characters: Option<(u64, [CharacterGpu; 2])>,
}

impl Gpu {
    /// Our renderer on eframe's device, or why it cannot run there (GPU skinning reads a
    /// storage buffer in the vertex shader, which some GL adapters lack).
    pub fn new(render_state: egui_wgpu::RenderState) -> Result<Gpu, GpuError> {
        let caps = render_state.adapter.get_downlevel_capabilities();
        if !caps.flags.contains(wgpu::DownlevelFlags::VERTEX_STORAGE)
            || render_state
                .device
                .limits()
                .max_storage_buffers_per_shader_stage
                == 0
        {
            return Err(GpuError::NoVertexStorage {
                adapter: render_state.adapter.get_info().name,
            });
        }
        let ctx = GpuContext::new(
            render_state.device.clone(),
            render_state.queue.clone(),
            render_state.adapter.get_info().name,
        );
        let mut renderer = SceneRenderer::new(&ctx);
        // The PNGs' look: a dark gradient behind the bodies.
        renderer.style = tangent_render::gpu::Style::raster();
        Ok(Gpu {
            render_state,
            ctx,
            renderer,
            views: [None, None],
            characters: None,
        })
    }

    pub fn adapter_name(&self) -> &str {
        &self.ctx.adapter_name
    }

    /// The texture of view `k`, at least `w × h` pixels (re-registered with egui on resize).
    fn view(&mut self, k: usize, w: u32, h: u32) -> egui::TextureId {
        let device = &self.render_state.device;
        match &mut self.views[k] {
            Some((target, id)) => {
                if target.resize(&self.ctx, w, h) {
                    self.render_state
                        .renderer
                        .write()
                        .update_egui_texture_from_wgpu_texture(
                            device,
                            target.display_view(),
                            wgpu::FilterMode::Linear,
                            *id,
                        );
                }
                *id
            }
            slot @ None => {
                let target = ViewTarget::new(&self.ctx, w, h);
                let id = self.render_state.renderer.write().register_native_texture(
                    device,
                    target.display_view(),
                    wgpu::FilterMode::Linear,
                );
                *slot = Some((target, id));
                id
            }
        }
    }
}

/// The overlay switches (shown in the View menu and the solver panel).
pub fn overlay_toggles(state: &EditorState, ui: &mut egui::Ui, out: &mut Vec<Command>) {
    let mut o = state.view().overlays.clone();
    ui.horizontal(|ui| {
        ui.label("Mesh");
        ui.selectable_value(&mut o.mesh, MeshStyle::Solid, "Solid");
        ui.selectable_value(&mut o.mesh, MeshStyle::SeeThrough, "See-through");
        ui.selectable_value(&mut o.mesh, MeshStyle::Hidden, "Hidden");
    });
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut o.skeleton, "Skeleton");
        ui.checkbox(&mut o.sensors, "Sensors");
        ui.checkbox(&mut o.rays, "Rays");
        ui.checkbox(&mut o.pairs, "Pairs")
            .on_hover_text("the pairs of the sensor under the pointer, with their distances");
        ui.checkbox(&mut o.heatmap, "Contact heatmap")
            .on_hover_text("contact strength from the DMI field: source left, target right");
        ui.checkbox(&mut o.penetration, "Penetrating vertices")
            .on_hover_text("arm vertices inside the body, in red");
        ui.checkbox(&mut o.grid, "Grid");
    });
    if o.rays {
        ui.horizontal(|ui| {
            ui.label("Rays of");
            ui.selectable_value(&mut o.ray_filter, RayFilter::All, "all bones");
            let name = state
                .view()
                .selected_bone
                .map_or("the selected bone (click a sensor)".to_string(), |b| {
                    b.name().to_string()
                });
            ui.selectable_value(&mut o.ray_filter, RayFilter::SelectedBone, name);
        });
    }
    if o != state.view().overlays {
        out.push(Command::SetOverlays(o));
    }
}

/// The views' own state: what the pointer is over.
#[derive(Clone, Debug)]
pub struct ViewportUi {
    /// The sensor under the pointer (same index on both bodies).
    pub hovered_sensor: Option<usize>,
    /// The view under the pointer, where a single dropped body goes.
    pub drop_side: Side,
}

impl Default for ViewportUi {
    fn default() -> Self {
        ViewportUi {
            hovered_sensor: None,
            drop_side: Side::Target,
        }
    }
}

/// What one view shows.
struct ViewSpec<'a> {
    side: Side,
    character: &'a Character,
    sensors: &'a SensorSet,
    frame: &'a SideFrame,
    offset: Vec3,
}

pub fn ui(
    state: &EditorState,
    vui: &mut ViewportUi,
    mut gpu: Option<&mut Gpu>,
    ui: &mut egui::Ui,
    out: &mut Vec<Command>,
) {
    if state.doc().is_none() {
        ui.centered_and_justified(|ui| {
            if state.is_running(Work::Load) {
                ui.spinner();
            } else {
                ui.label(
                    "Open a source body, a motion and a target (File menu, or drop files here).",
                );
            }
        });
        return;
    }
    let full = ui.available_rect_before_wrap();
    let gap = 4.0;
    let half = (full.width() - gap) / 2.0;
    let rects = [
        egui::Rect::from_min_size(full.min, egui::vec2(half, full.height())),
        egui::Rect::from_min_size(
            full.min + egui::vec2(half + gap, 0.0),
            egui::vec2(half, full.height()),
        ),
    ];
    let header_h = 22.0;
    let mut hovered: Option<usize> = None;
    let mut clicked_bone: Option<ProfileBone> = None;
    for (k, rect) in rects.into_iter().enumerate() {
        let header = egui::Rect::from_min_size(rect.min, egui::vec2(rect.width(), header_h));
        let body = egui::Rect::from_min_max(rect.min + egui::vec2(0.0, header_h), rect.max);
        view_header(state, ui, header, k, out);
        let resp = ui.interact(
            body,
            ui.scope_id().with(("view", k)),
            egui::Sense::click_and_drag(),
        );
        if resp.contains_pointer() {
            vui.drop_side = if k == 0 { Side::Source } else { Side::Target };
        }
        camera_input(ui, &resp, k, body, out);
        let (h, b) = draw_view(state, vui, gpu.as_deref_mut(), ui, body, k, &resp);
        hovered = hovered.or(h);
        clicked_bone = clicked_bone.or(b);
    }
    ui.allocate_rect(full, egui::Sense::hover());
    vui.hovered_sensor = hovered;
    if let Some(b) = clicked_bone {
        out.push(Command::SelectBone(b));
    }
}

fn view_header(
    state: &EditorState,
    ui: &mut egui::Ui,
    rect: egui::Rect,
    k: usize,
    out: &mut Vec<Command>,
) {
    let Some(doc) = state.doc() else { return };
    let spec = &doc.loaded.spec;
    let has_solution = doc.solution.is_some();
    let mut child = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(rect)
            .layout(egui::Layout::left_to_right(egui::Align::Center)),
    );
    child.set_clip_rect(rect);
    if k == 0 {
        let motion = spec
            .motion
            .as_deref()
            .map(short_name)
            .unwrap_or_else(|| "its own animation".into());
        child.strong("Source");
        let full = format!(
            "{} wearing {}",
            spec.source.display(),
            spec.motion
                .as_deref()
                .map_or("its own animation".into(), |m| m.display().to_string())
        );
        child
            .add(
                egui::Label::new(format!("{} wearing {motion}", short_name(&spec.source)))
                    .truncate(),
            )
            .on_hover_text(full);
    } else {
        child.strong("Target");
        // The switch first, so a long name cannot push it out of view.
        let mut show = state.view().target_show;
        child.selectable_value(&mut show, TargetShow::Copy, "Copy (before)");
        child
            .add_enabled_ui(has_solution, |ui| {
                ui.selectable_value(&mut show, TargetShow::Solved, "Solved (after)")
            })
            .inner
            .on_disabled_hover_text("press Run first");
        if show != state.view().target_show {
            out.push(Command::ShowTarget(show));
        }
        child.separator();
        child
            .add(egui::Label::new(short_name(&spec.target)).truncate())
            .on_hover_text(spec.target.display().to_string());
    }
}

/// Drag to orbit, right- or shift-drag to pan, wheel to zoom at the pointer, F to frame.
fn camera_input(
    ui: &egui::Ui,
    resp: &egui::Response,
    k: usize,
    rect: egui::Rect,
    out: &mut Vec<Command>,
) {
    let (shift, scroll, f_key) = ui.input(|i| {
        (
            i.modifiers.shift,
            i.smooth_scroll_delta.y,
            i.key_pressed(egui::Key::F),
        )
    });
    let mut change = |change| out.push(Command::Camera { view: k, change });
    if resp.dragged_by(egui::PointerButton::Primary) && !shift {
        let d = resp.drag_delta();
        change(CameraChange::Orbit { dx: d.x, dy: d.y });
    } else if resp.dragged_by(egui::PointerButton::Secondary)
        || resp.dragged_by(egui::PointerButton::Middle)
        || (resp.dragged_by(egui::PointerButton::Primary) && shift)
    {
        let d = resp.drag_delta();
        change(CameraChange::Pan {
            dx: d.x,
            dy: d.y,
            view_height: rect.height(),
        });
    }
    if resp.hovered() && scroll != 0.0 {
        let at = resp.hover_pos().map(|p| {
            glam::Vec2::new(
                (p.x - rect.center().x) / (rect.width() * 0.5),
                -(p.y - rect.center().y) / (rect.height() * 0.5),
            )
        });
        change(CameraChange::Zoom {
            steps: scroll / 50.0,
            at,
            aspect: rect.width() / rect.height().max(1.0),
        });
    }
    if resp.hovered() && f_key && !ui.ctx().egui_wants_keyboard_input() {
        out.push(Command::FrameBodies);
    }
}

/// Render view `k` into `rect`; returns the hovered sensor and a clicked sensor's bone.
fn draw_view(
    state: &EditorState,
    vui: &ViewportUi,
    gpu: Option<&mut Gpu>,
    ui: &mut egui::Ui,
    rect: egui::Rect,
    k: usize,
    resp: &egui::Response,
) -> (Option<usize>, Option<ProfileBone>) {
    let Some(doc) = state.doc() else {
        return (None, None);
    };
    let overlays = &state.view().overlays;
    let scene = doc.loaded.scene.clone();
    let generation = doc.generation;
    let perception = &doc.loaded.perception;
    let basis = perception.basis.clone();
    let prepared = basis.seen();
    let view = match k {
        0 => ViewSpec {
            side: Side::Source,
            character: &scene.source,
            sensors: prepared.source_sensors,
            frame: &state.frames()[0],
            offset: doc.offsets[0],
        },
        _ => ViewSpec {
            side: Side::Target,
            character: &scene.target,
            sensors: prepared.target_sensors,
            frame: &state.frames()[1],
            offset: doc.offsets[1],
        },
    };
    let ppp = ui.ctx().pixels_per_point();
    let w = (rect.width() * ppp).round().max(1.0) as u32;
    let h = (rect.height() * ppp).round().max(1.0) as u32;
    let camera = state.camera(k).camera();
    // The displayed frame is built on the frame worker: until it matches this scene and perception
    // (just after a load or a change of sensor density) the view shows no body.
    let ready = view.frame.pose.len() == view.character.skeleton.len()
        && view.frame.sensors.len() == view.sensors.len()
        && view
            .frame
            .colors
            .as_ref()
            .is_none_or(|c| c.len() == view.character.vertex_count());

    // Picking: the valid sensor nearest the pointer within 10 points.
    let pointer = resp
        .hover_pos()
        .map(|p| Vec2::new((p.x - rect.min.x) * ppp, (p.y - rect.min.y) * ppp));
    let mut picked = None;
    if let (Some(ptr), true) = (pointer, ready && (overlays.sensors || overlays.pairs)) {
        let mut best = (10.0 * ppp) * (10.0 * ppp);
        for (s, sensor) in view.sensors.sensors.iter().enumerate() {
            if !sensor.valid {
                continue;
            }
            if let Some(q) = camera.project(view.frame.sensors[s] + view.offset, w, h) {
                let d = q.distance_squared(ptr);
                if d < best {
                    best = d;
                    picked = Some(s);
                }
            }
        }
    }
    let highlight = picked
        .or(vui.hovered_sensor)
        .filter(|s| ready && *s < view.sensors.len());
    let clicked_bone = if resp.clicked() {
        picked.map(|s| view.sensors.sensors[s].bone)
    } else {
        None
    };

    let lines = if ready {
        overlay_lines(state, &view, prepared.pairs, highlight)
    } else {
        Vec::new()
    };
    let labels = if overlays.pairs {
        pair_labels(&view, prepared.pairs, highlight, &camera, w, h)
    } else {
        Vec::new()
    };

    let Some(gpu) = gpu else {
        ui.painter()
            .rect_filled(rect, 0.0, egui::Color32::from_gray(40));
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "no wgpu device",
            egui::FontId::proportional(16.0),
            egui::Color32::WHITE,
        );
        return (picked, clicked_bone);
    };
    let scene_key = generation;
    if gpu.characters.as_ref().map(|c| c.0) != Some(scene_key) {
        gpu.characters = None;
    }
    let texture = gpu.view(k, w, h);
    let (ctx, renderer) = (&gpu.ctx, &gpu.renderer);
    let (_, chars) = gpu.characters.get_or_insert_with(|| {
        let src = CharacterGpu::new(ctx, renderer, &scene.source);
        let tgt = CharacterGpu::new(ctx, renderer, &scene.target);
        (scene_key, [src, tgt])
    });
    let ch = &mut chars[k];
    if ready {
        ch.set_pose(&gpu.ctx, view.character, &view.frame.pose);
    }
    let color = match &view.frame.colors {
        Some(c) if ready => {
            ch.set_vertex_colors(&gpu.ctx, c);
            ColorMode::PerVertex
        }
        // The palette is sRGB-encoded; the renderer's uniform colour is linear.
        _ => ColorMode::Uniform(tangent_render::gpu::srgb_to_linear(view.frame.base_color)),
    };
    let draws = match overlays.mesh {
        _ if !ready => vec![],
        MeshStyle::Hidden => vec![],
        style => vec![CharacterDraw {
            character: &chars[k],
            color,
            alpha: if style == MeshStyle::SeeThrough {
                0.35
            } else {
                1.0
            },
            offset: view.offset,
        }],
    };
    let draw = ViewDraw {
        camera: &camera,
        characters: &draws,
        lines: &lines,
        grid: overlays.grid,
        background: [0.16, 0.17, 0.19],
    };
    if let Some((target, _)) = &mut gpu.views[k] {
        gpu.renderer.render(&gpu.ctx, target, &draw);
    }
    let painter = ui.painter_at(rect);
    painter.image(
        texture,
        rect,
        egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        egui::Color32::WHITE,
    );
    for (pos, text) in labels {
        let p = rect.min + egui::vec2(pos.x / ppp, pos.y / ppp);
        painter.text(
            p,
            egui::Align2::CENTER_CENTER,
            text,
            egui::FontId::monospace(11.0),
            egui::Color32::from_rgb(255, 240, 160),
        );
    }
    if let Some(s) = highlight {
        let sensor = &view.sensors.sensors[s];
        badge(
            &painter,
            rect.left_bottom() + egui::vec2(8.0, -8.0),
            egui::Align2::LEFT_BOTTOM,
            format!(
                "sensor {s}: {} l={:.2} φ={:.0}° · contact {:.2}",
                sensor.bone.name(),
                sensor.l,
                sensor.phi.to_degrees(),
                view.frame.sensor_contact.get(s).copied().unwrap_or(0.0)
            ),
            egui::Color32::WHITE,
        );
    }
    if view.frame.penetrating > 0 && overlays.penetration {
        badge(
            &painter,
            rect.right_top() + egui::vec2(-8.0, 8.0),
            egui::Align2::RIGHT_TOP,
            format!("{} arm vertices inside", view.frame.penetrating),
            egui::Color32::from_rgb(255, 120, 120),
        );
    }
    (picked, clicked_bone)
}

/// Text on a dark plate, readable over any skin.
fn badge(
    painter: &egui::Painter,
    pos: egui::Pos2,
    align: egui::Align2,
    text: String,
    color: egui::Color32,
) {
    let galley = painter.layout_no_wrap(text, egui::FontId::proportional(13.0), color);
    let rect = align.anchor_size(pos, galley.size()).expand(4.0);
    painter.rect_filled(rect, 4.0, egui::Color32::from_black_alpha(170));
    painter.galley(rect.min + egui::vec2(4.0, 4.0), galley, color);
}

/// Skeleton, sensors, rays and the highlighted sensor's pairs, offset into the view.
fn overlay_lines(
    state: &EditorState,
    view: &ViewSpec,
    pairs: &PairSet,
    highlight: Option<usize>,
) -> Vec<Line> {
    let overlays = &state.view().overlays;
    let mut lines = Vec::new();
    let off = view.offset;
    let f = view.frame;
    if overlays.skeleton {
        lines.extend(raster::skeleton_lines(
            &view.character.skeleton,
            &f.pose,
            off,
            [255, 230, 90],
        ));
    }
    let map = state.doc().map(|d| match view.side {
        Side::Source => &d.loaded.scene.source_map,
        Side::Target => &d.loaded.scene.target_map,
    });
    if overlays.rays {
        let mut skin = vec![glam::Affine3A::IDENTITY; view.character.skeleton.len()];
        tangent_core::rig::fk::skin_matrices_into(&view.character.skeleton, &f.pose, &mut skin);
        for (s, sensor) in view.sensors.sensors.iter().enumerate() {
            if !sensor.valid {
                continue;
            }
            if overlays.ray_filter == RayFilter::SelectedBone
                && Some(sensor.bone) != state.view().selected_bone
            {
                continue;
            }
            let Some(j) = map.and_then(|m| m.get(sensor.bone)) else {
                continue;
            };
            let origin = skin[j].transform_point3(sensor.ray_origin);
            let c = part_colour(sensor.bone);
            // On top: a ray runs inside the body, from the bone's axis out to the skin.
            lines.push(Line::new(origin + off, f.sensors[s] + off, c).with_width(1.0));
        }
    }
    if overlays.sensors {
        for (s, sensor) in view.sensors.sensors.iter().enumerate() {
            if sensor.valid {
                let p = f.sensors[s] + off;
                lines.push(
                    Line::new(p, p, part_colour(sensor.bone))
                        .with_depth_test(true)
                        .with_width(6.0),
                );
            }
        }
    }
    if let (true, Some(h)) = (overlays.pairs || overlays.sensors, highlight) {
        let p = f.sensors[h] + off;
        let shown = pairs.pairs.iter().filter(|_| overlays.pairs);
        for pair in shown.filter(|p| p.i as usize == h) {
            let q = f.sensors[pair.j as usize] + off;
            let d = p.distance(q);
            // Near pairs warm, far pairs cool.
            let t = (d / 0.6).clamp(0.0, 1.0);
            let c = [255, (120.0 + 120.0 * t) as u8, (60.0 + 195.0 * t) as u8];
            lines.push(Line::new(p, q, c).with_width(if pair.nearest { 2.0 } else { 1.0 }));
        }
        lines.push(Line::new(p, p, [255, 255, 255]).with_width(9.0));
    }
    lines
}

/// Distance labels (cm) at the middle of the highlighted sensor's nearest pairs, in pixels.
fn pair_labels(
    view: &ViewSpec,
    pairs: &PairSet,
    highlight: Option<usize>,
    camera: &Camera,
    w: u32,
    h: u32,
) -> Vec<(Vec2, String)> {
    let Some(hs) = highlight else {
        return Vec::new();
    };
    let p = view.frame.sensors[hs] + view.offset;
    pairs
        .pairs
        .iter()
        .filter(|pair| pair.i as usize == hs && pair.nearest)
        .filter_map(|pair| {
            let q = view.frame.sensors[pair.j as usize] + view.offset;
            let at = camera.project((p + q) * 0.5, w, h)?;
            Some((at, format!("{:.1}", p.distance(q) * 100.0)))
        })
        .take(24)
        .collect()
}
