//! A built-in analytic sky: a gradient from ground through horizon to zenith plus a sun
//! disk of uniform radiance. It is rendered to an equirect [`EnvImage`] (texels are
//! solid-angle-weighted averages of supersampled radiance, finely near the sun) and that
//! image is projected to SH order 4 by the core's quadrature, so the background and the
//! lighting agree.

use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};
use serde::Deserialize;

use crate::envmap::{environment_from_image, equirect_direction};
use crate::model::{EnvImage, Environment};
use crate::SceneError;

/// Width of the rendered sky image (height is half).
pub const SKY_IMAGE_WIDTH: u32 = 512;

/// Parameters of the analytic sky, as in the scene file's `"sky"` object. Colours are
/// linear RGB radiance except `sun_irradiance`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sky {
    /// Direction toward the sun (need not be normalized; must not be zero).
    pub sun_direction: [f32; 3],
    /// Angular radius of the sun disk, degrees, in (0, 45].
    pub sun_angular_radius_deg: f32,
    /// Irradiance the whole sun disk delivers to a surface facing it; the disk's radiance
    /// is this divided by its solid angle, so the sun's size changes only shadow softness.
    pub sun_irradiance: [f32; 3],
    /// Sky radiance straight up.
    pub zenith: [f32; 3],
    /// Sky radiance at the horizon.
    pub horizon: [f32; 3],
    /// Radiance from below the horizon.
    pub ground: [f32; 3],
}

impl Default for Sky {
    /// A clear afternoon: a warm sun 50 degrees high, a blue sky and a dim ground; the sun
    /// delivers about three quarters of the light on a horizontal surface.
    fn default() -> Self {
        Self {
            sun_direction: [0.45, 0.8, 0.4],
            sun_angular_radius_deg: 2.5,
            sun_irradiance: [3.4, 3.1, 2.7],
            zenith: [0.16, 0.26, 0.52],
            horizon: [0.5, 0.56, 0.66],
            ground: [0.22, 0.2, 0.18],
        }
    }
}

impl Sky {
    /// Checks ranges; `path` names the scene file in errors.
    pub fn validate(&self, path: &Path) -> Result<(), SceneError> {
        let field = |name: &str| format!("environment.sky.{name}");
        let d = Vec3::from(self.sun_direction);
        if !d.is_finite() || d.length() < 1e-6 {
            return Err(SceneError::invalid(
                path,
                field("sun_direction"),
                "must be a finite, non-zero vector",
            ));
        }
        let r = self.sun_angular_radius_deg;
        if !(r.is_finite() && r > 0.0 && r <= 45.0) {
            return Err(SceneError::invalid(
                path,
                field("sun_angular_radius_deg"),
                format!("must be in (0, 45], got {r}"),
            ));
        }
        for (name, c) in [
            ("sun_irradiance", self.sun_irradiance),
            ("zenith", self.zenith),
            ("horizon", self.horizon),
            ("ground", self.ground),
        ] {
            if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(SceneError::invalid(
                    path,
                    field(name),
                    format!("must be finite and >= 0, got {c:?}"),
                ));
            }
        }
        Ok(())
    }

    /// Unit direction toward the sun.
    #[must_use]
    pub fn sun_dir(&self) -> Vec3 {
        Vec3::from(self.sun_direction).normalize()
    }

    /// Solid angle of the sun disk, steradians.
    #[must_use]
    pub fn sun_solid_angle(&self) -> f32 {
        2.0 * std::f32::consts::PI * (1.0 - self.sun_angular_radius_deg.to_radians().cos())
    }

    /// Radiance of the sky gradient alone (no sun) from unit direction `d`.
    #[must_use]
    pub fn sky_radiance(&self, d: Vec3) -> Vec3 {
        let (zenith, horizon, ground) =
            (Vec3::from(self.zenith), Vec3::from(self.horizon), Vec3::from(self.ground));
        if d.y >= 0.0 {
            horizon.lerp(zenith, d.y.sqrt())
        } else {
            // Blend into the ground over the first 6 degrees below the horizon.
            horizon.lerp(ground, (-d.y / 0.1).min(1.0))
        }
    }

    /// Total radiance (sky and sun) from unit direction `d`.
    #[must_use]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let mut l = self.sky_radiance(d);
        if d.dot(self.sun_dir()) >= self.sun_angular_radius_deg.to_radians().cos() {
            l += Vec3::from(self.sun_irradiance) / self.sun_solid_angle();
        }
        l
    }

    /// Renders the sky to an equirect image of `width` x `width / 2` texels. Each texel is
    /// the solid-angle-weighted mean of supersampled radiance over its area: 2 x 2 samples,
    /// 24 x 24 within two texels of the sun disk so its total power is kept.
    #[must_use]
    pub fn render(&self, width: u32) -> EnvImage {
        let (w, h) = (width as usize, (width / 2).max(1) as usize);
        let texel_angle = std::f32::consts::PI / h as f32;
        let near_sun =
            (self.sun_angular_radius_deg.to_radians() + 2.0 * std::f32::consts::SQRT_2 * texel_angle).cos();
        let sun = self.sun_dir();
        let mut pixels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let centre =
                    equirect_direction(Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32));
                let n = if centre.dot(sun) >= near_sun { 24 } else { 2 };
                let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
                for j in 0..n {
                    for i in 0..n {
                        let u = (x as f32 + (i as f32 + 0.5) / n as f32) / w as f32;
                        let v = (y as f32 + (j as f32 + 0.5) / n as f32) / h as f32;
                        let s = (v * std::f32::consts::PI).sin();
                        sum += s * self.radiance(equirect_direction(Vec2::new(u, v)));
                        weight += s;
                    }
                }
                pixels.push((sum / weight).to_array());
            }
        }
        EnvImage { width: w as u32, height: h as u32, pixels }
    }

    /// The sky as an [`Environment`]: rendered at [`SKY_IMAGE_WIDTH`] and projected to SH.
    pub fn environment(&self, path: &Path) -> Result<Environment, SceneError> {
        self.validate(path)?;
        environment_from_image(Arc::new(self.render(SKY_IMAGE_WIDTH)), 1.0, 0.0, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_projected_sun_keeps_its_power_and_direction() {
        let sky = Sky { zenith: [0.0; 3], horizon: [0.0; 3], ground: [0.0; 3], ..Sky::default() };
        let env = sky.environment(Path::new("sky")).unwrap();
        // A source of total irradiance E (radiance times solid angle) has c_00 = E y_00,
        // y_00 = 1 / sqrt(4 pi); the supersampled texels keep the disk's area to ~0.5%.
        let y00 = 0.282_094_8;
        for c in 0..3 {
            let expected = sky.sun_irradiance[c] * y00;
            assert!(
                (env.sh[0][c] / expected - 1.0).abs() < 5e-3,
                "channel {c}: {} vs {expected}",
                env.sh[0][c]
            );
        }
        // Band 1 points at the sun: y_1,-1 = -c y, y_1,0 = c z, y_1,1 = -c x.
        let dir = Vec3::new(-env.sh[3].x, -env.sh[1].x, env.sh[2].x).normalize();
        assert!(dir.dot(sky.sun_dir()) > 0.5f32.to_radians().cos(), "{dir} vs {}", sky.sun_dir());
    }

    #[test]
    fn a_zero_sun_direction_is_rejected() {
        let sky = Sky { sun_direction: [0.0; 3], ..Sky::default() };
        let err = sky.environment(Path::new("scene.json")).unwrap_err();
        assert!(err.to_string().contains("scene.json") && err.to_string().contains("sun_direction"), "{err}");
    }
}
