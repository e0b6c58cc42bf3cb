//! `tangent render`: source and target side by side at some frames, written as one PNG
//! (a row per frame), with the wgpu renderer (headless) or the CPU rasteriser.

use super::SceneArgs;
use image::RgbImage;
use std::path::PathBuf;
use tangent_core::retarget::scene::Scene;
use tangent_render::gpu::{row::RowRenderer, GpuContext};
use tangent_render::raster;
pub use tangent_render::row::{render_row, stack, RowOptions, View};

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Frames to draw, comma separated (default: five spread over the clip).
    #[arg(long, value_delimiter = ',', conflicts_with = "frame")]
    pub frames: Vec<usize>,
    /// One frame to draw (the same as `--frames N`).
    #[arg(long)]
    pub frame: Option<usize>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    /// Width and height of one frame's row, pixels.
    #[arg(long, default_value_t = 900)]
    pub width: u32,
    #[arg(long, default_value_t = 520)]
    pub height: u32,
    #[arg(long, value_enum, default_value = "three-quarter")]
    pub view: ViewArg,
    /// Draw the skeletons over the meshes.
    #[arg(long)]
    pub skeleton: bool,
    /// Paint penetrating arm vertices red (the penetration measure of METHOD.md §6).
    #[arg(long)]
    pub penetration: bool,
    /// Also solve and draw the solved motion as a third column (source, copy, solved).
    #[arg(long)]
    pub solve: bool,
    /// Settings preset for `--solve`.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Draw with wgpu (headless; falls back to the CPU with a warning when there is no
    /// adapter) or with the CPU rasteriser.
    #[arg(long, value_enum, default_value = "gpu")]
    pub renderer: Renderer,
}

/// Where the camera looks from (the renderer's [`View`], as the command line spells it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewArg {
    Front,
    ThreeQuarter,
    Side,
}

impl From<ViewArg> for View {
    fn from(v: ViewArg) -> View {
        match v {
            ViewArg::Front => View::Front,
            ViewArg::ThreeQuarter => View::ThreeQuarter,
            ViewArg::Side => View::Side,
        }
    }
}

/// Which renderer draws the rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Renderer {
    Gpu,
    Cpu,
}

use tangent_render::palette::{
    COPY as TARGET_COLOR, SOLVED as SOLVED_COLOR, SOURCE as SOURCE_COLOR,
};

pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let side = tangent_core::limits::IMAGE_SIDE;
    if args.width == 0 || args.height == 0 || args.width > side || args.height > side {
        anyhow::bail!(
            "--width {} --height {}: each must be 1 to {side} pixels ({})",
            args.width,
            args.height,
            tangent_core::limits::HOW_TO_RAISE
        );
    }
    let mut files = args.scene.spec().files();
    if let Some(s) = &args.settings {
        files.input(s);
    }
    files.output("--out", &args.out).check()?;
    let pb = super::spinner("loading and copying");
    let scene = Scene::load(&args.scene.spec())?;
    let n = scene.copy.frame_count();
    let frames: Vec<usize> = if let Some(f) = args.frame {
        vec![f]
    } else if args.frames.is_empty() {
        (0..5).map(|i| i * n.saturating_sub(1) / 4).collect()
    } else {
        args.frames.clone()
    };
    // One row per frame: the picture's height grows with the list.
    const MAX_ROWS: usize = 64;
    if frames.len() > MAX_ROWS {
        anyhow::bail!(
            "--frames lists {} frames; at most {MAX_ROWS} rows fit in one picture",
            frames.len()
        );
    }
    if let Some(bad) = frames.iter().find(|f| **f >= n) {
        anyhow::bail!("frame {bad} is past the end of the clip ({n} frames)");
    }
    let solved = if args.solve {
        pb.set_message("solving");
        let settings = match &args.settings {
            Some(p) => tangent_core::retarget::problem::RetargetSettings::load(p)?,
            None => Default::default(),
        };
        let cancel = std::sync::atomic::AtomicBool::new(false);
        if settings.windows.applies(scene.copy.frame_count()) {
            // A long take, in windows (and so in bounded memory).
            let w =
                tangent_core::retarget::windows::solve_windows(&scene, &settings, &cancel, |_| {})
                    .map_err(anyhow::Error::msg)?;
            Some(w.solved.clip)
        } else {
            let (_, solved) =
                tangent_core::retarget::run::solve_scene(&scene, &settings, &cancel, |_| {})
                    .map_err(anyhow::Error::msg)?;
            Some(solved.clip)
        }
    } else {
        None
    };
    pb.set_message("rendering");
    let mut items = vec![
        (&*scene.source, &scene.source_clip, SOURCE_COLOR),
        (&*scene.target, &scene.copy, TARGET_COLOR),
    ];
    if let Some(clip) = &solved {
        items.push((&*scene.target, clip, SOLVED_COLOR));
    }
    let opts = RowOptions {
        view: Some(args.view.into()),
        skeleton: args.skeleton,
        penetration: args.penetration,
        band: None,
    };
    let gpu = match args.renderer {
        Renderer::Cpu => None,
        Renderer::Gpu => match GpuContext::headless() {
            Ok(ctx) => Some(ctx),
            Err(e) => {
                pb.suspend(|| eprintln!("warning: {e}; drawing with the CPU rasteriser"));
                None
            }
        },
    };
    let rows: Vec<RgbImage> = match &gpu {
        Some(ctx) => {
            let mut rows = RowRenderer::new(ctx);
            frames
                .iter()
                .map(|&f| rows.render_row(ctx, &items, f, &opts, args.width, args.height))
                .collect::<Result<_, _>>()?
        }
        None => frames
            .iter()
            .map(|&f| render_row(&items, f, &opts, args.width, args.height))
            .collect(),
    };
    raster::save_png(&stack(&rows), &args.out)?;
    pb.finish_and_clear();
    let columns = if args.solve {
        "source, copy, solved"
    } else {
        "source left, copy right"
    };
    println!("{}: frames {:?} ({columns})", args.out.display(), frames);
    Ok(())
}
