//! What the importer checks in a glTF's JSON before the `gltf` crate reads any data: every
//! index it follows is in range, every enum it matches on is one it knows, and every accessor
//! it reads has the type and component type the glTF specification allows for its use. The
//! `gltf` crate's readers assume all of this (they index without checking, and
//! `unreachable!()` on a component type they do not expect), and its own validation lets some
//! of it through.

use super::ImportError;
use crate::limits;
use gltf_json::accessor::{ComponentType, Type};
use gltf_json::animation::Property;
use gltf_json::mesh::Semantic;
use gltf_json::validation::Checked;
use gltf_json::Root;

use ComponentType::{F32, I16, I8, U16, U32, U8};

/// Check the parts of `root` the importer reads.
pub fn check_document(root: &Root) -> Result<(), ImportError> {
    let accessors = root.accessors.len();
    let nodes = root.nodes.len();
    let in_range = |what: &str, i: usize, len: usize| -> Result<(), ImportError> {
        if i < len {
            Ok(())
        } else {
            Err(malformed(format!(
                "{what} refers to index {i}, but there are only {len}"
            )))
        }
    };
    for (i, a) in root.accessors.iter().enumerate() {
        if let Some(v) = a.buffer_view {
            in_range(
                &format!("accessor {i}'s bufferView"),
                v.value(),
                root.buffer_views.len(),
            )?;
        }
        if !matches!(a.component_type, Checked::Valid(_)) {
            return Err(malformed(format!(
                "accessor {i} has an unknown componentType"
            )));
        }
        if !matches!(a.type_, Checked::Valid(_)) {
            return Err(malformed(format!("accessor {i} has an unknown type")));
        }
        // The specification asks for at least one element; the `gltf` crate's readers
        // subtract one from the count.
        if a.count.0 == 0 {
            return Err(malformed(format!(
                "accessor {i} has count 0 (glTF needs at least 1)"
            )));
        }
    }
    for (i, v) in root.buffer_views.iter().enumerate() {
        in_range(
            &format!("bufferView {i}'s buffer"),
            v.buffer.value(),
            root.buffers.len(),
        )?;
    }
    let accessor = |use_: &str, index: usize, allowed: &[(Type, &[ComponentType])]| {
        in_range(use_, index, accessors)?;
        check_accessor(root, use_, index, allowed)
    };
    for (ni, n) in root.nodes.iter().enumerate() {
        for c in n.children.iter().flatten() {
            in_range(&format!("node {ni}'s child"), c.value(), nodes)?;
        }
        if let Some(m) = n.mesh {
            in_range(&format!("node {ni}'s mesh"), m.value(), root.meshes.len())?;
        }
        if let Some(s) = n.skin {
            in_range(&format!("node {ni}'s skin"), s.value(), root.skins.len())?;
        }
    }
    // Sizes bounded before any data is read: the vertices and indices of every primitive of
    // every mesh instance together, and the keys of every sampler.
    let (mut vertices, mut indices) = (0u64, 0u64);
    for n in &root.nodes {
        let Some(m) = n.mesh.and_then(|m| root.meshes.get(m.value())) else {
            continue;
        };
        for p in &m.primitives {
            let count = |ix: Option<usize>| {
                ix.and_then(|i| root.accessors.get(i))
                    .map_or(0, |a| a.count.0)
            };
            let pos = p
                .attributes
                .iter()
                .find(|(s, _)| matches!(s, Checked::Valid(Semantic::Positions)))
                .map(|(_, ix)| ix.value());
            vertices += count(pos);
            indices += count(p.indices.map(|i| i.value())).max(count(pos));
        }
    }
    if vertices > limits::VERTICES as u64 {
        return Err(ImportError::over_limit(
            "vertices",
            vertices,
            limits::VERTICES,
        ));
    }
    if indices > 3 * limits::TRIANGLES as u64 {
        return Err(ImportError::over_limit(
            "triangle indices",
            indices,
            3 * limits::TRIANGLES,
        ));
    }
    for a in &root.animations {
        for s in &a.samplers {
            let keys = root.accessors.get(s.input.value()).map_or(0, |a| a.count.0);
            if keys > limits::FRAMES as u64 {
                return Err(ImportError::over_limit(
                    "keys in one animation sampler",
                    keys,
                    limits::FRAMES,
                ));
            }
        }
    }
    for (mi, m) in root.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            let at = format!("mesh {mi} primitive {pi}");
            if !matches!(p.mode, Checked::Valid(_)) {
                return Err(malformed(format!("{at} has an unknown mode")));
            }
            if let Some(mat) = p.material {
                in_range(
                    &format!("{at}'s material"),
                    mat.value(),
                    root.materials.len(),
                )?;
            }
            if let Some(ix) = p.indices {
                accessor(
                    &format!("{at}'s indices"),
                    ix.value(),
                    &[(Type::Scalar, &[U8, U16, U32])],
                )?;
            }
            for (semantic, ix) in &p.attributes {
                let Checked::Valid(semantic) = semantic else {
                    continue; // an attribute the importer does not read
                };
                let use_ = format!("{at}'s {}", semantic_name(semantic));
                let allowed: &[(Type, &[ComponentType])] = match semantic {
                    Semantic::Positions | Semantic::Normals => &[(Type::Vec3, &[F32])],
                    Semantic::Tangents => &[(Type::Vec4, &[F32])],
                    Semantic::TexCoords(_) => &[(Type::Vec2, &[F32, U8, U16])],
                    Semantic::Colors(_) => {
                        &[(Type::Vec3, &[F32, U8, U16]), (Type::Vec4, &[F32, U8, U16])]
                    }
                    Semantic::Joints(_) => &[(Type::Vec4, &[U8, U16])],
                    Semantic::Weights(_) => &[(Type::Vec4, &[F32, U8, U16])],
                    #[allow(unreachable_patterns)]
                    _ => {
                        in_range(&use_, ix.value(), accessors)?;
                        continue;
                    }
                };
                accessor(&use_, ix.value(), allowed)?;
            }
        }
    }
    for (si, s) in root.skins.iter().enumerate() {
        for j in &s.joints {
            in_range(&format!("skin {si}'s joint"), j.value(), nodes)?;
        }
        if let Some(r) = s.skeleton {
            in_range(&format!("skin {si}'s skeleton"), r.value(), nodes)?;
        }
        if let Some(ix) = s.inverse_bind_matrices {
            let use_ = format!("skin {si}'s inverseBindMatrices");
            accessor(&use_, ix.value(), &[(Type::Mat4, &[F32])])?;
            let count = root.accessors[ix.value()].count.0;
            if count < s.joints.len() as u64 {
                return Err(malformed(format!(
                    "{use_}: {count} matrices for {} joints",
                    s.joints.len()
                )));
            }
        }
    }
    for (ai, a) in root.animations.iter().enumerate() {
        let name = a.name.clone().unwrap_or_else(|| format!("animation {ai}"));
        for (ci, ch) in a.channels.iter().enumerate() {
            let at = format!("animation '{name}' channel {ci}");
            in_range(
                &format!("{at}'s sampler"),
                ch.sampler.value(),
                a.samplers.len(),
            )?;
            in_range(
                &format!("{at}'s target node"),
                ch.target.node.value(),
                nodes,
            )?;
            let Checked::Valid(path) = &ch.target.path else {
                return Err(malformed(format!("{at} targets an unknown path")));
            };
            let sampler = &a.samplers[ch.sampler.value()];
            if !matches!(sampler.interpolation, Checked::Valid(_)) {
                return Err(malformed(format!(
                    "{at}'s sampler has an unknown interpolation"
                )));
            }
            accessor(
                &format!("{at}'s input"),
                sampler.input.value(),
                &[(Type::Scalar, &[F32])],
            )?;
            let normalised: &[ComponentType] = &[F32, I8, U8, I16, U16];
            let allowed: &[(Type, &[ComponentType])] = match path {
                Property::Translation | Property::Scale => &[(Type::Vec3, &[F32])],
                Property::Rotation => &[(Type::Vec4, normalised)],
                Property::MorphTargetWeights => &[(Type::Scalar, normalised)],
            };
            accessor(&format!("{at}'s output"), sampler.output.value(), allowed)?;
        }
    }
    for (ti, t) in root.textures.iter().enumerate() {
        in_range(
            &format!("texture {ti}'s source"),
            t.source.value(),
            root.images.len(),
        )?;
    }
    for (ii, im) in root.images.iter().enumerate() {
        if let Some(v) = im.buffer_view {
            in_range(
                &format!("image {ii}'s bufferView"),
                v.value(),
                root.buffer_views.len(),
            )?;
        }
    }
    for (mi, m) in root.materials.iter().enumerate() {
        if let Some(t) = &m.pbr_metallic_roughness.base_color_texture {
            in_range(
                &format!("material {mi}'s baseColorTexture"),
                t.index.value(),
                root.textures.len(),
            )?;
        }
    }
    Ok(())
}

