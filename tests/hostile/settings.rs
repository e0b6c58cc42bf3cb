//! Settings presets, sessions and bone maps that are wrong or out of range: each is refused
//! with one error line that names the file and the field (or the finding), before anything
//! large is allocated and without a hang; the real and built-in ones still load.

use super::common::{fails_naming, tangent, write};
use std::collections::BTreeMap;
use std::path::Path;
use tangent_core::io::bone_map_file::save_bone_map;
use tangent_core::io::load::load_character;
use tangent_core::limits::HOW_TO_RAISE;
use tangent_core::rig::bone_map::BoneMapFile;
use tangent_core::rig::BoneMap;

const SOURCE: &str = "builtin:slim";
const MOTION: &str = "builtin:clap";
const TARGET: &str = "builtin:heavy";

/// `tangent analyze` on the built-in scene with the preset `text` written as `name`: fails
/// naming the file and saying each of `what`.
fn analyze_with_settings(name: &str, text: &str, what: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), name, text.as_bytes());
    fails_naming(
        &[
            "analyze",
            "--source",
            SOURCE,
            "--motion",
            MOTION,
            "--target",
            TARGET,
            "--settings",
            &p,
        ],
        name,
        what,
    )
}

/// `tangent retarget` (solving) with the preset `text`: fails naming it and saying `what`.
fn retarget_with_settings(name: &str, text: &str, what: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), name, text.as_bytes());
    let out = dir.path().join("out.glb").display().to_string();
    let line = fails_naming(
        &[
            "retarget",
            "--source",
            SOURCE,
            "--motion",
            MOTION,
            "--target",
            TARGET,
            "--out",
            &out,
            "--settings",
            &p,
        ],
        name,
        what,
    );
    assert!(!Path::new(&out).exists(), "nothing was written");
    line
}

#[test]
fn a_misspelt_field_is_refused_and_named() {
    let line = analyze_with_settings(
        "typo.ron",
        "(weights: (penetraton: 200.0))",
        &[
            "bad settings",
            "`penetraton`",
            "(did you mean `penetration`?)",
        ],
    );
    assert!(line.contains("expected one of"), "{line}");
    // JSON presets too.
    analyze_with_settings(
        "typo.json",
        r#"{"solve": {"iteration": 10}}"#,
        &[
            "bad settings",
            "unknown field `iteration`",
            "(did you mean `iterations`?)",
        ],
    );
    // At the top level.
    analyze_with_settings(
        "top.ron",
        "(perceptoin: ())",
        &[
            "bad settings",
            "`perceptoin`",
            "(did you mean `perception`?)",
        ],
    );
}

#[test]
fn a_session_given_as_a_preset_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("take.tangent.ron");
    tangent_editor::session::Session::default()
        .save(&session)
        .unwrap();
    let p = session.display().to_string();
    fails_naming(
        &[
            "analyze",
            "--source",
            SOURCE,
            "--motion",
            MOTION,
            "--target",
            TARGET,
            "--settings",
            &p,
        ],
        "take.tangent.ron",
        &["bad settings", "`scene`", "this looks like a session"],
    );
}

#[test]
fn a_nan_weight_is_refused() {
    // It gave 0 iterations and `total: null`.
    analyze_with_settings(
        "nan.ron",
        "(weights: (dmi: NaN))",
        &["bad settings: weights.dmi is NaN: allowed a number in [0, 1000000]"],
    );
    retarget_with_settings(
        "inf.ron",
        "(weights: (contact: inf))",
        &["bad settings: weights.contact is inf: allowed a number in [0, 1000000]"],
    );
}

#[test]
fn a_negative_penetration_weight_is_refused() {
    // It pushed the arms into the body (46.8 % penetration).
    retarget_with_settings(
        "negative.ron",
        "(weights: (penetration: -200.0))",
        &["bad settings: weights.penetration is -200.0: allowed a number in [0, 1000000]"],
    );
}

