//! The ground plane as an occluder and a source (beyond PG07; docs/method.md section 6.7).
//!
//! PG07 lights every receiver and every proxy with the whole environment, the sky below the
//! horizon included, and the ground plane reflects nothing onto them. Seen from any point
//! above an infinite plane with upward normal `m`, the plane fills exactly the lower
//! hemisphere `s . m < 0`; under [`GroundModel::Reflecting`] those directions carry the
//! plane's reflected radiance instead of the sky's:
//!
//! ```text
//! L_seen(s) = L(s) [s . m >= 0] + g [s . m < 0],      g = albedo E_g / pi,
//! E_g       = integral L(s) max(0, m . s) ds           (the sky's irradiance of the ground)
//! ```
//!
//! with the ground taken as uniformly lit by the sky. The terms of the shading take it apart:
//!
//! - the direct term shades with `L [s . m >= 0]` only (the sky above the ground: an exact
//!   cut of the lit-cosine table's samples, and of the order-4 sky by quadrature,
//!   [`cut_below`]); a sun below the horizon is dropped;
//! - each receiver's indirect term gains the ground's light, in closed form:
//!   `integral_{s . m < 0} g max(0, N . s) ds = g pi (1 - N . m) / 2` ([`GroundLight::irradiance_at`]),
//!   zero on the ground itself, dimmed by the proxies' shadows on the ground it sees
//!   ([`GroundLight::shadow_log`]): at the ground point `q` the receiver looks at along
//!   `N - m` (its foot point when it faces down), each proxy within the indirect sphere of
//!   influence hides `F = r^2 / (|c - q|^2 + h^2) max(0, cos beta)` of a uniform sky's
//!   irradiance (a sphere's projected solid angle over `pi`, `beta` its elevation from `q`;
//!   the receiver's height `h` spreads it over the ground the receiver sees, which reaches
//!   about `h` around `q`), combined as `prod (1 - F)`, accumulated as a sum of logs;
//! - the proxies re-radiate what they see, `L_seen` ([`GroundLight::sh`] added to the cut sky):
//!   its irradiance `Lhat` under PG07's unshadowed bounce, and under the shadowed bounce
//!   `O_i * L_seen` (the light the ground reflects up to each proxy, shadowed by the others).

use std::f64::consts::PI;

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::basis::{band_of, sh16_f64, sh9_f64, BAND_FACTORS};
use crate::indirect::CLAMPED_COSINE_ZH3;
use crate::quadrature::gauss_legendre;
use crate::zonal::{cap_zh, rotate_zh4_f64};

/// What receivers and proxies see below the ground plane's horizon.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroundModel {
    /// PG07: the sky, as if the ground were not there (it only receives).
    Sky,
    /// The ground plane hides the sky below its horizon and reflects its irradiance there
    /// (module doc).
    #[default]
    Reflecting,
}

