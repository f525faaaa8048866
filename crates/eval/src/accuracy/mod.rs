//! `proxygi accuracy`: how far the technique is from the truth on random scenes, and how far
//! from what any order-4 method could reach.
//!
//! For each scene (random spheres resting on, sunk into, floating over and overlapping the
//! ground, and walking mannequins: [`proxygi_scene::random_scenes`]) under an HDR sky with a
//! sun, it compares the GPU's display-resolution direct and indirect irradiance (PG07 eq. 10:
//! shadows by SHEXP-style log accumulation, PG07 sections 3-4; indirect by the per-proxy
//! operators of PG07 section 5 with eq. 12's normalization) with the Monte Carlo reference
//! that integrates the same model exactly (`GeometryMode::Proxies`: the proxies occlude and
//! re-radiate the unshadowed environment; `LightingMode::Image`: the sky image itself, not
//! its SH projection). Each setting is rendered at full resolution (every pixel accumulated
//! and shaded) and at a receiver scale (PG07 section 4.2's bilateral upsampling), with the
//! rule sets and indirect operators asked for.
//!
//! Beside it stands the order-4 ideal of the direct term ([`ideal`]): the ray-cast
//! visibility projected to order 4, dotted with the order-4 projection of `L(s) max(0, N.s)`.
//! What a setting's error exceeds it by is the part an order-4 method can remove.
//!
//! Against physics, first: every setting's total irradiance (direct + indirect) and its
//! indirect light against the *all-bounce truth*, a path tracer with the scenes' albedos in
//! which the ground plane occludes the objects and reflects light onto them
//! (`Bounces::ALL`, still with the proxies as the occluders: the technique's own geometry).
//! The one-bounce references of each model stay beside it: their difference from the truth is
//! the model's, the rest the real-time approximation's.
//!
//! Every reference is the mean of two seeds, cached as EXR ([`reference_cache`]); its noise,
//! `RMSE(ref1 - ref2) / 2`, is reported beside the errors it bounds.

pub mod args;
pub mod errors;
pub mod gpu_frames;
pub mod ideal;
pub mod reference_cache;
pub mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use glam::{DVec3, Vec3};
use indicatif::{ProgressBar, ProgressStyle};
use proxygi_core::bounce::Bounce;
use proxygi_core::shader::shade_point_exact;
use proxygi_core::{ShadeParams, NO_OBJECT};
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::settings::Sampling;
use proxygi_passes::Gpu;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::random_scenes::RandomScene;
use proxygi_scene::reference::{proxy_geometry, Bounces};
use rayon::prelude::*;

pub use args::AccuracyArgs;
use errors::{Error, PerRegion, RegionErrors, Regions};
use gpu_frames::{render_variants, Variant};
use ideal::{Ideal, LightSamples, DIRECTIONS};
use reference_cache::ReferenceKey;
use report::{AccuracyReport, PixelCounts, Run, SceneReport, Seconds};

/// The two reference seeds.
const SEEDS: [u64; 2] = [1, 2];
/// Largest image side.
const MAX_SIZE: u32 = 2048;

fn validate(args: &AccuracyArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (8..=MAX_SIZE).contains(&args.size),
        "--size must be between 8 and {MAX_SIZE} (got {})",
        args.size
    );
    anyhow::ensure!(
        (1..=1 << 20).contains(&args.spp),
        "--spp must be between 1 and 1048576 (got {})",
        args.spp
    );
    anyhow::ensure!(
        (1..=1 << 20).contains(&args.truth_spp),
        "--truth-spp must be between 1 and 1048576 (got {})",
        args.truth_spp
    );
    anyhow::ensure!(
        !args.seeds.is_empty() || !args.mannequin_seeds.is_empty(),
        "no scenes: --seeds and --mannequin-seeds are both empty"
    );
    Ok(())
}

/// The variants in report order: PG07's settings first under `--paper`, then every
/// combination of the settings' lists
/// (`ShadingArgs::sweep`, the first flag varying slowest: transfer, sun, rules, operator,
/// normalization, bounce, ...), each at full resolution then at the receiver scale.
fn variants(args: &AccuracyArgs, base: &RenderSettings) -> Vec<Variant> {
    let mut scales = vec![1];
    if args.receiver_scale != 1 {
        scales.push(args.receiver_scale);
    }
    let mut out = Vec::new();
    // PG07's settings: its shading on its uniform receiver buffer.
    let paper = args.paper.then(|| RenderSettings {
        params: ShadeParams::paper(),
        sampling: Sampling::Uniform,
        ..*base
    });
    for settings in paper.into_iter().chain(args.shading.sweep(base)) {
        for &k in &scales {
            let v = Variant::new(&settings, k);
            if !out.contains(&v) {
                out.push(v);
            }
        }
    }
    out
}

