//! The editor's window, driven headless with egui_kittest and rendered with wgpu (lavapipe or
//! llvmpipe in CI): open on the built-in scene, toggle every overlay from its checkbox, run
//! the solver from its button, check the measures shown, drag a slider, use the menus, and
//! compare snapshots of the main states. The state logic itself is tested without a GPU in
//! `commands.rs`.

use tangent_testkit as common;

use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use std::time::{Duration, Instant};
use tangent_core::io::conventions::Units;
use tangent_core::retarget::problem::RetargetSettings;
use tangent_editor::session::TargetShow;
use tangent_editor::{AppOptions, Command, TangentApp};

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
        a.state().doc().is_some() && !a.state().busy()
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
            messages(h.state())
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
    step_until(h, "the displayed frame", 60, |a| !a.state().busy());
}

fn messages(app: &TangentApp) -> Vec<String> {
    app.state().messages().iter().map(|m| m.text()).collect()
}

/// The settings with one change, as a command.
fn set(app: &TangentApp, change: impl FnOnce(&mut RetargetSettings)) -> Command {
    let mut s = app.state().settings().clone();
    change(&mut s);
    Command::SetSettings(Box::new(s))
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
    assert!(h.state().has_gpu(), "the views have a wgpu device");
    assert!(
        !h.state().state().messages().iter().any(|m| m.is_error()),
        "no errors on opening: {:?}",
        messages(h.state())
    );
    let copy = h.state().state().copy_measures().unwrap().clone();
    // The copy's measures are on screen.
    h.get_by_label(&format!("{:.2}%", copy.penetration_pct));
    let mut snapshots = egui_kittest::SnapshotResults::new();
    snapshots.add(h.try_snapshot_options("editor_open", &snapshot_options()));

    // Every overlay toggles from its checkbox, and (but for Pairs, which needs a sensor under
    // the pointer) changes what the views show. At frame 37 the palms touch and the copy's
    // hands are inside each other, so the heatmap and the penetration red both show.
    h.state_mut().push(Command::Seek(37));
    settle(&mut h);
    type Get = fn(&TangentApp) -> bool;
    let toggles: [(&str, Get, bool); 7] = [
        ("Skeleton", |a| a.state().view().overlays.skeleton, true),
        ("Sensors", |a| a.state().view().overlays.sensors, true),
        ("Rays", |a| a.state().view().overlays.rays, true),
        ("Pairs", |a| a.state().view().overlays.pairs, false),
        (
            "Contact heatmap",
            |a| a.state().view().overlays.heatmap,
            true,
        ),
        (
            "Penetrating vertices",
            |a| a.state().view().overlays.penetration,
            true,
        ),
        ("Grid", |a| a.state().view().overlays.grid, true),
    ];
    for (label, get, visible) in toggles {
        let before = get(h.state());
        // The solver panel scrolls: bring the checkbox into view first.
        h.get_by_label(label).scroll_to_me();
        settle(&mut h);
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
    h.state_mut().push(Command::Seek(0));
    settle(&mut h);
    h.get_by_label("See-through").scroll_to_me();
    settle(&mut h);
    h.get_by_label("See-through").click();
    h.run_steps(2);
    assert_eq!(
        h.state().state().view().overlays.mesh,
        tangent_editor::overlays::MeshStyle::SeeThrough
    );
    h.get_by_label("Solid").click();
    // Sensors and rays on for the solved snapshot.
    h.get_by_label("Sensors").click();
    h.get_by_label("Rays").click();
    h.run_steps(2);

    // Run to the end (few iterations: the test build is not optimised).
    let few = set(h.state(), |s| s.solve.iterations = 12);
    h.state_mut().push(few);
    h.run_steps(2);
    // The panel was scrolled down to the overlays; back up to Run (scrolling animates).
    h.get_by_label("Run").scroll_to_me();
    h.run_steps(30);
    h.get_by_label("Run").click();
    h.run_steps(2);
    assert!(
        h.state().state().solver().is_some(),
        "Run started the solver"
    );
    step_until(&mut h, "the solve and its measures", 600, |a| {
        !a.state().busy() && a.state().solved_measures().is_some()
    });
    let state = h.state().state();
    let solved = state.solved_measures().unwrap().clone();
    let sol = state.doc().unwrap().solution.as_ref().unwrap();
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
    assert_eq!(state.view().target_show, TargetShow::Solved);
    // The solved measures are on screen.
    h.get_by_label(&format!("{:.2}%", solved.penetration_pct));
    snapshots.add(h.try_snapshot_options("editor_solved", &snapshot_options()));

    // Before/after switch.
    h.get_by_label("Copy (before)").click();
    h.run_steps(2);
    assert_eq!(h.state().state().view().target_show, TargetShow::Copy);
    h.get_by_label("Solved (after)").click();
    h.run_steps(2);
    assert_eq!(h.state().state().view().target_show, TargetShow::Solved);

    // Export (the menu's dialog answers with this command), then validate and read it back.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("solved.glb");
    h.state_mut().push(Command::Export(out.clone()));
    h.run_steps(1);
    step_until(&mut h, "the export", 120, |a| !a.state().busy());
    assert!(
        h.state()
            .state()
            .messages()
            .last()
            .is_some_and(|m| !m.is_error() && m.text().contains("exported")),
        "{:?}",
        messages(h.state())
    );
    common::run_validator(&out);
    let back = tangent_core::io::gltf_import::load_gltf(&out).expect("the export reads back");
    assert_eq!(back.clips.len(), 1);

    // Reset to copy drops the solution.
    h.get_by_label("Reset to copy").click();
    h.run_steps(2);
    assert!(h.state().state().doc().unwrap().solution.is_none());
    snapshots.unwrap();
}

#[test]
fn a_slider_drag_is_one_undo_step_and_errors_show_in_the_window() {
    let Some(mut h) = opened() else { return };
    // Following the body brings a camera that looked away back over the hips.
    h.state_mut().push(Command::Camera {
        view: 0,
        change: tangent_editor::command::CameraChange::Pan {
            dx: -2000.0,
            dy: 0.0,
            view_height: 500.0,
        },
    });
    h.run_steps(2);
    assert!(h.state().state().camera(0).target.x.abs() > 2.0);
    let mut overlays = h.state().state().view().overlays.clone();
    overlays.follow = true;
    h.state_mut().push(Command::SetOverlays(overlays.clone()));
    h.run_steps(2);
    assert!(
        h.state().state().camera(0).target.x.abs() < 0.3,
        "{:?}",
        h.state().state().camera(0).target
    );
    overlays.follow = false;
    h.state_mut().push(Command::SetOverlays(overlays));
    h.run_steps(1);

    // A real drag of the DMI weight's slider, over several frames with the button held, is one
    // undo step.
    let steps_before = h.state().state().undo_depth();
    // The solver panel scrolls: bring the slider into view first.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "DMI")
        .scroll_to_me();
    h.run_steps(3);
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
        seen.push(h.state().state().settings().weights.dmi);
    }
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(x1, y),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Default::default(),
    });
    h.run_steps(3);
    let after = h.state().state().settings().weights.dmi;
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
        h.state().state().undo_depth(),
        steps_before + 1,
        "one drag, one step"
    );
    // Ctrl+Z takes the whole drag back.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(
        h.state().state().settings().weights.dmi,
        5.0,
        "one undo takes the whole drag back"
    );
    // Edit ▸ Redo makes it again.
    h.get_by_label("Edit").click();
    h.run_steps(2);
    h.get_by_label("Redo Ctrl+Shift+Z").click();
    h.run_steps(2);
    assert_eq!(h.state().state().settings().weights.dmi, after);

    // A file that is not a body, dropped on the window: an error in the status line, the
    // scene stays.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.glb");
    std::fs::write(&bad, b"not a glb at all").unwrap();
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(bad.clone())));
    h.run_steps(2);
    step_until(&mut h, "the failed load", 120, |a| !a.state().busy());
    let text = h
        .state()
        .state()
        .status()
        .filter(|m| m.is_error())
        .expect("an error is shown")
        .text();
    assert!(text.contains("broken.glb"), "{text}");
    assert_eq!(
        h.state().state().doc().unwrap().loaded.spec.target,
        std::path::PathBuf::from(tangent_core::io::builtin::DEFAULT_TARGET),
        "the previous scene stays"
    );
    // It is shown in a dialog too; its button dismisses it from both.
    assert_eq!(
        h.query_all_by_label(&text).count(),
        2,
        "status bar and dialog"
    );
    h.get_by_label("Dismiss").click();
    h.run_steps(2);
    assert!(h.query_by_label(&text).is_none());

    // A motion dropped on the window replaces the source's motion.
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped("builtin:squat".into())));
    h.run_steps(2);
    step_until(&mut h, "the dropped motion", 300, |a| !a.state().busy());
    assert_eq!(
        h.state().state().doc().unwrap().loaded.spec.motion,
        Some(std::path::PathBuf::from("builtin:squat"))
    );
}

