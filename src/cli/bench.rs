//! `tangent bench perception|speed|quality`: benchmarks (not timed tests). Each prints a
//! Markdown table and, with `--write FILE`, replaces its own section of that file
//! (`docs/benchmarks.md`).

use super::SceneArgs;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tangent_core::io::builtin::{DEFAULT_MOTION, DEFAULT_SOURCE, DEFAULT_TARGET};
use tangent_core::perception::measures::penetration::{ArmParts, PenetrationSettings};
use tangent_core::perception::measures::{contact_error, jitter, pose_change_deg};
use tangent_core::perception::{dmi_field, select_pairs, SensorSet};
use tangent_core::retarget::do_no_harm::DoNoHarm;
use tangent_core::retarget::problem::{build_problem, RetargetSettings};
use tangent_core::retarget::report::contact_pairs;
use tangent_core::retarget::scene::Scene;
use tangent_core::rig::Clip;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub which: Which,
    /// Replace this benchmark's section of this Markdown file (e.g. docs/benchmarks.md).
    #[arg(long, global = true)]
    pub write: Option<PathBuf>,
}

#[derive(clap::Subcommand, Debug)]
pub enum Which {
    /// Sensors, DMI field and measures on a 300-frame clip.
    Perception {
        #[command(flatten)]
        scene: OptionalScene,
        /// Frames of the benchmark clip (the motion is cycled to this length).
        #[arg(long, default_value_t = 300)]
        frames: usize,
    },
    /// Objective + gradient per evaluation and a full solve, at the paper's density and 4×;
    /// how time grows with frames and with pairs.
    Speed {
        #[command(flatten)]
        scene: OptionalScene,
        #[arg(long, default_value_t = 300)]
        frames: usize,
        /// Settings preset (RON or JSON) every case starts from.
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Only the solve cases whose name contains this (the growth tables are left out).
        #[arg(long)]
        only: Option<String>,
    },
    /// Source, Copy and Tangent on a fixed list of cases: every built-in contact motion from
    /// the slim body onto the other built-in bodies, and the shared BVH cases when present.
    Quality {
        /// Settings preset (RON or JSON).
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Only the cases whose name contains this.
        #[arg(long)]
        only: Option<String>,
    },
    /// A long take copied and solved at growing lengths, each in a fresh process: seconds,
    /// peak memory (`getrusage`) and its growth per frame.
    Long {
        #[command(flatten)]
        scene: OptionalScene,
        /// Frame counts, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "300,2500,20000")]
        frames: Vec<usize>,
        /// Modes, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "copy,solve")]
        modes: Vec<super::long_bench::LongMode>,
        /// Settings preset (RON or JSON).
        #[arg(long)]
        settings: Option<PathBuf>,
    },
    /// One row of `bench long`, in this process; prints one JSON line.
    #[command(hide = true)]
    LongRun {
        #[command(flatten)]
        scene: OptionalScene,
        #[arg(long)]
        frames: usize,
        #[arg(long, value_enum)]
        mode: super::long_bench::LongMode,
        #[arg(long)]
        settings: Option<PathBuf>,
    },
    /// `tangent batch` on all cores against the same jobs one after another: the built-in
    /// motions onto the built-in bodies (18 jobs) and shared takes onto shared bodies.
    Batch {
        /// `../shared/data` (the default is the folder beside the checkout).
        #[arg(long)]
        shared: Option<PathBuf>,
    },
    /// Copy fidelity over the corpus: every shared and built-in motion onto every shared and
    /// built-in body (`cli::corpus`), against the performer.
    Fidelity {
        /// `../shared/data` (the default is the folder beside the checkout).
        #[arg(long)]
        shared: Option<PathBuf>,
        /// Measure results made elsewhere instead of Tangent's copy: `DIR/MOTION__BODY.glb`
        /// per pair (names as the table gives them, `/` and `:` written `_`), the target
        /// body's joints matched by name.
        #[arg(long)]
        results: Option<PathBuf>,
    },
}

/// A scene whose files default to the built-in default scene.
#[derive(clap::Args, Debug, Clone)]
pub struct OptionalScene {
    #[arg(long, default_value = DEFAULT_SOURCE)]
    pub source: PathBuf,
    #[arg(long, default_value = DEFAULT_MOTION)]
    pub motion: PathBuf,
    #[arg(long, default_value = DEFAULT_TARGET)]
    pub target: PathBuf,
}

