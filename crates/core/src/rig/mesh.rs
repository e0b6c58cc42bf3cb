//! Skinned triangle meshes and their materials.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// Most joint influences a vertex keeps.
pub const MAX_INFLUENCES: usize = 8;

/// A triangle mesh bound to a skeleton. Positions and normals are in world space at the bind
/// (rest) pose, metres, Y up; skinning maps them with `global_pose · inverse_bind`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SkinnedMesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Texture coordinates (TEXCOORD_0), when the file has them.
    pub uvs: Option<Vec<Vec2>>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Up to 8 joint indices per vertex (into the character's skeleton); unused slots are 0
    /// with weight 0.
    pub joints: Vec<[u16; MAX_INFLUENCES]>,
    /// Weights matching `joints`, sorted descending, summing to 1.
    pub weights: Vec<[f32; MAX_INFLUENCES]>,
    /// Index into the character's materials.
    pub material: Option<usize>,
}

impl SkinnedMesh {
    /// The joint with the largest weight on vertex `v`.
    pub fn dominant_joint(&self, v: usize) -> usize {
        self.joints[v][0] as usize
    }

    /// Sort each vertex's influences by weight, keep the 8 largest, and normalise them.
    /// Vertices with no weight at all are bound to `fallback_joint`.
    pub fn normalize_influences(
        raw: &[(u16, f32)],
        fallback_joint: u16,
    ) -> ([u16; MAX_INFLUENCES], [f32; MAX_INFLUENCES]) {
        let mut list: Vec<(u16, f32)> = Vec::with_capacity(raw.len());
        for &(j, w) in raw {
            if !(w > 0.0) {
                continue;
            }
            match list.iter_mut().find(|(jj, _)| *jj == j) {
                Some(e) => e.1 += w,
                None => list.push((j, w)),
            }
        }
        list.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        list.truncate(MAX_INFLUENCES);
        let mut joints = [0u16; MAX_INFLUENCES];
        let mut weights = [0f32; MAX_INFLUENCES];
        let total: f32 = list.iter().map(|e| e.1).sum();
        if list.is_empty() || !(total > 0.0) {
            joints[0] = fallback_joint;
            weights[0] = 1.0;
            return (joints, weights);
        }
        for (k, (j, w)) in list.iter().enumerate() {
            joints[k] = *j;
            weights[k] = *w / total;
        }
        (joints, weights)
    }
}

/// The parts of a glTF PBR material Tangent keeps through import and export.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Material {
    pub name: Option<String>,
    pub base_color: [f32; 4],
    pub metallic: f32,
    pub roughness: f32,
    pub emissive: [f32; 3],
    pub double_sided: bool,
    /// Encoded image (PNG or JPEG bytes) for the base colour, with its MIME type.
    pub base_color_texture: Option<TextureImage>,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: None,
            base_color: [0.8, 0.8, 0.8, 1.0],
            metallic: 0.0,
            roughness: 0.8,
            emissive: [0.0; 3],
            double_sided: false,
            base_color_texture: None,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TextureImage {
    pub mime_type: String,
    pub bytes: Vec<u8>,
}
