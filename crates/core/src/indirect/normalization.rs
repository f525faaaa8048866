//! PG07 eq. 12: the normalization `xi_p` of the summed indirect light by the overlap of the
//! proxies (docs/method.md section 6.5), and its projected (cosine-weighted) form.

use serde::{Deserialize, Serialize};

use crate::basis::SQRT_4PI;

/// How the summed indirect light is normalized for the proxies' overlap.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalization {
    /// PG07 eq. 12: the union's solid angle over the sum of the proxies' solid angles
    /// (`omega_i`), [`xi`].
    #[default]
    SolidAngle,
    /// The same ratio of projected solid angles, each direction weighted by the receiver's
    /// clamped cosine: `(pi - O_p . H(N)) / sum_i V_i . H(N)`, [`xi_projected`]. Overlap
    /// near or below the horizon, which the shading never sees, no longer scales the light
    /// of the proxies overhead (docs/method.md section 6.5).
    Projected,
}

crate::impl_choice!(Normalization {
    SolidAngle => ("solid_angle", "solid angle (eq. 12)", "PG07 eq. 12: the union's solid angle over the sum of the proxies' solid angles."),
    Projected => ("projected", "projected solid angle", "The same ratio of cosine-weighted solid angles, so overlap below the horizon does not dim the light overhead (docs/method.md 6.5)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(Normalization);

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

/// The projected overlap normalization ([`Normalization::Projected`]) from `O_p . H(N)`
/// (the unoccluded projected solid angle; `pi` without occlusion) and the summed projected
/// solid angles `sum_i V_i . H(N)` of the proxies: the union over the parts, clamped to
/// `[0, 1]`, and 1 below [`XI_MIN_OMEGA`] (no proxy above the horizon: nothing to scale).
#[must_use]
pub fn xi_projected_f64(unoccluded_projected: f64, projected_sum: f64) -> f64 {
    if projected_sum.is_nan() || projected_sum < XI_MIN_OMEGA {
        return 1.0;
    }
    ((std::f64::consts::PI - unoccluded_projected) / projected_sum).clamp(0.0, 1.0)
}

/// [`xi_projected_f64`] in f32, as the GPU computes it.
#[must_use]
pub fn xi_projected(unoccluded_projected: f32, projected_sum: f32) -> f32 {
    if projected_sum.is_nan() || projected_sum < XI_MIN_OMEGA as f32 {
        return 1.0;
    }
    ((std::f32::consts::PI - unoccluded_projected) / projected_sum).clamp(0.0, 1.0)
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

    /// One proxy: its exact occlusion `1 - cap` dotted with `H(N)` leaves `pi - cap . H(N)`,
    /// so the projected ratio is 1 at every elevation above the horizon; two coincident
    /// proxies count once (1/2).
    #[test]
    fn xi_projected_is_one_for_one_proxy_and_a_half_for_two_coincident_ones() {
        use crate::indirect::CLAMPED_COSINE_ZH3;
        use crate::zonal::zh_dot_rotated;
        use glam::DVec3;
        assert_eq!(xi_projected_f64(std::f64::consts::PI, 0.0), 1.0);
        for &(a, elevation) in &[(0.2, 0.3), (0.5, 1.0), (0.9, 1.4)] {
            let cap = cap_zh3(a);
            let dir = DVec3::new(f64::cos(elevation), f64::sin(elevation), 0.0);
            let part = zh_dot_rotated(&cap, dir, &CLAMPED_COSINE_ZH3, DVec3::Y);
            let unoccluded = std::f64::consts::PI - part;
            assert!((xi_projected_f64(unoccluded, part) - 1.0).abs() < 1e-12, "alpha {a}");
            assert!((xi_projected_f64(unoccluded, 2.0 * part) - 0.5).abs() < 1e-12, "alpha {a}");
            assert!((xi_projected(unoccluded as f32, part as f32) - 1.0).abs() < 1e-5);
        }
    }
}