impl OptionalScene {
    pub fn args(&self) -> SceneArgs {
        SceneArgs::of(
            self.source.clone(),
            Some(self.motion.clone()),
            self.target.clone(),
        )
    }
}

/// `clip` cycled (or cut) to `frames` frames.
pub fn cycled(clip: &Clip, frames: usize) -> Clip {
    let n = clip.joint_count;
    let len = clip.frame_count().max(1);
    let mut out = clip.clone();
    out.rotations = (0..frames * n)
        .map(|k| clip.rotations[(k / n % len) * n + k % n])
        .collect();
    out.translations = (0..frames * n)
        .map(|k| clip.translations[(k / n % len) * n + k % n])
        .collect();
    out
}

/// Median wall time (ms) of `runs` runs of `f`.
fn time_ms<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        last = Some(f());
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], last.unwrap())
}

fn perception(scene_args: &OptionalScene, frames: usize) -> anyhow::Result<String> {
    let mut scene = Scene::load(&scene_args.args().spec())?;
    scene.source_clip = cycled(&scene.source_clip, frames);
    scene.copy = cycled(&scene.copy, frames);
    let settings = RetargetSettings::default();
    let ps = &settings.perception;
    let tris = scene.source.triangle_count();
    let (t_sensors, src_sensors) = time_ms(5, || {
        SensorSet::build(&scene.source, &scene.source_map, &ps.sensors)
    });
    let tgt_sensors = SensorSet::build(&scene.target, &scene.target_map, &ps.sensors);
    let (t_pose, posed) = time_ms(5, || {
        src_sensors.posed_clip(&scene.source, &scene.source_clip)
    });
    let (t_pairs, pairs) = time_ms(5, || {
        select_pairs(
            &src_sensors,
            &posed,
            Some(&tgt_sensors.valid_mask()),
            &ps.pairs,
        )
    });
    let (t_dmi, _) = time_ms(5, || dmi_field(&posed, &pairs));
    let parts = ArmParts::new(
        &scene.target,
        &scene.target_map,
        &PenetrationSettings::default(),
    );
    let (t_pen, pen) = time_ms(3, || parts.clip(&scene.target, &scene.copy));
    let tgt_posed = tgt_sensors.posed_clip(&scene.target, &scene.copy);
    let hand = contact_pairs(&src_sensors, &pairs);
    let r_src = tangent_core::perception::measures::arm_radius(&scene.source, &scene.source_map);
    let r_tgt = tangent_core::perception::measures::arm_radius(&scene.target, &scene.target_map);
    let (t_contact, _) = time_ms(5, || {
        contact_error(
            &posed.positions,
            &tgt_posed.positions,
            frames,
            src_sensors.len(),
            &hand,
            r_src,
            r_tgt,
        )
    });
    let (t_pose_j, _) = time_ms(5, || {
        (
            pose_change_deg(
                &scene.target.skeleton,
                &scene.target_map,
                &scene.copy,
                &scene.copy,
            ),
            jitter(&scene.target.skeleton, &scene.target_map, &scene.copy),
        )
    });
    // The solve the penetration measure judges, on the same clip.
    let prepared = build_problem(&scene, &settings).map_err(anyhow::Error::msg)?;
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let x0 = vec![0.0; prepared.problem.variable_count()];
    let (t_solve, result) = time_ms(1, || {
        tangent_core::retarget::solver::solve(
            &prepared.problem,
            &settings.weights,
            &x0,
            &settings.solve,
            &cancel,
            |_| {},
        )
    });
    let threads = rayon::current_num_threads();
    Ok(format!(
        "Scene: `{}` wearing `{}`, onto `{}`; clip cycled to {frames} frames; source mesh {tris} triangles; \
         {} sensors ({} valid), {} pairs; {threads} threads; median of 5 runs (3 for penetration, 1 for the solve).\n\n\
         | step | ms |\n|---|---:|\n\
         | sensors (ray casts on the rest mesh) | {t_sensors:.1} |\n\
         | posed sensors, {frames} frames | {t_pose:.1} |\n\
         | pair selection over the clip | {t_pairs:.1} |\n\
         | DMI field, {frames} frames | {t_dmi:.1} |\n\
         | penetration %, {frames} frames ({:.2} % on the copy) | {t_pen:.1} |\n\
         | contact error, {frames} frames | {t_contact:.2} |\n\
         | pose change + jitter | {t_pose_j:.2} |\n\
         | for comparison: the solve ({} iterations) | {t_solve:.0} |\n",
        scene_args.source.display(),
        scene_args.motion.display(),
        scene_args.target.display(),
        src_sensors.len(),
        src_sensors.valid_count(),
        pairs.len(),
        pen.clip_pct,
        result.iterations,
    ))
}

