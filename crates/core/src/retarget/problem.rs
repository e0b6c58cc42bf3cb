//! Building the optimisation [`Problem`] from a scene: sensors on both bodies, pairs measured
//! on the source motion, the source's DMI field, contacts, end effectors and planted feet.

use super::do_no_harm::DoNoHarm;
use super::kinematics::{forward, Rig};
use super::objective::{pair_flags, PairIndex, Problem, SolverSensor, SourcePair, Weights};
use super::reach::{give_up_unreachable, GivenUp};
use super::report::POSE_CHUNK_FRAMES;
use super::scene::Scene;
use super::settings_check::SettingsError;
use super::solver::SolveSettings;
use super::windows::WindowSettings;
use crate::io::{FileError, FileErrorKind};
use crate::perception::measures::contact::arm_radius;
use crate::perception::pairs::{pair_count, select_pairs, BodyPart, PairSet, PairStats};
use crate::perception::sensors::{PosedSensors, SensorSet};
use crate::perception::settings::PerceptionSettings;
use crate::rig::{BoneMap, Character, Clip, ProfileBone, Skeleton};
use glam::{DAffine3, DMat3, DQuat, DVec3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Every knob of a retarget: perception, loss weights, solver. Saved and loaded as a preset.
/// A field left out takes its default; an unknown field is refused (a misspelt one, or a
/// session given as a preset), and [`RetargetSettings::validate`] gives every number a range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RetargetSettings {
    pub perception: PerceptionSettings,
    pub weights: Weights,
    pub solve: SolveSettings,
    /// Penetration applies to target pairs closer than this many arm radii.
    pub penetration_near_arm_radii: f64,
    /// A source foot is planted below this speed (m/s, on the source)…
    pub foot_plant_speed: f64,
    /// … and within this height (m) of its lowest point in the clip.
    pub foot_plant_height: f64,
    /// The trust region (the trust term): a joint's rotation change (degrees) and the root's
    /// shift (share of body height) beyond which the solve pays extra.
    pub trust_deg: f64,
    pub trust_root_share: f64,
    /// The check after the solve: never worse than the copy beyond these tolerances.
    pub do_no_harm: DoNoHarm,
    /// Long takes are solved in overlapping windows of frames ([`super::windows`]).
    pub windows: WindowSettings,
}

impl Default for RetargetSettings {
    fn default() -> Self {
        RetargetSettings {
            perception: PerceptionSettings::default(),
            weights: Weights::default(),
            solve: SolveSettings::default(),
            penetration_near_arm_radii: 4.0,
            foot_plant_speed: 0.25,
            foot_plant_height: 0.05,
            trust_deg: 20.0,
            trust_root_share: 0.05,
            do_no_harm: DoNoHarm::default(),
            windows: WindowSettings::default(),
        }
    }
}

impl RetargetSettings {
    /// Read a preset (RON, or JSON by extension) and check it ([`RetargetSettings::validate`]);
    /// errors name the file, and the field at fault.
    pub fn load(path: &std::path::Path) -> Result<Self, FileError> {
        let text = crate::io::read::read_text_bounded(path, crate::limits::TEXT_FILE_BYTES)?;
        let json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let parsed: Result<RetargetSettings, String> = if json {
            serde_json::from_str(&text).map_err(|e| e.to_string())
        } else {
            ron::from_str(&text).map_err(|e| e.to_string())
        };
        let settings = parsed.map_err(|e| {
            // A session holds a `scene` (and settings inside it): say so.
            let hint = if e.contains("`scene`") {
                " (this looks like a session: open it in the editor, `tangent FILE`)"
            } else {
                ""
            };
            let e = super::settings_check::with_suggestion(e);
            FileError::syntax(path, "bad settings", format!("{e}{hint}"))
        })?;
        settings.validate().map_err(|error| {
            FileError::new(
                path,
                FileErrorKind::Invalid {
                    what: "bad settings",
                    error,
                },
            )
        })?;
        Ok(settings)
    }

    /// Write a preset (RON, or JSON by extension), atomically.
    pub fn save(&self, path: &std::path::Path) -> Result<(), FileError> {
        let json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let text = if json {
            serde_json::to_string_pretty(self).map_err(|e| FileError::encode(path, "JSON", e))?
        } else {
            ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
                .map_err(|e| FileError::encode(path, "RON", e))?
        };
        crate::io::write_atomic(path, text.as_bytes())
    }
}

