//! GLB export: a character (skeleton, skinned meshes, materials) and its clips as one binary
//! glTF 2.0 file.
//!
//! Layout of the file written by [`glb_bytes`]:
//! - nodes `0..J` are the joints (name, rest TRS, children), nodes `J..J+M` the meshes (at the
//!   scene root, identity transform, each with `mesh` and `skin`); the scene lists the root
//!   joints, then the mesh nodes. A skeleton with several roots gets one more node, an identity
//!   node named [`MULTI_ROOT_NODE`] (not a joint) above the roots, since glTF requires a skin's
//!   joints to share a root; the scene then lists it instead of the roots;
//! - one skin with every joint and an inverse-bind-matrix accessor;
//! - one mesh per [`SkinnedMesh`] with a single triangle primitive (POSITION, NORMAL,
//!   TEXCOORD_0, JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1 when a vertex has more than four
//!   influences, u16 or u32 indices);
//! - one animation per [`Clip`], sampled at every frame (LINEAR): a rotation channel for every
//!   joint and a translation channel for the joints whose translation the clip animates;
//! - one binary buffer (the GLB's BIN chunk); every buffer view starts 4-byte aligned.
//!
//! [`export_glb`] writes it to disk safely: it refuses to overwrite any of the input files and
//! writes a temporary file next to the output that it then renames over it.

use super::{ExportError, FileError};
use crate::rig::mesh::MAX_INFLUENCES;
use crate::rig::{Character, Clip, Material, SkinnedMesh};
use glam::{Mat4, Quat, Vec3};
use serde_json::{json, Map, Value};
use std::path::Path;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const FLOAT: u32 = 5126;

/// Name of the node added above the root joints when a skeleton has more than one root.
pub const MULTI_ROOT_NODE: &str = "skeleton_root";

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

/// Write `character` and `clips` as a GLB file at `out`.
///
/// Refuses (before writing anything) when `out` is one of `inputs` (same path after
/// canonicalisation, or the same file). The file is written to `.<name>.tmp-<pid>` in the
/// output's directory and renamed to `out`; on failure the temporary file is removed. Every
/// error names `out`.
pub fn export_glb(
    character: &Character,
    clips: &[Clip],
    out: &Path,
    inputs: &[&Path],
) -> Result<(), FileError> {
    refuse_overwriting_inputs(out, inputs)?;
    let bytes = glb_bytes(character, clips).map_err(|e| FileError::new(out, e))?;
    crate::io::write_atomic(out, &bytes)
}

pub use super::output::refuse_overwriting_inputs;

/// The GLB file for `character` and `clips`, in memory.
pub fn glb_bytes(character: &Character, clips: &[Clip]) -> Result<Vec<u8>, ExportError> {
    let (json, bin) = build(character, clips)?;
    let json_bytes = serde_json::to_vec(&json).map_err(|e| ExportError::Json(e.to_string()))?;
    Ok(assemble_glb(json_bytes, bin))
}

fn assemble_glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    while json.len() & 3 != 0 {
        json.push(b' ');
    }
    while bin.len() & 3 != 0 {
        bin.push(0);
    }
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json.len() + bin_chunk;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&GLB_MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    out
}