/// One case of the speed benchmark: valid sensors, pairs, the problem's size (bytes),
/// objective + gradient time (median ms) and, when asked, a full solve (s, iterations).
struct SpeedCase {
    sensors: usize,
    pairs: usize,
    problem_bytes: usize,
    evaluation_ms: f64,
    /// Seconds, iterations, coarse iterations, how it stopped, the objective at the end.
    solve: Option<(f64, usize, usize, String, f64)>,
}

/// [`SpeedCase`] for `scene` cut to `frames` frames with `settings`.
fn speed_case(
    scene: &Scene,
    frames: usize,
    settings: &RetargetSettings,
    solve: bool,
) -> anyhow::Result<SpeedCase> {
    let mut scene = scene.clone();
    scene.source_clip = cycled(&scene.source_clip, frames);
    scene.copy = cycled(&scene.copy, frames);
    let prepared = build_problem(&scene, settings).map_err(anyhow::Error::msg)?;
    let p = &prepared.problem;
    let mut ws = tangent_core::retarget::objective::Workspace::new(p);
    let x = vec![0.0; p.variable_count()];
    let mut g = vec![0.0; x.len()];
    let w = &settings.weights;
    let (t_eval, _) = time_ms(10, || p.evaluate(w, &x, &mut g, &mut ws).0);
    let solve = if solve {
        let cancel = std::sync::atomic::AtomicBool::new(false);
        // As a retarget solves: from the coarse solve when `solve.coarse_step` asks for one.
        let (t, (r, coarse)) = time_ms(1, || {
            let (x0, coarse) =
                tangent_core::retarget::run::start_of(&scene, &prepared, settings, &cancel);
            let r =
                tangent_core::retarget::solver::solve(p, w, &x0, &settings.solve, &cancel, |_| {});
            (r, coarse)
        });
        Some((
            t / 1e3,
            r.iterations,
            coarse,
            format!("{:?}", r.stop),
            r.total,
        ))
    } else {
        None
    };
    Ok(SpeedCase {
        sensors: prepared.source_sensors.valid_count(),
        pairs: p.pairs.len(),
        problem_bytes: p.heap_bytes(),
        evaluation_ms: t_eval,
        solve,
    })
}

