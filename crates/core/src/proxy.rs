//! The inputs of the per-point shader that the CPU reference and the GPU passes share:
//! proxies, lighting and the technique's parameters.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::bounce::Bounce;
use crate::ground::GroundModel;
use crate::indirect::Normalization;
use crate::lit_cosine::TransferModel;
use crate::rules::RuleSet;
use crate::sun::SunModel;

/// Which object of a scene a proxy approximates or a receiver lies on (a scene sphere, a
/// mesh instance, a plane); [`NO_OBJECT`] for none. The receiver-aware rules
/// ([`RuleSet::ReceiverAware`]) tell a receiver on a proxy's own object by it. On the GPU it
/// travels as an `f32`, exact below 2^24.
pub type ObjectId = u32;

/// The object id of a receiver or proxy that belongs to no object: never "own".
pub const NO_OBJECT: ObjectId = 0;

/// Largest object id the GPU carries exactly (as an `f32`).
pub const MAX_OBJECT_ID: ObjectId = 1 << 24;

/// Whether a receiver on `receiver` lies on the object of a proxy on `proxy`.
#[must_use]
pub fn same_object(receiver: ObjectId, proxy: ObjectId) -> bool {
    receiver != NO_OBJECT && receiver == proxy
}

/// A sphere proxy (PG07 section 3): it blocks the environment and re-radiates it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Proxy {
    /// Centre, world space.
    pub center: Vec3,
    /// Radius, metres; finite and > 0.
    pub radius: f32,
    /// Diffuse albedo of the proxy's surface, for re-radiated light (PG07 Fig. 9).
    pub albedo: Vec3,
    /// The object the proxy approximates ([`ObjectId`]).
    #[serde(default)]
    pub object: ObjectId,
}

/// Which indirect-radiance operator each proxy uses (PG07 section 5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IndirectOperator {
    /// No indirect light.
    Off,
    /// Eq. 13: irradiance sampled opposite the proxy centre, pasted over its disk.
    Point,
    /// Eq. 14-15 with the paper's polynomial fit of D(theta).
    #[default]
    Averaged,
    /// Eq. 16-17: the exact linear operator M(theta).
    Exact,
}

crate::impl_choice!(IndirectOperator {
    Off => ("off", "off", "No indirect light."),
    Point => ("point", "point (eq. 13)", "PG07 eq. 13: the irradiance sampled opposite the proxy centre, pasted over its disk."),
    Averaged => ("averaged", "averaged (eq. 14-15)", "PG07 eq. 14-15: the irradiance averaged over the proxy's disk with the paper's fit of D(theta)."),
    Exact => ("exact", "exact (eq. 16-17)", "PG07 eq. 16-17: the exact linear operator M(theta)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(IndirectOperator);

/// Parameters of the technique, shared by the CPU reference shader and the GPU passes. A
/// field missing from its JSON takes its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShadeParams {
    /// Expansion factor of the shadow sphere of influence (PG07 section 4.1), about 15.
    pub eta_shadow: f32,
    /// Expansion factor for indirect accumulation, about 10.
    pub eta_indirect: f32,
    /// Re-weight the tables smoothly to zero at `sin(theta) = 1/eta` (PG07 section 4.1).
    pub smooth_clamp: bool,
    /// The self-shadowing replacement rules (docs/method.md section 4).
    pub rules: RuleSet,
    /// Number of squarings in the HYB exponential.
    pub exp_squarings: u32,
    /// Accumulate and apply proxy shadows.
    pub shadows: bool,
    /// The indirect operator (or `Off`).
    pub indirect: IndirectOperator,
    /// The overlap normalization of the indirect light (PG07 eq. 12, or its projected form).
    pub normalization: Normalization,
    /// What the proxies re-radiate: the unshadowed environment (PG07) or the environment
    /// shadowed at each proxy ([`crate::bounce`]).
    pub bounce: Bounce,
    /// How the direct term lights with the environment's sun: in the order-4 SH (PG07) or
    /// split off as a directional light ([`crate::sun`]).
    pub sun: SunModel,
    /// How the direct term's lighting transfer is made: PG07's product or the exact projection
    /// of the lit cosine ([`crate::lit_cosine`]).
    pub transfer: TransferModel,
    /// What receivers and proxies see below the ground plane's horizon: the sky (PG07) or
    /// the ground's reflected light ([`crate::ground`]).
    pub ground: GroundModel,
    /// Add each object's light and shadow beyond its proxies' spheres of influence, as one
    /// far emitter and occluder ([`crate::far_field`]; beyond the paper).
    pub far_field: bool,
}

impl ShadeParams {
    /// PG07's settings: `eta` 15 and 10 (section 4.1), SHEXP's replacement rules everywhere,
    /// eq. 12's solid-angle normalization; what `figures` reproduces the paper with. The
    /// defaults ([`ShadeParams::default`]) differ in the rules, the normalization and the
    /// spheres of influence, each chosen with `proxygi accuracy` (docs/method.md sections 4.1,
    /// 6.5 and 7).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            eta_shadow: 15.0,
            eta_indirect: 10.0,
            rules: RuleSet::Paper,
            normalization: Normalization::SolidAngle,
            sun: SunModel::Sh,
            transfer: TransferModel::Product,
            bounce: Bounce::Unshadowed,
            ground: GroundModel::Sky,
            far_field: false,
            ..Self::default()
        }
    }
}

impl Default for ShadeParams {
    /// The project's defaults, chosen with `proxygi accuracy` against the all-bounce truth
    /// (README, "Accuracy"): the receiver-aware rules, the projected normalization, the sun
    /// split off as a directional light, the exact lighting transfer, the ground as an
    /// occluder and a source ([`crate::ground`]), the shadowed bounce ([`crate::bounce`]), the
    /// objects' far field ([`crate::far_field`]), and
    /// spheres of influence of 10 radii for both terms (PG07: 15 and 10; beyond them the far
    /// field holds the light and shadow, which 20 radii gave no better on the ground and at
    /// a quarter of the near pairs). [`ShadeParams::paper`] is PG07's.
    fn default() -> Self {
        Self {
            eta_shadow: 10.0,
            eta_indirect: 10.0,
            smooth_clamp: true,
            rules: RuleSet::ReceiverAware,
            exp_squarings: 6,
            shadows: true,
            indirect: IndirectOperator::Averaged,
            normalization: Normalization::Projected,
            bounce: Bounce::Shadowed,
            sun: SunModel::Directional,
            transfer: TransferModel::Exact,
            ground: GroundModel::default(),
            far_field: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `paper()` is PG07's model in every choice, whatever the defaults become: `figures`
    /// reproduces the paper with it.
    #[test]
    fn paper_is_pg07_in_every_choice() {
        let p = ShadeParams::paper();
        assert_eq!((p.eta_shadow, p.eta_indirect), (15.0, 10.0));
        assert_eq!(p.rules, RuleSet::Paper);
        assert_eq!(p.normalization, Normalization::SolidAngle);
        assert_eq!(p.sun, SunModel::Sh);
        assert_eq!(p.transfer, TransferModel::Product);
        assert_eq!(p.bounce, Bounce::Unshadowed);
        assert_eq!(p.ground, GroundModel::Sky);
        assert!(!p.far_field);
        assert_eq!(p.indirect, IndirectOperator::Averaged);
    }
}
