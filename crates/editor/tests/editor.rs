//! The editor, driven headless with egui_kittest and rendered with wgpu (lavapipe or llvmpipe
//! in CI): open on the built-in scene, toggle every overlay, run the solver to the end, check
//! the measures shown, export and validate, and compare snapshots of the main states.

use tangent_testkit as common;

use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use std::time::{Duration, Instant};
use tangent_editor::session::TargetShow;
use tangent_editor::{AppOptions, TangentApp};

/// Whether a wgpu adapter exists; without one the test is skipped, except in CI.
fn have_gpu() -> bool {
    tangent_testkit::gpu_context().is_some()
}

fn editor() -> Harness<'static, TangentApp> {
    let opts = AppOptions {
        config_dir: None,
        hide_timings: true,
        ..Default::default()
    };
    Harness::builder()
        .with_size([1280.0, 720.0])
        .wgpu()
        .build_eframe(move |cc| TangentApp::new(cc, opts, &[]))
}

/// The editor with the built-in scene loaded, or `None` (skipped) without a wgpu adapter.
fn opened() -> Option<Harness<'static, TangentApp>> {
    if !have_gpu() {
        return None;
    }
    let mut h = editor();
    step_until(&mut h, "the built-in scene", 300, |a| {
        a.doc.is_some() && !a.busy()
    });
    Some(h)
}

/// Step the UI until `done` holds (background work runs on its own threads meanwhile).
fn step_until(
    h: &mut Harness<'_, TangentApp>,
    what: &str,
    limit_s: u64,
    done: impl Fn(&TangentApp) -> bool,
) {
    let t0 = Instant::now();
    while !done(h.state()) {
        assert!(
            t0.elapsed() < Duration::from_secs(limit_s),
            "timed out after {limit_s} s waiting for {what}; messages: {:?}",
            h.state()
                .messages
                .iter()
                .map(|m| &m.text)
                .collect::<Vec<_>>()
        );
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    // A few more frames so the views show the new state.
    for _ in 0..3 {
        h.step();
    }
}

/// A few frames, then until the displayed frames are built.
fn settle(h: &mut Harness<'_, TangentApp>) {
    h.run_steps(2);
    step_until(h, "the displayed frame", 60, |a| !a.busy());
}

/// Pixels that differ by more than a little between two renders.
fn changed_pixels(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| {
            p.0.iter()
                .zip(q.0)
                .any(|(x, y)| (*x as i32 - y as i32).abs() > 8)
        })
        .count()
}

/// How many undo steps the app holds (undoing them all, then redoing them all).
fn undo_depth(app: &mut TangentApp) -> usize {
    let mut n = 0;
    while app.undo.undo().is_some() {
        n += 1;
    }
    while app.undo.redo().is_some() {}
    n
}

/// A file dropped on the window.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

fn snapshot_options() -> SnapshotOptions {
    // Software rasterisers agree to the bit on one Mesa version; allow a little for others.
    SnapshotOptions::new()
        .threshold(1.0)
        .max_failed_pixels(2000)
}

