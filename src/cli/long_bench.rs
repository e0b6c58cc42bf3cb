//! `tangent bench long`: a long take copied and solved, row by row in a fresh process each, so
//! every row's peak memory is that process's own high-water mark (`getrusage` max RSS), not an
//! estimate. `tangent bench long-run` is one row (hidden; the benchmark and the bounded-memory
//! test call it).

use super::bench::{cycled, OptionalScene};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::retarget::run::{measure, retarget};
use tangent_core::retarget::scene::Scene;
use tangent_core::retarget::windows::measure_copy_windows;

/// What to do with the take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum LongMode {
    /// The skeletal copy, measured and exported.
    Copy,
    /// Solved (in windows beyond `windows.whole_up_to`), checked, measured and exported.
    Solve,
}

/// One row: what `tangent bench long-run` prints as one JSON line.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LongRow {
    pub frames: usize,
    pub mode: LongMode,
    pub seconds: f64,
    /// The process's peak resident memory (KB, `getrusage` max RSS).
    pub max_rss_kb: u64,
    /// Windows solved (0 for a copy, 1 for a whole solve).
    pub windows: usize,
    pub iterations: usize,
    pub stop: String,
    pub penetration_copy: f32,
    pub penetration_solved: Option<f32>,
}

/// The process's peak resident memory so far (KB): `getrusage(RUSAGE_SELF).ru_maxrss`.
pub fn max_rss_kb() -> u64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } == 0;
    if ok {
        usage.ru_maxrss.max(0) as u64
    } else {
        0
    }
}

/// One row, in this process: `scene`'s clip cycled to `frames`, copied or solved, measured
/// and exported as GLB to a temporary folder.
pub fn long_run(
    scene_args: &OptionalScene,
    frames: usize,
    mode: LongMode,
    settings: &RetargetSettings,
) -> anyhow::Result<LongRow> {
    let start = Instant::now();
    let mut scene = Scene::load(&scene_args.args().spec())?;
    scene.source_clip = cycled(&scene.source_clip, frames);
    scene.copy = cycled(&scene.copy, frames);
    if let Some(p) = &mut scene.performer {
        p.clip = cycled(&p.clip, frames);
    }
    let windowed = settings.windows.applies(frames);
    let (clip, report) = match mode {
        LongMode::Copy if windowed => (scene.copy.clone(), measure_copy_windows(&scene, settings)?),
        LongMode::Copy => {
            let prepared = tangent_core::retarget::problem::build_problem(&scene, settings)?;
            (scene.copy.clone(), measure(&scene, &prepared, None))
        }
        // As `tangent retarget` does it: whole, or in windows.
        LongMode::Solve => {
            let done = retarget(&scene, settings, &AtomicBool::new(false), |_| {})?;
            (done.clip, done.report)
        }
    };
    let dir = tempfile::tempdir()?;
    tangent_core::io::glb_export::export_glb(
        &scene.target,
        std::slice::from_ref(&clip),
        &dir.path().join("long.glb"),
        &[],
    )?;
    // Windows solved (a copy is measured, not solved in windows).
    let windows = match mode {
        LongMode::Copy => 0,
        LongMode::Solve if windowed => settings.windows.layout(frames).len(),
        LongMode::Solve => 1,
    };
    Ok(LongRow {
        frames,
        mode,
        seconds: start.elapsed().as_secs_f64(),
        max_rss_kb: max_rss_kb(),
        windows,
        iterations: report.solve.as_ref().map_or(0, |s| s.iterations),
        stop: report
            .solve
            .as_ref()
            .map_or("–".into(), |s| format!("{:?}", s.stop)),
        penetration_copy: report.copy.penetration_pct,
        penetration_solved: report.solved.as_ref().map(|m| m.penetration_pct),
    })
}

/// Run one row in a fresh process of this binary and read its line.
fn row_in_child(
    scene: &OptionalScene,
    frames: usize,
    mode: LongMode,
    settings: Option<&PathBuf>,
) -> anyhow::Result<LongRow> {
    let exe = std::env::current_exe()?;
    let mut cmd = std::process::Command::new(exe);
    cmd.args(["bench", "long-run", "--frames", &frames.to_string()])
        .args([
            "--mode",
            if mode == LongMode::Copy {
                "copy"
            } else {
                "solve"
            },
        ])
        .arg("--source")
        .arg(&scene.source)
        .arg("--motion")
        .arg(&scene.motion)
        .arg("--target")
        .arg(&scene.target);
    if let Some(s) = settings {
        cmd.arg("--settings").arg(s);
    }
    let out = cmd.output()?;
    if !out.status.success() {
        anyhow::bail!(
            "{frames} frames, {mode:?}: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .ok_or_else(|| anyhow::anyhow!("{frames} frames: no result line"))?;
    Ok(serde_json::from_str(line)?)
}

/// The growth table: every frame count, copy and solve, each in its own process.
pub fn long(
    scene: &OptionalScene,
    frame_counts: &[usize],
    modes: &[LongMode],
    settings: Option<&PathBuf>,
) -> anyhow::Result<String> {
    let mut rows = Vec::new();
    for &mode in modes {
        for &f in frame_counts {
            let r = row_in_child(scene, f, mode, settings)?;
            eprintln!(
                "{f} frames, {mode:?}: {:.1} s, {} MB",
                r.seconds,
                r.max_rss_kb / 1024
            );
            rows.push(r);
        }
    }
    let mut out = format!(
        "Scene: `{}` wearing `{}` cycled to each length, onto `{}`; {} threads. Each row is a fresh \
         process: load, copy, (solve, check,) measure source, copy and solution, export the GLB. \
         Peak memory is the process's own `getrusage` max RSS. Takes over `windows.whole_up_to` \
         frames are solved in windows (`retarget/windows.rs`); growth is the peak's increase per \
         frame over the row above.\n\n\
         | mode | frames | windows | seconds | ms / frame | peak MB | growth KB / frame | iterations | stop | penetration % copy → solved |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---|---|\n",
        scene.source.display(),
        scene.motion.display(),
        scene.target.display(),
        rayon::current_num_threads(),
    );
    for (k, r) in rows.iter().enumerate() {
        let growth = match k.checked_sub(1).map(|p| &rows[p]) {
            Some(p) if p.mode == r.mode && r.frames > p.frames => format!(
                "{:.1}",
                (r.max_rss_kb as f64 - p.max_rss_kb as f64) / (r.frames - p.frames) as f64
            ),
            _ => "–".into(),
        };
        let windows = if r.windows == 0 {
            "–".to_string()
        } else {
            r.windows.to_string()
        };
        out += &format!(
            "| {:?} | {} | {windows} | {:.1} | {:.2} | {:.0} | {growth} | {} | {} | {:.2} → {} |\n",
            r.mode,
            r.frames,
            r.seconds,
            1e3 * r.seconds / r.frames as f64,
            r.max_rss_kb as f64 / 1024.0,
            r.iterations,
            r.stop,
            r.penetration_copy,
            r.penetration_solved
                .map_or("–".into(), |p| format!("{p:.2}")),
        );
    }
    Ok(out)
}
