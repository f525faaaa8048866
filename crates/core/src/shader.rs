//! The per-point shader of PG07 eq. 10 on the CPU: the reference the GPU passes (the
//! image-space accumulation and the vertex baseline alike) are tested against, and the
//! evaluation's exact-visibility reference. Derivations: docs/method.md sections 3-7.
//!
//! For a receiver `p` with unit normal `N`:
//!
//! 1. **Coverage oracle** (PG07 section 4.1, [`crate::influence`]): proxy `i` contributes
//!    shadow iff `|p - c_i| < eta_shadow r_i`, indirect light iff `|p - c_i| < eta_indirect r_i`.
//!    The test uses the *original* sphere, because the GPU splats the original sphere of
//!    influence; the replacement rules ([`crate::rules`], per `params.rules`) then modify or
//!    drop the proxy, and everything after uses the replaced sphere (for shadow and indirect
//!    alike; its albedo stays the proxy's). The receiver-aware rules also need the object
//!    the receiver lies on (`object`, [`crate::ObjectId`]).
//! 2. **Shadow accumulation** (eq. 4): with `d = |c - p|`, `dhat = (c - p)/d` (`N` if `d = 0`)
//!    and `alpha = min(r/d, 1)`, add `rot(log_visibility(alpha), dhat)` (eq. 8) to a 16-vector.
//! 3. **Exponential**: `O_p = exp_hyb16(sum, exp_squarings, ol)`; the exact 1 vector when no
//!    proxy passed the shadow oracle.
//! 4. **Direct** (eq. 10): `O_p . Ltilde(N)`, `Ltilde(N) = H(N) * L` per RGB channel (order-4
//!    SH product, [`crate::product::mul16`]); with shadows off, `1 . Ltilde(N) = H(N) . L`.
//!    With a sun split off the lighting ([`Lighting::with_sun`]), `L` is the sky without it
//!    and the sun adds `E max(0, N.d) (O_p . u)` ([`crate::sun`]).
//! 5. **Indirect** (eq. 12-17): each proxy within `eta_indirect r` adds
//!    `rho_i/pi I_i . H(N)` (RGB) and `omega_i`; `I_p . H(N) = xi_p sum_i (...)`,
//!    `xi_p = (1 - O_p)_0 / (omega_p / sqrt(4 pi))` ([`crate::indirect::xi`]; with
//!    [`Normalization::Projected`], `omega_i` is the projected `V_i . H(N)` and
//!    `xi_p = (pi - O_p . H(N)) / omega_p`, [`crate::indirect::xi_projected`]). `O_p` is
//!    computed for `xi` even when shadows are off (step 3 then runs but step 4 ignores it).
//!    `omega_i` is `sqrt(4 pi) V_0` of the (smooth-clamped) visibility table: it equals eq. 2
//!    up to table interpolation wherever the clamp is inactive, and fades with `V_i` where it
//!    is, so `xi` does not jump when a proxy enters the sphere of influence. With
//!    `params.far_field`, each object's far field ([`crate::far_field`]) is added after the
//!    normalization where the receiver lies beyond every sphere of the object's proxies.
//!
//! Each proxy re-radiates the environment's `Lhat` ([`shade_point`], PG07 section 5) or its
//! own shadowed `Lhat_i` ([`shade_point_lit`] with [`crate::bounce::proxy_irradiance`]).
//!
//! **Units.** `direct`, `indirect` and `unshadowed` are irradiance at `p` (W/m^2 for radiance
//! `L` in W/(m^2 sr)); the outgoing radiance of a diffuse receiver of albedo `rho_p` is
//! `rho_p/pi (direct + indirect)`. The lighting `L` is radiance (order 4, RGB) and `Lhat` its
//! irradiance (order 3); a proxy re-emits radiance `rho_i/pi Lhat(n)` at normal `n`.
//!
//! [`shade_point`] is f32 in the GPU's order of operations; [`shade_point_f64`] runs the same
//! algorithm on the same tables (sampled with [`Lut::sample_f64`]) in f64; [`shade_point_exact`]
//! replaces the log/exp with exact per-proxy visibility products and the tables with exact
//! per-proxy vectors, isolating the SH-truncation error from the exponential's. Steps 1-2's
//! geometry is one definition for all three (`proxy_view`, `proxy_view_f64`).

// The loops index several SH vectors and matrices by the same band/coefficient number, as the
// formulas do; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use glam::{DMat3, DQuat, DVec3, Mat3, Quat, Vec3};

