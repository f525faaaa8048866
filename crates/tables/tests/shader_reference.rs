//! The CPU reference shader (`proxygi_core::shader`) on the generated tables, against
//! brute-force integrals of what each term of PG07 eq. 10 must equal.
//!
//! Three levels are checked separately:
//! - `shade_point_exact` (exact per-proxy SH vectors, no log/exp) against quadrature of the
//!   same SH-truncated integrals: identities, so tolerances are rounding-level;
//! - `shade_point_exact` against the untruncated ground truth: the SH truncation error of the
//!   technique, bounded with stated (measured) margins;
//! - `shade_point` / `shade_point_f64` (tables, HYB exponential) against `shade_point_exact`:
//!   the exponential's and the tables' error.

use proxygi_core::{RuleSet, NO_OBJECT};
use std::sync::OnceLock;

use glam::{DVec3, Vec3};
use proxygi_core::indirect::{d_exact, solid_angle};
use proxygi_core::project::eval;
use proxygi_core::quadrature::{gauss_legendre, SphereQuadrature};
use proxygi_core::shader::{shade_point, shade_point_exact, shade_point_f64, Lighting};
use proxygi_core::shading_tables::ShadingTables;
use proxygi_core::zonal::{clamped_cosine_zh, convolve, rotate_zh, sphere_visibility_zh};
use proxygi_core::{IndirectOperator, Proxy, ShadeParams};
use proxygi_tables::{generate, smooth_clamp, TableSpec};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Default tables, smooth-clamped for the default `eta` (15 shadow, 10 indirect).
fn tables() -> &'static ShadingTables {
    static TABLES: OnceLock<ShadingTables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let p = ShadeParams::paper();
        smooth_clamp(&generate(&TableSpec::default()), p.eta_shadow, p.eta_indirect)
    })
}

/// A smooth, positive order-4 sky: bright +Z lobe, coloured, some band-3 detail.
fn lighting() -> Lighting {
    let mut sh = [Vec3::ZERO; 16];
    sh[0] = Vec3::new(3.0, 2.6, 2.2);
    sh[2] = Vec3::new(1.6, 1.4, 1.0); // y10 ~ z
    sh[3] = Vec3::new(-0.3, -0.2, 0.1); // y11 ~ -x
    sh[6] = Vec3::new(0.4, 0.3, 0.5);
    sh[8] = Vec3::new(0.1, -0.1, 0.05);
    sh[12] = Vec3::new(0.15, 0.1, 0.2);
    sh[14] = Vec3::new(-0.05, 0.08, 0.0);
    Lighting::new(sh)
}

fn channel(lighting: &Lighting, c: usize) -> Vec<f64> {
    lighting.sh().iter().map(|v| f64::from(v[c])).collect()
}

/// `integral_cap f(s) ds` over the cap of half-angle `asin(sin_theta)` about the unit `axis`:
/// Gauss-Legendre in `cos` (n nodes), uniform azimuths (2n). For the band-limited integrands
/// used here the rule is exact to rounding.
fn cap_integral(axis: DVec3, sin_theta: f64, n: usize, f: impl Fn(DVec3) -> f64) -> f64 {
    let cos_theta = (1.0 - sin_theta * sin_theta).sqrt();
    let (t1, t2) = axis.any_orthonormal_pair();
    let (x, w) = gauss_legendre(n);
    let n_phi = 2 * n;
    let mut sum = 0.0;
    for (x, w) in x.iter().zip(&w) {
        let z = cos_theta + (1.0 - cos_theta) * 0.5 * (x + 1.0);
        let r = (1.0 - z * z).max(0.0).sqrt();
        for j in 0..n_phi {
            let phi = std::f64::consts::TAU * (j as f64 + 0.5) / n_phi as f64;
            let s = axis * z + (t1 * phi.cos() + t2 * phi.sin()) * r;
            sum += w * 0.5 * (1.0 - cos_theta) * std::f64::consts::TAU / n_phi as f64 * f(s);
        }
    }
    sum
}

