//! The measures of METHOD.md §6 on known answers, and on the real bodies.

use tangent_testkit as common;

use glam::{Quat, Vec3};
use std::time::Instant;
use tangent_core::perception::measures::inside::{winding_number_exact, WindingTree};
use tangent_core::perception::measures::{
    arm_radius, contact_error, end_effector_error, jitter, penetration, pose_change_deg, ArmParts,
    PenetrationSettings,
};
use tangent_core::rig::{
    fk, BoneMap, Character, Clip, ProfileBone, Skeleton, SkinnedMesh, Transform,
};

// ---------------------------------------------------------------------------------------------
// Meshes with known answers

/// A closed box `lo..hi`, each face split into `n × n` quads, counter-clockwise from outside.
fn box_mesh(lo: Vec3, hi: Vec3, n: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    let size = hi - lo;
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            // u × v = sign · e_axis.
            let (mut u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut vv = v;
            if sign < 0.0 {
                std::mem::swap(&mut u, &mut vv);
            }
            let base = pos.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = Vec3::ZERO;
                    p[axis] = if sign > 0.0 { hi[axis] } else { lo[axis] };
                    p[u] = lo[u] + size[u] * i as f32 / n as f32;
                    p[vv] = lo[vv] + size[vv] * j as f32 / n as f32;
                    pos.push(p);
                }
            }
            let id = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                    tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
        }
    }
    (pos, tris)
}

/// `n` points evenly spread over a sphere (a Fibonacci lattice along X): the share of points with
/// `x < x0` is `(x0/r + 1)/2` to within `1/n`, so a cap of height `h` holds `h/2r` of them.
fn fibonacci_sphere(centre: Vec3, r: f32, n: usize) -> Vec<Vec3> {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    (0..n)
        .map(|i| {
            let x = 1.0 - (2 * i + 1) as f32 / n as f32;
            let s = (1.0 - x * x).max(0.0).sqrt();
            let a = golden * i as f32;
            centre + r * Vec3::new(x, s * a.cos(), s * a.sin())
        })
        .collect()
}

fn rigid_mesh(name: &str, pos: Vec<Vec3>, tris: Vec<[u32; 3]>, joint: u16) -> SkinnedMesh {
    let n = pos.len();
    let mut j = [0u16; 8];
    j[0] = joint;
    let mut w = [0f32; 8];
    w[0] = 1.0;
    SkinnedMesh {
        name: name.into(),
        normals: vec![Vec3::Y; n],
        positions: pos,
        uvs: None,
        triangles: tris,
        joints: vec![j; n],
        weights: vec![w; n],
        material: None,
    }
}

const HALF: f32 = 0.3;
const R: f32 = 0.1;
const N_SPHERE: usize = 4000;

/// A torso box (±0.3 m, joint 0 = hips) and a left-forearm sphere (radius 0.1 m, joint 1, its
/// centre at the joint, resting just outside the +X face). With `third`, a second box far away
/// at +Y 2 m on joint 2, mapped to that profile bone.
fn box_and_sphere(third: Option<ProfileBone>) -> (Character, BoneMap) {
    let t = |p: Vec3| Transform::from_translation_rotation(p, Quat::IDENTITY);
    let rest_centre = Vec3::new(HALF + R + 0.05, 0.0, 0.0);
    let mut names = vec!["torso".to_string(), "arm".to_string()];
    let mut parents = vec![None, Some(0)];
    let mut rest = vec![t(Vec3::ZERO), t(rest_centre)];
    let (bp, bt) = box_mesh(Vec3::splat(-HALF), Vec3::splat(HALF), 12);
    let mut meshes = vec![
        rigid_mesh("torso", bp, bt, 0),
        rigid_mesh(
            "sphere",
            fibonacci_sphere(rest_centre, R, N_SPHERE),
            vec![],
            1,
        ),
    ];
    if third.is_some() {
        names.push("other".into());
        parents.push(Some(0));
        rest.push(t(Vec3::new(0.0, 2.0, 0.0)));
        let (p, tr) = box_mesh(
            Vec3::new(-HALF, 2.0 - HALF, -HALF),
            Vec3::new(HALF, 2.0 + HALF, HALF),
            6,
        );
        meshes.push(rigid_mesh("other", p, tr, 2));
    }
    let skeleton = Skeleton::new(names, parents, rest);
    let mut map = BoneMap::empty();
    map.set(ProfileBone::Hips, Some(0));
    map.set(ProfileBone::LeftForearm, Some(1));
    if let Some(b) = third {
        map.set(b, Some(2));
    }
    let c = Character {
        name: "box_and_sphere".into(),
        skeleton,
        meshes,
        materials: vec![],
    };
    (c, map)
}

