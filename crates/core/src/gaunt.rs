//! The SH triple-product (Gaunt) tensor `Gamma_ijk = integral y_i y_j y_k ds` and the dense
//! reference product built on it (docs/method.md section 2; SHEXP section 4).
//!
//! The SH product `f * g` is the projection of the pointwise product onto the same order,
//! `(f * g)_i = sum_jk Gamma_ijk f_j g_k`, and `M_f` with `(M_f)_ik = sum_j Gamma_ijk f_j` is
//! the (symmetric) product matrix used by SHEXP's reference exponential and logarithm.
//!
//! The tensor is integrated exactly and deterministically: each basis function is expanded as
//! a polynomial in `x, y, z` (the recurrence of [`crate::basis::sh_eval`], done on
//! coefficients) and monomials are integrated in closed form,
//! `integral x^a y^b z^c ds = 4 pi (a-1)!! (b-1)!! (c-1)!! / (a+b+c+1)!!` for even `a, b, c`
//! (0 otherwise). Only IEEE `+ - * / sqrt` are involved, so the tensor, and the product code
//! generated from it (`codegen.rs`), are bit-identical on every platform. Tests check it
//! against Gauss quadrature.

use crate::basis::k_lm;
use std::f64::consts::{PI, SQRT_2};

/// Highest order [`Gaunt::new`] supports: the polynomial coefficients grow with the band and
/// their cancellation costs precision (measured against quadrature: 1.1e-15 at order 4,
/// 4.2e-14 at order 6, 2.2e-12 at order 8).
pub const GAUNT_MAX_ORDER: usize = 6;

/// Entries smaller than this are zero by the selection rules (they are rounding residue).
const ZERO_THRESHOLD: f64 = 1e-12;

/// Sparse triple-product tensor of one order.
#[derive(Clone, Debug, PartialEq)]
pub struct Gaunt {
    /// Order `n` (bands `0..n`); indices run over `0..n*n`.
    pub order: usize,
    /// Every nonzero entry `(i, j, k, Gamma_ijk)` with `|Gamma_ijk| > 1e-12`, for all ordered
    /// index triples (the tensor is fully symmetric, so each unordered triple appears once per
    /// distinct permutation). Sorted by `(i, j, k)`.
    pub entries: Vec<(u8, u8, u8, f64)>,
}

/// A polynomial in `x, y, z`: terms `(a, b, c, coefficient)` of `x^a y^b z^c`.
type Poly = Vec<(u32, u32, u32, f64)>;

/// A polynomial in `x, y`: terms `(a, b, coefficient)` of `x^a y^b`.
type Poly2 = Vec<(u32, u32, f64)>;

/// `y_lm` for all `l < order` as polynomials, in index order.
fn basis_polynomials(order: usize) -> Vec<Poly> {
    let mut out = vec![Poly::new(); order * order];
    // (Re, Im) (x + i y)^m as polynomials in x, y: binomial expansion.
    let trig = |m: usize| -> (Poly2, Poly2) {
        let (mut re, mut im) = (Vec::new(), Vec::new());
        let mut binom = 1.0;
        for k in 0..=m {
            // term binom(m,k) x^(m-k) (i y)^k, i^k = 1, i, -1, -i.
            let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
            let term = ((m - k) as u32, k as u32, sign * binom);
            if k % 2 == 0 {
                re.push(term);
            } else {
                im.push(term);
            }
            binom = binom * (m - k) as f64 / (k + 1) as f64;
        }
        (re, im)
    };
    for m in 0..order {
        // Q_l^m(z) coefficients by the recurrence of basis::sh_eval.
        let q_mm: f64 = (1..=m).map(|k| -((2 * k - 1) as f64)).product();
        let mut q_prev: Vec<f64> = Vec::new();
        let mut q: Vec<f64> = vec![q_mm];
        let (re, im) = trig(m);
        for l in m..order {
            if l == m + 1 {
                q_prev = std::mem::replace(&mut q, vec![0.0, (2 * m + 1) as f64 * q_mm]);
            } else if l > m + 1 {
                let mut next = vec![0.0; q.len() + 1];
                for (p, &c) in q.iter().enumerate() {
                    next[p + 1] += (2 * l - 1) as f64 * c;
                }
                for (p, &c) in q_prev.iter().enumerate() {
                    next[p] -= (l + m - 1) as f64 * c;
                }
                for c in &mut next {
                    *c /= (l - m) as f64;
                }
                q_prev = std::mem::replace(&mut q, next);
            }
            let norm = if m == 0 { k_lm(l, 0) } else { SQRT_2 * k_lm(l, m) };
            let expand = |t: &[(u32, u32, f64)]| -> Poly {
                let mut p = Poly::new();
                for &(a, b, ct) in t {
                    for (c, &cq) in q.iter().enumerate() {
                        if cq != 0.0 {
                            p.push((a, b, c as u32, norm * ct * cq));
                        }
                    }
                }
                p
            };
            let base = l * l + l;
            out[base + m] = expand(&re);
            if m > 0 {
                out[base - m] = expand(&im);
            }
        }
    }
    out
}

