//! The distant lighting the reference integrates: the environment's radiance per
//! direction, and the unshadowed irradiance that lights the re-radiating surfaces.
//!
//! Radiance comes either from the order-4 SH projection `L` (evaluated as is, with no
//! clamping of negative lobes, so that a comparison with the GPU isolates visibility
//! error from SH truncation error) or from the environment's source image
//! ([`Environment::image_radiance`]: bilinear, intensity and rotation applied).
//! Re-radiating surfaces are lit by the unshadowed irradiance `Lhat(n) = (L conv
//! g_cos)(n)` (PG07 eq. 7 with the clamped-cosine ZH; docs/method.md section 6), from the SH in
//! both modes, exactly as the GPU lights its proxies.

use glam::{DVec3, Vec3};
use proxygi_core::basis::sh16;
use proxygi_core::zonal::{clamped_cosine_zh, convolve};

use super::env_sampling::EnvSampler;
use crate::model::Environment;

/// Where the radiance of the environment comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightingMode {
    /// The order-4 SH radiance, evaluated per direction without clamping.
    #[default]
    Sh,
    /// The source equirect image (needs [`Environment::image`]).
    Image,
}

proxygi_core::impl_choice!(LightingMode {
    Sh => ("sh", "order-4 SH", "The environment's order-4 SH radiance, what the GPU sees."),
    Image => ("image", "environment image", "The full-resolution environment image."),
});
#[cfg(feature = "clap")]
proxygi_core::impl_value_enum!(LightingMode);

/// The environment requested as an image has none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("image lighting was requested but the environment has no image (it is given as SH)")]
pub struct NoEnvironmentImage;

/// The SH of the irradiance `L conv g_cos` from the SH of the radiance `L` (per band
/// `pi, 2 pi / 3, pi / 4, 0`).
#[must_use]
pub fn irradiance_sh(radiance: &[Vec3; 16]) -> [Vec3; 16] {
    let wide: Vec<DVec3> = radiance.iter().map(|c| c.as_dvec3()).collect();
    let convolved = convolve(&wide, &clamped_cosine_zh(4));
    std::array::from_fn(|i| convolved[i].as_vec3())
}

/// Evaluates RGB SH coefficients at the unit direction `d`.
#[must_use]
pub fn eval_sh(coefficients: &[Vec3; 16], d: Vec3) -> Vec3 {
    sh16(d).iter().zip(coefficients).map(|(&y, &c)| c * y).sum()
}

/// The environment as the reference sees it.
#[derive(Clone, Debug)]
pub struct Lighting {
    radiance_sh: [Vec3; 16],
    irradiance_sh: [Vec3; 16],
    /// The environment whose image gives the radiance, in [`LightingMode::Image`].
    image: Option<Environment>,
    /// Importance sampling of that image (`None` for SH lighting or a black image).
    sampler: Option<EnvSampler>,
}

impl Lighting {
    /// Lighting with radiance given by the SH coefficients `radiance` (order 4, RGB).
    #[must_use]
    pub fn from_sh(radiance: [Vec3; 16]) -> Self {
        Self { radiance_sh: radiance, irradiance_sh: irradiance_sh(&radiance), image: None, sampler: None }
    }

    /// A constant environment of radiance `l` in every direction.
    #[must_use]
    pub fn constant(l: Vec3) -> Self {
        let mut sh = [Vec3::ZERO; 16];
        sh[0] = l * (4.0 * std::f32::consts::PI).sqrt();
        Self::from_sh(sh)
    }

    /// The scene's environment in the given mode.
    ///
    /// # Errors
    /// [`NoEnvironmentImage`] for `Image` mode without an image.
    pub fn from_environment(env: &Environment, mode: LightingMode) -> Result<Self, NoEnvironmentImage> {
        let mut lighting = Self::from_sh(env.sh);
        if mode == LightingMode::Image {
            if env.image.is_none() {
                return Err(NoEnvironmentImage);
            }
            lighting.image = Some(env.clone());
            lighting.sampler = EnvSampler::new(env);
        }
        Ok(lighting)
    }

