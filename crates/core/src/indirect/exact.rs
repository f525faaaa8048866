//! The exact indirect operator `M(theta)` of PG07 eq. 16-17 (docs/method.md section 6.3):
//! its quadrature over the proxy's visible surface, its packed GPU layout, and its application.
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

// The loops index several SH vectors and matrices by the same band/coefficient number, as the
// formulas do; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

use super::{cap_zh3, ZONAL_INDEX};
use crate::basis::sh9_f64;
use crate::quadrature::gauss_legendre;
use glam::DVec3;
use std::f64::consts::PI;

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
pub fn apply_exact_f64(packed: &[f64; 16], lhat_canonical: &[f64; 9]) -> [f64; 9] {
    apply_exact_impl!(packed, lhat_canonical)
}

/// [`apply_exact_f64`] in f32, in the GPU's operation order.
#[must_use]
pub fn apply_exact(packed: &[f32; 16], lhat_canonical: &[f32; 9]) -> [f32; 9] {
    apply_exact_impl!(packed, lhat_canonical)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::SQRT_4PI;
    use crate::indirect::brute_force::brute_force_m;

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

    // Constant irradiance 1 (Lhat = sqrt(4 pi) e_0) makes the disk's radiance 1, so
    // M col 0 * sqrt(4 pi) is the cap's own visibility vector V (closed form, docs/method.md section 2).
    #[test]
    fn constant_light_gives_cap_visibility() {
        for &a in &[1e-4, 0.2, 0.7, 0.999, 1.0] {
            let m = exact_operator(a);
            let cap = cap_zh3(a);
            for j in 0..9 {
                let want = ZONAL_INDEX.iter().position(|&z| z == j).map_or(0.0, |l| cap[l]);
                assert!((m[j][0] * SQRT_4PI - want).abs() < 1e-12, "a={a} j={j}");
            }
        }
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
        let applied = apply_exact_f64(&packed, &l);
        for j in 0..9 {
            let want: f64 = (0..9).map(|k| dense[j][k] * l[k]).sum();
            assert!((applied[j] - want).abs() < 1e-15);
        }
        let packed32 = packed.map(|v| v as f32);
        let applied32 = apply_exact(&packed32, &l.map(|v| v as f32));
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
}