fn mean_of(a: &[Vec3], b: &[Vec3]) -> Vec<DVec3> {
    a.iter().zip(b).map(|(x, y)| (x.as_dvec3() + y.as_dvec3()) * 0.5).collect()
}

/// The reference's noise on each region: `|ref1 - mean| = |ref1 - ref2| / 2`.
fn noise(first: &[Vec3], mean: &[DVec3], regions: &Regions) -> PerRegion {
    let f = |mask: &[bool]| Error::of_layer(first, mean, mask).relative_rmse;
    PerRegion { ground: f(&regions.ground), objects: f(&regions.objects) }
}

/// The ideal's direct irradiance at every compared pixel (zero elsewhere), with a progress
/// bar.
fn ideal_layer(
    name: &str,
    ideal: &Ideal,
    occluders: &proxygi_scene::reference::Geometry,
    reference: &FrameLayers,
    regions: &Regions,
) -> anyhow::Result<Vec<DVec3>> {
    let count = regions.counts();
    let bar = ProgressBar::new((count.0 + count.1) as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} pixels, {elapsed} (eta {eta})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("{name}: order-4 ideal"));
    let out = (0..reference.pixel_count())
        .into_par_iter()
        .map(|i| {
            if !(regions.ground[i] || regions.objects[i]) {
                return DVec3::ZERO;
            }
            let e = ideal.direct(occluders, reference.position[i], reference.normal[i]);
            bar.inc(1);
            e
        })
        .collect();
    bar.finish_and_clear();
    Ok(out)
}

/// At every ground pixel (zero elsewhere), `shade_point_exact`'s visibility `O` (order-4
/// products of the exact per-proxy vectors) shaded two ways: as PG07 shades, `O . (H(N) * L)`
/// with the scene's order-4 SH `L` (`TransferModel::Product`, no sun split); and with the
/// ideal's exact lighting transfer, `O . Ltilde(N)` for the image. Ground pixels lie on no
/// proxy's object, so the receiver-aware rules need no object id there.
fn exact_products_layers(
    scene: &proxygi_scene::Scene,
    params: &ShadeParams,
    proxies: &[proxygi_core::Proxy],
    ideal: &Ideal,
    reference: &FrameLayers,
    regions: &Regions,
) -> (Vec<DVec3>, Vec<DVec3>) {
    let lighting = proxygi_core::shader::Lighting::new(scene.environment.sh);
    (0..reference.pixel_count())
        .into_par_iter()
        .map(|i| {
            if !regions.ground[i] {
                return (DVec3::ZERO, DVec3::ZERO);
            }
            let (p, n) = (reference.position[i], reference.normal[i]);
            let shade = shade_point_exact(p.as_dvec3(), n.as_dvec3(), NO_OBJECT, proxies, &lighting, params);
            let image: DVec3 = shade.occlusion.iter().zip(ideal.lighting(n)).map(|(o, t)| t * *o).sum();
            (shade.direct, image)
        })
        .unzip()
}

struct Setup<'a> {
    gpu: &'a Gpu,
    /// Side of the square frames and references.
    size: u32,
    /// What the exact products shade with.
    exact_params: ShadeParams,
    variants: Vec<Variant>,
    sky: PathBuf,
    cache: &'a Path,
    spp: u32,
    truth_spp: u32,
}

/// The all-bounce truth: the mean of two seeds' total and indirect irradiance, and the
/// total's noise.
struct Truth {
    total: Vec<DVec3>,
    indirect: Vec<DVec3>,
    noise: PerRegion,
}

impl Truth {
    fn of(a: &FrameLayers, b: &FrameLayers, regions: &Regions) -> Self {
        let total = mean_of(&a.irradiance, &b.irradiance);
        let noise = noise(&a.irradiance, &total, regions);
        Self { total, indirect: mean_of(&a.indirect, &b.indirect), noise }
    }
}

