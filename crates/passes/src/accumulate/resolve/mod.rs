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

use glam::UVec2;
use wgpu::util::DeviceExt;

use super::pyramid::{Level, Pyramid};
use super::target::Target;
use super::DisplayTargets;
use crate::bindings::{bind_group, storage_buffer, storage_texture, LayoutSpec, FLOAT_TEXTURE, UNIFORM};
use crate::composite::{CompositeFrame, GpuComposite, DISPLAY_FORMAT};
use crate::frame::Recorder;
use crate::gpu::compute_pipeline;
use crate::overrides::Specialization;
use crate::pass_labels;
use crate::pipeline_cache::PipelineCache;
use crate::receivers::ReceiverTargets;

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

/// The fallback list's binding in group 1.
const FALLBACK_LIST_BINDING: u32 = 7;

/// Threads per workgroup side (`@workgroup_size(8, 8)`).
const TILE: u32 = 8;

/// Format of the captured direct and indirect irradiance and of the weights.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of the captured fallback mask.
pub(crate) const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The fallback list's header: indirect dispatch counts `(x, 1, 1)` and the pixel count, as
/// each frame starts (`FallbackList` in `resolve.wgsl`, whose layout the layout test checks).
pub(crate) const LIST_HEADER: [u32; 4] = [0, 1, 1, 0];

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

/// Group 1 of the resolve (`list_read_only` false) and of the reshade (true: it reads the
/// list, its indirect dispatch too): the coarse samples, the display's normal and depth,
/// albedo and position, the composite, the environment and its sampler, the fallback list,
/// the coarse normal and depth.
pub(crate) fn inputs_layout(label: &'static str, list_read_only: bool) -> LayoutSpec {
    let types = [
        storage_buffer(true),
        FLOAT_TEXTURE,
        FLOAT_TEXTURE,
        FLOAT_TEXTURE,
        UNIFORM,
        // Filtering an Rgba32Float texture needs FLOAT32_FILTERABLE (required).
        crate::bindings::texture(wgpu::TextureSampleType::Float { filterable: true }),
        wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        storage_buffer(list_read_only),
        FLOAT_TEXTURE,
    ];
    LayoutSpec::sequential(label, wgpu::ShaderStages::COMPUTE, &types)
}

/// Group 1 of the reshade: the resolve's inputs (the list read only), then the display's
/// level words of the adaptive pyramid (binding 9): pixels a finer level resolved are not
/// shaded again.
pub(crate) fn reshade_inputs_layout() -> LayoutSpec {
    let mut spec = inputs_layout("reshade::inputs_layout", true);
    spec.entries.push(crate::bindings::entry(9, wgpu::ShaderStages::COMPUTE, storage_buffer(true)));
    spec
}

/// Group 1 of a finer pyramid level's resolve (`resolve_level.wgsl`): the resolve's inputs
/// but the fallback list (binding 7; the level's samples and normal-depth in place of the
/// receiver buffer's), then the level's uniform and tiles, and the display's level words.
pub(crate) fn level_inputs_layout() -> LayoutSpec {
    let mut spec = inputs_layout("resolve_level::inputs_layout", false);
    spec.entries.retain(|e| e.binding != FALLBACK_LIST_BINDING);
    let stage = wgpu::ShaderStages::COMPUTE;
    spec.entries.extend([
        crate::bindings::entry(9, stage, UNIFORM),
        crate::bindings::entry(10, stage, storage_buffer(true)),
        crate::bindings::entry(11, stage, storage_buffer(false)),
    ]);
    spec
}

/// Group 2 of the resolve and the reshade: the final image, the beauty, direct, indirect.
pub(crate) fn outputs_layout() -> LayoutSpec {
    let types = [
        storage_texture(DISPLAY_FORMAT),
        storage_texture(FORMAT),
        storage_texture(FORMAT),
        storage_texture(FORMAT),
    ];
    LayoutSpec::sequential("resolve::outputs_layout", wgpu::ShaderStages::COMPUTE, &types)
}

/// Group 2 of the captured weights: the weights and the fallback mask.
pub(crate) fn weights_layout() -> LayoutSpec {
    let types = [storage_texture(FORMAT), storage_texture(MASK_FORMAT)];
    LayoutSpec::sequential("resolve::weights_layout", wgpu::ShaderStages::COMPUTE, &types)
}

/// One frame's bind groups of the resolve passes ([`Resolve::bind`]), and one per finer
/// level of the pyramid.
pub(crate) struct ResolveBindings {
    inputs: wgpu::BindGroup,
    reshade_inputs: wgpu::BindGroup,
    outputs: wgpu::BindGroup,
    levels: Vec<wgpu::BindGroup>,
}

