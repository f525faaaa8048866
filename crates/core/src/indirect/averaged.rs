//! The averaged operator's `D(theta)` (PG07 eq. 14-15, Fig. 4; docs/method.md section 6.2):
//! its closed form and PG07's polynomial fits.
//!
//! **D in closed form.** Over the proxy's visible surface (`exact.rs`: outward normal `n`,
//! `u = -n_z`, ray length `rho = sqrt(1 + a^2 - 2 a u)`), substituting `t = rho` turns the `D`
//! integral into one of a Laurent polynomial in `t`; the result (reconstructed from PG07's garbled formula, with
//! `d = csc(theta)`, `dbar = sqrt(d^2 - 1)`) is
//! `D_0 = 1/(2 sqrt(pi))`,
//! `D_1 = -sqrt(3) (2d^3 - 2d^2 dbar - dbar + 1) / (6 sqrt(pi) d (d - dbar))`,
//! `D_2 = sqrt(5) (6d^5 - 6d^4 dbar - 3d^2 dbar - dbar + 4) / (20 sqrt(pi) d^2 (d - dbar))`.
//! These cancel badly for small `theta`; with `a = sin(theta)`, `c = cos(theta)` they equal
//! the well-conditioned forms [`d_exact`] evaluates:
//! `D_1 = -sqrt(3)/(6 sqrt(pi)) (1 + c + a + a/(1 + c))`,
//! `D_2 = sqrt(5)/(20 sqrt(pi)) (4a(1 + c) - c(1 + c) + 3(2 + c)/(1 + c))`.
//!
//! **Sign convention.** Only `m = 0` coefficients enter `D`, and the Condon-Shortley phase does
//! not touch them, so the project's basis and PG07's agree: `D_1 < 0` because the visible side
//! of the proxy faces `-z` (towards `p`). PG07's polynomial fits ([`d_paper_fit`]) match
//! [`d_exact`] with these signs, to their stated accuracy.

use crate::quadrature::gauss_legendre;
use std::f64::consts::PI;

/// `D(theta)` of PG07 eq. 14 (order-3 ZH, coefficients `D_0, D_1, D_2` of `y_00, y_10, y_20`),
/// in closed form (module doc), from `sin(theta)`, clamped to `[0, 1]`. At `a = 0` it is the
/// limit `(y00, -2/3 sqrt(3/4pi), 1/4 sqrt(5/4pi))`: a vanishing proxy still shows a whole
/// hemisphere of normals, cosine-weighted.
#[must_use]
pub fn d_exact(sin_theta: f64) -> [f64; 3] {
    let a = sin_theta.clamp(0.0, 1.0);
    let c = (1.0 - a * a).sqrt();
    let sqrt_pi = PI.sqrt();
    [
        0.5 / sqrt_pi,
        -(3.0f64.sqrt() / (6.0 * sqrt_pi)) * (1.0 + c + a + a / (1.0 + c)),
        (5.0f64.sqrt() / (20.0 * sqrt_pi))
            * (4.0 * a * (1.0 + c) - c * (1.0 + c) + 3.0 * (2.0 + c) / (1.0 + c)),
    ]
}

/// PG07's polynomial fit of `D` (section 5), `a = sin(theta)`:
/// `D_0 = 0.28209`, `D_1 = 0.08432 a^2 - 0.25073 a - 0.32494`,
/// `D_2 = -0.22230 a^3 + 0.22502 a^2 + 0.47398 a + 0.15950`.
#[must_use]
pub fn d_paper_fit_f64(sin_theta: f64) -> [f64; 3] {
    let a = sin_theta;
    [0.28209, (0.08432 * a - 0.25073) * a - 0.32494, ((-0.22230 * a + 0.22502) * a + 0.47398) * a + 0.15950]
}

/// [`d_paper_fit_f64`] in f32, as the GPU evaluates it (same Horner order).
#[must_use]
pub fn d_paper_fit(sin_theta: f32) -> [f32; 3] {
    let a = sin_theta;
    [0.28209, (0.08432 * a - 0.25073) * a - 0.32494, ((-0.22230 * a + 0.22502) * a + 0.47398) * a + 0.15950]
}

