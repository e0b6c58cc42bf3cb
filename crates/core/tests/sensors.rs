//! Sensors (METHOD.md §3): known answers on hand-built cylinders, rays through vertices and
//! edges, posed sensors against an independent skinning, and real bodies.

use tangent_testkit as common;

use glam::{Affine3A, Mat3, Quat, Vec3};
use std::f32::consts::{FRAC_PI_2, TAU};
use std::time::Instant;
use tangent_core::perception::sensors::{bone_axis, TriangleCaster};
use tangent_core::perception::{SensorSet, SensorSettings};
use tangent_core::rig::{
    fk, skinning, BoneMap, Character, Clip, ProfileBone, Skeleton, SkinnedMesh, Transform,
};

// ---------------------------------------------------------------------------------------------
// Builders

/// A capped cylinder from `start` along unit `axis`, radius `r`, length `h`; vertex column `s`
/// sits at angle `2π s / segments + angle0` measured from `u` towards `v`. Returns positions,
/// normals, triangles.
#[allow(clippy::too_many_arguments)]
fn cylinder(
    start: Vec3,
    axis: Vec3,
    u: Vec3,
    v: Vec3,
    r: f32,
    h: f32,
    segments: u32,
    rings: u32,
    angle0: f32,
) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut n = Vec::new();
    let mut t = Vec::new();
    let dir = |s: u32| {
        let a = TAU * s as f32 / segments as f32 + angle0;
        a.cos() * u + a.sin() * v
    };
    for k in 0..=rings {
        for s in 0..segments {
            p.push(start + axis * (h * k as f32 / rings as f32) + dir(s) * r);
            n.push(dir(s));
        }
    }
    let idx = |k: u32, s: u32| k * segments + s % segments;
    for k in 0..rings {
        for s in 0..segments {
            t.push([idx(k, s), idx(k, s + 1), idx(k + 1, s + 1)]);
            t.push([idx(k, s), idx(k + 1, s + 1), idx(k + 1, s)]);
        }
    }
    // Caps with their own vertices (axial normals).
    for (end, sign) in [(0.0f32, -1.0f32), (h, 1.0)] {
        let c = p.len() as u32;
        p.push(start + axis * end);
        n.push(axis * sign);
        for s in 0..segments {
            p.push(start + axis * end + dir(s) * r);
            n.push(axis * sign);
        }
        for s in 0..segments {
            let a = c + 1 + s;
            let b = c + 1 + (s + 1) % segments;
            t.push(if sign > 0.0 { [c, a, b] } else { [c, b, a] });
        }
    }
    (p, n, t)
}

fn chain_skeleton(points: &[Vec3]) -> Skeleton {
    let names = (0..points.len()).map(|i| format!("j{i}")).collect();
    let parents = (0..points.len())
        .map(|i| if i == 0 { None } else { Some(i - 1) })
        .collect();
    let rest = (0..points.len())
        .map(|i| {
            let t = if i == 0 {
                points[0]
            } else {
                points[i] - points[i - 1]
            };
            Transform::from_translation_rotation(t, Quat::IDENTITY)
        })
        .collect();
    Skeleton::new(names, parents, rest)
}

fn mesh_from(
    p: Vec<Vec3>,
    n: Vec<Vec3>,
    t: Vec<[u32; 3]>,
    weights: impl Fn(Vec3) -> [(u16, f32); 2],
) -> SkinnedMesh {
    let mut m = SkinnedMesh::default();
    for q in &p {
        let raw = weights(*q);
        let (j, w) = SkinnedMesh::normalize_influences(&raw, 0);
        m.joints.push(j);
        m.weights.push(w);
    }
    m.name = "cylinder".into();
    m.positions = p;
    m.normals = n;
    m.triangles = t;
    m
}

