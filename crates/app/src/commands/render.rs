//! `proxygi render`: one GPU frame, headless, to EXR (all layers) or PNG.

use std::path::Path;

use anyhow::Context;
use proxygi_passes::headless::render_to_file;
use proxygi_passes::renderer::RenderSettings;
use proxygi_scene::load_environment;

use crate::cli::RenderArgs;

/// The largest display side the command accepts before it has a device (the device's own
/// limit is checked again when the renderer is built).
const MAX_SIZE: u32 = 16384;

/// The renderer's settings for the command-line arguments.
///
/// # Errors
/// A flag given a list of values.
fn settings_from_args(args: &RenderArgs) -> anyhow::Result<RenderSettings> {
    let base = RenderSettings {
        width: args.width,
        height: args.height,
        receiver_scale: args.receiver_scale,
        ..RenderSettings::default()
    };
    Ok(args.shading.single(&base)?)
}

/// Checks the arguments with the renderer's validator, before the scene is loaded.
fn validate(args: &RenderArgs) -> anyhow::Result<RenderSettings> {
    if let Some(t) = args.time {
        anyhow::ensure!(t.is_finite(), "--time must be finite (got {t})");
    }
    let settings = settings_from_args(args)?;
    settings.validate(MAX_SIZE).context("invalid render settings")?;
    Ok(settings)
}

pub fn run(scene: Option<&Path>, args: &RenderArgs) -> anyhow::Result<()> {
    let settings = validate(args)?;
    let mut scene = super::load_scene(scene)?;
    if let Some(path) = &args.environment {
        scene.set_environment(load_environment(path, 1.0, 0.0).context("cannot load the environment")?);
    }
    let time = args.time.unwrap_or(scene.time);
    let summary = render_to_file(&scene, time, &settings, &args.out, args.frames)
        .with_context(|| format!("cannot render {}", args.out.display()))?;
    eprintln!(
        "wrote {} ({}x{}, receiver buffer 1/{}, t = {time} s) on {}",
        summary.path.display(),
        summary.width,
        summary.height,
        args.receiver_scale,
        summary.adapter
    );
    if summary.frames > 1 {
        eprintln!("GPU time per pass, median of {} frames after a warm-up frame:", summary.frames);
    }
    let total: f64 = summary.timings.iter().map(|(_, ms)| ms).sum();
    for (pass, ms) in &summary.timings {
        eprintln!("  {pass:<24} {ms:8.3} ms");
    }
    eprintln!("  {:<24} {total:8.3} ms", "total (GPU)");
    eprintln!("  {:<24} {:8.3} ms", "wall (frame)", summary.wall_ms);
    let levels: Vec<String> =
        summary.samples_shaded.levels.iter().map(|(scale, n)| format!("{n} at 1/{scale}")).collect();
    eprintln!("receiver samples shaded: {} ({})", summary.samples_shaded.total(), levels.join(", "));
    if summary.non_finite > 0 {
        eprintln!("warning: {} non-finite samples in the layers", summary.non_finite);
    }
    Ok(())
}
