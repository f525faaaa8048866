//! `proxygi accuracy`'s arguments: the scenes, the references, and the render settings,
//! each of whose flags takes a comma-separated list of the values to compare
//! (`ShadingArgs::sweep`).

use std::path::PathBuf;

use clap::Args;
use proxygi_passes::shading_args::{receiver_scale_parser, ShadingArgs};

/// `proxygi accuracy`'s arguments.
#[derive(Debug, Args)]
pub struct AccuracyArgs {
    /// Print one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seeds of the random sphere scenes (comma-separated; the flag alone, `--seeds`, for none).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [1, 2, 3, 4, 5, 6])]
    pub seeds: Vec<u64>,
    /// Seeds of the random mannequin scenes (comma-separated; `--mannequin-seeds` alone for none).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [1])]
    pub mannequin_seeds: Vec<u64>,
    /// Side of the square images (GPU frames and references), pixels.
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    /// Samples per pixel of each of the two references (1024: their mean's noise is about 1%
    /// of the direct irradiance at 128^2, a tenth of the order-4 ideal's error under the
    /// default sky).
    #[arg(long, default_value_t = 1024)]
    pub spp: u32,
    /// Samples per pixel of each of the two all-bounce truths (path-traced: each sample
    /// costs a few of the one-bounce references').
    #[arg(long, default_value_t = 1024)]
    pub truth_spp: u32,
    /// The receiver scale compared beside full resolution (1: full resolution only).
    #[arg(long, default_value_t = 4, value_parser = receiver_scale_parser())]
    pub receiver_scale: u32,
    /// Also compare PG07's settings (`ShadeParams::paper()`: eta 15/10, the paper's rules,
    /// eq. 12's normalization, the sun in the SH, the product transfer, the sky below the
    /// ground), first, at the same frame settings.
    #[arg(long)]
    pub paper: bool,
    /// The settings compared: every combination of the values given (comma-separated).
    #[command(flatten)]
    pub shading: ShadingArgs,
    /// The equirect sky (.hdr or .exr) every scene is lit by.
    #[arg(long, default_value = "assets/skies/sunset.exr")]
    pub sky: PathBuf,
    /// Folder of the cached references (EXR), created if missing.
    #[arg(long, default_value = "target/accuracy-cache")]
    pub cache: PathBuf,
    /// Also write each scene's file (JSON) into this folder, for `render` or the inspector.
    #[arg(long)]
    pub dump_scenes: Option<PathBuf>,
}