/// One bone (left upper arm) from the origin along +X, length `h`, skinned to a cylinder of
/// radius `r`. Facing is +Z (no feet), so `d_fwd = Z`, `d_other = Z × X = Y`.
fn one_bone(r: f32, h: f32, segments: u32, rings: u32) -> (Character, BoneMap) {
    let skeleton = chain_skeleton(&[Vec3::ZERO, Vec3::new(h, 0.0, 0.0)]);
    let (p, n, t) = cylinder(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Z,
        Vec3::Y,
        r,
        h,
        segments,
        rings,
        0.0,
    );
    let mesh = mesh_from(p, n, t, |_| [(0, 1.0), (1, 0.0)]);
    let mut map = BoneMap::empty();
    map.set(ProfileBone::LeftUpperArm, Some(0));
    map.set(ProfileBone::LeftForearm, Some(1));
    let c = Character {
        name: "cylinder".into(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![],
    };
    (c, map)
}

fn settings(bones: &[ProfileBone], l: u32, phi: u32) -> SensorSettings {
    SensorSettings {
        bones: bones.to_vec(),
        l_count: l,
        phi_count: phi,
        crown: 0,
    }
}

fn assert_orthonormal(m: &Mat3, what: &str) {
    let e = (m.transpose() * *m - Mat3::IDENTITY).abs();
    let err = e.x_axis.max(e.y_axis).max(e.z_axis).max_element();
    assert!(err < 1e-4, "{what}: not orthonormal ({err})");
    assert!(
        (m.determinant() - 1.0).abs() < 1e-4,
        "{what}: det {}",
        m.determinant()
    );
}

// ---------------------------------------------------------------------------------------------
// Cylinders

#[test]
fn every_ray_hits_a_cylinder_at_its_radius() {
    let (r, h) = (0.07f32, 0.4f32);
    // 32 columns and 8 rings: φ = k·45° runs along vertex columns, so with l = (k+½)/4 the rays
    // go exactly through vertices (rings at h·k/8) and with l = (k+½)/3 exactly through
    // vertical edges: the cases a non-watertight ray test misses.
    let (c, map) = one_bone(r, h, 32, 8);
    for (lc, pc) in [(4, 4), (4, 8), (3, 8), (3, 4)] {
        let set = SensorSet::build(&c, &map, &settings(&[ProfileBone::LeftUpperArm], lc, pc));
        assert_eq!(set.len(), (lc * pc) as usize);
        for (k, s) in set.sensors.iter().enumerate() {
            assert!(s.valid, "sensor {k} (l {}, φ {}) missed", s.l, s.phi);
            let p = s.rest_position;
            let radial = Vec3::new(0.0, p.y, p.z);
            assert!(
                (radial.length() - r).abs() < 1e-4,
                "sensor {k}: distance {} from the axis, want {r}",
                radial.length()
            );
            assert!(
                (p.x - s.l * h).abs() < 1e-4,
                "sensor {k}: x {} for l {}",
                p.x,
                s.l
            );
            let want_dir = s.phi.cos() * Vec3::Z + s.phi.sin() * Vec3::Y;
            assert!(
                radial.normalize().dot(want_dir) > 1.0 - 1e-5,
                "sensor {k}: wrong side"
            );
            let f = s.rest_frame;
            assert_orthonormal(&f, &format!("sensor {k}"));
            assert!(
                f.z_axis.dot(radial.normalize()) > 0.999,
                "normal not outward: {}",
                f.z_axis
            );
            assert!(
                f.x_axis.dot(Vec3::X) > 0.999,
                "tangent not along the bone: {}",
                f.x_axis
            );
            assert!(f.y_axis.distance(f.z_axis.cross(f.x_axis)) < 1e-5);
            // The barycentric blend of the corners is the hit.
            let tri = c.meshes[0].triangles[s.triangle as usize];
            let q: Vec3 = (0..3)
                .map(|i| c.meshes[0].positions[tri[i] as usize] * s.barycentric[i])
                .sum();
            assert!(q.distance(p) < 1e-5);
            assert!(s.barycentric.min_element() >= 0.0);
            assert!((s.barycentric.element_sum() - 1.0).abs() < 1e-5);
        }
    }
}

#[test]
fn a_finely_tessellated_cylinder_hits_within_the_chord() {
    // Columns not aligned with the rays: hits lie on facets, between r·cos(π/n) and r.
    let (r, h, n) = (0.05f32, 0.3f32, 48u32);
    let skeleton = chain_skeleton(&[Vec3::ZERO, Vec3::new(h, 0.0, 0.0)]);
    let (p, nr, t) = cylinder(Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::Y, r, h, n, 7, 0.031);
    let mesh = mesh_from(p, nr, t, |_| [(0, 1.0), (1, 0.0)]);
    let mut map = BoneMap::empty();
    map.set(ProfileBone::LeftUpperArm, Some(0));
    map.set(ProfileBone::LeftForearm, Some(1));
    let c = Character {
        name: "c".into(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![],
    };
    let set = SensorSet::build(&c, &map, &settings(&[ProfileBone::LeftUpperArm], 6, 12));
    for s in &set.sensors {
        assert!(s.valid);
        let d = Vec3::new(0.0, s.rest_position.y, s.rest_position.z).length();
        assert!(
            d <= r + 1e-5 && d >= r * (std::f32::consts::PI / n as f32).cos() - 1e-5,
            "{d}"
        );
        assert_orthonormal(&s.rest_frame, "frame");
        assert!(s.rest_frame.z_axis.dot(s.ray_direction) > 0.99);
    }
}

#[test]
fn the_same_coordinate_lands_on_the_same_spot_of_different_cylinders() {
    let (a, ma) = one_bone(0.04, 0.30, 32, 8);
    let (b, mb) = one_bone(0.09, 0.55, 32, 8);
    let st = settings(&[ProfileBone::LeftUpperArm], 4, 8);
    let sa = SensorSet::build(&a, &ma, &st);
    let sb = SensorSet::build(&b, &mb, &st);
    assert_eq!(sa.len(), sb.len());
    for (k, (x, y)) in sa.sensors.iter().zip(&sb.sensors).enumerate() {
        assert_eq!((x.bone, x.l, x.phi), (y.bone, y.l, y.phi));
        // Relative height and angle around the axis agree.
        let rel = |p: Vec3, h: f32| (p.x / h, p.y.atan2(p.z));
        let (la, pa) = rel(x.rest_position, 0.30);
        let (lb, pb) = rel(y.rest_position, 0.55);
        assert!((la - lb).abs() < 1e-4, "sensor {k}: l {la} vs {lb}");
        let dphi = (pa - pb + std::f32::consts::PI).rem_euclid(TAU) - std::f32::consts::PI;
        assert!(dphi.abs() < 1e-4, "sensor {k}: φ {pa} vs {pb}");
        assert!((x.rest_frame.z_axis - y.rest_frame.z_axis).length() < 1e-4);
    }
}

#[test]
fn rays_through_a_shared_vertex_or_along_an_edge_hit() {
    // A square in z = 0 split into four triangles about its centre, and into two along its
    // diagonal: rays straight down through the centre vertex, the middle of an inner edge,
    // and a corner all hit at t = 1.
    let c = Vec3::ZERO;
    let sq = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    let fan: Vec<[Vec3; 3]> = (0..4).map(|i| [c, sq[i], sq[(i + 1) % 4]]).collect();
    let diag = vec![[sq[0], sq[1], sq[2]], [sq[0], sq[2], sq[3]]];
    let down = Vec3::NEG_Z;
    for (name, tris) in [("fan", fan), ("diagonal", diag)] {
        let caster = TriangleCaster::new(tris);
        for target in [
            c,
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-0.3, 0.3, 0.0),
        ] {
            let o = target + Vec3::Z;
            let hit = caster
                .cast(o, down)
                .unwrap_or_else(|| panic!("{name}: ray through {target} missed"));
            assert!((hit.t - 1.0).abs() < 1e-5, "{name}: t {}", hit.t);
        }
        // Oblique rays through the centre, from many directions.
        for k in 0..16 {
            let a = TAU * k as f32 / 16.0;
            let d = Vec3::new(a.cos() * 0.3, a.sin() * 0.3, -1.0);
            let hit = caster
                .cast(c - d, d)
                .expect("oblique ray through the centre");
            assert!((hit.t - 1.0).abs() < 1e-4);
        }
        // And a miss stays a miss.
        assert!(caster.cast(Vec3::new(3.0, 0.0, 1.0), down).is_none());
    }
    // A closed cylinder, rays from the axis exactly at every vertex of a ring.
    let (p, _, t) = cylinder(Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::Y, 0.1, 1.0, 12, 4, 0.0);
    let tris: Vec<[Vec3; 3]> = t.iter().map(|f| f.map(|i| p[i as usize])).collect();
    let caster = TriangleCaster::new(tris);
    for s in 0..12 {
        let vtx = p[(2 * 12 + s) as usize];
        let o = Vec3::new(vtx.x, 0.0, 0.0);
        let hit = caster.cast(o, (vtx - o).normalize()).expect("vertex ray");
        assert!((hit.t - 0.1).abs() < 1e-5, "t {}", hit.t);
        // Along the vertical edge between rings 2 and 3.
        let o = Vec3::new(vtx.x + 0.125, 0.0, 0.0);
        let hit = caster
            .cast(o, (vtx - Vec3::new(vtx.x, 0.0, 0.0)).normalize())
            .expect("edge ray");
        assert!((hit.t - 0.1).abs() < 1e-5, "t {}", hit.t);
    }
}

// ---------------------------------------------------------------------------------------------
// A bent two-bone limb

/// Upper arm from the origin to (1,0,0), forearm on to (2,0,0) (the hand joint ends it), one
/// cylinder over both, weights blending over x ∈ [0.85, 1.15].
fn two_bone() -> (Character, BoneMap) {
    let skeleton = chain_skeleton(&[Vec3::ZERO, Vec3::X, Vec3::X * 2.0]);
    let (p, n, t) = cylinder(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Z,
        Vec3::Y,
        0.12,
        2.0,
        24,
        40,
        0.13,
    );
    let mesh = mesh_from(p, n, t, |q| {
        let w = ((q.x - 0.85) / 0.3).clamp(0.0, 1.0);
        [(0, 1.0 - w), (1, w)]
    });
    let mut map = BoneMap::empty();
    map.set(ProfileBone::LeftUpperArm, Some(0));
    map.set(ProfileBone::LeftForearm, Some(1));
    map.set(ProfileBone::LeftHand, Some(2));
    let c = Character {
        name: "limb".into(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![],
    };
    (c, map)
}

#[test]
fn posed_sensors_ride_on_the_skin_of_a_bent_limb() {
    let (c, map) = two_bone();
    let st = settings(&[ProfileBone::LeftUpperArm, ProfileBone::LeftForearm], 4, 6);
    let set = SensorSet::build(&c, &map, &st);
    assert_eq!(set.valid_count(), set.len());
    let mut clip = Clip::rest(&c.skeleton, 3, 30.0, "bend");
    // Frame 1: elbow bent 90° about Z. Frame 2: also the whole limb turned and moved.
    clip.rotations_at_mut(1)[1] = Quat::from_rotation_z(FRAC_PI_2);
    clip.rotations_at_mut(2)[1] = Quat::from_rotation_z(FRAC_PI_2);
    clip.rotations_at_mut(2)[0] = Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.4, 0.2);
    clip.translations_at_mut(2)[0] = Vec3::new(0.3, 1.1, -0.5);
    let posed = set.posed_clip(&c, &clip);
    assert_eq!(posed.positions.len(), 3 * set.len());
    for f in 0..3 {
        let g = fk::global_pose(&c.skeleton, &clip, f);
        let mut skin = vec![Affine3A::IDENTITY; c.skeleton.len()];
        fk::skin_matrices_into(&c.skeleton, &g, &mut skin);
        // Independent: skin the whole mesh, then interpolate on the hit triangle.
        let (sp, sn) = skinning::skin_mesh(&c.meshes[0], &skin);
        let root_rot = Mat3::from_quat(g[0].to_scale_rotation_translation().1);
        for (k, s) in set.sensors.iter().enumerate() {
            let tri = c.meshes[0].triangles[s.triangle as usize];
            let b = s.barycentric;
            let want: Vec3 = (0..3).map(|i| sp[tri[i] as usize] * b[i]).sum();
            let want_n: Vec3 = (0..3)
                .map(|i| sn[tri[i] as usize] * b[i])
                .sum::<Vec3>()
                .normalize();
            let p = posed.positions_at(f)[k];
            let fr = posed.frames_at(f)[k];
            assert!(
                p.distance(want) < 1e-5,
                "frame {f} sensor {k}: {p} vs {want}"
            );
            assert_orthonormal(&fr, &format!("frame {f} sensor {k}"));
            let angle = fr.z_axis.dot(want_n).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(angle < 1.0, "frame {f} sensor {k}: normal off by {angle}°");
            if f == 0 {
                assert!(p.distance(s.rest_position) < 1e-6);
                assert!((fr.z_axis - s.rest_frame.z_axis).length() < 1e-5);
            }
            // Away from the elbow the forearm is rigid: its tangent is the bent bone (+X
            // turned 90° about Z = +Y, then the root's turn).
            if s.bone == ProfileBone::LeftForearm && s.l > 0.3 && f > 0 {
                let bone_dir = root_rot * Vec3::Y;
                assert!(fr.x_axis.dot(bone_dir) > 0.9999, "frame {f} sensor {k}");
            }
        }
    }
}

#[test]
fn end_bones_reach_to_their_own_vertices() {
    // A hand: forearm from the origin to (1,0,0), hand joint there, hand skin out to x = 1.2.
    let skeleton = chain_skeleton(&[Vec3::ZERO, Vec3::X]);
    let (p, n, t) = cylinder(Vec3::X, Vec3::X, Vec3::Z, Vec3::Y, 0.04, 0.2, 16, 4, 0.1);
    let mesh = mesh_from(p, n, t, |_| [(1, 1.0), (0, 0.0)]);
    let mut map = BoneMap::empty();
    map.set(ProfileBone::LeftForearm, Some(0));
    map.set(ProfileBone::LeftHand, Some(1));
    let c = Character {
        name: "hand".into(),
        skeleton,
        meshes: vec![mesh],
        materials: vec![],
    };
    let verts = c.meshes[0].positions.clone();
    let axis = bone_axis(&c, &map, ProfileBone::LeftHand, Vec3::Z, &verts).unwrap();
    assert!(
        axis.end.distance(Vec3::new(1.2, 0.0, 0.0)) < 1e-5,
        "{}",
        axis.end
    );
    let set = SensorSet::build(&c, &map, &settings(&[ProfileBone::LeftHand], 4, 4));
    assert_eq!(set.valid_count(), 16);
    for s in &set.sensors {
        assert!((s.rest_position.x - (1.0 + 0.2 * s.l)).abs() < 1e-4);
    }
}

#[test]
fn unmapped_bones_keep_their_slots_as_invalid_sensors() {
    let (c, map) = one_bone(0.05, 0.3, 16, 4);
    let st = settings(&[ProfileBone::Head, ProfileBone::LeftUpperArm], 2, 4);
    let set = SensorSet::build(&c, &map, &st);
    assert_eq!(set.len(), 16);
    assert!(set.sensors[..8]
        .iter()
        .all(|s| !s.valid && s.bone == ProfileBone::Head));
    assert!(set.sensors[8..].iter().all(|s| s.valid));
    assert_eq!(
        set.index_of(ProfileBone::LeftUpperArm, 1, 2),
        Some(8 + 4 + 2)
    );
    let sh = set.valid_share_per_bone();
    assert_eq!(
        sh,
        vec![(ProfileBone::Head, 0.0), (ProfileBone::LeftUpperArm, 1.0)]
    );
}

#[test]
fn settings_round_trip_through_ron() {
    let s = tangent_core::perception::PerceptionSettings::default();
    assert_eq!(s.sensors.bones.len(), 18);
    assert_eq!(s.sensors.per_bone() * s.sensors.bones.len(), 288);
    assert_eq!(s.pairs.targets_per_part, 20);
    let text = ron::to_string(&s).unwrap();
    let back: tangent_core::perception::PerceptionSettings = ron::from_str(&text).unwrap();
    assert_eq!(back, s);
}

// ---------------------------------------------------------------------------------------------
// Real bodies

fn load(name: &str) -> Option<(Character, BoneMap)> {
    let path = common::character(name)?;
    let c = tangent_core::io::gltf_import::load_gltf(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .character;
    let map = BoneMap::detect(&c.skeleton);
    Some((c, map))
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    p.distance(a + ab * t)
}

#[test]
fn real_bodies_have_valid_sensors_on_the_right_bones() {
    let names = [
        "MH_adult_male_cmu_rig.glb",
        "MH_child_mixamo_rig.glb",
        "MH_short_heavy_female_game_engine_rig.glb",
        "CesiumMan.glb",
    ];
    let st = SensorSettings::default();
    let mut sets = Vec::new();
    for name in names {
        let Some((c, map)) = load(name) else { return };
        let t0 = Instant::now();
        let set = SensorSet::build(&c, &map, &st);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        let share = set.valid_count() as f32 / set.len() as f32;
        let per_bone: Vec<String> = set
            .valid_share_per_bone()
            .iter()
            .map(|(b, s)| format!("{} {:.2}", b.name(), s))
            .collect();
        println!(
            "{name}: {} triangles, {}/{} sensors valid ({:.1} %), built in {ms:.1} ms\n  {}",
            c.triangle_count(),
            set.valid_count(),
            set.len(),
            share * 100.0,
            per_bone.join(", ")
        );
        let misses: Vec<String> = set
            .sensors
            .iter()
            .filter(|s| !s.valid)
            .map(|s| format!("{}({:.2},{:.0}°)", s.bone.name(), s.l, s.phi.to_degrees()))
            .collect();
        println!("  missed: {}", misses.join(" "));
        for s in set.sensors.iter().filter(|s| s.valid) {
            assert_orthonormal(&s.rest_frame, name);
            assert!(s.rest_frame.z_axis.dot(s.ray_direction) >= -1e-4);
        }
        if name.starts_with("MH_") {
            assert!(share > 0.9, "{name}: valid share {share}");
            // Sided sensors lie nearer their own bone than the mirrored one.
            for s in set.sensors.iter().filter(|s| s.valid) {
                let m = s.bone.mirror();
                if m == s.bone {
                    continue;
                }
                let seg = |b: ProfileBone| {
                    let j = map.get(b).unwrap();
                    let a = c.skeleton.rest_position(j);
                    let e = c
                        .skeleton
                        .children(j)
                        .map(|k| c.skeleton.rest_position(k))
                        .next()
                        .unwrap_or(a);
                    segment_distance(s.rest_position, a, e)
                };
                assert!(
                    seg(s.bone) < seg(m),
                    "{name}: a {:?} sensor sits on the other side",
                    s.bone
                );
            }
        }
        sets.push((c, map, set));
    }
    // The same index has similar placement on the adult and the child, measured on the
    // bodies themselves (not on the rays): the surface normals agree and the positions agree
    // once each body is scaled to unit height about its hips.
    let (ca, ma, sa) = &sets[0];
    let (cb, mb, sb) = &sets[1];
    let hips =
        |c: &Character, m: &BoneMap| c.skeleton.rest_position(m.get(ProfileBone::Hips).unwrap());
    let (ha, hb) = (hips(ca, ma), hips(cb, mb));
    let mut angles = Vec::new();
    let mut offsets = Vec::new();
    for (x, y) in sa.sensors.iter().zip(&sb.sensors) {
        assert_eq!((x.bone, x.l, x.phi), (y.bone, y.l, y.phi));
        if !(x.valid && y.valid) {
            continue;
        }
        let cos = x
            .rest_frame
            .z_axis
            .dot(y.rest_frame.z_axis)
            .clamp(-1.0, 1.0);
        angles.push(cos.acos().to_degrees());
        let pa = (x.rest_position - ha) / ca.height();
        let pb = (y.rest_position - hb) / cb.height();
        offsets.push(pa.distance(pb));
    }
    let pct = |v: &mut Vec<f32>, q: f32| {
        v.sort_by(f32::total_cmp);
        v[((v.len() - 1) as f32 * q) as usize]
    };
    let (a50, a90) = (pct(&mut angles, 0.5), pct(&mut angles, 0.9));
    let (o50, o90) = (pct(&mut offsets, 0.5), pct(&mut offsets, 0.9));
    println!(
        "adult vs child: {} sensors valid on both; normal angle median {a50:.1}°, 90th pct \
         {a90:.1}°; position offset (body heights) median {o50:.3}, 90th pct {o90:.3}",
        angles.len()
    );
    assert!(angles.len() > 250);
    assert!(
        a50 < 20.0 && a90 < 45.0,
        "normals disagree: {a50}° / {a90}°"
    );
    assert!(
        o50 < 0.03 && o90 < 0.06,
        "positions disagree: {o50} / {o90}"
    );
}

#[test]
fn sensor_timings_on_the_adult_body() {
    let Some((c, map)) = load("MH_adult_male_cmu_rig.glb") else {
        return;
    };
    let st = SensorSettings::default();
    let t0 = Instant::now();
    let set = SensorSet::build(&c, &map, &st);
    let build = t0.elapsed();
    // 300 frames of a swinging motion.
    let mut clip = Clip::rest(&c.skeleton, 300, 30.0, "swing");
    for f in 0..300 {
        let a = (f as f32 * 0.05).sin();
        for j in 0..c.skeleton.len() {
            let q = c.skeleton.rest_local[j].rotation;
            clip.rotations_at_mut(f)[j] = Quat::from_rotation_x(0.3 * a) * q;
        }
    }
    let t1 = Instant::now();
    let posed = set.posed_clip(&c, &clip);
    let pose_time = t1.elapsed();
    let tp = Instant::now();
    let pairs = tangent_core::perception::select_pairs(&set, &posed, None, &Default::default());
    let pair_time = tp.elapsed();
    let t2 = Instant::now();
    let field = tangent_core::perception::dmi_field(&posed, &pairs);
    let dmi_time = t2.elapsed();
    println!(
        "adult ({} triangles): build {} sensors {:.1} ms; posed 300 frames {:.1} ms; pair \
         selection {:.1} ms; DMI {} pairs × 300 frames {:.1} ms",
        c.triangle_count(),
        set.len(),
        build.as_secs_f64() * 1e3,
        pose_time.as_secs_f64() * 1e3,
        pair_time.as_secs_f64() * 1e3,
        pairs.len(),
        dmi_time.as_secs_f64() * 1e3
    );
    assert_eq!(field.values.len(), 300 * pairs.len());
}
