//! Receiver setup (PG07 section 4): rasterize every mesh, depth-tested, into world
//! position and `(N_p, z_p)` buffers at display resolution, plus albedo, and the
//! receiver-buffer resolution's receivers: reduced from the display buffers
//! ([`CoarseReceivers::Reduce`], `reduce.wgsl`: the display pixel nearest each cell's
//! centre) or rasterized at that resolution directly ([`CoarseReceivers::Raster`], so receiver
//! texels sample the surfaces at their own centres, as PG07 does).

pub(crate) mod materials;
mod targets;

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use proxygi_scene::RenderMesh;

pub use materials::SceneMaterials;
pub use targets::{
    receiver_from_display_clip, receiver_size, ReceiverSet, ReceiverTargets, ALBEDO_FORMAT, DEPTH_FORMAT,
    RECEIVER_FORMAT,
};

use crate::bindings::{storage_texture, texture, LayoutSpec, FLOAT_TEXTURE, UNIFORM};
use crate::frame::Recorder;
use crate::pass_labels;
use crate::settings::CoarseReceivers;
use crate::skinning::{SceneGeometry, SKINNED_STRIDE};
use crate::view::FrameView;

/// `Camera` in receivers.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct GpuCamera {
    pub clip_from_world: [f32; 16],
    pub eye: [f32; 4],
    pub view_dir: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<GpuCamera>() == 96);

impl GpuCamera {
    fn new(clip_from_world: Mat4, eye: Vec3, view_dir: Vec3) -> Self {
        Self {
            clip_from_world: clip_from_world.to_cols_array(),
            eye: eye.extend(1.0).to_array(),
            view_dir: view_dir.extend(0.0).to_array(),
        }
    }
}

/// One camera uniform and its bind group.
struct CameraBinding {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// The receiver rasterization pipelines.
pub struct ReceiverPass {
    material_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    display_pipeline: wgpu::RenderPipeline,
    coarse_pipeline: wgpu::RenderPipeline,
    display_camera: CameraBinding,
    coarse_camera: CameraBinding,
    reduce: ReducePass,
}

/// How receiver surfaces are rasterized (here and by the vertex baseline): triangle lists,
/// two-sided, as open meshes (planes) are seen from both sides.
pub(crate) const SURFACE_PRIMITIVES: wgpu::PrimitiveState = wgpu::PrimitiveState {
    topology: wgpu::PrimitiveTopology::TriangleList,
    strip_index_format: None,
    front_face: wgpu::FrontFace::Ccw,
    cull_mode: None,
    unclipped_depth: false,
    polygon_mode: wgpu::PolygonMode::Fill,
    conservative: false,
};

/// What names a surface pipeline.
pub(crate) struct SurfacePipeline<'a> {
    pub label: &'a str,
    pub layout: &'a wgpu::PipelineLayout,
    pub module: &'a wgpu::ShaderModule,
    /// The vertex and fragment entry points.
    pub entry_points: (&'a str, &'a str),
}

/// A pipeline rasterizing receiver surfaces ([`SURFACE_PRIMITIVES`], [`surface_depth`]) from
/// `buffers` into `targets` (here and in the vertex baseline).
pub(crate) fn surface_pipeline(
    device: &wgpu::Device,
    names: SurfacePipeline<'_>,
    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
    targets: &[Option<wgpu::ColorTargetState>],
) -> wgpu::RenderPipeline {
    crate::gpu::create_render_pipeline(
        device,
        &wgpu::RenderPipelineDescriptor {
            label: Some(names.label),
            layout: Some(names.layout),
            vertex: wgpu::VertexState {
                module: names.module,
                entry_point: Some(names.entry_points.0),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers,
            },
            primitive: SURFACE_PRIMITIVES,
            depth_stencil: Some(surface_depth()),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: names.module,
                entry_point: Some(names.entry_points.1),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets,
            }),
            multiview_mask: None,
            cache: None,
        },
    )
}

/// The depth test of receiver surfaces: nearest wins, written.
pub(crate) fn surface_depth() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// The clip-space translation moving display position `x` to `x - offset` pixels along each
/// axis (so that texel centres placed at `(i + 1/2) k` land on the samples at
/// `(i + 1/2) k + offset`).
fn display_shift(display: glam::UVec2, offset: f32) -> Mat4 {
    let d = display.as_vec2();
    // NDC x grows with the pixel column, NDC y shrinks with the row; in clip units (times w).
    let mut m = Mat4::IDENTITY;
    m.w_axis.x = -2.0 * offset / d.x;
    m.w_axis.y = 2.0 * offset / d.y;
    m
}

/// Group 0 of the receivers' rasterization: the camera.
pub(crate) fn camera_layout() -> LayoutSpec {
    LayoutSpec::sequential("receivers::camera_layout", wgpu::ShaderStages::VERTEX_FRAGMENT, &[UNIFORM])
}

