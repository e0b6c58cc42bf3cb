//! The wgpu renderer, headless: coverage and GPU skinning against known answers, colour modes,
//! lines and depth, agreement with the CPU rasteriser, readback of odd widths (the CLI's
//! `render` is tested with the binary in the root package, egui's view of a target in the editor).
//!
//! Without a wgpu adapter these tests print "skipped: no wgpu adapter" and pass, unless `CI` is
//! set, where they fail.

use glam::{Affine3A, Quat, Vec3};
use image::{Rgb, RgbImage};
use std::path::Path;
use std::time::Instant;
use tangent_core::rig::{Character, Skeleton, SkinnedMesh, Transform};
use tangent_render::gpu::*;
use tangent_render::raster::{self, Camera, Line, Projection, RenderOptions};

use tangent_testkit::gpu_context as context;

/// 100 pixels per metre in a 200 × 200 image, looking along -Z at the origin.
fn ortho_front() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Orthographic { half_height: 1.0 },
        near: 0.1,
        far: 20.0,
    }
}

const SIZE: u32 = 200;
const BLACK: [f32; 3] = [0.0; 3];

/// A box `lo..hi` (8 corners, 12 triangles) whose vertices have the influences `skin(corner)`.
fn box_mesh(lo: Vec3, hi: Vec3, skin: impl Fn(Vec3) -> ([u16; 8], [f32; 8])) -> SkinnedMesh {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let centre = (lo + hi) * 0.5;
    let (joints, weights) = positions.iter().map(|p| skin(*p)).unzip();
    SkinnedMesh {
        name: "box".into(),
        normals: positions
            .iter()
            .map(|p| (*p - centre).normalize())
            .collect(),
        positions,
        uvs: None,
        triangles: vec![
            [4, 5, 7],
            [4, 7, 6],
            [0, 2, 3],
            [0, 3, 1],
            [1, 3, 7],
            [1, 7, 5],
            [0, 4, 6],
            [0, 6, 2],
            [2, 6, 7],
            [2, 7, 3],
            [0, 1, 5],
            [0, 5, 4],
        ],
        joints,
        weights,
        material: None,
    }
}

fn one(j: u16) -> ([u16; 8], [f32; 8]) {
    let mut w = [0.0; 8];
    w[0] = 1.0;
    ([j, 0, 0, 0, 0, 0, 0, 0], w)
}

/// Two joints: `root` at the origin and `tip` 1 m along +X; the box spans x ∈ [-0.5, 0.5],
/// y ∈ [-0.5, 0.5], z ∈ [-0.1, 0.1], and its vertices at x = 0.5 have `right` influences.
fn two_bone_box(right: ([u16; 8], [f32; 8])) -> Character {
    let skeleton = Skeleton::new(
        vec!["root".into(), "tip".into()],
        vec![None, Some(0)],
        vec![
            Transform::IDENTITY,
            Transform::from_translation_rotation(Vec3::X, Quat::IDENTITY),
        ],
    );
    let mesh = box_mesh(Vec3::new(-0.5, -0.5, -0.1), Vec3::new(0.5, 0.5, 0.1), |p| {
        if p.x > 0.0 {
            right
        } else {
            one(0)
        }
    });
    Character {
        name: "box".into(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![],
    }
}

/// Pixels that differ from black.
fn covered(img: &RgbImage) -> impl Fn(u32, u32) -> bool + '_ {
    move |x, y| img.get_pixel(x, y).0 != [0, 0, 0]
}

/// Inclusive pixel bounds `(x0, y0, x1, y1)` of the non-black pixels.
fn bbox(img: &RgbImage) -> Option<(u32, u32, u32, u32)> {
    let c = covered(img);
    let mut b: Option<(u32, u32, u32, u32)> = None;
    for y in 0..img.height() {
        for x in 0..img.width() {
            if c(x, y) {
                b = Some(match b {
                    None => (x, y, x, y),
                    Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
                });
            }
        }
    }
    b
}

/// The first covered row from the top in column `x`.
fn top_row(img: &RgbImage, x: u32) -> Option<u32> {
    (0..img.height()).find(|&y| covered(img)(x, y))
}

fn draw_one<'a>(
    camera: &'a Camera,
    characters: &'a [CharacterDraw<'a>],
    lines: &'a [Line],
) -> ViewDraw<'a> {
    ViewDraw {
        camera,
        characters,
        lines,
        grid: false,
        background: BLACK,
    }
}

