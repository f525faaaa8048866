//! The tiled compute accumulation (`accumulate.tiled`, [`Accumulation::Tiled`]) against the
//! CPU reference shader `proxygi_core::shader::shade_point` and against PG07's raster path,
//! texel by texel at the accumulation resolution.
//!
//! Receivers are the default scene's, rasterized by the receiver pass at a receiver-buffer size
//! that is not a multiple of the 8 x 8 tiles (the edge tiles' surplus invocations must store
//! nothing), and read back; the proxies are the scene's or synthetic ones placed on those
//! receivers. Every intermediate buffer is read from captured frames
//! ([`ProxyAccumulation::set_capture`]), and the coarse samples through
//! [`ProxyAccumulation::read_coarse_samples`].
//!
//! Tolerances are those of `accumulate_vs_cpu.rs` for the raster path: the GPU runs the CPU
//! shader's f32 algorithm step by step, so only rounding differs. Shaded quantities are
//! compared relative to the texel's unshadowed direct irradiance `H(N) . L` (within 1e-3),
//! `O_p` coefficient-wise relative to `sqrt(4 pi)`, the log vector relative to the larger of
//! that and its own magnitude, `omega_p` relative to `4 pi`, `xi_p` absolutely (under the
//! projected normalization, the union `xi_p omega_p` relative to `pi`: `xi_error`).

mod common;

use common::{BufferErrors, PlainComposite};

use proxygi_core::indirect::Normalization;
use proxygi_core::lit_cosine::{LitCosine, TransferModel};
use proxygi_core::sun::{Sun, SunModel};
use proxygi_core::{ObjectId, RuleSet, NO_OBJECT};
use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

use glam::{UVec2, Vec3};
use proxygi_core::bounce::{proxy_irradiance, BlockingPlane, Bounce, SkyAbovePlanes};
use proxygi_core::ground::{GroundModel, GroundPlane};
use proxygi_core::shader::{shade_point, shade_point_lit, Lighting, LitProxies, PointShade};
use proxygi_core::{IndirectOperator, Proxy, ShadeParams, ShadingTables};
use proxygi_passes::accumulate::{
    Accumulation, AccumulationFrame, AccumulationMode, GpuCoarseSample, ProxyAccumulation,
};
use proxygi_passes::buffers::{self, BufferFamily, BufferId};
use proxygi_passes::{pass_labels, readback, BufferKind, Gpu, PassTimer};
use proxygi_scene::Scene;

const SQRT_4PI: f32 = 3.544_907_7;

/// 1e-3 of the unshadowed shade, as for the raster path.
const SHADE_TOL: f32 = 1e-3;

/// Texels per tile side of `accumulate.tiled`.
const TILE: usize = 8;

/// The intermediate textures at the accumulation resolution (`ProxyAccumulation::buffers`).
fn intermediates() -> Vec<BufferId> {
    let shading = [
        buffers::INDIRECT_SUM,
        buffers::INDIRECT_EXTRAS,
        buffers::SHADE_DIRECT,
        buffers::SHADE_INDIRECT,
        buffers::XI,
    ];
    buffers::LOG_SH.members().into_iter().chain(buffers::OCCLUSION.members()).chain(shading).collect()
}

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(common::gpu)
}

fn base_tables() -> &'static ShadingTables {
    static TABLES: OnceLock<ShadingTables> = OnceLock::new();
    TABLES.get_or_init(|| proxygi_tables::generate(&proxygi_tables::TableSpec::default()))
}

/// A positive lighting environment with energy in every band, tinted per channel.
fn lighting() -> Lighting {
    let coefficients =
        [3.0, 0.9, 1.4, -0.6, 0.3, -0.4, 0.5, 0.2, -0.25, 0.1, -0.15, 0.2, 0.12, -0.08, 0.1, 0.05];
    Lighting::new(std::array::from_fn(|k| {
        Vec3::new(1.0, 0.8 + 0.02 * k as f32, 0.6 + 0.03 * k as f32) * coefficients[k]
    }))
}

