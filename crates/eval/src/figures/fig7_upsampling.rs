//! PG07 Fig. 7: bilateral (eq. 11) against bilinear upsampling at 4x, 16x and 64x fewer
//! receiver samples (receiver scale 2, 4, 8), against shading every display pixel
//! (`Upsample::Full`). Metrics over the covered pixels: relative RMSE and RMSE of the
//! irradiance (linear), and mean FLIP of the final tone-mapped images (background included);
//! crops where bilinear upsampling at 64x errs most (silhouettes), FLIP maps beside them.
//! Then the coarse receivers' source: reduced from the display G-buffer (the default) against
//! rasterized at receiver-buffer resolution (PG07), with bilateral upsampling.

use std::path::Path;

use image::RgbImage;
use proxygi_core::ShadeParams;
use proxygi_passes::accumulate::{Sampling, Upsample};
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::settings::CoarseReceivers;

use super::fig6_vertex::worst_window;
use super::frames::{render_frame, RenderedFrame};
use super::images::{crop_zoom, heat_map, outline, write_sheet, Panel};
use super::metrics::{covered, flip, ErrorSums};
use super::plot::{write_plots, Plot, Series, YScale, PALETTE};
use super::report::Report;
use super::{Context, Options};

/// Receiver scales compared (4x, 16x, 64x fewer samples).
pub const SCALES: [u32; 3] = [2, 4, 8];

struct Trial {
    scale: u32,
    mode: Upsample,
    irradiance: ErrorSums,
    flip_mean: f64,
    flip_map: Vec<f32>,
    rgb: RgbImage,
}

