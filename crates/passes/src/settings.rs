//! The renderer's parameters, defined once for every front end (`proxygi render`, the
//! inspector, the figures and the benchmark): how proxies are accumulated, how the receiver
//! buffer reaches display resolution (PG07 sections 4.1-4.2), [`RenderSettings`], and the
//! one validator, [`RenderSettings::validate`], with the bounds it checks.
//!
//! The choices derive serde (the inspector persists them) and implement [`Choice`] (their
//! names, labels and help, for every front end) and, with this crate's `clap` feature,
//! `clap::ValueEnum`; [`crate::shading_args`] is the command line's group of them, so no
//! front end redefines a setting. Defaults come only from the `Default` impls here and
//! [`ShadeParams::default`].

use glam::UVec2;
use proxygi_core::{impl_choice, ShadeParams};
use serde::{Deserialize, Serialize};

use crate::composite::CompositeSettings;
use crate::error::SettingsError;
use crate::receivers::receiver_size;

/// Smallest receiver scale: one display pixel per receiver texel.
pub const MIN_RECEIVER_SCALE: u32 = 1;
/// Smallest expansion factor: at 1 a sphere of influence is the proxy itself, and the
/// smoothly clamped tables are zero outside it (PG07 section 4.1).
pub const MIN_ETA: f32 = 1.0;
/// Most squarings of the HYB exponential (SHEXP); each halves the argument of the
/// optimal-linear step, and 8 already reaches f32 rounding.
pub const MAX_EXP_SQUARINGS: u32 = 8;

/// How proxies are accumulated into the receiver buffer: the paper's bounding-mesh raster
/// splatting (PG07 section 4.1) or tiled compute accumulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Accumulation {
    /// Instanced bounding meshes of the spheres of influence, blended additively (PG07's
    /// method, the reference).
    Raster,
    /// A compute pass per screen tile over the proxies whose spheres reach it. The default:
    /// `proxygi bench` measured it faster than `Raster` in whole frames on lavapipe at the
    /// default scene for every receiver scale, and level with it at 2,000 proxies and in
    /// the 20-mannequin crowd.
    #[default]
    Tiled,
}

