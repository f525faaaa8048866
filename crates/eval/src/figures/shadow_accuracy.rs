//! Shadow accuracy: the direct irradiance of sphere scenes against the Monte Carlo reference
//! (geometry = proxies, SH lighting: the reference integrates exactly what the technique
//! approximates), with the error split into its sources by a chain of CPU evaluations at the
//! reference's own pixel positions and normals:
//!
//! 1. **SH truncation**: `shade_point_exact` (exact order-4 products of each proxy's exact
//!    visibility, no log, no exponential, no tables, every proxy) against the reference.
//! 2. **Log-space accumulation**: `exp*` of the summed table log vectors (reference
//!    exponential `proxygi_core::exp::exp_reference`, every proxy, unclamped tables) against
//!    the exact products: SHEXP's log of a binary function is itself an approximation.
//! 3. **Sphere of influence**: the same with the technique's `eta` oracle and smooth clamping
//!    (PG07 section 4.1) against step 2.
//! 4. **Exponential**: HYB (`shade_point_f64`, the technique's squarings and OL table)
//!    against step 3 (the same accumulation through `exp_reference`).
//! 5. **GPU rounding**: the GPU shading every pixel (`Upsample::Full`) against step 4.
//! 6. **Sampling + upsampling**: the GPU at receiver scales 2, 4, 8 (bilateral) against the
//!    GPU at full resolution.
//!
//! Beside the chain, for scenes lit by an image: PG07's settings and the project's defaults
//! (the exact lighting transfer and the split sun, docs/method.md section 5) on the GPU against
//! a reference lit by the image itself, which the defaults shade with.
//!
//! Errors are relative RMSE over the covered pixels. The reference's own noise is estimated
//! from a second reference with another seed (`RMSE(ref1 - ref2) / sqrt 2`); for the built-in
//! `spheres` scene the ground's closed-form irradiance `E = pi L (1 - r^2 h / d^3)` measures
//! the reference directly.

use std::path::Path;

use glam::{DVec3, Vec3};
use proxygi_core::exp::exp_reference;
use proxygi_core::indirect::CLAMPED_COSINE_ZH3;
use proxygi_core::product::mul16_f64;
use proxygi_core::shader::{shade_point_exact, shade_point_f64, Lighting};
use proxygi_core::zonal::rotate_zh;
use proxygi_core::{IndirectOperator, Proxy, ShadeParams, ShadingTables, NO_OBJECT};
use proxygi_passes::accumulate::Upsample;
use proxygi_passes::renderer::RenderSettings;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::reference::GeometryMode;
use proxygi_scene::Scene;
use rayon::prelude::*;

use super::frames::render_frame;
use super::images::{auto_exposure, difference, heat_map, tone_map, write_sheet, Panel, PAPER_GREY};
use super::metrics::{covered, on_plane, ErrorSums};
use super::report::Report;
use super::{reference_of, Context, Options};

/// An `eta` large enough that every proxy of the scenes is in every sphere of influence.
const EVERY_PROXY: f32 = 1.0e4;

/// The CPU evaluations at one reference pixel (direct irradiance, RGB).
#[derive(Clone, Copy, Debug, Default)]
struct Chain {
    exact: DVec3,
    log_all: DVec3,
    log_eta: DVec3,
    hyb: DVec3,
}

/// `O . (H(N) * L)` per channel, f64.
fn direct_of(occlusion: &[f64], n: DVec3, sh: &[Vec3; 16]) -> DVec3 {
    let zh = [CLAMPED_COSINE_ZH3[0], CLAMPED_COSINE_ZH3[1], CLAMPED_COSINE_ZH3[2], 0.0];
    let h: [f64; 16] = rotate_zh(&zh, n).try_into().unwrap_or([0.0; 16]);
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let l: [f64; 16] = std::array::from_fn(|k| f64::from(sh[k][c]));
        let ltilde = mul16_f64(&h, &l);
        *o = occlusion.iter().zip(&ltilde).map(|(a, b)| a * b).sum();
    }
    DVec3::from(out)
}

fn chain_at(
    p: DVec3,
    n: DVec3,
    proxies: &[Proxy],
    lighting: &Lighting,
    tables: (&ShadingTables, &ShadingTables),
) -> Chain {
    let technique = ShadeParams { indirect: IndirectOperator::Off, ..ShadeParams::paper() };
    let every =
        ShadeParams { eta_shadow: EVERY_PROXY, eta_indirect: EVERY_PROXY, smooth_clamp: false, ..technique };
    let exact = shade_point_exact(p, n, NO_OBJECT, proxies, lighting, &every).direct;
    let all = shade_point_f64(p, n, NO_OBJECT, proxies, lighting, &every, tables.0);
    let eta = shade_point_f64(p, n, NO_OBJECT, proxies, lighting, &technique, tables.1);
    Chain {
        exact,
        log_all: direct_of(&exp_reference(&all.log_sum), n, lighting.sh()),
        log_eta: direct_of(&exp_reference(&eta.log_sum), n, lighting.sh()),
        hyb: eta.direct,
    }
}

