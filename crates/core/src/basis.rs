//! The real spherical-harmonics basis of the whole project, and its conventions in one place
//! (docs/method.md section 2).
//!
//! Real orthonormal SH with the Condon-Shortley phase, evaluated directly on world-space unit
//! vectors `(x, y, z)`; the polar axis of the basis is world +Z. Coefficient `(l, m)` lives at
//! index `l*l + l + m` ([`sh_index`]; its band is [`band_of`]); order `n` means bands `0..n`,
//! `n*n` coefficients. [`band_factor`] (and [`BAND_FACTORS`] for bands 0-3) is the factor
//! `sqrt(4 pi/(2l+1))` of PG07 eq. 7 and 8; [`SQRT_4PI`] is the DC coefficient of the
//! constant 1 (PG07 eq. 3).
//!
//! With `z = cos(theta)`, `x + i y = sin(theta) e^{i phi}` and
//! `K_lm = sqrt((2l+1)/(4 pi) * (l-|m|)!/(l+|m|)!)`:
//!
//! ```text
//! y_l0  = K_l0 P_l(z)
//! y_lm  = sqrt(2) K_lm cos(m phi) P_l^m(z)        m > 0
//! y_l-m = sqrt(2) K_lm sin(m phi) P_l^m(z)        m > 0
//! ```
//!
//! where `P_l^m` includes the Condon-Shortley factor `(-1)^m`. [`sh_eval`] evaluates this
//! definition with the associated-Legendre recurrence (the slow reference); [`sh9`] and
//! [`sh16`] are the hand-expanded polynomials for bands 0-2 and 0-3 (the fast path), tested
//! against it.

use glam::{DVec3, Vec3};
use std::f64::consts::PI;

/// Highest order [`sh_eval`] supports (bands `0..MAX_ORDER`). Beyond it the factorial ratios
/// in `K_lm` are still finite, but nothing in the project needs more and the recurrence is
/// only tested up to here.
pub const MAX_ORDER: usize = 16;

/// Index of coefficient `(l, m)`, `-l <= m <= l`: `l*l + l + m`.
#[must_use]
pub const fn sh_index(l: u32, m: i32) -> usize {
    ((l * l + l) as i32 + m) as usize
}

/// Band `l` of the coefficient at index `i = l*l + l + m` (the inverse of [`sh_index`] in
/// `l`): `floor(sqrt(i))`, exactly.
#[inline]
#[must_use]
pub const fn band_of(i: usize) -> usize {
    i.isqrt()
}

/// `sqrt(4 pi/(2l+1))`, the factor of PG07 eq. 7 (convolution with a zonal kernel,
/// `(f conv g)_lm = sqrt(4 pi/(2l+1)) g_l f_lm`) and eq. 8 (rotation of a zonal function,
/// `rot(g, z')_lm = sqrt(4 pi/(2l+1)) g_l y_lm(z')`), for any band `l`.
#[must_use]
pub fn band_factor(l: usize) -> f64 {
    (4.0 * PI / (2 * l + 1) as f64).sqrt()
}

/// [`band_factor`] of bands 0-3, the bands the shader uses: `sqrt(4 pi)`, `sqrt(4 pi/3)`,
/// `sqrt(4 pi/5)`, `sqrt(4 pi/7)`. The f32 paths use these rounded to f32 (`as f32`, correctly
/// rounded, as the WGSL constants are).
pub const BAND_FACTORS: [f64; 4] =
    [3.544_907_701_811_032, 2.046_653_415_892_977, 1.585_330_919_042_404_3, 1.339_849_171_381_357_6];

/// `sqrt(4 pi)`: the DC coefficient of the SH vector `1` of the constant function 1 (PG07
/// eq. 3: `1 = (sqrt(4 pi), 0, ..., 0)`), so `omega_i = sqrt(4 pi) (V_i)_0`.
pub const SQRT_4PI: f64 = BAND_FACTORS[0];

/// `1/sqrt(4 pi) = y_00`: a DC coefficient `f_0` is the constant `f_0/sqrt(4 pi)`.
pub const INV_SQRT_4PI: f64 = C0;

/// Order (number of bands) of a coefficient vector of length `len`, if `len` is a square.
#[must_use]
pub fn order_of_len(len: usize) -> Option<usize> {
    let n = (len as f64).sqrt().round() as usize;
    (n * n == len).then_some(n)
}

/// Order of a coefficient vector of length `len`.
///
/// # Panics
/// If `len` is not a perfect square.
#[must_use]
pub(crate) fn order_from_len(len: usize) -> usize {
    order_of_len(len).unwrap_or_else(|| panic!("SH vector length {len} is not a perfect square"))
}

