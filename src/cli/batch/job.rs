//! One job of a batch: load the scene, retarget it as `tangent retarget` does
//! (`run::retarget`, whole or in windows), write the GLB, the thumbnail and last the report
//! (`tangent retarget --report`'s, plus the job's stamp: the hashes it was made from), each
//! through a temporary file renamed into place. A job whose report carries the same stamp and
//! whose files are there is finished and is not run again.

use super::plan::Job;
use super::schedule::{job_bytes, Budget};
use crate::cli::retarget::{Mode, RetargetReport};
use anyhow::Context;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::retarget::scene::{Scene, SceneSpec};

/// A job's report read back is refused over this (bytes): a 100,000-frame take's per-frame
/// measures fit many times over.
pub const REPORT_BYTES: u64 = 256 << 20;

/// Where a job's outputs go: `OUT/ID.glb`, `OUT/ID.json`, `OUT/ID.png`.
#[derive(Clone, Debug)]
pub struct Paths {
    pub glb: PathBuf,
    pub report: PathBuf,
    pub thumbnail: PathBuf,
}

impl Paths {
    pub fn of(out: &Path, id: &str) -> Paths {
        Paths {
            glb: out.join(format!("{id}.glb")),
            report: out.join(format!("{id}.json")),
            thumbnail: out.join(format!("{id}.png")),
        }
    }

    /// The file names, as the summary gives them (relative to the out folder).
    pub fn names(&self) -> [String; 3] {
        [&self.glb, &self.report, &self.thumbnail].map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
    }
}

/// FNV-1a 64 of each input file's bytes, 16 hex digits.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputHashes {
    pub source: String,
    pub motion: String,
    pub target: String,
}

/// An output file and its size (bytes) when the job wrote it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputFile {
    pub file: String,
    pub bytes: u64,
}

/// What a batch adds to a job's report (its `batch` object): what it was made from, and what
/// it wrote besides the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stamp {
    pub job: String,
    /// The job hash (paths and settings), 16 hex digits.
    pub job_hash: String,
    pub settings_hash: String,
    pub inputs: InputHashes,
    pub glb: OutputFile,
    pub thumbnail: OutputFile,
    /// The frame the thumbnail shows.
    pub thumbnail_frame: usize,
    /// The version of Tangent that made it.
    pub tangent: String,
}

#[derive(Serialize)]
struct JobReport<'a> {
    #[serde(flatten)]
    retarget: &'a RetargetReport,
    batch: &'a Stamp,
}

/// The report of a job already finished from these inputs and settings, parsed; `None` when
/// it must run: a file missing, a report unreadable or without a stamp, another input or
/// settings hash, or a GLB or thumbnail of another size than the job wrote.
pub fn finished(paths: &Paths, settings_hash: &str, inputs: &InputHashes) -> Option<Value> {
    let text = tangent_core::io::read::read_text_bounded(&paths.report, REPORT_BYTES).ok()?;
    let report: Value = serde_json::from_str(&text).ok()?;
    let stamp: Stamp = serde_json::from_value(report.get("batch")?.clone()).ok()?;
    let size = |p: &Path| {
        std::fs::symlink_metadata(p)
            .ok()
            .filter(|m| m.is_file())
            .map(|m| m.len())
    };
    let same = stamp.settings_hash == settings_hash
        && &stamp.inputs == inputs
        && size(&paths.glb) == Some(stamp.glb.bytes)
        && size(&paths.thumbnail) == Some(stamp.thumbnail.bytes);
    same.then_some(report)
}

/// What every job of a batch shares.
pub struct Shared<'a> {
    pub settings: &'a RetargetSettings,
    /// The preset's file, named in settings errors.
    pub settings_path: Option<&'a Path>,
    pub settings_hash: u64,
    pub budget: &'a Budget,
    pub threads_per_job: usize,
}

/// A job that ran to the end: its report as written, and its wall time (s) without the wait
/// for memory.
pub struct Ran {
    pub report: String,
    pub seconds: f64,
}

