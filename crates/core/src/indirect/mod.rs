//! Indirect radiance re-emitted by one sphere proxy (PG07 section 5, eq. 12-17), order 3.
//!
//! Each proxy is lit by the unshadowed environment. With `Lhat = L conv g_cos` the
//! irradiance SH vector (PG07 section 3), a proxy point with unit normal `n` has irradiance
//! `Lhat(n)`, and a diffuse proxy of albedo `rho` leaves radiance `rho/pi * Lhat(n)`. This
//! module works with the albedo-free, `1/pi`-free operators on `Lhat`; the shader multiplies
//! by `rho_i / pi`.
//!
//! **Canonical frame** (PG07 eq. 14): receiver `p` at the origin, proxy centre `(0, 0, 1)`,
//! radius `a = sin(theta)`. A direction `s` with `s_z >= cos(theta)` first hits the sphere at
//! `q(s) = s (s_z - sqrt(s_z^2 - cos^2 theta))`, where the outward unit normal is
//! `qhat(s) = (q(s) - (0,0,1)) / a`. Three operators give the order-3 incident radiance `I_i`:
//!
//! - point-sampled (eq. 13): `I_i = Lhat(-dhat_i) V_i`;
//! - averaged (eq. 14-15): `I_i = k_i V_i`, `k_i = rot(D(theta), dhat_i) . Lhat`,
//!   `D(theta) = (1/omega) integral_cap y(qhat(s)) ds` (zonal);
//! - exact (eq. 16-17): `I_i = R^-1 M(theta) R Lhat`, `M_jk = integral_cap y_j(s) y_k(qhat(s)) ds`.
//!
//! `V_i` is the order-3 SH vector of the proxy's indicator `cap(theta)` rotated to `dhat_i`.
//! The derivations are in docs/method.md section 6.
//!
//! One file per step, their items re-exported here: `averaged.rs` (`D(theta)` in closed form
//! and PG07's fits), `exact.rs` (`M(theta)` by quadrature, packed for the GPU),
//! `operator_error.rs` (the operators compared, PG07 Fig. 5), `normalization.rs` (`xi_p`,
//! eq. 12).

mod averaged;
#[cfg(test)]
mod brute_force;
mod exact;
mod normalization;
mod operator_error;

pub use averaged::{d_exact, d_fit_relative_squared_error, d_paper_fit, d_paper_fit_f64};
pub use exact::{apply_exact, apply_exact_f64, exact_operator, exact_operator_packed, unpack_exact_operator};
pub use normalization::{xi, xi_f64, xi_projected, xi_projected_f64, Normalization, XI_MIN_OMEGA};
pub use operator_error::{averaged_operator, operator_error_frobenius, point_operator};

use crate::basis::sh_index;
use crate::zonal::sphere_visibility_zh;
use std::f64::consts::PI;

/// SH order of indirect light (9 coefficients).
pub const INDIRECT_ORDER: usize = 3;

/// Index of `(l, 0)` for bands 0-2: `0, 2, 6`.
const ZONAL_INDEX: [usize; 3] = [sh_index(0, 0), sh_index(1, 0), sh_index(2, 0)];

/// Order-3 clamped-cosine ZH `g_l` (PG07 section 3, `g_cos(s) = max(0, s_z)`; docs/method.md
/// section 2): `[sqrt(pi)/2, sqrt(pi/3), sqrt(5 pi)/8]`.
pub const CLAMPED_COSINE_ZH3: [f64; 3] =
    [0.886_226_925_452_758, 1.023_326_707_946_488_5, 0.495_415_912_200_751_66];

/// Solid angle of a sphere of angular radius `theta`, `omega = 2 pi (1 - cos theta)` (PG07
/// eq. 2), from `sin(theta)` in `[0, 1]`, written without cancellation as
/// `2 pi a^2 / (1 + sqrt(1 - a^2))`.
#[must_use]
pub fn solid_angle(sin_theta: f64) -> f64 {
    let a = sin_theta.clamp(0.0, 1.0);
    2.0 * PI * a * a / (1.0 + (1.0 - a * a).sqrt())
}

/// Order-3 ZH of the proxy's own indicator `cap(theta)` along +z ([`sphere_visibility_zh`]).
fn cap_zh3(sin_theta: f64) -> [f64; 3] {
    let v = sphere_visibility_zh(3, sin_theta.clamp(0.0, 1.0));
    [v[0], v[1], v[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::{band_factor, BAND_FACTORS};

    #[test]
    fn constants_match_closed_forms() {
        let g = crate::zonal::clamped_cosine_zh(3);
        for l in 0..3 {
            assert!((CLAMPED_COSINE_ZH3[l] - g[l]).abs() < 1e-15);
            assert!((BAND_FACTORS[l] - band_factor(l)).abs() < 1e-15);
        }
        assert_eq!(ZONAL_INDEX, [0, 2, 6]);
    }

    #[test]
    fn solid_angle_is_eq_2() {
        for &a in &[0.0, 1e-9, 0.3, 0.8, 1.0] {
            let want = 2.0 * PI * (1.0 - (1.0f64 - a * a).sqrt());
            assert!((solid_angle(a) - want).abs() < 1e-15 + 1e-9 * a * a);
        }
    }
}
