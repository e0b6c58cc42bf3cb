//! The editor's state driven by commands alone, with no window and no GPU: commands in, state
//! out. Open the built-in scene; edit settings, cameras and bone maps and undo them; run the
//! solver and export; save and load sessions; bad files keep the scene and their errors stay
//! typed.

use std::path::PathBuf;
use std::time::{Duration, Instant};
use tangent_core::io::{FileError, FileErrorKind, ImportError};
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::retarget::scene::SceneError;
use tangent_core::rig::reference::ReferenceKind;
use tangent_core::rig::{ProfileBone, RestChoice};
use tangent_editor::command::{CameraChange, Command};
use tangent_editor::document::Side;
use tangent_editor::error::EditorError;
use tangent_editor::jobs::no_wake;
use tangent_editor::session::TargetShow;
use tangent_editor::state::{AppOptions, EditorState, Notice, Work};

/// The state on the built-in scene, loaded and idle.
fn opened() -> EditorState {
    let mut s = EditorState::new(
        AppOptions {
            config_dir: None,
            hide_timings: true,
            ..Default::default()
        },
        no_wake(),
    );
    s.open_at_start(&[]);
    settle(&mut s, "the built-in scene");
    assert!(s.doc().is_some(), "{:?}", texts(&s));
    s
}