use crate::basis::{band_of, sh9, sh9_f64, BAND_FACTORS, SQRT_4PI};
use crate::far_field::{clusters_for, far_field, far_field_f64, Grouping};
use crate::ground::{cut_below, GroundLight, GroundModel};
use crate::indirect::{
    apply_exact, apply_exact_f64, d_exact, d_paper_fit, d_paper_fit_f64, exact_operator_packed, solid_angle,
    xi, xi_f64, xi_projected, xi_projected_f64, Normalization, CLAMPED_COSINE_ZH3,
};
use crate::influence::{in_sphere_of_influence, in_sphere_of_influence_f64};
use crate::lit_cosine::{LitCosine, TransferModel};
use crate::lut::Lut;
use crate::product::{mul16, mul16_f64, square16_f64};
use crate::proxy::{same_object, IndirectOperator, ObjectId, Proxy, ShadeParams};
use crate::rotation::ShRotation;
use crate::rules::{apply_rule_set, apply_rule_set_f64};
use crate::shading_tables::ShadingTables;
use crate::sun::{Sun, SunModel};
use crate::zonal::{
    rotate_zh3, rotate_zh4, rotate_zh4_f64, sphere_visibility_zh, zh3_dot_rotated, zh_dot_rotated,
};

/// Distant lighting: radiance `L` (order 4, RGB) and its irradiance `Lhat = L conv g_cos`
/// (order 3, RGB; PG07 section 3, eq. 7), computed once; optionally a sun split off it
/// ([`crate::sun`], docs/method.md section 5.1), which the direct term then shades as a
/// directional light and the rest of the sky by PG07's product; optionally the exact lighting
/// transfer ([`LitCosine`], section 5.2), which then replaces the product.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    sh: [Vec3; 16],
    irradiance: [Vec3; 9],
    sun: Option<Sun>,
    /// What the direct term's order-4 product shades: `sh` less the sun's `E u`.
    sky: [Vec3; 16],
    lit_cosine: Option<Arc<LitCosine>>,
    /// The ground's reflected light every receiver's indirect term adds
    /// ([`GroundModel::Reflecting`] with indirect light on).
    ground: Option<GroundLight>,
}

impl Lighting {
    /// Lighting with radiance SH `sh` (RGB per coefficient, project basis), all of it shaded
    /// by PG07's order-4 product.
    #[must_use]
    pub fn new(sh: [Vec3; 16]) -> Self {
        let irradiance = std::array::from_fn(|k| {
            let l = band_of(k);
            sh[k] * (BAND_FACTORS[l] * CLAMPED_COSINE_ZH3[l]) as f32
        });
        Self { sh, irradiance, sun: None, sky: sh, lit_cosine: None, ground: None }
    }

    /// Lighting with radiance SH `sh` of which `sun` is part: the direct term shades the sun
    /// as a directional light and `sh - E u` by the order-4 product; everything else (the
    /// indirect light, `Lhat`) sees the whole `sh`.
    #[must_use]
    pub fn with_sun(sh: [Vec3; 16], sun: Sun) -> Self {
        let sun_sh = sun.sh();
        Self { sun: Some(sun), sky: std::array::from_fn(|k| sh[k] - sun_sh[k]), ..Self::new(sh) }
    }

    /// The lighting of an environment with radiance SH `sh` and, where it has an image, its
    /// `sun` (part of `sh`) and exact transfer `lit_cosine`, each used as `params` ask: the sun
    /// split off under [`SunModel::Directional`], the transfer under [`TransferModel::Exact`].
    ///
    /// With a `ground` under [`GroundModel::Reflecting`] (`crate::ground`), everything is seen
    /// from above it: the direct term shades the sky above its horizon only (`lit_cosine` must
    /// then be made from the samples above it, [`crate::ground::GroundPlane::samples_above`]; a sun below it
    /// is dropped), the proxies re-radiate the cut sky plus the ground's light, and, with
    /// indirect light on, every receiver's indirect term adds the ground's.
    #[must_use]
    pub fn of_environment(
        sh: [Vec3; 16],
        sun: Option<&Sun>,
        lit_cosine: Option<Arc<LitCosine>>,
        params: &ShadeParams,
        ground: Option<GroundLight>,
    ) -> Self {
        let ground = ground.filter(|_| params.ground == GroundModel::Reflecting);
        let sun = sun.filter(|sun| ground.is_none_or(|g| sun.direction.dot(g.normal) > 0.0));
        let mut lighting = match (sun, params.sun) {
            (Some(sun), SunModel::Directional) => Self::with_sun(sh, *sun),
            _ => Self::new(sh),
        };
        if let Some(g) = ground {
            let (up, below) = (cut_below(&lighting.sh, g.normal, &[]), g.sh());
            lighting = Self {
                sun: lighting.sun,
                sky: cut_below(&lighting.sky, g.normal, &[]),
                ground: (params.indirect != IndirectOperator::Off).then_some(g),
                ..Self::new(std::array::from_fn(|k| up[k] + below[k]))
            };
        }
        match (lit_cosine, params.transfer) {
            (Some(lit), TransferModel::Exact) => {
                // A split sun is shaded by itself, so the transfer covers the rest of the sky.
                let lit = match lighting.sun() {
                    Some(sun) => {
                        Arc::new(lit.without_point(sun.direction.as_dvec3(), sun.irradiance.as_dvec3()))
                    }
                    None => lit,
                };
                Self { lit_cosine: Some(lit), ..lighting }
            }
            _ => lighting,
        }
    }

