//! Binary little-endian PLY of a posed triangle mesh: positions and normals per vertex
//! (`float x, y, z, nx, ny, nz`), a `uchar`-counted `int` index list per face.

use crate::model::PosedMesh;

/// Bytes of one vertex record (six `f32`).
pub(super) const VERTEX_BYTES: usize = 24;
/// Bytes of one face record (a `u8` count and three `i32` indices).
pub(super) const FACE_BYTES: usize = 13;

/// The header of a PLY with `vertices` vertices and `faces` triangles.
#[must_use]
pub(super) fn header(vertices: usize, faces: usize) -> String {
    format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by proxygi\n\
         element vertex {vertices}\n\
         property float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         element face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

/// The whole file of `mesh` (its triangle list as is; indices are below the vertex count,
/// which the loaders guarantee and `i32` holds: meshes have at most 2^25 vertices).
#[must_use]
pub(super) fn encode(mesh: &PosedMesh) -> Vec<u8> {
    let faces = mesh.indices.len() / 3;
    let head = header(mesh.positions.len(), faces);
    let mut bytes = Vec::with_capacity(head.len() + mesh.positions.len() * VERTEX_BYTES + faces * FACE_BYTES);
    bytes.extend_from_slice(head.as_bytes());
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        for c in p.to_array().into_iter().chain(n.to_array()) {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    for tri in mesh.indices.chunks_exact(3) {
        bytes.push(3);
        for &i in tri {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
    }
    bytes
}
