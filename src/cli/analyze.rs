//! `tangent analyze`: sensors, pairs and the measures of source and copy, per clip and per frame.

use super::SceneArgs;
use std::path::PathBuf;
use tangent_core::retarget::problem::{build_problem, ProblemError, RetargetSettings};
use tangent_core::retarget::run::{measure, Report};
use tangent_core::retarget::scene::Scene;

#[derive(clap::Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Settings preset (RON or JSON) for sensor density and pair selection.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Write the JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

fn opt(v: Option<f32>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "–".into())
}

/// The table of measures on the terminal.
pub fn print_measures(r: &Report) {
    println!(
        "  sensors: {} per body, {} valid on the source, {} on the target; {} pairs ({} hand contact pairs)",
        r.sensors.total, r.sensors.source_valid, r.sensors.target_valid, r.pairs, r.contact_pairs
    );
    println!(
        "  {:<8} {:>13} {:>13} {:>16} {:>12}",
        "", "penetration %", "contact error", "pose change (°)", "jitter m/s²"
    );
    let mut rows = vec![("source", &r.source), ("copy", &r.copy)];
    if let Some(s) = &r.solved {
        rows.push(("solved", s));
    }
    for (name, m) in &rows {
        println!(
            "  {:<8} {:>13.2} {:>13} {:>16} {:>12.2}",
            name,
            m.penetration_pct,
            opt(m.contact_error, 3),
            opt(m.pose_change_deg, 2),
            m.jitter
        );
    }
    print_ground(&rows);
    print_fidelity(r, &rows);
}

/// The ground table: foot skating while the source plants a foot, and the lowest foot point.
fn print_ground(rows: &[(&str, &tangent_core::retarget::report::Measures)]) {
    println!(
        "  ground: foot skating (cm/s, while the source plants the foot); lowest foot point (cm: p5, median, p95; floating and sinking against the copy)"
    );
    println!(
        "  {:<8} {:>9} {:>7} {:>7} {:>7} {:>9} {:>8}",
        "", "skating", "p5", "median", "p95", "floating", "sinking"
    );
    for (name, m) in rows {
        let f = m.floor.as_ref();
        println!(
            "  {:<8} {:>9} {:>7} {:>7} {:>7} {:>9} {:>8}",
            name,
            opt(m.foot_skating_cm_s, 1),
            opt(f.map(|f| f.p5_cm), 1),
            opt(f.map(|f| f.median_cm), 1),
            opt(f.map(|f| f.p95_cm), 1),
            opt(f.and_then(|f| f.floating_cm), 2),
            opt(f.and_then(|f| f.sinking_cm), 2),
        );
    }
}

/// The fidelity table: how each motion follows the performer, with the facing, the
/// references and the notes.
fn print_fidelity(r: &Report, rows: &[(&str, &tangent_core::retarget::report::Measures)]) {
    println!(
        "  fidelity to the performer (bone directions, degrees; heading aligned once at frame 0)"
    );
    println!(
        "  placement against the performer (95th percentiles, % of leg length: ground where the performer stands on its floor, +floats −sinks; hips off the floor; drift off its path; up: the body's axis from the world's up at rest, degrees)"
    );
    println!(
        "  {:<8} {:>6} {:>6} {:>6} {:>6} {:>7} {:>6} {:>6} {:>5}  worst bones / wrung limbs",
        "", "mean", "p95", "max", "tilt", "ground", "hips", "drift", "up"
    );
    for (name, m) in rows {
        match &m.fidelity {
            Some(f) => {
                let mut tail = f.worst.join(", ");
                if !f.wrung.is_empty() {
                    tail = format!("{tail}  WRUNG: {}", f.wrung.join(", "));
                }
                let p = &f.placement;
                let signed = |s: Option<tangent_core::perception::measures::placement::Share>| {
                    s.map_or("–".to_string(), |s| {
                        format!(
                            "{}{:.1}",
                            if s.signed_mean_pct < 0.0 { "-" } else { "+" },
                            s.p95_pct
                        )
                    })
                };
                println!(
                    "  {:<8} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>7} {:>6} {:>6} {:>5}  {}",
                    name,
                    f.mean_deg,
                    f.p95_deg,
                    f.max_deg,
                    f.tilt_deg,
                    signed(p.ground),
                    signed(p.root_height),
                    p.drift
                        .map_or("–".to_string(), |d| format!("{:.1}", d.p95_pct)),
                    p.result_up
                        .map_or("–".to_string(), |u| format!("{:.0}", u.deg)),
                    tail
                );
            }
            None => println!("  {name:<8} (plays its own animation: it is the performer)"),
        }
    }
    for (name, m) in rows {
        if let Some(w) = m
            .fidelity
            .as_ref()
            .and_then(tangent_core::retarget::report::fidelity_warning)
        {
            println!("  warning: the {name} {w}");
        }
    }
    println!(
        "  facing: performer {} at frame 0, source {}, target {}, copy {} at frame 0",
        r.facing.performer, r.facing.source, r.facing.target, r.facing.copy
    );
    let deg = |v: Option<f32>| v.map_or("–".to_string(), |d| format!("{d:.0}°"));
    println!(
        "  up (the body axis from the world's up): performer {} in its most upright frames, source {} and target {} at rest",
        deg(r.up.performer),
        deg(r.up.source),
        deg(r.up.target)
    );
    println!(
        "  reference: performer {}; source {}; target {}",
        r.references.performer, r.references.source, r.references.target
    );
    for n in &r.notes {
        println!("  note: {n}");
    }
}

/// A problem that cannot be built, naming the settings preset when it is the settings that ask
/// for too much.
pub fn problem_error(e: ProblemError, settings: Option<&std::path::Path>) -> anyhow::Error {
    match (settings, &e) {
        (Some(p), ProblemError::Settings(_) | ProblemError::TooManyPairFrames { .. }) => {
            anyhow::anyhow!("{}: {e}", p.display())
        }
        _ => anyhow::Error::msg(e),
    }
}

pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    // Every output is checked against every input before any work starts.
    let mut files = args.scene.spec().files();
    if let Some(s) = &args.settings {
        files.input(s);
    }
    if let Some(r) = &args.report {
        files.output("--report", r);
    }
    files.check()?;
    let settings = match &args.settings {
        Some(p) => RetargetSettings::load(p)?,
        None => RetargetSettings::default(),
    };
    let pb = super::spinner("loading and copying");
    let scene = Scene::load(&args.scene.spec())?;
    pb.set_message("sensors and pairs");
    // A long take is measured in bounded memory, as `retarget` solves it (in windows).
    let report = if settings.windows.applies(scene.copy.frame_count()) {
        tangent_core::retarget::windows::measure_copy_windows(&scene, &settings)
            .map_err(|e| problem_error(e, args.settings.as_deref()))?
    } else {
        let prepared = build_problem(&scene, &settings)
            .map_err(|e| problem_error(e, args.settings.as_deref()))?;
        pb.set_message("measuring");
        measure(&scene, &prepared, None)
    };
    pb.finish_and_clear();
    println!("{} frames at {} fps", report.frames, report.fps);
    print_measures(&report);
    if let Some(path) = &args.report {
        tangent_core::io::write_atomic(path, serde_json::to_string_pretty(&report)?.as_bytes())?;
        println!("report: {}", path.display());
    }
    Ok(())
}