    /// The ground's reflected light the receivers' indirect term adds, if any.
    #[must_use]
    pub fn ground(&self) -> Option<&GroundLight> {
        self.ground.as_ref()
    }

    /// The ground's unoccluded irradiance at normal `n` (zero without one).
    fn ground_irradiance(&self, n: Vec3) -> Vec3 {
        self.ground.map_or(Vec3::ZERO, |g| g.irradiance_at(n))
    }

    fn ground_irradiance_f64(&self, n: DVec3) -> DVec3 {
        self.ground.map_or(DVec3::ZERO, |g| g.irradiance_at_f64(n))
    }

    /// The exact lighting transfer the direct term shades with, if any (section 5.2).
    #[must_use]
    pub fn lit_cosine(&self) -> Option<&Arc<LitCosine>> {
        self.lit_cosine.as_ref()
    }

    /// The transfer the direct term shades with: [`TransferModel::Exact`] exactly when the
    /// lighting has one ([`Self::of_environment`] gives none to SH-only environments).
    #[must_use]
    pub fn transfer(&self) -> TransferModel {
        if self.lit_cosine.is_some() {
            TransferModel::Exact
        } else {
            TransferModel::Product
        }
    }

    /// Radiance SH, order 4, the sun included.
    #[must_use]
    pub fn sh(&self) -> &[Vec3; 16] {
        &self.sh
    }

    /// The radiance SH the direct term's order-4 product shades: [`Self::sh`] without the
    /// sun (all of it when there is none).
    #[must_use]
    pub fn sky_sh(&self) -> &[Vec3; 16] {
        &self.sky
    }

    /// The sun split off, if any.
    #[must_use]
    pub fn sun(&self) -> Option<&Sun> {
        self.sun.as_ref()
    }

    /// Irradiance SH `Lhat`, order 3 (f32, as uploaded to the GPU).
    #[must_use]
    pub fn irradiance(&self) -> &[Vec3; 9] {
        &self.irradiance
    }

    /// Irradiance SH in f64, from the f64 radiance (not the rounded f32 `Lhat`).
    fn irradiance_f64(&self) -> [DVec3; 9] {
        std::array::from_fn(|k| {
            let l = band_of(k);
            self.sh[k].as_dvec3() * (BAND_FACTORS[l] * CLAMPED_COSINE_ZH3[l])
        })
    }
}

/// Everything the shader computes at one receiver, in scalar `S` and RGB colour `C`: f32 from
/// [`shade_point`] ([`PointShade`]), f64 from [`shade_point_f64`] and [`shade_point_exact`]
/// ([`PointShadeF64`]). See the module doc for units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointShadeOf<S, C> {
    /// Accumulated log visibility `sum_i O_i^log` (order 4); all zero from
    /// [`shade_point_exact`], which takes no logs.
    pub log_sum: [S; 16],
    /// `O_p`, the exponentiated total visibility of the environment (order 4); the 1 vector
    /// `(sqrt(4 pi), 0, ...)` when no proxy passed the shadow oracle.
    pub occlusion: [S; 16],
    /// Shadowed direct irradiance `O_p . Ltilde(N)` (unshadowed when shadows are off).
    pub direct: C,
    /// `sum_i rho_i/pi I_i . H(N)` before normalization.
    pub indirect_sum: C,
    /// `omega_p = sum_i omega_i`, steradians; with [`Normalization::Projected`] the summed
    /// projected solid angles `sum_i V_i . H(N)` instead.
    pub omega_sum: S,
    /// The overlap normalization `xi_p` (eq. 12, or its projected form).
    pub xi: S,
    /// Indirect irradiance `xi_p indirect_sum`.
    pub indirect: C,
    /// Unshadowed direct irradiance `H(N) . L`.
    pub unshadowed: C,
}

/// [`PointShadeOf`] in f32, the GPU's precision.
pub type PointShade = PointShadeOf<f32, Vec3>;

/// [`PointShadeOf`] in f64.
pub type PointShadeF64 = PointShadeOf<f64, DVec3>;

/// One proxy as one receiver sees it (module doc, steps 1-2): the accumulations the coverage
/// oracle admits it to, and the sphere it is shaded with after the replacement rules.
struct ProxyView<V, S> {
    /// Inside the shadow sphere of influence, and the log is needed (shadows, or indirect
    /// light's `xi`).
    in_shadow: bool,
    /// Inside the indirect sphere of influence, and indirect light is on.
    in_indirect: bool,
    /// Unit direction from the receiver to the (replaced) centre; `N` where they coincide.
    dir: V,
    /// `sin(theta) = min(r/d, 1)` of the (replaced) sphere (PG07 eq. 1).
    alpha: S,
}

