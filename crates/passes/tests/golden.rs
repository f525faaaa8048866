//! Golden images of whole frames, compared with NVIDIA's FLIP metric (`nv-flip`, as wgpu's
//! own test harness does).
//!
//! References live in `tests/golden/NAME.png`. A missing reference fails the test unless
//! `UPDATE_GOLDEN=1`, which writes it (and replaces a mismatching one). On failure the
//! render and a FLIP error map are written to `target/test-output/passes/NAME-actual.png`
//! and `NAME-difference.png`.
//!
//! Thresholds: mean FLIP <= 0.01 and 99th-percentile FLIP <= 0.1. FLIP is 0 for identical
//! images and about 0.1 for a just-noticeable local difference at the default viewing
//! distance (67 pixels per degree). Re-rendering on the same driver is bit-exact; another
//! driver differs by float rounding in the receivers (silhouette pixels switching between
//! the upsampler and its fallback), which stays far below these values, while a wrong
//! shadow, a missing bounce or a colour-space slip moves the mean above 0.02.

mod common;

use std::path::PathBuf;

use proxygi_core::ShadeParams;
use proxygi_passes::accumulate::Upsample;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::settings::{Accumulation, CoarseReceivers};
use proxygi_scene::Scene;

const MEAN_LIMIT: f32 = 0.01;
const P99_LIMIT: f32 = 0.1;

fn golden_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden"))
}

fn rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// Compares `rgba` (`width * height` pixels) with the reference `name`.
fn compare_golden(name: &str, width: u32, height: u32, rgba: &[u8]) {
    let path = golden_dir().join(format!("{name}.png"));
    let update = std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1");
    let save = |path: &std::path::Path, w, h, data: Vec<u8>| {
        image::RgbImage::from_raw(w, h, data)
            .expect("sized buffer")
            .save(path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    };
    let Ok(reference) = image::open(&path) else {
        if update {
            std::fs::create_dir_all(golden_dir()).expect("golden folder");
            save(&path, width, height, rgb(rgba));
            eprintln!("wrote the missing reference {}", path.display());
            return;
        }
        panic!("{} is missing: run with UPDATE_GOLDEN=1 to create it", path.display());
    };
    let reference = reference.to_rgb8();
    assert_eq!(reference.dimensions(), (width, height), "{name}: reference size");
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(width, height, reference.as_raw()),
        nv_flip::FlipImageRgb8::with_data(width, height, &rgb(rgba)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mut pool = nv_flip::FlipPool::from_image(&error);
    let (mean, p99) = (pool.mean(), pool.get_percentile(0.99, false));
    eprintln!("{name}: FLIP mean {mean:.5}, 99th percentile {p99:.5}");
    if mean <= MEAN_LIMIT && p99 <= P99_LIMIT {
        return;
    }
    let out = common::output_dir();
    save(&out.join(format!("{name}-actual.png")), width, height, rgb(rgba));
    let difference = error.apply_color_lut(&nv_flip::magma_lut());
    save(&out.join(format!("{name}-difference.png")), width, height, difference.to_vec());
    if update {
        save(&path, width, height, rgb(rgba));
        eprintln!("replaced {}", path.display());
        return;
    }
    panic!(
        "{name}: FLIP mean {mean:.4} (limit {MEAN_LIMIT}), 99th percentile {p99:.4} (limit \
         {P99_LIMIT}); see {}",
        out.display()
    );
}

/// The golden frames `(name, width, height, rgba)` with the coarse receivers from `source`
/// and the proxies accumulated by `accumulation`, all from one renderer (pipeline
/// compilation dominates a test's time), which also exercises `set_scene` and
/// `set_settings` between frames.
fn golden_frames(
    source: CoarseReceivers,
    accumulation: Accumulation,
) -> Vec<(&'static str, u32, u32, Vec<u8>)> {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let default_scene = Scene::default_scene();
    let bilateral = RenderSettings {
        width: 128,
        height: 128,
        receiver_scale: 2,
        coarse_receivers: source,
        accumulation,
        params: ShadeParams::paper(),
        ..RenderSettings::uniform()
    };
    let mut renderer = Renderer::new(device, queue, &default_scene, &bilateral).expect("renderer");
    renderer.render(device, queue, &default_scene.pose_at(1.0), &default_scene.camera).expect("frame");
    let first = renderer.read_rgba8(device, queue).expect("readback");

    let spheres = Scene::builtin("spheres").expect("built-in spheres scene");
    let full = RenderSettings {
        width: 128,
        height: 96,
        upsample: Upsample::Full,
        accumulation,
        params: ShadeParams::paper(),
        ..RenderSettings::uniform()
    };
    renderer.set_scene(device, queue, &spheres).expect("scene");
    renderer.set_settings(device, queue, &full).expect("settings");
    renderer.render(device, queue, &spheres.pose_at(0.0), &spheres.camera).expect("frame");
    let second = renderer.read_rgba8(device, queue).expect("readback");
    vec![("default_128_bilateral_k2", 128, 128, first), ("spheres_128x96_full", 128, 96, second)]
}

#[test]
fn golden_frames_match() {
    for (name, width, height, rgba) in golden_frames(CoarseReceivers::default(), Accumulation::default()) {
        compare_golden(name, width, height, &rgba);
    }
}

/// The sRGB decoding of an 8-bit value.
fn linear(byte: u8) -> f64 {
    let c = f64::from(byte) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The one-pass resolve (issue: a display-resolution resolve) against the frames of the
/// path it replaced (separate upsampling and composite passes), kept in
/// `tests/golden/before_resolve/` (rendered with the coarse receivers rasterized and the
/// raster accumulation, as then):
/// the same scenes and settings must give the same image
/// within the 8-bit rounding of the sRGB encoding, which moved from the render target's
/// hardware encode into the shader (exact formula, round to nearest). Stated tolerances:
/// every channel within 1 of 255, relative RMSE of the linear values <= 0.5%, FLIP mean
/// <= 0.02 (FLIP weighs one-level steps in dark pixels; the previous path's own golden
/// limit is 0.01).
#[test]
fn the_resolve_changes_the_previous_frames_only_by_rounding() {
    let dir = golden_dir().join("before_resolve");
    for (name, width, height, rgba) in golden_frames(CoarseReceivers::Raster, Accumulation::Raster) {
        let path = dir.join(format!("{name}.png"));
        let reference = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
        let actual = rgb(&rgba);
        let worst = reference.as_raw().iter().zip(&actual).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
        assert!(worst <= 1, "{name}: a channel differs by {worst} of 255 from the previous path");
        let (mut error, mut total) = (0.0, 0.0);
        for (a, b) in reference.as_raw().iter().zip(&actual) {
            error += (linear(*a) - linear(*b)).powi(2);
            total += linear(*a).powi(2);
        }
        let relative_rmse = (error / total).sqrt();
        assert!(relative_rmse <= 0.005, "{name}: relative RMSE {relative_rmse:.5} against the previous path");
        let flip = nv_flip::flip(
            nv_flip::FlipImageRgb8::with_data(width, height, reference.as_raw()),
            nv_flip::FlipImageRgb8::with_data(width, height, &actual),
            nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        );
        let mean = nv_flip::FlipPool::from_image(&flip).mean();
        eprintln!("{name}: against the previous path: max step {worst}, relative RMSE {relative_rmse:.5}, FLIP mean {mean:.5}");
        assert!(mean <= 0.02, "{name}: FLIP mean {mean:.4} against the previous path");
    }
}
