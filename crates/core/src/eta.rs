//! The expansion factor `eta` of the sphere of influence (PG07 section 4.1; NOTES.md section 3).
//!
//! A proxy of radius `r` is splatted over receivers within `eta r` of its centre, i.e. where
//! its half-angle sine `alpha = sin(theta) = r/d` is at least `1/eta`; smaller-looking proxies
//! are ignored. PG07 picks `eta` with the worst case for diffuse shading at SH order `n`: the
//! peakiest light of that order (an SH delta, the projection of a delta at +z truncated to
//! order `n`), the receiver normal pointing at it, and the light scaled so the unshadowed shade
//! `integral L_n(s) max(0, N.s) ds` is 1. `eta` is `1/alpha*` for the largest `alpha*` such
//! that every blocker with `alpha <= alpha*`, anywhere the replacement rules keep it (centre
//! within `90 + theta` degrees of the normal), changes the shade by at most `tol`.
//!
//! Everything here is zonal about +z (light, normal) except the blocker, so with the addition
//! theorem `rot(g, a) . rot(h, b) = sum_l g_l h_l P_l(a.b)` every error is a short sum over
//! bands of the blocker's polar angle `theta_dir`:
//!
//! - shadow, exact SH product: shade `= V_env . (L * H)`, so the change is
//!   `|sum_l cap_l p_l P_l(cos theta_dir)|` with `p = L * H` (order `n` Gaunt product);
//! - shadow, log/exp path (what the shader does): `exp*(O^log)` replaces `1 - cap`, change
//!   `|sum_l (exp*(O^log) - 1)_l p_l P_l(cos theta_dir)|`;
//! - indirect (order 3, PG07 eq. 14-15, averaged operator with the exact `D`, albedo 1): the
//!   added light `(1/pi) k V . H`, `k = sum_l D_l Lhat_l P_l(cos theta_dir)`,
//!   `V . H = sum_l cap_l g_l P_l(cos theta_dir)`; and with the exact operator of eq. 16-17,
//!   `(1/pi) (M R Lhat) . (R H)`.
//!
//! The worst direction is searched on a grid refined by golden section, `alpha*` by bracketing
//! and bisection (the worst-case change grows monotonically with `alpha`, tested).

use glam::DVec3;
use serde::Serialize;

use crate::exp::{exp_reference, gaunt, sh_one};
use crate::indirect::{d_exact, exact_operator};
use crate::log::{log_visibility_zh, zh_along_z, zonal_part};
use crate::zonal::{clamped_cosine_zh, legendre_p, rotate_zh, sphere_visibility_zh};

/// One expansion factor and where it comes from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EtaSolution {
    /// The expansion factor `1/alpha*`.
    pub eta: f64,
    /// `alpha* = sin(theta*)`, the largest blocker size whose worst-case change is `tol`.
    pub sin_theta: f64,
    /// `theta*` in degrees.
    pub half_angle_deg: f64,
    /// Polar angle, in degrees, of the blocker centre from the normal (and light) in the
    /// worst case at `alpha*`.
    pub worst_direction_deg: f64,
    /// The worst-case blocker centre direction at `alpha*`, normal and light along +z.
    pub worst_direction: [f64; 3],
    /// The change with the blocker straight toward the light (`theta_dir = 0`) at `alpha*`.
    pub change_toward_light: f64,
}

/// The shadow expansion factor of [`solve_eta`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EtaReport {
    /// SH order of the shadows.
    pub order: usize,
    /// Largest tolerated change of the unit shade.
    pub tol: f64,
    /// `eta` with the exact SH product of visibility and lighting (PG07's criterion).
    pub eta: f64,
    /// `alpha*` of `eta`.
    pub sin_theta: f64,
    /// Polar angle (degrees) of the worst blocker direction at `alpha*`.
    pub worst_direction: f64,
    /// The full exact-product solution.
    pub exact_product: EtaSolution,
    /// The same criterion through the shader's path, `exp*` of the clamped log.
    pub log_exp: EtaSolution,
}

