//! A batch's progress: jobs done, skipped, failed and left, and the time left. A bar on a
//! terminal (one line per finished job on stderr otherwise, for logs), or JSON lines on
//! stdout (`--progress json`), one object per event.

use serde_json::json;
use std::io::Write;
use std::time::Instant;

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressMode {
    /// A bar on a terminal; without one, a line per job done or failed on stderr.
    Bar,
    /// One JSON object per line on stdout: `plan`, `started`, `done`, `skipped`, `failed`,
    /// `finished`.
    Json,
    /// Nothing but the last line.
    None,
}

/// What happened to one job.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    Started,
    Done,
    Skipped,
    Failed,
}

impl Event {
    fn name(self) -> &'static str {
        match self {
            Event::Started => "started",
            Event::Done => "done",
            Event::Skipped => "skipped",
            Event::Failed => "failed",
        }
    }
}

/// Counts and clock of a running batch.
pub struct Progress {
    mode: ProgressMode,
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    pub total: usize,
    pub done: usize,
    pub skipped: usize,
    pub failed: usize,
    /// Jobs that ran to an end (done or failed) in this run: the rate the time left uses.
    ran: usize,
}

impl Progress {
    pub fn new(mode: ProgressMode, total: usize) -> Progress {
        let bar = (mode == ProgressMode::Bar).then(|| {
            crate::cli::bar(
                total as u64,
                "{msg} [{bar:30}] {pos}/{len} jobs, {elapsed} elapsed",
            )
        });
        Progress {
            mode,
            bar,
            start: Instant::now(),
            total,
            done: 0,
            skipped: 0,
            failed: 0,
            ran: 0,
        }
    }

    pub fn elapsed_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    pub fn left(&self) -> usize {
        self.total
            .saturating_sub(self.done + self.skipped + self.failed)
    }

    /// Seconds left at the rate of the jobs finished so far in this run (`None` before the
    /// first).
    pub fn eta_s(&self) -> Option<f64> {
        (self.ran > 0).then(|| self.elapsed_s() / self.ran as f64 * self.left() as f64)
    }

    /// The plan, before any job: `line` for people, `fields` as the first JSON line.
    pub fn plan(&self, line: &str, fields: serde_json::Value) {
        if self.mode == ProgressMode::Json {
            let mut v = json!({"event": "plan", "total": self.total});
            if let (Some(o), Some(extra)) = (v.as_object_mut(), fields.as_object()) {
                o.extend(extra.clone());
            }
            emit(&v);
        } else if self.mode == ProgressMode::Bar {
            self.line(line);
        }
    }

    /// `job` had `event`; `detail` is the error of a failure or the measures' line of a job
    /// done; `seconds` the job's wall time.
    pub fn event(&mut self, event: Event, job: &str, detail: Option<&str>, seconds: Option<f64>) {
        match event {
            Event::Started => {}
            Event::Done => {
                self.done += 1;
                self.ran += 1;
            }
            Event::Skipped => self.skipped += 1,
            Event::Failed => {
                self.failed += 1;
                self.ran += 1;
            }
        }
        match self.mode {
            ProgressMode::Json => {
                let mut v = json!({
                    "event": event.name(),
                    "job": job,
                    "done": self.done,
                    "skipped": self.skipped,
                    "failed": self.failed,
                    "left": self.left(),
                    "total": self.total,
                    "elapsed_s": round3(self.elapsed_s()),
                    "eta_s": self.eta_s().map(round3),
                });
                if let Some(o) = v.as_object_mut() {
                    if let Some(s) = seconds {
                        o.insert("seconds".into(), json!(round3(s)));
                    }
                    if event == Event::Failed {
                        o.insert("error".into(), json!(detail));
                    }
                }
                emit(&v);
            }
            ProgressMode::Bar => {
                // Skipped jobs are counted in the plan's line, not listed one by one.
                if !matches!(event, Event::Started | Event::Skipped) {
                    let secs = seconds.map_or(String::new(), |s| format!(" ({s:.1} s)"));
                    let what = detail.map_or(String::new(), |d| format!(": {d}"));
                    self.line(&format!("{} {job}{secs}{what}", event.name()));
                }
                if let Some(b) = &self.bar {
                    b.set_position((self.done + self.skipped + self.failed) as u64);
                    let eta = self
                        .eta_s()
                        .map_or(String::new(), |s| format!(", about {:.0} s left", s.ceil()));
                    b.set_message(format!(
                        "{} done, {} skipped, {} failed, {} to go{eta}",
                        self.done,
                        self.skipped,
                        self.failed,
                        self.left()
                    ));
                }
            }
            ProgressMode::None => {}
        }
    }

    /// The last event: counts, the wall time and the process's peak memory.
    pub fn finish(&self, summary: &str, max_rss_kb: u64) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if self.mode == ProgressMode::Json {
            emit(&json!({
                "event": "finished",
                "done": self.done,
                "skipped": self.skipped,
                "failed": self.failed,
                "total": self.total,
                "elapsed_s": round3(self.elapsed_s()),
                "max_rss_kb": max_rss_kb,
                "summary": summary,
            }));
        }
    }

    /// A line above the bar (or on stderr without a terminal).
    fn line(&self, text: &str) {
        match &self.bar {
            Some(b) if !b.is_hidden() => b.println(text),
            _ => eprintln!("{text}"),
        }
    }
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// One JSON line on stdout, flushed (a reader sees each event as it happens).
fn emit(v: &serde_json::Value) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{v}");
    let _ = out.flush();
}