#[test]
fn no_targets_per_part_is_refused() {
    // L = 0 gave 0 pairs and a "converged" solve with no warning.
    retarget_with_settings(
        "l0.ron",
        "(perception: (pairs: (targets_per_part: 0)))",
        &[&format!(
            "bad settings: perception.pairs.targets_per_part is 0: allowed 1..=1000 ({HOW_TO_RAISE})"
        )],
    );
}

#[test]
fn a_sensor_density_past_the_limit_is_refused() {
    // 100 × 100 hung.
    analyze_with_settings(
        "dense.ron",
        "(perception: (sensors: (l_count: 100, phi_count: 100)))",
        &[&format!(
            "bad settings: perception.sensors.l_count × phi_count: 100 × 100 = 10000 sensors per bone: allowed at most 256 ({HOW_TO_RAISE})"
        )],
    );
    // 65536² wraps to 0 in u32: refused for its range, not taken as 0 sensors.
    analyze_with_settings(
        "wrap.ron",
        "(perception: (sensors: (l_count: 65536, phi_count: 65536)))",
        &["bad settings: perception.sensors.l_count is 65536: allowed 1..=256"],
    );
    analyze_with_settings(
        "zero.ron",
        "(perception: (sensors: (phi_count: 0)))",
        &["perception.sensors.phi_count is 0: allowed 1..=256"],
    );
}

#[test]
fn too_many_pair_frames_are_refused_before_the_pairs_are_chosen() {
    // 16 × 16 is the most sensors a bone may have; with L = 1000 the built-in clap asks for
    // far more than the limit of pair-frames: refused before pair selection (which took 38 s
    // here at 32 × 32 with L = 20), naming the preset.
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "densest.ron",
        b"(perception: (sensors: (l_count: 16, phi_count: 16), pairs: (targets_per_part: 1000)))",
    );
    let start = std::time::Instant::now();
    let line = fails_naming(
        &[
            "analyze",
            "--source",
            SOURCE,
            "--motion",
            MOTION,
            "--target",
            TARGET,
            "--settings",
            &p,
        ],
        "densest.ron",
        &[
            "pair-frames: allowed at most 60000000",
            "fewer targets per part, fewer sensors or a shorter clip",
        ],
    );
    assert!(
        start.elapsed() < std::time::Duration::from_secs(20),
        "{line} took {:?}",
        start.elapsed()
    );
}

#[test]
fn a_sensor_density_on_the_command_line_is_refused() {
    // `sensors --l 3000` ran out of memory.
    fails_naming(
        &["sensors", SOURCE, "--l", "3000"],
        "--l 3000",
        &[&format!(
            "--l 3000 --phi 4: l_count is 3000: allowed 1..=256 ({HOW_TO_RAISE})"
        )],
    );
    fails_naming(
        &["sensors", SOURCE, "--l", "65536", "--phi", "65536"],
        "--l 65536",
        &["l_count is 65536: allowed 1..=256"],
    );
    fails_naming(
        &["sensors", SOURCE, "--l", "64", "--phi", "64"],
        "--l 64",
        &["l_count × phi_count: 64 × 64 = 4096 sensors per bone: allowed at most 256"],
    );
    fails_naming(
        &["sensors", SOURCE, "--l", "0"],
        "--l 0",
        &["l_count is 0: allowed 1..=256"],
    );
}

#[test]
fn a_huge_solver_memory_is_refused() {
    // It panicked with "capacity overflow".
    retarget_with_settings(
        "memory.ron",
        "(solve: (memory: 18446744073709551615))",
        &[&format!(
            "bad settings: solve.memory is 18446744073709551615: allowed 1..=256 ({HOW_TO_RAISE})"
        )],
    );
    retarget_with_settings(
        "iterations.ron",
        "(solve: (iterations: 18446744073709551615))",
        &["bad settings: solve.iterations is 18446744073709551615: allowed 0..=100000"],
    );
}

/// The detected map of the target body, as joint names.
fn target_map() -> BoneMapFile {
    let skeleton = load_character(Path::new(TARGET))
        .unwrap()
        .character
        .skeleton;
    BoneMap::detect(&skeleton).to_file(&skeleton)
}

