//! Exponentiation and coarse shading: passes 5-6 of PG07 section 4, at the resolution the
//! proxies were accumulated at (the raster path's last coarse passes; docs/method.md section 8).
//!
//! 1. `accumulate.coarse_shade`: `O_p = exp*(sum_i O_i^log)` with SHEXP's HYB method (PG07
//!    eq. 4; `proxygi_core::exp::exp_hyb16` step by step, the configured number of
//!    squarings), the exitance `e = O_p T` (`coarse_sample.wgsl`; direct `= e . H(N_p)`, PG07
//!    eq. 10), `xi_p` (eq. 12) and the normalized indirect, written once per texel as a
//!    `CoarseSample` for the resolve. A compute pass, so that it keeps the lighting's
//!    transfer matrix in workgroup memory (`load_transfer` in `shade.wgsl`).
//! 2. On captured frames only (the inspector shows or reads an intermediate), the coarse
//!    images: `accumulate.exponentiate` writes `O_p` into four `Rgba32Float` targets (a
//!    fragment pass: colour attachments, as the compute pass may write at most four storage
//!    textures), and the coarse shading also writes direct, indirect and `xi_p`.

use super::fullscreen;
use super::target::{color_target, Target};
use crate::bindings::{
    bind_group, storage_buffer, storage_texture, textures_bind_group, LayoutSpec, FLOAT_TEXTURE,
};
use crate::frame::Recorder;
use crate::overrides::Specialization;
use crate::pass_labels;
use crate::pipeline_cache::PipelineCache;
use crate::receivers::ReceiverTargets;

/// WGSL of the exponentiation.
pub(crate) const EXPONENTIATE_SHADER: &str = include_str!("exponentiate.wgsl");
/// WGSL of the coarse shading.
pub(crate) const COARSE_SHADE_SHADER: &str = include_str!("coarse_shade.wgsl");

/// Format of `O_p` and of the direct and indirect irradiance.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of `xi_p`.
pub(crate) const XI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Threads per workgroup side of the coarse shading (`@workgroup_size(8, 8)`).
const SHADE_TILE: u32 = 8;

/// Group 1 of the exponentiation: the four summed-log textures.
pub(crate) fn exponentiate_layout() -> LayoutSpec {
    LayoutSpec::textures("exponentiate::textures_layout", 4)
}

/// Group 1 of the coarse shading: the summed logs, the receivers' normal and depth, the
/// indirect sums; the coarse samples, the captured direct, indirect and `xi_p`; the indirect
/// splat's extra sums and the receivers' positions (for the far field).
pub(crate) fn coarse_shade_layout() -> LayoutSpec {
    let mut types = vec![FLOAT_TEXTURE; 6];
    types.extend([
        storage_buffer(false),
        storage_texture(FORMAT),
        storage_texture(FORMAT),
        storage_texture(XI_FORMAT),
        FLOAT_TEXTURE,
        FLOAT_TEXTURE,
    ]);
    LayoutSpec::sequential("coarse_shade::textures_layout", wgpu::ShaderStages::COMPUTE, &types)
}

fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    globals: &wgpu::BindGroupLayout,
    textures: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(globals), Some(textures)],
        immediate_size: 0,
    })
}

/// The exponentiation pipeline of captured frames.
#[derive(Debug)]
pub(crate) struct Exponentiate {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl Exponentiate {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let layout = exponentiate_layout().create(device);
        let target = color_target(FORMAT, false);
        let pipeline = fullscreen::render_pipeline(
            device,
            "exponentiate::pipeline",
            &pipeline_layout(device, "exponentiate::pipeline_layout", globals, &layout),
            &super::shader::module(device, "exponentiate::shader", &[EXPONENTIATE_SHADER]),
            &fullscreen::fullscreen(),
            &[target.clone(), target.clone(), target.clone(), target],
            &[],
        );
        Self { pipeline, layout }
    }

    /// `log_sh` -> `occlusion` (`O_p`, four coefficients per target).
    pub fn encode(
        &self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        log_sh: &[Target; 4],
        occlusion: &[Target; 4],
    ) {
        let views = log_sh.each_ref().map(|t| &t.view);
        let textures = textures_bind_group(rec.device, "exponentiate::textures", &self.layout, &views);
        let attachments = occlusion.each_ref().map(Target::clear_attachment);
        let mut pass = rec.render_pass(pass_labels::EXPONENTIATE, &attachments, None);
        fullscreen::draw(&mut pass, &self.pipeline, globals, &textures);
    }
}

/// The coarse shading's pipelines, per `TRANSFER` and `CAPTURE` (built on first use).
#[derive(Debug)]
pub(crate) struct CoarseShade {
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: PipelineCache<wgpu::ComputePipeline>,
}

impl CoarseShade {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let layout = coarse_shade_layout().create(device);
        Self {
            module: super::shader::module(device, "coarse_shade::shader", &[COARSE_SHADE_SHADER]),
            pipeline_layout: pipeline_layout(device, "coarse_shade::pipeline_layout", globals, &layout),
            layout,
            pipelines: PipelineCache::default(),
        }
    }

    /// `log_sh`, `indirect_sum`, `indirect_extras` and the `receivers`' positions, normals and depths -> the coarse
    /// `samples`, and, when `key` captures, the coarse direct, indirect and `xi_p` (`layers`).
    /// Without capture the layers are bound but never written.
    pub fn encode(
        &mut self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        key: Specialization,
        (log_sh, (indirect_sum, extras), receivers): (&[Target; 4], (&Target, &Target), &ReceiverTargets),
        (samples, layers): (&wgpu::Buffer, [&Target; 3]),
    ) {
        let view = |v| wgpu::BindingResource::TextureView(v);
        let mut resources: Vec<_> = log_sh.iter().map(|t| view(&t.view)).collect();
        resources.extend([view(&receivers.normal_depth_view), view(&indirect_sum.view)]);
        resources.push(samples.as_entire_binding());
        resources.extend(layers.map(|t| view(&t.view)));
        resources.extend([view(&extras.view), view(&receivers.position_view)]);
        let textures = bind_group(rec.device, "coarse_shade::textures", &self.layout, resources);
        let (device, module, layout) = (rec.device, &self.module, &self.pipeline_layout);
        let pipeline = self.pipelines.get(key, |key| {
            crate::gpu::compute_pipeline(
                device,
                "coarse_shade::pipeline",
                layout,
                module,
                "coarse_shade",
                &key.constants(),
            )
        });
        let mut pass = rec.compute_pass(pass_labels::COARSE_SHADE);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &textures, &[]);
        let size = receivers.size;
        pass.dispatch_workgroups(size.x.div_ceil(SHADE_TILE), size.y.div_ceil(SHADE_TILE), 1);
    }
}
