//! Accuracy of the SH exponentials of PG07 eq. 4 under overlap (`proxygi sh-report`).
//!
//! Seeded random sets of 1 to 8 overlapping blockers (centres uniform over the upper
//! hemisphere, sizes `sin(theta)` uniform in `[1/15, 0.9]`), each set's rotated order-4 log
//! vectors summed as the GPU accumulates them, then exponentiated by every method of
//! [`crate::exp`] and compared with [`exp_reference`]: relative L2 error
//! `|exp - exp_ref| / |exp_ref|`. PG07 Fig. 8 names this inaccuracy under heavy overlap as a
//! known error source; the report also picks the default number of HYB squarings.

use std::fmt;

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;

use crate::exp::{exp_hyb, exp_hyb16, exp_ps, exp_reference};
use crate::log::log_visibility_zh;
use crate::ol::OlTable;
use crate::zonal::rotate_zh;

/// SH order of the shadows.
const ORDER: usize = 4;
/// Random blocker sets per report: enough for stable 90th percentiles, fast in debug builds.
const SETS: usize = 400;
/// Largest number of blockers in a set.
const MAX_BLOCKERS: usize = 8;
/// Squarings compared for the f64 HYB.
const MAX_SQUARINGS_F64: u32 = 4;
/// Squarings compared for the GPU's f32 HYB, which picks the default: enough to see where
/// the error stops falling (the truncated product is not associative, so every squaring adds
/// an error of its own that eventually outweighs what scaling gains on the OL step).
const MAX_SQUARINGS: u32 = 8;
/// The default is the cheapest `k` whose 90th-percentile error is within this factor of the
/// best `k`'s: each squaring costs one order-4 SH product per receiver pixel, and near the
/// floor a squaring buys little (measured: k=6 is 1.4x the best p90, k=5 2.6x).
const NEAR_BEST: f64 = 2.0;
/// Product-series configurations `(terms, squarings)` compared.
const PS_CONFIGS: [(usize, u32); 2] = [(4, 2), (8, 3)];

/// Error statistics of one method.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodError {
    /// The method, e.g. `"HYB k=2 f32"`.
    pub method: String,
    /// SH products (squarings included) per exponential: the method's cost.
    pub products: usize,
    /// Median relative L2 error.
    pub median: f64,
    /// 90th-percentile relative L2 error.
    pub p90: f64,
    /// Largest relative L2 error.
    pub max: f64,
}

/// Error of the default HYB (f32) for sets of one size.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CountError {
    /// Blockers per set.
    pub blockers: usize,
    /// Sets of that size.
    pub sets: usize,
    /// Median relative L2 error.
    pub median: f64,
    /// Largest relative L2 error.
    pub max: f64,
}

/// The report: per-method errors, the chosen default squarings and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShReport {
    /// Seed of the random sets.
    pub seed: u64,
    /// Number of blocker sets.
    pub sets: usize,
    /// SH order.
    pub order: usize,
    /// One row per method.
    pub methods: Vec<MethodError>,
    /// The default number of HYB squarings (`ShadeParams::exp_squarings`).
    pub default_squarings: u32,
    /// Why that default.
    pub reason: String,
    /// The default HYB's error by number of blockers.
    pub by_blocker_count: Vec<CountError>,
}

/// `(median, p90, max)` of `errors` (sorted in place), nearest-rank percentiles.
fn stats(errors: &mut [f64]) -> (f64, f64, f64) {
    errors.sort_by(f64::total_cmp);
    let rank = |p: f64| errors[((p * errors.len() as f64).ceil() as usize).clamp(1, errors.len()) - 1];
    (rank(0.5), rank(0.9), errors[errors.len() - 1])
}

fn relative_l2(x: &[f64], reference: &[f64]) -> f64 {
    let d: f64 = x.iter().zip(reference).map(|(a, b)| (a - b) * (a - b)).sum();
    let r: f64 = reference.iter().map(|b| b * b).sum();
    (d / r).sqrt()
}

/// One random set: its blocker count and summed order-4 log vector.
fn random_set(rng: &mut Pcg64) -> (usize, Vec<f64>) {
    let count = rng.random_range(1..=MAX_BLOCKERS);
    let mut sum = vec![0.0; ORDER * ORDER];
    for _ in 0..count {
        let z: f64 = rng.random_range(0.0..1.0);
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        let dir = DVec3::new(r * phi.cos(), r * phi.sin(), z);
        let sin_theta: f64 = rng.random_range(1.0 / 15.0..0.9);
        let log = rotate_zh(&log_visibility_zh(ORDER, sin_theta), dir);
        sum.iter_mut().zip(&log).for_each(|(s, v)| *s += v);
    }
    (count, sum)
}

