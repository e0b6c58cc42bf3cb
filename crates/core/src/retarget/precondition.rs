//! The solver's preconditioner: an approximation `M` of the objective's Hessian whose inverse
//! L-BFGS starts every step from, in place of a multiple of the identity.
//!
//! `M` keeps, for each variable joint (and the root shift), its 3 × 3 Gauss-Newton block at
//! every frame ([`super::gauss_newton`]) and the smoothness term exactly: smoothness couples a
//! variable to itself two frames either side, so each joint's system over the clip is banded
//! (`3 · frames` unknowns, half bandwidth 8) and is solved by a banded Cholesky factorisation
//! in `O(frames)`. Couplings between different joints of one frame are left out.

use super::gauss_newton::common_ancestors;
use super::objective::{Problem, Weights, Workspace};
use glam::DMat3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Half bandwidth of a joint's system: 3 components × 2 frames, plus the 2 components of the
/// same frame's block.
const BAND: usize = 8;

/// The factorised preconditioner of one problem; [`Preconditioner::update`] refactorises it
/// at new variables. Buffers are allocated once.
pub struct Preconditioner {
    frames: usize,
    /// Blocks per frame: variable joints, then the root shift.
    blocks: usize,
    /// Smoothness weight per block's variables (the objective's scale, before the factor 2).
    smooth: Vec<f64>,
    ancestors: Vec<u16>,
    /// Gauss-Newton blocks, `frame * blocks + b`.
    gn: Vec<DMat3>,
    /// Per block, the lower band of its Cholesky factor, `row * (BAND + 1) + (row − column)`.
    factors: Vec<Vec<f64>>,
    /// Per block, one right-hand side (the block's variables over the clip).
    rhs: Vec<Vec<f64>>,
}

impl Preconditioner {
    /// The preconditioner of `problem` with `weights`, factorised at `x`.
    pub fn new(
        problem: &Problem,
        weights: &Weights,
        x: &[f64],
        ws: &mut Workspace,
        cancel: &AtomicBool,
    ) -> Self {
        let frames = problem.frames;
        let nv = problem.rig.var_joints.len();
        let blocks = nv + 1;
        let fr = frames as f64;
        let smooth = (0..blocks)
            .map(|b| {
                if b < nv {
                    weights.smoothness / (nv.max(1) as f64 * fr)
                } else {
                    weights.smoothness / (fr * problem.body_size * problem.body_size)
                }
            })
            .collect();
        let n = 3 * frames;
        let mut p = Preconditioner {
            frames,
            blocks,
            smooth,
            ancestors: common_ancestors(&problem.rig.parents),
            gn: vec![DMat3::ZERO; frames * blocks],
            factors: vec![vec![0.0; n * (BAND + 1)]; blocks],
            rhs: vec![vec![0.0; n]; blocks],
        };
        p.update(problem, weights, x, ws, cancel);
        p
    }

    /// Recompute the Gauss-Newton blocks at `x` and refactorise. A cancel stops it within one
    /// frame's blocks, and leaves the factors as they were.
    pub fn update(
        &mut self,
        problem: &Problem,
        weights: &Weights,
        x: &[f64],
        ws: &mut Workspace,
        cancel: &AtomicBool,
    ) {
        problem.gauss_newton_blocks(weights, x, &self.ancestors, ws, &mut self.gn, cancel);
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let (frames, blocks) = (self.frames, self.blocks);
        let gn = &self.gn;
        let smooth = &self.smooth;
        self.factors
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, l)| factor(l, frames, |f| gn[f * blocks + b], 2.0 * smooth[b]));
    }

    /// `q ← M⁻¹ q` for a vector over every frame's variables.
    pub fn apply(&mut self, q: &mut [f64]) {
        let (frames, blocks) = (self.frames, self.blocks);
        let vpf = 3 * blocks;
        for (b, (l, r)) in self.factors.iter().zip(self.rhs.iter_mut()).enumerate() {
            for f in 0..frames {
                r[3 * f..3 * f + 3].copy_from_slice(&q[f * vpf + 3 * b..f * vpf + 3 * b + 3]);
            }
            solve(l, r);
            for f in 0..frames {
                q[f * vpf + 3 * b..f * vpf + 3 * b + 3].copy_from_slice(&r[3 * f..3 * f + 3]);
            }
        }
    }
}

