//! A batch's summary (`tangent batch`, docs/batch.md): one row per job with its status, the measures of copy and solved, the
//! copy's fidelity and the files it wrote, sorted worst first; `summary.json` for tools (and
//! the editor's review queue), `index.html` for people. Rows come from each job's report as
//! written on disk, so a job run now and one skipped because it ran before give the same row.

use crate::io::{FileError, FileErrorKind};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The summary's `format` and `version`: readers check both.
pub const FORMAT: &str = "tangent-batch-summary";
pub const VERSION: u32 = 1;

/// How rows are sorted, in words (the summary and the page say it).
pub const ORDER: &str = "worst first: failed jobs first (by id); then the most penetration the \
    solved clip has beyond the source's own (solved penetration % less the source's, highest \
    first: a motion whose performer already touches itself is not flagged for it); then the \
    largest contact error left in the solved clip; then by id";

/// `--shard I/N`: one process runs the jobs whose id hashes to `I` modulo `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

/// A hash as the summary and the reports write it: 16 lower-case hex digits.
pub fn hex(h: u64) -> String {
    format!("{h:016x}")
}

/// A whole batch, or one shard of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The version of Tangent that wrote it.
    pub tangent: String,
    /// The settings preset as given (`null`: the defaults).
    pub settings: Option<String>,
    /// FNV-1a 64 of the settings (as JSON), 16 hex digits.
    pub settings_hash: String,
    /// FNV-1a 64 over every job hash of the whole batch (all shards), sorted: shards of one
    /// batch share it.
    pub plan_hash: String,
    /// Jobs in the whole batch (all shards).
    pub jobs_total: usize,
    /// The shard this summary is of (`null`: the whole batch, run at once or merged).
    pub shard: Option<Shard>,
    /// [`ORDER`].
    pub order: String,
    /// The folder the batch ran in (absolute), which the rows' relative paths are relative
    /// to; `null` when unknown (an older summary).
    #[serde(default)]
    pub ran_in: Option<String>,
    pub counts: Counts,
    pub rows: Vec<Row>,
}

/// Rows by status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    pub done: usize,
    pub skipped: usize,
    pub failed: usize,
}

impl Counts {
    pub fn of(rows: &[Row]) -> Counts {
        let mut c = Counts::default();
        for r in rows {
            match r.status {
                Status::Done => c.done += 1,
                Status::Skipped => c.skipped += 1,
                Status::Failed => c.failed += 1,
            }
        }
        c
    }
}

/// What became of a job.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Run now.
    Done,
    /// Its outputs were there, made from the same inputs and settings: not run again.
    Skipped,
    /// It stopped with `error`.
    Failed,
}

/// One job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub id: String,
    /// The job hash (paths and settings), 16 hex digits.
    pub hash: String,
    /// The inputs as the manifest or the flags named them (folders expanded), as the job's
    /// report names them.
    pub source_file: String,
    pub motion_file: String,
    pub target_file: String,
    pub status: Status,
    /// The contents of its inputs: the FNV-1a 64 of the source, motion and target files as
    /// the job's report stamps them, `source/motion/target` (`null` for a failed job). A mark
    /// in the review queue is for these contents: an input re-exported at the same path
    /// reads as not reviewed.
    #[serde(default)]
    pub input_hashes: Option<String>,
    /// Why it failed: the error, naming the file at fault.
    pub error: Option<String>,
    pub frames: Option<usize>,
    pub fps: Option<f64>,
    /// The source body's own measures (wearing the motion), the skeletal copy's, and the
    /// solved clip's. The source has no contact error, pose change or floor against itself.
    pub source: Option<RowMeasures>,
    pub copy: Option<RowMeasures>,
    pub solved: Option<RowMeasures>,
    /// Solver iterations (the coarse level's not counted).
    pub iterations: Option<usize>,
    /// Frames the check after the solve blended back towards the copy.
    pub blended_frames: Option<usize>,
    /// Set when the check gave the whole clip back to the copy: the clip measure that missed.
    pub fell_back_to_copy: Option<String>,
    /// Wall time of the job (s): load, solve, check, measure, export, thumbnail; for a skipped
    /// job the time it took when it ran.
    pub seconds: Option<f64>,
    /// Outputs, relative to the summary's folder.
    pub glb: Option<String>,
    pub report: Option<String>,
    pub thumbnail: Option<String>,
    /// The frame the thumbnail shows: the copy's worst penetration.
    pub thumbnail_frame: Option<usize>,
}