#[test]
fn the_editor_opens_runs_and_exports() {
    let Some(mut h) = opened() else { return };
    assert!(h.state().gpu.is_some(), "the views have a wgpu device");
    assert!(
        !h.state().messages.iter().any(|m| m.error),
        "no errors on opening: {:?}",
        h.state()
            .messages
            .iter()
            .map(|m| &m.text)
            .collect::<Vec<_>>()
    );
    let copy = h.state().copy_measures().unwrap().clone();
    // The copy's measures are on screen.
    h.get_by_label(&format!("{:.2}%", copy.penetration_pct));
    let mut snapshots = egui_kittest::SnapshotResults::new();
    snapshots.add(h.try_snapshot_options("editor_open", &snapshot_options()));

    // Every overlay toggles from its checkbox, and (but for Pairs, which needs a sensor under
    // the pointer) changes what the views show. At frame 37 the palms touch and the copy's
    // hands are inside each other, so the heatmap and the penetration red both show.
    h.state_mut().playback.frame = 37;
    settle(&mut h);
    type Get = fn(&TangentApp) -> bool;
    let toggles: [(&str, Get, bool); 7] = [
        ("Skeleton", |a| a.overlays.skeleton, true),
        ("Sensors", |a| a.overlays.sensors, true),
        ("Rays", |a| a.overlays.rays, true),
        ("Pairs", |a| a.overlays.pairs, false),
        ("Contact heatmap", |a| a.overlays.heatmap, true),
        ("Penetrating vertices", |a| a.overlays.penetration, true),
        ("Grid", |a| a.overlays.grid, true),
    ];
    for (label, get, visible) in toggles {
        let before = get(h.state());
        let picture = h.render().unwrap();
        h.get_by_label(label).click();
        settle(&mut h);
        assert_ne!(get(h.state()), before, "{label} did not toggle");
        if visible {
            let changed = changed_pixels(&picture, &h.render().unwrap());
            assert!(changed > 200, "{label}: only {changed} pixels changed");
        }
        h.get_by_label(label).click();
        settle(&mut h);
        assert_eq!(get(h.state()), before, "{label} did not toggle back");
    }
    h.state_mut().playback.frame = 0;
    settle(&mut h);
    h.get_by_label("See-through").click();
    h.run_steps(2);
    assert_eq!(
        h.state().overlays.mesh,
        tangent_editor::overlays::MeshStyle::SeeThrough
    );
    h.get_by_label("Solid").click();
    // Sensors and rays on for the solved snapshot.
    h.get_by_label("Sensors").click();
    h.get_by_label("Rays").click();
    h.run_steps(2);

    // Run to the end (few iterations: the test build is not optimised).
    h.state_mut().settings.solve.iterations = 12;
    h.get_by_label("Run").click();
    h.run_steps(2);
    assert!(h.state().solver.is_some(), "Run started the solver");
    step_until(&mut h, "the solve and its measures", 600, |a| {
        !a.busy() && a.solved_measures().is_some()
    });
    let app = h.state();
    let solved = app.solved_measures().unwrap().clone();
    let sol = app.doc.as_ref().unwrap().solution.as_ref().unwrap();
    let solved_frames = sol.clip.frame_count();
    let result = sol.result.as_ref().expect("the run finished");
    assert!(
        result.total < result.initial,
        "the loss fell: {} → {}",
        result.initial,
        result.total
    );
    assert!(
        solved.contact_error.unwrap() <= copy.contact_error.unwrap(),
        "contact error did not rise: copy {:?}, solved {:?}",
        copy.contact_error,
        solved.contact_error
    );
    assert!(
        solved.penetration_pct < copy.penetration_pct,
        "penetration fell: copy {} %, solved {} %",
        copy.penetration_pct,
        solved.penetration_pct
    );
    assert!(
        !app.doc.as_ref().unwrap().history.is_empty(),
        "the loss curve has points"
    );
    assert_eq!(app.target_show, TargetShow::Solved);
    // The solved measures are on screen.
    h.get_by_label(&format!("{:.2}%", solved.penetration_pct));
    snapshots.add(h.try_snapshot_options("editor_solved", &snapshot_options()));

    // Before/after switch.
    h.get_by_label("Copy (before)").click();
    h.run_steps(2);
    assert_eq!(h.state().target_show, TargetShow::Copy);
    h.get_by_label("Solved (after)").click();
    h.run_steps(2);

    // Export through the same exporter as the CLI, then validate and read it back.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("solved.glb");
    let ctx = h.ctx.clone();
    h.state_mut().export_to(out.clone(), &ctx);
    step_until(&mut h, "the export", 120, |a| a.exporting.is_none());
    assert!(
        h.state()
            .messages
            .last()
            .is_some_and(|m| !m.error && m.text.contains("exported")),
        "{:?}",
        h.state().messages.last()
    );
    common::run_validator(&out);
    let back = tangent_core::io::gltf_import::load_gltf(&out).expect("the export reads back");
    assert_eq!(back.clips.len(), 1);
    assert_eq!(back.clips[0].frame_count(), solved_frames);

    // Reset to copy drops the solution.
    h.get_by_label("Reset to copy").click();
    h.run_steps(2);
    assert!(h.state().doc.as_ref().unwrap().solution.is_none());
    snapshots.unwrap();
}

