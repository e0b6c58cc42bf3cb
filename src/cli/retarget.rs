//! `tangent retarget`: source body (wearing a motion) onto a target body, solved (or copied)
//! and exported as GLB, with a JSON report of the measures.

use super::SceneArgs;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use tangent_core::io::glb_export;
use tangent_core::retarget::problem::ProblemError;
use tangent_core::retarget::problem::{build_problem, RetargetSettings};
use tangent_core::retarget::run::{measure, solve_prepared, Report};
use tangent_core::retarget::scene::{Scene, SceneSpec};
use tangent_core::retarget::solver::Progress;
use tangent_core::retarget::windows::{
    measure_copy_windows, report_windows, solve_windows, WindowEvent,
};
use tangent_core::rig::Clip;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Contact-aware optimisation (METHOD.md §5), starting from the copy.
    Solve,
    /// The skeletal copy only (METHOD.md §2).
    Copy,
}

#[derive(clap::Args, Debug)]
pub struct RetargetArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output GLB: the target character with the retargeted clip.
    #[arg(long)]
    pub out: PathBuf,
    /// How to retarget.
    #[arg(long, value_enum, default_value = "solve")]
    pub mode: Mode,
    /// Settings preset (RON or JSON): weights, pair selection, sensor density, iterations.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the whole optimisation problem as JSON (docs/problem-format.md).
    #[arg(long)]
    pub dump_problem: Option<PathBuf>,
}

#[derive(Serialize)]
pub struct RetargetReport {
    pub source_file: String,
    pub motion_file: Option<String>,
    pub target_file: String,
    pub out: String,
    pub mode: &'static str,
    /// Profile bones mapped on both source and target.
    pub joints_mapped: usize,
    pub source_unmapped: Vec<String>,
    pub target_unmapped: Vec<String>,
    pub iterations: usize,
    /// Wall time of the whole command (s).
    pub seconds: f64,
    #[serde(flatten)]
    pub measures: Report,
}

impl RetargetReport {
    /// The report of a retarget of `spec`'s `scene` written to `out`: the files, the bone maps'
    /// coverage, the iterations, the wall time (`seconds`, s) and the measures.
    pub fn new(
        spec: &SceneSpec,
        scene: &Scene,
        out: &Path,
        mode: Mode,
        iterations: usize,
        seconds: f64,
        measures: Report,
    ) -> RetargetReport {
        let joints_mapped = tangent_core::rig::ProfileBone::ALL
            .iter()
            .filter(|b| scene.source_map.get(**b).is_some() && scene.target_map.get(**b).is_some())
            .count();
        let names = |bones: Vec<tangent_core::rig::ProfileBone>| -> Vec<String> {
            bones.iter().map(|b| b.name().into()).collect()
        };
        RetargetReport {
            source_file: spec.source.display().to_string(),
            motion_file: spec.motion.as_ref().map(|m| m.display().to_string()),
            target_file: spec.target.display().to_string(),
            out: out.display().to_string(),
            mode: match mode {
                Mode::Copy => "copy",
                Mode::Solve => "solve",
            },
            joints_mapped,
            source_unmapped: names(scene.source_map.unmapped()),
            target_unmapped: names(scene.target_map.unmapped()),
            iterations,
            seconds,
            measures,
        }
    }
}

/// A take longer than `windows.whole_up_to`: copied, or solved in windows, and measured in
/// bounded memory; the bar shows frames solved and the time left.
fn long_take(
    scene: &Scene,
    settings: &RetargetSettings,
    mode: Mode,
    pb: indicatif::ProgressBar,
) -> Result<(Clip, Report, usize), ProblemError> {
    let frames = scene.copy.frame_count();
    match mode {
        Mode::Copy => {
            pb.set_message(format!("measuring {frames} frames"));
            let report = measure_copy_windows(scene, settings)?;
            Ok((scene.copy.clone(), report, 0))
        }
        Mode::Solve => {
            pb.set_message(format!("choosing pairs over {frames} frames"));
            let cancel = AtomicBool::new(false);
            let mut bar: Option<indicatif::ProgressBar> = None;
            let solved = solve_windows(scene, settings, &cancel, |e| match e {
                WindowEvent::Started { frames, .. } => {
                    pb.finish_and_clear();
                    let b = super::frames_bar(frames as u64);
                    b.set_message("solving in windows");
                    bar = Some(b);
                }
                WindowEvent::Landed {
                    owns: range,
                    done,
                    windows,
                    ..
                } => {
                    if let Some(b) = &bar {
                        b.inc(range.len() as u64);
                        b.set_message(format!("window {done} of {windows}"));
                    }
                }
            })?;
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            // Measuring source, copy and solution over the whole take takes a while too.
            let measuring = super::spinner(&format!("measuring {frames} frames"));
            let (report, clip) = report_windows(scene, solved);
            measuring.finish_and_clear();
            let iterations = report.solve.as_ref().map_or(0, |s| s.iterations);
            Ok((clip, report, iterations))
        }
    }
}

