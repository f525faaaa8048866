//! The expansion factor `eta` of the sphere of influence (PG07 section 4.1; docs/method.md
//! section 7).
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
//! For shadows everything is zonal about +z (light, normal) except the blocker, so with the
//! addition theorem `rot(g, a) . rot(h, b) = sum_l g_l h_l P_l(a.b)` each change is a short sum
//! over bands of the blocker's polar angle `theta_dir`:
//!
//! - exact SH product: shade `= V_env . (L * H)`, so the change is
//!   `|sum_l cap_l p_l P_l(cos theta_dir)|` with `p = L * H` (order `n` Gaunt product);
//! - log/exp path (what the shader does): `exp*(O^log)` replaces `1 - cap`, change
//!   `|sum_l (exp*(O^log) - 1)_l p_l P_l(cos theta_dir)|`.
//!
//! For indirect light (order 3, albedo 1) the analogous quantity is the light the proxy adds,
//! `(1/pi) I_i . H(N)`. Its worst case is not the shadow's configuration (with the normal
//! toward the light, the proxy's side facing the receiver is unlit): in the proxy's frame
//! (centre along +z) the light direction (angle `beta` from the proxy axis) and the normal
//! (angle `gamma <= 90 deg + theta`, relative azimuth `phi`) are both searched, under the same
//! normalized light, whose largest possible unshadowed shade is 1:
//!
//! - averaged operator (PG07 eq. 14-15, exact `D`): `(1/pi) k(beta) (V . H)(gamma)`,
//!   `k = sum_l D_l Lhat_l P_l(cos beta)`, `V . H = sum_l cap_l g_l P_l(cos gamma)` (they
//!   decouple);
//! - exact operator (eq. 16-17): `(1/pi) (M rot(Lhat, light)) . rot(H, N)`.
//!
//! Worst directions are searched on grids refined by golden section, `alpha*` by bracketing
//! and bisection (the worst-case change grows monotonically with `alpha`, tested).
//!
//! Results for `tol = 1/256` (tested): shadows, order 4: `eta = 28.1` (half-angle 2.04 deg),
//! worst straight toward the light, the same through the log/exp path. PG07 states `eta ~ 15`
//! (3.8 deg); with this criterion `eta = 15` changes the shade by 1/72, and `eta = 15.9`
//! follows from a tolerance of `pi/256`, i.e. if the 1/256 was applied to the shade divided
//! by `pi` (the radiance of a white diffuse surface) while the light was normalized to a unit
//! irradiance. Indirect, order 3: `eta = 13.4` (averaged and exact alike; light behind the
//! receiver on the proxy's near side, normal at the proxy); PG07 says 10 suffices (7.7 here
//! with `pi/256`). With the normal toward the light it would be 2.2.

use glam::DVec3;
use serde::Serialize;

use crate::basis::{band_factor, k_lm};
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

/// One indirect expansion factor and its worst configuration, in the proxy's canonical
/// frame (proxy centre along +z from the receiver).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IndirectSolution {
    /// The expansion factor `1/alpha*`.
    pub eta: f64,
    /// `alpha* = sin(theta*)`.
    pub sin_theta: f64,
    /// `theta*` in degrees.
    pub half_angle_deg: f64,
    /// Angle (degrees) between the proxy centre and the light direction, worst case.
    pub light_angle_deg: f64,
    /// Angle (degrees) between the proxy centre and the receiver normal, worst case.
    pub normal_angle_deg: f64,
    /// Azimuth (degrees) of the normal about the proxy axis, relative to the light's.
    pub azimuth_deg: f64,
}

/// The indirect expansion factor of [`solve_eta_indirect`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EtaIndirectReport {
    /// SH order of indirect light.
    pub order: usize,
    /// Largest tolerated indirect contribution to the unit shade.
    pub tol: f64,
    /// `eta` with the averaged operator in the worst configuration (the project's value).
    pub eta: f64,
    /// `alpha*` of `eta`.
    pub sin_theta: f64,
    /// Averaged operator (PG07 eq. 14-15, exact `D`), worst light and normal directions.
    pub averaged: IndirectSolution,
    /// Exact operator `M(theta)` (PG07 eq. 16-17), worst light and normal directions.
    pub exact: IndirectSolution,
    /// Averaged operator with the shadow criterion's configuration: normal toward the light,
    /// both at the proxy's angle (the light then mostly hits the side the receiver cannot see).
    pub normal_toward_light: IndirectSolution,
}