#[test]
fn the_bone_map_window_shows_edits_and_applies_them() {
    use tangent_core::rig::ProfileBone;
    let Some(mut h) = opened() else { return };
    // View ▸ Bone maps… opens the window (its open flag is the window's own state).
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Bone maps…").click();
    h.run_steps(2);
    // The window lists every profile bone of both bodies, none flagged on the built-ins.
    h.get_by_label("Apply maps (reload the scene)");
    assert!(h.query_by_label("! left_hand").is_none());
    // The picture without the menu and the pointer that opened it.
    h.key_press(egui::Key::Escape);
    h.event(egui::Event::PointerGone);
    h.run_steps(2);
    h.snapshot_options("editor_bone_maps", &snapshot_options());
    // Unmap the target's left toe (as a technical artist fixing a wrong guess would change a
    // joint), and see it flagged.
    h.state_mut().push(Command::SetMapJoint {
        side: tangent_editor::document::Side::Target,
        bone: ProfileBone::LeftToe,
        joint: None,
    });
    h.run_steps(2);
    h.get_by_label("! left_toe");
    h.get_by_label("Apply maps (reload the scene)").click();
    h.run_steps(2);
    step_until(&mut h, "the reload with the edited map", 300, |a| {
        !a.state().busy()
    });
    let map = &h.state().state().doc().unwrap().loaded.scene.target_map;
    assert_eq!(
        map.get(ProfileBone::LeftToe),
        None,
        "the scene uses the edited map"
    );
    // The edit stays undoable after the reload (the bodies are the same): Ctrl+Z brings the
    // toe back into the draft, shown in the window.
    assert!(h.state().state().can_undo(), "the map edit can be undone");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert!(h.query_by_label("! left_toe").is_none());
    assert!(
        h.state().state().maps_edited(),
        "the draft differs from the loaded map"
    );
}

