//! `tangent bench fidelity`: the copy corpus (`cli::corpus`) as a table of fidelity to the
//! performer, every motion by every body, with the cases that miss the bounds and why.
//! With `--results DIR` it measures another tool's results for the same pairs instead.

use super::corpus::{self, CorpusCase};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tangent_core::perception::measures::fidelity::{fidelity, Fidelity};
use tangent_core::perception::measures::placement::{self, Share};

/// The bounds a human performer's copy must keep (degrees): mean and 95th percentile of the
/// bone direction error, over every bone and frame.
pub const MEAN_BOUND: f32 = 3.0;
pub const P95_BOUND: f32 = 8.0;

/// Where `../shared/data` is when not given: beside the checkout.
pub fn default_shared() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data")
}

/// The result file of a pair in a `--results` folder.
pub fn result_file(dir: &Path, motion: &str, body: &str) -> PathBuf {
    let clean = |s: &str| s.replace(['/', ':'], "_");
    dir.join(format!("{}__{}.glb", clean(motion), clean(body)))
}

/// Why a case misses, if it does: a bound it breaks or a wrung limb (human performers), a
/// placement it breaks (floats, sinks, hips too high or low, drifts, lies down: any
/// performer), or an error.
pub fn miss(human: bool, f: &Fidelity) -> Option<String> {
    let mut why = Vec::new();
    if human && f.mean_deg > MEAN_BOUND {
        why.push(format!("mean {:.1}° > {MEAN_BOUND}°", f.mean_deg));
    }
    if human && f.p95_deg > P95_BOUND {
        why.push(format!("p95 {:.1}° > {P95_BOUND}°", f.p95_deg));
    }
    if human && !f.wrung.is_empty() {
        why.push(format!("wrung: {}", f.wrung.join(", ")));
    }
    // Where it stands: every performer, the robot too (its feet, hips and up are as
    // measurable as a person's).
    why.extend(f.stance_flags());
    if !why.is_empty() && !f.worst.is_empty() {
        why.push(format!("worst bones {}", f.worst.join(", ")));
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// Why a result's sole misses: its skinned feet go further under the floor than the source
/// body's by more than the bound (`Scene::sole`).
pub fn sole_miss(s: Share) -> String {
    format!(
        "its feet's skin goes under the floor where the source's stands on it: 95th percentile {:.1} % of leg length > {} %",
        s.p95_pct,
        placement::SOLE_BOUND_PCT
    )
}

/// Why a case's bone maps miss, if they do: a limb whose joint is one too high (a collar taken
/// for the upper arm: `BoneMap::check`'s `JointSkipped`) on the performer, the source or the
/// target. Fidelity cannot see it: it measures each side by its own map.
pub fn map_miss(scene: &tangent_core::retarget::scene::Scene) -> Option<String> {
    use tangent_core::rig::bone_map::FindingKind;
    let mut sides = vec![
        ("source", &scene.source.skeleton, &scene.source_map),
        ("target", &scene.target.skeleton, &scene.target_map),
    ];
    if let Some(p) = &scene.performer {
        sides.push(("performer", &p.character.skeleton, &p.map));
    }
    let why: Vec<String> = sides
        .into_iter()
        .flat_map(|(side, skeleton, map)| {
            map.check(skeleton)
                .into_iter()
                .filter(|f| f.kind == FindingKind::JointSkipped)
                .map(move |f| format!("{side}'s bone map: {}", f.message))
        })
        .collect();
    (!why.is_empty()).then(|| why.join("; "))
}

/// One motion's row: its name, whether a person performed it, the fidelity of the motion worn
/// by its wearer, and per body the fidelity and the sole of the result (or why there are none).
type Row = (
    String,
    bool,
    Option<Fidelity>,
    Vec<Result<Measured, Unmeasured>>,
);

/// A result's fidelity against the performer and its sole against the source body's
/// (`Scene::sole`).
type Measured = (Option<Fidelity>, Option<Share>);

/// Why a case has no fidelity: its scene did not load, or its result file is missing or
/// holds no animation.
#[derive(Debug, thiserror::Error)]
enum Unmeasured {
    #[error(transparent)]
    Scene(#[from] tangent_core::retarget::scene::SceneError),
    #[error(transparent)]
    Result(#[from] tangent_core::io::FileError),
    #[error("{}: no animation", .0.display())]
    NoAnimation(std::path::PathBuf),
}

/// The fidelity of the motion on its wearer and the measures of one case's result: Tangent's
/// copy, or the result file for it.
fn measure(
    case: &CorpusCase,
    results: Option<&Path>,
) -> Result<(Option<Fidelity>, Measured), Unmeasured> {
    let scene = case
        .scene
        .as_ref()
        .map_err(|e| Unmeasured::Scene(e.clone()))?;
    match results {
        // The scene loaded, so the copy's fidelity is there.
        None => {
            let (worn, copy) = case.fidelity().unwrap_or((None, None));
            let sole = copy.as_ref().and_then(|f| scene.sole(&scene.copy, f));
            Ok((worn, (copy, sole)))
        }
        Some(dir) => {
            let file = result_file(dir, &case.motion.name, &corpus::body_name(&case.body));
            let asset = tangent_core::io::gltf_import::load_gltf(&file)?;
            let clip = asset
                .clips
                .first()
                .ok_or_else(|| Unmeasured::NoAnimation(file.clone()))?
                .by_joint_name(&asset.character.skeleton, &scene.target.skeleton);
            let p = scene.performance();
            let f = fidelity(&p, &scene.target_performance(&clip));
            let sole = f.as_ref().and_then(|f| scene.sole(&clip, f));
            Ok((None, (f, sole)))
        }
    }
}

/// The Markdown table and the list of misses.
pub fn run(shared: Option<&Path>, results: Option<&Path>) -> anyhow::Result<String> {
    let shared = shared.map(Path::to_path_buf).unwrap_or_else(default_shared);
    anyhow::ensure!(
        shared.is_dir(),
        "{}: no shared data here (give --shared ../shared/data)",
        shared.display()
    );
    let bodies = corpus::bodies(&shared)?;
    let names: Vec<String> = bodies.iter().map(|b| corpus::body_name(b)).collect();
    let start = Instant::now();
    // Rows in corpus order: (motion, human, worn, per body).
    let mut rows: Vec<Row> = Vec::new();
    let mut map_misses: Vec<String> = Vec::new();
    corpus::run(&shared, |case| {
        if let Some(why) = case.scene.as_ref().ok().and_then(map_miss) {
            map_misses.push(format!(
                "{} on {}: {why}",
                case.motion.name,
                corpus::body_name(&case.body)
            ));
        }
        let got = measure(&case, results);
        if rows.last().is_none_or(|r| r.0 != case.motion.name) {
            rows.push((
                case.motion.name.clone(),
                case.motion.human,
                None,
                Vec::new(),
            ));
        }
        let row = rows.last_mut().expect("pushed above");
        match got {
            Ok((worn, copy)) => {
                if row.2.is_none() {
                    row.2 = worn;
                }
                row.3.push(Ok(copy));
            }
            Err(e) => row.3.push(Err(e)),
        }
    })?;
    let seconds = start.elapsed().as_secs_f64();
    let cell = |f: &Fidelity| {
        let mark = if f.wrung.is_empty() { "" } else { " W" };
        format!("{:.1} / {:.1}{mark}", f.mean_deg, f.p95_deg)
    };
    let mut table = String::new();
    let worn_head = if results.is_some() { "" } else { " worn |" };
    writeln!(
        table,
        "| motion |{worn_head} {} | ground | sole | root | up |",
        names.join(" | ")
    )?;
    writeln!(
        table,
        "|---|{}{}---:|---:|---:|---:|",
        if results.is_some() { "" } else { "---:|" },
        "---:|".repeat(names.len())
    )?;
    let mut misses = map_misses;
    let (mut cases, mut all_mean, mut worst) = (0usize, 0.0f64, (0.0f32, String::new()));
    for (motion, human, worn, cells) in &rows {
        let mut line = format!("| {motion} |");
        if results.is_none() {
            line += &format!(
                " {} |",
                worn.as_ref().map(cell).unwrap_or_else(|| "–".into())
            );
            if let Some(w) = worn {
                if let Some(why) = miss(*human, w) {
                    misses.push(format!("{motion} worn by {}: {why}", corpus::BVH_WEARER));
                }
            }
        }
        // The placement columns: the worst body's ground and root height (95th percentiles,
        // per cent of leg length) and the performer's up with the worst result's.
        let mut ground = (f32::NAN, String::new());
        let mut sole = (f32::NAN, String::new());
        let mut root = (f32::NAN, String::new());
        let mut up = (f32::NAN, f32::NAN);
        let measured = worn.iter().map(|w| (w, "worn".to_string())).chain(
            cells.iter().zip(&names).filter_map(|(c, n)| match c {
                Ok((Some(f), _)) => Some((f, n.clone())),
                _ => None,
            }),
        );
        for (c, name) in cells.iter().zip(&names) {
            if let Ok((_, Some(s))) = c {
                if !(s.p95_pct <= sole.0) {
                    sole = (s.p95_pct, name.clone());
                }
            }
        }
        for (f, name) in measured {
            let p = &f.placement;
            if let Some(g) = p.ground.filter(|g| !(g.p95_pct <= ground.0)) {
                ground = (g.p95_pct, name.clone());
            }
            if let Some(r) = p.root_height.filter(|r| !(r.p95_pct <= root.0)) {
                root = (r.p95_pct, name.clone());
            }
            if let Some(u) = p.performer_up {
                up.0 = u.deg;
            }
            if let Some(u) = p.result_up.filter(|u| !(u.deg <= up.1)) {
                up.1 = u.deg;
            }
        }
        let worst_of = |(v, n): &(f32, String)| {
            if v.is_nan() {
                "–".to_string()
            } else {
                format!("{v:.1} ({n})")
            }
        };
        let deg = |v: f32| {
            if v.is_nan() {
                "–".to_string()
            } else {
                format!("{v:.1}")
            }
        };
        let placement_cells = format!(
            " {} | {} | {} | {} / {} |",
            worst_of(&ground),
            worst_of(&sole),
            worst_of(&root),
            deg(up.0),
            deg(up.1)
        );
        for (c, name) in cells.iter().zip(&names) {
            match c {
                Ok((Some(f), sole)) => {
                    line += &format!(" {} |", cell(f));
                    if let Some(s) = sole.filter(|s| s.p95_pct > placement::SOLE_BOUND_PCT) {
                        misses.push(format!("{motion} on {name}: {}", sole_miss(s)));
                    }
                    cases += 1;
                    all_mean += f.mean_deg as f64;
                    if f.p95_deg > worst.0 {
                        worst = (f.p95_deg, format!("{motion} on {name}"));
                    }
                    if let Some(why) = miss(*human, f) {
                        misses.push(format!("{motion} on {name}: {why}"));
                    }
                }
                Ok((None, _)) => {
                    line += " – |";
                    misses.push(format!("{motion} on {name}: no bone to compare"));
                }
                Err(e) => {
                    line += " error |";
                    misses.push(format!("{motion} on {name}: {e}"));
                }
            }
        }
        writeln!(table, "{line}{placement_cells}")?;
    }
    let mut out = String::new();
    writeln!(
        out,
        "Mean / 95th percentile of the bone direction error against the performer, degrees, \
         over every compared bone and frame (METHOD.md §6 beside, `perception::measures::fidelity`); \
         W marks a wrung limb (twist off by more than 90°). Rows: motions (BVH and animation \
         libraries worn by `{}` first, glTF motions played by their own body); columns: target \
         bodies; \"worn\" is the motion on its wearer. Bounds for human performers: mean ≤ \
         {MEAN_BOUND}°, p95 ≤ {P95_BOUND}°, no wrung limb.\n\n\
         Where each copy stands (`perception::measures::placement`), the worst of the row's \
         bodies (worn included), 95th percentiles in per cent of leg length: **ground**, the \
         feet off the floor (each side against its own floor) over the frames the performer \
         stands on its floor; **sole**, the same from the skin (bodies only, not worn): how much \
         further the feet's skin goes under the floor its rest stands on than the source body's \
         does (`placement::sole`); **root**, the hips' height over their standing height where the \
         performer's feet are off the floor. **up**: the performer's body axis from the world's \
         up in its most upright frames / the worst body's at rest, degrees. Bounds for every \
         performer: ground ≤ {}%, sole ≤ {}%, root ≤ {}%, up ≤ {}° (a performer lying down in every frame \
         only where its rest pose does not stand either), whole-body tilt ≤ {}°, drift ≤ {}% \
         of the hip height; and no bone map with a limb one joint off.\n",
        corpus::BVH_WEARER,
        placement::GROUND_BOUND_PCT,
        placement::SOLE_BOUND_PCT,
        placement::ROOT_BOUND_PCT,
        placement::UP_BOUND_DEG,
        tangent_core::perception::measures::fidelity::TILT_BOUND_DEG,
        placement::DRIFT_BOUND_PCT,
    )?;
    writeln!(out, "{table}")?;
    writeln!(
        out,
        "{cases} copies in {seconds:.1} s; mean of the means {:.2}°; largest p95 {:.1}° ({}).\n",
        all_mean / cases.max(1) as f64,
        worst.0,
        worst.1
    )?;
    if misses.is_empty() {
        writeln!(out, "Misses: none.")?;
    } else {
        writeln!(out, "Misses ({}):\n", misses.len())?;
        for m in &misses {
            writeln!(out, "- {m}")?;
        }
    }
    Ok(out)
}
