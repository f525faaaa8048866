//! The light the proxies re-radiate (PG07 section 5), unshadowed as in the paper or shadowed
//! (beyond it: PG07 section 7 leaves "shadowed and multiple-bounce indirect" open).
//! Derivation: docs/method.md section 6.6.
//!
//! PG07 lights every proxy with the unshadowed environment: a proxy point with normal `n`
//! has irradiance `Lhat(n)`, the same `Lhat` for every proxy. [`Bounce::Shadowed`] lights
//! proxy `i` with the environment as seen from its centre `c_i` instead:
//!
//! ```text
//! O_i   = exp*( sum_{j != i} rot(log V(alpha_ij), dhat_ij) ) * prod_planes H_plane   (order 4)
//! L_i   = O_i * L                                           (order-4 SH product, per channel)
//! Lhat_i = L_i conv g_cos                                   (order 3, PG07 eq. 7)
//! ```
//!
//! The first factor is PG07 eq. 4 evaluated at the centre with the same oracle
//! (`|c_i - c_j| < eta_shadow r_j`), tables and HYB exponential as a receiver, skipping the
//! proxies that contain `c_i` (a receiver inside a proxy is not shadowed by it either). Each
//! blocking plane multiplies by the order-4 indicator of its upper half-space, `H_plane`
//! (the hemisphere about the plane normal): an infinite ground below every proxy. The
//! products are truncated to order 4 (`product::mul16`), which for a constant environment
//! is exact.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::basis::{band_of, BAND_FACTORS};
use crate::exp::exp_hyb16;
use crate::indirect::CLAMPED_COSINE_ZH3;
use crate::product::mul16;
use crate::proxy::{Proxy, ShadeParams};
use crate::shader::Lighting;
use crate::shading_tables::ShadingTables;
use crate::zonal::{cap_zh, rotate_zh4};

/// How the proxies' re-radiated light is lit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bounce {
    /// PG07 section 5: every proxy re-radiates the unshadowed environment `Lhat`.
    #[default]
    Unshadowed,
    /// Each proxy re-radiates the environment seen from its centre, shadowed by the other
    /// proxies and the blocking planes ([`proxy_irradiance`]).
    Shadowed,
}

impl Bounce {
    /// Every model, in the order menus list them.
    pub const ALL: [Self; 2] = [Self::Unshadowed, Self::Shadowed];

    /// The name on the command line and in reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Unshadowed => "unshadowed",
            Self::Shadowed => "shadowed",
        }
    }
}

/// A plane that blocks the light from below for the shadowed bounce: the scene's ground,
/// taken as infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockingPlane {
    /// A point of the plane.
    pub point: Vec3,
    /// Unit normal, pointing to the lit side.
    pub normal: Vec3,
}

/// Per proxy, the order-3 irradiance SH `Lhat_i` it re-radiates under [`Bounce::Shadowed`]
/// (module doc), in the proxies' order. `tables` are the smoothly clamped tables the
/// shading uses (as for [`crate::shader::shade_point`]).
#[must_use]
pub fn proxy_irradiance(
    proxies: &[Proxy],
    planes: &[BlockingPlane],
    lighting: &Lighting,
    params: &ShadeParams,
    tables: &ShadingTables,
) -> Vec<[Vec3; 9]> {
    let hemisphere = cap_zh(4, 0.0);
    let hemisphere = [hemisphere[0], hemisphere[1], hemisphere[2], hemisphere[3]].map(|v| v as f32);
    let plane_visibility: Vec<[f32; 16]> = planes.iter().map(|p| rotate_zh4(hemisphere, p.normal)).collect();
    let radiance: [[f32; 16]; 3] = std::array::from_fn(|c| lighting.sh().map(|v| v[c]));
    proxies
        .iter()
        .enumerate()
        .map(|(i, proxy)| {
            let mut occlusion = centre_occlusion(i, proxy.center, proxies, params, tables);
            for h in &plane_visibility {
                occlusion = mul16(&occlusion, h);
            }
            let shadowed = radiance.map(|l| mul16(&occlusion, &l));
            std::array::from_fn(|k| {
                let scale = (BAND_FACTORS[band_of(k)] * CLAMPED_COSINE_ZH3[band_of(k)]) as f32;
                Vec3::new(shadowed[0][k], shadowed[1][k], shadowed[2][k]) * scale
            })
        })
        .collect()
}

