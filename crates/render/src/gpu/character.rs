//! A character's GPU buffers: static skinned vertices and triangles per mesh, plus the skinning
//! matrices and per-vertex colours that change per frame.

use super::{GpuContext, SceneRenderer};
use bytemuck::{Pod, Zeroable};
use glam::{Affine3A, Mat4, Vec3};
use tangent_core::rig::mesh::MAX_INFLUENCES;
use tangent_core::rig::{fk, Character};
use wgpu::util::DeviceExt;

/// One vertex as the mesh pipeline reads it (72 bytes).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct SkinVertex {
    /// World space at the bind pose (metres).
    pub position: [f32; 3],
    /// World space at the bind pose, unit length.
    pub normal: [f32; 3],
    /// Joint indices into the skeleton (two `Uint16x4` attributes).
    pub joints: [u16; MAX_INFLUENCES],
    /// Weights matching `joints`, summing to 1.
    pub weights: [f32; MAX_INFLUENCES],
}

impl SkinVertex {
    pub(crate) const ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Uint16x4, 3 => Uint16x4,
        4 => Float32x4, 5 => Float32x4
    ];
}

/// One mesh's buffers.
pub(crate) struct MeshGpu {
    pub vertices: wgpu::Buffer,
    /// Per-vertex RGBA8 (sRGB), one `[u8; 4]` per vertex.
    pub colors: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub vertex_count: u32,
    /// Indices to draw (three per triangle whose vertices are all in range).
    pub index_count: u32,
    /// The material's base colour, linear RGBA (light grey without a material).
    pub base_color: [f32; 4],
    /// Whether every vertex has weights and joints in range; otherwise the mesh stays at its
    /// bind positions.
    pub skinned: bool,
}

/// A character's static GPU buffers and its per-frame skinning matrices and colours.
pub struct CharacterGpu {
    pub(crate) meshes: Vec<MeshGpu>,
    /// Skinning matrices (bind-pose world to posed world), one column-major `mat4` per joint.
    pub(crate) skin: wgpu::Buffer,
    pub(crate) skin_bind: wgpu::BindGroup,
    joint_count: usize,
    vertex_count: usize,
    /// Scratch for [`CharacterGpu::set_pose`], so a frame allocates nothing.
    skin_affine: Vec<Affine3A>,
    skin_upload: Vec<[f32; 16]>,
}

/// Base colour of a mesh without a material (linear).
const DEFAULT_BASE_COLOR: [f32; 4] = [0.7, 0.7, 0.7, 1.0];

impl CharacterGpu {
    /// Upload `character`'s meshes; the pose starts at rest (identity skinning) and every
    /// vertex colour white.
    pub fn new(ctx: &GpuContext, renderer: &SceneRenderer, character: &Character) -> CharacterGpu {
        let joint_count = character.skeleton.len();
        let meshes = character
            .meshes
            .iter()
            .map(|m| {
                let nv = m.positions.len();
                let skinned = m.joints.len() == nv
                    && m.weights.len() == nv
                    && m.joints
                        .iter()
                        .all(|js| js.iter().all(|&j| (j as usize) < joint_count));
                let vertices: Vec<SkinVertex> = (0..nv)
                    .map(|v| SkinVertex {
                        position: m.positions[v].into(),
                        normal: m.normals.get(v).copied().unwrap_or(Vec3::Y).into(),
                        joints: if skinned {
                            m.joints[v]
                        } else {
                            [0; MAX_INFLUENCES]
                        },
                        weights: if skinned {
                            m.weights[v]
                        } else {
                            [0.0; MAX_INFLUENCES]
                        },
                    })
                    .collect();
                let indices: Vec<u32> = m
                    .triangles
                    .iter()
                    .filter(|t| t.iter().all(|&i| (i as usize) < nv))
                    .flatten()
                    .copied()
                    .collect();
                let base_color = m
                    .material
                    .and_then(|i| character.materials.get(i))
                    .map(|mat| mat.base_color)
                    .unwrap_or(DEFAULT_BASE_COLOR);
                MeshGpu {
                    vertices: buffer(ctx, "mesh vertices", &vertices, wgpu::BufferUsages::VERTEX),
                    colors: buffer(
                        ctx,
                        "mesh colours",
                        &vec![[255u8; 4]; nv],
                        wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    ),
                    indices: buffer(ctx, "mesh triangles", &indices, wgpu::BufferUsages::INDEX),
                    vertex_count: nv as u32,
                    index_count: indices.len() as u32,
                    base_color,
                    skinned,
                }
            })
            .collect();
        let identity = vec![Mat4::IDENTITY.to_cols_array(); joint_count.max(1)];
        let skin = buffer(
            ctx,
            "skin matrices",
            &identity,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let skin_bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("skin matrices"),
            layout: renderer.skin_layout(),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: skin.as_entire_binding(),
            }],
        });
        CharacterGpu {
            meshes,
            skin,
            skin_bind,
            joint_count,
            vertex_count: character.vertex_count(),
            skin_affine: vec![Affine3A::IDENTITY; joint_count],
            skin_upload: identity,
        }
    }

    /// Upload the skinning matrices of `global_pose` (global joint transforms, joint space to
    /// world, one per joint of `character`'s skeleton, e.g. from [`fk::global_pose`]).
    /// `character` is the one this was created from; a pose of another length is ignored
    /// (and asserts in debug builds).
    pub fn set_pose(&mut self, ctx: &GpuContext, character: &Character, global_pose: &[Affine3A]) {
        let skeleton = &character.skeleton;
        if global_pose.len() != self.joint_count || skeleton.len() != self.joint_count {
            debug_assert!(
                false,
                "pose has {} transforms, the skeleton {} joints, the GPU character {}",
                global_pose.len(),
                skeleton.len(),
                self.joint_count
            );
            return;
        }
        if self.joint_count == 0 {
            return;
        }
        fk::skin_matrices_into(skeleton, global_pose, &mut self.skin_affine);
        for (out, m) in self.skin_upload.iter_mut().zip(&self.skin_affine) {
            *out = Mat4::from(*m).to_cols_array();
        }
        ctx.queue
            .write_buffer(&self.skin, 0, bytemuck::cast_slice(&self.skin_upload));
    }

    /// Per-vertex colours (RGBA8, sRGB) of all meshes concatenated in mesh order, one per
    /// vertex ([`Character::vertex_count`] in all); drawn with [`super::ColorMode::PerVertex`].
    /// A shorter slice leaves the remaining vertices as they were (and asserts in debug builds).
    pub fn set_vertex_colors(&mut self, ctx: &GpuContext, colors: &[[u8; 4]]) {
        debug_assert_eq!(colors.len(), self.vertex_count, "one colour per vertex");
        let mut start = 0;
        for m in &self.meshes {
            let n = (m.vertex_count as usize).min(colors.len().saturating_sub(start));
            if n > 0 {
                ctx.queue.write_buffer(
                    &m.colors,
                    0,
                    bytemuck::cast_slice(&colors[start..start + n]),
                );
            }
            start += m.vertex_count as usize;
        }
    }

    /// Vertices of all meshes (what [`CharacterGpu::set_vertex_colors`] takes).
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }
}

/// A buffer holding `data` (at least 4 bytes, so empty meshes still get a valid buffer).
fn buffer<T: Pod>(
    ctx: &GpuContext,
    label: &str,
    data: &[T],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    let contents: &[u8] = if bytes.is_empty() { &[0; 4] } else { bytes };
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
}
