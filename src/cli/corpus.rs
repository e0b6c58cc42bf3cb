//! The copy corpus: every motion in `../shared/data/motions` (CMU, Bandai) and
//! `incoming/motions` (BVH from more pipelines, and every clip of an animation library), the
//! built-in motions and RobotExpressive's animations, copied onto every body in
//! `../shared/data/characters`, `incoming/characters` and the built-in ones. `tangent bench fidelity` prints its
//! table; `tests/corpus.rs` checks it and exports every copy for the glTF validator.

use std::path::{Path, PathBuf};
use tangent_core::io::builtin::{self, Kind};
use tangent_core::io::gltf_import::GltfAsset;
use tangent_core::io::load::{self, Motion};
use tangent_core::io::{FileError, FileErrorKind};
use tangent_core::perception::measures::fidelity::Fidelity;
use tangent_core::retarget::scene::{MapOverrides, Scene, SceneError, SceneSpec};

/// One motion of the corpus and the body that wears it first.
#[derive(Clone, Debug)]
pub struct CorpusMotion {
    /// A short name for tables: `002_01`, `bandai/bow_normal_001`, `builtin:clap`,
    /// `robot:Wave`.
    pub name: String,
    pub file: PathBuf,
    /// The glTF animation, for a file with several.
    pub animation: Option<String>,
    /// The source body: a BVH is worn by the MakeHuman CMU-rig body first; a glTF motion is
    /// played by its own body.
    pub wearer: PathBuf,
    /// Performed by a person (motion capture or keyed on a human body), not the toy robot:
    /// only these must meet the fidelity bounds.
    pub human: bool,
}

/// Files from more pipelines (`../shared/data/SOURCES.md`, "incoming"): in the corpus, like
/// the others, wherever they have not been moved yet.
pub const INCOMING_MOTIONS: &str = "incoming/motions";
pub const INCOMING_CHARACTERS: &str = "incoming/characters";
/// The extensions a body is taken from.
const BODY_EXTENSIONS: &[&str] = &["glb", "gltf", "vrm"];

/// The files in `dir` whose extension is one of `extensions` (any case), sorted.
fn files_with(dir: &Path, extensions: &[&str]) -> Result<Vec<PathBuf>, FileError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| FileError::new(dir, FileErrorKind::List(std::sync::Arc::new(e))))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .is_some_and(|x| extensions.iter().any(|e| x.eq_ignore_ascii_case(e)))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// The BVH wearer among the shared bodies.
pub const BVH_WEARER: &str = "characters/MH_adult_male_cmu_rig.glb";

/// The motions of the corpus, in a stable order; `shared` is `../shared/data`.
pub fn motions(shared: &Path) -> Result<Vec<CorpusMotion>, FileError> {
    let wearer = shared.join(BVH_WEARER);
    let mut out = Vec::new();
    for sub in ["motions", "motions/bandai", INCOMING_MOTIONS] {
        let dir = shared.join(sub);
        if sub == INCOMING_MOTIONS && !dir.is_dir() {
            continue;
        }
        for f in files_with(&dir, &["bvh"])? {
            let stem = f.file_stem().unwrap_or_default().to_string_lossy();
            let name = match sub {
                "motions/bandai" => format!(
                    "bandai/{}",
                    stem.trim_start_matches("dataset-1_")
                        .trim_start_matches("dataset-2_")
                ),
                _ => stem.into_owned(),
            };
            out.push(CorpusMotion {
                name,
                file: f,
                animation: None,
                wearer: wearer.clone(),
                human: true,
            });
        }
    }
    // Animation libraries (a skin and clips, no mesh): every clip, worn like a BVH.
    let library = shared.join(INCOMING_MOTIONS);
    if library.is_dir() {
        for f in files_with(&library, &["glb", "gltf"])? {
            let stem = f.file_stem().unwrap_or_default().to_string_lossy();
            for clip in tangent_core::io::load::load_motion_library(&f)?.clips {
                // Blender names an action after its armature: `Rig_Medium|Walking_A`.
                let short = clip.name.rsplit('|').next().unwrap_or(&clip.name);
                out.push(CorpusMotion {
                    name: format!("{stem}:{short}"),
                    file: f.clone(),
                    animation: Some(clip.name.clone()),
                    wearer: wearer.clone(),
                    human: true,
                });
            }
        }
    }
    for (name, kind, _, _) in builtin::BUILTINS {
        if *kind == Kind::Motion {
            let file = PathBuf::from(format!("{}{name}", builtin::PREFIX));
            out.push(CorpusMotion {
                name: format!("{}{name}", builtin::PREFIX),
                wearer: file.clone(),
                file,
                animation: None,
                human: true,
            });
        }
    }
    let robot = shared.join("characters/RobotExpressive.glb");
    if robot.is_file() {
        let asset = tangent_core::io::gltf_import::load_gltf(&robot)?;
        for clip in &asset.clips {
            out.push(CorpusMotion {
                name: format!("robot:{}", clip.name),
                file: robot.clone(),
                animation: Some(clip.name.clone()),
                wearer: robot.clone(),
                human: false,
            });
        }
    }
    Ok(out)
}

