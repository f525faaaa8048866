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
//!
//! **Integration over the visible surface.** In `s` the integrands have a square-root
//! singularity at the cap's edge (`q` moves infinitely fast there). We integrate over the
//! sphere's surface instead: with outward normal `n`, `u = -n_z`, the visible part is
//! `u in (a, 1]`, the ray length is `rho = |q - p| = sqrt(1 + a^2 - 2 a u)` and
//! `ds = a^2 (u - a) / rho^3 dA_n`. Near `u = 1` and `a -> 1` the factor `rho^-3` is sharply
//! peaked, so we substitute `w = 1 - u = (1-a)^2/(2a) (e^z - 1)`, which makes
//! `rho = (1 - a) e^{z/2}` and
//! `integral_cap F ds = 2 pi a / (2 (1 - a)) integral_0^Z (1 - a - w) e^{-z/2} F dz`,
//! `Z = ln((1 + a)/(1 - a))`, for `F` averaged over azimuth. Every order-3 integrand is then
//! an entire function of `z` and composite Gauss-Legendre converges geometrically.
//!
//! **D in closed form.** Substituting `t = rho` turns the `D` integral into one of a Laurent
//! polynomial in `t`; the result (reconstructed from PG07's garbled formula, with
//! `d = csc(theta)`, `dbar = sqrt(d^2 - 1)`) is
//! `D_0 = 1/(2 sqrt(pi))`,
//! `D_1 = -sqrt(3) (2d^3 - 2d^2 dbar - dbar + 1) / (6 sqrt(pi) d (d - dbar))`,
//! `D_2 = sqrt(5) (6d^5 - 6d^4 dbar - 3d^2 dbar - dbar + 4) / (20 sqrt(pi) d^2 (d - dbar))`.
//! These cancel badly for small `theta`; with `a = sin(theta)`, `c = cos(theta)` they equal
//! the well-conditioned forms [`d_exact`] evaluates:
//! `D_1 = -sqrt(3)/(6 sqrt(pi)) (1 + c + a + a/(1 + c))`,
//! `D_2 = sqrt(5)/(20 sqrt(pi)) (4a(1 + c) - c(1 + c) + 3(2 + c)/(1 + c))`.
//!
//! **Sign convention.** Only `m = 0` coefficients enter `D`, and the Condon-Shortley phase does
//! not touch them, so the project's basis and PG07's agree: `D_1 < 0` because the visible side
//! of the proxy faces `-z` (towards `p`). PG07's polynomial fits ([`d_paper_fit`]) match
//! [`d_exact`] with these signs, to their stated accuracy.

// The loops index several SH vectors and matrices by the same band/coefficient number, as the
// formulas do; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

use crate::basis::sh9_f64;
use crate::quadrature::gauss_legendre;
use crate::zonal::sphere_visibility_zh;
use glam::DVec3;
use std::f64::consts::PI;

/// SH order of indirect light (9 coefficients).
pub const INDIRECT_ORDER: usize = 3;

/// Index of `(l, 0)` for bands 0-2.
const ZONAL_INDEX: [usize; 3] = [0, 2, 6];

/// Order-3 clamped-cosine ZH `g_l` (NOTES.md section 8): `[sqrt(pi)/2, sqrt(pi/3), sqrt(5 pi)/8]`.
pub const CLAMPED_COSINE_ZH3: [f64; 3] =
    [0.886_226_925_452_758, 1.023_326_707_946_488_5, 0.495_415_912_200_751_66];

/// `sqrt(4 pi / (2l + 1))` for `l = 0, 1, 2`: the factor of PG07 eq. 7-8.
pub const ZH_ROTATION_SCALE3: [f64; 3] =
    [3.544_907_701_811_032, 2.046_653_415_892_977, 1.585_330_919_042_404_3];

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

