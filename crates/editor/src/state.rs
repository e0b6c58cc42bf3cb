//! The editor's state, with no window and no GPU: the files of the scene and the scene loaded
//! from them, the settings, the bone maps being edited, the views, playback, the background
//! work and the messages.
//!
//! Everything the user does arrives as a [`Command`] through [`EditorState::handle`], which
//! records undo. Besides that, the clock moves it ([`EditorState::tick`]: playback, the cameras
//! following the body), finished background work lands through [`EditorState::poll`], and
//! [`EditorState::end_frame`] closes the frame (the undo step when the user lets go, a
//! perception rebuild, the frames to show). The window (`app`) and the GPU-free tests drive it
//! the same way; panels get it read-only.

use super::camera::OrbitCamera;
use super::command::{CameraChange, Command};
use super::document::{self, needs_rebuild, Basis, Loaded, LossPoint, Perception, Side, Solution};
use super::error::EditorError;
use super::files::{self, Recent};
use super::frame::{FrameInputs, FrameKey, Layers, SideFrame};
use super::history::{History, Undoable};
use super::jobs::{Jobs, Outcome, Wake};
use super::overlays::Overlays;
use super::playback::Playback;
use super::review::Review;
use super::script::Script;
use super::session::{Session, TargetShow};
use super::worker::{Built, LatestWorker};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use tangent_core::io::builtin::{DEFAULT_MOTION, DEFAULT_SOURCE, DEFAULT_TARGET};
use tangent_core::io::FileError;
use tangent_core::retarget::do_no_harm::HarmReport;
use tangent_core::retarget::lbfgs::Stop;
use tangent_core::retarget::problem::{apply_solution, ProblemError, RetargetSettings};
use tangent_core::retarget::report::Measures;
use tangent_core::retarget::scene::{MapOverride, MapOverrides, SceneSpec};
use tangent_core::retarget::solver::{Progress, SolverJob};
use tangent_core::retarget::windows::{WindowEvent, WindowProgress, WindowsJob};
use tangent_core::rig::bone_map::BoneMap;
use tangent_core::rig::{Clip, ProfileBone, RestChoice};

#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// Where recent files are kept (`None`: not kept, as in tests).
    pub config_dir: Option<PathBuf>,
    pub script: Script,
    /// Leave out wall-clock times (for snapshot tests, whose pictures must not change).
    pub hide_timings: bool,
}

/// What a line in the status bar says.
#[derive(Debug)]
pub enum Notice {
    Info(String),
    Error(EditorError),
}

/// A line in the status bar.
#[derive(Debug)]
pub struct Message {
    pub notice: Notice,
    pub at: Instant,
}

impl Message {
    pub fn text(&self) -> String {
        match &self.notice {
            Notice::Info(t) => t.clone(),
            Notice::Error(e) => e.to_string(),
        }
    }

    pub fn is_error(&self) -> bool {
        matches!(self.notice, Notice::Error(_))
    }
}

/// The solve a run drives.
enum RunJob {
    /// The whole clip as one problem (the run has its own weights).
    Whole {
        job: SolverJob,
        prepared: Arc<tangent_core::retarget::problem::Prepared>,
    },
    /// A long take, window by window; each window's solve shows as it lands.
    Windows(WindowsJob),
}

impl RunJob {
    fn cancel(&self) {
        match self {
            RunJob::Whole { job, .. } => job.cancel(),
            RunJob::Windows(job) => job.cancel(),
        }
    }

    fn is_finished(&self) -> bool {
        match self {
            RunJob::Whole { job, .. } => job.is_finished(),
            RunJob::Windows(job) => job.is_finished(),
        }
    }
}

/// How far a long take's windowed solve has come.
#[derive(Clone, Copy, Debug, Default)]
pub struct WindowsDone {
    pub landed: usize,
    pub windows: usize,
    /// Frames of the clip.
    pub frames: usize,
    /// Seconds since the run started.
    pub elapsed_s: f64,
}

/// A solve in progress.
pub struct Running {
    job: RunJob,
    /// Frames of the clip it solves.
    frames: usize,
    /// A long take's windows, once the solve has started (`None` for a whole-clip solve).
    pub windows: Option<WindowsDone>,
    /// Iterations done before this run (runs continue the loss curve).
    pub iteration_offset: usize,
    /// Iterations this run may take.
    pub iterations: usize,
    /// Last iteration seen: (iteration over all runs, loss, seconds into this run).
    pub last: Option<(usize, f64, f64)>,
    /// The settings the run was started with (the check after it uses them).
    settings: RetargetSettings,
}

impl Running {
    /// Whether this run starts from a coarse solve ([`tangent_core::retarget::coarse`]), which
    /// reports no iterations while it runs.
    pub fn coarse_first(&self) -> bool {
        let step = self.settings.solve.coarse_step;
        matches!(self.job, RunJob::Whole { .. })
            && self.iteration_offset == 0
            && step >= 2
            && self.frames / step >= tangent_core::retarget::coarse::MIN_COARSE_FRAMES
    }

    /// Whether this run solves a long take in windows.
    pub fn in_windows(&self) -> bool {
        matches!(self.job, RunJob::Windows(_))
    }
}

/// The open scene and its solution.
pub struct Doc {
    pub loaded: Loaded,
    pub solution: Option<Solution>,
    pub history: Vec<LossPoint>,
    /// Bumped whenever the target's shown clip changes (frame caches key on it).
    pub clip_version: u64,
    /// Which load this is (work started for an earlier scene is dropped when it ends).
    pub generation: u64,
    /// Per view (source, target): the shift that stands the body on the grid with its first
    /// frame's root over the origin (metres).
    pub offsets: [glam::Vec3; 2],
}

impl Doc {
    pub fn perception(&self) -> &Perception {
        &self.loaded.perception
    }

    /// The contacts given up as out of the target's reach: the whole clip's problem's, or a
    /// long take's once its windows were solved.
    pub fn given_up(&self) -> Option<&tangent_core::retarget::reach::GivenUp> {
        self.solution
            .as_ref()
            .and_then(|s| s.given_up.as_ref())
            .or_else(|| self.perception().basis.given_up())
    }

    /// The skeleton and loaded map of one side.
    pub fn side(&self, side: Side) -> (&tangent_core::rig::Skeleton, &BoneMap) {
        let s = &self.loaded.scene;
        match side {
            Side::Source => (&s.source.skeleton, &s.source_map),
            Side::Target => (&s.target.skeleton, &s.target_map),
        }
    }
}

/// What undo restores: the settings, the bone maps being edited and the cameras.
#[derive(Clone, Debug, PartialEq)]
pub struct Edits {
    pub settings: RetargetSettings,
    /// The maps of source and target as edited in the bone map window (`None`: no scene).
    pub map_drafts: [Option<BoneMap>; 2],
    pub cameras: [OrbitCamera; 2],
    pub link_cameras: bool,
}

impl Undoable for Edits {
    fn restore(&mut self, from: &Self, to: &Self) {
        if from.settings != to.settings {
            self.settings = to.settings.clone();
        }
        for k in 0..2 {
            if from.map_drafts[k] != to.map_drafts[k] {
                self.map_drafts[k] = to.map_drafts[k].clone();
            }
            if from.cameras[k] != to.cameras[k] {
                self.cameras[k] = to.cameras[k];
            }
        }
        if from.link_cameras != to.link_cameras {
            self.link_cameras = to.link_cameras;
        }
    }

