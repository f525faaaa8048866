//! The final image (PG07 eq. 10 times the diffuse BRDF): `albedo / pi * (direct +
//! indirect)` where a receiver exists, the environment behind (its equirect image when it
//! has one, else its SH radiance per view ray), then exposure (`2^EV`), the ACES filmic
//! tone map (Stephen Hill's fit) and sRGB encoding into an `Rgba8UnormSrgb` texture the
//! app shows and saves; a linear `Rgba32Float` beauty (unexposed radiance, `a` =
//! coverage) goes to the EXR.

use bytemuck::{Pod, Zeroable};
use glam::{UVec2, Vec3};
use proxygi_scene::Environment;

use crate::receivers::ReceiverTargets;
use crate::timing::PassTimer;
use crate::view::FrameView;

/// Format of [`CompositeTargets::beauty`].
pub const BEAUTY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of [`CompositeTargets::display`].
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// `Composite` in composite.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct GpuComposite {
    world_from_clip: [f32; 16],
    eye: [f32; 4],
    exposure_env: [f32; 4],
    size: [f32; 4],
    sh: [[f32; 4]; 16],
}

const _: () = assert!(std::mem::size_of::<GpuComposite>() == 368);

/// How the final image is made from the irradiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeSettings {
    /// Exposure in stops: the radiance is multiplied by `2^exposure_ev` before the tone map.
    pub exposure_ev: f32,
    /// Multiplier of the environment image's radiance (the SH passed to
    /// [`CompositePass::encode`] has it applied already).
    pub env_intensity: f32,
    /// Extra rotation of the environment image about +Y, degrees, on top of the scene's
    /// (the SH has it applied already).
    pub env_rotation_deg: f32,
    /// Draw the environment behind the receivers (else black).
    pub show_background: bool,
}

/// The composite's outputs at display resolution.
#[derive(Debug)]
pub struct CompositeTargets {
    pub size: UVec2,
    /// Linear radiance (`rgb`), coverage (`a`); `Rgba32Float`.
    pub beauty: wgpu::Texture,
    pub beauty_view: wgpu::TextureView,
    /// Tone-mapped, sRGB-encoded colour; `Rgba8UnormSrgb`.
    pub display: wgpu::Texture,
    pub display_view: wgpu::TextureView,
}

impl CompositeTargets {
    /// Allocates both targets.
    #[must_use]
    pub fn new(device: &wgpu::Device, size: UVec2) -> Self {
        let make = |label, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: size.x, height: size.y, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let beauty = make("composite.beauty", BEAUTY_FORMAT);
        let display = make("composite.display", DISPLAY_FORMAT);
        Self {
            size,
            beauty_view: beauty.create_view(&wgpu::TextureViewDescriptor::default()),
            display_view: display.create_view(&wgpu::TextureViewDescriptor::default()),
            beauty,
            display,
        }
    }

    /// GPU bytes of both targets.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        crate::gpu::texture_bytes(&self.beauty) + crate::gpu::texture_bytes(&self.display)
    }
}

/// The environment on the GPU: its equirect image (or a 1x1 stand-in) and SH.
pub struct EnvironmentTexture {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    has_image: bool,
    image_intensity: f32,
    rotation_rad: f32,
}

impl EnvironmentTexture {
    /// Uploads `env`'s image (`Rgba32Float`, filtered) when it has one.
    #[must_use]
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, env: &Environment) -> Self {
        let (width, height, texels) = match &env.image {
            Some(image) if image.width > 0 && image.height > 0 => (
                image.width,
                image.height,
                image.pixels.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect::<Vec<[f32; 4]>>(),
            ),
            _ => (1, 1, vec![[0.0; 4]]),
        };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("composite::environment"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(16 * width),
                rows_per_image: Some(height),
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        Self {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            texture,
            has_image: env.image.is_some(),
            image_intensity: env.intensity,
            rotation_rad: env.rotation_y_deg.to_radians(),
        }
    }

    /// GPU bytes of the image.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        crate::gpu::texture_bytes(&self.texture)
    }
}

/// The inputs the composite reads; the bind group is rebuilt when one of them changes.
#[derive(Clone, PartialEq)]
struct BoundInputs {
    position: wgpu::TextureView,
    albedo: wgpu::TextureView,
    direct: wgpu::TextureView,
    indirect: wgpu::TextureView,
    environment: wgpu::TextureView,
}

/// What pixels without a receiver show; the discriminants are composite.wgsl's pipeline
/// constant `BACKGROUND` (one pipeline each, built on first use).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Background {
    Black = 0,
    ShRadiance = 1,
    Image = 2,
}

