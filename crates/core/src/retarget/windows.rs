//! Long takes solved in overlapping windows of frames, so that memory is bounded by the
//! window and not by the clip, and the windows run on all cores.
//!
//! Smoothness couples neighbouring frames only, so a window of a few seconds is a problem of
//! its own. What spans the whole clip is decided once, over the whole clip, and shared by every
//! window: the sensors, the pairs (chosen over the whole source motion, posed a chunk at a
//! time: [`perceive_streamed`]) and the feet's plan ([`FootPlan`]: a plant that crosses a
//! seam keeps one anchor). Each window then builds its own problem and solves it.
//!
//! Neighbouring windows share [`WindowSettings::overlap`] frames. Across them the solution
//! (rotation-vector changes from the copy, and the root's shift) is cross-faded with a
//! smoothstep weight, so the joined solve has no step and no kink at a seam. Every frame's
//! contacts given up come from the one window that owns it: the first half of an overlap
//! belongs to the earlier window.
//!
//! The joined clip is then checked against the copy once, as a whole clip is
//! ([`super::do_no_harm::check_input`], measured a chunk of frames at a time): the rule bounds
//! the clip's measures, and a window checked on its own would take back gains that the clip as
//! a whole can afford.
//!
//! Memory: at most [`in_flight`] windows are built at a time; the whole clip holds only its
//! clips, the solution's variables and per-frame measures.

use super::do_no_harm::{check_input, CheckInput, HarmReport};
use super::job::Job;
use super::lbfgs::Stop;
use super::objective::TermValues;
use super::problem::{
    build_window, perceive_streamed, solver_rigs, FootPlan, Perceived, ProblemError,
    RetargetSettings,
};
use super::reach::GivenUp;
use super::run::{measure_perceived, Report, Solved};
use super::scene::Scene;
use super::solver::{solve, SolveResult};
use crate::perception::measures::penetration::{ArmParts, PenetrationSettings};
use crate::rig::Clip;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// When and how a clip is solved in windows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindowSettings {
    /// Clips of more frames than this are solved in windows; shorter ones whole (0: always
    /// in windows).
    pub whole_up_to: usize,
    /// Frames per window, overlaps included.
    pub frames: usize,
    /// Frames neighbouring windows share (cross-faded).
    pub overlap: usize,
}

impl Default for WindowSettings {
    fn default() -> Self {
        WindowSettings {
            whole_up_to: 2400,
            frames: 240,
            overlap: 48,
        }
    }
}

impl WindowSettings {
    /// Whether a clip of `frames` frames is solved in windows.
    pub fn applies(&self, frames: usize) -> bool {
        frames > self.whole_up_to && frames > self.frames
    }

    /// The windows of a clip of `frames` frames: as few as cover it with windows of at most
    /// [`WindowSettings::frames`] frames, each sharing at least
    /// [`WindowSettings::overlap`] with the next, spread evenly. One window when it fits.
    pub fn layout(&self, frames: usize) -> Vec<Range<usize>> {
        let w = self.frames.max(2);
        let o = self.overlap.min(w / 2);
        if frames <= w {
            return std::iter::once(0..frames).collect();
        }
        let step = w - o;
        let count = (frames - o).div_ceil(step);
        // Starts spread evenly over [0, frames − w].
        (0..count)
            .map(|k| {
                let start = if count == 1 {
                    0
                } else {
                    (k * (frames - w) + (count - 1) / 2) / (count - 1)
                };
                start..start + w
            })
            .collect()
    }
}

/// Windows solved at once: one per thread, and no more than keep the pair-frames in memory
/// within [`crate::limits::PAIR_FRAMES`] (`pairs` per frame, `window` frames each).
pub fn in_flight(pairs: usize, window: usize) -> usize {
    let fit = crate::limits::PAIR_FRAMES / pairs.saturating_mul(window).max(1);
    rayon::current_num_threads().min(fit).max(1)
}

