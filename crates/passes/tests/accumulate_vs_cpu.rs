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

mod common;

use std::sync::OnceLock;

use glam::{Mat4, UVec2, Vec2, Vec3, Vec4};
use proxygi_core::shader::{shade_point, Lighting, PointShade};
use proxygi_core::{IndirectOperator, Proxy, ShadeParams, ShadingTables};
use proxygi_passes::accumulate::{
    AccumulationFrame, AccumulationMode, Fallback, ProxyAccumulation, Upsample,
};
use proxygi_passes::composite::{CompositeFrame, CompositeSettings, CompositeTargets, EnvironmentTexture};
use proxygi_passes::receivers::{receiver_from_display_clip, receiver_size};
use proxygi_passes::view::FrameView;
use proxygi_passes::{Gpu, PassTimer, ReceiverTargets};
use proxygi_scene::Environment;

const SQRT_4PI: f32 = proxygi_core::basis::SQRT_4PI as f32;

/// The tolerance of the brief: 1e-3 of the unshadowed shade.
const SHADE_TOL: f32 = 1e-3;

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(common::gpu)
}

fn base_tables() -> &'static ShadingTables {
    static TABLES: OnceLock<ShadingTables> = OnceLock::new();
    TABLES.get_or_init(|| proxygi_tables::generate(&proxygi_tables::TableSpec::default()))
}

/// A pinhole camera; aspect 1.
#[derive(Clone, Copy, Debug)]
struct Camera {
    eye: Vec3,
    target: Vec3,
    fov_y: f32,
    near: f32,
}

impl Camera {
    fn view_dir(&self) -> Vec3 {
        (self.target - self.eye).normalize()
    }

    fn clip_from_world(&self) -> Mat4 {
        let up = if self.view_dir().y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
        glam::camera::rh::proj::directx::perspective(self.fov_y, 1.0, self.near, 100.0)
            * glam::camera::rh::view::look_at_mat4(self.eye, self.target, up)
    }
}

#[derive(Clone, Copy, Debug)]
enum Surface {
    /// Points with `(p - point) . normal = 0` and `x_range.x <= x < x_range.y`.
    Plane {
        point: Vec3,
        normal: Vec3,
        x_range: Vec2,
    },
    Sphere {
        center: Vec3,
        radius: f32,
    },
}

impl Surface {
    fn plane(point: Vec3, normal: Vec3) -> Self {
        Self::Plane {
            point,
            normal: normal.normalize(),
            x_range: Vec2::new(f32::NEG_INFINITY, f32::INFINITY),
        }
    }

    /// Nearest hit distance along the unit ray, and the normal facing the ray.
    fn hit(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        match *self {
            Self::Plane { point, normal, x_range } => {
                let denom = dir.dot(normal);
                if denom.abs() < 1e-6 {
                    return None;
                }
                let t = (point - origin).dot(normal) / denom;
                let x = origin.x + t * dir.x;
                (t > 0.0 && x >= x_range.x && x < x_range.y)
                    .then(|| (t, if denom < 0.0 { normal } else { -normal }))
            }
            Self::Sphere { center, radius } => {
                let oc = origin - center;
                let b = oc.dot(dir);
                let disc = b * b - (oc.length_squared() - radius * radius);
                if disc < 0.0 {
                    return None;
                }
                let t = -b - disc.sqrt();
                (t > 0.0).then(|| (t, (origin + t * dir - center).normalize()))
            }
        }
    }
}

/// One receiver texel as written into the targets.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Receiver {
    p: Vec3,
    n: Vec3,
    depth: f32,
    surface: usize,
}

