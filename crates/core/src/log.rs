//! The SH logarithm of one sphere blocker (SHEXP section 5; docs/method.md section 3): the vectors
//! `O_i^log` that PG07 eq. 4 sums and exponentiates.
//!
//! A blocker of half-angle `theta` along +z leaves the distant environment visible where it
//! is not: the environment visibility is `1 - cap(theta)`, zonal. PG07 calls this `O_i`
//! ("occlusion"), and the exponentiated sum `O_p = exp*(sum_i O_i^log)` is the product of all
//! of them, i.e. the environment's total visibility at the receiver; this crate keeps the
//! paper's names.
//!
//! A binary function has no log (it is `-inf` where the function is 0), so SHEXP takes it in
//! the product algebra with a clamp: with `M_g = R^T D R` the product matrix of `g`,
//! `D_i <- max(D_i, eps)`, `eps = 0.02 max_i D_i`, and
//! `log*(g) = R^T q(D) R (g - 1)`, `q(x) = ln(x)/(x - 1)`, `q(1) = 1`.
//! Without the clamp this is exactly `ln(M_g) 1` (because `g - 1 = (M_g - I) 1`). Then
//! `exp*(log*(g)) = g` would hold if the product matrix of `ln(M_g) 1` were `ln(M_g)`; in
//! the truncated product algebra (not associative) it is only close, with a residual of
//! order `sin^8(theta)` (1e-10 at `sin(theta) = 0.1`, 2e-5 at 0.5) that grows as the
//! smallest eigenvalue of `M_g` approaches 0 (9e-4 at 0.7). Beyond 0.75 that eigenvalue is
//! below the clamp (and beyond 0.77 negative: the truncated `g` dips below 0): the clamp
//! bounds the log there, at the price of a residual of up to 5% near 0.9 (measured in the
//! tests).

use crate::basis::order_from_len;
use crate::exp::{product_eigen, sh_one};
use crate::zonal::sphere_occlusion_zh;

/// SHEXP's eigenvalue clamp: eigenvalues below this fraction of the largest are raised to it.
pub const LOG_EIGEN_CLAMP: f64 = 0.02;

/// `q(x) = ln(x)/(x - 1)`, continuous at `x = 1` (`q(1) = 1`); `ln_1p` keeps it accurate
/// near 1, where nearly all eigenvalues of a small blocker lie.
fn q(x: f64) -> f64 {
    let d = x - 1.0;
    if d == 0.0 {
        1.0
    } else {
        d.ln_1p() / d
    }
}

/// SHEXP's clamped SH log `log*(g) = R^T q(max(D, eps)) R (g - 1)` of a full SH vector `g`
/// (any order the Gaunt tensor supports), f64.
///
/// # Panics
/// If `g.len()` is not `n*n` for a supported order `n`.
#[must_use]
pub fn log_reference(g: &[f64]) -> Vec<f64> {
    let eig = product_eigen(g);
    let eps = LOG_EIGEN_CLAMP * eig.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let one = sh_one(order_from_len(g.len()));
    let g_minus_1: Vec<f64> = g.iter().zip(&one).map(|(a, b)| a - b).collect();
    eig.apply(|x| q(x.max(eps)), &g_minus_1)
}

/// The full SH vector (`order^2` values) of a zonal function along +z with ZH coefficients
/// `zh` (eq. 8 with `z' = +z` places `g_l` at index `(l, 0)`).
#[must_use]
pub fn zh_along_z(zh: &[f64]) -> Vec<f64> {
    let order = zh.len();
    let mut f = vec![0.0; order * order];
    for (l, &g) in zh.iter().enumerate() {
        f[l * l + l] = g;
    }
    f
}

/// The `(l, 0)` coefficients of a full SH vector: its ZH part along +z.
#[must_use]
pub fn zonal_part(f: &[f64]) -> Vec<f64> {
    let order = order_from_len(f.len());
    (0..order).map(|l| f[l * l + l]).collect()
}

