//! SHEXP's optimal-linear (OL) exponential table (SHEXP section 5; docs/method.md section 3), used by
//! the OL and HYB exponentials of PG07 eq. 4 ([`crate::exp`]).
//!
//! OL approximates `exp*(fhat) ~= a 1 + b fhat` with `(a, b)` depending only on `|fhat|`. The
//! coefficients are fit on single blockers: for each blocker size `sin(theta)`, with `g` its
//! environment visibility `1 - cap` and `f = log*(g)` ([`crate::log`]), take
//! `ghat = exp(-f_0/sqrt(4 pi)) g` (the DC factor divided out) and least-squares fit
//! `ghat ~= a 1 + b fhat`. Since `1` and `fhat` are orthogonal the fit decouples:
//! `a = ghat_0 / sqrt(4 pi)`, `b = <ghat, fhat> / <fhat, fhat>`. The fit is then re-indexed by
//! `|fhat|` onto a uniform grid from 0 (where `a = b = 1`, the first-order Taylor limit) to the
//! largest single-blocker norm (the hemisphere, `sin(theta) = 1`).
//!
//! Re-indexing needs `|fhat|` to grow with the blocker. At order 4 it does, strictly, on the
//! whole of `(0, 1]` (steeply between `sin(theta)` 0.69 and 0.75, where the smallest
//! eigenvalue of `M_g` falls to the clamp). At order 3 it peaks at `sin(theta) = 0.985` and
//! falls by 1.7% up to the hemisphere. We handle this deliberately by keeping the
//! first-crossing branch: only the blocker sizes whose norm exceeds that of every smaller
//! blocker enter the table (all of them at order 4), so each norm maps to the smallest
//! blocker that reaches it, and the blockers on a falling branch (order 3: the last 1.5%,
//! whose `b` differs from the rising branch's by up to 0.16) are left out rather than
//! averaged into a multi-valued fit.

use serde::{Deserialize, Serialize};

use crate::basis::INV_SQRT_4PI;
use crate::exp::{dc_free_norm, dc_isolate};
use crate::log::{log_visibility_zh, zh_along_z};
use crate::lut::Lut;
use crate::zonal::sphere_occlusion_zh;

/// The OL fit of one blocker.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OlSample {
    /// Blocker size `sin(theta)`.
    pub sin_theta: f64,
    /// `|fhat|`, the norm of the DC-free part of its log.
    pub norm: f64,
    /// Coefficient of the constant 1.
    pub a: f64,
    /// Coefficient of `fhat`.
    pub b: f64,
}

/// The OL fit of the blocker of size `sin_theta` at SH `order` (module doc). At
/// `sin_theta = 0` the log vanishes and the fit is its limit `a = b = 1`.
///
/// # Panics
/// If `order` is 0 or above the Gaunt tensor's maximum.
#[must_use]
pub fn ol_fit_sample(order: usize, sin_theta: f64) -> OlSample {
    let f = zh_along_z(&log_visibility_zh(order, sin_theta));
    let g = zh_along_z(&sphere_occlusion_zh(order, sin_theta));
    let (dc, fhat) = dc_isolate(&f);
    let norm = dc_free_norm(&fhat);
    if norm == 0.0 {
        return OlSample { sin_theta, norm, a: 1.0, b: 1.0 };
    }
    let scale = (-dc).exp();
    let a = scale * g[0] * INV_SQRT_4PI;
    let b = scale * g.iter().zip(&fhat).map(|(x, y)| x * y).sum::<f64>() / (norm * norm);
    OlSample { sin_theta, norm, a, b }
}

/// The OL table of one SH order: `(a, b)` against `|fhat|` (the order-4 one is
/// `ShadingTables::ol`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OlTable {
    /// SH order of the vectors it applies to.
    pub order: usize,
    /// `(a, b)` at `|fhat| = k * max_norm / (len - 1)`.
    pub lut: Lut<2>,
}

impl OlTable {
    /// Entries of the default table: `(a, b)` are smooth in the norm, and 256 keeps linear
    /// interpolation error near 1e-5 (tested).
    pub const DEFAULT_LEN: usize = 256;