    /// Bone maps name joints of one scene's skeletons.
    fn forget_scene(&mut self, other: &Self) {
        self.map_drafts = other.map_drafts.clone();
    }
}

/// How the views look, besides the cameras.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewState {
    pub overlays: Overlays,
    pub target_show: TargetShow,
    /// The bone whose rays are shown when the rays are filtered to one bone.
    pub selected_bone: Option<ProfileBone>,
}

/// Background work, one of each at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Work {
    Load,
    Perceive,
    Measure,
    Export,
    /// Reading a batch's summary for review.
    OpenBatch,
    /// Reading a batch job's thumbnail.
    Thumbnail,
}

/// What background work delivers.
enum Finished {
    /// A scene, with what the load was asked to apply to it.
    Loaded(Result<Box<Loaded>, EditorError>, Adopt),
    /// Perception for the scene of load `generation`.
    Perceived {
        generation: u64,
        result: Result<Box<Perception>, ProblemError>,
    },
    /// Measures of the solution shown at `version`.
    Measured {
        version: u64,
        measures: Box<Measures>,
        /// After a run: the solution as the do-no-harm check left it (measured above).
        checked: Option<Box<Checked>>,
    },
    Exported(Result<PathBuf, FileError>),
    /// A batch's summary, read for review.
    BatchOpened(Result<Box<Review>, EditorError>),
    /// Row `row`'s thumbnail, read from the batch in `folder`.
    Thumbnail {
        folder: PathBuf,
        row: usize,
        image: Result<Arc<image::RgbaImage>, EditorError>,
    },
}

/// A solution after the do-no-harm check (`tangent_core::retarget::do_no_harm`).
pub struct Checked {
    x: Vec<f64>,
    clip: Arc<Clip>,
    harm: HarmReport,
}

/// What a load applies once its scene arrives.
#[derive(Default)]
struct Adopt {
    /// A session being opened: its settings, views and frame.
    session: Option<Box<Session>>,
}

type FrameWorker = LatestWorker<FrameKey, FrameInputs, (SideFrame, SideFrame)>;

pub struct EditorState {
    opts: AppOptions,
    /// The files the next load uses.
    spec: SceneSpec,
    maps: MapOverrides,
    doc: Option<Doc>,
    edits: Edits,
    history: History<Edits>,
    view: ViewState,
    playback: Playback,
    messages: Vec<Message>,
    /// Messages before this index are dismissed from the status line.
    dismissed: usize,
    recent: Recent,
    jobs: Jobs<Work, Finished>,
    solver: Option<Running>,
    /// The batch under review, if one is open.
    review: Option<Review>,
    /// Run as soon as the perception being built arrives.
    run_after_perceive: bool,
    /// Settings whose perception failed to build (not retried until they change).
    failed_perception: Option<RetargetSettings>,
    /// The settings of the perception being built.
    perceiving: Option<RetargetSettings>,
    perception_counter: usize,
    /// Whether the frame worker was found dead (reported once).
    worker_lost: bool,
    /// The frame to show when the first scene arrives (`--frame`).
    start_frame: Option<usize>,
    frames: [SideFrame; 2],
    frame_key: Option<FrameKey>,
    frame_pending: Option<FrameKey>,
    worker: FrameWorker,
    loaded_at: Option<Instant>,
}

impl EditorState {
    /// The state on the built-in default scene, starting to load it; `wake` is called when
    /// background work finishes (the window repaints).
    pub fn new(opts: AppOptions, wake: Wake) -> Self {
        let recent = Recent::load(opts.config_dir.as_deref());
        let mut state = EditorState {
            spec: SceneSpec {
                source: DEFAULT_SOURCE.into(),
                motion: Some(DEFAULT_MOTION.into()),
                target: DEFAULT_TARGET.into(),
                ..Default::default()
            },
            maps: MapOverrides::default(),
            doc: None,
            review: None,
            edits: Edits {
                settings: RetargetSettings::default(),
                map_drafts: [None, None],
                cameras: [OrbitCamera::default(); 2],
                link_cameras: true,
            },
            history: History::default(),
            view: ViewState {
                overlays: Overlays {
                    rays: opts.script.rays,
                    ..Default::default()
                },
                target_show: TargetShow::Copy,
                selected_bone: None,
            },
            playback: Playback::default(),
            messages: Vec::new(),
            dismissed: 0,
            recent,
            jobs: Jobs::new(wake.clone()),
            solver: None,
            run_after_perceive: false,
            failed_perception: None,
            perceiving: None,
            perception_counter: 0,
            worker_lost: false,
            start_frame: opts.script.frame,
            frames: Default::default(),
            frame_key: None,
            frame_pending: None,
            worker: LatestWorker::new("tangent-frames", wake, |inputs: FrameInputs| inputs.build()),
            loaded_at: None,
            opts,
        };
        state.playback.playing = state.opts.script.play;
        if let Some(p) = state.opts.script.settings.clone() {
            match RetargetSettings::load(&p) {
                Ok(s) => state.edits.settings = s,
                Err(e) => state.error(e),
            }
        }
        state
    }

    /// Open `files` (or, with none, the scene as it stands: the built-in default).
    pub fn open_at_start(&mut self, files: &[PathBuf]) {
        if !files.is_empty() {
            self.open_files(files, Side::Target);
        }
        if !self.jobs.is_running(Work::Load) {
            self.start_load(Adopt::default());
        }
    }

    // ---- reading ----

    pub fn options(&self) -> &AppOptions {
        &self.opts
    }

    pub fn doc(&self) -> Option<&Doc> {
        self.doc.as_ref()
    }

    /// The files the next load uses (what the menus edit).
    pub fn spec(&self) -> &SceneSpec {
        &self.spec
    }

    pub fn settings(&self) -> &RetargetSettings {
        &self.edits.settings
    }

    /// The map of `side` as edited (the loaded one until edited).
    pub fn map_draft(&self, side: Side) -> Option<&BoneMap> {
        self.edits.map_drafts[side as usize].as_ref()
    }

    /// Whether a draft differs from the map the scene was loaded with.
    pub fn maps_edited(&self) -> bool {
        let Some(doc) = &self.doc else { return false };
        [Side::Source, Side::Target]
            .into_iter()
            .any(|s| self.map_draft(s).is_some_and(|d| d != doc.side(s).1))
    }

    pub fn cameras(&self) -> &[OrbitCamera; 2] {
        &self.edits.cameras
    }

    /// The camera view `k` draws with.
    pub fn camera(&self, k: usize) -> &OrbitCamera {
        &self.edits.cameras[if self.edits.link_cameras { 0 } else { k.min(1) }]
    }

    pub fn link_cameras(&self) -> bool {
        self.edits.link_cameras
    }

    pub fn view(&self) -> &ViewState {
        &self.view
    }

    pub fn playback(&self) -> &Playback {
        &self.playback
    }

    pub fn messages(&self) -> &[Message] {
        &self.messages
    }

    /// The message the status line shows.
    pub fn status(&self) -> Option<&Message> {
        self.messages
            .last()
            .filter(|_| self.messages.len() > self.dismissed)
    }

    pub fn recent(&self) -> &Recent {
        &self.recent
    }