/// One clip's measures (as the report has them, METHOD.md §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowMeasures {
    /// Share of arm vertices inside the body (%), over the clip.
    pub penetration_pct: f64,
    /// Hand contact error (squared arm radii).
    pub contact_error: Option<f64>,
    /// Mean rotation change from the copy (°; 0 for the copy).
    pub pose_change_deg: Option<f64>,
    /// Mean joint acceleration (m/s²).
    pub jitter: f64,
    /// Feet's horizontal speed while the source plants them (cm/s).
    pub foot_skating_cm_s: Option<f64>,
    /// The lowest foot point against the copy's: mean floating and sinking (cm).
    pub floating_cm: Option<f64>,
    pub sinking_cm: Option<f64>,
    /// How faithfully the clip follows the performer.
    pub fidelity: Option<RowFidelity>,
}

/// Bone direction error against the performer (°) and the limbs wrung.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowFidelity {
    pub mean_deg: f64,
    pub p95_deg: f64,
    pub max_deg: f64,
    pub wrung: Vec<String>,
}

fn f(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

impl RowMeasures {
    /// From a report's `copy` or `solved` object.
    pub fn from_json(m: &Value) -> Option<RowMeasures> {
        let floor = m.get("floor");
        Some(RowMeasures {
            penetration_pct: f(m, "penetration_pct")?,
            contact_error: f(m, "contact_error"),
            pose_change_deg: f(m, "pose_change_deg"),
            jitter: f(m, "jitter")?,
            foot_skating_cm_s: f(m, "foot_skating_cm_s"),
            floating_cm: floor.and_then(|x| f(x, "floating_cm")),
            sinking_cm: floor.and_then(|x| f(x, "sinking_cm")),
            fidelity: m.get("fidelity").and_then(|x| {
                Some(RowFidelity {
                    mean_deg: f(x, "mean_deg")?,
                    p95_deg: f(x, "p95_deg")?,
                    max_deg: f(x, "max_deg")?,
                    wrung: x
                        .get("wrung")
                        .and_then(Value::as_array)
                        .map(|a| {
                            a.iter()
                                .filter_map(|s| s.as_str().map(String::from))
                                .collect()
                        })
                        .unwrap_or_default(),
                })
            }),
        })
    }
}

/// What a row needs of its job besides the report.
pub struct RowJob<'a> {
    pub id: &'a str,
    pub hash: u64,
    pub source: &'a str,
    pub motion: &'a str,
    pub target: &'a str,
}

impl Row {
    /// A failed job's row.
    pub fn failed(job: &RowJob, error: String, seconds: Option<f64>) -> Row {
        Row {
            id: job.id.into(),
            hash: hex(job.hash),
            source_file: job.source.into(),
            motion_file: job.motion.into(),
            target_file: job.target.into(),
            status: Status::Failed,
            input_hashes: None,
            error: Some(error),
            frames: None,
            fps: None,
            source: None,
            copy: None,
            solved: None,
            iterations: None,
            blended_frames: None,
            fell_back_to_copy: None,
            seconds,
            glb: None,
            report: None,
            thumbnail: None,
            thumbnail_frame: None,
        }
    }

