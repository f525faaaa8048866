//! The per-point Monte Carlo estimator of direct and indirect irradiance (what PG07 eq. 10
//! approximates at each receiver), with one bounce as PG07 models it or with every bounce:
//!
//! ```text
//! E_direct(p)   = integral L(s) V(p, s) max(0, N.s) ds
//! E_indirect(p) = integral (albedo(q) / pi) Lhat(n_q) (1 - V(p, s)) max(0, N.s) ds
//! ```
//!
//! where `q` is the first occluder surface along `s` with normal `n_q` (facing `p`) and
//! `Lhat(n) = integral L(s) max(0, n.s) ds` the unshadowed irradiance: occluders
//! re-radiate the environment that reaches them as if nothing shadowed them (PG07
//! section 5's model, and its known error source of Fig. 8). With cosine-weighted
//! directions each ray either escapes (`pi L(s)` towards direct) or hits (`albedo(q)
//! Lhat(n_q)` towards indirect), so one ray serves both terms. With image lighting, each
//! sample also draws a direction from the image's luminance (see `env_sampling`) for the
//! direct term, combined with the cosine ray by the balance heuristic.
//!
//! Beyond one bounce ([`Bounces`] above one, `proxygi reference --bounces N|all`) the
//! estimator is a path tracer: the irradiance at each hit `q` is estimated the same way,
//! recursively, `E(q) = E_direct(q) + integral albedo(q') / pi E(q') ...`, with one
//! continuing cosine ray per hit (the first hit keeps [`BOUNCE_SAMPLES`]) and next-event
//! estimation of the sky by the image-sampled ray; paths longer than [`ROULETTE_AFTER`]
//! reflections continue with probability `min(0.95, max albedo product)` and are
//! re-weighted by its inverse (Russian roulette, unbiased).

use std::f32::consts::PI;

use glam::Vec3;
use rand::Rng;

use super::env_sampling::EnvSampler;
use super::geometry::{Geometry, Hit};
use super::lighting::Lighting;
use super::sampling::{cosine_hemisphere, StratifiedSquare};
use super::Bounces;

/// Offset of secondary-ray origins along the surface normal, relative to the size of the
/// coordinates (`1e-4 * max(1, |p|_inf)`): far above f32 rounding of hit points (about
/// `6e-8 |p|`), far below any feature of a scene in metres.
const ORIGIN_OFFSET: f32 = 1e-4;

/// What the reference traces: receivers for primary rays, occluders for secondary rays
/// (the same geometry, or the proxy spheres), and the lighting.
#[derive(Clone, Debug)]
pub struct TraceScene {
    /// What primary (camera) rays hit: the real geometry.
    pub receivers: Geometry,
    /// What shadow and indirect rays hit; `None` means the receivers themselves.
    pub occluders: Option<Geometry>,
    /// The environment.
    pub lighting: Lighting,
    /// What the occluders re-radiate: `None`, the unshadowed environment `Lhat(n_q)` (PG07
    /// section 5); `Some(blockers)`, the irradiance at the hit shadowed by `blockers`
    /// (`Bounce::Shadowed`, estimated with [`BOUNCE_SAMPLES`] rays per hit).
    pub bounce_blockers: Option<Geometry>,
    /// How many reflections a path may have: beyond one, the hits' irradiance is traced
    /// recursively against `bounce_blockers` (which must then be `Some`).
    pub bounces: Bounces,
}

impl TraceScene {
    /// The geometry secondary rays are traced against.
    #[must_use]
    pub fn occluders(&self) -> &Geometry {
        self.occluders.as_ref().unwrap_or(&self.receivers)
    }
}

/// The two irradiance terms at a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Irradiance {
    /// Shadowed environment irradiance.
    pub direct: Vec3,
    /// Irradiance re-radiated by the occluders: one bounce, or every bounce up to
    /// [`TraceScene::bounces`].
    pub indirect: Vec3,
}

