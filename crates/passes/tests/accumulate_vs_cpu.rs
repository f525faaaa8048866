//! The accumulation passes (PG07 section 4) against the CPU reference shader
//! `proxygi_core::shader::shade_point`, texel by texel.
//!
//! Receiver buffers are written directly (ray casting planes and spheres through each texel
//! centre, exactly where the receiver rasterizer would put them), so these tests depend only
//! on the accumulation passes. They run on any wgpu adapter; on a machine without a GPU
//! install lavapipe (`mesa-vulkan-drivers libvulkan1`) and set `WGPU_BACKEND=vulkan`.
//!
//! Tolerances: the GPU runs the CPU shader's f32 algorithm step by step, so only rounding
//! differs (summation order of the additive blending, `exp` and `sqrt` ulps, fused
//! multiply-adds). Every shaded quantity is compared relative to the pixel's unshadowed
//! direct irradiance `H(N) . L` (the brief's "within 1e-3 of the unshadowed shade"); SH
//! vectors are compared coefficient-wise relative to the DC of the constant 1 (`sqrt(4 pi)`,
//! the scale of `O_p`) or, for the log vector, to the larger of that and the vector's own
//! magnitude (logs of many overlapping proxies grow large, and f32 sums keep relative, not
//! absolute, accuracy).

#[path = "common/accumulation.rs"]
mod accumulation;
mod common;

use accumulation::*;
use proxygi_core::RuleSet;

#[test]
fn overlapping_and_self_shadowing_proxies_on_a_plane_match_cpu() {
    let scene = plane_scene();
    let params = ShadeParams::paper();
    let r = run(&default_run(&scene, params));
    let e = compare_coarse(&r, &scene, &params);
    assert_within(&e, "plane, averaged");
    eprintln!("timings (ms): {:?}", r.timings);
}

#[test]
fn receiver_sphere_matches_cpu() {
    let scene = sphere_scene();
    let params = ShadeParams::paper();
    assert_within(&compare_coarse(&run(&default_run(&scene, params)), &scene, &params), "sphere, averaged");
}

/// Covers the cases where a bounding mesh contains the eye or crosses the near plane: a
/// coverage hole or a double count would show as a log-sum error of a whole proxy's size.
#[test]
fn bounding_meshes_containing_the_eye_match_cpu() {
    let scene = eye_inside_scene();
    let params = ShadeParams::paper();
    let eye = scene.camera.eye;
    for p in &scene.proxies[..2] {
        assert!(
            (p.center - eye).length() < params.eta_shadow * p.radius,
            "the eye must lie in the sphere of influence"
        );
    }
    assert_within(&compare_coarse(&run(&default_run(&scene, params)), &scene, &params), "eye inside");
}

#[test]
fn each_indirect_operator_matches_cpu() {
    let scene = plane_scene();
    for indirect in [IndirectOperator::Point, IndirectOperator::Exact, IndirectOperator::Off] {
        let params = ShadeParams { indirect, ..ShadeParams::paper() };
        assert_within(
            &compare_coarse(&run(&default_run(&scene, params)), &scene, &params),
            &format!("plane, {indirect:?}"),
        );
    }
    let scene = sphere_scene();
    let params = ShadeParams { indirect: IndirectOperator::Exact, ..ShadeParams::paper() };
    assert_within(&compare_coarse(&run(&default_run(&scene, params)), &scene, &params), "sphere, Exact");
}

#[test]
fn variants_without_rules_shadows_or_clamping_match_cpu() {
    let scene = plane_scene();
    for params in [
        ShadeParams { rules: RuleSet::Off, ..ShadeParams::paper() },
        ShadeParams { shadows: false, ..ShadeParams::paper() },
        ShadeParams {
            smooth_clamp: false,
            exp_squarings: 4,
            eta_shadow: 9.0,
            eta_indirect: 6.0,
            ..ShadeParams::paper()
        },
    ] {
        assert_within(
            &compare_coarse(&run(&default_run(&scene, params)), &scene, &params),
            &format!("{params:?}"),
        );
    }
}

