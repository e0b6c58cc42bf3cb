//! The editor's state and its frame loop: poll the jobs, apply what arrived, lay out the panels.

use super::camera::OrbitCamera;
use super::document::{self, needs_rebuild, Loaded, LossPoint, Perception, Side, Solution};
use super::files::{self, Recent};
use super::frame::{FrameInputs, Layers, SideFrame};
use super::jobs::Job;
use super::overlays::Overlays;
use super::playback::Playback;
use super::script::{self, Script};
use super::session::{Session, TargetShow};
use super::timing::{push_capped, thread_cpu_s};
use super::undo::UndoStack;
use super::viewport::Gpu;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use tangent_core::io::builtin::{DEFAULT_MOTION, DEFAULT_SOURCE, DEFAULT_TARGET};
use tangent_core::retarget::problem::{apply_solution, RetargetSettings};
use tangent_core::retarget::report::Measures;
use tangent_core::retarget::scene::{MapOverride, MapOverrides, SceneSpec};
use tangent_core::retarget::solver::{Progress, SolverJob};
use tangent_core::rig::bone_map::BoneMap;
use tangent_core::rig::ProfileBone;

#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// Where recent files are kept (`None`: not kept, as in tests).
    pub config_dir: Option<PathBuf>,
    pub script: Script,
    /// Leave out wall-clock times (for snapshot tests, whose pictures must not change).
    pub hide_timings: bool,
}

/// A line in the status bar.
#[derive(Clone, Debug)]
pub struct Message {
    pub text: String,
    pub error: bool,
    pub at: Instant,
}

/// A solve in progress.
pub struct Running {
    pub job: SolverJob,
    /// The perception and problem it solves (its weights may differ: the job sets them).
    pub prepared: Arc<tangent_core::retarget::problem::Prepared>,
    /// Iterations done before this run (runs continue the loss curve).
    pub iteration_offset: usize,
    /// Iterations this run may take.
    pub iterations: usize,
    /// Last iteration seen: (iteration over all runs, loss, seconds into this run).
    pub last: Option<(usize, f64, f64)>,
}

/// The open scene and its solution.
pub struct Doc {
    pub loaded: Loaded,
    pub solution: Option<Solution>,
    pub history: Vec<LossPoint>,
    /// Bumped whenever the target's shown clip changes (frame caches key on it).
    pub clip_version: u64,
    /// Which load this is (jobs started for an earlier scene are dropped when they end).
    pub generation: u64,
    /// Per view (source, target): the shift that stands the body on the grid with its first
    /// frame's root over the origin (metres).
    pub offsets: [glam::Vec3; 2],
}

impl Doc {
    pub fn perception(&self) -> &Perception {
        &self.loaded.perception
    }
}

/// Cache key of the displayed frame.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FrameKey {
    frame: usize,
    clip_version: u64,
    show: TargetShow,
    layers: Layers,
    perception: usize,
}

