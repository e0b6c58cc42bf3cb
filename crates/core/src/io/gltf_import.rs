//! glTF 2.0 import (`.glb` and `.gltf`): every skin, every skinned or joint-parented mesh,
//! every animation resampled to frames. Nodes above the skeleton are baked into its roots, so
//! the result is in metres, Y up, world space.

use super::{gltf_check, guard, read, FileError, ImportError};
use crate::limits;
use crate::rig::{
    mesh::{Material, TextureImage},
    Character, Clip, Skeleton, SkinnedMesh, Transform,
};
use base64::Engine;
use glam::{Affine3A, Mat4, Quat, Vec2, Vec3, Vec3A};
use gltf::animation::{Interpolation, Property};
use std::path::{Component, Path, PathBuf};

/// A character read from a glTF file, with the file's animations as clips on its skeleton.
#[derive(Clone, Debug)]
pub struct GltfAsset {
    pub character: Character,
    pub clips: Vec<Clip>,
    /// Things the importer skipped or changed (shown by `tangent inspect`).
    pub warnings: Vec<String>,
    /// The units and up axis the importer decided, and why.
    pub decisions: super::conventions::Decisions,
}

/// What the caller needs the file to hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Need {
    /// A skinned body: a skeleton with a mesh bound to it.
    Body,
    /// A motion: a skeleton and its clips; a mesh is not needed (an animation library ships
    /// a skin and clips alone).
    Motion,
}

/// Read a `.glb`, `.gltf` or `.vrm` body (a regular file of at most [`limits::FILE_BYTES`]).
pub fn load_gltf(path: &Path) -> Result<GltfAsset, FileError> {
    load_gltf_for(path, Need::Body)
}

/// Read a glTF file for what `need` says.
pub fn load_gltf_for(path: &Path, need: Need) -> Result<GltfAsset, FileError> {
    let bytes = read::read_bounded(path, limits::FILE_BYTES)?;
    parse_gltf_for(&bytes, path, need)
}

/// Parse glTF bytes; `path` names the file in errors and locates external buffers.
///
/// Untrusted input: the JSON is checked for everything the importer and the `gltf` crate
/// assume ([`gltf_check`]) before any data is read, sizes are held to [`limits`] before they
/// are allocated, and a panic inside the `gltf` crate that those checks miss becomes an error
/// naming the file ([`guard`]).
pub fn parse_gltf(bytes: &[u8], path: &Path) -> Result<GltfAsset, FileError> {
    parse_gltf_for(bytes, path, Need::Body)
}

/// [`parse_gltf`] for what `need` says.
pub fn parse_gltf_for(bytes: &[u8], path: &Path, need: Need) -> Result<GltfAsset, FileError> {
    guard::catch(|| parse_gltf_unguarded(bytes, path, need)).unwrap_or_else(|panic| {
        Err(malformed(
            path,
            format!("the glTF reader failed on this file ({panic}): it breaks the format in a way Tangent does not check"),
        ))
    })
}

fn parse_gltf_unguarded(bytes: &[u8], path: &Path, need: Need) -> Result<GltfAsset, FileError> {
    let err = |m: String| FileError::new(path, ImportError::Malformed(m));
    let is_glb_name = path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("glb"))
        .unwrap_or(false);
    if bytes.len() < 4 {
        return Err(err("file is empty or truncated".into()));
    }
    if bytes.starts_with(b"glTF") {
        if bytes.len() < 12 {
            return Err(err("truncated GLB header".into()));
        }
        let declared = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
        if declared > bytes.len() {
            return Err(err(format!(
                "truncated GLB: header says {declared} bytes, file has {}",
                bytes.len()
            )));
        }
    } else if is_glb_name {
        return Err(err(format!(
            "not a GLB file: wrong magic {:?} (expected \"glTF\")",
            String::from_utf8_lossy(&bytes[..4])
        )));
    } else if bytes
        .iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_none_or(|b| *b != b'{')
    {
        return Err(err("not a glTF file: neither GLB nor JSON".into()));
    }
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| err(format!("invalid glTF: {e}")))?;
    // Before any check of the data: compressed geometry has no plain accessors to check, and
    // the checks would blame the accessors.
    refuse_compressed_geometry(gltf.document.as_json()).map_err(|e| FileError::new(path, e))?;
    // Ours first: the `gltf` crate's own validation indexes without checking, too.
    gltf_check::check_document(gltf.document.as_json()).map_err(|e| FileError::new(path, e))?;
    validate_json(gltf.document.as_json()).map_err(|e| FileError::new(path, e))?;
    let nodes = gltf.document.nodes().len();
    if nodes > limits::NODES {
        return Err(FileError::new(
            path,
            ImportError::over_limit("nodes", nodes, limits::NODES),
        ));
    }
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let buffers = load_buffers(&gltf, &dir, path)?;
    check_accessors(&gltf.document, &buffers).map_err(|e| FileError::new(path, e))?;
    Importer {
        doc: &gltf.document,
        buffers: &buffers,
        path,
        dir: &dir,
        warnings: Vec::new(),
        need,
        json: super::vrm::json_of(bytes),
    }
    .run()
}

/// Extensions that compress geometry: their accessors have no plain data, so Tangent cannot
/// read the mesh (or, for meshopt, the animation).
const COMPRESSED: [(&str, &str); 3] = [
    ("KHR_draco_mesh_compression", "Draco-compressed meshes"),
    ("EXT_meshopt_compression", "meshopt-compressed buffers"),
    ("KHR_mesh_quantization", "quantized vertex attributes"),
];

/// Refuse a file whose geometry is compressed, naming the extension, rather than fail on the
/// accessors it leaves without data.
fn refuse_compressed_geometry(root: &gltf_json::Root) -> Result<(), ImportError> {
    let names = root.extensions_required.iter().chain(&root.extensions_used);
    for name in names {
        if let Some((ext, what)) = COMPRESSED.iter().find(|(e, _)| e == name) {
            return Err(ImportError::Unsupported(format!(
                "the file uses {ext} ({what}), which Tangent does not decode: export it again without compression (Blender: glTF export ▸ Data ▸ Compression off; gltf-transform: `gltf-transform copy` without --compress)"
            )));
        }
    }
    Ok(())
}

