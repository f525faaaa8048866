//! The order-4 ideal of the direct term: what no order-4 method can beat.
//!
//! At a receiver point `p` with normal `N`, PG07 eq. 10 shades `O_p . Ltilde(N)` with an
//! order-4 visibility vector `O_p` (SHEXP's `exp*` of summed logs, PG07 eq. 4). The ideal
//! replaces `O_p` by the true visibility projected to order 4 and `Ltilde` by the exact
//! order-4 projection of `L(s) max(0, N.s)`:
//!
//! ```text
//! V_k      = integral V(p, s) y_k(s) ds            (16 coefficients, bands 0-3)
//! Ltilde_k = integral L(s) max(0, N.s) y_k(s) ds
//! E_ideal  = sum_k V_k Ltilde_k
//! ```
//!
//! * `V(p, s)` is ray cast against the proxies over the whole sphere, with the Monte Carlo
//!   reference's own rule (`GeometryMode::Proxies`: a proxy counts only where a ray enters it
//!   in front of `p`, from an origin offset 1e-4 along `N`), so it is the visibility the
//!   reference integrates. The ground is a receiver, not an occluder, as in the reference;
//!   below the tangent plane `V` keeps whatever the proxies block there, so an unoccluded
//!   point has `V = 1` and its ideal is exact.
//! * `V_k` uses [`DIRECTIONS`] directions of a spherical Fibonacci set (Gonzalez 2010), each
//!   of weight `4 pi / DIRECTIONS`: a fixed, deterministic quadrature whose error on the
//!   binary `V` is about 1e-3 of `V_0`.
//! * `L` is the environment image as the reference samples it (`Environment::image_radiance`,
//!   intensity and rotation applied), integrated on a world-space equirect grid of
//!   [`LIGHT_GRID`] x `LIGHT_GRID / 2` cells, each sampled `LIGHT_SUPERSAMPLING^2` times and
//!   kept as its power `sum L dw` at its power-weighted mean direction, so a sun smaller than
//!   a cell keeps its energy and its direction.

use glam::{DVec3, Vec2, Vec3};
use proxygi_core::basis::sh16;
use proxygi_scene::envmap::equirect_direction;
use proxygi_scene::reference::Geometry;
use proxygi_scene::Environment;

/// Directions of the visibility projection.
pub const DIRECTIONS: usize = 4096;
/// Cells of the lighting integral around the equator.
pub const LIGHT_GRID: usize = 128;
/// Samples per cell and axis.
const LIGHT_SUPERSAMPLING: usize = 8;
/// The reference's ray-origin offset along the normal, relative to `max(1, |p|_inf)`
/// (`reference::estimator::ORIGIN_OFFSET`).
const ORIGIN_OFFSET: f32 = 1e-4;

/// The fixed quadrature of the visibility projection: directions and their basis values.
pub struct Directions {
    dirs: Vec<Vec3>,
    basis: Vec<[f32; 16]>,
}

impl Directions {
    /// `count` points of the spherical Fibonacci set: `z_i = 1 - (2 i + 1) / count`,
    /// azimuth `i` times the golden angle.
    #[must_use]
    pub fn fibonacci(count: usize) -> Self {
        let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
        let dirs: Vec<Vec3> = (0..count)
            .map(|i| {
                let z = 1.0 - (2.0 * i as f64 + 1.0) / count as f64;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = golden * i as f64;
                DVec3::new(r * phi.cos(), r * phi.sin(), z).as_vec3()
            })
            .collect();
        let basis = dirs.iter().map(|&d| sh16(d)).collect();
        Self { dirs, basis }
    }

    /// The order-4 projection of the visibility at `p` (normal `n`) through `occluders`.
    #[must_use]
    pub fn visibility(&self, occluders: &Geometry, p: Vec3, n: Vec3) -> [f64; 16] {
        let origin = p + n * (ORIGIN_OFFSET * p.abs().max_element().max(1.0));
        let weight = 4.0 * std::f64::consts::PI / self.dirs.len() as f64;
        let mut v = [0.0f64; 16];
        for (d, y) in self.dirs.iter().zip(&self.basis) {
            if occluders.closest_hit(origin, *d, f32::INFINITY).is_none() {
                for (vk, yk) in v.iter_mut().zip(y) {
                    *vk += weight * f64::from(*yk);
                }
            }
        }
        v
    }
}