/// Receivers ray cast through the texel centres of a `size` buffer rendered with `clip`.
fn raycast(surfaces: &[Surface], camera: &Camera, clip: Mat4, size: UVec2) -> Vec<Option<Receiver>> {
    let inverse = clip.inverse();
    let mut out = Vec::with_capacity((size.x * size.y) as usize);
    for j in 0..size.y {
        for i in 0..size.x {
            let ndc = Vec2::new(
                (i as f32 + 0.5) / size.x as f32 * 2.0 - 1.0,
                1.0 - (j as f32 + 0.5) / size.y as f32 * 2.0,
            );
            let far = inverse * Vec4::new(ndc.x, ndc.y, 1.0, 1.0);
            let dir = (far.truncate() / far.w - camera.eye).normalize();
            let hit = surfaces
                .iter()
                .enumerate()
                .filter_map(|(k, s)| s.hit(camera.eye, dir).map(|(t, n)| (t, n, k)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            out.push(hit.map(|(t, n, surface)| {
                let p = camera.eye + t * dir;
                Receiver { p, n, depth: (p - camera.eye).dot(camera.view_dir()), surface }
            }));
        }
    }
    out
}

fn write_texture(queue: &wgpu::Queue, texture: &wgpu::Texture, size: UVec2, texels: &[[f32; 4]]) {
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytemuck::cast_slice(texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(16 * size.x),
            rows_per_image: Some(size.y),
        },
        wgpu::Extent3d { width: size.x, height: size.y, depth_or_array_layers: 1 },
    );
}

/// Receiver targets holding `receivers`, rasterized (as far as the passes know) with `clip`.
fn receiver_targets(
    gpu: &Gpu,
    name: &str,
    size: UVec2,
    scale: u32,
    clip: Mat4,
    receivers: &[Option<Receiver>],
) -> ReceiverTargets {
    // The display set has an albedo target (zero: the resolve's composite reads it).
    let mut targets = ReceiverTargets::new(&gpu.device, name, size, scale, scale == 1);
    targets.clip_from_world = clip;
    let position: Vec<[f32; 4]> =
        receivers.iter().map(|r| r.map_or([0.0; 4], |r| r.p.extend(1.0).to_array())).collect();
    let normal_depth: Vec<[f32; 4]> =
        receivers.iter().map(|r| r.map_or([0.0; 4], |r| r.n.extend(r.depth).to_array())).collect();
    write_texture(&gpu.queue, &targets.position, size, &position);
    write_texture(&gpu.queue, &targets.normal_depth, size, &normal_depth);
    targets
}

/// A positive lighting environment with energy in every band: a strong constant, a lobe
/// and some higher-order structure, tinted per channel.
fn lighting() -> Lighting {
    let mut sh = [Vec3::ZERO; 16];
    let coefficients =
        [3.0, 0.9, 1.4, -0.6, 0.3, -0.4, 0.5, 0.2, -0.25, 0.1, -0.15, 0.2, 0.12, -0.08, 0.1, 0.05];
    for (k, c) in coefficients.iter().enumerate() {
        sh[k] = Vec3::new(1.0, 0.8 + 0.02 * k as f32, 0.6 + 0.03 * k as f32) * *c;
    }
    Lighting::new(sh)
}

fn proxy(center: Vec3, radius: f32, albedo: Vec3) -> Proxy {
    Proxy { center, radius, albedo }
}

/// A scene: receiver surfaces, proxies, a camera.
struct Scene {
    surfaces: Vec<Surface>,
    proxies: Vec<Proxy>,
    camera: Camera,
}

/// Ground plane with an overlapping cluster, a proxy straddling the ground (tangent plane
/// crossing), proxies containing receivers (below and above their centres) and a lone one.
fn plane_scene() -> Scene {
    let red = Vec3::new(0.9, 0.2, 0.1);
    let grey = Vec3::splat(0.6);
    Scene {
        surfaces: vec![Surface::plane(Vec3::ZERO, Vec3::Y)],
        proxies: vec![
            proxy(Vec3::new(0.0, 0.5, 0.0), 0.3, red),
            proxy(Vec3::new(0.25, 0.6, 0.1), 0.3, grey),
            proxy(Vec3::new(-0.1, 0.8, -0.2), 0.25, red),
            proxy(Vec3::new(0.2, 0.45, -0.25), 0.2, Vec3::new(0.2, 0.7, 0.3)),
            proxy(Vec3::new(-1.0, 0.1, 0.6), 0.3, grey),
            proxy(Vec3::new(1.0, -0.1, 0.5), 0.4, grey),
            proxy(Vec3::new(0.9, 0.15, -0.8), 0.4, red),
            proxy(Vec3::new(-0.8, 0.35, -0.9), 0.15, grey),
        ],
        camera: Camera {
            eye: Vec3::new(0.3, 2.5, 3.0),
            target: Vec3::new(0.0, 0.2, 0.0),
            fov_y: 0.9,
            near: 0.1,
        },
    }
}

/// A receiver sphere on the ground, with proxies around it, one sunk into it.
fn sphere_scene() -> Scene {
    let albedo = Vec3::new(0.5, 0.6, 0.9);
    Scene {
        surfaces: vec![
            Surface::plane(Vec3::ZERO, Vec3::Y),
            Surface::Sphere { center: Vec3::new(0.0, 0.6, 0.0), radius: 0.6 },
        ],
        proxies: vec![
            proxy(Vec3::new(0.75, 0.4, 0.3), 0.25, albedo),
            proxy(Vec3::new(-0.5, 1.1, 0.4), 0.3, albedo),
            proxy(Vec3::new(0.0, 1.25, 0.0), 0.2, albedo),
            proxy(Vec3::new(-0.7, 0.2, -0.4), 0.2, albedo),
            proxy(Vec3::new(0.3, 0.2, 0.9), 0.2, albedo),
        ],
        camera: Camera {
            eye: Vec3::new(-0.5, 1.6, 2.6),
            target: Vec3::new(0.0, 0.5, 0.0),
            fov_y: 0.8,
            near: 0.1,
        },
    }
}

/// The eye inside spheres of influence: one proxy just in front of the eye (its bounding
/// mesh contains the eye and crosses the near plane), one behind the eye whose influence
/// reaches the ground in view.
fn eye_inside_scene() -> Scene {
    let albedo = Vec3::splat(0.7);
    let eye = Vec3::new(0.0, 1.0, 2.0);
    Scene {
        surfaces: vec![Surface::plane(Vec3::ZERO, Vec3::Y)],
        proxies: vec![
            proxy(eye + Vec3::new(0.3, -0.4, -0.8), 0.12, albedo),
            proxy(eye + Vec3::new(0.0, -0.3, 0.6), 0.15, albedo),
            proxy(Vec3::new(0.0, 0.3, 0.0), 0.25, albedo),
        ],
        camera: Camera { eye, target: Vec3::new(0.0, 0.0, -1.0), fov_y: 1.2, near: 0.05 },
    }
}

/// One GPU run's inputs.
struct Run<'a> {
    scene: &'a Scene,
    params: ShadeParams,
    mode: AccumulationMode,
    display: UVec2,
    scale: u32,
    /// Frames to render (at least 2).
    frames: usize,
}