/// The composite pipelines (one per background: black, SH radiance, image).
pub struct CompositePass {
    layout: wgpu::BindGroupLayout,
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: [Option<wgpu::RenderPipeline>; 3],
    sampler: wgpu::Sampler,
    uniform: wgpu::Buffer,
    bound: Option<(BoundInputs, wgpu::BindGroup)>,
}

impl CompositePass {
    /// Compiles composite.wgsl.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::include_wgsl!("composite.wgsl"));
        let texture = |binding, filterable| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite::bind_group_layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                texture(1, false),
                texture(2, false),
                texture(3, false),
                texture(4, false),
                // Filtering an Rgba32Float texture needs FLOAT32_FILTERABLE (required).
                texture(5, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 6,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("composite::pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("composite::environment_sampler"),
            // Longitude wraps, latitude clamps at the poles.
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("composite::uniform"),
            size: std::mem::size_of::<GpuComposite>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self { layout, module, pipeline_layout, pipelines: [None, None, None], sampler, uniform, bound: None }
    }

    /// The pipeline drawing `background`, built on first use.
    fn pipeline(&mut self, device: &wgpu::Device, background: Background) -> &wgpu::RenderPipeline {
        let (module, layout) = (&self.module, &self.pipeline_layout);
        self.pipelines[background as usize].get_or_insert_with(|| {
            let constants = [("BACKGROUND", f64::from(background as u32))];
            let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
            let target = |format| {
                Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })
            };
            crate::gpu::create_render_pipeline(
                device,
                &wgpu::RenderPipelineDescriptor {
                    label: Some("composite::pipeline"),
                    layout: Some(layout),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some("vs"),
                        compilation_options: options.clone(),
                        buffers: &[],
                    },
                    primitive: wgpu::PrimitiveState::default(),
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some("fs"),
                        compilation_options: options,
                        targets: &[target(BEAUTY_FORMAT), target(DISPLAY_FORMAT)],
                    }),
                    multiview_mask: None,
                    cache: None,
                },
            )
        })
    }

    /// GPU bytes of the uniform.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        self.uniform.size()
    }

    /// Draws the final image into `targets`.
    ///
    /// # Panics
    /// If `receivers` has no albedo target (it must be the display-resolution set).
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        view: &FrameView,
        receivers: &ReceiverTargets,
        irradiance: (&wgpu::TextureView, &wgpu::TextureView),
        environment: &EnvironmentTexture,
        sh: &[Vec3; 16],
        settings: &CompositeSettings,
        targets: &CompositeTargets,
        timer: &mut PassTimer,
    ) {
        let inputs = BoundInputs {
            position: receivers.position_view.clone(),
            albedo: receivers
                .albedo_view
                .clone()
                .expect("the composite reads the display receivers, which have albedo"),
            direct: irradiance.0.clone(),
            indirect: irradiance.1.clone(),
            environment: environment.view.clone(),
        };
        if self.bound.as_ref().is_none_or(|(bound, _)| *bound != inputs) {
            let bind_group = self.bind_group(device, &inputs);
            self.bound = Some((inputs, bind_group));
        }
        let rotation = environment.rotation_rad + settings.env_rotation_deg.to_radians();
        let uniform = GpuComposite {
            world_from_clip: view.world_from_clip.to_cols_array(),
            eye: view.eye.extend(1.0).to_array(),
            exposure_env: [
                settings.exposure_ev.exp2(),
                environment.image_intensity * settings.env_intensity,
                rotation.cos(),
                rotation.sin(),
            ],
            size: [targets.size.x as f32, targets.size.y as f32, 0.0, 0.0],
            sh: sh.map(|c| c.extend(0.0).to_array()),
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        let background = match (settings.show_background, environment.has_image) {
            (false, _) => Background::Black,
            (true, false) => Background::ShRadiance,
            (true, true) => Background::Image,
        };
        let pipeline = self.pipeline(device, background);
        let attachment = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("composite"),
            color_attachments: &[attachment(&targets.beauty_view), attachment(&targets.display_view)],
            depth_stencil_attachment: None,
            timestamp_writes: timer.render_writes("composite"),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        if let Some((_, bind_group)) = &self.bound {
            pass.set_bind_group(0, bind_group, &[]);
        }
        pass.draw(0..3, 0..1);
    }

    fn bind_group(&self, device: &wgpu::Device, inputs: &BoundInputs) -> wgpu::BindGroup {
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("composite::bind_group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                view(1, &inputs.position),
                view(2, &inputs.albedo),
                view(3, &inputs.direct),
                view(4, &inputs.indirect),
                view(5, &inputs.environment),
                wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        })
    }
}
