//! The pair terms of one frame (METHOD.md §5: DMI consistency, contact, penetration), four
//! pairs at a time.
//!
//! Pairs come grouped by observer `i`: the observer's frame `t_i` and position `p_i` are
//! shared by its run of pairs (consecutive pairs with the same `i`; pairs out of that order
//! are still right, in shorter runs), so four of its pairs are computed side by side, one per
//! lane, from the lanes' own `p_j` and source values. The lanes are plain `[f64; 4]` arrays
//! with no branch inside a lane loop (terms are switched by 0/1 masks), which the compiler
//! turns into SIMD: four lanes an instruction where the CPU has AVX2 ([`pair_terms`] picks
//! that build at run time), else what the target has (SSE2's two on any x86-64). No fused
//! multiply-add is used, so both builds give the same bits. A group of four with no contact
//! pair, or no near pair, skips those terms' lane loops (the masks would add zeros).
//!
//! The second penetration view (`i` behind `j`'s skin) needs `t_j`, which differs per lane:
//! it is computed lane by lane, only for the near pairs it can apply to.

use super::objective::{pair_flags, FrameWork, Problem, SourcePair, Weights};
use glam::{DMat3, DVec3};

/// Pairs computed side by side.
const LANES: usize = 4;
type Lanes = [f64; LANES];

/// Each pair term's weight over the pair count and frame count, with the constants the terms
/// use (reciprocals, so a pair divides once).
#[derive(Clone, Copy, Debug)]
pub(super) struct PairScales {
    pub dmi: f64,
    pub contact: f64,
    pub penetration: f64,
    /// 1 / target arm radius (1/m).
    pub inv_radius: f64,
    /// Penetration applies to pairs nearer than this (m), and 1 / it.
    pub near: f64,
    pub inv_near: f64,
}

impl PairScales {
    /// From the problem and the weights. A zero arm radius or near distance (degenerate)
    /// gives a reciprocal of 0, not ∞: the lanes compute every term and mask it, and ∞ · 0
    /// would be NaN.
    pub fn new(p: &Problem, wt: &Weights) -> Self {
        let per_pair = 1.0 / (p.pairs.len() as f64 * p.frames as f64);
        let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
        PairScales {
            dmi: wt.dmi * per_pair,
            contact: wt.contact * per_pair,
            penetration: wt.penetration * per_pair,
            inv_radius: finite_or_zero(1.0 / p.target_radius),
            near: p.near_distance,
            inv_near: finite_or_zero(1.0 / p.near_distance),
        }
    }
}

/// The pair terms' sums over one frame's pairs, unweighted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct PairSums {
    pub dmi: f64,
    pub contact: f64,
    pub penetration: f64,
}

/// Penetration of one view `d` (observer frame, `|d| = dl < near`, `d.z < 0`, `inv_dl` = 1 /
/// `dl`, or 0 where `dl` ≤ 1e-12): `gate² (d.z / R)²` with `gate = 1 − |d| / near`, and its
/// gradient in `d`.
#[inline(always)]
pub(super) fn penetration_view(s: &PairScales, d: DVec3, dl: f64, inv_dl: f64) -> (f64, DVec3) {
    let (v, gx, gy, gz) = view(s, d.x, d.y, d.z, dl, inv_dl);
    (v, DVec3::new(gx, gy, gz))
}

/// [`penetration_view`] on scalars, so a lane loop can use it.
#[inline(always)]
fn view(s: &PairScales, dx: f64, dy: f64, dz: f64, dl: f64, inv_dl: f64) -> (f64, f64, f64, f64) {
    let gate = 1.0 - dl * s.inv_near;
    let depth = -dz * s.inv_radius;
    let value = gate * gate * depth * depth;
    let radial = inv_dl * depth * depth * 2.0 * gate * s.inv_near;
    (
        value,
        -dx * radial,
        -dy * radial,
        -2.0 * gate * gate * depth * s.inv_radius - dz * radial,
    )
}

/// The pair terms of frame `f` with the sensors posed in `w`: adds their gradients in sensor
/// positions and frames to `w`'s and returns their sums.
pub(super) fn pair_terms(p: &Problem, f: usize, s: &PairScales, w: &mut FrameWork) -> PairSums {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the function is compiled for.
        return unsafe { pair_terms_avx2(p, f, s, w) };
    }
    pair_terms_lanes(p, f, s, w)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pair_terms_avx2(p: &Problem, f: usize, s: &PairScales, w: &mut FrameWork) -> PairSums {
    pair_terms_lanes(p, f, s, w)
}