/// `D(theta)` of PG07 eq. 14 (order-3 ZH, coefficients `D_0, D_1, D_2` of `y_00, y_10, y_20`),
/// in closed form (module doc), from `sin(theta)`, clamped to `[0, 1]`. At `a = 0` it is the
/// limit `(y00, -2/3 sqrt(3/4pi), 1/4 sqrt(5/4pi))`: a vanishing proxy still shows a whole
/// hemisphere of normals, cosine-weighted.
#[must_use]
pub fn d_exact(sin_theta: f64) -> [f64; 3] {
    let a = sin_theta.clamp(0.0, 1.0);
    let c = (1.0 - a * a).sqrt();
    let sqrt_pi = PI.sqrt();
    [
        0.5 / sqrt_pi,
        -(3.0f64.sqrt() / (6.0 * sqrt_pi)) * (1.0 + c + a + a / (1.0 + c)),
        (5.0f64.sqrt() / (20.0 * sqrt_pi))
            * (4.0 * a * (1.0 + c) - c * (1.0 + c) + 3.0 * (2.0 + c) / (1.0 + c)),
    ]
}

/// PG07's polynomial fit of `D` (section 5), `a = sin(theta)`:
/// `D_0 = 0.28209`, `D_1 = 0.08432 a^2 - 0.25073 a - 0.32494`,
/// `D_2 = -0.22230 a^3 + 0.22502 a^2 + 0.47398 a + 0.15950`.
#[must_use]
pub fn d_paper_fit(sin_theta: f64) -> [f64; 3] {
    let a = sin_theta;
    [0.28209, (0.08432 * a - 0.25073) * a - 0.32494, ((-0.22230 * a + 0.22502) * a + 0.47398) * a + 0.15950]
}

/// [`d_paper_fit`] in f32, as the GPU evaluates it (same Horner order).
#[must_use]
pub fn d_paper_fit_f32(sin_theta: f32) -> [f32; 3] {
    let a = sin_theta;
    [0.28209, (0.08432 * a - 0.25073) * a - 0.32494, ((-0.22230 * a + 0.22502) * a + 0.47398) * a + 0.15950]
}

/// Relative squared error of PG07's fits of `D_1` and `D_2`, as fractions (not percent):
/// `integral_0^1 ((D_l(a) - fit_l(a)) / D_l(a))^2 da`, the mean over `sin(theta)` uniform in
/// `(0, 1]` (64-node Gauss-Legendre; the integrand is smooth and `D_l` never vanishes).
/// PG07 states 0.00016% and 0.00064%; this measure reproduces both to 2% (a grid mean with
/// 100 samples gives 0.00018% and 0.00063%, so the exact sampling the authors used matters
/// at that level).
#[must_use]
pub fn d_fit_relative_squared_error() -> [f64; 2] {
    let (x, w) = gauss_legendre(64);
    let mut err = [0.0; 2];
    for (x, w) in x.iter().zip(&w) {
        let a = 0.5 * (x + 1.0);
        let (exact, fit) = (d_exact(a), d_paper_fit(a));
        for l in 1..3 {
            let r = (exact[l] - fit[l]) / exact[l];
            err[l - 1] += 0.5 * w * r * r;
        }
    }
    err
}

/// One node of the canonical-frame cap integral, on the azimuth `phi = 0`: direction `s`
/// from `p`, outward normal `n` of the hit point, and the weight that integrates a function
/// constant in azimuth (it includes the `2 pi` of the azimuth).
struct CapNode {
    s: DVec3,
    n: DVec3,
    weight: f64,
}

/// Panel width in `z` of the composite rule, and nodes per panel. The `e^{+-z/2}`, `e^{z}`
/// factors of the order-3 integrands vary by at most `e^{0.75}` per panel, where 16 nodes are
/// exact to rounding (tests check 1e-12 against a direct integral over `s`).
const PANEL_WIDTH: f64 = 0.75;
const PANEL_NODES: usize = 16;