#[test]
fn the_rest_reference_is_chosen_from_the_motion_menu() {
    use tangent_core::rig::reference::ReferenceKind;
    use tangent_core::rig::RestChoice;
    let Some(mut h) = opened() else { return };
    // The measures table shows the copy's fidelity to the performer.
    h.get_by_label("Fidelity mean");
    h.get_by_label("Whole-body tilt");
    let kind = |a: &TangentApp| {
        a.state()
            .doc()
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
        |a| !a.state().busy() && kind(a) == Some(ReferenceKind::Frame(0)),
    );
    assert_eq!(h.state().state().spec().rest, RestChoice::Frame(0));

    // The motion file's units: a glTF's cannot be given (the entries are disabled) …
    h.get_by_label("Motion").click();
    h.run_steps(2);
    h.get_by_label("centimetres").click();
    h.run_steps(2);
    assert_eq!(h.state().state().spec().motion_units, None);
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    // … a BVH's can, and the scene reloads in them (a CMU take read as inches: 2.54 times
    // the performer the centimetres it is written in make).
    let Some(bvh) = common::motion("002_01.bvh") else {
        return;
    };
    // The performer's leg length (metres).
    let performer_height = |a: &TangentApp| {
        a.state()
            .doc()
            .map(|d| d.loaded.scene.performance().reference.leg_length)
    };
    h.state_mut().push(Command::OpenMotion(bvh));
    step_until(&mut h, "the BVH motion", 300, |a| {
        !a.state().busy()
            && a.state().doc().is_some_and(|d| {
                d.loaded
                    .spec
                    .motion
                    .as_ref()
                    .is_some_and(|m| m.extension().is_some_and(|e| e == "bvh"))
            })
    });
    let decided = performer_height(h.state()).unwrap();
    h.get_by_label("Motion").click();
    h.run_steps(2);
    h.get_by_label("inches").click();
    h.run_steps(2);
    step_until(&mut h, "the reload in inches", 300, |a| {
        !a.state().busy()
            && a.state()
                .doc()
                .is_some_and(|d| d.loaded.spec.motion_units == Some(Units::Inches))
    });
    let inches = performer_height(h.state()).unwrap();
    assert!(
        (inches / decided - 2.54).abs() < 0.01,
        "performer {decided} m decided, {inches} m in inches"
    );
}