    pub fn solver(&self) -> Option<&Running> {
        self.solver.as_ref()
    }

    /// The batch under review.
    pub fn review(&self) -> Option<&Review> {
        self.review.as_ref()
    }

    /// Whether Run is waiting for perception to be rebuilt.
    pub fn run_pending(&self) -> bool {
        self.run_after_perceive
    }

    pub fn can_undo(&self) -> bool {
        self.history.can_undo()
    }

    pub fn can_redo(&self) -> bool {
        self.history.can_redo()
    }

    /// How many steps undo can take back.
    pub fn undo_depth(&self) -> usize {
        self.history.depth()
    }

    /// The frames the views draw (source, target): the last finished ones.
    pub fn frames(&self) -> &[SideFrame; 2] {
        &self.frames
    }

    /// When the open scene finished loading.
    pub fn loaded_at(&self) -> Option<Instant> {
        self.loaded_at
    }

    pub fn is_running(&self, work: Work) -> bool {
        self.jobs.is_running(work)
    }

    /// What runs in the background, for the status line, with seconds since it started.
    pub fn work(&self) -> Vec<(Work, &str, f32)> {
        self.jobs
            .iter()
            .map(|r| (r.kind, r.label.as_str(), r.started.elapsed().as_secs_f32()))
            .collect()
    }

    /// Whether any background work is running (tests wait on this).
    pub fn busy(&self) -> bool {
        !self.jobs.is_empty()
            || self.solver.is_some()
            || self.frame_pending.is_some()
            || self.run_after_perceive
    }

    /// Measures of the solved clip, when measured.
    pub fn solved_measures(&self) -> Option<&Measures> {
        self.doc.as_ref()?.solution.as_ref()?.measures.as_ref()
    }

    pub fn copy_measures(&self) -> Option<&Measures> {
        Some(&self.doc.as_ref()?.perception().report.copy)
    }

    /// The session the current state would save.
    pub fn session(&self) -> Session {
        let (source_map, target_map) = match &self.doc {
            // An edited map is the one the open scene was loaded with; saved by joint name.
            Some(doc) => {
                let (l, s) = (&doc.loaded, &doc.loaded.scene);
                (
                    l.maps
                        .source
                        .as_ref()
                        .map(|_| s.source_map.to_file(&s.source.skeleton)),
                    l.maps
                        .target
                        .as_ref()
                        .map(|_| s.target_map.to_file(&s.target.skeleton)),
                )
            }
            None => (None, None),
        };
        Session {
            // The open scene (a load in flight may name other files).
            scene: self
                .doc
                .as_ref()
                .map_or_else(|| self.spec.clone(), |d| d.loaded.spec.clone()),
            source_map,
            target_map,
            settings: self.edits.settings.clone(),
            overlays: self.view.overlays.clone(),
            cameras: self.edits.cameras,
            link_cameras: self.edits.link_cameras,
            frame: self.playback.frame,
            speed: self.playback.speed,
            looping: self.playback.looping,
            selected_bone: self.view.selected_bone,
        }
    }

    // ---- changing ----

    /// Apply one command.
    pub fn handle(&mut self, command: Command) {
        match command {
            Command::Open { paths, single_body } => self.open_files(&paths, single_body),
            Command::OpenBody(side, path) => self.open_scene_files(&[path], side),
            Command::OpenMotion(path) => {
                self.spec.motion = Some(path.clone());
                self.spec.animation = None;
                self.spec.motion_units = None;
                self.add_recent(&path);
                self.start_load(Adopt::default());
            }
            Command::SetRest(choice) => {
                if self.spec.rest != choice {
                    self.spec.rest = choice;
                    self.start_load(Adopt::default());
                }
            }
            Command::SetMotionUnits(units) => {
                if self.spec.motion_units != units {
                    self.spec.motion_units = units;
                    self.start_load(Adopt::default());
                }
            }
            Command::LoadSession(path) => self.load_session(&path),
            Command::SaveSession(path) => self.save_session(&path),
            Command::LoadPreset(path) => match RetargetSettings::load(&path) {
                Ok(s) => {
                    self.edit(|e| e.settings = s);
                    self.info(format!("loaded settings {}", path.display()));
                }
                Err(e) => self.error(e),
            },
            Command::SavePreset(path) => match self
                .refuse_open_files("the preset", &path)
                .and_then(|()| self.edits.settings.save(&path))
            {
                Ok(()) => self.info(format!("saved settings {}", path.display())),
                Err(e) => self.error(e),
            },
            Command::Export(path) => self.export_to(path),
            Command::SaveMap(side, path) => self.save_map(side, &path),
            Command::Run => self.run_solver(),
            Command::Stop => self.stop_solver(),
            Command::ResetToCopy => self.reset_to_copy(),
            Command::SetSettings(s) => self.edit(|e| e.settings = *s),
            Command::SetMapJoint { side, bone, joint } => {
                let Some(doc) = &self.doc else { return };
                // A joint index is bounded by the skeleton it names.
                if joint.is_some_and(|j| j >= doc.side(side).0.len()) {
                    return;
                }
                self.edit(|e| {
                    if let Some(m) = &mut e.map_drafts[side as usize] {
                        m.set(bone, joint);
                    }
                });
            }
            Command::RedetectMap(side) => {
                let Some(doc) = &self.doc else { return };
                let detected = BoneMap::detect(doc.side(side).0);
                self.edit(|e| e.map_drafts[side as usize] = Some(detected));
            }
            Command::ApplyMaps => self.apply_maps(),
            Command::OpenBatch(path) => {
                self.jobs.start(
                    Work::OpenBatch,
                    format!("reading {}", path.display()),
                    move || Finished::BatchOpened(Review::open(&path).map(Box::new)),
                );
            }
            Command::OpenBatchJob(i) => self.open_batch_job(i),
            Command::MarkBatchJob(i, verdict) => {
                let Some(review) = &mut self.review else {
                    return;
                };
                review.mark(i, verdict);
                // A few kilobytes, written in place of the last (temporary file, then rename).
                if let Err(e) = review.save() {
                    self.error(e);
                }
            }
            Command::CloseBatch => self.review = None,
            Command::SetOverlays(o) => self.view.overlays = o,
            Command::Camera { view, change } => self.edit(|e| {
                let k = if e.link_cameras { 0 } else { view.min(1) };
                let cam = &mut e.cameras[k];
                match change {
                    CameraChange::Orbit { dx, dy } => cam.orbit(dx, dy),
                    CameraChange::Pan {
                        dx,
                        dy,
                        view_height,
                    } => cam.pan(dx, dy, view_height),
                    CameraChange::Zoom {
                        steps,
                        at: Some(at),
                        aspect,
                    } => cam.zoom_at(steps, at, aspect),
                    CameraChange::Zoom { steps, .. } => cam.zoom(steps),
                }
                if e.link_cameras {
                    e.cameras[1] = e.cameras[0];
                }
            }),
            Command::FrameBodies => {
                if let Some(boxes) = self.body_boxes() {
                    self.edit(|e| {
                        for (cam, (lo, hi)) in e.cameras.iter_mut().zip(boxes) {
                            cam.frame(lo, hi);
                        }
                        if e.link_cameras {
                            e.cameras[1] = e.cameras[0];
                        }
                    });
                }
            }
            Command::LinkCameras(on) => self.edit(|e| {
                e.link_cameras = on;
                if on {
                    e.cameras[1] = e.cameras[0];
                }
            }),
            Command::ShowTarget(show) => {
                let solved = self.doc.as_ref().is_some_and(|d| d.solution.is_some());
                if show == TargetShow::Copy || solved {
                    self.view.target_show = show;
                }
            }
            Command::SelectBone(bone) => self.view.selected_bone = Some(bone),
            Command::Play(on) => self.playback.playing = on,
            Command::TogglePlay => self.playback.playing = !self.playback.playing,
            Command::Step(delta) => self.playback.step(delta),
            Command::Seek(frame) => {
                self.playback.frame = frame.min(self.playback.frames.saturating_sub(1));
            }
            Command::SetLooping(on) => self.playback.looping = on,
            Command::SetSpeed(speed) => {
                if speed.is_finite() && speed > 0.0 {
                    self.playback.set_speed(speed);
                }
            }
            Command::Undo => {
                self.history.undo(&mut self.edits);
            }
            Command::Redo => {
                self.history.redo(&mut self.edits);
            }
            Command::DismissMessage => self.dismissed = self.messages.len(),
            Command::ShowError(e) => self.error(e),
        }
    }