/// The distant lighting as a list of directional samples: power `sum L dw` (RGB) at a
/// direction, with the order-4 basis at that direction.
pub struct LightSamples {
    power: Vec<Vec3>,
    dirs: Vec<Vec3>,
    basis: Vec<[f32; 16]>,
}

impl LightSamples {
    /// The radiance `radiance(d)` integrated over a world-space equirect grid of `width x
    /// width / 2` cells (see the module docs).
    #[must_use]
    pub fn from_radiance(width: usize, radiance: &(dyn Fn(Vec3) -> Vec3 + Sync)) -> Self {
        use rayon::prelude::*;
        let height = (width / 2).max(1);
        let n = LIGHT_SUPERSAMPLING;
        let (fine_w, fine_h) = (width * n, height * n);
        let d_phi = std::f64::consts::TAU / fine_w as f64;
        let d_theta = std::f64::consts::PI / fine_h as f64;
        let cells: Vec<(Vec3, Vec3)> = (0..width * height)
            .into_par_iter()
            .map(|cell| {
                let (cx, cy) = (cell % width, cell / width);
                let (mut power, mut weighted_dir, mut mean_dir) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
                for j in 0..n {
                    let y = cy * n + j;
                    let v = (y as f64 + 0.5) / fine_h as f64;
                    let dw = d_phi * d_theta * (v * std::f64::consts::PI).sin();
                    for i in 0..n {
                        let u = ((cx * n + i) as f64 + 0.5) / fine_w as f64;
                        let d = equirect_direction(Vec2::new(u as f32, v as f32));
                        let l = radiance(d).as_dvec3() * dw;
                        power += l;
                        weighted_dir += d.as_dvec3() * (l.x + l.y + l.z).abs();
                        mean_dir += d.as_dvec3();
                    }
                }
                let dir =
                    weighted_dir.try_normalize().or_else(|| mean_dir.try_normalize()).unwrap_or(DVec3::Y);
                (power.as_vec3(), dir.as_vec3())
            })
            .collect();
        let (power, dirs): (Vec<Vec3>, Vec<Vec3>) = cells.into_iter().unzip();
        let basis = dirs.iter().map(|&d| sh16(d)).collect();
        Self { power, dirs, basis }
    }

    /// The environment image as the reference's `LightingMode::Image` sees it; `None` for an
    /// environment given as SH only.
    #[must_use]
    pub fn from_environment(env: &Environment) -> Option<Self> {
        env.image.as_ref()?;
        Some(Self::from_radiance(LIGHT_GRID, &|d| env.image_radiance(d).unwrap_or(Vec3::ZERO)))
    }

    /// `Ltilde_k(n) = integral L(s) max(0, n.s) y_k(s) ds`, RGB.
    #[must_use]
    pub fn transfer(&self, n: Vec3) -> [DVec3; 16] {
        let mut t = [DVec3::ZERO; 16];
        for ((power, d), y) in self.power.iter().zip(&self.dirs).zip(&self.basis) {
            let cos = n.dot(*d);
            if cos <= 0.0 {
                continue;
            }
            let w = power.as_dvec3() * f64::from(cos);
            for (tk, yk) in t.iter_mut().zip(y) {
                *tk += w * f64::from(*yk);
            }
        }
        t
    }
}

/// The ideal's quadratures for one environment, with `Ltilde` of the ground's normal `+Y`
/// computed once (every ground pixel has it).
pub struct Ideal {
    directions: Directions,
    lights: LightSamples,
    up: [DVec3; 16],
}

impl Ideal {
    /// [`DIRECTIONS`] Fibonacci directions and `lights`.
    #[must_use]
    pub fn new(lights: LightSamples) -> Self {
        let up = lights.transfer(Vec3::Y);
        Self { directions: Directions::fibonacci(DIRECTIONS), lights, up }
    }

    /// The ideal's direct irradiance `sum_k V_k Ltilde_k(n)` at `p` with unit normal `n`, RGB.
    #[must_use]
    pub fn direct(&self, occluders: &Geometry, p: Vec3, n: Vec3) -> DVec3 {
        let v = self.directions.visibility(occluders, p, n);
        v.iter().zip(self.lighting(n)).map(|(vk, tk)| tk * *vk).sum()
    }

