//! Zonal harmonics (ZH): circularly symmetric functions about +z, stored as one coefficient
//! `g_l` per band (the `m = 0` coefficients), and their closed forms.
//!
//! - Rotation to an axis `a`, PG07 eq. 8: `rot(g, a)_lm = sqrt(4 pi/(2l+1)) g_l y_lm(a)`.
//! - Convolution, PG07 eq. 7: `(f conv g)_lm = sqrt(4 pi/(2l+1)) g_l f_lm`.
//! - Clamped cosine `max(0, s_z)` (PG07 section 3, `H(N) = rot(g_cos, N)`).
//! - Spherical cap `{s : s_z >= cos theta}` and the proxy's visibility `V_i` / occlusion
//!   `O_i = 1 - V_i` (PG07 section 3, eq. 3; docs/method.md sections 1-2).
//! - The dot product of two rotated ZH by the addition theorem.
//!
//! The band factor `sqrt(4 pi/(2l+1))` of eq. 7-8 is [`crate::basis::band_factor`].

use crate::basis::{band_factor, band_of, k_lm, order_from_len, sh16, sh16_f64, sh9, sh_eval, BAND_FACTORS};
use glam::{DVec3, Vec3};
use std::f64::consts::PI;
use std::ops::Mul;

/// Legendre polynomial `P_l(x)` by the three-term recurrence
/// `(k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}`.
#[must_use]
pub fn legendre_p(l: usize, x: f64) -> f64 {
    let (mut p0, mut p1) = (1.0, x);
    if l == 0 {
        return 1.0;
    }
    for k in 1..l {
        let p2 = ((2 * k + 1) as f64 * x * p1 - k as f64 * p0) / (k + 1) as f64;
        (p0, p1) = (p1, p2);
    }
    p1
}

/// PG07 eq. 8: the SH vector (order `zh.len()`) of the zonal function `zh` rotated from +z
/// to the unit vector `axis`.
///
/// # Panics
/// If `zh.len()` exceeds [`crate::basis::MAX_ORDER`].
#[must_use]
pub fn rotate_zh(zh: &[f64], axis: DVec3) -> Vec<f64> {
    let order = zh.len();
    let mut out = vec![0.0; order * order];
    sh_eval(order, axis, &mut out);
    for (l, g) in zh.iter().enumerate() {
        let s = band_factor(l) * g;
        for v in &mut out[l * l..(l + 1) * (l + 1)] {
            *v *= s;
        }
    }
    out
}

/// [`BAND_FACTORS`] rounded to f32, as the GPU's `ZH_SCALE`.
const F: [f32; 4] =
    [BAND_FACTORS[0] as f32, BAND_FACTORS[1] as f32, BAND_FACTORS[2] as f32, BAND_FACTORS[3] as f32];

/// Eq. 8 for order 3 in f32: `rotate_zh(zh, axis)` with 9 + 9 multiplies after [`sh9`].
#[inline]
#[must_use]
pub fn rotate_zh3(zh: [f32; 3], axis: Vec3) -> [f32; 9] {
    let s = [zh[0] * F[0], zh[1] * F[1], zh[2] * F[2]];
    let y = sh9(axis);
    std::array::from_fn(|i| y[i] * s[band_of(i)])
}

/// Eq. 8 for order 4 in f32.
#[inline]
#[must_use]
pub fn rotate_zh4(zh: [f32; 4], axis: Vec3) -> [f32; 16] {
    let s = [zh[0] * F[0], zh[1] * F[1], zh[2] * F[2], zh[3] * F[3]];
    let y = sh16(axis);
    std::array::from_fn(|i| y[i] * s[band_of(i)])
}

/// Eq. 8 for order 4 in f64, with the constants [`BAND_FACTORS`] (the f64 twin of
/// [`rotate_zh4`]; [`rotate_zh`] is the general-order form).
#[inline]
#[must_use]
pub fn rotate_zh4_f64(zh: &[f64; 4], axis: DVec3) -> [f64; 16] {
    let y = sh16_f64(axis);
    std::array::from_fn(|i| BAND_FACTORS[band_of(i)] * zh[band_of(i)] * y[i])
}