/// `integral_cap F(s, qhat(s)) ds` over the directions from `p` that hit the sphere
/// `(c, r)`, `qhat` the sphere's normal at the first hit. The edge's square-root singularity
/// is removed by `s_z = sqrt(cos^2 + tau^2)` (as in `indirect`'s own tests).
fn hit_integral(p: DVec3, c: DVec3, r: f64, f: impl Fn(DVec3, DVec3) -> f64) -> f64 {
    let offset = c - p;
    let d = offset.length();
    let axis = offset / d;
    let a = r / d;
    let cos_theta = (1.0 - a * a).sqrt();
    let (t1, t2) = axis.any_orthonormal_pair();
    let (x, w) = gauss_legendre(160);
    let n_phi = 16;
    let mut sum = 0.0;
    for (x, w) in x.iter().zip(&w) {
        let tau = 0.5 * a * (x + 1.0);
        let sz = (cos_theta * cos_theta + tau * tau).sqrt();
        let weight = 0.5 * a * w * tau / sz * std::f64::consts::TAU / n_phi as f64;
        let sr = (1.0 - sz * sz).max(0.0).sqrt();
        for j in 0..n_phi {
            let phi = std::f64::consts::TAU * (j as f64 + 0.5) / n_phi as f64;
            let s = axis * sz + (t1 * phi.cos() + t2 * phi.sin()) * sr;
            // Ray length to the first hit: d (s_z - sqrt(s_z^2 - cos^2)) = d (s_z - tau).
            let q = p + s * (d * (sz - tau));
            sum += weight * f(s, (q - c) / r);
        }
    }
    sum
}

/// A proxy at distance `dist` from `p` along `dir`, of angular radius `asin(alpha)`.
fn proxy_at(p: DVec3, dir: DVec3, dist: f64, alpha: f64, albedo: Vec3) -> Proxy {
    Proxy {
        center: (p + dir.normalize() * dist).as_vec3(),
        radius: (alpha * dist) as f32,
        albedo,
        object: NO_OBJECT,
    }
}

// The exact variant's direct term for one proxy is O_4 . P_4(H_3 L) with O_4 = 1 - cap_4, i.e.
// integral H_3 L - integral_cap P_4(H_3 L): both by quadrature (P_4 by an exact sphere rule,
// H_3 L has degree 5). Identity: 1e-9 relative.
#[test]
fn exact_variant_direct_is_the_truncated_integral() {
    let lighting = lighting();
    let p = DVec3::new(0.2, -0.1, 0.3);
    let n = DVec3::new(0.1, 0.2, 1.0).normalize();
    let dir = DVec3::new(0.5, -0.2, 0.9).normalize();
    let alpha = 0.3;
    let proxy = proxy_at(p, dir, 2.0, alpha, Vec3::splat(0.5));
    let params = ShadeParams { indirect: IndirectOperator::Off, rules: RuleSet::Off, ..ShadeParams::paper() };
    let shade = shade_point_exact(p, n, NO_OBJECT, &[proxy], &lighting, &params);
    let dir = (proxy.center.as_dvec3() - p).normalize();
    let alpha = f64::from(proxy.radius) / (proxy.center.as_dvec3() - p).length();
    let h3 = rotate_zh(&clamped_cosine_zh(3), n);
    let quad = SphereQuadrature::exact_for_degree(8);
    for c in 0..3 {
        let l = channel(&lighting, c);
        let f = |s: DVec3| eval(&h3, s) * eval(&l, s);
        let p4 = proxygi_core::project::project(4, &quad, f);
        let full = quad.integrate(f);
        let blocked = cap_integral(dir, alpha, 40, |s| eval(&p4, s));
        let want = full - blocked;
        assert!(
            (shade.direct[c] - want).abs() < 1e-9 * want.abs(),
            "channel {c}: {} vs {want}",
            shade.direct[c]
        );
        assert!((shade.unshadowed[c] - full).abs() < 1e-9 * full.abs());
    }
    assert!((shade.xi - 1.0).abs() < 1e-12, "one proxy, exact product: xi = {}", shade.xi);
}