/// `O_i` of the other proxies at `centre` (PG07 eq. 4): the exact 1 vector when none passes
/// the oracle.
fn centre_occlusion(
    i: usize,
    centre: Vec3,
    proxies: &[Proxy],
    params: &ShadeParams,
    tables: &ShadingTables,
) -> [f32; 16] {
    let mut log_sum = [0.0f32; 16];
    let mut shadowing = false;
    for (j, other) in proxies.iter().enumerate() {
        let d = other.center - centre;
        let distance = d.length();
        if j == i || distance <= other.radius || distance >= params.eta_shadow * other.radius {
            continue;
        }
        let rotated = rotate_zh4(tables.log_visibility.sample(other.radius / distance), d / distance);
        for (sum, v) in log_sum.iter_mut().zip(rotated) {
            *sum += v;
        }
        shadowing = true;
    }
    if shadowing {
        exp_hyb16(&log_sum, params.exp_squarings, &tables.ol)
    } else {
        let mut one = [0.0; 16];
        one[0] = BAND_FACTORS[0] as f32;
        one
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::log_visibility_zh;
    use crate::lut::Lut;
    use crate::ol::OlTable;
    use crate::project::project;
    use crate::quadrature::SphereQuadrature;
    use crate::NO_OBJECT;

    /// The log-visibility and OL tables as `proxygi_tables` generates them (unclamped); the
    /// others are not read here.
    fn tables() -> ShadingTables {
        ShadingTables {
            log_visibility: Lut::tabulate(0.0, 1.0, 256, |a| {
                let v = log_visibility_zh(4, a);
                [v[0], v[1], v[2], v[3]]
            }),
            visibility: Lut::tabulate(0.0, 1.0, 2, |_| [0.0; 3]),
            ol: OlTable::fit(4, 256).lut,
            exact_m: Lut::tabulate(0.0, 1.0, 2, |_| [0.0; 16]),
        }
    }

    fn proxy(center: Vec3, radius: f32) -> Proxy {
        Proxy { center, radius, albedo: Vec3::ONE, object: NO_OBJECT }
    }

    /// Constant radiance `c` (the DC coefficient `c sqrt(4 pi)`).
    fn constant_sky(c: f32) -> Lighting {
        let mut sh = [Vec3::ZERO; 16];
        sh[0] = Vec3::splat(c * BAND_FACTORS[0] as f32);
        Lighting::new(sh)
    }

    /// Alone and without planes a proxy re-radiates the environment's own `Lhat`: the
    /// product with the 1 vector is the identity.
    #[test]
    fn a_lone_proxy_sees_the_unshadowed_environment() {
        let mut sh = [Vec3::ZERO; 16];
        for (k, v) in sh.iter_mut().enumerate() {
            *v = Vec3::new(1.0, 0.5, -0.25) * (1.0 / (1.0 + k as f32));
        }
        let lighting = Lighting::new(sh);
        let params = ShadeParams::default();
        let got = proxy_irradiance(&[proxy(Vec3::Y, 0.5)], &[], &lighting, &params, &tables());
        for (g, want) in got[0].iter().zip(lighting.irradiance()) {
            assert!((*g - *want).abs().max_element() < 1e-5, "{g} vs {want}");
        }
    }

    /// Under a constant sky a ground plane leaves exactly the upper hemisphere: `Lhat_i` is
    /// the order-3 projection of `c [s.y >= 0]` convolved with the cosine, against f64
    /// quadrature of that indicator (independent of the ZH tables and products).
    #[test]
    fn a_ground_plane_blocks_the_lower_hemisphere() {
        let c = 2.0;
        let plane = BlockingPlane { point: Vec3::ZERO, normal: Vec3::Y };
        let params = ShadeParams::default();
        let got = proxy_irradiance(&[proxy(Vec3::Y, 0.5)], &[plane], &constant_sky(c), &params, &tables());
        let f =
            project(4, &SphereQuadrature::gauss(512, 1024), |s| if s.y >= 0.0 { f64::from(c) } else { 0.0 });
        for k in 0..9 {
            let l = band_of(k);
            let want = f[k] * BAND_FACTORS[l] * CLAMPED_COSINE_ZH3[l];
            assert!(
                (f64::from(got[0][k].x) - want).abs() < 2e-3 * f64::from(c),
                "k {k}: {} vs {want}",
                got[0][k].x
            );
        }
        // Facing up it keeps most of pi c; facing down it loses most.
        let up = crate::basis::sh9(Vec3::Y).iter().zip(&got[0]).map(|(y, l)| y * l.x).sum::<f32>();
        let down = crate::basis::sh9(-Vec3::Y).iter().zip(&got[0]).map(|(y, l)| y * l.x).sum::<f32>();
        assert!(up > 0.9 * std::f32::consts::PI * c && down < 0.2 * std::f32::consts::PI * c, "{up} {down}");
    }

    /// A second proxy above dims the first's sky by about its solid angle (SHEXP's one-blocker
    /// exponential reproduces `1 - cap` to a few percent), from above: the light left comes
    /// from below, so the coefficient of `y_1,-1 = -c y` turns positive; the lower proxy dims
    /// the upper one's sky from below in turn.
    #[test]
    fn a_proxy_above_shadows_the_one_below() {
        let params = ShadeParams::default();
        let (low, high) = (proxy(Vec3::ZERO, 0.5), proxy(Vec3::Y * 2.0, 1.0));
        let got = proxy_irradiance(&[low, high], &[], &constant_sky(1.0), &params, &tables());
        let unshadowed = constant_sky(1.0).irradiance()[0].x;
        let expected = |sin_theta: f64| {
            1.0 - crate::indirect::solid_angle(sin_theta) as f32 / (4.0 * std::f32::consts::PI)
        };
        let dimmed = got[0][0].x / unshadowed;
        assert!((dimmed - expected(0.5)).abs() < 0.03, "{dimmed} vs {}", expected(0.5));
        let dimmed = got[1][0].x / unshadowed;
        assert!((dimmed - expected(0.25)).abs() < 0.03, "{dimmed} vs {}", expected(0.25));
        assert!(got[0][1].x > 0.0 && got[1][1].x < 0.0, "{got:?}");
    }

    /// A proxy containing the centre does not shadow it (as a receiver inside a proxy).
    #[test]
    fn a_containing_proxy_is_skipped() {
        let params = ShadeParams::default();
        let got = proxy_irradiance(
            &[proxy(Vec3::ZERO, 0.2), proxy(Vec3::X * 0.1, 1.0)],
            &[],
            &constant_sky(1.0),
            &params,
            &tables(),
        );
        assert!((got[0][0] - constant_sky(1.0).irradiance()[0]).abs().max_element() < 1e-5, "{got:?}");
    }
}
