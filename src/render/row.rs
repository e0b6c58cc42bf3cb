//! One picture row: characters playing clips at one frame, side by side, each centred on its
//! root and standing on the grid; rows stack into a strip. The CLI's `render` and the motion
//! pictures of `author` draw with it.

use super::raster::{self, Camera, DrawMesh, Line};
use crate::perception::measures::{penetrating_vertices, PenetrationSettings};
use crate::rig::{fk, BoneMap, Character, Clip};
use glam::{Affine3A, Vec3};
use image::RgbImage;

/// Where the camera looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    Front,
    ThreeQuarter,
    Side,
}

/// What a row shows.
#[derive(Clone, Copy, Debug, Default)]
pub struct RowOptions {
    pub view: Option<View>,
    /// Draw the skeletons over the meshes.
    pub skeleton: bool,
    /// Paint penetrating arm vertices red (the measure of METHOD.md §6).
    pub penetration: bool,
    /// Frame only this band of the tallest body's height (fractions, bottom and top).
    pub band: Option<[f32; 2]>,
}

/// One row: each (character, clip, colour) at `frame`.
pub fn render_row(
    items: &[(&Character, &Clip, [f32; 3])],
    frame: usize,
    opts: &RowOptions,
    width: u32,
    height: u32,
) -> RgbImage {
    let spacing = items
        .iter()
        .map(|(c, _, _)| {
            let (lo, hi) = c.rest_bounds();
            (hi.x - lo.x).max(0.5 * (hi.y - lo.y))
        })
        .fold(0.0f32, f32::max)
        * 1.08;
    let mut posed = Vec::new();
    let mut lines: Vec<Line> = Vec::new();
    for (k, (character, clip, colour)) in items.iter().enumerate() {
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
        if opts.skeleton {
            lines.extend(raster::skeleton_lines(
                &character.skeleton,
                &g,
                offset,
                [255, 230, 90],
            ));
        }
        let colours: Option<Vec<Vec<[f32; 3]>>> = opts.penetration.then(|| {
            let map = BoneMap::detect(&character.skeleton);
            penetrating_vertices(character, &map, &g, &PenetrationSettings::default())
                .iter()
                .map(|m| {
                    m.iter()
                        .map(|&inside| if inside { [0.9, 0.1, 0.1] } else { *colour })
                        .collect()
                })
                .collect()
        });
        posed.push((raster::pose_character(character, &g), offset, colours));
    }
    let mut meshes: Vec<DrawMesh> = Vec::new();
    for ((p, offset, colours), (character, _, colour)) in posed.iter().zip(items) {
        let mut m = p.draw_meshes(character, *colour, *offset);
        if let Some(c) = colours {
            for (dm, cm) in m.iter_mut().zip(c) {
                dm.vertex_colors = Some(cm);
            }
        }
        meshes.extend(m);
    }
    let (mut lo, mut hi) = raster::bounds(&meshes);
    lo.y = lo.y.min(0.0);
    if let Some([bottom, top]) = opts.band {
        let tall = items
            .iter()
            .map(|(c, _, _)| c.height())
            .fold(0.0f32, f32::max);
        lo.y = bottom * tall;
        hi.y = hi.y.min(top * tall).max(lo.y + 0.3);
    }
    let dir = match opts.view.unwrap_or(View::ThreeQuarter) {
        View::Front => Vec3::NEG_Z,
        View::ThreeQuarter => -Vec3::new(0.75, 0.3, 1.0),
        View::Side => Vec3::X,
    };
    let camera = Camera::framing_aspect(lo, hi, dir, width as f32 / height as f32);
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
