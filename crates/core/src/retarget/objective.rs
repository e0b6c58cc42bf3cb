//! The solver's objective (METHOD.md §5) and its analytic gradient, in f64.
//!
//! Per frame: DMI consistency, end effectors, closeness to the copy, contact distance,
//! penetration and foot planting; across frames: smoothness. Each term ([`Term`]) has a weight
//! and a switch ([`Weights`]), given to every evaluation: the [`Problem`] holds only what the
//! scene fixes, so a new set of weights needs no copy of it. Frames are evaluated in parallel
//! into per-frame workspaces that are allocated once, so an evaluation allocates nothing.

use super::kinematics::{backward, forward, Rig, Wrenches};
use super::pair_terms::{pair_terms, penetration_view, PairScales};
use glam::{DAffine3, DMat3, DQuat, DVec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

/// A term of the objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Term {
    Dmi,
    EndEffector,
    Closeness,
    Contact,
    Penetration,
    Smoothness,
    Foot,
    Trust,
}

impl Term {
    pub const ALL: [Term; 8] = [
        Term::Dmi,
        Term::EndEffector,
        Term::Closeness,
        Term::Contact,
        Term::Penetration,
        Term::Smoothness,
        Term::Foot,
        Term::Trust,
    ];

    /// The name reports and the editor give it (`end_effector`).
    pub fn name(self) -> &'static str {
        match self {
            Term::Dmi => "dmi",
            Term::EndEffector => "end_effector",
            Term::Closeness => "closeness",
            Term::Contact => "contact",
            Term::Penetration => "penetration",
            Term::Smoothness => "smoothness",
            Term::Foot => "foot",
            Term::Trust => "trust",
        }
    }
}

/// Each term's value (weighted, summed over frames).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TermValues([f64; 8]);

impl TermValues {
    /// Every term NaN: not evaluated (a solve cancelled during its first evaluation).
    pub fn not_evaluated() -> Self {
        TermValues([f64::NAN; 8])
    }

    pub fn total(&self) -> f64 {
        self.0.iter().sum()
    }

    /// Every term with its value, in [`Term::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Term, f64)> + '_ {
        Term::ALL.iter().map(move |t| (*t, self[*t]))
    }
}

impl std::ops::Index<Term> for TermValues {
    type Output = f64;
    fn index(&self, t: Term) -> &f64 {
        &self.0[t as usize]
    }
}

impl std::ops::IndexMut<Term> for TermValues {
    fn index_mut(&mut self, t: Term) -> &mut f64 {
        &mut self.0[t as usize]
    }
}

impl std::ops::AddAssign for TermValues {
    fn add_assign(&mut self, o: TermValues) {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
    }
}

/// In reports: `{"dmi": 0.01, "end_effector": …}`.
impl Serialize for TermValues {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(Term::ALL.len()))?;
        for (t, v) in self.iter() {
            m.serialize_entry(t.name(), &v)?;
        }
        m.end()
    }
}

/// Weight of every term; 0 switches a term off. Paper weights where it gives them
/// (reconstruction 1, DMI 5, end effectors 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Weights {
    /// DMI consistency: mean over pairs of `1 − cos(d_src, d_tgt)` (paper: 5).
    pub dmi: f64,
    /// End effectors: squared Frobenius distance of hands', feet's and head's global rotations
    /// from the copy's (paper: 1).
    pub end_effector: f64,
    /// Closeness to the copy: mean squared rotation change (rad²) and root shift over body
    /// size (paper's reconstruction: 1).
    pub closeness: f64,
    /// Contact: pairs touching in the source may not get farther apart (over arm radius)
    /// than in the source.
    pub contact: f64,
    /// Penetration: near pairs where one sensor lies behind the other's skin, depth in arm
    /// radii.
    pub penetration: f64,
    /// Smoothness: squared second difference of the variables over frames.
    pub smoothness: f64,
    /// Foot planting: feet planted in the source stay where they were planted, and the others
    /// at the copy's height (neither floating nor sinking).
    pub foot: f64,
    /// Trust region: a joint's rotation change beyond the problem's trust radius (rad), and a
    /// root shift beyond its share of body size, cost this much more per rad² (so the solve
    /// stays near the copy where its targets cannot be met, instead of wringing the body).
    pub trust: f64,
}

