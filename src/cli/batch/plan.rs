//! The jobs of a batch: every (source, motion, target), with a stable id (the file names an
//! output takes), a stable hash, and the shard it belongs to.

use super::hash::{hex, Fnv};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Jobs in one batch (sources × motions × targets), checked before the list is built; raise it
/// here, then rebuild.
pub const MAX_JOBS: usize = 100_000;

/// One retarget of a batch.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    /// `motion__target` from the file names (`[A-Za-z0-9._-]`, others `_`); where two jobs
    /// would share it, each of them gets `-` and 8 hex digits of its paths' hash.
    pub id: String,
    pub source: PathBuf,
    pub motion: PathBuf,
    pub target: PathBuf,
    /// FNV-1a 64 of the three paths (as given) and the settings hash.
    pub hash: u64,
}

pub use super::summary::Shard;

/// Shards in one batch: more machines than any cluster gives one library.
pub const MAX_SHARDS: u32 = 100_000;

/// `--shard I/N`, 0 ≤ I < N ≤ [`MAX_SHARDS`]: this process runs the jobs whose id hashes to
/// `I` modulo `N`.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || {
        format!("--shard {s}: expected I/N with 0 ≤ I < N ≤ {MAX_SHARDS} (e.g. 0/4; I counts from 0, as SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX do)")
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let index: u32 = i.trim().parse().map_err(|_| bad())?;
    let count: u32 = n.trim().parse().map_err(|_| bad())?;
    if count == 0 || count > MAX_SHARDS || index >= count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// Whether `job` is `shard`'s: FNV-1a 64 of its id, modulo the count (the id, not the position
/// in the list: shards do not depend on file order).
pub fn owns(shard: Shard, job: &Job) -> bool {
    shard_of(&job.id, shard.count) == shard.index
}

/// The summary file a shard writes: `summary.shard-I-of-N.json`.
pub fn summary_name(shard: Shard) -> String {
    format!("summary.shard-{}-of-{}.json", shard.index, shard.count)
}

/// The shard (of `count`) a job id belongs to.
pub fn shard_of(id: &str, count: u32) -> u32 {
    (Fnv::default().write(id.as_bytes()).finish() % u64::from(count.max(1))) as u32
}

/// A file's stem for ids: `builtin:heavy` → `heavy`, `clips/002_10.bvh` → `002_10`.
fn stem(p: &Path) -> String {
    let text = p.to_string_lossy();
    let s = match text.strip_prefix(tangent_core::io::builtin::PREFIX) {
        Some(name) => name.to_string(),
        None => p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "file".into()),
    };
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Every (source, motion, target) in that order of nesting, refused over [`MAX_JOBS`]; ids made
/// unique without depending on the order of the lists.
pub fn jobs(
    sources: &[PathBuf],
    motions: &[PathBuf],
    targets: &[PathBuf],
    settings_hash: u64,
) -> anyhow::Result<Vec<Job>> {
    let n = sources
        .len()
        .saturating_mul(motions.len())
        .saturating_mul(targets.len());
    if n > MAX_JOBS {
        anyhow::bail!(
            "{} sources × {} motions × {} targets = {n} jobs, over the limit of {MAX_JOBS} (src/cli/batch/plan.rs); split the manifest",
            sources.len(),
            motions.len(),
            targets.len()
        );
    }
    let mut jobs = Vec::with_capacity(n);
    for s in sources {
        for m in motions {
            for t in targets {
                let mut h = Fnv::default();
                h.field(&s.to_string_lossy())
                    .field(&m.to_string_lossy())
                    .field(&t.to_string_lossy());
                let paths = h.finish();
                h.field(&hex(settings_hash));
                let base = if sources.len() > 1 {
                    format!("{}__{}__{}", stem(s), stem(m), stem(t))
                } else {
                    format!("{}__{}", stem(m), stem(t))
                };
                jobs.push((
                    base,
                    paths,
                    Job {
                        id: String::new(),
                        source: s.clone(),
                        motion: m.clone(),
                        target: t.clone(),
                        hash: h.finish(),
                    },
                ));
            }
        }
    }
    let mut count: HashMap<String, usize> = HashMap::new();
    for (base, _, _) in &jobs {
        *count.entry(base.to_ascii_lowercase()).or_default() += 1;
    }
    // Case-insensitively, as a file system on macOS or Windows compares names.
    Ok(jobs
        .into_iter()
        .map(|(base, paths, mut job)| {
            job.id = if count[&base.to_ascii_lowercase()] > 1 {
                format!("{base}-{:08x}", paths >> 32)
            } else {
                base
            };
            job
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> PathBuf {
        PathBuf::from(s)
    }

    #[test]
    fn ids_are_unique_and_do_not_depend_on_order() {
        let motions = [p("a/walk.bvh"), p("b/walk.bvh"), p("c/run.glb")];
        let targets = [p("builtin:heavy"), p("x/kid one.glb")];
        let jobs1 = jobs(&[p("builtin:slim")], &motions, &targets, 7).unwrap();
        let mut ids1: Vec<String> = jobs1.iter().map(|j| j.id.clone()).collect();
        assert!(ids1.contains(&"run__kid_one".to_string()), "{ids1:?}");
        assert!(
            ids1.iter().any(|i| i.starts_with("walk__heavy-")),
            "{ids1:?}"
        );
        let rev: Vec<PathBuf> = motions.iter().rev().cloned().collect();
        let jobs2 = jobs(&[p("builtin:slim")], &rev, &targets, 7).unwrap();
        let mut ids2: Vec<String> = jobs2.iter().map(|j| j.id.clone()).collect();
        ids1.sort();
        ids2.sort();
        assert_eq!(ids1, ids2);
        ids1.dedup();
        assert_eq!(ids1.len(), 6);
        // The settings change every hash, not the ids.
        let jobs3 = jobs(&[p("builtin:slim")], &motions, &targets, 8).unwrap();
        assert!(jobs1
            .iter()
            .zip(&jobs3)
            .all(|(a, b)| a.id == b.id && a.hash != b.hash));
    }

    #[test]
    fn shards_split_the_jobs_once_each() {
        let motions: Vec<PathBuf> = (0..40).map(|i| p(&format!("m{i}.bvh"))).collect();
        let all = jobs(&[p("s.glb")], &motions, &[p("t.glb")], 0).unwrap();
        let shards: Vec<Shard> = (0..3)
            .map(|i| parse_shard(&format!("{i}/3")).unwrap())
            .collect();
        for j in &all {
            assert_eq!(shards.iter().filter(|s| owns(**s, j)).count(), 1);
        }
        // Each shard gets some.
        assert!(shards.iter().all(|s| all.iter().any(|j| owns(*s, j))));
        assert!(parse_shard("3/3").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("1").is_err());
        assert_eq!(summary_name(shards[2]), "summary.shard-2-of-3.json");
        assert_eq!(shard_of("clap__heavy", 1), 0);
    }

    #[test]
    fn too_many_jobs_are_refused_before_the_list_is_built() {
        let many: Vec<PathBuf> = (0..1000).map(|i| p(&format!("{i}.bvh"))).collect();
        let e = jobs(&many, &many, &[p("t.glb")], 0).unwrap_err();
        assert!(e.to_string().contains("1000000 jobs"), "{e}");
    }
}