/// The glTF schema checks (every index in range), except the POSITION min/max that many
/// exporters leave out and that the importer does not need.
fn validate_json(root: &gltf_json::Root) -> Result<(), ImportError> {
    use gltf_json::validation::Validate;
    let mut errors = Vec::new();
    root.validate(root, gltf_json::Path::new, &mut |path, error| {
        let p = path().to_string();
        let minmax = p.ends_with(".min") || p.ends_with(".max");
        if !(minmax && matches!(error, gltf_json::validation::Error::Missing)) {
            errors.push(format!("{p}: {error}"));
        }
    });
    if errors.is_empty() {
        Ok(())
    } else {
        let more = if errors.len() > 3 {
            format!(" (and {} more)", errors.len() - 3)
        } else {
            String::new()
        };
        Err(ImportError::Malformed(format!(
            "invalid glTF: {}{more}",
            errors[..errors.len().min(3)].join("; ")
        )))
    }
}

/// The data of every buffer: the GLB's binary chunk, a data URI, or a file beside the glTF.
fn load_buffers(gltf: &gltf::Gltf, dir: &Path, path: &Path) -> Result<Vec<Vec<u8>>, FileError> {
    let mut out = Vec::new();
    // The data of all buffers together is bounded like one file: a URI named many times, or
    // many buffers on the BIN chunk, must not multiply it.
    let mut total: u64 = 0;
    for buffer in gltf.document.buffers() {
        if matches!(buffer.source(), gltf::buffer::Source::Bin) && buffer.index() != 0 {
            return Err(malformed(
                path,
                format!(
                    "buffer {} refers to the GLB binary chunk, which only buffer 0 may do",
                    buffer.index()
                ),
            ));
        }
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                malformed(
                    path,
                    "buffer refers to a GLB binary chunk the file does not have",
                )
            })?,
            gltf::buffer::Source::Uri(uri) => read_uri(uri, dir, path)?,
        };
        total += data.len() as u64;
        if total > limits::FILE_BYTES {
            return Err(FileError::new(
                path,
                ImportError::over_limit("bytes of all buffers together", total, limits::FILE_BYTES),
            ));
        }
        if data.len() < buffer.length() {
            return Err(malformed(
                path,
                format!(
                    "buffer {} is truncated: {} bytes declared, {} present",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Resolve a buffer or image URI: a base64 data URI, or a relative path that stays inside the
/// glTF's folder. Absolute paths, `..` and other schemes are refused.
fn read_uri(uri: &str, dir: &Path, path: &Path) -> Result<Vec<u8>, FileError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or_else(|| malformed(path, "data URI is not base64"))?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| malformed(path, format!("bad base64 in data URI: {e}")));
    }
    let decoded = percent_decode(uri);
    let rel = Path::new(&decoded);
    let outside = decoded.contains("://")
        || decoded.starts_with('/')
        || decoded.starts_with('\\')
        || decoded.get(1..2) == Some(":")
        || rel
            .components()
            .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir));
    if outside {
        return Err(refused_uri(path, uri));
    }
    let full: PathBuf = dir.join(rel);
    let canon_dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    if let Ok(canon) = full.canonicalize() {
        if !canon.starts_with(&canon_dir) {
            return Err(refused_uri(path, uri));
        }
    }
    // Only a regular file, bounded: a FIFO named by the URI would block for ever.
    read::read_bounded(&full, limits::FILE_BYTES)
        .map_err(|e| malformed(path, format!("cannot read '{uri}': {}", e.kind)))
}

/// A file that breaks the glTF format.
fn malformed(path: &Path, message: impl Into<String>) -> FileError {
    FileError::new(path, ImportError::Malformed(message.into()))
}

fn refused_uri(path: &Path, uri: &str) -> FileError {
    FileError::new(
        path,
        ImportError::Refused(format!(
            "refusing buffer URI '{uri}': it points outside the file's folder"
        )),
    )
}

/// `%XX` escapes of a URI decoded.
pub(crate) fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Every accessor's bytes must lie inside its buffer view, and every view inside its buffer,
/// so the readers below never index out of range.
fn check_accessors(doc: &gltf::Document, buffers: &[Vec<u8>]) -> Result<(), ImportError> {
    for view in doc.views() {
        let end = view.offset().checked_add(view.length());
        let blen = buffers[view.buffer().index()].len();
        if end.is_none_or(|e| e > blen) {
            return Err(ImportError::Malformed(format!(
                "bufferView {} runs past the end of buffer {} ({} bytes)",
                view.index(),
                view.buffer().index(),
                blen
            )));
        }
    }
    for acc in doc.accessors() {
        if acc.sparse().is_some() {
            return Err(ImportError::Unsupported(format!(
                "accessor {}: sparse accessors are not supported",
                acc.index()
            )));
        }
        let Some(view) = acc.view() else { continue };
        let elem = acc.size();
        let stride = view.stride().unwrap_or(elem);
        if acc.count() == 0 {
            continue;
        }
        let need = acc
            .offset()
            .checked_add(stride.saturating_mul(acc.count() - 1))
            .and_then(|x| x.checked_add(elem));
        if need.is_none_or(|n| n > view.length()) || stride < elem {
            return Err(ImportError::Malformed(format!(
                "accessor {} ({} elements) does not fit in bufferView {}",
                acc.index(),
                acc.count(),
                view.index()
            )));
        }
    }
    Ok(())
}

struct Importer<'a> {
    doc: &'a gltf::Document,
    buffers: &'a [Vec<u8>],
    path: &'a Path,
    dir: &'a Path,
    warnings: Vec<String>,
    need: Need,
    /// The file's JSON, for the extensions the `gltf` crate does not read (VRM's humanoid).
    json: &'a [u8],
}

fn node_local(node: &gltf::Node) -> Affine3A {
    Affine3A::from_mat4(Mat4::from_cols_array_2d(&node.transform().matrix()))
}

