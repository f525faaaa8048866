//! PG07 Fig. 4: the linear and quadratic components of `D(theta)` (PG07 eq. 14) against
//! `sin(theta)`, exact (`proxygi_core::indirect::d_exact`, the closed form) and the paper's
//! polynomial fits (`d_paper_fit_f64`), with the fits' relative squared errors
//! (`d_fit_relative_squared_error`: the mean over `sin(theta)` uniform in `(0, 1]` of
//! `((D_l - fit_l) / D_l)^2`).

use std::path::Path;

use proxygi_core::indirect::{d_exact, d_fit_relative_squared_error, d_paper_fit_f64};

use super::plot::{write_plots, Plot, Series, YScale, PALETTE};
use super::report::Report;
use super::Options;

/// PG07's stated relative squared errors of the fits of `D_1` and `D_2`, as fractions.
const PAPER_ERRORS: [f64; 2] = [0.000_001_6, 0.000_006_4];

/// Writes `fig4_d_components.png` and the section of the report.
///
/// # Errors
/// Writing the plot fails.
pub fn run(out: &Path, _options: &Options, report: &mut Report) -> anyhow::Result<()> {
    let samples = 200;
    let a: Vec<f64> = (0..=samples).map(|i| i as f64 / samples as f64).collect();
    let curve = |l: usize, exact: bool| -> Vec<(f64, f64)> {
        a.iter().map(|&x| (x, if exact { d_exact(x)[l] } else { d_paper_fit_f64(x)[l] })).collect()
    };
    let relative = |l: usize| -> Vec<(f64, f64)> {
        a.iter()
            .skip(1)
            .map(|&x| (x, ((d_paper_fit_f64(x)[l] - d_exact(x)[l]) / d_exact(x)[l]).abs()))
            .collect()
    };
    let series = |label: &str, points, colour, dashed| Series { label: label.into(), points, colour, dashed };
    let components = Plot {
        title: "D(theta) components (PG07 Fig. 4)",
        x_label: "sin(theta)",
        y_label: "coefficient",
        y_scale: YScale::Linear,
        series: vec![
            series("D1 exact", curve(1, true), PALETTE[0], false),
            series("D1 fit (PG07)", curve(1, false), PALETTE[1], true),
            series("D2 exact", curve(2, true), PALETTE[2], false),
            series("D2 fit (PG07)", curve(2, false), PALETTE[3], true),
        ],
    };
    let errors = Plot {
        title: "relative error of the fits |fit - D| / |D|",
        x_label: "sin(theta)",
        y_label: "relative error",
        y_scale: YScale::Log,
        series: vec![
            series("D1", relative(1), PALETTE[0], false),
            series("D2", relative(2), PALETTE[2], false),
        ],
    };
    write_plots(&out.join("fig4_d_components.png"), &[components, errors], 640, 460)?;

    let measured = d_fit_relative_squared_error();
    let max_abs =
        |l: usize| a.iter().map(|&x| (d_paper_fit_f64(x)[l] - d_exact(x)[l]).abs()).fold(0.0, f64::max);
    report.section("Fig. 4: D(theta), exact vs the paper's polynomial fits");
    report.paragraph(
        "`D` from its closed form (`proxygi_core::indirect::d_exact`) against PG07's fits. Relative squared \
         error = mean over sin(theta) uniform in (0, 1] of ((fit - D) / D)^2 (64-node Gauss-Legendre).",
    );
    let rows = (0..2)
        .map(|k| {
            let l = k + 1;
            vec![
                format!("D{l}"),
                report.value_percent(&format!("fig4.rse_d{l}"), measured[k]),
                super::report::percent(PAPER_ERRORS[k]),
                report.value(&format!("fig4.max_abs_d{l}"), max_abs(l)),
            ]
        })
        .collect::<Vec<_>>();
    report.table(&["component", "relative squared error (measured)", "PG07", "max |fit - D|"], &rows);
    report.image("Fig. 4", "fig4_d_components.png");
    Ok(())
}
