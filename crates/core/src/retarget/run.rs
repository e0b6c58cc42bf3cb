//! A whole retarget as one value: scene and settings in, clips and report out. The CLI, the
//! benchmarks and the editor call these.

use super::do_no_harm::HarmReport;
use super::problem::{
    apply_solution, build_problem, Prepared, ProblemError, RetargetSettings, Seen,
};
use super::reach::GivenUp;
use super::report::{contact_pairs, measure_source, measure_target, Measures, SourceSide};
use super::scene::{Facing, References, Scene, Ups};
use super::solver::{solve, Progress, SolveResult};
use crate::perception::measures::contact::arm_radius;
use crate::perception::measures::penetration::{ArmParts, PenetrationSettings};
use crate::rig::Clip;
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// The measures of source, copy and (when solved) the solution, with perception facts.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub frames: usize,
    pub fps: f32,
    pub sensors: SensorCounts,
    pub pairs: usize,
    pub contact_pairs: usize,
    pub source: Measures,
    pub copy: Measures,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solved: Option<Measures>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solve: Option<SolveResult>,
    /// The source contacts given up before the solve ([`super::reach`]).
    pub given_up: GivenUp,
    /// What the check after the solve took back ([`super::do_no_harm`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub do_no_harm: Option<HarmReport>,
    /// Which way the performer, the bodies and the copy face.
    pub facing: Facing,
    /// How far the performer and the bodies stand from the world's up.
    pub up: Ups,
    /// The reference pose each skeleton's rotations are measured from.
    pub references: References,
    /// What a user should know about this scene (odd skeletons, references).
    pub notes: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SensorCounts {
    pub total: usize,
    pub source_valid: usize,
    pub target_valid: usize,
}

/// The arm parts penetration is measured with, source and target (build them once per scene).
pub fn arm_parts(scene: &Scene) -> [ArmParts; 2] {
    let pen = PenetrationSettings::default();
    [
        ArmParts::new(&scene.source, &scene.source_map, &pen),
        ArmParts::new(&scene.target, &scene.target_map, &pen),
    ]
}

fn source_side<'a>(
    scene: &'a Scene,
    sensors: &'a crate::perception::SensorSet,
    posed: Option<&'a crate::perception::sensors::PosedSensors>,
) -> SourceSide<'a> {
    SourceSide {
        character: &scene.source,
        map: &scene.source_map,
        clip: &scene.source_clip,
        sensors,
        posed,
        radius: arm_radius(&scene.source, &scene.source_map),
        planted: SourceSide::planted_of(&scene.source, &scene.source_map, &scene.source_clip),
    }
}

/// The measures of one target motion `clip` of a prepared scene (the editor measures each
/// solution this way, without measuring source and copy again); `target_parts` from
/// [`arm_parts`].
pub fn measure_clip(
    scene: &Scene,
    prepared: &Prepared,
    target_parts: &ArmParts,
    clip: &Clip,
) -> Measures {
    measure_clip_seen(
        scene,
        prepared.seen(),
        Some(&prepared.source_posed),
        target_parts,
        clip,
    )
}

/// [`measure_clip`] from what spans the clip ([`Seen`]), the source's sensors posed a chunk at
/// a time unless `posed` holds them for the whole clip (a long take's).
pub fn measure_clip_seen(
    scene: &Scene,
    seen: Seen,
    posed: Option<&crate::perception::sensors::PosedSensors>,
    target_parts: &ArmParts,
    clip: &Clip,
) -> Measures {
    measure_target(
        &source_side(scene, seen.source_sensors, posed),
        &scene.target,
        &scene.target_map,
        target_parts,
        seen.target_sensors,
        clip,
        &scene.copy,
        &contact_pairs(seen.source_sensors, seen.pairs),
    )
    .with_fidelity(&scene.performance(), &scene.target_performance(clip))
}

/// Measure source and copy (and `solved`, when given) of a prepared scene.
pub fn measure(scene: &Scene, prepared: &Prepared, solved: Option<&Clip>) -> Report {
    let [source_parts, target_parts] = arm_parts(scene);
    measure_with(scene, prepared, &source_parts, &target_parts, solved)
}

/// [`measure`] with the arm parts already built ([`arm_parts`]).
pub fn measure_with(
    scene: &Scene,
    prepared: &Prepared,
    source_parts: &ArmParts,
    target_parts: &ArmParts,
    solved: Option<&Clip>,
) -> Report {
    measure_perceived(
        scene,
        prepared.seen(),
        Some(&prepared.source_posed),
        &prepared.given_up,
        [source_parts, target_parts],
        solved,
    )
}

/// The report of `scene` from what spans its clip ([`Seen`]): the source's sensors
/// posed through the whole clip when at hand (`posed`), else posed a chunk at a time, so a
/// long take is measured in bounded memory. `parts` are the source's and target's
/// [`ArmParts`].
pub fn measure_perceived(
    scene: &Scene,
    perceived: Seen,
    posed: Option<&crate::perception::sensors::PosedSensors>,
    given_up: &GivenUp,
    [source_parts, target_parts]: [&ArmParts; 2],
    solved: Option<&Clip>,
) -> Report {
    let src = source_side(scene, perceived.source_sensors, posed);
    let hand_pairs = contact_pairs(perceived.source_sensors, perceived.pairs);
    let performer = scene.performance();
    let target = |clip: &Clip| {
        measure_target(
            &src,
            &scene.target,
            &scene.target_map,
            target_parts,
            perceived.target_sensors,
            clip,
            &scene.copy,
            &hand_pairs,
        )
        .with_fidelity(&performer, &scene.target_performance(clip))
    };
    let mut source = measure_source(&src, source_parts);
    if scene.performer.is_some() {
        source = source.with_fidelity(&performer, &scene.source_performance());
    }
    Report {
        frames: scene.copy.frame_count(),
        fps: scene.copy.fps,
        sensors: SensorCounts {
            total: perceived.source_sensors.len(),
            source_valid: perceived.source_sensors.valid_count(),
            target_valid: perceived.target_sensors.valid_count(),
        },
        pairs: perceived.pairs.len(),
        contact_pairs: hand_pairs.len(),
        source,
        copy: target(&scene.copy),
        solved: solved.map(target),
        solve: None,
        do_no_harm: None,
        given_up: given_up.clone(),
        facing: scene.facing(),
        up: scene.ups(),
        references: scene.references(),
        notes: scene
            .notes
            .iter()
            .cloned()
            .chain(given_up.summary())
            .collect(),
    }
}

