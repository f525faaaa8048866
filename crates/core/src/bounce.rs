//! The light the proxies re-radiate (PG07 section 5), unshadowed as in the paper or shadowed
//! (beyond it: PG07 section 7 leaves "shadowed and multiple-bounce indirect" open).
//! Derivation: docs/method.md section 6.6.
//!
//! PG07 lights every proxy with the unshadowed environment: a proxy point with normal `n`
//! has irradiance `Lhat(n)`, the same `Lhat` for every proxy. [`Bounce::Shadowed`] lights
//! proxy `i` with the environment as seen from its centre `c_i` instead:
//!
//! ```text
//! O_i    = exp*( sum_{j != i} rot(log V(alpha_ij), dhat_ij) )                 (order 4)
//! L_up   = P_4( L(s) prod_planes [s . m >= 0] )  (order 4, by quadrature, per lighting and ground)
//! Lhat_i = (O_i * L_up) conv g_cos                      (order-4 SH product, then order 3)
//! ```
//!
//! `O_i` is PG07 eq. 4 evaluated at the centre with the same oracle
//! (`|c_i - c_j| < eta_shadow r_j`), tables and HYB exponential as a receiver, skipping the
//! proxies that contain `c_i` (a receiver inside a proxy is not shadowed by it either).
//! `L_up` is the environment above the blocking planes (infinite grounds below every proxy):
//! the order-4 radiance cut at each plane's horizon and projected again, with a Gauss rule
//! over the first plane's upper hemisphere, exact for the band-limited integrand. Cutting by
//! an order-4 product with the truncated hemisphere instead would ring at the horizon and
//! halve a low sun. The remaining product is truncated to order 4 (`product::mul16`).

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::basis::{band_of, BAND_FACTORS};
use crate::exp::exp_hyb16;
use crate::ground::cut_below;
use crate::indirect::CLAMPED_COSINE_ZH3;
use crate::product::mul16;
use crate::proxy::{same_object, Proxy, ShadeParams};
use crate::shader::Lighting;
use crate::shading_tables::ShadingTables;
use crate::zonal::rotate_zh4;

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