/// Everything read back from one GPU run, and the receivers.
struct Readback {
    coarse: Vec<Option<Receiver>>,
    display: Vec<Option<Receiver>>,
    buffers: std::collections::HashMap<String, Vec<[f32; 4]>>,
    direct: Vec<[f32; 4]>,
    indirect: Vec<[f32; 4]>,
    tables: ShadingTables,
    timings: Vec<(String, f64)>,
}

impl Readback {
    fn buffer(&self, name: &str) -> &[[f32; 4]] {
        self.buffers.get(name).unwrap_or_else(|| panic!("no buffer {name}"))
    }

    /// The 16 coefficients of four `Sh16` buffers `prefix.0..3` at texel `t`.
    fn sh16(&self, prefix: &str, t: usize) -> [f32; 16] {
        std::array::from_fn(|k| self.buffer(&format!("{prefix}.{}", k / 4))[t][k % 4])
    }
}

fn run(run: &Run<'_>) -> Readback {
    let gpu = gpu();
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let camera = &run.scene.camera;
    let display_clip = camera.clip_from_world();
    let coarse_size = receiver_size(run.display, run.scale);
    let coarse_clip = receiver_from_display_clip(run.display, run.scale) * display_clip;
    let coarse = raycast(&run.scene.surfaces, camera, coarse_clip, coarse_size);
    let display = raycast(&run.scene.surfaces, camera, display_clip, run.display);
    let coarse_targets = receiver_targets(gpu, "test.coarse", coarse_size, run.scale, coarse_clip, &coarse);
    let display_targets = receiver_targets(gpu, "test.display", run.display, 1, display_clip, &display);

    let mut acc = ProxyAccumulation::new(&gpu.device, &gpu.queue, base_tables());
    acc.set_params(&gpu.device, &gpu.queue, &run.params, &lighting(), &run.mode);
    acc.resize(&gpu.device, coarse_size, run.display);
    acc.set_capture(true);
    let mut timer = PassTimer::new(&gpu.device, &gpu.queue);
    let view = FrameView {
        size: run.display,
        clip_from_world: display_clip,
        world_from_clip: display_clip.inverse(),
        eye: camera.eye,
        view_dir: camera.view_dir(),
    };
    let sh = *lighting().sh();
    let environment = Environment { sh, image: None, intensity: 1.0, rotation_y_deg: 0.0 };
    let environment = EnvironmentTexture::new(&gpu.device, &gpu.queue, &environment);
    let targets = CompositeTargets::new(&gpu.device, run.display);
    let settings = CompositeSettings {
        exposure_ev: 0.0,
        env_intensity: 1.0,
        env_rotation_deg: 0.0,
        show_background: true,
    };
    let frame = AccumulationFrame {
        coarse: &coarse_targets,
        display: &display_targets,
        proxies: &run.scene.proxies,
        composite: CompositeFrame {
            view: &view,
            environment: &environment,
            sh: &sh,
            settings: &settings,
            targets: &targets,
        },
    };
    // The first frame includes pipeline compilation; the timings are each pass's fastest
    // of the later frames (the machine is shared: the minimum is the least noisy).
    let mut timings: Vec<(String, f64)> = Vec::new();
    for frame_index in 0..run.frames.max(2) {
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("test::frame") });
        acc.encode(&gpu.device, &gpu.queue, &mut encoder, &frame, &mut timer).expect("encode");
        timer.resolve(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        let times = timer.read_ms(&gpu.device);
        if frame_index == 1 {
            timings = times;
        } else if frame_index > 1 {
            for ((_, best), (_, t)) in timings.iter_mut().zip(&times) {
                *best = best.min(*t);
            }
        }
    }
    let buffers = acc
        .buffers()
        .into_iter()
        .map(|b| (b.name.clone(), common::read_float_texture(gpu, &b.texture)))
        .collect();
    let outputs = acc.outputs();
    let direct = common::read_float_texture(gpu, outputs.direct.texture());
    let indirect = common::read_float_texture(gpu, outputs.indirect.texture());
    if let Some(error) = pollster::block_on(scope.pop()) {
        panic!("wgpu validation error: {error:?}");
    }
    Readback { coarse, display, buffers, direct, indirect, tables: acc.shading_tables().clone(), timings }
}

