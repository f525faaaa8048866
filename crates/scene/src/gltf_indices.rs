//! Index checks on a parsed glTF document, run before gltf-json's own validation.
//!
//! gltf-json 1.4's validation assumes some of the indices it validates are in range: its
//! primitive hook reads `accessors[attributes.POSITION]` without a bounds check, so a file
//! whose `"accessors"` list is missing (a misspelled key is ignored) panics inside it. This
//! module checks every index that a mesh, primitive, node, skin, animation, accessor, buffer
//! view, image, texture, material or scene uses, and reports the first one out of range
//! with its JSON path, e.g. `meshes[0].primitives[0].attributes.POSITION: accessor 0 does
//! not exist (the file has 0 accessors)`.
//!
//! It also checks the one enumerated field that gltf-json's validation skips but the gltf
//! crate unwraps: an animation channel's `target.path` (`Animation::validate` never visits
//! its channels' targets, so `"path": "translqtion"` reached `Checked::unwrap`).

use std::path::Path;

use gltf::json::validation::Checked;
use gltf::json::{texture, Index, Root};

use crate::SceneError;

/// Errors out at the first index of `root` that is out of range of its list.
pub(crate) fn check_indices(root: &Root, file: &Path) -> Result<(), SceneError> {
    let c = Checker { file };
    if let Some(scene) = root.scene {
        c.file_index(|| "scene".into(), scene, &root.scenes, "scene")?;
    }
    for (i, scene) in root.scenes.iter().enumerate() {
        for (j, &node) in scene.nodes.iter().enumerate() {
            c.file_index(|| format!("scenes[{i}].nodes[{j}]"), node, &root.nodes, "node")?;
        }
    }
    for (i, node) in root.nodes.iter().enumerate() {
        if let Some(mesh) = node.mesh {
            c.file_index(|| format!("nodes[{i}].mesh"), mesh, &root.meshes, "mesh")?;
        }
        if let Some(skin) = node.skin {
            c.file_index(|| format!("nodes[{i}].skin"), skin, &root.skins, "skin")?;
        }
        if let Some(camera) = node.camera {
            c.file_index(|| format!("nodes[{i}].camera"), camera, &root.cameras, "camera")?;
        }
        for (j, &child) in node.children.iter().flatten().enumerate() {
            c.file_index(|| format!("nodes[{i}].children[{j}]"), child, &root.nodes, "node")?;
        }
    }
    for (i, mesh) in root.meshes.iter().enumerate() {
        for (j, prim) in mesh.primitives.iter().enumerate() {
            let at = |rest: &str| format!("meshes[{i}].primitives[{j}].{rest}");
            for (semantic, &accessor) in &prim.attributes {
                let field = || at(&format!("attributes.{}", semantic.to_string()));
                c.file_index(field, accessor, &root.accessors, "accessor")?;
            }
            if let Some(indices) = prim.indices {
                c.file_index(|| at("indices"), indices, &root.accessors, "accessor")?;
            }
            if let Some(material) = prim.material {
                c.file_index(|| at("material"), material, &root.materials, "material")?;
            }
            for (k, target) in prim.targets.iter().flatten().enumerate() {
                for (name, accessor) in
                    [("POSITION", target.positions), ("NORMAL", target.normals), ("TANGENT", target.tangents)]
                {
                    if let Some(accessor) = accessor {
                        let field = || at(&format!("targets[{k}].{name}"));
                        c.file_index(field, accessor, &root.accessors, "accessor")?;
                    }
                }
            }
        }
    }
    for (i, skin) in root.skins.iter().enumerate() {
        for (j, &joint) in skin.joints.iter().enumerate() {
            c.file_index(|| format!("skins[{i}].joints[{j}]"), joint, &root.nodes, "node")?;
        }
        if let Some(matrices) = skin.inverse_bind_matrices {
            let field = || format!("skins[{i}].inverseBindMatrices");
            c.file_index(field, matrices, &root.accessors, "accessor")?;
        }
        if let Some(skeleton) = skin.skeleton {
            c.file_index(|| format!("skins[{i}].skeleton"), skeleton, &root.nodes, "node")?;
        }
    }
    for (i, animation) in root.animations.iter().enumerate() {
        let owner = format!("animations[{i}]");
        for (j, channel) in animation.channels.iter().enumerate() {
            let field = || format!("{owner}.channels[{j}].sampler");
            c.index(field, channel.sampler, &animation.samplers, "sampler", &owner)?;
            let field = || format!("{owner}.channels[{j}].target.node");
            c.file_index(field, channel.target.node, &root.nodes, "node")?;
            if let Checked::Invalid = channel.target.path {
                return Err(SceneError::gltf(
                    file,
                    format!(
                        "{owner}.channels[{j}].target.path: not one of \"translation\", \"rotation\", \
                         \"scale\", \"weights\""
                    ),
                ));
            }
        }
        for (j, sampler) in animation.samplers.iter().enumerate() {
            c.file_index(
                || format!("{owner}.samplers[{j}].input"),
                sampler.input,
                &root.accessors,
                "accessor",
            )?;
            let field = || format!("{owner}.samplers[{j}].output");
            c.file_index(field, sampler.output, &root.accessors, "accessor")?;
        }
    }
    for (i, accessor) in root.accessors.iter().enumerate() {
        if let Some(view) = accessor.buffer_view {
            c.file_index(|| format!("accessors[{i}].bufferView"), view, &root.buffer_views, "bufferView")?;
        }
        if let Some(sparse) = &accessor.sparse {
            let field = || format!("accessors[{i}].sparse.indices.bufferView");
            c.file_index(field, sparse.indices.buffer_view, &root.buffer_views, "bufferView")?;
            let field = || format!("accessors[{i}].sparse.values.bufferView");
            c.file_index(field, sparse.values.buffer_view, &root.buffer_views, "bufferView")?;
        }
    }
    for (i, view) in root.buffer_views.iter().enumerate() {
        c.file_index(|| format!("bufferViews[{i}].buffer"), view.buffer, &root.buffers, "buffer")?;
    }
    for (i, image) in root.images.iter().enumerate() {
        if let Some(view) = image.buffer_view {
            c.file_index(|| format!("images[{i}].bufferView"), view, &root.buffer_views, "bufferView")?;
        }
    }
    for (i, texture) in root.textures.iter().enumerate() {
        c.file_index(|| format!("textures[{i}].source"), texture.source, &root.images, "image")?;
        if let Some(sampler) = texture.sampler {
            c.file_index(|| format!("textures[{i}].sampler"), sampler, &root.samplers, "sampler")?;
        }
    }
    for (i, material) in root.materials.iter().enumerate() {
        let pbr = &material.pbr_metallic_roughness;
        let infos: [(&str, Option<Index<texture::Texture>>); 5] = [
            ("pbrMetallicRoughness.baseColorTexture", pbr.base_color_texture.as_ref().map(|t| t.index)),
            (
                "pbrMetallicRoughness.metallicRoughnessTexture",
                pbr.metallic_roughness_texture.as_ref().map(|t| t.index),
            ),
            ("normalTexture", material.normal_texture.as_ref().map(|t| t.index)),
            ("occlusionTexture", material.occlusion_texture.as_ref().map(|t| t.index)),
            ("emissiveTexture", material.emissive_texture.as_ref().map(|t| t.index)),
        ];
        for (name, texture) in infos {
            if let Some(texture) = texture {
                let field = || format!("materials[{i}].{name}.index");
                c.file_index(field, texture, &root.textures, "texture")?;
            }
        }
    }
    Ok(())
}