pub fn run(args: &RetargetArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let spec = args.scene.spec();
    // Every output is checked against every input (built-in names resolved to their files),
    // every other output and the built-in assets before any work starts.
    let mut files = spec.files();
    if let Some(s) = &args.settings {
        files.input(s);
    }
    files.output("--out", &args.out);
    if let Some(r) = &args.report {
        files.output("--report", r);
    }
    if let Some(d) = &args.dump_problem {
        files.output("--dump-problem", d);
    }
    files.check()?;
    let settings = match &args.settings {
        Some(p) => RetargetSettings::load(p)?,
        None => RetargetSettings::default(),
    };
    let pb = super::spinner("loading and copying");
    let scene = Scene::load(&spec)?;
    let frames = scene.copy.frame_count();
    let (clip, measures, iterations) = if settings.windows.applies(frames) {
        if args.dump_problem.is_some() {
            anyhow::bail!(
                "--dump-problem: this take has {frames} frames and is solved in windows of {} \
                 (settings `windows`), so there is no one problem to dump; raise \
                 windows.whole_up_to above {frames} to solve and dump it whole",
                settings.windows.frames
            );
        }
        long_take(&scene, &settings, args.mode, pb.clone())
            .map_err(|e| super::analyze::problem_error(e, args.settings.as_deref()))?
    } else {
        let prepared = build_problem(&scene, &settings)
            .map_err(|e| super::analyze::problem_error(e, args.settings.as_deref()))?;
        if let Some(d) = &args.dump_problem {
            pb.set_message("writing the problem");
            let json = tangent_core::retarget::dump::problem_json(&prepared.problem, &settings)?;
            tangent_core::io::write_atomic(d, json.as_bytes())?;
        }
        match args.mode {
            Mode::Copy => {
                pb.set_message("measuring");
                (scene.copy.clone(), measure(&scene, &prepared, None), 0)
            }
            Mode::Solve => {
                pb.set_message("solving");
                let cancel = AtomicBool::new(false);
                let solved = solve_prepared(&scene, &prepared, &settings, &cancel, |p| {
                    if let Progress::Iteration {
                        iteration, total, ..
                    } = p
                    {
                        pb.set_message(format!("solving: iteration {iteration}, loss {total:.4}"));
                    }
                });
                pb.set_message("measuring");
                let mut m = measure(&scene, &prepared, Some(&solved.clip));
                let iterations = solved.result.iterations;
                let clip = solved.clip.clone();
                solved.into_report(&mut m);
                (clip, m, iterations)
            }
        }
    };
    pb.set_message("exporting");
    glb_export::export_glb(
        &scene.target,
        std::slice::from_ref(&clip),
        &args.out,
        &[], // checked with every other output above
    )?;
    pb.finish_and_clear();
    let report = RetargetReport::new(
        &spec,
        &scene,
        &args.out,
        args.mode,
        iterations,
        start.elapsed().as_secs_f64(),
        measures,
    );
    println!(
        "{}: {} frames at {} fps, {} profile bones mapped, {:.2} s",
        report.out,
        report.measures.frames,
        report.measures.fps,
        report.joints_mapped,
        report.seconds
    );
    super::analyze::print_measures(&report.measures);
    if let Some(r) = &args.report {
        tangent_core::io::write_atomic(r, serde_json::to_string_pretty(&report)?.as_bytes())?;
    }
    Ok(())
}
