//! The vertex baseline (PG07 Fig. 6's SHEXP-style method) on the GPU against the CPU shader
//! `proxygi_core::shader::shade_point` at every receiver vertex, and its rasterized layers.
//!
//! Tolerance: the compute pass runs the accumulation's `shade_from_scratch`, a step-by-step
//! port of `shade_point`'s f32 algorithm looping over the proxies in the same order, so only
//! rounding differs (fused multiply-adds, `exp` and `sqrt` ulps); values are compared to
//! 1e-3 of the vertex's unshadowed direct irradiance `H(N) . L`, as the accumulation tests do.
//!
//! Needs a Vulkan adapter: on a machine without a GPU install lavapipe
//! (`mesa-vulkan-drivers libvulkan1`) and set `WGPU_BACKEND=vulkan`.

mod common;

use glam::{UVec2, Vec3};
use proxygi_core::shader::{shade_point, Lighting};
use proxygi_core::NO_OBJECT;
use proxygi_core::{IndirectOperator, ShadeParams};
use proxygi_passes::vertex_baseline::VertexBaseline;
use proxygi_passes::view::FrameView;
use proxygi_scene::receiver_mesh::{build_receiver_mesh, ReceiverMesh, ReceiverMeshSpec};
use proxygi_scene::Scene;

const SHADE_TOL: f32 = 1e-3;

fn mesh_of(scene: &Scene, vertices: usize) -> ReceiverMesh {
    let pose = scene.pose_at(scene.time);
    build_receiver_mesh(
        scene,
        &pose,
        &ReceiverMeshSpec { target_vertices: vertices, ..ReceiverMeshSpec::default() },
    )
    .expect("the receiver mesh builds")
}

/// Every vertex of the default scene's receiver mesh (ground refined near the proxies, the
/// mannequins, the red sphere) against `shade_point`, for the averaged and the exact
/// operator.
#[test]
fn vertex_shades_match_the_cpu_shader() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let scene = Scene::default_scene();
    let pose = scene.pose_at(scene.time);
    let mesh = mesh_of(&scene, 16_000);
    let tables = proxygi_tables::generate(&proxygi_tables::TableSpec::default());
    let lighting = Lighting::new(scene.environment.sh);
    let size = UVec2::new(64, 48);
    let view = FrameView::new(&scene.camera, size).expect("the default camera is valid");
    let mut baseline =
        VertexBaseline::new(device, queue, &mesh, &tables, &ShadeParams::default(), &lighting, size)
            .expect("the baseline builds");
    assert_eq!(baseline.vertex_count(), mesh.vertex_count());
    for indirect in [IndirectOperator::Averaged, IndirectOperator::Exact] {
        let params = ShadeParams { indirect, ..ShadeParams::default() };
        baseline.set_params(device, queue, &params, &lighting);
        baseline.render(device, queue, &pose.proxies, &view).expect("a frame renders");
        let times = baseline.wait_timings(device);
        assert!(times.iter().any(|(name, _)| name == proxygi_passes::pass_labels::VERTEX_SHADE), "{times:?}");
        let shades = baseline.read_vertex_shades(device, queue).expect("the shades read back");
        assert_eq!(shades.len(), mesh.vertex_count());
        let (mut worst, mut shadowed) = (0.0f32, 0usize);
        for (i, gpu_shade) in shades.iter().enumerate() {
            let cpu = shade_point(
                mesh.positions[i],
                mesh.normals[i],
                mesh.objects[i],
                &pose.proxies,
                &lighting,
                &params,
                baseline.shading_tables(),
            );
            let scale = cpu.unshadowed.max_element().max(1e-6);
            let err = (gpu_shade.direct - cpu.direct)
                .abs()
                .max_element()
                .max((gpu_shade.indirect - cpu.indirect).abs().max_element());
            worst = worst.max(err / scale);
            assert!(
                err <= SHADE_TOL * scale,
                "{indirect:?}: vertex {i} at {}: GPU direct {} indirect {}, CPU direct {} indirect {} (unshadowed {})",
                mesh.positions[i],
                gpu_shade.direct,
                gpu_shade.indirect,
                cpu.direct,
                cpu.indirect,
                cpu.unshadowed
            );
            if (cpu.direct - cpu.unshadowed).abs().max_element() > 0.05 * scale {
                shadowed += 1;
            }
        }
        // The comparison is not vacuous: many vertices are in shadow.
        assert!(shadowed > mesh.vertex_count() / 50, "{indirect:?}: only {shadowed} shadowed vertices");
        eprintln!(
            "{indirect:?}: worst error {worst:.2e} of the unshadowed shade over {} vertices",
            shades.len()
        );
    }
}

/// A flat ground without proxies rasterizes the constant unshadowed irradiance of an
/// up-facing receiver, and the layers are consistent: irradiance = direct + indirect,
/// beauty = albedo/pi irradiance, positions on the plane, normals up. Interpolating a
/// constant is exact up to f32 rounding of the barycentric weights (1e-5 relative).
#[test]
fn flat_ground_rasterizes_the_unshadowed_irradiance() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let text = r#"{
        "camera": {"eye": [0.0, 2.0, 3.0], "target": [0.0, 0.0, 0.0], "fov_y_deg": 40.0},
        "environment": {"sky": {}},
        "planes": [{"point": [0, 0, 0], "normal": [0, 1, 0], "half_extent": 20.0, "albedo": [0.5, 0.4, 0.3]}]
    }"#;
    let scene =
        Scene::from_json_str(text, std::path::Path::new("test"), "ground.json").expect("the scene parses");
    let mesh = mesh_of(&scene, 500);
    assert_eq!(mesh.ground_vertices, mesh.vertex_count());
    let tables = proxygi_tables::generate(&proxygi_tables::TableSpec::default());
    let lighting = Lighting::new(scene.environment.sh);
    let params = ShadeParams::default();
    let size = UVec2::new(40, 30);
    let view = FrameView::new(&scene.camera, size).expect("a valid camera");
    let mut baseline = VertexBaseline::new(device, queue, &mesh, &tables, &params, &lighting, size)
        .expect("the baseline builds");
    baseline.render(device, queue, &[], &view).expect("a frame renders");
    let layers = baseline.read_layers(device, queue).expect("the layers read back");
    let want =
        shade_point(Vec3::ZERO, Vec3::Y, NO_OBJECT, &[], &lighting, &params, baseline.shading_tables())
            .unshadowed;
    let covered = layers.alpha.iter().filter(|a| **a > 0.5).count();
    assert!(covered > layers.pixel_count() / 2, "the ground fills most of the view ({covered} pixels)");
    for i in (0..layers.pixel_count()).filter(|&i| layers.alpha[i] > 0.5) {
        assert!(
            (layers.direct[i] - want).abs().max_element() <= 1e-5 * want.max_element(),
            "pixel {i}: {} vs {want}",
            layers.direct[i]
        );
        assert_eq!(layers.indirect[i], Vec3::ZERO);
        assert_eq!(layers.irradiance[i], layers.direct[i] + layers.indirect[i]);
        let beauty = Vec3::new(0.5, 0.4, 0.3) * std::f32::consts::FRAC_1_PI * layers.irradiance[i];
        assert!((layers.beauty[i] - beauty).abs().max_element() <= 1e-6 * beauty.max_element().max(1.0));
        assert!(layers.position[i].y.abs() < 1e-5 && (layers.normal[i] - Vec3::Y).length() < 1e-5);
    }
}
