//! Exponentiation and coarse shading: steps 5-6 of docs/method.md section 8, at the resolution
//! the proxies were accumulated at.
//!
//! 1. `accumulate.exponentiate`: `O_p = exp*(sum_i O_i^log)` with SHEXP's HYB method (PG07
//!    eq. 4; `proxygi_core::exp::exp_hyb16` step by step, the configured number of squarings)
//!    into four `Rgba32Float` targets.
//! 2. `accumulate.coarse_shade`: direct `O_p . Ltilde(N_p)`, `Ltilde = H(N) * L` (PG07 eq. 10,
//!    order-4 products), `xi_p` (eq. 12) and the normalized indirect `xi_p sum_i (...)`. A
//!    compute pass writing storage textures, so that it can keep the lighting's transfer
//!    matrix in workgroup memory (`load_transfer` in `shade.wgsl`).
//!
//! Two passes because the six outputs would need 96 colour-attachment bytes per sample, over
//! the 64 the device is asked for (four `Rgba32Float` targets), and because the coarse shading
//! runs fastest as a compute pass.

use super::fullscreen;
use super::target::{
    bind_group, color_target, layout, storage_texture, textures_bind_group, textures_layout, Target,
    FLOAT_TEXTURE,
};
use crate::receivers::ReceiverTargets;
use crate::timing::PassTimer;

/// WGSL of the exponentiation.
pub(crate) const EXPONENTIATE_SHADER: &str = include_str!("exponentiate.wgsl");
/// WGSL of the coarse shading.
pub(crate) const COARSE_SHADE_SHADER: &str = include_str!("coarse_shade.wgsl");

const EXPONENTIATE_LABEL: &str = "accumulate.exponentiate";
const COARSE_SHADE_LABEL: &str = "accumulate.coarse_shade";

/// Format of `O_p` and of the direct and indirect irradiance.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of `xi_p`.
pub(crate) const XI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Threads per workgroup side of the coarse shading (`@workgroup_size(8, 8)`).
const SHADE_TILE: u32 = 8;

/// What the coarse shading pass writes (storage textures).
pub(crate) struct CoarseShadeTargets<'a> {
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub xi: &'a Target,
}

/// The two pipelines.
#[derive(Debug)]
pub(crate) struct Exponentiate {
    exponentiate: wgpu::RenderPipeline,
    exponentiate_layout: wgpu::BindGroupLayout,
    shade: wgpu::ComputePipeline,
    shade_layout: wgpu::BindGroupLayout,
}

impl Exponentiate {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let exponentiate_layout = textures_layout(device, "exponentiate::textures_layout", 4);
        let mut types = vec![FLOAT_TEXTURE; 6];
        types.extend([storage_texture(FORMAT), storage_texture(FORMAT), storage_texture(XI_FORMAT)]);
        let shade_layout =
            layout(device, "coarse_shade::textures_layout", wgpu::ShaderStages::COMPUTE, &types);
        let layout = |label: &str, textures: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(globals), Some(textures)],
                immediate_size: 0,
            })
        };
        let target = color_target(FORMAT, false);
        let exponentiate = fullscreen::pipeline(
            device,
            "exponentiate::pipeline",
            &layout("exponentiate::pipeline_layout", &exponentiate_layout),
            &super::shader::module(device, "exponentiate::shader", &[EXPONENTIATE_SHADER]),
            &[target.clone(), target.clone(), target.clone(), target.clone()],
            &[],
        );
        let shade = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("coarse_shade::pipeline"),
            layout: Some(&layout("coarse_shade::pipeline_layout", &shade_layout)),
            module: &super::shader::module(device, "coarse_shade::shader", &[COARSE_SHADE_SHADER]),
            entry_point: Some("coarse_shade"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        });
        Self { exponentiate, exponentiate_layout, shade, shade_layout }
    }

    /// `log_sh` -> `occlusion`, then `occlusion`, `indirect_sum` -> `out`, at `receivers`.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        globals: &wgpu::BindGroup,
        log_sh: &[Target; 4],
        occlusion: &[Target; 4],
        receivers: &ReceiverTargets,
        indirect_sum: &Target,
        out: CoarseShadeTargets<'_>,
    ) {
        let views = log_sh.each_ref().map(|t| &t.view);
        let textures =
            textures_bind_group(device, "exponentiate::textures", &self.exponentiate_layout, &views);
        {
            let attachments = occlusion.each_ref().map(Target::clear_attachment);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(EXPONENTIATE_LABEL),
                color_attachments: &attachments,
                depth_stencil_attachment: None,
                timestamp_writes: timer.render_writes(EXPONENTIATE_LABEL),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            fullscreen::draw(&mut pass, &self.exponentiate, globals, &textures);
        }
        let [o0, o1, o2, o3] = occlusion.each_ref().map(|t| &t.view);
        let views = [
            o0,
            o1,
            o2,
            o3,
            &receivers.normal_depth_view,
            &indirect_sum.view,
            &out.direct.view,
            &out.indirect.view,
            &out.xi.view,
        ];
        let textures = bind_group(
            device,
            "coarse_shade::textures",
            &self.shade_layout,
            views.iter().map(|v| wgpu::BindingResource::TextureView(v)).collect(),
        );
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(COARSE_SHADE_LABEL),
            timestamp_writes: timer.compute_writes(COARSE_SHADE_LABEL),
        });
        pass.set_pipeline(&self.shade);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &textures, &[]);
        pass.dispatch_workgroups(
            receivers.size.x.div_ceil(SHADE_TILE),
            receivers.size.y.div_ceil(SHADE_TILE),
            1,
        );
    }
}