/// [`ProxyView`] of the sphere `(center, radius)`, in the float type `$float` with its oracle
/// and rules; `None` when the oracle rejects it or the rules drop it.
macro_rules! proxy_view_impl {
    ($p:expr, $n:expr, $center:expr, $radius:expr, $own:expr, $params:expr, $float:ty, $oracle:ident, $rules:ident) => {{
        let (p, n, c0, r0, params): (_, _, _, $float, &ShadeParams) = ($p, $n, $center, $radius, $params);
        let indirect_on = params.indirect != IndirectOperator::Off;
        let log_needed = params.shadows || indirect_on;
        let in_shadow = log_needed && $oracle(p, c0, r0, <$float>::from(params.eta_shadow));
        let in_indirect = indirect_on && $oracle(p, c0, r0, <$float>::from(params.eta_indirect));
        let sphere = if !(in_shadow || in_indirect) {
            None
        } else {
            $rules(params.rules, p, n, c0, r0, $own).resolve(c0, r0)
        };
        sphere.map(|(center, radius)| {
            let offset = center - p;
            let d = offset.length();
            let dir = if d > 0.0 { offset / d } else { n };
            ProxyView { in_shadow, in_indirect, dir, alpha: (radius / d).min(1.0) }
        })
    }};
}

/// [`ProxyView`] in f32, as the GPU's `proxy_view`, for a receiver on object `object`.
fn proxy_view(
    p: Vec3,
    n: Vec3,
    object: ObjectId,
    proxy: &Proxy,
    params: &ShadeParams,
) -> Option<ProxyView<Vec3, f32>> {
    let own = same_object(object, proxy.object);
    proxy_view_impl!(
        p,
        n,
        proxy.center,
        proxy.radius,
        own,
        params,
        f32,
        in_sphere_of_influence,
        apply_rule_set
    )
}

/// [`ProxyView`] in f64.
fn proxy_view_f64(
    p: DVec3,
    n: DVec3,
    object: ObjectId,
    proxy: &Proxy,
    params: &ShadeParams,
) -> Option<ProxyView<DVec3, f64>> {
    let (center, radius) = (proxy.center.as_dvec3(), f64::from(proxy.radius));
    let own = same_object(object, proxy.object);
    proxy_view_impl!(p, n, center, radius, own, params, f64, in_sphere_of_influence_f64, apply_rule_set_f64)
}

/// The SH vector of the constant 1 at order 4, f32.
fn one16() -> [f32; 16] {
    let mut one = [0.0; 16];
    one[0] = SQRT_4PI as f32;
    one
}

/// The SH vector of the constant 1 at order 4, f64.
fn one16_f64() -> [f64; 16] {
    let mut one = [0.0; 16];
    one[0] = SQRT_4PI;
    one
}

/// The order-4 clamped cosine `H(N)` (its band 3 vanishes).
fn clamped_cosine16(n: Vec3) -> [f32; 16] {
    rotate_zh4(
        [CLAMPED_COSINE_ZH3[0] as f32, CLAMPED_COSINE_ZH3[1] as f32, CLAMPED_COSINE_ZH3[2] as f32, 0.0],
        n,
    )
}

fn clamped_cosine16_f64(n: DVec3) -> [f64; 16] {
    rotate_zh4_f64(&[CLAMPED_COSINE_ZH3[0], CLAMPED_COSINE_ZH3[1], CLAMPED_COSINE_ZH3[2], 0.0], n)
}

fn clamped_cosine9_f64(n: DVec3) -> [f64; 9] {
    let y = sh9_f64(n);
    std::array::from_fn(|k| BAND_FACTORS[band_of(k)] * CLAMPED_COSINE_ZH3[band_of(k)] * y[k])
}

/// `(O . (H * L_r), O . (H * L_g), O . (H * L_b))` and `H . L` of the sky, or `O . Ltilde(N)`
/// and `1 . Ltilde(N)` with the exact transfer, plus the sun's `E max(0, N.d) (O . u)` and
/// `E max(0, N.d)` where one is split off, f32.
fn direct_terms(occlusion: &[f32; 16], h: &[f32; 16], n: Vec3, lighting: &Lighting) -> (Vec3, Vec3) {
    let sh = lighting.sky_sh();
    let (direct, unshadowed) = match lighting.lit_cosine() {
        Some(lit) => {
            let (direct, unshadowed) = exact_direct_terms(&occlusion.map(f64::from), lit, n.as_dvec3());
            (direct.as_vec3(), unshadowed.as_vec3())
        }
        None => {
            let mut direct = [0.0f32; 3];
            let mut unshadowed = [0.0f32; 3];
            for c in 0..3 {
                let lc: [f32; 16] = std::array::from_fn(|k| sh[k][c]);
                let ltilde = mul16(h, &lc);
                direct[c] = (0..16).map(|k| occlusion[k] * ltilde[k]).sum();
                unshadowed[c] = (0..16).map(|k| h[k] * lc[k]).sum();
            }
            (Vec3::from(direct), Vec3::from(unshadowed))
        }
    };
    match lighting.sun() {
        Some(sun) => {
            (direct + sun.irradiance_at(n, sun.visibility(occlusion)), unshadowed + sun.irradiance_at(n, 1.0))
        }
        None => (direct, unshadowed),
    }
}

