//! The tables the GPU samples, generated from `proxygi-core` by code (never typed in), their
//! smooth clamping at the sphere of influence (PG07 section 4.1), their GPU layout
//! ([`gpu`], with the WGSL lookups in `tables.wgsl`) and the JSON document of
//! `proxygi tables --json`.
//!
//! The tables ([`ShadingTables`]):
//! - `log_visibility`: order-4 ZH of the SH log of one blocker's environment visibility,
//!   PG07 eq. 4's canonical `O^log(alpha)` (SHEXP's clamped log, [`proxygi_core::log`]);
//! - `visibility`: order-3 ZH of the blocker's cap, PG07 eq. 14's `V'(alpha)`;
//! - `ol`: SHEXP's OL coefficients `(a, b)` against `|fhat|` ([`proxygi_core::ol`]);
//! - `exact_m`: the packed exact indirect operator `M(theta)` of PG07 eq. 16-17
//!   ([`proxygi_core::indirect::exact_operator_packed`]).

pub mod gpu;
mod json;

pub use json::tables_json;

use proxygi_core::indirect::exact_operator_packed;
use proxygi_core::log::log_visibility_zh;
use proxygi_core::ol::OlTable;
use proxygi_core::shading_tables::ShadingTables;
use proxygi_core::zonal::sphere_visibility_zh;
use proxygi_core::Lut;

/// The WGSL layout and lookups of [`gpu::pack`]'s buffer; include it in the shaders that
/// sample the tables (they declare the `shading_tables` binding).
pub const TABLES_WGSL: &str = include_str!("tables.wgsl");

/// Table sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TableSpec {
    /// Entries of the tables indexed by `sin(theta)` over `[0, 1]`.
    pub sin_theta_len: usize,
    /// Entries of the OL table over `[0, max |fhat|]`.
    pub ol_len: usize,
}

impl Default for TableSpec {
    /// 256 entries each, like a small 1D GPU texture. Over `sin(theta)` the spacing is
    /// `1/255`, so linear interpolation of the smooth ZH curves errs by at most about 1e-4
    /// (tested), and the smooth clamp's four re-weighted entries span `4/255 = 0.016` in
    /// `sin(theta)`: about 24% of `1/eta` for `eta = 15` (a soft but short fade; at 1024
    /// entries it would be 6%, i.e. nearly the hard cut the clamp exists to avoid). 256
    /// OL entries keep its interpolation error below the HYB error it feeds (tested).
    fn default() -> Self {
        Self { sin_theta_len: 256, ol_len: OlTable::DEFAULT_LEN }
    }
}

fn array<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

/// Generates the unclamped tables from `proxygi-core`. Deterministic (bit-identical on
/// every run); a few hundred milliseconds in debug builds.
///
/// # Panics
/// If a length is below 2.
#[must_use]
pub fn generate(spec: &TableSpec) -> ShadingTables {
    let n = spec.sin_theta_len;
    ShadingTables {
        log_visibility: Lut::tabulate(0.0, 1.0, n, |a| array(&log_visibility_zh(4, a))),
        visibility: Lut::tabulate(0.0, 1.0, n, |a| array(&sphere_visibility_zh(3, a))),
        ol: OlTable::fit(4, spec.ol_len).lut,
        exact_m: Lut::tabulate(0.0, 1.0, n, exact_operator_packed),
    }
}

/// The smooth-clamp weight of a table entry at `x` for the expansion factor `eta`:
/// `smoothstep(1/eta - 2 dx, 1/eta + 2 dx, x)` with `dx` the table spacing, so the four
/// entries within two spacings of `1/eta` (three when `1/eta - 2 dx` falls on an entry) ramp
/// smoothly from 0 to 1, every entry below is 0 and every entry above keeps its value.
/// `eta <= 1` (or NaN) leaves no supported proxy size (the sphere of influence would not
/// even contain the proxy): every weight is 0.
#[must_use]
pub fn clamp_weight(x: f32, eta: f32, dx: f32) -> f32 {
    if !(eta > 1.0) {
        return 0.0;
    }
    let centre = 1.0 / eta;
    let (lo, hi) = (centre - 2.0 * dx, centre + 2.0 * dx);
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn clamp_lut<const N: usize>(lut: &Lut<N>, eta: f32) -> Lut<N> {
    let dx = (lut.x_max - lut.x_min) / (lut.len() - 1) as f32;
    let values = (0..lut.len())
        .map(|k| {
            let w = clamp_weight(lut.x(k), eta, dx);
            lut.values[k].map(|v| v * w)
        })
        .collect();
    Lut { x_min: lut.x_min, x_max: lut.x_max, values }
}

/// PG07 section 4.1's smooth clamping: the tables re-weighted with [`clamp_weight`] so a
/// proxy's contribution fades to 0 at the boundary of its sphere of influence
/// (`sin(theta) = 1/eta`) instead of stopping abruptly. `log_visibility` uses `eta_shadow`;
/// `visibility` and `exact_m` (the indirect light) use `eta_indirect`; `ol` is unchanged.
#[must_use]
pub fn smooth_clamp(tables: &ShadingTables, eta_shadow: f32, eta_indirect: f32) -> ShadingTables {
    ShadingTables {
        log_visibility: clamp_lut(&tables.log_visibility, eta_shadow),
        visibility: clamp_lut(&tables.visibility, eta_indirect),
        ol: tables.ol.clone(),
        exact_m: clamp_lut(&tables.exact_m, eta_indirect),
    }
}