    /// Advance playback by `dt` seconds of wall time and let the cameras follow the bodies;
    /// true while playing (the window keeps repainting).
    pub fn tick(&mut self, dt: f32) -> bool {
        let playing = self.playback.advance(dt);
        if self.view.overlays.follow {
            self.follow_bodies();
        }
        playing
    }

    /// Apply whatever the background work delivered.
    pub fn poll(&mut self) {
        for outcome in self.jobs.poll() {
            match outcome {
                Outcome::Done(_, finished) => self.finished(finished),
                Outcome::Lost(work, label) => self.lost(work, label),
            }
        }
        self.poll_solver();
        self.poll_frames();
    }

    /// The end of a frame of input. Unless the user is still interacting (a button held, the
    /// wheel turning), the changes since the gesture began become one undo step, and a
    /// perception setting that changed starts a rebuild. Then the frames to show are asked
    /// for.
    pub fn end_frame(&mut self, interacting: bool) {
        if !interacting {
            self.history.end(&self.edits);
            self.rebuild_perception_if_needed();
        }
        self.update_frames();
    }

    /// A change the user makes: undo records it.
    fn edit(&mut self, change: impl FnOnce(&mut Edits)) {
        self.history.begin(&self.edits);
        change(&mut self.edits);
    }

    /// A change the editor makes on its own (framing a new scene, following the body, a new
    /// scene's maps): never an undo step, and kept out of the gesture the user has open.
    fn set_by_editor(&mut self, change: impl Fn(&mut Edits)) {
        change(&mut self.edits);
        self.history.rebase_open(change);
    }

    fn info(&mut self, text: impl Into<String>) {
        self.messages.push(Message {
            notice: Notice::Info(text.into()),
            at: Instant::now(),
        });
    }

    fn error(&mut self, e: impl Into<EditorError>) {
        self.messages.push(Message {
            notice: Notice::Error(e.into()),
            at: Instant::now(),
        });
    }

    fn add_recent(&mut self, path: &Path) {
        self.recent.add(path, self.opts.config_dir.as_deref());
    }

    /// Files named on the command line or dropped on the window.
    fn open_files(&mut self, paths: &[PathBuf], single_body: Side) {
        if paths.is_empty() {
            return;
        }
        if let Some(summary) = paths.iter().find(|p| files::is_batch_summary(p)) {
            return self.open_batch(summary.clone());
        }
        if let Some(ron) = paths.iter().find(|p| files::is_session(p)) {
            // A `.ron` is a session, or else a settings preset.
            match Session::load(ron) {
                Ok(_) => self.load_session(ron),
                Err(not_session) => match RetargetSettings::load(ron) {
                    Ok(s) => {
                        self.edit(|e| e.settings = s);
                        self.info(format!("loaded settings {}", ron.display()));
                    }
                    Err(_) => self.error(not_session),
                },
            }
            return;
        }
        self.open_scene_files(paths, single_body);
    }

    /// Bodies and motions: they replace the scene's and the scene reloads.
    fn open_scene_files(&mut self, paths: &[PathBuf], single_body: Side) {
        match files::assign(&self.spec, paths, single_body) {
            Ok(spec) => {
                self.spec = spec;
                self.maps = MapOverrides::default();
                for p in paths {
                    self.add_recent(p);
                }
                self.start_load(Adopt::default());
            }
            Err(e) => self.error(e),
        }
    }

    /// Load `self.spec` in the background; the current scene stays until it arrives, and a
    /// newer load replaces this one (with what it would have applied).
    fn start_load(&mut self, adopt: Adopt) {
        let spec = self.spec.clone();
        let maps = self.maps.clone();
        let settings = match &adopt.session {
            Some(s) => s.settings.clone(),
            None => self.edits.settings.clone(),
        };
        let label = format!(
            "loading {} onto {}",
            files::short_name(spec.motion.as_ref().unwrap_or(&spec.source)),
            files::short_name(&spec.target)
        );
        self.jobs.start(Work::Load, label, move || {
            Finished::Loaded(document::load(spec, maps, settings).map(Box::new), adopt)
        });
    }

    /// Rebuild perception for the current settings in the background.
    fn start_perceive(&mut self) {
        let Some(doc) = &self.doc else { return };
        let scene = doc.loaded.scene.clone();
        let parts = [
            doc.loaded.source_parts.clone(),
            doc.loaded.target_parts.clone(),
        ];
        let generation = doc.generation;
        let settings = self.edits.settings.clone();
        self.perceiving = Some(settings.clone());
        self.jobs
            .start(Work::Perceive, "building sensors and pairs", move || {
                Finished::Perceived {
                    generation,
                    result: document::perceive(&scene, [&parts[0], &parts[1]], &settings)
                        .map(Box::new),
                }
            });
    }

    fn rebuild_perception_if_needed(&mut self) {
        let Some(doc) = &self.doc else { return };
        let failed_before = self.failed_perception.as_ref() == Some(&self.edits.settings);
        if !self.jobs.is_running(Work::Perceive)
            && !self.jobs.is_running(Work::Load)
            && !failed_before
            && needs_rebuild(
                &doc.perception().settings,
                &self.edits.settings,
                doc.loaded.scene.copy.frame_count(),
            )
        {
            self.start_perceive();
        }
    }