/// A problem with the perception it was built from. The problem is shared: a run takes an
/// `Arc` of it and its own weights, never a copy.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub problem: Arc<Problem>,
    pub source_sensors: SensorSet,
    /// The source sensors posed through the source clip (pair selection and measures use them).
    pub source_posed: PosedSensors,
    pub target_sensors: SensorSet,
    pub pairs: PairSet,
    /// The source contacts given up before the solve as out of the target's reach.
    pub given_up: GivenUp,
}

/// Why a scene gives no problem to solve.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ProblemError {
    #[error("the {which} has no hips in its bone map: the solver moves the body from its hips")]
    NoHips { which: &'static str },
    #[error("the source clip has {source_frames} frames and the copy {copy_frames}")]
    Lengths {
        source_frames: usize,
        copy_frames: usize,
    },
    /// Settings out of range (those given without a file: built in code or by the editor).
    #[error("bad settings: {0}")]
    Settings(SettingsError),
    /// Asked to stop while choosing a long take's pairs.
    #[error("cancelled")]
    Cancelled,
    /// More pair-frames than [`crate::limits::PAIR_FRAMES`].
    #[error("{pairs} pairs × {frames} frames = {pair_frames} pair-frames: allowed at most {max} (fewer targets per part, fewer sensors or a shorter clip; `tangent retarget` solves a take longer than `windows.whole_up_to` frames in windows; {how})", pair_frames = pairs.saturating_mul(*frames), max = crate::limits::PAIR_FRAMES, how = crate::limits::HOW_TO_RAISE)]
    TooManyPairFrames { pairs: usize, frames: usize },
}

/// The solver's rig of a skeleton: every mapped joint carries a rotation variable; the hips
/// carry the translation. `which` names the body in the error ("source", "target").
pub fn solver_rig(
    skeleton: &Skeleton,
    map: &BoneMap,
    which: &'static str,
) -> Result<Rig, ProblemError> {
    let root = map
        .get(ProfileBone::Hips)
        .ok_or(ProblemError::NoHips { which })?;
    let mut var_joints: Vec<usize> = ProfileBone::ALL
        .iter()
        .filter_map(|b| map.get(*b))
        .collect();
    var_joints.sort_unstable();
    var_joints.dedup();
    Ok(Rig::new(
        skeleton.parents.clone(),
        skeleton
            .rest_local
            .iter()
            .map(|t| t.scale.as_dvec3())
            .collect(),
        skeleton.inverse_bind.iter().map(affine64).collect(),
        var_joints,
        root,
    ))
}

fn affine64(m: &glam::Affine3A) -> DAffine3 {
    DAffine3::from_mat4(glam::Mat4::from(*m).as_dmat4())
}

/// A perception sensor as the solver carries it: the hit triangle's corners with their
/// influences, and the dominant joint that turns its frame.
pub fn solver_sensors(character: &Character, sensors: &SensorSet) -> Vec<SolverSensor> {
    sensors
        .sensors
        .iter()
        .map(|s| {
            let mesh = &character.meshes[s.mesh as usize];
            let tri = mesh.triangles[s.triangle as usize];
            let b = [
                s.barycentric.x as f64,
                s.barycentric.y as f64,
                s.barycentric.z as f64,
            ];
            let mut corners = [DVec3::ZERO; 3];
            let mut joints = [[0u16; 8]; 3];
            let mut weights = [[0.0; 8]; 3];
            let mut total: Vec<(u16, f64)> = Vec::new();
            for c in 0..3 {
                let v = tri[c] as usize;
                corners[c] = mesh.positions[v].as_dvec3();
                joints[c] = mesh.joints[v];
                for k in 0..8 {
                    weights[c][k] = mesh.weights[v][k] as f64;
                    if weights[c][k] > 0.0 {
                        match total.iter_mut().find(|e| e.0 == joints[c][k]) {
                            Some(e) => e.1 += b[c] * weights[c][k],
                            None => total.push((joints[c][k], b[c] * weights[c][k])),
                        }
                    }
                }
            }
            let dominant = total
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                .map(|e| e.0 as usize)
                .unwrap_or(0);
            let f = s.rest_frame;
            SolverSensor {
                corners,
                joints,
                weights,
                barycentric: b,
                rest_frame: DMat3::from_cols(
                    f.x_axis.as_dvec3(),
                    f.y_axis.as_dvec3(),
                    f.z_axis.as_dvec3(),
                ),
                dominant,
            }
        })
        .collect()
}