/// The resolve, reshade and weights pipelines (built on first use per [`Specialization`]),
/// their layouts, the composite's uniform and sampler.
#[derive(Debug)]
pub(crate) struct Resolve {
    inputs_layout: wgpu::BindGroupLayout,
    reshade_inputs_layout: wgpu::BindGroupLayout,
    outputs_layout: wgpu::BindGroupLayout,
    weights_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    pipelines: PipelineCache<wgpu::ComputePipeline>,
    reshade_module: wgpu::ShaderModule,
    reshade_layout: wgpu::PipelineLayout,
    reshade: PipelineCache<wgpu::ComputePipeline>,
    weights: wgpu::ComputePipeline,
    level_module: wgpu::ShaderModule,
    level_inputs_layout: wgpu::BindGroupLayout,
    level_layout: wgpu::PipelineLayout,
    levels: PipelineCache<wgpu::ComputePipeline>,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    list_header: wgpu::Buffer,
}

impl Resolve {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let reshade_inputs_layout = reshade_inputs_layout().create(device);
        let inputs_layout = inputs_layout("resolve::inputs_layout", false).create(device);
        let outputs_layout = outputs_layout().create(device);
        let weights_layout = weights_layout().create(device);
        let level_inputs_layout = level_inputs_layout().create(device);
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
            level_module: super::shader::module(
                device,
                "resolve_level::shader",
                &parts(&[OUTPUTS, SHADER, super::pyramid::LEVELS, super::pyramid::RESOLVE_LEVEL_SHADER]),
            ),
            level_layout: pipeline_layout(
                "resolve_level::pipeline_layout",
                &level_inputs_layout,
                &outputs_layout,
            ),
            level_inputs_layout,
            levels: PipelineCache::default(),
            inputs_layout,
            reshade_inputs_layout,
            outputs_layout,
            weights_layout,
            pipelines: PipelineCache::default(),
            reshade: PipelineCache::default(),
            weights,
            uniform,
            sampler,
            list_header,
        }
    }

    /// The frame's bind groups: the coarse `samples` accumulated at `coarse`, the `display`
    /// receivers, the composite's uniform (written) and environment; the composite's targets
    /// and the display layers of `targets`; one per finer level of `pyramid`. Resets the
    /// fallback list of `targets`.
    pub fn bind(
        &self,
        rec: &mut Recorder<'_>,
        (samples, coarse): (&wgpu::Buffer, &ReceiverTargets),
        display: &ReceiverTargets,
        composite: &CompositeFrame<'_>,
        targets: &DisplayTargets,
        pyramid: &Pyramid,
    ) -> ResolveBindings {
        let device = rec.device;
        rec.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&composite.uniform()));
        let list = &targets.fallback_list;
        rec.encoder.copy_buffer_to_buffer(&self.list_header, 0, list, 0, self.list_header.size());
        let view = wgpu::BindingResource::TextureView;
        let albedo =
            display.albedo_view.as_ref().expect("the resolve reads the display receivers, which have albedo");
        fn resources<'r>(
            samples: &'r wgpu::Buffer,
            normal_depth: &'r wgpu::TextureView,
            shared: [wgpu::BindingResource<'r>; 7],
        ) -> Vec<wgpu::BindingResource<'r>> {
            let [display_nz, albedo, position, uniform, environment, sampler, list] = shared;
            vec![
                samples.as_entire_binding(),
                display_nz,
                albedo,
                position,
                uniform,
                environment,
                sampler,
                list,
                wgpu::BindingResource::TextureView(normal_depth),
            ]
        }
        let shared = || {
            [
                view(&display.normal_depth_view),
                view(albedo),
                view(&display.position_view),
                self.uniform.as_entire_binding(),
                view(&composite.environment.view),
                wgpu::BindingResource::Sampler(&self.sampler),
                list.as_entire_binding(),
            ]
        };
        let inputs = |label, layout| {
            bind_group(device, label, layout, resources(samples, &coarse.normal_depth_view, shared()))
        };
        let levels = pyramid
            .levels
            .iter()
            .map(|level| {
                let (uniform, tiles) = level.bindings();
                let mut all = resources(&level.samples, &level.normal_depth, shared());
                all.extend([
                    uniform.as_entire_binding(),
                    tiles.as_entire_binding(),
                    pyramid.display_levels().as_entire_binding(),
                ]);
                let entries: Vec<_> = (0u32..)
                    .zip(all)
                    .filter(|(binding, _)| *binding != FALLBACK_LIST_BINDING)
                    .map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource })
                    .collect();
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("resolve_level::inputs"),
                    layout: &self.level_inputs_layout,
                    entries: &entries,
                })
            })
            .collect();
        let outputs = bind_group(
            device,
            "resolve::outputs",
            &self.outputs_layout,
            vec![
                view(&composite.targets.display_storage_view),
                view(&composite.targets.beauty_view),
                view(&targets.direct.view),
                view(&targets.indirect.view),
            ],
        );
        ResolveBindings {
            inputs: inputs("resolve::inputs", &self.inputs_layout),
            reshade_inputs: {
                let mut all = resources(samples, &coarse.normal_depth_view, shared());
                all.push(pyramid.display_levels().as_entire_binding());
                bind_group(device, "reshade::inputs", &self.reshade_inputs_layout, all)
            },
            outputs,
            levels,
        }
    }

    /// The resolve of `io` with `key`'s pipeline (`FALLBACK`, `BACKGROUND`, `CAPTURE`), one
    /// thread per block of display pixels between the taps of a `coarse_size` receiver buffer.
    pub fn encode_resolve(
        &mut self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        io: &ResolveBindings,
        key: Specialization,
        coarse_size: UVec2,
    ) {
        let (device, module, layout) = (rec.device, &self.module, &self.pipeline_layout);
        let pipeline = self.pipelines.get(key, |key| {
            compute_pipeline(device, "resolve::pipeline", layout, module, "resolve", &key.constants())
        });
        let mut pass = rec.compute_pass(pass_labels::RESOLVE);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &io.inputs, &[]);
        pass.set_bind_group(2, &io.outputs, &[]);
        // One thread per block, blocks -1 ..= coarse size - 1 per axis (`resolve.wgsl`).
        let blocks = coarse_size + UVec2::ONE;
        pass.dispatch_workgroups(blocks.x.div_ceil(TILE), blocks.y.div_ceil(TILE), 1);
    }

    /// The resolve of the pyramid's finer `level`, number `index` (1 the first; `io`'s level
    /// bindings), with `key`'s pipeline, dispatched by its tile list, overwriting the pixels of
    /// its trusted blocks.
    pub fn encode_level(
        &mut self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        io: &ResolveBindings,
        key: Specialization,
        (index, level): (usize, &Level),
    ) {
        let (device, module, layout) = (rec.device, &self.level_module, &self.level_layout);
        let pipeline = self.levels.get(key, |key| {
            compute_pipeline(
                device,
                "resolve_level::pipeline",
                layout,
                module,
                "resolve_level",
                &key.constants(),
            )
        });
        let mut pass = rec.compute_pass(pass_labels::RESOLVE_LEVELS);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &io.levels[index - 1], &[]);
        pass.set_bind_group(2, &io.outputs, &[]);
        pass.dispatch_workgroups_indirect(level.bindings().1, 0);
    }

    /// The eq. 11 weights and the fallback mask of a `display_size` display into
    /// `[weights, mask]`.
    pub fn encode_weights(
        &self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        io: &ResolveBindings,
        [weights, mask]: [&Target; 2],
        display_size: UVec2,
    ) {
        let view = wgpu::BindingResource::TextureView;
        let outputs = bind_group(
            rec.device,
            "resolve_weights::outputs",
            &self.weights_layout,
            vec![view(&weights.view), view(&mask.view)],
        );
        let mut pass = rec.compute_pass(pass_labels::RESOLVE_WEIGHTS);
        pass.set_pipeline(&self.weights);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &io.inputs, &[]);
        pass.set_bind_group(2, &outputs, &[]);
        pass.dispatch_workgroups(display_size.x.div_ceil(TILE), display_size.y.div_ceil(TILE), 1);
    }

    /// The reshade of the pixels listed in `list` with `key`'s pipeline, dispatched by the
    /// list itself.
    pub fn encode_reshade(
        &mut self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        io: &ResolveBindings,
        key: Specialization,
        list: &wgpu::Buffer,
    ) {
        let (device, module, layout) = (rec.device, &self.reshade_module, &self.reshade_layout);
        let pipeline = self.reshade.get(key, |key| {
            compute_pipeline(device, "reshade::pipeline", layout, module, "reshade", &key.constants())
        });
        let mut pass = rec.compute_pass(pass_labels::RESHADE);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &io.reshade_inputs, &[]);
        pass.set_bind_group(2, &io.outputs, &[]);
        pass.dispatch_workgroups_indirect(list, 0);
    }
}
