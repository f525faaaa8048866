//! Times the tiled compute accumulation (`accumulate.tiled`) against PG07's raster path
//! (`shadow_splat + indirect_splat + exponentiate + coarse_shade`), the accumulation passes
//! only: the default scene's receivers accumulated at 256 x 256 and 1024 x 896
//! (`Upsample::Full`, so no upsampling runs), with the scene's own proxies and with 2,000 (the scene's plus small ones
//! resting on its receivers). Frames of the two methods are interleaved and the medians of the
//! per-pass GPU timestamps and of the wall time per frame (submit to idle) are printed.
//!
//! ```text
//! cargo run --release -p proxygi-passes --example tiled_timing -- [ROUNDS]
//! ```
//!
//! The device asks for the adapter's largest storage binding; 1024 x 1024 coarse samples
//! (144 MiB) exceed WebGPU's default 128 MiB, and lavapipe offers no more, hence 1024 x 896.
//! Wall time is the measure to read on lavapipe: its timestamps miss the work of a compute
//! pass that writes a storage buffer (ARCHITECTURE.md).

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use glam::{UVec2, Vec3};
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams};
use proxygi_passes::accumulate::{
    Accumulation, AccumulationFrame, AccumulationMode, Fallback, Intermediates, ProxyAccumulation, Upsample,
};
use proxygi_passes::{readback, Gpu, PassTimer};
use proxygi_scene::Scene;

/// The raster path's accumulation passes.
const RASTER_PASSES: [&str; 4] = [
    "accumulate.shadow_splat",
    "accumulate.indirect_splat",
    "accumulate.exponentiate",
    "accumulate.coarse_shade",
];

/// A headless device with the adapter's storage-binding and buffer limits.
fn device() -> Gpu {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .expect("a GPU adapter (install mesa-vulkan-drivers libvulkan1 and set WGPU_BACKEND=vulkan)");
    proxygi_passes::gpu::check_adapter(&adapter).expect("a suitable adapter");
    let mut descriptor = proxygi_passes::gpu::device_descriptor(&adapter);
    let limits = adapter.limits();
    descriptor.required_limits.max_storage_buffer_binding_size = limits.max_storage_buffer_binding_size;
    descriptor.required_limits.max_buffer_size = limits.max_buffer_size;
    let (device, queue) = pollster::block_on(adapter.request_device(&descriptor)).expect("a device");
    let info = adapter.get_info();
    Gpu { instance, adapter, device, queue, info }
}

/// `count` proxies: `scene`'s, then small ones resting on random receiver `points` (position,
/// normal), 1.2 radii above the surface.
fn crowd(scene: &[Proxy], points: &[(Vec3, Vec3)], count: usize) -> Vec<Proxy> {
    let mut state = 7u64;
    let mut uniform = move || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let radius = 0.02;
    let mut proxies = scene.to_vec();
    while proxies.len() < count {
        let (p, n) = points[(uniform() * points.len() as f32) as usize % points.len()];
        proxies.push(Proxy { center: p + n * (1.2 * radius), radius, albedo: Vec3::splat(0.6) });
    }
    proxies
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let rounds: usize = std::env::args().nth(1).map_or(15, |s| s.parse().expect("ROUNDS is a number"));
    let gpu = device();
    let (device, queue) = (&gpu.device, &gpu.queue);
    println!("{} ({rounds} interleaved rounds per case)", proxygi_passes::gpu::describe(&gpu.info));
    let scene = Scene::default_scene();
    let tables = proxygi_tables::generate(&proxygi_tables::TableSpec::default());
    let lighting = Lighting::new(scene.environment.sh);
    let mode = AccumulationMode::new(Upsample::Full, Fallback::Reshade);
    let own = scene.pose_at(scene.time).proxies;
    for size in [UVec2::splat(256), UVec2::new(1024, 896)] {
        let receivers = common::rasterize(&gpu, &scene, size, 1);
        let position =
            readback::read_rgba32f(device, queue, &receivers.display.position, "positions").unwrap();
        let normal =
            readback::read_rgba32f(device, queue, &receivers.display.normal_depth, "normals").unwrap();
        let points: Vec<(Vec3, Vec3)> = position
            .iter()
            .zip(&normal)
            .filter(|(_, n)| n.w > 0.0)
            .map(|(p, n)| (p.truncate(), n.truncate()))
            .collect();
        for proxies in [own.clone(), crowd(&own, &points, 2000)] {
            let mut acc = ProxyAccumulation::new(device, queue, &tables);
            acc.set_params(device, queue, &ShadeParams::default(), &lighting, &mode);
            let mut timer = PassTimer::new(device, queue);
            let frame = AccumulationFrame {
                coarse: &receivers.coarse,
                display: &receivers.display,
                proxies: &proxies,
            };
            let mut gpu_ms = [Vec::new(), Vec::new()];
            let mut wall_ms = [Vec::new(), Vec::new()];
            // Two warm-up rounds build the pipelines.
            for round in 0..rounds + 2 {
                for (k, accumulation) in [Accumulation::Raster, Accumulation::Tiled].into_iter().enumerate() {
                    acc.set_accumulation(accumulation, Intermediates::None);
                    let start = Instant::now();
                    let mut encoder = device.create_command_encoder(&Default::default());
                    acc.encode(device, queue, &mut encoder, &frame, &mut timer).expect("encode");
                    timer.resolve(&mut encoder);
                    queue.submit([encoder.finish()]);
                    device.poll(wgpu::PollType::wait_indefinitely()).expect("poll");
                    let wall = start.elapsed().as_secs_f64() * 1e3;
                    let passes = timer.read_ms(device);
                    let wanted = |name: &str| match accumulation {
                        Accumulation::Raster => RASTER_PASSES.contains(&name),
                        Accumulation::Tiled => name == "accumulate.tiled",
                    };
                    let ms: f64 = passes.iter().filter(|(name, _)| wanted(name)).map(|(_, ms)| ms).sum();
                    if round >= 2 {
                        gpu_ms[k].push(ms);
                        wall_ms[k].push(wall);
                    }
                }
            }
            let [raster, tiled] = gpu_ms.each_mut().map(|v| median(v));
            let [raster_wall, tiled_wall] = wall_ms.each_mut().map(|v| median(v));
            println!(
                "{:>4}x{:<4} {:>4} proxies: GPU raster {raster:8.2} ms, tiled {tiled:8.2} ms ({:.2}x); \
                 wall raster {raster_wall:8.2} ms, tiled {tiled_wall:8.2} ms ({:.2}x)",
                size.x,
                size.y,
                proxies.len(),
                raster / tiled,
                raster_wall / tiled_wall,
            );
        }
    }
}