fn solid(character: &CharacterGpu, color: ColorMode) -> CharacterDraw<'_> {
    CharacterDraw {
        character,
        color,
        alpha: 1.0,
        offset: Vec3::ZERO,
    }
}

fn near(a: u32, b: f32, tol: f32) -> bool {
    (a as f32 - b).abs() <= tol
}

#[test]
fn box_silhouette_matches_its_projection_and_follows_the_bone() {
    let Some(mut ctx) = context() else { return };
    for samples in [4, 1] {
        ctx.msaa_samples = samples;
        box_silhouette(&ctx);
    }
}

fn box_silhouette(ctx: &GpuContext) {
    let mut renderer = SceneRenderer::new(ctx);
    let character = two_bone_box(one(0));
    let mut body = CharacterGpu::new(ctx, &renderer, &character);
    let camera = ortho_front();
    let render = |renderer: &mut SceneRenderer, body: &CharacterGpu| {
        let chars = [solid(body, ColorMode::Material)];
        render_image(ctx, renderer, &draw_one(&camera, &chars, &[]), SIZE, SIZE).unwrap()
    };

    // At rest: x ∈ [-0.5, 0.5] → pixels 50..150, y ∈ [-0.5, 0.5] → rows 50..150.
    let img = render(&mut renderer, &body);
    let (x0, y0, x1, y1) = bbox(&img).expect("the box is drawn");
    for (got, want) in [(x0, 50.0), (y0, 50.0), (x1 + 1, 150.0), (y1 + 1, 150.0)] {
        assert!(
            near(got, want, 2.0),
            "{} samples: rest bounds {:?}",
            ctx.msaa_samples,
            (x0, y0, x1, y1)
        );
    }
    let centre = img.get_pixel(100, 100).0;
    assert!(centre.iter().all(|&c| c > 60), "lit, not black: {centre:?}");

    // Move the root 0.3 m right and 0.2 m down: the silhouette follows by 30 and 20 pixels.
    let moved: Vec<Affine3A> = character
        .skeleton
        .global_rest
        .iter()
        .map(|g| Affine3A::from_translation(Vec3::new(0.3, -0.2, 0.0)) * *g)
        .collect();
    body.set_pose(ctx, &character, &moved);
    let img = render(&mut renderer, &body);
    let (x0, y0, x1, y1) = bbox(&img).expect("the box is drawn");
    for (got, want) in [(x0, 80.0), (y0, 70.0), (x1 + 1, 180.0), (y1 + 1, 170.0)] {
        assert!(
            near(got, want, 2.0),
            "{} samples: moved bounds {:?}",
            ctx.msaa_samples,
            (x0, y0, x1, y1)
        );
    }
}

#[test]
fn a_half_weighted_vertex_moves_half_as_far_as_its_bone() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let camera = ortho_front();
    let mut half = ([0u16, 1, 0, 0, 0, 0, 0, 0], [0.0f32; 8]);
    half.1[0] = 0.5;
    half.1[1] = 0.5;
    // Raise the tip joint by 0.4 m: the right edge rises 40 px when bound to it alone, 20 px
    // when half bound; the left edge (on the root) stays at row 50.
    for (right, rise) in [(one(1), 40.0), (half, 20.0)] {
        let character = two_bone_box(right);
        let mut body = CharacterGpu::new(&ctx, &renderer, &character);
        let mut pose = character.skeleton.global_rest.clone();
        pose[1] = Affine3A::from_translation(Vec3::new(0.0, 0.4, 0.0)) * pose[1];
        body.set_pose(&ctx, &character, &pose);
        let chars = [solid(&body, ColorMode::Material)];
        let img = render_image(
            &ctx,
            &mut renderer,
            &draw_one(&camera, &chars, &[]),
            SIZE,
            SIZE,
        )
        .unwrap();
        let left = top_row(&img, 51).unwrap();
        let right_top = top_row(&img, 148).unwrap();
        // The top edge runs from (50, 50) to (150, 50 - rise); at column 148.5 it is at
        // 50 - rise · 0.985.
        assert!(near(left, 50.0, 2.0), "left edge at row {left}");
        assert!(
            near(right_top, 50.0 - rise * 0.985, 2.0),
            "right edge at row {right_top}, expected a rise of {rise}"
        );
    }
}

