//! Differentiable forward kinematics for the solver, in f64.
//!
//! Variables per frame (METHOD.md §5): a rotation vector `δ_v` (radians, in the joint's own
//! frame) for each variable joint, applied after the copy's local rotation
//! (`L_j = L_copy_j · exp(δ_v)`), and a translation change `Δ` (metres, in the hips' parent
//! frame) added to the hips' local translation.
//!
//! Gradients flow back through "joint wrenches": every term reports, per joint `k`, the
//! force `F_k = Σ ∂L/∂p` over points it carries and the torque `T_k = Σ p × ∂L/∂p + Σ c × ∂L/∂c`
//! about the world origin (points `p`, frame vectors `c`). Rotating joint `j` by a small world
//! rotation `ω` about its position `x_j` moves everything in its subtree rigidly, so
//! `∂L/∂ω_j = Σ_{k ∈ subtree(j)} (T_k − x_j × F_k)`, and subtree sums cost O(joints).

use glam::{DAffine3, DMat3, DQuat, DVec3};

/// The skeleton as the solver sees it.
#[derive(Clone, Debug)]
pub struct Rig {
    /// Parent of each joint; parents come first.
    pub parents: Vec<Option<usize>>,
    /// Rest scale of each joint (uniform scales keep the gradients exact).
    pub scale: Vec<DVec3>,
    /// World at bind to joint space.
    pub inverse_bind: Vec<DAffine3>,
    /// The joints that carry a rotation variable, in order; `var_of[j]` is the inverse.
    pub var_joints: Vec<usize>,
    pub var_of: Vec<Option<usize>>,
    /// The joint whose local translation carries `Δ` (the hips).
    pub root: usize,
}

impl Rig {
    pub fn joint_count(&self) -> usize {
        self.parents.len()
    }

    /// Bytes the rig holds on the heap.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.parents[..])
            + size_of_val(&self.scale[..])
            + size_of_val(&self.inverse_bind[..])
            + size_of_val(&self.var_joints[..])
            + size_of_val(&self.var_of[..])
    }

    /// Numbers per frame: 3 per variable joint, then 3 for `Δ`.
    pub fn vars_per_frame(&self) -> usize {
        3 * self.var_joints.len() + 3
    }

    pub fn new(
        parents: Vec<Option<usize>>,
        scale: Vec<DVec3>,
        inverse_bind: Vec<DAffine3>,
        var_joints: Vec<usize>,
        root: usize,
    ) -> Rig {
        let mut var_of = vec![None; parents.len()];
        for (v, &j) in var_joints.iter().enumerate() {
            var_of[j] = Some(v);
        }
        Rig {
            parents,
            scale,
            inverse_bind,
            var_joints,
            var_of,
            root,
        }
    }
}

/// Rotation for a rotation vector (radians).
#[inline]
pub fn exp_rotation(v: DVec3) -> DQuat {
    DQuat::from_scaled_axis(v)
}

/// The right Jacobian of the rotation exponential: `exp(φ + ε) ≈ exp(φ) · exp(J_r(φ) ε)`.
pub fn right_jacobian(phi: DVec3) -> DMat3 {
    let t2 = phi.length_squared();
    let k = skew(phi);
    let (a, b) = if t2 < 1e-8 {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let t = t2.sqrt();
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    DMat3::IDENTITY - k * a + k * k * b
}

/// The matrix of `v × ·`.
pub fn skew(v: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, v.z, -v.y),
        DVec3::new(-v.z, 0.0, v.x),
        DVec3::new(v.y, -v.x, 0.0),
    )
}

/// Global transforms of one frame: the copy's local rotations and translations with the
/// variables `x` (this frame's slice, `vars_per_frame` long) applied.
pub fn forward(
    rig: &Rig,
    copy_rot: &[DQuat],
    copy_trans: &[DVec3],
    x: &[f64],
    global: &mut [DAffine3],
) {
    for j in 0..rig.joint_count() {
        let mut r = copy_rot[j];
        if let Some(v) = rig.var_of[j] {
            r *= exp_rotation(DVec3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]));
        }
        let mut t = copy_trans[j];
        if j == rig.root {
            let o = 3 * rig.var_joints.len();
            t += DVec3::new(x[o], x[o + 1], x[o + 2]);
        }
        let local = DAffine3::from_scale_rotation_translation(rig.scale[j], r, t);
        global[j] = match rig.parents[j] {
            Some(p) => global[p] * local,
            None => local,
        };
    }
}

