//! The accumulation's GPU-vs-CPU test harness shared by `accumulate_vs_cpu.rs` and
//! `upsample_vs_cpu.rs`: analytic receiver scenes ray cast at the texel centres, the passes
//! run on them, the buffers read back, and the comparisons with `shade_point`. The types the
//! tests use are re-exported with it; each of the two binaries uses a part of it.
#![allow(dead_code, unused_imports)]

use proxygi_core::NO_OBJECT;
use std::sync::OnceLock;

pub use glam::{Mat4, UVec2, Vec2, Vec3, Vec4};
pub use proxygi_core::shader::{shade_point, Lighting, PointShade};
pub use proxygi_core::{IndirectOperator, Proxy, ShadeParams, ShadingTables};
pub use proxygi_passes::accumulate::{
    AccumulationFrame, AccumulationMode, Fallback, ProxyAccumulation, Upsample,
};
pub use proxygi_passes::buffers::{self, BufferFamily, BufferId};
pub use proxygi_passes::composite::{
    CompositeFrame, CompositeSettings, CompositeTargets, EnvironmentTexture,
};
pub use proxygi_passes::receivers::ReceiverSet;
pub use proxygi_passes::receivers::{receiver_from_display_clip, receiver_size};
pub use proxygi_passes::view::FrameView;
pub use proxygi_passes::{Gpu, PassTimer, ReceiverTargets};

use crate::common::{read_float_texture, BufferErrors, PlainComposite};
pub use proxygi_scene::Environment;

pub const SQRT_4PI: f32 = proxygi_core::basis::SQRT_4PI as f32;

/// The tolerance of the brief: 1e-3 of the unshadowed shade.
pub const SHADE_TOL: f32 = 1e-3;

pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(crate::common::gpu)
}

pub fn base_tables() -> &'static ShadingTables {
    static TABLES: OnceLock<ShadingTables> = OnceLock::new();
    TABLES.get_or_init(|| proxygi_tables::generate(&proxygi_tables::TableSpec::default()))
}

/// A pinhole camera; aspect 1.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_y: f32,
    pub near: f32,
}

impl Camera {
    pub fn view_dir(&self) -> Vec3 {
        (self.target - self.eye).normalize()
    }

    pub fn clip_from_world(&self) -> Mat4 {
        let up = if self.view_dir().y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
        glam::camera::rh::proj::directx::perspective(self.fov_y, 1.0, self.near, 100.0)
            * glam::camera::rh::view::look_at_mat4(self.eye, self.target, up)
    }
}

#[derive(Clone, Copy, Debug)]
pub enum Surface {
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
    pub fn plane(point: Vec3, normal: Vec3) -> Self {
        Self::Plane {
            point,
            normal: normal.normalize(),
            x_range: Vec2::new(f32::NEG_INFINITY, f32::INFINITY),
        }
    }

