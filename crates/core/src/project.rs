//! Projection of spherical functions onto the SH basis, `f_lm = integral f(s) y_lm(s) ds`, and
//! evaluation `f(s) = sum f_lm y_lm(s)` (PG07 eq. 5-6); equirectangular environment
//! maps; windows against ringing.
//!
//! Equirect convention (whole project): direction `d` maps to
//! `u = 0.5 + atan2(d.x, -d.z)/(2 pi)`, `v = acos(d.y)/pi`, row 0 at the top (+Y), so the image
//! centre looks down -Z.

use crate::basis::{order_from_len, sh_eval, MAX_ORDER};
use crate::quadrature::SphereQuadrature;
use glam::DVec3;
use std::f64::consts::{PI, TAU};
use std::ops::Mul;

/// Projects `f` to order `order` with the rule `quad` (exact when `quad` is exact for the
/// degree of `f` times `y_lm`).
///
/// # Panics
/// If `order > MAX_ORDER`.
#[must_use]
pub fn project(order: usize, quad: &SphereQuadrature, f: impl Fn(DVec3) -> f64) -> Vec<f64> {
    project_values(order, quad, f)
}

/// [`project`] for an RGB function.
///
/// # Panics
/// If `order > MAX_ORDER`.
#[must_use]
pub fn project_rgb(order: usize, quad: &SphereQuadrature, f: impl Fn(DVec3) -> DVec3) -> Vec<DVec3> {
    project_values(order, quad, f)
}

/// `sum_q w_q f(d_q) y_i(d_q)` for values of any type that scale by a weight and add: the
/// quadrature projection of [`project`] and [`project_rgb`].
fn project_values<T>(order: usize, quad: &SphereQuadrature, f: impl Fn(DVec3) -> T) -> Vec<T>
where
    T: Copy + Default + std::ops::AddAssign + std::ops::Mul<f64, Output = T>,
{
    let mut out = vec![T::default(); order * order];
    let mut y = vec![0.0; order * order];
    for (&d, &w) in quad.dirs.iter().zip(&quad.weights) {
        sh_eval(order, d, &mut y);
        let v = f(d) * w;
        for (o, y) in out.iter_mut().zip(&y) {
            *o += v * *y;
        }
    }
    out
}

/// `sum_i coeffs[i] y_i(d)`; the order is `sqrt(coeffs.len())`.
///
/// # Panics
/// If the length is not a square or the order exceeds [`MAX_ORDER`].
#[must_use]
pub fn eval(coeffs: &[f64], d: DVec3) -> f64 {
    let order = order_from_len(coeffs.len());
    let mut y = vec![0.0; coeffs.len()];
    sh_eval(order, d, &mut y);
    coeffs.iter().zip(&y).map(|(c, y)| c * y).sum()
}

/// [`eval`] for RGB coefficients.
///
/// # Panics
/// As [`eval`].
#[must_use]
pub fn eval_rgb(coeffs: &[DVec3], d: DVec3) -> DVec3 {
    let order = order_from_len(coeffs.len());
    let mut y = vec![0.0; coeffs.len()];
    sh_eval(order, d, &mut y);
    coeffs.iter().zip(&y).map(|(c, y)| *c * *y).sum()
}

/// Unit direction of equirect coordinates `(u, v)` in `[0, 1]^2`: `theta = pi v` from +Y,
/// `phi = 2 pi (u - 0.5)` with `atan2(d.x, -d.z) = phi`.
#[must_use]
pub fn equirect_direction(u: f64, v: f64) -> DVec3 {
    let (theta, phi) = (PI * v, TAU * (u - 0.5));
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    DVec3::new(st * sp, ct, -st * cp)
}