// Each exact-variant indirect operator against its defining integral, dotted with H_3(N):
// I . H_3 = integral I(s) H_3(s) ds for an order-3 I. Point: Lhat(-dhat) integral_cap H_3;
// averaged: k integral_cap H_3, k = mean over the cap of Lhat(qhat); exact:
// integral_cap Lhat(qhat(s)) H_3(s) ds. All times albedo/pi. Identities: 1e-9 relative.
#[test]
fn exact_variant_indirect_is_the_defining_integral() {
    let lighting = lighting();
    let p = DVec3::new(0.0, 0.0, 0.1);
    let n = DVec3::new(0.2, -0.1, 1.0).normalize();
    let albedo = Vec3::new(0.8, 0.5, 0.3);
    let proxy = proxy_at(p, DVec3::new(0.6, 0.3, 0.5), 1.5, 0.45, albedo);
    let (c, r) = (proxy.center.as_dvec3(), f64::from(proxy.radius));
    let dir = (c - p).normalize();
    let alpha = r / (c - p).length();
    let h3 = rotate_zh(&clamped_cosine_zh(3), n);
    let cap_h = hit_integral(p, c, r, |s, _| eval(&h3, s));
    for op in [IndirectOperator::Point, IndirectOperator::Averaged, IndirectOperator::Exact] {
        let params = ShadeParams { indirect: op, rules: RuleSet::Off, ..ShadeParams::paper() };
        let shade = shade_point_exact(p, n, NO_OBJECT, &[proxy], &lighting, &params);
        assert!((shade.omega_sum - solid_angle(alpha)).abs() < 1e-12);
        for ch in 0..3 {
            let lhat = convolve(&channel(&lighting, ch)[..9], &clamped_cosine_zh(3));
            let radiance_dot_h = match op {
                IndirectOperator::Point => eval(&lhat, -dir) * cap_h,
                IndirectOperator::Averaged => {
                    let k = hit_integral(p, c, r, |_, q| eval(&lhat, q)) / solid_angle(alpha);
                    k * cap_h
                }
                _ => hit_integral(p, c, r, |s, q| eval(&lhat, q) * eval(&h3, s)),
            };
            let want = f64::from(albedo[ch]) / std::f64::consts::PI * radiance_dot_h;
            let got = shade.indirect_sum[ch];
            assert!((got - want).abs() < 1e-9 * want.abs(), "{op:?} channel {ch}: {got} vs {want}");
        }
        // One proxy: the exact product gives xi = 1 (eq. 12).
        assert!((shade.xi - 1.0).abs() < 1e-12);
    }
    // The averaged D in the shader is the closed form: spot-check it is what hit_integral
    // averages (D_l = mean of y_l0 of the canonical normal).
    let d = d_exact(alpha);
    let y10 = |q: DVec3| (3.0 / (4.0 * std::f64::consts::PI)).sqrt() * q.dot(dir);
    let mean = hit_integral(p, c, r, |_, q| y10(q)) / solid_angle(alpha);
    assert!((mean - d[1]).abs() < 1e-9);
}

