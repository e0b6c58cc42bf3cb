//! `tangent author`: rebuild the built-in motions in `assets/motions` (a developer tool), and
//! optionally render their key frames on the slim body and copied onto the heavy body.

use crate::authoring;
use std::path::PathBuf;
use tangent_core::retarget::copy::skeletal_copy;
use tangent_core::rig::BoneMap;
use tangent_render::raster;
use tangent_render::row::{render_row, stack, RowOptions, View};

#[derive(clap::Args, Debug)]
pub struct AuthorArgs {
    /// Folder for the motions (`<name>.glb`) and `contacts.json`.
    #[arg(long, default_value = "assets/motions")]
    pub out: PathBuf,
    /// The body the motions are authored on.
    #[arg(long, default_value = "assets/characters/slim.glb")]
    pub body: PathBuf,
    /// Only these motions (comma separated; default: all).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Also render key frames to `<images>/motions_<name>.png` (slim left, copy onto
    /// `--heavy` right).
    #[arg(long)]
    pub images: Option<PathBuf>,
    #[arg(long, default_value = "assets/characters/heavy.glb")]
    pub heavy: PathBuf,
}

/// Key frames, view and the height band (fractions of the standing height) of each motion's
/// picture.
pub fn key_frames(name: &str) -> (Vec<usize>, View, [f32; 2]) {
    match name {
        "clap" => (vec![0, 28, 37, 44, 62], View::Front, [0.4, 1.02]),
        "hips" => (vec![0, 24, 45, 70, 88], View::Front, [0.35, 1.02]),
        "cross" => (vec![0, 32, 80, 140], View::ThreeQuarter, [0.4, 1.02]),
        "head" => (vec![0, 30, 70, 110], View::ThreeQuarter, [0.35, 1.02]),
        "squat" => (vec![0, 36, 70, 110], View::ThreeQuarter, [0.0, 1.02]),
        _ => (vec![0, 8, 16, 24], View::ThreeQuarter, [0.0, 1.02]),
    }
}

pub fn run(args: &AuthorArgs) -> anyhow::Result<()> {
    // The one command that rebuilds the built-in assets.
    tangent_core::io::output::allow_writing_assets();
    let reports = authoring::write_motions(&args.body, &args.out, &args.only)?;
    for r in &reports {
        println!(
            "{}: {} frames ({:.2} s), {} bytes",
            r.path.display(),
            r.frames,
            (r.frames - 1) as f32 / authoring::FPS,
            r.bytes
        );
        for (c, (lo, hi)) in r.contacts.iter().zip(&r.gaps) {
            println!(
                "  {}..={} {} / {}: gap {:.2}..{:.2} cm",
                c.frames[0],
                c.frames[1],
                c.a,
                c.b,
                lo * 100.0,
                hi * 100.0
            );
        }
    }
    if let Some(dir) = &args.images {
        let heavy = tangent_core::io::gltf_import::load_gltf(&args.heavy)?.character;
        let heavy_map = BoneMap::detect(&heavy.skeleton);
        for r in &reports {
            let asset = tangent_core::io::gltf_import::load_gltf(&r.path)?;
            let src = asset.character;
            let clip = asset
                .clips
                .first()
                .cloned()
                .ok_or_else(|| anyhow::anyhow!("{}: no animation", r.path.display()))?;
            let src_map = BoneMap::detect(&src.skeleton);
            let copy = skeletal_copy(&src.skeleton, &src_map, &clip, &heavy.skeleton, &heavy_map)?;
            let (frames, view, band) = key_frames(&r.name);
            let items = [
                (&src, &clip, tangent_render::palette::SOURCE),
                (&heavy, &copy, tangent_render::palette::COPY),
            ];
            let rows: Vec<_> = frames
                .iter()
                .map(|&f| {
                    let opts = RowOptions {
                        view: Some(view),
                        band: Some(band),
                        ..Default::default()
                    };
                    render_row(&items, f.min(r.frames - 1), &opts, 600, 300)
                })
                .collect();
            let out = dir.join(format!("motions_{}.png", r.name));
            let mut img = stack(&rows);
            // Fewer shades of the background gradient keep the PNG small.
            for p in img.pixels_mut() {
                for c in p.0.iter_mut() {
                    *c &= 0xF8;
                }
            }
            raster::save_png(&img, &out)?;
            println!("{}: frames {:?}", out.display(), frames);
        }
    }
    Ok(())
}