#[inline(always)]
fn pair_terms_lanes(p: &Problem, f: usize, s: &PairScales, w: &mut FrameWork) -> PairSums {
    let np = p.pairs.len();
    let source = &p.source[f * np..(f + 1) * np];
    let flags = &p.flags[f * np..(f + 1) * np];
    let mut sums = Sums::default();
    let mut start = 0;
    while start < np {
        let i = p.pairs[start].i as usize;
        let mut end = start + 1;
        while end < np && p.pairs[end].i as usize == i {
            end += 1;
        }
        let mut obs = Observer {
            t: w.frames[i],
            p_i: w.positions[i],
            acc_p: [[0.0; LANES]; 3],
            acc_t: [[[0.0; LANES]; 3]; 3],
            acc_p_view2: DVec3::ZERO,
        };
        let (run, run_src, run_flags) = (
            &p.pairs[start..end],
            &source[start..end],
            &flags[start..end],
        );
        let mut chunks = run.chunks_exact(LANES);
        let mut src_chunks = run_src.chunks_exact(LANES);
        let mut flag_chunks = run_flags.chunks_exact(LANES);
        for ((c, sc), fc) in (&mut chunks).zip(&mut src_chunks).zip(&mut flag_chunks) {
            let js: [usize; LANES] = std::array::from_fn(|l| c[l].j as usize);
            let src: [SourcePair; LANES] = std::array::from_fn(|l| sc[l]);
            let fl: [u8; LANES] = std::array::from_fn(|l| fc[l]);
            lanes(s, &mut obs, w, js, src, fl, [true; LANES], &mut sums);
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            // The last lanes repeat the run's last pair with every term off.
            let (rs, rf) = (src_chunks.remainder(), flag_chunks.remainder());
            let n = rest.len();
            let pick = |l: usize| l.min(n - 1);
            let js: [usize; LANES] = std::array::from_fn(|l| rest[pick(l)].j as usize);
            let src: [SourcePair; LANES] = std::array::from_fn(|l| rs[pick(l)]);
            let fl: [u8; LANES] = std::array::from_fn(|l| if l < n { rf[l] } else { 0 });
            let live: [bool; LANES] = std::array::from_fn(|l| l < n);
            lanes(s, &mut obs, w, js, src, fl, live, &mut sums);
        }
        let lane_sum = |a: &Lanes| a.iter().sum::<f64>();
        let col = |c: &[Lanes; 3]| DVec3::new(lane_sum(&c[0]), lane_sum(&c[1]), lane_sum(&c[2]));
        w.grad_p[i] += col(&obs.acc_p) + obs.acc_p_view2;
        w.grad_t[i] += DMat3::from_cols(col(&obs.acc_t[0]), col(&obs.acc_t[1]), col(&obs.acc_t[2]));
        start = end;
    }
    let lane_sum = |a: &Lanes| a.iter().sum::<f64>();
    PairSums {
        dmi: lane_sum(&sums.dmi),
        contact: lane_sum(&sums.contact),
        penetration: lane_sum(&sums.penetration),
    }
}

/// The pair terms' sums, per lane.
#[derive(Default)]
struct Sums {
    dmi: Lanes,
    contact: Lanes,
    penetration: Lanes,
}

/// One observer `i` and its gradient sums over its run of pairs, per lane: ∂/∂p_i and ∂/∂t_i
/// (column c, row a: Σ r_a g_c); the second penetration view's ∂/∂p_i apart.
struct Observer {
    t: DMat3,
    p_i: DVec3,
    acc_p: [Lanes; 3],
    acc_t: [[Lanes; 3]; 3],
    acc_p_view2: DVec3,
}