// Ground truth for a small far proxy: the blocked irradiance integral_cap L(s) max(0, N.s) ds.
// The exact variant replaces it by integral_cap P_4(H_3 L), whose error is the order-3
// clamped cosine's (H_3 = 0.815 against max(0, cos) = 0.8 at the proxy) plus P_4's
// truncation: measured 0.3% to 2.3% of the blocked part over the channels; 4% allowed. The
// table/HYB shader adds SHEXP's log/exp error for one blocker: measured 0.33% of the blocked
// part at alpha = 0.1; 1% allowed against the exact variant. (The blocked part is 0.9% of
// the unshadowed irradiance here.)
#[test]
fn small_far_proxy_blocks_its_closed_form_share() {
    let lighting = lighting();
    let p = DVec3::ZERO;
    let n = DVec3::Z;
    let dir = DVec3::new(0.6, 0.0, 0.8);
    let alpha = 0.1;
    let proxy = proxy_at(p, dir, 5.0, alpha, Vec3::ZERO);
    let params = ShadeParams { indirect: IndirectOperator::Off, ..ShadeParams::paper() };
    let exact = shade_point_exact(p, n, NO_OBJECT, &[proxy], &lighting, &params);
    let approx = shade_point_f64(p, n, NO_OBJECT, &[proxy], &lighting, &params, tables());
    let dir = (proxy.center.as_dvec3() - p).normalize();
    let alpha = f64::from(proxy.radius) / (proxy.center.as_dvec3() - p).length();
    for c in 0..3 {
        let l = channel(&lighting, c);
        let blocked = cap_integral(dir, alpha, 40, |s| eval(&l, s) * n.dot(s).max(0.0));
        let truth = exact.unshadowed[c] - blocked;
        let exact_blocked = exact.unshadowed[c] - exact.direct[c];
        let approx_blocked = approx.unshadowed[c] - approx.direct[c];
        assert!(
            (exact_blocked - blocked).abs() < 0.04 * blocked,
            "channel {c}: {exact_blocked} vs {blocked}"
        );
        assert!((approx_blocked - exact_blocked).abs() < 0.01 * blocked, "channel {c}: {approx_blocked}");
        assert!((approx.direct[c] - truth).abs() < 0.05 * blocked);
    }
}

// Moving a proxy of fixed radius toward p (staying above the tangent plane) only darkens.
#[test]
fn shadow_grows_monotonically_as_a_proxy_approaches() {
    let lighting = lighting();
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    let dir = Vec3::new(0.3, 0.2, 0.9).normalize();
    let params = ShadeParams { indirect: IndirectOperator::Off, ..ShadeParams::paper() };
    let radius = 0.2;
    let mut last = f32::INFINITY;
    // From beyond eta_shadow * r (3.0) down to 1.2 r.
    for k in 0..=120 {
        let dist = 3.2 - 2.96 * k as f32 / 120.0;
        let proxy = Proxy { center: dir * dist, radius, albedo: Vec3::ZERO, object: NO_OBJECT };
        let shade = shade_point(p, n, NO_OBJECT, &[proxy], &lighting, &params, tables());
        let y = shade.direct.dot(Vec3::new(0.2126, 0.7152, 0.0722));
        assert!(y <= last * (1.0 + 1e-6), "distance {dist}: {y} brighter than {last}");
        last = y;
    }
    let unshadowed = shade_point(p, n, NO_OBJECT, &[], &lighting, &params, tables())
        .direct
        .dot(Vec3::new(0.2126, 0.7152, 0.0722));
    assert!(last < 0.9 * unshadowed, "a close proxy must cast a visible shadow");
}

/// A seeded random scene: `count` proxies around the receiver, inside their spheres of
/// influence, some straddling or below the tangent plane.
fn random_scene(rng: &mut Pcg64, count: usize) -> (Vec3, Vec3, Vec<Proxy>) {
    let p = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let n = loop {
        let v =
            Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if v.length_squared() > 0.05 && v.length_squared() < 1.0 {
            break v.normalize();
        }
    };
    let proxies = (0..count)
        .map(|_| {
            let radius = rng.random_range(0.05..0.5);
            let offset = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let dist = rng.random_range(1.1..8.0) * radius;
            Proxy {
                center: p + offset.normalize_or(Vec3::X) * dist,
                radius,
                albedo: Vec3::new(
                    rng.random_range(0.0..1.0),
                    rng.random_range(0.0..1.0),
                    rng.random_range(0.0..1.0),
                ),
                object: NO_OBJECT,
            }
        })
        .collect();
    (p, n, proxies)
}

