//! `proxygi bench`'s arguments: the sizes and repetitions, and the render settings every
//! run starts from (each sweep then sets what it measures).

use clap::Args;
use proxygi_passes::shading_args::ShadingArgs;

/// `proxygi bench`'s arguments.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Small sizes and few frames (for tests).
    #[arg(long)]
    pub quick: bool,
    /// Display width of the receiver-ratio, proxy-count, eta and vertex-baseline runs
    /// (default 1024, 256 with --quick).
    #[arg(long)]
    pub width: Option<u32>,
    /// Display height (default 1024, 256 with --quick).
    #[arg(long)]
    pub height: Option<u32>,
    /// Untimed frames before each run (default 3, 1 with --quick).
    #[arg(long)]
    pub warmup: Option<u32>,
    /// Timed frames per run (default 10, 2 with --quick).
    #[arg(long)]
    pub reps: Option<u32>,
    /// The settings every run starts from; "defaults" in the report are these.
    #[command(flatten)]
    pub shading: ShadingArgs,
}
