//! The `tangent` binary: clear one-line errors and a non-zero exit on bad input, never a
//! panic; inspect and retarget on real files.

use tangent_testkit as common;

use std::path::Path;
use std::process::{Command, Output};

fn tangent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tangent"))
        .args(args)
        .output()
        .expect("run tangent")
}

/// `tangent inspect <path> --json`, which must succeed.
fn inspect_json(path: &Path) -> serde_json::Value {
    let out = tangent(&["inspect", path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The command fails with one error line that names `file` and contains `what`.
fn fails_naming(args: &[&str], file: &str, what: &str) {
    let out = tangent(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error line: {err}"));
    assert!(
        line.contains(file) && line.contains(what),
        "{args:?}: {line}"
    );
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.display().to_string()
}

#[test]
fn bad_files_give_one_clear_error_and_a_non_zero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let magic = write(d, "magic.glb", b"GLTF\x02\0\0\0\x14\0\0\0\0\0\0\0\0\0\0\0");
    fails_naming(&["inspect", &magic], "magic.glb", "magic");
    let trunc = write(d, "trunc.glb", b"glTF\x02\0\0\0\xff\0\0\0");
    fails_naming(&["inspect", &trunc], "trunc.glb", "truncated");
    let noskin = write(
        d,
        "noskin.gltf",
        br#"{"asset":{"version":"2.0"},"nodes":[{"name":"a"}]}"#,
    );
    fails_naming(&["inspect", &noskin], "noskin.gltf", "no skin");
    let escape = write(
        d,
        "escape.gltf",
        br#"{"asset":{"version":"2.0"},"buffers":[{"uri":"../../etc/passwd","byteLength":4}],"nodes":[{}],"skins":[{"joints":[0]}]}"#,
    );
    fails_naming(&["inspect", &escape], "escape.gltf", "outside");
    let bvh = write(
        d,
        "channels.bvh",
        b"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 4 Xposition Yposition Zposition Zrotation\n End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033\n0 0 0 0\n",
    );
    fails_naming(&["inspect", &bvh], "channels.bvh", "channel");
    let nan = write(
        d,
        "nan.bvh",
        b"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033\n0 nan 0\n",
    );
    fails_naming(&["inspect", &nan], "nan.bvh", "non-finite");
    fails_naming(&["inspect", "/no/such/file.glb"], "file.glb", "cannot read");
    let txt = write(d, "notes.txt", b"hello");
    fails_naming(&["inspect", &txt], "notes.txt", "unknown");
}

#[test]
fn inspect_json_reports_joints_meshes_animations_and_the_bone_map() {
    let Some(path) = common::character("CesiumMan.glb") else {
        return;
    };
    let v = inspect_json(&path);
    assert_eq!(v["joints"].as_array().unwrap().len(), 19);
    assert_eq!(v["vertices"], 3273);
    assert_eq!(v["animations"][0]["frames"].as_u64().unwrap(), 48);
    assert!(v["bone_map"]["bones"].as_array().unwrap().len() == 22);
    assert!(v["bone_map"]["unmapped"].is_array());
}

#[test]
fn retarget_writes_glb_and_report_and_refuses_to_overwrite_an_input() {
    let (Some(src), Some(m), Some(t)) = (
        common::character("MH_adult_male_cmu_rig.glb"),
        common::motion("005_03.bvh"),
        common::character("MH_child_mixamo_rig.glb"),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let report = dir.path().join("r.json");
    let (s, m, t) = (
        src.to_str().unwrap(),
        m.to_str().unwrap(),
        t.to_str().unwrap(),
    );
    let o = tangent(&[
        "retarget",
        "--source",
        s,
        "--motion",
        m,
        "--target",
        t,
        "--out",
        out.to_str().unwrap(),
        "--mode",
        "copy",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["frames"], 216);
    assert_eq!(r["joints_mapped"], 22);
    assert_eq!(r["mode"], "copy");
    assert!(r["seconds"].as_f64().unwrap() > 0.0);
    assert!(out.is_file());
    // The output may not be an input.
    let before = std::fs::read(t).unwrap();
    fails_naming(
        &[
            "retarget", "--source", s, "--motion", m, "--target", t, "--out", t,
        ],
        "MH_child_mixamo_rig.glb",
        "refusing",
    );
    assert_eq!(std::fs::read(t).unwrap(), before, "input untouched");
}

#[test]
fn analyze_reports_the_measures_of_source_and_copy_on_the_default_scene() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("a.json");
    let o = tangent(&[
        "analyze",
        "--source",
        "builtin:slim",
        "--motion",
        "builtin:clap",
        "--target",
        "builtin:heavy",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    for side in ["source", "copy"] {
        for key in [
            "penetration_pct",
            "contact_error",
            "pose_change_deg",
            "jitter",
        ] {
            assert!(r[side].get(key).is_some(), "{side}.{key} missing");
        }
        assert_eq!(
            r[side]["per_frame"]["penetration_pct"]
                .as_array()
                .unwrap()
                .len(),
            r["frames"].as_u64().unwrap() as usize
        );
    }
    assert!(r["sensors"]["source_valid"].as_u64().unwrap() > 250);
    assert!(r["sensors"]["target_valid"].as_u64().unwrap() > 250);
    assert!(r["pairs"].as_u64().unwrap() > 1000);
    // The copy onto the heavy body penetrates more than the slim source does.
    assert!(
        r["copy"]["penetration_pct"].as_f64().unwrap()
            > r["source"]["penetration_pct"].as_f64().unwrap()
    );
}

#[test]
fn inspect_says_the_units_and_up_it_decided_for_a_gltf_and_why() {
    use common::gltf_spelling::{respell_gltf, GltfSpelling};
    let dir = tempfile::tempdir().unwrap();
    let slim = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/characters/slim.glb");
    let conventions = |path: &Path| -> Vec<String> {
        inspect_json(path)["conventions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap().to_string())
            .collect()
    };
    let plain = conventions(&slim);
    assert!(
        plain[0].starts_with("units: metres, as glTF is")
            && plain[1].starts_with("up: +Y, as glTF is"),
        "{plain:?}"
    );
    // Lying along Z at a hundred times its size: scaled to metres and stood up, each said.
    let odd = respell_gltf(
        &slim,
        &GltfSpelling {
            reverse_nodes: false,
            armature: glam::Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
            armature_scale: 100.0,
            compensate: false,
        },
        dir.path(),
        "slim_z_up_cm",
    );
    let odd = conventions(&odd);
    assert!(
        odd[0].starts_with("units: centimetres") && odd[0].contains("scaled to metres"),
        "{odd:?}"
    );
    assert!(
        odd[1].starts_with("up: +Z") && odd[1].contains("turned to Y up"),
        "{odd:?}"
    );
}

#[test]
fn inspect_shows_what_the_bvh_importer_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trail.bvh");
    // One frame, then a key-frame table as QAvimator writes it.
    std::fs::write(
        &path,
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033\n0 90 0 0 0 0 0 0 0\n2 12 40\n0\n",
    )
    .unwrap();
    let v = inspect_json(&path);
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("2 lines after the 1 frames") && w.contains("ignored")),
        "{warnings:?}"
    );
}
