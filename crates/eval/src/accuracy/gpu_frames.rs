//! The GPU side of `proxygi accuracy`: one scene rendered with every compared setting, one
//! renderer per scene (`Renderer::set_settings` between frames), each frame captured and its
//! display-resolution direct and indirect layers read back.

use anyhow::Context;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::settings::Upsample;
use proxygi_passes::Gpu;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::Scene;
use serde::{Serialize, Serializer};

use crate::figures::frames::capture;

/// One compared setting: a combination of the `--flag a,b` lists (`ShadingArgs::sweep`) at
/// one receiver scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    /// The whole setting a frame is rendered with.
    pub settings: RenderSettings,
}

impl Variant {
    /// `settings` at `receiver_scale`: 1 is accumulated and shaded at every display pixel
    /// (`Upsample::Full`); else the receiver buffer is display / k per axis, bilaterally
    /// upsampled (PG07 section 4.2).
    #[must_use]
    pub fn new(settings: &RenderSettings, receiver_scale: u32) -> Self {
        let upsample = if receiver_scale == 1 { Upsample::Full } else { Upsample::Bilateral };
        Self { settings: RenderSettings { receiver_scale, upsample, ..*settings } }
    }
}

/// The JSON of a variant: the choices the report compares by, under the names the document
/// has always used.
#[derive(Serialize)]
struct VariantJson {
    rules: proxygi_core::RuleSet,
    indirect_operator: proxygi_core::IndirectOperator,
    normalization: proxygi_core::indirect::Normalization,
    bounce: proxygi_core::bounce::Bounce,
    sun: proxygi_core::sun::SunModel,
    transfer: proxygi_core::lit_cosine::TransferModel,
    receiver_scale: u32,
    sampling: proxygi_passes::settings::Sampling,
    refine_tolerance: f32,
    eta_shadow: f32,
    eta_indirect: f32,
    accumulation: proxygi_passes::settings::Accumulation,
}

impl Serialize for Variant {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (s, p) = (&self.settings, &self.settings.params);
        VariantJson {
            rules: p.rules,
            indirect_operator: p.indirect,
            normalization: p.normalization,
            bounce: p.bounce,
            sun: p.sun,
            transfer: p.transfer,
            receiver_scale: s.receiver_scale,
            sampling: s.sampling,
            refine_tolerance: s.refine_tolerance,
            eta_shadow: p.eta_shadow,
            eta_indirect: p.eta_indirect,
            accumulation: s.accumulation,
        }
        .serialize(serializer)
    }
}

/// Every variant of `scene` at its own time, in order.
///
/// # Errors
/// Renderer creation, a frame or a read-back fails.
pub fn render_variants(gpu: &Gpu, scene: &Scene, variants: &[Variant]) -> anyhow::Result<Vec<FrameLayers>> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let Some(first) = variants.first() else { return Ok(Vec::new()) };
    let mut renderer =
        Renderer::new(device, queue, scene, &first.settings).context("creating the renderer")?;
    let pose = scene.pose_at(scene.time);
    variants
        .iter()
        .map(|variant| {
            renderer.set_settings(device, queue, &variant.settings).context("applying the settings")?;
            capture(gpu, &mut renderer, &pose, &scene.camera)
        })
        .collect()
}
