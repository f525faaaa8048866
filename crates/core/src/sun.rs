//! The sun as a directional light beside the order-4 SH sky (docs/method.md section 5.1).
//!
//! PG07 eq. 10 shades the direct term as `O_p . (H(N) * L)`: the order-4 product of the
//! clamped cosine with the order-4 lighting, a truncated product. An order-4 method can at best
//! reach `O_p . P4[L(s) max(0, N.s)]`, the order-4 projection of the lit cosine itself, and a
//! small bright sun is where the two differ most: its order-4 projection is a broad lobe, and
//! the product of that lobe with `H(N)` is not the projection of the sun times the cosine.
//!
//! Split off, the sun `L_sun` (a few degrees wide) is shaded exactly to order 4 through the
//! occlusion vector:
//!
//! ```text
//! O_p . P4[L_sun(s) max(0, N.s)] ~= E max(0, N.d) (O_p . u),   u = P4[L_sun] / E
//! ```
//!
//! with `E = int L_sun` its irradiance at normal incidence, `d` its direction and `u` its
//! normalized order-4 shape (`y(d)` for a point sun). The only approximation is the cosine held
//! at `N.d` across the sun's disk. The rest of the sky, smooth once the sun is gone, keeps
//! PG07's product. `O_p . u` is the sun's visibility by the order-4 occlusion vector; for
//! `O_p = 1` it is 1, so unshadowed the sun gives `E max(0, N.d)`. It is clamped to `[0, 1]`
//! where it lights ([`Sun::irradiance_at`]): in a shadow's core the order-4 vector rings below
//! 0, and the sun would light negatively.

use glam::{DMat3, DVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::basis::{sh16, SQRT_4PI};
use crate::rotation::ShRotation;

/// How the direct term lights with the environment's sun.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SunModel {
    /// PG07 eq. 10: the sun stays in the order-4 SH lighting, shaded by its product with
    /// `H(N)`.
    Sh,
    /// Split off the environment image as a directional light, shaded through the occlusion
    /// vector (this module); the default, chosen with `proxygi accuracy`.
    #[default]
    Directional,
}

