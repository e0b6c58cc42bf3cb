//! `tangent sensors FILE [--png OUT]`: the sensors of one character, valid share per bone.

use std::path::PathBuf;
use tangent_core::io::load;
use tangent_core::perception::settings::SensorSettings;
use tangent_core::perception::SensorSet;
use tangent_core::rig::BoneMap;

#[derive(clap::Args, Debug)]
pub struct SensorsArgs {
    /// A character (.glb/.gltf or builtin:NAME).
    pub file: PathBuf,
    /// Values of l along each bone.
    #[arg(long, default_value_t = 4)]
    pub l: u32,
    /// Directions φ around each bone.
    #[arg(long, default_value_t = 4)]
    pub phi: u32,
    /// Draw the sensors on the body to this PNG (front and three-quarter).
    #[arg(long)]
    pub png: Option<PathBuf>,
}

pub fn run(args: &SensorsArgs) -> anyhow::Result<()> {
    if let Some(out) = &args.png {
        tangent_core::io::Outputs::new()
            .input(&args.file)
            .output("--png", out)
            .check()?;
    }
    // The density is checked before anything is loaded or allocated.
    let settings = SensorSettings {
        l_count: args.l,
        phi_count: args.phi,
        ..Default::default()
    };
    settings
        .validate()
        .map_err(|e| anyhow::anyhow!("--l {} --phi {}: {e}", args.l, args.phi))?;
    let c = load::load_character(&args.file)?.character;
    let map = BoneMap::detect(&c.skeleton);
    let start = std::time::Instant::now();
    let set = SensorSet::build(&c, &map, &settings);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    println!(
        "{}: {} of {} sensors valid ({:.1} %), built in {ms:.1} ms",
        args.file.display(),
        set.valid_count(),
        set.len(),
        100.0 * set.valid_count() as f32 / set.len().max(1) as f32
    );
    for (bone, share) in set.valid_share_per_bone() {
        println!("  {:<16} {:>5.1} %", bone.name(), 100.0 * share);
    }
    if let Some(out) = &args.png {
        let img = tangent_render::sensors_view::sensors_image(&c, &set, 480, 640);
        tangent_render::raster::save_png(&img, out)?;
        println!("picture: {}", out.display());
    }
    Ok(())
}
