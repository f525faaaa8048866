//! Shadow splat: PG07 section 4's shadow accumulation (step 3 of docs/method.md section 8). Each
//! proxy's shadow sphere of influence (`eta_shadow r`) is rasterized as its bounding mesh
//! at receiver-buffer resolution; receivers inside it add the proxy's log-visibility ZH,
//! sampled at `alpha = r/d` from the smoothly clamped table and rotated to `dhat` (PG07
//! eq. 4 and 8; SHEXP's replacement rules first), into four additively blended
//! `Rgba32Float` targets: `sum_i O_i^log`, 16 coefficients.

use super::fullscreen::render_pipeline;
use super::splat::{self, SplatFrame};
use super::target::{color_target, Target};
use crate::frame::Recorder;
use crate::pass_labels;

/// The pass's WGSL (after `splat.wgsl` and the shared snippets).
pub(crate) const SHADER: &str = include_str!("shadow_splat.wgsl");

/// Format of the four accumulation targets.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The shadow splat pipeline.
#[derive(Debug)]
pub(crate) struct ShadowSplat {
    pipeline: wgpu::RenderPipeline,
}

impl ShadowSplat {
    /// `layout`: the globals (group 0) and the splat receivers (group 1).
    pub fn new(device: &wgpu::Device, layout: &wgpu::PipelineLayout) -> Self {
        let module = super::shader::module(device, "shadow_splat::shader", &[super::shader::SPLAT, SHADER]);
        let target = color_target(FORMAT, true);
        let pipeline = render_pipeline(
            device,
            "shadow_splat::pipeline",
            layout,
            &module,
            &splat::geometry(),
            &[target.clone(), target.clone(), target.clone(), target],
            &[],
        );
        Self { pipeline }
    }

    /// Clears `log_sh` and, when `draw`, splats the first `count` proxies of `proxies` into it.
    pub fn encode(&self, rec: &mut Recorder<'_>, frame: &SplatFrame<'_>, log_sh: &[Target; 4]) {
        let attachments = log_sh.each_ref().map(Target::clear_attachment);
        let mut pass = rec.render_pass(pass_labels::SHADOW_SPLAT, &attachments, None);
        if frame.count > 0 {
            frame.draw(&mut pass, &self.pipeline);
        }
    }
}