#[test]
fn a_hostile_session_and_a_hostile_glb_are_refused_and_the_scene_stays() {
    let Some(mut h) = opened() else { return };
    let before = h.state().state().doc().unwrap().loaded.spec.clone();
    let settings_before = h.state().state().settings().clone();
    let dir = tempfile::tempdir().unwrap();
    // A session whose playback speed is infinite (the playback loop never ended); a GLB whose
    // weights are UNSIGNED_INT (the glTF crate panicked on it).
    let session = dir.path().join("hostile.tangent.ron");
    std::fs::write(
        &session,
        "(scene: (source: \"builtin:slim\", target: \"builtin:heavy\"), speed: inf)",
    )
    .unwrap();
    let (mut json, bin) = common::glb_split(
        &std::fs::read(tangent_core::io::builtin::assets_dir().join("characters/child.glb"))
            .unwrap(),
    );
    let w = json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"]
        .as_u64()
        .unwrap() as usize;
    json["accessors"][w]["componentType"] = serde_json::json!(5125);
    let glb = common::glb_join(&json, &bin);
    let bad_glb = dir.path().join("hostile.glb");
    std::fs::write(&bad_glb, &glb).unwrap();

    for (file, says) in [(&session, "speed is inf"), (&bad_glb, "UNSIGNED_INT")] {
        h.input_mut()
            .dropped_files
            .push(std::sync::Arc::new(Dropped(file.clone())));
        h.run_steps(2);
        step_until(&mut h, "the refused file", 120, |a| !a.state().busy());
        let text = h
            .state()
            .state()
            .status()
            .filter(|m| m.is_error())
            .unwrap_or_else(|| panic!("no error for {}: {:?}", file.display(), messages(h.state())))
            .text();
        assert!(text.contains(says), "{text}");
        assert!(h.query_by_label("Dismiss").is_some(), "a dialog shows it");
        assert_eq!(
            h.state().state().doc().unwrap().loaded.spec,
            before,
            "the scene stays"
        );
        assert_eq!(
            h.state().state().settings(),
            &settings_before,
            "the settings stay"
        );
        h.get_by_label("Dismiss").click();
        h.run_steps(2);
        assert!(h.query_by_label("Dismiss").is_none());
    }
}

/// A small batch's summary, as `tangent batch` writes it (the core's format): the built-in
/// squat onto the child, failed clap onto the slim body, the hips onto the heavy body.
fn small_batch(dir: &std::path::Path) {
    use tangent_core::batch::summary::{Counts, Row, RowMeasures, Status, FORMAT, ORDER, VERSION};
    let m = |pen: f64, contact: f64, pose: f64| RowMeasures {
        penetration_pct: pen,
        contact_error: Some(contact),
        pose_change_deg: Some(pose),
        jitter: 1.5,
        foot_skating_cm_s: None,
        floating_cm: Some(0.0),
        sinking_cm: Some(0.0),
        fidelity: None,
    };
    let row = |id: &str, motion: &str, target: &str, status: Status, pen: f64| Row {
        id: id.into(),
        hash: format!("{:016x}", id.len()),
        source_file: "builtin:slim".into(),
        motion_file: motion.into(),
        target_file: target.into(),
        status,
        input_hashes: None,
        error: (status == Status::Failed).then(|| "builtin:clap: a test failure".into()),
        frames: Some(90),
        fps: Some(30.0),
        source: None,
        copy: (status != Status::Failed).then(|| m(4.0 * pen, 1.2, 0.0)),
        solved: (status != Status::Failed).then(|| m(pen, 0.3, 4.0)),
        iterations: Some(40),
        blended_frames: Some(0),
        fell_back_to_copy: None,
        seconds: Some(3.0),
        glb: None,
        report: None,
        thumbnail: Some(format!("{id}.png")),
        thumbnail_frame: Some(12),
    };
    // A thumbnail for each job: copy (orange) beside solved (green), as the batch draws them.
    for id in ["clap__slim", "squat__child", "hips__heavy"] {
        let img = image::RgbaImage::from_fn(160, 90, |x, _| {
            if x < 80 {
                image::Rgba([230, 150, 100, 255])
            } else {
                image::Rgba([120, 200, 120, 255])
            }
        });
        img.save(dir.join(format!("{id}.png"))).unwrap();
    }
    let rows = vec![
        row(
            "clap__slim",
            "builtin:clap",
            "builtin:slim",
            Status::Failed,
            0.0,
        ),
        row(
            "squat__child",
            "builtin:squat",
            "builtin:child",
            Status::Done,
            2.0,
        ),
        row(
            "hips__heavy",
            "builtin:hips",
            "builtin:heavy",
            Status::Done,
            1.5,
        ),
    ];
    let summary = tangent_core::batch::summary::Summary {
        format: FORMAT.into(),
        version: VERSION,
        tangent: "test".into(),
        settings: None,
        settings_hash: "0".repeat(16),
        plan_hash: "0".repeat(16),
        jobs_total: rows.len(),
        shard: None,
        order: ORDER.into(),
        ran_in: None,
        counts: Counts::of(&rows),
        rows,
    };
    tangent_core::batch::summary::write(&summary, &dir.join("summary.json")).unwrap();
}