    /// Start the solver from the current solution (or the copy); rebuild perception first
    /// when its settings changed.
    fn run_solver(&mut self) {
        let Some(doc) = &self.doc else { return };
        if self.solver.is_some() || self.jobs.is_running(Work::Load) {
            return;
        }
        if needs_rebuild(
            &doc.perception().settings,
            &self.edits.settings,
            doc.loaded.scene.copy.frame_count(),
        ) {
            self.run_after_perceive = true;
            if !self.jobs.is_running(Work::Perceive) {
                self.start_perceive();
            }
            return;
        }
        let settings = &self.edits.settings;
        let frames = doc.loaded.scene.copy.frame_count();
        // A check of the previous solution still running would land on this run's start.
        self.jobs.forget(Work::Measure);
        let job = match &doc.perception().basis {
            Basis::Whole(prepared) => {
                let n = prepared.problem.variable_count();
                // From the current solution, else from the copy, or from a coarse solve of
                // every `coarse_step`-th frame (on the solver's thread).
                let x0 = match &doc.solution {
                    Some(s) if s.x.len() == n => Some(s.x.clone()),
                    _ => None,
                };
                // The problem is shared with the run (an `Arc`), the weights are the run's own.
                let start = {
                    let (scene, prepared, settings) =
                        (doc.loaded.scene.clone(), prepared.clone(), settings.clone());
                    move |cancel: &std::sync::atomic::AtomicBool| match x0 {
                        Some(x) => (x, 0),
                        None => tangent_core::retarget::run::start_of(
                            &scene, &prepared, &settings, cancel,
                        ),
                    }
                };
                SolverJob::start_from(
                    prepared.problem.clone(),
                    settings.weights,
                    start,
                    settings.solve,
                )
                .map(|job| RunJob::Whole {
                    job,
                    prepared: prepared.clone(),
                })
            }
            // A long take's windows are solved from the copy (or their coarse start) every run.
            Basis::Windows { perceived, .. } => WindowsJob::start(
                doc.loaded.scene.clone(),
                settings.clone(),
                (**perceived).clone(),
            )
            .map(RunJob::Windows),
        };
        let job = match job {
            Ok(job) => job,
            Err(e) => {
                return self.error(EditorError::Lost {
                    what: format!("the solver (no thread: {e})"),
                });
            }
        };
        let windowed = matches!(job, RunJob::Windows(_));
        let offset = match (&doc.solution, windowed) {
            (Some(s), false) => s.iterations,
            _ => 0,
        };
        if windowed {
            // A windowed run starts over: its curve is per window, not per iteration.
            if let Some(doc) = &mut self.doc {
                doc.history.clear();
            }
        }
        let settings = self.edits.settings.clone();
        self.solver = Some(Running {
            job,
            frames,
            windows: None,
            iteration_offset: offset,
            iterations: settings.solve.iterations,
            last: None,
            settings,
        });
        self.view.target_show = TargetShow::Solved;
    }

    fn stop_solver(&mut self) {
        if let Some(r) = &self.solver {
            r.job.cancel();
        }
    }

    /// Back to the copy: drop the solution and the loss curve.
    fn reset_to_copy(&mut self) {
        if self.solver.is_some() || self.run_after_perceive {
            return;
        }
        if let Some(doc) = &mut self.doc {
            doc.solution = None;
            doc.history.clear();
            doc.clip_version += 1;
        }
        self.view.target_show = TargetShow::Copy;
        self.jobs.forget(Work::Measure);
    }

    /// Export the target wearing the shown motion (solved, else the copy) as GLB, in the
    /// background, through the CLI's exporter (temporary file, then rename).
    fn export_to(&mut self, path: PathBuf) {
        let Some(doc) = &self.doc else {
            self.error(EditorError::NothingToExport);
            return;
        };
        if self.jobs.is_running(Work::Export) {
            // A second export would replace the first, whose result would then go unreported.
            self.info("an export is still being written: try again when it is done");
            return;
        }
        let unchecked = doc
            .solution
            .as_ref()
            .is_some_and(|s| s.check_with.is_some())
            || self.solver.is_some();
        if unchecked && self.view.target_show == TargetShow::Solved {
            // Exported now, the file would hold what the check may still take back.
            self.info("the solution is still being solved or checked: export when it is done");
            return;
        }
        let scene = doc.loaded.scene.clone();
        let clip = match (&doc.solution, self.view.target_show) {
            (Some(s), TargetShow::Solved) => s.clip.clone(),
            _ => Arc::new(scene.copy.clone()),
        };
        let files = self.output_beside_open_files("the export", &path);
        let label = format!("exporting {}", path.display());
        self.jobs.start(Work::Export, label, move || {
            // Checked against the open files (built-in names stand for files in assets/) off
            // the UI thread; the export checks the path again as it writes.
            Finished::Exported(files.check().and_then(|()| {
                tangent_core::io::glb_export::export_glb(
                    &scene.target,
                    std::slice::from_ref(&*clip),
                    &path,
                    &[],
                )
                .map(|_| path)
            }))
        });
    }

    /// An error when `path` is one of the open scene's files (the one being loaded and the one
    /// shown), or a built-in asset or not a regular file: saving never replaces an input.
    fn refuse_open_files(&self, what: &'static str, path: &Path) -> Result<(), FileError> {
        self.output_beside_open_files(what, path).check()
    }

    /// The open scene's files (the one being loaded and the one shown) as inputs, and `path`
    /// as the output `what`; nothing is read until it is checked.
    fn output_beside_open_files(
        &self,
        what: &'static str,
        path: &Path,
    ) -> tangent_core::io::Outputs {
        let mut files = self.spec.files();
        if let Some(doc) = &self.doc {
            files.inputs_from(&doc.loaded.spec.files());
        }
        files.output(what, path);
        files
    }

    fn save_session(&mut self, path: &Path) {
        match self
            .refuse_open_files("the session", path)
            .and_then(|()| self.session().save(path))
        {
            Ok(()) => {
                self.add_recent(path);
                self.info(format!("saved session {}", path.display()));
            }
            Err(e) => self.error(e),
        }
    }

    fn load_session(&mut self, path: &Path) {
        let s = match Session::load(path) {
            Ok(s) => s,
            Err(e) => return self.error(e),
        };
        self.spec = s.scene.clone();
        // Edited maps come back by joint name, resolved when the skeletons are loaded.
        self.maps = MapOverrides {
            source: s.source_map.clone().map(MapOverride::ByName),
            motion: None,
            target: s.target_map.clone().map(MapOverride::ByName),
        };
        // Settings, overlays and cameras change only once the scene has loaded.
        self.add_recent(path);
        self.start_load(Adopt {
            session: Some(Box::new(s)),
        });
    }

    /// Read a batch's summary (and its marks) for review, in the background.
    fn open_batch(&mut self, path: PathBuf) {
        self.jobs.start(
            Work::OpenBatch,
            format!("reading {}", path.display()),
            move || Finished::BatchOpened(Review::open(&path).map(Box::new)),
        );
    }

    /// Open row `i` of the batch under review: its source, motion and target, with the batch's
    /// settings preset (the defaults when it had none).
    fn open_batch_job(&mut self, i: usize) {
        let Some(review) = &mut self.review else {
            return;
        };
        let Some(row) = review.summary.rows.get(i) else {
            return;
        };
        let spec = SceneSpec {
            source: review.resolve(&row.source_file),
            motion: Some(review.resolve(&row.motion_file)),
            target: review.resolve(&row.target_file),
            ..Default::default()
        };
        let failed = row
            .error
            .as_ref()
            .map(|e| format!("job {} failed in the batch: {e}", row.id));
        let settings = match &review.summary.settings {
            Some(p) => RetargetSettings::load(&review.resolve(p)),
            None => Ok(RetargetSettings::default()),
        };
        let settings = match settings {
            Ok(s) => s,
            Err(e) => return self.error(e),
        };
        review.selected = Some(i);
        review.thumbnail = None;
        if let Some(name) = &row.thumbnail {
            let (folder, path) = (review.folder.clone(), review.folder.join(name));
            self.jobs
                .start(Work::Thumbnail, "reading the thumbnail", move || {
                    Finished::Thumbnail {
                        folder,
                        row: i,
                        image: super::review::read_thumbnail(&path).map(Arc::new),
                    }
                });
        }
        if let Some(line) = failed {
            self.info(line);
        }
        self.spec = spec;
        self.maps = MapOverrides::default();
        self.edit(|e| e.settings = settings);
        self.start_load(Adopt::default());
    }

