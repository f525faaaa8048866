//! Unit tests of the CPU shader: irradiance against hemisphere quadrature in f64, the
//! coverage oracle, the exact path and the band sums.

use super::*;
use crate::indirect::{exact_operator, unpack_exact_operator};
use crate::project::eval;
use crate::zonal::rotate_zh;
use crate::NO_OBJECT;

/// Tables whose entries do not matter (tests without proxies in range).
fn dummy_tables() -> ShadingTables {
    ShadingTables {
        log_visibility: Lut::tabulate(0.0, 1.0, 2, |_| [0.0; 4]),
        visibility: Lut::tabulate(0.0, 1.0, 2, |_| [0.0; 3]),
        ol: Lut::tabulate(0.0, 1.0, 2, |_| [1.0; 2]),
        exact_m: Lut::tabulate(0.0, 1.0, 2, |_| [0.0; 16]),
    }
}

fn test_lighting() -> Lighting {
    Lighting::new(std::array::from_fn(|k| {
        let t = k as f32;
        Vec3::new(1.0 + 0.1 * t, 0.8 - 0.03 * t, 0.5 + 0.02 * (0.7 * t).sin())
            * if k == 0 { 2.0 } else { 0.4 }
    }))
}

/// `integral_{n.s > 0} f(s) ds` with Gauss-Legendre in `n.s` and uniform azimuths about
/// `n`: exact for polynomials of degree < 16 on the hemisphere.
fn hemisphere_integral(n: DVec3, f: impl Fn(DVec3) -> f64) -> f64 {
    let (t1, t2) = n.any_orthonormal_pair();
    let (x, w) = crate::quadrature::gauss_legendre(8);
    let n_phi = 16;
    let mut sum = 0.0;
    for (x, w) in x.iter().zip(&w) {
        let z = 0.5 * (x + 1.0);
        let r = (1.0 - z * z).sqrt();
        for j in 0..n_phi {
            let phi = std::f64::consts::TAU * (j as f64 + 0.5) / n_phi as f64;
            let s = n * z + (t1 * phi.cos() + t2 * phi.sin()) * r;
            sum += 0.5 * w * std::f64::consts::TAU / n_phi as f64 * f(s);
        }
    }
    sum
}

// Lhat = L conv g_cos evaluated at n is the irradiance: against the integral of the
// order-4 radiance times n.s over the upper hemisphere (a degree-4 polynomial there, so
// the rule is exact): rounding only, 1e-12.
#[test]
fn irradiance_is_cosine_integral_of_radiance() {
    let lighting = test_lighting();
    for n in [DVec3::Z, DVec3::new(0.3, -0.5, 0.2).normalize(), DVec3::NEG_Y] {
        for c in 0..3 {
            let l: Vec<f64> = lighting.sh().iter().map(|v| f64::from(v[c])).collect();
            let want = hemisphere_integral(n, |s| eval(&l, s) * n.dot(s));
            let lhat: Vec<f64> = lighting.irradiance_f64().iter().map(|v| v[c]).collect();
            assert!((eval(&lhat, n) - want).abs() < 1e-12, "channel {c}: {} vs {want}", eval(&lhat, n));
            let lhat32: Vec<f64> = lighting.irradiance().iter().map(|v| f64::from(v[c])).collect();
            assert!((eval(&lhat32, n) - want).abs() < 1e-6 * want.abs());
        }
    }
}

// No proxy: O_p = 1, so direct = unshadowed = H(N) . L = Lhat(N) (the order-4 product
// path against the closed form). f32 rounding over ~300 products: 1e-5 relative.
#[test]
fn no_proxies_give_unshadowed_irradiance() {
    let lighting = test_lighting();
    let tables = dummy_tables();
    let params = ShadeParams::paper();
    for n in [Vec3::Z, Vec3::new(0.3, -0.5, 0.2).normalize(), Vec3::NEG_X] {
        let shade = shade_point(Vec3::ZERO, n, NO_OBJECT, &[], &lighting, &params, &tables);
        let shade64 = shade_point_f64(DVec3::ZERO, n.as_dvec3(), NO_OBJECT, &[], &lighting, &params, &tables);
        for c in 0..3 {
            let lhat: Vec<f64> = lighting.irradiance_f64().iter().map(|v| v[c]).collect();
            let want = eval(&lhat, n.as_dvec3());
            assert!((shade64.direct[c] - want).abs() < 1e-12 * want.abs().max(1.0));
            assert!((shade64.unshadowed[c] - want).abs() < 1e-12 * want.abs().max(1.0));
            assert!((f64::from(shade.direct[c]) - want).abs() < 1e-5 * want.abs().max(1.0));
            assert!((f64::from(shade.unshadowed[c]) - want).abs() < 1e-5 * want.abs().max(1.0));
        }
        assert_eq!(shade.indirect, Vec3::ZERO);
        assert_eq!(shade.xi, 1.0);
        assert_eq!(shade.occlusion, one16());
        let exact = shade_point_exact(DVec3::ZERO, n.as_dvec3(), NO_OBJECT, &[], &lighting, &params);
        assert!((exact.direct - shade64.direct).length() < 1e-12);
    }
}