/// The peakiest order-`order` light, scaled so the unshadowed shade with the normal toward it
/// is 1: ZH `s sqrt((2l+1)/(4 pi))` (a delta at +z projected), `s = 1 / sum_l delta_l g_l`.
#[must_use]
pub fn peakiest_light_zh(order: usize) -> Vec<f64> {
    // y_l0(+z) = K_l0: the delta at +z projected.
    let delta: Vec<f64> = (0..order).map(|l| k_lm(l, 0)).collect();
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
    worst_over_angles(above_plane(sin_theta), |t| change(t.cos()))
}

/// The largest polar angle of a blocker centre the replacement rules keep: `90 deg + theta`.
fn above_plane(sin_theta: f64) -> f64 {
    std::f64::consts::FRAC_PI_2 + sin_theta.clamp(0.0, 1.0).asin()
}

/// The maximum of `at(t)` over `t in [0, top]` and where: grid, then golden section.
fn worst_over_angles(top: f64, at: impl Fn(f64) -> f64) -> (f64, f64) {
    const GRID: usize = 360;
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
/// bracketing from a tiny blocker, then bisection to 1e-12.
fn solve_alpha(tol: f64, worst: impl Fn(f64) -> f64) -> f64 {
    let mut lo = 1e-4;
    assert!(worst(lo) < tol, "tolerance {tol} is below the change of a blocker of size 1e-4");
    let mut hi = lo;
    while hi < 1.0 {
        hi = (hi * 1.25).min(1.0);
        if worst(hi) >= tol {
            break;
        }
        lo = hi;
    }
    if worst(hi) < tol {
        return 1.0;
    }
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if worst(mid) < tol {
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

    let a_exact = solve_alpha(tol, |a| exact(a).0);
    let a_log = solve_alpha(tol, |a| log_exp(a).0);
    let exact_product =
        solution(a_exact, exact, zh_dot(&sphere_visibility_zh(order, a_exact), &p, 1.0).abs());
    let log_exp = solution(a_log, log_exp, zh_dot(&log_exp_change(a_log), &p, 1.0).abs());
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

/// `(1/pi) k(beta) (V . H)(gamma)` of the averaged operator (module doc), ZH inputs.
struct Averaged {
    lhat: Vec<f64>,
    cosine: Vec<f64>,
}

impl Averaged {
    /// `k = rot(D, +z) . rot(Lhat, light)`, the proxy's mean irradiance, light at `cos = c`.
    fn k(&self, sin_theta: f64, c: f64) -> f64 {
        zh_dot(&d_exact(sin_theta), &self.lhat, c)
    }

    /// `V . H(N)` with the normal at `cos = c` from the proxy axis.
    fn vh(&self, sin_theta: f64, c: f64) -> f64 {
        zh_dot(&sphere_visibility_zh(self.cosine.len(), sin_theta), &self.cosine, c)
    }

    /// Worst `|contribution|` over light and normal directions (they decouple) and where:
    /// `(value, beta, gamma)`.
    fn worst(&self, a: f64) -> (f64, f64, f64) {
        let (k, beta) = worst_over_angles(std::f64::consts::PI, |t| self.k(a, t.cos()).abs());
        let (vh, gamma) = worst_over_angles(above_plane(a), |t| self.vh(a, t.cos()).abs());
        (k * vh / std::f64::consts::PI, beta, gamma)
    }

    /// Worst `|contribution|` with normal and light both along the same direction.
    fn worst_toward_light(&self, a: f64) -> (f64, f64) {
        let pi = std::f64::consts::PI;
        worst_over_angles(above_plane(a), |t| (self.k(a, t.cos()) * self.vh(a, t.cos()) / pi).abs())
    }
}

/// `(1/pi) (M rot(Lhat, light)) . rot(H, N)` of the exact operator, maximized over the light
/// angle `beta`, the normal angle `gamma <= 90 deg + theta` and their relative azimuth `phi`:
/// a grid, then rounds of golden section along each angle. Returns `(value, beta, gamma, phi)`.
fn worst_exact(a: f64, lhat: &[f64], cosine: &[f64]) -> (f64, f64, f64, f64) {
    use std::f64::consts::PI;
    let m = exact_operator(a);
    let top = above_plane(a);
    let at = |beta: f64, gamma: f64, phi: f64| -> f64 {
        let light = DVec3::new(beta.sin(), 0.0, beta.cos());
        let normal = DVec3::new(gamma.sin() * phi.cos(), gamma.sin() * phi.sin(), gamma.cos());
        let (x, y) = (rotate_zh(lhat, light), rotate_zh(cosine, normal));
        let radiance = m.iter().map(|row| row.iter().zip(&x).map(|(p, q)| p * q).sum::<f64>());
        (radiance.zip(&y).map(|(p, q)| p * q).sum::<f64>() / PI).abs()
    };
    const STEPS: usize = 16;
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0, 0.0);
    for i in 0..=STEPS {
        for j in 0..=STEPS {
            for k in 0..=STEPS / 2 {
                let (beta, gamma, phi) = (
                    PI * i as f64 / STEPS as f64,
                    top * j as f64 / STEPS as f64,
                    PI * k as f64 / (STEPS / 2) as f64,
                );
                let v = at(beta, gamma, phi);
                if v > best.0 {
                    best = (v, beta, gamma, phi);
                }
            }
        }
    }
    let golden = |lo: f64, hi: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        let (mut lo, mut hi) = (lo, hi);
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..30 {
            let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
            if f(m1) > f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        0.5 * (lo + hi)
    };
    let (step_b, step_g, step_p) = (PI / STEPS as f64, top / STEPS as f64, 2.0 * PI / STEPS as f64);
    for _ in 0..3 {
        let (_, beta, gamma, phi) = best;
        let b = golden((beta - step_b).max(0.0), (beta + step_b).min(PI), &|t| at(t, gamma, phi));
        let g = golden((gamma - step_g).max(0.0), (gamma + step_g).min(top), &|t| at(b, t, phi));
        let p = golden((phi - step_p).max(0.0), (phi + step_p).min(PI), &|t| at(b, g, t));
        let v = at(b, g, p);
        if v > best.0 {
            best = (v, b, g, p);
        }
    }
    best
}

fn indirect_solution(sin_theta: f64, beta: f64, gamma: f64, phi: f64) -> IndirectSolution {
    IndirectSolution {
        eta: 1.0 / sin_theta,
        sin_theta,
        half_angle_deg: sin_theta.asin().to_degrees(),
        light_angle_deg: beta.to_degrees(),
        normal_angle_deg: gamma.to_degrees(),
        azimuth_deg: phi.to_degrees(),
    }
}

/// Solves the indirect expansion factor for SH `order` (3, the order of indirect light) and
/// tolerance `tol`: the largest proxy whose re-radiated light (albedo 1, PG07 eq. 10's
/// `I_i . H(N)`) adds at most `tol` to a shade normalized as in [`solve_eta`] (peakiest light,
/// unit unshadowed shade toward it). Unlike a shadow, the indirect light is largest when the
/// light falls on the proxy's side facing the receiver and the normal faces the proxy, so
/// light and normal directions are both searched (the shadow criterion's configuration, normal
/// toward the light, is reported too).
///
/// # Panics
/// If `order != 3` (the operators of [`crate::indirect`] are order 3) or `tol` is not
/// positive.
#[must_use]
pub fn solve_eta_indirect(order: usize, tol: f64) -> EtaIndirectReport {
    assert_eq!(order, 3, "indirect light is order 3");
    assert!(tol > 0.0, "tolerance must be positive");
    let cosine = clamped_cosine_zh(order);
    // Irradiance Lhat = L conv g_cos (eq. 7).
    let lhat: Vec<f64> = peakiest_light_zh(order)
        .iter()
        .zip(&cosine)
        .enumerate()
        .map(|(l, (x, g))| band_factor(l) * g * x)
        .collect();
    let avg = Averaged { lhat: lhat.clone(), cosine: cosine.clone() };

    let a_avg = solve_alpha(tol, |a| avg.worst(a).0);
    let (_, beta, gamma) = avg.worst(a_avg);
    let averaged = indirect_solution(a_avg, beta, gamma, 0.0);

    let a_exact = solve_alpha(tol, |a| worst_exact(a, &lhat, &cosine).0);
    let (_, beta, gamma, phi) = worst_exact(a_exact, &lhat, &cosine);
    let exact = indirect_solution(a_exact, beta, gamma, phi);

    let a_same = solve_alpha(tol, |a| avg.worst_toward_light(a).0);
    let (_, t) = avg.worst_toward_light(a_same);
    let normal_toward_light = indirect_solution(a_same, t, t, 0.0);

    EtaIndirectReport {
        order,
        tol,
        eta: averaged.eta,
        sin_theta: averaged.sin_theta,
        averaged,
        exact,
        normal_toward_light,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;
    use std::f64::consts::PI;

    /// `2 pi integral_{z0}^{1} prod_i F_i(z) dz` for zonal functions given as ZH along +z
    /// (`F(z) = sum_l f_l sqrt((2l+1)/4pi) P_l(z)`), by Gauss-Legendre (exact for these
    /// polynomials): an integration independent of the addition theorem used above.
    fn integrate_zonal(z0: f64, fs: &[&[f64]]) -> f64 {
        let (x, w) = gauss_legendre(16);
        let eval = |f: &[f64], z: f64| -> f64 {
            f.iter()
                .enumerate()
                .map(|(l, c)| c * ((2 * l + 1) as f64 / (4.0 * PI)).sqrt() * legendre_p(l, z))
                .sum()
        };
        x.iter()
            .zip(&w)
            .map(|(x, w)| {
                let z = z0 + (1.0 - z0) * 0.5 * (x + 1.0);
                w * 0.5 * (1.0 - z0) * fs.iter().map(|f| eval(f, z)).product::<f64>()
            })
            .sum::<f64>()
            * 2.0
            * PI
    }

    #[test]
    fn peakiest_light_gives_a_unit_shade() {
        for order in [3, 4] {
            // integral L_n(s) max(0, s_z) ds over the upper hemisphere, with z itself as ZH.
            let z_as_zh = [0.0, (4.0 * PI / 3.0).sqrt()];
            let shade = integrate_zonal(0.0, &[&peakiest_light_zh(order), &z_as_zh]);
            assert!((shade - 1.0).abs() < 1e-13, "order {order}: {shade}");
        }
    }

    // PG07's configuration, checked by direct integration of the shade change
    // integral cap_n L_n H_n ds at the solved size (worst case: straight toward the light).
    #[test]
    fn order4_shadow_eta_meets_the_tolerance() {
        let tol = 1.0 / 256.0;
        let r = solve_eta(4, tol);
        assert_eq!(r.worst_direction, 0.0);
        let change = integrate_zonal(
            -1.0,
            &[&sphere_visibility_zh(4, r.sin_theta), &peakiest_light_zh(4), &clamped_cosine_zh(4)],
        );
        assert!((change - tol).abs() < 1e-9, "{change}");
        // Small-blocker asymptotics, independent of the solver: cap_l ~= omega y_l0(z), so
        // change ~= omega P(z) with P = L * H; omega = 2 pi (1 - cos) fixes alpha. Agreement
        // to O(theta^2) ~ 0.1%; 1% tolerance.
        let light = zh_along_z(&peakiest_light_zh(4));
        let p = zonal_part(&gaunt(4).product(&light, &zh_along_z(&clamped_cosine_zh(4))));
        let p_at_z: f64 =
            p.iter().enumerate().map(|(l, c)| c * ((2 * l + 1) as f64 / (4.0 * PI)).sqrt()).sum();
        let omega = tol / p_at_z;
        let alpha = (1.0 - (1.0 - omega / (2.0 * PI)).powi(2)).sqrt();
        assert!((r.sin_theta / alpha - 1.0).abs() < 0.01, "{} vs {alpha}", r.sin_theta);
        // Our eta for 1/256 is 28.1 (half-angle 2.04 deg): PG07's 15 (3.8 deg) changes this
        // shade by 1/72. PG07's eta is reproduced (15.9) if the tolerance is pi/256, i.e.
        // if the 1/256 was applied to the shade divided by pi (radiance of a white diffuse
        // surface) while the light was normalized to a unit irradiance.
        assert!((27.5..29.0).contains(&r.eta), "{}", r.eta);
        let at_15 = integrate_zonal(
            -1.0,
            &[&sphere_visibility_zh(4, 1.0 / 15.0), &peakiest_light_zh(4), &clamped_cosine_zh(4)],
        );
        assert!((1.0 / 74.0..1.0 / 71.0).contains(&at_15), "1/{}", 1.0 / at_15);
        let paper = solve_eta(4, PI / 256.0);
        assert!((14.5..17.0).contains(&paper.eta), "{}", paper.eta);
        // The shader's log/exp path is accurate for blockers this small (exp*(log) residual
        // ~1e-13 at sin 0.035), so it gives the same eta.
        assert!((r.log_exp.eta / r.eta - 1.0).abs() < 1e-6);
    }

    // The bisection needs the worst-case change to grow with the blocker up to the crossing.
    #[test]
    fn worst_case_change_grows_with_the_blocker() {
        let light = zh_along_z(&peakiest_light_zh(4));
        let p = zonal_part(&gaunt(4).product(&light, &zh_along_z(&clamped_cosine_zh(4))));
        let worst = |a: f64| {
            let cap = sphere_visibility_zh(4, a);
            worst_over_directions(a, |c| zh_dot(&cap, &p, c).abs()).0
        };
        let mut prev = 0.0;
        for k in 1..=100 {
            let w = worst(0.5 * k as f64 / 100.0);
            assert!(w > prev, "not increasing at step {k}");
            prev = w;
        }
    }

    #[test]
    fn indirect_eta_meets_the_tolerance_in_the_worst_configuration() {
        let tol = 1.0 / 256.0;
        let r = solve_eta_indirect(3, tol);
        // Worst case: light behind the receiver, on the proxy's near side; normal at the proxy.
        assert!((r.averaged.light_angle_deg - 180.0).abs() < 0.5, "{:?}", r.averaged);
        assert!(r.averaged.normal_angle_deg < 0.5, "{:?}", r.averaged);
        // Direct check: (1/pi) k integral cap_3 H_3 ds, with k = D . Lhat at the light's
        // angle (P_l(-1) = (-1)^l) and the cap integral by quadrature.
        let a = r.sin_theta;
        let cosine = clamped_cosine_zh(3);
        let lhat: Vec<f64> = peakiest_light_zh(3)
            .iter()
            .zip(&cosine)
            .enumerate()
            .map(|(l, (x, g))| band_factor(l) * g * x)
            .collect();
        let k: f64 =
            d_exact(a).iter().zip(&lhat).enumerate().map(|(l, (d, x))| d * x * (-1f64).powi(l as i32)).sum();
        let contribution = k * integrate_zonal(-1.0, &[&sphere_visibility_zh(3, a), &cosine]) / PI;
        assert!((contribution - tol).abs() < 1e-9, "{contribution}");
        // Measured 13.37; PG07 says 10 suffices (with tolerance pi/256, as for shadows, ours
        // would be 7.7).
        assert!((12.5..14.5).contains(&r.eta), "{}", r.eta);
        // The exact operator agrees in this symmetric configuration (measured 0.02%).
        assert!((r.exact.eta / r.eta - 1.0).abs() < 2e-3, "{:?}", r.exact);
        // With the normal toward the light the proxy's visible side is unlit: eta ~ 2.2.
        assert!(r.normal_toward_light.eta < 3.0, "{:?}", r.normal_toward_light);
    }
}