/// One scene's error split.
struct Split {
    name: String,
    pixels: usize,
    noise: f64,
    closed_form: Option<(f64, f64)>,
    sh_truncation: f64,
    log_space: f64,
    eta: f64,
    exponential: f64,
    gpu_rounding: f64,
    sampling: Vec<(u32, f64)>,
    total_cpu: f64,
    total_gpu: Vec<(u32, f64)>,
    /// Against the image-lit reference (scenes lit by an image only): (settings, receiver
    /// scale, relative RMSE), the settings being `paper` or `defaults`.
    image_lit: Vec<(&'static str, u32, f64)>,
}

fn sums(a: &[DVec3], b: &[DVec3]) -> f64 {
    let mut e = ErrorSums::default();
    for (x, y) in a.iter().zip(b) {
        e.add_f64(*x, *y);
    }
    e.relative_rmse()
}

fn dvec(v: &[Vec3], mask: &[bool]) -> Vec<DVec3> {
    v.iter().zip(mask).filter(|(_, m)| **m).map(|(v, _)| v.as_dvec3()).collect()
}

fn measure(
    ctx: &Context,
    scene: &Scene,
    options: &Options,
    out: &Path,
    index: usize,
) -> anyhow::Result<Split> {
    let size = options.shadow_size;
    let reference = reference_of(scene, size, options.shadow_spp, GeometryMode::Proxies)?;
    let second = super::reference_seeded(scene, size, options.shadow_spp, GeometryMode::Proxies, 2)?;
    let pose = scene.pose_at(scene.time);
    let technique = ShadeParams::paper();
    let lighting = scene.lighting(&technique);
    let clamped = proxygi_tables::smooth_clamp(&ctx.tables, technique.eta_shadow, technique.eta_indirect);
    let gpu_frame = |upsample, receiver_scale| {
        let settings = RenderSettings {
            width: size,
            height: size,
            receiver_scale,
            upsample,
            params: technique,
            ..RenderSettings::uniform()
        };
        render_frame(&ctx.gpu, scene, scene.time, &settings).map(|f| f.layers)
    };
    let full = gpu_frame(Upsample::Full, 1)?;
    let scaled: Vec<(u32, FrameLayers)> = [2, 4, 8]
        .into_iter()
        .map(|k| gpu_frame(Upsample::Bilateral, k).map(|l| (k, l)))
        .collect::<anyhow::Result<_>>()?;
    let mut all: Vec<&FrameLayers> = vec![&reference, &second, &full];
    all.extend(scaled.iter().map(|(_, l)| l));
    let mask = covered(&all);

    let points: Vec<(DVec3, DVec3)> = (0..reference.pixel_count())
        .filter(|&i| mask[i])
        .map(|i| (reference.position[i].as_dvec3(), reference.normal[i].as_dvec3()))
        .collect();
    let base = &ctx.tables;
    let chains: Vec<Chain> =
        points.par_iter().map(|&(p, n)| chain_at(p, n, &pose.proxies, &lighting, (base, &clamped))).collect();
    let pick = |f: fn(&Chain) -> DVec3| chains.iter().map(f).collect::<Vec<_>>();
    let (exact, log_all, log_eta, hyb) =
        (pick(|c| c.exact), pick(|c| c.log_all), pick(|c| c.log_eta), pick(|c| c.hyb));
    let mc = dvec(&reference.direct, &mask);
    let mc2 = dvec(&second.direct, &mask);
    let gpu_full = dvec(&full.direct, &mask);

    let closed_form = (scene.name == "spheres").then(|| {
        // The scene's one sphere and constant radiance L (SH c0 / sqrt(4 pi)).
        let sphere = pose.proxies[0];
        let l = f64::from(scene.environment.sh[0].x) / (4.0 * std::f64::consts::PI).sqrt();
        let ground = on_plane(&reference, Vec3::ZERO, Vec3::Y);
        let (mut mc_err, mut exact_err) = (ErrorSums::default(), ErrorSums::default());
        for (k, i) in (0..reference.pixel_count()).filter(|&i| mask[i]).enumerate() {
            if !ground[i] {
                continue;
            }
            let p = reference.position[i].as_dvec3();
            let (h, r) = (f64::from(sphere.center.y), f64::from(sphere.radius));
            let d = (sphere.center.as_dvec3() - p).length();
            let e = std::f64::consts::PI * l * (1.0 - r * r * h / (d * d * d));
            mc_err.add_f64(mc[k], DVec3::splat(e));
            exact_err.add_f64(exact[k], DVec3::splat(e));
        }
        (mc_err.relative_rmse(), exact_err.relative_rmse())
    });

    if index == 1 {
        let n = size;
        let full_mask = &mask;
        let exposure = auto_exposure(&reference.direct, full_mask, 0.95);
        let to_vec3 = |v: &[DVec3]| -> Vec<Vec3> {
            let mut out = vec![Vec3::ZERO; reference.pixel_count()];
            for (k, i) in (0..reference.pixel_count()).filter(|&i| full_mask[i]).enumerate() {
                out[i] = v[k].as_vec3();
            }
            out
        };
        let big = |img: image::RgbImage| {
            image::imageops::resize(&img, 2 * n, 2 * n, image::imageops::FilterType::Nearest)
        };
        let show = |v: &[Vec3]| big(tone_map(v, n, n, exposure, Some(full_mask), PAPER_GREY));
        let full_scale = 0.8 / exposure * 0.1;
        let err =
            |a: &[Vec3], b: &[Vec3]| big(heat_map(&difference(a, b), n, n, full_scale, Some(full_mask)));
        let (exact_img, hyb_img, log_img) = (to_vec3(&exact), to_vec3(&hyb), to_vec3(&log_eta));
        let gpu4 = scaled.iter().find(|(k, _)| *k == 4).map_or(&full, |(_, l)| l);
        write_sheet(
            &out.join("shadow_accuracy.png"),
            &[
                vec![
                    Panel::new(show(&reference.direct), "Monte Carlo (proxies)"),
                    Panel::new(show(&exact_img), "exact SH products"),
                    Panel::new(show(&hyb_img), "HYB (CPU f64)"),
                    Panel::new(show(&gpu4.direct), "GPU, receiver scale 4"),
                ],
                vec![
                    Panel::new(err(&exact_img, &reference.direct), "|exact - MC|"),
                    Panel::new(err(&hyb_img, &log_img), "|HYB - exp*|"),
                    Panel::new(err(&gpu4.direct, &full.direct), "|GPU 4 - GPU full|"),
                    Panel::new(err(&full.direct, &reference.direct), "|GPU full - MC|"),
                ],
            ],
        )?;
    }

    let image_lit = if scene.environment.image.is_some() {
        let image_reference = super::reference_lit(
            scene,
            size,
            options.shadow_spp,
            GeometryMode::Proxies,
            1,
            proxygi_scene::reference::LightingMode::Image,
        )?;
        let truth = dvec(&image_reference.direct, &mask);
        let mut out = Vec::new();
        for (name, params) in [("paper", technique), ("defaults", ShadeParams::default())] {
            for (k, upsample) in [(1, Upsample::Full), (4, Upsample::Bilateral)] {
                let settings = RenderSettings {
                    width: size,
                    height: size,
                    receiver_scale: k,
                    upsample,
                    params,
                    ..RenderSettings::uniform()
                };
                let frame = render_frame(&ctx.gpu, scene, scene.time, &settings)?.layers;
                out.push((name, k, sums(&dvec(&frame.direct, &mask), &truth)));
            }
        }
        out
    } else {
        Vec::new()
    };

    Ok(Split {
        name: scene.name.clone(),
        pixels: points.len(),
        noise: sums(&mc, &mc2) / std::f64::consts::SQRT_2,
        closed_form,
        sh_truncation: sums(&exact, &mc),
        log_space: sums(&log_all, &exact),
        eta: sums(&log_eta, &log_all),
        exponential: sums(&hyb, &log_eta),
        gpu_rounding: sums(&gpu_full, &hyb),
        sampling: scaled.iter().map(|(k, l)| (*k, sums(&dvec(&l.direct, &mask), &gpu_full))).collect(),
        total_cpu: sums(&hyb, &mc),
        total_gpu: std::iter::once((1, sums(&gpu_full, &mc)))
            .chain(scaled.iter().map(|(k, l)| (*k, sums(&dvec(&l.direct, &mask), &mc))))
            .collect(),
        image_lit,
    })
}

/// Writes `shadow_accuracy.png` and the section of the report.
///
/// # Errors
/// The references, rendering or writing fails.
pub fn run(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    let scenes = super::scenes::shadow_scenes()?;
    let splits: Vec<Split> = scenes
        .iter()
        .enumerate()
        .map(|(i, s)| measure(ctx, s, options, out, i))
        .collect::<anyhow::Result<_>>()?;
    report.section("Shadow accuracy: direct irradiance vs the Monte Carlo reference");
    report.paragraph(&format!(
        "Sphere scenes, geometry = proxies, SH lighting, {s}^2 pixels, {spp} spp (x2 seeds for the noise estimate). Each \
         row is the relative RMSE of the direct irradiance between two consecutive steps of the chain (module docs of \
         `figures::shadow_accuracy`), so each isolates one error source; CPU steps are evaluated at the reference's \
         pixel positions and normals.",
        s = options.shadow_size,
        spp = options.shadow_spp
    ));
    let header: Vec<String> =
        std::iter::once("error source".to_owned()).chain(splits.iter().map(|s| s.name.clone())).collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut row = |report: &mut Report, label: &str, key: &str, f: &dyn Fn(&Split) -> f64| {
        let mut r = vec![label.to_owned()];
        for s in &splits {
            r.push(report.value(&format!("shadow.{}.{key}", s.name.replace(' ', "_")), f(s)));
        }
        rows.push(r);
    };
    row(report, "pixels compared", "pixels", &|s| s.pixels as f64);
    row(report, "reference noise (1 seed)", "noise", &|s| s.noise);
    row(report, "1. SH truncation: exact products vs MC", "sh_truncation", &|s| s.sh_truncation);
    row(report, "2. log-space accumulation: exp*(sum log) vs exact", "log_space", &|s| s.log_space);
    row(report, "3. eta oracle + smooth clamp", "eta", &|s| s.eta);
    row(report, "4. exponential: HYB vs exp*", "exponential", &|s| s.exponential);
    row(report, "5. GPU f32, full resolution vs HYB f64", "gpu_rounding", &|s| s.gpu_rounding);
    for k in [2, 4, 8] {
        row(
            report,
            &format!("6. sampling + upsampling, scale {k} vs full"),
            &format!("sampling_{k}"),
            &|s| s.sampling.iter().find(|(j, _)| *j == k).map_or(f64::NAN, |(_, e)| *e),
        );
    }
    row(report, "total, CPU HYB vs MC", "total_cpu", &|s| s.total_cpu);
    for k in [1, 2, 4, 8] {
        let label = if k == 1 {
            "total, GPU full resolution vs MC".to_owned()
        } else {
            format!("total, GPU scale {k} vs MC")
        };
        row(report, &label, &format!("total_gpu_{k}"), &|s| {
            s.total_gpu.iter().find(|(j, _)| *j == k).map_or(f64::NAN, |(_, e)| *e)
        });
    }
    for (name, label) in [("paper", "PG07's settings"), ("defaults", "the project's defaults")] {
        for k in [1, 4] {
            let mut r = vec![format!("{label}, GPU scale {k} vs MC, image lighting")];
            for s in &splits {
                let error = s.image_lit.iter().find(|(n, j, _)| *n == name && *j == k);
                r.push(error.map_or_else(
                    || "no image".to_owned(),
                    |(_, _, e)| {
                        report.value(&format!("shadow.{}.image_{name}_{k}", s.name.replace(' ', "_")), *e)
                    },
                ));
            }
            rows.push(r);
        }
    }
    report.table(&header, &rows);
    report.paragraph(&format!(
        "The last rows compare PG07's settings and this project's defaults (receiver-aware rules, eta {}, the far \
         field beyond it, the exact lighting transfer, the sun as a directional light and the ground hiding the sky \
         below its horizon; docs/method.md sections 4-5, 6.7 and 6.8) with a reference lit by \
         the environment image itself, which the defaults shade with, where a scene has one (the built-in `spheres` \
         is lit by SH coefficients). `proxygi accuracy` measures the same on random scenes (README, \"Accuracy\").",
        ShadeParams::default().eta_shadow
    ));
    for s in &splits {
        if let Some((mc, exact)) = s.closed_form {
            let mc = report.value("shadow.spheres.mc_vs_closed_form", mc);
            let exact = report.value("shadow.spheres.exact_vs_closed_form", exact);
            report.paragraph(&format!(
                "`{}`: against the closed-form ground irradiance pi L (1 - r^2 h / d^3), the reference's relative RMSE is \
                 {mc} and the exact SH products' is {exact} (ground pixels only).",
                s.name
            ));
        }
    }
    report.image("shadow accuracy", "shadow_accuracy.png");
    Ok(())
}