pub struct TangentApp {
    pub opts: AppOptions,
    pub gpu: Option<Gpu>,
    pub settings: RetargetSettings,
    pub undo: UndoStack<RetargetSettings>,
    pub doc: Option<Doc>,
    /// The files the next load uses (what the menus edit).
    pub spec: SceneSpec,
    pub maps: MapOverrides,
    pub loading: Option<Job<Result<Loaded, String>>>,
    /// Perception being rebuilt, for the scene of this load generation.
    pub perceiving: Option<(Job<Result<Perception, String>>, u64)>,
    /// Settings whose perception failed to build (not retried until they change).
    failed_perception: Option<RetargetSettings>,
    /// Run as soon as the perception being built arrives.
    pub run_after_perceive: bool,
    pub measuring: Option<(Job<Measures>, u64)>,
    pub exporting: Option<Job<Result<PathBuf, String>>>,
    pub dialog: Option<Job<files::DialogAnswer>>,
    pub solver: Option<Running>,
    pub playback: Playback,
    pub overlays: Overlays,
    pub cameras: [OrbitCamera; 2],
    pub link_cameras: bool,
    pub target_show: TargetShow,
    pub messages: Vec<Message>,
    pub recent: Recent,
    frame_key: Option<FrameKey>,
    frame_job: Option<(Job<(SideFrame, SideFrame)>, FrameKey)>,
    pub source_frame: SideFrame,
    pub target_frame: SideFrame,
    /// The sensor under the pointer (same index on both bodies).
    pub hovered_sensor: Option<usize>,
    pub selected_bone: Option<ProfileBone>,
    pub show_maps: bool,
    /// The view under the pointer, where a single dropped body goes.
    pub drop_side: Side,
    /// Bone maps being edited (source, target), applied with "Apply maps".
    pub map_edit: [Option<BoneMap>; 2],
    perception_counter: usize,
    /// eframe's `cpu_usage` of recent frames (ms): wall time of a frame from the start of
    /// `App::ui` to the end of painting, without waiting for vsync.
    pub frame_cpu_ms: Vec<f32>,
    /// UI-thread CPU time per frame cycle (ms, thread clock), frames drawn while solving.
    pub ui_thread_solving_ms: Vec<f32>,
    last_frame_start_cpu: Option<f64>,
    /// The same, only frames drawn while the solver ran.
    pub frame_cpu_solving_ms: Vec<f32>,
    /// CPU time of the UI thread in [`eframe::App::ui`] (ms; our code, egui's layout,
    /// recording and submitting the 3D views), frames drawn while the solver ran.
    pub app_ui_solving_ms: Vec<f32>,
    pub(super) loaded_at: Option<Instant>,
    pub(super) script_state: script::ScriptState,
    /// Ask for the camera to frame the bodies after the next load.
    /// A session being opened: applied when its scene has loaded, dropped if it fails.
    pub pending_session: Option<Session>,
    pub(super) screenshot_done: Arc<std::sync::atomic::AtomicBool>,
    /// The frame to show once the next scene has loaded (a session's, or `--frame`).
    pub pending_frame: Option<usize>,
}

impl TangentApp {
    /// The editor on `files` (or the built-in default scene). Loading starts at once, in the
    /// background.
    pub fn new(cc: &eframe::CreationContext<'_>, opts: AppOptions, files: &[PathBuf]) -> Self {
        let (gpu, gpu_error) = match cc.wgpu_render_state.as_ref().map(|rs| Gpu::new(rs.clone())) {
            Some(Ok(g)) => (Some(g), None),
            Some(Err(e)) => (None, Some(e)),
            None => (
                None,
                Some("no wgpu device: the 3D views are off (start with the wgpu renderer)".into()),
            ),
        };
        let recent = Recent::load(opts.config_dir.as_deref());
        let mut app = TangentApp {
            gpu,
            settings: RetargetSettings::default(),
            undo: UndoStack::new(RetargetSettings::default()),
            doc: None,
            spec: SceneSpec {
                source: DEFAULT_SOURCE.into(),
                motion: Some(DEFAULT_MOTION.into()),
                target: DEFAULT_TARGET.into(),
                ..Default::default()
            },
            maps: MapOverrides::default(),
            loading: None,
            perceiving: None,
            failed_perception: None,
            run_after_perceive: false,
            measuring: None,
            exporting: None,
            dialog: None,
            solver: None,
            playback: Playback::default(),
            overlays: Overlays {
                rays: opts.script.rays,
                ..Default::default()
            },
            cameras: [OrbitCamera::default(); 2],
            link_cameras: true,
            target_show: TargetShow::Copy,
            messages: Vec::new(),
            recent,
            frame_key: None,
            frame_job: None,
            source_frame: SideFrame::default(),
            target_frame: SideFrame::default(),
            hovered_sensor: None,
            selected_bone: None,
            show_maps: false,
            drop_side: Side::Target,
            map_edit: [None, None],
            perception_counter: 0,
            frame_cpu_ms: Vec::new(),
            frame_cpu_solving_ms: Vec::new(),
            ui_thread_solving_ms: Vec::new(),
            last_frame_start_cpu: None,
            app_ui_solving_ms: Vec::new(),
            loaded_at: None,
            script_state: script::ScriptState::WaitLoad,
            pending_session: None,
            screenshot_done: Default::default(),
            pending_frame: None,
            opts,
        };
        if let Some(p) = &app.opts.script.settings {
            match RetargetSettings::load(p) {
                Ok(s) => {
                    app.undo.reset(s.clone());
                    app.settings = s;
                }
                Err(e) => app.error(e.to_string()),
            }
        }
        app.playback.playing = app.opts.script.play;
        app.pending_frame = app.opts.script.frame;
        if let Some(e) = gpu_error {
            app.error(e);
        }
        app.open_files(files, &cc.egui_ctx);
        if app.loading.is_none() {
            app.start_load(&cc.egui_ctx);
        }
        app
    }