/// Largest errors of one comparison, each relative to its stated scale.
#[derive(Debug, Default)]
struct Errors {
    log_sum: f32,
    occlusion: f32,
    direct: f32,
    indirect_sum: f32,
    omega: f32,
    xi: f32,
    indirect: f32,
    texels: usize,
}

fn max_rel3(gpu: [f32; 4], cpu: Vec3, scale: Vec3) -> f32 {
    (0..3).map(|c| (gpu[c] - cpu[c]).abs() / scale[c].abs().max(1e-6)).fold(0.0, f32::max)
}

/// Compares the accumulation-resolution buffers with `shade_point` at every coarse receiver.
fn compare_coarse(r: &Readback, scene: &Scene, params: &ShadeParams) -> Errors {
    let lighting = lighting();
    let mut e = Errors::default();
    for (t, receiver) in r.coarse.iter().enumerate() {
        let Some(receiver) = receiver else { continue };
        let cpu: PointShade =
            shade_point(receiver.p, receiver.n, &scene.proxies, &lighting, params, &r.tables);
        let log = r.sh16("accumulate.log_sh", t);
        let log_scale = cpu.log_sum.iter().map(|v| v.abs()).fold(SQRT_4PI, f32::max);
        for (gpu, cpu) in log.iter().zip(&cpu.log_sum) {
            e.log_sum = e.log_sum.max((gpu - cpu).abs() / log_scale);
        }
        let occ = r.sh16("accumulate.occlusion", t);
        for (gpu, cpu) in occ.iter().zip(&cpu.occlusion) {
            e.occlusion = e.occlusion.max((gpu - cpu).abs() / SQRT_4PI);
        }
        e.direct = e.direct.max(max_rel3(r.buffer("accumulate.shade.direct")[t], cpu.direct, cpu.unshadowed));
        let sum = r.buffer("accumulate.indirect_sum")[t];
        e.indirect_sum = e.indirect_sum.max(max_rel3(sum, cpu.indirect_sum, cpu.unshadowed));
        // omega_p is a solid angle (at most a few times 4 pi with overlaps): relative to 4 pi.
        e.omega = e.omega.max((sum[3] - cpu.omega_sum).abs() / (4.0 * std::f32::consts::PI));
        e.xi = e.xi.max((r.buffer("accumulate.xi")[t][0] - cpu.xi).abs());
        e.indirect =
            e.indirect.max(max_rel3(r.buffer("accumulate.shade.indirect")[t], cpu.indirect, cpu.unshadowed));
        e.texels += 1;
    }
    e
}

fn assert_within(e: &Errors, what: &str) {
    eprintln!("{what}: {e:?}");
    assert!(e.texels > 100, "{what}: only {} receivers", e.texels);
    for (name, v) in [
        ("log_sum", e.log_sum),
        ("occlusion", e.occlusion),
        ("direct", e.direct),
        ("indirect_sum", e.indirect_sum),
        ("omega", e.omega),
        ("xi", e.xi),
        ("indirect", e.indirect),
    ] {
        assert!(
            v < SHADE_TOL,
            "{what}: {name} differs from the CPU by {v} (relative), tolerance {SHADE_TOL}"
        );
    }
}