/// `lighting()` with a sun, lit through the exact transfer (docs/method.md section 5) as
/// `params` ask: the order-4 radiance as 64 x 32 directional samples (clamped at 0) plus a
/// point sun, whose order-4 projection joins the SH.
fn exact_lighting(params: &ShadeParams) -> Lighting {
    let base = lighting();
    let sun = Sun::point(Vec3::new(0.4, 0.6, 0.3), Vec3::new(4.0, 3.5, 3.0));
    let (w, h) = (64usize, 32usize);
    let mut samples = Vec::with_capacity(w * h + 1);
    for row in 0..h {
        let cos = |r: usize| (std::f64::consts::PI * r as f64 / h as f64).cos();
        let omega = std::f64::consts::TAU / w as f64 * (cos(row) - cos(row + 1));
        for col in 0..w {
            let d = proxygi_core::project::equirect_direction(
                (col as f64 + 0.5) / w as f64,
                (row as f64 + 0.5) / h as f64,
            );
            let y = proxygi_core::basis::sh16(d.as_vec3());
            let radiance: Vec3 = base.sh().iter().zip(y).map(|(c, y)| *c * y).sum();
            samples.push((d, radiance.max(Vec3::ZERO).as_dvec3() * omega));
        }
    }
    samples.push((sun.direction.as_dvec3(), sun.irradiance.as_dvec3()));
    let sun_sh = sun.sh();
    let sh = std::array::from_fn(|k| base.sh()[k] + sun_sh[k]);
    let lit = Arc::new(LitCosine::from_samples(&samples));
    // A ground below everything (GroundModel::Reflecting, the default): the GPU's ground
    // term is checked at every receiver facing down or sideways.
    let ground = GroundPlane { normal: Vec3::Y, albedo: Vec3::new(0.6, 0.5, 0.4), offset: 0.0 };
    let light = ground.light(ground.irradiance_from_samples(&samples));
    Lighting::of_environment(sh, Some(&sun), Some(lit), params, Some(light))
}

/// The defaults with PG07's unshadowed bounce, so that the shadowed bounce is a variant of
/// its own beside them.
fn unshadowed_defaults() -> ShadeParams {
    ShadeParams { bounce: Bounce::Unshadowed, ..ShadeParams::default() }
}

/// One receiver texel: world position, unit normal.
#[derive(Clone, Copy, Debug)]
struct Receiver {
    p: Vec3,
    n: Vec3,
    /// The object id the receivers store in position.w.
    object: ObjectId,
}

/// The default scene's receivers at one size, on the GPU and read back.
struct Receivers {
    gpu: common::Receivers,
    size: UVec2,
    /// The accumulation-resolution texels, row-major.
    texels: Vec<Option<Receiver>>,
    /// The scene's proxies at its time.
    proxies: Vec<Proxy>,
    /// The scene's ground, for the shadowed bounce.
    planes: Vec<BlockingPlane>,
}

/// The default scene rasterized at `display` pixels, receiver buffer `display / scale`.
fn receivers(display: UVec2, scale: u32) -> Receivers {
    let gpu = gpu();
    let scene = Scene::default_scene();
    let rasterized = common::rasterize(gpu, &scene, display, scale);
    let coarse = &rasterized.coarse;
    let position = readback::read_rgba32f(&gpu.device, &gpu.queue, &coarse.position, "positions").unwrap();
    let normal_depth =
        readback::read_rgba32f(&gpu.device, &gpu.queue, &coarse.normal_depth, "normals").unwrap();
    let texels = position
        .iter()
        .zip(&normal_depth)
        .map(|(p, nd)| {
            (nd.w > 0.0).then(|| Receiver { p: p.truncate(), n: nd.truncate(), object: p.w as ObjectId })
        })
        .collect();
    let size = coarse.size;
    let planes = scene.blocking_planes();
    Receivers { gpu: rasterized, size, texels, proxies: scene.pose_at(scene.time).proxies, planes }
}

/// What one frame wrote at the accumulation resolution.
struct Frame {
    samples: Vec<GpuCoarseSample>,
    /// The textures read back, by buffer, 4 floats per texel.
    textures: HashMap<BufferId, Vec<[f32; 4]>>,
    tables: ShadingTables,
}

impl Frame {
    fn texture(&self, id: BufferId) -> Option<&[[f32; 4]]> {
        self.textures.get(&id).map(Vec::as_slice)
    }

    /// The 16 coefficients of `family` at texel `t`, if those textures were read.
    fn sh16(&self, family: BufferFamily, t: usize) -> Option<[f32; 16]> {
        let parts: Vec<_> = family.members().iter().map(|&id| self.texture(id)).collect::<Option<_>>()?;
        Some(std::array::from_fn(|k| parts[k / 4][t][k % 4]))
    }
}

/// Renders two frames (the first builds the pipelines) with `accumulation` and reads back the
/// coarse samples and, when `capture`, every intermediate texture.
fn run(
    r: &Receivers,
    proxies: &[Proxy],
    params: &ShadeParams,
    accumulation: Accumulation,
    capture: bool,
) -> Frame {
    run_lit(r, proxies, params, accumulation, capture, &lighting())
}