fn direct_terms_f64(occlusion: &[f64; 16], h: &[f64; 16], n: DVec3, lighting: &Lighting) -> (DVec3, DVec3) {
    let sh = lighting.sky_sh();
    let (direct, unshadowed) = match lighting.lit_cosine() {
        Some(lit) => exact_direct_terms(occlusion, lit, n),
        None => {
            let mut direct = [0.0f64; 3];
            let mut unshadowed = [0.0f64; 3];
            for c in 0..3 {
                let lc: [f64; 16] = std::array::from_fn(|k| f64::from(sh[k][c]));
                let ltilde = mul16_f64(h, &lc);
                direct[c] = (0..16).map(|k| occlusion[k] * ltilde[k]).sum();
                unshadowed[c] = (0..16).map(|k| h[k] * lc[k]).sum();
            }
            (DVec3::from(direct), DVec3::from(unshadowed))
        }
    };
    match lighting.sun() {
        Some(sun) => (
            direct + sun.irradiance_at_f64(n, sun.visibility_f64(occlusion)),
            unshadowed + sun.irradiance_at_f64(n, 1.0),
        ),
        None => (direct, unshadowed),
    }
}

/// `O . Ltilde(N)` and `1 . Ltilde(N)` with the exact transfer (docs/method.md section 5.2;
/// without a split sun, which is shaded by itself).
fn exact_direct_terms(occlusion: &[f64; 16], lit: &LitCosine, n: DVec3) -> (DVec3, DVec3) {
    let ltilde = lit.at(n);
    let direct = occlusion.iter().zip(&ltilde).map(|(o, l)| *l * *o).sum();
    (direct, ltilde[0] * SQRT_4PI)
}

/// Band sums `b_l = sum_m y_lm(d) Lhat_lm` (RGB): `Lhat(d) = b_0 + b_1 + b_2` and
/// `Lhat(-d) = b_0 - b_1 + b_2`, and the averaged operator's `k = sum_l sqrt(4pi/(2l+1)) D_l b_l`.
fn band_sums(lhat: &[Vec3; 9], d: Vec3) -> [Vec3; 3] {
    let y = sh9(d);
    let mut b = [Vec3::ZERO; 3];
    for k in 0..9 {
        b[band_of(k)] += lhat[k] * y[k];
    }
    b
}

fn band_sums_f64(lhat: &[DVec3; 9], d: DVec3) -> [DVec3; 3] {
    let y = sh9_f64(d);
    let mut b = [DVec3::ZERO; 3];
    for k in 0..9 {
        b[band_of(k)] += lhat[k] * y[k];
    }
    b
}

/// A rotation taking `d` to +z (any one: the canonical operators are symmetric about z).
fn to_canonical(d: Vec3) -> Mat3 {
    Mat3::from_quat(Quat::from_rotation_arc(d, Vec3::Z))
}

fn to_canonical_f64(d: DVec3) -> DMat3 {
    DMat3::from_quat(DQuat::from_rotation_arc(d, DVec3::Z))
}

/// `(M R Lhat) . H(R N)` per channel (eq. 17 with the identity of
/// [`crate::indirect::apply_exact`]), f32.
fn exact_indirect(packed: &[f32; 16], lhat: &[Vec3; 9], d: Vec3, n: Vec3) -> Vec3 {
    let r = to_canonical(d);
    let rotation = ShRotation::new(3, r.as_dmat3());
    let h = rotate_zh3(CLAMPED_COSINE_ZH3.map(|g| g as f32), r * n);
    let mut out = [0.0f32; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let lc: [f32; 9] = std::array::from_fn(|k| lhat[k][c]);
        let radiance = apply_exact(packed, &rotation.apply9(&lc));
        *o = (0..9).map(|k| radiance[k] * h[k]).sum();
    }
    Vec3::from(out)
}

fn exact_indirect_f64(packed: &[f64; 16], lhat: &[DVec3; 9], d: DVec3, n: DVec3) -> DVec3 {
    let r = to_canonical_f64(d);
    let rotation = ShRotation::new(3, r);
    let h = clamped_cosine9_f64(r * n);
    let mut out = [0.0f64; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let lc: Vec<f64> = (0..9).map(|k| lhat[k][c]).collect();
        let canonical: [f64; 9] =
            rotation.apply(&lc).try_into().expect("order-3 rotation keeps 9 coefficients");
        let radiance = apply_exact_f64(packed, &canonical);
        *o = (0..9).map(|k| radiance[k] * h[k]).sum();
    }
    DVec3::from(out)
}

