//! Everything the user can do to the editor's state, as data. Panels, shortcuts, dropped files,
//! file dialogs and scripted runs push commands; [`super::state::EditorState::handle`] applies
//! them in one place and records undo. The clock (playback) and background work (loading,
//! solving, measuring) change the state too, through `tick` and `poll`.

use super::document::Side;
use super::error::EditorError;
use super::overlays::Overlays;
use super::session::TargetShow;
use crate::review::Verdict;
use std::path::PathBuf;
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::rig::{ProfileBone, RestChoice};

/// One thing the user did.
#[derive(Debug)]
pub enum Command {
    // ---- files ----
    /// Open files named on the command line, dropped on the window or picked from Recent:
    /// bodies, a motion, a session or a settings preset. A single body replaces the body of
    /// `single_body`.
    Open {
        paths: Vec<PathBuf>,
        single_body: Side,
    },
    /// Replace one body (a file or `builtin:NAME`).
    OpenBody(Side, PathBuf),
    /// Replace the source's motion (a BVH, a glTF's first animation, or `builtin:NAME`).
    OpenMotion(PathBuf),
    /// Measure the motion from another reference pose (reloads the scene).
    SetRest(RestChoice),
    /// Read the motion BVH in this unit (`None`: decided from its skeleton; reloads the scene).
    SetMotionUnits(Option<tangent_core::io::conventions::Units>),
    LoadSession(PathBuf),
    SaveSession(PathBuf),
    LoadPreset(PathBuf),
    SavePreset(PathBuf),
    /// Export the target wearing the shown motion (solved, else the copy) as GLB.
    Export(PathBuf),
    /// Write the bone map of one side (as edited) to a file.
    SaveMap(Side, PathBuf),
    /// Open a batch's `summary.json` (or its folder) for review.
    OpenBatch(PathBuf),
    /// Open row `i` of the batch under review in the views, with the batch's settings.
    OpenBatchJob(usize),
    /// Mark row `i` of the batch (`None` clears the mark); saved to its `review.json`.
    MarkBatchJob(usize, Option<Verdict>),
    /// Close the review queue.
    CloseBatch,

    // ---- solver ----
    /// Optimise from the current solution (or the copy); rebuilds perception first when a
    /// perception setting changed.
    Run,
    Stop,
    /// Drop the solution and the loss curve: the target shows the copy.
    ResetToCopy,
    /// New settings (perception, weights, solver). Undoable.
    SetSettings(Box<RetargetSettings>),

    // ---- bone maps (edited in the window, applied by reloading) ----
    /// Play `bone` with `joint` (an index into that side's skeleton; `None`: unmapped).
    /// Undoable.
    SetMapJoint {
        side: Side,
        bone: ProfileBone,
        joint: Option<usize>,
    },
    /// Detect the map of one side again from the skeleton. Undoable.
    RedetectMap(Side),
    /// Reload the scene with the edited maps.
    ApplyMaps,

    // ---- views ----
    SetOverlays(Overlays),
    /// Move the camera of view `view` (0 source, 1 target; with linked cameras, both).
    /// Undoable.
    Camera {
        view: usize,
        change: CameraChange,
    },
    /// Point both cameras at the bodies as they stand in the shown frame. Undoable.
    FrameBodies,
    /// One camera for both views, or one each. Undoable.
    LinkCameras(bool),
    /// What the target view shows: the copy (before) or the solution (after).
    ShowTarget(TargetShow),
    /// The bone whose rays are shown when the rays are filtered to one bone.
    SelectBone(ProfileBone),

    // ---- playback ----
    Play(bool),
    TogglePlay,
    /// Step by frames (wraps when looping).
    Step(i64),
    /// Show this frame (past the end: the last).
    Seek(usize),
    SetLooping(bool),
    SetSpeed(f32),

    // ---- edit ----
    Undo,
    Redo,
    /// Clear the status line's message.
    DismissMessage,
    /// Show an error that arose outside the state (a file dialog that could not open).
    ShowError(EditorError),
}

/// A camera move, in the view's own terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraChange {
    /// A drag of `dx, dy` points.
    Orbit { dx: f32, dy: f32 },
    /// A drag of `dx, dy` points in a view `view_height` points tall.
    Pan { dx: f32, dy: f32, view_height: f32 },
    /// `steps` wheel notches (positive: closer), toward `at` (the pointer, −1..1 across the
    /// view, left to right and bottom to top) in a view of width over height `aspect`.
    Zoom {
        steps: f32,
        at: Option<glam::Vec2>,
        aspect: f32,
    },
}

impl Command {
    /// `Seek` past the end shows the last frame.
    pub const LAST_FRAME: usize = usize::MAX;
}
