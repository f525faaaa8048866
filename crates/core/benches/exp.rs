//! Benchmarks of the SH exponential of PG07 eq. 4 (SHEXP): the GPU's f32 HYB algorithm at the
//! default and other squaring counts, and the f64 eigen-decomposition reference. Inputs are
//! seeded sums of rotated order-4 blocker logs, as the shadow accumulation produces.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use proxygi_core::exp::{exp_hyb16, exp_reference};
use proxygi_core::log::log_visibility_zh;
use proxygi_core::ol::OlTable;
use proxygi_core::zonal::rotate_zh;
use proxygi_core::ShadeParams;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::hint::black_box;

/// The summed log vector of four random blockers over the upper hemisphere.
fn random_log_sum(rng: &mut Pcg64) -> Vec<f64> {
    let mut sum = vec![0.0; 16];
    for _ in 0..4 {
        let z: f64 = rng.random_range(0.0..1.0);
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        let log = rotate_zh(
            &log_visibility_zh(4, rng.random_range(0.1..0.8)),
            DVec3::new(r * phi.cos(), r * phi.sin(), z),
        );
        sum.iter_mut().zip(&log).for_each(|(s, v)| *s += v);
    }
    sum
}

fn bench_exp(c: &mut Criterion) {
    let mut rng = Pcg64::seed_from_u64(11);
    let f = random_log_sum(&mut rng);
    let f32s: [f32; 16] = std::array::from_fn(|i| f[i] as f32);
    let ol = OlTable::fit(4, OlTable::DEFAULT_LEN);
    let default_k = ShadeParams::default().exp_squarings;
    for k in [0, 2, default_k] {
        c.bench_function(&format!("exp_hyb16 k={k}"), |b| b.iter(|| exp_hyb16(black_box(&f32s), k, &ol.lut)));
    }
    c.bench_function("exp_reference order 4", |b| b.iter(|| exp_reference(black_box(&f))));
}

criterion_group!(benches, bench_exp);
criterion_main!(benches);
