//! The Monte Carlo reference renderer: per pixel, exactly the quantities the GPU pipeline
//! approximates (PG07 eq. 10), computed by ray tracing on the CPU.
//!
//! * Primary visibility: one ray through each pixel centre against the real geometry
//!   (what the GPU rasterises); it gives position, normal (shading normal, facing the
//!   viewer) and coverage.
//! * Direct irradiance `integral L(s) V(p, s) max(0, N.s) ds`, with `L` the environment's
//!   order-4 SH evaluated as is (negative lobes kept, so that only visibility differs
//!   from the GPU's `O_p . Ltilde(N_p)`) or its full-resolution image ([`LightingMode`]).
//! * Indirect irradiance from one bounce off the occluders, each lit by the *unshadowed*
//!   environment: a ray from `p` meeting an occluder at `q` with normal `n_q` carries
//!   `albedo / pi * Lhat(n_q)` (PG07 section 5's model; for a proxy, `n_q = (q - c) / r`);
//!   or by the environment shadowed at `q` (`Bounce::Shadowed`); or, the physical truth,
//!   every bounce ([`Bounces`] above one): a path tracer with the scene's albedos, in which
//!   the ground plane is an occluder in both geometry modes.
//!
//! [`GeometryMode`] picks what secondary (shadow and indirect) rays hit:
//!
//! * `Real`: the real geometry (meshes, analytic spheres, finite planes).
//! * `Proxies`: only the proxy spheres of the pose, the GPU technique's occluders.
//!   Receivers stay the real geometry. A proxy counts only where a ray *enters* it in
//!   front of the (slightly offset) receiver point, so a proxy containing the receiver
//!   does not occlude it, and the part of a proxy below the receiver's tangent plane is
//!   never sampled (the hemisphere excludes it). This is the exact integral that SHEXP's
//!   replacement rules (docs/method.md section 4) approximate for proxies that cross the
//!   tangent plane; for a receiver inside a proxy, the rules drop the proxy (`h <= 0`) or
//!   shrink it to touch the plane, where the reference ignores it.

mod bvh;
mod env_sampling;
mod estimator;
mod from_scene;
mod geometry;
mod lighting;
mod render;
mod sampling;
mod triangle;

pub use bvh::Aabb;
pub use estimator::{irradiance_at, Irradiance, TraceScene, ROULETTE_AFTER};
pub use from_scene::{proxy_geometry, render_reference, ReferenceError, ReferenceSettings};
pub use geometry::{Geometry, GeometryBuilder, GeometryError, Hit, MeshRef, Rect, Sphere};
pub use lighting::{eval_sh, irradiance_sh, Lighting, LightingMode, NoEnvironmentImage};
pub use render::{camera_ray, render_layers, ImageSettings};
pub use sampling::item_rng;

/// The most reflections a reference path follows (`proxygi reference --bounces N|all`): 1 is
/// PG07's one bounce (with the model `Bounce` picks), more is path tracing with every
/// bounce shadowed, [`Bounces::ALL`] the physical truth (ended by Russian roulette).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Bounces(u32);

impl Bounces {
    /// One bounce: PG07's model of the indirect light.
    pub const ONE: Self = Self(1);
    /// Every bounce.
    pub const ALL: Self = Self(u32::MAX);

    /// `n` reflections at most; `None` for 0 (the direct term alone is the `direct` layer
    /// of any reference).
    #[must_use]
    pub fn at_most(n: u32) -> Option<Self> {
        (n > 0).then_some(Self(n))
    }

    /// The most reflections of a path (`u32::MAX` for [`Bounces::ALL`]).
    #[must_use]
    pub fn max(self) -> u32 {
        self.0
    }

    /// More than one bounce: the path tracer.
    #[must_use]
    pub fn is_multiple(self) -> bool {
        self.0 > 1
    }
}

impl Default for Bounces {
    fn default() -> Self {
        Self::ONE
    }
}

impl std::fmt::Display for Bounces {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if *self == Self::ALL {
            f.write_str("all")
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// A `--bounces` value that is neither a positive count nor `all`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a bounce count: give a number of reflections from 1 up, or `all`")]
pub struct BadBounces(String);

impl std::str::FromStr for Bounces {
    type Err = BadBounces;

    fn from_str(s: &str) -> Result<Self, BadBounces> {
        if s.eq_ignore_ascii_case("all") {
            return Ok(Self::ALL);
        }
        s.parse::<u32>().ok().and_then(Self::at_most).ok_or_else(|| BadBounces(s.to_owned()))
    }
}

/// What shadow and indirect rays are traced against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum GeometryMode {
    /// The real geometry of the scene.
    #[default]
    Real,
    /// The pose's proxy spheres only (receivers stay the real geometry).
    Proxies,
}

proxygi_core::impl_choice!(GeometryMode {
    Real => ("real", "real geometry", "Shadow and indirect rays hit the scene's real geometry."),
    Proxies => ("proxies", "proxies only", "Shadow and indirect rays hit the sphere proxies only, which separates the proxies' error from the SH's."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(GeometryMode);