/// A clip whose frame `k` puts the sphere's centre at `centres[k]` (local to the torso joint).
fn sphere_clip(c: &Character, centres: &[Vec3]) -> Clip {
    let mut clip = Clip::rest(&c.skeleton, centres.len(), 30.0, "push");
    for (f, p) in centres.iter().enumerate() {
        clip.translations_at_mut(f)[1] = *p;
    }
    clip
}

// ---------------------------------------------------------------------------------------------
// The inside test

#[test]
fn winding_number_of_a_closed_box_is_one_inside_and_zero_outside() {
    let (p, t) = box_mesh(Vec3::splat(-HALF), Vec3::splat(HALF), 12);
    // A grid through and around the box, including points 1 mm from the faces.
    let steps = [-0.5, -0.301, -0.299, -0.2, 0.0, 0.15, 0.299, 0.301, 0.45];
    let mut points = Vec::new();
    for &x in &steps {
        for &y in &steps {
            for &z in &[-0.299f32, 0.05, 0.301, 0.6] {
                points.push(Vec3::new(x, y, z));
            }
        }
    }
    for q in &points {
        let inside = q.abs().max_element() < HALF;
        let exact = winding_number_exact(&p, &t, *q);
        let want = if inside { 1.0 } else { 0.0 };
        assert!((exact - want).abs() < 1e-3, "exact {exact} at {q}");
    }
    // The tree's far-field error is largest at the centre, where every face is a cluster at
    // 2.5–3 radii; it is far below the 0.5 threshold, and shrinks with β. The first β is the
    // one the penetration measure uses.
    let default_beta =
        tangent_core::perception::measures::penetration::PenetrationSettings::default().beta;
    assert_eq!(
        default_beta, 2.0,
        "the bounds below are for the default β = 2"
    );
    for (beta, tol) in [(default_beta, 0.03f32), (2.5, 0.02), (4.0, 0.005)] {
        let tree = WindingTree::build(&p, &t, beta);
        let worst = points
            .iter()
            .map(|q| (winding_number_exact(&p, &t, *q) - tree.winding_number(*q)).abs())
            .fold(0.0f32, f32::max);
        eprintln!("box, beta {beta}: worst |tree − exact| winding number = {worst:.5}");
        assert!(worst < tol, "beta {beta}: tree error {worst}");
    }
    // Refitting to moved vertices gives the tree built on them.
    let moved: Vec<Vec3> = p.iter().map(|v| *v * 1.5 + Vec3::X).collect();
    let mut tree = WindingTree::build(&p, &t, 2.5);
    tree.refit(&moved, &t);
    let fresh = WindingTree::build(&moved, &t, 2.5);
    for q in [
        Vec3::X,
        Vec3::new(1.4, 0.2, 0.0),
        Vec3::new(1.46, 0.0, 0.0),
        Vec3::Y,
    ] {
        let (a, b) = (tree.winding_number(q), fresh.winding_number(q));
        let e = winding_number_exact(&moved, &t, q);
        assert!(
            (a - e).abs() < 0.03 && (b - e).abs() < 0.03,
            "{q}: {a} {b} {e}"
        );
    }
}