/// [`run`] under `lighting`.
fn run_lit(
    r: &Receivers,
    proxies: &[Proxy],
    params: &ShadeParams,
    accumulation: Accumulation,
    capture: bool,
    lighting: &Lighting,
) -> Frame {
    let gpu = gpu();
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut acc = ProxyAccumulation::new(&gpu.device, &gpu.queue, base_tables());
    let mode = AccumulationMode { accumulation, ..AccumulationMode::default() };
    acc.set_params(&gpu.device, &gpu.queue, params, lighting, &mode);
    acc.set_capture(if capture { proxygi_passes::Capture::All } else { proxygi_passes::Capture::Off });
    let mut timer = PassTimer::new(&gpu.device, &gpu.queue);
    // The resolve and composite run too (the final image is not checked here).
    let composite = PlainComposite::new(gpu, *lighting.sh(), r.gpu.display.size);
    let frame = AccumulationFrame {
        coarse: &r.gpu.coarse,
        display: &r.gpu.display,
        proxies,
        planes: &r.planes,
        composite: composite.frame(&r.gpu.view),
    };
    for _ in 0..2 {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        acc.encode(&gpu.device, &gpu.queue, &mut encoder, &frame, &mut timer).expect("encode");
        timer.resolve(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        let names: Vec<String> = timer.read_ms(&gpu.device).into_iter().map(|(name, _)| name).collect();
        if accumulation == Accumulation::Tiled {
            assert!(names.iter().any(|n| n == pass_labels::TILED), "{names:?}");
            assert!(!names.iter().any(|n| n.contains("splat")), "the tiled frame splatted: {names:?}");
        }
    }
    let textures = acc
        .buffers()
        .into_iter()
        .filter(|b| capture && intermediates().contains(&b.id))
        .map(|b| (b.id, common::read_float_texture(gpu, &b.texture)))
        .collect();
    let samples = acc.read_coarse_samples(&gpu.device, &gpu.queue).expect("coarse samples");
    if let Some(error) = pollster::block_on(scope.pop()) {
        panic!("wgpu validation error: {error:?}");
    }
    Frame { samples, textures, tables: acc.shading_tables().clone() }
}

/// A captured tiled frame; the coarse samples must not depend on the capture.
fn run_tiled_all(r: &Receivers, proxies: &[Proxy], params: &ShadeParams) -> Frame {
    let normal = run(r, proxies, params, Accumulation::Tiled, false);
    assert!(normal.textures.is_empty());
    let captured = run(r, proxies, params, Accumulation::Tiled, true);
    assert!(captured.samples == normal.samples, "the coarse samples differ from a normal frame's");
    assert_eq!(captured.textures.len(), intermediates().len());
    captured
}

/// The clamped cosine `H(N)`, bands 0-2 (PG07 eq. 8).
fn clamped_cosine9(n: Vec3) -> [f32; 9] {
    proxygi_core::zonal::rotate_zh3(proxygi_core::indirect::CLAMPED_COSINE_ZH3.map(|g| g as f32), n)
}

/// The error of the GPU's `xi`: absolute under eq. 12's solid angles (`xi` in [0, 1]); under
/// the projected normalization, the error of the union it stands for, `xi sum_i c_i`,
/// against that measure's full scale `pi`. The projected ratio divides by `sum_i c_i`, which
/// vanishes for proxies at grazing elevations, and its numerator `pi - O_p . H(N)` cancels
/// nine f32 products of `O_p` (which the GPU and the CPU round differently, about 1e-6 of
/// `sqrt(4 pi)` per coefficient), so `xi` alone differs by up to 1.4e-2 there (300 small
/// proxies, eta 20) while the light it scales, proportional to `sum_i c_i`, vanishes with it;
/// the indirect term itself is compared separately.
fn xi_error(gpu: f32, cpu: &PointShade, params: &ShadeParams) -> f32 {
    match params.normalization {
        Normalization::SolidAngle => (gpu - cpu.xi).abs(),
        Normalization::Projected => (gpu - cpu.xi).abs() * cpu.omega_sum / std::f32::consts::PI,
    }
}

/// `e . H(N)` and the sun's `E max(0, N.d) (O . u)`: the direct irradiance of a coarse sample
/// (PG07 eq. 10 through the exitance; docs/method.md section 5.1).
fn sample_direct(sample: &GpuCoarseSample, n: Vec3, lighting: &Lighting) -> Vec3 {
    let h = clamped_cosine9(n);
    let sky: Vec3 = sample.exitance().iter().zip(h).map(|(e, h)| *e * h).sum();
    sky + lighting.sun().map_or(Vec3::ZERO, |sun| sun.irradiance_at(n, sample.sun_visibility()))
}

/// Largest errors of one comparison, each relative to its stated scale; `None` where the
/// quantity was not read back.
#[derive(Debug, Default)]
struct Errors {
    buffers: BufferErrors<Option<f32>>,
    sample_direct: f32,
    sample_indirect: f32,
    texels: usize,
    /// What the proxies do at all, on the CPU (so that the comparisons can fail): the largest
    /// darkening `(H(N) . L - direct) / H(N) . L` and indirect `indirect / H(N) . L`.
    shadow_signal: f32,
    indirect_signal: f32,
}

fn worse(slot: &mut Option<f32>, v: f32) {
    *slot = Some(slot.unwrap_or(0.0).max(v));
}

fn max_rel3(gpu: Vec3, cpu: Vec3, scale: Vec3) -> f32 {
    (0..3).map(|c| (gpu[c] - cpu[c]).abs() / scale[c].abs().max(1e-6)).fold(0.0, f32::max)
}

fn rgb(texel: [f32; 4]) -> Vec3 {
    Vec3::new(texel[0], texel[1], texel[2])
}

/// Compares `frame` with `shade_point` at every receiver of `r`; checks that texels without a
/// receiver hold zeros.
fn compare_with_cpu(r: &Receivers, frame: &Frame, proxies: &[Proxy], params: &ShadeParams) -> Errors {
    compare_lit(r, frame, proxies, params, &lighting())
}

/// [`compare_with_cpu`] under `lighting`.
fn compare_lit(
    r: &Receivers,
    frame: &Frame,
    proxies: &[Proxy],
    params: &ShadeParams,
    lighting: &Lighting,
) -> Errors {
    assert_eq!(frame.samples.len(), r.texels.len(), "one coarse sample per texel");
    let bounce = (params.bounce == Bounce::Shadowed)
        .then(|| proxy_irradiance(proxies, &SkyAbovePlanes::new(lighting, &r.planes), params, &frame.tables));
    let lit = LitProxies { proxies, irradiance: bounce.as_deref() };
    let mut e = Errors::default();
    for (t, receiver) in r.texels.iter().enumerate() {
        let sample = &frame.samples[t];
        let Some(receiver) = receiver else {
            assert_eq!(*sample, GpuCoarseSample { words: [[0.0; 4]; 8] }, "texel {t} has no receiver");
            for (name, texels) in &frame.textures {
                assert_eq!(texels[t], [0.0; 4], "{name} at texel {t} without a receiver");
            }
            continue;
        };
        let cpu =
            shade_point_lit(receiver.p, receiver.n, receiver.object, lit, lighting, params, &frame.tables);
        if let Some(log) = frame.sh16(buffers::LOG_SH, t) {
            let scale = cpu.log_sum.iter().map(|v| v.abs()).fold(SQRT_4PI, f32::max);
            for (gpu, cpu) in log.iter().zip(&cpu.log_sum) {
                worse(&mut e.buffers.log_sum, (gpu - cpu).abs() / scale);
            }
        }
        if let Some(occlusion) = frame.sh16(buffers::OCCLUSION, t) {
            for (gpu, cpu) in occlusion.iter().zip(&cpu.occlusion) {
                worse(&mut e.buffers.occlusion, (gpu - cpu).abs() / SQRT_4PI);
            }
        }
        if let Some(direct) = frame.texture(buffers::SHADE_DIRECT) {
            worse(&mut e.buffers.direct, max_rel3(rgb(direct[t]), cpu.direct, cpu.unshadowed));
            assert_eq!(direct[t][3], 1.0);
        }
        if let Some(sum) = frame.texture(buffers::INDIRECT_SUM) {
            worse(&mut e.buffers.indirect_sum, max_rel3(rgb(sum[t]), cpu.indirect_sum, cpu.unshadowed));
            worse(&mut e.buffers.omega, (sum[t][3] - cpu.omega_sum).abs() / (4.0 * std::f32::consts::PI));
        }
        if let Some(xi) = frame.texture(buffers::XI) {
            worse(&mut e.buffers.xi, xi_error(xi[t][0], &cpu, params));
        }
        if let Some(indirect) = frame.texture(buffers::SHADE_INDIRECT) {
            worse(&mut e.buffers.indirect, max_rel3(rgb(indirect[t]), cpu.indirect, cpu.unshadowed));
        }
        e.sample_direct = e.sample_direct.max(max_rel3(
            sample_direct(sample, receiver.n, lighting),
            cpu.direct,
            cpu.unshadowed,
        ));
        e.sample_indirect = e.sample_indirect.max(max_rel3(sample.indirect(), cpu.indirect, cpu.unshadowed));
        e.shadow_signal = e.shadow_signal.max(max_rel3(cpu.direct, cpu.unshadowed, cpu.unshadowed));
        e.indirect_signal = e.indirect_signal.max(max_rel3(cpu.indirect, Vec3::ZERO, cpu.unshadowed));
        e.texels += 1;
    }
    e
}

/// Every error below `tol`; every texture-based one present when `all_textures`.
fn assert_within(e: &Errors, what: &str, tol: f32, all_textures: bool) {
    eprintln!("{what}: {e:?}");
    assert!(e.texels > 100, "{what}: only {} receivers", e.texels);
    let samples = [("sample direct", Some(e.sample_direct)), ("sample indirect", Some(e.sample_indirect))];
    for (name, v) in e.buffers.named().into_iter().chain(samples) {
        match v {
            Some(v) => assert!(v < tol, "{what}: {name} differs by {v} (relative), tolerance {tol}"),
            None => assert!(!all_textures, "{what}: {name} was not read back"),
        }
    }
}

/// The proxies shadow and light the receivers far above the tolerance, so a dropped or
/// doubled proxy shows.
fn assert_signal(e: &Errors) {
    assert!(e.shadow_signal > 0.3 && e.indirect_signal > 0.3, "the proxies hardly matter: {e:?}");
}

/// The default scene's size for these tests: a 75 x 55 receiver buffer (display 150 x 110,
/// scale 2), 10 x 7 tiles of which the last column and row are partial.
fn default_receivers() -> &'static Receivers {
    static RECEIVERS: OnceLock<Receivers> = OnceLock::new();
    RECEIVERS.get_or_init(|| receivers(UVec2::new(150, 110), 2))
}