struct Checker<'a> {
    file: &'a Path,
}

impl Checker<'_> {
    /// `index` must name an entry of `list`, one of the file's top-level lists of `kind`.
    fn file_index<T>(
        &self,
        field: impl FnOnce() -> String,
        index: Index<T>,
        list: &[T],
        kind: &str,
    ) -> Result<(), SceneError> {
        self.index(field, index, list, kind, "the file")
    }

    /// `index` must name an entry of `list`, the list of `kind` that `owner` holds.
    fn index<T>(
        &self,
        field: impl FnOnce() -> String,
        index: Index<T>,
        list: &[T],
        kind: &str,
        owner: &str,
    ) -> Result<(), SceneError> {
        let i = index.value();
        if i < list.len() {
            return Ok(());
        }
        let plural = match list.len() {
            1 => "",
            _ if kind.ends_with("sh") => "es",
            _ => "s",
        };
        let field = field();
        Err(SceneError::gltf(
            self.file,
            format!("{field}: {kind} {i} does not exist ({owner} has {} {kind}{plural})", list.len()),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_of(json: &str) -> String {
        let root: Root = serde_json::from_str(json).expect("the test document parses");
        check_indices(&root, Path::new("test.gltf")).expect_err("an index is out of range").to_string()
    }

    const ASSET: &str = r#""asset": {"version": "2.0"}"#;

    #[test]
    fn a_misspelled_accessors_list_names_the_position_attribute() {
        // The fuzzer's first gltf crash: "accesorss" is an unknown key, so the file has no
        // accessors while a primitive uses accessor 0.
        let json = format!(
            r#"{{{ASSET}, "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
                "accesorss": [{{"componentType": 5126, "count": 3, "type": "VEC3"}}]}}"#
        );
        assert_eq!(
            error_of(&json),
            "test.gltf: invalid glTF: meshes[0].primitives[0].attributes.POSITION: accessor 0 does \
             not exist (the file has 0 accessors)"
        );
    }

    #[test]
    fn every_kind_of_reference_is_checked_with_its_path() {
        // In the bodies, `ACC` stands for a list of one accessor, `SAMPLER` for one sampler.
        let accessors = r#""accessors": [{"componentType": 5126, "count": 1, "type": "SCALAR"}]"#;
        let sampler = r#""samplers": [{"input": 0, "output": 0}]"#;
        let channel =
            |s: u32| format!(r#""channels": [{{"sampler": {s}, "target": {{"node": 0, "path": "scale"}}}}]"#);
        let cases = [
            (
                r#""scene": 2, "scenes": [{"nodes": []}]"#.to_string(),
                "scene: scene 2 does not exist (the file has 1 scene)",
            ),
            (
                r#""scenes": [{"nodes": [0]}]"#.into(),
                "scenes[0].nodes[0]: node 0 does not exist (the file has 0 nodes)",
            ),
            (
                r#""nodes": [{"mesh": 1}]"#.into(),
                "nodes[0].mesh: mesh 1 does not exist (the file has 0 meshes)",
            ),
            (r#""nodes": [{"skin": 0}]"#.into(), "nodes[0].skin: skin 0 does not exist"),
            (r#""nodes": [{"camera": 3}]"#.into(), "nodes[0].camera: camera 3 does not exist"),
            (
                r#""nodes": [{}, {"children": [0, 5]}]"#.into(),
                "nodes[1].children[1]: node 5 does not exist (the file has 2",
            ),
            (
                r#"ACC, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 4}]}]"#.into(),
                "meshes[0].primitives[0].indices: accessor 4 does not exist (the file has 1 accessor)",
            ),
            (
                r#""meshes": [{"primitives": [{"attributes": {}, "material": 0}]}]"#.into(),
                "meshes[0].primitives[0].material: material 0 does not exist",
            ),
            (
                r#""meshes": [{"primitives": [{"attributes": {}, "targets": [{"NORMAL": 7}]}]}]"#.into(),
                "meshes[0].primitives[0].targets[0].NORMAL: accessor 7 does not exist",
            ),
            (
                r#""nodes": [{}], "skins": [{"joints": [0, 1]}]"#.into(),
                "skins[0].joints[1]: node 1 does not exist",
            ),
            (
                r#""nodes": [{}], "skins": [{"joints": [0], "inverseBindMatrices": 0}]"#.into(),
                "skins[0].inverseBindMatrices: accessor 0 does not exist",
            ),
            (
                r#""nodes": [{}], "skins": [{"joints": [0], "skeleton": 9}]"#.into(),
                "skins[0].skeleton: node 9 does not",
            ),
            (
                format!(r#"ACC, "nodes": [{{}}], "animations": [{{{}, SAMPLER}}]"#, channel(1)),
                "animations[0].channels[0].sampler: sampler 1 does not exist (animations[0] has 1 sampler)",
            ),
            (
                format!(r#"ACC, "animations": [{{{}, SAMPLER}}]"#, channel(0)),
                "animations[0].channels[0].target.node: node 0 does not exist",
            ),
            (
                format!(r#"ACC, "nodes": [{{}}], "animations": [{{{}, SAMPLER}}]"#, channel(0))
                    .replace("scale", "translqtion"),
                "animations[0].channels[0].target.path: not one of \"translation\", \"rotation\", \
                 \"scale\", \"weights\"",
            ),
            (
                r#"ACC, "animations": [{"channels": [], "samplers": [{"input": 0, "output": 2}]}]"#.into(),
                "animations[0].samplers[0].output: accessor 2 does not exist",
            ),
            (
                r#""accessors": [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "SCALAR"}]"#
                    .into(),
                "accessors[0].bufferView: bufferView 0 does not exist",
            ),
            (
                r#""bufferViews": [{"buffer": 0, "byteLength": 4}],
                   "accessors": [{"componentType": 5126, "count": 1, "type": "SCALAR", "sparse": {"count": 1,
                       "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 3}}}]"#
                    .into(),
                "accessors[0].sparse.values.bufferView: bufferView 3 does not exist",
            ),
            (
                r#""bufferViews": [{"buffer": 0, "byteLength": 4}]"#.into(),
                "bufferViews[0].buffer: buffer 0 does not exist",
            ),
            (
                r#""images": [{"bufferView": 0, "mimeType": "image/png"}]"#.into(),
                "images[0].bufferView: bufferView 0 does not exist",
            ),
            (r#""textures": [{"source": 0}]"#.into(), "textures[0].source: image 0 does not exist"),
            (
                r#""images": [{"uri": "a.png"}], "textures": [{"source": 0, "sampler": 0}]"#.into(),
                "textures[0].sampler: sampler 0 does not exist",
            ),
            (
                r#""materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]"#.into(),
                "materials[0].pbrMetallicRoughness.baseColorTexture.index: texture 0 does not exist",
            ),
            (
                r#""materials": [{"emissiveTexture": {"index": 2}}]"#.into(),
                "materials[0].emissiveTexture.index: texture 2 does not exist",
            ),
        ];
        for (body, expected) in cases {
            let body = body.replace("ACC", accessors).replace("SAMPLER", sampler);
            let text = error_of(&format!("{{{ASSET}, {body}}}"));
            assert!(
                text.starts_with("test.gltf: invalid glTF: ") && text.contains(expected),
                "{body}\n  gave {text}\n  want {expected}"
            );
        }
    }

    #[test]
    fn a_document_whose_indices_are_in_range_passes() {
        let json = format!(
            r#"{{{ASSET}, "scene": 0, "scenes": [{{"nodes": [0]}}],
                "nodes": [{{"mesh": 0, "children": [1]}}, {{}}],
                "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
                "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}},
                              {{"bufferView": 0, "componentType": 5123, "count": 3, "type": "SCALAR"}}],
                "bufferViews": [{{"buffer": 0, "byteLength": 36}}], "buffers": [{{"byteLength": 36}}]}}"#
        );
        let root: Root = serde_json::from_str(&json).unwrap();
        check_indices(&root, Path::new("ok.gltf")).unwrap();
    }
}