    /// A finished job's row from its report as written (`report`, parsed) and its files'
    /// names; `None` when the report lacks the measures.
    pub fn from_report(
        job: &RowJob,
        status: Status,
        report: &Value,
        files: [&str; 3],
    ) -> Option<Row> {
        let u = |v: Option<&Value>| v.and_then(Value::as_u64).map(|x| x as usize);
        let harm = report.get("do_no_harm");
        let inputs = report.get("batch").and_then(|b| b.get("inputs"));
        let input_hashes = inputs.and_then(|i| {
            let h = |k: &str| i.get(k).and_then(Value::as_str);
            Some(format!(
                "{}/{}/{}",
                h("source")?,
                h("motion")?,
                h("target")?
            ))
        });
        Some(Row {
            status,
            input_hashes,
            error: None,
            frames: u(report.get("frames")),
            fps: f(report, "fps"),
            source: report.get("source").and_then(RowMeasures::from_json),
            copy: Some(RowMeasures::from_json(report.get("copy")?)?),
            solved: Some(RowMeasures::from_json(report.get("solved")?)?),
            iterations: u(report.get("iterations")),
            blended_frames: u(harm.and_then(|h| h.get("blended_frames"))),
            fell_back_to_copy: harm
                .and_then(|h| h.get("whole_clip"))
                .and_then(Value::as_str)
                .map(String::from),
            seconds: f(report, "seconds"),
            glb: Some(files[0].into()),
            report: Some(files[1].into()),
            thumbnail: Some(files[2].into()),
            thumbnail_frame: u(report.get("batch").and_then(|b| b.get("thumbnail_frame"))),
            ..Row::failed(job, String::new(), None)
        })
    }

    /// What a review mark of this job is for: the job (paths and settings) and its inputs'
    /// contents.
    pub fn review_key(&self) -> String {
        match &self.input_hashes {
            Some(i) => format!("{}/{i}", self.hash),
            None => self.hash.clone(),
        }
    }

    /// The solved clip's measures, else the copy's.
    fn result(&self) -> Option<&RowMeasures> {
        self.solved.as_ref().or(self.copy.as_ref())
    }

    /// Penetration the result has beyond the source's own (points).
    pub fn excess_penetration(&self) -> f64 {
        let own = self.source.as_ref().map_or(0.0, |m| m.penetration_pct);
        self.result().map_or(0.0, |m| m.penetration_pct - own)
    }
}

/// Sort `rows` worst first ([`ORDER`]).
pub fn sort_worst_first(rows: &mut [Row]) {
    let key = |r: &Row| {
        (
            r.status != Status::Failed,
            r.excess_penetration(),
            r.result().and_then(|m| m.contact_error).unwrap_or(0.0),
        )
    };
    rows.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(kb.1.total_cmp(&ka.1))
            .then(kb.2.total_cmp(&ka.2))
            .then_with(|| a.id.cmp(&b.id))
    });
}

/// The summary of `rows` (sorted here).
pub fn summary(
    mut rows: Vec<Row>,
    settings: Option<String>,
    settings_hash: u64,
    plan_hash: u64,
    jobs_total: usize,
    shard: Option<Shard>,
) -> Summary {
    sort_worst_first(&mut rows);
    Summary {
        format: FORMAT.into(),
        version: VERSION,
        tangent: env!("CARGO_PKG_VERSION").into(),
        settings,
        settings_hash: hex(settings_hash),
        plan_hash: hex(plan_hash),
        jobs_total,
        shard,
        order: ORDER.into(),
        ran_in: None,
        counts: Counts::of(&rows),
        rows,
    }
}

/// Write `summary` as pretty JSON to `path`, atomically.
pub fn write(summary: &Summary, path: &std::path::Path) -> Result<(), FileError> {
    let text = serde_json::to_string_pretty(summary).map_err(|e| {
        FileError::new(
            path,
            FileErrorKind::Encode {
                what: "the batch summary",
                message: e.to_string(),
            },
        )
    })?;
    crate::io::write_atomic(path, text.as_bytes())
}

