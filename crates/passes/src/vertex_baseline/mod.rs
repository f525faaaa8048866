//! The vertex-based baseline of PG07 Fig. 6 (the SHEXP method of Ren et al. 2006) on the GPU,
//! on the same device as the image-space technique, for a same-device comparison.
//!
//! ```text
//!  ReceiverMesh (positions, normals, albedo) + proxies
//!        |
//!  vertex.shade (compute): per vertex, shade_from_scratch over all proxies:
//!        coverage oracle, replacement rules, sum of rotated log visibilities,
//!        HYB exp*, O_p . Ltilde(N), xi_p sum_i rho_i/pi I_i . H(N)      PG07 eq. 4, 10, 12-17
//!        |
//!  vertex.raster (render): the mesh with per-vertex irradiance interpolated (Gouraud)
//!        into direct, indirect, position, normal (display resolution)
//! ```
//!
//! The per-vertex shader is the accumulation's own `shade_from_scratch` (`accumulate/shade.wgsl`
//! with its snippets, included, not copied), itself a port of `proxygi_core::shader::shade_point`:
//! both methods shade a point identically, so their images differ only in where the shading
//! is sampled (mesh vertices against receiver-buffer texels). The vertex method evaluates
//! every proxy at every vertex (SHEXP's per-vertex loop; no splatting, no sphere-of-influence
//! culling beyond the oracle's test).
//!
//! The uniforms, the proxy list, the shader assembly and the operator specialization (the
//! pipeline constant `INDIRECT_OPERATOR`) are the accumulation's own (`accumulate::gpu_data`,
//! `accumulate::shader`). Its proxies re-radiate the unshadowed environment, as in SHEXP and
//! PG07, whatever `ShadeParams::bounce` says ([`baseline_params`]).

use glam::{UVec2, Vec3};
use proxygi_core::bounce::Bounce;
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams, ShadingTables};
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::receiver_mesh::ReceiverMesh;

use crate::accumulate::gpu_data::{object_id, GpuParams};
use crate::accumulate::{shader, AccumulationMode};
use crate::bindings::{storage_buffer, LayoutSpec};
use crate::error::{scoped, OutputError, RenderError, SceneError, SettingsError};
use crate::overrides::Specialization;
use crate::pass_labels;
use crate::pipeline_cache::PipelineCache;
use crate::readback;
use crate::receivers::{surface_pipeline, SurfacePipeline, DEPTH_FORMAT};
use crate::shading_inputs::ShadingInputs;
use crate::timing::PassTimer;
use crate::view::FrameView;

const SHADER: &str = include_str!("vertex_baseline.wgsl");

/// Format of the four output targets.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Invocations per workgroup of `shade_vertices` (`SHADE_GROUP` of `shade.wgsl`).
const WORKGROUP: u32 = 64;

/// The full WGSL source of the baseline: the accumulation's snippets, then
/// `vertex_baseline.wgsl`.
#[must_use]
pub fn shader_source() -> String {
    shader::source(&[SHADER])
}

/// Group 1 of the per-vertex shading: the mesh's positions and normals, the shades written.
pub(crate) fn mesh_layout() -> LayoutSpec {
    let read = storage_buffer(true);
    LayoutSpec::sequential(
        "vertex_baseline::mesh_layout",
        wgpu::ShaderStages::COMPUTE,
        &[read, read, storage_buffer(false)],
    )
}

/// `VertexShade` of `vertex_baseline.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct GpuVertexShade {
    pub direct: [f32; 4],
    pub indirect: [f32; 4],
}

const SHADE_STRIDE: u64 = std::mem::size_of::<GpuVertexShade>() as u64;

/// One vertex's irradiance as the GPU computed it (the units of
/// `proxygi_core::shader::PointShade`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VertexShade {
    /// Shadowed direct irradiance `O_p . Ltilde(N)`.
    pub direct: Vec3,
    /// Indirect irradiance `xi_p sum_i rho_i/pi I_i . H(N)`.
    pub indirect: Vec3,
}

/// The four display-resolution outputs and the depth buffer.
struct Targets {
    size: UVec2,
    colour: [wgpu::Texture; 4],
    views: [wgpu::TextureView; 4],
    depth: wgpu::TextureView,
}