#[test]
fn default_scene_matches_cpu_in_every_intermediates_group() {
    let r = default_receivers();
    assert_eq!(r.size, UVec2::new(75, 55));
    let params = unshadowed_defaults();
    let frame = run_tiled_all(r, &r.proxies, &params);
    let e = compare_with_cpu(r, &frame, &r.proxies, &params);
    assert_within(&e, "default scene", SHADE_TOL, true);
    assert_signal(&e);
}

/// The receiver-aware rules (`RuleSet::ReceiverAware`) against `shade_point` with the object
/// ids the receivers store (the raster path is compared with the tiled one in
/// `tiled_matches_the_raster_path`): the default scene has proxies that cross the ground's
/// tangent plane (the mannequins' feet) and receivers on the proxies' own objects, so the
/// rule set changes some texels and keeps the paper's rules on others.
#[test]
fn receiver_aware_rules_match_cpu() {
    let r = default_receivers();
    let paper = ShadeParams { rules: RuleSet::Paper, ..unshadowed_defaults() };
    let aware = ShadeParams { rules: RuleSet::ReceiverAware, ..paper };
    let frame = run(r, &r.proxies, &aware, Accumulation::Tiled, true);
    assert_within(&compare_with_cpu(r, &frame, &r.proxies, &aware), "receiver-aware", SHADE_TOL, false);
    let lighting = lighting();
    let (mut changed, mut own) = (0, 0);
    for receiver in r.texels.iter().flatten() {
        let shade = |params| {
            shade_point(receiver.p, receiver.n, receiver.object, &r.proxies, &lighting, params, &frame.tables)
                .direct
        };
        let (a, b) = (shade(&paper), shade(&aware));
        changed += usize::from((a - b).length() > 1e-3 * a.length().max(1e-6));
        own += usize::from(r.proxies.iter().any(|q| q.object == receiver.object));
    }
    eprintln!("receiver-aware: {changed} texels changed, {own} on a proxy's own object");
    assert!(changed > 0, "the receiver-aware rules changed no texel of the default scene");
    assert!(own > 0, "no receiver lies on a proxy's own object");
}