crate::impl_choice!(Bounce {
    Unshadowed => ("unshadowed", "unshadowed (PG07)", "PG07 section 5: every proxy re-radiates the unshadowed environment."),
    Shadowed => ("shadowed", "shadowed by proxies and ground", "Each proxy re-radiates the environment seen from its centre, shadowed by the other proxies and the ground (docs/method.md 6.6)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(Bounce);

/// A plane that blocks the light from below for the shadowed bounce: the scene's ground,
/// taken as infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockingPlane {
    /// A point of the plane.
    pub point: Vec3,
    /// Unit normal, pointing to the lit side.
    pub normal: Vec3,
}

/// The environment above the blocking planes, `L_up` of the module doc, per colour channel.
/// It depends on the lighting and the planes only: make it once for them, not per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyAbovePlanes {
    radiance: [[f32; 16]; 3],
}

impl SkyAbovePlanes {
    /// `lighting`'s radiance cut at every plane's horizon, projected to order 4 again.
    #[must_use]
    pub fn new(lighting: &Lighting, planes: &[BlockingPlane]) -> Self {
        Self { radiance: above_planes(lighting, planes) }
    }
}

/// Per proxy, the order-3 irradiance SH `Lhat_i` it re-radiates under [`Bounce::Shadowed`]
/// (module doc), in the proxies' order, lit by `sky`. `tables` are the smoothly clamped
/// tables the shading uses (as for [`crate::shader::shade_point`]).
#[must_use]
pub fn proxy_irradiance(
    proxies: &[Proxy],
    sky: &SkyAbovePlanes,
    params: &ShadeParams,
    tables: &ShadingTables,
) -> Vec<[Vec3; 9]> {
    let radiance = &sky.radiance;
    proxies
        .iter()
        .enumerate()
        .map(|(i, proxy)| {
            let occlusion = centre_occlusion(i, proxy.center, proxies, params, tables);
            let shadowed = radiance.map(|l| mul16(&occlusion, &l));
            std::array::from_fn(|k| {
                let scale = (BAND_FACTORS[band_of(k)] * CLAMPED_COSINE_ZH3[band_of(k)]) as f32;
                Vec3::new(shadowed[0][k], shadowed[1][k], shadowed[2][k]) * scale
            })
        })
        .collect()
}

/// `L_up` (module doc) per channel: the order-4 radiance above every plane (the first cuts,
/// the others mask, [`cut_below`]); the radiance itself without planes, and the lighting's
/// own radiance where it is already seen from above the ground (`Lighting::ground`: the cut
/// sky plus the ground's reflected light, docs/method.md section 6.7).
fn above_planes(lighting: &Lighting, planes: &[BlockingPlane]) -> [[f32; 16]; 3] {
    let sum = match planes.first() {
        Some(first) if lighting.ground().is_none() => {
            let masks: Vec<Vec3> = planes[1..].iter().map(|p| p.normal).collect();
            cut_below(lighting.sh(), first.normal, &masks)
        }
        _ => *lighting.sh(),
    };
    std::array::from_fn(|c| sum.map(|v| v[c]))
}

/// `O_i` of the other proxies at `centre` (PG07 eq. 4): the exact 1 vector when none passes
/// the oracle. Proxies of the same object that overlap proxy `i` are skipped: with it they
/// are one surface (a character's limb is a chain of overlapping spheres), whose points see
/// the sky that the centre, buried among its neighbours, would not.
fn centre_occlusion(
    i: usize,
    centre: Vec3,
    proxies: &[Proxy],
    params: &ShadeParams,
    tables: &ShadingTables,
) -> [f32; 16] {
    let mut log_sum = [0.0f32; 16];
    let mut shadowing = false;
    let own = &proxies[i];
    for (j, other) in proxies.iter().enumerate() {
        let d = other.center - centre;
        let distance = d.length();
        let same_surface = same_object(own.object, other.object) && distance < own.radius + other.radius;
        if j == i || same_surface || distance <= other.radius || distance >= params.eta_shadow * other.radius
        {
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
    use crate::project::{eval_rgb, project};
    use crate::quadrature::SphereQuadrature;
    use crate::NO_OBJECT;
    use glam::DVec3;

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
        let got = proxy_irradiance(
            &[proxy(Vec3::Y, 0.5)],
            &SkyAbovePlanes::new(&lighting, &[]),
            &params,
            &tables(),
        );
        for (g, want) in got[0].iter().zip(lighting.irradiance()) {
            assert!((*g - *want).abs().max_element() < 1e-5, "{g} vs {want}");
        }
    }

    /// Under a constant sky a ground plane leaves exactly the upper hemisphere: `Lhat_i` is
    /// the order-3 projection of `c [s.y >= 0]` convolved with the cosine, against a fine
    /// f64 quadrature over the whole sphere (independent of the hemisphere rule).
    #[test]
    fn a_ground_plane_blocks_the_lower_hemisphere() {
        let c = 2.0;
        let plane = BlockingPlane { point: Vec3::ZERO, normal: Vec3::Y };
        let params = ShadeParams::default();
        let got = proxy_irradiance(
            &[proxy(Vec3::Y, 0.5)],
            &SkyAbovePlanes::new(&constant_sky(c), &[plane]),
            &params,
            &tables(),
        );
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

    /// Under any order-4 sky the ground cuts the radiance at the horizon before projecting:
    /// `L_up` (through a lone proxy's `Lhat_i`) against a fine quadrature of the order-4
    /// radiance times `[s.y >= 0]` over the whole sphere, for a tilted plane too.
    #[test]
    fn the_sky_above_a_plane_is_projected_exactly() {
        let mut sh = [Vec3::ZERO; 16];
        for (k, v) in sh.iter_mut().enumerate() {
            *v = Vec3::new(1.0, 0.6, 0.3) * (if k == 0 { 3.0 } else { 0.8 / (1.0 + k as f32).sqrt() });
        }
        let lighting = Lighting::new(sh);
        let coeffs: Vec<DVec3> = sh.iter().map(|c| c.as_dvec3()).collect();
        let quad = SphereQuadrature::gauss(512, 1024);
        for normal in [Vec3::Y, Vec3::new(0.3, 0.9, -0.2).normalize()] {
            let plane = BlockingPlane { point: Vec3::ZERO, normal };
            let got = proxy_irradiance(
                &[proxy(Vec3::Y, 0.5)],
                &SkyAbovePlanes::new(&lighting, &[plane]),
                &ShadeParams::default(),
                &tables(),
            );
            let m = normal.as_dvec3();
            let f = project(4, &quad, |s| if s.dot(m) >= 0.0 { eval_rgb(&coeffs, s).x } else { 0.0 });
            for k in 0..9 {
                let l = band_of(k);
                let want = f[k] * BAND_FACTORS[l] * CLAMPED_COSINE_ZH3[l];
                assert!(
                    (f64::from(got[0][k].x) - want).abs() < 2e-3 * f[0].abs(),
                    "{normal} k {k}: {} vs {want}",
                    got[0][k].x
                );
            }
        }
    }

    /// A second proxy above dims the first's sky by about its solid angle (SHEXP's one-blocker
    /// exponential reproduces `1 - cap` to a few percent), from above: the light left comes
    /// from below, so the coefficient of `y_1,-1 = -c y` turns positive; the lower proxy dims
    /// the upper one's sky from below in turn.
    #[test]
    fn a_proxy_above_shadows_the_one_below() {
        let params = ShadeParams::default();
        let (low, high) = (proxy(Vec3::ZERO, 0.5), proxy(Vec3::Y * 2.0, 1.0));
        let got =
            proxy_irradiance(&[low, high], &SkyAbovePlanes::new(&constant_sky(1.0), &[]), &params, &tables());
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

    /// Overlapping proxies of one object are one surface and do not shadow each other's
    /// centres; the same pair on two objects (or apart) does.
    #[test]
    fn overlapping_proxies_of_one_object_are_one_surface() {
        let params = ShadeParams::default();
        let sky = SkyAbovePlanes::new(&constant_sky(1.0), &[]);
        let unshadowed = constant_sky(1.0).irradiance()[0].x;
        let pair = |objects: [crate::ObjectId; 2], gap: f32| {
            let mut a = proxy(Vec3::ZERO, 0.5);
            let mut b = proxy(Vec3::X * gap, 0.5);
            (a.object, b.object) = (objects[0], objects[1]);
            proxy_irradiance(&[a, b], &sky, &params, &tables())[0][0].x / unshadowed
        };
        assert!((pair([3, 3], 0.8) - 1.0).abs() < 1e-5);
        assert!(pair([3, 4], 0.8) < 0.95);
        assert!(pair([3, 3], 1.2) < 0.97, "apart, one object's proxies shadow each other");
    }

    /// A proxy containing the centre does not shadow it (as a receiver inside a proxy).
    #[test]
    fn a_containing_proxy_is_skipped() {
        let params = ShadeParams::default();
        let got = proxy_irradiance(
            &[proxy(Vec3::ZERO, 0.2), proxy(Vec3::X * 0.1, 1.0)],
            &SkyAbovePlanes::new(&constant_sky(1.0), &[]),
            &params,
            &tables(),
        );
        assert!((got[0][0] - constant_sky(1.0).irradiance()[0]).abs().max_element() < 1e-5, "{got:?}");
    }
}
