//! `tangent render`: source and target side by side at some frames, written as one PNG
//! (a row per frame), with the CPU rasteriser.

use super::SceneArgs;
use crate::render::raster::{self, Camera, DrawMesh, Line};
use crate::retarget::scene::Scene;
use crate::rig::{fk, Character, Clip};
use glam::{Affine3A, Vec3};
use image::RgbImage;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    Front,
    ThreeQuarter,
    Side,
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Frames to draw, comma separated (default: five spread over the clip).
    #[arg(long, value_delimiter = ',')]
    pub frames: Vec<usize>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    /// Width and height of one frame's row, pixels.
    #[arg(long, default_value_t = 900)]
    pub width: u32,
    #[arg(long, default_value_t = 520)]
    pub height: u32,
    #[arg(long, value_enum, default_value = "three-quarter")]
    pub view: View,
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
}

const SOURCE_COLOR: [f32; 3] = [0.55, 0.68, 0.85];
const TARGET_COLOR: [f32; 3] = [0.85, 0.62, 0.50];
const SOLVED_COLOR: [f32; 3] = [0.55, 0.80, 0.55];

/// One row: each (character, clip) at `frame`, placed side by side, each centred on its hips.
pub fn render_frame(
    items: &[(&Character, &Clip, [f32; 3])],
    frame: usize,
    view: View,
    skeleton: bool,
    penetration: bool,
    width: u32,
    height: u32,
) -> RgbImage {
    let spacing = items
        .iter()
        .map(|(c, _, _)| {
            let (lo, hi) = c.rest_bounds();
            (hi.x - lo.x).max(0.6 * (hi.y - lo.y))
        })
        .fold(0.0f32, f32::max)
        * 1.1;
    let mut posed = Vec::new();
    let mut lines: Vec<Line> = Vec::new();
    for (k, (character, clip, _)) in items.iter().enumerate() {
        let f = frame.min(clip.frame_count().saturating_sub(1));
        let g: Vec<Affine3A> = fk::global_pose(&character.skeleton, clip, f);
        let root = g
            .first()
            .map(|m| Vec3::from(m.translation))
            .unwrap_or(Vec3::ZERO);
        let x = (k as f32 - (items.len() as f32 - 1.0) / 2.0) * spacing;
        // Stand every body on the grid (y = 0): origins are often mid-body.
        let floor = character.rest_bounds().0.y;
        let offset = Vec3::new(x - root.x, -floor, -root.z);
        if skeleton {
            lines.extend(raster::skeleton_lines(
                &character.skeleton,
                &g,
                offset,
                [255, 230, 90],
            ));
        }
        // Penetrating vertices in red, the rest in the body's colour.
        let colours: Option<Vec<Vec<[f32; 3]>>> = penetration.then(|| {
            let map = crate::rig::BoneMap::detect(&character.skeleton);
            let settings = crate::perception::measures::PenetrationSettings::default();
            crate::perception::measures::penetrating_vertices(character, &map, &g, &settings)
                .iter()
                .map(|m| {
                    m.iter()
                        .map(|&inside| if inside { [0.9, 0.1, 0.1] } else { items[k].2 })
                        .collect()
                })
                .collect()
        });
        posed.push((raster::pose_character(character, &g), offset, colours));
    }
    let mut meshes: Vec<DrawMesh> = Vec::new();
    for ((p, offset, colours), (character, _, color)) in posed.iter().zip(items) {
        let mut m = p.draw_meshes(character, *color, *offset);
        if let Some(c) = colours {
            for (dm, cm) in m.iter_mut().zip(c) {
                dm.vertex_colors = Some(cm);
            }
        }
        meshes.extend(m);
    }
    let (lo, hi) = raster::bounds(&meshes);
    let lo = lo.min(Vec3::new(lo.x, 0.0, lo.z));
    let camera = match view {
        View::Front => Camera::front(lo, hi),
        View::ThreeQuarter => Camera::three_quarter(lo, hi),
        View::Side => Camera::framing(lo, hi, Vec3::X),
    };
    raster::render(&meshes, &lines, &camera, width, height)
}

/// Stack rows vertically.
pub fn stack(rows: &[RgbImage]) -> RgbImage {
    let w = rows.iter().map(|r| r.width()).max().unwrap_or(1);
    let h: u32 = rows.iter().map(|r| r.height()).sum();
    let mut out = RgbImage::new(w, h.max(1));
    let mut y = 0;
    for r in rows {
        image::imageops::overlay(&mut out, r, 0, y as i64);
        y += r.height();
    }
    out
}

pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let pb = super::spinner("loading and copying");
    let scene = Scene::load(&args.scene.spec())?;
    let n = scene.copy.frame_count();
    let frames: Vec<usize> = if args.frames.is_empty() {
        (0..5).map(|i| i * n.saturating_sub(1) / 4).collect()
    } else {
        args.frames.clone()
    };
    if let Some(bad) = frames.iter().find(|f| **f >= n) {
        anyhow::bail!("frame {bad} is past the end of the clip ({n} frames)");
    }
    let solved = if args.solve {
        pb.set_message("solving");
        let settings = match &args.settings {
            Some(p) => crate::retarget::problem::RetargetSettings::load(p)?,
            None => Default::default(),
        };
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let (clip, _, _) = crate::retarget::run::solve_scene(&scene, &settings, &cancel, |_| {})
            .map_err(anyhow::Error::msg)?;
        Some(clip)
    } else {
        None
    };
    pb.set_message("rendering");
    let mut items = vec![
        (&scene.source, &scene.source_clip, SOURCE_COLOR),
        (&scene.target, &scene.copy, TARGET_COLOR),
    ];
    if let Some(clip) = &solved {
        items.push((&scene.target, clip, SOLVED_COLOR));
    }
    let rows: Vec<RgbImage> = frames
        .iter()
        .map(|&f| {
            render_frame(
                &items,
                f,
                args.view,
                args.skeleton,
                args.penetration,
                args.width,
                args.height,
            )
        })
        .collect();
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
