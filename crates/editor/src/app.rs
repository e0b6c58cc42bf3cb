//! The window around the state: each frame it polls the background work, turns input
//! (shortcuts, dropped files, the file dialog's answer) into commands, lays out the panels,
//! which read the state and push commands, and has the state apply them. It owns what only a
//! window has: the GPU views, the file dialog, which windows are open, frame timing.

use super::command::Command;
use super::error::EditorError;
use super::files::{self, Dialogs};
use super::jobs::Wake;
use super::maps_panel::{self, MapsWindow};
use super::review_panel::{self, ReviewWindow};
use super::script::ScriptState;
use super::state::{AppOptions, EditorState};
use super::timing::{push_capped, thread_cpu_s, FrameTiming};
use super::viewport::{Gpu, ViewportUi};
use std::path::PathBuf;
use std::sync::Arc;

pub struct TangentApp {
    pub(crate) state: EditorState,
    pub(crate) gpu: Option<Gpu>,
    dialogs: Dialogs,
    maps_window: MapsWindow,
    review_window: ReviewWindow,
    viewport: ViewportUi,
    /// Commands pushed from outside (tests), applied at the start of the next frame.
    queued: Vec<Command>,
    pub(crate) timing: FrameTiming,
    pub(crate) script_state: ScriptState,
    pub(crate) screenshot_done: Arc<std::sync::atomic::AtomicBool>,
}

impl TangentApp {
    /// The editor on `files` (or the built-in default scene). Loading starts at once, in the
    /// background.
    pub fn new(cc: &eframe::CreationContext<'_>, opts: AppOptions, files: &[PathBuf]) -> Self {
        let (gpu, gpu_error) = match cc.wgpu_render_state.as_ref().map(|rs| Gpu::new(rs.clone())) {
            Some(Ok(g)) => (Some(g), None),
            Some(Err(e)) => (None, Some(EditorError::Gpu(e))),
            None => (None, Some(EditorError::NoWgpu)),
        };
        let ctx = cc.egui_ctx.clone();
        let wake: Wake = Arc::new(move || ctx.request_repaint());
        let mut state = EditorState::new(opts, wake.clone());
        if let Some(e) = gpu_error {
            state.handle(Command::ShowError(e));
        }
        state.open_at_start(files);
        TangentApp {
            state,
            gpu,
            dialogs: Dialogs::new(wake),
            maps_window: MapsWindow::default(),
            review_window: ReviewWindow::default(),
            viewport: ViewportUi::default(),
            queued: Vec::new(),
            timing: FrameTiming::default(),
            script_state: ScriptState::default(),
            screenshot_done: Default::default(),
        }
    }

    /// The editor's state, read-only: every change goes through [`TangentApp::push`].
    pub fn state(&self) -> &EditorState {
        &self.state
    }

    /// Apply `command` at the start of the next frame, as if a panel had pushed it.
    pub fn push(&mut self, command: Command) {
        self.queued.push(command);
    }

    /// Whether the 3D views have a wgpu device.
    pub fn has_gpu(&self) -> bool {
        self.gpu.is_some()
    }

    pub fn timing(&self) -> &FrameTiming {
        &self.timing
    }

