//! The CPU rasteriser: coverage, depth order, near-plane handling, skinned characters, PNGs.

use glam::{Affine3A, Quat, Vec3};
use image::RgbImage;
use std::time::Instant;
use tangent_core::rig::{fk, Character, Skeleton, SkinnedMesh, Transform};
use tangent_render::raster::*;

/// An axis-aligned box as 8 corners and 12 triangles (some deliberately wound inwards).
fn cuboid(lo: Vec3, hi: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let p = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let t = vec![
        [4, 5, 7], // +z (front)
        [4, 7, 6],
        [0, 2, 3], // -z
        [0, 3, 1],
        [1, 3, 7], // +x
        [1, 7, 5],
        [0, 4, 6], // -x
        [0, 6, 2],
        [2, 6, 7], // +y
        [2, 7, 3],
        [0, 1, 5], // -y
        [0, 5, 4],
    ];
    (p, t)
}

fn no_grid() -> RenderOptions {
    RenderOptions {
        grid: false,
        ..RenderOptions::default()
    }
}

fn front_camera() -> Camera {
    Camera::perspective(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 35.0)
}

fn px(img: &RgbImage, x: u32, y: u32) -> [u8; 3] {
    img.get_pixel(x, y).0
}

#[test]
fn cube_front_coverage() {
    let (pos, tris) = cuboid(Vec3::splat(-0.5), Vec3::splat(0.5));
    let mesh = DrawMesh::new(&pos, None, &tris, [0.8, 0.7, 0.6]);
    let cam = front_camera();
    let (w, h) = (400, 300);
    for ss in [1, 2] {
        let opts = RenderOptions {
            supersample: ss,
            ..no_grid()
        };
        let img = render_with(&[mesh], &[], &cam, w, h, &opts);
        let empty = render_with(&[], &[], &cam, w, h, &opts);
        assert_ne!(
            px(&img, w / 2, h / 2),
            px(&empty, w / 2, h / 2),
            "centre shaded"
        );
        assert_eq!(px(&img, 0, 0), px(&empty, 0, 0), "corner is background");
        assert_eq!(px(&img, w - 1, h - 1), px(&empty, w - 1, h - 1));

        // The silhouette seen head-on is the front face (z = 0.5): a square of side f / 3.5.
        let f = (h as f32 / 2.0) / (35f32.to_radians() / 2.0).tan();
        let side = f / (4.0 - 0.5);
        let expected = side * side;
        let a = cam.project(Vec3::new(-0.5, -0.5, 0.5), w, h).unwrap();
        let b = cam.project(Vec3::new(0.5, 0.5, 0.5), w, h).unwrap();
        let projected = (b.x - a.x).abs() * (b.y - a.y).abs();
        assert!((projected - expected).abs() / expected < 1e-3);

        let lit = img
            .pixels()
            .zip(empty.pixels())
            .filter(|(p, q)| p != q)
            .count() as f32;
        let rel = (lit - projected).abs() / projected;
        println!("ss {ss}: lit {lit} px, projected square {projected:.0} px ({rel:.4})");
        assert!(rel < 0.05, "lit {lit} vs projected {projected}");
    }
}

#[test]
fn nearer_quad_wins_regardless_of_order() {
    let quad = |lo: f32, hi: f32, z: f32| -> Vec<Vec3> {
        vec![
            Vec3::new(lo, lo, z),
            Vec3::new(hi, lo, z),
            Vec3::new(hi, hi, z),
            Vec3::new(lo, hi, z),
        ]
    };
    let far = quad(-1.0, 0.5, 0.0);
    let near = quad(-0.5, 1.0, 0.3);
    let tris_ccw = [[0u32, 1, 2], [0, 2, 3]];
    let tris_cw = [[0u32, 2, 1], [0, 3, 2]];
    let red = DrawMesh::new(&far, None, &tris_ccw, [1.0, 0.0, 0.0]);
    let green = DrawMesh::new(&near, None, &tris_cw, [0.0, 1.0, 0.0]);
    let cam = front_camera();
    let (w, h) = (320, 240);
    let at = |p: Vec3| {
        let q = cam.project(p, w, h).unwrap();
        (q.x as u32, q.y as u32)
    };
    for order in [[red, green], [green, red]] {
        let img = render_with(&order, &[], &cam, w, h, &no_grid());
        let (x, y) = at(Vec3::new(0.0, 0.0, 0.3));
        let c = px(&img, x, y);
        assert!(
            c[1] > 100 && c[0] < 10,
            "overlap shows the nearer green quad: {c:?}"
        );
        let (x, y) = at(Vec3::new(-0.8, -0.8, 0.0));
        let c = px(&img, x, y);
        assert!(c[0] > 100 && c[1] < 10, "red where only red is: {c:?}");
    }
}

