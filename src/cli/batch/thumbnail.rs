//! A job's thumbnail: the target wearing the copy (left) beside the target wearing the solved
//! clip (right), at the frame where the copy penetrates most, penetrating arm vertices red;
//! drawn with the CPU rasteriser (no GPU needed, the same picture on every machine).

use image::RgbImage;
use tangent_core::retarget::run::Report;
use tangent_core::retarget::scene::Scene;
use tangent_core::rig::Clip;
use tangent_render::palette::{COPY, SOLVED};
use tangent_render::row::{render_row, RowOptions, View};

/// Thumbnail size, pixels.
pub const WIDTH: u32 = 640;
pub const HEIGHT: u32 = 400;

/// The frame to show: the copy's worst penetration (the first such frame); where the copy
/// never penetrates, its worst contact error; else the middle frame.
pub fn worst_frame(report: &Report) -> usize {
    let argmax = |v: &[f32]| -> Option<usize> {
        let (k, best) = v
            .iter()
            .enumerate()
            .fold((0, f32::NEG_INFINITY), |(bk, bv), (k, &x)| {
                if x > bv {
                    (k, x)
                } else {
                    (bk, bv)
                }
            });
        (best > 0.0).then_some(k)
    };
    let pf = &report.copy.per_frame;
    argmax(&pf.penetration_pct)
        .or_else(|| pf.contact_error.as_deref().and_then(argmax))
        .unwrap_or(report.frames / 2)
}

/// Copy beside solved on `scene`'s target at `frame`.
pub fn render(scene: &Scene, solved: &Clip, frame: usize) -> RgbImage {
    let items = [
        (&*scene.target, &scene.copy, COPY),
        (&*scene.target, solved, SOLVED),
    ];
    let opts = RowOptions {
        view: Some(View::ThreeQuarter),
        skeleton: false,
        penetration: true,
        band: None,
    };
    render_row(&items, frame, &opts, WIDTH, HEIGHT)
}