// Normalization constants of bands 0-3 (docs/method.md section 2), as products sqrt(2) K_lm times
// the integer coefficient of the Cartesian polynomial of P_l^m(z) sin^m(theta) cos/sin(m phi):
//   y00        = sqrt(1/(4pi))                                   = 0.28209479177387814
//   y1m        : sqrt(3/(4pi)) (-y, z, -x)                        = 0.4886025119029199
//   y2-2, y2-1, y21: sqrt(15/(4pi)) (xy, -yz, -xz)               = 1.0925484305920792
//   y20        = sqrt(5/(16pi)) (3z^2 - 1)                        = 0.31539156525252005
//   y22        = sqrt(15/(16pi)) (x^2 - y^2)                      = 0.5462742152960396
//   y3-3, y33  : sqrt(35/(32pi)) (-y(3x^2 - y^2), -x(x^2 - 3y^2)) = 0.5900435899266435
//   y3-2       = sqrt(105/(4pi)) xyz                              = 2.890611442640554
//   y3-1, y31  : sqrt(21/(32pi)) (-y(5z^2 - 1), -x(5z^2 - 1))     = 0.4570457994644658
//   y30        = sqrt(7/(16pi)) z(5z^2 - 3)                       = 0.3731763325901154
//   y32        = sqrt(105/(16pi)) z(x^2 - y^2)                    = 1.445305721320277
// For example y3-3: K_33 = sqrt(7/(4pi) / 720), P_3^3 = -15 sin^3, sin(3phi) sin^3 = 3x^2y - y^3,
// so sqrt(2) * 15 * sqrt(7/(2880 pi)) = sqrt(450 * 7 / (2880 pi)) = sqrt(35/(32 pi)).
const C0: f64 = 0.282_094_791_773_878_14;
const C1: f64 = 0.488_602_511_902_919_9;
const C2A: f64 = 1.092_548_430_592_079_2;
const C20: f64 = 0.315_391_565_252_520_05;
const C22: f64 = 0.546_274_215_296_039_6;
const C33: f64 = 0.590_043_589_926_643_5;
const C32A: f64 = 2.890_611_442_640_554;
const C31: f64 = 0.457_045_799_464_465_8;
const C30: f64 = 0.373_176_332_590_115_4;
const C32B: f64 = 1.445_305_721_320_277;

macro_rules! sh_bands {
    ($x:expr, $y:expr, $z:expr, $t:ty, nine) => {{
        let (x, y, z) = ($x, $y, $z);
        [
            C0 as $t,
            -(C1 as $t) * y,
            (C1 as $t) * z,
            -(C1 as $t) * x,
            (C2A as $t) * x * y,
            -(C2A as $t) * y * z,
            (C20 as $t) * (3.0 * z * z - 1.0),
            -(C2A as $t) * x * z,
            (C22 as $t) * (x * x - y * y),
        ]
    }};
    ($x:expr, $y:expr, $z:expr, $t:ty, sixteen) => {{
        let (x, y, z) = ($x, $y, $z);
        let b = sh_bands!(x, y, z, $t, nine);
        let (x2, y2, z2) = (x * x, y * y, z * z);
        [
            b[0],
            b[1],
            b[2],
            b[3],
            b[4],
            b[5],
            b[6],
            b[7],
            b[8],
            -(C33 as $t) * y * (3.0 * x2 - y2),
            (C32A as $t) * x * y * z,
            -(C31 as $t) * y * (5.0 * z2 - 1.0),
            (C30 as $t) * z * (5.0 * z2 - 3.0),
            -(C31 as $t) * x * (5.0 * z2 - 1.0),
            (C32B as $t) * z * (x2 - y2),
            -(C33 as $t) * x * (x2 - 3.0 * y2),
        ]
    }};
}

/// Bands 0-2 (9 coefficients) at the unit vector `d`, f32.
#[inline]
#[must_use]
pub fn sh9(d: Vec3) -> [f32; 9] {
    sh_bands!(d.x, d.y, d.z, f32, nine)
}

/// Bands 0-3 (16 coefficients) at the unit vector `d`, f32.
#[inline]
#[must_use]
pub fn sh16(d: Vec3) -> [f32; 16] {
    sh_bands!(d.x, d.y, d.z, f32, sixteen)
}

/// Bands 0-2 at the unit vector `d`, f64.
#[inline]
#[must_use]
pub fn sh9_f64(d: DVec3) -> [f64; 9] {
    sh_bands!(d.x, d.y, d.z, f64, nine)
}

/// Bands 0-3 at the unit vector `d`, f64.
#[inline]
#[must_use]
pub fn sh16_f64(d: DVec3) -> [f64; 16] {
    sh_bands!(d.x, d.y, d.z, f64, sixteen)
}