// A proxy far outside both spheres of influence changes nothing.
#[test]
fn proxies_outside_the_oracle_are_skipped() {
    let lighting = test_lighting();
    let far = Proxy { center: Vec3::new(0.0, 0.0, 16.0), radius: 1.0, albedo: Vec3::ONE, object: NO_OBJECT };
    let params = ShadeParams::paper();
    let with = shade_point(Vec3::ZERO, Vec3::Z, NO_OBJECT, &[far], &lighting, &params, &dummy_tables());
    let without = shade_point(Vec3::ZERO, Vec3::Z, NO_OBJECT, &[], &lighting, &params, &dummy_tables());
    assert_eq!(with, without);
}

// The identity the exact path relies on (indirect::apply_exact_f64's doc):
// (R^-1 M R Lhat) . H(N) = (M R Lhat) . H(R N), here with the full inverse rotation and
// eq. 8's H, against exact_indirect_f64. Orthogonal rotations: rounding only, 1e-12.
#[test]
fn exact_path_rotates_only_the_lighting() {
    let lhat: [DVec3; 9] =
        std::array::from_fn(|k| DVec3::new(1.0 + k as f64, 0.5 - 0.2 * k as f64, (k as f64).cos()));
    let d = DVec3::new(0.4, -0.7, 0.3).normalize();
    let n = DVec3::new(-0.2, 0.1, 0.9).normalize();
    let a = 0.37;
    let m = exact_operator(a);
    let r = to_canonical_f64(d);
    assert!((r * d - DVec3::Z).length() < 1e-14);
    let (fwd, inv) = (ShRotation::new(3, r), ShRotation::new(3, r.transpose()));
    let h = rotate_zh(&CLAMPED_COSINE_ZH3, n);
    let got = exact_indirect_f64(&exact_operator_packed(a), &lhat, d, n);
    for c in 0..3 {
        let lc: Vec<f64> = lhat.iter().map(|v| v[c]).collect();
        let canonical = fwd.apply(&lc);
        let radiance: Vec<f64> = (0..9).map(|j| (0..9).map(|k| m[j][k] * canonical[k]).sum()).collect();
        let world = inv.apply(&radiance);
        let want: f64 = world.iter().zip(&h).map(|(a, b)| a * b).sum();
        assert!((got[c] - want).abs() < 1e-12, "channel {c}: {} vs {want}", got[c]);
    }
    // The f32 path agrees to f32 rounding.
    let packed32 = exact_operator_packed(a).map(|v| v as f32);
    let lhat32 = lhat.map(|v| v.as_vec3());
    let got32 = exact_indirect(&packed32, &lhat32, d.as_vec3(), n.as_vec3());
    assert!((got32.as_dvec3() - got).length() < 1e-5 * got.length());
    assert_eq!(unpack_exact_operator(&exact_operator_packed(a)), m);
}

// The averaged and point paths compute k from band sums: against rot(D, d) . Lhat and
// Lhat(-d) evaluated directly.
#[test]
fn band_sums_give_point_and_averaged_radiance() {
    let lhat: [DVec3; 9] = std::array::from_fn(|k| DVec3::new(0.3 * k as f64, 1.0, -0.1 * k as f64));
    let d = DVec3::new(0.6, 0.0, -0.8);
    let b = band_sums_f64(&lhat, d);
    let dz = d_exact(0.3);
    let rot = rotate_zh(&dz, d);
    for c in 0..3 {
        let lc: Vec<f64> = lhat.iter().map(|v| v[c]).collect();
        assert!(((b[0] - b[1] + b[2])[c] - eval(&lc, -d)).abs() < 1e-13);
        let k: f64 = rot.iter().zip(&lc).map(|(a, b)| a * b).sum();
        let from_bands = (0..3).map(|l| b[l][c] * BAND_FACTORS[l] * dz[l]).sum::<f64>();
        assert!((k - from_bands).abs() < 1e-13);
    }
}

/// A proxy that gives indirect light but lies beyond its shadow sphere of influence
/// (`eta_indirect > eta_shadow`) is not in `O_p`; its solid angle joins `xi_p`'s union as it is,
/// so alone it keeps its whole light (`xi_p = 1`, as inside both spheres), under both
/// normalizations. Before, the union missed it and `xi_p` was 0: no indirect light at all.
#[test]
fn proxies_beyond_the_shadow_sphere_keep_their_indirect_light() {
    let lighting = test_lighting();
    let proxy = Proxy { center: Vec3::new(0.0, 0.0, 6.0), radius: 1.0, albedo: Vec3::ONE, object: NO_OBJECT };
    let (p, n) = (DVec3::ZERO, DVec3::Z);
    for normalization in [Normalization::SolidAngle, Normalization::Projected] {
        let near =
            ShadeParams { eta_shadow: 8.0, eta_indirect: 8.0, normalization, ..ShadeParams::default() };
        let far = ShadeParams { eta_shadow: 3.0, ..near };
        let inside = shade_point_exact(p, n, NO_OBJECT, &[proxy], &lighting, &near);
        let beyond = shade_point_exact(p, n, NO_OBJECT, &[proxy], &lighting, &far);
        assert!((inside.xi - 1.0).abs() < 1e-9, "{normalization:?}: {}", inside.xi);
        assert!((beyond.xi - 1.0).abs() < 1e-9, "{normalization:?}: {}", beyond.xi);
        assert!(beyond.indirect_sum.x > 0.0);
        assert!((beyond.indirect - inside.indirect).length() < 1e-9 * inside.indirect.length());
        assert_eq!(beyond.occlusion, one16_f64(), "not a shadowing proxy");
    }
}
