//! Command-line arguments (clap). Each subcommand's work lives in `commands::<name>`.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use proxygi_core::bounce::Bounce;
use proxygi_core::indirect::Normalization;
use proxygi_core::lit_cosine::TransferModel;
use proxygi_core::sun::SunModel;
use proxygi_core::{IndirectOperator, RuleSet, ShadeParams};
use proxygi_passes::settings::{
    Accumulation, CoarseReceivers, Fallback, RenderSettings, Upsample, MIN_RECEIVER_SCALE,
};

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
    Render(RenderArgs),
    /// Monte Carlo reference on the CPU, in the EXR layout of `render`.
    Reference(ReferenceArgs),
    /// GPU time per pass and per frame against the receiver ratio, proxies, eta and size.
    Bench(BenchArgs),
    /// Regenerate the paper's evaluation (Fig. 4-9) as PNGs plus report.md.
    Figures(FiguresArgs),
    /// Error against the Monte Carlo truth and the order-4 ideal on random scenes.
    Accuracy(Box<AccuracyArgs>),
    /// Compare two PNG images with FLIP; fails above a mean-error tolerance.
    Compare(CompareArgs),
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

/// The indirect operator, as named on the command line (`proxygi_core` has no clap).
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum IndirectArg {
    Averaged,
    Point,
    Exact,
    Off,
}

impl From<IndirectOperator> for IndirectArg {
    fn from(op: IndirectOperator) -> Self {
        match op {
            IndirectOperator::Averaged => Self::Averaged,
            IndirectOperator::Point => Self::Point,
            IndirectOperator::Exact => Self::Exact,
            IndirectOperator::Off => Self::Off,
        }
    }
}

impl From<IndirectArg> for IndirectOperator {
    fn from(a: IndirectArg) -> Self {
        match a {
            IndirectArg::Averaged => IndirectOperator::Averaged,
            IndirectArg::Point => IndirectOperator::Point,
            IndirectArg::Exact => IndirectOperator::Exact,
            IndirectArg::Off => IndirectOperator::Off,
        }
    }
}

/// The replacement rules, as named on the command line (`proxygi_core` has no clap).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RulesArg {
    /// No rules.
    Off,
    /// SHEXP's rules at every receiver (PG07).
    Paper,
    /// The paper's rules only on a proxy's own object and inside it (docs/method.md section 4).
    ReceiverAware,
}

impl From<RuleSet> for RulesArg {
    fn from(rules: RuleSet) -> Self {
        match rules {
            RuleSet::Off => Self::Off,
            RuleSet::Paper => Self::Paper,
            RuleSet::ReceiverAware => Self::ReceiverAware,
        }
    }
}

impl From<RulesArg> for RuleSet {
    fn from(a: RulesArg) -> Self {
        match a {
            RulesArg::Off => RuleSet::Off,
            RulesArg::Paper => RuleSet::Paper,
            RulesArg::ReceiverAware => RuleSet::ReceiverAware,
        }
    }
}

/// The overlap normalization of the indirect light, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NormalizationArg {
    /// PG07 eq. 12: solid angles.
    SolidAngle,
    /// Projected (cosine-weighted) solid angles (docs/method.md section 6.5).
    Projected,
}

impl From<Normalization> for NormalizationArg {
    fn from(n: Normalization) -> Self {
        match n {
            Normalization::SolidAngle => Self::SolidAngle,
            Normalization::Projected => Self::Projected,
        }
    }
}

impl From<NormalizationArg> for Normalization {
    fn from(a: NormalizationArg) -> Self {
        match a {
            NormalizationArg::SolidAngle => Normalization::SolidAngle,
            NormalizationArg::Projected => Normalization::Projected,
        }
    }
}

/// What the proxies re-radiate, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BounceArg {
    /// PG07 section 5: the unshadowed environment.
    Unshadowed,
    /// The environment shadowed by the other proxies and the ground (docs/method.md 6.6).
    Shadowed,
}

impl From<Bounce> for BounceArg {
    fn from(b: Bounce) -> Self {
        match b {
            Bounce::Unshadowed => Self::Unshadowed,
            Bounce::Shadowed => Self::Shadowed,
        }
    }
}

