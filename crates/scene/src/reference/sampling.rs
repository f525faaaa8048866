//! Sample generation for the Monte Carlo reference: per-pixel random streams,
//! stratified unit-square samples and cosine-weighted hemisphere directions.
//!
//! Cosine-weighted directions have density `pdf(s) = max(0, N.s) / pi`, so the
//! irradiance `E = integral L(s) V(s) max(0, N.s) ds` is estimated without bias by
//! `pi / n * sum L(s_k) V(s_k)` (the cosine cancels).

use glam::Vec3;
use rand::Rng;
use rand_pcg::Pcg32;

/// SplitMix64's finaliser: a bijective mix of 64 bits (Steele, Lea, Flood 2014).
#[must_use]
fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The random stream of one pixel (or any numbered work item) of a render seeded with
/// `seed`: a PCG32 whose state and stream both depend on `(seed, item)`, so renders are
/// reproducible whatever the thread schedule, and neighbouring items are uncorrelated.
#[must_use]
pub fn item_rng(seed: u64, item: u64) -> Pcg32 {
    let state = mix64(seed ^ mix64(item));
    Pcg32::new(state, item)
}

/// A unit vector pair `(t, b)` completing `n` (unit) to a right-handed orthonormal
/// frame `(t, b, n)`, continuous except across `n.z = 0` for negative `n.z` (Duff et al.
/// 2017, "Building an Orthonormal Basis, Revisited").
#[must_use]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0_f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bitangent = Vec3::new(b, sign + n.y * n.y * a, -n.y);
    (t, bitangent)
}

/// Maps a unit-square sample to a cosine-distributed direction about `n` (unit), by
/// Malley's method: a uniform disk point lifted onto the hemisphere.
#[must_use]
pub fn cosine_hemisphere(n: Vec3, u: [f32; 2]) -> Vec3 {
    let (t, b) = orthonormal_basis(n);
    let r = u[0].sqrt();
    let phi = std::f32::consts::TAU * u[1];
    let z = (1.0 - u[0]).max(0.0).sqrt();
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * z).normalize()
}

/// `count` unit-square samples: the first `m * m` (largest square that fits) jittered
/// on an `m x m` grid, the rest uniform. Each sample is uniformly distributed over the
/// square, so estimators stay unbiased; the grid lowers the variance of smooth
/// integrands.
#[derive(Clone, Debug)]
pub struct StratifiedSquare {
    grid: u32,
    count: u32,
    next: u32,
}

impl StratifiedSquare {
    /// Samples for `count` draws.
    #[must_use]
    pub fn new(count: u32) -> Self {
        Self { grid: count.isqrt(), count, next: 0 }
    }

    /// The next sample, or `None` after `count` of them.
    pub fn next_sample<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<[f32; 2]> {
        if self.next >= self.count {
            return None;
        }
        let k = self.next;
        self.next += 1;
        let jitter: [f32; 2] = [rng.random(), rng.random()];
        if k < self.grid * self.grid {
            let cell = [k % self.grid, k / self.grid];
            let inv = 1.0 / self.grid as f32;
            // `min` keeps the sample inside [0, 1) when rounding lands on the upper edge.
            Some([0, 1].map(|i| ((cell[i] as f32 + jitter[i]) * inv).min(1.0 - f32::EPSILON / 2.0)))
        } else {
            Some(jitter)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        let mut rng = item_rng(7, 0);
        for _ in 0..1000 {
            let n = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if n.length_squared() < 1e-4 {
                continue;
            }
            let n = n.normalize();
            let (t, b) = orthonormal_basis(n);
            // f32 rounding of a handful of products: 1e-5 is ~100 ulps of 1.
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(b).abs() < 1e-5 && t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5);
            assert!((t.cross(b) - n).length() < 1e-5);
        }
    }

    #[test]
    fn cosine_samples_have_the_cosine_moments() {
        // For pdf = cos/pi on the hemisphere: E[cos] = 2/3 and E[s] = (2/3) n, and
        // E[cos^2] = 1/2. With 40,000 stratified samples the errors are well below 1e-2
        // (standard deviation of cos is sqrt(1/2 - 4/9) = 0.236, so plain MC would give
        // a standard error of 0.0012; stratification only lowers it).
        let n = Vec3::new(0.3, -0.5, 0.81).normalize();
        let mut rng = item_rng(1, 2);
        let mut strata = StratifiedSquare::new(40_000);
        let (mut mean, mut cos2, mut count) = (Vec3::ZERO, 0.0_f64, 0);
        while let Some(u) = strata.next_sample(&mut rng) {
            let s = cosine_hemisphere(n, u);
            assert!(s.dot(n) >= 0.0, "sample below the hemisphere");
            mean += s;
            cos2 += f64::from(s.dot(n)).powi(2);
            count += 1;
        }
        assert_eq!(count, 40_000);
        let mean = mean / count as f32;
        assert!((mean - n * (2.0 / 3.0)).length() < 1e-2, "{mean}");
        assert!((cos2 / f64::from(count) - 0.5).abs() < 1e-2);
    }

    #[test]
    fn stratified_samples_cover_every_cell_once() {
        let mut rng = item_rng(3, 4);
        let mut strata = StratifiedSquare::new(27); // 5 x 5 grid plus 2 uniform samples
        let mut cells = [0u32; 25];
        for _ in 0..25 {
            let u = strata.next_sample(&mut rng).unwrap();
            assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
            cells[(u[1] * 5.0) as usize * 5 + (u[0] * 5.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        assert!(strata.next_sample(&mut rng).is_some() && strata.next_sample(&mut rng).is_some());
        assert!(strata.next_sample(&mut rng).is_none());
    }

    #[test]
    fn item_streams_differ() {
        let draw = |item| {
            let mut rng = item_rng(5, item);
            (0..8).map(|_| rng.random::<u32>()).collect::<Vec<_>>()
        };
        assert_ne!(draw(0), draw(1));
        assert_eq!(draw(0), draw(0));
    }
}