crate::impl_choice!(GroundModel {
    Sky => ("sky", "sky below the horizon (PG07)", "PG07: receivers and proxies see the sky below the ground plane's horizon; the ground reflects nothing onto them."),
    Reflecting => ("reflecting", "ground occludes and reflects", "The ground plane hides the sky below its horizon from every receiver and proxy and reflects its irradiance there (docs/method.md 6.7)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(GroundModel);

/// A scene's ground plane as the shading sees it: its lit side's unit normal, its albedo, and
/// where it lies (`normal . x = offset` on it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPlane {
    pub normal: Vec3,
    pub albedo: Vec3,
    pub offset: f32,
}

impl GroundPlane {
    /// The light the plane reflects when the sky's irradiance of it is `irradiance`
    /// (`E_g`, RGB).
    #[must_use]
    pub fn light(&self, irradiance: Vec3) -> GroundLight {
        let length = self.normal.length();
        GroundLight {
            normal: self.normal / length,
            radiance: self.albedo * irradiance / PI as f32,
            offset: self.offset / length,
        }
    }

    /// `E_g` from directional samples `(direction, power)` of the sky (the lit-cosine
    /// table's): `sum power max(0, m . d)`, exact for the image.
    #[must_use]
    pub fn irradiance_from_samples(&self, samples: &[(DVec3, DVec3)]) -> Vec3 {
        let m = self.normal.as_dvec3().normalize();
        samples.iter().map(|(d, power)| *power * m.dot(*d).max(0.0)).sum::<DVec3>().as_vec3()
    }

    /// `E_g` from an order-4 radiance `sh`: its irradiance SH `Lhat` (order 3) at the normal.
    #[must_use]
    pub fn irradiance_from_sh(&self, sh: &[Vec3; 16]) -> Vec3 {
        let y = sh9_f64(self.normal.as_dvec3().normalize());
        (0..9)
            .map(|k| sh[k].as_dvec3() * (BAND_FACTORS[band_of(k)] * CLAMPED_COSINE_ZH3[band_of(k)] * y[k]))
            .sum::<DVec3>()
            .as_vec3()
    }

    /// The samples above the plane's horizon (what the direct term sees of the sky).
    #[must_use]
    pub fn samples_above(&self, samples: &[(DVec3, DVec3)]) -> Vec<(DVec3, DVec3)> {
        let m = self.normal.as_dvec3();
        samples.iter().copied().filter(|(d, _)| d.dot(m) > 0.0).collect()
    }
}

/// The ground's reflected light: uniform radiance `g` over the lower hemisphere of `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundLight {
    /// Unit normal of the ground's lit side.
    pub normal: Vec3,
    /// `g = albedo E_g / pi`, RGB radiance.
    pub radiance: Vec3,
    /// `normal . x = offset` on the ground.
    pub offset: f32,
}

/// The largest fraction of the ground's light one proxy may hide ([`GroundLight::shadow_log`]):
/// a receiver touching a proxy's contact point stays finite.
pub const MAX_GROUND_SHADOW: f32 = 0.99;

impl GroundLight {
    /// The irradiance the ground gives a point above it with unit normal `n`, unoccluded:
    /// `g pi (1 - n . m) / 2` (the lower hemisphere's projected solid angle).
    #[must_use]
    pub fn irradiance_at(&self, n: Vec3) -> Vec3 {
        self.radiance * (std::f32::consts::FRAC_PI_2 * (1.0 - n.dot(self.normal)))
    }

    /// [`Self::irradiance_at`] in f64.
    #[must_use]
    pub fn irradiance_at_f64(&self, n: DVec3) -> DVec3 {
        self.radiance.as_dvec3() * (PI / 2.0 * (1.0 - n.dot(self.normal.as_dvec3())))
    }

    /// `ln(1 - F)`: the log of the share of the ground's light that the sphere `(center,
    /// radius)` leaves a receiver at `p` with unit normal `n` (module doc), `F` at most
    /// [`MAX_GROUND_SHADOW`]. The shaders sum it over the proxies within the indirect sphere
    /// of influence of `p` (the original spheres: the replacement rules do not apply, a
    /// receiver's own proxy shadows the ground it looks at) and scale
    /// [`Self::irradiance_at`] by the exponential of the sum.
    #[must_use]
    pub fn shadow_log(&self, p: Vec3, n: Vec3, center: Vec3, radius: f32) -> f32 {
        let m = self.normal;
        let height = (m.dot(p) - self.offset).max(0.0);
        let dir = (n - m).try_normalize().unwrap_or(-m);
        let q = p + dir * (height / (-dir.dot(m)).max(1e-3));
        let v = center - q;
        let d2 = v.length_squared().max(1e-12);
        let f = radius * radius / (d2 + height * height) * (v.dot(m) / d2.sqrt()).max(0.0);
        (1.0 - f.min(MAX_GROUND_SHADOW)).ln()
    }

    /// [`Self::shadow_log`] in f64.
    #[must_use]
    pub fn shadow_log_f64(&self, p: DVec3, n: DVec3, center: DVec3, radius: f64) -> f64 {
        let m = self.normal.as_dvec3();
        let height = (m.dot(p) - f64::from(self.offset)).max(0.0);
        let dir = (n - m).try_normalize().unwrap_or(-m);
        let q = p + dir * (height / (-dir.dot(m)).max(1e-3));
        let v = center - q;
        let d2 = v.length_squared().max(1e-24);
        let f = radius * radius / (d2 + height * height) * (v.dot(m) / d2.sqrt()).max(0.0);
        (1.0 - f.min(f64::from(MAX_GROUND_SHADOW))).ln()
    }

    /// `g [s . m < 0]` projected to order 4: the hemisphere cap about `-m` times `g`.
    #[must_use]
    pub fn sh(&self) -> [Vec3; 16] {
        let cap = cap_zh(4, 0.0);
        let y = rotate_zh4_f64(&[cap[0], cap[1], cap[2], cap[3]], -self.normal.as_dvec3());
        y.map(|c| self.radiance * c as f32)
    }
}

/// Nodes per axis of [`cut_below`]'s hemisphere rule: the integrand `L y_k` has degree 6 in
/// the direction, so 4 Gauss nodes in `cos(theta)` and 8 azimuths integrate it exactly over
/// one hemisphere; more resolve the extra `masks`.
const HEMISPHERE_NODES: (usize, usize) = (24, 48);

/// `P4(L(s) [s . m >= 0] prod_k [s . mask_k >= 0])`: the order-4 radiance `sh` (RGB) cut at
/// the horizon of `m` (and of every `masks` normal) and projected to order 4 again, by a
/// Gauss rule over the hemisphere of `m`, exact for a band-limited `L` without masks.
/// Cutting by an order-4 product with the truncated hemisphere instead would ring at the
/// horizon and halve a low sun.
#[must_use]
pub fn cut_below(sh: &[Vec3; 16], m: Vec3, masks: &[Vec3]) -> [Vec3; 16] {
    let m = m.as_dvec3().normalize();
    let (u, v) = m.any_orthonormal_pair();
    let coeffs = sh.map(|c| c.as_dvec3());
    let (nodes, weights) = gauss_legendre(HEMISPHERE_NODES.0);
    let azimuths = HEMISPHERE_NODES.1;
    let mut sum = [DVec3::ZERO; 16];
    for (x, w) in nodes.iter().zip(&weights) {
        let (z, w) = (0.5 * (x + 1.0), 0.5 * w * std::f64::consts::TAU / azimuths as f64);
        let r = (1.0 - z * z).max(0.0).sqrt();
        for k in 0..azimuths {
            let phi = std::f64::consts::TAU * (k as f64 + 0.5) / azimuths as f64;
            let s = m * z + (u * phi.cos() + v * phi.sin()) * r;
            if masks.iter().any(|p| s.dot(p.as_dvec3()) < 0.0) {
                continue;
            }
            let y = sh16_f64(s);
            let l = coeffs.iter().zip(&y).map(|(c, y)| *c * *y).sum::<DVec3>() * w;
            for (acc, y) in sum.iter_mut().zip(y) {
                *acc += l * y;
            }
        }
    }
    sum.map(DVec3::as_vec3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::sh16;
    use crate::quadrature::SphereQuadrature;

    fn eval(sh: &[Vec3; 16], d: DVec3) -> DVec3 {
        sh.iter().zip(sh16_f64(d)).map(|(c, y)| c.as_dvec3() * y).sum()
    }

    /// The closed form of the ground's irradiance against quadrature of `g max(0, N.s)`
    /// over the lower hemisphere, at normals up, sideways, tilted and down.
    #[test]
    fn irradiance_matches_quadrature() {
        let light = GroundLight { normal: Vec3::Y, radiance: Vec3::new(0.3, 0.5, 0.7), offset: 0.0 };
        let rule = SphereQuadrature::gauss(64, 128);
        for n in [Vec3::Y, Vec3::X, Vec3::new(0.3, -0.5, 0.8).normalize(), -Vec3::Y] {
            let nd = n.as_dvec3();
            let exact = rule.integrate(|s| if s.y < 0.0 { nd.dot(s).max(0.0) } else { 0.0 });
            let got = light.irradiance_at_f64(nd);
            assert!((got.x - 0.3 * exact).abs() < 1e-3 * 0.3 * PI, "n {n}: {got} vs {exact}");
            assert!((light.irradiance_at(n).as_dvec3() - got).length() < 1e-5);
        }
        assert_eq!(light.irradiance_at(Vec3::Y), Vec3::ZERO);
    }

    /// The SH of the ground light is the projection of `g` on the lower hemisphere (against a
    /// 64 x 128 Gauss rule, which the horizon's step limits to about 2e-4); straight down and up
    /// it is the step's Legendre series to band 3, `1/2 + 3/4 - 7/16 = 13/16` and `3/16`.
    #[test]
    fn sh_is_the_lower_hemisphere() {
        let light = GroundLight { normal: Vec3::Y, radiance: Vec3::ONE, offset: 0.0 };
        let sh = light.sh();
        let rule = SphereQuadrature::gauss(64, 128);
        for (k, c) in sh.iter().enumerate() {
            let exact = rule.integrate(|s| if s.y < 0.0 { f64::from(sh16(s.as_vec3())[k]) } else { 0.0 });
            assert!((f64::from(c.x) - exact).abs() < 1e-3, "coefficient {k}: {} vs {exact}", c.x);
        }
        assert!((eval(&sh, -DVec3::Y).x - 13.0 / 16.0).abs() < 1e-5);
        assert!((eval(&sh, DVec3::Y).x - 3.0 / 16.0).abs() < 1e-5);
    }

    /// Cutting a constant sky gives the upper hemisphere's projection; cut sky plus ground
    /// light of the same radiance is the constant sky again.
    #[test]
    fn cut_and_ground_add_up() {
        let mut constant = [Vec3::ZERO; 16];
        constant[0] = Vec3::splat((4.0 * PI).sqrt() as f32);
        let up = cut_below(&constant, Vec3::Y, &[]);
        let ground = GroundLight { normal: Vec3::Y, radiance: Vec3::ONE, offset: 0.0 }.sh();
        for (k, ((u, g), c)) in up.iter().zip(&ground).zip(&constant).enumerate() {
            assert!((*u + *g - *c).length() < 1e-4, "coefficient {k}");
        }
    }

    /// The ground shadow: a receiver facing down at the bottom of a sphere resting on the
    /// ground looks at the contact point, fully hidden (clamped to `MAX_GROUND_SHADOW`); one
    /// facing down far above the sphere's top sees the ground under it at the sphere's
    /// projected solid angle; a sphere below the ground point's horizon hides nothing; f32
    /// and f64 agree.
    #[test]
    fn shadow_of_a_sphere_on_the_ground() {
        let light = GroundLight { normal: Vec3::Y, radiance: Vec3::ONE, offset: 0.5 };
        let (c, r) = (Vec3::new(0.0, 1.5, 0.0), 1.0);
        let bottom = light.shadow_log(Vec3::new(0.0, 0.5 + 1e-4, 0.0), -Vec3::Y, c, r);
        assert!((bottom - (1.0 - MAX_GROUND_SHADOW).ln()).abs() < 1e-4, "{bottom}");
        let side = Vec3::new(3.0, 1.5, 0.0);
        let f = 1.0 - light.shadow_log(side, -Vec3::Y, c, r).exp();
        let v = c - Vec3::new(3.0, 0.5, 0.0);
        // Height 1 above the ground: the sphere's solid angle from q, spread as from 1 farther.
        let expected = r * r / (v.length_squared() + 1.0) * v.y / v.length();
        assert!((f - expected).abs() < 1e-5, "{f} vs {expected}");
        let below = light.shadow_log(side, -Vec3::Y, Vec3::new(0.0, -2.0, 0.0), 1.0);
        assert_eq!(below, 0.0);
        let n = Vec3::new(0.6, -0.8, 0.0);
        let (a, b) = (
            light.shadow_log(side, n, c, r),
            light.shadow_log_f64(side.as_dvec3(), n.as_dvec3(), c.as_dvec3(), 1.0),
        );
        assert!((f64::from(a) - b).abs() < 1e-5, "{a} vs {b}");
    }

    #[test]
    fn samples_split_at_the_horizon() {
        let plane = GroundPlane { normal: Vec3::Y, albedo: Vec3::splat(0.5), offset: 0.0 };
        let samples =
            [(DVec3::Y, DVec3::ONE), (-DVec3::Y, DVec3::ONE), (DVec3::new(0.6, 0.8, 0.0), DVec3::ONE)];
        assert_eq!(plane.samples_above(&samples).len(), 2);
        let e = plane.irradiance_from_samples(&samples);
        assert!((e - Vec3::splat(1.8)).length() < 1e-6);
        let light = plane.light(e);
        assert!((light.radiance - Vec3::splat(0.9 / PI as f32)).length() < 1e-6);
    }
}
