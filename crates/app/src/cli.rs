//! Command-line arguments (clap). Each subcommand's work lives in `commands::<name>`; the
//! render settings are `proxygi_passes::shading_args::ShadingArgs`, the evaluation's
//! arguments are `proxygi_eval`'s, so no setting is restated here.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use proxygi_core::bounce::Bounce;
use proxygi_eval::accuracy::AccuracyArgs;
use proxygi_eval::bench::BenchArgs;
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::shading_args::{receiver_scale_parser, ShadingArgs};
use proxygi_scene::reference::{Bounces, GeometryMode, LightingMode};

/// Real-time soft global illumination from sphere proxies (Sloan et al., PG 2007).
///
/// Without a subcommand, opens the inspector on the embedded default scene; on a machine
/// without a display it renders the default scene headless instead.
#[derive(Debug, Parser)]
#[command(name = "proxygi", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Scene file (.json) or model (.glb, .gltf, .obj); default: the embedded default scene.
    #[arg(long, global = true)]
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub inspect: InspectArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the precomputed tables the GPU samples and the derived constants.
    Tables(TablesArgs),
    /// Accuracy of the SH exponential methods against the reference exp*.
    ShReport(ShReportArgs),
    /// Render a frame headless on the GPU to EXR (all layers) or PNG (tone-mapped).
    Render(Box<RenderArgs>),
    /// Monte Carlo reference on the CPU, in the EXR layout of `render`.
    Reference(ReferenceArgs),
    /// GPU time per pass and per frame against the receiver ratio, proxies, eta and size.
    Bench(Box<BenchArgs>),
    /// Regenerate the paper's evaluation (Fig. 4-9) as PNGs plus report.md.
    Figures(FiguresArgs),
    /// Error against the Monte Carlo truth and the order-4 ideal on random scenes; each
    /// render setting may list several values to compare (`--rules paper,off`).
    Accuracy(Box<AccuracyArgs>),
    /// Compare two PNG images with FLIP; fails above a mean-error tolerance.
    Compare(CompareArgs),
    /// Write the scene for another renderer (Mitsuba 3), the geometry posed as the
    /// reference traces it.
    Export(ExportArgs),
}

/// Options of the inspector (no subcommand).
#[derive(Debug, Args, Clone)]
pub struct InspectArgs {
    /// Save a PNG of the whole window after `--quit-after-frames` frames, then exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Close the window after this many frames.
    #[arg(long)]
    pub quit_after_frames: Option<u32>,
    /// With `--quit-after-frames`: write what the inspector's frames cost against headless
    /// frames of the same settings, interleaved in the same run, to this JSON file.
    #[arg(long, requires = "quit_after_frames")]
    pub frame_report: Option<PathBuf>,
    /// Where the headless fallback (no display) writes its image.
    #[arg(long, default_value = "proxygi-default.png")]
    pub headless_out: PathBuf,
}

#[derive(Debug, Args)]
pub struct TablesArgs {
    /// Print one JSON document on stdout (the only format).
    #[arg(long, required = true)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ShReportArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seed of the random blocker sets.
    #[arg(long, default_value_t = 2007)]
    pub seed: u64,
}

/// `proxygi render`'s arguments: the display size, the receiver scale and the time are the
/// command's own; every other setting is [`ShadingArgs`]'s, with `RenderSettings`' defaults.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    #[arg(long, default_value_t = 1024)]
    pub height: u32,
    /// Receiver buffer = display / scale per axis (any integer >= 1; a power of two under
    /// adaptive sampling, where it is the pyramid's coarsest level).
    #[arg(long, default_value_t = RenderSettings::default().receiver_scale, value_parser = receiver_scale_parser())]
    pub receiver_scale: u32,
    /// Scene time in seconds (default: the scene file's time).
    #[arg(long, allow_negative_numbers = true)]
    pub time: Option<f32>,
    /// An environment map (.hdr or .exr, equirect) lighting the scene instead of its own.
    #[arg(long)]
    pub environment: Option<PathBuf>,
    /// Frames to time: 1 times the frame written; more render one untimed warm-up frame,
    /// then this many, and print each pass's median and the median wall time of a frame.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frames: u32,
    #[command(flatten)]
    pub shading: ShadingArgs,
    /// Output: .exr (all layers, linear) or .png (tone-mapped beauty).
    #[arg(long)]
    pub out: PathBuf,
}

