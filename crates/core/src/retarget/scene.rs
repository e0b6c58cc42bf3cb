//! A retargeting scene: source body wearing a motion, target body, and the skeletal copy.
//! The CLI, the tests and the editor build it the same way.

use super::copy::{copy_with_references, CopyError, CopySide};
use super::sole::{floors, lift_soles, Soles};
use crate::io::gltf_import::GltfAsset;
use crate::io::load::{self, Motion};
use crate::io::{FileError, ImportError};
use crate::limits;
use crate::perception::measures::Performance;
use crate::rig::body_frame::{describe_direction, BodyFrame};
use crate::rig::bone_map::{BoneMapError, BoneMapFile, Finding};
use crate::rig::reference::ReferenceError;
use crate::rig::{fk, BoneMap, Character, Clip, Reference, RestChoice};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What to load.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneSpec {
    /// The skinned body whose motion is retargeted.
    pub source: PathBuf,
    /// A motion the source first wears (BVH or glTF); without it the source's own animation.
    pub motion: Option<PathBuf>,
    /// Which glTF animation to use (default: the first).
    pub animation: Option<String>,
    /// The body that receives the motion.
    pub target: PathBuf,
    /// Bone map files (RON or JSON) that replace automatic detection.
    pub source_map: Option<PathBuf>,
    pub motion_map: Option<PathBuf>,
    pub target_map: Option<PathBuf>,
    /// The reference pose of the motion's skeleton (`--rest-frame N` names a frame).
    pub rest: RestChoice,
    /// The motion file's length unit where the one decided from its skeleton is wrong (a BVH
    /// only; `None`: decided, as `tangent inspect` shows).
    pub motion_units: Option<crate::io::conventions::Units>,
}

/// Bone maps edited in memory (the editor's bone map panel); each replaces the file or the
/// detection of its character when given.
#[derive(Clone, Debug, Default)]
pub struct MapOverrides {
    pub source: Option<MapOverride>,
    pub motion: Option<MapOverride>,
    pub target: Option<MapOverride>,
}

/// One character's map, as the editor holds it.
#[derive(Clone, Debug, PartialEq)]
pub enum MapOverride {
    /// Joint indices into that character's skeleton (boxed: a map is large beside a file's
    /// few names).
    Map(Box<BoneMap>),
    /// Joint names (a saved session), resolved against the skeleton once it is loaded.
    ByName(BoneMapFile),
}

impl SceneSpec {
    /// The scene's files (bodies, motion, bone maps, with the files a `.gltf` names) as the
    /// inputs of an [`Outputs`] check: whatever a command or the editor writes must be none of
    /// them.
    pub fn files(&self) -> crate::io::Outputs {
        let mut o = crate::io::Outputs::new();
        o.input(&self.source).input(&self.target);
        for p in [
            &self.motion,
            &self.source_map,
            &self.motion_map,
            &self.target_map,
        ]
        .into_iter()
        .flatten()
        {
            o.input(p);
        }
        o
    }
}

/// Where a scene's bone map came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapOrigin {
    /// Detected from the joint names or the topology.
    Detected,
    /// Read from a bone map file (`--source-map`, `--motion-map`, `--target-map`).
    File,
    /// Edited in memory (the editor's bone map panel, a session).
    Edited,
}

/// Which character of a scene a bone map is for; `flag` is its command-line option.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapRole {
    Source,
    Motion,
    Target,
}

impl MapRole {
    pub fn name(self) -> &'static str {
        match self {
            MapRole::Source => "source",
            MapRole::Motion => "motion",
            MapRole::Target => "target",
        }
    }

    pub fn flag(self) -> &'static str {
        match self {
            MapRole::Source => "--source-map",
            MapRole::Motion => "--motion-map",
            MapRole::Target => "--target-map",
        }
    }
}