/// The shadowed bounce (`Bounce::Shadowed`, matched against `shade_point_lit` for each
/// operator in `each_operator_and_variant_matches_cpu`) must matter: the ground alone takes
/// the lower hemisphere's light from every proxy, so the indirect light dims.
#[test]
fn shadowed_bounce_dims_the_indirect_light() {
    let r = default_receivers();
    assert!(!r.planes.is_empty(), "the default scene has a ground plane");
    let shadowed = ShadeParams { bounce: Bounce::Shadowed, ..unshadowed_defaults() };
    let frame = run(r, &r.proxies, &shadowed, Accumulation::Tiled, false);
    let plain = run(r, &r.proxies, &unshadowed_defaults(), Accumulation::Tiled, false);
    let (mut lit, mut dimmer) = (0, 0);
    for ((a, b), receiver) in frame.samples.iter().zip(&plain.samples).zip(&r.texels) {
        if receiver.is_some() && b.indirect().length() > 1e-3 {
            lit += 1;
            dimmer += usize::from(a.indirect().length() < 0.98 * b.indirect().length());
        }
    }
    eprintln!("shadowed bounce: {dimmer} of {lit} texels with indirect light are dimmer by over 2%");
    assert!(dimmer * 2 > lit, "the shadowed bounce hardly changed the indirect light: {dimmer} of {lit}");
}

/// `params` with spheres of influence small enough that most receivers lie beyond some
/// object's reach, where the far field (docs/method.md 6.8) adds its light.
fn far_field_spheres(params: ShadeParams) -> ShadeParams {
    ShadeParams { eta_shadow: 4.0, eta_indirect: 3.0, far_field: true, ..params }
}

