//! The point-sampled and averaged operators as dense matrices in the canonical frame, and
//! their error against the exact one (PG07 section 5's error analysis, Fig. 5; docs/method.md
//! section 6.4).

use super::{cap_zh3, d_exact, exact_operator, CLAMPED_COSINE_ZH3, ZONAL_INDEX};
use crate::basis::{band_of, sh9_f64, BAND_FACTORS};
use glam::DVec3;

/// The point-sampled operator of PG07 eq. 13 in the canonical frame: `P[j][k] = V_j y_k(-z)`
/// (`V` the cap's order-3 ZH), so `P Lhat = Lhat(-z) V`.
#[must_use]
pub fn point_operator(sin_theta: f64) -> [[f64; 9]; 9] {
    let cap = cap_zh3(sin_theta);
    let y_down = sh9_f64(DVec3::NEG_Z);
    let mut m = [[0.0; 9]; 9];
    for j in 0..3 {
        for k in 0..9 {
            m[ZONAL_INDEX[j]][k] = cap[j] * y_down[k];
        }
    }
    m
}

/// The averaged operator of PG07 eq. 15 in the canonical frame with the exact `D`:
/// `A[j][k] = V_j rot(D, z)_k = V_j D_l` for `k = (l, 0)`, else 0.
#[must_use]
pub fn averaged_operator(sin_theta: f64) -> [[f64; 9]; 9] {
    let cap = cap_zh3(sin_theta);
    let d = d_exact(sin_theta);
    let mut m = [[0.0; 9]; 9];
    for j in 0..3 {
        for k in 0..3 {
            m[ZONAL_INDEX[j]][ZONAL_INDEX[k]] = cap[j] * d[k];
        }
    }
    m
}

/// Relative Frobenius error of the point-sampled and the averaged (exact `D`) operators
/// against the exact one (PG07 Fig. 5, top left): `|(X - M) C|_F / |M C|_F`, where
/// `C = diag(sqrt(4pi/(2l+1)) g_l)` turns radiance `L` into irradiance `Lhat`, so the operators
/// are compared as maps of the incident radiance, as PG07 does; the Frobenius norm averages over
/// all (order-3) lighting. Returns `(point, averaged)`; `(0, 0)` for `sin_theta <= 0`.
#[must_use]
pub fn operator_error_frobenius(sin_theta: f64) -> (f64, f64) {
    if sin_theta.is_nan() || sin_theta <= 0.0 {
        return (0.0, 0.0);
    }
    let exact = exact_operator(sin_theta);
    let scale: [f64; 9] = std::array::from_fn(|k| {
        let l = band_of(k);
        BAND_FACTORS[l] * CLAMPED_COSINE_ZH3[l]
    });
    let norm = |m: &[[f64; 9]; 9]| -> f64 {
        let mut s = 0.0;
        for j in 0..9 {
            for k in 0..9 {
                let v = (m[j][k] - exact[j][k]) * scale[k];
                s += v * v;
            }
        }
        s.sqrt()
    };
    let zero = [[0.0; 9]; 9];
    let reference = norm(&zero);
    (norm(&point_operator(sin_theta)) / reference, norm(&averaged_operator(sin_theta)) / reference)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    // For a vanishing proxy the disk's radiance, projected to order 3, tends to
    // (integral over the disk) y(dhat) = omega k y(z): the exact operator tends to the averaged
    // one, relative to omega. The error is O(a) (the disk's angular extent): at a = 1e-4 it is
    // below 1e-3 relative. Point sampling does NOT converge: it uses Lhat(-z) where the disk
    // shows a cosine-weighted hemisphere of normals (band factors 1, -1, 1 against 1, -2/3, 1/2).
    #[test]
    fn averaged_matches_exact_for_tiny_proxies_and_point_does_not() {
        let (point, averaged) = operator_error_frobenius(1e-4);
        assert!(averaged < 1e-3, "averaged {averaged}");
        assert!(point > 0.2, "point {point}");
        let (point_a, averaged_a) = operator_error_frobenius(1e-2);
        assert!(averaged_a > averaged && averaged_a < 0.05);
        assert!(point_a > 0.2);
    }

    // At a = 1 every ray hits p itself, so all three operators coincide.
    #[test]
    fn operators_coincide_at_contact() {
        let (point, averaged) = operator_error_frobenius(1.0);
        assert!(point < 1e-12 && averaged < 1e-12);
    }

    proptest! {
        // Operator linearity identity: averaged = V (x) D and point = V (x) y(-z) have rank 1,
        // and their images are multiples of the cap vector for any lighting.
        #[test]
        fn approximate_operators_emit_the_cap_shape(a in 0.01..0.99f64, l in proptest::array::uniform9(-1.0..1.0f64)) {
            let cap = cap_zh3(a);
            for op in [point_operator(a), averaged_operator(a)] {
                let out: [f64; 9] = std::array::from_fn(|j| (0..9).map(|k| op[j][k] * l[k]).sum());
                let scale = out[0] / cap[0];
                for (z, &cz) in ZONAL_INDEX.iter().zip(&cap) {
                    prop_assert!((out[*z] - scale * cz).abs() < 1e-12);
                }
            }
        }
    }
}
