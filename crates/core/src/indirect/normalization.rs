//! PG07 eq. 12: the normalization `xi_p` of the summed indirect light by the overlap of the
//! proxies (docs/method.md section 6.5).

use crate::basis::SQRT_4PI;

/// Solid angles below this (steradians) count as no proxy in [`xi`] and [`xi_f64`]: there is then no
/// indirect light to normalize, and the ratio would be 0/0.
pub const XI_MIN_OMEGA: f64 = 1e-12;

/// PG07 eq. 12's overlap normalization `xi_p = (1 - O_p)_0 / (omega_p / sqrt(4 pi))`, from the
/// DC coefficient `O_p0` of the total occlusion (so `(1 - O_p)_0 = sqrt(4 pi) - O_p0`) and the
/// summed solid angle `omega_p`: the union's solid angle over the sum of the parts.
///
/// Guards: returns 1 when `omega_p < XI_MIN_OMEGA` (no proxy: nothing to scale), and clamps the
/// ratio to `[0, 1]`, since the union can never exceed the sum; values above 1 come only from
/// the approximate exponential, or from proxies that shadow (within `eta_shadow r`) but do not
/// contribute indirect light (beyond `eta_indirect r`), and would amplify the indirect light.
#[must_use]
pub fn xi_f64(occlusion_dc: f64, omega_sum: f64) -> f64 {
    if omega_sum.is_nan() || omega_sum < XI_MIN_OMEGA {
        return 1.0;
    }
    ((SQRT_4PI - occlusion_dc) * SQRT_4PI / omega_sum).clamp(0.0, 1.0)
}

/// [`xi_f64`] in f32, as the GPU computes it.
#[must_use]
pub fn xi(occlusion_dc: f32, omega_sum: f32) -> f32 {
    if omega_sum.is_nan() || omega_sum < XI_MIN_OMEGA as f32 {
        return 1.0;
    }
    let sqrt_4pi = SQRT_4PI as f32;
    ((sqrt_4pi - occlusion_dc) * sqrt_4pi / omega_sum).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indirect::{cap_zh3, solid_angle};

    #[test]
    fn xi_guards_and_single_proxy() {
        assert_eq!(xi_f64(0.0, 0.0), 1.0);
        assert_eq!(xi(0.0, 0.0), 1.0);
        // One proxy with the exact visibility: O_0 = sqrt(4pi) - cap_0, omega = sqrt(4pi) cap_0.
        for &a in &[0.05, 0.5, 0.95] {
            let cap0 = cap_zh3(a)[0];
            let o0 = SQRT_4PI - cap0;
            assert!((xi_f64(o0, solid_angle(a)) - 1.0).abs() < 1e-12);
            assert!((xi(o0 as f32, solid_angle(a) as f32) - 1.0).abs() < 1e-5);
        }
        // More summed solid angle than the union covers: xi < 1; never above 1.
        assert!((xi_f64(SQRT_4PI - 0.5, 2.0 * 0.5 * SQRT_4PI) - 0.5).abs() < 1e-12);
        assert_eq!(xi_f64(0.0, 1e-3), 1.0);
    }
}