impl From<BounceArg> for Bounce {
    fn from(a: BounceArg) -> Self {
        match a {
            BounceArg::Unshadowed => Bounce::Unshadowed,
            BounceArg::Shadowed => Bounce::Shadowed,
        }
    }
}

/// How the direct term lights with the sun, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SunArg {
    /// PG07: the sun stays in the order-4 SH lighting.
    Sh,
    /// Split off the environment image as a directional light (docs/method.md 5.1).
    Directional,
}

impl From<SunModel> for SunArg {
    fn from(s: SunModel) -> Self {
        match s {
            SunModel::Sh => Self::Sh,
            SunModel::Directional => Self::Directional,
        }
    }
}

impl From<SunArg> for SunModel {
    fn from(a: SunArg) -> Self {
        match a {
            SunArg::Sh => SunModel::Sh,
            SunArg::Directional => SunModel::Directional,
        }
    }
}

/// How the direct term's lighting transfer is made, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TransferArg {
    /// PG07 eq. 10: the order-4 product of the clamped cosine and the lighting.
    Product,
    /// The order-4 projection of the lit cosine itself, from the image (docs/method.md 5.2).
    Exact,
}

impl From<TransferModel> for TransferArg {
    fn from(t: TransferModel) -> Self {
        match t {
            TransferModel::Product => Self::Product,
            TransferModel::Exact => Self::Exact,
        }
    }
}

impl From<TransferArg> for TransferModel {
    fn from(a: TransferArg) -> Self {
        match a {
            TransferArg::Product => TransferModel::Product,
            TransferArg::Exact => TransferModel::Exact,
        }
    }
}

/// `proxygi render`'s arguments. Every pass parameter defaults to [`RenderSettings`]'s
/// and [`ShadeParams`]'s `Default`; only the display size and the receiver scale are the
/// command's own choice.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    #[arg(long, default_value_t = 1024)]
    pub height: u32,
    /// Receiver buffer = display / scale per axis (any integer >= 1).
    #[arg(long, default_value_t = 4, value_parser = receiver_scale_parser())]
    pub receiver_scale: u32,
    /// Scene time in seconds (default: the scene file's time).
    #[arg(long, allow_negative_numbers = true)]
    pub time: Option<f32>,
    /// Expansion factor of the shadow spheres of influence (>= 1, PG07 section 4.1).
    #[arg(long, allow_negative_numbers = true, default_value_t = ShadeParams::default().eta_shadow)]
    pub eta_shadow: f32,
    /// Expansion factor of the indirect spheres of influence (>= 1).
    #[arg(long, allow_negative_numbers = true, default_value_t = ShadeParams::default().eta_indirect)]
    pub eta_indirect: f32,
    #[arg(long, value_enum, default_value_t = IndirectArg::from(ShadeParams::default().indirect))]
    pub indirect: IndirectArg,
    /// The self-shadowing replacement rules.
    #[arg(long, value_enum, default_value_t = RulesArg::from(ShadeParams::default().rules))]
    pub rules: RulesArg,
    /// The overlap normalization of the indirect light.
    #[arg(long, value_enum, default_value_t = NormalizationArg::from(ShadeParams::default().normalization))]
    pub normalization: NormalizationArg,
    /// What the proxies re-radiate.
    #[arg(long, value_enum, default_value_t = BounceArg::from(ShadeParams::default().bounce))]
    pub bounce: BounceArg,
    /// How the direct term lights with the environment's sun.
    #[arg(long, value_enum, default_value_t = SunArg::from(ShadeParams::default().sun))]
    pub sun: SunArg,
    /// How the direct term's lighting transfer is made.
    #[arg(long, value_enum, default_value_t = TransferArg::from(ShadeParams::default().transfer))]
    pub transfer: TransferArg,
    /// How proxies are accumulated into the receiver buffer.
    #[arg(long, value_enum, default_value_t = RenderSettings::default().accumulation)]
    pub accumulation: Accumulation,
    /// Where the receiver buffer's receivers come from: reduced from the display G-buffer or
    /// rasterized a second time (PG07).
    #[arg(long, value_enum, default_value_t = RenderSettings::default().coarse_receivers)]
    pub coarse_receivers: CoarseReceivers,
    /// How the receiver buffer reaches display resolution.
    #[arg(long, value_enum, default_value_t = RenderSettings::default().upsample)]
    pub upsample: Upsample,
    /// What display pixels without a matching receiver sample get.
    #[arg(long, value_enum, default_value_t = RenderSettings::default().fallback)]
    pub fallback: Fallback,
    /// HYB squarings (see `proxygi sh-report`).
    #[arg(long, default_value_t = ShadeParams::default().exp_squarings)]
    pub exp_squarings: u32,
    /// Exposure in stops.
    #[arg(long, allow_negative_numbers = true, default_value_t = RenderSettings::default().exposure)]
    pub exposure: f32,
    /// Output: .exr (all layers, linear) or .png (tone-mapped beauty).
    #[arg(long)]
    pub out: PathBuf,
}

