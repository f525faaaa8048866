//! Tessellated analytic shapes: the scene file's spheres and planes, and the ellipsoids the
//! built-in mannequin is made of. Triangles wind counter-clockwise seen from outside.

use glam::{Mat4, Vec2, Vec3};
use proxygi_core::NO_OBJECT;

use crate::model::{RenderMesh, SkinnedVertex};

/// Longitude segments of a tessellated scene sphere.
pub const SPHERE_SLICES: u32 = 48;
/// Latitude segments of a tessellated scene sphere.
pub const SPHERE_STACKS: u32 = 24;

/// A UV sphere of `slices` x `stacks` quads around the origin, radius 1: positions equal
/// normals. Returns vertices (with uv) and triangle indices.
#[must_use]
pub fn unit_sphere(slices: u32, stacks: u32) -> (Vec<SkinnedVertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    for j in 0..=stacks {
        let v = j as f32 / stacks as f32;
        let theta = v * std::f32::consts::PI;
        for i in 0..=slices {
            let u = i as f32 / slices as f32;
            let phi = u * std::f32::consts::TAU;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin());
            vertices.push(vertex(n, n, Vec2::new(u, v)));
        }
    }
    let row = slices + 1;
    let mut indices = Vec::new();
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b) = (j * row + i, (j + 1) * row + i);
            // Skip the degenerate triangle of each pole quad.
            if j != 0 {
                indices.extend([a, b, a + 1]);
            }
            if j + 1 != stacks {
                indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    (vertices, indices)
}

fn vertex(position: Vec3, normal: Vec3, uv: Vec2) -> SkinnedVertex {
    SkinnedVertex { position, normal, uv, joints: [0; 4], weights: [1.0, 0.0, 0.0, 0.0] }
}

/// A scene sphere as a world-space [`RenderMesh`] on palette `palette` (an identity palette).
#[must_use]
pub fn sphere_mesh(name: String, center: Vec3, radius: f32, albedo: Vec3, palette: usize) -> RenderMesh {
    let (mut vertices, indices) = unit_sphere(SPHERE_SLICES, SPHERE_STACKS);
    for v in &mut vertices {
        v.position = center + radius * v.normal;
    }
    RenderMesh { name, vertices, indices, albedo, texture: None, palette, object: NO_OBJECT }
}

/// A square of half side `half_extent` centred on `point`, facing unit `normal`, as two
/// triangles on palette `palette`.
#[must_use]
pub fn plane_mesh(
    name: String,
    point: Vec3,
    normal: Vec3,
    half_extent: f32,
    albedo: Vec3,
    palette: usize,
) -> RenderMesh {
    let (tangent, bitangent) = tangent_frame(normal);
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let vertices = corners
        .iter()
        .map(|&(a, b)| {
            let p = point + half_extent * (a * tangent + b * bitangent);
            vertex(p, normal, Vec2::new(0.5 + 0.5 * a, 0.5 - 0.5 * b))
        })
        .collect();
    RenderMesh {
        name,
        vertices,
        indices: vec![0, 1, 2, 0, 2, 3],
        albedo,
        texture: None,
        palette,
        object: NO_OBJECT,
    }
}

/// Unit tangent and bitangent with `tangent x bitangent = normal`.
#[must_use]
pub fn tangent_frame(normal: Vec3) -> (Vec3, Vec3) {
    let helper = if normal.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let bitangent = normal.cross(helper).normalize();
    let tangent = bitangent.cross(normal);
    (tangent, bitangent)
}

/// An ellipsoid with semi-axes `radii` placed by `model_from_local`, bound to `joint`,
/// appended to `vertices` / `indices`. Normals use the inverse transpose.
pub fn append_ellipsoid(
    vertices: &mut Vec<SkinnedVertex>,
    indices: &mut Vec<u32>,
    radii: Vec3,
    model_from_local: Mat4,
    joint: u32,
) {
    let (unit, unit_indices) = unit_sphere(24, 12);
    let base = vertices.len() as u32;
    let normal_matrix = model_from_local.inverse().transpose();
    for v in unit {
        vertices.push(SkinnedVertex {
            position: model_from_local.transform_point3(v.position * radii),
            normal: normal_matrix.transform_vector3(v.normal / radii).normalize(),
            uv: v.uv,
            joints: [joint, 0, 0, 0],
            weights: [1.0, 0.0, 0.0, 0.0],
        });
    }
    indices.extend(unit_indices.iter().map(|i| base + i));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume of a closed triangle mesh (divergence theorem); positive when the
    /// triangles wind counter-clockwise seen from outside.
    fn signed_volume(p: &[Vec3], idx: &[u32]) -> f32 {
        idx.chunks_exact(3)
            .map(|t| p[t[0] as usize].dot(p[t[1] as usize].cross(p[t[2] as usize])) / 6.0)
            .sum()
    }

    #[test]
    fn the_tessellated_sphere_is_closed_outward_and_close_to_the_true_volume() {
        let m = sphere_mesh("s".into(), Vec3::new(1.0, 2.0, 3.0), 0.5, Vec3::ONE, 0);
        let p: Vec<Vec3> = m.vertices.iter().map(|v| v.position - Vec3::new(1.0, 2.0, 3.0)).collect();
        let exact = 4.0 / 3.0 * std::f32::consts::PI * 0.125;
        // An inscribed 48 x 24 polyhedron misses about 1.5% of the volume.
        let rel = signed_volume(&p, &m.indices) / exact;
        assert!(rel > 0.97 && rel < 1.0, "{rel}");
    }

    #[test]
    fn the_plane_faces_its_normal() {
        let n = Vec3::new(0.0, 0.6, 0.8);
        let m = plane_mesh("p".into(), Vec3::ZERO, n, 2.0, Vec3::ONE, 0);
        let p: Vec<Vec3> = m.vertices.iter().map(|v| v.position).collect();
        let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        assert!((face - n).length() < 1e-6);
        assert!((p[2] - p[0]).length() > 5.6, "the diagonal of a 4 x 4 square is 5.66");
    }
}