    /// Keyboard shortcuts and dropped files, as commands.
    fn input(&self, ctx: &egui::Context, out: &mut Vec<Command>) {
        let typing = ctx.egui_wants_keyboard_input();
        ctx.input_mut(|i| {
            use egui::{Key, KeyboardShortcut, Modifiers};
            // A text field being edited keeps its own keys and its own undo.
            if !typing {
                let redo = i.consume_shortcut(&KeyboardShortcut::new(
                    Modifiers::COMMAND | Modifiers::SHIFT,
                    Key::Z,
                )) || i
                    .consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Y));
                let undo = i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z));
                let keys = [
                    (Key::Space, Command::TogglePlay),
                    (Key::ArrowLeft, Command::Step(-1)),
                    (Key::ArrowRight, Command::Step(1)),
                    (Key::Home, Command::Seek(0)),
                    (Key::End, Command::Seek(Command::LAST_FRAME)),
                ];
                for (key, command) in keys {
                    if i.key_pressed(key) {
                        out.push(command);
                    }
                }
                if undo {
                    out.push(Command::Undo);
                }
                if redo {
                    out.push(Command::Redo);
                }
            }
            let dropped: Vec<PathBuf> = i
                .raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect();
            if !dropped.is_empty() {
                out.push(Command::Open {
                    paths: dropped,
                    single_body: self.viewport.drop_side,
                });
            }
        });
    }

    /// The latest error, until it is dismissed, in a dialog over the window as well as in the
    /// status bar: a file that could not be opened says so where the artist is looking, and
    /// the open document stays as it was behind it.
    fn error_dialog(state: &EditorState, ctx: &egui::Context, out: &mut Vec<Command>) {
        let Some(m) = state.status().filter(|m| m.is_error()) else {
            return;
        };
        let response = egui::Modal::new(egui::Id::unique("error dialog")).show(ctx, |ui| {
            ui.set_max_width(520.0);
            ui.heading("Error");
            ui.add(egui::Label::new(m.text()).wrap());
            ui.add_space(6.0);
            ui.button("Dismiss").clicked()
        });
        if response.inner || response.should_close() {
            out.push(Command::DismissMessage);
        }
    }

    fn status_bar(&self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let hide_timings = self.state.options().hide_timings;
        ui.horizontal(|ui| {
            let work: Vec<String> = self
                .state
                .work()
                .into_iter()
                .map(|(work, label, secs)| match work {
                    super::state::Work::Load if !hide_timings => format!("{label} ({secs:.0} s)"),
                    super::state::Work::Measure => "measuring".into(),
                    _ => label.to_string(),
                })
                .collect();
            if !work.is_empty() {
                ui.spinner();
                ui.label(work.join(" · "));
                ui.separator();
            }
            if let Some(m) = self.state.status() {
                let text = egui::RichText::new(m.text());
                if m.is_error() {
                    let label = egui::Label::new(text.color(ui.visuals().error_fg_color))
                        .sense(egui::Sense::click());
                    if ui.add(label).on_hover_text("click to dismiss").clicked() {
                        out.push(Command::DismissMessage);
                    }
                } else {
                    ui.label(text);
                }
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if let (Some(ms), false) = (self.timing.frame_cpu_ms.last(), hide_timings) {
                    ui.weak(format!("UI {ms:.1} ms"));
                }
                if let (Some(gpu), false) = (&self.gpu, hide_timings) {
                    ui.weak(gpu.adapter_name());
                }
            });
        });
    }
}

impl eframe::App for TangentApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let started = thread_cpu_s();
        let solving = self.state.solver().is_some();
        // The UI thread's CPU from one frame's start to the next: App::ui, egui's tessellation,
        // painting and presenting (waiting for vsync costs no CPU).
        if let (Some(prev), true) = (self.timing.last_frame_start_cpu, solving) {
            push_capped(
                &mut self.timing.ui_thread_solving_ms,
                ((started - prev) * 1000.0) as f32,
            );
        }
        self.timing.last_frame_start_cpu = Some(started);
        let ctx = ui.ctx().clone();
        if let Some(cpu) = frame.info().cpu_usage {
            push_capped(&mut self.timing.frame_cpu_ms, cpu * 1000.0);
            if solving {
                push_capped(&mut self.timing.frame_cpu_solving_ms, cpu * 1000.0);
            }
        }

        self.state.poll();
        let mut out = std::mem::take(&mut self.queued);
        out.extend(self.dialogs.poll());
        self.input(&ctx, &mut out);
        // What arrived before the panels draw is applied first, so they draw its result.
        for command in out.drain(..) {
            self.state.handle(command);
        }
        if self.state.tick(ctx.input(|i| i.stable_dt)) {
            ctx.request_repaint();
        }

        let state = &self.state;
        egui::Panel::top("menu").show(ui, |ui| {
            files::menu_bar(
                state,
                ui,
                &mut self.maps_window,
                &mut self.dialogs,
                &mut out,
            )
        });
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui, &mut out));
        egui::Panel::bottom("timeline")
            .resizable(true)
            .default_size(230.0)
            .min_size(210.0)
            .show(ui, |ui| super::timeline::ui(state, ui, &mut out));
        egui::Panel::left("solver")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| super::solver_panel::ui(state, ui, &mut out))
            });
        if self.maps_window.open {
            maps_panel::window(
                state,
                &mut self.maps_window,
                &ctx,
                &mut self.dialogs,
                &mut out,
            );
        }
        review_panel::window(state, &mut self.review_window, &ctx, &mut out);
        egui::CentralPanel::default().show(ui, |ui| {
            super::viewport::ui(state, &mut self.viewport, self.gpu.as_mut(), ui, &mut out)
        });
        Self::error_dialog(state, &ctx, &mut out);

        for command in out {
            self.state.handle(command);
        }
        let interacting = ctx
            .input(|i| i.pointer.any_down() || i.smooth_scroll_delta != egui::Vec2::ZERO)
            || ctx.dragged_id().is_some();
        self.state.end_frame(interacting);
        if self.state.solver().is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        } else if self.state.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        self.script(&ctx);
        let ms = ((thread_cpu_s() - started) * 1000.0) as f32;
        if self.state.solver().is_some() {
            push_capped(&mut self.timing.app_ui_solving_ms, ms);
        }
    }
}