fn speed(
    scene_args: &OptionalScene,
    frames: usize,
    settings: Option<&PathBuf>,
    only: Option<&str>,
) -> anyhow::Result<String> {
    let scene = Scene::load(&scene_args.args().spec())?;
    let joints = scene.target.skeleton.len();
    let paper = match settings {
        Some(p) => RetargetSettings::load(p)?,
        None => RetargetSettings::default(),
    };
    let mut dense = paper.clone();
    dense.perception.sensors.l_count = 8;
    dense.perception.sensors.phi_count = 8;
    let with_step = |s: &RetargetSettings, step: usize| {
        let mut s = s.clone();
        s.solve.coarse_step = step;
        s
    };
    let mut out = format!(
        "Scene: `{}` wearing `{}`, onto `{}` ({joints} joints); clip cycled to the frame counts below; \
         {} threads. Evaluation = objective + analytic gradient over all frames (median of 10); \
         solve = L-BFGS with {} ({} iterations at most per level), from the copy or from \
         a solve of every 4th frame (`solve.coarse_step`, `retarget/coarse.rs`): iterations are the full \
         solve's + the coarse one's, and the stop is the full solve's; objective = the total at the \
         solve's end (the function `--dump-problem` writes); problem = the \
         arrays the solver reads (`Problem::heap_bytes`), shared by every run: a run with new weights \
         copies none of it.\n\n\
         | case | sensors valid | pairs | frames | problem MB | evaluation ms | solve s | iterations | objective |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        scene_args.source.display(),
        scene_args.motion.display(),
        scene_args.target.display(),
        rayon::current_num_threads(),
        match settings {
            Some(p) => format!("the settings of `{}`", p.display()),
            None => "the default settings".to_string(),
        },
        paper.solve.iterations,
    );
    for (name, settings) in [
        (
            "paper density (4×4 per bone, L = 20), from the copy",
            with_step(&paper, 0),
        ),
        ("paper density, coarse to fine", with_step(&paper, 4)),
        (
            "4× density (8×8 per bone, L = 20), from the copy",
            with_step(&dense, 0),
        ),
        ("4× density, coarse to fine", with_step(&dense, 4)),
    ] {
        if only.is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let c = speed_case(&scene, frames, &settings, true)?;
        let (ts, it, coarse, stop, total) = c.solve.unwrap_or((0.0, 0, 0, String::new(), 0.0));
        out += &format!(
            "| {name} | {} | {} | {frames} | {:.1} | {:.1} | {ts:.2} | {it} + {coarse} coarse, {stop} | {total:.5} |\n",
            c.sensors,
            c.pairs,
            c.problem_bytes as f64 / 1e6,
            c.evaluation_ms
        );
    }
    if only.is_some() {
        return Ok(out);
    }
    out += "\nGrowth with frames (paper density) and with pairs (L per target part, 300 frames):\n\n\
            | frames | evaluation ms |   | L | pairs | evaluation ms |\n|---:|---:|---|---:|---:|---:|\n";
    let frame_counts = [75, 150, 300, 600];
    let ls = [5u32, 10, 20, 40];
    for (f, l) in frame_counts.iter().zip(ls) {
        let tf = speed_case(&scene, *f, &paper, false)?.evaluation_ms;
        let mut s = paper.clone();
        s.perception.pairs.targets_per_part = l;
        let c = speed_case(&scene, frames, &s, false)?;
        out += &format!(
            "| {f} | {tf:.1} |   | {l} | {} | {:.1} |\n",
            c.pairs, c.evaluation_ms
        );
    }
    out += &bytes_per_frame(&scene, frames, &paper)?;
    Ok(out)
}

/// Bytes per frame of every structure a retarget builds for a clip, at the paper's density:
/// the difference between `frames` and twice as many, over `frames` (fixed parts cancel).
fn bytes_per_frame(
    scene: &Scene,
    frames: usize,
    settings: &RetargetSettings,
) -> anyhow::Result<String> {
    use std::mem::size_of_val;
    use tangent_core::retarget::objective::Workspace;
    let sizes = |n: usize| -> anyhow::Result<Vec<(&'static str, usize, bool)>> {
        let mut s = scene.clone();
        s.source_clip = cycled(&s.source_clip, n);
        s.copy = cycled(&s.copy, n);
        let prepared = build_problem(&s, settings).map_err(anyhow::Error::msg)?;
        let p = &prepared.problem;
        let ws = Workspace::new(p);
        let posed = &prepared.source_posed;
        let clip_bytes =
            |c: &Clip| size_of_val(&c.rotations[..]) + size_of_val(&c.translations[..]);
        let x = p.variable_count() * 8;
        let parts = tangent_core::retarget::run::arm_parts(&s);
        let report = tangent_core::retarget::run::measure_with(
            &s,
            &prepared,
            &parts[0],
            &parts[1],
            Some(&s.copy),
        );
        let per_frame = |m: &tangent_core::retarget::report::Measures| {
            let f = &m.per_frame;
            4 * (f.penetration_pct.len()
                + f.contact_error.as_ref().map_or(0, |v| v.len())
                + f.fidelity_deg.as_ref().map_or(0, |v| v.len())
                + f.lowest_foot_cm.len())
        };
        let measures = per_frame(&report.source)
            + per_frame(&report.copy)
            + report.solved.as_ref().map_or(0, per_frame);
        // (name, bytes, held for the whole clip on the windowed path)
        Ok(vec![
            (
                "problem: source DMI field and flags (pairs × 17 B)",
                size_of_val(&p.source[..]) + size_of_val(&p.flags[..]),
                false,
            ),
            (
                "problem: copy pose, effectors, feet",
                p.heap_bytes() - size_of_val(&p.source[..]) - size_of_val(&p.flags[..]),
                false,
            ),
            (
                "evaluation workspace (scratch per chunk of frames, terms per frame)",
                ws.heap_bytes(),
                false,
            ),
            (
                "solver: start, x, trial x, gradients, direction; L-BFGS's 2 × memory corrections",
                x * (7 + 2 * settings.solve.memory),
                false,
            ),
            (
                "source sensors posed through the clip (pair selection, check)",
                size_of_val(&posed.positions[..]) + size_of_val(&posed.frames[..]),
                false,
            ),
            (
                "clips: source, copy and solved",
                clip_bytes(&s.source_clip) + 2 * clip_bytes(&s.copy),
                true,
            ),
            ("the solution's variables (f64)", x, true),
            (
                "per-frame measures of source, copy and solved",
                measures,
                true,
            ),
        ])
    };
    let a = sizes(frames)?;
    let b = sizes(2 * frames)?;
    let mut out = format!(
        "\nBytes per frame of what a retarget builds, at the paper's density: the size at {} frames \
         less the size at {frames}, over {frames} (fixed parts cancel). The whole-clip solve holds \
         every row for the whole clip; a take solved in windows (`retarget/windows.rs`) holds the \
         rows marked *window* for the windows in flight only (one per thread).\n\n\
         | structure | bytes / frame | held |\n|---|---:|---|\n",
        2 * frames
    );
    let (mut whole, mut clip_wide) = (0.0, 0.0);
    for ((name, x, wide), (_, y, _)) in a.iter().zip(&b) {
        let per = (*y as f64 - *x as f64) / frames as f64;
        whole += per;
        if *wide {
            clip_wide += per;
        }
        out += &format!(
            "| {name} | {per:.0} | {} |\n",
            if *wide { "whole clip" } else { "window" }
        );
    }
    out += &format!(
        "| **total, whole-clip solve** | **{whole:.0}** | |\n| **total held for the whole clip, in windows** | **{clip_wide:.0}** | |\n"
    );
    Ok(out)
}

