//! The command line: subcommands over the headless core.

pub mod analyze;
pub mod author;
pub mod batch;
pub mod batch_bench;
pub mod bench;
pub mod corpus;
pub mod fidelity_bench;
pub mod inspect;
pub mod long_bench;
pub mod render;
pub mod retarget;
pub mod sensors;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "tangent",
    version,
    about = "Contact-aware skinned motion retargeting"
)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// With no command: open the editor on these files (a source body, a motion, a target
    /// body, or a session `.ron`); with none, on the built-in default scene.
    pub files: Vec<PathBuf>,
    #[command(flatten)]
    pub editor: EditorScript,
}

/// Scripted editor runs (screenshots, the Xvfb test, the UI benchmark); hidden from help.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct EditorScript {
    /// Press Run once the scene has loaded.
    #[arg(long, hide = true)]
    pub solve: bool,
    /// Show all sensor rays.
    #[arg(long, hide = true)]
    pub rays: bool,
    /// Save a screenshot of the window here when ready, then quit.
    #[arg(long, hide = true)]
    pub screenshot: Option<PathBuf>,
    /// Quit this many seconds after loading, printing UI frame times.
    #[arg(long, hide = true)]
    pub quit_after: Option<f32>,
    /// Settings preset (RON or JSON) to start with.
    #[arg(long, hide = true)]
    pub settings: Option<PathBuf>,
    /// Start playing.
    #[arg(long, hide = true)]
    pub play: bool,
    /// Show this frame.
    #[arg(long, hide = true)]
    pub frame: Option<usize>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Report a character's or motion's joints, meshes, animations and bone map.
    Inspect(inspect::InspectArgs),
    /// Benchmarks: figures for docs/benchmarks.md.
    Bench(bench::BenchArgs),
    /// Sensors, pairs and the measures of source and copy.
    Analyze(analyze::AnalyzeArgs),
    /// Retarget a motion from a source body onto a target body and export GLB.
    Retarget(retarget::RetargetArgs),
    /// Retarget every motion onto every target body, on all cores, resumably; `batch merge`
    /// joins the summaries of shards (docs/batch.md).
    Batch(batch::BatchArgs),
    /// A character's sensors: valid share per bone, and a picture.
    Sensors(sensors::SensorsArgs),
    /// Render source and target side by side at some frames to a PNG.
    Render(render::RenderArgs),
    /// Retarget the built-in default scene headless: GLB, JSON report and PNG in target/demo.
    Demo,
    /// Rebuild the built-in motions in assets/motions (a developer tool)
    #[command(hide = true)]
    Author(author::AuthorArgs),
}

/// Files that make a scene, shared by `retarget` and `render`.
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// The skinned body whose motion is retargeted (.glb, .gltf, .vrm).
    #[arg(long)]
    pub source: PathBuf,
    /// A motion for the source to wear first (.bvh, .glb, .gltf, .vrm).
    #[arg(long)]
    pub motion: Option<PathBuf>,
    /// Which glTF animation to use (default: the first).
    #[arg(long)]
    pub animation: Option<String>,
    /// The body that receives the motion (.glb, .gltf, .vrm).
    #[arg(long)]
    pub target: PathBuf,
    /// Bone map file (RON or JSON) for the source, instead of automatic detection.
    #[arg(long)]
    pub source_map: Option<PathBuf>,
    /// Bone map file for the motion's skeleton.
    #[arg(long)]
    pub motion_map: Option<PathBuf>,
    /// Bone map file for the target.
    #[arg(long)]
    pub target_map: Option<PathBuf>,
    /// Measure the motion's rotations from this frame (a clean T- or A-pose) instead of the
    /// reference Tangent builds from the skeleton.
    #[arg(long, value_name = "N", conflicts_with = "rest_as_is")]
    pub rest_frame: Option<usize>,
    /// Measure the motion's rotations from its rest pose exactly as the file has it (its zero
    /// pose or bind pose).
    #[arg(long)]
    pub rest_as_is: bool,
    /// The motion BVH's length unit (m, cm, mm or in) where the one decided from its skeleton
    /// is wrong (`tangent inspect` says what it decided and why).
    #[arg(long, value_name = "UNIT", value_parser = parse_units)]
    pub motion_units: Option<tangent_core::io::conventions::Units>,
}

fn parse_units(text: &str) -> Result<tangent_core::io::conventions::Units, String> {
    tangent_core::io::conventions::Units::parse(text)
        .ok_or_else(|| format!("'{text}' is no unit: give m, cm, mm or in"))
}