/// Poll and end frames (nothing held) until no background work is left.
fn settle(s: &mut EditorState, what: &str) {
    let t0 = Instant::now();
    loop {
        s.poll();
        s.end_frame(false);
        if !s.busy() {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "timed out waiting for {what}; messages: {:?}",
            texts(s)
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// One user action: the command, then the end of its frame with nothing held.
fn apply(s: &mut EditorState, command: Command) {
    s.handle(command);
    s.end_frame(false);
}

fn texts(s: &EditorState) -> Vec<String> {
    s.messages().iter().map(|m| m.text()).collect()
}

fn last_error(s: &EditorState) -> &EditorError {
    s.messages()
        .iter()
        .rev()
        .find_map(|m| match &m.notice {
            Notice::Error(e) => Some(e),
            Notice::Info(_) => None,
        })
        .expect("an error was shown")
}

fn with(s: &EditorState, change: impl FnOnce(&mut RetargetSettings)) -> Command {
    let mut settings = s.settings().clone();
    change(&mut settings);
    Command::SetSettings(Box::new(settings))
}

#[test]
fn settings_and_cameras_undo_as_whole_steps() {
    let mut s = opened();
    assert!(
        !s.messages().iter().any(|m| m.is_error()),
        "{:?}",
        texts(&s)
    );
    // The displayed frames were built for the loaded scene.
    let doc = s.doc().unwrap();
    assert_eq!(
        s.frames()[1].pose.len(),
        doc.loaded.scene.target.skeleton.len()
    );
    let default_contact = RetargetSettings::default().weights.contact;

    // Two edits, two steps.
    let c = with(&s, |x| x.weights.contact = 3.0);
    apply(&mut s, c);
    let c = with(&s, |x| x.weights.contact = 4.0);
    apply(&mut s, c);
    assert_eq!(s.undo_depth(), 2);
    apply(&mut s, Command::Undo);
    assert_eq!(s.settings().weights.contact, 3.0);
    apply(&mut s, Command::Undo);
    assert_eq!(s.settings().weights.contact, default_contact);
    assert!(!s.can_undo());
    apply(&mut s, Command::Redo);
    assert_eq!(s.settings().weights.contact, 3.0);

    // A drag: many commands over frames with the button held, one step when let go.
    for v in [5.0, 6.0, 7.0] {
        let c = with(&s, |x| x.weights.contact = v);
        s.handle(c);
        s.end_frame(true);
    }
    s.end_frame(false);
    apply(&mut s, Command::Undo);
    assert_eq!(
        s.settings().weights.contact,
        3.0,
        "one undo takes the drag back"
    );

    // Cameras: linked, an orbit moves both; undo puts them back and leaves the settings.
    let before = *s.camera(0);
    apply(
        &mut s,
        Command::Camera {
            view: 1,
            change: CameraChange::Orbit { dx: 50.0, dy: 0.0 },
        },
    );
    assert!((s.camera(0).yaw - (before.yaw - 0.4)).abs() < 1e-5);
    assert_eq!(
        s.cameras()[0],
        s.cameras()[1],
        "linked cameras move together"
    );
    apply(&mut s, Command::Undo);
    assert_eq!(*s.camera(0), before);
    assert_eq!(s.settings().weights.contact, 3.0);

    // Unlinked, each view has its own; undoing the unlink links them again.
    apply(&mut s, Command::LinkCameras(false));
    for change in [
        CameraChange::Pan {
            dx: 40.0,
            dy: 10.0,
            view_height: 500.0,
        },
        CameraChange::Zoom {
            steps: 2.0,
            at: Some(glam::Vec2::new(0.3, 0.1)),
            aspect: 1.5,
        },
    ] {
        apply(&mut s, Command::Camera { view: 1, change });
    }
    assert_ne!(s.cameras()[0], s.cameras()[1]);
    assert_eq!(s.cameras()[0], before, "view 0 kept its camera");
    for _ in 0..3 {
        apply(&mut s, Command::Undo);
    }
    assert!(s.link_cameras());
    assert_eq!(s.cameras()[1], before);

    // Framing the bodies is a camera change like any other.
    apply(&mut s, Command::FrameBodies);
    assert_ne!(*s.camera(0), before);
    apply(&mut s, Command::Undo);
    assert_eq!(*s.camera(0), before);

    // A perception setting rebuilds sensors and pairs once the gesture ends.
    let c = with(&s, |x| x.perception.sensors.l_count = 3);
    s.handle(c);
    s.end_frame(true);
    assert!(
        !s.is_running(Work::Perceive),
        "not while the slider is held"
    );
    s.end_frame(false);
    assert!(s.is_running(Work::Perceive));
    settle(&mut s, "the rebuilt perception");
    assert_eq!(
        s.doc()
            .unwrap()
            .perception()
            .settings
            .perception
            .sensors
            .l_count,
        3
    );
}

#[test]
fn playback_runs_and_exports_through_commands() {
    let mut s = opened();
    let frames = s.playback().frames;
    assert!(frames > 40);
    apply(&mut s, Command::Seek(37));
    assert_eq!(s.playback().frame, 37);
    settle(&mut s, "frame 37");
    apply(&mut s, Command::Seek(Command::LAST_FRAME));
    assert_eq!(s.playback().frame, frames - 1);
    apply(&mut s, Command::Step(1));
    assert_eq!(s.playback().frame, 0, "looping wraps");
    apply(&mut s, Command::SetLooping(false));
    apply(&mut s, Command::Step(-1));
    assert_eq!(s.playback().frame, 0, "without loop it stops at the ends");
    apply(&mut s, Command::SetSpeed(f32::NAN));
    assert_eq!(
        s.playback().speed,
        1.0,
        "a speed that is no number is refused"
    );
    apply(&mut s, Command::Play(true));
    assert!(s.tick(0.1));
    assert!(s.playback().frame > 0, "playing advances with the clock");
    apply(&mut s, Command::Play(false));
    apply(&mut s, Command::Seek(0));
    // Solved cannot be shown before there is a solution.
    apply(&mut s, Command::ShowTarget(TargetShow::Solved));
    assert_eq!(s.view().target_show, TargetShow::Copy);

    // Run to the end (few iterations: the test build is not optimised).
    let c = with(&s, |x| x.solve.iterations = 12);
    apply(&mut s, c);
    apply(&mut s, Command::Run);
    assert!(s.solver().is_some(), "Run started the solver");
    assert_eq!(s.view().target_show, TargetShow::Solved);
    settle(&mut s, "the solve and its measures");
    let copy = s.copy_measures().unwrap().clone();
    let solved = s
        .solved_measures()
        .expect("the solution was measured")
        .clone();
    let doc = s.doc().unwrap();
    let sol = doc.solution.as_ref().unwrap();
    let result = sol.result.as_ref().expect("the run finished");
    assert!(result.total < result.initial, "the loss fell");
    assert!(
        solved.penetration_pct < copy.penetration_pct,
        "penetration fell"
    );
    assert!(!doc.history.is_empty(), "the loss curve has points");
    let solved_frames = sol.clip.frame_count();

    apply(&mut s, Command::ShowTarget(TargetShow::Copy));
    assert_eq!(s.view().target_show, TargetShow::Copy);
    apply(&mut s, Command::ShowTarget(TargetShow::Solved));

    // Export the solved motion, then read it back.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("solved.glb");
    apply(&mut s, Command::Export(out.clone()));
    assert!(s.is_running(Work::Export));
    settle(&mut s, "the export");
    assert!(
        s.messages().last().unwrap().text().contains("exported"),
        "{:?}",
        texts(&s)
    );
    tangent_testkit::run_validator(&out);
    let back = tangent_core::io::gltf_import::load_gltf(&out).unwrap();
    assert_eq!(back.clips[0].frame_count(), solved_frames);

    // An export over one of the scene's inputs is refused, as a typed error: a copy of the
    // target in a temporary folder is the input here, so a broken guard harms no asset.
    let heavy = tangent_core::io::builtin::resolve(std::path::Path::new(
        tangent_core::io::builtin::DEFAULT_TARGET,
    ))
    .unwrap();
    let input = dir.path().join("heavy.glb");
    std::fs::copy(&heavy, &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    apply(&mut s, Command::OpenBody(Side::Target, input.clone()));
    settle(&mut s, "the target's copy");
    apply(&mut s, Command::Export(input.clone()));
    settle(&mut s, "the refused export");
    assert_eq!(
        std::fs::read(&input).unwrap(),
        before,
        "the input is untouched"
    );
    assert!(
        matches!(
            last_error(&s),
            EditorError::File(FileError {
                kind: FileErrorKind::WouldOverwriteInput { .. },
                ..
            })
        ),
        "{:?}",
        texts(&s)
    );

    apply(&mut s, Command::ResetToCopy);
    assert!(s.doc().unwrap().solution.is_none());
    assert_eq!(s.view().target_show, TargetShow::Copy);
    // The status line can be cleared.
    assert!(s.status().is_some());
    apply(&mut s, Command::DismissMessage);
    assert!(s.status().is_none());
}

#[test]
fn bone_map_edits_undo_apply_save_and_live_in_a_session() {
    let mut s = opened();
    let detected = s.doc().unwrap().loaded.scene.target_map.clone();
    assert!(detected.get(ProfileBone::LeftToe).is_some());
    assert!(!s.maps_edited());
    let unmap = Command::SetMapJoint {
        side: Side::Target,
        bone: ProfileBone::LeftToe,
        joint: None,
    };
    apply(&mut s, unmap);
    assert_eq!(
        s.map_draft(Side::Target).unwrap().get(ProfileBone::LeftToe),
        None
    );
    assert!(s.maps_edited());
    apply(&mut s, Command::Undo);
    assert_eq!(s.map_draft(Side::Target), Some(&detected));
    apply(&mut s, Command::Redo);
    assert!(s.maps_edited());
    apply(&mut s, Command::RedetectMap(Side::Target));
    assert_eq!(s.map_draft(Side::Target), Some(&detected));
    // A joint the skeleton does not have is refused.
    apply(
        &mut s,
        Command::SetMapJoint {
            side: Side::Target,
            bone: ProfileBone::Head,
            joint: Some(100_000),
        },
    );
    assert_eq!(s.map_draft(Side::Target), Some(&detected));

    apply(
        &mut s,
        Command::SetMapJoint {
            side: Side::Target,
            bone: ProfileBone::LeftToe,
            joint: None,
        },
    );
    apply(&mut s, Command::ApplyMaps);
    assert!(s.is_running(Work::Load));
    settle(&mut s, "the reload with the edited map");
    let map = s.doc().unwrap().loaded.scene.target_map.clone();
    assert_eq!(
        map.get(ProfileBone::LeftToe),
        None,
        "the scene uses the edited map"
    );
    assert!(!s.maps_edited());
    assert!(
        s.doc().unwrap().loaded.maps.source.is_none(),
        "the unedited source keeps its detected map"
    );

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("heavy_map.ron");
    apply(&mut s, Command::SaveMap(Side::Target, file.clone()));
    let skeleton = &s.doc().unwrap().loaded.scene.target.skeleton;
    let back = tangent_core::io::bone_map_file::load_bone_map(skeleton, &file).unwrap();
    assert_eq!(back.joints, map.joints);

    // A session keeps the edited map, the cameras and the settings.
    apply(&mut s, Command::LinkCameras(false));
    apply(
        &mut s,
        Command::Camera {
            view: 0,
            change: CameraChange::Orbit {
                dx: -100.0,
                dy: 0.0,
            },
        },
    );
    let c = with(&s, |x| x.weights.dmi = 7.5);
    apply(&mut s, c);
    let camera = s.cameras()[0];
    let session = dir.path().join("mapped.tangent.ron");
    apply(&mut s, Command::SaveSession(session.clone()));
    apply(&mut s, Command::LinkCameras(true));
    let c = with(&s, |x| x.weights.dmi = 1.0);
    apply(&mut s, c);
    apply(
        &mut s,
        Command::OpenBody(Side::Target, "builtin:child".into()),
    );
    settle(&mut s, "another target");
    apply(&mut s, Command::LoadSession(session));
    settle(&mut s, "the session");
    let doc = s.doc().unwrap();
    assert_eq!(doc.loaded.spec.target, PathBuf::from("builtin:heavy"));
    assert_eq!(doc.loaded.scene.target_map.get(ProfileBone::LeftToe), None);
    assert_eq!(s.cameras()[0], camera);
    assert!(!s.link_cameras());
    assert_eq!(s.settings().weights.dmi, 7.5);
    assert!(!s.can_undo(), "a session starts a new history");

    // A session's settings come with its own load: a load started after it replaces both.
    let c = with(&s, |x| x.weights.dmi = 2.0);
    apply(&mut s, c);
    let session2 = dir.path().join("second.tangent.ron");
    apply(&mut s, Command::SaveSession(session2.clone()));
    let c = with(&s, |x| x.weights.dmi = 3.0);
    apply(&mut s, c);
    apply(&mut s, Command::LoadSession(session2));
    apply(&mut s, Command::OpenMotion("builtin:hips".into()));
    // Maps edited for the open scene do not go to a scene still loading.
    apply(
        &mut s,
        Command::SetMapJoint {
            side: Side::Target,
            bone: ProfileBone::RightToe,
            joint: None,
        },
    );
    apply(&mut s, Command::ApplyMaps);
    assert!(s.messages().last().unwrap().text().contains("loading"));
    settle(&mut s, "the motion opened after the session");
    let doc = s.doc().unwrap();
    assert_eq!(doc.loaded.spec.motion, Some(PathBuf::from("builtin:hips")));
    assert_eq!(
        s.settings().weights.dmi,
        3.0,
        "the replaced session's settings are not applied"
    );
    assert!(doc
        .loaded
        .scene
        .target_map
        .get(ProfileBone::RightToe)
        .is_some());
}

#[test]
fn bad_files_keep_the_scene_and_their_errors_stay_typed() {
    let mut s = opened();
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.glb");
    std::fs::write(&bad, b"not a glb at all").unwrap();
    apply(
        &mut s,
        Command::Open {
            paths: vec![bad.clone()],
            single_body: Side::Target,
        },
    );
    settle(&mut s, "the failed load");
    let e = last_error(&s);
    assert!(
        matches!(
            e,
            EditorError::Scene(SceneError::File(FileError {
                path,
                kind: FileErrorKind::Import(ImportError::Malformed(_)),
            })) if path == &bad
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("broken.glb"), "{e}");
    assert_eq!(
        s.doc().unwrap().loaded.spec.target,
        PathBuf::from(tangent_core::io::builtin::DEFAULT_TARGET),
        "the previous scene stays"
    );
    assert_eq!(
        s.spec().target,
        PathBuf::from(tangent_core::io::builtin::DEFAULT_TARGET),
        "and so do the files it came from"
    );

    // Not a file Tangent opens: refused at once.
    apply(
        &mut s,
        Command::Open {
            paths: vec!["notes.txt".into()],
            single_body: Side::Target,
        },
    );
    assert!(matches!(last_error(&s), EditorError::NotOpenable { .. }));
    assert!(!s.is_running(Work::Load));

    // A `.ron` opened as a session that is not one.
    let junk = dir.path().join("junk.ron");
    std::fs::write(&junk, "(scene: 3").unwrap();
    apply(&mut s, Command::LoadSession(junk.clone()));
    assert!(
        matches!(
            last_error(&s),
            EditorError::File(FileError {
                kind: FileErrorKind::Syntax { .. },
                ..
            })
        ),
        "{:?}",
        texts(&s)
    );

    // Opened like any file, a `.ron` that is neither session nor preset says it is no session;
    // a preset sets the settings.
    apply(
        &mut s,
        Command::Open {
            paths: vec![junk],
            single_body: Side::Target,
        },
    );
    assert!(last_error(&s).to_string().contains("not a Tangent session"));
    let preset = dir.path().join("preset.ron");
    let mut p = RetargetSettings::default();
    p.weights.contact = 11.0;
    p.save(&preset).unwrap();
    apply(
        &mut s,
        Command::Open {
            paths: vec![preset],
            single_body: Side::Target,
        },
    );
    assert_eq!(s.settings().weights.contact, 11.0);
    assert!(!s.is_running(Work::Load), "a preset loads no scene");
    apply(&mut s, Command::Undo);
    assert_eq!(
        s.settings().weights.contact,
        RetargetSettings::default().weights.contact,
        "a preset is one undo step"
    );

    // A motion replaces the source's; the reference is chosen from the Motion menu.
    apply(&mut s, Command::OpenMotion("builtin:squat".into()));
    settle(&mut s, "the new motion");
    assert_eq!(
        s.doc().unwrap().loaded.spec.motion,
        Some(PathBuf::from("builtin:squat"))
    );
    apply(&mut s, Command::SetRest(RestChoice::Frame(0)));
    settle(&mut s, "the reload with frame 0 as the reference");
    assert_eq!(
        s.doc().unwrap().loaded.scene.performance().reference.kind,
        ReferenceKind::Frame(0)
    );
}

#[test]
fn a_long_take_is_solved_in_windows_that_show_as_they_land() {
    let mut s = opened();
    let frames = s.doc().unwrap().loaded.scene.copy.frame_count();
    assert!(frames > 60, "the built-in clip has {frames} frames");
    // Windows of 40 frames for every clip longer than one: the built-in take is "long".
    let c = with(&s, |x| {
        x.windows.whole_up_to = 0;
        x.windows.frames = 40;
        x.windows.overlap = 10;
        x.solve.iterations = 12;
    });
    apply(&mut s, c);
    settle(&mut s, "perception for windows");
    assert!(
        s.doc().unwrap().perception().basis.whole().is_none(),
        "no whole-clip problem is built for a take solved in windows"
    );
    apply(&mut s, Command::Run);
    assert!(s.solver().is_some_and(|r| r.in_windows()));
    // Poll until done, noting what the views were given while it ran.
    let t0 = Instant::now();
    let mut landed_seen = Vec::new();
    let mut shown_mid_run = false;
    while s.solver().is_some() {
        s.poll();
        s.end_frame(false);
        if let Some(w) = s.solver().and_then(|r| r.windows) {
            if landed_seen.last() != Some(&w.landed) {
                landed_seen.push(w.landed);
            }
            let doc = s.doc().unwrap();
            if w.landed > 0 && w.landed < w.windows {
                // A window that landed is shown before the solve ends.
                shown_mid_run |= doc
                    .solution
                    .as_ref()
                    .is_some_and(|sol| sol.result.is_none() && sol.x.iter().any(|v| *v != 0.0));
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "{:?}", texts(&s));
        std::thread::sleep(Duration::from_millis(2));
    }
    settle(&mut s, "the measures");
    println!("landed counts seen: {landed_seen:?}; shown mid-run: {shown_mid_run}");
    assert!(
        landed_seen.windows(2).all(|p| p[0] < p[1]),
        "{landed_seen:?}"
    );
    let doc = s.doc().unwrap();
    let sol = doc.solution.as_ref().unwrap();
    let windows = sol.windows;
    assert!(windows >= 2, "solved in {windows} windows");
    assert!(sol.result.is_some(), "the run finished");
    let harm = sol.harm.as_ref().expect("the joined clip was checked");
    assert!(harm.checked);
    assert_eq!(sol.clip.frame_count(), frames);
    let copy = s.copy_measures().unwrap().clone();
    let solved = s
        .solved_measures()
        .expect("the solution was measured")
        .clone();
    assert!(
        solved.penetration_pct < copy.penetration_pct,
        "penetration {} against the copy's {}",
        solved.penetration_pct,
        copy.penetration_pct
    );
    assert_eq!(*landed_seen.last().unwrap(), windows, "{landed_seen:?}");
    // Windows land in batches (one per thread): with more windows than threads, the first
    // batch is shown while the next runs (CI's 2 cores; a machine with more threads than
    // windows solves them all in one batch).
    if windows > rayon::current_num_threads() {
        assert!(shown_mid_run, "no window was shown before the solve ended");
    }
}