/// ZH (`order` values) of SHEXP's log of the environment visibility `1 - cap(theta)` of one
/// blocker along +z, from `sin(theta)` in `[0, 1]`: the canonical `O^log(alpha)` of PG07
/// eq. 4, which the shader rotates to `dhat_i` with eq. 8. The clamped log of the full
/// vector, keeping its zonal (`m = 0`) terms (the others vanish up to rounding, since `M_g`
/// commutes with rotations about z).
///
/// # Panics
/// If `order` is 0 or above the Gaunt tensor's maximum.
#[must_use]
pub fn log_visibility_zh(order: usize, sin_theta: f64) -> Vec<f64> {
    let g = zh_along_z(&sphere_occlusion_zh(order, sin_theta));
    zonal_part(&log_reference(&g))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exp::{exp_reference, gaunt};
    use crate::zonal::{rotate_zh, sphere_visibility_zh};
    use glam::DVec3;

    fn norm(v: &[f64]) -> f64 {
        v.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    fn diff(a: &[f64], b: &[f64]) -> f64 {
        norm(&a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>())
    }

    #[test]
    fn q_is_continuous_at_one() {
        assert_eq!(q(1.0), 1.0);
        for d in [1e-12, 1e-8, 1e-4] {
            // q(1 + d) = 1 - d/2 + d^2/3 - ...
            // (plus rounding: 1 + d itself is rounded to 1e-16)
            assert!((q(1.0 + d) - (1.0 - d / 2.0)).abs() < d * d + 1e-15, "d = {d}");
        }
        assert!((q(0.02) - 0.02f64.ln() / (0.02 - 1.0)).abs() < 1e-15);
    }

    // Independent truth: without the clamp, log*(g) = ln(M_g) 1, whose Taylor series
    // ln(I + X) 1 = sum_k (-1)^{k+1} X^k 1 / k (X = M_g - I, applied with SH products only)
    // converges for eigenvalues in (0, 2). For sin(theta) <= 0.4 the eigenvalues of the
    // blocker's product matrix lie in [0.55, 1.05], so 200 terms leave < 1e-14.
    #[test]
    fn unclamped_log_matches_the_log_series() {
        let product = gaunt(4);
        for a in [0.05, 0.2, 0.4] {
            let g = zh_along_z(&sphere_occlusion_zh(4, a));
            let one = sh_one(4);
            let mut term = one.clone();
            let mut series = vec![0.0; 16];
            for k in 1..=200 {
                // term <- (M_g - I) term
                term = product.product(&g, &term).iter().zip(&term).map(|(x, t)| x - t).collect();
                let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                series.iter_mut().zip(&term).for_each(|(s, t)| *s += sign * t / k as f64);
            }
            let log = log_reference(&g);
            assert!(diff(&log, &series) < 1e-12 * norm(&series), "sin theta {a}");
        }
    }

    // M_g commutes with rotations about z for zonal g, so its log is zonal: the off-zonal
    // coefficients are rounding.
    #[test]
    fn log_of_a_zonal_vector_is_zonal() {
        for a in [0.1, 0.5, 0.8, 1.0] {
            let log = log_reference(&zh_along_z(&sphere_occlusion_zh(4, a)));
            for (i, v) in log.iter().enumerate() {
                if ![0, 2, 6, 12].contains(&i) {
                    assert!(v.abs() < 1e-13, "sin theta {a}: coefficient {i} = {v:e}");
                }
            }
        }
    }

    // exp* of the (rotated) log reproduces the blocker's visibility 1 - cap. Two effects
    // limit it: the truncated product is not associative, so even the unclamped log's exp*
    // is not g (measured 1.4e-10 at 0.1, 7.9e-7 at 0.3, 2.4e-5 at 0.5, growing to 8.9e-4 at
    // 0.7 as the smallest eigenvalue of M_g approaches 0), and beyond 0.75 the eigenvalue
    // clamp changes the log itself (measured 2.3e-2 at 0.8, 5.1e-2 at 0.9, 1.8e-2 at 1.0).
    // Bounds: 3x the measurements; rotation does not change the error (exp* commutes with
    // rotations).
    #[test]
    fn exp_of_log_reproduces_the_visibility() {
        let dir = DVec3::new(0.3, -0.8, 0.52).normalize();
        for (a, tol) in [
            (0.1, 5e-10),
            (0.3, 2.5e-6),
            (0.5, 7.5e-5),
            (0.7, 2.7e-3),
            (0.8, 7e-2),
            (0.9, 0.15),
            (1.0, 5.5e-2),
        ] {
            let g = rotate_zh(&sphere_occlusion_zh(4, a), dir);
            let e = exp_reference(&rotate_zh(&log_visibility_zh(4, a), dir));
            let err = diff(&e, &g) / norm(&g);
            assert!(err < tol, "sin theta {a}: {err:e}");
        }
    }

    // First order: log*(1 - c) = -c - c*c/2 - ..., and |c*c| <= max|c| |c|, so for a small
    // cap |log + c| <= (max|c|/2 + O(max|c|^2)) |c| (measured ratio 0.31 of max|c|).
    #[test]
    fn small_blocker_log_is_minus_the_cap() {
        for a in [0.02, 0.05, 0.1] {
            let cap = sphere_visibility_zh(4, a);
            let log = log_visibility_zh(4, a);
            let peak: f64 = cap
                .iter()
                .enumerate()
                .map(|(l, c)| c * ((2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)).sqrt())
                .sum();
            let err = norm(&cap.iter().zip(&log).map(|(c, l)| c + l).collect::<Vec<_>>());
            assert!(err <= 0.5 * peak * norm(&cap), "sin theta {a}: {err:e} vs {:e}", peak * norm(&cap));
        }
    }

    #[test]
    fn no_blocker_has_zero_log() {
        assert!(log_visibility_zh(4, 0.0).iter().all(|v| v.abs() < 1e-15));
    }
}
