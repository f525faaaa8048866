//! `proxygi render`: one GPU frame, headless, to EXR (all layers) or PNG.

use std::path::Path;

use anyhow::Context;
use proxygi_core::ShadeParams;
use proxygi_passes::headless::render_to_file;
use proxygi_passes::renderer::RenderSettings;

use crate::cli::RenderArgs;

/// The largest display side the command accepts before it has a device (the device's own
/// limit is checked again when the renderer is built).
const MAX_SIZE: u32 = 16384;

/// The renderer's settings for the command-line arguments.
#[must_use]
pub fn settings_from_args(args: &RenderArgs) -> RenderSettings {
    RenderSettings {
        width: args.width,
        height: args.height,
        receiver_scale: args.receiver_scale,
        params: ShadeParams {
            eta_shadow: args.eta_shadow,
            eta_indirect: args.eta_indirect,
            exp_squarings: args.exp_squarings,
            indirect: args.indirect.into(),
            rules: args.rules.into(),
            normalization: args.normalization.into(),
            bounce: args.bounce.into(),
            sun: args.sun.into(),
            transfer: args.transfer.into(),
            ..ShadeParams::default()
        },
        accumulation: args.accumulation,
        coarse_receivers: args.coarse_receivers,
        upsample: args.upsample,
        fallback: args.fallback,
        exposure: args.exposure,
        ..RenderSettings::default()
    }
}

/// Checks the arguments with the renderer's validator, before the scene is loaded.
fn validate(args: &RenderArgs) -> anyhow::Result<RenderSettings> {
    if let Some(t) = args.time {
        anyhow::ensure!(t.is_finite(), "--time must be finite (got {t})");
    }
    let settings = settings_from_args(args);
    settings.validate(MAX_SIZE).context("invalid render settings")?;
    Ok(settings)
}

pub fn run(scene: Option<&Path>, args: &RenderArgs) -> anyhow::Result<()> {
    let settings = validate(args)?;
    let scene = super::load_scene(scene)?;
    let time = args.time.unwrap_or(scene.time);
    let summary = render_to_file(&scene, time, &settings, &args.out)
        .with_context(|| format!("cannot render {}", args.out.display()))?;
    eprintln!(
        "wrote {} ({}x{}, receiver buffer 1/{}, t = {time} s) on {}",
        summary.path.display(),
        summary.width,
        summary.height,
        args.receiver_scale,
        summary.adapter
    );
    let total: f64 = summary.timings.iter().map(|(_, ms)| ms).sum();
    for (pass, ms) in &summary.timings {
        eprintln!("  {pass:<24} {ms:8.3} ms");
    }
    eprintln!("  {:<24} {total:8.3} ms", "total (GPU)");
    if summary.non_finite > 0 {
        eprintln!("warning: {} non-finite samples in the layers", summary.non_finite);
    }
    Ok(())
}
