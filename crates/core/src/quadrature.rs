//! Exact quadrature on `[-1, 1]` and on the unit sphere, the f64 ground truth of every SH test
//! and of the tables (projections `f_lm = integral f y_lm`, PG07 eq. 5).

use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// Gauss-Legendre rule with `n` nodes on `[-1, 1]`: `(nodes, weights)`, nodes ascending.
///
/// Exact for polynomials of degree `< 2n`. Nodes are found by Newton iteration on `P_n` from
/// the Tricomi initial guess `cos(pi (k + 3/4) / (n + 1/2))`, to f64 rounding.
///
/// # Panics
/// If `n == 0`.
#[must_use]
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n > 0, "a Gauss-Legendre rule needs at least one node");
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    // Returns (P_n(x), P_n'(x)) by the three-term recurrence.
    let legendre = |x: f64| {
        let (mut p0, mut p1) = (1.0, x);
        for k in 2..=n {
            let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
            (p0, p1) = (p1, p2);
        }
        let p = if n == 1 { x } else { p1 };
        let p_prev = if n == 1 { 1.0 } else { p0 };
        // P_n'(x) = n (x P_n - P_{n-1}) / (x^2 - 1); nodes are interior, so x^2 < 1.
        (p, n as f64 * (x * p - p_prev) / (x * x - 1.0))
    };
    // Roots are symmetric: compute the upper half and mirror.
    for k in 0..n.div_ceil(2) {
        let mut x = (PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, d) = legendre(x);
            let step = p / d;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(x);
        let w = 2.0 / ((1.0 - x * x) * d * d);
        nodes[n - 1 - k] = x;
        nodes[k] = -x;
        weights[n - 1 - k] = w;
        weights[k] = w;
    }
    if n % 2 == 1 {
        nodes[n / 2] = 0.0;
    }
    (nodes, weights)
}

/// A quadrature rule on the unit sphere: `integral f ds ~= sum_k weights[k] f(dirs[k])`.
#[derive(Clone, Debug)]
pub struct SphereQuadrature {
    /// Unit directions.
    pub dirs: Vec<DVec3>,
    /// Weights (solid angle), summing to `4 pi`.
    pub weights: Vec<f64>,
}

impl SphereQuadrature {
    /// Product rule: Gauss-Legendre in `z = cos(theta)` (`n_theta` nodes) times `n_phi`
    /// uniformly spaced azimuths `phi_j = 2 pi (j + 1/2) / n_phi`.
    ///
    /// Exact for spherical polynomials (restrictions of polynomials in `x, y, z`, i.e. finite
    /// SH expansions) of degree `< min(2 n_theta, n_phi)`: a degree-`L` term `Q(z) e^{i m phi}`
    /// has `|m| <= L`, its azimuthal sum is exact (zero for `m != 0`) when `|m| < n_phi`,
    /// and its `m = 0` part is a polynomial of degree `<= L` in `z`, integrated exactly by
    /// Gauss-Legendre when `L < 2 n_theta`. So a product of `k` functions of order `n` (degree
    /// `k (n - 1)`) needs `n_theta > k (n - 1) / 2` and `n_phi > k (n - 1)`.
    ///
    /// # Panics
    /// If either count is zero.
    #[must_use]
    pub fn gauss(n_theta: usize, n_phi: usize) -> Self {
        assert!(n_phi > 0, "need at least one azimuth");
        let (zs, ws) = gauss_legendre(n_theta);
        let mut dirs = Vec::with_capacity(n_theta * n_phi);
        let mut weights = Vec::with_capacity(n_theta * n_phi);
        let dphi = TAU / n_phi as f64;
        for (&z, &w) in zs.iter().zip(&ws) {
            let r = (1.0 - z * z).max(0.0).sqrt();
            for j in 0..n_phi {
                let phi = dphi * (j as f64 + 0.5);
                dirs.push(DVec3::new(r * phi.cos(), r * phi.sin(), z));
                weights.push(w * dphi);
            }
        }
        Self { dirs, weights }
    }