/// The receiver scale's parser: the validator's lower bound, checked while parsing so the
/// error names the flag.
fn receiver_scale_parser() -> clap::builder::RangedI64ValueParser<u32> {
    clap::value_parser!(u32).range(i64::from(MIN_RECEIVER_SCALE)..)
}

impl RenderArgs {
    /// The defaults of `proxygi render`, writing to `out`.
    #[must_use]
    pub fn headless_default(out: PathBuf) -> Self {
        let settings = RenderSettings::default();
        let params = settings.params;
        Self {
            width: 1024,
            height: 1024,
            receiver_scale: 4,
            time: None,
            eta_shadow: params.eta_shadow,
            eta_indirect: params.eta_indirect,
            indirect: params.indirect.into(),
            rules: params.rules.into(),
            normalization: params.normalization.into(),
            bounce: params.bounce.into(),
            sun: params.sun.into(),
            transfer: params.transfer.into(),
            accumulation: settings.accumulation,
            coarse_receivers: settings.coarse_receivers,
            upsample: settings.upsample,
            fallback: settings.fallback,
            exp_squarings: params.exp_squarings,
            exposure: settings.exposure,
            out,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum GeometryArg {
    /// Shadow and indirect rays hit the scene's real geometry.
    Real,
    /// Shadow and indirect rays hit the sphere proxies only (separates proxy error from SH error).
    Proxies,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum LightingArg {
    /// The environment's order-4 SH radiance (what the GPU sees).
    Sh,
    /// The full-resolution environment image.
    Image,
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
    #[arg(long, value_enum, default_value_t = GeometryArg::Real)]
    pub geometry: GeometryArg,
    #[arg(long, value_enum, default_value_t = LightingArg::Sh)]
    pub lighting: LightingArg,
    /// What the occluders re-radiate: the unshadowed environment (PG07) or the environment
    /// shadowed by the occluders and the scene's planes, traced at every hit.
    #[arg(long, value_enum, default_value_t = BounceArg::Unshadowed)]
    pub bounce: BounceArg,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output EXR (the layout of `proxygi render`).
    #[arg(long)]
    pub out: PathBuf,
}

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

/// `proxygi accuracy`'s arguments. The technique's parameters default to
/// [`ShadeParams`]'s and [`RenderSettings`]'s `Default`, the receiver scale to `render`'s.
#[derive(Debug, Args)]
pub struct AccuracyArgs {
    /// Print one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seeds of the random sphere scenes (comma-separated; empty for none).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [1, 2, 3, 4, 5, 6])]
    pub seeds: Vec<u64>,
    /// Seeds of the random mannequin scenes (comma-separated; empty for none).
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
    /// The receiver scale compared beside full resolution (1: full resolution only).
    #[arg(long, default_value_t = 4, value_parser = receiver_scale_parser())]
    pub receiver_scale: u32,
    /// Expansion factor of the shadow spheres of influence (>= 1, PG07 section 4.1).
    #[arg(long, allow_negative_numbers = true, default_value_t = ShadeParams::default().eta_shadow)]
    pub eta_shadow: f32,
    /// Expansion factor of the indirect spheres of influence (>= 1).
    #[arg(long, allow_negative_numbers = true, default_value_t = ShadeParams::default().eta_indirect)]
    pub eta_indirect: f32,
    /// Indirect operators to compare (comma-separated).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [IndirectArg::from(ShadeParams::default().indirect)])]
    pub indirect: Vec<IndirectArg>,
    /// Self-shadowing rule sets to compare (comma-separated).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [RulesArg::from(ShadeParams::default().rules)])]
    pub rules: Vec<RulesArg>,
    /// Overlap normalizations of the indirect light to compare, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [NormalizationArg::from(ShadeParams::default().normalization)])]
    pub normalization: Vec<NormalizationArg>,
    /// What the proxies re-radiate, comma-separated; each is compared with a reference of
    /// the same model (`reference --bounce`).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [BounceArg::from(ShadeParams::default().bounce)])]
    pub bounce: Vec<BounceArg>,
    /// How the direct term lights with the sun, comma-separated: in the order-4 SH (PG07)
    /// or split off as a directional light.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [SunArg::from(ShadeParams::default().sun)])]
    pub sun: Vec<SunArg>,
    /// How the direct term's lighting transfer is made, comma-separated: PG07's product or
    /// the exact projection of the lit cosine.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [TransferArg::from(ShadeParams::default().transfer)])]
    pub transfer: Vec<TransferArg>,
    /// How proxies are accumulated into the receiver buffer.
    #[arg(long, value_enum, default_value_t = RenderSettings::default().accumulation)]
    pub accumulation: Accumulation,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The headless fallback of the inspector renders with exactly `proxygi render`'s
    /// defaults (the two lists of defaults are kept in sync by this test).
    #[test]
    fn headless_defaults_equal_render_defaults() {
        let cli = Cli::try_parse_from(["proxygi", "render", "--out", "x.png"]).unwrap();
        let Some(Command::Render(parsed)) = cli.command else { panic!("not a render command") };
        let fallback = RenderArgs::headless_default(PathBuf::from("x.png"));
        assert_eq!(format!("{parsed:?}"), format!("{fallback:?}"));
    }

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
        parsed
    }

    #[test]
    fn negative_numbers_are_values() {
        let parsed = render_args(&["--time", "-5", "--exposure", "-1.5", "--eta-shadow", "-2"]);
        assert_eq!((parsed.time, parsed.exposure, parsed.eta_shadow), (Some(-5.0), -1.5, -2.0));
        let cli = Cli::try_parse_from(["proxygi", "reference", "--time", "-0.25", "--out", "r.exr"]).unwrap();
        let Some(Command::Reference(reference)) = cli.command else { panic!("not a reference command") };
        assert_eq!(reference.time, Some(-0.25));
    }

    #[test]
    fn pass_choices_parse_into_the_passes_types() {
        let parsed =
            render_args(&["--accumulation", "tiled", "--upsample", "full", "--fallback", "interpolate"]);
        assert_eq!(
            (parsed.accumulation, parsed.upsample, parsed.fallback),
            (Accumulation::Tiled, Upsample::Full, Fallback::InterpolateShaded)
        );
        let defaults = render_args(&[]);
        let settings = RenderSettings::default();
        assert_eq!(
            (defaults.accumulation, defaults.upsample, defaults.fallback),
            (settings.accumulation, settings.upsample, settings.fallback)
        );
        assert_eq!(
            (defaults.eta_shadow, defaults.eta_indirect, defaults.exp_squarings),
            (settings.params.eta_shadow, settings.params.eta_indirect, settings.params.exp_squarings)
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
        assert_eq!(a.rules, [RulesArg::Paper, RulesArg::Off]);
        assert_eq!(a.seeds, [7, 8]);
        assert!(a.mannequin_seeds.is_empty());
        assert_eq!(a.indirect.len(), 2);
        let defaults = Cli::try_parse_from(["proxygi", "accuracy"]).unwrap();
        let Some(Command::Accuracy(d)) = defaults.command else { panic!("not an accuracy command") };
        assert_eq!(
            (d.size, d.receiver_scale, d.rules.as_slice()),
            (128, 4, &[RulesArg::from(ShadeParams::default().rules)][..])
        );
        assert_eq!(d.eta_shadow, ShadeParams::default().eta_shadow);
    }
}