#[test]
fn vertex_colors_override_mesh_color() {
    let (pos, tris) = cuboid(Vec3::splat(-0.5), Vec3::splat(0.5));
    let cols = vec![[1.0, 0.0, 0.0]; pos.len()];
    let mut mesh = DrawMesh::new(&pos, None, &tris, [0.0, 0.0, 1.0]);
    mesh.vertex_colors = Some(&cols);
    let img = render_with(&[mesh], &[], &front_camera(), 200, 150, &no_grid());
    let c = px(&img, 100, 75);
    assert!(c[0] > 100 && c[2] < 10, "{c:?}");
}

#[test]
fn triangles_behind_the_camera_do_not_panic() {
    let cam = front_camera(); // eye at z = 4 looking -z
    let pos = vec![
        // wholly behind the eye
        Vec3::new(-1.0, -1.0, 6.0),
        Vec3::new(1.0, -1.0, 6.0),
        Vec3::new(0.0, 1.0, 6.0),
        // straddling the eye / near plane
        Vec3::new(-1.0, -1.0, 5.0),
        Vec3::new(1.0, -1.0, 3.0),
        Vec3::new(0.0, 1.0, 4.0),
        // exactly at the eye
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(0.0, 0.0, 4.0),
    ];
    let tris = [[0u32, 1, 2], [3, 4, 5], [6, 7, 8], [0, 4, 8], [0, 1, 99]];
    let mesh = DrawMesh::new(&pos, None, &tris, [1.0, 1.0, 1.0]);
    let lines = [
        Line::new(
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::new(0.0, 0.0, -10.0),
            [255, 0, 0],
        ),
        Line::new(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::new(1.0, 0.0, 6.0),
            [255, 0, 0],
        ),
        Line::new(
            Vec3::new(-1e6, 0.0, 0.0),
            Vec3::new(1e6, 0.0, 0.0),
            [255, 0, 0],
        ),
    ];
    let img = render(&[mesh], &lines, &cam, 160, 120);
    assert_eq!(img.dimensions(), (160, 120));
    let only_tris = render_with(&[mesh], &[], &cam, 160, 120, &no_grid());
    let empty = render_with(&[], &[], &cam, 160, 120, &no_grid());
    assert_eq!(
        only_tris, empty,
        "triangles touching the near plane are skipped"
    );
    // Degenerate sizes and cameras.
    let _ = render(&[mesh], &lines, &cam, 1, 1);
    let odd = Camera {
        eye: Vec3::ZERO,
        target: Vec3::ZERO,
        ..cam
    };
    let _ = render(&[mesh], &lines, &odd, 16, 16);
    let _ = render(&[mesh], &lines, &cam.orthographic(), 16, 16);
}

/// Two joints: a root at the origin and joint 1 at (0, 1, 0); a box bound to joint 1.
fn test_character() -> Character {
    let skeleton = Skeleton::new(
        vec!["root".into(), "arm".into()],
        vec![None, Some(0)],
        vec![
            Transform::IDENTITY,
            Transform::from_translation_rotation(Vec3::Y, Quat::IDENTITY),
        ],
    );
    let (positions, triangles) = cuboid(Vec3::new(-0.1, 1.0, -0.1), Vec3::new(0.1, 1.8, 0.1));
    let n = positions.len();
    let normals = positions
        .iter()
        .map(|p| (*p - Vec3::new(0.0, 1.4, 0.0)).normalize())
        .collect();
    let mut joints = [0u16; 8];
    joints[0] = 1;
    let mut weights = [0f32; 8];
    weights[0] = 1.0;
    Character {
        name: "stick".into(),
        skeleton,
        meshes: vec![SkinnedMesh {
            name: "box".into(),
            positions,
            normals,
            uvs: None,
            triangles,
            joints: vec![joints; n],
            weights: vec![weights; n],
            material: None,
        }],
        materials: vec![],
    }
}

fn bent_pose(c: &Character) -> Vec<Affine3A> {
    let rotations = [
        Quat::IDENTITY,
        Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
    ];
    let translations = [Vec3::ZERO, Vec3::Y];
    let mut pose = vec![Affine3A::IDENTITY; 2];
    fk::global_pose_into(&c.skeleton, &rotations, &translations, &mut pose);
    pose
}

#[test]
fn skinned_character_to_png() {
    let c = test_character();
    let pose = bent_pose(&c);
    let posed = pose_character(&c, &pose);
    // Rotated +90° about Z at (0, 1, 0): the box now points along -X.
    let (lo, hi) = posed.positions[0]
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    assert!(
        (lo.x + 0.8).abs() < 1e-4 && (hi.x - 0.0).abs() < 1e-4,
        "{lo} {hi}"
    );
    assert!(
        (lo.y - 0.9).abs() < 1e-4 && (hi.y - 1.1).abs() < 1e-4,
        "{lo} {hi}"
    );
    let (p2, n2) = draw_character(&c, &pose);
    assert_eq!(p2, posed.positions);
    assert_eq!(n2, posed.normals);

    let meshes = posed.draw_meshes(&c, [0.7, 0.75, 0.8], Vec3::ZERO);
    let lines = skeleton_lines(&c.skeleton, &pose, Vec3::ZERO, [255, 200, 0]);
    assert_eq!(lines.len(), 1);
    let (lo, hi) = bounds(&meshes);
    let cam = Camera::three_quarter(lo.min(Vec3::ZERO), hi);
    let img = render(&meshes, &lines, &cam, 320, 240);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub").join("posed.png");
    save_png(&img, &path).unwrap();
    assert!(!path.with_extension("png.tmp").exists());
    let back = image::open(&path).unwrap().to_rgb8();
    assert_eq!(back, img);
}