fn measure(setup: &Setup<'_>, random: &RandomScene) -> anyhow::Result<SceneReport> {
    let name = random.name();
    let json = random.to_json(&setup.sky);
    let scene = random.build(&setup.sky).with_context(|| format!("cannot build the scene {name}"))?;
    let size = setup.size;

    // The truth: every bounce, path-traced with the scene's albedos (the ground plane an
    // occluder). Then one reference pair per one-bounce model compared, each variant's
    // indirect light also against its own model's; the direct term is the same in both (the
    // first pair's).
    let mut bounces: Vec<Bounce> = Vec::new();
    for v in &setup.variants {
        if !bounces.contains(&v.settings.params.bounce) {
            bounces.push(v.settings.params.bounce);
        }
    }
    let start = Instant::now();
    let pair = |bounce: Bounce, bounces: Bounces, spp: u32| -> anyhow::Result<[FrameLayers; 2]> {
        let [first, second] = SEEDS.map(|seed| {
            let key = ReferenceKey { size, spp, seed, bounce, bounces };
            reference_cache::reference(&scene, &json, key, setup.cache)
        });
        Ok([first?, second?])
    };
    let [truth_a, truth_b] = pair(Bounce::Shadowed, Bounces::ALL, setup.truth_spp)?;
    let mut references: Vec<(Bounce, FrameLayers, FrameLayers)> = Vec::new();
    for &bounce in &bounces {
        let [first, second] = pair(bounce, Bounces::ONE, setup.spp)?;
        references.push((bounce, first, second));
    }
    let references_s = start.elapsed().as_secs_f64();
    let (_, first, second) = &references[0];

    let start = Instant::now();
    let frames = render_variants(setup.gpu, &scene, &setup.variants)
        .with_context(|| format!("cannot render {name}"))?;
    let gpu_s = start.elapsed().as_secs_f64();

    let mut all: Vec<&FrameLayers> = references.iter().flat_map(|(_, a, b)| [a, b]).collect();
    all.extend([&truth_a, &truth_b]);
    all.extend(frames.iter());
    let regions = Regions::of(&all);
    let direct = mean_of(&first.direct, &second.direct);
    let truth = Truth::of(&truth_a, &truth_b, &regions);
    // Per bounce model: the mean indirect reference and its noise.
    let indirect: Vec<(Bounce, Vec<DVec3>, PerRegion)> = references
        .iter()
        .map(|(bounce, a, b)| {
            let mean = mean_of(&a.indirect, &b.indirect);
            let noise = noise(&a.indirect, &mean, &regions);
            (*bounce, mean, noise)
        })
        .collect();
    let indirect_for = |bounce: Bounce| indirect.iter().find(|i| i.0 == bounce).map(|i| &i.1);

    let start = Instant::now();
    let lights = LightSamples::from_environment(&scene.environment)
        .with_context(|| format!("{name}: the sky has no image to integrate"))?;
    let pose = scene.pose_at(scene.time);
    let occluders = proxy_geometry(&pose.proxies).with_context(|| format!("{name}: the proxies"))?;
    let ideal_model = Ideal::new(lights);
    let ideal = ideal_layer(&name, &ideal_model, &occluders, first, &regions)?;
    let ideal_s = start.elapsed().as_secs_f64();
    let ideal_direct = RegionErrors::of(&regions, |m| Error::of(|i| ideal[i], &direct, m));
    let (exact, exact_image) =
        exact_products_layers(&scene, &setup.exact_params, &pose.proxies, &ideal_model, first, &regions);
    let exact_products_direct_ground = Error::of(|i| exact[i], &direct, &regions.ground);
    let exact_products_image_lighting_ground = Error::of(|i| exact_image[i], &direct, &regions.ground);

    let runs = setup
        .variants
        .iter()
        .zip(&frames)
        .map(|(variant, frame)| {
            let d = RegionErrors::of(&regions, |m| Error::of_layer(&frame.direct, &direct, m));
            let against = |reference: &[DVec3]| {
                RegionErrors::of(&regions, |m| Error::of_layer(&frame.indirect, reference, m))
            };
            let bounce = variant.settings.params.bounce;
            let own = indirect_for(bounce).expect("a reference per compared bounce");
            let total = |i: usize| (frame.direct[i] + frame.indirect[i]).as_dvec3();
            Run {
                variant: *variant,
                total: RegionErrors::of(&regions, |m| Error::of(total, &truth.total, m)),
                total_lower: Error::of(total, &truth.total, &regions.lower),
                indirect_truth: RegionErrors::of(&regions, |m| {
                    Error::of_layer(&frame.indirect, &truth.indirect, m)
                }),
                direct: d,
                direct_excess: d.excess_over(&ideal_direct),
                indirect: against(own),
                indirect_against_shadowed: (bounce != Bounce::Shadowed)
                    .then(|| indirect_for(Bounce::Shadowed).map(|r| against(r)))
                    .flatten(),
            }
        })
        .collect();
    let (ground, objects) = regions.counts();
    Ok(SceneReport {
        name,
        kinds: random.spheres.iter().map(|s| s.kind).collect(),
        proxies: pose.proxies.len(),
        pixels: PixelCounts { ground, objects, lower: regions.lower.iter().filter(|&&l| l).count() },
        truth_noise: truth.noise,
        reference_noise_direct: noise(&first.direct, &direct, &regions),
        reference_noise_indirect: indirect[0].2,
        reference_noise_indirect_shadowed: indirect.iter().find(|i| i.0 == Bounce::Shadowed).map(|i| i.2),
        ideal_direct,
        exact_products_direct_ground,
        exact_products_image_lighting_ground,
        runs,
        seconds: Seconds { references: references_s, ideal: ideal_s, gpu: gpu_s },
    })
}