impl Weights {
    /// Every term off (a start for weights that switch on only some terms).
    pub const NONE: Weights = Weights {
        dmi: 0.0,
        end_effector: 0.0,
        closeness: 0.0,
        contact: 0.0,
        penetration: 0.0,
        smoothness: 0.0,
        foot: 0.0,
        trust: 0.0,
    };
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            dmi: 5.0,
            end_effector: 1.0,
            closeness: 1.0,
            contact: 20.0,
            penetration: 200.0,
            smoothness: 15.0,
            foot: 50.0,
            trust: 100.0,
        }
    }
}

/// How much one hand probe weighs against one pair in the penetration term (probes are few,
/// pairs many).
pub const PROBE_WEIGHT: f64 = 0.02;

/// A skinned point: barycentric blend of three linear-blend-skinned triangle corners.
#[derive(Clone, Copy, Debug)]
pub struct SolverSensor {
    /// Corners' bind positions (world, metres).
    pub corners: [DVec3; 3],
    pub joints: [[u16; 8]; 3],
    pub weights: [[f64; 8]; 3],
    pub barycentric: [f64; 3],
    /// Rest frame columns (tangent, bitangent, normal), world.
    pub rest_frame: DMat3,
    /// The joint whose rotation carries the frame (largest total weight).
    pub dominant: usize,
}

/// What the source says of one pair at one frame, compactly (the problem holds one per pair
/// and frame: 9,400 pairs × 300 frames at the paper's density): the unit direction of its DMI
/// vector (zero for a zero vector) and its length over the source's arm radius, in f32; the
/// objective computes in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SourcePair {
    pub unit: [f32; 3],
    pub length: f32,
}

impl SourcePair {
    /// From the source's DMI vector `d` (metres) and arm radius (m).
    pub fn new(d: DVec3, radius: f64) -> SourcePair {
        let u = d.normalize_or_zero();
        SourcePair {
            unit: [u.x as f32, u.y as f32, u.z as f32],
            length: (d.length() / radius) as f32,
        }
    }

    pub fn unit(&self) -> DVec3 {
        DVec3::new(
            self.unit[0] as f64,
            self.unit[1] as f64,
            self.unit[2] as f64,
        )
    }
}

/// Per pair and frame, what the source says besides its vector: bit 0, the pair touches (the
/// contact term applies); bit 1, `j` lies behind `i`'s skin; bit 2, `i` behind `j`'s. Such a
/// view is the pose itself (the far side of a thin hand), not penetration, so the penetration
/// term skips it.
pub mod pair_flags {
    pub const CONTACT: u8 = 1;
    pub const J_BEHIND_I: u8 = 2;
    pub const I_BEHIND_J: u8 = 4;
}

/// A sensor pair `(i, j)`: `d = t_iᵀ (p_j − p_i)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PairIndex {
    pub i: u32,
    pub j: u32,
}