/// One case of the quality benchmark.
pub struct QualityCase {
    pub name: String,
    pub source: PathBuf,
    pub motion: Option<PathBuf>,
    /// The source's own glTF animation, by name, when it has no separate motion.
    pub animation: Option<String>,
    pub target: PathBuf,
}

/// The fixed case list: the built-in contact motions from the slim body onto the other two;
/// with `../shared/data`, CMU and Bandai Namco mocap worn by the MakeHuman CMU body onto the
/// heavy body, the child (and, for Bandai, `Xbot`), and RobotExpressive's own animations onto
/// the heavy body and the child.
pub fn quality_cases() -> Vec<QualityCase> {
    let mut cases = Vec::new();
    for motion in ["clap", "hips", "cross", "head", "squat"] {
        for target in ["heavy", "child"] {
            cases.push(QualityCase {
                name: format!("{motion} → {target}"),
                source: PathBuf::from("builtin:slim"),
                motion: Some(PathBuf::from(format!("builtin:{motion}"))),
                animation: None,
                target: PathBuf::from(format!("builtin:{target}")),
            });
        }
    }
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if !data.is_dir() {
        return cases;
    }
    let body = |name: &str| data.join(format!("characters/{name}.glb"));
    let heavy = ("MH heavy", body("MH_short_heavy_female_game_engine_rig"));
    let child = ("MH child", body("MH_child_mixamo_rig"));
    let xbot = ("Xbot", body("Xbot"));
    let wearer = body("MH_adult_male_cmu_rig");
    for motion in ["002_10", "005_03", "002_08"] {
        for (tname, target) in [&heavy, &child] {
            cases.push(QualityCase {
                name: format!("{motion}.bvh → {tname}"),
                source: wearer.clone(),
                motion: Some(data.join(format!("motions/{motion}.bvh"))),
                animation: None,
                target: target.clone(),
            });
        }
    }
    for clip in [
        "dataset-1_bow_normal_001",
        "dataset-1_byebye_happy_001",
        "dataset-1_guide_tired_001",
        "dataset-1_punch_normal_001",
        "dataset-2_raise-up-both-hands_feminine_001",
        "dataset-2_wave-right-hand_feminine_001",
    ] {
        let short = clip
            .trim_start_matches("dataset-1_")
            .trim_start_matches("dataset-2_")
            .trim_end_matches("_001");
        for (tname, target) in [&heavy, &child, &xbot] {
            cases.push(QualityCase {
                name: format!("bandai {short} → {tname}"),
                source: wearer.clone(),
                motion: Some(data.join(format!("motions/bandai/{clip}.bvh"))),
                animation: None,
                target: target.clone(),
            });
        }
    }
    for animation in ["Wave", "Dance", "ThumbsUp", "Punch"] {
        for (tname, target) in [&heavy, &child] {
            cases.push(QualityCase {
                name: format!("Robot {animation} → {tname}"),
                source: body("RobotExpressive"),
                motion: None,
                animation: Some(animation.into()),
                target: target.clone(),
            });
        }
    }
    cases
}

