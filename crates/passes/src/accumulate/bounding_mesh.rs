//! The coarse mesh that bounds a proxy's sphere of influence (PG07 section 4.1: "we
//! rasterize a coarsely tessellated sphere bounding its sphere of influence").
//!
//! A once-subdivided icosahedron (42 vertices, 80 triangles), scaled so that its *inscribed*
//! sphere is the unit sphere: every face plane lies at distance >= 1 from the origin, so the
//! mesh scaled by `eta r` and moved to `c` contains the whole sphere of influence. Triangles
//! wind counter-clockwise seen from outside.
//!
//! The splat passes draw its *back* faces only, without depth test, and with clip-space
//! `z = w / 2` (see `splat_common.wgsl`): for any receiver point `p` inside the mesh, the ray
//! from the eye through `p` leaves the (convex) mesh exactly once, beyond `p` and therefore in
//! front of the eye, through a back face. So every such pixel is shaded exactly once,
//! whether the eye is outside the mesh, inside it, or the mesh crosses the near plane; and
//! no far plane clips it.

use glam::Vec3;

/// Vertices (unit inscribed sphere) and triangle indices of the bounding mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundingMesh {
    /// Vertex positions; the mesh's inscribed sphere is the unit sphere at the origin.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub indices: Vec<u16>,
}

impl BoundingMesh {
    /// The once-subdivided icosahedron described in the module doc.
    #[must_use]
    pub fn icosphere() -> Self {
        let (mut vertices, mut triangles) = icosahedron();
        let mut midpoints = std::collections::HashMap::new();
        let mut midpoint = |a: u16, b: u16, vertices: &mut Vec<Vec3>| -> u16 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                vertices.push(((vertices[a as usize] + vertices[b as usize]) * 0.5).normalize());
                (vertices.len() - 1) as u16
            })
        };
        triangles = triangles
            .into_iter()
            .flat_map(|[a, b, c]| {
                let ab = midpoint(a, b, &mut vertices);
                let bc = midpoint(b, c, &mut vertices);
                let ca = midpoint(c, a, &mut vertices);
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
        // Scale by the reciprocal of the smallest face-plane distance (the inradius).
        let inradius = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                (b - a).cross(c - a).normalize().dot(a)
            })
            .fold(f32::INFINITY, f32::min);
        // Rounding of the f32 normal can put a plane a few ulps inside: pad by 1e-5.
        let scale = (1.0 + 1e-5) / inradius;
        Self {
            vertices: vertices.iter().map(|v| (*v * scale).to_array()).collect(),
            indices: triangles.into_iter().flatten().collect(),
        }
    }
}

/// The regular icosahedron on the unit sphere, faces counter-clockwise seen from outside.
fn icosahedron() -> (Vec<Vec3>, Vec<[u16; 3]>) {
    let t = (1.0 + 5.0f32.sqrt()) / 2.0;
    let vertices = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .map(|(x, y, z)| Vec3::new(x, y, z).normalize())
    .to_vec();
    let faces = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (vertices, faces)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_is_closed_outward_and_bounds_the_unit_sphere() {
        let mesh = BoundingMesh::icosphere();
        assert_eq!(mesh.vertices.len(), 42);
        assert_eq!(mesh.indices.len(), 80 * 3);
        let v: Vec<Vec3> = mesh.vertices.iter().map(|p| Vec3::from_array(*p)).collect();
        let mut edges = std::collections::HashMap::new();
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| v[i as usize]);
            let n = (b - a).cross(c - a).normalize();
            // Outward (counter-clockwise from outside) and at least the unit distance away.
            let distance = n.dot(a);
            assert!(distance >= 1.0, "face plane at {distance}");
            // A coarse bound: the overdraw stays small (circumradius / inradius).
            assert!(a.length() < 1.1);
            for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *edges.entry((p, q)).or_insert(0) += 1;
            }
        }
        // Closed and consistently wound: every directed edge once, its reverse once.
        for (&(p, q), &count) in &edges {
            assert_eq!(count, 1);
            assert_eq!(edges.get(&(q, p)), Some(&1), "edge {p}-{q} has no twin");
        }
    }
}