    /// Nearest hit distance along the unit ray, and the normal facing the ray.
    pub fn hit(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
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
pub struct Receiver {
    pub p: Vec3,
    pub n: Vec3,
    pub depth: f32,
    pub surface: usize,
}

/// Receivers ray cast through the texel centres of a `size` buffer rendered with `clip`.
pub fn raycast(surfaces: &[Surface], camera: &Camera, clip: Mat4, size: UVec2) -> Vec<Option<Receiver>> {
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

pub fn write_texture(queue: &wgpu::Queue, texture: &wgpu::Texture, size: UVec2, texels: &[[f32; 4]]) {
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
pub fn receiver_targets(
    gpu: &Gpu,
    set: ReceiverSet,
    size: UVec2,
    scale: u32,
    clip: Mat4,
    receivers: &[Option<Receiver>],
) -> ReceiverTargets {
    // The display set has an albedo target (zero: the resolve's composite reads it).
    let mut targets = ReceiverTargets::new(&gpu.device, set, size, scale);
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
/// and some higher-order structure, tinted per channel; seen from above a ground at
/// `y = -0.5` of albedo 0.5 (`GroundModel::Reflecting`: the sky cut at its horizon, its
/// light and its shadows added to every receiver's indirect term).
pub fn lighting() -> Lighting {
    let mut sh = [Vec3::ZERO; 16];
    let coefficients =
        [3.0, 0.9, 1.4, -0.6, 0.3, -0.4, 0.5, 0.2, -0.25, 0.1, -0.15, 0.2, 0.12, -0.08, 0.1, 0.05];
    for (k, c) in coefficients.iter().enumerate() {
        sh[k] = Vec3::new(1.0, 0.8 + 0.02 * k as f32, 0.6 + 0.03 * k as f32) * *c;
    }
    let ground =
        proxygi_core::ground::GroundPlane { normal: Vec3::Y, albedo: Vec3::splat(0.5), offset: -0.5 };
    let light = ground.light(ground.irradiance_from_sh(&sh));
    Lighting::of_environment(sh, None, None, &proxygi_core::ShadeParams::default(), Some(light))
}

pub fn proxy(center: Vec3, radius: f32, albedo: Vec3) -> Proxy {
    Proxy { center, radius, albedo, object: NO_OBJECT }
}

/// A scene: receiver surfaces, proxies, a camera.
pub struct Scene {
    pub surfaces: Vec<Surface>,
    pub proxies: Vec<Proxy>,
    pub camera: Camera,
}

/// Ground plane with an overlapping cluster, a proxy straddling the ground (tangent plane
/// crossing), proxies containing receivers (below and above their centres) and a lone one.
pub fn plane_scene() -> Scene {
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
pub fn sphere_scene() -> Scene {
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
pub fn eye_inside_scene() -> Scene {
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
pub struct Run<'a> {
    pub scene: &'a Scene,
    pub params: ShadeParams,
    pub mode: AccumulationMode,
    pub display: UVec2,
    pub scale: u32,
    /// Frames to render (at least 2).
    pub frames: usize,
}

/// Everything read back from one GPU run, and the receivers.
pub struct Readback {
    pub coarse: Vec<Option<Receiver>>,
    pub display: Vec<Option<Receiver>>,
    pub buffers: std::collections::HashMap<BufferId, Vec<[f32; 4]>>,
    pub direct: Vec<[f32; 4]>,
    pub indirect: Vec<[f32; 4]>,
    pub tables: ShadingTables,
    pub timings: Vec<(String, f64)>,
}

impl Readback {
    pub fn buffer(&self, id: BufferId) -> &[[f32; 4]] {
        self.buffers.get(&id).unwrap_or_else(|| panic!("no buffer {}", id.name()))
    }

    /// The 16 coefficients of the four `Sh16` buffers of `family` at texel `t`.
    pub fn sh16(&self, family: BufferFamily, t: usize) -> [f32; 16] {
        std::array::from_fn(|k| self.buffer(family.member(k as u32 / 4))[t][k % 4])
    }
}

pub fn run(run: &Run<'_>) -> Readback {
    let gpu = gpu();
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let camera = &run.scene.camera;
    let display_clip = camera.clip_from_world();
    let coarse_size = receiver_size(run.display, run.scale);
    let coarse_clip = receiver_from_display_clip(run.display, run.scale) * display_clip;
    let coarse = raycast(&run.scene.surfaces, camera, coarse_clip, coarse_size);
    let display = raycast(&run.scene.surfaces, camera, display_clip, run.display);
    let coarse_targets =
        receiver_targets(gpu, ReceiverSet::COARSE, coarse_size, run.scale, coarse_clip, &coarse);
    let display_targets = receiver_targets(gpu, ReceiverSet::DISPLAY, run.display, 1, display_clip, &display);

    let mut acc = ProxyAccumulation::new(&gpu.device, &gpu.queue, base_tables());
    acc.set_params(&gpu.device, &gpu.queue, &run.params, &lighting(), &run.mode);
    acc.resize(&gpu.device, coarse_size, run.display);
    acc.set_capture(proxygi_passes::Capture::All);
    let mut timer = PassTimer::new(&gpu.device, &gpu.queue);
    let view = FrameView {
        size: run.display,
        clip_from_world: display_clip,
        world_from_clip: display_clip.inverse(),
        eye: camera.eye,
        view_dir: camera.view_dir(),
    };
    let composite = PlainComposite::new(gpu, *lighting().sh(), run.display);
    let frame = AccumulationFrame {
        coarse: &coarse_targets,
        display: &display_targets,
        proxies: &run.scene.proxies,
        planes: &[],
        composite: composite.frame(&view),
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
    let buffers = acc.buffers().into_iter().map(|b| (b.id, read_float_texture(gpu, &b.texture))).collect();
    let outputs = acc.outputs();
    let direct = read_float_texture(gpu, outputs.direct.texture());
    let indirect = read_float_texture(gpu, outputs.indirect.texture());
    if let Some(error) = pollster::block_on(scope.pop()) {
        panic!("wgpu validation error: {error:?}");
    }
    Readback { coarse, display, buffers, direct, indirect, tables: acc.shading_tables().clone(), timings }
}

/// Largest errors of one comparison, each relative to its stated scale.
#[derive(Debug, Default)]
pub struct Errors {
    pub buffers: BufferErrors<f32>,
    pub texels: usize,
}

pub fn max_rel3(gpu: [f32; 4], cpu: Vec3, scale: Vec3) -> f32 {
    (0..3).map(|c| (gpu[c] - cpu[c]).abs() / scale[c].abs().max(1e-6)).fold(0.0, f32::max)
}

/// Compares the accumulation-resolution buffers with `shade_point` at every coarse receiver.
pub fn compare_coarse(r: &Readback, scene: &Scene, params: &ShadeParams) -> Errors {
    let lighting = lighting();
    let mut e = Errors::default();
    for (t, receiver) in r.coarse.iter().enumerate() {
        let Some(receiver) = receiver else { continue };
        let cpu: PointShade =
            shade_point(receiver.p, receiver.n, NO_OBJECT, &scene.proxies, &lighting, params, &r.tables);
        let b = &mut e.buffers;
        let log = r.sh16(buffers::LOG_SH, t);
        let log_scale = cpu.log_sum.iter().map(|v| v.abs()).fold(SQRT_4PI, f32::max);
        for (gpu, cpu) in log.iter().zip(&cpu.log_sum) {
            b.log_sum = b.log_sum.max((gpu - cpu).abs() / log_scale);
        }
        let occ = r.sh16(buffers::OCCLUSION, t);
        for (gpu, cpu) in occ.iter().zip(&cpu.occlusion) {
            b.occlusion = b.occlusion.max((gpu - cpu).abs() / SQRT_4PI);
        }
        b.direct = b.direct.max(max_rel3(r.buffer(buffers::SHADE_DIRECT)[t], cpu.direct, cpu.unshadowed));
        let sum = r.buffer(buffers::INDIRECT_SUM)[t];
        b.indirect_sum = b.indirect_sum.max(max_rel3(sum, cpu.indirect_sum, cpu.unshadowed));
        // omega_p is a solid angle (at most a few times 4 pi with overlaps): relative to 4 pi.
        b.omega = b.omega.max((sum[3] - cpu.omega_sum).abs() / (4.0 * std::f32::consts::PI));
        b.xi = b.xi.max((r.buffer(buffers::XI)[t][0] - cpu.xi).abs());
        b.indirect =
            b.indirect.max(max_rel3(r.buffer(buffers::SHADE_INDIRECT)[t], cpu.indirect, cpu.unshadowed));
        e.texels += 1;
    }
    e
}

pub fn assert_within(e: &Errors, what: &str) {
    eprintln!("{what}: {e:?}");
    assert!(e.texels > 100, "{what}: only {} receivers", e.texels);
    for (name, v) in e.buffers.named() {
        assert!(
            v < SHADE_TOL,
            "{what}: {name} differs from the CPU by {v} (relative), tolerance {SHADE_TOL}"
        );
    }
}

pub fn default_run(scene: &Scene, params: ShadeParams) -> Run<'_> {
    Run {
        scene,
        params,
        mode: AccumulationMode::new(Upsample::Bilateral, Fallback::Reshade),
        display: UVec2::splat(64),
        scale: 1,
        frames: 2,
    }
}

/// A background wall, a foreground plate with a straight vertical silhouette, and a thin
/// foreground strip narrower than the coarse texel spacing (no coarse sample lands on it, so
/// all four weights vanish there).
pub fn step_edge_scene() -> Scene {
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

/// The bilinear interpolation of the coarse direct shade over samples with a receiver, as
/// the `InterpolateShaded` fallback computes it.
pub fn bilinear_coarse(r: &Readback, display: UVec2, scale: u32, i: usize, j: usize) -> [f32; 4] {
    let coarse = receiver_size(display, scale);
    let direct = r.buffer(buffers::SHADE_DIRECT);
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

/// `O . (H(N) * L)` per channel, the direct term of PG07 eq. 10 for a given `O`, in f64 from
/// the f32 inputs (`H(N) = rot(g_cos, N)`, eq. 8).
pub fn direct_from_occlusion(occlusion: &[f32; 16], n: Vec3, lighting: &Lighting) -> Vec3 {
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
        let lc: [f32; 16] = std::array::from_fn(|k| lighting.sky_sh()[k][c]);
        let ltilde = proxygi_core::product::mul16(&h, &lc);
        *o = occlusion.iter().zip(&ltilde).map(|(a, b)| a * b).sum();
    }
    Vec3::from(out)
}
