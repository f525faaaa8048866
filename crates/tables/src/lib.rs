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
    /// `1/255`: linear interpolation errs by at most 3e-3 in the log table and 1e-4 in the
    /// others for `sin(theta) <= 0.9` (tested; the last cell, where `cos(theta)` has an
    /// infinite slope in `sin(theta)`, is much worse). The smooth clamp's four re-weighted
    /// entries span `4/255 = 0.016` in `sin(theta)`: a quarter of `1/eta` at `eta = 15`, a
    /// soft but short fade (at 1024 entries it would be 6%, nearly the hard cut the clamp
    /// exists to avoid). 256 OL entries interpolate the fit to 2e-5 (3e-3 near the
    /// hemisphere), well below the HYB error they feed.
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

/// The smooth-clamp weight of a table entry at `x` for the expansion factor `eta`, on a
/// table whose entries sit at multiples of `dx` from 0.
///
/// PG07 section 4.1: the smallest proxy the sphere of influence supports has
/// `sin(theta) = 1/eta`; the four table entries around it are weighted smoothly to 0 and
/// smaller ones forced to 0. The coverage oracle drops a proxy exactly where
/// `sin(theta) <= 1/eta`, so for the contribution to be continuous there the *interpolated*
/// table must already be 0 at `1/eta`: the ramp starts at the first entry at or above
/// `1/eta` (`lo`, weight 0) and reaches 1 four spacings later, `smoothstep(lo, lo + 4 dx, x)`:
/// entries `lo + dx, lo + 2 dx, lo + 3 dx` are partly weighted. `eta <= 1` (or NaN) leaves
/// no supported proxy size (the sphere of influence would not even contain the proxy):
/// every weight is 0.
#[must_use]
pub fn clamp_weight(x: f32, eta: f32, dx: f32) -> f32 {
    // NaN compares false: NaN, like eta <= 1, supports no size.
    if eta.is_nan() || eta <= 1.0 {
        return 0.0;
    }
    let lo = (1.0 / (eta * dx)).ceil() * dx;
    let t = ((x - lo) / (4.0 * dx)).clamp(0.0, 1.0);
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    fn tables() -> &'static ShadingTables {
        static T: OnceLock<ShadingTables> = OnceLock::new();
        T.get_or_init(|| generate(&TableSpec::default()))
    }

    fn legendre(l: usize, x: f64) -> f64 {
        match l {
            0 => 1.0,
            1 => x,
            2 => 0.5 * (3.0 * x * x - 1.0),
            3 => 0.5 * x * (5.0 * x * x - 3.0),
            _ => (35.0 * x.powi(4) - 30.0 * x * x + 3.0) / 8.0,
        }
    }

    /// The cap's ZH in closed form (docs/method.md section 2), written out independently.
    fn cap(l: usize, sin_theta: f64) -> f64 {
        let pi = std::f64::consts::PI;
        let c = (1.0 - sin_theta * sin_theta).sqrt();
        if l == 0 {
            pi.sqrt() * (1.0 - c)
        } else {
            (pi / (2 * l + 1) as f64).sqrt() * (legendre(l - 1, c) - legendre(l + 1, c))
        }
    }

    #[test]
    fn generation_is_deterministic() {
        assert_eq!(&generate(&TableSpec::default()), tables());
    }

    // The entries are the closed form rounded to f32 (half an ulp: 1.2e-7 below 2).
    #[test]
    fn visibility_table_is_the_cap_closed_form() {
        let t = &tables().visibility;
        for k in 0..t.len() {
            let a = k as f64 / (t.len() - 1) as f64;
            for l in 0..3 {
                let want = cap(l, a);
                assert!((f64::from(t.values[k][l]) - want).abs() < 1.2e-7, "entry {k}, band {l}");
            }
        }
    }

    // log*(1 - cap) = -cap - cap*cap/2 - ... for small blockers: the table is -cap up to
    // (max|cap|/2) |cap| (see proxygi_core::log's test), plus f32 rounding.
    #[test]
    fn log_table_is_minus_the_cap_for_small_blockers() {
        let t = &tables().log_visibility;
        for k in 1..=25 {
            let a = k as f64 / 255.0;
            let c: Vec<f64> = (0..4).map(|l| cap(l, a)).collect();
            let norm = c.iter().map(|v| v * v).sum::<f64>().sqrt();
            let peak: f64 = c
                .iter()
                .enumerate()
                .map(|(l, v)| v * ((2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)).sqrt())
                .sum();
            let err =
                c.iter().zip(&t.values[k]).map(|(c, v)| (c + f64::from(*v)).powi(2)).sum::<f64>().sqrt();
            assert!(err <= 0.5 * peak * norm + 1e-7, "entry {k}: {err:e}");
        }
    }

    // Golden values of the hemisphere's log (sin theta = 1, the last entry), where the
    // eigenvalue clamp is most active: a regression check of the whole log pipeline.
    #[test]
    fn log_table_golden_values() {
        let last = tables().log_visibility.values[255];
        // Recorded from this generator; independently, nalgebra's eigen-decomposition (which
        // is accurate for this matrix) gave the same values to 1e-7.
        let golden = [-6.206_373_2, -6.124_167_0, -1.487_137_4, 1.461_373_2];
        for (v, g) in last.iter().zip(golden) {
            assert!((f64::from(*v) - g).abs() < 1e-5, "{:?}", last.map(f64::from));
        }
    }

    // 256 entries over sin(theta): linear interpolation between entries against the direct
    // computation at the midpoints, worst over three ranges of sin(theta).
    #[test]
    fn sin_theta_grid_interpolates_the_curves() {
        let t = tables();
        let mut worst = [[0.0f64; 3]; 3];
        for k in 0..255 {
            let a = (k as f64 + 0.5) / 255.0;
            let range = if a <= 0.9 {
                0
            } else if a <= 0.99 {
                1
            } else {
                2
            };
            let err = |want: &[f64], got: &[f32]| -> f64 {
                want.iter().zip(got).map(|(x, y)| (x - f64::from(*y)).abs()).fold(0.0, f64::max)
            };
            let w = &mut worst[range];
            w[0] = w[0]
                .max(err(&proxygi_core::log::log_visibility_zh(4, a), &t.log_visibility.sample(a as f32)));
            w[1] = w[1].max(err(&sphere_visibility_zh(3, a), &t.visibility.sample(a as f32)));
            w[2] = w[2].max(err(&exact_operator_packed(a), &t.exact_m.sample(a as f32)));
        }
        // Measured: up to 0.9, 3.2e-3 (log: steep where the eigenvalue clamp engages, near
        // 0.7), 6e-5 (cap), 4e-5 (M); up to 0.99, 5.5e-3, 9e-4, 6e-4; in the last cell
        // cos(theta) = sqrt(1 - sin^2) has an infinite slope: 0.21, 0.037, 0.023.
        let bounds = [[4e-3, 1e-4, 1e-4], [7e-3, 1.2e-3, 8e-4], [0.25, 0.045, 0.03]];
        for (w, b) in worst.iter().flatten().zip(bounds.iter().flatten()) {
            assert!(w < b, "{worst:?}");
        }
    }

    /// Entries of `clamped` strictly between 0 and `orig` (the ramp), checking that entries
    /// below it are 0 and entries above keep their values.
    fn ramp<const N: usize>(clamped: &Lut<N>, orig: &Lut<N>) -> Vec<usize> {
        let same = |k: usize| clamped.values[k] == orig.values[k];
        let zero = |k: usize| clamped.values[k] == [0.0; N];
        let ramp: Vec<usize> = (1..orig.len()).filter(|&k| !same(k) && !zero(k)).collect();
        if let (Some(&first), Some(&last)) = (ramp.first(), ramp.last()) {
            assert!((1..first).all(zero), "entries below the ramp are zero");
            assert!((last + 1..orig.len()).all(same), "entries above the ramp keep their values");
            assert_eq!(last - first + 1, ramp.len(), "the ramp is contiguous");
        }
        ramp
    }

    #[test]
    fn smooth_clamp_ramps_the_entries_around_one_over_eta() {
        let t = tables();
        // 1/14 = 18.2 spacings: the ramp starts at entry 19 (weight 0) and ends at 23
        // (weight 1): entries 20-22 are partly weighted, rising monotonically.
        let c = smooth_clamp(t, 14.0, 10.0);
        assert_eq!(c.ol, t.ol);
        assert_eq!(ramp(&c.log_visibility, &t.log_visibility), vec![20, 21, 22]);
        let w: Vec<f32> =
            (20..=22).map(|k| c.log_visibility.values[k][1] / t.log_visibility.values[k][1]).collect();
        assert!(w.windows(2).all(|p| p[1] > p[0]) && w[0] > 0.0 && w[2] < 1.0, "{w:?}");
        // The indirect tables use eta_indirect: 1/10 = 25.5 spacings, ramp from 26: 27-29.
        assert_eq!(ramp(&c.visibility, &t.visibility), vec![27, 28, 29]);
        assert_eq!(ramp(&c.exact_m, &t.exact_m), vec![27, 28, 29]);
        // eta = 15 puts 1/eta on entry 17 (up to f32 rounding of 255/15): ramp 18-20 or 19-21.
        let r = ramp(&smooth_clamp(t, 15.0, 10.0).log_visibility, &t.log_visibility);
        assert!(r == vec![18, 19, 20] || r == vec![19, 20, 21], "{r:?}");
        // No supported size for eta <= 1 or NaN.
        let none = smooth_clamp(t, 1.0, f32::NAN);
        assert!(none.log_visibility.values.iter().all(|v| *v == [0.0; 4]));
        assert!(none.visibility.values.iter().all(|v| *v == [0.0; 3]));
    }

    #[test]
    fn clamp_weight_is_a_smoothstep_starting_at_the_oracle_cut() {
        let dx = 1.0f32 / 255.0;
        let cut = 1.0f32 / 15.0;
        let lo = (cut / dx).ceil() * dx;
        assert!(lo >= cut && lo - cut < dx);
        assert_eq!(clamp_weight(lo, 15.0, dx), 0.0);
        assert_eq!(clamp_weight(cut - dx, 15.0, dx), 0.0);
        assert_eq!(clamp_weight(lo + 4.0 * dx, 15.0, dx), 1.0);
        assert!((clamp_weight(lo + 2.0 * dx, 15.0, dx) - 0.5).abs() < 1e-5);
    }

    /// The clamped table, sampled as the GPU samples it, is 0 at and below the oracle's
    /// cut `sin(theta) = 1/eta` for every eta: a proxy leaving its sphere of influence
    /// fades out instead of jumping.
    #[test]
    fn clamped_table_vanishes_at_the_sphere_of_influence() {
        for eta in [4.0f32, 7.3, 10.0, 15.0, 22.5, 28.1] {
            let clamped = smooth_clamp(tables(), eta, eta);
            for x in [1.0 / eta, 0.999 / eta, 0.5 / eta] {
                assert_eq!(clamped.log_visibility.sample(x), [0.0; 4], "eta {eta}, x {x}");
                assert_eq!(clamped.visibility.sample(x), [0.0; 3], "eta {eta}, x {x}");
            }
            let far = clamped.log_visibility.sample(1.0 / eta + 5.0 / 255.0);
            assert!(far[0] < 0.0, "eta {eta}: full weight past the ramp");
        }
    }

    #[test]
    fn exact_m_table_holds_the_packed_operator() {
        let t = &tables().exact_m;
        assert!(t.values[0].iter().all(|&v| v == 0.0), "no proxy, no light: {:?}", t.values[0]);
        for k in [1, 17, 128, 255] {
            let m = exact_operator_packed(k as f64 / 255.0);
            for (v, want) in t.values[k].iter().zip(m) {
                assert_eq!(*v, want as f32, "entry {k}");
            }
        }
    }
}
