//! The Gauss-Newton curvature of the objective, one 3 × 3 block per variable and frame: what
//! the preconditioner ([`super::precondition`]) scales the L-BFGS steps with.
//!
//! Nearly every term is a sum of squared residuals `ρ`, whose Gauss-Newton Hessian is
//! `Σ ∇ρ ∇ρᵀ`. A pair's residuals depend on the pair's relative pose only: with the observer's
//! point and frame carried by joint `A` and the other point `p` by joint `B` (each sensor by
//! its dominant joint), a residual with `∂ρ/∂p = g` (world) has the spatial wrench
//! `w = (g, p × g)` at `B` and `−w` at `A`. Rotating joint `a` by a small world rotation moves
//! the attachments in its subtree, so `∂ρ/∂ω_a = C_a Σ_{X ∈ {A, B} ∩ subtree(a)} w_X` with
//! `C_a = [−[x_a]×, I]`. Its square, summed over residuals, comes from subtree sums of
//! `w wᵀ` added at `A` and `B` and subtracted twice at their lowest common ancestor (a rigid
//! motion of both changes nothing). The blocks between different joints are left out
//! (block Jacobi); the frames' coupling through smoothness is the preconditioner's.

use super::kinematics::{right_jacobian, skew};
use super::objective::{pair_flags, FrameWork, Problem, Weights, Workspace};
use glam::{DMat3, DVec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// `Σ w wᵀ` of the wrenches `w = (f, τ)` at one joint, in blocks: `Σ f fᵀ`, `Σ τ fᵀ`, `Σ τ τᵀ`
/// (world; `f` in the objective's units per metre, `τ` per radian).
#[derive(Clone, Copy, Debug)]
pub struct Moments {
    pub ff: DMat3,
    pub tf: DMat3,
    pub tt: DMat3,
}

/// Zero (glam's matrices default to the identity).
impl Default for Moments {
    fn default() -> Self {
        Moments {
            ff: DMat3::ZERO,
            tf: DMat3::ZERO,
            tt: DMat3::ZERO,
        }
    }
}

impl Moments {
    /// The moments of forces with `Σ f fᵀ = gamma` applied at the point `p` (torques `p × f`).
    #[inline]
    fn at(gamma: DMat3, p: DVec3) -> Moments {
        let px = skew(p);
        let tf = px * gamma;
        Moments {
            ff: gamma,
            tf,
            tt: tf * px.transpose(),
        }
    }

    #[inline]
    fn add(&mut self, o: &Moments, scale: f64) {
        self.ff += o.ff * scale;
        self.tf += o.tf * scale;
        self.tt += o.tt * scale;
    }
}

/// `s · a aᵀ`.
#[inline]
fn outer(a: DVec3, s: f64) -> DMat3 {
    DMat3::from_cols(a * (a.x * s), a * (a.y * s), a * (a.z * s))
}

/// A pair's moments `m`, carried by joints `a` and `b`: added at both and taken twice from
/// their lowest common ancestor `lca`, so the subtree sums keep them only on the path between
/// `a` and `b` (a rigid motion of both changes nothing).
#[inline]
fn add_pair(moments: &mut [Moments], a: usize, b: usize, lca: usize, m: &Moments) {
    moments[a].add(m, 1.0);
    moments[b].add(m, 1.0);
    moments[lca].add(m, -2.0);
}

/// Lowest common ancestor of every two joints, `a * joints + b`.
pub fn common_ancestors(parents: &[Option<usize>]) -> Vec<u16> {
    let n = parents.len();
    let depth: Vec<usize> = (0..n)
        .scan(Vec::with_capacity(n), |d: &mut Vec<usize>, j| {
            let v = parents[j].map_or(0, |p| d[p] + 1);
            d.push(v);
            Some(v)
        })
        .collect();
    let mut out = vec![0u16; n * n];
    for a in 0..n {
        for b in 0..n {
            let (mut x, mut y) = (a, b);
            while x != y {
                if depth[x] >= depth[y] {
                    match parents[x] {
                        Some(p) => x = p,
                        None => break,
                    }
                } else {
                    match parents[y] {
                        Some(p) => y = p,
                        None => break,
                    }
                }
            }
            out[a * n + b] = x as u16;
        }
    }
    out
}

/// Smallest DMI length the curvature `1 / |d|²` is computed with, in target arm radii: nearer
/// pairs would make the preconditioner's steps vanish on them.
const DMI_MIN_LENGTH: f64 = 0.1;

impl Problem {
    /// `∇ρ` (per unit of `d`) of the penetration residual `ρ = gate · depth` of one view `d`
    /// (observer frame, `|d| = dl`, `d.z < 0`): the penetration term's value is `ρ²` (`pair_terms::penetration_view`).
    #[inline]
    fn depth_gradient(&self, d: DVec3, dl: f64) -> DVec3 {
        let r_t = self.target_radius;
        let gate = 1.0 - dl / self.near_distance;
        DVec3::new(0.0, 0.0, -gate / r_t) + d / dl * (d.z / (r_t * self.near_distance))
    }

    /// The Gauss-Newton block of every variable and frame at `x`, at
    /// `frame * (variable joints + 1) + v` (the root shift last), in the variables' own units;
    /// smoothness left out. `ancestors` is [`common_ancestors`] of the rig. Once `cancel` is
    /// set, the frames not yet done are left as they were (the caller is stopping).
    pub fn gauss_newton_blocks(
        &self,
        weights: &Weights,
        x: &[f64],
        ancestors: &[u16],
        ws: &mut Workspace,
        out: &mut [DMat3],
        cancel: &AtomicBool,
    ) {
        let vpf = self.rig.vars_per_frame();
        let nb = self.rig.var_joints.len() + 1;
        let chunk = ws.chunk;
        ws.work
            .par_iter_mut()
            .zip(out.par_chunks_mut(nb * chunk))
            .enumerate()
            .for_each(|(c, (w, o))| {
                for (i, o) in o.chunks_mut(nb).enumerate() {
                    if cancel.load(Ordering::Relaxed) {
                        return;
                    }
                    let f = c * chunk + i;
                    self.frame_blocks(weights, f, &x[f * vpf..(f + 1) * vpf], ancestors, w, o);
                }
            });
    }

    fn frame_blocks(
        &self,
        wt: &Weights,
        f: usize,
        x: &[f64],
        ancestors: &[u16],
        w: &mut FrameWork,
        out: &mut [DMat3],
    ) {
        let n = self.rig.joint_count();
        self.pose_joints(f, x, w);
        w.moments.fill(Moments::default());
        let frames = self.frames as f64;
        let pair_terms = wt.dmi != 0.0 || wt.contact != 0.0 || wt.penetration != 0.0;
        if pair_terms && !self.pairs.is_empty() {
            self.pose_sensors(w);
            let np = self.pairs.len();
            let per_pair = 1.0 / (np as f64 * frames);
            let r_t = self.target_radius;
            let min_len = DMI_MIN_LENGTH * r_t;
            for (k, pair) in self.pairs.iter().enumerate() {
                let (i, j) = (pair.i as usize, pair.j as usize);
                let (a, b) = (self.sensors[i].dominant, self.sensors[j].dominant);
                if a == b {
                    // One rigid body in this approximation: the pair's residuals do not move.
                    continue;
                }
                let lca = ancestors[a * n + b] as usize;
                let t = w.frames[i];
                let r = w.positions[j] - w.positions[i];
                let d = t.transpose() * r;
                let dl = d.length();
                let src = self.source[f * np + k];
                let flags = self.flags[f * np + k];
                // Σ ∇ρ ∇ρᵀ in the observer's frame, over the residuals seen from i.
                let mut gamma = DMat3::ZERO;
                if dl > 1e-9 {
                    let v = d / dl;
                    if wt.dmi != 0.0 && src.unit() != DVec3::ZERO {
                        // 1 − cos = ½ |v − u|²: its Gauss-Newton Hessian is (I − v vᵀ) / |d|².
                        let l = dl.max(min_len);
                        let c = wt.dmi * per_pair / (l * l);
                        gamma += DMat3::IDENTITY * c - outer(v, c);
                    }
                    if wt.contact != 0.0
                        && flags & pair_flags::CONTACT != 0
                        && dl / r_t > src.length as f64
                    {
                        gamma += outer(v, 2.0 * wt.contact * per_pair / (r_t * r_t));
                    }
                    if wt.penetration != 0.0 && dl < self.near_distance {
                        let c = 2.0 * wt.penetration * per_pair;
                        if d.z < 0.0 && flags & pair_flags::J_BEHIND_I == 0 {
                            gamma += outer(self.depth_gradient(d, dl), c);
                        }
                        let tj = w.frames[j];
                        let e = tj.transpose() * (-r);
                        if e.z < 0.0 && flags & pair_flags::I_BEHIND_J == 0 {
                            // Seen from j: the wrench sits at i's point.
                            let gw = tj * self.depth_gradient(e, dl);
                            let m = Moments::at(outer(gw, c), w.positions[i]);
                            add_pair(&mut w.moments, a, b, lca, &m);
                        }
                    }
                }
                if gamma != DMat3::ZERO {
                    let m = Moments::at(t * gamma * t.transpose(), w.positions[j]);
                    add_pair(&mut w.moments, a, b, lca, &m);
                }
            }
        }
        // End effectors: ‖R − R_copy‖²_F; each column c turns with its joint, |∂c/∂ω|² = |c|² I − c cᵀ.
        if wt.end_effector != 0.0 && !self.effectors.is_empty() {
            let scale = 2.0 * wt.end_effector / (self.effectors.len() as f64 * frames);
            for &j in &self.effectors {
                let m = w.global[j].matrix3;
                for c in [m.x_axis, m.y_axis, m.z_axis] {
                    let cc = DMat3::from_cols(c * c.x, c * c.y, c * c.z);
                    w.moments[j].tt += (DMat3::IDENTITY * c.length_squared() - cc) * scale;
                }
            }
        }
        // Foot planting: a point residual over body size at the foot joint.
        if wt.foot != 0.0 && !self.feet.is_empty() {
            let k = 2.0 * wt.foot / (self.feet.len() as f64 * frames * self.body_size.powi(2));
            for (e, &j) in self.feet.iter().enumerate() {
                let gamma = match self.foot_anchor[f * self.feet.len() + e] {
                    Some(_) => DMat3::IDENTITY * k,
                    None => DMat3::from_diagonal(DVec3::new(0.0, k, 0.0)),
                };
                let m = Moments::at(gamma, w.global[j].translation);
                w.moments[j].add(&m, 1.0);
            }
        }
        // Subtree sums, children first.
        for j in (0..n).rev() {
            if let Some(p) = self.rig.parents[j] {
                let m = w.moments[j];
                w.moments[p].add(&m, 1.0);
            }
        }
        let nv = self.rig.var_joints.len();
        let rot_close = 2.0 * wt.closeness / (nv.max(1) as f64 * frames);
        let root_close = 2.0 * wt.closeness / (frames * self.body_size * self.body_size);
        let rot_trust = 2.0 * wt.trust / (nv.max(1) as f64 * frames);
        let root_trust = 2.0 * wt.trust / frames;
        for (v, &j) in self.rig.var_joints.iter().enumerate() {
            let s = &w.moments[j];
            let xj = skew(w.global[j].translation);
            // ∂ρ/∂ω = τ − x × f.
            let h =
                s.tt - s.tf * xj.transpose() - xj * s.tf.transpose() + xj * s.ff * xj.transpose();
            let m = w.global[j].matrix3;
            let rot = m * (1.0 / m.x_axis.length());
            let phi = DVec3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
            let jr = rot * right_jacobian(phi);
            let mut g = jr.transpose() * h * jr + DMat3::IDENTITY * rot_close;
            if wt.trust != 0.0 && phi.length() > self.trust_radius {
                let u = phi.normalize();
                g += DMat3::from_cols(u * u.x, u * u.y, u * u.z) * rot_trust;
            }
            out[v] = g;
        }
        let parent_linear = match self.rig.parents[self.rig.root] {
            Some(p) => w.global[p].matrix3,
            None => DMat3::IDENTITY,
        };
        let shift = DVec3::new(x[3 * nv], x[3 * nv + 1], x[3 * nv + 2]) / self.body_size;
        let mut g = parent_linear.transpose() * w.moments[self.rig.root].ff * parent_linear
            + DMat3::IDENTITY * root_close;
        if wt.trust != 0.0 && shift.length() > self.trust_root {
            let u = shift.normalize();
            g += DMat3::from_cols(u * u.x, u * u.y, u * u.z)
                * (root_trust / (self.body_size * self.body_size));
        }
        out[nv] = g;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::objective::tests::problem;
    use crate::retarget::objective::SourcePair;
    use crate::retarget::test_rng::Lcg;

    /// The random test problem made Gauss-Newton-exact at its `x`: every sensor rigid on its
    /// dominant joint, and every residual zero there (the source field is the target's own,
    /// the effectors' and feet's goals are where they are), except that contact pairs are a
    /// thousandth of an arm radius farther apart than their source, so the contact hinge is
    /// active. There the Hessian of every term is its Gauss-Newton matrix.
    fn zero_residual_problem(rng: &mut Lcg) -> (Problem, Vec<f64>) {
        let (mut p, x) = problem(rng);
        for s in &mut p.sensors {
            s.joints = [[s.dominant as u16; 8]; 3];
            s.weights = [[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]; 3];
        }
        let mut ws = Workspace::new(&p);
        let w = &mut ws.work[0];
        let (np, vpf) = (p.pairs.len(), p.rig.vars_per_frame());
        let (ne, nf) = (p.effectors.len(), p.feet.len());
        for f in 0..p.frames {
            p.pose_joints(f, &x[f * vpf..(f + 1) * vpf], w);
            p.pose_sensors(w);
            for (k, pair) in p.pairs.iter().enumerate() {
                let (i, j) = (pair.i as usize, pair.j as usize);
                let d = w.frames[i].transpose() * (w.positions[j] - w.positions[i]);
                let mut src = SourcePair::new(d, p.target_radius);
                if p.flags[f * np + k] & pair_flags::CONTACT != 0 {
                    src.length -= 1e-4;
                }
                p.source[f * np + k] = src;
            }
            for (e, &j) in p.effectors.iter().enumerate() {
                p.effector_rot[f * ne + e] = w.global[j].matrix3;
            }
            for (e, &j) in p.feet.iter().enumerate() {
                let at = w.global[j].translation;
                if p.foot_anchor[f * nf + e].is_some() {
                    p.foot_anchor[f * nf + e] = Some(at);
                }
                p.foot_height[f * nf + e] = at.y;
            }
        }
        (p, x)
    }

    /// With the cancel flag set the blocks are left as they were; without it every frame's
    /// are written.
    #[test]
    fn a_cancel_leaves_the_blocks_alone() {
        let mut rng = Lcg(9);
        let (p, x) = zero_residual_problem(&mut rng);
        let mut ws = Workspace::new(&p);
        let nb = p.rig.var_joints.len() + 1;
        let ancestors = common_ancestors(&p.rig.parents);
        let mark = DMat3::IDENTITY * 7.0;
        let w = Weights::default();
        let mut gn = vec![mark; p.frames * nb];
        p.gauss_newton_blocks(&w, &x, &ancestors, &mut ws, &mut gn, &AtomicBool::new(true));
        assert!(gn.iter().all(|b| *b == mark));
        p.gauss_newton_blocks(
            &w,
            &x,
            &ancestors,
            &mut ws,
            &mut gn,
            &AtomicBool::new(false),
        );
        for f in 0..p.frames {
            assert!(
                gn[f * nb..(f + 1) * nb].iter().any(|b| *b != mark),
                "frame {f}"
            );
        }
    }

    /// The worst relative difference between the Gauss-Newton diagonal and the
    /// finite-difference Hessian diagonal (each variable of each frame moved alone; no
    /// smoothness, so frames do not couple), over entries above a thousandth of the largest.
    fn worst_difference(weights: Weights) -> f64 {
        let mut rng = Lcg(3);
        let mut worst = 0.0f64;
        for _ in 0..3 {
            let (p, x) = zero_residual_problem(&mut rng);
            let mut ws = Workspace::new(&p);
            let vpf = p.rig.vars_per_frame();
            let nb = vpf / 3;
            let ancestors = common_ancestors(&p.rig.parents);
            let mut gn = vec![DMat3::ZERO; p.frames * nb];
            p.gauss_newton_blocks(
                &weights,
                &x,
                &ancestors,
                &mut ws,
                &mut gn,
                &AtomicBool::new(false),
            );
            let h = 1e-5;
            let (mut gp, mut gm) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            let mut entries = Vec::new();
            for f in 0..p.frames {
                for i in 0..vpf {
                    let k = f * vpf + i;
                    let mut xp = x.clone();
                    xp[k] += h;
                    p.evaluate(&weights, &xp, &mut gp, &mut ws);
                    xp[k] -= 2.0 * h;
                    p.evaluate(&weights, &xp, &mut gm, &mut ws);
                    let fd = (gp[k] - gm[k]) / (2.0 * h);
                    entries.push((fd, gn[f * nb + i / 3].col(i % 3)[i % 3]));
                }
            }
            let top = entries.iter().fold(0.0f64, |m, e| m.max(e.0.abs()));
            assert!(top > 0.0, "the term has no curvature on this problem");
            for (fd, g) in entries {
                if fd.abs() > 1e-3 * top {
                    worst = worst.max((g - fd).abs() / fd.abs());
                }
            }
        }
        worst
    }

    /// At zero residuals the Gauss-Newton matrix is the Hessian: the wrenches, their subtree
    /// sums, the lowest common ancestors and the change to local variables are then checked
    /// against finite differences term by term.
    #[test]
    fn at_zero_residuals_the_blocks_are_the_hessian() {
        let d = Weights::default();
        for (name, w, tolerance) in [
            (
                "closeness",
                Weights {
                    closeness: d.closeness,
                    ..Weights::NONE
                },
                1e-4,
            ),
            (
                "end effector",
                Weights {
                    end_effector: d.end_effector,
                    ..Weights::NONE
                },
                1e-4,
            ),
            (
                "foot",
                Weights {
                    foot: d.foot,
                    ..Weights::NONE
                },
                1e-4,
            ),
            (
                "dmi",
                Weights {
                    dmi: d.dmi,
                    ..Weights::NONE
                },
                1e-3,
            ),
            (
                "contact",
                Weights {
                    contact: d.contact,
                    ..Weights::NONE
                },
                1e-2,
            ),
        ] {
            let worst = worst_difference(w);
            assert!(
                worst < tolerance,
                "{name}: Gauss-Newton diagonal off by {worst:.2e}"
            );
        }
    }
}