#[test]
fn winding_number_of_an_open_box_degrades_gracefully_at_the_hole() {
    // Take the +X face away: a square hole of half-side 0.3 m. On its axis, outside at distance
    // z, w = Ω(square)/4π, which is 0.5 in the plane of the hole and falls off with distance.
    let (p, t) = box_mesh(Vec3::splat(-HALF), Vec3::splat(HALF), 12);
    let open: Vec<[u32; 3]> = t
        .iter()
        .copied()
        .filter(|tr| !tr.iter().all(|&i| p[i as usize].x > HALF - 1e-6))
        .collect();
    assert_eq!(open.len(), t.len() - 2 * 144);
    let tree = WindingTree::build(&p, &open, 2.5);
    // Solid angle of a square of half-side a seen from distance z on its axis: 4 asin(a²/(a²+z²)).
    let square = |z: f32| 4.0 * (HALF * HALF / (HALF * HALF + z * z)).asin();
    for z in [0.0f32, 0.1, 0.3, 0.6] {
        let q = Vec3::new(HALF + z, 0.0, 0.0);
        let want = square(z) / (4.0 * std::f32::consts::PI);
        let w = tree.winding_number(q);
        eprintln!("open box, {z} m outside the hole: w = {w:.4} (analytic {want:.4})");
        assert!((w - want).abs() < 0.01, "{w} vs {want}");
    }
    // Deep inside, the hole takes away the same solid angle from the full 1.
    let w = tree.winding_number(Vec3::new(-0.2, 0.0, 0.0));
    let want = 1.0 - square(0.5) / (4.0 * std::f32::consts::PI);
    assert!((w - want).abs() < 0.01, "{w} vs {want}");
}

// ---------------------------------------------------------------------------------------------
// Penetration %, known answers

#[test]
fn a_sphere_pushed_into_a_box_penetrates_by_its_cap_fraction() {
    let (c, map) = box_and_sphere(None);
    // Depth δ into the +X face: the centre at x = 0.3 + r − δ; the cap inside holds δ/2r of the
    // evenly spread vertices.
    let depths = [0.0, 0.25, 0.5, 0.75, 1.0];
    let mut centres: Vec<Vec3> = depths
        .iter()
        .map(|d| Vec3::new(HALF + R - d * 2.0 * R, 0.0, 0.0))
        .collect();
    centres.push(Vec3::new(1.0, 0.4, -0.2)); // far outside
    centres.push(Vec3::new(0.05, -0.1, 0.0)); // deep inside
    let clip = sphere_clip(&c, &centres);
    let r = penetration(&c, &map, &clip, &PenetrationSettings::default());
    assert_eq!(r.tested_vertices, N_SPHERE);
    assert_eq!(r.skipped_near_cut, 0);
    let mut want: Vec<f32> = depths.iter().map(|d| 100.0 * d).collect();
    want.extend([0.0, 100.0]);
    for (f, (got, want)) in r.per_frame_pct.iter().zip(&want).enumerate() {
        eprintln!("frame {f}: penetration {got:.2}% (cap fraction {want:.2}%)");
        assert!((got - want).abs() < 1.0, "frame {f}: {got} vs {want}");
    }
    let mean = want.iter().sum::<f32>() / want.len() as f32;
    assert!((r.clip_pct - mean).abs() < 1.0, "{} vs {mean}", r.clip_pct);

    // The per-vertex answer: the same count, and exactly the vertices below the face.
    let parts = ArmParts::new(&c, &map, &PenetrationSettings::default());
    let g = fk::global_pose(&c.skeleton, &clip, 2);
    let flags = parts.penetrating_vertices(&c, &g);
    assert_eq!(flags.len(), 2);
    assert!(
        flags[0].iter().all(|b| !b),
        "torso vertices are never flagged"
    );
    let pos = parts.skinned_positions(&c, &g);
    let sphere = &pos[c.meshes[0].positions.len()..];
    let wrong = sphere
        .iter()
        .zip(&flags[1])
        .filter(|(p, b)| (p.x < HALF - 2e-3 && !**b) || (p.x > HALF + 2e-3 && **b))
        .count();
    assert_eq!(wrong, 0);
    let n_in = flags[1].iter().filter(|b| **b).count();
    assert!((n_in as f32 / N_SPHERE as f32 - 0.5).abs() < 0.01, "{n_in}");
}