/// PG07 eq. 7: convolution of the SH vector `f` with the zonal kernel `g_zh`,
/// `(f conv g)_lm = sqrt(4 pi/(2l+1)) g_l f_lm`. Works for scalar (`f64`) and RGB (`DVec3`)
/// coefficients.
///
/// # Panics
/// If `f.len()` is not a square or `g_zh` has fewer bands than `f`.
#[must_use]
pub fn convolve<T: Copy + Mul<f64, Output = T>>(f: &[T], g_zh: &[f64]) -> Vec<T> {
    let order = order_from_len(f.len());
    assert!(g_zh.len() >= order, "kernel has {} bands, the function {order}", g_zh.len());
    let mut out = f.to_vec();
    for (l, g) in g_zh.iter().take(order).enumerate() {
        let s = band_factor(l) * g;
        for v in &mut out[l * l..(l + 1) * (l + 1)] {
            *v = *v * s;
        }
    }
    out
}

/// [`convolve`] for RGB coefficient vectors.
///
/// # Panics
/// As [`convolve`].
#[must_use]
pub fn convolve_rgb(f: &[DVec3], g_zh: &[f64]) -> Vec<DVec3> {
    convolve(f, g_zh)
}

/// ZH of the clamped cosine `max(0, s_z)`, bands `0..order`:
/// `g_l = 2 pi sqrt((2l+1)/(4 pi)) integral_0^1 z P_l(z) dz`, with the integral `1/2`,
/// `1/3`, `0` for odd `l > 1`, and `(-1)^(l/2-1) (l-2)! / (2^l (l/2-1)! (l/2+1)!)` for even
/// `l >= 2`. Bands 0-3: `[sqrt(pi)/2, sqrt(pi/3), sqrt(5 pi)/8, 0]` (docs/method.md section 2).
#[must_use]
pub fn clamped_cosine_zh(order: usize) -> Vec<f64> {
    (0..order)
        .map(|l| {
            let moment = match l {
                0 => 0.5,
                1 => 1.0 / 3.0,
                _ if l % 2 == 1 => 0.0,
                _ => {
                    let h = l / 2;
                    let fact = |n: usize| (1..=n).map(|k| k as f64).product::<f64>();
                    let sign = if (h - 1) % 2 == 0 { 1.0 } else { -1.0 };
                    sign * fact(l - 2) / (2f64.powi(l as i32) * fact(h - 1) * fact(h + 1))
                }
            };
            2.0 * PI * k_lm(l, 0) * moment
        })
        .collect()
}

/// ZH of the indicator of the cap `{s : s_z >= cos_theta}` (half-angle `theta`), bands
/// `0..order` (docs/method.md section 2): `cap_0 = sqrt(pi) (1 - cos theta)` and
/// `cap_l = sqrt(pi/(2l+1)) (P_{l-1}(cos theta) - P_{l+1}(cos theta))`, from
/// `integral_c^1 P_l = (P_{l-1}(c) - P_{l+1}(c))/(2l+1)`.
#[must_use]
pub fn cap_zh(order: usize, cos_theta: f64) -> Vec<f64> {
    (0..order)
        .map(|l| {
            if l == 0 {
                PI.sqrt() * (1.0 - cos_theta)
            } else {
                (PI / (2 * l + 1) as f64).sqrt()
                    * (legendre_p(l - 1, cos_theta) - legendre_p(l + 1, cos_theta))
            }
        })
        .collect()
}

/// PG07's `V_i` for a sphere of angular radius `asin(sin_theta)` centred on +z: 1 for the
/// directions that hit the sphere, 0 elsewhere (the cap of that half-angle). Its DC term
/// times `sqrt(4 pi)` is the solid angle `omega = 2 pi (1 - cos theta)`. This is the mask
/// of the proxy's own re-radiated light (PG07 eq. 13-15), not a shadowing function.
///
/// # Panics
/// If `sin_theta` is outside `[0, 1]`.
#[must_use]
pub fn sphere_visibility_zh(order: usize, sin_theta: f64) -> Vec<f64> {
    assert!((0.0..=1.0).contains(&sin_theta), "sin(theta) = {sin_theta} outside [0, 1]");
    cap_zh(order, (1.0 - sin_theta * sin_theta).sqrt())
}