/// The bone map from `over` if given, else from `file` if given, else detected; `path` is the
/// character's file, named in errors. The map is checked ([`BoneMap::check`]): its errors
/// refuse the scene, naming the map file (or the body, for a detected or edited map); its
/// warnings go into `notes`.
fn bone_map(
    skeleton: &crate::rig::Skeleton,
    file: &Option<PathBuf>,
    over: &Option<MapOverride>,
    path: &Path,
    role: MapRole,
    notes: &mut Vec<String>,
) -> Result<BoneMap, SceneError> {
    let (map, origin) = match (over, file) {
        (Some(MapOverride::Map(m)), _) => match m.fits(skeleton) {
            Ok(()) => ((**m).clone(), MapOrigin::Edited),
            Err(error) => {
                return Err(SceneError::EditedMap {
                    path: path.to_path_buf(),
                    error,
                })
            }
        },
        (Some(MapOverride::ByName(f)), _) => (
            BoneMap::from_file(skeleton, f).map_err(|error| SceneError::EditedMap {
                path: path.to_path_buf(),
                error,
            })?,
            MapOrigin::Edited,
        ),
        (None, Some(f)) => (
            crate::io::bone_map_file::load_bone_map(skeleton, f)?,
            MapOrigin::File,
        ),
        (None, None) => (BoneMap::detect(skeleton), MapOrigin::Detected),
    };
    let at_fault = match (origin, file) {
        (MapOrigin::File, Some(f)) => f.clone(),
        _ => path.to_path_buf(),
    };
    for n in &map.notes {
        notes.push(format!("{}: detected bone map: {n}", file_name(path)));
    }
    let (errors, warnings): (Vec<Finding>, Vec<Finding>) =
        map.check(skeleton).into_iter().partition(Finding::is_error);
    if !errors.is_empty() {
        return Err(SceneError::Map {
            path: at_fault,
            body: path.to_path_buf(),
            origin,
            role,
            findings: errors,
        });
    }
    if !warnings.is_empty() {
        let what = match origin {
            MapOrigin::Detected => "detected bone map",
            MapOrigin::File => "bone map",
            MapOrigin::Edited => "edited bone map",
        };
        let list: Vec<&str> = warnings.iter().map(|w| w.message.as_str()).collect();
        notes.push(format!(
            "{}: {what}: {}",
            file_name(&at_fault),
            list.join("; ")
        ));
    }
    Ok(map)
}

/// A path's file name, for notes.
fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The message of [`SceneError::Map`].
fn map_message(
    path: &Path,
    body: &Path,
    origin: MapOrigin,
    role: MapRole,
    findings: &[Finding],
) -> String {
    const SHOWN: usize = 3;
    let list: Vec<&str> = findings
        .iter()
        .take(SHOWN)
        .map(|f| f.message.as_str())
        .collect();
    let list = list.join("; ");
    let more = findings.len().saturating_sub(SHOWN);
    let more = if more > 0 {
        format!(" (and {more} more)")
    } else {
        String::new()
    };
    match origin {
        MapOrigin::File => format!(
            "{}: bone map for the {} {}: {list}{more}; fix the map",
            path.display(),
            role.name(),
            body.display()
        ),
        MapOrigin::Detected => format!(
            "{}: detected bone map of the {}: {list}{more}; give a bone map ({}; `tangent inspect FILE --write-map MAP.ron` writes the detected one to edit)",
            path.display(),
            role.name(),
            role.flag()
        ),
        MapOrigin::Edited => format!(
            "{}: edited bone map of the {}: {list}{more}",
            path.display(),
            role.name()
        ),
    }
}

/// One side of a copy as the scene knows it: its file, its bone map file if given, its map.
struct CopyFiles<'a> {
    body: &'a Path,
    map_file: Option<&'a Path>,
    map: &'a BoneMap,
}

impl CopyFiles<'_> {
    /// The file at fault when this side's map is: the map file if one was given.
    fn map_at_fault(&self) -> PathBuf {
        self.map_file.unwrap_or(self.body).to_path_buf()
    }
}

/// A copy error naming the file of the side it is about: `from` is the side the clip is on,
/// `to` the side it is copied onto (`CopyError`'s "source" and "target").
fn copy_error(
    error: CopyError,
    from: CopyFiles,
    to: CopyFiles,
    context: &'static str,
) -> SceneError {
    let side = |which: &str| if which == "source" { &from } else { &to };
    let path = match &error {
        CopyError::NoHips { which } => side(which).map_at_fault(),
        CopyError::Reference { which, .. } => side(which).body.to_path_buf(),
        CopyError::ClipMismatch { .. } => from.body.to_path_buf(),
        CopyError::TooFewShared(_) => {
            if from.map.mapped_count() < to.map.mapped_count() {
                from.map_at_fault()
            } else {
                to.map_at_fault()
            }
        }
    };
    SceneError::Copy {
        path,
        context,
        error,
    }
}