impl Importer<'_> {
    /// The file breaks the glTF format.
    fn err(&self, m: impl Into<String>) -> FileError {
        malformed(self.path, m)
    }

    /// A valid glTF that Tangent does not take.
    fn unsupported(&self, m: impl Into<String>) -> FileError {
        FileError::new(self.path, ImportError::Unsupported(m.into()))
    }

    fn run(mut self) -> Result<GltfAsset, FileError> {
        let doc = self.doc;
        let n = doc.nodes().len();
        let children: Vec<Vec<usize>> = doc
            .nodes()
            .map(|nd| nd.children().map(|c| c.index()).collect())
            .collect();
        let mut parent: Vec<Option<usize>> = vec![None; n];
        for (p, kids) in children.iter().enumerate() {
            for &c in kids {
                if parent[c].is_some() || c == p {
                    return Err(self.err(format!("node {c} has more than one parent")));
                }
                parent[c] = Some(p);
            }
        }
        // Every walk below is linear in the nodes, and none recurses (a chain of 100,000 nodes
        // must neither take minutes nor overflow the stack). Parents first: breadth first from
        // the roots; a node never reached lies on a cycle.
        let mut topo: Vec<usize> = (0..n).filter(|&i| parent[i].is_none()).collect();
        let mut head = 0;
        while head < topo.len() {
            let c = topo[head];
            head += 1;
            topo.extend_from_slice(&children[c]);
        }
        if topo.len() < n {
            return Err(self.err("the node hierarchy has a cycle"));
        }
        let locals: Vec<Affine3A> = doc.nodes().map(|nd| node_local(&nd)).collect();
        if locals.iter().any(|m| !m.is_finite()) {
            return Err(self.err("a node transform holds NaN or infinity"));
        }
        let mut world = vec![Affine3A::IDENTITY; n];
        for &i in &topo {
            world[i] = match parent[i] {
                Some(p) => world[p] * locals[i],
                None => locals[i],
            };
        }

        if doc.skins().len() == 0 {
            return Err(self.unsupported(
                "the file has no skin: Tangent needs a skinned character (a mesh bound to joints)",
            ));
        }
        let mut is_joint = vec![false; n];
        for skin in doc.skins() {
            for j in skin.joints() {
                is_joint[j.index()] = true;
            }
        }
        let mut joint_above = vec![false; n];
        for &i in &topo {
            if let Some(p) = parent[i] {
                joint_above[i] = is_joint[p] || joint_above[p];
            }
        }
        let mut joint_below = vec![false; n];
        for i in 0..n {
            if is_joint[i] {
                let mut cur = Some(i);
                // Stop at a node already marked: everything above it is marked too.
                while let Some(c) = cur {
                    if joint_below[c] && c != i {
                        break;
                    }
                    joint_below[c] = true;
                    cur = parent[c];
                }
            }
        }
        let in_skeleton: Vec<bool> = (0..n)
            .map(|i| is_joint[i] || (joint_below[i] && joint_above[i]))
            .collect();
        // The nearest skeleton node strictly above each node.
        let mut skeleton_above: Vec<Option<usize>> = vec![None; n];
        for &i in &topo {
            if let Some(p) = parent[i] {
                skeleton_above[i] = if in_skeleton[p] {
                    Some(p)
                } else {
                    skeleton_above[p]
                };
            }
        }
        let joint_count = in_skeleton.iter().filter(|b| **b).count();
        if joint_count > limits::JOINTS {
            return Err(FileError::new(
                self.path,
                ImportError::over_limit("joints in the skeleton", joint_count, limits::JOINTS),
            ));
        }
        // Topological order: depth first from each skeleton root, in file order.
        let mut order = Vec::with_capacity(joint_count);
        let mut node_to_joint: Vec<Option<usize>> = vec![None; n];
        let mut stack: Vec<usize> = Vec::new();
        for i in 0..n {
            let is_root = in_skeleton[i] && skeleton_above[i].is_none();
            if !is_root {
                continue;
            }
            stack.push(i);
            while let Some(c) = stack.pop() {
                node_to_joint[c] = Some(order.len());
                order.push(c);
                for &k in children[c].iter().rev() {
                    if in_skeleton[k] {
                        stack.push(k);
                    }
                }
            }
        }
        let nodes: Vec<gltf::Node> = doc.nodes().collect();
        let mut names = Vec::with_capacity(order.len());
        let mut parents = Vec::with_capacity(order.len());
        let mut rest_local = Vec::with_capacity(order.len());
        // For each skeleton root, the baked transform of the nodes above it.
        let mut above: Vec<Affine3A> = Vec::with_capacity(order.len());
        for &nd in &order {
            let name = nodes[nd]
                .name()
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .unwrap_or_else(|| format!("joint_{nd}"));
            names.push(name);
            let jp = skeleton_above[nd].and_then(|p| node_to_joint[p]);
            parents.push(jp);
            let baked = match (jp, parent[nd]) {
                (None, Some(pn)) => world[pn],
                _ => Affine3A::IDENTITY,
            };
            if let Some(scale) = uneven_scale(&baked) {
                let culprit = std::iter::once(nd)
                    .chain(ancestors(nd, &parent))
                    .skip(1)
                    .find(|a| uneven_scale(&locals[*a]).is_some())
                    .and_then(|a| nodes[a].name().map(|n| format!("'{n}'")))
                    .unwrap_or_else(|| "a node".into());
                return Err(self.unsupported(format!(
                    "{culprit} above the skeleton scales unevenly or mirrors ({:.3}, {:.3}, {:.3}): Tangent bakes translation, rotation and uniform scale above the skeleton, not a stretch or a mirror; apply the scale in the exporter",
                    scale.x, scale.y, scale.z
                )));
            }
            // Between a joint and its skeleton parent there can only be skeleton nodes.
            above.push(baked);
            rest_local.push(Transform::from_affine(&(baked * locals[nd])));
        }
        // Keep names unique so bone maps and exports can refer to joints by name.
        dedupe_names(&mut names);
        let mut skeleton = Skeleton::new(names, parents, rest_local);
        skeleton
            .validate()
            .map_err(|e| FileError::new(self.path, ImportError::Skeleton(e)))?;
        skeleton.humanoid = self.vrm_humanoid(&node_to_joint, &skeleton);

        let materials = self.materials()?;
        let meshes = self.meshes(
            &nodes,
            &world,
            &node_to_joint,
            &in_skeleton,
            &skeleton_above,
        )?;
        // Bind at the node rest pose: positions are world-space at rest.
        skeleton.inverse_bind = skeleton.global_rest.iter().map(|g| g.inverse()).collect();
        let clips = self.animations(&nodes, &node_to_joint, &order, &above, &skeleton)?;
        if meshes.is_empty() && self.need == Need::Body {
            return Err(self.unsupported(if clips.is_empty() {
                "the file has skins but no mesh with triangles bound to them".to_string()
            } else {
                format!(
                    "the file has a skin and {} animation{} but no mesh with triangles bound to them: it is an animation library, a motion and not a body; give it as the motion a skinned body wears",
                    clips.len(),
                    if clips.len() == 1 { "" } else { "s" }
                )
            }));
        }
        if clips.is_empty() && meshes.is_empty() {
            return Err(self.unsupported(
                "the file has a skin but no mesh and no animation: neither a body nor a motion",
            ));
        }
        let name = self
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "character".into());
        let mut character = Character {
            name,
            skeleton,
            meshes,
            materials,
        };
        let mut clips = clips;
        // A body exported in centimetres, or lying along Z, is scaled and stood up.
        let decisions = super::conventions::stand_gltf(&mut character, &mut clips);
        self.warnings.extend(decisions.changed.iter().cloned());
        Ok(GltfAsset {
            character,
            clips,
            warnings: self.warnings,
            decisions,
        })
    }

    /// The VRM humanoid's bone map, on this skeleton's joints (`io::vrm`); a bone whose node
    /// is not a joint is left out, with a warning.
    fn vrm_humanoid(
        &mut self,
        node_to_joint: &[Option<usize>],
        skeleton: &Skeleton,
    ) -> Option<crate::rig::BoneMap> {
        let (version, bones) = match super::vrm::humanoid(self.json) {
            Ok(Some(h)) => h,
            Ok(None) => return None,
            Err(e) => {
                self.warnings.push(e);
                return None;
            }
        };
        let mut map = crate::rig::BoneMap::empty();
        map.convention = "vrm".into();
        for (bone, node) in bones {
            match node_to_joint.get(node).copied().flatten() {
                Some(j) if map.bone_of_joint(j).is_none() => map.set(bone, Some(j)),
                _ => self.warnings.push(format!(
                    "VRM humanoid: {} names node {node}, which is not a joint of the skeleton (or plays another bone): left out",
                    bone.name()
                )),
            }
        }
        let version = match version {
            super::vrm::Version::Zero => "0.x",
            super::vrm::Version::One => "1.0",
        };
        if !map.has_hips_and_limbs() || map.fits(skeleton).is_err() {
            self.warnings.push(format!(
                "VRM {version}: the file's own humanoid bone map lacks the hips or a limb on the skeleton's joints ({} of {} profile bones): the map is detected from the joints' names instead",
                map.mapped_count(),
                crate::rig::ProfileBone::COUNT
            ));
            return None;
        }
        self.warnings.push(format!(
            "VRM {version}: the file's own humanoid bone map is used ({} of {} profile bones)",
            map.mapped_count(),
            crate::rig::ProfileBone::COUNT
        ));
        Some(map)
    }

    fn materials(&mut self) -> Result<Vec<Material>, FileError> {
        let mut out = Vec::new();
        let mut texture_bytes = 0u64;
        for m in self.doc.materials() {
            let pbr = m.pbr_metallic_roughness();
            let mut texture = None;
            if let Some(info) = pbr.base_color_texture() {
                let img = info.texture().source();
                let loaded = match img.source() {
                    gltf::image::Source::View { view, mime_type } => {
                        let data = &self.buffers[view.buffer().index()];
                        Some((
                            data[view.offset()..view.offset() + view.length()].to_vec(),
                            mime_type.to_string(),
                        ))
                    }
                    gltf::image::Source::Uri { uri, mime_type } => {
                        match read_uri(uri, self.dir, self.path) {
                            Ok(bytes) => {
                                let mime = mime_type
                                    .map(str::to_string)
                                    .unwrap_or_else(|| guess_mime(&bytes).to_string());
                                Some((bytes, mime))
                            }
                            Err(e) => {
                                self.warnings.push(format!("texture skipped: {}", e.kind));
                                None
                            }
                        }
                    }
                };
                // Each material holds its own copy of its image: bounded together, so many
                // materials on one large image cannot multiply it.
                if let Some((bytes, _)) = &loaded {
                    texture_bytes += bytes.len() as u64;
                }
                if texture_bytes > limits::TEXTURE_BYTES {
                    self.warnings.push(format!(
                        "texture skipped: the materials' images together pass {} bytes",
                        limits::TEXTURE_BYTES
                    ));
                } else {
                    texture = loaded.map(|(bytes, mime_type)| TextureImage { mime_type, bytes });
                }
            }
            out.push(Material {
                name: m.name().map(str::to_string),
                base_color: pbr.base_color_factor(),
                metallic: pbr.metallic_factor(),
                roughness: pbr.roughness_factor(),
                emissive: m.emissive_factor(),
                double_sided: m.double_sided(),
                base_color_texture: texture,
            });
        }
        Ok(out)
    }

    fn meshes(
        &mut self,
        nodes: &[gltf::Node],
        world: &[Affine3A],
        node_to_joint: &[Option<usize>],
        in_skeleton: &[bool],
        skeleton_above: &[Option<usize>],
    ) -> Result<Vec<SkinnedMesh>, FileError> {
        let buffers = self.buffers;
        let get = |b: gltf::Buffer| Some(&buffers[b.index()][..]);
        let mut out = Vec::new();
        let (mut total_vertices, mut total_triangles) = (0usize, 0usize);
        let mut decoded_vertices = 0usize;
        for node in nodes {
            let Some(mesh) = node.mesh() else { continue };
            let mesh_name = mesh
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("mesh_{}", mesh.index()));
            // Skin joints to our joints, and each one's bind transform (world at rest · IBM).
            let skin_bind: Option<(Vec<u16>, Vec<Affine3A>)> = match node.skin() {
                Some(skin) => {
                    let ibms: Vec<Mat4> = match skin.reader(get).read_inverse_bind_matrices() {
                        Some(it) => it.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
                        None => vec![Mat4::IDENTITY; skin.joints().len()],
                    };
                    if ibms.len() < skin.joints().len() {
                        return Err(self.err(format!(
                            "skin {} has fewer inverse bind matrices than joints",
                            skin.index()
                        )));
                    }
                    let mut map = Vec::new();
                    let mut bind = Vec::new();
                    for (k, j) in skin.joints().enumerate() {
                        // Skin joints are in the skeleton, which holds at most
                        // `limits::JOINTS` (< 65,536) joints.
                        let ji = node_to_joint[j.index()]
                            .and_then(|ji| u16::try_from(ji).ok())
                            .ok_or_else(|| {
                                self.err(format!(
                                    "skin {}: joint {k} is not in the skeleton",
                                    skin.index()
                                ))
                            })?;
                        map.push(ji);
                        let ibm = Affine3A::from_mat4(ibms[k]);
                        if !ibm.is_finite() {
                            return Err(self.err(format!(
                                "skin {}: inverse bind matrix {k} holds NaN or infinity",
                                skin.index()
                            )));
                        }
                        // A real inverse bind matrix undoes a joint's rest transform: a
                        // rotation, a translation within the scene and a scale that is not
                        // absurd (centimetre rigs give 100). Zero, or 1e30, binds the skin to
                        // nothing.
                        let det = ibm.matrix3.determinant().abs();
                        if !(1e-12..=1e12).contains(&det)
                            || ibm.translation.abs().max_element() > 1e6
                        {
                            return Err(self.err(format!(
                                "skin {}: inverse bind matrix {k} (joint '{}') is singular or absurd (scale {:.3e}, translation {:.3e}): it cannot undo a rest pose",
                                skin.index(),
                                j.name().unwrap_or("unnamed"),
                                det.cbrt(),
                                ibm.translation.length()
                            )));
                        }
                        bind.push(world[j.index()] * ibm);
                    }
                    Some((map, bind))
                }
                None => None,
            };
            // Rigid binding for meshes without a skin (or primitives without weights).
            let rigid_joint = if in_skeleton[node.index()] {
                Some(node.index())
            } else {
                skeleton_above[node.index()]
            }
            .and_then(|a| node_to_joint[a]);
            for (pi, prim) in mesh.primitives().enumerate() {
                let pname = if mesh.primitives().len() > 1 {
                    format!("{mesh_name}.{pi}")
                } else {
                    mesh_name.clone()
                };
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    self.warnings
                        .push(format!("{pname}: primitive mode {:?} skipped", prim.mode()));
                    continue;
                }
                let reader = prim.reader(get);
                let positions: Vec<Vec3> = match reader.read_positions() {
                    Some(p) => p.map(Vec3::from).collect(),
                    None => {
                        self.warnings.push(format!("{pname}: no POSITION, skipped"));
                        continue;
                    }
                };
                if positions.iter().any(|p| !p.is_finite()) {
                    return Err(self.err(format!("{pname}: POSITION holds NaN or infinity")));
                }
                let nv = positions.len();
                // Primitives may share one vertex buffer (one skin's vertices, each piece of
                // the body its own index range): every piece decodes the buffer, bounded here,
                // but binds, skins and counts only the vertices its triangles use.
                decoded_vertices += nv;
                if decoded_vertices > limits::DECODED_VERTICES {
                    return Err(FileError::new(
                        self.path,
                        ImportError::over_limit(
                            "vertices decoded (primitives sharing vertex buffers)",
                            decoded_vertices,
                            limits::DECODED_VERTICES,
                        ),
                    ));
                }
                // Per-vertex attributes must have one value per position; otherwise they are
                // dropped (normals are then recomputed), with a warning.
                let mut per_vertex = |what: &str, len: usize| {
                    if len != nv {
                        self.warnings.push(format!(
                            "{pname}: {what} has {len} values for {nv} vertices, ignored"
                        ));
                    }
                    len == nv
                };
                let normals: Option<Vec<Vec3>> = reader
                    .read_normals()
                    .map(|it| it.map(Vec3::from).collect::<Vec<_>>())
                    .filter(|n| per_vertex("NORMAL", n.len()));
                let uvs: Option<Vec<Vec2>> = reader
                    .read_tex_coords(0)
                    .map(|t| t.into_f32().map(Vec2::from).collect::<Vec<_>>())
                    .filter(|t| per_vertex("TEXCOORD_0", t.len()));
                let indices: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..nv as u32).collect(),
                };
                if let Some(bad) = indices.iter().find(|i| **i as usize >= nv) {
                    return Err(self.err(format!(
                        "{pname}: index {bad} is out of range ({nv} vertices)"
                    )));
                }
                let mut triangles: Vec<[u32; 3]> = indices
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                    .collect();
                if triangles.is_empty() {
                    self.warnings
                        .push(format!("{pname}: no triangles, skipped"));
                    continue;
                }
                total_triangles += triangles.len();
                if total_triangles > limits::TRIANGLES {
                    return Err(FileError::new(
                        self.path,
                        ImportError::over_limit("triangles", total_triangles, limits::TRIANGLES),
                    ));
                }
                let kept = keep_used_vertices(nv, &mut triangles);
                total_vertices += kept.len();
                if total_vertices > limits::VERTICES {
                    return Err(FileError::new(
                        self.path,
                        ImportError::over_limit("vertices", total_vertices, limits::VERTICES),
                    ));
                }
                let nk = kept.len();
                let uvs = uvs.map(|t| kept.iter().map(|&v| t[v]).collect());
                // Influences per kept vertex in skin-joint space.
                let mut raw: Vec<Vec<(u16, f32)>> = vec![Vec::new(); nk];
                let mut has_weights = false;
                if skin_bind.is_some() {
                    for set in 0..2 {
                        let (Some(js), Some(ws)) =
                            (reader.read_joints(set), reader.read_weights(set))
                        else {
                            continue;
                        };
                        has_weights = true;
                        let js: Vec<[u16; 4]> = js.into_u16().collect();
                        let ws: Vec<[f32; 4]> = ws.into_f32().collect();
                        if js.len() != nv || ws.len() != nv {
                            return Err(self.err(format!(
                                "{pname}: JOINTS_{set}/WEIGHTS_{set} count differs from POSITION"
                            )));
                        }
                        for (r, &v) in raw.iter_mut().zip(&kept) {
                            for k in 0..4 {
                                if !ws[v][k].is_finite() {
                                    return Err(
                                        self.err(format!("{pname}: WEIGHTS_{set} holds NaN"))
                                    );
                                }
                                r.push((js[v][k], ws[v][k]));
                            }
                        }
                    }
                }
                let mut mesh_out = SkinnedMesh {
                    name: pname.clone(),
                    positions: Vec::with_capacity(nk),
                    normals: Vec::with_capacity(nk),
                    uvs,
                    triangles,
                    joints: Vec::with_capacity(nk),
                    weights: Vec::with_capacity(nk),
                    material: prim.material().index(),
                };
                match (&skin_bind, has_weights) {
                    (Some((map, bind)), true) => {
                        for (r, &v) in raw.iter().zip(&kept) {
                            if let Some((j, _)) =
                                r.iter().find(|(j, w)| *w > 0.0 && *j as usize >= map.len())
                            {
                                return Err(self.err(format!(
                                    "{pname}: vertex {v} uses joint {j}, the skin has {}",
                                    map.len()
                                )));
                            }
                            let (js, ws) = SkinnedMesh::normalize_influences(r, 0);
                            // Bind-pose world position: the rest skinning of the file.
                            let mut m = glam::Mat3A::ZERO;
                            let mut t = Vec3A::ZERO;
                            let mut jo = [0u16; 8];
                            for k in 0..8 {
                                if ws[k] == 0.0 {
                                    break;
                                }
                                let b = &bind[js[k] as usize];
                                m += b.matrix3 * ws[k];
                                t += b.translation * ws[k];
                                jo[k] = map[js[k] as usize];
                            }
                            let a = Affine3A {
                                matrix3: m,
                                translation: t,
                            };
                            mesh_out.positions.push(a.transform_point3(positions[v]));
                            let nrm = normals.as_ref().map(|n| n[v]).unwrap_or(Vec3::ZERO);
                            mesh_out.normals.push(transform_normal(&a, nrm));
                            mesh_out.joints.push(jo);
                            mesh_out.weights.push(ws);
                        }
                    }
                    _ => {
                        let Some(j) =
                            rigid_joint.or(if skin_bind.is_some() { Some(0) } else { None })
                        else {
                            self.warnings.push(format!(
                                "{pname}: not skinned and not under any joint, skipped"
                            ));
                            continue;
                        };
                        let a = world[node.index()];
                        for &v in &kept {
                            mesh_out.positions.push(a.transform_point3(positions[v]));
                            let nrm = normals.as_ref().map(|n| n[v]).unwrap_or(Vec3::ZERO);
                            mesh_out.normals.push(transform_normal(&a, nrm));
                            let mut jo = [0u16; 8];
                            let mut wo = [0f32; 8];
                            jo[0] = j as u16;
                            wo[0] = 1.0;
                            mesh_out.joints.push(jo);
                            mesh_out.weights.push(wo);
                        }
                    }
                }
                if normals.is_none() || mesh_out.normals.contains(&Vec3::ZERO) {
                    mesh_out.normals = smooth_normals(&mesh_out.positions, &mesh_out.triangles);
                }
                if mesh_out.positions.iter().any(|p| !p.is_finite()) {
                    return Err(self.err(format!("{pname}: skinned bind positions are not finite")));
                }
                out.push(mesh_out);
            }
        }
        Ok(out)
    }

    fn animations(
        &mut self,
        nodes: &[gltf::Node],
        node_to_joint: &[Option<usize>],
        order: &[usize],
        above: &[Affine3A],
        skeleton: &Skeleton,
    ) -> Result<Vec<Clip>, FileError> {
        let buffers = self.buffers;
        let get = |b: gltf::Buffer| Some(&buffers[b.index()][..]);
        let nj = skeleton.len();
        let mut clips = Vec::new();
        for anim in self.doc.animations() {
            let aname = anim
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("animation_{}", anim.index()));
            // Channels on skeleton joints, read as (joint, property, times, values, interpolation).
            #[derive(PartialEq)]
            enum Kind {
                Rotation,
                Translation,
                /// A joint's scale, as a share of its rest scale (the mean of the axes).
                Scale(f32),
            }
            struct Track {
                joint: usize,
                kind: Kind,
                times: Vec<f32>,
                values: Vec<[f32; 4]>,
                interp: Interpolation,
            }
            let mut tracks = Vec::new();
            // The furthest a joint's scale goes from its rest scale (a share), for a warning.
            let mut scaled = 0.0f32;
            for ch in anim.channels() {
                let target = ch.target();
                let Some(joint) = node_to_joint[target.node().index()] else {
                    continue;
                };
                let kind = match target.property() {
                    Property::Rotation => Kind::Rotation,
                    Property::Translation => Kind::Translation,
                    Property::Scale => {
                        let rest = Vec3::from(target.node().transform().decomposed().2);
                        Kind::Scale(mean_abs(&rest.to_array()).max(1e-12))
                    }
                    _ => continue,
                };
                let reader = ch.reader(get);
                let times: Vec<f32> = reader
                    .read_inputs()
                    .ok_or_else(|| self.err(format!("animation '{aname}': missing sampler input")))?
                    .collect();
                let values: Vec<[f32; 4]> = match reader.read_outputs() {
                    Some(gltf::animation::util::ReadOutputs::Rotations(r)) => {
                        r.into_f32().collect()
                    }
                    Some(gltf::animation::util::ReadOutputs::Translations(t)) => {
                        t.map(|v| [v[0], v[1], v[2], 0.0]).collect()
                    }
                    Some(gltf::animation::util::ReadOutputs::Scales(t)) => {
                        t.map(|v| [v[0], v[1], v[2], 0.0]).collect()
                    }
                    _ => {
                        return Err(self.err(format!("animation '{aname}': missing sampler output")))
                    }
                };
                let interp = ch.sampler().interpolation();
                let per_key = if interp == Interpolation::CubicSpline {
                    3
                } else {
                    1
                };
                if times.is_empty() || values.len() != times.len() * per_key {
                    return Err(self.err(format!(
                        "animation '{aname}': {} keys but {} output values",
                        times.len(),
                        values.len()
                    )));
                }
                if times.iter().any(|t| !t.is_finite())
                    || values.iter().flatten().any(|v| !v.is_finite())
                {
                    return Err(self.err(format!("animation '{aname}': NaN or infinity in keys")));
                }
                if times.windows(2).any(|w| w[1] < w[0]) {
                    return Err(
                        self.err(format!("animation '{aname}': key times are not increasing"))
                    );
                }
                if let Kind::Scale(rest) = kind {
                    for v in &values {
                        let off = (mean_abs(v) / rest - 1.0).abs();
                        if off.is_finite() {
                            scaled = scaled.max(off);
                        }
                    }
                }
                tracks.push(Track {
                    joint,
                    kind,
                    times,
                    values,
                    interp,
                });
            }
            if tracks.is_empty() {
                self.warnings
                    .push(format!("animation '{aname}' animates no joint, skipped"));
                continue;
            }
            if scaled > 0.01 {
                self.warnings.push(format!(
                    "animation '{aname}' scales joints (up to {:.0} % from their size): their children move with the scale, but a copy does not scale the body it is put on",
                    100.0 * scaled
                ));
            }
            let t0 = tracks
                .iter()
                .map(|t| t.times[0])
                .fold(f32::INFINITY, f32::min);
            let t1 = tracks
                .iter()
                .map(|t| *t.times.last().unwrap())
                .fold(f32::NEG_INFINITY, f32::max);
            let fps = detect_fps(tracks.iter().map(|t| t.times.as_slice()));
            // Bounded before the clip is allocated: keys at 1e9 s, or spanning ±3e38 (an
            // infinite span, which `as usize` would turn into 0 frames), are refused.
            let span = f64::from(t1) - f64::from(t0);
            if !(span <= limits::CLIP_SECONDS) {
                return Err(FileError::new(
                    self.path,
                    ImportError::over_limit(
                        format!("animation '{aname}': its keys span (s)"),
                        format!("{span:.3e}"),
                        limits::CLIP_SECONDS,
                    ),
                ));
            }
            let frames = (span * f64::from(fps) + 0.01).floor() as usize + 1;
            if frames > limits::FRAMES || frames.saturating_mul(nj) > limits::JOINT_FRAMES {
                return Err(FileError::new(
                    self.path,
                    ImportError::over_limit(
                        format!("animation '{aname}': frames × joints ({frames} × {nj})"),
                        frames.saturating_mul(nj),
                        limits::JOINT_FRAMES.min(limits::FRAMES.saturating_mul(nj)),
                    ),
                ));
            }
            let mut clip = Clip::rest(skeleton, frames, fps, &aname);
            // The rest pose of roots has the nodes above baked in: undo it while sampling.
            let node_rest: Vec<Transform> = order
                .iter()
                .map(|&nd| Transform::from_affine(&node_local(&nodes[nd])))
                .collect();
            let mut local_r: Vec<Quat> = node_rest.iter().map(|t| t.rotation).collect();
            let mut local_t: Vec<Vec3> = node_rest.iter().map(|t| t.translation).collect();
            let mut animated_t = vec![false; nj];
            for t in &tracks {
                if t.kind == Kind::Translation {
                    animated_t[t.joint] = true;
                }
            }
            // Animated scale: each joint's share of its rest scale, and that of it and its
            // ancestors together, by which its children's offsets shrink or grow. The clip has
            // no scale, so a joint scaled to nothing takes its children with it in position
            // (an animation that pops the body in from nothing collapses there, and fidelity
            // leaves those frames out).
            let any_scale = tracks.iter().any(|t| matches!(t.kind, Kind::Scale(_)));
            let mut share = vec![1.0f32; nj];
            let mut chain = vec![1.0f32; nj];
            for f in 0..frames {
                let time = t0 + f as f32 / fps;
                for (j, nt) in node_rest.iter().enumerate() {
                    local_r[j] = nt.rotation;
                    local_t[j] = nt.translation;
                }
                if any_scale {
                    share.fill(1.0);
                }
                for t in &tracks {
                    let v = sample(
                        &t.times,
                        &t.values,
                        t.interp,
                        time,
                        t.kind == Kind::Rotation,
                    );
                    match t.kind {
                        Kind::Rotation => local_r[t.joint] = Quat::from_array(v).normalize(),
                        Kind::Translation => local_t[t.joint] = Vec3::new(v[0], v[1], v[2]),
                        Kind::Scale(rest) => share[t.joint] = mean_abs(&v) / rest,
                    }
                }
                if any_scale {
                    for j in 0..nj {
                        let parent = skeleton.parents[j];
                        chain[j] = share[j] * parent.map_or(1.0, |p| chain[p]);
                        if let Some(p) = parent {
                            local_t[j] *= chain[p];
                        }
                    }
                }
                clip.rotations_at_mut(f)[..nj].copy_from_slice(&local_r[..nj]);
                clip.translations_at_mut(f)[..nj].copy_from_slice(&local_t[..nj]);
                for j in 0..nj {
                    if skeleton.parents[j].is_none() {
                        let m = above[j]
                            * Affine3A::from_scale_rotation_translation(
                                node_rest[j].scale,
                                local_r[j],
                                local_t[j],
                            );
                        let tt = Transform::from_affine(&m);
                        clip.rotations_at_mut(f)[j] = tt.rotation;
                        clip.translations_at_mut(f)[j] = tt.translation;
                    }
                }
            }
            for (j, a) in animated_t.iter().enumerate() {
                clip.animated_translation[j] = *a || skeleton.parents[j].is_none();
            }
            clip.validate(nj)
                .map_err(|e| self.err(format!("animation '{aname}': {e}")))?;
            clips.push(clip);
        }
        Ok(clips)
    }
}