/// Estimates direct and indirect irradiance at `p` with unit normal `n` from `spp`
/// stratified cosine-weighted rays against [`TraceScene::occluders`] (plus `spp`
/// image-sampled shadow rays under image lighting). Rays start at
/// `p + n * offset` (see `ORIGIN_OFFSET`) and only hits in front of that origin count.
/// Returns zero for `spp = 0`.
pub fn irradiance_at<R: Rng + ?Sized>(
    scene: &TraceScene,
    p: Vec3,
    n: Vec3,
    spp: u32,
    rng: &mut R,
) -> Irradiance {
    irradiance_with_offset(scene, p, n, n, spp, rng)
}

/// [`irradiance_at`] with the origin offset along `offset_normal` (the geometric normal of
/// a mesh hit, on the side of the shading normal `n`), so rays leave the surface they
/// start on even where the interpolated normal tilts away from it.
pub(crate) fn irradiance_with_offset<R: Rng + ?Sized>(
    scene: &TraceScene,
    p: Vec3,
    n: Vec3,
    offset_normal: Vec3,
    spp: u32,
    rng: &mut R,
) -> Irradiance {
    if spp == 0 {
        return Irradiance::default();
    }
    let origin = p + offset_normal * (ORIGIN_OFFSET * p.abs().max_element().max(1.0));
    let occluders = scene.occluders();
    let sampler = scene.lighting.sampler();
    let mut strata = StratifiedSquare::new(spp);
    let mut light_strata = StratifiedSquare::new(if sampler.is_some() { spp } else { 0 });
    let (mut direct, mut bounced) = (Vec3::ZERO, Vec3::ZERO);
    while let Some(u) = strata.next_sample(rng) {
        let s = cosine_hemisphere(n, u);
        match occluders.closest_hit(origin, s, f32::INFINITY) {
            None => direct += escaped(&scene.lighting, s, n),
            Some(hit) => {
                bounced += hit.albedo
                    * match &scene.bounce_blockers {
                        None => scene.lighting.unshadowed_irradiance(hit.shading_normal),
                        Some(blockers) => {
                            let path = Path { lighting: &scene.lighting, blockers, bounces: scene.bounces };
                            path.irradiance(&hit, 1, hit.albedo, rng)
                        }
                    };
            }
        }
        let (Some(env), Some(u)) = (sampler, light_strata.next_sample(rng)) else { continue };
        direct += image_sampled(&scene.lighting, env, occluders, origin, n, u);
    }
    let inv = 1.0 / spp as f32;
    Irradiance { direct: direct * inv, indirect: bounced * inv }
}

/// Shadow rays per occluder hit for the shadowed bounce (each with an image-sampled one under
/// image lighting): the hit's irradiance is estimated afresh at every hit, so a few rays
/// suffice against the pixel's many hits.
pub const BOUNCE_SAMPLES: u32 = 2;

/// Reflections after which Russian roulette may end a path.
pub const ROULETTE_AFTER: u32 = 3;

/// Reflections a path never exceeds, even under [`Bounces::ALL`]: with roulette's survival
/// at most 0.95 past [`ROULETTE_AFTER`], a longer path has probability below `1e-5`.
const MAX_PATH_BOUNCES: u32 = 256;

/// What the light arriving at an occluder hit is traced against.
struct Path<'a> {
    lighting: &'a Lighting,
    blockers: &'a Geometry,
    bounces: Bounces,
}