/// Runs the comparison and prints the table (or the JSON document) on stdout; progress
/// goes to stderr.
///
/// # Errors
/// Bad arguments, a missing sky, no GPU adapter, a failing reference, frame or cache write.
pub fn run(args: &AccuracyArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    validate(args)?;
    let sky = args.sky.canonicalize().with_context(|| {
        format!("cannot find the sky {} (run from the repository root, or pass --sky)", args.sky.display())
    })?;
    let randoms: Vec<RandomScene> = args
        .seeds
        .iter()
        .map(|&s| RandomScene::spheres(s))
        .chain(args.mannequin_seeds.iter().map(|&s| RandomScene::mannequins(s)))
        .collect();
    if let Some(dir) = &args.dump_scenes {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for random in &randoms {
            let path = dir.join(format!("{}.json", random.name()));
            std::fs::write(&path, random.to_json(&sky))
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        eprintln!("wrote {} scene files to {}", randoms.len(), dir.display());
    }
    let gpu = Gpu::new_headless().context("creating the GPU device")?;
    let base = RenderSettings { width: args.size, height: args.size, ..RenderSettings::default() };
    let variants = variants(args, &base);
    for v in &variants {
        v.settings.validate(gpu.device.limits().max_texture_dimension_2d)?;
    }
    // The exact products shade with the default rules at the first swept spheres of
    // influence (not PG07's under `--paper`).
    let first = args.shading.sweep(&base)[0];
    let exact_params = ShadeParams {
        eta_shadow: first.params.eta_shadow,
        eta_indirect: first.params.eta_indirect,
        ..ShadeParams::default()
    };
    let setup = Setup {
        gpu: &gpu,
        size: args.size,
        exact_params,
        variants,
        sky: sky.clone(),
        cache: &args.cache,
        spp: args.spp,
        truth_spp: args.truth_spp,
    };
    let scenes: Vec<SceneReport> =
        randoms.iter().map(|r| measure(&setup, r)).collect::<anyhow::Result<_>>()?;
    let (ideal_ground, ideal_objects) = AccuracyReport::ideal_stats(&scenes);
    let (exact_products_ground, exact_products_image_lighting_ground) =
        AccuracyReport::exact_products_stats(&scenes);
    let report = AccuracyReport {
        adapter: proxygi_passes::gpu::describe(&gpu.info),
        size: args.size,
        spp: args.spp,
        truth_spp: args.truth_spp,
        reference_seeds: SEEDS,
        ideal_directions: DIRECTIONS,
        eta_shadow: first.params.eta_shadow,
        eta_indirect: first.params.eta_indirect,
        accumulation: first.accumulation,
        sky: sky.display().to_string(),
        summary: report::summarize(&scenes),
        scenes,
        ideal_ground,
        ideal_objects,
        exact_products_ground,
        exact_products_image_lighting_ground,
        wall_seconds: start.elapsed().as_secs_f64(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.table());
    }
    Ok(())
}