/// The scale along each axis of `m` when it is not one rotation times one uniform scale
/// (unequal axes, axes that are not perpendicular: a shear, or a mirror, given as negative
/// lengths); `None` for an even one.
fn uneven_scale(m: &Affine3A) -> Option<Vec3> {
    let c = [m.matrix3.x_axis, m.matrix3.y_axis, m.matrix3.z_axis].map(Vec3::from);
    let len = Vec3::new(c[0].length(), c[1].length(), c[2].length());
    let mean = (len.x + len.y + len.z) / 3.0;
    if mean < 1e-12 {
        return Some(len);
    }
    let even = (len - Vec3::splat(mean)).abs().max_element() <= 1e-3 * mean;
    let square = [(0, 1), (1, 2), (0, 2)]
        .iter()
        .all(|(a, b)| c[*a].dot(c[*b]).abs() <= 1e-3 * mean * mean);
    let mirror = m.matrix3.determinant() < 0.0;
    (!(even && square) || mirror).then_some(if mirror { -len } else { len })
}

fn ancestors(i: usize, parent: &[Option<usize>]) -> impl Iterator<Item = usize> + '_ {
    std::iter::successors(parent[i], move |c| parent[*c])
}

fn dedupe_names(names: &mut [String]) {
    let mut seen = std::collections::HashMap::<String, usize>::new();
    for n in names.iter_mut() {
        let c = seen.entry(n.clone()).or_insert(0);
        if *c > 0 {
            *n = format!("{n}.{c}");
        }
        *c += 1;
    }
}