/// `K_lm = sqrt((2l+1)/(4 pi) * (l-m)!/(l+m)!)` for `0 <= m <= l`.
#[must_use]
pub fn k_lm(l: usize, m: usize) -> f64 {
    // (l-m)!/(l+m)! as the reciprocal of the product (l-m+1) ... (l+m): no overflow.
    let ratio: f64 = ((l - m + 1)..=(l + m)).map(|k| 1.0 / k as f64).product();
    ((2 * l + 1) as f64 / (4.0 * PI) * ratio).sqrt()
}

/// All coefficients of order `order` (bands `0..order`) at the unit vector `d`, written to
/// `out[..order*order]`: the slow reference evaluation of the definition in the module doc.
///
/// Uses `P_l^m(z) = sin^m(theta) Q_l^m(z)`, with `Q_m^m = (-1)^m (2m-1)!!`,
/// `Q_{m+1}^m = (2m+1) z Q_m^m` and `(l-m) Q_l^m = (2l-1) z Q_{l-1}^m - (l+m-1) Q_{l-2}^m`,
/// and `sin^m(theta) (cos, sin)(m phi) = (Re, Im) (x + i y)^m`, so no trigonometry is needed.
///
/// # Panics
/// If `order > MAX_ORDER` or `out` holds fewer than `order*order` values.
pub fn sh_eval(order: usize, d: DVec3, out: &mut [f64]) {
    assert!(order <= MAX_ORDER, "sh_eval supports orders up to {MAX_ORDER}, got {order}");
    assert!(out.len() >= order * order, "output holds {} values, need {}", out.len(), order * order);
    let z = d.z;
    // (c, s) = (Re, Im) (x + i y)^m, advanced one m at a time.
    let (mut c, mut s) = (1.0, 0.0);
    // Q_m^m, advanced one m at a time.
    let mut q_mm = 1.0;
    for m in 0..order {
        if m > 0 {
            (c, s) = (c * d.x - s * d.y, c * d.y + s * d.x);
            q_mm *= -((2 * m - 1) as f64);
        }
        let (mut q_prev, mut q) = (0.0, q_mm);
        for l in m..order {
            if l == m + 1 {
                (q_prev, q) = (q, (2 * m + 1) as f64 * z * q_mm);
            } else if l > m + 1 {
                let next = ((2 * l - 1) as f64 * z * q - (l + m - 1) as f64 * q_prev) / (l - m) as f64;
                (q_prev, q) = (q, next);
            }
            let k = k_lm(l, m);
            let base = l * l + l;
            if m == 0 {
                out[base] = k * q;
            } else {
                let kq = std::f64::consts::SQRT_2 * k * q;
                out[base + m] = kq * c;
                out[base - m] = kq * s;
            }
        }
    }
}