impl RenderArgs {
    /// The defaults of `proxygi render`, writing to `out`: what the command line parses
    /// with no other flag.
    ///
    /// # Panics
    /// Never: `render --out FILE` is a complete command line (the tests parse it).
    #[must_use]
    pub fn headless_default(out: PathBuf) -> Self {
        let cli = Cli::try_parse_from([
            std::ffi::OsString::from("proxygi"),
            "render".into(),
            "--out".into(),
            out.into(),
        ])
        .expect("`render --out FILE` parses");
        let Some(Command::Render(args)) = cli.command else { unreachable!("parsed as `render`") };
        *args
    }
}

#[derive(Debug, Args)]
pub struct ReferenceArgs {
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Samples per pixel for each of the direct and indirect integrals.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    #[arg(long, allow_negative_numbers = true)]
    pub time: Option<f32>,
    /// What shadow and indirect rays are traced against.
    #[arg(long, default_value_t = GeometryMode::Real)]
    pub geometry: GeometryMode,
    /// Where the environment's radiance comes from.
    #[arg(long, default_value_t = LightingMode::Sh)]
    pub lighting: LightingMode,
    /// What the occluders re-radiate: the unshadowed environment (PG07) or the environment
    /// shadowed by the occluders and the scene's planes, traced at every hit.
    #[arg(long, default_value_t = Bounce::Unshadowed)]
    pub bounce: Bounce,
    /// The most reflections a light path follows: 1 is one bounce of the `--bounce` model;
    /// more (or `all`, the physical truth) path-traces every bounce, shadowed, with the
    /// scene's albedos and Russian roulette, the ground an occluder in both geometries.
    #[arg(long, default_value_t = Bounces::ONE)]
    pub bounces: Bounces,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output EXR (the layout of `proxygi render`).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Output folder (created if missing): PNGs and report.md.
    #[arg(long)]
    pub out: PathBuf,
    /// Small sizes and sample counts (seconds, for tests).
    #[arg(long)]
    pub quick: bool,
}

/// `proxygi compare`'s arguments.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The image under test (PNG).
    pub test: PathBuf,
    /// The reference image (PNG, the same size).
    pub reference: PathBuf,
    /// Fail when the mean FLIP error exceeds this.
    #[arg(long)]
    pub max_mean_flip: f64,
    /// Write the per-pixel FLIP error here (grey PNG, white = 1).
    #[arg(long)]
    pub error_map: Option<PathBuf>,
}

/// The renderers `proxygi export` writes for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// Mitsuba 3: scene.xml (path integrator, `$max_depth`), environment.exr, meshes/*.ply.
    Mitsuba,
}