    /// The smallest [`SphereQuadrature::gauss`] rule exact for spherical polynomials of
    /// degree `<= degree`.
    #[must_use]
    pub fn exact_for_degree(degree: usize) -> Self {
        Self::gauss(degree / 2 + 1, degree + 1)
    }

    /// Number of nodes.
    #[must_use]
    pub fn len(&self) -> usize {
        self.dirs.len()
    }

    /// True for a rule without nodes (never produced by the constructors).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// `sum_k weights[k] f(dirs[k])`.
    pub fn integrate(&self, f: impl Fn(DVec3) -> f64) -> f64 {
        self.dirs.iter().zip(&self.weights).map(|(&d, &w)| w * f(d)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Exact moments: integral_{-1}^{1} x^k = 2/(k+1) for even k, 0 for odd k. The rule with n
    // nodes must reproduce them for k < 2n (to rounding, 1e-14).
    #[test]
    fn gauss_legendre_integrates_monomials() {
        for n in 1..=20 {
            let (x, w) = gauss_legendre(n);
            for k in 0..2 * n {
                let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k as i32)).sum();
                let want = if k % 2 == 0 { 2.0 / (k + 1) as f64 } else { 0.0 };
                assert!((got - want).abs() < 1e-14, "n={n} k={k}: {got} vs {want}");
            }
            // x^(2n) is missed by the Gauss error term 2^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^2):
            // match it to 1% (it is >= 3e-12 here, far above rounding).
            let k = 2 * n;
            let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k as i32)).sum();
            let fact = |m: usize| (1..=m).map(|i| i as f64).product::<f64>();
            let predicted = 2f64.powi(k as i32 + 1) * fact(n).powi(4) / ((k + 1) as f64 * fact(k).powi(2));
            let error = 2.0 / (k + 1) as f64 - got;
            assert!((error / predicted - 1.0).abs() < 1e-2, "n={n}: error {error} vs {predicted}");
        }
    }

    #[test]
    fn gauss_legendre_matches_known_nodes() {
        // n = 3: nodes 0, +-sqrt(3/5); weights 8/9, 5/9.
        let (x, w) = gauss_legendre(3);
        assert!((x[2] - 0.6f64.sqrt()).abs() < 1e-15 && x[1] == 0.0 && (x[0] + x[2]).abs() < 1e-16);
        assert!((w[1] - 8.0 / 9.0).abs() < 1e-15 && (w[0] - 5.0 / 9.0).abs() < 1e-15);
    }

    // integral over the sphere of x^a y^b z^c (all even) = 4 pi (a-1)!!(b-1)!!(c-1)!!/(a+b+c+1)!!.
    fn monomial_moment(a: u32, b: u32, c: u32) -> f64 {
        if a % 2 == 1 || b % 2 == 1 || c % 2 == 1 {
            return 0.0;
        }
        let dfact = |n: i64| (1..=n).rev().step_by(2).map(|k| k as f64).product::<f64>();
        4.0 * PI * dfact(a as i64 - 1) * dfact(b as i64 - 1) * dfact(c as i64 - 1)
            / dfact((a + b + c) as i64 + 1)
    }

    #[test]
    fn sphere_rule_is_exact_to_its_degree() {
        let degree = 9;
        let q = SphereQuadrature::exact_for_degree(degree);
        assert!((q.weights.iter().sum::<f64>() - 4.0 * PI).abs() < 1e-13);
        for a in 0..=degree as u32 {
            for b in 0..=degree as u32 - a {
                for c in 0..=degree as u32 - a - b {
                    let got = q.integrate(|d| d.x.powi(a as i32) * d.y.powi(b as i32) * d.z.powi(c as i32));
                    let want = monomial_moment(a, b, c);
                    assert!((got - want).abs() < 1e-13, "x^{a} y^{b} z^{c}: {got} vs {want}");
                }
            }
        }
        // And not beyond: x^10 needs n_phi > 10.
        let got = q.integrate(|d| d.x.powi(10));
        assert!((got - monomial_moment(10, 0, 0)).abs() > 1e-6);
    }
}
