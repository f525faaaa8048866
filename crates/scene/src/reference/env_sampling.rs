//! Importance sampling of an equirect environment image, for the direct term in
//! [`super::LightingMode::Image`]: a small bright sun makes cosine sampling alone
//! hopelessly noisy, so the estimator also draws directions in proportion to the image's
//! luminance and combines both strategies with the balance heuristic (Veach 1997, ch. 9).
//!
//! Texel `(x, y)` is drawn with probability proportional to the luminance of the
//! bilinear radiance integrated over the texel, times `sin(theta_y)` (its solid angle),
//! then a point uniform in its `(u, v)` rectangle. Since
//! `ds = 2 pi^2 sin(theta) du dv`, the density over directions is
//! `pdf(s) = P(texel) * W * H / (2 pi^2 sin(theta))`.

use std::f32::consts::PI;

use glam::{Quat, Vec2, Vec3};

use crate::envmap::{equirect_direction, equirect_uv};
use crate::model::Environment;

/// A sampling distribution over the directions of an environment's image.
#[derive(Clone, Debug)]
pub struct EnvSampler {
    width: usize,
    height: usize,
    /// Cumulative row probabilities, `height + 1` entries from 0 to 1.
    rows: Vec<f64>,
    /// Per row, cumulative column probabilities within the row, `width + 1` entries each.
    columns: Vec<f64>,
    /// Probability of each texel.
    texel_probability: Vec<f32>,
    source_from_world: Quat,
    world_from_source: Quat,
}

/// Rec. 709 luminance.
fn luminance(c: [f32; 3]) -> f64 {
    f64::from(0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2])
}

/// Index of the interval of `cdf` (ascending, first 0, last 1) that holds `u`, skipping
/// empty intervals.
fn find_interval(cdf: &[f64], u: f64) -> usize {
    let n = cdf.len() - 1;
    // First entry strictly greater than u, minus one: an interval of positive width.
    cdf.partition_point(|&c| c <= u).clamp(1, n) - 1
}

impl EnvSampler {
    /// The distribution of `env`'s image (with its rotation), or `None` when there is no
    /// image or it is black.
    #[must_use]
    pub fn new(env: &Environment) -> Option<Self> {
        let image = env.image.as_ref()?;
        let (width, height) = (image.width as usize, image.height as usize);
        let lum: Vec<f64> = image.pixels.iter().map(|&c| luminance(c).max(0.0)).collect();
        // The radiance is the bilinear reconstruction: its integral over a texel takes
        // 3/4 x 3/4 of the texel's own value and 1/8 of each neighbour's per axis (a tent
        // of half-width one texel, integrated over the texel). Weighting by that keeps
        // the density high wherever a bright texel's tent reaches.
        const TENT: [(isize, f64); 3] = [(-1, 0.125), (0, 0.75), (1, 0.125)];
        let mut weights = Vec::with_capacity(width * height);
        for y in 0..height {
            let sin_theta = ((y as f64 + 0.5) / height as f64 * std::f64::consts::PI).sin();
            for x in 0..width {
                let mut w = 0.0;
                for (dy, ky) in TENT {
                    let yy = (y as isize + dy).clamp(0, height as isize - 1) as usize;
                    for (dx, kx) in TENT {
                        let xx = (x as isize + dx).rem_euclid(width as isize) as usize;
                        w += kx * ky * lum[yy * width + xx];
                    }
                }
                weights.push(w * sin_theta);
            }
        }
        let total: f64 = weights.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        let mut rows = Vec::with_capacity(height + 1);
        let mut columns = Vec::with_capacity(height * (width + 1));
        let mut acc = 0.0;
        rows.push(0.0);
        for row in weights.chunks_exact(width) {
            let row_sum: f64 = row.iter().sum();
            acc += row_sum;
            rows.push(acc / total);
            let mut col_acc = 0.0;
            columns.push(0.0);
            for &w in row {
                col_acc += w;
                // An empty row is never chosen; give it a uniform CDF anyway.
                columns.push(if row_sum > 0.0 { col_acc / row_sum } else { 0.0 });
            }
            if row_sum <= 0.0 {
                let start = columns.len() - width - 1;
                for (k, c) in columns[start..].iter_mut().enumerate() {
                    *c = k as f64 / width as f64;
                }
            }
            *columns.last_mut().expect("a row has at least one column") = 1.0;
        }
        *rows.last_mut().expect("the image has at least one row") = 1.0;
        let texel_probability = weights.iter().map(|w| (w / total) as f32).collect();
        let source_from_world = Quat::from_rotation_y(-env.rotation_y_deg.to_radians());
        Some(Self {
            width,
            height,
            rows,
            columns,
            texel_probability,
            source_from_world,
            world_from_source: source_from_world.inverse(),
        })
    }

