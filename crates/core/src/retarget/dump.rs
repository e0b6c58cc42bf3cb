//! `--dump-problem`: the whole optimisation problem as JSON, so a solve can be reproduced and
//! compared elsewhere. The format is described in `docs/problem-format.md`.

use super::objective::{pair_flags, Problem};
use super::problem::RetargetSettings;
use serde::Serialize;

/// The JSON document (format version 2: the source's field as unit directions and lengths,
/// as the problem holds it).
#[derive(Serialize)]
struct Dump<'a> {
    format: &'static str,
    version: u32,
    frames: usize,
    joints: usize,
    /// Parent of each joint (null for a root); parents come first.
    parents: &'a [Option<usize>],
    /// Rest scale per joint.
    scale: Vec<[f64; 3]>,
    /// Inverse bind matrices, 12 numbers each: columns x, y, z of the 3×3 part, then the
    /// translation (world at bind → joint space).
    inverse_bind: Vec<[f64; 12]>,
    /// Joints with a rotation variable, in variable order; the joint that carries the root shift.
    var_joints: &'a [usize],
    root: usize,
    /// The initial motion (the skeletal copy): local rotations [x, y, z, w] and translations,
    /// `frame * joints + joint`.
    copy_rotations: Vec<[f64; 4]>,
    copy_translations: Vec<[f64; 3]>,
    sensors: Vec<DumpSensor>,
    pairs: Vec<[u32; 2]>,
    /// The source's DMI field, `frame * pairs + pair`, in the observer's frame: the unit
    /// direction (zero for a zero vector) and the length over `source_radius`.
    source_units: Vec<[f32; 3]>,
    source_lengths: Vec<f32>,
    source_contact: Vec<bool>,
    source_behind: Vec<u8>,
    source_radius: f64,
    target_radius: f64,
    near_distance: f64,
    body_size: f64,
    /// The trust term's radius: a joint's rotation change (rad) and the root shift over
    /// `body_size` past which it grows.
    trust_radius: f64,
    trust_root: f64,
    effectors: &'a [usize],
    /// The copy's global rotation of each effector, 9 numbers column-major, `frame * effectors + e`.
    effector_rotations: Vec<[f64; 9]>,
    feet: &'a [usize],
    /// Planted position of each foot per frame (`frame * feet + foot`), null when not planted.
    foot_anchors: Vec<Option<[f64; 3]>>,
    /// The copy's height (world Y, m) of each foot joint per frame (`frame * feet + foot`):
    /// a foot that is not planted keeps it.
    foot_heights: &'a [f64],
    /// Hand probes: sensor indices (into `sensors`) of points on the hands' skin, the sensors
    /// that observe them, and one probe's weight against one pair in the penetration term.
    probes: &'a [usize],
    probe_observers: &'a [usize],
    probe_weight: f64,
    /// The optimiser's constants (`retarget/lbfgs.rs`, `retarget/solver.rs`).
    optimiser: Optimiser,
    settings: &'a RetargetSettings,
}

#[derive(Serialize)]
struct Optimiser {
    method: &'static str,
    /// The start: the copy (0 or 1), or a solve of every this-many-th frame, interpolated
    /// (`retarget/coarse.rs`; clips of at least 60 × this many frames).
    coarse_step: usize,
    /// The fewest frames a coarse level keeps.
    coarse_min_frames: usize,
    /// 0: plain L-BFGS; n > 0: preconditioned by the Gauss-Newton blocks and the smoothness
    /// band, refactorised every n iterations (`retarget/precondition.rs`; not the default).
    precondition_every: usize,
    memory: usize,
    max_iterations: usize,
    /// Stop when `(f_prev − f) / max(|f|, 1)` stays below this for `stall_iterations`
    /// iterations in a row.
    tolerance: f64,
    stall_iterations: usize,
    /// Stop when `‖g‖∞` falls below this.
    gradient_tolerance: f64,
    /// First step (and restarts): `−g · first_step / ‖g‖∞`.
    first_step: f64,
    /// Backtracking: steps 1, ½, ¼, … at most this many.
    halvings: usize,
    /// Armijo: accept `f(x + a d) ≤ f(x) + c1 a gᵀd`; no curvature condition.
    armijo_c1: f64,
    /// A correction pair is kept only when `sᵀy` exceeds this.
    curvature_min: f64,
}

