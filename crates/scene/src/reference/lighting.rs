//! The distant lighting the reference integrates: the environment's radiance per
//! direction, and the unshadowed irradiance that lights the re-radiating surfaces.
//!
//! Radiance comes either from the order-4 SH projection `L` (evaluated as is, with no
//! clamping of negative lobes, so that a comparison with the GPU isolates visibility
//! error from SH truncation error) or from the full-resolution equirect image (nearest
//! texel). Re-radiating surfaces are lit by the unshadowed irradiance
//! `Lhat(n) = (L conv g_cos)(n)` (NOTES.md section 4; PG07 eq. 7 with the clamped-cosine
//! ZH), from the SH in both modes, exactly as the GPU lights its proxies.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::{Mat3, Vec3};
use proxygi_core::basis::sh16;

use crate::model::{EnvImage, Environment};

/// Where the radiance of the environment comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightingMode {
    /// The order-4 SH radiance, evaluated per direction without clamping.
    #[default]
    Sh,
    /// The source equirect image, nearest texel (needs [`Environment::image`]).
    Image,
}

/// The environment requested as an image has none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("image lighting was requested but the environment has no image (it is given as SH)")]
pub struct NoEnvironmentImage;

/// Per-band factors `sqrt(4 pi / (2l + 1)) * g_l` of the convolution with the clamped
/// cosine, whose ZH is `g = [sqrt(pi)/2, sqrt(pi/3), sqrt(5 pi)/8, 0]` (NOTES.md section
/// 8): `pi, 2 pi / 3, pi / 4, 0`. Band 3 of the clamped cosine vanishes, so order-4
/// radiance has order-3 irradiance.
const CLAMPED_COSINE_BAND_FACTORS: [f32; 4] = [PI, 2.0 * PI / 3.0, PI / 4.0, 0.0];

/// The SH of the irradiance `L conv g_cos` from the SH of the radiance `L`.
#[must_use]
pub fn irradiance_sh(radiance: &[Vec3; 16]) -> [Vec3; 16] {
    std::array::from_fn(|i| radiance[i] * CLAMPED_COSINE_BAND_FACTORS[i.isqrt()])
}

/// Evaluates RGB SH coefficients at the unit direction `d`.
#[must_use]
pub fn eval_sh(coefficients: &[Vec3; 16], d: Vec3) -> Vec3 {
    sh16(d).iter().zip(coefficients).map(|(&y, &c)| c * y).sum()
}

/// The equirect texel seen in direction `d` (unit): `u = 0.5 + atan2(x, -z) / 2 pi`,
/// `v = acos(y) / pi`, row 0 at +Y, nearest texel, wrapping in `u`.
#[must_use]
pub fn equirect_texel(image: &EnvImage, d: Vec3) -> Vec3 {
    let u = 0.5 + d.x.atan2(-d.z) / TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    let (w, h) = (image.width as usize, image.height as usize);
    let x = ((u * w as f32).floor() as isize).rem_euclid(w as isize) as usize;
    let y = ((v * h as f32) as usize).min(h - 1);
    Vec3::from_array(image.pixels[y * w + x])
}

/// The environment as the reference sees it.
#[derive(Clone, Debug)]
pub struct Lighting {
    radiance_sh: [Vec3; 16],
    irradiance_sh: [Vec3; 16],
    image: Option<ImageSource>,
}

/// The image, its intensity, and the rotation from world to source directions.
#[derive(Clone, Debug)]
struct ImageSource {
    image: Arc<EnvImage>,
    intensity: f32,
    source_from_world: Mat3,
}

impl Lighting {
    /// Lighting with radiance given by the SH coefficients `radiance` (order 4, RGB).
    #[must_use]
    pub fn from_sh(radiance: [Vec3; 16]) -> Self {
        Self { radiance_sh: radiance, irradiance_sh: irradiance_sh(&radiance), image: None }
    }

    /// A constant environment of radiance `l` in every direction.
    #[must_use]
    pub fn constant(l: Vec3) -> Self {
        let mut sh = [Vec3::ZERO; 16];
        sh[0] = l * (4.0 * PI).sqrt();
        Self::from_sh(sh)
    }

    /// The scene's environment in the given mode. In [`LightingMode::Image`], radiance in
    /// world direction `d` is `intensity * image(R_y(-rotation) d)`: the source is turned
    /// by `rotation_y_deg` about +Y, as its SH [`Environment::sh`] already is.
    ///
    /// # Errors
    /// [`NoEnvironmentImage`] for `Image` mode without an image.
    pub fn from_environment(env: &Environment, mode: LightingMode) -> Result<Self, NoEnvironmentImage> {
        let mut lighting = Self::from_sh(env.sh);
        if mode == LightingMode::Image {
            let image = env.image.clone().ok_or(NoEnvironmentImage)?;
            let source_from_world = Mat3::from_rotation_y(-env.rotation_y_deg.to_radians());
            lighting.image = Some(ImageSource { image, intensity: env.intensity, source_from_world });
        }
        Ok(lighting)
    }