/// Everything the objective needs, fixed during a solve.
#[derive(Clone, Debug)]
pub struct Problem {
    pub rig: Rig,
    pub frames: usize,
    /// The copy's local rotations and translations, `frame * joints + joint`.
    pub copy_rot: Vec<DQuat>,
    pub copy_trans: Vec<DVec3>,
    pub sensors: Vec<SolverSensor>,
    pub pairs: Vec<PairIndex>,
    /// Hand probes: indices into `sensors` of points on the hands' skin, each tested against
    /// its nearest `probe_observers` sensors (torso, head and legs: thick parts, where "behind
    /// the skin of the two nearest sensors" means inside). They catch a hand sinking in between
    /// sensors.
    pub probes: Vec<usize>,
    pub probe_observers: Vec<usize>,
    /// The source's DMI field, compactly, `frame * pairs + pair`.
    pub source: Vec<SourcePair>,
    /// [`pair_flags`] per pair and frame, `frame * pairs + pair`.
    pub flags: Vec<u8>,
    /// Arm radius (m) of source and target: distances are compared as `|d| / R`.
    pub source_radius: f64,
    pub target_radius: f64,
    /// Penetration applies to pairs closer than this on the target (m).
    pub near_distance: f64,
    /// End-effector joints and the copy's global rotation of each, `frame * effectors + e`.
    pub effectors: Vec<usize>,
    pub effector_rot: Vec<DMat3>,
    /// Foot joints and, per frame and foot, the planted position or `None`.
    pub feet: Vec<usize>,
    pub foot_anchor: Vec<Option<DVec3>>,
    /// Per frame and foot, the copy's height (world Y, m) of the foot joint: where a foot is
    /// not planted it keeps this height (the floor does not move).
    pub foot_height: Vec<f64>,
    /// Body size (m) that makes root shifts comparable to rotations.
    pub body_size: f64,
    /// The trust region: the rotation change (rad) of one joint, and the root shift over body
    /// size, beyond which the trust term grows.
    pub trust_radius: f64,
    pub trust_root: f64,
}

/// One frame's scratch: a chunk of frames reuses one, allocated once per problem.
#[derive(Clone, Debug)]
pub struct FrameWork {
    pub(super) global: Vec<DAffine3>,
    pub(super) skin: Vec<DAffine3>,
    pub(super) positions: Vec<DVec3>,
    pub(super) frames: Vec<DMat3>,
    /// ∂L/∂p and ∂L/∂t per sensor.
    pub(super) grad_p: Vec<DVec3>,
    pub(super) grad_t: Vec<DMat3>,
    wrenches: Wrenches,
    terms: TermValues,
    /// Gauss-Newton moments per joint ([`super::gauss_newton`]).
    pub(super) moments: Vec<super::gauss_newton::Moments>,
}

/// Workspace for evaluations of one problem.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// One frame's scratch per chunk of frames (a chunk's frames run one after another).
    pub(super) work: Vec<FrameWork>,
    /// Each frame's term values (summed in frame order, so the total does not depend on the
    /// chunking).
    terms: Vec<TermValues>,
    /// Frames per chunk.
    pub(super) chunk: usize,
}

/// Chunks of frames per thread: enough to balance the load, few enough that the scratch does
/// not grow with the clip (a frame's scratch is about 75 KB at the paper's density).
const CHUNKS_PER_THREAD: usize = 4;

impl Workspace {
    pub fn new(problem: &Problem) -> Self {
        let n = problem.rig.joint_count();
        let s = problem.sensors.len();
        let fw = FrameWork {
            global: vec![DAffine3::IDENTITY; n],
            skin: vec![DAffine3::IDENTITY; n],
            positions: vec![DVec3::ZERO; s],
            frames: vec![DMat3::IDENTITY; s],
            grad_p: vec![DVec3::ZERO; s],
            grad_t: vec![DMat3::ZERO; s],
            wrenches: Wrenches::new(n),
            terms: TermValues::default(),
            moments: vec![super::gauss_newton::Moments::default(); n],
        };
        let chunks = CHUNKS_PER_THREAD * rayon::current_num_threads().max(1);
        let chunk = problem.frames.div_ceil(chunks).max(1);
        Workspace {
            work: vec![fw; problem.frames.div_ceil(chunk)],
            terms: vec![TermValues::default(); problem.frames],
            chunk,
        }
    }

    /// Bytes the workspace holds on the heap (for the benchmarks).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let per = self.work.first().map_or(0, |w| {
            size_of_val(&w.global[..])
                + size_of_val(&w.skin[..])
                + size_of_val(&w.positions[..])
                + size_of_val(&w.frames[..])
                + size_of_val(&w.grad_p[..])
                + size_of_val(&w.grad_t[..])
        });
        per * self.work.len() + size_of_val(&self.terms[..])
    }
}

impl Problem {
    pub fn variable_count(&self) -> usize {
        self.frames * self.rig.vars_per_frame()
    }

