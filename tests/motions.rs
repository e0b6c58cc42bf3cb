//! The built-in motions in `assets/motions`: lengths, the contacts they mean (measured on the
//! skinned slim body), a walk that touches nothing, and a reproducible builder.

use glam::{Affine3A, Vec3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tangent_core::io::gltf_import;
use tangent_core::rig::{fk, skinning, BoneMap, Character, Clip, ProfileBone};

fn motions() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/motions")
}

const CLIPS: [&str; 6] = ["clap", "hips", "cross", "head", "squat", "walk"];

#[derive(serde::Deserialize, Debug)]
struct Span {
    frames: [usize; 2],
    a: String,
    b: String,
}

fn contacts() -> BTreeMap<String, Vec<Span>> {
    let text = std::fs::read_to_string(motions().join("contacts.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn load(name: &str) -> (Character, Clip) {
    let asset = gltf_import::load_gltf(&motions().join(format!("{name}.glb"))).unwrap();
    assert_eq!(asset.clips.len(), 1, "{name}: one animation");
    let clip = asset.clips[0].clone();
    assert_eq!(clip.name, name);
    (asset.character, clip)
}

/// A part: vertices of mesh 0 whose dominant joint maps (through its nearest mapped ancestor)
/// to one of `bones`, with the triangles among them.
struct Part {
    verts: Vec<usize>,
    tris: Vec<[usize; 3]>,
}

fn part(c: &Character, name: &str) -> Part {
    use ProfileBone::*;
    let map = BoneMap::detect(&c.skeleton);
    let per_joint = map.bone_per_joint(&c.skeleton);
    let bones: Vec<ProfileBone> = match name {
        "left_hand" => vec![LeftHand],
        "right_hand" => vec![RightHand],
        "pelvis" => vec![Hips],
        "head" => vec![Head],
        "left_upper_arm" => vec![LeftUpperArm],
        "right_upper_arm" => vec![RightUpperArm],
        "left_knee" => vec![LeftThigh, LeftShin],
        "right_knee" => vec![RightThigh, RightShin],
        "torso" => vec![Hips, Spine, Chest, UpperChest],
        "legs" => vec![
            LeftThigh, LeftShin, LeftFoot, LeftToe, RightThigh, RightShin, RightFoot, RightToe,
        ],
        _ => panic!("unknown part {name}"),
    };
    // Knees: thigh and shin vertices within 12 cm of the knee joint at rest.
    let knee = match name {
        "left_knee" => Some(c.skeleton.rest_position(map.get(LeftShin).unwrap())),
        "right_knee" => Some(c.skeleton.rest_position(map.get(RightShin).unwrap())),
        _ => None,
    };
    let m = &c.meshes[0];
    let mut inside = vec![false; m.positions.len()];
    let mut verts = Vec::new();
    for v in 0..m.positions.len() {
        let ok = per_joint[m.dominant_joint(v)].is_some_and(|b| bones.contains(&b))
            && knee.is_none_or(|k| m.positions[v].distance(k) <= 0.12);
        if ok {
            inside[v] = true;
            verts.push(v);
        }
    }
    let tris = m
        .triangles
        .iter()
        .map(|t| t.map(|i| i as usize))
        .filter(|t| t.iter().all(|&i| inside[i]))
        .collect();
    assert!(!verts.is_empty(), "part {name} is empty");
    Part { verts, tris }
}

fn skinned(c: &Character, clip: &Clip, frame: usize) -> (Vec<Vec3>, Vec<Vec3>) {
    let g = fk::global_pose(&c.skeleton, clip, frame);
    let mut skin = vec![Affine3A::IDENTITY; c.skeleton.len()];
    fk::skin_matrices_into(&c.skeleton, &g, &mut skin);
    skinning::skin_mesh(&c.meshes[0], &skin)
}

fn closest_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    a + ab * t
}

/// Distance from `p` to triangle `abc`.
fn point_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let n = (b - a).cross(c - a);
    let nn = n.length_squared();
    if nn > 1e-18 {
        let d = (p - a).dot(n) / nn;
        let q = p - n * d;
        // Inside the triangle when the three sub-areas agree in sign.
        let s1 = (b - a).cross(q - a).dot(n);
        let s2 = (c - b).cross(q - b).dot(n);
        let s3 = (a - c).cross(q - c).dot(n);
        if s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0 {
            return p.distance(q);
        }
    }
    [
        closest_on_segment(p, a, b),
        closest_on_segment(p, b, c),
        closest_on_segment(p, c, a),
    ]
    .iter()
    .map(|q| p.distance(*q))
    .fold(f32::INFINITY, f32::min)
}

/// Smallest distance from the vertices of `a` to the triangles of `b` (only triangles within
/// `reach` of `a`'s bounds are tried; farther than that counts as `reach`).
fn distance(pos: &[Vec3], a: &Part, b: &Part, reach: f32) -> f32 {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &v in &a.verts {
        lo = lo.min(pos[v]);
        hi = hi.max(pos[v]);
    }
    let (lo, hi) = (lo - Vec3::splat(reach), hi + Vec3::splat(reach));
    let near: Vec<&[usize; 3]> = b
        .tris
        .iter()
        .filter(|t| {
            t.iter()
                .any(|&i| pos[i].cmpge(lo).all() && pos[i].cmple(hi).all())
        })
        .collect();
    let mut best = reach;
    for &v in &a.verts {
        let p = pos[v];
        for t in &near {
            best = best.min(point_triangle(p, pos[t[0]], pos[t[1]], pos[t[2]]));
        }
    }
    best
}

