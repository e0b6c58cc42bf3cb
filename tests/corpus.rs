//! The copy corpus (`cli::corpus`): every motion in `../shared/data/motions` (CMU, Bandai)
//! and `incoming/motions` (BVH from more pipelines, an animation library's clips), the built-in
//! motions and RobotExpressive's animations, onto every shared, incoming and built-in body.
//! Each pair loads, copies and exports a GLB the Khronos validator accepts; a human performer's
//! copy keeps the fidelity bounds (mean ≤ 3°, p95 ≤ 8°, no wrung limb) and its heading; every
//! copy stands where its performer does (ground within 3 % of leg length where the performer
//! stands on its floor, hips within 5 %, not tipped over or lying down: `miss`), and no bone
//! map has a limb one joint off (`map_miss`). Needs `../shared/data` (skips with a message
//! without it).

use tangent_testkit as common;

use std::fmt::Write;
use std::path::PathBuf;
use tangent::cli::corpus::{self, CorpusCase};
use tangent::cli::fidelity_bench::{map_miss, miss, result_file};
use tangent_core::io::glb_export::export_glb;

#[test]
fn every_shared_motion_copies_faithfully_onto_every_body_as_a_valid_glb() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    let mut failures: Vec<String> = Vec::new();
    let mut files: Vec<PathBuf> = Vec::new();
    let mut table = String::new();
    let mut cases = 0usize;
    corpus::run(&shared, |case: CorpusCase| {
        cases += 1;
        let body = corpus::body_name(&case.body);
        let name = format!("{} on {body}", case.motion.name);
        let scene = match &case.scene {
            Ok(s) => s,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                return;
            }
        };
        if let Some(why) = map_miss(scene) {
            failures.push(format!("{name}: {why}"));
        }
        let (worn, copy) = case.fidelity().expect("a scene");
        let Some(copy) = copy else {
            failures.push(format!("{name}: no bone to compare"));
            return;
        };
        for (step, f) in [("worn", worn.as_ref()), ("copy", Some(&copy))] {
            let Some(f) = f else { continue };
            if let Some(why) = miss(case.motion.human, f) {
                failures.push(format!("{name} ({step}): {why}"));
            }
            if f.heading_deg > 5.0 {
                failures.push(format!(
                    "{name} ({step}): turned {:.0}° from the performer's heading",
                    f.heading_deg
                ));
            }
        }
        let p = &copy.placement;
        let pct = |s: Option<tangent_core::perception::measures::placement::Share>| {
            s.map_or("–".to_string(), |s| format!("{:.1}", s.p95_pct))
        };
        writeln!(
            table,
            "{:<44} {:<40} {:>5.2} {:>5.2} {:>5.2} {:>6} {:>6} {:>5}",
            case.motion.name,
            body,
            copy.mean_deg,
            copy.p95_deg,
            copy.tilt_deg,
            pct(p.ground),
            pct(p.root_height),
            p.performer_up
                .map_or("–".to_string(), |u| format!("{:.1}", u.deg)),
        )
        .unwrap();
        let file = result_file(out.path(), &case.motion.name, &body);
        match export_glb(&scene.target, std::slice::from_ref(&scene.copy), &file, &[]) {
            Ok(()) => files.push(file),
            Err(e) => failures.push(format!("{name}: export: {e}")),
        }
    })
    .unwrap();
    println!(
        "{:<44} {:<40} {:>5} {:>5} {:>5} {:>6} {:>6} {:>5}",
        "motion", "body", "mean", "p95", "tilt", "ground", "hips", "up"
    );
    print!("{table}");
    println!("{cases} pairs, {} exported", files.len());
    // 51 motions (16 of them the incoming files' and the animation library's 15 clips) onto
    // 14 bodies (4 incoming).
    assert!(cases >= 51 * 14, "the corpus shrank to {cases} pairs");
    for chunk in files.chunks(40) {
        common::run_validator_many(chunk);
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