#[test]
fn per_vertex_and_uniform_colours_tint_the_silhouette() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let character = two_bone_box(one(0));
    let mut body = CharacterGpu::new(&ctx, &renderer, &character);
    body.set_vertex_colors(&ctx, &vec![[255, 0, 0, 255]; character.vertex_count()]);
    let camera = ortho_front();
    for (mode, channel) in [
        (ColorMode::PerVertex, 0),
        (ColorMode::Uniform([0.0, 0.8, 0.0]), 1),
        (ColorMode::Uniform([0.0, 0.0, 0.8]), 2),
    ] {
        let chars = [solid(&body, mode)];
        let img = render_image(
            &ctx,
            &mut renderer,
            &draw_one(&camera, &chars, &[]),
            SIZE,
            SIZE,
        )
        .unwrap();
        for (x, y) in [(60, 60), (100, 100), (140, 140)] {
            let p = img.get_pixel(x, y).0;
            let others = (0..3)
                .filter(|&k| k != channel)
                .map(|k| p[k])
                .max()
                .unwrap();
            assert!(
                p[channel] > 60 && p[channel] as u32 > 3 * others as u32,
                "{mode:?} at ({x}, {y}): {p:?}"
            );
        }
    }
}

#[test]
fn lines_are_drawn_where_projected_on_top_or_hidden_by_depth() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let character = two_bone_box(one(0));
    let body = CharacterGpu::new(&ctx, &renderer, &character);
    let camera = ortho_front();
    let yellow = [255, 255, 0];
    let is_yellow = |p: Rgb<u8>| p.0[0] > 200 && p.0[1] > 200 && p.0[2] < 80;
    // Above the box through the centres of row 20 (y = 0.795), and through the box behind its
    // front (z = -0.5).
    let above = Line::new(
        Vec3::new(-0.8, 0.795, 0.0),
        Vec3::new(0.8, 0.795, 0.0),
        yellow,
    )
    .with_width(3.0);
    let across = Line::new(
        Vec3::new(-0.8, 0.0, -0.5),
        Vec3::new(0.8, 0.0, -0.5),
        yellow,
    )
    .with_width(3.0);
    for depth_test in [false, true] {
        let lines = [
            above.with_depth_test(depth_test),
            across.with_depth_test(depth_test),
        ];
        let chars = [solid(&body, ColorMode::Uniform([0.2, 0.3, 0.8]))];
        let img = render_image(
            &ctx,
            &mut renderer,
            &draw_one(&camera, &chars, &lines),
            SIZE,
            SIZE,
        )
        .unwrap();
        // Three pixels thick: rows 19, 20 and 21.
        let thick: Vec<u32> = (10..30)
            .filter(|&y| is_yellow(*img.get_pixel(100, y)))
            .collect();
        assert_eq!(thick, [19, 20, 21]);
        // From x = -0.8 to 0.8 plus square caps of 1.5 px: columns 18.5..181.5.
        assert!(is_yellow(*img.get_pixel(20, 20)) && is_yellow(*img.get_pixel(180, 20)));
        assert!(!is_yellow(*img.get_pixel(16, 20)) && !is_yellow(*img.get_pixel(184, 20)));
        // Beside the box the line behind it always shows; over the box only on top.
        assert!(is_yellow(*img.get_pixel(30, 100)));
        assert_eq!(
            is_yellow(*img.get_pixel(100, 100)),
            !depth_test,
            "depth_test {depth_test}"
        );
    }
    // A point: a == b draws a square of `width` pixels.
    let point =
        [Line::new(Vec3::new(0.0, 0.8, 0.0), Vec3::new(0.0, 0.8, 0.0), yellow).with_width(5.0)];
    let img = render_image(
        &ctx,
        &mut renderer,
        &draw_one(&camera, &[], &point),
        SIZE,
        SIZE,
    )
    .unwrap();
    let (x0, y0, x1, y1) = bbox(&img).expect("the point is drawn");
    assert!(
        (4..=6).contains(&(x1 - x0 + 1)) && (4..=6).contains(&(y1 - y0 + 1)) && near(x0, 97.5, 1.0),
        "point bounds {:?}",
        (x0, y0, x1, y1)
    );
}

#[test]
fn see_through_characters_blend_over_the_background() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let character = two_bone_box(one(0));
    let body = CharacterGpu::new(&ctx, &renderer, &character);
    let camera = ortho_front();
    let centre = |alpha: f32, renderer: &mut SceneRenderer| {
        let chars = [CharacterDraw {
            alpha,
            ..solid(&body, ColorMode::Uniform([1.0, 1.0, 1.0]))
        }];
        render_image(&ctx, renderer, &draw_one(&camera, &chars, &[]), SIZE, SIZE)
            .unwrap()
            .get_pixel(100, 100)
            .0[0]
    };
    let opaque = centre(1.0, &mut renderer);
    let half = centre(0.5, &mut renderer);
    let hidden = centre(0.0, &mut renderer);
    assert!(
        opaque > half && half > hidden,
        "{opaque} > {half} > {hidden}"
    );
    assert_eq!(hidden, 0);
}