impl Targets {
    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        let make =
            |label: &str, format, usage| crate::gpu::texture_2d(device, label, size, format, usage, &[]);
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let colour = ["direct", "indirect", "position", "normal"]
            .map(|name| make(&format!("vertex_baseline.{name}"), FORMAT, usage));
        let views = std::array::from_fn(|i| colour[i].create_view(&wgpu::TextureViewDescriptor::default()));
        let depth = make("vertex_baseline.depth", DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT)
            .create_view(&wgpu::TextureViewDescriptor::default());
        Self { size, colour, views, depth }
    }
}

/// The receiver mesh on the GPU.
struct MeshBuffers {
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    albedo: wgpu::Buffer,
    indices: wgpu::Buffer,
    shades: wgpu::Buffer,
    vertex_count: u32,
    index_count: u32,
}

/// The vertex-based baseline: pipelines, the receiver mesh, its per-vertex shading and the
/// rasterized layers of the latest frame.
pub struct VertexBaseline {
    inputs: ShadingInputs,
    params: ShadeParams,
    mesh: MeshBuffers,
    mesh_group: wgpu::BindGroup,
    module: wgpu::ShaderModule,
    shade_layout: wgpu::PipelineLayout,
    /// The per-vertex shading pipeline per indirect operator, built on first use.
    shade_pipelines: PipelineCache<wgpu::ComputePipeline>,
    raster_pipeline: wgpu::RenderPipeline,
    targets: Targets,
    timer: PassTimer,
}

/// `params` with the proxies re-radiating the unshadowed environment (SHEXP's and PG07's
/// model; the baseline has no ground planes to shadow them with) and the transfer `lighting`
/// has (the table is sampled only where it made one).
fn baseline_params(params: &ShadeParams, lighting: &Lighting) -> ShadeParams {
    ShadeParams { bounce: Bounce::Unshadowed, transfer: lighting.transfer(), ..*params }
}

/// The largest storage-buffer binding the device allows, bytes.
fn storage_limit(device: &wgpu::Device) -> u64 {
    let limits = device.limits();
    limits.max_storage_buffer_binding_size.min(limits.max_buffer_size)
}

