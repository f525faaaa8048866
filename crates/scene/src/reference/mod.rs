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
//!   `albedo / pi * Lhat(n_q)` (PG07 section 5's model; for a proxy, `n_q = (q - c) / r`).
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
pub use estimator::{irradiance_at, Irradiance, TraceScene};
pub use from_scene::{proxy_geometry, render_reference, ReferenceError, ReferenceSettings};
pub use geometry::{Geometry, GeometryBuilder, GeometryError, Hit, MeshRef, Rect, Sphere};
pub use lighting::{eval_sh, irradiance_sh, Lighting, LightingMode, NoEnvironmentImage};
pub use render::{camera_ray, render_layers, ImageSettings};
pub use sampling::item_rng;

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
