//! glTF import on the real characters in ../shared/data and on broken files.

use tangent_testkit as common;

use tangent_core::io::gltf_import::{load_gltf, parse_gltf};
use tangent_core::rig::fk;

#[test]
fn every_shared_character_loads_with_sane_numbers() {
    let Some(dir) = common::shared_data() else {
        return;
    };
    // file, vertices, triangles, joints at least, height range (m), animations
    let expect = [
        (
            "MH_adult_male_cmu_rig.glb",
            13_380,
            26_756,
            31,
            (1.65, 1.80),
            0,
        ),
        (
            "MH_short_heavy_female_game_engine_rig.glb",
            13_380,
            26_756,
            53,
            (1.35, 1.47),
            0,
        ),
        (
            "MH_child_mixamo_rig.glb",
            13_380,
            26_756,
            52,
            (1.25, 1.37),
            0,
        ),
        ("CesiumMan.glb", 3_273, 0, 19, (1.2, 2.0), 1),
        ("RobotExpressive.glb", 0, 0, 43, (0.5, 10.0), 14),
    ];
    for (file, verts, tris, joints, (hlo, hhi), anims) in expect {
        let path = dir.join("characters").join(file);
        let a = load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
        let c = &a.character;
        eprintln!(
            "{file}: {} joints, {} meshes, {} verts, {} tris, height {:.3}, {} clips {:?}, warnings {:?}",
            c.skeleton.len(),
            c.meshes.len(),
            c.vertex_count(),
            c.triangle_count(),
            c.height(),
            a.clips.len(),
            a.clips.iter().map(|k| (k.name.clone(), k.frame_count(), k.fps)).collect::<Vec<_>>(),
            a.warnings
        );
        if verts > 0 {
            assert_eq!(c.vertex_count(), verts, "{file}");
        }
        if tris > 0 {
            assert_eq!(c.triangle_count(), tris, "{file}");
        }
        assert!(
            c.skeleton.len() >= joints,
            "{file}: {} joints",
            c.skeleton.len()
        );
        assert!(
            c.height() > hlo && c.height() < hhi,
            "{file}: height {}",
            c.height()
        );
        assert_eq!(a.clips.len(), anims, "{file}");
        c.skeleton.validate().unwrap();
        for m in &c.meshes {
            for w in &m.weights {
                let s: f32 = w.iter().sum();
                assert!((s - 1.0).abs() < 1e-4, "{file}: weights sum {s}");
            }
        }
        // Y up: a standing body is taller than it is deep.
        let (lo, hi) = c.rest_bounds();
        let ext = hi - lo;
        assert!(ext.y > ext.z, "{file}: extent {ext} is not Y-up");
        for clip in &a.clips {
            clip.validate(c.skeleton.len()).unwrap();
            let g = fk::global_pose(&c.skeleton, clip, clip.frame_count() / 2);
            assert!(g.iter().all(|m| m.is_finite()));
        }
    }
}

#[test]
fn rest_skinning_reproduces_the_bind_mesh() {
    // Skinning with the rest pose must give back the stored (bind) positions.
    let Some(path) = common::character("MH_child_mixamo_rig.glb") else {
        return;
    };
    let a = load_gltf(&path).unwrap();
    let s = &a.character.skeleton;
    let mut skin = vec![glam::Affine3A::IDENTITY; s.len()];
    fk::skin_matrices_into(s, &s.global_rest, &mut skin);
    let m = &a.character.meshes[0];
    let mut out = vec![glam::Vec3::ZERO; m.positions.len()];
    tangent_core::rig::skinning::skin_positions_into(m, &skin, &mut out);
    let worst = out
        .iter()
        .zip(&m.positions)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "worst {worst}");
}

