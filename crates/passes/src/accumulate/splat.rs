//! What the two splat passes share (PG07 section 4.1): the bounding mesh on the GPU, the
//! pipeline state that makes the coverage oracle robust (back faces, no depth test,
//! `z = w/2`; see [`super::bounding_mesh`]) and the instanced draw.

use wgpu::util::DeviceExt;

use super::bounding_mesh::BoundingMesh;
use super::fullscreen::Geometry;
use super::gpu_data::GpuProxy;
use crate::bindings::LayoutSpec;

/// Group 1 of both splats: the receivers' position and normal-depth.
pub(crate) fn receivers_layout() -> LayoutSpec {
    LayoutSpec::textures("splat::receivers_layout", 2)
}

/// The bounding mesh's vertex and index buffers.
#[derive(Debug)]
pub(crate) struct SplatMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl SplatMesh {
    pub fn new(device: &wgpu::Device) -> Self {
        let mesh = BoundingMesh::icosphere();
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("splat::mesh_vertices"),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("splat::mesh_indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self { vertices, indices, index_count: mesh.indices.len() as u32 }
    }

    /// Draws `count` instances, one per proxy of `proxies` (a [`GpuProxy`] buffer).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, proxies: &wgpu::Buffer, count: u32) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, proxies.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint16);
        pass.draw_indexed(0..self.index_count, 0, 0..count);
    }
}

const MESH_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];

/// Mesh positions in slot 0 and one [`GpuProxy`] per instance in slot 1.
static BUFFERS: [Option<wgpu::VertexBufferLayout<'static>>; 2] = [
    Some(wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &MESH_ATTRIBUTES,
    }),
    Some(wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<GpuProxy>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &GpuProxy::INSTANCE_ATTRIBUTES,
    }),
];

/// The splats' geometry: vertex `vs`, the bounding mesh instanced per proxy ([`BUFFERS`]),
/// back faces only.
pub(crate) fn geometry() -> Geometry<'static> {
    let primitive = wgpu::PrimitiveState {
        topology: wgpu::PrimitiveTopology::TriangleList,
        strip_index_format: None,
        front_face: wgpu::FrontFace::Ccw,
        // Back faces only: exactly one per covered pixel, the eye inside or not.
        cull_mode: Some(wgpu::Face::Front),
        unclipped_depth: false,
        polygon_mode: wgpu::PolygonMode::Fill,
        conservative: false,
    };
    Geometry { vertex_entry: "vs", buffers: &BUFFERS, primitive }
}

/// What both splats draw with: group 0 and the receivers (group 1), the bounding mesh, and
/// `count` proxies as its instances.
pub(crate) struct SplatFrame<'a> {
    pub globals: &'a wgpu::BindGroup,
    pub receivers: &'a wgpu::BindGroup,
    pub mesh: &'a SplatMesh,
    pub proxies: &'a wgpu::Buffer,
    pub count: u32,
}

impl SplatFrame<'_> {
    /// Draws the instanced bounding meshes with `pipeline` into `pass`.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, self.globals, &[]);
        pass.set_bind_group(1, self.receivers, &[]);
        self.mesh.draw(pass, self.proxies, self.count);
    }
}