/// Quadrature nodes over the visible surface (module doc) for `0 < a < 1`.
fn cap_nodes(a: f64) -> Vec<CapNode> {
    let one_minus_a = 1.0 - a;
    // Z = ln((1 + a)/(1 - a)) and w(z) = (1-a)^2/(2a) expm1(z), without cancellation at a -> 0.
    let z_max = (2.0 * a / one_minus_a).ln_1p();
    let w_scale = one_minus_a * one_minus_a / (2.0 * a);
    let prefactor = PI * a / one_minus_a;
    let panels = ((z_max / PANEL_WIDTH).ceil() as usize).max(1);
    let h = z_max / panels as f64;
    let (x, wx) = gauss_legendre(PANEL_NODES);
    let mut nodes = Vec::with_capacity(panels * PANEL_NODES);
    for panel in 0..panels {
        for (x, wx) in x.iter().zip(&wx) {
            let z = h * (panel as f64 + 0.5 * (x + 1.0));
            let w = w_scale * z.exp_m1();
            let u = 1.0 - w;
            let sin_beta = (w * (2.0 - w)).max(0.0).sqrt();
            let rho = one_minus_a * (0.5 * z).exp();
            let n = DVec3::new(sin_beta, 0.0, -u);
            // q - p = (0, 0, 1) + a n, with 1 - a u = 1 - a + a w.
            let s = DVec3::new(a * sin_beta / rho, 0.0, (one_minus_a + a * w) / rho);
            let weight = prefactor * (one_minus_a - w).max(0.0) * (-0.5 * z).exp() * 0.5 * h * wx;
            nodes.push(CapNode { s, n, weight });
        }
    }
    nodes
}

/// The exact operator's blocks (PG07 eq. 16). By symmetry about `z` and the mirror `y -> -y`,
/// `M` couples only equal `m`, and the `(l, m)`, `(l', m)` entry equals the `(l, -m)`,
/// `(l', -m)` one. `m0[j][k]` couples bands `j, k` at `m = 0`; `m1[j-1][k-1]` bands
/// `j, k in {1, 2}` at `|m| = 1`; `m2` band 2 at `|m| = 2`.
struct ExactBlocks {
    m0: [[f64; 3]; 3],
    m1: [[f64; 2]; 2],
    m2: f64,
}

/// Indices of `(l, +1)` and `(l, +2)` (the cosine-type functions, nonzero at `phi = 0`).
const COS1_INDEX: [usize; 2] = [3, 7];
const COS2_INDEX: usize = 8;

fn exact_blocks(sin_theta: f64) -> ExactBlocks {
    let a = sin_theta;
    let mut b = ExactBlocks { m0: [[0.0; 3]; 3], m1: [[0.0; 2]; 2], m2: 0.0 };
    if a.is_nan() || a <= 0.0 {
        return b;
    }
    if a >= 1.0 {
        // p on the sphere: the cap is the hemisphere s_z > 0 and every ray hits p itself, so
        // qhat = -z and M_jk = cap_j(pi/2) y_k(-z) (the a -> 1 limit of the integral).
        let cap = cap_zh3(1.0);
        let y_down = sh9_f64(DVec3::NEG_Z);
        for j in 0..3 {
            for k in 0..3 {
                b.m0[j][k] = cap[j] * y_down[ZONAL_INDEX[k]];
            }
        }
        return b;
    }
    for node in cap_nodes(a) {
        let (ys, yn) = (sh9_f64(node.s), sh9_f64(node.n));
        for j in 0..3 {
            for k in 0..3 {
                b.m0[j][k] += node.weight * ys[ZONAL_INDEX[j]] * yn[ZONAL_INDEX[k]];
            }
        }
        // cos^2(m phi) averages to 1/2 over azimuth.
        let half = 0.5 * node.weight;
        for j in 0..2 {
            for k in 0..2 {
                b.m1[j][k] += half * ys[COS1_INDEX[j]] * yn[COS1_INDEX[k]];
            }
        }
        b.m2 += half * ys[COS2_INDEX] * yn[COS2_INDEX];
    }
    b
}

/// Packs the blocks: `[0..9)` the `m = 0` block row-major (row = output band `l = 0, 1, 2`,
/// column = input band); `[9..13)` the `|m| = 1` block row-major over bands `1, 2`; `[13]` the
/// `|m| = 2` entry; `[14], [15]` zero (padding to a `vec4` multiple for the GPU).
fn pack(b: &ExactBlocks) -> [f64; 16] {
    let mut p = [0.0; 16];
    for j in 0..3 {
        for k in 0..3 {
            p[3 * j + k] = b.m0[j][k];
        }
    }
    for j in 0..2 {
        for k in 0..2 {
            p[9 + 2 * j + k] = b.m1[j][k];
        }
    }
    p[13] = b.m2;
    p
}