fn default_run(scene: &Scene, params: ShadeParams) -> Run<'_> {
    Run {
        scene,
        params,
        mode: AccumulationMode::new(Upsample::Bilateral, Fallback::Reshade),
        display: UVec2::splat(64),
        scale: 1,
        frames: 2,
    }
}

#[test]
fn overlapping_and_self_shadowing_proxies_on_a_plane_match_cpu() {
    let scene = plane_scene();
    let params = ShadeParams::default();
    let r = run(&default_run(&scene, params));
    let e = compare_coarse(&r, &scene, &params);
    assert_within(&e, "plane, averaged");
    eprintln!("timings (ms): {:?}", r.timings);
}

#[test]
fn receiver_sphere_matches_cpu() {
    let scene = sphere_scene();
    let params = ShadeParams::default();
    assert_within(&compare_coarse(&run(&default_run(&scene, params)), &scene, &params), "sphere, averaged");
}

/// Covers the cases where a bounding mesh contains the eye or crosses the near plane: a
/// coverage hole or a double count would show as a log-sum error of a whole proxy's size.
#[test]
fn bounding_meshes_containing_the_eye_match_cpu() {
    let scene = eye_inside_scene();
    let params = ShadeParams::default();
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
        let params = ShadeParams { indirect, ..ShadeParams::default() };
        assert_within(
            &compare_coarse(&run(&default_run(&scene, params)), &scene, &params),
            &format!("plane, {indirect:?}"),
        );
    }
    let scene = sphere_scene();
    let params = ShadeParams { indirect: IndirectOperator::Exact, ..ShadeParams::default() };
    assert_within(&compare_coarse(&run(&default_run(&scene, params)), &scene, &params), "sphere, Exact");
}

#[test]
fn variants_without_rules_shadows_or_clamping_match_cpu() {
    let scene = plane_scene();
    for params in [
        ShadeParams { replacement_rules: false, ..ShadeParams::default() },
        ShadeParams { shadows: false, ..ShadeParams::default() },
        ShadeParams {
            smooth_clamp: false,
            exp_squarings: 4,
            eta_shadow: 9.0,
            eta_indirect: 6.0,
            ..ShadeParams::default()
        },
    ] {
        assert_within(
            &compare_coarse(&run(&default_run(&scene, params)), &scene, &params),
            &format!("{params:?}"),
        );
    }
}

/// At scale 1 every display pixel sits on one coarse sample with bilinear weight 1: the
/// bilateral result must equal full-resolution shading up to the rounding of `w / w`.
#[test]
fn bilateral_at_scale_one_equals_full_resolution() {
    let scene = sphere_scene();
    let params = ShadeParams::default();
    let bilateral = run(&default_run(&scene, params));
    let full = run(&Run {
        mode: AccumulationMode::new(Upsample::Full, Fallback::Reshade),
        ..default_run(&scene, params)
    });
    let mut worst = 0.0f32;
    let mut compared = 0;
    for t in 0..bilateral.direct.len() {
        if full.direct[t][3] == 0.0 {
            assert_eq!(bilateral.direct[t][3], 0.0);
            continue;
        }
        for c in 0..3 {
            let scale = full.direct[t][c].abs().max(1e-3);
            worst = worst.max((bilateral.direct[t][c] - full.direct[t][c]).abs() / scale);
            worst = worst.max((bilateral.indirect[t][c] - full.indirect[t][c]).abs() / scale);
        }
        compared += 1;
    }
    eprintln!("bilateral vs full at scale 1: {worst} over {compared} pixels");
    assert!(compared > 1000);
    // Identical arithmetic on identical inputs; 1e-5 allows for different instruction
    // selection (fused multiply-adds) in the two pipelines.
    assert!(worst < 1e-5, "bilateral at scale 1 differs from full by {worst}");
    let mask = bilateral.buffer("accumulate.upsample.fallback");
    assert!(mask.iter().all(|m| m[0] == 0.0), "no fallback at scale 1");
}

