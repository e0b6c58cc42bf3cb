//! GLB export: structure read back with the `gltf` crate, the Khronos validator, and the
//! file-safety rules (no overwriting inputs, no temp files left behind).

#![allow(clippy::needless_range_loop)] // indices mirror the frame * joint layout

use tangent_testkit as common;

use glam::{Affine3A, Quat, Vec2, Vec3};
use std::collections::HashMap;
use tangent_core::io::glb_export::{export_glb, glb_bytes};
use tangent_core::rig::fk::global_pose_into;
use tangent_core::rig::mesh::{TextureImage, MAX_INFLUENCES};
use tangent_core::rig::{Character, Clip, Material, Skeleton, SkinnedMesh, Transform};

const FRAMES: usize = 10;
const FPS: f32 = 30.0;

/// A 2×2 RGBA PNG (red, green, blue, half-transparent white), written out byte by byte so the
/// core's tests need no image crate.
fn tiny_png() -> Vec<u8> {
    vec![
        137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 2, 0, 0, 0, 2, 8, 6,
        0, 0, 0, 114, 182, 13, 36, 0, 0, 0, 19, 73, 68, 65, 84, 120, 156, 99, 248, 207, 192, 240,
        31, 12, 129, 52, 8, 52, 0, 0, 73, 73, 9, 120, 40, 160, 219, 119, 0, 0, 0, 0, 73, 69, 78,
        68, 174, 66, 96, 130,
    ]
}

