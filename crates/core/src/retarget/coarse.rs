//! Coarse to fine in time: solve every `step`-th frame first, then start the full solve from
//! that solution, interpolated to every frame. The coarse problem has a `step`-th of the
//! frames, so its iterations cost a `step`-th as much; it settles the slow part of the motion,
//! which is what most of the full solve's iterations go to.
//!
//! The coarse level is the same problem on fewer frames: the fine problem's sensors and pairs
//! (chosen over every frame) and its feet's plan at the kept frames.
//!
//! The smoothness term penalises second differences of the variables per frame: on a grid
//! `step` times coarser the same motion has `step²` times larger second differences, so the
//! coarse problem's smoothness weight is divided by `step⁴` to ask for the same smoothness.

use super::problem::{build_window, FootPlan, Prepared, ProblemError, RetargetSettings};
use super::scene::Scene;
use super::solver::solve;
use crate::rig::Clip;
use std::sync::atomic::AtomicBool;

/// Every `step`-th frame of `clip` (the first always; the last too), at `fps / step`.
pub fn every(clip: &Clip, step: usize) -> (Clip, Vec<usize>) {
    let frames = clip.frame_count();
    let mut picked: Vec<usize> = (0..frames).step_by(step.max(1)).collect();
    if frames > 0 && picked.last() != Some(&(frames - 1)) {
        picked.push(frames - 1);
    }
    let n = clip.joint_count;
    let mut out = clip.clone();
    out.rotations = picked
        .iter()
        .flat_map(|&f| clip.rotations[f * n..(f + 1) * n].iter().copied())
        .collect();
    out.translations = picked
        .iter()
        .flat_map(|&f| clip.translations[f * n..(f + 1) * n].iter().copied())
        .collect();
    out.fps = clip.fps / step.max(1) as f32;
    (out, picked)
}

/// A coarse level has at least this many frames: coarser, a clip is a handful of poses whose
/// solve starts the next level worse than the copy does (measured: 300 frames at step 4 took
/// 38 fine iterations from a 19-frame level under the 75-frame one, 22 from the 75-frame one
/// alone).
pub const MIN_COARSE_FRAMES: usize = 60;

/// The variables of every frame of `prepared` (`frames × vars_per_frame`), from a solve of
/// every `step`-th frame of the same problem (the same sensors and pairs, the feet's plan at
/// those frames) linearly interpolated, and the coarse iterations it took (every level); `None`
/// when the clip is too short to coarsen. The coarse solve starts from a coarser one in turn,
/// while the clip allows.
pub fn coarse_start(
    scene: &Scene,
    prepared: &Prepared,
    settings: &RetargetSettings,
    step: usize,
    cancel: &AtomicBool,
) -> Result<Option<(Vec<f64>, usize)>, ProblemError> {
    let frames = scene.copy.frame_count();
    if step < 2 || frames / step < MIN_COARSE_FRAMES || prepared.problem.frames != frames {
        return Ok(None);
    }
    let mut coarse = scene.window(0..frames);
    let (src, picked) = every(&scene.source_clip, step);
    coarse.source_clip = src;
    coarse.copy = every(&scene.copy, step).0;
    if let Some(p) = &mut coarse.performer {
        p.clip = every(&p.clip, step).0;
    }
    let mut s = settings.clone();
    s.weights.smoothness /= (step as f64).powi(4);
    let fine = &prepared.problem;
    let nf = fine.feet.len();
    let plan = FootPlan {
        feet: fine.feet.iter().map(|&t| (None, t)).collect(),
        anchor: picked
            .iter()
            .flat_map(|&f| fine.foot_anchor[f * nf..(f + 1) * nf].iter().copied())
            .collect(),
        height: picked
            .iter()
            .flat_map(|&f| fine.foot_height[f * nf..(f + 1) * nf].iter().copied())
            .collect(),
    };
    let coarse_prepared = build_window(&coarse, &s, prepared.perceived(), &plan, None)?;
    let p = &coarse_prepared.problem;
    let (x0, below) = match coarse_start(&coarse, &coarse_prepared, &s, step, cancel)? {
        Some((x, it)) if x.len() == p.variable_count() => (x, it),
        _ => (vec![0.0; p.variable_count()], 0),
    };
    let r = solve(p, &s.weights, &x0, &s.solve, cancel, |_| {});
    let vpf = p.rig.vars_per_frame();
    let mut x = vec![0.0; frames * vpf];
    let mut c = 0;
    for f in 0..frames {
        while c + 1 < picked.len() - 1 && picked[c + 1] <= f {
            c += 1;
        }
        let (a, b) = (picked[c], picked[(c + 1).min(picked.len() - 1)]);
        let t = if b > a {
            ((f - a) as f64 / (b - a) as f64).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c1 = (c + 1).min(picked.len() - 1);
        for v in 0..vpf {
            x[f * vpf + v] = (1.0 - t) * r.x[c * vpf + v] + t * r.x[c1 * vpf + v];
        }
    }
    Ok(Some((x, below + r.iterations)))
}
