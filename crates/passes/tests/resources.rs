//! Settings changes must not leak GPU memory or rebuild pipelines: 1,000 cycles of
//! resizes, receiver-scale changes, `eta` changes and mode toggles (rendering every 100th)
//! leave `gpu_bytes()`, wgpu's live resource counts and the pipeline count where they
//! started.
//!
//! One test in its own binary: the pipeline counter is process-wide.

mod common;

use proxygi_passes::accumulate::{Fallback, Sampling, Upsample};
use proxygi_passes::gpu;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_scene::Scene;

/// Live objects wgpu holds for the user, by kind.
fn live_counts(gpu: &proxygi_passes::Gpu) -> Vec<(&'static str, usize)> {
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    let report = gpu.instance.generate_report().expect("a wgpu-core backend");
    let hub = report.hub_report();
    vec![
        ("buffers", hub.buffers.num_kept_from_user),
        ("textures", hub.textures.num_kept_from_user),
        ("texture views", hub.texture_views.num_kept_from_user),
        ("bind groups", hub.bind_groups.num_kept_from_user),
        ("render pipelines", hub.render_pipelines.num_kept_from_user),
        ("compute pipelines", hub.compute_pipelines.num_kept_from_user),
        ("shader modules", hub.shader_modules.num_kept_from_user),
    ]
}

#[test]
fn thousand_settings_changes_leave_memory_and_pipelines_flat() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let scene = Scene::default_scene();
    let pose = scene.pose_at(1.0);
    let base = RenderSettings { width: 64, height: 48, receiver_scale: 2, ..RenderSettings::default() };
    let mut renderer = Renderer::new(device, queue, &scene, &base).expect("renderer");
    renderer.render(device, queue, &pose, &scene.camera).expect("frame");
    let bytes = renderer.gpu_bytes();
    let pipelines = gpu::pipelines_created();
    let counts = live_counts(&gpu);

    let sizes = [(64, 48), (80, 60), (33, 17), (64, 48), (128, 32)];
    let upsamples = [Upsample::Bilateral, Upsample::Bilinear, Upsample::Full];
    for i in 0..1000usize {
        let (width, height) = sizes[i % sizes.len()];
        let mut settings = RenderSettings {
            width,
            height,
            receiver_scale: 1 << (i % 4),
            sampling: if i % 3 == 0 { Sampling::Uniform } else { Sampling::Adaptive },
            upsample: upsamples[(i / 7) % upsamples.len()],
            fallback: if i % 2 == 0 { Fallback::Reshade } else { Fallback::InterpolateShaded },
            exposure: (i % 5) as f32 - 2.0,
            env_intensity: 1.0 + (i % 3) as f32 * 0.5,
            ..base
        };
        settings.params.eta_shadow = if i % 3 == 0 { 15.0 } else { 11.0 };
        settings.params.eta_indirect = if i % 2 == 0 { 10.0 } else { 8.0 };
        renderer.set_settings(device, queue, &settings).expect("valid settings");
        if i % 100 == 0 {
            renderer.render(device, queue, &pose, &scene.camera).expect("frame");
        }
        // Let wgpu free what the change released, as an interactive frame loop would.
        let _ = device.poll(wgpu::PollType::Poll);
    }
    renderer.set_settings(device, queue, &base).expect("valid settings");
    renderer.render(device, queue, &pose, &scene.camera).expect("frame");

    assert_eq!(renderer.gpu_bytes(), bytes, "gpu_bytes after returning to the first settings");
    assert_eq!(gpu::pipelines_created(), pipelines, "pipelines were rebuilt");
    assert_eq!(live_counts(&gpu), counts, "live wgpu objects");
}