/// HYB exponential of [`crate::exp::exp_hyb16`] step by step in f64 (same table, sampled with
/// [`Lut::sample_f64`]; squarings with [`crate::product::square16_f64`]).
fn exp_hyb16_f64(f: &[f64; 16], squarings: u32, ol: &Lut<2>) -> [f64; 16] {
    let dc = f[0] / SQRT_4PI;
    let norm = f[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
    let s = 0.5f64.powi(squarings as i32);
    let [a, b] = ol.sample_f64(norm * s);
    let mut g: [f64; 16] = std::array::from_fn(|i| b * s * f[i]);
    g[0] = a * SQRT_4PI;
    for _ in 0..squarings {
        g = square16_f64(&g);
    }
    let e = dc.exp();
    g.map(|v| e * v)
}

/// `I_i . H(N)` per channel (albedo- and `1/pi`-free) of the point-sampled (eq. 13) and
/// averaged (eq. 14-15, with `D = d_of(alpha)`) operators, from the band sums of `Lhat` and
/// the proxy's order-3 visibility `v`; the exact operator (eq. 16-17) from the packed
/// `M = exact_m(alpha)`. f64.
fn radiance_dot_h_f64(
    operator: IndirectOperator,
    lhat: &[DVec3; 9],
    view: &ProxyView<DVec3, f64>,
    n: DVec3,
    v: &[f64; 3],
    d_of: fn(f64) -> [f64; 3],
    exact_m: impl FnOnce(f64) -> [f64; 16],
) -> DVec3 {
    let dir = view.dir;
    match operator {
        IndirectOperator::Off => DVec3::ZERO,
        IndirectOperator::Point => {
            let b = band_sums_f64(lhat, dir);
            (b[0] - b[1] + b[2]) * zh_dot_rotated(v, dir, &CLAMPED_COSINE_ZH3, n)
        }
        IndirectOperator::Averaged => {
            let b = band_sums_f64(lhat, dir);
            let dz = d_of(view.alpha);
            let k = (0..3).fold(DVec3::ZERO, |k, l| k + b[l] * (BAND_FACTORS[l] * dz[l]));
            k * zh_dot_rotated(v, dir, &CLAMPED_COSINE_ZH3, n)
        }
        IndirectOperator::Exact => exact_indirect_f64(&exact_m(view.alpha), lhat, dir, n),
    }
}

/// Steps 4-5's end, the value of each shader: the direct terms from `occlusion` (or `1` with
/// shadows off) and the normalized indirect light, each with the far field's share, as `$shade` (`PointShade` or
/// `PointShadeF64`) with that precision's helpers.
macro_rules! finish_impl {
    ($shade:ident, $clamped_cosine:ident, $one:ident, $direct_terms:ident, $xi:ident, $xi_projected:ident,
     $sqrt_4pi:expr, $log_sum:expr, $occlusion:expr, $indirect_sum:expr, ($omega_sum:expr, $outside:expr), $n:expr, $lighting:expr,
     $params:expr, $ground:expr, $far:expr) => {{
        let (occlusion, indirect_sum, omega_sum, outside) = ($occlusion, $indirect_sum, $omega_sum, $outside);
        let (h, one) = ($clamped_cosine($n), $one());
        let (mut direct, unshadowed) =
            $direct_terms(if $params.shadows { &occlusion } else { &one }, &h, $n, $lighting);
        // The far field (`crate::far_field::clusters_for`: no shadow with shadows off, no
        // light without indirect light): the sky the far proxies hide, along the direct
        // term's clamped cosine, and their light beside the ground's.
        let far = $far;
        for j in 0..9 {
            direct += far.shadow[j] * h[j];
        }
        // The proxies that give indirect light outside their shadow sphere of influence
        // (`eta_indirect > eta_shadow`) are not in `O_p`: their solid angles `outside` join the
        // union as they are (docs/method.md 6.5), as if `O_p` held them without overlap.
        let xi = match $params.normalization {
            Normalization::SolidAngle => $xi(occlusion[0] - outside / $sqrt_4pi, omega_sum),
            Normalization::Projected => {
                let unoccluded = occlusion.iter().zip(&h).map(|(o, h)| o * h).fold(0.0, |a, b| a + b);
                $xi_projected(unoccluded - outside, omega_sum)
            }
        };
        $shade {
            log_sum: $log_sum,
            occlusion,
            direct,
            indirect_sum,
            omega_sum,
            xi,
            indirect: indirect_sum * xi + $ground + far.light,
            unshadowed,
        }
    }};
}

/// The per-point shader in f32, in the GPU's order of operations (module doc), at a receiver
/// `p` on object `object` ([`crate::NO_OBJECT`] for none), with every proxy re-radiating the
/// unshadowed environment (PG07 section 5). `n` must be unit length; `tables` must already be
/// smooth-clamped for `params`' `eta` values (the caller's job, as for the GPU upload).
#[must_use]
pub fn shade_point(
    p: Vec3,
    n: Vec3,
    object: ObjectId,
    proxies: &[Proxy],
    lighting: &Lighting,
    params: &ShadeParams,
    tables: &ShadingTables,
) -> PointShade {
    shade_point_lit(p, n, object, LitProxies { proxies, irradiance: None }, lighting, params, tables)
}

/// The proxies and the order-3 irradiance each re-radiates: `irradiance[i]` for proxy `i`
/// ([`crate::bounce::proxy_irradiance`] under [`crate::bounce::Bounce::Shadowed`]), or the
/// environment's `Lhat` for all when `None`.
#[derive(Clone, Copy, Debug)]
pub struct LitProxies<'a> {
    pub proxies: &'a [Proxy],
    pub irradiance: Option<&'a [[Vec3; 9]]>,
}

