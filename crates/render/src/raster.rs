//! A small CPU rasteriser that renders posed skinned characters to PNG, headless.
//!
//! The CLI's fallback when there is no wgpu adapter (`render::gpu` draws the same pictures),
//! and the reference the GPU renderer's tests compare with. It draws triangle meshes ([`DrawMesh`]) with a z-buffer, perspective-correct
//! interpolation, two-sided Lambert lighting (a headlight plus a key light, over ambient), a
//! gradient background and a ground grid at `y = 0`; then line segments ([`Line`], e.g.
//! skeletons from [`skeleton_lines`]) on top. Rendering runs over horizontal bands with rayon
//! and supersamples 2×2 by default.
//!
//! ```no_run
//! # use tangent_render::raster::*;
//! # use tangent_core::rig::Character;
//! # fn demo(character: &Character, pose: &[glam::Affine3A]) {
//! let posed = pose_character(character, pose);
//! let meshes = posed.draw_meshes(character, [0.8, 0.8, 0.8], glam::Vec3::ZERO);
//! let lines = skeleton_lines(&character.skeleton, pose, glam::Vec3::ZERO, [255, 200, 0]);
//! let (lo, hi) = bounds(&meshes);
//! let img = render(&meshes, &lines, &Camera::three_quarter(lo, hi), 800, 600);
//! save_png(&img, std::path::Path::new("out.png")).unwrap();
//! # }
//! ```
//!
//! Coordinates are metres, Y up; characters face roughly +Z, so the front view looks along -Z.
//! Triangles with a vertex behind the near plane are skipped (not clipped); lines are clipped.

use glam::{Affine3A, Mat4, Vec2, Vec3, Vec4};
use image::RgbImage;
use rayon::prelude::*;
use std::path::Path;
use tangent_core::io::{FileError, FileErrorKind};
use tangent_core::rig::{fk, skinning, Character, Skeleton};

// ---------------------------------------------------------------------------------------------
// Camera

/// How a [`Camera`] projects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Perspective with this vertical field of view (degrees).
    Perspective { fov_y_deg: f32 },
    /// Orthographic; `half_height` is half the visible height in metres.
    Orthographic { half_height: f32 },
}

/// A look-at camera. The image's aspect ratio comes from the render size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    /// Approximate up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    pub projection: Projection,
    /// Near and far clip distances along the view direction (metres), `0 < near < far`.
    pub near: f32,
    pub far: f32,
}

/// Field of view [`Camera::framing`] uses.
pub const DEFAULT_FOV_Y_DEG: f32 = 35.0;

