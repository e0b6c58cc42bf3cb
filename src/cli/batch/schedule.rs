//! How a batch uses the machine: jobs in flight × threads per job ≈ cores, and a memory budget
//! that a job's estimate must fit in before its solve starts.

use std::sync::{Condvar, Mutex};
use tangent_core::retarget::problem::RetargetSettings;

/// Jobs in flight and the threads each job's solve gets (its own rayon pool).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Plan {
    pub jobs: usize,
    pub threads_per_job: usize,
    pub cores: usize,
}

/// Threads one batch may start in all: far more than cores on any machine.
pub const MAX_THREADS: usize = 1024;

/// The cores this process may use (its CPU affinity and cgroup quota, as std reads them).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Fill `cores` with `to_run` jobs: one job per core with one thread each by default (a batch
/// gains more from whole jobs side by side than from threads inside one solve: its serial
/// parts, loading, pair selection, the check, export and the thumbnail, do not share); with
/// fewer jobs than cores, the spare cores go to the jobs' solves. `--jobs` and
/// `--threads-per-job` each fix one side and the other fills the cores.
pub fn plan(
    cores: usize,
    to_run: usize,
    jobs: Option<usize>,
    threads: Option<usize>,
) -> anyhow::Result<Plan> {
    let cores = cores.max(1);
    for (flag, v) in [("--jobs", jobs), ("--threads-per-job", threads)] {
        if let Some(v) = v {
            if v == 0 || v > MAX_THREADS {
                anyhow::bail!("{flag} {v}: must be 1 to {MAX_THREADS}");
            }
        }
    }
    let (j, t) = match (jobs, threads) {
        (Some(j), Some(t)) => (j, t),
        (Some(j), None) => (j, (cores / j).max(1)),
        (None, Some(t)) => ((cores / t).max(1), t),
        (None, None) => {
            let j = cores.min(to_run.max(1));
            (j, (cores / j).max(1))
        }
    };
    if j.saturating_mul(t) > MAX_THREADS {
        anyhow::bail!("--jobs {j} × --threads-per-job {t}: at most {MAX_THREADS} threads in all");
    }
    Ok(Plan {
        jobs: j.min(to_run.max(1)),
        threads_per_job: t,
        cores,
    })
}

/// What every job holds besides its frames (bytes): the bodies with their meshes, the sensors'
/// ray structures, the arm parts of the penetration measure, the thumbnail.
pub const JOB_BASE_BYTES: u64 = 96 << 20;
/// Bytes per frame of a whole-clip solve at the paper's density (4 × 4 sensors per bone,
/// L = 20), from `docs/benchmarks.md` (Solver speed, bytes per frame: 194 KB, 160 KB of it the
/// source's DMI field and flags, which grow with the pairs), rounded up.
pub const FIELD_BYTES_PER_FRAME: u64 = 165_000;
pub const OTHER_BYTES_PER_FRAME: u64 = 40_000;
/// Bytes per frame held for the whole clip of a take solved in windows (4.4 KB measured).
pub const WINDOWED_BYTES_PER_FRAME: u64 = 6_000;
/// Bytes per joint-frame of the clips a scene holds (performer, source, copy, solved: 28 B a
/// joint-frame each).
pub const CLIP_BYTES_PER_JOINT_FRAME: u64 = 4 * 28;

/// The memory a job is expected to take at its peak (bytes): the base, the clips, and the
/// solve's per-frame structures (whole, or `threads` windows in flight for a long take), the
/// field scaled with the density the settings ask for.
pub fn job_bytes(frames: usize, joints: usize, settings: &RetargetSettings, threads: usize) -> u64 {
    let s = &settings.perception.sensors;
    let density = f64::from(s.l_count.saturating_mul(s.phi_count)) / 16.0
        * f64::from(settings.perception.pairs.targets_per_part)
        / 20.0;
    let per_frame = (FIELD_BYTES_PER_FRAME as f64 * density) as u64 + OTHER_BYTES_PER_FRAME;
    let frames = frames as u64;
    let clips = frames
        .saturating_mul(joints as u64)
        .saturating_mul(CLIP_BYTES_PER_JOINT_FRAME);
    let solve = if settings.windows.applies(frames as usize) {
        let window = settings.windows.frames as u64;
        per_frame
            .saturating_mul(window)
            .saturating_mul(threads.max(1) as u64)
            .saturating_add(frames.saturating_mul(WINDOWED_BYTES_PER_FRAME))
    } else {
        per_frame.saturating_mul(frames)
    };
    JOB_BASE_BYTES.saturating_add(clips).saturating_add(solve)
}

/// Used when the available memory cannot be read (not Linux): 4 GiB.
pub const FALLBACK_BUDGET_BYTES: u64 = 4 << 30;

