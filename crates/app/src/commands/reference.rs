//! `proxygi reference`: the Monte Carlo ground truth on the CPU, in the EXR layout of
//! `proxygi render`, with a progress bar on stderr.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use proxygi_scene::reference::{render_reference, ReferenceSettings};

use crate::cli::ReferenceArgs;

fn validate(args: &ReferenceArgs) -> anyhow::Result<()> {
    super::validate_film(args.width, args.height, args.spp, args.time)?;
    let ext = args.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    anyhow::ensure!(
        ext.as_deref() == Some("exr"),
        "--out {}: the reference is written as EXR (use a .exr file name)",
        args.out.display()
    );
    Ok(())
}

pub fn run(scene: Option<&Path>, args: &ReferenceArgs) -> anyhow::Result<()> {
    validate(args)?;
    let scene = super::load_scene(scene)?;
    let settings = ReferenceSettings {
        width: args.width,
        height: args.height,
        spp: args.spp,
        time: args.time.unwrap_or(scene.time),
        mode: args.geometry,
        lighting: args.lighting,
        bounce: args.bounce,
        bounces: args.bounces,
        seed: args.seed,
    };
    let bar = ProgressBar::new(u64::from(args.height));
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} rows, {elapsed} (eta {eta})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("reference {}x{} @ {} spp", args.width, args.height, args.spp));
    let start = Instant::now();
    let layers = render_reference(&scene, &settings, &|done, _| bar.set_position(u64::from(done)))
        .with_context(|| format!("cannot set up the reference of {}", scene.name))?;
    bar.finish_and_clear();
    layers.write_exr(&args.out).with_context(|| format!("cannot write {}", args.out.display()))?;
    eprintln!(
        "wrote {} ({}x{}, {} spp, geometry {:?}, lighting {:?}, bounces {}) in {:.1} s",
        args.out.display(),
        args.width,
        args.height,
        args.spp,
        settings.mode,
        settings.lighting,
        settings.bounces,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