/// Hand probes per hand.
const PROBES_PER_HAND: usize = 24;

/// Up to `count` vertices spread over the skin of `bone` (fingers included), by farthest-point
/// sampling at rest from the vertex farthest from the bone's joint; as solver points.
pub fn hand_probes(
    character: &Character,
    map: &BoneMap,
    bone: ProfileBone,
    count: usize,
) -> Vec<SolverSensor> {
    let per_joint = map.bone_per_joint(&character.skeleton);
    let mut verts: Vec<(usize, usize)> = Vec::new();
    for (m, mesh) in character.meshes.iter().enumerate() {
        for v in 0..mesh.positions.len() {
            if per_joint.get(mesh.dominant_joint(v)).copied().flatten() == Some(bone) {
                verts.push((m, v));
            }
        }
    }
    if verts.is_empty() {
        return Vec::new();
    }
    let pos = |&(m, v): &(usize, usize)| character.meshes[m].positions[v];
    let joint = map
        .get(bone)
        .map(|j| character.skeleton.rest_position(j))
        .unwrap_or(Vec3::ZERO);
    let mut chosen = vec![verts
        .iter()
        .enumerate()
        .max_by(|a, b| {
            pos(a.1)
                .distance(joint)
                .total_cmp(&pos(b.1).distance(joint))
                .then(b.0.cmp(&a.0))
        })
        .map(|(k, _)| k)
        .unwrap_or(0)];
    let mut dist: Vec<f32> = verts
        .iter()
        .map(|v| pos(v).distance(pos(&verts[chosen[0]])))
        .collect();
    while chosen.len() < count.min(verts.len()) {
        let (k, _) = dist
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .unwrap_or((0, &0.0));
        chosen.push(k);
        let p = pos(&verts[k]);
        for (d, v) in dist.iter_mut().zip(&verts) {
            *d = d.min(pos(v).distance(p));
        }
    }
    chosen
        .iter()
        .map(|&k| {
            let (m, v) = verts[k];
            let mesh = &character.meshes[m];
            let c = mesh.positions[v].as_dvec3();
            let w = mesh.weights[v].map(|x| x as f64);
            SolverSensor {
                corners: [c; 3],
                joints: [mesh.joints[v]; 3],
                weights: [w; 3],
                barycentric: [1.0, 0.0, 0.0],
                rest_frame: DMat3::IDENTITY,
                dominant: mesh.joints[v][0] as usize,
            }
        })
        .collect()
}

/// Local rotations and translations of a clip in f64.
fn clip64(clip: &Clip) -> (Vec<DQuat>, Vec<DVec3>) {
    (
        clip.rotations.iter().map(|q| q.as_dquat()).collect(),
        clip.translations.iter().map(|t| t.as_dvec3()).collect(),
    )
}

/// Sensor positions and frames (the solver's definition) of every frame: `frame * S + s`.
pub fn pose_sensors_clip(
    rig: &Rig,
    clip: &Clip,
    sensors: &[SolverSensor],
) -> (Vec<DVec3>, Vec<DMat3>) {
    let n = rig.joint_count();
    let (rot, trans) = clip64(clip);
    let frames = clip.frame_count();
    let s = sensors.len();
    let mut pos = vec![DVec3::ZERO; frames * s];
    let mut fr = vec![DMat3::IDENTITY; frames * s];
    let zero = vec![0.0; rig.vars_per_frame()];
    pos.par_chunks_mut(s.max(1))
        .zip(fr.par_chunks_mut(s.max(1)))
        .enumerate()
        .for_each(|(f, (p, t))| {
            let mut g = vec![DAffine3::IDENTITY; n];
            forward(
                rig,
                &rot[f * n..(f + 1) * n],
                &trans[f * n..(f + 1) * n],
                &zero,
                &mut g,
            );
            let skin: Vec<DAffine3> = (0..n).map(|k| g[k] * rig.inverse_bind[k]).collect();
            for (k, sensor) in sensors.iter().enumerate() {
                let mut q = DVec3::ZERO;
                for c in 0..3 {
                    for m in 0..8 {
                        let w = sensor.weights[c][m];
                        if w == 0.0 {
                            break;
                        }
                        q += skin[sensor.joints[c][m] as usize].transform_point3(sensor.corners[c])
                            * (sensor.barycentric[c] * w);
                    }
                }
                p[k] = q;
                t[k] = skin[sensor.dominant].matrix3 * sensor.rest_frame;
            }
        });
    (pos, fr)
}