/// The far field (checked against the CPU in `each_operator_and_variant_matches_cpu`) must
/// matter where the spheres are small: it adds light, never takes much away (its order-3
/// cosine rings below -0.04 of the cosine's peak at most).
#[test]
fn far_field_brightens_receivers_beyond_the_spheres() {
    let r = default_receivers();
    let far = far_field_spheres(unshadowed_defaults());
    let frame = run(r, &r.proxies, &far, Accumulation::Tiled, false);
    let near = run(r, &r.proxies, &ShadeParams { far_field: false, ..far }, Accumulation::Tiled, false);
    let pairs: Vec<(f32, f32)> = (frame.samples.iter().zip(&near.samples).zip(&r.texels))
        .filter(|(_, receiver)| receiver.is_some())
        .map(|((a, b), _)| (a.indirect().element_sum(), b.indirect().element_sum()))
        .collect();
    let most = pairs.iter().map(|(a, b)| a - b).fold(0.0, f32::max);
    let (receivers, mut brighter) = (pairs.len(), 0);
    for &(a, b) in &pairs {
        brighter += usize::from(a > 1.02 * b + 1e-4);
        assert!(
            a >= b - 0.05 * most,
            "the far field took more than its ringing away: {a} < {b} (most added {most})"
        );
    }
    eprintln!("far field: {brighter} of {receivers} receivers brighter by over 2%");
    assert!(
        brighter * 4 > receivers,
        "the far field hardly changed the indirect light: {brighter} of {receivers}"
    );
}

/// The exact lighting transfer's table (`lit_cosine_table.rs`: face convention, packing,
/// bilinear sampling) and its residual folded into the exitance, and the split sun's
/// visibility, against `shade_point`'s direct evaluation of `Ltilde(N)`; under a lighting with
/// a sun, with and without the split. The tolerance is the table's: bilinear interpolation
/// over texels of under 3 degrees keeps all but a few texels within 0.2% of the unshadowed
/// shade; normals within a texel of a cube corner, where seamless filtering blends three
/// faces, reach 0.4% with the sun split off and 0.5% without (measured on lavapipe). The
/// product transfer under the same lighting must differ by more, so the check can fail.
#[test]
fn exact_transfer_and_sun_match_cpu() {
    const TABLE_TOL: f32 = 6e-3;
    let r = default_receivers();
    let defaults = unshadowed_defaults();
    for params in [defaults, ShadeParams { sun: SunModel::Sh, ..defaults }] {
        let lighting = exact_lighting(&params);
        assert_eq!(lighting.transfer(), TransferModel::Exact);
        let frame = run_lit(r, &r.proxies, &params, Accumulation::Tiled, true, &lighting);
        let e = compare_lit(r, &frame, &r.proxies, &params, &lighting);
        assert_within(&e, &format!("exact transfer, sun {:?}", params.sun), TABLE_TOL, false);
    }
    let product = ShadeParams { transfer: TransferModel::Product, sun: SunModel::Sh, ..defaults };
    let frame = run_lit(r, &r.proxies, &product, Accumulation::Tiled, false, &exact_lighting(&product));
    let e = compare_lit(r, &frame, &r.proxies, &defaults, &exact_lighting(&defaults));
    eprintln!("the product against the exact transfer: {e:?}");
    assert!(e.sample_direct > 10.0 * TABLE_TOL, "the exact transfer changes nothing: {e:?}");
}

#[test]
fn each_operator_and_variant_matches_cpu() {
    let r = default_receivers();
    let defaults = unshadowed_defaults();
    for params in [
        ShadeParams { indirect: IndirectOperator::Point, ..defaults },
        ShadeParams { indirect: IndirectOperator::Exact, ..defaults },
        ShadeParams { indirect: IndirectOperator::Off, ..defaults },
        ShadeParams { rules: RuleSet::Off, ..defaults },
        ShadeParams { rules: RuleSet::ReceiverAware, ..defaults },
        ShadeParams { normalization: Normalization::Projected, ..defaults },
        ShadeParams {
            normalization: Normalization::Projected,
            indirect: IndirectOperator::Exact,
            ..defaults
        },
        ShadeParams { shadows: false, ..defaults },
        ShadeParams { smooth_clamp: false, exp_squarings: 4, eta_shadow: 9.0, eta_indirect: 6.0, ..defaults },
        // Indirect light beyond the shadow spheres: their solid angles join xi's union as
        // they are, under both normalizations.
        ShadeParams { eta_shadow: 4.0, eta_indirect: 12.0, ..defaults },
        ShadeParams {
            eta_shadow: 4.0,
            eta_indirect: 12.0,
            normalization: Normalization::SolidAngle,
            ..defaults
        },
        // Each proxy re-radiating its own irradiance (`proxy_irradiance`, computed on the CPU
        // and uploaded), with each operator.
        ShadeParams { bounce: Bounce::Shadowed, ..defaults },
        ShadeParams { bounce: Bounce::Shadowed, indirect: IndirectOperator::Point, ..defaults },
        ShadeParams { bounce: Bounce::Shadowed, indirect: IndirectOperator::Exact, ..defaults },
        // The objects' far field beyond small spheres of influence (docs/method.md 6.8),
        // under both bounces, and without it.
        far_field_spheres(defaults),
        ShadeParams { bounce: Bounce::Shadowed, ..far_field_spheres(defaults) },
        ShadeParams { far_field: false, ..far_field_spheres(defaults) },
    ] {
        let frame = run(r, &r.proxies, &params, Accumulation::Tiled, true);
        assert_within(
            &compare_with_cpu(r, &frame, &r.proxies, &params),
            &format!("{params:?}"),
            SHADE_TOL,
            false,
        );
    }
}