/// Accessor `index`, used as `use_`, has one of the `allowed` types with one of its component
/// types.
fn check_accessor(
    root: &Root,
    use_: &str,
    index: usize,
    allowed: &[(Type, &[ComponentType])],
) -> Result<(), ImportError> {
    let a = &root.accessors[index];
    let (Checked::Valid(ty), Checked::Valid(ct)) = (&a.type_, &a.component_type) else {
        return Err(malformed(format!(
            "{use_}: accessor {index} has an unknown type"
        )));
    };
    let ct = ct.0;
    if allowed.iter().any(|(t, cts)| t == ty && cts.contains(&ct)) {
        return Ok(());
    }
    let want: Vec<String> = allowed
        .iter()
        .map(|(t, cts)| {
            let cts: Vec<&str> = cts.iter().map(|c| component_name(*c)).collect();
            format!("{} of {}", type_name(*t), cts.join(" or "))
        })
        .collect();
    let quantized = root
        .extensions_used
        .iter()
        .any(|e| e == "KHR_mesh_quantization");
    Err(malformed(format!(
        "{use_}: accessor {index} is {} of {}, but glTF allows {}{}",
        type_name(*ty),
        component_name(ct),
        want.join(", or "),
        if quantized {
            " (the file uses KHR_mesh_quantization, which Tangent does not read)"
        } else {
            ""
        }
    )))
}

fn malformed(m: String) -> ImportError {
    ImportError::Malformed(m)
}

fn semantic_name(s: &Semantic) -> String {
    match s {
        Semantic::Positions => "POSITION".into(),
        Semantic::Normals => "NORMAL".into(),
        Semantic::Tangents => "TANGENT".into(),
        Semantic::Colors(n) => format!("COLOR_{n}"),
        Semantic::TexCoords(n) => format!("TEXCOORD_{n}"),
        Semantic::Joints(n) => format!("JOINTS_{n}"),
        Semantic::Weights(n) => format!("WEIGHTS_{n}"),
        #[allow(unreachable_patterns)]
        other => format!("{other:?}"),
    }
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

fn component_name(c: ComponentType) -> &'static str {
    match c {
        I8 => "BYTE",
        U8 => "UNSIGNED_BYTE",
        I16 => "SHORT",
        U16 => "UNSIGNED_SHORT",
        U32 => "UNSIGNED_INT",
        F32 => "FLOAT",
    }
}
