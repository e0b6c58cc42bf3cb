//! Semantically consistent sensors (METHOD.md §3, the paper's Algorithm 1).
//!
//! A sensor is named by a semantic coordinate `(b, l, φ)`. In the rest pose a ray is cast from
//! the point `l` along bone `b`, in the direction `φ` around it, against the bone's own skin;
//! the hit (a triangle and barycentric coordinates) is the sensor, which then rides on the skin
//! through any pose by linear blend skinning. Sensor `k` has the same coordinate on every
//! character built with the same [`SensorSettings`], which is the dense correspondence the DMI
//! field compares. Sensors whose ray misses (or whose bone is unmapped) stay in place with
//! `valid = false` so indices line up across characters.
//!
//! Sensor order: bone (in `settings.bones` order), then `l`, then `φ`:
//! `index = bone_slot * l_count * phi_count + l_index * phi_count + phi_index`; then, when the
//! head carries sensors, its `crown` sensors (a departure from the paper: rays tilted towards
//! the top of the head, see [`SensorSettings::crown`]).

use super::settings::SensorSettings;
use crate::rig::{
    fk, skinning::blended_matrix, BoneMap, Character, Clip, ProfileBone, SkinnedMesh,
};
use glam::{Affine3A, Mat3, Vec3, Vec3A};
use obvhs::{aabb::Aabb, bvh2::Bvh2, ray::Ray, ray::RayHit, BvhBuildParams};
use rayon::prelude::*;
use std::time::Duration;

/// One sensor: a semantic coordinate and the spot of skin it names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensor {
    pub bone: ProfileBone,
    /// Position along the bone, `0..1` from the bone's joint to its far end.
    pub l: f32,
    /// Direction around the bone (radians): `n = cos φ · d_fwd + sin φ · d_other`.
    pub phi: f32,
    /// Tilt of the ray from that perpendicular towards the bone's far end (radians): 0 for
    /// ring sensors, up to π/2 (along the bone) for the head's crown.
    pub tilt: f32,
    /// Index of the hit mesh in the character's meshes.
    pub mesh: u32,
    /// Index of the hit triangle in that mesh.
    pub triangle: u32,
    /// Barycentric coordinates of the hit on the triangle's corners (sum 1, all ≥ 0).
    pub barycentric: Vec3,
    /// The ray the sensor was cast along (rest pose, world space).
    pub ray_origin: Vec3,
    pub ray_direction: Vec3,
    /// Hit point at rest (world space).
    pub rest_position: Vec3,
    /// Rest frame, columns `[tangent, bitangent, normal]`: orthonormal and right-handed. The
    /// normal faces outwards (the side the ray travels to), the tangent is the bone direction
    /// projected onto the tangent plane, `bitangent = normal × tangent`.
    pub rest_frame: Mat3,
    /// False when the ray missed or the bone is unmapped; every other field but the coordinate
    /// is then meaningless and the sensor is masked.
    pub valid: bool,
}

/// The sensors of one character.
#[derive(Clone, Debug)]
pub struct SensorSet {
    pub settings: SensorSettings,
    pub sensors: Vec<Sensor>,
}

/// Sensors carried through every frame of a clip. Flat arrays indexed
/// `frame * sensor_count + sensor`.
#[derive(Clone, Debug, Default)]
pub struct PosedSensors {
    pub sensor_count: usize,
    pub frame_count: usize,
    pub positions: Vec<Vec3>,
    /// Frames `[tangent, bitangent, normal]` (orthonormal) per frame and sensor.
    pub frames: Vec<Mat3>,
}

impl PosedSensors {
    pub fn positions_at(&self, frame: usize) -> &[Vec3] {
        &self.positions[frame * self.sensor_count..(frame + 1) * self.sensor_count]
    }

    pub fn frames_at(&self, frame: usize) -> &[Mat3] {
        &self.frames[frame * self.sensor_count..(frame + 1) * self.sensor_count]
    }
}