    /// Radiance arriving from direction `d` (unit, pointing away from the receiver).
    #[must_use]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        self.image
            .as_ref()
            .and_then(|env| env.image_radiance(d))
            .unwrap_or_else(|| eval_sh(&self.radiance_sh, d))
    }

    /// Unshadowed irradiance `integral L(s) max(0, n.s) ds` at normal `n` (unit), from
    /// the SH (exact for the SH radiance; the SH approximation of the image's).
    #[must_use]
    pub fn unshadowed_irradiance(&self, n: Vec3) -> Vec3 {
        eval_sh(&self.irradiance_sh, n)
    }

    /// The image's importance sampler, when the radiance comes from an image.
    pub(crate) fn sampler(&self) -> Option<&EnvSampler> {
        self.sampler.as_ref()
    }

    /// The order-4 SH radiance.
    #[must_use]
    pub fn radiance_sh(&self) -> &[Vec3; 16] {
        &self.radiance_sh
    }
}

#[cfg(test)]
mod tests {
    use std::f32::consts::PI;
    use std::path::Path;
    use std::sync::Arc;

    use super::*;
    use crate::envmap::environment_from_image;
    use crate::model::EnvImage;
    use proxygi_core::basis::sh16_f64;
    use proxygi_core::quadrature::SphereQuadrature;

    fn test_sh() -> [Vec3; 16] {
        std::array::from_fn(|i| {
            let k = i as f32;
            let dc = if i == 0 { 3.0 } else { 0.0 };
            Vec3::new(0.9 / (1.0 + k), 0.3 * (k * 1.3).sin(), 0.2 * (k * 0.7).cos()) + Vec3::splat(dc)
        })
    }

    /// The convolution against f64 quadrature of `integral L(s) max(0, n.s) ds`. The
    /// clamped cosine is not a polynomial, so the product rule is only approximately
    /// exact: 200 x 400 nodes leave an error near 1e-5 relative (the kink at the horizon).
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

    #[test]
    fn image_mode_needs_an_image() {
        let env = Environment { sh: test_sh(), image: None, sun: None, intensity: 1.0, rotation_y_deg: 0.0 };
        assert_eq!(Lighting::from_environment(&env, LightingMode::Image).unwrap_err(), NoEnvironmentImage);
        assert!(Lighting::from_environment(&env, LightingMode::Sh).is_ok());
    }

    /// Image and SH modes describe the same environment: projecting the image-mode
    /// radiance (rotated, scaled) onto SH gives back `Environment::sh`. The image is a
    /// smooth band-limited pattern plus a bright blob, rotated by 70 degrees; quadrature
    /// (96 x 192 nodes) of the bilinear lookup and the loader's per-texel projection
    /// differ by discretisation only: 1% of the DC term.
    #[test]
    fn image_mode_agrees_with_the_environment_sh() {
        let (w, h) = (128u32, 64u32);
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                let (phi, theta) = (x / w as f32 * 2.0 * PI, y / h as f32 * PI);
                let blob = (-((phi - 1.0).powi(2) + (theta - 1.0).powi(2)) * 4.0).exp();
                [1.0 + 0.5 * theta.cos() + 3.0 * blob, 0.5 + 0.3 * phi.sin() * theta.sin(), 0.2 + blob]
            })
            .collect();
        let image = Arc::new(EnvImage { width: w, height: h, pixels });
        let env = environment_from_image(image, 1.5, 70.0, Path::new("test.exr")).unwrap();
        let lighting = Lighting::from_environment(&env, LightingMode::Image).unwrap();
        let rule = SphereQuadrature::gauss(96, 192);
        let tolerance = 0.01 * env.sh[0].length();
        for (i, expected) in env.sh.iter().enumerate() {
            let projected = DVec3::from_array(std::array::from_fn(|c| {
                rule.integrate(|s| f64::from(lighting.radiance(s.as_vec3())[c]) * sh16_f64(s)[i])
            }));
            let err = (projected.as_vec3() - *expected).length();
            assert!(err < tolerance, "coefficient {i}: {projected} vs {expected}");
        }
    }
}
