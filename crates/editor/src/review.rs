//! The review queue: a batch's summary (`tangent batch`, docs/batch.md) opened in the editor,
//! its jobs listed with their measures, and what the artist decided of each (accepted, or
//! marked for a fix) kept beside the summary in `review.json`.
//!
//! A mark names the job's hash (its inputs and settings): when the batch is run again with
//! other inputs, the job's old mark no longer applies and it reads as not reviewed.

use super::error::EditorError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tangent_core::batch::summary::{Row, Status, Summary};
use tangent_core::io::read::read_text_bounded;
use tangent_core::io::{FileError, FileErrorKind};

/// The review file beside a batch's summary.
pub const REVIEW_FILE: &str = "review.json";
/// Its `format`: readers check it.
pub const REVIEW_FORMAT: &str = "tangent-batch-review";
/// The largest summary or review file read (bytes): a library of 100,000 jobs is about 100 MB
/// of summary; more is not a summary.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// What the artist decided of a job.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The result is good: ship it.
    Accepted,
    /// The result needs a fix (other settings, a bone map, an animator).
    Fix,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Accepted => "accepted",
            Verdict::Fix => "fix",
        }
    }
}

/// One job's mark.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mark {
    pub verdict: Verdict,
    /// What the mark was given for: the job and its inputs' contents ([`Row::review_key`]).
    pub hash: String,
}

/// `review.json`: marks by job id.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Marks {
    pub format: String,
    pub marks: BTreeMap<String, Mark>,
}

/// Which jobs the list shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Show {
    #[default]
    All,
    NotReviewed,
    Failed,
    Accepted,
    Fix,
}

impl Show {
    pub const ALL: [Show; 5] = [
        Show::All,
        Show::NotReviewed,
        Show::Failed,
        Show::Accepted,
        Show::Fix,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Show::All => "all",
            Show::NotReviewed => "not reviewed",
            Show::Failed => "failed",
            Show::Accepted => "accepted",
            Show::Fix => "marked for a fix",
        }
    }
}

/// How the list is sorted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Order {
    /// The summary's own order: worst first (its `order` says how).
    #[default]
    Worst,
    Id,
    /// Solved penetration, highest first.
    Penetration,
    /// Solved contact error, highest first.
    Contact,
    /// Seconds, longest first.
    Seconds,
}

impl Order {
    pub const ALL: [Order; 5] = [
        Order::Worst,
        Order::Id,
        Order::Penetration,
        Order::Contact,
        Order::Seconds,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Order::Worst => "worst first",
            Order::Id => "by id",
            Order::Penetration => "penetration",
            Order::Contact => "contact error",
            Order::Seconds => "seconds",
        }
    }
}

/// A batch opened for review.
#[derive(Clone, Debug)]
pub struct Review {
    /// The summary's folder: the batch's outputs and `review.json` are in it.
    pub folder: PathBuf,
    pub summary: Summary,
    pub marks: Marks,
    /// The row opened in the views.
    pub selected: Option<usize>,
    /// The thumbnail of a row (its copy's worst frame, copy beside solved), once read.
    pub thumbnail: Option<(usize, std::sync::Arc<image::RgbaImage>)>,
}

/// The largest thumbnail read (pixels a side): `tangent batch` writes a few hundred.
pub const MAX_THUMBNAIL_SIDE: u32 = 4096;

/// Read and decode a thumbnail PNG, bounded in bytes and in size.
pub fn read_thumbnail(path: &Path) -> Result<image::RgbaImage, EditorError> {
    let bytes = tangent_core::io::read::read_bounded(path, 64 << 20)?;
    let bad = |message: String| syntax(path, message);
    let reader =
        image::ImageReader::with_format(std::io::Cursor::new(&bytes), image::ImageFormat::Png);
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| bad(format!("not a PNG: {e}")))?;
    if w > MAX_THUMBNAIL_SIDE || h > MAX_THUMBNAIL_SIDE {
        return Err(bad(format!(
            "a thumbnail of {w}×{h} pixels, over {MAX_THUMBNAIL_SIDE} a side"
        )));
    }
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map_err(|e| bad(format!("not a PNG: {e}")))?;
    Ok(img.to_rgba8())
}