/// A crowd-sized proxy list (2,048 proxies on a grid of blobs): the passes handle it and
/// still match the CPU at every receiver.
#[test]
fn a_crowd_of_proxies_matches_cpu() {
    let mut proxies = Vec::new();
    for k in 0..2048 {
        let (gx, gz) = ((k % 64) as f32, (k / 64) as f32);
        proxies.push(proxy(
            Vec3::new(-3.0 + gx * 0.1, 0.05 + 0.04 * (k % 7) as f32, -3.0 + gz * 0.2),
            0.04,
            Vec3::splat(0.5),
        ));
    }
    let scene = Scene {
        surfaces: vec![Surface::plane(Vec3::ZERO, Vec3::Y)],
        proxies,
        camera: Camera {
            eye: Vec3::new(0.0, 3.0, 3.5),
            target: Vec3::new(0.0, 0.0, -0.5),
            fov_y: 1.1,
            near: 0.1,
        },
    };
    let params = ShadeParams::paper();
    let r = run(&Run { display: UVec2::splat(48), ..default_run(&scene, params) });
    assert_within(&compare_coarse(&r, &scene, &params), "crowd of 2048");
    eprintln!("crowd timings (ms, 48x48, lavapipe): {:?}", r.timings);
}

/// The tables are re-clamped and re-uploaded only when a clamping parameter changes.
#[test]
fn tables_upload_only_when_clamping_changes() {
    let gpu = gpu();
    let mut acc = ProxyAccumulation::new(&gpu.device, &gpu.queue, base_tables());
    assert_eq!(acc.table_uploads(), 1);
    let lighting = lighting();
    let mode = AccumulationMode::default();
    let params = ShadeParams::default();
    acc.set_params(&gpu.device, &gpu.queue, &params, &lighting, &mode);
    acc.set_params(
        &gpu.device,
        &gpu.queue,
        &ShadeParams { exp_squarings: 5, indirect: IndirectOperator::Exact, ..params },
        &lighting,
        &mode,
    );
    assert_eq!(acc.table_uploads(), 1, "non-clamping parameters must not re-upload");
    acc.set_params(&gpu.device, &gpu.queue, &ShadeParams { eta_shadow: 12.0, ..params }, &lighting, &mode);
    assert_eq!(acc.table_uploads(), 2);
    acc.set_params(
        &gpu.device,
        &gpu.queue,
        &ShadeParams { eta_shadow: 12.0, eta_indirect: 8.0, ..params },
        &lighting,
        &mode,
    );
    acc.set_params(
        &gpu.device,
        &gpu.queue,
        &ShadeParams { eta_shadow: 12.0, eta_indirect: 8.0, smooth_clamp: false, ..params },
        &lighting,
        &mode,
    );
    assert_eq!(acc.table_uploads(), 4);
}

/// Without proxies the passes must reproduce the unshadowed shade, and the only indirect
/// light is the ground's, unshadowed: `GroundLight::irradiance_at` of each texel's normal
/// (`compare_coarse` checks the texels against `shade_point`; here the indirect light must
/// exceed zero exactly where a receiver faces away from the ground's normal).
#[test]
fn no_proxies_give_the_unshadowed_shade() {
    let scene = Scene { proxies: Vec::new(), ..sphere_scene() };
    let params = ShadeParams::paper();
    let r = run(&default_run(&scene, params));
    assert_within(&compare_coarse(&r, &scene, &params), "no proxies");
    let lit = r.indirect.iter().filter(|i| i[3] > 0.0 && i[..3].iter().any(|c| *c > 0.0)).count();
    let covered = r.indirect.iter().filter(|i| i[3] > 0.0).count();
    assert!(
        lit > 0 && lit < covered,
        "the ground lights the receivers that face down or sideways ({lit} of {covered})"
    );
}