/// Each window's weight on its own frames (`window.len()` values): 1 inside, a smoothstep
/// ramp across the frames shared with the window before and after. Where the layout spreads
/// windows so that three share a frame the weights do not sum to 1: the join divides by their
/// sum.
fn blend_weights(windows: &[Range<usize>], k: usize) -> Vec<f64> {
    let w = &windows[k];
    let smooth = |t: f64| {
        let t = t.clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    (w.start..w.end)
        .map(|f| {
            let mut weight = 1.0;
            if k > 0 && f < windows[k - 1].end {
                let (a, b) = (w.start, windows[k - 1].end);
                weight *= smooth(((f - a) as f64 + 0.5) / (b - a) as f64);
            }
            if k + 1 < windows.len() && f >= windows[k + 1].start {
                let (a, b) = (windows[k + 1].start, w.end);
                weight *= 1.0 - smooth(((f - a) as f64 + 0.5) / (b - a) as f64);
            }
            weight
        })
        .collect()
}

/// The frames of window `k` that it owns (window-relative): from the middle of the overlap
/// with the window before to the middle of the overlap with the next.
fn own_frames(windows: &[Range<usize>], k: usize) -> Range<usize> {
    let w = &windows[k];
    let start = if k == 0 {
        w.start
    } else {
        (w.start + windows[k - 1].end).div_ceil(2)
    };
    let end = if k + 1 == windows.len() {
        w.end
    } else {
        (windows[k + 1].start + w.end).div_ceil(2)
    };
    start - w.start..end - w.start
}

/// What a long solve reports as it goes.
#[derive(Clone, Debug)]
pub enum WindowEvent {
    /// Perception over the whole clip is done: the solve starts, in `windows` windows.
    Started { windows: usize, frames: usize },
    /// A window has been solved: its clip frames, the ones it owns (no other window's), its
    /// variables (its frames × the variables per frame; not yet checked: the joined clip is
    /// checked once every window has landed), and how far the whole solve has come.
    Landed {
        index: usize,
        frames: Range<usize>,
        owns: Range<usize>,
        x: Vec<f64>,
        done: usize,
        windows: usize,
        elapsed_s: f64,
    },
}

/// One window's outcome.
struct WindowResult {
    x: Vec<f64>,
    result: SolveResult,
    given_up: GivenUp,
}

/// A long take's solve: the clip, the optimiser's result over the windows (iterations summed;
/// objective values weighted by the frames each window owns), the report of the one check of
/// the joined clip, and the contacts given up.
pub struct WindowedSolve {
    pub solved: Solved,
    pub given_up: GivenUp,
    pub perceived: Perceived,
    pub windows: Vec<Range<usize>>,
}

/// Solve `scene` window by window ([`WindowSettings::layout`] of `settings.windows`), at most
/// [`in_flight`] windows at a time; `on_event` sees every window as it lands. `cancel` stops
/// within one objective evaluation of every running window (or one chunk of the pair
/// selection, which then answers [`ProblemError::Cancelled`]); windows that had not landed are
/// left as the copy.
pub fn solve_windows(
    scene: &Scene,
    settings: &RetargetSettings,
    cancel: &AtomicBool,
    on_event: impl FnMut(WindowEvent),
) -> Result<WindowedSolve, ProblemError> {
    let frames = scene.copy.frame_count();
    if scene.source_clip.frame_count() != frames {
        return Err(ProblemError::Lengths {
            source_frames: scene.source_clip.frame_count(),
            copy_frames: frames,
        });
    }
    let perceived = perceive_streamed(scene, settings, settings.windows.frames, cancel)?;
    solve_windows_with(scene, settings, perceived, cancel, on_event)
}

/// [`solve_windows`] with the sensors and pairs already chosen ([`perceive_streamed`] with the
/// same settings): the editor has them from showing the scene.
pub fn solve_windows_with(
    scene: &Scene,
    settings: &RetargetSettings,
    perceived: Perceived,
    cancel: &AtomicBool,
    mut on_event: impl FnMut(WindowEvent),
) -> Result<WindowedSolve, ProblemError> {
    let start = Instant::now();
    let frames = scene.copy.frame_count();
    if scene.source_clip.frame_count() != frames {
        return Err(ProblemError::Lengths {
            source_frames: scene.source_clip.frame_count(),
            copy_frames: frames,
        });
    }
    let windows = settings.windows.layout(frames);
    let (src_rig, rig) = solver_rigs(scene)?;
    let plan = FootPlan::of(scene, &src_rig, &rig, settings);
    let parts = ArmParts::new(
        &scene.target,
        &scene.target_map,
        &PenetrationSettings::default(),
    );
    let vpf = rig.vars_per_frame();
    on_event(WindowEvent::Started {
        windows: windows.len(),
        frames,
    });
    let mut x = vec![0.0; frames * vpf];
    let mut weight = vec![0.0f64; frames];
    let mut result = SolveResult {
        x: Vec::new(),
        iterations: 0,
        coarse_iterations: 0,
        seconds: 0.0,
        stop: Stop::Converged,
        initial: 0.0,
        total: 0.0,
        terms: TermValues::default(),
    };
    let mut given_up = GivenUp::default();
    let mut done = 0;
    let solve_one = |k: usize| -> Result<Option<WindowResult>, ProblemError> {
        if cancel.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let range = windows[k].clone();
        let sub = scene.window(range.clone());
        let prepared = build_window(
            &sub,
            settings,
            perceived.clone(),
            &plan.window(range.clone()),
            None,
        )?;
        let (x0, coarse_iterations) = super::run::start_of(&sub, &prepared, settings, cancel);
        let mut r = solve(
            &prepared.problem,
            &settings.weights,
            &x0,
            &settings.solve,
            cancel,
            |_| {},
        );
        r.coarse_iterations = coarse_iterations;
        // Cancelled mid-solve: the window is left as the copy.
        if cancel.load(Ordering::Relaxed) {
            return Ok(None);
        }
        Ok(Some(WindowResult {
            x: std::mem::take(&mut r.x),
            result: r,
            given_up: prepared.given_up.clone(),
        }))
    };
    let batch_size = in_flight(perceived.pairs.len(), settings.windows.frames);
    for batch in (0..windows.len()).collect::<Vec<_>>().chunks(batch_size) {
        let results: Vec<Result<Option<WindowResult>, ProblemError>> =
            batch.par_iter().map(|&k| solve_one(k)).collect();
        for (&k, r) in batch.iter().zip(results) {
            let Some(w) = r? else { continue };
            let range = windows[k].clone();
            let blend = blend_weights(&windows, k);
            for (i, f) in range.clone().enumerate() {
                let b = blend[i];
                weight[f] += b;
                for v in 0..vpf {
                    x[f * vpf + v] += b * w.x[i * vpf + v];
                }
            }
            let own = own_frames(&windows, k);
            given_up.join(&w.given_up, range.start, own.clone());
            result.iterations += w.result.iterations;
            result.coarse_iterations += w.result.coarse_iterations;
            // Each window's objective is a mean over its frames: weighted by the frames it
            // owns, the sum is the clip's mean.
            let share = own.len() as f64 / frames as f64;
            result.initial += share * w.result.initial;
            result.total += share * w.result.total;
            for t in super::objective::Term::ALL {
                result.terms[t] += share * w.result.terms[t];
            }
            result.stop = worse_stop(result.stop, w.result.stop);
            done += 1;
            on_event(WindowEvent::Landed {
                index: k,
                owns: range.start + own.start..range.start + own.end,
                frames: range,
                x: w.x,
                done,
                windows: windows.len(),
                elapsed_s: start.elapsed().as_secs_f64(),
            });
        }
    }
    if cancel.load(Ordering::Relaxed) {
        result.stop = Stop::Cancelled;
    }
    // Frames whose windows never ran (cancelled) keep the copy; elsewhere the blend weights
    // sum to 1 (normalised all the same, against rounding).
    for f in 0..frames {
        if weight[f] > 0.0 {
            for v in &mut x[f * vpf..(f + 1) * vpf] {
                *v /= weight[f];
            }
        }
    }
    // One check over the joined clip, as the whole solve has: each window checked against its
    // own copy would take back what the clip as a whole can afford (the clip's measures are
    // what the rule bounds). A cancelled solve is not checked: the check takes seconds.
    let (x, harm) = if result.stop == Stop::Cancelled {
        let harm = HarmReport {
            // Landed frames keep the solve, unchecked; the rest are the copy.
            weight: weight
                .iter()
                .map(|&w| if w > 0.0 { 1.0 } else { 0.0 })
                .collect(),
            ..HarmReport::default()
        };
        (x, harm)
    } else {
        let input = CheckInput {
            rig: &rig,
            seen: perceived.seen(),
            source_posed: None,
            cancel: Some(cancel),
        };
        check_input(scene, input, &parts, &x, &settings.do_no_harm)
    };
    // Cancelled during the check: the joined solve, unchecked.
    if cancel.load(Ordering::Relaxed) {
        result.stop = Stop::Cancelled;
    }
    result.seconds = start.elapsed().as_secs_f64();
    let clip = super::problem::apply_rig_solution(&rig, &scene.copy, &x);
    result.x = x;
    Ok(WindowedSolve {
        solved: Solved { clip, result, harm },
        given_up,
        perceived,
        windows,
    })
}

/// What a [`WindowsJob`] reports: each window's event, then the joined, checked solve.
pub enum WindowProgress {
    Event(WindowEvent),
    Done(Box<Result<WindowedSolve, ProblemError>>),
}

/// A long take's windowed solve on a thread of its own (the editor's): [`WindowProgress`]
/// events, the last one `Done`. A cancel ends the running windows within one objective
/// evaluation, starts no other, and leaves the joined clip unchecked (a check under way stops
/// at its next round).
pub type WindowsJob = Job<WindowProgress>;

impl Job<WindowProgress> {
    /// Start [`solve_windows_with`] on `scene` with `perceived`; returns at once.
    pub fn start(
        scene: Arc<Scene>,
        settings: RetargetSettings,
        perceived: Perceived,
    ) -> std::io::Result<WindowsJob> {
        Job::spawn("tangent-windows", move |flag, tx| {
            let r = solve_windows_with(&scene, &settings, perceived, flag, |e| {
                let _ = tx.send(WindowProgress::Event(e));
            });
            let _ = tx.send(WindowProgress::Done(Box::new(r)));
        })
    }
}

/// Of two windows' stops, the one to report for the clip: cancelled, then stopped at the
/// cap, then a failed line search, then converged.
fn worse_stop(a: Stop, b: Stop) -> Stop {
    let rank = |s: Stop| match s {
        Stop::Cancelled => 4,
        Stop::MaxIterations => 3,
        Stop::LineSearchFailed => 2,
        Stop::SmallGradient => 1,
        Stop::Converged => 0,
    };
    if rank(b) > rank(a) {
        b
    } else {
        a
    }
}

/// The whole job on a long take: solve in windows, then measure source, copy and solution over
/// the whole clip in bounded memory. Returns the solved clip and the report.
pub fn retarget_windows(
    scene: &Scene,
    settings: &RetargetSettings,
    cancel: &AtomicBool,
    on_event: impl FnMut(WindowEvent),
) -> Result<(Clip, Report), ProblemError> {
    let w = solve_windows(scene, settings, cancel, on_event)?;
    let (report, clip) = report_windows(scene, w);
    Ok((clip, report))
}

/// The report of a windowed solve: source, copy and solution measured over the whole clip, in
/// bounded memory; and the solved clip.
pub fn report_windows(scene: &Scene, w: WindowedSolve) -> (Report, Clip) {
    let [source_parts, target_parts] = super::run::arm_parts(scene);
    let mut report = measure_perceived(
        scene,
        w.perceived.seen(),
        None,
        &w.given_up,
        [&source_parts, &target_parts],
        Some(&w.solved.clip),
    );
    report.notes.push(format!(
        "solved in {} windows of {} frames",
        w.windows.len(),
        w.windows.first().map_or(0, |r| r.len()),
    ));
    let clip = w.solved.clip.clone();
    w.solved.into_report(&mut report);
    (report, clip)
}

/// A long take's copy measured in bounded memory (no solve): the report `tangent retarget
/// --mode copy` writes.
pub fn measure_copy_windows(
    scene: &Scene,
    settings: &RetargetSettings,
) -> Result<Report, ProblemError> {
    let perceived = perceive_streamed(
        scene,
        settings,
        settings.windows.frames,
        &AtomicBool::new(false),
    )?;
    let [source_parts, target_parts] = super::run::arm_parts(scene);
    let mut report = measure_perceived(
        scene,
        perceived.seen(),
        None,
        &GivenUp::default(),
        [&source_parts, &target_parts],
        None,
    );
    report.notes.push(
        "a long take's contacts out of the target's reach are decided window by window when it \
         is solved: the copy's report does not list them"
            .into(),
    );
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(frames: usize, overlap: usize) -> WindowSettings {
        WindowSettings {
            whole_up_to: 0,
            frames,
            overlap,
        }
    }

    #[test]
    fn layout_covers_the_clip_with_the_overlap() {
        for (n, w, o) in [
            (1000, 240, 48),
            (241, 240, 48),
            (2000, 100, 20),
            (5000, 240, 0),
        ] {
            let s = settings(w, o);
            let ws = s.layout(n);
            assert_eq!(ws[0].start, 0);
            assert_eq!(ws.last().unwrap().end, n);
            for pair in ws.windows(2) {
                assert!(pair[0].end >= pair[1].start + o, "{pair:?} overlap {o}");
                assert!(pair[1].start > pair[0].start);
            }
            assert!(ws.iter().all(|r| r.len() == w), "{ws:?}");
            // As few as cover it: one fewer would not.
            let step = w - o;
            assert!((ws.len() - 1) * step + w < n + step);
        }
        let one = settings(240, 48).layout(200);
        assert_eq!((one.len(), one[0].clone()), (1, 0..200));
    }

    #[test]
    fn blend_weights_cover_every_frame_and_owners_partition() {
        let mut layouts = vec![(777, 100, 30), (2401, 240, 120), (31, 16, 2), (26, 16, 7)];
        for n in [17, 50, 333, 1000] {
            for (w, o) in [(16, 0), (16, 1), (16, 8), (40, 20), (100, 3), (240, 48)] {
                layouts.push((n, w, o));
            }
        }
        for (n, w, o) in layouts {
            let ws = settings(w, o).layout(n);
            let mut sum = vec![0.0; n];
            let mut owners = vec![0; n];
            for k in 0..ws.len() {
                for (i, b) in blend_weights(&ws, k).iter().enumerate() {
                    assert!((0.0..=1.0).contains(b), "{b}");
                    sum[ws[k].start + i] += b;
                }
                for f in own_frames(&ws, k) {
                    owners[ws[k].start + f] += 1;
                }
            }
            for f in 0..n {
                // Two windows' ramps sum to 1; where three share a frame, a little more (the
                // join divides by the sum).
                assert!(
                    (1.0 - 1e-12..1.1).contains(&sum[f]),
                    "{n}/{w}/{o} frame {f}: {}",
                    sum[f]
                );
                assert_eq!(owners[f], 1, "{n}/{w}/{o} frame {f}");
            }
        }
        // With the default layout every frame's weights sum to exactly 1.
        let ws = settings(240, 48).layout(5000);
        let mut sum = vec![0.0; 5000];
        for k in 0..ws.len() {
            for (i, b) in blend_weights(&ws, k).iter().enumerate() {
                sum[ws[k].start + i] += b;
            }
        }
        assert!(sum.iter().all(|s| (s - 1.0).abs() < 1e-12));
        // The ramp is smooth: no step between neighbouring frames larger than the overlap's
        // share.
        let ws = settings(100, 30).layout(777);
        let b = blend_weights(&ws, 1);
        for p in b.windows(2) {
            assert!((p[1] - p[0]).abs() < 2.0 / 30.0, "{p:?}");
        }
    }
}
