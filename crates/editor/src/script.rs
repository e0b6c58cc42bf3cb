//! Scripted runs of the editor (hidden flags): press Run when loaded, take a screenshot, quit
//! after a while and print frame-time figures. The docs' screenshots, the Xvfb test and the UI
//! benchmark drive the real binary with them.

use super::app::TangentApp;
use super::command::Command;
use super::state::Work;
use super::timing::print_frame_stats;
use std::path::{Path, PathBuf};

/// Scripted behaviour for screenshots, the Xvfb test and the UI benchmark.
#[derive(Clone, Debug, Default)]
pub struct Script {
    /// Press Run once the scene is loaded.
    pub solve: bool,
    /// Save a screenshot of the window here once loaded (and solved, with `solve`), then quit.
    pub screenshot: Option<PathBuf>,
    /// Quit this many seconds after the scene loaded (and print frame-time figures).
    pub quit_after_s: Option<f32>,
    /// Show sensor rays (for the screenshots).
    pub rays: bool,
    /// A settings preset to start with.
    pub settings: Option<PathBuf>,
    /// Start playing.
    pub play: bool,
    /// Show this frame.
    pub frame: Option<usize>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum ScriptState {
    #[default]
    WaitLoad,
    WaitSolve,
    Settle(u32),
    Shot,
    Done,
    /// Closing after `--quit-after` (its figures printed once).
    Quit,
}

impl TangentApp {
    /// The scripted run of `--screenshot` / `--quit-after`.
    pub(super) fn script(&mut self, ctx: &egui::Context) {
        let script = self.state.options().script.clone();
        if script.screenshot.is_none() && script.quit_after_s.is_none() && !script.solve {
            return;
        }
        ctx.request_repaint();
        match self.script_state {
            ScriptState::WaitLoad => {
                let loading = self.state.is_running(Work::Load);
                if self.state.doc().is_some() && !loading {
                    if script.solve {
                        self.state.handle(Command::Run);
                        self.script_state = ScriptState::WaitSolve;
                    } else {
                        self.script_state = ScriptState::Settle(0);
                    }
                } else if !loading && self.state.doc().is_none() {
                    eprintln!("error: the scene did not load");
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    self.script_state = ScriptState::Done;
                }
            }
            ScriptState::WaitSolve => {
                if !self.state.busy() {
                    self.script_state = ScriptState::Settle(0);
                }
            }
            ScriptState::Settle(n) if n < 8 => self.script_state = ScriptState::Settle(n + 1),
            ScriptState::Settle(_) => {
                // Tests wait for this line before they look at the window.
                println!("ready");
                use std::io::Write;
                let _ = std::io::stdout().flush();
                if let Some(path) = script.screenshot.clone() {
                    let done = self.screenshot_done.clone();
                    let wake = ctx.clone();
                    ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
                        egui::ScreenshotCallback::new(move |image| {
                            save_screenshot(&image, &path);
                            done.store(true, std::sync::atomic::Ordering::SeqCst);
                            wake.request_repaint();
                        }),
                    ));
                    self.script_state = ScriptState::Shot;
                } else {
                    self.script_state = ScriptState::Done;
                }
            }
            ScriptState::Shot => {
                if self
                    .screenshot_done
                    .load(std::sync::atomic::Ordering::SeqCst)
                {
                    self.script_state = ScriptState::Done;
                    if script.quit_after_s.is_none() {
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                }
            }
            ScriptState::Done | ScriptState::Quit => {}
        }
        if let (Some(s), Some(t0), false) = (
            script.quit_after_s,
            self.state.loaded_at(),
            self.script_state == ScriptState::Quit,
        ) {
            if t0.elapsed().as_secs_f32() > s {
                let t = &self.timing;
                print_frame_stats("all, eframe frame time", &t.frame_cpu_ms);
                print_frame_stats("while solving, eframe frame time", &t.frame_cpu_solving_ms);
                print_frame_stats(
                    "while solving, UI thread CPU in App::ui",
                    &t.app_ui_solving_ms,
                );
                print_frame_stats(
                    "while solving, UI thread CPU per whole frame",
                    &t.ui_thread_solving_ms,
                );
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                self.script_state = ScriptState::Quit;
            }
        }
    }
}

fn save_screenshot(image: &egui::ColorImage, path: &Path) {
    let [w, h] = image.size;
    let rgb: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|c| {
            let [r, g, b, _] = c.to_array();
            [r, g, b]
        })
        .collect();
    match image::RgbImage::from_raw(w as u32, h as u32, rgb) {
        Some(img) => match tangent_render::raster::save_png(&img, path) {
            Ok(()) => println!("screenshot: {}", path.display()),
            Err(e) => eprintln!("error: {e}"),
        },
        None => eprintln!("error: bad screenshot size {w}×{h}"),
    }
}
