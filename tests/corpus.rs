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
use tangent::cli::fidelity_bench::{map_miss, miss, result_file, sole_miss};
use tangent_core::io::glb_export::export_glb;
use tangent_core::perception::measures::placement;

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
        // The soles, from the skin: the copy places the hips by the joints, this does not.
        let sole = scene.sole(&scene.copy, &copy);
        if let Some(s) = sole.filter(|s| s.p95_pct > placement::SOLE_BOUND_PCT) {
            failures.push(format!("{name}: {}", sole_miss(s)));
        }
        let p = &copy.placement;
        let pct = |s: Option<placement::Share>| {
            s.map_or("–".to_string(), |s| format!("{:.1}", s.p95_pct))
        };
        writeln!(
            table,
            "{:<44} {:<40} {:>5.2} {:>5.2} {:>5.2} {:>6} {:>6} {:>6} {:>5}",
            case.motion.name,
            body,
            copy.mean_deg,
            copy.p95_deg,
            copy.tilt_deg,
            pct(p.ground),
            pct(sole),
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
        "{:<44} {:<40} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6} {:>5}",
        "motion", "body", "mean", "p95", "tilt", "ground", "sole", "hips", "up"
    );
    print!("{table}");
    println!("{cases} pairs, {} exported", files.len());
    // 51 motions (16 of them the incoming files' and the animation library's 15 clips) onto
    // 14 bodies (4 incoming).
    assert!(cases >= 51 * 14, "the corpus shrank to {cases} pairs");
    for chunk in files.chunks(40) {
        common::run_validator_many(chunk);
    }
    // The known misses (issue 26, open): each must still miss, and nothing else may.
    let known = |f: &str| KNOWN_MISSES.iter().any(|k| misses_as(f, k));
    let (expected, new): (Vec<&String>, Vec<&String>) = failures.iter().partition(|f| known(f));
    println!("{} known misses:", expected.len());
    for f in &expected {
        let why = KNOWN_MISSES
            .iter()
            .find(|k| misses_as(f, k))
            .map_or("", |k| k.2);
        println!("  {f}\n    because {why}");
    }
    let gone: Vec<&str> = KNOWN_MISSES
        .iter()
        .filter(|k| !failures.iter().any(|f| misses_as(f, k)))
        .map(|(case, _, _)| *case)
        .collect();
    assert!(
        new.is_empty(),
        "{} failures:\n{}",
        new.len(),
        new.iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(
        gone.is_empty(),
        "no longer missing (take them off KNOWN_MISSES): {}",
        gone.join(", ")
    );
}

/// Whether failure `f` is the known miss `k`: its case (the copy's or the sole's) and measure.
fn misses_as(f: &str, (case, what, _): &(&str, &str, &str)) -> bool {
    (f.starts_with(&format!("{case}: ")) || f.starts_with(&format!("{case} (copy): ")))
        && f.contains(what)
}

/// Cases that miss a bound, with the measure they miss and why (issue 26 stays open on them).
/// The corpus fails on any miss not listed here, and on a listed one that no longer misses.
const KNOWN_MISSES: &[(&str, &str, &str)] = {
    const MANNY: &str = "the KayKit mannequin's skin goes 1.5–6 cm under the floor from the first frame while its foot and toe joints stand at their heights (the joints' ground reads 2 %): the copy holds its big foot turned from flat (its heel, not its ball), which neither the ball's lift nor the toes' turn reaches";
    const WITCH: &str = "where the performer stands on tiptoe (its toe joints 4–5 % of the leg over their standing height, its toes' tips on the floor) the Witch's foot, with no toes to bend, stands on the front of its sole on the floor; the joints' ground compares that front with the performer's toe joints and reads 4–5 % under, where the skin's sole reads 0.1 % (Spawn_Ground adds two frames of a body rising out of the ground, its skin 11–17 % under)";
    &[
        ("002_01 on manny_med_mod", "skin goes under", MANNY),
        ("002_08 on manny_med_mod", "skin goes under", MANNY),
        ("002_10 on manny_med_mod", "skin goes under", MANNY),
        ("005_03 on manny_med_mod", "skin goes under", MANNY),
        (
            "bandai/punch_normal_001 on manny_med_mod",
            "skin goes under",
            MANNY,
        ),
        (
            "20tab_test_freebvh on manny_med_mod",
            "skin goes under",
            MANNY,
        ),
        (
            "20tab_test_mocapbank on manny_med_mod",
            "skin goes under",
            MANNY,
        ),
        ("video2bvh_cxk on manny_med_mod", "skin goes under", MANNY),
        (
            "kaykit_Med_General:Death_A on manny_med_mod",
            "skin goes under",
            MANNY,
        ),
        (
            "kaykit_Med_General:Spawn_Ground on manny_med_mod",
            "skin goes under",
            MANNY,
        ),
        ("video2bvh_cxk on quaternius_Witch", "sinks", WITCH),
        (
            "kaykit_Med_General:Spawn_Ground on quaternius_Witch",
            "sinks",
            WITCH,
        ),
        (
            "kaykit_Med_General:Spawn_Ground on quaternius_Witch",
            "skin goes under",
            "rising out of the ground (frames 6–7 of 25 on the floor), the Witch's skin is 11–17 % under the floor where the source's stands on it: its long pointed foot would need a turn past MAX_FOOT_TURN (35°) or a lift past MAX_RAISE",
        ),
    ]
};