/// PG07's `O_i = 1 - V_i` for the same sphere: 1 for directions that see past the sphere
/// to the environment, 0 for those it blocks. This is the blocker's shadowing function whose
/// SH log SHEXP tabulates (docs/method.md section 3).
///
/// # Panics
/// If `sin_theta` is outside `[0, 1]`.
#[must_use]
pub fn sphere_occlusion_zh(order: usize, sin_theta: f64) -> Vec<f64> {
    let mut o = sphere_visibility_zh(order, sin_theta);
    for v in &mut o {
        *v = -*v;
    }
    if let Some(dc) = o.first_mut() {
        // The constant 1 is (sqrt(4 pi), 0, ...).
        *dc += band_factor(0);
    }
    o
}

/// `rot(g, a) . rot(h, b)` without rotating: by eq. 8 and the addition theorem
/// `sum_m y_lm(a) y_lm(b) = (2l+1)/(4 pi) P_l(a . b)`,
/// `sum_l (4 pi/(2l+1)) g_l h_l (2l+1)/(4 pi) P_l(a . b) = sum_l g_l h_l P_l(a . b)`,
/// over the bands both have.
#[must_use]
pub fn zh_dot_rotated(g: &[f64], a: DVec3, h: &[f64], b: DVec3) -> f64 {
    let c = a.dot(b).clamp(-1.0, 1.0);
    g.iter().zip(h).enumerate().map(|(l, (g, h))| g * h * legendre_p(l, c)).sum()
}

