//! Line plots (plotters, bitmap backend) for the figures.
//!
//! Text needs no system font: plotters' `ab_glyph` renderer draws with egui's embedded
//! Ubuntu Light (`epaint_default_fonts`, already a dependency of the inspector), registered
//! once under the family name [`FONT`].

use std::path::Path;
use std::sync::Once;

use image::RgbImage;
use plotters::prelude::*;

use super::images::write_png;

/// The family the embedded font is registered as.
pub const FONT: &str = "sans-serif";

static REGISTER: Once = Once::new();

/// Registers the embedded font with plotters (idempotent). Called by [`line_plot`] and by
/// [`super::images::write_sheet`] through [`ensure_font`].
pub fn ensure_font() {
    REGISTER.call_once(|| {
        // The font is a valid TTF embedded at compile time; a failure would leave plots
        // without text, which the figure test would not notice, so say it loudly.
        if plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
            .is_err()
        {
            eprintln!("warning: the embedded plot font could not be registered");
        }
    });
}

/// One curve of a plot.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub colour: RGBColor,
    /// Dashed (fits, models) instead of solid (measurements).
    pub dashed: bool,
}

/// Axis scaling of a plot's y axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YScale {
    Linear,
    Log,
}

/// What a plot shows.
pub struct Plot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub y_scale: YScale,
    pub series: Vec<Series>,
}

/// The colours of a figure's curves, in order.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

fn bounds(series: &[Series], y_scale: YScale) -> ((f64, f64), (f64, f64)) {
    let points =
        || series.iter().flat_map(|s| s.points.iter()).filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in points() {
        if y_scale == YScale::Log && y <= 0.0 {
            continue;
        }
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    // No finite point (the bounds stay infinite) or a single value: a default range.
    if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) {
        (x0, x1) = (0.0, 1.0);
    }
    if y0.partial_cmp(&y1) != Some(std::cmp::Ordering::Less) {
        (y0, y1) = if y0.is_finite() { (y0 - 1.0, y0 + 1.0) } else { (0.0, 1.0) };
    }
    match y_scale {
        YScale::Linear => {
            let pad = 0.05 * (y1 - y0);
            ((x0, x1), (y0 - pad, y1 + pad))
        }
        YScale::Log => ((x0, x1), (y0 / 1.5, y1 * 1.5)),
    }
}

/// 1, 2 and 5 times the powers of ten within `[lo, hi]` (`0 < lo < hi`).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi {
        ticks.extend([1.0, 2.0, 5.0].map(|m| m * decade).into_iter().filter(|t| (lo..=hi).contains(t)));
        decade *= 10.0;
    }
    ticks
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    plot: &Plot<'_>,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("plotting {}: {e:?}", plot.title);
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, y1)) = bounds(&plot.series, plot.y_scale);
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(plot.title, (FONT, 20).into_font())
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70);
    macro_rules! finish {
        ($chart:expr) => {{
            let mut chart = $chart;
            let log = plot.y_scale == YScale::Log;
            let y_format =
                |v: &f64| if log { format!("{v:.1e}") } else { format!("{}", (v * 1e3).round() / 1e3) };
            chart
                .configure_mesh()
                .y_label_formatter(&y_format)
                .x_desc(plot.x_label)
                .y_desc(plot.y_label)
                .label_style((FONT, 14).into_font())
                .axis_desc_style((FONT, 15).into_font())
                .draw()
                .map_err(err)?;
            for s in &plot.series {
                let points: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| {
                        x.is_finite() && y.is_finite() && (plot.y_scale == YScale::Linear || *y > 0.0)
                    })
                    .collect();
                let colour = s.colour;
                let style = ShapeStyle::from(&colour).stroke_width(2);
                if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(points, 8, 5, style))
                        .map_err(err)?
                        .label(s.label.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                        });
                } else {
                    chart
                        .draw_series(LineSeries::new(points, style))
                        .map_err(err)?
                        .label(s.label.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                        });
                }
            }
            chart
                .configure_series_labels()
                .label_font((FONT, 14).into_font())
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(err)?;
        }};
    }
    match plot.y_scale {
        YScale::Linear => finish!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?),
        // Explicit ticks: plotters labels a log axis only at powers of ten, which leaves a
        // range within one decade (most error plots here) unlabelled.
        YScale::Log => finish!(builder
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)))
            .map_err(err)?),
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Renders `plots` side by side, each `width x height`, into one PNG at `path`.
///
/// # Errors
/// Drawing or writing fails.
pub fn write_plots(path: &Path, plots: &[Plot<'_>], width: u32, height: u32) -> anyhow::Result<()> {
    ensure_font();
    let total = width * plots.len().max(1) as u32;
    let mut buffer = vec![255u8; (total * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (total, height)).into_drawing_area();
        let areas = root.split_evenly((1, plots.len().max(1)));
        for (area, plot) in areas.iter().zip(plots) {
            draw(area, plot)?;
        }
        root.present().map_err(|e| anyhow::anyhow!("plotting: {e:?}"))?;
    }
    let image = RgbImage::from_raw(total, height, buffer)
        .ok_or_else(|| anyhow::anyhow!("plot buffer has the wrong size"))?;
    write_png(path, &image)
}

/// One plot in a PNG.
///
/// # Errors
/// As [`write_plots`].
pub fn line_plot(path: &Path, plot: &Plot<'_>, width: u32, height: u32) -> anyhow::Result<()> {
    write_plots(path, std::slice::from_ref(plot), width, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_label_every_decade_at_1_2_5() {
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x / y - 1.0).abs() < 1e-12)
        };
        assert!(close(&log_ticks(0.0025, 0.033), &[0.005, 0.01, 0.02]), "{:?}", log_ticks(0.0025, 0.033));
        assert!(close(
            &log_ticks(1e-6, 1.0),
            &[
                1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2,
                0.1, 0.2, 0.5, 1.0
            ]
        ));
        assert!(log_ticks(3.0, 4.0).is_empty());
    }
}
