//! BVH import: hand-written files, bad inputs, and the CMU/iClone motions in shared/data.

use glam::{Quat, Vec3};
use std::path::{Path, PathBuf};
use std::time::Instant;
use tangent_core::io::bvh::*;
use tangent_core::rig::fk::global_pose;

fn parse(text: &str) -> (tangent_core::rig::Character, tangent_core::rig::Clip) {
    parse_bvh(text, Path::new("tiny.bvh"), "tiny").expect("parse")
}

fn quat_close(a: Quat, b: Quat) -> bool {
    // q and -q are the same rotation.
    a.dot(b).abs() > 1.0 - 1e-5
}

fn vec_close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

/// Root with 6 channels, one 3-channel child, an End Site. Metres (small offsets).
const TINY: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0.0 1.0 0.0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0.0 0.5 0.0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0.0 0.25 0.0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.033333
0 0 0 0 0 0 0 0 0
0.1 0.2 0.3 30 45 60 10 20 30
";

#[test]
fn tiny_names_parents_offsets_end_site() {
    let (ch, clip) = parse(TINY);
    let s = &ch.skeleton;
    assert_eq!(ch.name, "tiny");
    assert_eq!(clip.name, "tiny");
    assert!(ch.meshes.is_empty() && ch.materials.is_empty());
    assert_eq!(s.names, vec!["Hips", "Spine", "Spine_End"]);
    assert_eq!(s.parents, vec![None, Some(0), Some(1)]);
    assert!(vec_close(
        s.rest_local[0].translation,
        Vec3::new(0.0, 1.0, 0.0),
        1e-6
    ));
    assert!(vec_close(
        s.rest_local[1].translation,
        Vec3::new(0.0, 0.5, 0.0),
        1e-6
    ));
    assert!(vec_close(
        s.rest_local[2].translation,
        Vec3::new(0.0, 0.25, 0.0),
        1e-6
    ));
    assert!(vec_close(
        s.rest_position(2),
        Vec3::new(0.0, 1.75, 0.0),
        1e-6
    ));
    s.validate().unwrap();
    clip.validate(3).unwrap();
    assert_eq!(clip.frame_count(), 2);
    assert_eq!(clip.joint_count, 3);
    assert_eq!(clip.animated_translation, vec![true, false, false]);
    // fps from 0.033333 s snaps to 30.
    assert!((clip.fps - 30.0).abs() < 1e-3, "fps {}", clip.fps);
    // End site holds identity rotation and its offset.
    assert!(quat_close(clip.rotations_at(1)[2], Quat::IDENTITY));
    assert!(vec_close(
        clip.translations_at(1)[2],
        Vec3::new(0.0, 0.25, 0.0),
        1e-6
    ));
    // Non-animated joint keeps its rest translation.
    assert!(vec_close(
        clip.translations_at(1)[1],
        Vec3::new(0.0, 0.5, 0.0),
        1e-6
    ));
}

#[test]
fn rotation_order_zxy_composes_in_listed_order() {
    let (_, clip) = parse(TINY);
    let r = clip.rotations_at(1);
    let d = f32::to_radians;
    let expect_root = Quat::from_rotation_z(d(30.0))
        * Quat::from_rotation_x(d(45.0))
        * Quat::from_rotation_y(d(60.0));
    let expect_spine = Quat::from_rotation_z(d(10.0))
        * Quat::from_rotation_x(d(20.0))
        * Quat::from_rotation_y(d(30.0));
    assert!(
        quat_close(r[0], expect_root),
        "{:?} vs {:?}",
        r[0],
        expect_root
    );
    assert!(quat_close(r[1], expect_spine));
    // A different order gives a different rotation (the test would catch a fixed order).
    let wrong = Quat::from_rotation_y(d(60.0))
        * Quat::from_rotation_x(d(45.0))
        * Quat::from_rotation_z(d(30.0));
    assert!(!quat_close(r[0], wrong));
    assert!(quat_close(clip.rotations_at(0)[0], Quat::IDENTITY));
}

