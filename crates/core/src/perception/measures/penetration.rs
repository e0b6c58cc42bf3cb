//! Penetration % (METHOD.md §6): the share of arm and hand vertices that lie inside the rest of
//! the body, per frame, averaged over the clip.
//!
//! # Definitions
//! - **Parts** come from each vertex's dominant joint (its largest skin weight) and the profile
//!   bone of that joint's nearest mapped ancestor ([`BoneMap::bone_per_joint`]). The **arm** of a
//!   side is its upper arm, forearm and hand (fingers and twist joints follow through the bone
//!   map). The shoulder (clavicle) belongs to the torso: its skin is the body the arm presses on.
//! - A triangle is **of an arm** when any of its corners is; "the rest of the body" for the left
//!   arm is every triangle not of the left arm: torso, head, legs *and the right arm* (a hand in
//!   the other forearm penetrates too).
//! - **Inside** means the generalized winding number of the rest-of-body triangles, on the
//!   skinned (deformed) mesh of that frame, is at least `threshold` (0.5) in absolute value (the
//!   absolute value makes a mesh wound inside out count the same). See [`super::inside`] for why
//!   the winding number and how it is made fast.
//! - **The cut.** Taking the arm away leaves a hole at the shoulder, and near it the winding
//!   number is fractional, not a reliable in/out answer. Arm vertices within `cut_margin`
//!   (4 cm by default, measured at rest) of the cut — the arm vertices that share a triangle with
//!   a vertex outside the arm — are not tested: they count in neither the numerator nor the
//!   denominator. On the MakeHuman bodies this skips the top of the upper arm (about 5% of the
//!   arm vertices); everything from mid upper arm to the fingertips is measured.
//! - Per frame: `100 · inside / tested` over both arms together; the clip figure is the mean of
//!   the frames.
//!
//! Meshes without skin weights stay at their bind positions; their triangles are body, their
//! vertices are never tested.

use super::inside::WindingTree;
use crate::rig::{fk, skinning, BoneMap, Character, Clip, ProfileBone};
use glam::{Affine3A, Vec3};
use rayon::prelude::*;

/// How penetration is measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PenetrationSettings {
    /// Arm vertices closer than this (metres, at rest) to the cut where the arm meets the
    /// shoulder are not tested.
    pub cut_margin: f32,
    /// A vertex is inside when `|winding number| >= threshold`.
    pub threshold: f32,
    /// Far-field distance of the winding-number tree, in node radii (accuracy against speed).
    pub beta: f32,
}

impl Default for PenetrationSettings {
    fn default() -> Self {
        PenetrationSettings {
            cut_margin: 0.04,
            threshold: 0.5,
            beta: 2.0,
        }
    }
}

/// Penetration of one clip.
#[derive(Clone, Debug, PartialEq)]
pub struct PenetrationResult {
    /// Per frame, the percentage (0..100) of tested arm vertices inside the rest of the body.
    pub per_frame_pct: Vec<f32>,
    /// Mean of `per_frame_pct` (0 for an empty clip).
    pub clip_pct: f32,
    /// Arm vertices tested per frame (both sides).
    pub tested_vertices: usize,
    /// Arm vertices skipped for being within `cut_margin` of the cut.
    pub skipped_near_cut: usize,
}

/// The parts of a character for the penetration measure, computed once from the rest pose.
/// Vertex indices are *flat*: all meshes' vertices one after another, in mesh order.
#[derive(Clone, Debug)]
pub struct ArmParts {
    settings: PenetrationSettings,
    /// Start of each mesh's vertices in the flat numbering; one more entry than meshes.
    mesh_offsets: Vec<usize>,
    /// Whether each mesh is skinned to the skeleton (else it stays at its bind positions).
    skinned: Vec<bool>,
    /// Tested vertices of the left (0) and right (1) arm.
    tested: [Vec<u32>; 2],
    skipped: usize,
    /// Triangles of neither arm, of the left arm, of the right arm (flat vertex indices).
    core_tris: Vec<[u32; 3]>,
    arm_tris: [Vec<[u32; 3]>; 2],
    /// Winding-number trees over those three triangle sets, built at rest (refitted per frame).
    trees: [WindingTree; 3],
}

/// The arm (0 left, 1 right) a profile bone belongs to, if any.
fn arm_of(bone: Option<ProfileBone>) -> Option<usize> {
    use ProfileBone::*;
    match bone? {
        LeftUpperArm | LeftForearm | LeftHand => Some(0),
        RightUpperArm | RightForearm | RightHand => Some(1),
        _ => None,
    }
}