/// A background wall, a foreground plate with a straight vertical silhouette, and a thin
/// foreground strip narrower than the coarse texel spacing (no coarse sample lands on it, so
/// all four weights vanish there).
fn step_edge_scene() -> Scene {
    let normal = Vec3::Z;
    Scene {
        surfaces: vec![
            Surface::plane(Vec3::new(0.0, 0.0, -2.0), normal),
            Surface::Plane { point: Vec3::ZERO, normal, x_range: Vec2::new(-5.0, -0.3) },
            Surface::Plane { point: Vec3::ZERO, normal, x_range: Vec2::new(0.3, 0.33) },
        ],
        proxies: vec![
            proxy(Vec3::new(-0.6, 0.2, 0.35), 0.3, Vec3::splat(0.8)),
            proxy(Vec3::new(0.4, -0.3, -1.5), 0.4, Vec3::new(0.8, 0.3, 0.2)),
        ],
        camera: Camera { eye: Vec3::new(0.0, 0.0, 2.0), target: Vec3::ZERO, fov_y: 1.0, near: 0.1 },
    }
}

#[test]
fn fallback_only_at_silhouettes_and_reshade_matches_cpu() {
    let scene = step_edge_scene();
    let params = ShadeParams::default();
    let display = UVec2::splat(64);
    let lighting = lighting();
    for fallback in [Fallback::Reshade, Fallback::InterpolateShaded] {
        let r = run(&Run {
            mode: AccumulationMode::new(Upsample::Bilateral, fallback),
            display,
            scale: 4,
            ..default_run(&scene, params)
        });
        let mask = r.buffer("accumulate.upsample.fallback");
        let w = display.x as usize;
        let surface = |i: i64, j: i64| -> Option<usize> {
            (i >= 0 && j >= 0 && i < w as i64 && j < w as i64)
                .then(|| r.display[j as usize * w + i as usize].map(|x| x.surface))
                .flatten()
        };
        let mut masked = 0;
        let mut strip = 0;
        for j in 0..w as i64 {
            for i in 0..w as i64 {
                let t = j as usize * w + i as usize;
                let here = surface(i, j);
                if here == Some(2) {
                    strip += 1;
                    // No coarse sample on the strip: every strip pixel must fall back.
                    assert_eq!(mask[t][0], 1.0, "strip pixel ({i}, {j}) did not fall back");
                }
                if mask[t][0] == 0.0 {
                    continue;
                }
                masked += 1;
                // A silhouette: some pixel within the coarse spacing shows another surface.
                let near_edge = (-4..=4).any(|dj| (-4..=4).any(|di| surface(i + di, j + dj) != here));
                assert!(near_edge, "fallback at ({i}, {j}) away from any silhouette");
                let receiver = r.display[t].expect("fallback pixels have receivers");
                let got = r.direct[t];
                let want = match fallback {
                    Fallback::Reshade => {
                        let cpu = shade_point(
                            receiver.p,
                            receiver.n,
                            &scene.proxies,
                            &lighting,
                            &params,
                            &r.tables,
                        );
                        let err = max_rel3(got, cpu.direct, cpu.unshadowed).max(max_rel3(
                            r.indirect[t],
                            cpu.indirect,
                            cpu.unshadowed,
                        ));
                        assert!(err < SHADE_TOL, "reshaded pixel ({i}, {j}) differs from the CPU by {err}");
                        continue;
                    }
                    Fallback::InterpolateShaded => bilinear_coarse(&r, display, 4, i as usize, j as usize),
                };
                for c in 0..3 {
                    assert!(
                        (got[c] - want[c]).abs() <= 1e-4 * want[c].abs().max(1.0),
                        "interpolated pixel ({i}, {j}): {got:?} vs {want:?}"
                    );
                }
            }
        }
        eprintln!("{fallback:?}: {masked} fallback pixels, strip of {strip}");
        assert!(strip > 0 && masked >= strip);
        // Far fewer than the silhouette band: the straight edge itself is always matched.
        assert!(masked < 3 * strip, "{masked} fallback pixels for a strip of {strip}");
    }
}