/// Writes `fig7_upsampling.png`, `fig7_error.png` and the section of the report.
///
/// # Errors
/// Rendering or writing fails.
pub fn run(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    let scene = &ctx.default_scene;
    let size = options.image_size;
    let settings = |upsample, receiver_scale| RenderSettings {
        width: size,
        height: size,
        receiver_scale,
        upsample,
        params: ShadeParams::paper(),
        ..RenderSettings::uniform()
    };
    let full = render_frame(&ctx.gpu, scene, scene.time, &settings(Upsample::Full, 1))?;
    let rgb = |f: &RenderedFrame| {
        RgbImage::from_raw(size, size, f.rgb8.clone())
            .ok_or_else(|| anyhow::anyhow!("a frame's image has the wrong size"))
    };
    let full_rgb = rgb(&full)?;
    let mut results = Vec::new();
    for scale in SCALES {
        for mode in [Upsample::Bilateral, Upsample::Bilinear] {
            let frame = render_frame(&ctx.gpu, scene, scene.time, &settings(mode, scale))?;
            let mask = covered(&[&frame.layers, &full.layers]);
            let (flip_mean, flip_map) = flip(&frame.rgb8, &full.rgb8, size, size);
            results.push(Trial {
                scale,
                mode,
                irradiance: ErrorSums::of(&frame.layers.irradiance, &full.layers.irradiance, &mask),
                flip_mean,
                flip_map,
                rgb: rgb(&frame)?,
            });
        }
    }

    let worst = results
        .iter()
        .find(|r| r.scale == 8 && r.mode == Upsample::Bilinear)
        .map(|r| r.flip_map.clone())
        .unwrap_or_default();
    let crop = (size / 8).max(8);
    let (cx, cy) = worst_window(&worst, &vec![true; worst.len()], size, crop);
    let zoom = 3;
    let mut overview = full_rgb.clone();
    outline(&mut overview, cx, cy, crop, crop, image::Rgb([255, 40, 40]));
    let mut rows = vec![vec![
        Panel::new(
            image::imageops::resize(
                &overview,
                crop * zoom,
                crop * zoom,
                image::imageops::FilterType::Triangle,
            ),
            "full resolution (whole)",
        ),
        Panel::new(crop_zoom(&full_rgb, cx, cy, crop, crop, zoom), "full resolution (crop)"),
    ]];
    for scale in SCALES {
        let get = |mode| results.iter().find(|r| r.scale == scale && r.mode == mode);
        let (Some(bilateral), Some(bilinear)) = (get(Upsample::Bilateral), get(Upsample::Bilinear)) else {
            continue;
        };
        let samples = scale * scale;
        let flip_crop =
            |r: &Trial| crop_zoom(&heat_map(&r.flip_map, size, size, 1.0, None), cx, cy, crop, crop, zoom);
        rows.push(vec![
            Panel::new(crop_zoom(&bilateral.rgb, cx, cy, crop, crop, zoom), format!("bilateral {samples}x")),
            Panel::new(crop_zoom(&bilinear.rgb, cx, cy, crop, crop, zoom), format!("bilinear {samples}x")),
            Panel::new(flip_crop(bilateral), format!("FLIP bilateral {samples}x")),
            Panel::new(flip_crop(bilinear), format!("FLIP bilinear {samples}x")),
        ]);
    }
    write_sheet(&out.join("fig7_upsampling.png"), &rows)?;

    let curve = |mode, metric: &dyn Fn(&Trial) -> f64| -> Vec<(f64, f64)> {
        results.iter().filter(|r| r.mode == mode).map(|r| (f64::from(r.scale), metric(r))).collect()
    };
    let series = |label: &str, points, colour| Series { label: label.into(), points, colour, dashed: false };
    let plot = |title: &'static str, y_label: &'static str, metric: &dyn Fn(&Trial) -> f64| Plot {
        title,
        x_label: "receiver scale k (k^2 fewer samples)",
        y_label,
        y_scale: YScale::Log,
        series: vec![
            series("bilateral", curve(Upsample::Bilateral, metric), PALETTE[0]),
            series("bilinear", curve(Upsample::Bilinear, metric), PALETTE[1]),
        ],
    };
    let rmse = |r: &Trial| r.irradiance.relative_rmse();
    let flip_of = |r: &Trial| r.flip_mean;
    write_plots(
        &out.join("fig7_error.png"),
        &[
            plot("irradiance vs full resolution", "relative RMSE", &rmse),
            plot("final image vs full resolution", "mean FLIP", &flip_of),
        ],
        560,
        420,
    )?;

    report.section("Fig. 7: bilateral vs bilinear upsampling");
    report.paragraph(&format!(
        "Default scene, {size}^2 display, against shading every display pixel (`Upsample::Full`). Irradiance errors over \
         the pixels both frames cover; FLIP (mean, `nv-flip`, 67 pixels per degree) over the whole tone-mapped final \
         image. Crops ({crop}^2, x{zoom}) where bilinear at 64x has the largest FLIP error."
    ));
    let table: Vec<Vec<String>> = results
        .iter()
        .map(|r| {
            let mode = if r.mode == Upsample::Bilateral { "bilateral" } else { "bilinear" };
            let key = format!("fig7.{mode}_{}", r.scale);
            vec![
                format!("{}x (scale {})", r.scale * r.scale, r.scale),
                mode.to_owned(),
                report.value(&format!("{key}.rel_rmse"), r.irradiance.relative_rmse()),
                report.value(&format!("{key}.rmse"), r.irradiance.rmse()),
                report.value(&format!("{key}.flip"), r.flip_mean),
            ]
        })
        .collect();
    report.table(
        &["fewer samples", "upsampling", "irradiance rel. RMSE", "irradiance RMSE", "mean FLIP"],
        &table,
    );
    report.image("Fig. 7 crops", "fig7_upsampling.png");
    report.image("Fig. 7 errors", "fig7_error.png");

    // The coarse receivers' source, bilateral upsampling (the reduced rows repeat the
    // bilateral rows above: the reduction is the default).
    let mut rows = Vec::new();
    for scale in SCALES {
        for (source, name) in [(CoarseReceivers::Reduce, "reduce"), (CoarseReceivers::Raster, "raster")] {
            let settings =
                RenderSettings { coarse_receivers: source, ..settings(Upsample::Bilateral, scale) };
            let frame = render_frame(&ctx.gpu, scene, scene.time, &settings)?;
            let mask = covered(&[&frame.layers, &full.layers]);
            let irradiance = ErrorSums::of(&frame.layers.irradiance, &full.layers.irradiance, &mask);
            let (flip_mean, _) = flip(&frame.rgb8, &full.rgb8, size, size);
            let key = format!("fig7.coarse_{name}_{scale}");
            rows.push(vec![
                format!("{}x (scale {scale})", scale * scale),
                name.to_owned(),
                report.value(&format!("{key}.rel_rmse"), irradiance.relative_rmse()),
                report.value(&format!("{key}.flip"), flip_mean),
            ]);
        }
    }
    report.section("Fig. 7 (beyond PG07): coarse receivers reduced from the display G-buffer");
    report.paragraph(
        "Bilateral upsampling with the receiver buffer's receivers reduced from the display receivers (each texel \
         takes the display pixel nearest its cell's centre; no second rasterization of the scene) or rasterized at \
         receiver-buffer resolution as PG07 does, against shading every display pixel.",
    );
    report.table(&["fewer samples", "coarse receivers", "irradiance rel. RMSE", "mean FLIP"], &rows);
    cost_curve(ctx, out, size, report)
}