/// Global joint transforms of every frame, f64.
/// Every frame's global joint transforms of `clip` on `rig` at the copy (`frame * joints + joint`).
pub fn globals_clip(rig: &Rig, clip: &Clip) -> Vec<DAffine3> {
    let n = rig.joint_count();
    let (rot, trans) = clip64(clip);
    let zero = vec![0.0; rig.vars_per_frame()];
    let mut out = vec![DAffine3::IDENTITY; clip.frame_count() * n];
    out.par_chunks_mut(n).enumerate().for_each(|(f, g)| {
        forward(
            rig,
            &rot[f * n..(f + 1) * n],
            &trans[f * n..(f + 1) * n],
            &zero,
            g,
        );
    });
    out
}

/// What a problem is built from that spans the whole clip: the sensors on both bodies and the
/// pairs chosen over the whole source motion. A long take's windows share one.
#[derive(Clone, Debug)]
pub struct Perceived {
    pub source_sensors: SensorSet,
    pub target_sensors: SensorSet,
    pub pairs: PairSet,
}

/// [`Perceived`] borrowed (from a [`Perceived`] or a [`Prepared`]): what the measures read.
#[derive(Clone, Copy, Debug)]
pub struct Seen<'a> {
    pub source_sensors: &'a SensorSet,
    pub target_sensors: &'a SensorSet,
    pub pairs: &'a PairSet,
}

impl Perceived {
    pub fn seen(&self) -> Seen<'_> {
        Seen {
            source_sensors: &self.source_sensors,
            target_sensors: &self.target_sensors,
            pairs: &self.pairs,
        }
    }
}

impl Prepared {
    pub fn seen(&self) -> Seen<'_> {
        Seen {
            source_sensors: &self.source_sensors,
            target_sensors: &self.target_sensors,
            pairs: &self.pairs,
        }
    }

    /// What spans this problem's clip, copied (a coarse level or a window builds from it).
    pub fn perceived(&self) -> Perceived {
        Perceived {
            source_sensors: self.source_sensors.clone(),
            target_sensors: self.target_sensors.clone(),
            pairs: self.pairs.clone(),
        }
    }
}

/// Sensors on both bodies, and the pair count refused when `problem_frames` frames of it
/// would exceed [`crate::limits::PAIR_FRAMES`] (checked before the pairs are chosen).
fn sensors_within_limit(
    scene: &Scene,
    settings: &RetargetSettings,
    problem_frames: usize,
) -> Result<(SensorSet, SensorSet), ProblemError> {
    settings.validate().map_err(ProblemError::Settings)?;
    let ps = &settings.perception;
    let source_sensors = SensorSet::build(&scene.source, &scene.source_map, &ps.sensors);
    let target_sensors = SensorSet::build(&scene.target, &scene.target_map, &ps.sensors);
    // The pair count is known before the pairs are chosen: refuse too many pair-frames before
    // the selection's time and the field's memory are spent on them.
    let target_valid = target_sensors.valid_mask();
    let pair_count = pair_count(&source_sensors, Some(&target_valid), &ps.pairs);
    if pair_count.saturating_mul(problem_frames) > crate::limits::PAIR_FRAMES {
        return Err(ProblemError::TooManyPairFrames {
            pairs: pair_count,
            frames: problem_frames,
        });
    }
    Ok((source_sensors, target_sensors))
}

/// [`Perceived`] for a long take solved `window` frames at a time: the pairs are chosen over
/// the whole source motion, posed [`POSE_CHUNK_FRAMES`] frames at a time, so no structure the
/// size of the clip times the sensors is ever held.
/// `cancel` is read between chunks.
pub fn perceive_streamed(
    scene: &Scene,
    settings: &RetargetSettings,
    window: usize,
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<Perceived, ProblemError> {
    let frames = scene.source_clip.frame_count();
    let (source_sensors, target_sensors) =
        sensors_within_limit(scene, settings, window.min(frames))?;
    let ps = &settings.perception;
    let mut stats = PairStats::for_sensors(
        &source_sensors,
        Some(&target_sensors.valid_mask()),
        &ps.pairs,
    );
    for a in (0..frames).step_by(POSE_CHUNK_FRAMES) {
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(ProblemError::Cancelled);
        }
        let chunk = scene
            .source_clip
            .window(a..(a + POSE_CHUNK_FRAMES).min(frames));
        stats.add(&source_sensors.posed_clip(&scene.source, &chunk).positions);
    }
    Ok(Perceived {
        pairs: stats.select(&ps.pairs),
        source_sensors,
        target_sensors,
    })
}

