//! One picture row: characters playing clips at one frame, side by side, each centred on its
//! root and standing on the grid; rows stack into a strip. The CLI's `render` and the motion
//! pictures of `author` draw with it; [`layout_row`] is what the CPU and the GPU
//! (`render::gpu::row`) pictures share.

use super::raster::{self, Camera, DrawMesh, Line, PosedCharacter};
use glam::{Affine3A, Vec3};
use image::RgbImage;
use tangent_core::perception::measures::{penetrating_vertices, PenetrationSettings};
use tangent_core::rig::{fk, BoneMap, Character, Clip};

/// Where the camera looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// Colour of penetrating vertices with [`RowOptions::penetration`] (as [`RowItem::color`]).
pub const PENETRATION_COLOR: [f32; 3] = [0.9, 0.1, 0.1];
/// Colour of the skeleton lines with [`RowOptions::skeleton`] (sRGB bytes).
pub const SKELETON_COLOR: [u8; 3] = [255, 230, 90];

/// One character of a row, posed at the row's frame and placed.
pub struct RowItem<'a> {
    pub character: &'a Character,
    /// Global joint transforms at the frame (joint space to world, before `offset`).
    pub global_pose: Vec<Affine3A>,
    /// The meshes skinned to `global_pose` (world space, before `offset`).
    pub posed: PosedCharacter,
    /// World offset that places the character in the row (metres).
    pub offset: Vec3,
    /// Colour, 0..1 as [`raster`] writes it (sRGB-encoded).
    pub color: [f32; 3],
    /// With [`RowOptions::penetration`]: per mesh, per vertex, whether it is inside the body.
    pub penetrating: Option<Vec<Vec<bool>>>,
}

impl RowItem<'_> {
    /// Per mesh, per vertex colours: [`PENETRATION_COLOR`] where penetrating, else `color`;
    /// `None` without [`RowOptions::penetration`].
    pub fn vertex_colors(&self) -> Option<Vec<Vec<[f32; 3]>>> {
        self.penetrating.as_ref().map(|meshes| {
            meshes
                .iter()
                .map(|m| {
                    m.iter()
                        .map(|&inside| {
                            if inside {
                                PENETRATION_COLOR
                            } else {
                                self.color
                            }
                        })
                        .collect()
                })
                .collect()
        })
    }
}

/// What a row shows, before any rasterising: the posed and placed characters, the lines and
/// the camera that frames them. [`render_row`] draws it on the CPU, `render::gpu::row` with wgpu.
pub struct RowLayout<'a> {
    pub items: Vec<RowItem<'a>>,
    /// Skeletons (world space, offsets applied) with [`RowOptions::skeleton`].
    pub lines: Vec<Line>,
    pub camera: Camera,
}

/// Lay out one row: each (character, clip, colour) at `frame` (clamped to each clip), side by
/// side, standing on the grid, framed for a `width × height` picture.
pub fn layout_row<'a>(
    items: &[(&'a Character, &Clip, [f32; 3])],
    frame: usize,
    opts: &RowOptions,
    width: u32,
    height: u32,
) -> RowLayout<'a> {
    let spacing = items
        .iter()
        .map(|(c, _, _)| {
            let (lo, hi) = c.rest_bounds();
            (hi.x - lo.x).max(0.5 * (hi.y - lo.y))
        })
        .fold(0.0f32, f32::max)
        * 1.08;
    let mut placed = Vec::new();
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
                SKELETON_COLOR,
            ));
        }
        let penetrating = opts.penetration.then(|| {
            let map = BoneMap::detect(&character.skeleton);
            penetrating_vertices(character, &map, &g, &PenetrationSettings::default())
        });
        placed.push(RowItem {
            character,
            posed: raster::pose_character(character, &g),
            global_pose: g,
            offset,
            color: *colour,
            penetrating,
        });
    }
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for item in &placed {
        let (l, h) = raster::bounds(&item.posed.draw_meshes(
            item.character,
            item.color,
            item.offset,
        ));
        lo = lo.min(l);
        hi = hi.max(h);
    }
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
    RowLayout {
        items: placed,
        lines,
        camera,
    }
}

/// One row: each (character, clip, colour) at `frame`, drawn with the CPU rasteriser.
pub fn render_row(
    items: &[(&Character, &Clip, [f32; 3])],
    frame: usize,
    opts: &RowOptions,
    width: u32,
    height: u32,
) -> RgbImage {
    let layout = layout_row(items, frame, opts, width, height);
    let colours: Vec<Option<Vec<Vec<[f32; 3]>>>> =
        layout.items.iter().map(RowItem::vertex_colors).collect();
    let mut meshes: Vec<DrawMesh> = Vec::new();
    for (item, colours) in layout.items.iter().zip(&colours) {
        let mut m = item
            .posed
            .draw_meshes(item.character, item.color, item.offset);
        if let Some(c) = colours {
            for (dm, cm) in m.iter_mut().zip(c) {
                dm.vertex_colors = Some(cm);
            }
        }
        meshes.extend(m);
    }
    raster::render(&meshes, &layout.lines, &layout.camera, width, height)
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
