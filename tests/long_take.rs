//! A long take in bounded memory: the peak memory of a retarget grows with the clip's length
//! by at most 20 KB a frame once the take is solved in windows. Each run is a fresh process
//! (`tangent bench long-run`) whose own high-water mark (`getrusage` max RSS) is read, so the
//! test is a ratio of memory to frames, not a timing.
//!
//! A control runs the same growth with windows off (the whole clip as one problem): there
//! memory grows by far more than the bound, so the measure can tell the two apart.

use std::process::Command;

/// Peak KB of one run of `frames` frames in `mode` with the settings `ron`.
fn peak_kb(frames: usize, mode: &str, ron: &str) -> (u64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let settings = dir.path().join("s.ron");
    std::fs::write(&settings, ron).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tangent"))
        .args(["bench", "long-run", "--frames", &frames.to_string()])
        .args(["--mode", mode, "--settings"])
        .arg(&settings)
        .args(["--source", "builtin:slim", "--motion", "builtin:clap"])
        .args(["--target", "builtin:heavy"])
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().rev().find(|l| l.starts_with('{')).unwrap();
    let row: serde_json::Value = serde_json::from_str(line).unwrap();
    (
        row["max_rss_kb"].as_u64().unwrap(),
        row["seconds"].as_f64().unwrap(),
    )
}

/// KB of peak memory per frame between `short` and `long` frames.
fn growth(short: usize, long: usize, mode: &str, ron: &str) -> f64 {
    let (a, ta) = peak_kb(short, mode, ron);
    let (b, tb) = peak_kb(long, mode, ron);
    let g = (b as f64 - a as f64) / (long - short) as f64;
    println!(
        "{mode}: {short} frames {a} KB ({ta:.1} s), {long} frames {b} KB ({tb:.1} s): {g:.1} KB a frame"
    );
    g
}

/// Windows of 120 frames from the first frame on; a few iterations, no check: what is held
/// per frame does not depend on how long each window is solved.
const WINDOWED: &str = "(windows: (whole_up_to: 0, frames: 120, overlap: 24), \
                        solve: (iterations: 3), do_no_harm: (enabled: false))";

#[test]
fn a_long_take_copies_and_solves_in_bounded_memory_per_frame() {
    let copy = growth(500, 2500, "copy", WINDOWED);
    let solve = growth(500, 2500, "solve", WINDOWED);
    assert!(copy <= 20.0, "copy: {copy:.1} KB a frame");
    assert!(solve <= 20.0, "solve: {solve:.1} KB a frame");
}

#[test]
fn without_windows_memory_grows_past_the_bound() {
    let whole = "(windows: (whole_up_to: 100000), solve: (iterations: 1), \
                 do_no_harm: (enabled: false))";
    let g = growth(200, 700, "solve", whole);
    assert!(g > 40.0, "whole clip: {g:.1} KB a frame");
}
