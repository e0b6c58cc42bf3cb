//! The open scene: what was loaded, the perception built on it for the current settings, and
//! the solution so far. Built off the UI thread by [`load`] and [`perceive`].

use super::error::EditorError;
use std::sync::Arc;
use tangent_core::perception::heatmap::SkinSpread;
use tangent_core::perception::measures::contact::arm_radius;
use tangent_core::perception::measures::penetration::ArmParts;
use tangent_core::retarget::do_no_harm::HarmReport;
use tangent_core::retarget::objective::TermValues;
use tangent_core::retarget::problem::{build_problem, Prepared, ProblemError, RetargetSettings};
use tangent_core::retarget::report::Measures;
use tangent_core::retarget::run::{arm_parts, measure_with, Report};
use tangent_core::retarget::scene::{MapOverride, MapOverrides, Scene, SceneSpec};
use tangent_core::retarget::solver::SolveResult;
use tangent_core::rig::Clip;

/// The two sides of the editor; as an index, 0 and 1 (views, cameras, map drafts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Source = 0,
    Target = 1,
}

/// Perception and the problem for one set of settings, with the measures of source and copy.
pub struct Perception {
    pub prepared: Arc<Prepared>,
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

/// Whether going from settings `a` to `b` changes the problem (sensors, pairs, contact radius,
/// penetration range, foot plants, trust region), not just its weights or the solver's knobs.
pub fn needs_rebuild(a: &RetargetSettings, b: &RetargetSettings) -> bool {
    a.perception != b.perception
        || a.penetration_near_arm_radii != b.penetration_near_arm_radii
        || a.foot_plant_speed != b.foot_plant_speed
        || a.foot_plant_height != b.foot_plant_height
        // The problem holds the trust radius, and gives contacts up only with the term on.
        || a.trust_deg != b.trust_deg
        || a.trust_root_share != b.trust_root_share
        || (a.weights.trust > 0.0) != (b.weights.trust > 0.0)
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
    let prepared = build_problem(scene, settings)?;
    let report = measure_with(scene, &prepared, parts[0], parts[1], None);
    let diameters = settings.perception.contact_radius_arm_diameters;
    let source_spread = SkinSpread::new(&scene.source, &scene.source_map, &prepared.source_sensors);
    let target_spread = SkinSpread::new(&scene.target, &scene.target_map, &prepared.target_sensors);
    Ok(Perception {
        source_contact_radius: diameters * 2.0 * arm_radius(&scene.source, &scene.source_map),
        target_contact_radius: diameters * 2.0 * arm_radius(&scene.target, &scene.target_map),
        prepared: Arc::new(prepared),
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
}

/// One point of the loss curve.
#[derive(Clone, Copy, Debug)]
pub struct LossPoint {
    /// Iterations since the last reset.
    pub iteration: usize,
    pub total: f64,
    pub terms: TermValues,
}
