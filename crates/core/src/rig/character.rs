//! A character: a skeleton with the meshes it drives.

use super::{mesh::Material, mesh::SkinnedMesh, skeleton::Skeleton};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// A skinned body. Metres, Y up; its meshes are bound at the skeleton's rest pose.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Character {
    pub name: String,
    pub skeleton: Skeleton,
    pub meshes: Vec<SkinnedMesh>,
    pub materials: Vec<Material>,
}

impl Character {
    /// Axis-aligned bounds of the rest mesh (or of the joints when there is no mesh).
    pub fn rest_bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut any = false;
        for m in &self.meshes {
            for p in &m.positions {
                lo = lo.min(*p);
                hi = hi.max(*p);
                any = true;
            }
        }
        if !any {
            for j in 0..self.skeleton.len() {
                let p = self.skeleton.rest_position(j);
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }

    /// Standing height at rest (metres): the vertical extent of the mesh.
    pub fn height(&self) -> f32 {
        let (lo, hi) = self.rest_bounds();
        (hi.y - lo.y).max(0.0)
    }

    pub fn vertex_count(&self) -> usize {
        self.meshes.iter().map(|m| m.positions.len()).sum()
    }

    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }
}
