//! `tangent inspect FILE [--json]`: what a character or motion file holds, and its bone map.

use serde::Serialize;
use std::path::PathBuf;
use tangent_core::io::{gltf_import, load};
use tangent_core::rig::{BoneMap, Character, Clip};

#[derive(clap::Args, Debug)]
pub struct InspectArgs {
    /// A character (.glb, .gltf, .vrm), a motion (.bvh, or a glTF animation library), `builtin:NAME`, or `builtin` to list them.
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the detected bone map to this file (RON, or JSON by extension) for editing.
    #[arg(long)]
    pub write_map: Option<PathBuf>,
}

#[derive(Serialize)]
pub struct Inspection {
    pub file: String,
    pub kind: &'static str,
    pub name: String,
    pub height_m: f32,
    pub joints: Vec<JointInfo>,
    pub meshes: Vec<MeshInfo>,
    pub vertices: usize,
    pub triangles: usize,
    pub animations: Vec<AnimationInfo>,
    pub bone_map: BoneMapInfo,
    /// What the importer decided of the file's conventions (units, up axis) and why.
    pub conventions: Vec<String>,
    pub warnings: Vec<String>,
}

#[derive(Serialize)]
pub struct JointInfo {
    pub name: String,
    pub parent: Option<String>,
}

#[derive(Serialize)]
pub struct MeshInfo {
    pub name: String,
    pub vertices: usize,
    pub triangles: usize,
}

#[derive(Serialize)]
pub struct AnimationInfo {
    pub name: String,
    pub frames: usize,
    pub fps: f32,
    pub seconds: f32,
}

#[derive(Serialize)]
pub struct BoneMapInfo {
    pub convention: String,
    /// Profile bone → joint name (null when unmapped), in profile order.
    pub bones: Vec<(String, Option<String>)>,
    pub unmapped: Vec<String>,
    /// What `BoneMap::check` finds: errors (a copy through the map would be wrong, and
    /// `retarget` refuses it) and warnings.
    pub errors: Vec<String>,
    pub warnings: Vec<String>,
    /// What detection decided against the names (`BoneMap::notes`).
    pub notes: Vec<String>,
}

