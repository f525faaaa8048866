//! The exact order-4 lighting transfer of the direct term (docs/method.md section 5.2): the
//! order-4 projection of the lit clamped cosine,
//!
//! ```text
//! Ltilde_i(N) = int y_i(s) L(s) max(0, N.s) ds,   i < 16,
//! ```
//!
//! in place of PG07's product `H(N) * L` of two truncated functions. As a function of `N` it
//! is the convolution of `f_i = y_i L` with the clamped cosine, so by the Funk-Hecke theorem
//! (PG07 eq. 7)
//!
//! ```text
//! Ltilde_i(N) = sum_lm sqrt(4 pi / (2l + 1)) g_l F_i,lm y_lm(N),   F_i,lm = int y_i y_lm L,
//! ```
//!
//! with `g_l` the clamped cosine's ZH ([`crate::zonal::clamped_cosine_zh`]), which vanishes
//! for odd `l > 1` and falls as `l^(-5/2)`. The sum is kept to band [`KERNEL_BAND`]; `F` is
//! integrated from the lighting given as directional samples (power and direction), so a sun
//! smaller than a sample keeps its power and direction.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::basis::{band_factor, sh_eval};
use crate::zonal::clamped_cosine_zh;

/// How the direct term's lighting transfer is made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransferModel {
    /// PG07 eq. 10: the order-4 product `H(N) * L` of the clamped cosine and the order-4
    /// lighting.
    Product,
    /// The order-4 projection of `L(s) max(0, N.s)` itself ([`LitCosine`]), from the
    /// environment image; the default, chosen with `proxygi accuracy`. SH-only environments
    /// keep the product.
    #[default]
    Exact,
}

