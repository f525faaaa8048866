//! Wavefront OBJ loader (tobj): triangulated, one primitive per OBJ group and material,
//! diffuse colour `Kd` from the `.mtl` as albedo, normals computed when absent. The model
//! has one node and no animation. Not read: textures of the `.mtl`, vertex colours.

use std::io::{BufRead, BufReader, Cursor};
use std::path::Path;

use glam::{Vec2, Vec3};

use crate::animation::Trs;
use crate::asset::{Binding, Model, Node, Primitive};
use crate::limits::{self, check_size, MAX_ELEMENTS};
use crate::mesh_util::fill_missing_normals;
use crate::model::SkinnedVertex;
use crate::SceneError;

/// Loads an `.obj` file; its `mtllib` files resolve against the file's folder.
pub fn load_obj(path: &Path) -> Result<Model, SceneError> {
    let bytes = limits::read_file(path)?;
    let base = path.parent().map(Path::to_path_buf);
    let mtl_loader = move |mtl: &Path| -> tobj::MTLLoadResult {
        let Some(base) = &base else { return Err(tobj::LoadError::OpenFileFailed) };
        let bytes = limits::read_file(&base.join(mtl)).map_err(|_| tobj::LoadError::OpenFileFailed)?;
        tobj::load_mtl_buf(&mut BufReader::new(Cursor::new(bytes)))
    };
    limits::catch_panics(path, || load_obj_with(&mut Cursor::new(bytes), path, mtl_loader))
}

/// Loads OBJ text from a reader, without materials (every primitive is white). `name` is
/// used in labels and errors.
pub fn load_obj_from_reader(reader: &mut impl BufRead, name: &Path) -> Result<Model, SceneError> {
    limits::catch_panics(name, || load_obj_with(reader, name, |_| Err(tobj::LoadError::OpenFileFailed)))
}

fn load_obj_with(
    reader: &mut impl BufRead,
    path: &Path,
    mtl_loader: impl Fn(&Path) -> tobj::MTLLoadResult,
) -> Result<Model, SceneError> {
    let err = |problem: String| SceneError::Obj { path: path.to_path_buf(), problem };
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let (models, materials) =
        tobj::load_obj_buf(reader, &options, mtl_loader).map_err(|e| err(e.to_string()))?;
    // A missing or broken .mtl only loses the colours.
    let materials = materials.unwrap_or_default();
    let file = path.file_name().map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned());
    let mut primitives = Vec::new();
    for (m, obj) in models.iter().enumerate() {
        let mesh = &obj.mesh;
        let n = mesh.positions.len() / 3;
        check_size(path, "vertex count", n as u64, MAX_ELEMENTS)?;
        check_size(path, "index count", mesh.indices.len() as u64, MAX_ELEMENTS)?;
        if n == 0 || mesh.indices.len() < 3 {
            continue;
        }
        if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= n) {
            return Err(err(format!("object {m}: index {bad} out of range for {n} vertices")));
        }
        let vec3 = |v: &[f32], i: usize| v.get(3 * i..3 * i + 3).map(|s| Vec3::new(s[0], s[1], s[2]));
        let vertices: Vec<SkinnedVertex> = (0..n)
            .map(|i| SkinnedVertex {
                position: vec3(&mesh.positions, i).unwrap_or(Vec3::ZERO),
                normal: vec3(&mesh.normals, i).unwrap_or(Vec3::ZERO),
                uv: mesh.texcoords.get(2 * i..2 * i + 2).map_or(Vec2::ZERO, |s| Vec2::new(s[0], s[1])),
                joints: [0; 4],
                weights: [1.0, 0.0, 0.0, 0.0],
            })
            .collect();
        if vertices.iter().any(|v| !(v.position.is_finite() && v.normal.is_finite() && v.uv.is_finite())) {
            return Err(err(format!("object {m}: non-finite vertex data")));
        }
        let indices = mesh.indices[..mesh.indices.len() / 3 * 3].to_vec();
        let mut vertices = vertices;
        fill_missing_normals(&mut vertices, &indices);
        let albedo = mesh
            .material_id
            .and_then(|id| materials.get(id))
            .and_then(|mat| mat.diffuse)
            .map_or(Vec3::ONE, Vec3::from);
        if !albedo.is_finite() {
            return Err(err(format!("object {m}: non-finite Kd")));
        }
        primitives.push(Primitive {
            name: format!("{file}: object {m} ({})", obj.name),
            vertices,
            indices,
            albedo,
            texture: None,
            binding: Binding::Node(0),
        });
    }
    if primitives.is_empty() {
        return Err(err("no triangles".to_string()));
    }
    let name = path.file_stem().map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned());
    Ok(Model {
        name: name.clone(),
        nodes: vec![Node { name, parent: None, rest: Trs::IDENTITY }],
        order: vec![0],
        primitives,
        skins: Vec::new(),
        clips: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_is_triangulated_and_gets_computed_normals() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let model = load_obj_from_reader(&mut Cursor::new(text), Path::new("quad.obj")).unwrap();
        let p = &model.primitives[0];
        assert_eq!(p.indices.len(), 6);
        assert!(p.vertices.iter().all(|v| (v.normal - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn an_index_past_the_vertices_is_an_error_naming_the_file() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n";
        let err = load_obj_from_reader(&mut Cursor::new(text), Path::new("bad.obj")).unwrap_err();
        assert!(err.to_string().contains("bad.obj"), "{err}");
    }
}
