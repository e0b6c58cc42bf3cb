//! Solving a [`Problem`]: L-BFGS over every frame's variables, with progress events, snapshots
//! and cancel; and a job that runs it on a thread so the caller never blocks.

use super::job::Job;
use super::lbfgs::{Lbfgs, LbfgsSettings, Stop};
use super::objective::{Problem, TermValues, Weights, Workspace};
use super::precondition::Preconditioner;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// The solve stops when the gradient's largest component falls below this.
pub const GRADIENT_TOLERANCE: f64 = 1e-10;

/// How long and how hard to solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolveSettings {
    pub iterations: usize,
    /// Stop when the decrease of the objective per iteration, over `max(|f|, 1)`, stays below
    /// this for [`super::lbfgs::STALL_ITERATIONS`] iterations in a row. 10⁻⁵ by default: on
    /// the quality benchmark it keeps every case's targets and the means of 10⁻⁶ (see
    /// `docs/benchmarks.md`) at about half the iterations.
    pub tolerance: f64,
    /// L-BFGS memory (correction pairs).
    pub memory: usize,
    /// Send the current solution every this many iterations (0: never).
    pub snapshot_every: usize,
    /// Start from a solve of every this-many-th frame ([`super::coarse`]; 0 or 1: from the
    /// copy). 4 by default: on the quality benchmark's clips long enough for it (240 frames and
    /// more) the same measures, and the full solve converges in about 10 iterations instead of
    /// stopping at 80.
    pub coarse_step: usize,
    /// Precondition L-BFGS with the Gauss-Newton blocks and the smoothness band
    /// ([`super::precondition`]), refactorised every this many iterations (0: plain L-BFGS).
    pub precondition_every: usize,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            iterations: 80,
            tolerance: 1e-5,
            memory: 8,
            snapshot_every: 5,
            coarse_step: 4,
            precondition_every: 0,
        }
    }
}

/// What a running solve reports.
#[derive(Clone, Debug)]
pub enum Progress {
    /// After each iteration: every term's value and the total.
    Iteration {
        iteration: usize,
        total: f64,
        terms: TermValues,
        elapsed_s: f64,
    },
    /// The variables every `snapshot_every` iterations.
    Snapshot { iteration: usize, x: Vec<f64> },
    /// The end, with the result.
    Done(SolveResult),
}

/// The outcome of a solve.
#[derive(Clone, Debug, Serialize)]
pub struct SolveResult {
    #[serde(skip)]
    pub x: Vec<f64>,
    pub iterations: usize,
    /// Iterations of the coarse solves it started from ([`super::coarse`]; 0 from the copy).
    pub coarse_iterations: usize,
    pub seconds: f64,
    pub stop: Stop,
    /// The objective at the start, and at the end with its terms. NaN where a cancel came
    /// during the first evaluation: the start was never evaluated whole, and a cancel waits
    /// for no evaluation.
    pub initial: f64,
    pub total: f64,
    pub terms: TermValues,
}