/// `integral x^a y^b z^c ds / (4 pi)` over the unit sphere.
fn monomial_mean(a: u32, b: u32, c: u32) -> f64 {
    if a % 2 == 1 || b % 2 == 1 || c % 2 == 1 {
        return 0.0;
    }
    // (a-1)!!(b-1)!!(c-1)!!/(a+b+c+1)!!, accumulated as a product of ratios.
    let dfact = |n: u32| -> f64 { (1..=n).rev().step_by(2).map(f64::from).product() };
    let num = dfact(a.saturating_sub(1)) * dfact(b.saturating_sub(1)) * dfact(c.saturating_sub(1));
    num / dfact(a + b + c + 1)
}

/// `integral p q r ds` for three polynomials.
fn triple_integral(p: &Poly, q: &Poly, r: &Poly) -> f64 {
    let mut sum = 0.0;
    for &(a1, b1, c1, k1) in p {
        for &(a2, b2, c2, k2) in q {
            for &(a3, b3, c3, k3) in r {
                let mean = monomial_mean(a1 + a2 + a3, b1 + b2 + b3, c1 + c2 + c3);
                if mean != 0.0 {
                    sum += k1 * k2 * k3 * mean;
                }
            }
        }
    }
    4.0 * PI * sum
}

impl Gaunt {
    /// The tensor of order `order` (all three indices below `order*order`).
    ///
    /// # Panics
    /// If `order` is 0 or above [`GAUNT_MAX_ORDER`].
    #[must_use]
    pub fn new(order: usize) -> Self {
        assert!((1..=GAUNT_MAX_ORDER).contains(&order), "Gaunt order must be in 1..={GAUNT_MAX_ORDER}");
        let polys = basis_polynomials(order);
        let n = order * order;
        let mut dense = vec![0.0; n * n * n];
        for i in 0..n {
            for j in i..n {
                for k in j..n {
                    let v = triple_integral(&polys[i], &polys[j], &polys[k]);
                    for (a, b, c) in [(i, j, k), (i, k, j), (j, i, k), (j, k, i), (k, i, j), (k, j, i)] {
                        dense[(a * n + b) * n + c] = v;
                    }
                }
            }
        }
        let mut entries = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let v = dense[(i * n + j) * n + k];
                    if v.abs() > ZERO_THRESHOLD {
                        entries.push((i as u8, j as u8, k as u8, v));
                    }
                }
            }
        }
        Self { order, entries }
    }

    /// Number of coefficients, `order*order`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.order * self.order
    }

    /// Always false (an order is at least 1).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.order == 0
    }

    /// `Gamma_ijk` (0 for entries below the threshold).
    #[must_use]
    pub fn value(&self, i: usize, j: usize, k: usize) -> f64 {
        let key = (i, j, k);
        self.entries
            .binary_search_by(|e| (e.0 as usize, e.1 as usize, e.2 as usize).cmp(&key))
            .map_or(0.0, |p| self.entries[p].3)
    }

    /// Dense reference SH product `(a * b)_i = sum_jk Gamma_ijk a_j b_k`, truncated to this
    /// order.
    ///
    /// # Panics
    /// If `a` or `b` does not have `order*order` coefficients.
    #[must_use]
    pub fn product(&self, a: &[f64], b: &[f64]) -> Vec<f64> {
        let n = self.len();
        assert!(a.len() == n && b.len() == n, "product of order {} needs {n} coefficients", self.order);
        let mut c = vec![0.0; n];
        for &(i, j, k, g) in &self.entries {
            c[i as usize] += g * a[j as usize] * b[k as usize];
        }
        c
    }

    /// Product matrix of `f`, `n x n` row-major: `(M_f)_ik = sum_j Gamma_ijk f_j`, so that
    /// `f * g = M_f g`. Symmetric.
    ///
    /// # Panics
    /// If `f` does not have `order*order` coefficients.
    #[must_use]
    pub fn product_matrix(&self, f: &[f64]) -> Vec<f64> {
        let n = self.len();
        assert!(f.len() == n, "product matrix of order {} needs {n} coefficients", self.order);
        let mut m = vec![0.0; n * n];
        for &(i, j, k, g) in &self.entries {
            m[i as usize * n + k as usize] += g * f[j as usize];
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::sh_eval_vec;
    use crate::quadrature::SphereQuadrature;
    use glam::DVec3;
    use proptest::prelude::*;

    // The polynomial expansion must reproduce sh_eval pointwise (rounding only).
    #[test]
    fn basis_polynomials_match_sh_eval() {
        let polys = basis_polynomials(GAUNT_MAX_ORDER);
        for d in [DVec3::new(0.3, -0.5, 0.7).normalize(), DVec3::new(-0.9, 0.1, -0.2).normalize(), DVec3::Z] {
            let y = sh_eval_vec(GAUNT_MAX_ORDER, d);
            for (i, p) in polys.iter().enumerate() {
                let v: f64 = p
                    .iter()
                    .map(|&(a, b, c, k)| k * d.x.powi(a as i32) * d.y.powi(b as i32) * d.z.powi(c as i32))
                    .sum();
                assert!((v - y[i]).abs() < 1e-12, "index {i}: {v} vs {}", y[i]);
            }
        }
    }

    fn check_against_quadrature(order: usize, tol: f64) {
        let g = Gaunt::new(order);
        let n = g.len();
        // Triple products have degree 3(order-1).
        let q = SphereQuadrature::exact_for_degree(3 * (order - 1));
        let ys: Vec<Vec<f64>> = q.dirs.iter().map(|&d| sh_eval_vec(order, d)).collect();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let quad: f64 = ys.iter().zip(&q.weights).map(|(y, w)| w * y[i] * y[j] * y[k]).sum();
                    let exact = g.value(i, j, k);
                    assert!((quad - exact).abs() < tol, "({i},{j},{k}): {quad} vs {exact}");
                }
            }
        }
    }

    // Both are exact integrations; only rounding differs (measured 1.1e-15), so 1e-14.
    #[test]
    fn gaunt_matches_quadrature_order_4() {
        check_against_quadrature(4, 1e-14);
    }

    // Band-5 polynomial coefficients (~1e2) cancel: measured 4.2e-14, allow 1e-13.
    #[test]
    fn gaunt_matches_quadrature_order_max() {
        check_against_quadrature(GAUNT_MAX_ORDER, 1e-13);
    }

    #[test]
    fn gaunt_known_values_and_counts() {
        let g = Gaunt::new(4);
        // Gamma_0jk = delta_jk / sqrt(4 pi).
        let c = 1.0 / (4.0 * PI).sqrt();
        for j in 0..16 {
            for k in 0..16 {
                let want = if j == k { c } else { 0.0 };
                assert!((g.value(0, j, k) - want).abs() < 1e-15);
            }
        }
        // Gamma_{10, 10, 20} = integral y10^2 y20 in closed form: y10^2 = (3/(4pi)) z^2 and
        // integral z^2 y20 = sqrt(5/(16pi)) * (3*4pi/5 - 4pi/3) = sqrt(5/(16pi)) * 16pi/15, so
        // the entry is 3/(4pi) * sqrt(5/(16pi)) * 16pi/15 = 1/sqrt(5 pi).
        let want = 3.0 / (4.0 * PI) * (5.0 / (16.0 * PI)).sqrt() * 16.0 * PI / 15.0;
        assert!((g.value(2, 2, 6) - want).abs() < 1e-15);
        // Fully symmetric, and odd total degree vanishes (parity: l1 + l2 + l3 even).
        let band = crate::basis::band_of;
        for &(i, j, k, v) in &g.entries {
            assert_eq!(g.value(j as usize, k as usize, i as usize), v);
            assert_eq!((band(i as usize) + band(j as usize) + band(k as usize)) % 2, 0);
        }
    }

    fn arb_sh(n: usize) -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(-1.0..1.0f64, n)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        // The product is the truncated projection of the pointwise product: compare against
        // quadrature (exact for degree 3(n-1)); both f64 sums of O(16^2) terms, 1e-12.
        #[test]
        fn product_is_projection_of_pointwise_product(a in arb_sh(16), b in arb_sh(16)) {
            let g = Gaunt::new(4);
            let c = g.product(&a, &b);
            let q = SphereQuadrature::exact_for_degree(9);
            let eval = |f: &[f64], y: &[f64]| f.iter().zip(y).map(|(f, y)| f * y).sum::<f64>();
            let mut want = [0.0; 16];
            for (d, w) in q.dirs.iter().zip(&q.weights) {
                let y = sh_eval_vec(4, *d);
                let v = eval(&a, &y) * eval(&b, &y);
                for i in 0..16 {
                    want[i] += w * v * y[i];
                }
            }
            for i in 0..16 {
                prop_assert!((c[i] - want[i]).abs() < 1e-12);
            }
        }

        // Commutative, and the product matrix is symmetric and reproduces the product.
        #[test]
        fn product_commutes_and_matrix_agrees(a in arb_sh(9), b in arb_sh(9)) {
            let g = Gaunt::new(3);
            let ab = g.product(&a, &b);
            let ba = g.product(&b, &a);
            let m = g.product_matrix(&a);
            for i in 0..9 {
                prop_assert!((ab[i] - ba[i]).abs() < 1e-14);
                let mb: f64 = (0..9).map(|k| m[i * 9 + k] * b[k]).sum();
                prop_assert!((mb - ab[i]).abs() < 1e-14);
                for k in 0..9 {
                    prop_assert!((m[i * 9 + k] - m[k * 9 + i]).abs() < 1e-15);
                }
            }
        }
    }
}