impl Camera {
    /// A perspective camera at `eye` looking at `target`, Y up, near/far from the distance.
    pub fn perspective(eye: Vec3, target: Vec3, fov_y_deg: f32) -> Camera {
        let d = (target - eye).length().max(1e-3);
        Camera {
            eye,
            target,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg },
            near: (d * 0.01).max(1e-3),
            far: d * 100.0 + 10.0,
        }
    }

    /// A perspective camera that frames the box `lo..hi` looking along `view_dir` (the direction
    /// the camera looks, e.g. `-Z` for a front view), assuming a square or wider image.
    pub fn framing(lo: Vec3, hi: Vec3, view_dir: Vec3) -> Camera {
        Self::framing_aspect(lo, hi, view_dir, 1.0)
    }

    /// [`Camera::framing`] for an image of aspect ratio `aspect` (width / height): the box fills
    /// about 90% of the tighter dimension.
    pub fn framing_aspect(lo: Vec3, hi: Vec3, view_dir: Vec3, aspect: f32) -> Camera {
        let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo.cmple(hi).all() {
            (lo, hi)
        } else {
            (Vec3::splat(-0.5), Vec3::splat(0.5))
        };
        let dir = view_dir.try_normalize().unwrap_or(Vec3::NEG_Z);
        let up0 = if dir.y.abs() > 0.99 {
            Vec3::NEG_Z
        } else {
            Vec3::Y
        };
        let right = dir.cross(up0).normalize();
        let up = right.cross(dir);
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo) * 0.5).length().max(1e-3);
        let t = (DEFAULT_FOV_Y_DEG.to_radians() * 0.5).tan() * 0.9;
        let th = t * aspect.max(1e-3);
        // A corner at offset q from the centre lies at depth d + q·dir from the eye; it fits
        // when |q·right| <= th (d + q·dir) and |q·up| <= t (d + q·dir).
        let mut d: f32 = 0.0;
        let mut f_min: f32 = 0.0;
        for i in 0..8 {
            let p = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let q = p - centre;
            let (x, y, f) = (q.dot(right), q.dot(up), q.dot(dir));
            d = d.max(x.abs() / th - f).max(y.abs() / t - f);
            f_min = f_min.min(f);
        }
        d = d.max(-f_min + 0.05 * radius).max(1e-2);
        Camera {
            eye: centre - dir * d,
            target: centre,
            up: up0,
            projection: Projection::Perspective {
                fov_y_deg: DEFAULT_FOV_Y_DEG,
            },
            near: (d * 0.01).max(1e-3),
            far: (d + radius) * 100.0,
        }
    }

    /// Front view: from +Z looking along -Z.
    pub fn front(lo: Vec3, hi: Vec3) -> Camera {
        Self::framing(lo, hi, Vec3::NEG_Z)
    }

    /// Three-quarter view: from the front right (+X, +Z), a little above.
    pub fn three_quarter(lo: Vec3, hi: Vec3) -> Camera {
        Self::framing(lo, hi, -Vec3::new(0.75, 0.35, 1.0))
    }

    /// The same view made orthographic, keeping the visible height at the target.
    pub fn orthographic(mut self) -> Camera {
        if let Projection::Perspective { fov_y_deg } = self.projection {
            let d = (self.target - self.eye).length();
            self.projection = Projection::Orthographic {
                half_height: d * (fov_y_deg.to_radians() * 0.5).tan(),
            };
        }
        self
    }

    /// Pixel position (x right, y down, pixel centres at `i + 0.5`) of world point `p` in a
    /// `width × height` image, or `None` behind the near plane.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<Vec2> {
        let c = self.view_proj(width as f32 / height as f32) * p.extend(1.0);
        if !(c.w > 0.0 && c.z >= 0.0) {
            return None;
        }
        Some(Vec2::new(
            (c.x / c.w * 0.5 + 0.5) * width as f32,
            (0.5 - c.y / c.w * 0.5) * height as f32,
        ))
    }

    /// Unit view direction (eye towards target).
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye)
            .try_normalize()
            .unwrap_or(Vec3::NEG_Z)
    }

    /// Orthonormal camera basis `(right, up, forward)`.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let f = self.forward();
        let r = f
            .cross(self.up)
            .try_normalize()
            .unwrap_or_else(|| f.any_orthonormal_vector());
        (r, r.cross(f), f)
    }

    /// World to clip space: right-handed view, clip depth 0 at `near` and 1 at `far` (the wgpu
    /// convention); `w` is the distance along the view direction for perspective.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let (r, u, f) = self.basis();
        let e = self.eye;
        let view = Mat4::from_cols(
            Vec4::new(r.x, u.x, -f.x, 0.0),
            Vec4::new(r.y, u.y, -f.y, 0.0),
            Vec4::new(r.z, u.z, -f.z, 0.0),
            Vec4::new(-r.dot(e), -u.dot(e), f.dot(e), 1.0),
        );
        let near = self.near.max(1e-6);
        let far = self.far.max(near * 2.0);
        let aspect = aspect.max(1e-6);
        let proj = match self.projection {
            Projection::Perspective { fov_y_deg } => {
                let g = 1.0 / (fov_y_deg.clamp(1e-3, 179.0).to_radians() * 0.5).tan();
                let k = 1.0 / (near - far);
                Mat4::from_cols(
                    Vec4::new(g / aspect, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, g, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, far * k, -1.0),
                    Vec4::new(0.0, 0.0, near * far * k, 0.0),
                )
            }
            Projection::Orthographic { half_height } => {
                let h = half_height.max(1e-6);
                let k = 1.0 / (near - far);
                Mat4::from_cols(
                    Vec4::new(1.0 / (h * aspect), 0.0, 0.0, 0.0),
                    Vec4::new(0.0, 1.0 / h, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, k, 0.0),
                    Vec4::new(0.0, 0.0, near * k, 1.0),
                )
            }
        };
        proj * view
    }
}

