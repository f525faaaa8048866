//! The GPU side of `proxygi accuracy`: one scene rendered with every compared setting, one
//! renderer per scene (`Renderer::set_settings` between frames), each frame captured and its
//! display-resolution direct and indirect layers read back.

use anyhow::Context;
use proxygi_core::bounce::Bounce;
use proxygi_core::indirect::Normalization;
use proxygi_core::lit_cosine::TransferModel;
use proxygi_core::sun::SunModel;
use proxygi_core::{IndirectOperator, RuleSet, ShadeParams};
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::settings::Upsample;
use proxygi_passes::Gpu;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::Scene;
use serde::Serialize;

/// One compared setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Variant {
    /// The replacement rules (docs/method.md section 4).
    pub rules: RuleSet,
    #[serde(rename = "indirect_operator")]
    pub indirect: IndirectOperator,
    /// The indirect light's overlap normalization (docs/method.md section 6.5).
    pub normalization: Normalization,
    /// What the proxies re-radiate (docs/method.md section 6.6).
    pub bounce: Bounce,
    /// How the direct term lights with the sun (docs/method.md section 5.1).
    pub sun: SunModel,
    /// How the direct term's lighting transfer is made (docs/method.md section 5.2).
    pub transfer: TransferModel,
    /// 1: accumulated and shaded at every display pixel (`Upsample::Full`); else the receiver
    /// buffer is display / k per axis, bilaterally upsampled (PG07 section 4.2).
    pub receiver_scale: u32,
}

impl Variant {
    /// `base` with this variant's rules, operator, normalization, bounce, sun, transfer and
    /// receiver scale.
    #[must_use]
    pub fn settings(&self, base: &RenderSettings) -> RenderSettings {
        let params = ShadeParams {
            rules: self.rules,
            indirect: self.indirect,
            normalization: self.normalization,
            bounce: self.bounce,
            sun: self.sun,
            transfer: self.transfer,
            ..base.params
        };
        let upsample = if self.receiver_scale == 1 { Upsample::Full } else { Upsample::Bilateral };
        RenderSettings { params, receiver_scale: self.receiver_scale, upsample, ..*base }
    }
}

/// Every variant of `scene` at its own time, in order.
///
/// # Errors
/// Renderer creation, a frame or a read-back fails.
pub fn render_variants(
    gpu: &Gpu,
    scene: &Scene,
    base: &RenderSettings,
    variants: &[Variant],
) -> anyhow::Result<Vec<FrameLayers>> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let Some(first) = variants.first() else { return Ok(Vec::new()) };
    let mut renderer =
        Renderer::new(device, queue, scene, &first.settings(base)).context("creating the renderer")?;
    renderer.set_capture(true);
    let pose = scene.pose_at(scene.time);
    variants
        .iter()
        .map(|variant| {
            renderer.set_settings(device, queue, &variant.settings(base)).context("applying the settings")?;
            renderer.render(device, queue, &pose, &scene.camera).context("rendering a frame")?;
            renderer.wait_timings(device);
            renderer.read_layers(device, queue).context("reading the frame's layers")
        })
        .collect()
}