impl ArmParts {
    pub fn new(character: &Character, map: &BoneMap, settings: &PenetrationSettings) -> ArmParts {
        let n_joints = character.skeleton.len();
        let bone_of = map.bone_per_joint(&character.skeleton);
        let mut mesh_offsets = vec![0usize];
        let mut skinned = Vec::new();
        let mut side: Vec<Option<usize>> = Vec::new();
        let mut rest: Vec<Vec3> = Vec::new();
        for m in &character.meshes {
            let nv = m.positions.len();
            let sk = m.joints.len() == nv
                && m.weights.len() == nv
                && m.joints
                    .iter()
                    .all(|js| js.iter().all(|&j| (j as usize) < n_joints));
            skinned.push(sk);
            for v in 0..nv {
                side.push(if sk {
                    arm_of(bone_of[m.dominant_joint(v)])
                } else {
                    None
                });
            }
            rest.extend_from_slice(&m.positions);
            mesh_offsets.push(mesh_offsets.last().unwrap() + nv);
        }
        // Triangles, and the cut: arm vertices sharing a triangle with a vertex off that arm.
        let mut core_tris = Vec::new();
        let mut arm_tris: [Vec<[u32; 3]>; 2] = [Vec::new(), Vec::new()];
        let mut at_cut = vec![false; side.len()];
        for (mi, m) in character.meshes.iter().enumerate() {
            let off = mesh_offsets[mi] as u32;
            for t in &m.triangles {
                if t.iter().any(|&i| i as usize >= m.positions.len()) {
                    continue;
                }
                let f = t.map(|i| i + off);
                let s = f.map(|i| side[i as usize]);
                for k in 0..3 {
                    if let Some(a) = s[k] {
                        if s.iter().any(|o| *o != Some(a)) {
                            at_cut[f[k] as usize] = true;
                        }
                    }
                }
                match (s.contains(&Some(0)), s.contains(&Some(1))) {
                    (true, _) => arm_tris[0].push(f),
                    (false, true) => arm_tris[1].push(f),
                    (false, false) => core_tris.push(f),
                }
            }
        }
        let margin2 = settings.cut_margin * settings.cut_margin;
        let mut tested: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
        let mut skipped = 0;
        for a in 0..2 {
            let cut: Vec<Vec3> = (0..side.len())
                .filter(|&v| side[v] == Some(a) && at_cut[v])
                .map(|v| rest[v])
                .collect();
            for v in 0..side.len() {
                if side[v] != Some(a) {
                    continue;
                }
                let near = cut.iter().any(|c| c.distance_squared(rest[v]) < margin2);
                if near {
                    skipped += 1;
                } else {
                    tested[a].push(v as u32);
                }
            }
        }
        let beta = settings.beta;
        let trees = [
            WindingTree::build(&rest, &core_tris, beta),
            WindingTree::build(&rest, &arm_tris[0], beta),
            WindingTree::build(&rest, &arm_tris[1], beta),
        ];
        ArmParts {
            trees,
            settings: *settings,
            mesh_offsets,
            skinned,
            tested,
            skipped,
            core_tris,
            arm_tris,
        }
    }

    /// Arm vertices tested per frame (both sides).
    pub fn tested_count(&self) -> usize {
        self.tested[0].len() + self.tested[1].len()
    }

    /// Arm vertices skipped near the cut.
    pub fn skipped_count(&self) -> usize {
        self.skipped
    }

    /// Skinned positions of every vertex (flat numbering) at `global_pose`.
    pub fn skinned_positions(&self, character: &Character, global_pose: &[Affine3A]) -> Vec<Vec3> {
        let mut skin = vec![Affine3A::IDENTITY; character.skeleton.len()];
        fk::skin_matrices_into(&character.skeleton, global_pose, &mut skin);
        let mut out = vec![Vec3::ZERO; *self.mesh_offsets.last().unwrap()];
        for (mi, m) in character.meshes.iter().enumerate() {
            let dst = &mut out[self.mesh_offsets[mi]..self.mesh_offsets[mi + 1]];
            if self.skinned[mi] {
                skinning::skin_positions_into(m, &skin, dst);
            } else {
                dst.copy_from_slice(&m.positions);
            }
        }
        out
    }