fn syntax(path: &Path, message: String) -> EditorError {
    EditorError::File(FileError {
        path: path.to_path_buf(),
        kind: FileErrorKind::Syntax {
            what: "batch review",
            message,
        },
    })
}

impl Review {
    /// Open a batch's `summary.json` (or the folder that holds it) and its marks, if any.
    pub fn open(path: &Path) -> Result<Review, EditorError> {
        let file = if path.is_dir() {
            path.join("summary.json")
        } else {
            path.to_path_buf()
        };
        let summary = Summary::parse(&read_text_bounded(&file, MAX_FILE_BYTES)?)
            .map_err(|why| syntax(&file, why))?;
        let folder = file
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let review_file = folder.join(REVIEW_FILE);
        let marks = if review_file.exists() {
            let marks: Marks =
                serde_json::from_str(&read_text_bounded(&review_file, MAX_FILE_BYTES)?)
                    .map_err(|e| syntax(&review_file, e.to_string()))?;
            if marks.format != REVIEW_FORMAT {
                return Err(syntax(
                    &review_file,
                    format!("format is {:?}, not {REVIEW_FORMAT:?}", marks.format),
                ));
            }
            marks
        } else {
            Marks {
                format: REVIEW_FORMAT.into(),
                marks: BTreeMap::new(),
            }
        };
        Ok(Review {
            folder,
            summary,
            marks,
            selected: None,
            thumbnail: None,
        })
    }

    /// The mark of row `i`, if it was given for the job as it is now (same hash).
    pub fn verdict(&self, i: usize) -> Option<Verdict> {
        let row = self.summary.rows.get(i)?;
        self.marks
            .marks
            .get(&row.id)
            .filter(|m| m.hash == row.review_key())
            .map(|m| m.verdict)
    }

    /// Mark row `i` (`None` clears its mark).
    pub fn mark(&mut self, i: usize, verdict: Option<Verdict>) {
        let Some(row) = self.summary.rows.get(i) else {
            return;
        };
        match verdict {
            Some(verdict) => {
                self.marks.marks.insert(
                    row.id.clone(),
                    Mark {
                        verdict,
                        hash: row.review_key(),
                    },
                );
            }
            None => {
                self.marks.marks.remove(&row.id);
            }
        }
    }

    /// Write the marks to `review.json` in the batch's folder (temporary file, then rename).
    pub fn save(&self) -> Result<(), EditorError> {
        let path = self.folder.join(REVIEW_FILE);
        let text = serde_json::to_string_pretty(&self.marks).map_err(|e| {
            EditorError::File(FileError {
                path: path.clone(),
                kind: FileErrorKind::Encode {
                    what: "the review",
                    message: e.to_string(),
                },
            })
        })?;
        tangent_core::io::write_atomic(&path, text.as_bytes())?;
        Ok(())
    }

    /// How many jobs have a mark that applies, of all.
    pub fn reviewed(&self) -> usize {
        (0..self.summary.rows.len())
            .filter(|&i| self.verdict(i).is_some())
            .count()
    }

    /// The rows to list: those `show` keeps whose id, motion or target contains `filter`
    /// (any case), in `order`.
    pub fn visible(&self, show: Show, filter: &str, order: Order) -> Vec<usize> {
        let filter = filter.to_lowercase();
        let mut rows: Vec<usize> = (0..self.summary.rows.len())
            .filter(|&i| {
                let r = &self.summary.rows[i];
                let kept = match show {
                    Show::All => true,
                    Show::NotReviewed => self.verdict(i).is_none(),
                    Show::Failed => r.status == Status::Failed,
                    Show::Accepted => self.verdict(i) == Some(Verdict::Accepted),
                    Show::Fix => self.verdict(i) == Some(Verdict::Fix),
                };
                kept && (filter.is_empty()
                    || [&r.id, &r.motion_file, &r.target_file]
                        .iter()
                        .any(|s| s.to_lowercase().contains(&filter)))
            })
            .collect();
        let rows_of = &self.summary.rows;
        let solved = |r: &Row, f: fn(&tangent_core::batch::summary::RowMeasures) -> f64| {
            r.solved.as_ref().map_or(f64::NEG_INFINITY, f)
        };
        match order {
            Order::Worst => {}
            Order::Id => rows.sort_by(|&a, &b| rows_of[a].id.cmp(&rows_of[b].id)),
            Order::Penetration => rows.sort_by(|&a, &b| {
                solved(&rows_of[b], |m| m.penetration_pct)
                    .total_cmp(&solved(&rows_of[a], |m| m.penetration_pct))
            }),
            Order::Contact => rows.sort_by(|&a, &b| {
                let c = |m: &tangent_core::batch::summary::RowMeasures| {
                    m.contact_error.unwrap_or(f64::NEG_INFINITY)
                };
                solved(&rows_of[b], c).total_cmp(&solved(&rows_of[a], c))
            }),
            Order::Seconds => rows.sort_by(|&a, &b| {
                let s = |r: &Row| r.seconds.unwrap_or(f64::NEG_INFINITY);
                s(&rows_of[b]).total_cmp(&s(&rows_of[a]))
            }),
        }
        rows
    }

