//! The SH exponential `exp*` of PG07 eq. 4 (`O_p ~= exp*(sum_i O_i^log)`), as SHEXP
//! (Ren et al. 2006, section 5) defines and approximates it (docs/method.md section 3).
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

use crate::basis::{order_from_len, INV_SQRT_4PI, SQRT_4PI};
use crate::gaunt::{Gaunt, GAUNT_MAX_ORDER};
use crate::lut::Lut;
use crate::ol::OlTable;
use crate::product::square16;

/// The Gaunt tensor of `order`, built once per process.
///
/// # Panics
/// If `order` is 0 or above [`GAUNT_MAX_ORDER`].
pub(crate) fn gaunt(order: usize) -> &'static Gaunt {
    static CACHE: [OnceLock<Gaunt>; GAUNT_MAX_ORDER + 1] = [const { OnceLock::new() }; GAUNT_MAX_ORDER + 1];
    assert!((1..=GAUNT_MAX_ORDER).contains(&order), "SH order must be in 1..={GAUNT_MAX_ORDER}");
    CACHE[order].get_or_init(|| Gaunt::new(order))
}

/// A symmetric eigen-decomposition `A = V diag(values) V^T`.
pub(crate) struct SymmetricEigen {
    /// Eigenvalues, unordered.
    pub values: Vec<f64>,
    /// Eigenvectors as the columns of an `n x n` row-major matrix: `vectors[i * n + j]` is
    /// component `i` of eigenvector `j`.
    pub vectors: Vec<f64>,
}

impl SymmetricEigen {
    /// Cyclic Jacobi rotations on the symmetric `n x n` row-major matrix `a` until the
    /// off-diagonal part is below `1e-15` of the matrix norm (quadratic convergence: under ten
    /// sweeps for `16 x 16`). Jacobi is accurate to rounding on every symmetric matrix; we do
    /// not use nalgebra's `SymmetricEigen` because it returns wrong decompositions of some of
    /// the product matrices met here (reconstruction errors up to 0.2 for order-4 blocker
    /// visibilities; nalgebra issue #1109 reports a similar defect).
    pub fn jacobi(n: usize, mut a: Vec<f64>) -> Self {
        const MAX_SWEEPS: usize = 64;
        let mut v = vec![0.0; n * n];
        for i in 0..n {
            v[i * n + i] = 1.0;
        }
        let total: f64 = a.iter().map(|x| x * x).sum();
        for _ in 0..MAX_SWEEPS {
            let off: f64 = (0..n)
                .flat_map(|p| ((p + 1)..n).map(move |q| (p, q)))
                .map(|(p, q)| a[p * n + q].powi(2))
                .sum();
            if off <= 1e-30 * total {
                break;
            }
            for p in 0..n {
                for q in (p + 1)..n {
                    let apq = a[p * n + q];
                    if apq == 0.0 {
                        continue;
                    }
                    // Rotation J in the (p, q) plane with A <- J^T A J zeroing A_pq:
                    // t = tan(phi) is the smaller root of t^2 + 2 theta t - 1 = 0.
                    let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                    let t = if theta.abs() > 1e150 {
                        0.5 / theta
                    } else {
                        theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                    };
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for k in 0..n {
                        let (akp, akq) = (a[k * n + p], a[k * n + q]);
                        a[k * n + p] = c * akp - s * akq;
                        a[k * n + q] = s * akp + c * akq;
                    }
                    for k in 0..n {
                        let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                        a[p * n + k] = c * apk - s * aqk;
                        a[q * n + k] = s * apk + c * aqk;
                    }
                    for k in 0..n {
                        let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                        v[k * n + p] = c * vkp - s * vkq;
                        v[k * n + q] = s * vkp + c * vkq;
                    }
                }
            }
        }
        Self { values: (0..n).map(|i| a[i * n + i]).collect(), vectors: v }
    }