/// Run `job` on the current rayon pool (the caller installs the job's own); every error names
/// the file at fault (the scene's errors do; a solve's gets the motion and the target).
pub fn run(job: &Job, paths: &Paths, inputs: &InputHashes, shared: &Shared) -> anyhow::Result<Ran> {
    let start = Instant::now();
    let spec = SceneSpec {
        source: job.source.clone(),
        motion: Some(job.motion.clone()),
        target: job.target.clone(),
        ..SceneSpec::default()
    };
    // Every output against every input, each other and the built-in assets, before any work.
    let mut files = spec.files();
    if let Some(s) = shared.settings_path {
        files.input(s);
    }
    files
        .output("the GLB", &paths.glb)
        .output("the report", &paths.report)
        .output("the thumbnail", &paths.thumbnail)
        .check()?;
    // The report marks a finished job: a stale one goes first, so a job stopped half way is
    // never taken for finished; and the job's stale GLB and thumbnail, so a job that fails
    // now leaves none made from other inputs.
    for p in [&paths.report, &paths.glb, &paths.thumbnail] {
        if std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file()) {
            std::fs::remove_file(p)
                .with_context(|| format!("{}: cannot remove the old output", p.display()))?;
        }
    }
    let scene = Scene::load(&spec)?;
    let frames = scene.copy.frame_count();
    let joints = scene.source.skeleton.len()
        + scene.target.skeleton.len()
        + scene
            .performer
            .as_ref()
            .map_or(0, |p| p.character.skeleton.len());
    let waited = Instant::now();
    let _grant = shared.budget.acquire(job_bytes(
        frames,
        joints,
        shared.settings,
        shared.threads_per_job,
    ));
    let wait = waited.elapsed();
    let done = tangent_core::retarget::run::retarget(
        &scene,
        shared.settings,
        &AtomicBool::new(false),
        |_| {},
    )
    .map_err(|e| crate::cli::analyze::problem_error(e, shared.settings_path))
    .with_context(|| format!("{} onto {}", job.motion.display(), job.target.display()))?;
    tangent_core::io::glb_export::export_glb(
        &scene.target,
        std::slice::from_ref(&done.clip),
        &paths.glb,
        &[], // checked with every other output above
    )?;
    let frame = super::thumbnail::worst_frame(&done.report);
    tangent_render::raster::save_png(
        &super::thumbnail::render(&scene, &done.clip, frame),
        &paths.thumbnail,
    )?;
    let [glb_name, _, png_name] = paths.names();
    let stamp = Stamp {
        job: job.id.clone(),
        job_hash: super::hash::hex(job.hash),
        settings_hash: super::hash::hex(shared.settings_hash),
        inputs: inputs.clone(),
        glb: OutputFile {
            file: glb_name,
            bytes: file_len(&paths.glb)?,
        },
        thumbnail: OutputFile {
            file: png_name,
            bytes: file_len(&paths.thumbnail)?,
        },
        thumbnail_frame: frame,
        tangent: env!("CARGO_PKG_VERSION").into(),
    };
    let iterations = done.report.solve.as_ref().map_or(0, |s| s.iterations);
    let seconds = (start.elapsed().saturating_sub(wait)).as_secs_f64();
    let retarget = RetargetReport::new(
        &spec,
        &scene,
        &paths.glb,
        Mode::Solve,
        iterations,
        seconds,
        done.report,
    );
    let text = serde_json::to_string_pretty(&JobReport {
        retarget: &retarget,
        batch: &stamp,
    })?;
    tangent_core::io::write_atomic(&paths.report, text.as_bytes())?;
    Ok(Ran {
        report: text,
        seconds,
    })
}

fn file_len(p: &Path) -> anyhow::Result<u64> {
    Ok(std::fs::metadata(p)
        .with_context(|| format!("{}: cannot read back what was written", p.display()))?
        .len())
}