impl Path<'_> {
    /// The irradiance at `hit`, the `depth`-th reflection of its path (1 for the first
    /// occluder hit), whose albedos so far multiply to `throughput`: the environment
    /// shadowed by the blockers, from [`BOUNCE_SAMPLES`] stratified cosine-weighted rays at
    /// the first hit and one deeper (each with an image-sampled one under image lighting,
    /// balance heuristic), plus, while the path may reflect again, what the blockers hit by
    /// those rays re-radiate, estimated recursively.
    fn irradiance<R: Rng + ?Sized>(&self, hit: &Hit, depth: u32, throughput: Vec3, rng: &mut R) -> Vec3 {
        let (q, n) = (hit.position, hit.shading_normal);
        let origin = q + hit.geometric_normal * (ORIGIN_OFFSET * q.abs().max_element().max(1.0));
        let sampler = self.lighting.sampler();
        let samples = if depth == 1 { BOUNCE_SAMPLES } else { 1 };
        let mut strata = StratifiedSquare::new(samples);
        let mut light_strata = StratifiedSquare::new(if sampler.is_some() { samples } else { 0 });
        let mut sum = Vec3::ZERO;
        while let Some(u) = strata.next_sample(rng) {
            let s = cosine_hemisphere(n, u);
            match self.blockers.closest_hit(origin, s, f32::INFINITY) {
                None => sum += escaped(self.lighting, s, n),
                Some(next) if depth < self.bounces.max().min(MAX_PATH_BOUNCES) => {
                    let throughput = throughput * next.albedo;
                    let survival =
                        if depth < ROULETTE_AFTER { 1.0 } else { throughput.max_element().min(0.95) };
                    if survival > 0.0 && rng.random::<f32>() < survival {
                        sum += next.albedo * self.irradiance(&next, depth + 1, throughput, rng) / survival;
                    }
                }
                Some(_) => {}
            }
            let (Some(env), Some(u)) = (sampler, light_strata.next_sample(rng)) else { continue };
            sum += image_sampled(self.lighting, env, self.blockers, origin, n, u);
        }
        sum / samples as f32
    }
}

/// The contribution of a cosine-weighted ray along `s` that escaped to the environment,
/// at normal `n`: `pi L(s)`, weighted by the balance heuristic under image sampling.
fn escaped(lighting: &Lighting, s: Vec3, n: Vec3) -> Vec3 {
    let l = lighting.radiance(s);
    match lighting.sampler() {
        None => l * PI,
        Some(env) => balance_heuristic(l, s.dot(n), env.pdf(s)),
    }
}

/// The contribution of the image-sampled direction for `u` from `origin` at normal `n`:
/// zero below the horizon or where `blockers` stop it.
fn image_sampled(
    lighting: &Lighting,
    env: &EnvSampler,
    blockers: &Geometry,
    origin: Vec3,
    n: Vec3,
    u: [f32; 2],
) -> Vec3 {
    let (s, pdf) = env.sample(u);
    let cos = s.dot(n);
    if cos > 0.0 && pdf > 0.0 && blockers.closest_hit(origin, s, f32::INFINITY).is_none() {
        balance_heuristic(lighting.radiance(s), cos, pdf)
    } else {
        Vec3::ZERO
    }
}