/// The memory jobs may hold together (bytes): three quarters of `MemAvailable` in
/// `/proc/meminfo` at the start, else [`FALLBACK_BUDGET_BYTES`].
pub fn memory_budget() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| mem_available(&t))
        .map_or(FALLBACK_BUDGET_BYTES, |b| b / 4 * 3)
}

/// `MemAvailable` of a `/proc/meminfo` text, bytes.
fn mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb.saturating_mul(1024))
}

/// A memory budget shared by the jobs in flight, handed out first come, first served: a job
/// waits until its estimate fits beside the others (one larger than the whole budget runs
/// alone), and a job that waits is not overtaken by later, smaller ones.
pub struct Budget {
    total: u64,
    state: Mutex<BudgetState>,
    changed: Condvar,
}

#[derive(Default)]
struct BudgetState {
    used: u64,
    next_ticket: u64,
    serving: u64,
}

impl Budget {
    pub fn new(total: u64) -> Budget {
        Budget {
            total,
            state: Mutex::new(BudgetState::default()),
            changed: Condvar::new(),
        }
    }

    pub fn total(&self) -> u64 {
        self.total
    }

    /// Wait for `bytes` of the budget; give them back by dropping the grant.
    pub fn acquire(&self, bytes: u64) -> Grant<'_> {
        let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
        let ticket = s.next_ticket;
        s.next_ticket += 1;
        while s.serving != ticket || (s.used > 0 && s.used.saturating_add(bytes) > self.total) {
            s = self.changed.wait(s).unwrap_or_else(|p| p.into_inner());
        }
        s.serving += 1;
        s.used = s.used.saturating_add(bytes);
        self.changed.notify_all();
        Grant {
            budget: self,
            bytes,
        }
    }
}

/// Bytes held of a [`Budget`] until dropped.
pub struct Grant<'a> {
    budget: &'a Budget,
    bytes: u64,
}

impl Drop for Grant<'_> {
    fn drop(&mut self) {
        let mut s = self.budget.state.lock().unwrap_or_else(|p| p.into_inner());
        s.used = s.used.saturating_sub(self.bytes);
        self.budget.changed.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::Arc;

    #[test]
    fn jobs_times_threads_fill_the_cores() {
        let p = plan(2, 18, None, None).unwrap();
        assert_eq!((p.jobs, p.threads_per_job), (2, 1));
        let p = plan(16, 3, None, None).unwrap();
        assert_eq!((p.jobs, p.threads_per_job), (3, 5));
        let p = plan(2, 18, Some(1), None).unwrap();
        assert_eq!((p.jobs, p.threads_per_job), (1, 2));
        let p = plan(8, 18, None, Some(4)).unwrap();
        assert_eq!((p.jobs, p.threads_per_job), (2, 4));
        assert!(plan(2, 18, Some(0), None).is_err());
        assert!(plan(2, 18, Some(1000), Some(1000)).is_err());
    }

    #[test]
    fn the_estimate_follows_the_frames_and_a_long_take_is_bounded_by_its_windows() {
        let s = RetargetSettings::default();
        let short = job_bytes(300, 100, &s, 1);
        assert!(short > JOB_BASE_BYTES + 300 * 190_000, "{short}");
        let whole_2400 = job_bytes(2400, 100, &s, 1);
        let windowed_20000 = job_bytes(20_000, 100, &s, 1);
        assert!(
            windowed_20000 < whole_2400,
            "{windowed_20000} vs {whole_2400}"
        );
        let mut dense = s.clone();
        dense.perception.sensors.l_count = 8;
        dense.perception.sensors.phi_count = 8;
        assert!(job_bytes(300, 100, &dense, 1) > 3 * (short - JOB_BASE_BYTES));
        assert_eq!(
            mem_available("MemTotal: 10 kB\nMemAvailable:   2048 kB\n"),
            Some(2 << 20)
        );
    }

    #[test]
    fn the_budget_holds_jobs_to_its_total_and_lets_a_big_one_run_alone() {
        let budget = Arc::new(Budget::new(100));
        let used = Arc::new(AtomicU64::new(0));
        let peak = Arc::new(AtomicU64::new(0));
        let threads: Vec<_> = [60u64, 50, 30, 250, 20, 70]
            .into_iter()
            .map(|bytes| {
                let (budget, used, peak) = (budget.clone(), used.clone(), peak.clone());
                std::thread::spawn(move || {
                    let _g = budget.acquire(bytes);
                    let now = used.fetch_add(bytes, Ordering::SeqCst) + bytes;
                    peak.fetch_max(if bytes > 100 { 0 } else { now }, Ordering::SeqCst);
                    if bytes > 100 {
                        // Alone.
                        assert_eq!(now, bytes);
                    }
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    used.fetch_sub(bytes, Ordering::SeqCst);
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        assert!(peak.load(Ordering::SeqCst) <= 100);
    }
}