/// Four pairs of one observer: `j` sensors, source values and flags, and which lanes hold a
/// pair (`live`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn lanes(
    s: &PairScales,
    obs: &mut Observer,
    w: &mut FrameWork,
    js: [usize; LANES],
    src: [SourcePair; LANES],
    fl: [u8; LANES],
    live: [bool; LANES],
    sums: &mut Sums,
) {
    let t = obs.t;
    // Per lane, 1 or 0: the lane holds a pair; the source has it touching; the source has j
    // behind i's skin (no first penetration view).
    let live_m = live.map(|b| if b { 1.0 } else { 0.0 });
    let contact_m = fl.map(|f| {
        if f & pair_flags::CONTACT != 0 {
            1.0
        } else {
            0.0
        }
    });
    let first_view_m = fl.map(|f| {
        if f & pair_flags::J_BEHIND_I == 0 {
            1.0
        } else {
            0.0
        }
    });
    let (mut rx, mut ry, mut rz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let (mut ux, mut uy, mut uz, mut len) =
        ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        let r = w.positions[js[l]] - obs.p_i;
        (rx[l], ry[l], rz[l]) = (r.x, r.y, r.z);
        ux[l] = src[l].unit[0] as f64;
        uy[l] = src[l].unit[1] as f64;
        uz[l] = src[l].unit[2] as f64;
        len[l] = src[l].length as f64;
    }
    // d = tᵀ r, in the observer's frame.
    let dmi_on = if s.dmi != 0.0 { 1.0 } else { 0.0 };
    let (mut dx, mut dy, mut dz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let (mut dl, mut inv_dl) = ([0.0; LANES], [0.0; LANES]);
    let (mut gx, mut gy, mut gz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        dx[l] = t.x_axis.x * rx[l] + t.x_axis.y * ry[l] + t.x_axis.z * rz[l];
        dy[l] = t.y_axis.x * rx[l] + t.y_axis.y * ry[l] + t.y_axis.z * rz[l];
        dz[l] = t.z_axis.x * rx[l] + t.z_axis.y * ry[l] + t.z_axis.z * rz[l];
        dl[l] = (dx[l] * dx[l] + dy[l] * dy[l] + dz[l] * dz[l]).sqrt();
        inv_dl[l] = if dl[l] > 1e-12 { 1.0 / dl[l] } else { 0.0 };
    }
    // DMI consistency: 1 − cos(d_src, d_tgt), where both have a direction.
    for l in 0..LANES {
        let has_u = ux[l] * ux[l] + uy[l] * uy[l] + uz[l] * uz[l] > 0.0;
        let on = if (dl[l] > 1e-9) & has_u {
            live_m[l] * dmi_on
        } else {
            0.0
        };
        let (vx, vy, vz) = (dx[l] * inv_dl[l], dy[l] * inv_dl[l], dz[l] * inv_dl[l]);
        let cos = ux[l] * vx + uy[l] * vy + uz[l] * vz;
        let c = inv_dl[l] * s.dmi * on;
        sums.dmi[l] += (1.0 - cos) * on;
        gx[l] = -(ux[l] - vx * cos) * c;
        gy[l] = -(uy[l] - vy * cos) * c;
        gz[l] = -(uz[l] - vz * cos) * c;
    }
    // Contact: a pair touching in the source may not drift apart (|d|/R, one-sided). Most
    // groups hold no such pair, and skip it (the masked terms would add zeros).
    let any_contact = contact_m.iter().any(|&m| m != 0.0);
    if any_contact {
        for l in 0..LANES {
            let on = if dl[l] > 1e-9 { contact_m[l] } else { 0.0 };
            let e = (dl[l] * s.inv_radius - len[l]).max(0.0) * on;
            let c = inv_dl[l] * 2.0 * s.contact * e * s.inv_radius;
            sums.contact[l] += e * e;
            gx[l] += dx[l] * c;
            gy[l] += dy[l] * c;
            gz[l] += dz[l] * c;
        }
    }
    // Penetration, first view: near pairs with j behind i's skin (d.z < 0), unless the
    // source itself has it there. Most groups hold no near pair, and skip both views (the
    // masked terms would add zeros).
    let mut near = [false; LANES];
    for l in 0..LANES {
        near[l] = live[l] & (s.penetration != 0.0) & (dl[l] < s.near);
    }
    let any_near = (0..LANES).any(|l| live[l] & (dl[l] < s.near));
    if any_near {
        for l in 0..LANES {
            let on = if (dl[l] < s.near) & (dz[l] < 0.0) {
                live_m[l] * first_view_m[l]
            } else {
                0.0
            };
            let (v, vx, vy, vz) = view(s, dx[l], dy[l], dz[l], dl[l], inv_dl[l]);
            let c = s.penetration * on;
            sums.penetration[l] += v * on;
            gx[l] += vx * c;
            gy[l] += vy * c;
            gz[l] += vz * c;
        }
    }
    // d = tᵀ r: ∂/∂r = t g_d (to p_j, and minus it to p_i); ∂/∂t = r g_dᵀ.
    let (mut g_rx, mut g_ry, mut g_rz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        g_rx[l] = t.x_axis.x * gx[l] + t.y_axis.x * gy[l] + t.z_axis.x * gz[l];
        g_ry[l] = t.x_axis.y * gx[l] + t.y_axis.y * gy[l] + t.z_axis.y * gz[l];
        g_rz[l] = t.x_axis.z * gx[l] + t.y_axis.z * gy[l] + t.z_axis.z * gz[l];
        obs.acc_p[0][l] -= g_rx[l];
        obs.acc_p[1][l] -= g_ry[l];
        obs.acc_p[2][l] -= g_rz[l];
        for (c, g) in [gx[l], gy[l], gz[l]].into_iter().enumerate() {
            obs.acc_t[c][0][l] += rx[l] * g;
            obs.acc_t[c][1][l] += ry[l] * g;
            obs.acc_t[c][2][l] += rz[l] * g;
        }
    }
    for l in 0..LANES {
        w.grad_p[js[l]] += DVec3::new(g_rx[l], g_ry[l], g_rz[l]);
    }
    // Penetration, second view: i behind j's skin, seen from j, so a hand inside the belly
    // is seen from the belly.
    for l in 0..LANES {
        if !near[l] || fl[l] & pair_flags::I_BEHIND_J != 0 {
            continue;
        }
        let j = js[l];
        let tj = w.frames[j];
        let r = DVec3::new(rx[l], ry[l], rz[l]);
        let e = tj.transpose() * (-r);
        if e.z < 0.0 {
            let (v, ge) = penetration_view(s, e, dl[l], inv_dl[l]);
            sums.penetration[l] += v;
            let ge = ge * s.penetration;
            // e = t_jᵀ (p_i − p_j).
            let g_r = tj * ge;
            obs.acc_p_view2 += g_r;
            w.grad_p[j] -= g_r;
            w.grad_t[j] += DMat3::from_cols(-r * ge.x, -r * ge.y, -r * ge.z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::objective::tests::grouped_problem;
    use crate::retarget::objective::Workspace;
    use crate::retarget::test_rng::Lcg;

    /// The pair terms one pair at a time, as they were before the lanes: the reference.
    fn one_at_a_time(p: &Problem, f: usize, s: &PairScales, w: &mut FrameWork) -> PairSums {
        let np = p.pairs.len();
        let mut sums = PairSums::default();
        for (k, pair) in p.pairs.iter().enumerate() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            let (t, tj) = (w.frames[i], w.frames[j]);
            let r = w.positions[j] - w.positions[i];
            let d = t.transpose() * r;
            let dl = d.length();
            let inv = if dl > 1e-12 { 1.0 / dl } else { 0.0 };
            let (src, fl) = (p.source[f * np + k], p.flags[f * np + k]);
            let u = src.unit();
            let mut g = DVec3::ZERO;
            if dl > 1e-9 && u != DVec3::ZERO {
                let v = d * inv;
                let cos = u.dot(v);
                sums.dmi += 1.0 - cos;
                g -= (u - v * cos) * inv * s.dmi;
            }
            if fl & pair_flags::CONTACT != 0 && dl > 1e-9 {
                let e = (dl * s.inv_radius - src.length as f64).max(0.0);
                sums.contact += e * e;
                g += d * inv * (2.0 * s.contact * e * s.inv_radius);
            }
            if dl < s.near {
                if d.z < 0.0 && fl & pair_flags::J_BEHIND_I == 0 {
                    let (v, gv) = penetration_view(s, d, dl, inv);
                    sums.penetration += v;
                    g += gv * s.penetration;
                }
                let e = tj.transpose() * (-r);
                if e.z < 0.0 && fl & pair_flags::I_BEHIND_J == 0 {
                    let (v, ge) = penetration_view(s, e, dl, inv);
                    sums.penetration += v;
                    let ge = ge * s.penetration;
                    let g_r = tj * ge;
                    w.grad_p[i] += g_r;
                    w.grad_p[j] -= g_r;
                    w.grad_t[j] += DMat3::from_cols(-r * ge.x, -r * ge.y, -r * ge.z);
                }
            }
            let g_r = t * g;
            w.grad_p[j] += g_r;
            w.grad_p[i] -= g_r;
            w.grad_t[i] += DMat3::from_cols(r * g.x, r * g.y, r * g.z);
        }
        sums
    }

    /// The lanes give what one pair at a time gives, to rounding, on every frame of the
    /// grouped problem: runs of five, so every run ends in a group of one pair and three
    /// padding lanes, which must add nothing to any term.
    #[test]
    fn the_lanes_match_one_pair_at_a_time() {
        let mut rng = Lcg(7);
        let mut checked = PairSums::default();
        for _ in 0..3 {
            let (p, x) = grouped_problem(&mut rng);
            let mut w = Workspace::new(&p).work[0].clone();
            let vpf = p.rig.vars_per_frame();
            let s = PairScales::new(&p, &Weights::default());
            for f in 0..p.frames {
                p.pose_joints(f, &x[f * vpf..(f + 1) * vpf], &mut w);
                p.pose_sensors(&mut w);
                let mut a = w.clone();
                a.grad_p.fill(DVec3::ZERO);
                a.grad_t.fill(DMat3::ZERO);
                let mut b = a.clone();
                let sa = pair_terms(&p, f, &s, &mut a);
                let sb = one_at_a_time(&p, f, &s, &mut b);
                let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0);
                assert!(
                    close(sa.dmi, sb.dmi),
                    "frame {f}: dmi {sa:?} against {sb:?}"
                );
                assert!(
                    close(sa.contact, sb.contact),
                    "frame {f}: {sa:?} against {sb:?}"
                );
                assert!(
                    close(sa.penetration, sb.penetration),
                    "frame {f}: {sa:?} against {sb:?}"
                );
                for (ga, gb) in a.grad_p.iter().zip(&b.grad_p) {
                    assert!((*ga - *gb).abs().max_element() <= 1e-12, "frame {f}: ∂/∂p");
                }
                for (ga, gb) in a.grad_t.iter().zip(&b.grad_t) {
                    assert!((*ga - *gb)
                        .abs()
                        .to_cols_array()
                        .iter()
                        .all(|e| *e <= 1e-12));
                }
                checked.dmi += sb.dmi;
                checked.contact += sb.contact;
                checked.penetration += sb.penetration;
            }
        }
        assert!(checked.dmi > 0.0 && checked.contact > 0.0 && checked.penetration > 0.0);
    }

    /// The AVX2 build and the plain one give the same bits (neither fuses a multiply-add):
    /// what an evaluation calls ([`pair_terms`], the AVX2 build where the CPU has it) against
    /// the plain build, on a frame of the grouped test problem.
    #[test]
    fn both_builds_agree_to_the_bit() {
        #[cfg(target_arch = "x86_64")]
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: both sides below are the plain build");
        }
        let mut rng = Lcg(5);
        let (p, x) = grouped_problem(&mut rng);
        let mut ws = Workspace::new(&p);
        let mut g = vec![0.0; x.len()];
        // Pose the sensors through a whole evaluation: the first workspace holds frame 0.
        p.evaluate(&Weights::default(), &x, &mut g, &mut ws);
        let s = PairScales::new(&p, &Weights::default());
        let mut a = ws.work[0].clone();
        a.grad_p.fill(DVec3::ZERO);
        a.grad_t.fill(DMat3::ZERO);
        let mut b = a.clone();
        let sa = pair_terms_lanes(&p, 0, &s, &mut a);
        let sb = pair_terms(&p, 0, &s, &mut b);
        assert!(
            sa.dmi > 0.0 && sa.contact > 0.0 && sa.penetration > 0.0,
            "{sa:?}"
        );
        assert!(a.grad_p.iter().any(|g| *g != DVec3::ZERO));
        assert!(a.grad_t.iter().any(|g| *g != DMat3::ZERO));
        assert_eq!(sa, sb);
        assert_eq!(a.grad_p, b.grad_p);
        assert_eq!(a.grad_t, b.grad_t);
    }
}
