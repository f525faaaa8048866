//! The SH exponential `exp*` of PG07 eq. 4 (`O_p ~= exp*(sum_i O_i^log)`), as SHEXP
//! (Ren et al. 2006, section 5) defines and approximates it (NOTES.md section 6).
//!
//! With `M_f` the (symmetric) product matrix of `f`, `(M_f)_ik = sum_j Gamma_ijk f_j`,
//! `exp*(f) = exp(M_f) 1`, where `1 = (sqrt(4 pi), 0, ..., 0)` is the SH vector of the constant
//! function 1. Methods:
//!
//! - [`exp_reference`]: `exp(M_f)` by a dense symmetric eigen-decomposition, f64 (slow, exact
//!   up to rounding);
//! - DC isolation ([`dc_isolate`]): `f = (f_0/sqrt(4 pi)) 1 + fhat` and, since `M_1 = I`
//!   commutes with everything, `exp*(f) = exp(f_0/sqrt(4 pi)) exp*(fhat)` exactly;
//! - PS ([`exp_ps`]): the Taylor series `sum_j fhat^{*j}/j!` with scaling and squaring;
//! - OL ([`exp_ol`]): `exp*(fhat) ~= a(|fhat|) 1 + b(|fhat|) fhat` from SHEXP's optimal-linear
//!   table ([`crate::ol::OlTable`]);
//! - HYB ([`exp_hyb`], and [`exp_hyb16`], the GPU's f32 algorithm): OL on `fhat / 2^k`, then
//!   `k` SH squarings.
//!
//! The f64 functions take any order up to [`GAUNT_MAX_ORDER`] (vectors of `n*n` values);
//! [`exp_hyb16`] is order 4 only.

use std::sync::OnceLock;

use nalgebra::{DMatrix, Dyn, SymmetricEigen};

use crate::basis::order_from_len;
use crate::gaunt::{Gaunt, GAUNT_MAX_ORDER};
use crate::lut::Lut;
use crate::ol::OlTable;
use crate::product::square16;

/// `sqrt(4 pi)`: the DC coefficient of the constant function 1.
pub const SQRT_4PI: f64 = 3.544_907_701_811_032;

/// `1/sqrt(4 pi) = y_00`: a DC coefficient `f_0` is the constant `f_0/sqrt(4 pi)`.
pub const INV_SQRT_4PI: f64 = 0.282_094_791_773_878_14;

/// The Gaunt tensor of `order`, built once per process.
///
/// # Panics
/// If `order` is 0 or above [`GAUNT_MAX_ORDER`].
pub(crate) fn gaunt(order: usize) -> &'static Gaunt {
    static CACHE: [OnceLock<Gaunt>; GAUNT_MAX_ORDER + 1] = [const { OnceLock::new() }; GAUNT_MAX_ORDER + 1];
    assert!((1..=GAUNT_MAX_ORDER).contains(&order), "SH order must be in 1..={GAUNT_MAX_ORDER}");
    CACHE[order].get_or_init(|| Gaunt::new(order))
}

/// Eigen-decomposition of the product matrix `M_f` (SHEXP's reference exp and log).
pub(crate) fn product_eigen(f: &[f64]) -> SymmetricEigen<f64, Dyn> {
    let order = order_from_len(f.len());
    let n = f.len();
    let m = gaunt(order).product_matrix(f);
    SymmetricEigen::new(DMatrix::from_row_slice(n, n, &m))
}

/// The SH vector of the constant function 1 at `order`: `(sqrt(4 pi), 0, ..., 0)`.
#[must_use]
pub fn sh_one(order: usize) -> Vec<f64> {
    let mut one = vec![0.0; order * order];
    if let Some(dc) = one.first_mut() {
        *dc = SQRT_4PI;
    }
    one
}

/// DC isolation: `(f_0/sqrt(4 pi), fhat)` with `fhat` = `f` with `f_0` zeroed, so that
/// `f = (f_0/sqrt(4 pi)) 1 + fhat` and `exp*(f) = exp(f_0/sqrt(4 pi)) exp*(fhat)`.
///
/// # Panics
/// If `f` is empty.
#[must_use]
pub fn dc_isolate(f: &[f64]) -> (f64, Vec<f64>) {
    assert!(!f.is_empty(), "an SH vector has at least one coefficient");
    let mut fhat = f.to_vec();
    fhat[0] = 0.0;
    (f[0] * INV_SQRT_4PI, fhat)
}

/// Euclidean norm of the DC-free part `|fhat|` (the OL table's abscissa).
#[must_use]
pub fn dc_free_norm(f: &[f64]) -> f64 {
    f.iter().skip(1).map(|v| v * v).sum::<f64>().sqrt()
}

/// Reference `exp*(f) = exp(M_f) 1` by the symmetric eigen-decomposition `M_f = V L V^T`:
/// `exp*(f)_i = sqrt(4 pi) sum_j e^{L_j} V_ij V_0j`. f64, any order up to
/// [`GAUNT_MAX_ORDER`].
///
/// # Panics
/// If `f.len()` is not `n*n` for an order `n` in `1..=GAUNT_MAX_ORDER`.
#[must_use]
pub fn exp_reference(f: &[f64]) -> Vec<f64> {
    apply_to_one(&product_eigen(f), f64::exp)
}

/// `phi(M) 1` for a decomposed symmetric `M` and a scalar function `phi`.
fn apply_to_one(eig: &SymmetricEigen<f64, Dyn>, phi: impl Fn(f64) -> f64) -> Vec<f64> {
    let v = &eig.eigenvectors;
    let n = v.nrows();
    let weights: Vec<f64> = (0..n).map(|j| phi(eig.eigenvalues[j]) * v[(0, j)] * SQRT_4PI).collect();
    (0..n).map(|i| (0..n).map(|j| weights[j] * v[(i, j)]).sum()).collect()
}