/// [`shade_point`] with each proxy's own re-radiated irradiance (`lit`).
///
/// # Panics
/// If `lit.irradiance` is given with another length than `lit.proxies`.
#[must_use]
pub fn shade_point_lit(
    p: Vec3,
    n: Vec3,
    object: ObjectId,
    lit: LitProxies<'_>,
    lighting: &Lighting,
    params: &ShadeParams,
    tables: &ShadingTables,
) -> PointShade {
    if let Some(irradiance) = lit.irradiance {
        assert_eq!(irradiance.len(), lit.proxies.len(), "one irradiance per proxy");
    }
    let mut log_sum = [0.0f32; 16];
    let mut shadowing = 0usize;
    let mut indirect_sum = Vec3::ZERO;
    let mut omega_sum = 0.0f32;
    let mut outside = 0.0f32;
    let mut ground_log = 0.0f32;
    for (i, proxy) in lit.proxies.iter().enumerate() {
        let lhat = lit.irradiance.map_or(lighting.irradiance(), |l| &l[i]);
        if let Some(g) = lighting.ground() {
            if in_sphere_of_influence(p, proxy.center, proxy.radius, params.eta_indirect) {
                ground_log += g.shadow_log(p, n, proxy.center, proxy.radius);
            }
        }
        let Some(view) = proxy_view(p, n, object, proxy, params) else { continue };
        let (dir, alpha) = (view.dir, view.alpha);
        if view.in_shadow {
            let zh = tables.log_visibility.sample(alpha);
            let rotated = rotate_zh4(zh, dir);
            for k in 0..16 {
                log_sum[k] += rotated[k];
            }
            shadowing += 1;
        }
        if view.in_indirect {
            let v = tables.visibility.sample(alpha);
            let g = CLAMPED_COSINE_ZH3.map(|x| x as f32);
            let omega = match params.normalization {
                Normalization::SolidAngle => SQRT_4PI as f32 * v[0],
                Normalization::Projected => zh3_dot_rotated(&v, &g, dir.dot(n)),
            };
            omega_sum += omega;
            if !view.in_shadow {
                outside += omega;
            }
            let radiance_dot_h = match params.indirect {
                IndirectOperator::Off => Vec3::ZERO,
                IndirectOperator::Point => {
                    let b = band_sums(lhat, dir);
                    (b[0] - b[1] + b[2]) * zh3_dot_rotated(&v, &g, dir.dot(n))
                }
                IndirectOperator::Averaged => {
                    let b = band_sums(lhat, dir);
                    let dz = d_paper_fit(alpha);
                    let k = b[0] * (BAND_FACTORS[0] as f32 * dz[0])
                        + b[1] * (BAND_FACTORS[1] as f32 * dz[1])
                        + b[2] * (BAND_FACTORS[2] as f32 * dz[2]);
                    k * zh3_dot_rotated(&v, &g, dir.dot(n))
                }
                IndirectOperator::Exact => exact_indirect(&tables.exact_m.sample(alpha), lhat, dir, n),
            };
            indirect_sum += proxy.albedo * std::f32::consts::FRAC_1_PI * radiance_dot_h;
        }
    }
    let occlusion = if shadowing > 0 {
        crate::exp::exp_hyb16(&log_sum, params.exp_squarings, &tables.ol)
    } else {
        one16()
    };
    let far = clusters_for(params, lit.proxies, lit.irradiance, lighting.irradiance(), Grouping::Objects);
    finish_impl! { PointShade, clamped_cosine16, one16, direct_terms, xi, xi_projected, SQRT_4PI as f32,
    log_sum, occlusion, indirect_sum, (omega_sum, outside), n, lighting, params,
    lighting.ground_irradiance(n) * ground_log.exp(), far_field(p, n, &far, lighting.sky_sh()) }
}