/// The indirect expansion factor of [`solve_eta_indirect`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EtaIndirectReport {
    /// SH order of indirect light.
    pub order: usize,
    /// Largest tolerated indirect contribution to the unit shade.
    pub tol: f64,
    /// `eta` with the averaged operator (PG07 eq. 14-15, exact `D`), the project's default.
    pub eta: f64,
    /// `alpha*` of `eta`.
    pub sin_theta: f64,
    /// Polar angle (degrees) of the worst proxy direction at `alpha*`.
    pub worst_direction: f64,
    /// The full averaged-operator solution.
    pub averaged: EtaSolution,
    /// The same criterion with the exact operator `M(theta)` (PG07 eq. 16-17).
    pub exact: EtaSolution,
}

/// The peakiest order-`order` light, scaled so the unshadowed shade with the normal toward it
/// is 1: ZH `s sqrt((2l+1)/(4 pi))` (a delta at +z projected), `s = 1 / sum_l delta_l g_l`.
#[must_use]
pub fn peakiest_light_zh(order: usize) -> Vec<f64> {
    let delta: Vec<f64> =
        (0..order).map(|l| ((2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)).sqrt()).collect();
    let shade: f64 = delta.iter().zip(clamped_cosine_zh(order)).map(|(d, g)| d * g).sum();
    delta.iter().map(|d| d / shade).collect()
}

/// `sum_l a_l b_l P_l(c)`: the dot product of two ZH vectors rotated to axes at `cos = c`.
fn zh_dot(a: &[f64], b: &[f64], c: f64) -> f64 {
    a.iter().zip(b).enumerate().map(|(l, (x, y))| x * y * legendre_p(l, c)).sum()
}

/// The worst (largest) `change(cos theta_dir)` over blocker centres with
/// `theta_dir in [0, 90 deg + theta]`: grid, then golden-section refinement. Returns
/// `(change, theta_dir)`.
fn worst_over_directions(sin_theta: f64, change: impl Fn(f64) -> f64) -> (f64, f64) {
    const GRID: usize = 360;
    let top = std::f64::consts::FRAC_PI_2 + sin_theta.clamp(0.0, 1.0).asin();
    let at = |t: f64| change(t.cos());
    let step = top / GRID as f64;
    let (mut best_t, mut best) = (0.0, at(0.0));
    for k in 1..=GRID {
        let t = step * k as f64;
        let v = at(t);
        if v > best {
            (best_t, best) = (t, v);
        }
    }
    // Golden section on the grid cell pair around the best sample.
    let (mut lo, mut hi) = ((best_t - step).max(0.0), (best_t + step).min(top));
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if at(m1) > at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let t = 0.5 * (lo + hi);
    let v = at(t);
    if v > best {
        (v, t)
    } else {
        (best, best_t)
    }
}

