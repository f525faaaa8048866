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

use proxygi_core::lit_cosine::TransferModel;

use super::fullscreen;
use super::gpu_data::{transfer_constant, TRANSFER};
use super::target::{color_target, Target};
use crate::bindings::{
    bind_group, layout, storage_texture, textures_bind_group, textures_layout, FLOAT_TEXTURE,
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

/// The coarse shading's inputs and outputs.
pub(crate) struct CoarseShadeFrame<'a> {
    /// The accumulated log visibility, four coefficients per target.
    pub log_sh: &'a [Target; 4],
    /// The unnormalized indirect sums (rgb) and omega_p (a).
    pub indirect_sum: &'a Target,
    /// The receivers accumulated into.
    pub receivers: &'a ReceiverTargets,
    /// One `GpuCoarseSample` per receiver texel, written.
    pub samples: &'a wgpu::Buffer,
    /// The coarse images, written on captured frames only: `O_p`, direct, indirect, `xi_p`.
    pub occlusion: &'a [Target; 4],
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub xi: &'a Target,
    /// Whether this frame writes the coarse images.
    pub capture: bool,
    /// The direct term's lighting transfer (`TRANSFER` of shade.wgsl).
    pub transfer: TransferModel,
}

/// The exponentiation pipeline and the coarse shading's four (`TRANSFER` 0 and 1 by
/// `CAPTURE` 0 and 1).
#[derive(Debug)]
pub(crate) struct Exponentiate {
    exponentiate: wgpu::RenderPipeline,
    exponentiate_layout: wgpu::BindGroupLayout,
    shade: [[wgpu::ComputePipeline; 2]; 2],
    shade_layout: wgpu::BindGroupLayout,
}

impl Exponentiate {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let exponentiate_layout = textures_layout(device, "exponentiate::textures_layout", 4);
        let mut types = vec![FLOAT_TEXTURE; 6];
        types.extend([
            wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            storage_texture(FORMAT),
            storage_texture(FORMAT),
            storage_texture(XI_FORMAT),
        ]);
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
        let shade_pipeline_layout = layout("coarse_shade::pipeline_layout", &shade_layout);
        let shade_module = super::shader::module(device, "coarse_shade::shader", &[COARSE_SHADE_SHADER]);
        let shade = [TransferModel::Product, TransferModel::Exact].map(|transfer| {
            [0.0, 1.0].map(|capture| {
                crate::gpu::compute_pipeline(
                    device,
                    "coarse_shade::pipeline",
                    &shade_pipeline_layout,
                    &shade_module,
                    "coarse_shade",
                    &[("CAPTURE", capture), (TRANSFER, transfer_constant(transfer))],
                )
            })
        });
        Self { exponentiate, exponentiate_layout, shade, shade_layout }
    }

    /// `log_sh`, `indirect_sum` -> the coarse samples (and, captured, the coarse images).
    pub fn encode(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        globals: &wgpu::BindGroup,
        frame: &CoarseShadeFrame<'_>,
    ) {
        if frame.capture {
            let views = frame.log_sh.each_ref().map(|t| &t.view);
            let textures =
                textures_bind_group(device, "exponentiate::textures", &self.exponentiate_layout, &views);
            let attachments = frame.occlusion.each_ref().map(Target::clear_attachment);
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
        // Without capture the images are bound but never written (CAPTURE = 0).
        let [l0, l1, l2, l3] = frame.log_sh.each_ref().map(|t| wgpu::BindingResource::TextureView(&t.view));
        let view = |v| wgpu::BindingResource::TextureView(v);
        let textures = bind_group(
            device,
            "coarse_shade::textures",
            &self.shade_layout,
            vec![
                l0,
                l1,
                l2,
                l3,
                view(&frame.receivers.normal_depth_view),
                view(&frame.indirect_sum.view),
                frame.samples.as_entire_binding(),
                view(&frame.direct.view),
                view(&frame.indirect.view),
                view(&frame.xi.view),
            ],
        );
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(COARSE_SHADE_LABEL),
            timestamp_writes: timer.compute_writes(COARSE_SHADE_LABEL),
        });
        let transfer = usize::from(frame.transfer == TransferModel::Exact);
        pass.set_pipeline(&self.shade[transfer][usize::from(frame.capture)]);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &textures, &[]);
        let size = frame.receivers.size;
        pass.dispatch_workgroups(size.x.div_ceil(SHADE_TILE), size.y.div_ceil(SHADE_TILE), 1);
    }
}