/// Per-joint force and torque (about the world origin) that the terms accumulate.
#[derive(Clone, Debug, Default)]
pub struct Wrenches {
    pub force: Vec<DVec3>,
    pub torque: Vec<DVec3>,
}

impl Wrenches {
    pub fn new(joints: usize) -> Self {
        Wrenches {
            force: vec![DVec3::ZERO; joints],
            torque: vec![DVec3::ZERO; joints],
        }
    }

    pub fn clear(&mut self) {
        self.force.fill(DVec3::ZERO);
        self.torque.fill(DVec3::ZERO);
    }

    /// A point `p` (world) carried rigidly by joint `k` with weight `w`, and `∂L/∂p = g`.
    #[inline]
    pub fn add_point(&mut self, k: usize, w: f64, p: DVec3, g: DVec3) {
        self.force[k] += g * w;
        self.torque[k] += p.cross(g) * w;
    }

    /// A direction `c` (world) rotated by joint `k`, and `∂L/∂c = g`.
    #[inline]
    pub fn add_vector(&mut self, k: usize, c: DVec3, g: DVec3) {
        self.torque[k] += c.cross(g);
    }
}

/// Turn this frame's wrenches into the gradient over this frame's variables (`grad`, added
/// to). `wrenches` is consumed as scratch (it holds subtree sums afterwards).
pub fn backward(
    rig: &Rig,
    global: &[DAffine3],
    x: &[f64],
    wrenches: &mut Wrenches,
    grad: &mut [f64],
) {
    let n = rig.joint_count();
    for j in (0..n).rev() {
        if let Some(p) = rig.parents[j] {
            let (f, t) = (wrenches.force[j], wrenches.torque[j]);
            wrenches.force[p] += f;
            wrenches.torque[p] += t;
        }
    }
    for (v, &j) in rig.var_joints.iter().enumerate() {
        let xj = global[j].translation;
        let d_omega = wrenches.torque[j] - xj.cross(wrenches.force[j]);
        // The joint frame's rotation (uniform scale divided out).
        let m = global[j].matrix3;
        let s = m.x_axis.length();
        let r = m * (1.0 / s);
        let phi = DVec3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        let g = right_jacobian(phi).transpose() * (r.transpose() * d_omega);
        grad[3 * v] += g.x;
        grad[3 * v + 1] += g.y;
        grad[3 * v + 2] += g.z;
    }
    let parent_linear = match rig.parents[rig.root] {
        Some(p) => global[p].matrix3,
        None => DMat3::IDENTITY,
    };
    let g = parent_linear.transpose() * wrenches.force[rig.root];
    let o = 3 * rig.var_joints.len();
    grad[o] += g.x;
    grad[o + 1] += g.y;
    grad[o + 2] += g.z;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::test_rng::Lcg;

    /// A branching 7-joint rig with random rests; variables on all but joint 4.
    fn problem(rng: &mut Lcg) -> (Rig, Vec<DQuat>, Vec<DVec3>, Vec<f64>) {
        let parents = vec![None, Some(0), Some(1), Some(1), Some(3), Some(0), Some(5)];
        let n = parents.len();
        let rig = Rig::new(
            parents,
            vec![DVec3::ONE; n],
            (0..n)
                .map(|_| DAffine3::from_rotation_translation(exp_rotation(rng.vec()), rng.vec()))
                .collect(),
            vec![0, 1, 2, 3, 5, 6],
            1,
        );
        let rot = (0..n).map(|_| exp_rotation(rng.vec() * 1.5)).collect();
        let trans = (0..n).map(|_| rng.vec() * 0.5).collect();
        let x = (0..rig.vars_per_frame())
            .map(|_| rng.next() * 0.8)
            .collect();
        (rig, rot, trans, x)
    }

    /// A loss on joint positions, one skinned point and joint axes, with its wrenches.
    fn loss(rig: &Rig, g: &[DAffine3], w: Option<&mut Wrenches>) -> f64 {
        let target = DVec3::new(0.3, -0.2, 0.5);
        let mut l = 0.0;
        let mut wr = w;
        for k in 0..rig.joint_count() {
            let x = g[k].translation;
            let d = x - target * k as f64;
            l += d.length_squared();
            if let Some(w) = wr.as_deref_mut() {
                w.add_point(k, 1.0, x, 2.0 * d);
            }
            // The joint's z axis against a fixed direction.
            let c = g[k].matrix3.z_axis;
            l += c.dot(DVec3::new(1.0, 2.0, -0.5));
            if let Some(w) = wr.as_deref_mut() {
                w.add_vector(k, c, DVec3::new(1.0, 2.0, -0.5));
            }
        }
        // A point skinned to joints 2 and 4: p = Σ w_k G_k IBM_k v.
        let v = DVec3::new(0.1, 0.7, -0.3);
        let mut p = DVec3::ZERO;
        let infl = [(2usize, 0.6), (4usize, 0.4)];
        let parts: Vec<DVec3> = infl
            .iter()
            .map(|(k, _)| (g[*k] * rig.inverse_bind[*k]).transform_point3(v))
            .collect();
        for ((_, wk), q) in infl.iter().zip(&parts) {
            p += *q * *wk;
        }
        let d = p - DVec3::new(1.0, 1.0, 1.0);
        l += d.length_squared() * d.length_squared();
        if let Some(w) = wr {
            let gp = 4.0 * d.length_squared() * d;
            for ((k, wk), q) in infl.iter().zip(&parts) {
                w.add_point(*k, *wk, *q, gp);
            }
        }
        l
    }

    #[test]
    fn gradient_matches_central_differences() {
        let mut rng = Lcg(7);
        for _ in 0..5 {
            let (rig, rot, trans, x) = problem(&mut rng);
            let n = rig.joint_count();
            let mut g = vec![DAffine3::IDENTITY; n];
            forward(&rig, &rot, &trans, &x, &mut g);
            let mut w = Wrenches::new(n);
            loss(&rig, &g, Some(&mut w));
            let mut grad = vec![0.0; x.len()];
            backward(&rig, &g, &x, &mut w, &mut grad);
            let h = 1e-6;
            for i in 0..x.len() {
                let mut xp = x.clone();
                xp[i] += h;
                forward(&rig, &rot, &trans, &xp, &mut g);
                let lp = loss(&rig, &g, None);
                xp[i] -= 2.0 * h;
                forward(&rig, &rot, &trans, &xp, &mut g);
                let lm = loss(&rig, &g, None);
                let fd = (lp - lm) / (2.0 * h);
                let err = (fd - grad[i]).abs() / fd.abs().max(grad[i].abs()).max(1e-3);
                assert!(
                    err < 1e-5,
                    "variable {i}: analytic {} vs numeric {fd} (rel {err})",
                    grad[i]
                );
            }
        }
    }

    #[test]
    fn right_jacobian_is_the_derivative_of_exp() {
        let mut rng = Lcg(3);
        for scale in [1e-6, 0.3, 2.5] {
            let phi = rng.vec().normalize() * scale;
            let eps = rng.vec() * 1e-7;
            let a = exp_rotation(phi + eps);
            let b = exp_rotation(phi) * exp_rotation(right_jacobian(phi) * eps);
            let d = a.inverse() * b;
            let angle = 2.0 * DVec3::new(d.x, d.y, d.z).length().asin();
            // A wrong Jacobian is off by about |φ|·|ε| ≈ 1e-7 rad.
            assert!(angle < 1e-12, "{scale}: {angle}");
            let wrong = exp_rotation(phi) * exp_rotation(eps);
            let dw = a.inverse() * wrong;
            if scale > 0.1 {
                assert!(2.0 * DVec3::new(dw.x, dw.y, dw.z).length().asin() > 1e-9);
            }
        }
    }
}