// f32 (the GPU's arithmetic) against the same algorithm in f64: relative to the unshadowed
// irradiance (outputs themselves may cancel towards 0 under heavy shadow), 1e-4. f32 rounding
// in ~10^3 operations gives ~1e-5; the margin covers HYB's squarings, which amplify errors.
#[test]
fn f32_matches_f64_within_1e_4() {
    let lighting = lighting();
    let mut rng = Pcg64::seed_from_u64(11);
    for op in [IndirectOperator::Point, IndirectOperator::Averaged, IndirectOperator::Exact] {
        for count in [1usize, 4, 12] {
            for _ in 0..8 {
                let (p, n, proxies) = random_scene(&mut rng, count);
                let params = ShadeParams { indirect: op, ..ShadeParams::paper() };
                let a = shade_point(p, n, NO_OBJECT, &proxies, &lighting, &params, tables());
                let b = shade_point_f64(
                    p.as_dvec3(),
                    n.as_dvec3(),
                    NO_OBJECT,
                    &proxies,
                    &lighting,
                    &params,
                    tables(),
                );
                let scale = b.unshadowed.abs().max_element().max(1e-3);
                for c in 0..3 {
                    for (x, y, what) in [
                        (a.direct[c], b.direct[c], "direct"),
                        (a.unshadowed[c], b.unshadowed[c], "unshadowed"),
                        (a.indirect[c], b.indirect[c], "indirect"),
                    ] {
                        assert!((f64::from(x) - y).abs() < 1e-4 * scale, "{op:?} {count}: {what} {x} vs {y}");
                    }
                }
                // xi = sqrt(4pi) (sqrt(4pi) - O_0) / omega cancels: O_0's f32 error (~1e-5 after
                // the squarings) is amplified by sqrt(4pi)/omega.
                let xi_tol = 1e-5 + 5e-5 * 3.545 / b.omega_sum.max(1e-3);
                assert!((f64::from(a.xi) - b.xi).abs() < xi_tol, "xi {} vs {}", a.xi, b.xi);
                assert!((f64::from(a.omega_sum) - b.omega_sum).abs() < 1e-5 * b.omega_sum.max(1.0));
                for k in 0..16 {
                    assert!((f64::from(a.occlusion[k]) - b.occlusion[k]).abs() < 1e-4 * 3.55);
                }
            }
        }
    }
}

// Eq. 12: with one proxy xi ~= 1 (exactly 1 with the exact product, tested above; SHEXP's
// clamped log and HYB lose 1.1% of (1 - O)_0 at alpha = 0.3, 3% allowed). Two identical overlapping
// proxies: the union is one proxy, but at order 4 the product (1 - cap) * (1 - cap) keeps
// only the truncated cap's energy, so (1 - O)_0 = 2 cap_0 - sum_l cap_l^2 / sqrt(4 pi) and
// xi = 1 - sum_l cap_l^2 / (2 sqrt(4 pi) cap_0) (0.845 at alpha = 0.3, not the untruncated
// 1/2): the exact variant to rounding, HYB within 0.02. Never outside [0, 1].
#[test]
fn xi_is_one_alone_and_below_one_overlapping() {
    let lighting = lighting();
    let (p, n) = (DVec3::ZERO, DVec3::Z);
    let dir = DVec3::new(0.2, 0.1, 1.0);
    let one = proxy_at(p, dir, 2.0, 0.3, Vec3::ONE);
    let alpha = f64::from(one.radius) / (one.center.as_dvec3() - p).length();
    let params = ShadeParams { indirect: IndirectOperator::Averaged, ..ShadeParams::paper() };
    let single = shade_point_f64(p, n, NO_OBJECT, &[one], &lighting, &params, tables());
    assert!((single.xi - 1.0).abs() < 0.03, "xi = {}", single.xi);
    let pair = shade_point_f64(p, n, NO_OBJECT, &[one, one], &lighting, &params, tables());
    let pair_exact = shade_point_exact(p, n, NO_OBJECT, &[one, one], &lighting, &params);
    let cap = sphere_visibility_zh(4, alpha);
    let sqrt_4pi = (4.0 * std::f64::consts::PI).sqrt();
    let want = 1.0 - cap.iter().map(|c| c * c).sum::<f64>() / (2.0 * sqrt_4pi * cap[0]);
    assert!((pair_exact.xi - want).abs() < 1e-9, "exact xi = {} vs {want}", pair_exact.xi);
    assert!((pair.xi - want).abs() < 0.02, "xi = {} vs {want}", pair.xi);
    // Normalization: the pair's indirect light is xi times the doubled single sum.
    for c in 0..3 {
        assert!((pair.indirect[c] - pair.xi * 2.0 * single.indirect_sum[c]).abs() < 1e-12);
    }
    let mut rng = Pcg64::seed_from_u64(5);
    for _ in 0..20 {
        let (p, n, proxies) = random_scene(&mut rng, 6);
        let shade = shade_point(p, n, NO_OBJECT, &proxies, &lighting, &params, tables());
        assert!((0.0..=1.0).contains(&shade.xi));
    }
}

