//! The solver on the built-in scene (no ../shared needed): it lowers the objective and the
//! measures it is for, is deterministic, never blocks its caller and stops when asked.

use std::time::{Duration, Instant};
use tangent_core::retarget::problem::{apply_solution, build_problem, Prepared, RetargetSettings};
use tangent_core::retarget::run::measure;
use tangent_core::retarget::scene::Scene;
use tangent_core::retarget::solver::{solve, Progress, SolverJob};

/// The solves here take both cores; one at a time keeps the cancel-latency test fair.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

fn scene(motion: &str, target: &str) -> Scene {
    tangent_testkit::builtin_scene(motion, target)
}

fn short(mut s: Scene, frames: usize) -> Scene {
    // Keep the frames around the contact hold so the test is quick.
    let n = s.copy.frame_count();
    let start = (n / 2).saturating_sub(frames / 2);
    let cut = |c: &tangent_core::rig::Clip| {
        let mut c = c.clone();
        let j = c.joint_count;
        c.rotations = c.rotations[start * j..(start + frames) * j].to_vec();
        c.translations = c.translations[start * j..(start + frames) * j].to_vec();
        c
    };
    s.copy = cut(&s.copy);
    s.source_clip = cut(&s.source_clip);
    s
}

/// Hands on hips onto the heavy body, 20 frames around the hold: the scene, the default
/// settings, its problem and the copy's variables (all zeros).
fn hips_on_heavy() -> (Scene, RetargetSettings, Prepared, Vec<f64>) {
    let s = short(scene("builtin:hips", "builtin:heavy"), 20);
    let settings = RetargetSettings::default();
    let prepared = build_problem(&s, &settings).unwrap();
    let x0 = vec![0.0; prepared.problem.variable_count()];
    (s, settings, prepared, x0)
}

#[test]
fn solving_hands_on_hips_for_the_heavy_body_removes_penetration_and_keeps_contact() {
    let _serial = serial();
    let (s, settings, prepared, x0) = hips_on_heavy();
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut totals = Vec::new();
    let result = solve(
        &prepared.problem,
        &settings.weights,
        &x0,
        &settings.solve,
        &cancel,
        |p| {
            if let Progress::Iteration { total, .. } = p {
                totals.push(total);
            }
        },
    );
    assert!(
        result.total < 0.5 * result.initial,
        "objective {} → {}",
        result.initial,
        result.total
    );
    // The start's value is the objective at x0 (the minimiser's first evaluation, not one of
    // its own).
    let mut ws = tangent_core::retarget::objective::Workspace::new(&prepared.problem);
    let mut g = vec![0.0; x0.len()];
    let at_start = prepared
        .problem
        .evaluate(&settings.weights, &x0, &mut g, &mut ws)
        .0;
    assert_eq!(result.initial, at_start);
    assert!(
        totals.windows(2).all(|w| w[1] <= w[0] + 1e-12),
        "objective rose: {totals:?}"
    );
    let clip = apply_solution(&prepared.problem, &s.copy, &result.x);
    let r = measure(&s, &prepared, Some(&clip));
    let (copy, solved) = (&r.copy, r.solved.as_ref().unwrap());
    assert!(
        copy.penetration_pct > 5.0,
        "the copy sinks the hands into the heavy hips: {}",
        copy.penetration_pct
    );
    assert!(
        solved.penetration_pct < 0.3 * copy.penetration_pct,
        "penetration {} → {}",
        copy.penetration_pct,
        solved.penetration_pct
    );
    // The copy's hands are inside the hips, which the contact error does not punish (it
    // counts pairs drifting apart). Kept contact: a mean squared drift below 0.1 (about a
    // third of an arm radius, 8 mm here), where the copy is at 0.05.
    let (cc, cs) = (copy.contact_error.unwrap(), solved.contact_error.unwrap());
    assert!(cs < 0.1, "contact kept: copy {cc}, solved {cs}");
    assert!(solved.pose_change_deg.unwrap() < 10.0);
}

