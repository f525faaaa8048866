//! The SH glyph of a picked pixel: its occlusion vector `O_p` (PG07 eq. 4, the
//! exponentiated sum of the proxies' log-visibility vectors), the environment lighting `L`
//! and their pointwise product, drawn as small latitude-longitude images.
//!
//! Each function is evaluated on the CPU with `proxygi_core::basis::sh16` on an
//! equirectangular grid in the project's convention (direction `d` maps to `u = 0.5 +
//! atan2(d.x, -d.z) / 2pi`, `v = acos(d.y) / pi`, row 0 at +Y).

use std::f32::consts::PI;

use glam::Vec3;
use proxygi_core::basis::sh16;

use super::colormap::Colormap;

/// Glyph image width in texels (height is half of it).
pub const GLYPH_WIDTH: usize = 96;
/// Glyph image height in texels.
pub const GLYPH_HEIGHT: usize = GLYPH_WIDTH / 2;

/// Unit direction at the centre of texel `(i, j)` of a `width` x `height` lat-long image.
#[must_use]
pub fn direction_of_texel(i: usize, j: usize, width: usize, height: usize) -> Vec3 {
    let u = (i as f32 + 0.5) / width as f32;
    let v = (j as f32 + 0.5) / height as f32;
    let theta = v * PI;
    let phi = (u - 0.5) * 2.0 * PI;
    // Inverse of u = 0.5 + atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi.
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

/// `(u, v)` in `[0, 1]^2` of unit direction `d`.
#[must_use]
pub fn uv_of_direction(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or(Vec3::Y);
    (0.5 + d.x.atan2(-d.z) / (2.0 * PI), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// A scalar order-4 SH function on the lat-long grid, row-major.
#[must_use]
pub fn latlong_scalar(coeffs: &[f32; 16], width: usize, height: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(width * height);
    for j in 0..height {
        for i in 0..width {
            let y = sh16(direction_of_texel(i, j, width, height));
            out.push(y.iter().zip(coeffs).map(|(b, c)| b * c).sum());
        }
    }
    out
}

/// An RGB order-4 SH function on the lat-long grid, row-major.
#[must_use]
pub fn latlong_rgb(coeffs: &[Vec3; 16], width: usize, height: usize) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(width * height);
    for j in 0..height {
        for i in 0..width {
            let y = sh16(direction_of_texel(i, j, width, height));
            out.push(y.iter().zip(coeffs).map(|(b, c)| *b * *c).sum());
        }
    }
    out
}

/// Colours a scalar image over `[lo, hi]` with `map`.
#[must_use]
pub fn scalar_image(
    values: &[f32],
    width: usize,
    height: usize,
    lo: f32,
    hi: f32,
    map: Colormap,
) -> egui::ColorImage {
    let span = if hi > lo { hi - lo } else { 1.0 };
    let pixels = values.iter().map(|v| map.color32((v - lo) / span)).collect();
    egui::ColorImage::new([width, height], pixels)
}

/// Shows a linear RGB image with white at `white` (negative lobes clamp to black).
#[must_use]
pub fn rgb_image(values: &[Vec3], width: usize, height: usize, white: f32) -> egui::ColorImage {
    let scale = if white > 0.0 { 1.0 / white } else { 1.0 };
    let pixels = values
        .iter()
        .map(|v| {
            let c = (*v * scale).clamp(Vec3::ZERO, Vec3::ONE);
            egui::Color32::from(egui::Rgba::from_rgb(c.x, c.y, c.z))
        })
        .collect();
    egui::ColorImage::new([width, height], pixels)
}

/// The three glyph images of one pixel plus the numbers shown beside them.
pub struct Glyph {
    /// `O_p` over `[0, 1]` (SH ringing outside shows clamped).
    pub occlusion: egui::ColorImage,
    /// `L`, white at its maximum.
    pub lighting: egui::ColorImage,
    /// `O_p(s) L(s)`, the lighting the pixel sees, white at `L`'s maximum.
    pub visible: egui::ColorImage,
    /// Range of `O_p` over the grid.
    pub occlusion_range: (f32, f32),
    /// Largest channel of `L` over the grid.
    pub lighting_max: f32,
}

impl Glyph {
    /// Evaluates the glyph of occlusion `o_p` under lighting `l`.
    #[must_use]
    pub fn new(o_p: &[f32; 16], l: &[Vec3; 16]) -> Self {
        let (w, h) = (GLYPH_WIDTH, GLYPH_HEIGHT);
        let occ = latlong_scalar(o_p, w, h);
        let light = latlong_rgb(l, w, h);
        let visible: Vec<Vec3> = occ.iter().zip(&light).map(|(o, l)| *o * *l).collect();
        let lighting_max = light.iter().map(|v| v.max_element()).fold(0.0f32, f32::max);
        let occlusion_range =
            occ.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        Self {
            occlusion: scalar_image(&occ, w, h, 0.0, 1.0, Colormap::Viridis),
            lighting: rgb_image(&light, w, h, lighting_max),
            visible: rgb_image(&visible, w, h, lighting_max),
            occlusion_range,
            lighting_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // f32 trigonometry on unit vectors: a few ulps.
    const TOL: f32 = 1e-5;

    #[test]
    fn texel_directions_invert_the_equirect_mapping() {
        let (w, h) = (16, 8);
        for j in 0..h {
            for i in 0..w {
                let d = direction_of_texel(i, j, w, h);
                assert!((d.length() - 1.0).abs() < TOL);
                let (u, v) = uv_of_direction(d);
                assert!((u - (i as f32 + 0.5) / w as f32).abs() < TOL, "u at ({i}, {j})");
                assert!((v - (j as f32 + 0.5) / h as f32).abs() < TOL, "v at ({i}, {j})");
            }
        }
        // Row 0 is the +Y pole side; the image centre looks down -Z (u = 0.5).
        assert!(direction_of_texel(0, 0, w, h).y > 0.9);
        let centre = uv_of_direction(Vec3::NEG_Z);
        assert!((centre.0 - 0.5).abs() < TOL && (centre.1 - 0.5).abs() < TOL);
    }

    #[test]
    fn evaluates_known_functions() {
        // The constant 1 is sqrt(4 pi) y_00 (PG07 eq. 3); y_10 = 0.4886 z (docs/method.md section 2).
        let mut one = [0.0f32; 16];
        one[0] = (4.0 * PI).sqrt();
        assert!(latlong_scalar(&one, 8, 4).iter().all(|v| (v - 1.0).abs() < TOL));
        let mut z = [0.0f32; 16];
        z[2] = 1.0;
        let (w, h) = (8, 4);
        let values = latlong_scalar(&z, w, h);
        for j in 0..h {
            for i in 0..w {
                let expected = 0.488_602_5 * direction_of_texel(i, j, w, h).z;
                assert!((values[j * w + i] - expected).abs() < TOL);
            }
        }
    }

    #[test]
    fn unoccluded_glyph_shows_the_lighting_unchanged() {
        let mut o_p = [0.0f32; 16];
        o_p[0] = (4.0 * PI).sqrt();
        let mut l = [Vec3::ZERO; 16];
        l[0] = Vec3::new(1.0, 0.5, 0.25);
        l[2] = Vec3::splat(0.3);
        let glyph = Glyph::new(&o_p, &l);
        assert_eq!(glyph.lighting.pixels, glyph.visible.pixels);
        assert!((glyph.occlusion_range.0 - 1.0).abs() < TOL && (glyph.occlusion_range.1 - 1.0).abs() < TOL);
        assert_eq!(glyph.occlusion.size, [GLYPH_WIDTH, GLYPH_HEIGHT]);
    }
}