// The table-driven operators against the exact variant for one proxy, before the xi
// normalization (xi is tested above), relative to the exact variant's value. Point sampling
// differs only by the linear interpolation of V over sin(theta) (measured 1.3e-4 at
// alpha = 0.15, where V's curvature relative to its size is largest); exact by that of M
// (the same); averaged adds PG07's fit of D (measured 8e-4; the fit's worst error, 0.0055 in
// D_2 near sin(theta) = 1, bounds it by ~1e-2 in general).
const TOL_POINT: f64 = 5e-4;
const TOL_AVERAGED: f64 = 3e-3;
const TOL_EXACT: f64 = 5e-4;

#[test]
fn table_operators_match_exact_variant() {
    let lighting = lighting();
    let p = DVec3::new(0.0, 0.0, 0.1);
    let n = DVec3::new(0.2, -0.1, 1.0).normalize();
    // Off the table's nodes (spacing 1/255), where interpolation errs most.
    for alpha in [0.152, 0.433, 0.711] {
        let proxy = proxy_at(p, DVec3::new(0.6, 0.3, 0.5), 1.5, alpha, Vec3::new(0.8, 0.5, 0.3));
        for (op, tol) in [
            (IndirectOperator::Point, TOL_POINT),
            (IndirectOperator::Averaged, TOL_AVERAGED),
            (IndirectOperator::Exact, TOL_EXACT),
        ] {
            let params = ShadeParams { indirect: op, ..ShadeParams::paper() };
            let exact = shade_point_exact(p, n, NO_OBJECT, &[proxy], &lighting, &params);
            let approx = shade_point_f64(p, n, NO_OBJECT, &[proxy], &lighting, &params, tables());
            for c in 0..3 {
                let (a, b) = (approx.indirect_sum[c], exact.indirect_sum[c]);
                assert!((a - b).abs() < tol * b.abs(), "alpha {alpha} {op:?} channel {c}: {a} vs {b}");
            }
        }
    }
}

// Rules: a proxy entirely below the tangent plane changes nothing; one containing p below
// its centre is ignored; with the rules off both change the shade (not necessarily darker:
// order-4 ringing of a blocker below the horizon can brighten).
#[test]
fn replacement_rules_drop_proxies_below_the_plane() {
    let lighting = lighting();
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    let below =
        Proxy { center: Vec3::new(0.5, 0.0, -1.2), radius: 1.0, albedo: Vec3::ONE, object: NO_OBJECT };
    let around =
        Proxy { center: Vec3::new(0.3, 0.0, -0.2), radius: 1.0, albedo: Vec3::ONE, object: NO_OBJECT };
    let on = ShadeParams::paper();
    let off = ShadeParams { rules: RuleSet::Off, ..on };
    let empty = shade_point(p, n, NO_OBJECT, &[], &lighting, &on, tables());
    for proxy in [below, around] {
        let with_rules = shade_point(p, n, NO_OBJECT, &[proxy], &lighting, &on, tables());
        assert_eq!(with_rules.direct, empty.direct);
        assert_eq!(with_rules.indirect, Vec3::ZERO);
        let without = shade_point(p, n, NO_OBJECT, &[proxy], &lighting, &off, tables());
        assert!((without.direct - empty.direct).length() > 1e-3 * empty.direct.length());
    }
}