fn guess_mime(bytes: &[u8]) -> &'static str {
    if bytes.starts_with(&[0x89, b'P', b'N', b'G']) {
        "image/png"
    } else {
        "image/jpeg"
    }
}

fn transform_normal(a: &Affine3A, n: Vec3) -> Vec3 {
    let inv_t = a.matrix3.inverse().transpose();
    Vec3::from(inv_t * Vec3A::from(n)).normalize_or_zero()
}

/// The vertices of `nv` that `triangles` use, in their order; the triangles are renumbered
/// onto them.
fn keep_used_vertices(nv: usize, triangles: &mut [[u32; 3]]) -> Vec<usize> {
    let mut used = vec![false; nv];
    for &v in triangles.iter().flatten() {
        used[v as usize] = true;
    }
    let kept: Vec<usize> = (0..nv).filter(|&v| used[v]).collect();
    if kept.len() < nv {
        let mut new_index = vec![u32::MAX; nv];
        for (k, &v) in kept.iter().enumerate() {
            new_index[v] = k as u32;
        }
        for v in triangles.iter_mut().flatten() {
            *v = new_index[*v as usize];
        }
    }
    kept
}

/// Area-weighted vertex normals.
pub fn smooth_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let f = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += f;
        }
    }
    n.into_iter()
        .map(|v| v.try_normalize().unwrap_or(Vec3::Y))
        .collect()
}