impl VertexBaseline {
    /// Uploads `mesh` and builds the pipelines for frames of `size` pixels, shading with
    /// `params` and `lighting`. `tables` are the unclamped tables of
    /// `proxygi_tables::generate`; they are smoothly clamped here for `params` (see
    /// [`Self::shading_tables`]).
    ///
    /// # Errors
    /// [`SceneError::TooLarge`] for a mesh beyond the device's buffer limits, an empty
    /// mesh or size ([`SettingsError::InvalidSize`]), and [`RenderError::Device`] for GPU errors.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &ReceiverMesh,
        tables: &ShadingTables,
        params: &ShadeParams,
        lighting: &Lighting,
        size: UVec2,
    ) -> Result<Self, RenderError> {
        let params = &baseline_params(params, lighting);
        let max = device.limits().max_texture_dimension_2d;
        if size.x == 0 || size.y == 0 || size.x > max || size.y > max {
            return Err(SettingsError::InvalidSize { width: size.x, height: size.y, max }.into());
        }
        let limit = storage_limit(device);
        let bytes = mesh.vertex_count() as u64 * SHADE_STRIDE;
        if bytes > limit || mesh.vertex_count() > u32::MAX as usize || mesh.indices.len() > u32::MAX as usize
        {
            return Err(SceneError::TooLarge { what: "the receiver mesh", bytes, max: limit }.into());
        }
        scoped(device, "building the vertex baseline", || {
            use wgpu::util::DeviceExt;
            // The accumulation's group 0: the same `common.wgsl` bindings.
            let mut inputs = ShadingInputs::new(device, queue, tables, params);
            inputs.set_params(device, queue, params, lighting);
            let globals_layout = inputs.layout();
            let mesh_layout = mesh_layout().create(device);
            let vec4s = |label, values: &[Vec3], w: f32, usage| {
                let data: Vec<[f32; 4]> = values.iter().map(|v| v.extend(w).to_array()).collect();
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: bytemuck::cast_slice(&data),
                    usage,
                })
            };
            let vertex_storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX;
            let buffers = MeshBuffers {
                // w: the vertex's object id, for the receiver-aware rules.
                positions: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("vertex_baseline::positions"),
                    contents: bytemuck::cast_slice(
                        &mesh
                            .positions
                            .iter()
                            .zip(&mesh.objects)
                            .map(|(p, &object)| p.extend(object_id(object)).to_array())
                            .collect::<Vec<_>>(),
                    ),
                    usage: vertex_storage,
                }),
                normals: vec4s("vertex_baseline::normals", &mesh.normals, 0.0, vertex_storage),
                albedo: vec4s("vertex_baseline::albedo", &mesh.albedo, 1.0, wgpu::BufferUsages::VERTEX),
                indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("vertex_baseline::indices"),
                    contents: bytemuck::cast_slice(&mesh.indices),
                    usage: wgpu::BufferUsages::INDEX,
                }),
                shades: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("vertex_baseline::shades"),
                    size: (mesh.vertex_count() as u64).max(1) * SHADE_STRIDE,
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::VERTEX
                        | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                // Checked against u32::MAX in `new`.
                vertex_count: mesh.vertex_count() as u32,
                index_count: mesh.indices.len() as u32,
            };
            let mesh_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("vertex_baseline::mesh"),
                layout: &mesh_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: buffers.positions.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: buffers.normals.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: buffers.shades.as_entire_binding() },
                ],
            });

            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("vertex_baseline::shader"),
                source: wgpu::ShaderSource::Wgsl(shader_source().into()),
            });
            let shade_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("vertex_baseline::shade_layout"),
                bind_group_layouts: &[Some(globals_layout), Some(&mesh_layout)],
                immediate_size: 0,
            });
            let raster_pipeline = Self::raster_pipeline(device, &module, globals_layout);
            Ok(Self {
                inputs,
                params: *params,
                mesh: buffers,
                mesh_group,
                module,
                shade_layout,
                shade_pipelines: PipelineCache::default(),
                raster_pipeline,
                targets: Targets::new(device, size),
                timer: PassTimer::new(device, queue),
            })
        })
    }

    fn raster_pipeline(
        device: &wgpu::Device,
        module: &wgpu::ShaderModule,
        globals_layout: &wgpu::BindGroupLayout,
    ) -> wgpu::RenderPipeline {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("vertex_baseline::raster_layout"),
            bind_group_layouts: &[Some(globals_layout)],
            immediate_size: 0,
        });
        let vec4_at = |location| {
            [wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x4,
                offset: 0,
                shader_location: location,
            }]
        };
        let (position, normal, albedo) = (vec4_at(0), vec4_at(1), vec4_at(2));
        let shade = wgpu::vertex_attr_array![3 => Float32x4, 4 => Float32x4];
        let per_vertex = |stride, attributes| {
            Some(wgpu::VertexBufferLayout {
                array_stride: stride,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes,
            })
        };
        let buffers = [
            per_vertex(16, &position[..]),
            per_vertex(16, &normal[..]),
            per_vertex(16, &albedo[..]),
            per_vertex(SHADE_STRIDE, &shade[..]),
        ];
        let target =
            Some(wgpu::ColorTargetState { format: FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL });
        // As the image-space method's receivers: two-sided, depth-tested.
        surface_pipeline(
            device,
            SurfacePipeline {
                label: "vertex_baseline::raster_pipeline",
                layout: &layout,
                module,
                entry_points: ("raster_vs", "raster_fs"),
            },
            &buffers,
            &[target.clone(), target.clone(), target.clone(), target],
        )
    }

    /// New parameters and lighting; the tables are re-clamped and re-uploaded when the
    /// clamping changes.
    pub fn set_params(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: &ShadeParams,
        lighting: &Lighting,
    ) {
        let params = baseline_params(params, lighting);
        self.inputs.set_params(device, queue, &params, lighting);
        self.params = params;
    }

    /// The tables on the GPU (clamped for the current parameters): the ones a CPU
    /// reference must shade with to match.
    #[must_use]
    pub fn shading_tables(&self) -> &ShadingTables {
        self.inputs.shading_tables()
    }

    /// Vertices shaded per frame.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.mesh.vertex_count as usize
    }

    /// Shades every vertex with `proxies` and rasterizes the mesh through `view`
    /// (reallocating the targets when `view.size` changed), then submits. GPU times arrive
    /// with [`Self::wait_timings`].
    ///
    /// # Errors
    /// [`crate::error::FrameError::TooManyProxies`] for a proxy list beyond one storage binding, and
    /// [`RenderError::Device`] for GPU errors.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        proxies: &[Proxy],
        view: &FrameView,
    ) -> Result<(), RenderError> {
        scoped(device, "rendering the vertex baseline", || {
            let count = self.inputs.upload_proxies(device, queue, proxies, &[])?;
            if view.size != self.targets.size {
                self.targets = Targets::new(device, view.size);
            }
            let params = GpuParams::new(
                &self.params,
                &AccumulationMode::default(),
                view.clip_from_world,
                (count, self.inputs.far_cluster_count()),
                1,
                0.0,
            );
            self.inputs.write_params(queue, &params);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("vertex_baseline::frame"),
            });
            self.encode(device, &mut encoder);
            self.timer.resolve(&mut encoder);
            queue.submit([encoder.finish()]);
            Ok(())
        })
    }

    fn encode(&mut self, device: &wgpu::Device, encoder: &mut wgpu::CommandEncoder) {
        let (layout, module) = (&self.shade_layout, &self.module);
        let pipeline = self.shade_pipelines.get(Specialization::shading(&self.params), |key| {
            crate::gpu::create_compute_pipeline(
                device,
                &wgpu::ComputePipelineDescriptor {
                    label: Some("vertex_baseline::shade_pipeline"),
                    layout: Some(layout),
                    module,
                    entry_point: Some("shade_vertices"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &key.constants(),
                        ..Default::default()
                    },
                    cache: None,
                },
            )
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(pass_labels::VERTEX_SHADE),
                timestamp_writes: self.timer.compute_writes(pass_labels::VERTEX_SHADE),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, self.inputs.bind_group(), &[]);
            pass.set_bind_group(1, &self.mesh_group, &[]);
            pass.dispatch_workgroups(self.mesh.vertex_count.div_ceil(WORKGROUP), 1, 1);
        }
        let clear = |view| Some(crate::gpu::clear_attachment(view));
        let attachments: Vec<_> = self.targets.views.iter().map(clear).collect();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(pass_labels::VERTEX_RASTER),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.render_writes(pass_labels::VERTEX_RASTER),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.raster_pipeline);
        pass.set_bind_group(0, self.inputs.bind_group(), &[]);
        pass.set_vertex_buffer(0, self.mesh.positions.slice(..));
        pass.set_vertex_buffer(1, self.mesh.normals.slice(..));
        pass.set_vertex_buffer(2, self.mesh.albedo.slice(..));
        pass.set_vertex_buffer(3, self.mesh.shades.slice(..));
        pass.set_index_buffer(self.mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.mesh.index_count, 0, 0..1);
    }

    /// Blocks until the latest frame's timestamps are read: `vertex.shade` and
    /// `vertex.raster`, milliseconds (empty without `TIMESTAMP_QUERY`).
    pub fn wait_timings(&mut self, device: &wgpu::Device) -> Vec<(String, f64)> {
        self.timer.read_ms(device)
    }

    /// The latest frame's per-vertex irradiance, in the mesh's vertex order.
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn read_vertex_shades(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<VertexShade>, OutputError> {
        let bytes = readback::read_buffer(device, queue, &self.mesh.shades, "the vertex shades")?;
        let shades: Vec<GpuVertexShade> = bytemuck::pod_collect_to_vec(&bytes);
        Ok(shades
            .iter()
            .take(self.vertex_count())
            .map(|s| VertexShade {
                direct: Vec3::new(s.direct[0], s.direct[1], s.direct[2]),
                indirect: Vec3::new(s.indirect[0], s.indirect[1], s.indirect[2]),
            })
            .collect())
    }

    /// The latest frame as [`FrameLayers`] (row 0 at the top): direct, indirect, their
    /// sum, position, normal, coverage, and beauty `albedo/pi (direct + indirect)`; zero
    /// on the background.
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn read_layers(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<FrameLayers, OutputError> {
        let [direct, indirect, position, normal] = &self.targets.colour;
        let direct = readback::read_rgba32f(device, queue, direct, "the vertex method's direct light")?;
        let indirect = readback::read_rgba32f(device, queue, indirect, "the vertex method's indirect light")?;
        let position = readback::read_rgba32f(device, queue, position, "the vertex method's positions")?;
        let normal = readback::read_rgba32f(device, queue, normal, "the vertex method's normals")?;
        let size = self.targets.size;
        let mut layers = FrameLayers::zeroed(size.x, size.y);
        for i in 0..layers.pixel_count() {
            if normal[i].w <= 0.5 {
                continue;
            }
            let albedo = Vec3::new(direct[i].w, indirect[i].w, position[i].w);
            let (d, e) = (direct[i].truncate(), indirect[i].truncate());
            layers.alpha[i] = 1.0;
            layers.direct[i] = d;
            layers.indirect[i] = e;
            layers.irradiance[i] = d + e;
            layers.beauty[i] = albedo * std::f32::consts::FRAC_1_PI * (d + e);
            layers.position[i] = position[i].truncate();
            layers.normal[i] = normal[i].truncate();
        }
        Ok(layers)
    }
}
