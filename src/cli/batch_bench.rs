//! `tangent bench batch`: the same jobs run by `tangent batch` side by side (its default plan)
//! and one after another (one job in flight with every thread, as single retargets would run),
//! each in a fresh process into an empty folder: jobs per minute, the speed-up, the CPU the
//! run kept busy and its peak memory (the batch process's own `getrusage` max RSS, which it
//! prints in its last JSON line).

use std::path::{Path, PathBuf};
use std::time::Instant;
use tangent_core::io::builtin;

/// One set of jobs: its name and the `tangent batch` flags that make it.
struct Set {
    name: String,
    source: PathBuf,
    motions: Vec<PathBuf>,
    targets: Vec<PathBuf>,
}

/// How a set is run.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// `tangent batch`'s default plan.
    Batch,
    /// One job in flight with every core in its solve, as single retargets would run.
    OneAfterAnother,
    /// One job in flight with one thread.
    OneThread,
}

impl Mode {
    const ALL: [Mode; 3] = [Mode::Batch, Mode::OneAfterAnother, Mode::OneThread];

    fn name(self) -> &'static str {
        match self {
            Mode::Batch => "batch (its default plan)",
            Mode::OneAfterAnother => "one after another, all threads each",
            Mode::OneThread => "one after another, 1 thread each",
        }
    }

    fn flags(self, cores: usize) -> Vec<String> {
        let one = |t: usize| {
            ["--jobs", "1", "--threads-per-job", &t.to_string()]
                .map(String::from)
                .to_vec()
        };
        match self {
            Mode::Batch => Vec::new(),
            Mode::OneAfterAnother => one(cores),
            Mode::OneThread => one(1),
        }
    }
}

/// The built-in motions (`assets/motions/*.glb`) onto the three built-in bodies, and, with
/// `../shared/data`, three CMU takes worn by the MakeHuman CMU body onto two MakeHuman bodies.
fn sets(shared: &Path) -> Vec<Set> {
    let mut sets = vec![Set {
        name: "built-in: 6 motions × 3 bodies".into(),
        source: "builtin:slim".into(),
        motions: vec![builtin::assets_dir().join("motions").join("*.glb")],
        targets: ["builtin:slim", "builtin:heavy", "builtin:child"]
            .map(PathBuf::from)
            .to_vec(),
    }];
    let c = shared.join("characters");
    let m = shared.join("motions");
    if shared.is_dir() {
        sets.push(Set {
            name: "shared: CMU 002_01, 005_02, 005_03 × 2 MakeHuman bodies".into(),
            source: c.join("MH_adult_male_cmu_rig.glb"),
            motions: ["002_01.bvh", "005_02.bvh", "005_03.bvh"]
                .map(|f| m.join(f))
                .to_vec(),
            targets: [
                "MH_child_mixamo_rig.glb",
                "MH_short_heavy_female_game_engine_rig.glb",
            ]
            .map(|f| c.join(f))
            .to_vec(),
        });
    } else {
        eprintln!(
            "{}: no shared data; only the built-in set is run",
            shared.display()
        );
    }
    sets
}

/// What one run measured.
struct Measured {
    jobs: u64,
    seconds: f64,
    cpu_seconds: f64,
    max_rss_kb: u64,
    plan: String,
    load: f64,
}

/// CPU seconds (user + system) of the children waited for so far.
fn children_cpu_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut u) } != 0 {
        return 0.0;
    }
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// The 1-minute load average (`/proc/loadavg`; 0 where there is none).
fn load_average() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(0.0)
}

/// Run `set` in `mode` in a fresh `tangent batch` into an empty folder.
fn run_set(set: &Set, mode: Mode, cores: usize) -> anyhow::Result<Measured> {
    let dir = tempfile::tempdir()?;
    let join = |v: &[PathBuf]| {
        v.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let flags = mode.flags(cores);
    let load = load_average();
    let cpu0 = children_cpu_s();
    let t = Instant::now();
    let out = std::process::Command::new(std::env::current_exe()?)
        .arg("batch")
        .arg("--source")
        .arg(&set.source)
        .arg("--motions")
        .arg(join(&set.motions))
        .arg("--targets")
        .arg(join(&set.targets))
        .arg("--out")
        .arg(dir.path())
        .args(["--progress", "json"])
        .args(&flags)
        .output()?;
    let seconds = t.elapsed().as_secs_f64();
    let cpu_seconds = children_cpu_s() - cpu0;
    if !out.status.success() {
        anyhow::bail!(
            "{} {}: {}",
            set.name,
            flags.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = |event: &str| -> anyhow::Result<serde_json::Value> {
        text.lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .find(|v| v["event"] == event)
            .ok_or_else(|| anyhow::anyhow!("{}: no `{event}` line", set.name))
    };
    let plan = line("plan")?;
    let finished = line("finished")?;
    Ok(Measured {
        jobs: finished["done"].as_u64().unwrap_or(0),
        seconds,
        cpu_seconds,
        max_rss_kb: finished["max_rss_kb"].as_u64().unwrap_or(0),
        plan: format!("{} × {}", plan["jobs_in_flight"], plan["threads_per_job"]),
        load,
    })
}

/// The table: every set in every mode.
pub fn run(shared: Option<&Path>) -> anyhow::Result<String> {
    let shared = shared
        .map(Path::to_path_buf)
        .unwrap_or_else(super::fidelity_bench::default_shared);
    let cores = super::batch::schedule::cores();
    let mut out = format!(
        "Each row is a fresh `tangent batch` process into an empty folder, with the default \
         settings: load, solve, check, measure, GLB, report and thumbnail per job, then the \
         summary. *Batch* is its default plan (jobs in flight × threads per job ≈ {cores} \
         cores); *one after another* is `--jobs 1` with every thread in each solve (as single \
         `tangent retarget` runs would be) and with one. Speed-up is over one after another \
         with all threads. CPU use is the process's user + system time over its wall time \
         (cores kept busy); peak memory its own `getrusage` max RSS; load is the machine's \
         1-minute load average when the row started ({cores} cores: above {cores} the machine \
         was shared).\n\n\
         | set | mode | jobs × threads | jobs | seconds | jobs / min | speed-up | CPU use (cores) | peak MB | load |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    for set in sets(&shared) {
        let mut rows = Vec::new();
        for mode in Mode::ALL {
            let name = mode.name();
            let m = run_set(&set, mode, cores)?;
            eprintln!(
                "{}, {name}: {} jobs in {:.1} s, {} MB",
                set.name,
                m.jobs,
                m.seconds,
                m.max_rss_kb / 1024
            );
            rows.push((name, m));
        }
        let base = rows[1].1.seconds;
        for (name, m) in &rows {
            out += &format!(
                "| {} | {name} | {} | {} | {:.1} | {:.1} | {:.2} × | {:.2} | {:.0} | {:.1} |\n",
                set.name,
                m.plan,
                m.jobs,
                m.seconds,
                m.jobs as f64 / m.seconds * 60.0,
                base / m.seconds,
                m.cpu_seconds / m.seconds,
                m.max_rss_kb as f64 / 1024.0,
                m.load
            );
        }
    }
    Ok(out)
}