    /// `phi(A) x` for a scalar function `phi`: `V diag(phi(values)) V^T x`.
    pub fn apply(&self, phi: impl Fn(f64) -> f64, x: &[f64]) -> Vec<f64> {
        let n = self.values.len();
        let v = &self.vectors;
        let w: Vec<f64> =
            (0..n).map(|j| phi(self.values[j]) * (0..n).map(|i| v[i * n + j] * x[i]).sum::<f64>()).collect();
        (0..n).map(|i| (0..n).map(|j| v[i * n + j] * w[j]).sum()).collect()
    }
}

/// Eigen-decomposition of the product matrix `M_f` (SHEXP's reference exp and log).
pub(crate) fn product_eigen(f: &[f64]) -> SymmetricEigen {
    let order = order_from_len(f.len());
    SymmetricEigen::jacobi(f.len(), gaunt(order).product_matrix(f))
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

/// Reference `exp*(f) = exp(M_f) 1` by the symmetric eigen-decomposition `M_f = V L V^T`
/// (Jacobi): `exp*(f)_i = sqrt(4 pi) sum_j e^{L_j} V_ij V_0j`. f64, any order up to
/// [`GAUNT_MAX_ORDER`].
///
/// # Panics
/// If `f.len()` is not `n*n` for an order `n` in `1..=GAUNT_MAX_ORDER`.
#[must_use]
pub fn exp_reference(f: &[f64]) -> Vec<f64> {
    let order = order_from_len(f.len());
    product_eigen(f).apply(f64::exp, &sh_one(order))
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

/// `2^-k` exactly, as an f32 bit pattern: biased exponent `127 - k`, zero mantissa
/// (`k <= 126`, so the result is a normal number).
fn inv_pow2(k: u32) -> f32 {
    f32::from_bits((127 - k) << 23)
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
/// Multiplying by `s` is exact in binary floating point, so the scaling adds no rounding;
/// the GPU matches this function to f32 rounding (summation order, fused multiply-adds and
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
    let s = inv_pow2(squarings);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::{log_visibility_zh, zh_along_z, zonal_part};
    use crate::zonal::rotate_zh;
    use glam::DVec3;
    use proptest::prelude::*;

    fn rel(x: &[f64], reference: &[f64]) -> f64 {
        let d: f64 = x.iter().zip(reference).map(|(a, b)| (a - b) * (a - b)).sum();
        (d / reference.iter().map(|b| b * b).sum::<f64>()).sqrt()
    }

    fn ol4() -> &'static OlTable {
        static OL: OnceLock<OlTable> = OnceLock::new();
        OL.get_or_init(|| OlTable::fit(4, OlTable::DEFAULT_LEN))
    }

    fn unit(theta: f64, phi: f64) -> DVec3 {
        DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    }

    // Jacobi is backward stable: V diag(L) V^T reproduces the matrix and V is orthogonal to
    // rounding (1e-13 for entries of size ~1 summed over 16 terms).
    #[test]
    fn jacobi_reconstructs_blocker_product_matrices() {
        for k in 0..=64 {
            let a = k as f64 / 64.0;
            let g = zh_along_z(&crate::zonal::sphere_occlusion_zh(4, a));
            let m = gaunt(4).product_matrix(&g);
            let e = SymmetricEigen::jacobi(16, m.clone());
            for i in 0..16 {
                for j in 0..16 {
                    let r: f64 =
                        (0..16).map(|p| e.vectors[i * 16 + p] * e.values[p] * e.vectors[j * 16 + p]).sum();
                    let o: f64 = (0..16).map(|p| e.vectors[p * 16 + i] * e.vectors[p * 16 + j]).sum();
                    assert!((r - m[i * 16 + j]).abs() < 1e-13, "sin theta {a}: reconstruction ({i},{j})");
                    assert!(
                        (o - if i == j { 1.0 } else { 0.0 }).abs() < 1e-13,
                        "sin theta {a}: orthogonality"
                    );
                }
            }
        }
    }

    // Independent truth: the Taylor series of exp(M_f) 1 summed with SH products only (PS
    // without squaring) converges to the eigen-decomposition result; 40 terms leave a
    // remainder below |M_f|^40/40! < 1e-14 for these inputs, so only rounding remains.
    #[test]
    fn reference_matches_unsquared_product_series() {
        for (a, dir) in [(0.3, unit(0.4, 1.0)), (0.7, unit(2.0, -0.5)), (0.95, DVec3::Z)] {
            let f = rotate_zh(&log_visibility_zh(4, a), dir);
            let r = exp_reference(&f);
            assert!(rel(&exp_ps(&f, 40, 0), &r) < 1e-12, "sin theta {a}");
        }
        let f3 = rotate_zh(&log_visibility_zh(3, 0.6), unit(1.0, 2.0));
        assert!(rel(&exp_ps(&f3, 40, 0), &exp_reference(&f3)) < 1e-12, "order 3");
    }

    #[test]
    fn exp_of_a_constant_is_the_scalar_exp() {
        let mut f = vec![0.0; 16];
        f[0] = 1.3;
        let e = exp_reference(&f);
        assert!((e[0] - SQRT_4PI * (1.3 * INV_SQRT_4PI).exp()).abs() < 1e-13);
        assert!(e[1..].iter().all(|v| v.abs() < 1e-14));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        // DC isolation is exact: M_1 = I commutes with M_fhat (rounding only).
        #[test]
        fn dc_isolation_is_exact(f in proptest::collection::vec(-1.0f64..1.0, 16)) {
            let (dc, fhat) = dc_isolate(&f);
            let whole = exp_reference(&f);
            let split: Vec<f64> = exp_reference(&fhat).iter().map(|v| v * dc.exp()).collect();
            prop_assert!(rel(&split, &whole) < 1e-12);
            prop_assert_eq!(fhat[0], 0.0);
            prop_assert!((dc * SQRT_4PI - f[0]).abs() < 1e-15);
        }

        // exp* commutes with rotations (M_{Rf} = R M_f R^T): exp* of a rotated zonal vector
        // is the rotated zonal exp* (rounding only).
        #[test]
        fn exp_is_rotation_equivariant(
            zh in proptest::collection::vec(-1.5f64..1.5, 4),
            theta in 0.0f64..std::f64::consts::PI,
            phi in 0.0f64..std::f64::consts::TAU,
        ) {
            let d = unit(theta, phi);
            let direct = exp_reference(&rotate_zh(&zh, d));
            let rotated = rotate_zh(&zonal_part(&exp_reference(&zh_along_z(&zh))), d);
            prop_assert!(rel(&direct, &rotated) < 1e-12);
        }

        // For zonal a, b along one axis exp*(a) * exp*(b) = exp*(a + b) holds without
        // truncation; order-4 truncation leaves M_a, M_b not quite commuting and the product
        // not associative, an error of third order in the DC-free magnitudes (the DC part
        // factors out exactly): measured up to 1.2e-3 (|a| + |b|)^3, bound 1e-2 (|a| + |b|)^3.
        #[test]
        fn zonal_exp_is_nearly_multiplicative(
            a in proptest::collection::vec(-0.2f64..0.2, 4),
            b in proptest::collection::vec(-0.2f64..0.2, 4),
            dc in -1.0f64..1.0,
        ) {
            let (mut fa, fb) = (zh_along_z(&a), zh_along_z(&b));
            let size = dc_free_norm(&fa) + dc_free_norm(&fb);
            fa[0] = dc;
            let sum: Vec<f64> = fa.iter().zip(&fb).map(|(x, y)| x + y).collect();
            let product = gaunt(4).product(&exp_reference(&fa), &exp_reference(&fb));
            prop_assert!(rel(&product, &exp_reference(&sum)) <= 1e-2 * size.powi(3) + 1e-14);
        }

        // HYB converges as squarings grow for small inputs: OL's error halves with each
        // squaring until the squarings' own (non-associativity) error, fourth order in
        // |f|, takes over (below 1e-3 at |fhat| <= 0.6; measured 5e-4).
        #[test]
        fn hyb_converges_for_small_inputs(
            f in proptest::collection::vec(-1.0f64..1.0, 16),
            size in 0.05f64..0.6,
        ) {
            let norm = dc_free_norm(&f).max(1e-9);
            let f: Vec<f64> = f.iter().map(|v| v * size / norm).collect();
            let r = exp_reference(&f);
            let e0 = rel(&exp_hyb(&f, 0, ol4()), &r);
            let e4 = rel(&exp_hyb(&f, 4, ol4()), &r);
            let e6 = rel(&exp_hyb(&f, 6, ol4()), &r);
            // Where OL's error is already near the squarings' own floor (their
            // non-associativity error, measured up to 5e-4 over this range), a 4x gain is
            // impossible: require it only above 2e-4.
            prop_assert!(e4 < (e0 / 4.0).max(2e-4), "k=0 {e0:e}, k=4 {e4:e}");
            prop_assert!(e6 < 1e-3, "k=6 {e6:e}");
        }

        // The f32 GPU algorithm is the f64 HYB to f32 rounding (relative 1e-5 after up to 4
        // squarings of values of size ~1; measured about 1e-6).
        #[test]
        fn hyb16_matches_f64_hyb(
            f in proptest::collection::vec(-1.5f64..1.5, 16),
            k in 0u32..=4,
        ) {
            let f32s: [f32; 16] = std::array::from_fn(|i| f[i] as f32);
            let f: Vec<f64> = f32s.iter().map(|&v| f64::from(v)).collect();
            let gpu: Vec<f64> = exp_hyb16(&f32s, k, &ol4().lut).iter().map(|&v| f64::from(v)).collect();
            prop_assert!(rel(&gpu, &exp_hyb(&f, k, ol4())) < 1e-5);
        }
    }

    // OL is fit on single blockers, so on one blocker it reproduces the visibility 1 - cap up
    // to the fit's residual, small for small blockers (measured 6e-6 at 0.05, 1.4e-3 at 0.3,
    // 2.3e-2 at 0.7) and large for near-hemispheres (0.17 at 0.9), which is why the shader
    // uses HYB; bounds 2x the measurements.
    #[test]
    fn ol_reproduces_single_blockers() {
        for (a, tol) in [(0.05, 1.2e-5), (0.3, 3e-3), (0.7, 5e-2), (0.9, 0.35)] {
            let f = zh_along_z(&log_visibility_zh(4, a));
            let g = zh_along_z(&crate::zonal::sphere_occlusion_zh(4, a));
            let e = rel(&exp_ol(&f, ol4()), &g);
            assert!(e < tol, "sin theta {a}: {e:e}");
        }
    }

    #[test]
    fn scale_is_an_exact_power_of_two() {
        for k in 0..=126 {
            assert_eq!(inv_pow2(k), 1.0 / 2f32.powi(k as i32), "k = {k}");
        }
    }

    // A tiny input is in the first-order regime, where OL's (a, b) = (1, 1):
    // exp*(f) = 1 + f to second order (1e-12 here) plus f32 rounding, which the squarings
    // accumulate on the DC term (a few ulps of 3.54, 4e-6 allowed).
    #[test]
    fn hyb16_of_a_tiny_input_is_one_plus_it() {
        let tiny: [f32; 16] = std::array::from_fn(|i| if i == 2 { 1e-6 } else { 0.0 });
        for k in 0..4 {
            let g = exp_hyb16(&tiny, k, &ol4().lut);
            assert!((g[0] - SQRT_4PI as f32).abs() < 4e-6, "k = {k}: {}", g[0]);
            assert!((g[2] - 1e-6).abs() < 1e-11, "k = {k}: {}", g[2]);
        }
    }
}