/// Minimise `problem` with `weights` from `x0` (the copy is all zeros). Deterministic for a
/// given input and settings. `on_progress` sees every event; `cancel` stops it within one
/// evaluation.
pub fn solve(
    problem: &Problem,
    weights: &Weights,
    x0: &[f64],
    settings: &SolveSettings,
    cancel: &AtomicBool,
    mut on_progress: impl FnMut(Progress),
) -> SolveResult {
    let start = Instant::now();
    let mut ws = Workspace::new(problem);
    let mut x = x0.to_vec();
    let mut last_terms = TermValues::default();
    let mut lbfgs = Lbfgs::new(
        x.len(),
        // Settings are validated where they enter (`RetargetSettings::validate`); held to
        // the limits here as well, so no caller can ask for unbounded memory or time.
        LbfgsSettings {
            memory: settings.memory.clamp(1, crate::limits::LBFGS_MEMORY),
            max_iterations: settings.iterations.min(crate::limits::ITERATIONS),
            tolerance: settings.tolerance,
            gradient_tolerance: GRADIENT_TOLERANCE,
        },
    );
    let every = settings.precondition_every;
    let precond = (every > 0).then(|| {
        std::cell::RefCell::new(Preconditioner::new(problem, weights, &x, &mut ws, cancel))
    });
    let mut apply = |q: &mut [f64]| {
        if let Some(p) = &precond {
            p.borrow_mut().apply(q)
        }
    };
    let ws_cell = std::cell::RefCell::new(ws);
    let terms_cell = std::cell::Cell::new(TermValues::default());
    // The value and terms at the start: the minimiser's first evaluation, which is at `x0`
    // (`None` when a cancel may have cut it short).
    let at_start = std::cell::Cell::new(None);
    let first = std::cell::Cell::new(true);
    let (total, iterations, stop) = lbfgs.minimize(
        &mut x,
        |x, g| {
            let (v, t) = problem.evaluate_until(weights, x, g, &mut ws_cell.borrow_mut(), cancel);
            terms_cell.set(t);
            if first.replace(false) && !cancel.load(Ordering::Relaxed) {
                at_start.set(Some((v, t)));
            }
            v
        },
        |it, value, x| {
            last_terms = terms_cell.get();
            on_progress(Progress::Iteration {
                iteration: it,
                total: value,
                terms: last_terms,
                elapsed_s: start.elapsed().as_secs_f64(),
            });
            if let Some(p) = &precond {
                if it % every == 0 {
                    p.borrow_mut()
                        .update(problem, weights, x, &mut ws_cell.borrow_mut(), cancel);
                }
            }
            if settings.snapshot_every > 0 && it % settings.snapshot_every == 0 {
                on_progress(Progress::Snapshot {
                    iteration: it,
                    x: x.to_vec(),
                });
            }
            !cancel.load(Ordering::Relaxed)
        },
        || cancel.load(Ordering::Relaxed),
        precond
            .is_some()
            .then_some(&mut apply as &mut dyn FnMut(&mut [f64])),
    );
    // Where a cancel came during the first evaluation, the start's value is not known: it
    // is not evaluated after the cancel (on a 2,400-frame whole clip that would be 0.2–0.3 s).
    let (initial, start_terms) = at_start
        .get()
        .unwrap_or((f64::NAN, TermValues::not_evaluated()));
    // The value and terms at the final point: the last accepted evaluation, or the start's
    // where no step was taken (`x` is still `x0`).
    let (total, terms) = if iterations == 0 {
        (initial, start_terms)
    } else {
        (total, last_terms)
    };
    SolveResult {
        x,
        iterations,
        coarse_iterations: 0,
        seconds: start.elapsed().as_secs_f64(),
        stop,
        initial,
        total,
        terms,
    }
}

/// A solve running on its own thread: [`Progress`] events, the last one `Done`. Poll
/// [`Job::try_recv`] between UI frames; a cancel ends the solve within one objective evaluation.
pub type SolverJob = Job<Progress>;

impl Job<Progress> {
    /// Start solving `problem` with `weights` on a thread of its own; returns at once. The
    /// problem is shared, not copied: a new set of weights costs nothing but the solver's
    /// own working memory.
    pub fn start(
        problem: Arc<Problem>,
        weights: Weights,
        x0: Vec<f64>,
        settings: SolveSettings,
    ) -> std::io::Result<SolverJob> {
        SolverJob::start_from(problem, weights, move |_| (x0, 0), settings)
    }

    /// [`SolverJob::start`] from the variables `start` gives, with the coarse iterations it
    /// took, computed on the solver's thread (a coarse solve, [`super::run::start_of`]); it sees
    /// the job's cancel flag. A start of the wrong length is the copy. The result's seconds
    /// include the start's.
    pub fn start_from(
        problem: Arc<Problem>,
        weights: Weights,
        start: impl FnOnce(&AtomicBool) -> (Vec<f64>, usize) + Send + 'static,
        settings: SolveSettings,
    ) -> std::io::Result<SolverJob> {
        Job::spawn("tangent-solver", move |flag, tx| {
            let t = Instant::now();
            let (mut x0, coarse) = start(flag);
            if x0.len() != problem.variable_count() {
                x0 = vec![0.0; problem.variable_count()];
            }
            let start_s = t.elapsed().as_secs_f64();
            let mut result = solve(&problem, &weights, &x0, &settings, flag, |p| {
                let _ = tx.send(p);
            });
            result.coarse_iterations = coarse;
            result.seconds += start_s;
            let _ = tx.send(Progress::Done(result));
        })
    }

    /// Block until the solve ends and return its result (for the CLI and tests).
    pub fn wait(self, mut on_progress: impl FnMut(&Progress)) -> Option<SolveResult> {
        let mut result = None;
        self.drain(|p| {
            on_progress(&p);
            if let Progress::Done(r) = p {
                result = Some(r);
            }
        });
        result
    }
}
