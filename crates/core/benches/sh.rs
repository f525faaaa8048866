//! Benchmarks of the SH hot paths: the generated order-4 product and square (docs/method.md
//! section 2), ZH rotation (PG07 eq. 8) and basis evaluation. Inputs are seeded.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::Vec3;
use proxygi_core::basis::sh16;
use proxygi_core::product::{mul16, square16};
use proxygi_core::zonal::rotate_zh4;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::hint::black_box;

fn random_sh16(rng: &mut Pcg64) -> [f32; 16] {
    std::array::from_fn(|_| rng.random_range(-1.0..1.0))
}

fn random_dir(rng: &mut Pcg64) -> Vec3 {
    loop {
        let v =
            Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

fn bench_sh(c: &mut Criterion) {
    let mut rng = Pcg64::seed_from_u64(7);
    let (a, b) = (random_sh16(&mut rng), random_sh16(&mut rng));
    let zh = [0.8f32, -0.4, 0.2, 0.1];
    let dir = random_dir(&mut rng);
    c.bench_function("mul16", |bench| bench.iter(|| mul16(black_box(&a), black_box(&b))));
    c.bench_function("square16", |bench| bench.iter(|| square16(black_box(&a))));
    c.bench_function("rotate_zh4", |bench| bench.iter(|| rotate_zh4(black_box(zh), black_box(dir))));
    c.bench_function("sh16", |bench| bench.iter(|| sh16(black_box(dir))));
}

criterion_group!(benches, bench_sh);
criterion_main!(benches);