/// `g <- g * g` (SH product, truncated to the order) `k` times, f64.
fn square_k(mut g: Vec<f64>, k: u32) -> Vec<f64> {
    if k > 0 {
        let gaunt = gaunt(order_from_len(g.len()));
        for _ in 0..k {
            g = gaunt.product(&g, &g);
        }
    }
    g
}

/// PS: SHEXP's product series with scaling and squaring. With `h = fhat / 2^squarings`,
/// `exp*(f) ~= exp(f_0/sqrt(4 pi)) (sum_{j=0..=terms} h^{*j} / j!)^{*2^squarings}`. f64.
///
/// # Panics
/// As [`exp_reference`].
#[must_use]
pub fn exp_ps(f: &[f64], terms: usize, squarings: u32) -> Vec<f64> {
    let order = order_from_len(f.len());
    let gaunt = gaunt(order);
    let (dc, mut h) = dc_isolate(f);
    let scale = 0.5f64.powi(squarings as i32);
    h.iter_mut().for_each(|v| *v *= scale);
    let mut term = sh_one(order);
    let mut sum = term.clone();
    for j in 1..=terms {
        term = gaunt.product(&term, &h);
        let inv = 1.0 / j as f64;
        term.iter_mut().for_each(|v| *v *= inv);
        sum.iter_mut().zip(&term).for_each(|(s, t)| *s += t);
    }
    let e = dc.exp();
    square_k(sum, squarings).into_iter().map(|v| v * e).collect()
}

/// OL: `exp*(f) ~= exp(f_0/sqrt(4 pi)) (a 1 + b fhat)`, `(a, b)` the OL table sampled (f64
/// interpolation) at `|fhat|`. Norms beyond the table's range use its last entry, so OL alone
/// is only meant for single-blocker-sized inputs; [`exp_hyb`] scales bigger ones into range.
/// Equals `exp_hyb(f, 0, ol)`.
///
/// # Panics
/// If `f`'s order differs from the table's.
#[must_use]
pub fn exp_ol(f: &[f64], ol: &OlTable) -> Vec<f64> {
    exp_hyb(f, 0, ol)
}

/// HYB: OL applied to `fhat / 2^squarings`, squared `squarings` times, times the DC factor:
/// `exp*(f) ~= exp(f_0/sqrt(4 pi)) (a 1 + b fhat/2^k)^{*2^k}`, `(a, b)` sampled at
/// `|fhat|/2^k`. f64; [`exp_hyb16`] is the GPU's f32 version.
///
/// # Panics
/// If `f`'s order differs from the table's.
#[must_use]
pub fn exp_hyb(f: &[f64], squarings: u32, ol: &OlTable) -> Vec<f64> {
    let order = order_from_len(f.len());
    assert_eq!(order, ol.order, "OL table of order {} used on an order-{order} vector", ol.order);
    let (dc, fhat) = dc_isolate(f);
    let scale = 0.5f64.powi(squarings as i32);
    let [a, b] = ol.lut.sample_f64(dc_free_norm(&fhat) * scale);
    let mut g: Vec<f64> = fhat.iter().map(|v| b * scale * v).collect();
    g[0] = a * SQRT_4PI;
    let e = dc.exp();
    square_k(g, squarings).into_iter().map(|v| v * e).collect()
}

/// HYB exponential of an order-4 vector in f32: exactly the algorithm the GPU's WGSL runs
/// (port it step by step; `square16` is the generated straight-line squaring of
/// [`crate::product`], which has a generated WGSL twin). With `k = squarings`:
///
/// 1. DC isolation: `dc = f[0] * INV_SQRT_4PI` (the f32 constant `0.28209479`); `fhat` is
///    `f[1..16]`.
/// 2. Norm: `n = sqrt(f[1]^2 + ... + f[15]^2)` (the DC term excluded).
/// 3. Scale: `s = 2^-k` exactly (WGSL `ldexp(1.0, -i32(k))`).
/// 4. OL lookup: `(a, b) = lut_sample_ol(n * s)`, i.e. [`Lut::sample`] of the OL table.
/// 5. Linear start: `g[0] = a * SQRT_4PI` (f32 `3.5449077`); `g[i] = (b * s) * f[i]` for
///    `i = 1..16`.
/// 6. Square `k` times: `g = square16(g)`.
/// 7. DC factor: `e = exp(dc)`; return `e * g[i]` for all 16 coefficients.
///
/// Multiplying by `s` is exact in binary floating point, so steps 3-5 add no rounding
/// beyond the table's; the GPU matches this function to f32 rounding (summation order and
/// `exp` ulps may differ).
///
/// # Panics
/// If `squarings > 126` (`2^-k` would not be a normal f32; each squaring costs one product,
/// and a handful is all that is useful).
#[must_use]
pub fn exp_hyb16(f: &[f32; 16], squarings: u32, ol: &Lut<2>) -> [f32; 16] {
    let dc = f[0] * INV_SQRT_4PI as f32;
    let norm = f[1..].iter().map(|v| v * v).sum::<f32>().sqrt();
    assert!(squarings <= 126, "at most 126 HYB squarings, got {squarings}");
    // 2^-k as an f32 bit pattern: biased exponent 127 - k, zero mantissa.
    let s = f32::from_bits((127 - squarings) << 23);
    let [a, b] = ol.sample(norm * s);
    let bs = b * s;
    let mut g: [f32; 16] = std::array::from_fn(|i| bs * f[i]);
    g[0] = a * SQRT_4PI as f32;
    for _ in 0..squarings {
        g = square16(&g);
    }
    let e = dc.exp();
    g.map(|v| e * v)
}