#[test]
fn the_other_arm_is_body_but_the_own_arm_is_not() {
    // The sphere moved into the far box: all its vertices penetrate when that box is the right
    // forearm or the head, none when it is the left upper arm (the sphere's own arm).
    let inside_other = Vec3::new(0.0, 2.0, 0.05);
    for (bone, want) in [
        (ProfileBone::RightForearm, N_SPHERE),
        (ProfileBone::LeftUpperArm, 0),
        (ProfileBone::Head, N_SPHERE),
    ] {
        let (c, map) = box_and_sphere(Some(bone));
        let clip = sphere_clip(&c, &[inside_other]);
        let g = fk::global_pose(&c.skeleton, &clip, 0);
        let parts = ArmParts::new(&c, &map, &PenetrationSettings::default());
        let flags = parts.penetrating_vertices(&c, &g);
        let n_in = flags[1].iter().filter(|b| **b).count();
        eprintln!("sphere inside a box of {bone:?}: {n_in} of {N_SPHERE} vertices inside");
        assert_eq!(n_in, want, "{bone:?}");
        assert!(flags[0].iter().chain(&flags[2]).all(|b| !b));
        // An arm box is itself tested (and is outside everything): it counts in the share.
        let tested = if bone == ProfileBone::Head {
            N_SPHERE
        } else {
            N_SPHERE + c.meshes[2].positions.len()
        };
        assert_eq!(parts.tested_count(), tested, "{bone:?}");
        let pct = parts.frame_pct(&c, &g);
        assert!((pct - 100.0 * want as f32 / tested as f32).abs() < 1e-3);
    }
}

#[test]
fn arm_vertices_near_the_cut_are_skipped() {
    // One connected mesh: a box whose +X half (x > 0) is skinned to the left upper arm. The cut
    // vertices are the arm vertices sharing a triangle with a torso vertex: the column at
    // x = 0.05 (the grid step). With a 6 cm margin the next column (x = 0.1) is skipped too;
    // from x = 0.15 on the arm is tested, and at rest none of it is inside.
    let (p, t) = box_mesh(Vec3::splat(-HALF), Vec3::splat(HALF), 12);
    let tt = |p: Vec3| Transform::from_translation_rotation(p, Quat::IDENTITY);
    let skeleton = Skeleton::new(
        vec!["torso".into(), "arm".into()],
        vec![None, Some(0)],
        vec![tt(Vec3::ZERO), tt(Vec3::new(0.1, 0.0, 0.0))],
    );
    let mut m = rigid_mesh("body", p.clone(), t, 0);
    for (v, q) in p.iter().enumerate() {
        if q.x > 1e-4 {
            m.joints[v][0] = 1;
        }
    }
    let arm_count = p.iter().filter(|q| q.x > 1e-4).count();
    let c = Character {
        name: "split box".into(),
        skeleton,
        meshes: vec![m],
        materials: vec![],
    };
    let mut map = BoneMap::empty();
    map.set(ProfileBone::Hips, Some(0));
    map.set(ProfileBone::LeftUpperArm, Some(1));
    let settings = PenetrationSettings {
        cut_margin: 0.06,
        ..Default::default()
    };
    let parts = ArmParts::new(&c, &map, &settings);
    let want_tested = p.iter().filter(|q| q.x > 0.11).count();
    assert_eq!(parts.tested_count(), want_tested);
    assert_eq!(parts.skipped_count(), arm_count - want_tested);
    let clip = Clip::rest(&c.skeleton, 1, 30.0, "rest");
    let r = parts.clip(&c, &clip);
    assert_eq!(r.per_frame_pct, vec![0.0]);
}

// ---------------------------------------------------------------------------------------------
// Contact error and arm radius

#[test]
fn contact_error_on_known_numbers() {
    // Two frames, three sensors: 0 is a hand sensor, 1 and 2 others. Pairs (0,1), (0,2).
    // Source: frame 0 d01 = 0.05, d02 = 0.5 (too far: not a contact); frame 1 d01 = 0.08,
    // d02 = 0.02. R_src = 0.05 (diameter 0.1), R_tgt = 0.1.
    let x = |v: f32| Vec3::new(v, 0.0, 0.0);
    let src = vec![x(0.0), x(0.05), x(0.5), x(1.0), x(1.08), x(1.02)];
    // Target: frame 0 d01 = 0.3 (normalised 3 vs 1: error 4); frame 1 d01 = 0.1 (1 vs 1.6:
    // closer, 0), d02 = 0.1 (1 vs 0.4: error 0.36).
    let tgt = vec![x(0.0), x(0.3), x(0.9), x(2.0), x(2.1), x(2.1)];
    let e = contact_error(&src, &tgt, 2, 3, &[(0, 1), (0, 2)], 0.05, 0.1);
    let want = (4.0 + 0.0 + 0.36) / 3.0;
    assert!((e - want).abs() < 1e-5, "{e} vs {want}");
    // No contact in the source: 0.
    assert_eq!(contact_error(&src, &tgt, 2, 3, &[(0, 2)], 0.01, 0.1), 0.0);
    // The same motion on the same body: 0.
    assert_eq!(
        contact_error(&src, &src, 2, 3, &[(0, 1), (0, 2)], 0.05, 0.05),
        0.0
    );
}