/// The tiled pass and PG07's raster path agree on every intermediate at every receiver. Both
/// run the same f32 per-proxy code in the same (index) order, but the raster path sums
/// through the blender and exponentiates texels without a shadowing proxy too (`shade_point`
/// keeps the exact 1 vector there): the tolerance is the CPU comparison's. Under the defaults
/// (the receiver-aware rules: object ids through both paths' receivers and proxy instances;
/// the projected normalization: omega_i through the raster path's blended target) and PG07's
/// settings.
#[test]
fn tiled_matches_the_raster_path() {
    let defaults = unshadowed_defaults();
    for params in [
        defaults,
        ShadeParams::paper(),
        ShadeParams { bounce: Bounce::Shadowed, ..defaults },
        ShadeParams { eta_shadow: 4.0, eta_indirect: 12.0, ..defaults },
        far_field_spheres(defaults),
    ] {
        tiled_and_raster_agree(&params);
    }
}

/// Both accumulation paths under `params`, intermediate by intermediate.
fn tiled_and_raster_agree(params: &ShadeParams) {
    let r = default_receivers();
    let params = *params;
    // With the sun, the exact transfer and the ground's light where `params` ask for them.
    let lit = exact_lighting(&params);
    let tiled = run_lit(r, &r.proxies, &params, Accumulation::Tiled, true, &lit);
    let raster = run_lit(r, &r.proxies, &params, Accumulation::Raster, true, &lit);
    let mut worst: HashMap<String, f32> = HashMap::new();
    for (t, receiver) in r.texels.iter().enumerate() {
        let Some(receiver) = receiver else { continue };
        // Scales: SH coefficients against sqrt(4 pi) (or the log's own size), shaded
        // quantities against the unshadowed shade, omega against 4 pi.
        let unshadowed =
            shade_point(receiver.p, receiver.n, NO_OBJECT, &[], &lit, &params, &tiled.tables).direct;
        for id in intermediates() {
            let name = id.name();
            let (a, b) = (tiled.texture(id).unwrap()[t], raster.texture(id).unwrap()[t]);
            let err = if matches!(id.kind, BufferKind::Sh16 { .. }) {
                let scale = a.iter().map(|v| v.abs()).fold(SQRT_4PI, f32::max);
                (0..4).map(|c| (a[c] - b[c]).abs() / scale).fold(0.0, f32::max)
            } else if id == buffers::INDIRECT_EXTRAS {
                // A sum of logs, each at least ln(1 - MAX_GROUND_SHADOW): relative beyond 1;
                // solid angles against 4 pi.
                let outside = (a[1] - b[1]).abs() / (4.0 * std::f32::consts::PI);
                ((a[0] - b[0]).abs() / a[0].abs().max(1.0)).max(outside)
            } else if id == buffers::XI {
                let omega = tiled.texture(buffers::INDIRECT_SUM).unwrap()[t][3];
                match params.normalization {
                    Normalization::SolidAngle => (a[0] - b[0]).abs(),
                    Normalization::Projected => (a[0] - b[0]).abs() * omega / std::f32::consts::PI,
                }
            } else {
                let omega = if id == buffers::INDIRECT_SUM {
                    (a[3] - b[3]).abs() / (4.0 * std::f32::consts::PI)
                } else {
                    assert_eq!(a[3], b[3], "{name} alpha at texel {t}");
                    0.0
                };
                max_rel3(rgb(a), rgb(b), unshadowed).max(omega)
            };
            let w = worst.entry(name).or_default();
            *w = w.max(err);
        }
    }
    eprintln!("tiled vs raster, {params:?}: {worst:?}");
    assert_eq!(worst.len(), 13);
    if params.ground == GroundModel::Reflecting {
        let darkest =
            tiled.texture(buffers::INDIRECT_EXTRAS).unwrap().iter().map(|v| v[0]).fold(0.0, f32::min);
        assert!(darkest < -0.1, "no receiver sees the proxies' shadow on the ground: {darkest}");
    }
    for (name, err) in &worst {
        assert!(*err < SHADE_TOL, "{name}: tiled and raster differ by {err} ({params:?})");
    }
}

/// A deterministic pseudo-random sequence in [0, 1).
fn uniform(state: &mut u64) -> f32 {
    *state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
    (*state >> 40) as f32 / (1u64 << 24) as f32
}