/// One row of the quality table: (penetration %, contact error, pose change °, jitter, s,
/// foot skating cm/s, floating cm, sinking cm).
type Row = (
    f32,
    Option<f32>,
    Option<f32>,
    f32,
    f64,
    Option<f32>,
    Option<f32>,
    Option<f32>,
);

fn quality(settings_file: &Option<PathBuf>, only: &Option<String>) -> anyhow::Result<String> {
    let settings = match settings_file {
        Some(p) => RetargetSettings::load(p)?,
        None => RetargetSettings::default(),
    };
    let fmt =
        |v: Option<f32>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "–".into());
    let mut table = String::from(
        "| case | frames | method | penetration % | contact error | pose change (°) | jitter (m/s²) | foot skating (cm/s) | floating / sinking (cm) | seconds |\n\
         |---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut sums: [Vec<Row>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let (mut cases, mut held) = (0usize, 0usize);
    let (mut missed, mut given_up, mut blended) = (Vec::new(), Vec::new(), Vec::new());
    for case in quality_cases() {
        let name = case.name;
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        eprintln!("case {name}");
        let mut args = SceneArgs::of(case.source, case.motion, case.target);
        args.animation = case.animation;
        let t0 = Instant::now();
        let scene = Scene::load(&args.spec())?;
        let t_copy = t0.elapsed().as_secs_f64();
        let cancel = std::sync::atomic::AtomicBool::new(false);
        // Solved whole, or in windows beyond `windows.whole_up_to` frames.
        let done = tangent_core::retarget::run::retarget(&scene, &settings, &cancel, |_| {})
            .map_err(anyhow::Error::msg)?;
        let report = done.report;
        let solved = report.solved.as_ref().unwrap();
        // Tangent's seconds: the solve and the check after it.
        let rows: [(&str, &tangent_core::retarget::report::Measures, f64); 3] = [
            ("Source", &report.source, 0.0),
            ("Copy", &report.copy, t_copy),
            ("Tangent", solved, done.solve_seconds),
        ];
        for (k, (method, m, secs)) in rows.iter().enumerate() {
            let floating = m.floor.as_ref().and_then(|f| f.floating_cm);
            let sinking = m.floor.as_ref().and_then(|f| f.sinking_cm);
            let floor = match (floating, sinking) {
                (Some(a), Some(b)) => format!("{a:.2} / {b:.2}"),
                _ => "–".into(),
            };
            table += &format!(
                "| {name} | {} | {method} | {:.2} | {} | {} | {:.2} | {} | {floor} | {secs:.2} |\n",
                report.frames,
                m.penetration_pct,
                fmt(m.contact_error, 3),
                fmt(m.pose_change_deg, 2),
                m.jitter,
                fmt(m.foot_skating_cm_s, 1),
            );
            sums[k].push((
                m.penetration_pct,
                m.contact_error,
                m.pose_change_deg,
                m.jitter,
                *secs,
                m.foot_skating_cm_s,
                floating,
                sinking,
            ));
        }
        let misses = case_misses(&report.copy, solved);
        cases += 1;
        if misses.is_empty() {
            held += 1;
        } else {
            let mut why = misses.join("; ");
            if let Some(h) = report
                .do_no_harm
                .as_ref()
                .and_then(|h| h.summary(report.frames))
            {
                why += &format!(" (check after the solve: {h})");
            }
            missed.push(format!("- **{name}**: {why}"));
        }
        if let Some(g) = report.given_up.summary() {
            given_up.push(format!("- {name}: {g}"));
        }
        if let Some(h) = report
            .do_no_harm
            .as_ref()
            .and_then(|h| h.summary(report.frames))
        {
            blended.push(format!("- {name}: {h}"));
        }
    }
    let mean = |rows: &Vec<Row>, f: &dyn Fn(&Row) -> Option<f64>| {
        let v: Vec<f64> = rows.iter().filter_map(f).collect();
        if v.is_empty() {
            None
        } else {
            Some(v.iter().sum::<f64>() / v.len() as f64)
        }
    };
    let mut means = String::from(
        "| method | penetration % | contact error | pose change (°) | jitter (m/s²) | foot skating (cm/s) | floating / sinking (cm) | seconds |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut m = Vec::new();
    for (k, method) in ["Source", "Copy", "Tangent"].iter().enumerate() {
        let pen = mean(&sums[k], &|r| Some(r.0 as f64));
        let ce = mean(&sums[k], &|r| r.1.map(|v| v as f64));
        let pc = mean(&sums[k], &|r| r.2.map(|v| v as f64));
        let ji = mean(&sums[k], &|r| Some(r.3 as f64));
        let se = mean(&sums[k], &|r| Some(r.4));
        let sk = mean(&sums[k], &|r| r.5.map(|v| v as f64));
        let fl = mean(&sums[k], &|r| r.6.map(|v| v as f64));
        let si = mean(&sums[k], &|r| r.7.map(|v| v as f64));
        let f =
            |v: Option<f64>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "–".into());
        let floor = match (fl, si) {
            (Some(a), Some(b)) => format!("{a:.2} / {b:.2}"),
            _ => "–".into(),
        };
        means += &format!(
            "| {method} | {} | {} | {} | {} | {} | {floor} | {} |\n",
            f(pen, 2),
            f(ce, 3),
            f(pc, 2),
            f(ji, 2),
            f(sk, 1),
            f(se, 2)
        );
        m.push((pen, ce, pc, ji));
    }
    let (src, copy, ours) = (m[0], m[1], m[2]);
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.2} ×", a / b),
        _ => "–".into(),
    };
    let check = |ok: bool| if ok { "holds" } else { "MISSED" };
    let pen_ok = ours.0.unwrap_or(0.0) <= 0.3 * copy.0.unwrap_or(0.0) && ours.0 <= src.0;
    let ce_ok = ours.1.unwrap_or(0.0) <= 0.3 * copy.1.unwrap_or(0.0);
    let pc_ok = ours.2.unwrap_or(0.0) <= 10.0;
    let ji_ok = ours.3.unwrap_or(0.0) <= 1.2 * copy.3.unwrap_or(0.0);
    let targets = format!(
        "Targets on the means:\n\n\
         - penetration ≤ 0.3 × Copy's and ≤ Source's: Tangent/Copy = {}, Source {:.2} %: **{}**\n\
         - contact error ≤ 0.3 × Copy's: Tangent/Copy = {}: **{}**\n\
         - pose change ≤ 10°: {:.2}°: **{}**\n\
         - jitter ≤ 1.2 × Copy's: Tangent/Copy = {}: **{}**\n",
        ratio(ours.0, copy.0),
        src.0.unwrap_or(0.0),
        check(pen_ok),
        ratio(ours.1, copy.1),
        check(ce_ok),
        ours.2.unwrap_or(0.0),
        check(pc_ok),
        ratio(ours.3, copy.3),
        check(ji_ok),
    );
    let list = |v: &[String]| {
        if v.is_empty() {
            "- none\n".to_string()
        } else {
            v.join("\n") + "\n"
        }
    };
    let per_case = format!(
        "Targets on every case, compared unrounded (penetration ≤ Copy's + 0.2 points; contact \
         error ≤ Copy's + 0.0005; pose change ≤ 10°; jitter ≤ 1.5 × Copy's; foot skating ≤ \
         Copy's + 1 cm/s; floating and sinking ≤ 1 cm): **{held} of {cases} cases hold all of \
         them**. Misses:\n\n{}\n\
         Contacts given up before the solve as out of the target's reach:\n\n{}\n\
         Frames the check after the solve blended towards the copy:\n\n{}",
        list(&missed),
        list(&given_up),
        list(&blended)
    );
    Ok(format!(
        "Means over the cases:\n\n{means}\n{targets}\n{per_case}\nPer case:\n\n{table}"
    ))
}