/// [`sh_eval`] into a fresh vector.
///
/// # Panics
/// If `order > MAX_ORDER`.
#[must_use]
pub fn sh_eval_vec(order: usize, d: DVec3) -> Vec<f64> {
    let mut out = vec![0.0; order * order];
    sh_eval(order, d, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::SphereQuadrature;
    use proptest::prelude::*;
    use std::f64::consts::TAU;

    /// Gram matrix `integral y_i y_j` by a quadrature exact for degree `2(order-1)`.
    fn gram(order: usize, eval: impl Fn(DVec3) -> Vec<f64>) -> Vec<f64> {
        let q = SphereQuadrature::gauss(order + 1, 2 * order + 1);
        let n = order * order;
        let mut g = vec![0.0; n * n];
        for (d, w) in q.dirs.iter().zip(&q.weights) {
            let y = eval(*d);
            for i in 0..n {
                for j in 0..n {
                    g[i * n + j] += w * y[i] * y[j];
                }
            }
        }
        g
    }

    fn assert_identity(g: &[f64], n: usize, tol: f64) {
        for i in 0..n {
            for j in 0..n {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((g[i * n + j] - want).abs() < tol, "gram[{i}][{j}] = {}", g[i * n + j]);
            }
        }
    }

    // The quadrature is exact for these polynomials, so only rounding remains: 1e-12.
    #[test]
    fn sh16_f64_is_orthonormal() {
        assert_identity(&gram(4, |d| sh16_f64(d).to_vec()), 16, 1e-12);
    }

    #[test]
    fn sh9_f64_is_orthonormal() {
        assert_identity(&gram(3, |d| sh9_f64(d).to_vec()), 9, 1e-12);
    }

    #[test]
    fn sh_eval_is_orthonormal_to_order_max() {
        assert_identity(&gram(MAX_ORDER, |d| sh_eval_vec(MAX_ORDER, d)), MAX_ORDER * MAX_ORDER, 1e-12);
    }

    // The f64 constants against the formula: rounding only. Their f32 roundings are within
    // half an ulp (1.2e-7 at these magnitudes).
    #[test]
    fn band_factors_match_formula() {
        for (l, f) in BAND_FACTORS.iter().enumerate() {
            assert!((f - band_factor(l)).abs() < 1e-15, "band {l}");
            assert!((f64::from(*f as f32) - band_factor(l)).abs() < 1.2e-7, "band {l}");
        }
        assert!((SQRT_4PI - (4.0 * PI).sqrt()).abs() < 1e-15);
        assert!((INV_SQRT_4PI * SQRT_4PI - 1.0).abs() < 1e-15);
    }

    #[test]
    fn index_matches_band_layout() {
        assert_eq!(sh_index(0, 0), 0);
        assert_eq!(sh_index(1, -1), 1);
        assert_eq!(sh_index(2, 2), 8);
        assert_eq!(sh_index(3, -3), 9);
        assert_eq!(sh_index(3, 3), 15);
        for l in 0..MAX_ORDER as u32 {
            for m in -(l as i32)..=l as i32 {
                assert_eq!(band_of(sh_index(l, m)), l as usize);
            }
        }
        assert_eq!(order_of_len(16), Some(4));
        assert_eq!(order_of_len(10), None);
    }

    #[test]
    fn constants_match_normalization_formula() {
        // Each hand constant against sqrt(2) K_lm times its polynomial's integer factor.
        let s2 = std::f64::consts::SQRT_2;
        let tol = 1e-15;
        assert!((C0 - k_lm(0, 0)).abs() < tol);
        assert!((C1 - k_lm(1, 0)).abs() < tol);
        assert!((C1 - s2 * k_lm(1, 1)).abs() < tol);
        assert!((C2A - s2 * 3.0 * k_lm(2, 1)).abs() < tol);
        assert!((C2A - s2 * 6.0 * k_lm(2, 2)).abs() < tol);
        assert!((C20 - k_lm(2, 0) / 2.0).abs() < tol);
        assert!((C22 - s2 * 3.0 * k_lm(2, 2)).abs() < tol);
        assert!((C33 - s2 * 15.0 * k_lm(3, 3)).abs() < tol);
        assert!((C32A - s2 * 30.0 * k_lm(3, 2)).abs() < tol);
        assert!((C32B - s2 * 15.0 * k_lm(3, 2)).abs() < tol);
        assert!((C31 - s2 * 1.5 * k_lm(3, 1)).abs() < tol);
        assert!((C30 - k_lm(3, 0) / 2.0).abs() < tol);
    }

    fn unit(theta: f64, phi: f64) -> DVec3 {
        DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    }

    proptest! {
        // Fast f64 path against the recurrence: both are exact, so rounding only (1e-13).
        #[test]
        fn sh16_f64_matches_sh_eval(theta in 0.0..PI, phi in 0.0..TAU) {
            let d = unit(theta, phi);
            let fast = sh16_f64(d);
            let slow = sh_eval_vec(4, d);
            for i in 0..16 {
                prop_assert!((fast[i] - slow[i]).abs() < 1e-13, "{i}: {} vs {}", fast[i], slow[i]);
            }
            let nine = sh9_f64(d);
            prop_assert_eq!(&nine[..], &fast[..9]);
        }

        // f32 path: |y| <= 2.9 and a few roundings of 6e-8 each, so 2e-6 absolute.
        #[test]
        fn sh16_f32_matches_f64(theta in 0.0..PI, phi in 0.0..TAU) {
            let d = unit(theta, phi);
            let fast = sh16(d.as_vec3());
            let slow = sh16_f64(d);
            for i in 0..16 {
                prop_assert!((f64::from(fast[i]) - slow[i]).abs() < 2e-6);
            }
            prop_assert_eq!(&sh9(d.as_vec3())[..], &fast[..9]);
        }

        // Addition theorem: sum_m y_lm(a) y_lm(b) = (2l+1)/(4 pi) P_l(a.b), band by band.
        #[test]
        fn sh_eval_obeys_addition_theorem(t1 in 0.0..PI, p1 in 0.0..TAU, t2 in 0.0..PI, p2 in 0.0..TAU) {
            let (a, b) = (unit(t1, p1), unit(t2, p2));
            let (ya, yb) = (sh_eval_vec(MAX_ORDER, a), sh_eval_vec(MAX_ORDER, b));
            for l in 0..MAX_ORDER {
                let dot: f64 = (l * l..(l + 1) * (l + 1)).map(|i| ya[i] * yb[i]).sum();
                let want = (2 * l + 1) as f64 / (4.0 * PI) * crate::zonal::legendre_p(l, a.dot(b));
                prop_assert!((dot - want).abs() < 1e-12, "band {l}: {dot} vs {want}");
            }
        }
    }
}