/// [`shade_point`]'s algorithm in f64 on the same tables ([`Lut::sample_f64`]).
#[must_use]
pub fn shade_point_f64(
    p: DVec3,
    n: DVec3,
    object: ObjectId,
    proxies: &[Proxy],
    lighting: &Lighting,
    params: &ShadeParams,
    tables: &ShadingTables,
) -> PointShadeF64 {
    let lhat = lighting.irradiance_f64();
    let mut log_sum = [0.0f64; 16];
    let mut shadowing = 0usize;
    let mut indirect_sum = DVec3::ZERO;
    let mut omega_sum = 0.0f64;
    let mut outside = 0.0f64;
    let mut ground_log = 0.0f64;
    for proxy in proxies {
        if let Some(g) = lighting.ground() {
            let (c, r) = (proxy.center.as_dvec3(), f64::from(proxy.radius));
            if in_sphere_of_influence_f64(p, c, r, f64::from(params.eta_indirect)) {
                ground_log += g.shadow_log_f64(p, n, c, r);
            }
        }
        let Some(view) = proxy_view_f64(p, n, object, proxy, params) else { continue };
        if view.in_shadow {
            let rotated = rotate_zh4_f64(&tables.log_visibility.sample_f64(view.alpha), view.dir);
            for k in 0..16 {
                log_sum[k] += rotated[k];
            }
            shadowing += 1;
        }
        if view.in_indirect {
            let v = tables.visibility.sample_f64(view.alpha);
            let omega = match params.normalization {
                Normalization::SolidAngle => SQRT_4PI * v[0],
                Normalization::Projected => zh_dot_rotated(&v, view.dir, &CLAMPED_COSINE_ZH3, n),
            };
            omega_sum += omega;
            if !view.in_shadow {
                outside += omega;
            }
            let radiance_dot_h =
                radiance_dot_h_f64(params.indirect, &lhat, &view, n, &v, d_paper_fit_f64, |a| {
                    tables.exact_m.sample_f64(a)
                });
            indirect_sum += proxy.albedo.as_dvec3() * std::f64::consts::FRAC_1_PI * radiance_dot_h;
        }
    }
    let occlusion =
        if shadowing > 0 { exp_hyb16_f64(&log_sum, params.exp_squarings, &tables.ol) } else { one16_f64() };
    let far = clusters_for(params, proxies, None, lighting.irradiance(), Grouping::Objects);
    finish_impl! { PointShadeF64, clamped_cosine16_f64, one16_f64, direct_terms_f64, xi_f64, xi_projected_f64, SQRT_4PI,
    log_sum, occlusion, indirect_sum, (omega_sum, outside), n, lighting, params,
    lighting.ground_irradiance_f64(n) * ground_log.exp(), far_field_f64(p, n, &far, lighting.sky_sh()) }
}

/// Exact-visibility reference (f64): [`shade_point_f64`]'s oracle and rules, but `O_p =
/// prod_i (1 - cap_i)` by order-4 products of the exact rotated caps (no log, exponential or
/// tables), `V_i` the exact cap, `omega_i` by eq. 2, and exact operators per proxy (eq. 13;
/// averaging with [`crate::indirect::d_exact`]; `M` by quadrature). No smooth clamping (pass
/// large `eta` to include every proxy): what remains is the SH truncation and the proxies.
#[must_use]
pub fn shade_point_exact(
    p: DVec3,
    n: DVec3,
    object: ObjectId,
    proxies: &[Proxy],
    lighting: &Lighting,
    params: &ShadeParams,
) -> PointShadeF64 {
    let lhat = lighting.irradiance_f64();
    let mut occlusion = one16_f64();
    let mut indirect_sum = DVec3::ZERO;
    let mut omega_sum = 0.0f64;
    let mut outside = 0.0f64;
    let mut ground_log = 0.0f64;
    for proxy in proxies {
        if let Some(g) = lighting.ground() {
            let (c, r) = (proxy.center.as_dvec3(), f64::from(proxy.radius));
            if in_sphere_of_influence_f64(p, c, r, f64::from(params.eta_indirect)) {
                ground_log += g.shadow_log_f64(p, n, c, r);
            }
        }
        let Some(view) = proxy_view_f64(p, n, object, proxy, params) else { continue };
        if view.in_shadow {
            let cap = sphere_visibility_zh(4, view.alpha);
            let env = [SQRT_4PI - cap[0], -cap[1], -cap[2], -cap[3]];
            occlusion = mul16_f64(&occlusion, &rotate_zh4_f64(&env, view.dir));
        }
        if view.in_indirect {
            let cap = sphere_visibility_zh(3, view.alpha);
            let v = [cap[0], cap[1], cap[2]];
            let omega = match params.normalization {
                Normalization::SolidAngle => solid_angle(view.alpha),
                Normalization::Projected => zh_dot_rotated(&v, view.dir, &CLAMPED_COSINE_ZH3, n),
            };
            omega_sum += omega;
            if !view.in_shadow {
                outside += omega;
            }
            let radiance_dot_h =
                radiance_dot_h_f64(params.indirect, &lhat, &view, n, &v, d_exact, exact_operator_packed);
            indirect_sum += proxy.albedo.as_dvec3() * std::f64::consts::FRAC_1_PI * radiance_dot_h;
        }
    }
    let far = clusters_for(params, proxies, None, lighting.irradiance(), Grouping::Proxies);
    finish_impl! { PointShadeF64, clamped_cosine16_f64, one16_f64, direct_terms_f64, xi_f64, xi_projected_f64, SQRT_4PI,
    [0.0; 16], occlusion, indirect_sum, (omega_sum, outside), n, lighting, params,
    lighting.ground_irradiance_f64(n) * ground_log.exp(), far_field_f64(p, n, &far, lighting.sky_sh()) }
}

#[cfg(test)]
mod tests;