/// Equirect coordinates `(u, v)` of the unit vector `d` (inverse of [`equirect_direction`];
/// `u` lies in `[0, 1]`, both ends being the +Z seam).
#[must_use]
pub fn direction_to_equirect(d: DVec3) -> (f64, f64) {
    (0.5 + d.x.atan2(-d.z) / TAU, d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// Projects a `width x height` equirect image to order `order`, f64 accumulation.
/// `texel(column, row)` returns the RGB value of a texel; row 0 is the top (+Y).
///
/// Each texel is sampled at its centre and weighted by its exact solid angle,
/// `dphi (cos theta_top - cos theta_bottom)` with `dphi = 2 pi / width`, so the weights sum to
/// `4 pi` exactly (constant images project exactly).
///
/// # Panics
/// If `order > MAX_ORDER` or the image is empty.
#[must_use]
pub fn project_equirect(
    order: usize,
    width: usize,
    height: usize,
    texel: impl Fn(usize, usize) -> [f32; 3],
) -> Vec<DVec3> {
    assert!(order <= MAX_ORDER, "order {order} exceeds {MAX_ORDER}");
    assert!(width > 0 && height > 0, "empty equirect image");
    let mut out = vec![DVec3::ZERO; order * order];
    let mut y = vec![0.0; order * order];
    let dphi = TAU / width as f64;
    for row in 0..height {
        let top = (PI * row as f64 / height as f64).cos();
        let bottom = (PI * (row + 1) as f64 / height as f64).cos();
        let w = dphi * (top - bottom);
        let v = (row as f64 + 0.5) / height as f64;
        for col in 0..width {
            let d = equirect_direction((col as f64 + 0.5) / width as f64, v);
            sh_eval(order, d, &mut y);
            let t = texel(col, row);
            let value = w * DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2]));
            for (o, y) in out.iter_mut().zip(&y) {
                *o += value * *y;
            }
        }
    }
    out
}

/// Band weights that reduce ringing (Gibbs oscillation) of a truncated expansion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// Leave the coefficients unchanged.
    None,
    /// Hann window: band `l` scaled by `(1 + cos(pi l / width)) / 2` for `l < width`, by 0
    /// beyond (Sloan, *Stupid Spherical Harmonics Tricks*, 2008). `width` is usually the
    /// order, or a little more to soften less.
    Hann {
        /// Band at which the weight reaches 0; > 0.
        width: f64,
    },
    /// Lanczos sigma factors: band `l` scaled by `sinc(l / order)`,
    /// `sinc(x) = sin(pi x)/(pi x)`, for an expansion of `order` bands.
    Lanczos,
}

impl Window {
    /// Weight of band `l` in an expansion of `order` bands.
    #[must_use]
    pub fn weight(self, l: usize, order: usize) -> f64 {
        match self {
            Self::None => 1.0,
            Self::Hann { width } => {
                let x = l as f64 / width;
                if x < 1.0 {
                    0.5 * (1.0 + (PI * x).cos())
                } else {
                    0.0
                }
            }
            Self::Lanczos => {
                if l == 0 {
                    1.0
                } else {
                    let x = PI * l as f64 / order as f64;
                    x.sin() / x
                }
            }
        }
    }
}

