//! CPU linear-blend skinning: the reference the GPU skinning is tested against.
//!
//! `p_world = M p` with `M = sum_k w_k palette[j_k]` (weights sum to 1). Normals use the
//! cofactor matrix of the blended `M` (the inverse transpose times `det M`), normalized and
//! sign-corrected: exact for any invertible blended matrix, and equal to `normalize(M n)`
//! when `M` is a rotation times a uniform scale, which is what the GPU may use instead.

use glam::{Mat3, Mat4, Vec3};

use crate::model::{PosedMesh, RenderMesh, ScenePose, SkinnedVertex};
use crate::Scene;

/// The blended skinning matrix of one vertex.
#[must_use]
pub fn blend_matrix(palette: &[Mat4], v: &SkinnedVertex) -> Mat4 {
    let mut m = Mat4::ZERO;
    for k in 0..4 {
        if v.weights[k] != 0.0 {
            m += palette[v.joints[k] as usize] * v.weights[k];
        }
    }
    m
}

/// Transforms a normal by the cofactor of `m`'s upper 3x3, normalized; keeps the input when
/// the matrix is degenerate.
#[must_use]
pub fn transform_normal(m: &Mat4, n: Vec3) -> Vec3 {
    let a = Mat3::from_mat4(*m);
    let cofactor =
        Mat3::from_cols(a.y_axis.cross(a.z_axis), a.z_axis.cross(a.x_axis), a.x_axis.cross(a.y_axis));
    let sign = if a.determinant() < 0.0 { -1.0 } else { 1.0 };
    (cofactor * n * sign).try_normalize().unwrap_or(n)
}

/// Skins one render mesh with `palette`.
#[must_use]
pub fn skin_mesh(mesh: &RenderMesh, palette: &[Mat4], index: usize) -> PosedMesh {
    let (positions, normals) = mesh
        .vertices
        .iter()
        .map(|v| {
            let m = blend_matrix(palette, v);
            (m.transform_point3(v.position), transform_normal(&m, v.normal))
        })
        .unzip();
    PosedMesh { positions, normals, indices: mesh.indices.clone(), albedo: mesh.albedo, mesh: index }
}

/// CPU skinning of every render mesh of `scene` at `pose` (from [`Scene::pose_at`]).
#[must_use]
pub fn posed_triangles(scene: &Scene, pose: &ScenePose) -> Vec<PosedMesh> {
    scene
        .meshes
        .iter()
        .enumerate()
        .map(|(i, mesh)| skin_mesh(mesh, &pose.palettes[mesh.palette], i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec2};

    fn vertex(joints: [u32; 4], weights: [f32; 4]) -> SkinnedVertex {
        SkinnedVertex { position: Vec3::new(1.0, 2.0, 3.0), normal: Vec3::Y, uv: Vec2::ZERO, joints, weights }
    }

    #[test]
    fn blending_two_joints_mixes_their_transforms_linearly() {
        let palette = [Mat4::from_translation(Vec3::X), Mat4::from_translation(Vec3::new(0.0, 0.0, 4.0))];
        let v = vertex([0, 1, 0, 0], [0.25, 0.75, 0.0, 0.0]);
        let p = blend_matrix(&palette, &v).transform_point3(v.position);
        assert!((p - Vec3::new(1.25, 2.0, 6.0)).length() < 1e-6);
    }

    #[test]
    fn normals_follow_the_inverse_transpose_under_non_uniform_scale() {
        // The plane x + y = 0 scaled by 2 in x becomes x/2 + y = 0 with normal (1, 2, 0)/sqrt(5).
        let m = Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0));
        let n = transform_normal(&m, Vec3::new(1.0, 1.0, 0.0).normalize());
        assert!((n - Vec3::new(1.0, 2.0, 0.0).normalize()).length() < 1e-6);
        // A rotation times a uniform scale turns normals like vectors.
        let r =
            Mat4::from_scale_rotation_translation(Vec3::splat(3.0), Quat::from_rotation_z(0.7), Vec3::ONE);
        let n = transform_normal(&r, Vec3::Y);
        assert!((n - Quat::from_rotation_z(0.7) * Vec3::Y).length() < 1e-6);
        // A mirror keeps normals pointing out of the mirrored surface.
        let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        assert!((transform_normal(&mirror, Vec3::X) + Vec3::X).length() < 1e-6);
    }
}
