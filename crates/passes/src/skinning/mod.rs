//! GPU skinning: every vertex of the scene, skinned by its palette of `world_from_bind`
//! matrices ([`proxygi_scene::ScenePose::palettes`]), in one compute dispatch. The output
//! world-space positions and normals feed the receiver rasterization (PG07 section 4's
//! "receiver setup" for animated characters).
//!
//! [`SceneGeometry`] holds the scene's meshes concatenated into one vertex array and one
//! index array (a draw range per mesh); [`SkinningPass`] is the pipeline.

mod gpu_data;

use bytemuck::Zeroable as _;
use glam::Mat4;
use proxygi_scene::{RenderMesh, ScenePose};
use wgpu::util::DeviceExt as _;

pub use gpu_data::{GpuSkinParams, GpuSkinVertex};

use crate::bindings::{storage_buffer, LayoutSpec, UNIFORM};
use crate::error::SceneError;
use crate::frame::Recorder;
use crate::pass_labels;

/// The pass's group 0: its parameters, the bind-pose vertices, the palettes and their
/// offsets; the skinned positions and normals written.
pub(crate) fn layout() -> LayoutSpec {
    let (read, write) = (storage_buffer(true), storage_buffer(false));
    LayoutSpec::sequential(
        "skinning::bind_group_layout",
        wgpu::ShaderStages::COMPUTE,
        &[UNIFORM, read, read, read, write, write],
    )
}

/// Invocations per workgroup (`WORKGROUP_SIZE` in skinning.wgsl).
const WORKGROUP_SIZE: u32 = 64;

/// Bytes of one skinned position or normal (`vec4<f32>`).
pub const SKINNED_STRIDE: u64 = 16;

/// The draw range of one mesh in [`SceneGeometry`]'s index buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshDraw {
    /// First index in the concatenated index buffer.
    pub first_index: u32,
    pub index_count: u32,
    /// Offset of the mesh's vertex 0 in the concatenated vertex arrays.
    pub base_vertex: i32,
}

/// The scene's meshes on the GPU: bind-pose input, per-frame palettes, skinned output.
pub struct SceneGeometry {
    /// Vertices of all meshes.
    pub vertex_count: u32,
    /// Skinned world-space positions, `vec4<f32>` (w = 1) per vertex; `STORAGE | VERTEX`.
    pub positions: wgpu::Buffer,
    /// Skinned world-space unit normals, `vec4<f32>` (w = 0) per vertex.
    pub normals: wgpu::Buffer,
    /// Texture coordinates, `vec2<f32>` per vertex (not skinned).
    pub uvs: wgpu::Buffer,
    /// Concatenated `u32` indices, each relative to its mesh's first vertex.
    pub indices: wgpu::Buffer,
    /// One draw per mesh, in the scene's mesh order.
    pub draws: Vec<MeshDraw>,
    vertices: wgpu::Buffer,
    params: wgpu::Buffer,
    palette: wgpu::Buffer,
    palette_offsets: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// Per mesh: (name, palette index, largest joint index with a non-zero weight).
    joint_use: Vec<(String, usize, Option<u32>)>,
    /// Reused per-frame staging of the concatenated palettes.
    scratch: Vec<Mat4>,
    scratch_offsets: Vec<u32>,
}

/// The skinning compute pipeline.
pub struct SkinningPass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