#[test]
fn rotation_order_xyz_and_yzx() {
    let text = "HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation
  JOINT B
  {
    OFFSET 0 1 0
    CHANNELS 3 Yrotation Zrotation Xrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
0 0 0 10 -20 70 5 15 -25
";
    let (_, clip) = parse(text);
    let d = f32::to_radians;
    let r = clip.rotations_at(0);
    let a = Quat::from_rotation_x(d(10.0))
        * Quat::from_rotation_y(d(-20.0))
        * Quat::from_rotation_z(d(70.0));
    let b = Quat::from_rotation_y(d(5.0))
        * Quat::from_rotation_z(d(15.0))
        * Quat::from_rotation_x(d(-25.0));
    assert!(quat_close(r[0], a));
    assert!(quat_close(r[1], b));
    assert!((clip.fps - 100.0).abs() < 1e-3);
}

#[test]
fn root_position_channels_add_to_offset_or_replace_it() {
    // Frame 0 position (0.1,0.2,0.3) is nearer zero than the offset (0,1,0): displacement.
    let (_, clip) = parse(TINY);
    assert!(vec_close(
        clip.translations_at(0)[0],
        Vec3::new(0.0, 1.0, 0.0),
        1e-6
    ));
    assert!(vec_close(
        clip.translations_at(1)[0],
        Vec3::new(0.1, 1.2, 0.3),
        1e-6
    ));

    // Frame 0 position equal to the offset: absolute positions.
    let abs = TINY.replace("0 0 0 0 0 0 0 0 0\n0.1 0.2", "0 1 0 0 0 0 0 0 0\n0.1 1.2");
    let (_, clip) = parse(&abs);
    assert!(vec_close(
        clip.translations_at(0)[0],
        Vec3::new(0.0, 1.0, 0.0),
        1e-6
    ));
    assert!(vec_close(
        clip.translations_at(1)[0],
        Vec3::new(0.1, 1.2, 0.3),
        1e-6
    ));

    // Explicit modes.
    let opts = |positions| BvhOptions {
        scale: None,
        positions,
    };
    let (_, clip, _) =
        parse_bvh_with_options(TINY, Path::new("t.bvh"), "t", opts(PositionMode::Replace)).unwrap();
    assert!(vec_close(
        clip.translations_at(1)[0],
        Vec3::new(0.1, 0.2, 0.3),
        1e-6
    ));
    let (_, clip, _) =
        parse_bvh_with_options(&abs, Path::new("t.bvh"), "t", opts(PositionMode::Add)).unwrap();
    assert!(vec_close(
        clip.translations_at(1)[0],
        Vec3::new(0.1, 2.2, 0.3),
        1e-6
    ));
}

#[test]
fn centimetres_are_scaled_to_metres() {
    let text = "HIERARCHY
ROOT Hips
{
  OFFSET 0 90 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 50 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 30 0
    }
  }
  JOINT Leg
  {
    OFFSET 10 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -85 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.016667
0 0 0 0 0 0 0 0 0 0 0 0
100 0 -50 0 0 0 0 0 0 0 0 0
";
    let (ch, clip) = parse(text);
    let s = &ch.skeleton;
    assert!(vec_close(
        s.rest_local[0].translation,
        Vec3::new(0.0, 0.9, 0.0),
        1e-6
    ));
    assert!(vec_close(
        s.rest_position(2),
        Vec3::new(0.0, 1.7, 0.0),
        1e-5
    ));
    assert!(vec_close(
        s.rest_position(4),
        Vec3::new(0.1, 0.0, 0.0),
        1e-5
    ));
    assert!((ch.height() - 1.7).abs() < 1e-5);
    assert!(vec_close(
        clip.translations_at(1)[0],
        Vec3::new(1.0, 0.9, -0.5),
        1e-6
    ));
    assert!((clip.fps - 60.0).abs() < 1e-3, "fps {}", clip.fps);

    // Explicit scale wins over the guess.
    let (ch, _) = parse_bvh_with_scale(text, Path::new("t.bvh"), "t", Some(1.0)).unwrap();
    assert!((ch.height() - 170.0).abs() < 1e-3);
    // Metres stay metres.
    let (ch, _) = parse(TINY);
    assert!((ch.height() - 0.75).abs() < 1e-6);
}

#[test]
fn six_channel_non_root_joint() {
    let text = "HIERARCHY
ROOT Root
{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT Slider
  {
    OFFSET 0 1 0
    CHANNELS 6 Xrotation Yrotation Zrotation Xposition Yposition Zposition
    End Site
    {
      OFFSET 0 0.5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0 0 1 0
0 0 0 0 0 90 0.5 1 0
";
    let (ch, clip) = parse(text);
    assert_eq!(ch.skeleton.names, vec!["Root", "Slider", "Slider_End"]);
    assert_eq!(clip.animated_translation, vec![true, true, false]);
    assert!(vec_close(
        clip.translations_at(0)[1],
        Vec3::new(0.0, 1.0, 0.0),
        1e-6
    ));
    // Frame 0 equals the offset, so the channel values are the local translation.
    assert!(vec_close(
        clip.translations_at(1)[1],
        Vec3::new(0.5, 1.0, 0.0),
        1e-6
    ));
    assert!(quat_close(
        clip.rotations_at(1)[1],
        Quat::from_rotation_z(90f32.to_radians())
    ));
    assert!((clip.fps - 2.0).abs() < 1e-6);
    // Root without position channels still counts as animated and holds its rest offset.
    assert!(vec_close(clip.translations_at(1)[0], Vec3::ZERO, 1e-6));
}

#[test]
fn fk_world_position_after_90_degree_rotation() {
    let text = "HIERARCHY
ROOT Root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Arm
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.1
0 0 0 0 0 0 0 0 0
0 0 0 90 0 0 0 0 0
0.5 0 0 0 0 0 0 -90 0
";
    let (ch, clip) = parse(text);
    let s = &ch.skeleton;
    let p = |g: &[glam::Affine3A], j: usize| Vec3::from(g[j].translation);
    let g0 = global_pose(s, &clip, 0);
    assert!(vec_close(p(&g0, 1), Vec3::new(0.0, 1.0, 0.0), 1e-6));
    assert!(vec_close(p(&g0, 2), Vec3::new(1.0, 1.0, 0.0), 1e-6));
    // Root turned +90 degrees about Z: +Y goes to -X, +X goes to +Y.
    let g1 = global_pose(s, &clip, 1);
    assert!(vec_close(p(&g1, 1), Vec3::new(-1.0, 0.0, 0.0), 1e-5));
    assert!(vec_close(p(&g1, 2), Vec3::new(-1.0, 1.0, 0.0), 1e-5));
    // Root moved 0.5 along X; arm turned -90 about Y: its +X end goes to +Z.
    let g2 = global_pose(s, &clip, 2);
    assert!(vec_close(p(&g2, 1), Vec3::new(0.5, 1.0, 0.0), 1e-5));
    assert!(vec_close(p(&g2, 2), Vec3::new(0.5, 1.0, 1.0), 1e-5));
    // Frame-0 global pose equals the rest pose.
    for j in 0..s.len() {
        assert!(vec_close(p(&g0, j), s.rest_position(j), 1e-6));
    }
}

#[test]
fn tolerates_crlf_tabs_and_blank_lines() {
    let text = TINY.replace('\n', "\r\n\r\n").replace("  ", "\t");
    let (ch, clip) = parse(&text);
    assert_eq!(ch.skeleton.len(), 3);
    assert_eq!(clip.frame_count(), 2);
}

// ---- bad inputs ----

fn parse_err(text: &str) -> String {
    match parse_bvh(text, Path::new("/some/dir/bad_input.bvh"), "bad_input") {
        Ok(_) => panic!("expected an error"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains("bad_input.bvh"), "no file name in: {msg}");
            msg
        }
    }
}

fn assert_mentions(msg: &str, words: &[&str]) {
    let lower = msg.to_lowercase();
    assert!(
        words.iter().any(|w| lower.contains(&w.to_lowercase())),
        "message {msg:?} mentions none of {words:?}"
    );
}

#[test]
fn bad_truncated_in_hierarchy() {
    let cut = &TINY[..TINY.find("End Site").unwrap()];
    let msg = parse_err(cut);
    assert_mentions(&msg, &["truncated"]);
}

#[test]
fn bad_truncated_frames() {
    let msg = parse_err(&TINY.replace("Frames: 2", "Frames: 5"));
    assert_mentions(&msg, &["truncated"]);
    assert!(msg.contains('5') && msg.contains('2'), "{msg}");
}

#[test]
fn bad_truncated_after_motion() {
    let cut = &TINY[..TINY.find("Frames:").unwrap()];
    let msg = parse_err(cut);
    assert_mentions(&msg, &["truncated"]);
}

/// Lines after the declared frames are not frames of the take: the declared frames are read
/// and the rest is ignored with a note (QAvimator appends its key-frame table: a line per joint
/// of a count and the key frames, "3 12 40 55").
#[test]
fn lines_after_the_declared_frames_are_ignored_with_a_note() {
    let opts = BvhOptions::default();
    let (_, clip, decided) = parse_bvh_with_options(
        &TINY.replace("Frames: 2", "Frames: 1"),
        Path::new("t.bvh"),
        "t",
        opts,
    )
    .unwrap();
    assert_eq!(clip.frame_count(), 1);
    assert!(
        decided
            .notes
            .iter()
            .any(|n| n.contains("1 line after the 1 frames") && n.contains("miscount")),
        "{decided:?}"
    );
    let qavimator = format!("{TINY}2 12 40\n0\n1 7\n");
    let (_, clip, decided) =
        parse_bvh_with_options(&qavimator, Path::new("q.bvh"), "q", opts).unwrap();
    assert_eq!(clip.frame_count(), 2);
    assert!(
        decided.notes()[0].contains("3 lines after the 2 frames")
            && decided.notes()[0].contains("QAvimator"),
        "{decided:?}"
    );
    // Without trailing data, nothing to say.
    let (_, _, decided) = parse_bvh_with_options(TINY, Path::new("t.bvh"), "t", opts).unwrap();
    assert!(decided.notes.is_empty());
}

/// Line ends: LF, CR LF and a lone CR read the same.
#[test]
fn cr_only_and_crlf_line_ends_read_the_same() {
    let (a, ca) = parse(TINY);
    for text in [TINY.replace('\n', "\r\n"), TINY.replace('\n', "\r")] {
        let (b, cb) = parse(&text);
        assert_eq!(a.skeleton.names, b.skeleton.names);
        assert_eq!(ca.rotations, cb.rotations);
        assert_eq!(ca.translations, cb.translations);
    }
}

#[test]
fn bad_frame_value_count() {
    let msg = parse_err(&TINY.replace(
        "0.1 0.2 0.3 30 45 60 10 20 30",
        "0.1 0.2 0.3 30 45 60 10 20",
    ));
    assert_mentions(&msg, &["expected 9"]);
    assert_mentions(&msg, &["found 8"]);
    assert_mentions(&msg, &["frame 1"]);
    assert_mentions(&msg, &["line 20"]);
}

#[test]
fn bad_channel_count() {
    let msg = parse_err(&TINY.replace(
        "CHANNELS 3 Zrotation Xrotation Yrotation",
        "CHANNELS 2 Zrotation Xrotation",
    ));
    assert_mentions(&msg, &["channel count"]);
    assert_mentions(&msg, &["line 9"]);
}

#[test]
fn bad_unknown_channel() {
    let msg = parse_err(&TINY.replace(
        "CHANNELS 3 Zrotation Xrotation Yrotation",
        "CHANNELS 3 Zrotation Wrotation Yrotation",
    ));
    assert_mentions(&msg, &["unknown channel"]);
    assert!(msg.contains("Wrotation"), "{msg}");
}

#[test]
fn bad_nan_and_inf_values() {
    let msg = parse_err(&TINY.replace("30 45 60", "30 NaN 60"));
    assert_mentions(&msg, &["non-finite"]);
    let msg = parse_err(&TINY.replace("30 45 60", "30 inf 60"));
    assert_mentions(&msg, &["non-finite"]);
    let msg = parse_err(&TINY.replace("OFFSET 0.0 0.5 0.0", "OFFSET 0.0 nan 0.0"));
    assert_mentions(&msg, &["non-finite"]);
    let msg = parse_err(&TINY.replace("30 45 60", "30 4x5 60"));
    assert_mentions(&msg, &["not a number"]);
}

#[test]
fn bad_missing_motion() {
    let cut = &TINY[..TINY.find("MOTION").unwrap()];
    let msg = parse_err(cut);
    assert_mentions(&msg, &["missing MOTION"]);
}

#[test]
fn bad_frame_time() {
    let msg = parse_err(&TINY.replace("Frame Time: 0.033333", "Frame Time: 0"));
    assert_mentions(&msg, &["frame time"]);
    let msg = parse_err(&TINY.replace("Frame Time: 0.033333", "Frame Time: -0.01"));
    assert_mentions(&msg, &["frame time"]);
}

#[test]
fn bad_empty_hierarchy() {
    let msg = parse_err("HIERARCHY\nMOTION\nFrames: 1\nFrame Time: 0.1\n\n");
    assert_mentions(&msg, &["empty hierarchy"]);
    let msg = parse_err("");
    assert_mentions(&msg, &["empty"]);
}

#[test]
fn bad_unbalanced_braces() {
    // An extra '}' closes the root early.
    let msg = parse_err(&TINY.replacen("    }\n  }\n}", "    }\n  }\n}\n}", 1));
    assert_mentions(&msg, &["unbalanced"]);
    // A missing '}' leaves the root open when MOTION comes.
    let msg = parse_err(&TINY.replacen("    }\n  }\n}", "    }\n  }", 1));
    assert_mentions(&msg, &["unbalanced"]);
}

#[test]
fn bad_not_bvh() {
    let msg = parse_err("{\"asset\": {}}");
    assert_mentions(&msg, &["HIERARCHY"]);
}

#[test]
fn missing_file_is_an_error() {
    let e = load_bvh(Path::new("/nonexistent/dir/nothing_here.bvh")).unwrap_err();
    assert!(e.to_string().contains("nothing_here.bvh"));
}

// ---- real data ----

fn motions_dir() -> Option<PathBuf> {
    let dir = tangent_testkit::workspace().join("../shared/data/motions");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!("skipping: ../shared/data missing");
        None
    }
}

#[test]
fn real_motions_load() {
    let Some(dir) = motions_dir() else { return };
    let expected = [
        ("002_01", 171),
        ("002_08", 750),
        ("002_10", 1323),
        ("005_02", 562),
        ("005_03", 216),
    ];
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .bvh files in {}", dir.display());
    for path in &files {
        let t = Instant::now();
        let (ch, clip, _) = load_bvh(path).unwrap_or_else(|e| panic!("{e}"));
        let ms = t.elapsed().as_secs_f64() * 1000.0;
        let stem = path.file_stem().unwrap().to_str().unwrap();
        assert_eq!(ch.name, stem);
        assert_eq!(clip.name, stem);
        // The header is authoritative; compare with it and with the table above.
        let text = std::fs::read_to_string(path).unwrap();
        let declared: usize = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("Frames:"))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert_eq!(clip.frame_count(), declared, "{stem}");
        if let Some((_, n)) = expected.iter().find(|(s, _)| *s == stem) {
            assert_eq!(clip.frame_count(), *n, "{stem}");
        }
        let s = &ch.skeleton;
        assert!(s.len() > 50, "{stem}: {} joints", s.len());
        s.validate().unwrap();
        clip.validate(s.len()).unwrap();
        assert!((clip.fps - 60.0).abs() < 0.01, "{stem}: fps {}", clip.fps);
        assert!(clip.rotations.iter().all(|q| q.is_finite()));
        assert!(clip.translations.iter().all(|t| t.is_finite()));

        // Height of the frame-0 pose (a T-pose in these files), in metres.
        let g = global_pose(s, &clip, 0);
        let ys: Vec<f32> = g.iter().map(|m| m.translation.y).collect();
        let lo = ys.iter().cloned().fold(f32::INFINITY, f32::min);
        let hi = ys.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
        let height = hi - lo;
        println!(
            "{stem}: {} joints, {} frames, {:.1} ms, frame-0 height {height:.3} m (y {lo:.3}..{hi:.3}), rest extent {:.3} m",
            s.len(),
            clip.frame_count(),
            ms,
            ch.height()
        );
        assert!((1.2..2.2).contains(&height), "{stem}: height {height}");
        // Feet near the floor in frame 0.
        assert!(lo.abs() < 0.15, "{stem}: lowest joint at {lo}");
    }
}

/// Units given for a motion replace the decided ones (the artist's word over the skeleton's
/// size), say so, and are refused for a glTF, which is metres by its specification.
#[test]
fn motion_units_given_replace_the_decided_ones() {
    use tangent_core::io::conventions::Units;
    use tangent_core::io::load::load_motion_in;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tiny.bvh");
    std::fs::write(&path, TINY).unwrap();
    let height = |units| {
        let m = load_motion_in(&path, None, units).unwrap();
        let sk = &m.performer.skeleton;
        (0..sk.len())
            .map(|j| sk.rest_position(j).length())
            .fold(0.0f32, f32::max)
    };
    let metres = height(Some(Units::Metres));
    let inches = height(Some(Units::Inches));
    assert!(metres > 0.0);
    assert!(
        (inches / metres - 0.0254).abs() < 1e-4,
        "{inches} against {metres}"
    );
    let (_, _, decided) = load_bvh_in(&path, Some(Units::Inches)).unwrap();
    assert_eq!(decided.units, "inches, as asked");
    let glb = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/motions/clap.glb");
    let e = match load_motion_in(&glb, None, Some(Units::Centimetres)) {
        Ok(_) => panic!("units for a glTF are refused"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("clap.glb") && e.contains("BVH only"), "{e}");
    for (text, want) in [
        ("cm", Some(Units::Centimetres)),
        ("Inches", Some(Units::Inches)),
        ("metre", Some(Units::Metres)),
        ("MM", Some(Units::Millimetres)),
        ("feet", None),
    ] {
        assert_eq!(Units::parse(text), want, "{text}");
    }
}
