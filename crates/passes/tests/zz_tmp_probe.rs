mod common;
use glam::UVec2;
use proxygi_passes::composite::{CompositePass, CompositeSettings, CompositeTargets, EnvironmentTexture};
use proxygi_passes::PassTimer;
use proxygi_scene::Scene;
#[test]
fn probe() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let scene = Scene::default_scene();
    eprintln!("env image: {:?}", scene.environment.image.as_ref().map(|i| (i.width, i.height)));
    let size = UVec2::new(1024, 1024);
    let r = common::rasterize(&gpu, &scene, size, 2);
    let views = [r.display.position_view.clone(), r.display.position_view.clone()];
    let environment = EnvironmentTexture::new(device, queue, &scene.environment);
    let targets = CompositeTargets::new(device, size);
    let mut pass = CompositePass::new(device);
    let mut timer = PassTimer::new(device, queue);
    for show in [true, false, true, false] {
        let settings = CompositeSettings { exposure_ev: 0.0, env_intensity: 1.0, env_rotation_deg: 0.0, show_background: show };
        let mut encoder = device.create_command_encoder(&Default::default());
        pass.encode(device, queue, &mut encoder, &r.view, &r.display, (&views[0], &views[1]), &environment, &scene.environment.sh, &settings, &targets, &mut timer);
        timer.resolve(&mut encoder);
        queue.submit([encoder.finish()]);
        eprintln!("show {show}: {:?}", timer.read_ms(device));
    }
}