/// Group 1 of the receivers' rasterization: a mesh's material, albedo texture and sampler.
pub(crate) fn material_layout() -> LayoutSpec {
    LayoutSpec::sequential(
        "receivers::material_layout",
        wgpu::ShaderStages::FRAGMENT,
        &[
            UNIFORM,
            texture(wgpu::TextureSampleType::Float { filterable: true }),
            wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        ],
    )
}

/// Group 0 of the reduction: its scale, the display's position and normal-depth, the coarse
/// ones written.
pub(crate) fn reduce_layout() -> LayoutSpec {
    let storage = storage_texture(RECEIVER_FORMAT);
    LayoutSpec::sequential(
        "receivers::reduce_layout",
        wgpu::ShaderStages::COMPUTE,
        &[UNIFORM, FLOAT_TEXTURE, FLOAT_TEXTURE, storage, storage],
    )
}

/// The reduction of the display receivers to the receiver buffer (`reduce.wgsl`).
struct ReducePass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// `Reduce` of reduce.wgsl: the scale k, padded to 16 bytes.
    params: wgpu::Buffer,
}

impl ReducePass {
    fn new(device: &wgpu::Device) -> Self {
        let layout = reduce_layout().create(device);
        let pipeline = crate::gpu::compute_pipeline(
            device,
            "receivers::reduce_pipeline",
            &device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("receivers::reduce_pipeline_layout"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            }),
            &device.create_shader_module(wgpu::include_wgsl!("reduce.wgsl")),
            "reduce_receivers",
            &[],
        );
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("receivers::reduce_params"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self { layout, pipeline, params }
    }

    /// `coarse` reduced from `display` (its scale written by [`ReceiverPass::place`]).
    fn encode(&self, rec: &mut Recorder<'_>, display: &ReceiverTargets, coarse: &ReceiverTargets) {
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let bind_group = rec.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("receivers::reduce"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                view(1, &display.position_view),
                view(2, &display.normal_depth_view),
                view(3, &coarse.position_view),
                view(4, &coarse.normal_depth_view),
            ],
        });
        let mut pass = rec.compute_pass(pass_labels::RECEIVERS_REDUCE);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(coarse.size.x.div_ceil(8), coarse.size.y.div_ceil(8), 1);
    }
}