impl SkinningPass {
    /// Compiles skinning.wgsl.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::include_wgsl!("skinning.wgsl"));
        let layout = layout().create(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("skinning::pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = crate::gpu::create_compute_pipeline(
            device,
            &wgpu::ComputePipelineDescriptor {
                label: Some("skinning::pipeline"),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some("skin"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                cache: None,
            },
        );
        Self { layout, pipeline }
    }

    /// Uploads `meshes` (validated: whole triangles, indices in range, finite values).
    ///
    /// # Errors
    /// [`SceneError::PartialTriangle`], [`SceneError::IndexOutOfRange`],
    /// [`SceneError::NonFiniteVertex`], [`SceneError::TooLarge`].
    pub fn upload(&self, device: &wgpu::Device, meshes: &[RenderMesh]) -> Result<SceneGeometry, SceneError> {
        let mut vertices = Vec::new();
        let mut uvs: Vec<[f32; 2]> = Vec::new();
        let mut indices = Vec::new();
        let mut draws = Vec::with_capacity(meshes.len());
        let mut joint_use = Vec::with_capacity(meshes.len());
        for mesh in meshes {
            validate_mesh(mesh)?;
            let base_vertex = i32::try_from(vertices.len()).map_err(|_| too_large(&vertices))?;
            let first_index = u32::try_from(indices.len()).map_err(|_| too_large(&vertices))?;
            let mut max_joint = None;
            for v in &mesh.vertices {
                let gpu = skin_vertex(v, mesh.palette);
                for (j, w) in gpu.joints.iter().zip(gpu.weights) {
                    if w != 0.0 {
                        max_joint = max_joint.max(Some(*j));
                    }
                }
                vertices.push(gpu);
                uvs.push(v.uv.to_array());
            }
            indices.extend_from_slice(&mesh.indices);
            draws.push(MeshDraw {
                first_index,
                index_count: u32::try_from(mesh.indices.len()).map_err(|_| too_large(&vertices))?,
                base_vertex,
            });
            joint_use.push((mesh.name.clone(), mesh.palette, max_joint));
        }
        let vertex_count = u32::try_from(vertices.len()).map_err(|_| too_large(&vertices))?;
        let max_binding = device.limits().max_storage_buffer_binding_size;
        let needed = vertices.len() as u64 * std::mem::size_of::<GpuSkinVertex>() as u64;
        if needed > max_binding {
            return Err(SceneError::TooLarge {
                what: "the scene's vertices",
                bytes: needed,
                max: max_binding,
            });
        }
        // Bindings may not be empty: an empty scene keeps one unused element.
        let count = u64::from(vertex_count.max(1));
        if vertices.is_empty() {
            vertices.push(GpuSkinVertex::zeroed());
            uvs.push([0.0; 2]);
        }
        if indices.is_empty() {
            indices.push(0);
        }
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let vertices =
            init("skinning::bind_vertices", bytemuck::cast_slice(&vertices), wgpu::BufferUsages::STORAGE);
        let uvs = init("skinning::uvs", bytemuck::cast_slice(&uvs), wgpu::BufferUsages::VERTEX);
        let indices = init("skinning::indices", bytemuck::cast_slice(&indices), wgpu::BufferUsages::INDEX);
        let output = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: count * SKINNED_STRIDE,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::VERTEX
                    | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let positions = output("skinning::positions");
        let normals = output("skinning::normals");
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("skinning::params"),
            size: std::mem::size_of::<GpuSkinParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let palette = palette_buffer(device, 1);
        let palette_offsets = offsets_buffer(device, 1);
        let bind_group =
            self.bind_group(device, &params, &vertices, &palette, &palette_offsets, &positions, &normals);
        Ok(SceneGeometry {
            vertex_count,
            positions,
            normals,
            uvs,
            indices,
            draws,
            vertices,
            params,
            palette,
            palette_offsets,
            bind_group,
            joint_use,
            scratch: Vec::new(),
            scratch_offsets: Vec::new(),
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn bind_group(
        &self,
        device: &wgpu::Device,
        params: &wgpu::Buffer,
        vertices: &wgpu::Buffer,
        palette: &wgpu::Buffer,
        palette_offsets: &wgpu::Buffer,
        positions: &wgpu::Buffer,
        normals: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry<'_>> =
            [params, vertices, palette, palette_offsets, positions, normals]
                .iter()
                .zip(0..)
                .map(|(buffer, binding)| wgpu::BindGroupEntry {
                    binding,
                    resource: buffer.as_entire_binding(),
                })
                .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("skinning::bind_group"),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Uploads `pose`'s palettes for `geometry` (growing the palette buffer when needed).
    ///
    /// # Errors
    /// [`SceneError::MissingPalette`] or [`SceneError::JointOutOfRange`] when the pose
    /// does not fit the meshes, [`SceneError::TooLarge`] for huge palettes.
    pub fn write_pose(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &mut SceneGeometry,
        pose: &ScenePose,
    ) -> Result<(), SceneError> {
        for (mesh, palette, max_joint) in &geometry.joint_use {
            let Some(matrices) = pose.palettes.get(*palette) else {
                return Err(SceneError::MissingPalette {
                    mesh: mesh.clone(),
                    palette: *palette,
                    available: pose.palettes.len(),
                });
            };
            if let Some(joint) = *max_joint {
                if joint as usize >= matrices.len() {
                    return Err(SceneError::JointOutOfRange {
                        mesh: mesh.clone(),
                        joint,
                        palette: *palette,
                        len: matrices.len(),
                    });
                }
            }
        }
        geometry.scratch.clear();
        geometry.scratch_offsets.clear();
        for matrices in &pose.palettes {
            let offset = u32::try_from(geometry.scratch.len()).map_err(|_| SceneError::TooLarge {
                what: "the pose's palettes",
                bytes: geometry.scratch.len() as u64 * 64,
                max: u64::from(u32::MAX),
            })?;
            geometry.scratch_offsets.push(offset);
            geometry.scratch.extend_from_slice(matrices);
        }
        if geometry.scratch.is_empty() {
            geometry.scratch.push(Mat4::IDENTITY);
        }
        if geometry.scratch_offsets.is_empty() {
            geometry.scratch_offsets.push(0);
        }
        let palette_bytes = geometry.scratch.len() as u64 * 64;
        let offset_bytes = geometry.scratch_offsets.len() as u64 * 4;
        let max = device.limits().max_storage_buffer_binding_size;
        if palette_bytes > max {
            return Err(SceneError::TooLarge { what: "the pose's palettes", bytes: palette_bytes, max });
        }
        if palette_bytes > geometry.palette.size() || offset_bytes > geometry.palette_offsets.size() {
            geometry.palette = palette_buffer(device, geometry.scratch.len().next_power_of_two());
            geometry.palette_offsets =
                offsets_buffer(device, geometry.scratch_offsets.len().next_power_of_two());
            geometry.bind_group = self.bind_group(
                device,
                &geometry.params,
                &geometry.vertices,
                &geometry.palette,
                &geometry.palette_offsets,
                &geometry.positions,
                &geometry.normals,
            );
        }
        queue.write_buffer(&geometry.palette, 0, bytemuck::cast_slice(&geometry.scratch));
        queue.write_buffer(&geometry.palette_offsets, 0, bytemuck::cast_slice(&geometry.scratch_offsets));
        let params = GpuSkinParams {
            vertex_count: geometry.vertex_count,
            matrix_count: u32::try_from(geometry.scratch.len()).unwrap_or(u32::MAX),
            palette_count: u32::try_from(geometry.scratch_offsets.len()).unwrap_or(u32::MAX),
            _pad: 0,
        };
        queue.write_buffer(&geometry.params, 0, bytemuck::bytes_of(&params));
        Ok(())
    }

    /// Encodes the skinning dispatch (nothing for an empty scene).
    pub fn encode(&self, rec: &mut Recorder<'_>, geometry: &SceneGeometry) {
        if geometry.vertex_count == 0 {
            return;
        }
        let mut pass = rec.compute_pass(pass_labels::SKINNING);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &geometry.bind_group, &[]);
        let groups = geometry.vertex_count.div_ceil(WORKGROUP_SIZE);
        // Stay within the 65535 workgroups per dimension that every device allows.
        let x = groups.min(65_535);
        pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
    }
}

impl SceneGeometry {
    /// GPU bytes of all buffers.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        [
            &self.positions,
            &self.normals,
            &self.uvs,
            &self.indices,
            &self.vertices,
            &self.params,
            &self.palette,
            &self.palette_offsets,
        ]
        .iter()
        .map(|b| b.size())
        .sum()
    }
}

/// The GPU form of a vertex: weights normalized to sum 1 (a vertex without weights is
/// bound rigidly to joint 0), unused joints set to 0.
fn skin_vertex(v: &proxygi_scene::SkinnedVertex, palette: usize) -> GpuSkinVertex {
    let sum: f32 = v.weights.iter().sum();
    let (joints, weights) = if sum > 0.0 {
        let mut joints = v.joints;
        let mut weights = v.weights.map(|w| w / sum);
        for (j, w) in joints.iter_mut().zip(&mut weights) {
            if *w == 0.0 {
                *j = 0;
            }
        }
        (joints, weights)
    } else {
        ([0; 4], [1.0, 0.0, 0.0, 0.0])
    };
    GpuSkinVertex {
        position: v.position.to_array(),
        palette: u32::try_from(palette).unwrap_or(u32::MAX),
        normal: v.normal.to_array(),
        _pad: 0,
        joints,
        weights,
    }
}

fn validate_mesh(mesh: &RenderMesh) -> Result<(), SceneError> {
    if !mesh.indices.len().is_multiple_of(3) {
        return Err(SceneError::PartialTriangle { mesh: mesh.name.clone(), count: mesh.indices.len() });
    }
    if let Some(&index) = mesh.indices.iter().find(|&&i| i as usize >= mesh.vertices.len()) {
        return Err(SceneError::IndexOutOfRange {
            mesh: mesh.name.clone(),
            index,
            vertex_count: mesh.vertices.len(),
        });
    }
    let finite = |v: &proxygi_scene::SkinnedVertex| {
        v.position.is_finite()
            && v.normal.is_finite()
            && v.uv.is_finite()
            && v.weights.iter().all(|w| w.is_finite() && *w >= 0.0)
    };
    if let Some(vertex) = mesh.vertices.iter().position(|v| !finite(v)) {
        return Err(SceneError::NonFiniteVertex { mesh: mesh.name.clone(), vertex });
    }
    Ok(())
}

fn too_large(vertices: &[GpuSkinVertex]) -> SceneError {
    SceneError::TooLarge {
        what: "the scene's vertices",
        bytes: vertices.len() as u64 * std::mem::size_of::<GpuSkinVertex>() as u64,
        max: u64::from(u32::MAX),
    }
}

fn palette_buffer(device: &wgpu::Device, matrices: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("skinning::palette"),
        size: matrices.max(1) as u64 * 64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn offsets_buffer(device: &wgpu::Device, palettes: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("skinning::palette_offsets"),
        size: palettes.max(1) as u64 * 4,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}
