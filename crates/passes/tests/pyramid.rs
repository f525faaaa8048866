//! The adaptive receiver pyramid (docs/method.md 8.1) against the frames it sits between: at
//! tolerance 0 every block with receivers is refined down to 1/1 and the frame is the
//! full-resolution frame; as the tolerance grows it shades fewer samples while staying closer
//! to the full-resolution frame than the uniform receiver buffer it starts from, and past
//! every spread it is that uniform frame.

mod common;

use proxygi_passes::accumulate::{Accumulation, SamplesShaded, Sampling, Upsample};
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::settings::CoarseReceivers;
use proxygi_passes::{buffers, Capture};
use proxygi_scene::Scene;

const WIDTH: u32 = 96;
const HEIGHT: u32 = 64;

fn settings(sampling: Sampling, receiver_scale: u32, refine_tolerance: f32) -> RenderSettings {
    RenderSettings {
        width: WIDTH,
        height: HEIGHT,
        receiver_scale,
        sampling,
        refine_tolerance,
        ..RenderSettings::default()
    }
}

/// The frame's irradiance (direct + indirect) per pixel, the samples it shaded, and with
/// `Capture::All` the level images.
struct Frame {
    irradiance: Vec<glam::Vec3>,
    alpha: Vec<f32>,
    shaded: SamplesShaded,
    level: Vec<f32>,
    refined: Vec<f32>,
}

fn frame(scene: &Scene, settings: &RenderSettings) -> Frame {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut renderer = Renderer::new(device, queue, scene, settings).expect("renderer");
    renderer.set_capture(Capture::All);
    renderer.render(device, queue, &scene.pose_at(1.0), &scene.camera).expect("frame");
    let layers = renderer.read_layers(device, queue).expect("layers");
    let image = |id| {
        let named = renderer.buffers().into_iter().find(|b| b.id == id).expect("a level image");
        common::read_float_texture(&gpu, &named.texture).iter().map(|t| t[0]).collect::<Vec<_>>()
    };
    Frame {
        irradiance: layers.irradiance.clone(),
        alpha: layers.alpha.clone(),
        shaded: renderer.samples_shaded(device, queue).expect("samples"),
        level: image(buffers::SAMPLING_LEVEL),
        refined: image(buffers::SAMPLING_REFINED),
    }
}

/// Relative RMSE of `a` against `b` over the receiver pixels, and the largest difference
/// relative to `b`'s largest irradiance.
fn errors(a: &Frame, b: &Frame) -> (f64, f64) {
    let (mut diff, mut norm, mut max_diff, mut max_b) = (0.0, 0.0, 0.0f64, 0.0f64);
    for i in 0..b.irradiance.len() {
        if b.alpha[i] < 0.5 {
            continue;
        }
        let d = f64::from((a.irradiance[i] - b.irradiance[i]).length());
        diff += d * d;
        norm += f64::from(b.irradiance[i].length_squared());
        max_diff = max_diff.max(d);
        max_b = max_b.max(f64::from(b.irradiance[i].length()));
    }
    ((diff / norm).sqrt(), max_diff / max_b)
}

#[test]
fn tolerance_zero_is_the_full_resolution_frame() {
    let scene = Scene::default_scene();
    let full =
        frame(&scene, &RenderSettings { upsample: Upsample::Full, ..settings(Sampling::Uniform, 1, 0.0) });
    // Level 0 from PG07's raster splats on receivers rasterized at 1/8 (its texel centres
    // sit where the finer, reduced levels' do not): the finer levels still reach every pixel.
    let raster = RenderSettings {
        accumulation: Accumulation::Raster,
        coarse_receivers: CoarseReceivers::Raster,
        ..settings(Sampling::Adaptive, 8, 0.0)
    };
    let (rmse, max) = errors(&frame(&scene, &raster), &full);
    assert!(rmse < 1e-5 && max < 1e-4, "raster level 0: relative RMSE {rmse:e}, max {max:e}");
    let adaptive = frame(&scene, &settings(Sampling::Adaptive, 8, 0.0));
    // Every tile of a level that holds receivers (blocks of sky alone are never refined): at
    // most 12 x 8, 24 x 16, 48 x 32 and 96 x 64.
    let scales: Vec<u32> = adaptive.shaded.levels.iter().map(|&(scale, _)| scale).collect();
    assert_eq!(scales, vec![8, 4, 2, 1]);
    assert_eq!(adaptive.shaded.levels[1], (4, 384), "every block of 1/8 holds a receiver");
    assert!(adaptive.shaded.levels[3].1 <= 6144);
    assert_eq!(full.shaded.levels, vec![(1, 6144)]);
    // The same per-point sums in the same order: only the last bits of the interpolation's
    // weights (normalized at one tap) differ.
    let (rmse, max) = errors(&adaptive, &full);
    assert!(rmse < 1e-5 && max < 1e-4, "relative RMSE {rmse:e}, max {max:e}");
    // Every receiver pixel read the finest level; the background none.
    for i in 0..adaptive.alpha.len() {
        if adaptive.alpha[i] > 0.5 {
            assert_eq!((adaptive.level[i], adaptive.refined[i]), (3.0, 3.0), "pixel {i}");
        }
    }
}

#[test]
fn the_tolerance_trades_samples_for_error() {
    let scene = Scene::default_scene();
    let full =
        frame(&scene, &RenderSettings { upsample: Upsample::Full, ..settings(Sampling::Uniform, 1, 0.0) });
    let uniform = frame(&scene, &settings(Sampling::Uniform, 8, 0.0));
    assert_eq!(uniform.shaded.levels, vec![(8, 96)]);
    assert!(uniform.level.iter().chain(&uniform.refined).all(|&l| l == 0.0), "uniform frames refine nothing");
    let (uniform_error, _) = errors(&uniform, &full);
    let mut last = u64::MAX;
    for tolerance in [0.02, 0.1, 0.2] {
        let adaptive = frame(&scene, &settings(Sampling::Adaptive, 8, tolerance));
        let samples = adaptive.shaded.total();
        let (error, _) = errors(&adaptive, &full);
        assert!(samples <= last, "tolerance {tolerance}: {samples} samples, {last} at the smaller one");
        assert!(
            samples > 96 && samples < 96 + 384 + 1536 + 6144,
            "tolerance {tolerance}: {:?}",
            adaptive.shaded
        );
        assert!(
            error < uniform_error,
            "tolerance {tolerance}: error {error} against uniform 1/8's {uniform_error}"
        );
        // A pixel reads no level finer than one shaded there.
        assert!(adaptive.level.iter().zip(&adaptive.refined).all(|(l, r)| l <= r));
        last = samples;
    }
    // A tolerance no spread reaches refines nothing: the uniform frame, bit for bit.
    let never = frame(&scene, &settings(Sampling::Adaptive, 8, 1e6));
    assert_eq!(never.shaded.total(), 96);
    assert_eq!(never.irradiance, uniform.irradiance);
}