#[test]
fn the_review_queue_opens_a_batch_and_a_selected_job_shows_in_the_views() {
    let Some(mut h) = opened() else { return };
    // A fixed folder name: the window shows it, and the snapshot below with it.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("review/small_batch");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    small_batch(&dir);
    // File ▸ Open batch… answers with this command once its dialog closes.
    h.state_mut()
        .push(Command::OpenBatch(dir.join("summary.json")));
    step_until(&mut h, "the batch", 60, |a| a.state().review().is_some());
    // The list shows every job, worst first as the summary has them.
    for id in ["clap__slim", "squat__child", "hips__heavy"] {
        h.get_by_label(id);
    }
    h.get_by_label("8.00 / 2.00");
    // Select the squat onto the child: the views load it.
    h.get_by_label("squat__child").click();
    step_until(&mut h, "the selected job", 300, |a| {
        a.state()
            .doc()
            .is_some_and(|d| d.loaded.spec.target.to_string_lossy() == "builtin:child")
            && !a.state().busy()
    });
    step_until(&mut h, "the thumbnail", 60, |a| {
        a.state().review().is_some_and(|r| r.thumbnail.is_some())
    });
    settle(&mut h);
    let spec = h.state().state().doc().unwrap().loaded.spec.clone();
    assert_eq!(spec.source.to_string_lossy(), "builtin:slim");
    assert_eq!(
        spec.motion
            .as_ref()
            .map(|m| m.to_string_lossy().to_string()),
        Some("builtin:squat".into())
    );
    // The views say what they show.
    h.get_by_label("builtin:slim wearing builtin:squat");
    h.get_by_label("builtin:child");
    // Accept it: the mark is saved beside the summary and shown in the list.
    h.get_by_label("Accept").click();
    h.run_steps(3);
    let saved = std::fs::read_to_string(dir.join("review.json")).unwrap();
    assert!(
        saved.contains("squat__child") && saved.contains("accepted"),
        "{saved}"
    );
    h.get_by_label("accepted");
    assert_eq!(h.state().state().review().unwrap().reviewed(), 1);
    h.snapshot_options("editor_review", &snapshot_options());
    // Opened again, the batch remembers.
    h.state_mut().push(Command::CloseBatch);
    h.run_steps(2);
    assert!(h.state().state().review().is_none());
    h.state_mut().push(Command::OpenBatch(dir.clone()));
    step_until(&mut h, "the batch again", 60, |a| {
        a.state().review().is_some()
    });
    let r = h.state().state().review().unwrap();
    let squat = r
        .summary
        .rows
        .iter()
        .position(|row| row.id == "squat__child")
        .unwrap();
    assert_eq!(
        r.verdict(squat),
        Some(tangent_editor::review::Verdict::Accepted)
    );
}
