//! `tangent retarget`: source body (wearing a motion) onto a target body, exported as GLB.

use super::SceneArgs;
use crate::io::{builtin, glb_export};
use crate::retarget::scene::Scene;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// The skeletal copy (METHOD.md §2).
    Copy,
}

#[derive(clap::Args, Debug)]
pub struct RetargetArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output GLB: the target character with the retargeted clip.
    #[arg(long)]
    pub out: PathBuf,
    /// How to retarget.
    #[arg(long, value_enum, default_value = "copy")]
    pub mode: Mode,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(Serialize)]
pub struct RetargetReport {
    pub source: String,
    pub motion: Option<String>,
    pub target: String,
    pub out: String,
    pub mode: &'static str,
    pub frames: usize,
    pub fps: f32,
    /// Profile bones mapped on both source and target.
    pub joints_mapped: usize,
    pub source_unmapped: Vec<String>,
    pub target_unmapped: Vec<String>,
    pub seconds: f64,
}

pub fn run(args: &RetargetArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let spec = args.scene.spec();
    // Inputs (built-in names resolved to their files) are never overwritten.
    let mut input_paths = vec![
        builtin::resolve(&spec.source)?,
        builtin::resolve(&spec.target)?,
    ];
    if let Some(m) = &spec.motion {
        input_paths.push(builtin::resolve(m)?);
    }
    let inputs: Vec<&std::path::Path> = input_paths.iter().map(|p| p.as_path()).collect();
    glb_export::refuse_overwriting_inputs(&args.out, &inputs)?;
    let pb = super::spinner("loading and copying");
    let scene = Scene::load(&spec)?;
    pb.set_message("exporting");
    glb_export::export_glb(
        &scene.target,
        std::slice::from_ref(&scene.copy),
        &args.out,
        &inputs,
    )?;
    pb.finish_and_clear();
    let joints_mapped = crate::rig::ProfileBone::ALL
        .iter()
        .filter(|b| scene.source_map.get(**b).is_some() && scene.target_map.get(**b).is_some())
        .count();
    let report = RetargetReport {
        source: spec.source.display().to_string(),
        motion: spec.motion.as_ref().map(|m| m.display().to_string()),
        target: spec.target.display().to_string(),
        out: args.out.display().to_string(),
        mode: "copy",
        frames: scene.copy.frame_count(),
        fps: scene.copy.fps,
        joints_mapped,
        source_unmapped: scene
            .source_map
            .unmapped()
            .iter()
            .map(|b| b.name().into())
            .collect(),
        target_unmapped: scene
            .target_map
            .unmapped()
            .iter()
            .map(|b| b.name().into())
            .collect(),
        seconds: start.elapsed().as_secs_f64(),
    };
    println!(
        "{}: {} frames at {} fps, {} profile bones mapped, {:.2} s",
        report.out, report.frames, report.fps, report.joints_mapped, report.seconds
    );
    if let Some(r) = &args.report {
        crate::io::write_atomic(r, serde_json::to_string_pretty(&report)?.as_bytes())?;
    }
    Ok(())
}
