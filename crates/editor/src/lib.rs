//! The editor: an eframe app over the headless core. It owns UI state and starts work
//! (loading, perception, solving, measuring, exporting) on other threads; it never computes
//! on the UI thread beyond what one displayed frame needs.
//!
//! Layout: a menu bar; the solver panel on the left (settings, Run, progress, loss curve,
//! measures); the timeline at the bottom (transport and the per-frame strip); the source and
//! target views side by side in the middle.

pub mod camera;
pub mod document;
pub mod files;
pub mod frame;
pub mod jobs;
pub mod maps_panel;
pub mod overlays;
pub mod playback;
pub mod script;
pub mod session;
pub mod solver_panel;
pub mod state;
pub mod timeline;
pub mod timing;
pub mod undo;
pub mod viewport;

pub use state::{AppOptions, TangentApp};

use std::path::PathBuf;

/// What the command line asks of the editor.
#[derive(Clone, Debug, Default)]
pub struct Launch {
    /// Files to open (bodies, a motion, or a session); empty: the built-in default scene.
    pub files: Vec<PathBuf>,
    /// Scripted run for screenshots and the UI benchmark (hidden flags).
    pub script: script::Script,
}

/// Why the editor could not run.
#[derive(Debug, thiserror::Error)]
pub enum EditorError {
    #[error(
        "cannot open the editor window: {0}. The editor needs a display and a Vulkan, Metal or DX12 device (on Linux without a GPU: `apt-get install mesa-vulkan-drivers`); `tangent demo` and the other commands run without one"
    )]
    NoWindow(String),
}

/// Open the editor window (blocks until it is closed).
pub fn run(launch: Launch) -> Result<(), EditorError> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Tangent")
            .with_inner_size([1280.0, 720.0])
            .with_min_inner_size([800.0, 480.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let opts = AppOptions {
        config_dir: files::config_dir(),
        script: launch.script.clone(),
        hide_timings: false,
    };
    let files = launch.files.clone();
    eframe::run_native(
        "Tangent",
        options,
        Box::new(move |cc| Ok(Box::new(TangentApp::new(cc, opts, &files)))),
    )
    .map_err(|e| EditorError::NoWindow(e.to_string().trim_end_matches('.').to_string()))
}