/// The exact order-3 operator `M(theta)` of PG07 eq. 16 in the canonical frame, as a dense
/// matrix `M[j][k]` (output coefficient `j`, input `k`), from `sin(theta)`: the radiance of
/// the proxy's visible disk, `I = M Lhat` for irradiance `Lhat` expressed in the canonical
/// frame (times `rho/pi` for albedo `rho`). Zero for `a <= 0`; at `a >= 1` the limit where
/// `p` lies on the sphere.
#[must_use]
pub fn exact_operator(sin_theta: f64) -> [[f64; 9]; 9] {
    unpack_exact_operator(&exact_operator_packed(sin_theta))
}

/// [`exact_operator`] as its 14 distinct entries plus two zeros, the layout of the GPU table
/// `ShadingTables::exact_m`:
///
/// ```text
/// [ 0.. 9)  m = 0:   M[(j,0)][(k,0)] at 3 j + k,        j, k = 0, 1, 2
/// [ 9..13)  |m| = 1: M[(j,m)][(k,m)] at 9 + 2(j-1) + (k-1), j, k = 1, 2, same for m = +1, -1
/// [13]      |m| = 2: M[(2,m)][(2,m)], same for m = +2, -2
/// [14..16)  0
/// ```
#[must_use]
pub fn exact_operator_packed(sin_theta: f64) -> [f64; 16] {
    pack(&exact_blocks(sin_theta))
}

/// Expands the packed operator to the dense 9 x 9 matrix.
#[must_use]
pub fn unpack_exact_operator(packed: &[f64; 16]) -> [[f64; 9]; 9] {
    let mut m = [[0.0; 9]; 9];
    for j in 0..3 {
        for k in 0..3 {
            m[ZONAL_INDEX[j]][ZONAL_INDEX[k]] = packed[3 * j + k];
        }
    }
    for j in 0..2 {
        for k in 0..2 {
            let v = packed[9 + 2 * j + k];
            // (l, +1) at l*l + l + 1, (l, -1) at l*l + l - 1.
            m[COS1_INDEX[j]][COS1_INDEX[k]] = v;
            m[COS1_INDEX[j] - 2][COS1_INDEX[k] - 2] = v;
        }
    }
    m[8][8] = packed[13];
    m[4][4] = packed[13];
    m
}

macro_rules! apply_exact_impl {
    ($packed:expr, $l:expr) => {{
        let (p, l) = ($packed, $l);
        let mut out = [0.0; 9];
        for j in 0..3 {
            out[ZONAL_INDEX[j]] = p[3 * j] * l[0] + p[3 * j + 1] * l[2] + p[3 * j + 2] * l[6];
        }
        // |m| = 1: input bands (1, 2) at (3, 7) for m = +1 and (1, 5) for m = -1.
        out[3] = p[9] * l[3] + p[10] * l[7];
        out[7] = p[11] * l[3] + p[12] * l[7];
        out[1] = p[9] * l[1] + p[10] * l[5];
        out[5] = p[11] * l[1] + p[12] * l[5];
        out[8] = p[13] * l[8];
        out[4] = p[13] * l[4];
        out
    }};
}

/// `M Lhat` with the packed operator, in the canonical frame (PG07 eq. 17 without the
/// rotations). The rotations need not be undone: SH rotations are orthogonal, so
/// `(R^-1 M R Lhat) . H(N) = (M R Lhat) . (R H(N)) = (M R Lhat) . H(R N)` and the GPU rotates
/// only `Lhat` (by any rotation `R` taking `dhat_i` to +z: `M` commutes with rotations about
/// z) and evaluates the clamped cosine directly at the rotated normal `R N`.
#[must_use]
pub fn apply_exact(packed: &[f64; 16], lhat_canonical: &[f64; 9]) -> [f64; 9] {
    apply_exact_impl!(packed, lhat_canonical)
}

