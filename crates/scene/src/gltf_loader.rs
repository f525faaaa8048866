//! glTF 2.0 loader (`.gltf` with data-URI or external buffers, `.glb`): meshes, node
//! hierarchy, base colour factor and texture, skins, and translation/rotation/scale
//! animation channels.
//!
//! The gltf crate parses and validates the JSON, after the crate's `gltf_indices` module has checked
//! that every index in it is in range; buffer and image data are fetched here so
//! that every declared size is checked against [`crate::limits`] before anything is
//! allocated, and every accessor is checked (type, count, byte range) before the crate's
//! readers touch it. Not read: morph targets, cameras, lights, KHR_texture_transform,
//! texture coordinate sets other than 0, vertex colours, non-triangle primitives.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use crate::animation::{Channel, Clip, Interpolation, Property, Trs};
use crate::asset::{compose_hierarchy, topological_order, Binding, Model, Node, Primitive, Skin};
use crate::gltf_indices::check_indices;
use crate::limits::{self, check_size, MAX_BYTES, MAX_ELEMENTS};
use crate::mesh_util::{fill_missing_normals, normalize_weights};
use crate::model::{SkinnedVertex, Texture};
use crate::texture::decode_texture;
use crate::SceneError;

/// Loads a `.gltf` or `.glb` file; external buffers and images resolve against its folder.
pub fn load_gltf(path: &Path) -> Result<Model, SceneError> {
    let bytes = limits::read_file(path)?;
    load_gltf_from_slice(&bytes, path.parent(), path)
}

/// Loads glTF (JSON or binary) from memory. `base_dir` resolves external buffers and images
/// (`None` rejects them); `name` is the file name used in labels and errors.
pub fn load_gltf_from_slice(bytes: &[u8], base_dir: Option<&Path>, name: &Path) -> Result<Model, SceneError> {
    limits::catch_panics(name, || Loader::new(bytes, base_dir, name)?.model())
}

struct Loader<'a> {
    doc: gltf::Document,
    buffers: Vec<Vec<u8>>,
    base_dir: Option<&'a Path>,
    path: &'a Path,
}