/// The per-case targets `ours` misses against `copy`, each with its figures: the tests the
/// do-no-harm check ends on ([`DoNoHarm`]'s `*_over`), with its default tolerances.
fn case_misses(
    copy: &tangent_core::retarget::report::Measures,
    ours: &tangent_core::retarget::report::Measures,
) -> Vec<String> {
    let rule = DoNoHarm::default();
    let f = |v: f32| v as f64;
    let mut out = Vec::new();
    if rule.penetration_over(f(ours.penetration_pct), f(copy.penetration_pct)) {
        out.push(format!(
            "penetration {:.2} % against Copy's {:.2} %",
            ours.penetration_pct, copy.penetration_pct
        ));
    }
    if let (Some(a), Some(b)) = (ours.contact_error, copy.contact_error) {
        if rule.contact_over(f(a), f(b)) {
            out.push(format!("contact error {a:.4} against Copy's {b:.4}"));
        }
    }
    if let Some(p) = ours.pose_change_deg {
        if rule.pose_over(f(p)) {
            out.push(format!("pose change {p:.2}°"));
        }
    }
    if rule.jitter_over(f(ours.jitter), f(copy.jitter)) {
        out.push(format!(
            "jitter {:.3} against Copy's {:.3} ({:.2} ×)",
            ours.jitter,
            copy.jitter,
            ours.jitter / copy.jitter.max(1e-9)
        ));
    }
    if let (Some(a), Some(b)) = (ours.foot_skating_cm_s, copy.foot_skating_cm_s) {
        if rule.skating_over(f(a), f(b)) {
            out.push(format!("foot skating {a:.2} cm/s against Copy's {b:.2}"));
        }
    }
    if let Some(fl) = &ours.floor {
        for (what, v) in [("floating", fl.floating_cm), ("sinking", fl.sinking_cm)] {
            if let Some(v) = v {
                if rule.floor_over(f(v)) {
                    out.push(format!("{what} {v:.2} cm"));
                }
            }
        }
    }
    out
}