fn err_of(bytes: &[u8], name: &str) -> String {
    let path = std::env::temp_dir().join(name);
    match parse_gltf(bytes, &path) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn wrong_glb_magic_is_an_error_naming_the_file() {
    let e = err_of(b"gLTF\x02\0\0\0\x10\0\0\0abcd", "bad_magic.glb");
    assert!(e.contains("bad_magic.glb") && e.contains("magic"), "{e}");
}

#[test]
fn truncated_glb_is_an_error() {
    let Some(path) = common::character("CesiumMan.glb") else {
        return;
    };
    let bytes = std::fs::read(path).unwrap();
    for cut in [8, 30, bytes.len() / 2, bytes.len() - 10] {
        let e = err_of(&bytes[..cut], "truncated.glb");
        assert!(e.contains("truncated.glb"), "{e}");
        assert!(
            e.contains("truncated") || e.contains("invalid"),
            "{cut}: {e}"
        );
    }
}

#[test]
fn corrupt_json_is_an_error() {
    let e = err_of(
        b"{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ {",
        "corrupt.gltf",
    );
    assert!(
        e.contains("corrupt.gltf") && e.contains("invalid glTF"),
        "{e}"
    );
}

#[test]
fn gltf_without_skin_is_an_error() {
    let json = br#"{"asset":{"version":"2.0"},"nodes":[{"name":"a"}],"scenes":[{"nodes":[0]}]}"#;
    let e = err_of(json, "noskin.gltf");
    assert!(e.contains("noskin.gltf") && e.contains("no skin"), "{e}");
}

#[test]
fn buffer_uri_outside_the_folder_is_refused() {
    for uri in ["../secret.bin", "/etc/passwd", "sub/../../x.bin"] {
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{uri}","byteLength":4}}],"nodes":[{{"name":"a"}}],"skins":[{{"joints":[0]}}]}}"#
        );
        let e = err_of(json.as_bytes(), "escape.gltf");
        assert!(
            e.contains("escape.gltf") && e.contains("outside"),
            "{uri}: {e}"
        );
    }
}

#[test]
fn nan_in_positions_is_an_error() {
    // A one-triangle skinned mesh whose first position is NaN.
    let mut bin: Vec<u8> = Vec::new();
    let pos = [f32::NAN, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    for v in pos {
        bin.extend(v.to_le_bytes());
    }
    let joints = [0u8; 12];
    bin.extend(joints);
    for _ in 0..3 {
        for w in [1.0f32, 0.0, 0.0, 0.0] {
            bin.extend(w.to_le_bytes());
        }
    }
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"uri":"data:application/octet-stream;base64,{b64}","byteLength":{}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}},{{"buffer":0,"byteOffset":48,"byteLength":48}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}},
                     {{"bufferView":1,"componentType":5121,"count":3,"type":"VEC4"}},
                     {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2}}}}]}}],
        "nodes":[{{"name":"root"}},{{"mesh":0,"skin":0}}],
        "skins":[{{"joints":[0]}}],
        "scenes":[{{"nodes":[0,1]}}]}}"#,
        bin.len()
    );
    let e = err_of(json.as_bytes(), "nan.gltf");
    assert!(e.contains("nan.gltf") && e.contains("NaN"), "{e}");
}

/// A one-triangle body skinned to joint `root`, under a node `Armature` with the given TRS
/// (JSON members, e.g. `"scale":[1,2,1]`).
fn body_under_armature(armature: &str) -> String {
    let mut bin: Vec<u8> = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend(v.to_le_bytes());
    }
    bin.extend([0u8; 12]);
    for _ in 0..3 {
        for w in [1.0f32, 0.0, 0.0, 0.0] {
            bin.extend(w.to_le_bytes());
        }
    }
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"uri":"data:application/octet-stream;base64,{b64}","byteLength":{}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}},{{"buffer":0,"byteOffset":48,"byteLength":48}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}},
                     {{"bufferView":1,"componentType":5121,"count":3,"type":"VEC4"}},
                     {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2}}}}]}}],
        "nodes":[{{"name":"root"}},{{"mesh":0,"skin":0}},{{"name":"Armature","children":[0]{armature}}}],
        "skins":[{{"joints":[0]}}],
        "scenes":[{{"nodes":[2,1]}}]}}"#,
        bin.len()
    )
}