/// Frame rate from key spacing: the median key interval, rounded to whole frames per second.
fn detect_fps<'a>(times: impl Iterator<Item = &'a [f32]>) -> f32 {
    let mut deltas: Vec<f32> = Vec::new();
    for t in times {
        deltas.extend(t.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 1e-4));
    }
    if deltas.is_empty() {
        return 30.0;
    }
    deltas.sort_by(f32::total_cmp);
    let median = deltas[deltas.len() / 2];
    (1.0 / median).round().clamp(10.0, 120.0)
}

/// Value of a sampler at `time` (clamped to its keys). Rotations are slerped (LINEAR) or
/// Hermite-interpolated and normalised (CUBICSPLINE).
fn sample(
    times: &[f32],
    values: &[[f32; 4]],
    interp: Interpolation,
    time: f32,
    rotation: bool,
) -> [f32; 4] {
    let cubic = interp == Interpolation::CubicSpline;
    let value = |k: usize| if cubic { values[3 * k + 1] } else { values[k] };
    let last = times.len() - 1;
    if time <= times[0] {
        return value(0);
    }
    if time >= times[last] {
        return value(last);
    }
    let k = times
        .partition_point(|t| *t <= time)
        .saturating_sub(1)
        .min(last - 1);
    let dt = times[k + 1] - times[k];
    let s = if dt > 0.0 {
        (time - times[k]) / dt
    } else {
        0.0
    };
    match interp {
        Interpolation::Step => value(k),
        Interpolation::Linear => {
            let (a, b) = (value(k), value(k + 1));
            if rotation {
                Quat::from_array(a)
                    .normalize()
                    .slerp(Quat::from_array(b).normalize(), s)
                    .to_array()
            } else {
                std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
            }
        }
        Interpolation::CubicSpline => {
            let p0 = values[3 * k + 1];
            let m0 = values[3 * k + 2]; // out-tangent of key k
            let p1 = values[3 * (k + 1) + 1];
            let m1 = values[3 * (k + 1)]; // in-tangent of key k+1
            let (s2, s3) = (s * s, s * s * s);
            let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
            let h10 = s3 - 2.0 * s2 + s;
            let h01 = -2.0 * s3 + 3.0 * s2;
            let h11 = s3 - s2;
            std::array::from_fn(|i| h00 * p0[i] + h10 * dt * m0[i] + h01 * p1[i] + h11 * dt * m1[i])
        }
    }
}