    /// Reload the scene with the maps as edited; a side whose draft is unchanged keeps the
    /// map it was loaded with.
    fn apply_maps(&mut self) {
        let Some(doc) = &self.doc else { return };
        // The drafts number the joints of the open scene's skeletons: they apply to it only.
        if self.jobs.is_running(Work::Load) || self.spec != doc.loaded.spec {
            self.info("another scene is loading: apply the maps when it has arrived");
            return;
        }
        for side in [Side::Source, Side::Target] {
            let draft = self.edits.map_drafts[side as usize].clone();
            let slot = match side {
                Side::Source => &mut self.maps.source,
                Side::Target => &mut self.maps.target,
            };
            if let Some(d) = draft.filter(|d| d != doc.side(side).1) {
                *slot = Some(MapOverride::Map(Box::new(d)));
            }
        }
        self.start_load(Adopt::default());
    }

    /// Write the map of `side` (as edited) to `path`.
    fn save_map(&mut self, side: Side, path: &Path) {
        let Some(doc) = &self.doc else { return };
        let (skeleton, loaded) = doc.side(side);
        let map = self.edits.map_drafts[side as usize]
            .as_ref()
            .unwrap_or(loaded);
        let saved = self
            .refuse_open_files("the bone map", path)
            .and_then(|()| tangent_core::io::bone_map_file::save_bone_map(map, skeleton, path));
        match saved {
            Ok(()) => self.info(format!("saved bone map {}", path.display())),
            Err(e) => self.error(e),
        }
    }

    fn finished(&mut self, finished: Finished) {
        match finished {
            Finished::Loaded(Ok(loaded), adopt) => self.adopt(*loaded, adopt),
            Finished::Loaded(Err(e), _) => {
                self.error(e);
                self.load_failed();
            }
            Finished::Perceived { generation, result } => {
                let current = self
                    .doc
                    .as_ref()
                    .is_some_and(|d| d.generation == generation);
                if !current {
                    // Built for a scene no longer open.
                    return;
                }
                match result {
                    Ok(p) => {
                        self.perceiving = None;
                        if let Some(doc) = &mut self.doc {
                            doc.loaded.perception = *p;
                            self.perception_counter += 1;
                        }
                        self.failed_perception = None;
                        if self.run_after_perceive {
                            self.run_after_perceive = false;
                            self.run_solver();
                        } else {
                            self.measure_solution();
                        }
                    }
                    Err(e) => {
                        self.perceive_failed();
                        self.error(e);
                    }
                }
            }
            Finished::Measured {
                version,
                measures,
                checked,
            } => {
                if let Some(doc) = &mut self.doc {
                    if doc.clip_version == version {
                        if let Some(s) = &mut doc.solution {
                            s.measures = Some(*measures);
                            if let Some(c) = checked {
                                s.x = c.x;
                                s.clip = c.clip;
                                s.harm = Some(c.harm);
                                s.check_with = None;
                                doc.clip_version += 1;
                            }
                        }
                    }
                }
            }
            Finished::Exported(Ok(p)) => self.info(format!("exported {}", p.display())),
            Finished::Exported(Err(e)) => self.error(e),
            Finished::BatchOpened(Ok(r)) => {
                self.info(format!(
                    "opened the batch in {}: {} jobs, {} reviewed",
                    r.folder.display(),
                    r.summary.rows.len(),
                    r.reviewed()
                ));
                self.review = Some(*r);
            }
            Finished::BatchOpened(Err(e)) => self.error(e),
            Finished::Thumbnail { folder, row, image } => match image {
                Ok(img) => {
                    if let Some(r) = self.review.as_mut().filter(|r| r.folder == folder) {
                        r.thumbnail = Some((row, img));
                    }
                }
                Err(e) => self.error(e),
            },
        }
    }

    /// A job's thread ended without a result.
    fn lost(&mut self, work: Work, label: String) {
        match work {
            Work::Load => self.load_failed(),
            Work::Perceive => self.perceive_failed(),
            Work::Measure | Work::Export | Work::OpenBatch | Work::Thumbnail => {}
        }
        self.error(EditorError::Lost { what: label });
    }

    /// The scene on screen stays, and so do the files it came from.
    fn load_failed(&mut self) {
        if let Some(doc) = &self.doc {
            self.spec = doc.loaded.spec.clone();
            self.maps = doc.loaded.maps.clone();
        }
    }

    /// The settings the failed rebuild was for are not tried again until they change.
    fn perceive_failed(&mut self) {
        self.run_after_perceive = false;
        self.failed_perception = self.perceiving.take();
    }

    /// A scene arrived: it replaces the open one.
    fn adopt(&mut self, loaded: Loaded, adopt: Adopt) {
        let frames = loaded.scene.copy.frame_count();
        let fps = loaded.scene.copy.fps;
        let name = files::short_name;
        self.info(format!(
            "loaded {} ({} frames at {:.0} fps): {} onto {}",
            name(loaded.spec.motion.as_ref().unwrap_or(&loaded.spec.source)),
            frames,
            fps,
            name(&loaded.spec.source),
            name(&loaded.spec.target)
        ));
        self.maps = loaded.maps.clone();
        self.stop_solver();
        self.solver = None;
        // Work started for the previous scene no longer applies.
        self.jobs.forget(Work::Measure);
        self.jobs.forget(Work::Perceive);
        self.perceiving = None;
        self.run_after_perceive = false;
        self.failed_perception = None;
        let version = self.doc.as_ref().map_or(0, |d| d.clip_version + 1);
        let generation = self.doc.as_ref().map_or(0, |d| d.generation + 1);
        let session = adopt.session;
        let s = &loaded.scene;
        let drafts = [Some(s.source_map.clone()), Some(s.target_map.clone())];
        self.set_by_editor(|e| e.map_drafts = drafts.clone());
        // Map edits name joints of these bodies: they stay undoable while the bodies do.
        let same_bodies = self.doc.as_ref().is_some_and(|d| {
            d.loaded.spec.source == loaded.spec.source && d.loaded.spec.target == loaded.spec.target
        });
        if !same_bodies {
            self.history.forget_scene();
        }
        if session.is_none() {
            // Both bodies fit under the linked camera: frame the taller.
            let (lo, hi) = [&s.source, &s.target]
                .iter()
                .map(|c| {
                    let (lo, hi) = c.rest_bounds();
                    let mid = (lo + hi) * 0.5;
                    let shift = glam::Vec3::new(mid.x, lo.y, mid.z);
                    (lo - shift, hi - shift)
                })
                .fold(
                    (
                        glam::Vec3::splat(f32::INFINITY),
                        glam::Vec3::splat(f32::NEG_INFINITY),
                    ),
                    |a, b| (a.0.min(b.0), a.1.max(b.1)),
                );
            self.set_by_editor(|e| {
                for cam in &mut e.cameras {
                    cam.frame(lo, hi);
                }
            });
        }
        self.playback.set_clip(frames, fps);
        if let Some(f) = self.start_frame.take() {
            self.playback.frame = f.min(frames.saturating_sub(1));
        }
        // A new scene has no solution yet.
        self.view.target_show = TargetShow::Copy;
        if let Some(s) = session.map(|s| *s) {
            self.history.clear();
            self.edits.settings = s.settings;
            self.edits.cameras = s.cameras;
            self.edits.link_cameras = s.link_cameras;
            self.view.overlays = s.overlays;
            self.view.selected_bone = s.selected_bone;
            self.playback.frame = s.frame.min(frames.saturating_sub(1));
            self.playback.set_speed(s.speed);
            self.playback.looping = s.looping;
        }
        let offsets = [(&s.source, &s.source_clip), (&s.target, &s.copy)].map(|(c, clip)| {
            let floor = c.rest_bounds().0.y;
            let root = tangent_core::rig::fk::global_pose(&c.skeleton, clip, 0)
                .first()
                .map_or(glam::Vec3::ZERO, |m| glam::Vec3::from(m.translation));
            glam::Vec3::new(-root.x, -floor, -root.z)
        });
        self.doc = Some(Doc {
            loaded,
            solution: None,
            history: Vec::new(),
            clip_version: version,
            generation,
            offsets,
        });
        self.perception_counter += 1;
        self.loaded_at = Some(Instant::now());
    }

