//! The composite against CPU evaluations: receivers get `albedo * E / pi` for a known
//! irradiance `E`, the background is the environment's radiance along the view ray (SH or
//! rotated equirect image), and the display image is the ACES fit of the exposed radiance,
//! sRGB-encoded.

mod common;

use std::sync::Arc;

use glam::{UVec2, Vec2, Vec3, Vec4};
use proxygi_core::tone_map::aces_fitted;
use proxygi_passes::composite::{CompositePass, CompositeSettings, CompositeTargets, EnvironmentTexture};
use proxygi_passes::readback;
use proxygi_passes::PassTimer;
use proxygi_scene::{EnvImage, Environment, Scene};

/// A constant `Rgba32Float` texture standing in for the accumulation's output.
fn constant(gpu: &proxygi_passes::Gpu, size: UVec2, value: Vec3) -> wgpu::Texture {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("test.irradiance"),
        size: wgpu::Extent3d { width: size.x, height: size.y, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let texels = vec![value.extend(1.0).to_array(); (size.x * size.y) as usize];
    gpu.queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(&texels),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(16 * size.x), rows_per_image: None },
        texture.size(),
    );
    texture
}

fn srgb_byte(linear: f32) -> f32 {
    let c = if linear <= 0.0031308 { linear * 12.92 } else { 1.055 * linear.powf(1.0 / 2.4) - 0.055 };
    c * 255.0
}

struct Composited {
    beauty: Vec<Vec4>,
    display: Vec<u8>,
    position: Vec<Vec4>,
    view: proxygi_passes::view::FrameView,
}

fn composite(
    gpu: &proxygi_passes::Gpu,
    scene: &Scene,
    size: UVec2,
    e: Vec3,
    settings: CompositeSettings,
) -> Composited {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let receivers = common::rasterize(gpu, scene, size, 2);
    let direct = constant(gpu, size, e * 0.75);
    let indirect = constant(gpu, size, e * 0.25);
    let views = [&direct, &indirect].map(|t| t.create_view(&Default::default()));
    let environment = EnvironmentTexture::new(device, queue, &scene.environment);
    let targets = CompositeTargets::new(device, size);
    let mut pass = CompositePass::new(device);
    let mut timer = PassTimer::new(device, queue);
    let sh = scene.environment.sh.map(|c| c * settings.env_intensity);
    let mut encoder = device.create_command_encoder(&Default::default());
    pass.encode(
        device,
        queue,
        &mut encoder,
        &receivers.view,
        &receivers.display,
        (&views[0], &views[1]),
        &environment,
        &sh,
        &settings,
        &targets,
        &mut timer,
    );
    queue.submit([encoder.finish()]);
    Composited {
        beauty: readback::read_rgba32f(device, queue, &targets.beauty, "beauty").unwrap(),
        display: readback::read_texture_bytes(device, queue, &targets.display, "display").unwrap(),
        position: readback::read_rgba32f(device, queue, &receivers.display.position, "p").unwrap(),
        view: receivers.view,
    }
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
    let e = Vec3::new(1.0, 2.0, 3.0) * std::f32::consts::PI;
    let settings = CompositeSettings {
        exposure_ev: -1.0,
        env_intensity: 1.0,
        env_rotation_deg: 0.0,
        show_background: true,
    };
    let out = composite(&gpu, &scene, size, e, settings);
    let (mut receivers, mut background) = (0, 0);
    for (i, (b, p)) in out.beauty.iter().zip(&out.position).enumerate() {
        let expected = if p.w > 0.5 {
            receivers += 1;
            // On the plane (y = 0) 0.8 * E / pi, on the black sphere 0.
            if p.y.abs() < 1e-3 {
                Vec3::new(0.8, 1.6, 2.4)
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
            // The hardware sRGB encode rounds to nearest; allow one step for f32 paths.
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
    scene.environment =
        Environment { sh: scene.environment.sh, image: Some(image), intensity: 2.0, rotation_y_deg: 90.0 };
    let size = UVec2::new(40, 30);
    let settings = CompositeSettings {
        exposure_ev: 0.0,
        env_intensity: 0.5,
        env_rotation_deg: 30.0,
        show_background: true,
    };
    let out = composite(&gpu, &scene, size, Vec3::ZERO, settings);
    let mut checked = 0;
    for y in 0..size.y {
        for x in 0..size.x {
            let i = (y * size.x + x) as usize;
            if out.position[i].w > 0.5 {
                continue;
            }
            let d = view_ray(&out.view, x, y);
            // Rotation 90 + 30 degrees about +Y in total, intensity 2 * 0.5 = 1.
            let src = glam::Quat::from_rotation_y(-120f32.to_radians()) * d;
            let expected = Vec3::splat(1.5) + src;
            // The texel spacing is 2 pi / 256 rad: the image varies by at most ~0.025
            // between neighbouring texels, so 0.03 separates filtering from a wrong
            // rotation (errors of order 1).
            let got = out.beauty[i].truncate();
            assert!((got - expected).abs().max_element() < 0.03, "pixel ({x}, {y}): {got} vs {expected}");
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} background pixels");
}

#[test]
fn hidden_background_is_black() {
    let gpu = common::gpu();
    let scene = Scene::builtin("spheres").expect("built-in spheres scene");
    let settings = CompositeSettings {
        exposure_ev: 0.0,
        env_intensity: 1.0,
        env_rotation_deg: 0.0,
        show_background: false,
    };
    let out = composite(&gpu, &scene, UVec2::new(32, 24), Vec3::ONE, settings);
    let background: Vec<_> = out.beauty.iter().zip(&out.position).filter(|(_, p)| p.w < 0.5).collect();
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
    let settings = CompositeSettings {
        exposure_ev: 0.0,
        env_intensity: 1.0,
        env_rotation_deg: 0.0,
        show_background: true,
    };
    let out = composite(&gpu, &scene, size, Vec3::ZERO, settings);
    let mut checked = 0;
    for y in 0..size.y {
        for x in 0..size.x {
            let i = (y * size.x + x) as usize;
            if out.position[i].w > 0.5 {
                continue;
            }
            let basis = proxygi_core::basis::sh16(view_ray(&out.view, x, y));
            let expected =
                scene.environment.sh.iter().zip(basis).map(|(c, b)| *c * b).sum::<Vec3>().max(Vec3::ZERO);
            // f32 sums of 16 terms of order 1: 1e-4 absolute.
            let got = out.beauty[i].truncate();
            assert!((got - expected).abs().max_element() < 1e-4, "pixel ({x}, {y}): {got} vs {expected}");
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} background pixels");
}
