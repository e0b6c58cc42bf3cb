//! `tangent batch`: a few built-in jobs write valid GLBs, reports, thumbnails and the summary;
//! a batch killed half way does only the rest when run again, and a finished one touches
//! nothing; three shards and a merge give the summary of one run; a bad motion fails its own
//! jobs only. Few sensors and iterations (the batch is under test, not the solver).

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::SystemTime;
use tangent_testkit as common;

/// A quick solve: 2 × 2 sensors per bone, 5 targets per part, 3 iterations, no check.
const FAST: &str = "(
    perception: (sensors: (l_count: 2, phi_count: 2, crown: 0), pairs: (targets_per_part: 5)),
    solve: (iterations: 3, coarse_step: 0),
    do_no_harm: (enabled: false),
)";

const IDS: [&str; 4] = ["clap__child", "clap__heavy", "walk__child", "walk__heavy"];

fn tangent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tangent"))
}

/// `tangent batch` over the built-in clap and walk onto the heavy body and the child, one
/// thread per job (so that every run solves alike), JSON progress; `extra` appended.
fn batch_command(out: &Path, settings: &Path, extra: &[&str]) -> Command {
    let mut c = tangent();
    c.args(["batch", "--source", "builtin:slim"])
        .args(["--motions", "builtin:clap,builtin:walk"])
        .args(["--targets", "builtin:heavy,builtin:child"])
        .arg("--settings")
        .arg(settings)
        .arg("--out")
        .arg(out)
        .args(["--threads-per-job", "1", "--progress", "json"])
        .args(extra);
    c
}

fn run(mut c: Command) -> Output {
    c.output().expect("run tangent")
}

