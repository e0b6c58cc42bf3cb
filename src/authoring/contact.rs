//! Body parts as vertex sets, and the signed gap between two parts on the skinned mesh.

use glam::Vec3;
use tangent_core::rig::{BoneMap, Character, ProfileBone};

/// Names of the parts a contact can join (as written in `contacts.json`).
pub const PART_NAMES: [&str; 8] = [
    "left_hand",
    "right_hand",
    "pelvis",
    "head",
    "left_upper_arm",
    "right_upper_arm",
    "left_knee",
    "right_knee",
];

/// Radius around the knee joint that makes the `*_knee` parts (metres).
pub const KNEE_RADIUS: f32 = 0.12;

/// Vertices (of mesh 0) and triangles (all three corners in the part) of a named part.
#[derive(Clone, Debug)]
pub struct Part {
    pub name: String,
    pub verts: Vec<u32>,
    pub tris: Vec<[u32; 3]>,
}

/// The vertices of part `name` on mesh 0: by dominant joint, mapped to the profile bone of its
/// nearest mapped ancestor (a hand includes its fingers). Knees: thigh and shin vertices within
/// [`KNEE_RADIUS`] of the knee joint at rest.
pub fn part(character: &Character, map: &BoneMap, name: &str) -> Option<Part> {
    use ProfileBone::*;
    let sk = &character.skeleton;
    let per_joint = map.bone_per_joint(sk);
    let mesh = &character.meshes[0];
    let bones: &[ProfileBone] = match name {
        "left_hand" => &[LeftHand],
        "right_hand" => &[RightHand],
        "pelvis" => &[Hips],
        "head" => &[Head],
        "left_upper_arm" => &[LeftUpperArm],
        "right_upper_arm" => &[RightUpperArm],
        "left_knee" => &[LeftThigh, LeftShin],
        "right_knee" => &[RightThigh, RightShin],
        _ => return None,
    };
    let knee = match name {
        "left_knee" => Some(sk.rest_position(map.get(LeftShin)?)),
        "right_knee" => Some(sk.rest_position(map.get(RightShin)?)),
        _ => None,
    };
    let mut inside = vec![false; mesh.positions.len()];
    let mut verts = Vec::new();
    for v in 0..mesh.positions.len() {
        let b = per_joint[mesh.dominant_joint(v)];
        let ok = b.is_some_and(|b| bones.contains(&b))
            && knee.is_none_or(|k| mesh.positions[v].distance(k) <= KNEE_RADIUS);
        if ok {
            inside[v] = true;
            verts.push(v as u32);
        }
    }
    let tris = mesh
        .triangles
        .iter()
        .filter(|t| t.iter().all(|&i| inside[i as usize]))
        .copied()
        .collect();
    Some(Part {
        name: name.to_string(),
        verts,
        tris,
    })
}

/// Closest point on triangle `abc` to `p`, with its barycentric weights.
pub fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, [f32; 3]) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, [0.0, 1.0 - w, w]);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, [1.0 - v - w, v, w])
}

/// How two parts meet on a posed mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    /// Smallest distance from a vertex of `a` to the triangles of `b` (metres).
    pub distance: f32,
    /// Deepest a vertex of `a` lies inside `b` (metres, 0 when none).
    pub depth: f32,
}

impl Gap {
    /// The signed gap: the distance, or minus the depth when `a` goes into `b`.
    pub fn signed(&self) -> f32 {
        if self.depth > 0.0 {
            -self.depth
        } else {
            self.distance
        }
    }
}

/// Only vertices this close to the other part count for the inside test (metres).
const INSIDE_RANGE: f32 = 0.03;

/// Gap from the vertices of `a` to the surface of `b` on posed `pos`/`nrm` (mesh 0). The inside
/// test: the offset from the closest point, against the interpolated vertex normal there.
pub fn gap(pos: &[Vec3], nrm: &[Vec3], a: &Part, b: &Part) -> Gap {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &v in &a.verts {
        lo = lo.min(pos[v as usize]);
        hi = hi.max(pos[v as usize]);
    }
    let margin = Vec3::splat(0.06);
    let (lo, hi) = (lo - margin, hi + margin);
    let tris: Vec<[u32; 3]> = b
        .tris
        .iter()
        .filter(|t| {
            let (mut tl, mut th) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for &i in t.iter() {
                tl = tl.min(pos[i as usize]);
                th = th.max(pos[i as usize]);
            }
            tl.cmple(hi).all() && th.cmpge(lo).all()
        })
        .copied()
        .collect();
    let mut best = f32::INFINITY;
    let mut depth = 0.0f32;
    if tris.is_empty() {
        return Gap {
            distance: 0.06,
            depth: 0.0,
        };
    }
    for &v in &a.verts {
        let p = pos[v as usize];
        let mut d2 = f32::INFINITY;
        let mut sign_dot = 1.0;
        for t in &tris {
            let [i, j, k] = t.map(|x| x as usize);
            let (c, w) = closest_on_triangle(p, pos[i], pos[j], pos[k]);
            let e = p.distance_squared(c);
            if e < d2 {
                d2 = e;
                let n = nrm[i] * w[0] + nrm[j] * w[1] + nrm[k] * w[2];
                sign_dot = (p - c).dot(n);
            }
        }
        let d = d2.sqrt();
        best = best.min(d);
        if sign_dot < 0.0 && d < INSIDE_RANGE {
            depth = depth.max(d);
        }
    }
    Gap {
        distance: best.min(0.06),
        depth,
    }
}