impl SceneArgs {
    /// Source, motion and target with automatic bone maps and reference.
    pub fn of(source: PathBuf, motion: Option<PathBuf>, target: PathBuf) -> SceneArgs {
        SceneArgs {
            source,
            motion,
            animation: None,
            target,
            source_map: None,
            motion_map: None,
            target_map: None,
            rest_frame: None,
            rest_as_is: false,
            motion_units: None,
        }
    }

    pub fn spec(&self) -> tangent_core::retarget::scene::SceneSpec {
        tangent_core::retarget::scene::SceneSpec {
            source: self.source.clone(),
            motion: self.motion.clone(),
            animation: self.animation.clone(),
            target: self.target.clone(),
            source_map: self.source_map.clone(),
            motion_map: self.motion_map.clone(),
            target_map: self.target_map.clone(),
            rest: match (self.rest_frame, self.rest_as_is) {
                (Some(n), _) => tangent_core::rig::RestChoice::Frame(n),
                (None, true) => tangent_core::rig::RestChoice::AsIs,
                (None, false) => tangent_core::rig::RestChoice::Auto,
            },
            motion_units: self.motion_units,
        }
    }
}

/// A spinner on stderr while long work runs (hidden when stderr is not a terminal).
pub fn spinner(msg: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new_spinner();
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(std::time::Duration::from_millis(120));
    pb
}

/// A bar over `frames` frames with the rate and the time left (frames overlapping two windows
/// count once).
pub fn frames_bar(frames: u64) -> indicatif::ProgressBar {
    bar(
        frames,
        "{msg} [{bar:30}] {pos}/{len} frames, {per_sec}, {eta} left",
    )
}

/// A bar over `len` steps drawn with indicatif's `template`, on stderr (hidden when stderr is
/// not a terminal).
pub fn bar(len: u64, template: &str) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(len);
    b.set_style(
        indicatif::ProgressStyle::with_template(template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b.enable_steady_tick(std::time::Duration::from_millis(200));
    b
}

/// Run the parsed command line; errors print as one line and exit non-zero.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Inspect(a)) => inspect::run(&a),
        Some(Command::Analyze(a)) => analyze::run(&a),
        Some(Command::Bench(a)) => bench::run(&a),
        Some(Command::Retarget(a)) => retarget::run(&a),
        Some(Command::Batch(a)) => batch::run(&a),
        Some(Command::Render(a)) => render::run(&a),
        Some(Command::Sensors(a)) => sensors::run(&a),
        Some(Command::Author(a)) => author::run(&a),
        Some(Command::Demo) => demo(),
        None => tangent_editor::run(tangent_editor::Launch {
            files: cli.files,
            script: tangent_editor::script::Script {
                solve: cli.editor.solve,
                screenshot: cli.editor.screenshot,
                quit_after_s: cli.editor.quit_after,
                rays: cli.editor.rays,
                settings: cli.editor.settings,
                play: cli.editor.play,
                frame: cli.editor.frame,
            },
        })
        .map_err(anyhow::Error::from),
    }
}

/// Retarget the built-in default scene (the slim body's clap onto the heavy body) headless
/// and say where the result went.
fn demo() -> anyhow::Result<()> {
    use tangent_core::io::builtin::{DEFAULT_MOTION, DEFAULT_SOURCE, DEFAULT_TARGET};
    let out_dir = PathBuf::from("target/demo");
    std::fs::create_dir_all(&out_dir)?;
    let scene = SceneArgs::of(
        DEFAULT_SOURCE.into(),
        Some(DEFAULT_MOTION.into()),
        DEFAULT_TARGET.into(),
    );
    println!("demo: {DEFAULT_MOTION} on {DEFAULT_SOURCE}, retargeted onto {DEFAULT_TARGET}");
    retarget::run(&retarget::RetargetArgs {
        scene: scene.clone(),
        out: out_dir.join("clap_on_heavy.glb"),
        mode: retarget::Mode::Solve,
        settings: None,
        report: Some(out_dir.join("clap_on_heavy.json")),
        dump_problem: None,
    })?;
    render::run(&render::RenderArgs {
        scene,
        frames: vec![],
        frame: None,
        out: out_dir.join("clap_on_heavy.png"),
        width: 900,
        height: 520,
        view: render::ViewArg::Front,
        skeleton: false,
        penetration: true,
        solve: true,
        settings: None,
        renderer: render::Renderer::Gpu,
    })
}
