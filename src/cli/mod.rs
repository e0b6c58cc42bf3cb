//! The command line: subcommands over the headless core.

pub mod author;
pub mod inspect;
pub mod render;
pub mod retarget;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "tangent",
    version,
    about = "Contact-aware skinned motion retargeting"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Report a character's or motion's joints, meshes, animations and bone map.
    Inspect(inspect::InspectArgs),
    /// Retarget a motion from a source body onto a target body and export GLB.
    Retarget(retarget::RetargetArgs),
    /// Render source and target side by side at some frames to a PNG.
    Render(render::RenderArgs),
    /// Rebuild the built-in motions in assets/motions (a developer tool)
    #[command(hide = true)]
    Author(author::AuthorArgs),
}

/// Files that make a scene, shared by `retarget` and `render`.
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// The skinned body whose motion is retargeted (.glb/.gltf).
    #[arg(long)]
    pub source: PathBuf,
    /// A motion for the source to wear first (.bvh, .glb, .gltf).
    #[arg(long)]
    pub motion: Option<PathBuf>,
    /// Which glTF animation to use (default: the first).
    #[arg(long)]
    pub animation: Option<String>,
    /// The body that receives the motion (.glb/.gltf).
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
}

impl SceneArgs {
    pub fn spec(&self) -> crate::retarget::scene::SceneSpec {
        crate::retarget::scene::SceneSpec {
            source: self.source.clone(),
            motion: self.motion.clone(),
            animation: self.animation.clone(),
            target: self.target.clone(),
            source_map: self.source_map.clone(),
            motion_map: self.motion_map.clone(),
            target_map: self.target_map.clone(),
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

/// Run the parsed command line; errors print as one line and exit non-zero.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Inspect(a)) => inspect::run(&a),
        Some(Command::Retarget(a)) => retarget::run(&a),
        Some(Command::Render(a)) => render::run(&a),
        Some(Command::Author(a)) => author::run(&a),
        None => demo(),
    }
}

/// No arguments: until the editor exists, retarget a contact-rich clip from the shared data
/// (when it is there) and say where the result went.
fn demo() -> anyhow::Result<()> {
    let data = PathBuf::from("../shared/data");
    if !data.is_dir() {
        println!("tangent: no built-in scene yet and ../shared/data is missing.");
        println!("Try: tangent retarget --source BODY.glb --motion CLIP.bvh --target OTHER.glb --out OUT.glb");
        println!("     tangent --help");
        return Ok(());
    }
    let out_dir = PathBuf::from("target/demo");
    std::fs::create_dir_all(&out_dir)?;
    let args = retarget::RetargetArgs {
        scene: SceneArgs {
            source: data.join("characters/MH_adult_male_cmu_rig.glb"),
            motion: Some(data.join("motions/005_03.bvh")),
            animation: None,
            target: data.join("characters/MH_short_heavy_female_game_engine_rig.glb"),
            source_map: None,
            motion_map: None,
            target_map: None,
        },
        out: out_dir.join("005_03_on_heavy.glb"),
        mode: retarget::Mode::Copy,
        report: Some(out_dir.join("005_03_on_heavy.json")),
    };
    println!("demo: 005_03.bvh worn by the CMU-rigged adult, copied onto the heavy body");
    retarget::run(&args)
}