    /// `Ltilde(n)`: the exact order-4 projection of `L(s) max(0, n.s)` for the image's `L`.
    #[must_use]
    pub fn lighting(&self, n: Vec3) -> [DVec3; 16] {
        if n == Vec3::Y {
            self.up
        } else {
            self.lights.transfer(n)
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use proxygi_core::Proxy;
    use proxygi_scene::reference::{eval_sh, irradiance_sh, proxy_geometry};

    use super::*;

    fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).abs().max_element() <= tol * b.abs().max_element()
    }

    /// Unoccluded, the ideal is the exact irradiance: pi L under constant radiance, and the
    /// SH irradiance `(L conv g_cos)(n)` under order-4 SH radiance, at any normal.
    #[test]
    fn unoccluded_points_get_the_exact_irradiance() {
        let none = Geometry::empty();
        let constant = Ideal::new(LightSamples::from_radiance(64, &|_| Vec3::new(1.0, 0.5, 2.0)));
        for n in [Vec3::Y, Vec3::new(0.3, 0.9, -0.2).normalize()] {
            let e = constant.direct(&none, Vec3::ZERO, n);
            assert!(close(e, DVec3::new(PI, 0.5 * PI, 2.0 * PI), 2e-3), "{e}");
        }

        let mut sh = [Vec3::ZERO; 16];
        sh[0] = Vec3::splat(3.0);
        sh[2] = Vec3::new(1.2, 0.8, 0.4);
        sh[3] = Vec3::splat(-0.5);
        sh[6] = Vec3::splat(0.4);
        sh[12] = Vec3::splat(0.2);
        let lights = Ideal::new(LightSamples::from_radiance(128, &|d| eval_sh(&sh, d)));
        let irradiance = irradiance_sh(&sh);
        for n in [Vec3::Y, Vec3::Z, Vec3::new(-0.5, -0.2, 0.7).normalize()] {
            let e = lights.direct(&none, Vec3::ZERO, n);
            let exact = eval_sh(&irradiance, n).as_dvec3();
            assert!(close(e, exact, 3e-3), "{n}: {e} vs {exact}");
        }
    }

    /// A ground point right below a sphere (radius r, centre h above it) under constant
    /// radiance L: the true visibility is `1 - cap(theta)`, `sin(theta) = r / h`, about the
    /// normal, so its order-4 projection has the zonal coefficients `sqrt(4 pi) - cap_0` and
    /// `-cap_l` with `cap_0 = sqrt(pi) (1 - cos theta)`, `cap_l = sqrt(pi / (2l + 1))
    /// (P_{l-1} - P_{l+1})(cos theta)`, and `L max(0, N.s)` projects to `L` times the clamped
    /// cosine's `[sqrt(pi) / 2, sqrt(pi / 3), sqrt(5 pi) / 8, 0]`. Their dot product is the
    /// ideal; the exact irradiance `pi L (1 - r^2 h / d^3)` (here `d = h`) differs from it by
    /// the bands above 3 and is within a few per cent of it.
    #[test]
    fn ground_below_a_sphere_matches_the_closed_form() {
        let ideal = Ideal::new(LightSamples::from_radiance(64, &|_| Vec3::ONE));
        for (r, h) in [(0.5f32, 1.0f32), (0.3, 1.2), (0.9, 1.0)] {
            let sphere = Proxy {
                center: Vec3::new(0.0, h, 0.0),
                radius: r,
                albedo: Vec3::ONE,
                object: proxygi_core::NO_OBJECT,
            };
            let occluders = proxy_geometry(&[sphere]).unwrap();
            let e = ideal.direct(&occluders, Vec3::ZERO, Vec3::Y).x;
            let h_cos = [PI.sqrt() / 2.0, (PI / 3.0).sqrt(), (5.0 * PI).sqrt() / 8.0, 0.0];
            let v = proxygi_core::zonal::sphere_occlusion_zh(4, f64::from(r / h));
            let ideal: f64 = v.iter().zip(&h_cos).map(|(a, b)| a * b).sum();
            assert!((e - ideal).abs() < 2e-3 * PI, "r {r} h {h}: {e} vs closed form {ideal}");
            let exact = PI * (1.0 - f64::from(r * r / (h * h)));
            assert!((ideal - exact).abs() < 0.06 * PI, "r {r} h {h}: ideal {ideal}, exact {exact}");
        }
    }
}
