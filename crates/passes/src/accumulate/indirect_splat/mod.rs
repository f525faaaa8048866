//! Indirect splat: PG07 section 4's indirect accumulation (step 4 of docs/method.md section 8).
//! Each proxy's indirect sphere of influence (`eta_indirect r`) is rasterized like the
//! shadow's; receivers inside it add `rho_i/pi I_i . H(N_p)` (rgb) and `omega_i` (a) into one
//! additively blended `Rgba32Float` target, with the point-sampled (PG07 eq. 13), averaged
//! (eq. 14-15, the paper's fit of `D`) or exact (eq. 16-17, the packed `M` table with `Lhat`
//! rotated into the proxy's frame) operator.

use proxygi_core::IndirectOperator;

use super::splat::{self, SplatFrame};
use super::target::{color_target, Target};
use super::variants::{PerVariant, ShaderVariant};
use crate::timing::PassTimer;

/// The pass's WGSL (after `splat.wgsl` and the shared snippets).
pub(crate) const SHADER: &str = include_str!("indirect_splat.wgsl");

/// Label of the pass (and its timings).
pub(crate) const LABEL: &str = "accumulate.indirect_splat";

/// Format of the accumulation target.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The indirect splat pipelines, one per operator.
#[derive(Debug)]
pub(crate) struct IndirectSplat {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    pipelines: PerVariant<wgpu::RenderPipeline>,
}

impl IndirectSplat {
    /// `layout`: the globals (group 0) and the splat receivers (group 1).
    pub fn new(device: &wgpu::Device, layout: &wgpu::PipelineLayout) -> Self {
        let module = super::shader::module(device, "indirect_splat::shader", &[super::shader::SPLAT, SHADER]);
        Self { module, layout: layout.clone(), pipelines: PerVariant::default() }
    }

    /// Clears `sum` and, unless `op` is off, splats the first `count` proxies of `proxies`
    /// into it with `op`'s pipeline (built on first use).
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        frame: &SplatFrame<'_>,
        sum: &Target,
        variant: ShaderVariant,
    ) {
        let pipeline = (variant.operator != IndirectOperator::Off && frame.count > 0).then(|| {
            self.pipelines.get(variant, |constants| {
                splat::pipeline(
                    device,
                    "indirect_splat::pipeline",
                    &self.layout,
                    &self.module,
                    &[color_target(FORMAT, true)],
                    constants,
                )
            })
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(LABEL),
            color_attachments: &[sum.clear_attachment()],
            depth_stencil_attachment: None,
            timestamp_writes: timer.render_writes(LABEL),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some(pipeline) = pipeline {
            frame.draw(&mut pass, pipeline);
        }
    }
}
