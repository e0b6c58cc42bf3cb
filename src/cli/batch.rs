//! `tangent batch`: every motion onto every target (per source) as a job, on all cores, into
//! one out folder: per job a GLB, its report and a thumbnail; for the batch `summary.json` and
//! `index.html`, worst first. Resumable (finished jobs are skipped), failures isolated,
//! shardable across machines (`--shard I/N`, then `tangent batch merge`). `docs/batch.md`.

pub mod hash;
pub mod html;
pub mod job;
pub mod manifest;
pub mod merge;
pub mod pattern;
pub mod plan;
pub mod progress;
pub mod schedule;
pub mod thumbnail;
pub mod workers;

/// The summary's format lives in the core, which the editor's review queue reads it with.
pub use tangent_core::batch::summary;

use anyhow::{anyhow, bail, Context};
use manifest::{expand, Manifest, Role};
use plan::{Job, Shard};
use progress::{Event, Progress, ProgressMode};
use rayon::prelude::*;
use serde_json::json;
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use summary::{Row, RowJob, Status};
use tangent_core::retarget::problem::RetargetSettings;
use workers::Update;

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BatchArgs {
    #[command(subcommand)]
    pub command: Option<BatchCommand>,
    /// A manifest (RON: sources, motions, targets, settings, out; see docs/batch.md). Without
    /// one, the lists come from --source, --motions and --targets.
    pub manifest: Option<PathBuf>,
    /// Source bodies (comma separated or repeated): files, folders, `*`/`?` file-name
    /// wildcards or builtin:NAME.
    #[arg(long, value_delimiter = ',')]
    pub source: Vec<PathBuf>,
    /// Motions (.bvh, .glb, .gltf, .vrm): files, folders (their motion files, not below), wildcards
    /// or builtin:NAME.
    #[arg(long, value_delimiter = ',')]
    pub motions: Vec<PathBuf>,
    /// Target bodies, as --source.
    #[arg(long, value_delimiter = ',')]
    pub targets: Vec<PathBuf>,
    /// Settings preset (RON or JSON, as `tangent retarget --settings`); replaces the manifest's.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// The out folder (created if missing); replaces the manifest's.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard I of N (0 ≤ I < N), chosen by a stable hash of each job id; writes
    /// summary.shard-I-of-N.json for `tangent batch merge`.
    #[arg(long, value_name = "I/N", value_parser = plan::parse_shard)]
    pub shard: Option<Shard>,
    /// Jobs in flight at once (default: one per core, fewer when memory is short).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Threads of each job's solve (default: the cores left over, at least 1).
    #[arg(long)]
    pub threads_per_job: Option<usize>,
    /// Memory the jobs in flight may hold together, MB (default: 3/4 of MemAvailable).
    #[arg(long, value_name = "MB")]
    pub memory: Option<u64>,
    /// A bar on the terminal, JSON lines on stdout, or nothing.
    #[arg(long, value_enum, default_value = "bar")]
    pub progress: ProgressMode,
}

#[derive(clap::Subcommand, Debug)]
pub enum BatchCommand {
    /// Join shard summaries into summary.json and index.html.
    Merge(merge::MergeArgs),
}

/// The manifest from the file or the flags, with `--settings` and `--out` applied; and how to
/// name it in errors.
fn manifest_of(args: &BatchArgs) -> anyhow::Result<(Manifest, String)> {
    let flags = !(args.source.is_empty() && args.motions.is_empty() && args.targets.is_empty());
    let (mut m, what) = match &args.manifest {
        Some(p) if flags => bail!(
            "{}: give the sources, motions and targets in the manifest or as flags, not both",
            p.display()
        ),
        Some(p) => (Manifest::load(p)?, p.display().to_string()),
        None => (
            Manifest {
                sources: args.source.clone(),
                motions: args.motions.clone(),
                targets: args.targets.clone(),
                settings: None,
                out: None,
            },
            "the command line".to_string(),
        ),
    };
    if let Some(s) = &args.settings {
        m.settings = Some(s.clone());
    }
    if let Some(o) = &args.out {
        m.out = Some(o.clone());
    }
    for (list, name, flag) in [
        (&m.sources, "sources", "--source"),
        (&m.motions, "motions", "--motions"),
        (&m.targets, "targets", "--targets"),
    ] {
        if list.is_empty() {
            bail!("{what}: no {name} (`{name}` in a manifest, or {flag})");
        }
    }
    Ok((m, what))
}