    pub fn info(&mut self, text: impl Into<String>) {
        self.messages.push(Message {
            text: text.into(),
            error: false,
            at: Instant::now(),
        });
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.messages.push(Message {
            text: text.into(),
            error: true,
            at: Instant::now(),
        });
    }

    /// Open files named on the command line or dropped on the window.
    pub fn open_files(&mut self, paths: &[PathBuf], ctx: &egui::Context) {
        if paths.is_empty() {
            return;
        }
        if let Some(ron) = paths.iter().find(|p| files::is_session(p)) {
            // A `.ron` is a session, or else a settings preset.
            match Session::load(ron) {
                Ok(_) => self.load_session(ron, ctx),
                Err(not_session) => match RetargetSettings::load(ron) {
                    Ok(s) => {
                        self.settings = s;
                        self.info(format!("loaded settings {}", ron.display()));
                    }
                    Err(_) => self.error(not_session.to_string()),
                },
            }
            return;
        }
        match files::assign(&self.spec, paths, self.drop_side) {
            Ok(spec) => {
                self.spec = spec;
                self.maps = MapOverrides::default();
                for p in paths {
                    self.recent.add(p, self.opts.config_dir.as_deref());
                }
                self.start_load(ctx);
            }
            Err(e) => self.error(e),
        }
    }

    /// Load `self.spec` in the background; the current scene stays until it arrives.
    pub fn start_load(&mut self, ctx: &egui::Context) {
        let spec = self.spec.clone();
        let maps = self.maps.clone();
        let settings = match &self.pending_session {
            Some(s) => s.settings.clone(),
            None => self.settings.clone(),
        };
        let wake = ctx.clone();
        let label = format!(
            "loading {} onto {}",
            super::viewport::short_name(spec.motion.as_ref().unwrap_or(&spec.source)),
            super::viewport::short_name(&spec.target)
        );
        self.loading = Some(Job::spawn(
            label,
            move || wake.request_repaint(),
            move || document::load(spec, maps, settings),
        ));
    }

    /// Rebuild perception for the current settings in the background.
    fn start_perceive(&mut self, ctx: &egui::Context) {
        let Some(doc) = &self.doc else { return };
        let scene = doc.loaded.scene.clone();
        let parts = [
            doc.loaded.source_parts.clone(),
            doc.loaded.target_parts.clone(),
        ];
        let generation = doc.generation;
        let settings = self.settings.clone();
        let wake = ctx.clone();
        self.perceiving = Some((
            Job::spawn(
                "building sensors and pairs",
                move || wake.request_repaint(),
                move || document::perceive(&scene, [&parts[0], &parts[1]], &settings),
            ),
            generation,
        ));
    }