/// The reshade fallback culls proxies per workgroup against the box of its receiver points
/// (`reshade.wgsl`). With 400 small proxies over the scene, most out of every fallback
/// pixel's reach and some within it, the reshaded pixels still match `shade_point` over the
/// whole list.
#[test]
fn reshade_culling_keeps_every_proxy_that_reaches() {
    let mut scene = step_edge_scene();
    for k in 0..400 {
        let (gx, gy) = ((k % 20) as f32, (k / 20) as f32);
        let center = Vec3::new(-1.5 + 0.15 * gx, -1.5 + 0.15 * gy, 0.05 + 0.01 * (k % 5) as f32);
        scene.proxies.push(proxy(center, 0.012, Vec3::splat(0.6)));
    }
    let params = ShadeParams::default();
    let display = UVec2::splat(64);
    let lighting = lighting();
    let r = run(&Run {
        mode: AccumulationMode::new(Upsample::Bilateral, Fallback::Reshade),
        display,
        scale: 4,
        ..default_run(&scene, params)
    });
    let mask = r.buffer("accumulate.upsample.fallback");
    let mut points = Vec::new();
    for (t, m) in mask.iter().enumerate() {
        if m[0] != 1.0 {
            continue;
        }
        let receiver = r.display[t].expect("fallback pixels have receivers");
        let cpu = shade_point(receiver.p, receiver.n, &scene.proxies, &lighting, &params, &r.tables);
        let err = max_rel3(r.direct[t], cpu.direct, cpu.unshadowed).max(max_rel3(
            r.indirect[t],
            cpu.indirect,
            cpu.unshadowed,
        ));
        assert!(err < SHADE_TOL, "reshaded pixel {t} differs from the CPU by {err}");
        points.push(receiver.p);
    }
    // Both kinds exist: proxies reaching some fallback pixel, which the culling must keep,
    // and proxies reaching none, which it may drop.
    let eta = params.eta_shadow.max(params.eta_indirect);
    let reaching = scene
        .proxies
        .iter()
        .filter(|q| points.iter().any(|p| (q.center - *p).length() < eta * q.radius))
        .count();
    eprintln!("{} reshaded pixels; {reaching} of {} proxies reach one", points.len(), scene.proxies.len());
    assert!(points.len() > 50, "only {} fallback pixels", points.len());
    assert!(
        reaching > 2 && reaching < scene.proxies.len() / 2,
        "{reaching} proxies reach: the culling is not exercised"
    );
}

/// The bilinear interpolation of the coarse direct shade over samples with a receiver, as
/// the `InterpolateShaded` fallback computes it.
fn bilinear_coarse(r: &Readback, display: UVec2, scale: u32, i: usize, j: usize) -> [f32; 4] {
    let coarse = receiver_size(display, scale);
    let direct = r.buffer("accumulate.shade.direct");
    let u = Vec2::new(i as f32 + 0.5, j as f32 + 0.5) / scale as f32 - 0.5;
    let base = u.floor();
    let f = u - base;
    let mut sum = [0.0f32; 4];
    let mut total = 0.0;
    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let x = (base.x as i64 + dx).clamp(0, coarse.x as i64 - 1) as usize;
        let y = (base.y as i64 + dy).clamp(0, coarse.y as i64 - 1) as usize;
        let t = y * coarse.x as usize + x;
        if r.coarse[t].is_none() {
            continue;
        }
        let w = if dx == 1 { f.x } else { 1.0 - f.x } * if dy == 1 { f.y } else { 1.0 - f.y };
        total += w;
        for c in 0..3 {
            sum[c] += w * direct[t][c];
        }
    }
    sum.map(|v| if total > 0.0 { v / total } else { 0.0 })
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
    let params = ShadeParams::default();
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

/// Without proxies the passes must reproduce the unshadowed shade (and no indirect light).
#[test]
fn no_proxies_give_the_unshadowed_shade() {
    let scene = Scene { proxies: Vec::new(), ..sphere_scene() };
    let params = ShadeParams::default();
    let r = run(&default_run(&scene, params));
    assert_within(&compare_coarse(&r, &scene, &params), "no proxies");
    for t in r.direct.iter().zip(&r.indirect).filter(|(d, _)| d[3] > 0.0) {
        assert_eq!(&t.1[..3], &[0.0; 3], "indirect light without proxies");
    }
}

/// `O . (H(N) * L)` per channel, the direct term of PG07 eq. 10 for a given `O`, in f64 from
/// the f32 inputs (`H(N) = rot(g_cos, N)`, eq. 8).
fn direct_from_occlusion(occlusion: &[f32; 16], n: Vec3, lighting: &Lighting) -> Vec3 {
    let g = proxygi_core::indirect::CLAMPED_COSINE_ZH3;
    let y = proxygi_core::basis::sh16(n);
    let h: [f32; 16] = std::array::from_fn(|k| {
        let l = proxygi_core::basis::band_of(k);
        let scale = proxygi_core::basis::band_factor(l);
        if l < 3 {
            (scale * g[l]) as f32 * y[k]
        } else {
            0.0
        }
    });
    let mut out = [0.0f32; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let lc: [f32; 16] = std::array::from_fn(|k| lighting.sh()[k][c]);
        let ltilde = proxygi_core::product::mul16(&h, &lc);
        *o = occlusion.iter().zip(&ltilde).map(|(a, b)| a * b).sum();
    }
    Vec3::from(out)
}