// ---------------------------------------------------------------------------------------------
// Scene input

/// A triangle mesh to draw. Positions and normals are world space (metres); `offset` is added
/// to every position (to place several characters side by side). Either winding is fine; both
/// sides are lit.
#[derive(Clone, Copy, Debug)]
pub struct DrawMesh<'a> {
    pub positions: &'a [Vec3],
    /// Per-vertex normals (same length as `positions`); `None` (or a length mismatch) gives flat
    /// shading from the face normals.
    pub normals: Option<&'a [Vec3]>,
    pub triangles: &'a [[u32; 3]],
    /// Base colour, linear 0..1 (used where `vertex_colors` is `None`).
    pub color: [f32; 3],
    /// Per-vertex colours 0..1 (e.g. heatmaps), same length as `positions`; overrides `color`.
    pub vertex_colors: Option<&'a [[f32; 3]]>,
    pub offset: Vec3,
}

impl<'a> DrawMesh<'a> {
    /// A mesh with one colour, no offset.
    pub fn new(
        positions: &'a [Vec3],
        normals: Option<&'a [Vec3]>,
        triangles: &'a [[u32; 3]],
        color: [f32; 3],
    ) -> Self {
        DrawMesh {
            positions,
            normals,
            triangles,
            color,
            vertex_colors: None,
            offset: Vec3::ZERO,
        }
    }
}

/// A line segment (world space, metres) drawn after the meshes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub a: Vec3,
    pub b: Vec3,
    pub color: [u8; 3],
    /// Hidden behind meshes when true; drawn on top of everything when false.
    pub depth_test: bool,
    /// Width in output pixels (about; rounded to whole supersampled pixels).
    pub width: f32,
}

impl Line {
    /// A 1-pixel line drawn on top (no depth test).
    pub fn new(a: Vec3, b: Vec3, color: [u8; 3]) -> Self {
        Line {
            a,
            b,
            color,
            depth_test: false,
            width: 1.0,
        }
    }

    pub fn with_depth_test(mut self, on: bool) -> Self {
        self.depth_test = on;
        self
    }

    pub fn with_width(mut self, width: f32) -> Self {
        self.width = width;
        self
    }
}

/// Bounds of the meshes' positions (with their offsets); `(+inf, -inf)` when there are none.
pub fn bounds(meshes: &[DrawMesh]) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for m in meshes {
        for p in m.positions {
            lo = lo.min(*p + m.offset);
            hi = hi.max(*p + m.offset);
        }
    }
    (lo, hi)
}

/// Everything [`render_with`] takes besides the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Supersampling factor per axis (1 = off, 2 = 2×2, clamped to 1..=4).
    pub supersample: u32,
    /// Draw a ground grid at y = 0 (depth-tested, so meshes hide it).
    pub grid: bool,
    /// Grid cell size (metres).
    pub grid_spacing: f32,
    /// Half the grid's side (metres); `None`: from the camera distance.
    pub grid_half_extent: Option<f32>,
    pub grid_color: [u8; 3],
    /// Background gradient, top row to bottom row.
    pub background_top: [u8; 3],
    pub background_bottom: [u8; 3],
    /// Ambient light (0..1); the headlight and key light add to it.
    pub ambient: f32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            supersample: 2,
            grid: true,
            grid_spacing: 0.5,
            grid_half_extent: None,
            grid_color: [92, 98, 110],
            background_top: [62, 68, 82],
            background_bottom: [22, 24, 30],
            ambient: 0.2,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Rendering

/// Render with the default [`RenderOptions`] (2×2 supersampling, ground grid on).
pub fn render(
    meshes: &[DrawMesh],
    lines: &[Line],
    camera: &Camera,
    width: u32,
    height: u32,
) -> RgbImage {
    render_with(
        meshes,
        lines,
        camera,
        width,
        height,
        &RenderOptions::default(),
    )
}

