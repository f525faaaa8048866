//! Bilateral upsampling to display resolution (PG07 section 4.2, eq. 11; pass 7-8 of NOTES.md
//! section 3).
//!
//! Each display pixel interpolates the 2x2 block of receiver-buffer samples around it with
//! `w_i = w_i^b (N_p . N_i)^32 eps/(eps + |z_p - z_i|)` (bilinear, normal and depth weights;
//! eq. 11's depth weight is scaled by `eps = depth_epsilon z_p` so each factor lies in
//! `[0, 1]`, which leaves the normalized interpolation unchanged). As PG07 does, it
//! interpolates the occlusion vectors `O_p` and the indirect shading, then shades the direct
//! term at display resolution, `O_p . Ltilde(N_display)`. Where the unnormalized weights sum
//! below `fallback_threshold` it either shades the pixel from scratch with the whole proxy
//! list ([`super::Fallback::Reshade`], a branch taken by those pixels only) or interpolates the
//! shaded coarse results bilinearly ([`super::Fallback::InterpolateShaded`]). The bilinear
//! comparison mode uses `w^b` alone (samples without a receiver excluded) and falls back
//! only where no sample has a receiver.
//!
//! Outputs: direct and indirect irradiance (`Rgba32Float`), the four unnormalized weights
//! (`Rgba32Float`) and the fallback mask (`R32Float`).

use proxygi_core::IndirectOperator;

use super::fullscreen;
use super::target::{color_target, textures_bind_group, textures_layout, Target};
use super::variants::PerOperator;
use crate::receivers::ReceiverTargets;
use crate::timing::PassTimer;

/// The pass's WGSL.
pub(crate) const SHADER: &str = include_str!("upsample.wgsl");

const LABEL: &str = "accumulate.upsample";

/// Format of the direct and indirect irradiance and of the weights.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of the fallback mask.
pub(crate) const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The coarse inputs of the upsampling.
pub(crate) struct CoarseInputs<'a> {
    pub occlusion: &'a [Target; 4],
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub receivers: &'a ReceiverTargets,
}

/// The display-resolution outputs.
pub(crate) struct UpsampleTargets<'a> {
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub weights: &'a Target,
    pub mask: &'a Target,
}

/// The upsampling pipelines, one per indirect operator (the reshade fallback shades
/// indirect light too).
#[derive(Debug)]
pub(crate) struct Upsampler {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    textures_layout: wgpu::BindGroupLayout,
    pipelines: PerOperator,
}

impl Upsampler {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let textures_layout = textures_layout(device, "upsample::textures_layout", 10);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("upsample::pipeline_layout"),
            bind_group_layouts: &[Some(globals), Some(&textures_layout)],
            immediate_size: 0,
        });
        let module = super::shader::module(device, "upsample::shader", &[SHADER]);
        Self { module, layout, textures_layout, pipelines: PerOperator::default() }
    }

    /// Upsamples `coarse` onto the `display` receivers into `out`, with `op`'s pipeline
    /// (built on first use).
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        globals: &wgpu::BindGroup,
        coarse: CoarseInputs<'_>,
        display: &ReceiverTargets,
        out: UpsampleTargets<'_>,
        op: IndirectOperator,
    ) {
        let pipeline = self.pipelines.get(op, |constants| {
            let target = color_target(FORMAT, false);
            fullscreen::pipeline(
                device,
                "upsample::pipeline",
                &self.layout,
                &self.module,
                &[target.clone(), target.clone(), target, color_target(MASK_FORMAT, false)],
                constants,
            )
        });
        let [o0, o1, o2, o3] = coarse.occlusion.each_ref().map(|t| &t.view);
        let views = [
            o0,
            o1,
            o2,
            o3,
            &coarse.direct.view,
            &coarse.indirect.view,
            &coarse.receivers.position_view,
            &coarse.receivers.normal_depth_view,
            &display.position_view,
            &display.normal_depth_view,
        ];
        let textures = textures_bind_group(device, "upsample::textures", &self.textures_layout, &views);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(LABEL),
            color_attachments: &[
                out.direct.clear_attachment(),
                out.indirect.clear_attachment(),
                out.weights.clear_attachment(),
                out.mask.clear_attachment(),
            ],
            depth_stencil_attachment: None,
            timestamp_writes: timer.render_writes(LABEL),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        fullscreen::draw(&mut pass, pipeline, globals, &textures);
    }
}
