//! Brute-force cap integrals, the independent reference of the operator tests.

use super::ZONAL_INDEX;
use crate::basis::sh9_f64;
use crate::quadrature::gauss_legendre;
use glam::DVec3;

/// Brute-force integral over directions `s` of the cap (the defining integrals of PG07
/// eq. 14 and 16), independent of the surface substitution: `s_z = sqrt(c^2 + tau^2)`,
/// `tau in [0, a]`, removes the edge's square-root singularity (`sqrt(s_z^2 - c^2) = tau`,
/// `ds_z = tau / s_z dtau`); azimuth by the trapezoid rule, exact for the trigonometric
/// polynomials of degree < `n_phi` that order-3 products are.
fn brute_force_cap(a: f64, mut f: impl FnMut(DVec3, DVec3, f64)) {
    let c = (1.0 - a * a).sqrt();
    let (x, w) = gauss_legendre(200);
    let n_phi = 12;
    for (x, w) in x.iter().zip(&w) {
        let tau = 0.5 * a * (x + 1.0);
        let sz = (c * c + tau * tau).sqrt();
        let weight_z = 0.5 * a * w * tau / sz;
        let sr = (1.0 - sz * sz).max(0.0).sqrt();
        for j in 0..n_phi {
            let phi = std::f64::consts::TAU * (j as f64 + 0.5) / n_phi as f64;
            let s = DVec3::new(sr * phi.cos(), sr * phi.sin(), sz);
            let q = s * (sz - tau);
            let n = (q - DVec3::Z) / a;
            f(s, n, weight_z * std::f64::consts::TAU / n_phi as f64);
        }
    }
}

pub(super) fn brute_force_m(a: f64) -> ([[f64; 9]; 9], [f64; 3], f64) {
    let mut m = [[0.0; 9]; 9];
    let mut d = [0.0; 3];
    let mut omega = 0.0;
    brute_force_cap(a, |s, n, w| {
        let (ys, yn) = (sh9_f64(s), sh9_f64(n));
        for j in 0..9 {
            for k in 0..9 {
                m[j][k] += w * ys[j] * yn[k];
            }
        }
        for l in 0..3 {
            d[l] += w * yn[ZONAL_INDEX[l]];
        }
        omega += w;
    });
    (m, d.map(|v| v / omega), omega)
}