/// Relative squared error of PG07's fits of `D_1` and `D_2`, as fractions (not percent):
/// `integral_0^1 ((D_l(a) - fit_l(a)) / D_l(a))^2 da`, the mean over `sin(theta)` uniform in
/// `(0, 1]` (64-node Gauss-Legendre; the integrand is smooth and `D_l` never vanishes).
/// PG07 states 0.00016% and 0.00064%; this measure reproduces both to 2% (a grid mean with
/// 100 samples gives 0.00018% and 0.00063%, so the exact sampling the authors used matters
/// at that level).
#[must_use]
pub fn d_fit_relative_squared_error() -> [f64; 2] {
    let (x, w) = gauss_legendre(64);
    let mut err = [0.0; 2];
    for (x, w) in x.iter().zip(&w) {
        let a = 0.5 * (x + 1.0);
        let (exact, fit) = (d_exact(a), d_paper_fit_f64(a));
        for l in 1..3 {
            let r = (exact[l] - fit[l]) / exact[l];
            err[l - 1] += 0.5 * w * r * r;
        }
    }
    err
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::SQRT_4PI;
    use crate::indirect::brute_force::brute_force_m;
    use crate::indirect::{exact_operator, solid_angle, ZONAL_INDEX};

    // Closed form against the brute-force average of y(qhat): same accuracy argument.
    #[test]
    fn d_exact_matches_brute_force_integral() {
        for &a in &[0.01, 0.1, 0.35, 0.6, 0.8, 0.9, 0.99] {
            let (_, d, omega) = brute_force_m(a);
            assert!((omega - solid_angle(a)).abs() < 1e-12 * solid_angle(a).max(1.0));
            let exact = d_exact(a);
            for l in 0..3 {
                assert!((exact[l] - d[l]).abs() < 1e-11, "a={a} D{l}: {} vs {}", exact[l], d[l]);
            }
        }
    }

    // D_k omega = integral y_k(qhat) = M[0][k] / y00, and omega = 4 pi M[0][0]: the surface
    // quadrature against the closed form, over the whole range including a -> 0 and a -> 1
    // where the brute-force rule is poor. Rounding only: 1e-12.
    #[test]
    fn d_exact_is_row_zero_of_exact_operator() {
        for &a in &[1e-6, 1e-3, 0.05, 0.5, 0.95, 0.999, 1.0 - 1e-9] {
            let m = exact_operator(a);
            let omega = 4.0 * PI * m[0][0];
            assert!((omega - solid_angle(a)).abs() < 1e-12 * solid_angle(a), "a={a}: omega {omega}");
            let d = d_exact(a);
            for l in 0..3 {
                let from_m = m[0][ZONAL_INDEX[l]] / (SQRT_4PI.recip() * omega);
                assert!((from_m - d[l]).abs() < 1e-12, "a={a} D{l}: {from_m} vs {}", d[l]);
            }
        }
    }

    // Limits: a -> 0 gives (y00, -2/3 y10(z), 1/4 sqrt(5/4pi)), a = 1 gives y(-z).
    #[test]
    fn d_exact_limits() {
        let n1 = (3.0 / (4.0 * PI)).sqrt();
        let n2 = (5.0 / (4.0 * PI)).sqrt();
        let d0 = d_exact(0.0);
        assert!((d0[1] + 2.0 / 3.0 * n1).abs() < 1e-15 && (d0[2] - 0.25 * n2).abs() < 1e-15);
        let d1 = d_exact(1.0);
        assert!((d1[1] + n1).abs() < 1e-15 && (d1[2] - n2).abs() < 1e-15);
        // The a -> 1 quadrature joins the closed-form limit used at a = 1 (continuity of M).
        let (near, at) = (exact_operator(1.0 - 1e-10), exact_operator(1.0));
        for j in 0..9 {
            for k in 0..9 {
                assert!((near[j][k] - at[j][k]).abs() < 1e-4, "M[{j}][{k}] jumps at a = 1");
            }
        }
    }

    // PG07 states relative squared errors of 0.00016% (D1) and 0.00064% (D2), to two
    // significant digits. Their exact sampling of sin(theta) is unknown and moves the number
    // by a few percent (module doc of d_fit_relative_squared_error), so we require agreement
    // within 10%: a wrong sign, band or convention changes it by orders of magnitude.
    #[test]
    fn paper_fit_errors_match_paper() {
        let [e1, e2] = d_fit_relative_squared_error();
        assert!((e1 * 100.0 / 0.00016 - 1.0).abs() < 0.1, "D1: {}%", e1 * 100.0);
        assert!((e2 * 100.0 / 0.00064 - 1.0).abs() < 0.1, "D2: {}%", e2 * 100.0);
        // And pointwise: the fits stay within 0.006 of D (their worst point is a = 0 or 1).
        for k in 0..=1000 {
            let a = k as f64 / 1000.0;
            let (d, f) = (d_exact(a), d_paper_fit_f64(a));
            assert!((d[0] - f[0]).abs() < 1e-5);
            assert!((d[1] - f[1]).abs() < 0.003 && (d[2] - f[2]).abs() < 0.006, "a={a}");
        }
    }
}