/// Where the target's feet go, per frame of the whole clip: planted source feet stay put on
/// the target (at the mean of the copy's foot positions over the plant), every other frame
/// keeps the copy's foot height. `frame * feet + foot`; metres, target space.
#[derive(Clone, Debug, Default)]
pub struct FootPlan {
    /// Per foot: the source's joint (none where the source has no such foot) and the target's.
    pub feet: Vec<(Option<usize>, usize)>,
    pub anchor: Vec<Option<DVec3>>,
    pub height: Vec<f64>,
}

/// Global positions of `joints` in every frame of `clip` on `rig` (`frame * joints.len() + k`),
/// posed a frame at a time (nothing the size of the clip times the skeleton is held).
fn joint_positions(rig: &Rig, clip: &Clip, joints: &[usize]) -> Vec<DVec3> {
    let n = rig.joint_count();
    let k = joints.len();
    let mut out = vec![DVec3::ZERO; clip.frame_count() * k];
    if k == 0 {
        return out;
    }
    let zero = vec![0.0; rig.vars_per_frame()];
    out.par_chunks_mut(k).enumerate().for_each_init(
        || {
            (
                vec![DQuat::IDENTITY; n],
                vec![DVec3::ZERO; n],
                vec![DAffine3::IDENTITY; n],
            )
        },
        |(rot, trans, g), (f, o)| {
            for j in 0..n {
                rot[j] = clip.rotations_at(f)[j].as_dquat();
                trans[j] = clip.translations_at(f)[j].as_dvec3();
            }
            forward(rig, rot, trans, &zero, g);
            for (o, &j) in o.iter_mut().zip(joints) {
                *o = g[j].translation;
            }
        },
    );
    out
}

impl FootPlan {
    /// The plan for the whole of `scene`'s clip ([`RetargetSettings::foot_plant_speed`] and
    /// [`RetargetSettings::foot_plant_height`] decide a plant).
    pub fn of(scene: &Scene, src_rig: &Rig, rig: &Rig, settings: &RetargetSettings) -> FootPlan {
        use ProfileBone::{LeftFoot, RightFoot};
        let feet: Vec<(Option<usize>, usize)> = [LeftFoot, RightFoot]
            .iter()
            .filter_map(|b| Some((scene.source_map.get(*b), scene.target_map.get(*b)?)))
            .collect();
        let frames = scene.copy.frame_count();
        let nf = feet.len();
        let copy_feet: Vec<usize> = feet.iter().map(|f| f.1).collect();
        let copy_pos = joint_positions(rig, &scene.copy, &copy_feet);
        let src_feet: Vec<usize> = feet.iter().filter_map(|f| f.0).collect();
        let src_pos = joint_positions(src_rig, &scene.source_clip, &src_feet);
        let ns = src_feet.len();
        let mut anchor = vec![None; frames * nf];
        let height: Vec<f64> = copy_pos.iter().map(|p| p.y).collect();
        let mut k = 0;
        for (e, &(sj, _)) in feet.iter().enumerate() {
            if sj.is_none() {
                continue;
            }
            let at = |f: usize| src_pos[f * ns + k];
            let floor = (0..frames).map(|f| at(f).y).fold(f64::INFINITY, f64::min);
            let planted: Vec<bool> = (0..frames)
                .map(|f| {
                    let (a, b) = (f.saturating_sub(1), (f + 1).min(frames - 1));
                    let dt = (b - a).max(1) as f64 / scene.copy.fps as f64;
                    let speed = (at(b) - at(a)).length() / dt;
                    speed < settings.foot_plant_speed
                        && at(f).y < floor + settings.foot_plant_height
                })
                .collect();
            for run in super::runs::runs(frames, |f| planted[f]) {
                let mean =
                    run.clone().map(|f| copy_pos[f * nf + e]).sum::<DVec3>() / run.len() as f64;
                for f in run {
                    anchor[f * nf + e] = Some(mean);
                }
            }
            k += 1;
        }
        FootPlan {
            feet,
            anchor,
            height,
        }
    }