#[test]
fn framing_keeps_the_box_in_view() {
    let (lo, hi) = (Vec3::new(-0.3, 0.0, -0.2), Vec3::new(0.3, 1.8, 0.2));
    for cam in [
        Camera::front(lo, hi),
        Camera::three_quarter(lo, hi),
        Camera::framing(lo, hi, Vec3::NEG_Y),
    ] {
        for i in 0..8 {
            let p = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let q = cam.project(p, 100, 100).unwrap();
            assert!(
                (0.0..=100.0).contains(&q.x) && (0.0..=100.0).contains(&q.y),
                "{q}"
            );
        }
    }
    // The front view looks along -Z from the +Z side.
    let f = Camera::front(lo, hi);
    assert!(f.eye.z > hi.z && (f.forward() - Vec3::NEG_Z).length() < 1e-5);
}

/// A UV sphere with `seg * rings * 2` triangles (the pole rows are degenerate quads).
fn uv_sphere(seg: u32, rings: u32, r: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    for i in 0..=rings {
        let th = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=seg {
            let ph = std::f32::consts::TAU * j as f32 / seg as f32;
            pos.push(Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()) * r);
        }
    }
    let nor = pos.iter().map(|p| p.normalize()).collect();
    let mut tris = Vec::new();
    let row = seg + 1;
    for i in 0..rings {
        for j in 0..seg {
            let a = i * row + j;
            let b = a + row;
            tris.push([a, b, a + 1]);
            tris.push([a + 1, b, b + 1]);
        }
    }
    (pos, nor, tris)
}

#[test]
fn timing_27k_triangles_800x600() {
    let (pos, nor, tris) = uv_sphere(150, 90, 0.9);
    assert_eq!(tris.len(), 27_000);
    let mut mesh = DrawMesh::new(&pos, Some(&nor), &tris, [0.75, 0.75, 0.8]);
    mesh.offset = Vec3::Y;
    let (lo, hi) = bounds(&[mesh]);
    let cam = Camera::framing_aspect(lo, hi, -Vec3::new(0.5, 0.3, 1.0), 800.0 / 600.0);
    let _ = render(&[mesh], &[], &cam, 800, 600); // warm up the thread pool
    let mut times = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        let img = render(&[mesh], &[], &cam, 800, 600);
        times.push(t.elapsed().as_secs_f64() * 1e3);
        assert_eq!(img.dimensions(), (800, 600));
    }
    times.sort_by(f64::total_cmp);
    println!(
        "render 27k triangles at 800x600 (2x2 supersampled, {} threads): min {:.1} ms, median {:.1} ms",
        rayon::current_num_threads(),
        times[0],
        times[2]
    );
    let img = render(&[mesh], &[], &cam, 800, 600);
    let c = px(&img, 400, 300);
    assert!(c[0] > 60, "sphere visible at the centre: {c:?}");
}

/// Writes docs/raster_cube.png when TANGENT_DOCS_PNG is set (for people to look at).
#[test]
fn example_png_for_docs() {
    if std::env::var_os("TANGENT_DOCS_PNG").is_none() {
        return;
    }
    let (pos, tris) = cuboid(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.0, 0.5));
    let cube = DrawMesh::new(&pos, None, &tris, [0.85, 0.55, 0.35]);
    let c = test_character();
    let pose = bent_pose(&c);
    let posed = pose_character(&c, &pose);
    let off = Vec3::new(1.5, 0.0, 0.0);
    let mut meshes = vec![cube];
    meshes.extend(posed.draw_meshes(&c, [0.6, 0.7, 0.85], off));
    let (sp, sn, st) = uv_sphere(48, 24, 0.4);
    let heat: Vec<[f32; 3]> = sp
        .iter()
        .map(|p| {
            if p.y < -0.2 {
                [0.9, 0.1, 0.1]
            } else {
                [0.8, 0.8, 0.8]
            }
        })
        .collect();
    meshes.push(DrawMesh {
        positions: &sp,
        normals: Some(&sn),
        triangles: &st,
        color: [0.8, 0.8, 0.8],
        vertex_colors: Some(&heat),
        offset: Vec3::new(-1.3, 0.4, 0.0),
    });
    let lines = skeleton_lines(&c.skeleton, &pose, off, [255, 200, 0]);
    let (lo, hi) = bounds(&meshes);
    let cam = Camera::framing_aspect(
        lo.min(Vec3::ZERO),
        hi,
        -Vec3::new(0.75, 0.35, 1.0),
        4.0 / 3.0,
    );
    let img = render(&meshes, &lines, &cam, 800, 600);
    let path = tangent_testkit::workspace().join("docs/raster_cube.png");
    save_png(&img, &path).unwrap();
}