impl<'a> Loader<'a> {
    fn new(bytes: &[u8], base_dir: Option<&'a Path>, path: &'a Path) -> Result<Self, SceneError> {
        check_size(path, "file size", bytes.len() as u64, MAX_BYTES)?;
        if bytes.starts_with(b"glTF") {
            check_glb_header(bytes, path)?;
        }
        let gltf = gltf::Gltf::from_slice_without_validation(bytes)
            .map_err(|e| SceneError::gltf(path, e.to_string()))?;
        let mut blob = gltf.blob;
        // gltf-json's validation indexes some lists unchecked: check every index first.
        let json = gltf.document.into_json();
        check_indices(&json, path)?;
        let doc = gltf::Document::from_json(json).map_err(|e| SceneError::gltf(path, e.to_string()))?;
        let mut loader = Self { doc, buffers: Vec::new(), base_dir, path };
        let mut buffers = Vec::new();
        for buffer in loader.doc.buffers() {
            let declared = buffer.length() as u64;
            check_size(path, &format!("buffer {} byteLength", buffer.index()), declared, MAX_BYTES)?;
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => blob
                    .take()
                    .ok_or_else(|| SceneError::gltf(path, "buffer refers to a missing GLB BIN chunk"))?,
                gltf::buffer::Source::Uri(uri) => loader.read_uri(uri)?,
            };
            if (data.len() as u64) < declared {
                return Err(SceneError::gltf(
                    path,
                    format!("buffer {} declares {declared} bytes but holds {}", buffer.index(), data.len()),
                ));
            }
            buffers.push(data);
        }
        loader.buffers = buffers;
        Ok(loader)
    }

    /// Bytes of a data URI or of a file relative to the glTF's folder.
    fn read_uri(&self, uri: &str) -> Result<Vec<u8>, SceneError> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let (_, payload) = rest
                .split_once(";base64,")
                .ok_or_else(|| SceneError::gltf(self.path, "data URI is not base64"))?;
            check_size(self.path, "data URI size", payload.len() as u64 / 4 * 3, MAX_BYTES)?;
            return base64::decode(payload)
                .map_err(|e| SceneError::gltf(self.path, format!("data URI: {e}")));
        }
        if uri.contains(':') {
            return Err(SceneError::gltf(self.path, format!("unsupported URI scheme in {uri:?}")));
        }
        let base = self.base_dir.ok_or_else(|| {
            SceneError::gltf(self.path, format!("external file {uri:?} but no folder to read it from"))
        })?;
        let relative =
            urlencoding::decode(uri).map_err(|e| SceneError::gltf(self.path, format!("URI {uri:?}: {e}")))?;
        let file: PathBuf = base.join(relative.as_ref());
        limits::read_file(&file)
    }

    fn err(&self, problem: impl Into<String>) -> SceneError {
        SceneError::gltf(self.path, problem)
    }

    fn model(self) -> Result<Model, SceneError> {
        let nodes = self.nodes()?;
        let parents: Vec<Option<usize>> = nodes.iter().map(|n| n.parent).collect();
        let order = topological_order(&parents).ok_or_else(|| self.err("node hierarchy has a cycle"))?;
        let skins = self.skins()?;
        let primitives = self.primitives(&nodes, &order, &skins)?;
        let clips = self.clips()?;
        let name =
            self.path.file_stem().map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned());
        Ok(Model { name, nodes, order, primitives, skins, clips })
    }

    fn nodes(&self) -> Result<Vec<Node>, SceneError> {
        let mut parents = vec![None; self.doc.nodes().len()];
        for node in self.doc.nodes() {
            for child in node.children() {
                if parents[child.index()].replace(node.index()).is_some() {
                    return Err(self.err(format!("node {} has more than one parent", child.index())));
                }
            }
        }
        self.doc
            .nodes()
            .map(|node| {
                let (t, r, s) = node.transform().decomposed();
                let rest = Trs {
                    translation: Vec3::from(t),
                    rotation: Quat::from_array(r).normalize(),
                    scale: Vec3::from(s),
                };
                if !(rest.translation.is_finite() && rest.rotation.is_finite() && rest.scale.is_finite()) {
                    return Err(self.err(format!("node {} has a non-finite transform", node.index())));
                }
                let name = node.name().map_or_else(|| format!("node {}", node.index()), str::to_string);
                Ok(Node { name, parent: parents[node.index()], rest })
            })
            .collect()
    }

    fn skins(&self) -> Result<Vec<Skin>, SceneError> {
        let mut skins = Vec::new();
        for skin in self.doc.skins() {
            let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
            if joints.is_empty() {
                return Err(self.err(format!("skin {} has no joints", skin.index())));
            }
            let inverse_bind = match skin.inverse_bind_matrices() {
                Some(acc) => {
                    self.check_accessor(
                        &acc,
                        "inverseBindMatrices",
                        &[(Dimensions::Mat4, DataType::F32, false)],
                    )?;
                    let reader = skin.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
                    let m: Vec<Mat4> = reader
                        .read_inverse_bind_matrices()
                        .ok_or_else(|| self.err("inverseBindMatrices unreadable"))?
                        .map(|c| Mat4::from_cols_array_2d(&c))
                        .collect();
                    if m.len() != joints.len() || m.iter().any(|m| !m.is_finite()) {
                        return Err(self.err(format!(
                            "skin {}: need {} finite inverse bind matrices, got {}",
                            skin.index(),
                            joints.len(),
                            m.len()
                        )));
                    }
                    m
                }
                None => vec![Mat4::IDENTITY; joints.len()],
            };
            skins.push(Skin { joints, inverse_bind });
        }
        Ok(skins)
    }

    /// The nodes drawn: those reachable from the default scene (or all, without scenes).
    fn drawn_nodes(&self, nodes: &[Node], order: &[usize]) -> Vec<usize> {
        let Some(scene) = self.doc.default_scene().or_else(|| self.doc.scenes().next()) else {
            return order.to_vec();
        };
        let mut in_scene = vec![false; nodes.len()];
        for root in scene.nodes() {
            in_scene[root.index()] = true;
        }
        for &i in order {
            if let Some(p) = nodes[i].parent {
                in_scene[i] |= in_scene[p];
            }
        }
        order.iter().copied().filter(|&i| in_scene[i]).collect()
    }

    fn primitives(
        &self,
        nodes: &[Node],
        order: &[usize],
        skins: &[Skin],
    ) -> Result<Vec<Primitive>, SceneError> {
        let rest_local: Vec<Trs> = nodes.iter().map(|n| n.rest).collect();
        let rest = compose_hierarchy(nodes, order, &rest_local);
        let file =
            self.path.file_name().map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned());
        let mut out = Vec::new();
        let mut textures = HashMap::new();
        for node_index in self.drawn_nodes(nodes, order) {
            let node = self.doc.nodes().nth(node_index).ok_or_else(|| self.err("node index"))?;
            let Some(mesh) = node.mesh() else { continue };
            let skin = node.skin().map(|s| s.index());
            for prim in mesh.primitives() {
                let name = format!("{file}: mesh {} primitive {}", mesh.index(), prim.index());
                let Some(mut p) = self.primitive(&prim, &name, &mut textures)? else { continue };
                let skinned = skin.is_some() && prim.get(&gltf::Semantic::Joints(0)).is_some();
                p.binding = match skin {
                    Some(s) if skinned => {
                        let joints = skins[s].joints.len() as u32;
                        if let Some(v) = p.vertices.iter().find(|v| v.joints.iter().any(|&j| j >= joints)) {
                            return Err(self.err(format!("{name}: joint index {:?} out of range", v.joints)));
                        }
                        Binding::Skin(s)
                    }
                    _ => {
                        for v in &mut p.vertices {
                            v.joints = [0; 4];
                            v.weights = [1.0, 0.0, 0.0, 0.0];
                        }
                        // glTF: a mirroring transform reverses the winding order.
                        if rest[node_index].determinant() < 0.0 {
                            for tri in p.indices.chunks_exact_mut(3) {
                                tri.swap(1, 2);
                            }
                        }
                        Binding::Node(node_index)
                    }
                };
                out.push(p);
            }
        }
        Ok(out)
    }

    fn primitive(
        &self,
        prim: &gltf::Primitive,
        name: &str,
        textures: &mut HashMap<usize, Arc<Texture>>,
    ) -> Result<Option<Primitive>, SceneError> {
        use gltf::Semantic;
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Ok(None);
        }
        let f32v = |d| [(d, DataType::F32, false)];
        let pos_acc =
            prim.get(&Semantic::Positions).ok_or_else(|| self.err(format!("{name}: no POSITION")))?;
        self.check_accessor(&pos_acc, "POSITION", &f32v(Dimensions::Vec3))?;
        let unorm = |d| [(d, DataType::F32, false), (d, DataType::U8, true), (d, DataType::U16, true)];
        for (semantic, label, allowed) in [
            (Semantic::Normals, "NORMAL", f32v(Dimensions::Vec3).to_vec()),
            (Semantic::TexCoords(0), "TEXCOORD_0", unorm(Dimensions::Vec2).to_vec()),
            (Semantic::Weights(0), "WEIGHTS_0", unorm(Dimensions::Vec4).to_vec()),
            (
                Semantic::Joints(0),
                "JOINTS_0",
                vec![(Dimensions::Vec4, DataType::U8, false), (Dimensions::Vec4, DataType::U16, false)],
            ),
        ] {
            if let Some(acc) = prim.get(&semantic) {
                self.check_accessor(&acc, label, &allowed)?;
                if acc.count() != pos_acc.count() {
                    return Err(self.err(format!("{name}: {label} count differs from POSITION count")));
                }
            }
        }
        if let Some(acc) = prim.indices() {
            let s = Dimensions::Scalar;
            let allowed = [(s, DataType::U8, false), (s, DataType::U16, false), (s, DataType::U32, false)];
            self.check_accessor(&acc, "indices", &allowed)?;
        }
        if prim.get(&Semantic::Joints(0)).is_some() != prim.get(&Semantic::Weights(0)).is_some() {
            return Err(self.err(format!("{name}: JOINTS_0 and WEIGHTS_0 must come together")));
        }

        let buffers = &self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| self.err(format!("{name}: POSITION unreadable")))?
            .map(Vec3::from)
            .collect();
        let n = positions.len();
        if n != pos_acc.count() || positions.iter().any(|p| !p.is_finite()) {
            return Err(self.err(format!("{name}: POSITION must hold {} finite vectors", pos_acc.count())));
        }
        let normals: Option<Vec<Vec3>> = reader.read_normals().map(|it| it.map(Vec3::from).collect());
        let uvs: Option<Vec<Vec2>> =
            reader.read_tex_coords(0).map(|it| it.into_f32().map(Vec2::from).collect());
        let joints: Option<Vec<[u16; 4]>> = reader.read_joints(0).map(|it| it.into_u16().collect());
        let weights: Option<Vec<[f32; 4]>> = reader.read_weights(0).map(|it| it.into_f32().collect());
        let lengths_ok = [normals.as_ref().map(Vec::len), uvs.as_ref().map(Vec::len)]
            .into_iter()
            .chain([joints.as_ref().map(Vec::len), weights.as_ref().map(Vec::len)])
            .all(|len| len.is_none_or(|len| len == n));
        if !lengths_ok {
            return Err(self.err(format!("{name}: vertex attributes are shorter than POSITION")));
        }
        let raw_indices: Vec<u32> = match reader.read_indices() {
            Some(it) => it.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        if let Some(&bad) = raw_indices.iter().find(|&&i| i as usize >= n) {
            return Err(self.err(format!("{name}: index {bad} out of range for {n} vertices")));
        }
        let indices = triangulate(mode, &raw_indices);

        let mut vertices: Vec<SkinnedVertex> = (0..n)
            .map(|i| SkinnedVertex {
                position: positions[i],
                normal: normals.as_ref().map_or(Vec3::ZERO, |v| v[i]),
                uv: uvs.as_ref().map_or(Vec2::ZERO, |v| v[i]),
                joints: joints.as_ref().map_or([0; 4], |j| j[i].map(u32::from)),
                weights: weights.as_ref().map_or([1.0, 0.0, 0.0, 0.0], |w| normalize_weights(w[i])),
            })
            .collect();
        if vertices.iter().any(|v| !(v.normal.is_finite() && v.uv.is_finite())) {
            return Err(self.err(format!("{name}: non-finite NORMAL or TEXCOORD_0")));
        }
        fill_missing_normals(&mut vertices, &indices);

        let material = prim.material();
        let pbr = material.pbr_metallic_roughness();
        let factor = Vec4::from(pbr.base_color_factor());
        if !factor.is_finite() {
            return Err(self.err(format!("{name}: non-finite baseColorFactor")));
        }
        let texture = match pbr.base_color_texture() {
            Some(info) => Some(self.texture(info.texture().source(), textures)?),
            None => None,
        };
        Ok(Some(Primitive {
            name: name.to_string(),
            vertices,
            indices,
            albedo: factor.truncate(),
            texture,
            binding: Binding::Node(0),
        }))
    }

    fn texture(
        &self,
        image: gltf::image::Image,
        textures: &mut HashMap<usize, Arc<Texture>>,
    ) -> Result<Arc<Texture>, SceneError> {
        if let Some(t) = textures.get(&image.index()) {
            return Ok(t.clone());
        }
        let label = self.path.join(format!("image {}", image.index()));
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let range = self.view_range(&view)?;
                self.buffers[view.buffer().index()][range].to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => self.read_uri(uri)?,
        };
        let texture = Arc::new(decode_texture(&bytes, &label)?);
        textures.insert(image.index(), texture.clone());
        Ok(texture)
    }

    /// Byte range of a buffer view inside its (loaded) buffer.
    fn view_range(&self, view: &gltf::buffer::View) -> Result<std::ops::Range<usize>, SceneError> {
        let data_len = self.buffers.get(view.buffer().index()).map_or(0, Vec::len);
        let end = view.offset().checked_add(view.length());
        match end {
            Some(end) if end <= data_len => Ok(view.offset()..end),
            _ => Err(self.err(format!("bufferView {} runs past the end of its buffer", view.index()))),
        }
    }

    /// Checks type, count and byte range of an accessor before the gltf readers use it.
    fn check_accessor(
        &self,
        acc: &gltf::Accessor,
        label: &str,
        allowed: &[(Dimensions, DataType, bool)],
    ) -> Result<(), SceneError> {
        let what = format!("accessor {} ({label})", acc.index());
        let (dims, ty, normalized) = (acc.dimensions(), acc.data_type(), acc.normalized());
        let type_ok = allowed
            .iter()
            .any(|&(d, t, norm)| d == dims && t == ty && (norm == normalized || ty == DataType::F32));
        if !type_ok {
            return Err(self.err(format!("{what}: unsupported type {dims:?} of {ty:?}")));
        }
        check_size(self.path, &format!("{what} count"), acc.count() as u64, MAX_ELEMENTS)?;
        if acc.count() == 0 {
            return Err(self.err(format!("{what}: count is 0")));
        }
        let elem = acc.size();
        let span = |view: &gltf::buffer::View,
                    offset: usize,
                    count: usize,
                    elem: usize|
         -> Result<(), SceneError> {
            let range = self.view_range(view)?;
            let stride = view.stride().unwrap_or(elem);
            if stride < elem {
                return Err(self.err(format!("{what}: byteStride {stride} below element size {elem}")));
            }
            let end = stride
                .checked_mul(count - 1)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(elem));
            match end {
                Some(end) if end <= range.len() => Ok(()),
                _ => Err(self.err(format!("{what}: data runs past the end of bufferView {}", view.index()))),
            }
        };
        if let Some(view) = acc.view() {
            span(&view, acc.offset(), acc.count(), elem)?;
        }
        if let Some(sparse) = acc.sparse() {
            let count = sparse.count();
            if count == 0 || count > acc.count() {
                return Err(self.err(format!("{what}: sparse count {count} out of range")));
            }
            let idx = sparse.indices();
            span(&idx.view(), idx.offset(), count, idx.index_type().size())?;
            let values = sparse.values();
            span(&values.view(), values.offset(), count, elem)?;
        }
        Ok(())
    }

    fn clips(&self) -> Result<Vec<Clip>, SceneError> {
        use gltf::animation::util::ReadOutputs;
        let mut clips = Vec::new();
        for anim in self.doc.animations() {
            let mut channels = Vec::new();
            for ch in anim.channels() {
                let property = match ch.target().property() {
                    gltf::animation::Property::Translation => Property::Translation,
                    gltf::animation::Property::Rotation => Property::Rotation,
                    gltf::animation::Property::Scale => Property::Scale,
                    gltf::animation::Property::MorphTargetWeights => continue,
                };
                let sampler = ch.sampler();
                let interpolation = match sampler.interpolation() {
                    gltf::animation::Interpolation::Step => Interpolation::Step,
                    gltf::animation::Interpolation::Linear => Interpolation::Linear,
                    gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
                };
                let label = format!("animation {} channel {}", anim.index(), ch.index());
                self.check_accessor(&sampler.input(), &label, &[(Dimensions::Scalar, DataType::F32, false)])?;
                let out_types: Vec<_> = if property == Property::Rotation {
                    [DataType::F32, DataType::I8, DataType::U8, DataType::I16, DataType::U16]
                        .into_iter()
                        .map(|t| (Dimensions::Vec4, t, true))
                        .collect()
                } else {
                    vec![(Dimensions::Vec3, DataType::F32, false)]
                };
                self.check_accessor(&sampler.output(), &label, &out_types)?;
                let reader = ch.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
                let times: Vec<f32> =
                    reader.read_inputs().ok_or_else(|| self.err(format!("{label}: input")))?.collect();
                let values: Vec<Vec4> = match reader.read_outputs() {
                    Some(ReadOutputs::Translations(it)) | Some(ReadOutputs::Scales(it)) => {
                        it.map(|v| Vec3::from(v).extend(0.0)).collect()
                    }
                    Some(ReadOutputs::Rotations(it)) => it.into_f32().map(Vec4::from).collect(),
                    _ => return Err(self.err(format!("{label}: output unreadable"))),
                };
                let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
                if times.is_empty() || values.len() != times.len() * per_key {
                    return Err(self.err(format!(
                        "{label}: {} keyframe times need {} values, got {}",
                        times.len(),
                        times.len() * per_key,
                        values.len()
                    )));
                }
                if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) {
                    return Err(self.err(format!("{label}: keyframe times must be finite and increasing")));
                }
                if values.iter().any(|v| !v.is_finite()) {
                    return Err(self.err(format!("{label}: non-finite keyframe value")));
                }
                channels.push(Channel {
                    node: ch.target().node().index(),
                    property,
                    interpolation,
                    times,
                    values,
                });
            }
            let name = anim.name().map_or_else(|| format!("animation {}", anim.index()), str::to_string);
            clips.push(Clip::new(name, channels));
        }
        Ok(clips)
    }
}

/// Rejects a GLB whose header or chunk lengths disagree with the data, before the gltf
/// crate does arithmetic on them.
fn check_glb_header(bytes: &[u8], path: &Path) -> Result<(), SceneError> {
    let word =
        |at: usize| bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    let (Some(version), Some(length), Some(json_len)) = (word(4), word(8), word(12)) else {
        return Err(SceneError::gltf(path, "truncated GLB header"));
    };
    if version != 2 {
        return Err(SceneError::gltf(path, format!("GLB version {version}, expected 2")));
    }
    if length < 20 || length > bytes.len() || json_len > length - 20 {
        return Err(SceneError::gltf(
            path,
            format!("GLB declares {length} bytes (JSON chunk {json_len}) but the file has {}", bytes.len()),
        ));
    }
    Ok(())
}

/// Triangle-list indices for a triangle list, strip or fan.
fn triangulate(mode: Mode, idx: &[u32]) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (2..idx.len())
            .flat_map(|i| {
                if i % 2 == 0 {
                    [idx[i - 2], idx[i - 1], idx[i]]
                } else {
                    [idx[i - 1], idx[i - 2], idx[i]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..idx.len()).flat_map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}