#[test]
fn two_views_with_different_cameras_keep_their_own_uniforms() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let character = two_bone_box(one(0));
    let body = CharacterGpu::new(&ctx, &renderer, &character);
    let left = ortho_front();
    let mut right = ortho_front();
    right.eye.x -= 0.5;
    right.target.x -= 0.5;
    let mut a = ViewTarget::new(&ctx, SIZE, SIZE);
    let mut b = ViewTarget::new(&ctx, SIZE, SIZE);
    let chars = [solid(&body, ColorMode::Material)];
    // Both recorded before either is read back.
    renderer.render(&ctx, &mut a, &draw_one(&left, &chars, &[]));
    renderer.render(&ctx, &mut b, &draw_one(&right, &chars, &[]));
    let rgb =
        |t: &ViewTarget| image::DynamicImage::ImageRgba8(t.read_rgba(&ctx).unwrap()).into_rgb8();
    let (ax0, ..) = bbox(&rgb(&a)).unwrap();
    let (bx0, ..) = bbox(&rgb(&b)).unwrap();
    assert!(near(ax0, 50.0, 2.0) && near(bx0, 100.0, 2.0), "{ax0} {bx0}");
}

#[test]
fn read_rgba_handles_widths_that_are_not_multiples_of_64() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let character = two_bone_box(one(0));
    let body = CharacterGpu::new(&ctx, &renderer, &character);
    let camera = ortho_front();
    let chars = [solid(&body, ColorMode::Material)];
    for (w, h) in [(67, 33), (301, 7), (1, 1)] {
        let mut target = ViewTarget::new(&ctx, w, h);
        assert_eq!(target.size(), (w, h));
        renderer.render(&ctx, &mut target, &draw_one(&camera, &chars, &[]));
        let img = image::DynamicImage::ImageRgba8(target.read_rgba(&ctx).unwrap()).into_rgb8();
        assert_eq!(img.dimensions(), (w, h));
        // The box is centred: a sheared readback would move its covered rows sideways.
        if w < 8 {
            continue;
        }
        let c = covered(&img);
        let mut rows = 0;
        for y in 0..h {
            let row: Vec<u32> = (0..w).filter(|&x| c(x, y)).collect();
            if let (Some(&first), Some(&last)) = (row.first(), row.last()) {
                rows += 1;
                assert!(
                    ((first + last) as f32 / 2.0 - (w as f32 - 1.0) / 2.0).abs() <= 1.0,
                    "{w}×{h} row {y}: {first}..{last}"
                );
            }
        }
        assert!(rows > 0, "{w}×{h}: nothing drawn");
    }
    // Resizing recreates only on change.
    let mut target = ViewTarget::new(&ctx, 64, 64);
    assert!(!target.resize(&ctx, 64, 64));
    assert!(target.resize(&ctx, 65, 40));
    assert_eq!(target.size(), (65, 40));
}

/// Non-background mask IoU of two same-sized images.
fn iou(a: &[bool], b: &[bool]) -> f64 {
    let inter = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let union = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    inter as f64 / union.max(1) as f64
}

fn load(name: &str) -> Character {
    tangent_core::io::load::load_character(Path::new(name))
        .unwrap()
        .character
}