impl ReceiverPass {
    /// Compiles receivers.wgsl into the display and receiver-buffer pipelines.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::include_wgsl!("receivers.wgsl"));
        let camera_layout = camera_layout().create(device);
        let material_layout = material_layout().create(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("receivers::pipeline_layout"),
            bind_group_layouts: &[Some(&camera_layout), Some(&material_layout)],
            immediate_size: 0,
        });
        let vec4_layout = |location| wgpu::VertexBufferLayout {
            array_stride: SKINNED_STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: match location {
                0 => &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x4,
                    offset: 0,
                    shader_location: 0,
                }],
                _ => &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x4,
                    offset: 0,
                    shader_location: 1,
                }],
            },
        };
        let buffers = [
            Some(vec4_layout(0)),
            Some(vec4_layout(1)),
            Some(wgpu::VertexBufferLayout {
                array_stride: 8,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x2,
                    offset: 0,
                    shader_location: 2,
                }],
            }),
        ];
        let target =
            |format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL });
        let display_targets = [target(RECEIVER_FORMAT), target(RECEIVER_FORMAT), target(ALBEDO_FORMAT)];
        let coarse_targets = [target(RECEIVER_FORMAT), target(RECEIVER_FORMAT)];
        let pipeline = |label, entry_point, targets: &[Option<wgpu::ColorTargetState>]| {
            surface_pipeline(
                device,
                SurfacePipeline {
                    label,
                    layout: &layout,
                    module: &module,
                    entry_points: ("vs", entry_point),
                },
                &buffers,
                targets,
            )
        };
        let display_pipeline = pipeline("receivers::display_pipeline", "fs_display", &display_targets);
        let coarse_pipeline = pipeline("receivers::coarse_pipeline", "fs_coarse", &coarse_targets);
        let camera = |label| {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: std::mem::size_of::<GpuCamera>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &camera_layout,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
            });
            CameraBinding { buffer, bind_group }
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("receivers::albedo_sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        Self {
            material_layout,
            sampler,
            display_pipeline,
            coarse_pipeline,
            display_camera: camera("receivers::display_camera"),
            coarse_camera: camera("receivers::coarse_camera"),
            reduce: ReducePass::new(device),
        }
    }

    /// Uploads the albedo of `meshes`.
    #[must_use]
    pub fn upload_materials(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        meshes: &[RenderMesh],
    ) -> SceneMaterials {
        SceneMaterials::new(device, queue, &self.material_layout, &self.sampler, meshes)
    }

    /// GPU bytes of the uniforms.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        self.display_camera.buffer.size() + self.coarse_camera.buffer.size() + self.reduce.params.size()
    }

    /// Places this frame's receivers: `display` seen through `view`, and `coarse` (when the
    /// frame has a receiver buffer) made by `source` from it, each recording the transform its
    /// texels correspond to; writes the cameras and the reduction's scale.
    pub fn place(
        &self,
        queue: &wgpu::Queue,
        view: &FrameView,
        display: &mut ReceiverTargets,
        coarse: Option<(&mut ReceiverTargets, CoarseReceivers)>,
    ) {
        display.clip_from_world = view.clip_from_world;
        let camera = GpuCamera::new(display.clip_from_world, view.eye, view.view_dir);
        queue.write_buffer(&self.display_camera.buffer, 0, bytemuck::bytes_of(&camera));
        let Some((coarse, source)) = coarse else { return };
        // Texel centres at display position (i + 1/2) k + sample_offset (`reduce.wgsl`).
        coarse.sample_offset = match source {
            CoarseReceivers::Reduce if coarse.scale % 2 == 0 => -0.5,
            CoarseReceivers::Reduce | CoarseReceivers::Raster => 0.0,
        };
        coarse.clip_from_world = receiver_from_display_clip(view.size, coarse.scale)
            * display_shift(view.size, coarse.sample_offset)
            * view.clip_from_world;
        match source {
            CoarseReceivers::Reduce => {
                queue.write_buffer(&self.reduce.params, 0, bytemuck::cast_slice(&[coarse.scale, 0, 0, 0]));
            }
            CoarseReceivers::Raster => {
                let camera = GpuCamera::new(coarse.clip_from_world, view.eye, view.view_dir);
                queue.write_buffer(&self.coarse_camera.buffer, 0, bytemuck::bytes_of(&camera));
            }
        }
    }

    /// `receivers.display`: rasterizes the skinned `geometry` into `display` (with albedo),
    /// placed by [`Self::place`].
    pub fn encode_display(
        &self,
        rec: &mut Recorder<'_>,
        geometry: &SceneGeometry,
        materials: &SceneMaterials,
        display: &ReceiverTargets,
    ) {
        let camera = &self.display_camera;
        self.draw(rec, geometry, materials, display, camera, pass_labels::RECEIVERS_DISPLAY);
    }

    /// `receivers.reduce` (from `display`) or `receivers.coarse` (rasterized from `geometry`)
    /// as `source` asks: fills `coarse`, placed by [`Self::place`].
    pub fn encode_coarse(
        &self,
        rec: &mut Recorder<'_>,
        geometry: &SceneGeometry,
        materials: &SceneMaterials,
        display: &ReceiverTargets,
        coarse: &ReceiverTargets,
        source: CoarseReceivers,
    ) {
        match source {
            CoarseReceivers::Reduce => self.reduce.encode(rec, display, coarse),
            CoarseReceivers::Raster => {
                let camera = &self.coarse_camera;
                self.draw(rec, geometry, materials, coarse, camera, pass_labels::RECEIVERS_COARSE);
            }
        }
    }

    fn draw(
        &self,
        rec: &mut Recorder<'_>,
        geometry: &SceneGeometry,
        materials: &SceneMaterials,
        targets: &ReceiverTargets,
        camera: &CameraBinding,
        label: &'static str,
    ) {
        let clear = |view| Some(crate::gpu::clear_attachment(view));
        let mut attachments = vec![clear(&targets.position_view), clear(&targets.normal_depth_view)];
        // Targets with albedo take the display pipeline (three outputs).
        let pipeline = match &targets.albedo_view {
            Some(albedo) => {
                attachments.push(clear(albedo));
                &self.display_pipeline
            }
            None => &self.coarse_pipeline,
        };
        let depth = wgpu::RenderPassDepthStencilAttachment {
            view: &targets.depth_view,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        };
        let mut pass = rec.render_pass(label, &attachments, Some(depth));
        if geometry.draws.is_empty() {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &camera.bind_group, &[]);
        pass.set_vertex_buffer(0, geometry.positions.slice(..));
        pass.set_vertex_buffer(1, geometry.normals.slice(..));
        pass.set_vertex_buffer(2, geometry.uvs.slice(..));
        pass.set_index_buffer(geometry.indices.slice(..), wgpu::IndexFormat::Uint32);
        for (draw, material) in geometry.draws.iter().zip(&materials.bind_groups) {
            if draw.index_count == 0 {
                continue;
            }
            pass.set_bind_group(1, material, &[]);
            pass.draw_indexed(draw.first_index..draw.first_index + draw.index_count, draw.base_vertex, 0..1);
        }
    }
}