    /// Start the solver from the current solution (or the copy); rebuild perception first when
    /// its settings changed.
    pub fn run_solver(&mut self, ctx: &egui::Context) {
        let Some(doc) = &self.doc else { return };
        if self.solver.is_some() {
            return;
        }
        if needs_rebuild(&doc.perception().settings, &self.settings) {
            self.run_after_perceive = true;
            if self.perceiving.is_none() {
                self.start_perceive(ctx);
            }
            return;
        }
        let prepared = doc.perception().prepared.clone();
        let n = prepared.problem.variable_count();
        let x0 = match &doc.solution {
            Some(s) if s.x.len() == n => s.x.clone(),
            _ => vec![0.0; n],
        };
        let offset = doc.solution.as_ref().map_or(0, |s| s.iterations);
        // The problem is shared with the run (an `Arc`), the weights are the run's own.
        let job = SolverJob::start(
            prepared.problem.clone(),
            self.settings.weights,
            x0,
            self.settings.solve,
        );
        self.solver = Some(Running {
            job,
            prepared,
            iteration_offset: offset,
            iterations: self.settings.solve.iterations,
            last: None,
        });
        self.target_show = TargetShow::Solved;
        ctx.request_repaint();
    }

    pub fn stop_solver(&mut self) {
        if let Some(r) = &self.solver {
            r.job.cancel();
        }
    }

    /// Back to the copy: drop the solution and the loss curve.
    pub fn reset_to_copy(&mut self) {
        self.stop_solver();
        if let Some(doc) = &mut self.doc {
            doc.solution = None;
            doc.history.clear();
            doc.clip_version += 1;
        }
        self.target_show = TargetShow::Copy;
        self.measuring = None;
    }

    /// Whether any background work is running (tests wait on this).
    pub fn busy(&self) -> bool {
        self.loading.is_some()
            || self.perceiving.is_some()
            || self.solver.is_some()
            || self.measuring.is_some()
            || self.exporting.is_some()
            || self.frame_job.is_some()
            || self.run_after_perceive
    }

    /// Measures of the solved clip, when measured.
    pub fn solved_measures(&self) -> Option<&Measures> {
        self.doc.as_ref()?.solution.as_ref()?.measures.as_ref()
    }

    pub fn copy_measures(&self) -> Option<&Measures> {
        Some(&self.doc.as_ref()?.perception().report.copy)
    }