/// A solve's outcome: the clip to use, the optimiser's result, and what the check after it
/// ([`super::do_no_harm`]) took back.
#[derive(Clone, Debug)]
pub struct Solved {
    pub clip: Clip,
    /// The optimiser's result with its `x` replaced by the checked variables (the clip's);
    /// its `total` and `terms` are the optimiser's own end point, before the check.
    pub result: SolveResult,
    pub harm: HarmReport,
}

impl Solved {
    /// Put the solve and its check into `report` (measured on [`Solved::clip`]), with the
    /// check's summary among the notes.
    pub fn into_report(self, report: &mut Report) {
        if let Some(line) = self.harm.summary(report.frames) {
            report.notes.push(line);
        }
        report.solve = Some(self.result);
        report.do_no_harm = Some(self.harm);
    }
}

/// Prepare and solve from the copy; returns the prepared problem and the solve. `on_progress`
/// sees every event.
pub fn solve_scene(
    scene: &Scene,
    settings: &RetargetSettings,
    cancel: &AtomicBool,
    on_progress: impl FnMut(Progress),
) -> Result<(Prepared, Solved), ProblemError> {
    let prepared = build_problem(scene, settings)?;
    let solved = solve_prepared(scene, &prepared, settings, cancel, on_progress);
    Ok((prepared, solved))
}

/// Solve an already prepared problem from the copy, then check it against the copy and blend
/// back where it does harm (`settings.do_no_harm`).
pub fn solve_prepared(
    scene: &Scene,
    prepared: &Prepared,
    settings: &RetargetSettings,
    cancel: &AtomicBool,
    on_progress: impl FnMut(Progress),
) -> Solved {
    let t = std::time::Instant::now();
    let (x0, coarse_iterations) = start_of(scene, prepared, settings, cancel);
    let coarse_s = t.elapsed().as_secs_f64();
    let mut result = solve(
        &prepared.problem,
        &settings.weights,
        &x0,
        &settings.solve,
        cancel,
        on_progress,
    );
    result.coarse_iterations = coarse_iterations;
    result.seconds += coarse_s;
    let target_parts = ArmParts::new(
        &scene.target,
        &scene.target_map,
        &PenetrationSettings::default(),
    );
    let (x, harm) = check_harm(scene, prepared, &target_parts, &result.x, settings);
    result.x = x;
    Solved {
        clip: apply_solution(&prepared.problem, &scene.copy, &result.x),
        result,
        harm,
    }
}

/// Where the solve of `prepared` starts: the copy, or the coarse solve's answer
/// (`settings.solve.coarse_step`, [`super::coarse`]); and the coarse iterations taken.
pub fn start_of(
    scene: &Scene,
    prepared: &Prepared,
    settings: &RetargetSettings,
    cancel: &AtomicBool,
) -> (Vec<f64>, usize) {
    let n = prepared.problem.variable_count();
    match super::coarse::coarse_start(
        scene,
        prepared,
        settings,
        settings.solve.coarse_step,
        cancel,
    ) {
        Ok(Some((x, it))) if x.len() == n => (x, it),
        _ => (vec![0.0; n], 0),
    }
}

/// [`super::do_no_harm::check`] with the rule of `settings`: the variables to use and what was
/// taken back.
pub fn check_harm(
    scene: &Scene,
    prepared: &Prepared,
    target_parts: &ArmParts,
    x: &[f64],
    settings: &RetargetSettings,
) -> (Vec<f64>, HarmReport) {
    super::do_no_harm::check(scene, prepared, target_parts, x, &settings.do_no_harm)
}

/// A retarget's outcome: the clip to export, its report, and the seconds the solve and its
/// check took (wall time; a long take's windows run side by side).
pub struct Retargeted {
    pub clip: Clip,
    pub report: Report,
    pub solve_seconds: f64,
}

/// The whole job on `scene`: solve (whole, or in windows for a take longer than
/// `settings.windows.whole_up_to`), check, measure. `on_window` sees a long take's windows.
pub fn retarget(
    scene: &Scene,
    settings: &RetargetSettings,
    cancel: &AtomicBool,
    on_window: impl FnMut(super::windows::WindowEvent),
) -> Result<Retargeted, ProblemError> {
    if settings.windows.applies(scene.copy.frame_count()) {
        let t = std::time::Instant::now();
        let w = super::windows::solve_windows(scene, settings, cancel, on_window)?;
        let solve_seconds = t.elapsed().as_secs_f64();
        let report = super::windows::report_windows(scene, w);
        return Ok(Retargeted {
            clip: report.1,
            report: report.0,
            solve_seconds,
        });
    }
    let (prepared, solved) = solve_scene(scene, settings, cancel, |_| {})?;
    let mut report = measure(scene, &prepared, Some(&solved.clip));
    let solve_seconds = solved.result.seconds + solved.harm.seconds;
    let clip = solved.clip.clone();
    solved.into_report(&mut report);
    Ok(Retargeted {
        clip,
        report,
        solve_seconds,
    })
}