/// The skeleton a motion was performed on, when it is not the source body itself (a BVH, or
/// another glTF's animation), with the reference its rotations are measured from.
#[derive(Clone, Debug)]
pub struct Performer {
    /// Shared with every window of the scene.
    pub character: Arc<Character>,
    pub map: BoneMap,
    pub clip: Clip,
    pub reference: Reference,
}

/// Which way each body faces, in words ("+Z"), for reports.
#[derive(Clone, Debug, Serialize)]
pub struct Facing {
    /// The performer at the first frame (the copy keeps this heading).
    pub performer: String,
    /// The source and target bodies in their rest poses.
    pub source: String,
    pub target: String,
    /// The copy on the target at the first frame.
    pub copy: String,
}

/// How far each skeleton's body axis is from the world's up (degrees, `rig::upright`): the
/// performer in its most upright frames, the bodies at rest. `None` without a torso.
#[derive(Clone, Debug, Serialize)]
pub struct Ups {
    pub performer: Option<f32>,
    pub source: Option<f32>,
    pub target: Option<f32>,
}

/// What reference pose each skeleton's rotations are measured from, in words.
#[derive(Clone, Debug, Serialize)]
pub struct References {
    pub performer: String,
    pub source: String,
    pub target: String,
}

/// A loaded scene with the source's motion and the copy onto the target.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Shared: a window of the scene ([`Scene::window`]) holds the same bodies.
    pub source: Arc<Character>,
    pub source_map: BoneMap,
    /// The source body's motion (after wearing the BVH, if one was given).
    pub source_clip: Clip,
    pub target: Arc<Character>,
    pub target_map: BoneMap,
    /// The skeletal copy of `source_clip` onto the target.
    pub copy: Clip,
    /// The motion's own skeleton, when the source wears a motion from another file.
    pub performer: Option<Performer>,
    pub source_reference: Reference,
    pub target_reference: Reference,
    /// Things a user should know about this scene (odd skeletons, references, facing).
    pub notes: Vec<String>,
}

/// Why a scene could not be put together. Every case names the file at fault.
#[derive(Clone, Debug, thiserror::Error)]
pub enum SceneError {
    /// A body, a motion or a bone map file could not be read.
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{}: edited bone map: {error}", path.display())]
    EditedMap { path: PathBuf, error: BoneMapError },
    /// A bone map a copy through which would be wrong ([`BoneMap::check`]'s errors); `path` is
    /// the map file, or the body for a detected or edited map.
    #[error("{}", map_message(path, body, *origin, *role, findings))]
    Map {
        path: PathBuf,
        body: PathBuf,
        origin: MapOrigin,
        role: MapRole,
        findings: Vec<Finding>,
    },
    #[error("{}: cannot find the standing reference pose: {error}; {advice}", path.display())]
    Reference {
        path: PathBuf,
        error: ReferenceError,
        advice: &'static str,
    },
    /// `context` says which copy failed ("cannot put this motion on the source: ").
    #[error("{}: {context}{error}", path.display())]
    Copy {
        path: PathBuf,
        context: &'static str,
        error: CopyError,
    },
}

impl SceneError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            SceneError::File(e) => &e.path,
            SceneError::EditedMap { path, .. }
            | SceneError::Map { path, .. }
            | SceneError::Reference { path, .. }
            | SceneError::Copy { path, .. } => path,
        }
    }
}

/// The reference of one skeleton, or an error naming its file.
fn reference(
    character: &Character,
    map: &BoneMap,
    clip: Option<&Clip>,
    choice: RestChoice,
    path: &Path,
) -> Result<Reference, SceneError> {
    Reference::build(&character.skeleton, map, clip, choice).map_err(|e| {
        let advice = match e {
            ReferenceError::Frame(_) => {
                "expected a humanoid skeleton: hips, a spine up to the neck, and left and right legs or arms; if it is one, give a bone map (--source-map, --motion-map or --target-map; `tangent inspect FILE --write-map MAP.ron` writes the detected one to edit)"
            }
            _ => "name a frame the clip has",
        };
        SceneError::Reference {
            path: path.to_path_buf(),
            error: e,
            advice,
        }
    })
}

