//! The composite (inside the resolve) against CPU evaluations: receivers get
//! `albedo * E / pi` for the frame's irradiance `E`, the background is the environment's radiance along the view ray (SH or
//! rotated equirect image), and the display image is the ACES fit of the exposed radiance,
//! sRGB-encoded.

mod common;

use std::sync::Arc;

use glam::{UVec2, Vec2, Vec3, Vec4};
use proxygi_core::tone_map::aces_fitted;
use proxygi_passes::composite::CompositeSettings;
use proxygi_passes::readback;
use proxygi_passes::view::FrameView;
use proxygi_passes::{RenderSettings, Renderer};
use proxygi_scene::{EnvImage, Environment, Scene};

fn srgb_byte(linear: f32) -> f32 {
    let c = if linear <= 0.0031308 { linear * 12.92 } else { 1.055 * linear.powf(1.0 / 2.4) - 0.055 };
    c * 255.0
}

struct Composited {
    beauty: Vec<Vec4>,
    display: Vec<u8>,
    /// Direct plus indirect irradiance, 0 on the background.
    irradiance: Vec<Vec3>,
    /// 1 where a receiver covers the pixel.
    coverage: Vec<f32>,
    view: proxygi_passes::view::FrameView,
}

/// One captured frame of `scene` with the composite `settings`, through the renderer (the
/// composite runs inside the resolve).
fn composite(
    gpu: &proxygi_passes::Gpu,
    scene: &Scene,
    size: UVec2,
    settings: CompositeSettings,
) -> Composited {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let render = RenderSettings {
        width: size.x,
        height: size.y,
        exposure: settings.exposure_ev,
        env_intensity: settings.env_intensity,
        env_rotation_deg: settings.env_rotation_deg,
        show_background: settings.show_background,
        ..RenderSettings::default()
    };
    let mut renderer = Renderer::new(device, queue, scene, &render).expect("renderer");
    renderer.set_capture(proxygi_passes::Capture::Layers);
    renderer.render(device, queue, &scene.pose_at(scene.time), &scene.camera).expect("frame");
    let layers = renderer.read_layers(device, queue).expect("layers");
    let beauty = renderer
        .buffers()
        .into_iter()
        .find(|b| b.id == proxygi_passes::buffers::BEAUTY)
        .expect("beauty buffer");
    Composited {
        beauty: readback::read_rgba32f(device, queue, &beauty.texture, "beauty").unwrap(),
        display: renderer.read_rgba8(device, queue).unwrap(),
        irradiance: layers.irradiance.clone(),
        coverage: layers.alpha.clone(),
        view: FrameView::new(&scene.camera, size).expect("view"),
    }
}

/// Composite settings: exposure (stops), environment intensity and extra rotation (degrees),
/// background shown.
fn settings(
    exposure: f32,
    env_intensity: f32,
    env_rotation_deg: f32,
    show_background: bool,
) -> CompositeSettings {
    RenderSettings { exposure, env_intensity, env_rotation_deg, show_background, ..RenderSettings::default() }
        .composite()
}

/// The world direction through the centre of display pixel `(x, y)`.
fn view_ray(view: &proxygi_passes::view::FrameView, x: u32, y: u32) -> Vec3 {
    let ndc = Vec2::new(
        2.0 * (x as f32 + 0.5) / view.size.x as f32 - 1.0,
        1.0 - 2.0 * (y as f32 + 0.5) / view.size.y as f32,
    );
    let p = view.world_from_clip * Vec4::new(ndc.x, ndc.y, 0.5, 1.0);
    (p.truncate() / p.w - view.eye).normalize()
}

#[test]
fn receivers_get_albedo_times_irradiance_over_pi_and_the_tone_map_matches() {
    let gpu = common::gpu();
    // Plane albedo 0.8, black sphere, constant environment radiance 1 (see spheres.json).
    let scene = Scene::builtin("spheres").expect("built-in spheres scene");
    let size = UVec2::new(48, 40);
    let settings = settings(-1.0, 1.0, 0.0, true);
    let out = composite(&gpu, &scene, size, settings);
    let positions = common::rasterize(&gpu, &scene, size, 2);
    let position = readback::read_rgba32f(&gpu.device, &gpu.queue, &positions.display.position, "p").unwrap();
    let (mut receivers, mut background) = (0, 0);
    for (i, (b, p)) in out.beauty.iter().zip(&position).enumerate() {
        // position.w is the surface's object id (> 0) where there is one.
        assert_eq!(out.coverage[i], if p.w > 0.0 { 1.0 } else { 0.0 }, "pixel {i}: coverage");
        let expected = if p.w > 0.5 {
            receivers += 1;
            // On the plane (y = 0) 0.8 * E / pi, on the black sphere 0.
            if p.y.abs() < 1e-3 {
                0.8 * out.irradiance[i] / std::f32::consts::PI
            } else {
                Vec3::ZERO
            }
        } else {
            background += 1;
            // L = c0 * y00 = sqrt(4 pi) / (2 sqrt(pi)) = 1.
            Vec3::ONE
        };
        // The albedo target is Rgba16Float (relative rounding 2^-11 = 4.9e-4), the rest f32.
        let tolerance = 1e-3 * expected.max_element().max(1.0);
        assert!((b.truncate() - expected).abs().max_element() < tolerance, "pixel {i}: {b} vs {expected}");
        assert_eq!(b.w, if p.w > 0.5 { 1.0 } else { 0.0 });
        let mapped = aces_fitted(b.truncate() * 0.5);
        for c in 0..3 {
            let want = srgb_byte(mapped[c]);
            let got = f32::from(out.display[4 * i + c]);
            // The shader's sRGB encode and unorm conversion round to nearest; allow one step
            // for f32 paths.
            assert!((got - want).abs() <= 1.0, "pixel {i} channel {c}: {got} vs {want:.2}");
        }
        assert_eq!(out.display[4 * i + 3], 255);
    }
    assert!(receivers > 100 && background > 100, "{receivers} receivers, {background} background");
}