impl Summary {
    /// A summary from its JSON text; the error says what is wrong (not a summary, another
    /// version).
    pub fn parse(text: &str) -> Result<Summary, String> {
        // The format first: a file that is not a summary is named as such, not by its first
        // missing field.
        let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let format = v.get("format").and_then(Value::as_str);
        if format != Some(FORMAT) {
            return Err(format!(
                "not a batch summary (format is {format:?}, not {FORMAT:?})"
            ));
        }
        let version = v.get("version").and_then(Value::as_u64);
        if version != Some(u64::from(VERSION)) {
            return Err(format!(
                "a batch summary of version {version:?}: this Tangent reads version {VERSION}"
            ));
        }
        let summary: Summary = serde_json::from_value(v).map_err(|e| e.to_string())?;
        let mut ids = std::collections::BTreeSet::new();
        for r in &summary.rows {
            if !ids.insert(r.id.as_str()) {
                return Err(format!("job {:?} is listed twice", r.id));
            }
        }
        Ok(summary)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(id: &str, status: Status, pen: f64, contact: f64) -> Row {
        let job = RowJob {
            id,
            hash: 1,
            source: "s",
            motion: "m",
            target: "t",
        };
        let mut r = Row::failed(&job, "x".into(), None);
        r.status = status;
        if status != Status::Failed {
            r.error = None;
            let m = RowMeasures {
                penetration_pct: pen,
                contact_error: Some(contact),
                pose_change_deg: Some(1.0),
                jitter: 1.0,
                foot_skating_cm_s: None,
                floating_cm: None,
                sinking_cm: None,
                fidelity: None,
            };
            r.source = Some(RowMeasures {
                penetration_pct: if id == "a" { 0.0 } else { 0.4 },
                ..m.clone()
            });
            r.copy = Some(m.clone());
            r.solved = Some(m);
        }
        r
    }

    #[test]
    fn failed_first_then_penetration_then_contact_then_id() {
        let mut rows = vec![
            // 0.5 beyond a source without penetration.
            row("a", Status::Done, 0.5, 0.1),
            row("b", Status::Skipped, 2.0, 0.1),
            row("c", Status::Failed, 0.0, 0.0),
            // 0.1 beyond the source's 0.4: less than "a" despite the same penetration.
            row("d", Status::Done, 0.5, 0.3),
            row("e", Status::Done, 0.5, 0.3),
        ];
        sort_worst_first(&mut rows);
        let ids: Vec<&str> = rows.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids, ["c", "b", "a", "d", "e"]);
        assert_eq!(
            Counts::of(&rows),
            Counts {
                done: 3,
                skipped: 1,
                failed: 1
            }
        );
    }

    #[test]
    fn a_row_reads_the_measures_of_a_report() {
        let report: Value = serde_json::from_str(
            r#"{"frames": 10, "fps": 30.0, "seconds": 1.5, "iterations": 7,
                "copy": {"penetration_pct": 2.5, "contact_error": 0.4, "pose_change_deg": 0.0,
                         "jitter": 3.0, "foot_skating_cm_s": null,
                         "floor": {"floating_cm": 0.0, "sinking_cm": 0.0},
                         "fidelity": {"mean_deg": 0.7, "p95_deg": 2.0, "max_deg": 9.0, "wrung": []}},
                "solved": {"penetration_pct": 0.5, "contact_error": 0.1, "pose_change_deg": 4.0,
                           "jitter": 3.1, "floor": null, "fidelity": null},
                "do_no_harm": {"blended_frames": 3, "whole_clip": null},
                "batch": {"thumbnail_frame": 4}}"#,
        )
        .unwrap();
        let job = RowJob {
            id: "j",
            hash: 0xab,
            source: "s",
            motion: "m",
            target: "t",
        };
        let r =
            Row::from_report(&job, Status::Done, &report, ["j.glb", "j.json", "j.png"]).unwrap();
        assert_eq!(r.hash, "00000000000000ab");
        assert_eq!(
            r.copy.as_ref().unwrap().fidelity.as_ref().unwrap().p95_deg,
            2.0
        );
        assert_eq!(r.solved.as_ref().unwrap().penetration_pct, 0.5);
        assert_eq!((r.blended_frames, r.thumbnail_frame), (Some(3), Some(4)));
        assert_eq!(r.error, None);
        assert!(
            Row::from_report(&job, Status::Done, &serde_json::json!({}), ["", "", ""]).is_none()
        );
    }
}