crate::impl_choice!(SunModel {
    Sh => ("sh", "in the SH (PG07)", "PG07: the sun stays in the order-4 SH lighting."),
    Directional => ("directional", "directional light", "The sun is split off the environment image as a directional light, shadowed through the occlusion vector (docs/method.md 5.1)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(SunModel);

/// A sun split off an environment: direction, irradiance and normalized order-4 shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Unit direction toward the sun.
    pub direction: Vec3,
    /// `E = int L_sun(s) ds` (RGB): the irradiance it gives a surface facing it, unshadowed.
    pub irradiance: Vec3,
    /// `u = P4[L_sun] / E` (of the sun's luminance): its order-4 shape, with
    /// `1 . u = sqrt(4 pi) u_0 = 1`; `y(d)` for a point sun.
    pub shape: [f32; 16],
}

impl Sun {
    /// A point sun (a delta of irradiance `irradiance`) toward `direction` (normalized here).
    #[must_use]
    pub fn point(direction: Vec3, irradiance: Vec3) -> Self {
        let direction = direction.normalize();
        Self { direction, irradiance, shape: sh16(direction) }
    }

    /// The sun's order-4 radiance `E u` (RGB per coefficient): what it adds to the sky's SH.
    #[must_use]
    pub fn sh(&self) -> [Vec3; 16] {
        self.shape.map(|u| self.irradiance * u)
    }

    /// The same sun with its irradiance scaled by `scale`.
    #[must_use]
    pub fn scaled(&self, scale: f32) -> Self {
        Self { irradiance: self.irradiance * scale, ..*self }
    }

    /// The same sun turned by the rotation `r` (direction and shape).
    #[must_use]
    pub fn rotated(&self, r: DMat3) -> Self {
        Self {
            direction: (r * self.direction.as_dvec3()).normalize().as_vec3(),
            irradiance: self.irradiance,
            shape: ShRotation::new(4, r).apply16(&self.shape),
        }
    }

    /// Its visibility through an order-4 occlusion vector, `O . u` (1 for `O = 1`).
    #[must_use]
    pub fn visibility(&self, occlusion: &[f32; 16]) -> f32 {
        occlusion.iter().zip(&self.shape).map(|(o, u)| o * u).sum()
    }

    /// The direct irradiance it gives a receiver of normal `n` with a sun visibility `visibility`
    /// (`O . u`): `E max(0, N.d) clamp(visibility, 0, 1)`. The clamp keeps the order-4
    /// visibility's ringing, which can dip below 0 in a shadow core, from lighting negatively;
    /// the true visibility lies in `[0, 1]`.
    #[must_use]
    pub fn irradiance_at(&self, n: Vec3, visibility: f32) -> Vec3 {
        self.irradiance * (n.dot(self.direction).max(0.0) * visibility.clamp(0.0, 1.0))
    }

    /// [`Self::visibility`] in f64.
    #[must_use]
    pub fn visibility_f64(&self, occlusion: &[f64; 16]) -> f64 {
        occlusion.iter().zip(&self.shape).map(|(o, u)| o * f64::from(*u)).sum()
    }

    /// [`Self::irradiance_at`] in f64.
    #[must_use]
    pub fn irradiance_at_f64(&self, n: DVec3, visibility: f64) -> DVec3 {
        self.irradiance.as_dvec3() * (n.dot(self.direction.as_dvec3()).max(0.0) * visibility.clamp(0.0, 1.0))
    }

    /// Whether the shape is normalized (`1 . u = 1` within `tolerance`), finite throughout.
    #[must_use]
    pub fn is_valid(&self, tolerance: f32) -> bool {
        let finite = self.direction.is_finite()
            && self.irradiance.is_finite()
            && self.shape.iter().all(|u| u.is_finite());
        finite && ((SQRT_4PI as f32) * self.shape[0] - 1.0).abs() <= tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::sh16_f64;

    #[test]
    fn a_point_sun_is_seen_fully_without_occluders() {
        let sun = Sun::point(Vec3::new(0.3, 0.8, -0.2), Vec3::new(3.0, 2.0, 1.0));
        let mut one = [0.0; 16];
        one[0] = SQRT_4PI as f32;
        assert!((sun.visibility(&one) - 1.0).abs() < 1e-6);
        assert!(sun.is_valid(1e-6));
        let n = Vec3::Y;
        let expected = sun.irradiance * n.dot(sun.direction);
        assert!((sun.irradiance_at(n, 1.0) - expected).length() < 1e-6);
        assert_eq!(sun.irradiance_at(-n, 1.0), Vec3::ZERO);
    }

    /// `O . u` is the order-4 occlusion function evaluated at the sun (a point sun): checked
    /// against the SH expansion of a known occlusion evaluated by quadrature-free summation,
    /// and the same after turning both by one rotation.
    #[test]
    fn visibility_is_the_occlusion_at_the_sun_and_turns_with_it() {
        let occlusion: [f32; 16] = std::array::from_fn(|k| if k == 0 { 2.5 } else { 0.3 - 0.04 * k as f32 });
        let d = Vec3::new(-0.4, 0.7, 0.6).normalize();
        let sun = Sun::point(d, Vec3::ONE);
        let y = sh16(d);
        let expected: f32 = occlusion.iter().zip(&y).map(|(o, y)| o * y).sum();
        assert!((sun.visibility(&occlusion) - expected).abs() < 1e-5);

        let r = DMat3::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 1.1);
        let turned = sun.rotated(r);
        let occlusion_turned = ShRotation::new(4, r).apply16(&occlusion);
        assert!((turned.visibility(&occlusion_turned) - sun.visibility(&occlusion)).abs() < 1e-5);
        assert!((turned.direction - (r * d.as_dvec3()).as_vec3()).length() < 1e-6);
        assert!(turned.is_valid(1e-5));
    }

    /// `f` integrated over a cap of half-angle `half_angle` about `d` (Gauss-Legendre in the
    /// polar angle, 64 azimuths; exact enough for the smooth integrands here).
    fn cap_integral(d: DVec3, half_angle: f64, f: impl Fn(DVec3) -> f64) -> f64 {
        let (nodes, weights) = crate::quadrature::gauss_legendre(24);
        let frame = glam::DQuat::from_rotation_arc(DVec3::Z, d);
        let mut sum = 0.0;
        for (x, w) in nodes.iter().zip(&weights) {
            let theta = 0.5 * half_angle * (x + 1.0);
            for k in 0..64 {
                let phi = std::f64::consts::TAU * (f64::from(k) + 0.5) / 64.0;
                let s = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
                let area = 0.5 * half_angle * w * theta.sin() * std::f64::consts::TAU / 64.0;
                sum += area * f(frame * s);
            }
        }
        sum
    }

    /// The split's claim: `E max(0, N.d) (O . u)` is the order-4 projection of the sun times
    /// the cosine, dotted with `O`, up to the cosine's variation across the disk. Checked by
    /// quadrature over a 3-degree cap sun, whose shape is projected by the same rule, against
    /// that bound: the cosine varies by about `tan(N, d) sin(3 deg)` of its value.
    #[test]
    fn the_split_sun_matches_the_projected_lit_cosine() {
        let d = DVec3::new(0.2, 0.9, 0.3).normalize();
        let half_angle = 3f64.to_radians();
        let e = cap_integral(d, half_angle, |_| 1.0);
        let closed_form = std::f64::consts::TAU * (1.0 - half_angle.cos());
        assert!((e - closed_form).abs() < 1e-9 * closed_form);
        let shape: [f32; 16] =
            std::array::from_fn(|k| (cap_integral(d, half_angle, |s| sh16_f64(s)[k]) / e) as f32);
        let sun = Sun { direction: d.as_vec3(), irradiance: Vec3::splat(e as f32), shape };
        assert!(sun.is_valid(1e-5));
        let occlusion: [f64; 16] = std::array::from_fn(|k| if k == 0 { 2.0 } else { 0.25 - 0.03 * k as f64 });
        for n in [DVec3::Y, DVec3::new(0.6, 0.5, -0.2).normalize(), DVec3::new(0.9, 0.1, 0.2).normalize()] {
            let exact = cap_integral(d, half_angle, |s| {
                let y = sh16_f64(s);
                n.dot(s).max(0.0) * y.iter().zip(&occlusion).map(|(y, o)| y * o).sum::<f64>()
            });
            let split = sun.irradiance_at_f64(n, sun.visibility_f64(&occlusion)).x;
            let tangent = n.dot(d).acos().tan();
            let bound = 1.5 * tangent * half_angle.sin() * exact.abs() + 1e-7;
            assert!((split - exact).abs() <= bound, "n {n}: split {split}, exact {exact}, bound {bound}");
        }
    }
}
