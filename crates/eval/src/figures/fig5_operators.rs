//! PG07 Fig. 5: the indirect operators compared.
//!
//! * Top left of the figure: the relative Frobenius error of the point-sampled (eq. 13) and
//!   averaged (eq. 14-15, exact `D`) operators against the exact one (eq. 16-17) as a function
//!   of `sin(theta)` (`proxygi_core::indirect::operator_error_frobenius`: the operators as
//!   maps of the incident radiance, so the norm averages over all order-3 lighting).
//! * Bottom row: one lighting (the sunny sky), indirect light only, on a ground plane with
//!   four sphere proxies: GPU frames with `--indirect point / averaged / exact`, shaded at full
//!   resolution (no upsampling, so only the operator differs), and the relative squared error
//!   over the ground-plane pixels against the exact operator's frame.

use std::path::Path;

use glam::Vec3;
use proxygi_core::indirect::operator_error_frobenius;
use proxygi_core::{IndirectOperator, ShadeParams};
use proxygi_passes::accumulate::Upsample;
use proxygi_passes::renderer::RenderSettings;

use super::frames::render_frame;
use super::images::{auto_exposure, difference, heat_map, tone_map, write_sheet, Panel, PAPER_GREY};
use super::metrics::{on_plane, ErrorSums};
use super::plot::{line_plot, Plot, Series, YScale, PALETTE};
use super::report::Report;
use super::{scenes, Context, Options};

/// Writes `fig5_operator_error.png`, `fig5_ground.png` and the section of the report.
///
/// # Errors
/// Rendering or writing fails.
pub fn run(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    let samples = 100;
    let a: Vec<f64> = (1..=samples).map(|i| i as f64 / samples as f64).collect();
    let errors: Vec<(f64, f64, f64)> = a
        .iter()
        .map(|&x| {
            let (p, v) = operator_error_frobenius(x);
            (x, p, v)
        })
        .collect();
    line_plot(
        &out.join("fig5_operator_error.png"),
        &Plot {
            title: "operator error vs exact (Frobenius, PG07 Fig. 5)",
            x_label: "sin(theta)",
            y_label: "relative error",
            y_scale: YScale::Linear,
            series: vec![
                Series {
                    label: "point-sampled (eq. 13)".into(),
                    points: errors.iter().map(|e| (e.0, e.1)).collect(),
                    colour: PALETTE[1],
                    dashed: false,
                },
                Series {
                    label: "averaged (eq. 15)".into(),
                    points: errors.iter().map(|e| (e.0, e.2)).collect(),
                    colour: PALETTE[0],
                    dashed: false,
                },
            ],
        },
        720,
        480,
    )?;

    let scene = scenes::operator_scene()?;
    let size = options.image_size;
    let frame = |indirect| {
        let settings = RenderSettings {
            width: size,
            height: size,
            receiver_scale: 1,
            upsample: Upsample::Full,
            params: ShadeParams { indirect, ..ShadeParams::paper() },
            ..RenderSettings::uniform()
        };
        render_frame(&ctx.gpu, &scene, scene.time, &settings)
    };
    let exact = frame(IndirectOperator::Exact)?;
    let point = frame(IndirectOperator::Point)?;
    let averaged = frame(IndirectOperator::Averaged)?;
    let ground = on_plane(&exact.layers, Vec3::ZERO, Vec3::Y);
    let point_error = ErrorSums::of(&point.layers.indirect, &exact.layers.indirect, &ground);
    let averaged_error = ErrorSums::of(&averaged.layers.indirect, &exact.layers.indirect, &ground);

    let exposure = auto_exposure(&exact.layers.indirect, &ground, 0.99);
    let picture = |f: &super::frames::RenderedFrame| {
        tone_map(&f.layers.indirect, size, size, exposure, Some(&ground), PAPER_GREY)
    };
    let full_scale = 0.8 / exposure * 0.25;
    let error_map = |f: &super::frames::RenderedFrame| {
        heat_map(
            &difference(&f.layers.indirect, &exact.layers.indirect),
            size,
            size,
            full_scale,
            Some(&ground),
        )
    };
    write_sheet(
        &out.join("fig5_ground.png"),
        &[
            vec![
                Panel::new(picture(&point), "point-sampled"),
                Panel::new(picture(&averaged), "averaged"),
                Panel::new(picture(&exact), "exact"),
            ],
            vec![
                Panel::new(error_map(&point), "|point - exact|"),
                Panel::new(error_map(&averaged), "|averaged - exact|"),
            ],
        ],
    )?;

    report.section("Fig. 5: indirect operators");
    report.paragraph(
        "Operator error: relative Frobenius norm of (operator - exact) acting on the incident radiance, i.e. \
         averaged over all order-3 lighting (`proxygi_core::indirect::operator_error_frobenius`).",
    );
    let rows: Vec<Vec<String>> = [0.1, 0.3, 0.5, 0.7, 0.9]
        .iter()
        .map(|&s| {
            let (p, v) = operator_error_frobenius(s);
            vec![
                format!("{s}"),
                report.value(&format!("fig5.frobenius_point_{s}"), p),
                report.value(&format!("fig5.frobenius_averaged_{s}"), v),
            ]
        })
        .collect();
    report.table(&["sin(theta)", "point-sampled", "averaged"], &rows);
    report.image("Fig. 5 operator error", "fig5_operator_error.png");
    report.paragraph(&format!(
        "Image comparison: sunny sky, ground plane with four sphere proxies, indirect light only, GPU at {size}x{size} \
         shaded at full resolution (`Upsample::Full`); relative squared error over the {} ground-plane pixels against \
         the exact operator's frame. Error maps: |difference|, full scale = 1/4 of the exact image's 99th-percentile \
         luminance.",
        ground.iter().filter(|m| **m).count()
    ));
    let rows = vec![
        vec![
            "point-sampled".to_owned(),
            report.value_percent("fig5.ground_rse_point", point_error.relative_squared_error()),
        ],
        vec![
            "averaged".to_owned(),
            report.value_percent("fig5.ground_rse_averaged", averaged_error.relative_squared_error()),
        ],
    ];
    report.table(&["operator", "relative squared error vs exact (ground)"], &rows);
    report.image("Fig. 5 ground", "fig5_ground.png");
    Ok(())
}
