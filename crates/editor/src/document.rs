//! The open scene: what was loaded, the perception built on it for the current settings, and
//! the solution so far. Built off the UI thread by [`load`] and [`perceive`].

use super::error::EditorError;
use std::sync::Arc;
use tangent_core::perception::heatmap::SkinSpread;
use tangent_core::perception::measures::contact::arm_radius;
use tangent_core::perception::measures::penetration::ArmParts;
use tangent_core::retarget::do_no_harm::CheckInput;
use tangent_core::retarget::do_no_harm::HarmReport;
use tangent_core::retarget::kinematics::Rig;
use tangent_core::retarget::objective::TermValues;
use tangent_core::retarget::problem::{
    apply_rig_solution, build_problem, perceive_streamed, solver_rigs, Perceived, Prepared,
    ProblemError, RetargetSettings, Seen,
};
use tangent_core::retarget::reach::GivenUp;
use tangent_core::retarget::report::Measures;
use tangent_core::retarget::run::{
    arm_parts, measure_clip, measure_clip_seen, measure_perceived, measure_with, Report,
};
use tangent_core::retarget::scene::{MapOverride, MapOverrides, Scene, SceneSpec};
use tangent_core::retarget::solver::SolveResult;
use tangent_core::rig::Clip;

/// The two sides of the editor; as an index, 0 and 1 (views, cameras, map drafts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Source = 0,
    Target = 1,
}

/// What a solve is built on: the whole clip's problem, or, for a take longer than
/// `windows.whole_up_to` frames, the sensors and pairs its windows share (each window builds
/// its own problem when it is solved: [`tangent_core::retarget::windows`]).
#[derive(Clone)]
pub enum Basis {
    Whole(Arc<Prepared>),
    Windows {
        perceived: Arc<Perceived>,
        /// The target's solver rig (how a solve's variables pose the copy).
        rig: Arc<Rig>,
    },
}

impl Basis {
    /// The sensors and pairs the views draw and the measures read.
    pub fn seen(&self) -> Seen<'_> {
        match self {
            Basis::Whole(p) => p.seen(),
            Basis::Windows { perceived, .. } => perceived.seen(),
        }
    }

    /// The whole clip's problem, unless the take is solved in windows.
    pub fn whole(&self) -> Option<&Arc<Prepared>> {
        match self {
            Basis::Whole(p) => Some(p),
            Basis::Windows { .. } => None,
        }
    }

    /// The target's solver rig.
    pub fn rig(&self) -> &Rig {
        match self {
            Basis::Whole(p) => &p.problem.rig,
            Basis::Windows { rig, .. } => rig,
        }
    }

    /// `x` (all frames' variables; zeros are the copy) applied to `copy`.
    pub fn apply(&self, copy: &Clip, x: &[f64]) -> Clip {
        apply_rig_solution(self.rig(), copy, x)
    }

    /// The solver's variables for a clip of `frames` frames.
    pub fn variable_count(&self, frames: usize) -> usize {
        frames * self.rig().vars_per_frame()
    }

    /// What the do-no-harm check measures a solve of this basis with.
    pub fn check_input(&self) -> CheckInput<'_> {
        match self {
            Basis::Whole(p) => CheckInput::of(p),
            Basis::Windows { perceived, rig } => CheckInput {
                rig,
                seen: perceived.seen(),
                source_posed: None,
                cancel: None,
            },
        }
    }

    /// The measures of one target motion `clip` (a long take's posed a chunk at a time).
    pub fn measure_clip(&self, scene: &Scene, target_parts: &ArmParts, clip: &Clip) -> Measures {
        match self {
            Basis::Whole(p) => measure_clip(scene, p, target_parts, clip),
            Basis::Windows { perceived, .. } => {
                measure_clip_seen(scene, perceived.seen(), None, target_parts, clip)
            }
        }
    }

    /// The contacts given up before the solve as out of the target's reach; a long take's are
    /// decided window by window, when it is solved.
    pub fn given_up(&self) -> Option<&GivenUp> {
        self.whole().map(|p| &p.given_up)
    }
}

/// Perception and the problem for one set of settings, with the measures of source and copy.
pub struct Perception {
    pub basis: Basis,
    /// The settings it was built with.
    pub settings: RetargetSettings,
    pub report: Report,
    pub source_spread: Arc<SkinSpread>,
    pub target_spread: Arc<SkinSpread>,
    /// Contact radius on each body (m): `contact_radius_arm_diameters` times that body's arm
    /// diameter.
    pub source_contact_radius: f32,
    pub target_contact_radius: f32,
}

/// A scene loaded from files, with its perception.
pub struct Loaded {
    pub spec: SceneSpec,
    pub maps: MapOverrides,
    pub scene: Arc<Scene>,
    pub source_parts: Arc<ArmParts>,
    pub target_parts: Arc<ArmParts>,
    pub perception: Perception,
}