/// [`apply_exact`] in f32, in the GPU's operation order.
#[must_use]
pub fn apply_exact_f32(packed: &[f32; 16], lhat_canonical: &[f32; 9]) -> [f32; 9] {
    apply_exact_impl!(packed, lhat_canonical)
}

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
        let l = (k as f64).sqrt() as usize;
        ZH_ROTATION_SCALE3[l] * CLAMPED_COSINE_ZH3[l]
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

/// Solid angles below this (steradians) count as no proxy in [`xi`]: there is then no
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
pub fn xi(occlusion_dc: f64, omega_sum: f64) -> f64 {
    if omega_sum.is_nan() || omega_sum < XI_MIN_OMEGA {
        return 1.0;
    }
    let sqrt_4pi = ZH_ROTATION_SCALE3[0];
    ((sqrt_4pi - occlusion_dc) * sqrt_4pi / omega_sum).clamp(0.0, 1.0)
}

/// [`xi`] in f32, as the GPU computes it.
#[must_use]
pub fn xi_f32(occlusion_dc: f32, omega_sum: f32) -> f32 {
    if omega_sum.is_nan() || omega_sum < XI_MIN_OMEGA as f32 {
        return 1.0;
    }
    let sqrt_4pi = ZH_ROTATION_SCALE3[0] as f32;
    ((sqrt_4pi - occlusion_dc) * sqrt_4pi / omega_sum).clamp(0.0, 1.0)
}