    fn poll_solver(&mut self) {
        let Some(run) = &mut self.solver else { return };
        let Some(doc) = &mut self.doc else {
            self.solver = None;
            return;
        };
        // A thread seen ended before draining has sent all it will: without its `Done`,
        // it panicked.
        let ended = run.job.is_finished();
        let finished = match &run.job {
            RunJob::Whole { job, prepared } => {
                let prepared = prepared.clone();
                let (done, snapshot) =
                    drain_progress(job, run.iteration_offset, &mut run.last, doc);
                if done.is_none() && ended {
                    return self.solver_lost();
                }
                let offset = run.iteration_offset;
                let copy = &doc.loaded.scene.copy;
                let finished = done.is_some();
                let latest = match done {
                    Some(result) => Some((result.iterations, result.x.clone(), Some(result))),
                    None => snapshot.map(|(it, x)| (it, x, None)),
                };
                if let Some((it, x, result)) = latest {
                    let clip = apply_solution(&prepared.problem, copy, &x);
                    doc.solution = Some(Solution {
                        x,
                        clip: Arc::new(clip),
                        iterations: offset + it,
                        measures: None,
                        result,
                        harm: None,
                        check_with: None,
                        given_up: None,
                        windows: 0,
                    });
                    doc.clip_version += 1;
                }
                // To be checked against the copy, with the run's settings.
                finished.then_some(true)
            }
            RunJob::Windows(job) => {
                let mut done = None;
                let mut landed = false;
                while let Some(p) = job.try_recv() {
                    match p {
                        WindowProgress::Event(WindowEvent::Started { windows, frames }) => {
                            run.windows = Some(WindowsDone {
                                landed: 0,
                                windows,
                                frames,
                                elapsed_s: 0.0,
                            });
                        }
                        WindowProgress::Event(WindowEvent::Landed {
                            frames,
                            owns,
                            x,
                            done,
                            windows,
                            elapsed_s,
                            ..
                        }) => {
                            show_window(doc, frames.start, owns, &x);
                            landed = true;
                            if let Some(w) = &mut run.windows {
                                w.landed = done;
                                w.windows = windows;
                                w.elapsed_s = elapsed_s;
                            }
                        }
                        WindowProgress::Done(r) => done = Some(*r),
                    }
                }
                if landed {
                    // Applied once for all the windows that landed since the last frame.
                    if let Some(sol) = &mut doc.solution {
                        let basis = &doc.loaded.perception.basis;
                        sol.clip = Arc::new(basis.apply(&doc.loaded.scene.copy, &sol.x));
                    }
                    doc.clip_version += 1;
                }
                match done {
                    None if ended => {
                        // What landed was never joined nor checked: not a solution.
                        doc.solution = None;
                        doc.clip_version += 1;
                        return self.solver_lost();
                    }
                    None => None,
                    Some(Ok(w)) => {
                        let cancelled = w.solved.result.stop == Stop::Cancelled;
                        doc.solution = Some(Solution {
                            x: w.solved.result.x.clone(),
                            clip: Arc::new(w.solved.clip),
                            iterations: w.solved.result.iterations,
                            measures: None,
                            // A cancelled windowed solve is not checked: the measuring job
                            // checks it, as it does a whole clip's.
                            harm: (!cancelled).then_some(w.solved.harm),
                            result: Some(w.solved.result),
                            check_with: None,
                            given_up: Some(w.given_up),
                            windows: w.windows.len(),
                        });
                        doc.clip_version += 1;
                        Some(cancelled)
                    }
                    Some(Err(e)) => {
                        doc.solution = None;
                        doc.clip_version += 1;
                        self.solver = None;
                        self.error(EditorError::Problem(e));
                        return;
                    }
                }
            }
        };
        if let Some(check) = finished {
            let run_settings = run.settings.clone();
            self.solver = None;
            if check {
                if let Some(sol) = self.doc.as_mut().and_then(|d| d.solution.as_mut()) {
                    sol.check_with = Some(Box::new(run_settings));
                }
            }
            self.measure_solution();
        }
    }

    /// The solver's thread ended without its result.
    fn solver_lost(&mut self) {
        self.solver = None;
        self.error(EditorError::Lost {
            what: "the solver".into(),
        });
    }

    /// Measure the current solution in the background; a run's result not yet checked
    /// (`Solution::check_with`) is first checked against the copy with its run's settings and
    /// blended back where it does harm.
    fn measure_solution(&mut self) {
        let Some(doc) = &self.doc else { return };
        let Some(sol) = &doc.solution else { return };
        let check_with = sol.check_with.clone();
        let scene = doc.loaded.scene.clone();
        let basis = doc.perception().basis.clone();
        let clip = sol.clip.clone();
        let x = sol.x.clone();
        let parts = doc.loaded.target_parts.clone();
        let version = doc.clip_version;
        self.jobs.start(
            Work::Measure,
            "checking and measuring the solution",
            move || {
                let checked = check_with.map(|settings| {
                    let (x, harm) = tangent_core::retarget::do_no_harm::check_input(
                        &scene,
                        basis.check_input(),
                        &parts,
                        &x,
                        &settings.do_no_harm,
                    );
                    let clip = Arc::new(basis.apply(&scene.copy, &x));
                    Box::new(Checked { x, clip, harm })
                });
                let clip = checked.as_ref().map_or(clip, |c| c.clip.clone());
                Finished::Measured {
                    version,
                    measures: Box::new(basis.measure_clip(&scene, &parts, &clip)),
                    checked,
                }
            },
        );
    }