/// A hit of [`TriangleCaster::cast`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CastHit {
    /// Index into the caster's triangle list.
    pub index: usize,
    /// Distance along the (unit) direction.
    pub t: f32,
    /// Barycentric coordinates on the triangle's corners (sum 1, all ≥ 0).
    pub barycentric: Vec3,
}

/// Barycentric tolerance of the ray–triangle test: a ray through a shared vertex or edge
/// lands within it on at least one of the triangles that meet there.
const BARY_EPS: f32 = 1e-5;

/// Rays against a triangle soup through an `obvhs` BVH2, robust to rays through vertices and
/// edges: the triangle test accepts barycentrics down to `-1e-5` (then clamps them), the BVH
/// boxes are padded, and a ray that still misses is retried with four tiny deterministic
/// tilts (1e-4 rad) of its direction.
pub struct TriangleCaster {
    triangles: Vec<[Vec3; 3]>,
    bvh: Option<Bvh2>,
}

impl TriangleCaster {
    pub fn new(triangles: Vec<[Vec3; 3]>) -> Self {
        if triangles.is_empty() {
            return TriangleCaster {
                triangles,
                bvh: None,
            };
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for t in &triangles {
            for p in t {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        let pad = 1e-5 * (hi - lo).max_element().max(1e-3);
        let boxes: Vec<Aabb> = triangles
            .iter()
            .map(|t| {
                let a = t[0].min(t[1]).min(t[2]) - Vec3::splat(pad);
                let b = t[0].max(t[1]).max(t[2]) + Vec3::splat(pad);
                Aabb::new(Vec3A::from(a), Vec3A::from(b))
            })
            .collect();
        let bvh = obvhs::bvh2::builder::build_bvh2(
            &boxes,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        TriangleCaster {
            triangles,
            bvh: Some(bvh),
        }
    }

    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The nearest hit along `origin + t·dir`, `t ≥ 0` (`dir` need not be unit; `t` is then in
    /// units of `dir`'s length). Both faces count.
    pub fn cast(&self, origin: Vec3, dir: Vec3) -> Option<CastHit> {
        if let Some(h) = self.cast_once(origin, dir) {
            return Some(h);
        }
        // Retry with tiny tilts about two axes perpendicular to the ray.
        let d = dir.normalize_or_zero();
        if d == Vec3::ZERO {
            return None;
        }
        let (a, b) = d.any_orthonormal_pair();
        for (axis, angle) in [(a, 1e-4f32), (a, -1e-4), (b, 1e-4), (b, -1e-4)] {
            let tilted = glam::Quat::from_axis_angle(axis, angle) * dir;
            if let Some(h) = self.cast_once(origin, tilted) {
                return Some(h);
            }
        }
        None
    }

    fn cast_once(&self, origin: Vec3, dir: Vec3) -> Option<CastHit> {
        let bvh = self.bvh.as_ref()?;
        let ray = Ray::new_inf(Vec3A::from(origin), Vec3A::from(dir));
        let mut hit = RayHit::none();
        let tris = &self.triangles;
        let found = bvh.ray_traverse(ray, &mut hit, |ray, id| {
            let tri = &tris[bvh.primitive_indices[id] as usize];
            match intersect(origin, dir, tri) {
                Some((t, _)) if t <= ray.tmax => t,
                _ => f32::INFINITY,
            }
        });
        if !found {
            return None;
        }
        let index = bvh.primitive_indices[hit.primitive_id as usize] as usize;
        let (t, barycentric) = intersect(origin, dir, &tris[index])?;
        Some(CastHit {
            index,
            t,
            barycentric,
        })
    }
}

/// Möller–Trumbore with a barycentric tolerance; returns `t ≥ 0` and clamped barycentrics.
#[inline]
fn intersect(o: Vec3, d: Vec3, tri: &[Vec3; 3]) -> Option<(f32, Vec3)> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = d.cross(e2);
    let det = e1.dot(p);
    if !(det.abs() > 1e-20) {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - tri[0];
    let u = s.dot(p) * inv;
    if !(-BARY_EPS..=1.0 + BARY_EPS).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < -BARY_EPS || u + v > 1.0 + BARY_EPS {
        return None;
    }
    let t = e2.dot(q) * inv;
    if !(t >= 0.0) {
        return None;
    }
    let mut b = Vec3::new(1.0 - u - v, u, v).max(Vec3::ZERO);
    b /= b.x + b.y + b.z;
    Some((t, b))
}

/// The triangles of `bone_mesh(b)` for every bone: a triangle belongs to the bone that the
/// **majority** (at least two) of its corners' dominant joints map to (through
/// [`BoneMap::bone_per_joint`]); a triangle with three different bones belongs to its first
/// corner's. So every triangle of the skin belongs to exactly one bone: the bone meshes tile
/// the body without gaps at the seams (which "all three corners" would leave, letting rays
/// near a joint slip through) and without overlaps (which "any corner" would make, letting a
/// ray near a joint hit the neighbour's skin first).
///
/// Returns, per profile bone, the list of `(mesh, triangle)`.
pub fn bone_triangles(character: &Character, map: &BoneMap) -> Vec<Vec<(u32, u32)>> {
    let per_joint = map.bone_per_joint(&character.skeleton);
    let mut out = vec![Vec::new(); ProfileBone::COUNT];
    for (mi, mesh) in character.meshes.iter().enumerate() {
        if mesh.joints.len() != mesh.positions.len() {
            continue;
        }
        let bone_of = |v: u32| -> Option<ProfileBone> {
            per_joint
                .get(mesh.dominant_joint(v as usize))
                .copied()
                .flatten()
        };
        for (ti, tri) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = tri.map(bone_of);
            let bone = if a == b || a == c {
                a
            } else if b == c {
                b
            } else {
                a
            };
            if let Some(bone) = bone {
                out[bone.index()].push((mi as u32, ti as u32));
            }
        }
    }
    out
}

/// The corner positions of `(mesh, triangle)` entries.
fn corners_of(character: &Character, list: &[(u32, u32)]) -> Vec<[Vec3; 3]> {
    list.iter()
        .map(|&(m, t)| {
            let mesh = &character.meshes[m as usize];
            mesh.triangles[t as usize].map(|v| mesh.positions[v as usize])
        })
        .collect()
}

/// The bones whose skin a sensor of `bone` may land on when its ray misses the bone's own
/// skin: the bone and its profile parent and children. Seams do not follow the skeleton
/// (on the MakeHuman adult the front of the groin is the thighs' skin, the sides of the upper
/// chest are the shoulders', the top of the neck is the jaw's), so a ray from the axis can
/// leave the body through a neighbour's skin; the sensor then rides on that spot, which is
/// still the spot the coordinate names. The rule is the same on every character, so the
/// correspondence holds; rays that leave through unrelated skin (an arm seen from the
/// torso) stay invalid.
pub fn neighbourhood(bone: ProfileBone) -> Vec<ProfileBone> {
    let mut out = vec![bone];
    out.extend(bone.parent());
    out.extend(
        ProfileBone::ALL
            .iter()
            .copied()
            .filter(|b| b.parent() == Some(bone)),
    );
    out
}

/// Bind-pose world position of joint `j` (meshes are stored at the bind pose).
fn bind_position(character: &Character, j: usize) -> Vec3 {
    character.skeleton.inverse_bind[j]
        .inverse()
        .translation
        .into()
}

/// The next mapped profile bone down `bone`'s chain (its child, or the child's child when the
/// child is unmapped, …).
fn mapped_child(map: &BoneMap, bone: ProfileBone) -> Option<usize> {
    let mut c = bone.child();
    while let Some(b) = c {
        if let Some(j) = map.get(b) {
            return Some(j);
        }
        c = b.child();
    }
    None
}

/// The nearest mapped profile ancestor's joint.
fn mapped_parent(map: &BoneMap, bone: ProfileBone) -> Option<usize> {
    let mut c = bone.parent();
    while let Some(b) = c {
        if let Some(j) = map.get(b) {
            return Some(j);
        }
        c = b.parent();
    }
    None
}

/// Whether a bone's rays use the up axis instead of the facing as `d_fwd`. The feet run
/// forwards, nearly parallel to the facing; choosing by bone (not only by the angle) keeps
/// the choice the same on every character, so the coordinate means the same spot. Any other
/// bone falls back to up only when degenerate (`|d_bone · facing| > 0.9`).
fn uses_up_reference(bone: ProfileBone) -> bool {
    matches!(
        bone,
        ProfileBone::LeftFoot
            | ProfileBone::RightFoot
            | ProfileBone::LeftToe
            | ProfileBone::RightToe
    )
}

/// The axis of one bone at rest: start, far end, and the ray basis.
#[derive(Clone, Copy, Debug)]
pub struct BoneAxis {
    pub start: Vec3,
    pub end: Vec3,
    pub d_bone: Vec3,
    pub d_fwd: Vec3,
    pub d_other: Vec3,
}

impl BoneAxis {
    /// The ray of coordinate `(l, φ)`.
    pub fn ray(&self, l: f32, phi: f32) -> (Vec3, Vec3) {
        self.tilted_ray(l, phi, 0.0)
    }

    /// The ray of coordinate `(l, φ)` tilted by `tilt` (radians) towards the far end.
    pub fn tilted_ray(&self, l: f32, phi: f32, tilt: f32) -> (Vec3, Vec3) {
        let o = self.start.lerp(self.end, l);
        let n = phi.cos() * self.d_fwd + phi.sin() * self.d_other;
        (o, (tilt.cos() * n + tilt.sin() * self.d_bone).normalize())
    }
}

/// Tilt (radians) of the crown's ring of rays from the head's axis' perpendicular.
const CROWN_RING_TILT_DEG: f32 = 40.0;

/// The axis of `bone` on `character` at rest, or `None` when the bone is unmapped or has no
/// length. `bone_vertices` are the bind positions of the bone's own vertices, for end bones
/// (head, hands; any bone whose profile child is unmapped): their far end is the extent of
/// their vertices along the direction from the joint to the vertices' centroid.
///
/// METHOD.md §3.1 measures that extent along the parent bone's direction; Tangent uses the
/// centroid direction instead because wrists are often bent at rest: on the MakeHuman adult
/// the hand turns away from the forearm line enough that rays at `l ≥ 0.6` along the
/// forearm direction leave the hand entirely. The centroid falls back to the parent's
/// direction where the bone has no vertices.
pub fn bone_axis(
    character: &Character,
    map: &BoneMap,
    bone: ProfileBone,
    facing: Vec3,
    bone_vertices: &[Vec3],
) -> Option<BoneAxis> {
    let j = map.get(bone)?;
    let start = bind_position(character, j);
    let end = match mapped_child(map, bone) {
        Some(c) => bind_position(character, c),
        None => {
            // End bone: run towards the centroid of the bone's own vertices (the parent
            // bone's direction where there are none) and reach the farthest of them.
            let parent_dir = mapped_parent(map, bone)
                .map(|p| (start - bind_position(character, p)).normalize_or_zero())
                .unwrap_or(Vec3::ZERO);
            let centroid_dir = if bone_vertices.is_empty() {
                Vec3::ZERO
            } else {
                (bone_vertices.iter().sum::<Vec3>() / bone_vertices.len() as f32 - start)
                    .normalize_or_zero()
            };
            let dir = if centroid_dir != Vec3::ZERO {
                centroid_dir
            } else {
                parent_dir
            };
            if dir == Vec3::ZERO {
                return None;
            }
            let reach = bone_vertices
                .iter()
                .map(|v| (*v - start).dot(dir))
                .fold(0.0f32, f32::max);
            start + dir * reach
        }
    };
    let d_bone = (end - start).normalize_or_zero();
    if !((end - start).length() > 1e-6) {
        return None;
    }
    let up = Vec3::Y;
    let reference = if uses_up_reference(bone) || d_bone.dot(facing).abs() > 0.9 {
        up
    } else {
        facing
    };
    let mut d_fwd = (reference - d_bone * reference.dot(d_bone)).normalize_or_zero();
    if d_fwd == Vec3::ZERO {
        // A vertical foot: fall back to the facing.
        d_fwd = (facing - d_bone * facing.dot(d_bone)).normalize_or_zero();
    }
    if d_fwd == Vec3::ZERO {
        d_fwd = d_bone.any_orthonormal_vector();
    }
    let d_other = d_fwd.cross(d_bone);
    Some(BoneAxis {
        start,
        end,
        d_bone,
        d_fwd,
        d_other,
    })
}

/// An orthonormal right-handed frame `[tangent, bitangent, normal]` from a normal and a
/// direction to follow in the tangent plane (`fallback` where `along` is parallel to it).
fn frame_from(normal: Vec3, along: Vec3, fallback: Vec3) -> Mat3 {
    let n = normal.normalize();
    let mut t = (along - n * along.dot(n)).normalize_or_zero();
    if t == Vec3::ZERO {
        t = (fallback - n * fallback.dot(n)).normalize_or_zero();
    }
    if t == Vec3::ZERO {
        t = n.any_orthonormal_vector();
    }
    let b = n.cross(t);
    Mat3::from_cols(t, b, n)
}

impl SensorSet {
    /// Cast every sensor of `settings` on `character` (rest pose) with bone map `map`.
    pub fn build(character: &Character, map: &BoneMap, settings: &SensorSettings) -> SensorSet {
        let facing = map.facing(&character.skeleton);
        let tri_lists = bone_triangles(character, map);
        let per_bone = settings.per_bone();
        let lc = settings.l_count.max(1);
        let pc = settings.phi_count.max(1);

        let per_bone_sensors: Vec<Vec<Sensor>> = settings
            .bones
            .par_iter()
            .map(|&bone| {
                let list = &tri_lists[bone.index()];
                let tris = corners_of(character, list);
                let mut verts: Vec<Vec3> = tris.iter().flatten().copied().collect();
                verts.dedup();
                let axis = bone_axis(character, map, bone, facing, &verts);
                let caster = TriangleCaster::new(tris);
                let mut out = Vec::with_capacity(per_bone);
                for li in 0..lc {
                    let l = (li as f32 + 0.5) / lc as f32;
                    for pi in 0..pc {
                        let phi = std::f32::consts::TAU * pi as f32 / pc as f32;
                        out.push(cast_sensor(
                            character, &caster, list, axis, bone, l, phi, 0.0,
                        ));
                    }
                }
                if bone == ProfileBone::Head {
                    for (phi, tilt) in crown(settings.crown) {
                        out.push(cast_sensor(
                            character, &caster, list, axis, bone, 0.5, phi, tilt,
                        ));
                    }
                }
                if out.iter().any(|s| !s.valid) && axis.is_some() {
                    // Second chance against the bone's neighbourhood (see `neighbourhood`).
                    let near_list: Vec<(u32, u32)> = neighbourhood(bone)
                        .into_iter()
                        .flat_map(|b| tri_lists[b.index()].iter().copied())
                        .collect();
                    let near = TriangleCaster::new(corners_of(character, &near_list));
                    for s in out.iter_mut().filter(|s| !s.valid) {
                        *s = cast_sensor(
                            character, &near, &near_list, axis, bone, s.l, s.phi, s.tilt,
                        );
                    }
                }
                out
            })
            .collect();
        // Ring sensors bone by bone, then the head's crown (kept apart so that ring indices
        // follow the documented layout).
        let mut ring = Vec::with_capacity(settings.bones.len() * per_bone);
        let mut crowns = Vec::new();
        for bone_sensors in per_bone_sensors {
            let (r, c) = bone_sensors.split_at(per_bone.min(bone_sensors.len()));
            ring.extend_from_slice(r);
            crowns.extend_from_slice(c);
        }
        ring.extend(crowns);
        SensorSet {
            settings: settings.clone(),
            sensors: ring,
        }
    }

    pub fn len(&self) -> usize {
        self.sensors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sensors.is_empty()
    }

    pub fn valid_mask(&self) -> Vec<bool> {
        self.sensors.iter().map(|s| s.valid).collect()
    }

    pub fn valid_count(&self) -> usize {
        self.sensors.iter().filter(|s| s.valid).count()
    }

    /// Index of the sensor with coordinate (`bone`, `l_index`, `phi_index`), if the bone is in
    /// the settings.
    pub fn index_of(&self, bone: ProfileBone, l_index: u32, phi_index: u32) -> Option<usize> {
        let slot = self.settings.bones.iter().position(|b| *b == bone)?;
        let pc = self.settings.phi_count.max(1);
        Some(slot * self.settings.per_bone() + (l_index * pc + phi_index) as usize)
    }

    /// Share of valid sensors per bone (in settings order); the head's counts its crown.
    pub fn valid_share_per_bone(&self) -> Vec<(ProfileBone, f32)> {
        let n = self.settings.per_bone().max(1);
        let rings = (self.settings.bones.len() * n).min(self.sensors.len());
        let crown = &self.sensors[rings..];
        self.settings
            .bones
            .iter()
            .enumerate()
            .map(|(slot, b)| {
                let ring = &self.sensors[(slot * n).min(rings)..((slot + 1) * n).min(rings)];
                let own: Vec<&Sensor> = ring
                    .iter()
                    .chain(crown.iter().filter(|s| s.bone == *b))
                    .collect();
                let ok = own.iter().filter(|s| s.valid).count();
                (*b, ok as f32 / own.len().max(1) as f32)
            })
            .collect()
    }

    /// Sensor positions and frames under skinning matrices `skin` (`global · inverse_bind`,
    /// e.g. from [`fk::skin_matrices_into`]) of the meshes the sensors were cast on. The
    /// position is the barycentric blend of the three corners skinned by linear blend
    /// skinning; the frame is the rest frame carried by the barycentric blend of the corners'
    /// blended matrices, re-orthonormalised keeping the normal. Invalid sensors get the zero
    /// position and the identity frame. No allocation; `positions` and `frames` hold
    /// `self.len()` entries.
    pub fn posed_into(
        &self,
        meshes: &[SkinnedMesh],
        skin: &[Affine3A],
        positions: &mut [Vec3],
        frames: &mut [Mat3],
    ) {
        for (k, s) in self.sensors.iter().enumerate() {
            if !s.valid {
                positions[k] = Vec3::ZERO;
                frames[k] = Mat3::IDENTITY;
                continue;
            }
            let mesh = &meshes[s.mesh as usize];
            let tri = mesh.triangles[s.triangle as usize];
            let b = s.barycentric.to_array();
            let mut p = Vec3A::ZERO;
            let mut m3 = glam::Mat3A::ZERO;
            for c in 0..3 {
                let v = tri[c] as usize;
                let m = blended_matrix(mesh, skin, v);
                p += m.transform_point3a(Vec3A::from(mesh.positions[v])) * b[c];
                m3 += m.matrix3 * b[c];
            }
            positions[k] = p.into();
            let r = s.rest_frame;
            let n = Vec3::from(m3 * Vec3A::from(r.z_axis));
            let t = Vec3::from(m3 * Vec3A::from(r.x_axis));
            let b_axis = Vec3::from(m3 * Vec3A::from(r.y_axis));
            frames[k] = frame_from(n, t, b_axis.cross(n));
        }
    }

    /// Positions and frames of every sensor at every frame of `clip` (played on `character`,
    /// the character the sensors were built on), frames in parallel.
    pub fn posed_clip(&self, character: &Character, clip: &Clip) -> PosedSensors {
        let s = self.len();
        let f = clip.frame_count();
        let nj = character.skeleton.len();
        let mut positions = vec![Vec3::ZERO; s * f];
        let mut frames = vec![Mat3::IDENTITY; s * f];
        if s > 0 {
            positions
                .par_chunks_mut(s)
                .zip(frames.par_chunks_mut(s))
                .enumerate()
                .for_each_init(
                    || (vec![Affine3A::IDENTITY; nj], vec![Affine3A::IDENTITY; nj]),
                    |(global, skin), (frame, (pos, frm))| {
                        fk::global_pose_into(
                            &character.skeleton,
                            clip.rotations_at(frame),
                            clip.translations_at(frame),
                            global,
                        );
                        fk::skin_matrices_into(&character.skeleton, global, skin);
                        self.posed_into(&character.meshes, skin, pos, frm);
                    },
                );
        }
        PosedSensors {
            sensor_count: s,
            frame_count: f,
            positions,
            frames,
        }
    }
}

/// The crown's coordinates `(φ, tilt)`: one along the axis, the rest in a ring.
fn crown(count: u32) -> Vec<(f32, f32)> {
    let ring = count.saturating_sub(1);
    let mut out = Vec::with_capacity(count as usize);
    if count > 0 {
        out.push((0.0, std::f32::consts::FRAC_PI_2));
    }
    for k in 0..ring {
        let phi = std::f32::consts::TAU * k as f32 / ring as f32;
        out.push((phi, CROWN_RING_TILT_DEG.to_radians()));
    }
    out
}

/// Cast one sensor; an invalid one keeps its coordinate.
#[allow(clippy::too_many_arguments)]
fn cast_sensor(
    character: &Character,
    caster: &TriangleCaster,
    list: &[(u32, u32)],
    axis: Option<BoneAxis>,
    bone: ProfileBone,
    l: f32,
    phi: f32,
    tilt: f32,
) -> Sensor {
    let mut s = Sensor {
        bone,
        l,
        phi,
        tilt,
        mesh: 0,
        triangle: 0,
        barycentric: Vec3::ZERO,
        ray_origin: Vec3::ZERO,
        ray_direction: Vec3::ZERO,
        rest_position: Vec3::ZERO,
        rest_frame: Mat3::IDENTITY,
        valid: false,
    };
    let Some(axis) = axis else { return s };
    let (o, dir) = axis.tilted_ray(l, phi, tilt);
    s.ray_origin = o;
    s.ray_direction = dir;
    let Some(hit) = caster.cast(o, dir) else {
        return s;
    };
    let (mi, ti) = list[hit.index];
    let mesh = &character.meshes[mi as usize];
    let tri = mesh.triangles[ti as usize];
    let corners = tri.map(|v| mesh.positions[v as usize]);
    let b = hit.barycentric;
    let face = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    let smooth = if mesh.normals.len() == mesh.positions.len() {
        (mesh.normals[tri[0] as usize] * b.x
            + mesh.normals[tri[1] as usize] * b.y
            + mesh.normals[tri[2] as usize] * b.z)
            .normalize_or_zero()
    } else {
        Vec3::ZERO
    };
    // The interpolated vertex normal where the file has sound normals, else the face normal;
    // either way turned to face the side the ray travels to (outwards).
    let mut normal = if smooth != Vec3::ZERO && smooth.dot(face.normalize_or_zero()).abs() > 0.1 {
        smooth
    } else {
        face.normalize_or_zero()
    };
    if normal == Vec3::ZERO {
        normal = dir;
    }
    if normal.dot(dir) < 0.0 {
        normal = -normal;
    }
    s.mesh = mi;
    s.triangle = ti;
    s.barycentric = b;
    s.rest_position = corners[0] * b.x + corners[1] * b.y + corners[2] * b.z;
    s.rest_frame = frame_from(normal, axis.d_bone, axis.d_fwd);
    s.valid = true;
    s
}