#[test]
fn settings_undo_as_whole_steps_and_a_bad_file_keeps_the_scene() {
    let Some(mut h) = opened() else { return };
    // Following the body brings a camera that looked away back over the hips.
    h.state_mut().cameras[0].target.x = 5.0;
    h.state_mut().overlays.follow = true;
    h.run_steps(2);
    assert!(
        h.state().cameras[0].target.x.abs() < 0.3,
        "{:?}",
        h.state().cameras[0].target
    );
    h.state_mut().overlays.follow = false;
    h.run_steps(1);

    // Two edits, each committed when no pointer is down.
    h.state_mut().settings.weights.contact = 3.0;
    h.run_steps(2);
    h.state_mut().settings.weights.contact = 4.0;
    h.run_steps(2);
    h.state_mut().undo_settings();
    assert_eq!(h.state().settings.weights.contact, 3.0);
    h.state_mut().undo_settings();
    assert_eq!(h.state().settings.weights.contact, 20.0);
    h.state_mut().redo_settings();
    assert_eq!(h.state().settings.weights.contact, 3.0);

    // A real drag of the DMI weight's slider, over several frames with the button held, is one
    // undo step.
    h.state_mut().settings = tangent_core::retarget::problem::RetargetSettings::default();
    h.run_steps(2);
    let steps_before = undo_depth(h.state_mut());
    let rect = h
        .get_by_role_and_label(egui::accesskit::Role::Slider, "DMI")
        .rect();
    let y = rect.center().y;
    let (x0, x1) = (
        rect.left() + 0.3 * rect.width(),
        rect.left() + 0.9 * rect.width(),
    );
    h.event(egui::Event::PointerMoved(egui::pos2(x0, y)));
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(x0, y),
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: Default::default(),
    });
    h.run_steps(2);
    let mut seen = Vec::new();
    for k in 1..=8 {
        let x = x0 + (x1 - x0) * k as f32 / 8.0;
        h.event(egui::Event::PointerMoved(egui::pos2(x, y)));
        h.run_steps(1);
        seen.push(h.state().settings.weights.dmi);
    }
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(x1, y),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Default::default(),
    });
    h.run_steps(3);
    let after = h.state().settings.weights.dmi;
    let distinct = {
        let mut v = seen.clone();
        v.dedup();
        v.len()
    };
    assert!(
        distinct >= 3,
        "the drag moved the weight through several values: {seen:?}"
    );
    assert_ne!(
        after, 5.0,
        "the drag changed the weight: {seen:?}, rect {rect:?}"
    );
    assert_eq!(
        undo_depth(h.state_mut()),
        steps_before + 1,
        "one drag, one step"
    );
    h.state_mut().undo_settings();
    assert_eq!(
        h.state().settings.weights.dmi,
        5.0,
        "one undo takes the whole drag back"
    );

    // A file that is not a body: an error in the window, the scene stays.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.glb");
    std::fs::write(&bad, b"not a glb at all").unwrap();
    let ctx = h.ctx.clone();
    h.state_mut().open_files(&[bad.clone()], &ctx);
    step_until(&mut h, "the failed load", 120, |a| a.loading.is_none());
    let app = h.state();
    let err = app
        .messages
        .iter()
        .rev()
        .find(|m| m.error)
        .expect("an error is shown");
    assert!(err.text.contains("broken.glb"), "{}", err.text);
    assert_eq!(
        app.doc.as_ref().unwrap().loaded.spec.target,
        std::path::PathBuf::from(tangent_core::io::builtin::DEFAULT_TARGET),
        "the previous scene stays"
    );
    let text = err.text.clone();
    h.get_by_label(&text);

    // A motion dropped on the window replaces the source's motion.
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped("builtin:squat".into())));
    h.run_steps(2);
    step_until(&mut h, "the dropped motion", 300, |a| {
        a.loading.is_none() && !a.busy()
    });
    assert_eq!(
        h.state().doc.as_ref().unwrap().loaded.spec.motion,
        Some(std::path::PathBuf::from("builtin:squat"))
    );
    // A file dialog's answer (as the Save session dialog would give it) goes through the same
    // path as the menus.
    let answered = dir.path().join("from_dialog.tangent.ron");
    tangent_editor::files::apply_dialog(
        h.state_mut(),
        tangent_editor::files::DialogAnswer::SaveSession(Some(answered.clone())),
        &ctx,
    );
    assert!(answered.is_file(), "the dialog's answer saved the session");

    // A session saves and loads back.
    let session = dir.path().join("s.tangent.ron");
    h.state_mut().settings.weights.dmi = 7.5;
    h.run_steps(2);
    h.state_mut().save_session(&session);
    h.state_mut().settings.weights.dmi = 1.0;
    h.state_mut().load_session(&session, &ctx);
    step_until(&mut h, "the session", 300, |a| a.doc.is_some() && !a.busy());
    assert_eq!(h.state().settings.weights.dmi, 7.5);
}