/// The refinement tolerances of the adaptive pyramid's curve, coarse to fine.
const TOLERANCES: [f32; 5] = [0.5, 0.25, 0.12, 0.06, 0.03];
/// The receiver scales of the uniform curve, and the adaptive pyramid's coarsest level.
const COST_SCALES: [u32; 5] = [1, 2, 4, 8, 16];
const ADAPTIVE_FROM: u32 = 8;

/// Fig. 7 turned into a curve (beyond PG07, docs/method.md 8.1): the irradiance error
/// against the receiver samples shaded, uniform sampling at each scale and the adaptive
/// pyramid from 1/8 at each tolerance, with the project's default shading.
fn cost_curve(ctx: &Context, out: &Path, size: u32, report: &mut Report) -> anyhow::Result<()> {
    let scene = &ctx.default_scene;
    let base = RenderSettings { width: size, height: size, ..RenderSettings::uniform() };
    let uniform = |k| RenderSettings {
        receiver_scale: k,
        upsample: if k == 1 { Upsample::Full } else { Upsample::Bilateral },
        ..base
    };
    let full = render_frame(&ctx.gpu, scene, scene.time, &uniform(1))?;
    let pixels = f64::from(size * size);
    let mut rows = Vec::new();
    let mut point = |name: String, key: String, frame: &RenderedFrame| {
        let mask = covered(&[&frame.layers, &full.layers]);
        let error = ErrorSums::of(&frame.layers.irradiance, &full.layers.irradiance, &mask).relative_rmse();
        let reduction = pixels / frame.samples_shaded as f64;
        rows.push(vec![
            name,
            report.value(&format!("{key}.samples"), frame.samples_shaded as f64),
            report.value(&format!("{key}.rel_rmse"), error),
        ]);
        (reduction.log2(), error)
    };
    // Full resolution has no error to plot on a log scale: a row only.
    point("uniform 1/1".into(), "fig7.cost.uniform_1".into(), &full);
    let mut uniform_points = Vec::new();
    for k in COST_SCALES.into_iter().filter(|&k| k > 1) {
        let frame = render_frame(&ctx.gpu, scene, scene.time, &uniform(k))?;
        uniform_points.push(point(format!("uniform 1/{k}"), format!("fig7.cost.uniform_{k}"), &frame));
    }
    let mut adaptive_points = Vec::new();
    for tolerance in TOLERANCES {
        let settings = RenderSettings {
            sampling: Sampling::Adaptive,
            refine_tolerance: tolerance,
            ..uniform(ADAPTIVE_FROM)
        };
        let frame = render_frame(&ctx.gpu, scene, scene.time, &settings)?;
        let name = format!("adaptive from 1/{ADAPTIVE_FROM}, tolerance {tolerance}");
        adaptive_points.push(point(name, format!("fig7.cost.adaptive_{tolerance}"), &frame));
    }
    let series = |label: &str, points, colour| Series { label: label.into(), points, colour, dashed: false };
    write_plots(
        &out.join("fig7_cost.png"),
        &[Plot {
            title: "irradiance error against samples shaded",
            x_label: "log2(display pixels / receiver samples shaded)",
            y_label: "relative RMSE vs full resolution",
            y_scale: YScale::Log,
            series: vec![
                series("uniform 1/2 .. 1/16", uniform_points, PALETTE[0]),
                series(&format!("adaptive from 1/{ADAPTIVE_FROM}"), adaptive_points, PALETTE[1]),
            ],
        }],
        560,
        420,
    )?;
    report.section("Fig. 7 as a curve (beyond PG07): error against samples shaded, uniform and adaptive");
    report.paragraph(&format!(
        "Default scene and shading, {size}^2 display, against shading every display pixel: uniform receiver buffers at          1/1 to 1/16, and the adaptive pyramid (docs/method.md 8.1) from 1/{ADAPTIVE_FROM} at refinement tolerances          from 0.5 down to 0.03. Samples shaded count every level's texels."
    ));
    report.table(&["sampling", "samples shaded", "irradiance rel. RMSE"], &rows);
    report.image("Fig. 7 error against cost", "fig7_cost.png");
    Ok(())
}