    /// Frames `range` of the plan.
    pub fn window(&self, range: std::ops::Range<usize>) -> FootPlan {
        let nf = self.feet.len();
        FootPlan {
            feet: self.feet.clone(),
            anchor: self.anchor[range.start * nf..range.end * nf].to_vec(),
            height: self.height[range.start * nf..range.end * nf].to_vec(),
        }
    }
}

/// The solver's rigs of the source and the target.
pub fn solver_rigs(scene: &Scene) -> Result<(Rig, Rig), ProblemError> {
    Ok((
        solver_rig(&scene.source.skeleton, &scene.source_map, "source")?,
        solver_rig(&scene.target.skeleton, &scene.target_map, "target")?,
    ))
}

/// Build the problem for `scene` with `settings`.
pub fn build_problem(scene: &Scene, settings: &RetargetSettings) -> Result<Prepared, ProblemError> {
    let frames = scene.copy.frame_count();
    if scene.source_clip.frame_count() != frames {
        return Err(ProblemError::Lengths {
            source_frames: scene.source_clip.frame_count(),
            copy_frames: frames,
        });
    }
    let (source_sensors, target_sensors) = sensors_within_limit(scene, settings, frames)?;
    let ps = &settings.perception;
    let posed = source_sensors.posed_clip(&scene.source, &scene.source_clip);
    let pairs = select_pairs(
        &source_sensors,
        &posed,
        Some(&target_sensors.valid_mask()),
        &ps.pairs,
    );
    let (src_rig, rig) = solver_rigs(scene)?;
    let plan = FootPlan::of(scene, &src_rig, &rig, settings);
    let perceived = Perceived {
        source_sensors,
        target_sensors,
        pairs,
    };
    build_window(scene, settings, perceived, &plan, Some(posed))
}