fn write_map(dir: &Path, name: &str, map: &BoneMapFile) -> String {
    let text = ron::ser::to_string_pretty(map, Default::default()).unwrap();
    write(dir, name, text.as_bytes())
}

/// `tangent analyze` on the built-in scene with `--target-map` from `edit` of the detected
/// map: fails naming the map file, the body it is for and each of `what`.
fn target_map_fails(edit: impl FnOnce(&mut BTreeMap<String, String>), what: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mut map = target_map();
    edit(&mut map.bones);
    let p = write_map(dir.path(), "edited.ron", &map);
    let mut all = vec!["bone map for the target builtin:heavy: "];
    all.extend_from_slice(what);
    fails_naming(
        &[
            "analyze",
            "--source",
            SOURCE,
            "--motion",
            MOTION,
            "--target",
            TARGET,
            "--target-map",
            &p,
        ],
        "edited.ron",
        &all,
    )
}

#[test]
fn the_detected_map_written_and_read_back_is_used() {
    let dir = tempfile::tempdir().unwrap();
    let skeleton = load_character(Path::new(TARGET))
        .unwrap()
        .character
        .skeleton;
    let p = dir.path().join("heavy.ron");
    save_bone_map(&BoneMap::detect(&skeleton), &skeleton, &p).unwrap();
    let (out, _) = tangent(&[
        "analyze",
        "--source",
        SOURCE,
        "--motion",
        MOTION,
        "--target",
        TARGET,
        "--target-map",
        &p.display().to_string(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
}

#[test]
fn a_map_with_the_sides_swapped_is_refused() {
    let line = target_map_fails(
        |bones| {
            for part in ["shoulder", "upper_arm", "forearm", "hand"] {
                let (l, r) = (format!("left_{part}"), format!("right_{part}"));
                let (jl, jr) = (bones[&l].clone(), bones[&r].clone());
                bones.insert(l, jr);
                bones.insert(r, jl);
            }
        },
        &[
            "left_shoulder (",
            "is to the character's right of right_shoulder",
            "(facing +Z by the toes): left and right are swapped",
            "(and 1 more); fix the map",
        ],
    );
    assert!(!line.contains("chain broken"), "{line}");
}

#[test]
fn a_map_with_a_broken_chain_is_refused() {
    // The left hand on the right arm's hand joint: not below the left forearm.
    target_map_fails(
        |bones| {
            let right = bones.remove("right_hand").unwrap();
            bones.insert("left_hand".into(), right);
        },
        &["chain broken: left_hand (", "is not below left_forearm ("],
    );
}

#[test]
fn a_map_with_the_hips_on_a_toe_is_refused() {
    let line = target_map_fails(
        |bones| {
            let toe = bones.remove("left_toe").unwrap();
            bones.insert("hips".into(), toe);
        },
        &["chain broken: spine (", "is not below hips ("],
    );
    assert!(line.contains("left_thigh"), "{line}");
}

#[test]
fn a_copy_error_about_the_source_names_the_source_map() {
    // The issue: "an error about the source names the target". A source map that shares too
    // few bones with the target is the source map's fault.
    let dir = tempfile::tempdir().unwrap();
    let skeleton = load_character(Path::new(MOTION))
        .unwrap()
        .character
        .skeleton;
    let mut map = BoneMap::detect(&skeleton).to_file(&skeleton);
    map.bones
        .retain(|b, _| ["hips", "neck", "left_thigh", "right_thigh"].contains(&b.as_str()));
    let p = write_map(dir.path(), "thin.ron", &map);
    let line = fails_naming(
        &[
            "analyze",
            "--source",
            MOTION,
            "--target",
            TARGET,
            "--source-map",
            &p,
        ],
        "thin.ron",
        &["the two bone maps share only 4 profile bones; at least 6 are needed"],
    );
    assert!(!line.contains(TARGET), "{line}");
}