    /// Export the target wearing the shown motion (solved, else the copy) as GLB, in the
    /// background, through the CLI's exporter (temporary file, then rename).
    pub fn export_to(&mut self, path: PathBuf, ctx: &egui::Context) {
        let Some(doc) = &self.doc else {
            self.error("nothing to export: no scene is open");
            return;
        };
        let scene = doc.loaded.scene.clone();
        let clip = match (&doc.solution, self.target_show) {
            (Some(s), TargetShow::Solved) => (*s.clip).clone(),
            _ => scene.copy.clone(),
        };
        let spec = doc.loaded.spec.clone();
        let wake = ctx.clone();
        self.exporting = Some(Job::spawn(
            format!("exporting {}", path.display()),
            move || wake.request_repaint(),
            move || {
                // Built-in names stand for files in assets/: protect those files too.
                let inputs: Vec<PathBuf> =
                    [Some(&spec.source), Some(&spec.target), spec.motion.as_ref()]
                        .into_iter()
                        .flatten()
                        .map(|p| {
                            tangent_core::io::builtin::resolve(p).unwrap_or_else(|_| p.clone())
                        })
                        .collect();
                let inputs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
                tangent_core::io::glb_export::export_glb(&scene.target, &[clip], &path, &inputs)
                    .map(|_| path)
                    .map_err(|e| e.to_string())
            },
        ));
    }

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
            scene: self.spec.clone(),
            source_map,
            target_map,
            settings: self.settings.clone(),
            overlays: self.overlays.clone(),
            cameras: self.cameras,
            link_cameras: self.link_cameras,
            frame: self.playback.frame,
            speed: self.playback.speed,
            looping: self.playback.looping,
            selected_bone: self.selected_bone,
        }
    }

    pub fn save_session(&mut self, path: &Path) {
        match self.session().save(path) {
            Ok(()) => {
                self.recent.add(path, self.opts.config_dir.as_deref());
                self.info(format!("saved session {}", path.display()));
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    pub fn load_session(&mut self, path: &Path, ctx: &egui::Context) {
        let s = match Session::load(path) {
            Ok(s) => s,
            Err(e) => return self.error(e.to_string()),
        };
        self.spec = s.scene.clone();
        // Edited maps come back by joint name, resolved when the skeletons are loaded.
        self.maps = MapOverrides {
            source: s.source_map.clone().map(MapOverride::ByName),
            motion: None,
            target: s.target_map.clone().map(MapOverride::ByName),
        };
        // Settings, overlays and cameras change only once the scene has loaded.
        self.pending_session = Some(s);
        self.recent.add(path, self.opts.config_dir.as_deref());
        self.start_load(ctx);
    }
}

impl TangentApp {
    /// Apply whatever the background jobs delivered.
    fn poll(&mut self, ctx: &egui::Context) {
        if let Some(job) = &self.loading {
            if let Some(result) = job.poll() {
                self.loading = None;
                match result {
                    Ok(loaded) => self.adopt(loaded),
                    Err(e) => {
                        self.error(e);
                        self.pending_session = None;
                        self.pending_frame = None;
                        // The scene on screen stays, and so do the files it came from.
                        if let Some(doc) = &self.doc {
                            self.spec = doc.loaded.spec.clone();
                            self.maps = doc.loaded.maps.clone();
                        }
                    }
                }
            } else if job.is_lost() {
                self.loading = None;
                self.error("loading stopped unexpectedly (a bug: please report it)");
            }
        }
        if let Some((job, generation)) = &self.perceiving {
            let generation = *generation;
            let result = job.poll();
            let lost = result.is_none() && job.is_lost();
            if result.is_some() || lost {
                self.perceiving = None;
            }
            let current = self
                .doc
                .as_ref()
                .is_some_and(|d| d.generation == generation);
            match result {
                // Built for a scene no longer open: drop it.
                Some(_) if !current => {}
                Some(Ok(p)) => {
                    if let Some(doc) = &mut self.doc {
                        doc.loaded.perception = p;
                        self.perception_counter += 1;
                    }
                    self.failed_perception = None;
                    if self.run_after_perceive {
                        self.run_after_perceive = false;
                        self.run_solver(ctx);
                    } else {
                        self.measure_solution(ctx);
                    }
                }
                Some(Err(e)) => {
                    self.run_after_perceive = false;
                    self.failed_perception = Some(self.settings.clone());
                    self.error(e);
                }
                None if lost => {
                    self.run_after_perceive = false;
                    self.failed_perception = Some(self.settings.clone());
                    self.error(
                        "building perception stopped unexpectedly (a bug: please report it)",
                    );
                }
                None => {}
            }
        }
        self.poll_solver(ctx);
        if let Some((job, version)) = &self.measuring {
            let version = *version;
            if let Some(m) = job.poll() {
                self.measuring = None;
                if let Some(doc) = &mut self.doc {
                    if doc.clip_version == version {
                        if let Some(s) = &mut doc.solution {
                            s.measures = Some(m);
                        }
                    }
                }
            } else if job.is_lost() {
                self.measuring = None;
                self.error("measuring the solution stopped unexpectedly (a bug: please report it)");
            }
        }
        if let Some(job) = &self.exporting {
            if let Some(result) = job.poll() {
                self.exporting = None;
                match result {
                    Ok(p) => self.info(format!("exported {}", p.display())),
                    Err(e) => self.error(e),
                }
            } else if job.is_lost() {
                self.exporting = None;
                self.error("the export stopped unexpectedly (a bug: please report it)");
            }
        }
        if let Some(job) = &self.dialog {
            if let Some(answer) = job.poll() {
                self.dialog = None;
                files::apply_dialog(self, answer, ctx);
            } else if job.is_lost() {
                self.dialog = None;
                self.error("the file dialog could not open");
            }
        }
    }

    fn adopt(&mut self, loaded: Loaded) {
        let frames = loaded.scene.copy.frame_count();
        let fps = loaded.scene.copy.fps;
        let name = super::viewport::short_name;
        self.info(format!(
            "loaded {} ({} frames at {:.0} fps): {} onto {}",
            name(loaded.spec.motion.as_ref().unwrap_or(&loaded.spec.source)),
            frames,
            fps,
            name(&loaded.spec.source),
            name(&loaded.spec.target)
        ));
        self.maps = loaded.maps.clone();
        self.map_edit = [None, None];
        self.stop_solver();
        self.solver = None;
        self.measuring = None;
        let version = self.doc.as_ref().map_or(0, |d| d.clip_version + 1);
        let generation = self.doc.as_ref().map_or(0, |d| d.generation + 1);
        // Work started for the previous scene no longer applies.
        self.perceiving = None;
        self.run_after_perceive = false;
        self.failed_perception = None;
        let session = self.pending_session.take();
        if session.is_none() {
            // Both bodies fit under the linked camera: frame the taller.
            let s = &loaded.scene;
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
            for cam in &mut self.cameras {
                cam.frame(lo, hi);
            }
        }
        self.playback.set_clip(frames, fps);
        if let Some(f) = self.pending_frame.take() {
            self.playback.frame = f.min(frames.saturating_sub(1));
        }
        // A new scene has no solution yet.
        self.target_show = TargetShow::Copy;
        if let Some(s) = session {
            self.undo.reset(s.settings.clone());
            self.settings = s.settings;
            self.overlays = s.overlays;
            self.cameras = s.cameras;
            self.link_cameras = s.link_cameras;
            self.playback.frame = s.frame.min(frames.saturating_sub(1));
            self.playback.speed = s.speed;
            self.playback.looping = s.looping;
            self.selected_bone = s.selected_bone;
        }
        let s = &loaded.scene;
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

    fn poll_solver(&mut self, ctx: &egui::Context) {
        let Some(run) = &mut self.solver else { return };
        let Some(doc) = &mut self.doc else {
            self.solver = None;
            return;
        };
        let mut done = None;
        let mut snapshot = None;
        while let Some(p) = run.job.try_recv() {
            match p {
                Progress::Iteration {
                    iteration,
                    total,
                    terms,
                    elapsed_s,
                } => {
                    let it = run.iteration_offset + iteration;
                    doc.history.push(LossPoint {
                        iteration: it,
                        total,
                        terms,
                    });
                    run.last = Some((it, total, elapsed_s));
                }
                Progress::Snapshot { iteration, x } => snapshot = Some((iteration, x)),
                Progress::Done(result) => done = Some(result),
            }
        }
        // A thread that ended without its `Done` panicked.
        let lost = done.is_none() && run.job.is_finished() && {
            while let Some(p) = run.job.try_recv() {
                if let Progress::Done(result) = p {
                    done = Some(result);
                }
            }
            done.is_none()
        };
        if lost {
            self.solver = None;
            self.error("the solver stopped unexpectedly (a bug: please report it)");
            return;
        }
        let prepared = run.prepared.clone();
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
            });
            doc.clip_version += 1;
        }
        if finished {
            self.solver = None;
            self.measure_solution(ctx);
        } else {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
    }

    /// Measure the current solution in the background.
    fn measure_solution(&mut self, ctx: &egui::Context) {
        let Some(doc) = &self.doc else { return };
        let Some(sol) = &doc.solution else { return };
        let scene = doc.loaded.scene.clone();
        let prepared = doc.perception().prepared.clone();
        let clip = sol.clip.clone();
        let parts = doc.loaded.target_parts.clone();
        let wake = ctx.clone();
        self.measuring = Some((
            Job::spawn(
                "measuring the solution",
                move || wake.request_repaint(),
                move || tangent_core::retarget::run::measure_clip(&scene, &prepared, &parts, &clip),
            ),
            doc.clip_version,
        ));
    }

    /// The frames both views draw: when the frame, the clip, the layers or the perception
    /// changed, build them on a job; the views keep the last finished ones meanwhile.
    pub fn update_frames(&mut self, ctx: &egui::Context) {
        if let Some((job, key)) = &self.frame_job {
            match job.poll() {
                Some((a, b)) => {
                    self.frame_key = Some(*key);
                    self.source_frame = a;
                    self.target_frame = b;
                    self.frame_job = None;
                }
                None if job.is_lost() => {
                    // Do not rebuild the same frame again and again: keep its key.
                    self.frame_key = Some(*key);
                    self.frame_job = None;
                    self.error("drawing this frame failed (a bug: please report it)");
                    return;
                }
                None => return,
            }
        }
        let Some(doc) = &self.doc else { return };
        let layers = Layers {
            heatmap: self.overlays.heatmap,
            penetration: self.overlays.penetration,
        };
        let key = FrameKey {
            frame: self.playback.frame,
            clip_version: doc.clip_version,
            show: self.target_show,
            layers,
            perception: self.perception_counter,
        };
        if self.frame_key == Some(key) {
            return;
        }
        let l = &doc.loaded;
        let p = doc.perception();
        let inputs = FrameInputs {
            scene: l.scene.clone(),
            prepared: p.prepared.clone(),
            spreads: [p.source_spread.clone(), p.target_spread.clone()],
            parts: [l.source_parts.clone(), l.target_parts.clone()],
            contact_radii: [p.source_contact_radius, p.target_contact_radius],
            solved: match (&doc.solution, self.target_show) {
                (Some(s), TargetShow::Solved) => Some(s.clip.clone()),
                _ => None,
            },
            layers,
            frame: self.playback.frame,
        };
        let wake = ctx.clone();
        self.frame_job = Some((
            Job::spawn(
                "frame",
                move || wake.request_repaint(),
                move || inputs.build(),
            ),
            key,
        ));
    }

    /// Keyboard shortcuts and dropped files.
    fn handle_input(&mut self, ctx: &egui::Context) {
        let typing = ctx.egui_wants_keyboard_input();
        let (space, left, right, undo, redo, home, end, dropped) = ctx.input_mut(|i| {
            use egui::{Key, KeyboardShortcut, Modifiers};
            // A text field being edited keeps its own undo.
            let redo = !typing
                && (i.consume_shortcut(&KeyboardShortcut::new(
                    Modifiers::COMMAND | Modifiers::SHIFT,
                    Key::Z,
                )) || i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Y)));
            let undo =
                !typing && i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z));
            (
                !typing && i.key_pressed(Key::Space),
                !typing && i.key_pressed(Key::ArrowLeft),
                !typing && i.key_pressed(Key::ArrowRight),
                undo,
                redo,
                !typing && i.key_pressed(Key::Home),
                !typing && i.key_pressed(Key::End),
                i.raw
                    .dropped_files
                    .iter()
                    .map(|f| f.path().to_path_buf())
                    .collect::<Vec<_>>(),
            )
        });
        if space {
            self.playback.playing = !self.playback.playing;
        }
        if left {
            self.playback.step(-1);
        }
        if right {
            self.playback.step(1);
        }
        if home {
            self.playback.frame = 0;
        }
        if end {
            self.playback.frame = self.playback.frames.saturating_sub(1);
        }
        if undo {
            self.undo_settings();
        }
        if redo {
            self.redo_settings();
        }
        if !dropped.is_empty() {
            self.open_files(&dropped, ctx);
        }
    }

    pub fn undo_settings(&mut self) {
        if let Some(s) = self.undo.undo() {
            self.settings = s;
        }
    }

    pub fn redo_settings(&mut self) {
        if let Some(s) = self.undo.redo() {
            self.settings = s;
        }
    }

    /// After the frame: record an undo step when the user let go, and rebuild perception when
    /// a perception setting changed.
    fn commit_settings(&mut self, ctx: &egui::Context) {
        let interacting = ctx.input(|i| i.pointer.any_down()) || ctx.dragged_id().is_some();
        if interacting {
            return;
        }
        self.undo.observe(&self.settings, false);
        let Some(doc) = &self.doc else { return };
        let failed_before = self.failed_perception.as_ref() == Some(&self.settings);
        if self.perceiving.is_none()
            && self.loading.is_none()
            && !failed_before
            && needs_rebuild(&doc.perception().settings, &self.settings)
        {
            self.start_perceive(ctx);
        }
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let mut work: Vec<String> = Vec::new();
            if let Some(j) = &self.loading {
                work.push(if self.opts.hide_timings {
                    j.label.clone()
                } else {
                    format!("{} ({:.0} s)", j.label, j.started.elapsed().as_secs_f32())
                });
            }
            if let Some(j) = &self.perceiving {
                work.push(j.0.label.clone());
            }
            if self.measuring.is_some() {
                work.push("measuring".into());
            }
            if let Some(j) = &self.exporting {
                work.push(j.label.clone());
            }
            if !work.is_empty() {
                ui.spinner();
                ui.label(work.join(" · "));
                ui.separator();
            }
            if let Some(m) = self.messages.last() {
                let text = egui::RichText::new(&m.text);
                if m.error {
                    ui.colored_label(ui.visuals().error_fg_color, text)
                        .on_hover_text("click to dismiss");
                } else {
                    ui.label(text);
                }
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if let (Some(ms), false) = (self.frame_cpu_ms.last(), self.opts.hide_timings) {
                    ui.weak(format!("UI {ms:.1} ms"));
                }
                if let (Some(gpu), false) = (&self.gpu, self.opts.hide_timings) {
                    ui.weak(gpu.adapter_name());
                }
            });
        });
    }
}