/// The bodies of the corpus: every shared character, then the built-in bodies.
pub fn bodies(shared: &Path) -> Result<Vec<PathBuf>, FileError> {
    let mut out = files_with(&shared.join("characters"), &["glb"])?;
    let incoming = shared.join(INCOMING_CHARACTERS);
    if incoming.is_dir() {
        out.extend(files_with(&incoming, BODY_EXTENSIONS)?);
        // A text glTF sits in a folder of its own, with its buffers and images.
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(&incoming)
            .map_err(|e| FileError::new(&incoming, FileErrorKind::List(std::sync::Arc::new(e))))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        dirs.sort();
        for d in dirs {
            out.extend(files_with(&d, &["gltf"])?);
        }
    }
    for (name, kind, _, _) in builtin::BUILTINS {
        if *kind == Kind::Body {
            out.push(PathBuf::from(format!("{}{name}", builtin::PREFIX)));
        }
    }
    Ok(out)
}

/// A body's short name for tables: the file stem, or `builtin:NAME`.
pub fn body_name(path: &Path) -> String {
    let s = path.to_string_lossy();
    if s.starts_with(builtin::PREFIX) {
        return s.into_owned();
    }
    path.file_stem()
        .map(|x| x.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// One pair of the corpus: how the copy came out.
pub struct CorpusCase {
    pub motion: CorpusMotion,
    pub body: PathBuf,
    /// The scene, or why it could not be made.
    pub scene: Result<Scene, SceneError>,
}

impl CorpusCase {
    /// Fidelity of the motion worn by the source body (`None` when the source plays its own
    /// animation) and of the copy on the body.
    pub fn fidelity(&self) -> Option<(Option<Fidelity>, Option<Fidelity>)> {
        let s = self.scene.as_ref().ok()?;
        let p = s.performance();
        let worn = s.performer.as_ref().and_then(|_| {
            tangent_core::perception::measures::fidelity(&p, &s.source_performance())
        });
        let copy = tangent_core::perception::measures::fidelity(&p, &s.target_performance(&s.copy));
        Some((worn, copy))
    }
}

/// Every (motion, body) pair of the corpus, each body and motion file loaded once; `each`
/// sees every case as it is made (the scenes are not kept).
pub fn run(shared: &Path, mut each: impl FnMut(CorpusCase)) -> Result<(), FileError> {
    let motions = motions(shared)?;
    let bodies = bodies(shared)?;
    let body_assets: Vec<Result<GltfAsset, FileError>> =
        bodies.iter().map(|b| load::load_character(b)).collect();
    // The wearers and motions, loaded once each: (file, animation, wearer and motion).
    type Loaded = Result<(GltfAsset, Option<Motion>), FileError>;
    let mut cache: Vec<(PathBuf, Option<String>, Loaded)> = Vec::new();
    for m in motions {
        let key = (m.file.clone(), m.animation.clone());
        if !cache.iter().any(|c| (c.0.clone(), c.1.clone()) == key) {
            let loaded = (|| {
                let wearer = load::load_character(&m.wearer)?;
                let motion = if m.wearer == m.file {
                    None
                } else {
                    Some(load::load_motion(&m.file, m.animation.as_deref())?)
                };
                Ok((wearer, motion))
            })();
            cache.push((key.0, key.1, loaded));
        }
        let (_, _, loaded) = cache
            .iter()
            .find(|c| c.0 == m.file && c.1 == m.animation)
            .expect("cached above");
        for (body, asset) in bodies.iter().zip(&body_assets) {
            let spec = SceneSpec {
                source: m.wearer.clone(),
                motion: (m.wearer != m.file).then(|| m.file.clone()),
                animation: m.animation.clone(),
                target: body.clone(),
                ..SceneSpec::default()
            };
            let scene = match (loaded, asset) {
                (Err(e), _) | (_, Err(e)) => Err(SceneError::File(e.clone())),
                (Ok((wearer, motion)), Ok(target)) => Scene::from_loaded(
                    &spec,
                    &MapOverrides::default(),
                    wearer,
                    motion.as_ref(),
                    &target.character,
                ),
            };
            each(CorpusCase {
                motion: m.clone(),
                body: body.clone(),
                scene,
            });
        }
    }
    Ok(())
}
