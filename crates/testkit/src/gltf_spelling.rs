//! The same glTF body or motion written another way: its nodes stored in another order, and
//! an armature node above everything with a turn and a scale, undone below it (as Blender
//! exports a Mixamo rig: +90° about X and 0.01 above joints in centimetres) or not (the body
//! stands along Z, or at a hundred times its size). The invariance tests read it back.

use crate::{glb_join, glb_split};
use glam::Quat;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// How a glTF is respelled.
#[derive(Clone, Copy, Debug)]
pub struct GltfSpelling {
    /// Store the nodes in reverse order.
    pub reverse_nodes: bool,
    /// The armature's turn and uniform scale, above every root node.
    pub armature: Quat,
    pub armature_scale: f32,
    /// Undo the armature in a node below it, so the world is the same.
    pub compensate: bool,
}

/// The file at `path` (GLB, or a `.gltf` with its buffers beside it) respelled as a GLB in
/// `dir`, the images it names copied beside it; returns the GLB's path.
pub fn respell_gltf(path: &Path, spelling: &GltfSpelling, dir: &Path, stem: &str) -> PathBuf {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (mut json, mut bin) = if bytes.starts_with(b"glTF") {
        glb_split(&bytes)
    } else {
        let json: Value = serde_json::from_slice(&bytes).expect("glTF JSON");
        (json, Vec::new())
    };
    let folder = path.parent().unwrap_or(Path::new("."));
    // External buffers join the binary chunk, one after another (4-byte aligned).
    if let Some(buffers) = json["buffers"].as_array().cloned() {
        let mut starts = Vec::new();
        for (k, b) in buffers.iter().enumerate() {
            match b["uri"].as_str() {
                Some(uri) => {
                    while bin.len() % 4 != 0 {
                        bin.push(0);
                    }
                    starts.push(bin.len());
                    let data =
                        std::fs::read(folder.join(uri)).unwrap_or_else(|e| panic!("{uri}: {e}"));
                    bin.extend_from_slice(&data);
                }
                None => {
                    assert_eq!(k, 0, "only buffer 0 may be the GLB chunk");
                    starts.push(0);
                }
            }
        }
        if let Some(views) = json["bufferViews"].as_array_mut() {
            for v in views {
                let b = v["buffer"].as_u64().unwrap_or(0) as usize;
                let off = v["byteOffset"].as_u64().unwrap_or(0) as usize;
                v["buffer"] = json!(0);
                v["byteOffset"] = json!(off + starts[b]);
            }
        }
        json["buffers"] = json!([{ "byteLength": bin.len() }]);
    }
    if let Some(images) = json["images"].as_array() {
        for img in images {
            if let Some(uri) = img["uri"].as_str() {
                if !uri.starts_with("data:") {
                    let _ = std::fs::copy(folder.join(uri), dir.join(uri));
                }
            }
        }
    }
    // The armature (and what undoes it) above every root of the scene.
    let roots: Vec<Value> = json
        .pointer("/scenes/0/nodes")
        .and_then(|n| n.as_array())
        .cloned()
        .unwrap_or_default();
    let nodes = json["nodes"].as_array_mut().expect("nodes");
    let n = nodes.len();
    let q = spelling.armature;
    let s = spelling.armature_scale;
    let under = if spelling.compensate {
        let inv = q.inverse();
        nodes.push(json!({
            "name": "ArmatureUndone",
            "rotation": [inv.x, inv.y, inv.z, inv.w],
            "scale": [1.0 / s, 1.0 / s, 1.0 / s],
            "children": roots,
        }));
        vec![json!(n)]
    } else {
        roots
    };
    let armature = nodes.len();
    nodes.push(json!({
        "name": "ArmatureSpelled",
        "rotation": [q.x, q.y, q.z, q.w],
        "scale": [s, s, s],
        "children": under,
    }));
    json["scenes"][0]["nodes"] = json!([armature]);
    if let Some(scenes) = json["scenes"].as_array_mut() {
        for sc in scenes.iter_mut().skip(1) {
            sc["nodes"] = json!([armature]);
        }
    }
    if spelling.reverse_nodes {
        reverse_nodes(&mut json);
    }
    let out = dir.join(format!("{stem}.glb"));
    std::fs::write(&out, glb_join(&json, &bin)).expect("write respelled glb");
    out
}

/// Store the nodes in reverse order, every reference to one renumbered.
fn reverse_nodes(json: &mut Value) {
    let n = json["nodes"].as_array().map_or(0, |a| a.len());
    let map = |v: &mut Value| {
        if let Some(i) = v.as_u64() {
            *v = json!(n as u64 - 1 - i);
        }
    };
    let each = |v: &mut Value| {
        if let Some(a) = v.as_array_mut() {
            a.iter_mut().for_each(map);
        }
    };
    // Only fields that are there: indexing a missing one would add it as null.
    let field = |v: &mut Value, k: &str, f: &dyn Fn(&mut Value)| {
        if let Some(x) = v.get_mut(k) {
            f(x);
        }
    };
    if let Some(nodes) = json.get_mut("nodes").and_then(|n| n.as_array_mut()) {
        nodes.reverse();
        for nd in nodes {
            field(nd, "children", &each);
        }
    }
    if let Some(scenes) = json.get_mut("scenes").and_then(|n| n.as_array_mut()) {
        for sc in scenes {
            field(sc, "nodes", &each);
        }
    }
    if let Some(skins) = json.get_mut("skins").and_then(|n| n.as_array_mut()) {
        for sk in skins {
            field(sk, "joints", &each);
            field(sk, "skeleton", &map);
        }
    }
    if let Some(anims) = json.get_mut("animations").and_then(|n| n.as_array_mut()) {
        for a in anims {
            if let Some(chs) = a.get_mut("channels").and_then(|c| c.as_array_mut()) {
                for c in chs {
                    if let Some(t) = c.get_mut("target") {
                        field(t, "node", &map);
                    }
                }
            }
        }
    }
    // VRM's humanoid (and its first-person bone) name nodes too.
    if let Some(bones) = json
        .pointer_mut("/extensions/VRM/humanoid/humanBones")
        .and_then(|b| b.as_array_mut())
    {
        for b in bones {
            field(b, "node", &map);
        }
    }
    if let Some(b) = json.pointer_mut("/extensions/VRM/firstPerson/firstPersonBone") {
        map(b);
    }
    if let Some(bones) = json
        .pointer_mut("/extensions/VRMC_vrm/humanoid/humanBones")
        .and_then(|b| b.as_object_mut())
    {
        for b in bones.values_mut() {
            field(b, "node", &map);
        }
    }
}