/// Gather the facts `inspect` prints.
pub fn inspect(file: &std::path::Path) -> anyhow::Result<(Inspection, Character, BoneMap)> {
    let is_bvh = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bvh"));
    let mut conventions = Vec::new();
    let (character, clips, warnings, kind): (Character, Vec<Clip>, Vec<String>, &'static str) =
        if is_bvh {
            let (performer, clip, decided) = tangent_core::io::bvh::load_bvh(file)?;
            conventions.push(format!("units: {}", decided.units));
            conventions.push(format!("up: {}", decided.up));
            (performer, vec![clip], decided.notes, "motion")
        } else {
            // A glTF without a mesh is an animation library: listed as a motion. Anything not a
            // glTF is refused as a character is, naming its extension.
            let resolved = tangent_core::io::builtin::resolve(file)?;
            let gltf = resolved.extension().is_some_and(|e| {
                load::GLTF_EXTENSIONS
                    .iter()
                    .any(|g| e.eq_ignore_ascii_case(g))
            });
            let a: gltf_import::GltfAsset = if gltf {
                load::load_motion_library(file)?
            } else {
                load::load_character(file)?
            };
            conventions.push(format!("units: {}", a.decisions.units));
            conventions.push(format!("up: {}", a.decisions.up));
            let kind = if a.character.meshes.is_empty() {
                "motion"
            } else {
                "character"
            };
            (a.character, a.clips, a.warnings, kind)
        };
    let map = BoneMap::detect(&character.skeleton);
    let findings = map.check(&character.skeleton);
    let s = &character.skeleton;
    let info = Inspection {
        file: file.display().to_string(),
        kind,
        name: character.name.clone(),
        height_m: character.height(),
        joints: (0..s.len())
            .map(|j| JointInfo {
                name: s.names[j].clone(),
                parent: s.parents[j].map(|p| s.names[p].clone()),
            })
            .collect(),
        meshes: character
            .meshes
            .iter()
            .map(|m| MeshInfo {
                name: m.name.clone(),
                vertices: m.positions.len(),
                triangles: m.triangles.len(),
            })
            .collect(),
        vertices: character.vertex_count(),
        triangles: character.triangle_count(),
        animations: clips
            .iter()
            .map(|c| AnimationInfo {
                name: c.name.clone(),
                frames: c.frame_count(),
                fps: c.fps,
                seconds: c.duration(),
            })
            .collect(),
        bone_map: BoneMapInfo {
            convention: map.convention.clone(),
            bones: tangent_core::rig::ProfileBone::ALL
                .iter()
                .map(|b| {
                    (
                        b.name().to_string(),
                        map.get(*b).map(|j| s.names[j].clone()),
                    )
                })
                .collect(),
            unmapped: map
                .unmapped()
                .iter()
                .map(|b| b.name().to_string())
                .collect(),
            errors: findings
                .iter()
                .filter(|f| f.severity == tangent_core::rig::bone_map::Severity::Error)
                .map(|f| f.message.clone())
                .collect(),
            warnings: findings
                .iter()
                .filter(|f| f.severity != tangent_core::rig::bone_map::Severity::Error)
                .map(|f| f.message.clone())
                .collect(),
            notes: map.notes.clone(),
        },
        conventions,
        warnings,
    };
    Ok((info, character, map))
}

/// `tangent inspect builtin`: every built-in name with its kind and file.
fn list_builtins(json: bool) -> anyhow::Result<()> {
    use tangent_core::io::builtin::{assets_dir, BUILTINS, PREFIX};
    let dir = assets_dir();
    if json {
        let rows: Vec<serde_json::Value> = BUILTINS
            .iter()
            .map(|(name, kind, file, about)| {
                serde_json::json!({
                    "name": format!("{PREFIX}{name}"),
                    "kind": kind,
                    "file": dir.join(file).display().to_string(),
                    "present": dir.join(file).is_file(),
                    "about": about,
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!("built-in assets in {}:", dir.display());
    for (name, kind, file, about) in BUILTINS {
        let present = if dir.join(file).is_file() {
            ""
        } else {
            "  (MISSING)"
        };
        println!(
            "  {:<16} {:<7} {about}{present}",
            format!("{PREFIX}{name}"),
            format!("{kind:?}").to_lowercase()
        );
    }
    println!(
        "default scene: --source {} --motion {} --target {}",
        tangent_core::io::builtin::DEFAULT_SOURCE,
        tangent_core::io::builtin::DEFAULT_MOTION,
        tangent_core::io::builtin::DEFAULT_TARGET
    );
    Ok(())
}

pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    if args.file.as_os_str() == "builtin" {
        return list_builtins(args.json);
    }
    if let Some(out) = &args.write_map {
        tangent_core::io::Outputs::new()
            .input(&args.file)
            .output("--write-map", out)
            .check()?;
    }
    let (info, character, map) = inspect(&args.file)?;
    if let Some(out) = &args.write_map {
        tangent_core::io::bone_map_file::save_bone_map(&map, &character.skeleton, out)?;
        eprintln!("bone map written to {}", out.display());
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    println!("{} ({}): {}", info.file, info.kind, info.name);
    println!("  height {:.3} m", info.height_m);
    for c in &info.conventions {
        println!("  {c}");
    }
    println!("  {} joints", info.joints.len());
    for j in &info.joints {
        println!(
            "    {:<32} <- {}",
            j.name,
            j.parent.as_deref().unwrap_or("(root)")
        );
    }
    println!(
        "  {} meshes, {} vertices, {} triangles",
        info.meshes.len(),
        info.vertices,
        info.triangles
    );
    for m in &info.meshes {
        println!(
            "    {:<32} {:>7} verts {:>7} tris",
            m.name, m.vertices, m.triangles
        );
    }
    println!("  {} animations", info.animations.len());
    for a in &info.animations {
        println!(
            "    {:<32} {:>6} frames at {} fps ({:.2} s)",
            a.name, a.frames, a.fps, a.seconds
        );
    }
    println!("  bone map ({}):", info.bone_map.convention);
    for (b, j) in &info.bone_map.bones {
        println!("    {:<16} {}", b, j.as_deref().unwrap_or("-- UNMAPPED --"));
    }
    if info.bone_map.unmapped.is_empty() {
        println!("  every profile bone is mapped");
    } else {
        println!(
            "  unmapped profile bones: {}",
            info.bone_map.unmapped.join(", ")
        );
    }
    for n in &info.bone_map.notes {
        println!("  bone map: {n}");
    }
    for e in &info.bone_map.errors {
        println!("  bone map error: {e}");
    }
    for w in &info.bone_map.warnings {
        println!("  bone map warning: {w}");
    }
    for w in &info.warnings {
        println!("  warning: {w}");
    }
    Ok(())
}