#[test]
fn builtin_slim_at_rest_agrees_with_the_cpu_rasteriser() {
    let Some(ctx) = context() else { return };
    let mut renderer = SceneRenderer::new(&ctx);
    let slim = load("builtin:slim");
    let body = CharacterGpu::new(&ctx, &renderer, &slim);
    let (lo, hi) = slim.rest_bounds();
    let (w, h) = (360, 480);
    // The rasteriser takes sRGB-encoded colours, the GPU linear ones.
    let grey = [0.6, 0.6, 0.6];
    for camera in [Camera::front(lo, hi), Camera::three_quarter(lo, hi)] {
        let chars = [solid(&body, ColorMode::Uniform(srgb_to_linear(grey)))];
        let gpu = render_image(&ctx, &mut renderer, &draw_one(&camera, &chars, &[]), w, h).unwrap();

        let posed = raster::pose_character(&slim, &slim.skeleton.global_rest);
        let meshes = posed.draw_meshes(&slim, grey, Vec3::ZERO);
        let opts = RenderOptions {
            grid: false,
            ..RenderOptions::default()
        };
        let cpu = raster::render_with(&meshes, &[], &camera, w, h, &opts);
        let empty = raster::render_with(&[], &[], &camera, w, h, &opts);

        let gpu_mask: Vec<bool> = gpu.pixels().map(|p| p.0 != [0, 0, 0]).collect();
        let cpu_mask: Vec<bool> = cpu
            .pixels()
            .zip(empty.pixels())
            .map(|(p, e)| p != e)
            .collect();
        let score = iou(&gpu_mask, &cpu_mask);
        assert!(score >= 0.97, "IoU {score:.4}");
        eprintln!("IoU {score:.4}");

        // And the shading is alike: mean brightness inside both masks within 8 levels.
        let mean = |img: &RgbImage| {
            let (mut s, mut n) = (0u64, 0u64);
            for (i, p) in img.pixels().enumerate() {
                if gpu_mask[i] && cpu_mask[i] {
                    s += p.0.iter().map(|&c| c as u64).sum::<u64>();
                    n += 3;
                }
            }
            s as f64 / n.max(1) as f64
        };
        let (g, c) = (mean(&gpu), mean(&cpu));
        eprintln!("mean brightness GPU {g:.1}, CPU {c:.1}");
        assert!(
            (g - c).abs() < 8.0,
            "mean brightness GPU {g:.1}, CPU {c:.1}"
        );
    }
}

/// A benchmark, not a check: prints the frame time (and leaves the frame as a PNG in the temp
/// folder). `cargo test --release --test gpu_render -- --ignored frame_time`.
#[test]
#[ignore = "benchmark: run with --ignored"]
fn frame_time_1280x720_two_characters() {
    let Some(mut ctx) = context() else { return };
    for samples in [4, 1] {
        ctx.msaa_samples = samples;
        frame_time(&ctx);
    }
}

fn frame_time(ctx: &GpuContext) {
    let mut renderer = SceneRenderer::new(ctx);
    renderer.style = Style::raster();
    let slim = load("builtin:slim");
    let heavy = load("builtin:heavy");
    let a = CharacterGpu::new(ctx, &renderer, &slim);
    let b = CharacterGpu::new(ctx, &renderer, &heavy);
    let camera = Camera::three_quarter(Vec3::new(-1.2, 0.0, -0.4), Vec3::new(1.2, 1.9, 0.4));
    let chars = [
        CharacterDraw {
            offset: Vec3::new(-0.6, -slim.rest_bounds().0.y, 0.0),
            ..solid(&a, ColorMode::Material)
        },
        CharacterDraw {
            offset: Vec3::new(0.6, -heavy.rest_bounds().0.y, 0.0),
            ..solid(&b, ColorMode::Material)
        },
    ];
    let lines: Vec<Line> = [(&slim, chars[0].offset), (&heavy, chars[1].offset)]
        .iter()
        .flat_map(|(c, o)| {
            raster::skeleton_lines(&c.skeleton, &c.skeleton.global_rest, *o, [255, 230, 90])
        })
        .collect();
    let draw = ViewDraw {
        camera: &camera,
        characters: &chars,
        lines: &lines,
        grid: true,
        background: BLACK,
    };
    let mut target = ViewTarget::new(ctx, 1280, 720);
    renderer.render(ctx, &mut target, &draw);
    let img = target.read_rgba(ctx).unwrap();
    let png = std::env::temp_dir().join(format!(
        "tangent_gpu_two_characters_{}x.png",
        ctx.msaa_samples
    ));
    img.save(&png).unwrap();
    let frames = 10;
    let t = Instant::now();
    for _ in 0..frames {
        renderer.render(ctx, &mut target, &draw);
        ctx.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .unwrap();
    }
    let per_frame = t.elapsed().as_secs_f64() / frames as f64;
    let t = Instant::now();
    target.read_rgba(ctx).unwrap();
    eprintln!(
        "{}, {} samples: 1280×720, two characters ({} triangles), {} lines: {:.1} ms per frame, readback {:.1} ms ({})",
        ctx.adapter_name,
        ctx.msaa_samples,
        slim.triangle_count() + heavy.triangle_count(),
        lines.len(),
        per_frame * 1e3,
        t.elapsed().as_secs_f64() * 1e3,
        png.display()
    );
}