/// Triangle prepared for rasterisation (screen space of the supersampled buffer).
struct Tri {
    /// Screen x, y of vertex 0.
    x0: f32,
    y0: f32,
    /// Barycentrics of vertices 1 and 2: `w1 = a1·dx + b1·dy`, `w2 = a2·dx + b2·dy` with
    /// `(dx, dy)` from vertex 0; `w0 = 1 - w1 - w2`.
    a1: f32,
    b1: f32,
    a2: f32,
    b2: f32,
    /// Depth (NDC z) and 1/w per vertex.
    z: [f32; 3],
    inv_w: [f32; 3],
    /// Inclusive pixel bounds.
    px0: u32,
    px1: u32,
    py0: u32,
    py1: u32,
    mesh: u32,
    idx: [u32; 3],
    /// +1 or -1: applied to the interpolated vertex normals so they face the camera.
    normal_sign: f32,
    /// Face normal, turned towards the camera (flat shading).
    face_n: Vec3,
}

/// Rows per band (in supersampled pixels) that one rayon task rasterises.
const BAND_ROWS: usize = 16;

/// Render meshes and lines to a `width × height` image.
pub fn render_with(
    meshes: &[DrawMesh],
    lines: &[Line],
    camera: &Camera,
    width: u32,
    height: u32,
    opts: &RenderOptions,
) -> RgbImage {
    let width = width.max(1);
    let height = height.max(1);
    let ss = opts.supersample.clamp(1, 4);
    let sw = (width * ss) as usize;
    let sh = (height * ss) as usize;
    let aspect = width as f32 / height as f32;
    let vp = camera.view_proj(aspect);
    let (cam_right, cam_up, cam_fwd) = camera.basis();
    let perspective = matches!(camera.projection, Projection::Perspective { .. });
    // Headlight: a directional light along the view direction (flat faces shade evenly).
    let head = -cam_fwd;
    // Key light from the upper left, in front of the character (camera relative).
    let key = (-cam_fwd * 0.55 + cam_up * 0.75 - cam_right * 0.45).normalize();

    // Vertices to screen space: [x, y, z_ndc, 1/w]; 1/w < 0 marks a vertex behind the near plane.
    let to_screen = |p: Vec3| -> [f32; 4] {
        let c = vp * Vec4::new(p.x, p.y, p.z, 1.0);
        if !(c.w > 0.0 && c.z > 0.0 && c.is_finite()) {
            return [0.0, 0.0, 0.0, -1.0];
        }
        let iw = 1.0 / c.w;
        [
            (c.x * iw * 0.5 + 0.5) * sw as f32,
            (0.5 - c.y * iw * 0.5) * sh as f32,
            c.z * iw,
            iw,
        ]
    };
    let screen: Vec<Vec<[f32; 4]>> = meshes
        .iter()
        .map(|m| {
            m.positions
                .par_iter()
                .map(|p| to_screen(*p + m.offset))
                .collect()
        })
        .collect();

    // Triangle setup.
    let mut tris: Vec<Tri> = Vec::new();
    for (mi, m) in meshes.iter().enumerate() {
        let sv = &screen[mi];
        let normals = m.normals.filter(|n| n.len() == m.positions.len());
        let nv = m.positions.len();
        tris.par_extend(m.triangles.par_iter().filter_map(|t| {
            let [i0, i1, i2] = *t;
            if (i0 as usize) >= nv || (i1 as usize) >= nv || (i2 as usize) >= nv {
                return None;
            }
            let (s0, s1, s2) = (sv[i0 as usize], sv[i1 as usize], sv[i2 as usize]);
            if s0[3] <= 0.0 || s1[3] <= 0.0 || s2[3] <= 0.0 {
                return None;
            }
            let (e1x, e1y) = (s1[0] - s0[0], s1[1] - s0[1]);
            let (e2x, e2y) = (s2[0] - s0[0], s2[1] - s0[1]);
            let area = e1x * e2y - e1y * e2x;
            if area.is_nan() || area.abs() <= 1e-9 || !area.is_finite() {
                return None;
            }
            let xmin = s0[0].min(s1[0]).min(s2[0]);
            let xmax = s0[0].max(s1[0]).max(s2[0]);
            let ymin = s0[1].min(s1[1]).min(s2[1]);
            let ymax = s0[1].max(s1[1]).max(s2[1]);
            // Pixel centres at i + 0.5 inside [xmin, xmax].
            let px0 = (xmin - 0.5).ceil().max(0.0);
            let px1 = (xmax - 0.5).floor().min(sw as f32 - 1.0);
            let py0 = (ymin - 0.5).ceil().max(0.0);
            let py1 = (ymax - 0.5).floor().min(sh as f32 - 1.0);
            if px0 > px1 || py0 > py1 {
                return None;
            }
            let inv_area = 1.0 / area;
            let p0 = m.positions[i0 as usize] + m.offset;
            let p1 = m.positions[i1 as usize] + m.offset;
            let p2 = m.positions[i2 as usize] + m.offset;
            // Which side faces the camera is decided from the centroid's view direction.
            let to_eye = if perspective {
                camera.eye - (p0 + p1 + p2) / 3.0
            } else {
                -cam_fwd
            };
            let mut face_n = (p1 - p0).cross(p2 - p0).normalize_or_zero();
            if face_n.dot(to_eye) < 0.0 {
                face_n = -face_n;
            }
            let normal_sign = match normals {
                Some(n) => {
                    let s = n[i0 as usize] + n[i1 as usize] + n[i2 as usize];
                    if s.dot(face_n) < 0.0 {
                        -1.0
                    } else {
                        1.0
                    }
                }
                None => 1.0,
            };
            Some(Tri {
                x0: s0[0],
                y0: s0[1],
                // Cramer's rule on (p - v0) = w1 (v1 - v0) + w2 (v2 - v0).
                a1: e2y * inv_area,
                b1: -e2x * inv_area,
                a2: -e1y * inv_area,
                b2: e1x * inv_area,
                z: [s0[2], s1[2], s2[2]],
                inv_w: [s0[3], s1[3], s2[3]],
                px0: px0 as u32,
                px1: px1 as u32,
                py0: py0 as u32,
                py1: py1 as u32,
                mesh: mi as u32,
                idx: [i0, i1, i2],
                normal_sign,
                face_n,
            })
        }));
    }

    // Bin triangles by band (compressed rows: offsets + indices).
    let bands = sh.div_ceil(BAND_ROWS);
    let mut bin_start = vec![0u32; bands + 1];
    for t in &tris {
        for b in (t.py0 as usize / BAND_ROWS)..=(t.py1 as usize / BAND_ROWS) {
            bin_start[b + 1] += 1;
        }
    }
    for b in 0..bands {
        bin_start[b + 1] += bin_start[b];
    }
    let mut fill = bin_start.clone();
    let mut bin = vec![0u32; bin_start[bands] as usize];
    for (ti, t) in tris.iter().enumerate() {
        for b in (t.py0 as usize / BAND_ROWS)..=(t.py1 as usize / BAND_ROWS) {
            bin[fill[b] as usize] = ti as u32;
            fill[b] += 1;
        }
    }

    let mut color = vec![[0u8; 3]; sw * sh];
    let mut depth = vec![f32::INFINITY; sw * sh];
    let bg_top = opts.background_top.map(|c| c as f32);
    let bg_bot = opts.background_bottom.map(|c| c as f32);
    let ambient = opts.ambient.clamp(0.0, 1.0);
    let k_head = 0.62 * (1.0 - ambient * 0.5);
    let k_key = 0.38 * (1.0 - ambient * 0.5);

    color
        .par_chunks_mut(BAND_ROWS * sw)
        .zip(depth.par_chunks_mut(BAND_ROWS * sw))
        .enumerate()
        .for_each(|(band, (cband, dband))| {
            let y_base = band * BAND_ROWS;
            let rows = cband.len() / sw;
            // Background gradient.
            for r in 0..rows {
                let t = (y_base + r) as f32 / (sh.max(2) - 1) as f32;
                let c = [0, 1, 2].map(|k| (bg_top[k] + (bg_bot[k] - bg_top[k]) * t + 0.5) as u8);
                cband[r * sw..(r + 1) * sw].fill(c);
            }
            let y_end = y_base + rows - 1;
            for &ti in &bin[bin_start[band] as usize..bin_start[band + 1] as usize] {
                let t = &tris[ti as usize];
                let m = &meshes[t.mesh as usize];
                let normals = m.normals.filter(|n| n.len() == m.positions.len());
                let vcols = m.vertex_colors.filter(|c| c.len() == m.positions.len());
                let [i0, i1, i2] = t.idx.map(|i| i as usize);
                let (n0, n1, n2) = match normals {
                    Some(n) => (
                        n[i0] * t.normal_sign,
                        n[i1] * t.normal_sign,
                        n[i2] * t.normal_sign,
                    ),
                    None => (t.face_n, t.face_n, t.face_n),
                };
                let (c0, c1, c2) = match vcols {
                    Some(c) => (Vec3::from(c[i0]), Vec3::from(c[i1]), Vec3::from(c[i2])),
                    None => {
                        let c = Vec3::from(m.color);
                        (c, c, c)
                    }
                };
                let flat_color = vcols.is_none();
                let base = Vec3::from(m.color);
                let ys = (t.py0 as usize).max(y_base);
                let ye = (t.py1 as usize).min(y_end);
                for y in ys..=ye {
                    let dy = y as f32 + 0.5 - t.y0;
                    let r1 = t.b1 * dy;
                    let r2 = t.b2 * dy;
                    let row = (y - y_base) * sw;
                    for x in t.px0 as usize..=t.px1 as usize {
                        let dx = x as f32 + 0.5 - t.x0;
                        let w1 = t.a1 * dx + r1;
                        let w2 = t.a2 * dx + r2;
                        let w0 = 1.0 - w1 - w2;
                        const EPS: f32 = -1e-6;
                        if w0 < EPS || w1 < EPS || w2 < EPS {
                            continue;
                        }
                        let z = w0 * t.z[0] + w1 * t.z[1] + w2 * t.z[2];
                        let di = row + x;
                        if z >= dband[di] {
                            continue;
                        }
                        dband[di] = z;
                        // Perspective-correct weights.
                        let q0 = w0 * t.inv_w[0];
                        let q1 = w1 * t.inv_w[1];
                        let q2 = w2 * t.inv_w[2];
                        let s = 1.0 / (q0 + q1 + q2);
                        let (q0, q1, q2) = (q0 * s, q1 * s, q2 * s);
                        let n = (n0 * q0 + n1 * q1 + n2 * q2)
                            .try_normalize()
                            .unwrap_or(t.face_n);
                        let light =
                            ambient + k_head * n.dot(head).max(0.0) + k_key * n.dot(key).max(0.0);
                        let albedo = if flat_color {
                            base
                        } else {
                            c0 * q0 + c1 * q1 + c2 * q2
                        };
                        let rgb = (albedo * light * 255.0 + Vec3::splat(0.5))
                            .clamp(Vec3::ZERO, Vec3::splat(255.0));
                        cband[di] = [rgb.x as u8, rgb.y as u8, rgb.z as u8];
                    }
                }
            }
        });

    // Lines: the ground grid (depth-tested, blended), then the caller's lines.
    let mut target = Target {
        color: &mut color,
        depth: &depth,
        w: sw,
        h: sh,
    };
    if opts.grid && opts.grid_spacing > 0.0 {
        let s = opts.grid_spacing;
        let dist = (camera.target - camera.eye).length();
        let half = opts
            .grid_half_extent
            .unwrap_or_else(|| (dist * 1.5).max(2.0));
        let n = (half / s).ceil().min(500.0) as i32;
        let cx = (camera.target.x / s).round() * s;
        let cz = (camera.target.z / s).round() * s;
        let ext = n as f32 * s;
        for i in -n..=n {
            let x = cx + i as f32 * s;
            let z = cz + i as f32 * s;
            let gx = Line::new(
                Vec3::new(x, 0.0, cz - ext),
                Vec3::new(x, 0.0, cz + ext),
                opts.grid_color,
            )
            .with_depth_test(true);
            let gz = Line::new(
                Vec3::new(cx - ext, 0.0, z),
                Vec3::new(cx + ext, 0.0, z),
                opts.grid_color,
            )
            .with_depth_test(true);
            draw_line(&mut target, &vp, &gx, ss, 0.6);
            draw_line(&mut target, &vp, &gz, ss, 0.6);
        }
    }
    for l in lines {
        draw_line(&mut target, &vp, l, ss, 1.0);
    }

    // Downsample.
    let mut img = RgbImage::new(width, height);
    let ssz = ss as usize;
    let norm = 1.0 / (ssz * ssz) as f32;
    img.par_chunks_mut(width as usize * 3)
        .enumerate()
        .for_each(|(y, out)| {
            for x in 0..width as usize {
                let mut acc = [0u32; 3];
                for sy in 0..ssz {
                    let row = (y * ssz + sy) * sw + x * ssz;
                    for c in &color[row..row + ssz] {
                        acc[0] += c[0] as u32;
                        acc[1] += c[1] as u32;
                        acc[2] += c[2] as u32;
                    }
                }
                for k in 0..3 {
                    out[x * 3 + k] = (acc[k] as f32 * norm + 0.5) as u8;
                }
            }
        });
    img
}