/// Eq. 11 evaluated on the CPU from the read-back coarse buffers: the weights, the fallback
/// decision and the interpolated, display-shaded result, against the GPU's upsampling.
#[test]
fn upsampling_matches_eq_11_evaluated_on_the_cpu() {
    let scene = sphere_scene();
    let params = ShadeParams::default();
    let lighting = lighting();
    let (display, scale) = (UVec2::splat(64), 2);
    let coarse = receiver_size(display, scale);
    for upsample in [Upsample::Bilateral, Upsample::Bilinear] {
        let mode = AccumulationMode::new(upsample, Fallback::Reshade);
        let r = run(&Run { mode, display, scale, ..default_run(&scene, params) });
        let weights = r.buffer("accumulate.upsample.weights");
        let mask = r.buffer("accumulate.upsample.fallback");
        let indirect = r.buffer("accumulate.shade.indirect");
        let (mut worst_weight, mut worst_shade, mut interpolated) = (0.0f32, 0.0f32, 0);
        for j in 0..display.y as usize {
            for i in 0..display.x as usize {
                let t = j * display.x as usize + i;
                let Some(target) = r.display[t] else { continue };
                let u = Vec2::new(i as f32 + 0.5, j as f32 + 0.5) / scale as f32 - 0.5;
                let base = u.floor();
                let f = u - base;
                let mut w = [0.0f32; 4];
                let mut texels = [0usize; 4];
                for (k, (dx, dy)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                    let x = (base.x as i64 + dx).clamp(0, coarse.x as i64 - 1) as usize;
                    let y = (base.y as i64 + dy).clamp(0, coarse.y as i64 - 1) as usize;
                    texels[k] = y * coarse.x as usize + x;
                    let Some(sample) = r.coarse[texels[k]] else { continue };
                    let wb = if dx == 1 { f.x } else { 1.0 - f.x } * if dy == 1 { f.y } else { 1.0 - f.y };
                    w[k] = match upsample {
                        Upsample::Bilinear => wb,
                        _ => {
                            let eps = (mode.depth_epsilon * target.depth.abs()).max(1e-6);
                            let wn = target.n.dot(sample.n).max(0.0).powi(32);
                            wb * wn * eps / (eps + (target.depth - sample.depth).abs())
                        }
                    };
                }
                for k in 0..4 {
                    worst_weight = worst_weight.max((weights[t][k] - w[k]).abs());
                }
                let total: f32 = w.iter().sum();
                let fallback = match upsample {
                    Upsample::Bilinear => total <= 0.0,
                    _ => total < mode.fallback_threshold,
                };
                // Skip totals within rounding of the threshold, where either decision is right.
                if (total - mode.fallback_threshold).abs() > 1e-4 || upsample == Upsample::Bilinear {
                    assert_eq!(mask[t][0] == 1.0, fallback, "fallback decision at ({i}, {j}), total {total}");
                }
                if fallback {
                    continue;
                }
                let mut occlusion = [0.0f32; 16];
                let mut ind = Vec3::ZERO;
                for k in 0..4 {
                    let o = r.sh16("accumulate.occlusion", texels[k]);
                    for (acc, v) in occlusion.iter_mut().zip(o) {
                        *acc += w[k] / total * v;
                    }
                    ind += w[k] / total * Vec3::from_slice(&indirect[texels[k]][..3]);
                }
                let direct = direct_from_occlusion(&occlusion, target.n, &lighting);
                let unshadowed = direct_from_occlusion(
                    &std::array::from_fn(|k| if k == 0 { SQRT_4PI } else { 0.0 }),
                    target.n,
                    &lighting,
                );
                worst_shade = worst_shade.max(max_rel3(r.direct[t], direct, unshadowed));
                worst_shade = worst_shade.max(max_rel3(r.indirect[t], ind, unshadowed));
                interpolated += 1;
            }
        }
        eprintln!(
            "{upsample:?}: {interpolated} interpolated pixels, weights {worst_weight}, shade {worst_shade}"
        );
        assert!(interpolated > 2000);
        // Weights in [0, 1] from a handful of f32 operations (x^32 by squarings on the GPU,
        // powi here): 1e-5 absolute.
        assert!(worst_weight < 1e-5, "{upsample:?}: weights differ by {worst_weight}");
        assert!(worst_shade < SHADE_TOL, "{upsample:?}: upsampled shading differs by {worst_shade}");
    }
}
