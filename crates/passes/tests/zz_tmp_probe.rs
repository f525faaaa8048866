mod common;
use std::time::Instant;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_scene::Scene;
#[test]
fn probe() {
    let t = Instant::now();
    let gpu = common::gpu();
    eprintln!("gpu {:?}", t.elapsed());
    let t = Instant::now();
    let tables = proxygi_tables::generate(&proxygi_tables::TableSpec::default());
    eprintln!("tables {:?} {}", t.elapsed(), tables.ol.len());
    let scene = Scene::default_scene();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let t = Instant::now();
    let settings = RenderSettings { width: 128, height: 128, ..Default::default() };
    let mut r = Renderer::new(device, queue, &scene, &settings).unwrap();
    eprintln!("renderer {:?}", t.elapsed());
    for i in 0..4 {
        let t = Instant::now();
        r.render(device, queue, &scene.pose_at(1.0), &scene.camera).unwrap();
        let times = r.wait_timings(device);
        eprintln!("frame {i} {:?} {:?}", t.elapsed(), times);
    }
    let rgba = r.read_rgba8(device, queue).unwrap();
    proxygi_passes::headless::write_png(std::path::Path::new("/tmp/pa_default.png"), 128, 128, rgba).unwrap();
}
