//! The CPU reference shader (`proxygi_core::shader::shade_point`, PG07 eq. 10) per receiver
//! with 1, 10 and 100 proxies inside their spheres of influence, for each indirect operator.
//! This is the per-vertex cost of the SHEXP-style vertex baseline. Inputs are seeded.
//!
//! It lives here rather than in `proxygi-core` because it needs the generated tables.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::Vec3;
use proxygi_core::shader::{shade_point, Lighting};
use proxygi_core::NO_OBJECT;
use proxygi_core::{IndirectOperator, Proxy, ShadeParams};
use proxygi_tables::{generate, smooth_clamp, TableSpec};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::hint::black_box;

fn random_unit(rng: &mut Pcg64) -> Vec3 {
    loop {
        let v =
            Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

/// Proxies in the upper half-space of `n` at 1.5 to 9 radii from the origin: all inside
/// both spheres of influence (`eta` 15 and 10), none touched by the replacement rules.
fn proxies(rng: &mut Pcg64, n: Vec3, count: usize) -> Vec<Proxy> {
    (0..count)
        .map(|_| {
            let mut dir = random_unit(rng);
            if dir.dot(n) < 0.0 {
                dir = -dir;
            }
            let radius = rng.random_range(0.05..0.3);
            let dist = rng.random_range(1.5..9.0) * radius;
            let center = dir * dist + n * radius;
            Proxy { center, radius, albedo: Vec3::new(0.7, 0.5, 0.3), object: NO_OBJECT }
        })
        .collect()
}

fn bench_shader(c: &mut Criterion) {
    let params = ShadeParams::default();
    let tables = smooth_clamp(&generate(&TableSpec::default()), params.eta_shadow, params.eta_indirect);
    let mut rng = Pcg64::seed_from_u64(3);
    let lighting = Lighting::new(std::array::from_fn(|k| {
        Vec3::new(rng.random_range(0.0..1.0), rng.random_range(0.0..1.0), rng.random_range(0.0..1.0))
            * if k == 0 { 3.0 } else { 0.5 }
    }));
    let n = Vec3::new(0.1, 0.2, 0.97).normalize();
    let mut group = c.benchmark_group("shade_point");
    for count in [1usize, 10, 100] {
        let list = proxies(&mut rng, n, count);
        for op in [
            IndirectOperator::Off,
            IndirectOperator::Point,
            IndirectOperator::Averaged,
            IndirectOperator::Exact,
        ] {
            let params = ShadeParams { indirect: op, ..params };
            group.bench_with_input(BenchmarkId::new(format!("{op:?}"), count), &list, |b, list| {
                b.iter(|| {
                    shade_point(
                        black_box(Vec3::ZERO),
                        black_box(n),
                        NO_OBJECT,
                        list,
                        &lighting,
                        &params,
                        &tables,
                    )
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_shader);
criterion_main!(benches);