/// Dot product of two order-3 ZH vectors rotated to unit axes `a` and `b` (PG07 eq. 8), f32,
/// from `cos_angle = a . b`: by the addition theorem
/// `rot(g, a) . rot(h, b) = sum_l g_l h_l P_l(a . b)` (the f64 form, any order, is
/// [`zh_dot_rotated`]). The shader uses it for `V_i . H(N)`.
#[must_use]
pub fn zh3_dot_rotated(g: &[f32; 3], h: &[f32; 3], cos_angle: f32) -> f32 {
    let c = cos_angle;
    g[0] * h[0] + g[1] * h[1] * c + g[2] * h[2] * (1.5 * c * c - 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::sh_eval_vec;
    use crate::project::{eval, project};
    use crate::quadrature::SphereQuadrature;
    use proptest::prelude::*;
    use std::f64::consts::TAU;

    fn unit(theta: f64, phi: f64) -> DVec3 {
        DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    }

    #[test]
    fn f32_band_factors_match() {
        // Correctly rounded f32: within half an ulp (1.2e-7 at these magnitudes).
        for (l, f) in F.iter().enumerate() {
            assert!((f64::from(*f) - band_factor(l)).abs() < 1.2e-7, "band {l}");
        }
        // And the fast path uses them: the DC term of a rotated ZH is g_0 itself.
        assert!((rotate_zh4([0.7, 0.0, 0.0, 0.0], Vec3::X)[0] - 0.7).abs() < 1e-6);
        let r = rotate_zh3([0.0, 0.0, 1.0], Vec3::Z);
        assert!((f64::from(r[6]) - band_factor(2) * (5.0 / (4.0 * PI)).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn legendre_matches_closed_forms() {
        for x in [-1.0, -0.3, 0.0, 0.45, 1.0] {
            assert_eq!(legendre_p(0, x), 1.0);
            assert_eq!(legendre_p(1, x), x);
            let p2 = (3.0 * x * x - 1.0) / 2.0;
            let p3 = (5.0 * x * x * x - 3.0 * x) / 2.0;
            let p4 = (35.0 * x.powi(4) - 30.0 * x * x + 3.0) / 8.0;
            assert!((legendre_p(2, x) - p2).abs() < 1e-15);
            assert!((legendre_p(3, x) - p3).abs() < 1e-15);
            assert!((legendre_p(4, x) - p4).abs() < 1e-15);
            assert!((legendre_p(9, 1.0) - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn clamped_cosine_matches_notes_and_quadrature() {
        let g = clamped_cosine_zh(8);
        let want = [PI.sqrt() / 2.0, (PI / 3.0).sqrt(), (5.0 * PI).sqrt() / 8.0, 0.0];
        for l in 0..4 {
            assert!((g[l] - want[l]).abs() < 1e-15, "band {l}");
        }
        // max(0, z) vanishes for z < 0: integrate z P_l(z) over [0, 1] with Gauss-Legendre
        // mapped there (exact for the polynomial): 1e-13.
        let (x, w) = crate::quadrature::gauss_legendre(8);
        for (l, gl) in g.iter().enumerate() {
            let quad: f64 = x
                .iter()
                .zip(&w)
                .map(|(x, w)| 0.5 * w * (0.5 * (x + 1.0)) * legendre_p(l, 0.5 * (x + 1.0)))
                .sum();
            let g_quad = 2.0 * PI * ((2 * l + 1) as f64 / (4.0 * PI)).sqrt() * quad;
            assert!((gl - g_quad).abs() < 1e-13, "band {l}: {gl} vs {g_quad}");
        }
    }

    #[test]
    fn cap_matches_quadrature() {
        // Integrate P_l over [c, 1] with Gauss-Legendre mapped to that interval (exact for
        // the polynomial): 1e-13. Also the solid angle identity for sphere visibility.
        let (x, w) = crate::quadrature::gauss_legendre(10);
        for c in [-0.7, 0.0, 0.3, 0.95] {
            let g = cap_zh(10, c);
            for (l, gl) in g.iter().enumerate() {
                let half = 0.5 * (1.0 - c);
                let quad: f64 =
                    x.iter().zip(&w).map(|(x, w)| half * w * legendre_p(l, c + half * (x + 1.0))).sum();
                let g_quad = 2.0 * PI * ((2 * l + 1) as f64 / (4.0 * PI)).sqrt() * quad;
                assert!((gl - g_quad).abs() < 1e-13, "c={c} band {l}");
            }
        }
        let s: f64 = 0.6;
        let v = sphere_visibility_zh(4, s);
        let omega = 2.0 * PI * (1.0 - (1.0 - s * s).sqrt());
        assert!(((4.0 * PI).sqrt() * v[0] - omega).abs() < 1e-14);
        let o = sphere_occlusion_zh(4, s);
        assert!((o[0] + v[0] - (4.0 * PI).sqrt()).abs() < 1e-14);
        assert!((1..4).all(|l| o[l] == -v[l]));
    }

    #[test]
    fn rotated_zh_equals_projection_of_rotated_function() {
        // f(s) = h(s . a) with h a polynomial of degree 3 has the ZH g_l of h; project the
        // rotated function by exact quadrature (degree 3 + 3): rounding only, 1e-13.
        let h = |t: f64| 0.3 + 0.7 * t - 0.4 * t * t + 0.9 * t * t * t;
        let q = SphereQuadrature::exact_for_degree(8);
        let zh: Vec<f64> = project(4, &q, |d| h(d.z))
            .iter()
            .enumerate()
            .filter_map(|(i, &v)| (i == crate::basis::sh_index(band_of(i) as u32, 0)).then_some(v))
            .collect();
        for axis in [DVec3::new(0.2, -0.9, 0.4).normalize(), -DVec3::Y, DVec3::Z] {
            let rotated = rotate_zh(&zh, axis);
            let want = project(4, &q, |d| h(d.dot(axis)));
            for i in 0..16 {
                assert!((rotated[i] - want[i]).abs() < 1e-13, "axis {axis} index {i}");
            }
            let f32_4 = rotate_zh4([zh[0] as f32, zh[1] as f32, zh[2] as f32, zh[3] as f32], axis.as_vec3());
            let f32_3 = rotate_zh3([zh[0] as f32, zh[1] as f32, zh[2] as f32], axis.as_vec3());
            for i in 0..16 {
                // f32: values O(1), a few roundings: 1e-5.
                assert!((f64::from(f32_4[i]) - rotated[i]).abs() < 1e-5);
            }
            let rot3 = rotate_zh(&zh[..3], axis);
            for i in 0..9 {
                assert!((f64::from(f32_3[i]) - rot3[i]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn convolution_with_clamped_cosine_gives_irradiance() {
        // Irradiance E(n) = integral L(s) max(0, n.s) ds of a linear L(s) = 1 + 2 s_x:
        // E(n) = pi + 2 * (2 pi/3) n_x (exact for bands 0-1, which the clamped cosine keeps).
        let q = SphereQuadrature::exact_for_degree(4);
        let l = project(3, &q, |d| 1.0 + 2.0 * d.x);
        let e = convolve(&l, &clamped_cosine_zh(3));
        for n in [DVec3::X, DVec3::new(0.3, 0.4, -0.5).normalize()] {
            let want = PI + 4.0 * PI / 3.0 * n.x;
            assert!((eval(&e, n) - want).abs() < 1e-13);
        }
        let rgb =
            convolve_rgb(&l.iter().map(|&v| DVec3::splat(v)).collect::<Vec<_>>(), &clamped_cosine_zh(3));
        assert!(rgb.iter().zip(&e).all(|(c, e)| c.x == *e && c.z == *e));
    }

    proptest! {
        // The closed form against explicit rotation and dot product: 1e-12.
        #[test]
        fn zh_dot_rotated_matches_explicit(g in prop::collection::vec(-1.0..1.0f64, 6), h in prop::collection::vec(-1.0..1.0f64, 6),
                                           t1 in 0.0..PI, p1 in 0.0..TAU, t2 in 0.0..PI, p2 in 0.0..TAU) {
            let (a, b) = (unit(t1, p1), unit(t2, p2));
            let explicit: f64 = rotate_zh(&g, a).iter().zip(rotate_zh(&h, b)).map(|(x, y)| x * y).sum();
            prop_assert!((zh_dot_rotated(&g, a, &h, b) - explicit).abs() < 1e-12);
        }

        // The rotated ZH evaluated at s is the zonal function itself at s . a:
        // sum_l g_l y_l0(s . a) = sum_l g_l sqrt((2l+1)/(4 pi)) P_l(s . a), for all axes.
        #[test]
        fn rotated_zh_evaluates_to_legendre_series(t1 in 0.0..PI, p1 in 0.0..TAU, t2 in 0.0..PI, p2 in 0.0..TAU) {
            let (a, s) = (unit(t1, p1), unit(t2, p2));
            let g = [0.5, -0.2, 0.8, 0.1, -0.3];
            let v: f64 = rotate_zh(&g, a).iter().zip(sh_eval_vec(5, s)).map(|(c, y)| c * y).sum();
            let want: f64 = g.iter().enumerate().map(|(l, g)| g * ((2 * l + 1) as f64 / (4.0 * PI)).sqrt() * legendre_p(l, a.dot(s))).sum();
            prop_assert!((v - want).abs() < 1e-12);
        }

        // The f32 zonal dot against the f64 addition-theorem one: |terms| <= 1, so 1e-5.
        #[test]
        fn zh3_dot_f32_matches_zonal(t1 in 0.0..PI, p1 in 0.0..TAU, t2 in 0.0..PI, p2 in 0.0..TAU,
                                    g in proptest::array::uniform3(-1.0..1.0f64), h in proptest::array::uniform3(-1.0..1.0f64)) {
            let (da, db) = (unit(t1, p1), unit(t2, p2));
            let want = zh_dot_rotated(&g, da, &h, db);
            let got = zh3_dot_rotated(&g.map(|v| v as f32), &h.map(|v| v as f32), da.dot(db) as f32);
            prop_assert!((f64::from(got) - want).abs() < 1e-5);
        }
    }
}