/// Scales each band of `coeffs` by `window`'s weight (scalar or RGB coefficients).
///
/// # Panics
/// If the length is not a square.
pub fn apply_window<T: Copy + Mul<f64, Output = T>>(coeffs: &mut [T], window: Window) {
    let order = order_from_len(coeffs.len());
    for l in 0..order {
        let w = window.weight(l, order);
        for c in &mut coeffs[l * l..(l + 1) * (l + 1)] {
            *c = *c * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zonal::{cap_zh, rotate_zh};
    use proptest::prelude::*;

    #[test]
    fn projection_round_trip_is_exact() {
        // A random order-5 function, projected with a rule exact for degree 8: rounding only.
        let coeffs: Vec<f64> = (0..25).map(|i| ((i * 37 % 11) as f64 - 5.0) / 7.0).collect();
        let q = SphereQuadrature::exact_for_degree(8);
        let back = project(5, &q, |d| eval(&coeffs, d));
        for (a, b) in coeffs.iter().zip(&back) {
            assert!((a - b).abs() < 1e-13);
        }
        let rgb: Vec<DVec3> = coeffs.iter().map(|&c| DVec3::new(c, -c, 2.0 * c)).collect();
        let back = project_rgb(5, &q, |d| eval_rgb(&rgb, d));
        for (a, b) in rgb.iter().zip(&back) {
            assert!((*a - *b).abs().max_element() < 1e-13);
        }
    }

    #[test]
    fn equirect_conventions() {
        // Image centre looks down -Z, top row is +Y, u = 0.75 is +X.
        assert!((equirect_direction(0.5, 0.5) - DVec3::NEG_Z).length() < 1e-15);
        assert!((equirect_direction(0.3, 0.0) - DVec3::Y).length() < 1e-15);
        assert!((equirect_direction(0.75, 0.5) - DVec3::X).length() < 1e-15);
        assert!((equirect_direction(0.25, 0.5) - DVec3::NEG_X).length() < 1e-15);
    }

    proptest! {
        #[test]
        fn equirect_maps_are_inverse(u in 0.001..0.999f64, v in 0.001..0.999f64) {
            let d = equirect_direction(u, v);
            prop_assert!((d.length() - 1.0).abs() < 1e-14);
            let (u2, v2) = direction_to_equirect(d);
            prop_assert!((u - u2).abs() < 1e-12 && (v - v2).abs() < 1e-12);
            prop_assert!((equirect_direction(u2, v2) - d).length() < 1e-12);
        }
    }

    #[test]
    fn equirect_projection_converges() {
        // Constant image: weights sum to 4 pi exactly, so the DC is exact. The image's azimuth
        // is about +Y: y, z, x, xy, yz, xz cancel over the uniform azimuths and the
        // north/south-symmetric rows (rounding only, 1e-12); y20 and y22 contain y^2 and
        // carry the midpoint-rule error instead.
        let c = project_equirect(3, 16, 8, |_, _| [1.0, 2.0, 0.5]);
        let s = (4.0 * PI).sqrt();
        assert!((c[0] - DVec3::new(s, 2.0 * s, 0.5 * s)).abs().max_element() < 1e-12);
        for i in [1, 2, 3, 4, 5, 7] {
            assert!(c[i].abs().max_element() < 1e-12, "index {i}: {}", c[i]);
        }
        // An order-3 function sampled at texel centres: the midpoint rule in theta errs by
        // O(dtheta^2); at 256 x 128 we measured about 1e-4 and allow 5e-4 (f32 texels add 1e-7).
        let coeffs = [0.8, -0.3, 0.5, 0.2, 0.1, -0.4, 0.3, 0.25, -0.15];
        let (w, h) = (256, 128);
        let f = |col: usize, row: usize| {
            let d = equirect_direction((col as f64 + 0.5) / w as f64, (row as f64 + 0.5) / h as f64);
            let v = eval(&coeffs, d) as f32;
            [v, 2.0 * v, -v]
        };
        let p = project_equirect(3, w, h, f);
        for (i, want) in coeffs.iter().enumerate() {
            assert!((p[i].x - want).abs() < 5e-4, "{i}: {} vs {want}", p[i].x);
            assert!((p[i].y - 2.0 * want).abs() < 1e-3 && (p[i].z + want).abs() < 5e-4);
        }
    }

    /// Minimum over a grid of the reconstruction of a small cap's projection (ringing makes
    /// it negative).
    fn min_of_cap_reconstruction(window: Window) -> f64 {
        let mut f = rotate_zh(&cap_zh(6, 0.9), DVec3::Z);
        apply_window(&mut f, window);
        let q = SphereQuadrature::gauss(40, 4);
        q.dirs.iter().map(|&d| eval(&f, d)).fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn windows_reduce_ringing_and_keep_dc() {
        let raw = min_of_cap_reconstruction(Window::None);
        let hann = min_of_cap_reconstruction(Window::Hann { width: 6.0 });
        let lanczos = min_of_cap_reconstruction(Window::Lanczos);
        assert!(raw < -0.02, "the truncated cap rings: min {raw}");
        assert!(hann > raw * 0.25 && lanczos > raw * 0.5, "raw {raw}, hann {hann}, lanczos {lanczos}");
        for w in [Window::Hann { width: 3.0 }, Window::Lanczos, Window::None] {
            assert_eq!(w.weight(0, 4), 1.0);
            assert!((1..4).all(|l| w.weight(l, 4) <= w.weight(l - 1, 4)));
        }
        assert_eq!(Window::Hann { width: 3.0 }.weight(3, 4), 0.0);
        let mut rgb = vec![DVec3::ONE; 9];
        apply_window(&mut rgb, Window::Hann { width: 2.0 });
        assert_eq!(rgb[0], DVec3::ONE);
        assert!((rgb[1].x - 0.5).abs() < 1e-15 && rgb[4] == DVec3::ZERO);
    }
}
