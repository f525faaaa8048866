//! The render settings' one list of fields, from which the front ends draw them: the
//! inspector's combo boxes through [`RenderSettings::visit_choices`], and (with the `clap`
//! feature) `ShadingArgs`, the command line's group of render settings, flattened into
//! `proxygi render`, `bench` and `accuracy`. Every [`RenderSettings`] field but the display
//! size and the receiver scale (each command's own choice) is a flag named after the field,
//! whose default is [`RenderSettings::default`]'s and whose help is the field's doc.
//!
//! Each flag takes a comma-separated list: `ShadingArgs::sweep` gives every combination
//! (`accuracy` compares them), `ShadingArgs::single` the one setting a frame is rendered
//! with, refusing lists.

use proxygi_core::Choice;
// The field list's types, which only `ShadingArgs` names.
#[cfg(feature = "clap")]
use proxygi_core::{
    bounce::Bounce, ground::GroundModel, indirect::Normalization, lit_cosine::TransferModel, sun::SunModel,
    IndirectOperator, RuleSet,
};
#[cfg(feature = "clap")]
use thiserror::Error;

use crate::settings::RenderSettings;
#[cfg(feature = "clap")]
use crate::settings::{Accumulation, CoarseReceivers, Fallback, Sampling, Upsample, MIN_RECEIVER_SCALE};

/// A flag given several values where one setting is rendered.
#[cfg(feature = "clap")]
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("--{flag} takes one value here (got {count}); lists of values are for `proxygi accuracy`")]
pub struct ListNotAllowed {
    /// The flag, without its dashes.
    pub flag: String,
    /// The values given.
    pub count: usize,
}

/// Sets a field of the settings to a flag's `i`th value.
#[cfg(feature = "clap")]
type SetValue<'a> = Box<dyn Fn(&mut RenderSettings, usize) + 'a>;

/// One flag's values, as edits of a [`RenderSettings`].
#[cfg(feature = "clap")]
struct Axis<'a> {
    field: &'static str,
    count: usize,
    apply: SetValue<'a>,
}

#[cfg(feature = "clap")]
impl<'a> Axis<'a> {
    fn new<T: Copy + 'a>(field: &'static str, values: &'a [T], set: fn(&mut RenderSettings, T)) -> Self {
        Self { field, count: values.len(), apply: Box::new(move |s, i| set(s, values[i])) }
    }
}

/// What draws one widget per choice field of the settings (the inspector's panel).
pub trait ChoiceVisitor {
    /// `value` is the field `field` (serde's name), shown as `name`.
    fn choice<T: Choice>(&mut self, field: &'static str, name: &'static str, value: &mut T);
}