#[test]
fn arm_radius_of_a_cylinder_forearm() {
    // A forearm from (0.3,1,0) to (0.55,1,0) wrapped in a cylinder of radius 0.04 (vertices on
    // rings), plus hand vertices that must not count.
    let tt = |p: Vec3| Transform::from_translation_rotation(p, Quat::IDENTITY);
    let skeleton = Skeleton::new(
        vec!["hips".into(), "forearm".into(), "hand".into()],
        vec![None, Some(0), Some(1)],
        vec![
            tt(Vec3::new(0.0, 1.0, 0.0)),
            tt(Vec3::new(0.3, 0.0, 0.0)),
            tt(Vec3::new(0.25, 0.0, 0.0)),
        ],
    );
    let mut pos = Vec::new();
    for i in 0..10 {
        for k in 0..16 {
            let a = k as f32 / 16.0 * std::f32::consts::TAU;
            pos.push(Vec3::new(
                0.31 + 0.023 * i as f32,
                1.0 + 0.04 * a.cos(),
                0.04 * a.sin(),
            ));
        }
    }
    let n_fore = pos.len();
    pos.extend((0..20).map(|i| Vec3::new(0.6, 1.0 + 0.1 * i as f32, 0.3)));
    let mut m = rigid_mesh("arm", pos, vec![], 1);
    for v in n_fore..m.positions.len() {
        m.joints[v][0] = 2;
    }
    let c = Character {
        name: "arm".into(),
        skeleton,
        meshes: vec![m],
        materials: vec![],
    };
    let mut map = BoneMap::empty();
    map.set(ProfileBone::Hips, Some(0));
    map.set(ProfileBone::LeftForearm, Some(1));
    map.set(ProfileBone::LeftHand, Some(2));
    let r = arm_radius(&c, &map);
    assert!((r - 0.04).abs() < 1e-5, "{r}");
}

// ---------------------------------------------------------------------------------------------
// Pose change and jitter

#[test]
fn pose_change_and_end_effector_error_on_known_numbers() {
    let (s, map) = common::humanoid(45.0, 1.0);
    let a = Clip::rest(&s, 4, 30.0, "a");
    let mut b = a.clone();
    let la = map.get(ProfileBone::LeftUpperArm).unwrap();
    // 40° on one of the 22 mapped joints in half the frames: mean 40·2/(22·4) degrees.
    for f in 0..2 {
        let r = b.rotations_at_mut(f);
        r[la] *= Quat::from_rotation_x(40f32.to_radians());
    }
    let d = pose_change_deg(&s, &map, &a, &b);
    let want = 40.0 * 2.0 / (22.0 * 4.0);
    assert!((d - want).abs() < 1e-3, "{d} vs {want}");
    assert!(pose_change_deg(&s, &map, &a, &a) < 1e-6);

    // Moving the whole body 0.1 m: every end effector is 0.1 m off, rotations equal.
    let mut c = a.clone();
    let hips = map.get(ProfileBone::Hips).unwrap();
    for f in 0..4 {
        c.translations_at_mut(f)[hips] += Vec3::new(0.0, 0.0, 0.1);
    }
    let e = end_effector_error(&s, &map, &a, &c);
    assert!((e.position_m - 0.1).abs() < 1e-5, "{e:?}");
    assert!(e.rotation_deg < 1e-3, "{e:?}");
    // The 40° arm turn (about the arm's own axis) turns the left hand by 40° in half the frames:
    // 1 of 5 end effectors, 2 of 4 frames.
    let e = end_effector_error(&s, &map, &a, &b);
    assert!((e.rotation_deg - 40.0 * 2.0 / 20.0).abs() < 1e-2, "{e:?}");
}