/// A job to run, with where it writes and what its inputs hash to.
struct Pending<'a> {
    job: &'a Job,
    paths: job::Paths,
    inputs: job::InputHashes,
}

fn row_job(job: &Job) -> (String, String, String) {
    (
        job.source.display().to_string(),
        job.motion.display().to_string(),
        job.target.display().to_string(),
    )
}

/// The row of a job from its report (run now or before); `None` when the report lacks the
/// measures of copy and solved.
fn summary_row(
    job: &Job,
    status: Status,
    report: &serde_json::Value,
    paths: &job::Paths,
) -> Option<Row> {
    let (s, m, t) = row_job(job);
    let rj = RowJob {
        id: &job.id,
        hash: job.hash,
        source: &s,
        motion: &m,
        target: &t,
    };
    let [g, r, p] = paths.names();
    Row::from_report(&rj, status, report, [&g, &r, &p])
}

fn failed_row(job: &Job, error: String, seconds: Option<f64>) -> Row {
    let (s, m, t) = row_job(job);
    Row::failed(
        &RowJob {
            id: &job.id,
            hash: job.hash,
            source: &s,
            motion: &m,
            target: &t,
        },
        error,
        seconds,
    )
}

/// A finished job's line: penetration and contact error, copy → solved.
fn measures_line(r: &Row) -> Option<String> {
    let (c, s) = (r.copy.as_ref()?, r.solved.as_ref()?);
    let contact = match (c.contact_error, s.contact_error) {
        (Some(a), Some(b)) => format!(", contact error {a:.3} → {b:.3}"),
        _ => String::new(),
    };
    Some(format!(
        "penetration {:.2} → {:.2} %{contact}",
        c.penetration_pct, s.penetration_pct
    ))
}

/// The motion's size on disk (bytes; 0 when unknown): long clips go first, so that the last
/// job to finish is a short one.
fn motion_bytes(p: &Path) -> u64 {
    tangent_core::io::builtin::resolve(p)
        .ok()
        .and_then(|p| std::fs::metadata(p).ok())
        .map_or(0, |m| m.len())
}

/// The jobs of this run sorted out before any starts: rows for those that fail on their
/// inputs or finished before (`early`: their events, by row), and those to run.
struct Triage<'a> {
    rows: Vec<Row>,
    early: Vec<(Event, usize)>,
    to_run: Vec<Pending<'a>>,
}

/// Hash every input once (in parallel), then find each job's state: an input that cannot be
/// read fails it; outputs made from the same inputs and settings skip it; else it runs (long
/// clips first).
fn triage<'a>(mine: &[&'a Job], out: &Path, settings_hex: &str) -> Triage<'a> {
    // Content hashes of every input, each file once.
    let files: BTreeSet<&PathBuf> = mine
        .iter()
        .flat_map(|j| [&j.source, &j.motion, &j.target])
        .collect();
    let hashes: HashMap<&PathBuf, Result<String, String>> = files
        .into_par_iter()
        .map(|p| {
            let h = hash::file_hash(p, tangent_core::limits::FILE_BYTES)
                .map(hash::hex)
                .map_err(|e| e.to_string());
            (p, h)
        })
        .collect();
    let mut rows: Vec<Row> = Vec::with_capacity(mine.len());
    let mut early: Vec<(Event, usize)> = Vec::new();
    let mut to_run: Vec<Pending> = Vec::new();
    for job in mine {
        let paths = job::Paths::of(out, &job.id);
        let h = |p: &PathBuf| {
            hashes
                .get(p)
                .cloned()
                .unwrap_or_else(|| Err("not hashed".into()))
        };
        let inputs = match (h(&job.source), h(&job.motion), h(&job.target)) {
            (Ok(source), Ok(motion), Ok(target)) => job::InputHashes {
                source,
                motion,
                target,
            },
            (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
                early.push((Event::Failed, rows.len()));
                rows.push(failed_row(job, e, None));
                continue;
            }
        };
        // Finished before, with a report that gives its row: skipped; anything else runs.
        let done_before = job::finished(&paths, settings_hex, &inputs)
            .and_then(|report| summary_row(job, Status::Skipped, &report, &paths));
        match done_before {
            Some(row) => {
                early.push((Event::Skipped, rows.len()));
                rows.push(row);
            }
            None => to_run.push(Pending { job, paths, inputs }),
        }
    }
    to_run.sort_by_cached_key(|p| {
        (
            std::cmp::Reverse(motion_bytes(&p.job.motion)),
            p.job.id.clone(),
        )
    });
    Triage {
        rows,
        early,
        to_run,
    }
}

