//! Indirect splat: PG07 section 4's indirect accumulation (step 4 of docs/method.md section 8).
//! Each proxy's indirect sphere of influence (`eta_indirect r`) is rasterized like the
//! shadow's; receivers inside it add `rho_i/pi I_i . H(N_p)` (rgb) and `omega_i` (a) into one
//! additively blended `Rgba32Float` target, with the point-sampled (PG07 eq. 13), averaged
//! (eq. 14-15, the paper's fit of `D`) or exact (eq. 16-17, the packed `M` table with `Lhat`
//! rotated into the proxy's frame) operator, and into a second one (`Rg32Float`) the log of
//! the ground's light the proxy leaves them, `ln(1 - F_i)` (docs/method.md 6.7), and its
//! `omega_i` where they lie outside its shadow sphere (6.5): the same receivers and sums as
//! the tiled path's.

use proxygi_core::IndirectOperator;

use super::fullscreen::render_pipeline;
use super::splat::{self, SplatFrame};
use super::target::{color_target, Target};
use crate::frame::Recorder;
use crate::overrides::Specialization;
use crate::pass_labels;
use crate::pipeline_cache::PipelineCache;

/// The pass's WGSL (after `splat.wgsl` and the shared snippets).
pub(crate) const SHADER: &str = include_str!("indirect_splat.wgsl");

/// Format of the accumulation target.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of the extra sums (`accumulate.indirect_extras`).
pub(crate) const EXTRAS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;

/// The indirect splat pipelines, one per shading [`Specialization`] (built on first use).
#[derive(Debug)]
pub(crate) struct IndirectSplat {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    pipelines: PipelineCache<wgpu::RenderPipeline>,
}

impl IndirectSplat {
    /// `layout`: the globals (group 0) and the splat receivers (group 1).
    pub fn new(device: &wgpu::Device, layout: &wgpu::PipelineLayout) -> Self {
        let module = super::shader::module(device, "indirect_splat::shader", &[super::shader::SPLAT, SHADER]);
        Self { module, layout: layout.clone(), pipelines: PipelineCache::default() }
    }

    /// Clears `sum` and `extras` and, unless the indirect operator of `key` is off, splats
    /// the first `count` proxies of `frame` into them with `key`'s pipeline.
    pub fn encode(
        &mut self,
        rec: &mut Recorder<'_>,
        frame: &SplatFrame<'_>,
        key: Specialization,
        (sum, extras): (&Target, &Target),
    ) {
        let device = rec.device;
        let pipeline = (key.indirect_operator != Some(IndirectOperator::Off) && frame.count > 0).then(|| {
            self.pipelines.get(key, |key| {
                render_pipeline(
                    device,
                    "indirect_splat::pipeline",
                    &self.layout,
                    &self.module,
                    &splat::geometry(),
                    &[color_target(FORMAT, true), color_target(EXTRAS_FORMAT, true)],
                    &key.constants(),
                )
            })
        });
        let mut pass = rec.render_pass(
            pass_labels::INDIRECT_SPLAT,
            &[sum.clear_attachment(), extras.clear_attachment()],
            None,
        );
        if let Some(pipeline) = pipeline {
            frame.draw(&mut pass, pipeline);
        }
    }
}