/// `count` small proxies resting on receivers of `r` (centre 1.2 radii above a random receiver
/// point, so each darkens the receivers below it strongly: dropping one would show far above
/// the tolerance), every third one instead lifted 40 radii off the surface, beyond every
/// receiver's reach (culled everywhere).
fn proxies_on_receivers(r: &Receivers, count: usize, radius: f32) -> Vec<Proxy> {
    let points: Vec<Receiver> = r.texels.iter().flatten().copied().collect();
    let mut state = 7;
    (0..count)
        .map(|k| {
            let at = points[(uniform(&mut state) * points.len() as f32) as usize % points.len()];
            let lift = if k % 3 == 2 { 40.0 } else { 1.2 };
            Proxy {
                center: at.p + at.n * (lift * radius),
                radius,
                albedo: Vec3::new(uniform(&mut state), 0.5, uniform(&mut state)),
                object: NO_OBJECT,
            }
        })
        .collect()
}

/// The (tile, proxy) pairs the culling keeps, counted on the CPU with the same test (boxes of
/// each tile's receiver points, the larger sphere of influence), and how many proxies reach
/// at least one tile.
fn covered_pairs(r: &Receivers, proxies: &[Proxy], params: &ShadeParams) -> (usize, usize) {
    let (w, h) = (r.size.x as usize, r.size.y as usize);
    let eta = params.eta_shadow.max(params.eta_indirect);
    let mut pairs = 0;
    let mut reaching = vec![false; proxies.len()];
    for ty in (0..h).step_by(TILE) {
        for tx in (0..w).step_by(TILE) {
            let points: Vec<Vec3> = (ty..(ty + TILE).min(h))
                .flat_map(|y| (tx..(tx + TILE).min(w)).map(move |x| y * w + x))
                .filter_map(|t| r.texels[t].map(|q| q.p))
                .collect();
            let Some(first) = points.first() else { continue };
            let (lo, hi) = points.iter().fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
            for (k, q) in proxies.iter().enumerate() {
                if (q.center - q.center.clamp(lo, hi)).length() < eta * q.radius {
                    pairs += 1;
                    reaching[k] = true;
                }
            }
        }
    }
    (pairs, reaching.iter().filter(|r| **r).count())
}

/// Many proxies, each reaching a few tiles only: the culled loop of every tile agrees with
/// `shade_point`'s brute-force loop over the whole list at every receiver.
#[test]
fn culling_keeps_every_proxy_that_reaches_a_tile() {
    let r = default_receivers();
    let params = unshadowed_defaults();
    let proxies = proxies_on_receivers(r, 300, 0.01);
    let (pairs, reaching) = covered_pairs(r, &proxies, &params);
    let tiles = r.size.x.div_ceil(TILE as u32) as usize * r.size.y.div_ceil(TILE as u32) as usize;
    eprintln!(
        "{pairs} covered (tile, proxy) pairs of {}; {reaching} of {} proxies reach a tile",
        tiles * proxies.len(),
        proxies.len()
    );
    // The culling is exercised both ways: most pairs are culled, most proxies survive somewhere.
    assert!(pairs * 4 < tiles * proxies.len(), "{pairs} pairs: the culling drops too little to be tested");
    assert!(reaching > proxies.len() / 2 && reaching < proxies.len(), "{reaching} proxies reach a tile");
    tiled_matches_cpu_with_signal(r, &proxies, &params, "300 small proxies");
}

/// A crowd-sized list: 2,000 proxies over the default scene's receivers.
#[test]
fn two_thousand_proxies_match_cpu() {
    let r = default_receivers();
    let params = unshadowed_defaults();
    let mut proxies = r.proxies.clone();
    proxies.extend(proxies_on_receivers(r, 2000 - proxies.len(), 0.02));
    assert_eq!(proxies.len(), 2000);
    tiled_matches_cpu_with_signal(r, &proxies, &params, "2,000 proxies");
}

/// A captured tiled frame of `proxies` within the CPU tolerance, its proxies mattering.
fn tiled_matches_cpu_with_signal(r: &Receivers, proxies: &[Proxy], params: &ShadeParams, what: &str) {
    let frame = run(r, proxies, params, Accumulation::Tiled, true);
    let e = compare_with_cpu(r, &frame, proxies, params);
    assert_within(&e, what, SHADE_TOL, false);
    assert_signal(&e);
}

/// Without proxies: the exact unshadowed shade and no indirect light.
#[test]
fn no_proxies_give_the_unshadowed_shade() {
    let r = default_receivers();
    let params = unshadowed_defaults();
    let frame = run(r, &[], &params, Accumulation::Tiled, true);
    assert_within(&compare_with_cpu(r, &frame, &[], &params), "no proxies", SHADE_TOL, false);
    for sample in &frame.samples {
        assert_eq!(sample.indirect(), Vec3::ZERO);
    }
}