/// Notes for parts of the body the target has and the motion does not move: they keep the
/// target's rest pose.
fn coverage_notes(from: &BoneMap, to: &BoneMap, what: &str) -> Vec<String> {
    use crate::rig::ProfileBone::*;
    let groups: [(&str, &[crate::rig::ProfileBone]); 4] = [
        ("legs", &[LeftThigh, LeftShin, RightThigh, RightShin]),
        (
            "arms",
            &[LeftUpperArm, LeftForearm, RightUpperArm, RightForearm],
        ),
        ("feet", &[LeftFoot, RightFoot]),
        ("head", &[Head]),
    ];
    groups
        .iter()
        .filter(|(_, bones)| {
            bones
                .iter()
                .any(|b| to.get(*b).is_some() && from.get(*b).is_none())
        })
        .map(|(name, _)| {
            format!("{what} has no {name} mapped: the {name} of the body it drives keep their rest pose")
        })
        .collect()
}

/// Where a pose faces, in words.
fn facing_of(global: &[glam::Affine3A], map: &BoneMap) -> String {
    match BodyFrame::of_pose(global, map)
        .ok()
        .and_then(|f| f.heading())
    {
        Some(h) => describe_direction(h),
        None => "unknown".into(),
    }
}

impl Scene {
    pub fn load(spec: &SceneSpec) -> Result<Scene, SceneError> {
        Scene::load_with(spec, &MapOverrides::default())
    }

    /// [`Scene::load`] with bone maps edited in memory.
    pub fn load_with(spec: &SceneSpec, maps: &MapOverrides) -> Result<Scene, SceneError> {
        let source = load::load_character(&spec.source)?;
        let motion = match &spec.motion {
            Some(m) => Some(load::load_motion_in(
                m,
                spec.animation.as_deref(),
                spec.motion_units,
            )?),
            None => None,
        };
        let target = load::load_character(&spec.target)?.character;
        Scene::from_loaded(spec, maps, &source, motion.as_ref(), &target)
    }