/// Declares, from one list of the settings' fields (`field: type => path in
/// RenderSettings`, the doc as the flag's help), [`RenderSettings::visit_choices`] over the
/// `choices` (each with its inspector name) and, with the `clap` feature, `ShadingArgs`
/// with one flag per field. Sweeps vary the first field slowest.
macro_rules! settings_fields {
    (
        choices { $($(#[doc = $cdoc:literal])* $cfield:ident: $cty:ty => $($cpath:ident).+, $name:literal;)+ }
        values { $($(#[doc = $vdoc:literal])* $vfield:ident: $vty:ty => $($vpath:ident).+;)+ }
    ) => {
        impl RenderSettings {
            /// Visits every choice field, in the command line's order.
            pub fn visit_choices(&mut self, visitor: &mut impl ChoiceVisitor) {
                $(visitor.choice(stringify!($cfield), $name, &mut self.$($cpath).+);)+
            }
        }

        /// The render settings on the command line (module doc).
        #[cfg(feature = "clap")]
        #[derive(Clone, Debug, PartialEq, clap::Args)]
        pub struct ShadingArgs {
            $(
                $(#[doc = $cdoc])*
                #[arg(long, value_delimiter = ',', num_args = 1..,
                      default_values_t = [RenderSettings::default().$($cpath).+], help_heading = "Render settings")]
                pub $cfield: Vec<$cty>,
            )+
            $(
                $(#[doc = $vdoc])*
                #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true,
                      default_values_t = [RenderSettings::default().$($vpath).+], help_heading = "Render settings")]
                pub $vfield: Vec<$vty>,
            )+
        }

        #[cfg(feature = "clap")]
        impl ShadingArgs {
            /// Every flag, in declaration order, as edits of a setting.
            fn axes(&self) -> Vec<Axis<'_>> {
                vec![
                    $(Axis::new(stringify!($cfield), &self.$cfield, |s, v| s.$($cpath).+ = v),)+
                    $(Axis::new(stringify!($vfield), &self.$vfield, |s, v| s.$($vpath).+ = v),)+
                ]
            }
        }
    };
}

settings_fields! {
    choices {
        /// How the direct term's lighting transfer is made: PG07 eq. 10's product or the exact
        /// projection of the lit cosine (docs/method.md 5.2).
        transfer: TransferModel => params.transfer, "lighting transfer";
        /// How the direct term lights with the environment's sun (docs/method.md 5.1).
        sun: SunModel => params.sun, "sun";
        /// The self-shadowing replacement rules (docs/method.md 4).
        rules: RuleSet => params.rules, "replacement rules";
        /// The indirect operator (PG07 section 5).
        indirect: IndirectOperator => params.indirect, "indirect operator";
        /// The overlap normalization of the indirect light (PG07 eq. 12, docs/method.md 6.5).
        normalization: Normalization => params.normalization, "indirect overlap";
        /// What the proxies re-radiate (docs/method.md 6.6).
        bounce: Bounce => params.bounce, "proxy bounce";
        /// What receivers and proxies see below the ground plane's horizon: the sky (PG07) or
        /// the ground's reflected light (docs/method.md 6.7).
        ground: GroundModel => params.ground, "ground";
        /// How proxies are accumulated into the receiver buffer.
        accumulation: Accumulation => accumulation, "accumulation";
        /// Where the receiver buffer's receivers come from: reduced from the display G-buffer
        /// or rasterized a second time (PG07).
        coarse_receivers: CoarseReceivers => coarse_receivers, "coarse receivers";
        /// How the receiver buffer reaches display resolution.
        upsample: Upsample => upsample, "upsampling";
        /// What display pixels without a matching receiver sample get.
        fallback: Fallback => fallback, "fallback";
        /// Uniform sampling of the receiver buffer at 1/k, or an adaptive pyramid from 1/k
        /// down to 1/1 (docs/method.md 8.1).
        sampling: Sampling => sampling, "sampling";
    }
    values {
        /// Expansion factor of the shadow spheres of influence (>= 1, PG07 section 4.1).
        eta_shadow: f32 => params.eta_shadow;
        /// Expansion factor of the indirect spheres of influence (>= 1).
        eta_indirect: f32 => params.eta_indirect;
        /// Re-weight the tables smoothly to zero at sin(theta) = 1/eta (PG07 section 4.1).
        smooth_clamp: bool => params.smooth_clamp;
        /// Accumulate and apply the proxies' shadows.
        shadows: bool => params.shadows;
        /// Add each object's light and shadow beyond its proxies' spheres of influence, as one
        /// far emitter and occluder (docs/method.md 6.8).
        far_field: bool => params.far_field;
        /// Squarings of the HYB exponential (see `proxygi sh-report`).
        exp_squarings: u32 => params.exp_squarings;
        /// The adaptive pyramid's tolerance: a block of the receiver buffer is refined where two
        /// of its samples on one surface differ in irradiance by this fraction of their mean, a
        /// block of each finer level at twice its parent's (docs/method.md 8.1).
        refine_tolerance: f32 => refine_tolerance;
        /// Exposure in stops.
        exposure: f32 => exposure;
        /// Multiplier of the environment's radiance (lighting and background).
        env_intensity: f32 => env_intensity;
        /// Extra rotation of the environment about +Y, degrees.
        env_rotation_deg: f32 => env_rotation_deg;
        /// Draw the environment behind the scene (else black).
        show_background: bool => show_background;
    }
}

/// The parser of a command's `--receiver-scale`: the validator's lower bound
/// ([`MIN_RECEIVER_SCALE`]), checked while parsing so the error names the flag.
#[cfg(feature = "clap")]
#[must_use]
pub fn receiver_scale_parser() -> clap::builder::RangedI64ValueParser<u32> {
    clap::value_parser!(u32).range(i64::from(MIN_RECEIVER_SCALE)..)
}

#[cfg(feature = "clap")]
impl ShadingArgs {
    /// `base` with every combination of the values given, the first flag varying slowest.
    #[must_use]
    pub fn sweep(&self, base: &RenderSettings) -> Vec<RenderSettings> {
        self.axes().iter().fold(vec![*base], |settings, axis| {
            settings
                .iter()
                .flat_map(|s| {
                    (0..axis.count).map(move |i| {
                        let mut s = *s;
                        (axis.apply)(&mut s, i);
                        s
                    })
                })
                .collect()
        })
    }

    /// `base` with the one value of each flag.
    ///
    /// # Errors
    /// [`ListNotAllowed`] for the first flag given several values.
    pub fn single(&self, base: &RenderSettings) -> Result<RenderSettings, ListNotAllowed> {
        if let Some(axis) = self.axes().iter().find(|a| a.count != 1) {
            return Err(ListNotAllowed { flag: axis.field.replace('_', "-"), count: axis.count });
        }
        Ok(self.sweep(base)[0])
    }
}

#[cfg(all(test, feature = "clap"))]
mod tests {
    use clap::{CommandFactory, Parser};
    use proxygi_core::ShadeParams;

    use super::*;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        shading: ShadingArgs,
    }

    fn parse(args: &[&str]) -> ShadingArgs {
        Cli::try_parse_from([&["proxygi"][..], args].concat())
            .unwrap_or_else(|e| panic!("{args:?}: {e}"))
            .shading
    }

    #[test]
    fn every_setting_but_the_commands_own_has_a_flag() {
        let flags: Vec<String> =
            Cli::command().get_arguments().map(|a| a.get_id().as_str().to_owned()).collect();
        let own = ["width", "height", "receiver_scale"];
        for key in RenderSettings::field_names() {
            assert_eq!(flags.contains(&key), !own.contains(&key.as_str()), "the setting {key}");
        }
    }

    #[test]
    fn no_flags_give_the_default_settings() {
        let base = RenderSettings { width: 7, receiver_scale: 3, ..Default::default() };
        assert_eq!(parse(&[]).single(&base), Ok(base));
        assert_eq!(parse(&[]).sweep(&base), [base]);
    }

    #[test]
    fn each_flag_sets_its_field() {
        let s = parse(&[
            "--rules",
            "receiver-aware",
            "--normalization",
            "solid_angle",
            "--fallback",
            "interpolate",
            "--shadows",
            "false",
            "--eta-shadow",
            "-2",
            "--env-rotation-deg",
            "90",
        ])
        .single(&RenderSettings::default())
        .unwrap();
        let params = ShadeParams {
            rules: RuleSet::ReceiverAware,
            normalization: Normalization::SolidAngle,
            shadows: false,
            eta_shadow: -2.0,
            ..ShadeParams::default()
        };
        let expected = RenderSettings {
            params,
            fallback: Fallback::InterpolateShaded,
            env_rotation_deg: 90.0,
            ..Default::default()
        };
        assert_eq!(s, expected);
    }

    #[test]
    fn lists_sweep_the_first_flag_slowest_and_single_refuses_them() {
        let args = parse(&["--rules", "paper,off", "--indirect", "averaged,exact,point"]);
        let sweep = args.sweep(&RenderSettings::default());
        let got: Vec<_> = sweep.iter().map(|s| (s.params.rules, s.params.indirect)).collect();
        use IndirectOperator::{Averaged, Exact, Point};
        assert_eq!(
            got,
            [
                (RuleSet::Paper, Averaged),
                (RuleSet::Paper, Exact),
                (RuleSet::Paper, Point),
                (RuleSet::Off, Averaged),
                (RuleSet::Off, Exact),
                (RuleSet::Off, Point)
            ]
        );
        let err = args.single(&RenderSettings::default()).unwrap_err();
        assert_eq!(
            err.to_string(),
            "--rules takes one value here (got 2); lists of values are for `proxygi accuracy`"
        );
    }

    #[test]
    fn bad_values_name_the_flag() {
        let err = Cli::try_parse_from(["proxygi", "--accumulation", "splat"]).unwrap_err().to_string();
        assert!(err.contains("--accumulation") && err.contains("raster"), "{err}");
    }
}