/// One sample's contribution `L cos / (pdf_cosine + pdf_image)` to the direct term when
/// a cosine-weighted and an image-weighted direction are drawn per sample (balance
/// heuristic, Veach 1997 eq. 9.10, one sample of each strategy). Without the image
/// strategy (`pdf_image = 0`) this is the plain `pi L`.
fn balance_heuristic(l: Vec3, cos: f32, pdf_image: f32) -> Vec3 {
    let denominator = cos / PI + pdf_image;
    if denominator > 0.0 {
        l * (cos / denominator)
    } else {
        Vec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use std::f32::consts::PI;

    use super::*;
    use crate::reference::geometry::{Geometry, GeometryBuilder, Rect, Sphere};
    use crate::reference::sampling::item_rng;
    use crate::reference::Bounces;

    /// Mean and standard error of `batches` independent estimates (one channel).
    fn batch_stats(batches: u32, mut estimate: impl FnMut(u64) -> f64) -> (f64, f64) {
        let values: Vec<f64> = (0..batches).map(|b| estimate(u64::from(b))).collect();
        let n = f64::from(batches);
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, (var / n).sqrt())
    }

    fn ground() -> Rect {
        Rect { center: Vec3::ZERO, half_u: Vec3::X * 2.0, half_v: -Vec3::Z * 2.0, albedo: Vec3::splat(0.5) }
    }

    /// (a) On an unoccluded plane the direct irradiance is the closed form `H(N) . L`
    /// (here `Lighting::unshadowed_irradiance`, itself checked against quadrature), for a
    /// directional SH environment. 64 batches of 1024 rays: the measured standard error
    /// is about 1e-4 relative (stratification helps a lot for this smooth integrand) and
    /// the errors 2e-5 to 2e-4; the test demands 1% and at most 5 standard errors.
    #[test]
    fn unoccluded_plane_matches_sh_irradiance() {
        let mut sh = [Vec3::ZERO; 16];
        sh[0] = Vec3::new(2.0, 1.8, 1.5);
        sh[1] = Vec3::new(0.6, 0.5, 0.1); // y1-1 ~ -y: brighter below the horizon of +Y
        sh[2] = Vec3::new(0.3, 0.4, 0.5);
        sh[6] = Vec3::new(-0.2, 0.1, 0.3);
        sh[8] = Vec3::new(0.25, -0.1, 0.0);
        sh[12] = Vec3::new(0.1, 0.05, -0.1);
        sh[15] = Vec3::new(-0.1, 0.2, 0.1);
        let lighting = Lighting::from_sh(sh);
        let mut builder = GeometryBuilder::new();
        builder.add_rect(ground()).unwrap();
        // Nothing occludes, not even the plane itself for the tilted normal.
        let scene = TraceScene {
            receivers: builder.build(),
            occluders: Some(Geometry::empty()),
            lighting,
            bounce_blockers: None,
            bounces: Bounces::ONE,
        };
        for n in [Vec3::Y, Vec3::new(0.3, 0.8, -0.5).normalize()] {
            let exact = scene.lighting.unshadowed_irradiance(n);
            for c in 0..3 {
                let (mean, se) = batch_stats(64, |b| {
                    let mut rng = item_rng(41, b);
                    f64::from(irradiance_at(&scene, Vec3::new(0.1, 0.0, 0.2), n, 1024, &mut rng).direct[c])
                });
                let exact = f64::from(exact[c]);
                let err = (mean - exact).abs();
                println!(
                    "(a) n {n} channel {c}: mean {mean:.5} exact {exact:.5} rel err {:.2e} se {:.2e}",
                    err / exact,
                    se / exact
                );
                assert!(err < 0.01 * exact && err < 5.0 * se.max(1e-6 * exact), "{mean} vs {exact}, se {se}");
            }
        }
    }

    /// The cosine-weighted solid angle of a spherical cap of half-angle `theta` whose
    /// axis makes angle `beta` with the normal, when the cap is entirely above the
    /// horizon (`beta + theta <= pi/2`): `integral_cap N.s ds = N . integral_cap s ds`,
    /// and `integral_cap s ds` is the axis times `integral_0^theta cos(u) 2 pi sin(u) du
    /// = pi sin^2(theta)`. So it is `pi sin^2(theta) cos(beta)`.
    fn cap_cosine_solid_angle(theta: f32, beta: f32) -> f32 {
        PI * theta.sin().powi(2) * beta.cos()
    }

    /// A receiver at the origin (normal +Y) and a sphere of radius `r` at distance `d`
    /// in direction `axis`, in the given geometry mode (`blocker_in_receivers`).
    fn blocker_scene(axis: Vec3, d: f32, r: f32, l: f32, as_proxy: bool) -> TraceScene {
        let mut builder = GeometryBuilder::new();
        builder.add_rect(ground()).unwrap();
        let sphere = Sphere { center: axis * d, radius: r, albedo: Vec3::ONE };
        let lighting = Lighting::constant(Vec3::splat(l));
        if as_proxy {
            let mut proxies = GeometryBuilder::new();
            proxies.add_sphere(sphere).unwrap();
            TraceScene {
                receivers: builder.build(),
                occluders: Some(proxies.build()),
                lighting,
                bounce_blockers: None,
                bounces: Bounces::ONE,
            }
        } else {
            builder.add_sphere(sphere).unwrap();
            TraceScene {
                receivers: builder.build(),
                occluders: None,
                lighting,
                bounce_blockers: None,
                bounces: Bounces::ONE,
            }
        }
    }

    /// The shadowed bounce: with nothing to block, a white proxy under a constant sky is lit
    /// by `pi L` at every point, the unshadowed model's value, so the indirect term keeps
    /// the cap's closed form (only the random streams differ); inside a shell that blocks
    /// every ray leaving it (a closed box), the proxy re-radiates nothing.
    #[test]
    fn shadowed_bounce_sees_its_blockers() {
        let (l, d, r) = (1.5, 2.0, 0.8);
        let mut scene = blocker_scene(Vec3::Y, d, r, l, true);
        let estimate = |scene: &TraceScene| {
            batch_stats(64, |b| {
                f64::from(irradiance_at(scene, Vec3::ZERO, Vec3::Y, 1024, &mut item_rng(46, b)).indirect.x)
            })
        };
        scene.bounce_blockers = Some(Geometry::empty());
        let (open, se) = estimate(&scene);
        let exact = f64::from(l * cap_cosine_solid_angle((r / d).asin(), 0.0));
        assert!((open - exact).abs() < 5.0 * se + 1e-3 * exact, "{open} vs {exact} (se {se})");
        let mut shell = GeometryBuilder::new();
        let half = 1.1 * r;
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            let (u, v) = (axis.any_orthonormal_vector(), axis.cross(axis.any_orthonormal_vector()));
            for side in [-1.0, 1.0] {
                let center = Vec3::Y * d + axis * side * half;
                shell
                    .add_rect(Rect { center, half_u: u * half, half_v: v * half, albedo: Vec3::ONE })
                    .unwrap();
            }
        }
        scene.bounce_blockers = Some(shell.build());
        let (enclosed, _) = estimate(&scene);
        assert_eq!(enclosed, 0.0);
    }

    /// (b) and (d): a white sphere (albedo 1) above a receiver under a constant
    /// environment `L`. The sphere subtends a cap of `sin(theta) = r / d`.
    /// Direct: `E = L (pi - pi sin^2(theta) cos(beta))`. Indirect: the sphere is lit by
    /// `Lhat = pi L` everywhere and reflects `albedo / pi * pi L = L`, so
    /// `E_ind = L pi sin^2(theta) cos(beta)`. Their sum is exactly `pi L` per ray, so
    /// both terms have the same absolute error. 128 batches of 1024 rays: the standard
    /// error is 2e-4 to 4e-4 of `pi L` (printed); the test demands 4 standard errors and
    /// 0.5% of `pi L`. (Checked once with 1024 batches: every error within 1.1 standard
    /// errors, so the estimator shows no bias at that level.)
    #[test]
    fn sphere_blocker_matches_cap_integrals() {
        let l = 1.5;
        for (as_proxy, beta, d, r) in
            [(false, 0.0_f32, 2.0, 0.8), (true, 0.6, 3.0, 1.0), (false, 0.9, 2.5, 0.5)]
        {
            let axis = Vec3::new(beta.sin(), beta.cos(), 0.0);
            let scene = blocker_scene(axis, d, r, l, as_proxy);
            let theta = (r / d).asin();
            assert!(beta + theta <= PI / 2.0, "the closed form needs the cap above the horizon");
            let blocked = cap_cosine_solid_angle(theta, beta);
            let exact_direct = f64::from(l * (PI - blocked));
            let exact_indirect = f64::from(l * blocked);
            let estimate = |b: u64| {
                let mut rng = item_rng(42, b);
                irradiance_at(&scene, Vec3::ZERO, Vec3::Y, 1024, &mut rng)
            };
            let (direct, se_d) = batch_stats(128, |b| f64::from(estimate(b).direct.x));
            let (indirect, se_i) = batch_stats(128, |b| f64::from(estimate(b).indirect.x));
            println!(
                "(b,d) proxy {as_proxy} beta {beta} sin(theta) {:.3}: direct {direct:.5} vs {exact_direct:.5} (se {se_d:.1e}), \
                 indirect {indirect:.5} vs {exact_indirect:.5} (se {se_i:.1e})",
                r / d
            );
            let unshadowed = f64::from(PI * l);
            let ok = |got: f64, exact: f64, se: f64| {
                (got - exact).abs() < 0.005 * unshadowed
                    && (got - exact).abs() < 4.0 * se.max(1e-6 * unshadowed)
            };
            assert!(ok(direct, exact_direct, se_d), "direct {direct} vs {exact_direct} (se {se_d})");
            assert!(
                ok(indirect, exact_indirect, se_i),
                "indirect {indirect} vs {exact_indirect} (se {se_i})"
            );
            let one = estimate(0);
            assert!(((one.direct + one.indirect).x - PI * l).abs() < 1e-4 * PI * l, "per-ray sum is pi L");
        }
    }

    /// Every bounce, against a closed form: a receiver facing straight down at height 0.5
    /// above a wide floor of albedo 0.6 (a 2000 x 2000 rectangle: seen from 0.5 above its
    /// centre it fills the lower hemisphere to within 1e-6 of the projected solid angle)
    /// under a constant sky `L`. The floor is lit by `pi L` (the receiver is a point, it
    /// blocks nothing), reflects `0.6 L`, and the receiver sees only floor: direct 0,
    /// indirect `0.6 pi L` exactly, for one bounce (shadowed) and for all of them. A sphere
    /// of albedo 0.8 beside the receiver adds the second and later bounces (floor to sphere to
    /// receiver, and back and forth): one, two and all bounces then grow, each step by more
    /// than three standard errors (measured: 2.608, 2.675, 2.729, standard errors 2e-3 to 4e-3).
    #[test]
    fn every_bounce_off_a_floor() {
        let l = 1.5;
        let floor = Rect {
            center: Vec3::ZERO,
            half_u: Vec3::X * 1000.0,
            half_v: -Vec3::Z * 1000.0,
            albedo: Vec3::splat(0.6),
        };
        let scene = |bounces: Bounces, sphere: bool| {
            let mut builder = GeometryBuilder::new();
            builder.add_rect(floor).unwrap();
            if sphere {
                builder
                    .add_sphere(Sphere {
                        center: Vec3::new(1.0, 0.5, 0.0),
                        radius: 0.4,
                        albedo: Vec3::splat(0.8),
                    })
                    .unwrap();
            }
            let geometry = builder.build();
            TraceScene {
                receivers: Geometry::empty(),
                occluders: Some(geometry.clone()),
                lighting: Lighting::constant(Vec3::splat(l)),
                bounce_blockers: Some(geometry),
                bounces,
            }
        };
        let p = Vec3::new(0.0, 0.5, 0.0);
        let estimate = |scene: &TraceScene| {
            batch_stats(64, |b| {
                f64::from(irradiance_at(scene, p, -Vec3::Y, 256, &mut item_rng(47, b)).indirect.x)
            })
        };
        let exact = f64::from(0.6 * PI * l);
        for bounces in [Bounces::ONE, Bounces::ALL] {
            let (e, se) = estimate(&scene(bounces, false));
            println!("floor, {bounces} bounces: {e:.5} vs {exact:.5} (se {se:.1e})");
            assert!((e - exact).abs() < 4.0 * se.max(1e-6) + 1e-4 * exact, "{e} vs {exact} (se {se})");
        }
        let (one, se1) = estimate(&scene(Bounces::ONE, true));
        let (two, se2) = estimate(&scene(Bounces::at_most(2).unwrap(), true));
        let (all, se_all) = estimate(&scene(Bounces::ALL, true));
        println!("floor and sphere: one {one:.5} (se {se1:.1e}), two {two:.5} (se {se2:.1e}), all {all:.5} (se {se_all:.1e})");
        assert!(two > one + 3.0 * (se1 + se2) && all > two + 3.0 * (se2 + se_all), "{one} {two} {all}");
    }

    /// A proxy that contains the receiver does not occlude it (entry-only spheres).
    #[test]
    fn proxy_containing_the_point_is_ignored() {
        let scene = blocker_scene(Vec3::Y, 0.3, 1.0, 1.0, true);
        let mut rng = item_rng(43, 0);
        let e = irradiance_at(&scene, Vec3::ZERO, Vec3::Y, 256, &mut rng);
        assert!((e.direct.x - PI).abs() < 1e-4 && e.indirect == Vec3::ZERO, "{e:?}");
    }

    #[test]
    fn zero_samples_give_zero() {
        let scene = blocker_scene(Vec3::Y, 2.0, 0.5, 1.0, false);
        let e = irradiance_at(&scene, Vec3::ZERO, Vec3::Y, 0, &mut item_rng(0, 0));
        assert_eq!(e, Irradiance::default());
    }

    /// Image lighting with a sun, unoccluded: the estimate (cosine and image sampling,
    /// balance heuristic) matches f64 quadrature of `image_radiance(s) max(0, N.s)` on
    /// a 512 x 1024 rule (0.35 degree spacing against the 11-degree bilinear footprint of
    /// the sun texel: 1e-3 relative at most). 64 batches of 256 samples; the measured
    /// standard errors are 0.7% (sun above the horizon) and 0.1% (sun below it), the
    /// errors 0.25% and 0.05%; the test demands 4 standard errors and 1.5%.
    #[test]
    fn image_lighting_with_a_sun_matches_quadrature() {
        use crate::reference::lighting::LightingMode;
        use proxygi_core::quadrature::SphereQuadrature;
        let env = crate::reference::env_sampling::sunny_environment(25.0);
        let lighting = Lighting::from_environment(&env, LightingMode::Image).unwrap();
        let scene = TraceScene {
            receivers: Geometry::empty(),
            occluders: None,
            lighting,
            bounce_blockers: None,
            bounces: Bounces::ONE,
        };
        let rule = SphereQuadrature::gauss(512, 1024);
        let sun = crate::envmap::equirect_direction(glam::Vec2::new(40.5 / 64.0, 9.5 / 32.0));
        let sun_world = glam::Quat::from_rotation_y(25f32.to_radians()) * sun;
        for n in [Vec3::new(0.2, 0.9, 0.1).normalize(), (-sun_world + Vec3::Y * 0.3).normalize()] {
            let nd = n.as_dvec3();
            let exact = rule.integrate(|s| {
                let l = env.image_radiance(s.as_vec3()).unwrap();
                f64::from(l.x) * nd.dot(s).max(0.0)
            });
            let (mean, se) = batch_stats(64, |b| {
                let mut rng = item_rng(44, b);
                f64::from(irradiance_at(&scene, Vec3::ZERO, n, 256, &mut rng).direct.x)
            });
            let err = (mean - exact).abs();
            println!(
                "image n {n}: mean {mean:.4} exact {exact:.4} rel err {:.1e} se {:.1e}",
                err / exact,
                se / exact
            );
            assert!(err < 0.015 * exact && err < 4.0 * se.max(1e-6 * exact), "{mean} vs {exact} (se {se})");
        }
    }

    /// Shadow rays of both strategies see the occluders: a point shut in a small closed
    /// box gets no direct light at all, only the box's re-radiated unshadowed light.
    #[test]
    fn closed_box_blocks_both_strategies() {
        use crate::reference::lighting::LightingMode;
        let env = crate::reference::env_sampling::sunny_environment(25.0);
        let lighting = Lighting::from_environment(&env, LightingMode::Image).unwrap();
        let mut builder = GeometryBuilder::new();
        let albedo = Vec3::splat(0.5);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            let (u, v) = (axis.any_orthonormal_vector(), axis.cross(axis.any_orthonormal_vector()));
            for side in [-1.0, 1.0] {
                builder
                    .add_rect(Rect { center: axis * side * 0.1, half_u: u * 0.1, half_v: v * 0.1, albedo })
                    .unwrap();
            }
        }
        let scene = TraceScene {
            receivers: builder.build(),
            occluders: None,
            lighting,
            bounce_blockers: None,
            bounces: Bounces::ONE,
        };
        let e = irradiance_at(&scene, Vec3::ZERO, Vec3::Y, 64, &mut item_rng(45, 0));
        assert_eq!(e.direct, Vec3::ZERO);
        assert!(e.indirect.x > 0.0);
    }
}