/// Replace (or append) the section `## {title}` of a Markdown file, atomically.
pub fn write_section(file: &Path, title: &str, command: &str, body: &str) -> anyhow::Result<()> {
    let old = std::fs::read_to_string(file).unwrap_or_else(|_| "# Benchmarks\n".to_string());
    let head = format!("## {title}\n");
    let section = format!("{head}\nCommand: `{command}`\n\n{}\n\n", body.trim_end());
    let new = match old.find(&head) {
        Some(a) => {
            let rest = &old[a + head.len()..];
            let b = rest
                .find("\n## ")
                .map(|b| a + head.len() + b + 1)
                .unwrap_or(old.len());
            format!("{}{section}{}", &old[..a], &old[b..])
        }
        None => format!("{}\n\n{section}", old.trim_end()),
    };
    tangent_core::io::write_atomic(file, new.as_bytes())?;
    Ok(())
}

pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    if let (Which::Speed { only: Some(_), .. }, Some(_)) = (&args.which, &args.write) {
        anyhow::bail!(
            "`bench speed --only` leaves out rows and the growth tables: it does not --write"
        );
    }
    let command = format!(
        "tangent {}",
        std::env::args().skip(1).collect::<Vec<_>>().join(" ")
    );
    let (title, body) = match &args.which {
        Which::Perception { scene, frames } => ("Perception speed", perception(scene, *frames)?),
        Which::Speed {
            scene,
            frames,
            settings,
            only,
        } => (
            "Solver speed",
            speed(scene, *frames, settings.as_ref(), only.as_deref())?,
        ),
        Which::Quality { settings, only } => ("Quality", quality(settings, only)?),
        Which::Long {
            scene,
            frames,
            modes,
            settings,
        } => (
            "Long takes",
            super::long_bench::long(scene, frames, modes, settings.as_ref())?,
        ),
        Which::LongRun {
            scene,
            frames,
            mode,
            settings,
        } => {
            let settings = match settings {
                Some(p) => RetargetSettings::load(p)?,
                None => RetargetSettings::default(),
            };
            let row = super::long_bench::long_run(scene, *frames, *mode, &settings)?;
            println!("{}", serde_json::to_string(&row)?);
            return Ok(());
        }
        Which::Batch { shared } => ("Batch", super::batch_bench::run(shared.as_deref())?),
        Which::Fidelity { shared, results } => (
            if results.is_some() {
                "Copy fidelity of other results"
            } else {
                "Copy fidelity"
            },
            super::fidelity_bench::run(shared.as_deref(), results.as_deref())?,
        ),
    };
    println!("{body}");
    if let Some(file) = &args.write {
        write_section(file, title, &command, &body)?;
        println!("written to {}", file.display());
    }
    Ok(())
}
