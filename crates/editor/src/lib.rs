//! The editor: an eframe app over the headless core and the renderer.
//!
//! It owns the editor's state ([`state::EditorState`]: the scene, settings, views, playback,
//! undo, background work) and the window around it ([`app::TangentApp`]). Panels read the state
//! and push [`command::Command`]s; `EditorState::handle` applies them in one place, so the
//! state logic is tested without a window or a GPU. Loading, perception, solving, measuring,
//! exporting and building the displayed frames run on other threads; the UI thread never waits
//! for them.
//!
//! Layout: a menu bar; the solver panel on the left (settings, Run, progress, loss curve,
//! measures); the timeline at the bottom (transport and the per-frame strip); the source and
//! target views side by side in the middle.
//!
//! It depends on the core and the renderer, never the other way round, and knows nothing of
//! the command line (the `tangent` binary passes it a [`Launch`]).

pub mod app;
pub mod camera;
pub mod command;
pub mod document;
pub mod error;
pub mod files;
pub mod frame;
pub mod history;
pub mod jobs;
pub mod maps_panel;
pub mod overlays;
pub mod playback;
pub mod review;
pub mod review_panel;
pub mod script;
pub mod session;
pub mod solver_panel;
pub mod state;
pub mod timeline;
pub mod timing;
pub mod viewport;
pub mod worker;

pub use app::TangentApp;
pub use command::Command;
pub use error::EditorError;
pub use state::{AppOptions, EditorState};

use std::path::PathBuf;

/// What the command line asks of the editor.
#[derive(Clone, Debug, Default)]
pub struct Launch {
    /// Files to open (bodies, a motion, or a session); empty: the built-in default scene.
    pub files: Vec<PathBuf>,
    /// Scripted run for screenshots and the UI benchmark (hidden flags).
    pub script: script::Script,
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
