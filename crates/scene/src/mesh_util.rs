//! Small mesh helpers shared by the loaders: vertex normals and skin weights.

use glam::Vec3;

use crate::model::SkinnedVertex;

/// Area-weighted vertex normals of a triangle list (zero for unused vertices).
#[must_use]
pub fn vertex_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        // The cross product's length is twice the area: larger faces weigh more.
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        for i in [a, b, c] {
            normals[i] += n;
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
}

/// Replaces missing (zero or degenerate) normals with area-weighted vertex normals and
/// normalizes the others.
pub fn fill_missing_normals(vertices: &mut [SkinnedVertex], indices: &[u32]) {
    if vertices.iter().all(|v| v.normal.length_squared() > 1e-12) {
        for v in vertices.iter_mut() {
            v.normal = v.normal.normalize();
        }
        return;
    }
    let positions: Vec<Vec3> = vertices.iter().map(|v| v.position).collect();
    let computed = vertex_normals(&positions, indices);
    for (v, n) in vertices.iter_mut().zip(computed) {
        v.normal = if v.normal.length_squared() > 1e-12 { v.normal.normalize() } else { n };
    }
}

/// Skin weights scaled to sum to 1; negative or non-finite weights count as 0, and a vertex
/// with no positive weight is bound fully to its first joint.
#[must_use]
pub fn normalize_weights(w: [f32; 4]) -> [f32; 4] {
    let w = w.map(|x| if x.is_finite() && x > 0.0 { x } else { 0.0 });
    let sum: f32 = w.iter().sum();
    if sum > 0.0 {
        w.map(|x| x / sum)
    } else {
        [1.0, 0.0, 0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_ccw_triangle_point_out_of_its_front() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert_eq!(vertex_normals(&p, &[0, 1, 2]), vec![Vec3::Z; 3]);
    }

    #[test]
    fn weights_are_normalized_and_degenerate_weights_fall_back() {
        assert_eq!(normalize_weights([2.0, 2.0, 0.0, 0.0]), [0.5, 0.5, 0.0, 0.0]);
        assert_eq!(normalize_weights([f32::NAN, -1.0, 0.0, 0.0]), [1.0, 0.0, 0.0, 0.0]);
    }
}