/// A 3-joint chain (hips → spine → head) with three leaf joints hanging off it (so a vertex can
/// have six distinct influences), and a square column skinned along the chain.
fn character() -> Character {
    let names: Vec<String> = ["hips", "spine", "head", "arm_l", "arm_r", "head_end"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let parents = vec![None, Some(0), Some(1), Some(1), Some(1), Some(2)];
    let rest_local = vec![
        Transform::from_translation_rotation(Vec3::new(0.0, 0.9, 0.0), Quat::IDENTITY),
        Transform::from_translation_rotation(Vec3::new(0.0, 0.4, 0.0), Quat::from_rotation_z(0.1)),
        Transform::from_translation_rotation(
            Vec3::new(0.0, 0.4, 0.02),
            Quat::from_rotation_x(-0.2),
        ),
        Transform::from_translation_rotation(Vec3::new(0.2, 0.3, 0.0), Quat::IDENTITY),
        Transform::from_translation_rotation(Vec3::new(-0.2, 0.3, 0.0), Quat::IDENTITY),
        Transform::from_translation_rotation(Vec3::new(0.0, 0.2, 0.0), Quat::IDENTITY),
    ];
    let skeleton = Skeleton::new(names, parents, rest_local);

    // Five rings of four vertices from y = 0.9 to y = 1.9; sides and caps.
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    let corners = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)];
    for ring in 0..5 {
        let y = 0.9 + 0.25 * ring as f32;
        // Blend hips → spine over the lower half, spine → head over the upper half.
        let (a, b, t) = if ring <= 2 {
            (0u16, 1u16, ring as f32 / 2.0)
        } else {
            (1, 2, (ring - 2) as f32 / 2.0)
        };
        for (k, &(x, z)) in corners.iter().enumerate() {
            positions.push(Vec3::new(x, y, z));
            normals.push(Vec3::new(x, 0.0, z) * 3.0); // not unit: the exporter normalises
            uvs.push(Vec2::new(k as f32 / 4.0, ring as f32 / 4.0));
            let mut j = [0u16; MAX_INFLUENCES];
            let mut w = [0f32; MAX_INFLUENCES];
            let (hi, lo) = if t >= 0.5 {
                ((b, t), (a, 1.0 - t))
            } else {
                ((a, 1.0 - t), (b, t))
            };
            j[0] = hi.0;
            w[0] = hi.1;
            if lo.1 > 0.0 {
                j[1] = lo.0;
                w[1] = lo.1;
            }
            joints.push(j);
            weights.push(w);
        }
    }
    // Vertex 9: six influences.
    joints[9] = [1, 3, 4, 0, 2, 5, 0, 0];
    weights[9] = [0.3, 0.2, 0.2, 0.1, 0.1, 0.1, 0.0, 0.0];
    // Vertex 5: the same joint twice, and weights a little off 1 (merged and renormalised).
    joints[5] = [1, 1, 0, 0, 0, 0, 0, 0];
    weights[5] = [0.333_333, 0.333_333, 0.333_333, 0.0, 0.0, 0.0, 0.0, 0.0];

    let mut triangles = Vec::new();
    for ring in 0..4u32 {
        for k in 0..4u32 {
            let a = ring * 4 + k;
            let b = ring * 4 + (k + 1) % 4;
            let c = a + 4;
            let d = b + 4;
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    triangles.push([0, 1, 2]);
    triangles.push([0, 2, 3]);
    triangles.push([16, 18, 17]);
    triangles.push([16, 19, 18]);

    let mesh = SkinnedMesh {
        name: "body".into(),
        positions,
        normals,
        uvs: Some(uvs),
        triangles,
        joints,
        weights,
        material: Some(0),
    };
    let material = Material {
        name: Some("skin".into()),
        base_color: [0.9, 0.7, 0.6, 1.0],
        metallic: 0.1,
        roughness: 0.6,
        emissive: [0.05, 0.0, 0.0],
        double_sided: true,
        base_color_texture: Some(TextureImage {
            mime_type: "image/png".into(),
            bytes: tiny_png(),
        }),
    };
    Character {
        name: "column".into(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![material],
    }
}

/// Ten frames: every joint rotates, the root moves; some frames store `-q` (the same rotation).
fn clip(c: &Character) -> Clip {
    let mut clip = Clip::rest(&c.skeleton, FRAMES, FPS, "wave");
    let n = c.skeleton.len();
    for f in 0..FRAMES {
        for j in 0..n {
            let a = 0.15 * f as f32 * (j as f32 + 1.0);
            let q = c.skeleton.rest_local[j].rotation
                * Quat::from_euler(glam::EulerRot::YXZ, 0.5 * a, 0.3 * a, a);
            clip.rotations[f * n + j] = if (f + j) % 3 == 0 { -q } else { q };
        }
        clip.translations[f * n] = Vec3::new(0.05 * f as f32, 0.9 + 0.01 * f as f32, 0.0);
    }
    clip
}

fn same_rotation(a: Quat, b: Quat, tol: f32) -> bool {
    (a - b).length() < tol || (a + b).length() < tol
}

fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

#[test]
fn exported_glb_reads_back() {
    let c = character();
    let clip = clip(&c);
    let bytes = glb_bytes(&c, std::slice::from_ref(&clip)).unwrap();
    assert_eq!(bytes.len() % 4, 0);
    let gltf = gltf::Gltf::from_slice(&bytes).expect("the gltf crate accepts the file");
    let blob = gltf.blob.as_deref().expect("a BIN chunk");
    let doc = &gltf.document;
    let get = |_: gltf::Buffer| Some(blob);

    assert_eq!(
        doc.as_json().asset.generator.as_deref(),
        Some("Tangent"),
        "generator"
    );
    let n = c.skeleton.len();
    assert_eq!(doc.nodes().count(), n + 1);
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    for (j, name) in c.skeleton.names.iter().enumerate() {
        assert_eq!(nodes[j].name(), Some(name.as_str()));
    }
    // Parents from the file's children lists, and rest TRS.
    let mut parents = vec![None; doc.nodes().count()];
    for node in doc.nodes() {
        for ch in node.children() {
            parents[ch.index()] = Some(node.index());
        }
    }
    assert_eq!(&parents[..n], &c.skeleton.parents[..]);
    let rest_file: Vec<Transform> = nodes[..n]
        .iter()
        .map(|node| {
            let (t, r, s) = node.transform().decomposed();
            Transform {
                translation: t.into(),
                rotation: Quat::from_array(r),
                scale: s.into(),
            }
        })
        .collect();
    for j in 0..n {
        let a = rest_file[j];
        let b = c.skeleton.rest_local[j];
        assert!((a.translation - b.translation).length() < 1e-6);
        assert!(same_rotation(a.rotation, b.rotation, 1e-6));
        assert!((a.scale - b.scale).length() < 1e-6);
    }

    // Scene roots: the root joint and the mesh node.
    let scene = doc.default_scene().unwrap();
    let scene_nodes: Vec<usize> = scene.nodes().map(|n| n.index()).collect();
    assert_eq!(scene_nodes, vec![0, n]);

    // Skin.
    let skin = doc.skins().next().unwrap();
    assert_eq!(skin.joints().count(), n);
    assert_eq!(skin.skeleton().map(|s| s.index()), Some(0));
    let ibm: Vec<[[f32; 4]; 4]> = skin
        .reader(get)
        .read_inverse_bind_matrices()
        .unwrap()
        .collect();
    for j in 0..n {
        let m = glam::Mat4::from_cols_array_2d(&ibm[j]);
        let want = glam::Mat4::from(c.skeleton.inverse_bind[j]);
        assert!(m.abs_diff_eq(want, 1e-6), "ibm {j}");
    }

    // Mesh.
    let mesh_node = &nodes[n];
    assert_eq!(mesh_node.skin().map(|s| s.index()), Some(0));
    let mesh = mesh_node.mesh().unwrap();
    assert_eq!(mesh.name(), Some("body"));
    let prim = mesh.primitives().next().unwrap();
    assert_eq!(prim.material().index(), Some(0));
    let reader = prim.reader(get);
    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    let src = &c.meshes[0];
    assert_eq!(positions.len(), src.positions.len());
    for (p, q) in positions.iter().zip(&src.positions) {
        assert_eq!(Vec3::from(*p), *q);
    }
    let normals: Vec<[f32; 3]> = reader.read_normals().unwrap().collect();
    for nrm in &normals {
        assert!((Vec3::from(*nrm).length() - 1.0).abs() < 1e-6);
    }
    let uvs: Vec<[f32; 2]> = reader.read_tex_coords(0).unwrap().into_f32().collect();
    assert_eq!(uvs.len(), positions.len());
    let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
    assert_eq!(indices.len(), src.triangles.len() * 3);
    assert_eq!(
        indices,
        src.triangles.iter().flatten().copied().collect::<Vec<_>>()
    );

    // Two joint/weight sets (vertex 9 has six influences); weights sum to 1; no duplicates.
    let j0: Vec<[u16; 4]> = reader.read_joints(0).unwrap().into_u16().collect();
    let w0: Vec<[f32; 4]> = reader.read_weights(0).unwrap().into_f32().collect();
    let j1: Vec<[u16; 4]> = reader
        .read_joints(1)
        .expect("JOINTS_1")
        .into_u16()
        .collect();
    let w1: Vec<[f32; 4]> = reader
        .read_weights(1)
        .expect("WEIGHTS_1")
        .into_f32()
        .collect();
    assert!(reader.read_joints(2).is_none());
    for v in 0..positions.len() {
        let js: Vec<u16> = j0[v].iter().chain(&j1[v]).copied().collect();
        let ws: Vec<f32> = w0[v].iter().chain(&w1[v]).copied().collect();
        let sum: f32 = ws.iter().sum();
        assert!((sum - 1.0).abs() < 1e-6, "vertex {v} weights sum to {sum}");
        let mut seen = Vec::new();
        for (j, w) in js.iter().zip(&ws) {
            if *w > 0.0 {
                assert!(!seen.contains(j), "vertex {v} has joint {j} twice");
                seen.push(*j);
                assert!((*j as usize) < n);
            } else {
                assert_eq!(*j, 0, "vertex {v}: an unused slot holds joint {j}");
            }
        }
        // Same influences as the source (after merging duplicates).
        let mut want: HashMap<u16, f32> = HashMap::new();
        for k in 0..MAX_INFLUENCES {
            if src.weights[v][k] > 0.0 {
                *want.entry(src.joints[v][k]).or_default() += src.weights[v][k];
            }
        }
        let total: f32 = want.values().sum();
        assert_eq!(seen.len(), want.len(), "vertex {v}");
        for (j, w) in js.iter().zip(&ws) {
            if *w > 0.0 {
                assert!((want[j] / total - w).abs() < 1e-6, "vertex {v} joint {j}");
            }
        }
    }
    assert_eq!(w1[9].iter().filter(|w| **w > 0.0).count(), 2);

    // Material and texture.
    let mat = doc.materials().next().unwrap();
    assert_eq!(mat.name(), Some("skin"));
    assert!(mat.double_sided());
    let pbr = mat.pbr_metallic_roughness();
    assert_eq!(pbr.base_color_factor(), [0.9, 0.7, 0.6, 1.0]);
    assert_eq!(pbr.metallic_factor(), 0.1);
    assert_eq!(pbr.roughness_factor(), 0.6);
    assert_eq!(mat.emissive_factor(), [0.05, 0.0, 0.0]);
    let tex = pbr.base_color_texture().expect("base colour texture");
    match tex.texture().source().source() {
        gltf::image::Source::View { view, mime_type } => {
            assert_eq!(mime_type, "image/png");
            let img = &blob[view.offset()..view.offset() + view.length()];
            assert_eq!(img, &tiny_png()[..]);
        }
        other => panic!("image not embedded: {other:?}"),
    }

    // Animation: sample count, rotations equal the clip's up to sign, hemisphere-consistent.
    let anim = doc.animations().next().unwrap();
    assert_eq!(anim.name(), Some("wave"));
    let mut rot: Vec<Option<Vec<Quat>>> = vec![None; n];
    let mut tr: Vec<Option<Vec<Vec3>>> = vec![None; n];
    for ch in anim.channels() {
        let r = ch.reader(get);
        let times: Vec<f32> = r.read_inputs().unwrap().collect();
        assert_eq!(times.len(), FRAMES);
        for (i, t) in times.iter().enumerate() {
            assert_eq!(*t, i as f32 / FPS);
        }
        assert_eq!(
            ch.sampler().interpolation(),
            gltf::animation::Interpolation::Linear
        );
        let j = ch.target().node().index();
        match r.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Rotations(q) => {
                rot[j] = Some(q.into_f32().map(Quat::from_array).collect())
            }
            gltf::animation::util::ReadOutputs::Translations(t) => {
                tr[j] = Some(t.map(Vec3::from).collect())
            }
            _ => panic!("unexpected channel"),
        }
    }
    for j in 0..n {
        let qs = rot[j].as_ref().expect("a rotation channel per joint");
        assert_eq!(qs.len(), FRAMES);
        for f in 0..FRAMES {
            assert!((qs[f].length() - 1.0).abs() < 1e-6);
            assert!(
                same_rotation(qs[f], clip.rotations[f * n + j], 1e-6),
                "joint {j} frame {f}"
            );
            if f > 0 {
                assert!(
                    qs[f].dot(qs[f - 1]) >= 0.0,
                    "hemisphere joint {j} frame {f}"
                );
            }
        }
        assert_eq!(tr[j].is_some(), clip.animated_translation[j], "joint {j}");
    }
    let root_tr = tr[0].as_ref().unwrap();
    for f in 0..FRAMES {
        assert!((root_tr[f] - clip.translations[f * n]).length() < 1e-6);
    }

    // FK on the file's skeleton and samples gives the clip's joint globals.
    let file_skeleton = Skeleton::new(
        c.skeleton.names.clone(),
        parents[..n].to_vec(),
        rest_file.clone(),
    );
    let mut got = vec![Affine3A::IDENTITY; n];
    let mut want = vec![Affine3A::IDENTITY; n];
    for f in 0..FRAMES {
        let rs: Vec<Quat> = (0..n).map(|j| rot[j].as_ref().unwrap()[f]).collect();
        let ts: Vec<Vec3> = (0..n)
            .map(|j| match &tr[j] {
                Some(t) => t[f],
                None => rest_file[j].translation,
            })
            .collect();
        global_pose_into(&file_skeleton, &rs, &ts, &mut got);
        global_pose_into(
            &c.skeleton,
            clip.rotations_at(f),
            clip.translations_at(f),
            &mut want,
        );
        for j in 0..n {
            let d = (Vec3::from(got[j].translation) - Vec3::from(want[j].translation)).length();
            assert!(d < 1e-4, "frame {f} joint {j}: {d} m apart");
            assert!(
                got[j].matrix3.abs_diff_eq(want[j].matrix3, 1e-4),
                "frame {f} joint {j} orientation"
            );
        }
    }
}

#[test]
fn exported_glb_passes_the_khronos_validator() {
    let c = character();
    let clip = clip(&c);
    let dir = temp_dir();
    let out = dir.path().join("column.glb");
    export_glb(&c, &[clip], &out, &[]).unwrap();
    if let Some(report) = common::run_validator(&out) {
        println!("{report}");
    }
}

#[test]
fn export_writes_the_file_and_no_temp_file() {
    let c = character();
    let clips = [clip(&c)];
    let dir = temp_dir();
    let out = dir.path().join("out.glb");
    std::fs::write(&out, b"old contents").unwrap();
    export_glb(&c, &clips, &out, &[]).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), glb_bytes(&c, &clips).unwrap());
    let entries: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("out.glb")]);
}

