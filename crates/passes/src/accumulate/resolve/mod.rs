//! The display-resolution resolve: bilateral upsampling (PG07 section 4.2, eq. 11), direct
//! shading with the display normal, the fallback of unmatched pixels, and the composite (the
//! final image), in one compute pass (`resolve.wgsl`), plus the reshade of the listed
//! fallback pixels (`reshade.wgsl`).
//!
//! Each thread serves the `k x k` display pixels that interpolate the same 2x2 block of
//! receiver-buffer samples, reading the block's four `CoarseSample`s (`coarse_sample.wgsl`)
//! once. What is interpolated is the exitance `e = O_p T`: `O_p . Ltilde(N) = e . H(N)`
//! exactly (the clamped cosine has no band 3) and `e` is linear in `O_p`, so this is PG07's
//! interpolation of the occlusion vectors, shaded with the display normal, at 27
//! multiply-adds per pixel. Where the unnormalized weights sum below `fallback_threshold`
//! the pixel either is shaded from scratch with the whole proxy list ([`Fallback::Reshade`]:
//! the resolve appends it to a list, and a compute pass dispatched indirectly over that list
//! runs the full per-point shader and composite for those pixels, over the proxies that reach
//! its workgroup's box of receiver points) or interpolates the shaded coarse results
//! bilinearly ([`Fallback::InterpolateShaded`]). The bilinear comparison mode uses `w^b`
//! alone (samples without a receiver excluded) and falls back only where no sample has one.
//!
//! A normal frame writes only the final image. A captured frame (the inspector shows or
//! reads an intermediate, or the EXR is written) also writes the beauty, direct and indirect
//! layers (`CAPTURE`), and a second small pass (`resolve_weights.wgsl`) writes the weights
//! and the fallback mask.

use std::collections::HashMap;

use glam::UVec2;
use wgpu::util::DeviceExt;

use super::target::Target;
use super::variants::{PerVariant, ShaderVariant};
use super::Fallback;
use crate::bindings::{bind_group, layout, storage_texture, FLOAT_TEXTURE};
use crate::composite::{Background, CompositeFrame, GpuComposite, DISPLAY_FORMAT};
use crate::gpu::compute_pipeline;
use crate::receivers::ReceiverTargets;
use crate::timing::PassTimer;

/// The resolve's shared inputs and weights (group 1).
const INPUTS: &str = include_str!("inputs.wgsl");
/// The resolve's and the reshade's outputs (group 2).
pub(crate) const OUTPUTS: &str = include_str!("outputs.wgsl");
/// The resolve's WGSL.
pub(crate) const SHADER: &str = include_str!("resolve.wgsl");
/// The reshade fallback's WGSL.
pub(crate) const RESHADE_SHADER: &str = include_str!("reshade.wgsl");
/// The captured weights' WGSL.
pub(crate) const WEIGHTS_SHADER: &str = include_str!("resolve_weights.wgsl");

const LABEL: &str = "accumulate.resolve";
const RESHADE_LABEL: &str = "accumulate.reshade";
const WEIGHTS_LABEL: &str = "accumulate.resolve_weights";
/// Threads per workgroup side (`@workgroup_size(8, 8)`).
const TILE: u32 = 8;

/// Format of the captured direct and indirect irradiance and of the weights.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of the captured fallback mask.
pub(crate) const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The fallback list's header: indirect dispatch counts `(x, 1, 1)` and the pixel count, as
/// each frame starts (`FallbackList` in `inputs.wgsl`).
const LIST_HEADER: [u32; 4] = [0, 1, 1, 0];

/// The WGSL parts of one of the resolve's modules: the composite, the inputs, then `parts`.
pub(crate) fn parts<'a>(parts: &[&'a str]) -> Vec<&'a str> {
    let mut all = vec![crate::composite::SHADER, INPUTS];
    all.extend(parts);
    all
}