/// Whether going from settings `a` to `b` on a clip of `frames` frames changes the problem
/// (sensors, pairs, contact radius, penetration range, foot plants, trust region, whole or in
/// windows), not just its weights or the solver's knobs.
pub fn needs_rebuild(a: &RetargetSettings, b: &RetargetSettings, frames: usize) -> bool {
    a.perception != b.perception
        || a.penetration_near_arm_radii != b.penetration_near_arm_radii
        || a.foot_plant_speed != b.foot_plant_speed
        || a.foot_plant_height != b.foot_plant_height
        // The problem holds the trust radius, and gives contacts up only with the term on.
        || a.trust_deg != b.trust_deg
        || a.trust_root_share != b.trust_root_share
        || (a.weights.trust > 0.0) != (b.weights.trust > 0.0)
        // Whether a take of `frames` frames is solved whole or in windows (the windows' size
        // and overlap are the run's, read when it starts).
        || a.windows.applies(frames) != b.windows.applies(frames)
}

/// Load the scene's files and build its perception (seconds on big bodies: run it off the UI
/// thread, in [`super::jobs::Jobs`]). Maps given by joint name come back resolved.
pub fn load(
    spec: SceneSpec,
    mut maps: MapOverrides,
    settings: RetargetSettings,
) -> Result<Loaded, EditorError> {
    let scene = Scene::load_with(&spec, &maps)?;
    let [source_parts, target_parts] = arm_parts(&scene);
    for (over, map) in [
        (&mut maps.source, &scene.source_map),
        (&mut maps.target, &scene.target_map),
    ] {
        if let Some(MapOverride::ByName(_)) = over {
            *over = Some(MapOverride::Map(Box::new(map.clone())));
        }
    }
    let perception = perceive(&scene, [&source_parts, &target_parts], &settings)?;
    Ok(Loaded {
        spec,
        maps,
        scene: Arc::new(scene),
        source_parts: Arc::new(source_parts),
        target_parts: Arc::new(target_parts),
        perception,
    })
}

/// Sensors, pairs, the problem and the measures of source and copy for `settings`; `parts`
/// are the scene's arm parts (source, target).
pub fn perceive(
    scene: &Scene,
    parts: [&ArmParts; 2],
    settings: &RetargetSettings,
) -> Result<Perception, ProblemError> {
    let (basis, report) = if settings.windows.applies(scene.copy.frame_count()) {
        // A long take: only what spans the clip, gathered a chunk of frames at a time.
        let perceived = perceive_streamed(
            scene,
            settings,
            settings.windows.frames,
            &std::sync::atomic::AtomicBool::new(false),
        )?;
        let (_, rig) = solver_rigs(scene)?;
        let report = measure_perceived(
            scene,
            perceived.seen(),
            None,
            &GivenUp::default(),
            parts,
            None,
        );
        let basis = Basis::Windows {
            perceived: Arc::new(perceived),
            rig: Arc::new(rig),
        };
        (basis, report)
    } else {
        let prepared = build_problem(scene, settings)?;
        let report = measure_with(scene, &prepared, parts[0], parts[1], None);
        (Basis::Whole(Arc::new(prepared)), report)
    };
    let diameters = settings.perception.contact_radius_arm_diameters;
    let seen = basis.seen();
    let source_spread = SkinSpread::new(&scene.source, &scene.source_map, seen.source_sensors);
    let target_spread = SkinSpread::new(&scene.target, &scene.target_map, seen.target_sensors);
    Ok(Perception {
        source_contact_radius: diameters * 2.0 * arm_radius(&scene.source, &scene.source_map),
        target_contact_radius: diameters * 2.0 * arm_radius(&scene.target, &scene.target_map),
        basis,
        settings: settings.clone(),
        report,
        source_spread: Arc::new(source_spread),
        target_spread: Arc::new(target_spread),
    })
}

/// The solver's current answer.
#[derive(Clone)]
pub struct Solution {
    /// The solver's variables (zeros: the copy).
    pub x: Vec<f64>,
    pub clip: Arc<Clip>,
    /// Iterations done so far, over all runs since the last reset.
    pub iterations: usize,
    /// Measures of `clip`, once measured (after a run ends).
    pub measures: Option<Measures>,
    pub result: Option<SolveResult>,
    /// What the do-no-harm check took back, once it ran (after a run ends).
    pub harm: Option<HarmReport>,
    /// A run's result still to be checked, with the settings that run used (a measuring job
    /// that replaces an interrupted one checks it then).
    pub check_with: Option<Box<RetargetSettings>>,
    /// A long take's contacts given up, decided window by window by its solve.
    pub given_up: Option<GivenUp>,
    /// The windows a long take was solved in (0: the whole clip as one problem).
    pub windows: usize,
}

/// One point of the loss curve.
#[derive(Clone, Copy, Debug)]
pub struct LossPoint {
    /// Iterations since the last reset.
    pub iteration: usize,
    pub total: f64,
    pub terms: TermValues,
}