    /// Bytes the problem holds on the heap (its arrays), for the benchmarks.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.copy_rot[..])
            + size_of_val(&self.copy_trans[..])
            + size_of_val(&self.sensors[..])
            + size_of_val(&self.pairs[..])
            + size_of_val(&self.probes[..])
            + size_of_val(&self.probe_observers[..])
            + size_of_val(&self.source[..])
            + size_of_val(&self.flags[..])
            + size_of_val(&self.effectors[..])
            + size_of_val(&self.effector_rot[..])
            + size_of_val(&self.feet[..])
            + size_of_val(&self.foot_anchor[..])
            + size_of_val(&self.foot_height[..])
            + self.rig.heap_bytes()
    }

    /// Objective value and gradient at `x` (all frames' variables) with `weights`; returns the
    /// total and each term's value.
    pub fn evaluate(
        &self,
        weights: &Weights,
        x: &[f64],
        grad: &mut [f64],
        ws: &mut Workspace,
    ) -> (f64, TermValues) {
        self.evaluate_until(weights, x, grad, ws, &AtomicBool::new(false))
    }

    /// [`Problem::evaluate`] that skips the frames not yet done once `cancel` is set (the
    /// result is then meaningless; the solver discards it), so a cancel is quick.
    pub fn evaluate_until(
        &self,
        weights: &Weights,
        x: &[f64],
        grad: &mut [f64],
        ws: &mut Workspace,
        cancel: &AtomicBool,
    ) -> (f64, TermValues) {
        let vpf = self.rig.vars_per_frame();
        grad.fill(0.0);
        let chunk = ws.chunk;
        ws.work
            .par_iter_mut()
            .zip(grad.par_chunks_mut(vpf * chunk))
            .zip(ws.terms.par_chunks_mut(chunk))
            .enumerate()
            .for_each(|(c, ((w, g), t))| {
                for (i, (g, t)) in g.chunks_mut(vpf).zip(t.iter_mut()).enumerate() {
                    if cancel.load(Ordering::Relaxed) {
                        *t = TermValues::default();
                        continue;
                    }
                    let f = c * chunk + i;
                    self.frame(weights, f, &x[f * vpf..(f + 1) * vpf], g, w);
                    *t = w.terms;
                }
            });
        let mut terms = TermValues::default();
        for t in &ws.terms {
            terms += *t;
        }
        terms[Term::Smoothness] = self.smoothness(weights.smoothness, x, grad);
        (terms.total(), terms)
    }

    /// Objective value only (for finite differences and line searches that need no gradient).
    pub fn value(&self, weights: &Weights, x: &[f64], ws: &mut Workspace) -> f64 {
        let mut g = vec![0.0; x.len()];
        self.evaluate(weights, x, &mut g, ws).0
    }

    /// Posed sensor positions and frames of frame `f` into the workspace.
    /// Global joint transforms of frame `f` at that frame's variables `x` into the workspace.
    pub(super) fn pose_joints(&self, f: usize, x: &[f64], w: &mut FrameWork) {
        let n = self.rig.joint_count();
        forward(
            &self.rig,
            &self.copy_rot[f * n..(f + 1) * n],
            &self.copy_trans[f * n..(f + 1) * n],
            x,
            &mut w.global,
        );
    }

    pub(super) fn pose_sensors(&self, w: &mut FrameWork) {
        for k in 0..self.rig.joint_count() {
            w.skin[k] = w.global[k] * self.rig.inverse_bind[k];
        }
        for (s, sensor) in self.sensors.iter().enumerate() {
            let mut p = DVec3::ZERO;
            for c in 0..3 {
                let b = sensor.barycentric[c];
                for k in 0..8 {
                    let wt = sensor.weights[c][k];
                    if wt == 0.0 {
                        break;
                    }
                    p += w.skin[sensor.joints[c][k] as usize].transform_point3(sensor.corners[c])
                        * (b * wt);
                }
            }
            w.positions[s] = p;
            w.frames[s] = w.skin[sensor.dominant].matrix3 * sensor.rest_frame;
        }
    }

    fn frame(&self, wt: &Weights, f: usize, x: &[f64], grad: &mut [f64], w: &mut FrameWork) {
        w.terms = TermValues::default();
        self.pose_joints(f, x, w);
        w.wrenches.clear();
        let frames = self.frames as f64;
        let any_pair_term = wt.dmi != 0.0 || wt.contact != 0.0 || wt.penetration != 0.0;
        if any_pair_term && !self.pairs.is_empty() {
            self.pose_sensors(w);
            w.grad_p.fill(DVec3::ZERO);
            w.grad_t.fill(DMat3::ZERO);
            let scales = PairScales::new(self, wt);
            let sums = pair_terms(self, f, &scales, w);
            w.terms[Term::Dmi] += scales.dmi * sums.dmi;
            w.terms[Term::Contact] += scales.contact * sums.contact;
            w.terms[Term::Penetration] += scales.penetration * sums.penetration;
            if wt.penetration != 0.0 && !self.probes.is_empty() && !self.probe_observers.is_empty()
            {
                let scale = wt.penetration * PROBE_WEIGHT / (self.probes.len() as f64 * frames);
                for &q in &self.probes {
                    let pq = w.positions[q];
                    // The two nearest observers: sensors are sparse, so a point counts as
                    // inside only when it lies behind the skin of both.
                    let (mut best, mut second) =
                        ((f64::INFINITY, 0usize), (f64::INFINITY, usize::MAX));
                    for &o in &self.probe_observers {
                        let d2 = w.positions[o].distance_squared(pq);
                        if d2 < best.0 {
                            second = best;
                            best = (d2, o);
                        } else if d2 < second.0 {
                            second = (d2, o);
                        }
                    }
                    let o = best.1;
                    let r = pq - w.positions[o];
                    let t = w.frames[o];
                    let d = t.transpose() * r;
                    let dl = d.length();
                    let behind_second = second.1 == usize::MAX
                        || w.frames[second.1].z_axis.dot(pq - w.positions[second.1]) < 0.0;
                    if d.z < 0.0 && dl < self.near_distance && behind_second {
                        let inv_dl = if dl > 1e-12 { 1.0 / dl } else { 0.0 };
                        let (v, gd) = penetration_view(&scales, d, dl, inv_dl);
                        w.terms[Term::Penetration] += scale * v;
                        let gd = gd * scale;
                        let g_r = t * gd;
                        w.grad_p[q] += g_r;
                        w.grad_p[o] -= g_r;
                        w.grad_t[o] += DMat3::from_cols(r * gd.x, r * gd.y, r * gd.z);
                    }
                }
            }
            // Sensor gradients into joint wrenches.
            for (s, sensor) in self.sensors.iter().enumerate() {
                let gp = w.grad_p[s];
                if gp != DVec3::ZERO {
                    for c in 0..3 {
                        let b = sensor.barycentric[c];
                        for k in 0..8 {
                            let wk = sensor.weights[c][k];
                            if wk == 0.0 {
                                break;
                            }
                            let j = sensor.joints[c][k] as usize;
                            let q = w.skin[j].transform_point3(sensor.corners[c]);
                            w.wrenches.add_point(j, b * wk, q, gp);
                        }
                    }
                }
                let gt = w.grad_t[s];
                if gt != DMat3::ZERO {
                    let t = w.frames[s];
                    w.wrenches.add_vector(sensor.dominant, t.x_axis, gt.x_axis);
                    w.wrenches.add_vector(sensor.dominant, t.y_axis, gt.y_axis);
                    w.wrenches.add_vector(sensor.dominant, t.z_axis, gt.z_axis);
                }
            }
        }
        // End effectors: ‖R − R_copy‖²_F per effector, averaged.
        if wt.end_effector != 0.0 && !self.effectors.is_empty() {
            let ne = self.effectors.len();
            let scale = wt.end_effector / (ne as f64 * frames);
            for (e, &j) in self.effectors.iter().enumerate() {
                let m = w.global[j].matrix3;
                let want = self.effector_rot[f * ne + e];
                for (c, cw) in [
                    (m.x_axis, want.x_axis),
                    (m.y_axis, want.y_axis),
                    (m.z_axis, want.z_axis),
                ] {
                    let diff = c - cw;
                    w.terms[Term::EndEffector] += scale * diff.length_squared();
                    w.wrenches.add_vector(j, c, diff * (2.0 * scale));
                }
            }
        }
        // Foot planting: planted feet stay at their anchor; the others at the copy's height.
        if wt.foot != 0.0 && !self.feet.is_empty() {
            let nf = self.feet.len();
            let scale = wt.foot / (nf as f64 * frames);
            for (e, &j) in self.feet.iter().enumerate() {
                let p = w.global[j].translation;
                let diff = match self.foot_anchor[f * nf + e] {
                    Some(anchor) => (p - anchor) / self.body_size,
                    None => {
                        DVec3::new(0.0, p.y - self.foot_height[f * nf + e], 0.0) / self.body_size
                    }
                };
                w.terms[Term::Foot] += scale * diff.length_squared();
                w.wrenches
                    .add_point(j, 1.0, p, diff * (2.0 * scale / self.body_size));
            }
        }
        backward(&self.rig, &w.global, x, &mut w.wrenches, grad);
        // The trust region: rotation changes past the radius, root shifts past their share.
        if wt.trust != 0.0 {
            let nv = self.rig.var_joints.len();
            let rot_scale = wt.trust / (nv.max(1) as f64 * frames);
            let root_scale = wt.trust / frames;
            for v in 0..=nv {
                let (scale, radius, unit) = if v < nv {
                    (rot_scale, self.trust_radius, 1.0)
                } else {
                    (root_scale, self.trust_root, 1.0 / self.body_size)
                };
                let d = DVec3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]) * unit;
                let len = d.length();
                if len > radius {
                    let excess = len - radius;
                    w.terms[Term::Trust] += scale * excess * excess;
                    let g = d / len * (2.0 * scale * excess * unit);
                    grad[3 * v] += g.x;
                    grad[3 * v + 1] += g.y;
                    grad[3 * v + 2] += g.z;
                }
            }
        }
        // Closeness to the copy: the variables themselves.
        if wt.closeness != 0.0 {
            let nv = self.rig.var_joints.len();
            let rot_scale = wt.closeness / (nv.max(1) as f64 * frames);
            let root_scale = wt.closeness / (frames * self.body_size * self.body_size);
            for k in 0..3 * nv {
                w.terms[Term::Closeness] += rot_scale * x[k] * x[k];
                grad[k] += 2.0 * rot_scale * x[k];
            }
            for k in 3 * nv..3 * nv + 3 {
                w.terms[Term::Closeness] += root_scale * x[k] * x[k];
                grad[k] += 2.0 * root_scale * x[k];
            }
        }
    }

    /// Smoothness across frames with weight `wt`: `Σ |x_{f+1} − 2 x_f + x_{f−1}|²`, rotation
    /// and root parts scaled like closeness; adds its gradient and returns its value.
    fn smoothness(&self, wt: f64, x: &[f64], grad: &mut [f64]) -> f64 {
        if wt == 0.0 || self.frames < 3 {
            return 0.0;
        }
        let vpf = self.rig.vars_per_frame();
        let nv = self.rig.var_joints.len();
        let fr = self.frames as f64;
        let mut total = 0.0;
        for f in 1..self.frames - 1 {
            for k in 0..vpf {
                let scale = if k < 3 * nv {
                    wt / (nv.max(1) as f64 * fr)
                } else {
                    wt / (fr * self.body_size * self.body_size)
                };
                let a = x[(f - 1) * vpf + k] - 2.0 * x[f * vpf + k] + x[(f + 1) * vpf + k];
                total += scale * a * a;
                let g = 2.0 * scale * a;
                grad[(f - 1) * vpf + k] += g;
                grad[f * vpf + k] -= 2.0 * g;
                grad[(f + 1) * vpf + k] += g;
            }
        }
        total
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::retarget::kinematics::exp_rotation;
    use crate::retarget::test_rng::Lcg;

    /// A random 6-joint, 4-frame problem with 10 sensors and 15 pairs.
    pub(crate) fn problem(rng: &mut Lcg) -> (Problem, Vec<f64>) {
        let parents = vec![None, Some(0), Some(1), Some(1), Some(0), Some(4)];
        let n = parents.len();
        let rig = Rig::new(
            parents,
            vec![DVec3::ONE; n],
            (0..n)
                .map(|_| {
                    DAffine3::from_rotation_translation(
                        exp_rotation(rng.vec() * 0.5),
                        rng.vec() * 0.3,
                    )
                })
                .collect(),
            vec![0, 1, 2, 3, 4, 5],
            0,
        );
        let frames = 4;
        let copy_rot: Vec<DQuat> = (0..frames * n).map(|_| exp_rotation(rng.vec())).collect();
        let copy_trans: Vec<DVec3> = (0..frames * n).map(|_| rng.vec() * 0.4).collect();
        let sensors: Vec<SolverSensor> = (0..10)
            .map(|_| {
                let mut joints = [[0u16; 8]; 3];
                let mut weights = [[0.0; 8]; 3];
                for c in 0..3 {
                    let a = rng.index(n);
                    let b = (a + 1 + rng.index(n - 1)) % n;
                    let wa = 0.3 + 0.4 * (rng.next() + 1.0) * 0.5;
                    joints[c][0] = a as u16;
                    joints[c][1] = b as u16;
                    weights[c][0] = wa;
                    weights[c][1] = 1.0 - wa;
                }
                let b0 = 0.2 + 0.3 * (rng.next() + 1.0) * 0.5;
                let b1 = 0.2 + 0.3 * (rng.next() + 1.0) * 0.5;
                let q = exp_rotation(rng.vec() * 2.0);
                SolverSensor {
                    corners: [rng.vec(), rng.vec(), rng.vec()],
                    joints,
                    weights,
                    barycentric: [b0, b1, 1.0 - b0 - b1],
                    rest_frame: DMat3::from_quat(q),
                    dominant: joints[0][0] as usize,
                }
            })
            .collect();
        let pairs: Vec<PairIndex> = (0..15)
            .map(|k| PairIndex {
                i: (k % 10) as u32,
                j: ((k * 3 + 1) % 10) as u32,
            })
            .collect();
        let np = pairs.len();
        let effectors = vec![2, 5];
        let feet = vec![3];
        let probes = vec![7, 8, 9];
        let probe_observers = vec![0, 1, 2, 3];
        let p = Problem {
            rig,
            frames,
            copy_rot,
            copy_trans,
            sensors,
            pairs,
            probes,
            probe_observers,
            source: (0..frames * np)
                .map(|_| SourcePair::new(rng.vec(), 0.5))
                .collect(),
            flags: (0..frames * np)
                .map(|k| {
                    let contact = if k % 3 == 0 { pair_flags::CONTACT } else { 0 };
                    contact | ((k % 4) as u8) << 1
                })
                .collect(),
            source_radius: 0.5,
            target_radius: 0.7,
            near_distance: 5.0,
            effectors,
            effector_rot: (0..frames * 2)
                .map(|_| DMat3::from_quat(exp_rotation(rng.vec())))
                .collect(),
            feet,
            foot_anchor: (0..frames)
                .map(|f| if f % 2 == 0 { Some(rng.vec()) } else { None })
                .collect(),
            foot_height: (0..frames).map(|_| rng.next()).collect(),
            body_size: 1.7,
            trust_radius: 0.3,
            trust_root: 0.2,
        };
        let x = (0..p.variable_count()).map(|_| rng.next() * 0.5).collect();
        (p, x)
    }

    /// [`problem`] with its pairs in three runs of five with one observer each: the pair terms
    /// take four pairs of a run at a time, so both a full group of four and a last, partial
    /// one are computed (in [`problem`], no observer has more than two pairs). Its source
    /// lengths are shorter, so contact pairs drift apart.
    pub(crate) fn grouped_problem(rng: &mut Lcg) -> (Problem, Vec<f64>) {
        let (mut p, x) = problem(rng);
        for (k, pair) in p.pairs.iter_mut().enumerate() {
            let i = 3 * (k / 5);
            *pair = PairIndex {
                i: i as u32,
                j: ((i + 1 + k % 5) % 10) as u32,
            };
        }
        for s in &mut p.source {
            s.length *= 0.2;
        }
        (p, x)
    }

    fn check_gradient(weights: Weights, name: &str) {
        check_gradient_on(weights, name, problem);
        check_gradient_on(weights, name, grouped_problem);
    }

    fn check_gradient_on(weights: Weights, name: &str, make: fn(&mut Lcg) -> (Problem, Vec<f64>)) {
        let mut rng = Lcg(11);
        for trial in 0..3 {
            let (p, x) = make(&mut rng);
            let mut ws = Workspace::new(&p);
            let mut grad = vec![0.0; x.len()];
            let (value, _) = p.evaluate(&weights, &x, &mut grad, &mut ws);
            assert!(
                value.abs() > 1e-9,
                "{name}: the term is zero on this problem"
            );
            let h = 1e-6;
            let mut worst = 0.0f64;
            for i in 0..x.len() {
                let mut xp = x.clone();
                xp[i] += h;
                let lp = p.value(&weights, &xp, &mut ws);
                xp[i] -= 2.0 * h;
                let lm = p.value(&weights, &xp, &mut ws);
                let fd = (lp - lm) / (2.0 * h);
                // Components far below the gradient's scale are compared on that scale
                // (central differences carry round-off of about 1e-10 there).
                let floor = 1e-3 * grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
                let err = (fd - grad[i]).abs() / fd.abs().max(grad[i].abs()).max(floor);
                worst = worst.max(err);
                assert!(
                    err < 1e-5,
                    "{name} trial {trial} var {i}: analytic {} numeric {fd} (rel {err})",
                    grad[i]
                );
            }
            let _ = worst;
        }
    }

    fn only(f: impl Fn(&mut Weights)) -> Weights {
        let mut w = Weights::NONE;
        f(&mut w);
        w
    }

    /// A zero near distance or arm radius (degenerate) leaves the other terms finite: the
    /// pair terms compute every term in lanes and mask it, and must not mask ∞ with 0.
    #[test]
    fn a_zero_near_distance_or_radius_gives_no_nan() {
        for (near, radius) in [(0.0, 0.7), (5.0, 0.0)] {
            let (mut p, x) = grouped_problem(&mut Lcg(2));
            p.near_distance = near;
            p.target_radius = radius;
            let mut ws = Workspace::new(&p);
            let mut g = vec![0.0; x.len()];
            let (v, _) = p.evaluate(&only(|w| w.dmi = 5.0), &x, &mut g, &mut ws);
            assert!(
                v.is_finite() && v > 0.0,
                "near {near}, radius {radius}: {v}"
            );
            assert!(
                g.iter().all(|g| g.is_finite()),
                "near {near}, radius {radius}"
            );
        }
    }

    #[test]
    fn dmi_gradient_matches_central_differences() {
        check_gradient(only(|w| w.dmi = 5.0), "dmi");
    }

    #[test]
    fn end_effector_gradient_matches_central_differences() {
        check_gradient(only(|w| w.end_effector = 1.0), "end_effector");
    }

    #[test]
    fn closeness_gradient_matches_central_differences() {
        check_gradient(only(|w| w.closeness = 1.0), "closeness");
    }

    #[test]
    fn contact_gradient_matches_central_differences() {
        check_gradient(only(|w| w.contact = 3.0), "contact");
    }

    #[test]
    fn penetration_gradient_matches_central_differences() {
        check_gradient(only(|w| w.penetration = 3.0), "penetration");
    }

    #[test]
    fn smoothness_gradient_matches_central_differences() {
        check_gradient(only(|w| w.smoothness = 2.0), "smoothness");
    }

    #[test]
    fn foot_gradient_matches_central_differences() {
        check_gradient(only(|w| w.foot = 2.0), "foot");
    }

    #[test]
    fn trust_gradient_matches_central_differences() {
        check_gradient(only(|w| w.trust = 4.0), "trust");
    }

    #[test]
    fn all_terms_together_match_central_differences() {
        check_gradient(Weights::default(), "all");
    }
}