/// The fallback list for a display of `pixels` pixels (header, then one `u32` per pixel).
pub(crate) fn fallback_list(device: &wgpu::Device, pixels: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("resolve::fallback_list"),
        size: std::mem::size_of_val(&LIST_HEADER) as u64 + 4 * pixels,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// One frame of the resolve.
pub(crate) struct ResolveFrame<'a> {
    /// The coarse samples, one per texel of `coarse`.
    pub samples: &'a wgpu::Buffer,
    /// The receivers the samples were accumulated at (their normals and depths).
    pub coarse: &'a ReceiverTargets,
    /// The display receivers (normal, depth, albedo; positions for the reshade).
    pub display: &'a ReceiverTargets,
    /// The final image's settings and targets.
    pub composite: &'a CompositeFrame<'a>,
    /// The display-resolution layers, written when `capture`.
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub weights: &'a Target,
    pub mask: &'a Target,
    pub fallback_list: &'a wgpu::Buffer,
    /// The fallback, and the indirect operator its reshade shades with.
    pub fallback: Fallback,
    pub variant: ShaderVariant,
    /// Whether this frame also writes the layers, weights and mask.
    pub capture: bool,
}

/// A resolve pipeline's constants: fallback, background, capture.
type ResolveKey = (Fallback, Background, bool);

/// The resolve, reshade and weights pipelines (built on first use per constant set), their
/// layouts, the composite's uniform and sampler.
#[derive(Debug)]
pub(crate) struct Resolve {
    inputs_layout: wgpu::BindGroupLayout,
    reshade_inputs_layout: wgpu::BindGroupLayout,
    outputs_layout: wgpu::BindGroupLayout,
    weights_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    pipelines: HashMap<ResolveKey, wgpu::ComputePipeline>,
    reshade_module: wgpu::ShaderModule,
    reshade_layout: wgpu::PipelineLayout,
    /// Index: capture.
    reshade: [PerVariant<wgpu::ComputePipeline>; 2],
    weights: wgpu::ComputePipeline,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    list_header: wgpu::Buffer,
}