#[test]
fn jitter_is_zero_at_constant_velocity_and_the_acceleration_of_a_parabola() {
    let (s, map) = common::humanoid(45.0, 1.0);
    let hips = map.get(ProfileBone::Hips).unwrap();
    let fps = 30.0;
    let frames = 20;
    let mut lin = Clip::rest(&s, frames, fps, "lin");
    let mut par = lin.clone();
    let start = lin.translations_at(0)[hips];
    for f in 0..frames {
        let t = f as f32 / fps;
        lin.translations_at_mut(f)[hips] = start + Vec3::new(1.5 * t, 0.0, -0.5 * t);
        // p = a t²/2 with a = 2 m/s² along x: every joint rides the hips.
        par.translations_at_mut(f)[hips] = start + Vec3::new(0.5 * 2.0 * t * t, 0.0, 0.0);
    }
    let j0 = jitter(&s, &map, &lin);
    assert!(j0 < 0.02, "constant velocity jitter {j0}");
    let j1 = jitter(&s, &map, &par);
    assert!((j1 - 2.0).abs() < 0.02, "parabola jitter {j1}");
    assert_eq!(jitter(&s, &map, &Clip::rest(&s, 2, fps, "short")), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Real bodies

#[test]
fn heavy_copy_penetrates_more_than_the_source() {
    use tangent_core::retarget::scene::{Scene, SceneSpec};
    let (Some(source), Some(motion), Some(target)) = (
        common::character("MH_adult_male_cmu_rig.glb"),
        common::motion("002_10.bvh"),
        common::character("MH_short_heavy_female_game_engine_rig.glb"),
    ) else {
        return;
    };
    let scene = Scene::load(&SceneSpec {
        source,
        motion: Some(motion),
        target,
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let settings = PenetrationSettings::default();

    // At rest neither body penetrates itself.
    for (c, map) in [
        (&scene.source, &scene.source_map),
        (&scene.target, &scene.target_map),
    ] {
        let rest = Clip::rest(&c.skeleton, 1, 30.0, "rest");
        let r = penetration(c, map, &rest, &settings);
        eprintln!(
            "{} at rest: {:.3}% ({} arm vertices tested, {} skipped near the cut; arm radius {:.4} m)",
            c.name,
            r.clip_pct,
            r.tested_vertices,
            r.skipped_near_cut,
            arm_radius(c, map)
        );
        assert!(r.clip_pct < 0.5, "{}: {}", c.name, r.clip_pct);
    }

    // Every frame in release; every 5th in a debug build (where it is several times slower).
    let step = if cfg!(debug_assertions) { 5 } else { 1 };
    let source_clip = every_nth(&scene.source_clip, step);
    let copy_clip = every_nth(&scene.copy, step);
    let frames = source_clip.frame_count();
    let t0 = Instant::now();
    let src = penetration(&scene.source, &scene.source_map, &source_clip, &settings);
    let t_src = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let copy = penetration(&scene.target, &scene.target_map, &copy_clip, &settings);
    let t_copy = t0.elapsed().as_secs_f64();
    let max_of = |v: &[f32]| v.iter().cloned().fold(0.0f32, f32::max);
    eprintln!(
        "002_10 ({frames} frames, every {step}): source (adult) {:.2}% (max frame {:.2}%), copy (heavy) {:.2}% (max frame {:.2}%)",
        src.clip_pct,
        max_of(&src.per_frame_pct),
        copy.clip_pct,
        max_of(&copy.per_frame_pct)
    );
    eprintln!(
        "time: source {:.3} s ({:.2} ms/frame), copy {:.3} s ({:.2} ms/frame), {} threads",
        t_src,
        1e3 * t_src / frames as f64,
        t_copy,
        1e3 * t_copy / frames as f64,
        rayon::current_num_threads()
    );
    for r in [&src, &copy] {
        assert!(r.clip_pct.is_finite() && (0.0..=100.0).contains(&r.clip_pct));
        assert!(r
            .per_frame_pct
            .iter()
            .all(|p| p.is_finite() && (0.0..=100.0).contains(p)));
    }
    assert!(
        copy.clip_pct > src.clip_pct,
        "copy {} vs source {}",
        copy.clip_pct,
        src.clip_pct
    );
}

/// Every `n`th frame of `clip`.
fn every_nth(clip: &Clip, n: usize) -> Clip {
    let mut out = clip.clone();
    let j = clip.joint_count;
    out.rotations.clear();
    out.translations.clear();
    for f in (0..clip.frame_count()).step_by(n) {
        out.rotations.extend_from_slice(clip.rotations_at(f));
        out.translations.extend_from_slice(clip.translations_at(f));
    }
    out.fps = clip.fps / n as f32;
    debug_assert_eq!(out.rotations.len() % j.max(1), 0);
    out
}
