//! glTF and BVH files that break their formats or ask for too much: each gives one clear error
//! line that names the file, within 4 GB and the time limit, never a panic, an abort or a hang.
//! Every case of issue 12 that concerns reading a file is here.

use super::common::{clap, fails_naming, glb_join, tangent, write};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// `tangent inspect` on `bytes` written as `name` fails naming the file and saying `what`.
fn inspect_fails(name: &str, bytes: &[u8], what: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), name, bytes);
    fails_naming(&["inspect", &p], name, what)
}

/// The clap motion with `edit` applied to its JSON.
fn clap_with(edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let (mut j, bin) = clap();
    edit(&mut j);
    glb_join(&j, &bin)
}

fn accessor_of_attribute(j: &Value, attribute: &str) -> usize {
    j["meshes"][0]["primitives"][0]["attributes"][attribute]
        .as_u64()
        .unwrap() as usize
}

#[test]
fn the_clap_motion_itself_loads() {
    // The base every glTF case below edits: it must load, or the cases prove nothing.
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "clap.glb", &clap_with(|_| {}));
    let (out, _) = tangent(&["inspect", &p]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn accessor_types_the_gltf_crate_would_panic_on_are_refused() {
    let set = |attr: &'static str, component: u32| {
        move |j: &mut Value| {
            let a = accessor_of_attribute(j, attr);
            j["accessors"][a]["componentType"] = json!(component);
        }
    };
    // WEIGHTS_0 as UNSIGNED_INT and as BYTE.
    inspect_fails(
        "w_uint.glb",
        &clap_with(set("WEIGHTS_0", 5125)),
        &["WEIGHTS_0", "UNSIGNED_INT", "glTF allows"],
    );
    inspect_fails(
        "w_byte.glb",
        &clap_with(set("WEIGHTS_0", 5120)),
        &["WEIGHTS_0", "BYTE"],
    );
    // JOINTS_0 as FLOAT, POSITION as VEC2.
    inspect_fails(
        "j_float.glb",
        &clap_with(set("JOINTS_0", 5126)),
        &["JOINTS_0", "FLOAT"],
    );
    inspect_fails(
        "p_vec2.glb",
        &clap_with(|j| {
            let a = accessor_of_attribute(j, "POSITION");
            j["accessors"][a]["type"] = json!("VEC2");
        }),
        &["POSITION", "VEC2"],
    );
    // Indices as SHORT.
    inspect_fails(
        "i_short.glb",
        &clap_with(|j| {
            let a = j["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
            j["accessors"][a]["componentType"] = json!(5122);
        }),
        &["indices", "SHORT"],
    );
    // TEXCOORD_0 as UNSIGNED_INT: a new accessor over the positions' view.
    inspect_fails(
        "uv_uint.glb",
        &clap_with(|j| {
            let p = accessor_of_attribute(j, "POSITION");
            let mut uv = j["accessors"][p].clone();
            uv["type"] = json!("VEC2");
            uv["componentType"] = json!(5125);
            uv.as_object_mut().unwrap().remove("min");
            uv.as_object_mut().unwrap().remove("max");
            let arr = j["accessors"].as_array_mut().unwrap();
            arr.push(uv);
            let n = arr.len() - 1;
            j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(n);
        }),
        &["TEXCOORD_0", "UNSIGNED_INT"],
    );
    // Inverse bind matrices as MAT3.
    inspect_fails(
        "ibm_mat3.glb",
        &clap_with(|j| {
            let a = j["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize;
            j["accessors"][a]["type"] = json!("MAT3");
        }),
        &["inverseBindMatrices", "MAT3"],
    );
    // A rotation output as UNSIGNED_INT, an input as VEC2.
    let rotation_sampler = |j: &Value| {
        let ch = j["animations"][0]["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["target"]["path"] == "rotation")
            .unwrap()
            .clone();
        ch["sampler"].as_u64().unwrap() as usize
    };
    inspect_fails(
        "rot_uint.glb",
        &clap_with(|j| {
            let s = rotation_sampler(j);
            let a = j["animations"][0]["samplers"][s]["output"]
                .as_u64()
                .unwrap() as usize;
            j["accessors"][a]["componentType"] = json!(5125);
        }),
        &["output", "UNSIGNED_INT"],
    );
    inspect_fails(
        "in_vec2.glb",
        &clap_with(|j| {
            let s = rotation_sampler(j);
            let a = j["animations"][0]["samplers"][s]["input"].as_u64().unwrap() as usize;
            j["accessors"][a]["type"] = json!("VEC2");
        }),
        &["input", "VEC2"],
    );
}

#[test]
fn indices_out_of_range_and_unknown_paths_are_refused() {
    inspect_fails(
        "pos_oob.glb",
        &clap_with(|j| j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(999)),
        &["POSITION"],
    );
    inspect_fails(
        "node9999.glb",
        &clap_with(|j| j["animations"][0]["channels"][0]["target"]["node"] = json!(9999)),
        &["9999"],
    );
    inspect_fails(
        "bogus.glb",
        &clap_with(|j| j["animations"][0]["channels"][0]["target"]["path"] = json!("bogus")),
        &["bogus"],
    );
}

#[test]
fn the_khronos_unresolved_positions_file_is_refused() {
    // The validator's `mesh/unresolved_positions.gltf`: POSITION names an accessor that does not
    // exist.
    let gltf = json!({
        "asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}]
    });
    inspect_fails(
        "unresolved_positions.gltf",
        gltf.to_string().as_bytes(),
        &["POSITION"],
    );
}

#[test]
fn absurd_inverse_bind_matrices_are_refused() {
    let (j, mut bin) = clap();
    let a = j["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize;
    let view = j["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
    let off = j["bufferViews"][view]["byteOffset"].as_u64().unwrap_or(0) as usize
        + j["accessors"][a]["byteOffset"].as_u64().unwrap_or(0) as usize;
    let mut zero = bin.clone();
    zero[off..off + 64].fill(0);
    inspect_fails(
        "ibm_zero.glb",
        &glb_join(&j, &zero),
        &["inverse bind matrix 0", "singular or absurd"],
    );
    // Scale 1e30 on the diagonal of the first matrix.
    for k in [0usize, 5, 10] {
        bin[off + 4 * k..off + 4 * k + 4].copy_from_slice(&1e30f32.to_le_bytes());
    }
    inspect_fails(
        "ibm_huge.glb",
        &glb_join(&j, &bin),
        &["inverse bind matrix 0", "singular or absurd"],
    );
}

#[test]
fn a_body_without_triangles_is_refused_on_loading() {
    // Every index accessor cut to two indices: no triangle is left.
    let bytes = clap_with(|j| {
        let a = j["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
        j["accessors"][a]["count"] = json!(2);
    });
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "flat.glb", &bytes);
    // A skin and a clip with no mesh is an animation library: inspect lists it as a motion;
    // as a body it is refused.
    let (listed, _) = tangent(&["inspect", &p]);
    assert!(listed.status.success(), "{listed:?}");
    let text = String::from_utf8_lossy(&listed.stdout);
    assert!(text.contains("flat.glb (motion)"), "{text}");
    let out = dir.path().join("out.glb").display().to_string();
    for cmd in [
        vec![
            "retarget",
            "--source",
            &p,
            "--target",
            "builtin:heavy",
            "--out",
            &out,
            "--mode",
            "copy",
        ],
        vec![
            "analyze",
            "--source",
            "builtin:slim",
            "--motion",
            "builtin:clap",
            "--target",
            &p,
        ],
    ] {
        fails_naming(&cmd, "flat.glb", &["no mesh with triangles"]);
    }
}

#[test]
fn key_times_far_out_are_refused_before_the_clip_is_allocated() {
    // One key moved to 1e9 s, to 1e6 s, and keys spanning ±3e38 (an infinite span).
    let (j, bin) = clap();
    let input = j["animations"][0]["samplers"][0]["input"].as_u64().unwrap() as usize;
    let view = j["accessors"][input]["bufferView"].as_u64().unwrap() as usize;
    let count = j["accessors"][input]["count"].as_u64().unwrap() as usize;
    let off = j["bufferViews"][view]["byteOffset"].as_u64().unwrap_or(0) as usize
        + j["accessors"][input]["byteOffset"].as_u64().unwrap_or(0) as usize;
    for (name, first, last) in [
        ("t1e9.glb", None, 1e9f32),
        ("t1e6.glb", None, 1e6),
        ("t3e38.glb", Some(-3e38f32), 3e38),
    ] {
        let mut b = bin.clone();
        let at = off + 4 * (count - 1);
        b[at..at + 4].copy_from_slice(&last.to_le_bytes());
        if let Some(f) = first {
            b[off..off + 4].copy_from_slice(&f.to_le_bytes());
        }
        let mut jj = j.clone();
        jj["accessors"][input]["max"] = json!([last]);
        if let Some(f) = first {
            jj["accessors"][input]["min"] = json!([f]);
        }
        inspect_fails(name, &glb_join(&jj, &b), &["keys span", "over the limit"]);
    }
}

/// A glTF of `n` nodes in one chain, stored leaf first (node `i`'s child is node `i - 1`), with
/// the chain's nodes as the joints of a skin when `skinned`.
fn chain(n: usize, skinned: bool) -> Vec<u8> {
    let mut nodes: Vec<Value> = (0..n)
        .map(|i| {
            let mut node = json!({"translation": [0.0, 0.01, 0.0]});
            if i > 0 {
                node["children"] = json!([i - 1]);
            }
            node
        })
        .collect();
    let mut root = json!({"asset": {"version": "2.0"}, "scenes": [{"nodes": [n - 1]}]});
    if skinned {
        nodes.push(json!({"skin": 0}));
        root["skins"] = json!([{"joints": (0..n).collect::<Vec<_>>()}]);
    }
    root["nodes"] = Value::Array(nodes);
    root.to_string().into_bytes()
}

#[test]
fn long_node_chains_take_linear_time_and_no_stack() {
    // The 100,000-node chain overflowed the stack, and 70,000 nodes took 20 s.
    let start = Instant::now();
    inspect_fails("chain100k.gltf", &chain(100_000, false), &["no skin"]);
    let took = start.elapsed();
    assert!(
        took < Duration::from_secs(10),
        "100,000 nodes took {took:?}"
    );
    // As joints: more than the skeleton limit (and than u16 joint indices hold).
    inspect_fails(
        "joints70k.gltf",
        &chain(70_000, true),
        &["joints in the skeleton", "over the limit"],
    );
}

#[test]
fn a_buffer_naming_a_fifo_is_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("data.bin");
    let c = std::ffi::CString::new(fifo.display().to_string()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let gltf = json!({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "data.bin", "byteLength": 16}],
        "nodes": [{}],
        "scenes": [{"nodes": [0]}]
    });
    let p = write(dir.path(), "fifo.gltf", gltf.to_string().as_bytes());
    fails_naming(
        &["inspect", &p],
        "fifo.gltf",
        &["data.bin", "not a regular file"],
    );
    // The same for a FIFO given as the file itself.
    let fake = dir.path().join("pipe.bvh");
    std::fs::rename(&fifo, &fake).unwrap();
    fails_naming(
        &["inspect", &fake.display().to_string()],
        "pipe.bvh",
        &["not a regular file"],
    );
}

const BVH_HEAD: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\n";

#[test]
fn bvh_frame_counts_are_bounded_before_anything_is_allocated() {
    // 2^64 - 1 frames: was "capacity overflow".
    let text = format!("{BVH_HEAD}Frames: 18446744073709551615\nFrame Time: 0.0333\n0 0 0 0 0 0\n");
    inspect_fails(
        "huge.bvh",
        text.as_bytes(),
        &["18446744073709551615", "over the limit"],
    );
    // 100,000,000 frames declared over ten lines: allocated 122 GB.
    let mut text = format!("{BVH_HEAD}Frames: 100000000\nFrame Time: 0.0333\n");
    for _ in 0..10 {
        text.push_str("0 0 0 0 0 0\n");
    }
    inspect_fails("many.bvh", text.as_bytes(), &["over the limit"]);
    // Under the limit but far more than the file holds: reserved only as far as the text goes,
    // then refused as truncated.
    let mut text = format!("{BVH_HEAD}Frames: 900000\nFrame Time: 0.001\n");
    for _ in 0..10 {
        text.push_str("0 0 0 0 0 0\n");
    }
    inspect_fails("short.bvh", text.as_bytes(), &["truncated", "900000"]);
}

#[test]
fn bvh_joint_counts_are_bounded() {
    // 200,000 joints in one chain took over 20 s.
    let n = 200_000;
    let mut text = String::from(
        "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n",
    );
    for i in 1..n {
        text.push_str(&format!(
            "JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        ));
    }
    for _ in 0..n {
        text.push_str("}\n");
    }
    text.push_str("MOTION\nFrames: 1\nFrame Time: 0.0333\n");
    text.push_str(&"0 ".repeat(3 * n));
    text.push('\n');
    let start = Instant::now();
    inspect_fails(
        "deep.bvh",
        text.as_bytes(),
        &["joints and end sites", "over the limit"],
    );
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "took {:?}",
        start.elapsed()
    );
}

#[test]
fn the_largest_skeleton_allowed_loads_in_seconds() {
    // A BVH chain just under the joint limit: a correct result, not an error, and fast (the
    // quadratic walks are gone).
    let n = tangent_core::limits::JOINTS - 1; // the end site makes it JOINTS
    let mut text = String::from("HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    for i in 1..n {
        text.push_str(&format!(
            "JOINT j{i}\n{{\nOFFSET 0 0.001 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        ));
    }
    text.push_str("End Site\n{\nOFFSET 0 0.001 0\n}\n");
    for _ in 0..n {
        text.push_str("}\n");
    }
    text.push_str("MOTION\nFrames: 2\nFrame Time: 0.0333\n");
    for _ in 0..2 {
        text.push_str(&"0 ".repeat(3 * n + 3));
        text.push('\n');
    }
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "big.bvh", text.as_bytes());
    let start = Instant::now();
    let (out, _) = tangent(&["inspect", &p]);
    let took = start.elapsed();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains(&format!("{} joints", n + 1)),
        "{}",
        &stdout[..stdout.len().min(300)]
    );
    assert!(took < Duration::from_secs(20), "took {took:?}");
}

#[test]
fn a_huge_image_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.png").display().to_string();
    let line = fails_naming(
        &[
            "render",
            "--source",
            "builtin:slim",
            "--motion",
            "builtin:clap",
            "--target",
            "builtin:heavy",
            "--out",
            &out,
            "--width",
            "100000",
            "--height",
            "100000",
        ],
        "--width",
        &["8192"],
    );
    assert!(!std::path::Path::new(&out).exists(), "{line}");
}

#[test]
fn buffers_cannot_multiply_the_file() {
    // Every buffer without a URI got its own copy of the BIN chunk: 50 of them on a 100 MB
    // chunk aborted. Only buffer 0 may use it.
    let bytes = clap_with(|j| {
        let b = j["buffers"].as_array_mut().unwrap();
        for _ in 0..3 {
            b.push(json!({"byteLength": 16}));
        }
    });
    inspect_fails("bins.glb", &bytes, &["only buffer 0"]);
}

#[test]
fn accessor_counts_are_bounded_before_any_data_is_read() {
    // Counts far over the limits, on accessors whose data is not there: refused for the count,
    // before the data would be read (a 441 MB file of indices aborted at 1.6 GB).
    let count = |attr: Option<&'static str>, n: u64| {
        move |j: &mut Value| {
            let a = match attr {
                Some(a) => accessor_of_attribute(j, a),
                None => j["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize,
            };
            j["accessors"][a]["count"] = json!(n);
        }
    };
    inspect_fails(
        "verts.glb",
        &clap_with(count(Some("POSITION"), 5_000_000)),
        &["vertices", "over the limit"],
    );
    inspect_fails(
        "idx.glb",
        &clap_with(count(None, 30_000_000)),
        &["triangle indices", "over the limit"],
    );
    inspect_fails(
        "keys.glb",
        &clap_with(|j| {
            let a = j["animations"][0]["samplers"][0]["input"].as_u64().unwrap() as usize;
            j["accessors"][a]["count"] = json!(2_000_000);
        }),
        &["keys", "over the limit"],
    );
}

#[test]
fn a_take_too_long_to_retarget_is_refused_before_the_copy() {
    // Within every import limit (inspect reads it), but a retarget holds every frame several
    // times over: 1,000,000 frames of 26 joints aborted after 10 s. 200,000 frames are refused
    // by the scene limit before anything of the scene is built.
    let frames = tangent_core::limits::SCENE_FRAMES * 2;
    let mut text = format!("{BVH_HEAD}Frames: {frames}\nFrame Time: 0.001\n");
    for _ in 0..frames {
        text.push_str("0 0 0 0 0 0\n");
    }
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "long.bvh", text.as_bytes());
    let (out, _) = tangent(&["inspect", &p]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o = dir.path().join("o.glb").display().to_string();
    fails_naming(
        &[
            "retarget",
            "--source",
            "builtin:slim",
            "--motion",
            &p,
            "--target",
            "builtin:heavy",
            "--mode",
            "copy",
            "--out",
            &o,
        ],
        "long.bvh",
        &["frames to retarget", "over the limit"],
    );
}