    /// For the tested vertices of each arm (in `tested` order), whether each is inside the rest
    /// of the body at skinned positions `pos` (flat numbering).
    fn inside_flags(&self, pos: &[Vec3], trees: &mut [WindingTree; 3]) -> [Vec<bool>; 2] {
        trees[0].refit(pos, &self.core_tris);
        trees[1].refit(pos, &self.arm_tris[0]);
        trees[2].refit(pos, &self.arm_tris[1]);
        let (core, arms) = (&trees[0], [&trees[1], &trees[2]]);
        let th = self.settings.threshold;
        let flags = |a: usize| -> Vec<bool> {
            let other = &arms[1 - a];
            self.tested[a]
                .iter()
                .map(|&v| {
                    let p = pos[v as usize];
                    let w = core.winding_number(p) + other.winding_number(p);
                    w.abs() >= th
                })
                .collect()
        };
        [flags(0), flags(1)]
    }

    /// Percentage (0..100) of tested arm vertices inside the rest of the body at `global_pose`.
    pub fn frame_pct(&self, character: &Character, global_pose: &[Affine3A]) -> f32 {
        self.frame_pct_with(character, global_pose, &mut self.trees.clone())
    }

    fn frame_pct_with(
        &self,
        character: &Character,
        global_pose: &[Affine3A],
        trees: &mut [WindingTree; 3],
    ) -> f32 {
        let n = self.tested_count();
        if n == 0 {
            return 0.0;
        }
        let pos = self.skinned_positions(character, global_pose);
        let f = self.inside_flags(&pos, trees);
        let inside = f.iter().flatten().filter(|b| **b).count();
        100.0 * inside as f32 / n as f32
    }

    /// Per mesh, per vertex: whether it is a tested arm vertex inside the rest of the body at
    /// `global_pose` (the editor draws these red).
    pub fn penetrating_vertices(
        &self,
        character: &Character,
        global_pose: &[Affine3A],
    ) -> Vec<Vec<bool>> {
        let pos = self.skinned_positions(character, global_pose);
        let f = self.inside_flags(&pos, &mut self.trees.clone());
        let mut flat = vec![false; pos.len()];
        for a in 0..2 {
            for (&v, &b) in self.tested[a].iter().zip(&f[a]) {
                flat[v as usize] = b;
            }
        }
        self.mesh_offsets
            .windows(2)
            .map(|w| flat[w[0]..w[1]].to_vec())
            .collect()
    }

    /// Penetration of every frame of `clip` (in parallel over frames).
    pub fn clip(&self, character: &Character, clip: &Clip) -> PenetrationResult {
        let all: Vec<usize> = (0..clip.frame_count()).collect();
        let per_frame_pct = self.frames_pct(character, clip, &all);
        let clip_pct = if per_frame_pct.is_empty() {
            0.0
        } else {
            per_frame_pct.iter().sum::<f32>() / per_frame_pct.len() as f32
        };
        PenetrationResult {
            per_frame_pct,
            clip_pct,
            tested_vertices: self.tested_count(),
            skipped_near_cut: self.skipped,
        }
    }

    /// Penetration % of the listed frames of `clip` (in parallel), in the order given.
    pub fn frames_pct(&self, character: &Character, clip: &Clip, frames: &[usize]) -> Vec<f32> {
        let sk = &character.skeleton;
        frames
            .par_iter()
            .map_init(
                || (vec![Affine3A::IDENTITY; sk.len()], self.trees.clone()),
                |(g, trees), &f| {
                    fk::global_pose_into(sk, clip.rotations_at(f), clip.translations_at(f), g);
                    self.frame_pct_with(character, g, trees)
                },
            )
            .collect()
    }
}

/// Penetration % of `clip` worn by `character` (METHOD.md §6).
pub fn penetration(
    character: &Character,
    map: &BoneMap,
    clip: &Clip,
    settings: &PenetrationSettings,
) -> PenetrationResult {
    ArmParts::new(character, map, settings).clip(character, clip)
}

/// Per mesh, per vertex: the arm vertices inside the rest of the body at `global_pose` (one
/// frame). Build an [`ArmParts`] once instead when asking for many frames.
pub fn penetrating_vertices(
    character: &Character,
    map: &BoneMap,
    global_pose: &[Affine3A],
    settings: &PenetrationSettings,
) -> Vec<Vec<bool>> {
    ArmParts::new(character, map, settings).penetrating_vertices(character, global_pose)
}