    /// Blocker sizes fit per table (uniform in `sin(theta)` on `[0, 1]`): dense enough that
    /// the linear re-indexing adds less than the table's own interpolation error.
    const FIT_SAMPLES: usize = 2048;

    /// Fits the table (module doc) with `len` entries, over the first-crossing branch.
    ///
    /// # Panics
    /// If `len < 2` or `order` is unsupported.
    #[must_use]
    pub fn fit(order: usize, len: usize) -> Self {
        let mut branch: Vec<OlSample> = Vec::with_capacity(Self::FIT_SAMPLES + 1);
        for k in 0..=Self::FIT_SAMPLES {
            let s = ol_fit_sample(order, k as f64 / Self::FIT_SAMPLES as f64);
            if branch.last().is_none_or(|last| s.norm > last.norm) {
                branch.push(s);
            }
        }
        let max_norm = branch.last().map_or(0.0, |s| s.norm);
        let mut seg = 0;
        let lut = Lut::tabulate(0.0, max_norm, len, |norm| {
            while seg + 2 < branch.len() && branch[seg + 1].norm < norm {
                seg += 1;
            }
            let (p, q) = (branch[seg], branch[seg + 1]);
            let t = ((norm - p.norm) / (q.norm - p.norm)).clamp(0.0, 1.0);
            [p.a + (q.a - p.a) * t, p.b + (q.b - p.b) * t]
        });
        Self { order, lut }
    }

    /// The largest single-blocker norm, the table's last abscissa.
    #[must_use]
    pub fn max_norm(&self) -> f64 {
        f64::from(self.lut.x_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_starts_at_the_first_order_limit() {
        let t = OlTable::fit(4, OlTable::DEFAULT_LEN);
        assert_eq!(t.lut.values[0], [1.0, 1.0]);
        assert_eq!(t.lut.x_min, 0.0);
        // The hemisphere's norm, measured 6.4694.
        assert!((t.max_norm() - 6.4694).abs() < 1e-3, "{}", t.max_norm());
        // Small blockers: exp*(fhat) ~= 1 + fhat, so a -> 1 and b -> 1 (second order).
        let s = ol_fit_sample(4, 0.01);
        assert!((s.a - 1.0).abs() < 1e-6 && (s.b - 1.0).abs() < 1e-3, "{s:?}");
    }

    // The module doc's claims about the norm curve, on the fit grid.
    #[test]
    fn norm_rises_at_order_4_and_folds_back_at_order_3() {
        let norms =
            |order| -> Vec<f64> { (0..=512).map(|k| ol_fit_sample(order, k as f64 / 512.0).norm).collect() };
        let n4 = norms(4);
        assert!(n4.windows(2).all(|w| w[1] > w[0]));
        let n3 = norms(3);
        let peak = (0..n3.len()).max_by(|&i, &j| n3[i].total_cmp(&n3[j])).unwrap_or(0);
        assert!((500..508).contains(&peak), "order-3 peak at {}", peak as f64 / 512.0);
        assert!(n3[..=peak].windows(2).all(|w| w[1] > w[0]) && n3[peak..].windows(2).all(|w| w[1] < w[0]));
        // The first-crossing table ends at the peak.
        let t = OlTable::fit(3, 64);
        assert!((t.max_norm() - n3[peak]).abs() < 1e-3 * n3[peak], "{} vs {}", t.max_norm(), n3[peak]);
        assert_eq!(t.lut.values[0], [1.0, 1.0]);
    }

    // The table against the direct fit at blocker sizes off the fit grid: interpolation
    // error below 2e-5 up to sin(theta) = 0.7 (measured 6e-6), and below 3e-3 near the
    // hemisphere where |fhat| flattens and (a, b) turn sharply (measured 1.5e-3).
    #[test]
    fn table_interpolates_the_fit() {
        let t = OlTable::fit(4, OlTable::DEFAULT_LEN);
        for k in 1..=499 {
            let a = k as f64 / 499.0;
            let s = ol_fit_sample(4, a);
            let [ta, tb] = t.lut.sample_f64(s.norm);
            let err = (ta - s.a).abs().max((tb - s.b).abs());
            let tol = if a <= 0.7 { 2e-5 } else { 3e-3 };
            assert!(err < tol, "sin theta {a}: {err:e}");
        }
    }
}