/// The JSON lines of a run's stdout.
fn events(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

/// Job id → the last event it had (done, skipped, failed).
fn outcome(events: &[Value]) -> BTreeMap<String, String> {
    events
        .iter()
        .filter(|e| e["event"] != "started" && e["job"].is_string())
        .map(|e| {
            (
                e["job"].as_str().unwrap().to_string(),
                e["event"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

fn ok(out: &Output) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

fn read_json(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .unwrap()
}

/// Every job output (not the summary or the page): name → (modified, bytes).
fn snapshot(dir: &Path) -> BTreeMap<String, (SystemTime, Vec<u8>)> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.ends_with(".glb") || n.ends_with(".png") || (n.ends_with(".json") && n.contains("__"))
        })
        .map(|e| {
            let meta = e.metadata().unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                (meta.modified().unwrap(), std::fs::read(e.path()).unwrap()),
            )
        })
        .collect()
}

/// A summary's rows by id, without what may differ between runs of the same jobs: the
/// seconds, and done or skipped (both: finished).
fn rows(summary: &Value) -> BTreeMap<String, Value> {
    summary["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut r = r.clone();
            let o = r.as_object_mut().unwrap();
            o.remove("seconds");
            if o["status"] == "skipped" {
                o.insert("status".into(), "done".into());
            }
            (o["id"].as_str().unwrap().to_string(), r)
        })
        .collect()
}

#[test]
fn a_batch_writes_its_outputs_resumes_after_a_kill_and_shards_merge_to_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let settings = dir.path().join("fast.ron");
    std::fs::write(&settings, FAST).unwrap();
    let out = dir.path().join("out");

    // Killed once its first job is done: one job at a time, so the others are not.
    let mut child = batch_command(&out, &settings, &["--jobs", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut first_done = None;
    for line in BufReader::new(child.stdout.take().unwrap()).lines() {
        let e: Value = serde_json::from_str(&line.unwrap()).unwrap();
        if e["event"] == "done" {
            first_done = Some(e["job"].as_str().unwrap().to_string());
            break;
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let first_done = first_done.expect("a job finished before the kill");
    assert!(!out.join("summary.json").exists(), "killed before the end");

    // Run again: the finished job is skipped, the rest run.
    let o = run(batch_command(&out, &settings, &[]));
    ok(&o);
    let ev = events(&o);
    let got = outcome(&ev);
    assert_eq!(got.len(), 4, "{got:?}");
    for id in IDS {
        let want = if id == first_done { "skipped" } else { "done" };
        assert_eq!(got[id], want, "{id}: {got:?}");
    }
    let finished = ev.last().unwrap();
    assert_eq!(finished["event"], "finished");
    assert!(finished["max_rss_kb"].as_u64().unwrap() > 0);
    assert_eq!(
        (finished["done"].as_u64(), finished["skipped"].as_u64()),
        (Some(3), Some(1))
    );
    // The time left is known once a job has run, and none is left at the end.
    let last_done = ev.iter().rfind(|e| e["event"] == "done").unwrap();
    assert_eq!(
        (last_done["left"].as_u64(), last_done["eta_s"].as_f64()),
        (Some(0), Some(0.0))
    );

    // Every output is there: valid GLBs, reports with the stamp, thumbnails of copy | solved.
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["format"], "tangent-batch-summary");
    assert_eq!(summary["counts"]["done"], 3);
    assert_eq!(summary["counts"]["skipped"], 1);
    assert_eq!(summary["counts"]["failed"], 0);
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    let mut glbs = Vec::new();
    for id in IDS {
        let report = read_json(&out.join(format!("{id}.json")));
        assert_eq!(report["batch"]["job"], id);
        assert_eq!(report["batch"]["settings_hash"], summary["settings_hash"]);
        for k in ["source", "motion", "target"] {
            assert_eq!(report["batch"]["inputs"][k].as_str().unwrap().len(), 16);
        }
        assert!(report["solved"]["per_frame"]["penetration_pct"].is_array());
        let png = image::open(out.join(format!("{id}.png"))).unwrap();
        assert_eq!((png.width(), png.height()), (640, 400));
        assert!(
            page.contains(&format!("<img src=\"{id}.png\"")),
            "{id} in index.html"
        );
        glbs.push(out.join(format!("{id}.glb")));
    }
    // Worst first: penetration beyond the source's, highest first.
    let excess: Vec<f64> = summary["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r["solved"]["penetration_pct"].as_f64().unwrap()
                - r["source"]["penetration_pct"].as_f64().unwrap()
        })
        .collect();
    assert!(excess.windows(2).all(|w| w[0] >= w[1]), "{excess:?}");
    common::run_validator_many(&glbs);

    // Run again: every job skipped, not one file touched.
    let before = snapshot(&out);
    assert_eq!(before.len(), 12);
    let o = run(batch_command(&out, &settings, &[]));
    ok(&o);
    assert!(outcome(&events(&o)).values().all(|e| e == "skipped"));
    assert!(
        before == snapshot(&out),
        "a finished batch was written again"
    );
    let again = read_json(&out.join("summary.json"));
    assert_eq!(rows(&again), rows(&summary));
    assert_eq!(again["counts"]["skipped"], 4);

    // One job's GLB lost and a write of it cut short (its temporary file left): only it runs.
    std::fs::remove_file(out.join("walk__child.glb")).unwrap();
    std::fs::write(out.join(".walk__child.glb.Xy12.tmp"), b"glTF\x02\0\0\0").unwrap();
    let o = run(batch_command(&out, &settings, &[]));
    ok(&o);
    let got = outcome(&events(&o));
    for id in IDS {
        let want = if id == "walk__child" {
            "done"
        } else {
            "skipped"
        };
        assert_eq!(got[id], want, "{id}: {got:?}");
    }
    let after = snapshot(&out);
    for (name, v) in &before {
        if !name.starts_with("walk__child.") {
            assert!(after[name] == *v, "{name} was written again");
        }
    }
    assert!(out.join("walk__child.glb").is_file());

    // Three shards into another folder, side by side as on three machines, then the merge.
    let sharded = dir.path().join("sharded");
    let children: Vec<_> = (0..3)
        .map(|i| {
            batch_command(
                &sharded,
                &settings,
                &["--shard", &format!("{i}/3"), "--jobs", "1"],
            )
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
        })
        .collect();
    let mut ran = BTreeSet::new();
    for c in children {
        let o = c.wait_with_output().unwrap();
        ok(&o);
        for (id, e) in outcome(&events(&o)) {
            assert_eq!(e, "done");
            assert!(ran.insert(id.clone()), "{id} ran in two shards");
        }
    }
    assert_eq!(ran.len(), 4);
    assert!(!sharded.join("summary.json").exists());
    let shard_files: Vec<PathBuf> = (0..3)
        .map(|i| sharded.join(format!("summary.shard-{i}-of-3.json")))
        .collect();
    // A shard missing is named.
    let o = run({
        let mut c = tangent();
        c.args(["batch", "merge"]).args(&shard_files[..2]);
        c
    });
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("summary.shard-2-of-3.json"), "{err}");
    let o = run({
        let mut c = tangent();
        c.args(["batch", "merge"]).arg(&sharded);
        c
    });
    ok(&o);
    let merged = read_json(&sharded.join("summary.json"));
    assert!(sharded.join("index.html").is_file());
    for key in [
        "settings_hash",
        "plan_hash",
        "jobs_total",
        "shard",
        "order",
        "format",
    ] {
        assert_eq!(merged[key], summary[key], "{key}");
    }
    assert_eq!(rows(&merged), rows(&summary));
    let ids = |s: &Value| -> Vec<String> {
        s["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["id"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(ids(&merged), ids(&summary), "the same order");
}

#[test]
fn a_bad_motion_fails_its_own_jobs_and_the_batch_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let motions = dir.path().join("motions");
    std::fs::create_dir(&motions).unwrap();
    std::fs::write(
        motions.join("garbage.bvh"),
        b"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0",
    )
    .unwrap();
    std::fs::copy(
        common::workspace().join("assets/motions/walk.glb"),
        motions.join("walk.glb"),
    )
    .unwrap();
    // Not a motion: passed over by the folder listing.
    std::fs::write(motions.join("contacts.json"), b"{}").unwrap();
    let settings = dir.path().join("fast.ron");
    std::fs::write(&settings, FAST).unwrap();
    let out = dir.path().join("out");
    // The folder's motions onto the child.
    let folder_batch = |progress: &str| {
        let mut c = tangent();
        c.args([
            "batch",
            "--source",
            "builtin:slim",
            "--targets",
            "builtin:child",
        ])
        .arg("--motions")
        .arg(&motions)
        .arg("--settings")
        .arg(&settings)
        .arg("--out")
        .arg(&out)
        .args(["--progress", progress]);
        c
    };
    let o = run(folder_batch("none"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("1 of 2 jobs failed"), "{err}");
    let summary = read_json(&out.join("summary.json"));
    let rows = summary["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    // Failed first; the error names the file.
    assert_eq!(rows[0]["id"], "garbage__child");
    assert_eq!(rows[0]["status"], "failed");
    assert!(
        rows[0]["error"].as_str().unwrap().contains("garbage.bvh"),
        "{}",
        rows[0]["error"]
    );
    assert_eq!(rows[0]["glb"], Value::Null);
    assert_eq!(rows[1]["id"], "walk__child");
    assert_eq!(rows[1]["status"], "done");
    assert!(out.join("walk__child.glb").is_file());
    assert!(!out.join("garbage__child.glb").exists());
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.contains("garbage.bvh"));

    // Skipped only while the inputs and settings are what made the outputs: the same paths
    // with other contents run again.
    let rerun = |what: &str| {
        let o = run(folder_batch("json"));
        assert_eq!(o.status.code(), Some(1), "{what}");
        outcome(&events(&o))
    };
    assert_eq!(rerun("unchanged")["walk__child"], "skipped");
    // The motion re-exported at the same path (here: another motion's bytes).
    std::fs::copy(
        common::workspace().join("assets/motions/clap.glb"),
        motions.join("walk.glb"),
    )
    .unwrap();
    assert_eq!(rerun("a changed motion")["walk__child"], "done");
    assert_eq!(rerun("unchanged again")["walk__child"], "skipped");
    // The settings file edited in place.
    std::fs::write(&settings, FAST.replace("iterations: 3", "iterations: 4")).unwrap();
    let got = rerun("changed settings");
    assert_eq!(got["walk__child"], "done");
    assert_eq!(got["garbage__child"], "failed");
}

#[test]
fn bad_manifests_and_flags_are_refused_naming_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let fails = |args: &[&str], want: &[&str]| {
        let o = run({
            let mut c = tangent();
            c.arg("batch").args(args);
            c
        });
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{err}");
        for w in want {
            assert!(err.contains(w), "{args:?}: {err}");
        }
    };
    let m = dir.path().join("m.ron");
    std::fs::write(
        &m,
        r#"(sources: ["builtin:slim"], motions: ["builtin:clap"], targets: ["builtin:heavy"], outt: "o")"#,
    )
    .unwrap();
    let m = m.to_str().unwrap();
    fails(&[m], &["m.ron", "outt"]);
    fails(
        &[
            "--source",
            "builtin:slim",
            "--motions",
            "builtin:heavy",
            "--targets",
            "builtin:child",
            "--out",
            "o",
        ],
        &["builtin:heavy", "not a motion"],
    );
    fails(
        &[
            "--source",
            "builtin:slim",
            "--motions",
            "builtin:clap",
            "--targets",
            "builtin:child",
            "--out",
            "o",
            "--shard",
            "3/3",
        ],
        &["--shard 3/3"],
    );
    let clips = dir.path().join("clips");
    std::fs::create_dir(&clips).unwrap();
    std::fs::write(clips.join("a.bvh"), b"x").unwrap();
    let c = clips.to_str().unwrap();
    fails(
        &[
            "--source",
            "builtin:slim",
            "--motions",
            c,
            "--targets",
            "builtin:child",
            "--out",
            c,
        ],
        &["out folder", "inputs"],
    );
    fails(
        &[
            "--source",
            "builtin:slim",
            "--motions",
            &format!("{c}/*.glb"),
            "--targets",
            "builtin:child",
            "--out",
            "o",
        ],
        &["names no .bvh"],
    );
}