    /// Ask the frame worker for the frames to show when the frame, the clip, the layers or
    /// the perception changed; the views keep the last finished ones meanwhile.
    fn update_frames(&mut self) {
        let Some(doc) = &self.doc else { return };
        let layers = Layers {
            heatmap: self.view.overlays.heatmap,
            penetration: self.view.overlays.penetration,
        };
        let key = FrameKey {
            generation: doc.generation,
            frame: self.playback.frame,
            clip_version: doc.clip_version,
            show: self.view.target_show,
            layers,
            perception: self.perception_counter,
        };
        // Asked for already, or shown and nothing else asked for since.
        if self.frame_pending == Some(key)
            || (self.frame_pending.is_none() && self.frame_key == Some(key))
        {
            return;
        }
        if self.worker.is_dead() {
            if !self.worker_lost {
                self.worker_lost = true;
                self.error(EditorError::Lost {
                    what: "the frame worker".into(),
                });
            }
            return;
        }
        let l = &doc.loaded;
        let p = doc.perception();
        let inputs = FrameInputs {
            scene: l.scene.clone(),
            basis: p.basis.clone(),
            spreads: [p.source_spread.clone(), p.target_spread.clone()],
            parts: [l.source_parts.clone(), l.target_parts.clone()],
            contact_radii: [p.source_contact_radius, p.target_contact_radius],
            solved: match (&doc.solution, self.view.target_show) {
                (Some(s), TargetShow::Solved) => Some(s.clip.clone()),
                _ => None,
            },
            layers,
            frame: self.playback.frame,
        };
        self.worker.request(key, inputs);
        self.frame_pending = Some(key);
    }

    fn poll_frames(&mut self) {
        for built in self.worker.poll() {
            let key = match built {
                Built::Done(key, (source, target)) => {
                    self.frames = [source, target];
                    key
                }
                Built::Failed(key) => {
                    self.error(EditorError::Lost {
                        what: "drawing this frame".into(),
                    });
                    key
                }
            };
            // Do not build a frame that failed again and again: keep its key.
            self.frame_key = Some(key);
            if self.frame_pending == Some(key) {
                self.frame_pending = None;
            }
        }
        if self.worker.is_dead() && self.frame_pending.take().is_some() && !self.worker_lost {
            self.worker_lost = true;
            self.error(EditorError::Lost {
                what: "the frame worker".into(),
            });
        }
    }

    /// The shown frames, if they were built for the open scene (just after a load they are
    /// still the previous scene's).
    fn current_frames(&self) -> Option<&[SideFrame; 2]> {
        let doc = self.doc.as_ref()?;
        self.frame_key
            .is_some_and(|k| k.generation == doc.generation)
            .then_some(&self.frames)
    }

    /// Where each body stands in the shown frame, padded by its rest half-width (metres, in
    /// its view's space).
    fn body_boxes(&self) -> Option<[(glam::Vec3, glam::Vec3); 2]> {
        let frames = self.current_frames()?;
        let doc = self.doc.as_ref()?;
        let s = &doc.loaded.scene;
        let mut out = [(glam::Vec3::ZERO, glam::Vec3::ZERO); 2];
        for (k, (frame, c)) in [(&frames[0], &s.source), (&frames[1], &s.target)]
            .into_iter()
            .enumerate()
        {
            let off = doc.offsets[k];
            let mut lo = glam::Vec3::splat(f32::INFINITY);
            let mut hi = glam::Vec3::splat(f32::NEG_INFINITY);
            for m in &frame.pose {
                let p = glam::Vec3::from(m.translation) + off;
                lo = lo.min(p);
                hi = hi.max(p);
            }
            let (rlo, rhi) = c.rest_bounds();
            // Joints sit inside the skin: widen by the rest body's half-width.
            let pad = glam::Vec3::splat(((rhi.x - rlo.x).max(rhi.z - rlo.z) * 0.25).max(0.1));
            lo = (lo - pad).min(glam::Vec3::new(lo.x, 0.0, lo.z));
            hi += pad;
            out[k] = (lo, hi);
        }
        Some(out)
    }

    /// Keep each camera's target over its body's hips (height and distance kept).
    fn follow_bodies(&mut self) {
        let (Some(frames), Some(doc)) = (self.current_frames(), &self.doc) else {
            return;
        };
        let s = &doc.loaded.scene;
        let hips = [
            (s.source_map.get(ProfileBone::Hips), &frames[0]),
            (s.target_map.get(ProfileBone::Hips), &frames[1]),
        ];
        let mut over: [Option<glam::Vec3>; 2] = [None, None];
        for (k, (joint, frame)) in hips.into_iter().enumerate() {
            over[k] = joint
                .and_then(|j| frame.pose.get(j))
                .map(|m| glam::Vec3::from(m.translation) + doc.offsets[k]);
        }
        self.set_by_editor(|e| {
            for (cam, p) in e.cameras.iter_mut().zip(over) {
                if let Some(p) = p {
                    cam.target.x = p.x;
                    cam.target.z = p.z;
                }
            }
            if e.link_cameras {
                e.cameras[1] = e.cameras[0];
            }
        });
    }
}

/// Take what the solver sent: iterations go onto the loss curve; returns its result, if it
/// finished, and the latest snapshot of the variables (iteration, x).
fn drain_progress(
    job: &SolverJob,
    iteration_offset: usize,
    last: &mut Option<(usize, f64, f64)>,
    doc: &mut Doc,
) -> (
    Option<tangent_core::retarget::solver::SolveResult>,
    Option<(usize, Vec<f64>)>,
) {
    let mut done = None;
    let mut snapshot = None;
    while let Some(p) = job.try_recv() {
        match p {
            Progress::Iteration {
                iteration,
                total,
                terms,
                elapsed_s,
            } => {
                let it = iteration_offset + iteration;
                doc.history.push(LossPoint {
                    iteration: it,
                    total,
                    terms,
                });
                *last = Some((it, total, elapsed_s));
            }
            Progress::Snapshot { iteration, x } => snapshot = Some((iteration, x)),
            Progress::Done(result) => done = Some(result),
        }
    }
    (done, snapshot)
}

/// Put a long take's window, as it lands, into the shown solution's variables: its own frames
/// (`owns`, clip frames) of its variables `x` (frames from `start`), the rest as they were
/// (the copy, or windows landed before); the caller applies them to the clip. The joined,
/// checked solve replaces it at the end.
fn show_window(doc: &mut Doc, start: usize, owns: std::ops::Range<usize>, x: &[f64]) {
    let basis = &doc.loaded.perception.basis;
    let copy = &doc.loaded.scene.copy;
    let frames = copy.frame_count();
    let n = basis.variable_count(frames);
    let vpf = n / frames.max(1);
    // The windows landed so far this run, else (a finished solution before) the copy.
    let (mut all, clip) = match doc.solution.take() {
        Some(s) if s.x.len() == n && s.result.is_none() => (s.x, s.clip),
        _ => (vec![0.0; n], Arc::new(copy.clone())),
    };
    for f in owns.start.max(start).min(frames)..owns.end.min(frames) {
        let i = f - start;
        if (i + 1) * vpf <= x.len() {
            all[f * vpf..(f + 1) * vpf].copy_from_slice(&x[i * vpf..(i + 1) * vpf]);
        }
    }
    doc.solution = Some(Solution {
        clip,
        x: all,
        iterations: 0,
        measures: None,
        result: None,
        harm: None,
        check_with: None,
        given_up: None,
        windows: 0,
    });
}

/// Which reference the Motion menu's choice stands for (the frame choice matches any frame).
pub fn same_rest_kind(a: RestChoice, b: RestChoice) -> bool {
    match (a, b) {
        (RestChoice::Frame(_), RestChoice::Frame(_)) => true,
        (a, b) => a == b,
    }
}