/// Deepest a vertex of `hand` lies inside `b`: along the normal of `b`'s nearest vertex
/// (vertices of the hand within 3 cm of `b` only).
fn depth(pos: &[Vec3], nrm: &[Vec3], hand: &Part, b: &Part) -> f32 {
    let mut deepest = 0.0f32;
    for &v in &hand.verts {
        let p = pos[v];
        let (mut d2, mut q) = (f32::INFINITY, 0usize);
        for &w in &b.verts {
            let e = p.distance_squared(pos[w]);
            if e < d2 {
                d2 = e;
                q = w;
            }
        }
        if d2.sqrt() < 0.03 {
            deepest = deepest.max(-(p - pos[q]).dot(nrm[q]));
        }
    }
    deepest
}

#[test]
fn every_motion_is_two_to_six_seconds_at_30_fps() {
    for name in CLIPS {
        let (c, clip) = load(name);
        clip.validate(c.skeleton.len()).unwrap();
        assert!((clip.fps - 30.0).abs() < 1e-3, "{name}: {} fps", clip.fps);
        let d = clip.duration();
        assert!((2.0..=6.0).contains(&d), "{name}: {d} s");
        assert!(clip.frame_count() >= 60);
        // The body is the slim one: about 1.73 m, on the floor.
        assert!(
            (c.height() - 1.73).abs() < 0.02,
            "{name}: height {}",
            c.height()
        );
    }
}

#[test]
fn contacts_meet_within_a_centimetre_without_going_in() {
    let table = contacts();
    for name in CLIPS {
        let spans = table
            .get(name)
            .unwrap_or_else(|| panic!("{name} in contacts.json"));
        if name == "walk" {
            assert!(spans.is_empty(), "the walk has no contact");
            continue;
        }
        assert!(!spans.is_empty(), "{name} has contacts");
        let (c, clip) = load(name);
        for s in spans {
            assert!(s.frames[0] <= s.frames[1] && s.frames[1] < clip.frame_count());
            assert!(s.a.ends_with("_hand"), "{name}: part a is a hand");
            let a = part(&c, &s.a);
            let b = part(&c, &s.b);
            let mut worst: (f32, f32) = (0.0, 0.0);
            for f in s.frames[0]..=s.frames[1] {
                let (pos, nrm) = skinned(&c, &clip, f);
                let mut d = distance(&pos, &a, &b, 0.05);
                let mut inside = depth(&pos, &nrm, &a, &b);
                if s.b.ends_with("_hand") {
                    d = d.min(distance(&pos, &b, &a, 0.05));
                    inside = inside.max(depth(&pos, &nrm, &b, &a));
                }
                assert!(
                    d <= 0.01,
                    "{name} frame {f}: {} and {} are {:.2} cm apart",
                    s.a,
                    s.b,
                    d * 100.0
                );
                assert!(
                    inside <= 0.005,
                    "{name} frame {f}: {} goes {:.2} cm into {}",
                    s.a,
                    inside * 100.0,
                    s.b
                );
                worst = (worst.0.max(d), worst.1.max(inside));
            }
            eprintln!(
                "{name} {:?} {}/{}: farthest {:.2} cm, deepest {:.2} cm",
                s.frames,
                s.a,
                s.b,
                worst.0 * 100.0,
                worst.1 * 100.0
            );
        }
    }
}

#[test]
fn the_walk_touches_nothing() {
    let (c, clip) = load("walk");
    let hands = [part(&c, "left_hand"), part(&c, "right_hand")];
    let body = [part(&c, "torso"), part(&c, "legs")];
    let mut closest = f32::INFINITY;
    for f in 0..clip.frame_count() {
        let (pos, _) = skinned(&c, &clip, f);
        for h in &hands {
            for b in &body {
                closest = closest.min(distance(&pos, h, b, 0.04));
            }
        }
        closest = closest.min(distance(&pos, &hands[0], &hands[1], 0.04));
        assert!(
            closest >= 0.03,
            "walk frame {f}: a hand comes within {closest} m"
        );
    }
    eprintln!("walk: hands stay {:.1} cm from the body", closest * 100.0);
}

#[test]
fn the_builder_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/characters/slim.glb");
    tangent::authoring::write_motions(&body, dir.path(), &["hips".to_string()]).unwrap();
    for f in ["hips.glb", "contacts.json"] {
        let a = std::fs::read(dir.path().join(f)).unwrap();
        let b = std::fs::read(motions().join(f)).unwrap();
        assert!(
            a == b,
            "{f} differs from a fresh build (run `tangent author`)"
        );
    }
}

#[test]
fn the_motions_stay_small() {
    let total: u64 = std::fs::read_dir(motions())
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(total < 8_000_000, "assets/motions is {total} bytes");
}