#[derive(Serialize)]
struct DumpSensor {
    corners: [[f64; 3]; 3],
    joints: [[u16; 8]; 3],
    weights: [[f64; 8]; 3],
    barycentric: [f64; 3],
    /// Rest frame columns: tangent, bitangent, normal.
    rest_frame: [f64; 9],
    dominant: usize,
}

/// The problem and settings as a JSON string.
pub fn problem_json(
    problem: &Problem,
    settings: &RetargetSettings,
) -> Result<String, serde_json::Error> {
    let p = problem;
    let dump = Dump {
        format: "tangent-problem",
        version: 2,
        frames: p.frames,
        joints: p.rig.joint_count(),
        parents: &p.rig.parents,
        scale: p.rig.scale.iter().map(|s| s.to_array()).collect(),
        inverse_bind: p
            .rig
            .inverse_bind
            .iter()
            .map(|m| {
                let a = m.matrix3.to_cols_array();
                let t = m.translation;
                [
                    a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], t.x, t.y, t.z,
                ]
            })
            .collect(),
        var_joints: &p.rig.var_joints,
        root: p.rig.root,
        copy_rotations: p.copy_rot.iter().map(|q| q.to_array()).collect(),
        copy_translations: p.copy_trans.iter().map(|t| t.to_array()).collect(),
        sensors: p
            .sensors
            .iter()
            .map(|s| DumpSensor {
                corners: s.corners.map(|c| c.to_array()),
                joints: s.joints,
                weights: s.weights,
                barycentric: s.barycentric,
                rest_frame: s.rest_frame.to_cols_array(),
                dominant: s.dominant,
            })
            .collect(),
        pairs: p.pairs.iter().map(|q| [q.i, q.j]).collect(),
        source_units: p.source.iter().map(|s| s.unit).collect(),
        source_lengths: p.source.iter().map(|s| s.length).collect(),
        source_contact: p
            .flags
            .iter()
            .map(|f| f & pair_flags::CONTACT != 0)
            .collect(),
        source_behind: p
            .flags
            .iter()
            .map(|f| {
                (f & pair_flags::J_BEHIND_I != 0) as u8
                    | ((f & pair_flags::I_BEHIND_J != 0) as u8) << 1
            })
            .collect(),
        source_radius: p.source_radius,
        target_radius: p.target_radius,
        near_distance: p.near_distance,
        body_size: p.body_size,
        trust_radius: p.trust_radius,
        trust_root: p.trust_root,
        effectors: &p.effectors,
        effector_rotations: p.effector_rot.iter().map(|m| m.to_cols_array()).collect(),
        feet: &p.feet,
        foot_anchors: p
            .foot_anchor
            .iter()
            .map(|a| a.map(|v| v.to_array()))
            .collect(),
        foot_heights: &p.foot_height,
        probes: &p.probes,
        probe_observers: &p.probe_observers,
        probe_weight: super::objective::PROBE_WEIGHT,
        optimiser: Optimiser {
            method: "lbfgs-armijo",
            coarse_step: settings.solve.coarse_step,
            coarse_min_frames: super::coarse::MIN_COARSE_FRAMES,
            precondition_every: settings.solve.precondition_every,
            memory: settings.solve.memory.clamp(1, crate::limits::LBFGS_MEMORY),
            max_iterations: settings.solve.iterations.min(crate::limits::ITERATIONS),
            tolerance: settings.solve.tolerance,
            stall_iterations: super::lbfgs::STALL_ITERATIONS,
            gradient_tolerance: super::solver::GRADIENT_TOLERANCE,
            first_step: super::lbfgs::FIRST_STEP,
            halvings: super::lbfgs::HALVINGS,
            armijo_c1: super::lbfgs::ARMIJO_C1,
            curvature_min: super::lbfgs::CURVATURE_MIN,
        },
        settings,
    };
    serde_json::to_string(&dump)
}