/// `proxygi export`'s arguments.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The renderer to write for.
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Output folder (created if missing; files of the same names are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Scene time the meshes are posed at, seconds (default: the scene file's time).
    #[arg(long, allow_negative_numbers = true)]
    pub time: Option<f32>,
    /// Film width, pixels.
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    /// Film height, pixels.
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Samples per pixel of the exported sampler (a default parameter, `-Dspp=N`).
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;
    use proxygi_core::{IndirectOperator, RuleSet};
    use proxygi_passes::settings::{Accumulation, Fallback, RenderSettings, Upsample};

    use super::*;

    #[test]
    fn scene_is_accepted_before_and_after_the_subcommand() {
        for args in [
            &["proxygi", "--scene", "s.json", "render", "--out", "x.exr"][..],
            &["proxygi", "render", "--scene", "s.json", "--out", "x.exr"][..],
        ] {
            let cli = Cli::try_parse_from(args).unwrap();
            assert_eq!(cli.scene.as_deref(), Some(std::path::Path::new("s.json")));
        }
    }

    fn render_args(args: &[&str]) -> RenderArgs {
        let cli = Cli::try_parse_from([&["proxygi", "render"][..], args, &["--out", "x.exr"]].concat())
            .unwrap_or_else(|e| panic!("{args:?}: {e}"));
        let Some(Command::Render(parsed)) = cli.command else { panic!("not a render command") };
        *parsed
    }

    /// `render` sets every field of the renderer's settings, which the inspector's panel
    /// edits too (its own test checks that side).
    #[test]
    fn render_has_a_flag_for_every_setting() {
        let command = Cli::command();
        let render = command.find_subcommand("render").expect("render");
        let flags: Vec<&str> = render.get_arguments().map(|a| a.get_id().as_str()).collect();
        for key in RenderSettings::field_names() {
            assert!(flags.contains(&key.as_str()), "`proxygi render` has no --{}", key.replace('_', "-"));
        }
    }

    #[test]
    fn negative_numbers_are_values() {
        let parsed = render_args(&["--time", "-5", "--exposure", "-1.5", "--eta-shadow", "-2"]);
        assert_eq!(
            (parsed.time, parsed.shading.exposure.as_slice(), parsed.shading.eta_shadow.as_slice()),
            (Some(-5.0), &[-1.5][..], &[-2.0][..])
        );
        let cli = Cli::try_parse_from(["proxygi", "reference", "--time", "-0.25", "--out", "r.exr"]).unwrap();
        let Some(Command::Reference(reference)) = cli.command else { panic!("not a reference command") };
        assert_eq!(reference.time, Some(-0.25));
    }

    #[test]
    fn pass_choices_parse_into_the_passes_types() {
        let parsed =
            render_args(&["--accumulation", "tiled", "--upsample", "full", "--fallback", "interpolate"]);
        let s = parsed.shading.single(&RenderSettings::default()).unwrap();
        assert_eq!(
            (s.accumulation, s.upsample, s.fallback),
            (Accumulation::Tiled, Upsample::Full, Fallback::InterpolateShaded)
        );
        let defaults = render_args(&[]).shading.single(&RenderSettings::default()).unwrap();
        assert_eq!(defaults, RenderSettings::default());
        let headless = RenderArgs::headless_default(PathBuf::from("x.png"));
        assert_eq!(
            (headless.width, headless.height, headless.receiver_scale),
            (1024, 1024, RenderSettings::default().receiver_scale)
        );
    }

    #[test]
    fn bad_values_are_rejected_by_name() {
        let err = Cli::try_parse_from(["proxygi", "render", "--receiver-scale", "0", "--out", "x.png"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--receiver-scale"), "{err}");
        let err = Cli::try_parse_from(["proxygi", "render", "--indirect", "bogus", "--out", "x.png"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--indirect"), "{err}");
        let err = Cli::try_parse_from(["proxygi", "render", "--accumulation", "splat", "--out", "x.png"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--accumulation") && err.contains("raster"), "{err}");
        let err = Cli::try_parse_from(["proxygi", "reference", "--geometry", "mesh", "--out", "x.exr"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--geometry") && err.contains("proxies"), "{err}");
    }

    #[test]
    fn export_parses_its_format_and_defaults() {
        let cli = Cli::try_parse_from([
            "proxygi", "--scene", "s.json", "export", "--format", "mitsuba", "--out", "d",
        ])
        .unwrap();
        let Some(Command::Export(e)) = cli.command else { panic!("not an export command") };
        assert_eq!((e.format, e.width, e.height, e.spp, e.time), (ExportFormat::Mitsuba, 256, 256, 64, None));
        let err = Cli::try_parse_from(["proxygi", "export", "--format", "pbrt", "--out", "d"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("--format") && err.contains("mitsuba"), "{err}");
    }

    #[test]
    fn accuracy_lists_parse() {
        let cli = Cli::try_parse_from([
            "proxygi",
            "accuracy",
            "--rules",
            "paper,off",
            "--indirect",
            "averaged,exact",
            "--seeds",
            "7,8",
            "--mannequin-seeds",
        ])
        .unwrap();
        let Some(Command::Accuracy(a)) = cli.command else { panic!("not an accuracy command") };
        assert_eq!(a.shading.rules, [RuleSet::Paper, RuleSet::Off]);
        assert_eq!(a.shading.indirect, [IndirectOperator::Averaged, IndirectOperator::Exact]);
        assert_eq!(a.seeds, [7, 8]);
        assert!(a.mannequin_seeds.is_empty());
        let defaults = Cli::try_parse_from(["proxygi", "accuracy"]).unwrap();
        let Some(Command::Accuracy(d)) = defaults.command else { panic!("not an accuracy command") };
        assert_eq!((d.size, d.receiver_scale), (128, 4));
        assert_eq!(d.shading.sweep(&RenderSettings::default()), [RenderSettings::default()]);
    }
}
