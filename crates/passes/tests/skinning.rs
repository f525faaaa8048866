//! GPU skinning against the scene crate's CPU skinning (`proxygi_scene::posed_triangles`),
//! on the default scene (procedural mannequins) and on CesiumMan (glTF skin, 19 joints).

mod common;

use glam::Vec3;
use proxygi_passes::readback;
use proxygi_passes::skinning::SkinningPass;
use proxygi_passes::PassTimer;
use proxygi_scene::{posed_triangles, Scene};

/// Skins `scene` at `time` on the GPU and compares every vertex with the CPU.
///
/// Tolerance: 1e-4 of the scene's extent per coordinate, and 1e-3 for the unit normals.
/// Both sides compute `sum_k w_k M_k` and `M p` in f32, only in different orders (the GPU
/// blends matrices, the CPU too but with FMA patterns of its own) and the GPU weights are
/// renormalized: the difference is a few ulps of the largest matrix entry times `|p|`,
/// about 1e-6 of the extent, so 1e-4 leaves a wide margin while still catching a wrong
/// joint, palette offset or weight (errors of the order of a bone's length).
fn check_scene(gpu: &proxygi_passes::Gpu, scene: &Scene, times: &[f32]) {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let pass = SkinningPass::new(device);
    let mut geometry = pass.upload(device, &scene.meshes).expect("the scene uploads");
    let mut timer = PassTimer::new(device, queue);
    let (lo, hi) = scene.bounds();
    let extent = (hi - lo).length().max(1e-3);
    for &t in times {
        let pose = scene.pose_at(t);
        pass.write_pose(device, queue, &mut geometry, &pose).expect("the pose fits");
        let mut encoder = device.create_command_encoder(&Default::default());
        let mut rec =
            proxygi_passes::frame::Recorder { device, queue, encoder: &mut encoder, timer: &mut timer };
        pass.encode(&mut rec, &geometry);
        queue.submit([encoder.finish()]);
        let gpu_positions: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(
            &readback::read_buffer(device, queue, &geometry.positions, "positions").unwrap(),
        );
        let gpu_normals: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(
            &readback::read_buffer(device, queue, &geometry.normals, "normals").unwrap(),
        );
        let cpu = posed_triangles(scene, &pose);
        let mut index = 0;
        let mut worst = (0.0f32, 0.0f32);
        for mesh in &cpu {
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let gp = Vec3::from_slice(&gpu_positions[index][..3]);
                let gn = Vec3::from_slice(&gpu_normals[index][..3]);
                let dp = (gp - *p).abs().max_element();
                let dn = (gn - *n).abs().max_element();
                assert!(
                    dp <= 1e-4 * extent,
                    "{} t={t}: vertex {index}: GPU {gp} CPU {p} (extent {extent})",
                    scene.name
                );
                assert!(dn <= 1e-3, "{} t={t}: vertex {index}: normal GPU {gn} CPU {n}", scene.name);
                worst = (worst.0.max(dp / extent), worst.1.max(dn));
                index += 1;
            }
        }
        assert_eq!(index, geometry.vertex_count as usize, "every vertex compared");
        assert!(index > 0, "{} has vertices", scene.name);
        eprintln!(
            "{} t={t}: {index} vertices, worst position error {:.2e} of the extent, normal {:.2e}",
            scene.name, worst.0, worst.1
        );
    }
}

#[test]
fn gpu_skinning_matches_cpu_on_the_default_scene() {
    let gpu = common::gpu();
    check_scene(&gpu, &Scene::default_scene(), &[0.0, 1.0, 2.37]);
}

#[test]
fn gpu_skinning_matches_cpu_on_cesium_man() {
    let gpu = common::gpu();
    let path = common::assets_dir().join("models/CesiumMan.glb");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    check_scene(&gpu, &scene, &[0.0, 0.5, 1.3]);
}

#[test]
fn a_pose_without_the_meshes_palette_is_refused() {
    let gpu = common::gpu();
    let scene = Scene::default_scene();
    let pass = SkinningPass::new(&gpu.device);
    let mut geometry = pass.upload(&gpu.device, &scene.meshes).unwrap();
    let mut pose = scene.pose_at(0.0);
    pose.palettes.truncate(1);
    let err = pass
        .write_pose(&gpu.device, &gpu.queue, &mut geometry, &pose)
        .expect_err("a missing palette is an error");
    assert!(err.to_string().contains("palette"), "{err}");
}