    /// A scene from files already loaded (`spec` names them in errors and gives the bone map
    /// files and the reference choice): a batch of copies loads each body and motion once.
    pub fn from_loaded(
        spec: &SceneSpec,
        maps: &MapOverrides,
        source_asset: &GltfAsset,
        motion: Option<&Motion>,
        target: &Character,
    ) -> Result<Scene, SceneError> {
        let source = source_asset.character.clone();
        let mut notes = Vec::new();
        let source_map = bone_map(
            &source.skeleton,
            &spec.source_map,
            &maps.source,
            &spec.source,
            MapRole::Source,
            &mut notes,
        )?;
        // A retarget holds every frame of the clip several times over (the copy, the problem,
        // the posed sensors, the measures): bounded before any of it is built.
        let too_long = |frames: usize, joints: usize, path: &Path| -> Result<(), SceneError> {
            let joints = joints.max(source.skeleton.len()).max(target.skeleton.len());
            if frames > limits::SCENE_FRAMES || frames.saturating_mul(joints) > limits::JOINT_FRAMES
            {
                return Err(SceneError::File(FileError::new(
                    path,
                    ImportError::over_limit(
                        "frames to retarget",
                        frames,
                        limits::SCENE_FRAMES.min(limits::JOINT_FRAMES / joints.max(1)),
                    ),
                )));
            }
            Ok(())
        };
        if let (Some(m), Some(mpath)) = (motion, &spec.motion) {
            too_long(m.clip.frame_count(), m.performer.skeleton.len(), mpath)?;
        }
        let (performer, source_clip, mut source_reference) = match (motion, &spec.motion) {
            (
                Some(Motion {
                    performer,
                    clip,
                    notes: motion_notes,
                }),
                Some(mpath),
            ) => {
                for n in motion_notes {
                    notes.push(format!("{}: {n}", file_name(mpath)));
                }
                let performer_map = bone_map(
                    &performer.skeleton,
                    &spec.motion_map,
                    &maps.motion,
                    mpath,
                    MapRole::Motion,
                    &mut notes,
                )?;
                let performer_ref =
                    reference(performer, &performer_map, Some(clip), spec.rest, mpath)?;
                let source_ref =
                    reference(&source, &source_map, None, RestChoice::Auto, &spec.source)?;
                // The source body wears the motion: a skeletal copy from the motion's skeleton.
                let worn = copy_with_references(
                    CopySide {
                        skeleton: &performer.skeleton,
                        map: &performer_map,
                        reference: &performer_ref,
                    },
                    clip,
                    CopySide {
                        skeleton: &source.skeleton,
                        map: &source_map,
                        reference: &source_ref,
                    },
                )
                .map_err(|error| {
                    copy_error(
                        error,
                        CopyFiles {
                            body: mpath,
                            map_file: spec.motion_map.as_deref(),
                            map: &performer_map,
                        },
                        CopyFiles {
                            body: &spec.source,
                            map_file: spec.source_map.as_deref(),
                            map: &source_map,
                        },
                        "cannot put this motion on the source: ",
                    )
                })?;
                let performer = Performer {
                    character: Arc::new(performer.clone()),
                    map: performer_map,
                    clip: clip.clone(),
                    reference: performer_ref,
                };
                (Some(performer), worn, source_ref)
            }
            _ => {
                let clip = load::pick_animation(source_asset, spec.animation.as_deref())
                    .map_err(|e| FileError::new(&spec.source, ImportError::Animation(e)))?;
                too_long(clip.frame_count(), 0, &spec.source)?;
                let r = reference(&source, &source_map, Some(&clip), spec.rest, &spec.source)?;
                (None, clip, r)
            }
        };
        let target = target.clone();
        let target_map = bone_map(
            &target.skeleton,
            &spec.target_map,
            &maps.target,
            &spec.target,
            MapRole::Target,
            &mut notes,
        )?;
        let mut target_reference =
            reference(&target, &target_map, None, RestChoice::Auto, &spec.target)?;
        let target_soles = Soles::of(&target, &target_map);
        if let Some(soles) = &target_soles {
            target_reference.balls = soles.toeless_balls();
        }
        let mut copy = copy_with_references(
            CopySide {
                skeleton: &source.skeleton,
                map: &source_map,
                reference: &source_reference,
            },
            &source_clip,
            CopySide {
                skeleton: &target.skeleton,
                map: &target_map,
                reference: &target_reference,
            },
        )
        .map_err(|error| {
            // An error about the source names the source (or its map), not the target.
            copy_error(
                error,
                CopyFiles {
                    body: &spec.source,
                    map_file: spec.source_map.as_deref(),
                    map: &source_map,
                },
                CopyFiles {
                    body: &spec.target,
                    map_file: spec.target_map.as_deref(),
                    map: &target_map,
                },
                "",
            )
        })?;
        // Skin that the joints' ground fit left under the floor (long toes at push-off), on
        // the target and on a source that wears a motion: lifted after the copy, which follows
        // the source's joints as they were copied from the performer.
        let source_side = CopySide {
            skeleton: &source.skeleton,
            map: &source_map,
            reference: &source_reference,
        };
        if let Some(soles) = &target_soles {
            let floors = floors(source_side, &source_clip, &target_reference, soles);
            lift_soles(&target.skeleton, soles, &floors, &mut copy);
        }
        let mut source_clip = source_clip;
        let source_soles = Soles::of(&source, &source_map);
        if let (Some(p), Some(soles)) = (&performer, &source_soles) {
            let performer_side = CopySide {
                skeleton: &p.character.skeleton,
                map: &p.map,
                reference: &p.reference,
            };
            let floors = floors(performer_side, &p.clip, &source_reference, soles);
            lift_soles(&source.skeleton, soles, &floors, &mut source_clip);
        }
        if let Some(soles) = &source_soles {
            source_reference.balls = soles.toeless_balls();
        }
        let motion_name = |p: &Path| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let labelled = [
            (
                performer.as_ref().map(|p| &p.reference),
                spec.motion.as_deref(),
            ),
            (Some(&source_reference), Some(spec.source.as_path())),
            (Some(&target_reference), Some(spec.target.as_path())),
        ];
        for (r, path) in labelled {
            if let (Some(r), Some(path)) = (r, path) {
                for n in &r.notes {
                    notes.push(format!("{}: {n}", motion_name(path)));
                }
            }
        }
        if let (Some(p), Some(m)) = (&performer, &spec.motion) {
            notes.extend(coverage_notes(
                &p.map,
                &source_map,
                &format!("the motion {}", motion_name(m)),
            ));
        }
        notes.extend(coverage_notes(
            &source_map,
            &target_map,
            &format!("the source {}", motion_name(&spec.source)),
        ));
        Ok(Scene {
            source: Arc::new(source),
            source_map,
            source_clip,
            target: Arc::new(target),
            target_map,
            copy,
            performer,
            source_reference,
            target_reference,
            notes,
        })
    }

