//! `proxygi compare`: the mean FLIP error (`figures::metrics::flip`) between two PNGs of
//! the same size, failing above a tolerance. The tests compare the browser's render of the
//! default scene (Dawn) with the native one (lavapipe) with it.

use std::path::Path;

use anyhow::{ensure, Context};

use crate::cli::CompareArgs;
use proxygi_eval::figures::metrics::flip;

/// A PNG as RGB8, with its size.
fn read_rgb(path: &Path) -> anyhow::Result<(Vec<u8>, u32, u32)> {
    let image = image::open(path).with_context(|| format!("cannot read {}", path.display()))?.to_rgb8();
    let (width, height) = image.dimensions();
    Ok((image.into_raw(), width, height))
}

pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    ensure!(
        args.max_mean_flip.is_finite() && args.max_mean_flip >= 0.0,
        "--max-mean-flip must be a number >= 0 (got {})",
        args.max_mean_flip
    );
    let (test, width, height) = read_rgb(&args.test)?;
    let (reference, ref_width, ref_height) = read_rgb(&args.reference)?;
    ensure!(
        (width, height) == (ref_width, ref_height),
        "{} is {width}x{height}, {} is {ref_width}x{ref_height}",
        args.test.display(),
        args.reference.display()
    );
    let (mean, errors) = flip(&test, &reference, width, height);
    if let Some(path) = &args.error_map {
        let grey: Vec<u8> = errors.iter().map(|e| (e.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
        image::GrayImage::from_raw(width, height, grey)
            .context("the error map has the images' size")?
            .save(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    println!(
        "mean FLIP {mean:.5} between {} and {} ({width}x{height}; tolerance {})",
        args.test.display(),
        args.reference.display(),
        args.max_mean_flip
    );
    ensure!(mean <= args.max_mean_flip, "mean FLIP {mean:.5} exceeds the tolerance {}", args.max_mean_flip);
    Ok(())
}
