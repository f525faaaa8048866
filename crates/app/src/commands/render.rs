//! `proxygi render`: one GPU frame, headless, to EXR (all layers) or PNG.

use std::path::Path;

use anyhow::Context;
use proxygi_core::ShadeParams;
use proxygi_passes::accumulate::{Fallback, Upsample};
use proxygi_passes::headless::render_to_file;
use proxygi_passes::renderer::RenderSettings;

use crate::cli::{FallbackArg, RenderArgs, UpsampleArg};

/// The renderer's settings for the command-line arguments.
#[must_use]
pub fn settings_from_args(args: &RenderArgs) -> RenderSettings {
    let defaults = ShadeParams::default();
    RenderSettings {
        width: args.width,
        height: args.height,
        receiver_scale: args.receiver_scale,
        params: ShadeParams {
            eta_shadow: args.eta_shadow,
            eta_indirect: args.eta_indirect,
            exp_squarings: args.exp_squarings.unwrap_or(defaults.exp_squarings),
            indirect: args.indirect.into(),
            ..defaults
        },
        upsample: match args.upsample {
            UpsampleArg::Bilateral => Upsample::Bilateral,
            UpsampleArg::Bilinear => Upsample::Bilinear,
            UpsampleArg::Full => Upsample::Full,
        },
        fallback: match args.fallback {
            FallbackArg::Reshade => Fallback::Reshade,
            FallbackArg::Interpolate => Fallback::InterpolateShaded,
        },
        exposure: args.exposure,
        ..RenderSettings::default()
    }
}

/// Checks what the GPU would otherwise reject late, with the argument's name.
fn validate(args: &RenderArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=16384).contains(&args.width) && (1..=16384).contains(&args.height),
        "--width and --height must be between 1 and 16384 (got {}x{})",
        args.width,
        args.height
    );
    for (name, eta) in [("--eta-shadow", args.eta_shadow), ("--eta-indirect", args.eta_indirect)] {
        anyhow::ensure!(eta.is_finite() && eta > 1.0, "{name} must be a finite number > 1 (got {eta})");
    }
    anyhow::ensure!(args.exposure.is_finite(), "--exposure must be finite");
    if let Some(k) = args.exp_squarings {
        anyhow::ensure!(k <= 8, "--exp-squarings must be at most 8 (got {k})");
    }
    if let Some(t) = args.time {
        anyhow::ensure!(t.is_finite(), "--time must be finite");
    }
    Ok(())
}

pub fn run(scene: Option<&Path>, args: &RenderArgs) -> anyhow::Result<()> {
    validate(args)?;
    let scene = super::load_scene(scene)?;
    let time = args.time.unwrap_or(scene.time);
    let settings = settings_from_args(args);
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