pub fn run(args: &BatchArgs) -> anyhow::Result<()> {
    if let Some(BatchCommand::Merge(m)) = &args.command {
        return merge::run(m);
    }
    let (manifest, what) = manifest_of(args)?;
    let out = manifest
        .out
        .clone()
        .ok_or_else(|| anyhow!("{what}: no out folder (--out, or `out` in the manifest)"))?;
    let sources = expand(&manifest.sources, Role::Source, &what)?;
    let motions = expand(&manifest.motions, Role::Motion, &what)?;
    let targets = expand(&manifest.targets, Role::Target, &what)?;
    std::fs::create_dir_all(&out)
        .with_context(|| format!("{}: cannot create the out folder", out.display()))?;
    for folder in sources
        .folders
        .iter()
        .chain(&motions.folders)
        .chain(&targets.folders)
    {
        if tangent_core::io::output::same_file(folder, &out) {
            bail!(
                "{what}: the out folder {} is also listed for inputs: its GLBs would become inputs of the next run; write elsewhere",
                out.display()
            );
        }
    }
    let settings = match &manifest.settings {
        Some(p) => RetargetSettings::load(p)?,
        None => RetargetSettings::default(),
    };
    let settings_hash = hash::fnv1a64(serde_json::to_string(&settings)?.as_bytes());
    let all = plan::jobs(
        &sources.files,
        &motions.files,
        &targets.files,
        settings_hash,
    )?;
    let plan_hash = {
        let mut hashes: Vec<u64> = all.iter().map(|j| j.hash).collect();
        hashes.sort_unstable();
        let mut h = hash::Fnv::default();
        for x in hashes {
            h.write(&x.to_le_bytes());
        }
        h.finish()
    };
    let mine: Vec<&Job> = all
        .iter()
        .filter(|j| args.shard.is_none_or(|s| plan::owns(s, j)))
        .collect();
    let (summary_path, index_path) = match args.shard {
        Some(s) => (out.join(plan::summary_name(s)), None),
        None => (out.join("summary.json"), Some(out.join("index.html"))),
    };
    // The batch's own outputs against every input before any job runs.
    let mut check = tangent_core::io::Outputs::new();
    for p in sources
        .files
        .iter()
        .chain(&motions.files)
        .chain(&targets.files)
        .chain(&manifest.settings)
        .chain(&args.manifest)
    {
        check.input(p);
    }
    check.output("the summary", &summary_path);
    if let Some(i) = &index_path {
        check.output("the index", i);
    }
    check.check()?;

    let settings_hex = hash::hex(settings_hash);
    let Triage {
        mut rows,
        early,
        to_run,
    } = triage(&mine, &out, &settings_hex);

    let sched = schedule::plan(
        schedule::cores(),
        to_run.len(),
        args.jobs,
        args.threads_per_job,
    )?;
    let budget = schedule::Budget::new(
        args.memory
            .map_or_else(schedule::memory_budget, |mb| mb.saturating_mul(1 << 20)),
    );
    let mut progress = Progress::new(args.progress, mine.len());
    let shard_text = args.shard.map_or(String::new(), |s| {
        format!(" (shard {} of {})", s.index, s.count)
    });
    let skipped = early.iter().filter(|(e, _)| *e == Event::Skipped).count();
    progress.plan(
        &format!(
            "{} jobs{shard_text}: {skipped} finished before, {} to run, {} at a time × {} thread{} on {} cores; memory budget {} MB",
            mine.len(),
            to_run.len(),
            sched.jobs,
            sched.threads_per_job,
            if sched.threads_per_job == 1 { "" } else { "s" },
            sched.cores,
            budget.total() >> 20
        ),
        json!({
            "to_run": to_run.len(),
            "jobs_in_flight": sched.jobs,
            "threads_per_job": sched.threads_per_job,
            "cores": sched.cores,
            "memory_budget_mb": budget.total() >> 20,
            "shard": args.shard,
        }),
    );
    for (event, k) in &early {
        let r = &rows[*k];
        progress.event(*event, &r.id, r.error.as_deref(), r.seconds);
    }

    let shared = job::Shared {
        settings: &settings,
        settings_path: manifest.settings.as_deref(),
        settings_hash,
        budget: &budget,
        threads_per_job: sched.threads_per_job,
    };
    workers::run_all(
        &to_run,
        sched,
        |p| job::run(p.job, &p.paths, &p.inputs, &shared),
        |k, update| {
            let p = &to_run[k];
            let Update::Ended(r, wall) = update else {
                progress.event(Event::Started, &p.job.id, None, None);
                return;
            };
            let row = match r {
                Ok(Ok(ran)) => serde_json::from_str(&ran.report)
                    .ok()
                    .and_then(|v| summary_row(p.job, Status::Done, &v, &p.paths))
                    .unwrap_or_else(|| {
                        let why = format!(
                            "{}: the report written has no measures of copy and solved",
                            p.paths.report.display()
                        );
                        failed_row(p.job, why, Some(ran.seconds))
                    }),
                Ok(Err(e)) => failed_row(p.job, format!("{e:#}"), Some(wall)),
                Err(panic) => failed_row(
                    p.job,
                    format!(
                        "{} onto {}: Tangent panicked ({panic}); this is a bug, please report it",
                        p.job.motion.display(),
                        p.job.target.display()
                    ),
                    Some(wall),
                ),
            };
            let (event, detail) = if row.status == Status::Failed {
                (Event::Failed, row.error.clone())
            } else {
                (Event::Done, measures_line(&row))
            };
            progress.event(event, &p.job.id, detail.as_deref(), row.seconds);
            rows.push(row);
        },
    )?;

    let mut summary = summary::summary(
        rows,
        manifest.settings.as_ref().map(|p| p.display().to_string()),
        settings_hash,
        plan_hash,
        all.len(),
        args.shard,
    );
    // The rows' relative paths are relative to here: readers elsewhere (the editor's review
    // queue) resolve them against it.
    summary.ran_in = std::env::current_dir()
        .ok()
        .map(|d| d.display().to_string());
    summary::write(&summary, &summary_path)?;
    if let Some(i) = &index_path {
        tangent_core::io::write_atomic(i, html::page(&summary).as_bytes())?;
    }
    progress.finish(
        &summary_path.display().to_string(),
        super::long_bench::max_rss_kb(),
    );
    let c = summary.counts;
    let line = format!(
        "{} jobs{shard_text}: {} done, {} skipped, {} failed in {:.1} s; {}{}",
        summary.rows.len(),
        c.done,
        c.skipped,
        c.failed,
        progress.elapsed_s(),
        summary_path.display(),
        index_path
            .as_ref()
            .map_or(String::new(), |i| format!(", {}", i.display()))
    );
    if args.progress == ProgressMode::Json {
        eprintln!("{line}");
    } else {
        println!("{line}");
    }
    failures(&summary, &summary_path)
}

/// The error that ends a batch (or a merge) with failed jobs: how many of how many, and where
/// to read why.
pub fn failures(summary: &summary::Summary, path: &Path) -> anyhow::Result<()> {
    let failed = summary.counts.failed;
    if failed > 0 {
        bail!(
            "{failed} of {} jobs failed (see {})",
            summary.rows.len(),
            path.display()
        );
    }
    Ok(())
}