    /// Frames `range` of this scene: the same bodies, maps and references (shared, not
    /// copied), the clips cut to the range. Long takes are solved and checked window by window
    /// this way ([`super::windows`]).
    pub fn window(&self, range: std::ops::Range<usize>) -> Scene {
        Scene {
            source: self.source.clone(),
            source_map: self.source_map.clone(),
            source_clip: self.source_clip.window(range.clone()),
            target: self.target.clone(),
            target_map: self.target_map.clone(),
            copy: self.copy.window(range.clone()),
            performer: self.performer.as_ref().map(|p| Performer {
                character: p.character.clone(),
                map: p.map.clone(),
                clip: p.clip.window(range.clone()),
                reference: p.reference.clone(),
            }),
            source_reference: self.source_reference.clone(),
            target_reference: self.target_reference.clone(),
            notes: Vec::new(),
        }
    }

    /// The motion as performed: the performer's skeleton and clip, or the source's own
    /// animation when the source wears no motion from another file.
    pub fn performance(&self) -> Performance<'_> {
        match &self.performer {
            Some(p) => Performance {
                skeleton: &p.character.skeleton,
                map: &p.map,
                clip: &p.clip,
                reference: &p.reference,
            },
            None => Performance {
                skeleton: &self.source.skeleton,
                map: &self.source_map,
                clip: &self.source_clip,
                reference: &self.source_reference,
            },
        }
    }

    /// The source body wearing the motion, as a performance.
    pub fn source_performance(&self) -> Performance<'_> {
        Performance {
            skeleton: &self.source.skeleton,
            map: &self.source_map,
            clip: &self.source_clip,
            reference: &self.source_reference,
        }
    }

    /// A target clip (the copy or a solution), as a performance.
    pub fn target_performance<'a>(&'a self, clip: &'a Clip) -> Performance<'a> {
        Performance {
            skeleton: &self.target.skeleton,
            map: &self.target_map,
            clip,
            reference: &self.target_reference,
        }
    }

    /// How much further a target clip's (the copy's or a solution's) skinned feet go under the
    /// floor than the source body's wearing the motion (`placement::sole`), over the frames
    /// where the performer stands on its floor; `fidelity` is the clip's against the performer.
    /// `None` without skinned feet on either body or without such a frame.
    pub fn sole(
        &self,
        clip: &Clip,
        fidelity: &crate::perception::measures::Fidelity,
    ) -> Option<crate::perception::measures::placement::Share> {
        use crate::perception::measures::placement::{sole, Skinned};
        sole(
            Skinned {
                character: &self.source,
                map: &self.source_map,
                clip: &self.source_clip,
                leg: self.source_reference.leg_length,
            },
            Skinned {
                character: &self.target,
                map: &self.target_map,
                clip,
                leg: self.target_reference.leg_length,
            },
            &fidelity.performer_feet_above,
        )
    }

    /// Which way the performer, the bodies and the copy face.
    pub fn facing(&self) -> Facing {
        let p = self.performance();
        let first = |s: &crate::rig::Skeleton, c: &Clip| {
            if c.frame_count() == 0 {
                s.global_rest.clone()
            } else {
                fk::global_pose(s, c, 0)
            }
        };
        let rest = |r: &Reference| match r.rest_facing {
            Some(h) => describe_direction(h),
            None => "unknown (the rest pose is not a standing body)".into(),
        };
        Facing {
            performer: facing_of(&first(p.skeleton, p.clip), p.map),
            source: rest(&self.source_reference),
            target: rest(&self.target_reference),
            copy: facing_of(&first(&self.target.skeleton, &self.copy), &self.target_map),
        }
    }

    /// How far the performer and the bodies stand from the world's up.
    pub fn ups(&self) -> Ups {
        use crate::rig::upright::{clip_up, rest_up};
        let p = self.performance();
        Ups {
            performer: clip_up(p.skeleton, p.map, p.clip).map(|u| u.deg),
            source: rest_up(&self.source.skeleton, &self.source_map).map(|u| u.deg),
            target: rest_up(&self.target.skeleton, &self.target_map).map(|u| u.deg),
        }
    }

    /// What each reference is, in words.
    pub fn references(&self) -> References {
        References {
            performer: self.performance().reference.describe(),
            source: self.source_reference.describe(),
            target: self.target_reference.describe(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::ProfileBone;

    /// A bone map file for `body` with only `bones` of its detected map, written to `dir`.
    fn partial_map(dir: &Path, body: &str, bones: &[ProfileBone]) -> PathBuf {
        let skeleton = load::load_character(Path::new(body))
            .unwrap()
            .character
            .skeleton;
        let mut map = BoneMap::detect(&skeleton);
        for b in ProfileBone::ALL {
            if !bones.contains(&b) {
                map.set(b, None);
            }
        }
        let path = dir.join("partial.ron");
        crate::io::bone_map_file::save_bone_map(&map, &skeleton, &path).unwrap();
        path
    }

    /// The "an error about the source names the target": a source map too thin to
    /// copy from is the source map's fault, not the target's.
    #[test]
    fn a_copy_error_about_the_source_names_the_source_map() {
        use ProfileBone::*;
        let dir = tempfile::tempdir().unwrap();
        let map = partial_map(
            dir.path(),
            "builtin:clap",
            &[Hips, Neck, LeftThigh, RightThigh],
        );
        let spec = SceneSpec {
            source: "builtin:clap".into(),
            target: "builtin:heavy".into(),
            source_map: Some(map.clone()),
            ..Default::default()
        };
        let e = Scene::load(&spec).unwrap_err();
        assert!(
            matches!(
                &e,
                SceneError::Copy {
                    error: CopyError::TooFewShared(4),
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(e.path(), map.as_path());
        let text = e.to_string();
        assert!(text.starts_with(&map.display().to_string()), "{text}");
        assert!(!text.contains("heavy"), "{text}");

        // The same thin map on the target names the target's map.
        let map = partial_map(
            dir.path(),
            "builtin:heavy",
            &[Hips, Neck, LeftThigh, RightThigh],
        );
        let spec = SceneSpec {
            source: "builtin:clap".into(),
            target: "builtin:heavy".into(),
            target_map: Some(map.clone()),
            ..Default::default()
        };
        let e = Scene::load(&spec).unwrap_err();
        assert_eq!(e.path(), map.as_path(), "{e}");
    }

    #[test]
    fn map_errors_refuse_the_scene_and_warnings_become_notes() {
        use ProfileBone::*;
        // Detected maps of the built-in scene: no errors, and no warnings either.
        let scene = Scene::load(&SceneSpec {
            source: "builtin:slim".into(),
            motion: Some("builtin:clap".into()),
            target: "builtin:heavy".into(),
            ..Default::default()
        })
        .unwrap();
        assert!(
            !scene.notes.iter().any(|n| n.contains("bone map")),
            "{:?}",
            scene.notes
        );

        // An edited map with the hands swapped: refused, naming the body.
        let mut swapped = scene.target_map.clone();
        swapped.set(LeftHand, scene.target_map.get(RightHand));
        swapped.set(RightHand, scene.target_map.get(LeftHand));
        let spec = SceneSpec {
            source: "builtin:clap".into(),
            target: "builtin:heavy".into(),
            ..Default::default()
        };
        let maps = MapOverrides {
            target: Some(MapOverride::Map(Box::new(swapped))),
            ..Default::default()
        };
        let e = Scene::load_with(&spec, &maps).unwrap_err();
        assert!(
            matches!(&e, SceneError::Map { origin: MapOrigin::Edited, role: MapRole::Target, findings, .. }
                if findings.iter().all(|f| f.is_error())),
            "{e:?}"
        );
        assert_eq!(e.path(), Path::new("builtin:heavy"));
        let text = e.to_string();
        assert!(
            text.starts_with("builtin:heavy: edited bone map of the target: "),
            "{text}"
        );
        assert!(text.contains("left and right are swapped"), "{text}");

        // An edited map without the left foot: loads, with a note.
        let mut footless = scene.target_map.clone();
        footless.set(LeftFoot, None);
        footless.set(LeftToe, None);
        let maps = MapOverrides {
            target: Some(MapOverride::Map(Box::new(footless))),
            ..Default::default()
        };
        let scene = Scene::load_with(&spec, &maps).unwrap();
        assert!(
            scene
                .notes
                .iter()
                .any(|n| n == "builtin:heavy: edited bone map: left_foot is unmapped"),
            "{:?}",
            scene.notes
        );
    }
}
