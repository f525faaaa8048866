//! Splitting a sun off an environment image (docs/method.md section 5.1): the compact
//! bright source the direct term shades as a directional light ([`proxygi_core::sun`]),
//! leaving the smooth rest of the sky to PG07's order-4 product.
//!
//! The sun is taken from a cone of [`SUN_CONE_DEG`] around the brightest texel: there each
//! texel's luminance above the sky around it (the median luminance of the ring between one and
//! two cone angles) is the sun's, with the texel's colour. Its irradiance `E`, direction (the
//! mean of the excess) and normalized order-4 shape `u` are integrated with each texel's exact
//! solid angle. An image whose excess carries less than [`MIN_SUN_FRACTION`] of its power has
//! no sun to split off.

use glam::{DVec3, Vec3};
use proxygi_core::basis::sh16_f64;
use proxygi_core::project::equirect_direction;
use proxygi_core::sun::Sun;

use crate::model::EnvImage;

/// Half-angle of the cone around the brightest texel the sun is taken from, degrees. The
/// split holds the cosine at the sun's direction across it, an error of about
/// `tan(N, d) sin(angle)` of the sun's part at worst, where the excess fills the cone.
pub const SUN_CONE_DEG: f64 = 8.0;

/// The least fraction of the image's power (luminance times solid angle) a sun must carry.
pub const MIN_SUN_FRACTION: f64 = 0.005;

/// Rec. 709 luminance.
fn luminance(c: [f32; 3]) -> f64 {
    0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2])
}

/// The centre direction and exact solid angle of every texel (row-major).
fn texels(width: usize, height: usize) -> impl Iterator<Item = (DVec3, f64)> {
    let dphi = std::f64::consts::TAU / width as f64;
    (0..height).flat_map(move |row| {
        let angle = |r: usize| (std::f64::consts::PI * r as f64 / height as f64).cos();
        let solid_angle = dphi * (angle(row) - angle(row + 1));
        let v = (row as f64 + 0.5) / height as f64;
        (0..width).map(move |col| (equirect_direction((col as f64 + 0.5) / width as f64, v), solid_angle))
    })
}

/// The sun of the equirect image `image` (unscaled, unrotated: the caller applies the
/// environment's intensity and rotation with [`Sun::scaled`] and [`Sun::rotated`]), or `None`
/// when nothing compact stands out of the sky (see the module docs).
#[must_use]
pub fn extract_sun(image: &EnvImage) -> Option<Sun> {
    let (w, h) = (image.width as usize, image.height as usize);
    if w == 0 || h == 0 || image.pixels.len() != w * h {
        return None;
    }
    let lum: Vec<f64> = image.pixels.iter().map(|&c| luminance(c)).collect();
    let (peak, &peak_lum) = lum.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    if peak_lum <= 0.0 {
        return None;
    }
    let centre = texels(w, h).nth(peak)?.0;
    let (cone, ring) = (SUN_CONE_DEG.to_radians().cos(), (2.0 * SUN_CONE_DEG).to_radians().cos());
    let mut ring_lum: Vec<f64> = texels(w, h)
        .zip(&lum)
        .filter(|((d, _), _)| (ring..cone).contains(&d.dot(centre)))
        .map(|(_, &y)| y)
        .collect();
    ring_lum.sort_by(f64::total_cmp);
    let sky = ring_lum.get(ring_lum.len() / 2).copied().unwrap_or(0.0);

    let (mut power, mut excess_power) = (0.0f64, 0.0f64);
    let (mut irradiance, mut mean_direction) = (DVec3::ZERO, DVec3::ZERO);
    let mut shape = [0.0f64; 16];
    for (((d, omega), &y), c) in texels(w, h).zip(&lum).zip(&image.pixels) {
        power += y * omega;
        if d.dot(centre) < cone || y <= sky {
            continue;
        }
        let fraction = 1.0 - sky / y;
        let excess = y * fraction * omega;
        excess_power += excess;
        irradiance += Vec3::from(*c).as_dvec3() * (fraction * omega);
        mean_direction += d * excess;
        for (s, b) in shape.iter_mut().zip(sh16_f64(d)) {
            *s += b * excess;
        }
    }
    if excess_power < MIN_SUN_FRACTION * power {
        return None;
    }
    Some(Sun {
        direction: mean_direction.normalize().as_vec3(),
        irradiance: irradiance.as_vec3(),
        shape: shape.map(|s| (s / excess_power) as f32),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sky::Sky;

    /// The analytic sky's sun (2.5 degrees, on a sky gradient) comes back with its direction,
    /// its irradiance (to 2%: the texels at the disk's rim mix sun and sky) and a normalized
    /// shape close to `y(d)`.
    #[test]
    fn the_analytic_skys_sun_is_recovered() {
        let sky = Sky::default();
        let image = sky.render(crate::sky::SKY_IMAGE_WIDTH);
        let sun = extract_sun(&image).expect("the default sky has a sun");
        let angle = sun.direction.dot(sky.sun_dir()).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(angle < 0.3, "direction off by {angle} degrees");
        let expected = Vec3::from(sky.sun_irradiance);
        let relative = (sun.irradiance - expected).abs() / expected;
        assert!(relative.max_element() < 0.02, "irradiance {} against {expected}", sun.irradiance);
        assert!(sun.is_valid(1e-4));
        let point = proxygi_core::basis::sh16(sun.direction);
        let off: f32 = sun.shape.iter().zip(&point).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
        assert!(off < 0.01, "shape differs from a point sun's by {off}");
    }

    #[test]
    fn a_uniform_or_black_image_has_no_sun() {
        for value in [0.0, 1.5] {
            let image = EnvImage { width: 64, height: 32, pixels: vec![[value; 3]; 64 * 32] };
            assert_eq!(extract_sun(&image), None);
        }
        assert_eq!(extract_sun(&EnvImage { width: 0, height: 0, pixels: vec![] }), None);
    }

    /// A faint speck (under half a percent of the power) is not a sun.
    #[test]
    fn a_faint_speck_is_not_a_sun() {
        let (w, h) = (128usize, 64usize);
        let mut pixels = vec![[1.0; 3]; w * h];
        pixels[20 * w + 40] = [5.0; 3];
        assert_eq!(extract_sun(&EnvImage { width: w as u32, height: h as u32, pixels }), None);
    }
}