/// Builds the report for `seed` (deterministic for a given seed; well under a second in
/// release builds).
#[must_use]
pub fn sh_report(seed: u64) -> ShReport {
    let ol = OlTable::fit(ORDER, OlTable::DEFAULT_LEN);
    let mut rng = Pcg64::seed_from_u64(seed);
    let sets: Vec<(usize, Vec<f64>)> = (0..SETS).map(|_| random_set(&mut rng)).collect();
    let references: Vec<Vec<f64>> = sets.iter().map(|(_, f)| exp_reference(f)).collect();

    let errors_of = |method: &dyn Fn(&[f64]) -> Vec<f64>| -> Vec<f64> {
        sets.iter().zip(&references).map(|((_, f), r)| relative_l2(&method(f), r)).collect()
    };
    let hyb16 = |f: &[f64], k: u32| -> Vec<f64> {
        let f32s: [f32; 16] = std::array::from_fn(|i| f[i] as f32);
        exp_hyb16(&f32s, k, &ol.lut).iter().map(|&v| f64::from(v)).collect()
    };

    let mut methods = Vec::new();
    let mut push = |method: String, products: usize, mut errors: Vec<f64>| {
        let (median, p90, max) = stats(&mut errors);
        methods.push(MethodError { method, products, median, p90, max });
    };
    for k in 0..=MAX_SQUARINGS_F64 {
        push(format!("HYB k={k} f64"), k as usize, errors_of(&|f| exp_hyb(f, k, &ol)));
    }
    let mut hyb16_errors = Vec::new();
    for k in 0..=MAX_SQUARINGS {
        let errors = errors_of(&|f| hyb16(f, k));
        hyb16_errors.push(errors.clone());
        push(format!("HYB k={k} f32 (GPU)"), k as usize, errors);
    }
    for (terms, k) in PS_CONFIGS {
        push(format!("PS {terms} terms k={k} f64"), terms + k as usize, errors_of(&|f| exp_ps(f, terms, k)));
    }

    let p90s: Vec<f64> = hyb16_errors.iter().map(|e| stats(&mut e.clone()).1).collect();
    let (best_k, best) =
        p90s.iter().copied().enumerate().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((0, f64::NAN));
    let d = p90s.iter().position(|&e| e <= NEAR_BEST * best).unwrap_or(best_k);
    let default_squarings = d as u32;
    let reason = format!(
        "the cheapest k whose f32 HYB 90th-percentile error ({:.2e}) is within {NEAR_BEST}x of the best \
         (k={best_k}: {best:.2e}); each squaring costs one order-4 SH product per receiver pixel",
        p90s[d],
    );

    let by_blocker_count = (1..=MAX_BLOCKERS)
        .filter_map(|count| {
            let mut errors: Vec<f64> = sets
                .iter()
                .zip(&hyb16_errors[d])
                .filter(|((c, _), _)| *c == count)
                .map(|(_, &e)| e)
                .collect();
            (!errors.is_empty()).then(|| {
                let (median, _, max) = stats(&mut errors);
                CountError { blockers: count, sets: errors.len(), median, max }
            })
        })
        .collect();

    ShReport { seed, sets: SETS, order: ORDER, methods, default_squarings, reason, by_blocker_count }
}

impl fmt::Display for ShReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "SH exponential accuracy, order {}, {} random sets of 1-{MAX_BLOCKERS} overlapping blockers (seed {})",
            self.order, self.sets, self.seed
        )?;
        writeln!(f, "relative L2 error against the eigen-decomposition reference exp*; HYB k=0 is OL")?;
        writeln!(f, "{:<24} {:>8} {:>10} {:>10} {:>10}", "method", "products", "median", "p90", "max")?;
        for m in &self.methods {
            writeln!(
                f,
                "{:<24} {:>8} {:>10.2e} {:>10.2e} {:>10.2e}",
                m.method, m.products, m.median, m.p90, m.max
            )?;
        }
        writeln!(f, "default HYB squarings: {} ({})", self.default_squarings, self.reason)?;
        writeln!(f, "default HYB (f32) by blocker count:")?;
        writeln!(f, "{:>8} {:>6} {:>10} {:>10}", "blockers", "sets", "median", "max")?;
        for c in &self.by_blocker_count {
            writeln!(f, "{:>8} {:>6} {:>10.2e} {:>10.2e}", c.blockers, c.sets, c.median, c.max)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::proxy::ShadeParams;

    #[test]
    fn report_is_deterministic_and_picks_the_shader_default() {
        let report = sh_report(2007);
        assert_eq!(report, sh_report(2007));
        assert_eq!(report.sets, SETS);
        // ShadeParams' default is the report's choice; regenerate both together.
        assert_eq!(report.default_squarings, ShadeParams::default().exp_squarings, "{report}");
        let row = |name: &str| report.methods.iter().find(|m| m.method == name).expect(name);
        // Scaling and squaring: each of the first squarings improves the median error (the
        // OL step's error halves, see the module doc).
        for k in 0..4 {
            let (a, b) = (row(&format!("HYB k={k} f32 (GPU)")), row(&format!("HYB k={} f32 (GPU)", k + 1)));
            assert!(b.median < a.median, "k={k}: {} -> {}", a.median, b.median);
        }
        // The GPU's f32 path is the f64 HYB to f32 rounding.
        for k in 0..=MAX_SQUARINGS_F64 {
            let (a, b) = (row(&format!("HYB k={k} f64")).median, row(&format!("HYB k={k} f32 (GPU)")).median);
            assert!((a - b).abs() < 1e-4 * a.max(1e-3), "k={k}: {a} vs {b}");
        }
        let text = report.to_string();
        assert!(text.contains("PS 4 terms k=2 f64") && text.contains("default HYB squarings"), "{text}");
        assert_eq!(report.by_blocker_count.iter().map(|c| c.sets).sum::<usize>(), SETS);
    }
}