    /// Radiance arriving from direction `d` (unit, pointing away from the receiver).
    #[must_use]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        match &self.image {
            Some(source) => equirect_texel(&source.image, source.source_from_world * d) * source.intensity,
            None => eval_sh(&self.radiance_sh, d),
        }
    }

    /// Unshadowed irradiance `integral L(s) max(0, n.s) ds` at normal `n` (unit), from
    /// the SH (exact for the SH radiance; the SH approximation of the image's).
    #[must_use]
    pub fn unshadowed_irradiance(&self, n: Vec3) -> Vec3 {
        eval_sh(&self.irradiance_sh, n)
    }

    /// The order-4 SH radiance.
    #[must_use]
    pub fn radiance_sh(&self) -> &[Vec3; 16] {
        &self.radiance_sh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use proxygi_core::basis::sh16_f64;
    use proxygi_core::quadrature::SphereQuadrature;

    fn test_sh() -> [Vec3; 16] {
        std::array::from_fn(|i| {
            let k = i as f32;
            Vec3::new(0.9 / (1.0 + k), 0.3 * (k * 1.3).sin(), 0.2 * (k * 0.7).cos()) + Vec3::splat(if i == 0 { 3.0 } else { 0.0 })
        })
    }

    /// The convolution factors against f64 quadrature of `integral L(s) max(0, n.s) ds`.
    /// The clamped cosine is not a polynomial, so the rule is only approximately exact:
    /// 200 x 400 nodes leave an error near 1e-5 relative (the kink at the horizon).
    #[test]
    fn irradiance_matches_quadrature() {
        let sh = test_sh();
        let lighting = Lighting::from_sh(sh);
        let rule = SphereQuadrature::gauss(200, 400);
        for n in [Vec3::Y, Vec3::new(0.4, -0.2, 0.9).normalize(), Vec3::new(-0.8, 0.5, -0.3).normalize()] {
            let nd = n.as_dvec3();
            let exact = DVec3::from_array(std::array::from_fn(|c| {
                rule.integrate(|s| {
                    let l: f64 = sh16_f64(s).iter().zip(&sh).map(|(&y, v)| y * f64::from(v[c])).sum();
                    l * nd.dot(s).max(0.0)
                })
            }));
            let got = lighting.unshadowed_irradiance(n).as_dvec3();
            assert!((got - exact).length() < 1e-4 * exact.length(), "{got} vs {exact}");
        }
    }

    #[test]
    fn constant_environment() {
        let l = Vec3::new(0.5, 1.0, 2.0);
        let lighting = Lighting::constant(l);
        for d in [Vec3::X, -Vec3::Y, Vec3::new(0.6, 0.0, 0.8)] {
            assert!((lighting.radiance(d) - l).length() < 1e-6);
            assert!((lighting.unshadowed_irradiance(d) - l * PI).length() < 1e-5);
        }
    }

    /// Texel centres map back to their own texel; the four axis directions land where the
    /// project's equirect convention puts them.
    #[test]
    fn equirect_mapping() {
        let (w, h) = (8u32, 4u32);
        let pixels = (0..w * h).map(|i| [i as f32, 0.0, 0.0]).collect();
        let image = EnvImage { width: w, height: h, pixels };
        for y in 0..h {
            for x in 0..w {
                let u = (x as f32 + 0.5) / w as f32;
                let v = (y as f32 + 0.5) / h as f32;
                let (theta, phi) = (v * PI, (u - 0.5) * TAU);
                // Inverse of u = 0.5 + atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi.
                let d = Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos());
                assert_eq!(equirect_texel(&image, d).x, (y * w + x) as f32);
            }
        }
        // -Z is the image centre (u = 0.5), +X is u = 0.75, +Y the top row, -Y the bottom.
        let texel = |d: Vec3| equirect_texel(&image, d.normalize()).x as u32;
        assert_eq!(texel(Vec3::new(0.0, -0.1, -1.0)) % w, 4);
        assert_eq!(texel(Vec3::new(1.0, -0.1, 0.0)) % w, 6);
        assert_eq!(texel(Vec3::Y) / w, 0);
        assert_eq!(texel(-Vec3::Y) / w, h - 1);
    }

    #[test]
    fn image_mode_needs_an_image() {
        let env = Environment { sh: test_sh(), image: None, intensity: 1.0, rotation_y_deg: 0.0 };
        assert_eq!(Lighting::from_environment(&env, LightingMode::Image).unwrap_err(), NoEnvironmentImage);
        assert!(Lighting::from_environment(&env, LightingMode::Sh).is_ok());
    }

    /// Rotation and intensity: a world direction sees the source direction turned back
    /// by the rotation, scaled.
    #[test]
    fn image_rotation_and_intensity() {
        let (w, h) = (64u32, 32u32);
        let pixels = (0..w * h).map(|i| [(i % w) as f32, (i / w) as f32, 1.0]).collect();
        let image = Arc::new(EnvImage { width: w, height: h, pixels });
        let env = Environment { sh: test_sh(), image: Some(image.clone()), intensity: 2.0, rotation_y_deg: 90.0 };
        let lighting = Lighting::from_environment(&env, LightingMode::Image).unwrap();
        // Rotating the source by +90 degrees about +Y moves what it had at -Z to -X
        // (R_y(90) maps -Z to -X), so world -X must show the source's -Z texel.
        let d = Vec3::new(-1.0, 0.05, 0.0).normalize();
        let src = Vec3::new(0.0, 0.05, -1.0).normalize();
        assert_eq!(lighting.radiance(d), equirect_texel(&image, src) * 2.0);
    }
}
