//! Frame-time figures of the editor: the UI thread's CPU clock, capped histories, and the
//! median / 95th percentile / worst the benchmark prints.

use std::time::Instant;

/// The editor's frame-time figures (ms), kept for the UI benchmark and the status bar.
#[derive(Clone, Debug, Default)]
pub struct FrameTiming {
    /// eframe's `cpu_usage` of recent frames: wall time of a frame from the start of
    /// `App::ui` to the end of painting, without waiting for vsync.
    pub frame_cpu_ms: Vec<f32>,
    /// The same, only frames drawn while the solver ran.
    pub frame_cpu_solving_ms: Vec<f32>,
    /// UI-thread CPU time per frame cycle (thread clock), frames drawn while solving.
    pub ui_thread_solving_ms: Vec<f32>,
    /// CPU time of the UI thread in [`eframe::App::ui`] (our code, egui's layout, recording
    /// and submitting the 3D views), frames drawn while the solver ran.
    pub app_ui_solving_ms: Vec<f32>,
    /// The thread clock at the start of the last frame (s).
    pub(crate) last_frame_start_cpu: Option<f64>,
}

/// Keep at most the last 100 000 figures.
pub(super) fn push_capped(v: &mut Vec<f32>, x: f32) {
    if v.len() >= 100_000 {
        v.drain(..50_000);
    }
    v.push(x);
}

/// CPU time of the calling thread (s): what the OS charged it, not wall time, so another
/// busy thread (the solver) does not inflate it.
pub(super) fn thread_cpu_s() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes into the timespec we own.
        let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0;
        if ok {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// Median, 95th percentile and worst UI frame CPU time (ms).
pub fn frame_stats(ms: &[f32]) -> Option<(f32, f32, f32)> {
    if ms.is_empty() {
        return None;
    }
    let mut v = ms.to_vec();
    v.sort_by(f32::total_cmp);
    let at = |q: f32| v[((v.len() - 1) as f32 * q).round() as usize];
    Some((at(0.5), at(0.95), *v.last().unwrap()))
}

pub(super) fn print_frame_stats(what: &str, ms: &[f32]) {
    match frame_stats(ms) {
        Some((median, p95, worst)) => println!(
            "ui frames ({what}): {} · per frame: median {median:.1} ms, 95th percentile {p95:.1} ms, worst {worst:.1} ms",
            ms.len()
        ),
        None => println!("ui frames ({what}): none measured"),
    }
}