/// The binary buffer under construction, with its buffer views and accessors.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    /// Append `bytes` as a new buffer view starting on a 4-byte boundary.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while self.data.len() & 3 != 0 {
            self.data.push(0);
        }
        let mut v = json!({
            "buffer": 0,
            "byteOffset": self.data.len(),
            "byteLength": bytes.len(),
        });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// A tightly packed accessor over a new buffer view.
    #[allow(clippy::too_many_arguments)]
    fn accessor(
        &mut self,
        bytes: &[u8],
        target: Option<u32>,
        component_type: u32,
        count: usize,
        ty: &str,
        min_max: Option<(Vec<f32>, Vec<f32>)>,
    ) -> usize {
        let view = self.view(bytes, target);
        let mut a = json!({
            "bufferView": view,
            "componentType": component_type,
            "count": count,
            "type": ty,
        });
        if let Some((min, max)) = min_max {
            a["min"] = json!(min);
            a["max"] = json!(max);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn floats(&mut self, values: &[f32], count: usize, ty: &str, target: Option<u32>) -> usize {
        self.accessor(&f32_bytes(values), target, FLOAT, count, ty, None)
    }
}

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn u16_bytes(values: &[u16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn u32_bytes(values: &[u32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn build(character: &Character, clips: &[Clip]) -> Result<(Value, Vec<u8>), ExportError> {
    let skeleton = &character.skeleton;
    skeleton
        .validate()
        .map_err(|e| ExportError::Invalid(e.to_string()))?;
    let joint_count = skeleton.len();
    let mut bin = Bin::default();

    // Joint nodes.
    let mut nodes: Vec<Value> = Vec::new();
    for j in 0..joint_count {
        let t = &skeleton.rest_local[j];
        let r = normalize_quat(t.rotation).ok_or_else(|| {
            ExportError::Invalid(format!(
                "joint '{}' has a zero rest rotation",
                skeleton.names[j]
            ))
        })?;
        let mut node = json!({
            "name": skeleton.names[j],
            "translation": t.translation.to_array(),
            "rotation": r.to_array(),
            "scale": t.scale.to_array(),
        });
        let children: Vec<usize> = skeleton.children(j).collect();
        if !children.is_empty() {
            node["children"] = json!(children);
        }
        nodes.push(node);
    }
    let roots: Vec<usize> = (0..joint_count)
        .filter(|&j| skeleton.parents[j].is_none())
        .collect();

    // Skin.
    let mut skins = Vec::new();
    if joint_count > 0 {
        let ibm: Vec<f32> = skeleton
            .inverse_bind
            .iter()
            .flat_map(|m| Mat4::from(*m).to_cols_array())
            .collect();
        if ibm.iter().any(|v| !v.is_finite()) {
            return Err(ExportError::Invalid(
                "non-finite inverse bind matrix".into(),
            ));
        }
        let acc = bin.floats(&ibm, joint_count, "MAT4", None);
        let mut skin = json!({
            "name": character.name,
            "joints": (0..joint_count).collect::<Vec<_>>(),
            "inverseBindMatrices": acc,
        });
        // With several root joints, `skeleton` is set below to a node added above them.
        if roots.len() == 1 {
            skin["skeleton"] = json!(roots[0]);
        }
        skins.push(skin);
    }

    // Materials, textures, images.
    let mut images = Vec::new();
    let mut textures = Vec::new();
    let mut materials = Vec::new();
    for (i, m) in character.materials.iter().enumerate() {
        materials.push(material_json(m, i, &mut bin, &mut images, &mut textures)?);
    }

    // Meshes.
    let mut meshes = Vec::new();
    let mut mesh_nodes = Vec::new();
    for (mi, mesh) in character.meshes.iter().enumerate() {
        if mesh.positions.is_empty() || mesh.triangles.is_empty() {
            continue; // nothing to draw; glTF accessors cannot be empty
        }
        let needs_uv = mesh
            .material
            .and_then(|m| character.materials.get(m))
            .is_some_and(|m| m.base_color_texture.is_some());
        let prim = primitive_json(
            mesh,
            mi,
            joint_count,
            character.materials.len(),
            needs_uv,
            &mut bin,
        )?;
        let mut m = json!({ "primitives": [prim] });
        if !mesh.name.is_empty() {
            m["name"] = json!(mesh.name);
        }
        meshes.push(m);
        let mut node = json!({ "mesh": meshes.len() - 1 });
        if !mesh.name.is_empty() {
            node["name"] = json!(mesh.name);
        }
        if joint_count > 0 {
            node["skin"] = json!(0);
        }
        nodes.push(node);
        mesh_nodes.push(nodes.len() - 1);
    }

    // Animations.
    let mut animations = Vec::new();
    for clip in clips {
        if let Some(a) = animation_json(clip, character, &mut bin)? {
            animations.push(a);
        }
    }

    // glTF wants the joints of a skin under one common root: when the skeleton has several,
    // hang them under an extra identity node (not a joint), after the mesh nodes.
    let mut scene_nodes = roots.clone();
    if roots.len() > 1 {
        nodes.push(json!({ "name": MULTI_ROOT_NODE, "children": roots }));
        let wrapper = nodes.len() - 1;
        skins[0]["skeleton"] = json!(wrapper);
        scene_nodes = vec![wrapper];
    }
    scene_nodes.extend(&mesh_nodes);
    let mut scene = json!({ "nodes": scene_nodes });
    if !character.name.is_empty() {
        scene["name"] = json!(character.name);
    }

    let mut root = Map::new();
    root.insert(
        "asset".into(),
        json!({ "version": "2.0", "generator": "Tangent" }),
    );
    root.insert("scene".into(), json!(0));
    root.insert("scenes".into(), json!([scene]));
    let mut put = |key: &str, v: Vec<Value>| {
        if !v.is_empty() {
            root.insert(key.into(), Value::Array(v));
        }
    };
    put("nodes", nodes);
    put("meshes", meshes);
    put("skins", skins);
    put("materials", materials);
    put("textures", textures.clone());
    if !textures.is_empty() {
        put(
            "samplers",
            vec![json!({
                "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497
            })],
        );
    }
    put("images", images);
    put("animations", animations);
    let Bin {
        mut data,
        views,
        accessors,
    } = bin;
    put("accessors", accessors);
    put("bufferViews", views);
    while data.len() & 3 != 0 {
        data.push(0);
    }
    if !data.is_empty() {
        root.insert("buffers".into(), json!([{ "byteLength": data.len() }]));
    }
    Ok((Value::Object(root), data))
}

fn material_json(
    m: &Material,
    index: usize,
    bin: &mut Bin,
    images: &mut Vec<Value>,
    textures: &mut Vec<Value>,
) -> Result<Value, ExportError> {
    let unit = |v: f32| {
        if v.is_finite() {
            v.clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    let mut pbr = json!({
        "baseColorFactor": m.base_color.map(unit),
        "metallicFactor": unit(m.metallic),
        "roughnessFactor": unit(m.roughness),
    });
    if let Some(tex) = &m.base_color_texture {
        let mime = match tex.mime_type.to_ascii_lowercase().as_str() {
            "image/png" => "image/png",
            "image/jpeg" | "image/jpg" => "image/jpeg",
            other => {
                return Err(ExportError::Unsupported(format!(
                    "material {index} has a base colour texture of type '{other}' \
                     (glTF embeds only image/png and image/jpeg)"
                )))
            }
        };
        if tex.bytes.is_empty() {
            return Err(ExportError::Invalid(format!(
                "material {index} has an empty base colour texture"
            )));
        }
        let view = bin.view(&tex.bytes, None);
        images.push(json!({ "bufferView": view, "mimeType": mime }));
        textures.push(json!({ "sampler": 0, "source": images.len() - 1 }));
        pbr["baseColorTexture"] = json!({ "index": textures.len() - 1, "texCoord": 0 });
    }
    let mut mat = json!({
        "pbrMetallicRoughness": pbr,
        "emissiveFactor": m.emissive.map(unit),
        "doubleSided": m.double_sided,
    });
    if let Some(name) = &m.name {
        mat["name"] = json!(name);
    }
    Ok(mat)
}

fn primitive_json(
    mesh: &SkinnedMesh,
    mesh_index: usize,
    joint_count: usize,
    material_count: usize,
    needs_uv: bool,
    bin: &mut Bin,
) -> Result<Value, ExportError> {
    let n = mesh.positions.len();
    let what = if mesh.name.is_empty() {
        format!("mesh {mesh_index}")
    } else {
        format!("mesh '{}'", mesh.name)
    };
    if n > u32::MAX as usize {
        return Err(ExportError::Unsupported(format!(
            "{what} has too many vertices"
        )));
    }
    if let Some(v) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(ExportError::Invalid(format!(
            "{what} has a non-finite position at vertex {v}"
        )));
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if tri.iter().any(|&i| i as usize >= n) {
            return Err(ExportError::Invalid(format!(
                "{what} triangle {t} refers to a vertex past its {n} vertices"
            )));
        }
    }
    if let Some(m) = mesh.material {
        if m >= material_count {
            return Err(ExportError::Invalid(format!(
                "{what} uses material {m}, the character has {material_count}"
            )));
        }
    }

    let mut attributes = Map::new();

    // POSITION with bounds.
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in &mesh.positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let flat: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let acc = bin.accessor(
        &f32_bytes(&flat),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC3",
        Some((lo.to_array().to_vec(), hi.to_array().to_vec())),
    );
    attributes.insert("POSITION".into(), json!(acc));

    // NORMAL, unit length; missing or degenerate normals come from the faces.
    let normals = export_normals(mesh);
    let flat: Vec<f32> = normals.iter().flat_map(|p| p.to_array()).collect();
    let acc = bin.floats(&flat, n, "VEC3", Some(ARRAY_BUFFER));
    attributes.insert("NORMAL".into(), json!(acc));

    // TEXCOORD_0 (zeros when a textured material needs it and the mesh has none).
    let uvs: Option<Vec<f32>> = match &mesh.uvs {
        Some(uv) if uv.len() == n => Some(
            uv.iter()
                .flat_map(|t| {
                    let t = if t.is_finite() { *t } else { glam::Vec2::ZERO };
                    t.to_array()
                })
                .collect(),
        ),
        Some(uv) if !uv.is_empty() => {
            return Err(ExportError::Invalid(format!(
                "{what} has {} texture coordinates for {n} vertices",
                uv.len()
            )))
        }
        _ if needs_uv => Some(vec![0.0; 2 * n]),
        _ => None,
    };
    if let Some(flat) = uvs {
        let acc = bin.floats(&flat, n, "VEC2", Some(ARRAY_BUFFER));
        attributes.insert("TEXCOORD_0".into(), json!(acc));
    }

    // JOINTS_n / WEIGHTS_n.
    if joint_count > 0 {
        if mesh.joints.len() != n || mesh.weights.len() != n {
            return Err(ExportError::Invalid(format!(
                "{what} has {} joint and {} weight sets for {n} vertices",
                mesh.joints.len(),
                mesh.weights.len()
            )));
        }
        let mut joints = Vec::with_capacity(n);
        let mut weights = Vec::with_capacity(n);
        let mut most = 1;
        for v in 0..n {
            let (j, w, used) = clean_influences(&mesh.joints[v], &mesh.weights[v], joint_count)
                .map_err(|JointOutOfRange(j)| {
                    ExportError::Invalid(format!(
                        "{what} vertex {v}: joint index {j} is out of range (the skeleton has {joint_count} joints)"
                    ))
                })?;
            most = most.max(used);
            joints.push(j);
            weights.push(w);
        }
        let sets = if most > 4 { 2 } else { 1 };
        for s in 0..sets {
            let js: Vec<u16> = joints
                .iter()
                .flat_map(|j| j[4 * s..4 * s + 4].to_vec())
                .collect();
            let ws: Vec<f32> = weights
                .iter()
                .flat_map(|w| w[4 * s..4 * s + 4].to_vec())
                .collect();
            let ja = bin.accessor(
                &u16_bytes(&js),
                Some(ARRAY_BUFFER),
                UNSIGNED_SHORT,
                n,
                "VEC4",
                None,
            );
            let wa = bin.floats(&ws, n, "VEC4", Some(ARRAY_BUFFER));
            attributes.insert(format!("JOINTS_{s}"), json!(ja));
            attributes.insert(format!("WEIGHTS_{s}"), json!(wa));
        }
    }

    // Indices: u16 when every index fits below the primitive-restart value 65535.
    let flat: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let indices = if n <= u16::MAX as usize {
        let short: Vec<u16> = flat.iter().map(|&i| i as u16).collect();
        bin.accessor(
            &u16_bytes(&short),
            Some(ELEMENT_ARRAY_BUFFER),
            UNSIGNED_SHORT,
            flat.len(),
            "SCALAR",
            None,
        )
    } else {
        bin.accessor(
            &u32_bytes(&flat),
            Some(ELEMENT_ARRAY_BUFFER),
            UNSIGNED_INT,
            flat.len(),
            "SCALAR",
            None,
        )
    };

    let mut prim = json!({
        "attributes": Value::Object(attributes),
        "indices": indices,
        "mode": 4,
    });
    if let Some(m) = mesh.material {
        prim["material"] = json!(m);
    }
    Ok(prim)
}

/// Unit normals for every vertex: the mesh's own where usable, else area-weighted face normals,
/// else +Y.
fn export_normals(mesh: &SkinnedMesh) -> Vec<Vec3> {
    let n = mesh.positions.len();
    let own_ok = |v: usize| {
        mesh.normals
            .get(v)
            .map(|nn| nn.is_finite() && nn.length_squared() > 1e-12)
            .unwrap_or(false)
    };
    let mut face: Option<Vec<Vec3>> = None;
    (0..n)
        .map(|v| {
            if own_ok(v) {
                return mesh.normals[v].normalize();
            }
            let face = face.get_or_insert_with(|| {
                let mut acc = vec![Vec3::ZERO; n];
                for t in &mesh.triangles {
                    let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                    let fnrm = (b - a).cross(c - a);
                    for &i in t {
                        acc[i as usize] += fnrm;
                    }
                }
                acc
            });
            let f = face[v];
            if f.is_finite() && f.length_squared() > 1e-20 {
                f.normalize()
            } else {
                Vec3::Y
            }
        })
        .collect()
}

/// The influences of one vertex as glTF wants them: joints in range, no joint twice, zero
/// weights dropped (their slots joint 0, weight 0), sorted by weight descending and summing to
/// 1 as closely as f32 allows. Returns the slots and how many are used.
fn clean_influences(
    joints: &[u16; MAX_INFLUENCES],
    weights: &[f32; MAX_INFLUENCES],
    joint_count: usize,
) -> Result<([u16; MAX_INFLUENCES], [f32; MAX_INFLUENCES], usize), JointOutOfRange> {
    let mut list: Vec<(u16, f64)> = Vec::with_capacity(MAX_INFLUENCES);
    for k in 0..MAX_INFLUENCES {
        let w = weights[k];
        if !w.is_finite() || w <= 0.0 {
            continue;
        }
        let j = joints[k];
        if j as usize >= joint_count {
            return Err(JointOutOfRange(j));
        }
        match list.iter_mut().find(|e| e.0 == j) {
            Some(e) => e.1 += w as f64,
            None => list.push((j, w as f64)),
        }
    }
    let mut out_j = [0u16; MAX_INFLUENCES];
    let mut out_w = [0f32; MAX_INFLUENCES];
    let total: f64 = list.iter().map(|e| e.1).sum();
    if list.is_empty() || !total.is_finite() || total <= 0.0 {
        out_w[0] = 1.0;
        return Ok((out_j, out_w, 1));
    }
    list.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut used = 0;
    for (j, w) in &list {
        let w = (*w / total) as f32;
        if w > 0.0 {
            out_j[used] = *j;
            out_w[used] = w;
            used += 1;
        }
    }
    // Put the rounding residual on the largest weight so the f32 sum is 1 to the last bit.
    for _ in 0..4 {
        let sum: f64 = out_w[..used].iter().map(|&w| w as f64).sum();
        let residual = 1.0 - sum;
        if residual == 0.0 {
            break;
        }
        out_w[0] = (out_w[0] as f64 + residual) as f32;
    }
    Ok((out_j, out_w, used))
}

/// An influence on a joint the skeleton does not have.
#[derive(Debug)]
struct JointOutOfRange(u16);

fn normalize_quat(q: Quat) -> Option<Quat> {
    let len = q.length();
    if len.is_finite() && len > 1e-12 {
        Some(q / len)
    } else {
        None
    }
}

fn animation_json(
    clip: &Clip,
    character: &Character,
    bin: &mut Bin,
) -> Result<Option<Value>, ExportError> {
    let skeleton = &character.skeleton;
    let joint_count = skeleton.len();
    clip.validate(joint_count)
        .map_err(|e| ExportError::Invalid(format!("clip '{}': {e}", clip.name)))?;
    let frames = clip.frame_count();
    if frames == 0 || joint_count == 0 {
        return Ok(None);
    }
    let times: Vec<f32> = (0..frames).map(|i| i as f32 / clip.fps).collect();
    let input = bin.accessor(
        &f32_bytes(&times),
        None,
        FLOAT,
        frames,
        "SCALAR",
        Some((vec![times[0]], vec![times[frames - 1]])),
    );
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for j in 0..joint_count {
        let mut prev: Option<Quat> = None;
        let mut rot = Vec::with_capacity(frames * 4);
        for f in 0..frames {
            let q = clip.rotations[f * joint_count + j];
            let mut q = normalize_quat(q).unwrap_or(prev.unwrap_or(Quat::IDENTITY));
            if let Some(p) = prev {
                if q.dot(p) < 0.0 {
                    q = -q;
                }
            }
            prev = Some(q);
            rot.extend_from_slice(&q.to_array());
        }
        let output = bin.floats(&rot, frames, "VEC4", None);
        samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
        channels.push(json!({
            "sampler": samplers.len() - 1,
            "target": { "node": j, "path": "rotation" },
        }));
        if clip.animated_translation[j] {
            let tr: Vec<f32> = (0..frames)
                .flat_map(|f| clip.translations[f * joint_count + j].to_array())
                .collect();
            let output = bin.floats(&tr, frames, "VEC3", None);
            samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
            channels.push(json!({
                "sampler": samplers.len() - 1,
                "target": { "node": j, "path": "translation" },
            }));
        }
    }
    Ok(Some(json!({
        "name": clip.name,
        "samplers": samplers,
        "channels": channels,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn influences_are_merged_sorted_and_normalised() {
        let j = [3, 1, 3, 2, 0, 0, 0, 0];
        let w = [0.1, 0.3, 0.2, 0.1, 0.0, 0.0, 0.0, 0.0];
        let (oj, ow, used) = clean_influences(&j, &w, 4).unwrap();
        assert_eq!(used, 3);
        assert_eq!(&oj[..3], &[1, 3, 2]);
        let sum: f64 = ow.iter().map(|&w| w as f64).sum();
        assert!((sum - 1.0).abs() < 1e-7, "{sum}");
        assert!(ow[3..].iter().all(|&w| w == 0.0) && oj[3..].iter().all(|&j| j == 0));
        assert!(clean_influences(&[9, 0, 0, 0, 0, 0, 0, 0], &[1.0; 8], 4).is_err());
        let (oj, ow, used) = clean_influences(&[0; 8], &[0.0; 8], 4).unwrap();
        assert_eq!((oj[0], ow[0], used), (0, 1.0, 1));
    }

    #[test]
    fn renormalised_weights_sum_to_one_in_f32() {
        let mut seed = 0x2545_f491_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        for _ in 0..10_000 {
            let mut w = [0f32; MAX_INFLUENCES];
            let k = 1 + (next() * 8.0) as usize % 8;
            for x in w.iter_mut().take(k) {
                *x = next() * 3.0;
            }
            let j: [u16; MAX_INFLUENCES] = std::array::from_fn(|i| i as u16);
            let (_, ow, _) = clean_influences(&j, &w, 8).unwrap();
            let sum64: f64 = ow.iter().map(|&w| w as f64).sum();
            let sum32: f32 = ow.iter().sum();
            assert!((sum64 - 1.0).abs() <= 2.0 * f32::EPSILON as f64, "{sum64}");
            assert!((sum32 - 1.0).abs() <= 2.0 * f32::EPSILON, "{sum32}");
            assert!(ow.windows(2).all(|p| p[0] >= p[1] || p[1] == 0.0));
        }
    }

    #[test]
    fn glb_chunks_are_padded() {
        let g = assemble_glb(b"{}".to_vec(), vec![1, 2, 3]);
        assert_eq!(g.len() % 4, 0);
        assert_eq!(&g[0..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes(g[8..12].try_into().unwrap()) as usize,
            g.len()
        );
        assert_eq!(&g[20..24], b"{}  ");
        assert_eq!(&g[28..32], b"BIN\0");
        assert_eq!(&g[32..36], &[1, 2, 3, 0]);
    }
}