#[test]
fn a_bone_map_is_fixed_applied_saved_and_kept_by_a_session() {
    use tangent_core::rig::ProfileBone;
    let Some(mut h) = opened() else { return };
    h.state_mut().show_maps = true;
    h.run_steps(2);
    // The window lists every profile bone of both bodies, none flagged on the built-ins.
    assert!(h.query_by_label("! left_hand").is_none());
    h.snapshot_options("editor_bone_maps", &snapshot_options());
    // Unmap the target's left toe (as a technical artist fixing a wrong guess would change a
    // joint), and see it flagged.
    let toe_joint = h
        .state()
        .doc
        .as_ref()
        .unwrap()
        .loaded
        .scene
        .target_map
        .get(ProfileBone::LeftToe);
    assert!(toe_joint.is_some());
    h.state_mut().map_edit[1]
        .as_mut()
        .expect("the window holds an editable copy of the target's map")
        .set(ProfileBone::LeftToe, None);
    h.run_steps(2);
    h.get_by_label("! left_toe");
    h.get_by_label("Apply maps (reload the scene)").click();
    h.run_steps(2);
    step_until(&mut h, "the reload with the edited map", 300, |a| {
        a.loading.is_none() && !a.busy()
    });
    let map = h
        .state()
        .doc
        .as_ref()
        .unwrap()
        .loaded
        .scene
        .target_map
        .clone();
    assert_eq!(
        map.get(ProfileBone::LeftToe),
        None,
        "the scene uses the edited map"
    );

    // Saved, it reads back the same.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("heavy_map.ron");
    tangent_editor::maps_panel::save_map(
        h.state_mut(),
        tangent_editor::document::Side::Target,
        &file,
    );
    let target = h.state().doc.as_ref().unwrap().loaded.scene.target.clone();
    let back = tangent_core::io::bone_map_file::load_bone_map(&target.skeleton, &file).unwrap();
    assert_eq!(back.joints, map.joints);

    // A session keeps the edited map and the camera.
    h.state_mut().cameras[0].yaw = 1.25;
    h.state_mut().link_cameras = false;
    let session = dir.path().join("mapped.tangent.ron");
    h.state_mut().save_session(&session);
    let ctx = h.ctx.clone();
    h.state_mut().maps = Default::default();
    h.state_mut().cameras[0].yaw = 0.0;
    h.state_mut().load_session(&session, &ctx);
    step_until(&mut h, "the session", 300, |a| {
        a.loading.is_none() && !a.busy()
    });
    let app = h.state();
    assert_eq!(
        app.doc
            .as_ref()
            .unwrap()
            .loaded
            .scene
            .target_map
            .get(ProfileBone::LeftToe),
        None
    );
    assert_eq!(app.cameras[0].yaw, 1.25);
    assert!(!app.link_cameras);
}

#[test]
fn the_rest_reference_is_chosen_from_the_motion_menu_and_kept_by_a_session() {
    use tangent_core::rig::reference::ReferenceKind;
    use tangent_core::rig::RestChoice;
    let Some(mut h) = opened() else { return };
    // The measures table shows the copy's fidelity to the performer.
    h.get_by_label("Fidelity mean");
    h.get_by_label("Whole-body tilt");
    let kind = |a: &TangentApp| {
        a.doc
            .as_ref()
            .map(|d| d.loaded.scene.performance().reference.kind)
    };
    assert_eq!(kind(h.state()), Some(ReferenceKind::StandingRest));
    h.get_by_label("Motion").click();
    h.run_steps(2);
    h.get_by_label("This frame (0) is a T- or A-pose").click();
    h.run_steps(2);
    step_until(
        &mut h,
        "the reload with frame 0 as the reference",
        300,
        |a| a.loading.is_none() && !a.busy() && kind(a) == Some(ReferenceKind::Frame(0)),
    );
    assert_eq!(h.state().spec.rest, RestChoice::Frame(0));
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("rest.tangent.ron");
    h.state_mut().save_session(&session);
    h.state_mut().spec.rest = RestChoice::Auto;
    let ctx = h.ctx.clone();
    h.state_mut().load_session(&session, &ctx);
    step_until(&mut h, "the session", 300, |a| {
        a.loading.is_none() && !a.busy()
    });
    assert_eq!(h.state().spec.rest, RestChoice::Frame(0));
    assert_eq!(kind(h.state()), Some(ReferenceKind::Frame(0)));
}