#[test]
fn background_is_the_rotated_equirect_image() {
    let gpu = common::gpu();
    let mut scene = Scene::builtin("spheres").expect("built-in spheres scene");
    // A smooth image: radiance (1.5 + x, 1.5 + y, 1.5 + z) at the direction of each texel
    // centre, so bilinear filtering (GPU) and the CPU lookup agree to the texel spacing.
    let (w, h) = (256u32, 128u32);
    let pixels = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let d = proxygi_scene::envmap::equirect_direction(uv);
            (Vec3::splat(1.5) + d).to_array()
        })
        .collect();
    let image = Arc::new(EnvImage { width: w, height: h, pixels });
    scene.environment = Environment {
        sh: scene.environment.sh,
        image: Some(image),
        sun: None,
        intensity: 2.0,
        rotation_y_deg: 90.0,
    };
    let size = UVec2::new(40, 30);
    let settings = settings(0.0, 0.5, 30.0, true);
    let out = composite(&gpu, &scene, size, settings);
    // The texel spacing is 2 pi / 256 rad: the image varies by at most ~0.025 between
    // neighbouring texels, so 0.03 separates filtering from a wrong rotation (errors of
    // order 1).
    check_background(&out, size, 0.03, |d| {
        // Rotation 90 + 30 degrees about +Y in total, intensity 2 * 0.5 = 1.
        Vec3::splat(1.5) + glam::Quat::from_rotation_y(-120f32.to_radians()) * d
    });
}

/// Every background pixel of `out` (more than 100 of them) shows `expected(view ray)`
/// within `tolerance`.
fn check_background(out: &Composited, size: UVec2, tolerance: f32, expected: impl Fn(Vec3) -> Vec3) {
    let mut checked = 0;
    for y in 0..size.y {
        for x in 0..size.x {
            let i = (y * size.x + x) as usize;
            if out.coverage[i] > 0.5 {
                continue;
            }
            let want = expected(view_ray(&out.view, x, y));
            let got = out.beauty[i].truncate();
            assert!((got - want).abs().max_element() < tolerance, "pixel ({x}, {y}): {got} vs {want}");
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} background pixels");
}

#[test]
fn hidden_background_is_black() {
    let gpu = common::gpu();
    let scene = Scene::builtin("spheres").expect("built-in spheres scene");
    let settings = settings(0.0, 1.0, 0.0, false);
    let out = composite(&gpu, &scene, UVec2::new(32, 24), settings);
    let background: Vec<_> = out.beauty.iter().zip(&out.coverage).filter(|(_, c)| **c < 0.5).collect();
    assert!(!background.is_empty());
    for (b, _) in background {
        assert_eq!(*b, Vec4::ZERO);
    }
}

#[test]
fn background_without_an_image_evaluates_the_sh_radiance() {
    let gpu = common::gpu();
    let mut scene = Scene::builtin("spheres").expect("built-in spheres scene");
    // Every coefficient non-zero and different per channel, DC large enough to keep the
    // radiance positive (the composite clamps negative SH radiance to 0).
    let sh: [Vec3; 16] = std::array::from_fn(|i| {
        Vec3::new(0.3, -0.2, 0.25) * (1.0 + i as f32 * 0.1) * if i % 2 == 0 { 1.0 } else { -1.0 }
    });
    scene.environment.sh = sh;
    scene.environment.sh[0] = Vec3::new(8.0, 7.0, 6.0);
    scene.environment.image = None;
    let size = UVec2::new(40, 30);
    let settings = settings(0.0, 1.0, 0.0, true);
    let out = composite(&gpu, &scene, size, settings);
    // f32 sums of 16 terms of order 1: 1e-4 absolute.
    let radiance = |d| {
        let basis = proxygi_core::basis::sh16(d);
        scene.environment.sh.iter().zip(basis).map(|(c, b)| *c * b).sum::<Vec3>().max(Vec3::ZERO)
    };
    check_background(&out, size, 1e-4, radiance);
}