crate::impl_choice!(TransferModel {
    Product => ("product", "product H(N) * L (eq. 10)", "PG07 eq. 10: the order-4 product of the clamped cosine and the lighting."),
    Exact => ("exact", "exact lit cosine", "The order-4 projection of the lit cosine L(s) max(0, N.s) itself, from the environment image (docs/method.md 5.2)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(TransferModel);

/// The last band of the clamped cosine kept. In the Funk-Hecke weights `A_l =
/// sqrt(4 pi / (2l + 1)) g_l` the first band left out, 14, has `|A_14| / A_0 = 0.002`, and
/// the tail from it on sums to 1.1% of `A_0`: the most a point light's coefficients can be
/// off by, relative to its irradiance; a smooth sky's bands that high are far smaller.
pub const KERNEL_BAND: usize = 12;

/// The order of the SH evaluated: bands `0..=KERNEL_BAND`.
const ORDER: usize = KERNEL_BAND + 1;

/// `Ltilde(N)` as a function of the normal, for one lighting.
#[derive(Clone, Debug, PartialEq)]
pub struct LitCosine {
    /// The SH indices `l^2 + l + m` of the kept bands (band 1 and the even bands).
    indices: Vec<usize>,
    /// Per kept index `j = (l, m)`: `sqrt(4 pi / (2l + 1)) g_l F_i,lm` for `i < 16` (RGB).
    weights: Vec<[DVec3; 16]>,
}

impl LitCosine {
    /// From the lighting as directional samples `(unit direction, power = int L dw)`: `F` is
    /// the sum of `power y_i(d) y_lm(d)`.
    #[must_use]
    pub fn from_samples(samples: &[(DVec3, DVec3)]) -> Self {
        let g = clamped_cosine_zh(ORDER);
        let indices: Vec<usize> =
            (0..ORDER).filter(|&l| l == 1 || l % 2 == 0).flat_map(|l| l * l..(l + 1) * (l + 1)).collect();
        let mut weights = vec![[DVec3::ZERO; 16]; indices.len()];
        let mut y = vec![0.0; ORDER * ORDER];
        for &(d, power) in samples {
            sh_eval(ORDER, d, &mut y);
            for (w, &j) in weights.iter_mut().zip(&indices) {
                let pj = power * y[j];
                for (wi, yi) in w.iter_mut().zip(&y[..16]) {
                    *wi += pj * *yi;
                }
            }
        }
        for (w, &j) in weights.iter_mut().zip(&indices) {
            let l = crate::basis::band_of(j);
            let kernel = band_factor(l) * g[l];
            for wi in w.iter_mut() {
                *wi *= kernel;
            }
        }
        Self { indices, weights }
    }

    /// The same transfer without a point light of `power` toward `direction` (a split sun's,
    /// [`crate::sun`]), as if it had never been among the samples: `F` is a sum over samples,
    /// so the point's own transfer is subtracted.
    #[must_use]
    pub fn without_point(&self, direction: DVec3, power: DVec3) -> Self {
        let point = Self::from_samples(&[(direction.normalize(), power)]);
        let weights = self
            .weights
            .iter()
            .zip(&point.weights)
            .map(|(w, p)| std::array::from_fn(|i| w[i] - p[i]))
            .collect();
        Self { indices: self.indices.clone(), weights }
    }

    /// The same transfer for the lighting scaled by `scale`.
    #[must_use]
    pub fn scaled(&self, scale: f64) -> Self {
        let weights = self.weights.iter().map(|w| w.map(|c| c * scale)).collect();
        Self { indices: self.indices.clone(), weights }
    }

    /// `Ltilde_i(n)` for `i < 16` (RGB), `n` a unit normal.
    #[must_use]
    pub fn at(&self, n: DVec3) -> [DVec3; 16] {
        let mut y = vec![0.0; ORDER * ORDER];
        sh_eval(ORDER, n, &mut y);
        let mut out = [DVec3::ZERO; 16];
        for (w, &j) in self.weights.iter().zip(&self.indices) {
            for (o, wi) in out.iter_mut().zip(w) {
                *o += *wi * y[j];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::sh16_f64;

    /// A few directional lights, including one near the horizon of the test normals.
    fn lights() -> Vec<(DVec3, DVec3)> {
        [
            (DVec3::new(0.3, 0.9, 0.2), DVec3::new(3.0, 2.5, 2.0)),
            (DVec3::new(-0.7, 0.1, 0.5), DVec3::new(0.5, 0.8, 1.2)),
            (DVec3::new(0.1, -0.6, -0.8), DVec3::new(0.2, 0.2, 0.1)),
            (DVec3::new(0.9, 0.05, -0.3), DVec3::new(1.0, 0.4, 0.1)),
        ]
        .into_iter()
        .map(|(d, p)| (d.normalize(), p))
        .collect()
    }

    #[test]
    fn a_removed_light_is_gone() {
        let samples = lights();
        let (d, p) = samples[0];
        let without = LitCosine::from_samples(&samples).without_point(d, p);
        let rest = LitCosine::from_samples(&samples[1..]);
        let n = DVec3::new(0.3, 0.6, -0.2).normalize();
        for (a, b) in without.at(n).iter().zip(rest.at(n)) {
            assert!((*a - b).abs().max_element() < 1e-12, "{a} against {b}");
        }
    }

    /// For directional lights the transfer is `sum power y_i(d) max(0, N.d)` exactly; the
    /// truncated kernel must match it to its tail bound (0.6% of the largest term, with a
    /// margin for the kink at `N.d = 0`, where the truncation rings most).
    #[test]
    fn matches_directional_lights_summed_exactly() {
        let samples = lights();
        let lit = LitCosine::from_samples(&samples);
        let scale: f64 = samples.iter().map(|(_, p)| p.max_element() * sh16_f64(DVec3::Z)[0]).sum();
        for n in [DVec3::Y, DVec3::new(0.5, 0.7, -0.5).normalize(), DVec3::new(-0.2, -0.3, 0.93).normalize()]
        {
            let got = lit.at(n);
            let mut want = [DVec3::ZERO; 16];
            for (d, p) in &samples {
                let y = sh16_f64(*d);
                for (w, yi) in want.iter_mut().zip(y) {
                    *w += *p * (yi * n.dot(*d).max(0.0));
                }
            }
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                let err = (*g - *w).abs().max_element();
                assert!(err < 0.01 * scale, "n {n}, coefficient {i}: {g} against {w}");
            }
        }
    }
}