/// The mean size of a scale's three factors: a mirrored axis (−1) is as long as an unmirrored
/// one, so a joint mirrored at rest and kept so in a clip keeps its size.
fn mean_abs(v: &[f32]) -> f32 {
    v.iter().take(3).map(|x| x.abs()).sum::<f32>() / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_spline_hits_keys_and_follows_tangents() {
        // Keys at t=0 (value 0, out-tangent 1) and t=1 (value 1, in-tangent 1): a straight line.
        let times = [0.0, 1.0];
        let values = [
            [0.0; 4],
            [0.0; 4],
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0; 4],
        ];
        for s in [0.0f32, 0.25, 0.5, 0.9] {
            let v = sample(&times, &values, Interpolation::CubicSpline, s, false);
            assert!((v[0] - s).abs() < 1e-6, "{s}: {v:?}");
        }
    }

    #[test]
    fn step_holds_and_linear_slerps() {
        let times = [0.0, 1.0];
        let a = Quat::IDENTITY.to_array();
        let b = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2).to_array();
        let v = sample(&times, &[a, b], Interpolation::Step, 0.7, true);
        assert_eq!(v, a);
        let v = Quat::from_array(sample(&times, &[a, b], Interpolation::Linear, 0.5, true));
        let want = Quat::from_rotation_y(std::f32::consts::FRAC_PI_4);
        assert!(v.angle_between(want) < 1e-5);
    }

    #[test]
    fn fps_from_key_spacing() {
        let t: Vec<f32> = (0..10).map(|i| i as f32 / 24.0).collect();
        assert_eq!(detect_fps(std::iter::once(t.as_slice())), 24.0);
    }

    #[test]
    fn uris_outside_the_folder_are_refused() {
        use crate::io::FileErrorKind;
        let dir = std::env::temp_dir();
        for uri in [
            "../x.bin",
            "/etc/passwd",
            "C:/x.bin",
            "file:///etc/passwd",
            "a/../../x.bin",
        ] {
            let e = read_uri(uri, &dir, Path::new("t.gltf")).unwrap_err();
            assert!(
                matches!(&e.kind, FileErrorKind::Import(ImportError::Refused(m)) if m.contains("outside")),
                "{uri}: {e}"
            );
        }
    }
}
