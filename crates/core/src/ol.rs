//! SHEXP's optimal-linear (OL) exponential table (SHEXP section 5; NOTES.md section 6), used by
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
//! Re-indexing needs `|fhat|` to grow with the blocker. It does, strictly, on the whole of
//! `(0, 1]` for orders 3 and 4 (the eigenvalue clamp only bends the curve); [`OlTable::fit`]
//! checks this on its fit grid and panics otherwise rather than fold a non-monotone curve.

use serde::{Deserialize, Serialize};

use crate::exp::{dc_free_norm, dc_isolate, INV_SQRT_4PI};
use crate::log::{environment_visibility_zh, log_visibility_zh, zh_along_z};
use crate::lut::Lut;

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
    let g = zh_along_z(&environment_visibility_zh(order, sin_theta));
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

    /// Fits the table (module doc) with `len` entries.
    ///
    /// # Panics
    /// If `len < 2`, `order` is unsupported, or `|fhat|` is not strictly increasing in the
    /// blocker size (it is for orders 3 and 4).
    #[must_use]
    pub fn fit(order: usize, len: usize) -> Self {
        let samples: Vec<OlSample> = (0..=Self::FIT_SAMPLES)
            .map(|k| ol_fit_sample(order, k as f64 / Self::FIT_SAMPLES as f64))
            .collect();
        assert!(
            samples.windows(2).all(|w| w[1].norm > w[0].norm),
            "order-{order} OL fit: |fhat| is not increasing in the blocker size"
        );
        let max_norm = samples[Self::FIT_SAMPLES].norm;
        let mut seg = 0;
        let lut = Lut::tabulate(0.0, max_norm, len, |norm| {
            while seg + 2 < samples.len() && samples[seg + 1].norm < norm {
                seg += 1;
            }
            let (p, q) = (samples[seg], samples[seg + 1]);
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