/// The supersampled buffers lines draw into.
struct Target<'a> {
    color: &'a mut [[u8; 3]],
    depth: &'a [f32],
    w: usize,
    h: usize,
}

/// Draw one line: clip against the near plane and the screen, then step along it stamping
/// squares of the line's width; `alpha` blends with what is there.
fn draw_line(t: &mut Target, vp: &Mat4, line: &Line, ss: u32, alpha: f32) {
    let mut ca = *vp * line.a.extend(1.0);
    let mut cb = *vp * line.b.extend(1.0);
    if !ca.is_finite() || !cb.is_finite() {
        return;
    }
    // Near plane: z_clip >= 0 (and w > 0).
    if ca.z < 0.0 && cb.z < 0.0 {
        return;
    }
    if ca.z < 0.0 || cb.z < 0.0 {
        let s = ca.z / (ca.z - cb.z);
        let p = ca + (cb - ca) * s;
        if ca.z < 0.0 {
            ca = p;
        } else {
            cb = p;
        }
    }
    if ca.w <= 0.0 || cb.w <= 0.0 {
        return;
    }
    let (w, h) = (t.w as f32, t.h as f32);
    let proj = |c: Vec4| -> (f32, f32, f32) {
        (
            (c.x / c.w * 0.5 + 0.5) * w,
            (0.5 - c.y / c.w * 0.5) * h,
            c.z / c.w,
        )
    };
    let (mut x0, mut y0, mut z0) = proj(ca);
    let (x1, y1, z1) = proj(cb);
    // Liang-Barsky against a slightly enlarged screen rectangle.
    let (dx, dy, dz) = (x1 - x0, y1 - y0, z1 - z0);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    let margin = 4.0 * ss as f32;
    for (p, q) in [
        (-dx, x0 + margin),
        (dx, w + margin - x0),
        (-dy, y0 + margin),
        (dy, h + margin - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return;
    }
    let (sx, sy, sz) = (x0 + dx * t0, y0 + dy * t0, z0 + dz * t0);
    let (ex, ey, ez) = (x0 + dx * t1, y0 + dy * t1, z0 + dz * t1);
    x0 = sx;
    y0 = sy;
    z0 = sz;
    let (ldx, ldy, ldz) = (ex - x0, ey - y0, ez - z0);
    let steps = ldx.abs().max(ldy.abs()).ceil().max(1.0) as usize;
    let brush = ((line.width * ss as f32).round() as i64).max(1);
    let half = (brush - 1) / 2;
    let col = Vec3::from(line.color.map(|c| c as f32));
    let alpha = alpha.clamp(0.0, 1.0);
    for i in 0..=steps {
        let f = i as f32 / steps as f32;
        let (x, y, z) = (x0 + ldx * f, y0 + ldy * f, z0 + ldz * f);
        let (cx, cy) = (x.floor() as i64 - half, y.floor() as i64 - half);
        for py in cy.max(0)..(cy + brush).min(t.h as i64) {
            for px in cx.max(0)..(cx + brush).min(t.w as i64) {
                let di = py as usize * t.w + px as usize;
                if line.depth_test && z > t.depth[di] {
                    continue;
                }
                let dst = &mut t.color[di];
                if alpha >= 1.0 {
                    *dst = line.color;
                } else {
                    let d = Vec3::from(dst.map(|c| c as f32));
                    let c = d + (col - d) * alpha + Vec3::splat(0.5);
                    *dst = [c.x as u8, c.y as u8, c.z as u8];
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Characters

/// A character's meshes skinned to one pose (world space), one entry per mesh.
#[derive(Clone, Debug, Default)]
pub struct PosedCharacter {
    pub positions: Vec<Vec<Vec3>>,
    pub normals: Vec<Vec<Vec3>>,
}

/// Skin every mesh of `character` to `global_pose` (global joint transforms, joint space to
/// world, one per skeleton joint, e.g. from [`fk::global_pose`]). Meshes without skin weights
/// stay at their bind positions.
pub fn pose_character(character: &Character, global_pose: &[Affine3A]) -> PosedCharacter {
    let n = character.skeleton.len();
    assert_eq!(
        global_pose.len(),
        n,
        "global pose has {} transforms, skeleton has {n} joints",
        global_pose.len()
    );
    let mut skin = vec![Affine3A::IDENTITY; n];
    fk::skin_matrices_into(&character.skeleton, global_pose, &mut skin);
    let mut out = PosedCharacter::default();
    for m in &character.meshes {
        let nv = m.positions.len();
        let skinned = m.joints.len() == nv
            && m.weights.len() == nv
            && m.joints
                .iter()
                .all(|js| js.iter().all(|&j| (j as usize) < n));
        if skinned {
            let (p, nr) = skinning::skin_mesh(m, &skin);
            out.positions.push(p);
            out.normals.push(nr);
        } else {
            out.positions.push(m.positions.clone());
            let mut nr = m.normals.clone();
            nr.resize(nv, Vec3::Y);
            out.normals.push(nr);
        }
    }
    out
}

impl PosedCharacter {
    /// Draw meshes for this pose of `character` (the character it was posed from), all in one
    /// colour, moved by `offset`.
    pub fn draw_meshes<'a>(
        &'a self,
        character: &'a Character,
        color: [f32; 3],
        offset: Vec3,
    ) -> Vec<DrawMesh<'a>> {
        character
            .meshes
            .iter()
            .zip(self.positions.iter().zip(&self.normals))
            .map(|(m, (p, n))| DrawMesh {
                positions: p,
                normals: Some(n),
                triangles: &m.triangles,
                color,
                vertex_colors: None,
                offset,
            })
            .collect()
    }
}

/// Skinned positions and normals of every mesh of `character` at `global_pose`
/// (`(positions per mesh, normals per mesh)`); see [`pose_character`].
pub fn draw_character(
    character: &Character,
    global_pose: &[Affine3A],
) -> (Vec<Vec<Vec3>>, Vec<Vec<Vec3>>) {
    let p = pose_character(character, global_pose);
    (p.positions, p.normals)
}

/// One line per bone (parent joint to child joint) at `global_pose`, moved by `offset`, drawn
/// on top of the meshes, 2 pixels wide.
pub fn skeleton_lines(
    skeleton: &Skeleton,
    global_pose: &[Affine3A],
    offset: Vec3,
    color: [u8; 3],
) -> Vec<Line> {
    (0..skeleton.len().min(global_pose.len()))
        .filter_map(|j| {
            let p = skeleton.parents[j]?;
            let a = Vec3::from(global_pose[p].translation) + offset;
            let b = Vec3::from(global_pose[j].translation) + offset;
            Some(Line::new(a, b, color).with_width(2.0))
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Output

/// Write `img` as PNG to `path` with [`tangent_core::io::write_atomic`] (readers never see a
/// half-written file). Creates the parent folder if needed.
pub fn save_png(img: &RgbImage, path: &Path) -> Result<(), FileError> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| {
            FileError::new(path, FileErrorKind::CreateFolder(std::sync::Arc::new(e)))
        })?;
    }
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| FileError::encode(path, "PNG", e))?;
    tangent_core::io::write_atomic(path, &bytes)
}