/// Cholesky factor (lower band) of one block's system over `frames` frames: its Gauss-Newton
/// blocks plus `smooth · D₂ᵀ D₂ ⊗ I₃` (`D₂` the second difference over frames).
fn factor(l: &mut [f64], frames: usize, block: impl Fn(usize) -> DMat3, smooth: f64) {
    let n = 3 * frames;
    let w = BAND + 1;
    l.fill(0.0);
    // The matrix's lower band.
    for f in 0..frames {
        let g = block(f);
        for a in 0..3 {
            for c in 0..=a {
                l[(3 * f + a) * w + (a - c)] = 0.5 * (g.col(c)[a] + g.col(a)[c]);
            }
        }
    }
    if frames >= 3 && smooth > 0.0 {
        for m in 1..frames - 1 {
            let c = [(m - 1, 1.0), (m, -2.0), (m + 1, 1.0)];
            for &(fa, ca) in &c {
                for &(fb, cb) in &c {
                    if fb <= fa {
                        for a in 0..3 {
                            l[(3 * fa + a) * w + 3 * (fa - fb)] += smooth * ca * cb;
                        }
                    }
                }
            }
        }
    }
    // A ridge a millionth of the largest diagonal keeps it definite when a joint moves
    // nothing.
    let top = (0..n).fold(0.0f64, |m, i| m.max(l[i * w]));
    let ridge = 1e-6 * top.max(1e-300);
    for i in 0..n {
        l[i * w] += ridge;
    }
    for i in 0..n {
        let lo = i.saturating_sub(BAND);
        for k in lo..=i {
            let mut s = l[i * w + (i - k)];
            for m in lo.max(k.saturating_sub(BAND))..k {
                s -= l[i * w + (i - m)] * l[k * w + (k - m)];
            }
            if k == i {
                l[i * w] = s.max(ridge).sqrt();
            } else {
                l[i * w + (i - k)] = s / l[k * w];
            }
        }
    }
}

/// Solve `L Lᵀ y = r` in place with the banded factor `l`.
fn solve(l: &[f64], r: &mut [f64]) {
    let n = r.len();
    let w = BAND + 1;
    for i in 0..n {
        let mut s = r[i];
        for k in i.saturating_sub(BAND)..i {
            s -= l[i * w + (i - k)] * r[k];
        }
        r[i] = s / l[i * w];
    }
    for i in (0..n).rev() {
        let mut s = r[i];
        for k in i + 1..(i + BAND + 1).min(n) {
            s -= l[k * w + (k - i)] * r[k];
        }
        r[i] = s / l[i * w];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::test_rng::Lcg;

    /// The banded factor solves the dense system it stands for.
    #[test]
    fn the_banded_solve_inverts_blocks_plus_smoothness() {
        let mut rng = Lcg(5);
        let frames = 7;
        let blocks: Vec<DMat3> = (0..frames)
            .map(|_| {
                let a = DMat3::from_cols(rng.vec(), rng.vec(), rng.vec());
                a * a.transpose() + DMat3::IDENTITY * 0.1
            })
            .collect();
        let smooth = 0.7;
        let n = 3 * frames;
        let mut dense = vec![0.0; n * n];
        for (f, g) in blocks.iter().enumerate() {
            for a in 0..3 {
                for c in 0..3 {
                    dense[(3 * f + a) * n + 3 * f + c] = g.col(c)[a];
                }
            }
        }
        for m in 1..frames - 1 {
            let c = [(m - 1, 1.0), (m, -2.0), (m + 1, 1.0)];
            for &(fa, ca) in &c {
                for &(fb, cb) in &c {
                    for a in 0..3 {
                        dense[(3 * fa + a) * n + 3 * fb + a] += smooth * ca * cb;
                    }
                }
            }
        }
        let mut l = vec![0.0; n * (BAND + 1)];
        factor(&mut l, frames, |f| blocks[f], smooth);
        let y: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        let mut r: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|k| dense[i * n + k] * y[k]).sum())
            .collect();
        solve(&l, &mut r);
        for (a, b) in r.iter().zip(&y) {
            // The ridge (1e-6 of the top diagonal) moves the answer by about as much.
            assert!((a - b).abs() < 1e-4 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
}