impl eframe::App for TangentApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let started = thread_cpu_s();
        // The UI thread's CPU from one frame's start to the next: App::ui, egui's tessellation,
        // painting and presenting (waiting for vsync costs no CPU).
        if let (Some(prev), true) = (self.last_frame_start_cpu, self.solver.is_some()) {
            push_capped(
                &mut self.ui_thread_solving_ms,
                ((started - prev) * 1000.0) as f32,
            );
        }
        self.last_frame_start_cpu = Some(started);
        let ctx = ui.ctx().clone();
        if let Some(cpu) = frame.info().cpu_usage {
            push_capped(&mut self.frame_cpu_ms, cpu * 1000.0);
            if self.solver.is_some() {
                push_capped(&mut self.frame_cpu_solving_ms, cpu * 1000.0);
            }
        }
        self.poll(&ctx);
        self.handle_input(&ctx);
        if self.playback.advance(ctx.input(|i| i.stable_dt)) {
            ctx.request_repaint();
        }
        self.update_frames(&ctx);

        egui::Panel::top("menu").show(ui, |ui| files::menu_bar(self, ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::bottom("timeline")
            .resizable(true)
            .default_size(180.0)
            .show(ui, |ui| super::timeline::ui(self, ui));
        egui::Panel::left("solver")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| super::solver_panel::ui(self, ui))
            });
        if self.show_maps {
            super::maps_panel::window(self, &ctx);
        }
        egui::CentralPanel::default().show(ui, |ui| super::viewport::ui(self, ui));

        self.commit_settings(&ctx);
        if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        self.script(&ctx);
        let ms = ((thread_cpu_s() - started) * 1000.0) as f32;
        if self.solver.is_some() {
            push_capped(&mut self.app_ui_solving_ms, ms);
        }
    }
}