impl_choice!(Accumulation {
    Raster => ("raster", "raster splats (sec. 4.1)", "PG07 section 4.1: instanced bounding meshes of the spheres of influence, blended additively."),
    Tiled => ("tiled", "tiled compute", "A compute pass per 8x8 screen tile over the proxies whose spheres of influence reach it."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(Accumulation);

/// How the receiver-buffer results reach display resolution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Upsample {
    /// PG07 eq. 11: bilinear, normal and depth weights; occlusion vectors interpolated and
    /// shaded with the display normal.
    #[default]
    Bilateral,
    /// Plain bilinear weights (the comparison of PG07 Fig. 7).
    Bilinear,
    /// No upsampling: accumulate and shade at display resolution.
    Full,
}

impl_choice!(Upsample {
    Bilateral => ("bilateral", "bilateral (eq. 11)", "PG07 eq. 11: bilinear, normal and depth weights; the occlusion interpolated and shaded with the display normal."),
    Bilinear => ("bilinear", "bilinear", "Plain bilinear weights (the comparison of PG07 Fig. 7)."),
    Full => ("full", "full resolution", "No upsampling: accumulate and shade at every display pixel."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(Upsample);

/// What display pixels without a matching coarse sample get (PG07 section 4.2). The
/// discriminants are the upsampling's WGSL constant `FALLBACK`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// Shade the unmatched pixels from scratch with the whole proxy list.
    #[default]
    Reshade = 0,
    /// Interpolate the shaded coarse results bilinearly instead of the vectors.
    #[serde(rename = "interpolate")]
    InterpolateShaded = 1,
}

impl_choice!(Fallback {
    Reshade => ("reshade", "reshade", "Unmatched display pixels are shaded from scratch with the proxies culled for them."),
    InterpolateShaded => ("interpolate", "interpolate shaded", "Unmatched display pixels interpolate the shaded coarse results bilinearly instead of the vectors."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(Fallback);

/// How the receiver buffer is sampled: one uniform level at 1/k, or an adaptive pyramid that
/// starts at 1/k and refines where the coarser level cannot be trusted (PG07's future work,
/// "adaptive sampling methods based on image pyramids"; docs/method.md 8.1). The type and
/// [`AccumulationMode`] default to PG07's uniform receiver buffer; [`RenderSettings`], what
/// every front end starts from, to the pyramid from 1/8.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Every receiver texel at 1/k (PG07).
    #[default]
    Uniform,
    /// 1/k everywhere, then 1/(k/2), ..., 1/1 in the 8x8 tiles of each level where two
    /// samples of the level above on one surface differ by `refine_tolerance` (times 2 per
    /// level) of their mean.
    Adaptive,
}

impl_choice!(Sampling {
    Uniform => ("uniform", "uniform (1/k)", "Every receiver texel at 1/k of the display (PG07)."),
    Adaptive => ("adaptive", "adaptive pyramid", "1/k everywhere, refined by halves down to 1/1 in the tiles where two of the coarser level's samples on one surface disagree beyond the tolerance."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(Sampling);

/// The default refinement tolerance of [`Sampling::Adaptive`]: a block of the receiver buffer
/// is refined where two of its samples on one surface differ in irradiance luminance by this
/// fraction of their mean, a block of each finer level at twice its parent level's.
/// At 1024^2 from 1/8 it reaches uniform 1/2's error against full resolution with 0.69x
/// (default scene) and 0.88x (`bench`'s 20-mannequin crowd) the samples of uniform 1/4
/// (README, "Performance"; docs/method.md 8.1).
pub const DEFAULT_REFINE_TOLERANCE: f32 = 0.05;

/// The accumulation method, the upsampling mode and its constants.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AccumulationMode {
    /// Raster splatting or tiled compute.
    pub accumulation: Accumulation,
    /// Bilateral, bilinear or full resolution.
    pub upsample: Upsample,
    /// The fallback of unmatched display pixels.
    pub fallback: Fallback,
    /// `eps` of eq. 11's depth weight as a fraction of the display pixel's depth `z_p`.
    pub depth_epsilon: f32,
    /// A display pixel takes the fallback when its unnormalized weights (each in `[0, 1]`)
    /// sum below this.
    pub fallback_threshold: f32,
    /// Uniform or adaptive sampling of the receiver buffer.
    pub sampling: Sampling,
    /// The adaptive pyramid's tolerance: the relative difference of two samples' irradiance
    /// on one surface at which their block of the receiver buffer is refined (twice that per
    /// finer level).
    pub refine_tolerance: f32,
}

impl Default for AccumulationMode {
    fn default() -> Self {
        Self::new(Upsample::default(), Fallback::default())
    }
}

impl AccumulationMode {
    /// `upsample` and `fallback` with the default accumulation and constants: `eps = 0.01
    /// z_p` (a smooth surface's neighbouring samples differ by a few percent of the depth
    /// even at grazing angles, a silhouette by far more) and a fallback threshold of 0.05.
    #[must_use]
    pub fn new(upsample: Upsample, fallback: Fallback) -> Self {
        Self {
            accumulation: Accumulation::default(),
            upsample,
            fallback,
            depth_epsilon: 0.01,
            fallback_threshold: 0.05,
            sampling: Sampling::default(),
            refine_tolerance: DEFAULT_REFINE_TOLERANCE,
        }
    }
}

/// Where the receiver buffer's receivers come from (PG07 section 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoarseReceivers {
    /// Reduced from the display G-buffer: each texel takes the display pixel nearest its
    /// cell's centre (`receivers/reduce.wgsl`), one copy per texel.
    #[default]
    Reduce,
    /// Every mesh rasterized a second time at receiver-buffer resolution, as PG07 does.
    Raster,
}

impl_choice!(CoarseReceivers {
    Reduce => ("reduce", "reduced from display", "Each receiver texel takes the display pixel nearest its cell's centre."),
    Raster => ("raster", "rasterized (sec. 4)", "Every mesh rasterized a second time at receiver-buffer resolution, as PG07."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(CoarseReceivers);

/// Everything a frame depends on besides the scene, pose and camera. A field missing from
/// its JSON (saved inspector settings of an older version) takes its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RenderSettings {
    /// Display width, pixels.
    pub width: u32,
    /// Display height, pixels.
    pub height: u32,
    /// Display pixels per receiver-buffer texel per axis (PG07 uses 2 or 4); the receiver
    /// buffer is `ceil(width / k) x ceil(height / k)`. Ignored with [`Upsample::Full`]. The
    /// coarsest level under [`Sampling::Adaptive`] (the default, from 1/8).
    pub receiver_scale: u32,
    /// The technique's parameters.
    pub params: ShadeParams,
    /// How proxies are accumulated.
    pub accumulation: Accumulation,
    /// Where the receiver buffer's receivers come from.
    pub coarse_receivers: CoarseReceivers,
    /// How receiver-buffer results reach display resolution.
    pub upsample: Upsample,
    /// What unmatched display pixels get.
    pub fallback: Fallback,
    /// Uniform or adaptive sampling; under [`Sampling::Adaptive`] `receiver_scale` is the
    /// pyramid's coarsest level (a power of two).
    pub sampling: Sampling,
    /// The adaptive pyramid's refinement tolerance ([`AccumulationMode::refine_tolerance`]).
    pub refine_tolerance: f32,
    /// Exposure, stops (radiance times `2^exposure` before the tone map).
    pub exposure: f32,
    /// Multiplier of the scene environment's radiance (lighting and background).
    pub env_intensity: f32,
    /// Extra rotation of the environment about +Y, degrees, on top of the scene's.
    pub env_rotation_deg: f32,
    /// Draw the environment behind the receivers (else black).
    pub show_background: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            // The adaptive pyramid from 1/8: uniform 1/2's error for about uniform 1/4's
            // samples (docs/method.md 8.1).
            receiver_scale: 8,
            params: ShadeParams::default(),
            accumulation: Accumulation::default(),
            coarse_receivers: CoarseReceivers::default(),
            upsample: Upsample::default(),
            fallback: Fallback::default(),
            sampling: Sampling::Adaptive,
            refine_tolerance: DEFAULT_REFINE_TOLERANCE,
            exposure: 0.0,
            env_intensity: 1.0,
            env_rotation_deg: 0.0,
            show_background: true,
        }
    }
}

impl RenderSettings {
    /// The defaults with PG07's uniform receiver buffer at 1/2 (the defaults before the
    /// adaptive pyramid): what the reproductions of PG07's figures and timings start from.
    #[must_use]
    pub fn uniform() -> Self {
        Self { receiver_scale: 2, sampling: Sampling::Uniform, ..Self::default() }
    }

    /// The display size.
    #[must_use]
    pub fn size(&self) -> UVec2 {
        UVec2::new(self.width, self.height)
    }

    /// The receiver-buffer size: display / `receiver_scale`, rounded up.
    ///
    /// # Panics
    /// If `receiver_scale` is 0, which [`Self::validate`] rejects.
    #[must_use]
    pub fn receiver_size(&self) -> UVec2 {
        receiver_size(self.size(), self.receiver_scale)
    }

    /// Checks every field against what the passes accept; `max_size` is the largest
    /// display side (the device's `max_texture_dimension_2d`). The renderer calls it for
    /// every new setting, front ends before they start work.
    ///
    /// # Errors
    /// [`SettingsError::InvalidSize`], [`SettingsError::InvalidReceiverScale`], and
    /// [`SettingsError::InvalidSetting`] naming the first other field out of range.
    pub fn validate(&self, max_size: u32) -> Result<(), SettingsError> {
        if !(1..=max_size).contains(&self.width) || !(1..=max_size).contains(&self.height) {
            return Err(SettingsError::InvalidSize { width: self.width, height: self.height, max: max_size });
        }
        if self.receiver_scale < MIN_RECEIVER_SCALE {
            return Err(SettingsError::InvalidReceiverScale { scale: self.receiver_scale });
        }
        if self.sampling == Sampling::Adaptive && !self.receiver_scale.is_power_of_two() {
            return Err(invalid(
                "receiver_scale",
                self.receiver_scale,
                "a power of two under adaptive sampling (the pyramid halves it per level)".into(),
            ));
        }
        if !(self.refine_tolerance.is_finite() && self.refine_tolerance >= 0.0) {
            return Err(invalid("refine_tolerance", self.refine_tolerance, "a finite number >= 0".into()));
        }
        let p = &self.params;
        for (name, eta) in [("eta_shadow", p.eta_shadow), ("eta_indirect", p.eta_indirect)] {
            if !(eta.is_finite() && eta >= MIN_ETA) {
                return Err(invalid(name, eta, format!("a finite number >= {MIN_ETA}")));
            }
        }
        if p.exp_squarings > MAX_EXP_SQUARINGS {
            return Err(invalid("exp_squarings", p.exp_squarings, format!("at most {MAX_EXP_SQUARINGS}")));
        }
        if !(self.env_intensity.is_finite() && self.env_intensity >= 0.0) {
            return Err(invalid("env_intensity", self.env_intensity, "a finite number >= 0".into()));
        }
        for (name, value) in [("exposure", self.exposure), ("env_rotation_deg", self.env_rotation_deg)] {
            if !value.is_finite() {
                return Err(invalid(name, value, "a finite number".into()));
            }
        }
        Ok(())
    }

    /// The name of every setting: the fields, `params`' in place of `params`, as serde (and
    /// so the command line and the saved inspector settings) names them. The tests check
    /// that every front end can set each.
    ///
    /// # Panics
    /// Never: a struct of numbers and enums always serializes to a JSON object.
    #[must_use]
    pub fn field_names() -> Vec<String> {
        let value = serde_json::to_value(Self::default()).expect("the settings serialize");
        let serde_json::Value::Object(fields) = value else {
            unreachable!("a struct serializes as an object")
        };
        fields
            .into_iter()
            .flat_map(|(name, value)| match value {
                serde_json::Value::Object(params) => params.into_iter().map(|(n, _)| n).collect(),
                _ => vec![name],
            })
            .collect()
    }

    pub(crate) fn mode(&self) -> AccumulationMode {
        AccumulationMode {
            accumulation: self.accumulation,
            sampling: self.sampling,
            refine_tolerance: self.refine_tolerance,
            ..AccumulationMode::new(self.upsample, self.fallback)
        }
    }

    /// The composite's part of the settings: exposure, environment and background.
    #[must_use]
    pub fn composite(&self) -> CompositeSettings {
        CompositeSettings {
            exposure_ev: self.exposure,
            env_intensity: self.env_intensity,
            env_rotation_deg: self.env_rotation_deg,
            show_background: self.show_background,
        }
    }
}

fn invalid(name: &'static str, value: impl std::fmt::Display, expected: String) -> SettingsError {
    SettingsError::InvalidSetting { name, value: value.to_string(), expected }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rejected(settings: &RenderSettings) -> String {
        settings.validate(4096).expect_err("invalid settings pass").to_string()
    }

    #[test]
    fn the_defaults_are_valid() {
        assert!(RenderSettings::default().validate(4096).is_ok());
        let extremes = RenderSettings {
            width: 1,
            height: 4096,
            receiver_scale: 1000,
            sampling: Sampling::Uniform,
            params: ShadeParams {
                eta_shadow: MIN_ETA,
                eta_indirect: 1000.0,
                exp_squarings: 8,
                ..Default::default()
            },
            exposure: -40.0,
            env_intensity: 0.0,
            ..Default::default()
        };
        assert!(extremes.validate(4096).is_ok(), "{:?}", extremes.validate(4096));
        let adaptive = RenderSettings { receiver_scale: 1024, sampling: Sampling::Adaptive, ..extremes };
        assert!(adaptive.validate(4096).is_ok());
    }

    #[test]
    fn each_bad_field_is_named() {
        let ok = RenderSettings::default();
        assert!(matches!(
            RenderSettings { height: 4097, ..ok }.validate(4096),
            Err(SettingsError::InvalidSize { max: 4096, .. })
        ));
        assert!(matches!(
            RenderSettings { receiver_scale: 0, ..ok }.validate(4096),
            Err(SettingsError::InvalidReceiverScale { scale: 0 })
        ));
        let eta = |eta_shadow| RenderSettings { params: ShadeParams { eta_shadow, ..ok.params }, ..ok };
        assert_eq!(rejected(&eta(0.5)), "eta_shadow must be a finite number >= 1 (got 0.5)");
        assert_eq!(rejected(&eta(f32::NAN)), "eta_shadow must be a finite number >= 1 (got NaN)");
        let indirect = RenderSettings { params: ShadeParams { eta_indirect: 0.0, ..ok.params }, ..ok };
        assert!(rejected(&indirect).starts_with("eta_indirect "));
        let squarings = RenderSettings { params: ShadeParams { exp_squarings: 9, ..ok.params }, ..ok };
        assert_eq!(rejected(&squarings), "exp_squarings must be at most 8 (got 9)");
        assert!(rejected(&RenderSettings { exposure: f32::INFINITY, ..ok }).starts_with("exposure "));
        assert!(rejected(&RenderSettings { env_intensity: -1.0, ..ok }).starts_with("env_intensity "));
        assert!(
            rejected(&RenderSettings { env_rotation_deg: f32::NAN, ..ok }).starts_with("env_rotation_deg ")
        );
        let adaptive = RenderSettings { sampling: Sampling::Adaptive, ..ok };
        assert_eq!(
            rejected(&RenderSettings { receiver_scale: 6, ..adaptive }),
            "receiver_scale must be a power of two under adaptive sampling (the pyramid halves it per level) (got 6)"
        );
        assert!(rejected(&RenderSettings { refine_tolerance: -0.1, ..ok }).starts_with("refine_tolerance "));
    }

    #[test]
    fn the_mode_carries_the_choices() {
        let settings = RenderSettings {
            accumulation: Accumulation::Tiled,
            upsample: Upsample::Bilinear,
            fallback: Fallback::InterpolateShaded,
            ..Default::default()
        };
        let mode = settings.mode();
        assert_eq!(
            (mode.accumulation, mode.upsample, mode.fallback),
            (Accumulation::Tiled, Upsample::Bilinear, Fallback::InterpolateShaded)
        );
        let defaults = AccumulationMode::default();
        assert_eq!(
            (mode.depth_epsilon, mode.fallback_threshold),
            (defaults.depth_epsilon, defaults.fallback_threshold)
        );
    }
}