#[test]
fn export_refuses_to_overwrite_an_input() {
    let c = character();
    let dir = temp_dir();
    let input = dir.path().join("in.glb");
    std::fs::write(&input, b"source").unwrap();
    // The same file spelled differently.
    let out = dir.path().join(".").join("sub").join("..").join("in.glb");
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let other = dir.path().join("anim.bvh");
    let err = export_glb(&c, &[], &out, &[other.as_path(), input.as_path()]).unwrap_err();
    assert!(
        err.to_string().contains("refusing to overwrite input"),
        "{err}"
    );
    assert_eq!(err.path, out);
    assert_eq!(std::fs::read(&input).unwrap(), b"source");
    // A hard link to the input is the same file too.
    #[cfg(unix)]
    {
        let link = dir.path().join("link.glb");
        std::fs::hard_link(&input, &link).unwrap();
        let err = export_glb(&c, &[], &link, &[input.as_path()]).unwrap_err();
        assert!(err.to_string().contains("refusing to overwrite input"));
        assert_eq!(std::fs::read(&input).unwrap(), b"source");
    }
}

#[test]
fn failed_write_names_the_path_and_leaves_no_temp_file() {
    let c = character();
    let dir = temp_dir();
    let out = dir.path().join("missing").join("out.glb");
    let err = export_glb(&c, &[], &out, &[]).unwrap_err();
    assert_eq!(err.path, out);
    assert!(
        err.to_string().contains(&out.display().to_string()),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bad_input_is_an_error_not_a_broken_file() {
    let mut c = character();
    c.meshes[0].joints[3][0] = 42; // no such joint
    let err = glb_bytes(&c, &[]).unwrap_err();
    assert!(
        matches!(&err, tangent_core::io::ExportError::Invalid(m) if m.contains("joint index 42")),
        "{err}"
    );
    let c = character();
    let mut bad = clip(&c);
    bad.joint_count = 2;
    let err = glb_bytes(&c, &[bad]).unwrap_err();
    assert!(
        matches!(&err, tangent_core::io::ExportError::Invalid(m) if m.contains("clip")),
        "{err}"
    );
}

/// Two root joints, a mesh without normals or UVs, a textured material (the exporter must then
/// write TEXCOORD_0), a vertex with no weight at all and a one-frame clip.
fn two_root_character() -> Character {
    let skeleton = Skeleton::new(
        vec!["left".into(), "right".into()],
        vec![None, None],
        vec![
            Transform::from_translation_rotation(Vec3::new(-0.5, 0.0, 0.0), Quat::IDENTITY),
            Transform::from_translation_rotation(
                Vec3::new(0.5, 0.0, 0.0),
                Quat::from_rotation_y(1.0),
            ),
        ],
    );
    let one = |j: u16| {
        let mut js = [0u16; MAX_INFLUENCES];
        let mut ws = [0f32; MAX_INFLUENCES];
        js[0] = j;
        ws[0] = 1.0;
        (js, ws)
    };
    let (j0, w0) = one(0);
    let (j1, w1) = one(1);
    let mesh = SkinnedMesh {
        name: String::new(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)],
        normals: vec![],
        uvs: None,
        triangles: vec![[0, 1, 2], [1, 3, 2]],
        joints: vec![j0, j1, j0, [0; MAX_INFLUENCES]],
        weights: vec![w0, w1, w0, [0.0; MAX_INFLUENCES]],
        material: Some(0),
    };
    Character {
        name: String::new(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![Material {
            base_color_texture: Some(TextureImage {
                mime_type: "image/png".into(),
                bytes: tiny_png(),
            }),
            ..Material::default()
        }],
    }
}

#[test]
fn several_roots_get_a_common_root_node() {
    let c = two_root_character();
    let clip = Clip::rest(&c.skeleton, 1, 24.0, "still");
    let bytes = glb_bytes(&c, std::slice::from_ref(&clip)).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let doc = &gltf.document;
    assert_eq!(doc.nodes().count(), 4);
    let wrapper = doc.nodes().nth(3).unwrap();
    assert_eq!(
        wrapper.name(),
        Some(tangent_core::io::glb_export::MULTI_ROOT_NODE)
    );
    assert_eq!(
        wrapper.children().map(|n| n.index()).collect::<Vec<_>>(),
        vec![0, 1]
    );
    let skin = doc.skins().next().unwrap();
    assert_eq!(skin.skeleton().map(|n| n.index()), Some(3));
    assert_eq!(skin.joints().count(), 2);
    let scene: Vec<usize> = doc
        .default_scene()
        .unwrap()
        .nodes()
        .map(|n| n.index())
        .collect();
    assert_eq!(scene, vec![3, 2]);
    let blob = gltf.blob.as_deref().unwrap();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|_| Some(blob));
    assert_eq!(reader.read_tex_coords(0).unwrap().into_f32().count(), 4);
    for n in reader.read_normals().unwrap() {
        assert!((Vec3::from(n) - Vec3::Z).length() < 1e-6, "{n:?}");
    }
    let w: Vec<[f32; 4]> = reader.read_weights(0).unwrap().into_f32().collect();
    assert_eq!(w[3], [1.0, 0.0, 0.0, 0.0]);
    assert!(reader.read_weights(1).is_none());

    let dir = temp_dir();
    let out = dir.path().join("two_roots.glb");
    std::fs::write(&out, &bytes).unwrap();
    if let Some(report) = common::run_validator(&out) {
        println!("{report}");
    }
}