/// Build the problem for `scene` (the whole clip, or a window of a long take) from what spans
/// the clip: `perceived` and the feet's `plan` (both for exactly `scene`'s frames), and the
/// source sensors already posed through `scene`'s clip when at hand.
pub fn build_window(
    scene: &Scene,
    settings: &RetargetSettings,
    perceived: Perceived,
    plan: &FootPlan,
    posed: Option<PosedSensors>,
) -> Result<Prepared, ProblemError> {
    let Perceived {
        source_sensors,
        target_sensors,
        pairs,
    } = perceived;
    let ps = &settings.perception;
    let frames = scene.copy.frame_count();
    if scene.source_clip.frame_count() != frames {
        return Err(ProblemError::Lengths {
            source_frames: scene.source_clip.frame_count(),
            copy_frames: frames,
        });
    }
    let posed =
        posed.unwrap_or_else(|| source_sensors.posed_clip(&scene.source, &scene.source_clip));
    let (src_rig, rig) = solver_rigs(scene)?;
    let src_sensors = solver_sensors(&scene.source, &source_sensors);
    let mut tgt_sensors = solver_sensors(&scene.target, &target_sensors);
    // Hand probes after the sensors (sensor indices stay as perception made them); observed by
    // the valid torso and head sensors.
    let probe_observers: Vec<usize> = target_sensors
        .sensors
        .iter()
        .enumerate()
        .filter(|(_, s)| {
            s.valid
                && matches!(
                    BodyPart::of(s.bone),
                    Some(BodyPart::Torso | BodyPart::Head | BodyPart::LeftLeg | BodyPart::RightLeg)
                )
        })
        .map(|(k, _)| k)
        .collect();
    let mut probes = Vec::new();
    for bone in [ProfileBone::LeftHand, ProfileBone::RightHand] {
        for probe in hand_probes(&scene.target, &scene.target_map, bone, PROBES_PER_HAND) {
            probes.push(tgt_sensors.len());
            tgt_sensors.push(probe);
        }
    }
    // The source's field with the solver's own sensor posing, so both sides agree.
    let (sp, sf) = pose_sensors_clip(&src_rig, &scene.source_clip, &src_sensors);
    let s = src_sensors.len();
    let np = pairs.len();
    let source_radius = arm_radius(&scene.source, &scene.source_map) as f64;
    let target_radius = arm_radius(&scene.target, &scene.target_map) as f64;
    let touch = ps.contact_radius_arm_diameters as f64 * 2.0 * source_radius;
    let mut source = Vec::with_capacity(frames * np);
    let mut flags = Vec::with_capacity(frames * np);
    for f in 0..frames {
        for pair in &pairs.pairs {
            let (i, j) = (pair.i as usize, pair.j as usize);
            let r = sp[f * s + j] - sp[f * s + i];
            let d = sf[f * s + i].transpose() * r;
            let e = sf[f * s + j].transpose() * (-r);
            source.push(SourcePair::new(d, source_radius));
            let mut bits = 0u8;
            if d.length() < touch {
                bits |= pair_flags::CONTACT;
            }
            if d.z < 0.0 {
                bits |= pair_flags::J_BEHIND_I;
            }
            if e.z < 0.0 {
                bits |= pair_flags::I_BEHIND_J;
            }
            flags.push(bits);
        }
    }
    drop((sp, sf));

    // End effectors keep the copy's global rotations (the copy matches the source's, after
    // rest alignment).
    let n = rig.joint_count();
    let copy_globals = globals_clip(&rig, &scene.copy);
    let pair_index: Vec<PairIndex> = pairs
        .pairs
        .iter()
        .map(|p| PairIndex { i: p.i, j: p.j })
        .collect();
    // Contacts out of reach within the trust region are given up (none without the term or
    // with a zero radius, which bounds nothing).
    let given_up = if settings.weights.trust > 0.0 && settings.trust_deg > 0.0 {
        let (copy_pos, _) = pose_sensors_clip(&rig, &scene.copy, &tgt_sensors);
        give_up_unreachable(
            &rig,
            &tgt_sensors,
            &pair_index,
            &copy_globals,
            &copy_pos,
            &source,
            &mut flags,
            target_radius,
            settings.trust_deg.to_radians(),
        )
    } else {
        GivenUp::default()
    };
    use ProfileBone::*;
    let effectors: Vec<usize> = [Head, LeftHand, RightHand, LeftFoot, RightFoot]
        .iter()
        .filter_map(|b| scene.target_map.get(*b))
        .collect();
    let ne = effectors.len();
    let mut effector_rot = Vec::with_capacity(frames * ne);
    for f in 0..frames {
        for &j in &effectors {
            effector_rot.push(copy_globals[f * n + j].matrix3);
        }
    }
    drop(copy_globals);
    assert_eq!(
        plan.height.len(),
        frames * plan.feet.len(),
        "the foot plan is for this scene's frames"
    );
    let (copy_rot, copy_trans) = clip64(&scene.copy);
    let problem = Problem {
        rig,
        frames,
        copy_rot,
        copy_trans,
        sensors: tgt_sensors,
        pairs: pair_index,
        probes,
        probe_observers,
        source,
        flags,
        source_radius,
        target_radius,
        near_distance: settings.penetration_near_arm_radii * target_radius,
        effectors,
        effector_rot,
        feet: plan.feet.iter().map(|f| f.1).collect(),
        foot_anchor: plan.anchor.clone(),
        foot_height: plan.height.clone(),
        body_size: scene.target.height().max(0.1) as f64,
        trust_radius: settings.trust_deg.to_radians(),
        trust_root: settings.trust_root_share,
    };
    Ok(Prepared {
        problem: Arc::new(problem),
        source_sensors,
        source_posed: posed,
        target_sensors,
        pairs,
        given_up,
    })
}

/// The target clip for solution `x`: the copy with the rotation changes and root shift applied.
pub fn apply_solution(problem: &Problem, copy: &Clip, x: &[f64]) -> Clip {
    apply_rig_solution(&problem.rig, copy, x)
}

/// The target clip for the variables `x` of every frame on `rig`: the copy with the rotation
/// changes and the root shift applied.
pub fn apply_rig_solution(rig: &Rig, copy: &Clip, x: &[f64]) -> Clip {
    let mut out = copy.clone();
    let vpf = rig.vars_per_frame();
    let nv = rig.var_joints.len();
    for f in 0..copy.frame_count().min(x.len() / vpf.max(1)) {
        let xf = &x[f * vpf..(f + 1) * vpf];
        let rot = out.rotations_at_mut(f);
        for (v, &j) in rig.var_joints.iter().enumerate() {
            let d = DVec3::new(xf[3 * v], xf[3 * v + 1], xf[3 * v + 2]);
            rot[j] = (rot[j].as_dquat() * DQuat::from_scaled_axis(d))
                .normalize()
                .as_quat();
        }
        let t = out.translations_at_mut(f);
        t[rig.root] += Vec3::new(
            xf[3 * nv] as f32,
            xf[3 * nv + 1] as f32,
            xf[3 * nv + 2] as f32,
        );
    }
    out
}
