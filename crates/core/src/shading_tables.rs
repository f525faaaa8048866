//! The tables the per-point shader samples (CPU reference and GPU passes alike).
//!
//! Plain data: `proxygi-tables` fills them from this crate's math (and packs them for the
//! GPU); the CPU shader samples them with [`Lut::sample`], the WGSL with the mirror-image
//! `lut_sample_*` functions of `proxygi-tables`' `tables.wgsl`.

use serde::{Deserialize, Serialize};

use crate::lut::Lut;

/// Everything the shader looks up per proxy or per pixel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShadingTables {
    /// Order-4 ZH of the SH log of the environment visibility `1 - cap(theta)` of one
    /// sphere blocker along +z (PG07 eq. 4's `O_i^log` before rotation), indexed by
    /// `sin(theta)` in `[0, 1]`. Smoothly clamped at `1/eta_shadow` when generated so.
    pub log_visibility: Lut<4>,
    /// Order-3 ZH of the blocker's own indicator `V = cap(theta)` along +z (PG07 eq. 14's
    /// `V'(alpha)`), indexed by `sin(theta)` in `[0, 1]`. Smoothly clamped at
    /// `1/eta_indirect` when generated so.
    pub visibility: Lut<3>,
    /// SHEXP's optimal-linear coefficients `(a, b)` against the norm `|fhat|` of the
    /// DC-free part of an order-4 SH log vector, from `|fhat| = 0` (`a = b = 1`).
    pub ol: Lut<2>,
    /// The exact order-3 indirect operator `M(theta)` of PG07 eq. 16-17 in the canonical
    /// frame, packed as `proxygi_core::indirect::exact_operator_packed` documents, indexed
    /// by `sin(theta)` in `[0, 1]`. Smoothly clamped at `1/eta_indirect` when generated so.
    pub exact_m: Lut<16>,
}
