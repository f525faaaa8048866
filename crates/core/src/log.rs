//! The SH logarithm of one sphere blocker (SHEXP section 5; NOTES.md section 7): the vectors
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
//! Without the clamp this is exactly `ln(M_g) 1` (because `g - 1 = (M_g - I) 1`), so
//! `exp*(log*(g)) = g`; the clamp bounds the log where the truncated `g` is near 0 or
//! negative, at the price of a residual that grows with the blocker (measured in the tests).

use crate::exp::{product_eigen, sh_one};
use crate::zonal::sphere_visibility_zh;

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
    let max = eig.eigenvalues.max();
    let eps = LOG_EIGEN_CLAMP * max;
    let v = &eig.eigenvectors;
    let n = g.len();
    let one = sh_one(crate::basis::order_from_len(n));
    let g_minus_1: Vec<f64> = g.iter().zip(&one).map(|(a, b)| a - b).collect();
    // Coordinates in the eigenbasis, R (g - 1), scaled by q of the clamped eigenvalues.
    let w: Vec<f64> = (0..n)
        .map(|j| {
            let c: f64 = (0..n).map(|i| v[(i, j)] * g_minus_1[i]).sum();
            c * q(eig.eigenvalues[j].max(eps))
        })
        .collect();
    (0..n).map(|i| (0..n).map(|j| v[(i, j)] * w[j]).sum()).collect()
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
    let order = crate::basis::order_from_len(f.len());
    (0..order).map(|l| f[l * l + l]).collect()
}

/// ZH of the environment visibility `1 - cap(theta)` of a blocker along +z, from
/// `sin(theta)` in `[0, 1]`: `(sqrt(4 pi) - cap_0, -cap_1, ..., -cap_{order-1})`.
#[must_use]
pub fn environment_visibility_zh(order: usize, sin_theta: f64) -> Vec<f64> {
    let mut zh: Vec<f64> = sphere_visibility_zh(order, sin_theta).iter().map(|c| -c).collect();
    zh[0] += crate::exp::SQRT_4PI;
    zh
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
    let g = zh_along_z(&environment_visibility_zh(order, sin_theta));
    zonal_part(&log_reference(&g))
}
