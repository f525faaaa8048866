//! `proxygi figures`: regenerates the paper's evaluation (Fig. 4-9 and the shadow-accuracy
//! split) as PNGs plus `report.md` with the measured numbers (see `proxygi_eval::figures`).

use std::time::Instant;

use crate::cli::FiguresArgs;
use proxygi_eval::figures::{self, Options};

pub fn run(args: &FiguresArgs) -> anyhow::Result<()> {
    let options = if args.quick { Options::quick() } else { Options::full() };
    let start = Instant::now();
    let summary = figures::run(&args.out, &options)?;
    let non_finite: Vec<&str> =
        summary.values.iter().filter(|(_, v)| !v.is_finite()).map(|(n, _)| n.as_str()).collect();
    eprintln!(
        "wrote {} and {} images in {:.1} s ({} measured values)",
        summary.report.display(),
        summary.images.len(),
        start.elapsed().as_secs_f64(),
        summary.values.len()
    );
    anyhow::ensure!(non_finite.is_empty(), "non-finite measurements: {}", non_finite.join(", "));
    Ok(())
}