    /// Draws a world direction from the unit-square sample `u`; returns it with its
    /// density over solid angle (0 at the poles, where the sample is useless).
    #[must_use]
    pub fn sample(&self, u: [f32; 2]) -> (Vec3, f32) {
        let (u0, u1) = (f64::from(u[0]), f64::from(u[1]));
        let y = find_interval(&self.rows, u0);
        let fy = (u0 - self.rows[y]) / (self.rows[y + 1] - self.rows[y]);
        let cdf = &self.columns[y * (self.width + 1)..(y + 1) * (self.width + 1)];
        let x = find_interval(cdf, u1);
        let fx = (u1 - cdf[x]) / (cdf[x + 1] - cdf[x]);
        // Reuse the position within the chosen intervals as the point within the texel.
        let uv = Vec2::new(
            ((x as f64 + fx.clamp(0.0, 1.0)) / self.width as f64) as f32,
            ((y as f64 + fy.clamp(0.0, 1.0)) / self.height as f64) as f32,
        );
        let source = equirect_direction(uv);
        let pdf = self.density(self.texel_probability[y * self.width + x], uv.y);
        (self.world_from_source * source, pdf)
    }

    /// Density over solid angle of drawing world direction `d` (unit).
    #[must_use]
    pub fn pdf(&self, d: Vec3) -> f32 {
        let uv = equirect_uv(self.source_from_world * d);
        let x = ((uv.x * self.width as f32).floor() as isize).rem_euclid(self.width as isize) as usize;
        let y = ((uv.y * self.height as f32) as usize).min(self.height - 1);
        self.density(self.texel_probability[y * self.width + x], uv.y)
    }

    fn density(&self, probability: f32, v: f32) -> f32 {
        let sin_theta = (v * PI).sin();
        if sin_theta <= 1e-6 {
            return 0.0;
        }
        probability * (self.width * self.height) as f32 / (2.0 * PI * PI * sin_theta)
    }
}

/// An environment image with a sun, for the reference's tests: one texel of 64 x 32 at 5000
/// against a sky near 0.5 (about 88% of the irradiance-relevant luminance), turned by
/// `rotation` degrees.
#[cfg(test)]
pub(super) fn sunny_environment(rotation: f32) -> Environment {
    let (w, h) = (64u32, 32u32);
    let pixels = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let sun = if (x, y) == (40, 9) { 5000.0 } else { 0.0 };
            [0.3 + sun, 0.4 + sun, 0.6 + 0.2 * (y as f32 / h as f32) + sun]
        })
        .collect();
    let image = std::sync::Arc::new(crate::model::EnvImage { width: w, height: h, pixels });
    crate::envmap::environment_from_image(image, 1.0, rotation, std::path::Path::new("sun.exr")).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::sampling::{item_rng, StratifiedSquare};

    /// The density integrates to 1 over the sphere: a midpoint rule with 4 x 4 nodes per
    /// texel, laid out in the source image and turned into the world, integrates the
    /// texel-wise constant `pdf * sin(theta)` exactly, so only rounding remains (1e-4;
    /// a wrong rotation or texel lookup moves the sun's mass and fails by far more).
    /// Sampled densities equal `pdf` at the sample, and the samples find the sun.
    #[test]
    fn density_is_normalised_and_consistent() {
        let env = sunny_environment(25.0);
        let sampler = EnvSampler::new(&env).unwrap();
        let (nu, nv) = (64 * 4, 32 * 4);
        let world_from_source = Quat::from_rotation_y(25f32.to_radians());
        let mut total = 0.0f64;
        for j in 0..nv {
            for i in 0..nu {
                let uv = Vec2::new((i as f32 + 0.5) / nu as f32, (j as f32 + 0.5) / nv as f32);
                let d = world_from_source * equirect_direction(uv);
                let weight = (uv.y * PI).sin() * (2.0 * PI / nu as f32) * (PI / nv as f32);
                total += f64::from(sampler.pdf(d) * weight);
            }
        }
        assert!((total - 1.0).abs() < 1e-4, "{total}");
        let mut rng = item_rng(51, 0);
        let mut strata = StratifiedSquare::new(2000);
        let (mut near_sun, mut mismatches) = (0, 0);
        while let Some(u) = strata.next_sample(&mut rng) {
            let (d, pdf) = sampler.sample(u);
            assert!((d.length() - 1.0).abs() < 1e-5);
            // The lookup of a point inside the drawn texel finds that texel again, except
            // for points that round onto a texel edge.
            mismatches += usize::from((pdf - sampler.pdf(d)).abs() > 1e-3 * pdf);
            let uv = equirect_uv(world_from_source.inverse() * d);
            near_sun += usize::from((uv.x * 64.0) as u32 == 40 && (uv.y * 32.0) as u32 == 9);
        }
        assert!(mismatches <= 20, "{mismatches} of 2000 samples changed texel");
        // The sun's tent holds 88% of the weighted mass (5000 * sin(theta) = 4015 against
        // 522 for the sky), 0.75^2 of it in the sun texel itself: 49.8%, so expect
        // 996 +- 22 of 2000 samples there.
        assert!((930..1060).contains(&near_sun), "{near_sun} of 2000 samples in the sun texel");
    }
}