/// Finds `alpha*` where the worst-case change `worst(alpha)` reaches `tol`: geometric
/// bracketing from a tiny blocker, then bisection. `worst` returns `(change, theta_dir)`.
fn solve_alpha(tol: f64, worst: impl Fn(f64) -> (f64, f64)) -> f64 {
    let mut lo = 1e-4;
    assert!(worst(lo).0 < tol, "tolerance {tol} is below the change of a blocker of size 1e-4");
    let mut hi = lo;
    while hi < 1.0 {
        hi = (hi * 1.25).min(1.0);
        if worst(hi).0 >= tol {
            break;
        }
        lo = hi;
    }
    if worst(hi).0 < tol {
        return 1.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if worst(mid).0 < tol {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn solution(sin_theta: f64, worst: impl Fn(f64) -> (f64, f64), toward_light: f64) -> EtaSolution {
    let (_, t) = worst(sin_theta);
    EtaSolution {
        eta: 1.0 / sin_theta,
        sin_theta,
        half_angle_deg: sin_theta.asin().to_degrees(),
        worst_direction_deg: t.to_degrees(),
        worst_direction: [t.sin(), 0.0, t.cos()],
        change_toward_light: toward_light,
    }
}

/// Solves the shadow expansion factor for SH `order` and tolerance `tol` (module doc), with
/// the exact SH product (the report's `eta`) and through the log/exp path.
///
/// # Panics
/// If `order` is 0 or above the Gaunt tensor's maximum, or `tol` is not positive.
#[must_use]
pub fn solve_eta(order: usize, tol: f64) -> EtaReport {
    assert!(tol > 0.0, "tolerance must be positive");
    let light = zh_along_z(&peakiest_light_zh(order));
    let cosine = zh_along_z(&clamped_cosine_zh(order));
    let p = zonal_part(&gaunt(order).product(&light, &cosine));

    let exact = |a: f64| {
        let cap = sphere_visibility_zh(order, a);
        worst_over_directions(a, |c| zh_dot(&cap, &p, c).abs())
    };
    let one = zonal_part(&sh_one(order));
    let log_exp_change = |a: f64| -> Vec<f64> {
        let e = zonal_part(&exp_reference(&zh_along_z(&log_visibility_zh(order, a))));
        e.iter().zip(&one).map(|(x, y)| x - y).collect()
    };
    let log_exp = |a: f64| {
        let d = log_exp_change(a);
        worst_over_directions(a, |c| zh_dot(&d, &p, c).abs())
    };

    let a_exact = solve_alpha(tol, &exact);
    let a_log = solve_alpha(tol, &log_exp);
    let exact_product =
        solution(a_exact, &exact, zh_dot(&sphere_visibility_zh(order, a_exact), &p, 1.0).abs());
    let log_exp = solution(a_log, &log_exp, zh_dot(&log_exp_change(a_log), &p, 1.0).abs());
    EtaReport {
        order,
        tol,
        eta: exact_product.eta,
        sin_theta: exact_product.sin_theta,
        worst_direction: exact_product.worst_direction_deg,
        exact_product,
        log_exp,
    }
}

/// Solves the indirect expansion factor for SH `order` (3, the order of indirect light) and
/// tolerance `tol`: the light an albedo-1 proxy adds to the unit shade, under the same
/// normalized peakiest light (module doc), with the averaged operator (the report's `eta`)
/// and with the exact operator.
///
/// # Panics
/// If `order != 3` (the operators of [`crate::indirect`] are order 3) or `tol` is not
/// positive.
#[must_use]
pub fn solve_eta_indirect(order: usize, tol: f64) -> EtaIndirectReport {
    assert_eq!(order, 3, "indirect light is order 3");
    assert!(tol > 0.0, "tolerance must be positive");
    let pi = std::f64::consts::PI;
    let cosine = clamped_cosine_zh(order);
    // Irradiance Lhat = L conv g_cos (eq. 7).
    let lhat: Vec<f64> = peakiest_light_zh(order)
        .iter()
        .zip(&cosine)
        .enumerate()
        .map(|(l, (x, g))| (4.0 * pi / (2 * l + 1) as f64).sqrt() * g * x)
        .collect();

    let averaged_at = |a: f64, c: f64| {
        let d = d_exact(a);
        let k = zh_dot(&d, &lhat, c);
        (k * zh_dot(&sphere_visibility_zh(order, a), &cosine, c) / pi).abs()
    };
    let averaged = |a: f64| worst_over_directions(a, |c| averaged_at(a, c));
    let exact_at = |m: &[[f64; 9]; 9], c: f64| {
        // Canonical frame: proxy along +z, light and normal at polar angle theta_dir.
        let axis = DVec3::new((1.0 - c * c).max(0.0).sqrt(), 0.0, c);
        let (l_rot, h_rot) = (rotate_zh(&lhat, axis), rotate_zh(&cosine, axis));
        let radiance: Vec<f64> = m.iter().map(|row| row.iter().zip(&l_rot).map(|(x, y)| x * y).sum()).collect();
        (radiance.iter().zip(&h_rot).map(|(x, y)| x * y).sum::<f64>() / pi).abs()
    };
    let exact = |a: f64| {
        let m = exact_operator(a);
        worst_over_directions(a, |c| exact_at(&m, c))
    };

    let a_avg = solve_alpha(tol, &averaged);
    let a_exact = solve_alpha(tol, &exact);
    let averaged = solution(a_avg, &averaged, averaged_at(a_avg, 1.0));
    let exact = solution(a_exact, &exact, exact_at(&exact_operator(a_exact), 1.0));
    EtaIndirectReport {
        order,
        tol,
        eta: averaged.eta,
        sin_theta: averaged.sin_theta,
        worst_direction: averaged.worst_direction_deg,
        averaged,
        exact,
    }
}