#[test]
fn an_uneven_or_mirroring_transform_above_the_skeleton_is_refused_by_name() {
    for trs in [r#","scale":[1,2,1]"#, r#","scale":[-1,1,1]"#] {
        let e = err_of(body_under_armature(trs).as_bytes(), "stretched.gltf");
        assert!(
            e.contains("stretched.gltf") && e.contains("'Armature'") && e.contains("unevenly"),
            "{trs}: {e}"
        );
    }
    // A rotation and a uniform scale above the skeleton (Blender's Armature) are baked.
    let even =
        body_under_armature(r#","scale":[0.01,0.01,0.01],"rotation":[0.7071068,0,0,0.7071068]"#);
    let asset = parse_gltf(even.as_bytes(), &std::env::temp_dir().join("even.gltf")).unwrap();
    let s = &asset.character.skeleton;
    assert!(
        (s.rest_local[0].scale - glam::Vec3::splat(0.01))
            .abs()
            .max_element()
            < 1e-6
    );
}

/// The built-in slim body with its one primitive cut into `pieces` primitives that share its
/// vertex buffer, each on a node of its own with a skin of its own over the same joints (as
/// exporters write a body whose parts have their own materials).
fn slim_in_pieces(pieces: usize) -> Vec<u8> {
    use serde_json::json;
    let path = tangent_core::io::builtin::resolve(std::path::Path::new("builtin:slim")).unwrap();
    let (mut j, bin) = common::glb_split(&std::fs::read(path).unwrap());
    let prim = j["meshes"][0]["primitives"][0].clone();
    let ia = prim["indices"].as_u64().unwrap() as usize;
    let acc = j["accessors"][ia].clone();
    let count = acc["count"].as_u64().unwrap() as usize;
    let per = (count / 3).div_ceil(pieces) * 3;
    let size = match acc["componentType"].as_u64().unwrap() {
        5123 => 2,
        _ => 4,
    };
    let node = (0..j["nodes"].as_array().unwrap().len())
        .find(|&n| j["nodes"][n].get("mesh").is_some())
        .unwrap();
    let skin = j["skins"][0].clone();
    for k in 0..pieces {
        let start = k * per;
        if start >= count {
            break;
        }
        let mut a = acc.clone();
        a["byteOffset"] = json!(acc["byteOffset"].as_u64().unwrap_or(0) as usize + start * size);
        a["count"] = json!(per.min(count - start));
        j["accessors"].as_array_mut().unwrap().push(a);
        let mut p = prim.clone();
        p["indices"] = json!(j["accessors"].as_array().unwrap().len() - 1);
        j["meshes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"primitives": [p]}));
        j["skins"].as_array_mut().unwrap().push(skin.clone());
        let mut nd = j["nodes"][node].clone();
        nd["mesh"] = json!(j["meshes"].as_array().unwrap().len() - 1);
        nd["skin"] = json!(j["skins"].as_array().unwrap().len() - 1);
        j["nodes"].as_array_mut().unwrap().push(nd);
        let n = j["nodes"].as_array().unwrap().len() - 1;
        j["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(n));
    }
    // The whole body's node is gone; its pieces stay.
    j["nodes"][node].as_object_mut().unwrap().remove("mesh");
    j["nodes"][node].as_object_mut().unwrap().remove("skin");
    common::glb_join(&j, &bin)
}

/// Fifty-nine primitives over one vertex buffer: each keeps the vertices its triangles use,
/// so the body has its own number of vertices, not fifty-nine times it, and copies as fast.
#[test]
fn pieces_sharing_one_vertex_buffer_keep_only_their_own_vertices() {
    let whole = load_gltf(std::path::Path::new(
        &tangent_core::io::builtin::resolve(std::path::Path::new("builtin:slim")).unwrap(),
    ))
    .unwrap();
    let pieces = parse_gltf(&slim_in_pieces(59), std::path::Path::new("pieces.glb")).unwrap();
    assert_eq!(pieces.character.meshes.len(), 59);
    let (v0, v1) = (
        whole.character.vertex_count(),
        pieces.character.vertex_count(),
    );
    assert_eq!(
        pieces.character.triangle_count(),
        whole.character.triangle_count()
    );
    // A vertex on the border of two pieces is in both (the cut here runs through the index
    // order, all over the body): more, but never 59 times as many.
    assert!(v1 >= v0 && v1 < 2 * v0, "{v1} vertices against {v0}");
    let (lo0, hi0) = whole.character.rest_bounds();
    let (lo1, hi1) = pieces.character.rest_bounds();
    assert!(lo0.distance(lo1) < 1e-6 && hi0.distance(hi1) < 1e-6);
}

/// A Draco-compressed file is refused by name, not as a broken accessor.
#[test]
fn draco_and_meshopt_are_refused_by_name() {
    for ext in ["KHR_draco_mesh_compression", "EXT_meshopt_compression"] {
        let text = format!(
            r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["{ext}"],"extensionsRequired":["{ext}"],
            "accessors":[{{"componentType":5126,"count":3,"type":"VEC3"}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],"nodes":[{{"mesh":0}}]}}"#
        );
        let msg = err_of(text.as_bytes(), "draco.gltf");
        assert!(msg.contains("draco.gltf") && msg.contains(ext), "{msg}");
        assert!(msg.contains("without compression"), "{msg}");
    }
}

/// A skin and clips without a mesh is an animation library: a motion, refused as a body with
/// a message that says so.
#[test]
fn an_animation_library_is_a_motion_and_not_a_body() {
    use tangent_core::io::gltf_import::{parse_gltf_for, Need};
    use tangent_core::io::load;
    let path = tangent_core::io::builtin::resolve(std::path::Path::new("builtin:walk")).unwrap();
    let (mut j, bin) = common::glb_split(&std::fs::read(path).unwrap());
    for n in j["nodes"].as_array_mut().unwrap() {
        n.as_object_mut().unwrap().remove("mesh");
    }
    let bytes = common::glb_join(&j, &bin);
    let p = std::path::Path::new("library.glb");
    let msg = parse_gltf(&bytes, p).unwrap_err().to_string();
    assert!(
        msg.contains("library.glb") && msg.contains("animation library"),
        "{msg}"
    );
    let asset = parse_gltf_for(&bytes, p, Need::Motion).unwrap();
    assert!(asset.character.meshes.is_empty());
    assert_eq!(asset.clips.len(), 1);
    // Worn by a body as a BVH is.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("library.glb");
    std::fs::write(&file, &bytes).unwrap();
    let m = load::load_motion(&file, None).unwrap();
    assert!(m.clip.frame_count() > 10);
    assert!(load::load_character(&file).is_err());
}

/// A VRM's humanoid extension is its bone map, whatever its joints are called.
#[test]
fn a_vrm_humanoid_is_the_bone_map() {
    use serde_json::json;
    use tangent_core::rig::{BoneMap, ProfileBone};
    let path = tangent_core::io::builtin::resolve(std::path::Path::new("builtin:slim")).unwrap();
    let (mut j, bin) = common::glb_split(&std::fs::read(path).unwrap());
    let names: Vec<String> = j["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["name"].as_str().unwrap_or("").to_string())
        .collect();
    let detected = load_gltf(
        &tangent_core::io::builtin::resolve(std::path::Path::new("builtin:slim")).unwrap(),
    )
    .unwrap();
    let sk = &detected.character.skeleton;
    let map = BoneMap::detect(sk);
    // The file's map, in VRM 0.x form, on joints renamed to mean nothing.
    let vrm = [
        (ProfileBone::Hips, "hips"),
        (ProfileBone::LeftUpperArm, "leftUpperArm"),
        (ProfileBone::LeftForearm, "leftLowerArm"),
        (ProfileBone::RightUpperArm, "rightUpperArm"),
        (ProfileBone::RightForearm, "rightLowerArm"),
        (ProfileBone::LeftThigh, "leftUpperLeg"),
        (ProfileBone::LeftShin, "leftLowerLeg"),
        (ProfileBone::RightThigh, "rightUpperLeg"),
        (ProfileBone::RightShin, "rightLowerLeg"),
    ];
    let humanoid = |of: &[(ProfileBone, &str)]| -> serde_json::Value {
        let bones: Vec<serde_json::Value> = of
            .iter()
            .map(|(b, name)| {
                let joint = &sk.names[map.get(*b).unwrap()];
                let node = names.iter().position(|n| n == joint).unwrap();
                json!({"bone": name, "node": node})
            })
            .collect();
        json!({"VRM": {"humanoid": {"humanBones": bones}}})
    };
    // A humanoid without the legs is no body to copy through: the names decide, and say so.
    let mut partial = j.clone();
    partial["extensions"] = humanoid(&vrm[..5]);
    let asset = parse_gltf(
        &common::glb_join(&partial, &bin),
        std::path::Path::new("p.vrm"),
    )
    .unwrap();
    let got = BoneMap::detect(&asset.character.skeleton);
    assert_ne!(got.convention, "vrm");
    assert_eq!(got.get(ProfileBone::Head), map.get(ProfileBone::Head));
    assert!(
        asset
            .warnings
            .iter()
            .any(|w| w.contains("VRM 0.x") && w.contains("detected from the joints' names")),
        "{:?}",
        asset.warnings
    );
    for (k, n) in j["nodes"].as_array_mut().unwrap().iter_mut().enumerate() {
        n["name"] = json!(format!("bone{k}"));
    }
    j["extensions"] = humanoid(&vrm);
    let asset = parse_gltf(&common::glb_join(&j, &bin), std::path::Path::new("x.vrm")).unwrap();
    let got = BoneMap::detect(&asset.character.skeleton);
    assert_eq!(got.convention, "vrm");
    for (b, _) in vrm {
        assert_eq!(
            got.get(b)
                .map(|j| asset.character.skeleton.names[j].clone()),
            map.get(b).map(|j| format!(
                "bone{}",
                names.iter().position(|n| *n == sk.names[j]).unwrap()
            ))
        );
    }
    assert_eq!(got.get(ProfileBone::Head), None, "only the file's bones");
    assert!(
        asset
            .warnings
            .iter()
            .any(|w| w.contains("VRM 0.x") && w.contains("is used")),
        "{:?}",
        asset.warnings
    );
}

/// A two-joint body whose root is mirrored at rest (`"scale":[-1,1,1]`, as Blender writes a
/// mirrored bone) with a clip that keys the root's scale at `keyed` (twice, 1 s apart).
fn mirrored_root_with_scale_keys(keyed: [f32; 3]) -> String {
    let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let mut bin = f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]); // positions, 36 bytes
    bin.extend([0u8, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0]); // joints, 12
    bin.extend(f32s(&[0.5, 0.5, 0.0, 0.0].repeat(3))); // weights, 48
    bin.extend(f32s(&[0.0, 1.0])); // key times at 96, 8
    bin.extend(f32s(&keyed.repeat(2))); // scales at 104, 24
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"uri":"data:application/octet-stream;base64,{b64}","byteLength":{}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}},{{"buffer":0,"byteOffset":48,"byteLength":48}},{{"buffer":0,"byteOffset":96,"byteLength":8}},{{"buffer":0,"byteOffset":104,"byteLength":24}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}},
                     {{"bufferView":1,"componentType":5121,"count":3,"type":"VEC4"}},
                     {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"}},
                     {{"bufferView":3,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]}},
                     {{"bufferView":4,"componentType":5126,"count":2,"type":"VEC3"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2}}}}]}}],
        "nodes":[{{"name":"root","scale":[-1,1,1],"children":[1]}},{{"name":"tip","translation":[0,0.5,0]}},{{"mesh":0,"skin":0}}],
        "skins":[{{"joints":[0,1]}}],
        "animations":[{{"name":"keep","samplers":[{{"input":3,"output":4}}],"channels":[{{"sampler":0,"target":{{"node":0,"path":"scale"}}}}]}}],
        "scenes":[{{"nodes":[0,2]}}]}}"#,
        bin.len()
    )
}

/// A mirrored joint keyed at its own rest scale keeps its size: its child stays where it is
/// at rest, with no warning of a scaled joint (the scale's share was the signed mean, a third).
#[test]
fn a_mirrored_joint_keyed_at_its_rest_scale_keeps_its_children_in_place() {
    for keyed in [[-1.0f32, 1.0, 1.0], [1.0, 1.0, 1.0]] {
        let json = mirrored_root_with_scale_keys(keyed);
        let asset = parse_gltf(json.as_bytes(), &std::env::temp_dir().join("mirror.gltf"))
            .unwrap_or_else(|e| panic!("{keyed:?}: {e}"));
        let clip = &asset.clips[0];
        let tip = asset.character.skeleton.find("tip").unwrap();
        for f in 0..clip.frame_count() {
            let y = clip.translations_at(f)[tip].y;
            assert!((y - 0.5).abs() < 1e-5, "{keyed:?} frame {f}: tip at {y}");
        }
        assert!(
            !asset.warnings.iter().any(|w| w.contains("scale")),
            "{keyed:?}: {:?}",
            asset.warnings
        );
    }
}
