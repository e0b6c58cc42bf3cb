//! Linear blend skinning on the CPU.

use super::mesh::{SkinnedMesh, MAX_INFLUENCES};
use glam::{Affine3A, Vec3, Vec3A};

/// The blended skinning transform of vertex `v` (weights sum to 1).
#[inline]
pub fn blended_matrix(mesh: &SkinnedMesh, skin: &[Affine3A], v: usize) -> Affine3A {
    let js = &mesh.joints[v];
    let ws = &mesh.weights[v];
    let m0 = skin[js[0] as usize];
    let mut x = m0.matrix3.x_axis * ws[0];
    let mut y = m0.matrix3.y_axis * ws[0];
    let mut z = m0.matrix3.z_axis * ws[0];
    let mut t = m0.translation * ws[0];
    for k in 1..MAX_INFLUENCES {
        let w = ws[k];
        if w == 0.0 {
            break;
        }
        let m = &skin[js[k] as usize];
        x += m.matrix3.x_axis * w;
        y += m.matrix3.y_axis * w;
        z += m.matrix3.z_axis * w;
        t += m.translation * w;
    }
    Affine3A {
        matrix3: glam::Mat3A::from_cols(x, y, z),
        translation: t,
    }
}

/// Skinned positions of every vertex of `mesh` under skinning matrices `skin`
/// (world at bind pose to world posed), written into `out`.
pub fn skin_positions_into(mesh: &SkinnedMesh, skin: &[Affine3A], out: &mut [Vec3]) {
    for (v, o) in out.iter_mut().enumerate().take(mesh.positions.len()) {
        let m = blended_matrix(mesh, skin, v);
        *o = m.transform_point3(mesh.positions[v]);
    }
}

/// Skinned positions and normals (normals renormalised).
pub fn skin_mesh(mesh: &SkinnedMesh, skin: &[Affine3A]) -> (Vec<Vec3>, Vec<Vec3>) {
    let n = mesh.positions.len();
    let mut pos = vec![Vec3::ZERO; n];
    let mut nor = vec![Vec3::ZERO; n];
    for v in 0..n {
        let m = blended_matrix(mesh, skin, v);
        pos[v] = m.transform_point3(mesh.positions[v]);
        let nrm = mesh.normals.get(v).copied().unwrap_or(Vec3::Y);
        nor[v] = Vec3::from(m.matrix3 * Vec3A::from(nrm)).normalize_or_zero();
    }
    (pos, nor)
}