/// Dot product of two order-3 ZH vectors rotated to unit axes `a` and `b` (PG07 eq. 8), f32,
/// from `cos_angle = a . b`: by the addition theorem
/// `rot(g, a) . rot(h, b) = sum_l g_l h_l P_l(a . b)` (the f64 form is
/// [`crate::zonal::zh_dot_rotated`]). The shader uses it for `V_i . H(N)`.
#[must_use]
pub fn zh3_dot_rotated_f32(g: &[f32; 3], h: &[f32; 3], cos_angle: f32) -> f32 {
    let c = cos_angle;
    g[0] * h[0] + g[1] * h[1] * c + g[2] * h[2] * (1.5 * c * c - 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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

    fn brute_force_m(a: f64) -> ([[f64; 9]; 9], [f64; 3], f64) {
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

    // The brute-force rule has 200 Gauss nodes on a smooth integrand (c >= 0.14 here keeps
    // s_z = sqrt(c^2 + tau^2) away from its branch point), so both sides are accurate to
    // ~1e-13; 1e-11 leaves room for rounding in 2400-term sums.
    #[test]
    fn exact_operator_matches_brute_force_integral() {
        for &a in &[0.01, 0.1, 0.35, 0.6, 0.8, 0.9, 0.99] {
            let (brute, _, _) = brute_force_m(a);
            let m = exact_operator(a);
            for j in 0..9 {
                for k in 0..9 {
                    assert!(
                        (m[j][k] - brute[j][k]).abs() < 1e-11,
                        "a={a} M[{j}][{k}]: {} vs {}",
                        m[j][k],
                        brute[j][k]
                    );
                }
            }
        }
    }

    // Closed form against the brute-force average of y(qhat): same accuracy argument.
    #[test]
    fn d_exact_matches_brute_force_integral() {
        for &a in &[0.01, 0.1, 0.35, 0.6, 0.8, 0.9, 0.99] {
            let (_, d, omega) = brute_force_m(a);
            assert!((omega - solid_angle(a)).abs() < 1e-12 * solid_angle(a).max(1.0));
            let exact = d_exact(a);
            for l in 0..3 {
                assert!((exact[l] - d[l]).abs() < 1e-11, "a={a} D{l}: {} vs {}", exact[l], d[l]);
            }
        }
    }

    // D_k omega = integral y_k(qhat) = M[0][k] / y00, and omega = 4 pi M[0][0]: the surface
    // quadrature against the closed form, over the whole range including a -> 0 and a -> 1
    // where the brute-force rule is poor. Rounding only: 1e-12.
    #[test]
    fn d_exact_is_row_zero_of_exact_operator() {
        for &a in &[1e-6, 1e-3, 0.05, 0.5, 0.95, 0.999, 1.0 - 1e-9] {
            let m = exact_operator(a);
            let omega = 4.0 * PI * m[0][0];
            assert!((omega - solid_angle(a)).abs() < 1e-12 * solid_angle(a), "a={a}: omega {omega}");
            let d = d_exact(a);
            for l in 0..3 {
                let from_m = m[0][ZONAL_INDEX[l]] / (ZH_ROTATION_SCALE3[0].recip() * omega);
                assert!((from_m - d[l]).abs() < 1e-12, "a={a} D{l}: {from_m} vs {}", d[l]);
            }
        }
    }

    // Constant irradiance 1 (Lhat = sqrt(4 pi) e_0) makes the disk's radiance 1, so
    // M col 0 * sqrt(4 pi) is the cap's own visibility vector V (closed form, NOTES.md 7).
    #[test]
    fn constant_light_gives_cap_visibility() {
        for &a in &[1e-4, 0.2, 0.7, 0.999, 1.0] {
            let m = exact_operator(a);
            let cap = cap_zh3(a);
            for j in 0..9 {
                let want = ZONAL_INDEX.iter().position(|&z| z == j).map_or(0.0, |l| cap[l]);
                assert!((m[j][0] * ZH_ROTATION_SCALE3[0] - want).abs() < 1e-12, "a={a} j={j}");
            }
        }
    }

    // Limits: a -> 0 gives (y00, -2/3 y10(z), 1/4 sqrt(5/4pi)), a = 1 gives y(-z).
    #[test]
    fn d_exact_limits() {
        let n1 = (3.0 / (4.0 * PI)).sqrt();
        let n2 = (5.0 / (4.0 * PI)).sqrt();
        let d0 = d_exact(0.0);
        assert!((d0[1] + 2.0 / 3.0 * n1).abs() < 1e-15 && (d0[2] - 0.25 * n2).abs() < 1e-15);
        let d1 = d_exact(1.0);
        assert!((d1[1] + n1).abs() < 1e-15 && (d1[2] - n2).abs() < 1e-15);
        // The a -> 1 quadrature joins the closed-form limit used at a = 1 (continuity of M).
        let (near, at) = (exact_operator(1.0 - 1e-10), exact_operator(1.0));
        for j in 0..9 {
            for k in 0..9 {
                assert!((near[j][k] - at[j][k]).abs() < 1e-4, "M[{j}][{k}] jumps at a = 1");
            }
        }
    }

    // PG07 states relative squared errors of 0.00016% (D1) and 0.00064% (D2), to two
    // significant digits. Their exact sampling of sin(theta) is unknown and moves the number
    // by a few percent (module doc of d_fit_relative_squared_error), so we require agreement
    // within 10%: a wrong sign, band or convention changes it by orders of magnitude.
    #[test]
    fn paper_fit_errors_match_paper() {
        let [e1, e2] = d_fit_relative_squared_error();
        assert!((e1 * 100.0 / 0.00016 - 1.0).abs() < 0.1, "D1: {}%", e1 * 100.0);
        assert!((e2 * 100.0 / 0.00064 - 1.0).abs() < 0.1, "D2: {}%", e2 * 100.0);
        // And pointwise: the fits stay within 0.006 of D (their worst point is a = 0 or 1).
        for k in 0..=1000 {
            let a = k as f64 / 1000.0;
            let (d, f) = (d_exact(a), d_paper_fit(a));
            assert!((d[0] - f[0]).abs() < 1e-5);
            assert!((d[1] - f[1]).abs() < 0.003 && (d[2] - f[2]).abs() < 0.006, "a={a}");
        }
    }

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

    // The shader's point and averaged paths use the zonal dot; M must agree on the dense
    // matrix form of the same identity: (A Lhat) . H = k (V . H).
    #[test]
    fn packing_round_trips_and_apply_matches_dense() {
        let a = 0.43;
        let packed = exact_operator_packed(a);
        assert_eq!(packed[14], 0.0);
        assert_eq!(packed[15], 0.0);
        let dense = unpack_exact_operator(&packed);
        let l: [f64; 9] = std::array::from_fn(|k| (k as f64 * 0.7).sin() + 0.3);
        let applied = apply_exact(&packed, &l);
        for j in 0..9 {
            let want: f64 = (0..9).map(|k| dense[j][k] * l[k]).sum();
            assert!((applied[j] - want).abs() < 1e-15);
        }
        let packed32 = packed.map(|v| v as f32);
        let applied32 = apply_exact_f32(&packed32, &l.map(|v| v as f32));
        for j in 0..9 {
            assert!((f64::from(applied32[j]) - applied[j]).abs() < 1e-6);
        }
    }

    // Structural zeros: the brute-force full matrix couples only equal m, and +-m blocks agree.
    #[test]
    fn exact_operator_is_block_diagonal_in_m() {
        let (brute, _, _) = brute_force_m(0.55);
        let m_of = |k: usize| {
            let l = (k as f64).sqrt() as i64;
            k as i64 - l * l - l
        };
        for j in 0..9 {
            for k in 0..9 {
                if m_of(j) != m_of(k) {
                    assert!(brute[j][k].abs() < 1e-12, "M[{j}][{k}] = {}", brute[j][k]);
                }
            }
        }
    }

    #[test]
    fn xi_guards_and_single_proxy() {
        assert_eq!(xi(0.0, 0.0), 1.0);
        assert_eq!(xi_f32(0.0, 0.0), 1.0);
        // One proxy with the exact visibility: O_0 = sqrt(4pi) - cap_0, omega = sqrt(4pi) cap_0.
        for &a in &[0.05, 0.5, 0.95] {
            let cap0 = cap_zh3(a)[0];
            let o0 = ZH_ROTATION_SCALE3[0] - cap0;
            assert!((xi(o0, solid_angle(a)) - 1.0).abs() < 1e-12);
            assert!((xi_f32(o0 as f32, solid_angle(a) as f32) - 1.0).abs() < 1e-5);
        }
        // More summed solid angle than the union covers: xi < 1; never above 1.
        assert!((xi(ZH_ROTATION_SCALE3[0] - 0.5, 2.0 * 0.5 * ZH_ROTATION_SCALE3[0]) - 0.5).abs() < 1e-12);
        assert_eq!(xi(0.0, 1e-3), 1.0);
    }

    #[test]
    fn constants_match_closed_forms() {
        let g = crate::zonal::clamped_cosine_zh(3);
        for l in 0..3 {
            assert!((CLAMPED_COSINE_ZH3[l] - g[l]).abs() < 1e-15);
            assert!((ZH_ROTATION_SCALE3[l] - crate::zonal::band_factor(l)).abs() < 1e-15);
        }
    }

    #[test]
    fn solid_angle_is_eq_2() {
        for &a in &[0.0, 1e-9, 0.3, 0.8, 1.0] {
            let want = 2.0 * PI * (1.0 - (1.0f64 - a * a).sqrt());
            assert!((solid_angle(a) - want).abs() < 1e-15 + 1e-9 * a * a);
        }
    }

    proptest! {
        // The f32 zonal dot against the f64 addition-theorem one: |terms| <= 1, so 1e-5.
        #[test]
        fn zh3_dot_f32_matches_zonal(t1 in 0.0..PI, p1 in 0.0..std::f64::consts::TAU, t2 in 0.0..PI, p2 in 0.0..std::f64::consts::TAU,
                                    g in proptest::array::uniform3(-1.0..1.0f64), h in proptest::array::uniform3(-1.0..1.0f64)) {
            let unit = |t: f64, p: f64| DVec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
            let (da, db) = (unit(t1, p1), unit(t2, p2));
            let want = crate::zonal::zh_dot_rotated(&g, da, &h, db);
            let got = zh3_dot_rotated_f32(&g.map(|v| v as f32), &h.map(|v| v as f32), da.dot(db) as f32);
            prop_assert!((f64::from(got) - want).abs() < 1e-5);
        }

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