    /// A path the summary names (source, motion, target or settings), as this machine reads
    /// it: `builtin:` names and absolute paths as they are; a relative path from the folder
    /// the batch ran in ([`Summary::ran_in`]) when the file is there, else from the editor's
    /// own folder, else from the summary's folder (a batch folder moved with its inputs).
    pub fn resolve(&self, named: &str) -> PathBuf {
        let p = PathBuf::from(named);
        if named.starts_with("builtin:") || p.is_absolute() {
            return p;
        }
        let ran_in = self.summary.ran_in.as_ref().map(|d| Path::new(d).join(&p));
        [ran_in, Some(p.clone()), Some(self.folder.join(&p))]
            .into_iter()
            .flatten()
            .find(|c| c.exists())
            .unwrap_or(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tangent_core::batch::summary::{Counts, RowMeasures, FORMAT, ORDER, VERSION};

    fn measures(pen: f64, contact: f64) -> RowMeasures {
        RowMeasures {
            penetration_pct: pen,
            contact_error: Some(contact),
            pose_change_deg: Some(2.0),
            jitter: 1.0,
            foot_skating_cm_s: None,
            floating_cm: None,
            sinking_cm: None,
            fidelity: None,
        }
    }

    fn row(id: &str, hash: &str, status: Status, pen: f64, contact: f64, s: f64) -> Row {
        Row {
            id: id.into(),
            hash: hash.into(),
            source_file: "builtin:slim".into(),
            motion_file: format!("{id}.glb"),
            target_file: "builtin:heavy".into(),
            status,
            input_hashes: Some("a/b/c".into()),
            error: (status == Status::Failed).then(|| "bad".into()),
            frames: Some(10),
            fps: Some(30.0),
            source: None,
            copy: Some(measures(pen * 2.0, contact * 2.0)),
            solved: (status != Status::Failed).then(|| measures(pen, contact)),
            iterations: Some(5),
            blended_frames: Some(0),
            fell_back_to_copy: None,
            seconds: Some(s),
            glb: None,
            report: None,
            thumbnail: None,
            thumbnail_frame: None,
        }
    }

    fn review(dir: &Path) -> Review {
        let rows = vec![
            row("bad", "01", Status::Failed, 0.0, 0.0, 0.5),
            row("clap", "02", Status::Done, 3.0, 0.1, 2.0),
            row("hips", "03", Status::Skipped, 1.0, 0.9, 1.0),
        ];
        let summary = Summary {
            format: FORMAT.into(),
            version: VERSION,
            tangent: "test".into(),
            settings: None,
            settings_hash: "00".into(),
            plan_hash: "00".into(),
            jobs_total: 3,
            shard: None,
            order: ORDER.into(),
            ran_in: None,
            counts: Counts::of(&rows),
            rows,
        };
        std::fs::write(
            dir.join("summary.json"),
            serde_json::to_string(&summary).unwrap(),
        )
        .unwrap();
        Review::open(dir).unwrap()
    }

    #[test]
    fn marks_are_kept_beside_the_summary_for_the_job_as_it_was() {
        let dir = tempfile::tempdir().unwrap();
        let mut r = review(dir.path());
        assert_eq!(r.reviewed(), 0);
        r.mark(1, Some(Verdict::Accepted));
        r.mark(2, Some(Verdict::Fix));
        r.save().unwrap();
        let mut again = Review::open(&dir.path().join("summary.json")).unwrap();
        assert_eq!(again.verdict(1), Some(Verdict::Accepted));
        assert_eq!(again.verdict(2), Some(Verdict::Fix));
        assert_eq!(again.reviewed(), 2);
        // The batch ran again with other inputs for "clap": its old mark does not apply.
        again.summary.rows[1].hash = "ff".into();
        assert_eq!(again.verdict(1), None);
        // A motion re-exported at the same path: the job hash is the same, its contents not.
        again.summary.rows[2].input_hashes = Some("a/changed/c".into());
        assert_eq!(again.verdict(2), None);
        again.summary.rows[2].input_hashes = Some("a/b/c".into());
        assert_eq!(again.verdict(2), Some(Verdict::Fix));
        assert_eq!(again.visible(Show::NotReviewed, "", Order::Worst), [0, 1]);
        again.mark(2, None);
        assert_eq!(again.verdict(2), None);
    }

    #[test]
    fn the_list_filters_and_sorts() {
        let dir = tempfile::tempdir().unwrap();
        let mut r = review(dir.path());
        assert_eq!(r.visible(Show::All, "", Order::Worst), [0, 1, 2]);
        assert_eq!(r.visible(Show::Failed, "", Order::Worst), [0]);
        assert_eq!(r.visible(Show::All, "HIP", Order::Worst), [2]);
        assert_eq!(r.visible(Show::All, "", Order::Penetration), [1, 2, 0]);
        assert_eq!(r.visible(Show::All, "", Order::Contact), [2, 1, 0]);
        assert_eq!(r.visible(Show::All, "", Order::Seconds), [1, 2, 0]);
        assert_eq!(r.visible(Show::All, "", Order::Id), [0, 1, 2]);
        r.mark(2, Some(Verdict::Fix));
        assert_eq!(r.visible(Show::Fix, "", Order::Worst), [2]);
        assert_eq!(
            r.visible(Show::Accepted, "", Order::Worst),
            Vec::<usize>::new()
        );
    }

    #[test]
    fn thumbnails_are_read_bounded_and_garbage_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("t.png");
        image::RgbaImage::from_pixel(6, 4, image::Rgba([10, 20, 30, 255]))
            .save(&good)
            .unwrap();
        let img = read_thumbnail(&good).unwrap();
        assert_eq!((img.width(), img.height()), (6, 4));
        let big = dir.path().join("big.png");
        image::GrayImage::new(MAX_THUMBNAIL_SIDE + 1, 1)
            .save(&big)
            .unwrap();
        let e = read_thumbnail(&big).unwrap_err().to_string();
        assert!(e.contains("big.png") && e.contains("a side"), "{e}");
        let bad = dir.path().join("bad.png");
        std::fs::write(&bad, b"not a png").unwrap();
        let e = read_thumbnail(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.png"), "{e}");
    }

    #[test]
    fn relative_paths_resolve_against_the_folder_the_batch_ran_in() {
        let ran = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(ran.path().join("clips")).unwrap();
        std::fs::write(ran.path().join("clips/walk.bvh"), b"x").unwrap();
        let out = tempfile::tempdir().unwrap();
        let mut r = review(out.path());
        assert_eq!(r.resolve("builtin:heavy"), PathBuf::from("builtin:heavy"));
        // Unknown where it ran: found nowhere, it stays as named.
        assert_eq!(r.resolve("clips/walk.bvh"), PathBuf::from("clips/walk.bvh"));
        r.summary.ran_in = Some(ran.path().display().to_string());
        assert_eq!(
            r.resolve("clips/walk.bvh"),
            ran.path().join("clips/walk.bvh")
        );
        // A summary that names one job twice is refused.
        let mut twice = r.summary.clone();
        twice.rows.push(twice.rows[0].clone());
        let text = serde_json::to_string(&twice).unwrap();
        let e = Summary::parse(&text).unwrap_err();
        assert!(e.contains("twice"), "{e}");
    }

    #[test]
    fn a_file_that_is_not_a_summary_is_refused_with_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("summary.json");
        std::fs::write(&p, r#"{"format": "something else"}"#).unwrap();
        let e = Review::open(&p).unwrap_err().to_string();
        assert!(e.contains("summary.json"), "{e}");
    }
}
