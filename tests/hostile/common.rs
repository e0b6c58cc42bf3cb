//! Running the release-style binary under the limits the issue states: 4 GB of address space
//! and a few seconds, and checking that it fails with one clear error line.

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// Address space the binary may use (the issue's `ulimit -v 4000000`), bytes.
pub const MEMORY: u64 = 4_000_000 * 1024;
/// Wall-clock time one hostile case may take (debug-profile test builds are slower than the
/// release binary the issue timed, so this is generous), seconds.
pub const SECONDS: u64 = 60;

/// Run `tangent ARGS` with its address space limited to [`MEMORY`] and a kill after
/// [`SECONDS`]; returns the output and the time it took.
pub fn tangent(args: &[&str]) -> (Output, Duration) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tangent"));
    cmd.args(args).env(
        "TANGENT_CONFIG_DIR",
        std::env::temp_dir().join("tangent-hostile-config"),
    );
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: MEMORY,
                rlim_max: MEMORY,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run tangent");
    // A watchdog: a hang is a failure, not a stuck test run.
    let pid = child.id();
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = done.clone();
    std::thread::spawn(move || {
        let until = Instant::now() + Duration::from_secs(SECONDS);
        while Instant::now() < until {
            if flag.load(std::sync::atomic::Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        unsafe {
            libc::kill(pid as i32, libc::SIGKILL);
        }
    });
    let _ = &mut child;
    let out = child.wait_with_output().expect("wait for tangent");
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    (out, start.elapsed())
}

/// The command fails, within the limits, with an `error:` line that names `file` and contains
/// each of `what`; it never panics, aborts or is killed. Returns the error line.
pub fn fails_naming(args: &[&str], file: &str, what: &[&str]) -> String {
    let (out, took) = tangent(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        took < Duration::from_secs(SECONDS),
        "{args:?} hung (killed after {took:?}): {err}"
    );
    assert!(!out.status.success(), "{args:?} succeeded: {err}");
    assert_eq!(
        out.status.code(),
        Some(1),
        "{args:?} did not exit 1 (a panic is 101, an abort or a kill has no code): {err}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("{args:?}: no error line: {err}"))
        .to_string();
    assert!(
        line.contains(file),
        "{args:?}: the error does not name {file}: {line}"
    );
    for w in what {
        assert!(
            line.contains(w),
            "{args:?}: the error does not say '{w}': {line}"
        );
    }
    line
}

/// Write `bytes` to `dir/name`; returns the path as a string.
pub fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.display().to_string()
}

pub use tangent_testkit::{glb_join, glb_split};

/// The built-in clap motion (the slim body with one animation), split into JSON and binary.
pub fn clap() -> (serde_json::Value, Vec<u8>) {
    let path = tangent_core::io::builtin::assets_dir().join("motions/clap.glb");
    glb_split(&std::fs::read(path).unwrap())
}

/// `tangent retarget` in copy mode of the built-in clap, worn by the slim body, onto `target`,
/// written to `out`: the command the output cases run.
pub fn copy_onto(target: &str, out: &str) -> Vec<String> {
    [
        "retarget",
        "--source",
        "builtin:slim",
        "--motion",
        "builtin:clap",
        "--target",
        target,
        "--mode",
        "copy",
        "--out",
        out,
    ]
    .map(String::from)
    .to_vec()
}

/// The arguments as `&str`, for [`tangent`] and [`fails_naming`].
pub fn strs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}