impl Resolve {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let storage = |read_only| wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let compute = wgpu::ShaderStages::COMPUTE;
        // The reshade reads the fallback list (its indirect dispatch too), the resolve writes it.
        let inputs_layout = |label, list_read_only| {
            layout(
                device,
                label,
                compute,
                &[
                    storage(true),
                    FLOAT_TEXTURE,
                    FLOAT_TEXTURE,
                    FLOAT_TEXTURE,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    // Filtering an Rgba32Float texture needs FLOAT32_FILTERABLE (required).
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    storage(list_read_only),
                    FLOAT_TEXTURE,
                ],
            )
        };
        let reshade_inputs_layout = inputs_layout("reshade::inputs_layout", true);
        let inputs_layout = inputs_layout("resolve::inputs_layout", false);
        let outputs_layout = layout(
            device,
            "resolve::outputs_layout",
            compute,
            &[
                storage_texture(DISPLAY_FORMAT),
                storage_texture(FORMAT),
                storage_texture(FORMAT),
                storage_texture(FORMAT),
            ],
        );
        let weights_layout = layout(
            device,
            "resolve::weights_layout",
            compute,
            &[storage_texture(FORMAT), storage_texture(MASK_FORMAT)],
        );
        let pipeline_layout = |label, inputs, outputs| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(globals), Some(inputs), Some(outputs)],
                immediate_size: 0,
            })
        };
        let weights = compute_pipeline(
            device,
            "resolve_weights::pipeline",
            &pipeline_layout("resolve_weights::pipeline_layout", &inputs_layout, &weights_layout),
            &super::shader::module(device, "resolve_weights::shader", &parts(&[WEIGHTS_SHADER])),
            "resolve_weights",
            &[],
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("resolve::environment_sampler"),
            // Longitude wraps, latitude clamps at the poles.
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("resolve::composite"),
            size: std::mem::size_of::<GpuComposite>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let list_header = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("resolve::fallback_list_header"),
            contents: bytemuck::cast_slice(&LIST_HEADER),
            usage: wgpu::BufferUsages::COPY_SRC,
        });
        Self {
            pipeline_layout: pipeline_layout("resolve::pipeline_layout", &inputs_layout, &outputs_layout),
            reshade_layout: pipeline_layout(
                "reshade::pipeline_layout",
                &reshade_inputs_layout,
                &outputs_layout,
            ),
            module: super::shader::module(device, "resolve::shader", &parts(&[OUTPUTS, SHADER])),
            reshade_module: super::shader::module(
                device,
                "reshade::shader",
                &parts(&[OUTPUTS, super::shader::CULL, RESHADE_SHADER]),
            ),
            inputs_layout,
            reshade_inputs_layout,
            outputs_layout,
            weights_layout,
            pipelines: HashMap::new(),
            reshade: [PerVariant::default(), PerVariant::default()],
            weights,
            uniform,
            sampler,
            list_header,
        }
    }

    /// Resolves `frame`'s coarse samples onto its display receivers into the final image
    /// (and the layers when captured), then reshades the listed fallback pixels.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        globals: &wgpu::BindGroup,
        frame: &ResolveFrame<'_>,
    ) {
        let composite = frame.composite;
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&composite.uniform()));
        encoder.copy_buffer_to_buffer(&self.list_header, 0, frame.fallback_list, 0, self.list_header.size());
        let view = wgpu::BindingResource::TextureView;
        let albedo = frame
            .display
            .albedo_view
            .as_ref()
            .expect("the resolve reads the display receivers, which have albedo");
        let inputs = |label, layout| {
            bind_group(
                device,
                label,
                layout,
                vec![
                    frame.samples.as_entire_binding(),
                    view(&frame.display.normal_depth_view),
                    view(albedo),
                    view(&frame.display.position_view),
                    self.uniform.as_entire_binding(),
                    view(&composite.environment.view),
                    wgpu::BindingResource::Sampler(&self.sampler),
                    frame.fallback_list.as_entire_binding(),
                    view(&frame.coarse.normal_depth_view),
                ],
            )
        };
        let reshade_inputs = inputs("reshade::inputs", &self.reshade_inputs_layout);
        let inputs = inputs("resolve::inputs", &self.inputs_layout);
        let outputs = bind_group(
            device,
            "resolve::outputs",
            &self.outputs_layout,
            vec![
                view(&composite.targets.display_storage_view),
                view(&composite.targets.beauty_view),
                view(&frame.direct.view),
                view(&frame.indirect.view),
            ],
        );
        let key = (frame.fallback, composite.background(), frame.capture);
        let (module, layout) = (&self.module, &self.pipeline_layout);
        let pipeline = self.pipelines.entry(key).or_insert_with(|| {
            let constants = [
                ("FALLBACK", f64::from(key.0 as u32)),
                ("BACKGROUND", f64::from(key.1 as u32)),
                ("CAPTURE", f64::from(u32::from(key.2))),
            ];
            compute_pipeline(device, "resolve::pipeline", layout, module, "resolve", &constants)
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(LABEL),
                timestamp_writes: timer.compute_writes(LABEL),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, globals, &[]);
            pass.set_bind_group(1, &inputs, &[]);
            pass.set_bind_group(2, &outputs, &[]);
            // One thread per block, blocks -1 ..= coarse size - 1 per axis (`resolve.wgsl`).
            let blocks = frame.coarse.size + UVec2::ONE;
            pass.dispatch_workgroups(blocks.x.div_ceil(TILE), blocks.y.div_ceil(TILE), 1);
        }
        if frame.capture {
            let weights = bind_group(
                device,
                "resolve_weights::outputs",
                &self.weights_layout,
                vec![view(&frame.weights.view), view(&frame.mask.view)],
            );
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(WEIGHTS_LABEL),
                timestamp_writes: timer.compute_writes(WEIGHTS_LABEL),
            });
            pass.set_pipeline(&self.weights);
            pass.set_bind_group(0, globals, &[]);
            pass.set_bind_group(1, &inputs, &[]);
            pass.set_bind_group(2, &weights, &[]);
            let size = frame.display.size;
            pass.dispatch_workgroups(size.x.div_ceil(TILE), size.y.div_ceil(TILE), 1);
        }
        if frame.fallback != Fallback::Reshade {
            return;
        }
        let (module, layout) = (&self.reshade_module, &self.reshade_layout);
        let capture = f64::from(u32::from(frame.capture));
        let pipeline = self.reshade[usize::from(frame.capture)].get(frame.variant, |operator| {
            // Reshaded pixels are receivers: no background.
            let mut constants = operator.to_vec();
            constants.extend([("CAPTURE", capture), ("BACKGROUND", f64::from(Background::Black as u32))]);
            compute_pipeline(device, "reshade::pipeline", layout, module, "reshade", &constants)
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(RESHADE_LABEL),
            timestamp_writes: timer.compute_writes(RESHADE_LABEL),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &reshade_inputs, &[]);
        pass.set_bind_group(2, &outputs, &[]);
        pass.dispatch_workgroups_indirect(frame.fallback_list, 0);
    }
}