#[test]
fn the_same_input_gives_the_same_solution() {
    let _serial = serial();
    let s = short(scene("builtin:clap", "builtin:child"), 12);
    let mut settings = RetargetSettings::default();
    settings.solve.iterations = 15;
    let prepared = build_problem(&s, &settings).unwrap();
    let x0 = vec![0.0; prepared.problem.variable_count()];
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let a = solve(
        &prepared.problem,
        &settings.weights,
        &x0,
        &settings.solve,
        &cancel,
        |_| {},
    );
    let b = solve(
        &prepared.problem,
        &settings.weights,
        &x0,
        &settings.solve,
        &cancel,
        |_| {},
    );
    assert_eq!(a.x, b.x);
    assert_eq!(a.iterations, b.iterations);
}

#[test]
fn a_job_reports_progress_without_blocking_and_cancels_within_50_ms() {
    let _serial = serial();
    let s = scene("builtin:cross", "builtin:heavy");
    let mut settings = RetargetSettings::default();
    settings.solve.iterations = 10_000;
    settings.solve.tolerance = 0.0;
    settings.solve.snapshot_every = 2;
    let prepared = build_problem(&s, &settings).unwrap();
    let x0 = vec![0.0; prepared.problem.variable_count()];
    let start = Instant::now();
    let job = SolverJob::start(
        prepared.problem.clone(),
        settings.weights,
        x0,
        settings.solve,
    )
    .expect("the solver's thread starts");
    assert!(start.elapsed() < Duration::from_millis(50), "start blocked");
    // Wait for a few iterations and a snapshot.
    let (mut iterations, mut snapshot) = (0, false);
    while iterations < 3 || !snapshot {
        match job.try_recv() {
            Some(Progress::Iteration { iteration, .. }) => iterations = iteration,
            Some(Progress::Snapshot { .. }) => snapshot = true,
            Some(Progress::Done(_)) => panic!("finished early"),
            None => std::thread::sleep(Duration::from_millis(1)),
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
    }
    let asked = Instant::now();
    job.cancel();
    let result = job.wait(|_| {}).expect("a result");
    let waited = asked.elapsed();
    assert_eq!(result.stop, tangent_core::retarget::lbfgs::Stop::Cancelled);
    // One objective evaluation of this 151-frame problem bounds the delay.
    assert!(waited < Duration::from_millis(50), "cancel took {waited:?}");
    // A cancel after the first evaluation keeps its value as the start's.
    let p = &prepared.problem;
    let mut ws = tangent_core::retarget::objective::Workspace::new(p);
    let x0 = vec![0.0; p.variable_count()];
    let mut g = vec![0.0; x0.len()];
    assert_eq!(
        result.initial,
        p.evaluate(&settings.weights, &x0, &mut g, &mut ws).0
    );
}

/// A cancel that comes during the first evaluation leaves the start unevaluated: the result
/// is the start itself, with its value NaN, not an evaluation run after the cancel (on a
/// long whole clip that evaluation alone would take longer than a cancel may).
#[test]
fn a_cancel_during_the_first_evaluation_evaluates_nothing_after_it() {
    let _serial = serial();
    let (_, settings, prepared, x0) = hips_on_heavy();
    // Set before the solve: its first evaluation stops at the first frame it reaches.
    let cancel = std::sync::atomic::AtomicBool::new(true);
    let mut events = 0;
    let result = solve(
        &prepared.problem,
        &settings.weights,
        &x0,
        &settings.solve,
        &cancel,
        |_| events += 1,
    );
    assert_eq!(result.stop, tangent_core::retarget::lbfgs::Stop::Cancelled);
    assert_eq!((result.iterations, events), (0, 0));
    assert_eq!(result.x, x0);
    assert!(
        result.initial.is_nan() && result.total.is_nan(),
        "{result:?}"
    );
    assert!(result.terms.iter().all(|(_, v)| v.is_nan()));
}

#[test]
fn settings_round_trip_as_a_preset_and_bad_presets_name_the_file() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let mut s = RetargetSettings::default();
    s.weights.penetration = 321.0;
    s.perception.pairs.targets_per_part = 7;
    s.solve.iterations = 12;
    for name in ["preset.ron", "preset.json"] {
        let p = dir.path().join(name);
        s.save(&p).unwrap();
        assert_eq!(RetargetSettings::load(&p).unwrap(), s, "{name}");
    }
    // A partial preset keeps the defaults for what it leaves out.
    let p = dir.path().join("partial.ron");
    std::fs::write(&p, "(weights: (dmi: 2.0))").unwrap();
    let l = RetargetSettings::load(&p).unwrap();
    assert_eq!(l.weights.dmi, 2.0);
    assert_eq!(
        l.weights.penetration,
        RetargetSettings::default().weights.penetration
    );
    let bad = dir.path().join("bad.ron");
    std::fs::write(&bad, "(weights: (dmi: \"lots\"))").unwrap();
    let e = RetargetSettings::load(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.ron") && e.contains("bad settings"), "{e}");
}

#[test]
fn the_dumped_problem_holds_what_it_documents() {
    let _serial = serial();
    let s = short(scene("builtin:clap", "builtin:heavy"), 5);
    let settings = RetargetSettings::default();
    let prepared = build_problem(&s, &settings).unwrap();
    let json = tangent_core::retarget::dump::problem_json(&prepared.problem, &settings).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let p = &prepared.problem;
    assert_eq!(v["format"], "tangent-problem");
    assert_eq!(v["frames"], 5);
    assert_eq!(v["parents"].as_array().unwrap().len(), p.rig.joint_count());
    assert_eq!(
        v["copy_rotations"].as_array().unwrap().len(),
        5 * p.rig.joint_count()
    );
    assert_eq!(v["pairs"].as_array().unwrap().len(), p.pairs.len());
    for field in [
        "source_units",
        "source_lengths",
        "source_contact",
        "source_behind",
    ] {
        assert_eq!(
            v[field].as_array().map(|a| a.len()),
            Some(5 * p.pairs.len()),
            "{field}"
        );
    }
    assert_eq!(v["version"], 2);
    assert_eq!(v["sensors"].as_array().unwrap().len(), p.sensors.len());
    assert_eq!(v["settings"]["weights"]["dmi"], settings.weights.dmi);
    // The hand probes and the optimiser's constants, so a peer minimises the same function
    // the same way.
    assert_eq!(v["probes"].as_array().unwrap().len(), p.probes.len());
    assert!(!p.probes.is_empty());
    assert_eq!(
        v["probe_observers"].as_array().unwrap().len(),
        p.probe_observers.len()
    );
    assert_eq!(
        v["probe_weight"],
        tangent_core::retarget::objective::PROBE_WEIGHT
    );
    let o = &v["optimiser"];
    assert_eq!(o["method"], "lbfgs-armijo");
    assert_eq!(o["memory"], settings.solve.memory);
    assert_eq!(o["coarse_step"], settings.solve.coarse_step);
    assert_eq!(
        o["coarse_min_frames"],
        tangent_core::retarget::coarse::MIN_COARSE_FRAMES
    );
    assert_eq!(o["armijo_c1"], tangent_core::retarget::lbfgs::ARMIJO_C1);
    assert_eq!(o["halvings"], tangent_core::retarget::lbfgs::HALVINGS);
    assert_eq!(
        o["stall_iterations"],
        tangent_core::retarget::lbfgs::STALL_ITERATIONS
    );
    assert_eq!(o["precondition_every"], settings.solve.precondition_every);
    assert_eq!(
        o["gradient_tolerance"],
        tangent_core::retarget::solver::GRADIENT_TOLERANCE
    );
    assert_eq!(v["trust_radius"], settings.trust_deg.to_radians());
    assert_eq!(
        v["foot_heights"].as_array().unwrap().len(),
        5 * p.feet.len()
    );
}
