//! `tangent batch merge`: join the summaries of a batch's shards (`summary.shard-I-of-N.json`)
//! into `summary.json` and `index.html`, as one unsharded run would have written them. Every
//! shard must be there, once, from the same batch (plan and settings hashes).

use super::summary::{self, Row, Summary};
use anyhow::{bail, Context};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// An out folder holding shard summaries (`summary.shard-I-of-N.json`), or the shard
    /// summary files themselves.
    #[arg(required = true, value_name = "OUT_OR_FILES")]
    pub inputs: Vec<PathBuf>,
    /// Where `summary.json` and `index.html` go (default: the folder given, or the folder of
    /// the files).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A shard summary read back is refused over this (bytes).
pub const SUMMARY_BYTES: u64 = 256 << 20;

/// Whether `name` is a shard summary's file name.
fn is_shard_summary(name: &str) -> bool {
    name.starts_with("summary.shard-") && name.ends_with(".json") && name.contains("-of-")
}

/// The shard summaries named by `inputs`: a folder's, sorted, or the files as given.
fn shard_files(inputs: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    if let [dir] = inputs {
        if dir.is_dir() {
            let mut files = Vec::new();
            let entries = std::fs::read_dir(dir)
                .with_context(|| format!("{}: cannot list the folder", dir.display()))?;
            for (k, e) in entries.enumerate() {
                if k >= super::manifest::MAX_ENTRIES {
                    bail!(
                        "{}: more than {} entries in the folder",
                        dir.display(),
                        super::manifest::MAX_ENTRIES
                    );
                }
                let e = e.with_context(|| format!("{}: cannot list the folder", dir.display()))?;
                if is_shard_summary(&e.file_name().to_string_lossy()) {
                    files.push(e.path());
                }
            }
            files.sort();
            if files.is_empty() {
                bail!(
                    "{}: no shard summaries (summary.shard-I-of-N.json) in the folder",
                    dir.display()
                );
            }
            return Ok(files);
        }
    }
    if inputs.len() > super::plan::MAX_SHARDS as usize {
        bail!(
            "{} files: at most {} shards",
            inputs.len(),
            super::plan::MAX_SHARDS
        );
    }
    Ok(inputs.to_vec())
}

/// `path`'s folder, canonical where it can be.
fn folder(path: &Path) -> PathBuf {
    let d = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    d.canonicalize().unwrap_or_else(|_| d.to_path_buf())
}

/// Read and check one shard summary.
fn read(path: &Path) -> anyhow::Result<Summary> {
    let text = tangent_core::io::read::read_text_bounded(path, SUMMARY_BYTES)?;
    let s = Summary::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if s.shard.is_none() {
        bail!(
            "{}: the summary of a whole batch, not of a shard",
            path.display()
        );
    }
    Ok(s)
}

/// Join shard summaries: the same batch, every shard once, every job once; rows re-sorted.
/// Paths of each shard's files become relative to `out`.
pub fn merge(files: &[PathBuf], out: &Path) -> anyhow::Result<Summary> {
    let out_dir = out.canonicalize().unwrap_or_else(|_| out.to_path_buf());
    let mut shards: BTreeMap<u32, (PathBuf, Summary)> = BTreeMap::new();
    let mut first: Option<(PathBuf, Summary)> = None;
    for f in files {
        let s = read(f)?;
        let shard = s.shard.unwrap_or(summary::Shard { index: 0, count: 1 });
        if let Some((p0, s0)) = &first {
            let same = s.plan_hash == s0.plan_hash
                && s.settings_hash == s0.settings_hash
                && s.jobs_total == s0.jobs_total
                && s.shard.map(|x| x.count) == s0.shard.map(|x| x.count);
            if !same {
                bail!(
                    "{} and {}: shards of different batches (the plan, the settings or the shard count differ)",
                    p0.display(),
                    f.display()
                );
            }
        } else {
            first = Some((f.clone(), s.clone()));
        }
        if let Some((p, _)) = shards.get(&shard.index) {
            bail!(
                "{} and {}: both are shard {} of {}",
                p.display(),
                f.display(),
                shard.index,
                shard.count
            );
        }
        shards.insert(shard.index, (f.clone(), s));
    }
    let Some((_, s0)) = first else {
        bail!("no shard summaries to merge");
    };
    let count = s0.shard.map_or(1, |s| s.count);
    let missing: Vec<String> = (0..count)
        .filter(|i| !shards.contains_key(i))
        .map(|i| format!("summary.shard-{i}-of-{count}.json"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "{} of {count} shards are missing: {} (run them, then merge again)",
            missing.len(),
            missing.join(", ")
        );
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut seen: BTreeMap<String, PathBuf> = BTreeMap::new();
    for (path, s) in shards.values() {
        let dir = folder(path);
        let rebase = |f: &Option<String>| -> Option<String> {
            f.as_ref().map(|f| {
                if dir == out_dir {
                    f.clone()
                } else {
                    let full = dir.join(f);
                    full.strip_prefix(&out_dir)
                        .unwrap_or(&full)
                        .to_string_lossy()
                        .into_owned()
                }
            })
        };
        for r in &s.rows {
            if let Some(p) = seen.insert(r.id.clone(), path.clone()) {
                bail!(
                    "job {} is in {} and in {}",
                    r.id,
                    p.display(),
                    path.display()
                );
            }
            let mut r = r.clone();
            r.glb = rebase(&r.glb);
            r.report = rebase(&r.report);
            r.thumbnail = rebase(&r.thumbnail);
            rows.push(r);
        }
    }
    if rows.len() != s0.jobs_total {
        bail!(
            "the shards hold {} jobs and the batch has {}",
            rows.len(),
            s0.jobs_total
        );
    }
    let plan_hash = u64::from_str_radix(&s0.plan_hash, 16).unwrap_or(0);
    let settings_hash = u64::from_str_radix(&s0.settings_hash, 16).unwrap_or(0);
    let mut merged = summary::summary(
        rows,
        s0.settings.clone(),
        settings_hash,
        plan_hash,
        s0.jobs_total,
        None,
    );
    merged.ran_in = s0.ran_in.clone();
    Ok(merged)
}

pub fn run(args: &MergeArgs) -> anyhow::Result<()> {
    let files = shard_files(&args.inputs)?;
    let out = match (&args.out, args.inputs.as_slice()) {
        (Some(o), _) => o.clone(),
        (None, [d]) if d.is_dir() => d.clone(),
        (None, _) => {
            let dirs: Vec<PathBuf> = files.iter().map(|f| folder(f)).collect();
            if dirs.windows(2).any(|w| w[0] != w[1]) {
                bail!("the shard summaries are in different folders: say where the summary goes with --out");
            }
            dirs.first().cloned().unwrap_or_else(|| PathBuf::from("."))
        }
    };
    let merged = merge(&files, &out)?;
    let json = out.join("summary.json");
    let html = out.join("index.html");
    let mut check = tangent_core::io::Outputs::new();
    for f in &files {
        check.input(f);
    }
    check
        .output("summary.json", &json)
        .output("index.html", &html)
        .check()?;
    summary::write(&merged, &json)?;
    tangent_core::io::write_atomic(&html, super::html::page(&merged).as_bytes())?;
    let c = merged.counts;
    println!(
        "{} shards, {} jobs: {} done, {} skipped, {} failed; {} and {}",
        files.len(),
        merged.rows.len(),
        c.done,
        c.skipped,
        c.failed,
        json.display(),
        html.display()
    );
    super::failures(&merged, &json)
}
